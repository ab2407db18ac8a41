"""The TOML model file, as far as one bearing goes: the `[bearing]` and `[operating]` tables.

Every value is checked field by field. A bad one raises `ModelError`, whose one-line message names
where the value came from (a command-line flag such as `--radius`, or `model.toml: bearing.radius`),
the value as given, and the valid range. The CLI prints that line and exits with status 2.

**Units.** SI throughout (m, Pa·s, N, rad/s), with two exceptions that keep a file and the flags
that override it in the same units: angles (`pads`, `grooves`, `groove_width`, `pad_arc`, `load_angle`) are in
degrees, and
`speed` is in rpm (give `omega` [rad/s] instead where you prefer SI).

**Schema** (every key optional; missing keys take the default bearing's value, see
`default_bearing_spec`):

```toml
[bearing]
type = "lemon"                  # plain | partial | lemon | offset | short | tilting-pad
radius = 0.1                    # journal radius R [m]
length = 0.1                    # axial length L [m]
clearance = 150e-6              # assembled radial clearance c_b [m], 0 < c_b < 0.05·R
viscosity = 0.02                # dynamic viscosity μ [Pa·s]
preload = 0.5                   # m = 1 − c_b/c_p in [0, 1)        (lemon, offset, tilting-pad)
pads = [[10, 170], [190, 350]]  # pad arcs [deg]                    (partial, lemon, offset)
grooves = [0, 180]              # axial groove angles [deg]         (plain; [] = ungrooved 360°)
groove_width = 20               # groove width [deg]                (plain)
offset = 30e-6                  # lobe offset x_L [m], |x_L| < c_b  (offset; required there)
n_pads = 4                      # pads, pivots equally spaced       (tilting-pad)
pad_arc = 72                    # arc of each pad [deg]             (tilting-pad)
pivot_offset = 0.5              # pivot along the arc, 0.5 centred  (tilting-pad)
load_on_pad = true              # false: load between pads          (tilting-pad)
pad_mass = 2.0                  # each pad [kg]                     (tilting-pad; required)
pad_inertia = 1e-3              # pitch inertia about the pivot [kg·m²] (tilting-pad; required)
pad_thickness = 0.0             # lever R + t [m]                   (tilting-pad)
pivot_stiffness = 5e8           # radial [N/m]; omit for rigid      (tilting-pad)
grid = [16, 64]                 # (n_axial, n_theta) intervals      (all but short)
cavitation = "gumbel"           # gumbel | reynolds (Swift–Stieber)  (all but short)

[operating]
load = 20e3                     # static load W [N] on the journal
load_angle = 270                # its direction [deg], θ from +x towards +y (270 = down)
speed = 3000                    # [rpm]; or omega = 314.159 [rad/s]
```

A key that does not apply to the chosen type (say `preload` for `plain`) is an error rather than
silently ignored. Other top-level tables are left to the verbs that read them.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .._constants import (
    DEFAULT_GRID,
    LEMON_DEFAULT_PADS_DEG,
    LEMON_DEFAULT_PRELOAD,
    PARTIAL_DEFAULT_PAD_DEG,
    TILTING_PAD_DEFAULT_ARC_DEG,
    TILTING_PAD_DEFAULT_N_PADS,
)
from ._schema import BEARING, BEARING_TYPES, OPERATING

TYPES = BEARING_TYPES
TYPE_NAMES = {
    "plain": "plain cylindrical bearing",
    "partial": "partial-arc bearing",
    "lemon": "lemon-bore (2-lobe) bearing",
    "offset": "offset-halves bearing",
    "short": "short (Ocvirk) plain bearing",
    "tilting-pad": "tilting-pad journal bearing",
}
BEARING_KEYS = tuple(BEARING)
OPERATING_KEYS = tuple(OPERATING)

# Which types each type-specific key applies to.
APPLIES = {k: tuple(d["applies_to"]) for k, d in BEARING.items() if "applies_to" in d}

REQUIRED = "required"
"""In `BEARING_CLASSES`, a key that a model must give (it has no default)."""

_FILM = {"grid": DEFAULT_GRID, "cavitation": "gumbel"}  # every finite-difference film's keys
BEARING_CLASSES = {
    "plain": ("PlainBearing", {"grooves": (), "groove_width": 0.0, **_FILM}),
    "partial": ("PartialArcBearing", {"pads": PARTIAL_DEFAULT_PAD_DEG, **_FILM}),
    "lemon": (
        "LemonBoreBearing",
        {"preload": LEMON_DEFAULT_PRELOAD, "pads": LEMON_DEFAULT_PADS_DEG, **_FILM},
    ),
    "offset": (
        "OffsetHalvesBearing",
        {"preload": 0.0, "offset": REQUIRED, "pads": LEMON_DEFAULT_PADS_DEG, **_FILM},
    ),
    "short": ("ShortBearing", {}),
    "tilting-pad": (
        "TiltingPadBearing",
        {
            "n_pads": TILTING_PAD_DEFAULT_N_PADS,
            "pad_arc": TILTING_PAD_DEFAULT_ARC_DEG,
            "pivot_offset": 0.5,
            "preload": 0.0,
            "load_on_pad": True,
            "pad_mass": REQUIRED,
            "pad_inertia": REQUIRED,
            "pad_thickness": 0.0,
            "pivot_stiffness": None,
            **_FILM,
        },
    ),
}
"""Each bearing type: its class in `rotorjax.bearing`, and its type-specific keys (the class's
own constructor arguments, beside radius, length, clearance and viscosity) with their defaults
in file units (degrees for angles): `REQUIRED` where a model must give the key, None where the
class's own default holds (a rigid pivot)."""

