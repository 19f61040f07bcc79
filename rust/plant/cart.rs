//! A fully actuated cart on a horizontal rail in a vertical plane: `q = (x,
//! y, theta)` (its reference point on the rail and its heading), the rail
//! `h(q) = y = 0`, so `q1 = (x, theta)` is tracked and `lambda` is the rail's
//! normal force on the cart (N, positive upwards: the cart pressing down on
//! the rail with `lambda` newtons). Forces `f_x`, `f_y` (N) and a torque
//! (N m) act on it (`B = I`); its centre of mass is at the reference point.
//!
//! `D = diag(m, m, I)`, `C = 0`, `G = (0, m g, 0)`, `J = [0, 1, 0]`,
//! `L = [[1, 0], [0, 0], [0, 1]]`, `L' = 0`.

use super::registry::plant_table;
use super::{Base, ConstraintKind, Plant, Terms, INITIAL_STATE_TOL};
use crate::dims::{Dims, Fixed};
use crate::error::{Error, Num, Result};
use nalgebra::{Matrix1x3, Matrix3, Matrix3x2, Vector2, Vector3};

/// The cart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartOnRail {
    /// Mass (kg).
    pub m: f64,
    /// Moment of inertia about the reference point (kg m^2).
    pub inertia: f64,
    /// Gravitational acceleration (m/s^2), along -y.
    pub g: f64,
}

impl Plant<Fixed<3, 3, 2, 1, 2>> for CartOnRail {
    const KIND: ConstraintKind = ConstraintKind::Holonomic;

    fn dims(&self) -> Fixed<3, 3, 2, 1, 2> {
        Dims::fixed()
    }

    type Precomputed = ();

    type Data = ();

    fn data(&self) {}

    fn evaluate_into(
        &self,
        _: Base<'_, ()>,
        q1: &Vector2<f64>,
        nu: &Vector2<f64>,
        _: &mut (),
        out: &mut Terms<Fixed<3, 3, 2, 1, 2>>,
    ) -> Result<()> {
        *out = Terms {
            q: Vector3::new(q1[0], 0.0, q1[1]),
            qdot: Vector3::new(nu[0], 0.0, nu[1]),
            d: Matrix3::from_diagonal(&Vector3::new(self.m, self.m, self.inertia)),
            c: Matrix3::zeros(),
            g: Vector3::new(0.0, self.m * self.g, 0.0),
            b: Matrix3::identity(),
            j: Matrix1x3::new(0.0, 1.0, 0.0),
            w: Matrix3x2::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
            w_dot: Matrix3x2::zeros(),
            y: *q1,
            nu: *nu,
        };
        Ok(())
    }

    fn measure(
        &self,
        q: &Vector3<f64>,
        qdot: &Vector3<f64>,
    ) -> Result<(Vector2<f64>, Vector2<f64>)> {
        Ok((Vector2::new(q[0], q[2]), Vector2::new(qdot[0], qdot[2])))
    }

    fn reduce(
        &self,
        q: &Vector3<f64>,
        qdot: &Vector3<f64>,
    ) -> Result<(Vector2<f64>, Vector2<f64>)> {
        if !(q[1].abs() <= INITIAL_STATE_TOL) {
            return Err(Error::config(
                "plant.q0",
                format!("is off the rail: y = {} (needs 0)", Num(q[1])),
            ));
        }
        if !(qdot[1].abs() <= INITIAL_STATE_TOL) {
            return Err(Error::config(
                "plant.qdot0",
                format!("leaves the rail: y' = {} (needs 0)", Num(qdot[1])),
            ));
        }
        self.measure(q, qdot)
    }

    fn residual(&self, terms: &Terms<Fixed<3, 3, 2, 1, 2>>, _: &mut Self::Data) -> Result<f64> {
        Ok(terms.q[1].abs() + terms.qdot[1].abs())
    }
}

plant_table! {
    /// A fully actuated cart on a horizontal rail (y = 0) in a vertical
    /// plane: q = [x, y, theta] (m, m, rad); the rail h(q) = y holds y at 0,
    /// so q1 = [x, theta] is tracked and lambda is the rail's normal force
    /// on the cart (N, positive upwards); inputs: forces f_x, f_y (N) and a
    /// torque (N m), B = I.
    #[plant(CartOnRail, holonomic = true)]
    pub struct CartOnRailTable {
        /// Mass (kg). Default 2.
        pub m: f64 = 2.0 => positive,
        /// Moment of inertia about the reference point (kg m^2). Default 0.5.
        pub inertia: f64 = 0.5 => positive,
        /// Gravitational acceleration (m/s^2), along -y. Default 9.8.
        pub g: f64 = 9.8 => finite,
        /// Initial [x, y, theta] (m, m, rad), on the rail (y = 0). Default 0.
        pub q0: Vec<f64> = vec![0.0, 0.0, 0.0],
        /// Initial velocities, along the rail (y' = 0). Default 0.
        pub qdot0: Vec<f64> = vec![0.0, 0.0, 0.0],
    }
}
