"""Periodic orbits, Floquet multipliers, continuation of cycles and the stability envelope
(rotorjax.analysis.periodic_orbit, continue_cycles, stability_envelope; rotorjax.plot.bifurcation).

References:
- the Hopf normal form with a quintic term, ż = (μ + iω)z + z|z|² − z|z|⁴ (as x = Re z, y = Im z):
  circles r with μ = r⁴ − r², period 2π/ω, non-trivial multiplier exp(2r²(1 − 2r²)·2π/ω), a fold
  of cycles at μ = −1/4, r = 1/√2; the small cycle (r² < 1/2) unstable, the large one stable;
- the Jeffcott rotor (K̄ = 1, Γ = 0.3) on short (Ocvirk) bearings, subcritical (Ω_th ≈ 425 rad/s,
  a fold of cycles at ≈ 0.884 Ω_th):
  the normal-form amplitude (Eqs. 38–42) as Ω → Ω_th, and diffrax transients (brute force) started
  inside and outside the computed envelope.
Compiled solves are shared through module-scoped fixtures. The branches here are continued by
shooting (`method="shooting"`); tests/test_harmonic_balance.py covers the default, harmonic balance.
"""

from __future__ import annotations

import diffrax
import jax.numpy as jnp
import numpy as np
import pytest
from _transients import assert_unstable_cycle_separates

from rotorjax import plot
from rotorjax.analysis import (
    PeriodicOrbitError,
    VectorField,
    continue_cycles,
    equilibrium,
    hopf,
    periodic_orbit,
    stability_envelope,
)
from rotorjax.analysis.periodic._orbit import COLLAPSED, CONVERGED, FLOW_FAILED, NOT_CONVERGED
from rotorjax.bearing import ShortBearing
from rotorjax.presets import jeffcott_from_groups

W = 1.0  # the normal form's rotation rate


def quintic(x, mu):
    r2 = x[0] ** 2 + x[1] ** 2
    g = mu + r2 - r2**2
    return jnp.stack([g * x[0] - W * x[1], W * x[0] + g * x[1]])


def _radius(mu, branch):
    return np.sqrt((1 + branch * np.sqrt(1 + 4 * mu)) / 2)


FIELD = VectorField(quintic, 2)


@pytest.fixture(scope="module")
def small_cycle():
    mu = -0.02
    r = _radius(mu, -1)
    return periodic_orbit(FIELD, mu, (jnp.array([1.1 * r, 0.0]), 2 * np.pi * 1.05))


@pytest.fixture(scope="module")
def quintic_branch(small_cycle):
    return continue_cycles(
        FIELD, small_cycle, (-0.5, 0.3), direction=-1, max_points=40, method="shooting"
    )


@pytest.fixture(scope="module")
def short_hopf():
    s = jeffcott_from_groups(gamma=0.3, stiffness_bar=1.0, bearing_type=ShortBearing, grid=None)
    return hopf(s, (20.0, 20000.0), n_scan=40)


@pytest.fixture(scope="module")
def short_branch(short_hopf):
    w = float(short_hopf.omega_th)
    return continue_cycles(
        short_hopf.system, short_hopf, (0.5 * w, 1.5 * w), max_points=12, method="shooting"
    )


# --------------------------------------------------------------------------------------------------
# the textbook case


def test_quintic_orbit_and_multipliers(small_cycle):
    """One orbit: radius, period and the non-trivial multiplier against the closed form; the
    trivial multiplier is 1 to 1e-8."""
    mu = -0.02
    r = _radius(mu, -1)
    o = small_cycle
    assert o.converged and o.status == CONVERGED
    assert abs(o.amplitude / r - 1) < 1e-7  # flow rtol 1e-10; the sampled extreme to O(h⁴)
    assert abs(o.period * W / (2 * np.pi) - 1) < 1e-9
    assert o.trivial_error < 1e-8
    expected = np.exp(2 * r**2 * (1 - 2 * r**2) * 2 * np.pi / W)
    np.testing.assert_allclose(np.real(o.nontrivial_multipliers), [expected], rtol=1e-6)
    assert not o.stable  # the small cycle of a subcritical Hopf point


@pytest.mark.slow
def test_multiple_shooting_agrees(small_cycle):
    o3 = periodic_orbit(FIELD, -0.02, small_cycle, n_segments=3)
    assert o3.stats["n_segments"] == 3
    assert abs(o3.period - small_cycle.period) < 1e-9
    assert abs(o3.amplitude - small_cycle.amplitude) < 1e-8
    np.testing.assert_allclose(
        np.sort(np.abs(o3.multipliers)), np.sort(np.abs(small_cycle.multipliers)), rtol=1e-6
    )


