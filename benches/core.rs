//! `cargo bench`: the paper's holonomic scenario in the core, without Python.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use motionforce::config::{Config, ModeKind};
use motionforce::sim;
use std::hint::black_box;

fn scenario(name: &str) -> Config {
    let path = format!(
        "{}/python/motionforce/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn whole_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("paper-holonomic 10 s, dt 1e-4, rk4");
    group.sample_size(20);
    for (label, mode) in [
        ("continuous", ModeKind::Continuous),
        ("sampled 1 kHz", ModeKind::Sampled),
    ] {
        let mut cfg = scenario("paper-holonomic");
        cfg.duration = 10.0;
        cfg.mode = mode;
        cfg.record_every = 100;
        group.bench_function(label, |b| {
            b.iter_batched(
                || sim::build(&cfg).unwrap(),
                |mut s| black_box(s.run_to_end()),
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, whole_runs);
criterion_main!(benches);
