//! A closed loop being run: its state, its step count, and the record.

use super::instant::InstantTerms;
use super::sample::SampleSink;
use super::state::count;
use super::step::{Buffers, ModelBuffers, StepBuffers};
use super::{ClosedLoop, LoopState, Mode, Sample};
use crate::dims::{Sizes, SizesAllocator};
use crate::error::{Error, Result};
use crate::plant::{Base, Plant, Terms};
use crate::recorder::{LimitCrossing, Record, StiffnessCrossing};
use nalgebra::{DefaultAllocator, OVector, U1};

/// A closed loop being run: its state and step count.
///
/// In sampled mode the plant terms at the current state are cached: the
/// force the sensor reads at `t_k` and the controller's decision there use
/// the same evaluation, and so does the first stage of the first substep.
#[derive(Clone, Debug)]
pub struct Run<Pl, S: Sizes>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The loop.
    pub closed_loop: ClosedLoop<Pl, S>,
    x0: LoopState<S>,
    pub(super) x: LoopState<S>,
    pub(super) k: u64,
    /// Sampled mode: the plant terms at `x`, beside the buffer the next
    /// instant's are evaluated into.
    pub(super) instant: InstantTerms<S>,
    /// Sampled mode: `lambda(t_k-)`, what the sensor reads at `t_k`.
    pub(super) lam_meas: OVector<f64, S::C>,
    /// Sampled mode: the torque held over the last period (zero before the start).
    pub(super) tau_held: OVector<f64, S::M>,
    /// Sampled mode: what the plant precomputed at `x` with the current
    /// terms of `instant` (from the same sines and cosines), for the stages
    /// of the next step.
    pub(super) base: Pl::Precomputed,
    /// The first step whose start had the loop's feedback beyond the step's
    /// stability limit, and what the later steps needed (the largest ratio,
    /// the advice that holds at every state reached); checked at every step.
    pub(super) stiffness: Option<StiffnessCrossing>,
    /// The joints that have left their limits at a step's start, and
    /// whether that changed since the record last took them.
    pub(super) limits: Vec<LimitCrossing>,
    pub(super) limits_changed: bool,
    /// The buffers its steps compute in (out of the run during a step).
    ws: Option<Buffers<S>>,
    /// What the plant's evaluations write besides the terms ([`Plant::Data`]).
    pub(super) data: Pl::Data,
    /// The controller's model's evaluation, where the loop has a model of
    /// its own ([`ClosedLoop::model`]).
    pub(super) model: Option<ModelBuffers<Pl, S>>,
}

