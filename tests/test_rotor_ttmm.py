"""The linear TTMM rotor (Appendix 1) against closed forms.

References written here, independent of the library: Euler–Bernoulli beam frequencies, the
Timoshenko simply-supported frequency equation, the classical Timoshenko element stiffness, and the
gyroscopic tilting disk.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _closed_forms import timoshenko_simply_supported

from rotorjax.rotor import (
    Disk,
    NodeState,
    Rotor,
    ShaftSegment,
    plane_state_indices,
    state_index,
)

E, G, RHO = 2.11e11, 8.1e10, 7810.0
NU = E / (2 * G) - 1


def _cowper_solid():
    # Cowper (1966) for a solid circle: κ = 6(1+ν)/(7+6ν); sf = 1/κ.
    return (7 + 6 * NU) / (6 * (1 + NU))


def uniform(length, diameter, n, **kw):
    return Rotor([ShaftSegment(length / n, diameter, **kw)] * n)


def natural_frequencies(rotor, pinned=(), rotary_inertia=True):
    """Ω = 0 bending frequencies [rad/s] of one plane, ascending (rigid modes included).

    `pinned` nodes have w = 0: their w DOFs are removed from the generalized eigenproblem (the
    reaction does no work). `rotary_inertia=False` drops J_D and condenses the rotations out
    statically, which is exact for massless rotations: the Euler–Bernoulli model.
    """
    k = np.asarray(rotor.stiffness())
    m = np.diag(np.asarray(rotor.mass_matrix())).copy()
    n = rotor.n_nodes
    is_w = np.arange(2 * n) % 2 == 0
    keep = np.ones(2 * n, bool)
    keep[[2 * i for i in pinned]] = False
    if not rotary_inertia:
        kww, kwp, kpp = k[np.ix_(is_w, is_w)], k[np.ix_(is_w, ~is_w)], k[np.ix_(~is_w, ~is_w)]
        k = kww - kwp @ np.linalg.solve(kpp, kwp.T)
        m, keep = m[is_w], keep[is_w]
    k, m = k[np.ix_(keep, keep)], m[keep]
    s = 1 / np.sqrt(m)  # M is diagonal and positive: symmetric scaling keeps eigvalsh usable
    lam = np.linalg.eigvalsh(s[:, None] * k * s[None, :])
    return np.sqrt(np.clip(lam, 0.0, None))


def order(ns, errors):
    """Convergence order: minus the slope of log|error| against log N (least squares)."""
    return -np.polyfit(np.log(ns), np.log(np.abs(errors)), 1)[0]


def timoshenko_ss(length, diameter, n, sf):
    """Simply supported Timoshenko beam of this module's steel, mode n [rad/s]."""
    return timoshenko_simply_supported(length, diameter, n, sf, E, G, RHO)


def eb_scale(length, diameter):
    return np.sqrt(E * (np.pi * diameter**4 / 64) / (RHO * np.pi * diameter**2 / 4)) / length**2


# ------------------------------------------------------------------------------------------------
# Natural frequencies and convergence
# ------------------------------------------------------------------------------------------------

L_SLENDER, D_SLENDER = 1.0, 0.02  # L/D = 50
BETA_FF = np.array([4.7300407, 7.8532046, 10.9956078])
# The Euler–Bernoulli limit: shear compliance → 0 (sf = 1e-12 makes Φ ~ 1e-12), no rotary inertia.
EB = dict(shear_factor=1e-12)


