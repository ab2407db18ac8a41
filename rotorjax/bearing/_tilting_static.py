"""The static equilibrium of a tilting-pad bearing (journal and pads together) and its
linearised coefficients: the full set over journal and pad degrees of freedom, and the 2×2 set
reduced to the journal at a whirl frequency ω by condensing the pads out."""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _programs, _validation as v
from ._base import without_shell_check
from ._static import DynamicCoefficients, default_solver, ocvirk_start, static_report
from ._tilting_pad import TiltingPadBearing, _radial_offset, _tangential_bounds

_R_SAFE = 1.0
"""The journal disc (in c_b) of the rigid-pivot solve: every pad's pivot half-plane e·u_k < c_b
contains it, so each pad keeps a tilt with a positive film."""


class TiltingPadCoefficients(eqx.Module):
    """The linearised generalized forces of a tilting-pad bearing about a static state, over its
    degrees of freedom z = (x, y, then per pad: δ_k [rad] and, with a flexible pivot, ξ_k [m]):

        Q ≈ Q₀ − K·Δz − C·Δż − M·Δz̈,

    with Q = (F_x, F_y, per pad M_k [N·m] and F_k − k_p ξ_k [N]): `K = −∂Q/∂z`, `C = −∂Q/∂ż` by
    forward-mode autodiff of the film, and `M` the pads' inertia (zero on the journal rows, which
    carry no mass of the bearing). `dofs` names the rows.

    `reduced(omega)` condenses the pads out at the whirl frequency ω: with Z = K + iωC − ω²M
    partitioned journal (j) / pads (p), Z_r = Z_jj − Z_jp Z_pp⁻¹ Z_pj, and K(ω) = Re Z_r,
    C(ω) = Im Z_r/ω: the 2×2 coefficients of the film force under journal motion at ω, with the
    pads responding.
    """

    K: Float[Array, "d d"]
    C: Float[Array, "d d"]
    M: Float[Array, "d d"]
    dofs: tuple[str, ...] = eqx.field(static=True)

    def impedance(self, omega):
        """Z_r(ω) (complex, 2×2) [N/m]: F̂ = −Z_r r̂ for journal motion r̂·e^{iωt}."""
        w = jnp.asarray(omega)
        z = self.K + 1j * w * self.C - w**2 * self.M
        zjj, zjp, zpj, zpp = z[:2, :2], z[:2, 2:], z[2:, :2], z[2:, 2:]
        return zjj - zjp @ jnp.linalg.solve(zpp, zpj)

    def reduced(self, omega) -> DynamicCoefficients:
        """K(ω), C(ω) at whirl frequency ω [rad/s] > 0 (see the class docstring)."""
        w = v.positive("omega", omega)
        z = self.impedance(w)
        return DynamicCoefficients(K=jnp.real(z), C=jnp.imag(z) / w)


def _journal_guess(bearing, wvec, omega):
    """The Ocvirk eccentricity (as the fixed-pad bearings start) along the load: a tilting-pad
    bearing's attitude angle is small."""
    rho0 = ocvirk_start(bearing, wvec, omega)
    ang = jnp.arctan2(wvec[1], wvec[0])
    return rho0 * jnp.stack([jnp.cos(ang), jnp.sin(ang)])


def _unpack(bearing, u):
    """Unknowns → (e (c_b), pad states (n_pads, m) with zero rates). The journal: in the disc of
    radius `_R_SAFE` for rigid pivots, free for flexible ones. Per pad: its tangential offset b
    from the journal in the interval that keeps its film positive (`tanh`), and for a flexible
    pivot its radial offset a = c_p − softplus(·) < c_p, the pivot's deflection following."""
    n = bearing.n_pads
    c = bearing.clearance
    th = bearing.pivot_angles()
    cos, sin = np.cos(th), np.sin(th)
    if bearing.flexible_pivot:
        e = u[:2]
    else:
        e = _R_SAFE * u[:2] / jnp.sqrt(1.0 + jnp.sum(u[:2] ** 2))
    a_rest = _radial_offset(bearing, e[0], e[1])
    if bearing.flexible_pivot:
        a = bearing.pad_clearance_ratio - jax.nn.softplus(u[2 + n :])
    else:
        a = a_rest
    lo, hi = _tangential_bounds(bearing, a)
    b = 0.5 * (lo + hi) + 0.5 * (hi - lo) * jnp.tanh(u[2 : 2 + n])
    tilt = (b - (-e[0] * sin + e[1] * cos)) / (bearing.lever / c)
    zero = jnp.zeros_like(tilt)
    cols = [tilt, zero]
    if bearing.flexible_pivot:
        cols += [(a_rest - a) * c, zero]  # ξ: the pad's centre moves out by the deflection
    return e, jnp.stack(cols, axis=1)


