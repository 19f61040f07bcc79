//! `cargo bench --bench latency`: the cost of one standalone controller
//! update, call by call, over a million calls (median, 99.9th percentile,
//! slowest), for the paper's arm and trolley; and of a live change of one
//! gain (`set_value`). Each call is timed with `Instant::now()` around it;
//! the cost of the two clock reads alone is printed first (it is included
//! in every figure).

use motionforce::config::Config;
use motionforce::sim;
use std::hint::black_box;
use std::time::Instant;

const CALLS: usize = 1_000_000;

fn scenario(name: &str) -> Config {
    let path = format!(
        "{}/python/motionforce/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Config::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Median, 99.9th percentile and slowest of `ns` (sorted in place).
fn report(what: &str, ns: &mut [u64]) {
    ns.sort_unstable();
    let at = |p: f64| ns[((ns.len() - 1) as f64 * p).round() as usize];
    println!(
        "{what:58} median {:6} ns   p99.9 {:6} ns   max {:8} ns",
        at(0.5),
        at(0.999),
        ns[ns.len() - 1]
    );
}

fn timed(ns: &mut Vec<u64>, mut f: impl FnMut(usize)) {
    ns.clear();
    for k in 0..CALLS {
        let start = Instant::now();
        f(k);
        ns.push(start.elapsed().as_nanos() as u64);
    }
}

fn main() {
    // `cargo bench` passes --bench; nothing else is read.
    let mut ns = Vec::with_capacity(CALLS);
    timed(&mut ns, |k| {
        black_box(k);
    });
    report("two clock reads (included below)", &mut ns);
    // A scenario and a state on its constraint: q, q', lambda.
    type Case = (&'static str, Vec<f64>, Vec<f64>, Vec<f64>);
    let states: [Case; 2] = [
        (
            "paper-holonomic",
            vec![1.0, std::f64::consts::FRAC_PI_2],
            vec![0.3, 0.0],
            vec![10.0],
        ),
        (
            "paper-nonholonomic",
            vec![0.0, 4.0, 0.785],
            vec![0.0; 3],
            vec![0.0],
        ),
    ];
    for (name, q, qdot, lam) in states {
        let mut cfg = scenario(name);
        cfg.controller.on_drift = motionforce::controller::OnDrift::Ignore;
        let mut ctrl = sim::build_controller(&cfg).unwrap();
        let mut tau = vec![0.0; ctrl.sizes().m];
        timed(&mut ns, |k| {
            let t = k as f64 * 1e-3;
            ctrl.update(black_box(t), &q, &qdot, &lam, 1e-3, &mut tau)
                .unwrap();
            black_box(&tau);
        });
        report(&format!("{name}: update (StandaloneController)"), &mut ns);
        ctrl.reset();
        timed(&mut ns, |k| {
            let t = k as f64 * 1e-3;
            ctrl.torque(black_box(t), &q, &qdot, &lam, &mut tau)
                .unwrap();
            ctrl.advance(1e-3).unwrap();
            black_box(&tau);
        });
        report(&format!("{name}: torque then advance"), &mut ns);
    }
    let mut ctrl = sim::build_controller(&scenario("paper-holonomic")).unwrap();
    let values = ["[1.0]", "[2.0]"];
    ns.clear();
    for k in 0..CALLS / 10 {
        let start = Instant::now();
        ctrl.set_value("controller.K_I", values[k & 1]).unwrap();
        ns.push(start.elapsed().as_nanos() as u64);
    }
    report(
        "paper-holonomic: set_value(\"controller.K_I\", ...)",
        &mut ns,
    );
}
