//! The controller as a component: called from the user's own loop against
//! the user's own plant (another simulator, hardware), the way ros2_control
//! calls `update(time, period)`.
//!
//! The update splits in two for hosts that step a controller's states
//! themselves: [`Standalone::torque`] is the output alone, and
//! [`Standalone::advance`] moves the states by the rates of the last torque;
//! [`Standalone::rates`] hands out those rates for a host that integrates
//! them (a Drake `LeafSystem`, a python-control `nlsys`).

use super::guard::{drift, DriftRecord, Guard, OnDrift, Status};
use super::{
    ControlLaw, Controller, ControllerState, ControllerWorkspace, Decision, MotionCommand,
};
use crate::dims::{Sizes, SizesAllocator};
use crate::error::{Error, Num, Result};
use crate::plant::Plant;
use crate::reference::Reference;
use nalgebra::{DefaultAllocator, OVector};

/// A sampled controller with its own states, its reference and a model of
/// the plant's kinematics and dynamics (for `W`, `J`, `B`, and for the laws
/// that read a model, `D`, `C`, `G` and the surface's `phi`): the plant's
/// own, or the nominal model of `controller.model`.
///
/// [`Standalone::update`] is exactly the controller of the sampled loop:
/// fed the loop's own measurements it returns the loop's torque, and it
/// allocates nothing (plants of fixed size).
#[derive(Clone, Debug)]
pub struct Standalone<Pl, S: Sizes>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The plant model.
    pub plant: Pl,
    /// The law and its gains.
    pub controller: Controller<S>,
    /// The reference.
    pub reference: Reference<S::R, S::C>,
    /// Torque limits and the tolerance for a measured state off the constraint.
    pub guard: Guard<S::M>,
    /// Force integral and bound estimates.
    state: ControllerState<S>,
    /// The state `reset` returns to.
    pub initial: ControllerState<S>,
    /// Default period (s) over which the states advance per update.
    pub period: f64,
    /// The last torque not yet advanced over: its time, state rates and
    /// whether it was saturated.
    pending: Option<Pending<S>>,
    /// Periods advanced under a saturated torque since the start or `reset`.
    saturations: u64,
    /// The torques computed from a state off the constraint since the start
    /// or `reset`.
    drift: DriftRecord,
    /// What the plant's evaluations keep ([`Plant::Data`]): a warm start
    /// follows the measured states from one update to the next.
    data: Pl::Data,
    /// The data of a query ([`Standalone::torque`], [`Standalone::rates`]),
    /// which starts from `data`'s warm start and leaves `data` as it was:
    /// a query twice gives the same torque, and `advance` keeps the
    /// torque's warm start as `update` would.
    query: Pl::Data,
}

#[derive(Clone, Debug)]
struct Pending<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    t: f64,
    rate: ControllerState<S>,
    saturated: bool,
}

/// The measured `(q, q', lambda)`: the coordinates (rad or m), their rates
/// and the constraint force (the unit of `lambda`, docs/conventions.md).
pub type Measurement<'a, S> = (
    &'a OVector<f64, <S as Sizes>::N>,
    &'a OVector<f64, <S as Sizes>::N>,
    &'a OVector<f64, <S as Sizes>::C>,
);

/// A decision and what the computation reports.
#[derive(Clone, Debug, PartialEq)]
pub struct Output<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The torque, within its limits, and the rates of the controller's
    /// states under it (`d/dt (int e_lambda dt, c_hat)`; zero while the
    /// torque is saturated).
    pub decision: Decision<S>,
    /// Drift and saturation.
    pub status: Status,
}

impl<Pl, S: Sizes> Standalone<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// A controller starting from `state`, advancing its states by `period` (s)
    /// per update, with no torque limits.
    pub fn new(
        plant: Pl,
        controller: Controller<S>,
        reference: Reference<S::R, S::C>,
        state: ControllerState<S>,
        period: f64,
    ) -> Self {
        Standalone {
            data: plant.data(),
            query: plant.data(),
            plant,
            controller,
            reference,
            guard: Guard::none(),
            initial: state.clone(),
            state,
            period,
            pending: None,
            saturations: 0,
            drift: DriftRecord::default(),
        }
    }

    /// The force integral and the bound estimates now.
    pub fn state(&self) -> &ControllerState<S> {
        &self.state
    }

    /// Sets the states; a torque computed before is no longer advanced over
    /// (its rates were those of the old states).
    pub fn set_state(&mut self, state: ControllerState<S>) {
        self.state = state;
        self.pending = None;
    }

    /// Periods advanced under a saturated torque since the start or `reset`.
    pub fn saturations(&self) -> u64 {
        self.saturations
    }

    /// The torques computed from a measured state off the constraint by
    /// more than the tolerance (with [`OnDrift::Warn`]) since the start or
    /// `reset`: [`Standalone::update`] and [`Standalone::torque`] count
    /// theirs, [`Standalone::note_drift`] a host's.
    pub fn drift_record(&self) -> &DriftRecord {
        &self.drift
    }

    /// Counts the drift of a torque computed at `t` (s) with `status`
    /// outside [`Standalone::update`] and [`Standalone::torque`] (by
    /// [`Standalone::rates`], which changes nothing); true at the first since
    /// the start or `reset`.
    pub fn note_drift(&mut self, t: f64, status: &Status) -> bool {
        self.drift.note(t, status)
    }

    /// The torque and the state rates at time `t` (s) for the measured `q`,
    /// `q'` and force `lambda`, without the check of the rates: with the
    /// run's data (an update), or with the query's from the same start.
    #[inline(always)]
    fn compute(&mut self, query: bool, t: f64, x: Measurement<'_, S>) -> Result<Output<S>> {
        let data = if query {
            self.plant.carry(&self.data, &mut self.query);
            &mut self.query
        } else {
            &mut self.data
        };
        let parts = Computation {
            plant: &self.plant,
            controller: &self.controller,
            reference: &self.reference,
            guard: &self.guard,
            state: &self.state,
        };
        parts.output(data, t, x)
    }
}

