"""Hopf coefficients: route 1 (Kuznetsov, nested jvp) vs route 2 (the paper's Appendix 2 with
autodiff tensors) vs the paper's method (Appendix 2 with 1e-6 central finite differences).

Two models: the Jeffcott rotor on lemon-bore bearings (K̄ = 5, Γ = 0.1, preload 0.5, n = 8) and a
larger rotor, the paper's rotor class 4 (generator, TTMM, two lemon-bore bearings on pedestals,
n = 96) from `rotorjax.presets.rotor_class(4)`, both on (8, 32) Reynolds grids. The Hopf point
(q*, Ω_th) comes from `rotorjax.analysis.threshold_speed` (not timed); then each method computes
c1 there. Timings are medians over interleaved rounds (each round times every method in turn, a
cheap one several times), compile excluded (reported apart); ratios are measured in the same run.
Accuracy is |c1 − c1_route1|/|c1_route1| in Kuznetsov normalisation (|q| = 1).

The finite-difference (FD) method is written here, as the paper describes it: J and the second
and third derivatives of F = P⁻¹ f(q* + P y) by central differences (nested for the higher ones)
with step h in the coordinates (h = 1e-6, the paper's), P from `numpy.linalg.eig`, then Eqs.
23–36. Two FD implementations are timed: "FD loop" evaluates f one point at a time (a jitted f
called from Python, as a MATLAB-style code would) and "FD batched" evaluates all the points in one
`jax.vmap` call (the best case for FD). A better-balanced step (5e-4·c_b, from the Jeffcott study
in tests/test_hopf.py) is reported for accuracy.

    .venv/bin/python benchmarks/bench_hopf.py            # full
    .venv/bin/python benchmarks/bench_hopf.py --quick    # fewer rounds, Jeffcott + class 4
    .venv/bin/python benchmarks/bench_hopf.py --xla-defaults   # XLA's default optimisation
    .venv/bin/python benchmarks/bench_hopf.py --threads 2      # a 2-thread XLA CPU pool

XLA's CPU pool has one thread by default, as this script sets it (`NPROC=1` where unset, by
`apply_safe_cpu_flags`; see rotorjax/_xla.py), so that figures compare with earlier runs.
`--threads 2` gives every method, the batched FD included, both cores of a 2-core host.

Output: a table on stdout and benchmarks/out/hopf.json.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import platform
import sys
import time
from pathlib import Path

# XLA's CPU pool size (`--threads N` or `--threads=N`), read once when JAX starts its backend.
for _i, _arg in enumerate(sys.argv):
    if _arg == "--threads" and _i + 1 < len(sys.argv):
        os.environ["NPROC"] = sys.argv[_i + 1]
    elif _arg.startswith("--threads="):
        os.environ["NPROC"] = _arg.split("=", 1)[1]

from rotorjax._xla import apply_fast_compile_flags, apply_safe_cpu_flags  # noqa: E402

# Before JAX starts: the gtsv deadlock guard (the 96-state class-4 model hung without it) and the
# fast-compile flags that the CLI and the tests run with (--xla-defaults: XLA's defaults, as a plain
# library script gets them; compile is not timed either way).
apply_safe_cpu_flags()
if "--xla-defaults" not in sys.argv:
    apply_fast_compile_flags()

import equinox as eqx  # noqa: E402
import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from rotorjax.analysis import hopf_coefficients, hopf_coefficients_hassard, threshold_speed  # noqa: E402
from rotorjax.analysis._hopf import _field, _field_jacobian, system_pairs  # noqa: E402
from rotorjax.presets import jeffcott_from_groups  # noqa: E402

try:
    from rotorjax.presets import rotor_class  # noqa: E402
except ImportError:  # not exported yet
    from rotorjax.presets._rotor_classes import rotor_class  # noqa: E402

OUT = Path(__file__).resolve().parent / "out"
GRID = (8, 32)


# --------------------------------------------------------------------------------------------------
# The paper's FD method (Appendix 2, Eqs. 22–36)
# --------------------------------------------------------------------------------------------------


class FDAppendix2:
    """Appendix 2 with central finite differences of step h. `evaluate` is either a Python loop
    of a jitted f (one point per call) or one vmapped batch over all points. f takes the system as
    a jit argument, `f(q, args)` (measured: a system closed over as constants evaluates slower),
    and the points are built with numpy array operations, so the batched form is FD's best case."""

    # nested central differences of F = P⁻¹ f(x0 + P y) (Eqs. 25–35 need only these)
    THIRD = ((0, 0, 0), (0, 1, 1), (0, 0, 1), (1, 1, 1))

    def __init__(self, f, x0, args, batched):
        self.x0 = np.asarray(x0)
        self.n = self.x0.size
        self.args = args
        self.fj = jax.jit(f)
        self.fb = jax.jit(jax.vmap(f, in_axes=(0, None)))
        self.batched = batched

    def _eval(self, pts):
        if self.batched:
            return np.asarray(self.fb(jnp.asarray(pts), self.args))
        return np.stack([np.asarray(self.fj(jnp.asarray(p), self.args)) for p in pts])

    def warm(self, n_points):
        self.fj(jnp.asarray(self.x0), self.args).block_until_ready()
        for m in (2 * self.n, n_points - 2 * self.n):
            self.fb(jnp.zeros((m, self.n)) + self.x0, self.args).block_until_ready()

    def n_points(self):
        n = self.n
        return 2 * n + 4 * (2 * n) + 8 * len(self.THIRD)

    @staticmethod
    def _stencil(index, h):
        """Offsets y (tuples × 2^k × n) and weights (tuples × 2^k) of the nested central
        differences ∂^k F/∂y_i∂y_j… for each index tuple (rows of `index`, shape (tuples, k))."""
        index = np.asarray(index)
        t, k = index.shape
        signs = np.asarray(list(itertools.product((1.0, -1.0), repeat=k)))  # (2^k, k)
        return signs, np.prod(signs, axis=1)[None, :].repeat(t, 0) / (2 * h) ** k

    def c1(self, h):
        n, x0 = self.n, self.x0
        # J by central differences in q (Eq. 22)
        E = np.eye(n) * h
        vals = self._eval(np.concatenate([x0 + E, x0 - E]))
        J = (vals[:n] - vals[n:]).T / (2 * h)
        # P (Eq. 23): v[0] = 1, real bases for the other eigenvalues, ordered by Re λ
        lam, V = np.linalg.eig(J)
        key = np.where(lam.imag > 0, np.abs(lam.real), np.inf)
        c = int(np.argmin(key))
        dist = np.abs(lam - np.conj(lam[c]))
        dist[c] = np.inf
        partner = int(np.argmin(dist))
        v = V[:, c] / V[0, c]
        others = [k for k in np.argsort(-lam.real, kind="stable") if k not in (c, partner)]
        cols = [v.real, -v.imag] + [
            V[:, k].real if lam[k].imag >= 0 else V[:, k].imag for k in others
        ]
        P = np.stack(cols, axis=1)
        Pinv = np.linalg.inv(P)
        JY = Pinv @ J @ P  # Eq. 24
        w0, D = JY[1, 0], JY[2:, 2:]
        # second derivatives ∂²F/∂y_i∂y_j for i ∈ {0, 1} and every j, and four third ones
        index2 = np.stack([np.repeat([0, 1], n), np.tile(np.arange(n), 2)], axis=1)
        index3 = np.asarray(self.THIRD)
        blocks = []
        for index in (index2, index3):
            signs, wts = self._stencil(index, h)
            Y = np.zeros((len(index), len(signs), n))
            rows = np.arange(len(index))[:, None]
            corners = np.arange(len(signs))[None, :]
            for m in range(index.shape[1]):  # y[i] += s·h, one index of the tuple at a time
                Y[rows, corners, index[:, m : m + 1]] += signs[None, :, m] * h
            blocks.append((Y, wts))
        Y_all = np.concatenate([Y.reshape(-1, n) for Y, _ in blocks])
        vals = self._eval(x0 + Y_all @ P.T) @ Pinv.T
        n2 = blocks[0][0].shape[0] * blocks[0][0].shape[1]
        d2 = np.einsum("tc,tcn->tn", blocks[0][1], vals[:n2].reshape(2 * n, 4, n))
        d3 = np.einsum("tc,tcn->tn", blocks[1][1], vals[n2:].reshape(len(index3), 8, n))
        d = {(int(i), int(j)): d2[m] for m, (i, j) in enumerate(index2)}
        d.update({idx: d3[m] for m, idx in enumerate(self.THIRD)})
        F1 = lambda i, j: d[(i, j)][0]
        F2 = lambda i, j: d[(i, j)][1]
        g11 = 0.25 * (F1(0, 0) + F1(1, 1) + 1j * (F2(0, 0) + F2(1, 1)))
        g02 = 0.25 * (
            F1(0, 0) - F1(1, 1) - 2 * F2(0, 1) + 1j * (F2(0, 0) - F2(1, 1) + 2 * F1(0, 1))
        )
        g20 = 0.25 * (
            F1(0, 0) - F1(1, 1) + 2 * F2(0, 1) + 1j * (F2(0, 0) - F2(1, 1) - 2 * F1(0, 1))
        )
        T = lambda *ix: d[ix]
        G21 = 0.125 * (
            T(0, 0, 0)[0]
            + T(0, 1, 1)[0]
            + T(0, 0, 1)[1]
            + T(1, 1, 1)[1]
            + 1j * (T(0, 0, 0)[1] + T(0, 1, 1)[1] - T(0, 0, 1)[0] - T(1, 1, 1)[0])
        )
        h11 = 0.25 * (d[(0, 0)][2:] + d[(1, 1)][2:])
        h20 = 0.25 * (d[(0, 0)][2:] - d[(1, 1)][2:] - 2j * d[(0, 1)][2:])
        w11 = -np.linalg.solve(D, h11)
        w20 = -np.linalg.solve(D - 2j * w0 * np.eye(n - 2), h20)
        A1 = np.array([d[(0, k)][0] for k in range(2, n)])  # ∂²F1/∂y1∂yk
        B1 = np.array([d[(1, k)][0] for k in range(2, n)])  # ∂²F1/∂y2∂yk
        A2 = np.array([d[(0, k)][1] for k in range(2, n)])
        B2 = np.array([d[(1, k)][1] for k in range(2, n)])
        G110 = 0.5 * (A1 + B2 + 1j * (A2 - B1))
        G101 = 0.5 * (A1 - B2 + 1j * (A2 + B1))
        g21 = G21 + np.sum(2 * G110 * w11 + G101 * w20)
        c1 = 1j / (2 * w0) * (g20 * g11 - 2 * abs(g11) ** 2 - abs(g02) ** 2 / 3) + g21 / 2
        return c1 / np.linalg.norm(v / 2) ** 2


