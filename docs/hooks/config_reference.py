"""The configuration reference, generated from the code when the site is built.

A page holding the line ``<!-- config-reference -->`` gets, in its place, one table per
section of a configuration: every key with its type, default, unit and meaning, read
from the core's declaration of each table: ``motionforce.config.TABLE_SCHEMAS`` and, for
the plants, ``motionforce.config.PLANT_SCHEMAS`` (a URDF plant's surface,
``TAGGED_SCHEMAS``). So the reference cannot drift from the
code: a new key appears on the next build.

``reference()`` is also what ``tests/test_docs.py`` checks against ``Config()``.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

MARKER = "<!-- config-reference -->"
SIGNALS_MARKER = "<!-- signal-reference -->"

_SHAPES = {
    "coordinates": "(k, n)",
    "inputs": "(k, m)",
    "tracked": "(k, n-l)",
    "constraints": "(k, l)",
    "bounds": "(k, 5)",
    "scalar": "(k,)",
}

# A unit is a parenthesised run of SI symbols, powers, products and quotients:
# "(s)", "(N m s/rad)", "(kg m^2, kg m^2/s, kg m^2, N m, N m)", "(rad or m)", "(1/s)".
_SYMBOL = r"(?:1|s|rad|m|kg|N|Hz|W|J)(?:\^-?\d+)?"
_UNIT = rf"{_SYMBOL}(?:[ /]{_SYMBOL})*"
_UNITS = re.compile(rf"\(({_UNIT}(?:(?:, | or ){_UNIT})*)\)")


def unit(doc: str) -> str:
    """The first unit a field's doc states in parentheses, or "" where it states none
    (a count, a name, a dimensionless gain)."""
    m = _UNITS.search(" ".join(doc.split()))
    return m[1] if m else ""


_RUST_TYPES = {
    "f64": "float",
    "usize": "integer",
    "u64": "integer",
    "bool": "bool",
    "String": "string",
    "Vec<f64>": "list of floats",
    "Vec<String>": "list of strings",
    "JointTable": "table of joint = value",
    "SurfaceTable": "table",
    "PlantOverrides": "table of plant keys",
    "JointValues": "list of floats, or table of joint = float",
    "Vec<Vec<f64>>": "matrix (list of rows)",
}

# Nested tables, listed in sections of their own.
_TABLES = {"PlantConfig", "ControllerConfig", "ReferenceConfig", "DisturbanceConfig"}


def _value_text(value: Any) -> str:
    """A default as TOML writes it, lists on one line."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and math.isfinite(value):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, dict)):
        if isinstance(value, dict) and not value:
            return "{}"
        return json.dumps(value)
    return repr(value)


def _prose(text: str) -> str:
    """A docstring as one line of Markdown: its ``x`` literals as code, its
    :class:`X` roles as the name in code."""
    text = re.sub(r":(?:class|func|meth|data|attr|exc):`~?([^`]+)`", r"`\1`", text)
    return " ".join(text.replace("``", "`").split())


def _cell(text: str) -> str:
    """Text for one table cell: one line, pipes escaped."""
    return _prose(text).replace("|", "\\|")


def _row(key: str, type_text: str, default: Any, doc: str) -> str:
    if default == "(required)":
        default_text = default
    else:
        default_text = f"`{_value_text(default)}`" if default is not None else "(the section)"
    cells = [f"`{key}`", type_text, default_text, unit(doc), doc]
    return "| " + " | ".join(_cell(c) if i else c for i, c in enumerate(cells)) + " |"


_HEADER = "| key | type | default | unit | meaning |\n|---|---|---|---|---|"


def _field_doc(f: dict[str, Any]) -> str:
    """A field's doc, with the kinds a tagged table's key belongs to."""
    kinds = f.get("kinds") or []
    only = f" Kind {' or '.join(f'`{k}`' for k in kinds)} only." if kinds else ""
    return f["doc"] + only


