"""`import rotorjax` sets jaxlib's deadlock-avoiding CPU flags and environment, and leaves a
user's own alone."""

import os
import subprocess
import sys

import pytest

from rotorjax._xla import SAFE_CPU_ENV, SAFE_CPU_FLAGS

PRINT_FLAGS = "import os, rotorjax; print(os.environ.get('XLA_FLAGS', ''))"


def _run(script, name, value):
    """stdout of `script` in a fresh interpreter whose environment variable `name` is `value`
    (unset for None)."""
    env = {k: v for k, v in os.environ.items() if k != name}
    if value is not None:
        env[name] = value
    out = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
    )
    return out.stdout.strip()


def _flags_after_import(xla_flags):
    return _run(PRINT_FLAGS, "XLA_FLAGS", xla_flags).split()


def test_import_sets_the_safe_cpu_flags():
    assert _flags_after_import(None) == SAFE_CPU_FLAGS.split()
    # other flags are kept, the safe ones appended
    assert _flags_after_import("--xla_dump_to=/tmp/x") == [
        "--xla_dump_to=/tmp/x",
        *SAFE_CPU_FLAGS.split(),
    ]


def test_import_leaves_a_users_own_setting_alone():
    own = "--xla_cpu_multi_thread_eigen=true"
    assert _flags_after_import(own) == [own]


PRINT_NPROC = "import os, rotorjax; print(os.environ.get('NPROC', '<unset>'))"

# Counts the threads of XLA's CPU intra-op pool ("tf_XLAEigen", as gdb and /proc name them) once
# the CPU client exists.
COUNT_POOL_THREADS = """
import os, rotorjax, jax.numpy as jnp
jnp.ones(3).block_until_ready()
names = [open(f"/proc/self/task/{t}/comm").read().strip() for t in os.listdir("/proc/self/task")]
print(sum(n == "tf_XLAEigen" for n in names))
"""


def test_import_sets_a_one_thread_pool_unless_the_user_set_nproc():
    assert SAFE_CPU_ENV == {"NPROC": "1"}
    assert _run(PRINT_NPROC, "NPROC", None) == "1"
    assert _run(PRINT_NPROC, "NPROC", "3") == "3"


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")
def test_the_cpu_client_has_one_intra_op_thread():
    """The deadlock needs ≥ 2 pool threads (jaxlib's gtsv fans its batch out only then), so check
    the effect, not just the variable: one pool thread by default, and `NPROC` is what sizes it."""
    assert _run(COUNT_POOL_THREADS, "NPROC", None) == "1"
    assert _run(COUNT_POOL_THREADS, "NPROC", "2") == "2"