def test_free_free_euler_bernoulli_converges_order_2():
    ref = BETA_FF**2 * eb_scale(L_SLENDER, D_SLENDER)
    ns = np.array([16, 24, 32, 48, 64])
    errs = []
    for n in ns:
        w = natural_frequencies(uniform(L_SLENDER, D_SLENDER, n, **EB), rotary_inertia=False)
        # Two rigid modes (translation, tilt) first; they are zero to round-off. eigvalsh's
        # eigenvalues carry an absolute error ~ n·eps·‖A‖ = n·eps·w_max², so a zero mode's
        # frequency is bounded by √(n·eps)·w_max (it reached 0.0072 rad/s at N = 64 against
        # √(n·eps)·w_max = 0.12 rad/s, where a fixed 1e-5·w_1 = 0.0058 rad/s had been the bound).
        assert np.all(w[:2] < np.sqrt(w.size * np.finfo(float).eps) * w[-1])
        errs.append(w[2:5] / ref - 1)
    errs = np.array(errs)
    # Lumped masses misplace inertia by O(h²) (the static field is exact), so expect order 2. The
    # band 1.7–2.3 allows for the pre-asymptotic h⁴ term, which at N = 16 is still a few percent
    # of the error for mode 3.
    for mode in range(3):
        p = order(ns, errs[:, mode])
        assert 1.7 < p < 2.3, (mode, p)
    # Lumped masses underestimate: the frequencies converge from below.
    assert np.all(errs < 0)
    assert np.all(np.abs(errs[-1]) < [1e-3, 2e-3, 3e-3])


def test_simply_supported_euler_bernoulli_converges_order_4():
    """Pinned ends: the sampled sine sin(nπz_k/L) is an exact discrete eigenvector.

    Condensing the massless rotations of a uniform EB beam gives the cubic-spline relation, whose
    symbol is (EI/h³)·12(1 − cos θ)²/(2 + cos θ), θ = nπh/L. With the lumped mass ρAh per node,
    ω_N² = (EI/(ρA h⁴))·12(1 − cos θ)²/(2 + cos θ) = (EI/ρA)(nπ/L)⁴(1 − θ⁴/720 + …): the h²
    terms cancel, so the error is O(h⁴), not O(h²). We check both the closed form of the discrete
    problem (exact up to round-off) and the measured order.
    """
    ref = np.array([(n * np.pi) ** 2 for n in (1, 2, 3)]) * eb_scale(L_SLENDER, D_SLENDER)
    # From N = 12 to 32. At N = 12 mode 3 has θ = π/4, where the terms beyond θ⁴/1440 still add
    # 15% to the error, so its fitted order comes out near 4.1; hence the band 3.7–4.3. Beyond
    # N ≈ 40 the error of mode 1 (1e-8) meets round-off in eigvalsh.
    ns = np.array([12, 16, 24, 32])
    errs = []
    for n in ns:
        rotor = uniform(L_SLENDER, D_SLENDER, n, **EB)
        w = natural_frequencies(rotor, pinned=(0, n), rotary_inertia=False)[:3]
        theta = np.arange(1, 4) * np.pi / n
        discrete = np.sqrt(12 * (1 - np.cos(theta)) ** 2 / (2 + np.cos(theta))) / theta**2
        # cond(K) ~ N⁴ puts eigvalsh's relative error near 1e-10 at N = 32.
        np.testing.assert_allclose(w / ref, discrete, rtol=1e-9)
        errs.append(w / ref - 1)
    errs = np.array(errs)
    for mode in range(3):
        p = order(ns, errs[:, mode])
        assert 3.7 < p < 4.3, (mode, p)
    assert np.all(np.abs(errs[-1]) < [1e-7, 2e-6, 1e-5])


