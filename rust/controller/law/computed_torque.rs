//! Computed torque: `u = D (W nu_r' + W' nu) + C q' + G - K W s`, exact
//! model cancellation (the disturbance is not known to it), a baseline.

use super::{ControlLaw, LawInputs, LawTerms};
use crate::controller::workspace::LawWorkspace;
use crate::dims::TermsAllocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U5};

/// The computed-torque baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ComputedTorque;

impl ControlLaw for ComputedTorque {
    /// The model term `D (W nu_r' + W' nu) + C q' + G`, product by product
    /// in the buffers.
    #[inline(always)]
    fn terms_into<N: Dim, M: Dim, R: Dim, C: Dim>(
        &self,
        at: &LawInputs<'_, N, M, R, C>,
        ws: &mut LawWorkspace<N, M, R, C>,
    ) -> LawTerms
    where
        DefaultAllocator: TermsAllocator<N, M, R, C>,
    {
        let t = at.terms;
        let [wa, wdnu, dacc, cq] = &mut ws.full;
        t.w.mul_to(at.nu_r_dot, wa);
        t.w_dot.mul_to(&t.nu, wdnu);
        *wa += &*wdnu;
        t.d.mul_to(wa, dacc);
        t.c.mul_to(&t.qdot, cq);
        for i in 0..ws.model.nrows() {
            ws.model[i] = dacc[i] + cq[i] + t.g[i];
        }
        LawTerms {
            robust_gain: None,
            c_hat_rate: OVector::<f64, U5>::zeros(),
        }
    }

    fn writes_model(&self) -> bool {
        true
    }
}
