"""Writes python/motionforce/_config_classes.py, the configuration's tables as typed
dataclasses, from the core's declaration of them (``motionforce._core``'s
``table_schemas``, ``plant_schemas`` and ``tagged_schemas``): one class per table,
per plant kind and per kind of a tagged table such as a URDF plant's surface, with
the core's keys, types, defaults and docs.

    python tools/generate_config_classes.py          # writes the module
    python tools/generate_config_classes.py --check  # exits 1 if it differs

Run it after changing a table in the core (and rebuilding the extension);
tests/test_plant_schema.py fails while the checked-in module differs from what
this writes. The behaviour Python adds (a Config's methods, a URDF plant's
joints, a Python plant's callbacks) stays hand-written in motionforce.config and
motionforce._config_mixins; :data:`MIXINS` names the classes it goes into."""

from __future__ import annotations

import argparse
import importlib.machinery
import importlib.util
import json
import sys
import textwrap
from pathlib import Path
from types import ModuleType
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "python" / "motionforce" / "_config_classes.py"
COMMAND = "python tools/generate_config_classes.py"

TABLE_CLASSES = {
    "ScheduleConfig": "Schedule",
    "ModelConfig": "ControllerModel",
    "ControllerConfig": "Controller",
    "ReferenceConfig": "Reference",
    "DisturbanceConfig": "Disturbance",
}
"""The Python class of each nested table of the core, by Rust type."""

TABLE_ORDER = ("Schedule", "ControllerModel", "Controller", "Reference", "Disturbance")
"""The tables other than Config, in the order written (a table before its users)."""

SCALARS = {
    "f64": "float",
    "usize": "int",
    "u64": "int",
    "bool": "bool",
    "String": "str",
    "Vec<f64>": "list[float]",
    "Vec<Vec<f64>>": "list[list[float]]",
    "Vec<String>": "list[str]",
    "Option<f64>": "float | None",
    "JointTable": "dict[str, float]",
    "PlantOverrides": "dict[str, object]",
    "JointValues": "JointValues",
    "PlantConfig": "PlantConfig",
}
"""The Python type of each Rust type a table uses besides its nested tables (a
kind enum's is ``str``)."""

MIXINS = {
    "UrdfRobot": "UrdfJoints",
    "SurfaceTable": "TableMapping",
    "BaseTable": "TableMapping",
}
"""The hand-written base (motionforce._config_mixins) of a plant class, by class
name, or of every kind of a tagged table, by Rust type."""

TAGGED = {
    "SurfaceTable": ("SurfaceConfig", "SURFACES", "Surface", "A URDF plant's surface"),
    "BaseTable": ("BaseConfig", "BASES", "Base", "A URDF plant's base"),
}
"""Per tagged table of the core: the name of its union, of its dict of classes by
kind, the suffix of its classes' names (``sphere``: ``SphereSurface``) and what
it is."""


def load_core() -> ModuleType:
    """The built extension ``motionforce._core``, loaded without importing the
    package (whose configuration module is what this writes)."""
    spec = importlib.util.find_spec("motionforce")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("motionforce is not importable (set PYTHONPATH to python/)")
    for folder in spec.submodule_search_locations:
        for path in sorted(Path(folder).glob("_core*.so")) + sorted(
            Path(folder).glob("_core*.pyd")
        ):
            loader = importlib.machinery.ExtensionFileLoader("motionforce._core", str(path))
            core_spec = importlib.util.spec_from_file_location(
                "motionforce._core", path, loader=loader
            )
            assert core_spec is not None
            module = importlib.util.module_from_spec(core_spec)
            loader.exec_module(module)
            return module
    raise SystemExit("motionforce._core is not built")


def docstring(text: str, indent: str) -> list[str]:
    """``text`` as a docstring's lines at ``indent``, wrapped at 100 columns."""
    text = text.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    paragraphs = text.split("\n")
    lines: list[str] = []
    width = 97 - len(indent)
    for p in paragraphs:
        if not p:
            lines.append("")
            continue
        sub = "  " if p.startswith("- ") else ""
        lines.extend(textwrap.wrap(p, width, subsequent_indent=sub, break_on_hyphens=False))
    if len(lines) == 1 and len(lines[0]) + 3 <= width:
        return [f'{indent}"""{lines[0]}"""']
    out = [f'{indent}"""{lines[0]}']
    out += [f"{indent}{line}" if line else "" for line in lines[1:]]
    out.append(f'{indent}"""')
    return out


