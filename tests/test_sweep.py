"""Batch sweeps (`rotorjax.analysis.sweep`): sweep = loop, failure isolation, tables, charts."""

import json
import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest
from _jaxpr import callbacks
from _sweep_spy import CHUNK_SPY

import rotorjax as rj
import rotorjax.plot  # noqa: F401
from rotorjax.analysis import NORMAL_FORM_FAILED, sweep
from rotorjax.analysis._threshold import FOUND, NO_CROSSING

GRID = (8, 32)
C_B = 1.5e-4  # the preset's clearance [m]
UNIT = math.sqrt(9.80665 / C_B)  # Ω for Ω̄ = 1
RANGE = (0.3 * UNIT, 15.0 * UNIT)
N_SCAN = 24
# K̄ = 5 crosses from supercritical to subcritical in this Γ range; Γ = 0.2 is searched in a
# range far below its threshold, so it has no crossing (the impossible point).
GAMMAS = np.array([0.1, 0.2, 0.5, 1.5, 3.0])
IMPOSSIBLE = 1


def make(point):
    return rj.presets.jeffcott_from_groups(
        gamma=point["gamma"], stiffness_bar=point["stiffness_bar"], grid=GRID
    )


def _ranges():
    r = np.tile(np.asarray(RANGE), (len(GAMMAS), 1))
    r[IMPOSSIBLE] = (0.2 * UNIT, 0.5 * UNIT)
    return r


@pytest.fixture(scope="module")
def swept():
    params = {"gamma": jnp.asarray(GAMMAS), "stiffness_bar": jnp.full(len(GAMMAS), 5.0)}
    # chunk_size 2: three chunks, the last one padded.
    return sweep(make, params, _ranges(), n_scan=N_SCAN, chunk_size=2, progress=False)


@pytest.mark.slow  # ~88 s on a 2-core host (the quick loop stays short)
def test_sweep_equals_loop_and_isolates_failures(swept):
    """Every point equals a single `hopf` analysis of the same system (1e-10); the impossible
    point is marked and does not change the others."""
    r = swept
    assert r.status[IMPOSSIBLE] == NO_CROSSING
    assert "no Hopf crossing" in r.messages[IMPOSSIBLE]
    assert np.isnan(r.omega_th[IMPOSSIBLE]) and r.bifurcation_type[IMPOSSIBLE] == "none"
    ok = [i for i in range(len(GAMMAS)) if i != IMPOSSIBLE]
    assert np.all(r.status[ok] == FOUND), r.messages
    types = {r.bifurcation_type[i] for i in ok}
    assert types == {"supercritical", "subcritical"}  # the range crosses the change of type
    for i in ok:
        system = make({"gamma": jnp.asarray(GAMMAS[i]), "stiffness_bar": jnp.asarray(5.0)})
        h = rj.analysis.hopf(system, RANGE, n_scan=N_SCAN)
        for name, ref in (
            ("omega_th", h.omega_th),
            ("omega0", h.omega0),
            ("re_c1", jnp.real(h.c1)),
            ("l1", h.l1),
            ("mu2", h.mu2),
        ):
            np.testing.assert_allclose(getattr(r, name)[i], float(ref), rtol=1e-10, err_msg=name)
        np.testing.assert_allclose(r.omega_bar_th[i, 0], float(h.omega_th) / UNIT, rtol=1e-10)
        np.testing.assert_allclose(r.gamma[i], [GAMMAS[i]] * 2, rtol=1e-12)
        np.testing.assert_allclose(
            r.sommerfeld_o[i, 0], float(system.sommerfeld_o(h.omega_th)), rtol=1e-10
        )
        # The batched Hopf result of point i is point i's.
        hi = r.hopf_result(i)
        np.testing.assert_allclose(float(hi.omega_th), float(h.omega_th), rtol=1e-10)
    with pytest.raises(ValueError, match="no Hopf crossing"):
        r.hopf_result(IMPOSSIBLE)