_W_BRACKET = 4.0
"""The tilt unknown's bracket for the starting bisection: tanh(±4) is within 7e-4 of either end of
the pad's feasible interval."""


def _start(bearing, wvec, omega):
    """The journal at its guess, each pad (undeflected) at its zero-moment tilt there: a
    bisection per pad on the tilt unknown, all pads at once (each pad's moment depends on its own
    tilt only). A start only: no derivatives pass through it."""
    n = bearing.n_pads
    e0 = jax.lax.stop_gradient(_journal_guess(bearing, wvec, omega))
    if bearing.flexible_pivot:
        u_j = e0
        gap = jnp.maximum(bearing.pad_clearance_ratio - _radial_offset(bearing, *e0), 1e-3)
        u_r = [gap + jnp.log(-jnp.expm1(-gap))]  # softplus⁻¹(gap): ξ = 0
    else:
        u_j = e0 / jnp.sqrt(_R_SAFE**2 - jnp.sum(e0**2))
        u_r = []
    c = bearing.clearance

    def moments(w):
        u = jnp.concatenate([u_j, w] + u_r)
        e, s = _unpack(bearing, u)
        return bearing.pad_loads(e[0] * c, e[1] * c, 0.0, 0.0, omega, s)[2]

    # The moment falls through zero as the tilt closes the trailing edge (the tilt is stable).
    # Where a tilt leaves the pad without pressure the moment is zero: counting that side as
    # positive finds the loaded root, or for a pad that carries nothing the edge of its
    # pressure-free range.
    lo = jnp.full((n,), -_W_BRACKET, e0.dtype)
    hi = -lo

    def body(_, bracket):
        lo, hi = bracket
        mid = 0.5 * (lo + hi)
        up = moments(mid) >= 0
        return jnp.where(up, mid, lo), jnp.where(up, hi, mid)

    lo, hi = jax.lax.fori_loop(0, 30, body, (lo, hi))
    return jax.lax.stop_gradient(jnp.concatenate([u_j, 0.5 * (lo + hi)] + u_r))


_UNLOADED = 1e-9
"""The slope, per unit tilt unknown, of the term that picks one tilt for a pad that carries no
pressure (below, `_residual`): small enough to move a loaded pad's tilt by a relative 1e-9 of its
moment stiffness, and the residual it leaves is checked against `_TOL` without it."""


def _residual(u, args, regular=True):
    """Force per load; moment per lever × load; a flexible pivot's radial balance per load.

    A pad whose film carries no pressure has zero moment over a range of tilts: any tilt there is
    an equilibrium, and the Jacobian is singular. `regular` adds −`_UNLOADED`·w_k to each moment
    (w_k the pad's tilt unknown), which picks the one nearest w = 0 (or the edge of the
    pressure-free range) and leaves a loaded pad's root where it was, to a relative 1e-9."""
    bearing, wvec, omega = args
    c = bearing.clearance
    n = bearing.n_pads
    e, s = _unpack(bearing, u)
    fx, fy, mom, rad = bearing.pad_loads(e[0] * c, e[1] * c, 0.0, 0.0, omega, s)
    w = jnp.linalg.norm(wvec)
    m_res = mom / (bearing.lever * w)
    if regular:
        m_res = m_res - _UNLOADED * u[2 : 2 + n]
    parts = [(jnp.stack([fx, fy]) + wvec) / w, m_res]
    if bearing.flexible_pivot:
        parts.append((rad - bearing.pivot_stiffness * s[:, 2]) / w)
    return jnp.concatenate(parts)


_TOL = 1e-8
"""The largest residual (force per load, moment per lever × load) a static state may keep."""


