"""The linear toolkit: LinearBearing, unbalance response, critical speeds and maps, mode shapes,
API 684 Level I and II. Each check is against a closed form, an independent computation (a second
formula, a long simulation, finite differences), or a published example."""

import math
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _closed_forms import timoshenko_simply_supported
from scipy.optimize import brentq

from rotorjax import plot
from rotorjax.analysis import (
    Probe,
    anticipated_cross_coupling,
    api684_level1,
    api684_level2,
    critical_speeds,
    equilibrium,
    linear_stability,
    mode_shapes,
    required_separation_margin,
    simulate,
    unbalance_response,
    undamped_critical_speed_map,
)
from rotorjax.bearing import LinearBearing, coefficients
from rotorjax.presets import jeffcott_from_groups
from rotorjax.rotor import Rotor, ShaftSegment
from rotorjax.system import JeffcottSystem, RotorBearingSystem, Unbalance

# ---- LinearBearing -----------------------------------------------------------------------------


def test_linear_bearing_force_and_table():
    k = np.array([[2e8, 3e7], [-1e7, 4e8]])
    c = np.array([[1e5, 2e4], [3e4, 2e5]])
    b = LinearBearing(k, c)
    r, rd = np.array([1e-6, -2e-6]), np.array([3e-4, 1e-4])
    fx, fy = b.force(r[0], r[1], rd[0], rd[1], 100.0)
    np.testing.assert_allclose([fx, fy], -k @ r - c @ rd, rtol=1e-14)
    # isotropic number and a table against speed: linear in Ω between the rows, held outside
    tab = LinearBearing([1e8, 3e8], [1e4, 5e4], speeds=[100.0, 300.0])
    kk, cc = tab.coefficients_at(150.0)
    np.testing.assert_allclose(kk, 1.5e8 * np.eye(2), rtol=1e-14)
    np.testing.assert_allclose(cc, 2e4 * np.eye(2), rtol=1e-14)
    np.testing.assert_allclose(tab.coefficients_at(50.0)[0], 1e8 * np.eye(2), rtol=1e-14)
    np.testing.assert_allclose(tab.coefficients_at(900.0)[0], 3e8 * np.eye(2), rtol=1e-14)
    # differentiable in Ω (the table's slope) and in its entries
    dk = jax.grad(lambda w: tab.force(1.0, 0.0, 0.0, 0.0, w)[0])(150.0)
    np.testing.assert_allclose(dk, -(3e8 - 1e8) / 200.0, rtol=1e-12)
    g = jax.grad(lambda s: LinearBearing(s * 1e8).force(1e-6, 0.0, 0.0, 0.0, 1.0)[0])(2.0)
    np.testing.assert_allclose(g, -1e2, rtol=1e-12)
    # static deflection carries the load
    x, y, ok = b.static_position(jnp.array([0.0, -1e4]), 100.0)
    np.testing.assert_allclose(-k @ np.array([x, y]), [0.0, 1e4], rtol=1e-12, atol=1e-9)
    assert bool(ok)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(stiffness=np.ones((3, 3))), "stiffness has shape"),
        (dict(stiffness=1e8, speeds=[200.0, 100.0]), "strictly increasing"),
        (dict(stiffness=[1e8, 2e8, 3e8], speeds=[100.0, 200.0]), "with 2 speeds"),
        (dict(stiffness=1e8, speeds=[100.0]), "at least 2 speeds"),
        (dict(stiffness=np.inf), "stiffness"),
    ],
)
def test_linear_bearing_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LinearBearing(**kwargs)


def test_linear_bearing_has_no_film():
    from rotorjax.bearing import static_solution

    with pytest.raises(ValueError, match="fluid-film"):
        static_solution(LinearBearing(1e8), 1e3, 100.0)


@pytest.fixture(scope="module")
def film_jeffcott():
    return jeffcott_from_groups(gamma=0.5, stiffness_bar=1.0, grid=(8, 32))


def test_film_coefficients_as_linear_bearing_give_the_same_modes(film_jeffcott):
    """A vendor-style linear element with the film's own K, C reproduces the film's linearisation."""
    om = 500.0
    st = linear_stability(film_jeffcott, om)
    r = film_jeffcott.journal_relative(st.equilibrium.q)[0]
    co = coefficients(film_jeffcott.bearing, r[0], r[1], om)
    lin = film_jeffcott.replace(bearing=LinearBearing(co.K, co.C))
    lam_f = np.sort_complex(np.asarray(st.modes.eigenvalues))
    lam_l = np.sort_complex(np.asarray(linear_stability(lin, om).modes.eigenvalues))
    np.testing.assert_allclose(lam_l, lam_f, rtol=1e-10)


