"""The controller driving MuJoCo models made from the plant's own description: the
paper's arm on its circle (a near-hard joint equality) and the UR5 holding its tool
on a table (a frictionless contact) track as the library's sampled simulation does."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

import motionforce as mf
from conftest import Q0, arm_terms, ur5_on_a_plane
from motionforce import _core, _mjcf, robots

mujoco = pytest.importorskip("mujoco")
mfm = pytest.importorskip("motionforce.mujoco")

PERIOD = 1e-3  # 1 kHz control
TIMESTEP = 1e-4  # MuJoCo's RK4 step: 10 substeps a period


def sampled(cfg, duration, **changes):
    return cfg.replace(
        mode="sampled", control_period=PERIOD, duration=duration, record_every=10, **changes
    )


def library_run(cfg):
    with warnings.catch_warnings():
        # (7) at 1 kHz: the held torque chatters after 2.5 s (docs/theory.md); both
        # runs see the same step, which is what is compared
        warnings.simplefilter("ignore", mf.StiffnessWarning)
        return mf.simulate(cfg)


@pytest.mark.parametrize("name", ["paper-holonomic-robust", "paper-holonomic"])
def test_the_paper_arm_in_mujoco_tracks_as_the_sampled_simulation(name):
    cfg = sampled(mf.scenario(name), 20.0)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    with warnings.catch_warnings():
        # the equality holds q2 within 1e-6 of pi/2 (drift_tol): no drift warning
        warnings.simplefilter("error", mf.ConstraintDriftWarning)
        mj = mfm.simulate(model, cfg)
    lib = library_run(cfg)
    assert np.array_equal(mj.t, lib.t)
    # measured: 8.8e-5 rad under (7), 4.2e-7 rad under (15)-(16)
    assert np.max(np.abs(mj.q - lib.q)) < 1e-3
    assert np.max(mj.residual) < 1e-5
    # the force, converted from MuJoCo's equality force with J: equal to 0.02 N/m
    # until the period first gets too coarse for the robust term (0.121 s under (7),
    # 2.527 s under (15)-(16)); from there the held torque chatters from period to
    # period and the force with it, in either host. Its integral agrees throughout.
    smooth = mj.t < lib.stiffness_warning.t
    assert np.count_nonzero(smooth) > 10
    assert np.max(np.abs(mj.lam_sensed - lib.lam_sensed)[smooth]) < 0.02
    assert np.max(np.abs(mj.lam - lib.lam)[smooth]) < 0.02
    assert abs(mj.lam_sensed[0, 0] - 8.12) < 0.01  # lambda(0) under zero torque
    assert np.max(np.abs(mj.e_lam_int - lib.e_lam_int)) < 0.05
    assert np.max(np.abs(mj.c_hat - lib.c_hat)) < 1e-3 * (1 + np.max(np.abs(lib.c_hat)))


def ur5_on_its_table(duration):
    """The UR5's tool0 pressed with 10 N on its table (conftest's), under the
    adaptive law, sampled at 1 kHz."""
    cfg, _ = ur5_on_a_plane("adaptive", duration)
    return sampled(cfg, duration)


needs_ur5 = pytest.mark.skipif(
    "ur5" not in robots.available(), reason="the robots extra (example-robot-data)"
)


@needs_ur5
def test_the_ur5_on_its_table_in_mujoco_tracks_as_the_sampled_simulation():
    cfg = ur5_on_its_table(5.0)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    with warnings.catch_warnings():
        warnings.simplefilter("error", mf.ConstraintDriftWarning)
        mj = mfm.simulate(model, cfg, constraint="tip")
    lib = library_run(cfg)
    # MuJoCo's contact is soft: the tool sinks into the table by the residual
    # (at most 1.1e-8 m with model_for's near-hard solref, solimp), and the
    # joints move by that over the tip's lever (~0.1-0.5 m), ~1e-7 rad. The
    # tolerance allows a hundred times that: measured 6.9e-7 rad, 2.3e-3 N.
    assert np.max(mj.residual) < 1e-6
    assert np.max(np.abs(mj.q - lib.q)) < 1e-5
    assert np.max(np.abs(mj.lam - lib.lam)) < 0.01
    assert np.max(np.abs(mj.c_hat - lib.c_hat)) < 1e-4 * (1 + np.max(np.abs(lib.c_hat)))
    # the contact only pushes: the tool pressed on the table throughout
    assert np.min(mj.lam) > 5.0


def test_bridge_step_is_one_control_period_of_simulate():
    cfg = sampled(mf.scenario("paper-holonomic"), 0.2)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    whole = mfm.simulate(model, cfg)
    bridge = mfm.Bridge(model, cfg)
    assert (bridge.substeps, bridge.actuation) == (10, "ctrl")
    data = mujoco.MjData(model)
    data.qpos[:] = cfg.plant.q0
    taus = [bridge.step(data) for _ in range(200)]
    assert abs(data.time - 0.2) < 1e-12
    # step reads MuJoCo's clock, which sums its timesteps; simulate sets it to
    # k * period: the torques differ by that rounding alone
    assert np.max(np.abs(np.array(taus)[::10] - whole.tau[:-1])) < 1e-9
    assert np.max(np.abs(data.qpos - whole.q[-1])) < 1e-12
    # the same torque written as a generalized force moves the arm the same way
    applied = mfm.simulate(model, cfg, actuation="qfrc_applied")
    assert np.max(np.abs(applied.q - whole.q)) < 1e-12
    named = mfm.simulate(model, cfg, constraint="circle")
    assert np.array_equal(named.lam, whole.lam)


def test_lambda_is_the_equality_force_over_j():
    """At rest at q0 under zero torque, (1) with q2 held (q2'' = 0) gives
    q1'' = -G_1 / D_11 and J_2 lambda = D_21 q1'' + G_2 (section V-A's terms,
    written independently in conftest): 8.12 N/m."""
    cfg = sampled(mf.scenario("paper-holonomic"), 0.1)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    data = mujoco.MjData(model)
    data.qpos[:] = cfg.plant.q0
    bridge = mfm.Bridge(model, cfg)
    t, q, qdot, lam = bridge.sense(data)
    D, _, G, J = arm_terms(q, qdot, cfg.plant)
    q1dd = -G[0] / D[0, 0]
    # MuJoCo's hardest equality (impedance 0.9999, its largest) still gives a little:
    # its force falls short of the rigid one by 5.4e-4 of it here, and the elbow
    # starts with q2'' = 7.3e-3 rad/s^2 rather than 0
    assert lam[0] == pytest.approx((D[1, 0] * q1dd + G[1]) / J[0, 1], rel=1e-3)
    assert lam[0] == pytest.approx(8.12, abs=0.01)


def test_a_joint_name_mismatch_raises():
    cfg = sampled(mf.scenario("paper-holonomic"), 0.1)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    for joints, field, what in [
        (["q1", "elbow"], "joints[1]", "'elbow', for the plant's coordinate 'q2', is no joint"),
        (["q1"], "joints", "the plant has 2 coordinates"),
        (3, "joints", "the plant has 2 coordinates"),
        (["q1", 2], "joints", "a string"),
        (["q1", "q1"], "joints[1]", "named twice"),
    ]:
        with pytest.raises(mf.InputError, match=what) as info:
            mfm.Bridge(model, cfg, joints=joints)
        assert info.value.field == field
    with pytest.raises(mf.InputError, match="no equality constraint or geom"):
        mfm.Bridge(model, cfg, constraint="wall")
    with pytest.raises(mf.ConfigError) as info:
        mfm.Bridge(model, cfg.replace(control_period=2.5e-4 * 1.1))
    assert info.value.field == "control_period"
    with pytest.raises(mf.ConfigError) as info:
        mfm.model_for(mf.scenario("knife-edge"))
    assert info.value.field == "plant.kind"


@needs_ur5
def test_a_model_of_another_robot_is_refused_by_name():
    cfg = ur5_on_its_table(0.1)
    arm = mfm.model_for(sampled(mf.scenario("paper-holonomic"), 0.1), timestep=TIMESTEP)
    with pytest.raises(mf.InputError, match="'shoulder_pan_joint'.*its joints: q1, q2") as info:
        mfm.Bridge(arm, cfg)
    assert info.value.field == "joints[0]"
    ur5 = mfm.model_for(cfg, timestep=TIMESTEP)
    # the URDF's joints in another order are other coordinates: the controller's
    # model then disagrees with MuJoCo's, which the caller asked for by name
    names = [ur5.joint(j).name for j in range(ur5.njnt)]
    assert names == list(mfm.Bridge(ur5, cfg).terms.names)


def test_bad_arguments_to_model_for_name_themselves():
    cfg = sampled(mf.scenario("paper-holonomic"), 0.1)
    for kwargs, field in [
        ({"timestep": -1e-4}, "timestep"),
        ({"timestep": float("nan")}, "timestep"),
        ({"timestep": True}, "timestep"),
        ({"timestep": "1e-4"}, "timestep"),
        ({"timestep": 3e-4}, "control_period"),
        ({"integrator": "leapfrog"}, "integrator"),
        ({"integrator": None}, "integrator"),
        ({"integrator": np.array(["RK4"])}, "integrator"),
        ({"solimp": ("a",)}, "solimp"),
        ({"solimp": (0.9,)}, "solimp"),
        ({"solimp": 0.9}, "solimp"),
        ({"solimp": "0.9 0.95"}, "solimp"),
        ({"solimp": (0.9, 0.95, 0.001, 0.5, 2.0, 1.0)}, "solimp"),
        ({"solimp": (0.9, np.nan)}, "solimp"),
        ({"solimp": (0.0, 0.95)}, "solimp[0]"),
        ({"solimp": (0.9, 1.5)}, "solimp[1]"),
        ({"solimp": (0.9, 0.95, -1.0)}, "solimp[2]"),
        ({"solimp": (0.9, 0.95, 0.001, 1.5)}, "solimp[3]"),
        ({"solimp": (0.9, 0.95, 0.001, 0.5, 0.5)}, "solimp[4]"),
        ({"solref": (np.nan, 1.0)}, "solref"),
        ({"solref": (0.02, np.inf)}, "solref"),
        ({"solref": (0.02,)}, "solref"),
        ({"solref": (0.02, 1.0, 1.0)}, "solref"),
        ({"solref": ("a", 1.0)}, "solref"),
        ({"solref": (True, 1.0)}, "solref"),
        ({"solref": 0.02}, "solref"),
        ({"solref": (0.02, -1.0)}, "solref"),
        ({"solref": (-100.0, 1.0)}, "solref"),
        ({"solref": (0.0, 1.0)}, "solref"),
    ]:
        with pytest.raises(mf.ConfigError) as info:
            mfm.model_for(cfg, **kwargs)
        assert info.value.field == field, kwargs
    # what MuJoCo accepts is taken: a shorter solimp is completed by MuJoCo's own
    # defaults, a negative solref is (-stiffness, -damping)
    for kwargs in (
        {"solimp": [0.9, 0.95]},
        {"solref": np.array([0.02, 1.0])},
        {"solref": (-1e4, -10)},
    ):
        assert isinstance(mfm.model_for(cfg, **kwargs), mujoco.MjModel)
    short = mfm.model_for(cfg, solimp=(0.99, 0.995))
    assert list(short.eq_solimp[0]) == [0.99, 0.995, 0.001, 0.5, 2.0]
    with pytest.raises(mf.ConfigError) as info:
        mfm.model_for("paper-holonomic")
    assert info.value.field == "config"
    with pytest.raises(mf.InputError) as info:
        mfm.Bridge("model.xml", cfg)
    assert info.value.field == "model"
    disturbed = cfg.replace(disturbance=mf.Disturbance(kind="constant", amplitude=[0.1, 0.0]))
    with pytest.raises(mf.ConfigError) as info:
        mfm.simulate(mfm.model_for(cfg), disturbed)
    assert info.value.field == "disturbance.kind"


@needs_ur5
def test_a_surface_model_for_cannot_make_is_refused():
    cfg = ur5_on_its_table(0.1)
    tip = _core.RigidBodyModel(str(robots.path("ur5")), "tool0").tip_position(Q0)
    sphere = {"kind": "sphere", "center": list(tip - [0.0, 0.0, 1.0]), "radius": 1.0}
    bad = cfg.replace(plant=dataclasses.replace(cfg.plant, surface=sphere))
    with pytest.raises(mf.ConfigError) as info:
        mfm.model_for(bad)
    assert info.value.field == "plant.surface.kind"


def test_a_soft_constraint_warns_once_per_run_and_the_result_lists_each_period():
    """With MuJoCo's default softness the elbow gives under the force (3e-3 rad in
    0.5 s), and the controller's drift check says so: once per run, with the first
    time, the worst drift and the count, the periods themselves on the result."""
    cfg = sampled(mf.scenario("paper-holonomic"), 0.5)
    soft = mfm.model_for(cfg, timestep=TIMESTEP, solref=(0.02, 1.0), solimp=(0.9, 0.95))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = mfm.simulate(soft, cfg)
    drift = [w for w in caught if issubclass(w.category, mf.ConstraintDriftWarning)]
    assert len(drift) == 1, [str(w.message) for w in drift[:3]]
    w = drift[0].message
    assert drift[0].filename == __file__  # it points at the caller
    events = result.drift_events
    assert events.ndim == 2 and events.shape[1] == 2 and len(events) > 100
    assert np.all(np.diff(events[:, 0]) > 0) and np.all(events[:, 1] > cfg.controller.drift_tol)
    assert (w.count, w.t, w.tol) == (len(events), events[0, 0], cfg.controller.drift_tol)
    assert w.drift == np.max(events[:, 1]) and w.t_worst == events[np.argmax(events[:, 1]), 0]
    assert f"in {len(events)} of 501 control periods" in str(w) and "drift_events" in str(w)
    assert np.max(np.abs(result.q[:, 1] - np.pi / 2)) > 1e-3
    # the bridge in a loop of one's own warns at the first period off it, and lists all
    bridge = mfm.Bridge(soft, cfg)
    data = mujoco.MjData(soft)
    data.qpos[:] = cfg.plant.q0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for _ in range(100):
            bridge.step(data)
    assert [w.category for w in caught] == [mf.ConstraintDriftWarning]
    assert "Bridge.drift_events" in str(caught[0].message)
    assert len(bridge.drift_events) == 99  # every period after the first
    # the core's runs integrate on the constraint: nothing to list
    assert mf.simulate(cfg.replace(duration=0.01)).drift_events is None
    cfg.controller.on_drift = "raise"
    with pytest.raises(mf.ConstraintDriftError) as info:
        mfm.simulate(soft, cfg)
    assert info.value.partial is not None and len(info.value.partial) == 1


def test_other_warnings_in_a_run_pass_through_once_each(monkeypatch):
    """The run catches the controller's drift warnings; any other warning issued
    meanwhile reaches the caller as it was, once."""
    from motionforce import _constraint

    h = _constraint.TwoLinkTerms.h

    def noisy_h(self, q):
        warnings.warn("h evaluated", RuntimeWarning, stacklevel=2)
        return h(self, q)

    monkeypatch.setattr(_constraint.TwoLinkTerms, "h", noisy_h)
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = mfm.simulate(mfm.model_for(cfg, timestep=TIMESTEP), cfg)
    assert [str(w.message) for w in caught] == ["h evaluated"] * len(result)


def test_the_bridge_result_says_truly_why_a_signal_is_missing():
    """A host sees no controller internals: asking for one says so, whether or not
    the configuration's signals name it; a host signal left out of them says to add it."""
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    assert "e" in cfg.signals
    result = mfm.simulate(model, cfg)
    for name in ("e", "s", "V", "desired", "stiffness"):
        with pytest.raises(mf.NotRecordedError, match="the MuJoCo bridge does not see") as info:
            getattr(result, name)
        assert "add it" not in str(info.value) and info.value.signal == name
    fewer = cfg.replace(signals=[s for s in cfg.signals if s != "tau"])
    with pytest.raises(mf.NotRecordedError, match="add it to the configuration's signals"):
        _ = mfm.simulate(model, fewer).tau


