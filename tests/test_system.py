"""Systems, equilibrium, linear stability and the threshold speed (issue: system layer)."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _closed_forms import classical_short_coefficients, lund_rigid_rotor_stability

import rotorjax as rj
from rotorjax.analysis import equilibrium, jacobian, linear_stability, threshold_speed
from rotorjax.system import JeffcottSystem, Pedestal

B = rj.bearing
G = rj.dimensionless.G
R, L_SHORT, C = 0.05, 0.02, 1e-4


def rigid_rotor(mass, viscosity=0.02):
    """A Jeffcott rotor with a shaft 10⁴ × stiffer than the film (rigid) on two short bearings."""
    b = B.ShortBearing(radius=R, length=L_SHORT, clearance=C, viscosity=viscosity)
    return JeffcottSystem(
        disk_mass=0.9 * mass,
        journal_mass=0.05 * mass,
        shaft_stiffness=1e4 * mass * G / C,
        bearing=b,
    )


@pytest.fixture(scope="module")
def lemon_jeffcott():
    b = B.LemonBoreBearing(
        radius=0.05, length=0.05, clearance=1e-4, viscosity=0.02, preload=0.5, grid=(8, 32)
    )
    ped = Pedestal(
        mass_x=50.0, mass_y=60.0, stiffness_x=2e8, stiffness_y=3e8, damping_x=2e4, damping_y=3e4
    )
    return JeffcottSystem(
        disk_mass=100.0, journal_mass=10.0, shaft_stiffness=5e7, bearing=b, pedestal=ped
    )


def test_index_map_and_state_size(lemon_jeffcott):
    idx = lemon_jeffcott.index
    assert (
        idx.n == 12
        and list(idx.journal(0)) == [4, 5, 6, 7]
        and list(idx.pedestal(1)) == [8, 9, 10, 11]
    )
    assert list(idx.disk(0)) == [0, 1, 2, 3]
    with pytest.raises(ValueError, match="bearing index"):
        idx.journal(2)


def test_journal_path_is_relative_to_the_pedestal(lemon_jeffcott):
    """`journal_path` gives the journal's (x, y) minus its pedestal's, row by row, as
    `journal_relative` defines it (the pedestal's states are (y, ẏ, x, ẋ))."""
    s = lemon_jeffcott
    qs = np.random.default_rng(0).normal(size=(5, s.index.n))
    jx, _, jy, _ = s.index.journal(1)
    py, _, px, _ = s.index.pedestal(1)
    xy = s.journal_path(qs, 1)
    np.testing.assert_array_equal(xy, np.stack([qs[:, jx] - qs[:, px], qs[:, jy] - qs[:, py]], 1))
    for q, row in zip(qs, xy):
        r = s.journal_relative(q)[1]
        np.testing.assert_allclose(row, [float(r[0]), float(r[1])], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(s.journal_path(qs[0], 1), xy[0])
    with pytest.raises(
        ValueError, match=r"bearing index = 2 is invalid: must be an integer in \[0, 2\)"
    ):
        s.journal_path(qs, 2)
    with pytest.raises(ValueError, match=r"qs has shape \(5, 11\): must be \(N, 12\)"):
        s.journal_path(qs[:, :-1])


def test_systems_hold_no_python_float_leaves(lemon_jeffcott):
    """Every leaf of a system is an array (g is static), so the eager entry points pass the system
    through `_arrayify` unchanged instead of rebuilding the Module on every call."""
    from rotorjax.analysis._normal_form import _arrayify
    from rotorjax.presets import rotor_class

    for system in (lemon_jeffcott, rotor_class(1, grid=(4, 16)).unchecked()):
        floats = [l for l in jax.tree.leaves(system) if isinstance(l, (float, complex))]
        assert floats == [] and _arrayify(system, 1.0)[0] is system
    assert lemon_jeffcott.g == pytest.approx(9.80665)


def test_equilibrium_matches_bearing_static_solution(lemon_jeffcott):
    """At q*, each journal sits where the bearing alone would carry M g/2, the pedestal deflects
    by (M g/2 + M_P g)/K_P, and the disk sags by m_d g/K_S."""
    s, om = lemon_jeffcott, 400.0
    eq = equilibrium(s, om)
    st = B.static_solution(s.bearing, 0.5 * float(s.rotor_mass()) * G, om)
    rel = s.journal_relative(eq.q)[0]
    np.testing.assert_allclose(
        [float(rel[0]), float(rel[1])], [float(st.x), float(st.y)], rtol=1e-9, atol=1e-15
    )
    yp = eq.q[s.index.pedestal(0)[0]]
    np.testing.assert_allclose(
        float(yp), -(0.5 * float(s.rotor_mass()) + 60.0) * G / 3e8, rtol=1e-9
    )
    sag = eq.q[s.index.journal(0)[2]] - eq.q[s.index.disk(0)[2]]
    np.testing.assert_allclose(float(sag), 100.0 * G / 5e7, rtol=1e-9)
    assert float(jnp.max(jnp.abs(s.f(eq.q, om)))) < 1e-8


@pytest.mark.slow  # ~47 s on a 2-core host (the quick loop stays short)
def test_rigid_rotor_on_short_bearings_classical_stability():
    """Classical short-bearing rigid-rotor stability (Lund): the whirl ratio squared γ² of the
    linearised bearing changes sign at a static eccentricity ε ≈ 0.756; above it the rotor is stable
    at every speed. At the threshold, Ω̄² equals Lund's critical mass parameter K_eq/γ² and the
    whirl ratio equals γ; at light load γ → 0.5. The Jeffcott rotor with a rigid shaft reproduces
    all three with rotorjax's own equilibrium, eigenvalues and extended Hopf system."""

    # the classical boundary ε* from the closed-form coefficients (independent code path)
    def g2(eps):
        K, Cc = classical_short_coefficients((0.0, -eps), 1.0)
        return float(lund_rigid_rotor_stability(np.array(K), np.array(Cc))[1])

    lo, hi = 0.5, 0.9
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g2(mid) > 0 else (lo, mid)
    eps_star = 0.5 * (lo + hi)
    assert abs(eps_star - 0.756) < 1e-3

    for mass, check in [(20.0, "light"), (2000.0, "heavy")]:
        s = rigid_rotor(mass)
        r = threshold_speed(s, (10.0, 20000.0), n_scan=40)
        eq = equilibrium(s, r.omega_th)
        e = s.journal_relative(eq.q)[0]
        eps = float(jnp.hypot(e[0], e[1]) / C)
        assert eps < eps_star
        K, Cc = classical_short_coefficients((float(e[0]) / C, float(e[1]) / C), 1.0)
        keq, gam2 = lund_rigid_rotor_stability(np.array(K), np.array(Cc))
        # per-bearing rigid mass M/2 against the film scaled by W = M g/2: mass parameter Ω̄²
        b = s.bearing
        wload = 0.5 * mass * G
        unit = (
            float(b.viscosity * b.radius * b.length**3 / C**3) * C / wload
        )  # K̄ = K c/W per unit Ω
        m_crit = keq / gam2 * unit * float(r.omega_th)  # K_eq·c/W·(1/γ²) in Ω̄² units
        omega_bar2 = float(r.omega_th) ** 2 * C / G
        np.testing.assert_allclose(omega_bar2, m_crit, rtol=0.02)
        np.testing.assert_allclose(float(r.whirl_ratio), np.sqrt(gam2), rtol=0.02)
        if check == "light":
            assert abs(float(r.whirl_ratio) - 0.5) < 0.02
        else:
            assert eps > 0.7
    # heavier still: the static eccentricity stays above ε* over the whole range: no crossing
    heavy = rigid_rotor(20000.0)
    r = threshold_speed(heavy, (10.0, 20000.0), n_scan=40, throw=False)
    assert not bool(r.found) and "stable throughout" in r.message
    assert float(equilibrium(heavy, 20000.0).eccentricity[0]) > eps_star


@eqx.filter_jit
def _growth_at(system, q, omega):
    lam = jnp.linalg.eigvals(jacobian(system, q, omega))
    return jnp.max(jnp.where(lam.imag > 1e-6, lam.real, -jnp.inf))


def _critical_growth(system, omega, guess=None):
    eq = equilibrium(system, omega, guess=guess)
    return float(_growth_at(system, eq.q, jnp.asarray(omega))), eq.q


@pytest.mark.slow  # ~46 s on a 2-core host (the quick loop stays short)
def test_threshold_equals_fine_bisection(lemon_jeffcott):
    """Ω_th from the extended system equals a 60-step bisection on the sign of the critical
    eigenvalue's real part, to 1e-8 relative."""
    s = lemon_jeffcott
    r = threshold_speed(s, (100.0, 3000.0))
    lo, hi = 0.9 * float(r.omega_th), 1.1 * float(r.omega_th)
    assert _critical_growth(s, lo)[0] < 0 < _critical_growth(s, hi)[0]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _critical_growth(s, mid)[0] < 0:
            lo = mid
        else:
            hi = mid
    np.testing.assert_allclose(float(r.omega_th), 0.5 * (lo + hi), rtol=1e-8)
    # the eigenpair at Ω_th: J v = i ω0 v
    J = jacobian(s, r.q, r.omega_th)
    v = r.eigenvector
    np.testing.assert_allclose(
        np.array(J @ v), np.array(1j * r.omega0 * v), atol=1e-8 * float(jnp.abs(J @ v).max())
    )


@pytest.mark.slow  # ~72 s on a 2-core host (the quick loop stays short)
def test_threshold_gradient_matches_central_difference(lemon_jeffcott):
    """dΩ_th/d(viscosity, preload, pedestal stiffness) by the implicit function theorem, in one
    reverse pass, against central finite differences of the full forward solve."""
    fields = ["viscosity", "preload", "pedestal_ky"]
    getters = {
        "viscosity": lambda s: s.bearings[0].viscosity,
        "preload": lambda s: s.bearings[0].preload,
        "pedestal_ky": lambda s: s.pedestals[0].stiffness_y,
    }

    def om_th(vals):
        s = lemon_jeffcott
        for f, val in zip(fields, vals):
            s = _set(s, f, val)
        return threshold_speed(s, (100.0, 3000.0)).omega_th

    v0 = jnp.array([float(getters[f](lemon_jeffcott)) for f in fields])
    ad = np.array(jax.grad(om_th)(v0))
    for i in range(len(fields)):
        h = 1e-5 * float(v0[i])
        e = jnp.zeros(3).at[i].set(h)
        fd = (float(om_th(v0 + e)) - float(om_th(v0 - e))) / (2 * h)
        np.testing.assert_allclose(ad[i], fd, rtol=1e-5, err_msg=fields[i])


def _set(system, field, val):
    if field == "viscosity":
        b = eqx.tree_at(lambda b: b.viscosity, system.bearings[0], val)
        return eqx.tree_at(lambda s: s.bearings, system, (b, b))
    if field == "preload":
        b = eqx.tree_at(lambda b: b.preload, system.bearings[0], val)
        return eqx.tree_at(lambda s: s.bearings, system, (b, b))
    p = eqx.tree_at(lambda p: p.stiffness_y, system.pedestals[0], val)
    return eqx.tree_at(lambda s: s.pedestals, system, (p, p))


@pytest.mark.slow
def test_vmapped_branch_restarts_only_after_a_failed_speed():
    """At preload 0.8 and L/D 0.7 this journal has no equilibrium inside the clearance at 20 rad/s;
    the next speed restarts from a fresh guess. Batched with a design that never fails (the
    restart's while_loop runs for the batch, its result is kept for the failed member only), each
    member equals its own unbatched branch. Slow only for the ~30 s compile of both branches."""
    base = rj.presets.jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    omegas = jnp.linspace(20.0, 2000.0, 5)

    def branch(m):
        s = rj.design.slenderness().set(rj.design.preload().set(base, m), 0.7)
        br = rj.analysis.equilibrium_branch(s, omegas, throw=False)
        return br.q, br.converged

    ms = jnp.asarray([0.5, 0.8])
    qs, oks = jax.vmap(branch)(ms)
    for i, m in enumerate(ms):
        q1, ok1 = branch(m)
        np.testing.assert_array_equal(np.asarray(oks[i]), np.asarray(ok1))
        good = np.asarray(ok1)
        np.testing.assert_allclose(
            np.asarray(qs[i])[good], np.asarray(q1)[good], rtol=1e-10, atol=1e-14
        )
    assert np.asarray(oks[0]).all()
    assert list(np.asarray(oks[1])) == [False, True, True, True, True]


@pytest.mark.slow  # ~27 s on a 2-core host (the quick loop stays short)
def test_no_crossing_is_a_clear_result(lemon_jeffcott):
    r = threshold_speed(lemon_jeffcott, (50.0, 150.0), n_scan=4, throw=False)
    assert not bool(r.found) and "no Hopf crossing" in r.message
    with pytest.raises(ValueError, match="no Hopf crossing"):
        threshold_speed(lemon_jeffcott, (50.0, 150.0), n_scan=4)


@pytest.mark.slow  # ~29 s on a 2-core host (the quick loop stays short)
def test_ttmm_system_reproduces_jeffcott():
    """A TTMM rotor built as a Jeffcott rotor (a near-massless, shear-rigid shaft of two segments
    between the bearings, the disk at mid-span, journal masses at the bearings) has the Jeffcott
    equilibrium, and its cylindrical (symmetric) modes are the Jeffcott modes with K_S = 48EI/L³.
    The TTMM rotor also has conical modes, which the symmetric Jeffcott model cannot show; the
    journals' tilt inertia is made small so that their slopes follow the shaft statically, as the
    Jeffcott model assumes."""
    span, d = 1.0, 0.05
    seg = dict(outer_diameter=d, density=1e-3, shear_factor=1e-9)
    n = 2
    rot = rj.rotor.Rotor(
        segments=[rj.rotor.ShaftSegment(length=span / n, **seg) for _ in range(n)],
        disks=[
            rj.rotor.Disk(node=1, mass=80.0, diametral_inertia=2.0, polar_inertia=3.0),
            rj.rotor.Disk(node=0, mass=5.0, diametral_inertia=1e-5, polar_inertia=1e-5),
            rj.rotor.Disk(node=2, mass=5.0, diametral_inertia=1e-5, polar_inertia=1e-5),
        ],
        bearing_nodes=(0, n),
    )
    b = B.ShortBearing(radius=0.03, length=0.015, clearance=8e-5, viscosity=0.015)
    sys_t = rj.system.RotorBearingSystem(rot, (b, b))
    ei = rot.segments[0].bending_stiffness()
    ks = 48 * ei / span**3
    mshaft = float(rot.total_mass()) - 90.0
    sys_j = JeffcottSystem(
        disk_mass=80.0 + mshaft / 2, journal_mass=5.0 + mshaft / 4, shaft_stiffness=ks, bearing=b
    )
    om = 400.0
    qt = equilibrium(sys_t, om).q
    qj = equilibrium(sys_j, om).q
    jt = sys_t.journal_relative(qt)[0]
    jj = sys_j.journal_relative(qj)[0]
    np.testing.assert_allclose(
        [float(jt[0]), float(jt[1])], [float(jj[0]), float(jj[1])], rtol=1e-6
    )
    lam_t = np.linalg.eigvals(np.array(jacobian(sys_t, qt, om)))
    lam_j = np.linalg.eigvals(np.array(jacobian(sys_j, qj, om)))
    for lam in lam_j:
        nearest = lam_t[np.argmin(np.abs(lam_t - lam))]
        assert abs(nearest - lam) < 1e-3 * abs(lam), (lam, nearest)


@pytest.mark.slow  # ~41 s on a 2-core host (the quick loop stays short)
def test_structured_jacobian_equals_jacfwd(lemon_jeffcott):
    """`system.jacobian` (assembled from each bearing's 2×4 coefficients, four tangents per
    Reynolds solve) equals `jax.jacfwd(system.f)` to round-off, and `linearise`'s f equals `f`:
    on the lemon-bore Jeffcott rotor, and on a TTMM rotor with two different bearings on flexible
    pedestals, at a state with velocities (so the damping coefficients enter)."""
    seg = dict(outer_diameter=0.05, density=7800.0)
    rot = rj.rotor.Rotor(
        segments=[rj.rotor.ShaftSegment(length=0.4, **seg) for _ in range(3)],
        disks=[rj.rotor.Disk(node=1, mass=40.0, diametral_inertia=1.0, polar_inertia=1.5)],
        bearing_nodes=(0, 3),
    )
    b1 = B.ShortBearing(radius=0.03, length=0.015, clearance=8e-5, viscosity=0.015)
    b2 = B.ShortBearing(radius=0.03, length=0.02, clearance=1e-4, viscosity=0.02)
    ped = Pedestal(
        mass_x=20.0, mass_y=25.0, stiffness_x=2e7, stiffness_y=3e7, damping_x=2e3, damping_y=3e3
    )
    ttmm = rj.system.RotorBearingSystem(rot, (b1, b2), (ped, None))
    for system, om in ((lemon_jeffcott, 400.0), (ttmm, 400.0)):
        q = equilibrium(system, om).q
        n = q.shape[0]
        q = q + 1e-2 * jnp.max(jnp.abs(q)) * jnp.sin(1.0 + jnp.arange(n))
        ref = jax.jacfwd(lambda z, system=system, om=om: system.f(z, om))(q)
        got = system.jacobian(q, om)
        err = float(jnp.max(jnp.abs(got - ref)) / jnp.max(jnp.abs(ref)))
        assert err < 1e-13, (n, err)
        # `linearise` gives f and J from the same film pass
        f, J = system.linearise(q, om)
        f_ref = system.f(q, om)
        assert float(jnp.max(jnp.abs(f - f_ref)) / jnp.max(jnp.abs(f_ref))) < 1e-14
        np.testing.assert_array_equal(np.asarray(J), np.asarray(got))
        # with `speed=True`, ∂f/∂Ω from the same pass: the derivative of f in the speed
        f2, J2, f_w = system.linearise(q, om, speed=True)
        w_ref = jax.jvp(lambda w, system=system, q=q: system.f(q, w), (om,), (1.0,))[1]
        err = float(jnp.max(jnp.abs(f_w - w_ref)) / jnp.max(jnp.abs(w_ref)))
        assert err < 1e-13, (n, err)
        np.testing.assert_array_equal(np.asarray(f2), np.asarray(f))
        np.testing.assert_array_equal(np.asarray(J2), np.asarray(J))


def test_linear_stability_modes_and_campbell(lemon_jeffcott):
    st = linear_stability(lemon_jeffcott, 300.0)
    m = st.modes
    pairs = m.eigenvalues[m.eigenvalues.imag > 0]
    logdec = -2 * np.pi * pairs.real / pairs.imag
    assert np.all(np.diff(np.array(logdec)) >= -1e-12)  # least damped first
    np.testing.assert_allclose(
        np.array(m.damping_ratio[:1]), np.array(-pairs.real[:1] / jnp.abs(pairs[:1]))
    )
    omegas = jnp.linspace(200.0, 1200.0, 12)
    camp = rj.analysis.campbell(lemon_jeffcott, omegas)
    lam, vec = np.array(camp.eigenvalues), np.array(camp.eigenvectors)
    br = rj.analysis.equilibrium_branch(lemon_jeffcott, omegas)
    for s_, om in enumerate(omegas):
        true = np.linalg.eigvals(np.array(jacobian(lemon_jeffcott, br.q[s_], om)))
        assert (
            np.abs(true[None, :] - lam[s_][:, None]).min(axis=1).max() < 1e-8 * np.abs(true).max()
        )
    # each column follows one mode: consecutive eigenvectors of a column stay alike (MAC)
    for s_ in range(1, len(omegas)):
        a, b = vec[s_ - 1], vec[s_]
        mac = np.abs(np.sum(a.conj() * b, axis=0)) ** 2 / (
            np.sum(np.abs(a) ** 2, 0) * np.sum(np.abs(b) ** 2, 0)
        )
        assert mac.min() > 0.8, (s_, mac)
    ld = np.array(camp.log_decrement)
    assert ld.shape == lam.shape and np.isfinite(ld).all()


def test_nonautonomous_rhs_unbalance_and_runup():
    b = B.ShortBearing(radius=R, length=L_SHORT, clearance=C, viscosity=0.02)
    u = rj.system.Unbalance(node=0, magnitude=1e-3)
    s = JeffcottSystem(
        disk_mass=90.0, journal_mass=5.0, shaft_stiffness=1e7, bearing=b, unbalance=u
    )
    q = equilibrium(s, 300.0).q
    t = 0.01
    d = s.f(q, 300.0, t) - s.f(q, 300.0)
    ph = 300.0 * t
    np.testing.assert_allclose(float(d[1]) * 90.0, -1e-3 * 300.0**2 * np.sin(ph), rtol=1e-10)
    np.testing.assert_allclose(float(d[3]) * 90.0, 1e-3 * 300.0**2 * np.cos(ph), rtol=1e-10)
    ramp = rj.system.LinearRamp(omega0=0.0, rate=1000.0)
    dr = s.f(q, ramp, 0.3) - s.f(q, 300.0)
    ph = 0.5 * 1000.0 * 0.3**2  # Eq. 21, plus the tangential U·Ω̇ term
    np.testing.assert_allclose(
        float(dr[3]) * 90.0, 1e-3 * (300.0**2 * np.cos(ph) + 1000.0 * np.sin(ph)), rtol=1e-9
    )
    with pytest.raises(ValueError, match="speed profile"):
        s.f(q, ramp)


def test_bad_system_input():
    b = B.ShortBearing(radius=R, length=L_SHORT, clearance=C, viscosity=0.02)
    rot = rj.rotor.Rotor(
        segments=[rj.rotor.ShaftSegment(length=0.5, outer_diameter=0.05)] * 2, bearing_nodes=(0, 2)
    )
    with pytest.raises(ValueError, match="bearings"):
        rj.system.RotorBearingSystem(rot, (b,))
    with pytest.raises(ValueError, match="bearing"):
        JeffcottSystem(disk_mass=1.0, journal_mass=1.0, shaft_stiffness=1.0, bearing="oil")
    with pytest.raises(ValueError, match="disk_mass"):
        JeffcottSystem(disk_mass=-1.0, journal_mass=1.0, shaft_stiffness=1.0, bearing=b)
    s = rigid_rotor(100.0)
    with pytest.raises(ValueError, match="guess"):
        equilibrium(s, 300.0, guess=jnp.zeros(3))
    with pytest.raises(ValueError, match="omega"):
        equilibrium(s, -1.0)
    with pytest.raises(ValueError, match="omega_range"):
        threshold_speed(s, (300.0, 100.0))


def test_equilibrium_failure_names_speed_and_residual():
    """A Newton that cannot converge (one step allowed) reports Ω and the last residual."""
    s = rigid_rotor(100.0)
    with pytest.raises(ValueError, match=r"omega = 300 rad/s.*residual"):
        equilibrium(s, 300.0, guess=equilibrium(s, 300.0).q * 1.3, max_steps=1)


@pytest.mark.slow
def test_lemon_bore_fdm_and_short_bearing_agree_as_ld_to_zero():
    """A finite-difference two-pad bearing without preload (pads 0–π and π–2π, so only the two
    split lines differ from the 360° film) approaches the short bearing's Ω_th as L/D → 0."""
    errs = []
    for ld in [0.1, 0.05, 0.025]:
        L = ld * 2 * R
        kw = dict(radius=R, length=L, clearance=C, viscosity=0.02)
        mass = 30.0 * (ld / 0.1) ** 3  # keep the Sommerfeld number (∝ L³/M) fixed
        ks = 2e3 * mass * G / C
        short = JeffcottSystem(
            disk_mass=0.9 * mass,
            journal_mass=0.05 * mass,
            shaft_stiffness=ks,
            bearing=B.ShortBearing(**kw),
        )
        fdm_b = B.LemonBoreBearing(
            preload=0.0, pads=((0.0, np.pi), (np.pi, 2 * np.pi)), grid=(16, 128), **kw
        )
        fdm = eqx.tree_at(lambda s: s.bearings, short, (fdm_b, fdm_b))
        a = float(threshold_speed(short, (50.0, 5000.0), n_scan=30).omega_th)
        f = float(threshold_speed(fdm, (50.0, 5000.0), n_scan=30).omega_th)
        errs.append(abs(f / a - 1))
    assert errs[2] < errs[1] < errs[0] and errs[2] < 0.03, errs
