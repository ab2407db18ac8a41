"""XLA CPU settings, applied only on request, before JAX starts its backend.

`import rotorjax` applies none of them. `configure_cpu` is the public way for a user to set the
fast-compile flags and the intra-op thread count of their own process; the CLI and the test suite
configure their own processes with the functions below.
"""

from __future__ import annotations

import importlib.metadata
import operator
import os
import re

SAFE_CPU_FLAGS = (
    "--xla_cpu_enable_concurrency_optimized_scheduler=false --xla_cpu_multi_thread_eigen=false"
)
"""These flags serialise XLA's CPU scheduling (no concurrency-optimised schedule, single-threaded
Eigen kernels). They were the first guard against jaxlib's gtsv deadlock (see `SAFE_CPU_ENV`),
which they make rarer but do not remove. Library users can export them in `XLA_FLAGS`
themselves."""

SAFE_CPU_ENV = {"NPROC": "1"}
"""The Reynolds films do not need this: they use the pure-JAX kernel of
`bearing/_tridiagonal.py`, which has no thread pool of its own. It guards code that calls
`jax.lax.linalg.tridiagonal_solve` (the kernel's test reference, `solver="separable_library"`).

A one-thread intra-op pool for XLA's CPU client, which sizes that pool from `NPROC` when it is
set. This removes a deadlock in jaxlib 0.10's batched LAPACK tridiagonal solve (`lapack_dgtsv_ffi`,
which `jax.lax.linalg.tridiagonal_solve` calls for every Reynolds film). When a solve's right-hand
side has ≥ 40 000 elements and the pool has ≥ 2 threads, the kernel splits its batch into tasks
on that same pool and blocks a pool thread until they finish (`jax::ParallelBatchMap`). When
XLA's thunk executor runs two such solves at once on a 2-thread pool, both threads wait on tasks
that no thread is free to run, and the process stalls, idle. With one pool thread, the kernel
runs its whole batch inline, so it never waits. Applied with `setdefault`: a user who sets
`NPROC` keeps their value."""

_LLVM_FLAGS = "--xla_backend_optimization_level=1 --xla_llvm_disable_expensive_passes=true"
_EMITTER_FLAG = "--xla_cpu_use_fusion_emitters=false"
_EMITTER_FLAG_JAXLIB = ((0, 10),)
"""The jaxlib releases (major, minor) whose XLA is known to accept `_EMITTER_FLAG`. XLA ends the
process at its first computation on a flag it does not know, so the flag is only ever applied on
these (`tests/test_xla_flags.py` fails on any other jaxlib, to have it checked there)."""


def _jaxlib_release() -> tuple[int, ...] | None:
    try:
        version = importlib.metadata.version("jaxlib")
    except importlib.metadata.PackageNotFoundError:
        return None
    parts = re.findall(r"\d+", version)[:2]
    return tuple(int(x) for x in parts)


FAST_COMPILE_FLAGS = _LLVM_FLAGS + (
    " " + _EMITTER_FLAG if _jaxlib_release() in _EMITTER_FLAG_JAXLIB else ""
)
"""LLVM's most expensive passes dominate the compile time of a Hopf analysis on the CPU, and the
first two flags cut it several-fold for the same run time. A single jitted bearing force runs
slower with them, so the bearing benchmarks run with XLA's defaults. The third has XLA's CPU
backend emit its fusions with the long-standing LLVM IR emitters instead of the newer MLIR fusion
emitters: a lemon-bore Hopf analysis then compiles faster again, with the same run time and the
same numbers. The figures are in benchmarks/README.md. The CLI and the tests apply them;
where `XLA_FLAGS` already sets one of these options, it is left alone."""


def _append(flags: str) -> None:
    """Append `flags` to `XLA_FLAGS` unless any of their options is already set there."""
    cur = os.environ.get("XLA_FLAGS", "")
    names = [f.split("=")[0] for f in flags.split()]
    if not any(name in cur for name in names):
        os.environ["XLA_FLAGS"] = (cur + " " + flags).strip()


def apply_safe_cpu_flags(*, one_thread_pool: bool = True) -> None:
    """Append `SAFE_CPU_FLAGS` to `XLA_FLAGS` unless already there, and, with
    `one_thread_pool`, set `SAFE_CPU_ENV` where unset. Effective only before the first JAX
    computation creates the CPU backend.

    The test suite takes the one-thread pool (its tests reach jaxlib's gtsv, and its xdist
    workers share the cores). The CLI does not: it never calls gtsv, and one pool thread runs
    one compiled program at a time, so the demo's transients, which it runs side by side in
    threads, would wait for each other."""
    _append(SAFE_CPU_FLAGS)
    if one_thread_pool:
        for name, value in SAFE_CPU_ENV.items():
            os.environ.setdefault(name, value)


def apply_fast_compile_flags() -> None:
    """Append `FAST_COMPILE_FLAGS` to `XLA_FLAGS` unless one of their options is already set.
    Effective only before the first JAX computation creates the CPU backend."""
    _append(FAST_COMPILE_FLAGS)


def configure_cpu(threads: int | None = None) -> None:
    """Set XLA's CPU options for this process: the fast-compile flags and, optionally, the
    number of intra-op threads.

    Appends `FAST_COMPILE_FLAGS` (LLVM's expensive passes off: a Hopf analysis compiles several
    times faster, and a single bearing force runs somewhat slower; on jaxlib 0.10 also XLA's LLVM
    IR fusion emitters, which compile faster again) to the `XLA_FLAGS` environment
    variable, unless one of its options is already set there; with `threads`, sets `NPROC`, which
    XLA's CPU client reads to size its intra-op thread pool.

    **Call it before the first JAX computation.** XLA reads these variables once, when JAX
    creates its CPU backend (at the first computation, `jax.devices()` or array creation):
    afterwards this function has no effect, and JAX offers no public way to tell whether that
    has happened. Subprocesses inherit the variables. `import rotorjax` itself changes nothing.

    **Arguments:**
    - `threads`: threads of XLA's CPU intra-op pool, an integer ≥ 1; `None` leaves the pool at
      XLA's default (one thread per core) or at a `NPROC` the user set.

    **Returns:** None.

    **Raises:** `ValueError` if `threads` is not an integer ≥ 1.
    """
    if threads is not None:
        try:
            n = operator.index(threads)
        except TypeError:
            n = None
        if n is None or isinstance(threads, bool) or n < 1:
            raise ValueError(f"threads = {threads!r} is invalid: must be None or an integer >= 1")
        os.environ["NPROC"] = str(n)
    apply_fast_compile_flags()
