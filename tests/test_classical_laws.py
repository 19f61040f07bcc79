"""The classical contact laws (impedance, admittance, hybrid, parallel) and the
controller's model (docs/theory/laws.md): each law's torque against numpy implementations
of its printed equations, the decay the bandwidth gives, impedance's steady-state force
error, admittance's force settling, and the two loop modes' agreement."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import motionforce as mf
from conftest import arm_terms
from motionforce import _core

LAWS = ("impedance", "admittance", "hybrid", "parallel")
OMEGA, ZETA = 6.0, 0.8


def arm(law, **controller):
    """The paper's arm under ``law`` at a constant reference, with the classical gains'
    bandwidth and damping ratio of this file."""
    cfg = mf.scenario("paper-holonomic").with_value("controller.law", law)
    cfg = cfg.with_value("controller.bandwidth", OMEGA).with_value("controller.damping_ratio", ZETA)
    cfg = cfg.with_value("reference.kind", "constant").with_value("reference.offset", [0.7])
    cfg = cfg.with_value("controller.on_drift", "ignore")
    for key, value in controller.items():
        cfg = cfg.with_value(key, value)
    return cfg


def arm_start_gains(p, q0):
    """D_W0 and Lambda0 of the two-link model ``p`` at its start ``q0``."""
    D, _, _, J = arm_terms(q0, np.zeros(2), p)
    W = np.array([[1.0], [0.0]])
    return W.T @ D @ W, 1.0 / (J @ np.linalg.solve(D, J.T))[0, 0]


def q2_on(p):
    """The elbow angle the circle of the two-link table ``p`` holds."""
    return np.arccos((p.r**2 - p.l1**2 - p.l2**2) / (2 * p.l1 * p.l2))


def arm_torque(law, cfg, model, t, q, qdot, lam, e_int, offset=(0.0, 0.0)):
    """The torque of ``law`` by its printed equations, from the numpy model of the
    two-link table ``model`` (the controller's): W = [1, 0]^T, W' = 0 on the circle;
    ``offset`` is admittance's (x_a, x_a')."""
    p = cfg.plant
    c = cfg.controller
    qm = np.array([q[0], q2_on(model)])
    D, C, G, J = arm_terms(qm, qdot * [1.0, 0.0], model)
    qm_dot = np.array([qdot[0], 0.0])
    W = np.array([[1.0], [0.0]])
    e = np.array([q[0] - cfg.reference.offset[0]])
    e_dot = np.array([qdot[0]])
    lam_d = np.array(cfg.reference.lambda_d)
    dw0, lam0 = arm_start_gains(model, np.array([p.q0[0], q2_on(model)]))
    w, z = c.bandwidth, c.damping_ratio
    k_t, d_t = w * w * dw0, 2 * z * w * dw0
    k_n, d_n = w * w * lam0, 2 * z * w * lam0
    phi = p.l1**2 + p.l2**2 + 2 * p.l1 * p.l2 * np.cos(q[1]) - model.r**2
    phi_dot = J @ qm_dot
    pi = lam_d - np.array(c.K_lambda) * (lam - lam_d) - np.array(c.K_I) * e_int
    if law in ("hybrid", "admittance"):
        a = -2 * z * w * e_dot - w * w * e
        u = D @ (W @ a) + C @ qm_dot + G
        x_a, x_a_dot = offset
        lam_c = pi if law == "hybrid" else k_n * (phi - x_a) + d_n * (phi_dot - x_a_dot)
    elif law == "computed-torque":
        rho = np.array(c.rho)
        s = e_dot + rho * e
        u = D @ (W @ (-rho * e_dot)) + C @ qm_dot + G - np.array(c.K) @ W @ s
        lam_c = pi
    else:
        f_t = -k_t @ e - d_t @ e_dot
        u = G + W @ np.linalg.solve(W.T @ W, f_t)
        if law == "impedance":
            lam_c = k_n * (phi + lam_d / k_n) + d_n * phi_dot
        else:
            lam_c = pi + k_n * phi + d_n * phi_dot
    return u - J.T @ lam_c


def nominal_arm(p, **changes):
    """The two-link table ``p`` with ``changes``."""
    import dataclasses

    return dataclasses.replace(p, **changes)


@pytest.mark.parametrize("law", (*LAWS, "computed-torque"))
@pytest.mark.parametrize("model", ("exact", "nominal"))
def test_each_law_on_the_arm_is_its_printed_equations(law, model):
    cfg = arm(law)
    p = cfg.plant
    nominal = p
    if model == "nominal":
        cfg = cfg.with_value("controller.model.kind", "nominal")
        cfg = cfg.with_value("controller.model.mass_scale", 0.8)
        nominal = nominal_arm(p, m1=0.8 * p.m1, m2=0.8 * p.m2)
        if law != "computed-torque":
            # the model's circle 2 mm off the plant's: phi_m(q) != 0
            cfg = cfg.with_value("controller.model.plant", {"r": p.r + 0.002})
            nominal = nominal_arm(nominal, r=p.r + 0.002)
    ctrl = mf.StandaloneController(cfg)
    rng = np.random.default_rng(3)
    for _ in range(20):
        t = float(rng.uniform(0, 5))
        q = np.array([rng.uniform(-1.5, 1.5), np.pi / 2])
        qdot = np.array([rng.uniform(-2, 2), 0.0])
        lam = np.array([rng.uniform(0, 20)])
        e_int = np.array([rng.uniform(-1, 1)])
        ctrl.e_int = e_int
        offset = (rng.uniform(-0.01, 0.01), rng.uniform(-0.1, 0.1))
        if law == "admittance":
            ctrl.x_a, ctrl.x_a_dot = [offset[0]], [offset[1]]
        else:
            offset = (0.0, 0.0)
        tau = ctrl.torque(t, q, qdot, lam)
        want = arm_torque(law, cfg, nominal, t, q, qdot, lam, e_int, offset)
        assert np.allclose(tau, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want))), (tau, want)


def ur5(law, **changes):
    cfg = mf.scenario("ur5-table").with_value("controller.law", law)
    cfg = cfg.with_value("controller.bandwidth", OMEGA).with_value("controller.damping_ratio", ZETA)
    cfg = cfg.with_value("controller.on_drift", "ignore")
    for key, value in changes.items():
        cfg = cfg.with_value(key, value)
    return cfg


class Ur5Model:
    """The UR5 table in numpy, from the bindings' rigid-body terms of the URDF: D, C q' +
    G, G, the tip's Jacobian and J' q' (payload ``payload``)."""

    def __init__(self, cfg, payload=0.0, offset=None):
        data = cfg._for_core()
        plant = data["plant"]
        self.rb = _core.RigidBodyModel(
            plant["path"], plant["tip"], plant["point"], plant["gravity"], plant["locked"], payload
        )
        self.indep, self.dep = _core.urdf_joints(data)
        surface = plant["surface"]
        self.normal = np.asarray(surface.get("normal", [0.0, 0.0, 1.0]), dtype=float)
        self.normal /= np.linalg.norm(self.normal)
        self.offset = float(surface.get("offset", 0.0)) if offset is None else offset

    def terms(self, q, qdot):
        J = (self.normal @ self.rb.tip_jacobian(q))[None, :]
        n = len(q)
        W = np.zeros((n, len(self.indep)))
        W[self.indep, :] = np.eye(len(self.indep))
        W[self.dep, :] = -np.linalg.solve(J[:, self.dep], J[:, self.indep])
        wdnu = np.zeros(n)
        wdnu[self.dep] = -np.linalg.solve(
            J[:, self.dep], [self.normal @ self.rb.tip_jdot_qdot(q, qdot)]
        )
        phi = np.array([self.normal @ self.rb.tip_position(q) - self.offset])
        D = self.rb.inertia(q)
        return D, self.rb.bias(q, qdot), self.rb.gravity_torque(q), J, W, wdnu, phi