def test_quintic_branch_and_fold_match_closed_form(quintic_branch):
    b = quintic_branch
    r = b.amplitude
    # every cycle lies on μ = r⁴ − r² with T = 2π/ω
    assert np.max(np.abs(b.omega - (r**4 - r**2))) < 1e-7
    assert np.max(np.abs(b.period * W / (2 * np.pi) - 1)) < 1e-8
    # the branch turned: from the small cycle, through the fold, onto the large one
    assert r.min() < 0.2 and r.max() > 0.9
    folds = b.folds
    assert len(folds) == 1, b.events
    # Ω_fold from a cubic fit of Ω(s) refined by new points: its error is far below the tolerance;
    # the fold's amplitude is flat to first order in Ω (Ω − Ω_f ∝ (r − r_f)²), so it is looser
    assert abs(b.omega_fold - (-0.25)) < 1e-5
    assert abs(folds[0].amplitude - 1 / np.sqrt(2)) < 2e-3
    # Floquet verdicts: unstable below r² = 1/2, stable above (points near the fold excluded)
    away = np.abs(r**2 - 0.5) > 0.02
    np.testing.assert_array_equal(b.stable[away], (r**2 > 0.5)[away])
    trivial = [o.trivial_error for o in b.orbits]
    assert max(trivial) < 1e-8
    assert "omega_range" in b.stop_reason


def test_orbit_centre_scaled_start_and_nearest_point(small_cycle, quintic_branch):
    """The quintic normal form's cycles are circles about the origin: an orbit's centre is the
    origin (to the flow's rtol 1e-10), so a scaled start is `factor` × the state, on the ray
    through it. A branch's nearest point among its stable ones is the stable point closest in
    speed."""
    o = small_cycle
    np.testing.assert_allclose(o.centre, 0.0, atol=1e-8)
    for f in (0.0, 0.9, 1.0, 1.1):
        np.testing.assert_allclose(o.scaled_state(f), f * np.asarray(o.state), atol=1e-8)
    with pytest.raises(ValueError, match="factor = nan is invalid: must be a finite number"):
        o.scaled_state(np.nan)
    b = quintic_branch
    stable = np.flatnonzero(b.stable)
    assert 0 < stable.size < len(b)
    for target in (-0.25, -0.1, 0.2):
        k = b.nearest(target, stable)
        assert b.stable[k]
        assert abs(b.omega[k] - target) == np.min(np.abs(b.omega[stable] - target))
        assert abs(b.omega[b.nearest(target)] - target) == np.min(np.abs(b.omega - target))
    with pytest.raises(ValueError, match="among is empty"):
        b.nearest(0.0, [])
    with pytest.raises(ValueError, match=rf"indices must lie in \[0, {len(b)}\)"):
        b.nearest(0.0, [len(b)])
    with pytest.raises(ValueError, match="omega = inf is invalid"):
        b.nearest(np.inf)


def _distance_to_circle(r, mu, x0, t1):
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(lambda t, x, a: quintic(x, mu)),
        diffrax.Tsit5(),
        0.0,
        t1,
        None,
        x0,
        saveat=diffrax.SaveAt(ts=jnp.linspace(0, t1, 200)),
        stepsize_controller=diffrax.PIDController(rtol=1e-9, atol=1e-11),
        max_steps=100_000,
    )
    return np.abs(np.hypot(sol.ys[:, 0], sol.ys[:, 1]) - r)


@pytest.mark.parametrize("branch", [-1, 1])
def test_verdicts_agree_with_long_transients(branch):
    """Start 1% off each orbit and integrate 10 periods: the distance to the cycle shrinks for the
    orbit the multipliers call stable and grows for the unstable one."""
    mu = -0.15
    r = _radius(mu, branch)
    o = periodic_orbit(FIELD, mu, (jnp.array([r * 1.05, 0.0]), 2 * np.pi))
    d = _distance_to_circle(r, mu, jnp.array([0.0, 1.01 * r]), 10 * o.period)
    grew = d[-1] > 3 * d[0]
    shrank = d[-1] < d[0] / 3
    assert o.stable == (branch == 1)
    assert shrank if o.stable else grew, (d[0], d[-1])


# --------------------------------------------------------------------------------------------------
# bad input


def test_guess_far_from_any_orbit_is_reported():
    """Below the fold (μ < −1/4) the quintic has no cycle: the solve ends with a reason."""
    o = periodic_orbit(FIELD, -0.6, (jnp.array([0.8, 0.0]), 2 * np.pi), throw=False, max_newton=15)
    assert o.status in (COLLAPSED, NOT_CONVERGED, FLOW_FAILED) and not o.converged
    assert "orbit" in o.message or "equilibrium" in o.message
    with pytest.raises(PeriodicOrbitError, match="omega = -0.6"):
        periodic_orbit(FIELD, -0.6, (jnp.array([0.8, 0.0]), 2 * np.pi))


