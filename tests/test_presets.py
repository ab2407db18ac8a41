"""The paper's six rotor classes (Sect. 3.2, Tables 1–3) as SI TTMM models.

Every printed number of Tables 1–3 is computed back from the SI model (`groups`) and compared with
the print: exactly after rounding to the printed two decimals, and to rel 1e-9 against the exact
printed value (the construction inverts the groups in closed form; only round-off remains).
K_S is recomputed from the assembled TTMM stiffness, independently of the closed form used to
build the shaft.
"""

import math

import numpy as np
import pytest

from rotorjax import _dimensionless as dimensionless
from rotorjax.analysis import equilibrium
from rotorjax.presets._rotor_classes import (
    ROTOR_CLASS_REALISATION,
    ROTOR_CLASS_TABLE,
    ROTOR_CLASSES,
    RotorClassGroups,
    describe,
    groups,
    rotor_class,
    shaft_stiffness,
)

E, G, RHO = 2.11e11, 8.1e10, 7810.0
NU = E / (2 * G) - 1


def _printed(k):
    return ROTOR_CLASS_TABLE[k].as_dict()


# The transcription of Tables 1–3, typed out again here so the data module is checked against the
# paper, not against itself: Table 1 (λ, K̄ DE/NDE, Γ DE/NDE), Table 2 (L/D DE, NDE).
TABLE_1 = {
    1: (7.0, 1.08, 1.16, 0.52, 0.87),
    2: (8.0, 1.16, 1.32, 0.88, 1.07),
    3: (9.0, 0.98, 1.12, 0.86, 1.04),
    4: (11.0, 0.24, 0.21, 1.06, 0.72),
    5: (12.0, 0.20, 0.15, 1.00, 0.65),
    6: (13.0, 0.14, 0.10, 0.92, 0.60),
}
TABLE_2 = {
    1: (0.77, 0.88),
    2: (0.70, 0.70),
    3: (0.70, 0.70),
    4: (0.88, 0.89),
    5: (0.88, 0.89),
    6: (0.88, 0.89),
}
# Table 3, rows as printed (DE then NDE), six classes per row.
TABLE_3 = {
    "mass_ratio_x": ((4.07, 0.33, 1.26, 0.12, 0.17, 0.15), (4.07, 0.46, 0.22, 0.12, 0.10, 0.10)),
    "mass_ratio_y": ((4.07, 11.46, 1.26, 0.12, 0.17, 0.15), (0.12, 0.37, 0.22, 0.12, 0.10, 0.10)),
    "stiffness_ratio_x": (
        (6.87, 2.38, 2.26, 2.78, 25.81, 33.48),
        (3.23, 2.74, 5.57, 2.78, 10.32, 13.39),
    ),
    "stiffness_ratio_y": (
        (9.20, 15.43, 156.05, 10.39, 34.42, 44.66),
        (4.88, 3.27, 5.57, 10.39, 25.81, 33.48),
    ),
    "damping_ratio_x": ((0.01, 0.45, 0.10, 0.10, 0.10, 0.10), (0.10, 0.33, 0.10, 0.10, 0.10, 0.10)),
    "damping_ratio_y": ((0.09, 0.33, 0.06, 0.06, 0.06, 0.06), (0.08, 0.23, 0.06, 0.06, 0.06, 0.06)),
}


@pytest.mark.parametrize("k", ROTOR_CLASSES)
def test_table_data_matches_the_print(k):
    p = _printed(k)
    lam, kd, kn, gd, gn = TABLE_1[k]
    assert (p["slenderness"], p["stiffness_bar_de"], p["stiffness_bar_nde"]) == (lam, kd, kn)
    assert (p["gamma_de"], p["gamma_nde"]) == (gd, gn)
    assert (p["length_to_diameter_de"], p["length_to_diameter_nde"]) == TABLE_2[k]
    for name, (de_row, nde_row) in TABLE_3.items():
        assert (p[f"{name}_de"], p[f"{name}_nde"]) == (de_row[k - 1], nde_row[k - 1]), name
    assert ROTOR_CLASS_TABLE[k].description == ("Turbine rotor" if k <= 3 else "Generator rotor")


@pytest.mark.parametrize("k", ROTOR_CLASSES)
def test_groups_computed_back_match_tables_1_to_3(k):
    system = rotor_class(k, grid=(4, 8))
    got = groups(system).as_dict()
    want = _printed(k)
    assert got.keys() == want.keys()
    assert len(want) == 19  # λ + 9 pairs: every number of Tables 1–3 for this class
    for name, value in want.items():
        # the printed precision (λ to one decimal, the rest to two) reproduced exactly ...
        digits = 1 if name == "slenderness" else 2
        assert round(got[name], digits) == round(value, digits), name
        # ... and the exact printed value to round-off
        assert got[name] == pytest.approx(value, rel=1e-9, abs=0), name


