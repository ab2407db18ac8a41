"""Hopf analysis of rotor-bearing systems (rotorjax.analysis.hopf) on the Jeffcott rotor.

The validation ladder of docs/design.md (Hopf):
- route 1 (Kuznetsov, nested jvp) = route 2 (the paper's Appendix 2, full autodiff tensors), on
  the short-bearing (Ocvirk) and on the finite-difference lemon-bore bearing;
- against the paper's own method: Appendix 2 with 1e-6 central finite differences (written here,
  in the test only), at the paper's step and at a better-balanced one;
- invariance of the type and the physical amplitude under the eigenvector's normalisation;
- `jax.vmap` over viscosities = a Python loop; `jax.grad` w.r.t. preload = central differences;
- against diffrax simulations (slow): the supercritical cycle's amplitude and whirl frequency, and
  the subcritical unstable cycle as the envelope between decay and growth.

Models: the Jeffcott rotor of `jeffcott_from_groups` (M = 2 t, R = 0.1 m, c_b = 150 µm,
L/D = 0.5), on lemon-bore bearings (preload 0.5, grid (8, 32)) or on `ShortBearing`s. Every lemon
model has the same structure, so the threshold, Hopf and simulation solves compile once per module.
"""

from __future__ import annotations

import itertools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rotorjax.analysis import hopf, hopf_coefficients, simulate
from rotorjax.analysis._simulate import COMPLETED
from rotorjax.analysis._threshold import NO_CROSSING
from rotorjax.bearing import ShortBearing
from rotorjax.presets import jeffcott_from_groups

GRID = (8, 32)
OMEGA_RANGE = (20.0, 20000.0)
N_SCAN = 40
G = 9.80665


def _field(q, args):
    system, omega = args
    return system.f(q, omega)


def _lemon(kbar, gamma):
    return jeffcott_from_groups(gamma=gamma, stiffness_bar=kbar, grid=GRID)


def _short(kbar, gamma):
    return jeffcott_from_groups(
        gamma=gamma, stiffness_bar=kbar, bearing_type=ShortBearing, grid=None
    )


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(np.asarray(b))))


def _omega_bar(h):
    c = float(h.system.bearing.clearance)
    return float(h.omega_th) * np.sqrt(c / G)


# --------------------------------------------------------------------------------------------------
# Fixtures (module scope: one compile per model structure)
# --------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sup():
    """Lemon bore, K̄ = 5, Γ = 0.1: supercritical (Ω̄_th ≈ 8.60, whirl ratio ≈ 0.101)."""
    return hopf(_lemon(5.0, 0.1), OMEGA_RANGE, n_scan=N_SCAN)


@pytest.fixture(scope="module")
def sub(sup):
    """Lemon bore, K̄ = 1, Γ = 0.5: subcritical (Ω̄_th ≈ 2.64, whirl ratio ≈ 0.286)."""
    return hopf(_lemon(1.0, 0.5), OMEGA_RANGE, n_scan=N_SCAN)


@pytest.fixture(scope="module")
def short():
    """Short (Ocvirk) bearings, K̄ = 1, Γ = 0.5: subcritical, Ω_th ≈ 409 rad/s."""
    return hopf(_short(1.0, 0.5), OMEGA_RANGE, n_scan=N_SCAN)


# --------------------------------------------------------------------------------------------------
# The measured cases (regression figures of the brief) and the amplitude law
# --------------------------------------------------------------------------------------------------


