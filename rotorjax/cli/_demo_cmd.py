"""`rotorjax demo`: the built-in Jeffcott rotor on lemon-bore bearings, end to end.

1. A Γ sweep at two shaft stiffnesses (K̄ = 1, the default model's, and K̄ = 5): Ω̄_th, the
   bifurcation type and the whirl ratio at every point (`rotorjax.analysis.sweep`, one compiled
   `vmap`).
2. Two cases from the paper's Sect. 3.1 (Figs. 7–8), taken from the same sweep, each with its
   global verdict (`rotorjax.analysis.nonlinear_verdict`: the branch of cycles by harmonic
   balance) and transients that check it:
   - the "supercritical" one (K̄ = 5, Γ = 0.1): two starts, at 0.9× and 1.1× the stable cycle,
     on the stretch of the branch where that cycle attracts fastest; on a hard design, a start on
     the fold's cycle just above Ω_jump, which jumps away;
   - the subcritical one (the default model, K̄ = 1, Γ = 0.5): starts inside (0.7×) and outside
     (1.4×) the unstable cycle of 0.15 c_b, below Ω_th; Ω_fold is the lowest speed of a large
     whirl.
   The transients run side by side in threads, one per core (each is one compiled program, which
   runs without the GIL), while the other case's branch is continued.
3. A summary table; PNG, CSV and JSON files in the output folder.
"""

from __future__ import annotations

import functools
import json
import math
import os
import sys
import time
import warnings
from concurrent.futures import ThreadPoolExecutor

from ._report import demo_text, output_folder, run_words, wrap

HELP = "the Jeffcott rotor on lemon-bore bearings: Γ sweep, Hopf types, nonlinear verdicts, whirl"
DESCRIPTION = """\
Run the built-in Jeffcott rotor on lemon-bore bearings (M = 2000 kg, R = 0.1 m, c_b/R = 1.5e-3,
L/D = 0.5, preload 0.5; see rotorjax.presets.jeffcott_from_groups) end to end:
  - a Γ sweep at K̄ = 1 and K̄ = 5: threshold speed, bifurcation type (sign of l1), whirl ratio;
  - two cases, each with its nonlinear verdict from the branch of limit cycles continued by
    harmonic balance: benign (the stable cycle grows smoothly to 0.3 c_b), hard (it folds or
    loses stability first, at Ω_jump, and the rotor jumps) or subcritical (unstable cycles below
    Ω_th, folding at Ω_fold, the lowest speed at which a large whirl can exist);
  - the supercritical case (K̄ = 5, Γ = 0.1; l1 < 0, yet its verdict is hard): simulated from
    0.9x and 1.1x its harmonic-balance cycle where that cycle attracts fastest (both close in on
    it, at the rate its Floquet multipliers predict), and, on a hard verdict, from the fold's
    cycle just above Ω_jump (it leaves the small cycles: to a large cycle or the bearing wall);
  - the subcritical case (K̄ = 1, Γ = 0.5, the default model) below Ω_th: a start inside its
    unstable cycle decays, a start outside it grows.
Writes to the output folder
  stability.png             Ω̄_th vs Γ and vs S_o, subcritical stretches dashed (paper Fig. 6)
  whirl_ratio.png           ω0/Ω_th vs Γ and vs S_o (paper Fig. 12)
  supercritical.png         its orbits with the normal-form and harmonic-balance cycles (Fig. 7),
                            and the jump above Ω_jump
  subcritical.png           the two orbits around the unstable cycle (paper Fig. 8)
  supercritical_branch.png  amplitude vs speed: the branch of cycles, stable/unstable, the fold,
  subcritical_branch.png    Ω_jump or Ω_fold, the normal form, the transients as arrows
  sweep.csv                 the sweep table, one row per point
  summary.json              the model, the two cases (verdict, cycles, transients), the files
--quick uses an 8x32 Reynolds grid, fewer Γ points and shorter transients (one to two minutes on
two cores, mostly JIT compilation); the full run uses 16x64 and takes a few minutes.
"""

