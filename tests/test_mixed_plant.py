"""Mixed constraints: TIAGo of example-robot-data on its differential-drive base
with its hand held on a table (``tiago-wipe``). Along a recorded run, the
equations of motion (1) with ``J_h^T lambda_h + J_n^T lambda_n`` against Pinocchio
built with prismatic x, prismatic y and revolute z in front of the file, the table
and the rolling at rounding, ``lambda`` against the KKT solution of the same state,
Theorem 3's bound, the force held at 10 N, and the torque rule's two pure forms."""

from __future__ import annotations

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
ARM = ("torso_lift_joint", *(f"arm_{i}_joint" for i in range(1, 8)))
TIP = "hand_tool_link"
TABLE = 0.80
RADIUS = 0.0985


pytestmark = needs_robot(TIAGO)

DURATION = 3.0
"""The run the checks read (s): the start's transient, the circle and the drive under way."""


@cache
def run() -> mf.Result:
    return mf.simulate(mf.scenario("tiago-wipe").replace(duration=DURATION))


@cache
def pinocchio_model():
    """TIAGo in Pinocchio with prismatic x, y and revolute z in front, every joint
    but the torso, the arm and the wheels locked at 0."""
    return on_a_planar_root(robots.folder() / TIAGO, (*ARM, *WHEELS))


@cache
def layout():
    """Per coordinate of our q (x, y, theta, then the moving joints), Pinocchio's
    joint and whether it is a wheel (a continuous joint: cos, sin in Pinocchio's q)."""
    model = pinocchio_model()
    names = mf.scenario("tiago-wipe").plant.joint_names
    assert names[:3] == ("x", "y", "theta")
    return model, names


def pin_q(q: np.ndarray) -> np.ndarray:
    model, names = layout()
    out = pin.neutral(model)
    out[:3] = q[:3]
    for k, name in enumerate(names[3:], start=3):
        joint = model.joints[model.getJointId(name)]
        if name in WHEELS:
            out[joint.idx_q : joint.idx_q + 2] = [math.cos(q[k]), math.sin(q[k])]
        else:
            out[joint.idx_q] = q[k]
    return out


def pin_v(v: np.ndarray) -> np.ndarray:
    """Our velocity in Pinocchio's order (one entry per joint for both)."""
    model, names = layout()
    out = np.zeros(model.nv)
    out[:3] = v[:3]
    for k, name in enumerate(names[3:], start=3):
        out[model.joints[model.getJointId(name)].idx_v] = v[k]
    return out


def ours(v: np.ndarray) -> np.ndarray:
    """Pinocchio's velocity-space vector in our order."""
    model, names = layout()
    out = np.zeros(len(names))
    out[:3] = v[:3]
    for k, name in enumerate(names[3:], start=3):
        out[k] = v[model.joints[model.getJointId(name)].idx_v]
    return out


@cache
def drive():
    """The wheels' floor positions in the base frame, their axes' signs along the
    axle, the axle direction (right to left), from Pinocchio's placements."""
    model = pinocchio_model()
    at = [model.jointPlacements[model.getJointId(w)] for w in WHEELS]
    pos = [a.translation[:2] for a in at]
    axes = [a.rotation[:, 2] for a in at]
    u = (pos[0] - pos[1]) / np.linalg.norm(pos[0] - pos[1])
    return pos, [float(np.sign(a[:2] @ u)) for a in axes], u


def rolling(q: np.ndarray) -> np.ndarray:
    """J_n(q) (3 x n) from the geometry, in our order."""
    pos, sign, u = drive()
    _, names = layout()
    e = np.array([u[1], -u[0]])
    c, s = math.cos(q[2]), math.sin(q[2])
    rot = np.array([[c, -s], [s, c]])
    mid = 0.5 * (pos[0] + pos[1])

    def turn(p, d):
        return d @ np.array([-p[1], p[0]])

    j = np.zeros((3, len(names)))
    j[0, :2], j[0, 2] = rot @ u, turn(mid, u)
    for w in range(2):
        j[1 + w, :2], j[1 + w, 2] = rot @ e, turn(pos[w], e)
        j[1 + w, names.index(WHEELS[w])] = -sign[w] * RADIUS
    return j