def ur5_torque(law, cfg, model, start, q, qdot, lam, e_int, yd, offset=(0.0, 0.0), measured=None):
    """The torque of ``law`` by its printed equations from the numpy ``model``
    (:class:`Ur5Model`), the reference ``yd`` = (y_d, y_d', y_d''), admittance's
    ``offset`` (x_a, x_a'); ``phi' = J q'`` with the ``measured`` velocity (default
    ``qdot``)."""
    c = cfg.controller
    D, bias, G, J, W, wdnu, phi = model.terms(q, qdot)
    D0, _, _, J0, W0, _, _ = model.terms(*start)
    dw0 = W0.T @ D0 @ W0
    lam0 = 1.0 / (J0 @ np.linalg.solve(D0, J0.T))[0, 0]
    w, z = c.bandwidth, c.damping_ratio
    y, nu = q[model.indep], qdot[model.indep]
    e, e_dot = y - yd[0], nu - yd[1]
    lam_d = np.array(cfg.reference.lambda_d)
    pi = lam_d - np.array(c.K_lambda) * (lam - lam_d) - np.array(c.K_I) * e_int
    phi_dot = J @ (qdot if measured is None else measured)
    k_n, d_n = w * w * lam0, 2 * z * w * lam0
    if law in ("hybrid", "admittance"):
        a = yd[2] - 2 * z * w * e_dot - w * w * e
        u = D @ (W @ a + wdnu) + bias
        x_a, x_a_dot = offset
        lam_c = pi if law == "hybrid" else k_n * (phi - x_a) + d_n * (phi_dot - x_a_dot)
    else:
        f_t = -(w * w * dw0) @ e - (2 * z * w * dw0) @ e_dot
        u = G + W @ np.linalg.solve(W.T @ W, f_t)
        if law == "impedance":
            lam_c = k_n * (phi + lam_d / k_n) + d_n * phi_dot
        else:
            lam_c = pi + k_n * phi + d_n * phi_dot
    return u - J.T @ lam_c


