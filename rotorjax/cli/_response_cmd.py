"""`rotorjax response`: the linear unbalance response of a system model, with its API 684 table."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from ..model import _system as _system_model
from ..model._bearing import RPM, ModelError
from ._report import failure, output_folder, response_text, safe_print
from ._stability_cmd import _no_async_dispatch, parse_count, parse_range

HELP = "linear unbalance response: Bode and polar plots, peaks, API 684 separation margins"
DESCRIPTION = """\
Read a system model (TOML, as for `rotorjax stability`) with one or more [[unbalance]] tables,
linearise it about its equilibrium at each speed (the bearings' stiffness and damping at that
speed, by autodiff) and solve for the steady 1× response at every probe ([[probe]] tables; by
default x and y at every disk and journal). Writes to --out:
  bode.png      amplitude (µm, 0-pk) and phase lag against speed, peaks and half-power bands;
  polar.png     the response vectors traced with speed;
  response.csv  speed, then each probe's amplitude [m] and phase lag [deg];
and prints each resonance peak: its speed, amplitude, the amplification factor by the half-power
method, and, with --operating, the separation margin beside the API 617 / API 684 requirement
(none below AF 2.5; 17(1 − 1/(AF − 1.5)) % below the operating range, 10 + that above it).

Units: SI in the model file; --range and --operating in rpm.

examples:
  rotorjax response examples/rotor.toml --range 1000:20000
  rotorjax response examples/rotor.toml --range 1000:20000 --operating 5500:6500 --json
"""

DEFAULT_OUT = "rotorjax-out/response"
DEFAULT_POINTS = 200


def configure(parser) -> None:
    parser.add_argument("model", metavar="MODEL.toml", help="system model file with [[unbalance]]")
    parser.add_argument(
        "--range",
        dest="speed_range",
        metavar="LO:HI",
        help="speed range [rpm], e.g. 1000:20000 (default analysis.speed_range)",
    )
    parser.add_argument(
        "--points",
        metavar="N",
        default=str(DEFAULT_POINTS),
        help=f"number of speeds, evenly spaced (default {DEFAULT_POINTS})",
    )
    parser.add_argument(
        "--operating",
        metavar="LO:HI",
        help="the operating speed range [rpm] (minimum to maximum continuous speed), for the "
        "separation margins",
    )
    parser.add_argument("--out", default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")


class SolveFailed(Exception):
    """A solve did not succeed (not an input error): exit status 1."""


def peak_rows(peaks) -> list[dict]:
    return [
        {
            "probe": p.probe,
            "speed_rpm": p.speed / RPM,
            "omega_rad_s": p.speed,
            "amplitude_m": p.amplitude,
            "half_power_rpm": None if p.half_power is None else [x / RPM for x in p.half_power],
            "amplification_factor": p.amplification_factor,
            "separation_margin_percent": p.separation_margin,
            "required_margin_percent": p.required_margin,
            "meets": p.meets,
        }
        for p in peaks
    ]


def analyse(model, speed_range_rpm, n_points, operating_rpm, out: Path) -> dict:
    """Compute the response, write the files to `out` (an existing folder: `output_folder`);
    **returns** the JSON document."""
    import equinox as eqx
    import numpy as np

    from .. import __version__, analysis, plot

    if not model.unbalance:
        raise ModelError(
            f"{model.source}: has no [[unbalance]] table: give at least one (node, magnitude "
            "[kg·m], phase [deg]) for the response"
        )
    lo, hi = speed_range_rpm
    speeds = np.linspace(lo, hi, n_points) * RPM
    op = None if operating_rpm is None else (operating_rpm[0] * RPM, operating_rpm[1] * RPM)
    probes = model.probes or None
    try:
        res = analysis.unbalance_response(
            model.system, speeds, model.unbalance, probes, operating_range=op
        )
    except (ValueError, eqx.EquinoxRuntimeError) as e:
        raise SolveFailed(failure(e)) from None
    amp = np.asarray(res.amplitude, float)
    lag = res.phase_lag
    header = ["speed_rpm"] + [
        f"{name} {what}" for name in res.probes for what in ("amplitude_m", "phase_lag_deg")
    ]
    cols = [speeds / RPM] + [a for k in range(amp.shape[1]) for a in (amp[:, k], lag[:, k])]
    csv_path = out / "response.csv"
    np.savetxt(csv_path, np.column_stack(cols), delimiter=",", header=",".join(header), comments="")
    import matplotlib

    matplotlib.use("Agg", force=False)
    files = {"response": str(csv_path)}
    for name, make in (
        ("bode", lambda: plot.bode(res, title=model.name)),
        ("polar", lambda: plot.polar(res, title=model.name)),
    ):
        path = out / f"{name}.png"
        make().savefig(path, dpi=110)
        files[name] = str(path)
    return {
        "rotorjax_version": __version__,
        "model": model.to_dict(),
        "speed_range_rpm": [lo, hi],
        "points": n_points,
        "operating_range_rpm": None if operating_rpm is None else list(operating_rpm),
        "unbalance": [
            {
                "node": u.node,
                "magnitude_kg_m": float(u.magnitude),
                "phase_deg": math.degrees(float(u.phase)),
            }
            for u in model.unbalance
        ],
        "probes": list(res.probes),
        "peaks": peak_rows(res.peaks),
        "max_amplitude_m": {name: float(amp[:, k].max()) for k, name in enumerate(res.probes)},
        "files": files,
        "conventions": {
            "amplitude": "zero to peak [m], the steady 1× response linearised at each speed",
            "phase_lag": "the probe reads amplitude·cos(Ωt − lag); t = 0 when the unbalance "
            "reference (phase 0) points along +y",
            "amplification_factor": "N_c/(N_2 − N_1), the half-power (0.707·peak) points",
            "required_margin": "API 617/684: 0 when AF < 2.5; 17(1 − 1/(AF − 1.5)) below the "
            "operating range, 10 + 17(1 − 1/(AF − 1.5)) above it [%]",
        },
    }


def run(args) -> int:
    n = parse_count(args.points, "--points", 3)
    operating = None if args.operating is None else parse_range(args.operating, "--operating")
    _no_async_dispatch()
    model = _system_model.read_system_model(args.model)
    rng = (
        parse_range(args.speed_range, "--range")
        if args.speed_range is not None
        else model.analysis.speed_range_rpm
    )
    try:
        doc = analyse(model, rng, n, operating, output_folder(args.out))
    except SolveFailed as e:
        print(f"rotorjax response: error: {e}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        safe_print(response_text(doc))
    return 0
