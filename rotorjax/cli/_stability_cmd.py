"""`rotorjax stability`: equilibrium, least-damped modes and the threshold speed of a system model."""

from __future__ import annotations

import json
import math
import sys

from ..model import _bearing as _model, _system as _system_model
from ..model._bearing import RPM, ModelError
from ._progress import step
from ._report import MAX_FREQUENCY_RATIO, failure, safe_print, stability_text

HELP = "linear stability of a rotor-bearing model: equilibrium, modes, threshold speed, Campbell"
DESCRIPTION = """\
Read a system model (TOML: a Jeffcott rotor or a TTMM rotor on fluid-film bearings and pedestals)
and print, at one speed,
  - the equilibrium of the balanced rotor: each journal's eccentricity ratio and its position
    relative to the bearing centre;
  - the N least-damped modes: damped frequency (Hz and rpm), damping ratio, log decrement, and
    the whirl direction (forward/backward) from the journal orbit of the eigenvector;
and over the speed range the threshold speed of instability Ω_th (the Hopf point of the extended
system f(q, Ω) = 0, J·v = iω·v), with the whirl frequency ω0 and the whirl ratio ω0/Ω_th.

--campbell draws the Campbell diagram (frequencies and log decrements against speed, with the 1X
line) over the range. --envelope (implies --hopf) continues the branch of limit cycles from the
Hopf point (harmonic balance, Floquet multipliers by the Magnus integral of the Jacobian:
rotorjax.analysis.continue_cycles): for a subcritical design the unstable cycle below Ω_th is
the stability envelope (the largest disturbance that still decays) and its fold the speed Ω_fold
below which no large cycle exists.
It writes the bifurcation diagram (PNG) and the branch (CSV), named by --envelope-out.
--verdict (implies --hopf) reads the nonlinear verdict off that branch (rotorjax.analysis.
nonlinear_verdict): benign, hard (with Ω_jump, where the small stable cycle folds or loses
stability before 0.3 c_b) or subcritical (with Ω_fold, the lowest speed of a large whirl).
The model file's keys are documented by rotorjax.model.schema() and on the documentation
site's model-file page; see examples/jeffcott.toml and examples/rotor.toml.

Units: SI in the model file, except speeds (speed, speed_range, --speed, --range) in rpm.

examples:
  rotorjax stability examples/jeffcott.toml
  rotorjax stability examples/jeffcott.toml --speed 5000 --modes 4 --json
  rotorjax stability examples/rotor.toml --range 2000:18000 --campbell campbell.png
  rotorjax stability examples/jeffcott.toml --envelope --envelope-out jeffcott_envelope
  rotorjax stability examples/jeffcott.toml --verdict
  rotorjax stability examples/rotor.toml --api684 --qa 2e6
"""

DEFAULT_MODES = 3
CAMPBELL_POINTS = 32
ENVELOPE_POINTS = 6
ENVELOPE_BRANCH_POINTS = 30
CSV_COLUMNS = (
    "speed_rpm",
    "omega_rad_s",
    "period_s",
    "frequency_rad_s",
    "journal_amplitude_m",
    "amplitude_per_clearance",
    "stable",
    "spectral_radius",
    "max_rub_ratio",
    "normal_form_amplitude_m",
)


