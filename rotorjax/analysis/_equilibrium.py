"""Equilibrium of the balanced rotor, q*(Ω): f(q*, Ω) = 0."""

from __future__ import annotations

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
import jax.tree_util as jtu
import lineax as lx
import optimistix as optx
from jaxtyping import Array, Float

from .. import _programs, _validation as v
from .._compat import implicit_root
from .._results import EquilibriumError, Status
from ..bearing._base import Scalar
from ..bearing._static import static_position
from ..system._base import AbstractSystem


class EquilibriumResult(eqx.Module):
    """q*(Ω). Fields: `q` (the state, velocities zero), `omega` [rad/s], `residual` (the largest
    unbalanced generalized force per rotor weight M g), `eccentricity` (ε per bearing), `steps`,
    `converged` (bool), `status` (`SUCCESS`, `SHELL` when an iterate or the solution leaves the
    clearance, `EQUILIBRIUM_NOT_CONVERGED`; see `rotorjax._results`)."""

    q: Float[Array, " n"]
    omega: Scalar
    residual: Scalar
    eccentricity: Array
    steps: Array
    converged: Array
    status: Array | None = None


def equilibrium_guess(system: AbstractSystem, omega):
    """A starting state: each bearing's static solution under its rigid-support load, and the rest
    of the system in static equilibrium with those journal positions."""
    # One compiled program for the checked and the unchecked system alike (the guess needs no
    # shell check: `static_position` keeps each journal inside its shell), and for a float or a
    # traced speed.
    omega = jnp.asarray(omega, dtype=jnp.result_type(float))
    return _equilibrium_guess(system.unchecked(), omega)


@_programs.jit
def _equilibrium_guess(system, omega):
    positions = []
    internal = []  # the own states (tilting pads) of each bearing that has them, in q's order
    shared = system._shared_bearings()
    done = []  # identical (bearing, load) pairs, e.g. the Jeffcott rotor's two ends, solve once
    for k, (b, w) in enumerate(zip(system.bearings, system.static_bearing_loads())):
        hit = next((d for d in done if d[0] is b and d[1] is w), None)
        if hit is None:
            if b.n_internal_states:
                x, y, own, _ = b.static_state(w, omega)
            else:
                (x, y, _), own = static_position(b, w, omega), None
            hit = (b, w, (x, y), own)
            done.append(hit)
        positions.append(hit[2])
        if shared[k] == k and b.n_internal_states:
            internal.append(hit[3])
    return system.assemble_static_guess(positions, internal or None)


def _scale(system):
    return jnp.min(jnp.stack([b.clearance for b in system.bearings]))


def _residual_fn(system):
    idx = system.index
    disp = idx.displacements

    def residual(u, args):
        sys_, omega, scale = args
        q = jnp.zeros((idx.n,), u.dtype).at[disp].set(u * scale)
        return sys_.force_residual(q, omega)

    return residual


class _ZeroRhsSolver(lx.AbstractLinearSolver):
    """`inner` (optimistix's default for the implicit adjoint), except that a right-hand side of
    exact zeros gets the exact solution zero, whatever the operator.

    The reverse pass of a root find solves Jᵀ w = (cotangent of the root). A failed solve's
    outputs are masked (NaN value, `converged`/`found` False), so the cotangent reaching its root
    is exactly zero, and so is the exact w. But J is evaluated at the failed iterate (NaN), or at
    the stand-in `_implicit_root` is given instead, where it may be singular; `inner` would
    return NaN there, which lineax turns into an error (a reverse pass always solves with
    `throw=True`). Any other right-hand side gets `inner`'s answer and status unchanged, so a
    singular adjoint at a converged root still raises. (Under `vmap` the test is per member.)"""

    inner: lx.AbstractLinearSolver = lx.AutoLinearSolver(well_posed=None)

    def init(self, operator, options):
        return self.inner.init(operator, options)

    def compute(self, state, vector, options):
        solution, result, stats = self.inner.compute(state, vector, options)
        zero = jnp.all(jnp.stack([jnp.all(x == 0) for x in jtu.tree_leaves(vector)]))
        solution = jtu.tree_map(lambda x: jnp.where(zero, jnp.zeros_like(x), x), solution)
        return solution, lx.RESULTS.where(zero, lx.RESULTS.successful, result), stats

    def transpose(self, state, options):
        return self.inner.transpose(state, options)

    def conj(self, state, options):
        return self.inner.conj(state, options)

    def assume_full_rank(self):
        return self.inner.assume_full_rank()