impl<Pl, S: Sizes> Run<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// Starts a run at `x0`, time 0.
    pub fn new(closed_loop: ClosedLoop<Pl, S>, x0: LoopState<S>) -> Result<Self> {
        closed_loop.check_sizes()?;
        let dims = closed_loop.plant.dims();
        let base = closed_loop.plant.precompute(&x0.pos);
        let ws = Some(Box::new(StepBuffers::new(&dims, &x0, Pl::KIND)));
        let data = closed_loop.plant.data();
        let model = closed_loop.model.as_ref().map(ModelBuffers::new);
        let limited = closed_loop.plant.joint_limits().len();
        let mut run = Run {
            closed_loop,
            x: x0.clone(),
            x0,
            k: 0,
            instant: InstantTerms::new(&dims),
            lam_meas: OVector::zeros_generic(dims.c(), U1),
            tau_held: OVector::zeros_generic(dims.m(), U1),
            base,
            stiffness: None,
            // room for every limited joint: a crossing allocates nothing
            limits: Vec::with_capacity(limited),
            limits_changed: false,
            ws,
            data,
            model,
        };
        if let Mode::Sampled { .. } = run.closed_loop.mode {
            let lp = &run.closed_loop;
            let (x0, data) = (&run.x0, &mut run.data);
            let ws = run.ws.as_mut().expect("made above");
            let (fs, nu_dot) = (&mut ws.forces, &mut ws.first.nu_dot);
            let (tau, lam) = (&run.tau_held, &mut run.lam_meas);
            run.instant.keep_with(|terms| {
                (lp.plant)
                    .evaluate_into(Base::At(&base), &x0.pos, &x0.nu, data, terms)
                    .map_err(|e| e.at(0.0))?;
                lp.held_motion_into(terms, tau, 0.0, fs, nu_dot, Some(lam))
            })?;
        }
        Ok(run)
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
    pub fn state(&self) -> &LoopState<S> {
        &self.x
    }

    /// The plant terms at the current state: the cached evaluation in
    /// sampled mode, a fresh one in continuous mode.
    pub fn terms(&self) -> Result<Terms<S>> {
        // On a copy of the run's data: its warm start, and nothing changed.
        match self.instant.current() {
            Some(t) => Ok(t.clone()),
            None => self
                .closed_loop
                .plant
                .terms_at(&self.x.pos, &self.x.nu, &mut self.data.clone())
                .map_err(|e| e.at(self.time())),
        }
    }

    /// Sampled mode: what the force sensor reads now, `lambda(t_k-)`.
    pub fn measured_force(&self) -> &OVector<f64, S::C> {
        &self.lam_meas
    }

    /// Sampled mode: the torque held over the last period.
    pub fn held_torque(&self) -> &OVector<f64, S::M> {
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

    /// Everything at the current instant, as the next step would record it.
    pub fn current(&self) -> Result<Sample<S>> {
        // In copies of the run's buffers and data: nothing of the run changes.
        let lp = &self.closed_loop;
        let t = self.time();
        let mut ws = match &self.ws {
            Some(ws) => ws.clone(),
            None => Box::new(StepBuffers::new(&lp.plant.dims(), &self.x, Pl::KIND)),
        };
        let mut data = self.data.clone();
        let mut model = self.model.clone();
        let mut out = None;
        let x = &self.x;
        match lp.mode {
            Mode::Continuous => {
                let terms = &mut ws.first.terms;
                (lp.plant
                    .evaluate_into(Base::Fresh, &x.pos, &x.nu, &mut data, terms))
                .map_err(|e| e.at(t))?;
                lp.continuous_first(t, x, model.as_mut(), &mut ws)?;
                lp.continuous_sample(t, x, &mut data, &mut ws, &mut out)?;
            }
            Mode::Sampled { .. } => {
                let terms = self.terms()?;
                let lam = &self.lam_meas;
                lp.sampled_first(t, &terms, x, lam, model.as_mut(), &mut ws)?;
                lp.sampled_sample(t, &terms, x, lam, &mut data, &mut ws, &mut out)?;
            }
        }
        Ok(out.expect("asked for the sample"))
    }

    /// Advances one step (one `dt`, or one control period); returns what
    /// held at the start of the step. On error the state is left unchanged.
    pub fn step(&mut self) -> Result<Sample<S>> {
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
    fn step_inner(&mut self, want: bool, sink: impl SampleSink<S>) -> Result<()> {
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
            Error::Singular { matrix, t } => {
                (t, format!("{} became singular", without_advice(matrix)))
            }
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
    fn step_once(&mut self, want: bool, sink: impl SampleSink<S>) -> Result<()> {
        // The buffers out of the run for the step, so that the step borrows
        // the run's other fields beside them.
        let mut ws = match self.ws.take() {
            Some(ws) => ws,
            None => Box::new(StepBuffers::new(
                &self.closed_loop.plant.dims(),
                &self.x,
                Pl::KIND,
            )),
        };
        let done = match self.closed_loop.mode {
            Mode::Continuous => self.continuous_step(&mut ws, want, sink),
            Mode::Sampled { substeps } => self.sampled_step(&mut ws, substeps, want, sink),
        };
        self.ws = Some(ws);
        done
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
        let d = self.closed_loop.plant.dims().counts();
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

/// A singular matrix's name without the advice that may follow it in
/// parentheses (`"dh/dq_n (the last link cannot reach the curve...)"` is
/// `"dh/dq_n"`); parentheses inside the name, as in `"[D W, -J^T (1 +
/// K_lambda)]"`, are the name's own.
fn without_advice(matrix: &str) -> &str {
    let Some(body) = matrix.strip_suffix(')') else {
        return matrix;
    };
    // The '(' that the last ')' closes.
    let mut depth = 0usize;
    for (i, ch) in body.char_indices().rev() {
        match ch {
            ')' => depth += 1,
            '(' if depth > 0 => depth -= 1,
            '(' => {
                return match body[..i].strip_suffix(' ') {
                    Some(name) if !name.is_empty() => name,
                    _ => matrix,
                };
            }
            _ => {}
        }
    }
    matrix
}

#[cfg(test)]
mod tests {
    use super::without_advice;

    #[test]
    fn a_matrix_name_loses_its_advice_and_keeps_its_own_parentheses() {
        let cases = [
            (
                "dh/dq_n (the last link cannot reach the curve, or is tangent to it)",
                "dh/dq_n",
            ),
            ("h(q1, q2) = 0 (Newton did not converge)", "h(q1, q2) = 0"),
            ("[D W, -J^T (1 + K_lambda)]", "[D W, -J^T (1 + K_lambda)]"),
            (
                "[D W, -(J^T + J_m^T K_lambda)]",
                "[D W, -(J^T + J_m^T K_lambda)]",
            ),
            ("W^T W", "W^T W"),
            ("f(x)", "f(x)"),
            ("(x)", "(x)"),
        ];
        for (matrix, name) in cases {
            assert_eq!(without_advice(matrix), name, "{matrix}");
        }
    }
}
