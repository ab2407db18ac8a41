"""Branches of cycles and the bifurcations found along them: folds (a real multiplier through +1,
Ω turning back), period doubling (a real multiplier through −1), Neimark–Sacker (a complex pair
through the unit circle) and branch points (a real multiplier through +1 while Ω keeps its
direction), counted from the Floquet multipliers of consecutive cycles."""

from __future__ import annotations

import equinox as eqx
import numpy as np

from ._orbit import _trivial_index

FOLD, PERIOD_DOUBLING, NEIMARK_SACKER = "fold", "period_doubling", "neimark_sacker"
BRANCH_POINT = "branch_point"


class BranchEvent(eqx.Module):
    """A bifurcation of cycles detected between points `index − 1` and `index` of a branch.

    `kind`: "fold" (a real multiplier through +1; the branch turns back in Ω), "period_doubling"
    (a real multiplier through −1), "neimark_sacker" (a complex pair through the unit circle) or
    "branch_point" (a real multiplier through +1 while Ω keeps its direction).
    `omega` [rad/s] and `amplitude` [signal units]: located by a local cubic fit along the
    branch's arclength for a fold, by linear interpolation otherwise.
    """

    kind: str = eqx.field(static=True)
    index: int = eqx.field(static=True)
    omega: float
    amplitude: float


class CycleBranch(eqx.Module):
    """A branch of limit cycles against the speed Ω (from `continue_cycles`).

    - Per point (shape `(K,)`): `omega` [rad/s], `period` [s], `frequency` 2π/T [rad/s],
      `amplitude` (semi-amplitude of the measured signal: journal 0's x relative to its housing
      [m] for a rotor), `stable`, `spectral_radius` (largest non-trivial |μ|), `max_rub`
      (largest film-based eccentricity ratio along the orbit); `multipliers` `(K, n)`;
      `orbits`: the `PeriodicOrbit`s themselves.
    - `events`: the `BranchEvent`s (folds, period doublings, Neimark–Sacker); `omega_fold`: Ω of
      the first fold (None without one).
    - `stop_reason`: why the continuation ended, in words; `reached_wall`: it stopped because the
      orbit approached the bearing wall (`wall_limit`).
    - `omega_th`: Ω of the Hopf point the branch started from (NaN when it started from an
      orbit), `hopf`: the `HopfResult` (or None).
    - `stats`: `points`, `newton_steps`, `flow_evaluations` (one-period integrations, with or
      without tangents), `rejected_steps`.
    - `nearest(omega, among)`: the index of the point nearest a speed (e.g. among the stable).
    """

    omega: np.ndarray
    period: np.ndarray
    amplitude: np.ndarray
    stable: np.ndarray
    spectral_radius: np.ndarray
    max_rub: np.ndarray
    multipliers: np.ndarray
    orbits: tuple
    events: tuple
    stop_reason: str = eqx.field(static=True)
    reached_wall: bool = eqx.field(static=True)
    omega_th: float
    hopf: object
    stats: dict

    @property
    def frequency(self):
        return 2 * np.pi / self.period

    @property
    def folds(self) -> tuple:
        return tuple(e for e in self.events if e.kind == FOLD)

    @property
    def omega_fold(self):
        f = self.folds
        return None if not f else f[0].omega

    def __len__(self) -> int:
        return int(self.omega.shape[0])

    def nearest(self, omega, among=None) -> int:
        """The index of the point whose speed is nearest `omega` [rad/s], over the indices in
        `among` (default every point): e.g. `among=np.flatnonzero(branch.stable)` for the nearest
        stable cycle, a start or a guess for a solve at `omega`. **Raises** `ValueError` when
        `among` is empty or names an index outside the branch, or when `omega` is not finite."""
        omega = float(omega)
        if not np.isfinite(omega):
            raise ValueError(f"omega = {omega} is invalid: must be a finite speed [rad/s]")
        idx = np.arange(len(self)) if among is None else np.asarray(among, dtype=int).ravel()
        if idx.size == 0:
            raise ValueError("among is empty: no branch point to choose from")
        bad = idx[(idx < 0) | (idx >= len(self))]
        if bad.size:
            raise ValueError(
                f"among = {idx.tolist()} is invalid: indices must lie in [0, {len(self)})"
            )
        return int(idx[np.argmin(np.abs(np.asarray(self.omega)[idx] - omega))])


def _counts(mult) -> tuple[int, int, int]:
    """Unstable non-trivial multipliers: (real > 1, real < −1, complex pairs outside)."""
    m = np.delete(mult, _trivial_index(mult))
    real = np.abs(m.imag) <= 1e-12 * np.maximum(np.abs(m), 1.0)
    pos = int(np.sum(real & (m.real > 1)))
    neg = int(np.sum(real & (m.real < -1)))
    cpx = int(np.sum(~real & (np.abs(m) > 1))) // 2
    return pos, neg, cpx


