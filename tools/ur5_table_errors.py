"""Prints docs/robots.md's table of the ur5-table scenarios: per window of each run,
the largest joint error, the two path errors and the largest force error.

The tool's path errors are measured from the recorded q through the tip's position
p(q) (tool0 on the UR5):

- from the path: the distance of p from the circle (the closest point of the whole
  curve), what a user sees traced on the table;
- from the scheduled point: the distance of p from the circle's point scheduled at
  time t, which adds the lag along the circle to the distance from it.

Run from the repository's root with the robots extra installed:

    python tools/ur5_table_errors.py
"""

from __future__ import annotations

import re

import numpy as np
from make_ur5_table import circle

import motionforce as mf
from motionforce import _core, robots, toolpath

WINDOWS = {
    "ur5-table": [(0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, 6.0)],
    "ur5-table-adaptive": [(0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, 6.0), (6.0, 10.0)],
}
"""The windows (s) of each scenario's rows."""

LAW = {"ur5-table": "(7)", "ur5-table-adaptive": "(15)-(16)"}


def from_circle(p: np.ndarray, path: toolpath.Circle, normal: np.ndarray) -> np.ndarray:
    """The distance (m) of each row of ``p`` from the circle ``path`` in the plane
    through its centre with unit normal ``normal``."""
    d = p - np.asarray(path.center)
    height = d @ normal
    across = np.linalg.norm(d - height[:, None] * normal, axis=1) - path.radius
    return np.hypot(across, height)


def short(x: float) -> str:
    """``x`` with three digits as the docs write it: 1.47e-3."""
    return re.sub(r"e([+-])0*(\d)", lambda m: f"e{m[1].replace('+', '')}{m[2]}", f"{x:.2e}")


def window_rows(
    name: str, windows: list[tuple[float, float]], duration: float | None = None
) -> list[dict[str, float]]:
    """Per window (s) of a run of scenario ``name`` (to ``duration``, default its
    own): ``e`` the largest joint error (rad), ``from_path`` and ``from_point`` the
    largest distances (m) of tool0 from the circle and from its scheduled point,
    ``e_lam`` the largest force error (N) and ``t_e_lam`` the time of the run's
    largest."""
    model = _core.RigidBodyModel(str(robots.path("ur5")), "tool0")
    path = circle()
    cfg = mf.scenario(name)
    if duration is not None:
        cfg = cfg.replace(duration=duration)
    normal = np.asarray(cfg.plant.surface["normal"], dtype=float)
    normal /= np.linalg.norm(normal)
    r = mf.simulate(cfg)
    p = np.array([model.tip_position(q) for q in r.q])
    off_path = from_circle(p, path, normal)
    off_point = np.linalg.norm(p - toolpath.tool_positions(cfg, path, r.t), axis=1)
    out = []
    for t0, t1 in windows:
        rows = r.window(t0, t1)
        out.append(
            {
                "e": r.max_abs("e", t0, t1),
                "from_path": float(off_path[rows].max()),
                "from_point": float(off_point[rows].max()),
                "e_lam": r.max_abs("e_lam", t0, t1),
                "t_e_lam": float(r.t[np.argmax(np.abs(r.e_lam[:, 0]))]),
            }
        )
    return out


def main() -> None:
    print(
        "| | window (s) | max \\|e\\| (rad) | path error from the path (mm) "
        "| from the scheduled point (mm) | max \\|e_lambda\\| (N) |"
    )
    print("|---|---|---|---|---|---|")
    for name, windows in WINDOWS.items():
        for i, ((t0, t1), row) in enumerate(zip(windows, window_rows(name, windows), strict=True)):
            e_lam = f"{row['e_lam']:.3g}"
            if i == 0:  # the start's force error, before the force loop acts
                e_lam += f" (at t = {row['t_e_lam']:g})"
            label = f"`{name}` {LAW[name]}" if i == 0 else ""
            print(
                f"| {label} | [{t0:g}, {t1:g}] | {short(row['e'])} "
                f"| {1e3 * row['from_path']:.2f} | {1e3 * row['from_point']:.2f} | {e_lam} |"
            )


if __name__ == "__main__":
    main()
