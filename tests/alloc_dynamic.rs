//! A step of a plant of dynamic size allocates nothing: the n-link arm on the
//! dynamic-size path (`NLinkArm<Dyn, Dyn>`, 8 and 32 links) and a URDF robot
//! with its tip on a plane, under computed torque, (7) and (15)-(16), in both
//! loop modes, recording every step or none, counted by a global allocator of
//! this test binary alone.
//!
//! The count is per thread, as in `tests/alloc.rs`: the harness's other
//! threads allocate whenever they like.

use motionforce::config::{Config, CurveKind, DisturbanceKind, LawKind, ModeKind, PlantConfig};
use motionforce::dims::{Sizes, SizesAllocator};
use motionforce::plant::{
    Base, Curve, NLinkArm, NLinkArmTable, Plant, SurfaceTable, Terms, UrdfTable,
};
use motionforce::rigid_body::{Model, Options};
use motionforce::sim;
use nalgebra::{DVector, DefaultAllocator, OVector};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod common;

struct Counting;

thread_local! {
    // Const-initialised and without a destructor, so the allocator may touch
    // it at any time, even while a thread is being torn down.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by this thread while `f` runs.
fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

/// The arm of `n` links on the vertical line through its end point, tracking
/// small sinusoids about its start and pressing on the line, under `law`
/// with small gains; a sinusoidal disturbance on every joint, so that its
/// path is taken too.
fn arm_config(n: usize, law: LawKind, mode: ModeKind) -> Config {
    let mut cfg = Config::default();
    // Curled by 2.4 rad in all, whatever the number of links.
    let bend = -2.4 / n as f64;
    let q0: Vec<f64> = (0..n).map(|i| if i == 0 { 0.9 } else { bend }).collect();
    let mut phi = 0.0;
    let offset = q0
        .iter()
        .map(|q| {
            phi += q;
            0.6 * f64::cos(phi)
        })
        .sum();
    cfg.plant = PlantConfig::NLinkArm(NLinkArmTable {
        masses: vec![1.0; n],
        lengths: vec![0.6; n],
        // Without gravity, so that the laws without a model (which a long
        // arm's weight would pull off the wall at these gains) keep it there
        // for the steps counted; the gravity vector is still computed.
        g: 0.0,
        curve: CurveKind::Line,
        normal_angle: 0.0,
        offset,
        center: vec![0.0, 0.0],
        radius: 1.0,
        q0: q0.clone(),
        qdot0: vec![0.0; n],
    });
    let c = &mut cfg.controller;
    c.law = law;
    c.k = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 2.0 } else { 0.0 }).collect())
        .collect();
    c.rho = vec![5.0; n - 1];
    // Small bounds: a robust term within the zero-order hold's stability limit.
    c.bounds = vec![0.01, 0.01, 0.01, 0.1, 0.1];
    c.c_hat0 = vec![0.0; 5];
    c.gamma = vec![1e-4; 5];
    c.k_lambda = vec![0.1];
    c.k_i = vec![1.0];
    let r = &mut cfg.reference;
    r.amplitude = vec![0.05; n - 1];
    r.omega = vec![1.0; n - 1];
    r.phase = vec![0.0; n - 1];
    r.offset = q0[..n - 1].to_vec();
    r.lambda_d = vec![-5.0];
    let d = &mut cfg.disturbance;
    d.kind = DisturbanceKind::Sinusoid;
    d.amplitude = vec![0.01; n];
    d.omega = vec![3.0; n];
    d.phase = vec![0.0; n];
    cfg.mode = mode;
    // Sampled at 5 kHz, two substeps a period.
    cfg.control_period = 2e-4;
    cfg.dt = 1e-4;
    cfg.duration = 1.0;
    cfg
}

/// The simulation of `cfg` on the dynamic-size path, whatever its size (the
/// configuration sends arms of up to six links to the fixed-size one).
fn dynamic_arm(cfg: &Config) -> Box<dyn sim::Simulation> {
    let PlantConfig::NLinkArm(t) = &cfg.plant else {
        unreachable!("an n-link arm")
    };
    let curve = Curve::Line {
        normal_angle: t.normal_angle,
        offset: t.offset,
    };
    let arm =
        NLinkArm::<nalgebra::Dyn, nalgebra::Dyn>::new(&t.masses, &t.lengths, t.g, curve, &t.q0)
            .unwrap();
    sim::assemble(cfg, arm, &t.q0, &t.qdot0, sim::Target::Simulation)
        .unwrap()
        .simulation()
}

/// Allocations over 100 steps after 5 to warm up, recording every
/// `record_every`-th instant with `signals`.
fn step_allocations(mut cfg: Config, record_every: u64, signals: &[&str]) -> usize {
    cfg.record_every = record_every;
    cfg.signals = signals.iter().map(|s| s.to_string()).collect();
    let mut s = dynamic_arm(&cfg);
    let case = format!(
        "n = {}, {:?}, {:?}",
        cfg.controller.rho.len() + 1,
        cfg.controller.law,
        cfg.mode
    );
    s.step(5).unwrap_or_else(|e| panic!("{case}: {e}"));
    let n = allocations_during(|| s.step(100).unwrap_or_else(|e| panic!("{case}: {e}")));
    let rec = s.result().unwrap();
    assert!(rec.t().len() > 1 && rec.t().iter().all(|t| t.is_finite()));
    n
}

