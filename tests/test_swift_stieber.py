"""The Reynolds (Swift–Stieber) cavitation model against Raimondi–Boyd, its own reference kernel,
the complementarity conditions, Gümbel where no film ruptures, and central differences."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rotorjax.bearing import (
    LemonBoreBearing,
    PartialArcBearing,
    PlainBearing,
    _swift_stieber as ss,
    attitude_angle,
    coefficients,
    static_solution,
)
from rotorjax.bearing._performance import film_performance
from rotorjax.bearing._reynolds import _theta_coefficients, solve_separable

R, MU, N_REV = 0.05, 0.02, 50.0
C = R * 1e-3
OMEGA = 2 * np.pi * N_REV

# Raimondi, A. A. & Boyd, J. (1958), "A solution for the finite journal bearing and its
# application to analysis and design", ASLE Transactions 1, Parts I–III: the full (360°) bearing
# with the Reynolds film-rupture condition and the film starting at the maximum film thickness.
# (ε: S, φ [deg], friction variable (R/c)f, flow variable Q/(RcNL), side-flow ratio Q_s/Q), as
# tabulated to three figures in the source tables of their charts.
RAIMONDI_BOYD = {
    1.0: {
        0.1: (1.33, 79.5, 26.4, 3.37, 0.150),
        0.2: (0.631, 74.02, 12.8, 3.59, 0.280),
        0.4: (0.264, 63.10, 5.79, 3.99, 0.497),
        0.6: (0.121, 50.58, 3.22, 4.33, 0.680),
        0.8: (0.0446, 36.24, 1.70, 4.62, 0.842),
        0.9: (0.0188, 26.45, 1.05, 4.74, 0.919),
    },
    0.5: {
        0.1: (4.31, 81.62, 85.6, 3.43, 0.173),
        0.2: (2.03, 74.94, 40.9, 3.72, 0.318),
        0.4: (0.779, 61.45, 17.0, 4.29, 0.552),
        0.6: (0.319, 48.14, 8.10, 4.85, 0.730),
        0.8: (0.0923, 33.31, 3.26, 5.41, 0.874),
        0.9: (0.0313, 23.66, 1.60, 5.69, 0.939),
    },
    0.25: {
        0.1: (16.2, 82.31, 322.0, 3.45, 0.180),
        0.2: (7.57, 75.18, 153.0, 3.76, 0.330),
        0.4: (2.83, 60.86, 61.1, 4.37, 0.567),
        0.6: (1.07, 46.72, 26.7, 4.99, 0.746),
        0.8: (0.261, 31.04, 8.80, 5.60, 0.884),
        0.9: (0.0736, 21.75, 3.50, 5.91, 0.945),
    },
}


@eqx.filter_jit
def _force(bearing, x, y):
    return jnp.stack(bearing.force(x, y, 0.0, 0.0, OMEGA))


@eqx.filter_jit
def _performance(bearing, x, y):
    return film_performance(bearing, x, y, OMEGA, bearing.pressure(x, y, 0.0, 0.0, OMEGA))


def _chart_values(bearing, eps):
    """S, φ [deg], (R/c)f, Q/(RcNL), Q_s/Q with the journal at ε along +x (h_max at θ = π)."""
    f = np.asarray(_force(bearing, eps * C, 0.0))
    w = np.hypot(*f)
    s = MU * N_REV * bearing.length * 2 * R * (R / C) ** 2 / w
    phi = np.degrees(float(attitude_angle(eps * C, 0.0, -f, OMEGA)))
    friction, q_in, q_side = (float(v) for v in _performance(bearing, eps * C, 0.0))
    q = q_in / (R * C * N_REV * bearing.length)
    return s, phi, R / C * friction / w, q, q_side / q_in


def _full_bearing(ld, cavitation):
    # Raimondi and Boyd start the film at h_max: a feed line there (the journal sits along +x).
    return PlainBearing(
        radius=R,
        length=2 * R * ld,
        clearance=C,
        viscosity=MU,
        grooves=(np.pi,),
        grid=(16, 64),
        cavitation=cavitation,
    )


@pytest.mark.parametrize("ld", sorted(RAIMONDI_BOYD))
def test_raimondi_boyd_charts(ld):
    """S, φ, the friction variable, the flow variable and the side-flow ratio within 2% of
    Raimondi–Boyd for ε = 0.1–0.9 (their tables carry three figures; the 16×64 grid error is below
    0.5% in S, checked against 24×96). Measured: within 1.5% (S), 0.6° (φ), 1.5% (friction),
    0.3% (flow) and 0.7% (side flow)."""
    b = _full_bearing(ld, "reynolds")
    for eps, ref in RAIMONDI_BOYD[ld].items():
        got = _chart_values(b, eps)
        for name, g, r in zip(("S", "phi", "friction", "flow", "side"), got, ref, strict=True):
            assert g == pytest.approx(r, rel=0.02), (ld, eps, name)


def test_gumbel_is_the_other_model():
    """At L/D = 1 Gümbel's S is 5–21% above Raimondi–Boyd for ε = 0.1–0.9: the comparison above
    tells the two models apart."""
    b = _full_bearing(1.0, "gumbel")
    errors = [
        float(np.hypot(*_force(b, C * eps, 0.0))) ** -1
        * MU
        * N_REV
        * b.length
        * 2
        * R
        * (R / C) ** 2
        / ref[0]
        - 1
        for eps, ref in RAIMONDI_BOYD[1.0].items()
    ]
    assert min(errors) > 0.04
    assert max(errors) > 0.15


def _pad_problem(periodic, eps=(0.3, -0.5)):
    n_axial, n_theta = 8, 24
    if periodic:
        theta = np.linspace(0, 2 * np.pi, n_theta + 1)
    else:
        theta = np.linspace(0.2, 4.0, n_theta + 1)
    dth = theta[1] - theta[0]
    mid = theta[:-1] + 0.5 * dth
    ex, ey = eps
    h = 1 - ex * np.cos(theta) - ey * np.sin(theta)
    hm = 1 - ex * np.cos(mid) - ey * np.sin(mid)
    rhs = 6.0 * OMEGA * (ex * np.sin(theta) - ey * np.cos(theta))
    h3, rhs = jnp.asarray(h**3), jnp.asarray(rhs)
    if periodic:
        h3, rhs = h3[:-1], rhs[:-1]
    return h3, jnp.asarray(hm**3), rhs, dth, 4.0, n_axial


@pytest.mark.parametrize("periodic", [False, True])
def test_block_kernel_equals_dense_lu_and_solves_the_lcp(periodic):
    """The block-Thomas kernel equals lineax's dense LU on the same problem to 1e-12, and the
    solution satisfies the complementarity conditions p ≥ 0, w = b − A p ≥ 0, p·w = 0."""
    h3, h3h, rhs, dth, k2, n = _pad_problem(periodic)
    guess = solve_separable(h3, h3h, rhs, dth, k2, n, periodic=periodic, half=True)
    args = (h3, h3h, rhs, dth, k2, n)
    block = ss.solve_swift_stieber(*args, periodic=periodic, guess=guess, half=True)
    dense = ss.solve_swift_stieber(*args, periodic=periodic, guess=guess, half=True, kernel="dense")
    scale = float(jnp.max(jnp.abs(dense)))
    assert float(jnp.max(jnp.abs(block - dense))) < 1e-12 * scale
    # Complementarity, on the dense full-Sommerfeld operator of the half field.
    sub, sup, diag = _theta_coefficients(h3h, dth, periodic)
    h3u, r = (h3, rhs) if periodic else (h3[1:-1], rhs[1:-1])
    d_half = jnp.asarray(ss.half_axial_second_difference(n))
    nx, m = d_half.shape[0], h3u.shape[0]
    none = jnp.zeros((m, nx), bool)
    a = ss._dense(ss._masked_blocks(h3u, sub, sup, diag, k2, d_half, none, periodic))
    p = (block if periodic else block[:, 1:-1])[:, :m].T.reshape(-1)
    w = jnp.tile(r[:, None], (1, nx)).reshape(-1) - a @ p
    wscale = float(jnp.max(jnp.abs(r)))
    assert float(jnp.min(p)) >= 0.0
    assert float(jnp.min(w)) > -1e-10 * wscale
    assert float(jnp.max(jnp.abs(p * w))) < 1e-10 * scale * wscale
    assert 0 < int(jnp.sum(p == 0)) < p.size  # the film does rupture here


def test_no_rupture_agrees_with_gumbel():
    """A pad wholly in the converging film (θ = 100°–260° under a downward journal) has p > 0
    everywhere: both models solve the same equations, so force and coefficients agree to 1e-12."""
    kw = dict(radius=R, length=R, clearance=C, viscosity=MU, pads=(np.radians((100.0, 260.0)),))
    x, y = 0.05 * C, -0.5 * C
    out = {}
    for cav in ("gumbel", "reynolds"):
        b = PartialArcBearing(**kw, grid=(8, 32), cavitation=cav)
        p = b.pressure(x, y, 0.0, 0.0, OMEGA).p
        assert float(jnp.min(p[:, 1:-1, 1:-1])) > 0  # no film rupture
        k = coefficients(b, x, y, OMEGA)
        out[cav] = (np.asarray(_force(b, x, y)), np.asarray(k.K), np.asarray(k.C))
    for a, b in zip(out["gumbel"], out["reynolds"], strict=True):
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())


def test_coefficients_against_central_differences():
    """K and C by implicit differentiation at the converged active set equal central differences
    of the force (step 1e-5 c_b, where no node changes set) to 1e-6."""
    b = LemonBoreBearing(radius=R, length=R, clearance=C, viscosity=MU, cavitation="reynolds")
    x, y = 0.2 * C, -0.4 * C
    k = coefficients(b, x, y, OMEGA)
    h = 1e-5 * C

    def f(*z):
        return np.asarray(jnp.stack(b.force(*z, OMEGA)))

    z0 = np.array([x, y, 0.0, 0.0])
    jac = np.stack([(f(*(z0 + h * e)) - f(*(z0 - h * e))) / (2 * h) for e in np.eye(4)], axis=1)
    ad = np.concatenate([np.asarray(k.K), np.asarray(k.C)], axis=1)
    np.testing.assert_allclose(-jac, ad, rtol=1e-6, atol=1e-6 * np.abs(ad).max())


@pytest.mark.slow  # ~40 s on a 2-core host (the quick loop stays short)
def test_static_solution_and_reverse_mode():
    """The static solve converges on the Reynolds model (force balance to 1e-12), and reverse-mode
    derivatives (the transposed block solve) match forward mode."""
    b = LemonBoreBearing(radius=R, length=R, clearance=C, viscosity=MU, cavitation="reynolds")
    r = static_solution(b, 2000.0, OMEGA)
    assert float(r.residual) < 1e-12
    assert 0.3 < float(r.eccentricity_ratio) < 0.6

    def fy(visc):
        return b.replace(viscosity=visc).force(0.2 * C, -0.4 * C, 0.0, 0.0, OMEGA)[1]

    def fy_x(xx):
        return b.force(xx, -0.4 * C, 0.0, 0.0, OMEGA)[1]

    g_rev = jax.grad(fy_x)(0.2 * C)
    g_fwd = jax.jvp(fy_x, (0.2 * C,), (1.0,))[1]
    assert float(g_rev) == pytest.approx(float(g_fwd), rel=1e-12)
    # The force is linear in viscosity: the gradient is F/μ.
    assert float(jax.grad(fy)(MU)) == pytest.approx(float(fy(MU)) / MU, rel=1e-12)


def test_invalid_cavitation_is_named():
    with pytest.raises(ValueError, match="cavitation = 'jfo' is invalid: must be one of"):
        PlainBearing(radius=R, length=R, clearance=C, viscosity=MU, cavitation="jfo")


def test_static_performance_fields():
    """`static_solution` reports the performance outputs: Petroff's law (R/c)f = 2π²S as ε → 0
    (to O(ε²) for the short bearing, whose Couette term is exact), the power as TΩ, the specific
    load W/(LD), and the side flow of the short bearing (U·L·e) below its inlet flow."""
    from rotorjax.bearing import ShortBearing

    b = ShortBearing(radius=R, length=R, clearance=C, viscosity=MU)
    r = static_solution(b, 50.0, OMEGA)
    eps = float(r.eccentricity_ratio)
    assert eps < 0.02
    petroff = 2 * np.pi**2 * float(r.sommerfeld)
    assert float(r.friction_variable) == pytest.approx(petroff, rel=2 * eps)
    assert float(r.power_loss) == pytest.approx(float(r.friction_torque) * OMEGA, rel=1e-14)
    assert float(r.specific_load) == pytest.approx(50.0 / (R * 2 * R), rel=1e-14)
    assert 0 < float(r.flow_side) < float(r.flow_inlet)
    lemon = LemonBoreBearing(radius=R, length=R, clearance=C, viscosity=MU)
    s = static_solution(lemon, 2000.0, OMEGA)
    assert float(s.power_loss) > 0 and 0 < float(s.side_flow_ratio) < 1
    # h_min where the film is thinnest on the grid (within a cell), p_max at a grid node.
    field = s.pressure
    th = np.asarray(field.theta)
    h = np.asarray(field.film)
    k = np.unravel_index(np.argmin(h), h.shape)
    dth = th[0, 1] - th[0, 0]
    gap = np.angle(np.exp(1j * (th[k] - float(s.h_min_angle))))
    assert abs(gap) <= dth
    assert float(s.p_max) == pytest.approx(float(np.max(field.p)))


@pytest.mark.slow
def test_hopf_runs_on_the_reynolds_model():
    """The whole chain takes a Reynolds-cavitation system unchanged: `hopf` finds Ω_th where the
    least-damped mode's growth rate changes sign (stable 1% below, unstable 1% above), with a
    whirl ratio below ½, and a transient decays at the linearisation's rate. The Swift–Stieber
    film moves Ω_th against Gümbel's (measured at Γ = 0.5, K̄ = 1, 8×32: 777 against 675 rad/s)."""
    from rotorjax.analysis import hopf, linear_stability
    from rotorjax.presets import jeffcott_from_groups

    system = jeffcott_from_groups(gamma=0.5, stiffness_bar=1.0, grid=(8, 32), cavitation="reynolds")
    h = hopf(system, (20.0, 20000.0), n_scan=24)
    w = float(h.omega_th)
    assert 0.2 < float(h.whirl_ratio) < 0.5
    below = linear_stability(system, 0.99 * w).modes
    above = linear_stability(system, 1.01 * w).modes
    assert bool(below.stable) and not bool(above.stable)

    # A transient on the same film: at 0.95 Ω_th a 1e-3 c_b start along the least-damped mode
    # decays at that mode's rate σ. The film forces of the transient (the Swift–Stieber solve
    # step by step) and the coefficients of the linearisation (implicit differentiation at the
    # converged active set) are two computations that must agree: the peak over the last whirl
    # period against the first is exp(σ Δt) within 2% (the start's size leaves a nonlinear part
    # of order 1e-3; 73 samples a period resolve a peak to 0.1%).
    from rotorjax.analysis import simulate

    omega = 0.95 * w
    st = linear_stability(system, omega)
    lam = complex(st.modes.eigenvalues[0])
    vec = np.asarray(st.modes.eigenvectors[:, 0])
    q_eq = np.asarray(st.equilibrium.q)
    jx = system.index.journal(0)[0]
    q0 = q_eq + 1e-3 * float(system.bearing.clearance) * np.real(vec / abs(vec[jx]))
    period = 2 * np.pi / lam.imag
    t1 = 2.0 / abs(lam.real)
    r = simulate(system, omega, q0, t1, saveat=np.linspace(0.0, t1, 4000))
    assert int(r.status) == 0, r.message
    ts = np.asarray(r.ts)
    x = np.abs(np.asarray(r.qs)[:, jx] - q_eq[jx])
    head, tail = ts <= period, ts >= t1 - period
    k0, k1 = np.argmax(x[head]), np.argmax(x[tail])
    ratio = x[tail][k1] / x[head][k0]
    expected = np.exp(lam.real * (ts[tail][k1] - ts[head][k0]))
    assert ratio == pytest.approx(expected, rel=0.02), (ratio, expected)
