"""Prints the installed size of motionforce's dependencies and of each extra: the
files of every distribution a requirement pulls in, transitively, as installed in the
running environment (importlib.metadata's record of each, with its extras and markers
evaluated there). An extra's line is what it adds to the base install; a distribution
two extras share counts in each. Needs the extras installed; one that is not is
named. Run from the repository's root:

    python tools/extra_sizes.py
"""

from __future__ import annotations

import importlib.metadata as md
import re
import sys
from pathlib import Path

from packaging.requirements import Requirement

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def closure(requirements: list[str], missing: set[str]) -> set[str]:
    """The distributions (canonical names) the requirements pull in, transitively;
    the ones not installed go to ``missing``."""
    seen: set[str] = set()
    todo = [(Requirement(r), "") for r in requirements]
    while todo:
        req, extra = todo.pop()
        if req.marker is not None and not req.marker.evaluate({"extra": extra}):
            continue
        name = canonical(req.name)
        try:
            dist = md.distribution(name)
        except md.PackageNotFoundError:
            missing.add(name)
            continue
        new = name not in seen
        seen.add(name)
        for wanted in [""] * new + sorted(req.extras):
            for text in dist.requires or []:
                todo.append((Requirement(text), wanted))
    return seen


def size(name: str) -> int:
    """The bytes of a distribution's installed files (its RECORD)."""
    dist = md.distribution(name)
    total = 0
    for f in dist.files or []:
        path = Path(str(dist.locate_file(f)))
        if path.is_file():
            total += path.stat().st_size
    return total


def main() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    missing: set[str] = set()
    base = closure(project["dependencies"], missing)
    print("| install | size (MB) | distributions | the largest (MB) |")
    print("|---|---|---|---|")
    rows = [("`pip install .`: the dependencies", base, missing)]
    for extra, requirements in project["optional-dependencies"].items():
        missing_here: set[str] = set()
        rows.append((f"`[{extra}]` adds", closure(requirements, missing_here) - base, missing_here))
    for label, names, absent in rows:
        sizes = sorted(((size(n), n) for n in names), reverse=True)
        top = ", ".join(f"{n} {s / 1e6:.0f}" for s, n in sizes[:4])
        if absent:
            top += f"; not counted, not installed: {', '.join(sorted(absent))}"
        print(f"| {label} | {sum(s for s, _ in sizes) / 1e6:.0f} | {len(names)} | {top} |")


if __name__ == "__main__":
    main()
