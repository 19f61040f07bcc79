//! The controller as a component: called from the user's own loop against
//! the user's own plant (another simulator, hardware), the way ros2_control
//! calls `update(time, period)`.

use super::{Controller, ControllerState};
use crate::dims::LoopAllocator;
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::reference::Reference;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};
use std::marker::PhantomData;

/// A sampled controller with its own states, its reference and a model of
/// the plant's kinematics and dynamics (for `W`, `J`, `B`, and for computed
/// torque, `D`, `C`, `G`).
///
/// [`Standalone::update`] is exactly the controller of the sampled loop:
/// fed the loop's own measurements it returns the loop's torque, and it
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct Standalone<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>
where
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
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
    _sizes: PhantomData<(M, P)>,
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> Standalone<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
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
            initial: state.clone(),
            state,
            period,
            _sizes: PhantomData,
        }
    }

    /// The torque at time `t` (s) for the measured `q`, `q'` and force
    /// `lambda` (the force under the torque held until now); the controller's
    /// states then advance by forward Euler over `period` (s).
    ///
    /// A torque or a next state that is not finite (measurements or a period
    /// so large that the law overflows) is an [`Error::Diverged`] naming it,
    /// and the states stay as they were: a component that drives hardware
    /// never hands out a NaN.
    #[inline]
    pub fn update(
        &mut self,
        t: f64,
        q: &OVector<f64, N>,
        qdot: &OVector<f64, N>,
        lambda: &OVector<f64, C>,
        period: f64,
    ) -> Result<OVector<f64, M>> {
        let (pos, nu) = self.plant.measure(q, qdot).map_err(|e| e.at(t))?;
        let terms = self.plant.evaluate(&pos, &nu).map_err(|e| e.at(t))?;
        let r = self.reference.at(t);
        let (dec, _) = self
            .controller
            .decide(Pl::KIND, t, &terms, &self.state, &r, lambda)?;
        let next = self.state.add_scaled(period, &dec.ctrl_rate);
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !(finite(dec.tau.as_slice())
            && finite(next.e_int.as_slice())
            && finite(next.c_hat.as_slice()))
        {
            return Err(not_finite(t, &dec.tau, &next));
        }
        self.state = next;
        Ok(dec.tau)
    }

    /// Back to the initial states.
    pub fn reset(&mut self) {
        self.state = self.initial.clone();
    }
}

/// The first non-finite entry of the torque or the next states, named.
#[cold]
#[inline(never)]
fn not_finite<M: Dim, C: Dim>(t: f64, tau: &OVector<f64, M>, next: &ControllerState<C>) -> Error
where
    DefaultAllocator: Allocator<M> + Allocator<C> + Allocator<nalgebra::U5>,
{
    let parts: [(&str, &[f64]); 3] = [
        ("tau", tau.as_slice()),
        ("the next e_int", next.e_int.as_slice()),
        ("the next c_hat", next.c_hat.as_slice()),
    ];
    let quantity = parts
        .iter()
        .find_map(|(name, v)| {
            let i = v.iter().position(|x| !x.is_finite())?;
            Some(format!("{name}[{i}] = {}", v[i]))
        })
        .unwrap_or_default();
    Error::Diverged {
        t,
        quantity: format!("{quantity}; the controller's states are left as they were"),
    }
}
