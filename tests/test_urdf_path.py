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


def test_a_saved_file_names_the_same_urdf(cell, tmp_path):
    """What is read beside one file and saved into another folder (or the same)
    is read there as the same URDF: save writes the path relative to the folder
    of the file it writes."""
    cfg = mf.Config.load(cell / "arm.toml")
    for target in (cell / "copy.toml", cell / "sub" / "deeper.toml", tmp_path / "away.toml"):
        cfg.save(target)
        again = mf.Config.load(target)
        assert os.path.samefile(again.plant.path, cell / "arm.urdf"), target
        assert again.plant.joint_names == JOINTS
    # loaded by a relative name, the path is relative to the working directory,
    # and written relative to the saved file's folder
    os.chdir(cell.parent)
    cfg = mf.Config.load(Path("cell") / "arm.toml")
    assert cfg.plant.path == os.path.join("cell", "arm.urdf")
    cfg.save(cell / "copy.toml")
    cfg.save(Path("cell") / "sub" / "deeper.toml")
    assert 'path = "arm.urdf"' in (cell / "copy.toml").read_text(encoding="utf-8")
    assert 'path = "../arm.urdf"' in (cell / "sub" / "deeper.toml").read_text(encoding="utf-8")
    # a configuration with no file behind it holds the path from the working directory
    os.chdir(cell)
    mf.Config.from_toml(TEXT.format(path="arm.urdf")).save(cell / "sub" / "made.toml")
    assert mf.Config.load(cell / "sub" / "made.toml").plant.joint_names == JOINTS


def test_show_prints_a_path_that_holds_wherever_its_text_is_saved(cell, tmp_path, capsys):
    """`motionforce show FILE > copy` gives a file that runs, beside the first
    file or elsewhere: a relative path is printed absolute."""
    os.chdir(cell)
    assert main(["show", str(Path("sub") / "up.toml")]) == 0
    text = capsys.readouterr().out
    assert f'path = "{cell / "arm.urdf"}"' in text
    for copy in (cell / "sub" / "full.toml", tmp_path / "full.toml"):
        copy.write_text(text, encoding="utf-8")
        # the file is found and read: what is left wrong is the missing q0
        assert main(["run", str(copy)]) == 2
        err = capsys.readouterr().err
        assert "plant.q0: has 0 entries, the robot has 2 moving joints" in err, err


def test_a_value_checked_at_build_names_its_line_in_the_file(cell):
    """An error found when the run is built (not when the text is read) names the
    line of its key for a configuration loaded from a file, as long as the key
    still holds the file's value."""
    text = "duration = 0.002\n\n[controller]\nrho = [-5.0]\n"
    (cell / "bad.toml").write_text(text, encoding="utf-8")
    cfg = mf.Config.load(cell / "bad.toml")
    for check in (cfg.validate, lambda: mf.simulate(cfg), lambda: mf.Simulator(cfg)):
        with pytest.raises(mf.ConfigError, match=r"controller\.rho.*bad\.toml, line 4\)$") as err:
            check()
        assert err.value.line == 4
    # a key changed since the file was read is not the file's
    changed = cfg.with_value("controller.rho", [-4.0])
    with pytest.raises(mf.ConfigError) as err:
        changed.validate()
    assert err.value.line is None and "line" not in str(err.value)
    # a key the change left alone still is
    other = cfg.replace(duration=0.004)
    with pytest.raises(mf.ConfigError, match=r"line 4\)$"):
        other.validate()
