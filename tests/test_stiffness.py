"""The stiffness monitor: the ratio h lambda_max(K_W + G I, D_W) of the loop's
feedback (the linear gain and the robust term's) over the step, recorded as
``stiffness`` and checked at every step, with one StiffnessWarning per run where it
exceeds the stability limit, and a DivergenceError that names the crossing for a run
that fails after it (docs/theory.md)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import motionforce as mf
from motionforce import _core, robots
from motionforce.cli import main
from motionforce.realtime import realtime

RK4_LIMIT = 2.785293563405282


def run_warned(cfg):
    """The result of ``cfg`` and the StiffnessWarnings it issued."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = mf.simulate(cfg)
    return result, [w.message for w in caught if issubclass(w.category, mf.StiffnessWarning)]


def trolley_at_1e4(duration=0.3, **changes):
    changes = {"dt": 1e-4, "record_every": 10, **changes}
    return mf.scenario("paper-nonholonomic").replace(duration=duration, **changes)


def test_the_warning_fires_for_the_trolley_at_dt_1e4_once():
    r, ws = run_warned(trolley_at_1e4())
    assert len(ws) == 1
    w = ws[0]
    assert isinstance(w, mf.MotionForceWarning) and isinstance(w, UserWarning)
    assert 0.12 < w.t < 0.126 and w.method == "rk4" and w.step == 1e-4
    assert w.limit == pytest.approx(RK4_LIMIT, rel=1e-15)
    assert 3.0 < w.ratio < 4.0
    assert w.worst_ratio >= w.ratio
    assert w.stable_step <= 1e-4 * w.limit / w.worst_ratio
    assert f"t = {w.t:.6g} s" in str(w) and "RK4" in str(w)
    assert r.stiffness_warning is not None and r.stiffness_warning.t == w.t
    # the recorded ratio crosses there too
    assert np.nanmax(r.stiffness) > RK4_LIMIT


# the largest ratio of each scenario at its dt over its duration (docs/theory.md)
LARGEST = {
    "paper-holonomic": 2.06,
    "paper-holonomic-robust": 1.48,
    "paper-nonholonomic": 0.71,
    "paper-nonholonomic-robust": 0.028,
    "knife-edge": 0.22,
    "n-link-wall": 0.25,
    "cart-on-rail": 0.040,
    "rolling-disk": 1.28,
    "ur5-table": 1.64,
    "ur5-table-adaptive": 1.06,
    "tiago-base": 1.06,
    "tiago-wipe": 1.34,
}


@pytest.mark.parametrize("name", sorted(LARGEST))
def test_no_warning_at_the_scenarios_dt_over_its_duration(name):
    assert set(mf.scenarios()) == set(LARGEST)
    if name.startswith(("ur5", "tiago")) and "ur5" not in robots.available():
        pytest.skip("the robots extra (example-robot-data) is not installed")
    r, ws = run_warned(mf.scenario(name).replace(signals=["stiffness"]))
    assert ws == [] and r.stiffness_warning is None
    assert np.max(r.stiffness) == pytest.approx(LARGEST[name], rel=0.02)


def test_the_n_link_wall_runs_sampled_at_1_khz_at_the_edge_of_its_limit():
    """With K = 20 I counted, the 1 kHz loop's ratio reaches the zero-order hold's
    limit 2 at 4.4 s (2.001) and warns; the run goes on with its error bounded."""
    cfg = mf.scenario("n-link-wall").replace(mode="sampled", control_period=1e-3)
    r, ws = run_warned(cfg)
    assert r.t[-1] == cfg.duration and len(ws) == 1
    assert 4.4 < ws[0].t < 4.5 and 2.0 < ws[0].ratio < 2.01 and ws[0].feedback_ratio < 2.0
    assert r.max_abs("e", 6.0, 10.0) < 0.25


def test_the_check_runs_whatever_is_recorded():
    r, ws = run_warned(trolley_at_1e4(signals=["q"]))
    assert len(ws) == 1 and "stiffness" not in r.signals


def test_a_run_that_fails_later_still_warns_first():
    # theta_d = 2 sin t drives theta past pi/2, where tan theta blows up
    cfg = trolley_at_1e4(duration=2.0).with_value("reference.amplitude", [1.0, 2.0])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(mf.DivergenceError) as info:
            mf.simulate(cfg)
    assert [w.category for w in caught] == [mf.StiffnessWarning]
    assert info.value.partial.stiffness_warning.t < 0.13 < info.value.t


