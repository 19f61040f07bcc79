//! The controller as a component: called from the user's own loop against
//! the user's own plant (another simulator, hardware), the way ros2_control
//! calls `update(time, period)`.

use super::{Controller, ControllerState};
use crate::error::Result;
use crate::plant::Plant;
use crate::reference::Reference;
use nalgebra::SVector;
use std::marker::PhantomData;

/// A sampled controller with its own states, its reference and a model of
/// the plant's kinematics and dynamics (for `W`, `J`, `B`, and for computed
/// torque, `D`, `C`, `G`).
///
/// [`Standalone::update`] is exactly the controller of the sampled loop:
/// fed the loop's own measurements it returns the loop's torque, and it
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct Standalone<
    Pl,
    const N: usize,
    const M: usize,
    const R: usize,
    const C: usize,
    const P: usize,
> {
    /// The plant model.
    pub plant: Pl,
    /// The law and its gains.
    pub controller: Controller<N, R, C>,
    /// The reference.
    pub reference: Reference<R, C>,
    /// Force integral and bound estimates.
    pub state: ControllerState<C>,
    /// The state `reset` returns to.
    pub initial: ControllerState<C>,
    /// Default period (s) over which the states advance per update.
    pub period: f64,
    _sizes: PhantomData<[(); M]>,
}

impl<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>
    Standalone<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
{
    /// A controller starting from `state`, advancing its states by `period` (s)
    /// per update.
    pub fn new(
        plant: Pl,
        controller: Controller<N, R, C>,
        reference: Reference<R, C>,
        state: ControllerState<C>,
        period: f64,
    ) -> Self {
        Standalone {
            plant,
            controller,
            reference,
            state,
            initial: state,
            period,
            _sizes: PhantomData,
        }
    }

    /// The torque at time `t` (s) for the measured `q`, `q'` and force
    /// `lambda` (the force under the torque held until now); the controller's
    /// states then advance by forward Euler over `period` (s).
    #[inline]
    pub fn update(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
        lambda: &SVector<f64, C>,
        period: f64,
    ) -> Result<SVector<f64, M>> {
        let (pos, nu) = self.plant.measure(q, qdot).map_err(|e| e.at(t))?;
        let terms = self.plant.evaluate(&pos, &nu).map_err(|e| e.at(t))?;
        let r = self.reference.at(t);
        let (dec, _) = self
            .controller
            .decide(Pl::KIND, t, &terms, &self.state, &r, lambda)?;
        self.state = self.state.add_scaled(period, &dec.ctrl_rate);
        Ok(dec.tau)
    }

    /// Back to the initial states.
    pub fn reset(&mut self) {
        self.state = self.initial;
    }
}
