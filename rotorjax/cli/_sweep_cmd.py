"""`rotorjax sweep`: Ω_th, the Hopf type, the whirl ratio (and the nonlinear verdict) of a model file
over a grid of its fields.

Every point is the model file with the swept fields set, read and validated by the same reader as
`rotorjax stability` (so a value out of range is reported with its key). The points must share one
model structure (grid, bearing type, number of nodes); their systems are stacked and
`rotorjax.analysis.sweep` runs them as one compiled `vmap` per chunk.
"""

from __future__ import annotations

import copy
import itertools
import json
import math
import sys

from ..model import _bearing as _model, _system as _system_model
from ..model._bearing import RPM, ModelError
from ._report import output_folder, sweep_table

HELP = "sweep a model file's fields: threshold speed, Hopf type, whirl ratio, nonlinear verdict"
DESCRIPTION = """\
Run the threshold-speed and Hopf analysis of a system model (TOML, as for `rotorjax stability`)
at every point of a grid of its fields, and write the table (CSV and JSON) and the chart (PNG):
Ω̄_th = Ω_th √(c_b/g) against the first field, supercritical stretches solid, subcritical dashed,
one line per value of the second field. With --verdict, each point also gets its nonlinear
verdict (rotorjax.analysis.nonlinear_verdict: the branch of limit cycles by harmonic balance):
benign, hard (with Ω_jump) or subcritical (with Ω_fold), and the chart draws the Ω̄_fold and
Ω̄_jump lines beside Ω̄_th (this costs a branch continuation per point: about a second each on
an 8x32 grid, after the first).

FIELD is a key of the model file, as TABLE.KEY: bearing.viscosity, bearing.clearance,
jeffcott.shaft_stiffness, pedestal.stiffness_x, ...; on a TTMM rotor, bearing.KEY sets every
[[bearing]] and bearing[K].KEY (also segment[K].KEY, disk[K].KEY) one of them. For a Jeffcott
model in the groups form, gamma (or Γ) and stiffness_bar (or K̄) stand for jeffcott.gamma and
jeffcott.stiffness_bar. Several --vary fields (comma-separated) make a grid, the first varying
fastest. Values are in the model file's units (SI; speeds in rpm).

examples:
  rotorjax sweep examples/jeffcott.toml --vary bearing.viscosity=0.005:0.05:12 --log
  rotorjax sweep examples/jeffcott_groups.toml --vary gamma=0.05:5:16,stiffness_bar=1:5:2 --log --verdict
"""

DEFAULT_OUT = "rotorjax-sweep"
DEFAULT_CHUNK = 8
"""Points per compiled call: the progress bar moves once per chunk, and every chunk reuses the
one compiled program."""
ALIASES = {
    "gamma": "jeffcott.gamma",
    "Γ": "jeffcott.gamma",
    "stiffness_bar": "jeffcott.stiffness_bar",
    "K̄": "jeffcott.stiffness_bar",
    "Kbar": "jeffcott.stiffness_bar",
}
MAX_POINTS = 10_000


def configure(parser) -> None:
    parser.add_argument("model", metavar="MODEL.toml", help="the system model file")
    parser.add_argument(
        "--vary",
        required=True,
        metavar="FIELD=LO:HI:N[,FIELD=LO:HI:N]",
        help="the fields to sweep: N values from LO to HI (see the description)",
    )
    parser.add_argument(
        "--log", action="store_true", help="geometric spacing (LO, HI > 0) and a log x axis"
    )
    parser.add_argument(
        "--verdict",
        action="store_true",
        help="also the nonlinear verdict per point (benign, hard, subcritical; Ω_fold, Ω_jump)",
    )
    parser.add_argument(
        "--range",
        metavar="LO:HI",
        help="the Ω_th search range [rpm] (default: the model's analysis.speed_range)",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=DEFAULT_OUT,
        help=f"output folder (default ./{DEFAULT_OUT}, created if missing)",
    )
    parser.add_argument(
        "--chunk",
        type=int,
        default=DEFAULT_CHUNK,
        metavar="N",
        help=f"points per compiled call (default {DEFAULT_CHUNK})",
    )
    parser.add_argument("--json", action="store_true", help="print the table as JSON")


def _number(text, what):
    try:
        x = float(text)
    except ValueError:
        raise ModelError(f"{what} = {text!r} is invalid: must be a number") from None
    if not math.isfinite(x):
        raise ModelError(f"{what} = {text!r} is invalid: must be finite")
    return x