@needs_ur5
@pytest.mark.parametrize(
    "normal",
    [
        (0.0, 0.0, 1.0),
        (0.0, 0.0, -1.0),
        (0.0, 0.1, 1.0),
        (1.0, 1.0, 0.0),
        (0.0, -3.0, 0.5),
        (-1.0, 0.0, 0.0),
        (3e150, 0.0, 1e150),
        (0.0, 1e-150, 3e-150),
    ],
)
def test_model_for_lays_the_plane_along_the_configured_normal(normal):
    cfg = ur5_on_its_table(0.1)
    tip = _core.RigidBodyModel(str(robots.path("ur5")), "tool0").tip_position(Q0)
    n = np.asarray(normal) / np.max(np.abs(normal))
    n = n / np.linalg.norm(n)
    surface = {"kind": "plane", "normal": list(normal), "offset": float(n @ tip)}
    model = mfm.model_for(cfg.replace(plant=dataclasses.replace(cfg.plant, surface=surface)))
    plane = model.geom("surface").id
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, model.geom_quat[plane])
    # a plane geom faces along its z axis, and lies TIP_RADIUS below the surface
    assert np.max(np.abs(mat.reshape(3, 3)[:, 2] - n)) < 1e-12
    assert abs(n @ model.geom_pos[plane] - (n @ tip - _mjcf.TIP_RADIUS)) < 1e-12