# --------------------------------------------------------------------------------------------------
# timing helpers
# --------------------------------------------------------------------------------------------------


def _interleaved_times(fns, rounds):
    """Median time [s] and interquartile range of each function in `fns` (name → fn), measured in
    `rounds` interleaved rounds: every round times each function in turn, so a change in the
    machine's load during the run reaches all methods alike and the ratios stay fair. Within a
    round a cheap function is called several times (about 50 ms of calls, at most 10), so that its
    median rests on as many samples as the timer's resolution and the noise need."""
    inner = {}
    for key, fn in fns.items():
        ts = []
        for _ in range(3):  # the fastest of three calls sets the count (one call can be disturbed)
            t = time.perf_counter()
            jax.block_until_ready(fn())
            ts.append(time.perf_counter() - t)
        inner[key] = int(np.clip(round(0.05 / max(min(ts), 1e-6)), 1, 10))
    samples = {key: [] for key in fns}
    for _ in range(rounds):
        for key, fn in fns.items():
            for _ in range(inner[key]):
                t = time.perf_counter()
                jax.block_until_ready(fn())
                samples[key].append(time.perf_counter() - t)
    out = {}
    for key, ts in samples.items():
        q1, med, q3 = np.percentile(ts, [25, 50, 75])
        out[key] = dict(time_s=float(med), iqr_s=[float(q1), float(q3)], samples=len(ts))
    return out


