"""The C library as a C or C++ user gets it: the repository installed with
``pip install .`` into a fresh virtual environment, a C program compiled with the
flags ``python -m motionforce.c`` prints and a C++ program built by CMake through
``find_package(motionforce CONFIG)``. Their torques are the installed package's
``StandaloneController.update``, bit for bit, on the paper's arm and on the UR5 (a
URDF robot); after ``pip install --force-reinstall`` the built programs still run.

It builds the package once (cargo reuses the tree's target/ folder, so after the
README's ``pip install -e '.[test]'`` that is mostly the wheel's packing) and
installs its dependencies from PyPI into the new environment."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from motionforce import robots
from motionforce.errors import FileError

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("paper-holonomic", "ur5-table")


def _cmake() -> str:
    """CMake: the test extra's (the ``cmake`` package of PyPI), else the PATH's."""
    try:
        import cmake

        found = Path(cmake.CMAKE_BIN_DIR) / "cmake"
        if found.exists():
            return str(found)
    except ImportError:
        pass
    which = shutil.which("cmake")
    if which is None:
        pytest.fail("no cmake: pip install -e '.[test]' installs it")
    return which


def _run(args: list[str | Path], env: dict[str, str] | None = None, cwd: Path | None = None) -> str:
    out = subprocess.run(
        [str(a) for a in args], capture_output=True, text=True, check=False, env=env, cwd=cwd
    )
    assert out.returncode == 0, f"{args}: {out.returncode}\n{out.stdout}\n{out.stderr}"
    return out.stdout


class Installed:
    """A fresh venv with the repository installed, and the programs built there."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        self.venv = tmp / "venv"
        self.python = self.venv / "bin" / "python"
        # the caller's environment, less what would point Python at this tree
        self.env = {
            k: v
            for k, v in os.environ.items()
            if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME", "LD_LIBRARY_PATH")
        }
        # robot:ur5 in the C library and in the venv (which has no robots extra):
        # the robots' folder this environment finds
        self.env[robots.ENV] = str(robots.folder())

    def python_run(self, *args: str | Path) -> str:
        return _run([self.python, *args], env=self.env, cwd=self.tmp)

    def install(self, *pip_args: str) -> None:
        self.python_run("-m", "pip", "install", "-q", "--disable-pip-version-check", *pip_args)

    def flags(self, *flags: str) -> str:
        return self.python_run("-m", "motionforce.c", *flags).strip()


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Installed:
    tmp = tmp_path_factory.mktemp("c-library")
    inst = Installed(tmp)
    _run([sys.executable, "-m", "venv", inst.venv])
    inst.install(str(ROOT))
    return inst


def _site_packages(inst: Installed) -> Path:
    return Path(
        inst.python_run("-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])").strip()
    ).resolve()


def test_the_installed_library_is_the_packages_and_exports_the_c_interface_alone(
    installed: Installed,
) -> None:
    site = _site_packages(installed)
    lib = Path(installed.flags("--lib-dir")) / "libmotionforce_c.so"
    assert lib.is_file() and lib.resolve().is_relative_to(site / "motionforce" / "c"), lib
    for flag in ("--include-dir", "--cmake-dir", "--pkgconfig-dir"):
        assert Path(installed.flags(flag)).resolve().is_relative_to(site), flag
    # exactly the functions the header declares, and nothing of Python
    symbols = _run(["nm", "-D", "--defined-only", lib]).split()
    exported = {s for s in symbols if s.startswith("mf_")}
    header = (ROOT / "include" / "motionforce.h").read_text()
    declared = set(re.findall(r"\b(mf_\w+)\(", header))
    assert exported == declared and len(declared) >= 14, (exported, declared)
    undefined = _run(["nm", "-D", "--undefined-only", lib]).split()
    assert not [s for s in symbols + undefined if s.startswith(("Py", "_Py"))]
    # pkg-config's file gives the same flags
    pc = (Path(installed.flags("--pkgconfig-dir")) / "motionforce.pc").read_text()
    assert "-lmotionforce_c" in pc and "Version: " in pc


