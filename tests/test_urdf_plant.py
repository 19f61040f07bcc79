"""A URDF robot as a plant: the UR5 of example-robot-data holding its tool on a
horizontal plane, checked against Pinocchio's equations of motion along the run."""

from __future__ import annotations

import dataclasses
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf
from conftest import ur5_on_a_plane
from motionforce import robots

if "ur5" not in robots.available():
    pytest.skip("the robots extra (example-robot-data) is not installed", allow_module_level=True)


def test_the_tool_stays_on_the_plane_and_obeys_pinocchios_equations():
    pin = pytest.importorskip("pinocchio")
    cfg, tracked = ur5_on_a_plane("computed-torque")
    r = mf.simulate(cfg)
    assert np.max(r.residual) < 1e-9
    # computed torque with the exact model: the tracked joints follow the reference
    assert r.max_abs("e") < 1e-6
    assert abs(r.lam[-1, 0] - 10.0) < 0.5
    model = pin.buildModelFromUrdf(str(robots.path("ur5")))
    data = model.createData()
    frame = model.getFrameId("tool0")
    worst = 0.0
    for i in range(0, len(r), max(1, len(r) // 50)):
        q, v, a = r.q[i], r.qdot[i], r.qddot[i]
        # (1): D q'' + C q' + G = tau + J^T lambda, J = n^T (tool0's linear Jacobian)
        lhs = pin.rnea(model, data, q, v, a)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jac = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        rhs = r.tau[i] + jac[2] * r.lam[i, 0]
        worst = max(worst, float(np.max(np.abs(lhs - rhs)) / (1 + np.max(np.abs(rhs)))))
        # the tool on the plane
        assert abs(data.oMf[frame].translation[2] - cfg.plant.surface["offset"]) < 1e-10
    assert worst < 1e-10, worst


def test_the_adaptive_law_holds_the_tool_on_the_plane():
    cfg, _ = ur5_on_a_plane("adaptive", duration=2.0)
    r = mf.simulate(cfg)
    assert np.max(r.residual) < 1e-9
    # from zero estimates the arm sags at first (max |e| 0.085, 0.098, 0.109 rad over
    # [0, 0.5], [0.5, 1], [1, 2] s) while the PI loop brings the force from 43.6 N at
    # the start down toward the 10 N asked (17.0 N at 2 s)
    assert r.max_abs("e") < 0.15
    lam = r.lam[:, 0]
    assert np.all(np.diff(lam[len(lam) // 2 :]) < 0) and 10.0 < lam[-1] < 20.0


def test_bad_robot_tables_name_their_key():
    cfg, _ = ur5_on_a_plane("adaptive")
    for changes, field in [
        ({"tip": "no_such_link"}, "plant.tip"),
        ({"dependent": ["no_such_joint"]}, "plant.dependent[0]"),
        ({"q0": [0.0] * 5}, "plant.q0"),
        ({"surface": {"kind": "plane", "normal": [0, 0, 0]}}, "plant.surface.normal"),
        ({"path": "robot:no-such-robot"}, "no-such-robot"),
    ]:
        bad = cfg.replace(plant=dataclasses.replace(cfg.plant, **changes))
        with pytest.raises(mf.MotionForceError, match=re.escape(field)):
            mf.simulate(bad)


def test_a_run_that_blows_up_is_a_divergence_not_a_bad_input():
    """Under (7) with the estimated bounds at 1 kHz the robust term's gain is far
    past the zero-order hold's limit and the arm's velocity reaches infinity within
    a few periods: the run reports a DivergenceError at that time, not an InputError
    of the rigid-body model that then refuses the state."""
    cfg, _ = ur5_on_a_plane("robust", duration=0.2)
    cfg.controller.bounds = [4.557, 0.0, 1.342, 57.73, 0.0]
    cfg = cfg.replace(mode="sampled", control_period=1e-3)
    with pytest.warns(mf.StiffnessWarning), pytest.raises(mf.DivergenceError) as info:
        mf.simulate(cfg)
    assert 0.0 < info.value.t < 0.2


def _unblocking(fifo):
    """A process that opens ``fifo`` for writing after a few seconds, so that a
    reader that waits on it (the defect this guards against, with the GIL held)
    fails rather than hangs the suite. Killed at the end."""
    import subprocess

    return subprocess.Popen(["sh", "-c", f"sleep 5; : > '{fifo}'"])


def test_a_path_that_is_no_regular_file_is_refused_at_once(tmp_path):
    # A FIFO (which would block every reader), a link to one, a device, a
    # directory, a sparse file past the limit: each refused at once by every
    # way in, naming plant.path and the file.
    import os

    pytest.importorskip("mujoco")
    from motionforce import _core, _files, _mjcf

    cfg, _ = ur5_on_a_plane("adaptive", duration=0.01)
    fifo = tmp_path / "robot.urdf"
    os.mkfifo(fifo)
    link = tmp_path / "link.urdf"
    link.symlink_to(fifo)
    big = tmp_path / "big.urdf"
    with open(big, "wb") as f:
        f.truncate(_core.URDF_MAX_BYTES + 1)
    assert _core.URDF_MAX_BYTES == 64 * 2**20
    cases = [
        (fifo, "not a regular file"),
        (link, "not a regular file"),
        ("/dev/null", "not a regular file"),
        (tmp_path, "is a directory"),
        (big, "more than 64 MiB, the most a URDF file may have"),
    ]
    writer = _unblocking(fifo)
    try:
        for path, reason in cases:
            bad = cfg.replace(plant=dataclasses.replace(cfg.plant, path=str(path)))
            for call in (
                mf.simulate,
                lambda c: c.validate(),
                mf.Simulator,
                lambda c: mf.bounds(c, samples=10),
            ):
                with pytest.raises(mf.ConfigError, match=re.escape(reason)) as e:
                    call(bad)
                assert e.value.field == "plant.path" and str(path) in str(e.value)
            with pytest.raises(mf.FileError, match=re.escape(reason)):
                _core.RigidBodyModel(str(path), "tool0")
            with pytest.raises(mf.ConfigError, match=re.escape(reason)):
                _mjcf.model_for(bad)  # checked by the core first
            with pytest.raises(mf.FileError, match=re.escape(reason)):
                _files.read_urdf(path)  # what model_for reads the file with
    finally:
        writer.kill()
        writer.wait()


def test_a_plane_normal_at_any_scale_is_the_same_plane():
    # [0, 0, 1e200] (its square overflows) and [0, 0, 1e-200] (it underflows)
    # are the normal [0, 0, 1]: the same run, to the bit.
    cfg, _ = ur5_on_a_plane("adaptive", duration=0.02)
    want = mf.simulate(cfg)
    for scale in (1e200, 1e-200, 5e-324, 1.7e308):
        surface = dict(cfg.plant.surface, normal=[0.0, 0.0, scale])
        got = mf.simulate(cfg.replace(plant=dataclasses.replace(cfg.plant, surface=surface)))
        assert np.array_equal(got.q, want.q), scale
        assert np.array_equal(got.lam, want.lam), scale
    for normal in ([0.0, 0.0, 0.0], [0.0, -0.0, 0.0]):
        surface = dict(cfg.plant.surface, normal=normal)
        with pytest.raises(mf.ConfigError, match="plant.surface.normal"):
            mf.simulate(cfg.replace(plant=dataclasses.replace(cfg.plant, surface=surface)))


def test_a_physically_wrong_link_warns_once_per_file(tmp_path):
    # A moving link whose principal moments break the triangle inequality (1, 1
    # and 3 kg m^2) is simulated as written, with one UrdfWarning per file
    # naming the link and the values.
    text = (Path(__file__).parent / "data" / "seven_joint.urdf").read_text()
    wrong = text.replace(
        '<inertia ixx="0.004" ixy="0.0002" ixz="-0.0003" iyy="0.012" iyz="0.0001" izz="0.011"/>',
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/>',
    )
    assert wrong != text
    path = tmp_path / "wrong.urdf"
    path.write_text(wrong)
    plant = mf.UrdfRobot(path=str(path), tip="tool_tip", q0=[0.1] * 7, qdot0=[0.0] * 7)
    cfg = mf.scenario("paper-holonomic").replace(plant=plant)
    with pytest.warns(mf.UrdfWarning) as record:
        cfg.to_json()
    [w] = record
    assert w.message.path == str(path)
    assert "link 'link3'" in str(w.message) and "1, 1, 3 kg m^2" in str(w.message)
    assert "triangle inequality" in str(w.message)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cfg.to_json()  # once per file
        sound = Path(__file__).parent / "data" / "seven_joint.urdf"
        cfg.replace(plant=dataclasses.replace(plant, path=str(sound))).to_json()
