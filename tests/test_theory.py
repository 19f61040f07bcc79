"""Numbers the theory predicts: orders of convergence, the Lyapunov bounds of
Theorems 1, 3 and 4, the paper scenario's convergence."""

from __future__ import annotations

import numpy as np
import pytest

import motionforce as mf
from conftest import arm_terms, lyapunov_margin, reported_windows
from motionforce import robots, theory
from motionforce.theory import adaptive_lyapunov_bound, theorem_margin, theorem_ratio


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


def test_theorem_1_lyapunov_bound_holds_with_the_derived_bounds(robust):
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


# Theorems 3 and 4: the adaptive laws with the true bounds given (controller.bounds;
# the law never reads them, they only enter V = s^T D_W s / 2 + sum c_tilde^2 / (2 gamma)
# and delta_bar). The bounds are those of paper-holonomic-robust and
# paper-nonholonomic-robust, with c5 covering the disturbance.
ARM_BOUNDS = [6.0, 0.0, 2.0, 37.35, 0.0]
TROLLEY_BOUNDS = [0.5, 0.0, 0.0, 0.0, 0.0]
ARM_SINUSOID = mf.Disturbance(
    kind="sinusoid", amplitude=[1.5, 2.0], omega=[2.0, 5.0], phase=[0.3, 0.0]
)
TROLLEY_SINUSOID = mf.Disturbance(
    kind="sinusoid", amplitude=[0.3, 0.2, 0.1], omega=[1.0, 3.0, 2.0], phase=[0.0, 0.0, 0.5]
)


def adaptive_config(name, bounds, disturbance=None, duration=10.0):
    cfg = mf.scenario(name).replace(duration=duration, record_every=10)
    c = list(bounds)
    if disturbance is not None:
        cfg.disturbance = disturbance
        if disturbance.kind == "sinusoid":
            c[4] = float(np.linalg.norm(disturbance.amplitude))  # sup |d(t)| <= |amplitude|
    cfg.controller.bounds = c
    return cfg


def margin_ok(r):
    return theorem_margin(r) >= -1e-9 * (1.0 + float(r.V[0]))


@pytest.mark.parametrize(
    ("name", "bounds", "disturbance", "duration"),
    [
        ("paper-holonomic", ARM_BOUNDS, None, 10.0),
        ("paper-holonomic", ARM_BOUNDS, ARM_SINUSOID, 10.0),
        ("paper-nonholonomic", TROLLEY_BOUNDS, None, 20.0),
        ("paper-nonholonomic", TROLLEY_BOUNDS, TROLLEY_SINUSOID, 20.0),
    ],
)
def test_theorems_3_and_4_lyapunov_bound_holds_with_the_true_bounds(
    name, bounds, disturbance, duration
):
    """V(t) <= V(0) exp(-int_0^t nu) + int_0^t exp(-int_r^t nu) delta_bar(r) dr along
    (15)-(16) on the arm (Theorem 3) and (20)-(21) on the trolley (Theorem 4)."""
    cfg = adaptive_config(name, bounds, disturbance, duration)
    r = mf.simulate(cfg)
    assert r.lyapunov_function == "(18) with c_tilde"
    assert np.all(np.isfinite(r.delta_bar)) and np.all(r.nu > 0)
    assert margin_ok(r)
    # not vacuous: the bound comes within 1 % of V after the start
    bound = adaptive_lyapunov_bound(r)
    assert np.min((bound - r.V)[1:] / bound[1:]) < 1e-2


