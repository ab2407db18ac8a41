"""The bearing rows of the validation ladder of docs/design.md."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _closed_forms import classical_short_coefficients
from scipy import integrate

import rotorjax as rj
from rotorjax.bearing._cavitation import positive_part_integral
from rotorjax.bearing._reynolds import solve_circumferential

B = rj.bearing
R, C, MU, OM = 0.05, 1e-4, 0.02, 300.0


def dimless_force(bearing, z):
    """F/(μΩR³L/(2c²)) at ε = z[:2], ε̇/Ω = z[2:]."""
    fx, fy = bearing.force(z[0] * C, z[1] * C, z[2] * C * OM, z[3] * C * OM, OM)
    return jnp.stack([fx, fy]) / bearing.force_scale(OM)


GEOMETRIES = {
    "plain_periodic": lambda g: B.PlainBearing(
        radius=R, length=R, clearance=C, viscosity=MU, grid=g
    ),
    "plain_grooved": lambda g: B.PlainBearing(
        radius=R, length=R, clearance=C, viscosity=MU, grooves=(0.3, 3.5), groove_width=0.3, grid=g
    ),
    "partial_arc": lambda g: B.PartialArcBearing(
        radius=R, length=0.8 * R, clearance=C, viscosity=MU, pads=((3.4, 6.0),), grid=g
    ),
    "lemon": lambda g: B.LemonBoreBearing(
        radius=R, length=R, clearance=C, viscosity=MU, preload=0.5, grid=g
    ),
    "offset_halves": lambda g: B.OffsetHalvesBearing(
        radius=R, length=R, clearance=C, viscosity=MU, preload=0.3, offset=0.3 * C, grid=g
    ),
}
STATES = [
    jnp.array([0.21, -0.37, 0.0, 0.0]),
    jnp.array([-0.13, -0.52, 0.031, -0.047]),
    jnp.array([0.4, 0.1, -0.2, 0.05]),
]


@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_separable_equals_reference(name):
    """The separable solve (DST-I + tridiagonal) is exact for the discretisation: it equals the
    dense 2-D operator solved by lineax to round-off, squeeze included."""
    b = GEOMETRIES[name]((8, 24))
    for z in STATES:
        sep = b.force(z[0] * C, z[1] * C, z[2] * C * OM, z[3] * C * OM, OM)
        ref = b.force(z[0] * C, z[1] * C, z[2] * C * OM, z[3] * C * OM, OM, solver="reference")
        np.testing.assert_allclose(
            np.array(sep), np.array(ref), rtol=1e-10, atol=1e-10 * np.abs(sep).max()
        )
    # and at Ω = 0 (pure squeeze)
    sep = b.force(0.1 * C, -0.2 * C, 0.01, -0.02, 0.0)
    ref = b.force(0.1 * C, -0.2 * C, 0.01, -0.02, 0.0, solver="reference")
    np.testing.assert_allclose(np.array(sep), np.array(ref), rtol=1e-10)


def test_grid_convergence_order():
    """Second-order central differences, exact-crossing cavitation: the force error against a
    Richardson-extrapolated reference falls with order ≈ 2, fitted by regression over 4 grids."""
    z = jnp.array([0.2, -0.4, 0.03, -0.02])
    forces = {}
    for k in [1, 2, 4, 8, 16]:
        b = B.LemonBoreBearing(
            radius=R, length=R, clearance=C, viscosity=MU, preload=0.4, grid=(4 * k, 16 * k)
        )
        forces[k] = jax.jit(dimless_force)(b, z)
    ref = (4 * forces[16] - forces[8]) / 3
    ks = np.array([1, 2, 4])
    errs = np.array([float(jnp.linalg.norm(forces[k] - ref)) for k in ks])
    order = -np.polyfit(np.log(ks), np.log(errs), 1)[0]
    assert 1.7 < order < 2.3, (order, errs)


def _ocvirk_states():
    out = []
    for eps in [0.1, 0.3, 0.5]:
        for ang in [-2.0, -0.7, 1.1]:
            for sq in [(0.0, 0.0), (0.04, -0.03)]:
                out.append(jnp.array([eps * np.cos(ang), eps * np.sin(ang), *sq]))
    return out


def test_short_bearing_limit_within_2_percent():
    """L/D = 0.1: the finite-length forces are within 2% of Ocvirk for ε ≤ 0.5, with and without
    squeeze velocity (docs/design.md, the validation ladder). Finite L/D costs ≈ 1.2% here; the grid error is < 0.1%."""
    L = 0.1 * 2 * R
    short = B.ShortBearing(radius=R, length=L, clearance=C, viscosity=MU)
    fdm = B.PlainBearing(radius=R, length=L, clearance=C, viscosity=MU, grid=(32, 256))
    for z in _ocvirk_states():
        a, b = dimless_force(fdm, z), dimless_force(short, z)
        assert float(jnp.linalg.norm(a - b) / jnp.linalg.norm(b)) < 0.02, z


def test_short_bearing_error_falls_like_ld_squared():
    """The FDM/Ocvirk difference falls like (L/D)². n_axial = 64 keeps the axial trapezoid error
    (≈ 1/N² of a parabolic profile) below the smallest difference measured."""
    z = jnp.array([0.2, -0.4, 0.03, -0.02])
    lds = np.array([0.2, 0.1, 0.05])
    errs = []
    for ld in lds:
        L = ld * 2 * R
        short = B.ShortBearing(radius=R, length=L, clearance=C, viscosity=MU)
        fdm = B.PlainBearing(radius=R, length=L, clearance=C, viscosity=MU, grid=(64, 512))
        a, b = dimless_force(fdm, z), dimless_force(short, z)
        errs.append(float(jnp.linalg.norm(a - b) / jnp.linalg.norm(b)))
    slope = np.polyfit(np.log(lds), np.log(errs), 1)[0]
    assert 1.7 < slope < 2.3, (slope, errs)


def test_ocvirk_closed_form():
    """ShortBearing reproduces Ocvirk's radial and tangential forces (Ocvirk 1952) at ε̇ = 0:
    F_r = −μUL³ε²/(c²(1−ε²)²), F_t = μUL³πε/(4c²(1−ε²)^{3/2}), U = RΩ, t in the rotation sense."""
    L = 0.02
    b = B.ShortBearing(radius=R, length=L, clearance=C, viscosity=MU)
    for eps, ang in [(0.3, 0.4), (0.7, -2.0), (0.9, 2.5)]:
        fx, fy = b.force(eps * C * np.cos(ang), eps * C * np.sin(ang), 0.0, 0.0, OM)
        er, et = np.array([np.cos(ang), np.sin(ang)]), np.array([-np.sin(ang), np.cos(ang)])
        f = np.array([fx, fy])
        U = R * OM
        np.testing.assert_allclose(
            f @ er, -MU * U * L**3 * eps**2 / (C**2 * (1 - eps**2) ** 2), rtol=1e-12
        )
        np.testing.assert_allclose(
            f @ et, MU * U * L**3 * np.pi * eps / (4 * C**2 * (1 - eps**2) ** 1.5), rtol=1e-12
        )


def test_long_bearing_limit_sommerfeld():
    """The 1-D circumferential operator (k = 0) against Sommerfeld's full-film solution
    p̂ = 6Ωε sin θ (2 + ε cos θ)/((2 + ε²)(1 + ε cos θ)²) for H = 1 + ε cos θ, p̂(0) = p̂(2π) = 0:
    nodal error of order 2, and the half-Sommerfeld (Gümbel) forces against quadrature of the
    closed form and the textbook values 12ε²/((2+ε²)(1−ε²)), 6πε/((2+ε²)√(1−ε²))."""
    eps = 0.6
    errs, forces = [], []
    ns = [64, 128, 256, 512]
    exact = lambda t: (
        6 * eps * np.sin(t) * (2 + eps * np.cos(t)) / ((2 + eps**2) * (1 + eps * np.cos(t)) ** 2)
    )
    for n in ns:
        th = np.linspace(0, 2 * np.pi, n + 1)
        dth = th[1] - th[0]
        mid = th[:-1] + dth / 2
        H = lambda t: 1 + eps * np.cos(t)
        rhs = 6.0 * (-eps * np.sin(th))  # Ω = 1: 6Ω ∂H/∂θ
        p = np.asarray(solve_circumferential(jnp.asarray(H(mid) ** 3), jnp.asarray(rhs), dth))
        errs.append(np.max(np.abs(p - exact(th))))
        ix, iy = positive_part_integral(
            jnp.asarray(p), jnp.asarray(dth), (jnp.cos(jnp.asarray(th)), jnp.sin(jnp.asarray(th)))
        )
        forces.append(np.array([-float(ix), -float(iy)]))
    order = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert 1.8 < order < 2.2, (order, errs)
    # Forces on the journal per unit μΩR³L/c²; the journal sits at θ = π (H = 1 + ε cos θ).
    qx = -integrate.quad(lambda t: exact(t) * np.cos(t), 0, np.pi, epsabs=1e-13)[0]
    qy = -integrate.quad(lambda t: exact(t) * np.sin(t), 0, np.pi, epsabs=1e-13)[0]
    np.testing.assert_allclose(forces[-1], [qx, qy], rtol=1e-4)
    # radial (towards the journal's displacement, −x) and tangential components
    np.testing.assert_allclose(-qx, -12 * eps**2 / ((2 + eps**2) * (1 - eps**2)), rtol=1e-10)
    # tangential unit vector (rotation sense) at θ = π is (0, −1), so F_t = −F_y
    np.testing.assert_allclose(
        -qy, 6 * np.pi * eps / ((2 + eps**2) * np.sqrt(1 - eps**2)), rtol=1e-10
    )


def test_eight_coefficients_short_bearing_limit():
    """At L/D = 0.05 the 8 finite-difference coefficients are within 2% of the classical short-bearing
    closed form (relative to the largest coefficient of each matrix), and ShortBearing equals the
    closed form to round-off."""
    L = 0.05 * 2 * R
    short = B.ShortBearing(radius=R, length=L, clearance=C, viscosity=MU)
    fdm = B.PlainBearing(radius=R, length=L, clearance=C, viscosity=MU, grid=(16, 256))
    unit = MU * R * L**3 / C**3
    for e in [(0.15, -0.25), (0.3, -0.45), (-0.2, -0.6)]:
        Kc, Cc = classical_short_coefficients(e, OM)
        Kc, Cc = np.array(Kc) * unit, np.array(Cc) * unit
        s = B.coefficients(short, e[0] * C, e[1] * C, OM)
        np.testing.assert_allclose(np.array(s.K), Kc, rtol=1e-10, atol=1e-10 * np.abs(Kc).max())
        np.testing.assert_allclose(np.array(s.C), Cc, rtol=1e-10, atol=1e-10 * np.abs(Cc).max())
        f = B.coefficients(fdm, e[0] * C, e[1] * C, OM)
        assert np.abs(np.array(f.K) - Kc).max() < 0.02 * np.abs(Kc).max()
        assert np.abs(np.array(f.C) - Cc).max() < 0.02 * np.abs(Cc).max()


def test_cavitation_integral_second_derivative_1d():
    """The measurement of docs/design.md (cavitation), reproduced on the short-bearing π-film profile in θ alone
    (L/D = 0.05, ε = (0.2, −0.4), ε̇ = 0), where the exact answer is ShortBearing's closed form:
    d²F_x/dε_x² = −0.049679 (per μΩR³L/(2c²)).

    A node-wise clip, Σ max(p, 0)·cos θ·Δθ, gives −0.0049 at N = 4096 and does not converge: the
    moving film boundary contributes (∂p/∂ε)²/|∂p/∂θ|, which a clip never sees. The exact-crossing
    integral gives the right value to < 0.1% at N = 256. Both are asserted."""
    ld = 0.05
    k2 = 1.0 / ld**2  # k = 2R/L = D/L

    def profile_force(ex, n, clip):
        th = jnp.linspace(0.0, 2 * jnp.pi, n + 1)
        ey = -0.4
        H = 1 - ex * jnp.cos(th) - ey * jnp.sin(th)
        rhs = 6 * ex * jnp.sin(th) - 6 * ey * jnp.cos(th)
        pbar = -(2.0 / 3.0) * rhs / (k2 * H**3)  # ∫ p̂ dx̄ over x̄ ∈ [−1, 1] (Ω = 1)
        dth = th[1] - th[0]
        if clip:
            return -jnp.sum(jnp.maximum(pbar[:-1], 0.0) * jnp.cos(th[:-1])) * dth
        return -positive_part_integral(pbar, dth, (jnp.cos(th),))[0]

    L = ld * 2 * R
    short = B.ShortBearing(radius=R, length=L, clearance=C, viscosity=MU)
    exact = float(
        jax.grad(jax.grad(lambda ex: dimless_force(short, jnp.array([ex, -0.4, 0.0, 0.0]))[0]))(0.2)
    )
    assert abs(exact - (-0.049679)) < 1e-5
    d2 = lambda n, clip: float(jax.grad(jax.grad(lambda ex: profile_force(ex, n, clip)))(0.2))
    # profile_force is per μΩR³L/(2c²)·(1/2)·… — normalise by the zeroth derivative ratio
    scale = float(dimless_force(short, jnp.array([0.2, -0.4, 0.0, 0.0]))[0]) / float(
        profile_force(0.2, 4096, False)
    )
    assert abs(scale * d2(256, False) / exact - 1) < 1e-3
    clip_ratio = scale * d2(4096, True) / exact
    assert abs(clip_ratio - 1) > 0.5, clip_ratio  # the node-wise clip is wrong by a factor ~10


def test_cavitation_integral_is_the_positive_part_of_the_reconstruction():
    """On fields with a peak or a dip about a cell wide (where the quadratic start's smaller root
    can fall outside its cell) the crossings are the cubic's roots inside the cells, and the
    integral equals a dense quadrature of max(p(u), 0)·w(u) over each cell (10⁵ midpoints)."""
    from rotorjax.bearing._cavitation import _cells, _coefficients

    fields = jnp.asarray(
        [
            [1.6, 1.05, -0.15, 0.65, 1.4],
            [0.9, 1.05, -0.15, 0.65, 0.1],
            [-1.0, 0.1, -0.1, -1.0, -0.5],
        ]
    )
    w = jnp.asarray([0.3, 1.0, -0.5, 2.0, 0.7])
    a, b, m0, m1, u0, u1 = _cells(fields, False)
    c = _coefficients(a, b, m0, m1)
    crossing = (fields[:, :-1] > 0) ^ (fields[:, 1:] > 0)
    u = jnp.where(fields[:, :-1] > 0, u1, u0)[crossing]  # the wetted part's moving end
    cu = [x[crossing] for x in c]
    assert np.all((np.asarray(u) > 0) & (np.asarray(u) < 1)), u
    assert float(jnp.max(jnp.abs(cu[0] + u * (cu[1] + u * (cu[2] + u * cu[3]))))) < 1e-14
    um = (np.arange(100_000) + 0.5) / 100_000
    cu = [np.asarray(x)[..., None] for x in c]
    pu = cu[0] + um * (cu[1] + um * (cu[2] + um * cu[3]))
    wu = np.asarray(w[:-1])[:, None] + um * np.asarray(w[1:] - w[:-1])[:, None]
    dense = np.sum(np.maximum(pu, 0.0) * wu, axis=-1).sum(axis=-1) / um.size * 0.1
    (got,) = positive_part_integral(fields, 0.1, (w,))
    np.testing.assert_allclose(np.asarray(got), dense, rtol=1e-9)


@pytest.mark.slow  # ~52 s on a 2-core host (the quick loop stays short)
@pytest.mark.parametrize("double_roots", [False, True])
def test_cavitation_integral_rule_equals_autodiff_of_the_formula(double_roots):
    """The positive-part integral's tangent rule (one weight per node) against forward- and
    reverse-mode autodiff through the formula itself, to third order, on a film with wet, dry
    and crossing cells; and with a traced θ step and weights (the rule's fallback path). With
    `double_roots` (quadratic crossing cells) on a field ≥ 0 with exact zeros, as Swift–Stieber's."""
    from rotorjax.bearing._cavitation import _integral

    rng = np.random.default_rng(0)
    th = np.linspace(0, 2 * np.pi, 41)
    p0 = jnp.asarray(np.sin(th - 0.3)[None, :] + 0.1 * rng.normal(size=(3, 41)))
    if double_roots:  # p ~ (θ − θ_c)² at the zeros, θ_c at three points within a cell
        s = np.sin(th[None, :] - np.array([[0.3], [0.37], [0.45]]))
        p0 = jnp.asarray(np.where(s > 0, s**2 * (1.0 + 0.1 * rng.normal(size=s.shape)), 0.0))
    dth = jnp.asarray(th[1] - th[0])
    ws = (jnp.cos(jnp.asarray(th)), jnp.sin(jnp.asarray(th)))
    kw = dict(double_roots=double_roots)
    rule = lambda p: jnp.stack(positive_part_integral(p, dth, ws, **kw))
    plain = lambda p: jnp.stack(_integral(p, dth, ws, **kw))
    assert np.array_equal(rule(p0), plain(p0))
    for d in (jax.jacfwd, jax.jacrev):
        np.testing.assert_allclose(d(rule)(p0), d(plain)(p0), rtol=0, atol=1e-14)
    v = jnp.asarray(rng.normal(size=p0.shape))
    if double_roots:  # a Swift–Stieber tangent vanishes on the ruptured set
        v = jnp.where(p0 > 0, v, 0.0)
    fr, fp = rule, plain
    for _ in range(3):
        fr = (lambda f: lambda p: jax.jvp(f, (p,), (v,))[1])(fr)
        fp = (lambda f: lambda p: jax.jvp(f, (p,), (v,))[1])(fp)
        ref = fp(p0)
        np.testing.assert_allclose(fr(p0), ref, rtol=0, atol=1e-13 * np.abs(ref).max())
    # tangents in the grid and the weights
    g = lambda s: jnp.stack(positive_part_integral(p0, s * dth, (s * ws[0], ws[1]), **kw))
    gp = lambda s: jnp.stack(_integral(p0, s * dth, (s * ws[0], ws[1]), **kw))
    np.testing.assert_allclose(jax.jacfwd(g)(1.3), jax.jacfwd(gp)(1.3), rtol=0, atol=1e-14)


DERIV_LD = 0.02


@pytest.fixture(scope="module")
def derivative_fns():
    def fx(b, ex):
        return dimless_force(b, jnp.array([ex, -0.4, 0.03, -0.02]))[0]

    d2 = jax.grad(jax.grad(fx, argnums=1), argnums=1)
    d3 = jax.grad(d2, argnums=1)
    return jax.jit(d2), jax.jit(d3)


@pytest.mark.slow
def test_second_and_third_derivatives_converge_to_short_bearing(derivative_fns):
    """At small L/D the FDM's autodiff d²F_x/dε_x² and d³F_x/dε_x³ (squeeze included) approach
    ShortBearing's as the grid refines. The limit carries the L/D and axial-trapezoid error
    (≈ 0.5% at L/D = 0.02, n_axial = 16), so the check is: the error shrinks with refinement and ends
    below 1.5%. With a piecewise-linear reconstruction the third derivative stalls at ≈ 0.87."""
    d2, d3 = derivative_fns
    L = DERIV_LD * 2 * R
    short = B.ShortBearing(radius=R, length=L, clearance=C, viscosity=MU)
    r2, r3 = float(d2(short, 0.2)), float(d3(short, 0.2))
    e2, e3 = [], []
    for n in [64, 256, 1024]:
        b = B.PlainBearing(radius=R, length=L, clearance=C, viscosity=MU, grid=(16, n))
        e2.append(abs(float(d2(b, 0.2)) / r2 - 1))
        e3.append(abs(float(d3(b, 0.2)) / r3 - 1))
    assert e2[-1] < 0.015 and e3[-1] < 0.015, (e2, e3)
    assert e3[-1] < e3[0] and e2[-1] <= e2[0] + 1e-3, (e2, e3)


@pytest.mark.slow  # ~15 s on a 2-core host: one compile per grid
def test_third_derivative_in_the_squeeze_direction_at_high_eccentricity():
    """d³F/dε̇_x³ at ε = 0.8 (L/D = 0.02) against ShortBearing's, on five circumferential grids.
    The pressure is linear in the squeeze velocity, so this derivative is all film-boundary terms
    (p_θθ at the crossing among them), on a steep film. A reconstruction with one curvature per
    cell gave ratios from 0.77 to 1.20 on these grids (the crossing moving across nodes); the
    spline-segment cubic gives 0.954–1.004, or 0.97–1.02 divided by the L/D factor of the lower
    derivatives (0.983, checked too). Tolerance: that divided ratio within 4% on every grid, and
    within 1% on the finest."""
    L = DERIV_LD * 2 * R
    z0 = jnp.array([0.48, -0.64, 0.0, 0.0])  # ε = 0.8

    def derivatives(b):
        f = lambda t: dimless_force(b, z0 + t * jnp.array([0.0, 0.0, 1.0, 0.0]))
        d1 = lambda t: jax.jvp(f, (t,), (1.0,))[1]
        d2 = lambda t: jax.jvp(d1, (t,), (1.0,))[1]
        d3 = lambda t: jax.jvp(d2, (t,), (1.0,))[1]
        t = jnp.asarray(0.0)
        return np.asarray(jax.jit(d1)(t)), np.asarray(jax.jit(d3)(t))

    s1, s3 = derivatives(B.ShortBearing(radius=R, length=L, clearance=C, viscosity=MU))
    ratios = []
    for n in [64, 72, 80, 96, 256]:
        b = B.PlainBearing(radius=R, length=L, clearance=C, viscosity=MU, grid=(8, n))
        f1, f3 = derivatives(b)
        factor = f1 / s1  # the finite L/D's own error, the same in the first derivative
        np.testing.assert_allclose(factor, 0.983, atol=0.002)
        ratios.append(f3 / s3 / factor)
    ratios = np.array(ratios)
    assert np.max(np.abs(ratios - 1)) < 0.04, ratios
    assert np.max(np.abs(ratios[-1] - 1)) < 0.01, ratios


def test_tie_on_grid_line_is_symmetric():
    """A journal on a grid line puts p ≈ 0 (round-off) at the h_min and h_max nodes. The second
    derivative there matches a nearby generic position (continuity), whichever sign round-off gives."""
    b = B.PlainBearing(radius=R, length=0.5 * R, clearance=C, viscosity=MU, grid=(8, 64))

    @jax.jit
    def _d2(ex, ey):
        f = lambda z: dimless_force(b, jnp.stack([z, ey, 0.0, 0.0]))[0]
        return jax.grad(jax.grad(f))(ex)

    def d2(ex, ey):
        return float(_d2(jnp.asarray(ex), jnp.asarray(ey)))

    on_line = d2(0.3, 0.0)  # h_min at θ = π, h_max at θ = 0: both grid nodes
    nearby = d2(0.3, 1e-7)
    assert abs(on_line - nearby) < 1e-4 * abs(nearby)


@pytest.fixture(scope="module")
def lemon():
    return B.LemonBoreBearing(
        radius=R, length=R, clearance=C, viscosity=MU, preload=0.5, grid=(8, 32)
    )


def test_jit_vmap_eager_agree(lemon):
    z = jnp.stack(STATES)
    f = lambda b, s: jnp.stack(b.force(s[0] * C, s[1] * C, s[2] * C * OM, s[3] * C * OM, OM))
    eager = np.stack([np.array(f(lemon, s)) for s in z])
    jitted = np.stack([np.array(jax.jit(f)(lemon, s)) for s in z])
    vmapped = np.array(jax.jit(jax.vmap(f, in_axes=(None, 0)))(lemon, z))
    np.testing.assert_allclose(jitted, eager, rtol=1e-12)
    np.testing.assert_allclose(vmapped, eager, rtol=1e-12)


@pytest.mark.parametrize("field", ["viscosity", "clearance", "preload", "radius", "length"])
def test_grad_wrt_physical_fields_matches_central_difference(lemon, field):
    z = jnp.array([0.1, -0.3, 0.02, -0.01])

    @jax.jit
    def g(val):
        b = eqx.tree_at(lambda m: getattr(m, field), lemon, val)
        fx, fy = b.force(z[0] * 1e-4, z[1] * 1e-4, z[2] * 1e-4 * OM, z[3] * 1e-4 * OM, OM)
        return fx + 0.3 * fy

    v0 = float(getattr(lemon, field))
    h = 1e-5 * v0
    fd = (g(jnp.asarray(v0 + h)) - g(jnp.asarray(v0 - h))) / (2 * h)
    ad = jax.jit(jax.grad(g))(jnp.asarray(v0))
    np.testing.assert_allclose(float(ad), float(fd), rtol=1e-6)


def test_third_derivative_wrt_every_argument_is_finite(lemon):
    f = lambda s: jnp.stack(lemon.force(s[0] * C, s[1] * C, s[2] * C * OM, s[3] * C * OM, s[4]))
    s = jnp.array([0.1, -0.3, 0.02, -0.01, OM])
    t = jax.jit(jax.jacfwd(jax.jacfwd(jax.jacfwd(f))))(s)
    assert t.shape == (2, 5, 5, 5) and bool(jnp.all(jnp.isfinite(t)))


def test_pure_squeeze_at_zero_speed():
    """Ω = 0: no wedge, the film only resists the journal's velocity (force opposes motion)."""
    for b in [
        GEOMETRIES["plain_periodic"]((8, 32)),
        B.ShortBearing(radius=R, length=0.2 * R, clearance=C, viscosity=MU),
    ]:
        fx, fy = b.force(0.1 * C, -0.2 * C, 0.0, -0.01, 0.0)
        assert float(fy) > 0 and abs(float(fx)) < abs(float(fy))
        fx0, fy0 = b.force(0.1 * C, -0.2 * C, 0.0, 0.0, 0.0)
        assert float(fx0) == 0.0 and float(fy0) == 0.0


def test_static_solution_short_bearing_closed_form():
    """Ocvirk static load relation W·c²/(μUL³) = ε√(16ε² + π²(1 − ε²))/(4(1 − ε²)²) and attitude
    tan φ = π√(1 − ε²)/(4ε), with the journal displaced in the direction of rotation."""
    L = 0.02
    b = B.ShortBearing(radius=R, length=L, clearance=C, viscosity=MU)
    W = 500.0
    r = B.static_solution(b, W, OM)
    eps = float(r.eccentricity_ratio)
    lhs = W * C**2 / (MU * R * OM * L**3)
    rhs = eps * np.sqrt(16 * eps**2 + np.pi**2 * (1 - eps**2)) / (4 * (1 - eps**2) ** 2)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-9)
    np.testing.assert_allclose(
        float(r.attitude_angle), np.arctan2(np.pi * np.sqrt(1 - eps**2), 4 * eps), rtol=1e-9
    )
    assert float(r.x) > 0 and float(r.y) < 0  # CCW spin, load down: journal moves down and to +x
    np.testing.assert_allclose(float(r.sommerfeld_o), 0.5 * float(r.sommerfeld))
    np.testing.assert_allclose(float(r.h_min), C * (1 - eps), rtol=1e-12)


