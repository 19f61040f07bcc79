//! The torque rule's three kinds ([`super::actuate_into`]): the mixed form
//! `[B, J_n^T] (tau; w) = u - J_h^T lambda_c` gives the holonomic rule where
//! `l_n = 0`, the nonholonomic one where `l_h = 0`, and on a mixed plant
//! produces the commanded force up to the ground's reaction.

use super::{actuate_into, ActuateWorkspace};
use crate::dims::Dynamic;
use crate::plant::{ConstraintKind, Plant, Terms};
use nalgebra::DVector;

fn tau(
    kind: ConstraintKind,
    terms: &Terms<Dynamic>,
    u: &DVector<f64>,
    lc: &DVector<f64>,
) -> DVector<f64> {
    let mut ws = ActuateWorkspace::for_terms(terms);
    let mut tau = DVector::zeros(terms.b.ncols());
    actuate_into(kind, terms, u, lc, 0.0, &mut ws, &mut tau).unwrap();
    tau
}

/// A mixed plant's terms at its start with a velocity, a motion command and a commanded force.
fn mixed() -> (Terms<Dynamic>, DVector<f64>, DVector<f64>) {
    let (plant, q0) = crate::plant::mixed::tests::plant(0.2);
    let q1 = plant.measure(&q0, &DVector::zeros(8)).unwrap().0;
    let nu = DVector::from_vec(vec![0.3, -0.2, 0.1, 0.4]);
    let terms = plant.evaluate(&q1, &nu).unwrap();
    let u = DVector::from_fn(8, |i, _| ((i as f64 + 1.0) * 0.9).sin());
    let lc = DVector::from_vec(vec![10.0, 0.0, 0.0, 0.0]);
    (terms, u, lc)
}

#[test]
fn the_mixed_rule_gives_the_commanded_force_up_to_the_grounds_reaction() {
    let (terms, u, lc) = mixed();
    let t = tau(ConstraintKind::Mixed { rolling: 3 }, &terms, &u, &lc);
    let jh = terms.j.rows(0, 1);
    let f = &u - jh.transpose() * lc.rows(0, 1);
    // B tau - F lies in the range of J_n^T: W^T and the surface's direction see none of it
    let rest = &terms.b * &t - &f;
    let jn = terms.j.rows(1, 3).clone_owned();
    let w = (&jn * jn.transpose()).lu().solve(&(&jn * &rest)).unwrap();
    assert!((&rest - jn.transpose() * w).amax() < 1e-12, "{rest}");
    assert!((terms.w.transpose() * &rest).amax() < 1e-12);
}

#[test]
fn with_no_rolling_rows_it_is_the_holonomic_rule_bit_for_bit() {
    let (terms, u, _) = mixed();
    // the same terms read as holonomic: B square where the base's rows are driven too
    let mut held = terms.clone();
    held.b = nalgebra::DMatrix::identity(8, 8);
    held.j = terms.j.rows(0, 1).clone_owned();
    let lc = DVector::from_vec(vec![10.0]);
    let a = tau(ConstraintKind::Holonomic, &held, &u, &lc);
    let b = tau(ConstraintKind::Mixed { rolling: 0 }, &held, &u, &lc);
    assert_eq!(a, b);
}

#[test]
fn with_no_held_rows_it_is_the_nonholonomic_rule() {
    let (terms, u, _) = mixed();
    // the base alone: J = J_n, W spanning its null space (the base's H)
    let mut rolls = terms.clone();
    rolls.j = terms.j.rows(1, 3).clone_owned();
    let jn = rolls.j.clone();
    let eig = (jn.transpose() * &jn).symmetric_eigen();
    let null: Vec<usize> = (0..8)
        .filter(|&k| eig.eigenvalues[k].abs() < 1e-9)
        .collect();
    assert_eq!(null.len(), 5);
    rolls.w = nalgebra::DMatrix::from_fn(8, 5, |i, k| eig.eigenvectors[(i, null[k])]);
    assert!((&jn * &rolls.w).amax() < 1e-12);
    let lc = DVector::zeros(3);
    let a = tau(ConstraintKind::Nonholonomic, &rolls, &u, &lc);
    let b = tau(ConstraintKind::Mixed { rolling: 3 }, &rolls, &u, &lc);
    assert!((&a - &b).amax() < 1e-12 * (1.0 + a.amax()), "{a} {b}");
}

#[test]
fn a_singular_actuation_is_an_error_naming_the_matrix() {
    let (mut terms, u, lc) = mixed();
    terms.j.row_mut(1).fill(0.0);
    let mut ws = ActuateWorkspace::for_terms(&terms);
    let mut tau = DVector::zeros(5);
    let err = actuate_into(
        ConstraintKind::Mixed { rolling: 3 },
        &terms,
        &u,
        &lc,
        0.5,
        &mut ws,
        &mut tau,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(err.contains("[B, J_n^T]") && err.contains("0.5"), "{err}");
}
