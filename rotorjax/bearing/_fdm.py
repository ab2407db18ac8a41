"""Finite-length bearings by the finite-difference Reynolds solve (Eqs. 8–13)."""

from __future__ import annotations

import abc
import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validation as v
from .._constants import (
    CAVITATION_MODELS as _CAVITATION_MODELS,
    DEFAULT_GRID as _DEFAULT_GRID,
    LEMON_DEFAULT_PADS_DEG,
)
from ._base import AbstractFilmBearing, Scalar, check_inside
from ._cavitation import positive_part_integral
from ._reynolds import solve_reference, solve_separable
from ._swift_stieber import solve_swift_stieber

DEFAULT_GRID = _DEFAULT_GRID
TWO_PI = 2.0 * np.pi

CAVITATION_MODELS = _CAVITATION_MODELS
"""The film-rupture conditions of the finite-difference bearings (`cavitation=`):

- `"gumbel"` (default; the paper's, used by the Hopf analysis): the half-Sommerfeld condition. The
  Reynolds equation is solved over the whole pad and only the positive part of the pressure
  carries load. It violates mass conservation at the rupture line, but its force is smooth to third
  order in the journal position (`_cavitation.py`).
- `"reynolds"`: the Swift–Stieber condition, p ≥ 0 with ∂p/∂n = 0 at the rupture boundary, as in
  the Raimondi–Boyd charts and bearing databooks. Solved as a linear complementarity problem on the
  same grid (`_swift_stieber.py`); it costs a few block-tridiagonal solves per force. Its derivatives are
  those at the converged set of full-film nodes: piecewise smooth, with jumps where a node changes
  set. `hopf` runs on it unchanged and takes its l1 from those derivatives, so a Hopf type on
  `"reynolds"` should be checked on a finer grid (or by simulation) before it is trusted.
"""


class PadGeometry(eqx.Module):
    """Per-pad arrays, all of shape `(n_pads,)`; lengths in units of c_b. `start` and `end` are
    static numpy arrays (the arcs); the others may be traced (they follow preload and offset).

    Pad k covers θ ∈ [`start[k]`, `end[k]`] and has the film H = `cp[k]` − (e_x − `cx[k]`) cos θ −
    (e_y − `cy[k]`) sin θ, its centre of curvature at (`cx`, `cy`) and its machined clearance
    `cp`·c_b (Eq. 8).
    """

    start: Float[Array, " pads"]
    end: Float[Array, " pads"]
    cx: Float[Array, " pads"]
    cy: Float[Array, " pads"]
    cp: Float[Array, " pads"]


class PressureField(eqx.Module):
    """Pressure on the grid of each pad.

    - `theta` [rad], shape `(pads, n_theta + 1)`; `xbar` = 2z/L, shape `(n_axial + 1,)`.
    - `p` [Pa], the full-Sommerfeld solution of the discrete Reynolds equation, shape
      `(pads, n_axial + 1, n_theta + 1)`, zero on the pad edges and the bearing ends.
    - `film` h [m] at the θ nodes, shape `(pads, n_theta + 1)`.

    Gümbel's condition keeps `p⁺ = max(p, 0)` (`cavitated`).
    """

    theta: Array
    xbar: Array
    p: Array
    film: Array

    @property
    def cavitated(self):
        return jnp.maximum(self.p, 0.0)


_SOLVERS = {
    "separable": solve_separable,
    # The same separable solve on jaxlib's tridiagonal kernel: the reference for the pure-JAX one.
    "separable_library": functools.partial(solve_separable, kernel="library"),
    "reference": solve_reference,
}


def _static_angles(name, value):
    """`value` as a float64 numpy array, which must be concrete: pad arcs and grooves are static
    geometry (see `AbstractReynoldsBearing`)."""
    if any(not v.is_concrete(leaf) for leaf in jax.tree.leaves(value)):
        raise ValueError(
            f"{name} is invalid: it must be concrete numbers, not a traced value (pad arcs and "
            "grooves are static geometry; vmap or differentiate the other fields instead)"
        )
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} = {value!r} is invalid: must be angles [rad]") from e


