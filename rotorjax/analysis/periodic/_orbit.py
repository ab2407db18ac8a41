"""The periodic-orbit result and the vector fields the periodic-orbit analyses take.

Every solver here (shooting, harmonic balance) takes a rotorjax system (`AbstractSystem`,
balanced, at constant speed Ω [rad/s]), a `VectorField`, or a plain callable `fn(x, omega) -> ẋ`
(wrapped in a `VectorField` with unit scale); the last two let the same code run on textbook
normal forms. The solves work on the scaled state u = q/s of `rotorjax.analysis.simulate`
(positions in c_b, velocities in √(g c_b)). For a system the journal must stay inside its
bearing: a state at or beyond the shell makes the vector field NaN (as in `simulate`), and the
orbit reports it.
"""

from __future__ import annotations

from collections.abc import Callable

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array

from ..._results import PeriodicOrbitError as PeriodicOrbitError, Status, message, messages_for
from ...system._base import AbstractSystem
from .._simulate import is_autonomous, rub_ratios, state_scale

# The statuses of `PeriodicOrbit.status` (one vocabulary for the package: `rotorjax._results`).
CONVERGED = Status.CONVERGED
NOT_CONVERGED = Status.ORBIT_NOT_CONVERGED
FLOW_FAILED = Status.FLOW_FAILED
COLLAPSED = Status.COLLAPSED
WALL = Status.WALL
SUCCESS_MESSAGE = "periodic orbit found"
STATUS_MESSAGES = messages_for(
    (CONVERGED, NOT_CONVERGED, FLOW_FAILED, COLLAPSED, WALL), success=SUCCESS_MESSAGE
)

DEFAULT_RTOL = 1e-10
DEFAULT_N_SAVE = 256
COLLAPSE_AMPLITUDE = 1e-6  # orbit size [scaled units] below which it is an equilibrium


def orbit_status(ok, res, finite, size, max_rub) -> int:
    """The status of a solved orbit (shooting or harmonic balance): the solver's verdict `ok` and
    residual `res`, whether the sampled orbit is finite, its size (largest peak-to-peak, scaled
    units) and its largest film-based eccentricity ratio."""
    if not bool(ok):
        return FLOW_FAILED if not np.isfinite(float(res)) else NOT_CONVERGED
    if not finite:
        return FLOW_FAILED
    if size < COLLAPSE_AMPLITUDE:
        return COLLAPSED
    if max_rub >= 1.0:
        return WALL
    return CONVERGED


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
        bad, q_safe = self._outside(q)
        dq = self.system.f(q_safe, omega)
        return jnp.where(bad, jnp.nan, dq / self.scale)

    def _outside(self, q):
        """(whether q is outside the shell or not finite, q or zeros there). Outside the shell the
        film force is undefined: `rhs` and `jacobian` are NaN there without calling the bearing,
        so that an adaptive step is rejected (as in `simulate`)."""
        bad = ~(jnp.max(rub_ratios(self.system, q)) < 1.0) | ~jnp.all(jnp.isfinite(q))
        return bad, jnp.where(bad, jnp.zeros_like(q), q)

    def jacobian(self, u, omega):
        """∂rhs/∂u in scaled units, NaN where `rhs` is. A system's comes from `jacobian` (four
        tangents per distinct bearing instead of n through every film solve); a generic field's
        from `jax.jacfwd`."""
        if self.system is None:
            return jax.jacfwd(lambda v: self.rhs(v, omega))(u)
        return self.linearise(u, omega)[1]

    def linearise(self, u, omega, *, speed=False):
        """(`rhs`, `jacobian`) at u, from one pass through the films for a system (its
        `linearise`; compiled, an unused `rhs` is dropped). With `speed=True`, ∂rhs/∂Ω too, as
        the same pass's fifth tangent."""
        if self.system is None:  # one jacfwd over (u[, Ω]), with the value as its aux
            omega = jnp.asarray(omega, u.dtype)
            z = jnp.concatenate([u, omega[None]]) if speed else u

            def g(z):
                out = self.rhs(z[:-1], z[-1]) if speed else self.rhs(z, omega)
                return out, out

            D, f = jax.jacfwd(g, has_aux=True)(z)
            return (f, D[:, :-1], D[:, -1]) if speed else (f, D)
        bad, q_safe = self._outside(u * self.scale)
        out = self.system.linearise(q_safe, omega, speed=speed)
        dq, J = out[0] / self.scale, out[1] * self.scale[None, :] / self.scale[:, None]
        out = (dq, J) + ((out[2] / self.scale,) if speed else ())
        return tuple(jnp.where(bad, jnp.nan, x) for x in out)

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


def semi_amplitude(x):
    """(max − min)/2 of a periodic sampled signal, each extreme refined by a parabola through
    its three neighbouring samples (error O(h⁴) instead of O(h²)). Pure JAX (traceable)."""

    def peak(y):
        i = jnp.argmax(y)
        a, b, c = y[i - 1], y[i], y[(i + 1) % y.shape[0]]
        den = a - 2 * b + c
        return jnp.where(den < 0, b - 0.125 * (a - c) ** 2 / jnp.where(den < 0, den, -1.0), b)

    return 0.5 * (peak(x) + peak(-x))


def _semi_amplitude(signal) -> float:
    """`semi_amplitude` of a sampled signal, as a Python float."""
    return float(semi_amplitude(jnp.asarray(signal, dtype=jnp.result_type(float))))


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
      others; `stable`: spectral_radius < 1; `relaxation_time` τ = T/(−ln ρ) [s], the time in
      which a stable cycle's slowest disturbance decays by e (ρ the spectral radius; inf when
      ρ ≥ 1).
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
    - `centre`: the state averaged over the period; `scaled_state(factor)`: a start `factor` ×
      the cycle's offset from it, to check the cycle's stability by simulation.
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
        return message(self.status, success=SUCCESS_MESSAGE)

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

    @property
    def relaxation_time(self) -> float:
        rho = self.spectral_radius
        return float(self.period) / -float(np.log(rho)) if 0.0 < rho < 1.0 else float("inf")

    @property
    def centre(self) -> np.ndarray:
        """The orbit's centre: its state averaged over one period (the samples are uniform in
        time), shape `(n,)`. For a whirl about a stable or unstable equilibrium it lies near that
        equilibrium; the two differ by the cycle's mean shift, which grows with its amplitude."""
        return np.asarray(self.orbit).mean(axis=0)

    def scaled_state(self, factor: float) -> np.ndarray:
        """The state at t = 0 moved along its offset from `centre` to `factor` times that
        offset: `centre + factor·(state − centre)`, shape `(n,)`. `factor` 1 is `state` itself;
        0.9 and 1.1 start a simulation just inside and just outside the cycle, the test of its
        stability that a transient gives (a stable cycle draws both back, an unstable one sends
        them apart). **Raises** `ValueError` for a non-finite `factor`."""
        factor = float(factor)
        if not np.isfinite(factor):
            raise ValueError(f"factor = {factor} is invalid: must be a finite number")
        centre = self.centre
        return centre + factor * (np.asarray(self.state) - centre)
