//! Impedance control (Hogan 1985) on the surface: a stiffness and a damping
//! along it, on the output error `e`, and across it, on the constraint value
//! `phi` of the controller's model, with gravity compensated by the model:
//! `u = G_m + W^+ f_t`, `f_t = -K_t e - D_t e'`, and the commanded force
//! `lambda_c = K_n (phi - phi_d) + D_n phi'` from the set point `phi_d =
//! -lambda_d / K_n` inside the surface. That is `lambda_d + K_n phi + D_n
//! phi'`, the force feedforward with the set point on the surface: the two
//! forms are one command. No force is measured.

use super::ControlLaw;

/// Impedance control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Impedance;

impl ControlLaw for Impedance {}

impl Impedance {
    /// The normal reference `(phi_d, phi_d')` of a constraint with the gain
    /// `k_n` and the desired force `lambda_d` (N): the set point `phi_d =
    /// -lambda_d / K_n` inside the surface, at rest, for
    /// [`super::task::normal_into`].
    #[inline(always)]
    pub fn set_point(k_n: f64, lambda_d: f64) -> (f64, f64) {
        (-lambda_d / k_n, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::law::task::{normal_into, tests::one_constraint};
    use nalgebra::Vector1;

    /// On the surface at rest the command is the desired force; off it, the
    /// spring's `K_n phi` and the damper's `D_n phi'` more.
    #[test]
    fn the_set_point_inside_the_surface_commands_the_desired_force() {
        let g = one_constraint(400.0, 30.0, None);
        let set_point = |a| Impedance::set_point(g.k_n[a], 10.0);
        let mut out = Vector1::zeros();
        let zero = Vector1::zeros();
        normal_into(&g, (&zero, &zero), set_point, &mut out);
        assert!((out[0] - 10.0).abs() < 1e-12);
        let (phi, phi_dot) = (Vector1::new(0.003), Vector1::new(0.1));
        normal_into(&g, (&phi, &phi_dot), set_point, &mut out);
        assert!((out[0] - (10.0 + 400.0 * 0.003 + 30.0 * 0.1)).abs() < 1e-12);
    }
}
