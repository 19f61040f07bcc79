"""Junk of many kinds fed to each argument of each public callable: only the
library's own errors (MotionForceError and its subclasses) may come out, never a
bare ValueError, TypeError, IndexError or AttributeError. Each case keeps every
other argument valid, so that the junk is what is judged."""

from __future__ import annotations

import atexit
import math
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import motionforce as mf
from motionforce import toolpath
from motionforce.realtime import realtime

# -- junk ------------------------------------------------------------------------

_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -1.0, 1e308, 10**400]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.complex_numbers(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.binary(max_size=4),
    st.builds(object),
    st.sampled_from([np.float64(math.nan), np.complex128(1j), np.bool_(True), np.int64(3)]),
    st.sampled_from([type, print, Ellipsis, NotImplemented, slice(1), range(3), {1, 2}]),
)
"""Single values of every kind a user might pass by mistake."""

_arrays = st.one_of(
    st.sampled_from(
        [
            np.array([1j, 2.0, 3.0]),
            np.array(["a", "b", "c"]),
            np.array([1.0, math.nan, 0.0]),
            np.array([[1.0, 2.0, 3.0]] * 2).T,
            np.zeros((0,)),
            np.zeros((2, 0)),
            np.array([None, 1.0, 2.0], dtype=object),
            np.array([True, False, True]),
            np.float64(1.0),
        ]
    ),
    st.lists(_scalars, max_size=4),
)

JUNK = st.one_of(
    _scalars,
    _arrays,
    st.lists(st.lists(st.floats(allow_nan=False, width=32), max_size=3), max_size=3),  # ragged
    st.dictionaries(st.text(max_size=4), _scalars, max_size=3),
    st.tuples(_scalars, _scalars, _scalars),
)
"""Anything: scalars, arrays of the wrong dtype or shape, ragged lists, tables."""

SETTINGS = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=list(HealthCheck),
)

# -- the callables and their valid arguments --------------------------------------

Z = 0.3003781076089552  # the table's height in ur5-table (m)


def paper() -> mf.Config:
    return mf.scenario("paper-holonomic").replace(duration=0.01)


def _ur5() -> mf.Config:
    return mf.scenario("ur5-table")


@dataclass
class Call:
    id: str
    fn: Callable[..., Any]
    args: dict[str, Any]
    """The valid arguments, by name (passed by keyword)."""


CIRCLE = {"center": [0.53, 0.11, Z], "radius": 0.05, "frequency": 0.5, "phase": 0.0, "ramp": 0.0}


def _circle() -> toolpath.Circle:
    return toolpath.Circle(**CIRCLE)


def _controller_call(method: str) -> Callable[..., Any]:
    def call(**kw: Any) -> Any:
        ctrl = mf.StandaloneController(paper())
        if method == "advance":
            ctrl.torque(0.0, [1.0, math.pi / 2], [0.0, 0.0], [8.0])
        return getattr(ctrl, method)(**kw)

    return call


def _simulator_call(method: str) -> Callable[..., Any]:
    def call(**kw: Any) -> Any:
        return getattr(mf.Simulator(paper()), method)(**kw)

    return call


def _attribute(owner: Callable[[], Any], name: str) -> Callable[..., Any]:
    def call(value: Any) -> None:
        setattr(owner(), name, value)

    return call


def _result_call(method: str) -> Callable[..., Any]:
    result = mf.simulate(paper())

    def call(**kw: Any) -> Any:
        return getattr(result, method)(**kw)

    return call


OUT = Path(tempfile.mkdtemp(prefix="motionforce-junk-"))
"""A folder for the files the valid calls write (removed at exit)."""
atexit.register(shutil.rmtree, OUT, ignore_errors=True)
SCENARIO = Path(mf.__file__).parent / "scenarios" / "paper-holonomic.toml"
RESULT = mf.simulate(paper()).save(OUT / "result.npz")
STUDY_FILE = OUT / "study.toml"
STUDY_FILE.write_text("runs = 2\n[overrides]\nduration = 0.01\n")

