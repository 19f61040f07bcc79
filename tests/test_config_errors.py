"""Configuration: TOML round trips, overrides, and clear errors for bad input."""

from __future__ import annotations

import copy
import dataclasses
import json
import re

import numpy as np
import pytest

import motionforce as mf
from motionforce import robots
from motionforce._tables import KINDS
from motionforce.config import locate, parse_assignment


def test_toml_round_trip(paper, tmp_path):
    path = tmp_path / "c.toml"
    paper.save(path)
    again = mf.Config.load(path)
    assert again == paper
    assert mf.Config.from_toml(paper.to_toml()).to_json() == paper.to_json()


def test_defaults_are_the_paper_scenario(paper):
    assert mf.Config() == paper


def test_partial_toml_takes_defaults():
    cfg = mf.Config.from_toml('duration = 2.0\n[controller]\nlaw = "robust"\nrho = 3\n')
    assert cfg.duration == 2.0 and cfg.controller.law == "robust"
    assert cfg.controller.rho == [3.0]
    assert cfg.controller.K == [[1.0, 0.0], [0.0, 1.0]]


def test_a_byte_order_mark_is_dropped(paper, tmp_path):
    path = tmp_path / "bom.toml"
    path.write_text('duration = 2.0\n[controller]\nlaw = "robust"\n', encoding="utf-8-sig")
    assert path.read_bytes().startswith(b"\xef\xbb\xbf")
    cfg = mf.Config.load(path)
    assert cfg.duration == 2.0 and cfg.controller.law == "robust"
    assert mf.Config.from_toml("\ufeff" + paper.to_toml()) == paper
    with pytest.raises(mf.ConfigError, match=r"^dt: expected a number, got 'x' \(.*, line 1\)$"):
        mf.Config.from_toml('\ufeffdt = "x"\n', "bom.toml")


@pytest.mark.parametrize(
    "text",
    [
        # dots in values, strings and comments are no key's parts
        "[reference]\nkind = 'table'\ntimes = [" + ", ".join(f"{i}.5" for i in range(200)) + "]\n",
        'mode = "continuous" # ' + "." * 100 + "\n",
        "[plant]\nkind = 'n-link-arm'\ncurve = '''line''' # '" + "." * 100 + "\n",
        'mode = """\ncontinuous""" # """' + "a." * 100 + "\n",
        '"a.b.c".d = 1 # ' + "x." * 40 + "\n",
        'a = "\\"' + "." * 50 + '"\n',
        "a = '''x''''' # " + "." * 50 + "\n",
    ],
)
def test_dots_outside_keys_are_not_counted(text):
    # each is read (into an unknown key, or a value that is checked later)
    try:
        mf.Config.from_toml(text, "ok.toml")
    except mf.ConfigError as err:
        assert "dotted parts" not in str(err), err


def test_a_key_of_32_parts_is_read_one_of_33_is_not():
    with pytest.raises(mf.ConfigError, match=r"^a: unknown key"):
        mf.Config.from_toml("a." * 31 + "a = 1\n")
    with pytest.raises(mf.ConfigError, match=r"a key of more than 32 dotted parts$"):
        mf.Config.from_toml("a." * 32 + "a = 1\n")
    # quoted parts count, whatever they hold
    with pytest.raises(mf.ConfigError, match=r"a key of more than 32 dotted parts$"):
        mf.Config.from_toml('"=".' * 40 + "a = 1\n")
    # a string that is not closed on its line ends there
    with pytest.raises(mf.ConfigError, match=r"a key of more than 32 dotted parts$"):
        mf.Config.from_toml('x = "open\n' + "a." * 40 + "a = 1\n")


def test_a_text_of_1_mib_is_read(tmp_path):
    text = "duration = 2.0\n" + "#" * (2**20 - 16) + "\n"
    assert len(text.encode()) == 2**20
    path = tmp_path / "limit.toml"
    path.write_text(text)
    assert mf.Config.load(path).duration == 2.0
    path.write_text(text + " ")
    with pytest.raises(mf.ConfigError, match="more than 1 MiB"):
        mf.Config.load(path)


