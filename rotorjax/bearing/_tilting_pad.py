"""The tilting-pad journal bearing: rigid pads on pivots, each with its own finite-difference
Reynolds film and its own degrees of freedom.

**Geometry** (lengths in units of the assembled clearance c_b, θ from +x towards +y, the journal
spinning towards +θ). Pad k has its pivot at θ_k, its leading edge (the edge the journal surface
meets first) at θ_k − α·β and its trailing edge at θ_k + (1 − α)·β, with β the pad arc and α the
pivot offset. Its surface has the machined clearance c_p = c_b/(1 − m) (preload m). At rest its
centre of curvature sits at −(c_p − c_b)·u_k (u_k = (cos θ_k, sin θ_k)), so the film at the pivot
is c_b with the journal centred. A tilt δ_k (positive towards +θ) about the pivot moves that centre
by −L·δ_k·τ_k, with L = R + t the lever from the pivot (at the pad's back, pad thickness t) to the
surface and τ_k = (−sin θ_k, cos θ_k); a flexible pivot's radial deflection ξ_k (outwards) moves it
by +ξ_k·u_k. The film of pad k is then

    h = c_p − (c_p − c_b) cos(θ − θ_k) − L δ_k sin(θ − θ_k) + ξ_k cos(θ − θ_k) − e_x cos θ − e_y sin θ,

the classic TPJB film (Lund 1964; Allaire and Flack), which is `PadGeometry`'s form with a moving
centre of curvature; the pads' velocities enter the squeeze term relative to the journal's.

**Loads.** The film on pad k pushes the pad with P_k = ∫ p n dA (n the outward radial) and the
journal with −P_k. Its moment about the pivot is M_k = −L ∫ p sin(θ − θ_k) dA and its radial load
F_k = ∫ p cos(θ − θ_k) dA: the generalized forces of δ_k and ξ_k (virtual work, ∂h/∂δ_k and
∂h/∂ξ_k). The pad's equations of motion are

    I_p δ̈_k = M_k,        m_p ξ̈_k = F_k − k_p ξ_k   (flexible pivot only),

with I_p the pad's pitch inertia about its pivot and k_p the pivot's radial stiffness. The
pivot's rolling friction and the tangential motion of the pad surface during a tilt (∝ t·δ̇) are
neglected, as in Lund's model. The pads ride on the housing: their inertia forces from the housing's
own acceleration are neglected, and the housing receives the film's reaction on the journal.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from .. import _validation as v
from .._constants import TILTING_PAD_DEFAULT_ARC_DEG, TILTING_PAD_DEFAULT_N_PADS
from ._base import Scalar
from ._fdm import (
    DEFAULT_GRID,
    TWO_PI,
    AbstractReynoldsBearing,
    PadGeometry,
    PressureField,
    _common_fields,
)

DEFAULT_PAD_ARC = float(np.deg2rad(TILTING_PAD_DEFAULT_ARC_DEG))
"""Default pad arc β [rad] (72°)."""

PAD_STATE_NAMES = ("tilt", "tilt_rate")
"""The states of a pad on a rigid pivot: tilt δ [rad] (positive towards +θ) and its rate
[rad/s]."""

FLEXIBLE_PAD_STATE_NAMES = ("tilt", "tilt_rate", "pivot", "pivot_rate")
"""The states of a pad on a flexible pivot: tilt δ [rad], its rate [rad/s], the pivot's radial
deflection ξ [m] (outwards, opening the film) and its rate [m/s]."""


class TiltingPadBearing(AbstractReynoldsBearing):
    """A tilting-pad journal bearing: `n_pads` identical rigid pads on pivots, each pad with a
    finite-difference Reynolds film on its own grid and its own equations of motion (see the
    module docstring for the geometry and the equations).

    **Fields (SI, angles in rad):**
    - `radius` R, `length` L, `clearance` c_b (the assembled, pivot clearance) [m]; `viscosity`
      μ [Pa·s].
    - `n_pads`; `pad_arc` β [rad] (n_pads·β ≤ 2π); `pivot_offset` α ∈ (0, 1), the pivot's place
      along the arc from the leading edge (0.5: centred; 0.6: the common offset pivot).
    - `preload` m = 1 − c_b/c_p ∈ [0, 1).
    - `load_on_pad`: True puts the first pad's pivot at θ = 270° (−y, under gravity: load on
      pad); False puts the gap between two pads there (load between pads). The pivots are
      equally spaced, 360°/n_pads apart, in the direction of rotation.
    - `pad_mass` m_p [kg] (used by a flexible pivot) and `pad_inertia` I_p [kg·m²], the pad's pitch
      moment of inertia about its pivot.
    - `pad_thickness` t [m] (default 0): the lever from the pivot to the pad surface is R + t.
    - `pivot_stiffness` k_p [N/m]: the radial stiffness of each pivot; None (default) is a rigid
      pivot (no radial motion).
    - `grid` = (n_axial, n_theta) per pad; `cavitation`, `"gumbel"` (default) or `"reynolds"`
      (see `rotorjax.bearing.CAVITATION_MODELS`).

    **Pad states.** `pad_states` has shape `(n_pads, 2)`, per pad (tilt δ [rad], tilt rate
    [rad/s]), or with a flexible pivot `(n_pads, 4)`, (δ, δ̇, ξ [m], ξ̇ [m/s]) (`PAD_STATE_NAMES`,
    `FLEXIBLE_PAD_STATE_NAMES`); the flat vector of the same numbers, pad by pad, is accepted too.
    Pads are numbered from the first pivot in the direction of rotation (`pivot_angles`). In a
    system they are states of the rotor–bearing system, after the rotor's and pedestals'
    (`system.index.pad(k, i)`).

    **An unloaded pad.** Where a pad's film carries no pressure (light preload, heavy load: the
    journal moves away from it), its moment is zero over a range of tilts: its tilt is
    undetermined. `static_solution` then takes the tilt at the edge of that range and
    `sanity_warnings` reports `unloaded_pad`; in a system the pad adds a near-zero eigenvalue
    pair (a pad that floats). Preload keeps every pad loaded.
    """

    radius: Scalar
    length: Scalar
    clearance: Scalar
    viscosity: Scalar
    preload: Scalar
    pad_mass: Scalar
    pad_inertia: Scalar
    pad_thickness: Scalar
    pivot_stiffness: Scalar | None
    check_shell: bool = eqx.field(static=True)
    n_pads: int = eqx.field(static=True)
    pad_arc: float = eqx.field(static=True)
    pivot_offset: float = eqx.field(static=True)
    load_on_pad: bool = eqx.field(static=True)
    grid: tuple[int, int] = eqx.field(static=True)
    cavitation: str = eqx.field(static=True)

    def __init__(
        self,
        *,
        radius,
        length,
        clearance,
        viscosity,
        n_pads=TILTING_PAD_DEFAULT_N_PADS,
        pad_arc=DEFAULT_PAD_ARC,
        pivot_offset=0.5,
        preload=0.0,
        load_on_pad=True,
        pad_mass,
        pad_inertia,
        pad_thickness=0.0,
        pivot_stiffness=None,
        grid=DEFAULT_GRID,
        cavitation="gumbel",
    ):
        _common_fields(self, radius, length, clearance, viscosity, grid, cavitation)
        if isinstance(n_pads, bool) or not isinstance(n_pads, (int, np.integer)) or n_pads < 1:
            raise v.FieldError("n_pads", n_pads, "must be an integer >= 1")
        self.n_pads = int(n_pads)
        arc = _static_float("pad_arc", pad_arc)
        if not (0.0 < arc <= TWO_PI / self.n_pads + 1e-12):
            raise v.FieldError(
                "pad_arc",
                arc,
                f"must lie in (0, 2π/n_pads] = (0, {TWO_PI / self.n_pads:.6g}] rad, so that "
                f"{self.n_pads} pads do not overlap",
                rule_deg=f"must be a number in (0, {360.0 / self.n_pads:g}] [deg] (360°/n_pads: "
                "pads must not overlap)",
            )
        self.pad_arc = arc
        alpha = _static_float("pivot_offset", pivot_offset)
        if not (0.0 < alpha < 1.0):
            raise v.FieldError(
                "pivot_offset",
                alpha,
                "must lie in (0, 1), the pivot's place along the arc from the leading edge "
                "(0.5: centred)",
            )
        self.pivot_offset = alpha
        if not isinstance(load_on_pad, (bool, np.bool_)):
            raise v.FieldError("load_on_pad", load_on_pad, "must be True or False")
        self.load_on_pad = bool(load_on_pad)
        self.preload = v.in_range("preload", preload, 0.0, 1.0)
        self.pad_mass = v.positive("pad_mass", pad_mass)
        self.pad_inertia = v.positive("pad_inertia", pad_inertia)
        self.pad_thickness = v.nonnegative("pad_thickness", pad_thickness)
        self.pivot_stiffness = (
            None if pivot_stiffness is None else v.positive("pivot_stiffness", pivot_stiffness)
        )

    # ---- geometry --------------------------------------------------------------------------
    def pivot_angles(self) -> np.ndarray:
        """θ_k of each pivot [rad], in [0, 2π), a static numpy array."""
        k = np.arange(self.n_pads)
        first = 1.5 * np.pi + (0.0 if self.load_on_pad else np.pi / self.n_pads)
        return np.mod(first + TWO_PI * k / self.n_pads, TWO_PI)

    def pad_arcs(self):
        start = self.pivot_angles() - self.pivot_offset * self.pad_arc
        return np.stack([start, start + self.pad_arc], axis=1)

    @property
    def flexible_pivot(self) -> bool:
        """True when the pivots have a radial stiffness (the pads have four states each)."""
        return self.pivot_stiffness is not None

    @property
    def pad_state_names(self) -> tuple[str, ...]:
        """The names of each pad's states, in order (see the class docstring)."""
        return FLEXIBLE_PAD_STATE_NAMES if self.flexible_pivot else PAD_STATE_NAMES

    @property
    def pad_clearance(self):
        """c_p = c_b/(1 − m) [m]."""
        return self.clearance * self.pad_clearance_ratio

    @property
    def pad_clearance_ratio(self):
        """c_p/c_b = 1/(1 − m)."""
        return 1.0 / (1.0 - self.preload)

    @property
    def lever(self):
        """L = R + t [m]: from the pivot to the pad surface."""
        return self.radius + self.pad_thickness

    def pad_states_shape(self) -> tuple[int, int]:
        """`(n_pads, states per pad)`: the shape of `pad_states`."""
        return (self.n_pads, len(self.pad_state_names))

    def zero_pad_states(self, dtype=None):
        """The pads at rest: no tilt, no pivot deflection."""
        return jnp.zeros(self.pad_states_shape(), dtype or jnp.result_type(float))

    def _states(self, pad_states, dtype):
        if pad_states is None:
            return self.zero_pad_states(dtype)
        s = jnp.asarray(pad_states, dtype)
        shape = self.pad_states_shape()
        if s.shape == (shape[0] * shape[1],):
            return s.reshape(shape)
        if s.shape != shape:
            raise ValueError(
                f"pad_states has shape {s.shape}, which is invalid: this bearing needs "
                f"{shape} (per pad: {', '.join(self.pad_state_names)}) or the flat "
                f"({shape[0] * shape[1]},)"
            )
        return s

    def _geometry(self, s):
        """`(PadGeometry, (ċx, ċy))` of the pads in states `s` `(n_pads, m)`, in units of c_b."""
        th = self.pivot_angles()
        cos, sin = np.cos(th), np.sin(th)
        c = self.clearance
        cp = self.pad_clearance_ratio
        lam = self.lever / c
        tilt, rate = s[:, 0], s[:, 1]
        cx = -(cp - 1.0) * cos + lam * tilt * sin
        cy = -(cp - 1.0) * sin - lam * tilt * cos
        dcx = lam * rate * sin
        dcy = -lam * rate * cos
        if self.flexible_pivot:
            xi, dxi = s[:, 2] / c, s[:, 3] / c
            cx, cy = cx + xi * cos, cy + xi * sin
            dcx, dcy = dcx + dxi * cos, dcy + dxi * sin
        arcs = self.pad_arcs()
        geo = PadGeometry(start=arcs[:, 0], end=arcs[:, 1], cx=cx, cy=cy, cp=cp + 0.0 * cx)
        return geo, (dcx, dcy)

    def pad_geometry(self):
        """The pads at rest (see `zero_pad_states`); `geometry_at` gives them in any state."""
        return self._geometry(self.zero_pad_states(jnp.result_type(self.clearance)))[0]

    def geometry_at(self, pad_states) -> PadGeometry:
        """The pads' `PadGeometry` (units of c_b) in `pad_states`."""
        return self._geometry(self._states(pad_states, jnp.result_type(float)))[0]

    def locked(self, pad_states=None) -> LockedPadBearing:
        """The fixed-geometry bearing of these pads held in `pad_states` (default: at rest): a
        multi-pad `AbstractReynoldsBearing` whose force, pressure, film and performance are this
        bearing's with its pads locked there."""
        geo = self.geometry_at(pad_states)
        return LockedPadBearing(self, geo)

    # ---- the film --------------------------------------------------------------------------
    def pad_loads(self, x, y, vx, vy, omega, pad_states=None):
        """`(Fx, Fy, moments, radial)`: the film force on the journal [N], and per pad
        (shape `(n_pads,)`) the film's moment about the pivot M_k [N·m] (positive towards +θ)
        and its radial load on the pivot F_k [N] (outwards). Arguments as `force`."""
        args = tuple(jnp.asarray(a) for a in (x, y, vx, vy, omega))
        s = self._states(pad_states, jnp.result_type(*args, float))
        fx, fy, mom, rad, hmin = _pad_loads(self, *args, s)
        zero = 0.0 * jnp.sum(self._check_inside(x, y, hmin)) if self.check_shell else 0.0
        return fx + zero, fy + zero, mom, rad

    def force(self, x, y, vx, vy, omega, pad_states=None):
        """The film force `(Fx, Fy)` [N] on the journal with the pads in `pad_states` (see the
        class docstring; default: at rest, untilted). Other arguments as
        `AbstractBearing.force`."""
        fx, fy, _, _ = self.pad_loads(x, y, vx, vy, omega, pad_states)
        return fx, fy

    def pad_rates(self, moments, radial, pad_states):
        """The time derivatives of the pad states `(n_pads, m)`, from the film's moments and
        radial loads (the pad equations of motion)."""
        s = self._states(pad_states, jnp.result_type(moments))
        cols = [s[:, 1], moments / self.pad_inertia]
        if self.flexible_pivot:
            cols += [s[:, 3], (radial - self.pivot_stiffness * s[:, 2]) / self.pad_mass]
        return jnp.stack(cols, axis=1)

    # ---- internal states (the system interface, see AbstractBearing) -------------------------
    @property
    def n_internal_states(self) -> int:
        shape = self.pad_states_shape()
        return shape[0] * shape[1]

    def internal_state_names(self):
        return tuple(f"pad {i} {n}" for i in range(self.n_pads) for n in self.pad_state_names)

    def internal_pairs(self):
        m = len(self.pad_state_names)
        return tuple(
            (m * i + 2 * j, m * i + 2 * j + 1) for i in range(self.n_pads) for j in range(m // 2)
        )

    def internal_inertia(self):
        """Per pair of `internal_pairs`: I_p/L for the tilt (the moment's equivalent force at the
        pad surface), m_p for the pivot."""
        per = [self.pad_inertia / self.lever]
        if self.flexible_pivot:
            per.append(self.pad_mass)
        return jnp.tile(jnp.stack(per), self.n_pads)

    def film_loads(self, x, y, vx, vy, omega, states):
        fx, fy, mom, rad = self.pad_loads(x, y, vx, vy, omega, states)
        return fx, fy, self.pad_rates(mom, rad, states).reshape(-1)

    def static_state(self, load, omega, *, max_steps: int = 128):
        """`(x, y, pad_states, converged)`: the journal position [m] and the pads' states (rates
        zero), flat, that carry `load` (Wx, Wy) [N] at Ω. See `static_solution`."""
        from ._tilting_static import static_state

        x, y, s, ok = static_state(self, jnp.asarray(load), omega, max_steps=max_steps)
        return x, y, s.reshape(-1), ok

    def groove_angles(self):
        """None: the spaces between tilting pads feed the oil, but the pads are not a bore with
        grooves (a load between pads is a design choice, not a groove in the load zone)."""
        return ()

    def min_film(self, x, y, pad_states=None):
        """h_min [m] over all pads with the pads in `pad_states` (default: at rest)."""
        return self.min_film_location(x, y, pad_states)[0]

    def min_film_location(self, x, y, pad_states=None):
        """`(h_min [m], θ [rad])` with the pads in `pad_states` (default: at rest)."""
        return self.locked(pad_states).min_film_location(x, y)

    def pressure(self, x, y, vx, vy, omega, pad_states=None) -> PressureField:
        """The pressure field [Pa] and film [m] on every pad, the pads in `pad_states`."""
        geo, vel = self._geometry(self._states(pad_states, jnp.result_type(float)))
        return self._pressure_field(x, y, vx, vy, omega, geo=geo, pad_velocity=vel)

    def _static_result(self, wvec, omega, solver, max_steps):
        """The journal and the pads solved together, the coefficients reduced (see
        `static_solution`)."""
        from ._tilting_static import tilting_pad_static_core

        return tilting_pad_static_core(self, wvec, omega, solver, max_steps)

    def static_position(self, load, omega, *, max_steps: int = 128):
        """See `AbstractBearing.static_position`: the journal of the joint journal and pad
        equilibrium (`static_state`)."""
        x, y, _, ok = self.static_state(load, omega, max_steps=max_steps)
        return x, y, ok


def _static_float(name, value):
    if not v.is_concrete(value):
        raise ValueError(
            f"{name} is invalid: it must be a concrete number, not a traced value (the pad arcs "
            "are static geometry; vmap or differentiate the other fields instead)"
        )
    try:
        out = float(np.asarray(value, dtype=np.float64))
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} = {value!r} is invalid: must be a number") from e
    if not np.isfinite(out):
        raise ValueError(f"{name} = {value!r} is invalid: must be finite")
    return out


