//! Every plant against an independent computation of its dynamics, at random
//! states: the completion, `J W = 0`, `D` from the kinetic energy, `C q'` and
//! `G` from Lagrange's equations by finite differences, Property 4, and the
//! reduced solve against the full constrained (KKT) equations of (1).

use motionforce::dims::{Fixed, Sizes, SizesAllocator};
use motionforce::plant::{
    constrained_motion, ArmAllocator, ArmSizes, Base, Curve, KnifeEdge, MotionWorkspace, NLinkArm,
    Plant, RollingDisk, Terms, Trolley, TwoLink, TwoLinkCircle,
};
use nalgebra::{
    Const, DMatrix, DVector, DefaultAllocator, Dim, Dyn, Matrix, OVector, RawStorage, SMatrix,
    SVector, Vector1, U1,
};
use proptest::prelude::*;

/// Any matrix as a `DMatrix`, so that fixed and dynamic sizes compare alike.
fn dm<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// Point-mass positions of an n-link arm, written out from the geometry.
fn positions(lengths: &[f64], q: &[f64]) -> Vec<[f64; 2]> {
    let (mut phi, mut x, mut y) = (0.0, 0.0, 0.0);
    (0..q.len())
        .map(|i| {
            phi += q[i];
            x += lengths[i] * phi.cos();
            y += lengths[i] * phi.sin();
            [x, y]
        })
        .collect()
}

/// `D` from the kinetic energy `T = sum m_i |p_i'|^2 / 2`, with `p_i'` by
/// central differences of the positions.
fn energy_inertia(masses: &[f64], lengths: &[f64], q: &DVector<f64>) -> DMatrix<f64> {
    let n = q.len();
    let eps = 1e-6;
    let ke = |v: &DVector<f64>| -> f64 {
        let p = positions(lengths, (q + v * eps).as_slice());
        let m = positions(lengths, (q - v * eps).as_slice());
        (0..n)
            .map(|i| {
                0.5 * masses[i] * ((p[i][0] - m[i][0]).powi(2) + (p[i][1] - m[i][1]).powi(2))
                    / (4.0 * eps * eps)
            })
            .sum()
    };
    let e = |k: usize| DVector::<f64>::from_fn(n, |i, _| f64::from(u8::from(i == k)));
    DMatrix::from_fn(n, n, |k, l| {
        if k == l {
            2.0 * ke(&e(k))
        } else {
            ke(&(e(k) + e(l))) - ke(&e(k)) - ke(&e(l))
        }
    })
}

/// `D` from the kinetic energy, `C q'` and `G` from Lagrange's equations by
/// finite differences, and Property 4 (unreduced) for the free arm at `(q, q')`.
fn check_lagrange<N: Dim, R: Dim>(arm: &NLinkArm<N, R>, q: &OVector<f64, N>, qd: &OVector<f64, N>)
where
    DefaultAllocator: SizesAllocator<ArmSizes<N, R>> + ArmAllocator<N, R>,
{
    let n = q.len();
    let dynamics = |qq: &DVector<f64>| {
        let qq =
            OVector::<f64, N>::from_column_slice_generic(q.shape_generic().0, U1, qq.as_slice());
        let (d, c, g) = arm.dynamics(&qq, qd);
        (dm(&d), dm(&c), dm(&g))
    };
    let (q, qd) = (dm(q).column(0).into_owned(), dm(qd).column(0).into_owned());
    let (d, c, g) = dynamics(&q);
    let de = energy_inertia(arm.masses.as_slice(), arm.lengths.as_slice(), &q);
    assert!((&d - &de).amax() < 1e-5 * d.amax(), "D {d} vs energy {de}");
    assert!(motionforce::linalg::sym_eigenvalues(&d)[0] > 0.0);
    // Lagrange: C q' = D' q' - grad_q (q'^T D q') / 2, and G = grad_q V.
    let eps = 1e-6;
    let ddot = (dynamics(&(&q + &qd * eps)).0 - dynamics(&(&q - &qd * eps)).0) / (2.0 * eps);
    let mut grad = DVector::<f64>::zeros(n);
    let mut gpot = DVector::<f64>::zeros(n);
    let pot = |qq: &DVector<f64>| -> f64 {
        positions(arm.lengths.as_slice(), qq.as_slice())
            .iter()
            .zip(arm.masses.iter())
            .map(|(p, m)| m * arm.g * p[1])
            .sum()
    };
    for k in 0..n {
        let mut dq = DVector::<f64>::zeros(n);
        dq[k] = eps;
        let kin = |qq: &DVector<f64>| qd.dot(&(dynamics(qq).0 * &qd));
        grad[k] = (kin(&(&q + &dq)) - kin(&(&q - &dq))) / (2.0 * eps);
        gpot[k] = (pot(&(&q + &dq)) - pot(&(&q - &dq))) / (2.0 * eps);
    }
    let cq = &ddot * &qd - grad * 0.5;
    assert!(
        (&c * &qd - &cq).amax() < 1e-5 * (1.0 + cq.amax()),
        "C q' {} vs {}",
        &c * &qd,
        cq
    );
    assert!((g.column(0) - &gpot).amax() < 1e-5 * (1.0 + g.amax()));
    // Property 4 (unreduced): D' - 2C is skew.
    let skew = ddot - c * 2.0;
    assert!((&skew + skew.transpose()).amax() < 1e-6 * (1.0 + skew.amax()));
}

