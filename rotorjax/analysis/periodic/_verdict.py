"""The global (nonlinear) stability verdict: what the rotor does past the normal form's reach.

The sign of l1 says whether the cycle born at Ω_th is stable; the branch of cycles continued from
the Hopf point (harmonic balance, `continue_cycles`) says what happens further out:

- **subcritical**: the unstable cycles below Ω_th bound the basin of the equilibrium (the
  stability envelope). Where the branch folds, at Ω_fold, it turns into large stable cycles: Ω_fold
  is the lowest speed at which a large whirl can exist, and so the practical stability limit. The
  rotor disturbed beyond the envelope, or run past Ω_th, jumps to the large cycle.
- **supercritical, benign**: the small stable cycle grows with Ω and stays stable until its
  amplitude reaches `amplitude_limit` (at Ω_limit): the whirl grows smoothly.
- **supercritical, hard**: before reaching that amplitude the small cycle folds or loses stability
  (Neimark–Sacker, period doubling) at Ω_jump; above Ω_jump the rotor jumps to what lies beyond
  (the large stable cycle of the continued branch, or the bearing wall).
"""

from __future__ import annotations

import math

import equinox as eqx
import numpy as np

from ._continuation import continue_cycles
from ._events import FOLD, NEIMARK_SACKER, PERIOD_DOUBLING, CycleBranch

BENIGN, HARD, SUBCRITICAL, UNDETERMINED = "benign", "hard", "subcritical", "undetermined"
DEFAULT_AMPLITUDE_LIMIT = 0.3  # × c_b
# largest truncation error of an orbit whose Floquet verdict the jump target is read from
RESOLVED_TRUNCATION = 1e-3


class NonlinearVerdict(eqx.Module):
    """What the rotor does near and past Ω_th (from `nonlinear_verdict`).

    - `outcome`: "benign", "hard", "subcritical" (or "undetermined" when the branch stopped before
      deciding: `message` says why).
    - `omega_th` [rad/s]; `omega_fold` [rad/s]: subcritical, the fold of cycles below Ω_th (the
      lowest speed of a large whirl; NaN otherwise or without a fold); `omega_jump` [rad/s]: hard,
      where the small stable cycle folds or loses stability (NaN otherwise); `omega_limit`
      [rad/s]: benign, where the stable cycle reaches `amplitude_limit` (NaN otherwise).
    - `amplitude_limit` [m]; `jump_amplitude` [m]: the semi-amplitude of the large stable cycle the
      rotor jumps to (at Ω_jump for a hard design, at Ω_th for a subcritical one; NaN when the
      branch found none before the wall); `jump_omega` [rad/s]: where that amplitude is read.
    - `envelope_omega`, `envelope_amplitude` [rad/s, m]: subcritical, the unstable cycles from the
      fold (or the branch's end) to (Ω_th, 0); supercritical, the stable small cycles up to
      Ω_jump or Ω_limit.
    - `message` in words; `branch`: the `CycleBranch` it was read from.
    """

    outcome: str = eqx.field(static=True)
    omega_th: float
    omega_fold: float
    omega_jump: float
    omega_limit: float
    amplitude_limit: float
    jump_amplitude: float
    jump_omega: float
    envelope_omega: np.ndarray
    envelope_amplitude: np.ndarray
    message: str = eqx.field(static=True)
    branch: CycleBranch


def _crossing(x0, x1, y0, y1, level):
    """x where the segment (x0, y0)–(x1, y1) crosses y = level."""
    if y1 == y0:
        return float(x1)
    return float(x0 + (level - y0) * (x1 - x0) / (y1 - y0))


def _stable_amplitude_at(om, amp, st, trunc, start, omega, stop_reason):
    """The amplitude of a stable stretch of the branch (points ≥ start) that covers `omega`, and
    None; or NaN and the reason (none found, or found only on orbits that the harmonics do not
    resolve: truncation error > RESOLVED_TRUNCATION, where the multipliers are not trusted)."""
    unresolved = None
    for k in range(max(start, 1), len(om)):
        if st[k] and st[k - 1] and min(om[k - 1], om[k]) <= omega <= max(om[k - 1], om[k]):
            t = float(np.nanmax(trunc[k - 1 : k + 1]))
            if not t <= RESOLVED_TRUNCATION:
                unresolved = t
                continue
            pts = sorted([(om[k - 1], amp[k - 1]), (om[k], amp[k])])
            return float(np.interp(omega, *zip(*pts))), None
    if unresolved is not None:
        return math.nan, (
            f"a stable cycle there is not resolved by the harmonics (truncation error "
            f"{unresolved:.2g} > {RESOLVED_TRUNCATION:g}): raise n_harmonics"
        )
    return math.nan, f"no large stable cycle found before the branch stopped ({stop_reason})"