def table(q: np.ndarray, qdot: np.ndarray | None = None):
    """h(q) = z_tip - TABLE (m), J_h (1 x n, ours) and, with qdot, J_h' q'."""
    model = pinocchio_model()
    data = model.createData()
    fid = model.getFrameId(TIP)
    qp = pin_q(q)
    v = np.zeros(model.nv) if qdot is None else pin_v(qdot)
    pin.forwardKinematics(model, data, qp, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    h = data.oMf[fid].translation[2] - TABLE
    jac = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)[2]
    drift = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    return h, ours(jac)[None, :], float(drift.linear[2])


def rows():
    r = run()
    return [np.asarray(getattr(r, k)) for k in ("q", "qdot", "qddot", "tau", "lam")]


def test_q_nu_and_lambda_are_stated():
    cfg = mf.scenario("tiago-wipe")
    assert cfg.plant.joint_names == ("x", "y", "theta", *ARM, *WHEELS)
    assert cfg.holonomic
    info = json.loads(_core.urdf_base(cfg._for_core()))
    names = cfg.plant.joint_names
    # nu: the wheels' rates, then the arm's tracked joints' (the torso is solved for)
    assert [names[k] for k in info["outputs"]] == [*WHEELS, *ARM[1:]]
    r = run()
    assert np.asarray(r.lam).shape[1] == 4 and np.asarray(r.e).shape[1] == 9


def test_the_equations_of_motion_are_pinocchios_with_both_forces():
    """(1): D q'' + C q' + G = B tau + J_h^T lambda_h + J_n^T lambda_n, to 1e-10 relative."""
    model = pinocchio_model()
    data = model.createData()
    worst = 0.0
    for q, qd, qdd, tau, lam in zip(*rows(), strict=True):
        lhs = ours(pin.rnea(model, data, pin_q(q), pin_v(qd), pin_v(qdd)))
        force = np.concatenate([[0.0, 0.0, 0.0], tau])
        contact = table(q)[1].T @ lam[:1] + rolling(q).T @ lam[1:]
        scale = max(np.abs(lhs).max(), np.abs(force).max(), np.abs(contact).max())
        worst = max(worst, np.abs(lhs - force - contact).max() / scale)
    assert worst < 1e-10


def test_the_table_and_the_rolling_hold_at_rounding():
    q, qd, *_ = rows()
    slip = max(np.abs(rolling(a) @ b).max() for a, b in zip(q, qd, strict=True))
    assert slip < 1e-13 * max(1.0, np.abs(qd).max())
    for a, b in list(zip(q, qd, strict=True))[::10]:
        h, jac, _ = table(a)
        assert abs(h) < 1e-12 and abs(float((jac @ b)[0])) < 1e-12
    assert np.max(run().residual) < 1e-13


def test_lambda_is_the_kkt_solution_of_the_recorded_state():
    """[D, -J^T; J, 0] [q''; lambda] = [B tau - C q' - G; -J' q'] every 30th row,
    J = [J_h; J_n]."""
    model = pinocchio_model()
    data = model.createData()
    q, qd, _, tau, lam = rows()
    n = q.shape[1]
    eps = 1e-6
    for k in range(0, len(q), 30):
        qp = pin_q(q[k])
        d = pin.crba(model, data, qp)
        d = np.triu(d) + np.triu(d, 1).T
        perm = [0, 1, 2] + [model.joints[model.getJointId(x)].idx_v for x in layout()[1][3:]]
        d = d[np.ix_(perm, perm)]
        bias = ours(pin.rnea(model, data, qp, pin_v(qd[k]), np.zeros(model.nv)))
        _, jh, drift = table(q[k], qd[k])
        jn = rolling(q[k])
        jn_rate = (rolling(q[k] + eps * qd[k]) - rolling(q[k] - eps * qd[k])) / (2 * eps)
        j = np.vstack([jh, jn])
        kkt = np.block([[d, -j.T], [j, np.zeros((4, 4))]])
        rhs = np.concatenate(
            [np.concatenate([[0.0] * 3, tau[k]]) - bias, [-drift], -jn_rate @ qd[k]]
        )
        solved = np.linalg.solve(kkt, rhs)[n:]
        assert np.abs(solved - lam[k]).max() <= 1e-6 * max(1.0, np.abs(lam[k]).max())