# ---- unbalance response: the Jeffcott rotor on isotropic linear supports ------------------------


MD, MJ, KS, KB, CB = 100.0, 10.0, 2e7, 3e7, 4e3


def _jeffcott_linear(ks=KS, kb=KB, cb=CB, unbalance=None):
    return JeffcottSystem(
        disk_mass=MD,
        journal_mass=MJ,
        shaft_stiffness=ks,
        bearing=LinearBearing(kb, cb),
        unbalance=unbalance,
    )


def _closed_form(om, u, phase, ks=KS, kb=KB, cb=CB):
    """Forward whirl z = x + iy = Z e^{iΩt} of the disk and journal (two-mass Jeffcott, each
    journal on k_b, c_b): Cramer's rule on the 2×2 complex system; the unbalance pulls with
    F_x + iF_y = i·U·Ω²·e^{i(Ωt + φ)}."""
    a11, a12 = ks - MD * om**2, -ks
    a21, a22 = -0.5 * ks, 0.5 * ks + kb + 1j * cb * om - MJ * om**2
    f = 1j * u * om**2 * np.exp(1j * phase)
    det = a11 * a22 - a12 * a21
    return f * a22 / det, -a21 * f / det  # Z_disk, Z_journal


def test_unbalance_response_equals_the_jeffcott_closed_form():
    u, ph = 2e-3, 0.7
    sys_ = _jeffcott_linear(unbalance=Unbalance(0, u, ph))
    speeds = np.linspace(50.0, 1500.0, 97)
    res = unbalance_response(sys_, speeds)
    assert res.probes == ("node 0 disk x", "node 0 disk y", "node 1 journal x", "node 1 journal y")
    zd, zj = _closed_form(speeds, u, ph)
    # x = Re(Z e^{iΩt}), y = Im(Z e^{iΩt}) = Re(−iZ e^{iΩt})
    want = np.stack([zd, -1j * zd, zj, -1j * zj], axis=1)
    np.testing.assert_allclose(res.amplitude, np.abs(want), rtol=1e-10)
    np.testing.assert_allclose(
        np.exp(1j * np.asarray(res.phase)), np.exp(1j * np.angle(want)), atol=1e-10
    )
    # a circular forward orbit at every speed
    np.testing.assert_allclose(res.major, res.minor, rtol=1e-9)
    assert bool(np.all(res.forward))
    # a probe at 30° reads cos·x + sin·y
    p = unbalance_response(sys_, speeds[:5], probes=Probe(0, math.radians(30.0)))
    mix = np.cos(math.radians(30)) * zd[:5] + np.sin(math.radians(30)) * (-1j * zd[:5])
    np.testing.assert_allclose(p.amplitude[:, 0], np.abs(mix), rtol=1e-10)
    assert p.probes == ("node 0 disk @30°",)


def test_half_power_amplification_factor():
    """A stiff shaft makes the Jeffcott rotor one mass M on 2k_b, 2c_b: AF from the half-power
    points equals the closed form's half-power points to the sampling error, and 1/(2ζ) within
    the method's known error: for the r²-weighted unbalance response the half-power estimate of
    1/(2ζ) is low by 4ζ² to leading order (the closed form's half-power points, found by brentq
    here, give −1.6e-3 at ζ = 0.02)."""
    ks = 1e13  # the shaft's flexibility lowers ω_n by ~k_b/K_S = 3e-6
    m = MD + 2 * MJ
    k, zeta = 2 * KB, 0.02
    c = 2 * zeta * math.sqrt(k * m)
    sys_ = _jeffcott_linear(ks=ks, cb=c / 2, unbalance=Unbalance(0, 1e-3))
    wn = math.sqrt(k / m)
    speeds = np.linspace(0.8 * wn, 1.2 * wn, 2001)
    res = unbalance_response(sys_, speeds, probes=Probe(0, 0.0))
    (pk,) = res.peaks

    def amp(w):
        r = w / wn
        return r * r / math.sqrt((1 - r * r) ** 2 + (2 * zeta * r) ** 2)

    wp = wn / math.sqrt(1 - 2 * zeta**2)
    level = amp(wp) / math.sqrt(2)
    n1 = brentq(lambda w: amp(w) - level, 0.8 * wn, wp)
    n2 = brentq(lambda w: amp(w) - level, wp, 1.2 * wn)
    af_exact = wp / (n2 - n1)
    np.testing.assert_allclose(pk.speed, wp, rtol=1e-5)
    np.testing.assert_allclose(pk.amplification_factor, af_exact, rtol=1e-4)
    assert abs(pk.amplification_factor * 2 * zeta - 1) < 5 * zeta**2
    assert abs(pk.amplification_factor * 2 * zeta - 1) > 2 * zeta**2  # the known bias is there