@needs_ur5
def test_the_ur5_on_a_tilted_table_in_mujoco_tracks_as_the_sampled_simulation():
    """The table tilted about x by atan(0.1); measured 7.5e-7 rad and 2.2e-3 N, as on
    the level table (a plane left level gives 2.4 rad)."""
    cfg = ur5_on_its_table(2.0)
    tip = _core.RigidBodyModel(str(robots.path("ur5")), "tool0").tip_position(Q0)
    n = np.array([0.0, 0.1, 1.0]) / np.linalg.norm([0.0, 0.1, 1.0])
    surface = {"kind": "plane", "normal": [0.0, 0.1, 1.0], "offset": float(n @ tip)}
    cfg = cfg.replace(plant=dataclasses.replace(cfg.plant, surface=surface))
    with warnings.catch_warnings():
        warnings.simplefilter("error", mf.ConstraintDriftWarning)
        mj = mfm.simulate(mfm.model_for(cfg, timestep=TIMESTEP), cfg, constraint="tip")
    lib = library_run(cfg)
    assert np.max(mj.residual) < 1e-6
    assert np.max(np.abs(mj.q - lib.q)) < 1e-5
    assert np.max(np.abs(mj.lam - lib.lam)) < 0.01
    assert np.min(mj.lam) > 5.0


