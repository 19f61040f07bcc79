//! Admittance control (the structure of ros2_controllers'
//! admittance_controller): an outer virtual mass-spring-damper per
//! constraint, `M_a x_a'' + D_a x_a' + K_a x_a = lambda - lambda_d`, turns the
//! measured force error into an offset `x_a` of the normal position
//! reference, and an inner loop tracks the surface motion by computed torque
//! with the controller's model (as hybrid control does) and the normal
//! reference `phi_ref = x_a` by PD: `lambda_c = K_n (phi - x_a) + D_n (phi' -
//! x_a')`. Too much force (`lambda > lambda_d`) drives `x_a` up and so
//! `lambda_c` down; at rest on a rigid surface (`phi = 0`) `lambda_c = -K_n
//! x_a`, and with `K_a = 0` the offset stops only where `lambda = lambda_d`.

use super::task::TaskGains;
use super::ControlLaw;
use crate::dims::{Sizes, SizesAllocator};
use nalgebra::DefaultAllocator;

/// Admittance control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Admittance;

impl ControlLaw for Admittance {}

impl Admittance {
    /// The outer loop's rates at the force error `e_lambda = lambda -
    /// lambda_d` of constraint `a`: `(x_a', x_a'')`, `x_a'' = (e_lambda -
    /// D_a x_a' - K_a x_a) / M_a`.
    #[inline(always)]
    pub fn rates<S: Sizes>(g: &TaskGains<S>, a: usize, e_lambda: f64, x: f64, v: f64) -> (f64, f64)
    where
        DefaultAllocator: SizesAllocator<S>,
    {
        (v, (e_lambda - g.d_a[a] * v - g.k_a[a] * x) / g.m_a[a])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::law::task::{normal_into, tests::one_constraint};
    use nalgebra::Vector1;

    /// The inner PD on `phi - x_a`, and the outer loop's rates at rest: the
    /// offset accelerates with the force error and stops where it vanishes.
    #[test]
    fn the_offset_moves_with_the_force_error_and_the_pd_follows_it() {
        let g = one_constraint(400.0, 30.0, Some((2.0, 8.0)));
        let mut out = Vector1::zeros();
        let (phi, phi_dot) = (Vector1::new(0.001), Vector1::new(0.1));
        let (x, v) = (Vector1::new(-0.02), Vector1::new(0.05));
        normal_into(&g, (&phi, &phi_dot), |a| (x[a], v[a]), &mut out);
        assert!((out[0] - (400.0 * 0.021 + 30.0 * 0.05)).abs() < 1e-12);
        let (xd, vd) = Admittance::rates(&g, 0, 3.0, -0.02, 0.05);
        assert_eq!(xd, 0.05);
        assert!((vd - (3.0 - 8.0 * 0.05) / 2.0).abs() < 1e-15);
        assert_eq!(Admittance::rates(&g, 0, 0.0, -0.02, 0.0), (0.0, 0.0));
    }
}
