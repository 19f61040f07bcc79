//! From a configuration to a running simulation or a standalone controller,
//! whatever the plant: the one place where plant kinds are dispatched to
//! their sizes, behind object-safe traits the bindings use.

mod assembly;
mod parts;
pub mod scale;

pub use assembly::{
    assemble, build, build_controller, estimate_plant_bounds, Assembled, Assembly, Target,
    MAX_RECORD_BYTES,
};
use parts::no_limits_in_a_simulation;
pub use parts::{build_run, loop_parts, timing, LoopParts, RunAndSteps};

use crate::closed_loop::Run;
use crate::config::Config;
use crate::controller::{
    check_period, ControlLaw, ControllerState, DriftRecord, Law, Standalone, Status,
};
pub use crate::dims::Counts;
use crate::dims::{Sizes, SizesAllocator};
use crate::error::{Error, Num, Result};
use crate::live::{Section, Sections};
use crate::plant::Plant;
use crate::recorder::Record;
use crate::validate::vector;
use nalgebra::{DefaultAllocator, Dim, OVector, U1};
use std::sync::atomic::{AtomicBool, Ordering};

/// What can be read off a simulation between steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// Time (s).
    pub t: f64,
    /// `q`.
    pub q: Vec<f64>,
    /// `q'`.
    pub qdot: Vec<f64>,
    /// The torque held over the last period (sampled; zero before the first step).
    pub tau: Vec<f64>,
    /// The force the sensor reads now, `lambda(t-)` (sampled mode).
    pub lam: Vec<f64>,
    /// `int e_lambda dt`.
    pub e_int: Vec<f64>,
    /// `c_hat`.
    pub c_hat: [f64; 5],
}

/// A run of any plant, behind one interface.
pub trait Simulation: Send + Sync {
    /// The plant's sizes.
    fn sizes(&self) -> Counts;
    /// Runs the rest of the configured duration and returns everything
    /// recorded (the record is moved out). A failure stops the run; the rows
    /// recorded up to it come back with the error.
    fn run_to_end(&mut self) -> (Record, Option<Error>);
    /// Advances `n` steps, recording as configured. On error the state stays
    /// at the last good step.
    fn step(&mut self, n: u64) -> Result<()>;
    /// Advances at most `n` of the remaining steps of the configured
    /// duration; `Ok(true)` once none remain. Long runs go in such chunks so
    /// that the caller can look for an interrupt in between.
    fn advance_chunk(&mut self, n: u64) -> Result<bool>;
    /// Ends a run: the current instant is appended and the record is moved
    /// out, with `error` (the failure that stopped the run, if any).
    fn finish(&mut self, error: Option<Error>) -> (Record, Option<Error>);
    /// Steps taken, and the configured total.
    fn progress(&self) -> (u64, u64);
    /// The current state.
    fn observe(&self) -> Result<Observation>;
    /// The current time (s).
    fn time(&self) -> f64;
    /// Back to time 0, the initial state, an empty record.
    fn reset(&mut self) -> Result<()>;
    /// Replaces the controller (keeping its current states), the reference
    /// and the disturbance with those of `cfg`, from the next step on.
    fn reconfigure(&mut self, cfg: &Config) -> Result<()>;
    /// Sets one `controller.*`, `reference.*` or `disturbance.*` key to the
    /// JSON text `value` from the next step on, validating its section only
    /// (what [`Simulation::reconfigure`] with that one change does).
    fn set_value(&mut self, key: &str, value: &str) -> Result<()>;
    /// What was recorded so far, plus the current instant: what a batch run
    /// ending now returns.
    fn result(&self) -> Result<Record>;
    /// What was recorded so far.
    fn record(&self) -> &Record;
    /// Keeps the record off huge pages, for a simulation stepped against a
    /// clock (see [`Record::on_small_pages`]); a run to the end is faster on them.
    fn on_small_pages(&mut self) -> Result<()>;
}

