"""The TOML model of a whole system: a Jeffcott or TTMM rotor on bearings and pedestals.

Every value is checked field by field. A bad one raises `ModelError` (from `_model`) with one line
naming the key (`rotor.toml: segment[1].length`), the value as given and the valid range; unknown
tables and keys are errors, not silently ignored. Each bearing table is read by the bearing
reader of `_model` (`_model.resolve`), so a bearing here accepts exactly the keys, defaults and
checks of `rotorjax bearing`.

**Units.** SI (m, kg, kg·m², N/m, N·s/m, Pa, Pa·s, kg/m³), except speeds in **rpm** (`speed`,
`speed_range`) and bearing pad/groove angles in degrees, as in `rotorjax bearing`.

**Schema, Jeffcott rotor** (Sect. 3.1: a disk at mid-span of a massless shaft, two identical
bearings and optional identical pedestals):

```toml
[model]
kind = "jeffcott"
name = "..."                    # optional, free text

[jeffcott]                      # SI form ...
disk_mass = 1800.0              # m_d [kg] > 0
journal_mass = 100.0            # m_j [kg] > 0, each journal
shaft_stiffness = 1.3e8         # K_S [N/m] > 0, disk to journals
# ... or the paper's groups form (presets.jeffcott_from_groups), not mixed with the SI form:
# gamma = 0.5                   # Γ = μR³L/(M c_b^2.5 g^0.5) > 0; fixes μ (no bearing.viscosity)
# stiffness_bar = 1.0           # K̄ = c_b K_S/(M g) > 0
# rotor_mass = 2000.0           # M [kg] > 0 (default 2000)
# journal_fraction = 0.05       # m_j/M per journal, in (0, 0.5) (default 0.05)

[bearing]                       # one table, both bearings; keys as in `rotorjax bearing`
type = "lemon"                  # groups form: lemon only, without viscosity and pads
radius = 0.1
...

[pedestal]                      # optional (rigid without it), the same at both bearings
mass_x = 500.0                  # [kg] > 0
mass_y = 500.0                  # [kg] > 0
stiffness_x = 1e9               # [N/m] > 0
stiffness_y = 1e9               # [N/m] > 0
damping_x = 1e5                 # [N·s/m] >= 0 (default 0)
damping_y = 1e5                 # [N·s/m] >= 0 (default 0)

[analysis]
speed_range = [1000, 9000]      # [rpm], 0 < lo < hi: the Campbell range and Ω_th search
speed = 3000                    # [rpm] > 0, optional: equilibrium and modes (default lo)
```

**Schema, TTMM rotor** (Appendix 1), nodes numbered 0..N from the left end:

```toml
[model]
kind = "rotor"

[[segment]]                     # left to right; segment k joins nodes k and k + 1
length = 0.1                    # [m] > 0
outer_diameter = 0.1            # [m] > 0
inner_diameter = 0.0            # [m], 0 <= d_i < d_o (default 0, solid)
youngs_modulus = 2.11e11        # E [Pa] > 0 (default steel 2.11e11)
shear_modulus = 8.1e10          # G [Pa] > 0 (default steel 8.1e10)
density = 7810.0                # [kg/m³] > 0 (default steel 7810)
shear_factor = 1.1              # 1/κ > 0 (default Cowper's value for the section)
count = 4                       # repeat this segment (integer >= 1, default 1)

[[disk]]                        # optional, any number
node = 4                        # 0..N
mass = 300.0                    # [kg] >= 0
diametral_inertia = 6.0         # J_D [kg·m²] >= 0
polar_inertia = 12.0            # J_P [kg·m²] >= 0

[[bearing]]                     # one per journal, at least one
node = 0                        # 0..N, each node at most once
type = "lemon"                  # ... the `rotorjax bearing` keys
[bearing.pedestal]              # optional, this bearing's pedestal: keys as [pedestal] above

[analysis]                      # as above
```

**Linear bearings and seals** (either form: `[bearing]` of a Jeffcott rotor in the SI form, or a
`[[bearing]]` with `node` of a TTMM rotor), `rotorjax.bearing.LinearBearing`:

```toml
[[bearing]]
node = 7
type = "linear"
kxx = 2e8                       # [N/m]; kyy defaults to kxx, kxy and kyx to 0
kyy = 3e8
kxy = 5e7
cxx = 2e5                       # [N·s/m]; cyy defaults to cxx, cxy and cyx to 0
# speeds = [3000, 6000, 9000]   # [rpm], optional: each coefficient then a number or a list
```

**Unbalance and probes** (either form; `rotorjax response`, and `rotorjax simulate` applies the
unbalance):

```toml
[[unbalance]]
node = 4                        # 0..N (the Jeffcott rotor: 0, the disk)
magnitude = 2.5e-3              # U = m·e [kg·m] >= 0
phase = 0.0                     # [deg], from +y towards the spin (default 0)

[[probe]]
node = 4
angle = 45.0                    # [deg], θ from +x towards +y (0: x, 90: y; default 0)
name = "disk 45"                # optional label
```
"""