#[test]
fn a_dynamic_size_step_allocates_nothing() {
    // The counter counts: building a simulation allocates.
    let cfg = arm_config(8, LawKind::ComputedTorque, ModeKind::Sampled);
    assert!(allocations_during(|| drop(dynamic_arm(&cfg))) > 0);
    let all: Vec<&str> = motionforce::recorder::SIGNAL_NAMES.to_vec();
    let mut failures = Vec::new();
    for n in [8, 32] {
        for law in [LawKind::ComputedTorque, LawKind::Robust, LawKind::Adaptive] {
            for mode in [ModeKind::Sampled, ModeKind::Continuous] {
                for (every, signals) in [(1 << 40, &["q"][..]), (1, &all[..])] {
                    let cfg = arm_config(n, law, mode);
                    let count = step_allocations(cfg, every, signals);
                    if count != 0 {
                        failures.push(format!(
                            "n = {n}, {law:?}, {mode:?}, recording every {every}: {count}"
                        ));
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "allocations in 100 steps:\n{}",
        failures.join("\n")
    );
}

/// The test robot of seven joints holding its tool tip on the plane through
/// its start, tracking sinusoids about it.
fn urdf_config(law: LawKind, mode: ModeKind) -> Config {
    let path = format!("{}/tests/data/seven_joint.urdf", env!("CARGO_MANIFEST_DIR"));
    let q0 = vec![0.1, -0.6, 0.3, -1.2, 0.2, 0.9, 0.4];
    let model = Model::from_urdf_file(&path, &Options::new("tool_tip")).unwrap();
    let mut ws = model.data();
    let z0 = model.tip_position(&q0, &mut ws).unwrap()[2];
    let mut cfg = arm_config(8, law, mode);
    let table = UrdfTable {
        path,
        tip: "tool_tip".into(),
        surface: SurfaceTable::Plane {
            normal: vec![0.0, 0.0, 1.0],
            offset: z0,
        },
        q0: q0.clone().into(),
        qdot0: vec![0.0; 7].into(),
        ..UrdfTable::default()
    };
    let tracked: Vec<f64> = table
        .plant()
        .unwrap()
        .independent()
        .iter()
        .map(|&k| q0[k])
        .collect();
    cfg.plant = PlantConfig::UrdfRobot(table);
    // The light wrist (some 1e-3 kg m^2) takes short steps.
    cfg.control_period = 2e-5;
    cfg.dt = 1e-5;
    let c = &mut cfg.controller;
    c.k = (0..7)
        .map(|i| (0..7).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    c.rho = vec![2.0; 6];
    let r = &mut cfg.reference;
    r.amplitude = vec![0.02; 6];
    r.omega = vec![1.0; 6];
    r.phase = vec![0.0; 6];
    r.offset = tracked;
    r.lambda_d = vec![5.0];
    let d = &mut cfg.disturbance;
    d.amplitude = vec![0.01; 7];
    d.omega = vec![3.0; 7];
    d.phase = vec![0.0; 7];
    cfg
}

#[test]
fn a_urdf_robots_step_allocates_nothing() {
    let all: Vec<&str> = motionforce::recorder::SIGNAL_NAMES.to_vec();
    let mut failures = Vec::new();
    let laws = [
        LawKind::ComputedTorque,
        LawKind::Robust,
        LawKind::Adaptive,
        LawKind::Impedance,
        LawKind::Hybrid,
        LawKind::Parallel,
    ];
    // the classical laws also with a nominal model: lighter, its plane 1 mm
    // off the plant's (its J at its own completion, not the plant's)
    let nominal = [false, true];
    for (law, nominal) in laws.iter().flat_map(|l| nominal.map(|n| (*l, n))) {
        if nominal && matches!(law, LawKind::Robust | LawKind::Adaptive) {
            continue;
        }
        for mode in [ModeKind::Sampled, ModeKind::Continuous] {
            for (every, signals) in [(1 << 40, &["q"][..]), (1, &all[..])] {
                let mut cfg = urdf_config(law, mode);
                if nominal {
                    let m = &mut cfg.controller.model;
                    m.kind = motionforce::config::ModelKind::Nominal;
                    m.mass_scale = 0.9;
                    let PlantConfig::UrdfRobot(t) = &cfg.plant else {
                        unreachable!("a URDF plant")
                    };
                    let SurfaceTable::Plane { offset, .. } = &t.surface else {
                        unreachable!("a plane")
                    };
                    let surface = serde_json::json!({ "offset": offset + 1e-3 });
                    m.plant.0.insert("surface".into(), surface);
                }
                cfg.record_every = every;
                cfg.signals = signals.iter().map(|s| s.to_string()).collect();
                let mut s = sim::build(&cfg).unwrap_or_else(|e| panic!("{law:?}, {mode:?}: {e}"));
                s.step(5)
                    .unwrap_or_else(|e| panic!("{law:?}, {mode:?}: {e}"));
                let count = allocations_during(|| {
                    s.step(100)
                        .unwrap_or_else(|e| panic!("{law:?}, {mode:?}: {e}"))
                });
                if count != 0 {
                    failures.push(format!(
                        "{law:?}, {mode:?}, recording every {every}: {count}"
                    ));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "allocations in 100 steps:\n{}",
        failures.join("\n")
    );
}

/// One plant evaluated from two threads at once, each with its own data
/// ([`Plant::Data`]) and terms: the plant is shared and immutable, and
/// neither thread allocates (a plant that kept its scratch behind a lock
/// would make the thread that finds it taken allocate its own). The counts
/// of the two threads.
fn shared_plant_allocations<Pl, S: Sizes>(
    plant: &Pl,
    pos: &OVector<f64, S::P>,
    nu: &OVector<f64, S::R>,
) -> Vec<usize>
where
    Pl: Plant<S>,
    Pl::Data: Send,
    DefaultAllocator: SizesAllocator<S>,
{
    let barrier = std::sync::Barrier::new(2);
    std::thread::scope(|s| {
        let threads: Vec<_> = (0..2)
            .map(|k| {
                let barrier = &barrier;
                s.spawn(move || {
                    let mut data = plant.data();
                    let mut out = Terms::zeros(&plant.dims());
                    let nu = nu.map(|x| x * (1.0 + k as f64));
                    let positions: Vec<OVector<f64, S::P>> =
                        (0..200).map(|i| pos.map(|x| x + 1e-4 * i as f64)).collect();
                    plant
                        .evaluate_into(Base::Fresh, pos, &nu, &mut data, &mut out)
                        .unwrap();
                    // both threads evaluate at once from here
                    barrier.wait();
                    allocations_during(|| {
                        for p in &positions {
                            plant
                                .evaluate_into(Base::Fresh, p, &nu, &mut data, &mut out)
                                .unwrap();
                            plant.residual(&out, &mut data).unwrap();
                        }
                    })
                })
            })
            .collect();
        threads.into_iter().map(|t| t.join().unwrap()).collect()
    })
}

#[test]
fn one_plant_evaluated_from_two_threads_allocates_nothing() {
    let cfg = urdf_config(LawKind::Robust, ModeKind::Sampled);
    let PlantConfig::UrdfRobot(table) = &cfg.plant else {
        unreachable!("a URDF robot")
    };
    let robot = table.plant().unwrap();
    let q0 = [0.1, -0.6, 0.3, -1.2, 0.2, 0.9, 0.4];
    let q1 = DVector::from_iterator(6, robot.independent().iter().map(|&k| q0[k]));
    let counts = shared_plant_allocations(&robot, &q1, &DVector::from_element(6, 0.1));
    assert_eq!(counts, [0, 0], "the URDF robot");
    let arm_cfg = arm_config(8, LawKind::Robust, ModeKind::Sampled);
    let PlantConfig::NLinkArm(t) = &arm_cfg.plant else {
        unreachable!("an n-link arm")
    };
    let curve = Curve::Line {
        normal_angle: t.normal_angle,
        offset: t.offset,
    };
    let arm =
        NLinkArm::<nalgebra::Dyn, nalgebra::Dyn>::new(&t.masses, &t.lengths, t.g, curve, &t.q0)
            .unwrap();
    let q1 = DVector::from_column_slice(&t.q0[..7]);
    let counts = shared_plant_allocations(&arm, &q1, &DVector::from_element(7, 0.1));
    assert_eq!(counts, [0, 0], "the n-link arm");
}

/// A mixed plant's step (TIAGo's `tiago-wipe`: a rolling base, its hand on
/// a table) allocates nothing from the first step on, in both loop modes:
/// the actuation's `[B, J_n^T]` buffers are sized with the run.
#[test]
fn a_mixed_plants_step_allocates_nothing_from_the_first() {
    const NAME: &str = "a_mixed_plants_step_allocates_nothing_from_the_first";
    if common::rerun_with_robots(NAME) {
        return;
    }
    let path = format!(
        "{}/python/motionforce/scenarios/tiago-wipe.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut failures = Vec::new();
    for mode in [ModeKind::Sampled, ModeKind::Continuous] {
        let mut cfg = Config::from_toml(&text).unwrap();
        cfg.mode = mode;
        // sampled at its own step: the scenario's gains want it
        cfg.control_period = cfg.dt;
        cfg.record_every = 1 << 40;
        cfg.signals = vec!["q".into()];
        let mut s = sim::build(&cfg).unwrap_or_else(|e| panic!("{mode:?}: {e}"));
        let count = allocations_during(|| s.step(20).unwrap_or_else(|e| panic!("{mode:?}: {e}")));
        if count != 0 {
            failures.push(format!("{mode:?}: {count}"));
        }
    }
    assert!(
        failures.is_empty(),
        "allocations in the first 20 steps:\n{}",
        failures.join("\n")
    );
}