def test_bad_arguments_are_clear(short_hopf, small_cycle):
    s = short_hopf.system
    w = float(short_hopf.omega_th)
    q_out = np.zeros(s.n_states)
    q_out[s.index.journal(0)[0]] = 2.0 * float(s.bearing.clearance)
    with pytest.raises(ValueError, match="clearance"):
        periodic_orbit(s, 0.98 * w, (q_out, 0.05))
    with pytest.raises(ValueError, match="period"):
        periodic_orbit(FIELD, -0.1, (jnp.array([0.3, 0.0]), -1.0))
    with pytest.raises(ValueError, match="n_segments"):
        periodic_orbit(FIELD, -0.1, (jnp.array([0.3, 0.0]), 6.0), n_segments=0)
    # speed ranges without a branch: the Hopf point outside it, or only the side without cycles
    with pytest.raises(ValueError, match="does not contain the Hopf point"):
        continue_cycles(s, short_hopf, (0.5 * w, 0.9 * w))
    with pytest.raises(ValueError, match="range ends before the first cycle"):
        continue_cycles(s, short_hopf, (0.99999 * w, 1.5 * w))
    with pytest.raises(ValueError, match="direction"):
        continue_cycles(FIELD, small_cycle, (-0.5, 0.3))


# --------------------------------------------------------------------------------------------------
# the Jeffcott rotor


def test_branch_matches_hopf_prediction_near_threshold(short_hopf, short_branch):
    """amplitude / normal-form amplitude → 1 as Ω → Ω_th, linearly in δ = 1 − Ω/Ω_th (the
    prediction is first order in ε ∝ √δ; the next term is O(ε²) relative)."""
    h, b = short_hopf, short_branch
    w = float(h.omega_th)
    near = b.omega < w * (1 - 1e-4)
    k = np.nonzero(near)[0][:3]
    delta = 1 - b.omega[k] / w
    ratio = b.amplitude[k] / np.array([float(h.journal_amplitude(o)) for o in b.omega[k]])
    print(f"\nδ = {delta}, amplitude ratio = {ratio}")
    assert np.all(np.diff(np.abs(ratio - 1)) > 0)  # closer to 1 nearer Ω_th
    slope, intercept = np.polyfit(delta, ratio, 1)
    assert abs(intercept - 1) < 1e-3
    assert abs(ratio[0] - 1) < 5e-3
    # the period too: T·ω0/2π → 1
    assert abs(b.period[k[0]] * float(h.omega0) / (2 * np.pi) - 1) < 1e-3
    for o in b.orbits:
        assert o.trivial_error < 1e-8
    # subcritical: unstable cycles below Ω_th up to a fold, stable beyond it
    assert not b.stable[0] and b.omega_fold is not None and b.omega_fold < w
    assert b.stable[-1]
    assert all(e.kind != "branch_point" for e in b.events)


@pytest.mark.slow
def test_envelope_against_transients(short_hopf, short_branch):
    """Transients from 0.9× and 1.1× the envelope's orbit (about the equilibrium) at Ω = 0.95·Ω_th
    decay and grow."""
    h, b = short_hopf, short_branch
    env = stability_envelope(b)
    w = float(h.omega_th)
    assert env.exists and env.omega_fold is not None
    print(f"\nΩ_fold/Ω_th = {env.omega_fold / w:.4f}, {env.message}")
    # this design folds at ≈ 0.884 Ω_th, so the unstable cycle exists at 0.95 Ω_th
    assert env.omega_fold < 0.95 * w
    omega = 0.95 * w
    k = int(np.argmin(np.abs(b.omega - omega) + 1e9 * b.stable))
    o = periodic_orbit(h.system, omega, b.orbits[k])
    assert not o.stable
    np.testing.assert_allclose(o.amplitude, env.amplitude_at(omega), rtol=0.05)
    q_eq = equilibrium(h.system, omega).q
    assert_unstable_cycle_separates(h.system, omega, o, q_eq)


def test_bifurcation_plot(quintic_branch, short_branch, tmp_path):
    import matplotlib.figure

    fig = plot.bifurcation(quintic_branch, speed_unit="rad/s")
    assert isinstance(fig, matplotlib.figure.Figure)
    env = stability_envelope(short_branch)
    fig = plot.bifurcation(short_branch, envelope=env, title="Jeffcott, short bearings")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "stable cycles" in labels and "unstable cycles" in labels
    assert any("Hopf" in t for t in labels) and "normal form (Eq. 38)" in labels
    fig.savefig(tmp_path / "b.png")
    with pytest.raises(ValueError, match="speed_unit"):
        plot.bifurcation(short_branch, speed_unit="Hz")
