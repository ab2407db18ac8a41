"""The paper's Figs. 6, 10, 11 and 12 regenerated with `rotorjax.analysis.sweep`, and its
qualitative claims checked against the engine.

    .venv/bin/python benchmarks/paper_figures.py                  # Jeffcott + all six classes
    .venv/bin/python benchmarks/paper_figures.py --quick          # coarse: few Γ, small grids
    .venv/bin/python benchmarks/paper_figures.py --jeffcott-only
    .venv/bin/python benchmarks/paper_figures.py --classes 1,4,5 --out /tmp/paper

Parts:

- **Fig. 6** (Jeffcott rotor, lemon bore, preload 0.5, rigid foundation): Ω̄_th against Γ and
  against S_o for several K̄, from `presets.jeffcott_from_groups`. Every (Γ, K̄) point goes
  through one sweep (one compiled program).
- **Figs. 10–11** (the six rotor classes, `presets.rotor_class`, Table 3 pedestals): Γ_1 = Γ_DE
  is varied through the viscosity shared by both bearings, exactly as `rotor_class(k,
  gamma_de=Γ_1)` does; Γ_2 = Γ_NDE follows. Line "1" is the DE bearing (Γ_1, S_o,1, Ω̄_th,1),
  line "2" the NDE bearing. The six classes share one pytree structure (the same TTMM layout), so
  `make_system` picks a class's numbers by a traced index from the six stacked models and one
  compiled program serves every class (checked against `rotor_class(k, gamma_de=...)` below).
- **Fig. 12**: the whirl ratio ω0/Ω_th against Γ_1 and S_o,1.

Ω ranges: (0.2, 25)·√(g/c_b) for the Jeffcott rotor and (0.2, 20)·√(g/c_b,DE) for the classes.
Failed points are retried once with the same `make_system`, chunk size and `n_scan` (so the
retry reuses the compiled program): no crossing in range: the upper end ×3; unstable at the start:
the lower end ÷4; Newton not converged: a fine scan of the first sweep's bracket of the crossing.
The retries and the final statuses are reported; nothing else is changed between the two.

The claims checked (each printed as HELD or NOT HELD with its criterion and numbers; nothing here
is tuned to agree):

(a) Jeffcott: "in all cases presented there are two domains of subcritical bifurcation, and one
    domain of supercritical bifurcation" (Sect. 3.1): per K̄, the runs of one sign of Re c1 along
    Γ and the sign changes.
(b) "Rotor Class 5 ... has a very narrow range of Γ for which subcritical bifurcation can be
    developed" (Sect. 3.2): class 5's subcritical share of the Γ sweep is > 0 and the smallest of
    the classes run.
(c) "the whirl speed ratio of short rotors mounted on lightly loaded bearings should be expected
    close to 50%", "15 to 25%" for slender rotors on heavily loaded bearings (Sect. 3.2, 4):
    ω0/Ω_th over Γ_1 ∈ [0.1, 1] and over S_o,1 ∈ [0.2, 0.7], turbines (1–3) against generators
    (4–6).
(d) "it is very likely that turbine and generator rotors have the potential for subcritical
    bifurcation" in the realistic Γ ∈ [0.1, 1]: the subcritical fraction per class (and per K̄).

Output (default `benchmarks/out/paper/`, git-ignored): PNGs, `jeffcott.csv`, `classes.csv` and
`claims.json` (verdicts, evidence, settings, wall times).
"""

from __future__ import annotations

import argparse
import json
import platform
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

from rotorjax import plot  # noqa: E402
from rotorjax.analysis import sweep  # noqa: E402
from rotorjax.analysis._sweep import NORMAL_FORM_FAILED, SweepResult  # noqa: E402
from rotorjax.analysis._threshold import (  # noqa: E402
    FOUND,
    NO_CROSSING,
    NO_EQUILIBRIUM,
    NOT_CONVERGED,
    UNSTABLE_AT_START,
)
from rotorjax.presets import jeffcott_from_groups, rotor_class  # noqa: E402