/// The reduced solve against the full constrained equations
/// `[D, -J^T; J, 0] [q''; lambda] = [tau - C q' - G; -J' q']`, solved densely.
fn check_kkt<S: Sizes>(terms: &Terms<S>, jdot_qdot: OVector<f64, S::C>, tau: &OVector<f64, S::M>)
where
    DefaultAllocator: SizesAllocator<S>,
{
    let f = &terms.b * tau;
    let feed = OVector::<f64, S::C>::repeat_generic(jdot_qdot.shape_generic().0, U1, 1.0);
    let (nu_dot, lam) = constrained_motion(terms, &f, &feed).unwrap();
    let qdd = dm(&(&terms.w * nu_dot + &terms.w_dot * &terms.nu));
    let (n, c) = (terms.q.len(), jdot_qdot.len());
    let mut a = DMatrix::<f64>::zeros(n + c, n + c);
    let mut rhs = DVector::<f64>::zeros(n + c);
    a.view_mut((0, 0), (n, n)).copy_from(&dm(&terms.d));
    a.view_mut((0, n), (n, c))
        .copy_from(&(-dm(&terms.j).transpose()));
    a.view_mut((n, 0), (c, n)).copy_from(&dm(&terms.j));
    rhs.rows_mut(0, n)
        .copy_from(&dm(&(f - &terms.c * &terms.qdot - &terms.g)));
    rhs.rows_mut(n, c).copy_from(&(-dm(&jdot_qdot)));
    let x = a.lu().solve(&rhs).unwrap();
    let lam = dm(&lam);
    let scale = 1.0 + qdd.amax() + lam.amax();
    assert!(
        (&qdd - x.rows(0, n)).amax() < 1e-9 * scale,
        "q'' {qdd} vs KKT {}",
        x.rows(0, n)
    );
    assert!((lam - x.rows(n, c)).amax() < 1e-9 * scale);
    assert!((&terms.j * &terms.w).amax() < 1e-12 * (1.0 + terms.j.amax() * terms.w.amax()));
}

/// `count` numbers in [-1, 1) drawn from `seed`: as many as an arm of any
/// size needs, from the few a property test draws.
fn expand(seed: &[f64], count: usize) -> Vec<f64> {
    let mut state = seed.iter().fold(0x9E37_79B9_7F4A_7C15u64, |h, x| {
        (h ^ x.to_bits()).wrapping_mul(0x100_0000_01B3)
    });
    (0..count)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect()
}

/// The derivative at `t = 0` of a matrix-valued `f(t)` by Richardson's
/// extrapolation of central differences (Ridders' tableau): steps `h0 / 2^k`
/// down to 1e-11 of `h0`, each column cancelling the next power of `h^2`.
/// Returns the entry whose error estimate is smallest relative to it, and
/// that estimate: the entry's change from its two neighbours (truncation)
/// plus twice the rounding noise of `f` (measured) over `h`. The step so suits the scale on
/// which `f` varies, found from `f` itself, and a state close to a
/// singularity (where that scale is small and `f` ill-conditioned) gets a
/// small step and an honest, larger error. A step at which `f` fails on
/// either side (past a singularity) restarts the tableau at smaller steps.
fn richardson(f: impl Fn(f64) -> Option<DMatrix<f64>>, h0: f64) -> Option<(DMatrix<f64>, f64)> {
    let f0 = f(0.0)?;
    // The noise: fourth differences over steps of 1e-8 h0 (and up), so small
    // that only rounding shows in them yet large enough (thousands of ulps
    // of q1 for h0 = 1e-3) that the rounding errors of neighbours are apart.
    let mut noise = f64::EPSILON * (1.0 + f0.amax());
    for k in 1..=4 {
        let e = f64::from(k) * 1e-8 * h0;
        let at = |i: f64| f(i * e);
        if let (Some(m2), Some(m1), Some(p1), Some(p2)) = (at(-2.0), at(-1.0), at(1.0), at(2.0)) {
            noise = noise.max((m2 + p2 - (m1 + p1) * 4.0 + &f0 * 6.0).amax() / 4.0);
        }
    }
    let mut best: Option<(DMatrix<f64>, f64)> = None;
    let mut previous: Vec<DMatrix<f64>> = Vec::new();
    let mut h = h0;
    for _ in 0..37 {
        let (Some(plus), Some(minus)) = (f(h), f(-h)) else {
            previous.clear();
            h /= 2.0;
            continue;
        };
        let rounding = 2.0 * noise / h;
        let mut row = vec![(plus - minus) / (2.0 * h)];
        let mut factor = 4.0;
        for (j, above) in previous.iter().enumerate() {
            let next = (&row[j] * factor - above) / (factor - 1.0);
            let err = (&next - &row[j]).amax().max((&next - above).amax()) + rounding;
            let relative = err / (1.0 + next.amax());
            if best
                .as_ref()
                .is_none_or(|b| relative <= b.1 / (1.0 + b.0.amax()))
            {
                best = Some((next.clone(), err));
            }
            row.push(next);
            factor *= 4.0;
        }
        previous = row;
        h /= 2.0;
    }
    best
}

/// An arm's parameters and state, and a torque.
struct ArmState {
    masses: Vec<f64>,
    lengths: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
}

