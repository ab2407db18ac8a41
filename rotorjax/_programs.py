"""Compiled analyses kept across processes, traced once: `jit` is `equinox.filter_jit` that, once
`rotorjax.enable_cache` has been called, also keeps each program it builds on disk.

JAX's persistent compilation cache skips XLA's compile in a second process, but not the tracing
and lowering before it, and for rotorjax's analyses those cost more than the compile: a warm
`rotorjax bearing` spends about 5 s of its 7 s turning Python into a program. With a store
directory set, the first call of an entry point for a given structure exports its program with
`jax.export` (traced and lowered once, as the plain call would be) and writes it to the store with
the output's static part; a later call with the same structure, in any process, loads it and runs
it without tracing. The compile of the loaded program is then served by the compilation cache.

A stored program is found by a key over everything that decides the traced program:
- the entry point (module and name) and every static (non-array) input, pickled, with the shape,
  dtype and weak type of every array input;
- a digest of rotorjax's own source files and the versions of jax, jaxlib, equinox, optimistix,
  lineax, diffrax and numpy; the jax settings that change a trace (`jax_enable_x64`, the default
  matmul precision, the dtype promotion rule); the backend; equinox's runtime-check mode (the
  CLI's NaN mode compiles a check to a `where`, so its programs must not be loaded where checks
  raise).

A static input that refers to code outside those packages (a user's function or class, whose
source the digest does not cover) cannot be keyed safely: such a call runs as plain
`filter_jit`, as does every call under a transformation (tracer inputs) and every program that
cannot be exported. The stored program is the same StableHLO the plain call compiles, so the
numbers are the same (`tests/test_programs.py` checks them equal bit for bit).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import io
import os
import pickle
import re
import tempfile
import threading
import types
from pathlib import Path

import equinox as eqx
import jax

from ._compat import equinox_error_mode, export_any_custom_call

_STORE: Path | None = None
_MEMO: dict[str, object] = {}
_UNSTORABLE = object()
_ENV_KEY: bytes | None = None
_ENTRY_LOCK = threading.Lock()
_FIRST_USE: dict[str, threading.Lock] = {}
STATS = {"loaded": 0, "exported": 0, "plain": 0}
"""Calls served by a loaded program, by a program exported in this process, and by plain
`filter_jit` while a store is set (for tests and benchmarks)."""

_VERSIONED = ("jax", "jaxlib", "equinox", "optimistix", "lineax", "diffrax", "numpy")
_TRUSTED_MODULES = re.compile(
    r"^(rotorjax|equinox|optimistix|lineax|diffrax|jax|jaxlib|jaxtyping|numpy|ml_dtypes|builtins"
    r"|collections|enum|functools|operator|math|copyreg|types|dataclasses)(\.|$)"
)


def set_store(path: str | os.PathLike | None) -> None:
    """Keep exported programs under `path` (None: keep none; every call is plain `filter_jit`)."""
    global _STORE
    _STORE = None if path is None else Path(path)
    _MEMO.clear()


class _Untrusted(Exception):
    pass


class _Slot:
    """Where the i-th array of a program's flat output goes back into the output's structure."""

    def __init__(self, i: int):
        self.i = i


class _KeyPickler(pickle.Pickler):
    """Pickles a call's static inputs, refusing code from outside the keyed packages."""

    def reducer_override(self, obj):
        if isinstance(
            obj, type | types.FunctionType | types.BuiltinFunctionType | types.MethodType
        ):
            module = getattr(obj, "__module__", None) or ""
            if not _TRUSTED_MODULES.match(module):
                raise _Untrusted(module)
        return NotImplemented


def _env_key() -> bytes:
    global _ENV_KEY
    if _ENV_KEY is None:
        h = hashlib.sha256()
        root = Path(__file__).resolve().parent
        for p in sorted(root.rglob("*.py")):
            h.update(str(p.relative_to(root)).encode())
            h.update(p.read_bytes())
        for name in _VERSIONED:
            try:
                h.update(f"{name}={importlib.metadata.version(name)}".encode())
            except importlib.metadata.PackageNotFoundError:
                h.update(f"{name}=?".encode())
        _ENV_KEY = h.digest()
    config = jax.config
    traced_with = (
        config.jax_enable_x64,
        str(config.jax_default_matmul_precision),
        str(config.jax_numpy_dtype_promotion),
        jax.default_backend(),
        equinox_error_mode(),
    )
    return _ENV_KEY + repr(traced_with).encode()


def _key(fn, args, kwargs) -> str | None:
    """The store key of a call, or None when it cannot be keyed safely."""

    def spec(x):  # an array input as the key sees it
        return (tuple(x.shape), str(x.dtype), bool(getattr(x, "weak_type", False)))

    tree = jax.tree_util.tree_map(
        lambda x: spec(x) if eqx.is_array(x) else x, (args, kwargs), is_leaf=eqx.is_array
    )
    buf = io.BytesIO()
    try:
        _KeyPickler(buf, protocol=5).dump((fn.__module__, fn.__qualname__, tree))
    except (_Untrusted, pickle.PicklingError, TypeError, AttributeError):
        return None
    return hashlib.sha256(_env_key() + buf.getvalue()).hexdigest()


