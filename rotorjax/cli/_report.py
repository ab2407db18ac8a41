"""What the CLI prints: the verbs' text reports, and how a failed solve is worded.

The verbs compute (through the library) and build a JSON-ready document; this module turns a
document into the text a terminal shows. A library analysis that fails raises a
`rotorjax._results.SolveError`, whose `status` names what failed: the CLI words it through that
status (`reason`: the package's one message table), never by searching the error's text.

Standard library only at import (the verbs' `--help` imports this module).
"""

from __future__ import annotations

import math
import sys

from .._constants import MAX_WHIRL_RATIO
from ..model import _bearing as _model
from ..model._bearing import RPM

MAX_FREQUENCY_RATIO = MAX_WHIRL_RATIO
"""Modes listed: damped frequency below this multiple of the top of the speed range, the cut
`threshold_speed` applies (`rotorjax._constants.MAX_WHIRL_RATIO`)."""

EXIT_FAILED = 1
"""The exit status of a verb whose solve failed (2 is bad input)."""


def failure(e: BaseException) -> str:
    """The failure in one line: the status's message for a `SolveError`; for any other error (an
    input check, a check raised inside a compiled program), its first line."""
    from .._results import SolveError

    if isinstance(e, SolveError):
        return e.reason
    lines = [m.strip() for m in str(e).strip().splitlines() if m.strip()]
    return lines[0] if lines else type(e).__name__


def output_folder(raw):
    """The `--out` folder as a `Path`, created if missing. **Raises** `ModelError` naming `--out`
    when it is empty (which would write into the current directory) or cannot be created."""
    from pathlib import Path

    if not str(raw).strip():
        raise _model.ModelError(f"--out = {str(raw)!r} is invalid: must name a folder")
    out = Path(raw)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise _model.ModelError(
            f"--out = {raw} is invalid: cannot create it ({e.strerror})"
        ) from None
    return out


def safe_print(text: str) -> None:
    try:
        print(text)
    except UnicodeEncodeError:  # a terminal that cannot show µ, ε, Ω
        sys.stdout.write(text.encode("ascii", "replace").decode("ascii") + "\n")