/// What an output of a [`Standalone`] reads, borrowed apart from the data it
/// writes.
struct Computation<'a, Pl, S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    plant: &'a Pl,
    controller: &'a Controller<S>,
    reference: &'a Reference<S::R, S::C>,
    guard: &'a Guard<S::M>,
    state: &'a ControllerState<S>,
}

impl<'a, Pl, S: Sizes> Computation<'a, Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    fn of(s: &'a Standalone<Pl, S>) -> Self {
        Computation {
            plant: &s.plant,
            controller: &s.controller,
            reference: &s.reference,
            guard: &s.guard,
            state: &s.state,
        }
    }

    /// [`Standalone::compute`] with the plant's data `data`.
    #[inline(always)]
    fn output(
        &self,
        data: &mut Pl::Data,
        t: f64,
        (q, qdot, lambda): Measurement<'_, S>,
    ) -> Result<Output<S>> {
        let (pos, nu) = self.plant.measure(q, qdot).map_err(|e| e.at(t))?;
        let terms = (self.plant)
            .terms_at(&pos, &nu, data)
            .map_err(|e| e.at(t))?;
        let g = &self.guard;
        let off = drift(q, qdot, &terms.q, &terms.qdot);
        // `!(<=)` counts a NaN drift (a non-finite measurement) as too far.
        let over = g.on_drift != OnDrift::Ignore && !(off <= g.drift_tol);
        if over && g.on_drift == OnDrift::Raise {
            return Err(Error::Drift {
                t,
                drift: off,
                tol: g.drift_tol,
            });
        }
        let r = self.reference.at(t);
        // Buffers of this call (on the stack for a plant of fixed size).
        let mut ws = ControllerWorkspace::for_terms(&terms);
        // The model's constraint value and rate at the measured q and q', for
        // a law that acts across its surface (the measurement need not lie on it).
        if self.controller.law.in_task_space() {
            (self.plant)
                .constraint_value_into(q, &terms, data, &mut ws.phi)
                .map_err(|e| e.at(t))?;
            super::law::task::normal_rate_into(&terms, qdot, &mut ws.phi_dot);
        }
        let estimates = self.controller.law.estimates();
        let mut dec = Decision::zeros(&terms, estimates);
        let mut mo = MotionCommand::zeros(&terms, estimates);
        let c = &self.controller;
        c.decide_into(
            Pl::KIND,
            t,
            &terms,
            self.state,
            &r,
            lambda,
            &mut ws,
            &mut dec,
            &mut mo,
        )?;
        if !finite(dec.tau.as_slice()) {
            return Err(not_finite(t, &[("tau", dec.tau.as_slice())]));
        }
        let saturated = g.saturate(&mut dec.tau);
        // Conditional integration: under a saturated torque the states hold.
        if saturated {
            dec.ctrl_rate.set_zero();
        }
        Ok(Output {
            decision: dec,
            status: Status {
                drift: off,
                drifted: over,
                saturated,
            },
        })
    }
}

