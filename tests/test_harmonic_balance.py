"""Harmonic balance, its continuation and the nonlinear verdict (rotorjax.analysis.harmonic_balance,
continue_cycles(method="harmonic_balance"), nonlinear_verdict).

References:
- shooting (`periodic_orbit`: Newton through diffrax, monodromy by autodiff): the same orbit of
  the Jeffcott rotor on lemon-bore bearings, solved independently;
- the Hopf normal form with a quintic term (closed-form circles μ = r⁴ − r², fold at μ = −1/4);
- the third-order normal form (Eqs. 38–42): amplitude ∝ √δ as δ = |Ω/Ω_th − 1| → 0;
- long diffrax transients: the settled cycle of a supercritical rotor, the decay and growth about
  a subcritical rotor's unstable cycle, and the jump past a hard design's Ω_jump.
"""

from __future__ import annotations

import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _transients import assert_unstable_cycle_separates

from rotorjax.analysis import (
    PeriodicOrbitError,
    VectorField,
    continue_cycles,
    equilibrium,
    harmonic_balance,
    hopf,
    nonlinear_verdict,
    periodic_orbit,
    settled_whirl,
    simulate,
)
from rotorjax.bearing import ShortBearing
from rotorjax.presets import jeffcott_from_groups

W = 1.0


def quintic(x, mu):
    r2 = x[0] ** 2 + x[1] ** 2
    g = mu + r2 - r2**2
    return jnp.stack([g * x[0] - W * x[1], W * x[0] + g * x[1]])


FIELD = VectorField(quintic, 2)


def _circle(r, n=32, period=2 * np.pi):
    t = np.linspace(0.0, period, n, endpoint=False)
    w = 2 * np.pi / period
    return t, np.stack([r * np.cos(w * t), r * np.sin(w * t)], axis=1)


@pytest.fixture(scope="module")
def short_hopf():
    s = jeffcott_from_groups(gamma=0.3, stiffness_bar=1.0, bearing_type=ShortBearing, grid=None)
    return hopf(s, (20.0, 20000.0), n_scan=40)


@pytest.fixture(scope="module")
def lemon_sub():
    """The demo's subcritical design (K̄ = 1, Γ = 0.5), 8×32."""
    s = jeffcott_from_groups(gamma=0.5, stiffness_bar=1.0, grid=(8, 32))
    return hopf(s, (20.0, 20000.0), n_scan=40)


@pytest.fixture(scope="module")
def lemon_super():
    """The demo's supercritical design (K̄ = 5, Γ = 0.1), 8×32."""
    s = jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    return hopf(s, (20.0, 20000.0), n_scan=40)


# --------------------------------------------------------------------------------------------------
# the textbook case


def test_quintic_orbit_closed_form():
    """A circle is one harmonic: radius, period and the non-trivial multiplier are exact to the
    Newton tolerance, by Hill's method, the Magnus integral and the monodromy integration."""
    mu = -0.02
    r = np.sqrt((1 - np.sqrt(1 + 4 * mu)) / 2)
    expected = np.exp(2 * r**2 * (1 - 2 * r**2) * 2 * np.pi / W)
    for floquet in ("monodromy", "hill", "magnus"):
        o = harmonic_balance(FIELD, mu, _circle(1.1 * r), n_harmonics=4, floquet=floquet)
        assert o.converged and o.method == "harmonic_balance"
        assert abs(o.amplitude / r - 1) < 1e-9
        assert abs(o.period * W / (2 * np.pi) - 1) < 1e-10
        assert o.truncation_error < 1e-12
        assert o.trivial_error < 1e-8
        np.testing.assert_allclose(np.real(o.nontrivial_multipliers), [expected], rtol=1e-7)
        assert not o.stable