def bearing_text(doc: dict) -> str:
    """The human table of a `performance` document."""
    b, op, s, c = doc["bearing"], doc["operating"], doc["static"], doc["coefficients"]
    spec = _model.BearingSpec(
        type=b["type"],
        radius=b["radius_m"],
        length=b["length_m"],
        clearance=b["clearance_m"],
        viscosity=b["viscosity_Pa_s"],
        preload=b.get("preload"),
        pads=None if "pads_deg" not in b else tuple(tuple(p) for p in b["pads_deg"]),
        grooves=None if "grooves_deg" not in b else tuple(b["grooves_deg"]),
        groove_width=b.get("groove_width_deg"),
        offset=b.get("offset_m"),
        grid=None if "grid" not in b else tuple(b["grid"]),
        cavitation=b.get("cavitation"),
        n_pads=b.get("n_pads"),
        pad_arc=b.get("pad_arc_deg"),
        pivot_offset=b.get("pivot_offset"),
        load_on_pad=b.get("load_on_pad"),
        pad_mass=b.get("pad_mass_kg"),
        pad_inertia=b.get("pad_inertia_kg_m2"),
        pad_thickness=b.get("pad_thickness_m"),
        pivot_stiffness=b.get("pivot_stiffness_N_m"),
    )
    load_dir = op["load_angle_deg"]
    down = " (downwards)" if load_dir == 270.0 else ""
    lines = [
        f"Bearing: {_model.TYPE_NAMES[b['type']]}",
        f"  {spec.describe()}",
        f"Operating point: W = {op['load_N'] / 1e3:.4g} kN along θ = {load_dir:g}°{down}, "
        f"{op['speed_rpm']:.5g} rpm (Ω = {op['omega_rad_s']:.5g} rad/s)",
    ]
    if doc.get("grooves"):
        where = ", ".join(
            f"θ = {g['theta_deg']:.4g}° ({g['from_load_line_deg']:+.4g}° from the load line)"
            for g in doc["grooves"]
        )
        lines.append(f"  grooves: {where}")
    if doc.get("pads"):
        where = ", ".join(
            f"{p['start_deg']:.4g}–{p['end_deg']:.4g}° (starts {p['start_from_load_line_deg']:+.4g}° "
            f"from the load line, {p['arc_deg']:.4g}° long)"
            for p in doc["pads"]
        )
        lines.append(f"  pads: {where}")
    if doc.get("tilting_pads"):
        lines += ["", "Pads (at the static solution)"]
        lines.append(
            f"  {'pad':<4}{'pivot':>8}{'from load':>11}{'tilt':>11}{'radial load':>13}{'h_min':>9}"
        )
        lines.append(f"  {'':<4}{'deg':>8}{'deg':>11}{'mrad':>11}{'N':>13}{'µm':>9}")
        for k, p in enumerate(doc["tilting_pads"]):
            note = "" if p["loaded"] else "  carries no film pressure: tilt undetermined"
            lines.append(
                f"  {k:<4}{p['pivot_deg']:>8.1f}{p['pivot_from_load_line_deg']:>+11.1f}"
                f"{p['tilt_rad'] * 1e3:>11.4f}{p['radial_load_N']:>13.5g}"
                f"{p['h_min_m'] * 1e6:>9.2f}{note}"
            )
        lines.append("  (tilt towards +θ, closing the trailing edge; coefficients below are the")
        lines.append("   synchronously reduced ones: the pads respond at the spin speed)")
    lines += ["", "Static performance"]

    def angle(key):
        return "" if s.get(key) is None else f"at θ = {s[key]:.1f}°"

    p_max = "—" if s["p_max_Pa"] is None else f"{s['p_max_Pa'] / 1e6:10.4f}"
    d = doc["dimensionless"]
    rows = [
        ("eccentricity ratio ε", f"{s['eccentricity_ratio']:10.4f}", "", "referred to c_b"),
        ("attitude angle", f"{s['attitude_angle_deg']:10.2f}", "deg", "from the load line"),
        ("x", f"{s['x_m'] * 1e6:10.2f}", "µm", "horizontal"),
        ("y", f"{s['y_m'] * 1e6:10.2f}", "µm", "vertical, up"),
        ("Sommerfeld S", f"{s['sommerfeld']:10.4f}", "", "μNLD(R/c_b)²/W, N in rev/s"),
        ("S_o", f"{s['sommerfeld_o']:10.4f}", "", "S/2, the paper's"),
        ("specific load", f"{doc['specific_load_Pa'] / 1e6:10.4f}", "MPa", "W/(L·D)"),
        ("h_min", f"{s['h_min_m'] * 1e6:10.2f}", "µm", "minimum film " + angle("h_min_angle_deg")),
        ("p_max", p_max, "MPa", "peak film pressure " + angle("p_max_angle_deg")),
        ("power loss", f"{doc['power_loss_W'] / 1e3:10.4f}", "kW", "friction, = TΩ"),
        ("friction torque", f"{doc['friction_torque_N_m']:10.4f}", "N·m", ""),
        ("inlet flow", f"{doc['flow_inlet_m3_s'] * 6e4:10.4f}", "l/min", "into the film"),
        ("side flow", f"{doc['flow_side_m3_s'] * 6e4:10.4f}", "l/min", "out of both ends"),
        ("(R/c)f", f"{d['friction_variable']:10.4f}", "", "friction variable"),
        ("Q/(R·c·N·L)", f"{d['flow_variable']:10.4f}", "", "flow variable"),
        ("Q_s/Q", f"{d['side_flow_ratio']:10.4f}", "", "side-flow ratio"),
    ]
    for name, val, unit, note in rows:
        lines.append(f"  {name:<22}{val}  {unit:<6}{note}".rstrip())
    lines += [
        "",
        f"Dynamic coefficients   {'SI':>14}  {'':<6}  {'normalised':>10}",
    ]
    for sym, si, bar, unit, norm in (
        ("K", "K_N_per_m", "K_bar", "N/m", "K·c_b/W"),
        ("C", "C_N_s_per_m", "C_bar", "N·s/m", "C·c_b·Ω/W"),
    ):
        for ij in ("xx", "xy", "yx", "yy"):
            lines.append(
                f"  {sym}_{ij:<19}{c[si][ij]:>14.5g}  {unit:<6}  {c[bar][ij]:>10.4f}  {norm}"
            )
    lines.append(f"  (F = F0 − K·Δx − C·Δẋ; solve residual |F + W|/|W| = {s['residual']:.1e})")
    th = doc.get("thermal")
    if th:
        lines += [
            "",
            "Thermal (effective temperature, Raimondi–Boyd heat balance)",
            f"  supply {th['supply_temperature_C']:.4g} °C, rise ΔT = "
            f"{th['temperature_rise_K']:.4g} K, T_eff = {th['effective_temperature_C']:.4g} °C, "
            f"μ_eff = {th['effective_viscosity_Pa_s']:.4g} Pa·s",
            f"  heat carried by the oil {th['heat_carried_W'] / 1e3:.4g} kW, conducted "
            f"{th['heat_conducted_W'] / 1e3:.4g} kW",
        ]
    if doc.get("warnings"):
        lines += ["", "Warnings"]
        lines += [f"  [{w['code']}] {w['message']}" for w in doc["warnings"]]
    return "\n".join(lines)


