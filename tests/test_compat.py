"""Each use of another library's private internals (`rotorjax/_compat.py`) still does what
rotorjax relies on: these tests fail when lineax, optimistix or equinox change underneath it."""

import dataclasses
import inspect
import os
import subprocess
import sys

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import lineax._misc as lm
import numpy as np
import optimistix as optx
import pytest

from rotorjax._compat import (
    export_any_custom_call,
    implicit_root,
    lineax_ignores_sharding,
    minimiser_aux,
    minimiser_terminated,
    minimiser_value,
    replace_static_field,
)


def test_lineax_structure_comparison_is_patched_and_restored():
    """`structure_equal` looks `strip_weak_dtype` up in its module at call time (so replacing it
    there takes effect), lineax keeps a struct's sharding (issue #185: if it stops doing so, the
    patch can go), and the patch drops it only while active."""
    assert "strip_weak_dtype" in lm.structure_equal.__code__.co_names
    sharding = jax.sharding.SingleDeviceSharding(jax.devices()[0])
    s = jax.ShapeDtypeStruct((3,), jnp.float64, sharding=sharding)
    original = lm.strip_weak_dtype
    assert lm.strip_weak_dtype(s).sharding == sharding
    with lineax_ignores_sharding():
        assert lm.strip_weak_dtype is not original
        out = lm.strip_weak_dtype(s)
        assert out.sharding is None and out.shape == (3,) and out.dtype == jnp.float64
    assert lm.strip_weak_dtype is original


def test_implicit_root_has_the_implicit_derivative():
    """`ImplicitAdjoint.apply` still takes (primal_fn, rewrite_fn, inputs, tags) and appends one
    entry to `inputs`: y = √a as the root of y² − a, with dy/da = 1/(2√a) in both modes."""
    params = list(inspect.signature(optx.ImplicitAdjoint.apply).parameters)
    assert params[1:5] == ["primal_fn", "rewrite_fn", "inputs", "tags"]

    def root(a):
        fn = eqx.filter_closure_convert(lambda y, a: y**2 - a, jnp.sqrt(a), a)
        return implicit_root(fn, jnp.sqrt(a), a, lx.AutoLinearSolver(well_posed=True))

    a = jnp.asarray(2.0)
    np.testing.assert_allclose(jax.jit(root)(a), np.sqrt(2.0), rtol=1e-15)
    expect = 0.5 / np.sqrt(2.0)
    np.testing.assert_allclose(jax.grad(root)(a), expect, rtol=1e-14)
    np.testing.assert_allclose(jax.jacfwd(root)(a), expect, rtol=1e-14)


def test_minimiser_state_fields():
    """BFGS's state still carries the objective's aux, value and stopping flag where
    `rotorjax.design.optimise` reads them, stepping the solver itself."""

    def f(y, args):
        return jnp.sum((y - 1.0) ** 2), 2.0 * y

    solver = optx.BFGS(rtol=1e-10, atol=1e-10)
    y = jnp.zeros(2)
    f_struct = jax.ShapeDtypeStruct((), y.dtype)
    aux_struct = jax.ShapeDtypeStruct((2,), y.dtype)
    state = solver.init(f, y, None, {}, f_struct, aux_struct, frozenset())
    step = eqx.filter_jit(lambda y, state: solver.step(f, y, None, {}, state, frozenset())[:2])
    for _ in range(50):
        y, state = step(y, state)
        if bool(minimiser_terminated(state)):
            break
    assert bool(minimiser_terminated(state))
    np.testing.assert_allclose(y, 1.0, atol=1e-8)
    np.testing.assert_allclose(minimiser_aux(state), 2.0 * np.asarray(y), atol=1e-8)
    np.testing.assert_allclose(minimiser_value(state), 0.0, atol=1e-14)


def test_replace_static_field():
    class M(eqx.Module):
        x: jax.Array
        flag: bool = eqx.field(static=True, default=True)

    m = M(jnp.ones(2))
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.flag = False  # equinox Modules are frozen: hence object.__setattr__ on a copy
    new = replace_static_field(m, "flag", False)
    assert new.flag is False and m.flag is True
    assert new.x is m.x
    assert jax.tree_util.tree_structure(new) != jax.tree_util.tree_structure(m)
    with pytest.raises(ValueError, match="no field 'nope'"):
        replace_static_field(m, "nope", 1)


def test_export_accepts_every_custom_call_under_all():
    """A program with a LAPACK custom call (lineax's QR solve: ormqr, which has no compatibility
    guarantee) is refused by `jax.export` by default and accepted with `export_any_custom_call()`;
    the exported program, serialized and loaded back, gives the plain call's answer."""
    from jax import export

    def f(a, b):
        return lx.linear_solve(lx.MatrixLinearOperator(a), b, lx.QR(), throw=False).value

    specs = (jax.ShapeDtypeStruct((3, 3), jnp.float64), jax.ShapeDtypeStruct((3,), jnp.float64))
    with pytest.raises(ValueError, match="custom calls whose targets have no compatibility"):
        export.export(jax.jit(f))(*specs)
    exported = export.export(jax.jit(f), disabled_checks=[export_any_custom_call()])(*specs)
    loaded = export.deserialize(exported.serialize())
    a = jnp.asarray([[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]])
    b = jnp.asarray([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(np.asarray(loaded.call(a, b)), np.asarray(jax.jit(f)(a, b)))


def test_equinox_error_mode_is_the_mode_checks_compile_in():
    """`equinox_error_mode()` reports the mode equinox read at import: in a fresh process with
    `EQX_ON_ERROR=nan` a check traces to no callback, and with the default it traces to one (so
    a program store keyed by the mode never serves one kind where the other is expected)."""
    code = """
import jax, jax.numpy as jnp, equinox as eqx
from rotorjax._compat import equinox_error_mode
jaxpr = str(jax.make_jaxpr(lambda x: eqx.error_if(x, x > 0, "positive"))(jnp.ones(2)))
print(equinox_error_mode(), "callback" in jaxpr)
"""
    for mode, callback in (("nan", False), (None, True)):
        env = {k: v for k, v in os.environ.items() if k != "EQX_ON_ERROR"}
        if mode is not None:
            env["EQX_ON_ERROR"] = mode
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
        assert out.stdout.split() == [mode or "raise", str(callback)]
