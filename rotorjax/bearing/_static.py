"""Static performance of a bearing under a steady load, and its linearised coefficients."""

from __future__ import annotations

from functools import partial
from typing import TYPE_CHECKING

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _programs, _validation as v
from .._results import EquilibriumError, Status
from ._base import AbstractBearing, Scalar, eccentricity, film_bearing, without_shell_check
from ._fdm import AbstractReynoldsBearing, PressureField
from ._performance import film_performance

if TYPE_CHECKING:
    import optimistix as optx

# optimistix is imported where a solve is traced, not here: a call served by a stored program
# (`rotorjax._programs`) then never imports it (about 0.18 s of imports in a warm
# `rotorjax bearing`).


class DynamicCoefficients(eqx.Module):
    """The 8 linearised coefficients of the film force about a static position.

    F ≈ F₀ − K·(Δx, Δy) − C·(Δẋ, Δẏ), so `K[i, j] = −∂F_i/∂x_j` [N/m] and `C[i, j] = −∂F_i/∂ẋ_j`
    [N·s/m], rows and columns ordered (x, y). From `jax.jacfwd` of the force; exact for the
    discretisation.
    """

    K: Float[Array, "2 2"]
    C: Float[Array, "2 2"]

    def normalised(self, load, omega, clearance):
        """(K̄, C̄) = (K·c/W, C·c·Ω/W): load-normalised, as in bearing tables."""
        return self.K * clearance / load, self.C * clearance * omega / load


def coefficients(bearing: AbstractBearing, x, y, omega) -> DynamicCoefficients:
    """Stiffness and damping coefficients at the journal position (x, y) [m] and speed Ω [rad/s],
    with zero whirl velocity. See `DynamicCoefficients`. (A tilting-pad bearing's pads have their
    own equilibrium and dynamics: `static_solution` gives its reduced coefficients; here its pads
    are held at rest.)"""

    def f(z):
        fx, fy = bearing.force(z[0], z[1], z[2], z[3], omega)
        return jnp.stack([fx, fy])

    z0 = jnp.stack([jnp.asarray(x, float), jnp.asarray(y, float), jnp.zeros(()), jnp.zeros(())])
    jac = jax.jacfwd(f)(z0)
    return DynamicCoefficients(K=-jac[:, :2], C=-jac[:, 2:])


class StaticResult(eqx.Module):
    """Static performance of a bearing carrying `load` at speed `omega`.

    - `x`, `y` [m]: the journal centre relative to the bearing centre.
    - `eccentricity_ratio` ε = |(x, y)|/c_b; `attitude_angle` [rad]: the angle from the load line
      to the eccentricity vector, positive in the direction of rotation.
    - `sommerfeld` S = μ·N·L·D·(R/c_b)²/W (N in rev/s) and `sommerfeld_o` = S/2, the paper's S_o
      with W = M·g/2.
    - `h_min` [m] and `h_min_angle` [rad], where it occurs; `p_max` [Pa] and `p_max_angle` [rad]
      (the grid node; `None` for `ShortBearing`). Angles θ from +x towards +y, in [0, 2π).
    - `pressure`: the field (`PressureField`) for finite-length bearings, `None` for `ShortBearing`.
    - `specific_load` W/(L·D) [Pa].
    - `friction_torque` [N·m] on the journal and `power_loss` = TΩ [W], the heat the film makes.
    - `flow_inlet` [m³/s], the circumferential oil flow into the film, and `flow_side` [m³/s], the
      leakage out of both ends (`_performance.py` for finite-length bearings; the short-bearing
      closed forms U·L·h_max/2 and U·L·e for `ShortBearing`).
    - The textbook dimensionless forms: `friction_variable` (R/c_b)·f with f = F_friction/W,
      `flow_variable` Q_inlet/(R·c_b·N·L) and `side_flow_ratio` Q_side/Q_inlet (N in rev/s), as
      in Raimondi and Boyd's charts.
    - `coefficients`: the 8 linearised coefficients there (`DynamicCoefficients`).
    - `residual`: |F + load|/|load| at the solution; `steps`: solver iterations.
    - A `TiltingPadBearing` also reports `pad_states` (per pad, as its `pad_states`: the tilts
      [rad], and pivot deflections [m] where flexible; rates zero) and `pad_coefficients`, the
      full linearisation of journal and pads (`TiltingPadCoefficients`); its `coefficients` are
      then the synchronously reduced ones (whirl at Ω). None for other bearings.
    """

    x: Scalar
    y: Scalar
    eccentricity_ratio: Scalar
    attitude_angle: Scalar
    sommerfeld: Scalar
    sommerfeld_o: Scalar
    h_min: Scalar
    h_min_angle: Scalar
    p_max: Scalar | None
    p_max_angle: Scalar | None
    pressure: PressureField | None
    specific_load: Scalar
    friction_torque: Scalar
    power_loss: Scalar
    flow_inlet: Scalar
    flow_side: Scalar
    friction_variable: Scalar
    flow_variable: Scalar
    side_flow_ratio: Scalar
    coefficients: DynamicCoefficients
    omega: Scalar
    load: Float[Array, 2]
    residual: Scalar
    steps: Array
    pad_states: Array | None = None
    pad_coefficients: eqx.Module | None = None


