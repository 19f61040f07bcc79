//! The loop of a plant of dynamic size, stepped in place: every value of a
//! step lives in a [`StepBuffers`] allocated when the run starts, so that a
//! step allocates nothing (where the plant evaluates in place,
//! [`Plant::evaluate_into`]). The arithmetic is the by-value loop's
//! ([`super::sampled_mode`], [`super::continuous_mode`]) operation for operation, so
//! the numbers are the same bit for bit. A plant of fixed size keeps the
//! by-value loop, whose values the compiler keeps in registers.

use super::checks::{check_finite, check_qddot, check_state};
use super::sample::SampleSinkInPlace;
use super::state::{count, PlantState};
use super::{ClosedLoop, LoopState, Run, Sample};
use crate::controller::{
    actuate_into, ControllerState, ControllerWorkspace, Decision, MotionCommand,
};
use crate::dims::{Dims, LoopAllocator, TermsAllocator};
use crate::error::{Error, Result};
use crate::integrator::Stages;
use crate::plant::{Base, ConstraintKind, MotionWorkspace, Plant, Terms};
use crate::recorder::Signal;
use crate::reference::RefSample;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1, U5};

/// One stage's values: the plant terms, the reference, the law's motion,
/// and the torque with the acceleration and force it produces.
#[derive(Clone, Debug)]
pub(crate) struct StageValues<N: Dim, M: Dim, R: Dim, C: Dim>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    terms: Terms<N, M, R, C>,
    r: RefSample<R, C>,
    mo: MotionCommand<N, R>,
    tau: OVector<f64, M>,
    lam: OVector<f64, C>,
    nu_dot: OVector<f64, R>,
}

impl<N: Dim, M: Dim, R: Dim, C: Dim> StageValues<N, M, R, C>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    fn new<P: Dim>(d: &Dims<N, M, R, C, P>) -> Self {
        StageValues {
            terms: Terms::zeros(d),
            r: RefSample {
                y: OVector::zeros_generic(d.r, U1),
                ydot: OVector::zeros_generic(d.r, U1),
                yddot: OVector::zeros_generic(d.r, U1),
                lambda: OVector::zeros_generic(d.c, U1),
            },
            mo: MotionCommand {
                u: OVector::zeros_generic(d.n, U1),
                e: OVector::zeros_generic(d.r, U1),
                s: OVector::zeros_generic(d.r, U1),
                c_hat_rate: OVector::<f64, U5>::zeros(),
                robust_gain: 0.0,
            },
            tau: OVector::zeros_generic(d.m, U1),
            lam: OVector::zeros_generic(d.c, U1),
            nu_dot: OVector::zeros_generic(d.r, U1),
        }
    }
}

/// The buffers of the force balance: the generalized force, the continuous
/// loop's affine force command, and the constrained solve's.
#[derive(Clone, Debug)]
pub(crate) struct Forces<N: Dim, M: Dim, R: Dim, C: Dim>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    f: OVector<f64, N>,
    jt: OMatrix<f64, N, C>,
    jta: OVector<f64, N>,
    a: OVector<f64, C>,
    feed: OVector<f64, C>,
    ones: OVector<f64, C>,
    lam_c: OVector<f64, C>,
    motion: MotionWorkspace<N, R>,
    _m: std::marker::PhantomData<M>,
}

/// Everything a step of a plant of dynamic size computes, allocated when
/// its run starts.
#[derive(Clone, Debug)]
pub(crate) struct StepBuffers<N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>
where
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// The instant's values (continuous mode's first stage; in sampled mode
    /// its terms are those of the next instant, until they are kept).
    first: StageValues<N, M, R, C>,
    /// A later stage's.
    stage: StageValues<N, M, R, C>,
    ctl: ControllerWorkspace<N, M, R, C>,
    forces: Forces<N, M, R, C>,
    dec: Decision<M, C>,
    /// Sampled mode: a substep's stages, its start and its end.
    held: Stages<PlantState<P, R>>,
    start: PlantState<P, R>,
    end: PlantState<P, R>,
    /// Continuous mode: a step's stages.
    full: Stages<LoopState<P, R, C>>,
    /// The state a step ends at.
    next: LoopState<P, R, C>,
    /// Sampled mode: the force sensed at the next instant.
    lam_next: OVector<f64, C>,
    sample: Sample<N, M, R, C>,
    e_lam: OVector<f64, C>,
    qddot: [OVector<f64, N>; 2],
}

