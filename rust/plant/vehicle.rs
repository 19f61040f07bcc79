//! Nonholonomic vehicles on the plane, both Chaplygin systems the paper
//! names: the wheeled trolley of section V-B and the knife edge.
//!
//! Both have `q = [x, y, theta]`, `D = diag(m, m, I)`, `C = 0`, `G = 0`, one
//! velocity constraint, and outputs `z = [one coordinate, theta]` with
//! `q' = H(q) z'`. `H` carries `tan theta` (or `tan phi`), so the reduction
//! breaks down where the heading is perpendicular to the tracked
//! coordinate; there `evaluate` fails with a singular-matrix error.

use super::planar::{PlanarChaplygin, PlanarSizes};
use super::registry::plant_table;
use super::Terms;
use crate::error::{Error, Num, Result};
use nalgebra::{Matrix1x3, Matrix3, Matrix3x2, Vector1, Vector2, Vector3};

/// `|cos theta|` below which `H` is taken as singular.
pub const HEADING_TOL: f64 = 1e-3;

/// The rigid trolley of section V-B, after its reference [3]:
/// `m x'' = lambda cos theta - (tau1 + tau2) sin theta / P`,
/// `m y'' = lambda sin theta + (tau1 + tau2) cos theta / P`,
/// `I theta'' = L (tau1 - tau2) / P`; constraint `x' cos theta + y' sin theta = 0`,
/// outputs `z = [y, theta]`, `H = [[-tan theta, 0], [1, 0], [0, 1]]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trolley {
    /// Mass (kg); paper: 0.5.
    pub m: f64,
    /// Moment of inertia about the vertical axis (kg m^2); paper: 0.5.
    pub inertia: f64,
    /// Wheel radius `P` (m); paper: 1.
    pub wheel_radius: f64,
    /// Half the distance between the wheels `L` (m); paper: 1.
    pub half_width: f64,
}

/// A knife edge in point contact with the plane: it moves only along its
/// heading `phi`, pushed by a force `u1` along the heading and turned by a
/// torque `u2`. Constraint `x' sin phi - y' cos phi = 0`, outputs
/// `z = [x, phi]`, `H = [[1, 0], [tan phi, 0], [0, 1]]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnifeEdge {
    /// Mass (kg).
    pub m: f64,
    /// Moment of inertia about the contact point (kg m^2).
    pub inertia: f64,
}

/// `(sin, cos)` of the heading, checked against the singular `cos = 0`.
fn heading((s, c): (f64, f64), t_name: &'static str) -> Result<(f64, f64)> {
    if c.abs() < HEADING_TOL {
        return Err(Error::Singular {
            matrix: t_name,
            t: f64::NAN,
        });
    }
    Ok((s, c))
}

/// Whether `matrix` names a heading at which a vehicle's outputs make `H`
/// singular: a configuration of the chosen outputs (Section III-B), which a
/// reference can drive the vehicle into whatever the step, unlike the
/// singular matrices a diverging state meets.
pub fn heading_singularity(matrix: &str) -> bool {
    matrix == Trolley::SINGULAR || matrix == KnifeEdge::SINGULAR
}

/// What distinguishes one planar vehicle from another: its inputs, its
/// constraint and its choice of outputs; [`PlanarChaplygin`] (and so
/// [`super::Plant`]) is implemented once for all of them.
pub trait PlanarVehicle: Clone + Send + Sync {
    /// The name of `H^T B` where the heading makes `H` singular.
    const SINGULAR: &'static str;
    /// Which planar coordinate is tracked with the heading: 0 (x) or 1 (y).
    const TRACKED: usize;
    /// The other planar coordinate moves with `SIGN * tan(heading)` times the
    /// tracked one (the constraint's sign: -1 for the trolley, +1 for the knife edge).
    const SIGN: f64;
    /// `(m, I)`: mass (kg) and moment of inertia (kg m^2).
    fn mass(&self) -> (f64, f64);
    /// `B(q)` from `(sin, cos)` of the heading.
    fn input(&self, s: f64, c: f64) -> Matrix3x2<f64>;
    /// `J(q)` from `(sin, cos)` of the heading.
    fn constraint(s: f64, c: f64) -> Matrix1x3<f64>;
    /// The constraint `J q' = 0`, in words.
    const NEEDS: &'static str;
}

impl PlanarVehicle for Trolley {
    const SINGULAR: &'static str = "H^T B (tan theta at theta = +-pi/2)";
    const TRACKED: usize = 1;
    const SIGN: f64 = -1.0;
    const NEEDS: &'static str = "x' cos(theta) + y' sin(theta) = 0";

