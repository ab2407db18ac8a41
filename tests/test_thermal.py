"""The effective-temperature method: the Walther line, the heat balance, the fixed point against
a plain iteration, its derivative, and the CLI."""

import json

import jax
import numpy as np
import pytest

from rotorjax.bearing import (
    ISO_VG,
    Lubricant,
    PlainBearing,
    static_solution,
    thermal_solution,
)
from rotorjax.cli import main

OMEGA = 2 * np.pi * 100
B = PlainBearing(radius=0.05, length=0.05, clearance=75e-6, viscosity=0.02, grid=(8, 32))


def test_walther_line_through_its_points():
    """ASTM D341: the fitted line passes through both points, and ν falls with T between them."""
    oil = Lubricant.from_grade("VG46")
    nu40, nu100 = ISO_VG["VG46"]
    assert float(oil.kinematic_viscosity(40.0)) == pytest.approx(nu40, rel=1e-12)
    assert float(oil.kinematic_viscosity(100.0)) == pytest.approx(nu100, rel=1e-12)
    assert nu100 < float(oil.kinematic_viscosity(70.0)) < nu40
    pts = [(40.0, 0.028), (80.0, 0.008)]
    user = Lubricant.from_points(pts)
    for t, mu in pts:
        assert float(user.viscosity(t)) == pytest.approx(mu, rel=1e-12)
    with pytest.raises(ValueError, match="grade = 'VG33' is invalid: must be one of VG22"):
        Lubricant.from_grade("VG33")
    with pytest.raises(ValueError, match="must fall as the temperature rises"):
        Lubricant.from_points([(40.0, 0.01), (80.0, 0.02)])


@pytest.fixture(scope="module")
def solved():
    oil = Lubricant.from_grade("VG32")
    return oil, thermal_solution(B, 5000.0, OMEGA, oil, 45.0)


def test_heat_balance_and_fixed_point(solved):
    """κP = ρc_p(Q − Q_s/2)ΔT and T_eff = T_supply + ΔT/2 at the solution (to 1e-10 and 1e-8 K),
    and the same T_eff as a plain successive-substitution loop over `static_solution`."""
    oil, r = solved
    s = r.static
    p = float(s.power_loss)
    assert float(r.heat_carried) + float(r.heat_conducted) == pytest.approx(p, rel=1e-10)
    t = float(r.temperature_effective)
    rho_cp = float(oil.density(t)) * oil.specific_heat
    flow = float(s.flow_inlet) - 0.5 * float(s.flow_side)
    assert p / (rho_cp * flow) == pytest.approx(float(r.temperature_rise), rel=1e-10)
    assert t == pytest.approx(45.0 + 0.5 * float(r.temperature_rise), abs=1e-8)
    assert float(r.viscosity_effective) == pytest.approx(float(oil.viscosity(t)), rel=1e-12)
    # Independent: successive substitution, T ← T_in + ΔT(μ(T))/2.
    tk = 45.0
    for _ in range(60):
        res = static_solution(B.replace(viscosity=float(oil.viscosity(tk))), 5000.0, OMEGA)
        dt = float(res.power_loss) / (
            float(oil.density(tk))
            * oil.specific_heat
            * (float(res.flow_inlet) - 0.5 * float(res.flow_side))
        )
        new = 45.0 + 0.5 * dt
        if abs(new - tk) < 1e-9:
            break
        tk = new
    assert t == pytest.approx(tk, abs=1e-6)


def test_heat_balance_with_conduction(solved):
    """κ = 0.6: the oil carries κP, the shell and journal conduct (1 − κ)P, the two sum to P
    (to 1e-10), and the carried heat is the oil's ρc_p(Q − Q_s/2)ΔT at its own temperature. Less
    heat in the oil runs the film cooler and so more viscous than the adiabatic one, with more
    friction."""
    oil, adiabatic = solved
    r = thermal_solution(B, 5000.0, OMEGA, oil, 45.0, heat_fraction=0.6)
    s = r.static
    p = float(s.power_loss)
    assert float(r.heat_carried) + float(r.heat_conducted) == pytest.approx(p, rel=1e-10)
    assert float(r.heat_conducted) == pytest.approx(0.4 * p, rel=1e-10)
    t = float(r.temperature_effective)
    flow = float(s.flow_inlet) - 0.5 * float(s.flow_side)
    carried = float(oil.density(t)) * oil.specific_heat * flow * float(r.temperature_rise)
    assert carried == pytest.approx(0.6 * p, rel=1e-10)
    assert t == pytest.approx(45.0 + 0.5 * float(r.temperature_rise), abs=1e-8)
    assert 45.0 < t < float(adiabatic.temperature_effective)
    assert p > float(adiabatic.static.power_loss)


@pytest.mark.slow  # ~86 s on a 2-core host (the quick loop stays short)
def test_derivative_against_central_difference(solved):
    oil, r = solved

    def t_eff(ts):
        return thermal_solution(B, 5000.0, OMEGA, oil, ts).temperature_effective

    g = float(jax.grad(t_eff)(45.0))
    h = 0.5
    fd = (float(t_eff(45.0 + h)) - float(t_eff(45.0 - h))) / (2 * h)
    assert 0 < g < 1
    assert g == pytest.approx(fd, rel=1e-4)


def test_cli_thermal(capsys):
    argv = ["--type", "plain", "--radius", "0.05", "--length", "0.05", "--clearance", "75e-6"]
    argv += ["--grid", "8x32", "--load", "5000", "--speed", "6000"]
    assert main(["bearing", "--json", *argv, "--oil", "VG32", "--supply-temp", "45"]) == 0
    doc = json.loads(capsys.readouterr().out)
    th = doc["thermal"]
    assert th["effective_temperature_C"] == pytest.approx(
        45.0 + 0.5 * th["temperature_rise_K"], abs=1e-8
    )
    assert doc["bearing"]["viscosity_Pa_s"] == pytest.approx(th["effective_viscosity_Pa_s"])
    assert main(["bearing", *argv, "--oil", "VG32", "--viscosity", "0.02"]) == 2
    assert "--viscosity and --oil both set the viscosity" in capsys.readouterr().err
    assert main(["bearing", *argv, "--supply-temp", "45"]) == 2
    assert "--supply-temp needs --oil" in capsys.readouterr().err
    # The values are the library's to check; the CLI reports them as bad input (exit 2).
    assert main(["bearing", *argv, "--oil", "VG32", "--heat-fraction", "1.5"]) == 2
    assert "heat_fraction = 1.5 is invalid: must lie in (0, 1]" in capsys.readouterr().err
    assert main(["bearing", *argv, "--oil", "VG32", "--supply-temp", "400"]) == 2
    assert "supply_temperature = 400.0 is invalid: must be a temperature in [-30, 150]" in (
        capsys.readouterr().err
    )