def test_jeffcott_lemon_cases(sup, sub):
    """Types, Ω̄_th and whirl ratios of the four reference cases; amplitude ∝ √δ. The figures are
    this module's 8×32 grid's (regression values); on 32×128 the supercritical case has Ω̄_th 8.50,
    whirl ratio 0.103, l1 −40.9 and 0.086 c_b at 1.01 Ω_th (16×64, 24×96: l1 −42.7, −41.3)."""
    assert bool(sup.supercritical) and not bool(sub.supercritical)
    assert abs(_omega_bar(sup) - 8.60) < 0.01 and abs(float(sup.whirl_ratio) - 0.101) < 1e-3
    assert abs(_omega_bar(sub) - 2.64) < 0.01 and abs(float(sub.whirl_ratio) - 0.286) < 1e-3
    assert float(sup.alpha_prime) > 0 and float(sub.alpha_prime) > 0
    for kbar, gamma, supercritical in [(5.0, 1.0, False), (5.0, 5.0, True)]:
        h = hopf(_lemon(kbar, gamma), OMEGA_RANGE, n_scan=N_SCAN)
        assert bool(h.supercritical) == supercritical, (kbar, gamma)

    c = float(sup.system.bearing.clearance)
    w = sup.omega_th
    a1 = float(sup.journal_amplitude(1.01 * w)) / c
    a4 = float(sup.journal_amplitude(1.04 * w)) / c
    print(f"\nsupercritical: journal semi-amplitude at 1.01 Ω_th = {a1:.4f} c_b")
    assert abs(a1 - 0.074) < 0.001
    assert abs(a4 / a1 - 2.0) < 1e-12  # √(4δ)/√δ
    a_sub = float(sub.journal_amplitude(0.99 * sub.omega_th)) / c
    print(f"subcritical: unstable-cycle semi-amplitude at 0.99 Ω_th = {a_sub:.4f} c_b")
    assert abs(a_sub - 0.123) < 0.001
    # the cycle exists on one side only
    with pytest.raises(ValueError, match="omega"):
        sup.epsilon(0.99 * w)
    with pytest.raises(ValueError, match="omega"):
        sub.epsilon(1.01 * sub.omega_th)
    # T(Ω) → 2π/ω0 at Ω_th
    assert abs(float(sup.period(w)) * float(sup.omega0) / (2 * np.pi) - 1) < 1e-14


# --------------------------------------------------------------------------------------------------
# Route 1 = route 2
# --------------------------------------------------------------------------------------------------


def _compare_routes(h1, tol):
    h2 = hopf(h1.system, route="hassard", threshold=h1.threshold)
    out = {}
    for name in ["c1", "l1", "mu2", "tau2", "beta2", "alpha_prime", "omega_prime"]:
        out[name] = _rel(getattr(h2, name), getattr(h1, name))
    for name in ["q", "p", "g20", "g11", "g02", "g21", "w20", "w11"]:
        out[name] = _rel(getattr(h2.coefficients, name), getattr(h1.coefficients, name))
    print("\nroute 2 vs route 1, max relative difference:")
    for k, val in out.items():
        print(f"  {k:12s} {val:.2e}")
    assert out["c1"] < tol and out["l1"] < tol
    assert max(out.values()) < tol
    assert bool(h1.supercritical) == bool(h2.supercritical)
    return out


def test_routes_agree_short_bearing(short):
    _compare_routes(short, 1e-8)


def test_routes_agree_lemon_bore(sup):
    _compare_routes(sup, 1e-6)


# --------------------------------------------------------------------------------------------------
# The paper's method: Appendix 2 with 1e-6 central finite differences (test-only implementation)
# --------------------------------------------------------------------------------------------------


def _canonical_basis(J):
    """Paper Eq. 23 with real bases for the other eigenvalues: P = [Re v, −Im v, B_s], v[0] = 1."""
    lam, V = np.linalg.eig(J)
    key = np.where(lam.imag > 0, np.abs(lam.real), np.inf)
    c = int(np.argmin(key))
    partner = int(
        np.argmin(np.abs(lam - np.conj(lam[c])) + np.where(np.arange(lam.size) == c, np.inf, 0))
    )
    v = V[:, c] / V[0, c]
    others = [k for k in np.argsort(-lam.real, kind="stable") if k not in (c, partner)]
    cols = [v.real, -v.imag] + [V[:, k].real if lam[k].imag >= 0 else V[:, k].imag for k in others]
    return np.stack(cols, axis=1), v


