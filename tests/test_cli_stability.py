"""`rotorjax stability` on the example models: JSON equal to the library, the Campbell PNG, errors."""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from rotorjax import analysis
from rotorjax.cli import main
from rotorjax.cli._stability_cmd import _no_async_dispatch, whirl
from rotorjax.model._bearing import RPM
from rotorjax.model._system import read_system_model

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run_json(capsys, *argv):
    assert main(["stability", "--json", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def assert_matches_library(doc, path, n_modes):
    """The CLI's numbers equal the library called directly on the same model."""
    _no_async_dispatch()  # as the CLI does: async CPU dispatch was seen to stall TTMM solves
    model = read_system_model(path)
    s, a = model.system, model.analysis
    eq = analysis.equilibrium(s, a.omega)
    st = analysis.linear_stability(s, a.omega, equilibrium_result=eq)
    th = analysis.threshold_speed(s, omega_range=a.omega_range, throw=False)

    e = doc["equilibrium"]
    assert e["converged"] and e["residual"] < 1e-8
    rel = s.journal_relative(eq.q)
    for j in e["journals"]:
        k = j["bearing"]
        np.testing.assert_allclose(j["eccentricity_ratio"], eq.eccentricity[k], rtol=1e-9)
        np.testing.assert_allclose([j["x_m"], j["y_m"]], [rel[k][0], rel[k][1]], rtol=1e-9)
        assert 0.0 < j["eccentricity_ratio"] < 1.0 / (1.0 - 0.5)  # inside the lemon bore

    lam = np.asarray(st.modes.eigenvalues)
    osc = np.where((lam.imag > 0) & (lam.imag < 2.0 * a.omega_range[1]))[0][:n_modes]
    assert len(doc["modes"]) == len(osc) == n_modes
    for row, j in zip(doc["modes"], osc, strict=True):
        np.testing.assert_allclose(
            row["eigenvalue_real_1_per_s"], lam[j].real, rtol=1e-7, atol=1e-9
        )
        np.testing.assert_allclose(row["frequency_Hz"], lam[j].imag / (2 * math.pi), rtol=1e-9)
        np.testing.assert_allclose(row["frequency_rpm"], lam[j].imag / RPM, rtol=1e-9)
        np.testing.assert_allclose(
            row["damping_ratio"], st.modes.damping_ratio[j], rtol=1e-7, atol=1e-12
        )
        np.testing.assert_allclose(
            row["log_decrement"], st.modes.log_decrement[j], rtol=1e-7, atol=1e-12
        )
        assert (
            row["whirl"] in ("forward", "backward") and -1 - 1e-9 <= row["whirl_index"] <= 1 + 1e-9
        )

    t = doc["threshold"]
    assert bool(th.found) and t["found"], t["message"]  # both examples cross in their range
    np.testing.assert_allclose(t["omega_th_rad_s"], th.omega_th, rtol=1e-9)
    np.testing.assert_allclose(t["omega0_rad_s"], th.omega0, rtol=1e-9)
    np.testing.assert_allclose(t["whirl_ratio"], th.whirl_ratio, rtol=1e-9)
    lo, hi = a.omega_range
    assert lo < t["omega_th_rad_s"] < hi
    np.testing.assert_allclose(t["speed_th_rpm"] * RPM, t["omega_th_rad_s"], rtol=1e-12)


@pytest.mark.slow  # ~65 s on a 2-core host (the quick loop stays short)
def test_jeffcott_example_json_and_campbell(capsys, tmp_path):
    png = tmp_path / "campbell.png"
    doc = run_json(capsys, str(EXAMPLES / "jeffcott.toml"), "--modes", "2", "--campbell", str(png))
    assert doc["model"]["kind"] == "jeffcott" and doc["model"]["n_states"] == 8
    np.testing.assert_allclose(doc["analysis"]["speed_rpm"], 3000.0)
    assert_matches_library(doc, EXAMPLES / "jeffcott.toml", 2)
    img = matplotlib.image.imread(png)
    assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 300
    assert doc["campbell"]["file"] == str(png)


@pytest.mark.slow
def test_rotor_example_json():
    # In a subprocess with a time limit: with JAX's asynchronous CPU dispatch, `threshold_speed`
    # on a RotorBearingSystem was seen to stall inside its jitted solve (the CLI now dispatches
    # synchronously), and so it did when jaxlib's gtsv deadlocked a 2-thread XLA pool. The CLI
    # keeps XLA's default pool (see rotorjax/_xla.py), so NPROC, which the suite sets, is dropped
    # here: the CLI runs as a user's does. A stall fails the test rather than hanging the suite.
    env = {k: v for k, v in os.environ.items() if k != "NPROC"}
    try:
        proc = subprocess.run(
            [
                sys.executable,
                "-m",
                "rotorjax.cli",
                "stability",
                str(EXAMPLES / "rotor.toml"),
                "--json",
                "--modes",
                "3",
            ],
            capture_output=True,
            text=True,
            timeout=300,
            env=env,
        )
    except subprocess.TimeoutExpired:
        pytest.fail("threshold_speed on the TTMM rotor did not finish in 300 s (a stall)")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["model"]["kind"] == "rotor" and len(doc["equilibrium"]["journals"]) == 2
    assert [b["node"] for b in doc["model"]["bearings"]] == [1, 7]
    assert_matches_library(doc, EXAMPLES / "rotor.toml", 3)


def test_whirl_direction_of_a_circular_orbit():
    model = read_system_model(EXAMPLES / "jeffcott.toml")
    idx = model.system.index
    v = np.zeros(model.system.n_states, complex)
    jx, _, jy, _ = idx.journal(0)
    v[jx], v[jy] = 1.0, -1j  # x = cos ωt, y = sin ωt: turning from +x towards +y
    assert whirl(model.system, v) == ("forward", pytest.approx(1.0))
    v[jy] = 1j
    assert whirl(model.system, v) == ("backward", pytest.approx(-1.0))


def _edited(tmp_path, name, old, new):
    text = (EXAMPLES / name).read_text()
    assert old in text, old
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


@pytest.mark.parametrize(
    "name, old, new, needle",
    [
        ("jeffcott.toml", "disk_mass = 1800.0", "disk_mass = -5", "jeffcott.disk_mass = -5"),
        ("jeffcott.toml", "disk_mass = 1800.0", "disk_mas = 1800.0", "jeffcott.disk_mas"),
        ("jeffcott.toml", "clearance = 150e-6", "clearance = 0.02", "bearing.clearance = 0.02"),
        ("jeffcott.toml", "preload = 0.5", "preload = 1.2", "bearing.preload = 1.2"),
        (
            "jeffcott.toml",
            "speed_range = [1000, 12000]",
            "speed_range = [5000, 100]",
            "analysis.speed_range",
        ),
        ("jeffcott.toml", 'kind = "jeffcott"', 'kind = "beam"', "model.kind"),
        ("jeffcott.toml", "[analysis]", "[pedestal]\nmass_x = 10\n[analysis]", "pedestal.mass_y"),
        ("jeffcott.toml", "disk_mass = 1800.0", "gamma = 1.0", "not both"),
        ("rotor.toml", "length = 0.08", "length = 0", "segment[0].length = 0"),
        ("rotor.toml", "count = 4", "count = 2.5", "segment[2].count = 2.5"),
        ("rotor.toml", "node = 4 ", "node = 40 ", "disk[0].node = 40"),
        ("rotor.toml", "node = 7", "node = 1", "bearing[1].node = 1"),
        (
            "rotor.toml",
            "stiffness_x = 4e8",
            "stiffness_x = -4e8",
            "bearing[0].pedestal.stiffness_x",
        ),
        ("rotor.toml", "viscosity = 0.02", "viscosity = 0.02\ncolour = 1", "bearing[0].colour"),
    ],
)
def test_bad_fields_exit_2_naming_the_key(capsys, tmp_path, name, old, new, needle):
    p = _edited(tmp_path, name, old, new)
    assert main(["stability", str(p)]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1, err


def test_bad_flags_exit_2(capsys):
    for argv, needle in (
        (["--range", "9000:100"], "--range"),
        (["--speed", "-3"], "--speed"),
        (["--modes", "0"], "--modes"),
    ):
        assert main(["stability", str(EXAMPLES / "jeffcott.toml"), *argv]) == 2
        err = capsys.readouterr().err
        assert needle in err and err.count("\n") == 1, err


def test_missing_file_exits_2(capsys, tmp_path):
    assert main(["stability", str(tmp_path / "nope.toml")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and err.count("\n") == 1


def test_examples_parse(tmp_path):
    shutil.copy(EXAMPLES / "rotor.toml", tmp_path / "r.toml")
    m = read_system_model(tmp_path / "r.toml")
    assert m.system.rotor.n_nodes == 9 and m.system.rotor.bearing_nodes == (1, 7)
    assert m.analysis.speed_range_rpm == (1000.0, 20000.0)


@pytest.mark.slow
def test_envelope_writes_diagram_and_branch_csv(capsys, tmp_path):
    """`--envelope`: the continued branch of cycles as a PNG and a CSV, equal to the JSON."""
    text = (EXAMPLES / "jeffcott.toml").read_text()
    for old in ("preload = 0.5", "pads = [[10, 170], [190, 350]]", "grid = [16, 64]"):
        assert old in text, old
        text = text.replace(old, "")
    text = text.replace('type = "lemon"', 'type = "short"')  # cheap closed-form bearings
    model = tmp_path / "short.toml"
    model.write_text(text)
    prefix = tmp_path / "env"
    doc = run_json(
        capsys, str(model), "--envelope", "--envelope-out", str(prefix), "--envelope-points", "6"
    )
    cy = doc["hopf"]["cycles"]
    assert cy["files"] == {"png": f"{prefix}.png", "csv": f"{prefix}.csv"}
    img = matplotlib.image.imread(f"{prefix}.png")
    assert img.ndim == 3 and img.shape[0] > 300
    rows = np.genfromtxt(f"{prefix}.csv", delimiter=",", names=True)
    assert rows.shape == (cy["points"],) and 3 <= cy["points"] <= 6
    np.testing.assert_allclose(rows["speed_rpm"] * RPM, rows["omega_rad_s"], rtol=1e-9)
    # the first cycles sit on the normal-form prediction (a 5% c_b cycle, then 7.5%)
    np.testing.assert_allclose(
        rows["journal_amplitude_m"][0], rows["normal_form_amplitude_m"][0], rtol=0.02
    )
    np.testing.assert_allclose(rows["amplitude_per_clearance"][0], 0.05, rtol=0.02)
    assert cy["stop_reason"] and doc["hopf"]["supercritical"] in (True, False)
    assert len(doc["hopf"]["envelope"]) == 6  # the normal-form points, as before


@pytest.mark.slow
def test_verdict_matches_library(capsys, tmp_path):
    """`--verdict`: the outcome and speeds equal `nonlinear_verdict` on the same model (short
    bearings, the Jeffcott example: subcritical), in the JSON and in the printed report."""
    text = (EXAMPLES / "jeffcott.toml").read_text()
    for old in ("preload = 0.5", "pads = [[10, 170], [190, 350]]", "grid = [16, 64]"):
        text = text.replace(old, "")
    text = text.replace('type = "lemon"', 'type = "short"')
    model = tmp_path / "short.toml"
    model.write_text(text)
    doc = run_json(capsys, str(model), "--verdict")
    v = doc["hopf"]["verdict"]
    m = read_system_model(model)
    h = analysis.hopf(m.system, m.analysis.omega_range)
    ref = analysis.nonlinear_verdict(m.system, h, omega_range=m.analysis.omega_range)
    assert v["outcome"] == ref.outcome and v["outcome"] in ("benign", "hard", "subcritical")
    for key in ("omega_fold", "omega_jump", "omega_limit"):
        w = getattr(ref, key)
        if math.isnan(w):
            assert v[f"{key}_rad_s"] is None
        else:
            assert v[f"{key}_rad_s"] == pytest.approx(w, rel=1e-9)
    assert v["message"] == ref.message
    assert main(["stability", str(model), "--verdict"]) == 0
    out = capsys.readouterr().out
    assert f"Nonlinear verdict: {ref.outcome}" in out
    # The Hopf analysis is part of rotorjax: no report asks whether it is available.
    assert "available" not in doc["hopf"] and "not yet available" not in out
