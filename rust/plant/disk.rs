//! The vertical rolling disk, the first of the Chaplygin systems section
//! III-B names: "a vertical wheel rolling without slipping on a plane
//! surface".
//!
//! A uniform disk of radius `R` (m) and mass `m` (kg) stays upright and rolls
//! without slipping: `q = (x, y, theta, phi)` is its contact point (m, m),
//! its heading (rad, from the x axis) and its rolling angle (rad, positive
//! rolling forward along the heading). The two constraints
//! `x' = R cos(theta) phi'`, `y' = R sin(theta) phi'` are `J q' = 0` with
//! `J = [[1, 0, 0, -R cos theta], [0, 1, 0, -R sin theta]]`.
//!
//! Outputs `z = (phi, theta)` (rad, rad), the rolling angle and the heading:
//! the two angles its motors drive, from which the path follows; `z' =
//! (phi', theta')` and `q' = H(q) z'` with
//! `H = [[R cos theta, 0], [R sin theta, 0], [0, 1], [1, 0]]` (no
//! singularity). Inputs `tau = (tau_roll, tau_steer)` (N m) about the axle
//! and about the vertical: `B = [[0, 0], [0, 0], [0, 1], [1, 0]]`, so
//! `H^T B = I` and Assumption 2 holds everywhere.
//!
//! `D = diag(m, m, I_steer, I_roll)` with the uniform disk's own moments,
//! derived from `m` and `R`: `I_roll = m R^2 / 2` about its axle and
//! `I_steer = m R^2 / 4` about its vertical diameter. `D` is constant, so
//! `C = 0`; `G = 0`, since the centre of mass stays at height `R` above the
//! plane (the potential `m g R` is constant; the ground's normal force
//! carries the weight and does no work). `lambda = (lambda_x, lambda_y)` (N)
//! is the ground's horizontal force on the disk at the contact, in the plane's
//! axes: `f = J^T lambda = (lambda_x, lambda_y, 0, -R (cos theta lambda_x +
//! sin theta lambda_y))`, the force and its torque about the axle.

use super::planar::{PlanarChaplygin, PlanarSizes};
use super::registry::plant_table;
use super::Terms;
use crate::error::Result;
use nalgebra::{Matrix2x4, Matrix4, Matrix4x2, Vector2, Vector4};

/// The disk: a uniform thin disk of radius `radius` and mass `m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollingDisk {
    /// Mass (kg).
    pub m: f64,
    /// Radius `R` (m).
    pub radius: f64,
}

impl RollingDisk {
    /// `(I_steer, I_roll)` (kg m^2): the uniform disk's moments about its
    /// vertical diameter, `m R^2 / 4`, and about its axle, `m R^2 / 2`.
    pub fn moments(&self) -> (f64, f64) {
        let mr2 = self.m * self.radius * self.radius;
        (0.25 * mr2, 0.5 * mr2)
    }
}

impl PlanarChaplygin<4, 2> for RollingDisk {
    const OUTPUTS: [usize; 2] = [3, 2];
    const OFF: &'static str = "slips";
    const NEEDS: &'static str = "x' = R cos(theta) phi', y' = R sin(theta) phi'";

    fn constraint(&self, s: f64, c: f64) -> Matrix2x4<f64> {
        let r = self.radius;
        Matrix2x4::new(1.0, 0.0, 0.0, -r * c, 0.0, 1.0, 0.0, -r * s)
    }

    #[inline(always)]
    fn reduction_into(
        &self,
        (s, c): (f64, f64),
        nu: &Vector2<f64>,
        out: &mut Terms<PlanarSizes<4, 2>>,
    ) -> Result<()> {
        let r = self.radius;
        let (i_steer, i_roll) = self.moments();
        // z = (phi, theta): the contact point moves with R phi' along the heading.
        out.w = Matrix4x2::new(r * c, 0.0, r * s, 0.0, 0.0, 1.0, 1.0, 0.0);
        // H' along the motion: d/dt (R cos theta, R sin theta) = R theta' (-sin, cos).
        out.w_dot = Matrix4x2::new(-r * s * nu[1], 0.0, r * c * nu[1], 0.0, 0.0, 0.0, 0.0, 0.0);
        out.d = Matrix4::from_diagonal(&Vector4::new(self.m, self.m, i_steer, i_roll));
        out.b = Matrix4x2::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0);
        out.j = self.constraint(s, c);
        Ok(())
    }
}

plant_table! {
    /// A vertical disk rolling without slipping on the plane (section
    /// III-B): q = [x, y, theta, phi] (contact point m, m; heading rad;
    /// rolling angle rad); outputs z = [phi, theta]; inputs: the rolling and
    /// steering torques (N m). D = diag(m, m, m R^2/4, m R^2/2) (a uniform
    /// disk), C = 0, G = 0. No `h`: the constraints are `J q' = 0` with `J =
    /// [[1, 0, 0, -R cos theta], [0, 1, 0, -R sin theta]]`, and `lambda` (N)
    /// is the ground's horizontal force on the disk at the contact, in the
    /// plane's x and y (`f = J^T lambda` on the disk; docs/conventions.md).
    #[plant(RollingDisk, holonomic = false)]
    pub struct RollingDiskTable {
        /// Mass (kg). Default 1.
        pub m: f64 = 1.0 => positive,
        /// Radius R (m); the moments of inertia follow from m and R. Default 0.3.
        pub radius: f64 = 0.3 => positive,
        /// Initial [x, y, theta, phi] (m, m, rad, rad). Default 0.
        pub q0: Vec<f64> = vec![0.0, 0.0, 0.0, 0.0],
        /// Initial velocities, rolling without slipping. Default 0.
        pub qdot0: Vec<f64> = vec![0.0, 0.0, 0.0, 0.0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Plant;

    #[test]
    fn h_spans_the_null_space_of_j_and_h_t_b_is_the_identity() {
        let disk = RollingDisk {
            m: 1.3,
            radius: 0.4,
        };
        let q = Vector4::new(0.3, -1.0, 0.6, 2.0);
        let nu = Vector2::new(0.7, -1.3);
        let terms = disk.evaluate(&q, &nu).unwrap();
        assert!((terms.j * terms.w).norm() < 1e-15);
        assert_eq!(terms.w.transpose() * terms.b, nalgebra::Matrix2::identity());
        let eps = 1e-6;
        let at = |q: Vector4<f64>| disk.evaluate(&q, &nu).unwrap().w;
        let w_dot = (at(q + terms.qdot * eps) - at(q - terms.qdot * eps)) / (2.0 * eps);
        assert!((w_dot - terms.w_dot).norm() < 1e-8);
    }
}