def _validate_pads(name, pads):
    """Pads as a static tuple of `(theta_start, theta_end)` pairs [rad]; checks order, size and
    overlap."""
    a = _static_angles(name, pads)
    if a.ndim == 1 and a.shape == (2,):
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 2 or a.shape[0] < 1:
        raise ValueError(
            f"{name} = {pads!r} is invalid: must be a sequence of (theta_start, theta_end) pairs [rad]"
        )
    width = a[:, 1] - a[:, 0]
    if np.any(~np.isfinite(a)) or np.any(width <= 0):
        rule = "each pad needs theta_end > theta_start"
        raise v.FieldError(name, a.tolist(), rule, rule_deg="each pad needs end > start")
    if np.sum(width) > TWO_PI + 1e-12:
        total = float(np.degrees(np.sum(width)))
        raise v.FieldError(
            name,
            a.tolist(),
            "the arcs add up to more than 2π",
            rule_deg=f"the arcs add up to {total:g}° > 360°",
        )
    ends, nxt = _gaps(a)
    if np.any(ends > nxt + 1e-12):
        raise v.FieldError(name, a.tolist(), "pads overlap", rule_deg="pads overlap")
    return tuple((float(lo), float(hi)) for lo, hi in a)


def _gaps(arcs):
    """The gaps between pad arcs `(pads, 2)` [rad], in order round the bore from the first start
    (mod 2π): `(ends, next_starts)`, each gap from a pad's end to the next pad's start."""
    starts = np.mod(arcs[:, 0], TWO_PI)
    order = np.argsort(starts)
    s = starts[order]
    ends = s + (arcs[:, 1] - arcs[:, 0])[order]
    return ends, np.append(s[1:], s[0] + TWO_PI)


def _validate_grid(grid):
    try:
        n_axial, n_theta = (int(g) for g in grid)
    except (TypeError, ValueError) as e:
        raise ValueError(
            f"grid = {grid!r} is invalid: must be (n_axial, n_theta), two integers"
        ) from e
    if n_axial < 2 or n_theta < 4 or (n_axial, n_theta) != tuple(grid):
        raise v.FieldError("grid", grid, "need integers n_axial >= 2 and n_theta >= 4")
    return (n_axial, n_theta)


def _axial_weights(n_axial):
    """Trapezoid weights (Δx̄ = 2/N) on the interior axial lines that the solve returns."""
    n_lines = len(_half_lines(n_axial))
    w = np.full(n_lines, 2.0 * 2.0 / n_axial)
    if n_axial % 2 == 0:
        w[-1] = 2.0 / n_axial  # the mid-plane line is its own mirror
    return w


