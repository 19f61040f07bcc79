//! The joint-space inertia matrix `D(q)` by the composite rigid body
//! algorithm (Featherstone, ch. 6), in the world frame as Pinocchio's `crba`:
//! `D[i][j] = S_i · (I^c_j S_j)` for `i` on the path from `j` to the base,
//! where `I^c_j` is the inertia of body `j` with every body it carries.

use super::data::RigidBodyData;
use super::model::Model;
use nalgebra::DMatrix;

/// Each body's composite inertia, after [`kinematics::positions`].
pub(super) fn composite_inertias(model: &Model, data: &mut RigidBodyData) {
    data.composite.copy_from_slice(&data.body_inertia);
    model.sum_subtrees(&mut data.composite, |p, k| *p = p.add(k));
}

/// `D` from the composite inertias.
pub(super) fn fill_inertia(model: &Model, data: &mut RigidBodyData) {
    data.d.fill(0.0);
    for j in 0..model.nq() {
        let f = data.composite[j].apply(&data.axis[j]);
        for i in model.chain(j) {
            let dij = data.axis[i].dot(&f);
            data.d[(i, j)] = dij;
            data.d[(j, i)] = dij;
        }
    }
}

model_terms! {
    /// The joint-space inertia matrix `D(q)` (symmetric positive definite for
    /// a model whose every joint moves some mass).
    pub fn inertia(q) -> DMatrix<f64> = [Positions(q), Composite, Inertia] => d;
}
