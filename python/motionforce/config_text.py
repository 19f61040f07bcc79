"""A configuration written as commented TOML: every key of its tables with a
one-line meaning and unit above it, read from the core's declaration of the
tables (:data:`~motionforce.config.TABLE_SCHEMAS`,
:data:`~motionforce.config.PLANT_SCHEMAS`), lists on one line. What
``motionforce show`` prints; :meth:`Config.from_toml` reads it back to the same
configuration."""

from __future__ import annotations

import json
import math
import re
from typing import Any

import motionforce._core as _core

from .config import PLANT_SCHEMAS, TABLE_SCHEMAS, Config
from .errors import ConfigError

__all__ = ["commented_toml"]

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")

_SENTENCE_END = re.compile(r"(?<=[.!?])\s+(?=[A-Z`])")


def meaning(doc: str) -> str:
    """A field's doc as one comment line: its first sentence (the meaning, with
    the unit the doc gives in parentheses)."""
    text = " ".join(doc.split())
    return _SENTENCE_END.split(text, maxsplit=1)[0]


def _key(name: str) -> str:
    return name if _BARE_KEY.match(name) else json.dumps(name)


def value_text(value: Any, where: str) -> str:
    """``value`` as one line of TOML: lists and tables inline, floats exactly."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        text = repr(value)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(value, str):
        # JSON's escapes are TOML's basic string's; a control character is escaped
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(value_text(v, f"{where}[{i}]") for i, v in enumerate(value)) + "]"
    if isinstance(value, dict):
        items = (f"{_key(k)} = {value_text(v, f'{where}.{k}')}" for k, v in value.items())
        return "{ " + ", ".join(items) + " }" if value else "{}"
    raise ConfigError.at(where, f"{value!r} cannot be written as TOML")


def _table(name: str, data: dict[str, Any], fields: list[dict[str, Any]]) -> list[str]:
    """The lines of one table: each key of ``data`` that is no table of its own,
    in the declaration's order, under its meaning."""
    docs = {f["name"]: f["doc"] for f in fields}
    lines = [f"[{name}]"] if name else []
    for key, value in data.items():
        if isinstance(value, dict) and key not in _INLINE.get(name, ()):
            continue
        where = f"{name}.{key}" if name else key
        if key in docs:
            lines.append(f"# {meaning(docs[key])}")
        lines.append(f"{_key(key)} = {value_text(value, where)}")
    return lines


# Keys whose values are tables written inline (a URDF plant's surface and base, its
# locked joints), not sections of their own.
_INLINE = {"plant": ("surface", "base", "locked", "q0", "qdot0")}


def commented_toml(cfg: Config) -> str:
    """``cfg`` as commented TOML: the top-level keys, then ``[plant]``,
    ``[controller]`` with ``[controller.delta]`` and ``[controller.sigma]``,
    ``[reference]`` and ``[disturbance]``, each key under a comment with its
    meaning and unit. A tagged table holds the keys of its kind. A Python plant's
    callbacks cannot be written: :class:`ConfigError`."""
    if cfg.python_plant() is not None:
        raise ConfigError.at("plant", "a Python plant is built in Python and cannot be written")
    data = cfg.to_dict()
    _core.check_toml_values(data)
    plant = data["plant"]
    sections = [
        _table("", data, TABLE_SCHEMAS["Config"]["fields"]),
        _table("plant", plant, PLANT_SCHEMAS[plant["kind"]]["table"]["fields"]),
        _table("controller", data["controller"], TABLE_SCHEMAS["Controller"]["fields"]),
    ]
    schedule = TABLE_SCHEMAS["Schedule"]["fields"]
    for name in ("delta", "sigma"):
        sections.append(_table(f"controller.{name}", data["controller"][name], schedule))
    for name, table in (("reference", "Reference"), ("disturbance", "Disturbance")):
        sections.append(_table(name, data[name], TABLE_SCHEMAS[table]["fields"]))
    return "\n\n".join("\n".join(lines) for lines in sections) + "\n"
