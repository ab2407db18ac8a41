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

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx
from jaxtyping import Array

from ..system._base import AbstractSystem
from ._simulate import is_autonomous, rub_ratios, state_scale

# Outcome of a periodic-orbit solve (`PeriodicOrbit.status`).
CONVERGED, NOT_CONVERGED, FLOW_FAILED, COLLAPSED, WALL = 0, 1, 2, 3, 4
STATUS_MESSAGES = {
    CONVERGED: "periodic orbit found",
    NOT_CONVERGED: (
        "Newton did not converge on the periodicity equations: the guess is too far from any "
        "periodic orbit (or the orbit is too unstable for single shooting: raise n_segments)"
    ),
    FLOW_FAILED: (
        "the flow failed during the solve (the state left the bearing clearance, or the step "
        "size collapsed): the guess is too far from any periodic orbit inside the bearing"
    ),
    COLLAPSED: (
        "the solve collapsed onto an equilibrium (a constant state is 'periodic' with any "
        "period): no limit cycle near the guess"
    ),
    WALL: "the orbit leaves the bearing clearance (film-based eccentricity ratio >= 1)",
}

DEFAULT_RTOL = 1e-10
DEFAULT_N_SAVE = 256
COLLAPSE_AMPLITUDE = 1e-6  # orbit size [scaled units] below which it is an equilibrium


class PeriodicOrbitError(RuntimeError):
    """`periodic_orbit(..., throw=True)` found no periodic orbit (the message says why)."""


class VectorField(eqx.Module):
    """A generic autonomous ODE ẋ = fn(x, omega), for the periodic-orbit analyses.

    - `fn(x, omega) -> ẋ`: a pure JAX function of the state (shape `(n_states,)`) and the
      parameter `omega` (a scalar; for a rotor, the speed [rad/s]).
    - `n_states`: the state dimension.
    - `scale`: per-state scale s (the solves work on x/s; tolerances refer to it), default 1.
    """

    fn: Callable = eqx.field(static=True)
    n_states: int = eqx.field(static=True)
    scale: Array

    def __init__(self, fn, n_states: int, scale=None):
        if not callable(fn):
            raise ValueError(f"fn = {fn!r} is invalid: must be a callable fn(x, omega) -> dx/dt")
        n = int(n_states)
        if n < 2:
            raise ValueError(f"n_states = {n_states!r} is invalid: a periodic orbit needs >= 2")
        self.fn = fn
        self.n_states = n
        dtype = jnp.result_type(float)
        s = jnp.ones((n,), dtype) if scale is None else jnp.asarray(scale, dtype)
        if s.shape != (n,) or not bool(jnp.all(s > 0)):
            raise ValueError(f"scale = {scale!r} is invalid: must be {n} positive numbers")
        self.scale = s

    def f(self, x, omega):
        return self.fn(x, omega)


class _Problem(eqx.Module):
    """The scaled vector field the solves work on (a system or a `VectorField`)."""

    system: AbstractSystem | None
    field: VectorField | None
    scale: Array
    measure: Callable | None = eqx.field(static=True)

    @property
    def n(self) -> int:
        return self.scale.shape[0]

    def rhs(self, u, omega):
        q = u * self.scale
        if self.system is None:
            return self.field.f(q, omega) / self.scale
        # Outside the shell the film force is undefined: return NaN there without calling the
        # bearing, so that an adaptive step is rejected (as in `simulate`).
        bad = ~(jnp.max(rub_ratios(self.system, q)) < 1.0) | ~jnp.all(jnp.isfinite(q))
        q_safe = jnp.where(bad, jnp.zeros_like(q), q)
        dq = self.system.f(q_safe, omega)
        return jnp.where(bad, jnp.nan, dq / self.scale)

    def rub(self, q):
        """Largest film-based eccentricity ratio (0 for a generic field)."""
        if self.system is None:
            return jnp.zeros((), q.dtype)
        return jnp.max(rub_ratios(self.system, q))

    def amplitude_signal(self, q):
        """The scalar whose semi-amplitude is the orbit's `amplitude`."""
        if self.measure is not None:
            return self.measure(q)
        if self.system is None:
            return q[0]
        return self.system.journal_relative(q)[0][0]


