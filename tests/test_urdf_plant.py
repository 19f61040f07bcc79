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


# --- the order of q, and q0 by joint name ---------------------------------------------

B1_Z1 = "b1_description/urdf/b1-z1.urdf"
"""A tree: a quadruped's four legs and an arm on its base, 18 moving joints."""


def b1_z1_on_a_plane(duration: float = 0.02) -> tuple[mf.Config, list[str], np.ndarray]:
    """The b1-z1's arm tip (link06) on the plane through it at a posture within the
    limits, under computed torque; the gripper locked. Returns the configuration
    (q0 a list in the order of q), the joint names and q0."""
    from motionforce import _core

    path = robots.path(B1_Z1)
    locked = {"jointGripper": 0.0}
    model = _core.RigidBodyModel(str(path), "link06", locked=locked)
    names = list(model.joint_names)
    q0 = np.zeros(len(names))
    posture = {"joint2": 1.2, "joint3": -1.0, "joint4": 0.3, "joint5": 0.2, "FR_thigh_joint": 0.7}
    for leg in ("FL", "FR", "RL", "RR"):
        posture[f"{leg}_calf_joint"] = -1.5
    for name, value in posture.items():
        q0[names.index(name)] = value
    z = float(model.tip_position(q0)[2])
    n = len(names)
    plant = mf.UrdfRobot(
        path=f"robot:{B1_Z1}",
        tip="link06",
        locked=locked,
        surface={"kind": "plane", "offset": z},
        q0=list(q0),
        qdot0=[0.0] * n,
    )
    base = mf.scenario("paper-holonomic")
    tracked, _ = _core.urdf_joints(base.replace(plant=plant).to_json())
    ctrl = dataclasses.replace(
        base.controller, law="computed-torque", K=(10.0 * np.eye(n)).tolist(), rho=[5.0] * (n - 1)
    )
    ref = dataclasses.replace(
        base.reference,
        amplitude=[0.05] * (n - 1),
        omega=[1.0] * (n - 1),
        phase=[np.pi / 2] * (n - 1),
        offset=[q0[k] - 0.05 for k in tracked],
        lambda_d=[10.0],
    )
    cfg = base.replace(plant=plant, controller=ctrl, reference=ref, duration=duration, dt=1e-4)
    return cfg, names, q0


def test_a_trees_joint_names_are_the_order_of_q_and_q0_by_name_is_the_same_run():
    cfg, names, q0 = b1_z1_on_a_plane()
    plant = cfg.plant
    assert plant.joint_names == tuple(names)
    # depth-first, a link's child joints by name: FL before FR, though the file
    # writes FR first
    text = robots.path(B1_Z1).read_text()
    assert text.index('"FR_hip_joint"') < text.index('"FL_hip_joint"')
    assert names[:6] == [f"F{s}_{p}_joint" for s in "LR" for p in ("hip", "thigh", "calf")]
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(robots.path(B1_Z1)))
    assert [n for n in model.names[1:] if n != "jointGripper"] == names
    listed = mf.simulate(cfg)
    np.testing.assert_array_equal(listed.q[0], q0)  # q in the order of joint_names
    assert listed.q[0, names.index("FR_thigh_joint")] == 0.7
    by_name = dict(zip(reversed(names), reversed(q0.tolist()), strict=True))
    named = cfg.replace(
        plant=dataclasses.replace(plant, q0=by_name, qdot0=dict.fromkeys(names, 0.0))
    )
    assert named.plant.start()[0].tolist() == q0.tolist()
    again = mf.simulate(named)
    for signal in ("q", "qdot", "tau", "lam"):
        np.testing.assert_array_equal(getattr(again, signal), getattr(listed, signal))
    # the same table in TOML, and set with with_value, is the same run
    text = named.to_toml()
    assert "[plant.q0]" in text
    from_toml = mf.Config.from_toml(text)
    np.testing.assert_array_equal(mf.simulate(from_toml).q, listed.q)
    with_value = cfg.with_value("plant.q0", by_name)
    np.testing.assert_array_equal(mf.simulate(with_value).q, listed.q)


def test_a_q0_table_names_each_moving_joint_once():
    cfg, names, q0 = b1_z1_on_a_plane()
    table = dict(zip(names, q0.tolist(), strict=True))
    without_joint4 = {k: v for k, v in table.items() if k != "joint4"}
    cases = [
        ({**table, "knee": 0.0}, r"plant\.q0\.knee: \"knee\" is not a moving joint"),
        ({**table, "jointGripper": 0.0}, r"plant\.q0\.jointGripper: \"jointGripper\" is a locked"),
        (without_joint4, r"plant\.q0: the table gives no value for joint \"joint4\""),
        ({**table, "joint2": float("nan")}, r"plant\.q0\.joint2: NaN"),
    ]
    for q0_table, message in cases:
        bad = cfg.replace(plant=dataclasses.replace(cfg.plant, q0=q0_table))
        with pytest.raises(mf.ConfigError, match=message):
            bad.validate()
    # a name given twice (JSON can hold it; TOML and a dict cannot)
    from motionforce import _core

    text = cfg.replace(plant=dataclasses.replace(cfg.plant, qdot0={"joint2": 0.0})).to_json()
    text = text.replace('{"joint2": 0.0}', '{"joint2": 0.0, "joint2": 1.0}')
    with pytest.raises(
        mf.ConfigError, match=r"plant\.qdot0\.joint2: joint \"joint2\" is given twice"
    ):
        _core.validate(text)


# --- the start on the surface ------------------------------------------------------