def test_simulate_many_and_the_simulator_warn_once_per_run():
    cfg = trolley_at_1e4()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mf.simulate_many([cfg, cfg.replace(dt=2e-5, record_every=50), cfg], threads=2)
    assert [w.message.t for w in caught] == [pytest.approx(0.1244)] * 2
    sim = mf.Simulator(cfg)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim.step(200)
        sim.result()
        sim.result()
        sim.reset()
        sim.step(200)
        sim.result()
    assert [w.message.method for w in caught] == ["zero-order hold"] * 2


def test_the_cli_summary_says_so(capsys):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["run", "paper-nonholonomic", "--set", "dt=1e-4", "--set", "duration=0.3"]) == 0
    out = capsys.readouterr().out
    assert "step too coarse for the loop's feedback from t = 0.1244 s" in out, out
    assert "of at most" not in out  # delta -> 0: no step holds it, a floor does
    assert "controller.delta.floor >= 1.137" in out
    assert not [w for w in caught if issubclass(w.category, mf.StiffnessWarning)]


def test_a_study_warns_per_run():
    spec = {
        "base": "paper-nonholonomic",
        "runs": 2,
        "overrides": {"dt": 1e-4, "record_every": 10, "duration": 0.2},
    }
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mf.study(spec)
    msgs = [str(w.message) for w in caught if issubclass(w.category, mf.StiffnessWarning)]
    assert [m[:6] for m in msgs] == ["run 0:", "run 1:"], msgs


# -- the recorded ratio against numpy --------------------------------------------


def generalized_max(a, b):
    """The largest eigenvalue of a x = mu b x (b positive definite), by numpy:
    the largest eigenvalue of L^{-1} a L^{-T} with b = L L^T."""
    li = np.linalg.inv(np.linalg.cholesky(np.asarray(b, dtype=float)))
    return float(np.linalg.eigvalsh(li @ np.asarray(a, dtype=float) @ li.T)[-1])


def trolley_ratio(cfg, r, rows, step):
    """h lambda_max(H^T K H + G I, H^T D H) with (20)'s robust gain G, recomputed from
    the recorded q, q', e, s, c_hat and delta with H = [[-tan theta, 0], [1, 0], [0, 1]]."""
    p, ctrl = cfg.plant, cfg.controller
    D = np.diag([p.m, p.m, p.inertia])
    K = np.asarray(ctrl.K)
    rho = np.asarray(ctrl.rho)
    amp, om = np.asarray(cfg.reference.amplitude), np.asarray(cfg.reference.omega)
    out = []
    for k in rows:
        t, th, qd = r.t[k], r.q[k, 2], r.qdot[k]
        H = np.array([[-np.tan(th), 0.0], [1.0, 0.0], [0.0, 1.0]])
        Hdot = np.zeros((3, 2))
        Hdot[0, 0] = -qd[2] / np.cos(th) ** 2
        zd_dot = amp * om * np.cos(om * t)
        zd_ddot = -amp * om**2 * np.sin(om * t)
        e = r.e[k]
        e_dot = qd[1:] - zd_dot
        nu_r = zd_dot - rho * e
        nu_r_dot = zd_ddot - rho * e_dot
        nH = np.linalg.norm(H, 2)
        v_r = H @ nu_r
        a_r = Hdot @ nu_r + H @ nu_r_dot
        phi = np.array(
            [
                nH * np.linalg.norm(a_r),
                nH * np.linalg.norm(v_r),
                nH * np.linalg.norm(qd) * np.linalg.norm(v_r),
                nH,
                nH,
            ]
        )
        ns = np.linalg.norm(r.s[k])
        gain = np.sum(r.c_hat[k] * phi**2 / (ns * phi + r.delta[k]))
        out.append(step * generalized_max(H.T @ K @ H + gain * np.eye(2), H.T @ D @ H))
    return np.array(out)


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_the_recorded_ratio_matches_numpy_on_the_trolley(mode):
    # rows every 1 ms: record_every counts steps of dt, or control periods
    cfg = trolley_at_1e4(mode=mode, record_every=10 if mode == "continuous" else 1)
    r, _ = run_warned(cfg)
    step = cfg.dt if mode == "continuous" else cfg.control_period
    rows = [1, 50, 120, 124, 200, len(r) - 1]
    assert len(r) == 301
    np.testing.assert_allclose(r.stiffness[rows], trolley_ratio(cfg, r, rows, step), rtol=1e-9)