/// A standalone controller of any plant, behind one interface.
///
/// Slices of other sizes than the plant's are an [`Error::Input`]; on any
/// error the controller's states are left as they were.
pub trait StandaloneController: Send + Sync {
    /// The plant's sizes.
    fn sizes(&self) -> Counts;
    /// The default period (s).
    fn period(&self) -> f64;
    /// Writes the torque for time `t` and the measurements into `tau`, then
    /// advances the controller's states over `period` (see
    /// [`Standalone::update`]).
    fn update(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        period: f64,
        tau: &mut [f64],
    ) -> Result<Status>;
    /// Writes the torque into `tau` without advancing the states (see
    /// [`Standalone::torque`]).
    fn torque(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        tau: &mut [f64],
    ) -> Result<Status>;
    /// Advances the states over `period` at the rates of the last torque
    /// (see [`Standalone::advance`]).
    fn advance(&mut self, period: f64) -> Result<()>;
    /// Writes the torque and the rates of the states (`c` and 5 entries)
    /// and changes nothing but the drift record (see [`Standalone::rates`]).
    #[allow(clippy::too_many_arguments)]
    fn rates(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        tau: &mut [f64],
        e_int_rate: &mut [f64],
        c_hat_rate: &mut [f64],
    ) -> Result<Status>;
    /// Back to the initial states.
    fn reset(&mut self);
    /// `(int e_lambda dt, c_hat)`.
    fn state(&self) -> (Vec<f64>, [f64; 5]);
    /// Writes `int e_lambda dt` (`c` entries) and `c_hat` (5) into the slices.
    fn state_into(&self, e_int: &mut [f64], c_hat: &mut [f64]) -> Result<()>;
    /// Sets the states; `e_int` must have `c` entries.
    fn set_state(&mut self, e_int: &[f64], c_hat: &[f64; 5]) -> Result<()>;
    /// Admittance: the offset `(x_a, x_a')`, `c` entries each (zero for
    /// every other law).
    fn offset(&self) -> (Vec<f64>, Vec<f64>);
    /// Admittance: sets the offset `(x_a, x_a')`, `c` entries each; refused
    /// for another law unless zero.
    fn set_offset(&mut self, x_a: &[f64], x_a_dot: &[f64]) -> Result<()>;
    /// Periods advanced under a saturated torque since the start or reset.
    fn saturations(&self) -> u64;
    /// The torques computed from a state off the constraint since the start
    /// or reset (see [`Standalone::drift_record`]).
    fn drift_record(&self) -> DriftRecord;
    /// The largest drift off the constraint accepted, `controller.drift_tol`.
    fn drift_tol(&self) -> f64;
    /// Replaces the law, gains, limits and reference with those of `cfg`.
    fn reconfigure(&mut self, cfg: &Config) -> Result<()>;
    /// Sets one `controller.*` or `reference.*` key to the JSON text
    /// `value`, validating its section only; the states are kept.
    fn set_value(&mut self, key: &str, value: &str) -> Result<()>;
    /// Whether a torque can be computed at the configured initial state
    /// (`plant.q0`, `plant.qdot0`, a zero force), on a copy: nothing changes.
    fn torque_at_start(&self) -> Result<()>;
}

/// The [`Simulation`] of a run of the plant type `Pl`, at its sizes.
struct SimulationOf<Pl, S: Sizes>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    run: Run<Pl, S>,
    steps: u64,
    record_every: u64,
    record: Record,
    small_pages: bool,
    sections: Sections,
    diagnosis: scale::Diagnosis,
}

/// A controller `new` of the table `table` to replace `old` during a run
/// built with the model table `model` (and a model of its own where `has`):
/// the model stays the one the run was built with, and the classical laws'
/// default gains keep its inertia at the start.
fn replacing<S: Sizes>(
    new: &mut crate::controller::Controller<S>,
    old: &crate::controller::Controller<S>,
    (model, has): (&crate::config::ModelConfig, bool),
    table: &crate::config::ControllerConfig,
) -> Result<()>
where
    DefaultAllocator: SizesAllocator<S>,
{
    if &table.model != model {
        return Err(Error::config(
            "controller.model",
            "the controller's model is built with the run: build a new one to change it",
        ));
    }
    if (new.law.in_task_space() && !has) || !new.start_from(old) {
        return Err(Error::config(
            "controller.law",
            "a classical contact law reads a model of the plant this run was built without: \
             build a new run with it",
        ));
    }
    Ok(())
}