impl<N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> StepBuffers<N, M, R, C, P>
where
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// The buffers for a plant of dimensions `d` and states shaped like `x`.
    pub(crate) fn new(d: &Dims<N, M, R, C, P>, x: &LoopState<P, R, C>) -> Self {
        let plant = x.plant_part();
        StepBuffers {
            first: StageValues::new(d),
            stage: StageValues::new(d),
            ctl: ControllerWorkspace::new(d),
            forces: Forces {
                f: OVector::zeros_generic(d.n, U1),
                jt: OMatrix::zeros_generic(d.n, d.c),
                jta: OVector::zeros_generic(d.n, U1),
                a: OVector::zeros_generic(d.c, U1),
                feed: OVector::zeros_generic(d.c, U1),
                ones: OVector::repeat_generic(d.c, U1, 1.0),
                lam_c: OVector::zeros_generic(d.c, U1),
                motion: MotionWorkspace::new(d.n, d.r),
                _m: std::marker::PhantomData,
            },
            dec: Decision {
                tau: OVector::zeros_generic(d.m, U1),
                ctrl_rate: ControllerState {
                    e_int: OVector::zeros_generic(d.c, U1),
                    c_hat: OVector::<f64, U5>::zeros(),
                },
            },
            held: Stages::like(&plant),
            start: plant.clone(),
            end: plant,
            full: Stages::like(x),
            next: x.clone(),
            lam_next: OVector::zeros_generic(d.c, U1),
            sample: Sample::zeros(d),
            e_lam: OVector::zeros_generic(d.c, U1),
            qddot: [
                OVector::zeros_generic(d.n, U1),
                OVector::zeros_generic(d.n, U1),
            ],
        }
    }
}

/// A run's [`StepBuffers`], where it has one.
pub(crate) type Buffers<N, M, R, C, P> = Option<Box<StepBuffers<N, M, R, C, P>>>;

/// The torque of an instant, the force under it, the force sensed and the
/// acceleration: what a sample records of the actuation.
type Applied<'a, M, R, C> = (
    &'a OVector<f64, M>,
    &'a OVector<f64, C>,
    &'a OVector<f64, C>,
    &'a OVector<f64, R>,
);

