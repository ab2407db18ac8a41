"""A stress test of thread safety: a sweep of a Reynolds-bearing model sharded over 2 and over 4
CPU host devices, under a multi-thread XLA pool, repeated 3 times, equals the single-device sweep
to 1e-12.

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
from _sweep_spy import CHUNK_SPY

from rotorjax.analysis._threshold import FOUND

_SCRIPT = r"""
import json, math, os, sys
import rotorjax as rj
threads = sys.argv[2]
if threads != "default":
    rj.configure_cpu(threads=int(threads))
import jax
jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp, numpy as np
from rotorjax.analysis import sweep
# CHUNK_SPY

def lemon(point):
    return rj.presets.jeffcott_from_groups(
        gamma=point["gamma"], stiffness_bar=point["stiffness_bar"], grid=(8, 32))

n = int(sys.argv[1])
params = {"gamma": jnp.asarray(np.linspace(0.2, 2.0, n)), "stiffness_bar": jnp.full(n, 1.0)}
unit = math.sqrt(9.80665 / 1.5e-4)
ranges = np.tile([0.3 * unit, 15.0 * unit], (n, 1))
devs = jax.devices()
kw = dict(n_scan=24, progress=False)
ref = sweep(lemon, params, ranges, devices=devs[:1], **kw)  # one vmapped chunk of n points
spread.clear()
runs = [sweep(lemon, params, ranges, **kw) for _ in range(3)]  # sharded over every device
names = [open(f"/proc/self/task/{t}/comm").read().strip() for t in os.listdir("/proc/self/task")]
out = {"n_devices": len(devs), "pool_threads": sum(x == "tf_XLAEigen" for x in names),
       "sharded_on": spread}
for k in ("omega_th", "omega0", "re_c1", "l1", "mu2", "status"):
    out[k] = [np.asarray(getattr(r, k)).tolist() for r in [ref] + runs]
print("RESULT " + json.dumps(out))
""".replace("# CHUNK_SPY\n", CHUNK_SPY)


@pytest.mark.slow
@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")
@pytest.mark.parametrize(
    "n_devices, n_points, threads",
    [
        # The configuration that hung with gtsv: 48 points on one of two host devices, XLA's
        # default pool (one thread per core); here also sharded over both.
        (2, 48, "default"),
        (4, 8, "4"),
    ],
)
def test_sharded_reynolds_sweep_equals_one_device(n_devices, n_points, threads):
    env = {k: v for k, v in os.environ.items() if k not in ("NPROC", "XLA_FLAGS")}
    env["XLA_FLAGS"] = f"--xla_force_host_platform_device_count={n_devices}"
    run = subprocess.run(
        [sys.executable, "-c", _SCRIPT, str(n_points), threads],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,  # a deadlock fails here instead of hanging the suite
    )
    assert run.returncode == 0, run.stderr[-3000:]
    line = next(ln for ln in run.stdout.splitlines() if ln.startswith("RESULT "))
    out = json.loads(line[len("RESULT ") :])
    assert out["n_devices"] == n_devices
    assert len(out["sharded_on"]) >= 3 and set(out["sharded_on"]) == {n_devices}
    assert out["pool_threads"] >= 2  # a multi-thread pool
    status = np.asarray(out["status"])
    assert (status == status[0]).all()
    assert np.sum(status[0] == FOUND) >= n_points - 1
    for k in ("omega_th", "omega0", "re_c1", "l1", "mu2"):
        ref, *runs = (np.asarray(x, dtype=float) for x in out[k])
        ok = ~np.isnan(ref)
        for r in runs:
            np.testing.assert_array_equal(np.isnan(r), ~ok, err_msg=k)
            err = np.abs(r[ok] - ref[ok]) / np.abs(ref[ok])
            assert err.max() <= 1e-12, (k, err.max())
