"""Every bad input gets a clear error: one table of cases across configuration,
TOML, the command line, and arrays passed to the Simulator and controllers.
Each case names the exception class and the start of the message it must
raise. docs/errors.md lists the cases (a test below keeps the two in step)."""

from __future__ import annotations

import dataclasses
import math
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import motionforce as mf
from motionforce import _core, toolpath
from motionforce.cli import main
from motionforce.config import parse_assignment
from motionforce.realtime import pace, realtime


@dataclass
class Case:
    id: str
    run: Any  # a callable that must raise, or return a CLI exit code
    exc: type
    message: str  # a regular expression the message must match from its start


def paper():
    return mf.scenario("paper-holonomic")


def config(**changes):
    """A run of the paper's scenario with ``changes``: the core refuses a value of
    the wrong type as the change is made, another as the run is built."""

    def run():
        cfg = paper()
        for key, value in changes.items():
            cfg = cfg.with_value(key.replace("__", "."), value)
        return mf.simulate(cfg)

    return run


def vehicle(name, **keys):
    """A short run of the scenario ``name`` with ``keys`` (dotted) set."""

    def run():
        cfg = mf.scenario(name).replace(duration=0.01)
        for key, value in keys.items():
            cfg = cfg.with_value(key, value)
        return mf.simulate(cfg)

    return run


def disk(**plant):
    """A run of ``rolling-disk`` with ``plant``'s keys changed."""

    def run():
        cfg = mf.scenario("rolling-disk").replace(duration=0.01)
        for key, value in plant.items():
            cfg = cfg.with_value(f"plant.{key}", value)
        return mf.simulate(cfg)

    return run


def toml(text):
    return lambda: mf.Config.from_toml(text, "bad.toml")


def controller():
    return mf.StandaloneController(paper())


Q, QD, LAM = np.array([1.0, np.pi / 2]), np.zeros(2), np.array([8.0])


def update(q=Q, qdot=QD, lam=LAM, t=0.0, **kw):
    return lambda: controller().update(t, q, qdot, lam, **kw)


def advanced(period):
    """``advance(period)`` after a torque, so that only the period is at fault."""
    ctrl = controller()
    ctrl.torque(0.0, Q, QD, LAM)
    return ctrl.advance(period)


def ur5():
    return mf.scenario("ur5-table")


def circle():
    return toolpath.Circle(center=[0.533, 0.1092, 0.3003781076089552], radius=0.05, frequency=0.5)


def simulator_set(key, value):
    return lambda: mf.Simulator(paper()).set(key, value)


CONFIG_CASES = [
    Case("dt-zero", config(dt=0.0), mf.ConfigError, r"dt: 0: must be finite and > 0"),
    Case("dt-negative", config(dt=-1e-3), mf.ConfigError, r"dt: -0.001: must be finite"),
    Case("dt-nan", config(dt=math.nan), mf.ConfigError, r"dt: NaN: must be finite"),
    Case(
        "duration-inf", config(duration=math.inf), mf.ConfigError, r"duration: inf: must be finite"
    ),
    Case(
        "duration-not-multiple",
        config(duration=1.00005),
        mf.ConfigError,
        r"duration: must be a multiple",
    ),
    Case(
        "period-not-multiple",
        config(mode="sampled", control_period=1.5e-4),
        mf.ConfigError,
        r"control_period: must be a multiple of dt",
    ),
    Case(
        "mode-unknown", config(mode="sideways"), mf.ConfigError, r"mode: unknown variant `sideways`"
    ),
    Case(
        "integrator-unknown",
        config(integrator="rk45"),
        mf.ConfigError,
        r"integrator: unknown variant",
    ),
    Case(
        "record-every-zero",
        config(record_every=0),
        mf.ConfigError,
        r"record_every: 0: must be at least 1",
    ),
    Case(
        "record-too-large",
        config(duration=1e5, dt=1e-6, record_every=1),
        mf.ConfigError,
        r"record_every: 1: the run would record",
    ),
    Case(
        "signal-unknown",
        config(signals=["q", "torque"]),
        mf.ConfigError,
        r"signals\[1\]: \"torque\" is not a signal; the signals are t, q, qdot",
    ),
    Case(
        "K-not-pd",
        config(controller__K=[[1.0, 0.0], [0.0, -0.5]]),
        mf.ConfigError,
        r"controller.K: not positive definite \(eigenvalue -0.5\)",
    ),
    Case(
        "K-shape",
        config(controller__K=[[1.0, 0.0]]),
        mf.ConfigError,
        r"controller.K: must be 2 x 2",
    ),
    Case(
        "K-nan",
        config(controller__K=[[math.nan, 0.0], [0.0, 1.0]]),
        mf.ConfigError,
        r"controller.K\[0\]\[0\]: NaN: must be finite",
    ),
    Case(
        "K-lambda-minus-one",
        config(controller__K_lambda=[-1.0]),
        mf.ConfigError,
        r"controller.K_lambda\[0\]: -1: must be > -1 \(at -1, 1 \+ K_lambda = 0",
    ),
    Case(
        "K-lambda-length",
        config(controller__K_lambda=[0.1, 0.2]),
        mf.ConfigError,
        r"controller.K_lambda: has 2 entries, needs 1",
    ),
    Case(
        "K-I-negative",
        config(controller__K_I=[-1.0]),
        mf.ConfigError,
        r"controller.K_I\[0\]: -1: must be >= 0",
    ),
    Case(
        "rho-zero",
        config(controller__rho=[0.0]),
        mf.ConfigError,
        r"controller.rho\[0\]: 0: must be finite and > 0",
    ),
    Case(
        "bandwidth-zero",
        config(controller__law="impedance", controller__bandwidth=0.0),
        mf.ConfigError,
        r"controller.bandwidth: 0: must be finite and > 0",
    ),
    Case(
        "K-n-negative",
        config(controller__law="parallel", controller__K_n=[-5.0]),
        mf.ConfigError,
        r"controller.K_n\[0\]: -5: must be finite and > 0",
    ),
    Case(
        "M-a-zero",
        config(controller__law="admittance", controller__M_a=[0.0]),
        mf.ConfigError,
        r"controller.M_a\[0\]: 0: must be finite and > 0",
    ),
    Case(
        "K-a-negative",
        config(controller__law="admittance", controller__K_a=[-1.0]),
        mf.ConfigError,
        r"controller.K_a\[0\]: -1: must be finite and >= 0",
    ),
    Case(
        "K-t-not-pd",
        config(controller__law="impedance", controller__K_t=[[-1.0]]),
        mf.ConfigError,
        r"controller.K_t: not positive definite",
    ),
    Case(
        "model-nominal-for-a-law-without-one",
        config(controller__law="robust", controller__model__kind="nominal"),
        mf.ConfigError,
        r'controller.model: kind = "nominal", but the law "robust" reads no model of the plant',
    ),
    Case(
        "model-scale-of-the-exact-model",
        config(controller__law="hybrid", controller__model__mass_scale=0.5),
        mf.ConfigError,
        r"controller.model.mass_scale: belongs to a nominal model: set "
        r'controller.model.kind = "nominal"',
    ),
    Case(
        "model-override-not-a-plant-key",
        config(
            controller__law="hybrid",
            controller__model__kind="nominal",
            controller__model__plant={"payload": 1.0},
        ),
        mf.ConfigError,
        r"controller.model.plant.payload: ",
    ),
    Case(
        "model-scale-zero",
        config(
            controller__law="computed-torque",
            controller__model__kind="nominal",
            controller__model__mass_scale=0.0,
        ),
        mf.ConfigError,
        r"controller.model.mass_scale: 0: must be finite and > 0",
    ),
    Case(
        "law-across-a-nonholonomic-constraint",
        lambda: mf.simulate(
            mf.scenario("paper-nonholonomic").with_value("controller.law", "impedance")
        ),
        mf.ConfigError,
        r'controller.law: "impedance" controls the force across a holonomic constraint',
    ),
    Case(
        "gamma-zero",
        config(controller__gamma=[0.1, 0.1, 0.0, 0.1, 0.1]),
        mf.ConfigError,
        r"controller.gamma\[2\]: 0: must be finite and > 0",
    ),
    Case(
        "bounds-negative",
        config(controller__law="robust", controller__bounds=[1, 0, 0, -1, 0]),
        mf.ConfigError,
        r"controller.bounds\[3\]: -1: the bound c4 must be >= 0",
    ),
    Case(
        "law-unknown",
        config(controller__law="fuzzy"),
        mf.ConfigError,
        r"controller.law: unknown variant",
    ),
    Case(
        "delta-zero",
        config(controller__delta__scale=0.0),
        mf.ConfigError,
        r"controller.delta.scale: 0 with no floor",
    ),
    Case(
        "sigma-kind",
        config(controller__sigma__kind="sometimes"),
        mf.ConfigError,
        r"controller.sigma.kind: unknown variant",
    ),
    Case(
        "q0-off-circle",
        config(plant__q0=[1.0, 0.0]),
        mf.ConfigError,
        r"plant.q0: \[1, 0\] is off the constraint",
    ),
    Case(
        "qdot0-off-circle",
        config(plant__qdot0=[0.0, 0.5]),
        mf.ConfigError,
        r"plant.qdot0: \[0, 0.5\] is off the constraint",
    ),
    Case("q0-length", config(plant__q0=[1.0]), mf.ConfigError, r"plant.q0: has 1 entries, needs 2"),
    Case(
        "r-unreachable",
        config(plant__r=3.0),
        mf.ConfigError,
        r"plant.r: 3: the circle is out of reach",
    ),
    Case(
        "mass-negative",
        config(plant__m1=-1.0),
        mf.ConfigError,
        r"plant.m1: -1: must be finite and > 0",
    ),
    Case(
        "lambda-d-inf",
        config(reference__lambda_d=[math.inf]),
        mf.ConfigError,
        r"reference.lambda_d\[0\]: inf: must be finite",
    ),
    Case(
        "table-empty",
        config(reference__kind="table"),
        mf.ConfigError,
        r"reference.values: needs at least 2",
    ),
    Case(
        "disturbance-missing",
        config(disturbance__kind="sinusoid"),
        mf.ConfigError,
        r"disturbance.amplitude: has 0 entries, needs 2",
    ),
    Case(
        "nlink-lengths",
        lambda: mf.simulate(mf.scenario("n-link-wall").with_value("plant.lengths", [0.6])),
        mf.ConfigError,
        r"plant.lengths: has 1 entries, plant.masses has 4",
    ),
    Case(
        "trolley-heading",
        lambda: mf.simulate(
            mf.scenario("paper-nonholonomic").with_value("plant.q0", [0.0, 0.0, math.pi / 2])
        ),
        mf.ConfigError,
        r"plant.q0: heading 1.57",
    ),
    Case(
        "disk-radius-zero",
        disk(radius=0.0),
        mf.ConfigError,
        r"plant.radius: 0: must be finite and > 0",
    ),
    Case(
        "disk-radius-negative",
        disk(radius=-0.3),
        mf.ConfigError,
        r"plant.radius: -0.3: must be finite",
    ),
    Case(
        "disk-radius-inf",
        disk(radius=math.inf),
        mf.ConfigError,
        r"plant.radius: inf: must be finite",
    ),
    Case("disk-mass-zero", disk(m=0.0), mf.ConfigError, r"plant.m: 0: must be finite and > 0"),
    Case("disk-mass-nan", disk(m=math.nan), mf.ConfigError, r"plant.m: NaN: must be finite"),
    Case(
        "vehicle-force-gain",
        vehicle("paper-nonholonomic", **{"controller.K_lambda": [0.5]}),
        mf.ConfigError,
        r"controller.K_lambda: given, but this plant's constraints are all nonholonomic",
    ),
    Case(
        "vehicle-force-integral",
        vehicle("rolling-disk", **{"controller.K_I": [2.0, 2.0]}),
        mf.ConfigError,
        r"controller.K_I: given, but this plant's constraints are all nonholonomic",
    ),
    Case(
        "vehicle-desired-force",
        vehicle("knife-edge", **{"reference.lambda_d": [3.0]}),
        mf.ConfigError,
        r"reference.lambda_d: given, but this plant's constraints are all nonholonomic",
    ),
    Case(
        "disk-heading-nan",
        disk(q0=[0.0, 0.0, math.nan, 0.0]),
        mf.ConfigError,
        r"plant.q0\[2\]: NaN: must be finite",
    ),
    Case(
        "disk-slips",
        disk(qdot0=[0.1, 0.0, 0.0, 0.0]),
        mf.ConfigError,
        r"plant.qdot0: \[0.1, 0, 0, 0\] slips: J q0' = \[0.1, 0\]",
    ),
    Case(
        "trolley-slides",
        lambda: mf.simulate(
            mf.scenario("paper-nonholonomic")
            .replace(duration=0.01)
            .with_value("plant.qdot0", [0.5, 0.0, 0.0])
        ),
        mf.ConfigError,
        r"plant.qdot0: \[0.5, 0, 0\] is off the constraint: J q0' = \[0.3536\d*\] "
        r"\(needs x' cos\(theta\) \+ y' sin\(theta\) = 0\)",
    ),
]