    fn mass(&self) -> (f64, f64) {
        (self.m, self.inertia)
    }

    fn input(&self, s: f64, c: f64) -> Matrix3x2<f64> {
        let (p, l) = (self.wheel_radius, self.half_width);
        Matrix3x2::new(-s / p, -s / p, c / p, c / p, l / p, -l / p)
    }

    fn constraint(s: f64, c: f64) -> Matrix1x3<f64> {
        Matrix1x3::new(c, s, 0.0)
    }
}

impl PlanarVehicle for KnifeEdge {
    const SINGULAR: &'static str = "H^T B (tan phi at phi = +-pi/2)";
    const TRACKED: usize = 0;
    const SIGN: f64 = 1.0;
    const NEEDS: &'static str = "x' sin(phi) - y' cos(phi) = 0";

    fn mass(&self) -> (f64, f64) {
        (self.m, self.inertia)
    }

    fn input(&self, s: f64, c: f64) -> Matrix3x2<f64> {
        Matrix3x2::new(c, 0.0, s, 0.0, 0.0, 1.0)
    }

    fn constraint(s: f64, c: f64) -> Matrix1x3<f64> {
        Matrix1x3::new(s, -c, 0.0)
    }
}

impl<V: PlanarVehicle> PlanarChaplygin<3, 1> for V {
    const OUTPUTS: [usize; 2] = [V::TRACKED, 2];
    const OFF: &'static str = "is off the constraint";
    const NEEDS: &'static str = V::NEEDS;

    fn constraint(&self, s: f64, c: f64) -> Matrix1x3<f64> {
        V::constraint(s, c)
    }

    #[inline(always)]
    fn reduction_into(
        &self,
        sc: (f64, f64),
        nu: &Vector2<f64>,
        out: &mut Terms<PlanarSizes<3, 1>>,
    ) -> Result<()> {
        let (s, c) = heading(sc, V::SINGULAR)?;
        // H: the tracked coordinate moves with z'_1, the other with
        // SIGN tan(heading) z'_1, the heading with z'_2.
        let other = 1 - V::TRACKED;
        let mut w = Matrix3x2::zeros();
        w[(V::TRACKED, 0)] = 1.0;
        w[(other, 0)] = V::SIGN * s / c;
        w[(2, 1)] = 1.0;
        // d/dt tan(heading) = heading' / cos^2(heading)
        let mut w_dot = Matrix3x2::zeros();
        w_dot[(other, 0)] = V::SIGN * nu[1] / (c * c);
        let (m, i) = self.mass();
        out.d = Matrix3::from_diagonal(&Vector3::new(m, m, i));
        out.b = self.input(s, c);
        out.j = V::constraint(s, c);
        out.w = w;
        out.w_dot = w_dot;
        Ok(())
    }

    /// The closed form of the operational-space solve: `D = diag(m, m, I)` is
    /// constant and `C = G = 0`, so `D^-1` is two reciprocals and `J D^-1
    /// J^T` a scalar; only the entry `(other, 0)` of `W'` is not zero.
    /// Masses, inertias and gains more than 1e8 apart take the elimination.
    #[inline(always)]
    fn closed_form_motion(
        &self,
        terms: &Terms<PlanarSizes<3, 1>>,
        f: &Vector3<f64>,
        feed: &Vector1<f64>,
    ) -> Option<Option<(Vector2<f64>, Vector1<f64>)>> {
        let (m, i) = self.mass();
        let other = 1 - V::TRACKED;
        // Numbers far apart in scale go to the elimination, whose relative
        // pivot test says where the system is singular to working precision.
        let w = terms.w[(other, 0)].abs().max(1.0);
        let (lo, hi) = (m.min(i).min(feed[0]), (m * w).max(i).max(feed[0]));
        if !(hi <= lo * 1e8) {
            return None;
        }
        let (inv_m, inv_i) = (1.0 / m, 1.0 / i);
        let mut x = [f[0] * inv_m, f[1] * inv_m];
        x[other] = (f[other] - m * (terms.w_dot[(other, 0)] * terms.nu[0])) * inv_m;
        let (j0, j1) = (terms.j[(0, 0)], terms.j[(0, 1)]);
        let s = (j0 * j0 + j1 * j1) * inv_m * feed[0];
        if !(s.abs() > 0.0) {
            return Some(None);
        }
        let lam = -(j0 * x[0] + j1 * x[1]) / s;
        let g = lam * feed[0] * inv_m;
        let nu_dot = Vector2::new(x[V::TRACKED] + [j0, j1][V::TRACKED] * g, f[2] * inv_i);
        Some(Some((nu_dot, Vector1::new(lam))))
    }

