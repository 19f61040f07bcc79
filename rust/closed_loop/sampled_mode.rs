//! Sampled mode: the plant alone under the torque held over a control
//! period, and the force its sensor reads.

use super::state::{PlantRate, PlantState};
use super::ClosedLoop;
use crate::dims::LoopAllocator;
use crate::error::Result;
use crate::integrator::{Rate, RightHandSide};
use crate::plant::{Base, Plant, Terms};
use nalgebra::{DefaultAllocator, Dim, OVector, U1};

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> ClosedLoop<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// The plant alone under a held torque `tau`, at `terms` (whose reduced
    /// velocity is `nu`): the right-hand side of a sampled-mode substep.
    #[inline(always)]
    fn held_rate(
        &self,
        terms: &Terms<N, M, R, C>,
        t: f64,
        nu: &OVector<f64, R>,
        tau: &OVector<f64, M>,
    ) -> Result<PlantRate<P, R>> {
        let (nu_dot, _) = self.held_motion(terms, tau, t)?;
        Ok(self.plant_rate(terms, nu, &nu_dot))
    }

    /// `(nu', lambda)` of the plant at `terms` under the held torque `tau`.
    #[inline(always)]
    pub(crate) fn held_motion(
        &self,
        terms: &Terms<N, M, R, C>,
        tau: &OVector<f64, M>,
        t: f64,
    ) -> Result<(OVector<f64, R>, OVector<f64, C>)> {
        let c = terms.j.shape_generic().0;
        self.accelerations(
            terms,
            self.plant.input_force(terms, tau),
            &OVector::repeat_generic(c, U1, 1.0),
            t,
        )
    }

    /// The rate of the plant's state (and its semi-implicit kick) at `terms`.
    #[inline(always)]
    pub(crate) fn plant_rate(
        &self,
        terms: &Terms<N, M, R, C>,
        nu: &OVector<f64, R>,
        nu_dot: &OVector<f64, R>,
    ) -> PlantRate<P, R> {
        Rate {
            dx: PlantState {
                pos: self.plant.position_rate(terms, nu),
                nu: nu_dot.clone(),
            },
            kick: PlantState {
                pos: self.plant.position_rate(terms, nu_dot),
                nu: OVector::zeros_generic(nu.shape_generic().0, U1),
            },
            out: (),
        }
    }

    /// The force the sensor reads at `terms` (time `t`) under the torque
    /// `tau` held before `t`.
    #[inline(always)]
    pub(crate) fn sense(
        &self,
        t: f64,
        terms: &Terms<N, M, R, C>,
        tau: &OVector<f64, M>,
    ) -> Result<OVector<f64, C>> {
        Ok(self.held_motion(terms, tau, t)?.1)
    }
}

/// The right-hand side of a sampled-mode substep: the plant under the held
/// torque, its later stages evaluated near the substep's start (from what
/// was precomputed there).
pub(crate) struct HeldTorque<'a, Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    pub lp: &'a ClosedLoop<Pl, N, M, R, C, P>,
    pub base: Pl::Precomputed,
    pub data: &'a mut Pl::Data,
    pub tau: OVector<f64, M>,
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> RightHandSide<PlantState<P, R>, ()>
    for &mut HeldTorque<'_, Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    #[inline(always)]
    fn rate(&mut self, t: f64, x: &PlantState<P, R>) -> Result<PlantRate<P, R>> {
        let terms = self
            .lp
            .plant
            .terms_at(Base::Motion(&self.base), &x.pos, &x.nu, self.data)
            .map_err(|e| e.at(t))?;
        self.lp.held_rate(&terms, t, &x.nu, &self.tau)
    }
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> HeldTorque<'_, Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    /// The first stage of a later substep, at its start `x`: the substep's
    /// base is precomputed there, and the stage evaluated from it.
    #[inline(always)]
    pub(crate) fn start(&mut self, t: f64, x: &PlantState<P, R>) -> Result<PlantRate<P, R>> {
        let plant = &self.lp.plant;
        self.base = plant.precompute(&x.pos);
        let terms = plant
            .terms_at(Base::At(&self.base), &x.pos, &x.nu, self.data)
            .map_err(|e| e.at(t))?;
        self.lp.held_rate(&terms, t, &x.nu, &self.tau)
    }
}