/// Of the `c` constraints of a plant of type `Pl`, the holonomic ones whose
/// force the controller holds (all for a holonomic plant, none for a
/// nonholonomic one).
fn held<Pl, S: Sizes>(c: usize) -> usize
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    Pl::KIND.held(c)
}

impl<Pl, S: Sizes> SimulationOf<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// `e`, diagnosed where the run failed within its first steps (see
    /// [`scale`]): the one place a run's failure is explained.
    #[cold]
    fn failed(&self, e: Error) -> Error {
        self.diagnosis.run_error(
            e,
            self.run.steps_taken(),
            &self.sections,
            assembly::plain_simulation,
        )
    }
}

impl<Pl, S: Sizes> Simulation for SimulationOf<Pl, S>
where
    Pl: Plant<S> + 'static,
    Pl::Data: Send + Sync,
    DefaultAllocator: SizesAllocator<S>,
{
    fn sizes(&self) -> Counts {
        self.run.closed_loop.plant.dims().counts()
    }

    fn run_to_end(&mut self) -> (Record, Option<Error>) {
        let out = self.advance_chunk(u64::MAX);
        self.finish(out.err())
    }

    fn step(&mut self, n: u64) -> Result<()> {
        let (taken, total) = (self.run.steps_taken(), self.steps);
        if n > total - taken {
            return Err(past_the_duration(n, taken, total, self.run.time()));
        }
        self.run
            .advance(n, self.record_every, &mut self.record)
            .map_err(|e| self.failed(e))
    }

    fn advance_chunk(&mut self, n: u64) -> Result<bool> {
        let remaining = self.steps.saturating_sub(self.run.steps_taken());
        let n = n.min(remaining);
        self.run
            .advance(n, self.record_every, &mut self.record)
            .map_err(|e| self.failed(e))?;
        Ok(n == remaining)
    }

    fn finish(&mut self, error: Option<Error>) -> (Record, Option<Error>) {
        let error = match error {
            Some(e) => Some(e),
            None => self
                .run
                .finish(&mut self.record)
                .err()
                .map(|e| self.failed(e)),
        };
        (std::mem::take(&mut self.record), error)
    }

    fn progress(&self) -> (u64, u64) {
        (self.run.steps_taken(), self.steps)
    }

    fn observe(&self) -> Result<Observation> {
        let x = self.run.state();
        let terms = self.run.terms()?;
        Ok(Observation {
            t: self.run.time(),
            q: terms.q.as_slice().to_vec(),
            qdot: terms.qdot.as_slice().to_vec(),
            tau: self.run.held_torque().as_slice().to_vec(),
            lam: self.run.measured_force().as_slice().to_vec(),
            e_int: x.ctrl.e_int.as_slice().to_vec(),
            c_hat: *x.ctrl.c_hat.bounds(),
        })
    }

    fn time(&self) -> f64 {
        self.run.time()
    }

    fn reset(&mut self) -> Result<()> {
        self.run.reset().map_err(|e| self.failed(e))?;
        self.record = self.run.new_record(self.steps, self.record_every)?;
        if self.small_pages {
            self.record.on_small_pages()?;
        }
        Ok(())
    }

    fn reconfigure(&mut self, cfg: &Config) -> Result<()> {
        no_limits_in_a_simulation(&cfg.controller)?;
        let lp = &mut self.run.closed_loop;
        let (mut controller, _, reference, disturbance) = loop_parts(
            cfg,
            held::<Pl, S>(lp.plant.dims().c().value()),
            lp.plant.dims(),
        )?;
        let same = (&self.sections.controller.model, lp.model.is_some());
        replacing(&mut controller, &lp.controller, same, &cfg.controller)?;
        lp.controller = controller;
        lp.reference = reference;
        lp.disturbance = disturbance;
        self.sections = Sections::of(cfg);
        Ok(())
    }

    fn set_value(&mut self, key: &str, value: &str) -> Result<()> {
        const LIVE: [Section; 3] = [
            Section::Controller,
            Section::Reference,
            Section::Disturbance,
        ];
        let (sections, which) = self.sections.with_value(key, value, &LIVE)?;
        let lp = &mut self.run.closed_loop;
        let d = lp.plant.dims();
        let force = held::<Pl, S>(d.c().value());
        match which {
            Section::Controller => {
                no_limits_in_a_simulation(&sections.controller)?;
                let (mut controller, _) = sections.controller.build(force, d)?;
                sections.controller.guard(d.m())?;
                let same = (&self.sections.controller.model, lp.model.is_some());
                replacing(&mut controller, &lp.controller, same, &sections.controller)?;
                lp.controller = controller;
            }
            Section::Reference => lp.reference = sections.reference.build(force, (d.r(), d.c()))?,
            Section::Disturbance => lp.disturbance = sections.disturbance.build(d.n())?,
        }
        self.sections = sections;
        Ok(())
    }

    fn result(&self) -> Result<Record> {
        // Room for the current instant, which `finish` appends.
        let mut rec = self.record.copy_with_room(1)?;
        self.run.finish(&mut rec)?;
        Ok(rec)
    }

    fn record(&self) -> &Record {
        &self.record
    }

    fn on_small_pages(&mut self) -> Result<()> {
        self.small_pages = true;
        self.record.on_small_pages()
    }
}

