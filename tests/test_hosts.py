"""The standalone controller in other hosts: the pure torque and the explicit
advance, the state rates, the checks of the measured state, torque limits, and
live changes of one key."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf

SCENARIOS = ["paper-holonomic", "paper-nonholonomic", "knife-edge", "n-link-wall"]
Q_ON = np.array([1.0, np.pi / 2])
QD, LAM = np.array([0.3, 0.0]), np.array([8.0])


def sampled(name, duration=0.3):
    return mf.scenario(name).replace(duration=duration, mode="sampled", control_period=1e-3)


@pytest.mark.parametrize("name", SCENARIOS)
def test_torque_then_advance_is_update_and_the_simulators_torque(name):
    cfg = sampled(name)
    sim = mf.Simulator(cfg)
    split, whole, host = (mf.StandaloneController(cfg) for _ in range(3))
    h = cfg.control_period
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a simulator's state is on the constraint
        for _ in range(sim.total_steps):
            x = (sim.t, sim.q, sim.qdot, sim.lam)
            a = split.torque(*x)
            assert np.array_equal(split.torque(*x), a)
            split.advance()
            b = whole.update(*x)
            c, e_rate, c_rate = host.rates(*x)
            host.e_int, host.c_hat = host.e_int + e_rate * h, host.c_hat + c_rate * h
            sim.step()
            assert a.tobytes() == b.tobytes() == sim.tau.tobytes() == c.tobytes()
            for ctrl in (split, host):
                assert ctrl.c_hat.tobytes() == whole.c_hat.tobytes()
                assert ctrl.e_int.tobytes() == whole.e_int.tobytes()


@pytest.mark.parametrize("name", sorted(mf.scenarios()))
def test_torque_twice_is_the_same_and_then_advance_is_update_on_every_plant(name):
    """The torque is a query: twice from the same inputs it gives the same bits,
    also on a plant that carries a warm start from one evaluation to the next (a
    URDF arm's completion), and torque then advance is update, to the bit."""
    base = mf.scenario(name)
    cfg = base.replace(duration=0.01, mode="sampled", control_period=base.dt)
    sim = mf.Simulator(cfg)
    split, whole = mf.StandaloneController(cfg), mf.StandaloneController(cfg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(sim.total_steps):
            x = (sim.t, sim.q, sim.qdot, sim.lam)
            a = split.torque(*x)
            assert split.torque(*x).tobytes() == a.tobytes(), f"t = {sim.t}"
            split.advance()
            assert whole.update(*x).tobytes() == a.tobytes(), f"t = {sim.t}"
            sim.step()


def test_torque_changes_nothing_and_a_second_advance_is_refused():
    ctrl = mf.StandaloneController(sampled("paper-holonomic"))
    with pytest.raises(mf.InputError, match="call torque first") as info:
        ctrl.advance()
    assert info.value.field == "advance"
    tau = ctrl.torque(0.1, Q_ON, QD, LAM)
    before = ctrl.c_hat.copy(), ctrl.e_int.copy()
    assert np.array_equal(ctrl.torque(0.1, Q_ON, QD, LAM), tau)
    assert np.array_equal(ctrl.c_hat, before[0]) and np.array_equal(ctrl.e_int, before[1])
    ctrl.advance(1e-3)
    moved = ctrl.c_hat.copy()
    assert not np.array_equal(moved, before[0])
    with pytest.raises(mf.InputError):
        ctrl.advance(1e-3)
    assert np.array_equal(ctrl.c_hat, moved)
    ctrl.torque(0.1, Q_ON, QD, LAM)
    for bad in (float("nan"), -1.0):
        with pytest.raises(mf.InputError, match="period"):
            ctrl.advance(bad)
    ctrl.advance(1e-3)


def test_non_finite_inputs_raise_and_leave_the_states():
    ctrl = mf.StandaloneController(sampled("paper-holonomic"))
    ctrl.update(0.0, Q_ON, QD, LAM)
    before = ctrl.c_hat.copy(), ctrl.e_int.copy()
    for call in (ctrl.torque, ctrl.rates, ctrl.update):
        with pytest.raises(mf.InputError) as info:
            call(0.1, np.array([1.0, np.nan]), QD, LAM)
        assert info.value.field == "q[1]"
        with pytest.raises(mf.InputError):
            call(float("inf"), Q_ON, QD, LAM)
    with pytest.raises(mf.DivergenceError):
        ctrl.update(0.1, Q_ON, QD, LAM, period=1e308)
    assert np.array_equal(ctrl.c_hat, before[0]) and np.array_equal(ctrl.e_int, before[1])


def off_the_circle(on_drift, tol=1e-6):
    cfg = sampled("paper-holonomic")
    cfg.controller.on_drift = on_drift
    cfg.controller.drift_tol = tol
    return mf.StandaloneController(cfg), Q_ON + np.array([0.0, 1e-3])


def test_a_state_off_the_constraint_warns_by_default():
    ctrl, q = off_the_circle("warn")
    with pytest.warns(mf.ConstraintDriftWarning, match="off the constraint") as record:
        tau = ctrl.update(0.0, q, QD, LAM)
    assert issubclass(record[0].category, mf.MotionForceWarning)
    # Its numbers are attributes, as the text gives them (a host reads these).
    w = record[0].message
    assert isinstance(w, mf.ConstraintDriftWarning)
    assert (w.t, w.tol) == (0.0, 1e-6) and w.drift > 1e-6
    assert f"by {w.drift:.4g}"[:8] in str(w)
    on = mf.StandaloneController(sampled("paper-holonomic"))
    assert np.array_equal(tau, on.update(0.0, Q_ON, QD, LAM))
    for call in ("torque", "rates"):
        with pytest.warns(mf.ConstraintDriftWarning):
            getattr(off_the_circle("warn")[0], call)(0.0, q, QD, LAM)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        off_the_circle("warn", tol=1e-2)[0].update(0.0, q, QD, LAM)
        off_the_circle("ignore")[0].update(0.0, q, QD, LAM)


def test_a_state_off_the_constraint_raises_when_asked_and_changes_nothing():
    ctrl, q = off_the_circle("raise")
    with pytest.raises(mf.ConstraintDriftError) as info:
        ctrl.update(0.0, q, QD, LAM)
    err = info.value
    assert isinstance(err, mf.InputError) and err.tol == 1e-6 and err.t == 0.0
    assert err.drift == pytest.approx(1e-3 / (1 + np.hypot(1.0, q[1])), rel=1e-12)
    assert np.array_equal(ctrl.c_hat, np.zeros(5))
    with pytest.raises(mf.ConstraintDriftError):
        ctrl.update(0.0, Q_ON, np.array([0.3, 1e-3]), LAM)  # q2' off the circle too


def test_torque_limits_saturate_hold_the_states_and_count():
    cfg = sampled("paper-holonomic")
    cfg.controller.tau_max = [5.0, 3.0]
    ctrl, free = mf.StandaloneController(cfg), mf.StandaloneController(sampled("paper-holonomic"))
    far = np.array([40.0])
    want = free.update(0.5, Q_ON, QD, far)
    tau = ctrl.update(0.5, Q_ON, QD, far)
    assert np.array_equal(tau, np.clip(want, [-5.0, -3.0], [5.0, 3.0]))
    assert ctrl.saturations == 1
    assert np.array_equal(ctrl.c_hat, np.zeros(5)) and np.array_equal(ctrl.e_int, [0.0])
    _, e_rate, c_rate = ctrl.rates(0.5, Q_ON, QD, far)
    assert not e_rate.any() and not c_rate.any()
    ctrl.reset()
    assert ctrl.saturations == 0
    with pytest.raises(mf.ConfigError) as info:
        mf.Simulator(cfg)
    assert info.value.field == "controller.tau_max"
    bad = sampled("paper-holonomic")
    bad.controller.tau_max = [1.0, -1.0]
    with pytest.raises(mf.ConfigError) as info:
        mf.StandaloneController(bad)
    assert info.value.field == "controller.tau_max[1]"


def test_a_live_set_is_a_whole_reconfiguration_with_that_key():
    cfg = sampled("paper-holonomic")
    for key, value in [
        ("controller.K_I", [2.5]),
        ("controller.K_I", np.array([2.5])),
        ("controller.delta.scale", 0.5),
        ("controller.K", [[2.0, 0.0], [0.0, 1.0]]),
        ("reference.lambda_d", [12.0]),
        ("controller.tau_max", [100.0, 100.0]),
    ]:
        live, whole = mf.StandaloneController(cfg), mf.StandaloneController(cfg)
        for c in (live, whole):
            c.update(0.0, Q_ON, QD, LAM)
        live.set(key, value)
        whole.reconfigure(cfg.with_value(key, value).to_json())
        a, b = live.update(0.1, Q_ON, QD, LAM), whole.update(0.1, Q_ON, QD, LAM)
        assert a.tobytes() == b.tobytes(), key
        assert live.config == cfg.with_value(key, value), key
    sim = mf.Simulator(cfg)
    sim.set("controller.K_I", [5.0])
    with pytest.raises(mf.ConfigError, match='belongs to kind "constant" or "sinusoid"'):
        sim.set("disturbance.amplitude", [0.1, 0.2])  # a key of other kinds than "none"
    sim.set("disturbance", {"kind": "constant", "amplitude": [0.1, 0.2]})
    assert sim.config.controller.K_I == [5.0]
    assert sim.config.disturbance == mf.Disturbance(kind="constant", amplitude=[0.1, 0.2])
    sim.set("controller.delta", mf.Schedule(kind="exponential", rate=2.0))
    assert sim.config.controller.delta == mf.Schedule(kind="exponential", rate=2.0)
    sim.step()


def test_a_refused_live_set_changes_nothing_and_names_the_key():
    cfg = sampled("paper-holonomic")
    sim = mf.Simulator(cfg)
    for key, value, field in [
        ("controller.K", [[1.0, 0.0], [0.0, -1.0]], "controller.K"),
        ("controller.K_I", [-1.0], "controller.K_I[0]"),
        ("controller.K_I", 2.0, "controller.K_I"),
        ("controller.K_I", [float("nan")], "controller.K_I[0]"),  # as a whole config names it
        ("controller.nope", 1, "controller.nope"),
        ("controller.tau_max", [1.0, 1.0], "controller.tau_max"),
        ("dt", 1e-5, "dt"),
    ]:
        with pytest.raises(mf.ConfigError) as info:
            sim.set(key, value)
        assert info.value.field == field, key
    assert sim.config == cfg
    ctrl = mf.StandaloneController(cfg)
    with pytest.raises(mf.ConfigError):
        ctrl.set("disturbance.kind", "constant")
    assert ctrl.config == cfg


def _python_plant(name):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
    try:
        import python_plants
    finally:
        sys.path.pop(0)
    if name == "python-arm":
        return sampled("paper-holonomic", 0.01).replace(plant=python_plants.arm_plant())
    return sampled("paper-nonholonomic", 0.01).replace(plant=python_plants.trolley_plant())


@pytest.mark.parametrize("name", [*sorted(mf.scenarios()), "python-arm", "python-trolley"])
def test_after_reset_a_controller_gives_a_fresh_ones_torques_bit_for_bit(name):
    """Whatever a controller was fed before (here a state far off the run, which
    moves a URDF arm's completion to another solution), reset() makes it a fresh
    one: the same torques and states, to the bit, on every plant kind (a plant
    written in Python, whose completion is the same Newton, too)."""
    cfg = _python_plant(name) if name.startswith("python-") else sampled(name, duration=0.01)
    sim = mf.Simulator(cfg)
    inputs = []
    for _ in range(5):
        inputs.append((sim.t, sim.q.copy(), sim.qdot.copy(), sim.lam.copy()))
        sim.step()
    fresh, used = mf.StandaloneController(cfg), mf.StandaloneController(cfg)
    want = [fresh.update(*x).tobytes() for x in inputs]
    t, q, qdot, lam = inputs[2]
    # On the UR5 the second takes the completion to the elbow's other solution
    # (the shoulder's torque 4.26 N m becomes -4.26 N m after reset, unless reset
    # forgets it).
    shifts = [0.4, [0.0, 1.9, 1.1, -0.8, -0.9, 1.5, 0.0, 0.0], -0.9]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mf.ConstraintDriftWarning)
        for shift in shifts:
            far = np.resize(np.asarray(shift, dtype=float), q.shape)
            try:
                used.update(t, q + far, qdot + far, lam + 10 * far[0])
            except mf.MotionForceError:
                pass  # a state the plant cannot read is one more input before reset
    used.reset()
    assert [used.update(*x).tobytes() for x in inputs] == want
    assert used.e_int.tobytes() == fresh.e_int.tobytes()
    assert used.c_hat.tobytes() == fresh.c_hat.tobytes()
    assert used.saturations == fresh.saturations == 0


def test_a_controller_warns_of_drift_once_until_reset_and_keeps_the_worst():
    """A stream of states off the constraint, each with its own drift, gives one
    warning (Python's filter cannot fold messages that differ), not one a call;
    the count and the largest drift are the controller's attributes."""
    ctrl, q = off_the_circle("warn")
    drifts = (1e-3, 4e-3, 2e-3)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for k, d in enumerate(drifts * 10):
            ctrl.update(0.001 * k, Q_ON + np.array([0.0, d]), QD, LAM)
    assert [w.category for w in caught] == [mf.ConstraintDriftWarning]
    first = caught[0].message
    assert "once per controller" in str(first) and first.t == 0.0
    assert ctrl.drift_count == 30
    summary = ctrl.drift_warning
    assert summary is not None
    assert ctrl.drift_worst == summary.drift == max(first.drift, ctrl.drift_worst)
    assert summary.t_worst == 0.001 and summary.count == 30 and summary.t == 0.0
    assert summary.drift > first.drift  # 4e-3 off, more than the first 1e-3
    # torque and rates count too, without a second warning
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ctrl.torque(1.0, q, QD, LAM)
        ctrl.rates(1.0, q, QD, LAM)
    assert caught == [] and ctrl.drift_count == 32
    ctrl.reset()
    assert ctrl.drift_count == 0 and np.isnan(ctrl.drift_worst) and ctrl.drift_warning is None
    with pytest.warns(mf.ConstraintDriftWarning):
        ctrl.update(0.0, q, QD, LAM)
