"""Files, pipes and the command line never lose a result: round trips of saved
results, atomic saves under SIGKILL, a diverging run's partial record, a closed
stdout, output paths checked before the run."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf
from motionforce import cli
from motionforce.cli import main

ROOT = Path(__file__).resolve().parents[1]


def short(name="paper-holonomic", **changes):
    return mf.scenario(name).replace(duration=0.2, **changes)


def assert_same(a: mf.Result, b: mf.Result) -> None:
    assert a.signals == b.signals
    for name in a.signals:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.dtype == y.dtype == np.float64, name
        assert np.array_equal(x, y, equal_nan=True), name


@pytest.mark.parametrize("suffix", [".npz", ".csv", ".toml", ".png"])
def test_a_name_of_255_bytes_is_written(tmp_path, suffix):
    # the temporary file beside it has a shorter name, so the longest name works
    path = tmp_path / ("a" * (255 - len(suffix)) + suffix)
    result = mf.simulate(short())
    if suffix == ".toml":
        short().save(path)
        assert mf.Config.load(path) == short()
    elif suffix == ".png":
        pytest.importorskip("matplotlib")
        from motionforce.plotting import save_figure

        save_figure(mf.plotting.plot(result), path)
    else:
        result.save(path)
        assert_same(mf.Result.load(path), result)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_a_name_of_255_multibyte_characters_keeps_its_temporary_name_short(tmp_path):
    # 63 four-byte characters: 252 bytes + ".npz" is 256, one too many
    with pytest.raises(mf.FileError, match="the file name is 256 bytes long; at most 255 here"):
        mf.Result.from_arrays({"t": np.zeros(2)}).save(tmp_path / ("\U0001f600" * 63 + ".npz"))
    path = tmp_path / ("\U0001f600" * 62 + "ab.npz")
    mf.Result.from_arrays({"t": np.zeros(2)}).save(path)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_a_bytes_path_is_a_path(tmp_path):
    result = mf.simulate(short())
    path = os.fsencode(tmp_path / "r.npz")
    result.save(path)
    assert_same(mf.Result.load(path), result)
    short().save(os.fsencode(tmp_path / "c.toml"))
    assert mf.Config.load(os.fsencode(tmp_path / "c.toml")) == short()
    with pytest.raises(mf.FileError, match=r"^.*missing.toml: file not found$"):
        mf.Config.load(os.fsencode(tmp_path / "missing.toml"))


@pytest.mark.parametrize("method", ["stored", "deflate", "bzip2", "lzma"])
def test_npz_members_of_every_method_zipfile_reads_are_loaded(tmp_path, method):
    import io
    import zipfile

    result = mf.simulate(short())
    compression = {
        "stored": zipfile.ZIP_STORED,
        "deflate": zipfile.ZIP_DEFLATED,
        "bzip2": zipfile.ZIP_BZIP2,
        "lzma": zipfile.ZIP_LZMA,
    }[method]
    path = tmp_path / "r.npz"
    with zipfile.ZipFile(path, "w", compression=compression) as archive:
        for name, values in result.arrays().items():
            buffer = io.BytesIO()
            np.save(buffer, values)
            archive.writestr(f"{name}.npy", buffer.getvalue())
    assert_same(mf.Result.load(path), result)


def test_a_csv_with_a_byte_order_mark_is_read(tmp_path):
    # spreadsheet programs write "CSV UTF-8" with one
    path = tmp_path / "bom.csv"
    path.write_text("t,lam[0]\r\n0,1\r\n0.5,2\r\n", encoding="utf-8-sig")
    result = mf.Result.load(path)
    assert result.t.tolist() == [0.0, 0.5] and result.lam.tolist() == [[1.0], [2.0]]


SIGNAL_SETS = [None, ["q", "tau", "lam"], ["lam"], ["V", "c_hat", "e_lam"]]


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
@pytest.mark.parametrize("signals", SIGNAL_SETS, ids=lambda s: "all" if s is None else "-".join(s))
@pytest.mark.parametrize("name", ["paper-holonomic", "paper-nonholonomic"])
def test_save_and_load_round_trip(tmp_path, suffix, signals, name):
    cfg = short(name) if signals is None else short(name, signals=signals)
    r = mf.simulate(cfg)
    path = r.save(tmp_path / f"run{suffix}")
    assert path == tmp_path / f"run{suffix}"
    back = mf.Result.load(path)
    assert_same(r, back)
    assert back.t.shape == (len(r),)
    for name in {"lam", "e_lam"} & set(back.signals):  # (k, 1) stays 2-d
        assert getattr(back, name).shape == (len(r), 1)


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_round_trip_of_no_rows_and_non_finite_values(tmp_path, suffix):
    empty = mf.Result.from_arrays({"t": np.zeros(0), "lam": np.zeros((0, 1)), "V": np.zeros(0)})
    assert_same(empty, mf.Result.load(empty.save(tmp_path / f"e{suffix}")))
    odd = mf.Result.from_arrays(
        {"t": np.array([0.0, 1.0]), "q": np.array([[np.nan, np.inf], [-np.inf, 5e-324]])}
    )
    assert_same(odd, mf.Result.load(odd.save(tmp_path / f"o{suffix}")))


@pytest.mark.parametrize("name", ["run", "run.txt", "run.npy"])
def test_save_refuses_other_extensions_and_writes_nothing(tmp_path, name):
    r = mf.simulate(short())
    with pytest.raises(mf.FileError, match="must end in .npz, .csv"):
        r.save(tmp_path / name)
    assert list(tmp_path.iterdir()) == []


def _write(path: Path, data: bytes | str) -> Path:
    if isinstance(data, str):
        path.write_text(data)
    else:
        path.write_bytes(data)
    return path


def _npz(path: Path, **arrays) -> Path:
    np.savez(path, **arrays)
    return path


BAD_FILES = [
    ("missing.npz", None, "file not found"),
    ("notzip.npz", b"hello", "not an .npz archive"),
    ("object.npz", {"t": np.array([1, "a", None], dtype=object)}, "holds object .pickled"),
    ("unknown.npz", {"t": np.zeros(3), "foo": np.zeros(3)}, "not signals: foo"),
    ("rows.npz", {"t": np.zeros(3), "q": np.zeros((4, 2))}, "q: 4 rows, t has 3"),
    ("flat.npz", {"t": np.zeros(3), "lam": np.zeros(3)}, r"lam: shape \[3\], expected 2"),
    ("complex.npz", {"t": np.zeros(3), "q": np.zeros((3, 2), complex)}, "q: dtype complex128"),
    ("no-t.npz", {"q": np.zeros((3, 2))}, "has no time signal t"),
    ("widths.npz", {"t": np.zeros(2), "q": np.zeros((2, 2)), "qdot": np.zeros((2, 3))}, "widths"),
    ("c-hat.npz", {"t": np.zeros(2), "c_hat": np.zeros((2, 4))}, "c_hat: 4 columns, expected 5"),
    ("short-row.csv", "t,q[0],q[1]\n0,1,2\n1,2\n", "line 3: 2 columns, the header has 3"),
    ("gap.csv", "t,q[1]\n0,1\n", r"header column 2: 'q\[1\]', expected q\[0\]"),
    ("mixed.csv", "t,lam,lam[0]\n0,1,2\n", "header: lam appears both"),
    ("unknown.csv", "t,x\n0,1\n", "not signals: x"),
    ("text.csv", "t,q[0]\n0,abc\n", "line 2, column 2: 'abc' is not a number"),
    ("empty.csv", "", "empty"),
    ("latin1.csv", b"t\n\xff\n", "not UTF-8"),
    ("run.txt", "t\n0\n", r"\.txt: can read \.npz, \.csv"),
]


@pytest.mark.parametrize("name, content, message", BAD_FILES, ids=[c[0] for c in BAD_FILES])
def test_load_checks_what_it_reads(tmp_path, name, content, message):
    path = tmp_path / name
    if isinstance(content, dict):
        _npz(path, **content)
    elif content is not None:
        _write(path, content)
    with pytest.raises(mf.FileError, match=message) as info:
        mf.Result.load(path)
    assert str(info.value).startswith(str(path)) and info.value.path == str(path)
    assert "\n" not in str(info.value)


def test_load_refuses_truncated_and_corrupt_archives(tmp_path):
    whole = mf.simulate(short()).save(tmp_path / "whole.npz").read_bytes()
    for cut in (100, len(whole) // 2, len(whole) - 10):
        path = _write(tmp_path / f"cut{cut}.npz", whole[:cut])
        with pytest.raises(mf.FileError, match="truncated or corrupt"):
            mf.Result.load(path)
    import zipfile

    with zipfile.ZipFile(tmp_path / "bad.npz", "w") as z:
        z.writestr("t.npy", b"\x93NUMPY garbage")
    with pytest.raises(mf.FileError, match="truncated or corrupt"):
        mf.Result.load(tmp_path / "bad.npz")


# -- atomic saves: a killed save leaves the old file whole ----------------------

KILL_BEFORE_RENAME = """
import os, signal, sys
import motionforce as mf

