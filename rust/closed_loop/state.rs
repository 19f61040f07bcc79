//! The states a loop integrates: the plant's reduced state with the
//! controller's own (continuous mode), or the plant's alone (a sampled-mode
//! substep, over which the controller's states stay put).

use crate::controller::ControllerState;
use crate::integrator::{OdeState, OdeStateMut};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U1, U5};

/// A step or substep count as a float, the same value as `k as f64` for every
/// count a run reaches (below 2^63): through `i64`, which x86-64 converts in
/// one instruction where `u64` takes a branch and several.
#[inline(always)]
pub(crate) fn count(k: u64) -> f64 {
    k as i64 as f64
}

/// The integrated state: the plant's reduced state and the controller's own.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopState<P: Dim, R: Dim, C: Dim>
where
    DefaultAllocator: Allocator<P> + Allocator<R> + Allocator<C> + Allocator<U5>,
{
    /// Position state (`q1`, or `q`).
    pub pos: OVector<f64, P>,
    /// Reduced velocity (`q1'`, or `z'`).
    pub nu: OVector<f64, R>,
    /// Force integral and bound estimates.
    pub ctrl: ControllerState<C>,
}

impl<P: Dim, R: Dim, C: Dim> OdeState for LoopState<P, R, C>
where
    DefaultAllocator: Allocator<P> + Allocator<R> + Allocator<C> + Allocator<U5>,
{
    #[inline]
    fn add_scaled(&self, h: f64, k: &Self) -> Self {
        LoopState {
            pos: &self.pos + &k.pos * h,
            nu: &self.nu + &k.nu * h,
            ctrl: self.ctrl.add_scaled(h, &k.ctrl),
        }
    }
}

/// `y = x + h k`, component by component: the numbers of `&x + &k * h`.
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

/// `y += h k`, component by component: the numbers of `&y + &k * h`.
#[inline(always)]
pub(crate) fn add_scaled<D: Dim>(y: &mut OVector<f64, D>, h: f64, k: &OVector<f64, D>)
where
    DefaultAllocator: Allocator<D>,
{
    for i in 0..y.nrows() {
        y[i] += k[i] * h;
    }
}

impl<P: Dim, R: Dim, C: Dim> OdeStateMut for LoopState<P, R, C>
where
    DefaultAllocator: Allocator<P> + Allocator<R> + Allocator<C> + Allocator<U5>,
{
    #[inline(always)]
    fn set_scaled(&mut self, x: &Self, h: f64, k: &Self) {
        set_scaled(&mut self.pos, &x.pos, h, &k.pos);
        set_scaled(&mut self.nu, &x.nu, h, &k.nu);
        set_scaled(&mut self.ctrl.e_int, &x.ctrl.e_int, h, &k.ctrl.e_int);
        self.ctrl.c_hat = x.ctrl.c_hat + k.ctrl.c_hat * h;
    }

    #[inline(always)]
    fn add_scaled_mut(&mut self, h: f64, k: &Self) {
        add_scaled(&mut self.pos, h, &k.pos);
        add_scaled(&mut self.nu, h, &k.nu);
        add_scaled(&mut self.ctrl.e_int, h, &k.ctrl.e_int);
        self.ctrl.c_hat += k.ctrl.c_hat * h;
    }
}

impl<P: Dim, R: Dim, C: Dim> LoopState<P, R, C>
where
    DefaultAllocator: Allocator<P> + Allocator<R> + Allocator<C> + Allocator<U5>,
{
    /// A state of the same sizes with every component zero.
    pub(crate) fn zeros_like(&self) -> Self {
        LoopState {
            pos: OVector::zeros_generic(self.pos.shape_generic().0, U1),
            nu: OVector::zeros_generic(self.nu.shape_generic().0, U1),
            ctrl: ControllerState {
                e_int: OVector::zeros_generic(self.ctrl.e_int.shape_generic().0, U1),
                c_hat: OVector::<f64, U5>::zeros(),
            },
        }
    }

    /// The plant's part.
    pub(crate) fn plant_part(&self) -> PlantState<P, R> {
        PlantState {
            pos: self.pos.clone(),
            nu: self.nu.clone(),
        }
    }
}

/// The rate of a sampled-mode substep.
pub(crate) type PlantRate<P, R> = crate::integrator::Rate<PlantState<P, R>, ()>;

/// The plant's part of the state: what a sampled-mode substep integrates
/// (the controller's states stay put over the period).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PlantState<P: Dim, R: Dim>
where
    DefaultAllocator: Allocator<P> + Allocator<R>,
{
    pub pos: OVector<f64, P>,
    pub nu: OVector<f64, R>,
}

impl<P: Dim, R: Dim> OdeState for PlantState<P, R>
where
    DefaultAllocator: Allocator<P> + Allocator<R>,
{
    #[inline]
    fn add_scaled(&self, h: f64, k: &Self) -> Self {
        PlantState {
            pos: &self.pos + &k.pos * h,
            nu: &self.nu + &k.nu * h,
        }
    }
}

impl<P: Dim, R: Dim> OdeStateMut for PlantState<P, R>
where
    DefaultAllocator: Allocator<P> + Allocator<R>,
{
    #[inline(always)]
    fn set_scaled(&mut self, x: &Self, h: f64, k: &Self) {
        set_scaled(&mut self.pos, &x.pos, h, &k.pos);
        set_scaled(&mut self.nu, &x.nu, h, &k.nu);
    }

    #[inline(always)]
    fn add_scaled_mut(&mut self, h: f64, k: &Self) {
        add_scaled(&mut self.pos, h, &k.pos);
        add_scaled(&mut self.nu, h, &k.nu);
    }
}