def _problem(system, measure=None) -> _Problem:
    if isinstance(system, AbstractSystem):
        if not is_autonomous(system, None):
            raise ValueError(
                "system is invalid for periodic_orbit: it must be autonomous (no unbalance, no "
                "foundation motion); a forced rotor's periodic response needs a non-autonomous "
                "formulation"
            )
        scale, _ = state_scale(system, jnp.result_type(float))
        return _Problem(system.unchecked(), None, scale, measure)
    if isinstance(system, VectorField):
        return _Problem(None, system, system.scale, measure)
    raise ValueError(
        f"system = {system!r} is invalid: must be a rotorjax system (AbstractSystem) or a "
        "rotorjax.analysis.VectorField (wrap a callable fn(x, omega) as VectorField(fn, n))"
    )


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


@eqx.filter_jit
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


@eqx.filter_jit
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


def _semi_amplitude(signal) -> float:
    """(max − min)/2 of a periodic sampled signal, each extreme refined by a parabola through
    its three neighbouring samples (error O(h⁴) instead of O(h²))."""
    x = np.asarray(signal, float)

    def peak(y):
        i = int(np.argmax(y))
        a, b, c = y[i - 1], y[i], y[(i + 1) % y.size]
        den = a - 2 * b + c
        return b - 0.125 * (a - c) ** 2 / den if den < 0 else b

    return 0.5 * (peak(x) + peak(-x))


def _trivial_index(mult) -> int:
    return int(np.argmin(np.abs(mult - 1.0)))


class PeriodicOrbit(eqx.Module):
    """A periodic orbit and its Floquet stability.

    - `omega`: the parameter (speed [rad/s] for a rotor); `period` T [s]; `frequency` 2π/T.
    - `state`: the orbit's point at t = 0 (SI, shape `(n,)`); `ts` [s] `(N,)` and `orbit`
      `(N, n)`: one period sampled from it.
    - `multipliers` (complex, `(n,)`): the Floquet multipliers (eigenvalues of `monodromy`, the
      SI monodromy matrix ∂φ_T/∂q0); `trivial_multiplier`: the one closest to 1 (the phase
      direction); `trivial_error` = |μ_trivial − 1|; `spectral_radius`: the largest |μ| of the
      others; `stable`: spectral_radius < 1.
    - `amplitude`: the semi-amplitude (max − min)/2 over the orbit of the measured signal (for a
      rotor, the x displacement of journal 0 relative to its housing [m]; for a `VectorField`,
      x[0] unless a `measure` was given); `max_rub`: the largest film-based eccentricity ratio
      along the orbit (0 for a `VectorField`).
    - `status` (`CONVERGED`, `NOT_CONVERGED`, `FLOW_FAILED`, `COLLAPSED`, `WALL`), `converged`,
      `message`; `residual`: the largest continuity/phase residual (scaled units).
    - `stats`: `newton_steps`, `flow_evaluations` (one-period integrations, with or without
      tangents, counted per segment), `n_segments` (shooting) or `n_harmonics`, `n_time`
      (harmonic balance).
    - `method`: "shooting" or "harmonic_balance"; for harmonic balance, `harmonics`: the Fourier
      coefficients of the scaled state (rows a_0, a_1…a_H, b_1…b_H) and `truncation_error`: the
      2H-harmonic residual at the H-harmonic solution, relative (NaN for shooting).
    """

    omega: float
    period: float
    state: Array
    ts: Array
    orbit: Array
    multipliers: Array
    monodromy: Array
    amplitude: float
    max_rub: float
    residual: float
    status: int
    stats: dict
    segment_states: Array  # scaled segment starts (for continuation)
    method: str = eqx.field(static=True, default="shooting")
    harmonics: Array | None = None  # scaled Fourier coefficients (harmonic balance)
    truncation_error: float = float("nan")

    @property
    def converged(self) -> bool:
        return self.status == CONVERGED

    @property
    def message(self) -> str:
        return STATUS_MESSAGES[self.status]

    @property
    def frequency(self) -> float:
        return 2 * np.pi / self.period

    @property
    def trivial_multiplier(self):
        m = np.asarray(self.multipliers)
        return m[_trivial_index(m)]

    @property
    def trivial_error(self) -> float:
        return float(abs(self.trivial_multiplier - 1.0))

    @property
    def nontrivial_multipliers(self):
        m = np.asarray(self.multipliers)
        return np.delete(m, _trivial_index(m))

    @property
    def spectral_radius(self) -> float:
        return float(np.max(np.abs(self.nontrivial_multipliers)))

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0


