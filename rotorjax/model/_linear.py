"""Model-file tables of the linear toolkit: `type = "linear"` bearings, `[[unbalance]]` and
`[[probe]]`. Every value is checked as the other tables are: one line naming the key, the value as
given and the valid range."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from . import _bearing as _model
from ._bearing import RPM, ModelError
from ._schema import LINEAR_BEARING, PROBE, UNBALANCE

LINEAR_KEYS = tuple(LINEAR_BEARING)
UNBALANCE_KEYS = tuple(UNBALANCE)
PROBE_KEYS = tuple(PROBE)
COEFFICIENTS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


@dataclasses.dataclass(frozen=True)
class LinearBearingSpec(_model.BuiltOnce):
    """A validated `type = "linear"` bearing: `stiffness` and `damping` per speed, each a tuple of
    ((xx, xy), (yx, yy)) rows [N/m, N·s/m], `speeds_rpm` (None: constant), `clearance` [m], the
    length scale. `build()` makes the `rotorjax.bearing.LinearBearing`."""

    stiffness: tuple
    damping: tuple
    speeds_rpm: tuple[float, ...] | None
    clearance: float
    type: str = "linear"

    def _make(self):
        from ..bearing import LinearBearing

        if self.speeds_rpm is None:
            return LinearBearing(self.stiffness[0], self.damping[0], clearance=self.clearance)
        return LinearBearing(
            self.stiffness,
            self.damping,
            speeds=[s * RPM for s in self.speeds_rpm],
            clearance=self.clearance,
        )

    def describe(self) -> str:
        k, c = self.stiffness[0], self.damping[0]
        text = (
            f"linear: K = [[{k[0][0]:.4g}, {k[0][1]:.4g}], [{k[1][0]:.4g}, {k[1][1]:.4g}]] N/m, "
            f"C = [[{c[0][0]:.4g}, {c[0][1]:.4g}], [{c[1][0]:.4g}, {c[1][1]:.4g}]] N·s/m"
        )
        if self.speeds_rpm is not None:
            text += (
                f" at {self.speeds_rpm[0]:g} rpm, tabulated at {len(self.speeds_rpm)} speeds "
                f"{self.speeds_rpm[0]:g}–{self.speeds_rpm[-1]:g} rpm"
            )
        return text

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "type": "linear",
            "stiffness_N_m": [[list(r) for r in k] for k in self.stiffness],
            "damping_N_s_m": [[list(r) for r in c] for c in self.damping],
            "clearance_m": self.clearance,
        }
        if self.speeds_rpm is not None:
            out["speeds_rpm"] = list(self.speeds_rpm)
        return out


def _values(table, key, label, n, unit, fallback):
    """One coefficient: a number, or with `n` speeds a number or a list of n numbers."""
    raw = table.get(key, fallback)
    rule = f"must be a number [{unit}]" + (
        f" or a list of {n} numbers (one per speed)"
        if n
        else " (a list of values needs speeds, one per value)"
    )
    if isinstance(raw, list):
        if not n or len(raw) != n:
            raise _model._bad(f"{label}.{key}", raw, rule)
        vals = [_model._number(x, f"{label}.{key}", rule) for x in raw]
    else:
        vals = [_model._number(raw, f"{label}.{key}", rule)] * max(n or 1, 1)
    if not all(math.isfinite(x) for x in vals):
        raise _model._bad(f"{label}.{key}", raw, rule)
    return vals


def linear_bearing(table: dict, label: str) -> LinearBearingSpec:
    """Read a `type = "linear"` bearing table (without `node` and `pedestal`)."""
    _known_keys(table, LINEAR_KEYS, label, 'a type = "linear" bearing')
    if "kxx" not in table:
        raise ModelError(f"{label}.kxx is missing: give the stiffness K_xx [N/m]")
    n = None
    speeds = None
    if "speeds" in table:
        raw = table["speeds"]
        rule = "must be a list of speeds [rpm]"
        if not isinstance(raw, list):
            raise _model._bad(f"{label}.speeds", raw, rule)
        speeds = tuple(_model._number(x, f"{label}.speeds", rule) for x in raw)
        n = len(speeds)
    kxx = _values(table, "kxx", label, n, "N/m", None)
    cxx = _values(table, "cxx", label, n, "N·s/m", 0.0)
    vals = {
        "kxx": kxx,
        "kyy": _values(table, "kyy", label, n, "N/m", None) if "kyy" in table else kxx,
        "kxy": _values(table, "kxy", label, n, "N/m", 0.0),
        "kyx": _values(table, "kyx", label, n, "N/m", 0.0),
        "cxx": cxx,
        "cyy": _values(table, "cyy", label, n, "N·s/m", None) if "cyy" in table else cxx,
        "cxy": _values(table, "cxy", label, n, "N·s/m", 0.0),
        "cyx": _values(table, "cyx", label, n, "N·s/m", 0.0),
    }
    rows = len(kxx)
    k = tuple(
        ((vals["kxx"][i], vals["kxy"][i]), (vals["kyx"][i], vals["kyy"][i])) for i in range(rows)
    )
    c = tuple(
        ((vals["cxx"][i], vals["cxy"][i]), (vals["cyx"][i], vals["cyy"][i])) for i in range(rows)
    )
    clearance = _model._positive(
        table.get("clearance", LINEAR_BEARING["clearance"]["default"]), f"{label}.clearance", "m"
    )
    spec = LinearBearingSpec(stiffness=k, damping=c, speeds_rpm=speeds, clearance=clearance)
    # The class checks the speeds (count, sign, order); its rule is shown in the file's rpm.
    from .._validation import FieldError
    from ..bearing._linear import SPEEDS_UNIT

    try:
        spec.build()
    except FieldError as e:
        raise _model._bad(
            f"{label}.{e.field}",
            table.get(e.field, e.value),
            e.rule.replace(SPEEDS_UNIT, "[rpm]").replace("None for", "no speeds key for"),
        ) from None
    return spec


def _array(data, key, where):
    raw = data.get(key, [])
    if not isinstance(raw, list) or not all(isinstance(t, dict) for t in raw):
        raise ModelError(f"{where}{key} must be an array of tables ([[{key}]]), got {raw!r}")
    return raw


def _node(table, label, nodes):
    raw = table.get("node")
    if raw is None:
        raise ModelError(f"{label}.node is missing: give one of {_shown(nodes)}")
    if isinstance(raw, bool) or not isinstance(raw, int) or raw not in nodes:
        raise _model._bad(f"{label}.node", raw, f"must be one of {_shown(nodes)}")
    return raw


def _known_keys(table, keys, label, where_keys) -> None:
    for k in table:
        if k not in keys:
            raise ModelError(
                f"{label}.{k} is not a known key; valid keys in {where_keys} are " + ", ".join(keys)
            )


def _shown(nodes) -> str:
    nodes = sorted(nodes)
    if len(nodes) > 3 and nodes == list(range(nodes[0], nodes[-1] + 1)):
        return f"the integers {nodes[0]}..{nodes[-1]}"
    return ", ".join(str(n) for n in nodes)


def unbalances(data: dict, where: str, nodes) -> tuple:
    """The `[[unbalance]]` tables as `rotorjax.system.Unbalance`s (phase given in degrees)."""
    from ..system import Unbalance

    out = []
    for i, t in enumerate(_array(data, "unbalance", where)):
        label = f"{where}unbalance[{i}]"
        _known_keys(t, UNBALANCE_KEYS, label, "[[unbalance]]")
        node = _node(t, label, nodes)
        if "magnitude" not in t:
            raise ModelError(f"{label}.magnitude is missing: give U = m·e >= 0 [kg·m]")
        mag = _model._number(t["magnitude"], f"{label}.magnitude", "give U = m·e >= 0 [kg·m]")
        ph = _model._number(t.get("phase", 0.0), f"{label}.phase", "give an angle [deg]")
        unbalance = _model.built(
            lambda: Unbalance(node, mag, math.radians(ph)),  # noqa: B023
            label,
            t,
            UNBALANCE,
        )
        out.append(unbalance)
    return tuple(out)


def probes(data: dict, where: str, nodes) -> tuple:
    """The `[[probe]]` tables as `rotorjax.analysis.Probe`s (angle given in degrees)."""
    from ..analysis import Probe

    out = []
    for i, t in enumerate(_array(data, "probe", where)):
        label = f"{where}probe[{i}]"
        _known_keys(t, PROBE_KEYS, label, "[[probe]]")
        node = _node(t, label, nodes)
        rule = "must be a finite angle [deg]"
        ang = _model._number(t.get("angle", 0.0), f"{label}.angle", rule)
        if not math.isfinite(ang):
            raise _model._bad(f"{label}.angle", t["angle"], rule)
        name = t.get("name")
        if name is not None and not (isinstance(name, str) and name.strip()):
            raise _model._bad(f"{label}.name", name, "must be a non-empty string")
        out.append(Probe(node, math.radians(ang), name))
    return tuple(out)
