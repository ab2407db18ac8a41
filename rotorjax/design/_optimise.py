"""Gradient-based bearing design optimisation with box bounds and inequality constraints.

**Method.**
- *Box bounds* by a smooth, bounded reparametrisation, θ = lo + (hi − lo)(1 + sin z)/2, so every
  trial design is inside [lo, hi]. A bound is reached at finite z (z = ±π/2), where the objective
  is locally quadratic in z, so an optimum on a bound converges like an interior one (a logistic
  map would push z to infinity).
- *Constraints* g(θ) ≤ 0 by the Powell–Hestenes–Rockafellar augmented Lagrangian, each normalised
  by |bound|; where the bound is (nearly) 0, by |its starting value|; where that is (nearly) 0 or
  not finite too, by the quantity's natural unit (`natural_unit`: Ω_op, c_b, μΩ_op(R/c_b)², 1).
  "Nearly 0" is below 1e-3 of the natural unit, so no scale is 0 or NaN. The objective is
  normalised the same way, by |f(θ0)| or its natural unit:
  M(z; λ, ρ) = s·f(θ)/|f(θ0)| + Σ_i [max(0, λ_i + ρ g_i)² − λ_i²]/(2ρ), with s = −1 to maximise.
  Each outer iteration minimises M over z with optimistix BFGS (Armijo backtracking; the
  gradient of M by reverse-mode autodiff, through the implicit adjoints of the equilibrium and
  Hopf-point solves), then updates λ_i ← max(0, λ_i + ρ g_i), and raises ρ ×10 when the largest
  violation did not fall below a quarter of the previous one.
- A trial design whose solves fail (no Hopf point in the speed range, no equilibrium) has
  M = +∞, so the line search rejects it. The *starting* design must be evaluable: where its
  objective fails, `optimise` raises a `ValueError`; where a constrained quantity fails, it does
  not start (status "infeasible"). Both messages name the quantity, the solve that failed and
  why (`failure_cause`), and the starting design.
- *Infeasible* problems: when the outer iterations end (or ρ reaches `rho_max`) with a violation
  above `feasibility_tol`, the result says so (`feasible=False`, `design=None`) and, with
  `throw=True`, `optimise` raises `InfeasibleDesignError` naming each violated constraint.

`optimise` itself is a Python driver (it records the history and decides the outer loop); each
BFGS step is one jitted function, compiled once per problem structure and shared between calls.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from .. import _programs
from .._compat import minimiser_aux, minimiser_terminated, minimiser_value
from ..system._base import AbstractSystem
from ._parameters import DesignParameter, as_parameter
from ._quantities import (
    DEFAULT_MAX_WHIRL_RATIO,
    QUANTITIES,
    Conditions,
    check_quantity,
    evaluate,
    failure_cause,
    natural_unit,
)

SCALE_FLOOR = 1e-3
"""A bound or starting value below this fraction of the quantity's natural unit is "nearly 0" and
does not serve as its scale."""


class InfeasibleDesignError(ValueError):
    """`optimise` ended without a design that satisfies the constraints."""


class Constraint(eqx.Module):
    """A requirement `lower <= quantity <= upper` on one named quantity (see
    `rotorjax.design.QUANTITIES`), evaluated under the problem's `Conditions`. Give `lower`,
    `upper` or both (SI units of the quantity)."""

    quantity: str = eqx.field(static=True)
    lower: jax.Array | None
    upper: jax.Array | None

    def __init__(self, quantity: str, *, lower=None, upper=None):
        self.quantity = check_quantity(quantity)
        if lower is None and upper is None:
            raise ValueError(f"Constraint({quantity!r}) is invalid: give lower, upper or both")
        self.lower = None if lower is None else jnp.asarray(lower, dtype=jnp.result_type(float))
        self.upper = None if upper is None else jnp.asarray(upper, dtype=jnp.result_type(float))
        if lower is not None and upper is not None and not float(lower) < float(upper):
            raise ValueError(
                f"Constraint({quantity!r}, lower={float(lower):.6g}, upper={float(upper):.6g}) is "
                "invalid: need lower < upper"
            )

    def sides(self):
        """[(+1, upper)] and/or [(−1, lower)]: each side as g = sign·(value − bound) ≤ 0."""
        out = []
        if self.lower is not None:
            out.append((-1.0, self.lower))
        if self.upper is not None:
            out.append((1.0, self.upper))
        return out


def supercritical(margin: float = 0.0) -> Constraint:
    """The bifurcation at Ω_th is supercritical: ℓ̂ ≤ −`margin` (normalised l1)."""
    return Constraint("l1", upper=-float(margin))


class _Problem(eqx.Module):
    params: tuple[DesignParameter, ...] = eqx.field(static=True)
    names: tuple[str, ...] = eqx.field(static=True)
    sign: float = eqx.field(static=True)
    c_sign: tuple[float, ...] = eqx.field(static=True)
    c_index: tuple[int, ...] = eqx.field(static=True)
    lo: jax.Array
    hi: jax.Array
    c_bound: jax.Array
    f_scale: jax.Array
    c_scale: jax.Array
    conditions: Conditions

    def design(self, z):
        return self.lo + (self.hi - self.lo) * 0.5 * (1.0 + jnp.sin(z))

    def violations(self, vals):
        """g_i = sign_i (value − bound)/scale_i (≤ 0 feasible), NaN-safe (a failed solve is +∞)."""
        c = vals[jnp.asarray(self.c_index, dtype=int)] if self.c_index else vals[:0]
        g = jnp.asarray(self.c_sign, dtype=vals.dtype) * (c - self.c_bound) / self.c_scale
        return jnp.where(jnp.isnan(g), jnp.inf, g)


def _scales(bounds, starts, units):
    """The normalisation of each constraint side (or of the objective, with bound 0): |bound|;
    where that is nearly 0 (below `SCALE_FLOOR` × the natural unit), |start|; where that is nearly
    0 or not finite too (a failed solve), the natural unit. Always finite and > 0."""
    b = np.abs(np.asarray(bounds, dtype=float))
    s = np.abs(np.asarray(starts, dtype=float))
    u = np.asarray(units, dtype=float)
    u = np.where(np.isfinite(u) & (u > 0), u, 1.0)
    floor = SCALE_FLOOR * u
    s_ok = np.isfinite(s) & (s >= floor)
    return np.where(np.isfinite(b) & (b >= floor), b, np.where(s_ok, s, u))


def _apply(params, system, theta):
    for k, p in enumerate(params):
        system = p.set(system, theta[k])
    return system


def _merit_of(problem, vals, lam, rho):
    f = problem.sign * vals[0] / problem.f_scale
    g = problem.violations(vals)
    psi = (jnp.maximum(0.0, lam + rho * g) ** 2 - lam**2) / (2.0 * rho)
    return f + jnp.sum(psi)


def _merit(z, args):
    problem, system, lam, rho = args
    theta = problem.design(z)
    vals = evaluate(_apply(problem.params, system, theta), problem.names, problem.conditions)
    ok = jnp.isfinite(_merit_of(problem, jax.lax.stop_gradient(vals), lam, rho))
    # A failed trial design (a NaN quantity: an infinite violation) has M = +∞ and an exactly
    # zero gradient: the double `where`, as in `evaluate` (the penalty's derivative at g = +∞ is
    # ∞, and ∞·0 = NaN would be sent back to the violations). BFGS differentiates accepted
    # points only (optimistix takes the gradient inside a `lax.cond` on acceptance), but under
    # `vmap` that `cond` is a select that differentiates every trial.
    safe = jnp.where(ok, vals, jnp.zeros_like(vals))
    return jnp.where(ok, _merit_of(problem, safe, lam, rho), jnp.inf), vals


@_programs.jit
def _step(solver, y, args, state):
    y, state, _ = solver.step(_merit, y, args, {}, state, frozenset())
    return y, state


def _init(solver, y, args, n_vals):
    f_struct = jax.ShapeDtypeStruct((), y.dtype)
    aux_struct = jax.ShapeDtypeStruct((n_vals,), y.dtype)
    return solver.init(_merit, y, args, {}, f_struct, aux_struct, frozenset())


@dataclasses.dataclass(frozen=True)
class OptimiseResult:
    """The outcome of `optimise`.

    - `status`: "converged", "max_steps" (the step budget ran out with the constraints met) or
      "infeasible"; `feasible`; `message`.
    - `design`: {name: value} of the final design, **None when infeasible**; `system`: the
      system with it (None when infeasible); `last_iterate`: {name: value} of the last iterate
      whatever the status (the least-violating point found when infeasible).
    - `start`: {name: value}; `objective_start`, `objective`: the objective at the start and at
      the last iterate (SI); `constraints`: one dict per constraint side at the last iterate
      (`quantity`, `bound`, `kind` "lower"/"upper", `value`, `start`, `satisfied`).
    - `history`: arrays over accepted BFGS iterates: `design` (k, P), `objective` (k,),
      `values` (k, Q: every quantity, objective first), `merit` (k,), `outer` (k,) (the outer
      iteration); `n_evaluations`: objective-and-gradient evaluations (each one forward solve of
      every quantity plus one reverse pass), `n_outer`.
    """

    status: str
    feasible: bool
    message: str
    design: dict | None
    system: AbstractSystem | None
    last_iterate: dict
    start: dict
    objective_name: str
    objective_start: float
    objective: float
    constraints: list
    history: dict
    n_evaluations: int
    n_outer: int
    names: tuple

    @property
    def constraints_satisfied(self) -> bool:
        return all(c["satisfied"] for c in self.constraints)


def _bounds(params, bounds):
    if bounds is None:
        raise ValueError("bounds = None is invalid: give (lo, hi) for every design parameter")
    if isinstance(bounds, dict):
        missing = [p.name for p in params if p.name not in bounds]
        if missing:
            raise ValueError(f"bounds is invalid: no (lo, hi) for {', '.join(missing)}")
        pairs = [bounds[p.name] for p in params]
    else:
        pairs = list(bounds)
        if len(pairs) != len(params):
            raise ValueError(
                f"bounds has {len(pairs)} entries, but there are {len(params)} design parameters"
            )
    lo, hi = [], []
    for p, pair in zip(params, pairs):
        a, b = (float(x) for x in pair)
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise ValueError(
                f"bounds for {p.name!r} = ({a:.6g}, {b:.6g}) is invalid: need lo < hi, finite"
            )
        lo.append(a)
        hi.append(b)
    return np.array(lo), np.array(hi)


def optimise(
    system: AbstractSystem,
    design_params: Sequence,
    objective: str,
    constraints: Sequence[Constraint] = (),
    bounds=None,
    *,
    omega_range,
    omega_operating,
    maximise: bool = True,
    start=None,
    n_scan: int = 24,
    max_whirl_ratio: float = DEFAULT_MAX_WHIRL_RATIO,
    max_steps: int = 30,
    max_outer: int = 8,
    rtol: float = 1e-7,
    atol: float = 1e-9,
    feasibility_tol: float = 1e-4,
    rho0: float = 10.0,
    rho_max: float = 1e7,
    throw: bool = True,
) -> OptimiseResult:
    """Optimise a bearing design: maximise (or minimise) `objective` over `design_params` within
    `bounds`, subject to `constraints` (see the module docstring for the method).

    **Arguments:**
    - `system`: the starting system; the parameters start from its values (or `start`).
    - `design_params`: `DesignParameter`s or names from `rotorjax.design.PARAMETERS`
      ("preload", "slenderness", "clearance_ratio", "viscosity", "pedestal_stiffness", ...).
    - `objective`: a quantity name from `rotorjax.design.QUANTITIES` ("threshold", "margin",
      "log_decrement", "l1", "min_film", "max_pressure", "eccentricity").
    - `constraints`: `Constraint`s (e.g. `supercritical()`, `Constraint("min_film", lower=20e-6)`).
    - `bounds`: (lo, hi) per parameter (a sequence aligned with `design_params`, or a dict by
      parameter name), SI.
    - `omega_range` (lo, hi) [rad/s]: the Hopf-point search range; `omega_operating` [rad/s]: the
      operating speed for the margin, log decrement and film quantities; `n_scan`: threshold scan;
      `max_whirl_ratio`: the modes the threshold search and the log decrement consider (as in
      `analysis.threshold_speed`).
    - `maximise`: maximise (default) or minimise.
    - `max_steps`: BFGS steps per outer iteration; `max_outer`: augmented-Lagrangian iterations;
      `rtol`, `atol`: BFGS (Cauchy) termination on z and the merit; `feasibility_tol`: the largest
      normalised violation accepted; `rho0`, `rho_max`: the penalty.
    - `throw`: raise `InfeasibleDesignError` when no feasible design is found (default); with
      `throw=False` read `feasible`/`status` (the result then has `design=None`).

    **Returns:** `OptimiseResult`.

    **Raises:** `ValueError` for invalid arguments, and when the objective cannot be evaluated at
    the starting design (naming the failed solve and the design); `InfeasibleDesignError` (with
    `throw=True`) when no feasible design is found, or when a constrained quantity cannot be
    evaluated at the start.
    """
    params = tuple(as_parameter(p) for p in design_params)
    if not params:
        raise ValueError("design_params is empty: give at least one design parameter")
    names = [p.name for p in params]
    if len(set(names)) != len(names):
        raise ValueError(f"design_params = {names} is invalid: each parameter once")
    objective = check_quantity(objective)
    constraints = tuple(constraints)
    for c in constraints:
        if not isinstance(c, Constraint):
            raise ValueError(f"constraint {c!r} is invalid: must be a rotorjax.design.Constraint")
    lo, hi = _bounds(params, bounds)
    conditions = Conditions(
        omega_range, omega_operating, n_scan=n_scan, max_whirl_ratio=max_whirl_ratio
    )

    if start is None:
        theta0 = np.array([float(p.get(system)) for p in params])
    else:
        theta0 = np.asarray(start, dtype=float).reshape(-1)
        if theta0.shape != (len(params),):
            raise ValueError(
                f"start has {theta0.size} values, but there are {len(params)} design parameters"
            )
    for p, t, a, b in zip(params, theta0, lo, hi):
        if not a <= t <= b:
            raise ValueError(
                f"the start of design parameter {p.name!r} = {t:.6g} is invalid: it must lie inside "
                f"its bounds [{a:.6g}, {b:.6g}]"
            )

    # The quantities: the objective first, then each constraint's quantity once.
    qnames = [objective]
    for c in constraints:
        if c.quantity not in qnames:
            qnames.append(c.quantity)
    sides = [(c.quantity, s, bound) for c in constraints for s, bound in c.sides()]
    c_index = tuple(qnames.index(q) for q, _, _ in sides)
    c_sign = tuple(s for _, s, _ in sides)
    c_bound = jnp.asarray([float(b) for _, _, b in sides], dtype=jnp.result_type(float))
    nc = len(sides)

    # z0 (interior: sin z = ±1 exactly would have a zero gradient)
    u = np.clip(2.0 * (theta0 - lo) / (hi - lo) - 1.0, -0.999, 0.999)
    z = jnp.asarray(np.arcsin(u))
    dtype = z.dtype
    problem = _Problem(
        params=params,
        names=tuple(qnames),
        sign=-1.0 if maximise else 1.0,
        c_sign=c_sign,
        c_index=c_index,
        lo=jnp.asarray(lo, dtype),
        hi=jnp.asarray(hi, dtype),
        c_bound=c_bound,
        f_scale=jnp.ones((), dtype),
        c_scale=jnp.ones((nc,), dtype),
        conditions=conditions,
    )
    solver = optx.BFGS(rtol=rtol, atol=atol)
    lam = jnp.zeros((nc,), dtype)
    rho = jnp.asarray(rho0, dtype)

    # The start, forward only: it sets the scales, and a failed solve there is reported below
    # (its gradient would be exactly zero, and BFGS could not move).
    theta_start = np.asarray(problem.design(z))
    system_start = _apply(params, system, jnp.asarray(theta_start, dtype))
    vals0 = np.asarray(evaluate(system_start, problem.names, conditions))
    n_eval = 0
    at = ", ".join(f"{n} = {t:.6g}" for n, t in zip(names, theta_start))

    def failed(i):
        q = qnames[i]
        cause = failure_cause(system_start, q, conditions)
        return f"{q} ({QUANTITIES[q][0]}) = {vals0[i]:.6g}: {cause}"

    if not math.isfinite(vals0[0]):
        raise ValueError(
            f"optimise: the starting design ({at}) cannot be evaluated: the objective "
            f"{failed(0)}. Check omega_range (the Hopf point must lie inside it) and "
            "omega_operating (an equilibrium inside the clearance), or give another start"
        )
    units = [natural_unit(q, system_start, conditions) for q in qnames]
    c_start = vals0[list(c_index)] if nc else np.zeros(0)
    c_scale = _scales(np.asarray(c_bound), c_start, [units[i] for i in c_index])
    f_scale = _scales([0.0], [vals0[0]], [units[0]])[0]
    problem = eqx.tree_at(
        lambda p: (p.f_scale, p.c_scale),
        problem,
        (jnp.asarray(f_scale, dtype), jnp.asarray(c_scale, dtype)),
    )
    finish = functools.partial(
        _finish,
        throw=throw,
        problem=problem,
        params=params,
        system=system,
        names=names,
        qnames=qnames,
        sides=sides,
        c_index=c_index,
        theta0=theta0,
        vals0=vals0,
        feasibility_tol=feasibility_tol,
    )
    bad_start = [i for i in sorted(set(c_index)) if not math.isfinite(vals0[i])]
    if bad_start:
        # M = +∞ at z0 and every gradient is meaningless: BFGS cannot move, so do not start.
        message = (
            f"the optimisation did not start: at the starting design ({at}) the constrained "
            + "; ".join(failed(i) for i in bad_start)
            + ". Give a start where every constrained quantity can be evaluated, or change "
            "omega_range / omega_operating"
        )
        return finish(
            status="infeasible",
            feasible=False,
            message=message,
            hist=([np.asarray(z)], [vals0], [np.inf], [0]),
            n_eval=n_eval,
            n_outer=0,
        )

    hist_z, hist_vals, hist_merit, hist_outer = [], [], [], []
    prev_viol = np.inf
    n_outer = 0
    status = "max_steps"
    y = z
    converged_inner = False
    for outer in range(max_outer):
        n_outer = outer + 1
        args = (problem, system, lam, rho)
        state = _init(solver, y, args, len(qnames))
        converged_inner = False
        for _ in range(max_steps):
            y, state = _step(solver, y, args, state)
            n_eval += 1
            if not hist_z or not np.array_equal(np.asarray(y), hist_z[-1]):
                hist_z.append(np.asarray(y))
                hist_vals.append(np.asarray(minimiser_aux(state)))
                hist_merit.append(float(minimiser_value(state)))
                hist_outer.append(outer)
            if bool(minimiser_terminated(state)):
                converged_inner = True
                break
        vals = np.asarray(minimiser_aux(state))
        if nc == 0:
            break
        g = np.asarray(problem.violations(jnp.asarray(vals)))
        viol = float(np.max(np.maximum(g, 0.0)))
        lam_new = np.maximum(0.0, np.asarray(lam) + float(rho) * g)
        lam_step = float(np.max(np.abs(lam_new - np.asarray(lam))))
        if (
            viol <= feasibility_tol
            and converged_inner
            and lam_step <= 1e-3 * (1.0 + float(np.max(np.abs(lam_new))))
        ):
            break
        if float(rho) >= rho_max and viol > feasibility_tol and viol > 0.25 * prev_viol:
            break  # the penalty is spent and the violation no longer falls: infeasible
        if viol > 0.25 * prev_viol:
            rho = jnp.minimum(rho * 10.0, rho_max)
        prev_viol = min(prev_viol, viol)
        lam = jnp.asarray(np.where(np.isfinite(lam_new), lam_new, 0.0), dtype)

    vals = np.asarray(hist_vals[-1])
    g = np.asarray(problem.violations(jnp.asarray(vals))) if nc else np.zeros(0)
    feasible = bool(np.all(g <= feasibility_tol)) and math.isfinite(vals[0])
    if not feasible:
        status = "infeasible"
        bad = "; ".join(
            f"{q} = {vals[i]:.6g} (needs {'<=' if sgn > 0 else '>='} {float(b):.6g})"
            for (q, sgn, b), gi, i in zip(sides, g, c_index)
            if not gi <= feasibility_tol
        )
        message = (
            f"no feasible design found within the bounds after {n_outer} augmented-Lagrangian "
            f"iterations and {n_eval} evaluations: {bad or 'the objective could not be evaluated'}"
        )
    elif converged_inner:
        status = "converged"
        message = "converged: BFGS terminated and every constraint holds"
    else:
        message = f"stopped after {max_steps} BFGS steps per outer iteration; constraints hold"
    return finish(
        status=status,
        feasible=feasible,
        message=message,
        hist=(hist_z, hist_vals, hist_merit, hist_outer),
        n_eval=n_eval,
        n_outer=n_outer,
    )


def _finish(
    *,
    status,
    feasible,
    message,
    throw,
    problem,
    params,
    system,
    names,
    qnames,
    sides,
    c_index,
    theta0,
    vals0,
    feasibility_tol,
    hist,
    n_eval,
    n_outer,
):
    """The `OptimiseResult` at the last recorded iterate (raising when infeasible and `throw`)."""
    hist_z, hist_vals, hist_merit, hist_outer = hist
    theta_hist = np.asarray(jax.vmap(problem.design)(jnp.asarray(np.stack(hist_z))))
    vals_hist = np.stack(hist_vals)
    theta = theta_hist[-1]
    vals = vals_hist[-1]
    g = np.asarray(problem.violations(jnp.asarray(vals))) if sides else np.zeros(0)
    report = []
    for (q, s, b), gi, i in zip(sides, g, c_index):
        report.append(
            {
                "quantity": q,
                "kind": "upper" if s > 0 else "lower",
                "bound": float(b),
                "value": float(vals[i]),
                "start": float(vals0[i]),
                "satisfied": bool(gi <= feasibility_tol),
            }
        )
    last = {n: float(t) for n, t in zip(names, theta)}
    result = OptimiseResult(
        status=status,
        feasible=feasible,
        message=message,
        design=last if feasible else None,
        system=_apply(params, system, jnp.asarray(theta, problem.lo.dtype)) if feasible else None,
        last_iterate=last,
        start={n: float(t) for n, t in zip(names, theta0)},
        objective_name=qnames[0],
        objective_start=float(vals0[0]),
        objective=float(vals[0]),
        constraints=report,
        history={
            "design": theta_hist,
            "objective": vals_hist[:, 0],
            "values": vals_hist,
            "merit": np.asarray(hist_merit),
            "outer": np.asarray(hist_outer),
        },
        n_evaluations=n_eval,
        n_outer=n_outer,
        names=tuple(qnames),
    )
    if throw and not feasible:
        raise InfeasibleDesignError(f"optimise: {message}")
    return result


def as_function(system: AbstractSystem, design_params, quantities, conditions: Conditions):
    """θ ↦ the quantities (an array) of `system` with the design parameters set to θ: a pure
    function to `jit`, `vmap` or differentiate (`jax.grad(lambda t: fn(t)[0])`)."""
    params = tuple(as_parameter(p) for p in design_params)
    names = tuple(check_quantity(q) for q in quantities)

    def fn(theta):
        theta = jnp.asarray(theta)
        return evaluate(_apply(params, system, theta), names, conditions)

    return fn