def stability_text(doc: dict) -> str:
    m, a, e, t = doc["model"], doc["analysis"], doc["equilibrium"], doc["threshold"]
    lines = [
        f"Model: {m['name'] or m['kind']} ({m['file']})",
        f"  {m['kind']}: {m['n_states']} states, rotor mass {m['rotor_mass_kg']:.5g} kg, "
        f"{len(m['bearings'])} bearings",
        "",
        f"Equilibrium at {a['speed_rpm']:.6g} rpm (Ω = {a['omega_rad_s']:.6g} rad/s): "
        f"{'stable' if e['stable'] else 'UNSTABLE'} (residual {e['residual']:.1e})",
        f"  {'bearing':<8}{'node':>5}{'ε':>9}{'x [µm]':>11}{'y [µm]':>11}{'attitude':>11}",
    ]
    for j in e["journals"]:
        label = "both" if m["kind"] == "jeffcott" else str(j["bearing"])
        lines.append(
            f"  {label:<8}{j['node']:>5}{j['eccentricity_ratio']:>9.4f}{j['x_m'] * 1e6:>11.2f}"
            f"{j['y_m'] * 1e6:>11.2f}{j['attitude_angle_deg']:>10.1f}°"
        )
    lines += [
        "",
        f"Least-damped modes at {a['speed_rpm']:.6g} rpm (below {MAX_FREQUENCY_RATIO:g}× the top "
        "speed)",
        f"  {'#':>2}{'f [Hz]':>11}{'f [rpm]':>11}{'ζ':>10}{'log dec':>10}  whirl",
    ]
    for i, r in enumerate(doc["modes"]):
        ld = "—" if r["log_decrement"] is None else f"{r['log_decrement']:.4f}"
        lines.append(
            f"  {i + 1:>2}{r['frequency_Hz']:>11.3f}{r['frequency_rpm']:>11.1f}"
            f"{r['damping_ratio']:>10.4f}{ld:>10}  {r['whirl']} ({r['whirl_index']:+.2f})"
        )
    lo, hi = a["speed_range_rpm"]
    lines += ["", f"Threshold speed over {lo:.6g}–{hi:.6g} rpm"]
    if t["found"]:
        lines += [
            f"  Ω_th = {t['speed_th_rpm']:.6g} rpm ({t['omega_th_rad_s']:.6g} rad/s)",
            f"  ω0   = {t['omega0_Hz']:.5g} Hz ({t['omega0_rad_s']:.6g} rad/s)",
            f"  ω0/Ω_th = {t['whirl_ratio']:.4f}",
        ]
    else:
        lines.append(f"  {t['message']}")
    if "hopf" in doc:
        h = doc["hopf"]
        lines += ["", "Hopf bifurcation"]
        amp = ", ".join(
            "—" if x is None else f"{x * 1e6:.3g}" for x in h["amplitude_at"]["journal_amplitude_m"]
        )
        lines += [
            f"  {h['type']}: l1 = {h['l1']:.5g}, μ2 = {h['mu2']:.5g}",
            f"  Ω_th = {h['speed_th_rpm']:.6g} rpm, ω0 = {h['omega0_rad_s']:.6g} rad/s",
            f"  journal amplitude at {h['amplitude_at']['speed_rpm']:.6g} rpm: {amp} µm",
        ]
        for p in h.get("envelope", []):
            amp = ", ".join(
                "—" if x is None else f"{x * 1e6:.3g}" for x in p["journal_amplitude_m"]
            )
            lines.append(f"    {p['speed_rpm']:>10.6g} rpm: {amp} µm")
        if "verdict" in h:
            v = h["verdict"]
            lines += ["", f"Nonlinear verdict: {v['outcome']}"]
            for key, name in (("fold", "Ω_fold"), ("jump", "Ω_jump"), ("limit", "Ω_limit")):
                rpm = v[f"speed_{key}_rpm"]
                if rpm is not None:
                    lines.append(f"  {name} = {rpm:.6g} rpm ({rpm / h['speed_th_rpm']:.4f} Ω_th)")
            lines.append(f"  {v['message']}")
            for w in v["warnings"]:
                lines.append(f"  warning: {w}")
        if "cycles" in h:
            cy = h["cycles"]
            lines += [
                "",
                f"Limit cycles continued from the Hopf point ({cy['points']} cycles)",
                f"  stopped: {cy['stop_reason']}",
            ]
            for e in cy["events"]:
                lines.append(
                    f"  {e['kind'].replace('_', ' ')} at {e['speed_rpm']:.6g} rpm, journal "
                    f"amplitude {e['journal_amplitude_m'] * 1e6:.3g} µm"
                )
            env = cy["envelope"]
            lines.append(f"  stability envelope: {env['message']}")
            if "files" in cy:
                lines.append(
                    f"  bifurcation diagram: {cy['files']['png']}, branch: {cy['files']['csv']}"
                )
    if "campbell" in doc:
        lines += ["", f"Campbell diagram: {doc['campbell']['file']}"]
    if "api684" in doc:
        lines += api684_text(doc["api684"])
    return "\n".join(lines)


