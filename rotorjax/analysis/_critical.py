"""Critical speeds, the undamped critical speed map, bearing coefficient curves and mode shapes."""

from __future__ import annotations

import dataclasses

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array

from .. import _programs, _validation as v
from ..bearing._linear import LinearBearing
from ..system._base import AbstractSystem
from ._equilibrium import equilibrium_branch
from ._stability import CampbellResult, campbell, linear_stability, whirl_direction

# ---- damped critical speeds ------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class CriticalSpeed:
    """A damped critical speed: where a mode's damped frequency crosses `order` × the spin speed
    on the Campbell diagram. `speed` [rad/s], `mode` (the Campbell column), `frequency` [rad/s]
    (= order × speed), `log_decrement` there, `whirl` ("forward" | "backward")."""

    speed: float
    mode: int
    order: float
    frequency: float
    log_decrement: float
    whirl: str


def critical_speeds(
    system: AbstractSystem,
    omegas=None,
    *,
    campbell_result: CampbellResult | None = None,
    order: float = 1.0,
) -> tuple[CriticalSpeed, ...]:
    """The damped critical speeds in the range of `omegas` [rad/s]: each tracked mode of the
    Campbell diagram (`campbell` of every mode, or a given `campbell_result`) whose damped
    frequency ω_d(Ω) crosses `order`·Ω (1× for unbalance), linearly interpolated between the
    sampled speeds, in increasing speed."""
    if campbell_result is None:
        if omegas is None:
            raise ValueError(
                "omegas = None is invalid without campbell_result: give speeds [rad/s]"
            )
        campbell_result = campbell(system, omegas)
    order = float(v.positive("order", order))
    om = np.asarray(campbell_result.omegas, float)
    freq = np.asarray(campbell_result.frequency, float)
    ld = np.asarray(campbell_result.log_decrement, float)
    vec = np.asarray(campbell_result.eigenvectors)
    out = []
    for m in range(freq.shape[1]):
        g = freq[:, m] - order * om
        for i in np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) <= 0):
            if g[i] == g[i + 1]:
                continue
            t = g[i] / (g[i] - g[i + 1])
            s = om[i] + t * (om[i + 1] - om[i])
            k = i if t < 0.5 else i + 1
            out.append(
                CriticalSpeed(
                    speed=float(s),
                    mode=m,
                    order=order,
                    frequency=float(order * s),
                    log_decrement=float(ld[i, m] + t * (ld[i + 1, m] - ld[i, m])),
                    whirl=whirl_direction(system, vec[k][:, m])[0],
                )
            )
    return tuple(sorted(out, key=lambda c: c.speed))


# ---- bearing coefficients against speed --------------------------------------------------------


class BearingCurves(eqx.Module):
    """The bearings' linearised coefficients at the equilibrium against speed: `omegas` (S,)
    [rad/s], `stiffness` (S, B, 2, 2) [N/m] and `damping` (S, B, 2, 2) [N·s/m], bearing k's
    K[i, j] = −∂F_i/∂x_j as in `rotorjax.bearing.coefficients`."""

    omegas: Array
    stiffness: Array
    damping: Array


def bearing_curves(system: AbstractSystem, omegas) -> BearingCurves:
    """K and C of every bearing at the equilibrium q*(Ω), at each speed of `omegas` [rad/s]
    (natural continuation, `equilibrium_branch`; forward-mode autodiff of each film force)."""
    omegas = jnp.asarray(omegas, jnp.result_type(float))
    br = equilibrium_branch(system, omegas)
    k, c = _curves(system.unchecked(), br.q, omegas)
    return BearingCurves(omegas=omegas, stiffness=k, damping=c)


@_programs.jit
def _curves(system, qs, omegas):
    def one(q, om):
        ks, cs = [], []
        for b, r in zip(system.bearings, system.journal_relative(q)):
            jac = jax.jacfwd(lambda z, b=b: jnp.stack(b.force(z[0], z[1], z[2], z[3], om)))(
                jnp.stack(r)
            )
            ks.append(-jac[:, :2])
            cs.append(-jac[:, 2:])
        return jnp.stack(ks), jnp.stack(cs)

    return jax.vmap(one)(qs, omegas)


# ---- the undamped critical speed map ---------------------------------------------------------


def with_supports(system: AbstractSystem, bearing_fn, pedestal_fn=None) -> AbstractSystem:
    """A copy of `system` with each bearing b replaced by `bearing_fn(b)` and each flexible
    pedestal p by `pedestal_fn(p)` (rigid ones stay rigid), rebuilt by the constructor."""
    pedestal_fn = pedestal_fn or (lambda p: p)
    peds = tuple(None if p is None else pedestal_fn(p) for p in system.pedestals)
    fields = v.constructor_fields(system)
    if "bearings" in fields:
        cache: dict[int, object] = {}
        new = tuple(cache.setdefault(id(b), bearing_fn(b)) for b in system.bearings)
        return system.replace(bearings=new, pedestals=peds)
    return system.replace(bearing=bearing_fn(system.bearings[0]), pedestal=peds[0])