/// Checks the arm of `n` links at the state `seed` gives, on a line and on a
/// circle through its end point, building it with `arm` (a fixed or a
/// dynamic size); returns how many of the two were well posed enough to check.
fn nlink_case<N: Dim, R: Dim>(
    n: usize,
    seed: &[f64],
    arm: impl Fn(&[f64], &[f64], Curve, &[f64]) -> NLinkArm<N, R>,
) -> usize
where
    DefaultAllocator: SizesAllocator<ArmSizes<N, R>> + ArmAllocator<N, R>,
    NLinkArm<N, R>: Plant<ArmSizes<N, R>>,
{
    let seed = expand(seed, 5 * n + 3);
    let state = ArmState {
        q: (0..n).map(|i| seed[i] * 2.0).collect(),
        qd: (0..n).map(|i| seed[n + i] * 3.0).collect(),
        masses: (0..n).map(|i| 0.5 + seed[2 * n + i].abs()).collect(),
        lengths: (0..n).map(|i| 0.4 + seed[3 * n + i].abs()).collect(),
        tau: (0..n).map(|i| 5.0 * seed[4 * n + i]).collect(),
    };
    let p = positions(&state.lengths, &state.q)[n - 1];
    let line0 = arm(
        &state.masses,
        &state.lengths,
        Curve::Line {
            normal_angle: 0.0,
            offset: 0.0,
        },
        &state.q,
    );
    let vec_n = |v: &[f64]| OVector::<f64, N>::from_column_slice_generic(line0.dims().n, U1, v);
    check_lagrange(&line0, &vec_n(&state.q), &vec_n(&state.qd));
    // Curves through the end point, so q lies on them.
    let angle = seed[5 * n] * 3.0;
    let center = [p[0] + seed[5 * n + 1], p[1] + seed[5 * n + 2]];
    let radius = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
    [
        Curve::Line {
            normal_angle: angle,
            offset: angle.cos() * p[0] + angle.sin() * p[1],
        },
        Curve::Circle { center, radius },
    ]
    .into_iter()
    .filter(|&curve| nlink_state(&state, curve, &arm))
    .count()
}

/// Checks the arm built by `arm` on `curve` (through the end point at
/// `state.q`) at `state`: the completion, `h = 0`, the residual, the reduced
/// solve against the KKT equations and `L'` against the rate of `L` along
/// the motion. Returns whether the state was well posed enough to check.
fn nlink_state<N: Dim, R: Dim>(
    state: &ArmState,
    curve: Curve,
    arm: &impl Fn(&[f64], &[f64], Curve, &[f64]) -> NLinkArm<N, R>,
) -> bool
where
    DefaultAllocator: SizesAllocator<ArmSizes<N, R>> + ArmAllocator<N, R>,
    NLinkArm<N, R>: Plant<ArmSizes<N, R>>,
{
    let ArmState {
        masses,
        lengths,
        q,
        qd,
        tau,
    } = state;
    let n = q.len();
    let arm = arm(masses, lengths, curve, q);
    let dims = arm.dims();
    let vec_n = |v: &[f64]| OVector::<f64, N>::from_column_slice_generic(dims.n, U1, v);
    let vec_r = |v: &[f64]| OVector::<f64, R>::from_column_slice_generic(dims.r, U1, &v[..n - 1]);
    let (q1, nu) = (vec_r(q), vec_r(qd));
    let Ok(terms) = arm.evaluate(&q1, &nu) else {
        return false;
    };
    // C x without the matrix is the matrix times x, to the rounding of C's
    // entries, sums of terms of the size of |D| |q'| that cancel near a
    // stretched arm.
    let x = vec_n(tau);
    let mut product = vec_n(q);
    arm.coriolis_product_into(&terms, &x, &mut arm.data(), &mut product)
        .unwrap();
    let scale = terms.d.amax() * terms.qdot.amax() * x.amax();
    let expected = &terms.c * &x;
    assert!(
        (&product - &expected).amax() <= 1e-13 * scale,
        "{product} against {expected}"
    );
    // Near a tangent last link (dh/dq_n -> 0) L and L' blow up and the KKT
    // solve loses its digits: test well-posed states.
    if terms.j[(0, n - 1)].abs() < 0.1 * terms.j.norm() {
        return false;
    }
    let radius = match curve {
        Curve::Circle { radius, .. } => radius,
        Curve::Line { .. } => 0.0,
    };
    let qv = vec_n(q);
    assert!(
        (&terms.q - &qv).amax() < 1e-9,
        "completion {} vs {qv}",
        terms.q
    );
    assert!(arm.h(&terms.q).abs() < 1e-12 * (1.0 + radius * radius));
    let qd_max = qd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        arm.residual(&terms, &mut arm.data()).unwrap()
            < 1e-11 * (1.0 + radius * radius) * (1.0 + qd_max)
    );
    let (_, jdot) = arm.constraint_jacobian(&terms.q, &terms.qdot);
    check_kkt(&terms, jdot * &terms.qdot, &vec_n(tau));
    let feed = OVector::<f64, _>::from_element_generic(dims.c, U1, 1.3);
    motion_alone_is_the_full_solves(&arm, &terms, &vec_n(tau), &feed);
    // L' is the time derivative of L along the motion q1 + t nu. L varies on
    // the scale of the distance to the nearest singularity (a fold of the
    // constraint where dh/dq_n = 0, or a point where all of J vanishes: an
    // outstretched or folded arm on a curve tangent to its reach), which can
    // be far below any fixed difference step: the extrapolation finds its step.
    let w_at = |t: f64| arm.evaluate(&(&q1 + &nu * t), &nu).ok().map(|x| dm(&x.w));
    let (fd, err) = richardson(w_at, 1e-3).expect("L is defined about a well-posed state");
    let scale = 1.0 + terms.w_dot.amax().max(fd.amax());
    // Within about 1e-6 s of a fold no difference in f64 resolves L' to
    // 1e-3: such a state is not counted as checked (L' itself cannot make a
    // state look so, as it only widens the scale).
    if err.is_nan() || err >= 1e-3 * scale {
        return false;
    }
    assert!(
        (&fd - dm(&terms.w_dot)).amax() < 1e-6 * scale + 4.0 * err,
        "{curve:?} n = {n}: rate of L {fd} vs L' {}",
        terms.w_dot
    );
    true
}

