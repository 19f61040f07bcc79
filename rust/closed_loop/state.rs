//! The states a loop integrates: the plant's reduced state with the
//! controller's own (continuous mode), or the plant's alone (a sampled-mode
//! substep, over which the controller's states stay put).

use crate::controller::ControllerState;
use crate::dims::{Sizes, SizesAllocator};
use crate::integrator::OdeState;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

/// A step or substep count as a float, the same value as `k as f64` for every
/// count a run reaches (below 2^63): through `i64`, which x86-64 converts in
/// one instruction where `u64` takes a branch and several.
#[inline(always)]
pub(crate) fn count(k: u64) -> f64 {
    k as i64 as f64
}

/// The integrated state: the plant's reduced state and the controller's own
/// (`Ctrl`; `()` in the plant's part alone, `PlantState`).
#[derive(Clone, Debug, PartialEq)]
pub struct LoopState<S: Sizes, Ctrl = ControllerState<S>>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Position state (`q1`, or `q`).
    pub pos: OVector<f64, S::P>,
    /// Reduced velocity (`q1'`, or `z'`).
    pub nu: OVector<f64, S::R>,
    /// The controller's states (force integral, bound estimates, the
    /// admittance's offset); `()` in the plant's part alone.
    pub ctrl: Ctrl,
}

/// `y = x + h k`, component by component.
#[inline(always)]
pub(crate) fn set_scaled<D: Dim>(
    y: &mut OVector<f64, D>,
    x: &OVector<f64, D>,
    h: f64,
    k: &OVector<f64, D>,
) where
    DefaultAllocator: Allocator<D>,
{
    for i in 0..y.nrows() {
        y[i] = x[i] + k[i] * h;
    }
}

/// `y += h k`, component by component.
#[inline(always)]
pub(crate) fn add_scaled<D: Dim>(y: &mut OVector<f64, D>, h: f64, k: &OVector<f64, D>)
where
    DefaultAllocator: Allocator<D>,
{
    for i in 0..y.nrows() {
        y[i] += k[i] * h;
    }
}

impl<S: Sizes, Ctrl: OdeState> OdeState for LoopState<S, Ctrl>
where
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    fn set_scaled(&mut self, x: &Self, h: f64, k: &Self) {
        set_scaled(&mut self.pos, &x.pos, h, &k.pos);
        set_scaled(&mut self.nu, &x.nu, h, &k.nu);
        self.ctrl.set_scaled(&x.ctrl, h, &k.ctrl);
    }

    #[inline(always)]
    fn add_scaled_mut(&mut self, h: f64, k: &Self) {
        add_scaled(&mut self.pos, h, &k.pos);
        add_scaled(&mut self.nu, h, &k.nu);
        self.ctrl.add_scaled_mut(h, &k.ctrl);
    }
}

/// The controller's part, by its own methods.
impl<S: Sizes> OdeState for ControllerState<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    #[inline(always)]
    fn set_scaled(&mut self, x: &Self, h: f64, k: &Self) {
        ControllerState::set_scaled(self, x, h, k);
    }

    #[inline(always)]
    fn add_scaled_mut(&mut self, h: f64, k: &Self) {
        ControllerState::add_scaled_mut(self, h, k);
    }
}

/// No controller's part: nothing to integrate.
impl OdeState for () {
    #[inline(always)]
    fn set_scaled(&mut self, _: &(), _: f64, _: &()) {}

    #[inline(always)]
    fn add_scaled_mut(&mut self, _: f64, _: &()) {}
}

impl<S: Sizes> LoopState<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The plant's part.
    pub(crate) fn plant_part(&self) -> PlantState<S> {
        LoopState {
            pos: self.pos.clone(),
            nu: self.nu.clone(),
            ctrl: (),
        }
    }
}

/// The plant's part of the state: what a sampled-mode substep integrates
/// (the controller's states stay put over the period).
pub(crate) type PlantState<S> = LoopState<S, ()>;