def arm_d11(p, q2):
    return (p.m1 + p.m2) * p.l1**2 + p.m2 * p.l2**2 + 2 * p.m2 * p.l1 * p.l2 * np.cos(q2)


def test_the_recorded_ratio_matches_numpy_on_the_arm_under_the_robust_law():
    """(7)'s G = Phi^2 / (|s| Phi + delta), Phi = sum c_i Phi_i with L = [1, 0]^T
    (q2 held on the circle), D_L = D11, K_L = K11."""
    cfg = mf.scenario("paper-holonomic-robust").replace(duration=1.0)
    r, _ = run_warned(cfg)
    c = np.asarray(cfg.controller.bounds)
    rho = cfg.controller.rho[0]
    p = cfg.plant
    rows = np.arange(0, len(r), 97)
    t = r.t[rows]
    e, qd = r.e[rows, 0], r.qdot[rows]
    nu_r = np.cos(t) - rho * e
    nu_r_dot = -np.sin(t) - rho * (qd[:, 0] - np.cos(t))
    phis = [np.abs(nu_r_dot), np.abs(nu_r), np.linalg.norm(qd, axis=1) * np.abs(nu_r), 1.0, 1.0]
    phi = sum(ci * f for ci, f in zip(c, phis, strict=True))
    ns = np.abs(r.s[rows, 0])
    gain = phi**2 / (ns * phi + r.delta[rows])
    k11 = np.asarray(cfg.controller.K)[0, 0]
    L = np.array([[1.0], [0.0]])
    want = [
        cfg.dt * generalized_max(L.T @ cfg.controller.K @ L + g * np.eye(1), [[d]])
        for g, d in zip(gain, arm_d11(p, r.q[rows, 1]), strict=True)
    ]
    np.testing.assert_allclose(r.stiffness[rows], want, rtol=1e-9)
    np.testing.assert_allclose(r.stiffness[rows], (k11 + gain) * cfg.dt / arm_d11(p, r.q[rows, 1]))


@pytest.mark.parametrize("law", ["pd", "computed-torque"])
@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_the_baselines_ratio_is_their_linear_feedback(law, mode):
    """No robust term: the ratio is h K_L / D_L, the linear feedback's alone."""
    cfg = mf.scenario("paper-holonomic").replace(duration=0.1, mode=mode)
    r, ws = run_warned(cfg.with_value("controller.law", law))
    step = cfg.dt if mode == "continuous" else cfg.control_period
    k11 = np.asarray(cfg.controller.K)[0, 0]
    assert ws == []
    np.testing.assert_allclose(r.stiffness, k11 * step / arm_d11(cfg.plant, r.q[:, 1]), rtol=1e-12)


def test_a_reduced_gain_enters_the_ratio_in_place_of_w_k_w():
    cfg = mf.scenario("paper-holonomic").replace(duration=0.05)
    cfg = cfg.with_value("controller.law", "pd").with_value("controller.K_z", [[300.0]])
    r, ws = run_warned(cfg)
    np.testing.assert_allclose(r.stiffness, 300.0 * cfg.dt / arm_d11(cfg.plant, r.q[:, 1]))


# -- real robots: the linear feedback alone crosses -------------------------------


def urdf_on_a_plane(file, tip, law, gain, steps, mode="sampled", locked=None, dt=1e-4):
    """A URDF robot of example-robot-data holding ``tip`` on the plane z = its start
    under ``law`` with K = gain I at ``dt`` (the control period too), tracking small
    sinusoids about a bent posture; its model and tracked and dependent joints."""
    if "ur5" not in robots.available():
        pytest.skip("the robots extra (example-robot-data) is not installed")
    urdf = str(robots.path(file))
    model = _core.RigidBodyModel(urdf, tip, locked=locked)
    n = model.nq
    q0 = [(0.3, -0.4, 0.5)[k % 3] for k in range(n)]
    z = float(model.tip_position(q0)[2])
    plant = mf.UrdfRobot(
        path=urdf,
        tip=tip,
        locked=locked or {},
        surface={"kind": "plane", "normal": [0.0, 0.0, 1.0], "offset": z},
        q0=q0,
        qdot0=[0.0] * n,
    )
    tracked, dependent = _core.urdf_joints(mf.Config(plant=plant).to_json())
    m = len(tracked)
    cfg = mf.Config(
        plant=plant,
        controller=mf.Controller(
            law=law,
            K=(gain * np.eye(n)).tolist(),
            rho=[5.0] * m,
            K_lambda=[0.1],
            K_I=[1.0],
            delta=mf.Schedule(floor=0.05),
            sigma=mf.Schedule(floor=0.05),
        ),
        reference=mf.Reference(
            kind="sinusoid",
            amplitude=[0.05] * m,
            omega=[2.0] * m,
            phase=[np.pi / 2] * m,
            offset=[q0[k] - 0.05 for k in tracked],
            lambda_d=[5.0],
        ),
        duration=steps * dt,
        dt=dt,
        mode=mode,
        control_period=dt,
        integrator="rk4",
        record_every=1,
        signals=["q", "qdot", "tau", "stiffness"],
    )
    return cfg, model, tracked, dependent


