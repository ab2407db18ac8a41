"""`rotorjax simulate`: a nonlinear transient from the equilibrium plus a kick, with its figures."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from ..model import _bearing as _model, _system as _system_model
from ..model._bearing import RPM, ModelError
from ._report import failure, output_folder, safe_print, simulate_text
from ._stability_cmd import _no_async_dispatch

HELP = "nonlinear transient at one speed: orbit, ε(t), spectrum and the response as CSV"
DESCRIPTION = """\
Read a system model (TOML, as for `rotorjax stability`), start from the equilibrium of the
balanced rotor at --speed plus a kick of the journals (--kick X_UM,Y_UM), integrate the nonlinear
equations of motion to --t1 seconds (or --revolutions N) and write to --out:
  orbit.png         the journal orbit inside its clearance (and the disk orbit);
  eccentricity.png  ε(t) of each journal, with the rub limit and the event;
  spectrum.png      the whirl spectrum of journal 0 over the second half of the record;
  response.csv      t [s] and every journal's x, y relative to its housing [m].
It prints the event that stopped the run (rub, or none), the final ε, the peak-to-peak amplitude
over the second half of the record, and the dominant whirl ratio ω/Ω. The model's [[unbalance]]
tables, if any, act through the run (the rotor then also whirls at 1×).

Units: SI in the model file; --speed in rpm, --t1 in s, --kick in µm.

examples:
  rotorjax simulate examples/jeffcott.toml --speed 3000 --revolutions 100
  rotorjax simulate examples/jeffcott.toml --speed 9000 --t1 2 --kick 20,0 --json
"""

DEFAULT_OUT = "rotorjax-out/simulate"
DEFAULT_KICK_UM = (10.0, 0.0)
DEFAULT_CHUNKS = 8
SAVE_PER_CHUNK = 251
SETTLE = 0.5


def configure(parser) -> None:
    parser.add_argument("model", metavar="MODEL.toml", help="system model file")
    parser.add_argument(
        "--speed", metavar="RPM", help="constant speed [rpm] (default: analysis.speed)"
    )
    span = parser.add_mutually_exclusive_group()
    span.add_argument("--t1", metavar="SECONDS", help="length of the run [s]")
    span.add_argument(
        "--revolutions", metavar="N", help="length of the run in shaft revolutions instead of --t1"
    )
    parser.add_argument(
        "--out", metavar="DIR", default=DEFAULT_OUT, help=f"output folder (default ./{DEFAULT_OUT})"
    )
    parser.add_argument(
        "--kick",
        metavar="X_UM,Y_UM",
        default=",".join(f"{k:g}" for k in DEFAULT_KICK_UM),
        help="initial offset of every journal from the equilibrium [µm] (default "
        + ",".join(f"{k:g}" for k in DEFAULT_KICK_UM)
        + ")",
    )
    parser.add_argument(
        "--chunks",
        metavar="N",
        default=str(DEFAULT_CHUNKS),
        help=f"integrate in N pieces, for the progress bar (default {DEFAULT_CHUNKS})",
    )
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


# ---------------------------------------------------------------------------------------------
# Flags


def _speed(args, model) -> float:
    if args.speed is None:
        return model.analysis.speed_rpm
    return _model._positive(args.speed, "--speed", "rpm")


def _t1(args, omega) -> float:
    if args.t1 is not None:
        return _model._positive(args.t1, "--t1", "s")
    if args.revolutions is not None:
        return (
            _model._positive(args.revolutions, "--revolutions", "revolutions") * 2 * math.pi / omega
        )
    raise ModelError("--t1 is missing: give the length of the run, --t1 SECONDS or --revolutions N")


def _kick(raw) -> tuple[float, float]:
    rule = "give X_UM,Y_UM: two numbers [µm], e.g. 10,0"
    parts = str(raw).split(",")
    if len(parts) != 2:
        raise _model._bad("--kick", raw, rule)
    return tuple(_model._number(p.strip(), "--kick", rule) for p in parts)


def _chunks(raw) -> int:
    try:
        n = int(raw)
    except (TypeError, ValueError):
        n = 0
    if not 1 <= n <= 1000:
        raise _model._bad("--chunks", raw, "must be an integer in [1, 1000]")
    return n


# ---------------------------------------------------------------------------------------------
# The run


class SolveFailed(Exception):
    """A solve did not succeed (not an input error): exit status 1."""


def initial_state(system, q_eq, kick_m):
    """`q_eq` with every journal's (x, y) moved by `kick_m` [m] (shared coordinates once)."""
    import numpy as np

    q = np.array(q_eq, dtype=float)
    seen = set()
    for k in range(len(system.bearings)):
        jx, _, jy, _ = system.index.journal(k)
        for i, d in ((int(jx), kick_m[0]), (int(jy), kick_m[1])):
            if i not in seen:
                seen.add(i)
                q[i] += d
    return q


def integrate(system, omega, q0, t1, *, chunks=DEFAULT_CHUNKS, progress=True, **kwargs):
    """`simulate` from 0 to `t1` in `chunks` pieces, each continuing from the last state, with a
    tqdm bar over the pieces. **Returns** one `SimulationResult` holding the whole record."""
    import equinox as eqx
    import jax.numpy as jnp
    from tqdm.auto import tqdm

    from ..analysis import simulate
    from ..analysis._simulate import COMPLETED

    edges = [t1 * i / chunks for i in range(chunks + 1)]
    parts = []
    q = jnp.asarray(q0)
    with tqdm(
        total=chunks, desc="simulate", unit="chunk", disable=not progress, file=sys.stderr
    ) as bar:
        for i in range(chunks):
            r = simulate(
                system,
                omega,
                q,
                edges[i + 1],
                t0=edges[i],
                n_save=SAVE_PER_CHUNK,
                throw=False,
                **kwargs,
            )
            parts.append(r)
            bar.update(1)
            if int(r.status) != COMPLETED:
                break
            q = r.q_final
    if len(parts) == 1:
        return parts[0]
    first, last = parts[0], parts[-1]
    # later pieces start where the previous one ended: drop their first saved row
    ts = jnp.concatenate([first.ts] + [p.ts[1:] for p in parts[1:]])
    qs = jnp.concatenate([first.qs] + [p.qs[1:] for p in parts[1:]])
    valid = jnp.concatenate([first.valid] + [p.valid[1:] for p in parts[1:]])
    return eqx.tree_at(
        lambda r: (r.ts, r.qs, r.valid, r.t0),
        last,
        (ts, qs, valid, first.t0),
    )