def test_theorem_3_check_fails_with_the_printed_18():
    """Erratum 11: with c_hat in place of c_tilde (the printed (18)) nothing bounds
    V. The law never reads the bounds, so the run without them is the same run,
    recording the printed (18); against the bound the printed (19) gives
    (delta_bar = delta sum c_i), its V leaves the bound."""
    cfg = adaptive_config("paper-holonomic", ARM_BOUNDS, ARM_SINUSOID)
    r = mf.simulate(cfg)
    printed = mf.simulate(cfg.with_value("controller.bounds", [0.0] * 5))
    np.testing.assert_array_equal(printed.q, r.q)
    np.testing.assert_array_equal(printed.c_hat, r.c_hat)
    assert printed.lyapunov_function == "(18) as printed"
    assert np.all(np.isnan(printed.delta_bar))
    with pytest.raises(ValueError, match="true bounds"):
        theorem_margin(printed)
    c = np.asarray(cfg.controller.bounds)
    as_printed = mf.Result.from_arrays(
        {"t": r.t, "V": printed.V, "nu": r.nu, "delta_bar": r.delta * c.sum()}
    )
    assert theorem_margin(as_printed, "adaptive") < -100.0
    assert printed.V[-1] > 10 * printed.V[0]


@pytest.mark.parametrize(
    ("name", "bounds", "push", "duration"),
    [
        ("paper-holonomic", ARM_BOUNDS, [200.0, 0.0], 10.0),
        ("paper-nonholonomic", TROLLEY_BOUNDS, [0.0, 20.0, 0.0], 40.0),
    ],
)
def test_theorems_3_and_4_check_fails_outside_the_bounds(name, bounds, push, duration):
    """A steady push far above the c5 = 0 the bounds claim: the estimates grow away
    from the claimed c, and V (with c_tilde) above the bound."""
    cfg = adaptive_config(name, bounds, duration=duration)
    cfg.disturbance = mf.Disturbance(kind="constant", amplitude=push)
    r = mf.simulate(cfg)
    assert theorem_margin(r) < -100.0


def paper_schedule(t):
    return 1.0 / (1.0 + t) ** 2


def check_paper_schedules(cfg):
    for sched in (cfg.controller.delta, cfg.controller.sigma):
        assert (sched.kind, sched.scale, sched.exponent, sched.floor) == (
            "inverse-power",
            1.0,
            2.0,
            0.0,
        )


def arm_d11(r, plant):
    """D_L = L^T D L = D11 at the recorded states."""
    return np.array([arm_terms(q, qd, plant)[0][0, 0] for q, qd in zip(r.q, r.qdot, strict=True)])


def test_recorded_nu_delta_bar_and_v_match_numpy_on_the_arm():
    """Theorem 3's nu(t) = min{lambda_min(L^T K L), sigma/(2 gamma_i)} /
    max{lambda_max(D_L), 1/gamma_i}, delta_bar(t) = delta sum c_i + sigma sum c_i^2 /
    (2 gamma_i) and V = s^T D_L s / 2 + sum (c_hat_i - c_i)^2 / (2 gamma_i), recomputed
    at the recorded states with L = [1, 0]^T (q2 is held on the circle)."""
    cfg = adaptive_config("paper-holonomic", ARM_BOUNDS, ARM_SINUSOID, duration=2.0)
    check_paper_schedules(cfg)
    r = mf.simulate(cfg)
    K = np.asarray(cfg.controller.K)
    g = np.asarray(cfg.controller.gamma)
    c = np.asarray(cfg.controller.bounds)
    sigma = delta = paper_schedule(r.t)
    np.testing.assert_allclose(r.delta, delta, rtol=1e-15)
    d11 = arm_d11(r, cfg.plant)
    nu = np.minimum(K[0, 0], sigma / (2 * g.max())) / np.maximum(d11, 1 / g.min())
    np.testing.assert_allclose(r.nu, nu, rtol=1e-12)
    np.testing.assert_allclose(r.delta_bar, delta * c.sum() + sigma * (c**2 / (2 * g)).sum())
    v = 0.5 * d11 * r.s[:, 0] ** 2 + ((r.c_hat - c) ** 2 / (2 * g)).sum(axis=1)
    np.testing.assert_allclose(r.V, v, rtol=1e-12)
    # the robust law keeps Theorem 1's nu and delta_bar = delta
    rob_cfg = theorem_1_config(mf.scenario("paper-holonomic-robust"), ARM_BOUNDS)
    rob = mf.simulate(rob_cfg.replace(duration=2.0))
    assert rob.lyapunov_function == "(10)"
    np.testing.assert_allclose(rob.nu, K[0, 0] / arm_d11(rob, rob_cfg.plant), rtol=1e-12)
    np.testing.assert_array_equal(rob.delta_bar, rob.delta)


