"""Sweep throughput: Γ points per second for the Jeffcott rotor on 16×64 lemon-bore bearings.

Three ways to get (Ω_th, ω0, Re c1) at every point of a Γ line (K̄ = 5, Γ from 0.1 to 3, which
crosses the change of type):

1. `rotorjax.analysis.sweep`: one `jax.vmap` per chunk of `--chunk` points (default: all points in
   one chunk), compiled once;
2. a Python loop of the jitted single-point analysis (the same `hopf` per point, compiled once);
3. the paper's approach: per point, the equilibrium by Newton and the Jacobian by 1e-6 central
   finite differences, Ω_th by bisection on the sign of the least-damped real part from the same
   scan bracket, then c1 by Appendix 2 with 1e-6 finite differences (`FDAppendix2` of
   `bench_hopf.py`, batched: its best case). It is timed on the first `--fd-points` points only and
   reported per point.

Compile time is excluded from every rate (each path is run once first) and reported apart.

    .venv/bin/python benchmarks/bench_sweep.py            # 200 points
    .venv/bin/python benchmarks/bench_sweep.py --quick    # 24 points, 8x32 grid

Output: a table on stdout and benchmarks/out/sweep.json.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

from rotorjax._xla import apply_fast_compile_flags, apply_safe_cpu_flags

apply_safe_cpu_flags()
apply_fast_compile_flags()

import equinox as eqx  # noqa: E402
import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from rotorjax import analysis, presets  # noqa: E402
from rotorjax.analysis._equilibrium import _solve  # noqa: E402
from rotorjax.analysis._sweep import _point  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from bench_hopf import FDAppendix2, _field  # noqa: E402

C_B = 1.5e-4
UNIT = math.sqrt(9.80665 / C_B)
RANGE = (0.3 * UNIT, 15.0 * UNIT)
N_SCAN = 24
H = 1e-6


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--points", type=int, default=None)
    ap.add_argument("--fd-points", type=int, default=4)
    ap.add_argument(
        "--chunk", type=int, default=None, help="points per compiled vmap call (default: all)"
    )
    a = ap.parse_args()
    grid = (8, 32) if a.quick else (16, 64)
    n = a.points or (24 if a.quick else 200)
    gammas = np.geomspace(0.1, 3.0, n)
    chunk = a.chunk or n

    def make(p):
        return presets.jeffcott_from_groups(gamma=p["gamma"], stiffness_bar=5.0, grid=grid)

    params = {"gamma": jnp.asarray(gammas)}
    # 1. vmap
    t0 = time.perf_counter()
    analysis.sweep(
        make,
        {"gamma": jnp.asarray(gammas * 1.001)},
        RANGE,
        n_scan=N_SCAN,
        chunk_size=chunk,
        progress=False,
    )
    first_vmap = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = analysis.sweep(make, params, RANGE, n_scan=N_SCAN, chunk_size=chunk, progress=False)
    t_vmap = time.perf_counter() - t0

    # 2. loop of the jitted single analysis
    single = eqx.filter_jit(
        lambda g: _point(make({"gamma": g}), RANGE, N_SCAN, 2.0, "kuznetsov")[1]
    )
    t0 = time.perf_counter()
    jax.block_until_ready(single(jnp.asarray(gammas[0] * 1.001)))
    first_loop = time.perf_counter() - t0
    t0 = time.perf_counter()
    loop = [jax.block_until_ready(single(jnp.asarray(g))) for g in gammas]
    t_loop = time.perf_counter() - t0
    om_loop = np.array([float(p.omega_th) for p in loop])
    agree = float(np.nanmax(np.abs(om_loop - res.omega_th) / res.omega_th))

    # 3. the paper's approach on the first fd-points points
    import optimistix as optx

    solver = optx.Newton(rtol=1e-11, atol=1e-11)

    @eqx.filter_jit
    def equilibrium(sys_, om, q0):
        q, _, _, ok, _ = _solve(sys_, om, q0, solver, 64)
        return q

    f_batched = eqx.filter_jit(
        lambda sys_, om, pts: jax.vmap(lambda x: sys_.unchecked().f(x, om))(pts)
    )

    def fd_growth(sys_, om, q0):
        q = equilibrium(sys_, jnp.asarray(om), q0)
        nq = q.size
        E = np.eye(nq) * H
        vals = np.asarray(
            f_batched(sys_, jnp.asarray(om), jnp.asarray(np.concatenate([q + E, q - E])))
        )
        J = (vals[:nq] - vals[nq:]).T / (2 * H)
        lam = np.linalg.eigvals(J)
        osc = (lam.imag > 1e-9 * (np.max(np.abs(lam)) + 1)) & (lam.imag < 2.0 * om)
        return float(np.max(np.where(osc, lam.real, -np.inf))), q

    def paper_point(g):
        sys_ = make({"gamma": jnp.asarray(g)})
        oms = np.linspace(*RANGE, N_SCAN)
        q = analysis.equilibrium_guess(sys_, oms[0])
        prev = None
        a_ = b_ = qa = None
        for om in oms:
            gr, q = fd_growth(sys_, om, q)
            if prev is not None and prev[0] < 0 <= gr:
                a_, b_, qa = prev[1], om, prev[2]
                break
            prev = (gr, om, q)
        if a_ is None:
            return math.nan, math.nan
        while b_ - a_ > 1e-10 * b_:
            mid = 0.5 * (a_ + b_)
            gr, qm = fd_growth(sys_, mid, qa)
            if gr < 0:
                a_, qa = mid, qm
            else:
                b_ = mid
        om = 0.5 * (a_ + b_)
        q = equilibrium(sys_, jnp.asarray(om), qa)
        fd = FDAppendix2(lambda x: _field(x, (sys_.unchecked(), om)), np.asarray(q), batched=True)
        return om, complex(fd.c1(H))

    k = min(a.fd_points, n)
    t0 = time.perf_counter()
    paper_point(gammas[0] * 1.001)
    first_fd = time.perf_counter() - t0
    t0 = time.perf_counter()
    fd = [paper_point(g) for g in gammas[:k]]
    t_fd = (time.perf_counter() - t0) / k
    fd_om = np.array([x[0] for x in fd])
    fd_err = float(np.nanmax(np.abs(fd_om - res.omega_th[:k]) / res.omega_th[:k]))

    per_vmap, per_loop = t_vmap / n, t_loop / n
    out = {
        "machine": platform.platform(),
        "grid": list(grid),
        "points": n,
        "chunk": chunk,
        "found": int(res.found.sum()),
        "types": {t: res.bifurcation_type.count(t) for t in set(res.bifurcation_type)},
        "vmap_s": t_vmap,
        "loop_s": t_loop,
        "paper_per_point_s": t_fd,
        "paper_points_timed": k,
        "points_per_s_vmap": n / t_vmap,
        "points_per_s_loop": n / t_loop,
        "points_per_s_paper": 1.0 / t_fd,
        "vmap_over_loop": per_loop / per_vmap,
        "vmap_over_paper": t_fd / per_vmap,
        "loop_equals_vmap_max_rel": agree,
        "paper_omega_th_max_rel_diff": fd_err,
        "first_call_s": {"vmap": first_vmap, "loop": first_loop, "paper": first_fd},
    }
    print(f"Sweep throughput, Jeffcott on lemon bore {grid[0]}x{grid[1]}, {n} Γ points (K̄ = 5)")
    print(f"  vmap sweep      {n / t_vmap:8.2f} points/s   ({t_vmap:.2f} s, chunks of {chunk})")
    print(
        f"  loop of jit     {n / t_loop:8.2f} points/s   ({t_loop:.2f} s)   vmap/loop = "
        f"{per_loop / per_vmap:.2f}x   (target >= 10x)"
    )
    print(
        f"  paper (FD)      {1 / t_fd:8.2f} points/s   ({t_fd:.3f} s per point, {k} timed)   "
        f"vmap/paper = {t_fd / per_vmap:.1f}x   (target >= 100x)"
    )
    print(f"  loop = vmap to {agree:.1e}; FD bisection Ω_th vs rotorjax {fd_err:.1e}")
    print(
        f"  first calls (compile): vmap {first_vmap:.1f} s, loop {first_loop:.1f} s, "
        f"paper {first_fd:.1f} s"
    )
    path = Path(__file__).parent / "out"
    path.mkdir(exist_ok=True)
    (path / "sweep.json").write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