def test_quintic_fold_by_harmonic_balance():
    """The quintic's fold of cycles at μ = −1/4, r = 1/√2, by the harmonic-balance continuation."""
    mu = -0.02
    r0 = np.sqrt((1 - np.sqrt(1 + 4 * mu)) / 2)
    o = harmonic_balance(FIELD, mu, _circle(1.1 * r0), n_harmonics=4, floquet="hill")
    b = continue_cycles(
        FIELD, o, (-0.5, 0.3), direction=-1, max_points=40, method="harmonic_balance"
    )
    r = b.amplitude
    assert np.max(np.abs(b.omega - (r**4 - r**2))) < 1e-9
    assert len(b.folds) == 1 and abs(b.omega_fold + 0.25) < 1e-5
    assert abs(b.folds[0].amplitude - 1 / np.sqrt(2)) < 2e-3
    away = np.abs(r**2 - 0.5) > 0.02
    np.testing.assert_array_equal(b.stable[away], (r**2 > 0.5)[away])
    assert b.stats["flow_evaluations"] == 0  # the Magnus multipliers: no flow integration


def test_magnus_monodromy_closed_form():
    """A rotating linear system A(t) = R(ωt)·B·R(ωt)ᵀ has, in the co-rotating frame, the constant
    matrix B − ωS (S the rotation generator), so over T = 2π/ω its monodromy is exp((B − ωS)T)
    exactly. A(t) holds harmonics 0 and 2 only, so its 8 samples interpolate it exactly and what
    remains is the Magnus error: fourth order (16× smaller per doubling of the steps) and below
    1e-8 at the default steps."""
    from rotorjax.analysis.periodic._harmonic_balance import (
        interpolate_periodic,
        magnus_monodromy,
    )

    w = 1.3
    T = 2 * np.pi / w
    B = np.array([[-0.4, 1.1], [-0.7, 0.2]])
    S = np.array([[0.0, -1.0], [1.0, 0.0]])

    def A(t):
        c, s_ = np.cos(w * t), np.sin(w * t)
        R = np.array([[c, -s_], [s_, c]])
        return R @ B @ R.T

    N = 8
    J = jnp.asarray(np.stack([A(j * T / N) for j in range(N)]))
    exact = jax.scipy.linalg.expm(jnp.asarray((B - w * S) * T))
    taus = jnp.linspace(0.1, 6.0, 7)
    np.testing.assert_allclose(
        interpolate_periodic(J, taus), np.stack([A(t / w) for t in np.asarray(taus)]), atol=1e-13
    )
    err = [float(jnp.max(jnp.abs(magnus_monodromy(J, T, m) - exact))) for m in (32, 64, 128)]
    assert 12 < err[0] / err[1] < 20 and 12 < err[1] / err[2] < 20, err
    assert float(jnp.max(jnp.abs(magnus_monodromy(J, T) - exact))) < 1e-8


# --------------------------------------------------------------------------------------------------
# the Jeffcott rotor


@pytest.mark.slow
def test_against_shooting_lemon_bore(lemon_sub):
    """Harmonic balance and shooting solve the same unstable cycle at 0.98 Ω_th (lemon bore,
    8×32): period, amplitude and the multipliers that matter (|μ| > 1e-3) agree to 1e-6."""
    h = lemon_sub
    omega = 0.98 * float(h.omega_th)
    sh = periodic_orbit(h.system, omega, h)
    hb = harmonic_balance(h.system, omega, sh, n_harmonics=24)
    hill = harmonic_balance(h.system, omega, hb, n_harmonics=24, floquet="hill")
    magnus = harmonic_balance(h.system, omega, hb, n_harmonics=24, floquet="magnus")
    print(f"\ntruncation {hb.truncation_error:.2e}, T {sh.period:.9g} / {hb.period:.9g}")
    assert abs(hb.period / sh.period - 1) < 1e-6
    assert abs(hb.amplitude / sh.amplitude - 1) < 1e-6

    def big(m):
        m = np.asarray(m)
        return np.sort_complex(m[np.abs(m) > 1e-3])

    for o in (hb, hill, magnus):
        a, b = big(sh.multipliers), big(o.multipliers)
        assert a.shape == b.shape
        np.testing.assert_allclose(np.abs(b), np.abs(a), rtol=1e-6)
    assert hb.stable == sh.stable == hill.stable == magnus.stable
    # Hill's matrix and the Magnus integral are made of the same 96 Jacobian samples, and both
    # tend to the Floquet multipliers of their interpolant: they agree closer than either does
    # with the flow
    np.testing.assert_allclose(big(magnus.multipliers), big(hill.multipliers), rtol=1e-7)
    assert np.all(np.isfinite(np.asarray(magnus.monodromy)))