def test_static_solution_lemon_reports_everything(lemon):
    W = 3000.0
    r = B.static_solution(lemon, W, OM)
    fx, fy = lemon.force(r.x, r.y, 0.0, 0.0, OM)
    np.testing.assert_allclose([float(fx), float(fy)], [0.0, W], atol=1e-8 * W)
    assert 0 < float(r.h_min) < C and float(r.p_max) > W / (2 * R * R)
    assert r.pressure.p.shape == (2, 9, 33)
    K, Cn = r.coefficients.normalised(W, OM, C)
    assert K.shape == (2, 2) and float(K[1, 1]) > 0 and float(Cn[1, 1]) > 0
    # the continuous h_min is no larger than the film at any grid node
    assert float(r.h_min) <= float(jnp.min(r.pressure.film)) + 1e-15


def test_static_solution_is_differentiable(lemon):
    """d ε / d μ through the root find (implicit function theorem) against a central difference."""
    g = lambda mu: (
        B.static_solution(
            eqx.tree_at(lambda b: b.viscosity, lemon, mu), 3000.0, OM
        ).eccentricity_ratio
    )
    h = 1e-6 * MU
    fd = (g(jnp.asarray(MU + h)) - g(jnp.asarray(MU - h))) / (2 * h)
    np.testing.assert_allclose(float(jax.grad(g)(jnp.asarray(MU))), float(fd), rtol=1e-5)


