"""Batch sweeps (`rotorjax.analysis.sweep`): sweep = loop, failure isolation, tables, charts."""

import json
import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest
from _jaxpr import callbacks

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


# Sharding over several devices: tests/test_sharded_reynolds.py.


def _short(point):
    b = rj.bearing.ShortBearing(
        radius=0.05, length=0.05, clearance=100e-6, viscosity=point["viscosity"]
    )
    return rj.presets.jeffcott(disk_mass=100.0, journal_mass=10.0, shaft_stiffness=5e7, bearing=b)


@pytest.mark.slow  # ~83 s on a 2-core host (the quick loop stays short)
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
