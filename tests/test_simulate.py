"""Transients (rotorjax.analysis.simulate) against linear theory, scipy, finite differences.

The model is the built-in Jeffcott rotor on lemon-bore bearings with a small (8, 32) grid:
Ω_th ≈ 675 rad/s there, so Ω = 540 rad/s (0.8 Ω_th) is a stable balanced speed.
"""

from __future__ import annotations

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rotorjax.analysis import _postprocess as post, equilibrium, jacobian, linear_stability
from rotorjax.analysis._simulate import (
    COMPLETED,
    EVENT,
    MAX_STEPS,
    SimulationError,
    rub_ratios,
    simulate,
)
from rotorjax.presets import default_jeffcott
from rotorjax.system import LinearRamp, Unbalance

GRID = (8, 32)
OMEGA = 540.0


@pytest.fixture(scope="module")
def system():
    return default_jeffcott(GRID)


@pytest.fixture(scope="module")
def stab(system):
    return linear_stability(system, OMEGA)


def _c(system):
    return float(system.bearing.clearance)


def test_unbalance_response_matches_linear(system, stab):
    """Steady synchronous amplitude of a small unbalance = (iΩI − J)⁻¹ b, journal and disk."""
    qs, jac = stab.equilibrium.q, stab.jacobian
    sys_u = eqx.tree_at(
        lambda s: s.unbalance, system, Unbalance(0, 1.0, 0.3), is_leaf=lambda x: x is None
    )
    # forcing: g(t) = f(q*, Ω, t) − f(q*, Ω) = Re(b e^{iΩt}); b = g(0) − i g(T/4)
    g = lambda t: sys_u.f(qs, OMEGA, t) - sys_u.f(qs, OMEGA)
    b = np.asarray(g(0.0)) - 1j * np.asarray(g(0.5 * np.pi / OMEGA))
    Q1 = np.linalg.solve(1j * OMEGA * np.eye(qs.size) - np.asarray(jac), b)
    c = _c(system)
    jx = system.index.journal(0)[0]
    U = 2e-3 * c / abs(Q1[jx])  # journal amplitude 0.2% of c_b: the linear regime
    sys_u = eqx.tree_at(lambda s: s.unbalance.magnitude, sys_u, jnp.asarray(U))
    Q = U * Q1
    sigma = -np.max(np.asarray(stab.modes.eigenvalues.real))
    period = 2 * np.pi / OMEGA
    n_fit = 20
    t1 = period * np.ceil((12.0 / sigma) / period + n_fit)
    ts_fit = t1 - period * n_fit + np.arange(n_fit * 64) * period / 64
    r = simulate(sys_u, OMEGA, qs, t1, saveat=ts_fit)
    assert int(r.status) == COMPLETED and not r.autonomous
    dev = np.asarray(r.qs) - np.asarray(qs)
    Q_sim = 2.0 * np.mean(dev * np.exp(-1j * OMEGA * np.asarray(r.ts))[:, None], axis=0)
    idx = system.index
    for name, ids in (("journal", idx.journal(0)), ("disk", idx.disk(0))):
        for i in (ids[0], ids[2]):
            err = abs(Q_sim[i] - Q[i]) / abs(Q[i])
            print(f"unbalance {name} state {i}: |Q| = {abs(Q[i]):.4e} m, rel. error {err:.2e}")
            assert err < 0.01
    # post-processing: peak-to-peak ≈ 2|Q| (x and y), dominant whirl at 1×
    p2p = post.peak_to_peak(r, settle=0.0)
    for k, i in enumerate((idx.journal(0)[0], idx.journal(0)[2])):
        assert p2p["journal"][0, k] == pytest.approx(2 * abs(Q[i]), rel=0.02)
    sp = post.spectrum(r, settle=0.0)
    assert sp.whirl_ratio == pytest.approx(1.0, rel=1e-3)
    # the settled whirl: journal 0's x semi-amplitude |Q_x| and the synchronous frequency Ω (64
    # samples a period place the peaks to 1 - cos(π/64) ≈ 1.2e-3 and the crossings far closer)
    w = post.settled_whirl(r, settle=0.0)
    assert w.samples == n_fit * 64 and w.t_start == pytest.approx(float(ts_fit[0]))
    assert w.amplitude == pytest.approx(abs(Q[jx]), rel=0.02)
    assert w.frequency == pytest.approx(OMEGA, rel=1e-4)


