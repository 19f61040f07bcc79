//! `u = -K W s`: the robust law (7) without its robust term, a baseline.

use super::{ControlLaw, LawInputs, LawTerms};
use crate::controller::workspace::LawWorkspace;
use crate::dims::TermsAllocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U5};

/// The PD baseline: nothing beyond `-K W s`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pd;

impl ControlLaw for Pd {
    #[inline(always)]
    fn terms_into<N: Dim, M: Dim, R: Dim, C: Dim>(
        &self,
        _: &LawInputs<'_, N, M, R, C>,
        _: &mut LawWorkspace<N, M, R, C>,
    ) -> LawTerms
    where
        DefaultAllocator: TermsAllocator<N, M, R, C>,
    {
        LawTerms {
            robust_gain: None,
            c_hat_rate: OVector::<f64, U5>::zeros(),
        }
    }
}
