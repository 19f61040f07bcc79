//! The bias torques `C(q, q') q' + G(q)` by recursive Newton-Euler
//! (Featherstone, ch. 5) with `q'' = 0`, the gravity torques `G(q)` alone,
//! and the product `C(q, q') x` with any `x` by Newton-Euler with two
//! velocities (Slotine and Li's form): `q'` in the velocity recursion and
//! `x` in the acceleration-like one, so that no `n x n` matrix is built.
//! Gravity enters as an upward acceleration `-g` of the base.

use super::data::RigidBodyData;
use super::model::Model;
use super::spatial::Force;
use super::spatial::Motion;
use nalgebra::{DVector, Vector3};

/// The base's fictitious acceleration that stands for gravity.
fn base_acceleration(model: &Model) -> Motion {
    Motion {
        linear: -model.gravity,
        angular: Vector3::zeros(),
    }
}

/// The bias torques, after both kinematic passes.
pub(super) fn fill_bias(model: &Model, data: &mut RigidBodyData) {
    let a0 = base_acceleration(model);
    for k in 0..model.nq() {
        let y = &data.body_inertia[k];
        let v = &data.velocity[k];
        // f = I a + v ×* I v: the force that gives the body its acceleration.
        data.force[k] = y
            .apply(&data.acceleration[k].add(&a0))
            .add(&v.cross_force(&y.apply(v)));
    }
    backward_pass(model, &mut data.force, &data.axis, &mut data.bias);
}

/// Newton-Euler's backward pass: each joint transmits the force of every
/// body it carries (`force` becomes the subtrees' sums), and its torque is
/// that force along its axis, into `out`.
fn backward_pass(model: &Model, force: &mut [Force], axis: &[Motion], out: &mut DVector<f64>) {
    model.sum_subtrees(force, |p, k| *p = p.add(k));
    for k in 0..model.nq() {
        out[k] = axis[k].dot(&force[k]);
    }
}

/// `C(q, q') x` (N m or N for `x` in rad/s or m/s), after both kinematic
/// passes (at `q'`), into `data.coriolis_product`: the Coriolis matrix of
/// [`super::coriolis`] times `x`, in `O(n)`.
///
/// That matrix is `sum_k J_k^T (I_k J_k' + B(I_k, v_k) J_k)` over the bodies,
/// with `J_k` body `k`'s world-frame Jacobian and `B(I, v) u = (v ×* I u - I
/// (v × u) + u ×* I v) / 2`; its product with `x` takes each body's twist
/// `u_k = J_k x` and `J_k' x`, both by the forward recursion with `x` in
/// place of `q'` (`S_k x_k` and `S_k' x_k` added to the parent's), and
/// `f_k = I_k J_k' x + B(I_k, v_k) u_k` through the backward pass. At
/// `x = q'`, `f_k` is the bias's `I_k a_k + v_k ×* I_k v_k` without gravity.
pub(super) fn fill_coriolis_product(model: &Model, x: &[f64], data: &mut RigidBodyData) {
    for (k, &xk) in x.iter().enumerate() {
        let (u_parent, a_parent) =
            super::kinematics::parents(model, k, &data.velocity_x, &data.acceleration_x);
        let u = u_parent.add(&data.axis[k].scale(xk));
        let a = a_parent.add(&data.axis_rate[k].scale(xk));
        let y = &data.body_inertia[k];
        let v = &data.velocity[k];
        let b_u = v.cross_force(&y.apply(&u)).to_vector() - y.apply(&v.cross(&u)).to_vector()
            + u.cross_force(&y.apply(v)).to_vector();
        data.force[k] = Force::from_vector(&(y.apply(&a).to_vector() + b_u * 0.5));
        data.velocity_x[k] = u;
        data.acceleration_x[k] = a;
    }
    backward_pass(
        model,
        &mut data.force,
        &data.axis,
        &mut data.coriolis_product,
    );
}

/// The gravity torques, after [`crba::composite_inertias`]: each joint holds
/// the weight of all the bodies it carries.
pub(super) fn fill_gravity(model: &Model, data: &mut RigidBodyData) {
    let a0 = base_acceleration(model);
    for k in 0..model.nq() {
        data.g[k] = data.axis[k].dot(&data.composite[k].apply(&a0));
    }
}

model_terms! {
    /// `C(q, q') q' + G(q)`: the joint torques (N m, or N for a prismatic
    /// joint) that hold the robot at `q'' = 0`.
    pub fn bias(q, qdot) -> DVector<f64> = [Positions(q), Velocities(qdot), Bias] => bias;

    /// `C(q, q') x` (N m, or N for a prismatic joint, for `x` in rad/s or
    /// m/s) without the matrix: by Newton-Euler with two velocities, `O(n)`
    /// against the `O(n^2)` assembly of [`Model::coriolis`], and equal to its
    /// product with `x` to rounding. With `x = q'` it is the velocity part
    /// of [`Model::bias`]; with Slotine and Li's reference velocity `x =
    /// q'_r` it is the `C q'_r` of a passivity-based law.
    pub fn coriolis_product(q, qdot, x) -> DVector<f64> =
        [Positions(q), Velocities(qdot), CoriolisProduct(x)] => coriolis_product;

    /// The gravity torques `G(q)` (N m, or N for a prismatic joint).
    pub fn gravity_torque(q) -> DVector<f64> = [Positions(q), Composite, Gravity] => g;
}
