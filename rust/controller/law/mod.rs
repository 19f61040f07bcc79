//! The control laws, one file each behind [`ControlLaw`]: what a law adds to
//! the motion command `u = -K W s - W^+ r` (its robust term `r`, or a model
//! term), how its estimates adapt, and the terms of its Lyapunov function and
//! theorem. The sliding variable `s`, the reference velocity `nu_r` and the
//! bounding functions are shared ([`super::Controller::motion_into`],
//! [`super::bounds`]), as sections III and IV of the paper share them.

mod adaptive;
mod computed_torque;
mod pd;
mod robust;

pub use adaptive::Adaptive;
pub use computed_torque::ComputedTorque;
pub use pd::Pd;
pub use robust::Robust;

use nalgebra::{OVector, U5};

/// What a law's robust term and adaptation add to the motion command.
pub struct LawTerms {
    /// The gain `G` of the robust term `r = G s` in reduced coordinates
    /// (`u -= W^+ r`): `Phi^2 / (|s| Phi + delta)` for (7)/(14), `sum_i c_hat_i
    /// Phi_i^2 / (|s| Phi_i + delta)` for (15)/(20); `None` for a law without one.
    pub robust_gain: Option<f64>,
    /// `d/dt c_hat` (zero for the laws that do not adapt).
    pub c_hat_rate: OVector<f64, U5>,
}

impl LawTerms {
    /// No robust term, no adaptation: the baselines'.
    pub fn none() -> Self {
        LawTerms {
            robust_gain: None,
            c_hat_rate: OVector::<f64, U5>::zeros(),
        }
    }
}

/// What a law's robust term reads at one instant.
pub struct RobustInputs<'a> {
    /// The bounding functions `Phi_1..Phi_5` ([`super::bounds`]).
    pub phi: [f64; 5],
    /// `|s|`.
    pub norm_s: f64,
    /// `delta(t)`.
    pub delta: f64,
    /// `sigma(t)` (NaN for a law that does not adapt).
    pub sigma: f64,
    /// The estimates `c_hat`.
    pub c_hat: &'a OVector<f64, U5>,
}

/// A control law of the paper or a baseline. The motion command they share
/// is [`super::Controller::motion_into`]'s; a law adds to it its robust term
/// from the bounding functions, or (computed torque) a model term
/// ([`ComputedTorque::model_into`]).
pub trait ControlLaw {
    /// Whether the law reads `sigma(t)` (the adaptive laws).
    fn adapts(&self) -> bool {
        false
    }

    /// Whether the law reads `delta(t)` and the bounding functions (the
    /// robust and adaptive laws; the baselines do not, and their steps do
    /// not evaluate them).
    fn reads_delta(&self) -> bool {
        false
    }

    /// The law's robust term and adaptation at one instant; none by default.
    fn robust_terms(&self, at: &RobustInputs<'_>) -> LawTerms {
        let _ = at;
        LawTerms::none()
    }

    /// The rate `nu` of the law's theorem from `lambda_min(W^T K W)` and
    /// `lambda_max(W^T D W)` at `sigma(t)`: Theorems 1 and 2 by default.
    fn rate_bound(&self, gain: f64, inertia: f64, sigma: f64) -> f64 {
        let _ = sigma;
        gain / inertia
    }

    /// `delta_bar(t)` of `V' <= -nu V + delta_bar` at `delta(t)`, `sigma(t)`;
    /// NaN where no bound is known (the default).
    fn delta_bar(&self, delta: f64, sigma: f64) -> f64 {
        let _ = (delta, sigma);
        f64::NAN
    }

    /// The part of the Lyapunov function beyond `s^T D_W s / 2` (the
    /// estimates' for the adaptive laws; zero by default).
    fn estimates_energy(&self, c_hat: &OVector<f64, U5>) -> f64 {
        let _ = c_hat;
        0.0
    }

    /// `P` with the robust term's gain `G <= P / delta` whatever `|s|` is,
    /// from the bounding functions `phi` and the estimates `c_hat`: what
    /// bounds `G` as `delta(t) -> 0` (0 for a law without a robust term, the
    /// default).
    fn gain_numerator(&self, phi: [f64; 5], c_hat: &OVector<f64, U5>) -> f64 {
        let _ = (phi, c_hat);
        0.0
    }
}

/// Which control law, each one of the files of this module.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    /// (7) or (14) with known bounds.
    Robust(Robust),
    /// (15)-(16) or (20)-(21): the bounds estimated on line.
    Adaptive(Adaptive),
    /// Exact model cancellation (a baseline).
    ComputedTorque(ComputedTorque),
    /// (7) without its robust term (a baseline).
    Pd(Pd),
}

/// Calls the same method on whichever law `$law` is.
macro_rules! each_law {
    ($law:expr, $l:ident => $body:expr) => {
        match $law {
            Law::Robust($l) => $body,
            Law::Adaptive($l) => $body,
            Law::ComputedTorque($l) => $body,
            Law::Pd($l) => $body,
        }
    };
}

impl ControlLaw for Law {
    fn adapts(&self) -> bool {
        each_law!(self, l => l.adapts())
    }

    fn reads_delta(&self) -> bool {
        each_law!(self, l => l.reads_delta())
    }

    #[inline(always)]
    fn robust_terms(&self, at: &RobustInputs<'_>) -> LawTerms {
        each_law!(self, l => l.robust_terms(at))
    }

    fn rate_bound(&self, gain: f64, inertia: f64, sigma: f64) -> f64 {
        each_law!(self, l => l.rate_bound(gain, inertia, sigma))
    }

    fn delta_bar(&self, delta: f64, sigma: f64) -> f64 {
        each_law!(self, l => l.delta_bar(delta, sigma))
    }

    fn estimates_energy(&self, c_hat: &OVector<f64, U5>) -> f64 {
        each_law!(self, l => l.estimates_energy(c_hat))
    }

    fn gain_numerator(&self, phi: [f64; 5], c_hat: &OVector<f64, U5>) -> f64 {
        each_law!(self, l => l.gain_numerator(phi, c_hat))
    }
}
