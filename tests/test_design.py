"""Bearing design (rotorjax.design): gradients against finite differences, optimum against a grid,
constraints, infeasibility, jit and vmap.

Model: the Jeffcott rotor of `jeffcott_from_groups` (K̄ = 5, Γ = 0.1, M = 2 t, R = 0.1 m,
c_b = 150 µm, L/D = 0.5) on lemon-bore bearings (preload 0.5, grid 8×32) and flexible pedestals
(M_P = 0.2 M, K_P = 2 K_S, ζ = 0.05): supercritical, Ω_th ≈ 2203 rad/s. One structure for every
test, so each solve compiles once per module.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rotorjax import design
from rotorjax.presets import jeffcott_from_groups

GRID = (8, 32)
OMEGA_RANGE = (20.0, 20000.0)
N_SCAN = 24
PEDESTAL = dict(mass_x=0.2, mass_y=0.2, stiffness_x=2.0, stiffness_y=2.0, zeta_x=0.05, zeta_y=0.05)
PARAMS = (
    design.viscosity(),
    design.clearance(),
    design.preload(),
    design.slenderness(),
    design.pedestal_stiffness(),
)


@pytest.fixture(scope="module")
def system():
    return jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=GRID, pedestal_ratios=PEDESTAL)


@pytest.fixture(scope="module")
def omega_th(system):
    return float(design.threshold(system, OMEGA_RANGE, n_scan=N_SCAN))


@pytest.fixture(scope="module")
def conditions(omega_th):
    return design.Conditions(OMEGA_RANGE, 0.8 * omega_th, n_scan=N_SCAN)


def _theta0(system):
    return jnp.asarray([float(p.get(system)) for p in PARAMS])


def _check_gradients(system, conditions, quantities):
    """The Jacobian of `quantities` w.r.t. the 5 parameters (reverse mode, one compiled program
    for every quantity) against central differences of the full forward solve, relative step
    1e-5."""
    fn = design.as_function(system, PARAMS, quantities, conditions)
    theta = _theta0(system)
    ad = np.asarray(jax.jacrev(fn)(theta))
    for i, p in enumerate(PARAMS):
        h = 1e-5 * float(theta[i])
        e = jnp.zeros(len(PARAMS)).at[i].set(h)
        fd = (np.asarray(fn(theta + e)) - np.asarray(fn(theta - e))) / (2 * h)
        for k, q in enumerate(quantities):
            print(
                f"\nd {q}/d {p.name}: grad {ad[k, i]:.10e}, FD {fd[k]:.10e}, "
                f"rel {abs(ad[k, i] / fd[k] - 1):.2e}"
            )
            np.testing.assert_allclose(ad[k, i], fd[k], rtol=1e-5, err_msg=f"{q} / {p.name}")


@pytest.mark.slow
def test_threshold_and_normalised_l1_gradients_match_central_difference(system, conditions):
    """dΩ_th/dθ (implicit) and dℓ̂/dθ (through Ω_th, the eigenpair, c1 and ρ), both from one
    reverse-mode program. Slow: reverse mode through the third derivatives of the Reynolds solve
    takes 1–2 min to compile on a 2-core machine."""
    _check_gradients(system, conditions, ["threshold", "l1"])


@pytest.mark.slow  # ~38 s on a 2-core host (the quick loop stays short)
def test_normalised_l1_is_invariant_and_signed(system, conditions):
    """ℓ̂ = Re c1 c_b²/(2ρ²ω0) does not change when the eigenvector is rescaled (κ = 3e-5·e^{0.7i}),
    and has the sign of Re c1 (this model is supercritical)."""
    from rotorjax.analysis import hopf
    from rotorjax.design._quantities import _normalised_l1_of

    h = hopf(system, OMEGA_RANGE, n_scan=N_SCAN)
    l1 = float(_normalised_l1_of(h, 0))
    kappa = 3e-5 * np.exp(0.7j)
    co = h.coefficients.rescale(kappa)
    h2 = eqx.tree_at(lambda r: (r.coefficients, r.c1), h, (co, co.c1))
    assert bool(h.supercritical) and l1 < 0
    np.testing.assert_allclose(float(_normalised_l1_of(h2, 0)), l1, rtol=1e-10)
    assert abs(float(jnp.real(co.c1)) / float(jnp.real(h.c1)) - abs(kappa) ** 2) < 1e-9


# --------------------------------------------------------------------------------------------------
# Optimisation: a 1-parameter problem with a brute-force answer


@pytest.mark.slow  # ~26 s on a 2-core host (the quick loop stays short)
def test_scan_survives_a_speed_without_equilibrium(system):
    """At preload 0.8 and L/D 0.7 this journal has no equilibrium inside the clearance at the
    lowest scan speed (20 rad/s). The scan restarts from a fresh guess at the next speed instead of
    carrying the failed iterate: before, every later speed failed too and the design was reported
    "stable throughout" (Ω_th = NaN), which hid the optimum from a grid search. Where no crossing
    exists and some speeds have no equilibrium, the status says so."""
    from rotorjax.analysis import threshold_speed
    from rotorjax.analysis._threshold import FOUND, NO_EQUILIBRIUM

    s = design.slenderness().set(design.preload().set(system, 0.8), 0.7)
    th = threshold_speed(s, OMEGA_RANGE, n_scan=N_SCAN, throw=False)
    g = np.asarray(th.scan_growth)
    assert not np.isfinite(g[0]) and np.all(np.isfinite(g[2:])), g
    assert int(th.status) == FOUND, th.message
    assert 5000.0 < float(th.omega_th) < 20000.0
    low = threshold_speed(s, (20.0, 500.0), n_scan=N_SCAN, throw=False)
    assert int(low.status) == NO_EQUILIBRIUM, low.message
    with pytest.raises(
        ValueError, match=r"could not be found at some scan speeds.*no equilibrium at Ω = 20,"
    ):
        threshold_speed(s, (20.0, 500.0), n_scan=N_SCAN)


@pytest.fixture(scope="module")
def preload_grid(system, conditions):
    """Ω_th and h_min(0.8 Ω_th0) on a dense preload grid (spacing 0.0125)."""
    ms = np.linspace(0.2, 0.8, 49)
    fn = design.as_function(system, [design.preload()], ["threshold", "min_film"], conditions)
    vals = np.array([np.asarray(fn(jnp.asarray([m]))) for m in ms])
    return ms, vals


@pytest.mark.slow  # ~110 s on a 2-core host (the quick loop stays short)
def test_constrained_optimum_matches_dense_grid(system, conditions, preload_grid):
    """Maximise Ω_th over the preload subject to h_min ≥ a limit that binds inside the range: the
    optimiser's value equals the grid's best feasible value to within one grid spacing, and the
    constraint holds at the optimum."""
    ms, vals = preload_grid
    print(
        "\npreload grid: Ω_th",
        np.round(vals[:, 0], 1),
        "\nh_min [µm]",
        np.round(vals[:, 1] * 1e6, 2),
    )
    i_best = int(np.nanargmax(vals[:, 0]))  # NaN: no Hopf point found in the range
    # a limit between the h_min of the unconstrained best and the largest h_min on the grid
    h_lim = 0.5 * (vals[i_best, 1] + vals[:, 1].max())
    assert vals[i_best, 1] < h_lim, "the constraint must bind"
    feas = (vals[:, 1] >= h_lim) & np.isfinite(vals[:, 0])
    best = np.argmax(np.where(feas, vals[:, 0], -np.inf))
    r = design.optimise(
        system,
        [design.preload()],
        "threshold",
        [design.Constraint("min_film", lower=h_lim)],
        [(0.2, 0.8)],
        omega_range=conditions.omega_range,
        omega_operating=conditions.omega_operating,
        n_scan=N_SCAN,
    )
    m_opt = r.design["preload"]
    print(
        f"\noptimum preload {m_opt:.5f} (grid {ms[best]:.4f}), Ω_th {r.objective:.3f} "
        f"(grid {vals[best, 0]:.3f}), {r.n_evaluations} evaluations, h_lim {h_lim * 1e6:.3f} µm"
    )
    assert r.feasible and r.status in ("converged", "max_steps")
    assert r.constraints_satisfied
    assert r.constraints[0]["value"] >= h_lim * (1 - 1e-4)
    spacing = ms[1] - ms[0]
    assert abs(m_opt - ms[best]) <= spacing
    # at least as good as the grid's best feasible point, up to the feasibility tolerance
    slope = np.nanmax(np.abs(np.diff(vals[:, 0]))) / spacing
    assert r.objective >= vals[best, 0] - slope * 1e-3
    assert len(r.history["objective"]) >= 2


@pytest.mark.slow  # ~44 s on a 2-core host (the quick loop stays short)
def test_infeasible_problem_is_reported_not_returned(system, conditions, preload_grid):
    """h_min ≥ 1.1 × the largest h_min over the whole preload range cannot be met."""
    ms, vals = preload_grid
    h_lim = 1.1 * vals[:, 1].max()
    kw = dict(
        omega_range=conditions.omega_range,
        omega_operating=conditions.omega_operating,
        n_scan=N_SCAN,
    )
    args = (
        system,
        [design.preload()],
        "threshold",
        [design.Constraint("min_film", lower=h_lim)],
        [(0.2, 0.8)],
    )
    r = design.optimise(*args, throw=False, **kw)
    assert not r.feasible and r.status == "infeasible"
    assert r.design is None and r.system is None
    assert not r.constraints[0]["satisfied"] and r.constraints[0]["value"] < h_lim
    with pytest.raises(design.InfeasibleDesignError, match="min_film"):
        design.optimise(*args, **kw)


def test_start_that_cannot_be_evaluated_is_reported_with_its_cause(system):
    """A failed solve at the starting design is reported, never a silent NaN. At preload 0.8 and
    L/D 0.7 there is no equilibrium inside the clearance at 20 rad/s (see the scan test), so the
    constrained h_min cannot be evaluated at the start: the result says so, names the failed solve
    and the starting design, and the optimiser takes no step from a merit of +∞. Before, the first
    gradient evaluation stopped with lineax's opaque "A linear solver returned non-finite output"
    (the implicit adjoint of the failed equilibrium)."""
    s = design.slenderness().set(design.preload().set(system, 0.8), 0.7)
    args = (s, [design.preload()], "threshold", [design.Constraint("min_film", lower=1e-6)])
    kw = dict(bounds=[(0.2, 0.85)], omega_range=OMEGA_RANGE, omega_operating=20.0, n_scan=N_SCAN)
    r = design.optimise(*args, throw=False, **kw)
    print("\n" + r.message)
    assert r.status == "infeasible" and not r.feasible and r.design is None
    for part in ("min_film", "equilibrium at omega_operating = 20 rad/s", "bearing shell"):
        assert part in r.message
    assert "preload = 0.8" in r.message and "did not start" in r.message
    assert r.n_evaluations == 0 and np.isnan(r.constraints[0]["start"])
    assert np.isfinite(r.objective_start)  # Ω_th itself was found
    with pytest.raises(design.InfeasibleDesignError, match=r"min_film.*bearing shell"):
        design.optimise(*args, **kw)


def test_start_without_finite_objective_names_the_failed_solve(system):
    """No Hopf crossing in (20, 500) rad/s: the objective Ω_th fails at the start. The error names
    the quantity, the threshold search's own status message and the starting design."""
    with pytest.raises(ValueError) as e:
        design.optimise(
            system,
            [design.preload()],
            "threshold",
            [design.Constraint("min_film", lower=1e-6)],
            [(0.2, 0.8)],
            omega_range=(20.0, 500.0),
            omega_operating=400.0,
            n_scan=N_SCAN,
        )
    msg = str(e.value)
    print("\n" + msg)
    assert "objective threshold" in msg and "preload = 0.5" in msg
    assert "threshold_speed: no Hopf crossing in the speed range" in msg
    assert "\n" not in msg  # the CLI shows the first line only