@pytest.fixture(scope="module")
def ur5_states():
    """States on the UR5's table: from a short run of its scenario."""
    cfg = mf.scenario("ur5-table").replace(duration=0.2, record_every=1000)
    r = mf.simulate(cfg)
    return r.q, r.qdot


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("payload", (0.0, 1.5))
def test_each_law_on_the_ur5_table_is_its_printed_equations(law, payload, ur5_states):
    """The plant holds ``payload``; the nominal model, without it, is the model here."""
    cfg = ur5_at_rest(ur5(law, **{"plant.payload": payload}))
    cfg = cfg.with_value("controller.model.kind", "nominal")
    # a reference away from the start: y_d constant, y_d' = y_d'' = 0
    yd = (np.asarray(cfg.reference.offset) + 0.05, 0.0, 0.0)
    cfg = cfg.with_value("reference.offset", list(yd[0]))
    model = Ur5Model(cfg)
    start = tuple(np.asarray(v, dtype=float) for v in _core.urdf_start(cfg._for_core()))
    ctrl = mf.StandaloneController(cfg)
    rng = np.random.default_rng(7)
    qs, qdots = ur5_states
    for k in range(len(qs)):
        q = qs[k]
        _, _, _, _, W, _, _ = model.terms(q, qdots[k])
        qdot = W @ rng.uniform(-0.5, 0.5, W.shape[1])
        t = float(rng.uniform(0, 5))
        lam = np.array([rng.uniform(0, 20)])
        e_int = np.array([rng.uniform(-1, 1)])
        ctrl.e_int = e_int
        offset = (rng.uniform(-0.01, 0.01), rng.uniform(-0.1, 0.1))
        if law == "admittance":
            ctrl.x_a, ctrl.x_a_dot = [offset[0]], [offset[1]]
        else:
            offset = (0.0, 0.0)
        # every other state's measured velocity off the surface: the controller
        # completes it on the surface, but phi' = J q' reads it as measured
        # (along a dependent joint: the tracked joints' rates, which it reads, stay)
        measured = qdot.copy()
        measured[model.dep] += rng.uniform(-0.2, 0.2) * (k % 2)
        tau = ctrl.torque(t, q, measured, lam)
        want = ur5_torque(law, cfg, model, start, q, qdot, lam, e_int, yd, offset, measured)
        assert np.allclose(tau, want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want))), (
            np.max(np.abs(tau - want)),
            want,
        )


