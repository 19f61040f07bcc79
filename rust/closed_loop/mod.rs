//! The closed loop: plant, controller, reference and disturbance, run in
//! one of two modes.
//!
//! - continuous ([`continuous_mode`]): the controller is part of the differential
//!   equation; the ideal force sensor makes `tau -> lambda -> tau` algebraic,
//!   and the loop solves it exactly (it is linear in `lambda`);
//! - sampled ([`sampled_mode`]): at `t_k` the controller reads `q_k`, `q'_k` and
//!   `lambda(t_k-)` (the force under the torque held over the previous
//!   period; zero torque before the start), holds `tau_k` for one period
//!   while the plant advances by substeps, and its own states advance by
//!   forward Euler over the period.
//!
//! [`Run`] steps either and records [`Sample`]s; [`checks`] holds what a run
//! checks as it goes, [`stiffness`] whether the step suits the loop's feedback. Time is always `k * step` from an integer count.

mod checks;
mod continuous_mode;
mod in_place;
mod limits;
mod run;
mod sample;
mod sampled_mode;
mod state;
mod stiffness;

pub use continuous_mode::StageOutput;
pub use limits::LIMIT_TOL;
pub use run::Run;
pub use sample::Sample;
pub use state::LoopState;
pub use stiffness::{stability_limit, EULER_LIMIT, RK4_LIMIT};

use crate::controller::{Controller, MotionCommand};
use crate::dims::LoopAllocator;
use crate::disturbance::Disturbance;
use crate::error::{Error, Result};
use crate::integrator::Integrator;
use crate::plant::{ConstraintKind, Plant, Terms};
use crate::recorder::{Signal, Signals};
use crate::reference::RefSample;
use nalgebra::{DefaultAllocator, Dim, OVector};
use sample::Actuation;
use state::count;

/// How the controller meets the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The controller inside the differential equation.
    Continuous,
    /// Zero-order hold at the control period, `substeps` plant steps of `dt`
    /// per period.
    Sampled {
        /// Plant steps per control period (>= 1).
        substeps: usize,
    },
}

/// A plant under a controller, with its reference and disturbance.
#[derive(Clone, Debug)]
pub struct ClosedLoop<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>
where
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// The plant.
    pub plant: Pl,
    /// The controller.
    pub controller: Controller<N, R, C>,
    /// The reference.
    pub reference: crate::reference::Reference<R, C>,
    /// The disturbance `d(t)` of (1).
    pub disturbance: Disturbance<N>,
    /// The integrator.
    pub integrator: Integrator,
    /// Integration step (continuous) or plant substep (sampled), s.
    pub dt: f64,
    /// The loop mode.
    pub mode: Mode,
    /// A run stops as diverged when any state component exceeds this in
    /// magnitude; default 1e6.
    pub max_state: f64,
    /// The signals a run records; default all. Those left out are not
    /// computed either (`V`, `residual` and `nu` cost the most).
    pub signals: Signals,
    /// `M` and `P` appear only in the plant's type.
    pub(crate) _dims: std::marker::PhantomData<(M, P)>,
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> ClosedLoop<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// Checks that the sizes fit the constraint kind.
    pub fn check_sizes(&self) -> Result<()> {
        let d = self.plant.dims().sizes();
        let ok = d.r + d.c == d.n
            && match Pl::KIND {
                ConstraintKind::Holonomic => d.m == d.n && self.controller.force.is_some(),
                ConstraintKind::Nonholonomic => d.m == d.r && self.controller.force.is_none(),
            };
        if ok {
            Ok(())
        } else {
            Err(Error::config(
                "plant",
                format!(
                    "inconsistent sizes n = {}, m = {}, n - l = {}, l = {} for a {:?} plant",
                    d.n,
                    d.m,
                    d.r,
                    d.c,
                    Pl::KIND
                ),
            ))
        }
    }

    /// Time step of one `Run::step` (s): `dt`, or the control period.
    pub fn step_len(&self) -> f64 {
        match self.mode {
            Mode::Continuous => self.dt,
            Mode::Sampled { substeps } => self.dt * count(substeps as u64),
        }
    }

    /// `(nu', lambda)` under the generalized force `bt0` (before the
    /// disturbance), at time `t`.
    #[inline(always)]
    fn accelerations(
        &self,
        terms: &Terms<N, M, R, C>,
        bt0: OVector<f64, N>,
        feed: &OVector<f64, C>,
        t: f64,
    ) -> Result<(OVector<f64, R>, OVector<f64, C>)> {
        let f = self.disturbance.subtract_from(t, bt0);
        self.plant
            .constrained_motion(terms, &f, feed)
            .ok_or(Error::Singular {
                matrix: "[D W, -J^T (1 + K_lambda)]",
                t,
            })
    }

    /// The sample at `(t, x)` with the plant terms there, the actuation, the
    /// reference and the law's motion.
    #[inline(always)]
    fn sample(
        &self,
        t: f64,
        terms: &Terms<N, M, R, C>,
        x: &LoopState<P, R, C>,
        applied: Actuation<M, R, C>,
        reference: RefSample<R, C>,
        mo: &MotionCommand<N, R>,
    ) -> Result<Sample<N, M, R, C>> {
        // A signal left out of the record is not computed (NaN in its place).
        let want = |sig| self.signals.has(sig);
        // What can fail comes first, so that the sample is built in the
        // place it is returned in (building it and then moving it into `Ok`
        // copies all of it). The by-value loop is the fixed sizes', whose
        // data is small or none.
        let residual = if want(Signal::Residual) {
            (self.plant)
                .residual(terms, &mut self.plant.data())
                .map_err(|e| e.at(t))?
        } else {
            f64::NAN
        };
        let qddot = if want(Signal::Qddot) {
            let qddot = &terms.w * &applied.nu_dot + &terms.w_dot * &terms.nu;
            // tau and lambda were checked where they were computed.
            checks::check_qddot(t, &qddot)?;
            qddot
        } else {
            OVector::repeat_generic(terms.q.shape_generic().0, nalgebra::U1, f64::NAN)
        };
        Ok(Sample {
            t,
            q: terms.q.clone(),
            qdot: terms.qdot.clone(),
            qddot,
            tau: applied.tau,
            lam: applied.lam,
            lam_sensed: applied.lam_sensed,
            reference,
            e: mo.e.clone(),
            s: mo.s.clone(),
            ctrl: x.ctrl.clone(),
            v: if want(Signal::V) {
                self.controller.lyapunov(terms, &mo.s, &x.ctrl)
            } else {
                f64::NAN
            },
            residual,
            delta: if want(Signal::Delta) {
                self.controller.delta.at(t)
            } else {
                f64::NAN
            },
            nu: if want(Signal::Nu) {
                self.controller.rate_bound(t, terms)
            } else {
                f64::NAN
            },
            delta_bar: if want(Signal::DeltaBar) {
                self.controller.delta_bar(t)
            } else {
                f64::NAN
            },
            stiffness: if want(Signal::Stiffness) {
                self.stiffness_ratio(terms, mo.robust_gain)
            } else {
                f64::NAN
            },
        })
    }
}