/// A stepped simulation stops at its configured duration: its record was
/// sized for that, and a record growing without end would take the process's
/// memory. The error says how to go on.
#[cold]
fn past_the_duration(n: u64, taken: u64, total: u64, t: f64) -> Error {
    let left = total - taken;
    let message = if left == 0 {
        format!("the configured duration has been stepped ({total} periods, t = {} s); reset() starts over, and a longer duration steps further", Num(t))
    } else {
        format!("{n} periods would pass the configured duration: {left} of its {total} periods are left")
    };
    Error::Input {
        what: "step".into(),
        message,
    }
}

/// The [`StandaloneController`] of the plant type `Pl`, at its sizes.
struct StandaloneControllerOf<Pl, S: Sizes>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    standalone: Standalone<Pl, S>,
    sections: Sections,
    /// The configured initial state `(q0, q0')`.
    start: (OVector<f64, S::N>, OVector<f64, S::N>),
    diagnosis: scale::Diagnosis,
}

/// A slice of `want` entries, or an [`Error::Input`] naming it.
#[inline]
fn sized(what: &str, v: &[f64], want: usize) -> Result<()> {
    if v.len() == want {
        Ok(())
    } else {
        Err(wrong_size(what, v.len(), want))
    }
}

/// A measurement of `want` finite entries, or an [`Error::Input`] naming
/// the first bad one: the controller never computes from a NaN.
#[inline]
fn measured(what: &str, v: &[f64], want: usize) -> Result<()> {
    sized(what, v, want)?;
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(not_finite_input(what, i, v[i])),
    }
}

#[cold]
fn wrong_size(what: &str, got: usize, want: usize) -> Error {
    Error::Input {
        what: what.into(),
        message: format!("has {got} entries, needs {want}"),
    }
}

#[cold]
fn not_finite_input(what: &str, i: usize, x: f64) -> Error {
    Error::Input {
        what: format!("{what}[{i}]"),
        message: format!("{} is not finite", Num(x)),
    }
}

/// `(q, q', lambda)` as vectors.
type Measured<S> = (
    OVector<f64, <S as Sizes>::N>,
    OVector<f64, <S as Sizes>::N>,
    OVector<f64, <S as Sizes>::C>,
);

