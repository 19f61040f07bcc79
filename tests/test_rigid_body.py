"""The core's rigid-body model (``motionforce._core.RigidBodyModel``) against
Pinocchio at 1000 random states of each of four robots: the UR5, the Panda (its
fingers locked) and Talos (a humanoid of 30 joints, its root link fixed and its
grippers locked: a tree of two legs, a torso, two arms and a head) of
example-robot-data, and tests/data/seven_joint.urdf (a tree with prismatic and
continuous joints).

Agreement is asked to ``|a - b|_max <= 1e-12 (1 + |b|_max)`` for each term:
``D``, ``C q' + G``, ``G``, ``C``, the tip point's position, its world-frame
linear Jacobian and ``J' q'``. Both sides compute in double precision by the
same recursions in different frames; what differs is rounding, some 1e-15 of
the largest entry.

The comparisons are skipped where Pinocchio (``pin`` on PyPI) or
example-robot-data is not installed. example-robot-data 6 ships the URDF files
only (no Python module): they are found through the package's installed files.
"""

from __future__ import annotations

import importlib.metadata
import json
import re
from pathlib import Path

import numpy as np
import pytest

from motionforce import _core, errors
from motionforce._core import RigidBodyModel

DATA = Path(__file__).parent / "data"
STATES = 1000
RTOL = 1e-12


def pinocchio():
    """Pinocchio, or a skip where it is not installed (the tests of bad
    arguments run without it)."""
    return pytest.importorskip("pinocchio")


def example_robot(relative: str) -> Path:
    """The file ``robots/<relative>`` of the installed example-robot-data."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    suffix = "example-robot-data/robots/" + relative
    for f in dist.files or []:
        if f.as_posix().endswith(suffix):
            return Path(str(dist.locate_file(f)))
    pytest.skip(f"example-robot-data has no {relative}")


class Reference:
    """Pinocchio's model of the same robot, with a frame at the tip point."""

    def __init__(self, urdf, tip, point, gravity, locked):
        pin = pinocchio()
        full = pin.buildModelFromUrdf(str(urdf))
        if locked:
            q_ref = pin.neutral(full)
            for name, value in locked.items():
                joint = full.joints[full.getJointId(name)]
                q_ref[joint.idx_q] = value
            ids = [full.getJointId(name) for name in locked]
            full = pin.buildReducedModel(full, ids, q_ref)
        self.model = full
        self.model.gravity.linear = np.asarray(gravity, dtype=float)
        tip_frame = self.model.frames[self.model.getFrameId(tip)]
        placement = tip_frame.placement * pin.SE3(np.eye(3), np.asarray(point, dtype=float))
        self.frame = self.model.addFrame(
            pin.Frame(
                "tip_point",
                tip_frame.parentJoint,
                self.model.getFrameId(tip),
                placement,
                pin.FrameType.OP_FRAME,
            )
        )
        self.data = self.model.createData()

    def configuration(self, q):
        """Pinocchio's configuration for angles ``q``: a continuous joint is
        the pair (cos, sin) there."""
        out = np.empty(self.model.nq)
        for joint in self.model.joints[1:]:
            angle = q[joint.idx_v]
            if joint.nq == 2:
                out[joint.idx_q : joint.idx_q + 2] = np.cos(angle), np.sin(angle)
            else:
                out[joint.idx_q] = angle
        return out

    def terms(self, q, v):
        pin = pinocchio()
        m, d = self.model, self.data
        qp = self.configuration(q)
        inertia = pin.crba(m, d, qp)
        # Older Pinocchio fills the upper triangle only.
        inertia = np.triu(inertia) + np.triu(inertia, 1).T
        out = {
            "D": inertia.copy(),
            "bias": pin.rnea(m, d, qp, v, np.zeros(m.nv)).copy(),
            "G": pin.computeGeneralizedGravity(m, d, qp).copy(),
            "C": pin.computeCoriolisMatrix(m, d, qp, v).copy(),
        }
        pin.forwardKinematics(m, d, qp, v, np.zeros(m.nv))
        pin.updateFramePlacements(m, d)
        out["position"] = d.oMf[self.frame].translation.copy()
        jac = pin.computeFrameJacobian(m, d, qp, self.frame, pin.LOCAL_WORLD_ALIGNED)
        out["J"] = jac[:3].copy()
        # computeFrameJacobian reran the kinematics at zero velocity.
        pin.forwardKinematics(m, d, qp, v, np.zeros(m.nv))
        acc = pin.getFrameClassicalAcceleration(m, d, self.frame, pin.LOCAL_WORLD_ALIGNED)
        out["Jdot_qdot"] = acc.linear.copy()
        return out


