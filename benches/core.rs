//! `cargo bench`: the core without Python. One right-hand-side evaluation,
//! one integrator step, one controller update and a whole 10 s run for the
//! paper's holonomic and nonholonomic scenarios in both loop modes, and the
//! cost of one step of the n-link arm against n.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use motionforce::config::{Config, CurveKind, LawKind, ModeKind, PlantConfig};
use motionforce::plant::{Curve, NLinkArm, NLinkArmTable};
use motionforce::sim;
use motionforce::sim::build_run;
use std::hint::black_box;

fn scenario(name: &str) -> Config {
    let path = format!(
        "{}/python/motionforce/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The scenario in `mode` at `dt = 1e-4` (1 kHz sampled), whatever its own `dt`
/// (2e-5 for the trolley): the figures are per step, and stay comparable from
/// build to build; the trolley's run at 1e-4 passes RK4's limit for its robust
/// term at 0.124 s (docs/theory.md), which changes its torque, not the cost of a step.
fn with_mode(mut cfg: Config, mode: ModeKind) -> Config {
    cfg.mode = mode;
    cfg.control_period = 1e-3;
    cfg.dt = 1e-4;
    cfg
}

/// A simulation one step in, so that the timed step is not a recorded one
/// (with `record_every` large): what most steps of a decimated run cost.
fn one_step_in(cfg: &Config) -> Box<dyn sim::Simulation> {
    let mut cfg = cfg.clone();
    cfg.record_every = 1 << 40;
    let mut s = sim::build(&cfg).unwrap();
    s.step(1).unwrap();
    s
}

const MODES: [(&str, ModeKind); 2] = [
    ("continuous", ModeKind::Continuous),
    ("sampled 1 kHz", ModeKind::Sampled),
];

fn pieces(c: &mut Criterion) {
    let mut group = c.benchmark_group("pieces");
    for (name, plant_kind) in [
        ("holonomic", "paper-holonomic"),
        ("nonholonomic", "paper-nonholonomic"),
    ] {
        for (label, mode) in MODES {
            let cfg = with_mode(scenario(plant_kind), mode);
            group.bench_function(format!("{name}: one step ({label})"), |b| {
                b.iter_batched_ref(
                    || one_step_in(&cfg),
                    |s| s.step(black_box(1)).unwrap(),
                    BatchSize::LargeInput,
                )
            });
        }
        let mut ctrl = sim::build_controller(&scenario(plant_kind)).unwrap();
        let s = ctrl.sizes();
        let (q, qd, lam) = if s.n == 2 {
            (
                vec![1.0, std::f64::consts::FRAC_PI_2],
                vec![0.0; 2],
                vec![8.0],
            )
        } else {
            (vec![0.0, 4.0, 0.785], vec![0.0; 3], vec![0.0])
        };
        let mut tau = vec![0.0; s.m];
        group.bench_function(format!("{name}: controller update"), |b| {
            b.iter(|| {
                ctrl.update(black_box(0.5), &q, &qd, &lam, 1e-3, &mut tau)
                    .unwrap()
            })
        });
    }
    group.finish();
}

fn whole_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("10 s run, dt 1e-4, rk4");
    group.sample_size(10);
    for (name, plant_kind) in [
        ("holonomic", "paper-holonomic"),
        ("nonholonomic", "paper-nonholonomic"),
    ] {
        for (label, mode) in MODES {
            let mut cfg = with_mode(scenario(plant_kind), mode);
            cfg.duration = 10.0;
            cfg.record_every = 100;
            group.bench_function(format!("{name} {label}"), |b| {
                b.iter_batched(
                    || sim::build(&cfg).unwrap(),
                    |mut s| black_box(s.run_to_end()),
                    BatchSize::SmallInput,
                )
            });
        }
    }
    group.finish();
}

/// The n-link arm on a vertical line through its end point, tracking small
/// sinusoids about its start: sampled at 1 kHz, one RK4 substep of 1e-3 s.
fn nlink_config(n: usize) -> Config {
    let mut cfg = scenario("n-link-wall");
    let q0: Vec<f64> = (0..n).map(|i| if i == 0 { 0.9 } else { -0.5 }).collect();
    let lengths = vec![0.6; n];
    let x_end = end_x(&q0, &lengths);
    cfg.plant = PlantConfig::NLinkArm(NLinkArmTable {
        masses: vec![1.0; n],
        lengths,
        g: 9.8,
        curve: CurveKind::Line,
        normal_angle: 0.0,
        offset: x_end,
        center: vec![0.0, 0.0],
        radius: 1.0,
        q0: q0.clone(),
        qdot0: vec![0.0; n],
    });
    cfg.controller.k = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 20.0 } else { 0.0 }).collect())
        .collect();
    cfg.controller.rho = vec![5.0; n - 1];
    cfg.reference.amplitude = vec![0.1; n - 1];
    cfg.reference.omega = vec![1.0; n - 1];
    cfg.reference.phase = vec![0.0; n - 1];
    cfg.reference.offset = q0[..n - 1].to_vec();
    cfg.mode = ModeKind::Sampled;
    cfg.control_period = 1e-3;
    cfg.dt = 1e-3;
    cfg
}