def refine_fold(s, Ys, orbits, k, norm, correct, iterations=3):
    """Locate the fold near point k: fit Ω(s) through the 4 points nearest the turn, correct a
    new point at the fit's stationary arclength, and repeat, so the points close in on it.

    `norm(v)`: the continuation's norm of the unknowns; `correct(y_pred, tangent, base_orbit)`:
    the method's arclength corrector, returning `(y, orbit)` for a converged cycle or None.
    **Returns** `(Ω_fold, amplitude_fold)`."""
    pts = [(s[j], Ys[j], orbits[j]) for j in range(max(0, k - 2), min(len(s), k + 3))]
    is_max = orbits[k].omega >= orbits[k - 1].omega

    def nearest4(p):
        p = sorted(p, key=lambda x: x[0])
        oo = np.array([x[2].omega for x in p])
        j = int(np.argmax(oo) if is_max else np.argmin(oo))
        near = sorted(sorted(range(len(p)), key=lambda i: abs(p[i][0] - p[j][0]))[:4])
        return [p[i] for i in near], p[j][0]

    for _ in range(iterations):
        sub, s0 = nearest4(pts)
        ss = np.array([x[0] for x in sub])
        s_star, _ = _stationary(ss, np.array([x[2].omega for x in sub]), s0)
        if s_star is None:
            break
        i0 = int(np.argmin(np.abs(ss - s_star)))
        i1 = i0 + 1 if i0 + 1 < len(sub) else i0 - 1
        a, b = sub[min(i0, i1)], sub[max(i0, i1)]
        t = (b[1] - a[1]) / (b[0] - a[0])
        t = t / norm(t)
        base = sub[i0]
        step = s_star - base[0]
        # the fit's turn coincides with a point already on the branch: nothing left to refine
        if abs(step) < 1e-6 * abs(ss[-1] - ss[0]):
            break
        out = correct(base[1] + step * t, t, base[2])
        if out is None:
            break
        pts.append((s_star, *out))
    sub, s0 = nearest4(pts)
    ss = np.array([x[0] for x in sub])
    oo = np.array([x[2].omega for x in sub])
    aa = np.array([x[2].amplitude for x in sub])
    s_star, w = _stationary(ss, oo, s0)
    if s_star is None:
        j = int(np.argmax(oo) if is_max else np.argmin(oo))
        return float(oo[j]), float(aa[j])
    pa = np.polyfit(ss - s0, aa, len(ss) - 1)
    return float(w), float(np.polyval(pa, s_star - s0))


def _stationary(ss, oo, s0):
    """The stationary point of the interpolating polynomial of Ω(s) nearest s0 inside the
    points' span: (s*, Ω(s*)), or (None, None)."""
    deg = min(3, len(ss) - 1)
    if deg < 2:
        return None, None
    p = np.polyfit(ss - s0, oo, deg)
    roots = np.roots(np.polyder(p))
    roots = roots[np.abs(roots.imag) < 1e-12 * (1 + np.abs(roots.real))].real + s0
    roots = roots[(roots >= ss.min()) & (roots <= ss.max())]
    if roots.size == 0:
        return None, None
    r = roots[np.argmin(np.abs(roots - s0))]
    return float(r), float(np.polyval(p, r - s0))


def _branch(orbits, Ys, weights, omega_th, hopf_result, stop, wall, refine, stats) -> CycleBranch:
    om = np.array([o.omega for o in orbits])
    amp = np.array([o.amplitude for o in orbits])
    mult = np.stack([np.asarray(o.multipliers) for o in orbits])
    w8 = 1.0 if weights is None else weights
    ds = [float(np.sqrt(np.sum(w8 * (b - a) ** 2))) for a, b in zip(Ys[:-1], Ys[1:])]
    s = np.concatenate([[0.0], np.cumsum(ds)])
    events = []
    for k in range(1, len(orbits) - 1):
        if (om[k] - om[k - 1]) * (om[k + 1] - om[k]) < 0:
            w, a = refine(s, k, stats)
            events.append(BranchEvent(kind=FOLD, index=k, omega=w, amplitude=a))
    counts = [_counts(mu) for mu in mult]
    for k in range(1, len(orbits)):
        for j, kind in ((1, PERIOD_DOUBLING), (2, NEIMARK_SACKER)):
            if counts[k][j] != counts[k - 1][j]:
                events.append(
                    BranchEvent(
                        kind=kind,
                        index=k,
                        omega=float(0.5 * (om[k] + om[k - 1])),
                        amplitude=float(0.5 * (amp[k] + amp[k - 1])),
                    )
                )
        # a real multiplier through +1 while Ω keeps its direction: a branch point of cycles
        if counts[k][0] != counts[k - 1][0] and not any(
            e.kind == FOLD and abs(e.index - k) <= 1 for e in events
        ):
            events.append(
                BranchEvent(
                    kind=BRANCH_POINT,
                    index=k,
                    omega=float(0.5 * (om[k] + om[k - 1])),
                    amplitude=float(0.5 * (amp[k] + amp[k - 1])),
                )
            )
    events.sort(key=lambda e: e.index)
    return CycleBranch(
        omega=om,
        period=np.array([o.period for o in orbits]),
        amplitude=amp,
        stable=np.array([o.stable for o in orbits]),
        spectral_radius=np.array([o.spectral_radius for o in orbits]),
        max_rub=np.array([o.max_rub for o in orbits]),
        multipliers=mult,
        orbits=tuple(orbits),
        events=tuple(events),
        stop_reason=stop,
        reached_wall=bool(wall),
        omega_th=float(omega_th),
        hopf=hopf_result,
        stats=stats,
    )
