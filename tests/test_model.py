"""The model layer (`rotorjax.model`): load, dump and load again give the same object, for every
example and every bearing type; the schema documents exactly the keys the loader accepts."""

import copy
import pickle
import re
import tomllib
from pathlib import Path

import jax.tree_util as jtu
import numpy as np
import pytest

import rotorjax as rj
from rotorjax import model as M
from rotorjax.model import _bearing, _linear, _system

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.toml"))
GRID = [8, 32]


def assert_same(x, y):
    """The same object: the same tree (classes and static fields: pads, grids, nodes) and
    bit-equal leaves."""
    assert jtu.tree_structure(x) == jtu.tree_structure(y)
    for a, b in zip(jtu.tree_leaves(x), jtu.tree_leaves(y), strict=True):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def round_trip(source):
    first = M.read(source)
    text = M.dump(first)
    second = M.read(tomllib.loads(text))
    obj1 = first.bearing if isinstance(first, M.BearingModel) else first.system
    obj2 = second.bearing if isinstance(second, M.BearingModel) else second.system
    assert_same(obj1, obj2)
    assert M.dump(second) == text  # and the text is a fixed point
    return first, second


def test_examples_exist():
    assert {p.name for p in EXAMPLES} >= {"jeffcott.toml", "rotor.toml", "bearing_lemon.toml"}


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_example_round_trips(path):
    first, second = round_trip(path)
    assert_same(M.load(path), first.bearing if isinstance(first, M.BearingModel) else first.system)
    if isinstance(first, M.SystemModel):
        assert second.analysis == first.analysis and second.name == first.name
        assert second.kind == first.kind

        def unbalance(model):
            return [(u.node, float(u.magnitude), float(u.phase)) for u in model.unbalance]

        assert unbalance(second) == unbalance(first)
        assert second.probes == first.probes
    else:
        assert second.operating == first.operating


BEARINGS = {
    "plain": {"type": "plain", "grooves": [30.0, 210.0], "groove_width": 18.5},
    "plain_ungrooved": {"type": "plain"},
    "partial": {"type": "partial", "pads": [[200.0, 337.5]]},
    "lemon": {"type": "lemon", "preload": 0.37, "pads": [[12.5, 167.0], [191.0, 349.0]]},
    "offset": {"type": "offset", "preload": 0.3, "offset": 21e-6},
    "short": {"type": "short", "viscosity": 0.011},
    "tilting-pad": {
        "type": "tilting-pad",
        "n_pads": 5,
        "pad_arc": 60.0,
        "pivot_offset": 0.6,
        "load_on_pad": False,
        "preload": 0.3,
        "pad_mass": 2.0,
        "pad_inertia": 1e-3,
        "pad_thickness": 0.01,
        "pivot_stiffness": 5e8,
    },
    "tilting-pad_rigid": {"type": "tilting-pad", "pad_mass": 1.5, "pad_inertia": 2e-3},
}


def _with_grid(table):
    t = {"radius": 0.06, "length": 0.045, "clearance": 80e-6, **table}
    if t["type"] != "short":
        t["grid"] = GRID
    return t


@pytest.mark.parametrize("kind", sorted(BEARINGS))
def test_every_bearing_type_round_trips(kind):
    table = _with_grid(BEARINGS[kind])
    round_trip({"bearing": table, "operating": {"load": 3e3, "speed": 4500.0}})
    jeffcott = {
        "model": {"kind": "jeffcott", "name": kind},
        "jeffcott": {"disk_mass": 80.0, "journal_mass": 5.0, "shaft_stiffness": 2e7},
        "bearing": table,
        "pedestal": {"mass_x": 30.0, "mass_y": 31.0, "stiffness_x": 1e8, "stiffness_y": 2e8},
        "analysis": {"speed_range": [500.0, 9000.0]},
    }
    round_trip(jeffcott)
    rotor = {
        "model": {"kind": "rotor"},
        "segment": [
            {"length": 0.05, "outer_diameter": 0.09},
            {"length": 0.2, "outer_diameter": 0.12, "inner_diameter": 0.03, "count": 3},
            {"length": 0.05, "outer_diameter": 0.09, "shear_factor": 1.2, "density": 7850.0},
        ],
        "disk": [{"node": 2, "mass": 40.0, "diametral_inertia": 0.5, "polar_inertia": 1.0}],
        "bearing": [
            {"node": 0, **table},
            {
                "node": 5,
                **table,
                "pedestal": {
                    "mass_x": 9.0,
                    "mass_y": 9.0,
                    "stiffness_x": 5e8,
                    "stiffness_y": 5e8,
                    "damping_x": 3e4,
                },
            },
        ],
    }
    first, _ = round_trip(rotor)
    assert first.analysis is None  # the library reads a system without [analysis]