def parse_vary(text: str, log: bool) -> list[tuple[str, list[float]]]:
    """`FIELD=LO:HI:N[,FIELD=...]` → [(field, values)], checked: N an integer ≥ 1, LO < HI when
    N > 1, LO, HI > 0 with `log`, each field once."""
    import numpy as np

    out = []
    for part in text.split(","):
        part = part.strip()
        name, eq, spec = part.partition("=")
        name = name.strip()
        if not eq or not name:
            raise ModelError(f"--vary {part!r} is invalid: must be FIELD=LO:HI:N")
        bits = spec.split(":")
        if len(bits) != 3:
            raise ModelError(f"--vary {part!r} is invalid: the values must be LO:HI:N")
        lo = _number(bits[0], f"--vary {name} LO")
        hi = _number(bits[1], f"--vary {name} HI")
        try:
            n = int(bits[2])
        except ValueError:
            raise ModelError(
                f"--vary {name} N = {bits[2]!r} is invalid: must be an integer >= 1"
            ) from None
        if n < 1:
            raise ModelError(f"--vary {name} N = {n} is invalid: must be an integer >= 1")
        if n > 1 and not lo < hi:
            raise ModelError(f"--vary {name} = {lo:g}:{hi:g} is invalid: must have LO < HI")
        if log and not (lo > 0 and hi > 0):
            raise ModelError(
                f"--vary {name} = {lo:g}:{hi:g} is invalid with --log: LO and HI must be > 0"
            )
        field = ALIASES.get(name, name)
        if any(f == field for f, _ in out):
            raise ModelError(f"--vary {name} is given twice")
        values = (np.geomspace if log else np.linspace)(lo, hi, n) if n > 1 else np.array([lo])
        out.append((field, [float(v) for v in values]))
    return out


def _targets(data: dict, field: str, kind: str) -> list[tuple[dict, str]]:
    """The (table, key) pairs that `field` sets in the model's TOML `data`."""
    table, dot, key = field.rpartition(".")
    if not dot or not table or not key:
        raise ModelError(
            f"--vary {field} is invalid: a field is TABLE.KEY (e.g. bearing.viscosity)"
            + (" or gamma / stiffness_bar" if kind == "jeffcott" else "")
        )
    index = None
    if table.endswith("]") and "[" in table:
        table, _, k = table[:-1].partition("[")
        try:
            index = int(k)
        except ValueError:
            raise ModelError(f"--vary {field} is invalid: [{k}] must be an integer") from None
    if table not in data:
        raise ModelError(
            f"--vary {field} is invalid: the model has no [{table}] table (tables: "
            + ", ".join(data)
            + ")"
        )
    t = data[table]
    tables = t if isinstance(t, list) else [t]
    if index is not None:
        if not isinstance(t, list):
            raise ModelError(f"--vary {field} is invalid: [{table}] is one table, not a list")
        if not 0 <= index < len(t):
            raise ModelError(
                f"--vary {field} is invalid: the model has {len(t)} [[{table}]] tables "
                f"(indices 0..{len(t) - 1})"
            )
        tables = [t[index]]
    if key in ("type", "grid", "pads", "grooves", "node", "count", "kind", "name"):
        raise ModelError(
            f"--vary {field} is invalid: {key} sets the model's structure, and a sweep needs one "
            "structure; sweep a number (e.g. bearing.viscosity)"
        )
    return [(tb, key) for tb in tables]


def build_points(data: dict, vary, where: str, source: str):
    """The model of every grid point, the first field fastest. **Returns** `(points, models)`:
    the field values per point and the `SystemModel`s."""
    kind = data.get("model", {}).get("kind")
    fields = [f for f, _ in vary]
    for f in fields:
        _targets(data, f, kind)  # check every field before any work
    grid = list(itertools.product(*[vals for _, vals in reversed(vary)]))
    if len(grid) > MAX_POINTS:
        raise ModelError(f"--vary gives {len(grid)} points; at most {MAX_POINTS}")
    points, models = [], []
    for combo in grid:
        point = dict(zip(reversed(fields), combo, strict=True))
        d = copy.deepcopy(data)
        for f, x in point.items():
            for tb, key in _targets(d, f, kind):
                tb[key] = x
        label = ", ".join(f"{f} = {point[f]:g}" for f in fields)
        try:
            models.append(_system_model.system_model_from_data(d, where, source))
        except ModelError as e:
            raise ModelError(f"at {label}: {e}") from None
        points.append({f: point[f] for f in fields})
    return points, models


LEAVES = "system_leaves"
"""The sweep parameter that carries the stacked model leaves (`stack_systems`); it is taken out
of the result's `params` before the table is written."""


def _point_system(point, treedef, static):
    """One point's system from its rows of the stacked leaves (`point[LEAVES]`)."""
    import equinox as eqx
    import jax

    return eqx.combine(jax.tree_util.tree_unflatten(treedef, list(point[LEAVES])), static)


