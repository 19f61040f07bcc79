//! A closed loop being run: its state, its step count, and the record.

use super::checks::check_state;
use super::continuous_mode::NearStart;
use super::in_place::{in_place, Buffers, StepBuffers};
use super::sample::{Actuation, SampleSink, SampleSinkInPlace};
use super::sampled_mode::HeldTorque;
use super::state::{count, PlantRate};
use super::{ClosedLoop, LoopState, Mode, Sample};
use crate::controller::Decision;
use crate::dims::LoopAllocator;
use crate::error::{Error, Result};
use crate::plant::{Base, Plant, Terms};
use crate::recorder::{LimitCrossing, Record, StiffnessCrossing};
use nalgebra::{DefaultAllocator, Dim, OVector, U1};

/// A sampling instant's decision, the plant's first-stage rate under it, and
/// the stiffness crossing there, if one is looked for and found.
type Decided<M, C, P, R> = (Decision<M, C>, PlantRate<P, R>, Option<StiffnessCrossing>);

/// A closed loop being run: its state and step count.
///
/// In sampled mode the plant terms at the current state are cached: the
/// force the sensor reads at `t_k` and the controller's decision there use
/// the same evaluation, and so does the first stage of the first substep.
#[derive(Clone, Debug)]
pub struct Run<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// The loop.
    pub closed_loop: ClosedLoop<Pl, N, M, R, C, P>,
    x0: LoopState<P, R, C>,
    pub(super) x: LoopState<P, R, C>,
    pub(super) k: u64,
    /// Sampled mode: the plant terms at `x`.
    pub(super) terms: Option<Terms<N, M, R, C>>,
    /// Sampled mode: `lambda(t_k-)`, what the sensor reads at `t_k`.
    pub(super) lam_meas: OVector<f64, C>,
    /// Sampled mode: the torque held over the last period (zero before the start).
    pub(super) tau_held: OVector<f64, M>,
    /// Sampled mode: what the plant precomputed at `x` with `terms` (from
    /// the same sines and cosines), for the stages of the next step.
    pub(super) base: Pl::Precomputed,
    /// The first step whose start had the loop's feedback beyond the step's
    /// stability limit, and what the later steps needed (the largest ratio,
    /// the advice that holds at every state reached); checked at every step.
    pub(super) stiffness: Option<StiffnessCrossing>,
    /// The joints that have left their limits at a step's start, and
    /// whether that changed since the record last took them.
    pub(super) limits: Vec<LimitCrossing>,
    pub(super) limits_changed: bool,
    /// A plant of dynamic size: the buffers its steps compute in.
    ws: Buffers<N, M, R, C, P>,
    /// What the plant's evaluations write besides the terms ([`Plant::Data`]).
    pub(super) data: Pl::Data,
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> Run<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// Starts a run at `x0`, time 0.
    pub fn new(closed_loop: ClosedLoop<Pl, N, M, R, C, P>, x0: LoopState<P, R, C>) -> Result<Self> {
        closed_loop.check_sizes()?;
        let dims = closed_loop.plant.dims();
        let base = closed_loop.plant.precompute(&x0.pos);
        let ws = in_place::<N>().then(|| Box::new(StepBuffers::new(&dims, &x0)));
        let data = closed_loop.plant.data();
        let limited = closed_loop.plant.joint_limits().len();
        let mut run = Run {
            closed_loop,
            x: x0.clone(),
            x0,
            k: 0,
            terms: None,
            lam_meas: OVector::zeros_generic(dims.c, U1),
            tau_held: OVector::zeros_generic(dims.m, U1),
            base,
            stiffness: None,
            // room for every limited joint: a crossing allocates nothing
            limits: Vec::with_capacity(limited),
            limits_changed: false,
            ws,
            data,
        };
        if let Mode::Sampled { .. } = run.closed_loop.mode {
            let lp = &run.closed_loop;
            let terms = lp
                .plant
                .terms_at(Base::At(&base), &run.x0.pos, &run.x0.nu, &mut run.data)
                .map_err(|e| e.at(0.0))?;
            run.lam_meas = lp.sense(0.0, &terms, &run.tau_held)?;
            run.terms = Some(terms);
        }
        Ok(run)
    }

    /// The run stepped by value, as a plant of fixed size is, whatever the
    /// plant's size: the same numbers as in place, for tests and benchmarks
    /// to compare the two with.
    #[doc(hidden)]
    pub fn by_value(mut self) -> Self {
        self.ws = None;
        self
    }

    /// Back to the initial state at time 0 (keeping the current controller,
    /// reference and disturbance).
    pub fn reset(&mut self) -> Result<()> {
        *self = Run::new(self.closed_loop.clone(), self.x0.clone())?;
        Ok(())
    }

    /// Current time (s): `k * step`.
    pub fn time(&self) -> f64 {
        count(self.k) * self.closed_loop.step_len()
    }

    /// Steps taken so far.
    pub fn steps_taken(&self) -> u64 {
        self.k
    }

    /// The current state.
    pub fn state(&self) -> &LoopState<P, R, C> {
        &self.x
    }

    /// The plant terms at the current state: the cached evaluation in
    /// sampled mode, a fresh one in continuous mode.
    pub fn terms(&self) -> Result<Terms<N, M, R, C>> {
        // On a copy of the run's data: its warm start, and nothing changed.
        match &self.terms {
            Some(t) => Ok(t.clone()),
            None => self
                .closed_loop
                .plant
                .terms_at(Base::Fresh, &self.x.pos, &self.x.nu, &mut self.data.clone())
                .map_err(|e| e.at(self.time())),
        }
    }

    /// Sampled mode: what the force sensor reads now, `lambda(t_k-)`.
    pub fn measured_force(&self) -> &OVector<f64, C> {
        &self.lam_meas
    }

    /// Sampled mode: the torque held over the last period.
    pub fn held_torque(&self) -> &OVector<f64, M> {
        &self.tau_held
    }

    /// The first instant the step was too coarse for the loop's feedback
    /// (`h lambda_max(K_W + G I, D_W)` above the limit), among the steps
    /// taken (and the step that failed, if one did), with the largest ratio
    /// and the advice over the states reached since.
    pub fn stiffness(&self) -> Option<StiffnessCrossing> {
        self.stiffness
    }

    /// The joints that have left their limits (at the start of a step
    /// taken), in the order they first did.
    pub fn limit_crossings(&self) -> &[LimitCrossing] {
        &self.limits
    }

    /// Hands the crossings to `rec` if they changed since it last took them.
    fn limits_to(&mut self, rec: &mut Record) {
        if self.limits_changed {
            rec.limits.clone_from(&self.limits);
            self.limits_changed = false;
        }
    }

    /// The controller's decision at the current sampling instant, the
    /// first-stage rate of the plant under it and the run's stiffness
    /// crossing with this instant watched; if `want`, the sample is built and handed to
    /// `sink` there and then.
    #[inline(always)]
    fn decide(
        &self,
        want: bool,
        sink: impl SampleSink<Sample<N, M, R, C>>,
    ) -> Result<Decided<M, C, P, R>> {
        let lp = &self.closed_loop;
        let t = self.time();
        let fresh;
        let terms = match &self.terms {
            Some(terms) => terms,
            None => {
                fresh = lp
                    .plant
                    .terms_at(Base::Fresh, &self.x.pos, &self.x.nu, &mut self.data.clone())
                    .map_err(|e| e.at(t))?;
                &fresh
            }
        };
        let r = lp.reference.at(t);
        let (dec, mo) =
            lp.controller
                .decide(Pl::KIND, t, terms, &self.x.ctrl, &r, &self.lam_meas)?;
        let (nu_dot, lam) = lp.held_motion(terms, &dec.tau, t)?;
        let first = lp.plant_rate(terms, &self.x.nu, &nu_dot);
        let applied = Actuation {
            tau: dec.tau.clone(),
            lam,
            nu_dot,
            lam_sensed: self.lam_meas.clone(),
        };
        applied.check_finite(t)?;
        let mut stiff = self.stiffness;
        lp.stiffness_watch_with(
            &mut stiff,
            t,
            terms,
            mo.robust_gain,
            &mut lp.stiffness_workspace(),
            || lp.controller.gain_numerator(terms, &self.x.ctrl, &r),
        );
        if want {
            sink.take(&lp.sample(t, terms, &self.x, applied, r, &mo)?)?;
        }
        Ok((dec, first, stiff))
    }

    /// Everything at the current instant, as the next step would record it.
    pub fn current(&self) -> Result<Sample<N, M, R, C>> {
        let lp = &self.closed_loop;
        match lp.mode {
            Mode::Continuous => {
                let t = self.time();
                let rate = lp.continuous_rate(t, &self.x, &mut self.data.clone())?;
                lp.stage_sample(t, &self.x, &rate.out)
            }
            Mode::Sampled { .. } => {
                let mut out = None;
                self.decide(true, &mut out)?;
                Ok(out.expect("asked for the sample"))
            }
        }
    }

    /// Advances one step (one `dt`, or one control period); returns what
    /// held at the start of the step. On error the state is left unchanged.
    pub fn step(&mut self) -> Result<Sample<N, M, R, C>> {
        let mut out = None;
        self.step_inner(true, &mut out)?;
        Ok(out.expect("asked for the sample"))
    }

    /// One step; the sample at its start is built only if `want`, and handed
    /// to `sink` as soon as it is (so that it is not carried through the
    /// step): if the step then fails, the caller discards what `sink` did.
    /// Inlined so that the large values of a step stay in registers rather
    /// than being moved around.
    ///
    /// A step that fails after the run's stiffness crossing fails as a
    /// divergence that names the crossing ([`Run::after_crossing`]).
    #[inline(always)]
    fn step_inner(&mut self, want: bool, sink: impl SampleSinkInPlace<N, M, R, C>) -> Result<()> {
        match self.step_once(want, sink) {
            Ok(()) => Ok(()),
            Err(e) => Err(self.after_crossing(e)),
        }
    }

    /// A failure after the run's stiffness crossing, if it had one: a singular
    /// matrix or a diverging state there is what a step too coarse for the
    /// loop's feedback leads to, so it is an [`Error::Diverged`] that names
    /// the crossing (its time, its ratio, the largest stable step), whatever
    /// matrix it met. A vehicle's heading singularity stays what it is: the
    /// reference drives the state there, and the crossing on the way is its
    /// symptom (the run's StiffnessWarning still reports it). Other errors,
    /// and those of a run without a crossing, are left as they are.
    #[cold]
    #[inline(never)]
    fn after_crossing(&self, e: Error) -> Error {
        let Some(c) = self.stiffness else {
            return e;
        };
        let (t, what) = match e {
            Error::Singular { matrix, .. } if crate::plant::heading_singularity(matrix) => {
                return e
            }
            // The matrix's own advice (which joints to name) does not apply.
            Error::Singular { matrix, t } => (
                t,
                format!(
                    "{} became singular",
                    matrix.split(" (").next().unwrap_or(matrix)
                ),
            ),
            Error::Diverged { t, quantity } => (t, quantity),
            other => return other,
        };
        Error::Diverged {
            t,
            quantity: format!("{what}, after {}", c.explained()),
        }
    }

    /// [`Run::step_inner`] before its failure is explained.
    #[inline(always)]
    fn step_once(&mut self, want: bool, sink: impl SampleSinkInPlace<N, M, R, C>) -> Result<()> {
        if in_place::<N>() {
            if let Some(mut ws) = self.ws.take() {
                let done = match self.closed_loop.mode {
                    Mode::Continuous => self.continuous_in_place(&mut ws, want, sink),
                    Mode::Sampled { substeps } => {
                        self.sampled_in_place(&mut ws, substeps, want, sink)
                    }
                };
                self.ws = Some(ws);
                return done;
            }
        }
        let lp = &self.closed_loop;
        let t = self.time();
        let t_next = count(self.k + 1) * lp.step_len();
        match lp.mode {
            Mode::Continuous => {
                // The first stage is the instant itself, evaluated afresh;
                // the later ones near it, from what was precomputed there.
                let base = lp.plant.precompute(&self.x.pos);
                let terms = lp
                    .plant
                    .terms_at(Base::At(&base), &self.x.pos, &self.x.nu, &mut self.data)
                    .map_err(|e| e.at(t))?;
                let limits = lp.plant.joint_limits();
                if !limits.is_empty() {
                    self.limits_changed |=
                        super::limits::watch(&mut self.limits, limits, t, terms.q.as_slice());
                }
                let k1 = lp.continuous_rate_at(t, &self.x, terms, lp.reference.at(t))?;
                // Checked before the step is taken, so that a step that then
                // fails still has its crossing.
                {
                    let (terms, gain, r) =
                        (&k1.out.terms, k1.out.motion.robust_gain, &k1.out.reference);
                    let ctrl = &self.x.ctrl;
                    lp.stiffness_watch_with(
                        &mut self.stiffness,
                        t,
                        terms,
                        gain,
                        &mut lp.stiffness_workspace(),
                        || lp.controller.gain_numerator(terms, ctrl, r),
                    );
                }
                let mut near = NearStart {
                    lp,
                    base,
                    data: &mut self.data,
                    reference: None,
                };
                let (x, stage) = lp.integrator.step_from(t, lp.dt, &self.x, k1, &mut near)?;
                check_state(&x, lp.max_state, t_next)?;
                if want {
                    sink.take(&lp.stage_sample(t, &self.x, &stage)?)?;
                } else {
                    stage.check_finite(t)?;
                }
                self.x = x;
                self.k += 1;
                Ok(())
            }
            Mode::Sampled { substeps } => {
                if let Some(terms) = &self.terms {
                    let limits = lp.plant.joint_limits();
                    if !limits.is_empty() {
                        self.limits_changed |=
                            super::limits::watch(&mut self.limits, limits, t, terms.q.as_slice());
                    }
                }
                let (dec, first, stiff) = self.decide(want, sink)?;
                self.stiffness = stiff;
                let base = self.k * substeps as u64;
                let start = self.x.plant_part();
                let mut held = HeldTorque {
                    lp,
                    base: self.base,
                    data: &mut self.data,
                    tau: dec.tau.clone(),
                };
                let mut p = lp
                    .integrator
                    .step_from_inlined(t, lp.dt, &start, first, &mut held)?
                    .0;
                for j in 1..substeps as u64 {
                    let tj = count(base + j) * lp.dt;
                    let k1 = held.start(tj, &p)?;
                    p = lp
                        .integrator
                        .step_from_inlined(tj, lp.dt, &p, k1, &mut held)?
                        .0;
                }
                let x = LoopState {
                    pos: p.pos,
                    nu: p.nu,
                    ctrl: self.x.ctrl.add_scaled(lp.step_len(), &dec.ctrl_rate),
                };
                check_state(&x, lp.max_state, t_next)?;
                // Everything of the next instant is computed before any of it is
                // kept, so that on error the run stays at the last good step.
                // The next decision reads a fresh evaluation, what a
                // controller given the measured state computes; what is
                // precomputed there serves the next step's stages.
                let next = lp.plant.precompute(&x.pos);
                let terms = lp
                    .plant
                    .terms_at(Base::At(&next), &x.pos, &x.nu, &mut self.data)
                    .map_err(|e| e.at(t_next))?;
                let lam = lp.sense(t_next, &terms, &dec.tau)?;
                self.base = next;
                self.x = x;
                self.tau_held = dec.tau;
                self.terms = Some(terms);
                self.lam_meas = lam;
                self.k += 1;
                Ok(())
            }
        }
    }

    /// Advances `steps` steps, appending to `rec` the instants whose step
    /// count is a multiple of `record_every` (counted from time 0, so that
    /// stepping in pieces records what one run would).
    ///
    /// The record takes the run's stiffness crossing, if any, also
    /// when a step fails.
    pub fn advance(&mut self, steps: u64, record_every: u64, rec: &mut Record) -> Result<()> {
        let every = record_every.max(1);
        // Steps to go until the next recorded instant: a countdown rather
        // than `k % every` (a 64-bit division) at every step.
        let mut due = (every - self.k % every) % every;
        for _ in 0..steps {
            let rows = rec.len();
            if let Err(e) = self.step_inner(due == 0, &mut *rec) {
                rec.truncate(rows);
                rec.stiffness = self.stiffness.or(rec.stiffness);
                self.limits_to(rec);
                return Err(e);
            }
            due = if due == 0 { every - 1 } else { due - 1 };
        }
        rec.stiffness = self.stiffness.or(rec.stiffness);
        self.limits_to(rec);
        Ok(())
    }

    /// An empty record sized for `steps` more steps recorded every
    /// `record_every`; [`Error::Memory`] when the room cannot be had.
    pub fn new_record(&self, steps: u64, record_every: u64) -> Result<Record> {
        // Room for all rows up front, up to a million (beyond, the columns grow).
        let rows = (steps / record_every.max(1) + 2).min(1 << 20);
        let d = self.closed_loop.plant.dims().sizes();
        let mut rec =
            Record::with_capacity(d.n, d.m, d.r, d.c, self.closed_loop.signals, rows as usize)?;
        // room for every limited joint: a first crossing allocates nothing
        rec.limits
            .reserve(self.closed_loop.plant.joint_limits().len());
        Ok(rec)
    }

    /// Appends the current instant to `rec`: the last row of a run, whose
    /// joints are watched for their limits too.
    pub fn finish(&self, rec: &mut Record) -> Result<()> {
        let sample = self.current()?;
        let limits = self.closed_loop.plant.joint_limits();
        super::limits::watch(&mut rec.limits, limits, sample.t, sample.q.as_slice());
        sample.push_to(rec)
    }

    /// Runs `steps` steps from the current state, recording every
    /// `record_every`-th instant and the last one. A failure stops the run;
    /// what was recorded up to it is returned with the error.
    pub fn run(&mut self, steps: u64, record_every: u64) -> (Record, Option<Error>) {
        let mut rec = match self.new_record(steps, record_every) {
            Ok(rec) => rec,
            Err(e) => return (Record::default(), Some(e)),
        };
        let outcome = self
            .advance(steps, record_every, &mut rec)
            .and_then(|()| self.finish(&mut rec));
        (rec, outcome.err())
    }
}