def test_slender_full_model_is_close_to_euler_bernoulli():
    # With shear (Cowper) and rotary inertia, L/D = 50 sits below EB by the Timoshenko correction,
    # ≈ (1 + E·sf/G)(nπ r/L)²/2 with r = D/4: 0.05%, 0.2%, 0.45% for n = 1..3.
    n = 48
    ref_ss = np.array([(k * np.pi) ** 2 for k in (1, 2, 3)]) * eb_scale(L_SLENDER, D_SLENDER)
    w = natural_frequencies(uniform(L_SLENDER, D_SLENDER, n), pinned=(0, n))[:3]
    rel = w / ref_ss - 1
    assert np.all(rel < 0) and np.all(rel > -0.006), rel
    tim = np.array([timoshenko_ss(L_SLENDER, D_SLENDER, k, _cowper_solid()) for k in (1, 2, 3)])
    # Against Timoshenko the remaining error is the O(h²) lumping of rotary inertia: < 2e-5 here.
    np.testing.assert_allclose(w, tim, rtol=2e-5)
    ref_ff = BETA_FF**2 * eb_scale(L_SLENDER, D_SLENDER)
    w_ff = natural_frequencies(uniform(L_SLENDER, D_SLENDER, n))[2:5]
    # Free-free at N = 48: lumping error (≤ 0.32%, previous test) plus the Timoshenko correction.
    assert np.all(np.abs(w_ff / ref_ff - 1) < 0.01)


def test_stubby_simply_supported_converges_to_timoshenko_order_2():
    length, diameter = 0.3, 0.1  # L/D = 3: shear and rotary inertia lower mode 3 by 43%
    sf = _cowper_solid()
    ref = np.array([timoshenko_ss(length, diameter, k, sf) for k in (1, 2, 3)])
    eb = np.array([(k * np.pi) ** 2 for k in (1, 2, 3)]) * eb_scale(length, diameter)
    assert np.all(ref / eb < [0.9, 0.75, 0.6])  # the check is not one EB would pass
    ns = np.array([12, 16, 24, 32, 48, 64])
    errs = np.array(
        [natural_frequencies(uniform(length, diameter, n), pinned=(0, n))[:3] / ref - 1 for n in ns]
    )
    # The static Timoshenko field is exact; lumping ρA and ρI at the nodes costs O(h²). With
    # rotary inertia the sampled sine is no longer an exact eigenvector, so the h² term survives.
    for mode in range(3):
        p = order(ns, errs[:, mode])
        assert 1.7 < p < 2.3, (mode, p)
    assert np.all(np.abs(errs[-1]) < [3e-5, 3e-4, 1e-3])


# ------------------------------------------------------------------------------------------------
# TTMM route == assembled matrix == classical element
# ------------------------------------------------------------------------------------------------


def classical_timoshenko(length, ei, ga_over_sf):
    """Przemieniecki's Timoshenko element on [w1, θ1, w2, θ2], Φ = 12EI·sf/(GA l²)."""
    l = length
    phi = 12 * ei / (ga_over_sf * l**2)
    return (
        ei
        / (l**3 * (1 + phi))
        * np.array(
            [
                [12, 6 * l, -12, 6 * l],
                [6 * l, (4 + phi) * l**2, -6 * l, (2 - phi) * l**2],
                [-12, -6 * l, 12, -6 * l],
                [6 * l, (2 - phi) * l**2, -6 * l, (4 + phi) * l**2],
            ]
        )
    )


def _stepped_rotor():
    segs = [
        ShaftSegment(0.12, 0.08),
        ShaftSegment(0.05, 0.15, inner_diameter=0.04),
        ShaftSegment(0.30, 0.10, youngs_modulus=2.0e11, shear_modulus=7.7e10),
        ShaftSegment(0.02, 0.06, shear_factor=10 / 9),  # short: Φ ≫ 1, shear dominates
        ShaftSegment(0.40, 0.09, density=7850.0),
    ]
    return Rotor(segs, disks=[Disk(2, 30.0, 0.4, 0.8)])


