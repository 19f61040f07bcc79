//! Impedance control (Hogan 1985) on the surface: a stiffness and a damping
//! along it, on the output error `e`, and across it, on the constraint value
//! `phi` of the controller's model, with gravity compensated by the model:
//! `u = G_m + W^+ f_t`, `f_t = -K_t e - D_t e'`, and the commanded force
//! `lambda_c = K_n (phi - phi_d) + D_n phi'` from the set point `phi_d =
//! -lambda_d / K_n` inside the surface. That is `lambda_d + K_n phi + D_n
//! phi'`, the force feedforward with the set point on the surface: the two
//! forms are one command. No force is measured.

use super::task::TaskGains;
use super::ControlLaw;
use crate::dims::{Sizes, SizesAllocator};
use nalgebra::{DefaultAllocator, OVector};

/// Impedance control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Impedance;

impl ControlLaw for Impedance {}

impl Impedance {
    /// The commanded force from the model's `phi`, `phi'` and the desired
    /// force `lambda_d`, into `out`.
    #[inline(always)]
    pub fn force_into<S: Sizes>(
        &self,
        g: &TaskGains<S>,
        phi: &OVector<f64, S::C>,
        phi_dot: &OVector<f64, S::C>,
        lambda_d: &OVector<f64, S::C>,
        out: &mut OVector<f64, S::C>,
    ) where
        DefaultAllocator: SizesAllocator<S>,
    {
        for a in 0..out.nrows() {
            let phi_d = -lambda_d[a] / g.k_n[a];
            out[a] = g.k_n[a] * (phi[a] - phi_d) + g.d_n[a] * phi_dot[a];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::law::task::GivenGains;
    use crate::dims::Fixed;
    use nalgebra::{Const, Vector1};

    fn gains() -> TaskGains<Fixed<2, 2, 1, 1, 1>> {
        let given = GivenGains {
            k_t: None,
            d_t: None,
            k_n: Some(Vector1::new(400.0)),
            d_n: Some(Vector1::new(30.0)),
            m_a: None,
            d_a: None,
            k_a: None,
        };
        TaskGains::new(10.0, 1.0, given, Const, Const)
    }

    /// On the surface at rest the command is the desired force; off it, the
    /// spring's `K_n phi` and the damper's `D_n phi'` more.
    #[test]
    fn the_set_point_inside_the_surface_commands_the_desired_force() {
        let g = gains();
        let lambda_d = Vector1::new(10.0);
        {
            let law = Impedance;
            let mut out = Vector1::zeros();
            law.force_into(
                &g,
                &Vector1::zeros(),
                &Vector1::zeros(),
                &lambda_d,
                &mut out,
            );
            assert!((out[0] - 10.0).abs() < 1e-12);
            law.force_into(
                &g,
                &Vector1::new(0.003),
                &Vector1::new(0.1),
                &lambda_d,
                &mut out,
            );
            assert!((out[0] - (10.0 + 400.0 * 0.003 + 30.0 * 0.1)).abs() < 1e-12);
        }
    }
}
