//! The closed loop: plant, controller, reference and disturbance, run in
//! one of the two modes of DESIGN.md.
//!
//! - continuous: the controller is part of the differential equation; the
//!   ideal force sensor makes `tau -> lambda -> tau` algebraic, and the loop
//!   solves it exactly (it is linear in `lambda`);
//! - sampled: at `t_k` the controller reads `q_k`, `q'_k` and
//!   `lambda(t_k-)` (the force under the torque held over the previous
//!   period; zero torque before the start), holds `tau_k` for one period
//!   while the plant advances by substeps, and its own states advance by
//!   forward Euler over the period.
//!
//! Time is always `k * step` from an integer count.

use crate::controller::{actuate, Controller, ControllerState, Decision, Motion};
use crate::disturbance::Disturbance;
use crate::error::{Error, Num, Result};
use crate::integrator::{Integrator, OdeState, Rate, RightHandSide};
use crate::plant::{ConstraintKind, Plant, Terms};
use crate::recorder::{Record, Row, Signal, Signals};
use crate::reference::{RefSample, Reference};
use nalgebra::SVector;

/// A step or substep count as a float, the same value as `k as f64` for every
/// count a run reaches (below 2^63): through `i64`, which x86-64 converts in
/// one instruction where `u64` takes a branch and several.
#[inline(always)]
fn count(k: u64) -> f64 {
    k as i64 as f64
}

/// The integrated state: the plant's reduced state and the controller's own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopState<const P: usize, const R: usize, const C: usize> {
    /// Position state (`q1`, or `q`).
    pub pos: SVector<f64, P>,
    /// Reduced velocity (`q1'`, or `z'`).
    pub nu: SVector<f64, R>,
    /// Force integral and bound estimates.
    pub ctrl: ControllerState<C>,
}

impl<const P: usize, const R: usize, const C: usize> OdeState for LoopState<P, R, C> {
    #[inline]
    fn add_scaled(&self, h: f64, k: &Self) -> Self {
        LoopState {
            pos: self.pos + k.pos * h,
            nu: self.nu + k.nu * h,
            ctrl: self.ctrl.add_scaled(h, &k.ctrl),
        }
    }
}

impl<const P: usize, const R: usize, const C: usize> LoopState<P, R, C> {
    fn zero() -> Self {
        LoopState {
            pos: SVector::zeros(),
            nu: SVector::zeros(),
            ctrl: ControllerState {
                e_int: SVector::zeros(),
                c_hat: SVector::zeros(),
            },
        }
    }
}

/// The plant's part of the state: what a sampled-mode substep integrates
/// (the controller's states stay put over the period).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PlantState<const P: usize, const R: usize> {
    pos: SVector<f64, P>,
    nu: SVector<f64, R>,
}

impl<const P: usize, const R: usize> OdeState for PlantState<P, R> {
    #[inline]
    fn add_scaled(&self, h: f64, k: &Self) -> Self {
        PlantState {
            pos: self.pos + k.pos * h,
            nu: self.nu + k.nu * h,
        }
    }
}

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

/// Everything recorded at one instant; a signal the loop does not record
/// ([`ClosedLoop::signals`]) is NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize, const M: usize, const R: usize, const C: usize> {
    /// Time (s).
    pub t: f64,
    /// `q`.
    pub q: SVector<f64, N>,
    /// `q'`.
    pub qdot: SVector<f64, N>,
    /// `q''` from (1).
    pub qddot: SVector<f64, N>,
    /// Torque applied from this instant on.
    pub tau: SVector<f64, M>,
    /// Exact constraint force multiplier under `tau`.
    pub lam: SVector<f64, C>,
    /// The force the controller read: `lambda(t-)` under the torque held
    /// before this instant (sampled mode); `lam` in continuous mode.
    pub lam_sensed: SVector<f64, C>,
    /// Reference at this instant.
    pub reference: RefSample<R, C>,
    /// Tracking error `e`.
    pub e: SVector<f64, R>,
    /// Filtered error `s`.
    pub s: SVector<f64, R>,
    /// Controller state at this instant.
    pub ctrl: ControllerState<C>,
    /// Lyapunov function.
    pub v: f64,
    /// Constraint residual.
    pub residual: f64,
    /// `delta(t)` of the law.
    pub delta: f64,
    /// The rate `nu` at this instant: Theorems 1 and 2 for the robust laws
    /// and the baselines, 3 and 4 for the adaptive laws
    /// ([`Controller::rate_bound`]).
    pub nu: f64,
    /// `delta_bar(t)` ([`Controller::delta_bar`]; NaN where unknown).
    pub delta_bar: f64,
}

