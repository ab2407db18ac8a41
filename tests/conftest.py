import gc
import os
from pathlib import Path

import pytest

from rotorjax._xla import apply_fast_compile_flags, apply_safe_cpu_flags

# Before JAX creates its CPU backend (see rotorjax/_xla.py: a jaxlib deadlock on 2-core hosts,
# and LLVM passes that cost more to compile than they save in a test); notebook kernels and CLI
# subprocesses inherit the environment.
apply_safe_cpu_flags()
apply_fast_compile_flags()

# One persistent compilation cache for the whole run, shared by the xdist workers, the CLI's
# subprocesses and the notebook kernels (they inherit these variables, which JAX reads at
# import): a program that several test modules, processes or notebooks compile is compiled once.
# Kept in .pytest_cache between local runs; a clean clone (CI) starts empty.
_CACHE_DIR = Path(__file__).resolve().parents[1] / ".pytest_cache" / "jax-compilation-cache"
os.environ.setdefault("ROTORJAX_CACHE_DIR", str(_CACHE_DIR))
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.environ["ROTORJAX_CACHE_DIR"])
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES", "0")

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)


@pytest.fixture(scope="module", autouse=True)
def _free_compiled_programs():
    """Drop every compiled program when a test module ends.

    Each XLA CPU executable keeps its code in memory mappings (a Hopf analysis of the Jeffcott
    rotor holds ~1800). A process may hold at most `vm.max_map_count` of them (65530 by
    default); a whole-suite run in one process passed that limit, and the next compilation died
    with a segmentation fault. Modules share compiled functions through their own fixtures, so
    clearing between modules costs nothing that a module reuses."""
    yield
    jax.clear_caches()
    gc.collect()


@pytest.hookimpl(tryfirst=True)  # before `-m` deselects by marker
def pytest_collection_modifyitems(config, items):
    """The notebooks (nbmake items, 1–2 min each) run in the whole suite only, as `slow` tests:
    `pytest -m "not slow"` is the quick loop."""
    for item in items:
        if item.path.suffix == ".ipynb":
            item.add_marker(pytest.mark.slow)
