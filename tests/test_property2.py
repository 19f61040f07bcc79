"""Property 2's bounds estimated by sampling the model, against the bounds
docs/theory/bounds.md derives by hand for the paper's plants."""

from __future__ import annotations

import dataclasses
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf


def arm_plant():
    """The paper's arm written as a Python plant (examples/python_plants.py)."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
    try:
        import python_plants
    finally:
        sys.path.pop(0)
    return python_plants.arm_plant()


def test_the_arm_on_its_circle_gets_the_hand_derived_bounds():
    est = mf.bounds(mf.scenario("paper-holonomic"), velocity=3.0, samples=4000, safety=1.0)
    c1, c2, c3, c4, c5 = est.c
    # D = [[5, 2], [2, 2]] on the circle; ||C|| = 2 |q1'|; max ||G|| = 37.344
    # (docs/theory/bounds.md)
    assert c1 == pytest.approx(6.0, abs=1e-12)
    assert c2 == 0.0
    assert c3 == pytest.approx(2.0, abs=1e-12)
    assert 0.999 * 37.344 < c4 <= 37.3441
    assert c5 == 0.0
    assert (est.samples, est.skipped) == (4000, 0)
    # the safety factor multiplies what was met
    safe = mf.bounds(mf.scenario("paper-holonomic"), velocity=3.0, samples=4000, safety=1.5)
    assert safe.c[:4] == pytest.approx([1.5 * x for x in est.largest])


def test_a_python_plant_gets_the_same_bounds():
    cfg = mf.scenario("paper-holonomic")
    mine = mf.bounds(cfg.replace(plant=arm_plant()), velocity=3.0, samples=500, seed=3)
    builtin = mf.bounds(cfg, velocity=3.0, samples=500, seed=3)
    assert np.allclose(mine.c, builtin.c, rtol=1e-9, atol=1e-12)


def test_the_trolley_and_a_disturbance():
    cfg = mf.scenario("paper-nonholonomic").with_value("disturbance.kind", "sinusoid")
    cfg = cfg.with_value("disturbance.amplitude", [0.3, 0.4, 0.0])
    cfg = cfg.with_value("disturbance.omega", [1.0, 1.0, 1.0])
    cfg = cfg.with_value("disturbance.phase", [0.0, 0.0, 0.0])
    # theta kept off pi/2, where H is singular
    est = mf.bounds(cfg, ranges=[(-1, 1), (-1, 1), (-1.2, 1.2)], samples=200, safety=1.0)
    assert est.c == pytest.approx((0.5, 0.0, 0.0, 0.0, 0.5))


def test_states_where_the_reduction_breaks_down_are_skipped_and_counted():
    est = mf.bounds(mf.scenario("paper-nonholonomic"), samples=300)
    # the default range of theta crosses +-pi/2, where H = [[-tan th, 0], ...] is
    # singular only on a set of measure zero: every sampled state evaluates
    assert est.samples + est.skipped == 300
    with pytest.raises(mf.ConfigError, match=r"bounds\.ranges"):
        mf.bounds(mf.scenario("paper-holonomic"), ranges=[(0, 1), (0, 1)])
    with pytest.raises(mf.ConfigError, match=r"bounds\.safety"):
        mf.bounds(mf.scenario("paper-holonomic"), safety=0.9)
    with pytest.raises(mf.ConfigError, match=r"bounds\.samples"):
        mf.bounds(mf.scenario("paper-holonomic"), samples=0)
    with pytest.raises(mf.ConfigError, match=r"bounds\.velocity"):
        mf.bounds(mf.scenario("paper-holonomic"), velocity=math.nan)


def test_the_robust_law_with_estimated_bounds_tracks_like_the_hand_derived_ones():
    cfg = mf.scenario("paper-holonomic-robust").replace(duration=10.0)
    est = mf.bounds(cfg, velocity=3.0, samples=2000)
    mine = mf.simulate(cfg.with_value("controller.bounds", list(est.c)))
    assert mine.max_abs("e", 5.0, 10.0) < 1e-3


def test_the_command_line_prints_one_line_of_bounds(capsys):
    from motionforce.cli import main

    assert main(["bounds", "paper-holonomic", "--velocity", "3", "--safety", "1"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and out[0].startswith("controller.bounds = [6, 0, 2, 37.3")
    assert main(["bounds", "paper-holonomic", "--safety", "0.5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bounds.safety" in err[0]


# -- URDF robots: every surface kind, the URDF's limits, c3 over directions -------

KINOVA_TIP = "j2s6s200_end_effector"
KINOVA_Q0 = [0.0, 2.9, 1.3, 4.2, 1.4, 0.0]
"""A posture of the Kinova j2s6s200 (example-robot-data's kinova.urdf)."""


def kinova(surface_kind="plane", q0=KINOVA_Q0, dependent=()):
    """The Kinova with its tip on a surface through its tip at ``q0``."""
    from motionforce import robots

    if "kinova" not in robots.available():
        pytest.skip("example-robot-data is not installed")
    path = str(robots.path("kinova"))
    tip = mf._core.RigidBodyModel(path, KINOVA_TIP).tip_position(q0)
    surface = {
        "plane": {"kind": "plane", "normal": [0.0, 0.0, 1.0], "offset": float(tip[2])},
        "sphere": {
            "kind": "sphere",
            "center": [float(tip[0]), float(tip[1]), float(tip[2]) - 0.2],
            "radius": 0.2,
        },
        "point": {"kind": "point", "position": [float(x) for x in tip]},
    }[surface_kind]
    plant = mf.UrdfRobot(  # type: ignore[attr-defined]
        path=path,
        tip=KINOVA_TIP,
        surface=surface,
        dependent=list(dependent),
        q0=list(q0),
        qdot0=[0.0] * 6,
    )
    return mf.scenario("paper-holonomic").replace(plant=plant)


KINOVA_WORST = [-2.411, 2.164, 2.9570123306278505, 6.284, 1.589, -1.993]
"""A posture on the plane through the tip at KINOVA_Q0 (its third joint, the
dependent one, solved) where ``||C(q, q')|| / ||q'||`` peaks over the default
region, 0.5965: a local maximum over the tracked joints."""

KINOVA_LIMITS = {
    # joint index: (position limits of a revolute joint, or None: continuous), speed
    0: (None, 0.628318530718),
    1: ((0.820304748437, 5.46288055874), 0.628318530718),
    2: ((0.331612557879, 5.9515727493), 0.628318530718),
    3: (None, 0.837758040957),
    4: ((0.523598775598, 5.75958653158), 0.837758040957),
    5: (None, 0.837758040957),
}
"""kinova.urdf's <limit> of each moving joint (its continuous joints' position
limits do not apply)."""


@pytest.mark.parametrize(
    "kind, dependent",
    [
        ("plane", ()),
        ("sphere", ()),
        ("point", ()),
        ("point", ("j2s6s200_joint_1", "j2s6s200_joint_2", "j2s6s200_joint_3")),
        ("plane", ("j2s6s200_joint_2",)),
    ],
)
def test_every_surface_kind_samples_around_its_tracked_joints(kind, dependent):
    cfg = kinova(kind, dependent=dependent)
    tracked, _ = mf._core.urdf_joints(cfg.to_json())
    est = mf.bounds(cfg, samples=60)
    assert len(est.ranges) == len(est.velocity) == len(tracked) == 6 - (3 if kind == "point" else 1)
    for k, (lo, hi), speed in zip(tracked, est.ranges, est.velocity, strict=True):
        limits, urdf_speed = KINOVA_LIMITS[k]
        # the URDF's limits where it gives them, else pi either side of q0 of that joint
        assert (lo, hi) == (limits or (KINOVA_Q0[k] - math.pi, KINOVA_Q0[k] + math.pi))
        assert speed == urdf_speed
    assert est.samples > 0 and est.samples + est.skipped == 60
    assert all(math.isfinite(c) for c in est.c) and est.c[0] > 0 and est.c[3] > 0
    # given ranges replace the defaults, per tracked joint
    around = [(KINOVA_Q0[k] - 0.1, KINOVA_Q0[k] + 0.1) for k in tracked]
    assert mf.bounds(cfg, ranges=around, velocity=0.5, samples=20).ranges == tuple(around)


def test_states_the_surface_cannot_reach_are_skipped_with_their_reason():
    est = mf.bounds(kinova("plane"), samples=300)
    assert est.unevaluable > 0 and est.overflow == 0
    assert est.skipped == est.unevaluable and est.samples + est.skipped == 300
    assert est.first_error is not None and "at the sampled position state [" in est.first_error
    assert est.skipped_reasons() == f"{est.unevaluable} where the plant cannot be evaluated"


def _pinocchio_kinova():
    pin = pytest.importorskip("pinocchio")
    from motionforce import robots

    model = pin.buildModelFromUrdf(str(robots.path("kinova")))
    return pin, model, model.createData(), model.getFrameId(KINOVA_TIP)


def _largest_ratio(q, tracked, dependent):
    """``max ||C(q, q')|| / ||q'||`` over the velocities that keep the tip on the plane
    at the Kinova's posture ``q``, from Pinocchio (``C`` linear in ``q'``): the power
    method on the 3-tensor from 40 random starts, each ending at the exact norm."""
    pin, model, data, frame = _pinocchio_kinova()
    # Pinocchio writes a continuous joint's angle as (cos, sin)
    config = []
    for joint, angle in zip(model.joints[1:], q, strict=True):
        config += [math.cos(angle), math.sin(angle)] if joint.nq == 2 else [angle]
    config = np.array(config)
    pin.computeJointJacobians(model, data, config)
    pin.framesForwardKinematics(model, data, config)
    jz = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[2]
    w = np.zeros((6, len(tracked)))
    w[tracked] = np.eye(len(tracked))
    w[dependent] = -jz[tracked] / jz[dependent]
    basis, _ = np.linalg.qr(w)
    b = [pin.computeCoriolisMatrix(model, data, config, basis[:, k]).copy() for k in range(5)]
    rng = np.random.default_rng(0)
    best = 0.0
    for _ in range(40):
        u = rng.standard_normal(5)
        for _ in range(200):
            m = sum(uk * bk for uk, bk in zip(u / np.linalg.norm(u), b, strict=True))
            left, _, right = np.linalg.svd(m)
            u = np.array([left[:, 0] @ bk @ right[0] for bk in b])
        m = sum(uk * bk for uk, bk in zip(u / np.linalg.norm(u), b, strict=True))
        best = max(best, float(np.linalg.norm(m, 2)))
    return best


@pytest.mark.parametrize(
    "q",
    [
        KINOVA_Q0,
        KINOVA_WORST,
        [0.567, 2.006, 2.5, 1.2, 1.695, 0.287],
    ],
)
def test_c3_at_a_posture_is_the_largest_ratio_over_every_direction(q):
    # ranges of zero width: every sample at the posture q itself, its plane through
    # the tip; C(q, .) is maximised over directions, not sampled in a cube
    cfg = kinova("plane", q0=q)
    tracked, dependent = mf._core.urdf_joints(cfg.to_json())
    est = mf.bounds(cfg, ranges=[(q[k], q[k]) for k in tracked], samples=3, safety=1.0)
    truth = _largest_ratio(q, tracked, dependent)
    assert est.largest[2] == pytest.approx(truth, rel=1e-9)
    assert est.largest[2] <= est.c3_upper * (1 + 1e-12)


def test_the_default_kinova_c3_bounds_its_worst_state_within_the_safety_factor():
    cfg = kinova("plane")
    est = mf.bounds(cfg)
    tracked, dependent = mf._core.urdf_joints(cfg.to_json())
    worst = KINOVA_WORST
    # the posture is a state of the region sampled: on the plane, q1 in its ranges
    model = mf._core.RigidBodyModel(cfg.plant.path, KINOVA_TIP)
    assert model.tip_position(worst)[2] == pytest.approx(cfg.plant.surface["offset"], abs=1e-9)
    for k, (lo, hi) in zip(tracked, est.ranges, strict=True):
        assert lo <= worst[k] <= hi
    ratio = _largest_ratio(worst, tracked, dependent)
    assert ratio > 0.59
    assert ratio <= est.c[2]
    # the largest met is within 1 % of it; the certified bound is above both
    assert est.largest[2] > 0.99 * ratio
    assert est.largest[2] <= est.c3_upper


# -- overflow, arguments, the command line -----------------------------------------


def test_speeds_that_overflow_are_refused_and_huge_ones_still_bound_c3():
    # ||C|| = 2 ||q'|| whatever the speed: the norms are scaled, so nothing overflows
    est = mf.bounds(mf.scenario("paper-holonomic"), velocity=1e160, samples=50, safety=1.0)
    assert est.c[2] == pytest.approx(2.0, rel=1e-12) and est.skipped == 0
    with pytest.raises(mf.ConfigError, match=r"bounds\.velocity: the plant's terms overflow"):
        mf.bounds(mf.scenario("paper-holonomic"), velocity=1.7e308, samples=10)


def test_a_scenario_name_or_a_file_names_the_model(tmp_path):
    by_name = mf.bounds("paper-holonomic", velocity=3.0, samples=100)
    assert by_name == mf.bounds(mf.scenario("paper-holonomic"), velocity=3.0, samples=100)
    path = tmp_path / "mine.toml"
    mf.scenario("paper-holonomic").save(path)
    assert mf.bounds(str(path), velocity=3.0, samples=100).c == by_name.c
    assert mf.bounds(path, velocity=3.0, samples=100).c == by_name.c
    # velocity None: the default (no URDF here: 1 per reduced velocity)
    assert mf.bounds("paper-holonomic", velocity=None, samples=10).velocity == (1.0,)
    assert mf.bounds("paper-holonomic", velocity=[2.0], samples=10).velocity == (2.0,)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"velocity": "fast"}, r"bounds\.velocity: 'fast': needs a number"),
        ({"velocity": [1.0, "x"]}, r"bounds\.velocity\[1\]: 'x': needs a number"),
        ({"velocity": [1.0, 2.0]}, r"bounds\.velocity: has 2 entries"),
        ({"velocity": []}, r"bounds\.velocity: is empty"),
        ({"velocity": -1.0}, r"bounds\.velocity: -1: must be finite and > 0"),
        ({"velocity": math.inf}, r"bounds\.velocity: inf: must be finite"),
        ({"safety": "x"}, r"bounds\.safety: 'x': needs a number"),
        ({"safety": None}, r"bounds\.safety: None: needs a number"),
        ({"safety": math.nan}, r"bounds\.safety: nan: must be finite and >= 1"),
        ({"samples": 1.5}, r"bounds\.samples: 1.5: needs a whole number"),
        ({"samples": True}, r"bounds\.samples: True: needs a whole number"),
        ({"seed": -1}, r"bounds\.seed: -1: needs a whole number from 0 to 2\^64 - 1"),
        ({"seed": 2**64}, r"bounds\.seed: 18446744073709551616: needs a whole number from 0"),
        ({"samples": 0}, r"bounds\.samples: 0: needs a whole number from 1 to 10000000"),
        ({"samples": -5}, r"bounds\.samples: -5: needs a whole number from 1 to 10000000"),
        ({"seed": "0"}, r"bounds\.seed: '0': needs a whole number"),
        ({"ranges": "ab"}, r"bounds\.ranges: 'ab': needs a list of \[low, high\] pairs"),
        ({"ranges": 3}, r"bounds\.ranges: 3: needs a list"),
        ({"ranges": [(0.0,)]}, r"bounds\.ranges\[0\]: has 1 entries"),
        ({"ranges": [1.0]}, r"bounds\.ranges\[0\]: 1.0: needs a \[low, high\] pair"),
        ({"ranges": [("a", 1.0)]}, r"bounds\.ranges\[0\]: 'a': needs a number"),
        ({"ranges": [(1.0, 0.0)]}, r"bounds\.ranges\[0\]: \[1, 0\]: needs finite low <= high"),
        ({"ranges": [(-1e308, 1e308)]}, r"bounds\.ranges\[0\]: .*less than 1.8e308 apart"),
        ({"ranges": [(0, 1), (0, 1)]}, r"bounds\.ranges: has 2 ranges, the position state has 1"),
    ],
)
def test_every_bad_argument_names_itself(kwargs, field):
    with pytest.raises(mf.ConfigError, match=field):
        mf.bounds("paper-holonomic", **{"samples": 5, **kwargs})