OUT = Path(__file__).resolve().parent / "out" / "paper"
G = 9.80665
JEFFCOTT_CLEARANCE = 1.5e-4  # c_b of `jeffcott_from_groups` (c_b/R = 1.5e-3, R = 0.1 m)
REALISTIC_GAMMA = (0.1, 1.0)
REALISTIC_SOMMERFELD = (0.2, 0.7)
TURBINES, GENERATORS = (1, 2, 3), (4, 5, 6)


# --------------------------------------------------------------------------------------------------
# Sweeps


def _take(res: SweepResult, idx) -> SweepResult:
    """Rows `idx` of a sweep (the batched Hopf results are dropped: the charts do not use them)."""
    idx = np.asarray(idx)
    return SweepResult(
        params={k: np.asarray(v)[idx] for k, v in res.params.items()},
        omega_th=res.omega_th[idx],
        omega0=res.omega0[idx],
        alpha_prime=res.alpha_prime[idx],
        re_c1=res.re_c1[idx],
        l1=res.l1[idx],
        mu2=res.mu2[idx],
        beta2=res.beta2[idx],
        omega_bar_th=res.omega_bar_th[idx],
        gamma=res.gamma[idx],
        sommerfeld_o=res.sommerfeld_o[idx],
        status=res.status[idx],
        hopf_results=None,
    )


def _replace_rows(res: SweepResult, idx, new: SweepResult) -> SweepResult:
    cols = {}
    for name in (
        "omega_th",
        "omega0",
        "alpha_prime",
        "re_c1",
        "l1",
        "mu2",
        "beta2",
        "omega_bar_th",
        "gamma",
        "sommerfeld_o",
        "status",
    ):
        col = np.array(getattr(res, name), copy=True)
        col[idx] = getattr(new, name)
        cols[name] = col
    return SweepResult(params=res.params, hopf_results=None, **cols)


def _bracket_ranges(res: SweepResult, idx):
    """For points whose Newton solve failed: the scan's bracket of the crossing, widened by one
    scan step each side (a finer scan there gives Newton a closer start)."""
    th = res.hopf_results.threshold
    om = np.asarray(th.scan_omegas)[idx]
    gr = np.asarray(th.scan_growth)[idx]
    out = []
    for w, g in zip(om, gr):
        cross = (g[:-1] < 0) & (g[1:] >= 0)
        k = int(np.argmax(cross))
        out.append((w[max(k - 1, 0)], w[min(k + 2, len(w) - 1)]))
    return np.asarray(out, float)


def sweep_with_retry(make_system, params, ranges, *, chunk_size, n_scan, log):
    """`sweep`, then one retry of the failed points with the same program (same `make_system`,
    chunk size and `n_scan`): no crossing: the upper end ×3; unstable at start: the lower end ÷4;
    Newton not converged: a fine scan of the first sweep's bracket."""
    t0 = time.perf_counter()
    full = sweep(make_system, params, ranges, chunk_size=chunk_size, n_scan=n_scan)
    t_first = time.perf_counter() - t0
    res = _take(full, np.arange(len(full)))
    ranges = np.array(ranges, dtype=float, copy=True)
    retry = np.flatnonzero(np.isin(res.status, (NO_CROSSING, UNSTABLE_AT_START, NOT_CONVERGED)))
    retried = {
        "points": int(retry.size),
        "recovered": 0,
        "by_status": {str(k): int(v) for k, v in _status_counts(_take(res, retry)).items()},
        "points_retried": [{k: float(np.asarray(v)[i]) for k, v in params.items()} for i in retry],
    }
    if retry.size:
        st = res.status[retry]
        wide = ranges[retry].copy()
        wide[st == NO_CROSSING, 1] *= 3.0
        wide[st == UNSTABLE_AT_START, 0] /= 4.0
        nc = st == NOT_CONVERGED
        if nc.any():
            wide[nc] = _bracket_ranges(full, retry[nc])
        sub = {k: np.asarray(v)[retry] for k, v in params.items()}
        t1 = time.perf_counter()
        new = sweep(make_system, sub, wide, chunk_size=chunk_size, n_scan=n_scan)
        retried["recovered"] = int(np.sum(new.status == 0))
        log(
            f"  retried {retry.size} point(s) {retried['by_status']} in "
            f"{time.perf_counter() - t1:.1f} s: {retried['recovered']} recovered"
        )
        res = _replace_rows(res, retry, _take(new, np.arange(len(new))))
        ranges[retry] = wide
    return res, ranges, t_first, retried


