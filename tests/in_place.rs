//! A plant of dynamic size is stepped in place; its numbers are those of the
//! by-value loop, bit for bit: every recorded signal of the dynamic n-link
//! arm (up to five links; to rounding beyond), in both loop modes, under
//! every law, with two substeps a period.

use motionforce::config::PlantConfig;
use motionforce::config::{Config, CurveKind, DisturbanceKind, LawKind, ModeKind};
use motionforce::plant::{Curve, NLinkArm, NLinkArmTable};
use motionforce::recorder::{Record, Signal};
use motionforce::sim::build_run;

/// The arm of `n` links on the vertical line through its end point (or the
/// circle about its base through it), tracking sinusoids about its start and
/// pressing on the curve, under a sinusoidal disturbance.
fn arm_config(n: usize, curve: CurveKind, law: LawKind, mode: ModeKind) -> Config {
    let mut cfg = Config::default();
    let q0: Vec<f64> = (0..n).map(|i| if i == 0 { 0.9 } else { -0.3 }).collect();
    let (mut phi, mut end) = (0.0, [0.0, 0.0]);
    for q in &q0 {
        phi += q;
        end[0] += 0.6 * f64::cos(phi);
        end[1] += 0.6 * f64::sin(phi);
    }
    cfg.plant = PlantConfig::NLinkArm(NLinkArmTable {
        masses: vec![1.0; n],
        lengths: vec![0.6; n],
        g: 9.8,
        curve,
        normal_angle: 0.0,
        offset: end[0],
        // The circle about the base through the end point.
        center: vec![0.0, 0.0],
        radius: f64::hypot(end[0], end[1]),
        q0: q0.clone(),
        qdot0: vec![0.0; n],
    });
    let c = &mut cfg.controller;
    c.law = law;
    c.k = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 20.0 } else { 0.0 }).collect())
        .collect();
    c.rho = vec![5.0; n - 1];
    c.bounds = vec![1.0, 1.0, 1.0, 10.0, 10.0];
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
    cfg.control_period = 1e-3;
    cfg.dt = 5e-4;
    cfg.duration = 0.2;
    cfg.record_every = 1;
    cfg
}

/// The record and the error of `cfg`'s run on the dynamic arm, in place or by value.
fn run(cfg: &Config, in_place: bool) -> (Record, Option<String>) {
    let PlantConfig::NLinkArm(t) = &cfg.plant else {
        unreachable!("an n-link arm")
    };
    let curve = match t.curve {
        CurveKind::Line => Curve::Line {
            normal_angle: t.normal_angle,
            offset: t.offset,
        },
        CurveKind::Circle => Curve::Circle {
            center: [t.center[0], t.center[1]],
            radius: t.radius,
        },
    };
    let arm = NLinkArm::dynamic(&t.masses, &t.lengths, t.g, curve, &t.q0).unwrap();
    let (run, steps) = build_run(cfg, arm, &t.q0, &t.qdot0).unwrap();
    let mut run = if in_place { run } else { run.by_value() };
    let (rec, err) = run.run(steps, cfg.record_every);
    (rec, err.map(|e| e.to_string()))
}

/// The largest difference between `a` and `b` relative to `b`'s largest
/// magnitude, or to `floor` where that is smaller (0 when they are equal bit
/// for bit, NaN and all).
fn relative_difference(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    if a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()) {
        return 0.0;
    }
    let scale = b.iter().fold(floor, |m, y| m.max(y.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if diff.is_nan() {
        f64::INFINITY
    } else {
        diff / scale
    }
}

/// Up to five links, nalgebra's products are the column-by-column ones the
/// in-place loop takes, and every number is the same bit for bit. Beyond,
/// its matrix products go through a blocked kernel whose sums are taken in
/// another order (and which allocates at every call, which the in-place
/// loop does not): the runs then agree to rounding.
#[test]
fn in_place_steps_are_the_by_value_steps() {
    let cases = [
        (2, CurveKind::Line, 0.0),
        (3, CurveKind::Line, 0.0),
        (3, CurveKind::Circle, 0.0),
        (5, CurveKind::Line, 0.0),
        (8, CurveKind::Line, 1e-10),
        (8, CurveKind::Circle, 1e-10),
    ];
    for (n, curve, tol) in cases {
        for law in [
            LawKind::ComputedTorque,
            LawKind::Robust,
            LawKind::Adaptive,
            LawKind::Pd,
        ] {
            for mode in [ModeKind::Sampled, ModeKind::Continuous] {
                let cfg = arm_config(n, curve, law, mode);
                let (a, ea) = run(&cfg, true);
                let (b, eb) = run(&cfg, false);
                let case = format!("n = {n}, {curve:?}, {law:?}, {mode:?}");
                assert_eq!(ea, eb, "{case}");
                assert!(a.len() > 100, "{case}: {} rows, {ea:?}", a.len());
                assert_eq!(a.len(), b.len(), "{case}");
                assert_eq!(relative_difference(a.t(), b.t(), 0.0), 0.0, "{case}: t");
                for s in Signal::ALL {
                    // The constraint residual is rounding itself: its scale
                    // is the constraint's, 1.
                    let floor = if s == Signal::Residual { 1.0 } else { 0.0 };
                    let d = relative_difference(a.get(s), b.get(s), floor);
                    assert!(d <= tol, "{case}: {s:?} differs by {d:e} (relative)");
                }
            }
        }
    }
}

/// The stiffness monitor is one implementation for both size paths: with a
/// gain the step cannot hold, both find the same crossing, at the start, and
/// fail (if they do) with the same divergence that names it.
#[test]
fn both_paths_find_the_same_stiffness_crossing() {
    for law in [
        LawKind::ComputedTorque,
        LawKind::Robust,
        LawKind::Adaptive,
        LawKind::Pd,
    ] {
        for mode in [ModeKind::Sampled, ModeKind::Continuous] {
            let mut cfg = arm_config(3, CurveKind::Line, law, mode);
            cfg.controller.k = (0..3)
                .map(|i| (0..3).map(|j| if i == j { 2e4 } else { 0.0 }).collect())
                .collect();
            let (a, ea) = run(&cfg, true);
            let (b, eb) = run(&cfg, false);
            let case = format!("{law:?}, {mode:?}");
            let crossing = a.stiffness.unwrap_or_else(|| panic!("{case}: no crossing"));
            assert_eq!(a.stiffness, b.stiffness, "{case}");
            assert_eq!(crossing.t, 0.0, "{case}");
            assert!(
                crossing.feedback_ratio > crossing.limit,
                "{case}: {crossing:?}"
            );
            assert_eq!(ea, eb, "{case}");
            if let Some(e) = ea {
                assert!(
                    e.contains("became too coarse for the loop's feedback at t = 0 s"),
                    "{case}: {e}"
                );
            }
        }
    }
}