@pytest.mark.parametrize("k", ROTOR_CLASSES)
def test_realisation_is_physical_and_documented(k):
    system = rotor_class(k, grid=(4, 8))
    r = ROTOR_CLASS_REALISATION[k]
    rotor = system.rotor
    assert float(system.rotor_mass()) == pytest.approx(r.mass, rel=1e-12)
    assert rotor.bearing_nodes == (1, rotor.n_nodes - 2)  # DE first, then NDE
    assert system.n_states == 8 * rotor.n_nodes + 8 == 96
    for b in system.bearings:
        assert float(b.viscosity) == r.viscosity
        assert float(b.preload) == r.preload
        assert 1.2e-3 < float(b.clearance / b.radius) < 2.0e-3  # c_b/R of real lemon bores
        load = 0.5 * r.mass * dimensionless.G
        assert 0.2e6 < load / float(b.length * 2 * b.radius) < 2.5e6  # specific load [Pa]
    if k <= 3:
        assert 5e3 <= r.mass <= 20e3
    else:
        assert 30e3 <= r.mass <= 80e3
    assert all(float(d.mass) > 0 for d in rotor.disks)
    assert "Rotor class" in describe(k)


def test_shaft_stiffness_is_the_pinned_timoshenko_midspan_stiffness():
    # A uniform solid shaft pinned at its bearings, loaded at mid-span:
    # 1/K_S = L³/(48EI) + sf·L/(4GA), with Cowper's sf for a solid circle.
    system = rotor_class(1, grid=(4, 8))
    seg = system.rotor.segments[1]
    span = 8 * float(seg.length)
    d = float(seg.outer_diameter)
    sf = (7 + 6 * NU) / (6 * (1 + NU))
    inertia, area = math.pi * d**4 / 64, math.pi * d**2 / 4
    k_ref = 1 / (span**3 / (48 * E * inertia) + sf * span / (4 * G * area))
    assert float(shaft_stiffness(system)) == pytest.approx(k_ref, rel=1e-10)
    # the overhangs outside the bearings do not change it, nor does the span's discretisation
    assert float(shaft_stiffness(rotor_class(1, n_segments=4, grid=(4, 8)))) == pytest.approx(
        k_ref, rel=1e-10
    )


@pytest.mark.parametrize("n_segments", [2, 6, 12])
def test_groups_do_not_depend_on_the_discretisation(n_segments):
    system = rotor_class(5, n_segments=n_segments, grid=(4, 8))
    assert system.n_states == 8 * (n_segments + 3) + 8
    got, want = groups(system).as_dict(), _printed(5)
    for name, value in want.items():
        assert got[name] == pytest.approx(value, rel=1e-9), name


def test_viscosity_and_gamma_overrides_scale_both_bearings():
    base = rotor_class(4, grid=(4, 8))
    g0 = groups(base)
    s = rotor_class(4, grid=(4, 8), viscosity=0.06)
    g1 = groups(s)
    for i in (0, 1):
        assert float(s.bearings[i].viscosity) == 0.06
        assert float(g1.gamma[i]) == pytest.approx(2 * float(g0.gamma[i]), rel=1e-12)
        assert float(g1.stiffness_bar[i]) == pytest.approx(float(g0.stiffness_bar[i]), rel=1e-12)
    s = rotor_class(4, grid=(4, 8), gamma_de=0.3)
    g2 = groups(s)
    assert float(g2.gamma[0]) == pytest.approx(0.3, rel=1e-12)
    assert float(g2.gamma[1]) == pytest.approx(0.3 * 0.72 / 1.06, rel=1e-12)
    assert float(s.bearings[0].viscosity) == float(s.bearings[1].viscosity)  # one oil (Figs. 10–11)


def test_rigid_pedestals_and_preload_option():
    s = rotor_class(2, grid=(4, 8), pedestals=False, preload=0.3)
    assert s.pedestals == (None, None)
    assert s.n_states == 88
    assert all(float(b.preload) == 0.3 for b in s.bearings)
    g = groups(s)
    assert math.isnan(float(g.mass_ratio_x[0])) and math.isnan(float(g.damping_ratio_y[1]))
    assert float(g.gamma[0]) == pytest.approx(0.88, rel=1e-9)


