"""Other robots as URDF plants in a closed loop: the Panda with its fingers locked
and tests/data/seven_joint.urdf (prismatic and continuous joints), each holding its
tip point on the horizontal plane through its start under computed torque, and
Talos (30 joints, a tree) holding its right hand there under the adaptive law
(15)-(16). Along the runs the tip stays on the plane and Pinocchio's equations of
motion (1) hold with the recorded q'', tau and lambda."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_rigid_body import ROBOTS, Reference

import motionforce as mf
from motionforce._core import RigidBodyModel

START = {
    "panda": [0.1, -0.6, 0.05, -2.2, 0.05, 1.7, 0.8],
    "seven_joint": [0.3, 0.47, 0.64, 0.81, 0.98, 0.15, 0.25],
    # legs, torso, left arm, right arm (its shoulder and elbow bent), head
    "talos": [
        *(0.3, -0.262, 0.0, 0.654, -0.4, 0.262),
        *(-0.131, -0.262, 0.0, 0.654, -0.4, 0.262),
        *(0.3, 0.013),
        *(0.196, 0.724, -0.4, -0.556, 0.3, -0.4, 0.34),
        *(0.3, -0.724, 0.5, -0.556, -0.4, 0.5, 0.3),
        *(0.039, 0.5),
    ],
}
"""Starting postures, over the moving joints in the order of q (depth-first, a link's
child joints by name: RigidBodyModel.joint_names)."""


def on_a_plane(name: str, law: str = "computed-torque", duration: float = 0.5):
    spec = ROBOTS[name]
    urdf = str(spec["urdf"]())
    args = (spec["tip"], spec["point"], spec["gravity"], spec["locked"])
    model = RigidBodyModel(urdf, *args)
    q0 = np.asarray(START[name][: model.nq])
    z = float(model.tip_position(q0)[2])
    plant = mf.UrdfRobot(  # type: ignore[attr-defined]
        path=urdf,
        tip=spec["tip"],
        point=list(spec["point"]),
        gravity=list(spec["gravity"]),
        locked=dict(spec["locked"]),
        surface={"kind": "plane", "normal": [0.0, 0.0, 1.0], "offset": z},
        q0=q0.tolist(),
        qdot0=[0.0] * model.nq,
    )
    tracked, _ = mf._core.urdf_joints(mf.Config(plant=plant).to_json())
    r = len(tracked)
    base = mf.scenario("paper-holonomic")
    ctrl = dataclasses.replace(
        base.controller, law=law, K=(10.0 * np.eye(model.nq)).tolist(), rho=[5.0] * r
    )
    ref = dataclasses.replace(
        base.reference,
        amplitude=[0.05] * r,
        omega=[2.0] * r,
        phase=[np.pi / 2] * r,
        offset=[float(q0[k]) - 0.05 for k in tracked],
        lambda_d=[5.0],
    )
    cfg = base.replace(plant=plant, controller=ctrl, reference=ref, duration=duration)
    return cfg, Reference(urdf, *args), z


def equations_of_motion_error(r, ref, z):
    """The largest relative residual of Pinocchio's equations of motion (1), D q''
    + C q' + G = tau + J^T lambda, at some 40 rows of run ``r``, the tip checked
    on the plane z at each."""
    pin = pytest.importorskip("pinocchio")
    worst = 0.0
    for i in range(0, len(r), max(1, len(r) // 40)):
        q, v, a = r.q[i], r.qdot[i], r.qddot[i]
        qp = ref.configuration(q)
        lhs = pin.rnea(ref.model, ref.data, qp, v, a)
        jac = pin.computeFrameJacobian(ref.model, ref.data, qp, ref.frame, pin.LOCAL_WORLD_ALIGNED)
        rhs = r.tau[i] + jac[2] * r.lam[i, 0]
        worst = max(worst, float(np.max(np.abs(lhs - rhs)) / (1 + np.max(np.abs(rhs)))))
        pin.framesForwardKinematics(ref.model, ref.data, qp)
        assert abs(ref.data.oMf[ref.frame].translation[2] - z) < 1e-10
    return worst


@pytest.mark.parametrize("name", ["panda", "seven_joint"])
def test_the_tip_stays_on_the_plane_and_obeys_pinocchios_equations(name):
    pytest.importorskip("pinocchio")
    cfg, ref, z = on_a_plane(name)
    r = mf.simulate(cfg)
    assert r.t[-1] == pytest.approx(cfg.duration)
    assert np.max(r.residual) < 1e-9
    # computed torque with the exact model: the tracked joints follow the reference
    assert r.max_abs("e") < 1e-6
    worst = equations_of_motion_error(r, ref, z)
    assert worst < 1e-10, worst


def test_talos_holds_its_hand_on_a_plane_under_the_adaptive_law():
    # A tree: the right hand's constraint couples the arm, the legs and the head
    # only through D and C q' + G, which the equations below check in full.
    pytest.importorskip("pinocchio")
    cfg, ref, z = on_a_plane("talos", "adaptive", duration=0.2)
    r = mf.simulate(cfg)
    assert r.t[-1] == pytest.approx(cfg.duration)
    assert np.all(np.isfinite(r.tau)) and np.max(np.abs(r.qdot)) > 1e-2
    # the hand stays on the plane to rounding
    assert np.max(r.residual) < 1e-14
    worst = equations_of_motion_error(r, ref, z)
    assert worst < 1e-10, worst


def test_the_robust_law_runs_the_panda():
    # (seven_joint's lightest link, 1e-3 kg m^2 or so, would need dt near 2e-7 s)
    cfg, _, _ = on_a_plane("panda", "robust", duration=0.2)
    est = mf.bounds(cfg, samples=200)
    robust = cfg.replace(
        controller=dataclasses.replace(
            cfg.controller, bounds=list(est.c), delta=mf.Schedule(kind="constant", scale=5.0)
        ),
        dt=1e-5,
    )
    r = mf.simulate(robust)
    assert np.max(r.residual) < 1e-9 and np.all(np.isfinite(r.tau))
    assert r.max_abs("e") < 0.05
