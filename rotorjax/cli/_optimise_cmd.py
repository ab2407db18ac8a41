"""`rotorjax optimise`: gradient-based bearing design optimisation of a system model."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from ..model import _bearing as _model, _system as _system_model
from ..model._bearing import RPM, ModelError

HELP = "optimise the bearing design of a model: raise Ω_th, make the Hopf bifurcation supercritical"
DESCRIPTION = """\
Read a system model (TOML, as for `rotorjax stability`) and change its bearing design (--vary) to
maximise or minimise one quantity (--maximise/--minimise) under requirements (--require), with
gradients from implicit differentiation through the equilibrium and Hopf-point solves
(rotorjax.design.optimise: BFGS on a bounded reparametrisation, augmented Lagrangian).

Prints the improved design and writes to --out (default optimise_out/):
  comparison.csv   before/after: every design parameter and quantity
  result.json      the same, the constraints, the history (design and objective per iterate)
  stability.png    max Re λ of the oscillatory modes against speed, before and after, with Ω_th
  orbits.png       the predicted journal limit-cycle orbits at Ω_th (Hopf normal form), before
                   and after

Parameters (--vary, comma-separated; default bounds in brackets, override with --bounds):
  preload [0.2, 0.8], slenderness (L/D) [0.4, 1.0], clearance_ratio (c_b/R) [0.7, 1.5]×start,
  viscosity [0.5, 2]×start, length [0.5, 2]×start, pedestal_stiffness, pedestal_damping
  [0.5, 2]×start.
Quantities: threshold (Ω_th), margin (Ω_th/Ω_op), log_decrement (at Ω_op), l1 (normalised first
Lyapunov coefficient: < 0 supercritical), min_film [m], max_pressure [Pa], eccentricity (all at
the operating speed Ω_op = analysis.speed or --speed).
Requirements (--require, comma-separated): supercritical, and QUANTITY>=VALUE or QUANTITY<=VALUE
in SI units, e.g. min_film>=20e-6, max_pressure<=5e6, eccentricity<=0.7, margin>=1.2.