def table_doc(table: dict[str, Any]) -> str:
    """A class's docstring: its table's doc and each field's, with the kinds a
    key of a tagged table belongs to."""
    lines = [table["doc"], "", "Fields (SI units):", ""]
    for f in table["fields"]:
        only = f" (kind {' or '.join(map(repr, f['kinds']))} only)" if f.get("kinds") else ""
        must = " Required." if f.get("required") else ""
        lines.append(f"- ``{f['name']}``: {f['doc']}{only}{must}")
    return "\n".join(lines)


def literal(value: Any) -> str:
    """``value`` (a default from the schema's JSON) as Python source."""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (bool, int)) or value is None:
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(literal(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k!r}: {literal(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no literal for {value!r}")


def union_line(name: str, classes: list[str]) -> list[str]:
    """``name = A | B | ...``, laid out as ruff format does: in parentheses where it is
    over 100 columns, one class a line where the parenthesised line is too."""
    line = f"{name} = {' | '.join(classes)}"
    if len(line) <= 100:
        return [line]
    inner = f"    {' | '.join(classes)}"
    if len(inner) <= 100:
        return [f"{name} = (", inner, ")"]
    return [f"{name} = (", f"    {classes[0]}", *(f"    | {c}" for c in classes[1:]), ")"]


class Writer:
    """The module's text, built from the core's schemas."""

    def __init__(self, core: ModuleType) -> None:
        self.tables: dict[str, dict[str, Any]] = json.loads(core.table_schemas())
        self.plants: list[dict[str, Any]] = json.loads(core.plant_schemas())
        self.tagged: dict[str, dict[str, Any]] = json.loads(core.tagged_schemas())
        # every class written: its fields' defaults, to write a nested default briefly
        self.defaults: dict[str, dict[str, Any]] = {}
        self.kind_classes: dict[str, dict[str, str]] = {}
        self.names: list[str] = []
        self.lines: list[str] = []

    def python_type(self, ty: str) -> str:
        if ty in TABLE_CLASSES:
            return TABLE_CLASSES[ty]
        if ty in TAGGED:
            return TAGGED[ty][0]
        return SCALARS.get(ty, "str")

    def default(self, f: dict[str, Any]) -> str:
        """The ``= ...`` of a field: a value, or a factory for a list, dict or table."""
        value, ty = f["default"], f["ty"]
        cls = TABLE_CLASSES.get(ty)
        if ty == "PlantConfig":
            cls = self.kind_classes["PlantConfig"][value["kind"]]
        elif ty in TAGGED:
            cls = self.kind_classes[ty][value["kind"]]
        if cls is not None:
            own = self.defaults[cls]
            changed = {k: v for k, v in value.items() if own.get(k) != v}
            if not changed:
                return f" = field(default_factory={cls})"
            args = ", ".join(f"{k}={literal(v)}" for k, v in changed.items())
            return f" = field(default_factory=lambda: {cls}({args}))"
        if isinstance(value, (list, dict)):
            if not value:
                return f" = field(default_factory={'list' if isinstance(value, list) else 'dict'})"
            return f" = field(default_factory=lambda: {literal(value)})"
        return f" = {literal(value)}"

    def write_class(
        self,
        name: str,
        table: dict[str, Any],
        kind: str | None = None,
        base: str | None = None,
    ) -> None:
        """A dataclass ``name`` of ``table``'s fields (a ``kind`` field first for a
        kind of a tagged table), with the core's docs."""
        required = any(f.get("required") for f in table["fields"])
        self.lines += ["", ""]
        self.lines.append("@dataclass(kw_only=True)" if required else "@dataclass")
        self.lines.append(f"class {name}({base}):" if base else f"class {name}:")
        self.lines += docstring(table_doc(table), "    ")
        self.lines.append("")
        defaults: dict[str, Any] = {}
        if kind is not None:
            self.lines.append(f"    kind: str = {literal(kind)}")
            self.lines += docstring("The table's kind.", "    ")
            defaults["kind"] = kind
        for f in table["fields"]:
            name_ = f["name"]
            annotation = self.python_type(f["ty"])
            if f.get("required"):
                self.lines.append(f"    {name_}: {annotation}")
            else:
                line = f"    {name_}: {annotation}{self.default(f)}"
                value = f["default"]
                if len(line) > 100 and isinstance(value, list):
                    # one entry a line, as ruff format lays it out
                    self.lines += [
                        f"    {name_}: {annotation} = field(",
                        "        default_factory=lambda: [",
                        *(f"            {literal(v)}," for v in value),
                        "        ]",
                        "    )",
                    ]
                else:
                    self.lines.append(line)
                defaults[name_] = value
            if name_ in ("l", "I", "O"):
                self.lines[-1] += "  # noqa: E741 - the paper's name"
            self.lines += docstring(f["doc"], "    ")
        self.defaults[name] = defaults
        self.names.append(name)

    def text(self) -> str:
        self.lines = [
            f"# Generated by {COMMAND} from the core's schema; do not edit.",
            '"""The configuration\'s tables as typed dataclasses, generated from the core\'s',
            "declaration of them (``motionforce._core``'s table, plant and tagged schemas):",
            "keys, types, defaults and docs. motionforce.config adds the behaviour and",
            'exports the public names."""',
            "",
            "from __future__ import annotations",
            "",
            "from dataclasses import dataclass, field",
            "",
            f"from ._config_mixins import {', '.join(sorted(set(MIXINS.values())))}",
            "",
            "JointValues = list[float] | dict[str, float]",
            '"""A URDF plant\'s ``q0`` or ``qdot0``: a list over the moving joints in the order',
            "of ``q``, or a dict of joint name to value naming each moving joint once (the",
            'core resolves the names)."""',
        ]
        for ty, schema in self.tagged.items():
            union, registry, suffix, what = TAGGED[ty]
            classes = {}
            for k in schema["kinds"]:
                cls = "".join(p.title() for p in k["kind"].split("-")) + suffix
                self.write_class(cls, k["table"], kind=k["kind"], base=MIXINS.get(ty))
                classes[k["kind"]] = cls
            self.kind_classes[ty] = classes
            default = schema["default_kind"]
            # the default kind first: a table that names no kind is the union's first member
            members = [classes[default], *(c for k, c in classes.items() if k != default)]
            self.lines += ["", "", *union_line(union, members)]
            self.lines += docstring(
                f"{what}: one class per kind, selected by its ``kind`` key "
                f"({json.dumps(default)} where none is given).",
                "",
            )
            self.write_registry(registry, classes, suffix.lower())
            self.lines.append(f"{suffix.upper()}_DEFAULT_KIND = {literal(default)}")
            self.lines += docstring(f"The kind of a {suffix.lower()} table that names none.", "")
        for name in TABLE_ORDER:
            table = self.tables[name]
            self.write_class(name, table)
        plants = {}
        for schema in self.plants:
            cls = schema["class_name"]
            if schema["kind"] == "python":
                cls += "Table"
            self.write_class(cls, schema["table"], kind=schema["kind"], base=MIXINS.get(cls))
            plants[schema["kind"]] = cls
        self.kind_classes["PlantConfig"] = plants
        self.lines += ["", "", *union_line("PlantConfig", list(plants.values()))]
        self.lines += docstring(
            "Any plant configuration; the ``kind`` key selects the class "
            f"({json.dumps(self.plants[0]['kind'])} where none is given).",
            "",
        )
        self.write_registry("PLANT_CLASSES", plants, "plant")
        self.lines.append(f"PLANT_DEFAULT_KIND = {literal(self.plants[0]['kind'])}")
        self.lines += docstring("The kind of a plant table that names none.", "")
        self.write_class("ConfigTable", self.tables["Config"])
        self.lines.append("")
        return "\n".join(self.lines)

    def write_registry(self, name: str, classes: dict[str, str], what: str) -> None:
        self.lines += ["", f"{name}: dict[str, type] = {{"]
        self.lines += [f"    {literal(kind)}: {cls}," for kind, cls in classes.items()]
        self.lines.append("}")
        self.lines += docstring(f"The {what} classes by ``kind``.", "")


def generate(core: ModuleType | None = None) -> str:
    """The module's text from the core's schemas (``core``: the extension, by
    default the one :func:`load_core` finds)."""
    return Writer(core or load_core()).text()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the module differs")
    args = parser.parse_args(argv)
    text = generate()
    if args.check:
        same = TARGET.exists() and TARGET.read_text(encoding="utf-8") == text
        if not same:
            print(f"{TARGET.relative_to(ROOT)} differs from the core's schema; run {COMMAND}")
        return 0 if same else 1
    TARGET.write_text(text, encoding="utf-8")
    print(f"wrote {TARGET.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