@dataclasses.dataclass(frozen=True)
class CriticalSpeedMap:
    """The undamped critical speed map.

    - `stiffness` (K,) [N/m]: the support stiffness, the same isotropic spring at every bearing.
    - `frequencies` (K, M) [rad/s]: the M lowest undamped natural frequencies at each stiffness.
    - `curves`: the bearings' `BearingCurves` (for the K_xx, K_yy overlay), or None.
    - `intersections`: `(mode, bearing, "xx" | "yy", speed [rad/s], stiffness [N/m])` where a
      natural frequency line meets a bearing's K_xx(Ω) or K_yy(Ω) curve (f_m(K(Ω)) = Ω): the
      undamped estimates of the critical speeds.
    """

    stiffness: np.ndarray
    frequencies: np.ndarray
    speed: float
    curves: BearingCurves | None
    intersections: tuple


def _undamped(system):
    def bearing_fn(b):
        return LinearBearing(0.0, 0.0, clearance=b.clearance)

    def ped_fn(p):
        return p.replace(damping_x=0.0, damping_y=0.0)

    return bearing_fn, ped_fn


def undamped_critical_speed_map(
    system: AbstractSystem,
    stiffness,
    *,
    n_modes: int = 4,
    speed=0.0,
    curves_omegas=None,
) -> CriticalSpeedMap:
    """Natural frequencies against support stiffness, with the bearings' K_xx and K_yy overlaid.

    Every bearing becomes an isotropic undamped spring k (`LinearBearing(k)`); flexible pedestals
    stay, with their damping removed, so the map is of the supports as built with the film
    replaced. The frequencies are |Im λ| of the undamped system at `speed` [rad/s] (default 0:
    no gyroscopic split). A spring enters J linearly, J(k) = J(0) + k·(J(1) − J(0)), so the map
    is one batched eigen-decomposition.

    **Arguments:** `stiffness` (K,) [N/m] > 0 (e.g. `np.logspace(6, 10, 41)`); `n_modes` the
    number of frequencies kept (each plane's mode counts: an isotropic rotor lists each twice);
    `curves_omegas` [rad/s]: speeds for the bearing overlay and the intersections (None: none).
    """
    ks = np.asarray(v.positive("stiffness", jnp.atleast_1d(jnp.asarray(stiffness, float))))
    if int(n_modes) < 1:
        raise ValueError(f"n_modes = {n_modes!r} is invalid: must be >= 1")
    speed = float(v.nonnegative("speed", speed))
    _, ped_fn = _undamped(system)

    def at(k):
        return with_supports(system, lambda b: LinearBearing(k, 0.0, clearance=b.clearance), ped_fn)

    s0, s1 = at(0.0), at(1.0)
    q = jnp.zeros((system.n_states,), jnp.result_type(float))
    j0 = s0.jacobian(q, jnp.asarray(speed, q.dtype))
    dj = s1.jacobian(q, jnp.asarray(speed, q.dtype)) - j0
    freqs = np.asarray(_ucs_frequencies(j0, dj, jnp.asarray(ks, q.dtype), int(n_modes)))
    curves, inter = None, ()
    if curves_omegas is not None:
        curves = bearing_curves(system, curves_omegas)
        inter = _intersections(ks, freqs, curves)
    return CriticalSpeedMap(
        stiffness=ks, frequencies=freqs, speed=speed, curves=curves, intersections=inter
    )


@_programs.jit
def _ucs_frequencies(j0, dj, ks, n_modes):
    def one(k):
        lam = jnp.linalg.eigvals(j0 + k * dj)
        im = jnp.where(lam.imag > 0, lam.imag, jnp.inf)
        return jnp.sort(im)[:n_modes]

    return jax.vmap(one)(ks)