/// The motion alone (`lambda = None`, a later stage of a held step) is the
/// motion of the solve that also gives the force, bit for bit, under the
/// force `f` with the feed 1 (a held torque) and `feed`; the plant's own
/// closed form or the general solve (elimination, or Cholesky past six
/// coordinates), whichever it takes.
fn motion_alone_is_the_full_solves<S: Sizes, Pl: Plant<S>>(
    plant: &Pl,
    terms: &Terms<S>,
    f: &OVector<f64, S::N>,
    feed: &OVector<f64, S::C>,
) where
    DefaultAllocator: SizesAllocator<S>,
{
    let (n, r) = terms.w.shape_generic();
    let ones = feed.map(|_| 1.0);
    for feed in [&ones, feed] {
        let mut ws = MotionWorkspace::new(n, r);
        let mut full = OVector::<f64, S::R>::zeros_generic(r, U1);
        let mut lambda = feed.clone();
        let solved =
            plant.constrained_motion_into(terms, f, feed, &mut ws, &mut full, Some(&mut lambda));
        let mut alone = full.map(|_| f64::NAN);
        let again = plant.constrained_motion_into(terms, f, feed, &mut ws, &mut alone, None);
        assert_eq!(solved, again);
        assert!(
            !solved || alone == full,
            "motion alone {alone} against {full}"
        );
    }
}

/// An arm of `N` links of a size fixed at compile time.
fn fixed<const N: usize, const R: usize>(
) -> impl Fn(&[f64], &[f64], Curve, &[f64]) -> NLinkArm<Const<N>, Const<R>> {
    |m, l, curve, q0| NLinkArm::new(m, l, 9.81, curve, q0).unwrap()
}

/// An arm of a size chosen at run time.
fn dynamic(m: &[f64], l: &[f64], curve: Curve, q0: &[f64]) -> NLinkArm<Dyn, Dyn> {
    NLinkArm::new(m, l, 9.81, curve, q0).unwrap()
}

/// Every arm size the checks run on: the fixed sizes, the same sizes through
/// the dynamic path, and dynamic arms of 8, 12 and 32 links.
fn all_sizes(seed: &[f64]) -> usize {
    let mut checked = nlink_case(2, seed, fixed::<2, 1>())
        + nlink_case(3, seed, fixed::<3, 2>())
        + nlink_case(4, seed, fixed::<4, 3>())
        + nlink_case(5, seed, fixed::<5, 4>())
        + nlink_case(6, seed, fixed::<6, 5>());
    for n in [2, 3, 6, 8, 12, 32] {
        checked += nlink_case(n, seed, dynamic);
    }
    checked
}

fn unit() -> impl Strategy<Value = f64> {
    -1.0f64..1.0
}