def test_ttmm_equals_assembled_and_classical():
    rotor = _stepped_rotor()
    k = np.asarray(rotor.stiffness())
    # Classical, assembled here from element formulas and section properties computed here.
    ref = np.zeros_like(k)
    for s_idx, s in enumerate(rotor.segments):
        do, di = float(s.outer_diameter), float(s.inner_diameter)
        a_, i_ = np.pi * (do**2 - di**2) / 4, np.pi * (do**4 - di**4) / 64
        nu = float(s.youngs_modulus) / (2 * float(s.shear_modulus)) - 1
        m2 = (di / do) ** 2
        kappa = 6 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)
        sf = 1 / kappa if s.shear_factor is None else float(s.shear_factor)
        ke = classical_timoshenko(
            float(s.length), float(s.youngs_modulus) * i_, float(s.shear_modulus) * a_ / sf
        )
        sl = slice(2 * s_idx, 2 * s_idx + 4)
        ref[sl, sl] += ke
    scale = np.abs(ref).max()
    np.testing.assert_allclose(k, ref, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-14 * scale)
    # TTMM: Eqs. 17–18 on random displacements, node forces = (right) − (left) (Eq. 2).
    rng = np.random.default_rng(0)
    u = rng.standard_normal((4, k.shape[0])) * np.tile([1e-4, 1e-3], rotor.n_nodes)
    for ui in u:
        f_ttmm = np.asarray(rotor.elastic_forces(ui))
        f_mat = -k @ ui
        np.testing.assert_allclose(f_ttmm, f_mat, rtol=0, atol=1e-12 * np.abs(f_mat).max())
    # Rigid motions (translation, tilt) produce no end forces: the field carries no load.
    z = np.asarray(rotor.node_positions())
    rigid = np.stack([0.3e-3 + 2e-3 * z, np.full_like(z, 2e-3)], -1).reshape(-1)
    left, right = rotor.segment_end_forces(rigid)
    assert np.abs(np.asarray(left)).max() < 1e-12 * scale * 1e-3
    assert np.abs(np.asarray(right)).max() < 1e-12 * scale * 1e-3


def test_segment_end_forces_satisfy_field_equilibrium():
    # Massless field: V is constant along the segment, and M_right = M_left − V·l.
    rotor = _stepped_rotor()
    u = np.random.default_rng(1).standard_normal(2 * rotor.n_nodes) * 1e-4
    left, right = (np.asarray(a) for a in rotor.segment_end_forces(u))
    lengths = np.array([float(s.length) for s in rotor.segments])
    np.testing.assert_allclose(right[:, 1], left[:, 1], rtol=1e-12)
    np.testing.assert_allclose(
        right[:, 0],
        left[:, 0] - lengths * left[:, 1],
        rtol=1e-10,
        atol=1e-12 * np.abs(left[:, 0]).max(),
    )


def test_lumped_inertia_and_geometry():
    rotor = _stepped_rotor()
    segs = rotor.segments
    m_seg = np.array([float(s.mass()) for s in segs])
    i_seg = np.array([float(s.density * s.second_moment() * s.length) for s in segs])
    expect_m = np.r_[m_seg / 2, 0] + np.r_[0, m_seg / 2]
    expect_m[2] += 30.0
    np.testing.assert_allclose(rotor.mass(), expect_m, rtol=1e-14)
    expect_jd = np.r_[i_seg / 2, 0] + np.r_[0, i_seg / 2]
    expect_jd[2] += 0.4
    np.testing.assert_allclose(rotor.diametral_inertia(), expect_jd, rtol=1e-14)
    expect_jp = 2 * (np.r_[i_seg / 2, 0] + np.r_[0, i_seg / 2])
    expect_jp[2] += 0.8
    np.testing.assert_allclose(rotor.polar_inertia(), expect_jp, rtol=1e-14)
    np.testing.assert_allclose(rotor.total_mass(), m_seg.sum() + 30.0, rtol=1e-14)
    z = np.r_[0, np.cumsum([0.12, 0.05, 0.3, 0.02, 0.4])]
    np.testing.assert_allclose(rotor.node_positions(), z, rtol=1e-15)
    # Hollow segment: ρ·π(d_o² − d_i²)/4·l.
    np.testing.assert_allclose(m_seg[1], RHO * np.pi * (0.15**2 - 0.04**2) / 4 * 0.05, rtol=1e-14)


