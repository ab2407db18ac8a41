"""Finite-difference Reynolds solve for an aligned journal (Eqs. 9–12), per pad.

Dimensionless form, with p = μ(R/c_b)²·p̂ (p̂ in 1/s: scaled without Ω, so Ω = 0 is valid):

    ∂θ(H³ ∂θ p̂) + k² H³ ∂²p̂/∂x̄² = (6Ω e_x − 12 ė_y) sin θ − (6Ω e_y + 12 ė_x) cos θ,

with k = 2R/L, x̄ = 2z/L ∈ [−1, 1], H = h/c_b and the e's measured from the pad's centre of
curvature. p̂ = 0 on the pad edges and at both axial ends. Second-order central differences; H³ is
taken at the half nodes in θ (conservative form).

**The separable solve (production).** For an aligned journal H depends on θ only, so the axial
operator is k²H³(θ)·D_xx, and the sine transform (DST-I) diagonalises D_xx exactly. The 2-D problem
splits into independent tridiagonal solves in θ, one per axial mode (cyclic for the ungrooved 360°
film). The right-hand side is uniform in x̄, so only odd modes carry it; even modes are exactly
zero and are not solved. This is exact for the discretisation, not an approximation.

**The reference solve.** The same 2-D operator assembled densely and solved by lineax LU. It is used
by the tests and benchmarks, and is the route for non-separable extensions.
"""

from __future__ import annotations

import functools

import jax.numpy as jnp
import numpy as np

from ._tridiagonal import (
    cyclic_tridiagonal_solve,
    library_cyclic_tridiagonal_solve,
    library_tridiagonal_solve,
    tridiagonal_solve,
)


@functools.cache
def axial_modes(n_axial: int):
    """DST-I data for the Dirichlet second difference on `n_axial` intervals of x̄ ∈ [−1, 1].

    **Returns:** `(S, lam, c)`: `S[k, i] = sin(π k i / N)` for odd k and interior nodes i; `lam[k]` the
    eigenvalue of D_xx; `c[k]` the coefficient of the uniform vector (1, …, 1) in that basis.
    """
    n = n_axial
    dx = 2.0 / n
    i = np.arange(1, n)
    k = np.arange(1, n, 2)
    S = np.sin(np.pi * np.outer(k, i) / n)
    lam = -(4.0 / dx**2) * np.sin(np.pi * k / (2 * n)) ** 2
    c = (2.0 / n) * S.sum(axis=1)
    return S, lam, c


@functools.cache
def axial_second_difference(n_axial: int):
    """Dense D_xx on the interior nodes (Dirichlet ends), for the reference path."""
    n = n_axial
    dx = 2.0 / n
    m = n - 1
    D = (
        np.diag(-2.0 * np.ones(m)) + np.diag(np.ones(m - 1), 1) + np.diag(np.ones(m - 1), -1)
    ) / dx**2
    return D


_KERNELS = {
    "thomas": (tridiagonal_solve, cyclic_tridiagonal_solve),
    "library": (library_tridiagonal_solve, library_cyclic_tridiagonal_solve),
}


def _theta_coefficients(h3_half, dtheta, periodic):
    """Sub-, super- and main-diagonal contributions of ∂θ(H³ ∂θ ·) on the unknown nodes."""
    if periodic:
        left = jnp.roll(h3_half, 1)  # H³ at j − ½, wrapping
        right = h3_half  # H³ at j + ½
    else:
        left = h3_half[:-1]
        right = h3_half[1:]
    inv = 1.0 / dtheta**2
    return left * inv, right * inv, -(left + right) * inv


def unknown_nodes(h3_node, rhs, periodic):
    """H³ and the right-hand side on the unknown θ nodes: all of them on the periodic film, the
    interior ones between Dirichlet pad edges."""
    return (h3_node, rhs) if periodic else (h3_node[1:-1], rhs[1:-1])


def with_edges(p, periodic):
    """A field on the unknown θ nodes `(lines, unknowns)` extended to every node: the periodic
    film closes the circle by repeating its first column, an open pad gets p = 0 at both edges."""
    if periodic:
        return jnp.concatenate([p, p[:, :1]], axis=1)
    zero = jnp.zeros((p.shape[0], 1), p.dtype)
    return jnp.concatenate([zero, p, zero], axis=1)


