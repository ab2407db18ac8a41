"""Bearing benchmarks: speed of the fluid-film force and its linearisation.

    python benchmarks/bench_bearing.py           # full run (a few minutes on 2 cores)
    python benchmarks/bench_bearing.py --quick   # short version

Prints one table and writes `benchmarks/out/bearing.json`. Every figure is measured against its
baseline in the same run (machines are shared and noisy): medians over repeats, results blocked
on, compile time excluded from the timings and reported apart.

1. separable vs dense: the production separable solve against `solver="reference"` (the same
   discrete 2-D Reynolds operator, dense lineax LU), one force evaluation, lemon bore, 16×64,
   a generic state with squeeze velocity. Target ≥ 500×; also their relative difference. Timed
   two ways: one jitted call per force (1), and per state inside one jitted `lax.map` over
   distinct states (1b: the cost inside a compiled analysis, without per-call dispatch).
2. force + 8 coefficients (K = −∂F/∂(x,y), C = −∂F/∂(vx,vy) by `jax.jacfwd`, one jitted function)
   against ROSS, run in ROSS's own environments by `ross_peer.py` (build them with
   `bash benchmarks/setup_ross.sh`; without them this part is skipped):
   - ROSS 3.1 `ross.PlainJournal` (two 160° lands, axial grooves at 0° and 180°), isoviscous,
     Reynolds/Swift–Stieber cavitation, 120 circumferential × 40 axial elements per land, against
     rotorjax `PlainBearing(grooves=(0, π), groove_width=20°, grid=(40, 120))` with Gümbel
     cavitation. Target ≥ 1000×. Also against the same with `cavitation="reynolds"`, and (forces
     and coefficients only, untimed) against the loaded land alone, `PartialArcBearing` 190°–350°:
     ROSS zeroes the upper land at this state (see `ross_peer.py`). ROSS's outputs carry the exact
     correction of its cross-film quadrature (`ross_peer.py`, `cross_film_factor`).
   - ROSS 2.3 legacy `FluidFlow` (dense finite differences, Gümbel clip), plain 360° bearing,
     41 × 121 grid points = 40 × 120 intervals, against rotorjax `PlainBearing(grid=(40, 120))`.
3. throughput: `jax.vmap` over 10,000 states (lemon bore, 16×64), force evaluations per second,
   against a Python loop of the jitted single evaluation over a subset.
4. the tridiagonal kernel: the pure-JAX Thomas kernel (`solver="separable"`) against the same
   separable solve on jaxlib's `tridiagonal_solve` (`solver="separable_library"`), lemon bore,
   16×64, in one run with the variants timed round-robin: the force per state in a batch of
   1000 states by `jax.vmap` and by `jax.lax.map`, F with 4 tangents (`jax.jacfwd` over
   (x, y, vx, vy)) per state in a `lax.map` of 256, and for one state F and F + 4 tangents as
   one jitted call each; the ratios (F + 4 tangents) / F. `--kernel` runs this part alone.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from rotorjax.bearing import LemonBoreBearing, PartialArcBearing, PlainBearing  # noqa: E402

HERE = Path(__file__).resolve().parent
ENVS = HERE / ".envs"
OUT = HERE / "out" / "bearing.json"
PEER = HERE / "ross_peer.py"
COEFFS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")

# One bearing for everything: R = 50 mm, L/D = 0.5, c_b = 100 µm, μ = 0.02 Pa·s, 3000 rpm.
GEOM = dict(radius=0.05, length=0.05, clearance=1.0e-4, viscosity=0.02)
OMEGA = 2.0 * np.pi * 3000.0 / 60.0
C = GEOM["clearance"]
# Benchmark 1/3 state: off-centre, with a squeeze velocity of order 0.1·c·Ω.
STATE = (0.15 * C, -0.45 * C, 0.08 * C * OMEGA, -0.05 * C * OMEGA)
# Benchmark 2 position (fraction of c_b): ε ≈ 0.54, journal below and to the right.
EX, EY = 0.2, -0.5


# --------------------------------------------------------------------------- timing helpers


def _block(x):
    return jax.block_until_ready(x)


def time_call(fn, *, repeats, min_time=0.02, max_inner=10_000):
    """Median seconds per call of `fn()` (already compiled): each repeat runs enough calls to last
    ≥ `min_time`, so that microsecond calls are not timer noise."""
    _block(fn())
    t0 = time.perf_counter()
    _block(fn())
    one = max(time.perf_counter() - t0, 1e-7)
    inner = int(min(max_inner, max(1, np.ceil(min_time / one))))
    per = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            out = fn()
        _block(out)
        per.append((time.perf_counter() - t0) / inner)
    return statistics.median(per), per


def time_paired(fast, slow, *, repeats, min_time=0.02, max_inner=10_000):
    """Interleaved timing of two compiled calls: each repeat times `fast` (in a batch lasting
    ≥ `min_time`) and then `slow` (once), so that both see the same machine load. Returns the
    median seconds per call of each and the median of the per-repeat ratios slow/fast."""
    _block(fast())
    _block(slow())
    t0 = time.perf_counter()
    _block(fast())
    one = max(time.perf_counter() - t0, 1e-7)
    inner = int(min(max_inner, max(1, np.ceil(min_time / one))))
    tf, ts = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            out = fast()
        _block(out)
        tf.append((time.perf_counter() - t0) / inner)
        t0 = time.perf_counter()
        _block(slow())
        ts.append(time.perf_counter() - t0)
    ratios = [b / a for a, b in zip(tf, ts, strict=True)]
    return statistics.median(tf), statistics.median(ts), statistics.median(ratios)


def compile_timed(jitted, *args):
    """(compiled, seconds to trace + lower + compile)."""
    t0 = time.perf_counter()
    compiled = jitted.lower(*args).compile()
    return compiled, time.perf_counter() - t0


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def lemon(grid):
    return LemonBoreBearing(**GEOM, preload=0.5, grid=grid)


# --------------------------------------------------------------------------- 1. separable vs dense


def bench_separable_vs_reference(repeats):
    b = lemon((16, 64))
    args = tuple(jnp.asarray(s) for s in STATE) + (jnp.asarray(OMEGA),)
    sep = jax.jit(lambda b, *a: jnp.stack(b.force(*a)))
    ref = jax.jit(lambda b, *a: jnp.stack(b.force(*a, solver="reference")))
    _, sep_compile = compile_timed(sep, b, *args)
    _, ref_compile = compile_timed(ref, b, *args)
    # Timed through the jitted functions (jax's C++ dispatch, as every analysis calls them), not
    # the AOT `Compiled` objects, whose Python-side call adds ~50 µs per call.
    f_sep = np.asarray(sep(b, *args))
    f_ref = np.asarray(ref(b, *args))
    t_sep, t_ref, ratio = time_paired(lambda: sep(b, *args), lambda: ref(b, *args), repeats=repeats)
    # Per evaluation inside one compiled program (a jitted `lax.map` over distinct states, as in
    # a transient, a scan or a Newton loop): the computation without per-call dispatch.
    k_sep, k_ref = 256, 4
    xs_sep = jnp.linspace(0.10, 0.20, k_sep) * C
    xs_ref = jnp.linspace(0.10, 0.20, k_ref) * C
    rest = args[1:]

    def looped(solver):
        def run(b, xs, *rest):
            return jax.lax.map(lambda x: jnp.stack(b.force(x, *rest, solver=solver)), xs)

        return jax.jit(run)

    sep_l, ref_l = looped("separable"), looped("reference")
    _block(sep_l(b, xs_sep, *rest))
    _block(ref_l(b, xs_ref, *rest))
    t_sep_l, t_ref_l, ratio_l = time_paired(
        lambda: sep_l(b, xs_sep, *rest), lambda: ref_l(b, xs_ref, *rest), repeats=repeats
    )
    return dict(
        bearing="LemonBoreBearing(preload=0.5), grid=(16, 64)",
        state=dict(x=STATE[0], y=STATE[1], vx=STATE[2], vy=STATE[3], omega=OMEGA),
        force_separable=f_sep.tolist(),
        force_reference=f_ref.tolist(),
        rel_diff=rel(f_sep, f_ref),
        separable_s=t_sep,
        reference_s=t_ref,
        speedup=ratio,  # median of per-repeat ratios (interleaved), not the ratio of medians
        in_loop=dict(
            separable_s=t_sep_l / k_sep,
            reference_s=t_ref_l / k_ref,
            speedup=ratio_l * k_sep / k_ref,  # per state; median of per-repeat ratios
            states=dict(separable=k_sep, reference=k_ref),
        ),
        target=500.0,
        compile_s=dict(separable=sep_compile, reference=ref_compile),
    )


# ----------------------------------------------------------------- 2. force + coefficients


def force_and_coefficients_fn():
    """One jitted function: (F, K, C) with K = −∂F/∂(x, y), C = −∂F/∂(vx, vy) by forward mode."""

    def f(b, s, omega):
        return jnp.stack(b.force(s[0], s[1], s[2], s[3], omega))

    def fkc(b, s, omega):
        F = f(b, s, omega)
        J = jax.jacfwd(f, argnums=1)(b, s, omega)
        return F, -J[:, :2], -J[:, 2:]

    return jax.jit(fkc)


def as_coeffs(K, Cm):
    K, Cm = np.asarray(K), np.asarray(Cm)
    return dict(
        kxx=K[0, 0],
        kxy=K[0, 1],
        kyx=K[1, 0],
        kyy=K[1, 1],
        cxx=Cm[0, 0],
        cxy=Cm[0, 1],
        cyx=Cm[1, 0],
        cyy=Cm[1, 1],
    )


def bench_rotorjax_fkc(b, repeats):
    fkc = force_and_coefficients_fn()
    s = jnp.asarray([EX * C, EY * C, 0.0, 0.0])
    om = jnp.asarray(OMEGA)
    _, comp = compile_timed(fkc, b, s, om)
    F, K, Cm = fkc(b, s, om)  # timed through the jitted function (C++ dispatch), as in section 1
    t, per = time_call(lambda: fkc(b, s, om), repeats=repeats)
    # Force alone, for the force-only comparison.
    fo = jax.jit(lambda b, *a: jnp.stack(b.force(*a)))
    _, fo_comp = compile_timed(fo, b, s[0], s[1], s[2], s[3], om)
    t_f, _ = time_call(lambda: fo(b, s[0], s[1], s[2], s[3], om), repeats=repeats)
    out = dict(
        force=np.asarray(F).tolist(),
        coefficients={k: float(v) for k, v in as_coeffs(K, Cm).items()},
        force_and_coefficients_s=t,
        force_s=t_f,
        compile_s=dict(force_and_coefficients=comp, force=fo_comp),
    )

    def retime():
        """Time F+K+C again (after ROSS ran) and pool the repeats: both sides of the ratio then
        span the same stretch of machine load."""
        _, per2 = time_call(lambda: fkc(b, s, om), repeats=repeats)
        out["force_and_coefficients_s"] = statistics.median(per + per2)
        out["force_and_coefficients_s_before_after"] = [t, statistics.median(per2)]

    return out, retime


def run_peer(env, mode, params, timeout=600):
    py = ENVS / env / "bin" / "python"
    if not py.exists():
        return None, f"{py} not found: build it with `bash benchmarks/setup_ross.sh {env}`"
    try:
        proc = subprocess.run(
            [str(py), str(PEER), mode, json.dumps(params)],
            capture_output=True,
            text=True,
            timeout=timeout,
            cwd=str(HERE),
        )
    except subprocess.TimeoutExpired:
        return None, f"ross_peer.py {mode} timed out after {timeout} s"
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith("ROSS_PEER_JSON "):
            return json.loads(line[len("ROSS_PEER_JSON ") :]), None
    tail = (proc.stderr or proc.stdout)[-2000:]
    return None, f"ross_peer.py {mode} failed (exit {proc.returncode}):\n{tail}"


def compare(rj, ross):
    out = dict(
        force_ratio_ross_over_rotorjax=float(
            np.linalg.norm(ross["force"]) / np.linalg.norm(rj["force"])
        ),
        force_rel_diff=rel(ross["force"], rj["force"]),
        coefficient_ratio_ross_over_rotorjax={
            k: (
                ross["coefficients"][k] / rj["coefficients"][k]
                if rj["coefficients"][k] != 0
                else None
            )
            for k in COEFFS
        },
    )
    return out


def bench_vs_ross31(repeats, ross_repeats):
    b = PlainBearing(**GEOM, grooves=(0.0, np.pi), groove_width=np.deg2rad(20.0), grid=(40, 120))
    rj, retime = bench_rotorjax_fkc(b, repeats)
    res = dict(
        bearing="two-axial-groove plain bearing: lands 10°–170° and 190°–350°, L/D = 0.5",
        position_over_c=[EX, EY],
        omega=OMEGA,
        boundary_conditions="rotorjax: Gümbel (half-Sommerfeld, p⁺ of the full solution); "
        "ROSS 3.1: Reynolds / Swift–Stieber "
        "(p clamped at the cavitation pressure inside the solve)",
        rotorjax=dict(api="PlainBearing(grooves=(0, π), groove_width=20°, grid=(40, 120))", **rj),
    )
    params = dict(
        **GEOM,
        omega=OMEGA,
        ex=EX,
        ey=EY,
        n_pads=2,
        pad_arc_deg=160.0,
        nx=120,
        nz=40,
        repeats=ross_repeats,
    )
    # Like for like: the same bearing with the Swift–Stieber condition (cavitation="reynolds").
    b_rey = PlainBearing(
        **GEOM,
        grooves=(0.0, np.pi),
        groove_width=np.deg2rad(20.0),
        grid=(40, 120),
        cavitation="reynolds",
    )
    rj_rey, retime_rey = bench_rotorjax_fkc(b_rey, repeats)
    res["rotorjax_reynolds"] = dict(api="the same, cavitation='reynolds'", **rj_rey)
    # ROSS's film at this state: ROSS zeroes the upper land (10°–170°), whose thinnest film is at
    # its leading edge (its `full_cavitate` rule), where Swift–Stieber re-pressurises the land's
    # converging half. The like-for-like rotorjax film is the loaded land alone. Untimed.
    b_land = PartialArcBearing(
        **GEOM,
        pads=(np.deg2rad(190.0), np.deg2rad(350.0)),
        grid=(40, 120),
        cavitation="reynolds",
    )
    F_l, K_l, C_l = force_and_coefficients_fn()(
        b_land, jnp.asarray([EX * C, EY * C, 0.0, 0.0]), jnp.asarray(OMEGA)
    )
    rj_land = dict(
        api="PartialArcBearing(pads=(190°, 350°), grid=(40, 120), cavitation='reynolds')",
        force=np.asarray(F_l).tolist(),
        coefficients={k: float(v) for k, v in as_coeffs(K_l, C_l).items()},
    )
    res["rotorjax_reynolds_loaded_land"] = rj_land
    ross, err = run_peer("ross31", "plainjournal", params)
    retime()
    retime_rey()
    if ross is None:
        res["skipped"] = err
        return res
    ross["force_and_coefficients_median_s"] = statistics.median(ross["force_and_coefficients_s"])
    res["ross"] = ross
    res["speedup"] = ross["force_and_coefficients_median_s"] / rj["force_and_coefficients_s"]
    res["target"] = 1000.0
    res["agreement"] = compare(rj, ross)
    res["speedup_reynolds"] = (
        ross["force_and_coefficients_median_s"] / rj_rey["force_and_coefficients_s"]
    )
    res["target_reynolds"] = 300.0
    res["agreement_reynolds"] = compare(rj_rey, ross)
    res["agreement_reynolds_loaded_land"] = compare(rj_land, ross)
    return res


def bench_vs_fluidflow(repeats, ross_repeats):
    b = PlainBearing(**GEOM, grid=(40, 120))
    rj, retime = bench_rotorjax_fkc(b, repeats)
    res = dict(
        bearing="plain 360° bearing, no grooves, L/D = 0.5",
        position_over_c=[EX, EY],
        omega=OMEGA,
        boundary_conditions="both Gümbel (half-Sommerfeld); FluidFlow clips the nodal pressure, "
        "rotorjax integrates p⁺ with the sub-cell zero crossing",
        rotorjax=dict(api="PlainBearing(grid=(40, 120))", **rj),
    )
    params = dict(**GEOM, omega=OMEGA, ex=EX, ey=EY, nz=41, ntheta=121, repeats=ross_repeats)
    ross, err = run_peer("ross23", "fluidflow", params)
    retime()
    if ross is None:
        res["skipped"] = err
        return res
    ross["force_and_coefficients_median_s"] = statistics.median(ross["force_and_coefficients_s"])
    ross["force_median_s"] = statistics.median(ross["force_s"])
    res["ross"] = ross
    res["speedup"] = ross["force_and_coefficients_median_s"] / rj["force_and_coefficients_s"]
    res["speedup_force_only"] = ross["force_median_s"] / rj["force_s"]
    res["agreement"] = compare(rj, ross)
    return res


# --------------------------------------------------------------------------- 3. throughput


def random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    r = 0.6 * np.sqrt(rng.uniform(0.0, 1.0, n))  # |e| < 0.6 c_b: inside both lobes at m = 0.5
    a = rng.uniform(0.0, 2.0 * np.pi, n)
    v = 0.1 * C * OMEGA * rng.standard_normal((n, 2))
    return tuple(jnp.asarray(z) for z in (r * np.cos(a) * C, r * np.sin(a) * C, v[:, 0], v[:, 1]))


def bench_throughput(n_batch, n_loop, repeats):
    b = lemon((16, 64))
    xs = random_states(n_batch)
    om = jnp.asarray(OMEGA)
    batched = jax.jit(
        lambda b, x, y, vx, vy, om: jnp.stack(
            jax.vmap(lambda *s: jnp.stack(b.force(*s, om)))(x, y, vx, vy)
        )
    )
    _, b_comp = compile_timed(batched, b, *xs, om)
    single = jax.jit(lambda b, *a: jnp.stack(b.force(*a)))
    _, s_comp = compile_timed(single, b, xs[0][0], xs[1][0], xs[2][0], xs[3][0], om)
    sub = [tuple(z[i] for z in xs) for i in range(n_loop)]

    def loop():
        return [single(b, *s, om) for s in sub]

    # Interleaved: the loop (per evaluation) against the batch (per evaluation).
    t_loop, t_batch, batch_over_loop = time_paired(
        loop, lambda: batched(b, *xs, om), repeats=repeats, min_time=0.0
    )
    # The loop gives the same forces as the batch.
    diff = rel(np.stack([np.asarray(f) for f in loop()]), np.asarray(batched(b, *xs, om))[:n_loop])
    return dict(
        bearing="LemonBoreBearing(preload=0.5), grid=(16, 64)",
        batch=n_batch,
        loop_subset=n_loop,
        vmap_batch_s=t_batch,
        vmap_evals_per_s=n_batch / t_batch,
        loop_evals_per_s=n_loop / t_loop,
        # (evals/s of the batch) / (evals/s of the loop), median over interleaved repeats.
        speedup=n_batch / (n_loop * batch_over_loop),
        loop_vs_batch_rel_diff=diff,
        compile_s=dict(vmap=b_comp, single=s_comp),
    )


# --------------------------------------------------------------------------- 4. the kernel


def time_round_robin(fns, *, repeats, min_time=0.02, max_inner=10_000):
    """Median seconds per call of each compiled call in `fns` (a dict), timed in turn within every
    repeat so that all see the same machine load; also the per-repeat ratios to the first."""
    inner = {}
    for k, fn in fns.items():
        _block(fn())
        t0 = time.perf_counter()
        _block(fn())
        one = max(time.perf_counter() - t0, 1e-7)
        inner[k] = int(min(max_inner, max(1, np.ceil(min_time / one))))
    per = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            for _ in range(inner[k]):
                out = fn()
            _block(out)
            per[k].append((time.perf_counter() - t0) / inner[k])
    return {k: statistics.median(v) for k, v in per.items()}, per


def bench_kernel(repeats, n_batch=1000):
    b = lemon((16, 64))
    om = jnp.asarray(OMEGA)
    xs = jnp.stack(random_states(n_batch, seed=1), axis=1)  # (n_batch, 4)
    s1 = jnp.asarray(STATE)
    fns, out = {}, dict(bearing="LemonBoreBearing(preload=0.5), grid=(16, 64)", batch=n_batch)
    compile_s = {}
    for kernel, solver in (("library", "separable_library"), ("thomas", "separable")):

        def f(b, s, om, solver=solver):
            return jnp.stack(b.force(s[0], s[1], s[2], s[3], om, solver=solver))

        jobs = dict(
            vmap=(jax.jit(jax.vmap(f, in_axes=(None, 0, None))), xs),
            lax_map=(jax.jit(lambda b, xs, om, f=f: jax.lax.map(lambda s: f(b, s, om), xs)), xs),
            force=(jax.jit(f), s1),
            force_4_tangents=(
                jax.jit(lambda b, s, om, f=f: (f(b, s, om), jax.jacfwd(f, 1)(b, s, om))),
                s1,
            ),
            lax_map_4_tangents=(
                jax.jit(
                    lambda b, xs, om, f=f: jax.lax.map(
                        lambda s: (f(b, s, om), jax.jacfwd(f, 1)(b, s, om)), xs
                    )
                ),
                xs[:256],
            ),
        )
        for job, (fn, arg) in jobs.items():
            _, compile_s[f"{job}_{kernel}"] = compile_timed(fn, b, arg, om)
            fns[f"{job}_{kernel}"] = functools.partial(fn, b, arg, om)
    # The two kernels give the same forces.
    out["batch_rel_diff"] = rel(fns["vmap_thomas"](), fns["vmap_library"]())
    t, per = time_round_robin(fns, repeats=repeats)
    for kernel in ("library", "thomas"):
        out[kernel] = dict(
            vmap_per_state_s=t[f"vmap_{kernel}"] / n_batch,
            lax_map_per_state_s=t[f"lax_map_{kernel}"] / n_batch,
            force_s=t[f"force_{kernel}"],
            force_4_tangents_s=t[f"force_4_tangents_{kernel}"],
            lax_map_4_tangents_per_state_s=t[f"lax_map_4_tangents_{kernel}"] / 256,
            lax_map_tangents_over_force=statistics.median(
                a / 256 / (b_ / n_batch)
                for a, b_ in zip(
                    per[f"lax_map_4_tangents_{kernel}"], per[f"lax_map_{kernel}"], strict=True
                )
            ),
            tangents_over_force=statistics.median(
                a / b_
                for a, b_ in zip(
                    per[f"force_4_tangents_{kernel}"], per[f"force_{kernel}"], strict=True
                )
            ),
        )

    def speedup(job):
        return statistics.median(
            a / b_ for a, b_ in zip(per[f"{job}_library"], per[f"{job}_thomas"], strict=True)
        )

    out["speedup_library_over_thomas"] = {job: speedup(job) for job in jobs}
    out["compile_s"] = compile_s
    out["repeats"] = repeats
    return out


def kernel_table(k):
    rows = [("4  kernel, lemon 16×64", "library (gtsv)", "thomas", "library / thomas")]
    sp = k["speedup_library_over_thomas"]
    for key, job, label in (
        ("vmap_per_state_s", "vmap", f"force per state, vmap of {k['batch']}"),
        ("lax_map_per_state_s", "lax_map", f"force per state, lax.map of {k['batch']}"),
        ("force_s", "force", "force, one state (jitted call)"),
        ("force_4_tangents_s", "force_4_tangents", "F + 4 tangents (jacfwd), one state"),
        ("lax_map_4_tangents_per_state_s", "lax_map_4_tangents", "F + 4 tangents, lax.map of 256"),
    ):
        rows.append(
            (f"4  {label}", fmt_t(k["library"][key]), fmt_t(k["thomas"][key]), fmt_x(sp[job]))
        )
    for key, label in (
        ("tangents_over_force", "4  (F + 4 tangents) / F, one jitted call each"),
        ("lax_map_tangents_over_force", "4  (F + 4 tangents) / F, per state in lax.map"),
    ):
        rows.append((label, fmt_x(k["library"][key]), fmt_x(k["thomas"][key]), ""))
    w = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = [f"{r[0]:<{w[0]}}  {r[1]:>{w[1]}}  {r[2]:>{w[2]}}  {r[3]:>{w[3]}}" for r in rows]
    lines.append(f"   batch forces: thomas vs library rel diff {k['batch_rel_diff']:.1e}")
    return "\n".join(lines)


# --------------------------------------------------------------------------- report


def fmt_t(s):
    if s is None:
        return "-"
    if s < 1e-3:
        return f"{s * 1e6:.1f} µs"
    if s < 1:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def fmt_x(r):
    return f"{r:.1f}×" if r < 10 else f"{r:.0f}×"


def fmt_f(f):
    return "(" + ", ".join(f"{v:.1f}" for v in f) + ") N"


def table(res):
    rows = []
    one = res["separable_vs_reference"]
    rows.append(("1  separable force, lemon 16×64", fmt_t(one["separable_s"]), "", ""))
    rows.append(("1  dense reference (lineax LU)", fmt_t(one["reference_s"]), "", ""))
    rows.append(
        (
            "1  speedup separable / reference",
            fmt_x(one["speedup"]),
            f"≥ {one['target']:.0f}×  {'OK' if one['speedup'] >= one['target'] else 'MISSED'}",
            f"rel diff {one['rel_diff']:.1e}",
        )
    )
    il = one["in_loop"]
    rows.append(("1b separable, per state in a jitted lax.map", fmt_t(il["separable_s"]), "", ""))
    rows.append(("1b dense reference, per state in lax.map", fmt_t(il["reference_s"]), "", ""))
    rows.append(
        (
            "1b speedup in the loop",
            fmt_x(il["speedup"]),
            f"≥ {one['target']:.0f}×  {'OK' if il['speedup'] >= one['target'] else 'MISSED'}",
            "no per-call dispatch",
        )
    )
    for key, label in (
        ("vs_ross31_plainjournal", "ROSS 3.1 PlainJournal"),
        ("vs_ross23_fluidflow", "ROSS 2.3 FluidFlow"),
    ):
        r = res[key]
        rows.append(
            (
                f"2  rotorjax F+K+C, 40×120 ({label} case)",
                fmt_t(r["rotorjax"]["force_and_coefficients_s"]),
                "",
                fmt_f(r["rotorjax"]["force"]),
            )
        )
        if "skipped" in r:
            rows.append((f"2  {label}", "skipped", "", r["skipped"].splitlines()[0]))
            continue
        ross = r["ross"]
        rows.append(
            (
                f"2  {label} F+K+C",
                fmt_t(ross["force_and_coefficients_median_s"]),
                "",
                fmt_f(ross["force"]),
            )
        )
        tgt = r.get("target")
        rows.append(
            (
                f"2  speedup vs {label}",
                fmt_x(r["speedup"]),
                (f"≥ {tgt:.0f}×  {'OK' if r['speedup'] >= tgt else 'MISSED'}" if tgt else ""),
                f"|F| ROSS/rotorjax {r['agreement']['force_ratio_ross_over_rotorjax']:.2f}",
            )
        )
        if "speedup_force_only" in r:
            rows.append(
                (
                    f"2  speedup vs {label}, force only",
                    fmt_x(r["speedup_force_only"]),
                    "",
                    f"{fmt_t(ross['force_median_s'])} vs {fmt_t(r['rotorjax']['force_s'])}",
                )
            )
        for agree, which in (
            ("agreement", ""),
            ("agreement_reynolds", ", rotorjax Reynolds"),
            ("agreement_reynolds_loaded_land", ", rotorjax Reynolds, loaded land"),
        ):
            if agree not in r:
                continue
            cr = r[agree]["coefficient_ratio_ross_over_rotorjax"]
            rows.append(
                (
                    f"2  ROSS/rotorjax{which}",
                    "",
                    "",
                    f"|F| {r[agree]['force_ratio_ross_over_rotorjax']:.3f} "
                    + " ".join(f"{k}={v:.3f}" for k, v in cr.items() if v is not None),
                )
            )
    t = res["throughput"]
    rows.append(
        (
            f"3  vmap batch of {t['batch']}",
            f"{t['vmap_evals_per_s']:.3g} evals/s",
            "",
            fmt_t(t["vmap_batch_s"]) + " per batch",
        )
    )
    rows.append(
        (
            f"3  Python loop of jitted force ({t['loop_subset']})",
            f"{t['loop_evals_per_s']:.3g} evals/s",
            "",
            "",
        )
    )
    rows.append(
        (
            "3  speedup vmap / loop",
            fmt_x(t["speedup"]),
            "",
            f"rel diff {t['loop_vs_batch_rel_diff']:.1e}",
        )
    )
    w = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = [f"{r[0]:<{w[0]}}  {r[1]:>{w[1]}}  {r[2]:<{w[2]}}  {r[3]}" for r in rows]
    r31 = res["vs_ross31_plainjournal"]
    comp = [
        f"compile (excluded above): separable {fmt_t(one['compile_s']['separable'])}, "
        f"reference {fmt_t(one['compile_s']['reference'])}, "
        f"F+K+C {fmt_t(r31['rotorjax']['compile_s']['force_and_coefficients'])}, "
        f"vmap {fmt_t(t['compile_s']['vmap'])}"
    ]
    if "ross" in r31:
        comp.append(
            "ROSS 3.1 first construction (numba load/compile, excluded): "
            f"{fmt_t(r31['ross']['first_call_s'])}"
        )
    comp.append(
        "boundary conditions: rotorjax Gümbel; ROSS 3.1 PlainJournal Reynolds/Swift–Stieber; "
        "ROSS 2.3 FluidFlow Gümbel (nodal clip)"
    )
    return "\n".join(lines + [""] + comp)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and a smaller loop")
    ap.add_argument("--no-ross", action="store_true", help="skip the ROSS comparisons")
    ap.add_argument("--kernel", action="store_true", help="run part 4 (the kernel) alone")
    ap.add_argument("--out", type=Path, default=OUT)
    a = ap.parse_args(argv)
    repeats = 5 if a.quick else 15
    ross_repeats = 1 if a.quick else 3
    t_start = time.perf_counter()
    res = dict(
        quick=a.quick,
        machine=dict(
            platform=platform.platform(),
            python=sys.version.split()[0],
            cpus=os.cpu_count(),
            jax=jax.__version__,
            device=str(jax.devices()[0]),
        ),
    )
    if a.kernel:
        print("4/4 tridiagonal kernel: thomas vs library ...", flush=True)
        res["kernel"] = bench_kernel(repeats)
        res["wall_s"] = time.perf_counter() - t_start
        out = a.out.with_name("bearing_kernel.json") if a.out == OUT else a.out
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(res, indent=2, default=float))
        print()
        print(kernel_table(res["kernel"]))
        print(f"\nwall {res['wall_s']:.0f} s; wrote {out}")
        return 0
    print("1/4 separable vs dense reference ...", flush=True)
    res["separable_vs_reference"] = bench_separable_vs_reference(repeats)
    print("2/4 force + coefficients vs ROSS ...", flush=True)
    if a.no_ross:
        global run_peer
        run_peer = lambda *args, **kw: (None, "--no-ross")  # noqa: E731
    res["vs_ross31_plainjournal"] = bench_vs_ross31(repeats, 2 if a.quick else 5)
    res["vs_ross23_fluidflow"] = bench_vs_fluidflow(repeats, ross_repeats)
    for k in ("vs_ross31_plainjournal", "vs_ross23_fluidflow"):
        if "skipped" in res[k]:
            print(f"   skipped {k}: {res[k]['skipped']}", flush=True)
    print("3/4 vmap throughput ...", flush=True)
    res["throughput"] = bench_throughput(10_000, 100 if a.quick else 500, 3 if a.quick else 7)
    print("4/4 tridiagonal kernel: thomas vs library ...", flush=True)
    res["kernel"] = bench_kernel(repeats)
    res["wall_s"] = time.perf_counter() - t_start
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(res, indent=2, default=float))
    print()
    print(table(res))
    print()
    print(kernel_table(res["kernel"]))
    print(f"\nwall {res['wall_s']:.0f} s; wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
