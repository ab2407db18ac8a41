"""`rotorjax optimise`: runs on a model file, prints the improved design, writes its files."""

import json

import matplotlib.image
import numpy as np
import pytest

from rotorjax.cli import main

# The model of tests/test_design.py (K̄ = 5, Γ = 0.1, lemon bore 8×32, pedestals 0.2 M, 2 K_S,
# ζ = 0.05) in the model file's groups form; the pedestal in SI.
M, G, C = 2000.0, 9.80665, 150e-6
KS = 5.0 * M * G / C
KP, MP = 2.0 * KS, 0.2 * M
CP = 0.05 * (KP * MP) ** 0.5
MODEL = f"""
[model]
kind = "jeffcott"
name = "design test rotor"

[jeffcott]
gamma = 0.1
stiffness_bar = 5.0

[bearing]
type = "lemon"
radius = 0.1
length = 0.1
clearance = 150e-6
preload = 0.5
grid = [8, 32]

[pedestal]
mass_x = {MP!r}
mass_y = {MP!r}
stiffness_x = {KP!r}
stiffness_y = {KP!r}
damping_x = {CP!r}
damping_y = {CP!r}

[analysis]
speed_range = [200, 190000]
speed = 16800
"""


@pytest.mark.slow  # a full optimisation from the CLI: ~3 min on a 2-core host
def test_optimise_writes_comparison(tmp_path, capsys):
    model = tmp_path / "rotor.toml"
    model.write_text(MODEL)
    out = tmp_path / "out"
    argv = ["optimise", str(model), "--vary", "preload", "--maximise", "threshold"]
    argv += ["--require", "min_film>=40e-6", "--out", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "preload" in text and ("converged" in text or "max_steps" in text)
    doc = json.loads((out / "result.json").read_text())
    assert doc["feasible"]
    assert doc["after"]["threshold"] >= doc["before"]["threshold"] * (1 - 1e-6)
    assert doc["after"]["min_film"] >= 40e-6 * (1 - 1e-4)
    assert 0.2 <= doc["design"]["preload"] <= 0.8
    rows = (out / "comparison.csv").read_text().splitlines()
    assert rows[0] == "kind,name,before,after" and any(
        r.startswith("parameter,preload,") for r in rows
    )
    for name in ("stability.png", "orbits.png"):
        img = matplotlib.image.imread(out / name)
        assert img.shape[0] > 100 and np.std(img) > 0.01


def test_optimise_bad_flags(tmp_path, capsys):
    model = tmp_path / "rotor.toml"
    model.write_text(MODEL)
    assert main(["optimise", str(model), "--vary", "bogus"]) == 2
    assert "--vary" in capsys.readouterr().err
    assert main(["optimise", str(model), "--vary", "preload", "--require", "min_film=3"]) == 2
    assert "--require" in capsys.readouterr().err
    assert main(["optimise", str(model), "--vary", "preload", "--bounds", "preload=0.9:0.1"]) == 2
    assert "--bounds" in capsys.readouterr().err


def _strict_json(text):
    """json.loads, refusing the non-JSON tokens NaN, Infinity and -Infinity."""

    def bad(token):
        raise ValueError(f"invalid JSON token {token}")

    return json.loads(text, parse_constant=bad)


@pytest.mark.slow  # ~97 s on a 2-core host (the quick loop stays short)
def test_optimise_json_writes_null_for_a_failed_solve(tmp_path, capsys):
    """At preload 0.8, L/D 0.7 and 191 rpm there is no equilibrium inside the clearance, so h_min
    cannot be evaluated at the start: the document (stdout and result.json) is valid JSON with null
    where the solve failed (json.dumps wrote the invalid token NaN before), and says why."""
    model = tmp_path / "rotor.toml"
    model.write_text(
        MODEL.replace("preload = 0.5", "preload = 0.8").replace("length = 0.1", "length = 0.14")
    )
    out = tmp_path / "out"
    argv = ["optimise", str(model), "--vary", "preload", "--bounds", "preload=0.2:0.85"]
    argv += ["--require", "min_film>=40e-6", "--speed", "191", "--out", str(out), "--json"]
    assert main(argv) == 1
    doc = _strict_json(capsys.readouterr().out)
    assert doc == _strict_json((out / "result.json").read_text())
    assert not doc["feasible"] and doc["status"] == "infeasible"
    c = doc["constraints"][0]
    assert c["quantity"] == "min_film" and c["start"] is None and c["value"] is None
    assert doc["before"]["min_film"] is None and doc["before"]["threshold"] > 0
    assert "bearing shell" in doc["message"] and "preload = 0.8" in doc["message"]
