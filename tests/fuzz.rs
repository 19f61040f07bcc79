//! Fuzzing the boundary with proptest: the configuration parser and the
//! step. Whatever the input, the core returns `Ok` or an `Error`: it never
//! panics, and a run that ends `Ok` has finite signals.

use motionforce::config::Config;
use motionforce::recorder::Signal;
use motionforce::sim;
use proptest::prelude::*;
use serde_json::Value;

fn scenario_json(name: &str) -> Value {
    let path = format!(
        "{}/python/motionforce/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let cfg: Config = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    serde_json::to_value(cfg).unwrap()
}

/// Every numeric leaf of a JSON value, by path.
fn leaves(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                path.push(k.clone());
                leaves(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(i.to_string());
                leaves(x, path, out);
                path.pop();
            }
        }
        Value::Number(_) => out.push(path.clone()),
        _ => {}
    }
}

fn set(v: &mut Value, path: &[String], x: Value) {
    let mut node = v;
    for p in path {
        node = match node {
            Value::Object(m) => m.get_mut(p).unwrap(),
            Value::Array(a) => &mut a[p.parse::<usize>().unwrap()],
            _ => unreachable!(),
        };
    }
    *node = x;
}

fn wild_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e3f64..1e3,
        Just(0.0),
        Just(-1.0),
        Just(1e300),
        Just(-1e300),
        Just(f64::MIN_POSITIVE),
        -2.0f64..2.0,
    ]
}

fn run_short(value: &Value) {
    let text = value.to_string();
    let Ok(mut cfg) = Config::from_json(&text) else {
        return;
    };
    // keep runs short: at most a few hundred steps
    if cfg.duration.is_finite() && cfg.dt.is_finite() && cfg.dt > 0.0 {
        let step = if cfg.control_period.is_finite() && cfg.control_period > 0.0 {
            cfg.control_period.max(cfg.dt)
        } else {
            cfg.dt
        };
        cfg.duration = (cfg.duration.abs().min(300.0 * step)).max(step);
        cfg.duration = (cfg.duration / step).round().max(1.0) * step;
    }
    let Ok(mut s) = sim::build(&cfg) else { return };
    let (rec, err) = s.run_to_end();
    if err.is_none() {
        assert!([Signal::Tau, Signal::Q, Signal::Lam]
            .iter()
            .flat_map(|&s| rec.get(s))
            .all(|x| x.is_finite()));
    }
}

proptest! {
    // A fixed seed: the same cases every run, so that a failure reproduces and
    // a passing suite stays passing.
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(1),
        ..ProptestConfig::with_cases(400)
    })]

    #[test]
    fn mutated_configs_never_panic(
        which in 0usize..4,
        edits in proptest::collection::vec((any::<proptest::sample::Index>(), wild_number()), 1..5),
    ) {
        let name = ["paper-holonomic", "paper-holonomic-robust", "paper-nonholonomic", "n-link-wall"][which];
        let mut value = scenario_json(name);
        let mut paths = Vec::new();
        leaves(&value, &mut Vec::new(), &mut paths);
        for (index, x) in edits {
            let path = &paths[index.index(paths.len())];
            let number = serde_json::Number::from_f64(x).map(Value::Number).unwrap_or(Value::Null);
            set(&mut value, path, number);
        }
        run_short(&value);
    }

    #[test]
    fn arbitrary_text_never_panics(text in ".{0,200}") {
        let _ = Config::from_json(&text);
    }

    #[test]
    fn wrong_shapes_never_panic(which in 0usize..4, drop in any::<proptest::sample::Index>(), extra in any::<bool>()) {
        let name = ["paper-holonomic", "paper-holonomic-robust", "paper-nonholonomic", "n-link-wall"][which];
        let mut value = scenario_json(name);
        // shorten or lengthen one list
        let mut lists = Vec::new();
        collect_lists(&value, &mut Vec::new(), &mut lists);
        let path = lists[drop.index(lists.len())].clone();
        let mut node = &mut value;
        for p in &path {
            node = match node {
                Value::Object(m) => m.get_mut(p).unwrap(),
                Value::Array(a) => &mut a[p.parse::<usize>().unwrap()],
                _ => unreachable!(),
            };
        }
        if let Value::Array(a) = node {
            if extra { a.push(Value::from(1.0)); } else { a.pop(); }
        }
        run_short(&value);
    }
}

fn collect_lists(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                path.push(k.clone());
                collect_lists(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            out.push(path.clone());
            for (i, x) in a.iter().enumerate() {
                path.push(i.to_string());
                collect_lists(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}
