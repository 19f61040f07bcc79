//! The hot path allocates nothing: a counting global allocator around the
//! standalone controller's update and the closed loop's step.
//!
//! The count is per thread: the test harness's other threads (its output
//! capture, other tests) allocate whenever they like, and a global counter
//! would count them too.

use motionforce::config::{Config, ModeKind};
use motionforce::plant::TwoLinkCircle;
use motionforce::sim;
use motionforce::sim::build_run;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Const-initialised and without a destructor, so the allocator may touch
    // it at any time, even while a thread is being torn down.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations_so_far() -> usize {
    ALLOCATIONS.with(Cell::get)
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

fn scenario(name: &str) -> Config {
    let path = format!(
        "{}/python/motionforce/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Allocations made by this thread while `f` runs.
fn allocations_during(f: impl FnOnce()) -> usize {
    let before = allocations_so_far();
    f();
    allocations_so_far() - before
}

#[test]
fn the_counter_sees_this_threads_allocations_and_no_others() {
    assert_eq!(
        allocations_during(|| drop(std::hint::black_box(vec![1u8; 64]))),
        1
    );
    let other = allocations_during(|| {
        std::thread::spawn(|| {
            for _ in 0..100 {
                drop(std::hint::black_box(vec![1u8; 64]));
            }
        })
        .join()
        .unwrap();
    });
    // Spawning a thread allocates a little on this side; the other thread's
    // hundred allocations are not counted here.
    assert!(other < 100, "counted another thread's allocations: {other}");
}

#[test]
fn controller_update_and_loop_step_allocate_nothing() {
    // The counter counts: building a controller allocates.
    assert!(
        allocations_during(|| drop(sim::build_controller(&scenario("paper-holonomic")).unwrap()))
            > 0
    );
    for name in [
        "paper-holonomic",
        "paper-nonholonomic",
        "n-link-wall",
        "rolling-disk",
    ] {
        let cfg = scenario(name);
        let mut ctrl = sim::build_controller(&cfg).unwrap();
        let s = ctrl.sizes();
        let (q, qdot, lam) = (vec![0.3; s.n], vec![0.1; s.n], vec![1.0; s.c]);
        let mut tau = vec![0.0; s.m];
        // A state off the constraint is fine for a controller: it reads what it is given.
        let n = allocations_during(|| {
            for k in 0..1000 {
                ctrl.update(k as f64 * 1e-3, &q, &qdot, &lam, 1e-3, &mut tau)
                    .unwrap();
            }
        });
        assert_eq!(n, 0, "{name}: controller update allocated {n} times");
        assert!(tau.iter().all(|x| x.is_finite()));
        let (mut e, mut c) = (vec![0.0; s.c], [0.0; 5]);
        let n = allocations_during(|| {
            for k in 0..1000 {
                let t = k as f64 * 1e-3;
                ctrl.torque(t, &q, &qdot, &lam, &mut tau).unwrap();
                ctrl.advance(1e-3).unwrap();
                ctrl.rates(t, &q, &qdot, &lam, &mut tau, &mut e, &mut c)
                    .unwrap();
            }
        });
        assert_eq!(n, 0, "{name}: torque, advance, rates allocated {n} times");
    }

    let mut cfg = scenario("paper-holonomic");
    let plant = TwoLinkCircle::paper();
    for mode in [ModeKind::Sampled, ModeKind::Continuous] {
        cfg.mode = mode;
        let (mut run, _) = build_run(
            &cfg,
            plant,
            &[1.0, std::f64::consts::FRAC_PI_2],
            &[0.0, 0.0],
        )
        .unwrap();
        let n = allocations_during(|| {
            for _ in 0..1000 {
                run.step().unwrap();
            }
        });
        assert_eq!(n, 0, "{mode:?} step allocated {n} times");
    }
}

#[test]
fn the_classical_laws_and_a_nominal_model_allocate_nothing_in_a_step() {
    use motionforce::config::{LawKind, ModelKind};
    for law in [
        LawKind::Impedance,
        LawKind::Admittance,
        LawKind::Hybrid,
        LawKind::Parallel,
        LawKind::ComputedTorque,
    ] {
        let mut cfg = scenario("paper-holonomic");
        cfg.controller.law = law;
        cfg.controller.model.kind = ModelKind::Nominal;
        cfg.controller.model.mass_scale = 0.8;
        let mut ctrl = sim::build_controller(&cfg).unwrap();
        let (q, qdot, lam) = ([0.3, 1.5], [0.1, 0.0], [1.0]);
        let mut tau = [0.0; 2];
        let n = allocations_during(|| {
            for k in 0..1000 {
                ctrl.update(k as f64 * 1e-3, &q, &qdot, &lam, 1e-3, &mut tau)
                    .unwrap();
            }
        });
        assert_eq!(n, 0, "{law:?}: controller update allocated {n} times");
        for mode in [ModeKind::Sampled, ModeKind::Continuous] {
            cfg.mode = mode;
            let (mut run, _) = build_run(
                &cfg,
                TwoLinkCircle::paper(),
                &[1.0, std::f64::consts::FRAC_PI_2],
                &[0.0, 0.0],
            )
            .unwrap();
            let n = allocations_during(|| {
                for _ in 0..1000 {
                    run.step().unwrap();
                }
            });
            assert_eq!(n, 0, "{law:?}, {mode:?}: a step allocated {n} times");
        }
    }
}

#[test]
fn rigid_body_evaluations_allocate_nothing() {
    use motionforce::rigid_body::{Model, Options};
    let path = format!("{}/tests/data/seven_joint.urdf", env!("CARGO_MANIFEST_DIR"));
    let mut options = Options::new("tool_tip");
    options.locked = vec![("z_branch_twist".into(), 0.3)];
    let model = Model::from_urdf_file(path, &options).unwrap();
    let mut ws = model.data();
    let n = model.nq();
    let q: Vec<f64> = (0..n).map(|k| 0.3 * k as f64 - 0.5).collect();
    let qd: Vec<f64> = (0..n).map(|k| 0.7 - 0.2 * k as f64).collect();
    let during = allocations_during(|| {
        for _ in 0..10 {
            model.evaluate(&q, &qd, &mut ws).unwrap();
            std::hint::black_box(ws.inertia()[(0, 0)] + ws.tip_jdot_qdot()[2]);
            std::hint::black_box(model.inertia(&q, &mut ws).unwrap()[(0, 0)]);
            std::hint::black_box(model.coriolis(&q, &qd, &mut ws).unwrap()[(0, 1)]);
            std::hint::black_box(model.bias(&q, &qd, &mut ws).unwrap()[0]);
            std::hint::black_box(model.gravity_torque(&q, &mut ws).unwrap()[0]);
            std::hint::black_box(model.tip_position(&q, &mut ws).unwrap()[0]);
            std::hint::black_box(model.tip_jacobian(&q, &mut ws).unwrap()[(0, 0)]);
            std::hint::black_box(model.tip_jdot_qdot(&q, &qd, &mut ws).unwrap()[0]);
        }
    });
    assert_eq!(
        during, 0,
        "the rigid-body evaluations allocated {during} times"
    );
}

#[test]
fn the_c_interface_allocates_nothing_per_update() {
    use motionforce::capi::*;
    let mut cfg = scenario("paper-holonomic");
    // Saturated half of the time, and off the constraint (a drift warning).
    cfg.controller.tau_max = vec![20.0, 20.0];
    let text = std::ffi::CString::new(toml::to_string(&cfg).unwrap()).unwrap();
    let ctrl = unsafe { mf_controller_new(text.as_ptr(), std::ptr::null_mut(), 0) };
    assert!(!ctrl.is_null());
    let (q, qdot, lam) = ([0.3, 0.3], [0.1, 0.1], [1.0]);
    let mut tau = [0.0; 2];
    let mut flags = 0;
    let n = allocations_during(|| {
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            let lam = [lam[0] + (k % 2) as f64 * 100.0];
            let rc = unsafe {
                mf_controller_update(
                    ctrl,
                    t,
                    1e-3,
                    q.as_ptr(),
                    2,
                    qdot.as_ptr(),
                    2,
                    lam.as_ptr(),
                    1,
                    tau.as_mut_ptr(),
                    2,
                )
            };
            assert!(rc >= 0, "status {rc}");
            flags |= rc;
            let rc = unsafe {
                mf_controller_torque(
                    ctrl,
                    t,
                    q.as_ptr(),
                    2,
                    qdot.as_ptr(),
                    2,
                    lam.as_ptr(),
                    1,
                    tau.as_mut_ptr(),
                    2,
                )
            };
            assert!(rc >= 0 && unsafe { mf_controller_advance(ctrl, 1e-3) } == MF_OK);
        }
    });
    assert_eq!(n, 0, "the C update allocated {n} times");
    assert_eq!(flags, MF_DRIFT | MF_SATURATED, "both paths were taken");
    unsafe { mf_controller_free(ctrl) };
}
