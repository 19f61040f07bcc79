"""Robot descriptions shipped by the ``example-robot-data`` package (PyPI), the
optional ``robots`` extra: ``pip install 'motionforce[robots]'``. Nothing is
downloaded at run time.

>>> from motionforce import robots
>>> robots.path("ur5")  # doctest: +SKIP
PosixPath('.../example-robot-data/robots/ur_description/urdf/ur5_robot.urdf')
"""

from __future__ import annotations

import functools
from importlib import metadata
from pathlib import Path

from .errors import FileError

__all__ = ["ROBOTS", "available", "path"]

DISTRIBUTION = "example-robot-data"
"""The PyPI distribution that ships the files."""

ROBOTS: dict[str, str] = {
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "kinova": "kinova_description/robots/kinova.urdf",
    "so100": "so_arm_description/urdf/so100.urdf",
    "talos-left-arm": "talos_data/robots/talos_left_arm.urdf",
    "double-pendulum": "double_pendulum_description/urdf/double_pendulum.urdf",
}
"""Short names of fixed-base arms, and their files under the package's
``robots/`` folder. :func:`path` also takes any other file there by its path."""


@functools.cache
def _robots_folder() -> Path:
    try:
        files = metadata.files(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        files = None
    if not files:
        raise FileError.at(
            DISTRIBUTION,
            "not installed: the robot files come with the robots extra "
            "(pip install 'motionforce[robots]')",
        )
    for f in files:
        parts = f.parts
        if "robots" in parts and str(f).endswith(".urdf"):
            located = Path(str(f.locate()))
            index = len(parts) - 1 - parts[::-1].index("robots")
            return located.parents[len(parts) - 2 - index]
    raise FileError.at(DISTRIBUTION, "installed, but it holds no robots/ folder of URDF files")


def path(name: str) -> Path:
    """The URDF file of robot ``name``: a short name of :data:`ROBOTS`
    (``"ur5"``, ``"panda"``) or a path under the package's ``robots/`` folder
    (``"ur_description/urdf/ur5_gripper.urdf"``). Raises :class:`FileError` naming
    the extra to install when the package is missing, or the names known when the
    robot is not there."""
    if not isinstance(name, str) or not name:
        raise FileError.at(repr(name), "a robot is named by a non-empty string")
    folder = _robots_folder()
    relative = ROBOTS.get(name, name)
    candidate = (folder / relative).resolve()
    if folder.resolve() not in candidate.parents or not candidate.is_file():
        known = ", ".join(sorted(ROBOTS))
        raise FileError.at(
            name, f"no such robot in {DISTRIBUTION} (short names: {known}; or a path under robots/)"
        )
    return candidate


def available() -> list[str]:
    """The short names of :data:`ROBOTS` whose files are installed."""
    try:
        folder = _robots_folder()
    except FileError:
        return []
    return sorted(n for n, rel in ROBOTS.items() if (folder / rel).is_file())
