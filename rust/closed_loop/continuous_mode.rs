//! Continuous mode: the controller inside the differential equation, the
//! force loop `tau -> lambda -> tau` solved exactly at every stage
//! ([`ClosedLoop::continuous_rate_into`]).

use super::checks::{check_finite, check_state};
use super::sample::SampleSink;
use super::state::count;
use super::step::{Forces, StageOut, StageValues, StepBuffers};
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
        let (k1, kick) = (&mut full.k[0], &mut full.kick);
        let out = StageOut {
            mo: &mut first.mo,
            tau: &mut first.tau,
            lam: &mut first.lam,
            nu_dot: &mut first.nu_dot,
        };
        let at = (&first.terms, &first.r);
        self.continuous_rate_into(t, x, at, out, ctl, forces, k1, Some(kick))
    }

    /// The sample of the first stage in `ws` (at `(t, x)`) into `ws.sample`.
    #[inline(always)]
    pub(super) fn continuous_sample(
        &self,
        t: f64,
        x: &LoopState<S>,
        data: &mut Pl::Data,
        ws: &mut StepBuffers<S>,
    ) -> Result<()> {
        let StepBuffers {
            first,
            ctl,
            sample,
            qddot,
            ..
        } = ws;
        check_finite(t, first.tau.as_slice(), first.lam.as_slice())?;
        let applied = (&first.tau, &first.lam, &first.lam, &first.nu_dot);
        self.sample_into(
            t,
            &first.terms,
            x,
            applied,
            &first.r,
            &first.mo,
            ctl,
            data,
            sample,
            qddot,
        )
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
        let limits = plant.joint_limits();
        if !limits.is_empty() {
            self.limits_changed |=
                super::limits::watch(&mut self.limits, limits, t, terms.q.as_slice());
        }
        lp.continuous_first(t, &self.x, ws)?;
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
        {
            let (terms, c_hat) = (&first.terms, &self.x.ctrl.c_hat);
            let gain = first.mo.robust_gain;
            let parts = (&ctl.nu_r, &ctl.nu_r_dot, &ctl.gram[0], &mut ctl.law);
            lp.stiffness_watch_with(&mut self.stiffness, t, terms, gain, &mut ctl.stiff, || {
                lp.controller.gain_numerator_in(terms, c_hat, parts)
            });
        }
        let mut near = NearStart {
            lp,
            base: &base,
            data: &mut *data,
            stage,
            ctl,
            forces,
            reference_at: f64::NAN,
        };
        lp.integrator
            .step(t, lp.dt, &self.x, full, next, &mut near)?;
        check_state(next, lp.max_state, t_next)?;
        if want {
            lp.continuous_sample(t, &self.x, data, ws)?;
            sink.take_with(&ws.sample, &mut ws.e_lam)?;
        } else {
            check_finite(t, ws.first.tau.as_slice(), ws.first.lam.as_slice())?;
        }
        std::mem::swap(&mut self.x, &mut ws.next);
        self.k += 1;
        Ok(())
    }
}

/// A later stage of a continuous-mode step: the plant evaluated near the
/// step's start (from what was precomputed there), and the reference at
/// `t + h/2` computed once for the two RK4 stages there.
struct NearStart<'a, Pl, S: Sizes>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    lp: &'a ClosedLoop<Pl, S>,
    base: &'a Pl::Precomputed,
    data: &'a mut Pl::Data,
    stage: &'a mut StageValues<S>,
    ctl: &'a mut ControllerWorkspace<S>,
    forces: &'a mut Forces<S>,
    /// The time of the reference in `stage`.
    reference_at: f64,
}

impl<Pl, S: Sizes> StageRate<LoopState<S>> for &mut NearStart<'_, Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    fn rate(&mut self, t: f64, x: &LoopState<S>, dx: &mut LoopState<S>) -> Result<()> {
        let (lp, sv) = (self.lp, &mut *self.stage);
        (lp.plant.evaluate_into(
            Base::Near(self.base),
            &x.pos,
            &x.nu,
            self.data,
            &mut sv.terms,
        ))
        .map_err(|e| e.at(t))?;
        if self.reference_at != t {
            lp.reference.at_into(t, &mut sv.r);
            self.reference_at = t;
        }
        let out = StageOut {
            mo: &mut sv.mo,
            tau: &mut sv.tau,
            lam: &mut sv.lam,
            nu_dot: &mut sv.nu_dot,
        };
        let at = (&sv.terms, &sv.r);
        lp.continuous_rate_into(t, x, at, out, self.ctl, self.forces, dx, None)
    }
}