CAVITATION_NAMES = {  # how a report names each of CAVITATION_MODELS
    "gumbel": "Gümbel (half-Sommerfeld) cavitation",
    "reynolds": "Reynolds (Swift–Stieber) cavitation",
}

ANGLE_KEYS = ("pads", "grooves", "groove_width", "pad_arc")
"""Keys given in degrees in a file (and on the command line), in radians in the classes."""


def _radians(value):
    """Degrees (a number or nested tuples of numbers) to radians, as the classes take them."""
    import numpy as np

    if isinstance(value, int | float):
        return math.radians(value)
    return np.deg2rad(np.asarray(value, float))


RPM = 2.0 * math.pi / 60.0
"""rad/s per rpm."""

# The thin-film Reynolds equation assumes c_b/R ≪ 1; larger values are almost always a units slip
# (a clearance in mm where metres are meant).
MAX_CLEARANCE_RATIO = 0.05


class ModelError(ValueError):
    """Bad model input. The message is one line: where, the value as given, and the valid range."""


class BuiltOnce:
    """A spec whose `build()` makes its bearing once (`_make`) and then returns that same,
    immutable object: reading a file builds each bearing to check it (its class validates the
    fields), and the system made from the file uses the bearing already built. The object is kept
    outside the dataclass fields, so equality, hashing, `repr` and `dataclasses.replace` ignore
    it."""

    def build(self):
        """The bearing this spec describes (imports JAX), made on the first call."""
        built = self.__dict__.get("_built")
        if built is None:
            built = self._make()
            object.__setattr__(self, "_built", built)  # the dataclass is frozen
        return built


