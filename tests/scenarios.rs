//! The built-in scenario files, run from Rust: the same TOML the Python
//! package ships, parsed by the same schema.

use motionforce::closed_loop::RK4_LIMIT;
use motionforce::config::Config;
use motionforce::recorder::Signal;
use motionforce::sim;

fn scenario(name: &str) -> Config {
    let path = format!(
        "{}/python/motionforce/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    toml::from_str(&text).unwrap()
}

fn short(mut cfg: Config, duration: f64) -> Config {
    cfg.duration = duration;
    cfg
}

#[test]
fn paper_scenarios_parse_and_run_on_the_constraint() {
    for name in ["paper-holonomic", "paper-holonomic-robust"] {
        let cfg = short(scenario(name), 2.0);
        let (rec, err) = sim::build(&cfg).unwrap().run_to_end();
        assert!(err.is_none(), "{name}: {err:?}");
        assert_eq!(rec.len(), 2001);
        assert_eq!(*rec.t().last().unwrap(), 2.0);
        assert!(rec.get(Signal::Residual).iter().all(|&r| r < 1e-14));
        assert!(rec.get(Signal::Tau).iter().all(|x| x.is_finite()));
    }
}

#[test]
fn json_and_toml_describe_the_same_config() {
    let cfg = scenario("paper-holonomic");
    let json = serde_json::to_string(&cfg).unwrap();
    assert_eq!(Config::from_json(&json).unwrap(), cfg);
}

#[test]
fn unknown_keys_and_wrong_types_name_the_path() {
    let cfg = scenario("paper-holonomic");
    let mut value = serde_json::to_value(&cfg).unwrap();
    value["controller"]["Kp"] = serde_json::json!(1.0);
    let err = Config::from_json(&value.to_string()).unwrap_err();
    assert!(err.to_string().starts_with("controller"), "{err}");
    let mut value = serde_json::to_value(&cfg).unwrap();
    value["plant"]["m1"] = serde_json::json!("heavy");
    let err = Config::from_json(&value.to_string()).unwrap_err();
    // The plant table is tagged by `kind`: the path goes on inside it.
    assert_eq!(
        err.to_string(),
        "plant.m1: expected a number, got 'heavy'",
        "{err}"
    );
}

#[test]
fn decimation_keeps_every_kth_row_and_the_last() {
    let mut cfg = short(scenario("paper-holonomic"), 1.0);
    cfg.record_every = 1;
    let (full, _) = sim::build(&cfg).unwrap().run_to_end();
    cfg.record_every = 300;
    let (dec, _) = sim::build(&cfg).unwrap().run_to_end();
    let want: Vec<f64> = (0..full.len())
        .filter(|k| k % 300 == 0 || *k == full.len() - 1)
        .map(|k| full.t()[k])
        .collect();
    assert_eq!(dec.t(), want);
    for (i, &t) in dec.t().iter().enumerate() {
        let k = full.t().iter().position(|&x| x == t).unwrap();
        assert_eq!(
            &dec.get(Signal::Q)[2 * i..2 * i + 2],
            &full.get(Signal::Q)[2 * k..2 * k + 2]
        );
    }
}

#[test]
fn the_adaptive_law_records_v_with_c_tilde_only_when_the_true_bounds_are_given() {
    let printed = short(scenario("paper-holonomic"), 0.5);
    let mut known = printed.clone();
    known.controller.bounds = vec![6.0, 0.0, 2.0, 37.35, 0.0];
    let (a, err) = sim::build(&printed).unwrap().run_to_end();
    assert!(err.is_none());
    let (b, err) = sim::build(&known).unwrap().run_to_end();
    assert!(err.is_none());
    // The law never reads the bounds: the same run.
    assert_eq!(a.get(Signal::Q), b.get(Signal::Q));
    assert_eq!(a.get(Signal::CHat), b.get(Signal::CHat));
    // V differs by sum (c_tilde^2 - c_hat^2) / (2 gamma); at t = 0, c_hat = 0.
    let c2: f64 = [6.0f64, 0.0, 2.0, 37.35, 0.0]
        .iter()
        .map(|c| c * c / 0.2)
        .sum();
    assert!((b.get(Signal::V)[0] - a.get(Signal::V)[0] - c2).abs() < 1e-9 * c2);
    assert!(a.get(Signal::DeltaBar).iter().all(|x| x.is_nan()));
    // delta_bar(0) = delta(0) sum c + sigma(0) sum c^2 / (2 gamma)
    let expected = 45.35 + c2;
    assert!((b.get(Signal::DeltaBar)[0] - expected).abs() < 1e-9 * expected);
    // nu(0) = min{1, 1 / 0.2} / max{D11 = 5, 10} = 0.1, the same with or without
    assert_eq!(a.get(Signal::Nu), b.get(Signal::Nu));
    assert!((a.get(Signal::Nu)[0] - 0.1).abs() < 1e-12);
    // a negative true bound is refused, as for the robust law
    known.controller.bounds[1] = -1.0;
    let err = sim::build(&known).err().unwrap().to_string();
    assert!(err.contains("controller.bounds[1]"), "{err}");
}

/// The trolley at `dt = 1e-4` passes RK4's limit for its robust term at
/// 0.124 s: the record carries the first crossing whatever it records, and
/// keeps it when the run fails later; at the scenario's `dt` there is none.
#[test]
fn a_step_too_coarse_for_the_robust_term_is_carried_by_the_record() {
    let mut cfg = short(scenario("paper-nonholonomic"), 0.3);
    cfg.dt = 1e-4;
    cfg.record_every = 10;
    cfg.signals = vec!["q".into()];
    let (rec, err) = sim::build(&cfg).unwrap().run_to_end();
    assert!(err.is_none(), "{err:?}");
    let c = rec.stiffness.expect("a crossing");
    assert!((0.12..0.126).contains(&c.t), "{c:?}");
    assert_eq!((c.method, c.step, c.limit), ("rk4", 1e-4, RK4_LIMIT));
    assert!(c.ratio > c.limit && c.worst_ratio >= c.ratio);
    assert!(c.stable_step <= c.step * c.limit / c.worst_ratio);
    // theta_d = 2 sin t takes theta past pi/2, where the run diverges.
    cfg.duration = 2.0;
    cfg.reference.amplitude = vec![1.0, 2.0];
    let (rec, err) = sim::build(&cfg).unwrap().run_to_end();
    assert!(err.is_some());
    assert!(
        rec.stiffness.is_some_and(|c| c.t < 0.13),
        "{:?}",
        rec.stiffness
    );
    let (rec, _) = sim::build(&short(scenario("paper-nonholonomic"), 0.3))
        .unwrap()
        .run_to_end();
    assert_eq!(rec.stiffness, None);
}
