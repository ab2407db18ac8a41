"""Design benchmarks: the cost of a design gradient, and optimisation against a grid search.

    python benchmarks/bench_design.py           # full run
    python benchmarks/bench_design.py --quick   # fewer repeats, coarser grid

Prints one table and writes `benchmarks/out/design.json`. Ratios against a baseline measured in
the same run; medians over repeats; compile time reported apart.

Model: the Jeffcott rotor (K̄ = 5, Γ = 0.1) on lemon-bore bearings (grid 8×32) and flexible
pedestals (M_P = 0.2 M, K_P = 2 K_S, ζ = 0.05), Ω_th ≈ 2203 rad/s, range 20–20000 rad/s.

(a) dΩ_th/d(viscosity, clearance, preload, L/D, pedestal stiffness): one `jax.grad` (reverse
    mode through the implicit adjoint of the Hopf-point solve) against central finite differences
    (10 extra forward solves, relative step 1e-5). Time ratio, and the FD's relative error per
    parameter (AD as reference).
(b) maximise Ω_th over (preload, L/D) ∈ [0.2, 0.8] × [0.4, 1.0] subject to h_min ≥ 50 µm at
    Ω_op = 0.8 Ω_th0: `design.optimise` against brute force: one n×n grid (forward solves of Ω_th
    and h_min), and zoomed n×n grids (each onto ±1 spacing around the last best) until the grid
    reaches the optimiser's Ω_th within 0.5%. Wall time (compile excluded for both: each is run
    once first), solve counts and the optimum each finds.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

from rotorjax._xla import apply_fast_compile_flags, apply_safe_cpu_flags

# Before JAX starts: the gtsv deadlock guard and the fast-compile flags (run times are what is
# compared; compile is reported apart).
apply_safe_cpu_flags()
apply_fast_compile_flags()

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_cpu_enable_async_dispatch", False)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from rotorjax import design  # noqa: E402
from rotorjax.presets import jeffcott_from_groups  # noqa: E402

OUT = Path(__file__).resolve().parent / "out" / "design.json"
OMEGA_RANGE = (20.0, 20000.0)
PEDESTAL = dict(mass_x=0.2, mass_y=0.2, stiffness_x=2.0, stiffness_y=2.0, zeta_x=0.05, zeta_y=0.05)
PARAMS = (
    design.viscosity(),
    design.clearance(),
    design.preload(),
    design.slenderness(),
    design.pedestal_stiffness(),
)


def median_time(fn, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(fn())
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def bench_gradient(system, cond, repeats):
    fn = design.as_function(system, PARAMS, ["threshold"], cond)
    theta = jnp.asarray([float(p.get(system)) for p in PARAMS])
    f = lambda t: fn(t)[0]
    g = jax.grad(f)

    def fd():
        out = []
        for i in range(len(PARAMS)):
            h = 1e-5 * theta[i]
            e = jnp.zeros(len(PARAMS)).at[i].set(h)
            out.append((f(theta + e) - f(theta - e)) / (2 * h))
        return jnp.stack(out)

    t0 = time.perf_counter()
    jax.block_until_ready(f(theta))
    compile_fwd = time.perf_counter() - t0
    t0 = time.perf_counter()
    ad = np.asarray(jax.block_until_ready(g(theta)))
    compile_grad = time.perf_counter() - t0
    fdv = np.asarray(fd())
    t_fwd = median_time(lambda: f(theta), repeats)
    t_ad = median_time(lambda: g(theta), repeats)
    t_fd = median_time(fd, repeats)
    return {
        "parameters": [p.name for p in PARAMS],
        "grad_ad": ad.tolist(),
        "grad_fd": fdv.tolist(),
        "fd_rel_error": (np.abs(fdv / ad - 1)).tolist(),
        "t_forward_s": t_fwd,
        "t_grad_ad_s": t_ad,
        "t_grad_fd_s": t_fd,
        "fd_over_ad": t_fd / t_ad,
        "ad_over_forward": t_ad / t_fwd,
        "first_call_forward_s": compile_fwd,
        "first_call_grad_s": compile_grad,
    }


def bench_optimise(system, cond, n_grid, h_limit):
    params = [design.preload(), design.slenderness()]
    bounds = [(0.2, 0.8), (0.4, 1.0)]
    fn = design.as_function(system, params, ["threshold", "min_film"], cond)
    kw = dict(omega_range=OMEGA_RANGE, omega_operating=cond.omega_operating)
    cons = [design.Constraint("min_film", lower=h_limit)]

    def grid(box):
        (m0, m1), (l0, l1) = box
        ms, lds = np.linspace(m0, m1, n_grid), np.linspace(l0, l1, n_grid)
        best = (-np.inf, None)
        for m in ms:
            for ld in lds:
                om, h = np.asarray(fn(jnp.asarray([m, ld])))
                if h >= h_limit and om > best[0]:
                    best = (float(om), (float(m), float(ld)))
        return best, ((m1 - m0) / (n_grid - 1), (l1 - l0) / (n_grid - 1))

    def zoomed_grid(target, max_levels=4):
        """Brute force that reaches the optimiser's answer: n×n grids, each zoomed onto ±1
        spacing of the last one's best feasible point (clipped to the bounds), until its best is
        within 0.5% of `target` (or `max_levels` grids)."""
        box = tuple(bounds)
        levels = []
        for _ in range(max_levels):
            best, (hm, hl) = grid(box)
            levels.append({"box": box, "design": best[1], "omega_th": best[0]})
            if best[1] is None or best[0] >= (1 - 5e-3) * target:
                break
            m, ld = best[1]
            box = (
                (max(bounds[0][0], m - hm), min(bounds[0][1], m + hm)),
                (max(bounds[1][0], ld - hl), min(bounds[1][1], ld + hl)),
            )
        return levels

    t0 = time.perf_counter()
    r = design.optimise(system, params, "threshold", cons, bounds, **kw)
    first_opt = time.perf_counter() - t0
    t0 = time.perf_counter()
    r = design.optimise(system, params, "threshold", cons, bounds, **kw)
    t_opt = time.perf_counter() - t0
    fn(jnp.asarray([0.5, 0.5]))  # compiled before timing
    t0 = time.perf_counter()
    best, spacing = grid(tuple(bounds))
    t_grid = time.perf_counter() - t0
    t0 = time.perf_counter()
    levels = zoomed_grid(r.objective)
    t_zoom = time.perf_counter() - t0
    return {
        "h_limit_m": h_limit,
        "optimise": {
            "design": r.design,
            "omega_th": r.objective,
            "min_film_m": r.constraints[0]["value"],
            "evaluations": r.n_evaluations,
            "wall_s": t_opt,
            "first_call_s": first_opt,
        },
        "grid": {
            "n": n_grid,
            "design": best[1],
            "omega_th": best[0],
            "forward_solves": n_grid * n_grid,
            "wall_s": t_grid,
            "spacing": list(spacing),
        },
        "zoomed_grid": {
            "levels": levels,
            "forward_solves": n_grid * n_grid * len(levels),
            "omega_th": levels[-1]["omega_th"],
            "design": levels[-1]["design"],
            "reached_within_0.5%": bool(levels[-1]["omega_th"] >= (1 - 5e-3) * r.objective),
            "wall_s": t_zoom,
        },
        "grid_over_optimise_wall": t_grid / t_opt,
        "zoomed_grid_over_optimise_wall": t_zoom / t_opt,
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    repeats = 3 if a.quick else 7
    n_grid = 11 if a.quick else 21
    system = jeffcott_from_groups(
        gamma=0.1, stiffness_bar=5.0, grid=(8, 32), pedestal_ratios=PEDESTAL
    )
    om0 = float(design.threshold(system, OMEGA_RANGE))
    cond = design.Conditions(OMEGA_RANGE, 0.8 * om0)
    ga = bench_gradient(system, cond, repeats)
    print(f"(a) gradient of Ω_th (= {om0:.4f} rad/s) w.r.t. 5 parameters")
    print(
        f"    forward {ga['t_forward_s'] * 1e3:.1f} ms, grad (implicit AD) {ga['t_grad_ad_s'] * 1e3:.1f} ms, "
        f"FD (10 forward) {ga['t_grad_fd_s'] * 1e3:.1f} ms: FD/AD = {ga['fd_over_ad']:.2f}x, "
        f"AD/forward = {ga['ad_over_forward']:.2f}"
    )
    for n, x, y, e in zip(ga["parameters"], ga["grad_ad"], ga["grad_fd"], ga["fd_rel_error"]):
        print(f"    {n:<20} AD {x: .10e}  FD {y: .10e}  |FD/AD - 1| {e:.1e}")
    print(
        f"    first calls: forward {ga['first_call_forward_s']:.1f} s, grad {ga['first_call_grad_s']:.1f} s"
    )
    ob = bench_optimise(system, cond, n_grid, 50e-6)
    o, g = ob["optimise"], ob["grid"]
    print("(b) maximise Ω_th over (preload, L/D), h_min >= 50 µm")
    print(
        f"    optimise: {o['design']} Ω_th {o['omega_th']:.3f}, h_min {o['min_film_m'] * 1e6:.3f} µm, "
        f"{o['evaluations']} evaluations, {o['wall_s']:.2f} s (first call {o['first_call_s']:.1f} s)"
    )
    print(
        f"    grid {g['n']}x{g['n']}: {g['design']} Ω_th {g['omega_th']:.3f}, {g['forward_solves']} forward solves, "
        f"{g['wall_s']:.2f} s: grid/optimise wall = {ob['grid_over_optimise_wall']:.2f}x"
    )
    z = ob["zoomed_grid"]
    print(
        f"    zoomed grids ({len(z['levels'])} x {g['n']}x{g['n']}): {z['design']} Ω_th {z['omega_th']:.3f}, "
        f"{z['forward_solves']} forward solves, {z['wall_s']:.2f} s "
        f"({'within' if z['reached_within_0.5%'] else 'NOT within'} 0.5% of the optimiser): "
        f"zoomed/optimise wall = {ob['zoomed_grid_over_optimise_wall']:.2f}x"
    )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {"gradient": ga, "optimise": ob, "machine": platform.platform(), "quick": a.quick},
            indent=2,
        )
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
