"""The bearing engineer's calculator in `rotorjax bearing`: performance keys, warnings, the load
direction, the cavitation model, and the same through a model file."""

import json
import math

import numpy as np
import pytest

import rotorjax as rj
from rotorjax.cli import main

B = rj.bearing
COARSE = ["--grid", "8x32"]
PLAIN = ["--type", "plain", "--radius", "0.05", "--length", "0.05", "--clearance", "75e-6"]


def run_json(capsys, *argv):
    assert main(["bearing", "--json", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def codes(doc):
    return {w["code"] for w in doc["warnings"]}


def test_json_performance_keys_match_the_library(capsys):
    doc = run_json(capsys, *PLAIN, *COARSE, "--load", "5000", "--speed", "6000")
    b = B.PlainBearing(radius=0.05, length=0.05, clearance=75e-6, viscosity=0.02, grid=(8, 32))
    r = B.static_solution(b, 5000.0, 6000 * 2 * math.pi / 60)
    for key, field in (
        ("power_loss_W", "power_loss"),
        ("flow_inlet_m3_s", "flow_inlet"),
        ("flow_side_m3_s", "flow_side"),
        ("specific_load_Pa", "specific_load"),
        ("friction_torque_N_m", "friction_torque"),
    ):
        assert doc[key] == pytest.approx(float(getattr(r, field)), rel=1e-9), key
    assert doc["specific_load_Pa"] == pytest.approx(5000 / (0.05 * 0.1))
    assert doc["warnings"] == []
    assert doc["static"]["h_min_angle_deg"] == pytest.approx(math.degrees(float(r.h_min_angle)))


def test_overload_and_units_slip_are_warned(capsys):
    """100 kN on a 100 mm plain bearing gives ε 0.93 and a 5 µm film; `--radius 50` (mm meant)
    gives L/D and c_b/R far outside practice. Each is a warning, not silence."""
    doc = run_json(capsys, *PLAIN, *COARSE, "--load", "1e5")
    assert {"eccentricity", "h_min", "p_max"} <= codes(doc)
    doc = run_json(capsys, *COARSE, "--radius", "50", "--clearance", "150e-6")
    assert {"slenderness", "clearance_ratio"} <= codes(doc)
    # The limits are settable: the 5 µm film passes a 1 µm limit, and a 1 GPa limit its p_max.
    doc = run_json(
        capsys, *PLAIN, *COARSE, "--load", "1e5", "--h-min-limit", "1e-6", "--p-max-limit", "1e9"
    )
    assert codes(doc) == {"eccentricity"}
    # ... or as a fraction of c_b (75 µm): 0.01c = 0.75 µm passes the 5 µm film, 0.2c = 15 µm not.
    doc = run_json(
        capsys, *PLAIN, *COARSE, "--load", "1e5", "--h-min-limit", "0.01c", "--p-max-limit", "1e9"
    )
    assert codes(doc) == {"eccentricity"}
    doc = run_json(capsys, *PLAIN, *COARSE, "--load", "1e5", "--h-min-limit", "0.2c")
    assert "h_min" in codes(doc)
    message = next(w["message"] for w in doc["warnings"] if w["code"] == "h_min")
    assert "< the limit 15 µm" in message
    assert main(["bearing", "--h-min-limit", "-1"]) == 2
    assert "--h-min-limit = -1 is invalid: must be a film [m] > 0" in capsys.readouterr().err
    assert main(["bearing", "--h-min-limit", "1.5c"]) == 2
    assert "--h-min-limit = 1.5c is invalid: must be a fraction of c_b in (0, 1)" in (
        capsys.readouterr().err
    )


class _Result:
    """A stand-in `StaticResult` carrying the fields `sanity_warnings` reads, set to a healthy
    design (ε 0.5, 30 µm film, 2 MPa, inlet flow above side flow, downward load)."""

    def __init__(self, **kw):
        self.eccentricity_ratio = 0.5
        self.h_min = 30e-6
        self.p_max = 2e6
        self.flow_inlet = 2e-5
        self.flow_side = 1e-5
        self.load = (0.0, -5000.0)
        self.pad_states = None
        self.__dict__.update(kw)


def test_each_warning_fires_on_its_own_condition():
    """The checks one by one on a stand-in result (the solves behind real results are covered
    above): a healthy design warns of nothing; each condition raises its own code alone, at the
    documented limit."""
    b = B.PlainBearing(radius=0.05, length=0.05, clearance=75e-6, viscosity=0.02, grid=(8, 32))
    check = B.sanity_warnings

    def only(result, **kw):
        return {code for code, _ in check(b, result, **kw)}

    assert only(_Result()) == set()
    assert only(_Result(eccentricity_ratio=0.91)) == {"eccentricity"}
    assert only(_Result(h_min=9e-6)) == {"h_min"}
    assert only(_Result(h_min=9e-6), h_min_limit=8e-6) == set()
    assert only(_Result(h_min=30e-6), h_min_ratio=0.5) == {"h_min"}  # 37.5 µm limit
    assert only(_Result(h_min=30e-6), h_min_ratio=0.3) == set()  # 22.5 µm
    assert only(_Result(p_max=5.1e6)) == {"p_max"}
    assert only(_Result(p_max=5.1e6), p_max_limit=6e6) == set()
    assert only(_Result(), delta_t=30.5) == {"temperature_rise"}
    assert only(_Result(), delta_t=29.5) == set()
    assert only(_Result(), delta_t=35.0, delta_t_limit=40.0) == set()
    assert only(_Result(flow_side=3e-5)) == {"flow_balance"}
    with pytest.raises(ValueError, match="give one of the two"):
        check(b, _Result(), h_min_limit=1e-5, h_min_ratio=0.1)
    with pytest.raises(ValueError, match=r"h_min_ratio = 1.5 is invalid: must be a fraction"):
        check(b, _Result(), h_min_ratio=1.5)
    text = dict(check(b, _Result(), delta_t=31.0))["temperature_rise"]
    assert text == "oil temperature rise 31 K > 30 K"


def test_vector_load_equals_the_scalar_form_and_is_shape_checked():
    """static_solution(b, W) is the load (0, −W); a (Wx, Wy) of another shape is refused by name."""
    b = B.PlainBearing(radius=0.05, length=0.05, clearance=75e-6, viscosity=0.02, grid=(8, 32))
    omega = 6000 * 2 * math.pi / 60
    scalar = B.static_solution(b, 5000.0, omega)
    vector = B.static_solution(b, np.array([0.0, -5000.0]), omega)
    np.testing.assert_allclose([vector.x, vector.y], [scalar.x, scalar.y], rtol=1e-12)
    with pytest.raises(ValueError, match=r"load of shape \(3,\) is invalid: must be a scalar"):
        B.static_solution(b, np.array([0.0, -5000.0, 1.0]), omega)


def test_groove_in_the_load_zone(capsys):
    """Grooves at 90° and 270° put one on a downward load line; 0° and 180° (the split line) do
    not. The report gives each groove's angle from the load line."""
    doc = run_json(capsys, *PLAIN, *COARSE, "--grooves", "90,270")
    assert "groove_in_load_zone" in codes(doc)
    rel = sorted(g["from_load_line_deg"] for g in doc["grooves"])
    assert rel == pytest.approx([-180.0, 0.0])
    doc = run_json(capsys, *PLAIN, *COARSE, "--grooves", "0,180")
    assert "groove_in_load_zone" not in codes(doc)
    # A sideways load (0°, along +x) moves the load zone onto the 0° groove.
    doc = run_json(capsys, *PLAIN, *COARSE, "--grooves", "0,180", "--load-angle", "0")
    assert "groove_in_load_zone" in codes(doc)


def test_load_angle_rotates_the_solution(capsys):
    """An ungrooved plain bearing is axisymmetric: a load along θ = 0 (+x) gives the equilibrium of
    a downward load turned by +90°, with the same ε, attitude and power. To 1e-3, not round-off:
    the discrete Gümbel film is not exactly rotation-invariant (the positive-part reconstruction
    treats θ = 0 as the ends of the periodic grid; 3e-4 in ε at 8×32)."""
    down = run_json(capsys, *PLAIN, *COARSE, "--grooves", "")
    side = run_json(capsys, *PLAIN, *COARSE, "--grooves", "", "--load-angle", "0")
    assert side["operating"]["load_angle_deg"] == 0.0
    for key in ("eccentricity_ratio", "attitude_angle_deg"):
        assert side["static"][key] == pytest.approx(down["static"][key], rel=1e-3)
    assert side["power_loss_W"] == pytest.approx(down["power_loss_W"], rel=1e-3)
    xd, yd = down["static"]["x_m"], down["static"]["y_m"]
    xs, ys = side["static"]["x_m"], side["static"]["y_m"]
    # Rotating (x, y) by +90° about the centre: (x, y) → (−y, x).
    np.testing.assert_allclose([xs, ys], [-yd, xd], rtol=1e-3)


def test_cavitation_flag_and_model_file(capsys, tmp_path):
    gum = run_json(capsys, *PLAIN, *COARSE, "--grooves", "")
    rey = run_json(capsys, *PLAIN, *COARSE, "--grooves", "", "--cavitation", "reynolds")
    assert gum["bearing"]["cavitation"] == "gumbel" and rey["bearing"]["cavitation"] == "reynolds"
    # Swift–Stieber carries more load per ε than Gümbel's p⁺ (Gümbel's S is 5–21% above
    # Raimondi–Boyd's at L/D = 1), so its journal rides higher.
    assert rey["static"]["eccentricity_ratio"] < gum["static"]["eccentricity_ratio"]
    model = tmp_path / "b.toml"
    model.write_text(
        '[bearing]\ntype = "plain"\nradius = 0.05\nlength = 0.05\nclearance = 75e-6\n'
        'grid = [8, 32]\ncavitation = "reynolds"\n[operating]\nload = 20e3\nload_angle = 270\n'
    )
    doc = run_json(capsys, str(model))
    assert doc["static"]["eccentricity_ratio"] == pytest.approx(
        rey["static"]["eccentricity_ratio"], rel=1e-9
    )
    model.write_text('[bearing]\ntype = "plain"\ncavitation = "jfo"\n')
    assert main(["bearing", str(model)]) == 2
    assert "cavitation = 'jfo' is invalid: must be one of gumbel, reynolds" in (
        capsys.readouterr().err
    )
    assert main(["bearing", "--type", "short", "--cavitation", "reynolds"]) == 2
    assert "does not apply to a short bearing" in capsys.readouterr().err


def test_pad_positions_relative_to_the_load_line(capsys):
    """The default lemon bore's lobes (10–170°, 190–350°) under a downward load: the upper one
    starts 100° past the load line, the lower one 80° before it; the split-line grooves sit ±90°
    from it."""
    doc = run_json(capsys, *COARSE)
    pads = {(p["start_deg"], p["end_deg"]): p for p in doc["pads"]}
    assert pads[(10.0, 170.0)]["start_from_load_line_deg"] == pytest.approx(100.0)
    assert pads[(190.0, 350.0)]["start_from_load_line_deg"] == pytest.approx(-80.0)
    assert sorted(g["from_load_line_deg"] for g in doc["grooves"]) == pytest.approx([-90.0, 90.0])
    assert "groove_in_load_zone" not in codes(doc)
    assert main(["bearing", *COARSE]) == 0
    assert "starts +100° from the load line, 160° long" in capsys.readouterr().out