from __future__ import annotations

import dataclasses
from typing import Any

from .._constants import STEEL_DENSITY, STEEL_SHEAR_MODULUS, STEEL_YOUNGS_MODULUS
from . import _bearing as _model, _linear
from ._bearing import RPM, BearingSpec, ModelError, load_toml
from ._schema import (
    ANALYSIS,
    DISK,
    JEFFCOTT,
    JEFFCOTT_GROUP_KEYS,
    JEFFCOTT_SI_KEYS,
    MODEL,
    PEDESTAL,
    SEGMENT,
    TOP_TABLES,
)

KINDS = tuple(TOP_TABLES)
MODEL_KEYS = tuple(MODEL)
PEDESTAL_KEYS = tuple(PEDESTAL)
SEGMENT_KEYS = tuple(SEGMENT)
DISK_KEYS = tuple(DISK)
ANALYSIS_KEYS = tuple(ANALYSIS)
STEEL = {
    "youngs_modulus": STEEL_YOUNGS_MODULUS,
    "shear_modulus": STEEL_SHEAR_MODULUS,
    "density": STEEL_DENSITY,
}
MAX_SEGMENTS = 2000  # a guard against a mistyped `count`; the state grows as 8 per node


@dataclasses.dataclass(frozen=True)
class AnalysisSettings:
    """The `[analysis]` table: `speed_range_rpm` (lo, hi) and `speed_rpm` (the single speed)."""

    speed_range_rpm: tuple[float, float]
    speed_rpm: float

    @property
    def omega_range(self) -> tuple[float, float]:
        """(lo, hi) [rad/s]."""
        lo, hi = self.speed_range_rpm
        return lo * RPM, hi * RPM

    @property
    def omega(self) -> float:
        """The single speed [rad/s]."""
        return self.speed_rpm * RPM

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.omega_range
        return {
            "speed_rpm": self.speed_rpm,
            "omega_rad_s": self.omega,
            "speed_range_rpm": list(self.speed_range_rpm),
            "omega_range_rad_s": [lo, hi],
        }


@dataclasses.dataclass(frozen=True)
class SystemModel:
    """A validated model file: the `system` (a `rotorjax.system` object, the balanced rotor), its
    `analysis` settings, and for reporting the `kind`, `name`, the bearing specs with their
    `bearing_nodes` (rotor node numbers; for the Jeffcott rotor both bearings share one spec), and
    `source`. `unbalance` (`rotorjax.system.Unbalance`s) and `probes` (`rotorjax.analysis.Probe`s)
    are the `[[unbalance]]` and `[[probe]]` tables: `system.with_unbalance(model.unbalance)` is the
    unbalanced rotor (`rotorjax simulate`, `rotorjax response`)."""

    kind: str
    name: str | None
    system: Any
    analysis: AnalysisSettings | None
    bearings: tuple[BearingSpec, ...]
    bearing_nodes: tuple[int, ...]
    source: str
    unbalance: tuple = ()
    probes: tuple = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "file": self.source,
            "kind": self.kind,
            "name": self.name,
            "n_states": int(self.system.n_states),
            "rotor_mass_kg": float(self.system.rotor_mass()),
            "bearings": [
                {"node": n, **s.to_dict()}
                for n, s in zip(self.bearing_nodes, self.bearings, strict=True)
            ],
        }


