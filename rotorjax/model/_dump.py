"""Write a bearing or a system back as a model file (TOML), so that `load(dump(x))` rebuilds `x`
exactly: every number is written with `repr` (which round-trips a float), and every angle is
written as the degree value that the loader converts back to the same radians, bit for bit."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ._bearing import ANGLE_KEYS, BEARING_CLASSES, BearingSpec, _radians
from ._schema import PEDESTAL

_CLASS_TYPES = {cls: name for name, (cls, _) in BEARING_CLASSES.items()}


def _exact_degrees(rad: float) -> float:
    """The degree value whose conversion by the loader (`_radians`) gives `rad` exactly: the
    nearest of `math.degrees(rad)` and its neighbours a few ulps away."""
    d = math.degrees(rad)
    cands = [d]
    lo = hi = d
    for _ in range(8):
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
        cands += [lo, hi]
    for c in cands:
        if _radians(c) == rad:
            return c
    return d  # no float maps back exactly: the nearest (an error below 1e-16 relative)


def bearing_spec(bearing) -> BearingSpec:
    """The file description of a `rotorjax.bearing` bearing (the inverse of `BearingSpec.build`).

    **Raises:** `ValueError` for a bearing type that model files do not describe.
    """
    name = _CLASS_TYPES.get(type(bearing).__name__)
    if name is None:
        raise ValueError(
            f"bearing = {type(bearing).__name__} is invalid for a model file: the file types are "
            + ", ".join(f"{t} ({c})" for t, (c, _) in BEARING_CLASSES.items())
        )
    fields: dict[str, Any] = {}
    for key in BEARING_CLASSES[name][1]:
        value = getattr(bearing, key)  # a field of this class, by the type table
        if key == "pads":
            fields[key] = tuple((_exact_degrees(a), _exact_degrees(b)) for a, b in value)
        elif key == "grooves":
            fields[key] = tuple(_exact_degrees(a) for a in value)
        elif key in ANGLE_KEYS:
            fields[key] = _exact_degrees(float(value))
        elif key == "grid":
            fields[key] = tuple(int(n) for n in value)
        elif key == "cavitation":
            fields[key] = str(value)
        elif key == "n_pads":
            fields[key] = int(value)
        elif key == "load_on_pad":
            fields[key] = bool(value)
        elif value is None:  # a rigid pivot
            continue
        else:
            fields[key] = float(value)
    return BearingSpec(
        type=name,
        radius=float(bearing.radius),
        length=float(bearing.length),
        clearance=float(bearing.clearance),
        viscosity=float(bearing.viscosity),
        **fields,
    )


def _exact_rpm(omega: float) -> float:
    """The rpm value whose conversion by the loader (× RPM) gives `omega` [rad/s] exactly, where
    a float a few ulps from `omega / RPM` does."""
    from ._bearing import RPM

    r = omega / RPM
    lo = hi = r
    for _ in range(8):
        for c in (lo, hi):
            if c * RPM == omega:
                return c
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
    return r


def _linear_table(bearing) -> dict[str, Any]:
    import numpy as np

    k, c = np.asarray(bearing.stiffness), np.asarray(bearing.damping)
    out: dict[str, Any] = {"type": "linear"}
    const = bearing.speeds is None
    for name, table in (("k", k), ("c", c)):
        for (i, j), tag in zip(((0, 0), (0, 1), (1, 0), (1, 1)), ("xx", "xy", "yx", "yy")):
            col = [float(x) for x in table[:, i, j]]
            out[name + tag] = col[0] if const else col
    if not const:
        out["speeds"] = [_exact_rpm(float(w)) for w in np.asarray(bearing.speeds)]
    out["clearance"] = float(bearing.clearance)
    return out


def _bearing_table(bearing) -> dict[str, Any]:
    if type(bearing).__name__ == "LinearBearing":
        return _linear_table(bearing)
    spec = bearing_spec(bearing)
    out: dict[str, Any] = {"type": spec.type}
    for key in ("radius", "length", "clearance", "viscosity", *BEARING_CLASSES[spec.type][1]):
        value = getattr(spec, key)
        if value is None:  # an optional key at its default (a rigid pivot)
            continue
        out[key] = [list(p) for p in value] if key == "pads" else value
        if key in ("grooves", "grid"):
            out[key] = list(value)
    return out


def _pedestal_table(p) -> dict[str, float]:
    return {k: float(getattr(p, k)) for k in PEDESTAL}


def _check_file_expressible(system) -> None:
    """A model file holds the rotor, bearings and pedestals; raise for what it cannot hold."""
    if system.has_unbalance:
        raise ValueError(
            "system.unbalance is invalid for a model file: model files describe the balanced "
            "rotor (set unbalance=None, or () for a RotorBearingSystem, before dump)"
        )
    if system.foundation is not None:
        raise ValueError(
            "system.foundation is invalid for a model file: foundation motion is not part of it "
            "(set foundation=None before dump)"
        )


def _segment_table(s) -> dict[str, Any]:
    out = {
        "length": float(s.length),
        "outer_diameter": float(s.outer_diameter),
        "inner_diameter": float(s.inner_diameter),
        "youngs_modulus": float(s.youngs_modulus),
        "shear_modulus": float(s.shear_modulus),
        "density": float(s.density),
    }
    if s.shear_factor is not None:
        out["shear_factor"] = float(s.shear_factor)
    return out


def system_data(system, *, name=None, analysis=None) -> dict[str, Any]:
    """The model-file table of a Jeffcott or transfer-matrix system (see `dump`)."""
    from ..system import JeffcottSystem, RotorBearingSystem

    if not isinstance(system, JeffcottSystem | RotorBearingSystem):
        raise ValueError(
            f"system = {type(system).__name__} is invalid for a model file: a model file holds a "
            "JeffcottSystem or a RotorBearingSystem"
        )
    _check_file_expressible(system)
    if system.g != _default_g():
        raise ValueError(
            f"system.g = {system.g!r} is invalid for a model file: files use standard gravity "
            f"{_default_g()!r} m/s²"
        )
    model: dict[str, Any] = {}
    data: dict[str, Any] = {"model": model}
    if isinstance(system, JeffcottSystem):
        model["kind"] = "jeffcott"
        data["jeffcott"] = {
            "disk_mass": float(system.disk_mass),
            "journal_mass": float(system.journal_mass),
            "shaft_stiffness": float(system.shaft_stiffness),
        }
        data["bearing"] = _bearing_table(system.bearing)
        if system.pedestal is not None:
            data["pedestal"] = _pedestal_table(system.pedestal)
    else:
        model["kind"] = "rotor"
        segments: list[dict[str, Any]] = []
        for s in system.rotor.segments:
            t = _segment_table(s)
            if segments and {k: v for k, v in segments[-1].items() if k != "count"} == t:
                segments[-1]["count"] = segments[-1].get("count", 1) + 1
            else:
                segments.append(t)
        data["segment"] = segments
        data["disk"] = [
            {
                "node": int(d.node),
                "mass": float(d.mass),
                "diametral_inertia": float(d.diametral_inertia),
                "polar_inertia": float(d.polar_inertia),
            }
            for d in system.rotor.disks
        ]
        if not data["disk"]:
            del data["disk"]
        tables = []
        for node, b, p in zip(
            system.rotor.bearing_nodes, system.bearings, system.pedestals, strict=True
        ):
            t = {"node": int(node), **_bearing_table(b)}
            if p is not None:
                t["pedestal"] = _pedestal_table(p)
            tables.append(t)
        data["bearing"] = tables
    if name is not None:
        model["name"] = str(name)
    if analysis is not None:
        data["analysis"] = {
            "speed_range": list(analysis.speed_range_rpm),
            "speed": analysis.speed_rpm,
        }
    return data


def excitation_tables(unbalance, probes) -> dict[str, Any]:
    """The `[[unbalance]]` and `[[probe]]` tables of a `SystemModel` (angles in degrees)."""
    data: dict[str, Any] = {}
    if unbalance:
        data["unbalance"] = [
            {
                "node": int(u.node),
                "magnitude": float(u.magnitude),
                "phase": _exact_degrees(float(u.phase)),
            }
            for u in unbalance
        ]
    if probes:
        data["probe"] = [
            {"node": int(p.node), "angle": _exact_degrees(float(p.angle))}
            | ({} if p.name is None else {"name": str(p.name)})
            for p in probes
        ]
    return data


def _default_g() -> float:
    from .. import _dimensionless

    return float(_dimensionless.G)


# ---------------------------------------------------------------------------------------------
# A TOML writer for the values model files hold: numbers, strings, booleans, (nested) arrays of
# numbers, tables, arrays of tables, and a table inside an array-of-tables element.


def _value(x) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(x, str):
        return '"' + x.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(x, list | tuple):
        return "[" + ", ".join(_value(v) for v in x) + "]"
    raise TypeError(f"cannot write {x!r} to a model file")


def _table_lines(header: str, table: Mapping[str, Any]) -> tuple[list[str], list]:
    lines = [header]
    subs = []
    for k, v in table.items():
        if isinstance(v, Mapping):
            subs.append((k, v))
        else:
            lines.append(f"{k} = {_value(v)}")
    return lines, subs


def to_toml(data: Mapping[str, Any]) -> str:
    """`data` (a model-file table) as TOML text."""
    out: list[str] = []
    for name, value in data.items():
        if isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
            for element in value:
                lines, subs = _table_lines(f"[[{name}]]", element)
                out += [*lines, ""]
                for sub, t in subs:
                    sub_lines, _ = _table_lines(f"[{name}.{sub}]", t)
                    out += [*sub_lines, ""]
        elif isinstance(value, Mapping):
            lines, subs = _table_lines(f"[{name}]", value)
            out += [*lines, ""]
            for sub, t in subs:
                sub_lines, _ = _table_lines(f"[{name}.{sub}]", t)
                out += [*sub_lines, ""]
        else:
            raise TypeError(f"a model file's top level holds tables, got {name} = {value!r}")
    return "\n".join(out).rstrip("\n") + "\n"
