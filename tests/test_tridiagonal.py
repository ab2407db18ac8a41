"""The pure-JAX Thomas kernel equals jaxlib's tridiagonal solve (and dense algebra) to 1e-13,
in value and in derivatives up to third order, under jit, vmap, jvp, jacfwd and grad."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rotorjax.bearing._tridiagonal import (
    cyclic_tridiagonal_solve,
    library_cyclic_tridiagonal_solve,
    library_tridiagonal_solve,
    tridiagonal_solve,
)

RTOL = 1e-13
KERNELS = {
    "open": (tridiagonal_solve, library_tridiagonal_solve),
    "cyclic": (cyclic_tridiagonal_solve, library_cyclic_tridiagonal_solve),
}


def assert_close(a, b, rtol=RTOL):
    """Norm-wise relative difference ≤ rtol (entries of very different size in a Hessian or a
    third-derivative tensor are then judged against the whole)."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    err = np.linalg.norm(a - b) / np.linalg.norm(b)
    assert err <= rtol, f"relative difference {err:.2e} > {rtol:.0e}"


def systems(shape, seed=0):
    """Diagonally dominant systems of the Reynolds operator's sign pattern (negative diagonal,
    positive off-diagonals), with generic coefficients."""
    rng = np.random.default_rng(seed)
    dl = rng.uniform(0.5, 1.5, shape)
    du = rng.uniform(0.5, 1.5, shape)
    d = -(dl + du) - rng.uniform(0.1, 1.0, shape)
    b = rng.standard_normal(shape)
    return tuple(jnp.asarray(a) for a in (dl, d, du, b))


def dense(dl, d, du, cyclic):
    """The matrix of one system."""
    m = d.shape[-1]
    A = np.diag(d) + np.diag(du[:-1], 1) + np.diag(dl[1:], -1)
    if cyclic:
        A[0, m - 1] = dl[0]
        A[m - 1, 0] = du[-1]
    return A


@pytest.mark.parametrize("kind", list(KERNELS))
def test_batched_equals_library_and_dense(kind):
    ours, lib = KERNELS[kind]
    dl, d, du, b = systems((3, 5, 37))
    x = ours(dl, d, du, b)
    assert_close(x, lib(dl, d, du, b))
    A = dense(np.asarray(dl[1, 2]), np.asarray(d[1, 2]), np.asarray(du[1, 2]), kind == "cyclic")
    assert_close(x[1, 2], np.linalg.solve(A, np.asarray(b[1, 2])))
    # under jit, and with the unused corners of an open system set to anything
    if kind == "open":
        x_jit = jax.jit(ours)(dl.at[..., 0].set(7.0), d, du.at[..., -1].set(-3.0), b)
    else:
        x_jit = jax.jit(ours)(dl, d, du, b)
    assert_close(x_jit, x)


@pytest.mark.parametrize("kind", list(KERNELS))
def test_broadcast_coefficients(kind):
    """Off-diagonals shared by all systems (as in the separable Reynolds solve) broadcast."""
    ours, lib = KERNELS[kind]
    dl, d, du, b = systems((4, 21), seed=1)
    x = ours(dl[0], d, du[:1], b)
    assert x.shape == (4, 21)
    assert_close(x, lib(jnp.broadcast_to(dl[0], d.shape), d, jnp.broadcast_to(du[0], d.shape), b))
    # rows on axis 0 (the kernel's own layout), systems side by side
    x0 = ours(dl[0][:, None], d.T, du[:1].T, b.T, axis=0)
    assert_close(x0, x.T)


@pytest.mark.parametrize("kind", list(KERNELS))
def test_vmap_equals_batch(kind):
    ours, lib = KERNELS[kind]
    args = systems((6, 19), seed=2)
    assert_close(jax.vmap(ours)(*args), lib(*args))
    # vmap over the right-hand side only (the coefficients shared)
    x = jax.vmap(ours, in_axes=(None, None, None, 0))(args[0][0], args[1][0], args[2][0], args[3])
    assert_close(x, lib(*(jnp.broadcast_to(a[0], args[3].shape) for a in args[:3]), args[3]))


def _scalar_fn(solve, kind):
    """A scalar function of every coefficient and right-hand side entry of one system, nonlinear
    in the solution so that second and third derivatives are not trivially zero."""

    def f(flat):
        dl, d, du, b = flat.reshape(4, -1)
        x = solve(dl, d, du, b)
        return jnp.sum(jnp.sin(x) * jnp.arange(1.0, x.shape[-1] + 1.0))

    return f