def test_set_dotted_key(paper):
    key, value = parse_assignment("controller.K_I=[2.0]")
    cfg = paper.with_value(key, value)
    assert cfg.controller.K_I == [2.0]
    assert paper.controller.K_I == [1.0]
    assert parse_assignment("mode=sampled") == ("mode", "sampled")


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_divergence_keeps_what_was_recorded(paper, mode):
    cfg = paper.replace(duration=5.0, max_state=1.5, record_every=1, mode=mode)
    with pytest.raises(mf.DivergenceError) as info:
        mf.simulate(cfg)
    err = info.value
    # The component that left the bound is named, with its value.
    assert err.quantity.startswith("force integral[0] = 1.50"), err.quantity
    assert "(bound 1.5)" in err.quantity and 0 < err.t < 5.0
    assert f"t = {err.t} s" in str(err)
    partial = err.partial
    assert isinstance(partial, mf.Result) and len(partial) > 10
    # The step from t_k failed at t_k+1 = err.t: its row (t_k) is not kept,
    # those before it are.
    step = cfg.control_period if mode == "sampled" else cfg.dt
    assert len(partial) == round(err.t / step) - 1
    # the rows kept are exactly those of the same run without the bound
    full = mf.simulate(cfg.replace(max_state=1e6))
    k = len(partial)
    assert np.array_equal(full.q[:k], partial.q) and np.array_equal(full.tau[:k], partial.tau)


def _without_other_kinds(table: dict, cls: str) -> dict:
    """A tagged table's keys that belong to its kind."""
    kinds = KINDS[cls]
    return {k: v for k, v in table.items() if k not in kinds or table["kind"] in kinds[k]}


@pytest.mark.parametrize("name", sorted(mf.scenarios()))
def test_to_dict_is_asdict_and_shares_nothing(name):
    cfg = mf.scenario(name)
    data = cfg.to_dict()
    full = dataclasses.asdict(cfg)
    # asdict, but a tagged table leaves out the keys of other kinds (at their defaults)
    full["reference"] = _without_other_kinds(full["reference"], "Reference")
    full["disturbance"] = _without_other_kinds(full["disturbance"], "Disturbance")
    for schedule in ("delta", "sigma"):
        full["controller"][schedule] = _without_other_kinds(
            full["controller"][schedule], "Schedule"
        )
    if "base" in full["plant"]:
        # a base's key left at None (a wheel's radius from the file) is not written
        full["plant"]["base"] = {k: v for k, v in full["plant"]["base"].items() if v is not None}
    assert data == full
    path = full["plant"].get("path", "")
    if path.startswith("robot:"):
        # the core reads the installed robot's file
        full["plant"]["path"] = str(robots.path(path[len("robot:") :]))
    assert cfg.to_json() == json.dumps(full)
    assert mf.Config.from_dict(data) == cfg
    before = copy.deepcopy(cfg)
    data["controller"]["K"][0][0] = -1.0
    data["plant"]["kind"] = "changed"
    data["signals"].clear()
    for table in (v for v in data["plant"].values() if isinstance(v, dict)):
        # a URDF plant's surface and joint tables are dicts: copies too
        table["changed"] = 1.0
    assert cfg == before


@pytest.mark.parametrize("scale", [1e-300, 1e300])
def test_a_gain_positive_definite_at_any_scale_passes(paper, scale):
    cfg = paper.with_value("controller.K", [[scale, 0.0], [0.0, 1.0]])
    cfg.validate()


def test_with_value_in_a_surface_leaves_the_original_alone():
    cfg = mf.scenario("ur5-table")
    offset = cfg.plant.surface["offset"]
    moved = cfg.with_value("plant.surface.offset", 1.0)
    assert moved.plant.surface["offset"] == 1.0
    assert cfg.plant.surface["offset"] == offset


# -- the line of a key, however the TOML writes it ----------------------------