def _feasible_radius(bearing):
    """Radius (in c_b) of a disc of journal positions that keeps every film positive."""
    if isinstance(bearing, AbstractReynoldsBearing):
        geo = bearing.pad_geometry()
        return jnp.min(geo.cp - jnp.sqrt(geo.cx**2 + geo.cy**2))
    return jnp.asarray(1.0)


def _ocvirk_guess(sommerfeld_short):
    """ε solving the Ocvirk load relation for a given short-bearing load parameter, by bisection.

    W·c²/(μ U L³) = ε·√(16ε² + π²(1 − ε²))/(4(1 − ε²)²).
    """

    def load(e):
        return e * jnp.sqrt(16 * e**2 + jnp.pi**2 * (1 - e**2)) / (4 * (1 - e**2) ** 2)

    def body(_, lohi):
        lo, hi = lohi
        mid = 0.5 * (lo + hi)
        big = load(mid) > sommerfeld_short
        return jnp.where(big, lo, mid), jnp.where(big, mid, hi)

    lo, hi = jax.lax.fori_loop(0, 60, body, (jnp.zeros(()), jnp.full((), 0.999)))
    return 0.5 * (lo + hi)


def static_solution(
    bearing: AbstractBearing,
    load,
    omega,
    *,
    solver: optx.AbstractLeastSquaresSolver | None = None,
    max_steps: int = 128,
    throw: bool = True,
) -> StaticResult:
    """The equilibrium position of a journal carrying a steady load.

    Solves F(x, y, 0, 0, Ω) + W = 0 for the journal position, where W is the load applied to the
    journal (so the film carries −W). The unknown is mapped into a disc that keeps the film
    positive, so no iterate can reach the shell; the root is found by optimistix
    (Levenberg–Marquardt, a damped Newton) from an Ocvirk short-bearing guess, and is
    differentiable by the implicit function theorem. A `TiltingPadBearing` solves its journal and
    pads together (the film force carries the load, each pad's moment about its pivot vanishes,
    a flexible pivot's spring carries its pad's radial load), and reports the synchronously
    reduced coefficients.

    **Arguments:**
    - `bearing`: any fluid-film bearing.
    - `load`: W [N] on the journal: a scalar (acting downwards, −y, like gravity) or a vector (Wx, Wy).
    - `omega`: the spin speed [rad/s], > 0.
    - `solver`: an optimistix least-squares solver (default Levenberg–Marquardt, rtol = atol = 1e-12).
    - `throw`: raise if the solve fails (default). With `throw=False` check `residual`.

    **Returns:** `StaticResult`.

    **Raises:** `ValueError` for a non-positive load or speed; an error naming Ω and the last
    residual when the solve does not converge.
    """
    film_bearing(bearing, "static_solution")
    load = v.asarray(load, jnp.result_type(float))
    if load.ndim == 0:
        load = v.positive("load", load)
        wvec = jnp.stack([jnp.zeros_like(load), -load])
    else:
        if load.shape != (2,):
            raise ValueError(
                f"load of shape {tuple(load.shape)} is invalid: must be a scalar W [N] (acting "
                "along −y) or a vector (Wx, Wy) of shape (2,)"
            )
        w, xp = v.host(load)
        wvec = v.check("load", load, ~(xp.linalg.norm(w) > 0), "the load vector must be non-zero")
    omega = v.positive("omega", v.asarray(omega, wvec.dtype))
    out, ok = bearing._static_result(wvec, omega, solver, max_steps)
    if throw:
        x = v.check(
            "static_solution",
            out.x,
            ~v.host(ok)[0],
            f"the equilibrium solve did not converge (omega = {v.fmt_value(omega)} rad/s, last residual "
            f"|F + W|/|W| = {v.fmt_value(out.residual)}); "
            + v.failure_cause(
                out.x.dtype, "the load may be too large for this bearing at this speed"
            ),
            error=partial(EquilibriumError, status=Status.STATIC_NOT_CONVERGED),
        )
        out = eqx.tree_at(lambda r: r.x, out, x)
    return out