class LockedPadBearing(AbstractReynoldsBearing):
    """The pads of a `TiltingPadBearing` locked in given states: a fixed-geometry multi-pad film
    (`TiltingPadBearing.locked`). Its pads' arcs, clearances and centres of curvature are the
    tilting bearing's in those states; its force has no pad motion in the squeeze term."""

    radius: Scalar
    length: Scalar
    clearance: Scalar
    viscosity: Scalar
    cx: Scalar
    cy: Scalar
    cp: Scalar
    check_shell: bool = eqx.field(static=True)
    pads: tuple[tuple[float, float], ...] = eqx.field(static=True)
    grid: tuple[int, int] = eqx.field(static=True)
    cavitation: str = eqx.field(static=True)

    def __init__(self, bearing: TiltingPadBearing, geometry: PadGeometry):
        self.radius = bearing.radius
        self.length = bearing.length
        self.clearance = bearing.clearance
        self.viscosity = bearing.viscosity
        self.cx, self.cy, self.cp = geometry.cx, geometry.cy, geometry.cp
        self.check_shell = bearing.check_shell
        self.pads = tuple((float(a), float(b)) for a, b in bearing.pad_arcs())
        self.grid = bearing.grid
        self.cavitation = bearing.cavitation

    def replace(self, **changes):
        raise ValueError(
            "LockedPadBearing.replace is invalid: change the TiltingPadBearing and lock it again"
        )

    def pad_arcs(self):
        return np.asarray(self.pads, dtype=np.float64)

    def pad_geometry(self):
        arcs = self.pad_arcs()
        return PadGeometry(start=arcs[:, 0], end=arcs[:, 1], cx=self.cx, cy=self.cy, cp=self.cp)


