"""`import rotorjax` leaves the process alone (no environment variable, no XLA flag, no jax
config); `rotorjax.configure_cpu` sets the fast-compile flags and the intra-op thread count on
request, and leaves a user's own settings alone."""

import json
import os
import subprocess
import sys

import pytest

import rotorjax
from rotorjax._xla import FAST_COMPILE_FLAGS

# What the test process itself set (conftest.py) is not what a user's process has.
CONFIGURED = ("XLA_FLAGS", "NPROC")


def _run(script, **env_vars):
    """stdout of `script` in a fresh interpreter, without the test process's XLA settings, plus
    `env_vars` (a value of None leaves that variable unset)."""
    env = {k: v for k, v in os.environ.items() if k not in CONFIGURED}
    env.update({k: v for k, v in env_vars.items() if v is not None})
    out = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
    )
    return out.stdout.strip()


# The environment and every jax config value, before and after `import rotorjax` (jax imported
# first, so that its own import-time settings are in "before").
SNAPSHOT = """
import json, os, jax
def snap():
    return dict(env=dict(os.environ), config={k: repr(v) for k, v in jax.config.values.items()})
before = snap()
import rotorjax, rotorjax.bearing, rotorjax.analysis, rotorjax.presets
print(json.dumps([before, snap()]))
"""


@pytest.mark.parametrize("xla_flags", [None, "--xla_dump_to=/tmp/x"])
def test_import_changes_nothing_in_the_process(xla_flags):
    before, after = json.loads(_run(SNAPSHOT, XLA_FLAGS=xla_flags))
    assert after["env"] == before["env"]
    assert after["config"] == before["config"]
    assert "NPROC" not in after["env"]
    assert after["env"].get("XLA_FLAGS") == xla_flags


# Counts the threads of XLA's CPU intra-op pool ("tf_XLAEigen", as gdb and /proc name them) once
# the CPU client exists.
COUNT_POOL_THREADS = """
import os, sys, rotorjax
if len(sys.argv) > 1:
    rotorjax.configure_cpu(threads=int(sys.argv[1]))
import jax.numpy as jnp
jnp.ones(3).block_until_ready()
names = [open(f"/proc/self/task/{t}/comm").read().strip() for t in os.listdir("/proc/self/task")]
print(sum(n == "tf_XLAEigen" for n in names))
"""


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")
def test_the_pool_is_xlas_default_unless_configured():
    """The effect, not just the variable: after `import rotorjax` the pool has XLA's default
    size (as without rotorjax); `configure_cpu(threads=n)` before JAX starts makes it n."""
    default = _run(COUNT_POOL_THREADS.replace("import os, sys, rotorjax", "import os, sys"))
    assert _run(COUNT_POOL_THREADS) == default
    for n in (1, 3):
        script = f"import sys; sys.argv.append('{n}')\n" + COUNT_POOL_THREADS
        assert _run(script) == str(n)


SAFE_FLAGS = """
import json, os
from rotorjax._xla import apply_safe_cpu_flags
apply_safe_cpu_flags(one_thread_pool={arg})
print(json.dumps([os.environ.get("XLA_FLAGS", ""), os.environ.get("NPROC")]))
"""


def test_the_clis_safe_flags_keep_xlas_default_pool():
    """The CLI serialises XLA's scheduling but keeps the default pool (the demo's transients run
    side by side in threads, which a one-thread pool would queue); the suite takes one thread."""
    from rotorjax._xla import SAFE_CPU_FLAGS

    for one_thread_pool, nproc in ((False, None), (True, "1")):
        flags, got = json.loads(_run(SAFE_FLAGS.format(arg=one_thread_pool)))
        assert flags.split() == SAFE_CPU_FLAGS.split()
        assert got == nproc


PRINT_AFTER_CONFIGURE = """
import json, os, rotorjax
rotorjax.configure_cpu({arg})
print(json.dumps([os.environ.get("XLA_FLAGS", ""), os.environ.get("NPROC")]))
"""


def test_configure_cpu_sets_the_fast_compile_flags_and_threads():
    flags, nproc = json.loads(_run(PRINT_AFTER_CONFIGURE.format(arg="")))
    assert flags.split() == FAST_COMPILE_FLAGS.split()
    assert nproc is None
    # other flags are kept, the fast ones appended; the thread count is set
    flags, nproc = json.loads(
        _run(PRINT_AFTER_CONFIGURE.format(arg="threads=2"), XLA_FLAGS="--xla_dump_to=/tmp/x")
    )
    assert flags.split() == ["--xla_dump_to=/tmp/x", *FAST_COMPILE_FLAGS.split()]
    assert nproc == "2"


def test_configure_cpu_leaves_a_users_own_setting_alone():
    own = "--xla_backend_optimization_level=3"
    flags, _ = json.loads(_run(PRINT_AFTER_CONFIGURE.format(arg=""), XLA_FLAGS=own))
    assert flags == own


@pytest.mark.parametrize("bad", [0, -2, 1.5, "4", True])
def test_configure_cpu_rejects_a_bad_thread_count(bad):
    nproc = os.environ.get("NPROC")
    with pytest.raises(ValueError, match="threads = .* is invalid"):
        rotorjax.configure_cpu(threads=bad)
    assert os.environ.get("NPROC") == nproc


def test_fusion_emitter_flag_is_known_to_this_jaxlib():
    """XLA ends the process at its first computation on a flag it does not know, so the fusion
    emitter flag is applied only on the jaxlib releases listed in `_EMITTER_FLAG_JAXLIB`. On any
    other jaxlib this fails: check there whether XLA still takes the flag (and whether it still
    saves compile time), then list the release."""
    from rotorjax import _xla

    release = _xla._jaxlib_release()
    assert release in _xla._EMITTER_FLAG_JAXLIB, (
        f"jaxlib {release}: check {_xla._EMITTER_FLAG} on it and list it in _EMITTER_FLAG_JAXLIB"
    )
    assert _xla._EMITTER_FLAG in FAST_COMPILE_FLAGS.split()
    script = "import jax, jax.numpy as jnp; print(float(jax.jit(lambda x: jnp.sin(x) + 1)(0.5)))"
    assert float(_run(script, XLA_FLAGS=FAST_COMPILE_FLAGS)) == pytest.approx(1.479425538604203)