def test_balanced_decay_rate(system, stab):
    """A small perturbation along the critical mode decays at Re λ1 (2%)."""
    qs = stab.equilibrium.q
    lam = complex(stab.modes.eigenvalues[0])
    vec = np.asarray(stab.modes.eigenvectors[:, 0])
    jx = system.index.journal(0)[0]
    vec = vec / vec[jx]
    c = _c(system)
    q0 = qs + 1e-3 * c * jnp.asarray(vec.real)
    t1 = 4.0 / abs(lam.real)
    r = simulate(system, OMEGA, q0, t1, n_save=4001)
    assert r.autonomous and int(r.status) == COMPLETED
    ts, q = r.trimmed()
    dx = q[:, jx] - float(qs[jx])
    # envelope: local maxima of |Δx_j|, refined by a parabola, after the faster modes died
    a = np.abs(dx)
    i = np.where((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    i = i[ts[i] > 0.15 * t1]
    y0, y1, y2 = np.log(a[i - 1]), np.log(a[i]), np.log(a[i + 1])
    den = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / den
    tp = ts[i] + shift * (ts[1] - ts[0])
    lp = y1 - 0.25 * (y0 - y2) * shift
    # |Δx| peaks twice per period (both signs): fit a line to log peak vs time
    rate = np.polyfit(tp, lp, 1)[0]
    err = abs(rate - lam.real) / abs(lam.real)
    print(f"decay: Re λ1 = {lam.real:.5f} 1/s, fitted {rate:.5f} 1/s, rel. error {err:.2e}")
    assert err < 0.02
    sp = post.spectrum(r, settle=0.15)
    print(f"whirl: dominant {sp.dominant_frequency:.3f} rad/s vs Im λ1 = {lam.imag:.3f}")
    assert abs(sp.dominant_frequency) == pytest.approx(lam.imag, rel=0.02)


def test_against_scipy_dop853(system, stab):
    """diffrax and scipy DOP853 on the same (jitted) right-hand side agree to the tolerance."""
    from scipy.integrate import solve_ivp

    qs = stab.equilibrium.q
    c = _c(system)
    q0 = qs.at[system.index.disk(0)[3]].add(-0.005).at[system.index.journal(0)[0]].add(0.05 * c)
    t1 = 10 * 2 * np.pi / OMEGA
    ts = np.linspace(0.0, t1, 51)
    tol = 1e-11
    r = simulate(system, OMEGA, q0, t1, saveat=ts, solver=diffrax.Dopri8(), rtol=tol, atol=tol)
    f = jax.jit(lambda q: system.f(q, OMEGA))
    s = np.ones(system.n_states) * c
    s[system.index.velocities] = np.sqrt(system.g * c)
    ref = solve_ivp(
        lambda t, q: np.asarray(f(jnp.asarray(q))),
        (0.0, t1),
        np.asarray(q0),
        method="DOP853",
        t_eval=ts,
        rtol=tol,
        atol=tol * s,
        first_step=1e-6,
    )
    assert ref.success
    err = np.max(np.abs(np.asarray(r.qs) - ref.y.T) / s)
    print(
        f"diffrax vs scipy DOP853 (rtol 1e-11): max error {err:.2e} (scaled state), "
        f"diffrax {int(r.stats['num_rhs'])} RHS, scipy {ref.nfev}"
    )
    assert err < 1e-7


def test_rub_event(system, stab):
    """A hard downward kick of the disk drives the journal to ε_rub = 0.8: the event time matches
    the first crossing of the dense solution."""
    from scipy.optimize import brentq

    qs = stab.equilibrium.q
    q0 = qs.at[system.index.disk(0)[3]].add(-0.2)
    lim = 0.8
    r = simulate(system, OMEGA, q0, 0.1, rub_limit=lim)
    assert r.event == "rub" and int(r.status) == EVENT
    te = float(r.event_time)
    eps_e = float(jnp.max(rub_ratios(system, r.event_state)))
    assert eps_e == pytest.approx(lim, abs=1e-9)
    # reference: the same run without the event, dense, and a root of ε_rub − lim
    d = simulate(system, OMEGA, q0, 0.1, rub_limit=None, dense=True, rtol=1e-10)
    g = lambda t: float(jnp.max(rub_ratios(system, d.evaluate(t)))) - lim
    tt = np.linspace(0.0, 0.1, 2001)
    vals = (
        np.asarray(jax.vmap(lambda t: jnp.max(rub_ratios(system, d.evaluate(t))))(jnp.asarray(tt)))
        - lim
    )
    k = int(np.argmax(vals > 0))
    t_ref = brentq(g, tt[k - 1], tt[k], xtol=1e-14)
    print(
        f"rub: event at {te:.9f} s, dense crossing {t_ref:.9f} s, |Δt| = {abs(te - t_ref):.2e} s, "
        f"ε_rub(event) − limit = {eps_e - lim:.1e}"
    )
    assert abs(te - t_ref) < 1e-6
    v = np.asarray(r.valid)
    assert not v.all() and np.all(np.asarray(r.ts)[v] <= te)
    assert np.all(np.isfinite(np.asarray(r.qs)))


def test_steady_state_event(system, stab):
    qs = stab.equilibrium.q
    q0 = qs.at[system.index.journal(0)[0]].add(0.01 * _c(system))
    r = simulate(system, OMEGA, q0, 5.0, steady_state=1e-5)
    assert r.event == "steady_state" and float(r.event_time) < 5.0
    disp = system.index.displacements
    assert np.max(np.abs(np.asarray(r.event_state - qs)[disp])) < 5e-5 * _c(system)


def test_failure_is_reported(system, stab):
    q0 = stab.equilibrium.q.at[system.index.disk(0)[3]].add(-0.01)
    r = simulate(system, OMEGA, q0, 0.1, max_steps=20, throw=False)
    assert int(r.status) == MAX_STEPS and r.event is None
    assert np.all(np.isfinite(np.asarray(r.qs))) and float(r.t_final) < 0.1
    with pytest.raises(SimulationError, match=r"t = .* ε = "):
        simulate(system, OMEGA, q0, 0.1, max_steps=20)


def test_grad_wrt_viscosity_matches_fd(system, stab):
    q0 = stab.equilibrium.q.at[system.index.journal(0)[2]].add(-0.02 * _c(system))
    mu0 = float(system.bearing.viscosity)
    t1 = 0.02
    jx = int(system.index.journal(0)[0])

    def out(mu):
        b = eqx.tree_at(lambda b: b.viscosity, system.bearing, mu)
        s = eqx.tree_at(lambda s: s.bearings, system, (b, b))
        r = simulate(
            s,
            OMEGA,
            q0,
            t1,
            saveat=jnp.asarray([t1]),
            rub_limit=None,
            rtol=1e-11,
            solver=diffrax.Dopri8(),
        )
        return r.qs[-1, jx] / _c(system)

    g = float(jax.grad(out)(jnp.asarray(mu0)))
    h = 1e-4 * mu0
    fd = (float(out(jnp.asarray(mu0 + h))) - float(out(jnp.asarray(mu0 - h)))) / (2 * h)
    print(
        f"d x_j(t1)/dμ: autodiff {g:.8e}, central FD {fd:.8e}, "
        f"rel. diff {abs(g - fd) / abs(fd):.1e}"
    )
    assert g == pytest.approx(fd, rel=1e-5)


@pytest.mark.slow  # ~33 s on a 2-core host (the quick loop stays short)
def test_no_recompile_and_vmap(system, stab):
    qs = stab.equilibrium.q
    jx = system.index.journal(0)[0]
    c = _c(system)
    kw = dict(n_save=11, rub_limit=0.95)
    r1 = simulate(system, OMEGA, qs.at[jx].add(1e-3 * c), 0.02, **kw)
    traced = []  # the functions jit traces from here on (JAX's own monitoring events)

    def on_trace(event, duration, fun_name=None, **_):
        if event == "/jax/core/compile/jaxpr_trace_duration":
            traced.append(fun_name)

    jax.monitoring.register_event_duration_secs_listener(on_trace)
    try:
        other = eqx.tree_at(lambda s: s.shaft_stiffness, system, system.shaft_stiffness * 1.1)
        simulate(system, OMEGA * 1.01, qs.at[jx].add(2e-3 * c), 0.03, t0=0.001, **kw)
        simulate(other, OMEGA, qs, 0.02, rtol=1e-7, **kw)
    finally:
        jax.monitoring.unregister_event_duration_listener(on_trace)
    solves = [n for n in traced if n and "_solve" in n]
    assert not solves, f"new q0 / t1 / Ω / parameters / tolerances recompiled the solve: {traced}"
    # vmap over initial conditions …
    amps = jnp.asarray([1e-3, -2e-3, 3e-3]) * c
    q0s = jax.vmap(lambda a: qs.at[jx].add(a))(amps)
    rb = jax.vmap(lambda q0: simulate(system, OMEGA, q0, 0.02, throw=False, **kw))(q0s)
    assert rb.qs.shape == (3, 11, system.n_states)
    np.testing.assert_allclose(np.asarray(rb.qs[0]), np.asarray(r1.qs), rtol=0, atol=1e-9 * c)

    # … and over a parameter (viscosity)
    def run(mu):
        b = eqx.tree_at(lambda b: b.viscosity, system.bearing, mu)
        s = eqx.tree_at(lambda s: s.bearings, system, (b, b))
        return simulate(s, OMEGA, qs.at[jx].add(1e-3 * c), 0.02, throw=False, **kw).qs[-1]

    mus = system.bearing.viscosity * jnp.asarray([0.95, 1.0, 1.05])
    batched = jax.vmap(run)(mus)
    np.testing.assert_allclose(np.asarray(batched[1]), np.asarray(r1.qs[-1]), rtol=0, atol=1e-9 * c)
    np.testing.assert_allclose(
        np.asarray(batched[2]), np.asarray(run(mus[2])), rtol=0, atol=1e-9 * c
    )


def test_bad_input(system, stab):
    qs = stab.equilibrium.q
    with pytest.raises(ValueError, match="t1"):
        simulate(system, OMEGA, qs, 0.0)
    with pytest.raises(ValueError, match="t1"):
        simulate(system, OMEGA, qs, 0.5, t0=1.0)
    with pytest.raises(ValueError, match="q0 has shape"):
        simulate(system, OMEGA, qs[:5], 0.1)
    with pytest.raises(ValueError, match="q0 .*clearance"):
        simulate(system, OMEGA, qs.at[system.index.journal(0)[2]].set(-1.1 * _c(system)), 0.1)
    with pytest.raises(ValueError, match="q0 .*rub_limit"):
        j = system.index.journal(0)
        simulate(system, OMEGA, qs.at[j[0]].set(0.0).at[j[2]].set(-0.97 * _c(system)), 0.1)
    with pytest.raises(ValueError, match="rub_limit"):
        simulate(system, OMEGA, qs, 0.1, rub_limit=1.5)
    with pytest.raises(ValueError, match="saveat"):
        simulate(system, OMEGA, qs, 0.1, saveat=[0.0, 0.2])
    with pytest.raises(ValueError, match="steady_state"):
        simulate(system, LinearRamp(500.0, 10.0), qs, 0.1, steady_state=True)


def test_plots_and_orbits(system, stab, tmp_path):
    from rotorjax.plot import _transient as tp

    qs = stab.equilibrium.q
    q0 = qs.at[system.index.disk(0)[3]].add(-0.1)
    r = simulate(system, OMEGA, q0, 0.15, n_save=2001)
    o = post.orbits(r)
    assert o.journal.shape == (2, 2001, 2) and o.disk.shape == (1, 2001, 2)
    ts, eps = post.eccentricity_history(r)
    np.testing.assert_allclose(eps[0], np.asarray(system.eccentricity_ratios(q0)), rtol=1e-12)
    for name, fig in (
        ("orbit", tp.orbit(r)),
        ("eps", tp.eccentricity(r)),
        ("spectrum", tp.spectrum(r, settle=0.0)),
    ):
        fig.savefig(tmp_path / f"{name}.png", dpi=60)
        assert (tmp_path / f"{name}.png").stat().st_size > 1000


def test_orbit_plot_shell_is_the_lemon_bore_geometry():
    """The shell drawn around an orbit (ε_rub = 1) is the lemon bore's: with c_p = 2 c_b (preload
    0.5) each lobe's centre sits c_b towards the other lobe, so the shell's radius along a ray at
    θ is r = −|sin θ| + √(sin²θ + 3) [c_b] (1 under the pads' middles, √3 at the split line). A
    rub-limit contour has the film it stands for, c_b (1 − level), at every point."""
    import rotorjax as rj
    from rotorjax.plot._transient import _limit_contour

    b = rj.bearing.LemonBoreBearing(
        radius=0.1, length=0.1, clearance=150e-6, viscosity=0.02, grid=(8, 32)
    )
    th = np.linspace(0.0, 2 * np.pi, 73)
    x, y = _limit_contour(b, 1.0, n=73)
    s = np.abs(np.sin(th))
    np.testing.assert_allclose(np.hypot(x, y), -s + np.sqrt(s**2 + 3.0), rtol=1e-12)
    x, y = _limit_contour(b, 0.8, n=73)
    films = jax.vmap(b.min_film)(jnp.asarray(x) * 150e-6, jnp.asarray(y) * 150e-6)
    np.testing.assert_allclose(np.asarray(films) / 150e-6, 0.2, atol=1e-12)


@pytest.mark.slow
def test_run_up_departs_after_threshold(system, tmp_path):
    """A run-up through Ω_th ≈ 675 rad/s leaves q*(Ω) above Ω_th (the whirl needs time to grow)."""
    from rotorjax.plot import _transient as tp

    ramp = LinearRamp(620.0, 200.0)
    eq = equilibrium(system, 620.0)
    q0 = eq.q.at[system.index.journal(0)[0]].add(1e-2 * _c(system))
    r = simulate(system, ramp, q0, 1.6, n_save=6001, rub_limit=0.9, throw=False)
    assert bool(r.succeeded)
    dep = post.departure_speed(r, threshold=0.05, n_branch=24)
    print(f"run-up: departure at Ω = {dep.omega} rad/s (t = {dep.time} s), event {r.event}")
    assert dep.departed and 675.0 < dep.omega < 940.0
    fig = tp.waterfall(r, n_windows=30)
    fig.savefig(tmp_path / "waterfall.png", dpi=60)
    assert jacobian is not None


def _short_jeffcott(journal_mass, shaft_stiffness):
    from rotorjax.bearing import ShortBearing
    from rotorjax.presets import jeffcott

    b = ShortBearing(radius=0.05, length=0.05, clearance=100e-6, viscosity=0.02)
    return jeffcott(
        disk_mass=100.0, journal_mass=journal_mass, shaft_stiffness=shaft_stiffness, bearing=b
    )


@pytest.mark.slow  # ~76 s on a 2-core host (the quick loop stays short)
def test_auto_solver_by_the_spectrum(system, stab):
    """`solver="auto"`: Kvaerno5 on the light-journal rotor (|λ|max/ω_w ≈ 820 at 300 rad/s),
    Tsit5 on the lemon-bore rotor (≈ 10) and on 100 kg journals (≈ 13); a given solver is kept,
    and a traced start (vmap) takes Tsit5."""
    from rotorjax.analysis._simulate import STIFF_RATIO, _spectrum_ratio

    stiff = _short_jeffcott(2.0, 5e7)
    soft = _short_jeffcott(100.0, 1.3e8)
    for model, omega, expect in [(stiff, 300.0, "Kvaerno5"), (soft, 300.0, "Tsit5")]:
        q = equilibrium(model, omega).q
        ratio = _spectrum_ratio(model, jnp.asarray(omega), q, jnp.asarray(0.0))[0]
        assert (ratio > STIFF_RATIO) == (expect == "Kvaerno5"), ratio
        r = simulate(model, omega, q, 0.01, n_save=3)
        assert r.solver == expect and int(r.status) == COMPLETED
    q = stab.equilibrium.q
    assert simulate(system, OMEGA, q, 0.002, n_save=3).solver == "Tsit5"
    assert simulate(system, OMEGA, q, 0.002, n_save=3, solver=diffrax.Dopri5()).solver == "Dopri5"
    rb = jax.vmap(lambda a: simulate(system, OMEGA, q * a, 0.002, n_save=3, throw=False))(
        jnp.asarray([1.0, 1.0001])
    )
    assert rb.solver == "Tsit5"
    with pytest.raises(ValueError, match="solver = 'rk4' is invalid"):
        simulate(system, OMEGA, q, 0.002, solver="rk4")


@pytest.mark.slow
def test_light_journals_run_to_the_end():
    """The light-journal rotor over 7.2 s (~180 whirl periods), a run that a fixed 200 000-step
    budget with Tsit5 cannot finish (it needs ~290 000 steps): the default (auto solver, scaled budget) reaches t1,
    and so does Tsit5 with the scaled budget; both end on the same orbit."""
    model = _short_jeffcott(2.0, 5e7)
    q0 = equilibrium(model, 300.0).q
    q0 = q0.at[model.index.disk(0)[0]].add(10e-6)
    auto = simulate(model, 300.0, q0, 7.2, n_save=5)
    assert auto.solver == "Kvaerno5" and int(auto.status) == COMPLETED
    explicit = simulate(model, 300.0, q0, 7.2, n_save=5, solver=diffrax.Tsit5())
    assert int(explicit.status) == COMPLETED and int(explicit.stats["num_steps"]) > 200_000
    np.testing.assert_allclose(
        np.asarray(auto.qs[-1]), np.asarray(explicit.qs[-1]), rtol=0, atol=1e-3 * 100e-6
    )