def simulate_text(doc: dict) -> str:
    m = doc["model"]
    ev = doc["event"]
    lines = [
        f"Model: {m['name'] or m['kind']} ({m['file']})",
        f"Transient at {doc['speed_rpm']:.6g} rpm (Ω = {doc['omega_rad_s']:.6g} rad/s), "
        f"t1 = {doc['t1_s']:.6g} s ({doc['revolutions']:.4g} rev), kick "
        f"({doc['kick_um'][0]:g}, {doc['kick_um'][1]:g}) µm",
        f"  status: {doc['status']} (t = {doc['t_final_s']:.6g} s)",
        f"  event: {'none' if ev is None else ev}"
        + ("" if doc["event_time_s"] is None else f" at t = {doc['event_time_s']:.6g} s"),
        "  final ε: "
        + ", ".join(f"{x:.4f}" for x in doc["final_eccentricity"])
        + "   (equilibrium: "
        + ", ".join(f"{x:.4f}" for x in doc["equilibrium_eccentricity"])
        + ")",
        "  peak-to-peak after transients [µm]: "
        + "; ".join(
            f"journal {k}: x {r[0] * 1e6:.4g}, y {r[1] * 1e6:.4g}"
            for k, r in enumerate(doc["peak_to_peak_m"])
        ),
        f"  dominant whirl: ω/Ω = {doc['dominant_whirl']['whirl_ratio']:.4f} "
        f"(ω = {doc['dominant_whirl']['frequency_rad_s']:.5g} rad/s)",
        "",
        "Files: " + ", ".join(doc["files"].values()),
    ]
    return "\n".join(lines)