def decay_rate(r, t0, t1, omega):
    """The rate fitted to |e| (1 + omega t)^-1 over [t0, t1]: a critically damped
    error decays as e0 (1 + omega t) exp(-omega t)."""
    w = (r.t >= t0) & (r.t <= t1)
    y = np.log(np.abs(r.e[w, 0])) - np.log1p(omega * r.t[w])
    return -np.polyfit(r.t[w], y, 1)[0]


def test_hybrid_with_the_exact_model_decays_at_its_bandwidth():
    cfg = arm("hybrid", **{"controller.damping_ratio": 1.0}).replace(duration=2.0)
    r = mf.simulate(cfg)
    rate = decay_rate(r, 0.3, 1.5, OMEGA)
    assert abs(rate - OMEGA) < 0.01 * OMEGA, rate


def test_computed_torque_with_the_exact_model_decays_at_rho():
    """With K = rho W^T D W (5 kg m^2 on the paper's circle) s decays at rho, and so e
    at rho with the critically damped shape."""
    rho = 4.0
    cfg = arm(
        "computed-torque", **{"controller.rho": [rho], "controller.K": [[5 * rho, 0.0], [0.0, 1.0]]}
    )
    r = mf.simulate(cfg.replace(duration=2.5))
    rate = decay_rate(r, 0.3, 2.0, rho)
    assert abs(rate - rho) < 0.01 * rho, rate


def test_impedance_holds_the_force_within_its_stiffness_error_under_a_surface_offset():
    """The plant's table 3 mm above the model's: at rest the force is off by K_n d."""
    d = 0.003
    cfg = ur5("impedance")
    table = cfg.plant.surface.offset
    cfg = cfg.with_value("controller.model.kind", "nominal")
    cfg = cfg.with_value("controller.model.plant", {"surface": {"offset": table - d}})
    cfg = cfg.with_value("controller.K_n", [400.0])
    cfg = ur5_at_rest(cfg)
    r = mf.simulate(cfg)
    err = r.lam[-1, 0] - cfg.reference.lambda_d[0]
    assert abs(err - 400.0 * d) < 0.05 * 400.0 * d, err


def ur5_at_rest(cfg):
    """``cfg`` holding its start: a constant reference at q0's tracked joints."""
    q0, _ = _core.urdf_start(cfg._for_core())
    indep, _ = _core.urdf_joints(cfg._for_core())
    held = mf.Reference(
        kind="constant", offset=[q0[i] for i in indep], lambda_d=cfg.reference.lambda_d
    )
    return cfg.replace(reference=held, duration=3.0, dt=1e-4, record_every=100)


def test_impedance_without_the_payload_is_off_by_its_gravity_across_the_surface():
    m = 1.5
    cfg = ur5_at_rest(ur5("impedance", **{"plant.payload": m}))
    cfg = cfg.with_value("controller.model.kind", "nominal")
    r = mf.simulate(cfg)
    q = r.q[-1]
    model = Ur5Model(cfg)
    _, _, _, J, _, _, _ = model.terms(q, np.zeros_like(q))
    jp = model.rb.tip_jacobian(q)
    dG = jp.T @ (-m * np.asarray(cfg.plant.gravity))
    want = np.linalg.solve(J @ J.T, J @ dG)[0]
    err = r.lam[-1, 0] - cfg.reference.lambda_d[0]
    assert abs(err - want) < 0.05 * abs(want) + 1e-3, (err, want)


@pytest.mark.parametrize("law", LAWS)
def test_both_loop_modes_agree_at_a_small_step(law):
    base = arm(law).replace(duration=1.0, dt=1e-4, record_every=10)
    cont = mf.simulate(base)
    gaps = []
    for period in (1e-3, 1e-4):
        r = mf.simulate(base.replace(mode="sampled", control_period=period))
        grid = np.isin(np.round(cont.t, 9), np.round(r.t, 9))
        mine = np.isin(np.round(r.t, 9), np.round(cont.t, 9))
        gaps.append(float(np.max(np.abs(cont.q[grid, 0] - r.q[mine, 0]))))
    assert gaps[1] < gaps[0] / 4
    assert gaps[1] < 1e-4