impl<Pl, S: Sizes> StandaloneControllerOf<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The measurements as vectors, their sizes checked.
    #[inline(always)]
    fn inputs(
        &self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        tau: &[f64],
    ) -> Result<Measured<S>> {
        let d = self.standalone.plant.dims();
        if !t.is_finite() {
            return Err(Error::Input {
                what: "t".into(),
                message: format!("{} is not finite", Num(t)),
            });
        }
        measured("q", q, d.n().value())?;
        measured("qdot", qdot, d.n().value())?;
        measured("lam", lam, d.c().value())?;
        sized("tau", tau, d.m().value())?;
        Ok((
            OVector::from_column_slice_generic(d.n(), U1, q),
            OVector::from_column_slice_generic(d.n(), U1, qdot),
            OVector::from_column_slice_generic(d.c(), U1, lam),
        ))
    }
}

impl<Pl, S: Sizes> StandaloneControllerOf<Pl, S>
where
    Pl: Plant<S> + 'static,
    Pl::Data: Send + Sync,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The torque for time `t` and the measurements `(q, q', lambda)` into
    /// `tau`, the states then advanced over `period` where one is given
    /// ([`StandaloneController::update`]; without,
    /// [`StandaloneController::torque`]).
    #[inline(always)]
    fn torque_then(
        &mut self,
        t: f64,
        (q, qdot, lam): (&[f64], &[f64], &[f64]),
        period: Option<f64>,
        tau: &mut [f64],
    ) -> Result<Status> {
        let (qv, qdotv, lamv) = self.inputs(t, q, qdot, lam, tau)?;
        let out = match period {
            Some(period) => {
                check_period(period)?;
                self.standalone.update(t, (&qv, &qdotv, &lamv), period)
            }
            None => self.standalone.torque(t, (&qv, &qdotv, &lamv)),
        };
        let m = tau.len();
        // the candidates' buffers are made only where a first call failed
        let (out, status) = self.diagnosis.controller_call(
            out,
            &self.sections,
            assembly::plain_standalone,
            |k| match period {
                Some(period) => k.update(t, q, qdot, lam, period, &mut vec![0.0; m]),
                None => k.torque(t, q, qdot, lam, &mut vec![0.0; m]),
            },
        )?;
        tau.copy_from_slice(out.as_slice());
        Ok(status)
    }
}