@pytest.mark.parametrize("gap", [1e-3, 0.05, 0.5, 5.0])
@pytest.mark.parametrize("kind", ["plane", "sphere", "point"])
def test_a_tip_off_the_surface_says_how_far_whatever_the_distance_and_surface(kind, gap):
    cfg, _ = ur5_on_a_plane("computed-torque")
    from motionforce import _core

    tip = np.asarray(
        _core.RigidBodyModel(str(robots.path("ur5")), "tool0").tip_position(cfg.plant.q0)
    )
    above = (tip + [0.0, 0.0, 0.3 + gap]).tolist()
    surface = {
        "plane": {"kind": "plane", "offset": float(tip[2]) + gap},
        "sphere": {"kind": "sphere", "center": above, "radius": 0.3},
        "point": {"kind": "point", "position": (tip + [gap, 0.0, 0.0]).tolist()},
    }[kind]
    bad = cfg.replace(plant=dataclasses.replace(cfg.plant, surface=surface))
    if kind == "point":  # three constraints: three tracked joints
        bad = bad.replace(
            controller=dataclasses.replace(bad.controller, rho=[5.0] * 3),
            reference=dataclasses.replace(
                bad.reference, amplitude=[0.0] * 3, omega=[1.0] * 3, phase=[0.0] * 3,
                offset=[0.0] * 3, lambda_d=[0.0] * 3,
            ),
        )  # fmt: skip
    shown = f"{gap:.3e}".rstrip("0").rstrip(".").replace(".e", "e")
    with pytest.raises(mf.ConfigError) as info:
        mf.simulate(bad)
    message = str(info.value)
    assert message.startswith("plant.q0: the tip is "), message
    assert abs(float(message.split()[4]) - gap) <= 1e-3 * gap, (message, shown)
    assert " m off the surface" in message


# --- joint limits -----------------------------------------------------------------


def ur5_with_a_tight_pan_limit(tmp_path, law: str = "computed-torque", duration: float = 1.0):
    """The UR5 on its plane, from a copy of its URDF whose shoulder pan joint may go
    down to -0.01 rad only: the reference takes it from 0 to 0.05 (cos t - 1)."""
    text = robots.path("ur5").read_text()
    pan = text.index('name="shoulder_pan_joint"')
    at = text.index('lower="-6.28318530718"', pan)
    text = text[:at] + 'lower="-0.01"' + text[at + len('lower="-6.28318530718"') :]
    path = tmp_path / "ur5_tight.urdf"
    path.write_text(text)
    cfg, tracked = ur5_on_a_plane(law, duration=duration)
    return cfg.replace(plant=dataclasses.replace(cfg.plant, path=str(path))), tracked


def test_a_run_past_a_joint_limit_warns_once_per_joint_and_keeps_it_on_the_result(tmp_path):
    cfg, _ = ur5_with_a_tight_pan_limit(tmp_path)
    with pytest.warns(mf.JointLimitWarning) as caught:
        r = mf.simulate(cfg)
    limit_warnings = [w.message for w in caught if isinstance(w.message, mf.JointLimitWarning)]
    assert len(limit_warnings) == 1
    (w,) = r.limit_warnings
    assert w.joint == "shoulder_pan_joint" and (w.lower, w.upper) == (-0.01, 6.28318530718)
    # the pan joint follows 0.05 (cos t - 1) closely: it passes -0.01 near t = 0.644 s
    assert 0.6 < w.t < 0.7 and w.value < -0.01
    pan = r.q[:, 0]
    first = np.argmax(pan < -0.01 - 1e-9)
    assert r.t[first - 1] <= w.t <= r.t[first]
    assert w.worst == pytest.approx(pan.min(), abs=1e-6) and w.t_worst == pytest.approx(1.0)
    assert "shoulder_pan_joint" in str(w) and "-0.01" in str(w)
    # within its limits, no warning
    loose, _ = ur5_on_a_plane("computed-torque")
    assert mf.simulate(loose).limit_warnings == ()


def test_stepping_warns_of_each_joint_once_and_the_command_line_prints_it(tmp_path, capsys):
    cfg, _ = ur5_with_a_tight_pan_limit(tmp_path)
    sim = mf.Simulator(cfg)
    sim.step(sim.total_steps // 4)  # t = 0.25 s: within the limit
    assert sim.result().limit_warnings == ()
    sim.step(sim.total_steps - sim.steps_taken)
    with pytest.warns(mf.JointLimitWarning, match="shoulder_pan_joint"):
        assert [w.joint for w in sim.result().limit_warnings] == ["shoulder_pan_joint"]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", mf.JointLimitWarning)
        sim.result()  # warned of once
    sim.reset()
    with pytest.warns(mf.JointLimitWarning):  # a new run warns again
        sim.run()
    from motionforce.cli import main

    toml = tmp_path / "tight.toml"
    cfg.save(toml)
    with warnings.catch_warnings():
        warnings.simplefilter("error", mf.JointLimitWarning)
        assert main(["run", str(toml)]) == 0
    out = capsys.readouterr().out
    assert "warning: joint 'shoulder_pan_joint' left its URDF limits" in out
    short = cfg.replace(duration=0.7)
    short.save(toml)
    assert main(["realtime", str(toml), "--rate", "1000", "--duration", "0.7"]) == 0
    assert "warning: joint 'shoulder_pan_joint' left its URDF limits" in capsys.readouterr().out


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


def test_locked_joints_that_leave_none_to_move_are_named():
    """Locking joints until the tip's constraint leaves none to move is
    plant.locked's doing, and the error names it, not the file."""
    cfg = mf.scenario("ur5-table").replace(duration=0.01)
    names = cfg.plant.joint_names
    for held in (names, names[:-1]):
        with pytest.raises(mf.ConfigError) as info:
            mf.simulate(cfg.with_value("plant.locked", {n: 0.0 for n in held}))
        assert info.value.field == "plant.locked", info.value
        assert f"holds {len(held)} joints" in str(info.value)