@pytest.mark.parametrize(
    "make, needle",
    [
        (lambda: B.PlainBearing(radius=R, length=R, clearance=0.0, viscosity=MU), "clearance"),
        (lambda: B.PlainBearing(radius=R, length=R, clearance=-1e-4, viscosity=MU), "clearance"),
        (lambda: B.ShortBearing(radius=R, length=R, clearance=C, viscosity=-1.0), "viscosity"),
        (
            lambda: B.LemonBoreBearing(radius=R, length=R, clearance=C, viscosity=MU, preload=1.0),
            "preload",
        ),
        (
            lambda: B.LemonBoreBearing(radius=R, length=R, clearance=C, viscosity=MU, preload=-0.1),
            "preload",
        ),
        (
            lambda: B.LemonBoreBearing(
                radius=R, length=R, clearance=C, viscosity=MU, pads=((0.0, 2.0), (1.5, 3.0))
            ),
            "overlap",
        ),
        (
            lambda: B.PartialArcBearing(
                radius=R, length=R, clearance=C, viscosity=MU, pads=((2.0, 1.0),)
            ),
            "pads",
        ),
        (
            lambda: B.PlainBearing(radius=R, length=R, clearance=C, viscosity=MU, grid=(1, 10)),
            "grid",
        ),
    ],
)
def test_bad_input_raises_clearly(make, needle):
    with pytest.raises(ValueError, match=needle):
        make()


