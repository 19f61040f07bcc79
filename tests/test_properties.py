"""Property tests: for random gains, initial states, steps and disturbances
within the documented ranges, a run either finishes with finite results or
raises one of the library's errors; never a panic or another exception."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import motionforce as mf

LAWS = ["robust", "adaptive", "computed-torque", "pd"]
positive = st.floats(min_value=0.05, max_value=50.0)


@st.composite
def arm_configs(draw):
    cfg = mf.scenario("paper-holonomic")
    dt = draw(st.sampled_from([1e-4, 5e-4, 1e-3, 5e-3]))
    mode = draw(st.sampled_from(["continuous", "sampled"]))
    substeps = draw(st.integers(1, 4))
    cfg = cfg.replace(
        duration=dt * substeps * draw(st.integers(10, 300)),
        dt=dt,
        mode=mode,
        control_period=dt * substeps,
        integrator=draw(st.sampled_from(["euler", "semi-implicit-euler", "rk4"])),
        record_every=draw(st.integers(1, 50)),
        max_state=draw(st.sampled_from([1e3, 1e6])),
    )
    c = cfg.controller
    c.law = draw(st.sampled_from(LAWS))
    c.K = np.diag([draw(positive), draw(positive)]).tolist()
    c.rho = [draw(st.floats(0.1, 20.0))]
    c.K_lambda = [draw(st.floats(-0.95, 5.0))]
    c.K_I = [draw(st.floats(0.0, 10.0))]
    c.gamma = [draw(st.floats(0.01, 10.0)) for _ in range(5)]
    c.bounds = [draw(st.floats(0.0, 60.0)) for _ in range(5)]
    c.delta.floor = draw(st.sampled_from([0.0, 1e-3, 0.1]))
    cfg.plant.q0 = [draw(st.floats(-3.0, 3.0)), cfg.plant.q0[1]]
    cfg.plant.qdot0 = [draw(st.floats(-5.0, 5.0)), 0.0]
    amp = draw(st.floats(0.0, 20.0))
    if amp > 0:
        cfg.disturbance = mf.Disturbance(
            kind="random", amplitude=[amp, amp], seed=draw(st.integers(0, 2**32))
        )
    return cfg


@st.composite
def trolley_configs(draw):
    cfg = mf.scenario("paper-nonholonomic")
    dt = draw(st.sampled_from([1e-4, 1e-3, 5e-3]))
    cfg = cfg.replace(
        duration=dt * draw(st.integers(10, 300)),
        dt=dt,
        mode=draw(st.sampled_from(["continuous", "sampled"])),
        control_period=dt,
        integrator=draw(st.sampled_from(["euler", "semi-implicit-euler", "rk4"])),
    )
    c = cfg.controller
    c.law = draw(st.sampled_from(LAWS))
    c.K = np.diag([draw(positive) for _ in range(3)]).tolist()
    c.rho = [draw(st.floats(0.1, 20.0)), draw(st.floats(0.1, 20.0))]
    c.bounds = [draw(st.floats(0.0, 5.0)) for _ in range(5)]
    cfg.plant.q0 = [draw(st.floats(-5, 5)), draw(st.floats(-5, 5)), draw(st.floats(-1.4, 1.4))]
    return cfg


def all_finite(cfg, r):
    """Every signal finite, but delta_bar, which is NaN (unknown) for the baselines
    and for the adaptive law run without its true bounds."""
    law = cfg.controller.law
    known = law == "robust" or (law == "adaptive" and any(cfg.controller.bounds))
    for name, arr in r.arrays().items():
        if name == "delta_bar" and not known:
            assert np.all(np.isnan(arr)), name
        else:
            assert np.all(np.isfinite(arr)), name


def check(cfg):
    try:
        r = mf.simulate(cfg)
    except (mf.DivergenceError, mf.SingularMatrixError) as err:
        assert isinstance(err.partial, mf.Result)
        all_finite(cfg, err.partial)
        assert math.isfinite(err.t) and 0.0 <= err.t <= cfg.duration + cfg.dt
        return
    all_finite(cfg, r)
    assert r.t[-1] == pytest.approx(cfg.duration, rel=1e-12)  # k * step, not the sum


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(arm_configs())
def test_arm_runs_finish_finite_or_raise_a_library_error(cfg):
    check(cfg)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trolley_configs())
def test_trolley_runs_finish_finite_or_raise_a_library_error(cfg):
    check(cfg)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=0, max_size=4),
    st.floats(allow_nan=True, allow_infinity=True),
)
def test_controller_update_never_panics(values, t):
    cfg = mf.scenario("paper-holonomic")
    cfg.controller.on_drift = "ignore"  # random states are off the circle
    ctrl = mf.StandaloneController(cfg)
    q = np.array((values + [1.0, 1.5])[:2]) if len(values) >= 2 else np.array(values)
    try:
        tau = ctrl.update(t, q, np.zeros(2), np.array([1.0]))
    except mf.InputError:
        return
    except mf.MotionForceError:
        return
    assert tau.shape == (2,)
