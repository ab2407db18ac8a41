"""Periodic orbits by shooting, with Floquet multipliers from autodiff through the flow.

**Method (and why shooting).** A periodic orbit of the autonomous system ẋ = f(x, Ω) is a state
x0 and a period T with φ_T(x0) = x0. rotorjax solves it by (multiple) shooting:
- the unknowns are m segment starts U_0 … U_{m−1} (on the scaled state u = q/s of
  `rotorjax.analysis.simulate`: positions in c_b, velocities in √(g c_b)) and the period;
- time is normalised, s = t/T ∈ [0, 1], so the period enters the vector field as a factor,
  du/ds = T f(u), and each segment is one `diffrax.diffeqsolve` over 1/m;
- the equations are continuity φ_{T/m}(U_i) − U_{i+1 mod m} = 0 (m·n equations) and the Poincaré
  phase condition ⟨U_0 − u_ref, f(u_ref)⟩ = 0 (u_ref: the guess, or the previous orbit of a
  branch), which removes the freedom to shift the orbit in time;
- `optimistix.Newton` solves them; its Jacobian comes from forward-mode autodiff through the
  solver (`diffrax.ForwardMode`), i.e. the exact derivative of the discrete flow map.

Shooting was chosen over collocation because the bearing forces are the expensive part and an
adaptive Runge–Kutta flow puts its evaluations where the orbit needs them; the unknowns stay
m·n + 1 (n = 8 for a Jeffcott rotor) instead of a collocation mesh's N·n. Single shooting
(m = 1) is the default: the rotor cycles continued from a Hopf point have multipliers of order
e^{βT} with |β|T ≲ a few. For a strongly unstable cycle (a multiplier ≳ 10³), use
`n_segments` > 1: each segment then only amplifies errors by the m-th root.

**Floquet multipliers.** The monodromy matrix M = ∂φ_T/∂x0 is the product of the segment
Jacobians, each from `jax.jacfwd` through the flow (n tangents). Its eigenvalues are the Floquet
multipliers; one is 1 (the phase direction, f(x0) is an eigenvector) up to the integration error.
The orbit is stable when every other multiplier lies inside the unit circle.

**Vector fields.** Every function here takes a rotorjax system (`AbstractSystem`, balanced, at
constant speed Ω [rad/s]), a `VectorField`, or a plain callable `fn(x, omega) -> ẋ` (wrapped
in a `VectorField` with unit scale); the last two let the same code run on textbook normal
forms. For a system the journal must stay inside its bearing: a state at or beyond the shell
makes the flow fail (as in `simulate`), and the orbit reports it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from ... import _programs
from ...system._base import AbstractSystem
from ._orbit import (
    DEFAULT_N_SAVE,
    DEFAULT_RTOL,
    PeriodicOrbit,
    PeriodicOrbitError,
    VectorField,
    _problem,
    _semi_amplitude,
    orbit_status,
)

if TYPE_CHECKING:  # diffrax is imported where a flow runs: `import rotorjax` skips it
    import diffrax


class _Config(eqx.Module):
    solver: diffrax.AbstractSolver = eqx.field(static=True)
    rtol: float = eqx.field(static=True)
    atol: float = eqx.field(static=True)
    max_steps: int = eqx.field(static=True)
    n_segments: int = eqx.field(static=True)
    newton_tol: float = eqx.field(static=True)
    max_newton: int = eqx.field(static=True)


def _flow(problem, u0, duration, omega, cfg, ts=None):
    """u(duration) from u0 (and u at the normalised times `ts` ⊂ [0, 1] when given): one
    `diffeqsolve` in normalised time s ∈ [0, 1], du/ds = duration·f(u). NaN when it fails."""
    import diffrax

    def vf(s, u, args):
        return duration * problem.rhs(u, omega)

    saveat = diffrax.SaveAt(t1=True) if ts is None else diffrax.SaveAt(ts=ts, t1=True)
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(vf),
        cfg.solver,
        0.0,
        1.0,
        None,
        u0,
        saveat=saveat,
        stepsize_controller=diffrax.PIDController(
            rtol=cfg.rtol, atol=cfg.atol, pcoeff=0.2, icoeff=0.4
        ),
        adjoint=diffrax.ForwardMode(),
        max_steps=cfg.max_steps,
        throw=False,
    )
    ok = sol.result == diffrax.RESULTS.successful
    ys = jnp.where(ok, sol.ys, jnp.nan)
    if ts is None:
        return ys[-1]
    return ys[-1], ys[:-1]


def _shoot(problem, U, T, omega, cfg):
    """Continuity residuals φ_{T/m}(U_i) − U_{i+1}, shape (m·n,)."""
    ends = jax.vmap(lambda u: _flow(problem, u, T / cfg.n_segments, omega, cfg))(U)
    return (ends - jnp.roll(U, -1, axis=0)).reshape(-1)


def _phase(problem, U, u_ref, f_ref):
    return jnp.dot(U[0] - u_ref, f_ref)


def _unit_field(problem, u, omega):
    f = problem.rhs(u, omega)
    return f / jnp.linalg.norm(f)


def _solve_fixed(problem, omega, U0, T_ref, cfg):
    """Newton on (U, τ) at fixed Ω, T = τ·T_ref, phase reference U0[0]: the arclength solve with
    the tangent along Ω alone (its condition then pins Ω), so both share one compiled solve."""
    m, n = U0.shape
    scale = jnp.maximum(jnp.abs(omega), 1.0)
    Y0 = jnp.concatenate([U0.reshape(-1), jnp.ones((2,), U0.dtype)])
    tangent = jnp.zeros_like(Y0).at[-1].set(1.0)
    weights = jnp.ones_like(Y0)
    ref = (T_ref, omega - scale, scale)
    y, ok, res, steps = _solve_arclength(problem, Y0, tangent, weights, U0, omega, ref, cfg)
    return y[:-2].reshape(m, n), y[-2] * T_ref, ok, res, steps


@_programs.jit
def _solve_arclength(problem, Y_pred, tangent, weights, U_prev, omega_prev, ref, cfg):
    """Newton on (U, τ, p), with Ω = Ω_ref + p·Ω_scale and T = τ·T_ref, and the pseudo-arclength
    condition ⟨Y − Y_pred, t⟩_w = 0; phase reference the previous orbit."""
    T_ref, omega_ref, omega_scale = ref
    m, n = U_prev.shape
    u_ref = U_prev[0]
    f_ref = _unit_field(problem, u_ref, omega_prev)

    def G(y, args):
        U = y[:-2].reshape(m, n)
        T = y[-2] * T_ref
        om = omega_ref + y[-1] * omega_scale
        arc = jnp.sum(weights * (y - Y_pred) * tangent)
        return jnp.concatenate(
            [_shoot(problem, U, T, om, cfg), _phase(problem, U, u_ref, f_ref)[None], arc[None]]
        )

    sol = optx.root_find(
        G,
        optx.Newton(rtol=cfg.newton_tol, atol=cfg.newton_tol),
        Y_pred,
        max_steps=cfg.max_newton,
        throw=False,
    )
    y = sol.value
    res = jnp.max(jnp.abs(G(y, None)))
    ok = (sol.result == optx.RESULTS.successful) & jnp.all(jnp.isfinite(y))
    return y, ok, res, sol.stats["num_steps"]


@_programs.jit
def _analyse(problem, U, T, omega, cfg, n_save):
    """Monodromy (scaled coordinates) by `jax.jacfwd` through each segment, and the orbit sampled
    at `n_save` times per period."""
    m = cfg.n_segments
    per = max(n_save // m, 2)
    ts = jnp.linspace(0.0, 1.0, per + 1)[:-1]

    def seg(u):
        end, samples = _flow(problem, u, T / m, omega, cfg, ts)
        return end, samples

    def jac(u):
        return jax.jacfwd(seg, has_aux=True)(u)

    Ms, samples = jax.vmap(jac)(U)
    M = Ms[0]
    for i in range(1, m):
        M = Ms[i] @ M
    us = samples.reshape(m * per, -1)
    times = (jnp.arange(m)[:, None] + ts[None, :]).reshape(-1) * (T / m)
    qs = us * problem.scale
    signal = jax.vmap(problem.amplitude_signal)(qs)
    rub = jax.vmap(problem.rub)(qs)
    return M, times, qs, signal, rub


def _config(solver, rtol, atol, max_steps, n_segments, newton_tol, max_newton):
    import diffrax

    n_segments = int(n_segments)
    if n_segments < 1:
        raise ValueError(f"n_segments = {n_segments!r} is invalid: must be an integer >= 1")
    rtol = float(rtol)
    if not rtol > 0:
        raise ValueError(f"rtol = {rtol!r} is invalid: must be > 0")
    atol = rtol * 1e-2 if atol is None else float(atol)
    if not atol > 0:
        raise ValueError(f"atol = {atol!r} is invalid: must be > 0")
    newton_tol = 100 * rtol if newton_tol is None else float(newton_tol)
    return _Config(
        solver=diffrax.Tsit5() if solver is None else solver,
        rtol=rtol,
        atol=atol,
        max_steps=int(max_steps),
        n_segments=n_segments,
        newton_tol=newton_tol,
        max_newton=int(max_newton),
    )


def _segment_guess(problem, guess, omega, cfg):
    """Scaled segment starts U (m, n) and the period guess T [s] from `guess`."""
    from .._hopf import HopfResult

    m, n = cfg.n_segments, problem.n
    if isinstance(guess, PeriodicOrbit):
        T = float(guess.period)
        idx = np.round(np.arange(m) * (len(guess.ts) / m)).astype(int)
        U = np.asarray(guess.orbit)[idx] / np.asarray(problem.scale)
        return jnp.asarray(U), T
    if isinstance(guess, HopfResult):
        T = float(guess.period(omega))
        t = np.arange(m) * T / m
        return jnp.asarray(np.asarray(guess.state(omega, t)) / np.asarray(problem.scale)), T
    try:
        q0, T = guess
    except (TypeError, ValueError):
        raise ValueError(
            f"guess = {guess!r} is invalid: must be (q0, period), a PeriodicOrbit or a HopfResult"
        ) from None
    q0 = jnp.asarray(q0, jnp.result_type(float))
    T = float(T)
    if q0.shape != (n,) or not bool(jnp.all(jnp.isfinite(q0))):
        raise ValueError(
            f"guess state has shape {q0.shape}: must be {n} finite numbers (the state at t = 0)"
        )
    if not (T > 0 and np.isfinite(T)):
        raise ValueError(f"guess period = {T!r} is invalid: must be > 0 [s]")
    u0 = q0 / problem.scale
    if problem.system is not None and not bool(problem.rub(q0) < 1.0):
        raise ValueError(
            "guess state is invalid: a journal is at or outside its bearing clearance "
            f"(ε_rub = {float(problem.rub(q0)):.4g} must be < 1)"
        )
    if m == 1:
        return u0[None, :], T
    ts = jnp.arange(1, m) / m
    _, samples = _flow(problem, u0, T, omega, cfg, ts)
    return jnp.concatenate([u0[None, :], samples]), T


def _finish(problem, omega, U, T, ok, res, steps, cfg, n_save, flows):
    """The analysis pass and the status of a converged (or failed) solve."""
    M, times, qs, signal, rub = _analyse(
        problem, U, jnp.asarray(T), jnp.asarray(omega, U.dtype), cfg, n_save
    )
    flows = flows + cfg.n_segments
    M = np.asarray(M)
    finite = np.all(np.isfinite(M)) and np.all(np.isfinite(np.asarray(qs)))
    s = np.asarray(problem.scale)
    M_si = s[:, None] * M / s[None, :]
    mult = np.linalg.eigvals(M) if finite else np.full(problem.n, np.nan + 0j)
    amp = _semi_amplitude(signal) if finite else float("nan")
    max_rub = float(np.max(np.asarray(rub))) if finite else float("nan")
    size = float(np.max(np.ptp(np.asarray(qs) / s, axis=0))) if finite else 0.0
    status = orbit_status(ok, res, finite, size, max_rub)
    return PeriodicOrbit(
        omega=float(omega),
        period=float(T),
        state=jnp.asarray(U[0] * problem.scale),
        ts=times,
        orbit=qs,
        multipliers=jnp.asarray(mult),
        monodromy=jnp.asarray(M_si),
        amplitude=float(amp),
        max_rub=max_rub,
        residual=float(res),
        status=int(status),
        stats=dict(newton_steps=int(steps), flow_evaluations=int(flows), n_segments=cfg.n_segments),
        segment_states=U,
    )


def periodic_orbit(
    system,
    omega,
    guess,
    *,
    n_segments: int = 1,
    solver: diffrax.AbstractSolver | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float | None = None,
    newton_tol: float | None = None,
    max_newton: int = 20,
    max_steps: int = 20_000,
    n_save: int = DEFAULT_N_SAVE,
    measure: Callable | None = None,
    throw: bool = True,
) -> PeriodicOrbit:
    """Solve for a periodic orbit of the autonomous system at `omega`, with its Floquet multipliers.

    Shooting (module docstring): Newton (`optimistix.Newton`, Jacobian by forward-mode autodiff
    through `diffrax`) on the continuity equations of `n_segments` segments and a Poincaré phase
    condition at the guess; then the monodromy matrix by `jax.jacfwd` through the flow.

    **Arguments:**
    - `system`: a rotorjax system (balanced, autonomous), a `VectorField`, or a callable
      `fn(x, omega) -> ẋ` (then the state size comes from the guess).
    - `omega`: the speed Ω [rad/s] (the parameter of a `VectorField`).
    - `guess`: `(q0, period)` (SI state, [s]), a `PeriodicOrbit` (e.g. at a nearby speed), or a
      `HopfResult` (its normal-form prediction `state(omega, t)`, `period(omega)`).
    - `n_segments`: shooting segments m (1: single shooting).
    - `solver` (default `diffrax.Tsit5()`), `rtol`, `atol` (default rtol·1e-2): the flow's
      tolerances on the scaled state; `newton_tol` (default 100·rtol): Newton's tolerance on the
      unknowns and on the residual; `max_newton`, `max_steps` (per flow): budgets, so a bad guess
      ends rather than hangs.
    - `n_save`: samples of the returned orbit; `measure(q) -> scalar`: the signal whose
      semi-amplitude is `amplitude` (default: journal 0's x relative to its housing, or x[0]).
    - `throw`: raise `PeriodicOrbitError` unless the status is `CONVERGED` (default); with
      `throw=False` read `status`/`message`.

    **Returns:** a `PeriodicOrbit`.

    **Raises:** `ValueError` for a bad system, guess, speed or option; `PeriodicOrbitError` (with
    `throw=True`) when no orbit is found, naming the reason (no convergence, the flow left the
    bearing, a collapse onto the equilibrium, an orbit through the shell).
    """
    if callable(system) and not isinstance(system, (AbstractSystem, VectorField)):
        n = _guess_size(guess)
        system = VectorField(system, n)
    problem = _problem(system, measure)
    omega = float(omega)
    if not np.isfinite(omega):
        raise ValueError(f"omega = {omega!r} is invalid: must be finite")
    if problem.system is not None and not omega > 0:
        raise ValueError(f"omega = {omega!r} is invalid: the speed must be > 0 [rad/s]")
    cfg = _config(solver, rtol, atol, max_steps, n_segments, newton_tol, max_newton)
    U0, T_ref = _segment_guess(problem, guess, omega, cfg)
    U, T, ok, res, steps = _solve_fixed(problem, jnp.asarray(omega), U0, jnp.asarray(T_ref), cfg)
    flows = 2 * int(steps) * cfg.n_segments + cfg.n_segments
    orbit = _finish(problem, omega, U, T, ok, res, steps, cfg, int(n_save), flows)
    if throw and not orbit.converged:
        raise PeriodicOrbitError(
            f"periodic_orbit at omega = {omega:.6g}: {orbit.message} (Newton steps "
            f"{orbit.stats['newton_steps']}, residual {orbit.residual:.3g}, period guess "
            f"{T_ref:.6g} s)",
            orbit.status,
        )
    return orbit


def _guess_size(guess) -> int:
    if isinstance(guess, PeriodicOrbit):
        return int(guess.state.shape[0])
    try:
        return int(np.asarray(guess[0]).shape[0])
    except (TypeError, IndexError):
        raise ValueError(
            f"guess = {guess!r} is invalid: must be (q0, period) or a PeriodicOrbit"
        ) from None
