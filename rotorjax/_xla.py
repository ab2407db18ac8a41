"""XLA CPU settings that the CLI (and the test suite) apply before JAX starts its backend."""

from __future__ import annotations

import os

SAFE_CPU_FLAGS = (
    "--xla_cpu_enable_concurrency_optimized_scheduler=false --xla_cpu_multi_thread_eigen=false"
)
"""These flags serialise XLA's CPU scheduling (no concurrency-optimised schedule, single-threaded
Eigen kernels). They were the first guard against jaxlib's gtsv deadlock (see `SAFE_CPU_ENV`),
which they make rarer but do not remove. Library users can export them in `XLA_FLAGS`
themselves."""

SAFE_CPU_ENV = {"NPROC": "1"}
"""A one-thread intra-op pool for XLA's CPU client, which sizes that pool from `NPROC` when it is
set. This removes a deadlock in jaxlib 0.10's batched LAPACK tridiagonal solve (`lapack_dgtsv_ffi`,
which `jax.lax.linalg.tridiagonal_solve` calls for every Reynolds film). When a solve's right-hand
side has ≥ 40 000 elements and the pool has ≥ 2 threads, the kernel splits its batch into tasks
on that same pool and blocks a pool thread until they finish (`jax::ParallelBatchMap`). When
XLA's thunk executor runs two such solves at once on a 2-thread pool, both threads wait on tasks
that no thread is free to run. A gdb backtrace of the stalled `rotorjax stability
examples/rotor.toml` showed exactly that: both `tf_XLAEigen` threads were in
`BlockingCounter::Wait` under `TridiagonalSolver::Kernel`, and the process was idle. With one pool
thread, the kernel runs its whole batch inline, so it never waits. Applied with `setdefault`: a
user who sets `NPROC` keeps their value."""

FAST_COMPILE_FLAGS = "--xla_backend_optimization_level=1 --xla_llvm_disable_expensive_passes=true"
"""LLVM's most expensive passes dominate the cost of a Hopf analysis on the CPU: measured on the
lemon-bore Jeffcott rotor (16×64), one `hopf` cost 126 s of CPU to compile (50 s at compile plus
76 s of code generation at its first call) with XLA's defaults and 36 s with these flags, while
its run time stayed the same (0.13 s). A single jitted bearing force is ~30% slower with them,
so the bearing benchmarks run with XLA's defaults. The CLI and the tests apply them; where
`XLA_FLAGS` already sets either option, it is left alone."""


def _append(flags: str) -> None:
    """Append `flags` to `XLA_FLAGS` unless any of their options is already set there."""
    cur = os.environ.get("XLA_FLAGS", "")
    names = [f.split("=")[0] for f in flags.split()]
    if not any(name in cur for name in names):
        os.environ["XLA_FLAGS"] = (cur + " " + flags).strip()


def apply_safe_cpu_flags() -> None:
    """Append `SAFE_CPU_FLAGS` to `XLA_FLAGS` unless already there, and set `SAFE_CPU_ENV` where
    unset. Effective only before the first JAX computation creates the CPU backend."""
    _append(SAFE_CPU_FLAGS)
    for name, value in SAFE_CPU_ENV.items():
        os.environ.setdefault(name, value)


def apply_fast_compile_flags() -> None:
    """Append `FAST_COMPILE_FLAGS` to `XLA_FLAGS` unless either option is already set.
    Effective only before the first JAX computation creates the CPU backend."""
    _append(FAST_COMPILE_FLAGS)