def test_constraint_scales_are_never_zero_or_nan(system, conditions):
    """A bound of 0 (e.g. `supercritical()`, ℓ̂ ≤ 0) used to take its scale from the starting
    value: NaN when that solve failed (every later violation NaN, i.e. +∞: never feasible) and
    1e-12 when the start was 0 (a violation of 1e12 per unit). The natural unit takes over."""
    from rotorjax.design._optimise import _scales
    from rotorjax.design._quantities import natural_unit

    c_b = float(system.bearings[0].clearance)
    assert natural_unit("min_film", system, conditions) == c_b
    assert natural_unit("threshold", system, conditions) == float(conditions.omega_operating)
    assert natural_unit("l1", system, conditions) == 1.0
    got = _scales(
        [0.0, 0.0, 0.0, 0.0, 20e-6, 1e-12, -0.5],
        [np.nan, 0.0, 1e-15, -0.05, np.nan, 30e-6, np.inf],
        [1.0, c_b, 1.0, 1.0, c_b, c_b, 1.0],
    )
    np.testing.assert_array_equal(got, [1.0, c_b, 1.0, 0.05, 20e-6, 30e-6, 0.5])


@pytest.mark.slow  # ~52 s on a 2-core host (the quick loop stays short)
def test_threshold_options_reach_the_threshold_solve(system, conditions, omega_th):
    """`Conditions.max_whirl_ratio` reaches `threshold_speed` (it went to the log decrement only,
    so evaluate's Ω_th disagreed with threshold_speed's for the same conditions). Below the whirl
    ratio at Ω_th (≈ 0.1) the critical mode leaves the scanned band and no Hopf point is found."""
    from rotorjax.analysis import threshold_speed

    mwr = 0.05
    c = design.Conditions(
        OMEGA_RANGE, conditions.omega_operating, n_scan=N_SCAN, max_whirl_ratio=mwr
    )
    th = threshold_speed(system, OMEGA_RANGE, n_scan=N_SCAN, max_whirl_ratio=mwr, throw=False)
    assert not bool(th.found) and np.isfinite(omega_th)
    vals = np.asarray(design.evaluate(system, ["threshold", "margin"], c))
    assert np.all(np.isnan(vals)), vals
    t = design.threshold(system, OMEGA_RANGE, n_scan=N_SCAN, max_whirl_ratio=mwr, throw=False)
    assert np.isnan(float(t))
    with pytest.raises(ValueError, match="max_whirl_ratio = 0"):
        design.Conditions(OMEGA_RANGE, 1000.0, max_whirl_ratio=0.0)