def configure(parser) -> None:
    parser.add_argument("model", metavar="MODEL.toml", help="system model file")
    parser.add_argument(
        "--speed",
        metavar="RPM",
        help="speed for the equilibrium and modes [rpm] (overrides analysis.speed)",
    )
    parser.add_argument(
        "--range",
        dest="speed_range",
        metavar="LO:HI",
        help="speed range for Ω_th and the Campbell diagram [rpm], e.g. 1000:12000 (overrides "
        "analysis.speed_range)",
    )
    parser.add_argument(
        "--modes",
        metavar="N",
        default=str(DEFAULT_MODES),
        help=f"number of least-damped modes to list (default {DEFAULT_MODES})",
    )
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument(
        "--campbell", metavar="OUT.png", help="write the Campbell diagram over the range to a PNG"
    )
    parser.add_argument(
        "--hopf",
        action="store_true",
        help="also the Hopf coefficients at Ω_th: type (super/subcritical), l1, μ2 and the "
        "predicted whirl amplitude (needs rotorjax.analysis.hopf)",
    )
    parser.add_argument(
        "--envelope",
        action="store_true",
        help="(implies --hopf) the normal-form amplitude at a few speeds, and the branch of limit "
        "cycles continued from the Hopf point with its Floquet stability and fold: writes "
        "PREFIX.png (bifurcation diagram) and PREFIX.csv (the branch)",
    )
    parser.add_argument(
        "--verdict",
        action="store_true",
        help="(implies --hopf) the nonlinear verdict from the branch of limit cycles (harmonic "
        "balance): benign (the whirl grows smoothly to 0.3 c_b), hard (the small cycle folds or "
        "loses stability first, at Ω_jump) or subcritical (with Ω_fold, the lowest speed of a "
        "large whirl)",
    )
    parser.add_argument(
        "--envelope-out",
        metavar="PREFIX",
        help="file prefix for --envelope (default: the model file's name + '_envelope', in the "
        "current directory)",
    )
    parser.add_argument(
        "--api684",
        action="store_true",
        help="API 684 stability at --speed (the maximum continuous speed): Level I (log "
        "decrement of the first forward mode against applied cross-coupling Q, Q_0/Q_A and δ_A "
        "against the criteria; needs --qa or the stage data) and Level II (the full model's log "
        "decrements)",
    )
    parser.add_argument(
        "--qa", metavar="N_PER_M", help="--api684: the anticipated cross-coupling Q_A [N/m]"
    )
    parser.add_argument(
        "--power",
        metavar="W1,W2",
        help="--api684 without --qa: the rated power of each stage [W], for Q_A by the API formula",
    )
    parser.add_argument(
        "--impeller-diameter",
        metavar="D1,D2",
        help="--api684: impeller (or blade pitch) diameter of each stage [m]",
    )
    parser.add_argument(
        "--restrictive-width",
        metavar="H1,H2",
        help="--api684: the smaller of diffuser and impeller discharge width (or the effective "
        "blade height) of each stage [m]",
    )
    parser.add_argument(
        "--density-ratio",
        metavar="R1,R2",
        default="1",
        help="--api684: discharge over suction gas density of each impeller (default 1)",
    )
    parser.add_argument(
        "--machine",
        choices=("compressor", "turbine"),
        default="compressor",
        help="--api684: centrifugal compressor (B_c = 3) or axial stages (B_t = 1.5)",
    )
    parser.add_argument(
        "--api-node",
        metavar="N",
        help="--api684: the node where Q acts (default the heaviest disk: the mid-span stage)",
    )
    parser.add_argument(
        "--envelope-points",
        metavar="N",
        default=str(ENVELOPE_BRANCH_POINTS),
        help=f"most cycles on the continued branch (default {ENVELOPE_BRANCH_POINTS})",
    )


# ---------------------------------------------------------------------------------------------
# Flags


def parse_range(raw, flag: str) -> tuple[float, float]:
    """A speed range flag `LO:HI` [rpm], 0 < LO < HI. **Raises** `ModelError` naming `flag`."""
    rule = "give LO:HI in rpm with 0 < LO < HI, e.g. 1000:12000"
    parts = str(raw).split(":")
    if len(parts) != 2:
        raise _model._bad(flag, raw, rule)
    lo, hi = (_model._number(s, flag, rule) for s in parts)
    if not 0 < lo < hi:
        raise _model._bad(flag, raw, rule)
    return lo, hi


def parse_count(raw, flag: str, lo: int) -> int:
    """An integer flag >= `lo`. **Raises** `ModelError` naming `flag`."""
    try:
        n = int(raw)
    except (TypeError, ValueError):
        n = lo - 1
    if n < lo:
        raise _model._bad(flag, raw, f"must be an integer >= {lo}")
    return n


def _settings(args, model) -> _system_model.AnalysisSettings:
    a = model.analysis
    lo, hi = a.speed_range_rpm
    if args.speed_range is not None:
        lo, hi = parse_range(args.speed_range, "--range")
    speed = a.speed_rpm
    if args.speed is not None:
        speed = _model._positive(args.speed, "--speed", "rpm")
    return _system_model.AnalysisSettings(speed_range_rpm=(lo, hi), speed_rpm=speed)


def _envelope_points(args) -> int:
    return parse_count(
        getattr(args, "envelope_points", ENVELOPE_BRANCH_POINTS), "--envelope-points", 3
    )


