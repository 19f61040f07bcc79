"""The vertical rolling disk (``rolling-disk``, section III-B): its equations of motion
against Pinocchio's model of a planar base (PX, PY, RZ) carrying a wheel (RY, its axle)
with the disk's inertia, along recorded runs; ``|J q'|`` at rounding; laws (14) and
(20)-(21) converging; bad inputs naming their keys."""

from __future__ import annotations

import numpy as np
import pytest

import motionforce as mf

pin = pytest.importorskip("pinocchio")


def pinocchio_disk(m: float, radius: float):
    """Pinocchio's model of the disk: joints PX, PY (the contact point, m), RZ (the
    heading, rad) and RY (the rolling angle about the axle, the heading frame's y
    axis, so that phi' > 0 rolls forward along +x of the heading), the wheel's centre
    R above the contact point; the bodies of the base are massless, the wheel a
    uniform disk (m R^2 / 4 about its diameters, m R^2 / 2 about its axle). Gravity
    is Pinocchio's default, 9.81 m/s^2 along -z."""
    model = pin.Model()
    eye = pin.SE3.Identity()
    massless = pin.Inertia.Zero()
    parent = 0
    for name, joint in (("x", pin.JointModelPX()), ("y", pin.JointModelPY())):
        parent = model.addJoint(parent, joint, eye, name)
        model.appendBodyToJoint(parent, massless, eye)
    parent = model.addJoint(parent, pin.JointModelRZ(), eye, "theta")
    model.appendBodyToJoint(parent, massless, eye)
    axle = pin.SE3(np.eye(3), np.array([0.0, 0.0, radius]))
    wheel = model.addJoint(parent, pin.JointModelRY(), axle, "phi")
    mr2 = m * radius**2
    inertia = pin.Inertia(m, np.zeros(3), np.diag([mr2 / 4, mr2 / 2, mr2 / 4]))
    model.appendBodyToJoint(wheel, inertia, eye)
    return model, model.createData(), wheel


def plant_terms(cfg, q):
    """The plant's D, C q', G, B and J at q (the module's docs): D = diag(m, m, m R^2/4,
    m R^2/2), C = 0, G = 0, B maps (tau_roll, tau_steer) onto (phi, theta)."""
    p = cfg.plant
    mr2 = p.m * p.radius**2
    d = np.diag([p.m, p.m, mr2 / 4, mr2 / 2])
    b = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    th = q[2]
    j = np.array([[1.0, 0.0, 0.0, -p.radius * np.cos(th)], [0.0, 1.0, 0.0, -p.radius * np.sin(th)]])
    return d, np.zeros(4), np.zeros(4), b, j


def runs():
    base = mf.scenario("rolling-disk")
    return {
        "adaptive": base,
        "robust": base.with_value("controller.law", "robust").with_value(
            "controller.bounds", [1.0, 0.0, 0.0, 0.0, 0.0]
        ),
    }


@pytest.fixture(scope="module")
def recorded():
    out = {}
    for law, cfg in runs().items():
        out[law] = (
            cfg,
            mf.simulate(cfg.replace(signals=["q", "qdot", "qddot", "tau", "lam", "residual", "e"])),
        )
    return out


