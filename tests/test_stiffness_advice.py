"""The stiffness monitor's advice is over the states the run reached, not over its
first crossing's: the largest ratio, the stable step and the delta floor are kept
after the first crossing, and following them removes the crossing on the cases tried
here (docs/theory.md, "The stiffness ratio")."""

from __future__ import annotations

import math
import warnings

import pytest
from test_stiffness import XARM, urdf_on_a_plane

import motionforce as mf
from motionforce import robots


def run(cfg):
    """The result (or the failure's partial one), the error (or None) and the
    StiffnessWarnings of ``cfg``'s run."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result, err = mf.simulate(cfg), None
        except mf.MotionForceError as e:
            result, err = e.partial, e
    return result, err, [w.message for w in caught if issubclass(w.category, mf.StiffnessWarning)]


def printed(w, after):
    """The number the warning prints after ``after``."""
    return float(str(w).split(after)[1].split()[0])


def at_step(cfg, h, plant_dt):
    """``cfg`` with its step (dt, or the control period in sampled mode) at most
    ``h``, a divisor of the duration (and the plant's substep at most
    ``plant_dt``)."""
    h = cfg.duration / math.ceil(cfg.duration / h - 1e-9)
    if cfg.mode == "sampled":
        return cfg.replace(control_period=h, dt=h / max(1, math.ceil(h / plant_dt - 1e-9)))
    return cfg.replace(dt=h)


def arm(mode):
    """paper-holonomic-robust at 1e-4 (continuous, crossing at 8.1 s) or sampled at
    1 kHz (crossing at 0.12 s): delta = 1/(1+t)^2, so the robust gain grows."""
    cfg = mf.scenario("paper-holonomic-robust").replace(signals=["stiffness"], record_every=100)
    if mode == "sampled":
        return cfg.replace(mode="sampled", control_period=1e-3, dt=1e-4, duration=3.0)
    return cfg.replace(dt=1e-4, duration=10.0)


def ur5(mode):
    if "ur5" not in robots.available():
        pytest.skip("the robots extra (example-robot-data) is not installed")
    cfg = mf.scenario("ur5-table").replace(signals=["stiffness"], record_every=100)
    if mode == "sampled":  # what `motionforce realtime ur5-table` runs, for 0.5 s
        return cfg.replace(mode="sampled", control_period=1e-3, duration=0.5)
    return cfg.replace(dt=1e-4, duration=2.0)


def test_the_advice_is_from_the_largest_ratio_the_run_reached():
    """The arm sampled at 1 kHz first crosses at 0.121 s (2.75) and reaches 4.45 at
    2.54 s: the stable step is the limit over the largest, not over the first."""
    _, err, (w,) = run(arm("sampled"))
    assert err is None
    assert 0.12 < w.t < 0.122 and 2.7 < w.ratio < 2.8
    assert 4.4 < w.worst_ratio < 4.5 and 2.5 < w.worst_t < 2.6
    # the step is over the robust gain's bound P / delta, at most the largest ratio's
    assert w.stable_step <= 1e-3 * w.limit / w.worst_ratio
    assert f"{w.worst_ratio:.4g} at its largest (t = {w.worst_t:.6g} s)" in str(w), str(w)
    assert "at the states this run reached" in str(w)


def test_a_failing_run_names_its_largest_ratio_and_the_step_over_it():
    """The xarm7 with K = 5 I at 1e-4 crosses at t = 0 (3.662) and diverges at
    2.3 ms; the DivergenceError gives the largest ratio and the step over it."""
    cfg, *_ = urdf_on_a_plane(*XARM, "pd", 5.0, 400, "sampled")
    _, err, (w,) = run(cfg)
    assert isinstance(err, mf.DivergenceError)
    assert w.worst_ratio > w.ratio and w.t < w.worst_t <= err.t
    assert f"{w.worst_ratio:.4g} at its largest" in str(err), str(err)
    assert f"a step of at most {w.stable_step:.4g}".replace("e-05", "e-5") in str(err), str(err)
    assert "is stable at the states the run reached" in str(err)


@pytest.mark.parametrize(
    "case",
    ["arm-sampled", "arm-continuous", "ur5-sampled", "ur5-continuous"],
)
def test_the_delta_floor_the_warning_names_removes_the_crossing(case):
    """With the floor the warning prints, the same run does not cross: ur5-table at
    1 kHz (what `motionforce realtime` runs), the first crossing's floor (325) did
    not hold, 330 still crossed."""
    robot, mode = case.split("-")
    cfg = arm(mode) if robot == "arm" else ur5(mode)
    _, _, (w,) = run(cfg)
    floor = printed(w, "controller.delta.floor >= ")
    assert floor >= w.delta_floor
    held, err, ws = run(cfg.with_value("controller.delta.floor", floor))
    assert err is None and ws == [], ws


@pytest.mark.parametrize(
    "case",
    [
        "arm-sampled",
        "arm-continuous",
        "xarm-sampled",
        "xarm-continuous",
        "ur5-continuous",
        "ur5-sampled",
    ],
)
def test_the_step_the_warning_names_removes_the_crossing(case):
    """At the step the warning names (rounded down to divide the duration), the
    same run does not cross: the arm at 1 kHz and at dt = 1e-4 over its 10 s (delta
    -> 0, so no step holds it for ever: the warning names the floor, and this step
    only for the states the run reached); the xarm7 under PD (sampled) and
    computed torque (continuous), whose K = 5 I alone crosses at 1e-4 and which
    diverge there within 3 ms; ur5-table at dt = 1e-4 and sampled at 25 kHz, which
    chatter (||s|| large keeps the robust gain below what a finer step reaches: the
    largest ratio's step, 5.29e-5 s and 3.77e-5 s, crosses again)."""
    robot, mode = case.split("-")
    if robot == "arm":
        cfg, plant_dt = arm(mode), 1e-4
    elif robot == "ur5":
        cfg, plant_dt = ur5(mode), 2e-5
        if mode == "sampled":
            cfg = cfg.replace(control_period=4e-5, dt=2e-5, duration=2.0)
    else:
        law = "pd" if mode == "sampled" else "computed-torque"
        cfg, *_ = urdf_on_a_plane(*XARM, law, 5.0, 400, mode)
        plant_dt = cfg.dt
    _, _, (w,) = run(cfg)
    held, err, ws = run(at_step(cfg, w.stable_step, plant_dt))
    assert err is None and ws == [], ws


def test_a_run_that_diverges_gives_the_step_of_the_states_it_reached():
    """ur5-table at 1 kHz diverges at 15.5 ms: the states it reached are the
    divergence's, and the step over them (with the robust gain at its bound P /
    delta) is far below the 2.4e-5 s the continuous run's peak (1.64 at 2e-5 s)
    asks for, so it holds, if uselessly; the floor is the advice to follow."""
    _, err, (w,) = run(ur5("sampled"))
    assert isinstance(err, mf.DivergenceError) and 0.015 < err.t < 0.016
    assert w.limit == 2.0 and w.stable_step < w.limit * 2e-5 / 1.64 / 100
