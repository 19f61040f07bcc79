//! What a step computes in, and the parts both modes share: every value of
//! a step lives in a [`StepBuffers`] allocated when the run starts, so that a
//! step allocates nothing (where the plant evaluates in place,
//! [`Plant::evaluate_into`]). One path for every size: a plant of fixed size
//! has its buffers of nalgebra's stack storage, a plant of dynamic size on the
//! heap.

use super::checks::check_qddot;
use super::sample::{Derived, SampleView};
use super::state::PlantState;
use super::{ClosedLoop, LoopState};
use crate::controller::{
    actuate_into, ControllerState, ControllerWorkspace, Decision, MotionCommand,
};
use crate::dims::{Sizes, SizesAllocator};
use crate::error::{Error, Result};
use crate::integrator::Stages;
use crate::plant::{Base, ConstraintKind, MotionWorkspace, Plant, Terms};
use crate::recorder::{Signal, Signals};
use crate::reference::RefSample;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};

/// The signals a sample computes rather than reads off the step's buffers.
pub(crate) const COMPUTED: Signals = Signals::of(&[
    Signal::Qddot,
    Signal::V,
    Signal::Residual,
    Signal::Delta,
    Signal::Nu,
    Signal::DeltaBar,
    Signal::Stiffness,
]);

/// One stage's values: the plant terms, the reference, the law's motion,
/// and the torque with the acceleration and force it produces.
#[derive(Clone, Debug)]
pub(crate) struct StageValues<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Held in the step's buffers themselves rather than boxed apart: a
    /// stage's terms are then buffers the compiler knows from the force
    /// buffers written between a stage's evaluation and its motion, so that
    /// it hands the terms to the motion in registers.
    pub(super) terms: Terms<S>,
    pub(super) r: RefSample<S::R, S::C>,
    pub(super) mo: MotionCommand<S>,
    pub(super) tau: OVector<f64, S::M>,
    pub(super) lam: OVector<f64, S::C>,
    pub(super) nu_dot: OVector<f64, S::R>,
}

impl<S: Sizes> StageValues<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The values of a plant of sizes `d` under a law of `estimates`
    /// estimates, every number zero.
    pub(super) fn new(d: &S, estimates: usize) -> Self {
        let terms = Terms::zeros(d);
        StageValues {
            r: RefSample::zeros(d.r(), d.c()),
            mo: MotionCommand::zeros(&terms, estimates),
            terms,
            tau: OVector::zeros_generic(d.m(), U1),
            lam: OVector::zeros_generic(d.c(), U1),
            nu_dot: OVector::zeros_generic(d.r(), U1),
        }
    }
}

impl<S: Sizes> StageValues<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// What a continuous-mode stage reads (the terms and the reference) and
    /// what it writes ([`StageOut`]), borrowed apart.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    pub(super) fn split(&mut self) -> ((&Terms<S>, &RefSample<S::R, S::C>), StageOut<'_, S>) {
        let out = StageOut {
            mo: &mut self.mo,
            tau: &mut self.tau,
            lam: &mut self.lam,
            nu_dot: &mut self.nu_dot,
        };
        ((&self.terms, &self.r), out)
    }
}

/// A later stage of either mode: the loop, what was precomputed at the
/// start of its step (or substep), the plant's data, the stage's buffers,
/// and what the mode adds (`E`: a continuous stage's controller buffers and
/// reference time, a sampled substep's held torque).
pub(super) struct LaterStage<'a, Pl, S: Sizes, E>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    pub(super) lp: &'a ClosedLoop<Pl, S>,
    pub(super) base: &'a Pl::Precomputed,
    pub(super) data: &'a mut Pl::Data,
    pub(super) stage: &'a mut StageValues<S>,
    pub(super) forces: &'a mut Forces<S>,
    pub(super) mode: E,
}

impl<Pl, S: Sizes, E> LaterStage<'_, Pl, S, E>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The plant terms at `(pos, nu)` (time `t`) into the stage's buffers,
    /// near what was precomputed at the start ([`Base::Near`]; with
    /// `motion_only`, [`Base::Motion`]: for the motion alone).
    #[inline(always)]
    pub(super) fn evaluate(
        &mut self,
        motion_only: bool,
        t: f64,
        pos: &OVector<f64, S::P>,
        nu: &OVector<f64, S::R>,
    ) -> Result<()> {
        let hint = if motion_only {
            Base::Motion(self.base)
        } else {
            Base::Near(self.base)
        };
        (self.lp.plant)
            .evaluate_into(hint, pos, nu, self.data, &mut self.stage.terms)
            .map_err(|e| e.at(t))
    }
}