def _intersections(ks, freqs, curves):
    om = np.asarray(curves.omegas, float)
    kk = np.asarray(curves.stiffness, float)
    logk = np.log(ks)
    out = []
    for m in range(freqs.shape[1]):
        f = freqs[:, m]
        if not np.all(np.isfinite(f)):
            continue
        for b in range(kk.shape[1]):
            for name, (i, j) in (("xx", (0, 0)), ("yy", (1, 1))):
                kb = kk[:, b, i, j]
                inside = (kb > ks[0]) & (kb < ks[-1])
                g = np.where(
                    inside, np.interp(np.log(np.where(kb > 0, kb, ks[0])), logk, f) - om, np.nan
                )
                for s in range(len(om) - 1):
                    if not (inside[s] and inside[s + 1]) or np.sign(g[s]) * np.sign(g[s + 1]) > 0:
                        continue
                    if g[s] == g[s + 1]:
                        continue
                    t = g[s] / (g[s] - g[s + 1])
                    out.append(
                        (
                            m,
                            b,
                            name,
                            float(om[s] + t * (om[s + 1] - om[s])),
                            float(np.exp(np.log(kb[s]) + t * (np.log(kb[s + 1]) - np.log(kb[s])))),
                        )
                    )
    return tuple(out)


# ---- mode shapes -----------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class ModeShapes:
    """Complex mode shapes of the rotor at speed `omega` [rad/s], lowest frequency first.

    - `z` (P,) [m]: the stations along the shaft (`system.shaft_layout`), `nodes` (P,) the node
      each shows; `disks`, `journals`: the stations that carry a disk or a journal.
    - `eigenvalues` (M,) complex [1/s]; `frequency` (M,) [rad/s]; `log_decrement` (M,).
    - `x`, `y` (M, P) complex: the lateral displacement of each station, scaled so that the
      largest semi-major axis is 1 and that station's x̂ is real and ≥ 0.
    - `major`, `minor` (M, P): the orbit semi-axes; `forward` (M, P): the orbit's sense at each
      station; `whirl` (M,): "forward", "backward" or "mixed" (stations of both senses, among
      those with an orbit above 1% of the largest).
    """

    omega: float
    z: np.ndarray
    nodes: tuple[int, ...]
    disks: tuple[int, ...]
    journals: tuple[int, ...]
    eigenvalues: np.ndarray
    frequency: np.ndarray
    log_decrement: np.ndarray
    x: np.ndarray
    y: np.ndarray
    major: np.ndarray
    minor: np.ndarray
    forward: np.ndarray
    whirl: tuple[str, ...]


def mode_shapes(
    system: AbstractSystem, omega, *, n_modes: int = 4, max_frequency=None, stability=None
) -> ModeShapes:
    """The `n_modes` lowest-frequency oscillatory modes at speed `omega` [rad/s] (at the equilibrium
    there; `stability`: a `StabilityResult` to reuse), as orbits along the shaft (`ModeShapes`).
    `max_frequency` [rad/s] leaves out modes above it."""
    from ._response import _ellipse, node_kinds

    st = linear_stability(system, omega) if stability is None else stability
    modes = st.modes
    keep = modes.oscillatory(max_frequency)
    keep = keep[np.argsort(np.asarray(modes.frequency)[keep], kind="stable")][: int(n_modes)]
    z, nodes = system.shaft_layout()
    idx = system.index
    xs = np.asarray([int(idx.node(n)[0]) for n in nodes])
    ys = np.asarray([int(idx.node(n)[2]) for n in nodes])
    vec = np.asarray(modes.eigenvectors)[:, keep]
    xh, yh = vec[xs].T, vec[ys].T  # (M, P)
    major, minor, _, fwd = (np.asarray(a) for a in _ellipse(jnp.asarray(xh), jnp.asarray(yh)))
    top = np.argmax(major, axis=1)
    scale = major[np.arange(len(keep)), top]
    ref = xh[np.arange(len(keep)), top]
    rot = np.where(np.abs(ref) > 0, np.conj(ref) / np.where(np.abs(ref) > 0, np.abs(ref), 1), 1)
    norm = (rot / np.where(scale > 0, scale, 1.0))[:, None]
    xh, yh = xh * norm, yh * norm
    major, minor = major / scale[:, None], minor / scale[:, None]
    whirl = []
    for m in range(len(keep)):
        big = major[m] > 0.01
        f, b = np.any(fwd[m] & big), np.any(~fwd[m] & big)
        whirl.append("mixed" if f and b else ("forward" if f else "backward"))
    kinds = node_kinds(system)
    lam = np.asarray(modes.eigenvalues)[keep]
    return ModeShapes(
        omega=float(omega),
        z=np.asarray(z, float),
        nodes=tuple(int(n) for n in nodes),
        disks=tuple(i for i, n in enumerate(nodes) if kinds.get(int(n)) == "disk"),
        journals=tuple(i for i, n in enumerate(nodes) if kinds.get(int(n)) == "journal"),
        eigenvalues=lam,
        frequency=np.abs(lam.imag),
        log_decrement=np.asarray(modes.log_decrement)[keep],
        x=xh,
        y=yh,
        major=major,
        minor=minor,
        forward=fwd,
        whirl=tuple(whirl),
    )