def _arm_xml(cfg, actuators):
    """The arm's MJCF as model_for writes it, with ``actuators`` in place of its motors."""
    model_xml = _mjcf._two_link(
        cfg.plant,
        f'timestep="{TIMESTEP}" integrator="RK4"',
        'solref="0.0002 1" solimp="0.9999 0.9999 0.001 0.5 2"',
    )
    start, end = model_xml.index("<actuator>"), model_xml.index("</actuator>")
    return model_xml[:start] + f"<actuator>{actuators}" + model_xml[end:]


def test_an_actuation_that_cannot_carry_the_torque_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # where MuJoCo would write MUJOCO_LOG.TXT
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    for edit, what, field in [
        (lambda m: m.actuator_gear.__setitem__((0, 0), 0.0), "'tau1' .*gear 0", "actuation"),
        (lambda m: m.actuator_gainprm.__setitem__((1, 0), 0.0), "gain 0", "actuation"),
        # a number that is not finite is the model's, named where it is
        (lambda m: m.actuator_gear.__setitem__((1, 0), np.nan), "nan", "model.actuator_gear[1, 0]"),
        (lambda m: m.actuator_gear.__setitem__((0, 0), np.inf), "inf", "model.actuator_gear[0, 0]"),
        (
            lambda m: m.actuator_gainprm.__setitem__((0, 0), np.nan),
            "nan",
            "model.actuator_gainprm[0, 0]",
        ),
    ]:
        model = mfm.model_for(cfg, timestep=TIMESTEP)
        edit(model)
        for make in (mfm.Bridge, mfm.simulate):
            with pytest.raises(mf.InputError, match=what) as info:
                make(model, cfg)
            assert info.value.field == field
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    model.actuator_ctrllimited[0] = 1
    model.actuator_ctrlrange[0] = [0.0, 0.0]
    with pytest.raises(mf.InputError, match="ctrlrange"):
        mfm.Bridge(model, cfg)
    # a motor on a joint the plant does not map, none on q2
    xml = _arm_xml(cfg, '<motor name="m1" joint="q1"/><motor name="m2" joint="q1"/>')
    other = mujoco.MjModel.from_xml_string(xml)
    with pytest.raises(mf.InputError, match="none on q2") as info:
        mfm.Bridge(other, cfg, actuation="ctrl")
    assert info.value.field == "actuation"
    assert mfm.Bridge(other, cfg).actuation == "qfrc_applied"
    # a servo on a mapped joint adds a force of its own at any torque
    servo = mujoco.MjModel.from_xml_string(
        _arm_xml(cfg, '<motor joint="q1"/><motor joint="q2"/><position joint="q2" kp="50"/>')
    )
    for actuation in ("auto", "ctrl", "qfrc_applied"):
        with pytest.raises(mf.InputError, match="adds a force of its own"):
            mfm.Bridge(servo, cfg, actuation=actuation)