def stack_systems(models, fields):
    """`(make, leaves)`: every float leaf of the points' systems stacked along a new leading axis
    (`leaves`, a tuple of arrays with one row per point), and `make(point)`, which rebuilds one
    point's system from `point[LEAVES]`, its rows. The leaves travel as a sweep parameter and
    `make` is a `functools.partial` of a module-level function over the shared structure, so the
    sweep's compiled program can be keyed and kept on disk (`rotorjax._programs`), as a closure
    over the arrays could not. **Raises:** `ModelError` when the points do not share one
    structure."""
    import functools

    import equinox as eqx
    import jax
    import numpy as np

    def numeric(x):
        return eqx.is_array(x) or (isinstance(x, float) and not isinstance(x, bool))

    systems = [m.system for m in models]
    dyn0, static0 = eqx.partition(systems[0], numeric)
    leaves0, treedef = jax.tree_util.tree_flatten(dyn0)
    columns = [[np.asarray(x)] for x in leaves0]
    for s in systems[1:]:
        dyn, static = eqx.partition(s, numeric)
        leaves, td = jax.tree_util.tree_flatten(dyn)
        same = td == treedef and all(
            np.shape(a) == np.shape(b) for a, b in zip(leaves, leaves0, strict=True)
        )
        if not same or not eqx.tree_equal(static, static0):
            raise ModelError(
                f"--vary {', '.join(fields)} changes the model's structure between points; a "
                "sweep needs one structure"
            )
        for col, x in zip(columns, leaves, strict=True):
            col.append(np.asarray(x))
    stacked = tuple(np.stack(col) for col in columns)
    return functools.partial(_point_system, treedef=treedef, static=static0), stacked


def _range(args, models):
    if args.range is None:
        lo, hi = models[0].analysis.speed_range_rpm
    else:
        bits = args.range.split(":")
        if len(bits) != 2:
            raise ModelError(f"--range {args.range!r} is invalid: must be LO:HI [rpm]")
        lo, hi = (_number(b, "--range") for b in bits)
        if not 0 < lo < hi:
            raise ModelError(f"--range {args.range!r} is invalid: must have 0 < LO < HI [rpm]")
    return lo, hi


def _subset(res, rows):
    """Rows `rows` of a SweepResult (the table and verdict; enough for the charts)."""
    import jax
    import numpy as np

    rows = np.asarray(rows)

    def take(x):
        if isinstance(x, np.ndarray | jax.Array) and x.ndim > 0:
            return x[rows]
        return x

    return jax.tree_util.tree_map(take, res)


def run(args) -> int:
    import equinox as eqx
    import numpy as np

    from .. import plot
    from ..analysis import sweep

    if args.chunk < 1:
        raise ModelError(f"--chunk = {args.chunk} is invalid: must be an integer >= 1")
    p, data = _model.load_toml(args.model)
    vary = parse_vary(args.vary, args.log)
    fields = [f for f, _ in vary]
    points, models = build_points(data, vary, f"{p.name}: ", str(p))
    make, leaves = stack_systems(models, fields)
    lo, hi = _range(args, models)
    out = output_folder(args.out)
    n = len(points)
    params = {f: np.array([pt[f] for pt in points]) for f in fields}
    params[LEAVES] = leaves
    print(
        f"rotorjax sweep: {p.name}, {n} points ("
        + ", ".join(f"{f} = {v[0]:g}…{v[-1]:g} ({len(v)})" for f, v in vary)
        + f"), Ω_th searched in {lo:g}–{hi:g} rpm"
        + (", with the nonlinear verdict" if args.verdict else "")
        + " ...",
        file=sys.stderr,
        flush=True,
    )
    res = sweep(
        make,
        params,
        (lo * RPM, hi * RPM),
        chunk_size=min(args.chunk, n),
        progress=True,
        verdict=bool(args.verdict),
    )
    res = eqx.tree_at(lambda r: r.params, res, {f: res.params[f] for f in fields})
    files = {"csv": out / "sweep.csv", "json": out / "sweep.json", "chart": out / "sweep.png"}
    res.to_csv(files["csv"])
    rows = res.rows()
    doc = {
        "model": str(p),
        "vary": [{"field": f, "values": v} for f, v in vary],
        "log": bool(args.log),
        "speed_range_rpm": [lo, hi],
        "verdict": bool(args.verdict),
        "points": n,
        "found": int(np.sum(res.found)),
        "rows": rows,
        "files": {k: str(v) for k, v in files.items()},
    }
    files["json"].write_text(json.dumps(doc, indent=1))

    x = fields[0]
    if len(fields) == 1:
        lines, labels = [res], [None]
    else:
        n0 = len(vary[0][1])
        lines, labels = [], []
        for j in range(n // n0):
            lines.append(_subset(res, range(j * n0, (j + 1) * n0)))
            rest = points[j * n0]
            labels.append(", ".join(f"{f} = {rest[f]:g}" for f in fields[1:]))
    title = f"{models[0].name or p.name}\nsweep of {x}"
    if args.verdict:
        fig = plot.verdict_chart(lines, labels, x=x, title=title, log_x=bool(args.log))
    else:
        fig = plot.threshold_chart(lines, labels, x=x, title=title, log_x=bool(args.log))
    fig.savefig(files["chart"], dpi=120)

    if args.json:
        print(json.dumps(doc, indent=1))
    else:
        print(sweep_table(res, fields, points, args.verdict))
        print(f"  {int(np.sum(res.found))} of {n} points have a Hopf point in the range")
        print(f"  wrote {out}/: " + ", ".join(v.name for v in files.values()))
    return 0