impl<Pl, S: Sizes> Standalone<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The torque at time `t` (s) for the measured `q`, `q'` and force
    /// `lambda` (the force under the torque held until now), and the rates of
    /// the controller's states, `d/dt int e_lambda dt` and `d/dt c_hat`
    /// (zero while the torque is saturated), for a host that integrates
    /// them itself. Changes nothing.
    ///
    /// A non-finite torque or rate is an [`Error::Diverged`] naming it; a
    /// state off the constraint by more than the tolerance with
    /// [`OnDrift::Raise`] an [`Error::Drift`]. The admittance law is an
    /// [`Error::Config`] of `controller.law`: its offset `x_a`, a state too,
    /// has no rate here, and a host that left it at 0 would run another law.
    pub fn rates(&self, t: f64, x: Measurement<'_, S>) -> Result<Output<S>> {
        if matches!(self.controller.law, super::law::Law::Admittance(_)) {
            return Err(Error::config(
                "controller.law",
                "\"admittance\": rates gives no rates of its offset x_a, x_a', so a host \
                 cannot integrate its states itself; update, or torque then advance, advance them",
            ));
        }
        // A query changes nothing, not even the warm start.
        let out = Computation::of(self).output(&mut self.data.clone(), t, x)?;
        let rate = &out.decision.ctrl_rate;
        let (e, c) = (rate.e_int.as_slice(), rate.c_hat.as_slice());
        if !(finite(e) && finite(c)) {
            return Err(not_finite(
                t,
                &[("the e_int rate", e), ("the c_hat rate", c)],
            ));
        }
        Ok(out)
    }

    /// The torque of [`Standalone::update`] without advancing the states: a
    /// pure output (calling it twice gives the same torque). Its state rates
    /// are kept for [`Standalone::advance`]; a failed call keeps none.
    #[inline]
    pub fn torque(
        &mut self,
        t: f64,
        x: Measurement<'_, S>,
    ) -> Result<(OVector<f64, S::M>, Status)> {
        self.pending = None;
        let out = self.compute(true, t, x)?;
        self.pending = Some(Pending {
            t,
            rate: out.decision.ctrl_rate,
            saturated: out.status.saturated,
        });
        self.drift.note(t, &out.status);
        Ok((out.decision.tau, out.status))
    }

    /// Advances the states by forward Euler over `period` (s, finite, not
    /// negative) at the rates of the last [`Standalone::torque`]: `torque`
    /// then `advance` is [`Standalone::update`], bit for bit.
    ///
    /// Without a torque since the last advance (or update, reset, or set
    /// state) there is nothing to advance by: an [`Error::Input`], so that a
    /// host that misses a torque does not integrate stale rates twice. A
    /// next state that is not finite is an [`Error::Diverged`]; on error the
    /// states stay as they were (and the torque stays pending).
    #[inline]
    pub fn advance(&mut self, period: f64) -> Result<()> {
        check_period(period)?;
        let Some(p) = &self.pending else {
            return Err(Error::Input {
                what: "advance".into(),
                message: "no torque was computed since the last advance (or update, reset, \
                          set state): call torque first"
                    .into(),
            });
        };
        let next = self.state.add_scaled(period, &p.rate);
        check_next(p.t, &next)?;
        self.saturations += u64::from(p.saturated);
        self.state = next;
        self.pending = None;
        // The torque's evaluation moved the query's warm start on, as an
        // update moves the run's.
        std::mem::swap(&mut self.data, &mut self.query);
        Ok(())
    }

    /// The torque at time `t` (s) for the measured `q`, `q'` and force
    /// `lambda` (the force under the torque held until now); the controller's
    /// states then advance by forward Euler over `period` (s).
    ///
    /// A torque or a next state that is not finite (measurements or a period
    /// so large that the law overflows) is an [`Error::Diverged`] naming it,
    /// and the states stay as they were: a component that drives hardware
    /// never hands out a NaN.
    #[inline]
    pub fn update(
        &mut self,
        t: f64,
        x: Measurement<'_, S>,
        period: f64,
    ) -> Result<(OVector<f64, S::M>, Status)> {
        let out = self.compute(false, t, x)?;
        let next = self.state.add_scaled(period, &out.decision.ctrl_rate);
        check_next(t, &next)?;
        self.saturations += u64::from(out.status.saturated);
        self.state = next;
        self.pending = None;
        self.drift.note(t, &out.status);
        Ok((out.decision.tau, out.status))
    }

    /// Back to the initial states, with no torque pending, no saturation or
    /// drift counted, and the plant's own warm start (a completion's last
    /// solution) forgotten: the torques that follow are a fresh
    /// controller's, bit for bit.
    pub fn reset(&mut self) {
        self.data = self.plant.data();
        self.state = self.initial.clone();
        self.pending = None;
        self.saturations = 0;
        self.drift = DriftRecord::default();
    }
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// A period is finite and >= 0.
pub(crate) fn check_period(period: f64) -> Result<()> {
    if period.is_finite() && period >= 0.0 {
        Ok(())
    } else {
        Err(Error::Input {
            what: "period".into(),
            message: format!("{}: must be finite and >= 0", Num(period)),
        })
    }
}

fn check_next<S: Sizes>(t: f64, next: &ControllerState<S>) -> Result<()>
where
    DefaultAllocator: SizesAllocator<S>,
{
    let (e, c) = (next.e_int.as_slice(), next.c_hat.as_slice());
    let (x, v) = (next.x_a.as_slice(), next.x_a_dot.as_slice());
    if finite(e) && finite(c) && finite(x) && finite(v) {
        Ok(())
    } else {
        Err(not_finite(
            t,
            &[
                ("the next e_int", e),
                ("the next c_hat", c),
                ("the next x_a", x),
                ("the next x_a_dot", v),
            ],
        ))
    }
}

/// The first non-finite entry of `parts`, named.
#[cold]
#[inline(never)]
fn not_finite(t: f64, parts: &[(&str, &[f64])]) -> Error {
    let quantity = parts
        .iter()
        .find_map(|(name, v)| {
            let i = v.iter().position(|x| !x.is_finite())?;
            Some(format!("{name}[{i}] = {}", v[i]))
        })
        .unwrap_or_default();
    Error::Diverged {
        t,
        quantity: format!("{quantity}; the controller's states are left as they were"),
    }
}