def _nested_difference(F, n, h, index_tuples):
    """∂^k F/∂y_i∂y_j… at y = 0 by nested central differences with step h, for each index tuple
    (one batched evaluation of F over all the sign combinations)."""
    points, weights, owners = [], [], []
    for m, idx in enumerate(index_tuples):
        k = len(idx)
        for signs in itertools.product((1.0, -1.0), repeat=k):
            y = np.zeros(n)
            for i, s in zip(idx, signs, strict=True):
                y[i] += s * h
            points.append(y)
            weights.append(np.prod(signs) / (2 * h) ** k)
            owners.append(m)
    vals = np.asarray(jax.vmap(F)(jnp.asarray(np.stack(points))))
    out = np.zeros((len(index_tuples), vals.shape[1]))
    np.add.at(out, np.asarray(owners), np.asarray(weights)[:, None] * vals)
    return {idx: out[m] for m, idx in enumerate(index_tuples)}


def fd_appendix2_c1(f, x0, h):
    """c1 in Kuznetsov normalisation (|q| = 1) by the paper's Appendix 2, Eqs. 23–36, with the
    second and third derivatives of F = P⁻¹ f(x0 + P y) by nested central differences of step h
    in the y coordinates (the paper: h = 1e-6). P, J_Y, ω0 and D come from the exact Jacobian."""
    x0 = np.asarray(x0)
    n = x0.size
    J = np.asarray(jax.jacfwd(f)(jnp.asarray(x0)))
    P, v = _canonical_basis(J)
    Pinv = np.linalg.inv(P)
    JY = Pinv @ J @ P
    w0 = JY[1, 0]
    D = JY[2:, 2:]
    Pj, Pinvj, x0j = jnp.asarray(P), jnp.asarray(Pinv), jnp.asarray(x0)
    F = jax.jit(lambda y: Pinvj @ f(x0j + Pj @ y))
    second = [(i, j) for i in (0, 1) for j in range(n)]
    third = [(0, 0, 0), (0, 1, 1), (0, 0, 1), (1, 1, 1)]
    d = _nested_difference(F, n, h, second + third)
    H = lambda i, j: d[(min(i, j), max(i, j))] if min(i, j) < 2 else None
    F1 = {(i, j): H(i, j)[0] for i in (0, 1) for j in range(n)}
    F2 = {(i, j): H(i, j)[1] for i in (0, 1) for j in range(n)}
    g11 = 0.25 * (F1[0, 0] + F1[1, 1] + 1j * (F2[0, 0] + F2[1, 1]))  # Eq. 25
    g02 = 0.25 * (F1[0, 0] - F1[1, 1] - 2 * F2[0, 1] + 1j * (F2[0, 0] - F2[1, 1] + 2 * F1[0, 1]))
    g20 = 0.25 * (F1[0, 0] - F1[1, 1] + 2 * F2[0, 1] + 1j * (F2[0, 0] - F2[1, 1] - 2 * F1[0, 1]))
    T = {k: d[k] for k in third}
    G21 = 0.125 * (
        T[0, 0, 0][0]
        + T[0, 1, 1][0]
        + T[0, 0, 1][1]
        + T[1, 1, 1][1]
        + 1j * (T[0, 0, 0][1] + T[0, 1, 1][1] - T[0, 0, 1][0] - T[1, 1, 1][0])
    )  # Eq. 28
    Hs00, Hs11, Hs01 = d[(0, 0)][2:], d[(1, 1)][2:], d[(0, 1)][2:]
    h11 = 0.25 * (Hs00 + Hs11)  # Eq. 29
    h20 = 0.25 * (Hs00 - Hs11 - 2j * Hs01)  # Eq. 30
    w11 = -np.linalg.solve(D, h11)  # Eq. 31
    w20 = -np.linalg.solve(D - 2j * w0 * np.eye(n - 2), h20)  # Eq. 32
    F1k = (
        np.array([d[(0, k)][0] for k in range(2, n)]),
        np.array([d[(1, k)][0] for k in range(2, n)]),
    )
    F2k = (
        np.array([d[(0, k)][1] for k in range(2, n)]),
        np.array([d[(1, k)][1] for k in range(2, n)]),
    )
    G110 = 0.5 * (F1k[0] + F2k[1] + 1j * (F2k[0] - F1k[1]))  # Eq. 34
    G101 = 0.5 * (F1k[0] - F2k[1] + 1j * (F2k[0] + F1k[1]))  # Eq. 35
    g21 = G21 + np.sum(2 * G110 * w11 + G101 * w20)  # Eq. 33
    c1_h = 1j / (2 * w0) * (g20 * g11 - 2 * abs(g11) ** 2 - abs(g02) ** 2 / 3) + g21 / 2  # Eq. 36
    qh = v / 2  # (P[:, 0] − i P[:, 1])/2: the Hassard critical vector in x
    return c1_h / np.linalg.norm(qh) ** 2, w0


