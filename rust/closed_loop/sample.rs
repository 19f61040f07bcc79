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
    /// The sample as a view of its own numbers.
    #[inline(always)]
    pub(crate) fn view(&self) -> SampleView<'_, S> {
        SampleView {
            t: self.t,
            q: &self.q,
            qdot: &self.qdot,
            tau: &self.tau,
            lam: &self.lam,
            lam_sensed: &self.lam_sensed,
            reference: &self.reference,
            e: &self.e,
            s: &self.s,
            ctrl: &self.ctrl,
            derived: Derived {
                qddot: &self.qddot,
                v: self.v,
                residual: self.residual,
                delta: self.delta,
                nu: self.nu,
                delta_bar: self.delta_bar,
                stiffness: self.stiffness,
            },
        }
    }

    #[inline(always)]
    pub(crate) fn push_to(&self, rec: &mut Record) -> Result<()> {
        let view = self.view();
        let e_lam = &self.lam - &self.reference.lambda;
        view.push_row(rec, &e_lam)
    }
}

/// What a sample computes beyond the values its step holds anyway: `q''`
/// (in a buffer of the step's) and the scalar signals, NaN where not recorded.
pub(crate) struct Derived<'a, S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    pub(crate) qddot: &'a OVector<f64, S::N>,
    pub(crate) v: f64,
    pub(crate) residual: f64,
    pub(crate) delta: f64,
    pub(crate) nu: f64,
    pub(crate) delta_bar: f64,
    pub(crate) stiffness: f64,
}

impl<'a, S: Sizes> Derived<'a, S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Nothing computed: `qddot` (NaN) and every scalar NaN.
    #[inline(always)]
    pub(crate) fn none(qddot: &'a OVector<f64, S::N>) -> Self {
        Derived {
            qddot,
            v: f64::NAN,
            residual: f64::NAN,
            delta: f64::NAN,
            nu: f64::NAN,
            delta_bar: f64::NAN,
            stiffness: f64::NAN,
        }
    }
}

/// One instant's sample as views of the numbers a step holds: handed to a
/// record, it is written there without first being copied into a
/// [`Sample`]. The fields are [`Sample`]'s.
pub(crate) struct SampleView<'a, S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    pub(crate) t: f64,
    pub(crate) q: &'a OVector<f64, S::N>,
    pub(crate) qdot: &'a OVector<f64, S::N>,
    pub(crate) tau: &'a OVector<f64, S::M>,
    pub(crate) lam: &'a OVector<f64, S::C>,
    pub(crate) lam_sensed: &'a OVector<f64, S::C>,
    pub(crate) reference: &'a RefSample<S::R, S::C>,
    pub(crate) e: &'a OVector<f64, S::R>,
    pub(crate) s: &'a OVector<f64, S::R>,
    pub(crate) ctrl: &'a ControllerState<S>,
    pub(crate) derived: Derived<'a, S>,
}

impl<S: Sizes> SampleView<'_, S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The sample these numbers make, as a value of its own.
    pub(crate) fn to_sample(&self) -> Sample<S> {
        let d = &self.derived;
        Sample {
            t: self.t,
            q: self.q.clone(),
            qdot: self.qdot.clone(),
            qddot: d.qddot.clone(),
            tau: self.tau.clone(),
            lam: self.lam.clone(),
            lam_sensed: self.lam_sensed.clone(),
            reference: self.reference.clone(),
            e: self.e.clone(),
            s: self.s.clone(),
            ctrl: self.ctrl.clone(),
            v: d.v,
            residual: d.residual,
            delta: d.delta,
            nu: d.nu,
            delta_bar: d.delta_bar,
            stiffness: d.stiffness,
        }
    }

    /// Appends the sample to `rec`, with `e_lam = lambda - lambda_d`.
    #[inline(always)]
    fn push_row(&self, rec: &mut Record, e_lam: &OVector<f64, S::C>) -> Result<()> {
        let d = &self.derived;
        rec.push(Row {
            t: self.t,
            q: self.q.as_slice(),
            qdot: self.qdot.as_slice(),
            qddot: d.qddot.as_slice(),
            tau: self.tau.as_slice(),
            lam: self.lam.as_slice(),
            e_lam: e_lam.as_slice(),
            e_lam_int: self.ctrl.e_int.as_slice(),
            lam_sensed: self.lam_sensed.as_slice(),
            desired: self.reference.y.as_slice(),
            e: self.e.as_slice(),
            s: self.s.as_slice(),
            c_hat: self.ctrl.c_hat.bounds(),
            v: d.v,
            residual: d.residual,
            delta: d.delta,
            nu: d.nu,
            delta_bar: d.delta_bar,
            stiffness: d.stiffness,
        })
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
    fn take_with(self, s: SampleView<'_, S>, e_lam: &mut OVector<f64, S::C>) -> Result<()>;
}

impl<S: Sizes> SampleSink<S> for &mut Record
where
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    fn take_with(self, s: SampleView<'_, S>, e_lam: &mut OVector<f64, S::C>) -> Result<()> {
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
    fn take_with(self, s: SampleView<'_, S>, _: &mut OVector<f64, S::C>) -> Result<()> {
        *self = Some(s.to_sample());
        Ok(())
    }
}