def test_groups_form_is_written_in_si_and_rebuilds_the_same_system():
    data = tomllib.loads(
        (Path(__file__).parent.parent / "examples/jeffcott_groups.toml").read_text()
    )
    text = M.dump(M.read(data))
    assert "gamma" not in text and "disk_mass" in text and "viscosity" in text
    assert_same(M.load(data), M.load(tomllib.loads(text)))


# ---------------------------------------------------------------------------------------------
# The schema and the loader agree.


def test_schema_keys_are_the_loader_keys():
    s = M.schema()
    assert set(s) == {"bearing", "jeffcott", "rotor", "linear_bearing"}
    assert tuple(s["linear_bearing"]["bearing"]) == ("node", "pedestal") + _linear.LINEAR_KEYS
    assert tuple(s["rotor"]["unbalance"]) == _linear.UNBALANCE_KEYS
    assert tuple(s["rotor"]["probe"]) == _linear.PROBE_KEYS
    assert tuple(s["bearing"]["bearing"]) == _bearing.BEARING_KEYS
    assert tuple(s["bearing"]["operating"]) == _bearing.OPERATING_KEYS
    assert tuple(s["jeffcott"]) == _system.TOP_TABLES["jeffcott"]
    assert tuple(s["rotor"]) == _system.TOP_TABLES["rotor"]
    assert tuple(s["jeffcott"]["jeffcott"]) == (
        _system.JEFFCOTT_SI_KEYS + _system.JEFFCOTT_GROUP_KEYS
    )
    assert tuple(s["jeffcott"]["pedestal"]) == _system.PEDESTAL_KEYS
    assert tuple(s["rotor"]["segment"]) == _system.SEGMENT_KEYS
    assert tuple(s["rotor"]["disk"]) == _system.DISK_KEYS
    assert tuple(s["rotor"]["analysis"]) == _system.ANALYSIS_KEYS
    # Each bearing type's constructor keys are the keys the schema says apply to it.
    for btype, (_, keys) in _bearing.BEARING_CLASSES.items():
        applies = {
            k for k, d in s["bearing"]["bearing"].items() if btype in d.get("applies_to", [])
        }
        assert applies == set(keys), btype
        # ... and its defaults are the schema's (a per-type default written in the schema's text).
        for key, default in keys.items():
            documented = s["bearing"]["bearing"][key]["default"]
            if default is _bearing.REQUIRED or default is None:
                assert documented is None, (btype, key)
            elif isinstance(documented, str) and key != "cavitation":
                shown = (
                    f"{default:g}"
                    if isinstance(default, float)
                    else "[" + ", ".join(f"[{a:g}, {b:g}]" for a, b in default) + "]"
                )
                assert shown in documented, (btype, key, documented)
            else:
                assert documented == (list(default) if isinstance(default, tuple) else default)
    for form in s.values():
        for table in form.values():
            for key, d in table.items():
                assert d["doc"] and "example" in d, key


def _bases():
    """A minimal valid table of each form, and where in it each schema table lives."""
    si = {"disk_mass": 80.0, "journal_mass": 5.0, "shaft_stiffness": 2e7}
    jeff = {
        "model": {"kind": "jeffcott"},
        "jeffcott": si,
        "bearing": {"grid": GRID},
        "analysis": {"speed_range": [500.0, 9000.0]},
    }
    rotor = {
        "model": {"kind": "rotor"},
        "segment": [{"length": 0.3, "outer_diameter": 0.1}],
        "bearing": [{"node": 0, "grid": GRID}, {"node": 1, "grid": GRID}],
        "analysis": {"speed_range": [500.0, 9000.0]},
    }
    linear = copy.deepcopy(rotor)
    linear["bearing"][0] = {"node": 0, "type": "linear", "kxx": 1e8}
    return {
        "bearing": {"bearing": {"grid": GRID}, "operating": {}},
        "jeffcott": jeff,
        "rotor": rotor,
        "linear_bearing": linear,
    }


