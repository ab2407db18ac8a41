"""Tilting-pad journal bearings: the pad film, the pad states in the system, the joint static
solve, the full and frequency-reduced coefficients.

References:
- Someya (ed.), Journal-Bearing Databook, Springer 1989, tilting-pad Tables 24, 25 (4 pads × 80°)
  and 40, 41 (5 pads × 60°): load between pads, centred pivots, L/D = 0.5, massless pads,
  isoviscous, the Reynolds (Swift–Stieber) condition; S = μNLD(R/C_p)²/W, ε = e/C_b,
  K = kC_p/W, C = cC_pω/W, synchronous; x along the load. Three significant figures.
- The limit case: one pad with its pivot locked is a `PartialArcBearing` of the same arc.
- The independent check of the reduced coefficients: the full model's own linearisation
  (`film_loads`, pads as first-order states) driven by harmonic journal motion, by a linear solve.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rotorjax.analysis import equilibrium, hopf, linear_stability, threshold_speed
from rotorjax.bearing import (
    PartialArcBearing,
    TiltingPadBearing,
    coefficients,
    sanity_warnings,
    static_solution,
)
from rotorjax.bearing._checks import unloaded_pads
from rotorjax.system import JeffcottSystem

R, L, C_B, MU = 0.05, 0.05, 100e-6, 0.02
GRID = (8, 24)


def _tpjb(**kw):
    base = dict(
        radius=R,
        length=L,
        clearance=C_B,
        viscosity=MU,
        n_pads=4,
        pad_arc=np.deg2rad(72.0),
        pivot_offset=0.5,
        preload=0.5,
        load_on_pad=False,
        pad_mass=1.0,
        pad_inertia=1e-3,
        grid=GRID,
    )
    return TiltingPadBearing(**{**base, **kw})


# ---- the film ----------------------------------------------------------------------------------


def test_single_locked_pad_is_a_partial_arc_bearing():
    """One pad at rest (no tilt, no preload) is the partial-arc bearing of its arc: the same
    force, pressure and coefficients to round-off (1e-12)."""
    tp = _tpjb(n_pads=1, pad_arc=np.deg2rad(120.0), preload=0.0, load_on_pad=True)
    arcs = tp.pad_arcs()
    np.testing.assert_allclose(np.rad2deg(arcs[0]), [210.0, 330.0], atol=1e-12)
    pa = PartialArcBearing(
        radius=R, length=L, clearance=C_B, viscosity=MU, pads=tuple(map(tuple, arcs)), grid=GRID
    )
    for state in [(0.2, -0.4, 1e-3, -2e-3), (-0.1, -0.7, 0.0, 0.0), (0.3, -0.2, -4e-3, 1e-3)]:
        x, y, vx, vy = C_B * state[0], C_B * state[1], state[2], state[3]
        f_tp = np.asarray(tp.force(x, y, vx, vy, 300.0, tp.zero_pad_states()))
        f_pa = np.asarray(pa.force(x, y, vx, vy, 300.0))
        assert np.max(np.abs(f_pa)) > 10.0
        np.testing.assert_allclose(f_tp, f_pa, rtol=1e-12, atol=1e-12 * np.max(np.abs(f_pa)))
    k_tp = coefficients(tp, 0.1 * C_B, -0.5 * C_B, 300.0)
    k_pa = coefficients(pa, 0.1 * C_B, -0.5 * C_B, 300.0)
    np.testing.assert_allclose(k_tp.K, k_pa.K, rtol=1e-12, atol=1e-12 * np.max(np.abs(k_pa.K)))
    np.testing.assert_allclose(k_tp.C, k_pa.C, rtol=1e-12, atol=1e-12 * np.max(np.abs(k_pa.C)))
    p_tp = tp.pressure(0.1 * C_B, -0.5 * C_B, 0.0, 0.0, 300.0).p
    p_pa = pa.pressure(0.1 * C_B, -0.5 * C_B, 0.0, 0.0, 300.0).p
    np.testing.assert_allclose(p_tp, p_pa, rtol=1e-12, atol=1e-12 * float(np.max(p_pa)))


def test_tilt_moves_the_pad_and_moment_is_its_generalized_force():
    """The film thickness follows h = c_p − (c_p − c_b)cos(θ−θ_k) − (R + t)δ sin(θ−θ_k) − e·n,
    and the pad moment is the virtual work of the pressure, −∂/∂δ of nothing but ∫p ∂h/∂δ dA: by
    the chain rule, M_k·δδ equals ∫ p δh dA computed from the pressure field (trapezoid, same
    grid; agreement to the quadrature's O(Δ²) of the positive-part reconstruction, 2%)."""
    tp = _tpjb(pad_thickness=0.01)
    s = jnp.zeros((4, 2)).at[:, 0].set(jnp.array([1e-3, -5e-4, 8e-4, 2e-4]))
    x, y = 0.05 * C_B, -0.4 * C_B
    field = tp.pressure(x, y, 0.0, 0.0, 300.0, s)
    th = tp.pivot_angles()
    theta = np.asarray(field.theta)
    cp = C_B / (1 - 0.5)
    lever = R + 0.01
    h_expect = (
        cp
        - (cp - C_B) * np.cos(theta - th[:, None])
        - lever * np.asarray(s[:, 0])[:, None] * np.sin(theta - th[:, None])
        - x * np.cos(theta)
        - y * np.sin(theta)
    )
    np.testing.assert_allclose(field.film, h_expect, rtol=1e-12, atol=1e-18)
    _, _, moments, _ = tp.pad_loads(x, y, 0.0, 0.0, 300.0, s)
    p = np.asarray(field.cavitated)  # (pads, axial, θ)
    dz = L / GRID[0]
    p_z = np.trapezoid(p, dx=dz, axis=1)
    dth = theta[:, 1] - theta[:, 0]
    direct = -lever * np.trapezoid(p_z * np.sin(theta - th[:, None]), dx=dth[:, None]) * R
    loaded = np.abs(direct) > 1e-3 * np.max(np.abs(direct))
    np.testing.assert_allclose(np.asarray(moments)[loaded], direct[loaded], rtol=2e-2)
    assert np.max(np.abs(direct)) > 1.0


def test_errors_name_the_argument():
    with pytest.raises(ValueError, match="n_pads"):
        _tpjb(n_pads=0)
    with pytest.raises(ValueError, match="pad_arc"):
        _tpjb(n_pads=4, pad_arc=np.deg2rad(100.0))
    with pytest.raises(ValueError, match="pivot_offset"):
        _tpjb(pivot_offset=1.0)
    with pytest.raises(ValueError, match="preload"):
        _tpjb(preload=1.0)
    with pytest.raises(ValueError, match="pad_inertia"):
        _tpjb(pad_inertia=0.0)
    with pytest.raises(ValueError, match="pad_states has shape"):
        _tpjb().force(0.0, -1e-5, 0.0, 0.0, 300.0, jnp.zeros((3, 2)))
    with pytest.raises(ValueError, match="reaches the bearing shell"):
        _tpjb().force(0.0, -1.01 * C_B * np.sqrt(2), 0.0, 0.0, 300.0)


# ---- the static solution and coefficients ------------------------------------------------------


@pytest.fixture(scope="module")
def lbp4():
    """4 pads, load between pads, preload 0.5, at a moderate load (ε ≈ 0.55)."""
    tp = _tpjb()
    return tp, static_solution(tp, 2000.0, 300.0)


def test_static_solution_balances_the_load_and_the_pads(lbp4):
    tp, r = lbp4
    fx, fy, mom, _ = tp.pad_loads(r.x, r.y, 0.0, 0.0, 300.0, r.pad_states)
    np.testing.assert_allclose([fx, fy], [0.0, 2000.0], atol=1e-9 * 2000.0)
    assert float(jnp.max(jnp.abs(mom))) < 1e-9 * 2000.0 * R
    assert 0.3 < float(r.eccentricity_ratio) < 0.8
    # centred pivots, symmetric pads about the load line: no attitude angle
    assert abs(float(r.attitude_angle)) < 1e-9
    # the loaded pads (225°, 315°) tilt to close their trailing edges (δ > 0)
    assert float(r.pad_states[0, 0]) > 0 and float(r.pad_states[3, 0]) > 0
    assert r.pad_coefficients.K.shape == (6, 6)
    assert r.pad_coefficients.dofs[:3] == ("x", "y", "pad 0 tilt")


def test_symmetric_tilting_pads_have_no_cross_coupling(lbp4):
    """Centred pivots, load between pads: the reduced K_xy/K_xx is ≪ 1 (the pad inertia's share
    at ω = Ω only), against the same pads locked at their tilts, a fixed-pad bearing, whose cross
    terms are of the order of its direct ones."""
    tp, r = lbp4
    k = np.asarray(r.coefficients.K)
    assert abs(k[0, 1]) / k[0, 0] < 1e-2 and abs(k[1, 0]) / k[1, 1] < 1e-2
    # massless pads (the reduction at ω → 0 of the same linearisation): none at all
    k0 = np.asarray(r.pad_coefficients.reduced(1e-3).K)
    assert abs(k0[0, 1]) / k0[0, 0] < 1e-6 and abs(k0[1, 0]) / k0[1, 1] < 1e-6
    fixed = coefficients(tp.locked(r.pad_states), r.x, r.y, 300.0)
    kf = np.asarray(fixed.K)
    print(f"\nK_xy/K_xx: tilting {k[0, 1] / k[0, 0]:.2e}, fixed {kf[0, 1] / kf[0, 0]:.2f}")
    assert abs(kf[0, 1]) / kf[0, 0] > 0.2


def test_reduced_coefficients_equal_the_harmonic_response(lbp4):
    """K(ω) + iωC(ω) from the condensation equals the film's response to journal motion
    r̂ e^{iωt} of the full model, the pads as first-order states (ṡ = g(r, ṙ, s) from
    `film_loads`, linearised by autodiff): (iω − ∂g/∂s) ŝ = (∂g/∂r + iω ∂g/∂ṙ) r̂, F̂ = (∂F/∂r +
    iω ∂F/∂ṙ) r̂ + ∂F/∂s ŝ, one linear solve per ω (1e-9 of |Z|)."""
    tp, r = lbp4
    s0 = jnp.asarray(r.pad_states).reshape(-1)
    z0 = jnp.concatenate([jnp.stack([r.x, r.y, 0.0, 0.0]), s0])

    def out(z):
        fx, fy, rates = tp.film_loads(z[0], z[1], z[2], z[3], 300.0, z[4:])
        return jnp.concatenate([jnp.stack([fx, fy]), rates])

    jac = np.asarray(jax.jacfwd(out)(z0))
    f_r, f_v, f_s = jac[:2, :2], jac[:2, 2:4], jac[:2, 4:]
    g_r, g_v, g_s = jac[2:, :2], jac[2:, 2:4], jac[2:, 4:]
    for w in (50.0, 300.0, 2000.0):
        s_hat = np.linalg.solve(1j * w * np.eye(g_s.shape[0]) - g_s, g_r + 1j * w * g_v)
        z_full = -(f_r + 1j * w * f_v + f_s @ s_hat)
        red = r.pad_coefficients.reduced(w)
        z_red = np.asarray(red.K) + 1j * w * np.asarray(red.C)
        np.testing.assert_allclose(z_red, z_full, atol=1e-9 * np.max(np.abs(z_full)))
    # the synchronous set is the one reported
    np.testing.assert_allclose(r.coefficients.K, r.pad_coefficients.reduced(300.0).K, rtol=1e-12)
    # and it depends on the frequency (the pads move)
    assert not np.allclose(
        r.pad_coefficients.reduced(50.0).K, r.pad_coefficients.reduced(2000.0).K, rtol=1e-2
    )


# Someya's rows: (S, ε, K_xx, K_yy, C_xx, C_yy), x along the load.
SOMEYA = {
    # Table 25: 4 pads × 80°, m = 0.5; Table 24: the same with m = 0.
    (4, 80.0): {
        0.5: [
            (0.474, 0.2, 8.03, 8.03, 8.49, 8.49),
            (0.15, 0.5, 5.13, 5.13, 4.08, 4.08),
            (0.0797, 0.7, 5.48, 5.48, 3.48, 3.48),
        ],
        0.0: [
            (1.59, 0.3, 1.46, 1.46, 4.37, 4.37),
            (0.756, 0.5, 1.94, 1.94, 3.33, 3.33),
            (0.381, 0.7, 2.65, 2.65, 3.06, 3.06),
        ],
    },
    # Table 41: 5 pads × 60°, m = 0.5; Table 40: m = 0.
    (5, 60.0): {
        0.5: [
            (1.23, 0.1, 15.0, 14.4, 17.7, 17.4),
            (0.349, 0.3, 6.65, 5.17, 6.56, 5.61),
            (0.168, 0.5, 6.12, 3.9, 4.84, 3.48),
            (0.067, 0.7, 7.55, 4.22, 4.22, 2.58),
        ],
        0.0: [(1.8, 0.3, 1.95, 1.03, 4.76, 2.51), (0.837, 0.5, 2.55, 1.35, 3.97, 2.10)],
    },
}


@pytest.mark.slow  # ~40 s per case on a 2-core host (the quick loop stays short)
@pytest.mark.parametrize("pads", [(4, 80.0), (5, 60.0)], ids=["4x80", "5x60"])
def test_someya_tables(pads):
    """Static and synchronously reduced coefficients against Someya's tables, on his grid
    (12 × 30 per pad for 4 pads; 20 × 60 for 5, here 12 × 30 too: 20 × 60 moves every figure by
    < 1%). Tolerances, from the tables' three figures and the model error both codes share (the
    same rows from ROSS 3.1's independent finite-element TiltingPad differ by the same amounts,
    benchmarks/README.md): ε within 0.025; K and C within 5% at m = 0.5 and 7% at m = 0, where
    the unloaded pads' edge makes the stiffness sensitive."""
    n, arc = pads
    n_mu = 50.0  # rev/s
    omega = 2 * np.pi * n_mu
    tp = _tpjb(
        n_pads=n,
        pad_arc=np.deg2rad(arc),
        preload=0.5,
        pad_mass=1e-6,
        pad_inertia=1e-12,
        grid=(12, 30),
        cavitation="reynolds",
    )
    worst = {}
    for m, rows in SOMEYA[pads].items():
        b = tp.replace(preload=m)
        cp = C_B / (1 - m)
        tol = 0.05 if m > 0 else 0.07
        for s, eps, kxx, kyy, cxx, cyy in rows:
            w = MU * n_mu * L * 2 * R * (R / cp) ** 2 / s
            r = static_solution(b, w, omega)
            k = np.asarray(r.coefficients.K) * cp / w
            c = np.asarray(r.coefficients.C) * cp * omega / w
            mine = np.array([k[1, 1], k[0, 0], c[1, 1], c[0, 0]])
            ref = np.array([kxx, kyy, cxx, cyy])
            rel = mine / ref - 1
            print(
                f"\n{n} pads m={m} S={s}: ε {float(r.eccentricity_ratio):.3f}/{eps}, rel {np.round(rel, 3)}"
            )
            assert abs(float(r.eccentricity_ratio) - eps) < 0.025
            assert np.all(np.abs(rel) < tol)
            # Preload keeps every pad loaded; without it the 4-pad bearing's two upper pads (pivots
            # at 45° and 135°) carry no film, and the sanity check names each of them.
            texts = [t for c, t in sanity_warnings(b, r) if c == "unloaded_pad"]
            if m > 0:
                assert texts == []
            elif n == 4:
                assert unloaded_pads(b, r).tolist() == [False, True, True, False]
                assert [t.split(" (")[0] for t in texts] == ["pad 1", "pad 2"]
            worst[m] = max(worst.get(m, 0.0), float(np.max(np.abs(rel))))
    print(f"\nworst relative difference by preload: {worst}")


@pytest.mark.slow  # ~58 s on a 2-core host (the quick loop stays short)
def test_flexible_pivots():
    """Pads on radially flexible pivots: each spring carries its pad's radial film load
    (k_p ξ_k = F_k), and as k_p grows the bearing tends to the rigid-pivot one (the reduced
    stiffness and the eccentricity converge as 1/k_p: the pivot and film springs in series)."""
    rigid = static_solution(_tpjb(), 2000.0, 300.0)
    k_film = float(rigid.coefficients.K[1, 1])
    errs = []
    for ratio in (10.0, 100.0):
        tp = _tpjb(pivot_stiffness=ratio * k_film)
        r = static_solution(tp, 2000.0, 300.0)
        assert r.pad_states.shape == (4, 4)
        _, _, _, radial = tp.pad_loads(r.x, r.y, 0.0, 0.0, 300.0, r.pad_states)
        np.testing.assert_allclose(
            tp.pivot_stiffness * r.pad_states[:, 2], radial, rtol=1e-8, atol=1e-6
        )
        assert float(jnp.min(r.pad_states[:, 2])) >= 0.0  # the film pushes the pads out
        assert float(r.coefficients.K[1, 1]) < k_film  # softer in series
        errs.append(abs(float(r.coefficients.K[1, 1]) / k_film - 1))
    print(f"\nK_yy relative to rigid pivots at k_p = 10, 100 × K_film: {errs}")
    assert 5.0 < errs[0] / errs[1] < 20.0  # ~10: first order in 1/k_p
    # in a system: 4 states per pad
    sys_ = JeffcottSystem(
        disk_mass=300.0, journal_mass=10.0, shaft_stiffness=5e7,
        bearing=_tpjb(pivot_stiffness=10 * k_film),
    )  # fmt: skip
    np.testing.assert_array_equal(sys_.index.pad(0, 1), [12, 13, 14, 15])
    assert sys_.index.name(14) == "bearing 0 pad 1 pivot"
    eq = equilibrium(sys_, 300.0)
    _assert_structured_derivatives(sys_, eq.q, 300.0)


@pytest.mark.slow  # ~52 s on a 2-core host (the quick loop stays short)
def test_grad_and_vmap_through_the_tilting_pad():
    """jit, vmap and grad compose: d K_yy/d μ through the joint static solve (implicit) against a
    central difference, and the force vmapped over pad states equals the loop."""
    tp = _tpjb()

    def kyy(mu):
        return static_solution(tp.replace(viscosity=mu), 2000.0, 300.0).coefficients.K[1, 1]

    g = jax.grad(kyy)(MU)
    h = 1e-6
    fd = (kyy(MU + h) - kyy(MU - h)) / (2 * h)
    np.testing.assert_allclose(g, fd, rtol=1e-5)
    states = jnp.zeros((3, 4, 2)).at[:, :, 0].set(jnp.linspace(-1e-3, 1e-3, 3)[:, None])
    fv = jax.jit(jax.vmap(lambda s: jnp.stack(tp.force(0.0, -0.3 * C_B, 0.0, 0.0, 300.0, s))))(
        states
    )
    for i in range(3):
        np.testing.assert_allclose(
            fv[i], jnp.stack(tp.force(0.0, -0.3 * C_B, 0.0, 0.0, 300.0, states[i])), rtol=1e-12
        )


# ---- the system --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def heavy_pads():
    """A Jeffcott rotor on 4-pad bearings whose heavy pads (I_p = 0.1 kg·m²) make it lose
    stability in a pad-tilt mode."""
    tp = _tpjb(pad_inertia=0.1)
    return JeffcottSystem(disk_mass=300.0, journal_mass=10.0, shaft_stiffness=5e7, bearing=tp)


def test_pad_states_in_the_system(heavy_pads):
    sys_ = heavy_pads
    idx = sys_.index
    assert sys_.n_states == 8 + 4 * 2
    np.testing.assert_array_equal(idx.pad(0, 2), [12, 13])
    np.testing.assert_array_equal(idx.pad(1, 2), [12, 13])  # the two ends share the journal
    assert idx.name(12) == "bearing 0 pad 2 tilt" and idx.name(13) == "bearing 0 pad 2 tilt_rate"
    assert idx.name(4) == "node 1 x"
    with pytest.raises(ValueError, match="pad index"):
        idx.pad(0, 4)
    eq = equilibrium(sys_, 300.0)
    assert bool(eq.converged)
    r = static_solution(sys_.bearing, 0.5 * float(sys_.rotor_mass()) * sys_.g, 300.0)
    np.testing.assert_allclose(eq.q[idx.bearing_states(0)], r.pad_states.reshape(-1), atol=1e-12)
    # the assembled Jacobian (4 + 8 tangents through the film) is jacfwd of f
    _assert_structured_derivatives(sys_, eq.q, 300.0)


def _assert_structured_derivatives(sys_, q, omega):
    """The assembled Jacobian is `jax.jacfwd` of f at q; `linearise` gives f (the pads' own rates
    after the rotor's rows) and that Jacobian from one pass, at a state off q too."""
    jac = sys_.jacobian(q, omega)
    full = jax.jacfwd(lambda z: sys_.f(z, omega))(q)
    np.testing.assert_allclose(jac, full, rtol=1e-10, atol=1e-10 * float(jnp.max(jnp.abs(full))))
    q1 = q + 1e-3 * jnp.max(jnp.abs(q)) * jnp.sin(1.0 + jnp.arange(q.shape[0]))
    f, J = sys_.linearise(q1, omega)
    f_ref = sys_.f(q1, omega)
    np.testing.assert_allclose(f, f_ref, rtol=1e-12, atol=1e-12 * float(jnp.max(jnp.abs(f_ref))))
    np.testing.assert_array_equal(np.asarray(J), np.asarray(sys_.jacobian(q1, omega)))
    # ∂f/∂Ω as the same pass's fifth tangent (the pads' own rates included)
    f_w = sys_.linearise(q1, omega, speed=True)[2]
    w_ref = jax.jvp(lambda w: sys_.f(q1, w), (jnp.asarray(omega, q1.dtype),), (1.0,))[1]
    np.testing.assert_allclose(f_w, w_ref, rtol=1e-10, atol=1e-10 * float(jnp.max(jnp.abs(w_ref))))


def _max_real(sys_, omega):
    lam = np.asarray(linear_stability(sys_, omega).modes.eigenvalues)
    return np.max(lam.real[lam.imag > 1e-6])


@pytest.mark.slow  # ~55 s on a 2-core host (the quick loop stays short)
def test_threshold_equals_eigenvalue_bisection(heavy_pads):
    """threshold_speed (the extended Hopf system, Newton) against a bisection on the largest real
    part of the oscillatory eigenvalues (40 halvings of [300, 1000] rad/s)."""
    th = threshold_speed(heavy_pads, (300.0, 1000.0))
    lo, hi = 300.0, 1000.0
    assert _max_real(heavy_pads, lo) < 0 < _max_real(heavy_pads, hi)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _max_real(heavy_pads, mid) < 0 else (lo, mid)
    print(f"\nΩ_th: Newton {float(th.omega_th):.9f}, bisection {0.5 * (lo + hi):.9f} rad/s")
    np.testing.assert_allclose(float(th.omega_th), 0.5 * (lo + hi), rtol=1e-9)


@pytest.fixture(scope="module")
def heavy_hopf(heavy_pads):
    return hopf(heavy_pads, (300.0, 1000.0))


@pytest.mark.slow
def test_sweep_over_pad_inertia(heavy_pads, heavy_hopf):
    """`sweep` runs unchanged on tilting pads: over the pad inertia its Ω_th and Hopf type equal
    `hopf` point by point (at I_p = 0.1 the heavy-pad case; at 0.08 the type has turned
    subcritical, a degenerate Hopf point lies between)."""
    from rotorjax.analysis import sweep

    res = sweep(
        lambda p: heavy_pads.replace(pad_inertia=p),
        jnp.array([0.08, 0.1]),
        (300.0, 1000.0),
        progress=False,
    )
    assert np.all(np.asarray(res.found))
    np.testing.assert_allclose(res.omega_th[1], heavy_hopf.omega_th, rtol=1e-9)
    assert bool(res.supercritical[1]) and not bool(res.supercritical[0])
    h08 = hopf(heavy_pads.replace(pad_inertia=0.08), (300.0, 1000.0))
    np.testing.assert_allclose(res.omega_th[0], h08.omega_th, rtol=1e-9)
    assert not bool(h08.supercritical)


@pytest.mark.slow
def test_hopf_type_by_simulation(heavy_pads, heavy_hopf):
    """The pad-tilt Hopf point is supercritical (Re c1 < 0), and simulation confirms it.

    - Harmonic balance finds the stable cycle born at Ω_th; its journal amplitude tends to the
      normal form's √δ law as δ → 0 (within 1% at 0.003 c_b). The branch then steepens early (at
      δ = 1.8e-4 the cycle is 1.75× the normal form's 0.03 c_b), and at δ = 3e-3 it is a small
      cycle of ~0.06 c_b, stable (multipliers inside the unit circle).
    - Long simulations there from 0.8× and 1.2× that cycle both settle on it (within 1.5% after
      8 s, some 220 periods): a small, stable whirl born at Ω_th, no jump.
    """
    from rotorjax.analysis import harmonic_balance, simulate

    h = heavy_hopf
    assert bool(h.supercritical)
    jx = heavy_pads.index.journal(0)[0]

    def semi(x):
        x = np.asarray(x)
        return 0.5 * (x.max() - x.min())

    a1 = float(h.journal_amplitude(1.01 * h.omega_th)) / C_B
    delta = 0.01 * (0.003 / a1) ** 2  # predicted 0.003 c_b
    w_small = float(h.omega_th) * (1 + delta)
    po_small = harmonic_balance(heavy_pads, w_small, h)
    ratio = semi(po_small.orbit[:, jx]) / float(h.journal_amplitude(w_small))
    print(
        f"\nΩ_th {float(h.omega_th):.3f} rad/s, ω0 {float(h.omega0):.3f}; harmonic balance / "
        f"normal form at 0.003 c_b: {ratio:.4f}"
    )
    assert abs(ratio - 1) < 0.01
    omega = float(h.omega_th) * (1 + 3e-3)
    po = harmonic_balance(heavy_pads, omega, h, n_harmonics=16)
    a_hb = semi(po.orbit[:, jx])
    mult = np.sort(np.abs(np.asarray(po.multipliers)))
    assert mult[-1] == pytest.approx(1.0, abs=1e-4) and mult[-2] < 1  # stable (one trivial)
    assert a_hb < 0.1 * C_B
    period = float(po.period)
    t_end = 8.0
    print(f"  at 1.003 Ω_th: cycle {a_hb / C_B:.4f} c_b, multipliers {mult[-3:]}")
    for factor in (0.8, 1.2):
        q0 = po.state + (factor - 1) * (po.state - h.q_star)
        ts = t_end - 4 * period + np.arange(200) * period / 50
        r = simulate(heavy_pads, omega, q0, t_end, saveat=ts, rtol=1e-9)
        assert r.succeeded, r.message
        settled = semi(r.qs[:, jx]) / a_hb
        print(f"  start {factor}× the cycle: settled at {settled:.4f}× its amplitude")
        assert abs(settled - 1) < 0.015


# ---- model files and the CLI -------------------------------------------------------------------


def test_cli_bearing_reports_the_pads(capsys):
    """`rotorjax bearing --type tilting-pad`: the JSON equals `static_solution` of the bearing
    the flags describe, with one row per pad; a missing pad inertia is an input error naming it."""
    import json

    from rotorjax.cli import main
    from rotorjax.model import ModelError  # noqa: F401  (the error the CLI turns into exit 2)

    flags = [
        "--type", "tilting-pad", "--radius", "0.05", "--length", "0.05", "--clearance", "100e-6",
        "--viscosity", "0.02", "--n-pads", "4", "--pad-arc", "72", "--preload", "0.5",
        "--load-on-pad", "false", "--grid", "8x24", "--load", "2000", "--omega", "300",
    ]  # fmt: skip
    assert main(["bearing", "--json", *flags, "--pad-mass", "1", "--pad-inertia", "1e-3"]) == 0
    doc = json.loads(capsys.readouterr().out)
    r = static_solution(_tpjb(), 2000.0, 300.0)
    np.testing.assert_allclose(doc["static"]["eccentricity_ratio"], r.eccentricity_ratio, rtol=1e-9)
    k = doc["coefficients"]["K_N_per_m"]
    np.testing.assert_allclose([k["xx"], k["yy"]], np.diag(r.coefficients.K), rtol=1e-8)
    pads = doc["tilting_pads"]
    assert [round(p["pivot_deg"]) for p in pads] == [315, 45, 135, 225]
    np.testing.assert_allclose([p["tilt_rad"] for p in pads], r.pad_states[:, 0], rtol=1e-9)
    assert all(p["loaded"] for p in pads)
    assert main(["bearing", *flags, "--pad-mass", "1"]) == 2
    assert "pad_inertia is required" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_stability_on_the_tilting_pad_example(capsys):
    """`rotorjax stability examples/jeffcott_tilting_pad.toml`: the journal sits where the bearing
    alone carries half the rotor's weight (`static_solution`, 1e-8), and the rotor stays stable
    over 1000–12000 rpm (no Hopf crossing), where the same rotor on lemon bores does not."""
    import json
    from pathlib import Path

    from rotorjax import model as M
    from rotorjax.cli import main

    path = Path(__file__).resolve().parent.parent / "examples" / "jeffcott_tilting_pad.toml"
    assert main(["stability", "--json", str(path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    e = doc["equilibrium"]
    assert e["converged"] and e["stable"]
    system = M.load(path)
    w = 0.5 * float(system.rotor_mass()) * system.g
    omega = doc["analysis"]["omega_rad_s"]
    r = static_solution(system.bearing, w, omega)
    np.testing.assert_allclose(
        e["journals"][0]["eccentricity_ratio"], r.eccentricity_ratio, rtol=1e-8
    )
    assert not doc["threshold"]["found"]
