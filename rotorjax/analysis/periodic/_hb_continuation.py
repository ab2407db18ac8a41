"""Pseudo-arclength continuation of a branch of limit cycles by harmonic balance.

The unknowns Z = (c, w, p) are the scaled Fourier coefficients, w = ω/ω_ref and
Ω = Ω_ref + p·Ω_scale. A secant predictor is corrected by `optimistix.Newton` on the balance
(`rotorjax.analysis._harmonic_balance`), the integral phase condition against the previous orbit
and the pseudo-arclength condition ⟨Z − Z_pred, t⟩ = 0. Floquet multipliers come from the
Magnus integral of the state Jacobian sampled at the AFT times (`floquet="magnus"` of
`harmonic_balance`) at every point: no flow integration, and an n×n eigenproblem where Hill's
method needs a (2H+1)n one. Events (folds, period doubling, Neimark–Sacker, branch
points) are those of the shooting continuation, from the same `CycleBranch` assembly.
"""

from __future__ import annotations

import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from ... import _programs
from ._events import _branch, refine_fold
from ._harmonic_balance import (
    HBConfig,
    _aft_sampled,
    _coefficients_from_guess,
    _converged,
    _phase,
    _unpack,
    balance_and_truncation,
    derivative,
    magnus_monodromy,
    orbit_from_coefficients,
)
from ._orbit import (
    COLLAPSED,
    CONVERGED,
    FLOW_FAILED,
    NOT_CONVERGED,
    STATUS_MESSAGES,
    PeriodicOrbitError,
)
from ._steps import STEP_CONTROL, StepControl


class CycleAnalysis(eqx.Module):
    """What `hb_arclength` measures at its solution: the truncation error (as
    `truncation_error`), and the Floquet multipliers and monodromy (scaled units) by the Magnus
    integral of the state Jacobian sampled at the AFT times. The samples are Newton's aux, which
    carries no derivative: `harmonic_balance(floquet="magnus")` gives multipliers to
    differentiate."""

    truncation_error: jax.Array
    multipliers: jax.Array
    monodromy: jax.Array


@_programs.jit
def hb_arclength(problem, Z_pred, tangent, C_prev, ref, cfg: HBConfig):
    """Newton on (c, w, p): the balance at Ω(p), the phase against C_prev and the arclength.
    Returns `(z, ok, residual, Newton steps, CycleAnalysis)`.

    The cycle's analysis costs no film pass of its own. Newton's last linearisation sampled the
    state Jacobian at the AFT times of its last iterate (`_aft_sampled`, the equations' aux),
    one update (below √newton_tol / 10, `HBConfig.newton`) from the solution: the Magnus
    multipliers are made of those samples (on the Jeffcott branches they move by < 1e-7 from
    the samples at the solution, below the Magnus method's own error against Hill's). One pass
    of f over the 2N-point grid gives both the residual at the solution (its even points are the
    N AFT times) and the truncation error.

    Newton, not Chord: a chord corrector halves the branch's time, but its iteration count (5–12
    where Newton takes 3–5, growing with the step) does not map onto the Newton-count rule of
    `StepControl`, and with a count threshold the branches came out shorter than Newton's
    (benchmarks/README.md, periodic orbits)."""
    omega_ref, whirl_ref, omega_scale = ref
    H = cfg.n_harmonics
    n = C_prev.shape[1]

    def unpack(z):
        C, w = _unpack(z, H, n)
        return C, w, omega_ref + z[-1] * omega_scale

    def equations(z, C, r):
        """The balance r, the phase against C_prev and the arclength, as one vector."""
        arc = jnp.sum((z - Z_pred) * tangent)
        return jnp.concatenate([r.reshape(-1), _phase(C - C_prev, C_prev)[None], arc[None]])

    def G(z, args):
        C, w, om = unpack(z)
        F, J = _aft_sampled(C, problem, om, n_time=cfg.n_time)
        return equations(z, C, w * derivative(C) - F / whirl_ref), J

    sol = optx.root_find(
        G,
        cfg.newton(),
        Z_pred,
        has_aux=True,
        max_steps=cfg.max_newton,
        throw=False,
    )
    z = sol.value
    C, w, om = unpack(z)
    r, trunc = balance_and_truncation(problem, C, w, om, whirl_ref, cfg.n_time)
    res = jnp.max(jnp.abs(equations(z, C, r)))
    ok = _converged(z, res, cfg)
    Phi = magnus_monodromy(sol.aux, 2 * jnp.pi / (w * whirl_ref))
    analysis = CycleAnalysis(trunc, jnp.linalg.eigvals(Phi), Phi)
    return z, ok, res, sol.stats["num_steps"], analysis