def ours(model: RigidBodyModel, q, v):
    return {
        "D": model.inertia(q),
        "bias": model.bias(q, v),
        "G": model.gravity_torque(q),
        "C": model.coriolis(q, v),
        "position": model.tip_position(q),
        "J": model.tip_jacobian(q),
        "Jdot_qdot": model.tip_jdot_qdot(q, v),
    }


def relative_error(a, b):
    return float(np.max(np.abs(a - b)) / (1.0 + np.max(np.abs(b))))


TALOS_GRIPPERS = {
    f"gripper_{side}_{joint}": 0.0
    for side in ("left", "right")
    for joint in (
        "joint",
        "motor_single_joint",
        "inner_single_joint",
        "inner_double_joint",
        "fingertip_1_joint",
        "fingertip_2_joint",
        "fingertip_3_joint",
    )
}
"""Talos's gripper joints, 7 a hand, 12 of them mimic joints (which the reader,
as Pinocchio by default, takes as independent): locked shut."""

ROBOTS = {
    "ur5": dict(
        urdf=lambda: example_robot("ur_description/urdf/ur5_robot.urdf"),
        tip="tool0",
        point=(0.01, -0.02, 0.15),
        gravity=(0.0, 0.0, -9.81),
        locked={},
    ),
    "panda": dict(
        urdf=lambda: example_robot("panda_description/urdf/panda.urdf"),
        tip="panda_hand_tcp",
        point=(0.0, 0.01, -0.02),
        gravity=(0.0, 0.0, -9.81),
        locked={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.035},
    ),
    "talos": dict(
        urdf=lambda: example_robot("talos_data/robots/talos_full_v2.urdf"),
        tip="gripper_right_base_link",
        point=(0.02, 0.01, -0.1),
        gravity=(0.0, 0.0, -9.81),
        locked=TALOS_GRIPPERS,
    ),
    # A tree whose file has textures without a file and point-mass links
    # written with rounding noise (1e-35 kg m^2), as urdfdom reads them.
    "icub": dict(
        urdf=lambda: example_robot("icub_description/robots/icub.urdf"),
        tip="r_hand",
        point=(0.01, 0.0, -0.05),
        gravity=(0.0, 0.0, -9.81),
        locked={},
    ),
    # 48 joints (wheels, torso, head, arm, a hand of 36), and a link bolted to
    # the fixed base with an inertia negative in the file (the antenna's
    # principal moment -3.5e-8 kg m^2): it never moves, so it plays no part.
    "tiago": dict(
        urdf=lambda: example_robot("tiago_description/robots/tiago.urdf"),
        tip="arm_7_link",
        point=(0.0, 0.02, 0.05),
        gravity=(0.0, 0.0, -9.81),
        locked={},
    ),
    "seven_joint": dict(
        urdf=lambda: DATA / "seven_joint.urdf",
        tip="tool_tip",
        point=(0.01, -0.02, 0.03),
        # Tilted, to check that gravity is taken as given.
        gravity=(0.5, -1.0, -9.7),
        locked={},
    ),
}


def build(name):
    spec = ROBOTS[name]
    urdf = spec["urdf"]()
    args = (spec["tip"], spec["point"], spec["gravity"], spec["locked"])
    return RigidBodyModel(str(urdf), *args), Reference(urdf, *args)