def _implicit_root(fn, y, args):
    """`y`, a root of `fn(·, args) = 0`, differentiable with respect to `args` by the implicit
    function theorem (optimistix `ImplicitAdjoint`, linearised at `y`, with `_ZeroRhsSolver`).

    The root finds solve forward only, on `stop_gradient(args)`, and attach their derivative
    here, so that a failed solve can be linearised at a finite stand-in `y` (its start) instead
    of at its failed iterate: reverse mode multiplies ∂fn/∂args by the (zero) adjoint, and at a
    NaN iterate NaN·0 = NaN. Where the solve converged, `y` is its root, and the derivative is
    exactly the one `optimistix.root_find` gives. Call it inside `filter_jit` (as the solves do),
    so that the leaves of `args` are arrays."""
    fn = eqx.filter_closure_convert(fn, y, args)
    return implicit_root(fn, jax.lax.stop_gradient(y), args, _ZeroRhsSolver())


def _finite_or_zero(x):
    """`x` with its non-finite entries 0, and no gradient: a stand-in start."""
    return jax.lax.stop_gradient(jnp.where(jnp.isfinite(x), x, 0.0))


@_programs.jit
def _solve(system, omega, q0, solver, max_steps):
    """One Newton solve from `q0`. Returns `(q, residual, steps, ok, inside)`; `q` is the last
    iterate whether or not it converged, differentiable (implicitly) only where `ok`: elsewhere
    its gradient is exactly zero (see `_implicit_root`)."""
    idx = system.index
    disp = idx.displacements
    scale = _scale(system)
    residual = _residual_fn(system)
    args = (system.unchecked(), omega, scale)
    args_s = jax.lax.stop_gradient(args)
    # The start carries Ω's batch axis (the `0·Ω`): under `vmap` over speeds, a start that does
    # not depend on Ω (a rotor on linear supports) is unbatched while the root is batched, and the
    # forward-mode derivative of the implicit root then fails (a scatter of rank-2 updates).
    u0 = jax.lax.stop_gradient(q0[disp] / scale + 0.0 * omega)
    sol = optx.root_find(residual, solver, u0, args=args_s, max_steps=max_steps, throw=False)

    def state(u, scale):
        return jnp.zeros((idx.n,), u.dtype).at[disp].set(u * scale)

    q_last = state(sol.value, args_s[2])
    res = jnp.max(jnp.abs(residual(sol.value, args_s)))
    inside = system.inside_clearance(q_last)
    ok = (sol.result == optx.RESULTS.successful) & (res < 1e-8) & inside
    # A failed solve is linearised at its start (inside the clearance, finite) and reports its
    # last iterate with no gradient: the double `where`, so that no NaN reaches a reverse pass.
    u = _implicit_root(residual, jnp.where(ok, sol.value, _finite_or_zero(u0)), args)
    q = jnp.where(ok, state(u, scale), q_last)
    return q, res, sol.stats["num_steps"], ok, inside


def equilibrium(
    system: AbstractSystem,
    omega,
    *,
    guess=None,
    solver: optx.AbstractRootFinder | None = None,
    max_steps: int = 64,
    throw: bool = True,
) -> EquilibriumResult:
    """The equilibrium of the balanced rotor at speed Ω.

    Newton's method (optimistix) on the acceleration equations, with the velocities zero and the
    unknowns scaled by the smallest clearance. The default start (`equilibrium_guess`) is each
    bearing's own static solution (a damped Newton, Levenberg–Marquardt, inside the clearance)
    under its rigid-support load: close enough that the full Newton stays inside the film. For a
    branch, pass the previous `q` as `guess` (continuation; see `equilibrium_branch`).
    Differentiable by the implicit function theorem (optimistix `ImplicitAdjoint`); where the
    solve failed (`converged` False, with `throw=False`), `q` is the last iterate and its
    gradient is exactly zero.

    **Arguments:**
    - `system`: any system. `omega`: speed [rad/s], > 0.
    - `guess`: a starting state (default `equilibrium_guess`).
    - `throw`: raise on failure (default). With `throw=False` read `converged`.

    **Raises:** a clear error giving Ω and the last residual when Newton fails, and the bearing's
    "journal reaches the bearing shell" error when an iterate or the solution leaves the clearance.
    """
    omega = v.positive("omega", jnp.asarray(omega, dtype=jnp.result_type(float)))
    q0 = equilibrium_guess(system, omega) if guess is None else jnp.asarray(guess)
    if q0.shape != (system.n_states,):
        raise ValueError(f"guess has shape {q0.shape}, but the system has {system.n_states} states")
    if solver is None:
        solver = optx.Newton(rtol=1e-11, atol=1e-11)
    q, res, steps, ok, inside = _solve(system, omega, q0, solver, max_steps)
    status = jnp.where(
        ~inside, Status.SHELL, jnp.where(ok, Status.SUCCESS, Status.EQUILIBRIUM_NOT_CONVERGED)
    ).astype(jnp.int32)
    if throw:
        q = v.check(
            "equilibrium",
            q,
            ~inside,
            f"the journal reaches the bearing shell at omega = {v.fmt_value(omega)} rad/s (no equilibrium "
            f"inside the clearance; last residual max|force|/(M g) = {v.fmt_value(res)})",
            error=partial(EquilibriumError, status=Status.SHELL),
        )
        q = v.check(
            "equilibrium",
            q,
            ~ok,
            f"Newton did not converge at omega = {v.fmt_value(omega)} rad/s "
            f"(last residual max|force|/(M g) = {v.fmt_value(res)})"
            + v.failure_cause(q.dtype, "", prefix="; "),
            error=partial(EquilibriumError, status=Status.EQUILIBRIUM_NOT_CONVERGED),
        )
    return EquilibriumResult(
        q=q,
        omega=omega,
        residual=res,
        eccentricity=system.eccentricity_ratios(q),
        steps=steps,
        converged=ok,
        status=status,
    )