def test_separation_margins():
    """API 617 / API 684: none below AF 2.5; 17(1 − 1/(AF − 1.5)) below the operating range,
    10 + that above it."""
    assert required_separation_margin(2.4, below=True) == 0.0
    np.testing.assert_allclose(required_separation_margin(3.5, below=True), 8.5)
    np.testing.assert_allclose(required_separation_margin(3.5, below=False), 18.5)
    ks, m, k = 1e13, MD + 2 * MJ, 2 * KB
    wn = math.sqrt(k / m)
    sys_ = _jeffcott_linear(ks=ks, cb=0.01 * math.sqrt(k * m), unbalance=Unbalance(0, 1e-3))
    res = unbalance_response(
        sys_,
        np.linspace(0.5 * wn, 1.5 * wn, 801),
        probes=Probe(0, 0.0),
        operating_range=(1.3 * wn, 1.4 * wn),
    )
    (pk,) = res.peaks
    np.testing.assert_allclose(pk.separation_margin, 100 * (1.3 * wn - pk.speed) / (1.3 * wn))
    np.testing.assert_allclose(
        pk.required_margin, required_separation_margin(pk.amplification_factor, below=True)
    )
    assert pk.meets is (pk.separation_margin >= pk.required_margin)


def test_force_input_closed_forms_equal_the_unbalance_term(film_jeffcott):
    """Each system's closed-form force input equals the map read off its own unbalance term."""
    import rotorjax.model as M
    from rotorjax.system import AbstractSystem

    rotor = M.load(Path(__file__).resolve().parent.parent / "examples" / "rotor.toml")
    for system, node in ((film_jeffcott, 0), (rotor, 4), (rotor, 1)):
        # The read-off map is a difference of two evaluations of f, whose acceleration rows hold
        # gravity (|f| ≈ g ≈ 10): its round-off is a few ulps of 10, ~1e-15 (the closed form is
        # exact). 1e-14 is 45 ulps of g; a wrong column is off by its whole size, ~0.1 or more.
        np.testing.assert_allclose(
            system.force_input(node), AbstractSystem.force_input(system, node), rtol=0, atol=1e-14
        )
    with pytest.raises(ValueError, match="node = 1 is invalid for the Jeffcott rotor"):
        film_jeffcott.force_input(1)


def test_unbalance_response_input_errors():
    sys_ = _jeffcott_linear()
    with pytest.raises(ValueError, match="carries no unbalance"):
        unbalance_response(sys_, [100.0])
    with pytest.raises(ValueError, match="speeds"):
        unbalance_response(sys_, [-1.0], Unbalance(0, 1e-3))
    with pytest.raises(ValueError, match="probes\\[0\\].node"):
        unbalance_response(sys_, [100.0], Unbalance(0, 1e-3), Probe(5))
    with pytest.raises(ValueError, match="node = 1 is invalid for the Jeffcott rotor"):
        unbalance_response(sys_, [100.0], Unbalance(1, 1e-3))


def test_unbalance_response_grad_and_vmap():
    """The response is differentiable in the model (bearing damping here), checked against
    central differences, and vmaps over a parameter."""
    sp = np.array([400.0, 600.0])

    def peak(cb):
        s = _jeffcott_linear(cb=cb, unbalance=Unbalance(0, 1e-3))
        return unbalance_response(s, sp, probes=Probe(0, 0.0), throw=False).amplitude[1, 0]

    g = jax.grad(peak)(CB)
    h = 1e-3 * CB
    fd = (peak(CB + h) - peak(CB - h)) / (2 * h)
    np.testing.assert_allclose(g, fd, rtol=1e-6)
    batch = jax.vmap(peak)(jnp.array([CB, 2 * CB]))
    np.testing.assert_allclose(batch, [peak(CB), peak(2 * CB)], rtol=1e-12)