def test_a_run_mujoco_resets_or_zeroes_is_no_success(tmp_path, monkeypatch):
    """MuJoCo answers a non-finite or huge control, velocity or acceleration with a
    warning and a reset (or zeroed controls) and steps on: the bridge raises,
    with what was recorded."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to MUJOCO_LOG.TXT here
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    tiny = mfm.model_for(cfg, timestep=TIMESTEP)
    tiny.actuator_gear[:, 0] = 1e-12  # ctrl = tau / 1e-12, beyond MuJoCo's 1e10
    with pytest.raises(mf.DivergenceError, match="mjWARN_BADCTRL") as info:
        mfm.simulate(tiny, cfg)
    assert info.value.quantity == "ctrl" and isinstance(info.value.partial, mf.Result)
    # gravity 1e5 times the arm's: the torque that holds it is beyond 1e10 a few
    # periods in, after the first row
    heavy = mfm.model_for(cfg, timestep=TIMESTEP)
    heavy.opt.gravity[1] = -1e6
    with pytest.raises(mf.DivergenceError, match="MuJoCo zeroed the controls") as info:
        with pytest.warns(mf.ConstraintDriftWarning):  # the arm sags before
            mfm.simulate(heavy, cfg)
    assert len(info.value.partial) >= 1 and info.value.partial.t[0] == 0.0
    assert 0.0 < info.value.t < 0.05
    # a velocity of 1e9 rad/s makes MuJoCo's acceleration huge: it resets the state
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    for actuation in ("ctrl", "qfrc_applied"):
        bridge = mfm.Bridge(model, cfg, actuation=actuation)
        data = mujoco.MjData(model)
        data.qpos[:] = cfg.plant.q0
        bridge.step(data)
        data.qvel[0] = 1e9
        # (seen in the acceleration mj_forward gives, before MuJoCo's step resets)
        with pytest.raises(mf.DivergenceError, match="beyond its bound 1e\\+10.*resets the st"):
            bridge.step(data)
    # a singular inertia matrix
    massless = mfm.model_for(cfg, timestep=TIMESTEP)
    massless.body_mass[:] = 0.0
    massless.body_inertia[:] = 0.0
    with pytest.raises(mf.SingularMatrixError, match="inertia matrix") as info:
        mfm.simulate(massless, cfg)
    assert isinstance(info.value.partial, mf.Result)


@pytest.mark.parametrize("timestep", [0.0, np.nan, np.inf, -1e-4, 1e-300, 1e-12])
def test_a_model_timestep_the_bridge_cannot_step_is_refused(timestep):
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    model.opt.timestep = timestep
    for make in (mfm.Bridge, mfm.simulate):
        with pytest.raises(mf.InputError) as info:
            make(model, cfg)
        assert info.value.field == "model.opt.timestep"
    with pytest.raises(mf.ConfigError) as info:
        mfm.model_for(cfg, timestep=timestep)
    assert info.value.field == "timestep"


def test_a_fresh_mjdata_off_the_constraint_is_named():
    """A fresh MjData holds qpos0: the arm stretched, q2 = 0, where J = 0."""
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    bridge = mfm.Bridge(model, cfg)
    for call in (bridge.step, bridge.sense, bridge.lam):
        data = mujoco.MjData(model)
        with pytest.raises(mf.SingularMatrixError, match="its q0") as info:
            call(data)
        assert info.value.matrix == "J J^T" and info.value.t == 0.0


def test_bad_data_and_torques_given_to_the_bridge_name_themselves():
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    bridge = mfm.Bridge(model, cfg)
    other = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><joint/><geom size='.1'/></body></worldbody></mujoco>"
    )
    for data in (None, "data", model, mujoco.MjData(other)):
        for call in (bridge.step, bridge.sense, bridge.lam, bridge.state):
            with pytest.raises(mf.InputError) as info:
                call(data)
            assert info.value.field == "data"
    data = mujoco.MjData(model)
    for tau in ([1.0], [1.0, np.nan], ["a", "b"], object(), [[1.0, 2.0]], [1j, 2.0]):
        with pytest.raises(mf.InputError) as info:
            bridge.apply(data, tau)
        assert info.value.field == "tau"
    for kwargs, field in [
        ({"actuation": ["ctrl"]}, "actuation"),
        ({"actuation": np.array([1, 2])}, "actuation"),
        ({"constraint": np.array([1, 2])}, "constraint"),
    ]:
        with pytest.raises(mf.InputError) as info:
            mfm.Bridge(model, cfg, **kwargs)
        assert info.value.field == field


def _set(array, index, value):
    array[index] = value


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda m: _set(m.body_mass, 1, np.nan), "model.body_mass[1]"),
        (lambda m: _set(m.body_inertia, (2, 1), np.nan), "model.body_inertia[2, 1]"),
        (lambda m: _set(m.body_ipos, (1, 0), np.inf), "model.body_ipos[1, 0]"),
        (lambda m: _set(m.dof_damping, 0, np.nan), "model.dof_damping[0]"),
        (lambda m: _set(m.dof_armature, 1, np.nan), "model.dof_armature[1]"),
        (lambda m: _set(m.dof_frictionloss, 0, np.nan), "model.dof_frictionloss[0]"),
        (lambda m: _set(m.jnt_stiffness, 1, -np.inf), "model.jnt_stiffness[1]"),
        (lambda m: _set(m.eq_solref, (0, 1), np.nan), "model.eq_solref[0, 1]"),
        (lambda m: _set(m.opt.gravity, 1, np.nan), "model.opt.gravity[1]"),
        (lambda m: _set(m.opt.wind, 0, np.nan), "model.opt.wind[0]"),
        (lambda m: setattr(m.opt, "viscosity", np.nan), "model.opt.viscosity"),
        # finite numbers whose dynamics overflow at rest
        (lambda m: _set(m.body_mass, 1, 1e308), "model"),
        (lambda m: _set(m.opt.gravity, 1, -1e308), "model"),
        (lambda m: _set(m.opt.gravity, 1, -1e300), "model"),
    ],
)
def test_a_model_whose_numbers_are_not_finite_or_overflow_is_refused(
    edit, field, tmp_path, monkeypatch
):
    """MuJoCo steps such a model without a warning (it zeroes the acceleration of a
    NaN mass), so a run of it would be a 'success' that never moved."""
    monkeypatch.chdir(tmp_path)  # where MuJoCo would write MUJOCO_LOG.TXT
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    edit(model)
    for make in (mfm.Bridge, mfm.simulate):
        with pytest.raises(mf.InputError) as info:
            make(model, cfg)
        assert info.value.field == field, str(info.value)


def test_a_run_whose_dynamics_overflow_or_that_mujoco_resets_every_step_fails(
    tmp_path, monkeypatch
):
    """What passes at rest and overflows once moving (a damping of 1e308) is a
    DivergenceError with the rows before it; and a reset on every step is one
    too, though MuJoCo's counter of it reads 1 before and after (its reset zeroes
    the counters, then counts itself)."""
    monkeypatch.chdir(tmp_path)  # where MuJoCo would write MUJOCO_LOG.TXT
    cfg = sampled(mf.scenario("paper-holonomic"), 0.05)
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    model.dof_damping[0] = 1e308
    with pytest.raises(mf.DivergenceError, match="beyond its bound") as info:
        mfm.simulate(model, cfg)
    assert info.value.quantity in ("qacc_smooth", "qacc", "qfrc_passive")
    assert isinstance(info.value.partial, mf.Result) and len(info.value.partial) >= 1
    model = mfm.model_for(cfg, timestep=TIMESTEP)
    bridge = mfm.Bridge(model, cfg, actuation="qfrc_applied")
    data = mujoco.MjData(model)
    data.qpos[:] = cfg.plant.q0
    bridge.step(data)
    bad_qpos = int(mujoco.mjtWarning.mjWARN_BADQPOS)
    data.warning.number[bad_qpos] = 1  # as a reset in the period before leaves it
    data.qpos[0] = 1e11  # beyond mjMAXVAL: MuJoCo's step resets the state
    with (
        pytest.raises(mf.DivergenceError, match="MuJoCo reset its state.*BADQPOS"),
        warnings.catch_warnings(),
    ):
        warnings.simplefilter("ignore", mf.ConstraintDriftWarning)
        bridge.step(data)
    assert data.warning.number[bad_qpos] == 2  # the counters stay MuJoCo's
