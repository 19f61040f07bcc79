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
//! [`Run`] steps either and records [`Sample`]s, in the buffers of `step`
//! (one path for every size); [`checks`] holds what a run checks as it goes,
//! [`stiffness`] whether the step suits the loop's feedback. Time is always
//! `k * step` from an integer count.

mod checks;
mod continuous_mode;
mod instant;
mod limits;
mod run;
mod sample;
mod sampled_mode;
mod state;
mod step;
mod stiffness;

pub use limits::LIMIT_TOL;
pub use run::Run;
pub use sample::Sample;
pub use state::LoopState;
pub use stiffness::{stability_limit, EULER_LIMIT, RK4_LIMIT};

use crate::controller::Controller;
use crate::dims::{Sizes, SizesAllocator};
use crate::disturbance::Disturbance;
use crate::error::{Error, Result};
use crate::integrator::Integrator;
use crate::plant::{ConstraintKind, Plant};
use crate::recorder::Signals;
use nalgebra::DefaultAllocator;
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
pub struct ClosedLoop<Pl, S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The plant.
    pub plant: Pl,
    /// The model the controller reads apart from the plant, of its type
    /// (a nominal model, or a copy of the plant for a law that reads `G`
    /// alone); `None`: the controller reads the plant's own terms.
    pub model: Option<Pl>,
    /// The controller.
    pub controller: Controller<S>,
    /// The reference.
    pub reference: crate::reference::Reference<S::R, S::C>,
    /// The disturbance `d(t)` of (1).
    pub disturbance: Disturbance<S::N>,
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
}

impl<Pl, S: Sizes> ClosedLoop<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// Checks that the sizes fit the constraint kind.
    pub fn check_sizes(&self) -> Result<()> {
        let d = self.plant.dims().counts();
        let ok = d.r + d.c == d.n
            && match Pl::KIND {
                ConstraintKind::Holonomic => d.m == d.n && self.controller.force.is_some(),
                ConstraintKind::Nonholonomic => d.m == d.r && self.controller.force.is_none(),
                ConstraintKind::Mixed { rolling } => {
                    rolling < d.c && d.m + rolling >= d.n && self.controller.force.is_some()
                }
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
}
