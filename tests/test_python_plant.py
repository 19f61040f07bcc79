"""Plants written in Python: the same controllers, loops and results as the
built-in plants, and clear errors from their callbacks."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf
from motionforce.result import SIGNALS

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import python_plants  # noqa: E402

sys.path.pop(0)


@pytest.mark.parametrize(
    "name,plant,tol",
    [
        # at the scenario's dt = 2e-5 the rounding of the Python plant's numpy
        # arithmetic grows to 1.0e-9 N m in tau near t = 0.124 s, where the robust
        # term's gain peaks
        ("paper-nonholonomic", python_plants.trolley_plant(), 2e-12),
        ("paper-holonomic", python_plants.arm_plant(), 1e-13),
    ],
)
@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_python_plants_match_the_built_in_ones(name, plant, tol, mode):
    builtin = mf.scenario(name).replace(duration=2.0, mode=mode, record_every=20)
    a = mf.simulate(builtin)
    b = mf.simulate(builtin.replace(plant=plant))
    for signal in ("q", "qdot", "tau", "lam", "e", "V"):
        np.testing.assert_allclose(
            getattr(b, signal), getattr(a, signal), rtol=0, atol=tol * 1e3, err_msg=signal
        )
    assert np.max(np.abs(b.q - a.q)) < tol * 1e2
    assert np.max(b.residual) < 1e-12


def test_finite_differences_of_H_match_the_given_derivative():
    plant = python_plants.trolley_plant()
    exact = dataclasses.replace(
        plant,
        Hdot=lambda q, qd: np.array([[-qd[2] / np.cos(q[2]) ** 2, 0.0], [0.0, 0.0], [0.0, 0.0]]),
    )
    cfg = mf.scenario("paper-nonholonomic").replace(duration=2.0)
    a = mf.simulate(cfg.replace(plant=plant))
    b = mf.simulate(cfg.replace(plant=exact))
    assert np.max(np.abs(a.q - b.q)) < 1e-8


def test_python_plant_steps_and_drives_a_standalone_controller():
    cfg = mf.scenario("paper-holonomic").replace(
        duration=0.2, mode="sampled", plant=python_plants.arm_plant()
    )
    sim = mf.Simulator(cfg)
    ctrl = mf.StandaloneController(cfg)
    for _ in range(sim.total_steps):
        tau = ctrl.update(sim.t, sim.q, sim.qdot, sim.lam)
        sim.step()
        assert np.array_equal(tau, sim.tau)
    batch = mf.simulate(cfg)
    stepped = sim.result()
    for k in SIGNALS:
        assert np.array_equal(getattr(batch, k), getattr(stepped, k), equal_nan=True), k
    # live changes work with Python plants too
    a, b = mf.Simulator(cfg), mf.Simulator(cfg)
    a.step(50)
    b.step(50)
    b.set("controller.K_I", [5.0])
    a.step()
    b.step()
    assert not np.array_equal(a.tau, b.tau)
    many = mf.simulate_many([cfg, mf.scenario("paper-holonomic").replace(duration=0.2)])
    assert np.array_equal(many[0].q, batch.q)


class Boom(RuntimeError):
    pass


def test_an_exception_in_a_callback_reaches_the_caller_with_the_time():
    calls = {"n": 0}
    base = python_plants.arm_plant()

    def G(q):
        calls["n"] += 1
        if calls["n"] > 400:
            raise Boom("sensor model broke")
        return base.G(q)

    cfg = mf.scenario("paper-holonomic").replace(
        duration=1.0, record_every=1, plant=dataclasses.replace(base, G=G)
    )
    with pytest.raises(Boom, match="sensor model broke") as info:
        mf.simulate(cfg)
    err = info.value
    assert 0 < err.t < 1.0
    assert any("raised by the plant's G(q) at t = " in n for n in err.__notes__)
    assert isinstance(err.partial, mf.Result) and len(err.partial) > 10
    assert err.partial.t[-1] <= err.t


def failing_after(calls):
    count = {"n": 0}
    base = python_plants.arm_plant()

    def G(q):
        count["n"] += 1
        if count["n"] > calls:
            raise Boom("late failure")
        return base.G(q)

    return dataclasses.replace(base, G=G)


def test_a_callback_exception_in_simulate_many_is_that_runs_result():
    ok = mf.scenario("paper-holonomic").replace(duration=0.5)
    bad = ok.replace(plant=failing_after(300))
    out = mf.simulate_many([ok, bad, ok], errors="return")
    assert isinstance(out[0], mf.Result) and isinstance(out[2], mf.Result)
    assert isinstance(out[1], Boom) and 0 < out[1].t < 0.5
    assert isinstance(out[1].partial, mf.Result) and out[1].partial.config is bad
    with pytest.raises(Boom):
        mf.simulate_many([ok, ok.replace(plant=failing_after(300))])


def test_a_callback_exception_while_stepping_keeps_the_state():
    cfg = mf.scenario("paper-holonomic").replace(
        duration=1.0, mode="sampled", plant=failing_after(100)
    )
    sim = mf.Simulator(cfg)
    with pytest.raises(Boom) as info:
        sim.step(1000)
    assert info.value.t == pytest.approx(sim.t, abs=1e-3)
    # the state stays at the last good step; what was recorded up to it comes
    # with the exception, ending at that step
    partial = info.value.partial
    assert isinstance(partial, dict) or isinstance(partial, mf.Result)
    t = partial["t"] if isinstance(partial, dict) else partial.t
    assert 0 < sim.steps_taken < 1000 and t[-1] == sim.t


@pytest.mark.parametrize(
    "field,value,message",
    [
        ("D", lambda q: np.eye(3), r"D\(q\): returned shape \[3, 3\], needs \[2, 2\]"),
        ("G", lambda q: np.array([np.nan, 0.0]), r"G\(q\): returned a non-finite entry \(NaN\)"),
        ("J", lambda q: "no", r"J\(q\): returned str, not an array of numbers"),
    ],
)
def test_a_callback_returning_the_wrong_shape_or_nan_is_a_clear_error(field, value, message):
    plant = dataclasses.replace(python_plants.arm_plant(), **{field: value})
    cfg = mf.scenario("paper-holonomic").replace(duration=0.1, plant=plant)
    with pytest.raises(mf.MotionForceError, match=message):
        mf.simulate(cfg)


@pytest.mark.parametrize(
    "changes,field,message",
    [
        (dict(D=lambda q: np.array([[5.0, 1.0], [0.0, 2.0]])), "plant.D", "not symmetric"),
        (dict(D=lambda q: np.array([[1.0, 2.0], [2.0, 1.0]])), "plant.D", "not positive definite"),
        (dict(L=lambda q1: np.array([[1.0], [1.0]])), "plant.L", "L^T J^T = "),
        (dict(q0=[1.0, 0.3]), "plant.q0", "off the constraint"),
        (dict(qdot0=[0.0, 1.0]), "plant.qdot0", "off the constraint"),
    ],
)
def test_construction_checks_name_what_failed(changes, field, message):
    plant = dataclasses.replace(python_plants.arm_plant(), **changes)
    with pytest.raises(mf.ConfigError) as info:
        mf.simulate(mf.scenario("paper-holonomic").replace(duration=0.1, plant=plant))
    assert info.value.field == field and message in str(info.value)


def test_python_plants_do_not_come_from_toml():
    with pytest.raises(mf.ConfigError, match="plant.kind: a Python plant is built in Python"):
        mf.Config.from_toml('[plant]\nkind = "python"\n')