def test_pad_arcs_are_static_geometry():
    """Pad arcs and grooves are static fields (plain floats): not pytree leaves, so the θ grid and
    its sines and cosines are compile-time constants; a traced arc is refused by name, and the
    traced fields (preload here) still vmap."""
    lemon = B.LemonBoreBearing(radius=R, length=R, clearance=C, viscosity=MU, grid=(4, 16))
    plain = B.PlainBearing(
        radius=R, length=R, clearance=C, viscosity=MU, grooves=(0.3, 3.5), groove_width=0.3
    )
    assert isinstance(lemon.pads, tuple) and isinstance(plain.grooves, tuple)
    leaf_ids = {id(x) for x in jax.tree.leaves((lemon, plain))}
    assert id(lemon.pads) not in leaf_ids and not any(
        np.ndim(x) == 2 and np.shape(x)[-1] == 2 for x in jax.tree.leaves(lemon)
    )
    with pytest.raises(ValueError, match="pads"):
        jax.jit(
            lambda a: (
                B.LemonBoreBearing(
                    radius=R, length=R, clearance=C, viscosity=MU, pads=((a, 2.0), (3.5, 6.0))
                ).preload
            )
        )(0.2)
    with pytest.raises(ValueError, match="groove_width"):
        jax.jit(
            lambda w: (
                B.PlainBearing(
                    radius=R, length=R, clearance=C, viscosity=MU, grooves=(0.3,), groove_width=w
                ).viscosity
            )
        )(0.2)

    def fy(m):
        b = B.LemonBoreBearing(
            radius=R, length=R, clearance=C, viscosity=MU, preload=m, grid=(4, 16)
        )
        return b.force(0.0, -0.3 * C, 0.0, 0.0, OM)[1]

    ms = jnp.asarray([0.3, 0.5])
    np.testing.assert_allclose(jax.vmap(fy)(ms), [fy(0.3), fy(0.5)], rtol=1e-12)