@pytest.mark.slow  # ~42 s on a 2-core host (the quick loop stays short)
def test_log_decrement_band_is_the_threshold_scans(system, conditions):
    """The log decrement's mode band is `_threshold._growth`'s (oscillatory, whirling below
    max_whirl_ratio·Ω): the largest Re λ in it equals `_growth`'s, including an empty band
    (0.1: the oil-whirl mode at 0.8 Ω_th whirls at ≈ 0.116 Ω)."""
    from rotorjax.analysis import equilibrium
    from rotorjax.analysis._stability import jacobian
    from rotorjax.analysis._threshold import _growth
    from rotorjax.design._quantities import _whirl_band

    om = conditions.omega_operating
    jac = jacobian(system, equilibrium(system, om).q, om)
    lam = jnp.linalg.eigvals(jac)
    for mwr in (0.1, 0.15, 1.036, 2.0):
        band = _whirl_band(lam, om, mwr)
        mine = float(jnp.max(jnp.where(band, lam.real, -jnp.inf)))
        # eig and eigvals may differ in the last bits of the same eigenvalue
        np.testing.assert_allclose(mine, float(_growth(jac, om, mwr)[0]), rtol=1e-12, err_msg=mwr)
    c = design.Conditions(OMEGA_RANGE, om, n_scan=N_SCAN, max_whirl_ratio=0.1)
    assert float(design.evaluate(system, ["log_decrement"], c)[0]) == np.inf