@dataclasses.dataclass(frozen=True)
class BearingSpec(BuiltOnce):
    """A validated bearing description (SI, angles in degrees). `build()` makes the bearing."""

    type: str
    radius: float
    length: float
    clearance: float
    viscosity: float
    preload: float | None = None
    pads: tuple[tuple[float, float], ...] | None = None
    grooves: tuple[float, ...] | None = None
    groove_width: float | None = None
    offset: float | None = None
    grid: tuple[int, int] | None = None
    cavitation: str | None = None
    n_pads: int | None = None
    pad_arc: float | None = None
    pivot_offset: float | None = None
    load_on_pad: bool | None = None
    pad_mass: float | None = None
    pad_inertia: float | None = None
    pad_thickness: float | None = None
    pivot_stiffness: float | None = None

    def _make(self):
        """The `rotorjax.bearing` object this spec describes (imports JAX)."""
        from .. import bearing as B

        cls_name, keys = BEARING_CLASSES[self.type]
        kw = dict(
            radius=self.radius,
            length=self.length,
            clearance=self.clearance,
            viscosity=self.viscosity,
        )
        for key in keys:
            value = getattr(self, key)
            if value is None:
                continue  # the class's default (e.g. Gümbel cavitation, a rigid pivot)
            kw[key] = _radians(value) if key in ANGLE_KEYS else value
        return getattr(B, cls_name)(**kw)

    def describe(self) -> str:
        """A one-line human description with units."""
        parts = [
            f"R = {self.radius * 1e3:.4g} mm",
            f"L = {self.length * 1e3:.4g} mm (L/D = {self.length / (2 * self.radius):.3g})",
            f"c_b = {self.clearance * 1e6:.4g} µm",
            f"μ = {self.viscosity:.4g} Pa·s",
        ]
        if self.preload is not None:
            cp = self.clearance / (1.0 - self.preload)
            parts.append(f"m = {self.preload:.3g} (c_p = {cp * 1e6:.4g} µm)")
        if self.offset is not None:
            parts.append(f"x_L = {self.offset * 1e6:.4g} µm")
        if self.pads is not None:
            arcs = ", ".join(f"{a:g}–{b:g}°" for a, b in self.pads)
            parts.append(f"pads {arcs}")
        if self.n_pads is not None:
            # The pivots are placed about θ = 270° (a downward load); the pad table gives each
            # pivot's angle from the actual load line.
            where = (
                "a pivot at 270° (load on pad when the load acts downwards)"
                if self.load_on_pad
                else "a gap between pads at 270° (load between pads when the load acts downwards)"
            )
            parts.append(
                f"{self.n_pads} pads × {self.pad_arc:g}°, pivot at {self.pivot_offset:g} of the "
                f"arc, {where}, pad {self.pad_mass:g} kg, I_p = {self.pad_inertia:g} kg·m²"
            )
            if self.pad_thickness:
                parts.append(f"t = {self.pad_thickness * 1e3:.4g} mm")
            parts.append(
                "rigid pivots"
                if self.pivot_stiffness is None
                else f"pivot stiffness {self.pivot_stiffness:.4g} N/m"
            )
        if self.grooves is not None:
            if self.grooves:
                g = ", ".join(f"{a:g}°" for a in self.grooves)
                parts.append(f"grooves {g}, {self.groove_width:g}° wide")
            else:
                parts.append("no grooves (360° film)")
        if self.grid is not None:
            parts.append(f"grid {self.grid[0]}×{self.grid[1]}")
        if self.cavitation is not None:
            parts.append(CAVITATION_NAMES[self.cavitation])
        return ", ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready, with the units in the keys."""
        out: dict[str, Any] = {
            "type": self.type,
            "radius_m": self.radius,
            "length_m": self.length,
            "clearance_m": self.clearance,
            "viscosity_Pa_s": self.viscosity,
        }
        if self.preload is not None:
            out["preload"] = self.preload
            out["pad_clearance_m"] = self.clearance / (1.0 - self.preload)
        if self.pads is not None:
            out["pads_deg"] = [list(p) for p in self.pads]
        if self.grooves is not None:
            out["grooves_deg"] = list(self.grooves)
            out["groove_width_deg"] = self.groove_width
        if self.offset is not None:
            out["offset_m"] = self.offset
        if self.grid is not None:
            out["grid"] = list(self.grid)
        if self.cavitation is not None:
            out["cavitation"] = self.cavitation
        if self.n_pads is not None:
            out.update(
                n_pads=self.n_pads,
                pad_arc_deg=self.pad_arc,
                pivot_offset=self.pivot_offset,
                load_on_pad=self.load_on_pad,
                pad_mass_kg=self.pad_mass,
                pad_inertia_kg_m2=self.pad_inertia,
                pad_thickness_m=self.pad_thickness,
                pivot_stiffness_N_m=self.pivot_stiffness,
            )
        return out


