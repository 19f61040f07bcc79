//! Sampled mode: at `t_k` the controller decides from the plant terms there
//! and the force sensed; the plant alone then runs under the torque held
//! over the control period, and its sensor reads the force at the next
//! instant.

use super::checks::{check_finite, check_state};
use super::sample::SampleSink;
use super::state::count;
use super::state::PlantState;
use super::step::{LaterStage, ModelBuffers, StepBuffers};
use super::{ClosedLoop, LoopState, Run};
use crate::dims::{Sizes, SizesAllocator};
use crate::error::Result;
use crate::integrator::StageRate;
use crate::plant::{Base, Plant, Terms};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

impl<Pl, S: Sizes> ClosedLoop<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The controller's decision at the sampling instant `(t, x)` from the
    /// plant terms there and the force sensed `lam_meas`, into `ws.dec`; the
    /// plant's motion under it into `ws.first` and its first-stage rate and
    /// kick into `ws.held`.
    #[inline(always)]
    pub(super) fn sampled_first(
        &self,
        t: f64,
        terms: &Terms<S>,
        x: &LoopState<S>,
        lam_meas: &OVector<f64, S::C>,
        model: Option<&mut ModelBuffers<Pl, S>>,
        ws: &mut StepBuffers<S>,
    ) -> Result<()> {
        let StepBuffers {
            first,
            ctl,
            forces,
            dec,
            held,
            ..
        } = ws;
        self.reference.at_into(t, &mut first.r);
        let mt = self.controller_terms(t, (&x.pos, &x.nu), terms, model, ctl.normal())?;
        (self.controller).decide_into(
            Pl::KIND,
            t,
            mt,
            &x.ctrl,
            &first.r,
            lam_meas,
            ctl,
            dec,
            &mut first.mo,
        )?;
        let (k1, kick) = held.first_stage(self.integrator);
        let lam = Some(&mut first.lam);
        self.held_rate_into(terms, &dec.tau, t, &x.nu, forces, lam, k1, kick)?;
        check_finite(t, dec.tau.as_slice(), first.lam.as_slice())
    }

    /// The sample of the decision in `ws` (at `(t, x)`, the plant terms
    /// `terms`, the force sensed `lam_meas`), handed to `sink`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sampled_sample(
        &self,
        t: f64,
        terms: &Terms<S>,
        x: &LoopState<S>,
        lam_meas: &OVector<f64, S::C>,
        data: &mut Pl::Data,
        ws: &mut StepBuffers<S>,
        sink: impl SampleSink<S>,
    ) -> Result<()> {
        let StepBuffers {
            first,
            ctl,
            dec,
            held,
            e_lam,
            sample_scratch,
            ..
        } = ws;
        // the first stage's acceleration, in its rate
        let applied = (&dec.tau, &first.lam, lam_meas, &held.k[0].nu);
        let r = &first.r;
        let view = self.sample_view(
            t,
            terms,
            x,
            applied,
            r,
            &first.mo,
            ctl,
            data,
            sample_scratch,
        )?;
        sink.take_with(view, e_lam)
    }
}