# --------------------------------------------------------------------------------------------------
# Composition and input errors


@pytest.mark.slow  # ~50 s on a 2-core host (the quick loop stays short)
def test_jit_of_objective_and_vmap_of_gradient(system, conditions):
    fn = design.as_function(
        system, [design.preload(), design.slenderness()], ["min_film"], conditions
    )
    theta = jnp.asarray([0.5, 0.5])
    np.testing.assert_allclose(float(jax.jit(fn)(theta)[0]), float(fn(theta)[0]), rtol=1e-12)
    grad = jax.grad(lambda t: fn(t)[0])
    batch = jnp.asarray([[0.3, 0.5], [0.5, 0.7], [0.7, 0.9]])
    vg = np.asarray(jax.vmap(grad)(batch))
    loop = np.stack([np.asarray(grad(t)) for t in batch])
    np.testing.assert_allclose(vg, loop, rtol=1e-9)
    assert np.all(np.isfinite(vg))


def test_bad_input_names_the_argument(system, conditions):
    kw = dict(omega_range=conditions.omega_range, omega_operating=conditions.omega_operating)
    with pytest.raises(ValueError, match="outside|inside its bounds"):
        design.optimise(system, ["preload"], "threshold", (), [(0.6, 0.8)], **kw)
    with pytest.raises(ValueError, match="quantity 'nope'"):
        design.optimise(system, ["preload"], "nope", (), [(0.2, 0.8)], **kw)
    with pytest.raises(ValueError, match="design parameter 'bogus'"):
        design.optimise(system, ["bogus"], "threshold", (), [(0.2, 0.8)], **kw)
    with pytest.raises(ValueError, match="lo < hi"):
        design.optimise(system, ["preload"], "threshold", (), [(0.8, 0.2)], **kw)
    with pytest.raises(ValueError, match="rigid pedestals"):
        design.pedestal_stiffness().get(
            jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=GRID)
        )


