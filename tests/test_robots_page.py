"""docs/robots.md's table of the ur5-table run is what tools/ur5_table_errors.py
computes: the tool's distance from the circle and from the circle's point scheduled at
time t are two columns, labelled as such, and the first is the smaller."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

from ur5_table_errors import from_circle, window_rows  # noqa: E402

from motionforce import toolpath  # noqa: E402


def test_the_distance_from_the_circle_is_not_the_one_from_the_scheduled_point():
    circle = toolpath.Circle(center=[0.5, 0.1, 0.3], radius=0.05, frequency=0.5)
    normal = np.array([0.0, 0.0, 1.0])
    # on the circle but a quarter turn behind its point at t = 0; then 1 mm above
    # it and 2 mm outside it
    on = np.array([[0.5, 0.15, 0.3]])
    assert from_circle(on, circle, normal) == pytest.approx([0.0], abs=1e-15)
    assert np.linalg.norm(on - circle.positions(np.array([0.0]), normal)) > 0.07
    off = np.array([[0.552, 0.1, 0.301]])
    assert from_circle(off, circle, normal) == pytest.approx([np.hypot(0.002, 0.001)])


def table_row(name: str, window: str) -> list[str]:
    """The cells of docs/robots.md's row of scenario ``name`` and ``window`` ("[1, 2]")."""
    text = (ROOT / "docs" / "robots.md").read_text(encoding="utf-8")
    header = re.search(r"^\| \| window \(s\) \|.*$", text, re.M)
    assert header and "from the path" in header[0] and "from the scheduled point" in header[0]
    current = ""
    for line in text[header.end() :].splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        current = cells[0].split("`")[1] if cells[0] else current
        if current == name and cells[1] == window:
            return cells
    raise AssertionError(f"no row {name} {window}")


def test_the_ur5_table_rows_are_the_runs():
    try:
        (row,) = window_rows("ur5-table", [(1.0, 2.0)], duration=2.0)
    except mf.MissingDependencyError:
        pytest.skip("needs the robots extra")
    cells = table_row("ur5-table", "[1, 2]")
    assert float(cells[3]) == pytest.approx(1e3 * row["from_path"], abs=0.006)
    assert float(cells[4]) == pytest.approx(1e3 * row["from_point"], abs=0.006)
    assert row["from_path"] < row["from_point"]