@pytest.mark.slow  # ~83 s on a 2-core host (the quick loop stays short)
def test_spectral_convergence(short_hopf):
    """The truncation error and the distance to a 32-harmonic solution fall geometrically in H."""
    h = short_hopf
    omega = 0.97 * float(h.omega_th)
    ref = harmonic_balance(h.system, omega, h, n_harmonics=32)
    Hs = np.array([4, 8, 12, 16])
    err, trunc = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for H in Hs:
            o = harmonic_balance(h.system, omega, ref, n_harmonics=int(H), floquet="hill")
            err.append(abs(o.amplitude / ref.amplitude - 1) + abs(o.period / ref.period - 1))
            trunc.append(o.truncation_error)
    err, trunc = np.array(err), np.array(trunc)
    print(f"\nH = {Hs}: error {err}, truncation {trunc}")
    # exponential convergence: log(error) linear in H with a negative slope, 4 orders over 4 → 16
    slope = np.polyfit(Hs, np.log(trunc), 1)[0]
    assert slope < -0.5
    assert np.all(np.diff(np.log(trunc)) < 0)
    assert trunc[-1] < 1e-4 * trunc[0]
    assert err[-1] < 1e-6 and err[0] > 10 * err[-1]


def test_normal_form_limit(short_hopf):
    """As δ → 0 the harmonic-balance amplitude / normal-form amplitude → 1, and amplitude ∝ √δ
    (the normal form's slope 1/2 in log–log)."""
    h = short_hopf
    w = float(h.omega_th)
    deltas = np.array([4e-3, 2e-3, 1e-3, 5e-4])
    amp, ratio = [], []
    for d in deltas:
        om = w * (1 - d)  # subcritical: the cycle lies below Ω_th
        o = harmonic_balance(h.system, om, h, n_harmonics=8)
        amp.append(o.amplitude)
        ratio.append(o.amplitude / float(h.journal_amplitude(om)))
    ratio = np.array(ratio)
    print(f"\nδ = {deltas}, ratio = {ratio}")
    assert np.all(np.diff(np.abs(ratio - 1)) < 0)
    slope_r, intercept = np.polyfit(deltas, ratio, 1)
    assert abs(intercept - 1) < 1e-3
    slope = np.polyfit(np.log(deltas), np.log(amp), 1)[0]
    assert abs(slope - 0.5) < 5e-3


@pytest.mark.slow
def test_subcritical_cycle_against_transients(short_hopf):
    """Starts at 0.9× and 1.1× the harmonic-balance unstable cycle (about the equilibrium) at
    0.95 Ω_th decay and grow."""
    h = short_hopf
    omega = 0.95 * float(h.omega_th)
    b = continue_cycles(h.system, h, (0.9 * float(h.omega_th), 1.1 * float(h.omega_th)))
    k = int(np.argmin(np.abs(b.omega - omega)))
    o = harmonic_balance(h.system, omega, b.orbits[k], n_harmonics=16)
    assert not o.stable
    q_eq = equilibrium(h.system, omega).q
    assert_unstable_cycle_separates(h.system, omega, o, q_eq)


def _settled(system, omega, q0, duration, n_save, period):
    """Semi-amplitude of journal 0's x and the whirl frequency over the last 20 periods."""
    ts = np.linspace(0.0, duration, n_save)
    r = simulate(system, omega, q0, duration, saveat=ts, rtol=1e-8, max_steps=1_000_000)
    assert bool(np.all(np.asarray(r.valid))), r.message
    w = settled_whirl(r, settle=1.0 - 20 * period / duration)
    return w.amplitude, w.frequency


@pytest.mark.slow
def test_supercritical_cycle_settles_in_simulation(lemon_super):
    """A long transient of the demo's supercritical design at 1.01 Ω_th (8×32), started 3% off
    the harmonic-balance cycle, settles on it: amplitude within 1%, frequency within 0.1%."""
    h = lemon_super
    omega = 1.01 * float(h.omega_th)
    o = harmonic_balance(h.system, omega, h, n_harmonics=16)
    assert o.stable
    q_eq = equilibrium(h.system, omega).q
    q0 = q_eq + 1.03 * (o.state - q_eq)
    slowest = float(np.max(np.abs(o.nontrivial_multipliers)))
    # 400 periods shrink the 3% start error by slowest^400 (≈ 0.17 at 0.9956 per period)
    print(f"\nslowest multiplier {slowest:.5f}: 3% → {3 * slowest**400:.2f}% in 400 periods")
    assert slowest**400 < 0.25
    amp, freq = _settled(h.system, omega, q0, 400 * o.period, 400 * 24, o.period)
    print(f"\nsimulated {amp:.5e} m, {freq:.6f} rad/s; HB {o.amplitude:.5e} m, {o.frequency:.6f}")
    assert abs(amp / o.amplitude - 1) < 0.01
    assert abs(freq / o.frequency - 1) < 1e-3


