//! The Coriolis matrix `C(q, q')` itself, the one with `D' - 2C`
//! skew-symmetric (the Christoffel-symbol factorisation), after Echeandia
//! and Wensing (2021) as Pinocchio's `computeCoriolisMatrix` computes it.
//!
//! With `S_k` body `k`'s joint axis and `S'_k = v_k × S_k` its rate in the
//! world frame, `I^c_k` the composite inertia and `B^c_k` the sum over the
//! subtree of `B = ½ (v ×* I − I v× + (I v) ×̄)`:
//! `C[i][j] = S_i · (I^c_j S'_j + B^c_j S_j)` for `i` on the path from `j`
//! to the base, `C[j][i] = S'_i · I^c_j S_j + S_i · (B^c_j)ᵀ S_j` for `i`
//! strictly above `j`, and 0 for joints on different branches.

use super::data::RigidBodyData;
use super::model::Model;
use super::spatial::Force;
use nalgebra::DMatrix;

/// Each subtree's `B`, after both kinematic passes.
fn subtree_b(model: &Model, data: &mut RigidBodyData) {
    for k in 0..model.nq() {
        let y = &data.body_inertia[k];
        let v = &data.velocity[k];
        // With v ×* = -(v ×)ᵀ and I symmetric, `v ×* I - I v×` is `X + Xᵀ`
        // for `X = v ×* I`: one 6 x 6 product rather than two.
        let x = -(v.cross_matrix().transpose() * y.matrix());
        data.coriolis_b[k] = (x + x.transpose() + y.apply(v).cross_matrix_bar()) * 0.5;
    }
    model.sum_subtrees(&mut data.coriolis_b, |p, k| *p += k);
}

/// `C`, after both kinematic passes and [`crba::composite_inertias`].
pub(super) fn fill_coriolis(model: &Model, data: &mut RigidBodyData) {
    subtree_b(model, data);
    data.c.fill(0.0);
    for j in 0..model.nq() {
        let s = data.axis[j].to_vector();
        let b = &data.coriolis_b[j];
        let column = data.composite[j]
            .apply(&data.axis_rate[j])
            .add(&Force::from_vector(&(b * s)));
        for i in model.chain(j) {
            data.c[(i, j)] = data.axis[i].dot(&column);
        }
        let momentum = data.composite[j].apply(&data.axis[j]);
        let row = Force::from_vector(&(b.transpose() * s));
        for i in model.chain(j).skip(1) {
            data.c[(j, i)] = data.axis_rate[i].dot(&momentum) + data.axis[i].dot(&row);
        }
    }
}

model_terms! {
    /// The Coriolis matrix `C(q, q')`: `C q'` is the velocity part of
    /// [`Model::bias`], and `D' - 2C` is skew-symmetric.
    pub fn coriolis(q, qdot) -> DMatrix<f64> = [Positions(q), Velocities(qdot), Composite, Coriolis] => c;
}
