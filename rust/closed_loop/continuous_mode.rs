//! Continuous mode: the controller inside the differential equation, the
//! force loop `tau -> lambda -> tau` solved exactly at every stage
//! ([`ClosedLoop::continuous_rate_into`]).

use super::checks::{check_finite, check_state};
use super::sample::SampleSink;
use super::state::count;
use super::step::{LaterStage, ModelBuffers, StepBuffers};
use super::{ClosedLoop, LoopState, Run};
use crate::controller::ControllerWorkspace;
use crate::dims::{Sizes, SizesAllocator};
use crate::error::Result;
use crate::integrator::StageRate;
use crate::plant::{Base, Plant};
use nalgebra::DefaultAllocator;

impl<Pl, S: Sizes> ClosedLoop<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The first stage of a continuous-mode step at `(t, x)`, from the plant
    /// terms there in `ws.first`: the reference, and the rate and kick into
    /// `ws.full`.
    #[inline(always)]
    pub(super) fn continuous_first(
        &self,
        t: f64,
        x: &LoopState<S>,
        model: Option<&mut ModelBuffers<Pl, S>>,
        ws: &mut StepBuffers<S>,
    ) -> Result<()> {
        let StepBuffers {
            first,
            ctl,
            forces,
            full,
            ..
        } = ws;
        self.reference.at_into(t, &mut first.r);
        let (k1, kick) = full.first_stage(self.integrator);
        let (at, out) = first.split();
        self.continuous_rate_into(t, x, at, out, ctl, model, forces, k1, kick)
    }

    /// The sample of the first stage in `ws` (at `(t, x)`), handed to `sink`.
    #[inline(always)]
    pub(super) fn continuous_sample(
        &self,
        t: f64,
        x: &LoopState<S>,
        data: &mut Pl::Data,
        ws: &mut StepBuffers<S>,
        sink: impl SampleSink<S>,
    ) -> Result<()> {
        let StepBuffers {
            first,
            ctl,
            e_lam,
            sample_scratch,
            ..
        } = ws;
        check_finite(t, first.tau.as_slice(), first.lam.as_slice())?;
        let applied = (&first.tau, &first.lam, &first.lam, &first.nu_dot);
        let (terms, r, mo) = (&first.terms, &first.r, &first.mo);
        let view = self.sample_view(t, terms, x, applied, r, mo, ctl, data, sample_scratch)?;
        sink.take_with(view, e_lam)
    }
}

impl<Pl, S: Sizes> Run<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// A continuous-mode step.
    #[inline(always)]
    pub(super) fn continuous_step(
        &mut self,
        ws: &mut StepBuffers<S>,
        want: bool,
        sink: impl SampleSink<S>,
    ) -> Result<()> {
        let t = self.time();
        let lp = &self.closed_loop;
        let plant = &lp.plant;
        let t_next = count(self.k + 1) * lp.step_len();
        // The first stage is the instant itself, evaluated afresh; the later
        // ones near it, from what was precomputed there, and the reference at
        // t + h/2 computed once for the two RK4 stages there.
        let base = plant.precompute(&self.x.pos);
        let (x, terms) = (&self.x, &mut ws.first.terms);
        (plant.evaluate_into(Base::At(&base), &x.pos, &x.nu, &mut self.data, terms))
            .map_err(|e| e.at(t))?;
        self.limits_changed |= super::limits::watch(
            &mut self.limits,
            plant.joint_limits(),
            t,
            terms.q.as_slice(),
        );
        lp.continuous_first(t, &self.x, self.model.as_mut(), ws)?;
        let data = &mut self.data;
        let StepBuffers {
            first,
            stage,
            ctl,
            forces,
            full,
            next,
            ..
        } = &mut *ws;
        // Checked before the step is taken, so that a step that then fails
        // still has its crossing.
        let at = (&self.x.ctrl.c_hat, first.mo.robust_gain);
        lp.stiffness_watch(&mut self.stiffness, t, &first.terms, at, ctl);
        let mut near = LaterStage {
            lp,
            base: &base,
            data: &mut *data,
            stage,
            forces,
            mode: NearStart {
                ctl,
                model: self.model.as_mut(),
                reference_at: f64::NAN,
            },
        };
        lp.integrator
            .step(t, lp.dt, &self.x, full, next, &mut near)?;
        check_state(next, lp.max_state, t_next)?;
        if want {
            lp.continuous_sample(t, &self.x, data, ws, sink)?;
        } else {
            check_finite(t, ws.first.tau.as_slice(), ws.first.lam.as_slice())?;
        }
        std::mem::swap(&mut self.x, &mut ws.next);
        self.k += 1;
        Ok(())
    }
}

/// What a later stage of a continuous-mode step adds: the controller's
/// buffers, and the time of the reference in the stage's buffers (the
/// reference at `t + h/2` is computed once for the two RK4 stages there).
struct NearStart<'a, Pl, S: Sizes>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    ctl: &'a mut ControllerWorkspace<S>,
    model: Option<&'a mut ModelBuffers<Pl, S>>,
    reference_at: f64,
}

/// A later stage of a continuous-mode step: the plant evaluated near the
/// step's start (from what was precomputed there).
impl<Pl, S: Sizes> StageRate<LoopState<S>> for &mut LaterStage<'_, Pl, S, NearStart<'_, Pl, S>>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    fn rate(&mut self, t: f64, x: &LoopState<S>, dx: &mut LoopState<S>) -> Result<()> {
        self.evaluate(false, t, &x.pos, &x.nu)?;
        let (lp, sv, near) = (self.lp, &mut *self.stage, &mut self.mode);
        if near.reference_at != t {
            lp.reference.at_into(t, &mut sv.r);
            near.reference_at = t;
        }
        let (at, out) = sv.split();
        let model = near.model.as_deref_mut();
        lp.continuous_rate_into(t, x, at, out, near.ctl, model, self.forces, dx, None)
    }
}