@pytest.mark.slow
def test_frequency_response_is_the_steady_state_of_a_long_simulation(film_jeffcott):
    """On the fluid-film Jeffcott rotor (lemon bore, 8×32) with an unbalance of 1e-3·M·c_b: the
    linearised response equals the 1× content of a 150-period simulation's last 4 periods, within
    1e-4 (the nonlinear correction to the 1× amplitude is O(amplitude²); these orbits are ~1e-3
    c_b)."""
    s0 = film_jeffcott
    c, m = float(s0.bearing.clearance), float(s0.rotor_mass())
    u = Unbalance(0, 1e-3 * m * c, 0.3)
    speeds = np.array([320.0, 400.0, 480.0])
    res = unbalance_response(s0, speeds, u)
    s = s0.replace(unbalance=u)
    idx = s.index.node(0)
    for k, om in enumerate(speeds):
        period = 2 * np.pi / om
        ts = np.linspace(146 * period, 150 * period, 4 * 64 + 1)
        run = simulate(s, om, equilibrium(s0, om).q, 150 * period, saveat=ts, rtol=1e-10)
        q = np.asarray(run.qs)[:-1]
        w = np.exp(-1j * om * ts[:-1])
        for state in (idx[0], idx[2]):
            got = 2 * np.mean((q[:, state] - q[:, state].mean()) * w)
            want = complex(res.states[k, state])
            assert abs(got - want) / abs(want) < 1e-4, (om, state, got, want)


# ---- critical speeds, the undamped map, mode shapes ---------------------------------------------


def _two_mass_frequencies(k, ks=KS):
    """Undamped natural frequencies of the two-mass Jeffcott rotor per plane (closed form)."""
    # det([[ks − md w², −ks], [−ks/2, ks/2 + k − mj w²]]) = 0, a quadratic in w²
    a = MD * MJ
    b = -(MD * (0.5 * ks + k) + MJ * ks)
    cc = ks * (0.5 * ks + k) - 0.5 * ks * ks
    disc = math.sqrt(b * b - 4 * a * cc)
    return sorted(math.sqrt(x) for x in ((-b - disc) / (2 * a), (-b + disc) / (2 * a)))


def test_undamped_critical_speed_map_closed_form():
    ks = np.array([1e6, 1e7, 3e7, 1e8, 1e9])
    sys_ = _jeffcott_linear()
    res = undamped_critical_speed_map(sys_, ks, n_modes=4)
    for i, k in enumerate(ks):
        lo, hi = _two_mass_frequencies(k)
        np.testing.assert_allclose(res.frequencies[i], [lo, lo, hi, hi], rtol=1e-9)
    # the intersection with a support of constant stiffness k0 = ks[2] lies at Ω = f_m(k0)
    m = undamped_critical_speed_map(sys_, ks, n_modes=4, curves_omegas=np.linspace(50, 2500, 30))
    lo, hi = _two_mass_frequencies(KB)
    found = sorted({round(s, 6) for (_, _, _, s, _) in m.intersections})
    np.testing.assert_allclose(found, [lo, hi], rtol=1e-9)


def test_damped_critical_speeds_of_a_speed_independent_rotor():
    """Constant linear supports, no gyroscopics: ω_d does not vary with Ω, so the 1× crossings lie
    at the damped natural frequencies."""
    sys_ = _jeffcott_linear()
    om = np.linspace(50.0, 1500.0, 59)
    crit = critical_speeds(sys_, om)
    lam = linear_stability(sys_, 300.0).modes.eigenvalues
    wd = np.sort(np.asarray(lam.imag)[np.asarray(lam.imag) > 0])
    wd = wd[wd < 1500.0]
    np.testing.assert_allclose(sorted(c.speed for c in crit), wd, rtol=1e-9)
    assert {c.whirl for c in crit} <= {"forward", "backward"}


# A uniform steel shaft pinned at both ends (stiff linear supports, no moment restraint).
SHAFT_E, SHAFT_G, SHAFT_RHO = 2.11e11, 8.1e10, 7810.0
NO_SHEAR = 1e-9  # a shear factor 1/κ so small that the segments take no shear strain


def _pinned_shaft(length, diameter, n, shear_factor=None):
    seg = ShaftSegment(
        length / n,
        diameter,
        youngs_modulus=SHAFT_E,
        shear_modulus=SHAFT_G,
        density=SHAFT_RHO,
        shear_factor=shear_factor,
    )
    rotor = Rotor([seg] * n, bearing_nodes=(0, n))
    b = LinearBearing(1e15, 0.0)
    return RotorBearingSystem(rotor, (b, b)), seg