@dataclasses.dataclass(frozen=True)
class OperatingPoint:
    """A static load W [N] at spin speed `omega` [rad/s]; `rpm` is the speed as given in rpm (None
    when it was given as omega); `load_angle` [deg] the direction the load acts on the journal, θ
    from +x towards +y (270, the default, is downwards)."""

    load: float
    omega: float
    rpm: float | None = None
    load_angle: float = 270.0

    @property
    def load_vector(self) -> tuple[float, float]:
        """(W_x, W_y) [N], the load on the journal."""
        a = math.radians(self.load_angle)
        return (self.load * math.cos(a), self.load * math.sin(a))

    @property
    def speed_rpm(self) -> float:
        """The speed [rpm]: as given, or Ω converted (so 3000 rpm reads 3000, not 3000.0000000000005)."""
        return self.omega / RPM if self.rpm is None else self.rpm

    def to_dict(self) -> dict[str, Any]:
        return {
            "load_N": self.load,
            "load_angle_deg": self.load_angle,
            "omega_rad_s": self.omega,
            "speed_rpm": self.speed_rpm,
        }


def default_bearing_spec() -> BearingSpec:
    """The built-in default: a lemon-bore journal bearing of a 3000-rpm steam turbine.

    - R = 100 mm (a 200 mm journal), L = 100 mm (L/D = 0.5).
    - c_b = 150 µm assembled clearance (c_b/R = 1.5‰, mid-range for turbine bearings), preload
      m = 0.5, so the machined pad clearance is c_p = 300 µm.
    - Two 160° lobes, 10°–170° and 190°–350°: 20° supply grooves at the horizontal split line.
    - μ = 0.02 Pa·s: ISO VG 32 turbine oil at about 50 °C.
    - Grid 16 × 64 (axial × per-pad circumferential intervals).

    With `default_operating()` it carries a specific load W/(L·D) = 1.0 MPa at S ≈ 0.44.
    """
    return BearingSpec(
        type=BEARING["type"]["default"],
        radius=BEARING["radius"]["default"],
        length=BEARING["length"]["default"],
        clearance=BEARING["clearance"]["default"],
        viscosity=BEARING["viscosity"]["default"],
        preload=LEMON_DEFAULT_PRELOAD,
        pads=LEMON_DEFAULT_PADS_DEG,
        grid=DEFAULT_GRID,
    )


def default_operating() -> OperatingPoint:
    """20 kN (about a 4-tonne rotor shared by two bearings) at 3000 rpm (50 Hz, two poles)."""
    rpm = OPERATING["speed"]["default"]
    return OperatingPoint(load=OPERATING["load"]["default"], omega=rpm * RPM, rpm=rpm)


# ---------------------------------------------------------------------------------------------
# Layers of raw values: key -> (raw value, label). Later layers override earlier ones.

Layer = dict[str, tuple[Any, str]]


def flag_layer(values: Mapping[str, Any]) -> Layer:
    """The command-line flags that were given (`None` means not given)."""
    return {k: (v, "--" + k.replace("_", "-")) for k, v in values.items() if v is not None}


