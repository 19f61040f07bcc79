//! The control laws, one file each behind [`ControlLaw`]: what a law adds to
//! the motion command `u = -K W s - W^+ r` (its robust term `r`, or a model
//! term), how its estimates adapt, and the terms of its Lyapunov function and
//! theorem. The sliding variable `s`, the reference velocity `nu_r` and the
//! bounding functions are shared ([`super::Controller::motion_into`],
//! [`super::bounds`]), as sections III and IV of the paper share them.

mod adaptive;
mod admittance;
mod computed_torque;
mod hybrid;
mod impedance;
mod parallel;
mod pd;
mod robust;
pub mod task;

pub use adaptive::Adaptive;
pub use admittance::Admittance;
pub use computed_torque::ComputedTorque;
pub use hybrid::Hybrid;
pub use impedance::Impedance;
pub use parallel::Parallel;
pub use pd::Pd;
pub use robust::Robust;
pub use task::{GivenGains, TaskGains};

/// How many bounds Property 2 gives, `c1..c5`: the most estimates a law can
/// adapt, one per bound.
pub const BOUNDS: usize = 5;

/// The estimates `c_hat` a law adapts, as many as [`ControlLaw::estimates`]
/// says (the adaptive laws all five bounds', the others none). They are held
/// inline, with room for [`BOUNDS`], so that a controller's state is copied
/// without a heap and its by-value forms (the standalone controller's
/// update, a test's evaluation) allocate nothing; the room past the law's
/// count stays zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimates {
    values: [f64; BOUNDS],
    len: usize,
}

impl Estimates {
    /// `len` estimates (at most [`BOUNDS`]), every one zero.
    pub fn zeros(len: usize) -> Self {
        Estimates {
            values: [0.0; BOUNDS],
            len: len.min(BOUNDS),
        }
    }

    /// The estimates `values` (the first [`BOUNDS`] of them).
    pub fn from_slice(values: &[f64]) -> Self {
        let mut out = Estimates::zeros(values.len());
        let len = out.len;
        out.values[..len].copy_from_slice(&values[..len]);
        out
    }