def _api684_options(args) -> dict | None:
    """The `--api684` settings, checked: `q_a` or the stage data, and `node`."""
    if not getattr(args, "api684", False):
        return None

    def numbers(raw, flag):
        rule = "give one number per stage, comma-separated, each > 0"
        vals = _model._number_list(raw, flag, rule)
        if not vals or not all(x > 0 and math.isfinite(x) for x in vals):
            raise _model._bad(flag, raw, rule)
        return vals

    out: dict = {"machine": args.machine}
    if args.qa is not None:
        out["q_a"] = _model._positive(args.qa, "--qa", "N/m")
    else:
        missing = [
            f
            for f, v in (
                ("--power", args.power),
                ("--impeller-diameter", args.impeller_diameter),
                ("--restrictive-width", args.restrictive_width),
            )
            if v is None
        ]
        if missing:
            raise ModelError(
                f"--api684 needs the anticipated cross-coupling: give --qa [N/m], or the stage "
                f"data ({', '.join(missing)} missing)"
            )
        out["power"] = numbers(args.power, "--power")
        out["diameter"] = numbers(args.impeller_diameter, "--impeller-diameter")
        out["restrictive_width"] = numbers(args.restrictive_width, "--restrictive-width")
        out["density_ratio"] = numbers(args.density_ratio, "--density-ratio")
        n = len(out["power"])
        for key, flag in (
            ("diameter", "--impeller-diameter"),
            ("restrictive_width", "--restrictive-width"),
            ("density_ratio", "--density-ratio"),
        ):
            if len(out[key]) not in (1, n):
                raise _model._bad(
                    flag, ",".join(f"{x:g}" for x in out[key]), f"give 1 or {n} values (as --power)"
                )
    if args.api_node is not None:
        try:
            out["node"] = int(args.api_node)
        except ValueError:
            raise _model._bad("--api-node", args.api_node, "must be an integer node") from None
    return out


def api684_doc(system, omega, options) -> dict:
    """`--api684`: Level I and Level II at Ω, as a document."""
    from .. import analysis

    opts = dict(options)
    machine = opts.pop("machine")
    if "q_a" not in opts:
        opts["machine"] = machine
    l1 = analysis.api684_level1(system, omega, **opts)
    l2 = analysis.api684_level2(system, omega)
    return {"level1": l1.as_dict(), "level2": l2.as_dict(), "machine": machine}


def _n_modes(args) -> int:
    return parse_count(args.modes, "--modes", 1)


# ---------------------------------------------------------------------------------------------
# The analyses


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def whirl(system, vec):
    """`rotorjax.analysis.whirl_direction` (the CLI's name for it)."""
    from ..analysis import whirl_direction

    return whirl_direction(system, vec)


def _journals(model, eq) -> list[dict]:
    import numpy as np

    from ..bearing import attitude_angle

    system = model.system
    rel = system.journal_relative(eq.q)
    out = []
    for k, (node, spec) in enumerate(zip(model.bearing_nodes, model.bearings, strict=True)):
        if model.kind == "jeffcott" and k > 0:
            break  # both journals of the symmetric rotor share one set of coordinates
        x, y = float(rel[k][0]), float(rel[k][1])
        out.append(
            {
                "bearing": k,
                "node": int(node),
                "eccentricity_ratio": float(np.asarray(eq.eccentricity)[k]),
                "x_m": x,
                "y_m": y,
                "attitude_angle_deg": math.degrees(
                    float(attitude_angle(x, y, (0.0, -1.0), eq.omega))  # gravity: load along −y
                ),
                "clearance_m": spec.clearance,
            }
        )
    return out


def _mode_rows(model, modes, n, omega_max) -> list[dict]:
    import numpy as np

    lam = np.asarray(modes.eigenvalues)
    vec = np.asarray(modes.eigenvectors)
    logdec = np.asarray(modes.log_decrement)
    zeta = np.asarray(modes.damping_ratio)
    rows = []
    for j in modes.oscillatory(MAX_FREQUENCY_RATIO * omega_max)[:n]:
        w = float(lam[j].imag)
        direction, index = whirl(model.system, vec[:, j])
        rows.append(
            {
                "eigenvalue_real_1_per_s": float(lam[j].real),
                "eigenvalue_imag_rad_s": w,
                "frequency_Hz": w / (2 * math.pi),
                "frequency_rpm": w / RPM,
                "damping_ratio": float(zeta[j]),
                "log_decrement": _finite(logdec[j]),
                "whirl": direction,
                "whirl_index": index,
            }
        )
    return rows