proptest! {
    // A fixed seed: the same cases every run, so that a failure reproduces and
    // a passing suite stays passing.
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(1),
        ..ProptestConfig::with_cases(64)
    })]

    #[test]
    fn nlink_arms_match_an_independent_model(seed in proptest::collection::vec(unit(), 8)) {
        all_sizes(&seed);
    }

    #[test]
    fn the_circle_arms_closed_form_is_the_general_solve(seed in proptest::collection::vec(unit(), 5)) {
        // TwoLinkCircle overrides Plant::constrained_motion_into with its closed form.
        let arm = TwoLinkCircle::new(
            TwoLink { m1: 1.0 + seed[4].abs(), m2: 2.0, l1: 1.0, l2: 0.7, g: 9.8 },
            1.3,
            seed[4].signum(),
        )
        .unwrap();
        let terms = arm
            .evaluate(&SVector::<f64, 1>::new(seed[0] * 4.0), &SVector::<f64, 1>::new(seed[1] * 3.0))
            .unwrap();
        let f = SVector::<f64, 2>::new(seed[2] * 20.0, seed[3] * 20.0);
        let feed = SVector::<f64, 1>::new(1.0 + 0.9 * seed[4]);
        let (mut a, mut la) = (SVector::<f64, 1>::zeros(), SVector::<f64, 1>::zeros());
        let mut ws = MotionWorkspace::new(nalgebra::Const::<2>, nalgebra::Const::<1>);
        prop_assert!(arm.constrained_motion_into(&terms, &f, &feed, &mut ws, &mut a, Some(&mut la)));
        let (b, lb) = constrained_motion(&terms, &f, &feed).unwrap();
        let scale = 1.0 + b.amax() + lb.amax();
        prop_assert!((a - b).amax() < 1e-13 * scale && (la - lb).amax() < 1e-13 * scale,
            "closed form ({a}, {la}) against ({b}, {lb})");
        // and both against the full equations (J' q' = 0: q2 stays at q2*)
        check_kkt(&terms, SVector::zeros(), &f);
        motion_alone_is_the_full_solves(&arm, &terms, &f, &feed);
    }

    #[test]
    fn the_circle_arms_terms_are_the_arms_dynamics_at_q2_star(seed in proptest::collection::vec(unit(), 4)) {
        // The circle arm folds q2* into its constants (G by the angle-sum formula);
        // the free arm's D, C and G at q = (q1, q2*), q' = (q1', 0) are computed
        // from scratch.
        let arm = TwoLink { m1: 1.0 + seed[3].abs(), m2: 2.0, l1: 1.0, l2: 0.7, g: 9.8 };
        let circle = TwoLinkCircle::new(arm, 1.3, seed[3].signum()).unwrap();
        let (q1, nu) = (seed[0] * 8.0, seed[1] * 3.0);
        let terms = circle
            .evaluate(&SVector::<f64, 1>::new(q1), &SVector::<f64, 1>::new(nu))
            .unwrap();
        let q = SVector::<f64, 2>::new(q1, circle.q2_star());
        let qd = SVector::<f64, 2>::new(nu, 0.0);
        let (d, c, g) = circle.arm().dynamics(&q, &qd);
        prop_assert_eq!(terms.q, q);
        prop_assert_eq!(terms.qdot, qd);
        // Each to a few ulps of the largest term it is a sum of.
        prop_assert!((terms.d - d).amax() <= 1e-15 * d.amax(), "D {} against {}", terms.d, d);
        prop_assert!((terms.c - c).amax() <= 1e-15 * (1.0 + c.amax()), "C {} against {}", terms.c, c);
        let scale = (arm.m1 + arm.m2) * arm.l1 * arm.g + arm.m2 * arm.l2 * arm.g;
        prop_assert!((terms.g - g).amax() <= 4e-16 * scale, "G {} against {}", terms.g, g);
    }

    #[test]
    fn vehicles_match_the_full_equations(seed in proptest::collection::vec(unit(), 8)) {
        let q = SVector::<f64, 3>::new(seed[0], seed[1], seed[2] * 1.4);
        let nu = SVector::<f64, 2>::new(seed[3] * 2.0, seed[4] * 2.0);
        let tau = SVector::<f64, 2>::new(seed[5], seed[6]);
        let trolley = Trolley { m: 0.5, inertia: 0.5, wheel_radius: 1.0, half_width: 1.0 };
        let knife = KnifeEdge { m: 1.3, inertia: 0.2 };
        for (terms, is_trolley) in [(trolley.evaluate(&q, &nu).unwrap(), true), (knife.evaluate(&q, &nu).unwrap(), false)] {
            // J' q' for J = [cos t, sin t, 0] (trolley) or [sin t, -cos t, 0]: d/dt along theta
            let th = q[2];
            let jdot = if is_trolley {
                SMatrix::<f64, 1, 3>::new(-th.sin(), th.cos(), 0.0) * nu[1]
            } else {
                SMatrix::<f64, 1, 3>::new(th.cos(), th.sin(), 0.0) * nu[1]
            };
            check_kkt(&terms, jdot * terms.qdot, &tau);
            let f = SVector::<f64, 3>::new(seed[5], seed[6], seed[7]);
            let feed = SVector::<f64, 1>::new(1.0 + 0.5 * seed[7]);
            if is_trolley {
                motion_alone_is_the_full_solves(&trolley, &terms, &f, &feed);
            } else {
                motion_alone_is_the_full_solves(&knife, &terms, &f, &feed);
            }
            // Property 4, reduced: D_H' - 2 H^T C2 is skew, C2 = D H' + C H.
            let eps = 1e-6;
            let dh = |qq: &SVector<f64, 3>, t: &Terms<Fixed<3, 2, 2, 1, 3>>| -> SMatrix<f64, 2, 2> {
                let w = if is_trolley {
                    SMatrix::<f64, 3, 2>::new(1.0, 0.0, qq[2].tan(), 0.0, 0.0, 1.0)
                } else {
                    SMatrix::<f64, 3, 2>::new(-qq[2].tan(), 0.0, 1.0, 0.0, 0.0, 1.0)
                };
                w.transpose() * t.d * w
            };
            let dh_dot = (dh(&(q + terms.qdot * eps), &terms) - dh(&(q - terms.qdot * eps), &terms)) / (2.0 * eps);
            let c2 = terms.d * terms.w_dot + terms.c * terms.w;
            let n = dh_dot - terms.w.transpose() * c2 * 2.0;
            prop_assert!((n + n.transpose()).amax() < 1e-6 * (1.0 + n.amax()));
        }
    }

    #[test]
    fn the_rolling_disk_matches_the_full_equations(seed in proptest::collection::vec(unit(), 9)) {
        let disk = RollingDisk { m: 1.3, radius: 0.4 };
        let q = SVector::<f64, 4>::new(seed[0], seed[1], seed[2] * 4.0, seed[3] * 10.0);
        let nu = SVector::<f64, 2>::new(seed[4] * 3.0, seed[5] * 3.0);
        let tau = SVector::<f64, 2>::new(seed[6], seed[7]);
        let terms = disk.evaluate(&q, &nu).unwrap();
        // J' for J = [[1, 0, 0, -R cos th], [0, 1, 0, -R sin th]]: d/dt along theta' = nu[1]
        let (th, r) = (q[2], disk.radius);
        let jdot = SMatrix::<f64, 2, 4>::new(
            0.0, 0.0, 0.0, r * th.sin() * nu[1],
            0.0, 0.0, 0.0, -r * th.cos() * nu[1],
        );
        check_kkt(&terms, jdot * terms.qdot, &tau);
        let f = SVector::<f64, 4>::new(seed[6], seed[7], seed[8], seed[0]);
        motion_alone_is_the_full_solves(&disk, &terms, &f, &SVector::<f64, 2>::new(1.2, 0.7));
        prop_assert_eq!(disk.residual(&terms, &mut ()).unwrap(), 0.0);
        // what the sampled loop's stages compute, from an anchor up to 0.1 rad away
        let step = 0.1 * seed[8] * seed[8].abs().powi(3);
        let q2 = q + SVector::<f64, 4>::new(0.0, 0.0, step, 0.0);
        let near = evaluated_near(&disk, &q, &q2, &nu);
        prop_assert!(same_terms(&near, &disk.evaluate(&q2, &nu).unwrap()), "disk, step {step}");
    }

    #[test]
    fn an_evaluation_near_an_anchor_is_a_fresh_one(seed in proptest::collection::vec(unit(), 6)) {
        // What the sampled loop's stages compute (a rotation from the anchor)
        // against the plant evaluated from scratch, steps up to 0.1 rad (past
        // 2^-7 the rotation gives way to a fresh sin_cos).
        let step = 0.1 * seed[5] * seed[5].abs().powi(3);
        let arm = TwoLinkCircle::paper();
        let (p, v) = (Vector1::new(seed[0] * 20.0), Vector1::new(seed[1] * 3.0));
        let near = evaluated_near(&arm, &p, &p.add_scalar(step), &v);
        let fresh = arm.evaluate(&p.add_scalar(step), &v).unwrap();
        prop_assert!(same_terms(&near, &fresh), "arm, step {step}: {:?} against {:?}", near.g, fresh.g);
        let q = SVector::<f64, 3>::new(seed[2], seed[3], seed[4] * 1.4);
        let (q2, nu) = (q + SVector::<f64, 3>::new(0.0, 0.0, step), SVector::<f64, 2>::new(seed[0], seed[1]));
        let trolley = Trolley { m: 0.5, inertia: 0.5, wheel_radius: 1.0, half_width: 1.0 };
        let near = evaluated_near(&trolley, &q, &q2, &nu);
        prop_assert!(same_terms(&near, &trolley.evaluate(&q2, &nu).unwrap()), "trolley, step {step}");
        let knife = KnifeEdge { m: 1.3, inertia: 0.2 };
        let near = evaluated_near(&knife, &q, &q2, &nu);
        prop_assert!(same_terms(&near, &knife.evaluate(&q2, &nu).unwrap()), "knife edge, step {step}");
    }
}

