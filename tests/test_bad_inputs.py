"""Every bad input gets a clear error: one table of cases across configuration,
TOML, the command line, and arrays passed to the Simulator and controllers.
Each case names the exception class and the start of the message it must
raise. The README lists the cases (a test below keeps the two in step)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import motionforce as mf
from motionforce.cli import main


@dataclass
class Case:
    id: str
    run: Any  # a callable that must raise, or return a CLI exit code
    exc: type
    message: str  # a regular expression the message must match from its start


def paper():
    return mf.scenario("paper-holonomic")


def config(**changes):
    cfg = paper()
    for key, value in changes.items():
        cfg = cfg.with_value(key.replace("__", "."), value)
    return lambda: mf.simulate(cfg)


def toml(text):
    return lambda: mf.Config.from_toml(text, "bad.toml")


def controller():
    return mf.StandaloneController(paper())


Q, QD, LAM = np.array([1.0, np.pi / 2]), np.zeros(2), np.array([8.0])


def update(q=Q, qdot=QD, lam=LAM, t=0.0, **kw):
    return lambda: controller().update(t, q, qdot, lam, **kw)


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
    Case("toml-syntax", toml("dt = [1\n"), mf.ConfigError, r"toml: bad.toml: "),
    Case(
        "toml-bool-for-number",
        toml("duration = true\n"),
        mf.ConfigError,
        r"duration: expected a number, got True",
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
FILE_CASES: list[Case] = []

# Robustness studies: the spec, its draws, its table (study.py).
STUDY_CASES: list[Case] = []

# What a valid run can reach at run time: memory, limits, non-finite outputs (the core).
RUNTIME_CASES: list[Case] = []

CASES = (
    CONFIG_CASES + TOML_CASES + CLI_CASES + ARRAY_CASES + FILE_CASES + STUDY_CASES + RUNTIME_CASES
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


def test_readme_lists_every_case():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    missing = [c.id for c in CASES if f"`{c.id}`" not in readme]
    assert not missing, missing
