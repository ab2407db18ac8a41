"""Equilibrium of the balanced rotor, q*(Ω): f(q*, Ω) = 0."""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import optimistix as optx
from jaxtyping import Array, Float

from .. import _validation as v
from ..bearing._base import Scalar
from ..bearing._static import static_position
from ..system._base import AbstractSystem


class EquilibriumResult(eqx.Module):
    """q*(Ω). Fields: `q` (the state, velocities zero), `omega` [rad/s], `residual` (the largest
    unbalanced generalized force per rotor weight M g), `eccentricity` (ε per bearing), `steps`,
    `converged` (bool)."""

    q: Float[Array, " n"]
    omega: Scalar
    residual: Scalar
    eccentricity: Array
    steps: Array
    converged: Array


@eqx.filter_jit
def equilibrium_guess(system: AbstractSystem, omega):
    """A starting state: each bearing's static solution under its rigid-support load, and the rest
    of the system in static equilibrium with those journal positions."""
    positions = []
    done = []  # identical (bearing, load) pairs, e.g. the Jeffcott rotor's two ends, solve once
    for b, w in zip(system.bearings, system.static_bearing_loads()):
        for b0, w0, pos in done:
            if b0 is b and w0 is w:
                positions.append(pos)
                break
        else:
            x, y, _ = static_position(b, w, omega)
            positions.append((x, y))
            done.append((b, w, (x, y)))
    return system.assemble_static_guess(positions)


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


@eqx.filter_jit
def _solve(system, omega, q0, solver, max_steps):
    idx = system.index
    disp = idx.displacements
    scale = _scale(system)
    residual = _residual_fn(system)
    args = (system.unchecked(), omega, scale)
    sol = optx.root_find(
        residual, solver, q0[disp] / scale, args=args, max_steps=max_steps, throw=False
    )
    q = jnp.zeros((idx.n,), q0.dtype).at[disp].set(sol.value * scale)
    res = jnp.max(jnp.abs(residual(sol.value, args)))
    inside = system.inside_clearance(q)
    ok = (sol.result == optx.RESULTS.successful) & (res < 1e-8) & inside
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
    Differentiable by the implicit function theorem (optimistix `ImplicitAdjoint`).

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
    if throw:
        q = v.check(
            "equilibrium",
            q,
            ~inside,
            f"the journal reaches the bearing shell at omega = {v.fmt_value(omega)} rad/s (no equilibrium "
            f"inside the clearance; last residual max|force|/(M g) = {v.fmt_value(res)})",
        )
        q = v.check(
            "equilibrium",
            q,
            ~ok,
            f"Newton did not converge at omega = {v.fmt_value(omega)} rad/s "
            f"(last residual max|force|/(M g) = {v.fmt_value(res)})",
        )
    return EquilibriumResult(
        q=q,
        omega=omega,
        residual=res,
        eccentricity=system.eccentricity_ratios(q),
        steps=steps,
        converged=ok,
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
        )
    ecc = jax.vmap(system.eccentricity_ratios)(qs)
    return EquilibriumResult(
        q=qs, omega=omegas, residual=res, eccentricity=ecc, steps=steps, converged=ok
    )


@eqx.filter_jit
def _branch(system, omegas, q0, solver, max_steps):
    """Natural continuation along `omegas`. A speed whose solve failed (no equilibrium inside the
    clearance, e.g. a heavily loaded journal at a very low speed, or Newton not converged) does not
    poison the rest: the next speed starts again from `equilibrium_guess` instead of the failed
    iterate. (Under `vmap` the `lax.cond` becomes a select that computes the guess, a static
    Levenberg–Marquardt solve, at every speed: 142 against 27 ms per point on an 8×32 Jeffcott
    sweep. Restarting from the last converged state instead was tried and dropped: a mid-scan
    failure then cascaded to every later speed and lost Hopf points on a preload grid.)"""

    def step(carry, om):
        q, ok_prev = carry
        start = jax.lax.cond(
            ok_prev, lambda: q, lambda: equilibrium_guess(system, om).astype(q.dtype)
        )
        q1, res, steps, ok, _ = _solve(system, om, start, solver, max_steps)
        return (q1, ok), (q1, res, steps, ok)

    _, out = jax.lax.scan(step, (q0, jnp.asarray(True)), omegas)
    return out
