//! What a run records at one instant, and where a step hands it.

use crate::controller::ControllerState;
use crate::dims::{Sizes, SizesAllocator};
use crate::error::Result;
use crate::recorder::{Record, Row};
use crate::reference::RefSample;
use nalgebra::{DefaultAllocator, OVector};

/// Everything recorded at one instant; a signal the loop does not record
/// ([`super::ClosedLoop::signals`]) is NaN.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Time (s).
    pub t: f64,
    /// `q`.
    pub q: OVector<f64, S::N>,
    /// `q'`.
    pub qdot: OVector<f64, S::N>,
    /// `q''` from (1).
    pub qddot: OVector<f64, S::N>,
    /// Torque applied from this instant on.
    pub tau: OVector<f64, S::M>,
    /// Exact constraint force multiplier under `tau`.
    pub lam: OVector<f64, S::C>,
    /// The force the controller read: `lambda(t-)` under the torque held
    /// before this instant (sampled mode); `lam` in continuous mode.
    pub lam_sensed: OVector<f64, S::C>,
    /// Reference at this instant.
    pub reference: RefSample<S::R, S::C>,
    /// Tracking error `e`.
    pub e: OVector<f64, S::R>,
    /// Filtered error `s`.
    pub s: OVector<f64, S::R>,
    /// Controller state at this instant.
    pub ctrl: ControllerState<S>,
    /// Lyapunov function.
    pub v: f64,
    /// Constraint residual.
    pub residual: f64,
    /// `delta(t)` of the law.
    pub delta: f64,
    /// The rate `nu` at this instant: Theorems 1 and 2 for the robust laws
    /// and the baselines, 3 and 4 for the adaptive laws
    /// ([`crate::controller::Controller::rate_bound`]).
    pub nu: f64,
    /// `delta_bar(t)` ([`crate::controller::Controller::delta_bar`]; NaN where unknown).
    pub delta_bar: f64,
    /// `h lambda_max(K_W + G I, D_W)` ([`super::ClosedLoop::stiffness_ratio`]).
    pub stiffness: f64,
}

impl<S: Sizes> Sample<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    pub(crate) fn push_to(&self, rec: &mut Record) -> Result<()> {
        let e_lam = &self.lam - &self.reference.lambda;
        self.push_row(rec, &e_lam)
    }

    /// Appends the sample to `rec`, with `e_lam = lambda - lambda_d`.
    #[inline(always)]
    fn push_row(&self, rec: &mut Record, e_lam: &OVector<f64, S::C>) -> Result<()> {
        rec.push(Row {
            t: self.t,
            q: self.q.as_slice(),
            qdot: self.qdot.as_slice(),
            qddot: self.qddot.as_slice(),
            tau: self.tau.as_slice(),
            lam: self.lam.as_slice(),
            e_lam: e_lam.as_slice(),
            e_lam_int: self.ctrl.e_int.as_slice(),
            lam_sensed: self.lam_sensed.as_slice(),
            desired: self.reference.y.as_slice(),
            e: self.e.as_slice(),
            s: self.s.as_slice(),
            c_hat: &self.ctrl.c_hat.bounds(),
            v: self.v,
            residual: self.residual,
            delta: self.delta,
            nu: self.nu,
            delta_bar: self.delta_bar,
            stiffness: self.stiffness,
        })
    }
}

impl<S: Sizes> Sample<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// A sample of the sizes `d` under a law of `estimates` estimates, every
    /// number zero: a buffer to build samples in.
    pub(crate) fn zeros(d: &S, estimates: usize) -> Self {
        macro_rules! z {
            ($d:expr) => {
                OVector::zeros_generic($d, nalgebra::U1)
            };
        }
        Sample {
            t: 0.0,
            q: z!(d.n()),
            qdot: z!(d.n()),
            qddot: z!(d.n()),
            tau: z!(d.m()),
            lam: z!(d.c()),
            lam_sensed: z!(d.c()),
            reference: RefSample::zeros(d.r(), d.c()),
            e: z!(d.r()),
            s: z!(d.r()),
            ctrl: ControllerState::zeros(d.c(), estimates),
            v: 0.0,
            residual: 0.0,
            delta: 0.0,
            nu: 0.0,
            delta_bar: 0.0,
            stiffness: 0.0,
        }
    }
}

/// Where a step hands the sample of the instant it starts from, without
/// allocating: a record appends it (computing `lambda - lambda_d` into
/// `e_lam`, a buffer of `C`), an `Option` holds a copy (what a caller asks
/// for by value). A trait rather than a closure so that the push is inlined
/// into the loop (closures cannot be marked so).
pub(crate) trait SampleSink<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    fn take_with(self, s: &Sample<S>, e_lam: &mut OVector<f64, S::C>) -> Result<()>;
}

impl<S: Sizes> SampleSink<S> for &mut Record
where
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    fn take_with(self, s: &Sample<S>, e_lam: &mut OVector<f64, S::C>) -> Result<()> {
        for i in 0..e_lam.nrows() {
            e_lam[i] = s.lam[i] - s.reference.lambda[i];
        }
        s.push_row(self, e_lam)
    }
}

impl<S: Sizes> SampleSink<S> for &mut Option<Sample<S>>
where
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    fn take_with(self, s: &Sample<S>, _: &mut OVector<f64, S::C>) -> Result<()> {
        *self = Some(s.clone());
        Ok(())
    }
}