def _save(fig, path, dpi):
    """Save a chart. Minor-tick labels of the log axes are dropped: over less than ~2 decades
    matplotlib labels every minor tick and they overlap (a cosmetic issue of the chart helpers)."""
    from matplotlib.ticker import NullFormatter

    for ax in fig.axes:
        if ax.get_xscale() != "log":
            continue
        lo, hi = ax.get_xlim()
        if np.floor(np.log10(hi)) >= np.ceil(np.log10(lo)):  # a labelled decade is in view
            ax.xaxis.set_minor_formatter(NullFormatter())
    fig.savefig(path, dpi=dpi)


def _status_counts(res) -> dict[str, int]:
    names = {
        FOUND: "FOUND",
        NO_CROSSING: "NO_CROSSING",
        UNSTABLE_AT_START: "UNSTABLE_AT_START",
        NOT_CONVERGED: "NOT_CONVERGED",
        NORMAL_FORM_FAILED: "NORMAL_FORM_FAILED",
        NO_EQUILIBRIUM: "NO_EQUILIBRIUM",
    }
    vals, counts = np.unique(res.status, return_counts=True)
    return {names.get(int(v), str(int(v))): int(c) for v, c in zip(vals, counts)}


def run_jeffcott(cfg, out, log):
    gammas, kbars, grid = cfg["jeffcott_gammas"], cfg["kbars"], cfg["jeffcott_grid"]

    def make_system(p):
        return jeffcott_from_groups(gamma=p["gamma"], stiffness_bar=p["kbar"], grid=grid)

    gg, kk = np.meshgrid(gammas, kbars)
    params = {"gamma": gg.ravel(), "kbar": kk.ravel()}
    scale = np.sqrt(G / JEFFCOTT_CLEARANCE)
    ranges = np.tile([0.2 * scale, 25.0 * scale], (gg.size, 1))
    log(f"Jeffcott: {len(kbars)} K̄ × {len(gammas)} Γ = {gg.size} points, grid {grid}")
    t0 = time.perf_counter()
    res, ranges, t_first, retried = sweep_with_retry(
        make_system, params, ranges, chunk_size=cfg["jeffcott_chunk"], n_scan=cfg["n_scan"], log=log
    )
    wall = time.perf_counter() - t0
    log(
        f"  statuses: {_status_counts(res)}; wall {wall:.1f} s (first sweep incl. compile "
        f"{t_first:.1f} s)"
    )
    res.to_csv(out / "jeffcott.csv")
    per_k = [_take(res, np.flatnonzero(np.isclose(params["kbar"], k))) for k in kbars]
    labels = [f"K̄ = {k:g}" for k in kbars]
    fig = plot.threshold_chart(
        per_k, labels, title="Fig. 6 analogue: Jeffcott rotor, lemon bore m = 0.5, rigid foundation"
    )
    _save(fig, out / "fig6_jeffcott_threshold.png", cfg["dpi"])
    fig = plot.whirl_ratio_chart(
        per_k, labels, title="Jeffcott rotor: whirl ratio at the Hopf point"
    )
    _save(fig, out / "jeffcott_whirl_ratio.png", cfg["dpi"])
    return dict(
        result=res,
        per_k=per_k,
        kbars=list(kbars),
        wall=wall,
        first=t_first,
        retried=retried,
        statuses=_status_counts(res),
    )