impl<Pl, S: Sizes> StandaloneController for StandaloneControllerOf<Pl, S>
where
    Pl: Plant<S> + 'static,
    Pl::Data: Send + Sync,
    DefaultAllocator: SizesAllocator<S>,
{
    fn sizes(&self) -> Counts {
        self.standalone.plant.dims().counts()
    }

    fn period(&self) -> f64 {
        self.standalone.period
    }

    #[inline]
    fn update(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        period: f64,
        tau: &mut [f64],
    ) -> Result<Status> {
        self.torque_then(t, (q, qdot, lam), Some(period), tau)
    }

    #[inline]
    fn torque(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        tau: &mut [f64],
    ) -> Result<Status> {
        self.torque_then(t, (q, qdot, lam), None, tau)
    }

    #[inline]
    fn advance(&mut self, period: f64) -> Result<()> {
        self.standalone.advance(period)
    }

    fn rates(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        tau: &mut [f64],
        e_int_rate: &mut [f64],
        c_hat_rate: &mut [f64],
    ) -> Result<Status> {
        let (qv, qdotv, lamv) = self.inputs(t, q, qdot, lam, tau)?;
        sized("e_int_rate", e_int_rate, lamv.len())?;
        sized("c_hat_rate", c_hat_rate, 5)?;
        let out = self.standalone.rates(t, (&qv, &qdotv, &lamv));
        let (m, c) = (tau.len(), e_int_rate.len());
        let out = self.diagnosis.controller_call(
            out,
            &self.sections,
            assembly::plain_standalone,
            |k| {
                let (mut a, mut b, mut r) = (vec![0.0; m], vec![0.0; c], [0.0; 5]);
                k.rates(t, q, qdot, lam, &mut a, &mut b, &mut r)
            },
        )?;
        self.standalone.note_drift(t, &out.status);
        let dec = &out.decision;
        tau.copy_from_slice(dec.tau.as_slice());
        e_int_rate.copy_from_slice(dec.ctrl_rate.e_int.as_slice());
        c_hat_rate.copy_from_slice(dec.ctrl_rate.c_hat.bounds());
        Ok(out.status)
    }

    fn reset(&mut self) {
        self.standalone.reset();
        self.diagnosis.restart();
    }

    fn state(&self) -> (Vec<f64>, [f64; 5]) {
        let x = self.standalone.state();
        (x.e_int.as_slice().to_vec(), *x.c_hat.bounds())
    }

    fn state_into(&self, e_int: &mut [f64], c_hat: &mut [f64]) -> Result<()> {
        let x = self.standalone.state();
        sized("e_int", e_int, x.e_int.len())?;
        sized("c_hat", c_hat, 5)?;
        e_int.copy_from_slice(x.e_int.as_slice());
        c_hat.copy_from_slice(x.c_hat.bounds());
        Ok(())
    }

    fn set_state(&mut self, e_int: &[f64], c_hat: &[f64; 5]) -> Result<()> {
        // The law's estimates; a bound it does not estimate reads 0 and
        // cannot be set to anything else.
        let estimates = self
            .standalone
            .controller
            .law
            .estimates()
            .min(crate::controller::law::BOUNDS);
        if let Some(i) = (estimates..c_hat.len()).find(|&i| c_hat[i] != 0.0) {
            return Err(Error::Input {
                what: format!("c_hat[{i}]"),
                message: format!(
                    "{}: the controller's law adapts {estimates} of the five estimates; the others stay 0",
                    Num(c_hat[i])
                ),
            });
        }
        let old = self.standalone.state();
        let state = ControllerState {
            e_int: vector(self.standalone.plant.dims().c(), e_int, "e_int")?,
            c_hat: crate::controller::Estimates::from_slice(&c_hat[..estimates]),
            x_a: old.x_a.clone(),
            x_a_dot: old.x_a_dot.clone(),
        };
        self.standalone.set_state(state);
        Ok(())
    }

    fn offset(&self) -> (Vec<f64>, Vec<f64>) {
        let x = self.standalone.state();
        (x.x_a.as_slice().to_vec(), x.x_a_dot.as_slice().to_vec())
    }

    fn set_offset(&mut self, x_a: &[f64], x_a_dot: &[f64]) -> Result<()> {
        let c = self.standalone.plant.dims().c();
        let (x, v) = (vector(c, x_a, "x_a")?, vector(c, x_a_dot, "x_a_dot")?);
        let admittance = matches!(self.standalone.controller.law, Law::Admittance(_));
        if !admittance {
            if let Some((what, xi)) = [("x_a", &x), ("x_a_dot", &v)]
                .into_iter()
                .find_map(|(w, y)| y.iter().find(|&&yi| yi != 0.0).map(|&yi| (w, yi)))
            {
                return Err(Error::Input {
                    what: what.to_string(),
                    message: format!(
                        "{}: only the admittance law has this state; the others keep it 0",
                        Num(xi)
                    ),
                });
            }
        }
        let mut state = self.standalone.state().clone();
        state.x_a = x;
        state.x_a_dot = v;
        self.standalone.set_state(state);
        Ok(())
    }

    fn saturations(&self) -> u64 {
        self.standalone.saturations()
    }

    fn drift_record(&self) -> DriftRecord {
        *self.standalone.drift_record()
    }

    fn drift_tol(&self) -> f64 {
        self.standalone.guard.drift_tol
    }

    fn reconfigure(&mut self, cfg: &Config) -> Result<()> {
        let d = self.standalone.plant.dims();
        let (mut controller, _, reference, _) = loop_parts(cfg, held::<Pl, S>(d.c().value()), d)?;
        let guard = cfg.controller.guard(d.m())?;
        let same = (&self.sections.controller.model, true);
        replacing(
            &mut controller,
            &self.standalone.controller,
            same,
            &cfg.controller,
        )?;
        let s = &mut self.standalone;
        s.controller = controller;
        s.reference = reference;
        s.guard = guard;
        self.sections = Sections::of(cfg);
        Ok(())
    }

    fn set_value(&mut self, key: &str, value: &str) -> Result<()> {
        const LIVE: [Section; 2] = [Section::Controller, Section::Reference];
        let (sections, which) = self.sections.with_value(key, value, &LIVE)?;
        let d = self.standalone.plant.dims();
        let force = held::<Pl, S>(d.c().value());
        let s = &mut self.standalone;
        match which {
            Section::Controller => {
                let (mut controller, _) = sections.controller.build(force, d)?;
                s.guard = sections.controller.guard(d.m())?;
                let same = (&self.sections.controller.model, true);
                replacing(&mut controller, &s.controller, same, &sections.controller)?;
                s.controller = controller;
            }
            Section::Reference => s.reference = sections.reference.build(force, (d.r(), d.c()))?,
            Section::Disturbance => unreachable!("refused by with_value"),
        }
        self.sections = sections;
        Ok(())
    }

    fn torque_at_start(&self) -> Result<()> {
        let (q, qdot) = &self.start;
        let lam = OVector::zeros_generic(self.standalone.plant.dims().c(), U1);
        self.standalone
            .clone()
            .torque(0.0, (q, qdot, &lam))
            .map(|_| ())
    }
}