# ---------------------------------------------------------------------------------------------
# Small field readers (the number checks are `_model`'s).


def _table(data, key, where) -> dict:
    t = data[key]
    if not isinstance(t, dict):
        raise ModelError(f"{where}{key} must be a table ([{key}]), got {t!r}")
    return t


def _known(table: dict, keys, label: str) -> None:
    for k in table:
        if k not in keys:
            raise ModelError(
                f"{label}.{k} is not a known key; valid keys in [{label.split(': ')[-1]}] are "
                + ", ".join(keys)
            )


_num = _model.described_number


def _integer(raw, label, lo, hi=None) -> int:
    rule = f"must be an integer >= {lo}" if hi is None else f"must be an integer in [{lo}, {hi}]"
    if isinstance(raw, bool) or not isinstance(raw, int):
        raise _model._bad(label, raw, rule)
    if raw < lo or (hi is not None and raw > hi):
        raise _model._bad(label, raw, rule)
    return raw


def _required(table: dict, key: str, label: str, what: str):
    if key not in table:
        raise ModelError(f"{label}.{key} is missing: give {what}")
    return table[key]


def _pedestal(table: dict, label: str):
    from ..system import Pedestal

    _known(table, PEDESTAL_KEYS, label)
    vals = {}
    for key in ("mass_x", "mass_y", "stiffness_x", "stiffness_y"):
        raw = _required(table, key, label, f"a number > 0 [{PEDESTAL[key]['unit']}]")
        vals[key] = _num(raw, f"{label}.{key}", PEDESTAL[key])
    for key in ("damping_x", "damping_y"):
        vals[key] = _num(table.get(key, 0.0), f"{label}.{key}", PEDESTAL[key])
    return _model.built(lambda: Pedestal(**vals), label, table, PEDESTAL)


def _bearing(table: dict, label: str) -> BearingSpec:
    """One bearing table through the `rotorjax bearing` reader (`_model.resolve`)."""
    _known(table, _model.BEARING_KEYS, label)
    spec, _ = _model.resolve({k: (val, f"{label}.{k}") for k, val in table.items()})
    return spec


def _any_bearing(table: dict, label: str):
    """A film bearing (`_bearing`) or, with `type = "linear"`, a linear element."""
    if table.get("type") == "linear":
        return _linear.linear_bearing(table, label)
    return _bearing(table, label)


def _build_bearing(spec: BearingSpec, label: str):
    try:
        return spec.build()
    except ValueError as e:
        raise ModelError(f"{label}: {str(e).splitlines()[0]}") from None


def _analysis(data: dict, where: str) -> AnalysisSettings:
    label = f"{where}analysis"
    if "analysis" not in data:
        raise ModelError(
            f"{where}has no [analysis] table: give speed_range = [lo, hi] in rpm (and optionally "
            "speed in rpm)"
        )
    t = _table(data, "analysis", where)
    _known(t, ANALYSIS_KEYS, label)
    raw = _required(t, "speed_range", label, "[lo, hi] in rpm with 0 < lo < hi")
    rule = "give [lo, hi] in rpm with 0 < lo < hi"
    if not isinstance(raw, list) or len(raw) != 2:
        raise _model._bad(f"{label}.speed_range", raw, rule)
    lo, hi = (_model._number(x, f"{label}.speed_range", rule) for x in raw)
    if not 0 < lo < hi:
        raise _model._bad(f"{label}.speed_range", raw, rule)
    speed = lo
    if "speed" in t:
        speed = _model._positive(t["speed"], f"{label}.speed", "rpm")
    return AnalysisSettings(speed_range_rpm=(lo, hi), speed_rpm=speed)