def test_table_outputs(swept, tmp_path):
    import csv

    r = swept
    path = r.to_csv(tmp_path / "sweep.csv")
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == len(GAMMAS)
    assert float(rows[0]["gamma"]) == pytest.approx(GAMMAS[0])
    assert rows[IMPOSSIBLE]["omega_th"] == "" and rows[IMPOSSIBLE]["type"] == "none"
    doc = json.loads(r.to_json())
    assert doc[0]["type"] in ("supercritical", "subcritical")
    assert doc[IMPOSSIBLE]["omega_th"] is None
    assert NORMAL_FORM_FAILED not in set(r.status.tolist())


def test_charts(swept):
    from matplotlib.figure import Figure

    fig = rj.plot.threshold_chart([swept], ["K̄ = 5"], bearing="all")
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    # Drawn: the found points only, split by type (solid and dashed lines).
    styles = {ln.get_linestyle() for ln in fig.axes[0].lines if len(ln.get_xdata()) > 0}
    assert {"-", "--"} <= styles
    fig = rj.plot.whirl_ratio_chart(swept, x="gamma")
    assert len(fig.axes) == 1
    # Γ × K̄ is a (5 × 1) grid here: the map draws one row, with its colour bar.
    fig = rj.plot.stability_map(swept, "gamma", "stiffness_bar")
    assert len(fig.axes) == 2
    with pytest.raises(ValueError, match="not a sweep parameter"):
        rj.plot.stability_map(swept, "gamma", "preload")
    g = swept.params["gamma"].copy()
    g[1] = g[0]  # two points at one (Γ, K̄): not a grid
    bad = eqx.tree_at(lambda r: r.params, swept, {**swept.params, "gamma": g})
    with pytest.raises(ValueError, match="not a full grid"):
        rj.plot.stability_map(bad, "gamma", "stiffness_bar")


def test_bad_sweep_input():
    with pytest.raises(ValueError, match="different batch sizes"):
        sweep(make, {"gamma": jnp.ones(3), "stiffness_bar": jnp.ones(2)}, RANGE)
    with pytest.raises(ValueError, match="leading batch axis"):
        sweep(make, {"gamma": 0.5, "stiffness_bar": jnp.ones(2)}, RANGE)
    with pytest.raises(ValueError, match=r"omega_range\[0\].*0 < lo < hi"):
        sweep(make, {"gamma": jnp.ones(2), "stiffness_bar": jnp.ones(2)}, (5.0, 1.0))
    with pytest.raises(ValueError, match="shape"):
        sweep(make, {"gamma": jnp.ones(2), "stiffness_bar": jnp.ones(2)}, np.ones((3, 2)))
    with pytest.raises(ValueError, match="route"):
        sweep(make, {"gamma": jnp.ones(2), "stiffness_bar": jnp.ones(2)}, RANGE, route="x")
    with pytest.raises(ValueError, match="empty"):
        sweep(make, {"gamma": jnp.ones(0), "stiffness_bar": jnp.ones(0)}, RANGE)


# --------------------------------------------------------------------------------------------------
# Sharding over several devices (a subprocess: the device count is fixed when JAX starts)
# --------------------------------------------------------------------------------------------------