Units: SI, except speeds (--speed, --range, the model's analysis table) in rpm.

examples:
  rotorjax optimise examples/jeffcott.toml --vary preload,slenderness --maximise threshold \\
      --require supercritical
  rotorjax optimise MODEL.toml --vary preload --bounds preload=0.3:0.7 --require min_film>=25e-6
"""

DEFAULT_BOUNDS = {
    "preload": ("abs", 0.2, 0.8),
    "slenderness": ("abs", 0.4, 1.0),
    "clearance_ratio": ("rel", 0.7, 1.5),
    "viscosity": ("rel", 0.5, 2.0),
    "length": ("rel", 0.5, 2.0),
    "clearance": ("rel", 0.7, 1.5),
    "pedestal_stiffness": ("rel", 0.5, 2.0),
    "pedestal_damping": ("rel", 0.5, 2.0),
}
ALIASES = {"ld": "slenderness", "l/d": "slenderness", "cr": "clearance_ratio"}
N_ORBIT = 200


def configure(parser) -> None:
    parser.add_argument("model", metavar="MODEL.toml", help="system model file")
    parser.add_argument(
        "--vary",
        metavar="P1,P2",
        required=True,
        help="design parameters to change, comma-separated (see above)",
    )
    parser.add_argument(
        "--bounds", metavar="P=LO:HI,...", help="bounds per parameter (SI), e.g. preload=0.3:0.7"
    )
    goal = parser.add_mutually_exclusive_group()
    goal.add_argument(
        "--maximise", metavar="QUANTITY", help="quantity to maximise (default threshold)"
    )
    goal.add_argument("--minimise", metavar="QUANTITY", help="quantity to minimise")
    parser.add_argument(
        "--require", metavar="R1,R2", help="requirements, e.g. supercritical,min_film>=20e-6"
    )
    parser.add_argument(
        "--speed", metavar="RPM", help="operating speed [rpm] (overrides analysis.speed)"
    )
    parser.add_argument(
        "--range",
        dest="speed_range",
        metavar="LO:HI",
        help="speed range of the Ω_th search [rpm] (overrides analysis.speed_range)",
    )
    parser.add_argument(
        "--max-steps", metavar="N", default="30", help="BFGS steps per outer iteration (default 30)"
    )
    parser.add_argument("--out", metavar="DIR", default="optimise_out", help="output folder")
    parser.add_argument("--json", action="store_true", help="print the result document as JSON")


# ---------------------------------------------------------------------------------------------
# Flags


def _params(raw):
    from .. import design

    names = []
    for item in raw.split(","):
        name = ALIASES.get(item.strip().lower(), item.strip().lower())
        if name not in design.PARAMETERS:
            raise _model._bad(
                "--vary",
                raw,
                f"unknown parameter {item.strip()!r}; use {', '.join(design.PARAMETERS)}",
            )
        if name in names:
            raise _model._bad("--vary", raw, f"{name} given twice")
        names.append(name)
    return names


def _bounds(raw, names, system):
    from .. import design

    given = {}
    if raw:
        rule = "give P=LO:HI,... with LO < HI, for parameters in --vary"
        for item in raw.split(","):
            if "=" not in item:
                raise _model._bad("--bounds", raw, rule)
            key, span = item.split("=", 1)
            key = ALIASES.get(key.strip().lower(), key.strip().lower())
            parts = span.split(":")
            if key not in names or len(parts) != 2:
                raise _model._bad("--bounds", raw, rule)
            lo, hi = (_model._number(s, "--bounds", rule) for s in parts)
            if not lo < hi:
                raise _model._bad("--bounds", raw, rule)
            given[key] = (lo, hi)
    out = {}
    for n in names:
        if n in given:
            out[n] = given[n]
            continue
        kind, a, b = DEFAULT_BOUNDS[n]
        if kind == "abs":
            out[n] = (a, b)
        else:
            x0 = float(design.as_parameter(n).get(system))
            out[n] = (a * x0, b * x0)
    return out


def _goal(args):
    from .. import design

    if args.minimise is not None:
        name, maximise = args.minimise, False
    else:
        name, maximise = args.maximise or "threshold", True
    flag = "--minimise" if args.minimise is not None else "--maximise"
    if name not in design.QUANTITIES:
        raise _model._bad(flag, name, f"must be one of {', '.join(design.QUANTITIES)}")
    return name, maximise


def _requirements(raw):
    from .. import design

    out = []
    if not raw:
        return out
    rule = "give supercritical or QUANTITY>=VALUE / QUANTITY<=VALUE (SI), comma-separated"
    for item in raw.split(","):
        item = item.strip()
        if item.lower() == "supercritical":
            out.append(design.supercritical())
            continue
        for op in (">=", "<="):
            if op in item:
                q, val = item.split(op, 1)
                q = q.strip().lower()
                if q not in design.QUANTITIES:
                    raise _model._bad("--require", item, f"unknown quantity {q!r}; " + rule)
                x = _model._number(val.strip(), "--require", rule)
                kw = {"lower": x} if op == ">=" else {"upper": x}
                out.append(design.Constraint(q, **kw))
                break
        else:
            raise _model._bad("--require", item, rule)
    return out


# ---------------------------------------------------------------------------------------------
# The work


def _quantities(system, settings, names):
    """The listed quantities of `system` (floats; None when a solve failed)."""
    import numpy as np

    from .. import design

    cond = design.Conditions(settings.omega_range, settings.omega)
    vals = np.asarray(design.evaluate(system, names, cond))
    return {n: (float(v) if math.isfinite(float(v)) else None) for n, v in zip(names, vals)}


def _figures(model, settings, before, after, out: Path):
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .. import analysis

    lo, hi = settings.omega_range
    fig = Figure(figsize=(7.5, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    fig2 = Figure(figsize=(10, 4.8), layout="constrained")
    FigureCanvasAgg(fig2)
    axes = fig2.subplots(1, 2)
    orbit_doc = {}
    for (label, system), color, oax in zip(
        (("before", before), ("after", after)), ("tab:red", "tab:blue"), axes
    ):
        th = analysis.threshold_speed(system, (lo, hi), throw=False)
        om = np.asarray(th.scan_omegas) / RPM
        ax.plot(om, np.asarray(th.scan_growth), "o-", color=color, ms=3, label=label)
        if bool(th.found):
            ax.axvline(float(th.omega_th) / RPM, color=color, ls="--", lw=1)
            h = analysis.hopf(system, (lo, hi), threshold=th, throw=False)
            sup = bool(h.supercritical)
            om_c = float(h.omega_th) * (1.02 if sup else 0.98)
            t = np.linspace(0.0, float(h.period(om_c)), N_ORBIT)
            c = float(system.bearings[0].clearance)
            x, y = (system.journal_path(np.asarray(h.state(om_c, t))) / c).T
            kind = "supercritical (stable cycle)" if sup else "subcritical (unstable cycle)"
            oax.plot(x, y, color=color)
            tt = np.linspace(0, 2 * np.pi, 200)
            oax.plot(np.cos(tt), np.sin(tt), color="0.4", lw=0.8)
            oax.set_title(f"{label}: {kind}\nat {om_c / RPM:.5g} rpm", fontsize=9)
            orbit_doc[label] = {"speed_rpm": om_c / RPM, "supercritical": sup}
        else:
            oax.set_title(f"{label}: no Hopf point in the range", fontsize=9)
        oax.set_aspect("equal")
        oax.set_xlabel("x / c_b")
        oax.set_ylabel("y / c_b")
        oax.grid(alpha=0.3)
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.axvline(settings.speed_rpm, color="0.3", ls=":", lw=1.2, label="operating speed")
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("max Re λ (oscillatory modes) [1/s]")
    ax.set_title(f"{model.name or model.kind}: stability before and after (dashed: Ω_th)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig2.suptitle(
        "predicted journal limit cycle at Ω_th ± 2% (Hopf normal form), journal 0 relative to its bearing"
    )
    try:
        fig.savefig(out / "stability.png", dpi=120)
        fig2.savefig(out / "orbits.png", dpi=120)
    except OSError as e:
        raise ModelError(f"--out = {out} is invalid: cannot write to it ({e.strerror})") from None
    return orbit_doc


def run(args) -> int:
    from .. import __version__, design
    from ._report import optimise_text, output_folder, safe_print
    from ._stability_cmd import _no_async_dispatch, _settings

    _no_async_dispatch()
    model = _system_model.read_system_model(args.model)
    settings = _settings(args, model)
    names = _params(args.vary)
    bounds = _bounds(args.bounds, names, model.system)
    goal, maximise = _goal(args)
    reqs = _requirements(args.require)
    try:
        max_steps = int(args.max_steps)
    except ValueError:
        max_steps = 0
    if max_steps < 1:
        raise _model._bad("--max-steps", args.max_steps, "must be an integer >= 1")
    out = output_folder(args.out)

    from ..bearing import AbstractReynoldsBearing

    res = design.optimise(
        model.system,
        names,
        goal,
        reqs,
        bounds,
        omega_range=settings.omega_range,
        omega_operating=settings.omega,
        maximise=maximise,
        max_steps=max_steps,
        throw=False,
    )
    qnames = list(design.QUANTITIES)
    if "max_pressure" in qnames and not all(
        isinstance(b, AbstractReynoldsBearing) for b in model.system.bearings
    ):
        qnames.remove("max_pressure")
    before = _quantities(model.system, settings, qnames)
    after_system = res.system if res.feasible else None
    after = _quantities(after_system, settings, qnames) if after_system is not None else None

    rows = [
        ("parameter", n, res.start[n], None if res.design is None else res.design[n]) for n in names
    ]
    rows += [("quantity", q, before[q], None if after is None else after[q]) for q in qnames]
    with open(out / "comparison.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["kind", "name", "before", "after"])
        for r in rows:
            w.writerow(
                [r[0], r[1], "" if r[2] is None else repr(r[2]), "" if r[3] is None else repr(r[3])]
            )
    orbit_doc = {}
    if after_system is not None:
        orbit_doc = _figures(model, settings, model.system, after_system, out)
    doc = {
        "rotorjax_version": __version__,
        "model": model.to_dict(),
        "analysis": settings.to_dict(),
        "objective": {"quantity": goal, "sense": "maximise" if maximise else "minimise"},
        "status": res.status,
        "feasible": res.feasible,
        "message": res.message,
        "bounds": {n: list(bounds[n]) for n in names},
        "start": res.start,
        "design": res.design,
        "last_iterate": res.last_iterate,
        "constraints": res.constraints,
        "before": before,
        "after": after,
        "n_evaluations": res.n_evaluations,
        "history": {
            "design": res.history["design"].tolist(),
            "objective": res.history["objective"].tolist(),
        },
        "orbits": orbit_doc,
        "files": [str(out / "comparison.csv"), str(out / "result.json")]
        + (
            [str(out / "stability.png"), str(out / "orbits.png")]
            if after_system is not None
            else []
        ),
    }
    doc = _json_safe(doc)
    with open(out / "result.json", "w") as f:
        json.dump(doc, f, indent=2, allow_nan=False)
    if args.json:
        print(json.dumps(doc, indent=2, allow_nan=False))
    else:
        safe_print(optimise_text(doc, names, qnames))
    return 0 if res.feasible else 1


def _json_safe(x):
    """`x` with every non-finite number (a failed solve's NaN, ±∞) as None: JSON has no NaN, and
    `json.dump` would write the invalid token `NaN`."""
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    if isinstance(x, bool | int | str) or x is None:
        return x
    kind = getattr(getattr(x, "dtype", None), "kind", "f")  # NumPy scalars keep their kind
    if kind == "b":
        return bool(x)
    if kind in "iu":
        return int(x)
    if isinstance(x, float) or hasattr(x, "__float__"):
        f = float(x)
        return f if math.isfinite(f) else None
    return x