def test_state_layout_and_first_order_form():
    rotor = _stepped_rotor()
    n = rotor.n_nodes
    assert rotor.n_states == 8 * n
    assert state_index(2, NodeState.PHI_Y_DOT) == 8 * 2 + 7
    idx = plane_state_indices(n)
    np.testing.assert_array_equal(idx["x"][:4], [0, 4, 8, 12])
    np.testing.assert_array_equal(idx["y_dot"][:4], [3, 7, 11, 15])
    # A·q reproduces Eq. 4 term by term for a random state.
    omega = 150.0
    a = np.asarray(rotor.linear_matrices(omega))
    q = np.random.default_rng(2).standard_normal(8 * n)
    k = np.asarray(rotor.stiffness())
    m, jd, jp = (
        np.asarray(f()) for f in (rotor.mass, rotor.diametral_inertia, rotor.polar_inertia)
    )
    qn = q.reshape(n, 8)
    ux = np.stack([qn[:, 0], qn[:, 4]], -1).reshape(-1)
    uy = np.stack([qn[:, 2], qn[:, 6]], -1).reshape(-1)
    fx, fy = (-k @ ux).reshape(n, 2), (-k @ uy).reshape(n, 2)
    expect = np.stack(
        [
            qn[:, 1],
            fx[:, 0] / m,
            qn[:, 3],
            fy[:, 0] / m,
            qn[:, 5],
            (fx[:, 1] - jp * omega * qn[:, 7]) / jd,
            qn[:, 7],
            (fy[:, 1] + jp * omega * qn[:, 5]) / jd,
        ],
        -1,
    ).reshape(-1)
    np.testing.assert_allclose(a @ q, expect, rtol=1e-12, atol=1e-12 * np.abs(expect).max())
    # External forces and gravity enter the ẋ, ẏ rows only.
    b = np.asarray(rotor.force_matrix())
    f = np.random.default_rng(3).standard_normal(2 * n)
    bf = (b @ f).reshape(n, 8)
    np.testing.assert_allclose(bf[:, 1], f[:n] / m, rtol=1e-14)
    np.testing.assert_allclose(bf[:, 3], f[n:] / m, rtol=1e-14)
    assert np.all(bf[:, [0, 2, 4, 5, 6, 7]] == 0)
    gv = np.asarray(rotor.gravity_vector()).reshape(n, 8)
    np.testing.assert_allclose(gv[:, 3], -9.80665)
    assert np.all(gv[:, [0, 1, 2, 4, 5, 6, 7]] == 0)


# ------------------------------------------------------------------------------------------------
# Gyroscopics
# ------------------------------------------------------------------------------------------------


def _whirl(a, keep, x_rows, y_rows):
    """Eigen-frequencies ω > 0 of the reduced A and each mode's whirl sense.

    For x = Re(X e^{iωt}), y = Re(Y e^{iωt}), forward whirl (from +x towards +y, the spin sense)
    has Y = −iX, so −Im(conj(X)·Y) > 0 for forward and < 0 for backward.
    """
    lam, vec = np.linalg.eig(a[np.ix_(keep, keep)])
    sel = lam.imag > 1e-6
    lam, vec = lam[sel], vec[:, sel]
    order_ = np.argsort(lam.imag)
    lam, vec = lam[order_], vec[:, order_]
    pos = {j: k for k, j in enumerate(np.flatnonzero(keep))}
    xs = vec[[pos[j] for j in x_rows]]
    ys = vec[[pos[j] for j in y_rows]]
    sense = -np.imag(np.sum(np.conj(xs) * ys, axis=0))
    norm = np.sum(np.abs(xs) ** 2 + np.abs(ys) ** 2, axis=0)
    return lam.imag, sense / norm, lam.real