def analyse(model, speed_rpm, t1, kick_um, out: Path, *, chunks=DEFAULT_CHUNKS, progress=True):
    """Run the transient, write the files to `out` (an existing folder: `output_folder`);
    **returns** the JSON document."""
    import equinox as eqx
    import numpy as np

    from .. import __version__, analysis
    from ..analysis import _postprocess as post
    from ..plot import _transient as plot

    system = model.system.with_unbalance(model.unbalance)  # the file's [[unbalance]], if any
    omega = speed_rpm * RPM
    try:
        eq = analysis.equilibrium(model.system, omega)
    except (ValueError, eqx.EquinoxRuntimeError) as e:
        raise SolveFailed(f"no equilibrium at {speed_rpm:g} rpm: {failure(e)}") from None
    kick_m = (kick_um[0] * 1e-6, kick_um[1] * 1e-6)
    q0 = initial_state(system, eq.q, kick_m)
    try:
        ecc0 = np.asarray(system.eccentricity_ratios(q0), float)
    except Exception:  # noqa: BLE001 (a state outside the shell)
        ecc0 = np.array([np.inf])
    if not np.all(ecc0 < 1.0):
        raise ModelError(
            f"--kick = {kick_um[0]:g},{kick_um[1]:g} is invalid: it puts a journal outside its "
            "clearance (ε ≥ 1)"
        )
    res = integrate(system, omega, q0, t1, chunks=chunks, progress=progress)

    o = post.orbits(res)
    nb = o.journal.shape[0]
    header = ",".join(["t_s"] + [f"journal{k}_{a}_m" for k in range(nb) for a in ("x", "y")])
    table = np.column_stack([o.ts] + [o.journal[k][:, j] for k in range(nb) for j in (0, 1)])
    np.savetxt(out / "response.csv", table, delimiter=",", header=header, comments="")

    import matplotlib

    matplotlib.use("Agg", force=False)
    files = {}
    for name, make in (
        ("orbit", lambda: plot.orbit(res, title=model.name)),
        ("eccentricity", lambda: plot.eccentricity(res, title=model.name)),
        ("spectrum", lambda: plot.spectrum(res, settle=SETTLE)),
    ):
        path = out / f"{name}.png"
        fig = make()
        fig.savefig(path, dpi=110)
        files[name] = str(path)
    files["response"] = str(out / "response.csv")

    _, eps = post.eccentricity_history(res)
    p2p = post.peak_to_peak(res, settle=SETTLE)["journal"]
    sp = post.spectrum(res, settle=SETTLE)
    event_time = res.event_time
    return {
        "rotorjax_version": __version__,
        "model": model.to_dict(),
        "speed_rpm": speed_rpm,
        "omega_rad_s": omega,
        "t1_s": t1,
        "revolutions": t1 * omega / (2 * math.pi),
        "kick_um": list(kick_um),
        "unbalance": [
            {
                "node": u.node,
                "magnitude_kg_m": float(u.magnitude),
                "phase_deg": math.degrees(float(u.phase)),
            }
            for u in model.unbalance
        ],
        "status": res.message,
        "succeeded": bool(res.succeeded),
        "t_final_s": float(res.t_final),
        "event": res.event,
        "event_time_s": None if event_time is None else float(event_time),
        "equilibrium_eccentricity": [float(x) for x in np.asarray(eq.eccentricity)],
        "final_eccentricity": [float(x) for x in eps[-1]],
        "max_eccentricity": [float(x) for x in eps.max(axis=0)],
        "peak_to_peak_m": [[float(x) for x in row] for row in p2p],
        "dominant_whirl": {
            "frequency_rad_s": float(sp.dominant_frequency),
            "amplitude_m": float(sp.dominant_amplitude),
            "whirl_ratio": float(sp.whirl_ratio),
        },
        "files": files,
        "conventions": {
            "response.csv": "t [s], then each journal's x, y relative to its housing [m]",
            "peak_to_peak": f"journal (x, y) over the last {1 - SETTLE:g} of the record [m]",
            "whirl_ratio": "|dominant whirl frequency of journal 0| / Ω",
        },
    }


# ---------------------------------------------------------------------------------------------
# Output


def run(args) -> int:
    chunks = _chunks(args.chunks)
    kick = _kick(args.kick)
    if args.t1 is not None:
        _model._positive(args.t1, "--t1", "s")
    elif args.revolutions is not None:
        _model._positive(args.revolutions, "--revolutions", "revolutions")
    _no_async_dispatch()
    model = _system_model.read_system_model(args.model)
    speed = _speed(args, model)
    t1 = _t1(args, speed * RPM)
    try:
        doc = analyse(
            model,
            speed,
            t1,
            kick,
            output_folder(args.out),
            chunks=chunks,
            progress=not args.no_progress,
        )
    except SolveFailed as e:
        print(f"rotorjax simulate: error: {e}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        safe_print(simulate_text(doc))
    return 0