impl<const N: usize, const M: usize, const R: usize, const C: usize> Sample<N, M, R, C> {
    #[inline(always)]
    fn push_to(&self, rec: &mut Record) -> Result<()> {
        let e_lam = self.lam - self.reference.lambda;
        rec.push(Row {
            t: self.t,
            q: self.q.as_slice(),
            qdot: self.qdot.as_slice(),
            qddot: self.qddot.as_slice(),
            tau: self.tau.as_slice(),
            lam: self.lam.as_slice(),
            e_lam: e_lam.as_slice(),
            e_lam_int: self.ctrl.e_int.as_slice(),
            lam_sensed: self.lam_sensed.as_slice(),
            desired: self.reference.y.as_slice(),
            e: self.e.as_slice(),
            s: self.s.as_slice(),
            c_hat: self.ctrl.c_hat.as_slice(),
            v: self.v,
            residual: self.residual,
            delta: self.delta,
            nu: self.nu,
            delta_bar: self.delta_bar,
        })
    }
}

/// Where a step hands the sample of the instant it starts from: a record
/// appends it, an `Option` holds it. A trait rather than a closure so that
/// the push is inlined into the loop (closures cannot be marked so).
trait Keep<S> {
    fn keep(self, s: &S) -> Result<()>;
}

impl<const N: usize, const M: usize, const R: usize, const C: usize> Keep<Sample<N, M, R, C>>
    for &mut Record
{
    #[inline(always)]
    fn keep(self, s: &Sample<N, M, R, C>) -> Result<()> {
        s.push_to(self)
    }
}

impl<S: Copy> Keep<S> for &mut Option<S> {
    #[inline(always)]
    fn keep(self, s: &S) -> Result<()> {
        *self = Some(*s);
        Ok(())
    }
}

/// What the continuous right-hand side computes at one state besides the
/// rate: enough to build the [`Sample`] of a recorded instant.
#[derive(Clone, Copy, Debug)]
pub struct Stage<const N: usize, const M: usize, const R: usize, const C: usize> {
    terms: Terms<N, M, R, C>,
    applied: Applied<M, R, C>,
    reference: RefSample<R, C>,
    motion: Motion<N, R>,
}

/// A plant under a controller, with its reference and disturbance.
#[derive(Clone, Debug)]
pub struct ClosedLoop<
    Pl,
    const N: usize,
    const M: usize,
    const R: usize,
    const C: usize,
    const P: usize,
