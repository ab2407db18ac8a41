"""Periodic orbits: shooting with the monodromy by autodiff vs by finite differences, and a branch
continuation (rotorjax.analysis.periodic_orbit, continue_cycles).

Model: the Jeffcott rotor on lemon-bore bearings (K̄ = 1, Γ = 0.5, preload 0.5; subcritical),
grid 16×64 (8×32 with --quick). The Hopf point comes from `rotorjax.analysis.hopf` (not timed).

1. One periodic-orbit solve at Ω = 0.98 Ω_th from the normal-form guess: `periodic_orbit`
   (Newton with the Jacobian by forward-mode autodiff through diffrax, monodromy by `jax.jacfwd`)
   against the baseline written here: the same shooting equations and Newton iteration with the
   Jacobian and the monodromy by forward finite differences (step 1e-7 on the scaled state,
   n + 1 extra flows per Jacobian), same flow tolerance. Reported: wall times (median of repeats,
   compile excluded and reported apart), ratio, and the difference of the Floquet multipliers.
2. A branch continuation from the Hopf point, up to 50 cycles (`continue_cycles`, max_points=50;
   it stops earlier at the bearing wall or the fold's far side): wall time, cycles, Newton steps
   and flow evaluations (one-period integrations, with or without tangents), and the time per
   cycle as a ratio to the single solve of 1 measured in the same run.

3. Harmonic balance against shooting on one branch (the demo's supercritical design, K̄ = 5,
   Γ = 0.1, which folds just above Ω_th): `continue_cycles(method="harmonic_balance")` (H = 16,
   multipliers by the Magnus integral of the sampled Jacobian) and
   `continue_cycles(method="shooting")` (single shooting, monodromy by autodiff, rtol 1e-10),
   both from the Hopf point with the same `max_points` (default 8: past the fold). The first
   call of each is compile plus run; the compile-free time is the median of later calls (5 for
   harmonic balance, which takes under a second and is noisy on shared cores; 1 for shooting),
   and the first call minus it is reported as compile. Reported: the ratio shooting / harmonic
   balance, and the fold speed from each. Then, on the branch's last HB cycle, the Floquet
   multipliers alone by Hill's method ((2H+1)n eigenproblem) and by the Magnus integral (n×n),
   median of 10 calls each, and their largest difference.

    .venv/bin/python benchmarks/bench_periodic.py            # 16×64
    .venv/bin/python benchmarks/bench_periodic.py --quick    # 8×32, 12 cycles
    .venv/bin/python benchmarks/bench_periodic.py --quick --hb-only   # section 3 only
    .venv/bin/python benchmarks/bench_periodic.py --sweep-verdict     # section 4 only

4. `sweep(..., verdict=True)` against a plain `sweep` on 16 Γ points (K̄ = 5, Γ = 0.05–5,
   8×32): points per second of each (second call timed, compile reported apart) and the
   overhead of the verdict.

Output: a table on stdout and benchmarks/out/periodic.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from rotorjax._xla import apply_fast_compile_flags, apply_safe_cpu_flags

# Before JAX starts: the gtsv deadlock guard and the fast-compile flags (run times are what is
# compared; compile is reported apart).
apply_safe_cpu_flags()
apply_fast_compile_flags()

import diffrax  # noqa: E402
import equinox as eqx  # noqa: E402
import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from rotorjax.analysis import continue_cycles, hopf, periodic_orbit  # noqa: E402
from rotorjax.analysis.periodic._orbit import _problem  # noqa: E402
from rotorjax.analysis.periodic._shooting import _Config, _flow  # noqa: E402
from rotorjax.presets import jeffcott_from_groups  # noqa: E402

OUT = Path(__file__).resolve().parent / "out"
RTOL = 1e-10
FD_STEP = 1e-7
HB_REPEATS = 5


def _median_time(fn, repeats):
    ts = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), out


@eqx.filter_jit
def _fd_flow(problem, u, T, omega, cfg):
    """The baseline's flow, compiled once for every call and repeat (module-level, so the timed
    repeats reuse it: compile stays out of the timing, as for the autodiff solve)."""
    return _flow(problem, u, T, omega, cfg)


@eqx.filter_jit
def _fd_rhs(problem, u, omega):
    return problem.rhs(u, omega)


def fd_shooting(system, omega, h, *, max_newton=20, tol=1e-8):
    """The baseline: single shooting with forward-difference Jacobians (Newton in Python, the
    flow jitted), then the monodromy by forward differences. Returns (multipliers, period,
    Newton steps, flows)."""
    problem = _problem(system)
    cfg = _Config(
        solver=diffrax.Tsit5(),
        rtol=RTOL,
        atol=RTOL * 1e-2,
        max_steps=20_000,
        n_segments=1,
        newton_tol=tol,
        max_newton=max_newton,
    )
    om = jnp.asarray(omega)
    flow = lambda u, T: _fd_flow(problem, u, jnp.asarray(T), om, cfg)
    rhs = lambda u: _fd_rhs(problem, u, om)
    T_ref = float(h.period(omega))
    u_ref = jnp.asarray(np.asarray(h.state(omega, 0.0)) / np.asarray(problem.scale))
    f_ref = rhs(u_ref)
    f_ref = f_ref / jnp.linalg.norm(f_ref)
    n = u_ref.shape[0]

    def G(y):
        u, tau = y[:n], y[n]
        return jnp.concatenate([flow(u, tau * T_ref) - u, jnp.dot(u - u_ref, f_ref)[None]])

    y = jnp.concatenate([u_ref, jnp.ones(1)])
    flows = 0
    steps = 0
    for _ in range(max_newton):
        steps += 1
        g = G(y)
        J = np.empty((n + 1, n + 1))
        for j in range(n + 1):
            e = jnp.zeros(n + 1).at[j].set(FD_STEP)
            J[:, j] = (np.asarray(G(y + e)) - np.asarray(g)) / FD_STEP
        flows += n + 2
        dy = np.linalg.solve(J, np.asarray(g))
        y = y - dy
        if np.max(np.abs(dy)) < tol and np.max(np.abs(np.asarray(g))) < tol * 10:
            break
    u, T = y[:n], float(y[n]) * T_ref
    end = flow(u, T)
    M = np.empty((n, n))
    for j in range(n):
        e = jnp.zeros(n).at[j].set(FD_STEP)
        M[:, j] = (np.asarray(flow(u + e, T)) - np.asarray(end)) / FD_STEP
    flows += n + 1
    return np.linalg.eigvals(M), T, steps, flows


def _first_and_median(fn, repeats=1):
    """(first-call wall time, median wall time of `repeats` later calls, result of the last)."""
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return first, float(np.median(times)), out


def _floquet_per_cycle(system, orbit, repeats=10):
    """Hill's and the Magnus multipliers of one HB cycle: median times [ms] and the difference."""
    from rotorjax.analysis.periodic import _harmonic_balance as hbm

    problem = _problem(system)
    C = jnp.asarray(orbit.harmonics)
    om = jnp.asarray(orbit.omega, C.dtype)
    w_ref = jnp.asarray(2 * np.pi / orbit.period, C.dtype)
    one = jnp.asarray(1.0, C.dtype)
    n_time = orbit.stats["n_time"]
    out = {}
    for name, fn in (
        ("hill", lambda: hbm._hill_multipliers(problem, C, one, om, w_ref, n_time)),
        ("magnus", lambda: hbm._magnus_multipliers(problem, C, one, om, w_ref, n_time)[0]),
    ):
        mu = jax.block_until_ready(fn())
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            jax.block_until_ready(fn())
            times.append(time.perf_counter() - t0)
        out[f"{name}_ms"] = 1e3 * float(np.median(times))
        out[name] = np.sort_complex(np.asarray(mu))
    diff = float(np.max(np.abs(out.pop("hill") - out.pop("magnus"))))
    return dict(out, hill_over_magnus=out["hill_ms"] / out["magnus_ms"], max_difference=diff)