# --------------------------------------------------------------------------------------------------
# the verdict


@pytest.fixture(scope="module")
def super_verdict(lemon_super):
    return nonlinear_verdict(lemon_super.system, lemon_super, n_harmonics=16)


def test_verdict_supercritical_demo_case_is_hard(lemon_super, super_verdict):
    """The demo's "supercritical" case (K̄ = 5, Γ = 0.1): the small stable cycle folds just above
    Ω_th, before 0.3 c_b: a hard loss of stability (simulations at 16×64 found the small cycle at
    1.01 Ω_th and none at 1.03 Ω_th)."""
    v = super_verdict
    w = float(lemon_super.omega_th)
    print(f"\n{v.message}")
    assert v.outcome == "hard"
    assert 1.005 < v.omega_jump / w < 1.03
    assert np.isnan(v.omega_fold) and np.isnan(v.omega_limit)
    c = float(lemon_super.system.bearings[0].clearance)
    assert v.amplitude_limit == pytest.approx(0.3 * c)
    assert np.all(v.envelope_amplitude < v.amplitude_limit)
    assert np.all(np.diff(v.envelope_omega) > 0)


@pytest.mark.slow
def test_verdict_hard_jump_in_simulation(lemon_super, super_verdict):
    """Just above Ω_jump no small cycle exists: a transient started at the last small stable
    cycle (the envelope's end) leaves it and grows past amplitude_limit."""
    h, v = lemon_super, super_verdict
    omega = v.omega_jump * 1.005
    o_small = v.branch.orbits[len(v.envelope_omega) - 1]
    jx = h.system.index.journal(0)[0]
    ts = np.linspace(0.0, 400 * o_small.period, 400 * 16)
    r = simulate(h.system, omega, o_small.state, float(ts[-1]), saveat=ts, rtol=1e-8, throw=False)
    x = np.asarray(r.qs[:, jx])[np.asarray(r.valid)]
    tt = np.asarray(r.ts)[np.asarray(r.valid)]
    late = x[tt > tt[-1] - 5 * o_small.period]
    amp = 0.5 * (late.max() - late.min())
    print(
        f"\nΩ = {omega / float(h.omega_th):.4f} Ω_th: late semi-amplitude {amp:.3e} m ({r.message})"
    )
    assert amp > v.amplitude_limit or r.event == "rub"


def test_verdict_subcritical(lemon_sub):
    """The demo's subcritical design: the fold Ω_fold lies below Ω_th, the envelope runs from it up
    to (Ω_th, 0), and past the fold the branch is stable (the large whirl)."""
    h = lemon_sub
    v = nonlinear_verdict(h.system, h, n_harmonics=16)
    w = float(h.omega_th)
    print(f"\n{v.message}")
    assert v.outcome == "subcritical"
    assert 0.5 < v.omega_fold / w < 1.0
    assert np.isnan(v.omega_jump)
    assert v.envelope_omega[0] == pytest.approx(v.omega_fold)
    assert v.envelope_omega[-1] == pytest.approx(w) and v.envelope_amplitude[-1] == 0.0
    # the cycles from Ω_th to the fold are unstable and the branch turns back up in Ω past the
    # fold. (Beyond it the orbit nears the wall: at 16 harmonics its truncation error is several %
    # and its multipliers are not asserted; the fold's convergence in H is the slow test below.)
    b = v.branch
    k = b.folds[0].index
    assert np.all(~b.stable[:k])
    assert np.all(np.diff(b.omega[:k]) < 0) and b.omega[k + 2] > b.omega[k]


