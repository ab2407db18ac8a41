"""Gümbel (half-Sommerfeld) cavitation that is differentiable to third order.

The Reynolds solve gives a full-Sommerfeld pressure at the nodes. Gümbel's condition keeps only the
positive part. Clipping node values (`max(p, 0)`) and summing gives forces whose second autodiff
derivatives are wrong and do not converge: the moving film boundary θ₀ contributes a term
(∂p/∂e)²/|∂p/∂θ| that a node-wise clip never sees.

Here the positive part of a local reconstruction of p(θ) is integrated exactly, with its zero
crossing located inside each cell.

- **The reconstruction is a cubic in each cell,** p(u) = a(1 − u) + b·u − u(1 − u)·[(2 − u)M₀ +
  (1 + u)M₁]/6 on u ∈ [0, 1], the cubic spline segment through the two node values a, b whose
  curvature p'' runs linearly from M₀ = δ²p_j to M₁ = δ²p_{j+1}, the second differences at its
  nodes. It is continuous at the nodes, and so is its curvature (except beside the crossing cells
  under `double_roots`, below). A piecewise-*linear* reconstruction gets second derivatives right
  but not third ones: the third derivative of ∫p⁺ contains g³·p_θθ/p_θ³ (g = ∂p/∂e at θ₀), and a
  linear interpolant has p_θθ = 0 inside every cell, so that term is lost at every grid size
  (d³F/de³ then stalls below the short-bearing value; docs/design.md). A quadratic with one
  curvature per cell (the mean of the two nodes') keeps the term, but its p_θθ at θ₀ jumps as the
  crossing passes a node, and near a steep film (the squeeze direction at ε = 0.8, where p_θθ
  changes fast across the crossing cell) its third derivative scattered by ±20% from one grid to
  the next. The curvature that varies with the crossing point brings that to ±3% and converges
  (docs/validation.md).
- **The zero crossing** in a cell whose node values differ in sign starts from the quadratic's
  root (with the cell's mean curvature, in closed form) and is polished by `NEWTON_POLISH` Newton
  steps on the cubic, which converge from there to round-off. Its derivatives are the implicit
  function theorem's at the converged root (`_root`), to every order.
- **Double roots** (`double_roots=True`: the Swift–Stieber field, ≥ 0 and meeting its rupture line
  with p = ∂p/∂θ = 0): where the cubic's root is double, Newton converges only linearly and the
  tangent rule's premise (the reconstruction vanishes at the crossing) fails by the leftover
  residual, enough to stall a static solve near |F + W|/|W| = 1e-8. Cells with a crossing then
  take the quadratic with the cell's mean curvature (M₀ = M₁), whose root is closed form; the wet
  cells keep the cubic, so a film that does not rupture integrates the same under both conditions.
- **The weights** (cos θ, sin θ) are interpolated linearly in each cell; the integral of
  cubic × linear over the wetted part [u0, u1] is taken exactly from the moments ∫u^k du.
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


def _node_curvature(p):
    """M_j = δ²p_j, the second difference at every node, copied outwards at the two ends."""
    d2 = p[..., 2:] - 2.0 * p[..., 1:-1] + p[..., :-2]
    return jnp.concatenate([d2[..., :1], d2, d2[..., -1:]], axis=-1)


def _cell_curvatures(p, quadratic=None):
    """(M0, M1) per cell: the second differences at its left and right nodes; in the cells of the
    mask `quadratic`, their mean at both ends (the quadratic with the cell's mean curvature)."""
    m = _node_curvature(p)
    m0, m1 = m[..., :-1], m[..., 1:]
    if quadratic is None:
        return m0, m1
    mean = 0.5 * (m0 + m1)
    return jnp.where(quadratic, mean, m0), jnp.where(quadratic, mean, m1)


def _crossing_cells(p):
    """The cells whose two node values differ in sign (`p > 0` at one node only)."""
    return (p[..., :-1] > 0) ^ (p[..., 1:] > 0)


def _coefficients(a, b, m0, m1):
    """p(u) = c0 + c1·u + c2·u² + c3·u³ on u ∈ [0, 1]: through a and b, with p''(u) running
    linearly from M0 to M1 (the cubic spline segment with the nodes' second differences as its
    curvatures)."""
    return a, (b - a) - (2.0 * m0 + m1) / 6.0, 0.5 * m0, (m1 - m0) / 6.0


NEWTON_POLISH = 4
"""Newton steps on the cubic from the quadratic's root. That start is a small fraction of a cell
from the cubic's root (its error in θ falls as h²) and Newton converges quadratically from there:
the third step moves u by ≤ 2e-10 on the production films, the fourth leaves round-off."""


def _quadratic_start(a, b, m0, m1, mixed):
    """The root in [0, 1] of the quadratic with the cell's mean curvature s = (M0 + M1)/4,
    s·u² + B·u + a = 0 with B = b − a − s (0 where the cell has no crossing).

    In the cancellation-free form its roots are r1 = −2a/(B + sign(B)·√(B² − 4sa)) (a/(a − b)
    when s = 0) and r2 = a/(s·r1); a sign change puts exactly one in (0, 1), and r1, the smaller in
    magnitude, is it unless a peak or dip about a cell wide puts r1 below 0: the root nearer the
    cell is taken (r1 on a tie, as when a node is exactly 0 and both lie in [0, 1])."""
    s = 0.25 * (m0 + m1)
    big_b = b - a - s
    sgn = jnp.where(big_b >= 0, 1.0, -1.0)
    disc = jnp.maximum(big_b * big_b - 4.0 * s * a, 0.0)
    root = jnp.sqrt(jnp.where(mixed, disc, 1.0))
    den = jnp.where(mixed, big_b + sgn * root, 1.0)
    r1 = -2.0 * a / den
    curved = s != 0
    r2 = jnp.where(curved, -den / (2.0 * jnp.where(curved, s, 1.0)), r1)
    outside = lambda r: jnp.maximum(jnp.maximum(-r, r - 1.0), 0.0)  # round-off puts a root
    u = jnp.where(outside(r1) <= outside(r2), r1, r2)  # at a node a few ulps out of the cell
    return jnp.clip(jnp.where(mixed, u, 0.0), 0.0, 1.0)


@functools.partial(jax.custom_jvp, nondiff_argnums=(5,))
def _root(c0, c1, c2, c3, u, steps):
    """The root of c0 + c1·u + c2·u² + c3·u³ by `steps` Newton steps from `u` (kept in [0, 1])."""
    for _ in range(steps):
        f = c0 + u * (c1 + u * (c2 + u * c3))
        df = c1 + u * (2.0 * c2 + 3.0 * u * c3)
        ok = jnp.abs(df) > 0
        u = jnp.clip(u - jnp.where(ok, f / jnp.where(ok, df, 1.0), 0.0), 0.0, 1.0)
    return u


@_root.defjvp
def _root_jvp(steps, primals, tangents):
    """The implicit function theorem at the converged root, du = −(Σ dc_k·u^k)/p'(u): no tangent
    goes through the start or the Newton steps. The rule is plain JAX in u and the coefficients,
    so differentiating it again gives the root's higher derivatives exactly (each order a few
    flops per cell, where autodiff through the steps compounded them)."""
    c0, c1, c2, c3, _ = primals
    dc0, dc1, dc2, dc3, _ = tangents
    u = _root(*primals, steps)
    df = c1 + u * (2.0 * c2 + 3.0 * u * c3)
    ok = jnp.abs(df) > 0
    num = dc0 + u * (dc1 + u * (dc2 + u * dc3))
    return u, jnp.where(ok, -num / jnp.where(ok, df, 1.0), 0.0)


def _cells(p, double_roots):
    """Per cell of the reconstruction: the node values (a, b), the curvatures (M0, M1) and the
    wetted part [u0, u1] of u ∈ [0, 1] (u0 = u1 = 0 where the cell is dry)."""
    a = p[..., :-1]
    b = p[..., 1:]
    pa = a > 0
    pb = b > 0
    both = pa & pb
    mixed = _crossing_cells(p)
    m0, m1 = _cell_curvatures(p, mixed if double_roots else None)
    # the start (no derivatives: `_root` differentiates the converged root), then Newton on the
    # cubic (with `double_roots` every crossing cell is the quadratic, whose root the start is)
    start = _quadratic_start(*jax.lax.stop_gradient((a, b, m0, m1)), mixed)
    c = _coefficients(a, b, m0, m1)
    u = _root(*c, start, 0 if double_roots else NEWTON_POLISH)
    ucross = jnp.where(mixed, u, 0.0)
    u0 = jnp.where(pb & ~pa, ucross, 0.0)
    u1 = jnp.where(pa & ~pb, ucross, 1.0)
    u1 = jnp.where(both | mixed, u1, 0.0)
    return a, b, m0, m1, u0, u1


def _moments(u0, u1, k_max):
    """∫_{u0}^{u1} u^k du, k = 0 … k_max."""
    return [(u1 ** (k + 1) - u0 ** (k + 1)) / (k + 1) for k in range(k_max + 1)]


def _weight_moments(w, m, dtheta):
    """W_i = Δθ·∫ u^i·w(u) du over the wetted part, i = 0 … 3, for the weight w interpolated
    linearly in each cell."""
    wa = w[..., :-1]
    dw = w[..., 1:] - wa
    dth = jnp.asarray(dtheta)[..., None]
    return [dth * (wa * m[i] + dw * m[i + 1]) for i in range(4)]


def _integral_and_moments(p, dtheta, weights, double_roots):
    """The integral (one array per weight) and, per weight, its moments W0 … W3, which the
    tangent rule reuses: the reconstruction × the linear weight integrated exactly over the wetted
    part of each cell."""
    a, b, m0, m1, u0, u1 = _cells(p, double_roots)
    c = _coefficients(a, b, m0, m1)
    m = _moments(u0, u1, 4)
    moments = [_weight_moments(w, m, dtheta) for w in weights]
    out = tuple(jnp.sum(sum(ci * Wi for ci, Wi in zip(c, W)), axis=-1) for W in moments)
    return out, moments


def _integral(p, dtheta, weights, double_roots=False):
    """The integral itself."""
    return _integral_and_moments(p, dtheta, weights, double_roots)[0]


@functools.partial(jax.custom_jvp, nondiff_argnums=(3,))
def _integral_p(p, dtheta, weights, double_roots):
    return _integral(p, dtheta, weights, double_roots)


@functools.partial(_integral_p.defjvp, symbolic_zeros=True)
def _integral_p_jvp(double_roots, primals, tangents):
    """The tangent in p as one weight per node, G, so that d∫ = Σ G·dp: a contraction per tangent
    (autodiff through the root formula materialised some forty cell-sized intermediates per
    tangent; under `jacfwd` over a batch of states that cost 13× the force). The reconstruction
    vanishes at the wetted part's moving ends, so d∫ = ∫_{u0}^{u1} dp(u)·w(u) du·Δθ exactly, with
    dp(u) linear in the node tangents (through da, db, dM₀, dM₁: `_coefficients`). The rule is
    plain JAX (G depends on p through u0, u1), so it is differentiated in turn for higher
    derivatives."""
    p, dtheta, weights = primals
    dp, ddtheta, dweights = tangents
    out, moments = _integral_and_moments(p, dtheta, weights, double_roots)
    quadratic = _crossing_cells(p) if double_roots else None
    curvature_t = jax.linear_transpose(lambda q: _cell_curvatures(q, quadratic), p)
    zero = jnp.zeros(p.shape[:-1] + (1,), p.dtype)

    def node_weight(W):
        # d∫ = Σ_i dc_i·W_i, with dc from `_coefficients`: da → W0 − W1, db → W1,
        # dM0 → −W1/3 + W2/2 − W3/6, dM1 → −W1/6 + W3/6
        W0, W1, W2, W3 = W
        ga, gb = W0 - W1, W1
        g0 = -W1 / 3.0 + 0.5 * W2 - W3 / 6.0
        g1 = (W3 - W1) / 6.0
        shape = jnp.broadcast_shapes(ga.shape, p[..., :-1].shape)
        ga, gb, g0, g1 = (jnp.broadcast_to(g, shape) for g in (ga, gb, g0, g1))
        (g_curv,) = curvature_t((g0, g1))
        return jnp.concatenate([ga, zero], -1) + jnp.concatenate([zero, gb], -1) + g_curv

    if isinstance(dp, SymbolicZero):
        tangent = [jnp.zeros(o.shape, o.dtype) for o in out]
    else:
        tangent = [jnp.sum(node_weight(W) * dp, axis=-1) for W in moments]
    if not all(isinstance(t, SymbolicZero) for t in (ddtheta, *dweights)):
        # a grid or weight that depends on the differentiated inputs: its part by autodiff of the
        # formula (the production film has constant tables, so this is not traced there)
        inst = lambda t, x: jnp.zeros_like(x) if isinstance(t, SymbolicZero) else t
        _, extra = jax.jvp(
            lambda dt, ws: _integral(p, dt, ws, double_roots),
            (dtheta, weights),
            (inst(ddtheta, dtheta), tuple(inst(t, x) for t, x in zip(dweights, weights))),
        )
        tangent = [t + e for t, e in zip(tangent, extra)]
    return out, tuple(tangent)


def positive_part_integral(p, dtheta, weights, *, double_roots=False):
    """∫ p⁺(θ) w(θ) dθ along the last axis, on a uniform grid (see the module docstring).

    **Arguments:**
    - `p`: node pressures, shape `(..., n + 1)` with n ≥ 2, along θ.
    - `dtheta`: the uniform θ step [rad], broadcastable to `p[..., 0]`.
    - `weights`: node values of each weight, each broadcastable to `p`.
    - `double_roots`: the field is ≥ 0 and meets its zeros tangentially (the Swift–Stieber
      rupture, p = ∂p/∂θ = 0), where Newton on the cubic would converge only linearly: the cells
      with a crossing then use the quadratic with the cell's mean curvature, whose root is closed
      form.

    **Returns:** a tuple, one array of shape `p.shape[:-1]` per weight.
    """
    p = jnp.asarray(p)
    dtheta = jnp.asarray(dtheta, p.dtype)
    weights = tuple(jnp.asarray(w, p.dtype) for w in weights)
    return _integral_p(p, dtheta, weights, bool(double_roots))