def die(*args, **kwargs):
    os.kill(os.getpid(), signal.SIGKILL)

os.replace = die
what, path = sys.argv[1], sys.argv[2]
r = mf.simulate(mf.scenario("paper-holonomic").replace(duration=1.0))
if what == "result":
    r.save(path)
elif what == "config":
    mf.scenario("paper-nonholonomic").save(path)
else:
    from motionforce.plotting import plot
    plot(r, path)
"""


@pytest.mark.parametrize(
    "what, name",
    [("result", "r.npz"), ("result", "r.csv"), ("config", "c.toml"), ("figure", "f.png")],
)
def test_a_save_killed_before_its_rename_leaves_the_old_file(tmp_path, what, name):
    path = tmp_path / name
    old = mf.simulate(short())
    if what == "result":
        old.save(path)
    elif what == "config":
        mf.scenario("paper-holonomic").save(path)
    else:
        path.write_bytes(b"the old figure")
    before = path.read_bytes()
    proc = subprocess.run(
        [sys.executable, "-c", KILL_BEFORE_RENAME, what, str(path)], capture_output=True
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()
    # the new file was complete beside it, and never replaced the old one
    parts = [p for p in tmp_path.iterdir() if p.name.startswith(f".{name}.")]
    assert len(parts) == 1 and parts[0].stat().st_size > 0
    assert path.read_bytes() == before
    if what == "result":
        assert_same(old, mf.Result.load(path))
    elif what == "config":
        assert mf.Config.load(path) == mf.scenario("paper-holonomic")


def test_an_interrupted_save_removes_its_temporary_file(tmp_path, monkeypatch):
    path = tmp_path / "r.npz"
    r = mf.simulate(short())
    r.save(path)
    before = path.read_bytes()

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez", interrupt)
    with pytest.raises(KeyboardInterrupt):
        r.save(path)
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["r.npz"]


# -- the command line ----------------------------------------------------------


def test_run_out_with_a_subset_of_signals(tmp_path, capsys):
    out, fig = tmp_path / "sig.npz", tmp_path / "sig.png"
    code = main(
        ["run", "paper-holonomic", "--set", "duration=1", "--set", 'signals=["q","tau","lam"]']
        + ["--out", str(out), "--plot", str(fig)]
    )
    text = capsys.readouterr()
    assert code == 0, text.err
    assert "max|tau|" in text.out and "max|e|" not in text.out
    assert text.out.splitlines()[-2:] == [f"wrote {out}", f"wrote {fig}"]
    saved = mf.Result.load(out)
    assert saved.signals == ("t", "q", "tau", "lam") and len(saved) == 1001
    assert fig.stat().st_size > 10_000


def test_a_diverging_run_keeps_its_partial_beside_the_asked_file(tmp_path, capsys):
    out, fig = tmp_path / "run.npz", tmp_path / "run.png"
    out.write_bytes(b"the previous run")
    code = main(
        ["run", "paper-holonomic", "--set", "max_state=1.5", "--set", "duration=10"]
        + ["--out", str(out), "--plot", str(fig)]
    )
    text = capsys.readouterr()
    assert code == 2
    assert out.read_bytes() == b"the previous run" and not fig.exists()
    partial = mf.Result.load(tmp_path / "run.partial.npz")
    assert 10 < len(partial) and partial.t[-1] < 10.0
    assert (tmp_path / "run.partial.png").stat().st_size > 10_000
    first = text.out.splitlines()[0]
    assert "failed at t = " in first and "10 s simulated" not in text.out
    assert f"wrote {tmp_path / 'run.partial.npz'}" in text.out
    err = text.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("motionforce: error: DivergenceError: ")


def test_a_partial_that_cannot_be_saved_does_not_hide_the_runs_error(tmp_path, capsys):
    out, fig = tmp_path / "run.npz", tmp_path / "run.png"
    (tmp_path / "run.partial.npz").mkdir()  # the record cannot go there
    code = main(
        ["run", "paper-holonomic", "--set", "max_state=1.5", "--set", "duration=10"]
        + ["--out", str(out), "--plot", str(fig)]
    )
    text = capsys.readouterr()
    assert code == 2
    assert (tmp_path / "run.partial.png").stat().st_size > 10_000  # the figure still is
    assert f"wrote {tmp_path / 'run.partial.png'}" in text.out
    assert "failed at t = " in text.out.splitlines()[0]
    err = text.err.strip().splitlines()
    assert len(err) == 1, err
    assert re.match(
        r"motionforce: error: DivergenceError: run diverged at t = .*; the record up to the "
        r"failure was not saved: FileError: .*run.partial.npz: is a directory$",
        err[0],
    )


@pytest.fixture
def on_a_terminal(monkeypatch):
    """stderr counts as a terminal, so that progress bars are drawn (into capsys)."""
    from motionforce import _progress

    monkeypatch.setattr(_progress, "_stderr_is_a_terminal", lambda: True)


@pytest.mark.parametrize(
    "raised, code, line",
    [
        (KeyboardInterrupt(), 130, "motionforce: interrupted"),
        (mf.ConfigError("x: broken"), 2, "motionforce: error: ConfigError: x: broken"),
    ],
)
def test_an_interrupted_study_ends_its_progress_bar_first(
    tmp_path, monkeypatch, capsys, on_a_terminal, raised, code, line
):
    import importlib

    study_module = importlib.import_module("motionforce.study")
    spec = tmp_path / "s.toml"
    spec.write_text(
        'base = "paper-holonomic"\nruns = 4\nbatch = 1\n'
        "[overrides]\nduration = 0.05\nrecord_every = 50\n"
    )
    real, calls = study_module.run_batch, []

    def interrupted(*args):
        calls.append(1)
        if len(calls) == 3:
            raise raised
        return real(*args)

    monkeypatch.setattr(study_module, "run_batch", interrupted)
    assert main(["study", str(spec)]) == code
    err = capsys.readouterr().err
    # the bar stopped at 2 of 4 runs, its line ended before the error's
    assert re.search(r"study: +50%.*\| 2/4 \[[^\n]*\n" + re.escape(line) + "\n$", err), repr(err)


def test_an_interrupted_realtime_run_ends_its_progress_bar_first(
    monkeypatch, capsys, on_a_terminal
):
    from motionforce import realtime as realtime_module

    def interrupted(step, rate, steps, clock=None, progress=None, **kw):
        step()
        progress(1, steps, 0)
        raise KeyboardInterrupt

    monkeypatch.setattr(realtime_module, "pace", interrupted)
    assert main(["realtime", "paper-holonomic", "--duration", "0.01"]) == 130
    err = capsys.readouterr().err
    assert re.search(r"realtime: .*\| 1/10 \[.*misses 0\]\nmotionforce: interrupted\n$", err), repr(
        err
    )


def test_no_progress_bar_when_stderr_is_no_terminal(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(
        'base = "paper-holonomic"\nruns = 2\nbatch = 1\n'
        "[overrides]\nduration = 0.05\nrecord_every = 50\n"
    )
    assert main(["study", str(spec)]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize(
    "flag, name, message",
    [
        ("--out", "nodir/r.npz", "the folder .* does not exist"),
        ("--out", "r.xlsx", r"\.xlsx: the file name must end in \.npz, \.csv"),
        ("--out", "adir.npz", "is a directory"),
        ("--plot", "plotnoext", r"no extension: the file name must end in \.png, \.pdf, \.svg"),
        ("--plot", "x.foo", r"\.foo: the file name must end in"),
    ],
)
def test_output_paths_are_checked_before_the_run(
    tmp_path, monkeypatch, capsys, flag, name, message
):
    (tmp_path / "adir.npz").mkdir()
    monkeypatch.chdir(tmp_path)
    ran = []
    monkeypatch.setattr(cli, "simulate", lambda cfg: ran.append(cfg))
    assert main(["run", "paper-holonomic", flag, name]) == 2
    assert not ran
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("motionforce: error: FileError: "), err
    assert re.search(message, err[0]), err


def test_study_paths_and_workers_are_checked_before_the_study(tmp_path, monkeypatch, capsys):
    study_module = sys.modules["motionforce.study"]
    ran = []
    monkeypatch.setattr(study_module, "study", lambda *a, **k: ran.append(a))
    monkeypatch.setattr(study_module.Study, "load", lambda *a, **k: ran.append(a))
    spec = ROOT / "examples" / "study-robust.toml"
    for argv, message in [
        (
            ["--out", str(tmp_path / "st.xlsx")],
            r"FileError: .*\.xlsx: the file name must end in \.csv",
        ),
        (["--plot", str(tmp_path / "st")], "FileError: .*no extension"),
        (["--workers", "0"], "ConfigError: --workers: 0: must be 1 to 1024"),
        (["--workers", "-1"], "ConfigError: --workers: -1: must be 1 to 1024"),
    ]:
        assert main(["study", str(spec), *argv]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and re.search(message, err[0]), err
    assert not ran


def test_keyboard_interrupt_is_one_line_and_130(monkeypatch, capsys):
    def interrupt(cfg):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "simulate", interrupt)
    try:
        code = main(["run", "paper-holonomic"])
    except KeyboardInterrupt:  # escaping, it would end the whole test session
        pytest.fail("the KeyboardInterrupt escaped main")
    assert code == 130
    assert capsys.readouterr().err == "motionforce: interrupted\n"
    with pytest.raises(KeyboardInterrupt):
        main(["--debug", "run", "paper-holonomic"])


def test_a_file_in_the_working_directory_does_not_replace_a_scenario(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper-holonomic").write_text("duration = 0.1\n")
    assert main(["show", "paper-holonomic"]) == 0
    assert mf.Config.from_toml(capsys.readouterr().out) == mf.scenario("paper-holonomic")
    assert main(["show", "./paper-holonomic"]) == 0
    assert mf.Config.from_toml(capsys.readouterr().out).duration == 0.1
    assert main(["run", "./paper-holonomic"]) == 0
    assert "0.1 s simulated" in capsys.readouterr().out
    with pytest.raises(mf.ConfigError, match="unknown scenario"):
        mf.scenario("../scenarios/paper-holonomic")


def test_set_errors_get_no_file_line_and_file_errors_do(tmp_path, capsys):
    path = tmp_path / "k.toml"
    path.write_text('duration = 0.5\n[controller]\nlaw = "robust"\nK = [[1.0, 0.0], [0.0, -1.0]]\n')
    bad_k = "controller.K=[[2.0, 0.0], [0.0, -2.0]]"
    ki = tmp_path / "ki.toml"
    ki.write_text("[controller]\nK_I = [-1.0]\n")
    for argv, line in [
        ([str(path)], "line 4)"),
        ([str(path), "--set", bad_k], None),
        (["paper-holonomic", "--set", "dt=-1"], None),
        (["paper-holonomic", "--set", "controller.law=robust", "--set", bad_k], None),
        ([str(path), "--set", "controller.law=adaptive"], "line 4)"),
        # K_I is the file's, though its name starts with the overridden K
        ([str(ki), "--set", "controller.K=[[1.0, 0.0], [0.0, 1.0]]"], "line 2)"),
        (["realtime", str(path), "--set", "dt=-1"], None),
        (["realtime", str(path)], "line 4)"),
    ]:
        assert main(argv if argv[0] == "realtime" else ["run", *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert ("line " in err) == (line is not None) and (line is None or err.endswith(line)), err


# -- a closed stdout: the files are written, no traceback ------------------------


def _closed_pipe_run(argv, cwd, buffered):
    """Runs the command line with stdout a pipe whose reader is gone, its output
    block-buffered (the default for a pipe) or not (PYTHONUNBUFFERED)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if not buffered:
        env["PYTHONUNBUFFERED"] = "1"
    r, w = os.pipe()
    os.close(r)
    try:
        return subprocess.run(
            [sys.executable, "-m", "motionforce.cli", *argv],
            stdout=w,
            stderr=subprocess.PIPE,
            cwd=cwd,
            env=env,
            text=True,
            timeout=120,
        )
    finally:
        os.close(w)


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "paper-holonomic", "--set", "duration=1", "--out", "x.npz"],
        ["scenarios"],
        ["show", "paper-holonomic"],
        ["realtime", "paper-holonomic", "--rate", "100", "--duration", "0.05"],
    ],
    ids=lambda a: a[0],
)
@pytest.mark.parametrize("buffered", [True, False], ids=["buffered", "unbuffered"])
def test_a_closed_stdout_ends_quietly_after_the_files(tmp_path, argv, buffered):
    proc = _closed_pipe_run(argv, tmp_path, buffered)
    assert proc.returncode == 141 and proc.stderr == "", proc.stderr
    if "--out" in argv:
        assert len(mf.Result.load(tmp_path / "x.npz")) == 1001