def sweep_table(res, fields, points, verdict) -> str:
    import numpy as np

    widths = [max(len(f) + 2, 12) for f in fields]
    head = "".join(f"{f:>{w}}" for f, w in zip(fields, widths, strict=True))
    head += f"{'Ω_th [rpm]':>12}{'Ω̄_th':>8}{'ω0/Ω':>7}"
    head += f"  {'type':<14}"
    if verdict:
        head += f"{'verdict':<13}{'Ω_fold/Ω_th':>12}{'Ω_jump/Ω_th':>12}"
    rows = ["", "  " + head]
    for i, pt in enumerate(points):
        line = "".join(f"{pt[f]:>{w}.6g}" for f, w in zip(fields, widths, strict=True))
        if not res.found[i]:
            rows.append(f"  {line}  {res.messages[i]}")
            continue
        w_th = float(res.omega_th[i])
        line += f"{w_th / RPM:>12.0f}{float(res.omega_bar_th[i, 0]):>8.3f}"
        line += f"{float(res.whirl_ratio[i]):>7.3f}  {res.bifurcation_type[i]:<14}"
        if verdict:
            v = res.verdict
            line += f"{v.outcome[i]:<13}"
            for x in (float(v.omega_fold[i]), float(v.omega_jump[i])):
                line += f"{x / w_th:>12.4f}" if np.isfinite(x) else f"{'–':>12}"
        rows.append("  " + line)
    return "\n".join(rows)


def response_text(doc: dict) -> str:
    """`rotorjax response`: the unbalance, the probes' peak amplitudes and the API 684 table."""
    m = doc["model"]
    lo, hi = doc["speed_range_rpm"]
    lines = [
        f"Model: {m['name'] or m['kind']} ({m['file']})",
        f"Unbalance response, linearised at each speed, {lo:.6g}–{hi:.6g} rpm ({doc['points']} "
        "speeds)",
    ]
    for u in doc["unbalance"]:
        lines.append(
            f"  unbalance at node {u['node']}: {u['magnitude_kg_m'] * 1e3:.4g} g·m at "
            f"{u['phase_deg']:.4g}°"
        )
    op = doc["operating_range_rpm"]
    lines += ["", f"  {'probe':<22}{'max [µm 0-pk]':>15}"]
    for name, a in doc["max_amplitude_m"].items():
        lines.append(f"  {name:<22}{a * 1e6:>15.3f}")
    lines += [
        "",
        "Peaks (API 684 / API 617: AF by the half-power method"
        + (
            f"; operating range {op[0]:.6g}–{op[1]:.6g} rpm)"
            if op
            else "; give --operating for the separation margins)"
        ),
        f"  {'probe':<22}{'N_c [rpm]':>11}{'amp [µm]':>10}{'AF':>8}{'SM [%]':>9}"
        f"{'req [%]':>9}  verdict",
    ]
    if not doc["peaks"]:
        lines.append("  (no resonance peak inside the range)")
    for p in doc["peaks"]:
        af = "—" if p["amplification_factor"] is None else f"{p['amplification_factor']:.2f}"
        sm = (
            "—"
            if p["separation_margin_percent"] is None
            else f"{p['separation_margin_percent']:.1f}"
        )
        req = "—" if p["required_margin_percent"] is None else f"{p['required_margin_percent']:.1f}"
        if p["amplification_factor"] is None:
            verdict = "AF not measurable: the response stays above 0.707·peak on one side"
        elif p["meets"] is None:
            verdict = "—"
        elif p["amplification_factor"] is not None and p["amplification_factor"] < 2.5:
            verdict = "critically damped (AF < 2.5): no margin required"
        else:
            verdict = "meets" if p["meets"] else "FAILS the separation margin"
        lines.append(
            f"  {p['probe']:<22}{p['speed_rpm']:>11.1f}{p['amplitude_m'] * 1e6:>10.3f}{af:>8}"
            f"{sm:>9}{req:>9}  {verdict}"
        )
    f = doc["files"]
    lines += ["", f"Wrote {f['bode']}, {f['polar']}, {f['response']}"]
    return "\n".join(lines)