def _schema_table(name: str) -> list[str]:
    from motionforce.config import TABLE_SCHEMAS

    rows = [_HEADER]
    for f in TABLE_SCHEMAS[name]["fields"]:
        if f["ty"] in _TABLES:
            continue  # a section of its own, below
        if f["ty"] in ("ScheduleConfig", "ModelConfig"):
            rows.append(_row(f["name"], "table", None, _field_doc(f)))
            continue
        rows.append(
            _row(f["name"], _RUST_TYPES.get(f["ty"], "string"), f["default"], _field_doc(f))
        )
    return rows


def _plant_table(schema: dict[str, Any]) -> list[str]:
    rows = [_HEADER, _row("kind", "string", schema["kind"], "The plant kind.")]
    for f in schema["table"]["fields"]:
        rows.append(_row(f["name"], _RUST_TYPES.get(f["ty"], "string"), f["default"], f["doc"]))
    return rows


def reference() -> str:
    """The whole configuration reference as Markdown."""
    from motionforce.config import PLANT_SCHEMAS, TABLE_SCHEMAS, TAGGED_SCHEMAS

    def doc(name: str) -> str:
        return _prose(TABLE_SCHEMAS[name]["doc"])

    out: list[str] = []
    out += ["### Top level", ""]
    out += _schema_table("Config")
    out += ["", "### `[controller]`", ""]
    out += _schema_table("Controller")
    out += ["", "### `[controller.model]`", "", doc("ControllerModel"), ""]
    out += _schema_table("ControllerModel")
    out += ["", "### `[controller.delta]` and `[controller.sigma]`", "", doc("Schedule"), ""]
    out += _schema_table("Schedule")
    out += ["", "### `[reference]`", "", doc("Reference"), ""]
    out += _schema_table("Reference")
    out += ["", "### `[disturbance]`", "", doc("Disturbance"), ""]
    out += _schema_table("Disturbance")
    out += [
        "",
        "### `[plant]`",
        "",
        "The `kind` key selects the plant; each kind has its own keys. The default plant is "
        '`two-link-circle`. A plant written in Python (`kind = "python"`) is built in '
        "Python, not in a file: see [Your own plant](own-plant.md).",
    ]
    for kind, schema in PLANT_SCHEMAS.items():
        if kind == "python":
            continue
        out += ["", f'#### `kind = "{kind}"`', "", _prose(schema["table"]["doc"]), ""]
        out += _plant_table(schema)
    surface = TAGGED_SCHEMAS["SurfaceTable"]
    out += [
        "",
        "#### A URDF plant's `surface`",
        "",
        f"The `kind` key selects the surface (`{surface['default_kind']}` where none is given); "
        "each kind has its own keys, those without a default required.",
    ]
    for k in surface["kinds"]:
        out += ["", f'`kind = "{k["kind"]}"`: {_prose(k["table"]["doc"])}', "", _HEADER]
        for f in k["table"]["fields"]:
            default = "(required)" if f.get("required") else f["default"]
            out.append(_row(f["name"], _RUST_TYPES.get(f["ty"], "string"), default, f["doc"]))
    return "\n".join(out) + "\n"


def signal_reference() -> str:
    """The table of the signals a run records, from the core's declaration
    (``motionforce.config.SIGNAL_SCHEMAS``)."""
    from motionforce.config import SIGNAL_SCHEMAS

    rows = [
        "| signal | shape | unit | what |",
        "|---|---|---|---|",
        "| `t` | (k,) | s | time, `k * dt` or `k * control_period` |",
    ]
    for name, schema in SIGNAL_SCHEMAS.items():
        cells = [_SHAPES[schema["width"]], schema["unit"], schema["doc"]]
        rows.append(f"| `{name}` | " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(rows) + "\n"


def on_page_markdown(markdown: str, **kwargs: Any) -> str:
    """mkdocs hook: the marker lines become the references."""
    if MARKER in markdown:
        markdown = markdown.replace(MARKER, reference())
    if SIGNALS_MARKER in markdown:
        markdown = markdown.replace(SIGNALS_MARKER, signal_reference())
    return markdown