def _half_lines(n_axial):
    """Interior axial node indices i = 1 … ⌈(N−1)/2⌉: one of each mirrored pair, and the mid-plane."""
    return np.arange(1, n_axial // 2 + 1)


class AbstractReynoldsBearing(AbstractFilmBearing):
    """A finite-length bearing solved by finite differences on each pad.

    The production path is the separable solve (DST-I in x̄, tridiagonal in θ per pad; cyclic for
    the ungrooved 360° film); `solver="reference"` solves the same discrete system as one dense
    2-D operator with lineax. Gümbel cavitation integrates the positive part of a piecewise-cubic
    reconstruction of the pressure with its exact sub-cell zero crossing (`_cavitation.py`), so
    that second and third derivatives of the force converge with the grid.

    **The pad arcs (and grooves) are static geometry**, plain floats in the module's static
    fields, like `grid`: the θ grid and its sines and cosines are then compile-time constants.
    Traced arcs would make XLA recompute those sines and cosines inside every kernel that reads
    the film, for every element of every derivative stream (the cost is in benchmarks/README.md,
    "Figures behind design choices"). The other fields (clearance, preload, viscosity, …) stay traced, for
    `jax.vmap` and `jax.grad`.
    """

    grid: eqx.AbstractVar[tuple[int, int]]

    @abc.abstractmethod
    def pad_geometry(self) -> PadGeometry:
        """The pads of this bearing (arcs, lobe centres, machined clearances)."""

    @property
    def periodic(self) -> bool:
        """True for the ungrooved 360° film, which is periodic in θ."""
        return False

    @abc.abstractmethod
    def pad_arcs(self) -> np.ndarray:
        """The pads' (θ_start, θ_end) [rad], a static `(pads, 2)` numpy array."""

    def groove_angles(self):
        """See `AbstractBearing.groove_angles`: the mid-angles of the gaps between the pad arcs
        (a plain bearing's `grooves`)."""
        ends, nxt = _gaps(np.asarray(self.pad_arcs(), float))
        return tuple(
            float(np.mod(0.5 * (a + b), TWO_PI)) for a, b in zip(ends, nxt) if b - a > 1e-9
        )

    def _pad_tables(self):
        """Per pad (numpy constants, from the static arcs): θ at the nodes `(pads, n_theta + 1)`,
        the step Δθ `(pads,)`, and the cosines and sines at the nodes and the half nodes."""
        arcs = self.pad_arcs()
        start, end = arcs[:, 0], arcs[:, 1]
        n_theta = self.grid[1]
        dth = (end - start) / n_theta
        theta = start[:, None] + dth[:, None] * np.arange(n_theta + 1)
        mid = start[:, None] + dth[:, None] * (np.arange(n_theta) + 0.5)
        return theta, dth, np.cos(theta), np.sin(theta), np.cos(mid), np.sin(mid)

    def _pad_solution(
        self, x, y, vx, vy, omega, solver="separable", half=False, geo=None, pad_velocity=None
    ):
        """The film and pressure on every pad. `geo` replaces `pad_geometry()` (a tilting pad's
        geometry follows its states); `pad_velocity` = (ċx, ċy) [c_b/s] per pad, the velocity of
        each pad's centre of curvature, enters the squeeze term relative to the journal's."""
        # One vector op for the four ratios (scalar ops each become a kernel, in every derivative
        # stream).
        ex, ey, dex, dey = jnp.stack(jnp.broadcast_arrays(x, y, vx, vy)) / self.clearance
        if geo is None:
            geo = self.pad_geometry()
        if pad_velocity is None:
            zero = jnp.zeros(np.shape(geo.start), dex.dtype)
            pad_velocity = (zero, zero)
        n_axial = self.grid[0]
        k2 = (2.0 * self.radius / self.length) ** 2
        periodic = self.periodic
        if solver not in _SOLVERS:
            raise ValueError(f"solver = {solver!r} is invalid: must be one of {sorted(_SOLVERS)}")
        solve = _SOLVERS[solver]
        theta, dtheta, cos_n, sin_n, cos_m, sin_m = self._pad_tables()

        def one_pad(dth, cx, cy, cp, dcx, dcy, cos_n, sin_n, cos_m, sin_m):
            exl, eyl = ex - cx, ey - cy
            dexl, deyl = dex - dcx, dey - dcy
            h_node = cp - exl * cos_n - eyl * sin_n
            h_mid = cp - exl * cos_m - eyl * sin_m
            rhs = (6.0 * omega * exl - 12.0 * deyl) * sin_n - (
                6.0 * omega * eyl + 12.0 * dexl
            ) * cos_n
            h3 = h_node**3
            h3h = h_mid**3
            if periodic:
                h3, rhs = h3[:-1], rhs[:-1]
            if self.cavitation == "reynolds":
                # The full-Sommerfeld field picks the first guess of the ruptured nodes (no
                # derivatives: the guess only chooses where the iteration starts).
                g3, g3h, grhs = jax.lax.stop_gradient((h3, h3h, rhs))
                guess = solve(g3, g3h, grhs, dth, k2, n_axial, periodic=periodic, half=True)
                p = solve_swift_stieber(
                    h3, h3h, rhs, dth, k2, n_axial, periodic=periodic, half=half, guess=guess
                )
            else:
                p = solve(h3, h3h, rhs, dth, k2, n_axial, periodic=periodic, half=half)
            return h_node, jnp.minimum(jnp.min(h_node), jnp.min(h_mid)), p

        h, hmin, p = jax.vmap(one_pad)(
            dtheta, geo.cx, geo.cy, geo.cp, *pad_velocity, cos_n, sin_n, cos_m, sin_m
        )
        return theta, h, hmin, p, (dtheta, cos_n, sin_n)

    def _check_inside(self, x, y, hmin):
        if not self.check_shell:
            return hmin
        return check_inside(
            self,
            x,
            y,
            hmin,
            ~(jnp.min(hmin) > 0.0),
            "the journal reaches the bearing shell: the film thickness must stay > 0 on every pad",
        )

    def force(self, x, y, vx, vy, omega, *, solver="separable"):
        """See `AbstractBearing.force`. For tests and benchmarks: `solver="reference"` uses the dense
        2-D solve, and `solver="separable_library"` the separable solve on
        `jax.lax.linalg.tridiagonal_solve` instead of the pure-JAX Thomas kernel."""
        if solver not in _SOLVERS:
            raise ValueError(f"solver = {solver!r} is invalid: must be one of {sorted(_SOLVERS)}")
        args = tuple(jnp.asarray(a) for a in (x, y, vx, vy, omega))
        fx, fy, hmin = _film_force(self, *args, solver, self.check_shell)
        if not self.check_shell:  # solver iterations: no h_min (its reduction is not free)
            return fx, fy
        # Tie the check into the result so it survives jit's dead-code elimination.
        zero = 0.0 * jnp.sum(self._check_inside(x, y, hmin))
        return fx + zero, fy + zero

    def _pad_loads(self, x, y, vx, vy, omega, solver, geo=None, pad_velocity=None):
        """Per pad, the film's load on the pad (P_x, P_y) [N] (the journal receives −ΣP) and the
        pad's minimum film (in c_b). Shapes `(pads,)`."""
        _, _, hmin, p, (dth, cos, sin) = self._pad_solution(
            x, y, vx, vy, omega, solver, half=True, geo=geo, pad_velocity=pad_velocity
        )
        # The Swift–Stieber field meets its rupture line with p = ∂p/∂θ = 0: a double root.
        ix, iy = positive_part_integral(
            p,
            dth[:, None],
            (cos[:, None, :], sin[:, None, :]),
            double_roots=self.cavitation == "reynolds",
        )
        n_axial = self.grid[0]
        # Trapezoid in x̄ (p = 0 at both ends); the field is symmetric in x̄, and the weights
        # count each mirrored line twice.
        w = jnp.asarray(_axial_weights(n_axial), p.dtype)
        scale = self.viscosity * self.radius**3 * self.length / (2.0 * self.clearance**2)
        return scale * jnp.sum(ix * w, axis=-1), scale * jnp.sum(iy * w, axis=-1), hmin

    def _film_force_impl(self, x, y, vx, vy, omega, solver, with_hmin):
        px, py, hmin = self._pad_loads(x, y, vx, vy, omega, solver)
        return -jnp.sum(px), -jnp.sum(py), (hmin if with_hmin else None)

    def pressure(self, x, y, vx, vy, omega) -> PressureField:
        """The pressure field [Pa] and film [m] on every pad (see `PressureField`)."""
        return self._pressure_field(x, y, vx, vy, omega)

    def _pressure_field(self, x, y, vx, vy, omega, geo=None, pad_velocity=None) -> PressureField:
        """`pressure`, with the pads' geometry and velocity given as in `_pad_solution`."""
        theta, h, hmin, p, _ = self._pad_solution(
            x, y, vx, vy, omega, geo=geo, pad_velocity=pad_velocity
        )
        hmin = self._check_inside(x, y, hmin)
        scale = self.viscosity * (self.radius / self.clearance) ** 2
        zero = jnp.zeros(p.shape[:1] + (1,) + p.shape[2:], p.dtype)
        full = jnp.concatenate([zero, p, zero], axis=1) * scale
        xbar = jnp.linspace(-1.0, 1.0, self.grid[0] + 1)
        return PressureField(
            theta=theta, xbar=xbar, p=full, film=h * self.clearance + 0.0 * jnp.sum(hmin)
        )

    def min_film(self, x, y):
        """The minimum film thickness h_min [m] over all pads, exact between grid nodes."""
        return self.min_film_location(x, y)[0]

    def min_film_location(self, x, y):
        """`(h_min [m], θ [rad])`: the minimum film thickness over all pads and the angle where it
        occurs (θ from +x towards +y, in [0, 2π)), exact between grid nodes."""
        per_pad, angles = self.pad_min_films(x, y)
        k = jnp.argmin(per_pad)
        return per_pad[k], angles[k]

    def pad_min_films(self, x, y):
        """`(h_min [m], θ [rad])` of each pad, shape `(pads,)`: its minimum film thickness and
        where it occurs, exact between grid nodes."""
        c = self.clearance
        geo = self.pad_geometry()
        exl, eyl = x / c - geo.cx, y / c - geo.cy
        r2 = exl**2 + eyl**2
        nz = r2 > 0
        r = jnp.where(nz, jnp.sqrt(jnp.where(nz, r2, 1.0)), 0.0)
        ang = jnp.arctan2(jnp.where(nz, eyl, 0.0), jnp.where(nz, exl, 1.0))
        # Is the thinnest direction of this lobe inside the pad arc?
        rel = jnp.mod(ang - geo.start, TWO_PI)
        inside = rel <= (geo.end - geo.start)

        def film(th):
            return geo.cp - exl * jnp.cos(th) - eyl * jnp.sin(th)

        h_start, h_end = film(geo.start), film(geo.end)
        edge = jnp.minimum(h_start, h_end)
        edge_angle = jnp.where(h_start <= h_end, geo.start, geo.end)
        per_pad = jnp.where(inside, geo.cp - r, edge)
        angle = jnp.where(inside, ang, edge_angle)
        return c * per_pad, jnp.mod(angle, TWO_PI)


def _common_fields(self, radius, length, clearance, viscosity, grid, cavitation):
    self.radius = v.positive("radius", radius)
    self.length = v.positive("length", length)
    self.clearance = v.positive("clearance", clearance)
    self.viscosity = v.positive("viscosity", viscosity)
    self.grid = _validate_grid(grid)
    if cavitation not in CAVITATION_MODELS:
        raise v.FieldError(
            "cavitation", cavitation, "must be one of " + ", ".join(CAVITATION_MODELS)
        )
    self.cavitation = cavitation
    self.check_shell = True


def _ones_like(a, value):
    return np.full(np.shape(a)[:1], value)


class PlainBearing(AbstractReynoldsBearing):
    """A plain cylindrical 360° bearing.

    - `grooves=()` (default): ungrooved, the film is periodic in θ (cyclic tridiagonal solve).
    - `grooves=(θ_1, …)` [rad]: axial supply grooves at these angles, each `groove_width` [rad] wide
      (default 0: the classic full bearing fed at a line, p = 0 there). The lands between the grooves
      are the pads.

    **Fields (SI):** `radius` R, `length` L, `clearance` c_b [m]; `viscosity` μ [Pa·s]; `grid` =
    (n_axial, n_theta), intervals in x̄ over the whole length and in θ on each pad; `cavitation`,
    `"gumbel"` (default) or `"reynolds"` (see `CAVITATION_MODELS`).
    """

    radius: Scalar
    length: Scalar
    clearance: Scalar
    viscosity: Scalar
    check_shell: bool = eqx.field(static=True)
    grooves: tuple[float, ...] = eqx.field(static=True)
    groove_width: float = eqx.field(static=True)
    grid: tuple[int, int] = eqx.field(static=True)
    cavitation: str = eqx.field(static=True)

    def __init__(
        self,
        *,
        radius,
        length,
        clearance,
        viscosity,
        grooves=(),
        groove_width=0.0,
        grid=DEFAULT_GRID,
        cavitation="gumbel",
    ):
        _common_fields(self, radius, length, clearance, viscosity, grid, cavitation)
        g = _static_angles("grooves", grooves).reshape(-1)
        if np.any(~np.isfinite(g)):
            raise v.FieldError(
                "grooves", list(grooves), "must be finite angles [rad]", rule_deg="must be finite"
            )
        if g.size:
            g = np.sort(np.mod(g, TWO_PI))
            if np.any(np.diff(np.append(g, g[0] + TWO_PI)) <= 1e-12):
                raise v.FieldError(
                    "grooves",
                    list(grooves),
                    "groove angles must be distinct (modulo 2π)",
                    rule_deg="groove angles must be distinct (modulo 360°)",
                )
        self.grooves = tuple(float(a) for a in g)
        width = float(_static_angles("groove_width", groove_width))
        land = float(np.min(np.diff(np.append(g, g[0] + TWO_PI)))) if g.size else TWO_PI
        if not (np.isfinite(width) and 0 <= width < land):
            raise v.FieldError(
                "groove_width",
                groove_width,
                f"must be a number in [0, {land:.6g}) rad (less than the smallest land between "
                "grooves)",
                rule_deg=f"must be a number in [0, {np.degrees(land):g}) [deg] (less than the "
                "smallest land between grooves)",
            )
        self.groove_width = width

    @property
    def periodic(self):
        return len(self.grooves) == 0

    def groove_angles(self):
        """See `AbstractBearing.groove_angles`: `grooves` (a zero-width groove is a feed line)."""
        return tuple(self.grooves)

    def pad_arcs(self):
        g = np.asarray(self.grooves, dtype=np.float64)
        if g.size == 0:
            return np.asarray([[0.0, TWO_PI]])
        half = 0.5 * self.groove_width
        return np.stack([g + half, np.append(g[1:], g[0] + TWO_PI) - half], axis=1)

    def pad_geometry(self):
        arcs = self.pad_arcs()
        start, end = arcs[:, 0], arcs[:, 1]
        return PadGeometry(
            start=start,
            end=end,
            cx=_ones_like(start, 0.0),
            cy=_ones_like(start, 0.0),
            cp=_ones_like(start, 1.0),
        )


class PartialArcBearing(AbstractReynoldsBearing):
    """A single-pad (partial-arc) bearing, centred on the bearing centre.

    **Fields (SI):** `radius`, `length`, `clearance` [m], `viscosity` [Pa·s], `pads` = ((θ_S, θ_E),)
    [rad] (a bare pair (θ_S, θ_E) is accepted), `grid`, `cavitation` (as `PlainBearing`).
    """

    radius: Scalar
    length: Scalar
    clearance: Scalar
    viscosity: Scalar
    check_shell: bool = eqx.field(static=True)
    pads: tuple[tuple[float, float], ...] = eqx.field(static=True)
    grid: tuple[int, int] = eqx.field(static=True)
    cavitation: str = eqx.field(static=True)

    def __init__(
        self, *, radius, length, clearance, viscosity, pads, grid=DEFAULT_GRID, cavitation="gumbel"
    ):
        _common_fields(self, radius, length, clearance, viscosity, grid, cavitation)
        p = _validate_pads("pads", pads)
        if len(p) != 1:
            raise v.FieldError(
                "pads",
                pads,
                "a partial-arc bearing has exactly one pad",
                rule_deg="a partial-arc bearing has exactly one pad, e.g. 195:345",
            )
        self.pads = p

    def pad_arcs(self):
        return np.asarray(self.pads, dtype=np.float64)

    def pad_geometry(self):
        start, end = self.pad_arcs().T
        return PadGeometry(
            start=start,
            end=end,
            cx=_ones_like(start, 0.0),
            cy=_ones_like(start, 0.0),
            cp=_ones_like(start, 1.0),
        )


def _lobed_geometry(pads, preload, x_l):
    """Two-lobe pads: c_p = 1/(1 − m) (in c_b), the upper lobe (pad mid-angle with sin > 0)
    centred at (−x_L, −y_L), the lower at (+x_L, +y_L), y_L = c_p − 1 (Eq. 8)."""
    start, end = np.asarray(pads, dtype=np.float64).T
    cp = 1.0 / (1.0 - preload)
    y_l = cp - 1.0
    upper = np.sin(0.5 * (start + end)) > 0
    return PadGeometry(
        start=start,
        end=end,
        cx=jnp.where(upper, -x_l, x_l) + 0.0 * start,
        cy=jnp.where(upper, -y_l, y_l),
        cp=_ones_like(start, 1.0) * cp,
    )


LEMON_DEFAULT_PADS = tuple(
    (float(np.deg2rad(a)), float(np.deg2rad(b))) for a, b in LEMON_DEFAULT_PADS_DEG
)
"""Default lemon-bore pads: two 160° lobes with 20° grooves centred on the horizontal split line."""


class LemonBoreBearing(AbstractReynoldsBearing):
    """A two-lobe (lemon-bore, elliptical) bearing with geometric preload (Eq. 8, Fig. 4).

    Each lobe has the machined clearance c_p = c_b/(1 − m) and its centre of curvature shifted by
    y_L = c_p − c_b towards the opposite lobe: the lower lobe is centred at (0, +y_L), the upper at
    (0, −y_L). The clearance is then c_b at top and bottom and ≈ c_p at the split line.
    A pad whose mid-angle lies in the upper half (sin > 0) takes the upper lobe.

    **Fields (SI):** `radius`, `length`, `clearance` c_b [m], `viscosity` [Pa·s], `preload`
    m = 1 − c_b/c_p ∈ [0, 1), `pads` [rad] (default `LEMON_DEFAULT_PADS`: 10°–170° and
    190°–350°, i.e. 20° grooves at the horizontal split line), `grid`, `cavitation` (as
    `PlainBearing`).
    """

    radius: Scalar
    length: Scalar
    clearance: Scalar
    viscosity: Scalar
    check_shell: bool = eqx.field(static=True)
    preload: Scalar
    pads: tuple[tuple[float, float], ...] = eqx.field(static=True)
    grid: tuple[int, int] = eqx.field(static=True)
    cavitation: str = eqx.field(static=True)

    def __init__(
        self,
        *,
        radius,
        length,
        clearance,
        viscosity,
        preload=0.5,
        pads=LEMON_DEFAULT_PADS,
        grid=DEFAULT_GRID,
        cavitation="gumbel",
    ):
        _common_fields(self, radius, length, clearance, viscosity, grid, cavitation)
        self.preload = v.in_range("preload", preload, 0.0, 1.0)
        self.pads = _validate_pads("pads", pads)

    @property
    def pad_clearance(self):
        """c_p = c_b/(1 − m) [m]."""
        return self.clearance / (1.0 - self.preload)

    def pad_arcs(self):
        return np.asarray(self.pads, dtype=np.float64)

    def pad_geometry(self):
        return _lobed_geometry(self.pads, self.preload, 0.0)


class OffsetHalvesBearing(AbstractReynoldsBearing):
    """An offset-halves bearing: a lemon bore whose two lobes are also shifted horizontally.

    The lower lobe is centred at (+x_L, +y_L) and the upper at (−x_L, −y_L), point-symmetric about
    the bearing centre, with y_L = c_p − c_b as for `LemonBoreBearing`. (Eq. 8 as printed applies
    the same x_L to both lobes, which only translates the whole bore; the offset-halves bearing of
    the literature shifts the halves in opposite directions.) The film must stay positive at the
    centred journal: |x_L| + y_L < c_p.

    **Fields (SI):** `radius`, `length`, `clearance` c_b [m], `viscosity` [Pa·s], `preload` m,
    `offset` x_L [m], `pads` [rad] (default as the lemon bore), `grid`, `cavitation` (as
    `PlainBearing`).
    """

    radius: Scalar
    length: Scalar
    clearance: Scalar
    viscosity: Scalar
    check_shell: bool = eqx.field(static=True)
    preload: Scalar
    offset: Scalar
    pads: tuple[tuple[float, float], ...] = eqx.field(static=True)
    grid: tuple[int, int] = eqx.field(static=True)
    cavitation: str = eqx.field(static=True)

    def __init__(
        self,
        *,
        radius,
        length,
        clearance,
        viscosity,
        offset,
        preload=0.0,
        pads=LEMON_DEFAULT_PADS,
        grid=DEFAULT_GRID,
        cavitation="gumbel",
    ):
        _common_fields(self, radius, length, clearance, viscosity, grid, cavitation)
        self.preload = v.in_range("preload", preload, 0.0, 1.0)
        off = v.as_float("offset", offset)
        ratio = jnp.abs(off) / self.clearance
        # Centred journal: H >= c_p − √(x_L² + y_L²) > 0 holds whenever |x_L| < c_b.
        self.offset = v.check(
            "offset",
            off,
            ~(ratio < 1.0),
            f"must be smaller in size than the clearance: |offset| < c_b = "
            f"{v.fmt_value(self.clearance)} m",
        )
        self.pads = _validate_pads("pads", pads)

    def pad_arcs(self):
        return np.asarray(self.pads, dtype=np.float64)

    def pad_geometry(self):
        return _lobed_geometry(self.pads, self.preload, self.offset / self.clearance)


@eqx.filter_jit
def _film_force(bearing, x, y, vx, vy, omega, solver, with_hmin):
    """The film force, as its own jitted program: inside an analysis it is traced once per
    bearing structure and input shape, and every `jvp`, `vmap` and linearisation of it reuses that
    trace (JAX caches the transformed call) instead of tracing the Python again. The threshold
    solve calls the force, its Jacobian and its tangents over twenty times."""
    return bearing._film_force_impl(x, y, vx, vy, omega, solver, with_hmin)
