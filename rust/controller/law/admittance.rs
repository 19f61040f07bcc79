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
use nalgebra::{DefaultAllocator, OVector};

/// A value per constraint and its rate: `(phi, phi')` or `(x_a, x_a')`.
pub type WithRate<'a, S> = (
    &'a OVector<f64, <S as Sizes>::C>,
    &'a OVector<f64, <S as Sizes>::C>,
);

/// Admittance control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Admittance;

impl ControlLaw for Admittance {}

impl Admittance {
    /// The inner loop's commanded force from the model's `phi`, `phi'` and
    /// the offset `x_a`, `x_a'`, into `out`: `K_n (phi - x_a) + D_n (phi' -
    /// x_a')`. It reads no measured force.
    #[inline(always)]
    pub fn force_into<S: Sizes>(
        &self,
        g: &TaskGains<S>,
        (phi, phi_dot): WithRate<'_, S>,
        (x_a, x_a_dot): WithRate<'_, S>,
        out: &mut OVector<f64, S::C>,
    ) where
        DefaultAllocator: SizesAllocator<S>,
    {
        for a in 0..out.nrows() {
            out[a] = g.k_n[a] * (phi[a] - x_a[a]) + g.d_n[a] * (phi_dot[a] - x_a_dot[a]);
        }
    }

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
    use crate::controller::law::task::GivenGains;
    use crate::dims::Fixed;
    use nalgebra::{Const, Vector1};

    /// The inner PD on `phi - x_a`, and the outer loop's rates at rest: the
    /// offset accelerates with the force error and stops where it vanishes.
    #[test]
    fn the_offset_moves_with_the_force_error_and_the_pd_follows_it() {
        let given = GivenGains::<Fixed<2, 2, 1, 1, 1>> {
            k_t: None,
            d_t: None,
            k_n: Some(Vector1::new(400.0)),
            d_n: Some(Vector1::new(30.0)),
            m_a: Some(Vector1::new(2.0)),
            d_a: Some(Vector1::new(8.0)),
            k_a: None,
        };
        let g = TaskGains::new(10.0, 1.0, given, Const, Const);
        let mut out = Vector1::zeros();
        let (phi, phi_dot) = (Vector1::new(0.001), Vector1::new(0.1));
        let (x, v) = (Vector1::new(-0.02), Vector1::new(0.05));
        Admittance.force_into(&g, (&phi, &phi_dot), (&x, &v), &mut out);
        assert!((out[0] - (400.0 * 0.021 + 30.0 * 0.05)).abs() < 1e-12);
        let (xd, vd) = Admittance::rates(&g, 0, 3.0, -0.02, 0.05);
        assert_eq!(xd, 0.05);
        assert!((vd - (3.0 - 8.0 * 0.05) / 2.0).abs() < 1e-15);
        assert_eq!(Admittance::rates(&g, 0, 0.0, -0.02, 0.0), (0.0, 0.0));
    }
}