_SHARD_SCRIPT = r"""
import json, math
from rotorjax._xla import apply_fast_compile_flags, apply_safe_cpu_flags
apply_safe_cpu_flags(); apply_fast_compile_flags()
import jax
jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp, numpy as np
import rotorjax as rj
from rotorjax.analysis import sweep
from rotorjax.bearing import ShortBearing
# CHUNK_SPY

def make(point):
    return rj.presets.jeffcott_from_groups(
        gamma=point["gamma"], stiffness_bar=point["stiffness_bar"], bearing_type=ShortBearing,
        grid=None)

gammas = np.array([0.1, 0.2, 0.5, 1.5, 3.0, 0.3])
params = {"gamma": jnp.asarray(gammas), "stiffness_bar": jnp.full(6, 1.0)}
unit = math.sqrt(9.80665 / 1.5e-4)
ranges = np.tile([0.3 * unit, 15.0 * unit], (6, 1))
ranges[1] = (0.2 * unit, 0.5 * unit)  # no crossing: must stay isolated on its device
devs = jax.devices()
kw = dict(n_scan=24, chunk_size=4, progress=False)
a = sweep(make, params, ranges, **kw)  # all four devices: 4 points per chunk, 1 per device
sharded_on = list(spread)
b = sweep(make, params, ranges, devices=devs[:1], **kw)
out = {"n_devices": len(devs), "sharded_on": sharded_on}
for k in ("omega_th", "omega0", "re_c1", "l1", "mu2", "omega_bar_th", "sommerfeld_o", "status"):
    out[k] = [np.asarray(getattr(a, k)).tolist(), np.asarray(getattr(b, k)).tolist()]
print("RESULT " + json.dumps(out))
""".replace("# CHUNK_SPY\n", CHUNK_SPY)


@pytest.mark.slow
def test_sharded_sweep_equals_unsharded():
    """Under `--xla_force_host_platform_device_count=4` the sweep lays each chunk over the four
    devices (`shard_map`); its table equals the single-device sweep's point for point (relative
    1e-10; the no-crossing point is marked the same on both). The model has short bearings
    (`test_sharded_reynolds.py` shards finite-difference ones). Slow: two programs compile in a
    fresh process."""
    import os
    import subprocess
    import sys

    env = dict(os.environ)
    env["XLA_FLAGS"] = (
        env.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=4"
    ).strip()
    run = subprocess.run(
        [sys.executable, "-c", _SHARD_SCRIPT], env=env, capture_output=True, text=True, timeout=900
    )
    assert run.returncode == 0, run.stderr[-3000:]
    line = next(ln for ln in run.stdout.splitlines() if ln.startswith("RESULT "))
    out = json.loads(line[len("RESULT ") :])
    assert out["n_devices"] == 4 and out["sharded_on"] == [4, 4]  # 6 points in 2 chunks of 4
    sa, sb = (np.asarray(x) for x in out["status"])
    np.testing.assert_array_equal(sa, sb)
    assert sa[1] == NO_CROSSING and np.sum(sa == FOUND) == 5
    for k in ("omega_th", "omega0", "re_c1", "l1", "mu2", "omega_bar_th", "sommerfeld_o"):
        a, b = (np.asarray(x, dtype=float) for x in out[k])
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b), err_msg=k)
        ok = ~np.isnan(b)
        np.testing.assert_allclose(a[ok], b[ok], rtol=1e-10, err_msg=k)


def _short(point):
    b = rj.bearing.ShortBearing(
        radius=0.05, length=0.05, clearance=100e-6, viscosity=point["viscosity"]
    )
    return rj.presets.jeffcott(disk_mass=100.0, journal_mass=10.0, shaft_stiffness=5e7, bearing=b)


def test_invalid_point_is_reported_on_the_host():
    """A model check that fails at one point (a negative viscosity) is raised by `sweep` with the
    point and the check's own message; the compiled chunk carries the checks as a status, not as
    host callbacks (which the persistent compilation cache cannot keep)."""
    import jax

    from rotorjax.analysis._sweep import _chunk

    params = {"viscosity": jnp.asarray([0.02, -0.01])}
    with pytest.raises(
        ValueError,
        match=r"sweep: point 1 \(\{'viscosity': -0.01\}\): viscosity is invalid: must be > 0",
    ):
        sweep(_short, params, (50.0, 3000.0), progress=False, n_scan=8)
    ranges = jnp.tile(jnp.asarray([50.0, 3000.0]), (2, 1))
    program = lambda p, r: eqx.filter(_chunk(_short, p, r, 8, 2.0, "kuznetsov"), eqx.is_array)
    jaxpr = jax.make_jaxpr(program)(params, ranges)
    assert callbacks(jaxpr.jaxpr) == []