STATE = {"t": 0.0, "q": [1.0, math.pi / 2], "qdot": [0.0, 0.0], "lam": [8.0]}
SMALL_STUDY = {
    "runs": 2,
    "overrides": {"duration": 0.01},
    "params": {"plant.m1": {"dist": "uniform", "low": 0.9, "high": 1.1}},
}

CALLS = [
    Call("Circle", toolpath.Circle, dict(CIRCLE, normal=[0.0, 0.0, 1.0])),
    Call("Line", toolpath.Line, {"start": [0.5, 0.1, Z], "end": [0.5, 0.2, Z], "duration": 1.0}),
    Call("Points", toolpath.Points, {"times": [0.0, 1.0], "points": [[0.5, 0.1, Z]] * 2}),
    Call("Circle.angle", lambda t: _circle().angle(t), {"t": [0.0, 0.1]}),
    Call(
        "Circle.positions",
        lambda t, normal: _circle().positions(t, normal),
        {"t": [0.0, 0.1], "normal": [0.0, 0.0, 1.0]},
    ),
    Call(
        "tool_positions",
        toolpath.tool_positions,
        {"model": _ur5(), "path": _circle(), "times": [0.0, 0.01]},
    ),
    Call(
        "tool_path_reference",
        toolpath.tool_path_reference,
        {
            "model": _ur5(),
            "path": _circle(),
            "times": [0.0, 0.01],
            "lambda_d": [10.0],
            "rest": _ur5().plant.q0,
        },
    ),
    Call(
        "inverse_kinematics",
        toolpath.inverse_kinematics,
        {
            "model": _ur5(),
            "targets": [[0.58, 0.11, Z]],
            "times": [0.0],
            "rest": _ur5().plant.q0,
        },
    ),
    Call(
        "complete",
        toolpath.complete,
        {"model": _ur5(), "q1": [_ur5().reference.values[0]], "tol": 1e-12},
    ),
    Call(
        "Line.positions",
        lambda t, normal: toolpath.Line([0.5, 0.1, Z], [0.5, 0.2, Z], 1.0).positions(t, normal),
        {"t": [0.0, 0.1], "normal": [0.0, 0.0, 1.0]},
    ),
    Call(
        "Points.positions",
        lambda t, normal: toolpath.Points([0.0, 0.1], [[0.5, 0.1, Z]] * 2).positions(t, normal),
        {"t": [0.0, 0.1], "normal": [0.0, 0.0, 1.0]},
    ),
    Call("scenario", mf.scenario, {"name": "paper-holonomic"}),
    Call("simulate", mf.simulate, {"config": paper(), "progress": False}),
    Call(
        "simulate_many",
        mf.simulate_many,
        {"configs": [paper()], "threads": 1, "errors": "raise", "progress": False},
    ),
    Call("Simulator", mf.Simulator, {"config": paper()}),
    Call("Simulator.set", _simulator_call("set"), {"key": "controller.rho", "value": [5.0]}),
    Call("Simulator.step", _simulator_call("step"), {"n": 1}),
    Call(
        "Simulator.set_reference",
        _simulator_call("set_reference"),
        {"reference": paper().reference},
    ),
    Call("Simulator.reconfigure", _simulator_call("reconfigure"), {"config": paper().to_json()}),
    Call(
        "Simulator.set_value",
        _simulator_call("set_value"),
        {"key": "controller.rho", "value": [5.0]},
    ),
    Call("StandaloneController", mf.StandaloneController, {"config": paper()}),
    Call("StandaloneController.update", _controller_call("update"), dict(STATE, period=1e-3)),
    Call("StandaloneController.torque", _controller_call("torque"), STATE),
    Call("StandaloneController.rates", _controller_call("rates"), STATE),
    Call("StandaloneController.advance", _controller_call("advance"), {"period": 1e-3}),
    Call(
        "StandaloneController.set",
        _controller_call("set"),
        {"key": "controller.rho", "value": [5.0]},
    ),
    Call(
        "StandaloneController.reconfigure",
        _controller_call("reconfigure"),
        {"config": paper().to_json()},
    ),
    Call(
        "StandaloneController.c_hat",
        _attribute(lambda: mf.StandaloneController(paper()), "c_hat"),
        {"value": [0.0] * 5},
    ),
    Call(
        "StandaloneController.e_int",
        _attribute(lambda: mf.StandaloneController(paper()), "e_int"),
        {"value": [0.0]},
    ),
    Call(
        "realtime",
        lambda rate, duration, clock, progress: realtime(
            mf.Simulator(paper()), rate, duration, clock, progress
        ),
        {"rate": 1000.0, "duration": 0.002, "clock": None, "progress": False},
    ),
    Call(
        "Config.with_value",
        lambda key, value: paper().with_value(key, value),
        {"key": "dt", "value": 1e-4},
    ),
    Call("Config.replace", lambda dt: paper().replace(dt=dt).validate(), {"dt": 1e-4}),
    Call(
        "Config-then-simulate",
        lambda duration, mode: mf.simulate(mf.Config(duration=duration, mode=mode)),
        {"duration": 0.01, "mode": "continuous"},
    ),
    Call(
        "Controller-then-simulate",
        lambda K, rho: mf.simulate(paper().replace(controller=mf.Controller(K=K, rho=rho))),
        {"K": [[1.0, 0.0], [0.0, 1.0]], "rho": [5.0]},
    ),
    Call(
        "TwoLinkCircle-then-simulate",
        lambda m1, q0: mf.simulate(paper().replace(plant=mf.TwoLinkCircle(m1=m1, q0=q0))),
        {"m1": 1.0, "q0": [1.0, math.pi / 2]},
    ),
    Call(
        "Reference-then-simulate",
        lambda lambda_d: mf.simulate(paper().replace(reference=mf.Reference(lambda_d=lambda_d))),
        {"lambda_d": [10.0]},
    ),
    Call("Config.from_dict", mf.Config.from_dict, {"data": {"duration": 1.0}}),
    Call("Config.from_toml", mf.Config.from_toml, {"text": "duration = 1.0", "source": "x"}),
    Call(
        "Result.from_arrays",
        mf.Result.from_arrays,
        {"arrays": {"t": [0.0, 0.1], "q": [[1.0, 2.0]] * 2}, "config": None},
    ),
    Call("Result.max_abs", _result_call("max_abs"), {"signal": "e", "t0": 0.0, "t1": 0.01}),
    Call("Result.window", _result_call("window"), {"t0": 0.0, "t1": 0.01}),
    Call("Config.load", mf.Config.load, {"path": SCENARIO}),
    Call("Config.save", lambda path: paper().save(path), {"path": OUT / "c.toml"}),
    Call("Result.load", mf.Result.load, {"path": RESULT}),
    Call("Result.save", _result_call("save"), {"path": OUT / "r.npz"}),
    Call("Study.from_dict", mf.Study.from_dict, {"data": SMALL_STUDY}),
    Call("Study.load", mf.Study.load, {"path": STUDY_FILE}),
    Call(
        "Study-then-study",
        lambda runs, seed, windows: mf.study(
            mf.Study(base=paper(), runs=runs, seed=seed, windows=windows)
        ),
        {"runs": 2, "seed": 0, "windows": [(0.0, 0.01)]},
    ),
    Call(
        "StudyResult.save", lambda path: mf.study(SMALL_STUDY).save(path), {"path": OUT / "s.csv"}
    ),
    Call(
        "study",
        mf.study,
        {"spec": SMALL_STUDY, "executor": None, "progress": False, "in_flight": None},
    ),
]

CASES = [(c, name) for c in CALLS for name in c.args]


@pytest.fixture(autouse=True, scope="module")
def _in_the_scratch_folder():
    """Junk that names a file writes it here, not in the working directory."""
    here = Path.cwd()
    os.chdir(OUT)
    yield
    os.chdir(here)


def test_the_valid_arguments_are_valid():
    for call in CALLS:
        call.fn(**call.args)


@pytest.mark.parametrize(("call", "argument"), CASES, ids=[f"{c.id}-{a}" for c, a in CASES])
@SETTINGS
@given(junk=JUNK)
def test_junk_raises_only_the_librarys_errors(call, argument, junk):
    args = dict(call.args, **{argument: junk})
    try:
        call.fn(**args)
    except mf.MotionForceError:
        pass