def test_recorded_nu_and_delta_bar_match_numpy_on_the_trolley():
    """Theorem 4's nu(t) with H = [[-tan theta, 0], [1, 0], [0, 1]], D = diag(m, m, I)."""
    cfg = adaptive_config("paper-nonholonomic", TROLLEY_BOUNDS, TROLLEY_SINUSOID, duration=2.0)
    check_paper_schedules(cfg)
    r = mf.simulate(cfg)
    K = np.asarray(cfg.controller.K)
    p = cfg.plant
    D = np.diag([p.m, p.m, p.inertia])
    g = np.asarray(cfg.controller.gamma)
    c = np.asarray(cfg.controller.bounds)
    sigma = delta = paper_schedule(r.t)
    nu, v = [], []
    for th, sig, s, ch in zip(r.q[:, 2], sigma, r.s, r.c_hat, strict=True):
        H = np.array([[-np.tan(th), 0.0], [1.0, 0.0], [0.0, 1.0]])
        lo = min(np.linalg.eigvalsh(H.T @ K @ H)[0], *(sig / (2 * g)))
        hi = max(np.linalg.eigvalsh(H.T @ D @ H)[-1], *(1 / g))
        nu.append(lo / hi)
        v.append(0.5 * s @ (H.T @ D @ H) @ s + ((ch - c) ** 2 / (2 * g)).sum())
    np.testing.assert_allclose(r.nu, nu, rtol=1e-12)
    np.testing.assert_allclose(r.V, v, rtol=1e-12)
    np.testing.assert_allclose(r.delta_bar, delta * c.sum() + sigma * (c**2 / (2 * g)).sum())


@pytest.mark.parametrize("name", ["paper-holonomic", "paper-holonomic-robust"])
def test_paper_scenario_converges_as_docs_report(name):
    """The untuned paper scenario: max |e| falls from window to window, and the
    table of docs/scenarios.md is what the scenario gives (3 significant digits)."""
    r = mf.simulate(mf.scenario(name))
    got = [r.max_abs("e", a, b) for a, b in [(0, 10), (10, 20), (20, 30)]]
    assert got[0] > got[1] > got[2]
    reported = reported_windows()[name]
    np.testing.assert_allclose(got, reported, rtol=5e-3)


# -- how much of the bound V uses: theorem_ratio, over t > 0 ---------------------------


def robust_arm(scale=1.0, duration=10.0):
    """paper-holonomic-robust with its bounds c1..c5 times ``scale``."""
    cfg = mf.scenario("paper-holonomic-robust").replace(
        duration=duration, signals=["V", "nu", "delta", "delta_bar"]
    )
    return cfg.with_value("controller.bounds", [c * scale for c in cfg.controller.bounds])


def forced_share(r):
    """numpy's (V - transient) / forced at each recorded instant after 0, the bound
    being V(0) exp(-nu_min t) + int_0^t exp(-nu_min (t - s)) delta(s) ds."""
    nu = float(np.min(r.nu))
    t = np.asarray(r.t)
    forced = np.array(
        [np.trapezoid(np.exp(-nu * (t[k] - t[: k + 1])) * r.delta[: k + 1], t[: k + 1])
         for k in range(len(t))]
    )  # fmt: skip
    return (r.V[1:] - r.V[0] * np.exp(-nu * t[1:])) / forced[1:]


