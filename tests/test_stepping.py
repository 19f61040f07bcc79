"""Real-time stepping, the standalone controller, and pacing under a fake clock."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf
from motionforce.realtime import pace, realtime
from motionforce.result import SIGNALS

SCENARIOS = ["paper-holonomic", "paper-nonholonomic", "n-link-wall"]
INTEGRATORS = ["euler", "semi-implicit-euler", "rk4"]


def sampled(name, integrator="rk4", duration=0.5):
    return mf.scenario(name).replace(
        duration=duration,
        mode="sampled",
        control_period=1e-3,
        integrator=integrator,
        record_every=3,
    )


def assert_identical(a, b):
    for name in SIGNALS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True), name


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_stepped_equals_batch_bit_for_bit(name, integrator):
    cfg = sampled(name, integrator)
    batch = mf.simulate(cfg)
    sim = mf.Simulator(cfg)
    # uneven pieces: decimation counts steps from time 0, not from each call
    sim.step()
    sim.step(7)
    while sim.steps_taken < sim.total_steps:
        sim.step(min(50, sim.total_steps - sim.steps_taken))
    assert sim.t == sim.total_steps * 1e-3
    assert_identical(sim.result(), batch)


def test_time_is_k_times_the_period():
    sim = mf.Simulator(sampled("paper-holonomic"))
    for k in range(1, 400):
        sim.step()
        assert sim.t == k * 1e-3


def test_step_takes_whole_numbers_of_periods_only():
    sim = mf.Simulator(sampled("paper-holonomic"))
    sim.step()  # one period
    sim.step(None)  # the default, one period
    sim.step(np.int64(3))  # a numpy integer is a whole number
    sim.step(np.uint8(2))
    sim.step(0)
    assert sim.steps_taken == 7
    for bad in (True, np.True_, 1.0, np.float64(1.0), "1", [1], -1, 2**64, 10**400):
        with pytest.raises(mf.InputError, match=r"^step: n = "):
            sim.step(bad)
    assert sim.steps_taken == 7
    assert "n=1" in str(mf.Simulator.step.__text_signature__)


def test_update_takes_real_numbers_for_time_and_period():
    ctrl = mf.StandaloneController(sampled("paper-holonomic"))
    q, qd, lam = np.array([1.0, np.pi / 2]), np.zeros(2), np.array([8.0])
    ref = ctrl.update(0.0, q, qd, lam, period=1e-3)
    ctrl.reset()
    # an int, a numpy float and a numpy int are numbers; None is the default period
    assert np.array_equal(ctrl.update(0, q, qd, lam, period=np.float64(1e-3)), ref)
    ctrl.reset()
    assert np.array_equal(ctrl.update(np.int64(0), q, qd, lam, period=None), ref)
    for name, kw in [
        ("t", {"t": np.True_}),
        ("t", {"t": None}),
        ("t", {"t": 1j}),
        ("period", {"period": np.False_}),
        ("period", {"period": [1e-3]}),
    ]:
        args = {"t": 0.0, "period": 1e-3, **kw}
        with pytest.raises(mf.InputError, match=rf"^{name}: "):
            ctrl.update(args["t"], q, qd, lam, period=args["period"])


def test_reset_starts_over():
    cfg = sampled("paper-holonomic")
    sim = mf.Simulator(cfg)
    sim.step(100)
    sim.reset()
    assert sim.t == 0.0 and sim.steps_taken == 0
    np.testing.assert_allclose(sim.q, cfg.plant.q0, rtol=0, atol=1e-15)  # q2* to rounding
    assert_identical(sim.run(), mf.simulate(cfg))


@pytest.mark.parametrize("name", ["paper-holonomic", "paper-nonholonomic"])
def test_a_new_reference_takes_effect_at_the_next_step_and_only_then(name):
    cfg = sampled(name).replace(record_every=1)
    a, b = mf.Simulator(cfg), mf.Simulator(cfg)
    a.step(100)
    b.step(100)
    new = mf.Reference(**{**cfg.reference.__dict__, "offset": [0.3] * len(cfg.reference.offset)})
    b.set_reference(new)
    # nothing has happened yet: same state, same held torque, same record
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)
    assert np.array_equal(a.lam, b.lam)
    a.step()
    b.step()
    ra, rb = a.result(), b.result()
    assert np.array_equal(ra.desired[:100], rb.desired[:100])
    assert np.array_equal(ra.tau[:100], rb.tau[:100])
    # the step at t = 0.1 s used the new reference: its torque and desired output differ
    assert np.allclose(rb.desired[100], ra.desired[100] + 0.3)
    assert not np.array_equal(ra.tau[100], rb.tau[100])
    # the plant state at 0.1 s was the same; it moves apart only after that step
    assert np.array_equal(ra.q[100], rb.q[100])
    assert not np.array_equal(a.q, b.q)


def test_a_new_gain_takes_effect_at_the_next_step():
    cfg = sampled("paper-holonomic")
    a, b = mf.Simulator(cfg), mf.Simulator(cfg)
    a.step(50)
    b.step(50)
    b.set("controller.K_I", [5.0])
    assert b.config.controller.K_I == [5.0]
    a.step()
    b.step()
    assert not np.array_equal(a.tau, b.tau)
    with pytest.raises(mf.ConfigError):
        b.set("dt", 1e-5)
    with pytest.raises(mf.ConfigError):
        b.set("controller.K", [[1.0, 0.0], [0.0, -1.0]])


@pytest.mark.parametrize("name", SCENARIOS)
def test_standalone_controller_returns_the_simulators_torque(name):
    cfg = sampled(name, duration=0.3)
    sim = mf.Simulator(cfg)
    ctrl = mf.StandaloneController(cfg)
    for _ in range(sim.total_steps):
        tau = ctrl.update(sim.t, sim.q, sim.qdot, sim.lam)
        sim.step()
        assert np.array_equal(tau, sim.tau)
    assert np.array_equal(ctrl.c_hat, sim.c_hat)
    assert np.array_equal(ctrl.e_int, sim.e_int)


def test_standalone_controller_state_is_readable_settable_and_resets():
    cfg = mf.scenario("paper-holonomic")
    ctrl = mf.StandaloneController(cfg)
    q, qd, lam = np.array([1.0, np.pi / 2]), np.zeros(2), np.array([8.0])
    first = ctrl.update(0.0, q, qd, lam)
    assert np.any(ctrl.c_hat > 0)
    ctrl.reset()
    assert np.array_equal(ctrl.c_hat, np.zeros(5)) and np.array_equal(ctrl.e_int, [0.0])
    assert np.array_equal(ctrl.update(0.0, q, qd, lam), first)
    ctrl.c_hat = np.full(5, 2.0)
    ctrl.e_int = np.array([0.5])
    assert np.array_equal(ctrl.c_hat, np.full(5, 2.0)) and ctrl.e_int[0] == 0.5
    assert not np.array_equal(ctrl.update(0.0, q, qd, lam), first)
    # lists and integer arrays are converted; wrong sizes and NaN are clear errors
    assert ctrl.update(0.0, [1, 1.5707963267948966], [0, 0], [8]).shape == (2,)
    with pytest.raises(mf.InputError, match="q: has 3 entries, needs 2"):
        ctrl.update(0.0, np.zeros(3), qd, lam)
    with pytest.raises(mf.InputError, match=r"qdot\[1\]: NaN is not finite"):
        ctrl.update(0.0, q, np.array([0.0, np.nan]), lam)
    strided = np.zeros(4)[::2]
    assert ctrl.update(0.0, q, strided, lam).shape == (2,)


class FakeClock:
    """Time moves only when asked: by sleeping, by a tick per reading (spinning),
    and by the steps' compute time."""

    def __init__(self, tick=1e-9):
        self.time = 100.0
        self.tick = tick
        self.sleeps = 0

    def now(self):
        self.time += self.tick
        return self.time

    def sleep(self, seconds):
        self.sleeps += 1
        self.time += seconds


