"""The Reynolds (Swift–Stieber) film-rupture condition as a linear complementarity problem.

The discrete problem on a pad is

    p̂ ≥ 0,   w = b − A p̂ ≥ 0,   p̂ · w = 0,

with A p̂ = b the full-Sommerfeld system that `_reynolds.solve_separable` solves (same grid, same
right-hand side). Where the film is full the Reynolds equation holds (w = 0); where it has
ruptured p̂ = 0 and the film would pull a negative pressure (w > 0). −A is an M-matrix, so the
problem has exactly one solution, and in the grid limit it satisfies ∂p/∂n = 0 on the rupture
boundary: Swift and Stieber's condition, the one behind the Raimondi–Boyd charts.

**The method** is Howard's policy iteration, a semi-smooth Newton method on min(p̂, w) = 0:
1. start from the nodes where the full-Sommerfeld pressure (the separable solve) is negative;
2. solve the full-film rows of A p̂ = b with p̂ = 0 on the ruptured set;
3. move each node to the set that min(p̂, w) picks, and repeat until the set is unchanged.
For an M-matrix every step is monotone and the loop ends in finitely many steps (5–8 on the
bearings of the test suite).

**The linear solves** exploit the film's symmetry about the mid-plane (the axial lines 1 … ⌊N/2⌋)
and its structure: ordered by θ node, the masked operator is block-tridiagonal with ⌊N/2⌋ × ⌊N/2⌋
diagonal blocks and diagonal off-diagonal blocks. It is solved by block Thomas elimination (a
`lax.scan` over θ), with the two corner blocks of the ungrooved 360° film by the Woodbury
identity. A dense LU of the same system (lineax) is far slower on a CPU (benchmarks/README.md)
and is kept as the reference the tests compare against.

**Derivatives** are those of the last solve on the converged set (the implicit function theorem at
a fixed active set), by `jax.lax.custom_linear_solve`, so tangents reuse the elimination. They are
exact for the discrete solution wherever no node changes set, and piecewise smooth: a derivative
of any order jumps where a node crosses the rupture boundary, by an amount that shrinks with the
grid.
"""

from __future__ import annotations

import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ._reynolds import _theta_coefficients, unknown_nodes, with_edges


@functools.cache
def half_axial_second_difference(n_axial: int):
    """D_xx on the axial lines i = 1 … ⌊N/2⌋ of a field symmetric about x̄ = 0 (p_i = p_{N−i}),
    Dirichlet at the ends: the mirrored neighbour of the last line folds back onto the half."""
    n = n_axial
    m = n // 2
    D = np.zeros((m, m))
    for r in range(m):
        i = r + 1
        D[r, r] -= 2.0
        if i - 1 >= 1:
            D[r, r - 1] += 1.0
        j = i + 1 if i + 1 <= m else n - (i + 1)  # the neighbour i + 1, mirrored into the half
        if 1 <= j <= m:
            D[r, j - 1] += 1.0
    return D / (2.0 / n) ** 2


class _Blocks(eqx.Module):
    """The masked operator in block form, θ node j = 0 … m − 1 on the leading axis:
    `diag` (m, n, n) the diagonal blocks, `lower`/`upper` (m, n) the diagonals of the blocks
    (j, j − 1) and (j, j + 1), and for the periodic film the diagonals `corner_top` of block
    (0, m − 1) and `corner_bottom` of block (m − 1, 0) (None when open)."""

    diag: jax.Array
    lower: jax.Array
    upper: jax.Array
    corner_top: jax.Array | None
    corner_bottom: jax.Array | None

    def matvec(self, x):
        y = jnp.einsum("jab,jb->ja", self.diag, x)
        y = y.at[1:].add(self.lower[1:] * x[:-1]).at[:-1].add(self.upper[:-1] * x[1:])
        if self.corner_top is not None:
            y = y.at[0].add(self.corner_top * x[-1]).at[-1].add(self.corner_bottom * x[0])
        return y

    def transpose(self):
        lower = jnp.concatenate([jnp.zeros_like(self.upper[:1]), self.upper[:-1]])
        upper = jnp.concatenate([self.lower[1:], jnp.zeros_like(self.lower[:1])])
        return _Blocks(
            jnp.swapaxes(self.diag, 1, 2), lower, upper, self.corner_bottom, self.corner_top
        )