def _solve(bearing, wvec, omega, solver, max_steps):
    """Newton from the bisected start; where it fails, `solver` (None: Levenberg–Marquardt,
    `rotorjax.bearing._static.default_solver`) from the same start, accepted on its residual."""
    import optimistix as optx

    solver = default_solver() if solver is None else solver
    bearing = without_shell_check(bearing)  # every iterate keeps the films positive
    args = (bearing, wvec, omega)
    u0 = _start(bearing, wvec, omega)

    def run(s):
        sol = optx.root_find(_residual, s, u0, args=args, max_steps=max_steps, throw=False)
        res = jnp.max(jnp.abs(_residual(sol.value, args, regular=False)))
        good = jnp.isfinite(res) & (res < _TOL)
        return sol.value, res, sol.stats["num_steps"], good

    first = run(optx.Newton(rtol=1e-12, atol=1e-12))
    u, res, steps, ok = jax.lax.cond(first[3], lambda: first, lambda: run(solver))
    e, s = _unpack(bearing, u)
    return e * bearing.clearance, s, res, steps, ok


@_programs.jit
def _static_state(bearing, wvec, omega, max_steps):
    r, s, _, _, ok = _solve(bearing, wvec, omega, None, max_steps)
    return r[0], r[1], s, ok


def static_state(bearing, wvec, omega, *, max_steps=128):
    """See `TiltingPadBearing.static_state`."""
    omega = jnp.asarray(omega, jnp.result_type(float))
    return _static_state(bearing, jnp.asarray(wvec, omega.dtype), omega, max_steps)


def full_coefficients(bearing: TiltingPadBearing, x, y, pad_states, omega):
    """`TiltingPadCoefficients` of `bearing` about the journal at (x, y) [m] and the pads in
    `pad_states` (their rates ignored: the linearisation is about rest), at speed Ω."""
    s0 = bearing._states(pad_states, jnp.result_type(float))
    n = bearing.n_pads
    flex = bearing.flexible_pivot
    m = 2 if flex else 1  # pad displacement dofs per pad
    disp_cols = [0, 2] if flex else [0]
    rate_cols = [1, 3] if flex else [1]

    def q_of(z, zd):
        s = s0.at[:, disp_cols].set(z[2:].reshape(n, m)).at[:, rate_cols].set(zd[2:].reshape(n, m))
        fx, fy, mom, rad = bearing.pad_loads(z[0], z[1], zd[0], zd[1], omega, s)
        per = [mom]
        if flex:
            per.append(rad - bearing.pivot_stiffness * s[:, 2])
        return jnp.concatenate([jnp.stack([fx, fy]), jnp.stack(per, axis=1).reshape(-1)])

    z0 = jnp.concatenate(
        [jnp.stack([jnp.asarray(x), jnp.asarray(y)]), s0[:, disp_cols].reshape(-1)]
    )
    zd0 = jnp.zeros_like(z0)
    k = -jax.jacfwd(q_of, argnums=0)(z0, zd0)
    cmat = -jax.jacfwd(q_of, argnums=1)(z0, zd0)
    per = [bearing.pad_inertia] + ([bearing.pad_mass] if flex else [])
    mass = jnp.concatenate([jnp.zeros((2,), k.dtype), jnp.tile(jnp.stack(per), n).astype(k.dtype)])
    names = ["x", "y"] + [
        f"pad {i} {nm}" for i in range(n) for nm in (("tilt", "pivot") if flex else ("tilt",))
    ]
    return TiltingPadCoefficients(K=k, C=cmat, M=jnp.diag(mass), dofs=tuple(names))


@_programs.jit
def tilting_pad_static_core(bearing, wvec, omega, solver, max_steps):
    bearing = without_shell_check(bearing)
    r, s, res, steps, ok = _solve(bearing, wvec, omega, solver, max_steps)
    x, y = r[0], r[1]
    full = full_coefficients(bearing, x, y, s, omega)
    out = static_report(
        bearing.locked(s),
        x,
        y,
        wvec,
        omega,
        res,
        steps,
        full.reduced(omega),
        pad_states=s,
        pad_coefficients=full,
    )
    return out, ok