# --------------------------------------------------------------------------------------------------
# Failed solves: NaN values with exactly zero gradients; real gradients unchanged

EQUILIBRIUM_QUANTITIES = ["min_film", "log_decrement"]  # the others are also functions of q*


@eqx.filter_jit
def _equilibrium_quantities(system, conditions, theta):
    """`EQUILIBRIUM_QUANTITIES` of `system` with `PARAMS` set to θ, compiled once for both tests
    below (jitted: eager evaluation op by op compiled for twice as long)."""
    return design.as_function(system, PARAMS, EQUILIBRIUM_QUANTITIES, conditions)(theta)


_equilibrium_jacobian = eqx.filter_jit(jax.jacrev(_equilibrium_quantities, argnums=2))


def _no_equilibrium_at_20(system):
    """θ (`PARAMS`) with preload 0.8 and L/D 0.7: no equilibrium inside the clearance at
    20 rad/s (see the scan test), and no Hopf crossing in (20, 500) rad/s. (A θ rather than a
    system, so that the compiled functions of the nominal system serve.)"""
    assert [p.name for p in PARAMS[2:4]] == ["preload", "slenderness"]
    return _theta0(system).at[2].set(0.8).at[3].set(0.7)


@pytest.mark.slow  # ~32 s on a 2-core host (the quick loop stays short)
def test_equilibrium_gradients_match_central_difference(system, conditions):
    """What was changed for failed solves (the implicit adjoint linearised at a stand-in where a
    solve fails, its zero-right-hand-side linear solver, the masked quantities) leaves real
    gradients alone: at the nominal design the Jacobian of the equilibrium quantities with
    respect to the five parameters equals central differences. Relative step 1e-5: truncation
    O(1e-10), and the Newton tolerance (1e-11, relative) over the step, O(1e-6); so rtol 1e-5,
    with entries below 1e-7 of their row's largest (in units of the quantity per relative change
    of the parameter: h_min does not depend on the pedestal stiffness) compared absolutely."""
    fn = lambda t: _equilibrium_quantities(system, conditions, t)
    theta = _theta0(system)
    ad = np.asarray(_equilibrium_jacobian(system, conditions, theta)) * np.asarray(theta)
    fd = np.empty_like(ad)
    for i in range(len(PARAMS)):
        h = 1e-5 * float(theta[i])
        e = jnp.zeros(len(PARAMS)).at[i].set(h)
        fd[:, i] = (np.asarray(fn(theta + e)) - np.asarray(fn(theta - e))) / 2e-5
    for name, a, f in zip(EQUILIBRIUM_QUANTITIES, ad, fd):
        print(f"\nθ d{name}/dθ: grad {a}, FD {f}")
        np.testing.assert_allclose(a, f, rtol=1e-5, atol=1e-7 * np.abs(f).max(), err_msg=name)


