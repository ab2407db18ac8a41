"""`rotorjax sweep MODEL.toml --vary ...`: the grid of model files, the stacked systems, the table,
the chart and the errors."""

import csv
import json
import math
from pathlib import Path

import equinox as eqx
import jax
import matplotlib.image
import numpy as np
import pytest

from rotorjax import _programs
from rotorjax.analysis._sweep import _chunk
from rotorjax.cli import main
from rotorjax.cli._sweep_cmd import LEAVES, build_points, parse_vary, stack_systems
from rotorjax.model._bearing import RPM, load_toml

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
GROUPS = (EXAMPLES / "jeffcott_groups.toml").read_text(encoding="utf-8")
"""The demo's model in the groups form (lemon bore, 8×32)."""

ROTOR = """\
[model]
kind = "rotor"

[[segment]]
length = 0.25
outer_diameter = 0.1
count = 4

[[disk]]
node = 2
mass = 300.0
diametral_inertia = 6.0
polar_inertia = 12.0

[[bearing]]
node = 0
type = "short"
radius = 0.05
length = 0.05
clearance = 100e-6
viscosity = 0.02

[[bearing]]
node = 4
type = "short"
radius = 0.05
length = 0.05
clearance = 100e-6
viscosity = 0.02

[analysis]
speed_range = [1000, 20000]
"""


@pytest.fixture
def groups(tmp_path):
    path = tmp_path / "groups.toml"
    path.write_text(GROUPS)
    return path


def test_vary_grid_first_field_fastest(groups):
    vary = parse_vary("gamma=0.1:1:3,stiffness_bar=1:5:2", log=True)
    assert [f for f, _ in vary] == ["jeffcott.gamma", "jeffcott.stiffness_bar"]
    np.testing.assert_allclose(vary[0][1], [0.1, math.sqrt(0.1), 1.0], rtol=1e-12)
    np.testing.assert_allclose(vary[1][1], [1.0, 5.0], rtol=1e-12)
    np.testing.assert_allclose(parse_vary("bearing.viscosity=1:3:3", log=False)[0][1], [1, 2, 3])
    p, data = load_toml(groups)
    points, models = build_points(data, vary, "groups.toml: ", str(p))
    assert [(pt["jeffcott.gamma"], pt["jeffcott.stiffness_bar"]) for pt in points] == [
        (g, k) for k in vary[1][1] for g in vary[0][1]
    ]
    assert data["jeffcott"]["gamma"] == 0.5  # the file's table is not edited


def _row(leaves, i):
    return {LEAVES: tuple(x[i] for x in leaves)}


def test_stacked_systems_unstack_to_each_point(groups, tmp_path):
    """`make` of point i's rows of the stacked leaves is exactly the system the reader builds for
    point i, for the groups form and for a TTMM rotor whose every bearing is set. `make` holds no
    arrays (a partial over the structure), so the sweep's program can be keyed for the store."""
    p, data = load_toml(groups)
    vary = parse_vary("gamma=0.1:1:3,stiffness_bar=1:5:2", log=True)
    points, models = build_points(data, vary, "", str(p))
    make, leaves = stack_systems(models, [f for f, _ in vary])
    assert all(x.shape[0] == len(models) for x in leaves)
    for i, m in enumerate(models):
        assert eqx.tree_equal(make(_row(leaves, i)), m.system, typematch=False)
    assert not eqx.tree_equal(make(_row(leaves, 0)), models[1].system, typematch=False)
    assert not any(eqx.is_array(x) for x in jax.tree_util.tree_leaves(make.keywords))
    args = (make, {LEAVES: leaves}, np.ones((len(models), 2)), 24, 0.6, "kuznetsov", None)
    assert _programs._key(_chunk, args, {}) is not None

    path = tmp_path / "rotor.toml"
    path.write_text(ROTOR)
    p, data = load_toml(path)
    vary = parse_vary("bearing.viscosity=0.01:0.03:3", log=False)
    points, models = build_points(data, vary, "", str(p))
    make, leaves = stack_systems(models, ["bearing.viscosity"])
    for i, m in enumerate(models):
        s = make(_row(leaves, i))
        assert [float(b.viscosity) for b in s.bearings] == [points[i]["bearing.viscosity"]] * 2
        assert eqx.tree_equal(s, m.system, typematch=False)
    vary = parse_vary("bearing[1].viscosity=0.01:0.03:2", log=False)
    _, models = build_points(data, vary, "", str(p))
    make, leaves = stack_systems(models, ["bearing[1].viscosity"])
    assert [float(b.viscosity) for b in make(_row(leaves, 1)).bearings] == [0.02, 0.03]


