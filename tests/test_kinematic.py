"""The half-size solves of a second-order field (rotorjax.analysis._kinematic).

- `shifted_solve` and `left_eigenvector` with kinematic pairs equal the dense solves (the algebra
  is exact, so the difference is rounding: 1e-11 relative on well-conditioned random matrices);
- their gradients equal the dense ones (both are autodiff through `jnp.linalg.solve`);
- the systems are in exact second-order form: J[displacements] is the velocity selection, to the
  last bit, on the Jeffcott rotor and on a TTMM rotor class with pedestals;
- route 1 with the pairs equals route 1 dense on the lemon-bore Jeffcott rotor;
- bad pairs are refused with a message that names the argument.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rotorjax.analysis import hopf_coefficients
from rotorjax.analysis._hopf import _field, _field_jacobian, system_pairs
from rotorjax.analysis._kinematic import (
    check_pairs,
    kinematic_residual,
    left_eigenvector,
    shifted_solve,
)
from rotorjax.analysis._threshold import threshold_speed
from rotorjax.presets import jeffcott_from_groups, rotor_class


def _second_order_jacobian(m, seed):
    """A random J in second-order form, its states interleaved in a random order."""
    rng = np.random.default_rng(seed)
    n = 2 * m
    perm = rng.permutation(n)
    d, v = perm[:m], perm[m:]
    J = np.zeros((n, n))
    J[d, v] = 1.0
    J[np.ix_(v, d)] = rng.standard_normal((m, m))
    J[np.ix_(v, v)] = rng.standard_normal((m, m))
    return jnp.asarray(J), (tuple(int(i) for i in d), tuple(int(i) for i in v))


def _rel(a, b):
    return float(jnp.max(jnp.abs(a - b)) / jnp.max(jnp.abs(b)))


@pytest.mark.parametrize("s", [0.0, 1.7, 0.3 + 2.1j, 2.9j])
def test_shifted_solve_equals_dense(s):
    J, pairs = _second_order_jacobian(7, seed=1)
    rng = np.random.default_rng(2)
    R = jnp.asarray(rng.standard_normal((14, 3)) + 1j * rng.standard_normal((14, 3)))
    for rhs in (R, R[:, 0], jnp.real(R)):
        dense = shifted_solve(J, s, rhs)
        half = shifted_solve(J, s, rhs, pairs)
        assert half.shape == dense.shape
        assert _rel(half, dense) < 1e-11
    assert kinematic_residual(J, pairs) == 0.0


def test_left_eigenvector_equals_dense():
    J, pairs = _second_order_jacobian(6, seed=3)
    lams, V = np.linalg.eig(np.asarray(J))
    k = int(np.argmax(lams.imag))
    lam, q = jnp.asarray(lams[k]), jnp.asarray(V[:, k])
    p_dense = left_eigenvector(J, lam, q)
    p_half = left_eigenvector(J, lam, q, pairs)
    assert _rel(p_half, p_dense) < 1e-10
    assert abs(complex(jnp.vdot(p_half, q)) - 1.0) < 1e-12  # ⟨p, q⟩ = 1
    assert _rel(J.T @ p_half, jnp.conj(lam) * p_half) < 1e-10  # Jᵀ p = λ̄ p


def test_gradients_equal_dense():
    """d/dt of a solve with J(t) = J0 + t·Δ, Δ zero on the kinematic rows (they are structure,
    the identity selection, so the half-size path does not read them)."""
    J, pairs = _second_order_jacobian(5, seed=4)
    rng = np.random.default_rng(5)
    r = jnp.asarray(rng.standard_normal(10))
    delta = np.zeros((10, 10))
    delta[np.asarray(pairs[1]), :] = rng.standard_normal((5, 10))

    def loss(t, pairs):
        z = shifted_solve(J + t * delta, 0.4 + 1.3j, r, pairs)
        return jnp.real(jnp.vdot(z, z))

    for t in (0.0, 0.3):
        g_dense = jax.grad(loss)(t, None)
        g_half = jax.grad(loss)(t, pairs)
        assert abs(float(g_half) - float(g_dense)) < 1e-10 * abs(float(g_dense))


@pytest.mark.parametrize(
    "system",
    [
        jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(4, 16)),
        rotor_class(4, grid=(4, 16), n_segments=2),
    ],
    ids=["jeffcott", "rotor-class-4"],
)
def test_systems_are_in_second_order_form(system):
    pairs = system_pairs(system)
    assert pairs is not None
    q = jnp.asarray(np.random.default_rng(6).standard_normal(system.index.n)) * 1e-6
    J = system.unchecked().jacobian(q, 300.0)
    assert float(kinematic_residual(J, pairs)) == 0.0
    f = system.unchecked().f(q, 300.0)
    d, v = (np.asarray(a) for a in pairs)
    assert np.array_equal(np.asarray(f[d]), np.asarray(q[v]))


@pytest.mark.slow  # ~38 s on a 2-core host (the quick loop stays short)
def test_route1_with_pairs_equals_dense():
    system = jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    th = threshold_speed(system, (20.0, 20000.0), n_scan=40)
    args = (system.unchecked(), th.omega_th)
    pair = (1j * th.omega0, th.eigenvector)
    kw = dict(eigenpair=pair, jacobian=_field_jacobian)
    dense = hopf_coefficients(_field, th.q, args, **kw)
    half = hopf_coefficients(_field, th.q, args, kinematic_pairs=system_pairs(system), **kw)
    for name in ("c1", "g20", "g11", "g02", "g21", "p", "w20", "w11", "h20", "h11"):
        assert _rel(getattr(half, name), getattr(dense, name)) < 1e-9, name


@pytest.mark.parametrize(
    "pairs",
    [((0, 1), (2,)), ((0, 1), (1, 3)), ((0, 1), (2, 5)), "nonsense"],
    ids=["unequal", "repeated", "out-of-range", "not-indices"],
)
def test_bad_pairs_are_refused(pairs):
    with pytest.raises(ValueError, match="kinematic_pairs"):
        check_pairs(pairs, 4)