> {
    /// The plant.
    pub plant: Pl,
    /// The controller.
    pub controller: Controller<N, R, C>,
    /// The reference.
    pub reference: Reference<R, C>,
    /// The disturbance `d(t)` of (1).
    pub disturbance: Disturbance<N>,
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

impl<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>
    ClosedLoop<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
{
    /// Checks that the sizes fit the constraint kind.
    pub fn check_sizes(&self) -> Result<()> {
        let ok = R + C == N
            && match Pl::KIND {
                ConstraintKind::Holonomic => M == N && self.controller.force.is_some(),
                ConstraintKind::Nonholonomic => M == R && self.controller.force.is_none(),
            };
        if ok {
            Ok(())
        } else {
            Err(Error::config(
                "plant",
                format!(
                    "inconsistent sizes n = {N}, m = {M}, n - l = {R}, l = {C} for a {:?} plant",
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

    /// `(nu', lambda)` under the generalized force `bt0` (before the
    /// disturbance), at time `t`.
    #[inline(always)]
    fn accelerations(
        &self,
        terms: &Terms<N, M, R, C>,
        bt0: SVector<f64, N>,
        feed: &SVector<f64, C>,
        t: f64,
    ) -> Result<(SVector<f64, R>, SVector<f64, C>)> {
        let f = self.disturbance.subtract_from(t, bt0);
        self.plant
            .constrained_motion(terms, &f, feed)
            .ok_or(Error::Singular {
                matrix: "[D W, -J^T (1 + K_lambda)]",
                t,
            })
    }

    #[inline(always)]
    fn sample(
        &self,
        t: f64,
        terms: &Terms<N, M, R, C>,
        x: &LoopState<P, R, C>,
        applied: Applied<M, R, C>,
        reference: RefSample<R, C>,
        mo: &Motion<N, R>,
    ) -> Result<Sample<N, M, R, C>> {
        // A signal left out of the record is not computed (NaN in its place).
        let want = |sig| self.signals.has(sig);
        // What can fail comes first, so that the sample is built in the
        // place it is returned in (building it and then moving it into `Ok`
        // copied all of it: 54 instructions a recorded step).
        let residual = if want(Signal::Residual) {
            self.plant.residual(terms).map_err(|e| e.at(t))?
        } else {
            f64::NAN
        };
        let qddot = if want(Signal::Qddot) {
            let qddot = terms.w * applied.nu_dot + terms.w_dot * terms.nu;
            // tau and lambda were checked where they were computed.
            check_qddot(t, &qddot)?;
            qddot
        } else {
            SVector::repeat(f64::NAN)
        };
        Ok(Sample {
            t,
            q: terms.q,
            qdot: terms.qdot,
            qddot,
            tau: applied.tau,
            lam: applied.lam,
            lam_sensed: applied.lam_sensed,
            reference,
            e: mo.e,
            s: mo.s,
            ctrl: x.ctrl,
            v: if want(Signal::V) {
                self.controller.lyapunov(terms, &mo.s, &x.ctrl)
            } else {
                f64::NAN
            },
            residual,
            delta: if want(Signal::Delta) {
                self.controller.delta.at(t)
            } else {
                f64::NAN
            },
            nu: if want(Signal::Nu) {
                self.controller.rate_bound(t, terms)
            } else {
                f64::NAN
            },
            delta_bar: if want(Signal::DeltaBar) {
                self.controller.delta_bar(t)
            } else {
                f64::NAN
            },
        })
    }

    /// The sample of a continuous-loop stage at `(t, x)`.
    fn stage_sample(
        &self,
        t: f64,
        x: &LoopState<P, R, C>,
        st: &Stage<N, M, R, C>,
    ) -> Result<Sample<N, M, R, C>> {
        check_finite(t, &st.applied)?;
        self.sample(t, &st.terms, x, st.applied, st.reference, &st.motion)
    }

    /// The continuous closed loop's right-hand side at `(t, x)`.
    #[inline]
    pub fn continuous_rate(
        &self,
        t: f64,
        x: &LoopState<P, R, C>,
    ) -> Result<Rate<LoopState<P, R, C>, Stage<N, M, R, C>>> {
        let terms = self.plant.evaluate(&x.pos, &x.nu).map_err(|e| e.at(t))?;
        self.continuous_rate_at(t, x, terms, self.reference.at(t))
    }

    /// [`ClosedLoop::continuous_rate`] from the plant terms at `x` and the
    /// reference at `t`.
    #[inline(always)]
    fn continuous_rate_at(
        &self,
        t: f64,
        x: &LoopState<P, R, C>,
        terms: Terms<N, M, R, C>,
        r: RefSample<R, C>,
    ) -> Result<Rate<LoopState<P, R, C>, Stage<N, M, R, C>>> {
        let mo = self.controller.motion(t, &terms, &x.ctrl, &r)?;
        let (tau, nu_dot, lam) = match Pl::KIND {
            ConstraintKind::Holonomic => {
                let (a, feed) = self.controller.force_affine(&r, &x.ctrl);
                let bt0 = mo.u - terms.j.transpose() * a;
                let (nu_dot, lam) = self.accelerations(&terms, bt0, &feed, t)?;
                let lam_c = a - (feed.add_scalar(-1.0)).component_mul(&lam);
                (actuate(Pl::KIND, &terms, &mo.u, &lam_c, t)?, nu_dot, lam)
            }
            ConstraintKind::Nonholonomic => {
                let tau = actuate(Pl::KIND, &terms, &mo.u, &SVector::zeros(), t)?;
                let (nu_dot, lam) = self.accelerations(
                    &terms,
                    self.plant.input_force(&terms, &tau),
                    &SVector::repeat(1.0),
                    t,
                )?;
                (tau, nu_dot, lam)
            }
        };
        let e_int_rate = self.controller.integral_rate(&lam, &r);
        let mut kick = LoopState::zero();
        kick.pos = self.plant.position_rate(&terms, &nu_dot);
        Ok(Rate {
            dx: LoopState {
                pos: self.plant.position_rate(&terms, &x.nu),
                nu: nu_dot,
                ctrl: ControllerState {
                    e_int: e_int_rate,
                    c_hat: mo.c_hat_rate,
                },
            },
            kick,
            out: Stage {
                terms,
                applied: Applied {
                    tau,
                    lam,
                    nu_dot,
                    lam_sensed: lam,
                },
                reference: r,
                motion: mo,
            },
        })
    }

    /// The plant alone under a held torque `tau`, at `terms` (whose reduced
    /// velocity is `nu`): the right-hand side of a sampled-mode substep.
    #[inline(always)]
    fn held_rate(
        &self,
        terms: &Terms<N, M, R, C>,
        t: f64,
        nu: &SVector<f64, R>,
        tau: &SVector<f64, M>,
    ) -> Result<Rate<PlantState<P, R>, ()>> {
        let (nu_dot, _) = self.held_motion(terms, tau, t)?;
        Ok(self.plant_rate(terms, nu, &nu_dot))
    }

    /// `(nu', lambda)` of the plant at `terms` under the held torque `tau`.
    #[inline(always)]
    fn held_motion(
        &self,
        terms: &Terms<N, M, R, C>,
        tau: &SVector<f64, M>,
        t: f64,
    ) -> Result<(SVector<f64, R>, SVector<f64, C>)> {
        self.accelerations(
            terms,
            self.plant.input_force(terms, tau),
            &SVector::repeat(1.0),
            t,
        )
    }

    /// The rate of the plant's state (and its semi-implicit kick) at `terms`.
    #[inline(always)]
    fn plant_rate(
        &self,
        terms: &Terms<N, M, R, C>,
        nu: &SVector<f64, R>,
        nu_dot: &SVector<f64, R>,
    ) -> Rate<PlantState<P, R>, ()> {
        Rate {
            dx: PlantState {
                pos: self.plant.position_rate(terms, nu),
                nu: *nu_dot,
            },
            kick: PlantState {
                pos: self.plant.position_rate(terms, nu_dot),
                nu: SVector::zeros(),
            },
            out: (),
        }
    }

    /// Sampled mode: the force the sensor reads at `terms` (time `t`) under
    /// the torque `tau` held before `t`.
    #[inline(always)]
    fn sense(
        &self,
        t: f64,
        terms: &Terms<N, M, R, C>,
        tau: &SVector<f64, M>,
    ) -> Result<SVector<f64, C>> {
        Ok(self.held_motion(terms, tau, t)?.1)
    }
}

/// The right-hand side of a sampled-mode substep: the plant under the held
/// torque, its later stages evaluated near the substep's start (a rotation
/// from the anchor made there).
struct Held<'a, Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>
where
    Pl: Plant<N, M, R, C, P>,
{
    lp: &'a ClosedLoop<Pl, N, M, R, C, P>,
    anchor: Pl::Anchor,
    tau: SVector<f64, M>,
}

impl<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>
    RightHandSide<PlantState<P, R>, ()> for &mut Held<'_, Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
{
    #[inline(always)]
    fn rate(&mut self, t: f64, x: &PlantState<P, R>) -> Result<Rate<PlantState<P, R>, ()>> {
        let terms = self
            .lp
            .plant
            .evaluate_near(&self.anchor, &x.pos, &x.nu)
            .map_err(|e| e.at(t))?;
        self.lp.held_rate(&terms, t, &x.nu, &self.tau)
    }
}

impl<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>
    Held<'_, Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
{
    /// The first stage of a later substep, at its start `x`: the anchor of
    /// the substep is made there, and the stage evaluated from it.
    #[inline(always)]
    fn start(&mut self, t: f64, x: &PlantState<P, R>) -> Result<Rate<PlantState<P, R>, ()>> {
        let plant = &self.lp.plant;
        self.anchor = plant.anchor(&x.pos);
        let terms = plant
            .evaluate_at_anchor(&self.anchor, &x.pos, &x.nu)
            .map_err(|e| e.at(t))?;
        self.lp.held_rate(&terms, t, &x.nu, &self.tau)
    }
}

/// The later stages of a continuous-mode step: the plant evaluated near the
/// step's start (a rotation from the anchor made there), and the reference
/// at `t + h/2` computed once for the two RK4 stages there.
struct ContinuousNear<
    'a,
    Pl,
    const N: usize,
    const M: usize,
    const R: usize,
    const C: usize,
    const P: usize,
> where
    Pl: Plant<N, M, R, C, P>,
{
    lp: &'a ClosedLoop<Pl, N, M, R, C, P>,
    anchor: Pl::Anchor,
    reference: Option<(f64, RefSample<R, C>)>,
}

impl<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>
    RightHandSide<LoopState<P, R, C>, Stage<N, M, R, C>>
    for &mut ContinuousNear<'_, Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
{
    #[inline(always)]
    fn rate(
        &mut self,
        t: f64,
        x: &LoopState<P, R, C>,
    ) -> Result<Rate<LoopState<P, R, C>, Stage<N, M, R, C>>> {
        let terms = self
            .lp
            .plant
            .evaluate_near(&self.anchor, &x.pos, &x.nu)
            .map_err(|e| e.at(t))?;
        let r = match self.reference {
            Some((at, r)) if at == t => r,
            _ => {
                let r = self.lp.reference.at(t);
                self.reference = Some((t, r));
                r
            }
        };
        self.lp.continuous_rate_at(t, x, terms, r)
    }
}

/// The torque applied at an instant and what it produces there.
#[derive(Clone, Copy, Debug)]
struct Applied<const M: usize, const R: usize, const C: usize> {
    tau: SVector<f64, M>,
    lam: SVector<f64, C>,
    nu_dot: SVector<f64, R>,
    /// The force the controller read: `lambda(t_k-)` sampled, `lam` continuous.
    lam_sensed: SVector<f64, C>,
}

/// A closed loop being run: its state and step count.
///
/// In sampled mode the plant terms at the current state are cached: the
/// force the sensor reads at `t_k` and the controller's decision there use
/// the same evaluation, and so does the first stage of the first substep.
#[derive(Clone, Debug)]
pub struct Run<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>
where
    Pl: Plant<N, M, R, C, P>,
{
    /// The loop.
    pub closed_loop: ClosedLoop<Pl, N, M, R, C, P>,
    x0: LoopState<P, R, C>,
    x: LoopState<P, R, C>,
    k: u64,
    /// Sampled mode: the plant terms at `x`.
    terms: Option<Terms<N, M, R, C>>,
    /// Sampled mode: `lambda(t_k-)`, what the sensor reads at `t_k`.
    lam_meas: SVector<f64, C>,
    /// Sampled mode: the torque held over the last period (zero before the start).
    tau_held: SVector<f64, M>,
    /// Sampled mode: the plant's anchor at `x`, made with `terms` (from the
    /// same sines and cosines), for the stages of the next step.
    anchor: Pl::Anchor,
}

impl<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>
    Run<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
{
    /// Starts a run at `x0`, time 0.
    pub fn new(closed_loop: ClosedLoop<Pl, N, M, R, C, P>, x0: LoopState<P, R, C>) -> Result<Self> {
        closed_loop.check_sizes()?;
        let anchor = closed_loop.plant.anchor(&x0.pos);
        let mut run = Run {
            closed_loop,
            x0,
            x: x0,
            k: 0,
            terms: None,
            lam_meas: SVector::zeros(),
            tau_held: SVector::zeros(),
            anchor,
        };
        if let Mode::Sampled { .. } = run.closed_loop.mode {
            let lp = &run.closed_loop;
            let terms = lp
                .plant
                .evaluate_at_anchor(&anchor, &x0.pos, &x0.nu)
                .map_err(|e| e.at(0.0))?;
            run.lam_meas = lp.sense(0.0, &terms, &run.tau_held)?;
            run.terms = Some(terms);
        }
        Ok(run)
    }

    /// Back to the initial state at time 0 (keeping the current controller,
    /// reference and disturbance).
    pub fn reset(&mut self) -> Result<()> {
        self.closed_loop.plant.reset();
        *self = Run::new(self.closed_loop.clone(), self.x0)?;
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
        match &self.terms {
            Some(t) => Ok(*t),
            None => self
                .closed_loop
                .plant
                .evaluate(&self.x.pos, &self.x.nu)
                .map_err(|e| e.at(self.time())),
        }
    }

    /// Sampled mode: what the force sensor reads now, `lambda(t_k-)`.
    pub fn measured_force(&self) -> SVector<f64, C> {
        self.lam_meas
    }

    /// Sampled mode: the torque held over the last period.
    pub fn held_torque(&self) -> SVector<f64, M> {
        self.tau_held
    }

    /// The controller's decision at the current sampling instant and the
    /// first-stage rate of the plant under it; if `want`, the sample is built
    /// and handed to `keep` there and then.
    #[inline(always)]
    fn decide(
        &self,
        want: bool,
        keep: impl Keep<Sample<N, M, R, C>>,
    ) -> Result<(Decision<M, C>, Rate<PlantState<P, R>, ()>)> {
        let lp = &self.closed_loop;
        let t = self.time();
        let fresh;
        let terms = match &self.terms {
            Some(terms) => terms,
            None => {
                fresh = lp
                    .plant
                    .evaluate(&self.x.pos, &self.x.nu)
                    .map_err(|e| e.at(t))?;
                &fresh
            }
        };
        let r = lp.reference.at(t);
        let (dec, mo) =
            lp.controller
                .decide(Pl::KIND, t, terms, &self.x.ctrl, &r, &self.lam_meas)?;
        let (nu_dot, lam) = lp.held_motion(terms, &dec.tau, t)?;
        let applied = Applied {
            tau: dec.tau,
            lam,
            nu_dot,
            lam_sensed: self.lam_meas,
        };
        check_finite(t, &applied)?;
        let first = lp.plant_rate(terms, &self.x.nu, &nu_dot);
        if want {
            keep.keep(&lp.sample(t, terms, &self.x, applied, r, &mo)?)?;
        }
        Ok((dec, first))
    }

    /// Everything at the current instant, as the next step would record it.
    pub fn current(&self) -> Result<Sample<N, M, R, C>> {
        let lp = &self.closed_loop;
        match lp.mode {
            Mode::Continuous => {
                let t = self.time();
                lp.stage_sample(t, &self.x, &lp.continuous_rate(t, &self.x)?.out)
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
    /// to `keep` as soon as it is (so that it is not carried through the
    /// step): if the step then fails, the caller discards what `keep` did.
    /// Inlined so that the large values of a step stay in registers rather
    /// than being moved around.
    #[inline(always)]
    fn step_inner(&mut self, want: bool, keep: impl Keep<Sample<N, M, R, C>>) -> Result<()> {
        let lp = &self.closed_loop;
        let t = self.time();
        let t_next = count(self.k + 1) * lp.step_len();
        match lp.mode {
            Mode::Continuous => {
                // The first stage is the instant itself, evaluated afresh;
                // the later ones near it, from its anchor.
                let anchor = lp.plant.anchor(&self.x.pos);
                let terms = lp
                    .plant
                    .evaluate_at_anchor(&anchor, &self.x.pos, &self.x.nu)
                    .map_err(|e| e.at(t))?;
                let k1 = lp.continuous_rate_at(t, &self.x, terms, lp.reference.at(t))?;
                let mut near = ContinuousNear {
                    lp,
                    anchor,
                    reference: None,
                };
                let (x, stage) = lp.integrator.step_from(t, lp.dt, &self.x, k1, &mut near)?;
                check_state(&x, lp.max_state, t_next)?;
                if want {
                    keep.keep(&lp.stage_sample(t, &self.x, &stage)?)?;
                } else {
                    check_finite(t, &stage.applied)?;
                }
                self.x = x;
                self.k += 1;
                Ok(())
            }
            Mode::Sampled { substeps } => {
                let (dec, first) = self.decide(want, keep)?;
                let base = self.k * substeps as u64;
                let start = PlantState {
                    pos: self.x.pos,
                    nu: self.x.nu,
                };
                let mut held = Held {
                    lp,
                    anchor: self.anchor,
                    tau: dec.tau,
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
                // controller given the measured state computes; its anchor
                // serves the next step's stages.
                let next = lp.plant.anchor(&x.pos);
                let terms = lp
                    .plant
                    .evaluate_at_anchor(&next, &x.pos, &x.nu)
                    .map_err(|e| e.at(t_next))?;
                let lam = lp.sense(t_next, &terms, &dec.tau)?;
                self.anchor = next;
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
    pub fn advance(&mut self, steps: u64, record_every: u64, rec: &mut Record) -> Result<()> {
        let every = record_every.max(1);
        // Steps to go until the next recorded instant: a countdown rather
        // than `k % every` (a 64-bit division) at every step.
        let mut due = (every - self.k % every) % every;
        for _ in 0..steps {
            let rows = rec.len();
            if let Err(e) = self.step_inner(due == 0, &mut *rec) {
                rec.truncate(rows);
                return Err(e);
            }
            due = if due == 0 { every - 1 } else { due - 1 };
        }
        Ok(())
    }

    /// An empty record sized for `steps` more steps recorded every
    /// `record_every`; [`Error::Memory`] when the room cannot be had.
    pub fn new_record(&self, steps: u64, record_every: u64) -> Result<Record> {
        // Room for all rows up front, up to a million (beyond, the columns grow).
        let rows = (steps / record_every.max(1) + 2).min(1 << 20);
        Record::with_capacity(N, M, R, C, self.closed_loop.signals, rows as usize)
    }

    /// Appends the current instant to `rec`: the last row of a run.
    pub fn finish(&self, rec: &mut Record) -> Result<()> {
        self.current()?.push_to(rec)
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

/// Inlined: the test runs on the state where the step left it, in registers;
/// the culprit is looked up out of line, only when there is one.
#[inline(always)]
fn check_state<const P: usize, const R: usize, const C: usize>(
    x: &LoopState<P, R, C>,
    bound: f64,
    t: f64,
) -> Result<()> {
    // One branch-free pass on the way through (`<=` is false for NaN).
    let within = |v: &[f64]| v.iter().fold(true, |o, xi| o & (xi.abs() <= bound));
    let ok = within(x.pos.as_slice())
        & within(x.nu.as_slice())
        & within(x.ctrl.e_int.as_slice())
        & within(x.ctrl.c_hat.as_slice());
    if ok {
        Ok(())
    } else {
        Err(out_of_bounds(x, bound, t))
    }
}

#[cold]
#[inline(never)]
fn out_of_bounds<const P: usize, const R: usize, const C: usize>(
    x: &LoopState<P, R, C>,
    bound: f64,
    t: f64,
) -> Error {
    let parts: [(&str, &[f64]); 4] = [
        ("position", x.pos.as_slice()),
        ("velocity", x.nu.as_slice()),
        ("force integral", x.ctrl.e_int.as_slice()),
        ("c_hat", x.ctrl.c_hat.as_slice()),
    ];
    for (name, v) in parts {
        for (i, &xi) in v.iter().enumerate() {
            if !(xi.abs() <= bound) {
                return Error::Diverged {
                    t,
                    quantity: format!("{name}[{i}] = {} (bound {})", Num(xi), Num(bound)),
                };
            }
        }
    }
    // Not reached: check_state calls this only when a component is out.
    Error::Diverged {
        t,
        quantity: format!("state (bound {})", Num(bound)),
    }
}

/// The torque and force applied at `t` are finite.
fn check_finite<const M: usize, const R: usize, const C: usize>(
    t: f64,
    a: &Applied<M, R, C>,
) -> Result<()> {
    for (name, v) in [("tau", a.tau.as_slice()), ("lambda", a.lam.as_slice())] {
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(Error::Diverged {
                t,
                quantity: format!("{name}[{i}] = {}", Num(*x)),
            });
        }
    }
    Ok(())
}

fn check_qddot<const N: usize>(t: f64, qddot: &SVector<f64, N>) -> Result<()> {
    if let Some((i, x)) = qddot.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(Error::Diverged {
            t,
            quantity: format!("qddot[{i}] = {}", Num(*x)),
        });
    }
    Ok(())
}