@pytest.mark.parametrize("k", [0, 7, -1, 2.0, "1", True, None])
def test_bad_class_number(k):
    with pytest.raises(ValueError, match=r"k = .* is invalid: .*1\.\.6"):
        rotor_class(k)
    with pytest.raises(ValueError, match=r"k = .* is invalid: .*1\.\.6"):
        describe(k)


def test_bad_options():
    with pytest.raises(ValueError, match="n_segments = 7 is invalid: must be an even integer"):
        rotor_class(1, n_segments=7)
    with pytest.raises(ValueError, match="n_segments = 0 is invalid"):
        rotor_class(1, n_segments=0)
    with pytest.raises(ValueError, match="give at most one"):
        rotor_class(1, viscosity=0.02, gamma_de=0.5)
    with pytest.raises(ValueError, match="gamma_de"):
        rotor_class(1, gamma_de=-0.5)
    with pytest.raises(ValueError, match="viscosity"):
        rotor_class(1, viscosity=0.0)
    with pytest.raises(ValueError, match="preload"):
        rotor_class(1, preload=1.0)


def test_groups_rejects_systems_it_cannot_read():
    from rotorjax.system import RotorBearingSystem

    s = rotor_class(1, grid=(4, 8))
    one = RotorBearingSystem(
        type(s.rotor)(s.rotor.segments, s.rotor.disks, bearing_nodes=(1,)), s.bearings[:1]
    )
    with pytest.raises(ValueError, match="exactly 2"):
        groups(one)
    with pytest.raises(ValueError, match="RotorBearingSystem"):
        groups(object())


def _omega_unit(system):
    """√(g/c_b,DE) [rad/s]: Ω for Ω̄_DE = 1."""
    return float(np.sqrt(dimensionless.G / float(system.bearings[0].clearance)))


@pytest.mark.slow
@pytest.mark.parametrize("k", ROTOR_CLASSES)
def test_equilibrium_converges_at_a_moderate_speed(k):
    system = rotor_class(k, grid=(8, 32))
    res = equilibrium(system, 1.5 * _omega_unit(system))
    assert bool(res.converged)
    ecc = np.asarray(res.eccentricity)
    assert ecc.shape == (2,)
    assert np.all((ecc > 0) & (ecc < 1)), ecc


# The threshold scan of a generator class runs in a subprocess with a timeout, so a stall fails
# the test instead of stalling the suite. It once deadlocked here: two bearings' batched
# tridiagonal solves in jaxlib's LAPACK gtsv kernel (which waits on the intra-op pool) at once.
# The films now use the pure-JAX kernel (rotorjax/bearing/_tridiagonal.py); the subprocess keeps
# the suite's serial XLA scheduling flags.
_THRESHOLD_SCRIPT = """
import json, jax
jax.config.update("jax_enable_x64", True)
import numpy as np
from rotorjax import _dimensionless as dimensionless
from rotorjax.analysis import threshold_speed
from rotorjax.presets._rotor_classes import rotor_class
s = rotor_class(5, grid=(8, 32))
unit = float(np.sqrt(dimensionless.G / float(s.bearings[0].clearance)))
r = threshold_speed(s, (0.2 * unit, 12 * unit), n_scan=48, throw=False)
print(json.dumps(dict(found=bool(r.found), message=r.message, unit=unit,
                      omega_th=float(r.omega_th), whirl_ratio=float(r.whirl_ratio))))
"""


@pytest.mark.slow
def test_threshold_speed_of_a_generator_class():
    import json
    import os
    import subprocess
    import sys

    env = dict(os.environ)
    env["XLA_FLAGS"] = (
        env.get("XLA_FLAGS", "") + " --xla_cpu_enable_concurrency_optimized_scheduler=false"
        " --xla_cpu_multi_thread_eigen=false"
    ).strip()
    out = subprocess.run(
        [sys.executable, "-c", _THRESHOLD_SCRIPT],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    )
    res = json.loads(out.stdout.strip().splitlines()[-1])
    unit = res["unit"]
    if res["found"]:
        # measured (grid 8×32): Ω_th = 222.5 rad/s, Ω̄_DE = 1.535, ω0/Ω_th = 0.372
        assert 0 < res["whirl_ratio"] < 1
        assert 0.2 * unit < res["omega_th"] < 12 * unit
    else:
        assert res["message"].startswith("no Hopf crossing")


def test_groups_module_is_a_pytree():
    import jax

    leaves = jax.tree_util.tree_leaves(ROTOR_CLASS_TABLE[1])
    assert len(leaves) == 19
    assert isinstance(ROTOR_CLASS_TABLE[1], RotorClassGroups)