@pytest.mark.parametrize("law", LAWS)
def test_a_nominal_model_in_both_modes_agrees(law):
    base = arm(law).replace(duration=0.5, dt=1e-4, record_every=10)
    base = base.with_value("controller.model.kind", "nominal")
    base = base.with_value("controller.model.mass_scale", 0.7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cont = mf.simulate(base)
        r = mf.simulate(base.replace(mode="sampled", control_period=1e-4))
    assert np.max(np.abs(cont.q[:, 0] - r.q[:, 0])) < 1e-3


def test_admittance_with_the_exact_model_settles_the_force_at_half_the_bandwidth():
    """On a rigid surface lambda = -K_n x_a - D_n x_a' and the default M_a = 4 Lambda0,
    D_a = 2 zeta omega Lambda0 give M_a x_a'' + (D_a + D_n) x_a' + K_n x_a = -lambda_d
    its double root -omega / 2 at zeta = 1: the force error decays as exp(-omega t / 2)
    from -lambda_d, to lambda_d (K_a = 0)."""
    cfg = arm("admittance", **{"controller.damping_ratio": 1.0}).replace(duration=3.0)
    r = mf.simulate(cfg)
    lam_d = cfg.reference.lambda_d[0]
    err = r.lam[:, 0] - lam_d
    w = (r.t >= 0.3) & (r.t <= 2.5)
    rate = -np.polyfit(r.t[w], np.log(np.abs(err[w])), 1)[0]
    assert abs(rate - OMEGA / 2) < 0.01 * OMEGA / 2, rate
    assert abs(err[-1]) < 1e-3 * lam_d, err[-1]


def test_admittance_with_a_virtual_stiffness_holds_the_force_it_gives():
    """With K_a > 0 the offset stops where K_a x_a = lambda - lambda_d, and lambda =
    -K_n x_a: the force settles to K_n lambda_d / (K_n + K_a)."""
    k_n, k_a = 200.0, 50.0
    cfg = arm("admittance", **{"controller.K_n": [k_n], "controller.K_a": [k_a]})
    r = mf.simulate(cfg.replace(duration=6.0))
    want = k_n * cfg.reference.lambda_d[0] / (k_n + k_a)
    assert abs(r.lam[-1, 0] - want) < 1e-3 * want, (r.lam[-1, 0], want)


def test_the_standalone_admittance_advances_its_offset_like_the_integral():
    """One period h from rest: x_a' = h (lambda - lambda_d) / M_a, x_a unchanged (forward
    Euler), e_int = h (lambda - lambda_d); the torque reads the new offset."""
    m_a, h = 2.5, 1e-3
    cfg = arm("admittance", **{"controller.M_a": [m_a]}).replace(mode="sampled")
    cfg = cfg.replace(control_period=h)
    ctrl = mf.StandaloneController(cfg)
    q, qdot, lam = np.array([0.7, np.pi / 2]), np.zeros(2), np.array([14.0])
    e_lam = lam[0] - cfg.reference.lambda_d[0]
    ctrl.update(0.0, q, qdot, lam)
    assert ctrl.x_a[0] == 0.0
    assert abs(ctrl.x_a_dot[0] - h * e_lam / m_a) < 1e-15
    assert abs(ctrl.e_int[0] - h * e_lam) < 1e-15
    ctrl.update(h, q, qdot, lam)
    assert abs(ctrl.x_a[0] - h * h * e_lam / m_a) < 1e-15


def test_the_standalone_admittance_gives_no_rates_without_its_offsets():
    """A host that integrates the states itself would leave x_a at 0 and run PD on phi:
    rates refuses the law, naming it; update still runs it."""
    ctrl = mf.StandaloneController(arm("admittance"))
    q, qdot, lam = np.array([0.7, np.pi / 2]), np.zeros(2), np.array([14.0])
    with pytest.raises(mf.ConfigError, match="admittance") as err:
        ctrl.rates(0.0, q, qdot, lam)
    assert err.value.field == "controller.law"
    ctrl.update(0.0, q, qdot, lam)
    assert ctrl.x_a_dot[0] != 0.0
    # another law's rates are given
    tau, e_rate, c_rate = mf.StandaloneController(arm("hybrid")).rates(0.0, q, qdot, lam)
    assert np.all(np.isfinite(tau)) and e_rate.shape == (1,)


def test_admittance_state_is_refused_for_another_law():
    ctrl = mf.StandaloneController(arm("hybrid"))
    ctrl.x_a = [0.0]
    with pytest.raises(mf.MotionForceError, match="x_a: 0.5: only the admittance law"):
        ctrl.x_a = [0.5]


def test_admittance_is_refused_on_a_nonholonomic_plant():
    cfg = mf.scenario("paper-nonholonomic").with_value("controller.law", "admittance")
    with pytest.raises(mf.ConfigError, match='"admittance" controls the force across a holonomic'):
        mf.simulate(cfg)


@pytest.mark.parametrize("law", ("impedance", "parallel"))
def test_the_damping_across_a_tilted_model_surface_acts_on_phi_dot(law):
    """The model's table tilted 3 degrees from the plant's: the plant's velocity, along
    its own table, crosses the model's (phi' = J_m q' != 0), so D_n phi' enters the
    recorded torque, which is the printed law's at every recorded state. (The
    standalone controller reads phi' = J_m q' with the measured q' likewise.)"""
    tilt = np.radians(3.0)
    normal = [np.sin(tilt), 0.0, np.cos(tilt)]
    gains = {"K_t": 30.0, "D_t": 4.0, "K_n": 800.0, "D_n": 60.0}
    cfg = ur5_at_rest(ur5(law)).replace(duration=0.3, dt=1e-4, record_every=20)
    q0, _ = _core.urdf_start(cfg._for_core())
    indep, _ = _core.urdf_joints(cfg._for_core())
    # the model's table through the plant's tip at the start, so phi starts at zero
    tilted = Ur5Model(cfg)
    tilted.normal = np.asarray(normal)
    tilted.offset = float(tilted.normal @ tilted.rb.tip_position(np.asarray(q0)))
    surface = {"normal": normal, "offset": tilted.offset}
    cfg = cfg.with_value("controller.model.kind", "nominal")
    cfg = cfg.with_value("controller.model.plant", {"surface": surface})
    k = len(indep)
    cfg = cfg.with_value("controller.K_t", (gains["K_t"] * np.eye(k)).tolist())
    cfg = cfg.with_value("controller.D_t", (gains["D_t"] * np.eye(k)).tolist())
    cfg = cfg.with_value("controller.K_n", [gains["K_n"]])
    cfg = cfg.with_value("controller.D_n", [gains["D_n"]])
    # the tracked joints pushed off their hold, so the arm moves
    y_d = np.asarray(cfg.reference.offset) + 0.05
    cfg = cfg.with_value("reference.offset", list(y_d))
    r = mf.simulate(cfg)
    c, lam_d = cfg.controller, np.asarray(cfg.reference.lambda_d)
    damping = []
    for i in range(1, len(r)):
        q, qdot = r.q[i], r.qdot[i]
        _, _, G, J, W, _, phi = tilted.terms(q, qdot)
        e, e_dot = q[indep] - y_d, qdot[indep]
        phi_dot = J @ qdot
        damping.append(abs(gains["D_n"] * phi_dot[0]))
        lam = r.lam_sensed[i]
        f_t = -gains["K_t"] * e - gains["D_t"] * e_dot
        u = G + W @ np.linalg.solve(W.T @ W, f_t)
        if law == "impedance":
            lam_c = gains["K_n"] * phi + lam_d + gains["D_n"] * phi_dot
        else:
            pi = lam_d - np.asarray(c.K_lambda) * (lam - lam_d) - np.asarray(c.K_I) * r.e_lam_int[i]
            lam_c = pi + gains["K_n"] * phi + gains["D_n"] * phi_dot
        want = u - J.T @ lam_c
        assert np.allclose(r.tau[i], want, rtol=1e-10, atol=1e-10 * np.max(np.abs(want))), (
            i,
            np.max(np.abs(r.tau[i] - want)),
            want,
        )
    # the term is there to be checked: a tenth of a newton and more
    assert max(damping) > 0.1, max(damping)