# ---------------------------------------------------------------------------------------------


def _jeffcott(data: dict, where: str):
    from .. import presets

    label = f"{where}jeffcott"
    if "jeffcott" not in data:
        raise ModelError(f"{where}has no [jeffcott] table (kind = 'jeffcott')")
    t = _table(data, "jeffcott", where)
    _known(t, JEFFCOTT_SI_KEYS + JEFFCOTT_GROUP_KEYS, label)
    si = [k for k in JEFFCOTT_SI_KEYS if k in t]
    groups = [k for k in JEFFCOTT_GROUP_KEYS if k in t]
    if si and groups:
        raise ModelError(
            f"{label}: give either the SI form ({', '.join(JEFFCOTT_SI_KEYS)}) or the groups form "
            f"(gamma, stiffness_bar[, rotor_mass, journal_fraction]), not both ({si[0]} and "
            f"{groups[0]} given)"
        )
    if "bearing" not in data:
        raise ModelError(f"{where}has no [bearing] table")
    blabel = f"{where}bearing"
    braw = _table(data, "bearing", where)
    pedestal = None
    if "pedestal" in data:
        pedestal = _pedestal(_table(data, "pedestal", where), f"{where}pedestal")

    if groups:
        if braw.get("type") == "linear":
            raise ModelError(
                f"{blabel}.type = 'linear' is invalid with {label}.gamma: the groups form is for a "
                "lemon-bore bearing (give the SI form, disk_mass, journal_mass, shaft_stiffness)"
            )
        for key in ("viscosity", "pads"):
            if key in braw:
                raise ModelError(
                    f"{blabel}.{key} does not apply with {label}.gamma (the groups form: Γ fixes "
                    "the viscosity and the pads are the lemon-bore defaults)"
                )
        spec = _bearing(braw, blabel)
        if spec.type != "lemon":
            raise ModelError(
                f"{blabel}.type = {spec.type} is invalid: the groups form "
                f"({label}.gamma) is for a lemon-bore bearing, type = 'lemon'"
            )
        kw: dict[str, Any] = {}
        for key in ("gamma", "stiffness_bar"):
            raw = _required(t, key, label, "a number > 0 [-]")
            kw[key] = _num(raw, f"{label}.{key}", JEFFCOTT[key])
        for key in ("rotor_mass", "journal_fraction"):
            if key in t:
                kw[key] = _num(t[key], f"{label}.{key}", JEFFCOTT[key])

        def groups():
            return presets.jeffcott_from_groups(
                radius=spec.radius,
                clearance_ratio=spec.clearance / spec.radius,
                slenderness=spec.length / (2.0 * spec.radius),
                preload=spec.preload,
                grid=spec.grid,
                cavitation=spec.cavitation or "gumbel",
                **kw,
            )

        try:
            system = _model.built(groups, label, t, JEFFCOTT)
        except ValueError as e:
            if isinstance(e, ModelError):
                raise
            raise ModelError(f"{label}: {str(e).splitlines()[0]}") from None
        spec = dataclasses.replace(spec, viscosity=float(system.bearing.viscosity))
        if pedestal is not None:
            system = presets.jeffcott(
                disk_mass=system.disk_mass,
                journal_mass=system.journal_mass,
                shaft_stiffness=system.shaft_stiffness,
                bearing=system.bearing,
                pedestal=pedestal,
            )
    else:
        vals = {}
        for key in JEFFCOTT_SI_KEYS:
            unit = JEFFCOTT[key]["unit"]
            raw = _required(t, key, label, f"a number > 0 [{unit}] (or use gamma, stiffness_bar)")
            vals[key] = _num(raw, f"{label}.{key}", JEFFCOTT[key])
        spec = _any_bearing(braw, blabel)
        bearing = _build_bearing(spec, blabel)
        system = _model.built(
            lambda: presets.jeffcott(**vals, bearing=bearing, pedestal=pedestal), label, t, JEFFCOTT
        )
    return system, (spec, spec), (1, 1)