def equilibrium_branch(
    system: AbstractSystem, omegas, *, solver=None, max_steps: int = 64, throw: bool = True
):
    """q*(Ω) along increasing speeds `omegas` by natural continuation (each solve starts from the
    last). **Returns** a batched `EquilibriumResult` (leading axis = speed)."""
    omegas = jnp.asarray(omegas, dtype=jnp.result_type(float))
    if solver is None:
        solver = optx.Newton(rtol=1e-11, atol=1e-11)
    q0 = equilibrium_guess(system, omegas[0])
    out = _branch(system, omegas, q0, solver, max_steps)
    qs, res, steps, ok = out
    if throw:
        qs = v.check(
            "equilibrium_branch",
            qs,
            ~jnp.all(ok),
            f"Newton did not converge at some speed (max residual {v.fmt_value(jnp.max(res))})",
            error=partial(EquilibriumError, status=Status.EQUILIBRIUM_NOT_CONVERGED),
        )
    ecc = jax.vmap(system.eccentricity_ratios)(qs)
    status = jnp.where(ok, Status.SUCCESS, Status.EQUILIBRIUM_NOT_CONVERGED).astype(jnp.int32)
    return EquilibriumResult(
        q=qs, omega=omegas, residual=res, eccentricity=ecc, steps=steps, converged=ok, status=status
    )


def _restart(system, omega, q, needed):
    """`equilibrium_guess(system, omega)` where `needed`, else `q`; a Newton start, so without
    gradient (the solve's implicit derivative does not depend on its start).

    Under `vmap`, `lax.cond` with a batched predicate becomes a select that computes the guess (a
    static Levenberg–Marquardt solve) for every member at every speed. A `while_loop` with a
    batched predicate runs its body only while some member needs it: zero times on a sweep
    without failures. Ω is threaded through the loop state and tied to the guess, because XLA's
    while-loop invariant code motion otherwise hoists the guess, which depends on loop-invariant
    values only, out of the loop and computes it anyway (the three variants' costs are in
    benchmarks/README.md, "Figures behind design choices")."""
    system, omega, q = jax.lax.stop_gradient((system, omega, q))

    def body(state):
        _, _, om = state
        guess = equilibrium_guess(system, om).astype(q.dtype)
        # `om` unchanged, but now a function of the guess (x == x is False for NaN, so XLA
        # cannot fold it): the next iteration's guess is no longer loop-invariant.
        return guess, jnp.asarray(False), jnp.where(guess[0] == guess[0], om, om + 1.0)

    start, _, _ = jax.lax.while_loop(lambda s: s[1], body, (q, needed, omega))
    return start


@_programs.jit
def _branch(system, omegas, q0, solver, max_steps):
    """Natural continuation along `omegas`. A speed whose solve failed (no equilibrium inside the
    clearance, e.g. a heavily loaded journal at a very low speed, or Newton not converged) does not
    poison the rest: the next speed starts again from `equilibrium_guess` instead of the failed
    iterate (`_restart`, which computes that guess only where it is needed, also under `vmap`).
    It does not restart from the last converged state: a mid-scan failure would then cascade to
    every later speed and lose Hopf points on a preload grid."""

    def step(carry, om):
        q, ok_prev = carry
        start = _restart(system, om, q, ~ok_prev)
        q1, res, steps, ok, _ = _solve(system, om, start, solver, max_steps)
        return (q1, ok), (q1, res, steps, ok)

    _, out = jax.lax.scan(step, (q0, jnp.asarray(True)), omegas)
    return out