impl<Pl, S: Sizes> Run<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// A sampled-mode step: the decision at `t_k`, the substeps under the
    /// held torque, and the force sensed at the next instant.
    #[inline(always)]
    pub(super) fn sampled_step(
        &mut self,
        ws: &mut StepBuffers<S>,
        substeps: usize,
        want: bool,
        sink: impl SampleSink<S>,
    ) -> Result<()> {
        let t = self.time();
        let lp = &self.closed_loop;
        let plant = &lp.plant;
        let data = &mut self.data;
        if self.instant.current().is_none() {
            // A run started in continuous mode keeps no terms: a fresh
            // evaluation.
            let x = &self.x;
            self.instant.keep_with(|terms| {
                (plant.evaluate_into(Base::Fresh, &x.pos, &x.nu, data, terms)).map_err(|e| e.at(t))
            })?;
        }
        let t_next = count(self.k + 1) * lp.step_len();
        let (terms, next_terms) = self.instant.current_and_next();
        self.limits_changed |= super::limits::watch(
            &mut self.limits,
            plant.joint_limits(),
            t,
            terms.q.as_slice(),
        );
        // The decision at t_k, from the terms there and the force sensed.
        lp.sampled_first(t, terms, &self.x, &self.lam_meas, self.model.as_mut(), ws)?;
        let at = (&self.x.ctrl.c_hat, ws.first.mo.robust_gain);
        lp.stiffness_watch(&mut self.stiffness, t, terms, at, &mut ws.ctl);
        if want {
            lp.sampled_sample(t, terms, &self.x, &self.lam_meas, data, ws, sink)?;
        }
        let StepBuffers {
            stage,
            forces,
            dec,
            held,
            start,
            end,
            next,
            lam_next,
            ..
        } = ws;
        // The substeps under the held torque, each from what is precomputed
        // at its start.
        start.pos.copy_from(&self.x.pos);
        start.nu.copy_from(&self.x.nu);
        let mut base = self.base;
        let first_substep = self.k * substeps as u64;
        for j in 0..substeps as u64 {
            let tj = if j == 0 {
                t
            } else {
                count(first_substep + j) * lp.dt
            };
            if j > 0 {
                std::mem::swap(start, end);
                base = plant.precompute(&start.pos);
                plant
                    .evaluate_into(
                        Base::At(&base),
                        &start.pos,
                        &start.nu,
                        data,
                        &mut stage.terms,
                    )
                    .map_err(|e| e.at(tj))?;
                let (k1, kick) = held.first_stage(lp.integrator);
                // the force of a substep after the first is read by nothing
                let terms = &stage.terms;
                lp.held_rate_into(terms, &dec.tau, tj, &start.nu, forces, None, k1, kick)?;
            }
            let mut held_stage = LaterStage {
                lp,
                base: &base,
                data: &mut *data,
                stage: &mut *stage,
                forces: &mut *forces,
                mode: Held(&dec.tau),
            };
            lp.integrator
                .step(tj, lp.dt, start, held, end, &mut held_stage)?;
        }
        let h = lp.step_len();
        next.pos.copy_from(&end.pos);
        next.nu.copy_from(&end.nu);
        next.ctrl.set_scaled(&self.x.ctrl, h, &dec.ctrl_rate);
        check_state(next, lp.max_state, t_next)?;
        // Everything of the next instant is computed before any of it is
        // kept, so that on error the run stays at the last good step. The
        // next decision reads a fresh evaluation, what a controller given the
        // measured state computes; what is precomputed there serves the next
        // step's stages.
        let at_next = plant.precompute(&next.pos);
        plant
            .evaluate_into(Base::At(&at_next), &next.pos, &next.nu, data, next_terms)
            .map_err(|e| e.at(t_next))?;
        lp.held_motion_into(
            next_terms,
            &dec.tau,
            t_next,
            forces,
            &mut stage.nu_dot,
            Some(lam_next),
        )?;
        self.base = at_next;
        // Copied rather than swapped: a swap of a fixed-size state moves it
        // twice, and every buffer copied from is written afresh next step.
        // The terms are not copied: their next buffer becomes the current.
        self.x.pos.copy_from(&next.pos);
        self.x.nu.copy_from(&next.nu);
        self.x.ctrl.copy_from(&next.ctrl);
        self.tau_held.copy_from(&dec.tau);
        self.instant.advance();
        self.lam_meas.copy_from(lam_next);
        self.k += 1;
        Ok(())
    }
}

/// What a later stage of a sampled-mode substep adds: the held torque.
struct Held<'a, M: Dim>(&'a OVector<f64, M>)
where
    DefaultAllocator: Allocator<M>;

/// A later stage of a sampled-mode substep: the plant under the held torque,
/// evaluated near the substep's start (for its motion alone).
impl<Pl, S: Sizes> StageRate<PlantState<S>> for &mut LaterStage<'_, Pl, S, Held<'_, S::M>>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    fn rate(&mut self, t: f64, x: &PlantState<S>, dx: &mut PlantState<S>) -> Result<()> {
        self.evaluate(true, t, &x.pos, &x.nu)?;
        // the force of a later stage is read by nothing: the motion alone
        let terms = &self.stage.terms;
        (self.lp).held_rate_into(terms, self.mode.0, t, &x.nu, self.forces, None, dx, None)
    }
}
