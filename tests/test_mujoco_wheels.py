"""The controller driving MuJoCo models of TIAGo on its wheels, made by model_for:
the wheels roll on the floor by their contacts' friction, and the base follows the
path of the library's own run; the mixed plant's tool holds the table as the
library's does."""

from __future__ import annotations

import dataclasses
import re
import warnings
from functools import cache

import numpy as np
import pytest

import motionforce as mf
from conftest import needs_robot
from motionforce import _core, _mjcf, robots

mujoco = pytest.importorskip("mujoco")
mfm = pytest.importorskip("motionforce.mujoco")

TIAGO = "tiago_description/robots/tiago.urdf"


needs_tiago = needs_robot(TIAGO)


def quiet_run(run, *args):
    """A run whose controller's drift record and stiffness warnings are not what
    is tested (MuJoCo's contacts give by their softness)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mf.ConstraintDriftWarning)
        warnings.simplefilter("ignore", mf.StiffnessWarning)
        return run(*args)


@cache
def tiago_base():
    """tiago-base over 10 s, sampled at its 1 kHz control period: MuJoCo's run (RK4 at
    the configuration's dt, 5e-4 s), the library's sampled run and its continuous
    one (the scenario as it is)."""
    cfg = mf.scenario("tiago-base").replace(duration=10.0)
    sampled = cfg.replace(mode="sampled")
    mj = quiet_run(mfm.simulate, mfm.model_for(sampled), sampled)
    return mj, quiet_run(mf.simulate, sampled), quiet_run(mf.simulate, cfg)


@needs_tiago
def test_tiago_base_in_mujoco_follows_the_librarys_path_within_a_centimetre():
    mj, lib, continuous = tiago_base()
    assert np.array_equal(mj.t, lib.t)
    # measured: 1.6e-4 m at 10 s (the wheels' contacts creep by their softness)
    assert np.max(np.linalg.norm(mj.q[:, :2] - lib.q[:, :2], axis=1)) < 0.01
    assert np.max(np.abs(mj.q[:, 2] - lib.q[:, 2])) < 1e-3
    # the continuous run records every 20 steps of 5e-4 s, the sampled every 20
    # periods of 1e-3 s: every other row of the first is a row of the second
    same = continuous.q[::2]
    assert np.allclose(continuous.t[::2], mj.t, rtol=0, atol=1e-12)
    assert np.max(np.linalg.norm(mj.q[:, :2] - same[:, :2], axis=1)) < 0.01
    # the base has moved: a good part of the circle
    assert np.linalg.norm(mj.q[-1, :2]) > 1.0


@needs_tiago
def test_tiago_base_in_mujoco_records_the_force_as_the_library():
    """A base whose tip holds nothing controls no force: its e_lam is lambda itself,
    in MuJoCo's record as in the library's (lambda_d, at its default, is not read)."""
    mj, lib, _ = tiago_base()
    assert np.array_equal(mj.e_lam, mj.lam)
    assert np.array_equal(lib.e_lam, lib.lam)


@needs_tiago
def test_tiago_base_in_mujoco_rolls_without_slipping_by_contact():
    mj, lib, _ = tiago_base()
    # |J_n q'| of the plant's rolling rows along MuJoCo's run: the contacts' creep,
    # measured up to 2.4e-5 m/s
    assert np.max(mj.residual) < 1e-4
    # the ground's forces converted from the contacts: the lateral one on the axle,
    # M v^2 / R ~ 2.8 N at 0.2 m/s on the circle, as the library's, before the
    # sampled loop's held torque chatters at 8.7 s (both hosts)
    settled = (mj.t > 4.0) & (mj.t < 8.0)
    assert np.max(np.abs(mj.lam[settled, 0] - lib.lam[settled, 0])) < 0.05


@needs_tiago
@pytest.mark.parametrize(
    ("base", "q0"),
    [
        ({"track": 0.45}, [0.0, 0.0, 0.0, 0.0, 0.0]),  # wider than the wheels' origins
        ({"radius": 0.11}, [0.0, 0.0, 0.0, 0.0, 0.0]),  # larger than their cylinders
        ({}, [1.0, -0.5, 0.7, 0.3, -0.2]),  # placed off the floor's origin
    ],
)
def test_a_base_given_its_track_radius_or_place_rolls_as_the_librarys(base, q0):
    """The wheels touch the floor where the plant's rolling rows have them: at
    ``track / 2`` from the axle's midpoint, ``radius`` below their centres."""
    cfg = mf.scenario("tiago-base").replace(mode="sampled", duration=3.0)
    given = dataclasses.replace(cfg.plant.base, **base)
    cfg = cfg.replace(plant=dataclasses.replace(cfg.plant, base=given, q0=q0))
    mj = quiet_run(mfm.simulate, mfm.model_for(cfg), cfg)
    lib = quiet_run(mf.simulate, cfg)
    # measured: within 4.9e-5 m and 9.1e-6 rad over 3 s (each 1.7 cm and more off
    # with the wheels at the file's places)
    assert np.max(np.linalg.norm(mj.q[:, :2] - lib.q[:, :2], axis=1)) < 1e-3
    assert np.max(np.abs(mj.q[:, 2] - lib.q[:, 2])) < 1e-4
    assert np.linalg.norm(lib.q[-1, :2] - lib.q[0, :2]) > 0.3