def api684_text(doc: dict) -> list[str]:
    """The `--api684` section of `rotorjax stability`."""
    l1, l2 = doc["level1"], doc["level2"]
    rpm = 60.0 / (2 * math.pi)
    q0 = (
        f"> {l1['q_N_m'][-1]:.4g} N/m (δ > 0 over the whole sweep)"
        if l1["q0_beyond_range"]
        else f"{l1['q_0_N_m']:.4g} N/m"
    )
    lines = [
        "",
        f"API 684 Level I at {l1['omega_rad_s'] * rpm:.6g} rpm (cross-coupling Q at node "
        f"{l1['node']}, first forward mode {l1['first_forward_frequency_rad_s'] / (2 * math.pi):.4g} Hz)",
        f"  Q_A (anticipated)       {l1['q_a_N_m']:.4g} N/m",
        f"  δ at Q = 0              {l1['log_decrement_at_q0_zero']:.4f}",
        f"  δ_A at Q_A              {l1['log_decrement_at_qa']:.4f}   (criterion >= "
        f"{l1['criteria']['log_decrement_min']:g})",
        f"  Q_0 (δ = 0)             {q0}",
        f"  Q_0/Q_A                 {l1['q0_over_qa']:.3g}{'+' if l1['q0_beyond_range'] else ''}"
        f"   (criterion >= {l1['criteria']['q0_over_qa_min']:g})",
        "  verdict                 " + ("passes Level I" if l1["passes"] else "Level II required"),
        "",
        f"API 684 Level II at {l2['omega_rad_s'] * rpm:.6g} rpm (full model; δ >= "
        f"{l2['log_decrement_min']:g} required)",
        f"  {'f [Hz]':>10}{'log dec':>10}  whirl",
    ]
    for mode in l2["modes"]:
        lines.append(
            f"  {mode['frequency_rad_s'] / (2 * math.pi):>10.3f}{mode['log_decrement']:>10.4f}  "
            + ("forward" if mode["forward"] else "backward")
        )
    lines.append("  verdict  " + ("passes Level II" if l2["passes"] else "FAILS Level II"))
    return lines


def _fmt(x):
    return "—" if x is None else f"{x:.6g}"


def optimise_text(doc, names, qnames) -> str:
    """The optimiser's report: the design and the quantities before and after, the requirements."""
    from .. import design

    lines = [
        f"Model: {doc['model']['name'] or doc['model']['kind']} ({doc['model']['file']})",
        f"{doc['objective']['sense']} {doc['objective']['quantity']}: {doc['status']} "
        f"({doc['n_evaluations']} evaluations) — {doc['message']}",
        "",
        f"  {'':<22}{'before':>14}{'after':>14}",
    ]
    d = doc["design"]
    for n in names:
        lo, hi = doc["bounds"][n]
        lines.append(
            f"  {n:<22}{_fmt(doc['start'][n]):>14}{_fmt(None if d is None else d[n]):>14}"
            f"   bounds [{lo:.4g}, {hi:.4g}]"
        )
    a = doc["after"]
    for q in qnames:
        label, unit = design.QUANTITIES[q]
        lines.append(
            f"  {q + (' [' + unit + ']' if unit else ''):<22}{_fmt(doc['before'][q]):>14}"
            f"{_fmt(None if a is None else a[q]):>14}   {label}"
        )
    if doc["constraints"]:
        lines += ["", "Requirements at the final design"]
        for c in doc["constraints"]:
            op = ">=" if c["kind"] == "lower" else "<="
            lines.append(
                f"  {c['quantity']} {op} {c['bound']:.6g}: {_fmt(c['value'])} "
                f"({'ok' if c['satisfied'] else 'VIOLATED'})"
            )
    if not doc["feasible"]:
        lines += [
            "",
            "INFEASIBLE: no design within the bounds meets the requirements (nothing written but the table)",
        ]
    lines += ["", "Files: " + ", ".join(doc["files"])]
    return "\n".join(lines)