/// x of the arm's end point.
fn end_x(q0: &[f64], lengths: &[f64]) -> f64 {
    let mut phi = 0.0;
    q0.iter()
        .zip(lengths)
        .map(|(q, l)| {
            phi += q;
            l * phi.cos()
        })
        .sum()
}

/// [`one_step_in`] for the arm of `cfg` on the dynamic-size path, whatever
/// its size (the configuration dispatches arms of up to six links to the
/// fixed-size path).
fn one_step_in_dynamic(cfg: &Config) -> Box<dyn sim::Simulation> {
    let mut cfg = cfg.clone();
    cfg.record_every = 1 << 40;
    let PlantConfig::NLinkArm(NLinkArmTable {
        masses,
        lengths,
        g,
        offset,
        q0,
        qdot0,
        ..
    }) = &cfg.plant
    else {
        unreachable!("an n-link arm")
    };
    let curve = Curve::Line {
        normal_angle: 0.0,
        offset: *offset,
    };
    let arm =
        NLinkArm::<nalgebra::Dyn, nalgebra::Dyn>::new(masses, lengths, *g, curve, q0).unwrap();
    let (q0, qdot0) = (q0.clone(), qdot0.clone());
    let mut s = sim::assemble(&cfg, arm, &q0, &qdot0, sim::Target::Simulation)
        .unwrap()
        .simulation();
    s.step(1).unwrap();
    s
}

/// The cost of a step against the number of links, on the fixed-size path
/// (up to six links) and on the dynamic-size path, side by side.
fn nlink_scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("n-link arm: one sampled RK4 step");
    for n in [2, 3, 4, 5, 6, 8, 12, 16, 24, 32] {
        let cfg = nlink_config(n);
        if n <= 6 {
            group.bench_function(format!("fixed, n = {n}"), |b| {
                b.iter_batched_ref(
                    || one_step_in(&cfg),
                    |s| s.step(black_box(1)).unwrap(),
                    BatchSize::LargeInput,
                )
            });
        }
        group.bench_function(format!("dynamic, n = {n}"), |b| {
            b.iter_batched_ref(
                || one_step_in_dynamic(&cfg),
                |s| s.step(black_box(1)).unwrap(),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// 20 steps of one run of the dynamic-size arm: a run stepped on, its
/// buffers warm, where the per-step figures above start each step from a run
/// of its own. Under computed torque, which holds the long arms on the wall
/// for the 0.02 s at these gains (the adaptive law does not).
fn nlink_warm(c: &mut Criterion) {
    let mut group = c.benchmark_group("n-link arm, dynamic: 20 sampled RK4 steps");
    for n in [2, 8, 16, 32] {
        let mut cfg = nlink_config(n);
        cfg.controller.law = LawKind::ComputedTorque;
        let PlantConfig::NLinkArm(t) = &cfg.plant else {
            unreachable!("an n-link arm")
        };
        let setup = || {
            let curve = Curve::Line {
                normal_angle: 0.0,
                offset: t.offset,
            };
            let arm = NLinkArm::<nalgebra::Dyn, nalgebra::Dyn>::new(
                &t.masses, &t.lengths, t.g, curve, &t.q0,
            )
            .unwrap();
            let (mut run, _) = build_run(&cfg, arm, &t.q0, &t.qdot0).unwrap();
            let mut rec = run.new_record(200, 1 << 40).unwrap();
            run.advance(1, 1 << 40, &mut rec).unwrap();
            (run, rec)
        };
        group.bench_function(format!("in place, n = {n}"), |b| {
            b.iter_batched_ref(
                setup,
                |(run, rec)| run.advance(black_box(20), 1 << 40, rec).unwrap(),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// 20 steps of one run of the arm on the path its configuration takes (the
/// fixed-size one up to six links): a run stepped on, its buffers warm, where
/// the figures of `nlink_scaling` time a step from a run of its own, its
/// buffers out of the cache. Under computed torque, as `nlink_warm`.
fn nlink_warm_fixed(c: &mut Criterion) {
    let mut group = c.benchmark_group("n-link arm, fixed: 20 sampled RK4 steps");
    for n in 2..=6 {
        let mut cfg = nlink_config(n);
        cfg.controller.law = LawKind::ComputedTorque;
        group.bench_function(format!("n = {n}"), |b| {
            b.iter_batched_ref(
                || one_step_in(&cfg),
                |s| s.step(black_box(20)).unwrap(),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    pieces,
    whole_runs,
    nlink_scaling,
    nlink_warm,
    nlink_warm_fixed
);
criterion_main!(benches);
