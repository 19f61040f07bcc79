//! The stiffness monitor: whether the robust term's gain leaves the step
//! within the stability limit of what integrates the loop over it.
//!
//! In the boundary layer the robust term is a gain, `r = G s`, and it enters
//! the reduced dynamics as `D_W nu' = -G s + ...` with `D_W = W^T D W` and
//! `ds/dnu = I`: a decay rate of up to `G / lambda_min(D_W)`. An explicit
//! method of step `h` is stable on that mode while `G h / lambda_min(D_W)`
//! stays below its limit on the negative real axis (docs/theory.md, "The
//! stiffness ratio"):
//!
//! - continuous mode, `h = dt`: RK4 2.785, explicit Euler 2, and
//!   semi-implicit Euler 2 (its velocity update, which the robust term acts
//!   on, is explicit Euler's);
//! - sampled mode, `h` = the control period: the zero-order hold applies
//!   `-G s_k` over the whole period, `s_{k+1} = (1 - G T / lambda_min) s_k`
//!   on that mode, forward Euler whatever integrates the plant, so the limit
//!   is 2. The plant's substeps run under a constant torque, in which `G`
//!   does not appear: they are not checked.

use super::{ClosedLoop, Mode};
use crate::dims::LoopAllocator;
use crate::integrator::Integrator;
use crate::linalg::{eigenvalues_above, sym_eigenvalues};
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
    /// `G h / lambda_min(W^T D W)` at `terms` for the robust gain `gain` and
    /// the loop's step `h` ([`ClosedLoop::step_len`]); 0 for a law without
    /// a robust term.
    pub fn stiffness_ratio(&self, terms: &Terms<N, M, R, C>, gain: f64) -> f64 {
        if gain == 0.0 {
            return 0.0;
        }
        let dw = terms.w.transpose() * &terms.d * &terms.w;
        gain * self.step_len() / sym_eigenvalues(&dw)[0]
    }

    /// The crossing at `(t, terms)` if the ratio there exceeds the limit, by
    /// a factorization of `D_W - (G h / limit) I` rather than its
    /// eigenvalues: the ratio is computed only where it crosses.
    #[inline(always)]
    pub(crate) fn stiffness_check(
        &self,
        t: f64,
        terms: &Terms<N, M, R, C>,
        gain: f64,
    ) -> Option<StiffnessCrossing> {
        if !(gain > 0.0) {
            return None;
        }
        let (limit, method) = stability_limit(self.integrator, self.mode);
        let step = self.step_len();
        let dw = terms.w.transpose() * &terms.d * &terms.w;
        if eigenvalues_above(&dw, gain * step / limit) {
            return None;
        }
        crossing(t, self.stiffness_ratio(terms, gain), (limit, method), step)
    }
}

#[cold]
#[inline(never)]
pub(super) fn crossing(
    t: f64,
    ratio: f64,
    (limit, method): (f64, &'static str),
    step: f64,
) -> Option<StiffnessCrossing> {
    // An indefinite D_W (a broken plant) is no stiffness to report.
    (ratio > limit).then_some(StiffnessCrossing {
        t,
        ratio,
        limit,
        method,
        step,
        stable_step: step * limit / ratio,
    })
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