def _stacked_classes(classes, grid):
    systems = [rotor_class(k, grid=grid) for k in classes]
    structs = [jax.tree_util.tree_structure(s) for s in systems]
    if any(s != structs[0] for s in structs):
        raise RuntimeError("the rotor classes differ in pytree structure; cannot share a program")
    static = eqx.partition(systems[0], eqx.is_array)[1]
    stacked = jax.tree_util.tree_map(
        lambda *xs: jnp.stack(xs), *[eqx.filter(s, eqx.is_array) for s in systems]
    )

    def make_system(p):
        arrays = jax.tree_util.tree_map(lambda x: x[p["class_index"]], stacked)
        s = eqx.combine(arrays, static)
        mu = p["viscosity"]
        return eqx.tree_at(
            lambda s: (s.bearings[0].viscosity, s.bearings[1].viscosity), s, (mu, mu)
        )

    return systems, make_system


def _check_stacking(classes, systems, make_system, grid):
    """`make_system` reproduces `rotor_class(k, gamma_de=Γ)` leaf for leaf (max relative diff)."""
    worst = 0.0
    for i, k in enumerate(classes):
        g_de = 0.37
        mu = float(systems[i].bearings[0].viscosity) * g_de / float(systems[i].gamma(0))
        mine = make_system({"class_index": jnp.asarray(i), "viscosity": jnp.asarray(mu)})
        ref = rotor_class(k, grid=grid, gamma_de=g_de)
        for a, b in zip(
            jax.tree_util.tree_leaves(eqx.filter(mine, eqx.is_array)),
            jax.tree_util.tree_leaves(eqx.filter(ref, eqx.is_array)),
            strict=True,
        ):
            a, b = np.asarray(a, float), np.asarray(b, float)
            den = np.maximum(np.abs(b), 1e-300)
            worst = max(worst, float(np.max(np.abs(a - b) / den)) if a.size else 0.0)
    return worst


def run_classes(cfg, out, log):
    classes, gammas, grid = cfg["classes"], cfg["class_gammas"], cfg["class_grid"]
    systems, make_system = _stacked_classes(classes, grid)
    stack_err = _check_stacking(classes, systems, make_system, grid)
    log(
        f"Rotor classes {classes}: {len(gammas)} Γ_DE each, grid {grid}; stacked models equal "
        f"rotor_class(k, gamma_de=...) to {stack_err:.1e} (max rel. leaf diff)"
    )
    ci, gg = np.meshgrid(np.arange(len(classes)), gammas, indexing="ij")
    ci, gg = ci.ravel(), gg.ravel()
    mu0 = np.array([float(s.bearings[0].viscosity) for s in systems])
    g0 = np.array([float(s.gamma(0)) for s in systems])
    cb = np.array([float(s.bearings[0].clearance) for s in systems])
    params = {
        "rotor_class": np.asarray(classes)[ci].astype(float),
        "class_index": ci.astype(np.int32),
        "gamma_de": gg,
        "viscosity": mu0[ci] * gg / g0[ci],  # Γ ∝ μ at fixed geometry
    }
    scale = np.sqrt(G / cb[ci])
    ranges = np.stack([0.2 * scale, 20.0 * scale], axis=1)
    t0 = time.perf_counter()
    res, ranges, t_first, retried = sweep_with_retry(
        make_system, params, ranges, chunk_size=cfg["class_chunk"], n_scan=cfg["n_scan"], log=log
    )
    wall = time.perf_counter() - t0
    log(
        f"  statuses: {_status_counts(res)}; wall {wall:.1f} s (first sweep incl. compile "
        f"{t_first:.1f} s)"
    )
    for i in np.flatnonzero(res.status != 0):
        log(
            f"  class {int(params['rotor_class'][i])}, Γ_DE = {gg[i]:.3g}: {res.messages[i]} "
            f"(range Ω̄ {ranges[i, 0] / scale[i]:.2f}–{ranges[i, 1] / scale[i]:.2f})"
        )
    res.to_csv(out / "classes.csv")
    per_class = {k: _take(res, np.flatnonzero(ci == i)) for i, k in enumerate(classes)}
    for k, r in per_class.items():
        kind = "turbine" if k in TURBINES else "generator"
        fig = plot.threshold_chart(
            r,
            x=("gamma", "sommerfeld"),
            bearing="all",
            title=f"Figs. 10–11 analogue: rotor class {k} ({kind}); line 1 = DE, line 2 = NDE",
        )
        _save(fig, out / f"fig10_11_class{k}.png", cfg["dpi"])
    labels = [f"class {k}" for k in classes]
    fig = plot.threshold_chart(
        list(per_class.values()),
        labels,
        x="gamma",
        bearing=0,
        title="Fig. 10 analogue: all classes, DE bearing (line 1)",
        figsize=(6.0, 4.5),
    )
    _save(fig, out / "fig10_all_classes.png", cfg["dpi"])
    fig = plot.whirl_ratio_chart(
        list(per_class.values()),
        labels,
        bearing=0,
        title="Fig. 12 analogue: whirl ratio ω0/Ω_th (DE bearing)",
    )
    _save(fig, out / "fig12_whirl_ratio.png", cfg["dpi"])
    return dict(
        result=res,
        per_class=per_class,
        wall=wall,
        first=t_first,
        retried=retried,
        statuses=_status_counts(res),
        stacking_max_rel_diff=stack_err,
    )