/// `plant` evaluated at `pos` near what it precomputed at `anchor`, by value.
fn evaluated_near<S: Sizes, Pl: Plant<S, Data = ()>>(
    plant: &Pl,
    anchor: &OVector<f64, S::P>,
    pos: &OVector<f64, S::P>,
    nu: &OVector<f64, S::R>,
) -> Terms<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    let mut out = Terms::zeros(&plant.dims());
    let base = Base::Near(&plant.precompute(anchor));
    plant
        .evaluate_into(base, pos, nu, &mut (), &mut out)
        .unwrap();
    out
}

/// Terms equal to a few ulps of their largest entries: what two evaluations
/// whose sines and cosines differ by an ulp give.
fn same_terms<S: Sizes>(a: &Terms<S>, b: &Terms<S>) -> bool
where
    DefaultAllocator: SizesAllocator<S>,
{
    let close = |x: &[f64], y: &[f64]| {
        let scale = x.iter().chain(y).fold(1.0f64, |m, v| m.max(v.abs()));
        x.iter()
            .zip(y)
            .all(|(u, v)| (u - v).abs() <= 8.0 * f64::EPSILON * scale)
    };
    a.q == b.q
        && close(a.qdot.as_slice(), b.qdot.as_slice())
        && close(a.d.as_slice(), b.d.as_slice())
        && close(a.c.as_slice(), b.c.as_slice())
        && close(a.g.as_slice(), b.g.as_slice())
        && close(a.b.as_slice(), b.b.as_slice())
        && close(a.j.as_slice(), b.j.as_slice())
        && close(a.w.as_slice(), b.w.as_slice())
        && close(a.w_dot.as_slice(), b.w_dot.as_slice())
}

#[test]
fn most_random_nlink_states_are_checked() {
    // the property test skips ill-posed states; make sure it is not skipping them all
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut checked = 0;
    for _ in 0..100 {
        let seed: Vec<f64> = (0..8).map(|_| next()).collect();
        checked += all_sizes(&seed);
    }
    assert!(
        checked >= 1100,
        "only {checked} of 2200 states were checked"
    );
}

/// States close to the singularities of an arm's constraint, where `L`
/// varies on a scale far below a fixed difference step of 1e-6 (against
/// which `L'` missed its central difference by up to 2.8e4 times the
/// tolerance, with `L'` right): each is checked, not skipped.
#[test]
fn nlink_states_near_a_singularity_are_checked() {
    use std::f64::consts::PI;
    let on_circle = |lengths: &[f64], q: &[f64], center: [f64; 2]| {
        let p = positions(lengths, q)[q.len() - 1];
        let radius = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
        Curve::Circle { center, radius }
    };
    // The end point's circle of centre `from + scale (p - from)` through p,
    // `from` the base: tangent to the reach of the outstretched or folded arm.
    let radial = |lengths: &[f64], q: &[f64], scale: f64| {
        let p = positions(lengths, q)[q.len() - 1];
        on_circle(lengths, q, [p[0] * scale, p[1] * scale])
    };
    let state = |lengths: &[f64], q: &[f64], qd: &[f64]| ArmState {
        masses: (0..q.len()).map(|i| 1.0 + 0.5 * i as f64).collect(),
        lengths: lengths.to_vec(),
        q: q.to_vec(),
        qd: qd.to_vec(),
        tau: (0..q.len()).map(|i| 2.0 - i as f64).collect(),
    };
    // Two links 5e-5 rad short of outstretched, on a circle (centre [0.296,
    // 2.276], radius 0.453) the outstretched arm touches from inside, where
    // J = 0: L = 0, L' = 1.0e6, a fold 2e-6 s along the motion, and a central
    // difference of 1e-6 off by 2.9e6 (2.8e4 times the tolerance).
    let (l, q) = ([1.4, 1.348_167_097_171_965_6], [1.441_444_946_770_06, 5e-5]);
    let outstretched = state(&l, &q, &[2.5, 0.0]);
    let circle = on_circle(&l, &q, [0.296, 2.276]);
    assert!(nlink_state(&outstretched, circle, &fixed::<2, 1>()));
    assert!(nlink_state(&outstretched, circle, &dynamic));
    // The same on the line tangent to the reach, on the circle the folded arm
    // touches from outside its inner reach, and for three links outstretched.
    let p = positions(&l, &q)[1];
    let line = Curve::Line {
        normal_angle: p[1].atan2(p[0]),
        offset: p[0].hypot(p[1]),
    };
    assert!(nlink_state(&outstretched, line, &fixed::<2, 1>()));
    let (l, q) = ([1.1, 0.7], [0.4, PI - 5e-5]);
    let folded = state(&l, &q, &[-2.0, 0.0]);
    assert!(nlink_state(&folded, radial(&l, &q, 1.5), &fixed::<2, 1>()));
    let (l, q) = ([0.9, 0.6, 0.8], [-0.8, 4e-4, -3e-4]);
    let three = state(&l, &q, &[1.5, -2.0, 0.0]);
    assert!(nlink_state(&three, radial(&l, &q, 0.8), &fixed::<3, 2>()));
    assert!(nlink_state(&three, radial(&l, &q, 0.8), &dynamic));
    // Random states whose L' a central difference of 1e-6 missed (by 1.2 and
    // 22 times the tolerance): four links on a circle of radius 0.027, 7e-5 s
    // of the motion before the last link turns tangent to it (a fold), and
    // two links all but outstretched along a line.
    let near_fold = [
        0.992_909_423_971_066_7,
        -0.825_375_689_960_461_2,
        0.922_116_638_970_393_4,
        0.345_251_349_356_328_06,
        0.953_643_581_138_442_3,
        -0.148_080_904_208_31,
        -0.660_202_146_299_735,
        -0.978_073_164_150_735_2,
    ];
    assert_eq!(nlink_case(4, &near_fold, fixed::<4, 3>()), 2);
    assert_eq!(nlink_case(4, &near_fold, dynamic), 2);
    let outstretched_on_a_line = [
        -0.898_102_466_503_161_4,
        -0.908_684_137_605_572_3,
        0.214_412_410_049_845_01,
        -0.677_389_630_625_029_8,
        -0.576_885_580_859_555_9,
        -0.687_030_155_166_672_9,
        0.188_840_527_866_712_02,
        -0.137_273_617_804_416_27,
    ];
    assert_eq!(nlink_case(2, &outstretched_on_a_line, fixed::<2, 1>()), 2);
    assert_eq!(nlink_case(2, &outstretched_on_a_line, dynamic), 2);
}