def _reference(*xs):
    """The (Ω_ref, ω_ref, Ω_scale) of `hb_arclength` as strongly typed float arrays, so that every
    caller (Python or NumPy floats) hits the same compiled program."""
    return tuple(jnp.asarray(float(x), dtype=jnp.result_type(float)) for x in xs)


def _pack(o, H, ref):
    omega_ref, whirl_ref, omega_scale = (float(x) for x in ref)
    C = np.asarray(o.harmonics)
    w = 2 * np.pi / o.period / whirl_ref
    return np.concatenate([C.reshape(-1), [w, (o.omega - omega_ref) / omega_scale]])


def continue_cycles_hb(
    problem,
    o1,
    o2,
    lo,
    hi,
    *,
    omega_th,
    hopf_result,
    max_points,
    ds_max,
    omega_scale,
    wall_limit,
    hb: HBConfig,
    truncation_tol,
    control: StepControl = STEP_CONTROL,
):
    """The branch from two converged HB orbits o1, o2 (see `continue_cycles`)."""
    H, n = hb.n_harmonics, problem.n
    omega_ref = o1.omega
    whirl_ref = 2 * np.pi / o1.period
    if omega_scale is None:
        omega_scale = 0.1 * abs(omega_ref) if problem.system is not None else 1.0
    omega_scale = float(omega_scale)
    if not omega_scale > 0:
        raise ValueError(f"omega_scale = {omega_scale!r} is invalid: must be > 0")
    ref = _reference(omega_ref, whirl_ref, omega_scale)

    def finish(z, ok, res, steps, analysis, floquet="magnus"):
        C, w = _unpack(jnp.asarray(z), H, n)
        om = omega_ref + float(z[-1]) * omega_scale
        return orbit_from_coefficients(
            problem, om, C, float(w), whirl_ref, ok, res, steps, hb, floquet, None, {}, analysis
        )

    orbits = [o1, o2]
    Zs = [_pack(o1, H, ref), _pack(o2, H, ref)]
    ds0 = float(np.linalg.norm(Zs[1] - Zs[0]))
    ds_max = control.max_factor * ds0 if ds_max is None else float(ds_max)
    ds_min = ds0 * control.min_fraction
    ds = ds0
    newton = o1.stats["newton_steps"] + o2.stats["newton_steps"]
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
        t = Zs[-1] - Zs[-2]
        t = t / np.linalg.norm(t)
        Z_pred = Zs[-1] + ds * t
        C_prev = jnp.asarray(orbits[-1].harmonics)
        z, ok, res, steps, analysis = hb_arclength(
            problem, jnp.asarray(Z_pred), jnp.asarray(t), C_prev, ref, hb
        )
        steps = int(steps)
        newton += steps
        z = np.asarray(z)
        o = None
        # a corrector that moved further than the step itself has jumped (to another branch)
        ok = bool(ok) and float(np.linalg.norm(z - Z_pred)) <= ds
        if ok:
            o = finish(z, ok, res, steps, analysis)
            if o.status == COLLAPSED:
                stop = f"the branch returned to an equilibrium at Ω = {o.omega:.6g} rad/s"
                break
            if o.status != CONVERGED:
                last_fail = o.message
                o = None
        else:
            last_fail = STATUS_MESSAGES[NOT_CONVERGED if np.isfinite(float(res)) else FLOW_FAILED]
        if o is None:
            rejected += 1
            ds *= control.shrink
            if ds < ds_min:
                stop = (
                    f"the corrector failed at the smallest step after Ω = {orbits[-1].omega:.6g} "
                    f"rad/s ({last_fail}; last orbit's ε_rub = {orbits[-1].max_rub:.4g})"
                )
                break
            continue
        if not lo <= o.omega <= hi:
            stop = f"Ω left omega_range = ({lo:.6g}, {hi:.6g}) rad/s"
            break
        if o.amplitude < 0.5 * abs(orbits[0].amplitude):
            stop = f"the branch returned to an equilibrium near Ω = {o.omega:.6g} rad/s"
            break
        orbits.append(o)
        Zs.append(z)
        if steps <= control.easy_newton:
            ds = min(control.grow * ds, ds_max)

    stats = dict(points=len(orbits), newton_steps=int(newton), flow_evaluations=0)
    stats["rejected_steps"] = int(rejected)
    trunc = np.array([o.truncation_error for o in orbits])
    stats["max_truncation_error"] = float(np.nanmax(trunc))
    stats["n_harmonics"] = H
    if stats["max_truncation_error"] > truncation_tol:
        k = int(np.nanargmax(trunc))
        warnings.warn(
            f"continue_cycles: harmonic-balance truncation error {trunc[k]:.3g} > "
            f"truncation_tol = {truncation_tol:g} at Ω = {orbits[k].omega:.6g} (ε_rub "
            f"{orbits[k].max_rub:.3g}) with n_harmonics = {H}: raise n_harmonics",
            stacklevel=4,
        )

    def refine(s, k, stats):
        def correct(z_pred, t, base):
            z, ok, res, steps, _ = hb_arclength(
                problem, jnp.asarray(z_pred), jnp.asarray(t), jnp.asarray(base.harmonics), ref, hb
            )
            stats["newton_steps"] += int(steps)
            if not bool(ok):
                return None
            z = np.asarray(z)
            # the fit needs Ω and the amplitude only
            o = finish(z, ok, res, steps, None, floquet=None)
            return None if o.status != CONVERGED else (z, o)

        return refine_fold(s, Zs, orbits, k, np.linalg.norm, correct)

    return _branch(orbits, Zs, None, omega_th, hopf_result, stop, wall, refine, stats)


