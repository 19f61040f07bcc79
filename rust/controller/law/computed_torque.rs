//! Computed torque: `u = D (W nu_r' + W' nu) + C q' + G - K W s`, exact
//! model cancellation (the disturbance is not known to it), a baseline.

use super::ControlLaw;
use crate::controller::workspace::LawWorkspace;
use crate::dims::{Sizes, SizesAllocator};
use crate::plant::Terms;
use nalgebra::{DefaultAllocator, OVector};

/// The computed-torque baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ComputedTorque;

impl ControlLaw for ComputedTorque {}

impl ComputedTorque {
    /// The model term `D (W nu_r' + W' nu) + C q' + G` at `terms` for the
    /// reference velocity's rate `nu_r_dot`, product by product into
    /// `ws.model`.
    #[inline(always)]
    pub fn model_into<S: Sizes>(
        &self,
        t: &Terms<S>,
        nu_r_dot: &OVector<f64, S::R>,
        ws: &mut LawWorkspace<S>,
    ) where
        DefaultAllocator: SizesAllocator<S>,
    {
        let [wa, wdnu, dacc, cq] = &mut ws.full;
        t.w.mul_to(nu_r_dot, wa);
        t.w_dot.mul_to(&t.nu, wdnu);
        *wa += &*wdnu;
        t.d.mul_to(wa, dacc);
        t.c.mul_to(&t.qdot, cq);
        for i in 0..ws.model.nrows() {
            ws.model[i] = dacc[i] + cq[i] + t.g[i];
        }
    }
}