def _thomas_factor(blocks):
    """Block Thomas forward elimination of the open part: inverse pivots W_j⁻¹ and C_j = W_j⁻¹ U_j."""
    n = blocks.diag.shape[1]

    def step(c_prev, row):
        d, lo, up = row
        w = d - lo[:, None] * c_prev
        w_inv = jnp.linalg.inv(w)
        c = w_inv * up[None, :]
        return c, (w_inv, c)

    lower = blocks.lower.at[0].set(0.0)
    upper = blocks.upper.at[-1].set(0.0)
    init = jnp.zeros((n, n), blocks.diag.dtype)
    _, (w_inv, c) = jax.lax.scan(step, init, (blocks.diag, lower, upper))
    return w_inv, c, lower


def _thomas_apply(factors, r):
    """Solve the open part for right-hand sides `r` of shape (m, n) or (m, n, k)."""
    w_inv, c, lower = factors
    vec = r.ndim == 2
    if vec:
        r = r[..., None]

    def fwd(y_prev, row):
        wi, lo, ri = row
        y = wi @ (ri - lo[:, None] * y_prev)
        return y, y

    _, y = jax.lax.scan(fwd, jnp.zeros_like(r[0]), (w_inv, lower, r))

    def back(x_next, row):
        yi, ci = row
        x = yi - ci @ x_next
        return x, x

    _, x = jax.lax.scan(back, jnp.zeros_like(r[0]), (y, c), reverse=True)
    return x[..., 0] if vec else x


def _factor(blocks):
    """Factors of the full masked operator: the open part, and for the periodic film the Woodbury
    data of the two corner blocks, A = A′ + U Vᵀ with U = [E₀ diag(top), E_{m−1} diag(bottom)] and
    V = [E_{m−1}, E₀]."""
    open_part = _thomas_factor(blocks)
    if blocks.corner_top is None:
        return open_part, None
    m, n = blocks.lower.shape
    u = jnp.zeros((m, n, 2 * n), blocks.diag.dtype)
    u = u.at[0, :, :n].set(jnp.diag(blocks.corner_top))
    u = u.at[-1, :, n:].set(jnp.diag(blocks.corner_bottom))
    z = _thomas_apply(open_part, u)  # A′⁻¹ U
    vz = jnp.concatenate([z[-1], z[0]], axis=0)  # Vᵀ A′⁻¹ U
    cap = jnp.eye(2 * n, dtype=vz.dtype) + vz
    return open_part, (z, jnp.linalg.inv(cap))


def _apply(factors, r):
    open_part, woodbury = factors
    x = _thomas_apply(open_part, r)
    if woodbury is None:
        return x
    z, cap_inv = woodbury
    vx = jnp.concatenate([x[-1], x[0]], axis=0)
    return x - jnp.einsum("jak,k->ja", z, cap_inv @ vx)


def _masked_blocks(h3u, sub, sup, diag, k2, d_half, cavitated, periodic):
    """The operator with the ruptured rows replaced by identity rows, in block form."""
    m = h3u.shape[0]
    n = d_half.shape[0]
    full = ~cavitated  # (m, n)
    eye = jnp.eye(n, dtype=h3u.dtype)
    blocks = diag[:, None, None] * eye + k2 * h3u[:, None, None] * d_half[None]
    blocks = jnp.where(cavitated[:, :, None], eye[None], blocks)
    lower = jnp.where(full, sub[:, None], 0.0)
    upper = jnp.where(full, sup[:, None], 0.0)
    if periodic:
        return _Blocks(blocks, lower, upper, lower[0], upper[m - 1])
    return _Blocks(blocks, lower, upper, None, None)


def _block_solve(blocks, b):
    """x = A⁻¹ b for the masked block operator; derivatives by `custom_linear_solve`, whose
    tangents and cotangents reuse the elimination (and transpose it for reverse mode)."""
    factors = _factor(jax.lax.stop_gradient(blocks))

    def solve(_, r):
        return _apply(factors, r)

    def transpose_solve(_, r):
        return _apply(_factor(jax.lax.stop_gradient(blocks).transpose()), r)

    return jax.lax.custom_linear_solve(blocks.matvec, b, solve, transpose_solve=transpose_solve)