@pytest.mark.parametrize(
    "vary, needle",
    [
        ("gamma", "must be FIELD=LO:HI:N"),
        ("gamma=1:2", "must be LO:HI:N"),
        ("gamma=a:2:3", "--vary gamma LO = 'a' is invalid: must be a number"),
        ("gamma=1:2:0", "N = 0 is invalid: must be an integer >= 1"),
        ("gamma=2:1:3", "must have LO < HI"),
        ("gamma=0:1:3", "with --log: LO and HI must be > 0"),
        ("gamma=1:2:2,Γ=1:2:2", "is given twice"),
        ("viscosity=1:2:2", "a field is TABLE.KEY"),
        ("pedestal.mass_x=1:2:2", "has no [pedestal] table"),
        ("bearing.grid=8:16:2", "sets the model's structure"),
        ("bearing.clearance=-1e-4:1e-4:2", "at bearing.clearance = -0.0001: groups.toml: bearing"),
        ("jeffcott.nonsense=1:2:2", "jeffcott.nonsense is not a known key"),
    ],
)
def test_bad_vary_is_one_clear_line(groups, capsys, vary, needle):
    log = ["--log"] if "--log" in needle else []
    assert main(["sweep", str(groups), "--vary", vary, *log]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("rotorjax sweep: error: ") and "\n" not in err
    assert needle in err, err


def test_bad_range_and_chunk(groups, capsys):
    assert main(["sweep", str(groups), "--vary", "gamma=0.1:1:2", "--range", "5:1"]) == 2
    assert "--range '5:1' is invalid: must have 0 < LO < HI [rpm]" in capsys.readouterr().err
    assert main(["sweep", str(groups), "--vary", "gamma=0.1:1:2", "--chunk", "0"]) == 2
    assert "--chunk = 0 is invalid" in capsys.readouterr().err


@pytest.mark.slow
def test_sweep_command_table_chart_and_verdict(groups, tmp_path, capsys):
    """Two points of the demo's design line (K̄ = 5, 8×32): the table, JSON and chart files; the
    Ω_th of each row equals `hopf` on the same system; the demo's point Γ = 0.1 is hard."""
    from rotorjax.analysis import hopf
    from rotorjax.presets import jeffcott_from_groups

    out = tmp_path / "out"
    argv = ["sweep", str(groups), "--vary", "gamma=0.1:0.3:2,stiffness_bar=5:5:1", "--verdict"]
    assert main([*argv, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "hard" in printed and "Ω_jump/Ω_th" in printed
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    doc = json.loads((out / "sweep.json").read_text())
    assert len(rows) == doc["points"] == 2 and doc["found"] == 2
    assert {"jeffcott.gamma", "omega_th", "type", "outcome", "omega_jump"} <= set(rows[0])
    img = matplotlib.image.imread(out / "sweep.png")
    assert img.shape[0] > 200 and np.ptp(img[..., :3]) > 0.5
    s = jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    h = hopf(s, (1000 * RPM, 40000 * RPM))
    np.testing.assert_allclose(float(rows[0]["omega_th"]), float(h.omega_th), rtol=1e-9)
    assert rows[0]["outcome"] == "hard"
    assert 1 < float(rows[0]["omega_jump"]) / float(rows[0]["omega_th"]) < 1.05