def test_pacing_counts_overruns_as_misses():
    clock = FakeClock()
    period = 1e-3
    overrun = {10, 500, 999}
    calls = []

    def step():
        k = len(calls)
        calls.append(clock.time)
        clock.time += 1.5 * period if k in overrun else 0.3 * period

    report = pace(step, 1000.0, 1000, clock, spin=5e-9)
    assert len(calls) == 1000
    # an overrun of 1.5 periods misses the next deadline; the step after it
    # wakes half a period late, catches up, and the deadlines after it hold
    assert report.misses == len(overrun)
    assert np.all(report.jitter >= 0)
    late = np.flatnonzero(report.jitter > 1e-6)
    assert set(late) == {11, 501}
    assert report.jitter[[11, 501]] == pytest.approx([0.5e-3, 0.5e-3], abs=1e-7)
    assert np.median(report.compute) == pytest.approx(0.3e-3, rel=1e-3)
    assert clock.sleeps > 900


def test_pacing_has_no_drift_over_a_million_periods():
    clock = FakeClock(tick=1e-9)
    period = 1e-4
    first = []

    def step():
        if not first:
            first.append(clock.time)
        clock.time += 0.2 * period

    n = 1_000_000
    report = pace(step, 1.0 / period, n, clock, spin=3e-9)
    assert report.misses == 0
    # every wake-up is within a few clock ticks of start + k * period, the last
    # as the first: the deadlines have not drifted
    assert np.max(report.jitter) < 5e-9
    assert abs(report.jitter[-1] - report.jitter[0]) < 5e-9


def test_realtime_paces_what_the_simulator_has_left_at_its_own_rate():
    cfg = sampled("paper-holonomic", duration=0.02)
    sim = mf.Simulator(cfg)
    sim.step(5)
    # 15 periods are left: 15 are paced, 16 are refused before any step
    with pytest.raises(mf.ConfigError, match=r"^duration: 0.016 s at 1000 Hz is 16 steps; "):
        realtime(sim, 1000.0, 0.016, clock=FakeClock())
    with pytest.raises(mf.ConfigError, match=r"^rate: 500 Hz: the simulator steps one control "):
        realtime(sim, 500.0, 0.01, clock=FakeClock())
    assert sim.steps_taken == 5
    report = realtime(sim, 1000.0, 0.015, clock=FakeClock())
    assert report.steps == 15 and sim.steps_taken == sim.total_steps == 20


def test_python_plant_example_tracks():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
    try:
        import python_plant
    finally:
        sys.path.pop(0)
    t, z, zd = python_plant.run(duration=10.0, period=1e-3, substeps=2)
    err = np.abs(z - zd).max(axis=1)
    assert err[0] == pytest.approx(4.0)
    assert err[t >= 8.0].max() < 2e-2 and err[-1] < 1e-3


def test_a_step_that_fails_hands_back_what_the_run_recorded_as_a_result():
    """``Simulator.step`` is the core's method; its error's ``partial`` is still a
    :class:`motionforce.Result`, the same type ``simulate`` hands back."""
    cfg = mf.scenario("paper-holonomic").replace(duration=1.0, max_state=1.2, signals=["q"])
    sim = mf.Simulator(cfg)
    with pytest.raises(mf.DivergenceError) as info:
        sim.step(1000)
    partial = info.value.partial
    assert isinstance(partial, mf.Result) and partial.signals == ("t", "q")
    assert len(partial) > 0 and partial.t[-1] <= info.value.t