def _ttmm_pinned_frequencies(length, diameter, n, n_modes, shear_factor=None):
    sys_, seg = _pinned_shaft(length, diameter, n, shear_factor)
    # the supports are the system's own: a stiffness map at their stiffness; x and y pairs
    res = undamped_critical_speed_map(sys_, [1e15], n_modes=2 * n_modes)
    return res.frequencies[0][::2], seg


def _section(d):
    return math.pi * d**2 / 4, math.pi * d**4 / 64


def test_pinned_shaft_euler_bernoulli():
    """L/D = 50 without shear strain: the TTMM natural frequencies lie within the rotary inertia's
    share of Euler–Bernoulli's ω_n = (nπ/L)²√(EI/ρA) (the Rayleigh correction, ½(nπ r_g/L)²,
    1.2e-4 at n = 1), and converge at second order in the element length to the Rayleigh beam."""
    length, d = 2.5, 0.05
    area, inertia = _section(d)
    k = np.arange(1, 4) * math.pi / length
    eb = k**2 * math.sqrt(SHAFT_E * inertia / (SHAFT_RHO * area))
    rayleigh = eb / np.sqrt(1 + k**2 * inertia / area)
    err = {}
    for n in (20, 40):
        f, _ = _ttmm_pinned_frequencies(length, d, n, 3, shear_factor=NO_SHEAR)
        assert np.all(np.abs(f / eb - 1) < k**2 * inertia / area)
        err[n] = np.abs(f / rayleigh - 1)
    assert np.all(err[40] < [1e-6, 1e-5, 5e-5])
    assert np.all(err[20] / err[40] > 3.5)  # at least second order (about fourth, measured)


def test_pinned_shaft_timoshenko():
    """L/D = 5, steel with Cowper's shear factor: shear and rotary inertia put the frequencies 3–18%
    below Euler–Bernoulli, and the critical speeds of the shaft on stiff linear supports converge
    at second order to the Timoshenko closed form of the simply supported beam. (The rotor layer's
    own test, test_rotor_ttmm.py, checks its pinned eigenproblem; this one goes through the
    system, the `LinearBearing` supports and the critical speed map.)"""
    length, d = 0.5, 0.1
    area, inertia = _section(d)
    err = {}
    for n in (20, 40):
        f, seg = _ttmm_pinned_frequencies(length, d, n, 3)
        sf = float(seg.effective_shear_factor())
        tim = np.asarray(
            [
                timoshenko_simply_supported(length, d, m, sf, SHAFT_E, SHAFT_G, SHAFT_RHO)
                for m in (1, 2, 3)
            ]
        )
        err[n] = np.abs(f / tim - 1)
    assert np.all(err[40] < [5e-5, 5e-4, 2e-3])
    np.testing.assert_allclose(err[20] / err[40], 4.0, rtol=0.15)
    eb = (np.arange(1, 4) * math.pi / length) ** 2 * math.sqrt(
        SHAFT_E * inertia / (SHAFT_RHO * area)
    )
    assert np.all(eb / tim - 1 > [0.03, 0.1, 0.2])


def test_mode_shapes_of_the_pinned_shaft():
    """The first mode of the pinned shaft is a half sine, the same at every station."""
    sys_, _ = _pinned_shaft(2.5, 0.05, 30, NO_SHEAR)
    ms = mode_shapes(sys_, 1.0, n_modes=2)
    z = ms.z / ms.z[-1]
    np.testing.assert_allclose(ms.major[0], np.abs(np.sin(np.pi * z)), atol=2e-3)
    assert ms.journals == (0, 30) and ms.disks == ()


# ---- API 684 ------------------------------------------------------------------------------------


def test_anticipated_cross_coupling_reproduces_the_published_example():
    """Two impellers, D = 0.35 m, H = 0.08 m, 10 kW each at 1000 rpm, ρ_d/ρ_s = 1.11 and 1.14:
    Q_A = 23 022 N/m (the worked example of ROSS's API 617 report, petrobras/ross report.py)."""
    qa = anticipated_cross_coupling([1e4, 1e4], 1000 * 2 * math.pi / 60, 0.35, 0.08, [1.11, 1.14])
    np.testing.assert_allclose(qa, 23022, rtol=1e-4)
    with pytest.raises(ValueError, match="density_ratio"):
        anticipated_cross_coupling(1e4, 100.0, 0.3, 0.05, 1.2, machine="turbine")
    with pytest.raises(ValueError, match="machine"):
        anticipated_cross_coupling(1e4, 100.0, 0.3, 0.05, machine="pump")


