//! The run `benches/bench_vs_python.py` times, in Rust alone, for profilers:
//! the paper's holonomic scenario sampled at 10 kHz with one RK4 step per
//! period, 10 s (100 000 steps). Prints the median time per step, and the
//! fastest.
//!
//! ```text
//! cargo build --release --example sampled_run
//! target/release/examples/sampled_run [--record SIGNALS] [--repeat N] [--mode continuous] [--duration S]
//! valgrind --tool=callgrind target/release/examples/sampled_run --repeat 1
//! ```
//!
//! Without `--record` only the last instant is recorded; `--record q,tau,lam`
//! records those signals at every instant (`--record all`: all of them).
//! `--mode continuous` runs the continuous loop instead (RK4, `dt = 1e-4`);
//! `--duration S` runs `S` seconds instead of 10.

use motionforce::config::{Config, ModeKind};
use motionforce::recorder::SIGNAL_NAMES;
use motionforce::sim;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/python/motionforce/scenarios/paper-holonomic.toml"
    );
    let mut cfg: Config = toml::from_str(&std::fs::read_to_string(path)?)?;
    cfg.mode = ModeKind::Sampled;
    cfg.control_period = 1e-4;
    cfg.dt = 1e-4;
    cfg.duration = 10.0;
    cfg.record_every = u64::MAX;
    let mut repeat = 20;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let value = args.next().ok_or(format!("{arg} needs a value"))?;
        match arg.as_str() {
            "--record" => {
                cfg.record_every = 1;
                cfg.signals = match value.as_str() {
                    "all" => SIGNAL_NAMES.iter().map(|s| s.to_string()).collect(),
                    list => list.split(',').map(str::to_string).collect(),
                };
            }
            "--repeat" => repeat = value.parse()?,
            "--duration" => cfg.duration = value.parse()?,
            "--mode" => {
                cfg.mode = match value.as_str() {
                    "sampled" => ModeKind::Sampled,
                    "continuous" => ModeKind::Continuous,
                    _ => return Err(format!("--mode {value}: sampled or continuous").into()),
                }
            }
            _ => return Err(format!("unknown argument {arg}").into()),
        }
    }
    let mut seconds = Vec::with_capacity(repeat);
    for _ in 0..repeat.max(1) {
        // Built inside the timing: the record's columns are allocated there.
        let start = Instant::now();
        let mut run = sim::build(&cfg)?;
        let (record, error) = run.run_to_end();
        seconds.push(start.elapsed().as_secs_f64());
        if let Some(e) = error {
            return Err(e.into());
        }
        std::hint::black_box(record);
    }
    seconds.sort_by(f64::total_cmp);
    let steps = (cfg.duration / cfg.dt).round();
    // The fastest run is the one least disturbed by whatever else shares the
    // machine: compare two builds by it when the median wanders.
    println!(
        "median {:.1} ns per step over {} runs (fastest {:.1})",
        seconds[seconds.len() / 2] / steps * 1e9,
        seconds.len(),
        seconds[0] / steps * 1e9
    );
    Ok(())
}
