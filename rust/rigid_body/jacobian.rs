//! The tip point: its world position, its world-frame linear Jacobian
//! (3 x n) and `J'(q, q') q'`, its acceleration when `q'' = 0`.

use super::data::RigidBodyData;
use super::model::Model;
use super::Step;
use crate::error::Result;
use nalgebra::{Matrix3xX, Vector3};

/// The tip's position, after [`super::kinematics::placements`].
pub(super) fn fill_position(model: &Model, data: &mut RigidBodyData) {
    data.position = match model.tip.body {
        Some(b) => data.placement[b].point(&model.tip.point),
        None => model.tip.point,
    };
}

/// The Jacobian, after [`fill_position`]: a joint's column is the velocity of
/// the point from its unit twist, `v + ω × x`.
pub(super) fn fill_jacobian(model: &Model, data: &mut RigidBodyData) {
    data.jacobian.fill(0.0);
    if let Some(b) = model.tip.body {
        let x = data.position;
        for i in model.chain(b) {
            let s = &data.axis[i];
            data.jacobian
                .set_column(i, &(s.linear + s.angular.cross(&x)));
        }
    }
}

/// `J' q'`, after [`fill_position`] and both kinematic passes: the classical
/// acceleration `a + α × x + ω × x'` of the point from the body's spatial
/// acceleration `(a, α)` and twist `(v, ω)`, with `x' = v + ω × x`.
pub(super) fn fill_jdot_qdot(model: &Model, data: &mut RigidBodyData) {
    data.jdot_qdot = match model.tip.body {
        Some(b) => {
            let x = data.position;
            let (v, a) = (&data.velocity[b], &data.acceleration[b]);
            let xdot = v.linear + v.angular.cross(&x);
            a.linear + a.angular.cross(&x) + v.angular.cross(&xdot)
        }
        None => Vector3::zeros(),
    };
}

/// `J'(q, q')`, after [`fill_position`], [`fill_jacobian`] and the velocity
/// pass: a joint's column `s_v + s_w × x` changes as its axis turns with its
/// body (`S' = v_k × S`) and as the point moves, `s_v' + s_w' × x + s_w × x'`.
pub(super) fn fill_jacobian_rate(model: &Model, data: &mut RigidBodyData) {
    data.jacobian_rate.fill(0.0);
    if let Some(b) = model.tip.body {
        let x = data.position;
        let v = &data.velocity[b];
        let xdot = v.linear + v.angular.cross(&x);
        for i in model.chain(b) {
            let (s, rate) = (&data.axis[i], &data.axis_rate[i]);
            let column = rate.linear + rate.angular.cross(&x) + s.angular.cross(&xdot);
            data.jacobian_rate.set_column(i, &column);
        }
    }
}

model_terms! {
    /// The tip point's world position (m).
    pub fn tip_position(q) -> Vector3<f64> = [Placements(q), TipPosition] => position;

    /// The tip point's linear Jacobian in the world frame (3 x n): its
    /// velocity is `J q'`.
    pub fn tip_jacobian(q) -> Matrix3xX<f64> = [Placements(q), TipPosition, Jacobian] => jacobian;

    /// `J'(q, q') q'` (m/s²): the tip point's acceleration when `q'' = 0`, so
    /// that its acceleration is `J q'' + J' q'`.
    pub fn tip_jdot_qdot(q, qdot) -> Vector3<f64> =
        [Placements(q), Velocities(qdot), TipPosition, JdotQdot] => jdot_qdot;
}

impl Model {
    /// The tip's Jacobian and its rate `J'(q, q')` (3 x n each, m/rad and
    /// m/(rad s)) in one pass, with `J' q'` (m/s²); read them from `data`.
    pub fn tip_jacobian_and_rate(
        &self,
        q: &[f64],
        qdot: &[f64],
        data: &mut RigidBodyData,
    ) -> Result<()> {
        use Step::*;
        self.pass(
            data,
            &[
                Placements(q),
                Velocities(qdot),
                TipPosition,
                Jacobian,
                JacobianRate,
                JdotQdot,
            ],
        )
    }
}