def test_the_margin_leaves_out_t_0_where_the_bound_is_v_0():
    """At t = 0 the bound is V(0): a minimum over the whole run would be 0 on every
    run the theorem holds for. Over t > 0 the margin is positive; the ratio is the
    share of the bound's forced part that V uses beyond the transient, numpy's."""
    r = mf.simulate(robust_arm(duration=2.0).replace(record_every=1000))
    bound = theory.theorem_bound(r)
    assert bound[0] == r.V[0]
    assert theorem_margin(r) == pytest.approx(np.min((bound - r.V)[1:]), rel=1e-15)
    assert theorem_margin(r) > 0.1
    assert theorem_ratio(r) == pytest.approx(np.max(forced_share(r)), rel=1e-9)
    # V falls below the transient V(0) e^{-nu t} alone: the bound's forced part is unused
    assert theorem_ratio(r) < 0.0
    assert theory.lyapunov_margin(r) == theorem_margin(r)
    first = mf.Result.from_arrays(
        {"t": r.t[:1], "V": r.V[:1], "nu": r.nu[:1], "delta": r.delta[:1]}
    )
    with pytest.raises(mf.InputError, match="after t = 0"):
        theorem_ratio(first, "robust")


def test_the_ratio_does_not_depend_on_the_recording_grid():
    """The same run recorded every step, every 10 and every 1000 steps (5e-6 s to
    5 ms) gives the same ratio to 1e-4: it measures the theorem's slack, not the grid
    (a V / bound ratio tends to 1 as t -> 0+, and so reads 0.99995, 0.9995, 0.953)."""
    cfg = robust_arm()
    got = [theorem_ratio(mf.simulate(cfg.replace(record_every=n))) for n in (1, 10, 1000)]
    np.testing.assert_allclose(got, got[0], rtol=1e-4)
    assert -30.0 < got[0] < -27.0


def test_the_check_tells_near_its_edge_on_the_arm():
    """Bounds times 0.9 and 0.75: V still under the bound (the ratio -28.5, -11.4);
    times 0.7 the robust term no longer covers the uncertainty and V leaves the
    bound (the ratio 13.1, at 6.6 s), on either recording grid."""
    for every in (10, 1000):
        held = mf.simulate(robust_arm(0.9).replace(record_every=every))
        assert theorem_ratio(held) < 1.0 and theorem_margin(held) > 0.0
        edge = mf.simulate(robust_arm(0.75).replace(record_every=every))
        assert -12.0 < theorem_ratio(edge) < 1.0 and theorem_margin(edge) > 0.0
        broken = mf.simulate(robust_arm(0.7).replace(record_every=every))
        assert theorem_ratio(broken) > 12.0 and theorem_margin(broken) < 0.0


def ur5_table(duration, **changes):
    if "ur5" not in robots.available():
        pytest.skip("the robots extra (example-robot-data) is not installed")
    cfg = mf.scenario("ur5-table").replace(
        duration=duration, signals=["V", "nu", "delta", "delta_bar"], **changes
    )
    return cfg


def shoulder_push(newton_metres):
    return mf.Disturbance(kind="constant", amplitude=[0.0, newton_metres, 0.0, 0.0, 0.0, 0.0])


def test_the_ur5_bound_is_loose_and_the_check_still_tells():
    """On ur5-table (delta = 5 constant) V uses 0.3 % of the bound; with the bounds
    divided by 10 it passes too (8 %). A constant push on the shoulder passes at
    100 N m (81 %) and fails at 104 N m (108 %, at 3.7 s): the check tells near its
    edge (docs/theory.md, "How loose the bound is")."""
    nominal = mf.simulate(ur5_table(2.0))
    assert theorem_ratio(nominal) < 0.01
    cfg = ur5_table(2.0)
    tenth = mf.simulate(
        cfg.with_value("controller.bounds", [c / 10 for c in cfg.controller.bounds])
    )
    assert theorem_ratio(tenth) < 0.1
    held = mf.simulate(ur5_table(4.0, disturbance=shoulder_push(100.0)))
    assert 0.7 < theorem_ratio(held) < 1.0
    broken = mf.simulate(ur5_table(4.0, disturbance=shoulder_push(104.0)))
    assert theorem_ratio(broken) > 1.0 and theorem_margin(broken) < 0.0
