"""Model files: TOML descriptions of a bearing or of a rotor-bearing system, read into the
library's objects and written back.

- `load(source)`: the bearing or system a file (or an already-read table) describes.
- `read(source)`: the same with everything else the file says (analysis speeds, the operating
  point, the bearing descriptions), as the CLI uses it.
- `dump(obj)`: the TOML text of a bearing, a system or a read model; `load(dump(x))` rebuilds
  `x` exactly.
- `schema()`: every table and key, with its unit, default, meaning and an example.

A bad value raises `ModelError` (a `ValueError`) with one line naming the key as written in the
file (`rotor.toml: segment[1].length`), the value as given, and the valid range. Units are SI,
except speeds in rpm and bearing angles (`pads`, `grooves`, `groove_width`) in degrees.

A bearing table is parsed here and checked by its class: the class raises a
`rotorjax._validation.FieldError` for the field, which this layer re-raises under the key (and
the value as written) that set it, with the rule in the file's units. The load and speed go
through the library's own positivity check the same way.

This layer imports JAX only when it builds or writes an object (reading a bearing table builds its
class, which checks it), so the CLI's `--help` stays fast.
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike
from pathlib import Path

from ._bearing import (
    BearingSpec as BearingSpec,
    ModelError as ModelError,
    OperatingPoint as OperatingPoint,
)
from ._schema import schema as schema
from ._system import AnalysisSettings as AnalysisSettings, SystemModel as SystemModel


class BearingModel:
    """A read bearing file: `spec` (`BearingSpec`), `operating` (`OperatingPoint`: the load and
    speed of `[operating]`, or the defaults) and `source`. `bearing` builds the bearing."""

    def __init__(self, spec: BearingSpec, operating: OperatingPoint, source: str):
        self.spec = spec
        self.operating = operating
        self.source = source

    @property
    def bearing(self):
        return self.spec.build()

    def __repr__(self) -> str:
        return f"BearingModel({self.spec!r}, {self.operating!r}, source={self.source!r})"


def _data(source) -> tuple[dict, str, str]:
    """(table, label prefix, source name) of a path or an already-read table."""
    from ._bearing import load_toml

    if isinstance(source, Mapping):
        return dict(source), "", "<table>"
    if isinstance(source, str | PathLike):
        p, data = load_toml(source)
        return data, f"{p.name}: ", str(p)
    raise ModelError(
        f"source = {source!r} is invalid: give a model-file path or a table (dict) read from one"
    )


def read(source) -> SystemModel | BearingModel:
    """Read and validate a model file.

    **Arguments:** `source`: a path to a TOML file, or a table (a `dict` as `tomllib` returns).

    **Returns:** a `SystemModel` for a system file (one with a `[model]` table; `analysis` is
    None when the file has no `[analysis]` table) or a `BearingModel` for a bearing file (a
    `[bearing]` table without `[model]`).

    **Raises:** `ModelError` naming the file, key, value and valid range.
    """
    from . import _bearing, _system

    data, where, name = _data(source)
    if "model" in data:
        return _system.system_model_from_data(data, where, name, require_analysis=False)
    if "bearing" in data:
        label = Path(name).name if where else "model"
        spec, op = _bearing.resolve(*_bearing.layers_from_data(data, label))
        return BearingModel(spec, op, name)
    raise ModelError(
        f"{where or 'the table '}has neither a [model] table (a system: kind = 'jeffcott' or "
        "'rotor') nor a [bearing] table (a bearing file)"
    )


def load(source):
    """The bearing or system a model file describes.

    **Arguments:** `source`: a path to a TOML file, or a table read from one.

    **Returns:** a `rotorjax.system` object (`JeffcottSystem`, `RotorBearingSystem`) for a
    system file, a `rotorjax.bearing` bearing for a bearing file.

    **Raises:** `ModelError` naming the file, key, value and valid range.
    """
    model = read(source)
    if isinstance(model, BearingModel):
        try:
            return model.bearing
        except ValueError as e:
            raise ModelError(f"bearing: {str(e).splitlines()[0]}") from None
    return model.system


def dump(obj, *, name: str | None = None) -> str:
    """The model file (TOML text) of `obj`: a bearing, a `JeffcottSystem`, a `RotorBearingSystem`,
    a `SystemModel` (its analysis speeds are written too) or a `BearingModel` (with its
    operating point). `load(dump(x))` rebuilds `x` exactly.

    A Jeffcott rotor is written in the SI form (masses and stiffness), whatever form it was read
    from; a transfer-matrix rotor's runs of equal segments are written once, with `count`.

    **Raises:** `ValueError` for what a model file cannot hold: an unbalance, foundation motion,
    a non-standard gravity, or a bearing type without a file form.
    """
    from ..bearing import AbstractBearing
    from ._dump import _bearing_table, excitation_tables, system_data, to_toml

    if isinstance(obj, SystemModel):
        data = system_data(obj.system, name=name or obj.name, analysis=obj.analysis)
        data |= excitation_tables(obj.unbalance, obj.probes)
    elif isinstance(obj, BearingModel):
        data = {
            "bearing": _bearing_table(obj.bearing),
            "operating": {"load": obj.operating.load}
            | (
                {"omega": obj.operating.omega}
                if obj.operating.rpm is None
                else {"speed": obj.operating.rpm}
            ),
        }
    elif isinstance(obj, AbstractBearing):
        data = {"bearing": _bearing_table(obj)}
    else:
        data = system_data(obj, name=name)
    return to_toml(data)