def bench_model(name, system, omega_range, n_scan, rounds):
    print(f"\n== {name}: n = {system.index.n} states", flush=True)
    t = time.perf_counter()
    th = threshold_speed(system, omega_range, n_scan=n_scan)
    jax.block_until_ready(th.omega_th)
    print(
        f"   threshold: Ω_th = {float(th.omega_th):.3f} rad/s, ω0 = {float(th.omega0):.3f} rad/s "
        f"({time.perf_counter() - t:.1f} s incl. compile)",
        flush=True,
    )
    x0 = th.q
    args = (system.unchecked(), th.omega_th)
    c = float(np.min([float(b.clearance) for b in system.bearings]))

    # As `hopf` runs route 1: the system's J, and the half-size solves of its kinematic pairs.
    kw = dict(jacobian=_field_jacobian, kinematic_pairs=system_pairs(system))
    route1 = lambda: hopf_coefficients(_field, x0, args, omega0=th.omega0, **kw).c1
    pair = (1j * th.omega0, th.eigenvector)  # exact, as `hopf` passes it (no eig, no Newton)
    route1_pair = lambda: hopf_coefficients(_field, x0, args, eigenpair=pair, **kw).c1
    # The same inside one jitted function, as `hopf` runs it (its whole analysis is one
    # `eqx.filter_jit`): no per-call Python checks or second dispatch; all coefficients returned.
    in_jit = eqx.filter_jit(
        lambda a, x, pr: hopf_coefficients(_field, x, a, eigenpair=pr, throw=False, **kw)
    )
    route1_jit = lambda: in_jit(args, x0, pair).c1
    route2 = lambda: hopf_coefficients_hassard(_field, x0, args, omega0=th.omega0).kuznetsov().c1
    compile_s = {}
    for key, fn in [
        ("route 1", route1),
        ("route 1 (pair)", route1_pair),
        ("route 1 (pair, in jit)", route1_jit),
        ("route 2", route2),
    ]:
        t = time.perf_counter()
        jax.block_until_ready(fn())
        compile_s[key] = time.perf_counter() - t
    c1_ref = complex(route1())
    fd_loop = FDAppendix2(_field, x0, args, batched=False)
    fd_batch = FDAppendix2(_field, x0, args, batched=True)
    t = time.perf_counter()
    fd_loop.warm(fd_batch.n_points())
    fd_batch.warm(fd_batch.n_points())
    compile_s["FD (f, vmap f)"] = time.perf_counter() - t

    steps = {
        "FD batched, h = 1e-6 (paper)": (fd_batch, 1e-6),
        "FD loop, h = 1e-6 (paper)": (fd_loop, 1e-6),
        "FD batched, h = 5e-4 c_b": (fd_batch, 5e-4 * c),
    }
    fns = {
        "route 1 (Kuznetsov, jvp)": route1,
        "route 1, pair from threshold": route1_pair,
        "route 1, pair, inside jit (as hopf)": route1_jit,
        "route 2 (Appendix 2, autodiff)": route2,
    }
    fns.update({key: (lambda fd=fd, h=h: fd.c1(h)) for key, (fd, h) in steps.items()})
    rows = _interleaved_times(fns, rounds)
    for key, fn in fns.items():
        rows[key]["c1"] = complex(fn())
    t1 = rows["route 1 (Kuznetsov, jvp)"]["time_s"]
    print(
        f"   {'method':34s} {'median':>10s} {'÷ route 1':>10s} {'|Δc1|/|c1|':>11s}   c1 (Kuznetsov)"
    )
    for key, r in rows.items():
        r["ratio_to_route1"] = r["time_s"] / t1
        r["rel_error"] = abs(r["c1"] - c1_ref) / abs(c1_ref)
        q1, q3 = (1e3 * t for t in r["iqr_s"])
        print(
            f"   {key:34s} {r['time_s'] * 1e3:8.2f} ms {r['ratio_to_route1']:9.1f}× {r['rel_error']:11.2e}   "
            f"{r['c1']:.6e}   (quartiles {q1:.2f}–{q3:.2f} ms, {r['samples']} samples)"
        )
    t1g = rows["route 1, pair from threshold"]["time_s"]
    t1j = rows["route 1, pair, inside jit (as hopf)"]["time_s"]
    for key in ("FD batched, h = 1e-6 (paper)", "FD loop, h = 1e-6 (paper)"):
        t = rows[key]["time_s"]
        print(
            f"   {key} ÷ route 1: {t / t1:.1f}× (with eig), {t / t1g:.1f}× (pair from the "
            f"threshold, eager call), {t / t1j:.1f}× (pair, inside jit, as hopf() runs it)"
        )
    print("   compile: " + ", ".join(f"{k} {v:.1f} s" for k, v in compile_s.items()))
    print(f"   FD evaluations of f per c1: {fd_batch.n_points()}")
    for r in rows.values():
        r["c1"] = [r["c1"].real, r["c1"].imag]
    return dict(
        n=int(system.index.n),
        omega_th=float(th.omega_th),
        omega0=float(th.omega0),
        clearance=c,
        rows=rows,
        compile_s=compile_s,
        fd_points=fd_batch.n_points(),
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer rounds")
    ap.add_argument(
        "--xla-defaults",
        action="store_true",
        help="XLA's default optimisation (what a plain library script gets) instead of the "
        "fast-compile flags that the CLI and the tests apply",
    )
    ap.add_argument(
        "--segments",
        type=int,
        default=8,
        help="span segments of rotor class 4 (n = 8·(segments + 3) + 8 states; default 8: n = 96)",
    )
    ap.add_argument("--jeffcott-only", action="store_true", help="skip the larger rotor")
    ap.add_argument(
        "--threads",
        type=int,
        help="threads of XLA's CPU pool (sets NPROC; default: NPROC as exported, else 1, as "
        "`import rotorjax` sets it)",
    )
    a = ap.parse_args()
    rounds = 5 if a.quick else 15
    print(f"XLA CPU pool: NPROC = {os.environ.get('NPROC', '(unset)')} thread(s)")
    out = {}
    out["jeffcott"] = bench_model(
        "Jeffcott rotor, lemon bore (K̄ = 5, Γ = 0.1)",
        jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=GRID),
        (20.0, 20000.0),
        40,
        rounds,
    )
    if not a.jeffcott_only:
        out["rotor_class_4"] = bench_model(
            "rotor class 4 (generator, TTMM, lemon bores on pedestals)",
            rotor_class(4, grid=GRID, n_segments=a.segments),
            (20.0, 2000.0),
            24,
            rounds,
        )
    out["machine"] = dict(
        cpus=os.cpu_count(),
        platform=platform.platform(),
        jax=jax.__version__,
        device=str(jax.devices()[0]),
        xla_flags=os.environ.get("XLA_FLAGS", ""),
        nproc=os.environ.get("NPROC", ""),
    )
    OUT.mkdir(exist_ok=True)
    (OUT / "hopf.json").write_text(json.dumps(out, indent=2))
    print(f"\nwrote {OUT / 'hopf.json'}")


if __name__ == "__main__":
    main()
