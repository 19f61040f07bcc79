//! The bias torques `C(q, q') q' + G(q)` by recursive Newton-Euler
//! (Featherstone, ch. 5) with `q'' = 0`, and the gravity torques `G(q)`
//! alone. Gravity enters as an upward acceleration `-g` of the base.

use super::crba;
use super::kinematics;
use super::model::Model;
use super::spatial::Motion;
use super::workspace::Workspace;
use crate::error::Result;
use nalgebra::{DVector, Vector3};

/// The base's fictitious acceleration that stands for gravity.
fn base_acceleration(model: &Model) -> Motion {
    Motion {
        linear: -model.gravity,
        angular: Vector3::zeros(),
    }
}

/// The bias torques, after both kinematic passes.
pub(super) fn fill_bias(model: &Model, ws: &mut Workspace) {
    let a0 = base_acceleration(model);
    for k in 0..model.nq() {
        let y = &ws.body_inertia[k];
        let v = &ws.velocity[k];
        // f = I a + v ×* I v: the force that gives the body its acceleration.
        ws.force[k] = y
            .apply(&ws.acceleration[k].add(&a0))
            .add(&v.cross_force(&y.apply(v)));
    }
    for k in (0..model.nq()).rev() {
        ws.bias[k] = ws.axis[k].dot(&ws.force[k]);
        if let Some(p) = model.parent[k] {
            ws.force[p] = ws.force[p].add(&ws.force[k]);
        }
    }
}

/// The gravity torques, after [`crba::composite_inertias`]: each joint holds
/// the weight of all the bodies it carries.
pub(super) fn fill_gravity(model: &Model, ws: &mut Workspace) {
    let a0 = base_acceleration(model);
    for k in 0..model.nq() {
        ws.g[k] = ws.axis[k].dot(&ws.composite[k].apply(&a0));
    }
}

impl Model {
    /// `C(q, q') q' + G(q)`: the joint torques (N m, or N for a prismatic
    /// joint) that hold the robot at `q'' = 0`.
    pub fn bias<'w>(
        &self,
        q: &[f64],
        qdot: &[f64],
        ws: &'w mut Workspace,
    ) -> Result<&'w DVector<f64>> {
        self.check("q", q)?;
        self.check("qdot", qdot)?;
        ws.check(self.nq())?;
        kinematics::positions(self, q, ws);
        kinematics::velocities(self, qdot, ws);
        fill_bias(self, ws);
        Ok(&ws.bias)
    }

    /// The gravity torques `G(q)` (N m, or N for a prismatic joint).
    pub fn gravity_torque<'w>(&self, q: &[f64], ws: &'w mut Workspace) -> Result<&'w DVector<f64>> {
        self.check("q", q)?;
        ws.check(self.nq())?;
        kinematics::positions(self, q, ws);
        crba::composite_inertias(self, ws);
        fill_gravity(self, ws);
        Ok(&ws.g)
    }
}
