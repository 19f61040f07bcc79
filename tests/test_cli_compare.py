"""``motionforce compare``: the table printed, its file and figure, and bad input
as one line on stderr with exit status 2."""

from __future__ import annotations

import csv

import pytest

from motionforce.cli import main

SHORT = ["--set", "duration=0.9", "--set", "record_every=30", "--runs", "2", "--duration", "0.3"]


def test_compare_prints_one_table_and_writes_its_file_and_figure(tmp_path, capsys):
    out, fig = tmp_path / "c.csv", tmp_path / "c.png"
    argv = ["compare", "paper-holonomic", "--laws", "pd,robust", *SHORT]
    assert main([*argv, "--out", str(out), "--plot", str(fig), "--workers", "2"]) == 0
    text = capsys.readouterr().out
    lines = text.splitlines()
    assert lines[0].startswith("paper-holonomic: 2 laws compared in ")
    assert "task run" in lines[1] and "study, 2 runs" in lines[1]
    assert [line.split()[0] for line in lines[3:5]] == ["pd", "robust"]
    assert "none stated" in lines[3] and "none stated" not in lines[4]
    assert lines[-2:] == [f"wrote {out}", f"wrote {fig}"]
    rows = list(csv.reader(out.open()))
    assert [r[0] for r in rows[1:]] == ["pd", "robust"]
    assert fig.stat().st_size > 10_000
    # the same seed, the same table, without a pool
    assert main(["compare", "paper-holonomic", "--laws", "pd,robust", *SHORT]) == 0
    again = capsys.readouterr().out.splitlines()
    assert again[1:-4] == lines[1:-6]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["compare", "no-such-scenario"], "unknown scenario 'no-such-scenario'"),
        (["compare", "./missing.toml"], "missing.toml"),
        (["compare", "paper-nonholonomic"], "nonholonomic"),
        (["compare", "knife-edge"], "nonholonomic"),
        (["compare", "paper-holonomic", "--laws", "robust,fuzzy"], "--laws: 'fuzzy': not a law"),
        (["compare", "paper-holonomic", "--laws", ""], "--laws"),
        (["compare", "paper-holonomic", "--laws", "pd,pd"], "--laws: 'pd' is named twice"),
        (["compare", "paper-holonomic", "--runs", "0"], "--runs: 0"),
        (["compare", "paper-holonomic", "--seed", "-1"], "--seed: -1"),
        (["compare", "paper-holonomic", "--workers", "0"], "--workers: 0"),
        (["compare", "paper-holonomic", "--duration", "0"], "--duration"),
        (["compare", "paper-holonomic", "--out", "t.txt"], ".txt"),
        (["compare", "paper-holonomic", "--plot", "f.gif"], ".gif"),
        (["compare", "paper-holonomic", "--set", "dt=-1"], "dt"),
        (["compare", "paper-holonomic", "--runs", "x"], "--runs"),
        (["compare", "paper-holonomic", "--periods", "1e-3,x"], "--periods: 'x' is not a number"),
        (["compare", "paper-holonomic", "--periods", "0"], "--periods"),
        (["compare", "paper-holonomic", "--payload", "-1"], "--payload: -1.0"),
        (["compare", "paper-holonomic", "--disturbance", "nan"], "--disturbance: nan"),
        (["compare", "paper-holonomic", "--offset", "inf"], "--offset: inf"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1, captured.err
    assert captured.err.startswith(("motionforce: error: ", "motionforce compare: error: "))
    assert message in captured.err
    assert list(tmp_path.iterdir()) == []  # nothing written
