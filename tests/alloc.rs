//! The hot path allocates nothing: a counting global allocator around the
//! standalone controller's update and the closed loop's step.

use motionforce::config::{build_run, Config, ModeKind};
use motionforce::plant::TwoLinkCircle;
use motionforce::sim;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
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

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    f();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

// One test function: the counter is global, and tests in one binary run on
// several threads.
#[test]
fn controller_update_and_loop_step_allocate_nothing() {
    // The counter counts: building a controller allocates.
    assert!(
        allocations_during(|| drop(sim::build_controller(&scenario("paper-holonomic")).unwrap()))
            > 0
    );
    for name in ["paper-holonomic", "paper-nonholonomic", "n-link-wall"] {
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
    }

    let mut cfg = scenario("paper-holonomic");
    let plant = TwoLinkCircle::paper();
    for mode in [ModeKind::Sampled, ModeKind::Continuous] {
        cfg.mode = mode;
        let (mut run, _) = build_run::<_, 2, 2, 1, 1, 1>(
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