def _config(solver, rtol, atol, max_steps, n_segments, newton_tol, max_newton):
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
    from ._hopf import HopfResult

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
    if not bool(ok):
        status = FLOW_FAILED if not np.isfinite(float(res)) else NOT_CONVERGED
    elif not finite:
        status = FLOW_FAILED
    elif size < COLLAPSE_AMPLITUDE:
        status = COLLAPSED
    elif max_rub >= 1.0:
        status = WALL
    else:
        status = CONVERGED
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
            f"{T_ref:.6g} s)"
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


# ------------------------------------------------------------------------------------------------
# continuation of the branch of cycles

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


def _counts(mult) -> tuple[int, int, int]:
    """Unstable non-trivial multipliers: (real > 1, real < −1, complex pairs outside)."""
    m = np.delete(mult, _trivial_index(mult))
    real = np.abs(m.imag) <= 1e-12 * np.maximum(np.abs(m), 1.0)
    pos = int(np.sum(real & (m.real > 1)))
    neg = int(np.sum(real & (m.real < -1)))
    cpx = int(np.sum(~real & (np.abs(m) > 1))) // 2
    return pos, neg, cpx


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
    Floquet multipliers come from Hill's method (no integration); the largest truncation error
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
    from ._hopf import HopfResult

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
    ds_max = 5 * ds0 if ds_max is None else float(ds_max)
    ds_min = ds0 / 64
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
            ds /= 2
            if ds < ds_min:
                r = orbits[-1].max_rub
                stop = (
                    f"the corrector failed at the smallest step after Ω = {orbits[-1].omega:.6g} "
                    f"rad/s ({last_fail})"
                )
                if problem.system is not None and r > 0.75:
                    stop += (
                        f"; the last orbit's ε_rub = {r:.4g}: the orbit is near the bearing wall"
                    )
                    wall = True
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
        if steps <= 4:
            ds = min(1.5 * ds, ds_max)

    def refine(s, k, stats):
        return _refine_fold(s, Ys, orbits, k, problem, cfg, weights, ref, int(n_save), stats=stats)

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
    from ._harmonic_balance import (
        DEFAULT_HARMONICS,
        DEFAULT_NEWTON_TOL,
        DEFAULT_TRUNCATION_TOL,
        harmonic_balance,
        hb_config,
    )
    from ._hb_continuation import continue_cycles_hb

    H = DEFAULT_HARMONICS if opts["n_harmonics"] is None else opts["n_harmonics"]
    tol = DEFAULT_TRUNCATION_TOL if opts["truncation_tol"] is None else opts["truncation_tol"]
    kw = dict(
        n_harmonics=H,
        n_time=opts["n_time"],
        measure=opts["measure"],
        max_newton=max(int(opts["max_newton"]), 1),
        floquet="hill",
        truncation_tol=np.inf,
    )
    o1 = harmonic_balance(system, om1, guess1, **kw)
    o2 = harmonic_balance(system, om2, o1 if guess2 is None else guess2, **kw)
    hb = hb_config(H, opts["n_time"], DEFAULT_NEWTON_TOL, kw["max_newton"])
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


def _refine_fold(s, Ys, orbits, k, problem, cfg, weights, ref, n_save, stats, iterations=3):
    """Locate the fold near point k: fit Ω(s) through the 4 points nearest the turn, correct a
    new point at the fit's stationary arclength, and repeat, so the points close in on it."""
    T_ref, om_ref, omega_scale = (float(x) for x in ref)
    m, n = cfg.n_segments, problem.n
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
        t = t / np.sqrt(np.sum(weights * t * t))
        base = sub[i0]
        step = s_star - base[0]
        if abs(step) < 1e-6 * abs(ss[-1] - ss[0]):
            break
        y, ok, res, steps = _solve_arclength(
            problem,
            jnp.asarray(base[1] + step * t),
            jnp.asarray(t),
            jnp.asarray(weights),
            jnp.asarray(base[2].segment_states),
            jnp.asarray(base[2].omega),
            tuple(jnp.asarray(x) for x in ref),
            cfg,
        )
        stats["newton_steps"] += int(steps)
        stats["flow_evaluations"] += 2 * int(steps) * m + m
        if not bool(ok):
            break
        y = np.asarray(y)
        o = _finish(
            problem,
            om_ref + y[-1] * omega_scale,
            jnp.asarray(y[:-2].reshape(m, n)),
            y[-2] * T_ref,
            ok,
            res,
            steps,
            cfg,
            n_save,
            0,
        )
        if o.status != CONVERGED:
            break
        pts.append((s_star, y, o))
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