def test_tilting_disk_closed_form():
    # One segment, node 0 clamped, node 1 pinned: only the tilt of node 1 is free, so each plane is
    # J_D·φ̈ + k·φ = moment, and Eq. 2's gyroscopic terms give J_D ω² ∓ J_P Ω ω − k = 0.
    l, d = 0.25, 0.05
    seg = ShaftSegment(l, d)
    disk = Disk(1, 40.0, 0.6, 1.2)
    rotor = Rotor([seg], disks=[disk])
    i_ = np.pi * d**4 / 64
    a_ = np.pi * d**2 / 4
    k_tilt = classical_timoshenko(l, E * i_, G * a_ / _cowper_solid())[3, 3]
    jd = 0.6 + RHO * i_ * l / 2
    jp = 1.2 + RHO * i_ * l  # ρ·2I·l/2
    free = [
        state_index(1, c)
        for c in (NodeState.PHI_X, NodeState.PHI_X_DOT, NodeState.PHI_Y, NodeState.PHI_Y_DOT)
    ]
    keep = np.zeros(rotor.n_states, bool)
    keep[free] = True
    for omega in (0.0, 300.0, 3000.0):
        a = np.asarray(rotor.linear_matrices(omega))
        w, sense, decay = _whirl(
            a, keep, [state_index(1, NodeState.PHI_X)], [state_index(1, NodeState.PHI_Y)]
        )
        assert np.all(np.abs(decay) < 1e-9 * w.max())  # undamped
        root = np.sqrt((jp * omega) ** 2 + 4 * jd * k_tilt)
        fwd, bwd = (jp * omega + root) / (2 * jd), (-jp * omega + root) / (2 * jd)
        np.testing.assert_allclose(w, [bwd, fwd], rtol=1e-12)
        if omega > 0:
            assert sense[0] < -0.49 and sense[1] > 0.49  # circular: |sense| = 1/2


def test_disk_rotor_forward_rises_backward_falls():
    # Pinned–pinned steel shaft, disk at L/4 with a large polar inertia: tilting couples into the
    # low modes, so gyroscopics split each pair. Forward whirl stiffens, backward softens.
    n, length, d = 12, 1.0, 0.05
    rotor = Rotor([ShaftSegment(length / n, d)] * n, disks=[Disk(3, 20.0, 0.5, 1.0)])
    keep = np.ones(rotor.n_states, bool)
    for node in (0, n):
        for c in (NodeState.X, NodeState.X_DOT, NodeState.Y, NodeState.Y_DOT):
            keep[state_index(node, c)] = False
    idx = plane_state_indices(rotor.n_nodes)
    xr = [j for j in idx["x"] if keep[j]]
    yr = [j for j in idx["y"] if keep[j]]

    w0 = natural_frequencies(rotor, pinned=(0, n))[:2]
    a0 = np.asarray(rotor.linear_matrices(0.0))
    w_a0, _, _ = _whirl(a0, keep, xr, yr)
    np.testing.assert_allclose(w_a0[:4], np.repeat(w0, 2), rtol=1e-10)  # Ω = 0: degenerate pairs

    prev_f, prev_b = w0.copy(), w0.copy()
    for omega in (200.0, 400.0, 800.0):
        w, sense, _ = _whirl(np.asarray(rotor.linear_matrices(omega)), keep, xr, yr)
        low = w < 1.5 * w0[1] + 0.5 * omega  # the two lowest pairs, not the shaft's local modes
        fwd = np.sort(w[low & (sense > 0.45)])[:2]
        bwd = np.sort(w[low & (sense < -0.45)])[:2]
        assert fwd.size == 2 and bwd.size == 2, (omega, w[low], sense[low])
        assert np.all(fwd > prev_f) and np.all(bwd < prev_b), (omega, fwd, bwd, prev_f, prev_b)
        prev_f, prev_b = fwd, bwd
    # A sizeable split, not round-off: several percent at 800 rad/s.
    assert (prev_f[1] - prev_b[1]) / w0[1] > 0.05


# ------------------------------------------------------------------------------------------------
# Composition with jit and grad
# ------------------------------------------------------------------------------------------------


