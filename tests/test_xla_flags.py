"""`import rotorjax` sets jaxlib's deadlock-avoiding CPU flags, and leaves a user's own alone."""

import os
import subprocess
import sys

from rotorjax._xla import SAFE_CPU_FLAGS

PRINT_FLAGS = "import os, rotorjax; print(os.environ.get('XLA_FLAGS', ''))"


def _flags_after_import(xla_flags):
    env = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"}
    if xla_flags is not None:
        env["XLA_FLAGS"] = xla_flags
    out = subprocess.run(
        [sys.executable, "-c", PRINT_FLAGS], env=env, capture_output=True, text=True, check=True
    )
    return out.stdout.strip().split()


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
