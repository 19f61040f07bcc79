"""The built-in scenarios, one TOML file each in ``scenarios/``.

Each file is a complete configuration (every key present), so the Rust
benchmarks read the very same files. The paper's scenarios keep the paper's
numbers; the first comment line of a file is its description.

The command line names a scenario or a file by one rule (:func:`is_scenario_name`):
a name with no path separator and no ``.toml`` suffix is a built-in scenario
(``paper-holonomic``); anything else is a file path (``./mine.toml``,
``runs/base``), so a file in the working directory never stands in for a
scenario.
"""

from __future__ import annotations

import os
from pathlib import Path

from .config import Config, load_toml_file, shown
from .errors import ConfigError

SCENARIO_DIR = Path(__file__).parent / "scenarios"


def _path(name: str) -> Path:
    return SCENARIO_DIR / f"{name}.toml"


def _names() -> list[str]:
    return sorted(path.stem for path in SCENARIO_DIR.glob("*.toml"))


def scenarios() -> dict[str, str]:
    """Scenario names and their one-line descriptions."""
    out = {}
    for name in _names():
        lines = _path(name).read_text(encoding="utf-8").splitlines()
        out[name] = lines[0].lstrip("# ").strip() if lines else ""
    return out


def is_scenario_name(name: str) -> bool:
    """Whether ``name`` names a built-in scenario rather than a file: it has no
    path separator and does not end in ``.toml``."""
    separators = [sep for sep in ("/", os.sep, os.altsep) if sep]
    return not any(sep in name for sep in separators) and not name.endswith(".toml")


def _check_name(name: str) -> None:
    if not isinstance(name, str):
        raise ConfigError.at(
            "scenario",
            f"expected a scenario name (a string), got {shown(name)}; known: {', '.join(_names())}",
        )
    if not is_scenario_name(name) or name not in _names():
        hint = name if name.endswith(".toml") else f"{name}.toml"
        raise ConfigError.at(
            "scenario",
            f"unknown scenario {name!r}; known: {', '.join(_names())}; "
            f"to run a file, give its path, e.g. ./{hint}",
        )


def scenario(name: str) -> Config:
    """The configuration of the built-in scenario ``name``."""
    _check_name(name)
    return Config.load(_path(name))


def scenario_text(name: str) -> str:
    """The TOML text of scenario ``name``, comments included."""
    _check_name(name)
    return _path(name).read_text(encoding="utf-8")


def resolve(name: str) -> tuple[Config, str]:
    """The configuration a command line argument names, and the TOML text behind
    it: the built-in scenario ``name`` if :func:`is_scenario_name`, else the file
    at that path (:class:`motionforce.FileError` if it cannot be read)."""
    if is_scenario_name(name):
        return scenario(name), scenario_text(name)
    return load_toml_file(name)