# --------------------------------------------------------------------------------------------------
# Claims


def _runs(gamma, res):
    """Maximal runs of one bifurcation type along Γ (found points only, sorted by Γ)."""
    order = np.argsort(gamma)
    g, sup, sub = gamma[order], res.supercritical[order], res.subcritical[order]
    keep = sup | sub
    g, sup = g[keep], sup[keep]
    runs = []
    for x, s in zip(g, sup):
        kind = "super" if s else "sub"
        if runs and runs[-1][0] == kind:
            runs[-1][2] = x
        else:
            runs.append([kind, x, x])
    return [(k, float(a), float(b)) for k, a, b in runs]


def _fmt_runs(runs):
    return " | ".join(f"{k} Γ {a:.3g}–{b:.3g}" if a != b else f"{k} Γ {a:.3g}" for k, a, b in runs)


def _range(x):
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if not x.size:
        return None
    return [float(x.min()), float(np.median(x)), float(x.max()), int(x.size)]


def _fmt_range(r):
    return "no points" if r is None else f"{r[0]:.3f}–{r[2]:.3f} (median {r[1]:.3f}, n = {r[3]})"


def claim_a(jeff):
    if jeff is None:
        return dict(
            id="a",
            verdict="SKIPPED",
            claim="Jeffcott: two subcritical domains and one supercritical domain in Γ",
            criterion="needs the Jeffcott part",
            evidence={},
            lines=["    Jeffcott part not run"],
        )
    per = {}
    ok = True
    for k, r in zip(jeff["kbars"], jeff["per_k"]):
        runs = _runs(r.gamma[:, 0], r)
        n_sub = sum(1 for x in runs if x[0] == "sub")
        n_sup = sum(1 for x in runs if x[0] == "super")
        per[f"{k:g}"] = dict(
            runs=runs,
            subcritical_domains=n_sub,
            supercritical_domains=n_sup,
            sign_changes=max(len(runs) - 1, 0),
            not_found=int(np.sum(~r.found)),
        )
        ok &= n_sub == 2 and n_sup == 1
    lines = [
        f"    K̄ = {k}: {v['subcritical_domains']} sub, {v['supercritical_domains']} super, "
        f"{v['sign_changes']} sign change(s) of Re c1; {_fmt_runs(v['runs'])}"
        + (f"; {v['not_found']} point(s) without a Hopf point" if v["not_found"] else "")
        for k, v in per.items()
    ]
    return dict(
        id="a",
        verdict="HELD" if ok else "NOT HELD",
        claim="Jeffcott: two subcritical domains and one supercritical domain in Γ (every K̄)",
        criterion="for every K̄: exactly 2 runs of Re c1 > 0 and 1 run of Re c1 < 0 along Γ",
        evidence=per,
        lines=lines,
    )


