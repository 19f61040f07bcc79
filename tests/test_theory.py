"""Numbers the theory predicts: orders of convergence, the Lyapunov bound of
Theorem 1, the paper scenario's convergence."""

from __future__ import annotations

import numpy as np
import pytest

import motionforce as mf
from conftest import lyapunov_margin, readme_windows


def final_state(cfg):
    r = mf.simulate(cfg.replace(record_every=10**9))
    return np.concatenate([r.q[-1], r.qdot[-1], r.c_hat[-1], r.e_lam_int[-1]])


def observed_orders(base, integrator, steps):
    ref = final_state(base.replace(dt=base.duration / 4000, integrator="rk4"))
    errs = [
        np.max(np.abs(final_state(base.replace(dt=base.duration / n, integrator=integrator)) - ref))
        for n in steps
    ]
    return np.log2(np.asarray(errs[:-1]) / np.asarray(errs[1:]))


@pytest.fixture
def smooth(paper):
    """The adaptive law with a delta floor, over an interval where no norm in the
    bounding functions crosses zero: the right-hand side is smooth there."""
    cfg = paper.replace(duration=0.25)
    cfg.controller.delta.floor = 0.5
    return cfg


def test_rk4_is_fourth_order(smooth):
    orders = observed_orders(smooth, "rk4", [25, 50, 100, 200])
    assert np.all(np.abs(orders - 4.0) < 0.15), orders


@pytest.mark.parametrize("integrator", ["euler", "semi-implicit-euler"])
def test_euler_methods_are_first_order(smooth, integrator):
    orders = observed_orders(smooth, integrator, [250, 500, 1000])
    assert np.all(np.abs(orders - 1.0) < 0.1), orders


def theorem_1_config(robust, bounds):
    cfg = robust.replace(duration=10.0, record_every=10)
    amplitude = [1.5, 2.0]
    cfg.disturbance = mf.Disturbance(
        kind="sinusoid", amplitude=amplitude, omega=[2.0, 5.0], phase=[0.3, 0.0]
    )
    c5 = float(np.linalg.norm(amplitude))  # sup |d(t)| <= |amplitude|
    cfg.controller.bounds = [*bounds[:4], c5]
    return cfg


def test_theorem_1_lyapunov_bound_holds_with_the_readme_bounds(robust):
    cfg = theorem_1_config(robust, robust.controller.bounds)
    r = mf.simulate(cfg)
    # nu = lambda_min(L^T K L) / lambda_max(D_L); L = [1, 0]^T and on the circle
    # D_L = D11 = (m1 + m2) l1^2 + m2 l2^2 = 5, constant.
    K = np.asarray(cfg.controller.K)
    L = np.array([[1.0], [0.0]])
    D11 = (1 + 2) * 1 + 2 * 1
    nu = float(np.linalg.eigvalsh(L.T @ K @ L)[0] / D11)
    assert nu == pytest.approx(0.2)
    assert lyapunov_margin(r, nu) >= -1e-9
    assert r.V[0] > 1.0 and r.V[-1] < 1e-3  # s was driven from far away to near 0


def test_theorem_1_check_fails_when_the_bounds_are_too_small(robust):
    """The same check on a run whose bounds do not cover the disturbance and
    gravity (c = 0: the PD part alone) must fail."""
    cfg = theorem_1_config(robust, [0.0, 0.0, 0.0, 0.0])
    cfg.controller.bounds = [0.0] * 5
    r = mf.simulate(cfg)
    assert lyapunov_margin(r, 0.2) < -1.0


@pytest.mark.parametrize("name", ["paper-holonomic", "paper-holonomic-robust"])
def test_paper_scenario_converges_as_the_readme_reports(name):
    """The untuned paper scenario: max |e| falls from window to window, and the
    README's table is what the scenario gives (3 significant digits)."""
    r = mf.simulate(mf.scenario(name))
    got = [r.max_abs("e", a, b) for a, b in [(0, 10), (10, 20), (20, 30)]]
    assert got[0] > got[1] > got[2]
    reported = readme_windows()[name]
    np.testing.assert_allclose(got, reported, rtol=5e-3)
