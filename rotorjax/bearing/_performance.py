"""Friction, power loss and oil flow of a finite-difference bearing, from its pressure field.

On each pad, with U = ΩR the journal's surface speed, h the film, p the load-carrying pressure
(Gümbel's p⁺, or the Swift–Stieber p ≥ 0) and z the axial coordinate:

- **Friction** on the journal, τ = μU/h + (h/2R)·∂p/∂θ (Couette plus Poiseuille shear at the moving
  surface). The Couette term acts over the whole of every pad: neither cavitation model tracks a
  film fraction, so the ruptured film is taken as full for shear, as Raimondi and Boyd do (it gives
  Petroff's law as ε → 0). The Poiseuille term is integrated by parts, −½∬ p ∂h/∂θ dθ dz (p = 0 on
  the pad edges and ends), with ∂h/∂θ exact from the pad geometry. Friction force F_f = ∬ τ R dθ dz,
  torque T = F_f R, power loss P = F_f U.
- **Inlet flow**, the circumferential flow ∫ (Uh/2 − h³/(12μR)·∂p/∂θ) dz into the film: through each
  pad's leading edge, summed over the pads; for the ungrooved 360° film, through the line of
  maximum film thickness (where Raimondi and Boyd start their film).
- **Side flow**, the leakage out of both ends, 2∫ h³/(12μ)·(−∂p/∂z) R dθ at z = L/2.

Where a pad's film ruptures and then reforms inside the pad, neither model conserves mass at the
reformation line (that needs a JFO/Elrod film, not modelled), so the side flow of such a pad is
not bounded by its inlet flow; `sanity_warnings` says so when the side flow exceeds the inlet.

Integrals are trapezoidal on the grid nodes, and the end gradients one-sided of second order, so
all three converge as O(Δ²) with the grid. With Gümbel's condition the flows come from the
clipped field, which does not conserve mass at the rupture line; use `cavitation="reynolds"` for
flows to compare with a databook.
"""

from __future__ import annotations

import jax.numpy as jnp


def film_performance(bearing, x, y, omega, field):
    """`(friction_force [N], inlet_flow [m³/s], side_flow [m³/s])` of an
    `AbstractReynoldsBearing` with the journal at (x, y) [m] and the pressure `field`
    (`PressureField`, [Pa])."""
    c, r, length, mu = bearing.clearance, bearing.radius, bearing.length, bearing.viscosity
    u = omega * r
    geo = bearing.pad_geometry()
    exl = (x / c - geo.cx)[:, None]
    eyl = (y / c - geo.cy)[:, None]
    theta = jnp.asarray(field.theta)
    h = field.film
    dh = c * (exl * jnp.sin(theta) - eyl * jnp.cos(theta))
    p = field.cavitated  # the load-carrying pressure, (pads, axial nodes, θ nodes)
    n_axial = p.shape[1] - 1
    dxbar = 2.0 / n_axial
    dz = 0.5 * length * dxbar
    dth = theta[:, 1] - theta[:, 0]  # (pads,)
    p_z = jnp.trapezoid(p, dx=dz, axis=1)  # ∫ p dz, (pads, θ nodes)

    couette = mu * u * r * length * jnp.trapezoid(1.0 / h, dx=dth[:, None])
    poiseuille = -0.5 * jnp.trapezoid(p_z * dh, dx=dth[:, None])
    friction = jnp.sum(couette + poiseuille)

    # ∂p/∂θ and h at the inlet line of each pad, averaged over z.
    if bearing.periodic:
        pz = p_z[0, :-1]  # the open circle of nodes
        j = jnp.argmax(h[0, :-1])
        dpz = (pz[(j + 1) % pz.shape[0]] - pz[j - 1]) / (2.0 * dth[0])
        h_in, dpz_in = h[0, j][None], dpz[None]
    else:
        h_in = h[:, 0]
        dpz_in = (-3.0 * p_z[:, 0] + 4.0 * p_z[:, 1] - p_z[:, 2]) / (2.0 * dth)
    inlet = jnp.sum(0.5 * u * h_in * length - h_in**3 / (12.0 * mu * r) * dpz_in)

    # −∂p/∂z at z = L/2 (p = 0 there), second-order one-sided.
    dp_end = (4.0 * p[:, -2, :] - p[:, -3, :]) / (2.0 * dxbar) * (2.0 / length)
    leak = h**3 / (12.0 * mu) * dp_end * r
    side = 2.0 * jnp.sum(jnp.trapezoid(leak, dx=dth[:, None]))
    return friction, inlet, side
