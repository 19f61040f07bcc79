"""The built-in scenarios, one TOML file each in ``scenarios/``.

Each file is a complete configuration (every key present), so the Rust
benchmarks read the very same files. The paper's scenarios keep the paper's
numbers; the first comment line of a file is its description.
"""

from __future__ import annotations

from pathlib import Path

from .config import Config
from .errors import ConfigError

SCENARIO_DIR = Path(__file__).parent / "scenarios"


def _path(name: str) -> Path:
    return SCENARIO_DIR / f"{name}.toml"


def scenarios() -> dict[str, str]:
    """Scenario names and their one-line descriptions."""
    out = {}
    for path in sorted(SCENARIO_DIR.glob("*.toml")):
        first = path.read_text().splitlines()[0] if path.stat().st_size else ""
        out[path.stem] = first.lstrip("# ").strip()
    return out


def scenario(name: str) -> Config:
    """The configuration of the built-in scenario ``name``."""
    path = _path(name)
    if not path.is_file():
        known = ", ".join(scenarios())
        raise ConfigError.at("scenario", f"unknown scenario {name!r}; known: {known}")
    return Config.load(path)


def scenario_text(name: str) -> str:
    """The TOML text of scenario ``name``, comments included."""
    scenario(name)
    return _path(name).read_text()