def _threshold_doc(th) -> dict:
    found = bool(th.found)
    doc: dict = {"found": found, "message": th.message}
    if found:
        om, w0 = float(th.omega_th), float(th.omega0)
        doc.update(
            omega_th_rad_s=om,
            speed_th_rpm=om / RPM,
            omega0_rad_s=w0,
            omega0_Hz=w0 / (2 * math.pi),
            whirl_ratio=w0 / om,
            residual=float(th.residual),
        )
    return doc


def _hopf_doc(system, settings, envelope: bool, threshold=None) -> dict:
    """The `--hopf` hook: `rotorjax.analysis.hopf`, when the library has it. `threshold`: the
    threshold already solved over the same range (reused; solved again when None)."""
    from .. import analysis

    r = analysis.hopf(system, omega_range=settings.omega_range, threshold=threshold)
    sup = bool(r.supercritical)
    om_th = float(r.omega_th)
    om_eval = (1.02 if sup else 0.98) * om_th
    doc = {
        "supercritical": sup,
        "type": "supercritical" if sup else "subcritical",
        "omega_th_rad_s": om_th,
        "speed_th_rpm": om_th / RPM,
        "omega0_rad_s": float(r.omega0),
        "l1": float(r.l1),
        "mu2": float(r.mu2),
        "amplitude_at": {
            "omega_rad_s": om_eval,
            "speed_rpm": om_eval / RPM,
            "journal_amplitude_m": _amplitudes(r.journal_amplitude(om_eval)),
        },
        "_hopf_result": r,  # for --envelope and --verdict; the caller pops it
    }
    if envelope:
        import numpy as np

        ends = (1.0, 1.1) if sup else (0.9, 1.0)
        oms = (
            om_th * np.linspace(*ends, ENVELOPE_POINTS + 1)[1:]
            if sup
            else om_th * np.linspace(*ends, ENVELOPE_POINTS + 1)[:-1]
        )
        doc["envelope"] = [
            {
                "omega_rad_s": float(o),
                "speed_rpm": float(o) / RPM,
                "journal_amplitude_m": _amplitudes(r.journal_amplitude(float(o))),
            }
            for o in oms
        ]
    return doc


def _amplitudes(a):
    import numpy as np

    a = np.asarray(a, float).reshape(-1)
    return [_finite(x) for x in a]


def cycles_doc(system, hopf_result, settings, *, points: int = ENVELOPE_BRANCH_POINTS):
    """`--envelope`: continue the limit cycles from the Hopf point. **Returns** `(doc, branch,
    envelope)`; the branch's failures are reported in `doc["stop_reason"]`, not raised."""
    from .. import analysis

    lo, hi = settings.omega_range
    try:
        branch = analysis.continue_cycles(
            system, hopf_result, (lo, hi), max_points=points, n_save=64
        )
    except (ValueError, analysis.PeriodicOrbitError) as e:
        raise SolveFailed(f"--envelope: no branch of limit cycles: {e}") from None
    env = analysis.stability_envelope(branch)
    c = min(float(b.clearance) for b in system.bearings)
    doc = {
        "points": len(branch),
        "stop_reason": branch.stop_reason,
        "reached_wall": branch.reached_wall,
        "omega_fold_rad_s": branch.omega_fold,
        "speed_fold_rpm": None if branch.omega_fold is None else branch.omega_fold / RPM,
        "events": [
            {
                "kind": e.kind,
                "omega_rad_s": e.omega,
                "speed_rpm": e.omega / RPM,
                "journal_amplitude_m": e.amplitude,
            }
            for e in branch.events
        ],
        "envelope": {
            "exists": env.exists,
            "message": env.message,
            "speed_rpm": [float(w) / RPM for w in env.omega],
            "journal_amplitude_m": [float(a) for a in env.amplitude],
        },
        "clearance_m": c,
        "flow_evaluations": branch.stats["flow_evaluations"],
    }
    return doc, branch, env