@pytest.mark.parametrize("buffered", [True, False], ids=["buffered", "unbuffered"])
def test_a_closed_stdout_does_not_hide_a_failed_run(tmp_path, buffered):
    argv = ["run", "paper-holonomic", "--set", "max_state=1.5", "--out", "x.npz"]
    proc = _closed_pipe_run(argv, tmp_path, buffered)
    assert proc.returncode == 2
    assert proc.stderr.startswith("motionforce: error: DivergenceError: ")
    assert proc.stderr.count("\n") == 1
    assert len(mf.Result.load(tmp_path / "x.partial.npz")) > 10


def test_head_minus_one_through_a_shell_pipe(tmp_path):
    script = textwrap.dedent(
        f"""
        {sys.executable} -m motionforce.cli run paper-holonomic --set duration=1 \\
            --out x.npz 2>err.txt | head -c 0
        """
    )
    proc = subprocess.run(["sh", "-c", script], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0
    assert (tmp_path / "err.txt").read_text() == ""
    assert len(mf.Result.load(tmp_path / "x.npz")) == 1001


def test_one_d_signals_are_those_the_core_returns_flat():
    from motionforce.result import ONE_D

    for name in ("paper-holonomic", "paper-nonholonomic"):
        r = mf.simulate(mf.scenario(name).replace(duration=0.01))
        assert {s for s, a in r.arrays().items() if a.ndim == 1} == ONE_D


@pytest.mark.parametrize("flag", ["--out", "--plot"])
def test_an_empty_file_name_is_refused(flag, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "paper-holonomic", "--set", "duration=0.01", flag, ""]) == 2
    err = capsys.readouterr().err
    assert err == "motionforce: error: FileError: '': an empty path: give a file's name\n", err
    assert list(tmp_path.iterdir()) == []


def test_an_error_not_foreseen_is_one_line_and_debug_raises_it(monkeypatch, capsys):
    """A bug of ours (here a plot that raises) prints one line and exits 2; with
    --debug the exception itself goes on."""
    import motionforce.cli as cli

    def broken(*args, **kwargs):
        raise IndexError("index 9 is out of bounds")

    monkeypatch.setattr(cli, "_run", broken)
    monkeypatch.setitem(cli.COMMANDS, "run", broken)
    assert main(["run", "paper-holonomic"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("motionforce: error: internal error IndexError: index 9 is out of bounds")
    assert err.count("\n") == 1 and "--debug" in err
    with pytest.raises(IndexError):
        main(["--debug", "run", "paper-holonomic"])