def solve_separable(
    h3_node, h3_half, rhs, dtheta, k2, n_axial, *, periodic, half=False, kernel="thomas"
):
    """Pressure p̂ on the pad grid by the separable solve.

    **Arguments:**
    - `h3_node`: H³ at the θ nodes, shape `(n_theta + 1,)` (periodic: `(n_theta,)`).
    - `h3_half`: H³ at the half nodes, shape `(n_theta,)`.
    - `rhs`: the right-hand side at the θ nodes, same shape as `h3_node`.
    - `dtheta`: the θ step [rad]; `k2` = (2R/L)²; `n_axial`: axial intervals.
    - `periodic`: the ungrooved 360° film (cyclic in θ).
    - `half`: return only the axial lines i = 1 … ⌊N/2⌋ (the field is symmetric about x̄ = 0).
    - `kernel`: `"thomas"` (production: the pure-JAX solves of `_tridiagonal.py`) or `"library"`
      (`jax.lax.linalg.tridiagonal_solve`, the reference for tests and benchmarks).

    **Returns:** p̂ of shape `(n_axial − 1, n_theta + 1)` on interior axial lines (`half`:
    `(⌊N/2⌋, n_theta + 1)`), zero on pad edges (periodic: the last column repeats the first,
    closing the circle).
    """
    S, lam, c = axial_modes(n_axial)
    S = jnp.asarray(S, h3_node.dtype)
    lam = jnp.asarray(lam, h3_node.dtype)
    c = jnp.asarray(c, h3_node.dtype)
    sub, sup, diag = _theta_coefficients(h3_half, dtheta, periodic)
    h3u, r = unknown_nodes(h3_node, rhs, periodic)
    # One system per odd axial mode: the off-diagonals are the same for all of them.
    d = diag[None, :] + k2 * lam[:, None] * h3u[None, :]
    b = c[:, None] * r[None, :]
    if kernel not in _KERNELS:
        raise ValueError(f"kernel = {kernel!r} is invalid: must be one of {sorted(_KERNELS)}")
    open_solve, cyclic_solve = _KERNELS[kernel]
    modes = (cyclic_solve if periodic else open_solve)(sub[None, :], d, sup[None, :], b)
    if half:
        S = S[:, : n_axial // 2]
    return with_edges(S.T @ modes, periodic)  # (lines, unknowns) → (lines, nodes)


def solve_reference(h3_node, h3_half, rhs, dtheta, k2, n_axial, *, periodic, half=False):
    """The same discrete problem as `solve_separable`, assembled as one dense 2-D operator and solved
    with lineax (LU). Same arguments and return."""
    import lineax as lx  # the reference only: the films themselves never need lineax

    sub, sup, diag = _theta_coefficients(h3_half, dtheta, periodic)
    h3u, r = unknown_nodes(h3_node, rhs, periodic)
    m = h3u.shape[0]
    T = jnp.diag(diag) + jnp.diag(sup[:-1], 1) + jnp.diag(sub[1:], -1)
    if periodic:
        T = T.at[0, m - 1].set(sub[0]).at[m - 1, 0].set(sup[-1])
    D = jnp.asarray(axial_second_difference(n_axial), h3_node.dtype)
    nx = D.shape[0]
    A = jnp.kron(jnp.eye(nx, dtype=T.dtype), T) + k2 * jnp.kron(D, jnp.diag(h3u))
    b = jnp.tile(r, nx)
    sol = lx.linear_solve(lx.MatrixLinearOperator(A), b, lx.LU()).value
    p = sol.reshape(nx, m)
    if half:
        p = p[: n_axial // 2]
    return with_edges(p, periodic)


def solve_circumferential(h3_half, rhs, dtheta, *, periodic=False):
    """The 1-D (long-bearing, k = 0) operator ∂θ(H³ ∂θ p̂) = rhs, Dirichlet at the pad edges.

    Used for the long-bearing limit. **Returns** p̂ at the nodes, shape `(n_theta + 1,)`.
    """
    if periodic:
        raise ValueError(
            "periodic=True: the 1-D periodic problem is singular (p̂ is fixed only up to a constant)"
        )
    sub, sup, diag = _theta_coefficients(h3_half, dtheta, False)
    p = tridiagonal_solve(sub, diag, sup, rhs[1:-1])
    zero = jnp.zeros((1,), p.dtype)
    return jnp.concatenate([zero, p, zero])
