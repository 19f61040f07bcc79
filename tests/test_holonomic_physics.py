"""The arm on the circle: the constraint, the force from (1), the force loop (12)."""

from __future__ import annotations

import numpy as np
import pytest

import motionforce as mf
from conftest import arm_terms, disturbance_at

MODES = [
    dict(mode="continuous"),
    dict(mode="sampled", control_period=1e-3),
]
INTEGRATORS = ["euler", "semi-implicit-euler", "rk4"]


def equation_1_residual(cfg, r):
    """max over rows of |D q'' + C q' + G + d - B tau - J^T lambda| (B = I)."""
    d = disturbance_at(cfg, r.t)
    worst = 0.0
    for k in range(len(r)):
        D, C, G, J = arm_terms(r.q[k], r.qdot[k], cfg.plant)
        res = D @ r.qddot[k] + C @ r.qdot[k] + G + d[k] - r.tau[k] - J.T @ r.lam[k]
        worst = max(worst, float(np.max(np.abs(res))))
    return worst


@pytest.mark.parametrize("mode", MODES, ids=["continuous", "sampled"])
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_constraint_holds_and_lambda_satisfies_equation_1(paper, mode, integrator):
    cfg = paper.replace(duration=3.0, dt=1e-4, integrator=integrator, record_every=50, **mode)
    cfg.disturbance = mf.Disturbance(
        kind="sinusoid", amplitude=[0.5, 0.3], omega=[3.0, 1.0], phase=[0.0, 1.0]
    )
    r = mf.simulate(cfg)
    # h(q) = l1^2 + l2^2 + 2 l1 l2 cos q2 - r^2 and J q' computed here, not by the core
    p = cfg.plant
    h = p.l1**2 + p.l2**2 + 2 * p.l1 * p.l2 * np.cos(r.q[:, 1]) - p.r**2
    jq = -2 * p.l1 * p.l2 * np.sin(r.q[:, 1]) * r.qdot[:, 1]
    assert np.max(np.abs(h)) < 1e-14
    assert np.max(np.abs(jq)) < 1e-14
    assert np.max(r.residual) < 1e-14
    scale = np.max(np.abs(r.tau))
    assert equation_1_residual(cfg, r) < 1e-12 * scale


def test_equation_1_check_catches_a_wrong_force(paper):
    """The check above fails on a deliberately wrong lambda."""
    cfg = paper.replace(duration=1.0, record_every=100)
    r = mf.simulate(cfg)
    r.lam = r.lam * 1.001
    assert equation_1_residual(cfg, r) > 1e-4


def robust_term(cfg, r, k):
    """L^+ s Phi^2 / (|s| Phi + delta) of (7), computed here from the record."""
    c = cfg.controller
    rho = c.rho[0]
    t = r.t[k]
    e, s = r.e[k, 0], r.s[k, 0]
    ydd = -np.sin(t)  # the reference is sin t
    yd = np.cos(t)
    e_dot = r.qdot[k, 0] - yd
    nu_r = yd - rho * e
    nu_r_dot = ydd - rho * e_dot
    # L = [1, 0]^T, L' = 0, |L| = 1
    c1, c2, c3, c4, c5 = c.bounds
    phi = c1 * abs(nu_r_dot) + (c2 + c3 * np.linalg.norm(r.qdot[k])) * abs(nu_r) + c4 + c5
    delta = 1.0 / (1.0 + t) ** 2
    return np.array([s * phi**2 / (abs(s) * phi + delta), 0.0])


def test_force_loop_equation_12_holds_and_force_error_is_bounded(robust):
    cfg = robust.replace(duration=10.0, record_every=20)
    r = mf.simulate(cfg)
    c = cfg.controller
    K = np.asarray(c.K)
    k_lam, k_i = c.K_lambda[0], c.K_I[0]
    worst = 0.0
    for k in range(len(r)):
        D, C, G, J = arm_terms(r.q[k], r.qdot[k], cfg.plant)
        L = np.array([1.0, 0.0])
        lhs = J.T @ np.array([(k_lam + 1) * r.e_lam[k, 0] + k_i * r.e_lam_int[k, 0]])
        # D L q1'' + C1 q1' with C1 = D L' + C L, L' = 0
        rhs = D @ r.qddot[k] + C @ r.qdot[k] + G + K @ L * r.s[k, 0] + robust_term(cfg, r, k)
        worst = max(worst, float(np.max(np.abs(lhs - rhs))))
    assert worst < 1e-9
    # Theorem 1 (iii): e_lambda bounded; it settles to the level the PI filter
    # 1/((1 + k_lambda) p + k_I) leaves from the motion terms of (12).
    late = r.window(5.0, 10.0)
    assert np.max(np.abs(r.e_lam[late])) < 20.0
    assert np.all(np.isfinite(r.e_lam))


def test_continuous_and_sampled_agree_as_the_period_shrinks(paper):
    base = paper.replace(duration=2.0, dt=1e-4, record_every=10)
    cont = mf.simulate(base)
    gaps = []
    for period in (1e-2, 1e-3, 1e-4):
        r = mf.simulate(base.replace(mode="sampled", control_period=period))
        grid = np.isin(np.round(cont.t, 9), np.round(r.t, 9))
        mine = np.isin(np.round(r.t, 9), np.round(cont.t, 9))
        gaps.append(float(np.max(np.abs(cont.q[grid, 0] - r.q[mine, 0]))))
    assert gaps[0] > gaps[1] > gaps[2]
    # zero-order hold: the gap shrinks about linearly with the period
    assert gaps[1] < gaps[0] / 4 and gaps[2] < gaps[1] / 4
    assert gaps[2] < 1e-3


def test_time_is_an_integer_multiple_of_the_step(paper):
    r = mf.simulate(paper.replace(duration=1.0, dt=1e-4, record_every=7))
    k = np.round(r.t / 1e-4)
    assert np.array_equal(r.t, k * 1e-4)
    assert r.t[-1] == 1.0


def test_sampled_mode_senses_the_force_of_the_torque_held_before(paper):
    """lam_sensed[k] is lambda(t_k-): the force at state k under tau[k-1] (zero
    torque before the start), computed here from the numpy model; the PI integral
    advances by forward Euler on it; lam is the force under tau[k]."""
    cfg = paper.replace(duration=0.3, mode="sampled", control_period=1e-3, record_every=1)
    r = mf.simulate(cfg)
    period = cfg.control_period

    def force(k, tau):
        D, C, G, J = arm_terms(r.q[k], r.qdot[k], cfg.plant)
        # on the circle q2'' = 0: unknowns q1'' and lambda
        a = np.column_stack([D[:, 0], -J[0]])
        return np.linalg.solve(a, tau - C @ r.qdot[k] - G)[1]

    for k in range(len(r)):
        held = r.tau[k - 1] if k > 0 else np.zeros(2)
        assert r.lam_sensed[k, 0] == pytest.approx(force(k, held), rel=1e-10, abs=1e-10)
        assert r.lam[k, 0] == pytest.approx(force(k, r.tau[k]), rel=1e-10, abs=1e-10)
    steps = np.diff(r.e_lam_int[:, 0])
    np.testing.assert_allclose(
        steps, period * (r.lam_sensed[:-1, 0] - 10.0), rtol=1e-12, atol=1e-15
    )
    assert np.max(np.abs(r.lam - r.lam_sensed)) > 0.1  # the two do differ