def pinned_unknowns(C0):
    """The unknowns (C0, w = 1, p = 0) of `hb_arclength` at a guess's coefficients C0, and the
    tangent that pins the amplitude: the guess's oscillating coefficients, normalised."""
    Z = jnp.concatenate([C0.reshape(-1), jnp.array([1.0, 0.0], C0.dtype)])
    t = jnp.concatenate([jnp.zeros_like(C0[:1]), C0[1:]]).reshape(-1)
    t = jnp.concatenate([t / jnp.linalg.norm(t), jnp.zeros(2, C0.dtype)])
    return Z, t


def pinned_start(problem, guess, omega, hb: HBConfig):
    """A first cycle of the branch from a guess near the Hopf point, with its amplitude pinned
    instead of its speed: the corrector of `hb_arclength` with the tangent along the guess's
    oscillating coefficients, so Ω is free and the projection of the cycle on the guess's shape
    is held. A fixed-Ω solve from a small normal-form guess can collapse onto the equilibrium
    (the zero-amplitude solution satisfies the balance too); this one cannot."""
    C0, w0 = _coefficients_from_guess(problem, guess, omega, hb.n_harmonics)
    scale = 0.1 * abs(omega) if problem.system is not None else 1.0
    ref = _reference(omega, w0, scale)
    Z, t = pinned_unknowns(jnp.asarray(C0))
    z, ok, res, steps, analysis = hb_arclength(problem, Z, t, jnp.asarray(C0), ref, hb)
    z = np.asarray(z)
    C, w = _unpack(jnp.asarray(z), hb.n_harmonics, problem.n)
    om = float(omega) + float(z[-1]) * scale
    o = orbit_from_coefficients(
        problem, om, C, float(w), float(w0), ok, res, steps, hb, "magnus", None, {}, analysis
    )
    if not o.converged:
        raise PeriodicOrbitError(
            f"continue_cycles: the first cycle near Ω = {float(omega):.6g} (amplitude pinned to "
            f"the normal form's): {o.message} (Newton steps {int(steps)}, "
            f"residual {o.residual:.3g}, n_harmonics {hb.n_harmonics})",
            o.status,
        )
    return o