TOML_CASES = [
    Case(
        "toml-unknown-key",
        toml("dt = 1e-4\nbogus = 1\n"),
        mf.ConfigError,
        r"bogus: unknown key; known: .* \(bad.toml, line 2\)",
    ),
    Case(
        "toml-unknown-nested",
        toml("[controller]\nKp = 1\n"),
        mf.ConfigError,
        r"controller.Kp: unknown key.* \(bad.toml, line 2\)",
    ),
    Case(
        "toml-wrong-type",
        toml('dt = "fast"\n'),
        mf.ConfigError,
        r"dt: expected a number, got 'fast' \(bad.toml, line 1\)",
    ),
    Case(
        "toml-wrong-list",
        toml("[controller]\nrho = 'five'\n"),
        mf.ConfigError,
        r"controller.rho: expected a list, got 'five' \(bad.toml, line 2\)",
    ),
    Case(
        "toml-unknown-plant",
        toml("[plant]\nkind = 'pendulum'\n"),
        mf.ConfigError,
        r"plant.kind: unknown plant 'pendulum'.* \(bad.toml, line 2\)",
    ),
    Case(
        "toml-key-of-another-kind",
        toml("[reference]\nkind = 'constant'\namplitude = [0.5]\n"),
        mf.ConfigError,
        r'reference.amplitude: belongs to kind "sinusoid", not to this table\'s kind "constant" '
        r"\(bad.toml, line 3\)",
    ),
    Case(
        "key-of-another-kind",
        lambda: mf.Config(reference=mf.Reference(kind="table", amplitude=[0.5])).validate(),
        mf.ConfigError,
        r'reference.amplitude: belongs to kind "sinusoid", not to this table\'s kind "table"',
    ),
    Case("toml-syntax", toml("dt = [1\n"), mf.ConfigError, r"toml: bad.toml: "),
    Case(
        "toml-bool-for-number",
        toml("duration = true\n"),
        mf.ConfigError,
        r"duration: expected a number, got True",
    ),
    Case(
        "toml-key-of-100000-parts",
        toml("a." * 99_999 + "a = 1\n"),
        mf.ConfigError,
        r"toml: bad.toml: line 1: a key of more than 32 dotted parts$",
    ),
    Case(
        "toml-table-of-5000-parts",
        toml("dt = 1e-4\n[" + "a." * 4999 + "a]\n"),
        mf.ConfigError,
        r"toml: bad.toml: line 2: a key of more than 32 dotted parts$",
    ),
    Case(
        "toml-text-over-1-mib",
        toml("# " + "x" * 2**20 + "\n"),
        mf.ConfigError,
        r"toml: bad.toml: more than 1 MiB, the most a configuration or study file may have$",
    ),
    Case(
        "toml-empty",
        toml("# nothing but a comment\n\n"),
        mf.ConfigError,
        r"toml: bad.toml: empty, no key is set \(for the defaults, set one: duration = 30.0\)$",
    ),
    Case(
        "toml-byte-order-mark",
        toml("\ufeffbogus = 1\n"),
        mf.ConfigError,
        r"bogus: unknown key; known: .* \(bad.toml, line 1\)$",
    ),
    Case(
        "toml-number-beyond-a-float",
        toml("duration = 1" + "0" * 400 + "\n"),
        mf.ConfigError,
        r"duration: about 1e400: too large for a float \(bad.toml, line 1\)$",
    ),
    Case(
        "toml-datetime",
        toml("duration = 2.0\n[controller]\ndelta.scale = 1979-05-27T07:32:00Z\n"),
        mf.ConfigError,
        r"controller.delta.scale: a date-time, which no configuration key takes "
        r"\(bad.toml, line 3\)$",
    ),
]

CLI_CASES = [
    Case(
        "cli-bad-value",
        lambda: main(["run", "paper-holonomic", "--set", "dt=-1"]),
        int,
        r"motionforce: error: ConfigError: dt: -1: must be finite and > 0$",
    ),
    Case(
        "cli-no-equals",
        lambda: main(["run", "paper-holonomic", "--set", "dt"]),
        int,
        r"motionforce: error: ConfigError: dt: expected key=value$",
    ),
    Case(
        "cli-unknown-key",
        lambda: main(["run", "paper-holonomic", "--set", "nokey=1"]),
        int,
        r"motionforce: error: ConfigError: nokey: no such key$",
    ),
    Case(
        "cli-unknown-scenario",
        lambda: main(["run", "no-such"]),
        int,
        r"motionforce: error: ConfigError: scenario: unknown scenario 'no-such'",
    ),
    Case(
        "cli-file-line",
        None,
        int,  # filled in by the test with a temporary file
        r"motionforce: error: ConfigError: controller.K: not positive definite .*line 3\)$",
    ),
    Case(
        "cli-unknown-key-suggests",
        lambda: main(["show", "paper-holonomic", "--set", "controller.KI=[2.0]"]),
        int,
        r"motionforce: error: ConfigError: controller.KI: no such key; did you mean K_I\?$",
    ),
    Case(
        "cli-bounds-velocity-word",
        lambda: main(["bounds", "paper-holonomic", "--velocity", "fast"]),
        int,
        r"motionforce: error: ConfigError: bounds.velocity: 'fast' is not a TOML value$",
    ),
    Case(
        "cli-bounds-ranges-count",
        lambda: main(["bounds", "paper-holonomic", "--ranges", "[[0, 1], [0, 1]]"]),
        int,
        r"motionforce: error: ConfigError: bounds.ranges: has 2 ranges, the position state has 1 "
        r"coordinates$",
    ),
]

BOUNDS_CASES = [
    Case(
        "bounds-velocity-word",
        lambda: mf.bounds(paper(), velocity="fast"),
        mf.ConfigError,
        r"bounds.velocity: 'fast': needs a number",
    ),
    Case(
        "bounds-safety-word",
        lambda: mf.bounds(paper(), safety="x"),
        mf.ConfigError,
        r"bounds.safety: 'x': needs a number",
    ),
    Case(
        "bounds-ranges-ragged",
        lambda: mf.bounds(paper(), ranges=[(0.0,)]),
        mf.ConfigError,
        r"bounds.ranges\[0\]: has 1 entries: needs a \[low, high\] pair",
    ),
    Case(
        "bounds-model-number",
        lambda: mf.bounds(42),
        mf.ConfigError,
        r"bounds.model: int: needs a Config, a plant configuration, or a scenario's name",
    ),
    Case(
        "bounds-scenario-unknown",
        lambda: mf.bounds("ur5-tabel"),
        mf.ConfigError,
        r"scenario: unknown scenario 'ur5-tabel'",
    ),
    Case(
        "bounds-velocity-overflows",
        lambda: mf.bounds(paper(), velocity=1.7e308, samples=10),
        mf.ConfigError,
        r"bounds.velocity: the plant's terms overflow at every one of the 10 sampled states",
    ),
]

ARRAY_CASES = [
    Case("array-short", update(q=np.zeros(1)), mf.InputError, r"q: has 1 entries, needs 2"),
    Case("array-long", update(lam=np.zeros(3)), mf.InputError, r"lam: has 3 entries, needs 1"),
    Case(
        "array-2d",
        update(q=np.zeros((2, 1))),
        mf.InputError,
        r"q: must be a 1-d array, got shape \[2, 1\]",
    ),
    Case(
        "array-nan",
        update(qdot=np.array([0.0, np.nan])),
        mf.InputError,
        r"qdot\[1\]: NaN is not finite",
    ),
    Case(
        "array-inf", update(lam=np.array([np.inf])), mf.InputError, r"lam\[0\]: inf is not finite"
    ),
    Case(
        "array-complex",
        update(q=np.array([1j, 2.0])),
        mf.InputError,
        r"q: must hold real numbers, got dtype complex128",
    ),
    Case(
        "array-strings",
        update(q=np.array(["a", "b"])),
        mf.InputError,
        r"q: must hold real numbers, got dtype <U1",
    ),
    Case(
        "array-bool",
        update(q=np.array([True, False])),
        mf.InputError,
        r"q: must hold real numbers, got dtype bool",
    ),
    Case(
        "array-none",
        update(q=None),
        mf.InputError,
        r"q: must be a 1-d array of 2 numbers, got NoneType",
    ),
    Case("time-nan", update(t=math.nan), mf.InputError, r"t: NaN is not finite"),
    Case(
        "period-negative",
        update(period=-1e-3),
        mf.InputError,
        r"period: -0.001: must be finite and >= 0",
    ),
    Case(
        "c-hat-short",
        lambda: setattr(controller(), "c_hat", np.zeros(4)),
        mf.InputError,
        r"c_hat: has 4 entries, needs 5",
    ),
    Case(
        "e-int-nan",
        lambda: setattr(controller(), "e_int", np.array([np.nan])),
        mf.InputError,
        r"e_int\[0\]: NaN is not finite",
    ),
    Case(
        "simulator-set-dt",
        simulator_set("dt", 1e-5),
        mf.ConfigError,
        r"dt: only controller.\*, reference.\* and disturbance.\* change live",
    ),
    Case(
        "simulator-set-bad-gain",
        simulator_set("controller.K", [[1.0, 0.0], [0.0, -1.0]]),
        mf.ConfigError,
        r"controller.K: not positive definite",
    ),
    Case(
        "simulator-diverges",
        lambda: mf.Simulator(paper().replace(max_state=1.2)).step(10_000),
        mf.DivergenceError,
        r"run diverged at t = .* s: ",
    ),
    Case(
        "many-bad-index",
        lambda: mf.simulate_many([paper(), paper().replace(dt=0.0)]),
        mf.ConfigError,
        r"configs\[1\].dt: 0: must be finite",
    ),
]

# Files, paths, pipes and the command line's own flags (cli.py, result.py, realtime.py).
_TMP = tempfile.TemporaryDirectory(prefix="motionforce-bad-files-")  # removed at exit
_FILES = Path(_TMP.name)


def _file(name: str, data: bytes | str | dict[str, Any] | None = None) -> str:
    """A file (or, with no data, a folder) in a temporary folder; its path."""
    path = _FILES / name
    if data is None:
        path.mkdir(exist_ok=True)
    elif isinstance(data, dict):
        np.savez(path, **data)
    else:
        path.write_bytes(data.encode() if isinstance(data, str) else data)
    return str(path)


def cli(*argv: str):
    return lambda: main(list(argv))


def unreadable():
    if os.geteuid() == 0:
        pytest.skip("root reads a chmod 000 file")
    path = _file("unreadable.toml", "dt = 1e-4\n")
    os.chmod(path, 0)
    return main(["run", path])


def load(name: str, data: bytes | str | dict[str, Any] | None):
    path = _file(name, data) if data is not None else str(_FILES / name)
    return lambda: mf.Result.load(path)


_TWO_LINK_URDF = str(Path(__file__).resolve().parent / "data" / "two_link.urdf")


def urdf(**fields):
    """The paper's scenario on a URDF plant (the two-link file of tests/data,
    tip ``tool``) with ``fields`` changed, validated."""
    plant = mf.UrdfRobot(**{"path": _TWO_LINK_URDF, "tip": "tool", **fields})
    return lambda: paper().replace(plant=plant).validate()


def urdf_file(name: str, lines: str, path: str = _TWO_LINK_URDF):
    """The command line run on a TOML file of a URDF plant (its ``path`` on line
    4) with ``lines`` after."""
    head = f'[plant]\nkind = "urdf"\ntip = "tool"\npath = "{path}"\n'
    return cli("run", _file(name, head + lines))


_RUN = mf.Result.from_arrays({"t": np.zeros(3), "lam": np.zeros((3, 1))})
_GOOD_NPZ = _RUN.save(_FILES / "good.npz").read_bytes()
_STUDY = str(Path(__file__).resolve().parents[1] / "examples" / "study-robust.toml")
_MISSING = str(_FILES / "missing.toml")