/// Runs `sim` to its end in chunks of `chunk` steps, stopping early (with
/// what it recorded and no error) when `cancel` is set. Returns whether it
/// was cancelled.
pub fn run_cancellable(
    sim: &mut dyn Simulation,
    chunk: u64,
    cancel: &AtomicBool,
) -> ((Record, Option<Error>), bool) {
    loop {
        match sim.advance_chunk(chunk) {
            Ok(true) => return (sim.finish(None), false),
            Ok(false) if cancel.load(Ordering::Relaxed) => return (sim.finish(None), true),
            Ok(false) => {}
            Err(e) => return (sim.finish(Some(e)), false),
        }
    }
}

/// The most threads [`run_many`] starts: a pool far larger than the machine's
/// cores only spends its time creating threads.
pub const MAX_THREADS: usize = 1024;

/// Checks a thread count for [`run_many`]: `None` (one per core) or 1 to
/// [`MAX_THREADS`].
pub fn check_threads(threads: Option<usize>) -> Result<()> {
    match threads {
        Some(0) => Err(Error::config("threads", "0: needs at least one thread")),
        Some(n) if n > MAX_THREADS => Err(Error::config(
            "threads",
            format!("{n}: at most {MAX_THREADS} threads (None: one per core)"),
        )),
        _ => Ok(()),
    }
}

/// Runs every simulation on a pool of `threads` threads (default: one per
/// core; see [`check_threads`]), in chunks that look at `cancel` between
/// them. The results come back in order, each exactly what a run alone gives.
pub fn run_many(
    sims: Vec<Box<dyn Simulation>>,
    threads: Option<usize>,
    cancel: &AtomicBool,
) -> Result<Vec<(Record, Option<Error>)>> {
    use rayon::prelude::*;
    check_threads(threads)?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| Error::config("threads", e.to_string()))?;
    Ok(pool.install(|| {
        sims.into_par_iter()
            .map(|mut s| run_cancellable(s.as_mut(), 4096, cancel).0)
            .collect()
    }))
}

/// Parses, builds and runs a JSON configuration.
pub fn simulate_json(text: &str) -> Result<(Record, Option<Error>)> {
    let cfg = Config::from_json(text)?;
    let mut sim = build(&cfg)?;
    Ok(sim.run_to_end())
}
