"""Gümbel (half-Sommerfeld) cavitation that is differentiable to third order.

The Reynolds solve gives a full-Sommerfeld pressure at the nodes. Gümbel's condition keeps only the
positive part. Clipping node values (`max(p, 0)`) and summing gives forces whose second autodiff
derivatives are wrong and do not converge: the moving film boundary θ₀ contributes a term
(∂p/∂e)²/|∂p/∂θ| that a node-wise clip never sees.

Here the positive part of a local reconstruction of p(θ) is integrated exactly, with its zero
crossing located inside each cell.

- **The reconstruction is quadratic in each cell,** p(u) = a + (b − a)u − s·u(1 − u) on u ∈ [0, 1],
  through the two node values a, b, with the curvature s = (δ²p_j + δ²p_{j+1})/4 from the
  neighbouring second differences. It is continuous at the nodes. A piecewise-*linear*
  reconstruction gets second derivatives right but not third ones: the third derivative of
  ∫p⁺ contains g³·p_θθ/p_θ³ (g = ∂p/∂e at θ₀), and a linear interpolant has p_θθ = 0 inside every
  cell, so that term is lost at every grid size (d³F/de³ then stalls below the short-bearing
  value; docs/design.md). The quadratic keeps it, and third derivatives converge.
- **The weights** (cos θ, sin θ) are interpolated linearly in each cell; the integral of
  quadratic × linear over the wetted part [u0, u1] is done by Simpson's rule, which is exact there.
- **Ties** (a node pressure exactly zero, as happens at h_min and h_max when the journal sits on a
  grid line) are classified with one strict predicate, `p > 0`, for both cells that share the node.
  The boundary term then lands in exactly one of the two cells, whichever way round-off falls, so
  derivatives are the same on both sides of the tie.
- **The tangent is a custom JVP** in p: one weight per node, so a tangent is one contraction. The
  reconstruction vanishes at the wetted part's moving ends, so the exact derivative has no
  boundary term (`_integral_p_jvp`); the tests check it against autodiff of the formula to
  third order.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
from jax.custom_derivatives import SymbolicZero


def _cell_curvature(p):
    """s = (δ²p_j + δ²p_{j+1})/4 per cell, second differences copied outwards at the ends."""
    d2 = p[..., 2:] - 2.0 * p[..., 1:-1] + p[..., :-2]
    d2 = jnp.concatenate([d2[..., :1], d2, d2[..., -1:]], axis=-1)
    return 0.25 * (d2[..., :-1] + d2[..., 1:])


def _cells(p):
    """Per cell of the reconstruction: the node values (a, b), the curvature s and the wetted part
    [u0, u1] of u ∈ [0, 1] (u0 = u1 = 0 where the cell is dry)."""
    a = p[..., :-1]
    b = p[..., 1:]
    s = _cell_curvature(p)
    pa = a > 0
    pb = b > 0
    both = pa & pb
    mixed = pa ^ pb
    # Root of s·u² + (b − a − s)·u + a = 0 in [0, 1], in the cancellation-free form
    # u = −2a/(B + sign(B)·√(B² − 4sa)); it reduces to a/(a − b) when s = 0.
    big_b = b - a - s
    sgn = jnp.where(big_b >= 0, 1.0, -1.0)
    disc = jnp.maximum(big_b * big_b - 4.0 * s * a, 0.0)
    root = jnp.sqrt(jnp.where(mixed, disc, 1.0))
    den = jnp.where(mixed, big_b + sgn * root, 1.0)
    ucross = jnp.clip(jnp.where(mixed, -2.0 * a / den, 0.0), 0.0, 1.0)
    u0 = jnp.where(pb & ~pa, ucross, 0.0)
    u1 = jnp.where(pa & ~pb, ucross, 1.0)
    u1 = jnp.where(both | mixed, u1, 0.0)
    return a, b, s, pa, pb, both | mixed, u0, u1


def _integral(p, dtheta, weights, cells=None):
    """The integral itself (`cells`: `_cells(p)`, when the caller already has them)."""
    a, b, s, pa, pb, wet, u0, u1 = _cells(p) if cells is None else cells
    um = 0.5 * (u0 + u1)

    def pres(u):
        return a + (b - a) * u - s * u * (1.0 - u)

    p0 = jnp.where(pa, a, 0.0)
    p1 = jnp.where(pb, b, 0.0)
    pm = jnp.where(wet, pres(um), 0.0)
    scale = (u1 - u0) * dtheta[..., None] / 6.0
    out = []
    for w in weights:
        wa = w[..., :-1]
        dw = w[..., 1:] - wa
        cell = scale * (p0 * (wa + u0 * dw) + 4.0 * pm * (wa + um * dw) + p1 * (wa + u1 * dw))
        out.append(jnp.sum(cell, axis=-1))
    return tuple(out)


@jax.custom_jvp
def _integral_p(p, dtheta, weights):
    return _integral(p, dtheta, weights)


@functools.partial(_integral_p.defjvp, symbolic_zeros=True)
def _integral_p_jvp(primals, tangents):
    """The tangent in p as one weight per node, G, so that d∫ = Σ G·dp: a contraction per tangent
    (autodiff through the root formula materialised some forty cell-sized intermediates per
    tangent; under `jacfwd` over a batch of states that cost 13× the force). The reconstruction
    vanishes at the wetted part's moving ends, so d∫ = ∫_{u0}^{u1} dp(u)·w(u) du·Δθ exactly, with
    dp(u) = da(1 − u) + db·u − ds·u(1 − u) linear in the node tangents. The rule is plain JAX
    (G depends on p through u0, u1), so it is differentiated in turn for higher derivatives."""
    p, dtheta, weights = primals
    dp, ddtheta, dweights = tangents
    cells = _cells(p)
    out = _integral(p, dtheta, weights, cells)
    u0, u1 = cells[-2:]
    m = [(u1 ** (k + 1) - u0 ** (k + 1)) / (k + 1) for k in range(4)]  # ∫ u^k du
    dth = jnp.asarray(dtheta)[..., None]
    curvature_t = jax.linear_transpose(_cell_curvature, p)
    zero = jnp.zeros(p.shape[:-1] + (1,), p.dtype)

    def node_weight(w):
        wa = w[..., :-1]
        dw = w[..., 1:] - wa
        ga = dth * (wa * m[0] + (dw - wa) * m[1] - dw * m[2])  # ∫(1 − u)w
        gb = dth * (wa * m[1] + dw * m[2])  # ∫u·w
        gs = dth * (wa * m[1] + (dw - wa) * m[2] - dw * m[3])  # ∫u(1 − u)w
        shape = jnp.broadcast_shapes(ga.shape, p[..., :-1].shape)
        ga, gb, gs = (jnp.broadcast_to(g, shape) for g in (ga, gb, gs))
        (g_curv,) = curvature_t(gs)
        return jnp.concatenate([ga, zero], -1) + jnp.concatenate([zero, gb], -1) - g_curv

    if isinstance(dp, SymbolicZero):
        tangent = [jnp.zeros(o.shape, o.dtype) for o in out]
    else:
        tangent = [jnp.sum(node_weight(w) * dp, axis=-1) for w in weights]
    if not all(isinstance(t, SymbolicZero) for t in (ddtheta, *dweights)):
        # a grid or weight that depends on the differentiated inputs: its part by autodiff of the
        # formula (the production film has constant tables, so this is not traced there)
        inst = lambda t, x: jnp.zeros_like(x) if isinstance(t, SymbolicZero) else t
        _, extra = jax.jvp(
            lambda dt, ws: _integral(p, dt, ws),
            (dtheta, weights),
            (inst(ddtheta, dtheta), tuple(inst(t, x) for t, x in zip(dweights, weights))),
        )
        tangent = [t + e for t, e in zip(tangent, extra)]
    return out, tuple(tangent)


def positive_part_integral(p, dtheta, weights):
    """∫ p⁺(θ) w(θ) dθ along the last axis, on a uniform grid (see the module docstring).

    **Arguments:**
    - `p`: node pressures, shape `(..., n + 1)` with n ≥ 2, along θ.
    - `dtheta`: the uniform θ step [rad], broadcastable to `p[..., 0]`.
    - `weights`: node values of each weight, each broadcastable to `p`.

    **Returns:** a tuple, one array of shape `p.shape[:-1]` per weight.
    """
    p = jnp.asarray(p)
    dtheta = jnp.asarray(dtheta, p.dtype)
    weights = tuple(jnp.asarray(w, p.dtype) for w in weights)
    return _integral_p(p, dtheta, weights)