def load_toml(path) -> tuple[Path, dict]:
    """Read a TOML model file. **Returns** `(Path, table)`. **Raises:** `ModelError` (one line) for
    a missing, unreadable or non-UTF-8 file, or a TOML syntax error (with its line)."""
    p = Path(path)
    try:
        with p.open("rb") as f:
            data = tomllib.load(f)
    except FileNotFoundError:
        raise ModelError(f"model file {str(p)!r} does not exist") from None
    except IsADirectoryError:
        raise ModelError(f"model file {str(p)!r} is a directory, not a TOML file") from None
    except OSError as e:
        raise ModelError(f"model file {str(p)!r} cannot be read: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise ModelError(f"model file {str(p)!r} is not valid TOML: {e}") from None
    except UnicodeDecodeError:
        raise ModelError(f"model file {str(p)!r} is not UTF-8 text") from None
    return p, data


def read_model(path) -> tuple[Layer, Layer]:
    """Read a model file: the `[bearing]` and `[operating]` layers.

    **Raises:** `ModelError` for a missing or unreadable file, a TOML syntax error (with its line),
    a missing `[bearing]` table, or an unknown key in either table.
    """
    p, data = load_toml(path)
    if "bearing" not in data:
        raise ModelError(f"model file {str(p)!r} has no [bearing] table")
    return layers_from_data(data, p.name)


def layers_from_data(data: Mapping, name: str) -> tuple[Layer, Layer]:
    """`read_model` on a table already read; `name` labels every value ("model.toml")."""
    p = Path(name)
    layers = []
    for table, keys in (("bearing", BEARING_KEYS), ("operating", OPERATING_KEYS)):
        t = data.get(table, {})
        if not isinstance(t, dict):
            raise ModelError(f"{p.name}: {table} must be a table ([{table}]), got {t!r}")
        for k in t:
            if k not in keys:
                raise ModelError(
                    f"{p.name}: {table}.{k} is not a known key; valid keys in [{table}] are "
                    + ", ".join(keys)
                )
        layers.append({k: (val, f"{p.name}: {table}.{k}") for k, val in t.items()})
    return layers[0], layers[1]


# ---------------------------------------------------------------------------------------------
# Field checks. Each takes (raw, label) and returns the value or raises ModelError.


def _bad(label, raw, rule) -> ModelError:
    shown = raw if isinstance(raw, str) else repr(raw)
    return ModelError(f"{label} = {shown} is invalid: {rule}")


def _number(raw, label, rule) -> float:
    if isinstance(raw, bool):
        raise _bad(label, raw, rule)
    if isinstance(raw, str):
        try:
            x = float(raw)
        except ValueError:
            raise _bad(label, raw, "not a number; " + rule) from None
    elif isinstance(raw, int | float):
        x = float(raw)
    else:
        raise _bad(label, raw, "not a number; " + rule)
    if not math.isfinite(x):
        raise _bad(label, raw, rule)
    return x


def described_number(raw, label, entry) -> float:
    """A number as written, its key's schema `entry` telling a value that is not one what the
    key is (the range is the library class's to check)."""
    unit = f" [{entry['unit']}]" if entry["unit"] else ""
    return _number(raw, label, f"give the {entry['doc']}{unit}")


def _positive(raw, label, unit) -> float:
    """A number > 0 under `label`, by the library's own check (`_validation.positive`), its rule
    shown with `unit`."""
    from .. import _validation as v

    x = _number(raw, label, f"must be a number > 0 [{unit}]")
    try:
        v.positive(label, x)
    except v.FieldError as e:
        raise _bad(label, raw, f"{e.rule} [{unit}]") from None
    return x


def _number_list(raw, label, rule) -> list[float]:
    """A list of numbers from a TOML array or a comma-separated string ('' is the empty list)."""
    if isinstance(raw, str):
        items = [s.strip() for s in raw.split(",")] if raw.strip() else []
    elif isinstance(raw, list | tuple):
        items = list(raw)
    else:
        raise _bad(label, raw, rule)
    out = []
    for item in items:
        try:
            out.append(_number(item, label, rule))
        except ModelError:
            raise _bad(label, raw, rule) from None
    return out


def _pads(raw, label) -> tuple[tuple[float, float], ...]:
    """The pad arcs as written (degrees): their syntax here; order, size and overlap are the
    bearing class's to check."""
    rule = (
        "give pad arcs start:end in degrees, e.g. 10:170,190:350 (TOML: [[10, 170], [190, 350]]), "
        "each with end > start, not overlapping, 360° in all at most"
    )
    if isinstance(raw, str):
        chunks = [c.strip() for c in raw.split(",") if c.strip()]
        pairs = [c.split(":") for c in chunks]
    elif isinstance(raw, list | tuple):
        pairs = list(raw)
    else:
        raise _bad(label, raw, rule)
    arcs = []
    for pair in pairs:
        if not isinstance(pair, list | tuple) or len(pair) != 2:
            raise _bad(label, raw, rule)
        try:
            a, b = (_number(s, label, rule) for s in pair)
        except ModelError:
            raise _bad(label, raw, rule) from None
        arcs.append((a, b))
    if not arcs:
        raise _bad(label, raw, rule)
    return tuple(arcs)


def _grid(raw, label) -> tuple[int, int]:
    """Two integers as written; their range is the bearing class's to check."""
    rule = (
        "give n_axial x n_theta, e.g. 16x64 (TOML: [16, 64]), "
        "integers with n_axial >= 2, n_theta >= 4"
    )
    if isinstance(raw, str):
        parts = raw.lower().replace("×", "x").split("x")
    elif isinstance(raw, list | tuple):
        parts = list(raw)
    else:
        raise _bad(label, raw, rule)
    if len(parts) != 2:
        raise _bad(label, raw, rule)
    try:
        n = [int(p) if not isinstance(p, bool | float) else None for p in parts]
    except ValueError:
        raise _bad(label, raw, rule) from None
    if None in n:
        raise _bad(label, raw, rule)
    return (n[0], n[1])


def _boolean(raw, label) -> bool:
    if isinstance(raw, bool):
        return raw
    if isinstance(raw, str) and raw.strip().lower() in ("true", "yes", "1", "false", "no", "0"):
        return raw.strip().lower() in ("true", "yes", "1")
    raise _bad(label, raw, "must be true or false")


def _integer(raw, label) -> int:
    rule = "must be an integer >= 1"
    n = _number(raw, label, rule)
    if n != int(n):
        raise _bad(label, raw, rule)
    return int(n)


def _grooves(raw, label) -> tuple[float, ...]:
    rule = "give groove angles in degrees, e.g. 0,180 (or '' for none)"
    return tuple(_number_list(raw, label, rule))


_PARSERS = {
    "pads": _pads,
    "grooves": _grooves,
    "grid": _grid,
    "n_pads": _integer,
    "load_on_pad": _boolean,
    "cavitation": lambda raw, label: raw,  # the name is the class's to check
}
"""How a type-specific key's value is read from a file or a flag; every other key is a number
(`described_number`). Ranges are the bearing class's to check."""


def _type_fields(btype: str, tlabel: str, merged: Layer) -> dict[str, Any]:
    """The type-specific keys of `btype` (`BEARING_CLASSES`), parsed where given, else their
    defaults; a `REQUIRED` key that is not given is refused, saying how to give it."""
    fields: dict[str, Any] = {}
    for key, default in BEARING_CLASSES[btype][1].items():
        if key in merged:
            raw, label = merged[key]
            parse = _PARSERS.get(key)
            fields[key] = parse(raw, label) if parse else described_number(raw, label, BEARING[key])
        elif default is REQUIRED:
            entry = BEARING[key]
            if tlabel.startswith("--"):
                how = f"--{key.replace('_', '-')}"
            else:  # beside the file's type key: "m.toml: bearing.type" → bearing.offset
                how = tlabel.split(": ")[-1].rpartition(".")[0] + f".{key}"
            unit = f" [{entry['unit']}]" if entry["unit"] else ""
            name = TYPE_NAMES[btype]
            article = "an" if name[0] in "aeiou" else "a"
            what = entry["doc"].split(" (required")[0]
            raise ModelError(
                f"{key} is required for {article} {name} ({tlabel} = {btype}): give "
                f"{how}{unit}, the {what}"
            )
        else:
            fields[key] = default
    return fields


def _checked_by_the_class(spec: BearingSpec, get) -> None:
    """Build the bearing class, which checks every field (raising
    `rotorjax._validation.FieldError`), and re-raise a bad field as a `ModelError` naming the key
    that set it, its value as written, and the rule in the file's units (degrees for angles)."""
    from .._validation import FieldError

    try:
        spec.build()
    except FieldError as e:
        raw, label = get(e.field, getattr(spec, e.field, e.value))  # a default: in file units
        if e.field == "cavitation" and isinstance(raw, str):
            raw = repr(raw)
        raise _mapped(e, e.field, label, raw, None if e.field == "grid" else BEARING) from None


def built(build, label: str, table: dict, schema: dict):
    """`build()`, a library constructor that checks its fields, with a bad field's
    `rotorjax._validation.FieldError` re-raised as a `ModelError` under `label.key`, with the
    value as written in `table` and the unit from the table's `schema`."""
    from .._validation import FieldError

    try:
        return build()
    except FieldError as e:
        key = e.field.split()[-1]  # "pedestal mass_x" → mass_x
        raise _mapped(e, key, f"{label}.{key}", table.get(key, e.value), schema) from None


def _mapped(e, key: str, label: str, raw, schema: dict | None) -> ModelError:
    """A class's `FieldError` for `key` as a file's `ModelError`: the rule in degrees for an
    angle, else with the key's unit from `schema` (None: no unit)."""
    if key in ANGLE_KEYS and e.rule_deg:
        rule = e.rule_deg
    else:
        unit = None if schema is None else schema.get(key, {}).get("unit")
        rule = e.rule if not unit or "[" in e.rule else f"{e.rule} [{unit}]"
    return _bad(label, raw, rule)


# ---------------------------------------------------------------------------------------------


def resolve(*layers: Layer) -> tuple[BearingSpec, OperatingPoint]:
    """Merge layers (defaults < earlier < later) and validate every field.

    **Raises:** `ModelError` naming the first bad field.
    """
    merged: Layer = {}
    speed_from: Layer = {}
    for layer in layers:
        for k, val in layer.items():
            if k in ("speed", "omega"):
                continue
            merged[k] = val
        given = {k: layer[k] for k in ("speed", "omega") if k in layer}
        if given:
            speed_from = given  # a layer that sets the speed replaces it whole

    default = default_bearing_spec()
    op_default = default_operating()

    btype, tlabel = merged.get("type", (default.type, "type"))
    if btype not in TYPES:
        raise _bad(
            tlabel,
            btype if not isinstance(btype, str) else repr(btype),
            "must be one of " + ", ".join(TYPES),
        )

    for key, types in APPLIES.items():
        if key in merged and btype not in types:
            raw, label = merged[key]
            raise ModelError(
                f"{label} does not apply to a {btype} bearing (type = {btype}); it applies to "
                + ", ".join(types)
            )

    def get(key, fallback):
        return merged.get(key, (fallback, f"default {key}"))

    def number(key, fallback):
        return described_number(*get(key, fallback), BEARING[key])

    radius = number("radius", default.radius)
    length = number("length", default.length)
    clearance = number("clearance", default.clearance)
    viscosity = number("viscosity", default.viscosity)

    fields = _type_fields(btype, tlabel, merged)
    spec = BearingSpec(
        type=btype, radius=radius, length=length, clearance=clearance, viscosity=viscosity, **fields
    )
    _checked_by_the_class(spec, get)
    raw, label = get("clearance", default.clearance)
    if radius > 0 and clearance >= MAX_CLEARANCE_RATIO * radius:
        raise _bad(
            label,
            raw,
            f"must be a number > 0 and < {MAX_CLEARANCE_RATIO:g}·radius = "
            f"{MAX_CLEARANCE_RATIO * radius:.4g} m (thin film, c_b/R ≪ 1: is it in metres?)",
        )

    load = _positive(*get("load", op_default.load), "N")
    raw, label = get("load_angle", op_default.load_angle)
    rule = "must be a finite angle [deg], θ from +x towards +y (270 = downwards)"
    load_angle = _number(raw, label, rule)
    if not math.isfinite(load_angle):
        raise _bad(label, raw, rule)
    load_angle %= 360.0
    omegas = []
    rpm = None
    if "speed" in speed_from:
        rpm = _positive(*speed_from["speed"], "rpm")
        omegas.append((rpm * RPM, speed_from["speed"][1]))
    if "omega" in speed_from:
        omegas.append((_positive(*speed_from["omega"], "rad/s"), speed_from["omega"][1]))
    if not omegas:
        omega, rpm = op_default.omega, op_default.rpm
    else:
        omega = omegas[0][0]
        if len(omegas) == 2 and not math.isclose(omegas[0][0], omegas[1][0], rel_tol=1e-6):
            (w1, l1), (w2, l2) = omegas
            raise ModelError(
                f"{l1} and {l2} disagree ({w1:.6g} vs {w2:.6g} rad/s): give one of them"
            )
    return spec, OperatingPoint(load=load, omega=omega, rpm=rpm, load_angle=load_angle)
