"""docs/conventions.md's rows for the ``urdf`` plant, held on runs: the UR5's tool0 on a
plane, a sphere and a point. From each run's recorded q, q', q'' and tau, Pinocchio's
equations of motion give the constraint's generalized force ``D q'' + C q' + G - tau``;
the Cartesian force on the tip that produces it through the tip's Jacobian is the one
the table states: ``lambda n`` on a plane, ``lambda u`` on a sphere with ``u = (p - c) /
|p - c|`` pointing outward, ``lambda`` itself at a point, in N."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import motionforce as mf

pin = pytest.importorskip("pinocchio")


@pytest.fixture(scope="module")
def ur5():
    from motionforce import _core, robots

    try:
        path = str(robots.path("ur5"))
    except mf.MissingDependencyError:
        pytest.skip("needs the robots extra")
    cfg = mf.scenario("ur5-table").replace(duration=0.05)
    p0 = _core.RigidBodyModel(path, "tool0").tip_position(cfg.plant.q0)
    model = pin.buildModelFromUrdf(path)
    return cfg, np.asarray(p0), model, model.createData(), model.getFrameId("tool0")


def force_on_tip(ur5, r, k):
    """The Cartesian force on tool0 (N, base frame) at row k of run r that the
    constraint's generalized force ``D q'' + C q' + G - tau`` (Pinocchio's) is, and
    the tip's position (m)."""
    _, _, model, data, frame = ur5
    q, v, a, tau = r.q[k], r.qdot[k], r.qddot[k], r.tau[k]
    f = pin.rnea(model, data, q, v, a) - tau
    jac = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
    force, *_ = np.linalg.lstsq(jac.T, f, rcond=None)
    assert np.allclose(jac.T @ force, f, atol=1e-9 * (1 + np.max(np.abs(f))))
    pin.framesForwardKinematics(model, data, q)
    return force, data.oMf[frame].translation.copy()


def run(ur5, surface, lambda_d):
    cfg = ur5[0]
    cfg = cfg.replace(plant=dataclasses.replace(cfg.plant, surface=surface))
    return mf.simulate(cfg.with_value("reference.lambda_d", lambda_d))


TILTED = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])


@pytest.mark.parametrize(
    "normal, lambda_d",
    [([0.0, 0.0, 1.0], 10.0), (TILTED.tolist(), 10.0), ([0.0, 0.0, -1.0], -10.0)],
    ids=["up", "tilted", "down"],
)
def test_on_a_plane_lambda_is_the_normal_force_on_the_tip(ur5, normal, lambda_d):
    n = np.asarray(normal)
    r = run(ur5, {"kind": "plane", "normal": normal, "offset": float(n @ ur5[1])}, [lambda_d])
    for k in (len(r) // 2, len(r) - 1):
        force, _ = force_on_tip(ur5, r, k)
        lam = r.lam[k, 0]
        assert np.allclose(force, lam * n, atol=1e-8 * (1 + abs(lam)))
    # pressing on the table from above: lambda has lambda_d's sign, the table pushes
    # the tool up and the tool presses down on it
    assert np.sign(r.lam[-1, 0]) == np.sign(lambda_d)
    assert force[2] > 0


@pytest.mark.parametrize("side", ["outside", "inside"])
def test_on_a_sphere_a_positive_lambda_pushes_the_tip_outward(ur5, side):
    # the tip on top of a ball of radius 0.2 m (outside), or at the bottom of a
    # spherical shell of that radius (inside)
    centre = ur5[1] + np.array([0.0, 0.0, -0.2 if side == "outside" else 0.2])
    r = run(ur5, {"kind": "sphere", "center": centre.tolist(), "radius": 0.2}, [10.0])
    for k in (len(r) // 2, len(r) - 1):
        force, p = force_on_tip(ur5, r, k)
        u = (p - centre) / np.linalg.norm(p - centre)
        lam = r.lam[k, 0]
        assert np.allclose(force, lam * u, atol=1e-8 * (1 + abs(lam)))
    # lambda_d = 10 pushes outward: on the ball the tool is pushed up (it presses on
    # the ball); in the shell it is pushed down, so holding it against gravity's pull
    # takes lambda < 0
    assert (r.lam[-1, 0] > 0) == (side == "outside")


def test_at_a_point_lambda_is_the_force_on_the_tip(ur5):
    cfg, p0 = ur5[0], ur5[1]
    plant = dataclasses.replace(cfg.plant, surface={"kind": "point", "position": p0.tolist()})
    zeros = [0.0] * 3
    ref = mf.Reference(kind="sinusoid", amplitude=zeros, omega=[1.0] * 3, phase=zeros)
    cfg = cfg.replace(plant=plant, reference=dataclasses.replace(ref, offset=zeros))
    cfg = cfg.with_values(
        [
            ("controller.rho", [5.0] * 3),
            ("controller.K_lambda", [0.1] * 3),
            ("controller.K_I", [20.0] * 3),
            ("reference.lambda_d", [10.0, 0.0, -5.0]),
        ]
    )
    tracked, _ = mf._core.urdf_joints(cfg.to_json())
    r = mf.simulate(cfg.with_value("reference.offset", [cfg.plant.q0[k] for k in tracked]))
    for k in (len(r) // 2, len(r) - 1):
        force, _ = force_on_tip(ur5, r, k)
        assert np.allclose(force, r.lam[k], atol=1e-8 * (1 + np.max(np.abs(r.lam[k]))))


def test_on_the_rolling_disk_lambda_is_the_grounds_horizontal_force_at_the_contact():
    """The ``rolling-disk`` row: on a run, Pinocchio's ``D q'' + C q' + G - B tau`` (the
    planar base with a wheel of tests/test_rolling_disk.py) is the generalized force of
    the force ``(lambda_x, lambda_y, 0)`` (N, the plane's axes) at the wheel's point in
    contact, R below its centre."""
    from test_rolling_disk import pinocchio_disk

    cfg = mf.scenario("rolling-disk").replace(duration=5.0)
    r = mf.simulate(cfg)
    model, data, wheel = pinocchio_disk(cfg.plant.m, cfg.plant.radius)
    b = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    below = np.array([0.0, 0.0, -cfg.plant.radius])
    skew = np.array(
        [[0.0, -below[2], below[1]], [below[2], 0.0, -below[0]], [-below[1], below[0], 0.0]]
    )
    signs = set()
    for k in range(1, len(r), len(r) // 50):
        q, v, a = r.q[k], r.qdot[k], r.qddot[k]
        f = pin.rnea(model, data, q, v, a) - b @ r.tau[k]
        pin.computeJointJacobians(model, data, q)
        jac = pin.getJointJacobian(model, data, wheel, pin.LOCAL_WORLD_ALIGNED)
        # the velocity of the wheel's point at the contact: v_centre + omega x below
        contact = jac[:3] - skew @ jac[3:]
        force, *_ = np.linalg.lstsq(contact.T, f, rcond=None)
        assert np.allclose(contact.T @ force, f, atol=1e-9 * (1 + np.max(np.abs(f))))
        lam = r.lam[k]
        assert np.allclose(force, [lam[0], lam[1], 0.0], atol=1e-9 * (1 + np.max(np.abs(lam))))
        signs.add(bool(lam[0] > 0))
    # the run has both signs of lambda_x, so a flipped sign cannot pass
    assert signs == {True, False}
