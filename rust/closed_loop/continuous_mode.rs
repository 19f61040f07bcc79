//! Continuous mode: the controller inside the differential equation, the
//! force loop `tau -> lambda -> tau` solved exactly at every stage.

use super::sample::Actuation;
use super::{ClosedLoop, LoopState, Sample};
use crate::controller::{actuate, ControllerState, MotionCommand};
use crate::dims::LoopAllocator;
use crate::error::Result;
use crate::integrator::{Rate, RightHandSide};
use crate::plant::{Base, ConstraintKind, Plant, Terms};
use crate::reference::RefSample;
use nalgebra::{DefaultAllocator, Dim, OVector, U1};

/// The continuous right-hand side's rate and its [`StageOutput`].
pub type ContinuousRate<N, M, R, C, P> = Rate<LoopState<P, R, C>, StageOutput<N, M, R, C>>;

/// What the continuous right-hand side computes at one state besides the
/// rate: enough to build the [`Sample`] of a recorded instant.
#[derive(Clone, Debug)]
pub struct StageOutput<N: Dim, M: Dim, R: Dim, C: Dim>
where
    DefaultAllocator: crate::dims::TermsAllocator<N, M, R, C>,
{
    pub(super) terms: Terms<N, M, R, C>,
    applied: Actuation<M, R, C>,
    pub(super) reference: RefSample<R, C>,
    pub(super) motion: MotionCommand<N, R>,
}

impl<N: Dim, M: Dim, R: Dim, C: Dim> StageOutput<N, M, R, C>
where
    DefaultAllocator: crate::dims::TermsAllocator<N, M, R, C>,
{
    /// The torque and force of the stage are finite.
    pub(crate) fn check_finite(&self, t: f64) -> Result<()> {
        self.applied.check_finite(t)
    }
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> ClosedLoop<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// The sample of a continuous-loop stage at `(t, x)`.
    pub(crate) fn stage_sample(
        &self,
        t: f64,
        x: &LoopState<P, R, C>,
        st: &StageOutput<N, M, R, C>,
    ) -> Result<Sample<N, M, R, C>> {
        st.check_finite(t)?;
        self.sample(
            t,
            &st.terms,
            x,
            st.applied.clone(),
            st.reference.clone(),
            &st.motion,
        )
    }

    /// The continuous closed loop's right-hand side at `(t, x)`, the plant
    /// evaluated with `data`.
    #[inline]
    pub fn continuous_rate(
        &self,
        t: f64,
        x: &LoopState<P, R, C>,
        data: &mut Pl::Data,
    ) -> Result<ContinuousRate<N, M, R, C, P>> {
        let terms = (self.plant)
            .terms_at(Base::Fresh, &x.pos, &x.nu, data)
            .map_err(|e| e.at(t))?;
        self.continuous_rate_at(t, x, terms, self.reference.at(t))
    }

    /// [`ClosedLoop::continuous_rate`] from the plant terms at `x` and the
    /// reference at `t`.
    #[inline(always)]
    pub(crate) fn continuous_rate_at(
        &self,
        t: f64,
        x: &LoopState<P, R, C>,
        terms: Terms<N, M, R, C>,
        r: RefSample<R, C>,
    ) -> Result<ContinuousRate<N, M, R, C, P>> {
        let mo = self.controller.motion(t, &terms, &x.ctrl, &r)?;
        let c = r.lambda.shape_generic().0;
        let (tau, nu_dot, lam) = match Pl::KIND {
            ConstraintKind::Holonomic => {
                let (a, feed) = self.controller.force_affine(&r, &x.ctrl);
                let bt0 = &mo.u - terms.j.transpose() * &a;
                let (nu_dot, lam) = self.accelerations(&terms, bt0, &feed, t)?;
                let lam_c = a - (feed.add_scalar(-1.0)).component_mul(&lam);
                (actuate(Pl::KIND, &terms, &mo.u, &lam_c, t)?, nu_dot, lam)
            }
            ConstraintKind::Nonholonomic => {
                let zero = OVector::zeros_generic(c, U1);
                let tau = actuate(Pl::KIND, &terms, &mo.u, &zero, t)?;
                let (nu_dot, lam) = self.accelerations(
                    &terms,
                    self.plant.input_force(&terms, &tau),
                    &OVector::repeat_generic(c, U1, 1.0),
                    t,
                )?;
                (tau, nu_dot, lam)
            }
        };
        let e_int_rate = self.controller.integral_rate(&lam, &r);
        let mut kick = x.zeros_like();
        kick.pos = self.plant.position_rate(&terms, &nu_dot);
        Ok(Rate {
            dx: LoopState {
                pos: self.plant.position_rate(&terms, &x.nu),
                nu: nu_dot.clone(),
                ctrl: ControllerState {
                    e_int: e_int_rate,
                    c_hat: mo.c_hat_rate,
                },
            },
            kick,
            out: StageOutput {
                terms,
                applied: Actuation {
                    tau,
                    lam_sensed: lam.clone(),
                    lam,
                    nu_dot,
                },
                reference: r,
                motion: mo,
            },
        })
    }
}

/// The later stages of a continuous-mode step: the plant evaluated near the
/// step's start (from what was precomputed there), and the reference at
/// `t + h/2` computed once for the two RK4 stages there.
pub(crate) struct NearStart<'a, Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    pub lp: &'a ClosedLoop<Pl, N, M, R, C, P>,
    pub base: Pl::Precomputed,
    pub data: &'a mut Pl::Data,
    pub reference: Option<(f64, RefSample<R, C>)>,
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>
    RightHandSide<LoopState<P, R, C>, StageOutput<N, M, R, C>>
    for &mut NearStart<'_, Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    #[inline(always)]
    fn rate(&mut self, t: f64, x: &LoopState<P, R, C>) -> Result<ContinuousRate<N, M, R, C, P>> {
        let terms = self
            .lp
            .plant
            .terms_at(Base::Near(&self.base), &x.pos, &x.nu, self.data)
            .map_err(|e| e.at(t))?;
        let r = match &self.reference {
            Some((at, r)) if *at == t => r.clone(),
            _ => {
                let r = self.lp.reference.at(t);
                self.reference = Some((t, r.clone()));
                r
            }
        };
        self.lp.continuous_rate_at(t, x, terms, r)
    }
}
