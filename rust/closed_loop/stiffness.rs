//! The stiffness monitor: whether the loop's feedback leaves the step within
//! the stability limit of what integrates the loop over it.
//!
//! Every law's feedback on the filtered error enters the reduced dynamics as
//! `D_W s' = -(K_W + G I) s + ...`, with `D_W = W^T D W`, `K_W = W^T K W`
//! (or the configured `K_z`) and `G` the robust term's gain in the boundary
//! layer (0 for PD and computed torque, whose model term carries no
//! feedback on `s`; docs/theory.md). Its fastest decay rate is the largest
//! generalized eigenvalue `lambda_max(K_W + G I, D_W)`, and an explicit
//! method of step `h` is stable on it while `h lambda_max(K_W + G I, D_W)`
//! stays below its limit on the negative real axis (docs/theory.md, "The
//! stiffness ratio"):
//!
//! - continuous mode, `h = dt`: RK4 2.785, explicit Euler 2, and
//!   semi-implicit Euler 2 (its velocity update, which the feedback acts on,
//!   is explicit Euler's);
//! - sampled mode, `h` = the control period: the zero-order hold applies
//!   `-(K_W + G I) s_k` over the whole period, forward Euler on that mode
//!   whatever integrates the plant, so the limit is 2. The plant's substeps
//!   run under a constant torque, in which the feedback does not appear:
//!   they are not checked.
//!
//! Each step is checked by one factorization of `D_W - (h / limit)(K_W + G
//! I)`; the ratio itself is computed only where it crosses (and where the
//! `stiffness` signal is recorded). The one implementation serves both
//! modes and both size paths, in a [`StiffnessWorkspace`].

use super::{ClosedLoop, Mode};
use crate::controller::{ControlLaw, StiffnessWorkspace};
use crate::dims::LoopAllocator;
use crate::integrator::Integrator;
use crate::plant::{Plant, Terms};
use crate::recorder::StiffnessCrossing;
use nalgebra::DefaultAllocator;
use nalgebra::Dim;

/// RK4's stability limit on the negative real axis: the root of
/// `1 + z + z^2/2 + z^3/6 + z^4/24 = 1` at `z = -2.785293563...`.
pub const RK4_LIMIT: f64 = 2.785_293_563_405_282;

/// The limit of explicit Euler, of semi-implicit Euler's velocity update and
/// of the zero-order hold.
pub const EULER_LIMIT: f64 = 2.0;

/// The stability limit on the negative real axis of what integrates a loop
/// of this mode over one step, and its name (a configuration's integrator,
/// or `"zero-order hold"`).
pub fn stability_limit(integrator: Integrator, mode: Mode) -> (f64, &'static str) {
    match (mode, integrator) {
        (Mode::Sampled { .. }, _) => (EULER_LIMIT, "zero-order hold"),
        (Mode::Continuous, Integrator::Rk4) => (RK4_LIMIT, "rk4"),
        (Mode::Continuous, Integrator::Euler) => (EULER_LIMIT, "euler"),
        (Mode::Continuous, Integrator::SemiImplicitEuler) => (EULER_LIMIT, "semi-implicit-euler"),
    }
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> ClosedLoop<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// The buffers of the monitor for this loop's plant.
    pub(crate) fn stiffness_workspace(&self) -> StiffnessWorkspace<N, R> {
        let d = self.plant.dims();
        StiffnessWorkspace::new(d.n, d.r)
    }

    /// The stiffness ratio `h lambda_max(K_W + G I, D_W)` at `terms` for the
    /// robust term's gain `gain` (0 for a law without one) and the loop's
    /// step `h` ([`ClosedLoop::step_len`]), dimensionless; NaN where `D_W`
    /// is not positive definite.
    pub fn stiffness_ratio(&self, terms: &Terms<N, M, R, C>, gain: f64) -> f64 {
        self.stiffness_ratio_with(terms, gain, &mut self.stiffness_workspace())
    }

    /// [`ClosedLoop::stiffness_ratio`] in the buffers of `ws`.
    pub(crate) fn stiffness_ratio_with(
        &self,
        terms: &Terms<N, M, R, C>,
        gain: f64,
        ws: &mut StiffnessWorkspace<N, R>,
    ) -> f64 {
        self.step_len() * self.controller.feedback_rate(terms, gain, ws)
    }

    /// The crossing at `(t, terms)` if the ratio there exceeds the limit, by
    /// a factorization of `D_W - (h / limit)(K_W + G I)` rather than its
    /// eigenvalues: the ratio is computed only where it crosses. `numerator`
    /// gives the robust term's `P` ([`crate::controller::Controller::gain_numerator`])
    /// for the advice, and is called only there.
    #[inline(always)]
    pub(crate) fn stiffness_check_with(
        &self,
        t: f64,
        terms: &Terms<N, M, R, C>,
        gain: f64,
        ws: &mut StiffnessWorkspace<N, R>,
        numerator: impl FnOnce() -> f64,
    ) -> Option<StiffnessCrossing> {
        let (limit, _) = stability_limit(self.integrator, self.mode);
        let c = self.step_len() / limit;
        // A gain that is not a number is no stiffness to report (the step's
        // own checks stop the run).
        if !(gain >= 0.0) || self.controller.feedback_within(terms, gain, c, ws) {
            return None;
        }
        self.crossing(t, terms, gain, ws, numerator)
    }

    /// The crossing found by [`ClosedLoop::stiffness_check_with`], with its
    /// advice; `None` where `D_W` is not positive definite (a broken plant).
    #[cold]
    #[inline(never)]
    fn crossing(
        &self,
        t: f64,
        terms: &Terms<N, M, R, C>,
        gain: f64,
        ws: &mut StiffnessWorkspace<N, R>,
        numerator: impl FnOnce() -> f64,
    ) -> Option<StiffnessCrossing> {
        let (limit, method) = stability_limit(self.integrator, self.mode);
        let step = self.step_len();
        let ratio = self.stiffness_ratio_with(terms, gain, ws);
        if !(ratio > limit) {
            return None;
        }
        let feedback_ratio = self.stiffness_ratio_with(terms, 0.0, ws);
        let robust = self.controller.law.reads_delta();
        let delta_floor = if robust && feedback_ratio < limit {
            // The largest gain the step holds here, by bisection on the
            // factorization (it holds at 0 and fails at `gain`).
            let c = step / limit;
            let (mut lo, mut hi) = (0.0, gain);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if !(mid > lo && mid < hi) {
                    break;
                }
                if self.controller.feedback_within(terms, mid, c, ws) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let p = numerator();
            if lo > 0.0 && p > 0.0 {
                p / lo
            } else {
                f64::NAN
            }
        } else {
            f64::NAN
        };
        Some(StiffnessCrossing {
            t,
            ratio,
            limit,
            method,
            step,
            stable_step: step * limit / ratio,
            feedback_ratio,
            delta_floor,
            unbounded: robust && gain > 0.0 && self.controller.delta.tends_to_zero(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The limit is where RK4's amplification on the real axis is 1.
    #[test]
    fn rk4_limit_is_where_its_amplification_is_one() {
        let r = |z: f64| 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
        let z = -RK4_LIMIT;
        assert!((r(z) - 1.0).abs() < 1e-14, "{}", r(z));
        assert!(r(z * (1.0 - 1e-9)) < 1.0 && r(z * (1.0 + 1e-9)) > 1.0);
    }
}