def _rotor(data: dict, where: str):
    from ..rotor import Disk, Rotor, ShaftSegment
    from ..system import RotorBearingSystem

    if "segment" not in data:
        raise ModelError(f"{where}has no [[segment]] tables (kind = 'rotor')")
    segs_raw = data["segment"]
    if not isinstance(segs_raw, list) or not segs_raw:
        raise ModelError(
            f"{where}segment must be an array of tables ([[segment]]), got {segs_raw!r}"
        )
    segments = []
    for i, s in enumerate(segs_raw):
        label = f"{where}segment[{i}]"
        if not isinstance(s, dict):
            raise ModelError(f"{label} must be a table, got {s!r}")
        _known(s, SEGMENT_KEYS, label)
        length = _num(
            _required(s, "length", label, "a number > 0 [m]"), f"{label}.length", SEGMENT["length"]
        )
        d_o = _num(
            _required(s, "outer_diameter", label, "a number > 0 [m]"),
            f"{label}.outer_diameter",
            SEGMENT["outer_diameter"],
        )
        d_i = _num(
            s.get("inner_diameter", 0.0), f"{label}.inner_diameter", SEGMENT["inner_diameter"]
        )
        mat = {
            k: _num(s.get(k, STEEL[k]), f"{label}.{k}", SEGMENT[k])
            for k in ("youngs_modulus", "shear_modulus", "density")
        }
        sf = None
        if "shear_factor" in s:
            sf = _num(s["shear_factor"], f"{label}.shear_factor", SEGMENT["shear_factor"])
        count = _integer(s.get("count", 1), f"{label}.count", 1, MAX_SEGMENTS)
        seg = _model.built(
            lambda: ShaftSegment(length, d_o, d_i, shear_factor=sf, **mat),  # noqa: B023
            label,
            s,
            SEGMENT,
        )
        segments.extend([seg] * count)
    if len(segments) > MAX_SEGMENTS:
        raise ModelError(
            f"{where}segment: {len(segments)} segments in all is invalid: at most {MAX_SEGMENTS}"
        )
    n_max = len(segments)

    disks = []
    disks_raw = data.get("disk", [])
    if not isinstance(disks_raw, list):
        raise ModelError(f"{where}disk must be an array of tables ([[disk]]), got {disks_raw!r}")
    for i, d in enumerate(disks_raw):
        label = f"{where}disk[{i}]"
        if not isinstance(d, dict):
            raise ModelError(f"{label} must be a table, got {d!r}")
        _known(d, DISK_KEYS, label)
        node = _integer(
            _required(d, "node", label, f"an integer in [0, {n_max}]"), f"{label}.node", 0, n_max
        )
        vals = {
            k: _num(
                _required(d, k, label, f"a number >= 0 [{DISK[k]['unit']}]"),
                f"{label}.{k}",
                DISK[k],
            )
            for k in ("mass", "diametral_inertia", "polar_inertia")
        }
        disks.append(_model.built(lambda: Disk(node, **vals), label, d, DISK))  # noqa: B023

    if "bearing" not in data:
        raise ModelError(f"{where}has no [[bearing]] tables (kind = 'rotor': one per journal)")
    brs = data["bearing"]
    if not isinstance(brs, list) or not brs:
        raise ModelError(
            f"{where}bearing must be an array of tables ([[bearing]], one per journal, each with "
            f"node), got {brs!r}"
        )
    specs, bearings, pedestals, nodes = [], [], [], []
    for i, b in enumerate(brs):
        label = f"{where}bearing[{i}]"
        if not isinstance(b, dict):
            raise ModelError(f"{label} must be a table, got {b!r}")
        b = dict(b)
        node = _integer(
            _required(b, "node", label, f"an integer in [0, {n_max}]"), f"{label}.node", 0, n_max
        )
        if node in nodes:
            raise _model._bad(f"{label}.node", node, "each node carries at most one bearing")
        b.pop("node")
        ped = None
        if "pedestal" in b:
            p = b.pop("pedestal")
            if not isinstance(p, dict):
                raise ModelError(f"{label}.pedestal must be a table, got {p!r}")
            ped = _pedestal(p, f"{label}.pedestal")
        try:
            spec = _any_bearing(b, label)
        except ModelError as e:
            if "is not a known key" not in str(e):
                raise
            # the valid keys of a rotor's bearing table include its placement
            raise ModelError(f"{e} (and node, pedestal)") from None
        specs.append(spec)
        bearings.append(_build_bearing(spec, label))
        pedestals.append(ped)
        nodes.append(node)
    try:
        rotor = Rotor(segments, disks, bearing_nodes=nodes)
        system = RotorBearingSystem(rotor, bearings, pedestals)
    except (ValueError, TypeError) as e:
        raise ModelError(f"{where}rotor: {str(e).splitlines()[0]}") from None
    return system, tuple(specs), tuple(nodes)