def _sub_share(r):
    """Subcritical share of the found points, and the Γ_DE width in decades (points × step)."""
    g = r.gamma[:, 0]
    f = r.found
    if not f.any():
        return 0.0, 0.0
    step = float(np.median(np.diff(np.log10(np.sort(g))))) if g.size > 1 else 0.0
    return float(np.mean(r.subcritical[f])), float(np.sum(r.subcritical) * step)


def claim_b(cls):
    if cls is None or 5 not in cls["per_class"]:
        return dict(
            id="b",
            verdict="SKIPPED",
            claim="Rotor class 5 has a narrow subcritical range",
            criterion="needs class 5",
            evidence={},
            lines=["    class 5 not run"],
        )
    per = {}
    for k, r in cls["per_class"].items():
        share, width = _sub_share(r)
        per[str(k)] = dict(
            subcritical_share=share, subcritical_decades=width, runs=_runs(r.gamma[:, 0], r)
        )
    s5 = per["5"]["subcritical_share"]
    others = [v["subcritical_share"] for k, v in per.items() if k != "5"]
    ok = s5 > 0 and (not others or s5 < min(others))
    if len(per) == 1:
        ok = False
    lines = [
        f"    class {k}: subcritical {100 * v['subcritical_share']:.0f}% of the Γ_DE sweep "
        f"(≈ {v['subcritical_decades']:.2f} decades); {_fmt_runs(v['runs'])}"
        for k, v in per.items()
    ]
    return dict(
        id="b",
        verdict="HELD" if ok else "NOT HELD",
        claim="Rotor class 5 has a very narrow Γ range of subcritical bifurcation",
        criterion="class 5's subcritical share of the Γ_DE sweep is > 0 and strictly the smallest "
        "of the classes run (at least one other class needed)",
        evidence=per,
        lines=lines,
    )


def _whirl_windows(rs):
    g = np.concatenate([r.gamma[:, 0] for r in rs])
    so = np.concatenate([r.sommerfeld_o[:, 0] for r in rs])
    wr = np.concatenate([r.whirl_ratio for r in rs])
    sup = np.concatenate([r.supercritical for r in rs])
    in_g = (g >= REALISTIC_GAMMA[0]) & (g <= REALISTIC_GAMMA[1])
    in_s = (so >= REALISTIC_SOMMERFELD[0]) & (so <= REALISTIC_SOMMERFELD[1])
    return dict(
        gamma_window=_range(wr[in_g]),
        sommerfeld_window=_range(wr[in_s]),
        sommerfeld_window_supercritical=_range(wr[in_s & sup]),
        sommerfeld_range=_range(so),
    )