/// The run's evaluation of the controller's model apart from the plant
/// ([`ClosedLoop::model`]): its terms at the measured state and its data.
#[derive(Clone, Debug)]
pub(crate) struct ModelBuffers<Pl, S: Sizes>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    pub(super) terms: Terms<S>,
    pub(super) data: Pl::Data,
}

impl<Pl, S: Sizes> ModelBuffers<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// The buffers of `model`, as at the start of a run.
    pub(super) fn new(model: &Pl) -> Self {
        ModelBuffers {
            terms: Terms::zeros(&model.dims()),
            data: model.data(),
        }
    }
}

/// What a continuous-mode stage writes: the law's motion, the torque, the
/// force and the acceleration.
pub(super) struct StageOut<'a, S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    pub(super) mo: &'a mut MotionCommand<S>,
    pub(super) tau: &'a mut OVector<f64, S::M>,
    pub(super) lam: &'a mut OVector<f64, S::C>,
    pub(super) nu_dot: &'a mut OVector<f64, S::R>,
}

/// The buffers of the force balance: the generalized force, the continuous
/// loop's affine force command, and the constrained solve's.
#[derive(Clone, Debug)]
pub(crate) struct Forces<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    pub(super) f: OVector<f64, S::N>,
    pub(super) jt: OMatrix<f64, S::N, S::C>,
    pub(super) jta: OVector<f64, S::N>,
    pub(super) a: OVector<f64, S::C>,
    pub(super) feed: OVector<f64, S::C>,
    pub(super) ones: OVector<f64, S::C>,
    pub(super) lam_c: OVector<f64, S::C>,
    pub(super) motion: MotionWorkspace<S>,
    /// The force loop's directions `J^T + J_m^T diag(feed - 1)` where the
    /// controller's model's `J_m` is not the plant's.
    pub(super) along: OMatrix<f64, S::N, S::C>,
}

/// Everything a step computes, allocated when its run starts.
#[derive(Clone, Debug)]
pub(crate) struct StepBuffers<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The instant's values (continuous mode's first stage; in sampled mode
    /// its terms are those of the next instant, until they are kept).
    pub(super) first: StageValues<S>,
    /// A later stage's.
    pub(super) stage: StageValues<S>,
    pub(super) ctl: ControllerWorkspace<S>,
    pub(super) forces: Forces<S>,
    pub(super) dec: Decision<S>,
    /// Sampled mode: a substep's stages, its start and its end.
    pub(super) held: Stages<PlantState<S>>,
    pub(super) start: PlantState<S>,
    pub(super) end: PlantState<S>,
    /// Continuous mode: a step's stages.
    pub(super) full: Stages<LoopState<S>>,
    /// The state a step ends at.
    pub(super) next: LoopState<S>,
    /// Sampled mode: the force sensed at the next instant.
    pub(super) lam_next: OVector<f64, S::C>,
    pub(super) e_lam: OVector<f64, S::C>,
    /// A sample's buffers: `W nu'`, `W' nu` and their sum `q''`.
    pub(super) sample_scratch: [OVector<f64, S::N>; 3],
}

impl<S: Sizes> StepBuffers<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The buffers for a plant of dimensions `d` and constraint kind `kind`,
    /// and states shaped like `x`.
    pub(crate) fn new(d: &S, x: &LoopState<S>, kind: ConstraintKind) -> Self {
        let plant = x.plant_part();
        let estimates = x.ctrl.c_hat.len();
        let mut ctl = ControllerWorkspace::new(d);
        ctl.act.size_for(kind, d.n().value(), d.m().value());
        StepBuffers {
            first: StageValues::new(d, estimates),
            stage: StageValues::new(d, estimates),
            ctl,
            forces: Forces {
                f: OVector::zeros_generic(d.n(), U1),
                jt: OMatrix::zeros_generic(d.n(), d.c()),
                jta: OVector::zeros_generic(d.n(), U1),
                a: OVector::zeros_generic(d.c(), U1),
                feed: OVector::zeros_generic(d.c(), U1),
                ones: OVector::repeat_generic(d.c(), U1, 1.0),
                lam_c: OVector::zeros_generic(d.c(), U1),
                motion: MotionWorkspace::new(d.n(), d.r()),
                along: OMatrix::zeros_generic(d.n(), d.c()),
            },
            dec: Decision {
                tau: OVector::zeros_generic(d.m(), U1),
                ctrl_rate: ControllerState::zeros(d.c(), estimates),
            },
            held: Stages::like(&plant),
            start: plant.clone(),
            end: plant,
            full: Stages::like(x),
            next: x.clone(),
            lam_next: OVector::zeros_generic(d.c(), U1),
            e_lam: OVector::zeros_generic(d.c(), U1),
            sample_scratch: [
                OVector::zeros_generic(d.n(), U1),
                OVector::zeros_generic(d.n(), U1),
                OVector::zeros_generic(d.n(), U1),
            ],
        }
    }
}

