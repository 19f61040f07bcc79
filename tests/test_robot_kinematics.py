"""motionforce.RigidBodyModel: a URDF robot's kinematics and rigid-body terms on
the core's model, the call that puts its tip on a surface (``place``) and the
plane through its tip (``plane_at``); and the snippets of docs/guide/urdf.md,
run as written."""

from __future__ import annotations

import dataclasses
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf
from motionforce import _core, robots

ROOT = Path(__file__).resolve().parents[1]

if not robots.available():
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

PANDA_LOCKED = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
# name: (path, tip, locked, a posture with the tip clear of the base)
ROBOTS = {
    "ur5": ("robot:ur5", "tool0", {}, [0.0, -1.3, 1.6, -1.87, -1.57, 0.0]),
    "panda": (
        "robot:panda",
        "panda_hand_tcp",
        PANDA_LOCKED,
        [0.1, -0.6, 0.05, -2.2, 0.05, 1.7, 0.8],
    ),
    "xarm7": (
        "robot:xarm_description/urdf/xarm7.urdf",
        "link_eef",
        {},
        [0.0, 0.3, 0.0, 0.9, 0.0, 0.6, 0.0],
    ),
}
ROUNDING = 1e-12
"""How close (m) the placed tip is to the surface."""


def robot(name: str) -> mf.RigidBodyModel:
    path, tip, locked, _ = ROBOTS[name]
    return mf.RigidBodyModel(path, tip, locked=locked or None)


def h(surface: dict, p: np.ndarray) -> float:
    """The surface's ``h(p)`` (m), written here from its definition."""
    if surface["kind"] == "plane":
        n = np.asarray(surface["normal"], dtype=float)
        return float(n @ p / np.linalg.norm(n) - surface["offset"])
    return float(np.linalg.norm(p - np.asarray(surface["center"])) - surface["radius"])


def surfaces(model: mf.RigidBodyModel, q: list[float]) -> dict[str, dict]:
    """A tilted plane and a sphere, each 3 cm from the tip at ``q``."""
    p = model.tip_position(q)
    n = np.array([0.2, -0.1, 1.0])
    u = n / np.linalg.norm(n)
    return {
        "plane": {"kind": "plane", "normal": n.tolist(), "offset": float(u @ p) - 0.03},
        "sphere": {
            "kind": "sphere",
            "center": (p + np.array([0.15, 0.1, -0.2])).tolist(),
            "radius": float(np.linalg.norm([0.15, 0.1, -0.2])) + 0.03,
        },
    }


@pytest.mark.parametrize("kind", ["plane", "sphere"])
@pytest.mark.parametrize("name", list(ROBOTS))
def test_place_puts_the_tip_on_the_surface(name, kind):
    model = robot(name)
    q_guess = ROBOTS[name][3]
    surface = surfaces(model, q_guess)[kind]
    assert abs(h(surface, model.tip_position(q_guess))) > 0.02
    q0 = model.place(q_guess, surface)
    assert q0.shape == (model.nq,)
    assert abs(h(surface, model.tip_position(q0))) < ROUNDING
    # one joint (the plant's default dependent one) moved, the tracked ones kept
    moved = np.flatnonzero(q0 != np.asarray(q_guess))
    assert len(moved) == 1
    tracked, dependent = _core.urdf_joints(mf.Config(plant=plant(name, surface, q0)).to_json())
    assert list(moved) == dependent
    # the plant starts there: its own check of q0 on the surface passes
    _core.urdf_place(mf.Config(plant=plant(name, surface, q0)).to_json())
    config(plant(name, surface, q0)).validate()


def config(plant: mf.PlantConfig) -> mf.Config:
    """The paper's holonomic scenario on ``plant``, its gains and reference sized
    for the robot (the reference holds the tracked joints)."""
    n = len(plant.q0)
    base = mf.scenario("paper-holonomic")
    tracked, _ = _core.urdf_joints(mf.Config(plant=plant).to_json())
    controller = dataclasses.replace(base.controller, K=np.eye(n).tolist(), rho=[5.0] * (n - 1))
    reference = dataclasses.replace(
        base.reference,
        amplitude=[0.0] * (n - 1),
        omega=[1.0] * (n - 1),
        phase=[0.0] * (n - 1),
        offset=[plant.q0[k] for k in tracked],
        lambda_d=[10.0],
    )
    return base.replace(plant=plant, controller=controller, reference=reference)


def plant(name: str, surface: dict, q0, dependent=None) -> mf.PlantConfig:
    path, tip, locked, _ = ROBOTS[name]
    keys = {"dependent": dependent} if dependent else {}
    return mf.UrdfRobot(  # type: ignore[attr-defined]
        path=path,
        tip=tip,
        locked=locked,
        surface=surface,
        q0=list(q0),
        qdot0=[0.0] * len(q0),
        **keys,
    )


