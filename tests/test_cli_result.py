"""The command line and saved results."""

from __future__ import annotations

import numpy as np

import motionforce as mf
from motionforce.cli import main


def test_run_writes_signals_and_figure(tmp_path, capsys):
    out, fig = tmp_path / "r.npz", tmp_path / "f.png"
    code = main(
        ["run", "paper-holonomic", "--set", "duration=2.0", "--out", str(out), "--plot", str(fig)]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "max|e|" in text and "max constraint residual" in text
    saved = mf.Result.load(out)
    direct = mf.simulate(mf.scenario("paper-holonomic").replace(duration=2.0))
    for name, arr in direct.arrays().items():
        assert np.array_equal(getattr(saved, name), arr, equal_nan=True), name
    assert fig.stat().st_size > 10_000


def test_run_a_toml_file_and_csv(tmp_path):
    cfg_path = tmp_path / "c.toml"
    mf.scenario("paper-holonomic-robust").replace(duration=0.5).save(cfg_path)
    out = tmp_path / "r.csv"
    assert main(["run", str(cfg_path), "--out", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "q[0]", "q[1]"] and "V" in header
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    r = mf.simulate(mf.Config.load(cfg_path))
    assert table.shape == (len(r), len(header))
    np.testing.assert_array_equal(table[:, 0], r.t)
    np.testing.assert_array_equal(table[:, header.index("tau[1]")], r.tau[:, 1])


def test_scenarios_and_show(capsys):
    assert main(["scenarios"]) == 0
    listing = capsys.readouterr().out
    assert "paper-holonomic " in listing and "paper-holonomic-robust" in listing
    assert main(["show", "paper-holonomic"]) == 0
    shown = capsys.readouterr().out
    assert mf.Config.from_toml(shown) == mf.scenario("paper-holonomic")


def test_bad_input_is_one_line_and_exit_2(capsys):
    assert main(["run", "paper-holonomic", "--set", "dt=-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["motionforce: error: ConfigError: dt: -1: must be finite and > 0"]
    assert main(["run", "no-such-scenario"]) == 2
    assert main(["run", "paper-holonomic", "--set", "nokey=1"]) == 2


def test_diverged_run_still_writes_its_output(tmp_path, capsys):
    out = tmp_path / "r.npz"
    code = main(["run", "paper-holonomic", "--set", "max_state=1.5", "--out", str(out)])
    assert code == 2
    assert "DivergenceError" in capsys.readouterr().err
    assert not out.exists()  # the partial record goes beside it, under a name that says so
    assert len(mf.Result.load(tmp_path / "r.partial.npz")) > 10


def test_version_prints_the_package_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"motionforce {mf.__version__}"
    assert mf.__version__ == mf._core.__version__


def test_a_urdf_robots_figure_draws_without_matplotlib_warnings(tmp_path, capsys, caplog):
    import logging

    import pytest

    from motionforce import robots

    if "ur5" not in robots.available():
        pytest.skip("example-robot-data is not installed")
    fig = tmp_path / "ur5.png"
    caplog.set_level(logging.WARNING)
    # the tool path's equal aspect with the legend's room: no limits it must override
    assert main(["run", "ur5-table", "--set", "duration=0.05", "--plot", str(fig)]) == 0
    assert fig.stat().st_size > 10_000
    assert not [r.getMessage() for r in caplog.records if r.name.startswith("matplotlib")]
    assert "Ignoring" not in capsys.readouterr().err


def test_a_run_that_recorded_its_start_alone_is_summarised_once():
    from motionforce.cli import summary

    result = mf.simulate(mf.scenario("paper-holonomic").replace(duration=0.0001, dt=0.0001))
    one = result.window(0.0, 0.0)
    start = mf.Result.from_arrays({k: v[one] for k, v in result.arrays().items()}, result.config)
    lines = summary(start, 0.0).splitlines()
    assert [line for line in lines if line.startswith("  t in")] == [lines[0]] and lines[
        0
    ].startswith("  t in [0, 0] s: max|e| = ")