FILE_CASES: list[Case] = [
    Case(
        "cli-config-missing",
        cli("run", _MISSING),
        int,
        r"motionforce: error: FileError: .*missing.toml: file not found$",
    ),
    Case(
        "cli-config-directory",
        cli("run", _file("folder.toml")),
        int,
        r"motionforce: error: FileError: .*folder.toml: is a directory$",
    ),
    Case(
        "cli-config-under-a-file",
        cli("run", _file("plain", "x") + "/x.toml"),
        int,
        r"motionforce: error: FileError: .*plain/x.toml: Not a directory$",
    ),
    Case(
        "cli-config-unreadable",
        unreadable,
        int,
        r"motionforce: error: FileError: .*unreadable.toml: Permission denied$",
    ),
    Case(
        "cli-config-not-utf8",
        cli("run", _file("latin1.toml", b'mode = "\xe9"\n')),
        int,
        r"motionforce: error: FileError: .*latin1.toml: not UTF-8 text \(byte 0xe9 at offset 8\)$",
    ),
    Case(
        "cli-config-too-deep",
        cli("run", _file("deep.toml", "a = " + "[" * 100_000 + "]" * 100_000)),
        int,
        r"motionforce: error: ConfigError: toml: .*deep.toml: line 1: nested more than 32 deep$",
    ),
    Case(
        "cli-config-empty",
        cli("run", _file("empty.toml", "")),
        int,
        r"motionforce: error: ConfigError: toml: .*empty.toml: empty, no key is set",
    ),
    Case(
        "cli-set-integer-without-digits",
        cli("run", "paper-holonomic", "--set", "duration=0x"),
        int,
        r"motionforce: error: ConfigError: duration: expected a number, got '0x'$",
    ),
    Case(
        "cli-set-not-utf-8",
        cli("run", "paper-holonomic", "--set", "mode=\udcff"),
        int,
        r"motionforce: error: ConfigError: mode: not UTF-8 text: '\\udcff' at character 0$",
    ),
    Case(
        "cli-set-kind-makes-its-keys-the-command-lines",
        cli("run", "paper-holonomic", "--set", "reference.kind=table"),
        int,
        r"motionforce: error: ConfigError: reference.values: needs at least 2 samples and one row "
        r"per time \(0 times, 0 rows\)$",
    ),
    Case(
        "toml-integer-without-digits",
        toml("duration = 0b\n"),
        mf.ConfigError,
        r"toml: bad.toml: line 1, column 12: invalid integer",
    ),
    Case(
        "toml-not-utf-8",
        lambda: mf.Config.from_toml("duration = 1.0 # \ud800\n", "bad.toml"),
        mf.ConfigError,
        r"toml: bad.toml: not UTF-8 text: '\\ud800' at character 17$",
    ),
    # a URDF plant's keys are named as the file writes them, with their line
    Case(
        "urdf-path-missing",
        urdf(path=str(_FILES / "none.urdf")),
        mf.ConfigError,
        r"plant\.path: .*none\.urdf",
    ),
    Case(
        "urdf-path-not-utf-8",
        urdf(path="/tmp/\udcff.urdf"),
        mf.ConfigError,
        r"plant\.path: not UTF-8 text: '\\udcff' at character 5$",
    ),
    Case(
        "cli-set-urdf-path-not-utf-8",
        cli(
            "run", "paper-holonomic", "--set", "plant.kind=urdf", "--set", "plant.path=/tmp/\udcff"
        ),
        int,
        r"motionforce: error: ConfigError: plant\.path: not UTF-8 text: '\\udcff' at character 5$",
    ),
    Case(
        "urdf-surface-kind-unknown",
        urdf(surface={"kind": "sphre"}),
        mf.ConfigError,
        r"plant\.surface\.kind: unknown variant `sphre`, expected one of `plane`, `sphere`",
    ),
    Case(
        "urdf-surface-key-missing",
        urdf(surface={"kind": "sphere", "radius": 1.0}),
        mf.ConfigError,
        r"plant\.surface\.center: missing field `center`",
    ),
    Case(
        "urdf-surface-key-of-another-kind",
        urdf(surface={"kind": "sphere", "center": [0, 0, 0], "radius": 1.0, "normal": [0, 0, 1]}),
        mf.ConfigError,
        r'plant\.surface\.normal: belongs to kind "plane", not to this table\'s kind "sphere"; '
        r"set plant\.surface\.kind with it$",
    ),
    Case(
        "urdf-locked-list",
        urdf(locked=[]),
        mf.ConfigError,
        r"plant\.locked: .*expected a table of joint = angle",
    ),
    Case(
        "cli-urdf-path-line",
        urdf_file("urdf-path.toml", "", path=str(_FILES / "none.urdf")),
        int,
        r"motionforce: error: ConfigError: plant\.path: .*urdf-path\.toml, line 4\)$",
    ),
    Case(
        "cli-urdf-surface-line",
        urdf_file("urdf-surface.toml", '[plant.surface]\nkind = "sphere"\ncenter = "c"\n'),
        int,
        r"motionforce: error: ConfigError: plant\.surface\.center: .*urdf-surface\.toml, "
        r"line 7\)$",
    ),
    Case(
        "array-of-another-kind",
        lambda: mf.Config(
            reference=mf.Reference(kind="constant", amplitude=np.array([1.0, 2.0]))
        ).validate(),
        mf.ConfigError,
        r'reference.amplitude: belongs to kind "sinusoid", not to this table\'s kind "constant"',
    ),
    Case(
        "set-key-with-an-empty-part",
        lambda: mf.Simulator(paper().replace(mode="sampled")).set(
            "reference.", {"kind": "constant"}
        ),
        mf.ConfigError,
        r"'reference.': not a dotted key",
    ),
    Case(
        "cli-set-key-of-many-parts",
        cli("run", "paper-holonomic", "--set", "controller.K={" + "a." * 5000 + "a=1}"),
        int,
        r"motionforce: error: ConfigError: controller.K: a key of more than 32 dotted parts$",
    ),
    Case(
        "config-file-over-1-mib",
        lambda: mf.Config.load(_file("big.toml", "# " + "x" * 2**20 + "\n")),
        mf.ConfigError,
        r"toml: .*big.toml: more than 1 MiB, the most a configuration or study file may have$",
    ),
    Case(
        "cli-path-not-found",
        cli("run", "../no/such"),
        int,
        r"motionforce: error: FileError: ../no/such: file not found$",
    ),
    Case(
        "cli-scenario-or-file",
        cli("run", "mine"),
        int,
        r"motionforce: error: ConfigError: scenario: unknown scenario 'mine'; known: .*; "
        r"to run a file, give its path, e.g. ./mine.toml$",
    ),
    Case(
        "cli-show-unknown",
        cli("show", "no-such"),
        int,
        r"motionforce: error: ConfigError: scenario: unknown scenario 'no-such'",
    ),
    Case(
        "cli-set-line-break",
        cli("run", "paper-holonomic", "--set", 'duration=1\nsignals=["q"]'),
        int,
        r"motionforce: error: ConfigError: duration: the value has a line break",
    ),
    Case(
        "cli-set-too-deep",
        cli("run", "paper-holonomic", "--set", "controller.K=" + "[" * 100_000),
        int,
        r"motionforce: error: ConfigError: controller.K: nested more than 32 deep$",
    ),
    Case(
        "cli-set-bad-key",
        cli("run", "paper-holonomic", "--set", "controller K=1"),
        int,
        r"motionforce: error: ConfigError: 'controller K': not a key",
    ),
    Case(
        "cli-rate-zero",
        cli("realtime", "paper-holonomic", "--rate", "0"),
        int,
        r"motionforce: error: ConfigError: --rate: 0: must be finite and > 0$",
    ),
    Case(
        "cli-rate-negative",
        cli("realtime", "paper-holonomic", "--rate", "-100"),
        int,
        r"motionforce: error: ConfigError: --rate: -100: must be finite and > 0$",
    ),
    Case(
        "cli-rate-nan",
        cli("realtime", "paper-holonomic", "--rate", "nan"),
        int,
        r"motionforce: error: ConfigError: --rate: nan: must be finite and > 0$",
    ),
    Case(
        "cli-rate-too-high",
        cli("realtime", "paper-holonomic", "--rate", "1e9", "--duration", "1"),
        int,
        r"motionforce: error: ConfigError: --rate: 1e\+09: at most 1e\+06 Hz$",
    ),
    Case(
        "cli-duration-inf",
        cli("realtime", "paper-holonomic", "--duration", "inf"),
        int,
        r"motionforce: error: ConfigError: --duration: inf: must be finite and > 0$",
    ),
    Case(
        "cli-duration-negative",
        cli("realtime", "paper-holonomic", "--duration", "-1"),
        int,
        r"motionforce: error: ConfigError: --duration: -1: must be finite and > 0$",
    ),
    Case(
        "cli-too-many-steps",
        cli("realtime", "paper-holonomic", "--rate", "1e5", "--duration", "1000"),
        int,
        r"motionforce: error: ConfigError: --duration: 1000 s at 100000 Hz is 100000000 steps; "
        r"at most 10000000",
    ),
    Case(
        "cli-no-step",
        cli("realtime", "paper-holonomic", "--rate", "10", "--duration", "0.01"),
        int,
        r"motionforce: error: ConfigError: --duration: 0.01 s at 10 Hz is no step",
    ),
    Case(
        "cli-rate-not-a-number",
        cli("realtime", "paper-holonomic", "--rate", "fast"),
        int,
        r"motionforce realtime: error: argument --rate: invalid float value: 'fast' "
        r"\(see motionforce realtime --help\)$",
    ),
    Case(
        "cli-no-command",
        cli(),
        int,
        r"motionforce: error: the following arguments are required: COMMAND",
    ),
    Case(
        "cli-out-extension",
        cli("run", "paper-holonomic", "--out", str(_FILES / "run.xlsx")),
        int,
        r"motionforce: error: FileError: .*run.xlsx: .xlsx: the file name must end in .npz, .csv$",
    ),
    Case(
        "cli-out-no-folder",
        cli("run", "paper-holonomic", "--out", str(_FILES / "no" / "run.npz")),
        int,
        r"motionforce: error: FileError: .*run.npz: the folder '.*no' does not exist$",
    ),
    Case(
        "cli-out-directory",
        cli("run", "paper-holonomic", "--out", _file("adir.npz")),
        int,
        r"motionforce: error: FileError: .*adir.npz: is a directory$",
    ),
    Case(
        "cli-partial-is-a-directory",
        cli(
            "run",
            "paper-holonomic",
            "--set",
            "max_state=1.2",
            "--set",
            "duration=1",
            "--out",
            str(Path(_file("blocked.partial.npz")).with_name("blocked.npz")),
        ),
        int,
        r"motionforce: error: DivergenceError: run diverged at t = 0.1567 s: .*; the record up to "
        r"the failure was not saved: FileError: .*blocked.partial.npz: is a directory$",
    ),
    Case(
        "cli-plot-extension",
        cli("run", "paper-holonomic", "--plot", str(_FILES / "x.foo")),
        int,
        r"motionforce: error: FileError: .*x.foo: .foo: the file name must end in .png, .pdf, "
        r".svg$",
    ),
    Case(
        "cli-plot-no-extension",
        cli("run", "paper-holonomic", "--plot", str(_FILES / "plotnoext")),
        int,
        r"motionforce: error: FileError: .*plotnoext: no extension: the file name must end in",
    ),
    Case(
        "cli-study-workers-negative",
        cli("study", _STUDY, "--workers", "-1"),
        int,
        r"motionforce: error: ConfigError: --workers: -1: must be 1 to 1024",
    ),
    Case(
        "cli-study-workers-zero",
        cli("study", _STUDY, "--workers", "0"),
        int,
        r"motionforce: error: ConfigError: --workers: 0: must be 1 to 1024",
    ),
    Case(
        "cli-study-out-extension",
        cli("study", _STUDY, "--out", str(_FILES / "st.xlsx")),
        int,
        r"motionforce: error: FileError: .*st.xlsx: .xlsx: the file name must end in .csv, "
        r".parquet$",
    ),
    Case(
        "cli-study-plot-extension",
        cli("study", _STUDY, "--plot", str(_FILES / "st.gif")),
        int,
        r"motionforce: error: FileError: .*st.gif: .gif: the file name must end in .png",
    ),
    Case(
        "cli-study-missing",
        cli("study", _MISSING),
        int,
        r"motionforce: error: FileError: .*missing.toml: ",
    ),
    Case(
        "load-missing",
        load("missing.npz", None),
        mf.FileError,
        r".*missing.npz: file not found$",
    ),
    Case(
        "load-not-zip",
        load("text.npz", "t\n0\n"),
        mf.FileError,
        r".*text.npz: not an .npz archive \(not a zip file\)$",
    ),
    Case(
        "load-truncated",
        load("cut.npz", _GOOD_NPZ[: len(_GOOD_NPZ) // 2]),
        mf.FileError,
        r".*cut.npz: a truncated or corrupt .npz archive",
    ),
    Case(
        "load-object-array",
        load("object.npz", {"t": np.array([0.0, None], dtype=object)}),
        mf.FileError,
        r".*object.npz: holds object \(pickled\) arrays, which are not loaded$",
    ),
    Case(
        "load-unknown-name",
        load("unknown.npz", {"t": np.zeros(2), "torque": np.zeros((2, 2))}),
        mf.FileError,
        r".*unknown.npz: not signals: torque; the signals are t, q, ",
    ),
    Case(
        "load-wrong-rows",
        load("rows.npz", {"t": np.zeros(3), "q": np.zeros((4, 2))}),
        mf.FileError,
        r".*rows.npz: q: 4 rows, t has 3$",
    ),
    Case(
        "load-wrong-dims",
        load("dims.npz", {"t": np.zeros(3), "lam": np.zeros(3)}),
        mf.FileError,
        r".*dims.npz: lam: shape \[3\], expected 2 dimension",
    ),
    Case(
        "load-wrong-dtype",
        load("dtype.npz", {"t": np.zeros(3), "q": np.zeros((3, 2), dtype=complex)}),
        mf.FileError,
        r".*dtype.npz: q: dtype complex128, expected real numbers$",
    ),
    Case(
        "load-csv-short-row",
        load("short.csv", "t,q[0],q[1]\n0,1,2\n1,2\n"),
        mf.FileError,
        r".*short.csv: line 3: 2 columns, the header has 3$",
    ),
    Case(
        "load-csv-not-a-number",
        load("word.csv", "t,lam[0]\n0,ten\n"),
        mf.FileError,
        r".*word.csv: line 2, column 2: 'ten' is not a number$",
    ),
    Case(
        "load-csv-line-separator-in-a-cell",
        load("separator.csv", "t\n1\u20282\n"),
        mf.FileError,
        r".*separator.csv: line 2, column 1: '1\\u20282' is not a number$",
    ),
    Case(
        "load-csv-comment-line",
        load("hash.csv", "t\n0\n# a comment\n"),
        mf.FileError,
        r".*hash.csv: line 3, column 1: '# a comment' is not a number$",
    ),
    Case(
        "load-extension",
        load("run.mat", "x"),
        mf.FileError,
        r".*run.mat: .mat: can read .npz, .csv files$",
    ),
    Case(
        "save-extension",
        lambda: _RUN.save(_FILES / "run"),
        mf.FileError,
        r".*run: no extension: the file name must end in .npz, .csv$",
    ),
    Case(
        "save-no-folder",
        lambda: _RUN.save(_FILES / "no" / "run.npz"),
        mf.FileError,
        r".*run.npz: the folder '.*no' does not exist$",
    ),
    Case(
        "save-name-too-long",
        lambda: _RUN.save(_FILES / ("n" * 300 + ".npz")),
        mf.FileError,
        r".*\.npz: the file name is 304 bytes long; at most 255 here$",
    ),
    Case(
        "load-name-too-long",
        lambda: mf.Result.load(_FILES / ("n" * 300 + ".npz")),
        mf.FileError,
        r".*\.npz: File name too long$",
    ),
    Case(
        "cli-out-partial-name-too-long",
        cli("run", "paper-holonomic", "--out", str(_FILES / ("p" * 248 + ".npz"))),
        int,
        r"motionforce: error: FileError: .*\.npz: the file name is 260 bytes long with .partial "
        r"added \(where the record of a failed run goes\); at most 255 here$",
    ),
    Case(
        "save-path-none",
        lambda: _RUN.save(None),  # type: ignore[arg-type]
        mf.InputError,
        r"path: expected a file path \(a str or os.PathLike\), got NoneType$",
    ),
    Case(
        "load-path-null-byte",
        lambda: mf.Result.load("x\0.npz"),
        mf.InputError,
        r"path: 'x\\x00.npz' holds a null byte, which no file name can$",
    ),
    Case(
        "config-load-path-none",
        lambda: mf.Config.load(None),  # type: ignore[arg-type]
        mf.InputError,
        r"path: expected a file path \(a str or os.PathLike\), got NoneType$",
    ),
    Case(
        "config-save-path-int",
        lambda: paper().save(3),  # type: ignore[arg-type]
        mf.InputError,
        r"path: expected a file path \(a str or os.PathLike\), got int$",
    ),
    Case(
        "study-load-path-none",
        lambda: mf.Study.load(None),  # type: ignore[arg-type]
        mf.InputError,
        r"path: expected a file path \(a str or os.PathLike\), got NoneType$",
    ),
    Case(
        "config-load-missing",
        lambda: mf.Config.load(_MISSING),
        mf.FileError,
        r".*missing.toml: file not found$",
    ),
    Case(
        "config-save-directory",
        lambda: paper().save(_file("cfg.toml")),
        mf.FileError,
        r".*cfg.toml: is a directory$",
    ),
    Case(
        "scenario-path",
        lambda: mf.scenario("../scenarios/paper-holonomic"),
        mf.ConfigError,
        r"scenario: unknown scenario '../scenarios/paper-holonomic'",
    ),
    Case(
        "assignment-line-break",
        lambda: parse_assignment("dt=1e-4\nmode=1"),
        mf.ConfigError,
        r"dt: the value has a line break; give one TOML value on one line$",
    ),
    Case(
        "pace-no-steps",
        lambda: pace(lambda: None, 1000.0, 0),
        mf.ConfigError,
        r"steps: 0: must be from 1 to 10000000$",
    ),
    Case(
        "pace-rate-nan",
        lambda: pace(lambda: None, math.nan, 1),
        mf.ConfigError,
        r"rate: nan: must be finite and > 0$",
    ),
    Case(
        "realtime-no-step",
        lambda: realtime(None, 10.0, 1e-3),
        mf.ConfigError,
        r"duration: 0.001 s at 10 Hz is no step",
    ),
    Case(
        "realtime-steps-overflow",
        lambda: realtime(None, 1e6, 1.7e308),
        mf.ConfigError,
        r"duration: 1.7e\+308 s at 1e\+06 Hz is more than 1e308 steps; at most 10000000",
    ),
]

# Robustness studies: the spec, its draws, its table (study.py).
STUDY_CASES: list[Case] = []


def spec_dict(**changes):
    """A small valid study, with ``changes`` to its top-level keys."""
    spec = {
        "base": "paper-holonomic",
        "runs": 4,
        "overrides": {"duration": 1.0, "record_every": 50},
        "params": {"plant.m1": {"dist": "uniform", "low": 0.8, "high": 1.2}},
    }
    spec.update(changes)
    return spec


def study_spec(**changes):
    spec = spec_dict(**changes)
    return lambda: mf.study(spec)


def study_in_flight(n):
    def run():
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(1) as pool:
            return mf.study(spec_dict(), executor=pool, in_flight=n)

    return run


def nested(depth):
    tree: dict[str, Any] = {"x": 1}
    for _ in range(depth):
        tree = {"a": tree}
    return tree


def study_param(key, **spec):
    return study_spec(params={key: spec})


def study_cli(text):
    """``motionforce study`` of a study file holding ``text``, in a fresh folder."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "s.toml"
        path.write_text(text)
        return main(["study", str(path)])


def study_file(name, data=None):
    """Study.load of a file ``name`` holding ``data`` (bytes) in a fresh folder;
    no file if ``data`` is None, the folder itself if ``name`` is empty."""

    def run():
        import tempfile

        from motionforce.study import Study

        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / name
            if data is not None:
                path.write_bytes(data)
            return Study.load(path)

    return run


def study_result_save(name):
    def run():
        import tempfile

        result = study_spec(runs=1)()
        with tempfile.TemporaryDirectory() as folder:
            return result.save(Path(folder) / name)

    return run


SCENARIO_FILE = Path(mf.__file__).parent / "scenarios" / "paper-holonomic.toml"
SC = mf.ConfigError

STUDY_CASES += [
    Case("study-unknown-key", study_spec(bogus=1), SC, r"bogus: unknown study key; known: base"),
    Case(
        "study-scenario-file",
        lambda: mf.study(SCENARIO_FILE),
        SC,
        r"duration: not a study key: this looks like a scenario file; a study names a scenario "
        r"or scenario file as its base",
    ),
    Case("study-not-a-table", lambda: mf.study([1]), SC, r"study: expected a Study, a dict"),
    Case("study-runs-float", study_spec(runs=2.5), SC, r"runs: expected an integer, got 2.5"),
    Case("study-runs-bool", study_spec(runs=True), SC, r"runs: expected an integer, got True"),
    Case("study-runs-string", study_spec(runs="10"), SC, r"runs: expected an integer, got '10'"),
    Case("study-runs-zero", study_spec(runs=0), SC, r"runs: 0: must be at least 1"),
    Case("study-runs-negative", study_spec(runs=-1), SC, r"runs: -1: must be at least 1"),
    Case(
        "study-runs-huge",
        study_spec(runs=10**7),
        SC,
        r"runs: 10000000: the table and traces would take [\d.]+ GiB, more than the 2 GiB limit",
    ),
    Case(
        "study-runs-beyond-64-bits",
        study_spec(runs=10**400),
        SC,
        r"runs: about 1e400: must be less than 2\*\*63$",
    ),
    Case(
        "study-trace-points-beyond-64-bits",
        study_spec(trace_points=10**400),
        SC,
        r"trace_points: about 1e400: must be less than 2\*\*63$",
    ),
    Case(
        "study-seed-beyond-64-bits",
        study_spec(seed=2**64),
        SC,
        r"seed: 18446744073709551616: must be less than 2\*\*63$",
    ),
    Case(
        "study-window-beyond-a-float",
        study_spec(windows=[[0.0, 10**400]]),
        SC,
        r"windows\[0\]: about 1e400: too large for a float$",
    ),
    Case(
        "study-param-high-beyond-a-float",
        study_param("plant.m1", high=10**400),
        SC,
        r"params.plant.m1.high: about 1e400: too large for a float$",
    ),
    Case(
        "study-param-std-beyond-a-float",
        study_param("plant.m1", dist="normal", std=-(10**400)),
        SC,
        r"params.plant.m1.std: about -1e400: too large for a float$",
    ),
    Case(
        "study-choice-beyond-a-float",
        study_param("plant.m1", dist="choice", values=[1.0, 10**400]),
        SC,
        r"params.plant.m1.values\[1\]: about 1e400: too large for a float$",
    ),
    Case(
        "study-override-beyond-a-float",
        study_spec(overrides={"duration": 10**400}),
        SC,
        r"overrides.duration: about 1e400: too large for a float$",
    ),
    Case(
        "study-load-integer-beyond-64-bits",
        study_file("s.toml", b"runs = 1" + b"0" * 400 + b"\n"),
        SC,
        r"runs: about 1e400: must be less than 2\*\*63 \(.*s.toml, line 1\)$",
    ),
    Case(
        "study-batch-huge",
        study_spec(runs=10**6, batch=10**6, trace_points=2),
        SC,
        r"batch: 1000000: 1 batch\(es\) in flight and the table would take",
    ),
    Case("study-batch-zero", study_spec(batch=0), SC, r"batch: 0: must be at least 1"),
    Case("study-batch-string", study_spec(batch="a"), SC, r"batch: expected an integer, got 'a'"),
    Case("study-seed-negative", study_spec(seed=-1), SC, r"seed: -1: must be at least 0"),
    Case("study-seed-float", study_spec(seed=1.5), SC, r"seed: expected an integer, got 1.5"),
    Case(
        "study-trace-points-one",
        study_spec(trace_points=1),
        SC,
        r"trace_points: 1: must be at least 2",
    ),
    Case(
        "study-trace-points-string",
        study_spec(trace_points="many"),
        SC,
        r"trace_points: expected an integer, got 'many'",
    ),
    Case(
        "study-in-flight-zero",
        study_in_flight(0),
        SC,
        r"in_flight: 0: must be at least 1",
    ),
    Case(
        "study-base-missing-file",
        study_spec(base="nofile.toml"),
        SC,
        r"base: nofile.toml: no such file",
    ),
    Case(
        "study-base-unknown-scenario",
        study_spec(base="no-such"),
        SC,
        r"base: 'no-such': no such scenario \(cart-on-rail, knife-edge, ",
    ),
    Case(
        "study-base-directory",
        study_spec(base=str(Path(__file__).resolve().parent) + "/"),
        mf.FileError,
        r".*tests: is a directory, not a scenario file",
    ),
    Case("study-base-wrong-type", study_spec(base=3), SC, r"base: expected a scenario name or"),
    Case(
        "study-base-python-plant",
        lambda: mf.study(mf.Study(base=paper().replace(plant=mf.PythonPlant()))),
        SC,
        r"base: a Python plant cannot be sent to a study's runs",
    ),
    Case(
        "study-choice-strings-for-number",
        study_param("plant.m1", dist="choice", values=["a", "b"]),
        SC,
        r"params.plant.m1.values\[0\]: 'a': the field is a number",
    ),
    Case(
        "study-choice-unknown-law",
        study_param("controller.law", dist="choice", values=["robust", "fuzzy"]),
        SC,
        r"params.controller.law.values\[1\]: 'fuzzy': unknown variant `fuzzy`, expected one of",
    ),
    Case(
        "study-uniform-for-string",
        study_param("controller.law", dist="uniform"),
        SC,
        r"params.controller.law: a string field: use dist = \"choice\"",
    ),
    Case(
        "study-uniform-for-integer",
        study_param("record_every", dist="uniform", low=1, high=9),
        SC,
        r"params.record_every: an integer field: dist 'uniform' draws real numbers",
    ),
    Case(
        "study-choice-fraction-for-integer",
        study_param("record_every", dist="choice", values=[1, 2.5]),
        SC,
        r"params.record_every.values\[1\]: 2.5: the field is an integer",
    ),
    Case(
        "study-draws-a-kind",
        study_param("reference.kind", dist="choice", values=["sinusoid", "constant"]),
        SC,
        r"params.reference.kind: the kind of reference cannot be drawn",
    ),
    Case(
        "study-key-of-another-kind",
        study_param("disturbance.seed", dist="choice", values=[1, 2]),
        SC,
        r'params.disturbance.seed: belongs to kind "random", not to the base\'s disturbance '
        r'kind "none"',
    ),
    Case(
        "study-window-one-element",
        study_spec(windows=[[1.0]]),
        SC,
        r"windows\[0\]: \[1.0\]: a window is a pair \[t0, t1\]",
    ),
    Case(
        "study-windows-not-list",
        study_spec(windows=3),
        SC,
        r"windows: expected a list of \[t0, t1\] pairs, got 3",
    ),
    Case(
        "study-window-reversed",
        study_spec(windows=[[0.5, 0.2]]),
        SC,
        r"windows\[0\]: \[0.5, 0.2\]: needs t0 < t1",
    ),
    Case(
        "study-window-nan",
        study_spec(windows=[[0.0, math.nan]]),
        SC,
        r"windows\[0\]: \[0, nan\]: t0 and t1 must be finite",
    ),
    Case(
        "study-window-outside",
        study_spec(windows=[[0.0, 5.0]]),
        SC,
        r"windows\[0\]: \[0, 5\]: outside the run, \[0, 1\] s",
    ),
    Case(
        "study-window-strings",
        study_spec(windows=[["a", 1]]),
        SC,
        r"windows\[0\]: \['a', 1\]: t0 and t1 are numbers",
    ),
    Case(
        "study-window-same-column",
        study_spec(windows=[[0.0, 0.5], [0.0, 0.5000001]]),
        SC,
        r"windows\[1\]: .*: its column max_e\[0,0.5\] is also windows\[0\]'s",
    ),
    Case(
        "study-dist-unknown",
        study_param("plant.m1", dist="cauchy"),
        SC,
        r"params.plant.m1.dist: 'cauchy': one of uniform, normal, choice",
    ),
    Case(
        "study-param-wrong-type",
        study_param("plant.m1", low="a"),
        SC,
        r"params.plant.m1.low: expected a number, got 'a'",
    ),
    Case(
        "study-param-low-inf",
        study_param("plant.m1", low=-math.inf),
        SC,
        r"params.plant.m1.low: -inf: must be finite",
    ),
    Case(
        "study-param-high-nan",
        study_param("plant.m1", high=math.nan),
        SC,
        r"params.plant.m1.high: nan: must be finite",
    ),
    Case(
        "study-param-other-dist",
        study_param("plant.m1", dist="uniform", std=1.0),
        SC,
        r"params.plant.m1.std: not a parameter of dist 'uniform', which takes low, high",
    ),
    Case(
        "study-param-unknown-key",
        study_param("plant.m1", lo=1.0),
        SC,
        r"params.plant.m1.lo: unknown key; known: dist, high, low",
    ),
    Case(
        "study-param-low-above-high",
        study_param("plant.m1", low=2.0, high=1.0),
        SC,
        r"params.plant.m1: low 2.0 > high 1.0",
    ),
    Case(
        "study-param-std-negative",
        study_param("plant.m1", dist="normal", std=-1.0),
        SC,
        r"params.plant.m1.std: -1.0: must be >= 0",
    ),
    Case(
        "study-param-no-such-key",
        study_param("plant.mass"),
        SC,
        r"params.plant.mass: no such key in the base configuration",
    ),
    Case(
        "study-param-index-out-of-range",
        study_param("plant.q0[5]"),
        SC,
        r"params.plant.q0\[5\]: no such entry: plant.q0 has 2 entries",
    ),
    Case(
        "study-param-table",
        study_param("controller"),
        SC,
        r"params.controller: a table, not a value",
    ),
    Case(
        "study-param-list-of-lists",
        study_param("controller.K"),
        SC,
        r"params.controller.K: a list of lists: draw one row \(controller.K\[0\]\)",
    ),
    Case(
        "study-param-empty-list",
        study_param("controller.tau_max"),
        SC,
        r"params.controller.tau_max: an empty list in the base",
    ),
    Case(
        "study-param-drawn-twice",
        study_spec(params={"plant.q0": {}, "plant.q0[0]": {}}),
        SC,
        r"params.plant.q0\[0\]: draws plant.q0\[0\], which params.plant.q0 draws too",
    ),
    Case(
        "study-param-plant-kind",
        study_param("plant.kind", dist="choice", values=["trolley"]),
        SC,
        r"params.plant.kind: the plant's kind cannot be drawn",
    ),
    Case(
        "study-param-not-table",
        study_spec(params={"plant.m1": 3}),
        SC,
        r"params.plant.m1: expected a table",
    ),
    Case("study-params-not-table", study_spec(params=3), SC, r"params: expected a table"),
    Case(
        "study-values-not-list",
        study_param("plant.m1", dist="choice", values="abc"),
        SC,
        r"params.plant.m1.values: expected a list, got 'abc'",
    ),
    Case(
        "study-values-empty",
        study_param("plant.m1", dist="choice", values=[]),
        SC,
        r"params.plant.m1.values: needs at least one value",
    ),
    Case(
        "study-override-unknown",
        study_spec(overrides={"nokey": 1}),
        SC,
        r"overrides.nokey: no such key",
    ),
    Case(
        "study-override-wrong-type",
        study_spec(overrides={"dt": "x"}),
        SC,
        r"overrides.dt: expected a number, got 'x'",
    ),
    Case(
        "study-override-invalid",
        study_spec(overrides={"dt": 0.0}),
        SC,
        r"overrides.dt: 0: must be finite and > 0 \(the study's base, before any draw\)",
    ),
    Case(
        "study-override-breaks-the-urdf-plant",
        study_spec(
            base="ur5-table",
            overrides={"duration": 0.01, "plant": {"surface": {"kind": "sphere"}}},
            params={"plant.payload": {"dist": "uniform", "low": 0.0, "high": 1.0}},
        ),
        SC,
        r"overrides.plant.surface.kind: plant.surface.center: missing field `center`$",
    ),
    Case(
        "study-override-breaks-a-drawn-table",
        study_spec(
            overrides={"duration": 1.0, "record_every": 50, "reference": {"kind": "table"}},
            params={"reference.lambda_d[0]": {"dist": "uniform", "low": 5.0, "high": 10.0}},
        ),
        SC,
        r"overrides.reference.kind: reference.values: needs at least 2 samples",
    ),
    Case(
        "study-no-run-succeeds",
        study_spec(overrides={"duration": 0.5, "record_every": 50, "max_state": 1.0}),
        mf.DivergenceError,
        r"no run of the study succeeded \(4 of 4 failed\); run 0: DivergenceError: run diverged "
        r"at t = ",
    ),
    Case(
        "cli-study-no-run-succeeds",
        lambda: study_cli(
            "runs = 2\n[overrides]\nduration = 0.5\nrecord_every = 50\nmax_state = 1.0\n"
        ),
        int,
        r"motionforce: error: DivergenceError: no run of the study succeeded \(2 of 2 failed\)",
    ),
    Case(
        "cli-study-override-breaks-the-urdf-plant",
        lambda: study_cli(
            'base = "ur5-table"\nruns = 2\n[overrides]\nduration = 0.01\n'
            'plant.surface.kind = "sphere"\n'
        ),
        int,
        r"motionforce: error: ConfigError: overrides.plant.surface.kind: "
        r"plant.surface.center: missing field `center`.*s.toml, line 5\)$",
    ),
    Case(
        "study-override-signals",
        study_spec(overrides={"signals": ["q"]}),
        SC,
        r"overrides.signals: a study's metrics need e, tau, e_lam recorded",
    ),
    Case("study-overrides-not-table", study_spec(overrides=3), SC, r"overrides: expected a table"),
    Case(
        "study-overrides-deep",
        study_spec(overrides=nested(40)),
        SC,
        r"overrides(\.a)+: nested too deeply",
    ),
    Case(
        "study-load-missing", study_file("nope.toml"), mf.FileError, r".*nope.toml: file not found"
    ),
    Case(
        "study-load-directory",
        study_file(""),
        mf.FileError,
        r".*: is a directory, not a study file",
    ),
    Case(
        "study-load-not-utf8",
        study_file("s.toml", b"runs = 1\n\xff\xfe\n"),
        mf.FileError,
        r".*s.toml: not UTF-8 text",
    ),
    Case(
        "study-load-bad-toml",
        study_file("s.toml", b"runs = [1\n"),
        SC,
        r"toml: .*s.toml: ",
    ),
    Case(
        "study-load-deep-toml",
        study_file("s.toml", b"runs = " + b"[" * 5000 + b"]" * 5000 + b"\n"),
        SC,
        r"toml: .*s.toml: line 1: nested more than 32 deep$",
    ),
    Case(
        "study-load-key-of-many-parts",
        study_file("s.toml", b"a." * 5000 + b"a = 1\n"),
        SC,
        r"toml: .*s.toml: line 1: a key of more than 32 dotted parts$",
    ),
    Case(
        "study-load-empty",
        study_file("s.toml", b"\n# nothing\n"),
        SC,
        r"toml: .*s.toml: empty, no key is set \(for the defaults, set one: "
        r"base = \"paper-holonomic\"\)$",
    ),
    Case(
        "study-load-line",
        study_file("s.toml", b'base = "paper-holonomic"\nruns = 2.5\n'),
        SC,
        r"runs: expected an integer, got 2.5 \(.*s.toml, line 2\)",
    ),
    Case(
        "study-save-extension",
        study_result_save("s.txt"),
        mf.FileError,
        r".*s.txt: .txt: the file name must end in .csv, .parquet",
    ),
]

# What a valid run can reach at run time: memory, limits, non-finite outputs (the core).


def python_arm(**changes):
    """The paper's arm written as a Python plant (examples/python_plants.py)."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
    try:
        import python_plants
    finally:
        sys.path.pop(0)
    return dataclasses.replace(python_plants.arm_plant(), **changes)


def python_plant_run(**changes):
    return lambda: mf.simulate(paper().replace(duration=0.01, plant=python_arm(**changes)))


def stepped_past_the_end(first, then):
    def run():
        sim = mf.Simulator(paper().replace(duration=0.01))
        sim.step(first)
        sim.step(then)

    return run


def _fifo() -> str:
    """A named pipe: reading it would wait for a writer forever."""
    path = Path(tempfile.mkdtemp()) / "fifo.toml"
    os.mkfifo(path)
    return str(path)


def under_memory_limit(run, headroom=64 << 20):
    """Calls ``run()`` with this process's address space limited to what it
    uses now plus ``headroom`` bytes, then lifts the limit again."""

    def limited():
        import resource

        status = Path("/proc/self/status").read_text()
        used = int(re.search(r"VmSize:\s+(\d+) kB", status)[1]) * 1024
        old = resource.getrlimit(resource.RLIMIT_AS)
        resource.setrlimit(resource.RLIMIT_AS, (used + headroom, old[1]))
        try:
            run()
        finally:
            resource.setrlimit(resource.RLIMIT_AS, old)

    return limited


def _npz_patched(name: str, method: int | None = None, encrypted: bool = False) -> str:
    """good.npz with its members' compression method or encryption flag changed in
    the local and the central headers; the file's path."""
    data = bytearray(_GOOD_NPZ)
    for magic, method_at, flags_at in ((b"PK\x03\x04", 8, 6), (b"PK\x01\x02", 10, 8)):
        i = data.find(magic)
        while i != -1:
            if method is not None:
                data[i + method_at : i + method_at + 2] = method.to_bytes(2, "little")
            if encrypted:
                data[i + flags_at] |= 1
            i = data.find(magic, i + 1)
    return _file(name, bytes(data))


def _npz_claiming(name: str, shape: str) -> str:
    """An .npz whose t.npy header claims ``shape`` and holds 64 bytes; its path."""
    import io
    import zipfile

    header = f"{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}"
    header += " " * (117 - len(header)) + "\n"
    npy = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("t.npy", npy + b"\0" * 64)
    return _file(name, buffer.getvalue())


RUNTIME_CASES: list[Case] = [
    Case(
        "record-out-of-memory",
        under_memory_limit(lambda: mf.simulate(paper().replace(duration=1000.0, record_every=1))),
        mf.AllocationError,
        r"cannot allocate \d+ bytes \(0.\d+ GiB\) for the record$",
    ),
    Case(
        "load-npz-unknown-compression",
        lambda: mf.Result.load(_npz_patched("method99.npz", method=99)),
        mf.FileError,
        r".*method99.npz: member t.npy: compression method 99, not one that is read "
        r"\(stored, deflate, bzip2, lzma\)$",
    ),
    Case(
        "load-npz-encrypted",
        lambda: mf.Result.load(_npz_patched("encrypted.npz", encrypted=True)),
        mf.FileError,
        r".*encrypted.npz: member t.npy: encrypted, which is not read$",
    ),
    Case(
        "load-npz-huge-shape",
        under_memory_limit(lambda: mf.Result.load(_npz_claiming("huge.npz", "(100000000,)"))),
        mf.FileError,
        r".*huge.npz: member t.npy: its header claims shape \[100000000\] of float64 "
        r"\(800000000 bytes\), but the member holds 64$",
    ),
    Case(
        "load-npz-negative-shape",
        lambda: mf.Result.load(_npz_claiming("negative.npz", "(-1,)")),
        mf.FileError,
        r".*negative.npz: member t.npy: a negative shape \[-1\]$",
    ),
    Case(
        "controller-torque-not-finite",
        update(qdot=np.array([1e155, 0.0])),
        mf.DivergenceError,
        r"run diverged at t = 0 s: tau\[0\] = NaN; the controller's states are left as they were",
    ),
    Case(
        "controller-state-not-finite",
        update(lam=np.array([1e300]), period=1e300),
        mf.DivergenceError,
        r"run diverged at t = 0 s: the next e_int\[0\] = inf; the controller's states are left",
    ),
    Case(
        "simulator-past-duration",
        stepped_past_the_end(10, 1),
        mf.InputError,
        r"step: the configured duration has been stepped \(10 periods, t = 0.01 s\); reset\(\)",
    ),
    Case(
        "simulator-step-too-many",
        stepped_past_the_end(8, 5),
        mf.InputError,
        r"step: 5 periods would pass the configured duration: 2 of its 10 periods are left",
    ),
    Case(
        "many-threads-limit",
        lambda: mf.simulate_many([paper()], threads=100_000),
        mf.ConfigError,
        r"threads: 100000: at most 1024 threads",
    ),
    Case(
        "many-threads-negative",
        lambda: mf.simulate_many([paper()], threads=-1),
        mf.ConfigError,
        r"threads: -1: a whole number >= 1, or None",
    ),
    Case(
        "many-errors-unknown",
        lambda: mf.simulate_many([paper()], errors="bogus"),  # type: ignore[arg-type]
        mf.ConfigError,
        r"errors: 'bogus': one of 'raise', 'return'",
    ),
    Case(
        "toml-text-nested-too-deep",
        toml("a = " + "[" * 100_000 + "]" * 100_000),
        mf.ConfigError,
        r"toml: bad.toml: line 1: nested more than 32 deep$",
    ),
    Case(
        "save-over-a-device",
        lambda: paper().save("/dev/null"),
        mf.FileError,
        r"/dev/null: not a regular file$",
    ),
    Case(
        "load-a-fifo",
        lambda: mf.Config.load(_fifo()),
        mf.FileError,
        r".*fifo.toml: not a regular file$",
    ),
    Case(
        "plant-kind-not-a-string",
        lambda: paper().with_value("plant.kind", [1]),
        mf.ConfigError,
        r"plant.kind: expected a string, got \[1\]$",
    ),
    Case(
        "toml-integer-of-5000-digits",
        toml("duration = " + "9" * 5000),
        mf.ConfigError,
        r"toml: bad.toml: line 1, column 12: an integer of more than 4300 digits$",
    ),
    Case(
        "cli-workers-too-many",
        lambda: main(["study", "examples/study-robust.toml", "--workers", "5000"]),
        int,
        r"motionforce: error: ConfigError: --workers: 5000: must be 1 to 1024",
    ),
    Case(
        "simulate-not-a-config",
        lambda: mf.simulate("paper-holonomic"),  # type: ignore[arg-type]
        mf.ConfigError,
        r"config: expected a Config, got str; mf.scenario\(name\) or mf.Config.load\(path\)",
    ),
    Case(
        "simulator-step-negative",
        lambda: mf.Simulator(paper()).step(-1),
        mf.InputError,
        r"step: n = -1: the periods to step must be >= 0$",
    ),
    Case(
        "simulator-step-string",
        lambda: mf.Simulator(paper()).step("a"),  # type: ignore[arg-type]
        mf.InputError,
        r"step: n = 'a': a str, not a whole number of periods \(>= 0\)$",
    ),
    Case(
        "simulator-step-float",
        lambda: mf.Simulator(paper()).step(2.0),  # type: ignore[arg-type]
        mf.InputError,
        r"step: n = 2.0: a float, not a whole number of periods \(>= 0\)$",
    ),
    Case(
        "simulator-step-bool",
        lambda: mf.Simulator(paper()).step(True),
        mf.InputError,
        r"step: n = True: a bool is not a number of periods; give a whole number >= 0$",
    ),
    Case(
        "simulator-step-beyond-64-bits",
        lambda: mf.Simulator(paper()).step(2**64),
        mf.InputError,
        r"step: n = 18446744073709551616: at most 18446744073709551615 periods$",
    ),
    Case("update-time-string", update(t="a"), mf.InputError, r"t: expected a number, got str$"),
    Case("update-time-bool", update(t=True), mf.InputError, r"t: True: a bool, not a number$"),
    Case(
        "update-time-beyond-a-float",
        update(t=10**400),
        mf.InputError,
        r"t: 1(0){19}\.\.\. \(401 characters\): too large for a float64$",
    ),
    Case(
        "update-period-bool",
        update(period=True),
        mf.InputError,
        r"period: True: a bool, not a number$",
    ),
    Case(
        "update-period-string",
        update(period="1ms"),
        mf.InputError,
        r"period: expected a number, got str$",
    ),
    Case(
        "c-hat-string",
        lambda: setattr(controller(), "c_hat", "abc"),
        mf.InputError,
        r"c_hat: must be a 1-d array of 5 numbers, got str$",
    ),
    Case(
        "e-int-none",
        lambda: setattr(controller(), "e_int", None),
        mf.InputError,
        r"e_int: must be a 1-d array of 1 numbers, got NoneType$",
    ),
    Case(
        "many-not-a-config",
        lambda: mf.simulate_many([paper(), {"dt": 1e-3}]),  # type: ignore[list-item]
        mf.ConfigError,
        r"configs\[1\]: expected a Config, got dict",
    ),
    Case(
        "integer-beyond-64-bits",
        lambda: mf.simulate(paper().replace(record_every=10**20)),
        mf.ConfigError,
        r"record_every: 1e\+?20: expected an integer from 0 to 18446744073709551615$",
    ),
    Case(
        "no-json-position",
        lambda: mf.simulate(paper().replace(duration="fast")),
        mf.ConfigError,
        r"duration: expected a number, got 'fast'$",
    ),
    Case(
        "number-in-exponent-form",
        config(controller__K_lambda=[-1e300]),
        mf.ConfigError,
        r"controller.K_lambda\[0\]: -1e300: must be > -1",
    ),
    Case(
        "signal-twice",
        config(signals=["q", "tau", "q"]),
        mf.ConfigError,
        r'signals\[2\]: "q" is listed twice \(also signals\[0\]\)',
    ),
    Case(
        "numpy-values-accepted",
        lambda: mf.simulate(
            paper()
            .with_value("controller.K", np.eye(2) * np.float64(-1.0))
            .replace(duration=np.float64(0.1))
        ),
        mf.ConfigError,
        r"controller.K: not positive definite \(eigenvalue -1\)",
    ),
    Case(
        "python-plant-fd-step-zero",
        python_plant_run(fd_step=0.0),
        mf.ConfigError,
        r"plant.fd_step: 0: must be finite and > 0",
    ),
    Case(
        "callback-returns-complex",
        python_plant_run(D=lambda q: np.eye(2) * (1 + 1j)),
        mf.ConfigError,
        r"plant.q0: D\(q\): returned an array of dtype complex128, not of real numbers",
    ),
    Case(
        "callback-returns-bools",
        python_plant_run(G=lambda q: np.array([True, False])),
        mf.ConfigError,
        r"plant.q0: G\(q\): returned an array of dtype bool, not of real numbers",
    ),
    Case(
        "callback-returns-strings",
        python_plant_run(G=lambda q: ["1.0", "2.0"]),
        mf.ConfigError,
        r"plant.q0: G\(q\): returned list, not an array of numbers \(numpy reads it as dtype <U3\)",
    ),
    Case(
        "max-abs-unknown-signal",
        lambda: _RUN.max_abs("bogus"),
        mf.InputError,
        r"signal: 'bogus' is not a signal; the signals are t, q, qdot, ",
    ),
    Case(
        "max-abs-signal-not-a-string",
        lambda: _RUN.max_abs(3),  # type: ignore[arg-type]
        mf.InputError,
        r"signal: 3 is not a signal; the signals are t, q, qdot, ",
    ),
    Case(
        "max-abs-window-string",
        lambda: _RUN.max_abs("t", "a", 1.0),  # type: ignore[arg-type]
        mf.InputError,
        r"t0: expected a time in s \(a number\), got 'a'$",
    ),
    Case(
        "window-none",
        lambda: _RUN.window(0.0, None),  # type: ignore[arg-type]
        mf.InputError,
        r"t1: expected a time in s \(a number\), got None$",
    ),
    Case(
        "config-complex-to-json",
        lambda: paper().replace(duration=1j).to_json(),
        mf.ConfigError,
        r"duration: expected a number, a string or a list, got 1j \(complex\)$",
    ),
    Case(
        "config-none-to-toml",
        lambda: paper().replace(duration=None).to_toml(),
        mf.ConfigError,
        r"duration: expected a number, a string or a list, got None \(NoneType\)$",
    ),
    Case(
        "config-replace-unknown-field",
        lambda: paper().replace(bogus=1),
        mf.ConfigError,
        r"bogus: unknown key; known: control_period, controller, ",
    ),
    Case(
        "with-value-key-not-a-string",
        lambda: paper().with_value(3, 1),  # type: ignore[arg-type]
        mf.ConfigError,
        r"key: expected a dotted key such as controller.K_I, got int$",
    ),
    Case(
        "simulator-set-key-not-a-string",
        simulator_set(3, 1),
        mf.ConfigError,
        r"key: expected a dotted key such as controller.K_I, got int$",
    ),
    Case(
        "from-dict-none",
        lambda: mf.Config.from_dict(None),  # type: ignore[arg-type]
        mf.ConfigError,
        r"config: expected a table \(a dict of keys\), got NoneType$",
    ),
    Case(
        "from-toml-none",
        lambda: mf.Config.from_toml(None),  # type: ignore[arg-type]
        mf.ConfigError,
        r"toml: <toml>: expected the TOML text as a str, got NoneType$",
    ),
    Case(
        "from-toml-bytes",
        lambda: mf.Config.from_toml(b"dt = 1e-4\n"),  # type: ignore[arg-type]
        mf.ConfigError,
        r"toml: <toml>: expected the TOML text as a str, got bytes; decode it, or read the file "
        r"with Config.load$",
    ),
    Case(
        "many-none",
        lambda: mf.simulate_many(None),  # type: ignore[arg-type]
        mf.ConfigError,
        r"configs: expected a list of Config, got NoneType$",
    ),
    Case(
        "many-one-config",
        lambda: mf.simulate_many(paper()),  # type: ignore[arg-type]
        mf.ConfigError,
        r"configs: expected a list of Config, got Config; simulate\(config\) runs one$",
    ),
    Case(
        "many-threads-beyond-64-bits",
        lambda: mf.simulate_many([paper()], threads=2**70),
        mf.ConfigError,
        r"threads: 1180591620717411303424: at most 1024 threads \(None: one per core\)$",
    ),
    Case(
        "study-progress-string",
        lambda: mf.study(spec_dict(), progress="yes"),  # type: ignore[arg-type]
        mf.ConfigError,
        r"progress: 'yes': True, False, None \(where seen\) or a callable taking \(done, runs\)$",
    ),
    Case(
        "study-executor-not-one",
        lambda: mf.study(spec_dict(), executor=3),  # type: ignore[arg-type]
        mf.ConfigError,
        r"executor: expected a concurrent.futures.Executor \(or None\), got int$",
    ),
    Case(
        "realtime-rate-beyond-a-float",
        lambda: realtime(mf.Simulator(paper()), 10**400, 0.01),
        mf.ConfigError,
        r"rate: about 1e400: too large for a float$",
    ),
    Case(
        "realtime-not-a-simulator",
        lambda: realtime(None, 1000.0, 0.01),
        mf.ConfigError,
        r"sim: expected a motionforce.Simulator, got NoneType$",
    ),
    Case(
        "toolpath-radius-a-string",
        lambda: toolpath.Circle(center=[0.5, 0.1, 0.3], radius="5", frequency=0.5),
        mf.InputError,
        r"radius: '5': expected a number \(m\)$",
    ),
    Case(
        "toolpath-normal-zero",
        lambda: toolpath.Circle(
            center=[0.5, 0.1, 0.3], radius=0.05, frequency=0.5, normal=[0, 0, 0]
        ),
        mf.InputError,
        r"normal: \[0.0, 0.0, 0.0\]: needs a nonzero vector$",
    ),
    Case(
        "toolpath-points-ragged",
        lambda: toolpath.Points(times=[0.0, 1.0], points=[[0.5, 0.1, 0.3], [0.5, 0.1]]),
        mf.InputError,
        r"points: needs 2 rows \(one per time\) of three finite numbers \(m\): a ragged",
    ),
    Case(
        "toolpath-times-strings",
        lambda: toolpath.tool_path_reference(ur5(), circle(), times=["a"]),
        mf.InputError,
        r"times: needs at least 2 finite, strictly increasing times \(s\), got strings$",
    ),
    Case(
        "toolpath-path-a-string",
        lambda: toolpath.tool_path_reference(ur5(), "circle", times=[0.0, 0.01]),  # type: ignore[arg-type]
        mf.InputError,
        r"path: expected a Circle, a Line or Points \(motionforce.toolpath\), got 'circle'$",
    ),
    Case(
        "toolpath-model-a-string",
        lambda: toolpath.tool_positions("ur5-table", circle(), [0.0]),  # type: ignore[arg-type]
        mf.ConfigError,
        r"model: expected a Config or a plant's configuration, got str",
    ),
    Case(
        "inverse-kinematics-fewer-times-than-points",
        lambda: toolpath.inverse_kinematics(
            ur5(), toolpath.tool_positions(ur5(), circle(), [0.0, 0.5, 1.0]), times=[0.0]
        ),
        mf.InputError,
        r"times: needs 3 finite times \(s\), one per target, got an array of shape \(1,\)$",
    ),
    Case(
        "simulator-set-complex",
        simulator_set("controller.rho", [1j]),
        mf.ConfigError,
        r"controller.rho\[0\]: expected a number, a string or a list, got 1j \(complex\)$",
    ),
    Case(
        "simulator-set-object",
        simulator_set("controller.rho", object()),
        mf.ConfigError,
        r"controller.rho: expected a number, a string or a list, got <object object",
    ),
    Case(
        "controller-advance-period-a-string",
        lambda: advanced("x"),
        mf.InputError,
        r"period: expected a number, got str$",
    ),
    Case(
        "controller-rates-time-an-object",
        lambda: controller().rates(object(), Q, QD, LAM),  # type: ignore[arg-type]
        mf.InputError,
        r"t: expected a number, got object$",
    ),
    Case(
        "controller-torque-time-a-string",
        lambda: controller().torque("0", Q, QD, LAM),  # type: ignore[arg-type]
        mf.InputError,
        r"t: expected a number, got str$",
    ),
    Case(
        "scenario-name-not-a-string",
        lambda: mf.scenario(3),  # type: ignore[arg-type]
        mf.ConfigError,
        r"scenario: expected a scenario name \(a string\), got 3; known: ",
    ),
    Case(
        "result-from-ragged-arrays",
        lambda: mf.Result.from_arrays({"t": [0.0, 1.0], "q": [[1.0], [1.0, 2.0]]}),
        mf.InputError,
        r"arrays: q: a ragged or unreadable array, expected real numbers$",
    ),
    Case(
        "result-from-no-dict",
        lambda: mf.Result.from_arrays(None),  # type: ignore[arg-type]
        mf.InputError,
        r"arrays: expected a dict of signal names to arrays, got NoneType$",
    ),
    Case(
        "realtime-clock-not-a-clock",
        lambda: realtime(mf.Simulator(paper()), 1000.0, 0.01, clock=(1, 2)),  # type: ignore[arg-type]
        mf.ConfigError,
        r"clock: \(1, 2\): expected a clock, with now\(\) \(s\) and sleep\(seconds\)$",
    ),
    Case(
        "realtime-rate-not-the-control-rate",
        lambda: realtime(mf.Simulator(paper()), 777.0, 0.01),
        mf.ConfigError,
        r"rate: 777 Hz: the simulator steps one control period, 0.001 s, a step \(1000 Hz\); "
        r"pace it at that rate or build it with control_period = 1/rate$",
    ),
    Case(
        "realtime-past-the-duration",
        lambda: realtime(mf.Simulator(paper().replace(duration=0.01)), 1000.0, 1.0),
        mf.ConfigError,
        r"duration: 1 s at 1000 Hz is 1000 steps; the simulator has 10 of its 10 left "
        r"\(its configured duration, 0.01 s\)$",
    ),
]

SEVEN_JOINT = Path(__file__).resolve().parent / "data" / "seven_joint.urdf"
"""A small tree (a branch off the shoulder): its joints' order in q is not the file's."""


def seven_joint(surface_gap: float = 0.0, **plant: Any) -> mf.Config:
    """The seven-joint tree's tool_tip on the plane through it (raised by
    ``surface_gap``, m), under computed torque."""
    from motionforce import _core

    q0 = [0.1, -0.6, 0.3, -1.2, 0.2, 0.9, 0.4]
    z = float(_core.RigidBodyModel(str(SEVEN_JOINT), "tool_tip").tip_position(q0)[2])
    base = paper()
    robot = mf.UrdfRobot(
        path=str(SEVEN_JOINT),
        tip="tool_tip",
        surface={"kind": "plane", "offset": z + surface_gap},
        q0=q0,
        qdot0=[0.0] * 7,
    )
    robot = dataclasses.replace(robot, **plant)
    ctrl = dataclasses.replace(
        base.controller, law="computed-torque", K=np.eye(7).tolist(), rho=[5.0] * 6
    )
    ref = dataclasses.replace(
        base.reference, amplitude=[0.0] * 6, omega=[1.0] * 6, phase=[0.0] * 6, offset=[0.0] * 6
    )
    return base.replace(plant=robot, controller=ctrl, reference=ref, duration=0.01)


SEVEN_NAMES = ["shoulder_yaw", "shoulder_pitch", "elbow", "forearm_slide", "wrist"]
SEVEN_NAMES += ["z_branch_slide", "z_branch_twist"]
SEVEN_Q0 = dict(zip(SEVEN_NAMES, [0.1, -0.6, 0.3, -1.2, 0.2, 0.9, 0.4], strict=True))

URDF_CASES = [
    Case(
        "urdf-q0-unknown-joint",
        lambda: seven_joint(q0={**SEVEN_Q0, "knee": 0.0}).validate(),
        mf.ConfigError,
        r'plant\.q0\.knee: "knee" is not a moving joint of the robot '
        r"\(moving joints, in the order of q: shoulder_yaw, ",
    ),
    Case(
        "urdf-q0-missing-joint",
        lambda: seven_joint(q0={k: v for k, v in SEVEN_Q0.items() if k != "wrist"}).validate(),
        mf.ConfigError,
        r'plant\.q0: the table gives no value for joint "wrist"',
    ),
    Case(
        "urdf-q0-locked-joint",
        lambda: seven_joint(locked={"wrist": 0.0}, q0=SEVEN_Q0, qdot0=[0.0] * 6).validate(),
        mf.ConfigError,
        r'plant\.q0\.wrist: "wrist" is a locked joint',
    ),
    Case(
        "urdf-qdot0-twice",
        lambda: _core.validate(
            seven_joint(qdot0={"wrist": 0.0})
            .to_json()
            .replace('{"wrist": 0.0}', '{"wrist": 0.0, "wrist": 0.0}')
        ),
        mf.ConfigError,
        r'plant\.qdot0\.wrist: joint "wrist" is given twice',
    ),
    Case(
        "urdf-tip-far-off",
        lambda: seven_joint(surface_gap=0.5).validate(),
        mf.ConfigError,
        r"plant\.q0: the tip is 0\.5 m off the surface",
    ),
]


TWO_WHEELS = Path(__file__).resolve().parent / "data" / "two_wheels.urdf"


def two_wheels(**base: Any) -> Any:
    """``validate`` of a box on two wheels (tests/data/two_wheels.urdf), the base's
    keys ``base`` changed, the plant's keys (``surface``, ``qdot0``, ``tip``, ...)
    given as ``plant_surface``, ``plant_qdot0``, ``plant_tip``."""
    surface = base.pop("plant_surface", None)
    qdot0 = base.pop("plant_qdot0", [0.0] * 8)
    arm = {k[6:]: base.pop(k) for k in list(base) if k.startswith("plant_")}
    keys = {"kind": "differential-drive", "left": "wheel_left", "right": "wheel_right", **base}
    robot = mf.UrdfRobot(path=str(TWO_WHEELS), base=keys, q0=[0.0] * 8, qdot0=qdot0, **arm)
    if surface is not None:
        robot = dataclasses.replace(robot, surface=surface)
    return lambda: mf.Config(plant=robot).validate()


BASE_CASES = [
    Case(
        "base-wheel-prismatic",
        two_wheels(left="lift"),
        mf.ConfigError,
        r'plant\.base\.left: "lift" is prismatic; a wheel turns on a continuous or revolute joint',
    ),
    Case(
        "base-wheel-fixed",
        two_wheels(right="caster_joint"),
        mf.ConfigError,
        r'plant\.base\.right: "caster_joint" is a fixed joint; a wheel turns on a continuous',
    ),
    Case(
        "base-wheel-unknown",
        two_wheels(right="wheel_middle"),
        mf.ConfigError,
        r'plant\.base\.right: "wheel_middle" is not a joint of the robot \(moving joints: '
        r"lift, arm, tilted_wheel, wheel_left, wheel_right\)$",
    ),
    Case(
        "base-wheel-axes-not-parallel",
        two_wheels(right="tilted_wheel"),
        mf.ConfigError,
        r"plant\.base\.right: the wheel axes are not parallel: left \[0, 1, 0\], right \[0\.0995",
    ),
    Case(
        "base-radius-not-positive",
        two_wheels(radius=0.0),
        mf.ConfigError,
        r"plant\.base\.radius: 0: must be finite and > 0",
    ),
    Case(
        "base-track-not-positive",
        two_wheels(track=-0.4),
        mf.ConfigError,
        r"plant\.base\.track: -0\.4: must be finite and > 0",
    ),
    Case(
        "base-surface-without-a-tip",
        two_wheels(plant_surface={"kind": "plane", "offset": 0.5}),
        mf.ConfigError,
        r"plant\.surface: a robot on a differential-drive base holds a surface with its tip: "
        r"name plant\.tip \(or leave plant\.surface out for the base alone\)",
    ),
    Case(
        "base-surface-out-of-reach",
        two_wheels(
            plant_surface={"kind": "sphere", "center": [5.0, 0.0, 0.4], "radius": 0.1},
            plant_tip="arm_link",
            plant_point=[0.4, 0.0, 0.0],
            plant_dependent=["arm"],
        ),
        mf.ConfigError,
        r"plant\.surface: out of the arm's reach with the base where plant\.q0 puts it: the tip "
        r"is 4\.5 m off the surface there, and Newton on the dependent joints \(arm\) comes no "
        r"closer than 4\.5 m; move the base \(plant\.q0\) or the surface",
    ),
    Case(
        "base-qdot0-slips",
        two_wheels(plant_qdot0=[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        mf.ConfigError,
        r"plant\.qdot0: makes the wheels slip: J q0' = 1 ",
    ),
]


def ur5_with(**changes: Any) -> Any:
    """``validate`` of ur5-table with the dotted ``changes`` (``plant__payload``)."""
    cfg = ur5()
    for key, value in changes.items():
        cfg = cfg.with_value(key.replace("__", "."), value)
    return cfg.validate


def scenario_with(name: str, **changes: Any) -> Any:
    """A short run of the scenario ``name`` with the dotted ``changes``
    (``plant__m``)."""
    cfg = mf.scenario(name)
    cfg = cfg.replace(duration=10 * cfg.dt)
    for key, value in changes.items():
        cfg = cfg.with_value(key.replace("__", "."), value)
    return lambda: mf.simulate(cfg)


def bridge_with_timestep(timestep: float) -> Any:
    """A MuJoCo bridge of the paper's arm (control period 1 ms) on a model whose
    ``opt.timestep`` the caller changed to ``timestep`` (s)."""
    from motionforce import mujoco as mfm

    cfg = paper().replace(mode="sampled", duration=0.01)
    model = mfm.model_for(cfg, timestep=1e-4)
    model.opt.timestep = timestep
    return mfm.Bridge(model, cfg)


def surface_study(low: float, high: float) -> Any:
    """A study of ur5-table drawing its plane's offset (m) from ``low`` to ``high``."""
    spec = {
        "base": "ur5-table",
        "runs": 2,
        "overrides": {"duration": 0.01},
        "params": {"plant.surface.offset": {"dist": "uniform", "low": low, "high": high}},
    }
    return lambda: mf.study(spec)


# Extreme finite values: the error names the key written, never a derived quantity
# (D, the step count, the tip's distance), and its numbers do not overflow.
KEY_CASES = [
    Case(
        "K-huge-negative-entry",
        config(controller__K=[[-1e300, 0.0], [0.0, 1.0]]),
        mf.ConfigError,
        r"controller\.K: not positive definite \(eigenvalue -1e300\)",
    ),
    Case(
        "two-link-first-link-huge",
        config(plant__l1=1e300),
        mf.ConfigError,
        r"plant\.r: 1\.414\d*: the circle is out of reach or at full stretch "
        r"\(cos q2\* = -5e299\); the constraint needs \|l1 - l2\| < r < l1 \+ l2 "
        r"\(l1 = 1e300, l2 = 1\)",
    ),
    Case(
        "dt-too-fine-for-the-duration",
        config(dt=1e-300),
        mf.ConfigError,
        r"dt: 1e-300 s: duration / dt = 3e301 steps, more than the 1e15 a run may take "
        r"\(duration = 30 s, dt = 1e-300 s\)",
    ),
    Case(
        "dt-longer-than-the-duration",
        config(dt=1e300),
        mf.ConfigError,
        r"dt: 1e300 s: longer than duration \(duration = 30 s, dt = 1e300 s\)",
    ),
    Case(
        "duration-shorter-than-a-step",
        config(duration=1e-300),
        mf.ConfigError,
        r"duration: 1e-300 s: shorter than one step of dt",
    ),
    Case(
        "duration-of-too-many-steps",
        config(duration=1e300),
        mf.ConfigError,
        r"duration: 1e300 s: duration / dt = 1e304 steps, more than the 1e15",
    ),
    Case(
        "control-period-of-too-many-substeps",
        config(mode="sampled", duration=1e300, control_period=1e300),
        mf.ConfigError,
        r"control_period: 1e300 s: control_period / dt = 1e304 substeps, more than the 1e15",
    ),
    Case(
        "urdf-payload-too-heavy",
        ur5_with(plant__payload=1e300),
        mf.ConfigError,
        r"plant\.payload: 1e300 kg: with it, D is not positive definite at q = .*; without it, "
        r"the robot passes: the payload's inertia swamps the robot's",
    ),
    Case(
        "urdf-plane-far-away",
        ur5_with(plant__surface__offset=1e300),
        mf.ConfigError,
        r"plant\.q0: the tip is 1e300 m off the surface",
    ),
    Case(
        "urdf-plane-far-below",
        ur5_with(plant__surface__offset=-1e300),
        mf.ConfigError,
        r"plant\.q0: the tip is 1e300 m off the surface",
    ),
    Case(
        "urdf-sphere-centre-far-away",
        ur5_with(plant__surface={"kind": "sphere", "center": [1e200, 0.0, 0.0], "radius": 1.0}),
        mf.ConfigError,
        r"plant\.q0: the tip is 1e200 m off the surface",
    ),
    Case(
        "urdf-sphere-huge",
        ur5_with(plant__surface={"kind": "sphere", "center": [0.0, 0.0, 0.0], "radius": 1e300}),
        mf.ConfigError,
        r"plant\.q0: the tip is 1e300 m off the surface",
    ),
    Case(
        "urdf-tip-point-far-out",
        ur5_with(plant__point=[1e300, 0.0, 0.0]),
        mf.ConfigError,
        r"plant\.q0: the tip is 7\.963e296 m off the surface",
    ),
    Case(
        "mujoco-timestep-longer-than-the-period",
        lambda: bridge_with_timestep(1e10),
        mf.InputError,
        r"model\.opt\.timestep: 1e\+10 s is longer than the control period 0\.001 s",
    ),
    Case(
        "study-draws-the-surface-off-the-tip",
        surface_study(0.5, 0.9),
        mf.ConfigError,
        r"params\.plant\.surface\.offset: every value tried \(0\.7, 0\.5, 0\.9\) fails, where "
        r"the study's base passes: plant\.q0: the tip is 0\.3996 m off the surface",
    ),
    Case(
        "trolley-mass-huge",
        scenario_with("paper-nonholonomic", plant__m=1e300),
        mf.ConfigError,
        r"plant\.m: 1e300: out of scale: with it the run fails at its start \(\[D W, -J\^T "
        r"\(1 \+ K_lambda\)\] is singular at t = 0 s\); with plant\.m = 1 it does not",
    ),
    Case(
        "trolley-inertia-tiny",
        scenario_with("paper-nonholonomic", plant__inertia=1e-300),
        mf.ConfigError,
        r"plant\.inertia: 1e-300: out of scale: with it the run fails at its start",
    ),
    Case(
        "knife-edge-mass-tiny",
        scenario_with("knife-edge", plant__m=1e-300),
        mf.ConfigError,
        r"plant\.m: 1e-300: out of scale: with it the run fails at its start",
    ),
    Case(
        "cart-inertia-huge",
        scenario_with("cart-on-rail", plant__inertia=1e300),
        mf.ConfigError,
        r"plant\.inertia: 1e300: out of scale: with it the run fails at its start",
    ),
    Case(
        "nlink-first-mass-huge",
        scenario_with("n-link-wall", plant__masses=[1e300, 1.0, 1.0, 1.0]),
        mf.ConfigError,
        r"plant\.masses\[0\]: 1e300: out of scale: with it the run fails at its start",
    ),
    Case(
        "K-lambda-huge",
        scenario_with("cart-on-rail", controller__K_lambda=[1e300]),
        mf.ConfigError,
        r"controller\.K_lambda\[0\]: 1e300: out of scale: with it the run fails at its start "
        r"\(\[D W, -J\^T \(1 \+ K_lambda\)\] is singular at t = 0 s\)",
    ),
    Case(
        "trolley-wheel-radius-huge",
        scenario_with("paper-nonholonomic", plant__wheel_radius=1e300),
        mf.ConfigError,
        r"plant\.wheel_radius: 1e300: out of scale: with it the run fails at its start "
        r"\(H\^T B is singular at t = 0 s\)",
    ),
    Case(
        "trolley-half-width-tiny",
        scenario_with("paper-nonholonomic", plant__half_width=1e-300),
        mf.ConfigError,
        r"plant\.half_width: 1e-300: out of scale: with it the run fails at its start",
    ),
    Case(
        "gain-huge-overflows",
        config(controller__rho=[1e300]),
        mf.ConfigError,
        r"controller\.rho\[0\]: 1e300: out of scale: with it the run fails at its start "
        r"\(run diverged at t = ",
    ),
    Case(
        "controller-wheel-radius-huge",
        lambda: mf.StandaloneController(
            mf.scenario("paper-nonholonomic").with_value("plant.wheel_radius", 1e300)
        ),
        mf.ConfigError,
        r"plant\.wheel_radius: 1e300: out of scale: with it the controller's torque at the "
        r"configured initial state fails \(H\^T B is singular",
    ),
    Case(
        "initial-state-beyond-max-state",
        scenario_with("paper-nonholonomic", plant__q0=[1e300, 4.0, 0.785]),
        mf.ConfigError,
        r"plant\.q0: gives the initial state 1e300, beyond max_state = 1000000: a run stops as "
        r"diverged where a state component exceeds it",
    ),
    Case(
        "c-hat0-beyond-max-state",
        config(controller__c_hat0=[1e300, 0.0, 0.0, 0.0, 0.0]),
        mf.ConfigError,
        r"controller\.c_hat0: gives the initial state 1e300, beyond max_state",
    ),
]

CASES = (
    CONFIG_CASES
    + TOML_CASES
    + CLI_CASES
    + BOUNDS_CASES
    + ARRAY_CASES
    + FILE_CASES
    + STUDY_CASES
    + RUNTIME_CASES
    + URDF_CASES
    + BASE_CASES
    + KEY_CASES
)


def test_there_are_at_least_thirty_cases():
    assert len(CASES) >= 30
    assert len({c.id for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", [c for c in CASES if c.exc is not int], ids=lambda c: c.id)
def test_bad_input_raises_its_class_and_message(case):
    with pytest.raises(case.exc) as info:
        case.run()
    err = info.value
    assert isinstance(err, mf.MotionForceError)
    if isinstance(err, (mf.ConfigError, mf.InputError)):
        assert isinstance(err, ValueError)
    assert re.match(case.message, str(err)), f"{err!s} !~ {case.message}"


@pytest.mark.parametrize("case", [c for c in CASES if c.exc is int], ids=lambda c: c.id)
def test_bad_command_line_prints_one_line_and_exits_2(case, capsys, tmp_path):
    run = case.run
    if run is None:
        path = tmp_path / "bad.toml"
        path.write_text('[controller]\nlaw = "robust"\nK = [[1.0, 0.0], [0.0, -1.0]]\n')
        run = lambda: main(["run", str(path)])  # noqa: E731
    assert run() == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and re.match(case.message, lines[0]), lines


def test_debug_shows_the_traceback():
    with pytest.raises(mf.ConfigError):
        main(["--debug", "run", "paper-holonomic", "--set", "dt=-1"])


def test_the_docs_list_every_case():
    page = (Path(__file__).resolve().parents[1] / "docs" / "errors.md").read_text()
    missing = [c.id for c in CASES if f"`{c.id}`" not in page]
    assert not missing, missing