@pytest.mark.parametrize(
    ("text", "field", "line"),
    [
        # a dotted key, at the top level and inside a table
        ('duration = 2.0\ncontroller.law = "robust"\ncontroller.rho = "five"\n', "rho", 3),
        ('duration = 2.0\n[controller]\nlaw = "robust"\ndelta.scale = "big"\n', "scale", 4),
        # an inline table (found today through its key's line)
        ('duration = 2.0\n\ncontroller = { law = "robust", rho = "five" }\n', "rho", 3),
        # a quoted key, and a quoted table name
        ('duration = 2.0\n[controller]\nlaw = "robust"\n"rho" = "five"\n', "rho", 4),
        ('duration = 2.0\n["controller"]\nlaw = "robust"\n\n\'rho\' = "five"\n', "rho", 5),
        # an element of a list written over several lines
        ("[controller]\nK = [\n  [1.0, 0.0],\n  [0.0, 'x'],\n]\n", r"K\[1\]\[1\]", 4),
    ],
)
def test_an_error_names_the_line_of_its_key(text, field, line):
    with pytest.raises(mf.ConfigError, match=rf"{field}.*\(bad.toml, line {line}\)$") as info:
        mf.Config.from_toml(text, "bad.toml")
    assert info.value.line == line


def test_an_error_in_an_array_of_tables_names_its_line(tmp_path):
    # a study's windows written as an array of tables (they are [t0, t1] pairs)
    text = 'base = "paper-holonomic"\nruns = 2\n\n[[windows]]\nt0 = 0\n\n[[windows]]\nt0 = 1\n'
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(mf.ConfigError, match=r"^windows\[0\]: .*\(.*s.toml, line 4\)$"):
        mf.Study.load(path)
    # each table of the array has the line of its header, each key its own
    assert locate(text, "windows") == 4
    assert locate(text, "windows[1]") == 7
    assert locate(text, "windows[1].t0") == 8
    assert locate(text, "windows[1].t1") == 7
    assert locate(text, "windows[2]") == 4


# -- every key of the schema is named, with its line ---------------------------


def _bad_value(ty: str) -> str:
    """A TOML value of another type than a key of Rust type ``ty`` takes."""
    return {"String": "5", "Vec<String>": "[5]"}.get(ty, '"bad"')


def _schema_cases() -> list[tuple[str, str, int]]:
    """(text, key, line) for a bad value of each key the core declares, and for
    the keys of a URDF plant's surface and its locked joints."""
    from motionforce.config import PLANT_SCHEMAS, TABLE_SCHEMAS

    headers = {
        "Config": "",
        "Controller": "controller",
        "ControllerModel": "controller.model",
        "Schedule": "controller.delta",
        "Reference": "reference",
        "Disturbance": "disturbance",
    }
    cases = []
    for name, table in TABLE_SCHEMAS.items():
        head = headers[name]
        for f in table["fields"]:
            text = (f"[{head}]\n" if head else "") + f"{f['name']} = {_bad_value(f['ty'])}\n"
            cases.append((text, f"{head}.{f['name']}" if head else f["name"], 2 if head else 1))
    for kind, schema in PLANT_SCHEMAS.items():
        if kind == "python":
            continue  # built in Python, never from a file
        for f in schema["table"]["fields"]:
            text = f'[plant]\nkind = "{kind}"\n{f["name"]} = {_bad_value(f["ty"])}\n'
            cases.append((text, f"plant.{f['name']}", 3))
    surface = '[plant]\nkind = "urdf"\ntip = "t"\n\n[plant.surface]\n'
    cases.append((surface + 'kind = "sphre"\n', "plant.surface.kind", 6))
    for kind, keys in {"plane": ("normal", "offset"), "sphere": ("center", "radius")}.items():
        for key in keys:
            cases.append((surface + f'kind = "{kind}"\n{key} = "bad"\n', f"plant.surface.{key}", 7))
    cases.append((surface + 'kind = "point"\nposition = "bad"\n', "plant.surface.position", 7))
    cases.append(('[plant]\nkind = "urdf"\nlocked = []\n', "plant.locked", 3))
    cases.append(('[plant]\nkind = "urdf"\n\nlocked = { a = "x" }\n', "plant.locked.a", 4))
    return cases


@pytest.mark.parametrize(("text", "key", "line"), _schema_cases(), ids=lambda v: str(v)[:40])
def test_a_bad_value_of_any_key_names_the_key_and_its_line(text, key, line, tmp_path, capsys):
    from motionforce.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["run", str(path)]) == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    head = re.escape(f"motionforce: error: ConfigError: {key}")
    assert re.match(rf"{head}(\[0\])?: .*\({re.escape(str(path))}, line {line}\)$", message), (
        message
    )