def compare(model, reference, states, seed):
    """The largest relative error of each term over ``states`` random states."""
    rng = np.random.default_rng(seed)
    worst: dict[str, float] = {}
    for _ in range(states):
        q = rng.uniform(-np.pi, np.pi, model.nq)
        v = rng.uniform(-2.0, 2.0, model.nq)
        got, want = ours(model, q, v), reference.terms(q, v)
        for key, b in want.items():
            worst[key] = max(worst.get(key, 0.0), relative_error(got[key], b))
    return worst


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_the_terms_agree_with_pinocchio(name):
    model, reference = build(name)
    assert model.joint_names == list(reference.model.names)[1:]
    assert model.nq == reference.model.nv
    worst = compare(model, reference, STATES, seed=2024)
    print(f"\n{name}: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    bad = {k: v for k, v in worst.items() if not v <= RTOL}
    assert not bad, f"{name}: relative errors over {RTOL}: {bad}"


def test_a_changed_inertia_is_seen(tmp_path):
    # The comparison can fail: one product of inertia of the Panda's fourth
    # link changed in our copy shows in D, C, G and C q' + G.
    text = example_robot("panda_description/urdf/panda.urdf").read_text()
    changed = text.replace('ixy="0.007796"', 'ixy="0.007797"', 1)
    assert changed != text
    path = tmp_path / "panda.urdf"
    path.write_text(changed)
    spec = ROBOTS["panda"]
    args = (spec["tip"], spec["point"], spec["gravity"], spec["locked"])
    model = RigidBodyModel(str(path), *args)
    reference = Reference(example_robot("panda_description/urdf/panda.urdf"), *args)
    worst = compare(model, reference, 20, seed=1)
    assert worst["D"] > 1e-8 and worst["C"] > 1e-8 and worst["bias"] > 1e-8
    assert worst["J"] < RTOL and worst["position"] < RTOL


def test_a_changed_inertia_on_another_branch_is_seen(tmp_path):
    # Talos's tip is on its right hand: a product of inertia of its left knee's
    # link, changed in our copy, shows in D and C q' + G, and the hand's
    # kinematics, on another branch of the tree, stay as they were.
    relative = "talos_data/robots/talos_full_v2.urdf"
    text = example_robot(relative).read_text()
    changed = text.replace('ixy="0.00043705397"', 'ixy="0.00053705397"', 1)
    assert changed != text
    path = tmp_path / "talos.urdf"
    path.write_text(changed)
    spec = ROBOTS["talos"]
    args = (spec["tip"], spec["point"], spec["gravity"], spec["locked"])
    model = RigidBodyModel(str(path), *args)
    worst = compare(model, Reference(example_robot(relative), *args), 20, seed=1)
    assert worst["D"] > 1e-6 and worst["C"] > 1e-6 and worst["bias"] > 1e-6
    assert worst["J"] < RTOL and worst["position"] < RTOL and worst["Jdot_qdot"] < RTOL


def one_joint_urdf(inertia: str, visual: str = "") -> str:
    """A revolute joint carrying link ``b`` of 1.3 kg, its ``<inertia>``
    attributes and ``<visual>`` as given."""
    return (
        "<robot name='x'><link name='a'/><link name='b'><inertial>"
        f"<origin xyz='0.1 0 0'/><mass value='1.3'/><inertia {inertia}/></inertial>{visual}"
        "</link><joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
        "<axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
        "</robot>"
    )


def test_a_texture_without_a_filename_is_read(tmp_path):
    path = tmp_path / "textured.urdf"
    inertia = "ixx='1e-3' iyy='1e-3' izz='1e-3' ixy='0' ixz='0' iyz='0'"
    visual = "<visual><geometry><box size='0.1 0.1 0.1'/></geometry><material name='m'>"
    visual += "<texture/></material></visual>"
    path.write_text(one_joint_urdf(inertia, visual))
    assert RigidBodyModel(str(path), "b").nq == 1


def test_an_inertia_zero_but_for_rounding_is_a_point_mass(tmp_path):
    path = tmp_path / "point_mass.urdf"
    path.write_text(one_joint_urdf("ixx='0' iyy='0' izz='0' ixy='0' ixz='2.40741e-35' iyz='0'"))
    model = RigidBodyModel(str(path), "b")
    # a point mass of 1.3 kg at 0.1 m from the axis
    assert model.inertia([0.0])[0, 0] == pytest.approx(1.3 * 0.1**2, rel=1e-12)


def test_bad_arguments_raise_the_projects_errors(tmp_path):
    urdf = str(DATA / "seven_joint.urdf")
    with pytest.raises(errors.FileError) as e:
        RigidBodyModel(str(tmp_path / "missing.urdf"), "tool")
    assert "missing.urdf" in e.value.path
    with pytest.raises(errors.ConfigError) as e:
        RigidBodyModel(urdf, "no_such_link")
    assert e.value.field == "tip"
    with pytest.raises(errors.ConfigError) as e:
        RigidBodyModel(urdf, "tool", locked={"nope": 0.0})
    assert e.value.field == "locked.nope"
    with pytest.raises(errors.ConfigError) as e:
        RigidBodyModel(urdf, "tool", locked={"elbow": "straight"})
    assert e.value.field == "locked.elbow"
    with pytest.raises(errors.ConfigError) as e:
        RigidBodyModel(urdf, "tool", point=(1.0, 2.0))
    assert e.value.field == "point"
    with pytest.raises(errors.ConfigError) as e:
        RigidBodyModel(urdf, "tool", gravity=[0.0, np.inf, -9.81])
    assert e.value.field == "gravity[1]"
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(errors.ConfigError) as e:
        RigidBodyModel(str(broken), "a")
    assert e.value.field == "urdf_path" and "not a URDF" in str(e.value)
    floating = tmp_path / "floating.urdf"
    floating.write_text(
        "<robot name='x'><link name='a'/><link name='b'/>"
        "<joint name='free' type='floating'><parent link='a'/><child link='b'/></joint>"
        "</robot>"
    )
    with pytest.raises(errors.ConfigError, match="floating base"):
        RigidBodyModel(str(floating), "b")

    model = RigidBodyModel(urdf, "tool")
    with pytest.raises(errors.InputError) as e:
        model.inertia(np.zeros(6))
    assert e.value.field == "q"
    with pytest.raises(errors.InputError) as e:
        model.bias(np.zeros(7), [0, 0, np.nan, 0, 0, 0, 0])
    assert e.value.field == "qdot[2]"
    assert model.tip_jacobian(np.zeros(7)).shape == (3, 7)
    assert model.coriolis(np.zeros(7), np.ones(7)).shape == (7, 7)


def example_robot_files() -> list[Path]:
    """Every URDF file of the installed example-robot-data."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    files = [Path(str(dist.locate_file(f))) for f in dist.files or []]
    return sorted(f for f in files if f.suffix == ".urdf" and "/robots/" in f.as_posix())


def test_every_urdf_pinocchio_loads_loads():
    # Each of example-robot-data's URDFs that Pinocchio reads (68 of 69 in
    # version 6; one has no robot name) is a model here too, with Pinocchio's
    # number of joints and a symmetric D: one loop over the files, some 3 s in
    # all (it reads each file twice and evaluates D once), every failure listed.
    pin = pinocchio()
    loaded, failed = 0, []
    for path in example_robot_files():
        try:
            reference = pin.buildModelFromUrdf(str(path))
        except Exception:  # noqa: BLE001 - Pinocchio refuses the file: not asked of us
            continue
        root = reference.frames[1].name  # the root link: always a valid tip
        try:
            model = RigidBodyModel(str(path), root)
        except errors.MotionForceError as e:
            failed.append(f"{path.name}: {e}")
            continue
        assert model.nq == reference.nv, path
        d = model.inertia(np.linspace(-1.0, 1.0, model.nq))
        assert np.all(np.isfinite(d)) and np.allclose(d, d.T), path
        loaded += 1
    assert not failed, "\n".join(failed)
    assert loaded >= 68


def test_a_robots_root_and_the_links_bolted_to_it_are_not_judged(tmp_path):
    # Romeo's root ``body`` has a principal moment of -0.021 kg m^2; it never
    # moves on a fixed base. Its hips lie 0.56% of their scale below zero:
    # clamped, and noted as physically wrong, as are a shoulder's and an elbow's
    # principal moments, which break the triangle inequality.
    path = example_robot("romeo_description/urdf/romeo_laas_small.urdf")
    cfg = json.dumps({"plant": {"kind": "urdf", "path": str(path), "tip": "body"}})
    notes = {n.split("'")[1]: n for n in _core.urdf_notes(cfg)}
    assert sorted(notes) == [
        "LElbowYaw_link",
        "LHipPitch_link",
        "LShoulderYaw_link",
        "RHipPitch_link",
    ], notes
    assert "-0.00272" in notes["LHipPitch_link"], notes
    assert "clamped to 0 (0.56% of the link's scale" in notes["LHipPitch_link"], notes
    assert "triangle inequality" in notes["LElbowYaw_link"], notes
    # the clamped hips: D positive semi-definite (to rounding) at any state
    model = RigidBodyModel(str(path), "body")
    for q in np.random.default_rng(3).uniform(-1, 1, (20, model.nq)):
        mu = np.linalg.eigvalsh(model.inertia(q))
        assert mu[0] >= -1e-12 * mu[-1]
    # the same inertia on the moving link of a one-joint arm is refused, and on
    # the root, or bolted to it, plays no part
    bad = (
        '<inertia ixx="0.0564204" ixy="7.26322e-05" ixz="-0.0575115" iyy="0.0521042" '
        'iyz="-3.39086e-05" izz="0.021185"/>'
    )
    good = '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'

    def arm(base: str, bolted: str, moving: str) -> Path:
        file = tmp_path / "arm.urdf"
        file.write_text(
            f"""<robot name="r">
            <link name="base"><inertial><mass value="5"/>{base}</inertial></link>
            <link name="plate"><inertial><mass value="1"/>{bolted}</inertial></link>
            <link name="arm"><inertial><mass value="5"/>{moving}</inertial></link>
            <joint name="bolt" type="fixed"><parent link="base"/><child link="plate"/></joint>
            <joint name="j" type="continuous"><parent link="plate"/><child link="arm"/>
              <origin xyz="0 0 0.1"/></joint></robot>"""
        )
        return file

    assert RigidBodyModel(str(arm(bad, bad, good)), "arm").nq == 1
    with pytest.raises(errors.ConfigError, match="link 'arm'.*negative at the link's scale"):
        RigidBodyModel(str(arm(good, good, bad)), "arm")
    model = RigidBodyModel(str(arm(good, good, bad)), "arm", locked={"j": 0.0})
    assert model.nq == 0


def test_axes_at_extreme_scales_are_the_same_joints(tmp_path):
    # Every axis of the seven-joint tree scaled by 2e-162 (its squares
    # underflow) or 1e160 (they overflow) gives the same model, term by term.
    text = (DATA / "seven_joint.urdf").read_text()
    model = RigidBodyModel(str(DATA / "seven_joint.urdf"), "tool_tip", point=(0.01, 0.0, 0.02))
    rng = np.random.default_rng(7)
    states = [(rng.uniform(-2, 2, model.nq), rng.uniform(-2, 2, model.nq)) for _ in range(20)]

    def scaled(match: re.Match[str]) -> str:
        return 'xyz="' + " ".join(repr(float(x) * factor) for x in match[1].split()) + '"'

    for factor in (2e-162, 1e160, 5e-300, 1e300):
        path = tmp_path / "scaled.urdf"
        path.write_text(re.sub(r'(?<=<axis )xyz="([^"]*)"', scaled, text))
        other = RigidBodyModel(str(path), "tool_tip", point=(0.01, 0.0, 0.02))
        for q, v in states:
            got, want = ours(other, q, v), ours(model, q, v)
            for key in want:
                assert relative_error(got[key], want[key]) < 1e-13, (factor, key)
