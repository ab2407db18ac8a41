"""The `rotorjax bearing` command: values, model files, errors, outputs."""

import json
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import rotorjax as rj
from rotorjax.cli import main
from rotorjax.model._bearing import RPM, default_bearing_spec, default_operating

B = rj.bearing
COARSE = ["--grid", "8x32"]


def run_json(capsys, *argv):
    assert main(["bearing", "--json", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def assert_matches(doc, bearing, load, omega):
    """The CLI's JSON equals `static_solution` called directly."""
    r = B.static_solution(bearing, load, omega)
    s, c = doc["static"], doc["coefficients"]
    np.testing.assert_allclose(s["eccentricity_ratio"], r.eccentricity_ratio, rtol=1e-9)
    np.testing.assert_allclose(np.deg2rad(s["attitude_angle_deg"]), r.attitude_angle, rtol=1e-9)
    np.testing.assert_allclose([s["x_m"], s["y_m"]], [r.x, r.y], rtol=1e-9)
    np.testing.assert_allclose(s["sommerfeld"], r.sommerfeld, rtol=1e-12)
    np.testing.assert_allclose(s["sommerfeld_o"], r.sommerfeld_o, rtol=1e-12)
    np.testing.assert_allclose(s["h_min_m"], r.h_min, rtol=1e-9)
    if r.p_max is None:
        assert s["p_max_Pa"] is None
    else:
        np.testing.assert_allclose(s["p_max_Pa"], r.p_max, rtol=1e-9)
    kbar, cbar = r.coefficients.normalised(load, omega, bearing.clearance)
    for key, ref in (
        ("K_N_per_m", r.coefficients.K),
        ("C_N_s_per_m", r.coefficients.C),
        ("K_bar", kbar),
        ("C_bar", cbar),
    ):
        got = [[c[key]["xx"], c[key]["xy"]], [c[key]["yx"], c[key]["yy"]]]
        np.testing.assert_allclose(got, ref, rtol=1e-8, atol=1e-12 * float(np.max(np.abs(ref))))


def test_default_bearing_json(capsys):
    doc = run_json(capsys)
    spec, op = default_bearing_spec(), default_operating()
    assert doc["bearing"]["type"] == "lemon" and doc["bearing"]["grid"] == [16, 64]
    np.testing.assert_allclose(doc["operating"]["speed_rpm"], 3000.0)
    assert_matches(doc, spec.build(), op.load, op.omega)
    assert 0.0 < doc["static"]["eccentricity_ratio"] < 1.0
    assert doc["static"]["residual"] < 1e-10


def test_table_output(capsys):
    assert main(["bearing", "--type", "short", "--load", "5000", "--omega", "200"]) == 0
    out = capsys.readouterr().out
    for text in ("eccentricity ratio", "attitude angle", "h_min", "K_xy", "C_yy", "N·s/m", "µm"):
        assert text in out


def test_flags_build_each_type(capsys):
    doc = run_json(
        capsys,
        "--type",
        "plain",
        "--grooves",
        "90,270",
        "--groove-width",
        "20",
        "--radius",
        "0.05",
        "--length",
        "0.04",
        "--clearance",
        "80e-6",
        "--viscosity",
        "0.03",
        "--load",
        "4000",
        "--speed",
        "6000",
        *COARSE,
    )
    bearing = B.PlainBearing(
        radius=0.05,
        length=0.04,
        clearance=80e-6,
        viscosity=0.03,
        grooves=np.deg2rad([90.0, 270.0]),
        groove_width=math.radians(20.0),
        grid=(8, 32),
    )
    assert_matches(doc, bearing, 4000.0, 6000.0 * RPM)


def test_toml_with_flag_override(capsys, tmp_path):
    model = tmp_path / "m.toml"
    model.write_text(
        textwrap.dedent("""
        [bearing]
        type = "offset"
        radius = 0.08
        length = 0.06
        clearance = 120e-6
        viscosity = 0.025
        preload = 0.3
        offset = 20e-6
        pads = [[15, 165], [195, 345]]
        grid = [8, 32]

        [operating]
        load = 5e3
        omega = 250.0

        [rotor]  # other verbs' tables are left alone
        mass = 1.0
    """)
    )
    doc = run_json(capsys, str(model), "--preload", "0.4", "--speed", "3600")
    bearing = B.OffsetHalvesBearing(
        radius=0.08,
        length=0.06,
        clearance=120e-6,
        viscosity=0.025,
        preload=0.4,
        offset=20e-6,
        pads=np.deg2rad([[15.0, 165.0], [195.0, 345.0]]),
        grid=(8, 32),
    )
    assert doc["bearing"]["preload"] == 0.4
    assert_matches(doc, bearing, 5e3, 3600 * RPM)


def test_example_model_is_the_default(capsys):
    doc = run_json(capsys, "examples/bearing_lemon.toml", *COARSE)
    ref = run_json(capsys, *COARSE)
    assert doc["bearing"] == ref["bearing"] and doc["operating"] == ref["operating"]
    assert doc["static"] == ref["static"]


BAD = [
    (["--radius", "-0.1"], "--radius", "-0.1", "> 0"),
    (["--viscosity", "abc"], "--viscosity", "abc", "> 0"),
    (["--clearance", "0.15"], "--clearance", "0.15", "< 0.05·radius"),
    (["--preload", "1.2"], "--preload", "1.2", "[0, 1)"),
    (["--grid", "16"], "--grid", "16", "n_axial >= 2"),
    (["--grid", "1x64"], "--grid", "1x64", "n_axial >= 2"),
    (["--pads", "10:170,150:350"], "--pads", "10:170,150:350", "overlap"),
    (["--pads", "170:10"], "--pads", "170:10", "end > start"),
    (["--type", "plain", "--preload", "0.3"], "--preload", "plain", "applies to lemon, offset"),
    (["--type", "offset", "--offset", "2e-4"], "--offset", "2e-4", "|offset| < c_b"),
    (["--type", "offset"], "offset", "--offset", "required"),
    (["--type", "partial", "--pads", "10:170,190:350"], "--pads", "10:170,190:350", "exactly one"),
    (["--type", "foo"], "--type", "foo", "choose from"),
    (["--load", "0"], "--load", "0", "> 0"),
    (["--speed", "-3000"], "--speed", "-3000", "> 0"),
    (["--speed", "3000", "--omega", "100"], "--speed", "--omega", "disagree"),
]


@pytest.mark.parametrize(("argv", "name", "value", "rule"), BAD, ids=[" ".join(b[0]) for b in BAD])
def test_bad_flags_exit_2(capsys, argv, name, value, rule):
    assert main(["bearing", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert name in err and value in err and rule in err


@pytest.mark.parametrize(
    ("text", "where", "rule"),
    [
        ('[bearing]\nradius = "big"\n', "m.toml: bearing.radius", "> 0"),
        ("[bearing]\npreload = -0.1\n", "m.toml: bearing.preload", "[0, 1)"),
        ("[bearing]\npads = [[10, 170, 5]]\n", "m.toml: bearing.pads", "start:end"),
        ("[bearing]\nradiu = 0.1\n", "m.toml: bearing.radiu", "valid keys"),
        ("[operating]\nload = 1e4\n", "m.toml", "no [bearing] table"),
        ("[bearing]\nradius = = 1\n", "m.toml", "not valid TOML"),
        ("[bearing]\ntype = 'oval'\n", "m.toml: bearing.type", "one of plain"),
    ],
)
def test_bad_model_file_exit_2(capsys, tmp_path, text, where, rule):
    model = tmp_path / "m.toml"
    model.write_text(text)
    assert main(["bearing", str(model)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and where in err and rule in err


def test_missing_model_file(capsys, tmp_path):
    assert main(["bearing", str(tmp_path / "nope.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_subprocess_module_and_script(capsys):
    """`python -m rotorjax.cli` works end to end, float64 on, and agrees with the in-process run."""
    argv = ["bearing", "--json", "--type", "short", "--load", "8000", "--speed", "4000"]
    proc = subprocess.run(
        [sys.executable, "-m", "rotorjax.cli", *argv], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc == run_json(capsys, *argv[2:])
    bad = subprocess.run(
        [sys.executable, "-m", "rotorjax.cli", "bearing", "--length", "-2"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and "--length = -2 is invalid" in bad.stderr
    assert "Traceback" not in bad.stderr
