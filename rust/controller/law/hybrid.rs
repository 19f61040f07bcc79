//! Hybrid position/force control (Raibert and Craig 1981), in Khatib's
//! operational-space form (1987), with the selection given by the
//! constraint's normal: along the surface computed torque with the
//! controller's model, `u = D_m (W a + W' nu) + C_m q' + G_m` with `a = y_d''
//! - 2 zeta omega e' - omega^2 e`, and along the normal the PI force law
//! `lambda_c = lambda_d - K_lambda e_lambda - K_I int e_lambda`
//! ([`crate::controller::ForcePi`]).

use super::task::TaskGains;
use super::{ComputedTorque, ControlLaw};
use crate::controller::workspace::LawWorkspace;
use crate::dims::{Sizes, SizesAllocator};
use crate::plant::Terms;
use crate::reference::RefSample;
use nalgebra::{DefaultAllocator, OVector};

/// Hybrid position/force control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hybrid;

impl ControlLaw for Hybrid {}

impl Hybrid {
    /// The motion command at the model's `terms` for the errors `e`, `e'`
    /// and the reference `r`: the reference acceleration `a` into `acc`, and
    /// `u` into `ws.model`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn motion_into<S: Sizes>(
        &self,
        g: &TaskGains<S>,
        terms: &Terms<S>,
        r: &RefSample<S::R, S::C>,
        e: &OVector<f64, S::R>,
        e_dot: &OVector<f64, S::R>,
        acc: &mut OVector<f64, S::R>,
        ws: &mut LawWorkspace<S>,
    ) where
        DefaultAllocator: SizesAllocator<S>,
    {
        let (kp, kd) = (g.omega * g.omega, 2.0 * g.zeta * g.omega);
        for i in 0..acc.nrows() {
            acc[i] = r.yddot[i] - kd * e_dot[i] - kp * e[i];
        }
        ComputedTorque.model_into(terms, acc, ws);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dims::Fixed;
    use nalgebra::{Const, Matrix1, Vector1, Vector2};

    /// With the exact model, `W^T` of the command is `W^T D W a + ...`: at
    /// rest on the two-link arm's circle, `u = D W a + G`.
    #[test]
    fn at_rest_the_command_is_the_inertia_times_the_acceleration_plus_gravity() {
        type S = Fixed<2, 2, 1, 1, 1>;
        let dims: S = crate::dims::Dims {
            n: Const,
            m: Const,
            r: Const,
            c: Const,
            p: Const,
        };
        let mut terms = crate::plant::Terms::<S>::zeros(&dims);
        terms.d = nalgebra::Matrix2::new(5.0, 2.0, 2.0, 2.0);
        terms.g = Vector2::new(1.0, 0.5);
        terms.w = nalgebra::Matrix2x1::new(1.0, 0.0);
        terms.j = nalgebra::Matrix1x2::new(0.0, -2.0);
        let given = super::super::task::GivenGains::default();
        let g = TaskGains::<S>::new(3.0, 1.0, given, Const, Const);
        let mut r = RefSample::zeros(Const::<1>, Const::<1>);
        r.yddot = Vector1::new(0.5);
        let (e, e_dot) = (Vector1::new(0.1), Vector1::new(-0.2));
        let mut acc = Vector1::zeros();
        let mut ws = LawWorkspace::for_terms(&terms);
        Hybrid.motion_into(&g, &terms, &r, &e, &e_dot, &mut acc, &mut ws);
        let a = 0.5 - 6.0 * -0.2 - 9.0 * 0.1;
        assert_eq!(acc, Vector1::new(a));
        let want = terms.d * terms.w * Matrix1::new(a) + terms.g;
        assert!((ws.model - want).amax() < 1e-14);
    }
}