def verdict_doc(system, hopf_result, settings) -> dict:
    """`--verdict`: `rotorjax.analysis.nonlinear_verdict` over the speed range, as a document."""
    import warnings

    from .. import analysis

    lo, hi = settings.omega_range
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            v = analysis.nonlinear_verdict(system, hopf_result, omega_range=(lo, hi))
    except (ValueError, analysis.PeriodicOrbitError) as e:
        raise SolveFailed(f"--verdict: no branch of limit cycles: {e}") from None

    def speed(w):
        w = _finite(w)
        return (None, None) if w is None else (w, w / RPM)

    doc = {"outcome": v.outcome, "message": v.message}
    for key in ("omega_fold", "omega_jump", "omega_limit"):
        w, rpm = speed(getattr(v, key))
        doc[f"{key}_rad_s"] = w
        doc[f"speed_{key.removeprefix('omega_')}_rpm"] = rpm
    doc["amplitude_limit_m"] = v.amplitude_limit
    doc["jump_amplitude_m"] = _finite(v.jump_amplitude)
    doc["branch_points"] = len(v.branch)
    doc["branch_stop_reason"] = v.branch.stop_reason
    doc["max_truncation_error"] = _finite(v.branch.stats.get("max_truncation_error"))
    doc["warnings"] = [str(w.message) for w in caught]
    return doc


def _normal_form_amplitude(h, omega):
    try:
        return float(max(float(x) for x in h.journal_amplitude(omega).reshape(-1)))
    except ValueError:  # the side of Ω_th without a normal-form cycle
        return None


def write_branch_csv(path, branch, clearance):
    """The continued branch, one cycle per row (columns `CSV_COLUMNS`, SI except rpm)."""
    import csv

    h = branch.hopf
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for k in range(len(branch)):
            om = float(branch.omega[k])
            nf = _normal_form_amplitude(h, om) if h is not None else None
            w.writerow(
                [
                    f"{om / RPM:.10g}",
                    f"{om:.10g}",
                    f"{float(branch.period[k]):.10g}",
                    f"{float(branch.frequency[k]):.10g}",
                    f"{float(branch.amplitude[k]):.10g}",
                    f"{float(branch.amplitude[k]) / clearance:.10g}",
                    int(bool(branch.stable[k])),
                    f"{float(branch.spectral_radius[k]):.10g}",
                    f"{float(branch.max_rub[k]):.10g}",
                    "" if nf is None else f"{nf:.10g}",
                ]
            )


def envelope_files(model, args, branch, env, clearance) -> dict:
    """Write PREFIX.png and PREFIX.csv for `--envelope`; **returns** their names."""
    from pathlib import Path

    from .. import plot

    prefix = args.envelope_out
    if prefix is None:
        prefix = Path(args.model).stem + "_envelope"
    png, csv_path = f"{prefix}.png", f"{prefix}.csv"
    fig = plot.bifurcation(branch, envelope=env, title=model.name)
    try:
        fig.savefig(png, dpi=130)
        write_branch_csv(csv_path, branch, clearance)
    except OSError as e:
        raise ModelError(
            f"--envelope-out = {prefix} is invalid: cannot write {e.filename} ({e.strerror})"
        ) from None
    return {"png": png, "csv": csv_path}