def _ratio_text(x):
    return "–" if x is None else f"{x:.4f}"


def wrap(text, width):
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


def run_words(r):
    """How a demo transient ended, in words."""
    if r["ended_by"] == "t_end" and r["final_amplitude_c"] is not None:
        return f"after {r['t_end_s']:.2f} s: {r['final_amplitude_c']:.3f} c_b"
    if r["ended_by"] == "rub":
        return f"reached the wall (rub) at t = {r['t_end_s']:.2f} s"
    return f"{r['ended_by']} at t = {r['t_end_s']:.2f} s (|e| = {r['final_offset_c']:.2f} c_b)"


def demo_text(lines, line_docs, cases) -> str:
    """The demo's table: the type along each Γ line, one row per case, and each case's verdict and
    transients."""
    import numpy as np

    rows = ["", "  Γ sweep (type along Γ):"]
    for doc, line in zip(line_docs, lines):
        parts = [f"{s['type']} {s['gamma_from']:.3g}–{s['gamma_to']:.3g}" for s in doc["stretches"]]
        ob = line.omega_bar_th[:, 0]
        rng = f"Ω̄_th {np.nanmin(ob):.2f}–{np.nanmax(ob):.2f}" if np.isfinite(ob).any() else ""
        wr = line.whirl_ratio
        wrs = f"whirl {np.nanmin(wr):.2f}–{np.nanmax(wr):.2f}" if np.isfinite(wr).any() else ""
        rows.append(f"    K̄ = {doc['stiffness_bar']:g}: " + "; ".join(parts) + f"   ({rng}, {wrs})")
    rows.append("")
    head = (
        f"  {'case':<14}{'Γ':>6}{'K̄':>5}{'Ω_th [rpm]':>12}{'Ω̄_th':>7}{'ω0/Ω':>7}  {'l1 type':<14}"
        f"{'verdict':<12}{'Ω_fold/Ω_th':>12}{'Ω_jump/Ω_th':>12}"
    )
    rows.append(head)
    for name, cs in cases.items():
        v = cs["verdict"]
        rows.append(
            f"  {name:<14}{cs['gamma']:>6g}{cs['stiffness_bar']:>5g}{cs['omega_th_rpm']:>12.0f}"
            f"{cs['omega_bar_th']:>7.2f}{cs['whirl_ratio']:>7.3f}  {cs['type']:<14}"
            f"{v['outcome']:<12}{_ratio_text(v['omega_fold_over_omega_th']):>12}"
            f"{_ratio_text(v['omega_jump_over_omega_th']):>12}"
        )
    for name, cs in cases.items():
        rows.append("")
        rows.append(
            f"  {name}: {wrap(cs['verdict']['message'], 96).replace(chr(10), chr(10) + '    ')}"
        )
        for r in cs["runs"]:
            what = {
                "settle": f"on the stable branch, start {r['start_factor']:g}× its cycle",
                "jump": "just above Ω_jump, start on the fold's cycle",
                "inside": f"start {r['start_factor']:g}× the unstable cycle",
                "outside": f"start {r['start_factor']:g}× the unstable cycle",
            }[r["kind"]]
            rows.append(
                f"    simulated at {r['speed_over_omega_th']:.4f} Ω_th, {what}: "
                f"{r['start_amplitude_c']:.3f} c_b → {run_words(r)}"
                + (
                    f"; offset from the cycle left {r['offset_left']:.2f} (Floquet e^(−t/τ) "
                    f"{r['offset_left_floquet']:.2f})"
                    if "offset_left" in r
                    else ""
                )
            )
        rows.append(
            f"    harmonic balance at {cs['simulated_speed_over_omega_th']:.4f} Ω_th: "
            f"{'stable' if cs['hb_stable'] else 'unstable'} cycle {cs['hb_amplitude_c']:.3f} c_b "
            f"(normal form {cs['predicted_amplitude_c']:.3f} c_b)"
        )
        for note in cs["notes"]:
            rows.append("    note: " + wrap(note, 92).replace("\n", "\n      "))
    return "\n".join(rows)