def test_level1_q0_closed_form():
    """Q at the disk of the two-mass Jeffcott rotor (journals on k_b, c_b): forward whirl
    z = Z e^{iωt} has det[[K_S − m_d ω² − iQ, −K_S], [−K_S/2, K_S/2 + k_b − m_j ω² + i c_b ω]] = 0
    at Q_0, so Q_0 = −Im(K_S²/(2 a₂₂)) at the ω where the real part K_S − m_d ω² − Re(K_S²/(2 a₂₂))
    vanishes (brentq). In the stiff-shaft limit this is Q_0 = c·√(k/M) of one mass M on k, c."""
    sys_ = _jeffcott_linear()

    def a22(w):
        return 0.5 * KS + KB - MJ * w * w + 1j * CB * w

    def real_part(w):
        return KS - MD * w * w - (0.5 * KS * KS / a22(w)).real

    lo, _ = _two_mass_frequencies(KB)
    w0 = brentq(real_part, 0.5 * lo, 1.5 * lo)
    q0 = -(0.5 * KS * KS / a22(w0)).imag
    res = api684_level1(sys_, 300.0, q_a=q0 / 3.0)
    np.testing.assert_allclose(res.q_0, q0, rtol=1e-8)
    np.testing.assert_allclose(res.ratio, 3.0, rtol=1e-8)
    assert res.node == 0 and res.passes == (res.log_decrement_at_qa >= 0.1)
    low = api684_level1(sys_, 300.0, q_a=q0 / 1.5)
    assert not low.passes and low.level2_required
    # without Q_A: Q_0 alone, no verdict
    bare = api684_level1(sys_, 300.0)
    np.testing.assert_allclose(bare.q_0, q0, rtol=1e-8)
    assert bare.q_a is None and bare.ratio is None and bare.passes is None
    assert plot.api684_level1(bare).axes and plot.api684_level1(res).axes
    # stiff shaft: one mass; the log decrement at Q_A from M λ² + c λ + k − iQ_A = 0
    m, k, c = MD + 2 * MJ, 2 * KB, 2 * CB
    stiff = api684_level1(_jeffcott_linear(ks=1e13), 300.0, q_a=0.3 * c * math.sqrt(k / m))
    np.testing.assert_allclose(stiff.q_0, c * math.sqrt(k / m), rtol=3e-5)  # 2·(2k_b/K_S)
    lam = np.roots([m, c, k - 1j * stiff.q_a])
    lam = lam[np.argmax(lam.imag)]
    np.testing.assert_allclose(
        stiff.log_decrement_at_qa, -2 * np.pi * lam.real / lam.imag, rtol=3e-5
    )


def test_level2_on_the_film_rotor(film_jeffcott):
    """Level II passes below the threshold speed and fails above it (δ < 0)."""
    assert api684_level2(film_jeffcott, 400.0).passes
    above = api684_level2(film_jeffcott, 900.0)
    assert not above.passes and float(np.min(above.log_decrement)) < 0


def test_repeated_eigenvalues_resolve_into_circular_modes():
    """An isotropic rotor at Q = 0 has each forward mode and its backward twin at one eigenvalue,
    and LAPACK may return any basis of their plane. Whatever the basis (here the pair mixed by a
    unitary 2×2), `_circular_pairs` gives the forward and the backward circular mode: whirl
    index +1 and −1 at the node and journals."""
    from rotorjax.analysis._api684 import _circular_pairs, _stations
    from rotorjax.analysis._stability import whirl_index

    sys_ = _jeffcott_linear()
    st = linear_stability(sys_, 300.0)
    lam, vec = (np.asarray(a) for a in jnp.linalg.eig(st.jacobian))
    i = int(np.argmin(np.where(lam.imag > 0, lam.imag, np.inf)))
    pair = np.flatnonzero(np.abs(lam - lam[i]) < 1e-7 * np.abs(lam).max())
    assert len(pair) == 2
    u = np.asarray([[np.cos(0.3), -np.sin(0.3) * 1j], [np.sin(0.3) * 1j, np.cos(0.3)]])
    mixed = vec.copy()
    mixed[:, pair] = vec[:, pair] @ u
    xs, ys = _stations(sys_, 0)
    assert np.all(np.abs(whirl_index(mixed[:, pair], xs, ys)) < 0.99)  # the mix is elliptical
    out = _circular_pairs(sys_, 0, lam, mixed)
    np.testing.assert_allclose(whirl_index(out[:, pair], xs, ys), [1.0, -1.0], atol=1e-8)
