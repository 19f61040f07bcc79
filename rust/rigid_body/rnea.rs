//! The bias torques `C(q, q') q' + G(q)` by recursive Newton-Euler
//! (Featherstone, ch. 5) with `q'' = 0`, and the gravity torques `G(q)`
//! alone. Gravity enters as an upward acceleration `-g` of the base.

use super::data::RigidBodyData;
use super::model::Model;
use super::spatial::Motion;
use super::Step;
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
pub(super) fn fill_bias(model: &Model, data: &mut RigidBodyData) {
    let a0 = base_acceleration(model);
    for k in 0..model.nq() {
        let y = &data.body_inertia[k];
        let v = &data.velocity[k];
        // f = I a + v ×* I v: the force that gives the body its acceleration.
        data.force[k] = y
            .apply(&data.acceleration[k].add(&a0))
            .add(&v.cross_force(&y.apply(v)));
    }
    // each joint transmits the force of every body it carries
    model.sum_subtrees(&mut data.force, |p, k| *p = p.add(k));
    for k in 0..model.nq() {
        data.bias[k] = data.axis[k].dot(&data.force[k]);
    }
}

/// The gravity torques, after [`crba::composite_inertias`]: each joint holds
/// the weight of all the bodies it carries.
pub(super) fn fill_gravity(model: &Model, data: &mut RigidBodyData) {
    let a0 = base_acceleration(model);
    for k in 0..model.nq() {
        data.g[k] = data.axis[k].dot(&data.composite[k].apply(&a0));
    }
}

impl Model {
    /// `C(q, q') q' + G(q)`: the joint torques (N m, or N for a prismatic
    /// joint) that hold the robot at `q'' = 0`.
    pub fn bias<'w>(
        &self,
        q: &[f64],
        qdot: &[f64],
        data: &'w mut RigidBodyData,
    ) -> Result<&'w DVector<f64>> {
        use Step::*;
        self.pass(data, &[Positions(q), Velocities(qdot), Bias])?;
        Ok(&data.bias)
    }

    /// The gravity torques `G(q)` (N m, or N for a prismatic joint).
    pub fn gravity_torque<'w>(
        &self,
        q: &[f64],
        data: &'w mut RigidBodyData,
    ) -> Result<&'w DVector<f64>> {
        use Step::*;
        self.pass(data, &[Positions(q), Composite, Gravity])?;
        Ok(&data.g)
    }
}