@pytest.mark.parametrize("model", [42, None, ["paper-holonomic"], "no-such-scenario"])
def test_a_model_that_is_none_is_refused(model):
    with pytest.raises(mf.ConfigError, match=r"(bounds\.model|scenario): "):
        mf.bounds(model)


def test_the_command_line_takes_ranges_and_velocity(capsys):
    from motionforce.cli import main

    args = ["bounds", "paper-holonomic", "--safety", "1", "--samples", "200"]
    assert main([*args, "--ranges", "[[1.0, 1.0]]", "--velocity", "[3]"]) == 0
    line = capsys.readouterr().out.strip()
    # at q1 = 1 only: ||G|| there; c3 found at its certified bound (C(q, .) is rank one)
    assert line.startswith("controller.bounds = [6, 0, 2, ")
    assert "# c1..c4 from 200 states, 0 skipped" in line
    assert "found 2 of at most 2" in line
    assert main([*args, "--velocity", "fast"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bounds.velocity" in err[0]
    assert main([*args, "--ranges", "[[0, 1], [0, 1]]"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bounds.ranges: has 2 ranges" in err[0]


def test_the_command_line_reports_skipped_states_with_their_reason(capsys, tmp_path):
    from motionforce.cli import main

    path = tmp_path / "kinova.toml"
    cfg = kinova("plane")
    # a file the command line validates in full: the controller sized for the robot
    controller = dataclasses.replace(cfg.controller, K=np.eye(6).tolist(), rho=[5.0] * 5)
    reference = dataclasses.replace(
        cfg.reference,
        amplitude=[0.0] * 5,
        omega=[1.0] * 5,
        phase=[0.0] * 5,
        offset=[KINOVA_Q0[k] for k in (0, 1, 3, 4, 5)],
    )
    cfg.replace(controller=controller, reference=reference).save(path)
    assert main(["bounds", str(path), "--samples", "100"]) == 0
    line = capsys.readouterr().out.strip()
    assert re.search(r"\d+ skipped \(\d+ where the plant cannot be evaluated\)", line), line