BOT = """<robot name="bot">
  <link name="base"><inertial><origin xyz="-0.05 0 0.1"/><mass value="5"/>
    <inertia ixx="0.1" iyy="0.12" izz="0.15" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="lw"><inertial><mass value="0.3"/>
    <inertia ixx="0.001" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.05" length="0.02"/></geometry></collision></link>
  <link name="rw"><inertial><mass value="0.3"/>
    <inertia ixx="0.001" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.05" length="0.02"/></geometry></collision></link>
  <joint name="lj" type="continuous"><parent link="base"/><child link="lw"/>
    <origin xyz="0.02 0.15 0.05"/><axis xyz="0 1 0"/></joint>
  <joint name="rj" type="continuous"><parent link="base"/><child link="rw"/>
    <origin xyz="0.02 -0.15 0.05"/><axis xyz="0 -1 0"/></joint>
</robot>"""
"""A 5.6 kg robot on two wheels of 5 cm whose axes point opposite ways (the right
one's along -y), its root link on the floor, its centre of mass behind the axle."""


def test_a_small_robot_on_two_wheels_rolls_as_the_librarys(tmp_path):
    """Not TIAGo: any URDF's differential-drive base, placed off the origin, on a
    circle of 0.5 m at 0.2 m/s; the loop at 2 kHz (at tiago-base's 1 kHz this light
    robot's loop is too stiff for the held torque in either host)."""
    from motionforce import basepath

    path = tmp_path / "bot.urdf"
    path.write_text(BOT)
    cfg = mf.scenario("tiago-base")
    base = dataclasses.replace(cfg.plant.base, left="lj", right="rj")
    plant = dataclasses.replace(
        cfg.plant, path=str(path), locked={}, base=base, q0=[0.3, 0.2, 0.4, 0.0, 0.0]
    )
    cfg = cfg.replace(plant=plant, mode="sampled", duration=3.0, dt=2.5e-4, control_period=5e-4)
    times = [k * 0.02 for k in range(200)]
    circle = basepath.Circle(radius=0.5, speed=0.2, ramp=1.0)
    cfg = cfg.replace(reference=basepath.base_path_reference(cfg, circle, times), record_every=40)
    mj = quiet_run(mfm.simulate, mfm.model_for(cfg), cfg)
    lib = quiet_run(mf.simulate, cfg)
    # measured: 4.6e-5 m and 1.8e-6 rad
    assert np.max(np.linalg.norm(mj.q[:, :2] - lib.q[:, :2], axis=1)) < 1e-3
    assert np.max(np.abs(mj.q[:, 2] - lib.q[:, 2])) < 1e-4
    assert np.linalg.norm(lib.q[-1, :2] - lib.q[0, :2]) > 0.3


@needs_tiago
def test_tiago_wipe_in_mujoco_holds_the_table_as_the_library():
    """2.5 s of tiago-wipe sampled at its dt (1e-4 s): the sampled loop at the
    scenario's 1 kHz control period is unstable in either host (the wrist's light
    links: docs/theory.md, the stiffness ratio), so the period is the step."""
    cfg = mf.scenario("tiago-wipe").replace(
        mode="sampled", control_period=1e-4, duration=2.5, record_every=100
    )
    mj = quiet_run(mfm.simulate, mfm.model_for(cfg), cfg)
    lib = quiet_run(mf.simulate, cfg)
    assert np.array_equal(mj.t, lib.t)
    # measured over the whole 10 s: the base's path within 4.2e-7 m, its heading
    # within 3.9e-6 rad
    assert np.max(np.linalg.norm(mj.q[:, :2] - lib.q[:, :2], axis=1)) < 1e-5
    assert np.max(np.abs(mj.q[:, 2] - lib.q[:, 2])) < 1e-4
    # the normal force after the first second: within 8.7e-3 N of the library's over
    # 10 s (the contact's give), and the tool never lets go of the table
    after = mj.t >= 1.0
    assert np.count_nonzero(after) > 10
    assert np.max(np.abs(mj.lam[after, 0] - lib.lam[after, 0])) < 0.03
    assert np.min(mj.lam[after, 0]) > 9.5
    # the ground's forces on the wheels: within 3.4e-4 N over 10 s
    assert np.max(np.abs(mj.lam[after, 1:] - lib.lam[after, 1:])) < 5e-3
    # the rolling rows have no desired force: e_lam is lambda_n there, as in the library
    assert np.array_equal(mj.e_lam[:, 1:], mj.lam[:, 1:])
    assert np.array_equal(lib.e_lam[:, 1:], lib.lam[:, 1:])
    assert np.allclose(mj.e_lam[:, 0], mj.lam[:, 0] - cfg.reference.lambda_d[0])