def test_against_paper_finite_differences(short):
    """Appendix 2 by 1e-6 central differences (the paper) vs exact autodiff, Jeffcott/ShortBearing.

    The y coordinates carry the unit of the state's first entry (disk x, metres; v[0] = 1), so the
    paper's step 1e-6 is 0.7% of c_b = 150 µm: its error is truncation, O(h²). About 5e-4·c_b
    balances that against the round-off of the third derivatives, O(eps/h³): the best FD can do
    is then ~1e-5, against the 1e-13 agreement of the two autodiff routes."""
    h = short
    c = float(h.system.bearing.clearance)
    f = lambda q: h.system.f(q, h.omega_th)
    ref = complex(h.c1)
    steps = {
        "paper 1e-6": 1e-6,
        "1e-5": 1e-5,
        "1e-7": 1e-7,
        "balanced 5e-4 c_b": 5e-4 * c,
        "1e-8": 1e-8,
        "1e-9": 1e-9,
    }
    errs = {}
    print(f"\nc1 (autodiff, Kuznetsov normalisation) = {ref:.10e}")
    for name, step in steps.items():
        c1_fd, w0 = fd_appendix2_c1(f, h.q_star, step)
        errs[name] = (abs(c1_fd - ref) / abs(ref), abs(c1_fd.real - ref.real) / abs(ref.real))
        print(
            f"  FD step {name:20s} ({step:.2e}): |Δc1|/|c1| = {errs[name][0]:.2e}, "
            f"|ΔRe c1|/|Re c1| = {errs[name][1]:.2e}"
        )
        assert abs(w0 / float(h.omega0) - 1) < 1e-9
    paper = errs["paper 1e-6"]
    balanced = errs["balanced 5e-4 c_b"]
    # the paper's step is visibly off (~1e-3), though right in sign
    assert 1e-4 < paper[0] < 1e-2 and paper[1] < 1e-2
    # truncation: error ∝ h², so the 1e-5 step is ~100× worse than 1e-6
    assert errs["1e-5"][0] > 30 * paper[0]
    # the balanced step is much closer, and the autodiff result is the limit of both
    assert balanced[0] < paper[0] / 30 and balanced[0] < 3e-5
    # too small a step: round-off takes over
    assert errs["1e-9"][0] > errs["1e-8"][0] > balanced[0]


# --------------------------------------------------------------------------------------------------
# Invariance under the eigenvector's normalisation
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kappa", [2.5 * np.exp(0.7j), 0.3 * np.exp(-2.1j)])
def test_normalisation_invariance(short, kappa):
    """q → κq (complex κ, |κ| ≠ 1), recomputed: c1 → |κ|² c1, but sign Re c1, the journal
    amplitude 2ε|q_j| (ε from μ2 with the rescaled c1; α′ does not scale) and the predicted centre
    manifold are unchanged."""
    h = short
    sysu = h.system.unchecked()
    co = hopf_coefficients(_field, h.q_star, (sysu, h.omega_th), q_scale=jnp.asarray(kappa))
    c1k = complex(co.c1)
    assert np.sign(c1k.real) == np.sign(float(jnp.real(h.c1)))
    assert abs(c1k / (abs(kappa) ** 2 * complex(h.c1)) - 1) < 1e-10
    assert _rel(co.q, kappa * h.coefficients.q) < 1e-10
    omega = h.omega_th * (0.99 if float(h.mu2) < 0 else 1.01)
    mu2k = -c1k.real / float(h.alpha_prime)
    epsk = np.sqrt(float(omega - h.omega_th) / mu2k)
    j = h.system.index.journal(0)
    for d, direction in [(0, "x"), (2, "y")]:
        amp_k = 2 * epsk * abs(complex(co.q[j[d]]))
        amp = float(h.journal_amplitude(omega, direction=direction))
        print(f"\nκ = {kappa:.3f}: journal amplitude ({direction}) {amp_k:.6e} vs {amp:.6e} m")
        assert abs(amp_k / amp - 1) < 1e-10
    # the centre manifold x(z) is the same set: x_κ(z/κ) = x(z)
    z = 1e-3 * np.exp(1j * np.linspace(0, 2 * np.pi, 7))
    assert (
        _rel(co.centre_manifold(z / kappa) - h.q_star, h.coefficients.centre_manifold(z) - h.q_star)
        < 1e-9
    )


