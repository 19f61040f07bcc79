"""Shared helpers: an independent numpy model of the paper's arm, the Lyapunov
bound of Theorems 1 and 2, the tables of docs/scenarios.md."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

import motionforce as mf

# The property tests draw the same examples on every run (a test that fails one
# run in sixty would block a landing); new draws come from changing the tests.
settings.register_profile("motionforce", derandomize=True, database=None)
settings.load_profile("motionforce")


def arm_terms(q, qd, p):
    """D, C, G, J of the two-link arm on a circle, written from section V-A
    (with the full D12 of erratum 10), independently of the Rust core."""
    m1, m2, l1, l2, g = p.m1, p.m2, p.l1, p.l2, p.g
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    d11 = (m1 + m2) * l1**2 + m2 * l2**2 + 2 * m2 * l1 * l2 * c2
    d12 = m2 * l2**2 + m2 * l1 * l2 * c2
    d22 = m2 * l2**2
    c12 = m2 * l1 * l2 * s2
    D = np.array([[d11, d12], [d12, d22]])
    C = np.array([[-c12 * qd[1], -c12 * (qd[0] + qd[1])], [c12 * qd[0], 0.0]])
    G = np.array(
        [
            (m1 + m2) * l1 * g * np.cos(q[0]) + m2 * l2 * g * np.cos(q[0] + q[1]),
            m2 * l2 * g * np.cos(q[0] + q[1]),
        ]
    )
    J = np.array([[0.0, -2 * l1 * l2 * s2]])
    return D, C, G, J


def disturbance_at(cfg, t):
    d = cfg.disturbance
    n = len(cfg.plant.q0)
    if d.kind == "none":
        return np.zeros((len(t), n))
    if d.kind == "sinusoid":
        a, w, ph = (np.asarray(x) for x in (d.amplitude, d.omega, d.phase))
        return a * np.sin(np.outer(t, w) + ph)
    if d.kind == "constant":
        return np.tile(np.asarray(d.amplitude), (len(t), 1))
    raise NotImplementedError(d.kind)


@pytest.fixture
def paper():
    return mf.scenario("paper-holonomic")


@pytest.fixture
def robust():
    return mf.scenario("paper-holonomic-robust")


def lyapunov_margin(r, nu, delta=lambda t: 1.0 / (1.0 + t) ** 2):
    """min over rows of B(t) - V(t), with the bound of Theorems 1 and 2 (i)
    B(t) = V(0) e^{-nu t} + int_0^t e^{-nu (t - r)} delta(r) dr.

    The integral is accumulated exactly for the exponential and by the
    trapezoid rule for delta on a grid 200 times finer than the record."""
    tf = np.linspace(0.0, r.t[-1], 200 * len(r.t) + 1)
    d = delta(tf)
    h = tf[1] - tf[0]
    decay = np.exp(-nu * h)
    integral = np.zeros_like(tf)
    for k in range(1, len(tf)):
        integral[k] = decay * integral[k - 1] + 0.5 * h * (decay * d[k - 1] + d[k])
    bound = r.V[0] * np.exp(-nu * r.t) + np.interp(r.t, tf, integral)
    return float(np.min(bound - r.V))


SCENARIO_ROW = re.compile(
    r"^\| `(?P<name>[\w-]+)` \| (?P<a>[\d.e+-]+) \| (?P<b>[\d.e+-]+) \| (?P<c>[\d.e+-]+) \|", re.M
)


def reported_windows():
    """The tables of max |e| per window in docs/scenarios.md, by scenario name."""
    text = (Path(__file__).resolve().parents[1] / "docs" / "scenarios.md").read_text()
    return {m["name"]: [float(m[k]) for k in "abc"] for m in SCENARIO_ROW.finditer(text)}


# The UR5 of example-robot-data with its tool on a table (tests of the URDF plant
# and of the MuJoCo bridge).
Q0 = np.array([0.0, -1.3, 1.6, -1.87, -1.57, 0.0])


def ur5_on_a_plane(law: str, duration: float = 1.0) -> tuple[mf.Config, list[int]]:
    """The UR5's tool0 on the plane z = its height at Q0, pressed with 10 N; the
    reference moves each tracked joint by 0.05 (1 - cos t)."""
    from motionforce import _core, robots

    path = robots.path("ur5")
    model = _core.RigidBodyModel(str(path), "tool0")
    z = float(model.tip_position(Q0)[2])
    # the plant's rule for the dependent joint on a plane: the largest |dz/dq_k| at q0
    dependent = int(np.argmax(np.abs(model.tip_jacobian(Q0)[2])))
    tracked = [k for k in range(6) if k != dependent]
    plant = mf.UrdfRobot(
        path="robot:ur5",
        tip="tool0",
        surface={"kind": "plane", "normal": [0.0, 0.0, 1.0], "offset": z},
        q0=list(Q0),
        qdot0=[0.0] * 6,
    )
    base = mf.scenario("paper-holonomic")
    ctrl = dataclasses.replace(
        base.controller, law=law, K=(10.0 * np.eye(6)).tolist(), rho=[5.0] * 5
    )
    ref = dataclasses.replace(
        base.reference,
        amplitude=[0.05] * 5,
        omega=[1.0] * 5,
        phase=[math.pi / 2] * 5,
        offset=[Q0[k] - 0.05 for k in tracked],
        lambda_d=[10.0],
    )
    cfg = base.replace(plant=plant, controller=ctrl, reference=ref, duration=duration)
    return cfg, tracked


def on_a_planar_root(urdf: Path, keep: tuple[str, ...]):
    """Pinocchio's model of the robot ``urdf`` with prismatic x, prismatic y and
    revolute z in front of its root (a wheeled base on the floor), every joint but
    ``keep`` locked at 0: the oracle of the wheeled and the mixed plants."""
    import pinocchio as pin

    root = pin.JointModelComposite(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    full = pin.buildModelFromUrdf(str(urdf), root)
    kept = {"universe", "root_joint", *keep}
    lock = [full.getJointId(n) for n in full.names if n not in kept]
    return pin.buildReducedModel(full, lock, pin.neutral(full))


def needs_robot(path: str) -> pytest.MarkDecorator:
    """Skips a test (or a module, as ``pytestmark``) where example-robot-data's
    ``path`` (under its robots/ folder) is not installed."""
    from motionforce import robots

    try:
        there = (robots.folder() / path).is_file()
    except mf.MotionForceError:
        there = False
    return pytest.mark.skipif(
        not there, reason="the robots extra (example-robot-data) is not installed"
    )
