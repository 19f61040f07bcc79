//! Parallel force/position control (Chiaverini and Sciavicco 1993): PD on
//! position plus PI on force, with gravity compensated by the controller's
//! model. The position loop acts along the surface, `u = G_m + W^+ f_t`,
//! `f_t = -K_t e - D_t e'`, and across it toward the model's surface, `K_n
//! phi + D_n phi'`; the force loop adds the PI law, `lambda_c = lambda_d -
//! K_lambda e_lambda - K_I int e_lambda + K_n phi + D_n phi'`, whose integral
//! action dominates along the normal: at rest `e_lambda -> 0` whatever the
//! position loop's normal part asks. The position loop's normal part is
//! [`super::task::normal_into`] toward the reference `(0, 0)`, the model's
//! surface at rest.

use super::ControlLaw;

/// Parallel force/position control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parallel;

impl ControlLaw for Parallel {}

#[cfg(test)]
mod tests {
    use crate::controller::law::task::{normal_into, tests::one_constraint};
    use nalgebra::Vector1;

    #[test]
    fn the_position_loop_pulls_toward_the_model_surface() {
        let g = one_constraint(200.0, 20.0, None);
        let mut out = Vector1::zeros();
        let (phi, phi_dot) = (Vector1::new(0.01), Vector1::new(-0.5));
        normal_into(&g, (&phi, &phi_dot), |_| (0.0, 0.0), &mut out);
        assert!((out[0] - (2.0 - 10.0)).abs() < 1e-12);
    }
}