@needs_tiago
def test_locked_joints_are_welded_where_the_plant_holds_them():
    """TIAGo's torso (a slide) and arm_4_joint (a hinge) locked away from 0: MuJoCo's
    hand is where the library's kinematics with those joints held put it."""
    path = str(robots.folder() / TIAGO)
    locked = {"torso_lift_joint": 0.15, "arm_4_joint": 0.8, "arm_6_joint": -0.5}
    robot = _core.RigidBodyModel(path, "hand_tool_link", None, None, locked)
    spec = _mjcf._urdf_spec({"path": path})
    spec.body("hand_tool_link").add_site(name="probe")
    _mjcf._lock(spec, locked)
    model = spec.compile()
    names = [model.joint(j).name for j in range(model.njnt)]
    assert not set(locked) & set(names)
    data = mujoco.MjData(model)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "probe")
    adr = [model.jnt_qposadr[names.index(name)] for name in robot.joint_names]
    for k in range(3):
        q = 0.3 * np.sin(np.arange(robot.nq) + k)
        data.qpos[adr] = q
        mujoco.mj_kinematics(model, data)
        assert np.allclose(data.site_xpos[site], robot.tip_position(q), atol=1e-12)


def urdf_without_left_wheel_collision(tmp_path):
    text = (robots.folder() / TIAGO).read_text()
    start = text.index('<link name="wheel_left_link">')
    end = text.index("</link>", start)
    link = re.sub(r"<collision>.*?</collision>", "", text[start:end], flags=re.S)
    path = tmp_path / "tiago.urdf"
    path.write_text(text[:start] + link + text[end:])
    return path


@needs_tiago
def test_a_wheel_without_a_cylinder_or_radius_is_refused_by_name(tmp_path):
    cfg = mf.scenario("tiago-base")
    path = urdf_without_left_wheel_collision(tmp_path)
    bare = cfg.replace(plant=dataclasses.replace(cfg.plant, path=str(path)))
    with pytest.raises(mf.ConfigError) as info:
        mfm.model_for(bare)
    assert info.value.field == "plant.base.radius"
    # given, the radius is the wheels'
    given = dataclasses.replace(bare.plant.base, radius=0.0985)
    model = mfm.model_for(bare.replace(plant=dataclasses.replace(bare.plant, base=given)))
    wheel = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "wheel_left_joint")
    assert model.geom_size[wheel, 0] == 0.0985
    # the core's own checks, before MuJoCo sees the file
    for key, value in (
        ("radius", -0.1),
        ("track", 0.0),
        ("left", "torso_lift_joint"),  # locked
        ("right", "no_such_joint"),
    ):
        bad = dataclasses.replace(cfg.plant.base, **{key: value})
        with pytest.raises(mf.ConfigError) as info:
            mfm.model_for(cfg.replace(plant=dataclasses.replace(cfg.plant, base=bad)))
        assert info.value.field == f"plant.base.{key}"


@needs_tiago
def test_an_actuator_on_the_bases_planar_root_is_refused():
    """x, y, theta move by the wheels' contacts; the plant's torque drives the rest."""
    cfg = mf.scenario("tiago-base").replace(mode="sampled")
    model = mfm.model_for(cfg)
    assert [model.actuator(a).name for a in range(model.nu)] == [
        "wheel_right_joint",
        "wheel_left_joint",
    ]
    model.actuator_trnid[0, 0] = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "theta")
    with pytest.raises(mf.InputError) as info:
        mfm.Bridge(model, cfg)
    assert info.value.field == "actuation"
    assert "theta" in str(info.value)


@pytest.mark.parametrize(
    ("link", "inertia"),
    [
        ("lw", 'ixx="0.001" iyy="0.001" izz="0.003"'),  # against the triangle inequality
        ("lw", 'ixx="0.001" iyy="-0.002" izz="0.001"'),  # a negative moment
        ("base", 'ixx="0.1" iyy="0.1" izz="0.3"'),  # the rolling base's own link
    ],
)
def test_a_moving_link_whose_inertia_no_body_has_is_refused_by_name(tmp_path, link, inertia):
    """MuJoCo refuses such an inertia: on a welded link it is replaced (the link is
    part of the moving body it is welded to), on a moving one it is an error."""
    start = BOT.index(f'<link name="{link}">')
    old = BOT[BOT.index("<inertia ", start) : BOT.index("/>", BOT.index("<inertia ", start))]
    path = tmp_path / "bot.urdf"
    path.write_text(BOT.replace(old, f'<inertia {inertia} ixy="0" ixz="0" iyz="0"', 1))
    plant = {"path": str(path), "base": {"kind": "differential-drive"}}
    with pytest.raises(mf.ConfigError, match=rf"link '{link}' moves") as err:
        _mjcf._urdf_spec(plant)
    assert err.value.field == "plant.path"
    # welded: the left wheel locked, or the base on a fixed base
    locked = {"path": str(path), "locked": {"lj": 0.0}}
    if link == "lw":
        _mjcf._urdf_spec(locked).compile()
    else:
        _mjcf._urdf_spec({"path": str(path)}).compile()
