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
//! `stiffness` signal is recorded). After the first crossing every step is
//! still watched, so that the advice (the stable step, the floor on `delta`)
//! holds at every state the run reached, not only at the first crossing's. The one implementation serves both
//! modes and both size paths, in a [`StiffnessWorkspace`].

use super::{ClosedLoop, Mode};
use crate::controller::{ControlLaw, ControllerWorkspace, Estimates, StiffnessWorkspace};
use crate::dims::{Sizes, SizesAllocator};
use crate::integrator::Integrator;
use crate::plant::{Plant, Terms};
use crate::recorder::StiffnessCrossing;
use nalgebra::DefaultAllocator;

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

impl<Pl, S: Sizes> ClosedLoop<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The stiffness ratio `h lambda_max(K_W + G I, D_W)` at `terms` for the
    /// robust term's gain `gain` (0 for a law without one) and the loop's
    /// step `h` ([`ClosedLoop::step_len`]), dimensionless; NaN where `D_W`
    /// is not positive definite. In the buffers of `ws`.
    pub(crate) fn stiffness_ratio(
        &self,
        terms: &Terms<S>,
        gain: f64,
        ws: &mut StiffnessWorkspace<S>,
    ) -> f64 {
        self.step_len() * self.controller.feedback_rate(terms, gain, ws)
    }

    /// Watches the state at `(t, terms)` (estimates `c_hat`, the robust
    /// term's gain `gain`) for the run whose crossing so far is `seen`, in
    /// the buffers of `ctl`: until there is one, whether `D_W - (h /
    /// limit)(K_W + G I)` still factors (the ratio itself is computed only
    /// where it does not); after, what the later states need
    /// ([`ClosedLoop::stiffness_track`]), so that the advice holds at every
    /// state the run reaches. The robust term's `P` for the advice is
    /// computed only at a crossing and at the steps after it.
    #[inline(always)]
    pub(super) fn stiffness_watch(
        &self,
        seen: &mut Option<StiffnessCrossing>,
        t: f64,
        terms: &Terms<S>,
        (c_hat, gain): (&Estimates, f64),
        ctl: &mut ControllerWorkspace<S>,
    ) {
        let parts = (&ctl.nu_r, &ctl.nu_r_dot, &ctl.gram[0], &mut ctl.law);
        let numerator = || self.controller.gain_numerator_in(terms, c_hat, parts);
        let ws = &mut ctl.stiff;
        match seen {
            None => {
                let (limit, _) = stability_limit(self.integrator, self.mode);
                let c = self.step_len() / limit;
                // A gain that is not a number is no stiffness to report (the
                // step's own checks stop the run).
                if gain >= 0.0 && !self.controller.feedback_within(terms, gain, c, ws) {
                    *seen = self.crossing(t, terms, gain, ws, numerator);
                }
            }
            Some(c) => self.stiffness_track(c, t, terms, gain, ws, numerator),
        }
    }

    /// The crossing found by [`ClosedLoop::stiffness_watch`], with its
    /// advice; `None` where `D_W` is not positive definite (a broken plant).
    #[cold]
    #[inline(never)]
    fn crossing(
        &self,
        t: f64,
        terms: &Terms<S>,
        gain: f64,
        ws: &mut StiffnessWorkspace<S>,
        numerator: impl FnOnce() -> f64,
    ) -> Option<StiffnessCrossing> {
        let (limit, method) = stability_limit(self.integrator, self.mode);
        let step = self.step_len();
        let ratio = self.stiffness_ratio(terms, gain, ws);
        if !(ratio > limit) {
            return None;
        }
        let feedback_ratio = self.stiffness_ratio(terms, 0.0, ws);
        let robust = self.controller.law.reads_delta();
        let p = if robust { numerator() } else { 0.0 };
        let delta_floor = if robust && feedback_ratio < limit {
            self.floor_at(terms, gain, ws, p)
        } else {
            f64::NAN
        };
        let bound = self.gain_bound(t, gain, p);
        let stepped = if bound > gain {
            self.stiffness_ratio(terms, bound, ws).max(ratio)
        } else {
            ratio
        };
        Some(StiffnessCrossing {
            t,
            ratio,
            limit,
            method,
            step,
            stable_step: step * limit / stepped,
            feedback_ratio,
            delta_floor,
            unbounded: robust && gain > 0.0 && self.controller.delta.tends_to_zero(),
            worst_ratio: ratio,
            worst_t: t,
        })
    }

    /// After the run's first crossing `c`, the state at `(t, terms)`: a ratio
    /// above `c.worst_ratio` becomes the run's largest; a ratio with the
    /// robust gain at its bound `P / delta` above the stable step's sets the
    /// stable step; where the ratio crosses, a linear feedback alone above
    /// `c.feedback_ratio` becomes the largest, and a floor on `delta` above
    /// `c.delta_floor` that this state needs becomes the run's floor. Each
    /// question is one factorization; eigenvalues and the bisection are
    /// computed only where the answer changes.
    #[cold]
    #[inline(never)]
    fn stiffness_track(
        &self,
        c: &mut StiffnessCrossing,
        t: f64,
        terms: &Terms<S>,
        gain: f64,
        ws: &mut StiffnessWorkspace<S>,
        numerator: impl FnOnce() -> f64,
    ) {
        if !(gain >= 0.0) {
            return;
        }
        let step = self.step_len();
        if !self
            .controller
            .feedback_within(terms, gain, step / c.worst_ratio, ws)
        {
            let ratio = self.stiffness_ratio(terms, gain, ws);
            if ratio > c.worst_ratio {
                c.worst_ratio = ratio;
                c.worst_t = t;
            }
        }
        let robust = self.controller.law.reads_delta();
        let p = if robust { numerator() } else { 0.0 };
        // The step is asked of the gain's bound P / delta, which a finer
        // step's smaller ||s|| approaches at the same state.
        let bound = self.gain_bound(t, gain, p);
        let stepped = step * c.limit / c.stable_step;
        if !self
            .controller
            .feedback_within(terms, bound, step / stepped, ws)
        {
            let ratio = self.stiffness_ratio(terms, bound, ws);
            if ratio > stepped {
                c.stable_step = step * c.limit / ratio;
            }
        }
        // The floor is asked of the states whose ratio crosses: elsewhere
        // the gain under a floor is no larger than the one that held.
        if self
            .controller
            .feedback_within(terms, gain, step / c.limit, ws)
        {
            return;
        }
        let larger_feedback = if c.feedback_ratio > 0.0 {
            !self
                .controller
                .feedback_within(terms, 0.0, step / c.feedback_ratio, ws)
        } else {
            true
        };
        if larger_feedback {
            let feedback_ratio = self.stiffness_ratio(terms, 0.0, ws);
            if feedback_ratio > c.feedback_ratio {
                c.feedback_ratio = feedback_ratio;
            }
        }
        if !robust || !(c.feedback_ratio < c.limit) {
            c.delta_floor = f64::NAN;
            return;
        }
        // The gain under the run's floor so far: at most P / floor, and no
        // more than the gain without it.
        let held = c.delta_floor.is_finite()
            && self.controller.feedback_within(
                terms,
                gain.min(p / c.delta_floor),
                step / c.limit,
                ws,
            );
        if !held {
            let floor = self.floor_at(terms, gain, ws, p);
            if floor > c.delta_floor || c.delta_floor.is_nan() {
                c.delta_floor = floor;
            }
        }
    }

    /// The robust term's gain at `t` with `||s|| = 0`, its largest over `s`:
    /// `P / delta(t)` for the robust term's `P` (`p`), at least `gain` (and
    /// `gain` where `delta(t)` is not positive or `P` not a number).
    fn gain_bound(&self, t: f64, gain: f64, p: f64) -> f64 {
        let delta = self.controller.delta.at(t);
        let bound = p / delta;
        if delta > 0.0 && bound.is_finite() && bound > gain {
            bound
        } else {
            gain
        }
    }

    /// The least floor on `delta` that holds the ratio within the limit at
    /// `terms`, where the gain `gain` crosses and the linear feedback alone
    /// does not: `P / G*`, with `G*` the largest gain the step holds there
    /// (by bisection on the factorization: it holds at 0 and fails at
    /// `gain`) and `p` the robust term's `P`; NaN where none is found.
    fn floor_at(&self, terms: &Terms<S>, gain: f64, ws: &mut StiffnessWorkspace<S>, p: f64) -> f64 {
        let (limit, _) = stability_limit(self.integrator, self.mode);
        let c = self.step_len() / limit;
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
        if lo > 0.0 && p > 0.0 {
            p / lo
        } else {
            f64::NAN
        }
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
