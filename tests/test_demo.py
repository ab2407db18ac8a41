"""`rotorjax demo --quick`, run as a user runs it: the installed command, in a subprocess."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

FILES = (
    "stability.png",
    "whirl_ratio.png",
    "supercritical.png",
    "subcritical.png",
    "supercritical_branch.png",
    "subcritical_branch.png",
    "sweep.csv",
    "summary.json",
)


@pytest.mark.slow
def test_demo_quick_writes_every_promised_file(tmp_path):
    exe = Path(sys.executable).with_name("rotorjax")
    assert exe.exists(), f"the console script {exe} is not installed"
    out = tmp_path / "rotorjax-out"
    # without the suite's NPROC=1: the demo's transients run side by side on XLA's default pool,
    # as in a user's process
    env = {k: v for k, v in os.environ.items() if k != "NPROC"}
    run = subprocess.run(
        [str(exe), "demo", "--quick", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=1500,
        cwd=tmp_path,
        env=env,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    assert "Traceback" not in run.stderr
    printed = run.stdout
    for name in FILES:
        path = out / name
        assert str(path) in printed, f"{name} is not announced"
        assert path.stat().st_size > 0, f"{name} is empty"
    for name in FILES[:6]:
        img = matplotlib.image.imread(out / name)
        assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
        assert np.ptp(img[..., :3]) > 0.5  # not a blank canvas
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    summary = json.loads((out / "summary.json").read_text())
    assert len(rows) == summary["sweep"]["points"] >= 10
    assert {"gamma", "stiffness_bar", "omega_th", "whirl_ratio", "type", "status"} <= set(rows[0])
    found = [r for r in rows if r["status"] == "0"]
    assert len(found) >= 0.8 * len(rows)
    assert all(float(r["omega_th"]) > 0 and 0 < float(r["whirl_ratio"]) < 1 for r in found)
    cases = summary["cases"]
    # The paper's two kinds (Sect. 3.1), and what the transients did.
    assert cases["supercritical"]["type"] == "supercritical"
    assert cases["subcritical"]["type"] == "subcritical"
    assert cases["supercritical"]["simulated_speed_over_omega_th"] > 1
    assert cases["subcritical"]["simulated_speed_over_omega_th"] < 1
    inside, outside = cases["subcritical"]["runs"]
    assert inside["start_factor"] < 1 < outside["start_factor"]
    # Inside the unstable cycle the whirl dies down, outside it grows.
    assert inside["final_amplitude_c"] < inside["start_amplitude_c"]
    grew = outside["ended_by"] == "rub" or (
        outside["final_amplitude_c"] > outside["start_amplitude_c"]
    )
    assert grew, outside
    assert "K̄ = 1" in printed and "supercritical" in printed and "subcritical" in printed
    # The global verdicts (the branch of cycles by harmonic balance), checked by the transients.
    sup, sub = cases["supercritical"], cases["subcritical"]
    assert sup["verdict"]["outcome"] == "hard" and sup["verdict"]["omega_jump_over_omega_th"] > 1
    assert sub["verdict"]["outcome"] == "subcritical"
    assert 0.5 < sub["verdict"]["omega_fold_over_omega_th"] < 1
    settle = [r for r in sup["runs"] if r["kind"] == "settle"]
    jump = [r for r in sup["runs"] if r["kind"] == "jump"]
    assert [r["start_factor"] for r in settle] == [0.9, 1.1] and len(jump) == 1
    assert sup["hb_stable"] and not sub["hb_stable"]
    for r in settle:
        # Both starts close in on the stable cycle at the rate of its Floquet multipliers: the
        # offset left after t is e^(−t/τ); ±0.15 covers reading the amplitude off the last six
        # periods of a transient that has not settled.
        assert r["ended_by"] == "t_end"
        assert 0 < r["offset_left"] < 1
        assert abs(r["offset_left"] - r["offset_left_floquet"]) < 0.15, r
    # Just above Ω_jump the start on the fold's cycle leaves the small cycles.
    j = jump[0]
    assert j["speed_over_omega_th"] > sup["verdict"]["omega_jump_over_omega_th"]
    assert j["ended_by"] == "rub" or j["final_amplitude_c"] > 2 * j["start_amplitude_c"], j
    assert "hard" in printed and "Ω_fold" in printed and "Ω_jump" in printed
    assert all(r["wall_s"] > 0 for case in cases.values() for r in case["runs"])