def _dense(blocks):
    """The block operator as one dense matrix (θ-major ordering), for the reference kernel."""
    m, n = blocks.lower.shape
    a = jnp.zeros((m, n, m, n), blocks.diag.dtype)
    j = jnp.arange(m)
    a = a.at[j, :, j, :].set(blocks.diag)
    eye = jnp.eye(n, dtype=a.dtype)
    a = a.at[j[1:], :, j[:-1], :].add(blocks.lower[1:, :, None] * eye)
    a = a.at[j[:-1], :, j[1:], :].add(blocks.upper[:-1, :, None] * eye)
    if blocks.corner_top is not None:
        a = a.at[0, :, m - 1, :].add(blocks.corner_top[:, None] * eye)
        a = a.at[m - 1, :, 0, :].add(blocks.corner_bottom[:, None] * eye)
    return a.reshape(m * n, m * n)


def _dense_solve(blocks, b):
    import lineax as lx  # the reference kernel only (the films never need lineax)

    m, n = blocks.lower.shape
    op = lx.MatrixLinearOperator(_dense(blocks))
    return lx.linear_solve(op, b.reshape(-1), lx.LU()).value.reshape(m, n)


_KERNELS = {"block": _block_solve, "dense": _dense_solve}


def solve_swift_stieber(
    h3_node, h3_half, rhs, dtheta, k2, n_axial, *, periodic, guess, half=False, kernel="block"
):
    """Pressure p̂ on the pad grid with the Reynolds (Swift–Stieber) condition (module docstring).

    **Arguments:** as `_reynolds.solve_separable`, and
    - `guess`: the full-Sommerfeld p̂ on the half field (`solve_separable(..., half=True)`), whose
      negative nodes start the iteration;
    - `kernel`: `"block"` (production) or `"dense"` (lineax LU of the same systems, the reference).

    **Returns:** p̂ ≥ 0 of shape `(n_axial − 1, n_theta + 1)` (`half`: `(⌊N/2⌋, n_theta + 1)`).
    """
    if kernel not in _KERNELS:
        raise ValueError(f"kernel = {kernel!r} is invalid: must be one of {sorted(_KERNELS)}")
    solve = _KERNELS[kernel]
    sub, sup, diag = _theta_coefficients(h3_half, dtheta, periodic)
    h3u, r = unknown_nodes(h3_node, rhs, periodic)
    m = h3u.shape[0]
    d_half = jnp.asarray(half_axial_second_difference(n_axial), h3u.dtype)
    nx = d_half.shape[0]
    b = jnp.broadcast_to(r[:, None], (m, nx))  # θ-major: b[j, i]

    def masked(cav, stop):
        args = (h3u, sub, sup, diag)
        if stop:
            args = jax.lax.stop_gradient(args)
        return _masked_blocks(*args, k2, d_half, cav, periodic)

    b0 = jax.lax.stop_gradient(b)
    full_film = masked(jnp.zeros((m, nx), bool), True)  # A itself, for w = b − A p
    g = jax.lax.stop_gradient(guess)
    g = (g if periodic else g[:, 1:-1])[:, :m].T  # (m, nx)

    def cond(state):
        _, changed, k = state
        return changed & (k < m * nx)

    def body(state):
        cav, _, k = state
        blocks = masked(cav, True)
        bm = jnp.where(cav, 0.0, b0)
        p = solve(blocks, bm)
        # w = b − A p on the ruptured nodes (the full-film rows have w = 0 by construction).
        w = jnp.where(cav, b0 - full_film.matvec(p), 0.0)
        new = p <= w
        return new, jnp.any(new != cav), k + 1

    cav, _, _ = jax.lax.while_loop(cond, body, (g < 0.0, jnp.asarray(True), 0))
    cav = jax.lax.stop_gradient(cav)
    p = solve(masked(cav, False), jnp.where(cav, 0.0, b))
    # Exact zeros on the ruptured nodes (the solve leaves round-off there, which the force
    # integral's positive-part test would see as film).
    p = jnp.where(cav, 0.0, p).T  # (nx, m); > 0 on the full film
    if not half:
        p = jnp.concatenate([p, p[: (n_axial - 1) - nx][::-1]], axis=0)
    return with_edges(p, periodic)