@pytest.mark.parametrize("name", list(ROBOTS))
def test_place_solves_for_the_dependent_joints_named(name):
    model = robot(name)
    q_guess = ROBOTS[name][3]
    surface = surfaces(model, q_guess)["plane"]
    joint = model.joint_names[1]
    q0 = model.place(q_guess, surface, dependent=[joint])
    assert abs(h(surface, model.tip_position(q0))) < ROUNDING
    assert list(np.flatnonzero(q0 != np.asarray(q_guess))) == [1]


def test_place_holds_a_point():
    model = robot("ur5")
    q_guess = ROBOTS["ur5"][3]
    target = model.tip_position(q_guess) + [0.02, -0.01, 0.015]
    q0 = model.place(q_guess, {"kind": "point", "position": target.tolist()})
    assert np.linalg.norm(model.tip_position(q0) - target) < ROUNDING


@pytest.mark.parametrize("name", list(ROBOTS))
def test_a_surface_out_of_reach_is_an_error_saying_how_far(name):
    model = robot(name)
    q_guess = ROBOTS[name][3]
    p = model.tip_position(q_guess)
    far_plane = {"kind": "plane", "normal": [0, 0, 1], "offset": float(p[2]) + 5.0}
    with pytest.raises(mf.ConfigError, match=r"^surface: out of reach") as e:
        model.place(q_guess, far_plane)
    assert e.value.field == "surface"
    assert "the tip is 5 m off the surface there" in str(e.value)
    far_sphere = {"kind": "sphere", "center": (p + [10.0, 0, 0]).tolist(), "radius": 0.5}
    with pytest.raises(mf.ConfigError, match="the tip is 9.5 m off the surface there") as e:
        model.place(q_guess, far_sphere)
    assert e.value.field == "surface"


def test_place_checks_its_arguments():
    model = robot("ur5")
    q = ROBOTS["ur5"][3]
    plane = surfaces(model, q)["plane"]
    cases = [
        (lambda: model.place(q[:5], plane), mf.InputError, "q_guess"),
        (lambda: model.place([np.nan] * 6, plane), mf.InputError, "q_guess"),
        (lambda: model.place("q", plane), mf.InputError, "q_guess"),
        (lambda: model.place(q, "plane"), mf.ConfigError, "surface"),
        (lambda: model.place(q, {"kind": "cube"}), mf.ConfigError, "surface.kind"),
        (
            lambda: model.place(q, {"kind": "sphere", "center": [0, 0, 0]}),
            mf.ConfigError,
            "surface.radius",
        ),
        (
            lambda: model.place(q, {"kind": "sphere", "center": [0, 0, 0], "radius": -1}),
            mf.ConfigError,
            "surface.radius",
        ),
        (
            lambda: model.place(q, {"kind": "plane", "normal": [0, 0, 0]}),
            mf.ConfigError,
            "surface.normal",
        ),
        (lambda: model.place(q, plane, dependent=["nope"]), mf.ConfigError, "dependent[0]"),
        (lambda: model.place(q, plane, dependent="elbow_joint"), mf.ConfigError, "dependent"),
        (
            lambda: model.place(q, plane, dependent=["elbow_joint", "wrist_1_joint"]),
            mf.ConfigError,
            "dependent",
        ),
    ]
    for call, kind, field in cases:
        with pytest.raises(kind) as e:
            call()
        assert e.value.field == field, (field, str(e.value))
        assert str(e.value).startswith(f"{field}: "), str(e.value)


def test_the_constructor_checks_its_arguments(tmp_path):
    cases = [
        (lambda: mf.RigidBodyModel("", "tool0"), mf.ConfigError),
        (lambda: mf.RigidBodyModel("robot:ur5", ""), mf.ConfigError),
        (lambda: mf.RigidBodyModel("robot:ur5", "no_link"), mf.ConfigError),
        (lambda: mf.RigidBodyModel("robot:ur5", "tool0", point=[0, 0]), mf.InputError),
        (lambda: mf.RigidBodyModel("robot:ur5", "tool0", locked=[1]), mf.ConfigError),
        (lambda: mf.RigidBodyModel("robot:ur5", "tool0", payload=-1.0), mf.InputError),
        (lambda: mf.RigidBodyModel("robot:no_such_robot", "tool0"), mf.FileError),
        (lambda: mf.RigidBodyModel("/no/such/file.urdf", "tool0"), mf.FileError),
    ]
    for call, kind in cases:
        with pytest.raises(kind):
            call()
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="bad"><link name="a"/><joint/></robot>')
    with pytest.raises(mf.ConfigError, match="^path: ") as e:
        mf.RigidBodyModel(str(bad), "a")
    assert e.value.field == "path"
    with pytest.raises(mf.ConfigError, match="^tip: ") as e:
        mf.RigidBodyModel("robot:ur5", "no_link")
    assert e.value.field == "tip"
    model = robot("ur5")
    for call in [
        lambda: model.tip_position([0.0] * 5),
        lambda: model.D(None),
        lambda: model.C([0.0] * 6, [0.0] * 7),
        lambda: model.G([0.0] * 5 + [np.inf]),
        lambda: model.plane_at([0.0] * 6, normal=[0, 0, 0]),
    ]:
        with pytest.raises(mf.InputError):
            call()