def hb_vs_shooting(grid, points, n_harmonics=16):
    """Section 3 of the module docstring."""
    system = jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=grid)
    h = hopf(system, (20.0, 20000.0), n_scan=40)
    w = float(h.omega_th)
    rng = (0.5 * w, 1.5 * w)
    print(
        f"branch comparison, grid {grid[0]}×{grid[1]}, K̄ = 5, Γ = 0.1: Ω_th = {w:.3f}", flush=True
    )
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f_hb, t_hb, b_hb = _first_and_median(
            lambda: continue_cycles(system, h, rng, max_points=points, n_harmonics=n_harmonics),
            repeats=HB_REPEATS,
        )
    print(f"  harmonic balance: {t_hb:.2f} s (first call {f_hb:.1f} s)", flush=True)
    f_sh, t_sh, b_sh = _first_and_median(
        lambda: continue_cycles(system, h, rng, max_points=points, method="shooting")
    )
    print(f"  shooting: {t_sh:.2f} s (first call {f_sh:.1f} s)", flush=True)

    def fold(b):
        return None if b.omega_fold is None else b.omega_fold / w

    floquet = _floquet_per_cycle(system, b_hb.orbits[-1])
    print(
        f"  multipliers of one cycle: Hill {floquet['hill_ms']:.1f} ms, Magnus "
        f"{floquet['magnus_ms']:.1f} ms (ratio {floquet['hill_over_magnus']:.1f}); largest "
        f"difference {floquet['max_difference']:.1e}",
        flush=True,
    )

    doc = dict(
        grid=grid,
        omega_th=w,
        points=points,
        n_harmonics=n_harmonics,
        harmonic_balance=dict(
            run_s=t_hb, compile_s=f_hb - t_hb, cycles=len(b_hb), fold=fold(b_hb), **b_hb.stats
        ),
        shooting=dict(
            run_s=t_sh, compile_s=f_sh - t_sh, cycles=len(b_sh), fold=fold(b_sh), **b_sh.stats
        ),
        ratio_shooting_over_hb=t_sh / t_hb,
        floquet_one_cycle=floquet,
    )
    rows = [
        ("cycles HB / shooting", f"{len(b_hb)} / {len(b_sh)}"),
        ("HB run [s] (compile)", f"{t_hb:.2f} ({f_hb - t_hb:.1f})"),
        ("shooting run [s] (compile)", f"{t_sh:.2f} ({f_sh - t_sh:.1f})"),
        ("ratio shooting / HB", f"{t_sh / t_hb:.1f}"),
        ("Ω_fold/Ω_th HB / shooting", f"{fold(b_hb)} / {fold(b_sh)}"),
        ("HB max truncation error", f"{b_hb.stats['max_truncation_error']:.2e}"),
        (
            "multipliers, one cycle: Hill / Magnus [ms]",
            f"{floquet['hill_ms']:.1f} / {floquet['magnus_ms']:.1f}",
        ),
    ]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")
    return doc