@eqx.filter_jit
def _pad_loads(bearing, x, y, vx, vy, omega, s):
    """Journal force, pad moments and radial loads, and each pad's h_min (units of c_b), as one
    jitted program (traced once per bearing structure, as `_fdm._film_force`)."""
    geo, vel = bearing._geometry(s)
    px, py, hmin = bearing._pad_loads(x, y, vx, vy, omega, "separable", geo=geo, pad_velocity=vel)
    th = bearing.pivot_angles()
    cos, sin = jnp.asarray(np.cos(th)), jnp.asarray(np.sin(th))
    moments = -bearing.lever * (py * cos - px * sin)
    radial = px * cos + py * sin
    return -jnp.sum(px), -jnp.sum(py), moments, radial, hmin


def _radial_offset(bearing, ex, ey):
    """Per pad, the journal's radial position a_rest (in c_b) relative to the pad's centre of
    curvature at rest, along the pivot direction u_k: e·u_k + c_p − 1."""
    th = bearing.pivot_angles()
    return ex * np.cos(th) + ey * np.sin(th) + (bearing.pad_clearance_ratio - 1.0)


def _tangential_bounds(bearing, a):
    """Per pad, the interval (b_lo, b_hi) of the journal's tangential position b (in c_b, along
    τ_k) relative to the pad's centre of curvature that keeps the film H = c_p − a cos φ −
    b sin φ positive over the pad (φ = θ − θ_k from −α·β to (1 − α)·β), given its radial
    position a < c_p. Arcs beyond 180° on either side of the pivot are not bounded there."""
    cp = bearing.pad_clearance_ratio

    def bound(phi):
        # min over φ' ∈ (0, φ] of (c_p − a cos φ')/sin φ': stationary where cos φ' = a/c_p
        at_edge = (cp - a * np.cos(phi)) / np.sin(phi) if phi < np.pi else jnp.inf
        interior = jnp.sqrt(jnp.maximum(cp * cp - a * a, 0.0))
        stationary_inside = jnp.arccos(jnp.clip(a / cp, -1.0, 1.0)) <= phi
        return jnp.where(stationary_inside, interior, at_edge)

    lead = bearing.pivot_offset * bearing.pad_arc
    trail = (1.0 - bearing.pivot_offset) * bearing.pad_arc
    return -bound(lead), bound(trail)