def test_journal_at_or_beyond_shell(lemon):
    short = B.ShortBearing(radius=R, length=R, clearance=C, viscosity=MU)
    for b in [lemon, short]:
        with pytest.raises(ValueError, match="shell"):
            b.force(0.0, -1.0 * C, 0.0, 0.0, OM)
        with pytest.raises(ValueError, match="shell"):
            b.force(0.0, -1.3 * C, 0.0, 0.0, OM)
        # Under jit the check comes from eqx.error_if; no NaN reaches the user.
        f = jax.jit(lambda bb, y: jnp.stack(bb.force(0.0, y, 0.0, 0.0, OM)))
        with pytest.raises(Exception, match="shell"):
            jax.block_until_ready(f(b, -1.3 * C))
        g = jax.jit(jax.vmap(lambda y, bb=b: jnp.stack(bb.force(0.0, y, 0.0, 0.0, OM))))
        with pytest.raises(Exception, match="shell"):
            jax.block_until_ready(g(jnp.array([-0.5 * C, -1.1 * C])))


def test_traced_construction_checks_under_jit():
    """Constructing a bearing from traced values attaches eqx.error_if instead of raising at trace time."""
    f = jax.jit(
        lambda c: B.ShortBearing(radius=R, length=R, clearance=c, viscosity=MU).force(
            0.0, -0.5e-4, 0.0, 0.0, OM
        )[1]
    )
    assert float(f(1e-4)) > 0
    with pytest.raises(Exception, match="clearance"):
        jax.block_until_ready(f(-1e-4))
