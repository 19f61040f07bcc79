//! The robust laws (7) (holonomic) and (14) (nonholonomic): the robust term
//! `r = G s` of gain `G = Phi^2 / (|s| Phi + delta)` with `Phi = sum_i c_i
//! Phi_i` from known bounds `c1..c5` of Property 2 (Theorems 1 and 2).

use super::{ControlLaw, RobustInputs};
use crate::controller::bounds;

/// The robust law with its bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robust {
    /// `[c1, c2, c3, c4, c5]` of Property 2 (c1 in kg m^2, c2, c3 in kg m^2/s
    /// per unit velocity, c4, c5 in N m).
    pub bounds: [f64; 5],
}

impl ControlLaw for Robust {
    fn reads_delta(&self) -> bool {
        true
    }

    #[inline(always)]
    fn robust_terms(&self, at: &RobustInputs<'_>, _c_hat_rate: &mut [f64]) -> Option<f64> {
        let total: f64 = (0..5).map(|i| self.bounds[i] * at.phi[i]).sum();
        Some(bounds::weight(at.norm_s, total, at.delta))
    }

    /// `Phi^2`: `G = Phi^2 / (|s| Phi + delta) <= Phi^2 / delta`.
    fn gain_numerator(&self, phi: [f64; 5], _c_hat: &[f64]) -> f64 {
        let total: f64 = (0..5).map(|i| self.bounds[i] * phi[i]).sum();
        total * total
    }

    /// Theorems 1 and 2: `delta_bar = delta(t)`.
    fn delta_bar(&self, delta: f64, _sigma: f64) -> f64 {
        delta
    }
}