def test_failed_precomputed_threshold_is_refused(short):
    """`hopf(threshold=...)` reuses a solved threshold; one that holds no Hopf point is reported
    with the threshold's own message (not analysed at a stand-in speed), and `throw=False` marks
    it in the threshold's status instead."""
    failed = eqx.tree_at(lambda t: t.status, short.threshold, jnp.asarray(NO_CROSSING))
    with pytest.raises(ValueError, match="no Hopf crossing in the speed range"):
        hopf(short.system, OMEGA_RANGE, threshold=failed)
    quiet = hopf(short.system, OMEGA_RANGE, threshold=failed, throw=False)
    assert int(quiet.threshold.status) == NO_CROSSING
    again = hopf(short.system, OMEGA_RANGE, threshold=short.threshold)
    assert float(again.c1.real) == float(short.c1.real)


# --------------------------------------------------------------------------------------------------
# vmap and grad
# --------------------------------------------------------------------------------------------------


def _with_viscosity(system, mu):
    return eqx.tree_at(
        lambda s: (s.bearings[0].viscosity, s.bearings[1].viscosity), system, (mu, mu)
    )


@pytest.mark.slow
def test_vmap_over_viscosity_equals_loop(short):
    """A batch of three viscosities under `jax.vmap` (threshold scan, Newton and coefficients,
    `throw=False`) = the same three `hopf` calls in a loop. Slow only for the ~50 s compile of the
    vmapped threshold scan on a 2-core machine."""
    base = short.system
    mus = float(base.bearing.viscosity) * jnp.asarray([0.7, 1.0, 1.4])
    batched = jax.vmap(
        lambda mu: hopf(_with_viscosity(base, mu), OMEGA_RANGE, n_scan=N_SCAN, throw=False)
    )(mus)
    for i, mu in enumerate(np.asarray(mus)):
        one = hopf(_with_viscosity(base, jnp.asarray(mu)), OMEGA_RANGE, n_scan=N_SCAN)
        for name in [
            "omega_th",
            "omega0",
            "alpha_prime",
            "omega_prime",
            "c1",
            "mu2",
            "tau2",
            "beta2",
        ]:
            assert _rel(getattr(batched, name)[i], getattr(one, name)) < 1e-9, (name, mu)
        assert _rel(batched.coefficients.q[i], one.coefficients.q) < 1e-9
        assert bool(batched.supercritical[i]) == bool(one.supercritical)
    assert bool(jnp.all(batched.threshold.found))
    print(
        "\nΩ_th over μ:", np.asarray(batched.omega_th), "Re c1:", np.asarray(jnp.real(batched.c1))
    )


@pytest.mark.slow
def test_grad_wrt_preload_matches_finite_difference(sup):
    """d/d(preload) of the invariant amplitude law (A_x/c_b)²/δ = 4|q_x|²Ω_th/(μ2 c_b²) (signed:
    > 0 supercritical), through Ω_th (implicit), the eigenpair and c1, vs a central difference.

    Slow only because reverse mode through third derivatives of the Reynolds solve takes ~1–2 min
    to compile on a 2-core machine."""
    base = sup.system
    c = base.bearing.clearance
    jx = base.index.journal(0)[0]

    def law(preload):
        s = eqx.tree_at(
            lambda s: (s.bearings[0].preload, s.bearings[1].preload), base, (preload, preload)
        )
        h = hopf(s, OMEGA_RANGE, n_scan=N_SCAN)
        return 4 * jnp.abs(h.coefficients.q[jx]) ** 2 * h.omega_th / (h.mu2 * c**2)

    m = jnp.asarray(0.5)
    g = float(jax.grad(law)(m))
    step = 1e-5
    fd = float((law(m + step) - law(m - step)) / (2 * step))
    print(
        f"\nd law/d preload: grad {g:.10e}, central difference {fd:.10e}, rel {abs(g / fd - 1):.2e}"
    )
    assert abs(g / fd - 1) < 1e-5