@pytest.mark.parametrize("kind", list(KERNELS))
def test_jvp_and_grad_equal_library(kind):
    ours, lib = KERNELS[kind]
    args = systems((3, 11), seed=3)
    tangents = systems((3, 11), seed=4)
    p, dp = jax.jvp(ours, args, tangents)
    p_ref, dp_ref = jax.jvp(lib, args, tangents)
    assert_close(p, p_ref)
    assert_close(dp, dp_ref)
    # jvp under jit and vmap
    _, dp_jv = jax.jit(jax.vmap(lambda *a: jax.jvp(ours, a[:4], a[4:])))(*args, *tangents)
    assert_close(dp_jv, dp_ref)
    # reverse mode: the tangent rule is linear and transposes
    flat = jnp.concatenate([a[0] for a in args])
    assert_close(jax.grad(_scalar_fn(ours, kind))(flat), jax.grad(_scalar_fn(lib, kind))(flat))
    assert_close(
        jax.jit(jax.grad(_scalar_fn(ours, kind)))(flat), jax.grad(_scalar_fn(lib, kind))(flat)
    )


@pytest.mark.slow  # ~45 s per case on a 2-core host (the quick loop stays short)
@pytest.mark.parametrize("kind", list(KERNELS))
def test_third_derivatives_equal_library(kind):
    """jacfwd∘jacfwd∘jacfwd (what the Hopf coefficients need) and a mixed reverse-over-forward
    Hessian, against the library solve differentiated the same way."""
    ours, lib = KERNELS[kind]
    args = systems((1, 7), seed=5)
    flat = jnp.concatenate([a[0] for a in args])  # 28 inputs
    f, f_ref = _scalar_fn(ours, kind), _scalar_fn(lib, kind)
    t3 = jax.jit(jax.jacfwd(jax.jacfwd(jax.jacfwd(f))))(flat)
    assert t3.shape == (28, 28, 28)
    assert_close(t3, jax.jacfwd(jax.jacfwd(jax.jacfwd(f_ref)))(flat))
    assert_close(jax.jacrev(jax.jacfwd(f))(flat), jax.hessian(f_ref)(flat))
    # vector-valued: third derivatives of the whole solution with respect to the diagonal
    dl, d, du, b = (a[0] for a in args)
    g = jax.jacfwd(jax.jacfwd(jax.jacfwd(lambda d: ours(dl, d, du, b))))(d)
    g_ref = jax.jacfwd(jax.jacfwd(jax.jacfwd(lambda d: lib(dl, d, du, b))))(d)
    assert_close(g, g_ref)


def test_second_derivative_by_central_difference():
    """An independent check of the rule (not against the library): d²x/dd_j² by a central
    difference of the first derivative."""
    dl, d, du, b = (a[0] for a in systems((1, 9), seed=6))
    e = jnp.zeros_like(d).at[4].set(1.0)

    def dx(d):
        return jax.jvp(lambda d: cyclic_tridiagonal_solve(dl, d, du, b), (d,), (e,))[1]

    h = 1e-5
    fd = (dx(d + h * e) - dx(d - h * e)) / (2 * h)
    d2 = jax.jvp(dx, (d,), (e,))[1]
    assert_close(d2, fd, rtol=1e-8)


def test_bad_input_raises_clearly():
    dl, d, du, b = systems((2, 5))
    with pytest.raises(ValueError, match="row axes"):
        tridiagonal_solve(dl, d, du, b[:, :4])
    with pytest.raises(ValueError, match="do not broadcast"):
        tridiagonal_solve(dl[:1], d, du, jnp.zeros((3, 5)))
    with pytest.raises(ValueError, match="m >= 3"):
        cyclic_tridiagonal_solve(dl[:, :2], d[:, :2], du[:, :2], b[:, :2])
    with pytest.raises(ValueError, match="axis of m rows"):
        tridiagonal_solve(1.0, d, du, b)
    with pytest.raises(ValueError, match="axis = 2 is out of range"):
        tridiagonal_solve(dl, d, du, b, axis=2)


@pytest.mark.parametrize("name", ["plain_periodic", "plain_grooved", "lemon"])
def test_bearing_force_and_coefficients_equal_the_library_path(name):
    """Under every Reynolds bearing: the force and its first and second derivatives with respect
    to the state are those of the same separable solve on jaxlib's kernel."""
    import rotorjax as rj

    r, c, mu, om = 0.05, 1e-4, 0.02, 300.0
    make = {
        "plain_periodic": lambda: rj.bearing.PlainBearing(
            radius=r, length=r, clearance=c, viscosity=mu, grid=(8, 24)
        ),
        "plain_grooved": lambda: rj.bearing.PlainBearing(
            radius=r,
            length=r,
            clearance=c,
            viscosity=mu,
            grooves=(0.3, 3.5),
            groove_width=0.3,
            grid=(8, 24),
        ),
        "lemon": lambda: rj.bearing.LemonBoreBearing(
            radius=r, length=r, clearance=c, viscosity=mu, preload=0.5, grid=(8, 24)
        ),
    }[name]
    b = make()
    z = jnp.array([-0.13 * c, -0.52 * c, 0.031 * c * om, -0.047 * c * om])

    def f(z, solver):
        return jnp.stack(b.force(*z, om, solver=solver))

    for deriv in (f, jax.jacfwd(f), jax.jacfwd(jax.jacfwd(f))):
        assert_close(deriv(z, "separable"), deriv(z, "separable_library"))
    with pytest.raises(ValueError, match="solver = 'lapack' is invalid"):
        b.force(*z, om, solver="lapack")