def claim_c(cls, jeff):
    ev = {}
    if jeff is not None:
        ev["jeffcott"] = {
            f"K̄ = {k:g}": _whirl_windows([r]) for k, r in zip(jeff["kbars"], jeff["per_k"])
        }
    if cls is None:
        return dict(
            id="c",
            verdict="SKIPPED",
            claim="whirl ratio ≈ 0.5 (short, lightly loaded) vs 0.15–0.25 (slender generators)",
            criterion="needs the rotor classes",
            evidence=ev,
            lines=["    rotor classes not run"],
        )
    pc = cls["per_class"]
    groups = {
        "turbines (1–3)": [pc[k] for k in TURBINES if k in pc],
        "generators (4–6)": [pc[k] for k in GENERATORS if k in pc],
    }
    for k, r in pc.items():
        ev[f"class {k}"] = _whirl_windows([r])
    for name, rs in groups.items():
        ev[name] = _whirl_windows(rs) if rs else None
    lines = []
    for name in list(groups) + [f"class {k}" for k in pc]:
        e = ev[name]
        if e is None:
            lines.append(f"    {name}: not run")
            continue
        lines.append(
            f"    {name}: ω0/Ω_th over Γ_1 ∈ [0.1, 1]: {_fmt_range(e['gamma_window'])}; "
            f"over S_o,1 ∈ [0.2, 0.7]: {_fmt_range(e['sommerfeld_window'])}; "
            f"S_o,1 spans {_fmt_range(e['sommerfeld_range'])}"
        )
    t, g = ev["turbines (1–3)"], ev["generators (4–6)"]
    tm = t["gamma_window"][1] if t and t["gamma_window"] else None
    gm = g["gamma_window"][1] if g and g["gamma_window"] else None
    ok_t = tm is not None and 0.4 <= tm <= 0.6
    ok_g = gm is not None and 0.15 <= gm <= 0.25
    ok = ok_t and ok_g
    med = lambda m: "n/a" if m is None else f"{m:.3f}"  # noqa: E731
    lines.append(
        f"    part turbines ≈ 0.5: {'held' if ok_t else 'not held'} (median {med(tm)}); "
        f"part generators in 0.15–0.25: {'held' if ok_g else 'not held'} "
        f"(median {med(gm)})"
    )
    if jeff is not None:  # the lightly loaded end of the Jeffcott rotor, for reference
        so = np.concatenate([r.sommerfeld_o[:, 0] for r in jeff["per_k"]])
        wr = np.concatenate([r.whirl_ratio for r in jeff["per_k"]])
        hi = _range(wr[so >= 2.0])
        ev["jeffcott_sommerfeld_ge_2"] = hi
        lines.append(f"    for reference, Jeffcott (all K̄) at S_o,1 ≥ 2: ω0/Ω_th {_fmt_range(hi)}")
    return dict(
        id="c",
        verdict="HELD" if ok else "NOT HELD",
        claim="whirl ratio near 0.5 for short lightly loaded rotors, 0.15–0.25 for slender "
        "heavily loaded generators",
        criterion="over Γ_1 ∈ [0.1, 1]: median ω0/Ω_th of the turbines (classes 1–3) in "
        "[0.4, 0.6] and of the generators (4–6) in [0.15, 0.25]",
        evidence=ev,
        lines=lines,
    )


def _sub_fraction(r):
    g = r.gamma[:, 0]
    w = (g >= REALISTIC_GAMMA[0]) & (g <= REALISTIC_GAMMA[1]) & r.found
    n = int(w.sum())
    return dict(
        points=n,
        subcritical=int(np.sum(r.subcritical[w])),
        fraction=float(np.mean(r.subcritical[w])) if n else None,
    )


def claim_d(cls, jeff):
    ev, lines = {}, []
    if jeff is not None:
        for k, r in zip(jeff["kbars"], jeff["per_k"]):
            ev[f"jeffcott K̄ = {k:g}"] = _sub_fraction(r)
    if cls is not None:
        for k, r in cls["per_class"].items():
            ev[f"class {k}"] = _sub_fraction(r)
    for name, e in ev.items():
        frac = "n/a" if e["fraction"] is None else f"{100 * e['fraction']:.0f}%"
        lines.append(f"    {name}: {e['subcritical']}/{e['points']} points subcritical ({frac})")
    if cls is None:
        return dict(
            id="d",
            verdict="SKIPPED",
            claim="subcritical likely in Γ ∈ [0.1, 1] for turbine and generator rotors",
            criterion="needs the rotor classes",
            evidence=ev,
            lines=lines + ["    rotor classes not run"],
        )
    cl = [e for n, e in ev.items() if n.startswith("class")]
    every = all(e["subcritical"] > 0 for e in cl)
    pooled = sum(e["subcritical"] for e in cl) / max(sum(e["points"] for e in cl), 1)
    lines.append(f"    pooled over the classes: {100 * pooled:.0f}% subcritical")
    ev["pooled_classes_fraction"] = pooled
    return dict(
        id="d",
        verdict="HELD" if every else "NOT HELD",
        claim="turbine and generator rotors very likely have the potential for subcritical "
        "bifurcation in the realistic range Γ ∈ [0.1, 1]",
        criterion="every rotor class run has at least one subcritical point with Γ_1 ∈ [0.1, 1] "
        "(pooled fraction reported)",
        evidence=ev,
        lines=lines,
    )


