"""A stress test of thread safety: a sweep of a Reynolds-bearing model sharded over 2 and over 4
CPU host devices, under a multi-thread XLA pool, repeated 3 times, equals the single-device sweep
to 1e-12, point for point (a padded last chunk and a point without a crossing included).

jaxlib's batched LAPACK tridiagonal solve (gtsv) deadlocked exactly this kind of run (two host
devices inside it at once, each blocking a pool thread on work queued behind the other). The
Reynolds films use the pure-JAX kernel of `rotorjax/bearing/_tridiagonal.py`, so `sweep` shards
such models like any other (gtsv hung on the first run, 2 times out of 2, so three
repeats keep the check while halving its cost). Each case runs in a fresh process (the device count and the pool
size are fixed when JAX starts its backend). Slow: about 1.5–3 minutes per case on 2 cores."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from rotorjax._xla import FAST_COMPILE_FLAGS
from rotorjax.analysis._threshold import FOUND, NO_CROSSING

_SCRIPT = r"""
import json, math, os, sys
import rotorjax as rj
threads = sys.argv[2]
if threads != "default":
    rj.configure_cpu(threads=int(threads))
import equinox as eqx, jax
jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp, numpy as np
from rotorjax.analysis import sweep
import rotorjax.analysis._sweep as _sweep

# a spy on the sweep's chunks: `spread` lists the number of devices each chunk's outputs lie on
chunk, spread = _sweep._chunk, []

def spy(*args, **kw):
    out = chunk(*args, **kw)
    spread.append(len(jax.tree_util.tree_leaves(eqx.filter(out, eqx.is_array))[0].sharding.device_set))
    return out

_sweep._chunk = spy

def lemon(point):
    return rj.presets.jeffcott_from_groups(
        gamma=point["gamma"], stiffness_bar=point["stiffness_bar"], grid=(8, 32))

n = int(sys.argv[1])
chunk_size = None if sys.argv[3] == "all" else int(sys.argv[3])
impossible = int(sys.argv[4])
params = {"gamma": jnp.asarray(np.linspace(0.2, 2.0, n)), "stiffness_bar": jnp.full(n, 1.0)}
unit = math.sqrt(9.80665 / 1.5e-4)
ranges = np.tile([0.3 * unit, 15.0 * unit], (n, 1))
if impossible >= 0:
    ranges[impossible] = (0.2 * unit, 0.5 * unit)  # no crossing: must stay isolated on its device
devs = jax.devices()
kw = dict(n_scan=24, chunk_size=chunk_size, progress=False)
ref = sweep(lemon, params, ranges, devices=devs[:1], **kw)  # on one device
spread.clear()
runs = [sweep(lemon, params, ranges, **kw) for _ in range(3)]  # sharded over every device
names = [open(f"/proc/self/task/{t}/comm").read().strip() for t in os.listdir("/proc/self/task")]
out = {"n_devices": len(devs), "pool_threads": sum(x == "tf_XLAEigen" for x in names),
       "sharded_on": spread}
for k in FIELDS + ("status",):
    out[k] = [np.asarray(getattr(r, k)).tolist() for r in [ref] + runs]
print("RESULT " + json.dumps(out))
"""

FIELDS = ("omega_th", "omega0", "re_c1", "l1", "mu2", "omega_bar_th", "sommerfeld_o")
_SCRIPT = f"FIELDS = {FIELDS!r}\n" + _SCRIPT


@pytest.mark.slow
@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")
@pytest.mark.parametrize(
    "n_devices, n_points, threads, chunk, impossible",
    [
        # The configuration that hung with gtsv: 48 points on one of two host devices, XLA's
        # default pool (one thread per core); here also sharded over both.
        (2, 48, "default", "all", -1),
        # Four devices on a 4-thread pool, 6 points in chunks of 4 (the last chunk padded), one
        # point searched far below its threshold: its "no crossing" stays on its own device.
        (4, 6, "4", "4", 1),
    ],
)
def test_sharded_reynolds_sweep_equals_one_device(n_devices, n_points, threads, chunk, impossible):
    env = {k: v for k, v in os.environ.items() if k not in ("NPROC", "XLA_FLAGS")}
    # The forced devices, and the suite's fast-compile flags (LLVM's passes: the threading, which
    # this test is about, is XLA's default whatever they say).
    env["XLA_FLAGS"] = f"--xla_force_host_platform_device_count={n_devices} {FAST_COMPILE_FLAGS}"
    run = subprocess.run(
        [sys.executable, "-c", _SCRIPT, str(n_points), threads, chunk, str(impossible)],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,  # a deadlock fails here instead of hanging the suite
    )
    assert run.returncode == 0, run.stderr[-3000:]
    line = next(ln for ln in run.stdout.splitlines() if ln.startswith("RESULT "))
    out = json.loads(line[len("RESULT ") :])
    assert out["n_devices"] == n_devices
    spread = out["sharded_on"]  # every chunk of the 3 runs lies on every device
    assert len(spread) >= 3 and len(spread) % 3 == 0 and set(spread) == {n_devices}
    assert out["pool_threads"] >= 2  # a multi-thread pool
    status = np.asarray(out["status"])
    assert (status == status[0]).all()
    if impossible >= 0:
        assert status[0][impossible] == NO_CROSSING
        assert np.all(np.delete(status[0], impossible) == FOUND)
    else:
        assert np.sum(status[0] == FOUND) >= n_points - 1
    for k in FIELDS:
        ref, *runs = (np.asarray(x, dtype=float) for x in out[k])
        ok = ~np.isnan(ref)
        for r in runs:
            np.testing.assert_array_equal(np.isnan(r), ~ok, err_msg=k)
            err = np.abs(r[ok] - ref[ok]) / np.abs(ref[ok])
            assert err.max() <= 1e-12, (k, err.max())