    /// How many there are.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the law adapts none.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The estimates.
    #[inline(always)]
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }

    /// The estimates, to write.
    #[inline(always)]
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.values[..self.len]
    }

    /// The estimates of the five bounds `c1..c5`, zero for a bound the law
    /// does not estimate: what a record, a host and the bindings read.
    #[inline(always)]
    pub fn bounds(&self) -> &[f64; BOUNDS] {
        &self.values
    }

    /// `self = x + h * rate`, estimate by estimate.
    #[inline(always)]
    pub fn set_scaled(&mut self, x: &Self, h: f64, rate: &Self) {
        // All five of the adaptive laws' in a loop of constant length
        // (unrolled), where one of `len` is not.
        if self.len == BOUNDS {
            for i in 0..BOUNDS {
                self.values[i] = x.values[i] + rate.values[i] * h;
            }
        } else {
            for i in 0..self.len {
                self.values[i] = x.values[i] + rate.values[i] * h;
            }
        }
    }

    /// `self += h * rate`, estimate by estimate.
    #[inline(always)]
    pub fn add_scaled(&mut self, h: f64, rate: &Self) {
        // As in `set_scaled`.
        if self.len == BOUNDS {
            for i in 0..BOUNDS {
                self.values[i] += rate.values[i] * h;
            }
        } else {
            for i in 0..self.len {
                self.values[i] += rate.values[i] * h;
            }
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
    /// The estimates `c_hat`, as many as the law adapts
    /// ([`ControlLaw::estimates`]).
    pub c_hat: &'a [f64],
}

/// A control law of the paper or a baseline. The motion command they share
/// is [`super::Controller::motion_into`]'s; a law adds to it its robust term
/// from the bounding functions, or (computed torque) a model term
/// ([`ComputedTorque::model_into`]).
pub trait ControlLaw {
    /// How many estimates `c_hat` the law adapts: the length of its state
    /// `c_hat` and of its rate; 0 by default.
    fn estimates(&self) -> usize {
        0
    }

    /// Whether the law reads `sigma(t)`: whether it adapts any estimate.
    fn adapts(&self) -> bool {
        self.estimates() > 0
    }

    /// Whether the law reads `delta(t)` and the bounding functions (the
    /// robust and adaptive laws; the baselines do not, and their steps do
    /// not evaluate them).
    fn reads_delta(&self) -> bool {
        false
    }

    /// The law's robust term and adaptation at one instant: the gain `G`
    /// of the robust term `r = G s` in reduced coordinates (`u -= W^+ r`),
    /// `Phi^2 / (|s| Phi + delta)` for (7)/(14), `sum_i c_hat_i Phi_i^2 /
    /// (|s| Phi_i + delta)` for (15)/(20), and `d/dt c_hat` written into
    /// `c_hat_rate` (as long as `at.c_hat`). `None` (the default) for a law
    /// without a robust term.
    fn robust_terms(&self, at: &RobustInputs<'_>, c_hat_rate: &mut [f64]) -> Option<f64> {
        let _ = (at, c_hat_rate);
        None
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
    fn estimates_energy(&self, c_hat: &[f64]) -> f64 {
        let _ = c_hat;
        0.0
    }

    /// `P` with the robust term's gain `G <= P / delta` whatever `|s|` is,
    /// from the bounding functions `phi` and the estimates `c_hat`: what
    /// bounds `G` as `delta(t) -> 0` (0 for a law without a robust term, the
    /// default).
    fn gain_numerator(&self, phi: [f64; 5], c_hat: &[f64]) -> f64 {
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
    /// Impedance control (Hogan 1985).
    Impedance(Impedance),
    /// Admittance control (ros2_controllers' structure).
    Admittance(Admittance),
    /// Hybrid position/force control (Raibert and Craig 1981, Khatib 1987).
    Hybrid(Hybrid),
    /// Parallel force/position control (Chiaverini and Sciavicco 1993).
    Parallel(Parallel),
}

impl Law {
    /// Whether the law reads a model of the plant (`D`, `C q'`, `G`, the
    /// surface's `phi`): computed torque and the classical contact laws. The
    /// paper's laws and PD read none, only bounds or their estimates.
    pub fn reads_model(&self) -> bool {
        !matches!(self, Law::Robust(_) | Law::Adaptive(_) | Law::Pd(_))
    }

    /// Whether the law acts in the task space of the surface, with the gains
    /// of [`TaskGains`]: impedance, admittance, hybrid and parallel control.
    pub fn in_task_space(&self) -> bool {
        matches!(
            self,
            Law::Impedance(_) | Law::Admittance(_) | Law::Hybrid(_) | Law::Parallel(_)
        )
    }

    /// Whether the commanded force holds the PI force law
    /// ([`crate::controller::ForcePi`]): every law but impedance and
    /// admittance control (whose force error reaches the command only
    /// through the admittance's states).
    pub fn reads_force(&self) -> bool {
        !matches!(self, Law::Impedance(_) | Law::Admittance(_))
    }

    /// Whether the law's tangential motion is computed torque with the
    /// model (hybrid and admittance control).
    pub fn computes_torque_along(&self) -> bool {
        matches!(self, Law::Hybrid(_) | Law::Admittance(_))
    }
}

/// Calls the same method on whichever law `$law` is.
macro_rules! each_law {
    ($law:expr, $l:ident => $body:expr) => {
        match $law {
            Law::Robust($l) => $body,
            Law::Adaptive($l) => $body,
            Law::ComputedTorque($l) => $body,
            Law::Pd($l) => $body,
            Law::Impedance($l) => $body,
            Law::Admittance($l) => $body,
            Law::Hybrid($l) => $body,
            Law::Parallel($l) => $body,
        }
    };
}

impl ControlLaw for Law {
    fn estimates(&self) -> usize {
        each_law!(self, l => l.estimates())
    }

    fn adapts(&self) -> bool {
        each_law!(self, l => l.adapts())
    }

    fn reads_delta(&self) -> bool {
        each_law!(self, l => l.reads_delta())
    }

    #[inline(always)]
    fn robust_terms(&self, at: &RobustInputs<'_>, c_hat_rate: &mut [f64]) -> Option<f64> {
        each_law!(self, l => l.robust_terms(at, c_hat_rate))
    }

    fn rate_bound(&self, gain: f64, inertia: f64, sigma: f64) -> f64 {
        each_law!(self, l => l.rate_bound(gain, inertia, sigma))
    }

    fn delta_bar(&self, delta: f64, sigma: f64) -> f64 {
        each_law!(self, l => l.delta_bar(delta, sigma))
    }

    fn estimates_energy(&self, c_hat: &[f64]) -> f64 {
        each_law!(self, l => l.estimates_energy(c_hat))
    }

    fn gain_numerator(&self, phi: [f64; 5], c_hat: &[f64]) -> f64 {
        each_law!(self, l => l.gain_numerator(phi, c_hat))
    }
}