def ocvirk_start(bearing, wvec, omega):
    """The eccentricity ratio the short-bearing (Ocvirk) load relation gives for the load
    `wvec` at Ω, held in [0.05, 0.8]: where the static solves start."""
    wmag = jnp.linalg.norm(wvec)
    c = bearing.clearance
    load_par = wmag * c**2 / (bearing.viscosity * bearing.radius * omega * bearing.length**3)
    return jnp.clip(_ocvirk_guess(load_par), 0.05, 0.8)


def default_solver():
    """The static solves' least-squares solver: Levenberg–Marquardt, rtol = atol = 1e-12."""
    import optimistix as optx

    return optx.LevenbergMarquardt(rtol=1e-12, atol=1e-12)


def _static_position(bearing, wvec, omega, solver, max_steps):
    """The root find alone: journal position in units of c_b, residual and success flag
    (`solver` None: `default_solver()`)."""
    import optimistix as optx

    solver = default_solver() if solver is None else solver
    c = bearing.clearance
    r_safe = _feasible_radius(bearing)

    # Ocvirk guess: eccentricity from the short-bearing load relation, attitude from tan φ.
    rho0 = ocvirk_start(bearing, wvec, omega)
    att0 = jnp.arctan2(jnp.pi * jnp.sqrt(1 - rho0**2), 4 * rho0)
    ang0 = jnp.arctan2(wvec[1], wvec[0]) + jnp.sign(omega) * att0
    u0 = rho0 / jnp.sqrt(1 - rho0**2) * jnp.stack([jnp.cos(ang0), jnp.sin(ang0)])

    def to_e(u):
        return r_safe * u / jnp.sqrt(1.0 + jnp.sum(u * u))

    def residual(u, args):
        bearing, wvec, omega = args
        e = to_e(u)
        fx, fy = bearing.force(e[0] * c, e[1] * c, 0.0, 0.0, omega)
        return (jnp.stack([fx, fy]) + wvec) / jnp.linalg.norm(wvec)

    # Every iterate lies inside the disc of radius r_safe, so the force needs no shell check: the
    # check would put a host callback in the compiled program, which the persistent compilation
    # cache cannot keep.
    args = (without_shell_check(bearing), wvec, omega)
    sol = optx.root_find(residual, solver, u0, args=args, max_steps=max_steps, throw=False)
    res = jnp.linalg.norm(residual(sol.value, args))
    ok = (sol.result == optx.RESULTS.successful) & (res < 1e-8)
    return to_e(sol.value), res, sol.stats["num_steps"], ok


def static_position(bearing: AbstractBearing, load, omega, *, max_steps: int = 128):
    """The journal position (x, y) [m] carrying `load` (a vector (Wx, Wy) on the journal [N]) at Ω,
    without the rest of `static_solution`'s report. Returns `(x, y, converged)`; used to start
    system solves. Each bearing answers for itself (`AbstractBearing.static_position`)."""
    return bearing.static_position(load, omega, max_steps=max_steps)


def film_static_position(bearing: AbstractBearing, load, omega, *, max_steps: int = 128):
    """`static_position` of a fluid film: F(x, y) = −W by Levenberg–Marquardt inside the
    clearance, from the short-bearing (Ocvirk) guess."""
    e, _, _, ok = _static_position(bearing, jnp.asarray(load), omega, None, max_steps)
    return e[0] * bearing.clearance, e[1] * bearing.clearance, ok