/// Whether a plant of these dimensions is stepped in place: one of dynamic
/// size (a fixed one's check folds to a constant).
#[inline(always)]
pub(crate) fn in_place<N: Dim>() -> bool {
    N::try_to_usize().is_none()
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> ClosedLoop<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// `(nu', lambda)` under the generalized force `f` (before the
    /// disturbance, which is subtracted from it) at time `t`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn solve_motion(
        &self,
        terms: &Terms<N, M, R, C>,
        t: f64,
        f: &mut OVector<f64, N>,
        feed: &OVector<f64, C>,
        ws: &mut MotionWorkspace<N, R>,
        nu_dot: &mut OVector<f64, R>,
        lam: &mut OVector<f64, C>,
    ) -> Result<()> {
        self.disturbance.subtract_in_place(t, f);
        if self
            .plant
            .constrained_motion_into(terms, f, feed, ws, nu_dot, lam)
        {
            Ok(())
        } else {
            Err(Error::Singular {
                matrix: "[D W, -J^T (1 + K_lambda)]",
                t,
            })
        }
    }

    /// [`ClosedLoop::held_motion`] into `nu_dot` and `lam`.
    #[inline(always)]
    fn held_motion_into(
        &self,
        terms: &Terms<N, M, R, C>,
        tau: &OVector<f64, M>,
        t: f64,
        fs: &mut Forces<N, M, R, C>,
        nu_dot: &mut OVector<f64, R>,
        lam: &mut OVector<f64, C>,
    ) -> Result<()> {
        self.plant.input_force_into(terms, tau, &mut fs.f);
        self.solve_motion(terms, t, &mut fs.f, &fs.ones, &mut fs.motion, nu_dot, lam)
    }

    /// [`ClosedLoop::continuous_rate_at`] in place: from the terms and the
    /// reference in `sv`, the law's motion and the actuation into `sv`, the
    /// rate into `dx` and, for a first stage, the kick into `kick`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn continuous_rate_into(
        &self,
        t: f64,
        x: &LoopState<P, R, C>,
        sv: &mut StageValues<N, M, R, C>,
        ctl: &mut ControllerWorkspace<N, M, R, C>,
        fs: &mut Forces<N, M, R, C>,
        dx: &mut LoopState<P, R, C>,
        kick: Option<&mut LoopState<P, R, C>>,
    ) -> Result<()> {
        let StageValues {
            terms,
            r,
            mo,
            tau,
            lam,
            nu_dot,
        } = sv;
        self.controller.motion_into(t, terms, &x.ctrl, r, ctl, mo)?;
        match Pl::KIND {
            ConstraintKind::Holonomic => {
                self.controller
                    .force_affine_into(r, &x.ctrl, &mut fs.a, &mut fs.feed);
                terms.j.transpose_to(&mut fs.jt);
                fs.jt.mul_to(&fs.a, &mut fs.jta);
                for i in 0..fs.f.nrows() {
                    fs.f[i] = mo.u[i] - fs.jta[i];
                }
                self.solve_motion(terms, t, &mut fs.f, &fs.feed, &mut fs.motion, nu_dot, lam)?;
                for i in 0..lam.nrows() {
                    fs.lam_c[i] = fs.a[i] - (fs.feed[i] + -1.0) * lam[i];
                }
                actuate_into(Pl::KIND, terms, &mo.u, &fs.lam_c, t, &mut ctl.act, tau)?;
            }
            ConstraintKind::Nonholonomic => {
                fs.lam_c.fill(0.0);
                actuate_into(Pl::KIND, terms, &mo.u, &fs.lam_c, t, &mut ctl.act, tau)?;
                self.plant.input_force_into(terms, tau, &mut fs.f);
                self.solve_motion(terms, t, &mut fs.f, &fs.ones, &mut fs.motion, nu_dot, lam)?;
            }
        }
        match self.controller.force {
            Some(_) => {
                for i in 0..lam.nrows() {
                    dx.ctrl.e_int[i] = lam[i] - r.lambda[i];
                }
            }
            None => dx.ctrl.e_int.fill(0.0),
        }
        dx.ctrl.c_hat = mo.c_hat_rate;
        self.plant.position_rate_into(terms, &x.nu, &mut dx.pos);
        dx.nu.copy_from(nu_dot);
        if let Some(kick) = kick {
            kick.nu.fill(0.0);
            kick.ctrl.e_int.fill(0.0);
            kick.ctrl.c_hat.fill(0.0);
            self.plant.position_rate_into(terms, nu_dot, &mut kick.pos);
        }
        Ok(())
    }

    /// [`ClosedLoop::sample`] into `out`, in the buffers of `ctl` and `qd`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn sample_into(
        &self,
        t: f64,
        terms: &Terms<N, M, R, C>,
        x: &LoopState<P, R, C>,
        (tau, lam, lam_sensed, nu_dot): Applied<'_, M, R, C>,
        r: &RefSample<R, C>,
        mo: &MotionCommand<N, R>,
        ctl: &mut ControllerWorkspace<N, M, R, C>,
        data: &mut Pl::Data,
        out: &mut Sample<N, M, R, C>,
        qd: &mut [OVector<f64, N>; 2],
    ) -> Result<()> {
        let want = |sig| self.signals.has(sig);
        out.residual = if want(Signal::Residual) {
            self.plant.residual(terms, data).map_err(|e| e.at(t))?
        } else {
            f64::NAN
        };
        if want(Signal::Qddot) {
            let [wa, wdnu] = qd;
            terms.w.mul_to(nu_dot, wa);
            terms.w_dot.mul_to(&terms.nu, wdnu);
            for i in 0..out.qddot.nrows() {
                out.qddot[i] = wa[i] + wdnu[i];
            }
            check_qddot(t, &out.qddot)?;
        } else {
            out.qddot.fill(f64::NAN);
        }
        out.t = t;
        out.q.copy_from(&terms.q);
        out.qdot.copy_from(&terms.qdot);
        out.tau.copy_from(tau);
        out.lam.copy_from(lam);
        out.lam_sensed.copy_from(lam_sensed);
        out.reference.y.copy_from(&r.y);
        out.reference.ydot.copy_from(&r.ydot);
        out.reference.yddot.copy_from(&r.yddot);
        out.reference.lambda.copy_from(&r.lambda);
        out.e.copy_from(&mo.e);
        out.s.copy_from(&mo.s);
        out.ctrl.e_int.copy_from(&x.ctrl.e_int);
        out.ctrl.c_hat = x.ctrl.c_hat;
        out.v = if want(Signal::V) {
            self.controller.lyapunov_into(terms, &mo.s, &x.ctrl, ctl)
        } else {
            f64::NAN
        };
        out.delta = if want(Signal::Delta) {
            self.controller.delta.at(t)
        } else {
            f64::NAN
        };
        out.nu = if want(Signal::Nu) {
            self.controller.rate_bound_into(t, terms, ctl)
        } else {
            f64::NAN
        };
        out.delta_bar = if want(Signal::DeltaBar) {
            self.controller.delta_bar(t)
        } else {
            f64::NAN
        };
        out.stiffness = if want(Signal::Stiffness) {
            self.stiffness_ratio_with(terms, mo.robust_gain, &mut ctl.stiff)
        } else {
            f64::NAN
        };
        Ok(())
    }
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> Run<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// A continuous-mode step in place (what [`Run::step_inner`] does by value).
    #[inline(always)]
    pub(super) fn continuous_in_place(
        &mut self,
        ws: &mut StepBuffers<N, M, R, C, P>,
        want: bool,
        sink: impl SampleSinkInPlace<N, M, R, C>,
    ) -> Result<()> {
        let t = self.time();
        let lp = &self.closed_loop;
        let plant = &lp.plant;
        let data = &mut self.data;
        let t_next = count(self.k + 1) * lp.step_len();
        let StepBuffers {
            first,
            stage,
            ctl,
            forces,
            full,
            next,
            sample,
            e_lam,
            qddot,
            ..
        } = ws;
        // The first stage is the instant itself, evaluated afresh; the later
        // ones near it, from what was precomputed there, and the reference at
        // t + h/2 computed once for the two RK4 stages there.
        let base = plant.precompute(&self.x.pos);
        plant
            .evaluate_into(
                Base::At(&base),
                &self.x.pos,
                &self.x.nu,
                data,
                &mut first.terms,
            )
            .map_err(|e| e.at(t))?;
        let limits = plant.joint_limits();
        if !limits.is_empty() {
            self.limits_changed |=
                super::limits::watch(&mut self.limits, limits, t, first.terms.q.as_slice());
        }
        lp.reference.at_into(t, &mut first.r);
        let (k1, kick) = (&mut full.k[0], &mut full.kick);
        lp.continuous_rate_into(t, &self.x, first, ctl, forces, k1, Some(kick))?;
        // Checked before the step is taken, so that a step that then fails
        // still has its crossing.
        {
            let (terms, ctrl, r) = (&first.terms, &self.x.ctrl, &first.r);
            let gain = first.mo.robust_gain;
            lp.stiffness_watch_with(&mut self.stiffness, t, terms, gain, &mut ctl.stiff, || {
                lp.controller.gain_numerator(terms, ctrl, r)
            });
        }
        let mut reference_at = f64::NAN;
        lp.integrator
            .step_in_place(t, lp.dt, &self.x, full, next, |ts, xs, dx| {
                plant
                    .evaluate_into(Base::Near(&base), &xs.pos, &xs.nu, data, &mut stage.terms)
                    .map_err(|e| e.at(ts))?;
                if reference_at != ts {
                    lp.reference.at_into(ts, &mut stage.r);
                    reference_at = ts;
                }
                lp.continuous_rate_into(ts, xs, stage, ctl, forces, dx, None)
            })?;
        check_state(next, lp.max_state, t_next)?;
        check_finite(t, first.tau.as_slice(), first.lam.as_slice())?;
        if want {
            let applied = (&first.tau, &first.lam, &first.lam, &first.nu_dot);
            lp.sample_into(
                t,
                &first.terms,
                &self.x,
                applied,
                &first.r,
                &first.mo,
                ctl,
                data,
                sample,
                qddot,
            )?;
            sink.take_with(sample, e_lam)?;
        }
        std::mem::swap(&mut self.x, next);
        self.k += 1;
        Ok(())
    }

    /// A sampled-mode step in place (what [`Run::step_inner`] does by value).
    #[inline(always)]
    pub(super) fn sampled_in_place(
        &mut self,
        ws: &mut StepBuffers<N, M, R, C, P>,
        substeps: usize,
        want: bool,
        sink: impl SampleSinkInPlace<N, M, R, C>,
    ) -> Result<()> {
        let t = self.time();
        if self.terms.is_none() {
            // A run started in continuous mode keeps no terms: a fresh
            // evaluation, as the by-value step makes.
            let x = &self.x;
            let fresh =
                (self.closed_loop.plant).terms_at(Base::Fresh, &x.pos, &x.nu, &mut self.data);
            self.terms = Some(fresh.map_err(|e| e.at(t))?);
        }
        let lp = &self.closed_loop;
        let plant = &lp.plant;
        let data = &mut self.data;
        let t_next = count(self.k + 1) * lp.step_len();
        let StepBuffers {
            first,
            stage,
            ctl,
            forces,
            dec,
            held,
            start,
            end,
            next,
            lam_next,
            sample,
            e_lam,
            qddot,
            ..
        } = ws;
        let Some(terms) = self.terms.as_ref() else {
            unreachable!("evaluated above")
        };
        let limits = plant.joint_limits();
        if !limits.is_empty() {
            self.limits_changed |=
                super::limits::watch(&mut self.limits, limits, t, terms.q.as_slice());
        }
        // The decision at t_k, from the terms there and the force sensed.
        lp.reference.at_into(t, &mut first.r);
        lp.controller.decide_into(
            Pl::KIND,
            t,
            terms,
            &self.x.ctrl,
            &first.r,
            &self.lam_meas,
            ctl,
            dec,
            &mut first.mo,
        )?;
        lp.held_motion_into(
            terms,
            &dec.tau,
            t,
            forces,
            &mut first.nu_dot,
            &mut first.lam,
        )?;
        plant.position_rate_into(terms, &self.x.nu, &mut held.k[0].pos);
        held.k[0].nu.copy_from(&first.nu_dot);
        plant.position_rate_into(terms, &first.nu_dot, &mut held.kick.pos);
        held.kick.nu.fill(0.0);
        check_finite(t, dec.tau.as_slice(), first.lam.as_slice())?;
        {
            let (ctrl, r) = (&self.x.ctrl, &first.r);
            let gain = first.mo.robust_gain;
            lp.stiffness_watch_with(&mut self.stiffness, t, terms, gain, &mut ctl.stiff, || {
                lp.controller.gain_numerator(terms, ctrl, r)
            });
        }
        if want {
            let applied = (&dec.tau, &first.lam, &self.lam_meas, &first.nu_dot);
            lp.sample_into(
                t, terms, &self.x, applied, &first.r, &first.mo, ctl, data, sample, qddot,
            )?;
            sink.take_with(sample, e_lam)?;
        }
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
                let sv = &mut *stage;
                lp.held_motion_into(&sv.terms, &dec.tau, tj, forces, &mut sv.nu_dot, &mut sv.lam)?;
                plant.position_rate_into(&sv.terms, &start.nu, &mut held.k[0].pos);
                held.k[0].nu.copy_from(&sv.nu_dot);
                plant.position_rate_into(&sv.terms, &sv.nu_dot, &mut held.kick.pos);
                held.kick.nu.fill(0.0);
            }
            let tau = &dec.tau;
            lp.integrator
                .step_in_place(tj, lp.dt, start, held, end, |ts, xs, dx| {
                    plant
                        .evaluate_into(Base::Motion(&base), &xs.pos, &xs.nu, data, &mut stage.terms)
                        .map_err(|e| e.at(ts))?;
                    let sv = &mut *stage;
                    lp.held_motion_into(&sv.terms, tau, ts, forces, &mut sv.nu_dot, &mut sv.lam)?;
                    plant.position_rate_into(&sv.terms, &xs.nu, &mut dx.pos);
                    dx.nu.copy_from(&sv.nu_dot);
                    Ok(())
                })?;
        }
        let h = lp.step_len();
        next.pos.copy_from(&end.pos);
        next.nu.copy_from(&end.nu);
        for i in 0..next.ctrl.e_int.nrows() {
            next.ctrl.e_int[i] = self.x.ctrl.e_int[i] + dec.ctrl_rate.e_int[i] * h;
        }
        next.ctrl.c_hat = self.x.ctrl.c_hat + dec.ctrl_rate.c_hat * h;
        check_state(next, lp.max_state, t_next)?;
        // Everything of the next instant is computed before any of it is
        // kept, so that on error the run stays at the last good step.
        let at_next = plant.precompute(&next.pos);
        plant
            .evaluate_into(
                Base::At(&at_next),
                &next.pos,
                &next.nu,
                data,
                &mut first.terms,
            )
            .map_err(|e| e.at(t_next))?;
        lp.held_motion_into(
            &first.terms,
            &dec.tau,
            t_next,
            forces,
            &mut stage.nu_dot,
            lam_next,
        )?;
        self.base = at_next;
        std::mem::swap(&mut self.x, next);
        std::mem::swap(&mut self.tau_held, &mut dec.tau);
        if let Some(kept) = self.terms.as_mut() {
            std::mem::swap(kept, &mut first.terms);
        }
        std::mem::swap(&mut self.lam_meas, lam_next);
        self.k += 1;
        Ok(())
    }
}