@pytest.mark.slow
def test_fold_converges_in_harmonics(lemon_sub):
    """Ω_fold of the subcritical design with 16 and 24 harmonics agrees to 1e-3 relative (measured:
    0.76281, 0.76321 and, with 32, 0.76326 Ω_th at 8×32), although the orbits at the fold have a
    truncation error of ~1e-2 at 16 harmonics."""
    h = lemon_sub
    w = float(h.omega_th)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        folds = [
            continue_cycles(h.system, h, (0.3 * w, 2 * w), n_harmonics=H, max_points=16).omega_fold
            for H in (16, 24)
        ]
    print(f"\nΩ_fold/Ω_th = {folds[0] / w:.6f} (H = 16), {folds[1] / w:.6f} (H = 24)")
    assert abs(folds[0] / folds[1] - 1) < 1e-3


# --------------------------------------------------------------------------------------------------
# bad input


def test_bad_input_is_clear(short_hopf):
    s = short_hopf.system
    w = float(short_hopf.omega_th)
    t, qs = _circle(0.3)
    with pytest.raises(ValueError, match="not a cycle"):
        harmonic_balance(FIELD, -0.1, (t, np.zeros_like(qs) + 0.2))
    with pytest.raises(ValueError, match="n_time"):
        harmonic_balance(FIELD, -0.1, (t, qs), n_harmonics=8, n_time=10)
    bad = qs.copy()
    bad[3, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        harmonic_balance(FIELD, -0.1, (t, bad))
    with pytest.raises(ValueError, match="n_harmonics"):
        harmonic_balance(FIELD, -0.1, (t, qs), n_harmonics=0)
    with pytest.raises(ValueError, match="floquet"):
        harmonic_balance(FIELD, -0.1, (t, qs), floquet="euler")
    with pytest.raises(ValueError, match="shape"):
        harmonic_balance(s, 0.97 * w, (t, qs))
    with pytest.raises(ValueError, match="does not contain the Hopf point"):
        continue_cycles(s, short_hopf, (0.5 * w, 0.9 * w), method="harmonic_balance")
    o = harmonic_balance(FIELD, -0.02, _circle(0.15), n_harmonics=4)
    with pytest.raises(ValueError, match="does not contain the start"):
        continue_cycles(FIELD, o, (0.0, 0.3), direction=1)
    with pytest.raises(ValueError, match="method"):
        continue_cycles(FIELD, o, (-0.5, 0.3), direction=1, method="collocation")
    with pytest.raises(ValueError, match="amplitude_limit"):
        nonlinear_verdict(s, short_hopf, amplitude_limit=-1.0)
    # below the quintic's fold there is no cycle: the solve says why
    with pytest.raises(PeriodicOrbitError, match="omega = -0.6"):
        harmonic_balance(FIELD, -0.6, _circle(0.8), n_harmonics=4)


# --------------------------------------------------------------------------------------------------
# jit, vmap and grad through the solve


@pytest.mark.slow  # ~43 s on a 2-core host (the quick loop stays short)
def test_solve_composes_with_vmap_and_grad(short_hopf):
    """The harmonic-balance core (`hb_solve`) under `vmap` over speeds equals the loop, and the
    derivative of the whirl frequency with respect to Ω and to the bearing viscosity (implicit
    differentiation through optimistix, the custom JVP's parameter tangents) matches central
    differences."""
    import equinox as eqx
    import jax

    from rotorjax.analysis.periodic._harmonic_balance import hb_config, hb_solve
    from rotorjax.analysis.periodic._orbit import _problem

    h = short_hopf
    w = float(h.omega_th)
    o = harmonic_balance(h.system, 0.97 * w, h, n_harmonics=8)
    C0, wref = jnp.asarray(o.harmonics), jnp.asarray(o.frequency)
    cfg = hb_config(8, None, 1e-12, 30)

    def whirl(system, omega):
        C, ww, ok, res, steps = hb_solve(_problem(system), omega, C0, 1.0, C0, wref, cfg)
        return ww * wref

    oms = jnp.asarray([0.965, 0.97, 0.975]) * w
    batched = jax.vmap(lambda om: whirl(h.system, om))(oms)
    loop = jnp.stack([whirl(h.system, om) for om in oms])
    np.testing.assert_allclose(batched, loop, rtol=1e-12)

    d_ad = jax.grad(lambda om: whirl(h.system, om))(oms[1])
    e = 1e-4 * w
    d_fd = (whirl(h.system, oms[1] + e) - whirl(h.system, oms[1] - e)) / (2 * e)
    np.testing.assert_allclose(d_ad, d_fd, rtol=1e-5)

    def with_mu(mu):
        b = eqx.tree_at(lambda s: s.viscosity, h.system.bearing, mu)
        return eqx.tree_at(lambda s: s.bearings, h.system, (b, b))

    mu0 = float(h.system.bearing.viscosity)
    g_ad = jax.grad(lambda mu: whirl(with_mu(mu), oms[1]))(jnp.asarray(mu0))
    em = 1e-4 * mu0
    g_fd = (whirl(with_mu(mu0 + em), oms[1]) - whirl(with_mu(mu0 - em), oms[1])) / (2 * em)
    np.testing.assert_allclose(g_ad, g_fd, rtol=1e-5)


@pytest.mark.slow
def test_sweep_verdict_and_chart(tmp_path):
    """`sweep(..., verdict=True)` over Γ at K̄ = 5 (8×32): every point with a Hopf point gets an
    outcome consistent with its type (subcritical ⇔ l1 > 0; Ω_fold < Ω_th on subcritical points,
    Ω_jump > Ω_th on hard ones), the demo's point Γ = 0.1 is hard, the table carries the columns
    and the chart draws the Ω̄_jump / Ω̄_fold lines."""
    from rotorjax import plot
    from rotorjax.analysis import sweep

    def make(p):
        return jeffcott_from_groups(gamma=p["gamma"], stiffness_bar=5.0, grid=(8, 32))

    gammas = jnp.asarray([0.1, 0.3, 1.0, 2.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = sweep(make, {"gamma": gammas}, (20.0, 20000.0), n_scan=40, verdict=True, progress=False)
    v = r.verdict
    print("\n" + "\n".join(f"Γ = {g:g}: {m}" for g, m in zip(np.asarray(gammas), v.messages)))
    assert v.outcome[0] == "hard"
    for i in range(len(r)):
        if not r.found[i]:
            assert v.outcome[i] == "none"
            continue
        assert (v.outcome[i] == "subcritical") == bool(r.subcritical[i])
        if v.outcome[i] == "subcritical" and np.isfinite(v.omega_fold[i]):
            assert v.omega_fold[i] < r.omega_th[i]
        if v.outcome[i] == "hard":
            assert v.omega_jump[i] > r.omega_th[i]
            np.testing.assert_allclose(
                v.omega_bar_jump[i, 0] / r.omega_bar_th[i, 0], v.omega_jump[i] / r.omega_th[i]
            )
    row = r.rows()[0]
    assert row["outcome"] == "hard" and row["omega_jump"] == pytest.approx(v.omega_jump[0])
    # the batched program (the accelerator's choice) gives the same outcomes and fold speeds to
    # the accuracy of its parabola fit (see test_batched_verdict_equals_the_sequential_one)
    from rotorjax.analysis._sweep import sweep_verdict

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        vb = sweep_verdict(r, progress=False, method="batched")
    assert list(vb.outcome) == list(v.outcome)
    for key in ("omega_fold", "omega_jump", "omega_limit"):
        np.testing.assert_allclose(getattr(vb, key), getattr(v, key), rtol=5e-4)
    fig = plot.verdict_chart(r, "K̄ = 5")
    fig.savefig(tmp_path / "verdict.png")
    assert len(fig.axes[0].lines) >= 2


@pytest.mark.slow
def test_batched_verdict_equals_the_sequential_one(lemon_super, lemon_sub, super_verdict):
    """`batched_verdict` (one compiled program under vmap, a fixed step budget) on the demo's two
    designs and a third whose speed range ends after its first cycles: the recorded cycles of the
    first two are the sequential branch's (same steps, same corrector), the outcomes agree, and
    the fold speeds agree to 5e-4 relative. The batch reads a fold off the parabola through the
    three cycles around the turn, the sequential continuation corrects extra cycles onto it; 5e-4
    is the change of the subcritical Ω_fold from 16 to 24 harmonics, so within the harmonics'
    own resolution. The third point stops on its range and leaves the other two untouched."""
    import equinox as eqx

    from rotorjax.analysis import batched_verdict

    hs = (lemon_super, lemon_sub, lemon_super)

    def stack(*xs):
        return jnp.stack(xs) if eqx.is_array(xs[0]) else xs[0]

    batch = jax.tree_util.tree_map(stack, *hs)
    w = np.array([float(h.omega_th) for h in hs])
    rng = np.stack([0.3 * w, 2.0 * w], axis=1)
    rng[2, 1] = 1.008 * w[2]  # past the first two cycles (1.0027, 1.0061 Ω_th), before the third
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out, rec = batched_verdict(batch, omega_range=rng, max_points=30, n_harmonics=16)
        seq_sub = nonlinear_verdict(lemon_sub.system, lemon_sub, max_points=30, n_harmonics=16)
    seq = (super_verdict, seq_sub)
    for i, v in enumerate(seq):
        keep = rec.recorded[i]
        b = v.branch
        n = min(int(keep.sum()), len(b))
        np.testing.assert_allclose(rec.omega[i][keep][:n], b.omega[:n], rtol=1e-8)
        np.testing.assert_allclose(rec.amplitude[i][keep][:n], b.amplitude[:n], rtol=1e-6)
        np.testing.assert_array_equal(rec.spectral_radius[i][keep][:n] < 1, b.stable[:n])
        assert out[i]["outcome"] == v.outcome
    assert out[0]["outcome"] == "hard" and out[1]["outcome"] == "subcritical"
    np.testing.assert_allclose(out[0]["omega_jump"], super_verdict.omega_jump, rtol=5e-4)
    np.testing.assert_allclose(out[1]["omega_fold"], seq_sub.omega_fold, rtol=5e-4)
    assert int(rec.recorded[2].sum()) == 2 and out[2]["outcome"] == "undetermined"
    assert "Ω left omega_range" in out[2]["message"]
    with pytest.raises(ValueError, match="hopf_results is invalid"):
        batched_verdict(lemon_super)


@pytest.mark.slow
def test_benign_verdict_confirmed_by_simulation():
    """A benign design (K̄ = 5, Γ = 5, 8×32, H = 16): its stable cycle grows smoothly past
    0.3 c_b. Simulated at a branch cycle of 0.68 c_b (about 1.037 Ω_th, far past the normal
    form's reach and past where the demo's hard design jumps), a start at half its amplitude
    grows and settles on it: amplitude within 1%, frequency within 0.1% (as the supercritical
    settling test), after 12 relaxation times (the offset shrinks by e^−12)."""
    s = jeffcott_from_groups(gamma=5.0, stiffness_bar=5.0, grid=(8, 32))
    h = hopf(s, (20.0, 20000.0), n_scan=40)
    c = float(s.bearings[0].clearance)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v = nonlinear_verdict(s, h, n_harmonics=16)
    assert v.outcome == "benign" and float(h.omega_th) < v.omega_limit < 1.02 * float(h.omega_th)
    b = v.branch
    # the small cycles up to the limit are stable, and so is every cycle up to 0.68 c_b
    k = int(np.argmin(np.abs(b.amplitude / c - 0.68)))
    assert np.all(b.stable[: k + 1]) and b.orbits[k].truncation_error < 1e-4
    o = b.orbits[k]
    omega = float(o.omega)
    tau = o.relaxation_time
    assert tau == pytest.approx(o.period / -np.log(np.max(np.abs(o.nontrivial_multipliers))))
    print(
        f"\nΩ = {omega / float(h.omega_th):.4f} Ω_th, cycle {o.amplitude / c:.3f} c_b, τ = {tau:.3f} s"
    )
    q_eq = equilibrium(s, omega).q
    q0 = q_eq + 0.5 * (o.state - q_eq)
    n_periods = int(np.ceil(12 * tau / o.period))
    amp, freq = _settled(s, omega, q0, n_periods * o.period, n_periods * 24, o.period)
    print(
        f"simulated {amp / c:.5f} c_b, {freq:.6f} rad/s; HB {o.amplitude / c:.5f} c_b, {o.frequency:.6f}"
    )
    assert abs(amp / o.amplitude - 1) < 0.01
    assert abs(freq / o.frequency - 1) < 1e-3
