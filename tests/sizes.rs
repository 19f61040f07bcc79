//! A plant's sizes are one type parameter, and each law's estimates are as
//! many as the law adapts.

use motionforce::config::{Config, LawKind};
use motionforce::controller::ControlLaw;
use motionforce::dims::{Counts, Dims, Dynamic, Fixed, Sizes, SizesAllocator};
use motionforce::plant::{
    ArmSizes, CartOnRail, Curve, KnifeEdge, NLinkArm, Plant, RollingDisk, Trolley, TwoLinkCircle,
};
use motionforce::recorder::Signal;
use motionforce::sim::{self, build_run};
use nalgebra::{DefaultAllocator, Dyn, U1, U2, U3};

fn scenario(name: &str) -> Config {
    let path = format!(
        "{}/python/motionforce/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The sizes of any plant, through the one parameter and the one bound.
fn counts<Pl: Plant<S>, S: Sizes>(plant: &Pl) -> Counts
where
    DefaultAllocator: SizesAllocator<S>,
{
    plant.dims().counts()
}

#[test]
fn a_plants_sizes_are_one_type_fixed_or_dynamic() {
    // Fixed sizes are types (stack storage); the value carries nothing more.
    let arm: Fixed<2, 2, 1, 1, 1> = TwoLinkCircle::paper().dims();
    assert_eq!(arm, Dims::fixed());
    let c = counts(&TwoLinkCircle::paper());
    assert_eq!((c.n, c.m, c.r, c.c), (2, 2, 1, 1));
    let trolley = Trolley {
        m: 0.5,
        inertia: 0.5,
        wheel_radius: 1.0,
        half_width: 1.0,
    };
    let _: Fixed<3, 2, 2, 1, 3> = trolley.dims();
    let _: Fixed<3, 2, 2, 1, 3> = KnifeEdge {
        m: 1.0,
        inertia: 0.1,
    }
    .dims();
    let cart = CartOnRail {
        m: 2.0,
        inertia: 0.5,
        g: 9.8,
    };
    let _: Dims<U3, U3, U2, U1, U2> = cart.dims();
    let _: Fixed<4, 2, 2, 2, 4> = RollingDisk {
        m: 1.0,
        radius: 0.3,
    }
    .dims();
    // An arm's sizes, fixed or chosen at run time, through the same code.
    let line = Curve::Line {
        normal_angle: 0.0,
        offset: 1.0,
    };
    let q0 = [0.3, 0.4, 0.5];
    let fixed =
        NLinkArm::<nalgebra::U3, nalgebra::U2>::new(&[1.0; 3], &[0.5; 3], 9.81, line, &q0).unwrap();
    let dynamic = NLinkArm::<Dyn, Dyn>::new(&[1.0; 3], &[0.5; 3], 9.81, line, &q0).unwrap();
    let _: ArmSizes<Dyn, Dyn> = dynamic.dims();
    assert_eq!(counts(&fixed), counts(&dynamic));
    assert_eq!(
        counts(&dynamic),
        Counts {
            n: 3,
            m: 3,
            r: 2,
            c: 1
        }
    );
    let d: Dynamic = Dims {
        n: Dyn(4),
        m: Dyn(4),
        r: Dyn(3),
        c: Dyn(1),
        p: Dyn(3),
    };
    assert_eq!(
        d.counts(),
        Counts {
            n: 4,
            m: 4,
            r: 3,
            c: 1
        }
    );
}

#[test]
fn each_law_adapts_as_many_estimates_as_it_states() {
    let plant = TwoLinkCircle::paper();
    for (law, estimates) in [
        (LawKind::Adaptive, 5),
        (LawKind::Robust, 0),
        (LawKind::ComputedTorque, 0),
        (LawKind::Pd, 0),
    ] {
        let mut cfg = scenario("paper-holonomic");
        cfg.controller.law = law;
        cfg.controller.c_hat0 = vec![0.5, 0.25, 0.125, 1.0, 2.0];
        let (mut run, _) =
            build_run(&cfg, plant, &[1.0, std::f64::consts::FRAC_PI_2], &[0.0; 2]).unwrap();
        assert_eq!(
            run.closed_loop.controller.law.estimates(),
            estimates,
            "{law:?}"
        );
        assert_eq!(run.state().ctrl.c_hat.len(), estimates, "{law:?}");
        let (rec, err) = run.run(200, 1);
        assert!(err.is_none(), "{law:?}: {err:?}");
        // The record keeps five columns: the law's estimates, zero past them.
        let c_hat = rec.get(Signal::CHat);
        assert_eq!(c_hat.len(), 5 * rec.t().len(), "{law:?}");
        if estimates == 0 {
            assert!(c_hat.iter().all(|&x| x == 0.0), "{law:?}");
        } else {
            assert_eq!(&c_hat[..5], &[0.5, 0.25, 0.125, 1.0, 2.0]);
            assert_ne!(
                &c_hat[c_hat.len() - 5..],
                &c_hat[..5],
                "the estimates adapt"
            );
        }
    }
}

#[test]
fn a_controller_without_estimates_reads_zero_and_refuses_others() {
    let mut cfg = scenario("paper-holonomic");
    cfg.controller.law = LawKind::Robust;
    let mut ctrl = sim::build_controller(&cfg).unwrap();
    assert_eq!(ctrl.state().1, [0.0; 5]);
    ctrl.set_state(&[0.5], &[0.0; 5]).unwrap();
    let err = ctrl
        .set_state(&[0.5], &[0.0, 0.0, 3.0, 0.0, 0.0])
        .unwrap_err();
    assert!(err.to_string().starts_with("c_hat[2]: 3"), "{err}");
    assert_eq!(
        ctrl.state(),
        (vec![0.5], [0.0; 5]),
        "the failed set changed nothing"
    );

    cfg.controller.law = LawKind::Adaptive;
    let mut ctrl = sim::build_controller(&cfg).unwrap();
    ctrl.set_state(&[0.5], &[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
    assert_eq!(ctrl.state(), (vec![0.5], [1.0, 2.0, 3.0, 4.0, 5.0]));
}