/// A run's [`StepBuffers`], boxed: a run of a plant of dynamic size moves
/// as a pointer.
pub(crate) type Buffers<S> = Box<StepBuffers<S>>;

/// The torque of an instant, the force under it, the force sensed and the
/// acceleration: what a sample records of the actuation.
pub(super) type Applied<'a, S> = (
    &'a OVector<f64, <S as Sizes>::M>,
    &'a OVector<f64, <S as Sizes>::C>,
    &'a OVector<f64, <S as Sizes>::C>,
    &'a OVector<f64, <S as Sizes>::R>,
);

impl<Pl, S: Sizes> ClosedLoop<Pl, S>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    /// `(nu', lambda)` under the generalized force `f` (before the
    /// disturbance, which is subtracted from it) at time `t`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn solve_motion(
        &self,
        terms: &Terms<S>,
        t: f64,
        f: &mut OVector<f64, S::N>,
        feed: &OVector<f64, S::C>,
        ws: &mut MotionWorkspace<S>,
        nu_dot: &mut OVector<f64, S::R>,
        lam: Option<&mut OVector<f64, S::C>>,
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

    /// `(nu', lambda)` of the plant at `terms` under the held torque `tau`,
    /// into `nu_dot` and `lam` (`None`: the motion alone): also the force the
    /// sensor reads at `terms` (time `t`) under the torque held before `t`.
    #[inline(always)]
    pub(super) fn held_motion_into(
        &self,
        terms: &Terms<S>,
        tau: &OVector<f64, S::M>,
        t: f64,
        fs: &mut Forces<S>,
        nu_dot: &mut OVector<f64, S::R>,
        lam: Option<&mut OVector<f64, S::C>>,
    ) -> Result<()> {
        self.plant.input_force_into(terms, tau, &mut fs.f);
        self.solve_motion(terms, t, &mut fs.f, &fs.ones, &mut fs.motion, nu_dot, lam)
    }

    /// The plant's rate at `terms` (velocity `nu`, time `t`) under the held
    /// torque `tau` into `dx` (its acceleration `nu'` into `dx.nu`, where the
    /// integrator reads it), its force into `lam` where one is given (`None`:
    /// the motion alone; [`ClosedLoop::held_motion_into`]), and, for a
    /// substep's first stage of a method that reads it, the kick into `kick`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn held_rate_into(
        &self,
        terms: &Terms<S>,
        tau: &OVector<f64, S::M>,
        t: f64,
        nu: &OVector<f64, S::R>,
        fs: &mut Forces<S>,
        lam: Option<&mut OVector<f64, S::C>>,
        dx: &mut PlantState<S>,
        kick: Option<&mut PlantState<S>>,
    ) -> Result<()> {
        self.held_motion_into(terms, tau, t, fs, &mut dx.nu, lam)?;
        self.plant.position_rate_into(terms, nu, &mut dx.pos);
        if let Some(kick) = kick {
            self.plant.position_rate_into(terms, &dx.nu, &mut kick.pos);
            kick.nu.fill(0.0);
        }
        Ok(())
    }

    /// The terms the controller reads at the state `(pos, nu)` whose plant
    /// terms are `terms`: the plant's own, or where the loop has a model of
    /// its own ([`ClosedLoop::model`]), the model's there (a fresh
    /// evaluation, into `mb`) with its constraint value at the plant's `q`
    /// into `phi`. `phi_dot` gets `J q'` with the controller's `J` and the
    /// plant's true `q'`, which crosses a model's surface where that is not
    /// the plant's.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    pub(super) fn controller_terms<'t>(
        &self,
        t: f64,
        (pos, nu): (&OVector<f64, S::P>, &OVector<f64, S::R>),
        terms: &'t Terms<S>,
        mb: Option<&'t mut ModelBuffers<Pl, S>>,
        (phi, phi_dot): (&mut OVector<f64, S::C>, &mut OVector<f64, S::C>),
    ) -> Result<&'t Terms<S>> {
        let mt = match (&self.model, mb) {
            (Some(model), Some(mb)) => {
                (model.evaluate_measured_into(&terms.q, pos, nu, &mut mb.data, &mut mb.terms))
                    .map_err(|e| e.at(t))?;
                (model.constraint_value_into(&terms.q, &mb.terms, &mut mb.data, phi))
                    .map_err(|e| e.at(t))?;
                &mb.terms
            }
            _ => terms,
        };
        crate::controller::law::task::normal_rate_into(mt, &terms.qdot, phi_dot);
        Ok(mt)
    }

    /// The continuous closed loop's right-hand side at `(t, x)`: from the
    /// plant terms and the reference there (and the controller's model's,
    /// evaluated into `model` where the loop has one), the law's motion and
    /// the actuation into `out` (the force loop `tau -> lambda -> tau`
    /// solved exactly), the rate into `dx` and, for a first stage, the kick
    /// into `kick`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn continuous_rate_into(
        &self,
        t: f64,
        x: &LoopState<S>,
        (terms, r): (&Terms<S>, &RefSample<S::R, S::C>),
        out: StageOut<'_, S>,
        ctl: &mut ControllerWorkspace<S>,
        model: Option<&mut ModelBuffers<Pl, S>>,
        fs: &mut Forces<S>,
        dx: &mut LoopState<S>,
        kick: Option<&mut LoopState<S>>,
    ) -> Result<()> {
        let StageOut {
            mo,
            tau,
            lam,
            nu_dot,
        } = out;
        let mt = self.controller_terms(t, (&x.pos, &x.nu), terms, model, ctl.normal())?;
        self.controller.motion_into(t, mt, &x.ctrl, r, ctl, mo)?;
        match Pl::KIND {
            // A mixed plant: the force loop solved with `u - J^T a` in place of
            // `B tau = u - J_h^T lambda_c - J_n^T w` (the rolling rows' `a` is 0
            // and their feed 1) gives the same `nu'` and `lambda_h`, and the
            // rolling rows `lambda_n - w`, whose `w` the actuation gives.
            ConstraintKind::Holonomic | ConstraintKind::Mixed { .. } => {
                self.controller
                    .force_affine_into(r, &x.ctrl, ctl, &mut fs.a, &mut fs.feed);
                mt.j.transpose_to(&mut fs.jt);
                fs.jt.mul_to(&fs.a, &mut fs.jta);
                for i in 0..fs.f.nrows() {
                    fs.f[i] = mo.u[i] - fs.jta[i];
                }
                if std::ptr::eq(mt, terms) || mt.j == terms.j {
                    let lam = Some(&mut *lam);
                    self.solve_motion(terms, t, &mut fs.f, &fs.feed, &mut fs.motion, nu_dot, lam)?;
                } else {
                    // B tau = u - J_m^T (a - (feed - 1) lambda) with the
                    // model's J_m: the multiplier acts along J^T + J_m^T
                    // diag(feed - 1), still linear in it.
                    for k in 0..lam.nrows() {
                        for i in 0..fs.f.nrows() {
                            fs.along[(i, k)] = terms.j[(k, i)] + fs.jt[(i, k)] * (fs.feed[k] - 1.0);
                        }
                    }
                    self.disturbance.subtract_in_place(t, &mut fs.f);
                    if !(fs.motion).solve_along(terms, &fs.f, &fs.along, nu_dot, lam) {
                        return Err(Error::Singular {
                            matrix: "[D W, -(J^T + J_m^T K_lambda)]",
                            t,
                        });
                    }
                }
                for i in 0..lam.nrows() {
                    fs.lam_c[i] = fs.a[i] - (fs.feed[i] + -1.0) * lam[i];
                }
                actuate_into(Pl::KIND, mt, &mo.u, &fs.lam_c, t, &mut ctl.act, tau)?;
                if let ConstraintKind::Mixed { .. } = Pl::KIND {
                    let held = Pl::KIND.held(lam.nrows());
                    for (k, w) in ctl.act.ground_share(tau.nrows()).iter().enumerate() {
                        lam[held + k] += w;
                    }
                }
            }
            ConstraintKind::Nonholonomic => {
                fs.lam_c.fill(0.0);
                actuate_into(Pl::KIND, mt, &mo.u, &fs.lam_c, t, &mut ctl.act, tau)?;
                self.plant.input_force_into(terms, tau, &mut fs.f);
                let lam = Some(&mut *lam);
                self.solve_motion(terms, t, &mut fs.f, &fs.ones, &mut fs.motion, nu_dot, lam)?;
            }
        }
        match self.controller.force {
            Some(_) => {
                // the rolling rows' force is recorded, not held: no integral
                let held = Pl::KIND.held(lam.nrows());
                for i in 0..lam.nrows() {
                    dx.ctrl.e_int[i] = if i < held { lam[i] - r.lambda[i] } else { 0.0 };
                }
            }
            None => dx.ctrl.e_int.fill(0.0),
        }
        self.controller.offset_rates_into(&x.ctrl, &mut dx.ctrl);
        dx.ctrl.c_hat = mo.c_hat_rate;
        self.plant.position_rate_into(terms, &x.nu, &mut dx.pos);
        dx.nu.copy_from(nu_dot);
        if let Some(kick) = kick {
            kick.nu.fill(0.0);
            kick.ctrl.set_zero();
            self.plant.position_rate_into(terms, nu_dot, &mut kick.pos);
        }
        Ok(())
    }

    /// The sample at `(t, x)`, from the plant terms there, the actuation,
    /// the reference and the law's motion, as a view of them with what it
    /// computes besides (`q''` into `qd[2]`, in the buffers of `ctl` and
    /// `qd`). A signal left out of the record is not computed (NaN in its
    /// place).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sample_view<'a>(
        &self,
        t: f64,
        terms: &'a Terms<S>,
        x: &'a LoopState<S>,
        (tau, lam, lam_sensed, nu_dot): Applied<'a, S>,
        r: &'a RefSample<S::R, S::C>,
        mo: &'a MotionCommand<S>,
        ctl: &mut ControllerWorkspace<S>,
        data: &mut Pl::Data,
        qd: &'a mut [OVector<f64, S::N>; 3],
    ) -> Result<SampleView<'a, S>> {
        let derived = if self.signals.meets(COMPUTED) {
            self.computed_into(t, terms, x, nu_dot, mo, ctl, data, qd)?
        } else {
            // What a record of the step's own numbers asks: one test, not
            // one a signal.
            let qddot = &mut qd[2];
            qddot.fill(f64::NAN);
            Derived::none(qddot)
        };
        Ok(SampleView {
            t,
            q: &terms.q,
            qdot: &terms.qdot,
            tau,
            lam,
            lam_sensed,
            reference: r,
            e: &mo.e,
            s: &mo.s,
            ctrl: &x.ctrl,
            derived,
        })
    }

    /// The signals of [`COMPUTED`] the loop records at `(t, x)`, NaN for the
    /// others; `q''` into `qd[2]` (`W nu'` and `W' nu` into the others).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn computed_into<'a>(
        &self,
        t: f64,
        terms: &Terms<S>,
        x: &LoopState<S>,
        nu_dot: &OVector<f64, S::R>,
        mo: &MotionCommand<S>,
        ctl: &mut ControllerWorkspace<S>,
        data: &mut Pl::Data,
        qd: &'a mut [OVector<f64, S::N>; 3],
    ) -> Result<Derived<'a, S>> {
        let want = |sig| self.signals.has(sig);
        let residual = if want(Signal::Residual) {
            self.plant.residual(terms, data).map_err(|e| e.at(t))?
        } else {
            f64::NAN
        };
        let [wa, wdnu, qddot] = qd;
        if want(Signal::Qddot) {
            terms.w.mul_to(nu_dot, wa);
            terms.w_dot.mul_to(&terms.nu, wdnu);
            for i in 0..qddot.nrows() {
                qddot[i] = wa[i] + wdnu[i];
            }
            check_qddot(t, qddot)?;
        } else {
            qddot.fill(f64::NAN);
        }
        let v = if want(Signal::V) {
            self.controller.lyapunov_into(terms, &mo.s, &x.ctrl, ctl)
        } else {
            f64::NAN
        };
        let delta = if want(Signal::Delta) {
            self.controller.delta.at(t)
        } else {
            f64::NAN
        };
        let nu = if want(Signal::Nu) {
            self.controller.rate_bound_into(t, terms, ctl)
        } else {
            f64::NAN
        };
        let delta_bar = if want(Signal::DeltaBar) {
            self.controller.delta_bar(t)
        } else {
            f64::NAN
        };
        let stiffness = if want(Signal::Stiffness) {
            self.stiffness_ratio(terms, mo.robust_gain, &mut ctl.stiff)
        } else {
            f64::NAN
        };
        Ok(Derived {
            qddot,
            v,
            residual,
            delta,
            nu,
            delta_bar,
            stiffness,
        })
    }
}