def _weighted_stiffness(diameter, modulus):
    segs = [ShaftSegment(0.2, diameter, youngs_modulus=modulus)] * 4 + [ShaftSegment(0.1, 0.07)]
    rotor = Rotor(segs)
    k = rotor.stiffness()
    w = jnp.cos(jnp.arange(k.size).reshape(k.shape))  # a fixed generic weighting
    return jnp.sum(w * k) / 1e6


def _first_frequency(diameter, modulus):
    rotor = Rotor([ShaftSegment(0.2, diameter, youngs_modulus=modulus)] * 5)
    keep = np.array([1, 2, 3, 4, 5, 6, 7, 8, 9, 11])  # drop w_0 and w_5: pinned ends
    k = rotor.stiffness()[np.ix_(keep, keep)]
    s = 1 / jnp.sqrt(jnp.diag(rotor.mass_matrix())[keep])
    return jnp.sqrt(jnp.linalg.eigvalsh(s[:, None] * k * s[None, :])[0])


@pytest.mark.parametrize("fn", [_weighted_stiffness, _first_frequency])
def test_jit_and_grad_agree_with_eager_and_finite_differences(fn):
    d0, e0 = 0.06, 2.05e11
    eager = fn(d0, e0)
    # jit may fuse and reorder; eigvalsh then differs by round-off times the spread of the
    # eigenvalues (λ_max/λ_1 ~ 1e3 here), so 1e-10 rather than 1e-15.
    np.testing.assert_allclose(jax.jit(fn)(d0, e0), eager, rtol=1e-10)
    g_eager = jax.grad(fn, argnums=(0, 1))(d0, e0)
    g_jit = jax.jit(jax.grad(fn, argnums=(0, 1)))(d0, e0)
    np.testing.assert_allclose(g_jit, g_eager, rtol=1e-10)
    # Central differences, step ~ eps^(1/3)·x: truncation and round-off both near 1e-10 relative.
    hd, he = 1e-5 * d0, 1e-5 * e0
    fd_d = (fn(d0 + hd, e0) - fn(d0 - hd, e0)) / (2 * hd)
    fd_e = (fn(d0, e0 + he) - fn(d0, e0 - he)) / (2 * he)
    np.testing.assert_allclose(g_eager[0], fd_d, rtol=1e-7)
    np.testing.assert_allclose(g_eager[1], fd_e, rtol=1e-7)
    assert abs(float(g_eager[0])) > 0 and abs(float(g_eager[1])) > 0


def test_vmap_over_diameter():
    ds = jnp.linspace(0.05, 0.09, 5)

    def total(d):
        segs = [ShaftSegment(0.3, d, inner_diameter=0.02)] * 3
        return Rotor(segs, disks=[Disk(1, 5.0, 0.1, 0.2)]).total_mass()

    got = jax.vmap(total)(ds)
    np.testing.assert_allclose(got, RHO * np.pi * (ds**2 - 0.02**2) / 4 * 0.9 + 5.0, rtol=1e-14)


# ------------------------------------------------------------------------------------------------
# Bad input
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(length=0.0), "length"),
        (dict(length=-0.1), "length"),
        (dict(outer_diameter=0.0), "outer_diameter"),
        (dict(outer_diameter=-0.05), "outer_diameter"),
        (dict(inner_diameter=-0.01), "inner_diameter"),
        (dict(inner_diameter=0.05), "inner_diameter"),  # = outer
        (dict(inner_diameter=0.08), "inner_diameter"),  # > outer
        (dict(youngs_modulus=-2e11), "youngs_modulus"),
        (dict(shear_modulus=0.0), "shear_modulus"),
        (dict(shear_factor=0.0), "shear_factor"),
        (dict(density=-1.0), "density"),
        (dict(length=float("nan")), "length"),
    ],
)
def test_bad_segment(kwargs, name):
    args = dict(length=0.1, outer_diameter=0.05) | kwargs
    with pytest.raises(ValueError, match=name):
        ShaftSegment(**args)


def test_inner_diameter_message_names_both():
    with pytest.raises(ValueError, match=r"inner_diameter = 0\.06.*outer_diameter = 0\.05"):
        ShaftSegment(0.1, 0.05, inner_diameter=0.06)