def attitude_angle(x, y, load, omega):
    """The attitude angle [rad]: from the load line to the eccentricity vector (x, y), positive in
    the direction of rotation. `load` is the load vector (Wx, Wy) on the journal (any scale: a
    journal under gravity alone has (0, −1)), `omega` the spin speed (its sign is the direction
    of rotation). Under a downward load a journal displaced along +x (the direction of rotation
    from the bottom, for Ω > 0) has attitude +90°."""
    wx, wy = load[0], load[1]
    return jnp.arctan2(wx * y - wy * x, wx * x + wy * y) * jnp.sign(omega)


def _short_performance(bearing, x, y, omega, fx, fy):
    """Friction force, inlet and side flow of the short (Ocvirk) bearing: Couette shear over the
    full 360° film, μUR·L·2π/(c√(1 − ε²)), plus the Poiseuille term (x·F_y − y·F_x)/(2R), exact
    for a circular bore whatever the pressure; the short-bearing flows U·L·h_max/2 in and U·L·e out
    of the ends (the circumferential pressure flow is neglected in that theory)."""
    c, r, length, mu = bearing.clearance, bearing.radius, bearing.length, bearing.viscosity
    u = omega * r  # omega > 0 (static_solution checks)
    e = eccentricity(x, y)
    eps = e / c
    couette = mu * u * r * length * 2 * jnp.pi / (c * jnp.sqrt(1 - eps**2))
    friction = couette + (x * fy - y * fx) / (2 * r)
    return friction, 0.5 * u * length * (c + e), u * length * e


@_programs.jit
def _static_core(bearing, wvec, omega, solver, max_steps):
    bearing = without_shell_check(bearing)  # the position lies inside the shell by construction
    c = bearing.clearance
    e, res, steps, ok = _static_position(bearing, wvec, omega, solver, max_steps)
    x, y = e[0] * c, e[1] * c
    out = static_report(bearing, x, y, wvec, omega, res, steps, coefficients(bearing, x, y, omega))
    return out, ok


def static_report(bearing, x, y, wvec, omega, res, steps, coeffs, **extra) -> StaticResult:
    """The `StaticResult` of a film `bearing` with its journal at (x, y) [m] carrying `wvec`:
    everything but the position solve. `coeffs` are the coefficients to report; `extra` fills
    the optional fields (a tilting-pad bearing passes its pad states, locked in `bearing`)."""
    c = bearing.clearance
    wmag = jnp.linalg.norm(wvec)
    eps = eccentricity(x / c, y / c)
    att = attitude_angle(x, y, wvec, omega)
    s = bearing.sommerfeld(omega, wmag)
    if isinstance(bearing, AbstractReynoldsBearing):
        field = bearing.pressure(x, y, 0.0, 0.0, omega)
        p_max = jnp.max(field.p)
        k = jnp.unravel_index(jnp.argmax(field.p), field.p.shape)
        p_max_angle = jnp.mod(jnp.asarray(field.theta)[k[0], k[2]], 2 * jnp.pi)
        friction, flow_in, flow_side = film_performance(bearing, x, y, omega, field)
    else:
        field, p_max, p_max_angle = None, None, None
        fx, fy = bearing.force(x, y, 0.0, 0.0, omega)
        friction, flow_in, flow_side = _short_performance(bearing, x, y, omega, fx, fy)
    h_min, h_min_angle = bearing.min_film_location(x, y)
    r, length = bearing.radius, bearing.length
    rev_s = omega / (2 * jnp.pi)
    out = StaticResult(
        x=x,
        y=y,
        eccentricity_ratio=eps,
        attitude_angle=att,
        sommerfeld=s,
        sommerfeld_o=0.5 * s,
        h_min=h_min,
        h_min_angle=h_min_angle,
        p_max=p_max,
        p_max_angle=p_max_angle,
        pressure=field,
        specific_load=wmag / (length * 2 * r),
        friction_torque=friction * r,
        power_loss=friction * r * omega,
        flow_inlet=flow_in,
        flow_side=flow_side,
        friction_variable=r / c * friction / wmag,
        flow_variable=flow_in / (r * c * rev_s * length),
        side_flow_ratio=flow_side / flow_in,
        coefficients=coeffs,
        omega=omega,
        load=wvec,
        residual=res,
        steps=steps,
        **extra,
    )
    return out
