"""Writes a scenario file of python/motionforce/scenarios/ from a configuration whose
reference is a table: its times on one line and each row of values on its own, under a
comment header, read back before it is written; and a payload study of examples/ with the
bounds that cover its payloads. Shared by the tools that make scenarios
(make_ur5_table.py, make_tiago_base.py, make_tiago_wipe.py)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import motionforce as mf
from motionforce._files import atomic_open

OUT = Path(__file__).resolve().parents[1] / "python" / "motionforce" / "scenarios"


def write(name: str, cfg: mf.Config, header: list[str]) -> None:
    text = cfg.replace(reference=dataclasses.replace(cfg.reference, times=[], values=[])).to_toml()
    times = "times = [" + ", ".join(repr(t) for t in cfg.reference.times) + "]"
    rows = ",\n".join(
        "    [" + ", ".join(repr(v) for v in row) + "]" for row in cfg.reference.values
    )
    text = text.replace("times = []", times, 1).replace("values = []", f"values = [\n{rows},\n]", 1)
    body = "".join(f"# {line}\n" if line else "#\n" for line in header) + text
    mf.Config.from_toml(body)  # the file reads back
    with atomic_open(OUT / f"{name}.toml", "w", encoding="utf-8") as f:
        f.write(body)
    print("wrote", OUT / f"{name}.toml")


def payload_bounds(
    cfg: mf.Config,
    payloads: Sequence[float],
    ranges: list[tuple[float, float]],
    velocity: float,
    samples: int,
    safety: float,
) -> list[float]:
    """The bounds c1..c5 that cover every payload (kg) of ``payloads``: the largest of
    motionforce.bounds' estimates at each, to four significant digits."""
    ests = [
        mf.bounds(
            cfg.replace(plant=dataclasses.replace(cfg.plant, payload=m)),
            ranges=ranges,
            velocity=velocity,
            samples=samples,
            safety=safety,
        )
        for m in payloads
    ]
    return [float(f"{max(e.c[i] for e in ests):.4g}") for i in range(5)]


def save_study(path: Path, text: str) -> None:
    """Writes the study file ``text`` at ``path`` once it reads back as a study (from
    a file beside it, so that its base and paths resolve as they will)."""
    trial = path.with_name(f".{path.name}.trial")
    try:
        trial.write_text(text, encoding="utf-8")
        mf.Study.load(trial)
    finally:
        trial.unlink(missing_ok=True)
    with atomic_open(path, "w", encoding="utf-8") as f:
        f.write(text)
    print("wrote", path)
