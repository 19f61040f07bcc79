"""A URDF plant's relative ``path`` written in a TOML file is read relative to
that file's folder (Config.load, the command line); a configuration with no
file behind it reads it from the working directory."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

import motionforce as mf
from motionforce.cli import main

DATA = Path(__file__).parent / "data"

pytestmark = pytest.mark.filterwarnings("ignore::motionforce.UrdfWarning")

# the file's two moving joints, which only a file that was found can tell
JOINTS = ("shoulder", "elbow")

TEXT = """duration = 0.002
[plant]
kind = "urdf"
tip = "tool"
path = "{path}"
"""


@pytest.fixture
def cell(tmp_path, monkeypatch):
    """A folder ``cell`` holding ``arm.urdf`` and ``arm.toml`` naming it
    relatively; the working directory elsewhere (``tmp_path/elsewhere``)."""
    folder = tmp_path / "cell"
    folder.mkdir()
    shutil.copy(DATA / "two_link.urdf", folder / "arm.urdf")
    (folder / "arm.toml").write_text(TEXT.format(path="arm.urdf"), encoding="utf-8")
    (folder / "sub").mkdir()
    (folder / "sub" / "up.toml").write_text(TEXT.format(path="../arm.urdf"), encoding="utf-8")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    return folder


def test_a_relative_path_in_a_file_is_read_beside_the_file(cell):
    cfg = mf.Config.load(cell / "arm.toml")
    assert Path(cfg.plant.path) == cell / "arm.urdf"
    assert cfg.plant.joint_names == JOINTS
    up = mf.Config.load(cell / "sub" / "up.toml")
    assert os.path.samefile(up.plant.path, cell / "arm.urdf")
    assert up.plant.joint_names == JOINTS
    # a relative name of the file itself, from the working directory
    os.chdir(cell.parent)
    cfg = mf.Config.load(Path("cell") / "arm.toml")
    assert Path(cfg.plant.path) == Path("cell") / "arm.urdf"
    assert cfg.plant.joint_names == JOINTS


def test_the_command_line_reads_it_beside_the_file(cell, capsys):
    # the file is found and read: what is left wrong is the missing q0
    assert main(["run", str(cell / "arm.toml")]) == 2
    err = capsys.readouterr().err
    assert "plant.q0: has 0 entries, the robot has 2 moving joints" in err, err


def test_a_text_without_a_file_reads_it_from_the_working_directory(cell):
    text = (cell / "arm.toml").read_text(encoding="utf-8")
    cfg = mf.Config.from_toml(text, "text")
    assert cfg.plant.path == "arm.urdf"
    with pytest.raises(mf.ConfigError, match=r"plant.path: arm.urdf: file not found"):
        cfg.validate()
    os.chdir(cell)
    assert cfg.plant.joint_names == JOINTS


def test_absolute_paths_and_robot_names_are_kept(cell):
    absolute = cell / "abs.toml"
    absolute.write_text(TEXT.format(path=cell / "arm.urdf"), encoding="utf-8")
    assert mf.Config.load(absolute).plant.path == str(cell / "arm.urdf")
    named = cell / "named.toml"
    named.write_text(TEXT.format(path="robot:ur5"), encoding="utf-8")
    assert mf.Config.load(named).plant.path == "robot:ur5"