# --------------------------------------------------------------------------------------------------
# Against simulation (slow)
# --------------------------------------------------------------------------------------------------

SAMPLES_PER_PERIOD = 24
BLOCK_PERIODS = 12
N_BLOCKS = 6
MAX_STEPS = 2_000_000
RTOL = 1e-7


def _block_times(starts, period):
    """`N_BLOCKS` save blocks of `BLOCK_PERIODS` periods, starting at `starts` (same shape each
    run, so one compile serves every simulation)."""
    n = BLOCK_PERIODS * SAMPLES_PER_PERIOD
    blocks = [s + np.arange(n) * period / SAMPLES_PER_PERIOD for s in starts]
    return np.concatenate(blocks), n


def _block_stats(ts, x, n):
    """Per block: (t_mid, first-harmonic semi-amplitude of x, whirl frequency [rad/s]).

    The frequency is from the up-crossings of x − mean (linear interpolation); the amplitude from
    a least-squares fit of [1, cos ωt, sin ωt, cos 2ωt, sin 2ωt] at that frequency."""
    out = []
    for b in range(ts.size // n):
        t, y = ts[b * n : (b + 1) * n], x[b * n : (b + 1) * n]
        y0 = y - y.mean()
        up = np.nonzero((y0[:-1] < 0) & (y0[1:] >= 0))[0]
        tc = t[up] - y0[up] * (t[up + 1] - t[up]) / (y0[up + 1] - y0[up])
        w = 2 * np.pi * (tc.size - 1) / (tc[-1] - tc[0])
        tt = t - t[0]
        A = np.stack(
            [
                np.ones_like(tt),
                np.cos(w * tt),
                np.sin(w * tt),
                np.cos(2 * w * tt),
                np.sin(2 * w * tt),
            ],
            1,
        )
        co = np.linalg.lstsq(A, y, rcond=None)[0]
        out.append((t.mean(), np.hypot(co[1], co[2]), w))
    return np.array(out)


def _cycle_run(h, omega, factor, starts):
    """Simulate from q* + factor·(q_pred(Ω, 0) − q*) and return the block stats of journal 0, x."""
    q0 = h.q_star + factor * (h.state(omega, 0.0) - h.q_star)
    T = float(h.period(omega))
    save, n = _block_times(np.asarray(starts, float), T)
    r = simulate(h.system, omega, q0, float(save[-1]), saveat=save, rtol=RTOL, max_steps=MAX_STEPS)
    assert int(r.status) == COMPLETED, r.message
    jx = h.system.index.journal(0)[0]
    return _block_stats(np.asarray(r.ts), np.asarray(r.qs[:, jx]), n)


def _omega_for_amplitude(h, fraction):
    """Ω = (1 ± δ)Ω_th with the predicted journal semi-amplitude `fraction`·c_b (∝ √δ)."""
    c = float(h.system.bearing.clearance)
    sign = 1.0 if bool(h.supercritical) else -1.0
    a1 = float(h.journal_amplitude(h.omega_th * (1 + sign * 0.01))) / c
    delta = 0.01 * (fraction / a1) ** 2
    return h.omega_th * (1 + sign * delta), delta


@pytest.mark.slow
def test_supercritical_cycle_against_simulation(sup):
    """Stable cycle at Ω = (1+δ)Ω_th, predicted amplitude 5% and 2.5% of c_b: start at 0.8× the
    predicted cycle and run 5 relaxation times 1/(2α′(Ω − Ω_th)); the settled amplitude is within
    5% of the prediction at 2.5% c_b, the ratio → 1 as δ → 0, and the whirl frequency is within
    1% of ω0 (and much closer to the predicted 2π/T(Ω)). On this 8×32 model the cycle branch
    folds at δ ≈ 0.018 (its Ω_jump, test_harmonic_balance), where the normal form puts 9% c_b, and
    at 5% c_b the branch is already ~8% above the normal form: hence the small amplitudes."""
    h = sup
    c = float(h.system.bearing.clearance)
    results = {}
    for fraction in (0.05, 0.025):
        omega, delta = _omega_for_amplitude(h, fraction)
        rate = 2 * float(h.alpha_prime) * float(omega - h.omega_th)
        t_end = 5.0 / rate
        starts = [0.0] + list(np.linspace(0.6, 1.0, N_BLOCKS - 1) * t_end)
        T = float(h.period(omega))
        starts = [s - (BLOCK_PERIODS * T if s > 0 else 0.0) for s in starts]
        stats = _cycle_run(h, omega, 0.8, starts)
        pred = float(h.journal_amplitude(omega))
        ratios = stats[:, 1] / pred
        final = ratios[-1]
        wsim = stats[-1, 2]
        results[fraction] = final
        print(
            f"\nA/c_b = {fraction}: δ = {delta:.3e}, Ω = {float(omega):.3f} rad/s, predicted "
            f"{pred / c:.4f} c_b, relaxation time {1 / rate:.2f} s, run {t_end:.1f} s"
        )
        print(
            "  t [s] / simulated ÷ predicted:",
            " ".join(f"{t:.1f}/{r:.4f}" for t, r in zip(stats[:, 0], ratios, strict=True)),
        )
        print(
            f"  whirl: simulated {wsim:.4f} rad/s, ω0 {float(h.omega0):.4f} (rel {wsim / float(h.omega0) - 1:+.2e}),"
            f" 2π/T(Ω) {2 * np.pi / T:.4f} (rel {wsim * T / (2 * np.pi) - 1:+.2e})"
        )
        # settled: the last half relaxation time moves the envelope < 0.3%
        # (an exponential approach leaves a gap ∝ the last step: e^{-4.5} − e^{-5} of the start's)
        assert abs(ratios[-1] / ratios[-2] - 1) < 3e-3
        assert ratios[0] < 0.85  # it started inside and grew
        assert abs(wsim * T / (2 * np.pi) - 1) < 1e-3
        if fraction == 0.025:
            assert abs(final - 1) < 0.05
            assert abs(wsim / float(h.omega0) - 1) < 0.01
    assert abs(results[0.025] - 1) < abs(results[0.05] - 1)


@pytest.mark.slow
def test_subcritical_envelope_against_simulation(sub):
    """Unstable cycle at Ω = (1−δ)Ω_th, predicted amplitude 5% of c_b: a start at 0.7× decays and
    a start at 1.4× grows (envelope after 6 s, ~0.55 relaxation times, vs the first periods)."""
    h = sub
    c = float(h.system.bearing.clearance)
    omega, delta = _omega_for_amplitude(h, 0.05)
    pred = float(h.journal_amplitude(omega))
    T = float(h.period(omega))
    t_end = 6.0
    starts = [0.0] + list(
        np.linspace(t_end / (N_BLOCKS - 1), t_end, N_BLOCKS - 1) - BLOCK_PERIODS * T
    )
    print(
        f"\nsubcritical: δ = {delta:.3e}, Ω = {float(omega):.3f} rad/s, predicted {pred / c:.4f} c_b"
    )
    env = {}
    for factor in (0.7, 1.4):
        stats = _cycle_run(h, omega, factor, starts)
        ratios = stats[:, 1] / pred
        env[factor] = ratios
        print(
            f"  start {factor}×: t [s] / amplitude ÷ predicted:",
            " ".join(f"{t:.2f}/{r:.4f}" for t, r in zip(stats[:, 0], ratios, strict=True)),
        )
        assert abs(ratios[0] / factor - 1) < 0.05  # it starts where it was put
    assert np.all(np.diff(env[0.7]) < 0) and env[0.7][-1] < 0.9 * env[0.7][0]
    assert np.all(np.diff(env[1.4]) > 0) and env[1.4][-1] > 1.3 * env[1.4][0]