#[test]
fn two_link_nlink_is_the_paper_arm() {
    let paper = TwoLinkCircle::paper();
    let q0 = [0.3, std::f64::consts::FRAC_PI_2];
    let general = NLinkArm::<Const<2>, Const<1>>::new(
        &[1.0, 2.0],
        &[1.0, 1.0],
        9.8,
        Curve::Circle {
            center: [0.0, 0.0],
            radius: 2f64.sqrt(),
        },
        &q0,
    )
    .unwrap();
    for (q1, v) in [(0.3, 0.0), (-1.2, 0.7), (2.5, -3.0)] {
        let a = paper.evaluate(&Vector1::new(q1), &Vector1::new(v)).unwrap();
        let b = general
            .evaluate(&Vector1::new(q1), &Vector1::new(v))
            .unwrap();
        for (x, y) in [(a.q, b.q), (a.qdot, b.qdot), (a.g, b.g)] {
            assert!((x - y).amax() < 1e-13, "{x} vs {y}");
        }
        assert!((a.d - b.d).amax() < 1e-13 && (a.c - b.c).amax() < 1e-13);
        assert!((a.w - b.w).amax() < 1e-13 && b.w_dot.amax() < 1e-13);
        // J differs by its scale only: the circle's h is the same polynomial.
        assert!((a.j - b.j).amax() < 1e-13, "{} vs {}", a.j, b.j);
    }
}

/// The fixed-size and the dynamic-size arm are one computation: the same
/// terms to the last bit at the same state.
#[test]
fn fixed_and_dynamic_arms_agree_bit_for_bit() {
    fn compare<const N: usize, const R: usize>(seed: &[f64]) -> usize {
        let v = expand(seed, 4 * N);
        let q: Vec<f64> = (0..N).map(|i| v[i] * 2.0).collect();
        let masses: Vec<f64> = (0..N).map(|i| 0.5 + v[N + i].abs()).collect();
        let lengths: Vec<f64> = (0..N).map(|i| 0.4 + v[2 * N + i].abs()).collect();
        let p = positions(&lengths, &q)[N - 1];
        let curve = Curve::Circle {
            center: [p[0] + 0.3, p[1] - 0.2],
            radius: (0.09f64 + 0.04).sqrt(),
        };
        let a = fixed::<N, R>()(&masses, &lengths, curve, &q);
        let b = dynamic(&masses, &lengths, curve, &q);
        let q1 = SVector::<f64, R>::from_fn(|i, _| q[i]);
        let nu = SVector::<f64, R>::from_fn(|i, _| v[3 * N + i]);
        let (Ok(ta), Ok(tb)) = (
            a.evaluate(&q1, &nu),
            b.evaluate(
                &DVector::from_column_slice(q1.as_slice()),
                &dm(&nu).column(0).into_owned(),
            ),
        ) else {
            return 0;
        };
        for (x, y) in [
            (dm(&ta.q), dm(&tb.q)),
            (dm(&ta.qdot), dm(&tb.qdot)),
            (dm(&ta.d), dm(&tb.d)),
            (dm(&ta.c), dm(&tb.c)),
            (dm(&ta.g), dm(&tb.g)),
            (dm(&ta.j), dm(&tb.j)),
            (dm(&ta.w), dm(&tb.w)),
            (dm(&ta.w_dot), dm(&tb.w_dot)),
        ] {
            assert_eq!(x, y, "n = {N}");
        }
        1
    }
    let mut compared = 0;
    for k in 0..50 {
        let seed = [k as f64 * 0.1, 0.3, -0.7];
        compared += compare::<2, 1>(&seed) + compare::<3, 2>(&seed) + compare::<6, 5>(&seed);
    }
    assert!(compared >= 100, "only {compared} of 150 states compared");
}