@pytest.mark.parametrize("law", ["adaptive", "robust"])
def test_the_equations_of_motion_hold_against_pinocchio_along_the_run(recorded, law):
    """D, C q' and G of Pinocchio (crba, rnea) against the plant's at every recorded
    state, to 1e-10 relative, and (1) with Pinocchio's terms: D q'' + C q' + G = B tau
    + J^T lambda on the recorded q'', tau and lambda."""
    cfg, r = recorded[law]
    model, data, _ = pinocchio_disk(cfg.plant.m, cfg.plant.radius)
    rows = range(0, len(r), 7)
    assert len(rows) > 200
    for k in rows:
        q, v, a = r.q[k], r.qdot[k], r.qddot[k]
        d, cv, g, b, j = plant_terms(cfg, q)
        m_pin = pin.crba(model, data, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        g_pin = pin.computeGeneralizedGravity(model, data, q)
        cv_pin = pin.rnea(model, data, q, v, np.zeros(4)) - g_pin
        scale_d = np.linalg.norm(d, 2)
        assert np.linalg.norm(m_pin - d) <= 1e-10 * scale_d
        # C q' and G are zero: compared at the scale of the terms they sit beside
        scale_f = scale_d * (np.linalg.norm(v) ** 2 + np.linalg.norm(a)) + cfg.plant.m * 9.81
        assert np.linalg.norm(cv_pin - cv) <= 1e-10 * scale_f
        assert np.linalg.norm(g_pin - g) <= 1e-10 * scale_f
        lhs = m_pin @ a + cv_pin + g_pin
        rhs = b @ r.tau[k] + j.T @ r.lam[k]
        assert np.linalg.norm(lhs - rhs) <= 1e-10 * (scale_f + np.linalg.norm(rhs))


def test_pinocchio_check_catches_a_wrong_inertia(recorded):
    """The comparison above sees a 1e-8 error in the rolling moment."""
    cfg, r = recorded["adaptive"]
    model, data, _ = pinocchio_disk(cfg.plant.m * (1 + 1e-8), cfg.plant.radius)
    q = r.q[len(r) // 2]
    d, *_ = plant_terms(cfg, q)
    m_pin = pin.crba(model, data, q)
    assert np.linalg.norm(np.triu(m_pin) + np.triu(m_pin, 1).T - d) > 1e-10 * np.linalg.norm(d, 2)


@pytest.mark.parametrize("law", ["adaptive", "robust"])
def test_the_disk_rolls_without_slipping_along_the_run(recorded, law):
    """|J q'| from the recorded q, q' and the recorded residual stay at rounding."""
    cfg, r = recorded[law]
    th, big_r = r.q[:, 2], cfg.plant.radius
    slip_x = r.qdot[:, 0] - big_r * np.cos(th) * r.qdot[:, 3]
    slip_y = r.qdot[:, 1] - big_r * np.sin(th) * r.qdot[:, 3]
    speed = 1 + np.max(np.abs(r.qdot))
    assert np.max(np.hypot(slip_x, slip_y)) < 1e-14 * speed
    assert np.max(r.residual) < 1e-14 * speed
    # it drives a curve: it travels in both x and y and turns
    assert np.ptp(r.q[:, 0]) > 1.0 and np.ptp(r.q[:, 1]) > 1.0 and np.ptp(r.q[:, 2]) > 1.0


# max |e_z| (phi, theta; rad) over the last 4 s of the 20 s runs: adaptive 7.6e-3, 1.2e-4;
# robust 4.0e-4, 4.0e-5 (from 0.5 rad of heading at the start)
LAST_WINDOW = {"adaptive": 2e-2, "robust": 1e-3}


@pytest.mark.parametrize("law", ["adaptive", "robust"])
def test_both_laws_converge_on_the_rolling_disk(recorded, law):
    """e_z from 0.5 rad of heading at the start to within LAST_WINDOW over the last
    4 s (the measured values above, with a margin of 2.5), and a factor of 20 below
    its largest value over the first 4 s."""
    cfg, r = recorded[law]
    e = np.abs(r.e)
    assert e[0, 1] == pytest.approx(0.5)
    first, last = r.t < 4.0, r.t >= cfg.duration - 4.0
    assert np.max(e[last]) < LAST_WINDOW[law]
    assert np.max(e[last]) < np.max(e[first]) / 20


@pytest.mark.parametrize(
    "key, value",
    [
        ("m", 0.0),
        ("m", -1.0),
        ("m", float("nan")),
        ("radius", 0.0),
        ("radius", -0.3),
        ("radius", float("inf")),
    ],
)
def test_bad_disk_inputs_name_their_keys(key, value):
    cfg = mf.scenario("rolling-disk").with_value(f"plant.{key}", value)
    with pytest.raises(mf.ConfigError, match=f"plant.{key}"):
        mf.simulate(cfg.replace(duration=0.01))


def test_a_slipping_start_names_qdot0():
    cfg = mf.scenario("rolling-disk").with_value("plant.qdot0", [0.1, 0.0, 0.0, 0.0])
    with pytest.raises(mf.ConfigError, match="plant.qdot0"):
        mf.simulate(cfg.replace(duration=0.01))