def _place(form, table, key, d, base):
    """`base` with `key` (of schema `table`) set to its example; None when no single key can be
    shown alone (the key needs its partners, which the base then gets)."""
    doc = copy.deepcopy(base)
    ex = d["example"]
    if table in ("unbalance", "probe"):
        element = {k: v["example"] for k, v in M.schema()[form][table].items() if v.get("required")}
        element["node"] = 0
        doc[table] = [element]
        if key != "node":
            element[key] = ex
        return doc
    if form == "linear_bearing":
        target = doc["bearing"][0]
        if key == "pedestal":
            ex = {k: v["example"] for k, v in M.schema()["jeffcott"]["pedestal"].items()}
        elif key == "speeds":
            target["kxx"] = [1e8, 2e8, 3e8]
        if key not in ("node", "type"):
            target[key] = ex
        return doc
    if form == "rotor" and table in ("segment", "disk", "bearing"):
        if table == "disk":
            element = {k: v["example"] for k, v in M.schema()["rotor"]["disk"].items()}
            doc["disk"] = [element]
            return doc
        target = doc[table][0]
    elif table == "pedestal":
        ped = {
            k: v["example"]
            for k, v in M.schema()["jeffcott"]["pedestal"].items()
            if v.get("required")
        }
        doc["pedestal"] = ped
        target = ped
    else:
        target = doc.setdefault(table, {})
    if key == "pedestal":  # the rotor bearing's own pedestal table
        ex = {k: v["example"] for k, v in M.schema()["jeffcott"]["pedestal"].items()}
    if table in ("bearing",) and "applies_to" in d:
        target["type"] = d["applies_to"][-1]  # (the example of pads has two: not partial)
        if target["type"] == "offset" and key != "offset":
            target["offset"] = 20e-6
        if target["type"] == "short":
            target.pop("grid", None)
        if target["type"] == "tilting-pad":
            target.setdefault("pad_mass", 2.0)
            target.setdefault("pad_inertia", 1e-3)
    if form == "jeffcott" and key in _system.JEFFCOTT_GROUP_KEYS:
        doc["jeffcott"] = {"gamma": 0.5, "stiffness_bar": 1.0}
        target = doc["jeffcott"]
    if table == "model" and key == "kind":
        ex = form
    if key == "type":
        ex = "short"
        target.pop("grid", None)
    target[key] = ex
    return doc


def test_the_loader_accepts_every_documented_key_and_rejects_others():
    bases = _bases()
    seen = 0
    for form, tables in M.schema().items():
        for table, keys in tables.items():
            for key, d in keys.items():
                doc = _place(form, table, key, d, bases[form])
                M.read(doc)  # accepted: raises ModelError otherwise
                seen += 1
            bad = _place(form, table, "not_a_key", {"example": 1.0}, bases[form])
            if (form == "rotor" and table == "disk") or table in ("unbalance", "probe"):
                bad[table][0]["not_a_key"] = 1.0
            with pytest.raises(M.ModelError, match="not_a_key is not a known key"):
                M.read(bad)
    assert seen == sum(len(t) for f in M.schema().values() for t in f.values())


def test_schema_markdown_lists_every_key():
    from rotorjax.model._schema import markdown

    text = markdown()
    for tables in M.schema().values():
        for keys in tables.values():
            for key in keys:
                assert f"| `{key}` |" in text


# ---------------------------------------------------------------------------------------------
# Errors.


# A bad value for each checked bearing key: (bearing table, the key, the file's value, or None to
# skip the value check; "default" marks a key left to its default that the others make invalid).
TP = {"type": "tilting-pad", "pad_mass": 1.0, "pad_inertia": 1e-3}
BAD_BEARING_FIELDS = [
    ({"type": "lemon", "radius": -0.1}, "radius", -0.1),
    ({"type": "lemon", "length": 0.0}, "length", 0.0),
    ({"type": "lemon", "clearance": -1e-4}, "clearance", -1e-4),
    ({"type": "lemon", "viscosity": 0.0}, "viscosity", 0.0),
    ({"type": "short", "radius": -0.1}, "radius", -0.1),
    ({"type": "lemon", "preload": 1.2}, "preload", 1.2),
    ({"type": "lemon", "pads": [[10.0, 170.0], [150.0, 350.0]]}, "pads", None),
    ({"type": "partial", "pads": [[10.0, 100.0], [200.0, 300.0]]}, "pads", None),
    ({"type": "plain", "grooves": [0.0, 360.0]}, "grooves", None),
    ({"type": "plain", "grooves": [10.0, 370.0]}, "grooves", None),
    ({"type": "plain", "grooves": [0.0, 180.0], "groove_width": 200.0}, "groove_width", 200.0),
    ({"type": "offset", "offset": 2e-4}, "offset", 2e-4),
    ({"type": "lemon", "grid": [1, 32]}, "grid", None),
    ({"type": "lemon", "cavitation": "jfo"}, "cavitation", "jfo"),
    ({**TP, "n_pads": 0}, "n_pads", 0),
    ({**TP, "n_pads": 4, "pad_arc": 100.0}, "pad_arc", 100.0),
    ({**TP, "n_pads": 6}, "pad_arc", "default"),  # the default 72° pads overlap 6 times round
    ({**TP, "pivot_offset": 1.5}, "pivot_offset", 1.5),
    ({**TP, "pad_mass": -1.0}, "pad_mass", -1.0),
    ({**TP, "pad_inertia": 0.0}, "pad_inertia", 0.0),
    ({**TP, "pad_thickness": -1e-3}, "pad_thickness", -1e-3),
    ({**TP, "pivot_stiffness": -1e8}, "pivot_stiffness", -1e8),
]


