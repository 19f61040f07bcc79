//! The tip point: its world position, its world-frame linear Jacobian
//! (3 x n) and `J'(q, q') q'`, its acceleration when `q'' = 0`.

use super::kinematics;
use super::model::Model;
use super::workspace::Workspace;
use crate::error::Result;
use nalgebra::{Matrix3xX, Vector3};

/// The tip's position, after [`kinematics::placements`].
pub(super) fn fill_position(model: &Model, ws: &mut Workspace) {
    ws.position = match model.tip.body {
        Some(b) => ws.placement[b].point(&model.tip.point),
        None => model.tip.point,
    };
}

/// The Jacobian, after [`fill_position`]: a joint's column is the velocity of
/// the point from its unit twist, `v + ω × x`.
pub(super) fn fill_jacobian(model: &Model, ws: &mut Workspace) {
    ws.jacobian.fill(0.0);
    if let Some(b) = model.tip.body {
        let x = ws.position;
        for i in model.chain(b) {
            let s = &ws.axis[i];
            ws.jacobian.set_column(i, &(s.linear + s.angular.cross(&x)));
        }
    }
}

/// `J' q'`, after [`fill_position`] and both kinematic passes: the classical
/// acceleration `a + α × x + ω × x'` of the point from the body's spatial
/// acceleration `(a, α)` and twist `(v, ω)`, with `x' = v + ω × x`.
pub(super) fn fill_jdot_qdot(model: &Model, ws: &mut Workspace) {
    ws.jdot_qdot = match model.tip.body {
        Some(b) => {
            let x = ws.position;
            let (v, a) = (&ws.velocity[b], &ws.acceleration[b]);
            let xdot = v.linear + v.angular.cross(&x);
            a.linear + a.angular.cross(&x) + v.angular.cross(&xdot)
        }
        None => Vector3::zeros(),
    };
}

/// `J'(q, q')`, after [`fill_position`], [`fill_jacobian`] and the velocity
/// pass: a joint's column `s_v + s_w × x` changes as its axis turns with its
/// body (`S' = v_k × S`) and as the point moves, `s_v' + s_w' × x + s_w × x'`.
pub(super) fn fill_jacobian_rate(model: &Model, ws: &mut Workspace) {
    ws.jacobian_rate.fill(0.0);
    if let Some(b) = model.tip.body {
        let x = ws.position;
        let v = &ws.velocity[b];
        let xdot = v.linear + v.angular.cross(&x);
        for i in model.chain(b) {
            let (s, rate) = (&ws.axis[i], &ws.axis_rate[i]);
            let column = rate.linear + rate.angular.cross(&x) + s.angular.cross(&xdot);
            ws.jacobian_rate.set_column(i, &column);
        }
    }
}

impl Model {
    /// The tip point's world position (m).
    pub fn tip_position<'w>(&self, q: &[f64], ws: &'w mut Workspace) -> Result<&'w Vector3<f64>> {
        self.check("q", q)?;
        ws.check(self.nq())?;
        kinematics::placements(self, q, ws);
        fill_position(self, ws);
        Ok(&ws.position)
    }

    /// The tip point's linear Jacobian in the world frame (3 x n): its
    /// velocity is `J q'`.
    pub fn tip_jacobian<'w>(&self, q: &[f64], ws: &'w mut Workspace) -> Result<&'w Matrix3xX<f64>> {
        self.check("q", q)?;
        ws.check(self.nq())?;
        kinematics::placements(self, q, ws);
        fill_position(self, ws);
        fill_jacobian(self, ws);
        Ok(&ws.jacobian)
    }

    /// `J'(q, q') q'` (m/s²): the tip point's acceleration when `q'' = 0`, so
    /// that its acceleration is `J q'' + J' q'`.
    pub fn tip_jdot_qdot<'w>(
        &self,
        q: &[f64],
        qdot: &[f64],
        ws: &'w mut Workspace,
    ) -> Result<&'w Vector3<f64>> {
        self.check("q", q)?;
        self.check("qdot", qdot)?;
        ws.check(self.nq())?;
        kinematics::placements(self, q, ws);
        kinematics::velocities(self, qdot, ws);
        fill_position(self, ws);
        fill_jdot_qdot(self, ws);
        Ok(&ws.jdot_qdot)
    }

    /// The tip's Jacobian and its rate `J'(q, q')` (3 x n each, m/rad and
    /// m/(rad s)) in one pass, with `J' q'` (m/s²); read them from `ws`.
    pub fn tip_jacobian_and_rate(&self, q: &[f64], qdot: &[f64], ws: &mut Workspace) -> Result<()> {
        self.check("q", q)?;
        self.check("qdot", qdot)?;
        ws.check(self.nq())?;
        kinematics::placements(self, q, ws);
        kinematics::velocities(self, qdot, ws);
        fill_position(self, ws);
        fill_jacobian(self, ws);
        fill_jacobian_rate(self, ws);
        fill_jdot_qdot(self, ws);
        Ok(())
    }
}