QUICK = {
    "grid": (8, 32),
    "n_gamma": 6,
    "max_points": 30,
    "sub_time": 1.5,
    "super_relax": 3.0,
    "max_time": 3.0,
    "jump_time": 4.0,
}
FULL = {
    "grid": (16, 64),
    "n_gamma": 16,
    "max_points": 60,
    "sub_time": 4.0,
    "super_relax": 3.0,
    "max_time": 8.0,
    "jump_time": 6.0,
}
"""Per run: the sweep's grid and Γ points per K̄; the branch's largest number of cycles; the
subcritical transients' length [s]; the supercritical settling run's length in relaxation times
of its cycle (from the Floquet multipliers), capped at `max_time` [s]; the jump run's length [s]."""
GAMMA_RANGE = (0.05, 5.0)
STIFFNESSES = (1.0, 5.0)
SUPER_CASE = {"gamma": 0.1, "stiffness_bar": 5.0}
SUB_CASE = {"gamma": 0.5, "stiffness_bar": 1.0}
SPEED_BAR_RANGE = (0.2, 20.0)
"""The threshold scan, in Ω̄ = Ω √(c_b/g)."""
N_SCAN = 40
CYCLE_FRACTION = 0.15
"""The subcritical case is simulated where its unstable cycle's journal semi-amplitude is this
fraction of c_b."""
JUMP_MARGIN = 0.5
"""A hard design's jump is simulated at Ω_jump + JUMP_MARGIN·(Ω_jump − Ω_th)."""
SUPER_STARTS = (0.9, 1.1)
"""The supercritical starts, as multiples of the stable cycle (inside, outside): both close in."""
SUB_STARTS = (0.7, 1.4)
"""The subcritical starts, as multiples of the predicted unstable cycle (inside, outside)."""
N_SAVE = 1500
ORBIT_TAIL = 0.5
"""The last fraction of the saved samples, drawn dense over the final periods."""


def configure(parser) -> None:
    parser.add_argument(
        "--out",
        metavar="DIR",
        default="rotorjax-out",
        help="output folder (default ./rotorjax-out, created if missing)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"grid {QUICK['grid'][0]}x{QUICK['grid'][1]}, {QUICK['n_gamma']} Γ points per K̄ and "
        "short transients (one to two minutes on two cores, mostly compilation)",
    )


def _groups_system(point, grid):
    from ..presets import jeffcott_from_groups

    return jeffcott_from_groups(
        gamma=point["gamma"], stiffness_bar=point["stiffness_bar"], grid=grid
    )


def make_system(grid):
    """The demo's model family: the Jeffcott rotor on lemon-bore bearings at (Γ, K̄). A partial
    of a module-level function, so the sweep's compiled program can be keyed and kept on disk
    (`rotorjax._programs`: a closure cannot be pickled into the key, and is traced anew in every
    process)."""
    return functools.partial(_groups_system, grid=grid)