/// The cart on a rail against its equations of motion written out: `m x'' =
/// f_x`, `0 = f_y - m g + lambda` (y stays 0), `I theta'' = tau`.
#[test]
fn the_cart_on_a_rail_obeys_its_equations_of_motion() {
    use motionforce::plant::CartOnRail;
    let cart = CartOnRail {
        m: 2.0,
        inertia: 0.5,
        g: 9.8,
    };
    let seed = expand(&[0.3, -0.1], 5 * 20);
    for k in 0..20 {
        let s = &seed[5 * k..5 * k + 5];
        let (q1, nu) = (
            SVector::<f64, 2>::new(s[0] * 3.0, s[1]),
            SVector::<f64, 2>::new(s[2], s[3]),
        );
        let terms = cart.evaluate(&q1, &nu).unwrap();
        let f = SVector::<f64, 3>::new(s[4] * 10.0, s[0] * 30.0, s[1] * 5.0);
        let (nu_dot, lam) = constrained_motion(&terms, &f, &SVector::repeat(1.0)).unwrap();
        assert!((nu_dot[0] - f[0] / 2.0).abs() < 1e-15);
        assert!((nu_dot[1] - f[2] / 0.5).abs() < 1e-15);
        assert!((lam[0] - (2.0 * 9.8 - f[1])).abs() < 1e-13);
        assert_eq!(cart.residual(&terms, &mut ()).unwrap(), 0.0);
        check_kkt(&terms, SVector::zeros(), &f);
    }
    assert!(cart
        .reduce(&SVector::<f64, 3>::new(0.0, 1e-3, 0.0), &SVector::zeros())
        .is_err());
}

/// The field and message of a configuration error.
fn config_error<T: std::fmt::Debug>(r: motionforce::Result<T>) -> (String, String) {
    match r.unwrap_err() {
        motionforce::Error::Config { field, message } => (field, message),
        other => panic!("not a configuration error: {other}"),
    }
}

#[test]
fn a_planar_plant_started_off_its_constraint_says_what_the_constraint_needs() {
    // The trolley, the knife edge and the rolling disk check an initial state by one rule.
    let trolley = Trolley {
        m: 0.5,
        inertia: 0.5,
        wheel_radius: 1.0,
        half_width: 1.0,
    };
    let knife = KnifeEdge {
        m: 1.3,
        inertia: 0.2,
    };
    let disk = RollingDisk {
        m: 1.0,
        radius: 0.3,
    };
    let q = SVector::<f64, 3>::zeros();
    assert_eq!(
        config_error(trolley.reduce(&q, &nalgebra::Vector3::new(0.5, 0.0, 0.0))),
        (
            "plant.qdot0".into(),
            "[0.5, 0, 0] is off the constraint: J q0' = [0.5] \
             (needs x' cos(theta) + y' sin(theta) = 0)"
                .into()
        )
    );
    assert_eq!(
        config_error(knife.reduce(&q, &nalgebra::Vector3::new(0.0, 0.5, 0.0))),
        (
            "plant.qdot0".into(),
            "[0, 0.5, 0] is off the constraint: J q0' = [-0.5] \
             (needs x' sin(phi) - y' cos(phi) = 0)"
                .into()
        )
    );
    assert_eq!(
        config_error(disk.reduce(
            &SVector::zeros(),
            &nalgebra::Vector4::new(0.1, 0.0, 0.0, 0.0)
        )),
        (
            "plant.qdot0".into(),
            "[0.1, 0, 0, 0] slips: J q0' = [0.1, 0] \
             (needs x' = R cos(theta) phi', y' = R sin(theta) phi')"
                .into()
        )
    );
    // a heading where H is singular is the position's fault, before the velocity's
    let across = SVector::<f64, 3>::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    assert_eq!(
        config_error(trolley.reduce(&across, &nalgebra::Vector3::new(0.5, 0.0, 0.0))).0,
        "plant.q0"
    );
    // on the constraint, the outputs' rates
    let on = trolley
        .reduce(&q, &nalgebra::Vector3::new(0.0, 0.7, -0.2))
        .unwrap();
    assert_eq!(on.1, SVector::<f64, 2>::new(0.7, -0.2));
    let on = disk
        .reduce(
            &SVector::zeros(),
            &nalgebra::Vector4::new(0.3, 0.0, 0.5, 1.0),
        )
        .unwrap();
    assert_eq!(on.1, SVector::<f64, 2>::new(1.0, 0.5));
}

#[test]
fn one_constructor_builds_an_arm_of_either_size_and_rejects_a_count_that_does_not_fit() {
    let line = Curve::Line {
        normal_angle: 0.0,
        offset: 1.0,
    };
    let q0 = [0.3, 0.4, 0.5];
    let (m, l) = ([1.0, 2.0, 3.0], [0.5, 0.6, 0.7]);
    let fixed = NLinkArm::<Const<3>, Const<2>>::new(&m, &l, 9.81, line, &q0).unwrap();
    let dynamic = NLinkArm::<Dyn, Dyn>::new(&m, &l, 9.81, line, &q0).unwrap();
    assert_eq!(dm(&fixed.masses), dm(&dynamic.masses));
    assert_eq!(dm(&fixed.lengths), dm(&dynamic.lengths));
    assert_eq!(fixed.branch, dynamic.branch);
    // a fixed size that is not the masses' count is an error, not a panic
    let (field, message) = config_error(NLinkArm::<Const<3>, Const<2>>::new(
        &[1.0; 4], &[0.5; 4], 9.81, line, &q0,
    ));
    assert_eq!(field, "plant.masses");
    assert!(message.contains("an arm of 3 links"), "{message}");
    let (field, message) = config_error(NLinkArm::<Dyn, Dyn>::new(&[1.0], &[0.5], 9.81, line, &q0));
    assert_eq!(field, "plant.masses");
    assert!(message.contains("at least 2 links"), "{message}");
    let (field, _) = config_error(NLinkArm::<Dyn, Dyn>::new(&m, &[0.5; 2], 9.81, line, &q0));
    assert_eq!(field, "plant.masses");
}
