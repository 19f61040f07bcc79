//! The standalone controller as hosts other than its own loop use it: the
//! pure torque and the explicit advance, the state rates, the checks of the
//! measured state, torque limits, and live changes of one key.

use motionforce::config::{Config, ModeKind};
use motionforce::controller::{OnDrift, Status};
use motionforce::sim::{self, StandaloneController};
use motionforce::Error;

const SCENARIOS: [&str; 6] = [
    "paper-holonomic",
    "paper-holonomic-robust",
    "paper-nonholonomic",
    "paper-nonholonomic-robust",
    "knife-edge",
    "n-link-wall",
];

fn scenario(name: &str) -> Config {
    let path = format!(
        "{}/python/motionforce/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Config::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn sampled(name: &str, duration: f64) -> Config {
    let mut cfg = scenario(name);
    cfg.mode = ModeKind::Sampled;
    cfg.duration = duration;
    cfg
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Runs a simulator of `cfg` and hands `f` its measurements at each instant
/// (`t, q, qdot, lam`) and, after the step, the torque it held.
fn along_a_run(cfg: &Config, mut f: impl FnMut(f64, &[f64], &[f64], &[f64], &[f64])) {
    let mut run = sim::build(cfg).unwrap();
    let (_, total) = run.progress();
    for _ in 0..total {
        let x = run.observe().unwrap();
        run.step(1).unwrap();
        let held = run.observe().unwrap().tau;
        f(x.t, &x.q, &x.qdot, &x.lam, &held);
    }
}

fn state_bits(c: &dyn StandaloneController) -> (Vec<u64>, Vec<u64>) {
    let (e, c) = c.state();
    (bits(&e), bits(&c))
}

#[test]
fn torque_then_advance_is_update_and_the_loops_torque_bit_for_bit() {
    for name in SCENARIOS {
        let cfg = sampled(name, 0.3);
        let mut split = sim::build_controller(&cfg).unwrap();
        let mut whole = sim::build_controller(&cfg).unwrap();
        let mut host = sim::build_controller(&cfg).unwrap();
        let s = split.sizes();
        let (mut a, mut b, mut c) = (vec![0.0; s.m], vec![0.0; s.m], vec![0.0; s.m]);
        let (mut e_rate, mut c_rate) = (vec![0.0; s.c], [0.0; 5]);
        let period = cfg.control_period;
        along_a_run(&cfg, |t, q, qdot, lam, held| {
            // A host integrating the states itself: x + h * rate.
            let (e0, c0) = host.state();
            host.rates(t, q, qdot, lam, &mut c, &mut e_rate, &mut c_rate)
                .unwrap();
            let e1: Vec<f64> = e0
                .iter()
                .zip(&e_rate)
                .map(|(x, r)| x + r * period)
                .collect();
            let mut c1 = [0.0; 5];
            for i in 0..5 {
                c1[i] = c0[i] + c_rate[i] * period;
            }
            host.set_state(&e1, &c1).unwrap();

            let status = split.torque(t, q, qdot, lam, &mut a).unwrap();
            assert_eq!(
                status.drift, 0.0,
                "{name}: a simulator's state is on the constraint"
            );
            split.advance(period).unwrap();
            whole.update(t, q, qdot, lam, period, &mut b).unwrap();
            assert_eq!(bits(&a), bits(&b), "{name} at t = {t}");
            assert_eq!(bits(&a), bits(held), "{name} at t = {t}");
            assert_eq!(bits(&a), bits(&c), "{name} at t = {t}");
            assert_eq!(state_bits(&*split), state_bits(&*whole), "{name}");
            assert_eq!(state_bits(&*split), state_bits(&*host), "{name}");
        });
    }
}

#[test]
fn torque_twice_changes_nothing_and_advance_twice_is_refused() {
    let cfg = sampled("paper-holonomic", 1.0);
    let mut ctrl = sim::build_controller(&cfg).unwrap();
    let (q, qd, lam) = ([1.0, std::f64::consts::FRAC_PI_2], [0.3, 0.0], [8.0]);
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    // Nothing computed yet: nothing to advance by.
    assert!(matches!(ctrl.advance(1e-3), Err(Error::Input { .. })));
    ctrl.torque(0.1, &q, &qd, &lam, &mut a).unwrap();
    let before = state_bits(&*ctrl);
    ctrl.torque(0.1, &q, &qd, &lam, &mut b).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(state_bits(&*ctrl), before, "torque changed the state");
    ctrl.advance(1e-3).unwrap();
    assert_ne!(state_bits(&*ctrl), before, "advance moved nothing");
    let after = state_bits(&*ctrl);
    match ctrl.advance(1e-3) {
        Err(Error::Input { what, message }) => {
            assert_eq!(what, "advance");
            assert!(message.contains("call torque first"), "{message}");
        }
        other => panic!("a second advance: {other:?}"),
    }
    assert_eq!(state_bits(&*ctrl), after);
    // An update consumes its own torque; reset and set_state drop a pending one.
    ctrl.torque(0.1, &q, &qd, &lam, &mut a).unwrap();
    ctrl.update(0.1, &q, &qd, &lam, 1e-3, &mut a).unwrap();
    assert!(ctrl.advance(1e-3).is_err());
    ctrl.torque(0.1, &q, &qd, &lam, &mut a).unwrap();
    ctrl.reset();
    assert!(ctrl.advance(1e-3).is_err());
    ctrl.torque(0.1, &q, &qd, &lam, &mut a).unwrap();
    ctrl.set_state(&[0.0], &[1.0; 5]).unwrap();
    assert!(ctrl.advance(1e-3).is_err());
    // A bad period is refused and the torque stays pending.
    ctrl.torque(0.1, &q, &qd, &lam, &mut a).unwrap();
    let before = state_bits(&*ctrl);
    for bad in [f64::NAN, f64::INFINITY, -1e-3] {
        assert!(matches!(ctrl.advance(bad), Err(Error::Input { .. })));
        assert_eq!(state_bits(&*ctrl), before);
    }
    ctrl.advance(1e-3).unwrap();
}

#[test]
fn bad_inputs_are_refused_and_leave_the_state_alone() {
    let cfg = sampled("paper-holonomic", 1.0);
    let mut ctrl = sim::build_controller(&cfg).unwrap();
    let (q, qd, lam) = ([1.0, std::f64::consts::FRAC_PI_2], [0.3, 0.0], [8.0]);
    let mut tau = [0.0; 2];
    ctrl.update(0.0, &q, &qd, &lam, 1e-3, &mut tau).unwrap();
    let before = state_bits(&*ctrl);
    let input = |r: motionforce::Result<Status>| match r {
        Err(Error::Input { what, .. }) => what,
        other => panic!("{other:?}"),
    };
    let (mut e, mut c) = ([0.0; 1], [0.0; 5]);
    for x in [f64::NAN, f64::INFINITY] {
        assert_eq!(input(ctrl.update(x, &q, &qd, &lam, 1e-3, &mut tau)), "t");
        assert_eq!(
            input(ctrl.torque(0.0, &[1.0, x], &qd, &lam, &mut tau)),
            "q[1]"
        );
        assert_eq!(
            input(ctrl.torque(0.0, &q, &[x, 0.0], &lam, &mut tau)),
            "qdot[0]"
        );
        assert_eq!(
            input(ctrl.rates(0.0, &q, &qd, &[x], &mut tau, &mut e, &mut c)),
            "lam[0]"
        );
    }
    assert_eq!(input(ctrl.torque(0.0, &q[..1], &qd, &lam, &mut tau)), "q");
    assert_eq!(input(ctrl.torque(0.0, &q, &qd, &lam, &mut [0.0; 3])), "tau");
    assert_eq!(
        input(ctrl.rates(0.0, &q, &qd, &lam, &mut tau, &mut [0.0; 2], &mut c)),
        "e_int_rate"
    );
    // A failed torque leaves nothing to advance by.
    assert!(ctrl.advance(1e-3).is_err());
    // A state rate that overflows: the period is what makes the next state infinite.
    ctrl.torque(0.0, &q, &qd, &lam, &mut tau).unwrap();
    assert!(matches!(ctrl.advance(1e308), Err(Error::Diverged { .. })));
    assert_eq!(state_bits(&*ctrl), before);
}

fn off_the_circle(on_drift: OnDrift, tol: f64) -> (Box<dyn StandaloneController>, [f64; 2]) {
    let mut cfg = sampled("paper-holonomic", 1.0);
    cfg.controller.on_drift = on_drift;
    cfg.controller.drift_tol = tol;
    // q2 1e-3 off the elbow angle the circle fixes.
    (
        sim::build_controller(&cfg).unwrap(),
        [1.0, std::f64::consts::FRAC_PI_2 + 1e-3],
    )
}

#[test]
fn a_state_off_the_constraint_warns_raises_or_passes() {
    let (qd, lam) = ([0.3, 0.0], [8.0]);
    let mut tau = [0.0; 2];
    let (mut warn, q) = off_the_circle(OnDrift::Warn, 1e-6);
    let status = warn.update(0.0, &q, &qd, &lam, 1e-3, &mut tau).unwrap();
    // |q - q_c| = 1e-3 against 1 + |q| = 1 + sqrt(1 + (pi/2 + 1e-3)^2).
    let want = 1e-3 / (1.0 + (1.0 + q[1] * q[1]).sqrt());
    assert!((status.drift - want).abs() < 1e-15, "{}", status.drift);
    assert!(status.drifted && !status.saturated);
    // The torque is the one at the state on the constraint.
    let (mut on, _) = off_the_circle(OnDrift::Warn, 1e-6);
    let mut tau_on = [0.0; 2];
    let q_on = [1.0, std::f64::consts::FRAC_PI_2];
    let s = on.update(0.0, &q_on, &qd, &lam, 1e-3, &mut tau_on).unwrap();
    assert!(!s.drifted && s.drift < 1e-15, "{}", s.drift);
    assert_eq!(bits(&tau), bits(&tau_on));

    let (mut loose, q) = off_the_circle(OnDrift::Warn, 1e-3);
    assert!(
        !loose
            .update(0.0, &q, &qd, &lam, 1e-3, &mut tau)
            .unwrap()
            .drifted
    );
    let (mut ignore, q) = off_the_circle(OnDrift::Ignore, 1e-6);
    let s = ignore.update(0.0, &q, &qd, &lam, 1e-3, &mut tau).unwrap();
    assert!(!s.drifted && s.drift > 0.0);

    let (mut raise, q) = off_the_circle(OnDrift::Raise, 1e-6);
    let before = state_bits(&*raise);
    match raise.update(0.0, &q, &qd, &lam, 1e-3, &mut tau) {
        Err(Error::Drift { t, drift, tol }) => {
            assert_eq!((t, tol), (0.0, 1e-6));
            assert!((drift - want).abs() < 1e-15);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(state_bits(&*raise), before);
    assert!(raise.torque(0.0, &q, &qd, &lam, &mut tau).is_err());
    assert!(
        raise.advance(1e-3).is_err(),
        "a refused torque left rates to advance by"
    );
    // A velocity off the constraint counts too: q2' must be 0 on the circle.
    let (mut raise, _) = off_the_circle(OnDrift::Raise, 1e-6);
    assert!(matches!(
        raise.update(0.0, &q_on, &[0.3, 1e-3], &lam, 1e-3, &mut tau),
        Err(Error::Drift { .. })
    ));
    // The trolley: a sideways velocity breaks the rolling constraint.
    let mut cfg = sampled("paper-nonholonomic", 1.0);
    cfg.controller.on_drift = OnDrift::Raise;
    let mut trolley = sim::build_controller(&cfg).unwrap();
    let q = [0.0, 4.0, 0.785];
    assert!(trolley
        .update(0.0, &q, &[0.0; 3], &[0.0], 1e-3, &mut tau)
        .is_ok());
    let skid = [0.1, 0.0, 0.0];
    assert!(matches!(
        trolley.update(0.0, &q, &skid, &[0.0], 1e-3, &mut tau),
        Err(Error::Drift { .. })
    ));
}

#[test]
fn a_saturated_torque_holds_the_states() {
    let mut cfg = sampled("paper-holonomic", 2.0);
    let free = sim::build_controller(&cfg).unwrap();
    cfg.controller.tau_max = vec![5.0, 3.0];
    let mut limited = sim::build_controller(&cfg).unwrap();
    let mut free = free;
    let q = [1.0, std::f64::consts::FRAC_PI_2];
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    // Far from the reference and the desired force: a large torque.
    let far = ([0.3, 0.0], [40.0]);
    free.update(0.5, &q, &far.0, &far.1, 1e-3, &mut a).unwrap();
    let before = state_bits(&*limited);
    let s = limited
        .update(0.5, &q, &far.0, &far.1, 1e-3, &mut b)
        .unwrap();
    assert!(s.saturated, "{a:?}");
    assert!(a[0].abs() > 5.0 || a[1].abs() > 3.0);
    for i in 0..2 {
        let max = cfg.controller.tau_max[i];
        assert_eq!(b[i], a[i].clamp(-max, max), "input {i}");
    }
    assert_eq!(state_bits(&*limited), before, "the states wound up");
    assert_eq!(limited.saturations(), 1);
    // The rates a host integrates are zero too.
    let (mut e, mut c) = ([1.0; 1], [1.0; 5]);
    let s = limited
        .rates(0.5, &q, &far.0, &far.1, &mut b, &mut e, &mut c)
        .unwrap();
    assert!(s.saturated && e == [0.0] && c == [0.0; 5]);
    // torque then advance counts once, at the advance.
    limited.torque(0.5, &q, &far.0, &far.1, &mut b).unwrap();
    limited.torque(0.5, &q, &far.0, &far.1, &mut b).unwrap();
    assert_eq!(limited.saturations(), 1);
    limited.advance(1e-3).unwrap();
    assert_eq!(limited.saturations(), 2);
    // Within the limits the states advance as without them, bit for bit.
    let near = ([1.0, 0.0], [10.0]);
    let mut free = sim::build_controller(&sampled("paper-holonomic", 2.0)).unwrap();
    limited.reset();
    assert_eq!(limited.saturations(), 0);
    limited
        .set_value("controller.tau_max", "[1000, 1000]")
        .unwrap();
    let s = limited
        .update(0.0, &q, &near.0, &near.1, 1e-3, &mut b)
        .unwrap();
    free.update(0.0, &q, &near.0, &near.1, 1e-3, &mut a)
        .unwrap();
    assert!(!s.saturated, "{b:?}");
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(state_bits(&*free), state_bits(&*limited));
}

#[test]
fn limits_are_checked_and_a_simulation_refuses_them() {
    let field = |cfg: &Config| match sim::build_controller(cfg) {
        Err(Error::Config { field, .. }) => field,
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted {:?}", cfg.controller.tau_max),
    };
    let mut cfg = sampled("paper-holonomic", 1.0);
    cfg.controller.tau_max = vec![1.0];
    assert_eq!(field(&cfg), "controller.tau_max");
    cfg.controller.tau_max = vec![1.0, 0.0];
    assert_eq!(field(&cfg), "controller.tau_max[1]");
    cfg.controller.tau_max = vec![1.0, 2.0];
    cfg.controller.drift_tol = -1.0;
    assert_eq!(field(&cfg), "controller.drift_tol");
    cfg.controller.drift_tol = 1e-6;
    match sim::build(&cfg) {
        Err(Error::Config { field, .. }) => assert_eq!(field, "controller.tau_max"),
        other => panic!("{:?}", other.err()),
    }
    let mut run = sim::build(&sampled("paper-holonomic", 1.0)).unwrap();
    assert!(run.set_value("controller.tau_max", "[1, 2]").is_err());
    // What is in the TOML files parses with the defaults.
    let c = scenario("paper-holonomic").controller;
    assert!(c.tau_max.is_empty() && c.drift_tol == 1e-6 && c.on_drift == OnDrift::Warn);
}

/// A live change of one key gives what a whole new configuration with that
/// change gives, bit for bit, and an invalid value changes nothing.
#[test]
fn a_live_change_is_a_reconfiguration_with_that_key() {
    let cfg = sampled("paper-holonomic", 1.0);
    type Edit = fn(&mut Config);
    let changes: [(&str, &str, Edit); 5] = [
        ("controller.K_I", "[2.5]", |c| c.controller.k_i = vec![2.5]),
        ("controller.rho", "[3]", |c| c.controller.rho = vec![3.0]),
        ("controller.delta.scale", "0.5", |c| {
            c.controller.delta.scale = 0.5
        }),
        ("controller.gamma", "[1,1,1,1,1]", |c| {
            c.controller.gamma = vec![1.0; 5]
        }),
        ("reference.lambda_d", "[12]", |c| {
            c.reference.lambda_d = vec![12.0]
        }),
    ];
    let q = [1.0, std::f64::consts::FRAC_PI_2];
    let (qd, lam) = ([0.3, 0.0], [8.0]);
    for (key, value, edit) in changes {
        let mut live = sim::build_controller(&cfg).unwrap();
        let mut whole = sim::build_controller(&cfg).unwrap();
        let mut edited = cfg.clone();
        edit(&mut edited);
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        live.update(0.0, &q, &qd, &lam, 1e-3, &mut a).unwrap();
        whole.update(0.0, &q, &qd, &lam, 1e-3, &mut b).unwrap();
        live.set_value(key, value).unwrap();
        whole.reconfigure(&edited).unwrap();
        live.update(0.1, &q, &qd, &lam, 1e-3, &mut a).unwrap();
        whole.update(0.1, &q, &qd, &lam, 1e-3, &mut b).unwrap();
        assert_eq!(bits(&a), bits(&b), "{key}");
        assert_eq!(state_bits(&*live), state_bits(&*whole), "{key}");
    }
    let mut live = sim::build_controller(&cfg).unwrap();
    let mut sim = sim::build(&cfg).unwrap();
    for (key, value, field) in [
        ("controller.K", "[[1,0],[0,-1]]", "controller.K"),
        ("controller.K_I", "[-1]", "controller.K_I[0]"),
        ("controller.K_I", "[1, 2]", "controller.K_I"),
        ("controller.tau_max", "[0, 1]", "controller.tau_max[0]"),
        ("controller.on_drift", "\"shout\"", "controller.on_drift"),
        ("reference.omega", "[1, 2]", "reference.omega"),
        ("dt", "1e-5", "dt"),
        ("disturbance.kind", "\"constant\"", "disturbance.kind"),
    ] {
        match live.set_value(key, value) {
            Err(Error::Config { field: f, .. }) => assert_eq!(f, field, "{key} = {value}"),
            other => panic!("{key} = {value}: {other:?}"),
        }
    }
    // The simulation changes its disturbance live; the controller has none.
    sim.set_value("disturbance.kind", "\"constant\"")
        .unwrap_err();
    // amplitude is no key of the "none" disturbance: the kind changes with its keys
    match sim.set_value("disturbance.amplitude", "[0.1, 0.2]") {
        Err(Error::Config { field, .. }) => assert_eq!(field, "disturbance.amplitude"),
        other => panic!("a key of another kind: {other:?}"),
    }
    sim.set_value(
        "disturbance",
        r#"{"kind": "constant", "amplitude": [0.1, 0.2]}"#,
    )
    .unwrap();
    sim.step(1).unwrap();
    // The refused values changed nothing: the next torque is the original's.
    let mut fresh = sim::build_controller(&cfg).unwrap();
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    live.update(0.0, &q, &qd, &lam, 1e-3, &mut a).unwrap();
    fresh.update(0.0, &q, &qd, &lam, 1e-3, &mut b).unwrap();
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn a_run_failing_at_its_start_after_a_live_change_names_the_changed_key() {
    // The diagnosis reruns the configuration the run holds when it fails,
    // live changes included: the gain set live is the one blamed.
    let mut cfg = scenario("cart-on-rail");
    cfg.mode = ModeKind::Continuous;
    cfg.duration = 0.01;
    let mut run = sim::build(&cfg).unwrap();
    run.set_value("controller.K_lambda", "[1e300]").unwrap();
    match run.step(1) {
        Err(Error::Config { field, message }) => {
            assert_eq!(field, "controller.K_lambda[0]");
            assert!(message.contains("out of scale"), "{message}");
        }
        other => panic!("expected the changed key named, got {other:?}"),
    }
}