@pytest.mark.parametrize(
    ("table", "key", "value"),
    BAD_BEARING_FIELDS,
    ids=[f"{b[0]['type']}-{b[1]}" for b in BAD_BEARING_FIELDS],
)
def test_bearing_fields_are_checked_once_by_the_class(table, key, value, monkeypatch):
    """The model layer parses; the bearing class checks. A bad field reaches the file's user as
    the class's own rule (in degrees for an angle), under the file key that set it (or as the
    default, in the file's units): the check exists once, in the library, and the message is the
    class's `FieldError` for that field."""
    from rotorjax._validation import FieldError

    with pytest.raises(M.ModelError) as caught:
        M.load({"bearing": table})
    text = str(caught.value)
    if value == "default":
        assert text.startswith(f"default {key} = 72.0 is invalid: "), text
    else:
        assert text.startswith(f"model: bearing.{key} = "), text
    if value is not None and value != "default":
        assert text.startswith(f"model: bearing.{key} = {value!r} is invalid: "), text
    # With the class's check skipped, the file reads without complaint (the model layer checks
    # nothing itself), and building the class raises its FieldError for that field, with the
    # rule the file's message carries.
    monkeypatch.setattr(_bearing, "_checked_by_the_class", lambda spec, get: None)
    model = M.read({"bearing": table})
    with pytest.raises(FieldError) as direct:
        model.spec.build()
    assert direct.value.field == key
    rule = direct.value.rule_deg or direct.value.rule
    assert rule in text, (rule, text)
    # A FieldError survives pickling (a worker process's error reaches its parent whole).
    again = pickle.loads(pickle.dumps(direct.value))
    assert (again.field, again.rule, str(again)) == (key, direct.value.rule, str(direct.value))


@pytest.mark.parametrize(
    ("table", "index", "key", "value", "rule"),
    [
        ("segment", 0, "length", -1.0, "must be > 0 (and finite) [m]"),
        ("segment", 0, "inner_diameter", 1.0, "must be < outer_diameter = 0.1 [m]"),
        ("disk", 0, "mass", -3.0, "must be >= 0 (and finite) [kg]"),
        ("bearing", 0, "preload", 1.5, "must lie in [0, 1)"),
        ("unbalance", 0, "magnitude", -1e-3, "must be >= 0 (and finite) [kg·m]"),
    ],
)
def test_rotor_tables_are_checked_by_the_classes(table, index, key, value, rule):
    """The rotor's segments, disks, bearings and unbalance: the message is the class's rule
    (ShaftSegment, Disk, LemonBoreBearing, Unbalance) under the table's key, with the value as
    written."""
    data = tomllib.loads((Path(__file__).parent.parent / "examples" / "rotor.toml").read_text())
    data[table][index][key] = value
    with pytest.raises(M.ModelError) as caught:
        M.load(data)
    assert str(caught.value) == f"{table}[{index}].{key} = {value!r} is invalid: {rule}"


@pytest.mark.parametrize(
    ("key", "value", "rule"),
    [
        ("gamma", -0.5, "must be > 0 (and finite)"),
        ("stiffness_bar", 0.0, "must be > 0 (and finite)"),
        ("journal_fraction", 0.6, "must lie in (0, 0.5): each journal's share m_j/M"),
    ],
)
def test_groups_form_is_checked_by_the_preset(key, value, rule):
    """The Jeffcott groups form (Γ, K̄, …): `jeffcott_from_groups` checks them (a library user
    gets the same rule), and the file's message names the key."""
    table = {"gamma": 0.5, "stiffness_bar": 1.0, key: value}
    data = {"model": {"kind": "jeffcott"}, "jeffcott": table, "bearing": {"type": "lemon"}}
    with pytest.raises(M.ModelError) as caught:
        M.load(data)
    assert str(caught.value).startswith(f"jeffcott.{key} = {value!r} is invalid: {rule}")
    with pytest.raises(ValueError, match=rf"^{key} = "):
        rj.presets.jeffcott_from_groups(**table, grid=(8, 32))


