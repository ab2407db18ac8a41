"""Batched tridiagonal solves in pure JAX: the Thomas algorithm and its cyclic variant.

Every Reynolds film reduces to many small tridiagonal systems in θ (one per axial mode and pad,
and one per state under `vmap`). They are solved here by the Thomas algorithm, written with
`jax.lax.scan` over the system index, with all the systems of a call advanced together: the scan
carries one row of every system, so the batch is the contiguous inner axis of each step.

- **No library kernel.** Nothing here calls LAPACK, so the solve has no thread pool of its own and
  composes with XLA's intra-op pool and with sharding over host devices like any other
  elementwise code. `jax.lax.linalg.tridiagonal_solve` remains the reference in the tests.
- **Tangents reuse the elimination.** The solve is a `jax.custom_jvp`: for A p = b,
  dp = A⁻¹(db − dA·p), and A⁻¹ is applied to the tangent right-hand side with the pivots and
  multipliers already computed for p. Under `jax.jacfwd` the tangents are batched and the
  factorisation, which depends on A only, is computed once for all of them. The rule is itself
  plain JAX, so derivatives of any order exist (the Hopf coefficients need the third).
- **The cyclic system** (the ungrooved 360° film) is solved by Sherman–Morrison: A = A′ + u vᵀ with
  A′ tridiagonal, so A⁻¹b = x − (vᵀx / (1 + vᵀz)) z with x = A′⁻¹b and z = A′⁻¹u, both from one
  factorisation of A′ (Numerical Recipes §2.7, "cyclic tridiagonal systems").

No pivoting: the systems are diagonally dominant (the Reynolds operator with Dirichlet ends, or
with a negative axial eigenvalue in the periodic case), for which the Thomas algorithm is stable.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np


def _check_shapes(dl, d, du, b, *, cyclic, axis=-1):
    shapes = {"dl": jnp.shape(dl), "d": jnp.shape(d), "du": jnp.shape(du), "b": jnp.shape(b)}
    nd = max(len(s) for s in shapes.values())
    if any(len(s) == 0 for s in shapes.values()):
        raise ValueError(f"tridiagonal solve: every argument needs an axis of m rows, got {shapes}")
    if not -nd <= axis < nd:
        raise ValueError(f"tridiagonal solve: axis = {axis} is out of range for {nd}-d arrays")
    padded = [(1,) * (nd - len(s)) + s for s in shapes.values()]
    ms = {s[axis] for s in padded}
    if len(ms) != 1:
        raise ValueError(f"tridiagonal solve: the row axes ({axis}) differ in length: {shapes}")
    (m,) = ms
    if cyclic and m < 3:
        raise ValueError(f"cyclic tridiagonal solve: need m >= 3 unknowns, got m = {m}")
    try:
        np.broadcast_shapes(*shapes.values())
    except ValueError as e:
        raise ValueError(f"tridiagonal solve: shapes do not broadcast: {shapes}") from e


# ------------------------------------------------------------------ the elimination, axis 0 = row
# All arrays have the rows on axis 0 and the same number of axes; the other axes broadcast.


def _factor_forward(dl, d, du, rhss):
    """Forward sweep. `dl[0]` and `du[m − 1]` must be zero; `rhss` is a tuple of right-hand sides.

    **Returns:** `(c, inv, ys)`: the multipliers c_i = du_i / w_i, the inverse pivots 1 / w_i with
    w_i = d_i − dl_i c_{i−1}, and the forward-substituted right-hand sides.
    """

    def step(carry, row):
        c_prev, ys_prev = carry
        lo, di, up, rs = row
        inv = 1.0 / (di - lo * c_prev)
        c = up * inv
        ys = tuple((r - lo * y) * inv for r, y in zip(rs, ys_prev, strict=True))
        return (c, ys), (c, inv, ys)

    coeff = np.broadcast_shapes(dl.shape, d.shape, du.shape)
    init = (
        jnp.zeros(coeff[1:], d.dtype),
        tuple(jnp.zeros(np.broadcast_shapes(coeff, r.shape)[1:], d.dtype) for r in rhss),
    )
    # No `unroll`: unrolled bodies are slower on large batches (benchmarks/README.md).
    _, (c, inv, ys) = jax.lax.scan(step, init, (dl, d, du, rhss))
    return c, inv, ys


def _forward(dl, inv, rhs):
    """Forward substitution with the pivots of `_factor_forward`."""

    def step(y_prev, row):
        lo, iv, r = row
        y = (r - lo * y_prev) * iv
        return y, y

    shape = np.broadcast_shapes(dl.shape, inv.shape, rhs.shape)[1:]
    _, y = jax.lax.scan(step, jnp.zeros(shape, inv.dtype), (dl, inv, rhs))
    return y


def _back(c, y):
    """Back substitution x_i = y_i − c_i x_{i+1} (c_{m−1} = 0)."""

    def step(x_next, row):
        ci, yi = row
        x = yi - ci * x_next
        return x, x

    shape = np.broadcast_shapes(c.shape, y.shape)[1:]
    _, x = jax.lax.scan(step, jnp.zeros(shape, y.dtype), (c, y), reverse=True)
    return x


# ------------------------------------------------------------- factorisations and their solves


def _open(dl, du):
    """Zero the unused corners of an open (non-cyclic) system: dl[0], du[m − 1]. Static masks,
    not scatters, so that they fuse with whatever built the diagonals."""
    m = max(dl.shape[0], du.shape[0])
    row = np.arange(m).reshape((m,) + (1,) * (dl.ndim - 1))
    return jnp.where(row == 0, 0.0, dl), jnp.where(row == m - 1, 0.0, du)


def _cyclic_parts(dl, d, du):
    """A = A′ + u vᵀ for the cyclic system (dl[0] = A[0, m−1], du[m − 1] = A[m−1, 0]). With
    γ = −d₀: u = (γ, 0, …, 0, du_{m−1}), v = (1, 0, …, 0, dl₀/γ), and A′ is A without its corners
    and with d₀ − γ, d_{m−1} − dl₀ du_{m−1}/γ on the diagonal. γ = −d₀ keeps A′ as diagonally
    dominant as A.

    **Returns:** `(dl′, d′, du′, u, ratio)`, with `ratio` = dl₀/γ, the last entry of v."""
    dl, d, du = jnp.broadcast_arrays(dl, d, du)
    gamma = -d[0]
    ratio = dl[0] / gamma
    alpha = du[-1]
    dd = d.at[0].add(-gamma).at[-1].add(-alpha * ratio)
    dl0, du0 = _open(dl, du)
    u = jnp.zeros_like(d).at[0].set(gamma).at[-1].set(alpha)
    return dl0, dd, du0, u, ratio


def _sherman_morrison(x, z, ratio):
    """A⁻¹b = x − (vᵀx / (1 + vᵀz)) z, with x = A′⁻¹b, z = A′⁻¹u, v = (1, 0, …, 0, ratio)."""
    num = x[0] + ratio * x[-1]
    den = 1.0 + z[0] + ratio * z[-1]
    return x - (num / den)[None] * z


def _primal(dl, d, du, b, cyclic):
    """A⁻¹b and the factorisation that gave it, `(x, factors)`."""
    if not cyclic:
        dl0, du0 = _open(dl, du)
        c, inv, (y,) = _factor_forward(dl0, d, du0, (b,))
        return _back(c, y), (dl0, c, inv, None, None)
    dl0, dd, du0, u, ratio = _cyclic_parts(dl, d, du)
    # b and u share one sweep.
    c, inv, (yb, yu) = _factor_forward(dl0, dd, du0, (b, u))
    x, z = _back(c, yb), _back(c, yu)
    return _sherman_morrison(x, z, ratio), (dl0, c, inv, z, ratio)


def _apply(factors, r):
    """A⁻¹r with the factorisation from `_primal`."""
    dl0, c, inv, z, ratio = factors
    x = _back(c, _forward(dl0, inv, r))
    if z is None:
        return x
    return _sherman_morrison(x, z, ratio)


def _matvec(dl, d, du, p, cyclic):
    """A·p; the corners dl[0], du[m − 1] count only when `cyclic`."""
    if not cyclic:
        dl, du = _open(dl, du)
    return dl * jnp.roll(p, 1, axis=0) + d * p + du * jnp.roll(p, -1, axis=0)


@functools.partial(jax.custom_jvp, nondiff_argnums=(4,))
def _solve_rows(dl, d, du, b, cyclic):
    """A⁻¹b, rows on axis 0."""
    return _primal(dl, d, du, b, cyclic)[0]


@_solve_rows.defjvp
def _solve_rows_jvp(cyclic, primals, tangents):
    dl, d, du, b = primals
    tdl, td, tdu, tb = tangents
    p, factors = _primal(dl, d, du, b, cyclic)
    # dp = A⁻¹(db − dA·p), with the factorisation of A already at hand. Plain JAX, so that this
    # rule is differentiated in turn for second and third derivatives.
    r = tb - _matvec(tdl, td, tdu, p, cyclic)
    return p, _apply(factors, r)


def _solve(dl, d, du, b, cyclic, axis):
    _check_shapes(dl, d, du, b, cyclic=cyclic, axis=axis)
    dtype = jnp.result_type(dl, d, du, b)
    if not jnp.issubdtype(dtype, jnp.inexact):
        dtype = jnp.result_type(float)
    args = [jnp.asarray(a, dtype) for a in (dl, d, du, b)]
    nd = max(a.ndim for a in args)
    shape = np.broadcast_shapes(*(a.shape for a in args))
    # Rows first, each argument at its own (broadcastable) size: coefficients shared by many
    # systems are not copied out, nor transposed at full size.
    rows = [jnp.moveaxis(a.reshape((1,) * (nd - a.ndim) + a.shape), axis, 0) for a in args]
    x = jnp.moveaxis(_solve_rows(*rows, cyclic), 0, axis)
    return jnp.broadcast_to(x, shape)


def tridiagonal_solve(dl, d, du, b, *, axis=-1):
    """Solve A x = b for a batch of tridiagonal systems (the Thomas algorithm).

    **Arguments:** each of shape `(..., m)`, broadcast against each other.
    - `dl`: the sub-diagonal, `dl[..., i]` = A[i, i − 1]; `dl[..., 0]` is ignored.
    - `d`: the diagonal, `d[..., i]` = A[i, i].
    - `du`: the super-diagonal, `du[..., i]` = A[i, i + 1]; `du[..., m − 1]` is ignored.
    - `b`: the right-hand side (one per system; stack systems in the batch axes for more).
    - `axis`: the axis of the m rows (the shapes above are for the default, the last). `axis=0`
      is the kernel's own layout, with the systems side by side in each row: arrays built in it
      are not transposed.

    **Returns:** x, of the broadcast shape of the arguments.

    **Raises:** `ValueError` if the row axes differ in length or the shapes do not broadcast.

    Unlike `jax.lax.linalg.tridiagonal_solve`, `b` has no trailing right-hand-side axis. No
    pivoting: meant for diagonally dominant systems. Differentiable to any order; tangents reuse
    the factorisation (see the module docstring).
    """
    return _solve(dl, d, du, b, False, axis)


def cyclic_tridiagonal_solve(dl, d, du, b, *, axis=-1):
    """Solve A x = b for a batch of cyclic (periodic) tridiagonal systems, by Sherman–Morrison.

    **Arguments:** each of shape `(..., m)` with m ≥ 3, broadcast against each other.
    - `dl`: the sub-diagonal, `dl[..., i]` = A[i, i − 1]; `dl[..., 0]` is the corner A[0, m − 1].
    - `d`: the diagonal.
    - `du`: the super-diagonal, `du[..., i]` = A[i, i + 1]; `du[..., m − 1]` is the corner
      A[m − 1, 0].
    - `b`: the right-hand side.
    - `axis`: the axis of the m rows, as for `tridiagonal_solve`.

    **Returns:** x, of the broadcast shape of the arguments.

    **Raises:** `ValueError` for m < 3, or if the shapes do not match as for `tridiagonal_solve`.
    """
    return _solve(dl, d, du, b, True, axis)


# ------------------------------------------------------------ the library path (test reference)


def library_tridiagonal_solve(dl, d, du, b):
    """`tridiagonal_solve` by `jax.lax.linalg.tridiagonal_solve` (jaxlib's batched LAPACK gtsv on
    the CPU): the reference in tests and benchmarks. Same arguments and return."""
    _check_shapes(dl, d, du, b, cyclic=False)
    dl, d, du, b = jnp.broadcast_arrays(dl, d, du, b)
    m = d.shape[-1]
    dl = jnp.where(np.arange(m) == 0, 0.0, dl)
    du = jnp.where(np.arange(m) == m - 1, 0.0, du)
    return jax.lax.linalg.tridiagonal_solve(dl, d, du, b[..., None])[..., 0]


def library_cyclic_tridiagonal_solve(dl, d, du, b):
    """`cyclic_tridiagonal_solve` by Sherman–Morrison around `jax.lax.linalg.tridiagonal_solve`,
    with b and u as two right-hand sides of one library call: the reference in tests and
    benchmarks. Same arguments and return."""
    _check_shapes(dl, d, du, b, cyclic=True)
    dl, d, du, b = jnp.broadcast_arrays(dl, d, du, b)
    beta = dl[..., 0]
    alpha = du[..., -1]
    gamma = -d[..., 0]
    dd = d.at[..., 0].add(-gamma)
    dd = dd.at[..., -1].add(-alpha * beta / gamma)
    dl0 = dl.at[..., 0].set(0.0)
    du0 = du.at[..., -1].set(0.0)
    u = jnp.zeros_like(b).at[..., 0].set(gamma).at[..., -1].set(alpha)
    rhs = jnp.stack([b, u], axis=-1)
    sol = jax.lax.linalg.tridiagonal_solve(dl0, dd, du0, rhs)
    x, z = sol[..., 0], sol[..., 1]
    num = x[..., 0] + beta * x[..., -1] / gamma
    den = 1.0 + z[..., 0] + beta * z[..., -1] / gamma
    return x - (num / den)[..., None] * z