def read_system_model(path) -> SystemModel:
    """Read and validate a system model file (the schema in this module's docstring).

    **Arguments:** `path`: the TOML file.

    **Returns:** `SystemModel` (the system object and the analysis settings).

    **Raises:** `ModelError` (one line) for a missing or unreadable file, bad TOML, an unknown
    table or key, or a value outside its range, naming the key, the value and the valid range.
    """
    p, data = load_toml(path)
    return system_model_from_data(data, f"{p.name}: ", str(p))


def system_model_from_data(
    data: dict, where: str, source: str, *, require_analysis: bool = True
) -> SystemModel:
    """`read_system_model` on a TOML table already read (`rotorjax sweep` edits one field of it
    per point). `where` prefixes every error ("rotor.toml: "); `source` is recorded. With
    `require_analysis=False` a file without `[analysis]` is accepted (`analysis` is then None):
    the library's `rotorjax.model.load` needs only the system."""
    if "model" not in data:
        raise ModelError(
            f"{where}has no [model] table: give kind = " + " or ".join(repr(k) for k in KINDS)
        )
    m = _table(data, "model", where)
    _known(m, MODEL_KEYS, f"{where}model")
    kind = _required(m, "kind", f"{where}model", "one of " + ", ".join(repr(k) for k in KINDS))
    if kind not in KINDS:
        raise _model._bad(
            f"{where}model.kind", repr(kind), "must be one of " + ", ".join(repr(k) for k in KINDS)
        )
    name = m.get("name")
    if name is not None and not isinstance(name, str):
        raise _model._bad(f"{where}model.name", name, "must be a string")
    for key in data:
        if key not in TOP_TABLES[kind]:
            raise ModelError(
                f"{where}[{key}] is not a known table for kind = {kind!r}; valid tables are "
                + ", ".join(TOP_TABLES[kind])
            )
    analysis = _analysis(data, where) if require_analysis or "analysis" in data else None
    system, specs, nodes = (_jeffcott if kind == "jeffcott" else _rotor)(data, where)
    n_nodes = len(system.index.nodes)
    unbalance_nodes = (0,) if kind == "jeffcott" else range(n_nodes)
    unbalance = _linear.unbalances(data, where, unbalance_nodes)
    probes = _linear.probes(data, where, range(n_nodes))
    return SystemModel(
        kind=kind,
        name=name,
        system=system,
        analysis=analysis,
        bearings=specs,
        bearing_nodes=nodes,
        source=source,
        unbalance=unbalance,
        probes=probes,
    )