def test_failed_solves_are_nan_with_zero_gradient(system):
    """Where the equilibrium at Ω_op or the Hopf point cannot be found, every quantity is NaN
    (the contract; the log decrement was +∞ here, "infinitely stable", from the eigenvalues of a
    NaN Jacobian), and its gradient with respect to every design parameter is exactly 0: not NaN,
    and not an error. Each masked root receives a zero cotangent, and its implicit adjoint is
    linearised at a finite stand-in. Before, the reverse pass stopped in lineax's "A linear solver
    returned non-finite (NaN or inf) output" (the implicit adjoint at the failed root). `jacrev`
    batches the reverse pass (`vmap`), as a batched optimiser or sweep would."""
    from rotorjax.analysis import equilibrium, threshold_speed

    theta = _no_equilibrium_at_20(system)
    c = design.Conditions((20.0, 500.0), 20.0, n_scan=N_SCAN)
    fn = design.as_function(system, PARAMS, ["threshold"], c)  # as in _check_gradients
    val, g = jax.value_and_grad(lambda t: fn(t)[0])(theta)
    assert np.isnan(float(val))
    np.testing.assert_array_equal(np.asarray(g), 0.0)
    vals = np.asarray(_equilibrium_quantities(system, c, theta))
    assert np.all(np.isnan(vals)), dict(zip(EQUILIBRIUM_QUANTITIES, vals))
    np.testing.assert_array_equal(np.asarray(_equilibrium_jacobian(system, c, theta)), 0.0)
    # the analyses still report the failure, and the failed iterate, as before
    s = design.slenderness().set(design.preload().set(system, 0.8), 0.7)
    r = equilibrium(s, 20.0, throw=False)
    assert not bool(r.converged) and not bool(s.inside_clearance(r.q))
    assert not bool(threshold_speed(s, (20.0, 500.0), n_scan=N_SCAN, throw=False).found)


@pytest.mark.slow
def test_normalised_l1_without_hopf_point_is_nan_with_zero_gradient(system):
    """ℓ̂ where no Hopf point is found: NaN, gradient exactly 0 (the normal form runs at a finite
    stand-in point, then is masked). Slow for the reverse pass through the normal form (shared
    with the finite-difference test above when the module runs)."""
    c = design.Conditions((20.0, 500.0), 20.0, n_scan=N_SCAN)
    fn = design.as_function(system, PARAMS, ["l1"], c)
    val, g = jax.value_and_grad(lambda t: fn(t)[0])(_no_equilibrium_at_20(system))
    assert np.isnan(float(val))
    np.testing.assert_array_equal(np.asarray(g), 0.0)


@pytest.mark.slow
def test_optimise_line_search_crosses_designs_without_equilibrium(system):
    """Maximise Ω_th over the preload subject to δ(20 rad/s) ≥ 0 at L/D 0.7: Ω_th grows with the
    preload, but above a preload of about 0.62 there is no equilibrium at 20 rad/s, so BFGS's
    trial steps land where δ cannot be evaluated. They are rejected (M = +∞) and the run
    completes inside the region with an equilibrium. Before, a failed equilibrium gave δ = +∞
    ("satisfied"), the trial was accepted, and its gradient stopped in the implicit adjoint's
    linear solve (EquinoxRuntimeError: "A linear solver returned non-finite output"). Slow:
    one BFGS step of Ω_th and δ compiles for 30 s to 1 min on a 2-core machine."""
    s = design.slenderness().set(system, 0.7)
    r = design.optimise(
        s,
        [design.preload()],
        "threshold",
        [design.Constraint("log_decrement", lower=0.0)],
        [(0.2, 0.85)],
        omega_range=OMEGA_RANGE,
        omega_operating=20.0,
        start=[0.4],
        n_scan=N_SCAN,
        max_steps=10,
        max_outer=1,
    )
    print(f"\n{r.message}; preload {r.history['design'][:, 0]}; {r.n_evaluations} evaluations")
    assert r.feasible and r.status in ("converged", "max_steps")
    assert r.n_evaluations > len(r.history["objective"])  # some trials were rejected
    assert not np.any(np.isnan(r.history["values"]))
    assert 0.5 < r.design["preload"] < 0.65 and r.objective > 2 * r.objective_start
    fn = design.as_function(
        s, [design.preload()], ["log_decrement"], design.Conditions(OMEGA_RANGE, 20.0)
    )
    assert np.isnan(float(fn(jnp.asarray([0.7]))[0]))  # beyond it: no equilibrium