def test_load_errors_name_the_key():
    with pytest.raises(M.ModelError, match=r"bearing\.radius = -1.0 is invalid: must be > 0"):
        M.load({"bearing": {"radius": -1.0}})
    with pytest.raises(M.ModelError, match="neither a \\[model\\] table"):
        M.load({"operating": {"load": 1.0}})
    with pytest.raises(M.ModelError, match="source = 3 is invalid"):
        M.load(3)
    with pytest.raises(M.ModelError, match="does not exist"):
        M.load("no/such/file.toml")
    # A key the type requires: said where the type was chosen and how to give it.
    with pytest.raises(
        M.ModelError,
        match=r"^offset is required for an offset-halves bearing \(model: bearing\.type = offset\): "
        r"give bearing\.offset \[m\], the lobe offset",
    ):
        M.load({"bearing": {"type": "offset"}})
    with pytest.raises(M.ModelError, match=r"give bearing\.pad_inertia \[kg·m²\]"):
        M.load({"bearing": {"type": "tilting-pad", "pad_mass": 2.0}})


def test_dump_refuses_what_a_file_cannot_hold():
    system = rj.presets.jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    unbalanced = rj.presets.jeffcott(
        disk_mass=system.disk_mass,
        journal_mass=system.journal_mass,
        shaft_stiffness=system.shaft_stiffness,
        bearing=system.bearing,
        unbalance=rj.system.Unbalance(node=0, magnitude=1e-3),
    )
    with pytest.raises(ValueError, match="unbalance is invalid for a model file"):
        M.dump(unbalanced)
    with pytest.raises(ValueError, match="invalid for a model file"):
        M.dump(object())
    assert_same(M.load(tomllib.loads(M.dump(system))), system)


def test_linear_bearing_speeds_are_checked_by_the_class():
    """A linear bearing's speed table is checked by `LinearBearing` (in rad/s); the file's user
    sees the class's rule in rpm, the file's unit, with the value as written."""
    from rotorjax._validation import FieldError
    from rotorjax.bearing import LinearBearing

    for speeds, rule in (
        ([200.0, 100.0], "must be finite, >= 0 and strictly increasing [rpm]"),
        ([100.0], "give at least 2 speeds [rpm]"),
    ):
        with pytest.raises(
            M.ModelError, match=re.escape(f"b.speeds = {speeds} is invalid: {rule}")
        ):
            _linear.linear_bearing({"kxx": 1e8, "speeds": speeds}, "b")
    with pytest.raises(FieldError) as info:
        LinearBearing(1e8, speeds=[2.0, 1.0])
    assert info.value.field == "speeds"
    assert info.value.rule == "must be finite, >= 0 and strictly increasing [rad/s]"
    spec = _linear.linear_bearing({"kxx": [1e8, 2e8], "speeds": [0, 3000]}, "b")
    assert spec.speeds_rpm == (0.0, 3000.0)


def test_each_bearing_of_a_file_is_built_once(monkeypatch):
    """Reading a file builds each bearing once: the build that checks its fields makes the object
    the system then holds (the class's constructor is not called a second time)."""
    import rotorjax.bearing as B

    data = tomllib.loads((Path(__file__).parent.parent / "examples" / "rotor.toml").read_text())
    data["bearing"][1] = {"node": data["bearing"][1]["node"], "type": "linear", "kxx": 1e8}
    calls = {"LemonBoreBearing": 0, "LinearBearing": 0}
    for name in calls:
        cls = getattr(B, name)

        def counted(*args, _cls=cls, _name=name, **kwargs):
            calls[_name] += 1
            return _cls(*args, **kwargs)

        monkeypatch.setattr(B, name, counted)
    model = M.read(data)
    assert calls == {"LemonBoreBearing": 1, "LinearBearing": 1}
    first, second = model.system.bearings
    assert type(first).__name__ == "LemonBoreBearing" and type(second).__name__ == "LinearBearing"
    # The spec hands back the object it made, and still equals (and hashes as) a fresh spec.
    spec = model.bearings[0]
    assert spec.build() is first and calls["LemonBoreBearing"] == 1
    fresh = _bearing.BearingSpec(**{f: getattr(spec, f) for f in spec.__dataclass_fields__})
    assert fresh == spec and hash(fresh) == hash(spec) and repr(fresh) == repr(spec)