def read_verdict(
    om, amp, st, trunc, fold, events, supercritical, w_th, amplitude_limit, stop_reason
) -> dict:
    """The verdict from a branch's cycles (module docstring), as the fields of `NonlinearVerdict`
    without `branch`.

    **Arguments:** per cycle in branch order, `om` [rad/s], `amp` [m], `st` (stable), `trunc`
    (truncation error, NaN for shooting); `fold`: `(index, Ω, amplitude)` of the first fold or
    None; `events`: `(index, kind, Ω)` of the period doublings and Neimark–Sacker points;
    `supercritical` (the sign of l1); `w_th` Ω_th [rad/s]; `amplitude_limit` [m];
    `stop_reason`: why the branch ended, in words."""
    om, amp, st = np.asarray(om, float), np.asarray(amp, float), np.asarray(st, bool)
    nan = math.nan
    fields = dict(
        omega_th=float(w_th),
        omega_fold=nan,
        omega_jump=nan,
        omega_limit=nan,
        amplitude_limit=float(amplitude_limit),
        jump_amplitude=nan,
        jump_omega=nan,
    )
    n = len(om)
    if not supercritical:
        end = fold[0] if fold is not None else n - 1
        keep = (om[: end + 1] < w_th) & ~st[: end + 1]
        env_om, env_amp = list(om[: end + 1][keep]), list(amp[: end + 1][keep])
        if fold is not None:
            env_om.append(fold[1])
            env_amp.append(fold[2])
        env_om.append(w_th)
        env_amp.append(0.0)
        order = np.argsort(env_om)
        fields.update(
            envelope_omega=np.asarray(env_om)[order], envelope_amplitude=np.asarray(env_amp)[order]
        )
        if fold is None:
            msg = (
                "subcritical: the unstable cycles reach the end of the branch without a fold "
                f"({stop_reason}); a disturbance beyond the envelope drives the rotor there"
            )
        else:
            a, why = _stable_amplitude_at(om, amp, st, trunc, fold[0], w_th, stop_reason)
            fields.update(omega_fold=float(fold[1]), jump_amplitude=a, jump_omega=w_th)
            msg = (
                f"subcritical: fold of cycles at Ω_fold = {fold[1]:.6g} rad/s "
                f"({fold[1] / w_th:.4f} Ω_th), the lowest speed of a large whirl; "
                + (
                    f"past Ω_th the rotor jumps to a stable cycle of semi-amplitude {a:.4g} m"
                    if why is None
                    else f"the cycle it jumps to at Ω_th: {why}"
                )
            )
        return dict(outcome=SUBCRITICAL, message=msg, **fields)

    # supercritical: follow the small stable cycle
    stop = None  # (kind, index)
    for k in range(1, n):
        # a fold is a multiplier through +1: the stability change at the turn is the fold
        if fold is not None and k >= fold[0]:
            stop = ("fold", k)
            break
        if amp[k] >= amplitude_limit:
            stop = ("limit", k)
            break
        if st[k - 1] and not st[k]:
            stop = ("stability", k)
            break
    k = 0 if stop is None else stop[1]
    small = slice(0, (k if stop is not None else n))
    fields.update(envelope_omega=np.asarray(om[small]), envelope_amplitude=np.asarray(amp[small]))
    if stop is None:
        msg = (
            "undetermined: the branch stopped before its stable cycle folded, lost stability or "
            f"reached amplitude_limit = {amplitude_limit:.4g} m ({stop_reason})"
        )
        return dict(outcome=UNDETERMINED, message=msg, **fields)
    kind, k = stop
    if kind == "limit":
        w = _crossing(om[k - 1], om[k], amp[k - 1], amp[k], amplitude_limit)
        fields.update(omega_limit=w)
        msg = (
            f"benign: the stable cycle grows smoothly to amplitude_limit = {amplitude_limit:.4g} m "
            f"at Ω = {w:.6g} rad/s ({w / w_th:.4f} Ω_th)"
        )
        return dict(outcome=BENIGN, message=msg, **fields)
    if kind == "fold":
        w_jump = float(fold[1])
        how = f"folds at Ω_jump = {w_jump:.6g} rad/s"
        after = fold[0]
    else:
        ev = [e for e in events if e[0] == k and e[1] in (NEIMARK_SACKER, PERIOD_DOUBLING)]
        w_jump = float(ev[0][2]) if ev else float(0.5 * (om[k - 1] + om[k]))
        how = (
            f"loses stability ({ev[0][1].replace('_', '–') if ev else 'a multiplier leaves the unit circle'}) "
            f"at Ω_jump = {w_jump:.6g} rad/s"
        )
        after = k
    a, why = _stable_amplitude_at(om, amp, st, trunc, after + 1, w_jump, stop_reason)
    fields.update(omega_jump=w_jump, jump_amplitude=a, jump_omega=w_jump)
    msg = (
        f"hard: the small stable cycle {how} ({w_jump / w_th:.4f} Ω_th) before reaching "
        f"amplitude_limit = {amplitude_limit:.4g} m; "
        + (
            f"above it the rotor jumps to a stable cycle of semi-amplitude {a:.4g} m"
            if why is None
            else f"what it jumps to: {why}; the rotor may reach the bearing wall"
        )
    )
    return dict(outcome=HARD, message=msg, **fields)