def sweep_verdict_bench(n_points=16):
    """Section 4 of the module docstring."""
    import warnings

    from rotorjax.analysis import sweep

    def make(p):
        return jeffcott_from_groups(gamma=p["gamma"], stiffness_bar=5.0, grid=(8, 32))

    params = {"gamma": jnp.geomspace(0.05, 5.0, n_points)}
    rng = (20.0, 20000.0)
    f_plain, t_plain, _ = _first_and_median(
        lambda: sweep(make, params, rng, n_scan=40, progress=False)
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f_v, t_v, r = _first_and_median(
            lambda: sweep(make, params, rng, n_scan=40, progress=False, verdict=True)
        )
    outcomes = {k: int(np.sum(r.verdict.outcome == k)) for k in set(r.verdict.outcome)}
    # the two verdict methods on the same table: one compiled vmap over the points (the
    # accelerator's default) and nonlinear_verdict point by point (the CPU's default)
    from rotorjax.analysis._sweep import _verdict_method, sweep_verdict

    timed = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for method in ("sequential", "batched"):
            timed[method] = _first_and_median(
                lambda method=method: sweep_verdict(r, progress=False, method=method)
            )
    vb, vs = timed["batched"][2], timed["sequential"][2]
    same = int(np.sum(vb.outcome == vs.outcome))
    doc = dict(
        points=n_points,
        plain_s=t_plain,
        plain_compile_s=f_plain - t_plain,
        verdict_s=t_v,
        verdict_compile_s=f_v - t_v,
        verdict_method=_verdict_method("auto"),
        plain_points_per_s=n_points / t_plain,
        verdict_points_per_s=n_points / t_v,
        overhead=t_v / t_plain,
        outcomes=outcomes,
        sequential_s=timed["sequential"][1],
        batched_s=timed["batched"][1],
        batched_compile_s=timed["batched"][0] - timed["batched"][1],
        batched_over_sequential=timed["batched"][1] / timed["sequential"][1],
        outcomes_equal=f"{same}/{n_points}",
    )
    print(
        f"sweep, {n_points} Γ points at 8×32: plain {n_points / t_plain:.2f} points/s "
        f"({t_plain:.2f} s, compile {f_plain - t_plain:.1f} s); with verdict "
        f"({doc['verdict_method']}) {n_points / t_v:.2f} points/s ({t_v:.2f} s, compile "
        f"{f_v - t_v:.1f} s): {t_v / t_plain:.1f}× the plain sweep; outcomes {outcomes}. "
        f"The verdict alone: sequential {doc['sequential_s']:.2f} s, batched (vmap) "
        f"{doc['batched_s']:.2f} s (compile {doc['batched_compile_s']:.1f} s), "
        f"batched/sequential {doc['batched_over_sequential']:.2f}; outcomes equal {same}/{n_points}",
        flush=True,
    )
    return doc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--hb-only", action="store_true", help="only section 3 (HB vs shooting)")
    ap.add_argument("--hb-points", type=int, default=8, help="section 3's max_points")
    ap.add_argument("--sweep-verdict", action="store_true", help="only section 4")
    ap.add_argument(
        "--points",
        type=int,
        default=None,
        help="branch cycles (default 50, 12 with --quick; 0: none)",
    )
    args = ap.parse_args()
    grid = (8, 32) if args.quick else (16, 64)
    OUT.mkdir(exist_ok=True)
    if args.sweep_verdict:
        (OUT / "periodic_sweep_verdict.json").write_text(
            json.dumps(sweep_verdict_bench(), indent=2)
        )
        return
    branch_doc = hb_vs_shooting(grid, args.hb_points)
    (OUT / "periodic_hb.json").write_text(json.dumps(branch_doc, indent=2))
    if args.hb_only:
        return
    repeats = 2 if args.quick else 3
    points = (12 if args.quick else 50) if args.points is None else args.points
    system = jeffcott_from_groups(gamma=0.5, stiffness_bar=1.0, grid=grid)
    h = hopf(system, (20.0, 20000.0), n_scan=40)
    w_th = float(h.omega_th)
    omega = 0.98 * w_th
    print(f"grid {grid[0]}×{grid[1]}: Ω_th = {w_th:.3f} rad/s", flush=True)

    t0 = time.perf_counter()
    o = periodic_orbit(system, omega, h, rtol=RTOL)
    first_ad = time.perf_counter() - t0
    t_ad, o = _median_time(lambda: periodic_orbit(system, omega, h, rtol=RTOL), repeats)
    print(f"orbit by autodiff: {t_ad:.3f} s (first call {first_ad:.1f} s)", flush=True)
    t0 = time.perf_counter()
    mult_fd, T_fd, steps_fd, flows_fd = fd_shooting(system, omega, h)
    first_fd = time.perf_counter() - t0
    t_fd, (mult_fd, T_fd, steps_fd, flows_fd) = _median_time(
        lambda: fd_shooting(system, omega, h), repeats
    )
    print(f"orbit by FD: {t_fd:.3f} s (first call {first_fd:.1f} s); branch ...", flush=True)
    ad = np.sort_complex(np.asarray(o.multipliers))
    fd = np.sort_complex(mult_fd)
    big = np.abs(ad) > 1e-3  # the multipliers that matter (the rest are ~e^{-λT}, round-off)
    dmult = float(np.max(np.abs(ad[big] - fd[big])))

    if points == 0:
        print(f"orbit ratio FD / autodiff = {t_fd / t_ad:.2f}; multipliers differ by {dmult:.2e}")
        return
    t0 = time.perf_counter()
    b = continue_cycles(system, h, (0.5 * w_th, 1.5 * w_th), max_points=points)
    t_branch = time.perf_counter() - t0

    rows = [
        ("grid", f"{grid[0]}×{grid[1]}"),
        ("Ω_th [rad/s]", f"{w_th:.3f}"),
        ("orbit at 0.98 Ω_th: autodiff [s]", f"{t_ad:.3f} (first call {first_ad:.1f} s)"),
        ("orbit: FD Jacobian + FD monodromy [s]", f"{t_fd:.3f} (first call {first_fd:.1f} s)"),
        ("ratio FD / autodiff", f"{t_fd / t_ad:.2f}"),
        (
            "flows: autodiff / FD",
            f"{o.stats['flow_evaluations']} / {flows_fd} (Newton {o.stats['newton_steps']} / "
            f"{steps_fd})",
        ),
        ("trivial multiplier error: autodiff", f"{o.trivial_error:.2e}"),
        ("max |μ_AD − μ_FD| (|μ| > 1e-3)", f"{dmult:.2e}"),
        ("period difference [s]", f"{abs(o.period - T_fd):.2e}"),
        ("branch: cycles", f"{len(b)} ({b.stop_reason})"),
        ("branch: wall time [s] (incl. compile)", f"{t_branch:.1f}"),
        (
            "branch: Newton steps / flows",
            f"{b.stats['newton_steps']} / {b.stats['flow_evaluations']}",
        ),
        ("branch: time per cycle / one solve", f"{t_branch / len(b) / t_ad:.2f}"),
        ("Ω_fold/Ω_th", "—" if b.omega_fold is None else f"{b.omega_fold / w_th:.4f}"),
    ]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")
    OUT.mkdir(exist_ok=True)
    doc = dict(
        grid=grid,
        omega_th=w_th,
        orbit_autodiff_s=t_ad,
        orbit_fd_s=t_fd,
        ratio_fd_over_autodiff=t_fd / t_ad,
        compile_first_call_s=dict(autodiff=first_ad, fd=first_fd),
        flows=dict(autodiff=o.stats["flow_evaluations"], fd=flows_fd),
        multiplier_difference=dmult,
        trivial_error=o.trivial_error,
        branch=dict(
            cycles=len(b),
            wall_s=t_branch,
            stop_reason=b.stop_reason,
            omega_fold=b.omega_fold,
            **b.stats,
        ),
        machine=dict(platform=platform.platform(), cpus=os.cpu_count()),
    )
    (OUT / "periodic.json").write_text(json.dumps(doc, indent=2))


if __name__ == "__main__":
    main()