def test_the_hand_holds_10_n_while_the_base_drives():
    r = run()
    t, lam = np.asarray(r.t), np.asarray(r.lam)
    assert np.abs(lam[t > 1.0, 0] - 10.0).max() < 0.5
    # the base rolls along x, as the wheels' reference has it
    cfg = mf.scenario("tiago-wipe")
    want = basepath.floor_path(cfg, basepath.Line(length=1.0, duration=8.0), t)
    assert np.linalg.norm(np.asarray(r.q)[:, :2] - want[:, :2], axis=1).max() < 0.01


def test_theorem_3s_bound_holds_along_the_run():
    assert theory.theorem_margin(run()) >= 0.0


def test_the_torque_rule_is_one_for_the_three_kinds():
    """The held force enters only through J_h: the rolling rows of lambda are
    recorded, their force integral stays zero."""
    r = run()
    assert np.all(np.asarray(r.e_lam_int)[:, 1:] == 0.0)
    assert np.abs(np.asarray(r.e_lam_int)[:, 0]).max() > 0.0


def test_the_command_lines_summary_keeps_the_wheels_forces_apart():
    """The rolling rows have no desired force: the summary's max|e_lambda| is the
    surface's, and the wheels' forces are max|lambda_n|, each per third of the run."""
    from motionforce.cli import summary
    from motionforce.units import plant_units

    r = run()
    rolling = plant_units(mf.scenario("tiago-wipe")).rolling
    assert rolling == 3
    lines = summary(r, DURATION, True, rolling).splitlines()
    t, e_lam, lam = np.asarray(r.t), np.asarray(r.e_lam), np.asarray(r.lam)
    for line, (t0, t1) in zip(lines, ((0.0, 1.0), (1.0, 2.0), (2.0, 3.0)), strict=False):
        rows = (t >= t0) & (t <= t1)
        assert f"max|e_lambda| = {np.abs(e_lam[rows, 0]).max():.3e}" in line
        assert f"max|lambda_n| = {np.abs(lam[rows, 1:]).max():.3e}" in line
    # a fixed-base arm has no rolling rows
    assert plant_units(mf.scenario("ur5-table")).rolling == 0


def test_the_summary_needs_no_more_than_e_lam(capsys):
    """A run recording e_lam and not lam is summarised all the same."""
    from motionforce.cli import main

    args = ["run", "tiago-wipe", "--set", "duration=0.03", "--set", 'signals=["e", "e_lam", "tau"]']
    assert main(args) == 0
    assert "max|lambda_n| = " in capsys.readouterr().out


def test_the_figure_of_a_robot_on_a_rolling_base(tmp_path):
    """plot() draws a mixed plant's run (the base's path, the tracked
    coordinates' errors, the forces, the torques), and so does the command line;
    a fixed-base robot's figure would index the arm's joints into e, whose
    columns are the wheels' angles and the arm's tracked joints."""
    import matplotlib

    matplotlib.use("Agg")
    from motionforce.cli import main
    from motionforce.units import plant_units

    result = mf.simulate(mf.scenario("tiago-wipe").replace(duration=0.02))
    fig = result.plot(tmp_path / "wipe.png")
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0] == "the base's path on the floor"
    assert titles[1] == "tracking error"
    tracked = plant_units(result.config).tracked
    assert len(fig.axes[1].get_lines()) == result.e.shape[1] == len(tracked)
    assert (tmp_path / "wipe.png").stat().st_size > 0
    args = ["run", "tiago-wipe", "--set", "duration=0.02", "--plot", str(tmp_path / "cli.png")]
    assert main(args) == 0
    assert (tmp_path / "cli.png").stat().st_size > 0
