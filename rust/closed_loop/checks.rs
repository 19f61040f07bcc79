//! What a run checks as it goes: every state component within the loop's
//! bound, and finite torques, forces and accelerations; each failure names
//! the first offending component and the time.

use super::state::LoopState;
use crate::dims::{Sizes, SizesAllocator};
use crate::error::{finite_or_diverged, Error, Num, Result};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

/// Inlined: the test runs on the state where the step left it, in registers;
/// the culprit is looked up out of line, only when there is one.
#[inline(always)]
pub(crate) fn check_state<S: Sizes>(x: &LoopState<S>, bound: f64, t: f64) -> Result<()>
where
    DefaultAllocator: SizesAllocator<S>,
{
    // One branch-free pass on the way through (`<=` is false for NaN).
    let within = |v: &[f64]| v.iter().fold(true, |o, xi| o & (xi.abs() <= bound));
    let ok = within(x.pos.as_slice())
        & within(x.nu.as_slice())
        & within(x.ctrl.e_int.as_slice())
        & within(x.ctrl.x_a.as_slice())
        & within(x.ctrl.x_a_dot.as_slice())
        // all the room, past the count zero: five numbers, unrolled
        & within(x.ctrl.c_hat.bounds());
    if ok {
        Ok(())
    } else {
        Err(out_of_bounds(x, bound, t))
    }
}

#[cold]
#[inline(never)]
fn out_of_bounds<S: Sizes>(x: &LoopState<S>, bound: f64, t: f64) -> Error
where
    DefaultAllocator: SizesAllocator<S>,
{
    let parts: [(&str, &[f64]); 6] = [
        ("position", x.pos.as_slice()),
        ("velocity", x.nu.as_slice()),
        ("force integral", x.ctrl.e_int.as_slice()),
        ("c_hat", x.ctrl.c_hat.as_slice()),
        ("x_a", x.ctrl.x_a.as_slice()),
        ("x_a_dot", x.ctrl.x_a_dot.as_slice()),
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

/// The torque `tau` and force `lambda` applied at `t` are finite. Inlined
/// as [`check_state`] is: one branch-free pass, the culprit named out of line.
#[inline(always)]
pub(crate) fn check_finite(t: f64, tau: &[f64], lambda: &[f64]) -> Result<()> {
    let finite = |v: &[f64]| v.iter().fold(true, |o, x| o & x.is_finite());
    if finite(tau) & finite(lambda) {
        Ok(())
    } else {
        not_finite(t, tau, lambda)
    }
}

#[cold]
#[inline(never)]
fn not_finite(t: f64, tau: &[f64], lambda: &[f64]) -> Result<()> {
    finite_or_diverged(t, &[("tau", tau), ("lambda", lambda)])
}

/// The acceleration `q''` recorded at `t` is finite.
pub(crate) fn check_qddot<N: Dim>(t: f64, qddot: &OVector<f64, N>) -> Result<()>
where
    DefaultAllocator: Allocator<N>,
{
    finite_or_diverged(t, &[("qddot", qddot.as_slice())])
}