def _export(fn, dyn_leaves, dyn_def, static):
    """Export `fn` for inputs shaped like `dyn_leaves`: `(exported, output skeleton)`."""
    box = {}

    def flat(*leaves):
        args, kwargs = eqx.combine(jax.tree_util.tree_unflatten(dyn_def, leaves), static)
        out = fn(*args, **kwargs)
        arrays, out_static = eqx.partition(out, eqx.is_array)
        out_leaves, out_def = jax.tree_util.tree_flatten(arrays)
        slots = jax.tree_util.tree_unflatten(out_def, [_Slot(i) for i in range(len(out_leaves))])
        box["skeleton"] = eqx.combine(slots, out_static, is_leaf=lambda x: isinstance(x, _Slot))
        return out_leaves

    specs = [
        jax.ShapeDtypeStruct(x.shape, x.dtype, weak_type=getattr(x, "weak_type", False))
        for x in dyn_leaves
    ]
    # The program is only ever loaded by this jax/jaxlib (the key holds both versions), so the
    # custom calls' cross-version compatibility that export checks for does not apply.
    exported = jax.export.export(jax.jit(flat), disabled_checks=[export_any_custom_call()])(*specs)
    return exported, box["skeleton"]


def _write(path: Path, exported, skeleton) -> None:
    try:
        blob = pickle.dumps((bytes(exported.serialize()), skeleton), protocol=5)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
        os.replace(tmp, path)
    except (OSError, pickle.PicklingError, TypeError, AttributeError, ImportError):
        pass  # not kept: the next process exports it again


def _first_use_lock(key: str) -> threading.Lock:
    with _ENTRY_LOCK:
        return _FIRST_USE.setdefault(key, threading.Lock())


def _new_entry(fn, key, dyn_leaves, dyn_def, static):
    """`(callable on the flat array inputs, output skeleton, how)` for `key`: loaded from the
    store, or exported now (and written); `_UNSTORABLE` when the program cannot be exported."""
    path = _STORE / f"{key}.rjprog"
    plain = _STORE / f"{key}.plain"
    entry = _UNSTORABLE
    if plain.is_file():  # an earlier process found it cannot be exported
        return _UNSTORABLE
    if path.is_file():
        try:
            blob, skeleton = pickle.loads(path.read_bytes())
            entry = (jax.jit(jax.export.deserialize(bytearray(blob)).call), skeleton, "loaded")
        except Exception:  # a damaged or foreign file: export afresh
            entry = _UNSTORABLE
    if entry is _UNSTORABLE:
        try:
            exported, skeleton = _export(fn, dyn_leaves, dyn_def, static)
        except Exception:  # e.g. a program holding a host callback: run it plainly
            try:
                plain.parent.mkdir(parents=True, exist_ok=True)
                plain.touch()
            except OSError:
                pass
            return _UNSTORABLE
        _write(path, exported, skeleton)
        entry = (jax.jit(exported.call), skeleton, "exported")
    return entry


def jit(fn):
    """`equinox.filter_jit(fn)`, whose programs are kept in the store once one is set."""
    jitted = eqx.filter_jit(fn)

    @functools.wraps(fn)
    def call(*args, **kwargs):
        if _STORE is None:
            return jitted(*args, **kwargs)
        dyn, static = eqx.partition((args, kwargs), eqx.is_array)
        dyn_leaves, dyn_def = jax.tree_util.tree_flatten(dyn)
        key = None
        if all(not isinstance(x, jax.core.Tracer) for x in dyn_leaves):
            key = _key(fn, args, kwargs)
        entry = _UNSTORABLE if key is None else _MEMO.get(key)
        if entry is None:
            # The first call of a program in this process finds it, compiles it and runs it
            # under its key's lock: two threads starting the same program (the demo's
            # transients) would otherwise each export it and compile it.
            with _first_use_lock(key):
                entry = _MEMO.get(key)
                if entry is None:
                    entry = _new_entry(fn, key, dyn_leaves, dyn_def, static)
                    try:
                        out_leaves = None if entry is _UNSTORABLE else _run(entry, dyn_leaves)
                    finally:  # kept even if the first run raises: later calls do not export again
                        _MEMO[key] = entry
                    if out_leaves is not None:
                        return _rebuild(entry, out_leaves)
        if entry is _UNSTORABLE:
            STATS["plain"] += 1
            return jitted(*args, **kwargs)
        return _rebuild(entry, _run(entry, dyn_leaves))

    call.plain = jitted
    return call


def _run(entry, dyn_leaves):
    run, _, how = entry
    STATS[how] += 1
    return run(*dyn_leaves)


def _rebuild(entry, out_leaves):
    """The output of a stored program's call: its flat arrays put back into the skeleton."""
    _, skeleton, _ = entry
    return jax.tree_util.tree_map(
        lambda s: out_leaves[s.i] if isinstance(s, _Slot) else s,
        skeleton,
        is_leaf=lambda x: isinstance(x, _Slot),
    )