def _workers():
    """Threads for the transients: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _save_times(t_end, period, n_save=N_SAVE, tail=ORBIT_TAIL, tail_periods=6.0):
    """Coarse samples over the run, then dense samples over its last `tail_periods` periods."""
    import numpy as np

    n_tail = int(n_save * tail)
    t_tail = max(t_end - tail_periods * period, 0.5 * t_end)
    head = np.linspace(0.0, t_tail, n_save - n_tail, endpoint=False)
    return np.concatenate([head, np.linspace(t_tail, t_end, n_tail)])


def _journal_xy(result):
    """Journal 0's (x, y) relative to its housing at the valid saved times, then at the run's end
    (an event's state): the orbit drawn."""
    import numpy as np

    ts, qs = result.trimmed()
    ts = np.append(ts, float(result.t_final))
    qs = np.concatenate([qs, np.asarray(result.q_final)[None]])
    return ts, result.system.journal_path(qs, 0, None if result.autonomous else ts)


def _cycle_xy(system, orbit):
    """Journal 0's (x, y) over one period of a `PeriodicOrbit`, closed."""
    import numpy as np

    xy = system.journal_path(orbit.orbit)
    return np.concatenate([xy, xy[:1]])


def _normal_form_xy(h, omega, n=200):
    """Journal 0's (x, y) over one period of the normal form's cycle at Ω (Eqs. 40–42)."""
    import numpy as np

    t = np.linspace(0.0, float(h.period(omega)), n)
    return h.system.journal_path(np.asarray(h.state(omega, t)))


def _transient(system, omega, q0, t_end, period, c, **info):
    """One simulation, summarised: how it ended, its final semi-amplitude and radial offset."""
    import numpy as np

    from ..analysis import settled_whirl, simulate

    t0 = time.perf_counter()
    save = _save_times(t_end, period)
    r = simulate(system, omega, q0, float(save[-1]), saveat=save, rtol=1e-7, throw=False)
    ts, xy = _journal_xy(r)
    t_tail = save[int(N_SAVE * (1 - ORBIT_TAIL))]  # the dense samples over the last periods
    saved = ts[:-1]  # the valid saved times (`_journal_xy` appends the run's end)
    final = None
    if np.sum(saved >= t_tail) > 10:
        settle = (t_tail - saved[0]) / (saved[-1] - saved[0])
        final = settled_whirl(r, settle=settle).amplitude / c
    return {
        **info,
        "speed_over_omega_th": omega / info.pop("omega_th"),
        "t_end_s": float(ts[-1]),
        "ended_by": r.event or ("t_end" if bool(r.succeeded) else r.message),
        "final_amplitude_c": final,
        "final_offset_c": float(np.hypot(*xy[-1]) / c),
        "wall_s": time.perf_counter() - t0,
        "_xy": xy,
    }


def _run_case(h, cfg, c, pool):
    """The verdict of one design, and the transients that check it submitted to `pool` (a
    `concurrent.futures.Executor`).

    Supercritical: two runs at the branch's stable small cycle that attracts fastest (the smallest
    relaxation time from its Floquet multipliers), started at `SUPER_STARTS` × that cycle; on a
    hard design, a third run at Ω_jump + `JUMP_MARGIN`·(Ω_jump − Ω_th), started on the cycle
    where the small branch ends (its fold, or the last stable cycle before it loses stability).
    Subcritical: two runs at the unstable cycle nearest `CYCLE_FRACTION`·c_b, started inside and
    outside it (`SUB_STARTS`).

    **Returns:** `(case, runs)`: the summary's fields (with the verdict under `_verdict` and the
    cycles to draw under `_cycles`; `_finish_case` completes them once the runs are done) and
    the transients' futures (each a run's summary, with its orbit under `_xy`).
    """
    import numpy as np

    from ..analysis import PeriodicOrbitError, nonlinear_verdict

    system = h.system
    w_th = float(h.omega_th)
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        v = nonlinear_verdict(system, h, max_points=cfg["max_points"])
    # the branch's own warnings (harmonics that do not resolve its far cycles) go to the summary
    notes = list(dict.fromkeys(str(w.message) for w in caught))
    t_branch = time.perf_counter() - t0
    b = v.branch
    H = int(b.orbits[0].stats["n_harmonics"])
    fold_k = b.folds[0].index if b.folds else len(b)
    supercritical = bool(h.supercritical)

    def starts(orb, factors, t_end, kind):
        """Transients at the cycle's speed from `factors` × the cycle (about its centre)."""
        return [
            pool.submit(
                _transient,
                system,
                float(orb.omega),
                orb.scaled_state(f),
                t_end,
                float(orb.period),
                c,
                omega_th=w_th,
                kind=kind(f),
                start_factor=f,
                start_amplitude_c=f * float(orb.amplitude) / c,
            )
            for f in factors
        ]

    cycles = {"small": [], "large": []}  # (xy, label, style) around the equilibrium / far out
    runs = []
    if supercritical:
        # the stable small cycle that attracts fastest (smallest relaxation time T/−ln ρ)
        small = [k for k in range(min(fold_k, len(b))) if b.stable[k]]
        if not small:
            raise PeriodicOrbitError(f"the branch has no stable small cycle ({b.stop_reason})")
        k = min(small, key=lambda j: b.orbits[j].relaxation_time)
        orb = b.orbits[k]
        omega = float(orb.omega)
        t_relax = orb.relaxation_time
        cycles["small"].append((_normal_form_xy(h, omega), "normal form (Eqs. 38–42)", ":"))
        cycles["small"].append((_cycle_xy(system, orb), "harmonic balance (stable)", "--"))
        t_end = min(cfg["super_relax"] * t_relax, cfg["max_time"])
        runs += starts(orb, SUPER_STARTS, t_end, lambda f: "settle")
        if v.outcome == "hard":
            w_jump = float(v.omega_jump)
            omega_b = w_jump + JUMP_MARGIN * (w_jump - w_th)
            if b.folds and v.omega_jump == b.folds[0].omega:
                start = b.orbits[b.folds[0].index]  # the cycle where the small branch folds
            else:  # the last stable small cycle before it loses stability
                start = b.orbits[b.nearest(w_jump, small)]
            runs.append(
                pool.submit(
                    _transient,
                    system,
                    omega_b,
                    np.asarray(start.state),
                    cfg["jump_time"],
                    float(start.period),
                    c,
                    omega_th=w_th,
                    kind="jump",
                    start_factor=1.0,
                    start_amplitude_c=float(start.amplitude) / c,
                )
            )
            if np.isfinite(v.jump_amplitude):
                big = [j for j in range(fold_k, len(b)) if b.stable[j]]
                big_orb = b.orbits[b.nearest(omega_b, big)]
                cycles["large"].append(
                    (_cycle_xy(system, big_orb), "large stable cycle (branch)", "-.")
                )
    else:
        # the unstable cycle (the envelope) nearest CYCLE_FRACTION·c_b
        unstable = [k for k in range(min(fold_k, len(b))) if not b.stable[k]]
        if not unstable:
            raise PeriodicOrbitError(f"the branch has no unstable cycle ({b.stop_reason})")
        k = min(unstable, key=lambda j: abs(float(b.amplitude[j]) / c - CYCLE_FRACTION))
        orb = b.orbits[k]
        omega = float(orb.omega)
        t_relax = math.nan
        cycles["small"].append((_normal_form_xy(h, omega), "normal form (Eqs. 38–42)", ":"))
        cycles["small"].append(
            (_cycle_xy(system, orb), "harmonic balance (unstable: the envelope)", "--")
        )
        runs += starts(orb, SUB_STARTS, cfg["sub_time"], lambda f: "inside" if f < 1 else "outside")

    def ratio(x):
        return _num(x / w_th)

    rpm = 60 / (2 * math.pi)
    case = {
        "omega_th_rad_s": w_th,
        "omega_th_rpm": w_th * rpm,
        "whirl_ratio": float(h.whirl_ratio),
        "l1": float(h.l1),
        "type": "supercritical" if supercritical else "subcritical",
        "verdict": {
            "outcome": v.outcome,
            "message": v.message,
            "omega_fold_over_omega_th": ratio(v.omega_fold),
            "omega_fold_rpm": _num(v.omega_fold * rpm),
            "omega_jump_over_omega_th": ratio(v.omega_jump),
            "omega_jump_rpm": _num(v.omega_jump * rpm),
            "omega_limit_over_omega_th": ratio(v.omega_limit),
            "amplitude_limit_c": float(v.amplitude_limit) / c,
            "jump_amplitude_c": _num(v.jump_amplitude / c),
            "branch_points": len(b),
            "branch_stop": b.stop_reason,
            "n_harmonics": H,
            "max_truncation_error": _num(b.stats.get("max_truncation_error", math.nan)),
        },
        "simulated_speed_rad_s": omega,
        "simulated_speed_over_omega_th": omega / w_th,
        "predicted_amplitude_c": float(h.journal_amplitude(omega)) / c,
        "hb_amplitude_c": float(orb.amplitude) / c,
        "hb_period_s": float(orb.period),
        "hb_stable": bool(orb.stable),
        "hb_truncation_error": _num(orb.truncation_error),
        "hb_relaxation_time_s": _num(t_relax),
        "notes": notes,
        "timing_s": {"branch": t_branch},
        "_verdict": v,
        "_cycles": cycles,
    }
    return case, runs


def _finish_case(case, runs):
    """Add the finished transients `runs` to `case`: on the settling runs, the share of the
    start's offset from the cycle that is left, against the Floquet multipliers' e^(−t/τ)."""
    a, t_relax = case["hb_amplitude_c"], case["hb_relaxation_time_s"]
    for r in runs:
        if r["kind"] == "settle" and r["final_amplitude_c"] is not None:
            r["offset_left"] = (r["final_amplitude_c"] - a) / (r["start_amplitude_c"] - a)
            r["offset_left_floquet"] = math.exp(-r["t_end_s"] / t_relax)
    case["runs"] = [{k: val for k, val in r.items() if not k.startswith("_")} for r in runs]


def _orbit_axes(ax, bearing, runs, cycles, zoom):
    """Journal orbits (x/c_b, y/c_b) of `runs` [(label, xy, colour[, "points"])] and `cycles`
    [(xy, label, style)] inside the bearing shell."""
    import numpy as np

    from ..plot._transient import _limit_contour

    c = float(bearing.clearance)
    sx, sy = _limit_contour(bearing, 1.0)
    ax.plot(sx, sy, color="0.4", lw=1.0, label="bearing shell")
    for label, xy, colour, *style in runs:
        if style:  # sparse samples of a fast orbit: points, not chords
            ax.plot(xy[:, 0] / c, xy[:, 1] / c, ".", color=colour, ms=1.5, label=label)
        else:
            ax.plot(xy[:, 0] / c, xy[:, 1] / c, color=colour, lw=0.6, label=label)
        ax.plot(xy[-1, 0] / c, xy[-1, 1] / c, "o", color=colour, ms=4)
    for xy, label, style in cycles:
        ax.plot(xy[:, 0] / c, xy[:, 1] / c, style, color="k", lw=1.4, label=label)
    ax.set_aspect("equal", adjustable="box" if zoom else "datalim")
    if zoom:  # frame the orbits, not the whole shell
        pts = np.concatenate([xy for xy, _, _ in cycles] + [xy for _, xy, _ in runs]) / c
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = 0.35 * float(np.max(hi - lo))
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_xlabel("journal x / c_b")
    ax.set_ylabel("journal y / c_b")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")


def _case_figure(name, case, runs, bearing):
    """The transients of one case around its cycles; a hard design gets a second panel (the
    jump just above Ω_jump)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    v = case["verdict"]
    head = f"{name}: K̄ = {case['stiffness_bar']:g}, Γ = {case['gamma']:g}; verdict {v['outcome']}"
    jump = [r for r in runs if r["kind"] == "jump"]
    fig = Figure(figsize=(12.0 if jump else 6.2, 5.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2 if jump else 1, squeeze=False)[0]
    small = case["_cycles"]["small"]
    if name == "supercritical":
        settle = [r for r in runs if r["kind"] == "settle"]
        _orbit_axes(
            axes[0],
            bearing,
            [
                (f"simulated, start {r['start_factor']:g}× ({run_words(r)})", r["_xy"], col)
                for r, col in zip(settle, ("tab:blue", "tab:green"))
            ],
            small,
            True,
        )
        axes[0].set_title(
            f"{head}\nΩ = {case['simulated_speed_over_omega_th']:.4f} Ω_th, on the stable branch "
            f"(relaxation time {case['hb_relaxation_time_s']:.2g} s): harmonic balance "
            f"{case['hb_amplitude_c']:.3f} c_b,\nnormal form {case['predicted_amplitude_c']:.3f} "
            f"c_b; {_offset_words(settle)}",
            fontsize=9,
        )
    else:
        _orbit_axes(
            axes[0],
            bearing,
            [
                (f"start {r['start_factor']:g}× ({run_words(r)})", r["_xy"], col)
                for r, col in zip(runs, ("tab:green", "tab:red"))
            ],
            small,
            False,
        )
        axes[0].set_title(
            f"{head}: Ω_fold = {v['omega_fold_over_omega_th'] or math.nan:.4f} Ω_th\n"
            + wrap(
                f"Ω = {case['simulated_speed_over_omega_th']:.4f} Ω_th: started inside "
                f"({SUB_STARTS[0]:g}×) and outside ({SUB_STARTS[1]:g}×) the unstable cycle "
                f"({case['hb_amplitude_c']:.3f} c_b)",
                70,
            ),
            fontsize=9,
        )
    if jump:
        r = jump[0]
        large = case["_cycles"]["large"]
        _orbit_axes(
            axes[1],
            bearing,
            [("simulated (start on the fold's cycle)", r["_xy"], "tab:red", "points")],
            large,
            False,
        )
        target = (
            f"the branch's large stable cycle {v['jump_amplitude_c']:.3f} c_b"
            if large
            else f"no large stable cycle on the branch ({v['branch_stop']})"
        )
        axes[1].set_title(
            wrap(
                f"just above Ω_jump = {v['omega_jump_over_omega_th']:.4f} Ω_th: Ω = "
                f"{r['speed_over_omega_th']:.4f} Ω_th, {run_words(r)}",
                80,
            )
            + f"\n{wrap(target, 80)}",
            fontsize=9,
        )
    return fig


def _offset_words(settle):
    """How much of the starts' offset from the stable cycle is left, against Floquet's e^(−t/τ)."""
    done = [r for r in settle if "offset_left" in r]
    if not done:
        return "the starts did not run to the end"
    left = ", ".join(f"{r['offset_left']:.2f}" for r in done)
    return f"offset left {left} (Floquet e^(−t/τ): {done[0]['offset_left_floquet']:.2f})"


def _branch_figure(name, case, verdict):
    """The bifurcation diagram of the case (`rotorjax.plot.bifurcation`), with the verdict's
    speeds marked and each transient drawn as an arrow from its start to its end amplitude. When
    the branch spans much more than the speeds simulated, a second panel zooms on them."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .. import plot

    v = case["verdict"]
    b = verdict.branch
    rpm = 60 / (2 * math.pi)
    w_th = case["omega_th_rad_s"]
    marks = [
        (v[key] * w_th * rpm, f"{label} = {v[key]:.4f} Ω_th", colour)
        for key, label, colour in (
            ("omega_fold_over_omega_th", "Ω_fold", "tab:purple"),
            ("omega_jump_over_omega_th", "Ω_jump", "tab:orange"),
            ("omega_limit_over_omega_th", "Ω_limit", "tab:green"),
        )
        if v[key] is not None
    ]
    xs = [w_th * rpm] + [m[0] for m in marks]
    xs += [r["speed_over_omega_th"] * w_th * rpm for r in case["runs"]]
    lo, hi = min(xs), max(xs)
    pad = 0.3 * (hi - lo)
    lo, hi = lo - pad, hi + pad
    om = np.asarray(b.omega) * rpm
    zoom = float(np.ptp(np.append(om, w_th * rpm))) > 3 * (hi - lo)
    fig = Figure(figsize=(13.0 if zoom else 7.5, 5.2), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2 if zoom else 1, squeeze=False)[0]
    for n_ax, ax in enumerate(axes):
        plot.bifurcation(b, speed_unit="rpm", ax=ax)
        for x, label, colour in marks:
            ax.axvline(x, color=colour, lw=1, ls="-.", label=label)
        for r in case["runs"]:
            x = r["speed_over_omega_th"] * w_th * rpm
            end = r["final_amplitude_c"]
            if r["ended_by"] != "t_end" or end is None:  # to the wall: off the zoomed panel
                end = 1.0
            ax.annotate(
                "",
                (x, end),
                (x, r["start_amplitude_c"]),
                arrowprops={"arrowstyle": "->", "color": "tab:blue", "lw": 1.2},
            )
        ax.plot([], [], color="tab:blue", lw=1.2, label="simulated: start → end amplitude")
        if n_ax == 1:
            near = (om >= lo) & (om <= hi)
            top = [r["start_amplitude_c"] for r in case["runs"]]
            top += [r["final_amplitude_c"] or 0.0 for r in case["runs"]]
            clearance = float(verdict.amplitude_limit) / v["amplitude_limit_c"]
            top += list(np.asarray(b.amplitude)[near] / clearance)
            ax.set_xlim(lo, hi)
            ax.set_ylim(-0.02, 1.25 * max(top))
            ax.set_title("near the speeds simulated", fontsize=10)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(
        f"{name} case (K̄ = {case['stiffness_bar']:g}, Γ = {case['gamma']:g}): verdict "
        f"{v['outcome']}; branch by harmonic balance, H = {v['n_harmonics']}",
        fontsize=11,
    )
    return fig


def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


def run(args) -> int:
    import jax.numpy as jnp
    import numpy as np

    from .. import _dimensionless as dimensionless, plot
    from ..analysis import PeriodicOrbitError, sweep

    t_start = time.perf_counter()
    cfg = QUICK if args.quick else FULL
    out = output_folder(args.out)
    files = {
        "stability": out / "stability.png",
        "whirl_ratio": out / "whirl_ratio.png",
        "supercritical": out / "supercritical.png",
        "subcritical": out / "subcritical.png",
        "supercritical_branch": out / "supercritical_branch.png",
        "subcritical_branch": out / "subcritical_branch.png",
        "sweep": out / "sweep.csv",
        "summary": out / "summary.json",
    }

    make = make_system(cfg["grid"])
    probe = make({"gamma": SUB_CASE["gamma"], "stiffness_bar": SUB_CASE["stiffness_bar"]})
    c = float(probe.bearings[0].clearance)
    speed_unit = math.sqrt(dimensionless.G / c)  # Ω for Ω̄ = 1 [rad/s]
    print(
        "rotorjax demo: Jeffcott rotor on lemon-bore bearings "
        f"(M = {float(probe.rotor_mass()):g} kg, R = {float(probe.bearings[0].radius):g} m, "
        f"c_b = {c * 1e6:.0f} µm, L/D = {float(probe.bearings[0].slenderness):g}, "
        f"preload {float(probe.bearings[0].preload):g}, grid "
        f"{cfg['grid'][0]}x{cfg['grid'][1]}{', quick' if args.quick else ''})"
    )

    # 1. One sweep: the Γ lines at each K̄, then the two cases (one compiled program).
    n = cfg["n_gamma"]
    gammas = np.geomspace(*GAMMA_RANGE, n)
    g_all = np.concatenate(
        [gammas for _ in STIFFNESSES] + [[SUPER_CASE["gamma"], SUB_CASE["gamma"]]]
    )
    k_all = np.concatenate(
        [np.full(n, k) for k in STIFFNESSES]
        + [[SUPER_CASE["stiffness_bar"], SUB_CASE["stiffness_bar"]]]
    )
    params = {"gamma": jnp.asarray(g_all), "stiffness_bar": jnp.asarray(k_all)}
    omega_range = (SPEED_BAR_RANGE[0] * speed_unit, SPEED_BAR_RANGE[1] * speed_unit)
    print(
        f"  sweep: {len(g_all)} points (Γ = {GAMMA_RANGE[0]:g}…{GAMMA_RANGE[1]:g} at "
        f"K̄ = {', '.join(f'{k:g}' for k in STIFFNESSES)}, and the two cases) ...",
        flush=True,
    )
    t0 = time.perf_counter()
    res = sweep(make, params, omega_range, n_scan=N_SCAN, chunk_size=len(g_all))
    t_sweep = time.perf_counter() - t0
    res.to_csv(files["sweep"])

    def take(i0, i1):
        return _subset(res, slice(i0, i1))

    lines = [take(j * n, (j + 1) * n) for j in range(len(STIFFNESSES))]
    labels = [f"K̄ = {k:g}" for k in STIFFNESSES]
    fig = plot.threshold_chart(lines, labels, title="Jeffcott rotor, lemon bore: threshold speed")
    fig.savefig(files["stability"], dpi=120)
    fig = plot.whirl_ratio_chart(lines, labels, title="Jeffcott rotor, lemon bore: whirl ratio")
    fig.savefig(files["whirl_ratio"], dpi=120)

    line_docs = []
    for k, line in zip(STIFFNESSES, lines):
        types = line.bifurcation_type
        stretches = _stretches(gammas, types)
        line_docs.append({"stiffness_bar": k, "stretches": stretches})

    # 2. The two cases: the global verdict (the branch of cycles by harmonic balance), then
    # transients that check it.
    # Each transient is one compiled program that runs without the GIL: they run side by side,
    # one per core, while the second case's branch is continued (simulate issues no warnings, so
    # the warnings that branch records are its own). The subcritical case goes first: its start
    # outside the unstable cycle grows to a large whirl, the longest run.
    i_sup, i_sub = len(g_all) - 2, len(g_all) - 1
    cases, sims, branches = {}, {}, {}
    t0 = time.perf_counter()
    with ThreadPoolExecutor(_workers()) as pool:
        for name, i, spec in (
            ("subcritical", i_sub, SUB_CASE),
            ("supercritical", i_sup, SUPER_CASE),
        ):
            if not res.found[i]:
                print(
                    f"rotorjax demo: error: the {name} case {spec}: {res.messages[i]}",
                    file=sys.stderr,
                )
                return 1
            print(
                f"  {name} case (K̄ = {spec['stiffness_bar']:g}, Γ = {spec['gamma']:g}): the "
                "branch of cycles by harmonic balance, and transients ...",
                flush=True,
            )
            h = res.hopf_result(i)
            try:
                case, runs = _run_case(h, cfg, c, pool)
            except (PeriodicOrbitError, ValueError) as e:
                print(f"rotorjax demo: error: the {name} case {spec}: {e}", file=sys.stderr)
                return 1
            case = {"gamma": spec["gamma"], "stiffness_bar": spec["stiffness_bar"], **case}
            case["omega_bar_th"] = float(res.omega_bar_th[i, 0])
            if case["type"] != name:
                print(
                    f"rotorjax demo: error: the {name} case {spec} is {case['type']} on the "
                    f"{cfg['grid'][0]}x{cfg['grid'][1]} grid",
                    file=sys.stderr,
                )
                return 1
            cases[name], sims[name], branches[name] = case, runs, case.pop("_verdict")
        for name, futures in sims.items():
            try:
                sims[name] = [f.result() for f in futures]
            except ValueError as e:
                print(f"rotorjax demo: error: the {name} case's transients: {e}", file=sys.stderr)
                return 1
            _finish_case(cases[name], sims[name])
    t_sim = time.perf_counter() - t0
    cases = {name: cases[name] for name in ("supercritical", "subcritical")}

    bearing = probe.bearings[0]
    for name in ("supercritical", "subcritical"):
        _case_figure(name, cases[name], sims[name], bearing).savefig(files[name], dpi=120)
        _branch_figure(name, cases[name], branches[name]).savefig(files[f"{name}_branch"], dpi=120)

    # 3. Summary.
    summary = {
        "model": {
            "description": "Jeffcott rotor on two lemon-bore bearings (rotorjax.presets."
            "jeffcott_from_groups), rigid pedestals",
            "rotor_mass_kg": float(probe.rotor_mass()),
            "radius_m": float(probe.bearings[0].radius),
            "clearance_m": c,
            "slenderness_L_over_D": float(probe.bearings[0].slenderness),
            "preload": float(probe.bearings[0].preload),
            "grid": list(cfg["grid"]),
        },
        "quick": bool(args.quick),
        "sweep": {
            "points": len(g_all),
            "gamma": gammas.tolist(),
            "omega_bar_range": list(SPEED_BAR_RANGE),
            "lines": line_docs,
            "failed_points": int((~res.found).sum()),
        },
        "cases": {
            k: {kk: vv for kk, vv in v.items() if not kk.startswith("_")} for k, v in cases.items()
        },
        "timing_s": {
            "sweep": t_sweep,
            "branches_and_transients": t_sim,
            "total": time.perf_counter() - t_start,
        },
        "files": {k: str(p) for k, p in files.items()},
    }
    files["summary"].write_text(json.dumps(summary, indent=2))
    print(demo_text(lines, line_docs, cases))
    print(
        f"  timing: sweep {t_sweep:.1f} s, branches and transients {t_sim:.1f} s, "
        f"total {time.perf_counter() - t_start:.1f} s (a first run is mostly compilation; later runs "
        "load the compiled programs from the cache)"
    )
    print(f"  wrote {len(files)} files to {out}/:")
    for p in files.values():
        print(f"    {p}")
    return 0


def _subset(res, sl):
    """Rows `sl` of a SweepResult (the table only; enough for the charts)."""
    import jax

    return jax.tree_util.tree_map(lambda x: x[sl] if getattr(x, "ndim", 0) > 0 else x, res)


def _stretches(gammas, types):
    """[(type, Γ_first, Γ_last)] runs of equal type along the Γ line."""
    out = []
    for g, t in zip(gammas, types):
        if out and out[-1]["type"] == t:
            out[-1]["gamma_to"] = float(g)
        else:
            out.append({"type": t, "gamma_from": float(g), "gamma_to": float(g)})
    return out
