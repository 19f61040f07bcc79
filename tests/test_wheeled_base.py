"""A URDF robot on a differential-drive base (TIAGo of example-robot-data,
``tiago-base``): the equations of motion (1) with ``J^T lambda`` against
Pinocchio built with prismatic x, prismatic y and revolute z in front of the
file, the rolling constraints at rounding, ``lambda`` against the KKT solution,
the adaptive law (20)-(21) converging within Theorem 3's bound, and the wheel
reference of a base path (motionforce.basepath)."""

from __future__ import annotations

import dataclasses
import json
import math
from functools import cache

import numpy as np
import pytest

import motionforce as mf
from conftest import needs_robot, on_a_planar_root
from motionforce import _core, basepath, robots, theory

pin = pytest.importorskip("pinocchio")

TIAGO = "tiago_description/robots/tiago.urdf"
WHEELS = ("wheel_left_joint", "wheel_right_joint")
RADIUS = 0.0985
"""The wheels' collision cylinders (m): the default radius."""


pytestmark = needs_robot(TIAGO)


@cache
def run() -> mf.Result:
    """tiago-base over 10 s."""
    return mf.simulate(mf.scenario("tiago-base").replace(duration=10.0))


@cache
def pinocchio_model():
    """TIAGo in Pinocchio with prismatic x, prismatic y and revolute z in front,
    every joint but the wheels locked at 0."""
    model = on_a_planar_root(robots.folder() / TIAGO, WHEELS)
    assert list(model.names) == ["universe", "root_joint", *WHEELS]
    return model


def pin_q(q: np.ndarray) -> np.ndarray:
    """Our q = [x, y, theta, wheel_left, wheel_right] as Pinocchio's (cos, sin per wheel)."""
    return np.concatenate([q[:3], [math.cos(q[3]), math.sin(q[3]), math.cos(q[4]), math.sin(q[4])]])


@cache
def geometry():
    """From Pinocchio's placements: the wheels' floor positions in the base frame,
    their axes' signs along the axle, the axle direction (right to left)."""
    model = pinocchio_model()
    at = [model.jointPlacements[model.getJointId(w)] for w in WHEELS]
    pos = [a.translation[:2] for a in at]
    axes = [a.rotation[:, 2] for a in at]  # RUBZ: about the joint frame's z
    u = (pos[0] - pos[1]) / np.linalg.norm(pos[0] - pos[1])
    sign = [float(np.sign(a[:2] @ u)) for a in axes]
    return pos, sign, u


def constraint(q: np.ndarray) -> np.ndarray:
    """J(q) (3 x 5) written here from the geometry: no sideways slip at the axle's
    midpoint, each wheel rolling, unit coefficients on (x', y') so that lambda is in N."""
    pos, sign, u = geometry()
    e = np.array([u[1], -u[0]])
    c, s = math.cos(q[2]), math.sin(q[2])
    rot = np.array([[c, -s], [s, c]])
    mid = 0.5 * (pos[0] + pos[1])

    def turn(p, d):  # d . (z x p)
        return d @ np.array([-p[1], p[0]])

    j = np.zeros((3, 5))
    j[0, :2], j[0, 2] = rot @ u, turn(mid, u)
    for w in range(2):
        j[1 + w, :2], j[1 + w, 2] = rot @ e, turn(pos[w], e)
        j[1 + w, 3 + w] = -sign[w] * RADIUS
    return j