@pytest.mark.parametrize("name", list(ROBOTS))
def test_plane_at_passes_through_the_tip(name):
    model = robot(name)
    q = ROBOTS[name][3]
    surface = model.plane_at(q, normal=[0.0, 0.0, 2.0])
    assert surface["kind"] == "plane"
    assert surface["normal"] == [0.0, 0.0, 1.0]
    assert abs(h(surface, model.tip_position(q))) < ROUNDING
    tilted = model.plane_at(q, normal=[1.0, 1.0, 1.0])
    assert abs(h(tilted, model.tip_position(q))) < ROUNDING
    # usable as plant.surface with q0 = q
    config(plant(name, surface, q)).validate()


@pytest.mark.parametrize("name", list(ROBOTS))
def test_the_terms_agree_with_pinocchio(name):
    pin = pytest.importorskip("pinocchio")
    model = robot(name)
    path, tip, locked, q_start = ROBOTS[name]
    full = pin.buildModelFromUrdf(str(robots.path(path.removeprefix("robot:"))))
    if locked:
        q_ref = pin.neutral(full)
        for joint, value in locked.items():
            q_ref[full.joints[full.getJointId(joint)].idx_q] = value
        full = pin.buildReducedModel(full, [full.getJointId(j) for j in locked], q_ref)
    assert [full.names[i] for i in range(1, full.njoints)] == model.joint_names
    assert all(j.nq == 1 for j in full.joints[1:])
    data = full.createData()
    frame = full.getFrameId(tip)
    rng = np.random.default_rng(30)
    for _ in range(4):
        q = np.asarray(q_start) + rng.uniform(-0.5, 0.5, model.nq)
        v = rng.uniform(-1.0, 1.0, model.nq)
        d = pin.crba(full, data, q)
        d = np.triu(d) + np.triu(d, 1).T
        np.testing.assert_allclose(model.D(q), d, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            model.C(q, v), pin.computeCoriolisMatrix(full, data, q, v), rtol=0, atol=1e-12
        )
        np.testing.assert_allclose(
            model.G(q), pin.computeGeneralizedGravity(full, data, q), rtol=0, atol=1e-12
        )
        pin.framesForwardKinematics(full, data, q)
        np.testing.assert_allclose(
            model.tip_position(q), data.oMf[frame].translation, rtol=0, atol=1e-12
        )
        jac = pin.computeFrameJacobian(full, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        np.testing.assert_allclose(model.tip_jacobian(q), jac, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_the_limits_are_the_files(name):
    pin = pytest.importorskip("pinocchio")
    model = robot(name)
    path, _, locked, _ = ROBOTS[name]
    full = pin.buildModelFromUrdf(str(robots.path(path.removeprefix("robot:"))))
    limits = model.limits
    assert list(limits) == model.joint_names
    for joint, limit in limits.items():
        k = full.joints[full.getJointId(joint)].idx_q
        assert limit.position == (full.lowerPositionLimit[k], full.upperPositionLimit[k])
        assert limit.velocity == full.velocityLimit[k]


def test_a_joint_without_limits_gives_none(tmp_path):
    urdf = tmp_path / "two.urdf"
    link = (
        '<link name="{}"><inertial><mass value="1"/><origin xyz="0 0 0.5"/>'
        '<inertia ixx="0.1" iyy="0.1" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )
    urdf.write_text(
        '<robot name="two">'
        + link.format("base")
        + link.format("a")
        + link.format("b")
        + '<joint name="j1" type="continuous"><parent link="base"/><child link="a"/>'
        '<axis xyz="0 1 0"/></joint>'
        '<joint name="j2" type="revolute"><parent link="a"/><child link="b"/>'
        '<origin xyz="0 0 1"/><axis xyz="0 1 0"/>'
        '<limit lower="-1" upper="2" effort="10" velocity="3"/></joint>'
        "</robot>"
    )
    model = mf.RigidBodyModel(str(urdf), "b")
    assert model.limits == {
        "j1": mf.JointLimit(position=None, velocity=None),
        "j2": mf.JointLimit(position=(-1.0, 2.0), velocity=3.0),
    }


def python_blocks(path: Path) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", path.read_text(), flags=re.S | re.M)


def test_every_snippet_of_the_urdf_guide_runs(tmp_path, monkeypatch):
    # the blocks run in order in one namespace, as a reader pastes them
    blocks = python_blocks(ROOT / "docs" / "guide" / "urdf.md")
    assert len(blocks) >= 3
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__urdf_guide__"}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning in a guide's snippet would mislead
        for block in blocks:
            assert "..." not in block, block
            exec(compile(block, str(ROOT / "docs" / "guide" / "urdf.md"), "exec"), namespace)
