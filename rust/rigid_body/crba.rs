//! The joint-space inertia matrix `D(q)` by the composite rigid body
//! algorithm (Featherstone, ch. 6), in the world frame as Pinocchio's `crba`:
//! `D[i][j] = S_i · (I^c_j S_j)` for `i` on the path from `j` to the base,
//! where `I^c_j` is the inertia of body `j` with every body it carries.

use super::kinematics;
use super::model::Model;
use super::workspace::Workspace;
use crate::error::Result;
use nalgebra::DMatrix;

/// Each body's composite inertia, after [`kinematics::positions`].
pub(super) fn composite_inertias(model: &Model, ws: &mut Workspace) {
    ws.composite.copy_from_slice(&ws.body_inertia);
    // Children come after their parents: summing from the leaves up.
    for k in (0..model.nq()).rev() {
        if let Some(p) = model.parent[k] {
            ws.composite[p] = ws.composite[p].add(&ws.composite[k]);
        }
    }
}

/// `D` from the composite inertias.
pub(super) fn fill_inertia(model: &Model, ws: &mut Workspace) {
    ws.d.fill(0.0);
    for j in 0..model.nq() {
        let f = ws.composite[j].apply(&ws.axis[j]);
        for i in model.chain(j) {
            let dij = ws.axis[i].dot(&f);
            ws.d[(i, j)] = dij;
            ws.d[(j, i)] = dij;
        }
    }
}

impl Model {
    /// The joint-space inertia matrix `D(q)` (symmetric positive definite for
    /// a model whose every joint moves some mass).
    pub fn inertia<'w>(&self, q: &[f64], ws: &'w mut Workspace) -> Result<&'w DMatrix<f64>> {
        self.check("q", q)?;
        ws.check(self.nq())?;
        kinematics::positions(self, q, ws);
        composite_inertias(self, ws);
        fill_inertia(self, ws);
        Ok(&ws.d)
    }
}