# ------------------------------------------------------------------------------------------------
# the stability envelope


class Envelope(eqx.Module):
    """The stability envelope of a subcritical design below Ω_th (from `stability_envelope`).

    - `omega` [rad/s] (increasing) and `amplitude`: the unstable cycle's semi-amplitude (the
      branch's signal: journal 0's x relative to its housing [m]) from the fold (or the branch's
      end) up to the Hopf point (Ω_th, 0). A disturbance that puts the journal inside the
      unstable cycle decays to the equilibrium; one outside it does not: this is the largest
      disturbance that still decays (in the orbit's shape, measured by its amplitude).
    - `omega_fold`, `amplitude_fold`: the fold of cycles, below which no large cycle exists
      (None when the branch reached the wall or the range's end before folding).
    - `omega_th`; `exists` (False for a supercritical design, or a branch without unstable
      cycles below Ω_th); `message`; `branch`: the `CycleBranch`.
    """

    omega: np.ndarray
    amplitude: np.ndarray
    omega_fold: float | None
    amplitude_fold: float | None
    omega_th: float
    exists: bool = eqx.field(static=True)
    message: str = eqx.field(static=True)
    branch: CycleBranch

    def amplitude_at(self, omega):
        """The envelope's semi-amplitude at `omega` [rad/s] (linear interpolation); raises
        outside [omega.min(), Ω_th]."""
        w = np.asarray(omega, float)
        if not self.exists:
            raise ValueError(f"no stability envelope: {self.message}")
        lo, hi = float(self.omega[0]), float(self.omega[-1])
        if np.any((w < lo) | (w > hi)):
            raise ValueError(
                f"omega = {w!r} is invalid: the envelope covers [{lo:.6g}, {hi:.6g}] rad/s"
            )
        return np.interp(w, self.omega, self.amplitude)


def stability_envelope(branch: CycleBranch) -> Envelope:
    """The stability envelope below Ω_th from a branch continued from a subcritical Hopf point:
    the unstable cycles from the Hopf point to the first fold (or the branch's end), as amplitude
    against Ω, and the fold speed Ω_fold. See `Envelope`.

    **Arguments:** `branch`: a `CycleBranch` from `continue_cycles(system, hopf_result, …)`.

    **Returns:** an `Envelope` (`exists=False`, with the reason in `message`, when the design is
    supercritical or the branch has no unstable cycle below Ω_th).
    """
    if not isinstance(branch, CycleBranch):
        raise ValueError(f"branch = {branch!r} is invalid: must be a CycleBranch")
    om_th = branch.omega_th
    if not np.isfinite(om_th):
        raise ValueError(
            "branch is invalid: it did not start at a Hopf point (start it from a HopfResult)"
        )
    fold = branch.folds[0] if branch.folds else None
    end = fold.index if fold is not None else len(branch)
    om = branch.omega[: end + 1] if fold is not None else branch.omega
    amp = branch.amplitude[: end + 1] if fold is not None else branch.amplitude
    stable = branch.stable[: len(om)]
    below = om < om_th
    if not np.any(below & ~stable):
        why = (
            "the design is supercritical: the cycle born at Ω_th is stable and lies above it"
            if branch.hopf is not None and bool(branch.hopf.supercritical)
            else "the branch has no unstable cycle below Ω_th"
        )
        return Envelope(
            omega=np.zeros(0),
            amplitude=np.zeros(0),
            omega_fold=None,
            amplitude_fold=None,
            omega_th=om_th,
            exists=False,
            message=why,
            branch=branch,
        )
    keep = below & ~stable
    om, amp = om[keep], amp[keep]
    if fold is not None:
        om = np.append(om, fold.omega)
        amp = np.append(amp, fold.amplitude)
    om = np.append(om, om_th)
    amp = np.append(amp, 0.0)
    order = np.argsort(om)
    msg = (
        f"fold of cycles at Ω_fold = {fold.omega:.6g} rad/s"
        if fold is not None
        else f"no fold found before the branch stopped ({branch.stop_reason})"
    )
    return Envelope(
        omega=om[order],
        amplitude=amp[order],
        omega_fold=None if fold is None else float(fold.omega),
        amplitude_fold=None if fold is None else float(fold.amplitude),
        omega_th=om_th,
        exists=True,
        message=msg,
        branch=branch,
    )