def run_failing(cfg):
    """The error of ``cfg``'s run (which must fail) and the StiffnessWarnings before it."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(mf.MotionForceError) as info:
            mf.simulate(cfg)
    return info.value, [w.message for w in caught if issubclass(w.category, mf.StiffnessWarning)]


XARM = ("xarm_description/urdf/xarm7.urdf", "link_eef")


def plane_reduction(model, q, tracked, dependent):
    """W = L of the plane z = const: the tracked joints' identity rows, and
    -(dh/dq2)^{-1} dh/dq1 for the dependent joint."""
    jz = model.tip_jacobian(q)[2]
    W = np.zeros((len(q), len(tracked)))
    W[tracked, :] = np.eye(len(tracked))
    W[dependent, :] = -jz[tracked] / jz[dependent[0]]
    return W


@pytest.mark.parametrize(("law", "mode"), [("pd", "sampled"), ("computed-torque", "continuous")])
def test_the_xarm7_warns_before_it_diverges_and_the_error_names_the_crossing(law, mode):
    """K = 5 I at dt = 1e-4 against the xarm7's light wrist (lambda_min(D) = 1.4e-4
    kg m^2): the linear feedback alone is beyond the limit from the start, and the run
    diverges within 3 ms, as a DivergenceError that names the crossing (never a
    SingularMatrixError that asks for other plant.dependent joints)."""
    cfg, model, tracked, dependent = urdf_on_a_plane(*XARM, law, 5.0, 400, mode)
    err, ws = run_failing(cfg)
    assert len(ws) == 1
    w = ws[0]
    assert isinstance(err, mf.DivergenceError) and not isinstance(err, mf.SingularMatrixError)
    assert w.t == 0.0 < err.t < 3e-3
    assert w.feedback_ratio == w.worst_ratio >= w.ratio > w.limit  # G = 0: the feedback alone
    assert "lower controller.K" in str(w)
    assert "plant.dependent" not in str(err)
    assert f"at t = 0 s (h lambda_max(K_W + G I, D_W) = {w.ratio:.4g}" in str(err), str(err)
    assert f"a step of at most {w.stable_step:.4g}".replace("e-05", "e-5") in str(err), str(err)
    # the recorded ratio is numpy's generalized eigenvalue, K_W = W^T K W against D_W
    r = err.partial
    K = np.asarray(cfg.controller.K)
    rows = [0, 5, len(r) // 2]
    want = []
    for k in rows:
        W = plane_reduction(model, r.q[k], tracked, dependent)
        want.append(cfg.dt * generalized_max(W.T @ K @ W, W.T @ model.inertia(r.q[k]) @ W))
    np.testing.assert_allclose(r.stiffness[rows], want, rtol=1e-8)
    assert r.stiffness[0] == pytest.approx(w.ratio, rel=1e-12)


def test_the_xarm7_at_a_step_that_holds_its_gain_does_not_warn():
    cfg, *_ = urdf_on_a_plane(*XARM, "pd", 5.0, 100, "sampled", dt=5e-5)
    r, ws = run_warned(cfg)
    assert ws == [] and np.max(r.stiffness) < 2.0


def test_the_z1_under_the_adaptive_law_fails_as_a_divergence_naming_the_crossing():
    """K = 20 I under (15)-(16) at 1e-4 (h K / lambda_min(D) = 2.6 on the Unitree Z1)."""
    cfg, *_ = urdf_on_a_plane(
        "z1_description/urdf/z1.urdf", "gripperMover", "adaptive", 20.0, 400,
        locked={"jointGripper": 0.0},
    )  # fmt: skip
    err, ws = run_failing(cfg)
    assert isinstance(err, mf.DivergenceError)
    assert len(ws) == 1 and ws[0].t == 0.0 < err.t
    assert 2.6 < ws[0].feedback_ratio < 2.7
    assert "became too coarse for the loop's feedback at t = 0 s" in str(err)


# -- advice that holds --------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "duration"),
    [("paper-nonholonomic", 1.0), ("paper-holonomic-robust", 10.0)],
)
def test_the_delta_floor_the_warning_gives_holds_at_that_step(name, duration):
    """With delta(t) -> 0 the robust gain grows as 1/delta: no step holds it for ever,
    and the warning says so rather than name a step; the floor it names does hold."""
    cfg = mf.scenario(name).replace(duration=duration, dt=1e-4, record_every=10)
    cfg = cfg.replace(signals=["stiffness"])
    _, ws = run_warned(cfg)
    (w,) = ws
    assert w.unbounded and w.feedback_ratio < w.limit < w.ratio
    assert "no step holds it for ever" in str(w) and "of at most" not in str(w)
    floor = float(str(w).split("controller.delta.floor >= ")[1].split()[0])
    assert floor >= w.delta_floor
    held, ws = run_warned(cfg.with_value("controller.delta.floor", floor))
    assert ws == [] and np.max(held.stiffness) < w.limit


def test_a_ratio_just_past_its_limit_is_not_printed_as_the_limit():
    w = mf.StiffnessWarning.of(1.0, 2.0000004, 2.0, "zero-order hold", 1e-3, 1e-3 / 1.0000002)
    assert "= 2.0000004 " in str(w) and "limit 2;" in str(w)
    assert "at most 0.0009999998 s" in str(w) and "T = 0.001 s" in str(w)
    w = mf.StiffnessWarning.of(8.1, 2.785408136, 2.785293563405282, "rk4", 1e-4, 9.9996e-5)
    assert "= 2.7854 " in str(w) and "limit 2.7853;" in str(w)


def test_a_constant_delta_names_a_step_and_a_floor():
    """A bounded gain (delta constant): a step holds it, and so does a larger delta."""
    w = mf.StiffnessWarning.of(0.5, 3.0, 2.0, "zero-order hold", 1e-3, 2e-3 / 3, 0.5, 7.25, False)
    held = "a control period of at most 0.0006667 s holds it at the states this run reached"
    assert held in str(w)
    assert "or a floor controller.delta.floor >= 7.25" in str(w)


# -- realtime ---------------------------------------------------------------------


class _FakeClock:
    def __init__(self):
        self.t = 0.0

    def now(self):
        self.t += 1e-7
        return self.t

    def sleep(self, seconds):
        self.t += seconds


def test_realtime_warns_of_a_crossing():
    cfg = trolley_at_1e4(duration=0.2).replace(mode="sampled", control_period=1e-3)
    sim = mf.Simulator(cfg)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        realtime(sim, 1000.0, 0.2, clock=_FakeClock(), progress=False)
    ws = [w.message for w in caught if issubclass(w.category, mf.StiffnessWarning)]
    assert len(ws) == 1 and ws[0].method == "zero-order hold" and ws[0].t < 0.2
    assert sim.stiffness_warning is not None and sim.stiffness_warning.t == ws[0].t


def test_the_realtime_command_prints_the_warning(capsys):
    """ur5-table's gains ask for a period of 45 us: at 1 kHz its robust term crosses
    at the first period and the run diverges at 15 ms; the summary line says why,
    and the error names the crossing."""
    if "ur5" not in robots.available():
        pytest.skip("the robots extra (example-robot-data) is not installed")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = main(["realtime", "ur5-table", "--duration", "0.05"])
    out, err = capsys.readouterr()
    assert code == 2
    assert "warning: step too coarse for the loop's feedback from t = 0.001 s" in out, out
    assert "control period T = 0.001 s" in out and "controller.delta.floor >=" in out
    assert err.startswith("motionforce: error: DivergenceError: run diverged at t = "), err
    assert "became too coarse for the loop's feedback at t = 0.001 s" in err
    assert len(err.strip().splitlines()) == 1
    assert not [w for w in caught if issubclass(w.category, mf.StiffnessWarning)]