@pytest.mark.parametrize(
    "args, name",
    [
        ((-1, 1.0, 0.1, 0.2), "node"),
        ((0, -1.0, 0.1, 0.2), "mass"),
        ((0, 1.0, -0.1, 0.2), "diametral_inertia"),
        ((0, 1.0, 0.1, -0.2), "polar_inertia"),
    ],
)
def test_bad_disk(args, name):
    with pytest.raises(ValueError, match=name):
        Disk(*args)


def test_bad_disk_node_type():
    with pytest.raises(TypeError, match="node"):
        Disk(1.5, 1.0, 0.1, 0.2)


def test_bad_rotor():
    seg = ShaftSegment(0.1, 0.05)
    with pytest.raises(ValueError, match="segments"):
        Rotor([])
    with pytest.raises(TypeError, match=r"segments\[1\]"):
        Rotor([seg, "shaft"])
    with pytest.raises(ValueError, match=r"disks\[1\]\.node = 3 .*\[0, 2\]"):
        Rotor([seg, seg], disks=[Disk(0, 1.0, 0.1, 0.2), Disk(3, 1.0, 0.1, 0.2)])
    with pytest.raises(ValueError, match=r"bearing_nodes\[1\] = 5 .*\[0, 2\]"):
        Rotor([seg, seg], bearing_nodes=(0, 5))
    with pytest.raises(ValueError, match="bearing_nodes"):
        Rotor([seg, seg], bearing_nodes=(0, 0))
    with pytest.raises(ValueError, match=r"unbalance_nodes\[0\]"):
        Rotor([seg, seg], unbalance_nodes=(-1,))
    with pytest.raises(ValueError, match=r"unbalance_nodes\[0\] = 3"):
        Rotor([seg, seg], unbalance_nodes=(3,))
    rotor = Rotor([seg, seg], bearing_nodes=(0, 2), unbalance_nodes=(1, 1))
    assert rotor.bearing_nodes == (0, 2) and rotor.n_nodes == 3
    with pytest.raises(ValueError, match="u has shape"):
        rotor.segment_end_forces(np.zeros(5))


def test_errors_under_jit_and_vmap():
    def mass(d, di):
        return ShaftSegment(0.1, d, inner_diameter=di).mass()

    # eqx.filter_jit keeps Python numbers static: a range check on one alone is decided while
    # tracing, with its value (a FieldError); a check that relates two values (inner < outer) and
    # any check on a traced value fail when the program runs: eqx.filter_jit raises
    # EquinoxRuntimeError, plain jax.jit wraps the same message in a JaxRuntimeError. Either way
    # the argument's name reaches the user.
    with pytest.raises(ValueError, match=r"outer_diameter = -0.05 is invalid: must be > 0"):
        eqx.filter_jit(mass)(-0.05, 0.0)
    with pytest.raises(eqx.EquinoxRuntimeError, match="inner_diameter"):
        eqx.filter_jit(mass)(0.05, 0.05)
    with pytest.raises(eqx.EquinoxRuntimeError, match="outer_diameter"):
        eqx.filter_jit(mass)(jnp.asarray(-0.05), jnp.asarray(0.0))
    with pytest.raises(eqx.EquinoxRuntimeError, match="inner_diameter"):
        eqx.filter_jit(mass)(jnp.asarray(0.05), jnp.asarray(0.05))
    with pytest.raises(jax.errors.JaxRuntimeError, match="outer_diameter"):
        jax.jit(mass)(-0.05, 0.0)
    with pytest.raises(eqx.EquinoxRuntimeError, match="inner_diameter"):
        eqx.filter_jit(jax.vmap(mass))(jnp.array([0.05, 0.05]), jnp.array([0.01, 0.06]))
    np.testing.assert_allclose(jax.jit(mass)(0.05, 0.01), RHO * np.pi * (0.05**2 - 0.01**2) / 40)