def verdict_from_branch(branch: CycleBranch, amplitude_limit: float) -> NonlinearVerdict:
    """Read the verdict off a branch continued from a Hopf point (module docstring)."""
    f = branch.folds[0] if branch.folds else None
    fields = read_verdict(
        branch.omega,
        branch.amplitude,
        branch.stable,
        np.array([o.truncation_error for o in branch.orbits]),
        None if f is None else (f.index, f.omega, f.amplitude),
        [(e.index, e.kind, e.omega) for e in branch.events if e.kind != FOLD],
        bool(branch.hopf.supercritical),
        float(branch.omega_th),
        amplitude_limit,
        branch.stop_reason,
    )
    return NonlinearVerdict(branch=branch, **fields)


def nonlinear_verdict(
    system,
    hopf_result,
    *,
    amplitude_limit: float | None = None,
    omega_range=None,
    max_points: int = 60,
    n_harmonics: int | None = None,
    wall_limit: float = 0.9,
    **continuation_options,
) -> NonlinearVerdict:
    """The global stability verdict of a design: benign, hard or subcritical (module docstring).

    **Arguments:**
    - `system`: the rotorjax system the Hopf analysis was run on; `hopf_result`: its
      `HopfResult` (`rotorjax.analysis.hopf`), with a Hopf point and a normal form.
    - `amplitude_limit` [m]: the semi-amplitude (journal 0's x relative to its housing) at which
      a supercritical whirl counts as grown (default 0.3 c_b, c_b the smallest bearing clearance).
    - `omega_range` [rad/s]: the speeds the branch may cover (default (0.3, 2)·Ω_th);
      `max_points`, `n_harmonics`, `wall_limit` and the other `continuation_options`: as in
      `continue_cycles` (harmonic balance).

    **Returns:** a `NonlinearVerdict`.

    **Raises:** `ValueError` for a bad option or a Hopf result without a Hopf point or normal
    form (as `continue_cycles`); `PeriodicOrbitError` when the first cycles cannot be found.
    """
    w_th = float(hopf_result.omega_th)
    if amplitude_limit is None:
        c = float(min(float(b.clearance) for b in system.bearings))
        amplitude_limit = DEFAULT_AMPLITUDE_LIMIT * c
    amplitude_limit = float(amplitude_limit)
    if not (np.isfinite(amplitude_limit) and amplitude_limit > 0):
        raise ValueError(
            f"amplitude_limit = {amplitude_limit!r} is invalid: must be a semi-amplitude > 0 [m]"
        )
    if omega_range is None:
        omega_range = (0.3 * w_th, 2.0 * w_th) if np.isfinite(w_th) else (1.0, 2.0)
    branch = continue_cycles(
        system,
        hopf_result,
        omega_range,
        max_points=max_points,
        n_harmonics=n_harmonics,
        wall_limit=wall_limit,
        method="harmonic_balance",
        **continuation_options,
    )
    return verdict_from_branch(branch, amplitude_limit)