    fn check_start(&self, q: &Vector3<f64>) -> Result<()> {
        if q[2].cos().abs() < HEADING_TOL {
            return Err(Error::config(
                "plant.q0",
                format!(
                    "heading {} is where H (tan) is singular; start away from +-pi/2",
                    Num(q[2])
                ),
            ));
        }
        Ok(())
    }
}

plant_table! {
    /// The paper's wheeled trolley (section V-B): q = [x, y, theta], it
    /// cannot slide sideways; outputs z = [y, theta]; torques tau1, tau2 of
    /// the two wheel motors. Nonholonomic: no force control. No `h`: the
    /// constraint is `J q' = 0` with `J = [cos theta, sin theta, 0]`, and
    /// `lambda` (N) is the ground's sideways force on the trolley, `lambda
    /// (cos theta, sin theta)` (`f = J^T lambda` on the trolley;
    /// docs/conventions.md).
    #[plant(Trolley, holonomic = false)]
    pub struct TrolleyTable {
        /// Mass (kg). Default 0.5.
        pub m: f64 = 0.5 => positive,
        /// Moment of inertia about the vertical axis (kg m^2). Default 0.5.
        pub inertia: f64 = 0.5 => positive,
        /// Wheel radius P (m). Default 1.
        pub wheel_radius: f64 = 1.0 => positive,
        /// Half the distance between the wheels, L (m). Default 1.
        pub half_width: f64 = 1.0 => positive,
        /// Initial [x, y, theta] (m, m, rad). Default [0, 4, 0.785].
        pub q0: Vec<f64> = vec![0.0, 4.0, 0.785],
        /// Initial velocities, on the constraint. Default 0.
        pub qdot0: Vec<f64> = vec![0.0, 0.0, 0.0],
    }
}

plant_table! {
    /// A knife edge on the plane: q = [x, y, phi], it moves only along its
    /// heading; outputs z = [x, phi]; inputs: a force along the heading (N)
    /// and a torque (N m). No `h`: the constraint is `J q' = 0` with `J =
    /// [sin phi, -cos phi, 0]`, and `lambda` (N) is the plane's sideways
    /// force on the edge, `lambda (sin phi, -cos phi)` (`f = J^T lambda` on
    /// the edge; docs/conventions.md).
    #[plant(KnifeEdge, holonomic = false)]
    pub struct KnifeEdgeTable {
        /// Mass (kg). Default 1.
        pub m: f64 = 1.0 => positive,
        /// Moment of inertia about the contact point (kg m^2). Default 0.2.
        pub inertia: f64 = 0.2 => positive,
        /// Initial [x, y, phi] (m, m, rad). Default [0, 0, 0.3].
        pub q0: Vec<f64> = vec![0.0, 0.0, 0.3],
        /// Initial velocities, on the constraint. Default 0.
        pub qdot0: Vec<f64> = vec![0.0, 0.0, 0.0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Plant;

    fn trolley() -> Trolley {
        Trolley {
            m: 0.5,
            inertia: 0.5,
            wheel_radius: 1.0,
            half_width: 1.0,
        }
    }

    #[test]
    fn h_spans_the_null_space_of_j_and_w_dot_is_the_derivative() {
        let q = Vector3::new(0.3, -1.0, 0.6);
        let nu = Vector2::new(0.7, -1.3);
        for terms in [
            trolley().evaluate(&q, &nu).unwrap(),
            KnifeEdge {
                m: 1.0,
                inertia: 0.2,
            }
            .evaluate(&q, &nu)
            .unwrap(),
        ] {
            assert!((terms.j * terms.w).norm() < 1e-15);
            let eps = 1e-6;
            let qp = q + terms.qdot * eps;
            let qm = q - terms.qdot * eps;
            let wp = trolley_or_knife_w(&terms, &qp);
            let wm = trolley_or_knife_w(&terms, &qm);
            assert!(((wp - wm) / (2.0 * eps) - terms.w_dot).norm() < 1e-7);
        }
    }

    fn trolley_or_knife_w(terms: &Terms<PlanarSizes<3, 1>>, q: &Vector3<f64>) -> Matrix3x2<f64> {
        let tan = q[2].tan();
        if terms.w[(0, 0)] == 1.0 {
            Matrix3x2::new(1.0, 0.0, tan, 0.0, 0.0, 1.0)
        } else {
            Matrix3x2::new(-tan, 0.0, 1.0, 0.0, 0.0, 1.0)
        }
    }

    #[test]
    fn singular_heading_is_an_error() {
        let q = Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let err = trolley().evaluate(&q, &Vector2::zeros()).unwrap_err();
        assert!(matches!(err, Error::Singular { .. }), "{err}");
    }
}