def constraint_rate(q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    """J'(q, q') by central differences along q' (J depends on theta alone)."""
    eps = 1e-6
    return (constraint(q + eps * qdot) - constraint(q - eps * qdot)) / (2 * eps)


def rows():
    r = run()
    return [np.asarray(getattr(r, k)) for k in ("q", "qdot", "qddot", "tau", "lam")]


def test_q_is_the_planar_base_then_the_moving_joints():
    cfg = mf.scenario("tiago-base")
    assert cfg.plant.joint_names == ("x", "y", "theta", *WHEELS)
    assert not cfg.holonomic
    assert cfg.plant.base.kind == "differential-drive"


def test_the_equations_of_motion_are_pinocchios_with_the_ground_forces():
    """(1): D q'' + C q' + G = B tau + J^T lambda along the run, to 1e-10 relative."""
    model = pinocchio_model()
    data = model.createData()
    worst = 0.0
    for q, qd, qdd, tau, lam in zip(*rows(), strict=True):
        lhs = pin.rnea(model, data, pin_q(q), qd, qdd)
        force = np.concatenate([[0.0, 0.0, 0.0], tau])
        ground = constraint(q).T @ lam
        scale = max(np.abs(lhs).max(), np.abs(force).max(), np.abs(ground).max(), 1e-300)
        worst = max(worst, np.abs(lhs - force - ground).max() / scale)
    assert worst < 1e-10


def test_the_wheels_roll_without_slipping_at_rounding():
    q, qd, *_ = rows()
    slip = max(np.abs(constraint(a) @ b).max() for a, b in zip(q, qd, strict=True))
    assert slip < 1e-13 * max(1.0, np.abs(qd).max())
    assert np.max(run().residual) < 1e-13


def test_lambda_is_the_kkt_solution_of_the_recorded_state():
    """[D, -J^T; J, 0] [q''; lambda] = [B tau - C q' - G; -J' q'] at every 50th row."""
    model = pinocchio_model()
    data = model.createData()
    q, qd, _, tau, lam = rows()
    for k in range(0, len(q), 50):
        qp = pin_q(q[k])
        d = pin.crba(model, data, qp)
        d = np.triu(d) + np.triu(d, 1).T
        h = pin.rnea(model, data, qp, qd[k], np.zeros(5))
        j = constraint(q[k])
        kkt = np.block([[d, -j.T], [j, np.zeros((3, 3))]])
        rhs = np.concatenate(
            [np.concatenate([[0.0] * 3, tau[k]]) - h, -constraint_rate(q[k], qd[k]) @ qd[k]]
        )
        solved = np.linalg.solve(kkt, rhs)[5:]
        assert np.abs(solved - lam[k]).max() <= 1e-7 * max(1.0, np.abs(lam[k]).max())


def test_lambda_is_the_ground_force_that_moves_the_centre_of_mass():
    """lambda in N: the lateral force on the axle along u and the wheels' longitudinal
    forces along e sum to M a_com on the floor (Pinocchio's centre of mass), and on
    the circle the lateral force is about M v^2 / R (the centre of mass is off the axle)."""
    model = pinocchio_model()
    data = model.createData()
    mass = sum(i.mass for i in model.inertias)
    _, sign, u = geometry()
    e = np.array([u[1], -u[0]])
    for q, qd, qdd, _, lam in list(zip(*rows(), strict=True))[1::25]:
        pin.centerOfMass(model, data, pin_q(q), qd, qdd)
        c, s = math.cos(q[2]), math.sin(q[2])
        rot = np.array([[c, -s], [s, c]])
        ground = rot @ u * lam[0] + rot @ e * (lam[1] + lam[2])
        assert np.abs(ground - mass * data.acom[0][:2]).max() < 1e-9 * max(
            1.0, np.abs(ground).max()
        )
    t, lam = np.asarray(run().t), np.asarray(run().lam)
    assert np.allclose(lam[t > 5.0, 0], mass * 0.2**2 / 1.0, rtol=0.1)


def test_the_law_converges_within_theorem_3s_bound():
    r = run()
    e = np.abs(np.asarray(r.e))
    t = np.asarray(r.t)
    assert e.max() < 0.2
    assert e[t > 9.0].max() < 1e-3
    assert theory.theorem_margin(r) >= 0.0


def test_the_base_follows_the_circle_from_its_wheels():
    """x, y follow the wheels with no feedback on them: within 1 cm of the path
    the reference rolls, at 1 m from the circle's centre to 5 mm, over a turn."""
    cfg = mf.scenario("tiago-base")
    r = mf.simulate(cfg)
    t, q = np.asarray(r.t), np.asarray(r.q)
    want = basepath.floor_path(cfg, basepath.Circle(radius=1.0, speed=0.2, ramp=2.0), t)
    assert np.linalg.norm(q[:, :2] - want[:, :2], axis=1).max() < 0.011
    assert np.abs(np.linalg.norm(q[:, :2] - [0.0, 1.0], axis=1) - 1.0).max() < 5e-3
    assert q[-1, 2] > 2 * math.pi - 0.1  # one turn


def test_the_reference_of_a_path_turns_the_wheels_by_its_arc():
    cfg = mf.scenario("tiago-base")
    pos, sign, _ = geometry()
    track = float(np.linalg.norm(pos[0] - pos[1]))
    t = np.linspace(0.0, 4.0, 41)
    line = basepath.base_path_reference(cfg, basepath.Line(length=1.0, duration=4.0), t)
    z = np.asarray(line.values)
    assert np.allclose(z[-1], [sign[0] / RADIUS, sign[1] / RADIUS], rtol=1e-14)
    circle = basepath.Circle(radius=2.0, speed=0.5)
    z = np.asarray(basepath.base_path_reference(cfg, circle, t).values)
    s, turn = 0.5 * t, 0.5 * t / 2.0
    assert np.allclose(z[:, 0], sign[0] * (s - track / 2 * turn) / RADIUS, rtol=1e-13)
    assert np.allclose(z[:, 1], sign[1] * (s + track / 2 * turn) / RADIUS, rtol=1e-13)
    # sampled points along the same circle give the same wheels to the sampling's order
    xy = basepath.floor_path(cfg, circle, t)[:, :2]
    points = basepath.Points(times=t.tolist(), points=xy.tolist())
    zp = np.asarray(basepath.base_path_reference(cfg, points, t).values)
    assert np.abs(zp - z).max() < 1e-3


def test_points_off_the_base_are_refused():
    cfg = mf.scenario("tiago-base")
    sideways = basepath.Points(times=[0.0, 1.0], points=[[0.0, 0.0], [0.0, 1.0]])
    with pytest.raises(mf.InputError, match="off the base's heading"):
        basepath.base_path_reference(cfg, sideways, [0.0, 1.0])
    elsewhere = basepath.Points(times=[0.0, 1.0], points=[[1.0, 0.0], [2.0, 0.0]])
    with pytest.raises(mf.InputError, match="starts 1 m from the axle's midpoint"):
        basepath.base_path_reference(cfg, elsewhere, [0.0, 1.0])
    with pytest.raises(mf.ConfigError, match="plant.base.kind"):
        basepath.base_path_reference(mf.scenario("ur5-table"), basepath.Line(1.0, 1.0), [0, 1])


def test_a_fixed_base_written_out_is_the_robot_as_before():
    """``base = {kind = "fixed"}`` is the default: the record is the same bit for bit."""
    cfg = mf.scenario("ur5-table").replace(duration=0.05)
    text = cfg.to_toml()
    assert '[plant.base]\nkind = "fixed"\n' in text
    without = text.replace('[plant.base]\nkind = "fixed"\n', "")
    assert "[plant.base]" not in without
    a, b = mf.simulate(cfg), mf.simulate(mf.Config.from_toml(without))
    for name in ("q", "qdot", "tau", "lam"):
        assert np.array_equal(np.asarray(getattr(a, name)), np.asarray(getattr(b, name)))


def test_the_radius_and_track_default_to_the_files_and_can_be_given():
    cfg = mf.scenario("tiago-base")
    pos, _, _ = geometry()
    info = json.loads(_core.urdf_base(cfg._for_core()))
    assert info["radius"] == RADIUS
    assert info["track"] == pytest.approx(float(np.linalg.norm(pos[0] - pos[1])), rel=1e-15)
    assert info["track"] == pytest.approx(0.4044, rel=1e-12)
    base = dataclasses.replace(cfg.plant.base, radius=0.1, track=0.5)
    given = cfg.replace(plant=dataclasses.replace(cfg.plant, base=base))
    info = json.loads(_core.urdf_base(given._for_core()))
    assert (info["radius"], info["track"]) == (0.1, 0.5)
