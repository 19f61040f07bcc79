//! Parallel force/position control (Chiaverini and Sciavicco 1993): PD on
//! position plus PI on force, with gravity compensated by the controller's
//! model. The position loop acts along the surface, `u = G_m + W^+ f_t`,
//! `f_t = -K_t e - D_t e'`, and across it toward the model's surface, `K_n
//! phi + D_n phi'`; the force loop adds the PI law, `lambda_c = lambda_d -
//! K_lambda e_lambda - K_I int e_lambda + K_n phi + D_n phi'`, whose integral
//! action dominates along the normal: at rest `e_lambda -> 0` whatever the
//! position loop's normal part asks.

use super::task::TaskGains;
use super::ControlLaw;
use crate::dims::{Sizes, SizesAllocator};
use nalgebra::{DefaultAllocator, OVector};

/// Parallel force/position control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parallel;

impl ControlLaw for Parallel {}

impl Parallel {
    /// The position loop's part of the commanded force, `K_n phi + D_n
    /// phi'`, into `out` (the PI force law adds to it).
    #[inline(always)]
    pub fn position_force_into<S: Sizes>(
        &self,
        g: &TaskGains<S>,
        phi: &OVector<f64, S::C>,
        phi_dot: &OVector<f64, S::C>,
        out: &mut OVector<f64, S::C>,
    ) where
        DefaultAllocator: SizesAllocator<S>,
    {
        for a in 0..out.nrows() {
            out[a] = g.k_n[a] * phi[a] + g.d_n[a] * phi_dot[a];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::law::task::GivenGains;
    use crate::dims::Fixed;
    use nalgebra::{Const, Vector1};

    #[test]
    fn the_position_loop_pulls_toward_the_model_surface() {
        let given = GivenGains::<Fixed<2, 2, 1, 1, 1>> {
            k_t: None,
            d_t: None,
            k_n: Some(Vector1::new(200.0)),
            d_n: Some(Vector1::new(20.0)),
            m_a: None,
            d_a: None,
            k_a: None,
        };
        let g = TaskGains::new(10.0, 1.0, given, Const, Const);
        let mut out = Vector1::zeros();
        Parallel.position_force_into(&g, &Vector1::new(0.01), &Vector1::new(-0.5), &mut out);
        assert!((out[0] - (2.0 - 10.0)).abs() < 1e-12);
    }
}
