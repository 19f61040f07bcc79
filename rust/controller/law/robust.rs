//! The robust laws (7) (holonomic) and (14) (nonholonomic): the robust term
//! `r = G s` of gain `G = Phi^2 / (|s| Phi + delta)` with `Phi = sum_i c_i
//! Phi_i` from known bounds `c1..c5` of Property 2 (Theorems 1 and 2).

use super::{ControlLaw, LawInputs, LawTerms};
use crate::controller::bounds;
use crate::controller::workspace::LawWorkspace;
use crate::dims::TermsAllocator;
use crate::linalg::norm;
use nalgebra::{DefaultAllocator, Dim, OVector, U5};

/// The robust law with its bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robust {
    /// `[c1, c2, c3, c4, c5]` of Property 2 (c1 in kg m^2, c2, c3 in kg m^2/s
    /// per unit velocity, c4, c5 in N m).
    pub bounds: [f64; 5],
}

impl Robust {
    /// The terms from the bounding functions `phi` at `at`.
    #[inline(always)]
    fn terms_of_bounds<N: Dim, M: Dim, R: Dim, C: Dim>(
        &self,
        at: &LawInputs<'_, N, M, R, C>,
        phi: [f64; 5],
    ) -> LawTerms
    where
        DefaultAllocator: TermsAllocator<N, M, R, C>,
    {
        let total: f64 = (0..5).map(|i| self.bounds[i] * phi[i]).sum();
        LawTerms {
            robust_gain: Some(bounds::weight(norm(at.s), total, at.delta)),
            c_hat_rate: OVector::<f64, U5>::zeros(),
        }
    }
}

impl ControlLaw for Robust {
    fn reads_delta(&self) -> bool {
        true
    }

    #[inline(always)]
    fn terms_into<N: Dim, M: Dim, R: Dim, C: Dim>(
        &self,
        at: &LawInputs<'_, N, M, R, C>,
        ws: &mut LawWorkspace<N, M, R, C>,
    ) -> LawTerms
    where
        DefaultAllocator: TermsAllocator<N, M, R, C>,
    {
        let phi =
            bounds::bounding_functions_into(at.terms, at.nu_r, at.nu_r_dot, at.orthonormal, ws);
        self.terms_of_bounds(at, phi)
    }

    /// `Phi^2`: `G = Phi^2 / (|s| Phi + delta) <= Phi^2 / delta`.
    fn gain_numerator(&self, phi: [f64; 5], _c_hat: &OVector<f64, U5>) -> f64 {
        let total: f64 = (0..5).map(|i| self.bounds[i] * phi[i]).sum();
        total * total
    }

    /// Theorems 1 and 2: `delta_bar = delta(t)`.
    fn delta_bar(&self, delta: f64, _sigma: f64) -> f64 {
        delta
    }
}
