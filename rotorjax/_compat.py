"""Every use rotorjax makes of another library's private internals, in one module.

Each of these relies on something the library does not promise, so each has a test in
`tests/test_compat.py` that fails when the library changes underneath it:

- `lineax_ignores_sharding`: patches `lineax._misc.strip_weak_dtype` (lineax issue #185).
- `implicit_root`: calls `optimistix.ImplicitAdjoint.apply` with a hand-built input tuple.
- `minimiser_aux`, `minimiser_value`, `minimiser_terminated`: read fields of an optimistix
  minimiser's state (BFGS), which `rotorjax.design.optimise` steps itself.
- `replace_static_field`: sets a field of a frozen `equinox.Module` copy (`object.__setattr__`).
- `export_any_custom_call`: `jax.export.DisabledSafetyCheck.custom_call("ALL")`, which jax's
  export check reads as "every target" (its source, not its docstring, says so).
- `equinox_error_mode`: reads `equinox._config.EQX_ON_ERROR`, the mode equinox's runtime checks
  compile in (no public accessor).
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses

import equinox as eqx
import jax


@contextlib.contextmanager
def lineax_ignores_sharding():
    """While active, lineax compares operand structures by shape and dtype only.

    lineax's `structure_equal` keeps `ShapeDtypeStruct.sharding`, and inside `shard_map` the
    vector carries the manual mesh's sharding while the operator's recorded structure has none, so
    every linear solve (the Newton steps of optimistix) fails with "pytree does not match
    out_structure" (lineax issue #185). The comparison is restored on exit; a lineax without this
    helper is left alone."""
    try:
        import lineax._misc as lm
    except ImportError:  # pragma: no cover - a future lineax
        yield
        return
    original = getattr(lm, "strip_weak_dtype", None)
    if original is None:  # pragma: no cover
        yield
        return

    def strip(tree):
        return jax.tree_util.tree_map(
            lambda x: (
                jax.ShapeDtypeStruct(x.shape, x.dtype) if type(x) is jax.ShapeDtypeStruct else x
            ),
            original(tree),
        )

    lm.strip_weak_dtype = strip
    try:
        yield
    finally:
        lm.strip_weak_dtype = original


def _given_root(inputs):
    _, y, _, _ = inputs  # (fn, y, args, while_loop): `ImplicitAdjoint.apply` adds the last
    return y, None


def _root_residual(root, _, inputs):
    fn, _, args, _ = inputs
    return fn(root, args)


def implicit_root(fn, y, args, linear_solver):
    """`y` as the root of `fn(·, args) = 0`, differentiable with respect to `args` by the implicit
    function theorem: `optimistix.ImplicitAdjoint(linear_solver).apply`, given the root instead of
    a solve. `fn` must be closure-converted (`eqx.filter_closure_convert`).

    **Returns:** the root, equal to `y` in value."""
    import optimistix as optx  # here, not at the top: `rotorjax._programs` imports this module

    adjoint = optx.ImplicitAdjoint(linear_solver=linear_solver)
    root, _ = adjoint.apply(_given_root, _root_residual, (fn, y, args), frozenset())
    return root


def minimiser_aux(state):
    """The auxiliary output of the objective at the current point of a BFGS state."""
    return state.aux


def minimiser_value(state):
    """The objective's value at the current point of a BFGS state."""
    return state.f_info.f


def minimiser_terminated(state):
    """Whether a BFGS state has met its stopping test."""
    return state.terminate


def replace_static_field(module: eqx.Module, name: str, value) -> eqx.Module:
    """A shallow copy of `module` with the field `name` set to `value`, for a static field
    (`eqx.tree_at` replaces array leaves only). **Raises** `ValueError` for an unknown field."""
    if name not in {f.name for f in dataclasses.fields(module)}:
        raise ValueError(f"{type(module).__name__} has no field {name!r}")
    new = copy.copy(module)
    object.__setattr__(new, name, value)
    return new


def export_any_custom_call():
    """The `disabled_checks` entry under which `jax.export.export` accepts a program whatever
    custom calls it holds (LAPACK's among them, which carry no cross-version compatibility
    guarantee). For programs that only this jax/jaxlib will load (`rotorjax._programs`). Naming
    each target instead would need the program lowered once more only to read their names."""
    return jax.export.DisabledSafetyCheck.custom_call("ALL")


def equinox_error_mode() -> str:
    """The mode equinox's runtime checks compile in ("raise", "nan", "breakpoint" or "off"),
    which equinox reads from `EQX_ON_ERROR` once, when it is imported: a later change of the
    variable does not change it. A traced program depends on it (a check is a host callback in
    "raise" mode, a `where` in "nan" mode), so `rotorjax._programs` keys stored programs by it."""
    from equinox import _config

    return str(_config.EQX_ON_ERROR)
