"""Robot descriptions shipped by the ``example-robot-data`` package (PyPI), the
optional ``robots`` extra: ``pip install 'motionforce[robots]'``. Nothing is
downloaded at run time.

>>> from motionforce import robots
>>> robots.path("ur5")  # doctest: +SKIP
PosixPath('.../example-robot-data/robots/ur_description/urdf/ur5_robot.urdf')
"""

from __future__ import annotations

import functools
import os
from importlib import metadata
from pathlib import Path

import motionforce._core as _core

from .errors import FileError

__all__ = ["ENV", "ROBOTS", "available", "folder", "path"]

DISTRIBUTION = "example-robot-data"
"""The PyPI distribution that ships the files."""

ENV: str = _core.ROBOTS_ENV
"""The environment variable naming the robots' folder (``MOTIONFORCE_ROBOTS``):
where it is set, ``robot:NAME`` is read there, by Python and by the C interface."""

ROBOTS: dict[str, str] = dict(_core.ROBOTS)
"""Short names of fixed-base arms, and their files under the package's
``robots/`` folder (the core's table). :func:`path` also takes any other file
there by its path."""


@functools.cache
def _distribution_folder() -> Path | None:
    """The ``robots/`` folder of the installed example-robot-data distribution."""
    try:
        files = metadata.files(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        files = None
    for f in files or ():
        parts = f.parts
        if "robots" in parts and str(f).endswith(".urdf"):
            located = Path(str(f.locate()))
            index = len(parts) - 1 - parts[::-1].index("robots")
            return located.parents[len(parts) - 2 - index]
    return None


def _host_folders() -> list[str]:
    found = _distribution_folder()
    return [] if found is None else [str(found)]


def folder() -> Path:
    """The robots' folder ``robot:NAME`` is read in: ``$MOTIONFORCE_ROBOTS`` where
    it is set; else the installed example-robot-data's, then
    ``<prefix>/share/example-robot-data/robots`` for the prefixes of
    ``CMAKE_PREFIX_PATH``, ``CONDA_PREFIX``, ``/opt/openrobots``, ``/usr/local`` and
    ``/usr`` (the C interface searches the same, without the Python
    distribution: set ``MOTIONFORCE_ROBOTS`` to this folder for it). Raises
    :class:`FileError` naming the extra to install when there is none."""
    found = _core.robots_folder(_host_folders())
    if found is None:
        if os.environ.get(ENV):
            raise FileError.at(ENV, f"{os.environ[ENV]!r} is not a folder")
        raise FileError.at(
            DISTRIBUTION,
            "not installed: the robot files come with the robots extra "
            f"(pip install 'motionforce[robots]'), or set {ENV} to its robots/ folder",
        )
    return Path(found)


def path(name: str) -> Path:
    """The URDF file of robot ``name``: a short name of :data:`ROBOTS`
    (``"ur5"``, ``"panda"``) or a path under the :func:`folder` of robots
    (``"ur_description/urdf/ur5_gripper.urdf"``), what ``robot:NAME`` names in a
    configuration. Raises :class:`FileError` naming the extra to install when the
    package is missing, or the names known when the robot is not there."""
    if not isinstance(name, str) or not name:
        raise FileError.at(repr(name), "a robot is named by a non-empty string")
    folder()
    return Path(_core.robot_path(name, _host_folders()))


def available() -> list[str]:
    """The short names of :data:`ROBOTS` whose files are installed."""
    try:
        found = folder()
    except FileError:
        return []
    return sorted(n for n, rel in ROBOTS.items() if (found / rel).is_file())