def test_the_command_line_refuses_in_one_line(installed: Installed) -> None:
    for args in (["--nope"], ["--libs", "--lib"], []):
        out = subprocess.run(
            [installed.python, "-m", "motionforce.c", *args],
            capture_output=True,
            text=True,
            env=installed.env,
            check=False,
        )
        assert out.returncode == 2 and out.stdout == "", (args, out)
        assert len(out.stderr.splitlines()) == 1 and "motionforce.c: " in out.stderr, out.stderr


def _check_c(installed: Installed, exe: Path) -> None:
    """The C program's torques and states on each scenario: the reference's."""
    out_dir = installed.tmp / "reference"
    for name in SCENARIOS:
        printed = _run(
            [exe, out_dir / f"{name}.toml", out_dir / f"{name}.txt", "update"], env=installed.env
        ).splitlines()
        got = [line for line in printed if line.startswith(("tau", "state", "c_hat"))]
        want = (out_dir / f"{name}.expected").read_text().splitlines()
        assert len(want) > 100
        assert got == want, f"{exe.name} on {name}"


def _check_shape(installed: Installed, exe: Path) -> None:
    scenario = installed.python_run(
        "-c", "import motionforce, pathlib; print(pathlib.Path(motionforce.__file__).parent)"
    ).strip()
    printed = _run([exe, Path(scenario) / "scenarios" / "paper-holonomic.toml"], env=installed.env)
    assert "configured: n = 2, m = 2" in printed and "updates: 1000" in printed, printed
    last = next(line for line in printed.splitlines() if line.startswith("last tau exactly: "))
    tau = [float.fromhex(x) for x in last.split(": ")[1].split()]
    want = (installed.tmp / "reference" / "shape.expected").read_text().split()
    assert [t.hex() for t in tau] == want[:2], (tau, want)
    assert f"drift warnings: {want[-1]}," in printed, printed


def test_c_and_cmake_programs_compute_the_installed_controllers_torques_bit_for_bit(
    installed: Installed,
) -> None:
    tmp = installed.tmp
    (tmp / "reference").mkdir()
    installed.python_run(ROOT / "tests" / "c" / "reference_torques.py", tmp / "reference")

    # C, with the printed flags, as docs/guide/controller.md says
    flags = installed.flags("--include", "--libs").split()
    c_exe = tmp / "test_controller"
    _run(
        ["cc", "-std=c99", "-Wall", "-Wextra", "-Werror"]
        + [ROOT / "tests" / "c" / "test_controller.c", "-o", c_exe]
        + flags
        + ["-lm"],
        env=installed.env,
    )
    # C++ through CMake: the example's CMakeLists.txt, and the same C program
    cmake = _cmake()
    cmake_dir = installed.flags("--cmake-dir")
    project = tmp / "project"
    project.mkdir()
    (project / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\n"
        "project(c_program LANGUAGES C)\n"
        "find_package(motionforce CONFIG REQUIRED)\n"
        f'add_executable(test_controller "{ROOT / "tests" / "c" / "test_controller.c"}")\n'
        "target_link_libraries(test_controller PRIVATE motionforce::motionforce m)\n"
    )
    built = {}
    for name, source in (("ros2_control_shape", ROOT / "examples"), ("test_controller", project)):
        build = tmp / f"build-{name}"
        _run(
            [cmake, "-S", source, "-B", build, f"-Dmotionforce_DIR={cmake_dir}"],
            env=installed.env,
        )
        _run([cmake, "--build", build], env=installed.env)
        built[name] = build / name

    def check_all() -> None:
        _check_c(installed, c_exe)
        _check_c(installed, built["test_controller"])
        _check_shape(installed, built["ros2_control_shape"])

    check_all()
    # reinstalled over itself, the library replaced: the programs run on
    installed.install("--force-reinstall", "--no-deps", str(ROOT))
    check_all()


def test_a_missing_library_is_one_line_and_status_2(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import motionforce.c
    from motionforce.c.__main__ import main

    monkeypatch.setattr(motionforce.c, "_HERE", tmp_path)  # an installation without it
    for flags in (["--libs"], ["--include"], ["--cmake-dir"], ["--pkgconfig-dir"]):
        assert main(flags) == 2
        out = capsys.readouterr()
        assert out.out == "" and len(out.err.splitlines()) == 1, out
        assert out.err.startswith("motionforce.c: error: FileError: "), out.err
        assert "not installed" in out.err
    with pytest.raises(FileError):
        motionforce.c.library()
