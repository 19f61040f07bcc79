"""Robot files from the example-robot-data package: found by short name, never
downloaded, and a clear error naming the extra when the package is missing."""

from __future__ import annotations

from importlib import metadata

import pytest

import motionforce as mf
from motionforce import robots


@pytest.fixture
def fresh_lookup(monkeypatch):
    """The installed package's robots looked up afresh, the environment's folder
    (``MOTIONFORCE_ROBOTS``, which wins over the package) left out."""
    monkeypatch.delenv(robots.ENV, raising=False)
    robots._distribution_folder.cache_clear()
    yield
    robots._distribution_folder.cache_clear()


def test_a_missing_package_names_the_extra(fresh_lookup, monkeypatch):
    def missing(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(robots.metadata, "files", missing)
    with pytest.raises(mf.FileError, match=r"pip install 'motionforce\[robots\]'"):
        robots.path("ur5")
    assert robots.available() == []


def test_short_names_and_paths(fresh_lookup):
    if not robots.available():
        pytest.skip("example-robot-data is not installed")
    ur5 = robots.path("ur5")
    assert ur5.name == "ur5_robot.urdf" and ur5.is_file()
    assert robots.path("ur_description/urdf/ur5_robot.urdf") == ur5
    with pytest.raises(mf.FileError, match=r"no such robot.*short names: .*ur5"):
        robots.path("ur6")
    # a path may not leave the package's robots/ folder
    with pytest.raises(mf.FileError, match="no such robot"):
        robots.path("../../../../../../etc/passwd")
    with pytest.raises(mf.FileError, match="non-empty string"):
        robots.path("")
