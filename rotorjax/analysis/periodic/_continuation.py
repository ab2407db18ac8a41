"""Pseudo-arclength continuation of the branch of limit cycles born at a Hopf point, by harmonic
balance (default) or by shooting."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import jax.numpy as jnp
import numpy as np

from ...system._base import AbstractSystem
from ._events import CycleBranch, _branch, refine_fold
from ._harmonic_balance import (
    DEFAULT_HARMONICS,
    DEFAULT_NEWTON_TOL,
    DEFAULT_TRUNCATION_TOL,
    harmonic_balance,
    hb_config,
)
from ._hb_continuation import continue_cycles_hb, pinned_start
from ._orbit import (
    COLLAPSED,
    CONVERGED,
    DEFAULT_RTOL,
    FLOW_FAILED,
    NOT_CONVERGED,
    STATUS_MESSAGES,
    PeriodicOrbit,
    VectorField,
    _problem,
)
from ._shooting import _config, _finish, _guess_size, _solve_arclength, periodic_orbit
from ._steps import STEP_CONTROL

if TYPE_CHECKING:
    import diffrax


def continue_cycles(
    system,
    start,
    omega_range,
    *,
    max_points: int = 40,
    first_amplitude: float | None = None,
    direction: float | None = None,
    ds_max: float | None = None,
    omega_scale: float | None = None,
    wall_limit: float = 0.9,
    n_segments: int = 1,
    solver: diffrax.AbstractSolver | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float | None = None,
    newton_tol: float | None = None,
    max_newton: int = 12,
    max_steps: int = 20_000,
    n_save: int = 128,
    measure: Callable | None = None,
    method: str = "harmonic_balance",
    n_harmonics: int | None = None,
    n_time: int | None = None,
    truncation_tol: float | None = None,
) -> CycleBranch:
    """Continue the branch of limit cycles born at a Hopf point (pseudo-arclength, with Floquet
    stability and bifurcation detection along it).

    **Method.** `method="harmonic_balance"` (default): every cycle is a harmonic-balance solution
    (`rotorjax.analysis.harmonic_balance`, `n_harmonics` H (default 12), `n_time` AFT points
    (default 4H)), the corrector is Newton on the Fourier coefficients, frequency and Ω, and the
    Floquet multipliers come from the Magnus integral of the sampled state Jacobian
    (`harmonic_balance(floquet="magnus")`: no flow integration); the largest truncation error
    along the branch is in `stats["max_truncation_error"]`, with a warning above
    `truncation_tol` (default 1e-5). `method="shooting"`: every cycle is a shooting solution
    (`periodic_orbit`; `n_segments`, `solver`, `rtol`, `atol`, `max_steps`, `n_save` apply) with
    the monodromy by autodiff through diffrax. The rest of this docstring holds for both (for
    harmonic balance, the unknowns below are the coefficients instead of segment starts).

    **Start.** From a `HopfResult` (`rotorjax.analysis.hopf`): the first two cycles are solved at
    the speeds where the normal form (Eqs. 38–42) predicts journal semi-amplitudes of
    `first_amplitude` (default 0.05 c_b) and 1.5× that, with `HopfResult.state` as the guess, on
    the side of Ω_th where the cycle exists (Ω < Ω_th for a subcritical design). From a
    `PeriodicOrbit`: the second cycle is solved at Ω + `direction`·`omega_scale`·0.01.

    **Continuation.** The unknowns Y = (U, τ, p) (scaled segment starts, T = τ·T_1,
    Ω = Ω_1 + p·`omega_scale`) follow a secant predictor and a Newton corrector on the shooting
    equations, the phase condition against the previous orbit and the pseudo-arclength condition
    ⟨Y − Y_pred, t⟩ = 0. The step starts at the distance between the first two cycles, doubles
    down on failure and grows ×1.5 after an easy correction, up to `ds_max` (default 5× the first
    step). After each point, the monodromy matrix by autodiff gives the multipliers.

    **Detection.** A fold of cycles where Ω turns back along the branch (a multiplier through +1),
    located by a cubic fit of Ω along the arclength; period doubling (a real multiplier through
    −1) and Neimark–Sacker (a complex pair through |μ| = 1) from the count of unstable
    multipliers. **Stops** when Ω leaves `omega_range`, when an orbit's film-based eccentricity
    ratio reaches `wall_limit` (the approach to the bearing wall: reported in `stop_reason` and
    `reached_wall`), when the corrector fails at the smallest step, when the amplitude falls back
    to the first point's half (the branch returns to an equilibrium), or after `max_points`.

    **Arguments:** `system` (as in `periodic_orbit`); `start`; `omega_range=(lo, hi)` [rad/s];
    `omega_scale` (default 0.1·Ω_1 for a rotor system, 1 for a `VectorField`); the solver options
    of `periodic_orbit`; `measure`.

    **Returns:** a `CycleBranch`.

    **Raises:** `ValueError` when the speed range holds no branch (the Hopf point outside it, or
    the cycle's side of Ω_th empty), when the Hopf result has no Hopf point, for bad options;
    `PeriodicOrbitError` when the first cycles cannot be found.
    """
    from .._hopf import HopfResult

    if method not in ("harmonic_balance", "shooting"):
        raise ValueError(
            f"method = {method!r} is invalid: must be 'harmonic_balance' or 'shooting'"
        )
    if callable(system) and not isinstance(system, (AbstractSystem, VectorField)):
        system = VectorField(system, _guess_size(start))
    problem = _problem(system, measure)
    try:
        lo, hi = (float(x) for x in omega_range)
    except (TypeError, ValueError):
        raise ValueError(f"omega_range = {omega_range!r} is invalid: must be (lo, hi)") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"omega_range = {omega_range!r} is invalid: must be (lo, hi), lo < hi")
    wall_limit = float(wall_limit)
    if not 0 < wall_limit <= 1:
        raise ValueError(f"wall_limit = {wall_limit!r} is invalid: must lie in (0, 1]")
    if int(max_points) < 3:
        raise ValueError(f"max_points = {max_points!r} is invalid: must be an integer >= 3")
    cfg = _config(solver, rtol, atol, max_steps, n_segments, newton_tol, max_newton)
    kw = dict(
        n_segments=n_segments,
        solver=solver,
        rtol=rtol,
        atol=atol,
        newton_tol=newton_tol,
        max_newton=max_newton,
        max_steps=max_steps,
        n_save=n_save,
        measure=measure,
    )

    def hb_opts():
        return dict(
            n_harmonics=n_harmonics,
            n_time=n_time,
            truncation_tol=truncation_tol,
            measure=measure,
            max_newton=max_newton,
            max_points=max_points,
            ds_max=ds_max,
            omega_scale=omega_scale,
            wall_limit=wall_limit,
        )

    hopf_result = None
    omega_th = float("nan")
    if isinstance(start, HopfResult):
        hopf_result = start
        if not bool(start.threshold.found):
            raise ValueError(
                "start is invalid: the HopfResult has no Hopf point "
                f"({start.threshold.message}); no branch of cycles to continue"
            )
        if int(start.coefficients.status) != 0 or not np.isfinite(float(start.mu2)):
            raise ValueError(
                "start is invalid: the HopfResult has a Hopf point but no normal form "
                f"(coefficient status {int(start.coefficients.status)}, μ2 = "
                f"{float(start.mu2):.6g}): no prediction to start the branch of cycles from"
            )
        omega_th = float(start.omega_th)
        side = 1.0 if float(start.mu2) > 0 else -1.0
        if not lo < omega_th < hi:
            raise ValueError(
                f"omega_range = ({lo:.6g}, {hi:.6g}) rad/s is invalid: it does not contain the "
                f"Hopf point Ω_th = {omega_th:.6g} rad/s, where the branch of cycles starts"
            )
        c = float(np.min([float(b.clearance) for b in start.system.bearings]))
        a_target = 0.05 * c if first_amplitude is None else float(first_amplitude)
        a_ref = float(np.max(np.asarray(start.journal_amplitude(omega_th * (1 + side * 0.01)))))
        d1 = 0.01 * (a_target / a_ref) ** 2
        edge = (hi / omega_th - 1) if side > 0 else (1 - lo / omega_th)
        if 2.25 * d1 >= edge:
            raise ValueError(
                f"omega_range = ({lo:.6g}, {hi:.6g}) rad/s is invalid: the cycles exist for "
                f"Ω {'>' if side > 0 else '<'} Ω_th = {omega_th:.6g} rad/s, and the range ends "
                f"before the first cycle of semi-amplitude {a_target:.3g} (needs "
                f"|Ω/Ω_th − 1| > {2.25 * d1:.3g}); widen it or lower first_amplitude"
            )
        om1 = omega_th * (1 + side * d1)
        om2 = omega_th * (1 + side * 2.25 * d1)
        if method == "harmonic_balance":
            return _continue_hb(
                system, problem, start, start, om1, om2, lo, hi, omega_th, start, hb_opts()
            )
        o1 = periodic_orbit(system, om1, start, **kw)
        o2 = periodic_orbit(system, om2, start, **kw)
    elif isinstance(start, PeriodicOrbit):
        if direction is None or float(direction) == 0:
            raise ValueError(
                "direction is required when start is a PeriodicOrbit: +1 (increasing Ω) or −1"
            )
        o1 = start
        if not lo <= o1.omega <= hi:
            raise ValueError(
                f"omega_range = ({lo:.6g}, {hi:.6g}) is invalid: it does not contain the start "
                f"orbit's Ω = {o1.omega:.6g}"
            )
        sc0 = (
            (0.1 * abs(o1.omega) if problem.system is not None else 1.0)
            if omega_scale is None
            else float(omega_scale)
        )
        om2 = o1.omega + np.sign(float(direction)) * 0.01 * sc0
        if method == "harmonic_balance":
            return _continue_hb(
                system, problem, o1, None, o1.omega, om2, lo, hi, omega_th, None, hb_opts()
            )
        o2 = periodic_orbit(system, om2, o1, **kw)
    else:
        raise ValueError(f"start = {start!r} is invalid: must be a HopfResult or a PeriodicOrbit")
    if o1.stats["n_segments"] != cfg.n_segments:
        o1 = periodic_orbit(system, o1.omega, o1, **kw)

    # --- pseudo-arclength -----------------------------------------------------------------
    m, n = cfg.n_segments, problem.n
    T_ref, om_ref = o1.period, o1.omega
    if omega_scale is None:
        omega_scale = 0.1 * abs(om_ref) if problem.system is not None else 1.0
    omega_scale = float(omega_scale)
    if not omega_scale > 0:
        raise ValueError(f"omega_scale = {omega_scale!r} is invalid: must be > 0")
    weights = np.concatenate([np.full(m * n, 1.0 / m), [1.0, 1.0]])
    ref = (jnp.asarray(T_ref), jnp.asarray(om_ref), jnp.asarray(omega_scale))

    def pack(o):
        return np.concatenate(
            [
                np.asarray(o.segment_states).reshape(-1),
                [o.period / T_ref, (o.omega - om_ref) / omega_scale],
            ]
        )

    def wnorm(x):
        return float(np.sqrt(np.sum(weights * x * x)))

    orbits = [o1, o2]
    Ys = [pack(o1), pack(o2)]
    ds0 = wnorm(Ys[1] - Ys[0])
    ds_max = STEP_CONTROL.max_factor * ds0 if ds_max is None else float(ds_max)
    ds_min = ds0 * STEP_CONTROL.min_fraction
    ds = ds0
    newton_steps = o1.stats["newton_steps"] + o2.stats["newton_steps"]
    flows = o1.stats["flow_evaluations"] + o2.stats["flow_evaluations"]
    rejected = 0
    stop, wall = f"max_points = {max_points} reached", False
    last_fail = None
    while len(orbits) < int(max_points):
        if orbits[-1].max_rub >= wall_limit:
            stop = (
                f"approached the bearing wall: film-based eccentricity ratio "
                f"{orbits[-1].max_rub:.4g} >= wall_limit = {wall_limit:g} at Ω = "
                f"{orbits[-1].omega:.6g} rad/s"
            )
            wall = True
            break
        t = Ys[-1] - Ys[-2]
        t = t / wnorm(t)
        Y_pred = Ys[-1] + ds * t
        prev = orbits[-1]
        y, ok, res, steps = _solve_arclength(
            problem,
            jnp.asarray(Y_pred),
            jnp.asarray(t),
            jnp.asarray(weights),
            jnp.asarray(prev.segment_states),
            jnp.asarray(prev.omega),
            ref,
            cfg,
        )
        steps = int(steps)
        newton_steps += steps
        flows += 2 * steps * m
        y = np.asarray(y)
        o = None
        # a corrector that moved further than the step itself has jumped (to another branch)
        ok = bool(ok) and wnorm(y - Y_pred) <= ds
        if ok:
            U = jnp.asarray(y[:-2].reshape(m, n))
            T = y[-2] * T_ref
            om = om_ref + y[-1] * omega_scale
            o = _finish(problem, om, U, T, ok, res, steps, cfg, int(n_save), 0)
            flows += m
            if o.status == COLLAPSED:
                stop = f"the branch returned to an equilibrium at Ω = {om:.6g} rad/s"
                break
            if o.status != CONVERGED:
                last_fail = o.message
                o = None
        else:
            last_fail = STATUS_MESSAGES[
                FLOW_FAILED if not np.isfinite(float(res)) else NOT_CONVERGED
            ]
        if o is None:
            rejected += 1
            ds *= STEP_CONTROL.shrink
            if ds < ds_min:
                r = orbits[-1].max_rub
                stop = (
                    f"the corrector failed at the smallest step after Ω = {orbits[-1].omega:.6g} "
                    f"rad/s ({last_fail})"
                )
                if problem.system is not None:
                    stop += f"; the last orbit's ε_rub = {r:.4g}"
                    wall = r >= wall_limit
                break
            continue
        if not lo <= o.omega <= hi:
            stop = f"Ω left omega_range = ({lo:.6g}, {hi:.6g}) rad/s"
            break
        if o.amplitude < 0.5 * abs(orbits[0].amplitude):
            stop = f"the branch returned to an equilibrium near Ω = {o.omega:.6g} rad/s"
            break
        orbits.append(o)
        Ys.append(y)
        if steps <= STEP_CONTROL.easy_newton:
            ds = min(STEP_CONTROL.grow * ds, ds_max)

    def refine(s, k, stats):
        correct = _shooting_corrector(problem, cfg, weights, ref, int(n_save), stats)
        return refine_fold(s, Ys, orbits, k, wnorm, correct)

    return _branch(
        orbits,
        Ys,
        weights,
        omega_th,
        hopf_result,
        stop,
        wall,
        refine,
        dict(
            points=len(orbits),
            newton_steps=int(newton_steps),
            flow_evaluations=int(flows),
            rejected_steps=int(rejected),
        ),
    )


def _continue_hb(system, problem, guess1, guess2, om1, om2, lo, hi, omega_th, hopf_result, opts):
    """`continue_cycles(method="harmonic_balance")` from its first two speeds."""
    H = DEFAULT_HARMONICS if opts["n_harmonics"] is None else opts["n_harmonics"]
    tol = DEFAULT_TRUNCATION_TOL if opts["truncation_tol"] is None else opts["truncation_tol"]
    kw = dict(
        n_harmonics=H,
        n_time=opts["n_time"],
        measure=opts["measure"],
        max_newton=max(int(opts["max_newton"]), 1),
        floquet="magnus",
        truncation_tol=np.inf,
    )
    hb = hb_config(H, opts["n_time"], DEFAULT_NEWTON_TOL, kw["max_newton"])
    if guess2 is None:  # from an orbit: solve it by harmonic balance, then the next speed
        o1 = harmonic_balance(system, om1, guess1, **kw)
        o2 = harmonic_balance(system, om2, o1, **kw)
    else:  # from the Hopf point's prediction: amplitude-pinned first cycles
        o1 = pinned_start(problem, guess1, om1, hb)
        o2 = pinned_start(problem, guess2, om2, hb)
    return continue_cycles_hb(
        problem,
        o1,
        o2,
        lo,
        hi,
        omega_th=omega_th,
        hopf_result=hopf_result,
        max_points=int(opts["max_points"]),
        ds_max=opts["ds_max"],
        omega_scale=opts["omega_scale"],
        wall_limit=opts["wall_limit"],
        hb=hb,
        truncation_tol=float(tol),
    )


def _shooting_corrector(problem, cfg, weights, ref, n_save, stats):
    """The shooting arclength corrector for `refine_fold`: (y, orbit) or None."""
    T_ref, om_ref, omega_scale = (float(x) for x in ref)
    m, n = cfg.n_segments, problem.n

    def correct(y_pred, t, base):
        y, ok, res, steps = _solve_arclength(
            problem,
            jnp.asarray(y_pred),
            jnp.asarray(t),
            jnp.asarray(weights),
            jnp.asarray(base.segment_states),
            jnp.asarray(base.omega),
            tuple(jnp.asarray(x) for x in ref),
            cfg,
        )
        stats["newton_steps"] += int(steps)
        stats["flow_evaluations"] += 2 * int(steps) * m + m
        if not bool(ok):
            return None
        y = np.asarray(y)
        U = jnp.asarray(y[:-2].reshape(m, n))
        o = _finish(
            problem, om_ref + y[-1] * omega_scale, U, y[-2] * T_ref, ok, res, steps, cfg, n_save, 0
        )
        return None if o.status != CONVERGED else (y, o)

    return correct