def analyse(
    model,
    settings,
    n_modes: int,
    *,
    hopf: bool = False,
    envelope: bool = False,
    envelope_points: int = ENVELOPE_BRANCH_POINTS,
    verdict: bool = False,
    api684: dict | None = None,
):
    """Every analysis of the verb: the JSON document and the (unplotted) pieces.

    **Returns** `(doc, parts)`, with `parts` holding the library results: `equilibrium`,
    `stability`, `threshold`.
    """
    import equinox as eqx

    from .. import __version__, analysis

    system = model.system
    omega = settings.omega
    try:
        with step("the equilibrium solve"):
            eq = analysis.equilibrium(system, omega)
    except (ValueError, eqx.EquinoxRuntimeError) as e:
        raise SolveFailed(f"no equilibrium at {settings.speed_rpm:g} rpm: {failure(e)}") from None
    with step("the modes"):
        st = analysis.linear_stability(system, omega, equilibrium_result=eq)
    with step("the threshold solve"):
        th = analysis.threshold_speed(system, omega_range=settings.omega_range, throw=False)
    doc = {
        "rotorjax_version": __version__,
        "model": model.to_dict(),
        "analysis": settings.to_dict(),
        "equilibrium": {
            "residual": float(eq.residual),
            "converged": bool(eq.converged),
            "stable": bool(st.modes.stable),
            "journals": _journals(model, eq),
        },
        "modes": _mode_rows(model, st.modes, n_modes, settings.omega_range[1]),
        "threshold": _threshold_doc(th),
        "conventions": {
            "position": "journal centre relative to the bearing centre; x horizontal, y up",
            "attitude_angle": "from the load line (−y) to the eccentricity vector, positive "
            "with rotation",
            "eigenvalue": "λ = σ + iω_d of J = ∂f/∂q at the equilibrium; damping_ratio = −σ/|λ|; "
            "log_decrement = −2πσ/ω_d",
            "modes": f"the least damped with frequency < {MAX_FREQUENCY_RATIO:g} × the top of "
            "speed_range",
            "whirl": "forward = the journal orbit turns with the spin (+x towards +y); "
            "whirl_index = −ΣIm(x̂*ŷ)/Σ(|x̂|²+|ŷ|²)/2 in [−1, 1]",
        },
    }
    parts = {"equilibrium": eq, "stability": st, "threshold": th}
    if api684 is not None:
        with step("the API 684 stability analysis"):
            try:
                doc["api684"] = api684_doc(system, omega, api684)
            except ValueError as e:
                raise ModelError(f"--api684: {failure(e)}") from None
    if hopf or envelope or verdict:
        with step("the Hopf normal form"):
            doc["hopf"] = _hopf_doc(system, settings, envelope, threshold=th)
        h = doc["hopf"].pop("_hopf_result", None)
        if verdict and h is not None:
            doc["hopf"]["verdict"] = verdict_doc(system, h, settings)
        if envelope and h is not None:
            cyc, branch, env = cycles_doc(
                system,
                h,
                settings,
                points=envelope_points,
            )
            doc["hopf"]["cycles"] = cyc
            parts.update(branch=branch, envelope=env)
    return doc, parts


class SolveFailed(Exception):
    """A solve did not succeed (not an input error): exit status 1."""


def campbell_figure(model, settings, threshold, path, *, points: int = CAMPBELL_POINTS):
    """Compute the Campbell diagram over the range and save it to `path`: **returns** the
    `CampbellResult`."""
    import numpy as np

    from .. import analysis, plot

    lo, hi = settings.omega_range
    res = analysis.campbell(model.system, np.linspace(lo, hi, points))
    fig = plot.campbell(res, threshold=threshold, title=model.name)
    try:
        fig.savefig(path, dpi=130)
    except OSError as e:
        raise ModelError(
            f"--campbell = {path} is invalid: cannot write it ({e.strerror})"
        ) from None
    return res


# ---------------------------------------------------------------------------------------------
# Output


def _no_async_dispatch() -> None:
    """Run CPU computations synchronously. With JAX's asynchronous CPU dispatch, the jitted solves
    of a TTMM rotor system were seen to stall (idle, never returning) on their second call or
    inside `threshold_speed`; synchronous dispatch costs nothing measurable here."""
    import jax

    try:
        jax.config.update("jax_cpu_enable_async_dispatch", False)
    except AttributeError:  # an older JAX without the option
        pass


def run(args) -> int:
    n = _n_modes(args)
    api = _api684_options(args)
    _no_async_dispatch()
    model = _system_model.read_system_model(args.model)
    settings = _settings(args, model)
    envelope = bool(getattr(args, "envelope", False))
    points = _envelope_points(args) if envelope else ENVELOPE_BRANCH_POINTS
    try:
        doc, parts = analyse(
            model,
            settings,
            n,
            hopf=args.hopf,
            envelope=envelope,
            envelope_points=points,
            verdict=bool(getattr(args, "verdict", False)),
            api684=api,
        )
    except SolveFailed as e:
        print(f"rotorjax stability: error: {e}", file=sys.stderr)
        return 1
    if "branch" in parts:
        cy = doc["hopf"]["cycles"]
        cy["files"] = envelope_files(
            model, args, parts["branch"], parts["envelope"], cy["clearance_m"]
        )
    if args.campbell is not None:
        th = parts["threshold"]
        campbell_figure(model, settings, th if bool(th.found) else None, args.campbell)
        doc["campbell"] = {"file": str(args.campbell), "points": CAMPBELL_POINTS}
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        safe_print(stability_text(doc))
    return 0
