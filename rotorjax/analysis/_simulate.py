"""Nonlinear transients: q̇ = f(q, Ω) or f(q, Ω, t) integrated with diffrax, with rub and
steady-state events.

The solve runs on a scaled state u = q/s: every displacement-like state in units of the smallest
bearing clearance c_b, every velocity in units of √(g·c_b) (c_b per time unit √(c_b/g), the paper's
time scale behind Ω̄). Scalar `rtol`/`atol` then mean the same thing for a 2 t turbine rotor and a
laboratory rig, and a journal near its equilibrium (ε ~ 0.5) has |u| ~ 1.

Outside the bearing shell the film force is undefined, and the bearings raise. An adaptive solver,
though, evaluates trial stages that it will reject. The vector field used here therefore returns
NaN for a state whose journal would touch the shell, without calling the bearing there; diffrax
rejects such a step and shrinks it (a NaN error estimate counts as an infinite one). The NaN never
leaves the solver: a step that keeps landing there ends the run with a failed `status`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx
from jaxtyping import Array, Bool, Float, Int

from .. import _programs, _validation as v
from .._results import SimulationError, Status, message, messages_for
from ..system._base import AbstractSystem
from ..system._excitation import AbstractSpeedProfile, ConstantSpeed
from ._stability import _jacobian_modes

if TYPE_CHECKING:  # diffrax is imported where a solve runs: `import rotorjax` skips it
    import diffrax

# The statuses of `SimulationResult.status` (one vocabulary for the package:
# `rotorjax._results`).
COMPLETED = Status.COMPLETED
EVENT = Status.EVENT
MAX_STEPS = Status.MAX_STEPS
FAILED = Status.SOLVER_FAILED
SUCCESS_MESSAGE = "reached t1"
STATUS_MESSAGES = messages_for((COMPLETED, EVENT, MAX_STEPS, FAILED), success=SUCCESS_MESSAGE)
# Which event stopped it (`SimulationResult.event_code`).
NO_EVENT, RUB, STEADY_STATE = 0, 1, 2
EVENT_NAMES = {NO_EVENT: None, RUB: "rub", STEADY_STATE: "steady_state"}

DEFAULT_STEADY_TOLERANCE = 1e-6
DEFAULT_N_SAVE = 1001

STIFF_RATIO = 750.0
"""`solver="auto"` picks the implicit `Kvaerno5` when the Jacobian's fastest eigenvalue at `q0`,
|λ|max, exceeds this multiple of the whirl frequency ω_w (the least-damped oscillatory mode).
Past |λ|max/ω_w ≈ 25 an explicit step is held down by stability (h·|λ|max ≲ 3) rather than
accuracy (~50 steps per whirl period), and its step count grows with the ratio; an implicit step
costs several explicit ones. The threshold sits at the break-even of the two (benchmarks/README.md,
"Figures behind design choices": a light-journal Jeffcott rotor on short bearings, ratio 821). The
default lemon-bore rotor near Ω_th has ratio 10."""

ACCURACY_STEPS_PER_PERIOD = 100
"""The step budget per whirl period for accuracy (an adaptive 5th-order step at rtol ~1e-8 takes
~50 on a non-stiff model)."""

MIN_MAX_STEPS = 200_000
"""The least default budget: every ordinary run shares this one (a budget is a compile-time
constant of the solve, so each distinct value is a program of its own)."""


# ------------------------------------------------------------------------------------------------
# helpers shared with post-processing


def is_autonomous(system: AbstractSystem, omega) -> bool:
    """True when q̇ = f(q, Ω) holds: constant speed, no unbalance and no foundation motion."""
    if isinstance(omega, AbstractSpeedProfile) and not isinstance(omega, ConstantSpeed):
        return False
    return system.is_autonomous


def rub_ratios(system: AbstractSystem, q, t=None):
    """The film-based eccentricity ratio of each journal relative to its housing.

    ε_rub = 1 − h_min/c_b, with h_min the minimum film thickness (exact between grid nodes) for
    finite-length bearings, and ε_rub = |e|/c_b for the short (plain, circular) bearing. For a
    circular bore the two agree, ε_rub = ε. For a lobed bore (lemon, offset halves) ε_rub = ε where
    the lobe clearance is c_b (top and bottom of a lemon bore) and is smaller elsewhere: a lemon
    bore lets the journal travel ≈ c_p > c_b sideways. The journal touches the shell exactly when
    ε_rub = 1, where the bearings raise.
    """
    c = jnp.stack([jnp.asarray(b.clearance) for b in system.bearings])
    return 1.0 - system.min_films(q, t) / c


def state_scale(system: AbstractSystem, dtype=None):
    """The per-state scale s of the solve (see the module docstring): c_b for displacement-like
    states, √(g c_b) for their velocities; c_b is the smallest bearing clearance."""
    c = jnp.min(jnp.stack([jnp.asarray(b.clearance) for b in system.bearings]))
    if dtype is not None:
        c = c.astype(dtype)
    idx = system.index
    s = jnp.ones((idx.n,), c.dtype) * c
    s = s.at[idx.velocities].set(jnp.sqrt(system.g * c))
    return s, jnp.sqrt(system.g / c)


def speed_profile(omega) -> AbstractSpeedProfile:
    return omega if isinstance(omega, AbstractSpeedProfile) else ConstantSpeed(omega)


# ------------------------------------------------------------------------------------------------
# result


class SimulationResult(eqx.Module):
    """A transient: the saved trajectory, how the run ended, and solver statistics.

    - `ts` [s], shape `(T,)`: the requested save times; `qs` [SI], shape `(T, n)`: the state at
      each, one row per time. `valid` `(T,)`: False for times after the run stopped (an event or a
      failure); those rows hold the final state `q_final` (never NaN or inf). `trimmed()` returns
      the valid rows only.
    - `t_final` [s], `q_final`: where the run stopped (t1, the event, or the failure).
    - `event_code`: `NO_EVENT`, `RUB` or `STEADY_STATE`; `event` gives the name ("rub",
      "steady_state") or None; `event_time`, `event_state` are None without an event.
    - `status`: `COMPLETED` (reached t1), `EVENT`, `MAX_STEPS` or `FAILED`; `message` in words;
      `succeeded` (COMPLETED or EVENT).
    - `solver`: the diffrax solver's name (`"Tsit5"`, `"Kvaerno5"`, ...), the one `solver="auto"`
      chose or the one given.
    - `stats`: `num_steps`, `num_accepted_steps`, `num_rejected_steps` and `num_rhs`, the number
      of right-hand-side evaluations (explicit Runge–Kutta: from the tableau, exact; −1 for
      implicit solvers, whose Newton iterations diffrax does not count).
    - `system`, `omega` (the speed or speed profile), `autonomous` (which form of f was used),
      `rub_limit`.
    - With `dense=True`, `evaluate(t)` gives q(t) anywhere in [t0, t_final] from the solver's own
      interpolant.

    Under `vmap`, every field gains the batch axis; the properties that return Python values
    (`event`, `message`, `trimmed`) then need indexing first.
    """

    ts: Float[Array, " T"]  # noqa: F722 (jaxtyping dimension names)
    qs: Float[Array, "T n"]  # noqa: F722 (jaxtyping dimension names)
    valid: Bool[Array, " T"]  # noqa: F722 (jaxtyping dimension names)
    t_final: Float[Array, ""]  # noqa: F722 (jaxtyping dimension names)
    q_final: Float[Array, " n"]  # noqa: F722 (jaxtyping dimension names)
    event_code: Int[Array, ""]  # noqa: F722 (jaxtyping dimension names)
    status: Int[Array, ""]  # noqa: F722 (jaxtyping dimension names)
    stats: dict
    system: AbstractSystem
    omega: object
    rub_limit: Array | None
    t0: Float[Array, ""]  # noqa: F722 (jaxtyping dimension names)
    interpolation: object
    scale: Float[Array, " n"]  # noqa: F722 (jaxtyping dimension names)
    autonomous: bool = eqx.field(static=True)
    solver: str = eqx.field(static=True, default="Tsit5")

    @property
    def event(self):
        code = np.asarray(self.event_code)
        if code.ndim == 0:
            return EVENT_NAMES[int(code)]
        return np.vectorize(EVENT_NAMES.get, otypes=[object])(code)

    @property
    def event_time(self):
        if np.asarray(self.event_code).ndim == 0:
            return None if int(self.event_code) == NO_EVENT else self.t_final
        return jnp.where(self.event_code != NO_EVENT, self.t_final, jnp.inf)

    @property
    def event_state(self):
        if np.asarray(self.event_code).ndim == 0:
            return None if int(self.event_code) == NO_EVENT else self.q_final
        return self.q_final

    @property
    def message(self) -> str:
        msg = message(self.status, success=SUCCESS_MESSAGE)
        if int(self.status) == EVENT:
            msg += f": {self.event} at t = {float(self.t_final):.9g} s"
        return msg

    @property
    def succeeded(self):
        return (self.status == COMPLETED) | (self.status == EVENT)

    def trimmed(self):
        """(ts, qs) of the valid rows only, as NumPy arrays (unbatched results)."""
        m = np.asarray(self.valid)
        return np.asarray(self.ts)[m], np.asarray(self.qs)[m]

    def evaluate(self, t):
        """q(t) [SI] from the dense interpolant (needs `simulate(..., dense=True)`); `t` scalar or
        array [s], inside [t0, t_final]."""
        if self.interpolation is None:
            raise ValueError("evaluate needs the dense interpolant: call simulate(..., dense=True)")
        t = jnp.asarray(t)
        if t.ndim == 0:
            return self.interpolation.evaluate(t) * self.scale
        return jax.vmap(self.interpolation.evaluate)(t) * self.scale

    def speed(self, t=None):
        """Ω(t) [rad/s] at `t` (default: the saved times)."""
        t = self.ts if t is None else jnp.asarray(t)
        return speed_profile(self.omega).omega(t)


# ------------------------------------------------------------------------------------------------
# the solve


def _rhs_evaluations(solver, num_steps, steady: bool):
    """Right-hand-side evaluations of an explicit RK solve: 2 for the initial step size, one
    initial stage for FSAL tableaus, the new stages of every step (accepted or rejected), and one
    per step (plus one at t0) for the steady-state condition."""
    import diffrax

    tab = getattr(solver, "tableau", None)
    if not isinstance(solver, diffrax.AbstractERK) or tab is None:
        return -jnp.ones_like(num_steps)
    stages = len(tab.c) + 1
    fsal = bool(tab.fsal)
    per_step = stages - (1 if fsal else 0) + (1 if steady else 0)
    return 2 + (1 if fsal else 0) + (1 if steady else 0) + per_step * num_steps


@_programs.jit
def _solve(
    system,
    omega,
    q0,
    t0,
    t1,
    save_ts,
    rtol,
    atol,
    rub_limit,
    steady_tol,
    dt_hint,
    *,
    n_save,
    dense,
    solver,
    max_steps,
    autonomous,
    root_finder,
    controller_kw,
):
    import diffrax

    dtype = q0.dtype
    scale, w_ref = state_scale(system, dtype)
    q_ref = q0
    speed = omega
    # The field guards the shell itself (NaN past it, so the step is rejected), so the bearings'
    # own shell check, a host callback in every force evaluation, is left out.
    unchecked = system.unchecked()

    def field(t, u, args):
        q = u * scale
        tt = None if autonomous else t
        bad = ~(jnp.max(rub_ratios(system, q, tt)) < 1.0) | ~jnp.all(jnp.isfinite(q))
        q_safe = jnp.where(bad, q_ref, q)
        dq = unchecked.f(q_safe, speed) if autonomous else unchecked.f(q_safe, speed, t)
        return jnp.where(bad, jnp.nan, dq / scale)

    conds, kinds = [], []
    if rub_limit is not None:

        def rub_cond(t, y, args, **kwargs):
            q = y * scale
            return jnp.max(rub_ratios(system, q, None if autonomous else t)) - rub_limit

        conds.append(rub_cond)
        kinds.append(RUB)
    if steady_tol is not None:

        def steady_cond(t, y, args, **kwargs):
            du = field(t, y, args)
            return jnp.max(jnp.abs(du)) / w_ref < steady_tol

        conds.append(steady_cond)
        kinds.append(STEADY_STATE)
    event = None
    if conds:
        direction = tuple(True if k == RUB else None for k in kinds)
        event = diffrax.Event(tuple(conds), root_finder=root_finder, direction=direction)

    if save_ts is None:
        save_ts = jnp.linspace(t0, t1, n_save, dtype=dtype)
    saveat = diffrax.SaveAt(
        subs=(diffrax.SubSaveAt(ts=save_ts), diffrax.SubSaveAt(t1=True)), dense=dense
    )
    controller = diffrax.PIDController(rtol=rtol, atol=atol, **controller_kw)
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(field),
        solver,
        t0,
        t1,
        dt_hint,
        q0 / scale,
        saveat=saveat,
        stepsize_controller=controller,
        event=event,
        max_steps=max_steps,
        throw=False,
    )
    ts_saved, us = sol.ts[0], sol.ys[0]
    t_final, u_final = sol.ts[1][0], sol.ys[1][0]
    ok_final = jnp.all(jnp.isfinite(u_final)) & jnp.isfinite(t_final)
    # A failed run saves nothing at its end: fall back to the last valid saved row (or q0).
    valid = jnp.isfinite(ts_saved) & jnp.all(jnp.isfinite(us), axis=1)
    last = jnp.max(jnp.where(valid, jnp.arange(valid.shape[0]), -1))
    u_last = jnp.where(last >= 0, us[jnp.maximum(last, 0)], q0 / scale)
    t_last = jnp.where(last >= 0, ts_saved[jnp.maximum(last, 0)], t0)
    u_final = jnp.where(ok_final, u_final, u_last)
    t_final = jnp.where(ok_final, t_final, t_last)
    qs = jnp.where(valid[:, None], us, u_final[None, :]) * scale

    res = sol.result
    is_event = res == diffrax.RESULTS.event_occurred
    status = jnp.where(
        res == diffrax.RESULTS.successful,
        COMPLETED,
        jnp.where(
            is_event, EVENT, jnp.where(res == diffrax.RESULTS.max_steps_reached, MAX_STEPS, FAILED)
        ),
    )
    code = jnp.asarray(NO_EVENT)
    if conds:
        for k, m in zip(kinds, sol.event_mask, strict=True):
            code = jnp.where(is_event & m & (code == NO_EVENT), k, code)
    num_steps = sol.stats["num_steps"]
    stats = dict(
        num_steps=num_steps,
        num_accepted_steps=sol.stats["num_accepted_steps"],
        num_rejected_steps=sol.stats["num_rejected_steps"],
        num_rhs=_rhs_evaluations(solver, num_steps, steady_tol is not None),
    )
    return dict(
        ts=save_ts,
        qs=qs,
        valid=valid,
        t_final=t_final,
        q_final=u_final * scale,
        event_code=code.astype(jnp.int32),
        status=status.astype(jnp.int32),
        stats=stats,
        interpolation=sol.interpolation if dense else None,
        scale=scale,
    )


def _concrete(*xs):
    return all(v.is_concrete(x) for x in xs)


def simulate(
    system: AbstractSystem,
    omega,
    q0,
    t1,
    *,
    t0=0.0,
    saveat=None,
    n_save: int = DEFAULT_N_SAVE,
    dense: bool = False,
    solver: diffrax.AbstractSolver | str | None = "auto",
    rtol=1e-8,
    atol=None,
    max_steps: int | None = None,
    rub_limit=0.95,
    steady_state=None,
    root_finder: optx.AbstractRootFinder | None = None,
    dt0=None,
    throw: bool = True,
) -> SimulationResult:
    """Integrate the nonlinear rotor–bearing–foundation system from `q0` at `t0` to `t1`.

    The balanced rotor at constant speed is autonomous, q̇ = f(q, Ω) (Sect. 2.1); with unbalance
    (Eq. 20), a speed profile (run-up/down, Eq. 21) or foundation motion (Eq. 5) the system is
    non-autonomous, q̇ = f(q, Ω, t). Which form is used follows from the system and `omega`
    (`is_autonomous`); `result.autonomous` records it.

    The solve is one `diffrax.diffeqsolve` with an adaptive step (PID controller) on the scaled
    state (module docstring), compiled once per model structure (system type, grid, number of
    bearings, pedestals, solver, `n_save`, `dense`, events on/off). New values of `q0`, `t0`,
    `t1`, `omega`, tolerances and every physical parameter reuse the compiled solve. It is pure:
    `jax.vmap` over initial conditions or parameters works (pass `throw=False` and read `status`
    per point), and `jax.grad` reaches every parameter (diffrax's recursive-checkpoint adjoint).

    **Choosing the solver.**
    - Default `"auto"` (or None): from the Jacobian's spectrum at `q0` (at the speed at `t0`): the
      ratio of its fastest eigenvalue |λ|max to the whirl frequency ω_w (the least-damped
      oscillatory mode) picks `Kvaerno5` above `STIFF_RATIO` (750) and `Tsit5` below.
      `result.solver` names the choice. Under `jit`/`vmap` (a traced `q0` or system, whose
      spectrum is not known when the solve is built) it picks `Tsit5`: pass a solver there.
    - `diffrax.Tsit5()`: 5th-order explicit Runge–Kutta (6 RHS per step, FSAL). It needs fewer
      RHS evaluations than Dopri8 for rtol ≳ 1e-9 on a non-stiff model (rigid or soft pedestals,
      bearing films whose fastest mode is within ~100× the whirl frequency).
    - `diffrax.Dopri8()`: 8th order (13 RHS per step); better at very tight tolerances
      (rtol ≲ 1e-10, e.g. reference solutions and finite-difference gradient checks).
    - `diffrax.Kvaerno5()` (implicit, A-L stable; its Newton iteration uses the Jacobian by
      autodiff): for stiff models, e.g. stiff, light pedestals (Table 3 rows with K_P/K_S ≳ 100 and
      M_P/M ≪ 1), very light journals, or a squeeze-film mode much faster than the whirl. Each
      step costs a Jacobian and linear solves, so on a non-stiff model it is much slower than
      Tsit5 (benchmarks/README.md). The sign to switch is an explicit solve whose
      `stats["num_steps"]` is far above ~50 per whirl period: the step is then held down by
      stability, not accuracy.

    **Arguments:**
    - `system`: any rotorjax system. `omega` [rad/s]: a number (> 0 … for the autonomous form, ≥ 0
      allowed), or a speed profile (`rotorjax.system.LinearRamp`, `ConstantSpeed`).
    - `q0`: the initial state, shape `(system.n_states,)`, SI (layout `system.index`).
    - `t1` [s]: the end time, > `t0` [s] (default 0).
    - `saveat`: times [s] to save at (increasing, inside [t0, t1]); default `n_save` (1001)
      evenly spaced times from t0 to t1.
    - `dense`: also keep the solver's dense interpolant (`result.evaluate(t)`); memory grows with
      `max_steps`.
    - `solver`: a diffrax solver (see above). `rtol`, `atol`: tolerances on the scaled state
      (positions in c_b, velocities in √(g c_b)); `atol` defaults to `rtol`·1e-2.
    - `max_steps`: the step budget. Default: scaled with the run, 4 × the larger of
      `ACCURACY_STEPS_PER_PERIOD` (100) steps per whirl period and, for an explicit solver,
      (t1 − t0)·|λ|max/3 stability-bound steps, rounded up to a power of two, and at least
      `MIN_MAX_STEPS` (200 000, so that ordinary runs share one compiled solve); 200 000 when
      `t0`, `t1` or `q0` are traced.
      `dt0` [s]: first step (default: diffrax's estimate).
    - `rub_limit`: stop when any journal's ε_rub (film-based eccentricity ratio relative to its
      housing, `rub_ratios`; = |e|/c_b for a circular bore) reaches this value, in (0, 1); the time
      is located by root finding on the dense output (`root_finder`, default optimistix Newton).
      None disables it.
    - `steady_state`: None (off), True (tolerance 1e-6) or a tolerance: stop once
      max_i |q̇_i|/(s_i·√(g/c_b)) < tolerance, i.e. the motion has died down to about
      tolerance·c_b. Only for the autonomous system (an unbalanced or excited rotor has no rest
      state).
    - `throw`: raise `SimulationError` when the solve fails (default). With `throw=False` read
      `status`; an event is never an error.

    **Returns:** a `SimulationResult`.

    **Raises:** `ValueError` for t1 ≤ t0, a `q0` of the wrong shape or not finite, a journal in `q0`
    at or beyond the shell (ε_rub ≥ 1) or past `rub_limit`, save times outside [t0, t1],
    `steady_state` on a non-autonomous system, or a bad `rub_limit`. `SimulationError` (with
    `throw=True`) naming the time reached and the state's ε when the solver fails.
    """
    import diffrax

    # --- trace-time validation -----------------------------------------------------------------
    if not isinstance(system, AbstractSystem):
        raise ValueError(f"system = {system!r} is invalid: must be a rotorjax.system system")
    dtype = jnp.result_type(float)
    q0 = jnp.asarray(q0)
    if q0.shape != (system.n_states,):
        raise ValueError(
            f"q0 has shape {q0.shape}, but the system has {system.n_states} states: "
            f"q0 must have shape ({system.n_states},) (layout system.index)"
        )
    q0 = q0.astype(dtype) if not jnp.issubdtype(q0.dtype, jnp.floating) else q0
    dtype = q0.dtype
    autonomous = is_autonomous(system, omega)
    if isinstance(omega, ConstantSpeed) and autonomous:
        omega = omega.value
    if not isinstance(omega, AbstractSpeedProfile):
        omega = v.nonnegative("omega", jnp.asarray(omega, dtype))
        if omega.shape != ():
            raise ValueError(
                f"omega has shape {omega.shape}: must be a scalar [rad/s] or a speed profile"
            )
    t0 = jnp.asarray(t0, dtype)
    t1 = jnp.asarray(t1, dtype)
    if t0.shape != () or t1.shape != ():
        raise ValueError(f"t0 and t1 must be scalars [s], got shapes {t0.shape} and {t1.shape}")
    t1 = v.check(
        "t1", t1, ~(t1 > t0), f"must be > t0 = {float(t0) if v.is_concrete(t0) else '<traced>'} s"
    )
    if rub_limit is not None:
        rub_limit = jnp.asarray(rub_limit, dtype)
        rub_limit = v.check(
            "rub_limit",
            rub_limit,
            ~((rub_limit > 0) & (rub_limit < 1)),
            "must lie in (0, 1), or be None to disable the rub event",
        )
    if steady_state is not None and steady_state is not False:
        if not autonomous:
            raise ValueError(
                "steady_state is only available for the autonomous system (constant speed, no "
                "unbalance, no foundation motion): a forced rotor has no rest state"
            )
        tol = DEFAULT_STEADY_TOLERANCE if steady_state is True else steady_state
        steady_tol = v.positive("steady_state", jnp.asarray(tol, dtype))
    else:
        steady_tol = None
    q0 = v.check("q0", q0, ~jnp.all(jnp.isfinite(q0)), "must be finite")
    ratios0 = rub_ratios(system, q0, None if autonomous else t0)
    q0 = v.check(
        "q0",
        q0,
        ~jnp.all(ratios0 < 1.0),
        "a journal starts at or outside its bearing clearance (film-based eccentricity ratio "
        f"ε_rub = {_fmt_vec(ratios0)} must be < 1)",
    )
    if rub_limit is not None:
        q0 = v.check(
            "q0",
            q0,
            ~jnp.all(ratios0 < rub_limit),
            f"a journal starts past rub_limit = {_fmt(rub_limit)} (ε_rub = {_fmt_vec(ratios0)}); "
            "raise rub_limit or start inside it",
        )
    save_ts = None
    if saveat is not None:
        save_ts = jnp.asarray(saveat, dtype).reshape(-1)
        if save_ts.shape[0] < 1:
            raise ValueError("saveat is empty: give at least one time [s]")
        if _concrete(save_ts, t0, t1):
            s = np.asarray(save_ts)
            if np.any(np.diff(s) < 0) or s[0] < float(t0) or s[-1] > float(t1):
                raise ValueError(
                    f"saveat = [{s[0]:.6g} … {s[-1]:.6g}] s is invalid: times must be increasing "
                    "and "
                    f"inside [t0, t1] = [{float(t0):.6g}, {float(t1):.6g}] s"
                )
    elif int(n_save) < 2:
        raise ValueError(f"n_save = {n_save!r} is invalid: must be an integer >= 2")
    rtol = v.positive("rtol", jnp.asarray(rtol, dtype))
    atol = v.positive("atol", jnp.asarray(rtol * 1e-2 if atol is None else atol, dtype))
    solver, max_steps = _choose_solver(system, omega, q0, t0, t1, solver, max_steps)
    if root_finder is None:
        tol = float(jnp.finfo(dtype).eps) ** 0.75
        root_finder = optx.Newton(rtol=tol, atol=tol)
    controller_kw = (
        dict(pcoeff=0.0, icoeff=1.0)
        if isinstance(solver, diffrax.AbstractImplicitSolver)
        else dict(pcoeff=0.2, icoeff=0.4)
    )
    dt_hint = None if dt0 is None else jnp.asarray(dt0, dtype)

    out = _solve(
        system,
        omega,
        q0,
        t0,
        t1,
        save_ts,
        rtol,
        atol,
        rub_limit,
        steady_tol,
        dt_hint,
        n_save=int(n_save),
        dense=bool(dense),
        solver=solver,
        max_steps=int(max_steps),
        autonomous=autonomous,
        root_finder=root_finder,
        controller_kw=controller_kw,
    )
    result = SimulationResult(
        system=system,
        omega=omega,
        rub_limit=rub_limit,
        t0=t0,
        autonomous=autonomous,
        solver=type(solver).__name__,
        **out,
    )
    if throw:
        result = _raise_on_failure(result)
    return result


def _spectrum_ratio(system, omega, q0, t0):
    """(|λ|max/ω_w, |λ|max, ω_w) of the Jacobian at `q0` and the speed at `t0`, or None when the
    inputs are traced."""
    om = omega.omega(t0) if isinstance(omega, AbstractSpeedProfile) else omega
    leaves = [x for x in jax.tree_util.tree_leaves((system, om, q0)) if isinstance(x, jax.Array)]
    if not all(v.is_concrete(x) for x in leaves):
        return None
    # The program `linear_stability` compiles for this system (one compile serves both).
    _, modes = _jacobian_modes(system, q0, jnp.asarray(om, q0.dtype))
    lam = np.asarray(modes.eigenvalues)
    fastest = float(np.max(np.abs(lam)))
    osc = lam[lam.imag > 1e-9 * (fastest + 1.0)]
    whirl = float(osc[np.argmax(osc.real)].imag) if osc.size else max(float(om), 1e-12)
    return fastest / whirl, fastest, whirl


def _choose_solver(system, omega, q0, t0, t1, solver, max_steps):
    """The solver ("auto": by the spectrum at `q0`) and the step budget (None: by the run's
    length in whirl periods and, for an explicit solver, its stability-bound steps)."""
    import diffrax

    auto = solver is None or (isinstance(solver, str) and solver == "auto")
    if isinstance(solver, str) and not auto:
        raise ValueError(
            f'solver = {solver!r} is invalid: must be "auto", None or a diffrax solver'
        )
    spectrum = None
    if auto or max_steps is None:
        spectrum = _spectrum_ratio(system, omega, q0, t0)
    if auto:
        stiff = spectrum is not None and spectrum[0] > STIFF_RATIO
        solver = diffrax.Kvaerno5() if stiff else diffrax.Tsit5()
    if max_steps is None:
        if spectrum is None or not _concrete(t0, t1):
            max_steps = MIN_MAX_STEPS
        else:
            _, fastest, whirl = spectrum
            span = float(t1) - float(t0)
            steps = ACCURACY_STEPS_PER_PERIOD * span * whirl / (2 * np.pi)
            if not isinstance(solver, diffrax.AbstractImplicitSolver):
                steps = max(steps, span * fastest / 3.0)
            max_steps = max(MIN_MAX_STEPS, 1 << int(np.ceil(np.log2(4 * steps + 1))))
    elif int(max_steps) < 1:
        raise ValueError(f"max_steps = {max_steps!r} is invalid: must be an integer >= 1")
    return solver, int(max_steps)


def _raise_on_failure(result: SimulationResult) -> SimulationResult:
    ok = result.succeeded
    if _concrete(ok, result.t_final, result.q_final):
        if not bool(ok):
            sysm = result.system
            q = result.q_final
            tt = None if result.autonomous else result.t_final
            eps = np.asarray(sysm.eccentricity_ratios(q, tt))
            eps_rub = np.asarray(rub_ratios(sysm, q, tt))
            raise SimulationError(
                f"simulate failed at t = {float(result.t_final):.9g} s "
                f"({message(result.status)}; steps taken: "
                f"{int(result.stats['num_steps'])}). The state there has eccentricity ratio "
                f"ε = {np.array2string(eps, precision=4)} (film-based ε_rub = "
                f"{np.array2string(eps_rub, precision=4)}). Pass throw=False to get the partial "
                "result.",
                result.status,
            )
        return result
    ts = eqx.error_if(
        result.ts,
        ~jnp.all(ok),
        "simulate failed (max_steps reached or the solver's step size collapsed, e.g. a journal "
        "driven into the bearing shell); pass throw=False and read result.status / t_final",
    )
    return eqx.tree_at(lambda r: r.ts, result, ts)


def _fmt(x):
    return f"{float(x):.6g}" if v.is_concrete(x) else "<traced>"


def _fmt_vec(x):
    return np.array2string(np.asarray(x), precision=4) if v.is_concrete(x) else "<traced>"