# --------------------------------------------------------------------------------------------------


def config(args):
    quick = args.quick
    classes = (1, 5) if quick else (1, 2, 3, 4, 5, 6)
    if args.classes:
        classes = tuple(int(c) for c in args.classes.split(","))
    return dict(
        quick=quick,
        kbars=(1.0, 5.0) if quick else (1.0, 2.0, 5.0, 10.0),
        jeffcott_gammas=np.geomspace(0.05, 5.0, 9 if quick else 25),
        jeffcott_grid=(8, 32) if quick else (16, 64),
        jeffcott_chunk=18 if quick else 25,
        classes=classes,
        class_gammas=np.geomspace(0.05, 5.0, 5 if quick else 13),
        class_grid=tuple(int(x) for x in args.class_grid.split("x"))
        if args.class_grid
        else (8, 32),
        class_chunk=5 if quick else 13,
        n_scan=32 if quick else 40,
        dpi=args.dpi,
    )


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="few Γ points, small grids, classes 1, 5")
    ap.add_argument("--jeffcott-only", action="store_true", help="skip the rotor classes")
    ap.add_argument("--classes", default=None, help="rotor classes, e.g. 1,4,5 (default all)")
    ap.add_argument("--out", type=Path, default=OUT, help=f"output folder (default {OUT})")
    ap.add_argument(
        "--class-grid",
        default=None,
        help="Reynolds grid of the rotor classes, e.g. 16x64 (default 8x32)",
    )
    ap.add_argument("--no-jeffcott", action="store_true", help="skip the Jeffcott part (Fig. 6)")
    ap.add_argument("--dpi", type=int, default=110)
    args = ap.parse_args()
    cfg = config(args)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)

    def log(msg):
        print(msg, flush=True)

    t_all = time.perf_counter()
    jeff = None if args.no_jeffcott else run_jeffcott(cfg, out, log)
    cls = None if args.jeffcott_only else run_classes(cfg, out, log)
    claims = [claim_a(jeff), claim_b(cls), claim_c(cls, jeff), claim_d(cls, jeff)]
    total = time.perf_counter() - t_all

    print("\nClaims of the paper (Sect. 3) against rotorjax:")
    if cfg["quick"]:
        print(
            "(--quick: a coarse sample of few Γ points and classes; the verdicts are indicative "
            "only, the full run decides)"
        )
    for c in claims:
        print(f"({c['id']}) {c['verdict']}: {c['claim']}")
        print(f"    criterion: {c['criterion']}")
        for line in c["lines"]:
            print(line)
    timings = {"total_s": total}
    if jeff is not None:
        timings |= {"jeffcott_s": jeff["wall"], "jeffcott_first_sweep_s": jeff["first"]}
    if cls is not None:
        timings |= {"classes_s": cls["wall"], "classes_first_sweep_s": cls["first"]}
    print("\nWall times: " + ", ".join(f"{k} = {v:.1f}" for k, v in timings.items()))
    report = dict(
        claims=[{k: v for k, v in c.items() if k != "lines"} for c in claims],
        timings=timings,
        settings={k: (list(v) if isinstance(v, tuple | np.ndarray) else v) for k, v in cfg.items()},
        statuses={"jeffcott": jeff and jeff["statuses"], "classes": cls and cls["statuses"]},
        retries={"jeffcott": jeff and jeff["retried"], "classes": cls and cls["retried"]},
        stacking_max_rel_diff=cls and cls["stacking_max_rel_diff"],
        machine=dict(
            platform=platform.platform(),
            jax=jax.__version__,
            devices=[str(d) for d in jax.devices()],
        ),
    )
    (out / "claims.json").write_text(json.dumps(_jsonable(report), indent=1))
    print(f"Wrote PNG, CSV and claims.json to {out}")


if __name__ == "__main__":
    main()
