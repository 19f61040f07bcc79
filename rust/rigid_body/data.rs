//! Everything one evaluation of a [`Model`] writes: the per-body
//! intermediates of the recursions and the outputs, allocated once for the
//! model's size so that an evaluation allocates nothing.

use super::model::Model;
use super::spatial::{Force, Inertia, Motion, Transform};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector, Matrix3xX, Matrix6, Vector3};

/// Buffers for one model's evaluations: make one with [`Model::data`]
/// (or [`RigidBodyData::new`]) and pass it to every call. Each body's quantities
/// are in the base (world) frame, at its origin.
#[derive(Clone, Debug)]
pub struct RigidBodyData {
    /// Each body's frame in the world.
    pub(super) placement: Vec<Transform>,
    /// Each joint's motion subspace (its unit twist) in the world frame:
    /// the columns of the body Jacobians.
    pub(super) axis: Vec<Motion>,
    /// Each body's twist.
    pub(super) velocity: Vec<Motion>,
    /// The rate of each joint's world-frame axis, `v_k × S_k`.
    pub(super) axis_rate: Vec<Motion>,
    /// Each body's spatial acceleration at `q'' = 0`, without gravity.
    pub(super) acceleration: Vec<Motion>,
    /// Each body's inertia, in the world frame.
    pub(super) body_inertia: Vec<Inertia>,
    /// The inertia of each body with all the bodies it carries.
    pub(super) composite: Vec<Inertia>,
    /// Each body's twist `J_k x` and `J_k' x` for the `x` of a product `C x`
    /// ([`Model::coriolis_product`]).
    pub(super) velocity_x: Vec<Motion>,
    pub(super) acceleration_x: Vec<Motion>,
    /// The force each joint transmits (Newton-Euler's backward pass).
    pub(super) force: Vec<Force>,
    /// The Coriolis recursion's `B` of each body's subtree (Echeandia and
    /// Wensing's 6 x 6 matrix, as in Pinocchio's `computeCoriolisMatrix`).
    pub(super) coriolis_b: Vec<Matrix6<f64>>,
    pub(super) d: DMatrix<f64>,
    pub(super) c: DMatrix<f64>,
    pub(super) bias: DVector<f64>,
    pub(super) coriolis_product: DVector<f64>,
    pub(super) g: DVector<f64>,
    pub(super) position: Vector3<f64>,
    pub(super) jacobian: Matrix3xX<f64>,
    pub(super) jdot_qdot: Vector3<f64>,
    pub(super) jacobian_rate: Matrix3xX<f64>,
    /// Whether `body_inertia` belongs to the current placements (a pass of
    /// placements alone leaves them behind).
    pub(super) inertias_at_placements: bool,
    /// The model and the `q` of the current placements, so that a pass at
    /// the same `q` (bit for bit) of the same model reuses them: a completion
    /// by Newton ends at the point it last evaluated, and the dynamics there
    /// start from its placements.
    pub(super) placed_model: Option<u64>,
    pub(super) placed_q: Vec<f64>,
}

impl RigidBodyData {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nq();
        RigidBodyData {
            placement: vec![Transform::identity(); n],
            axis: vec![Motion::zero(); n],
            velocity: vec![Motion::zero(); n],
            axis_rate: vec![Motion::zero(); n],
            acceleration: vec![Motion::zero(); n],
            body_inertia: vec![Inertia::zero(); n],
            composite: vec![Inertia::zero(); n],
            velocity_x: vec![Motion::zero(); n],
            acceleration_x: vec![Motion::zero(); n],
            force: vec![Force::zero(); n],
            coriolis_b: vec![Matrix6::zeros(); n],
            d: DMatrix::zeros(n, n),
            c: DMatrix::zeros(n, n),
            bias: DVector::zeros(n),
            coriolis_product: DVector::zeros(n),
            g: DVector::zeros(n),
            position: Vector3::zeros(),
            jacobian: Matrix3xX::zeros(n),
            jdot_qdot: Vector3::zeros(),
            jacobian_rate: Matrix3xX::zeros(n),
            inertias_at_placements: false,
            placed_model: None,
            placed_q: vec![0.0; n],
        }
    }

    /// Checks that this data was made for a model of `n` joints.
    pub(super) fn check(&self, n: usize) -> Result<()> {
        if self.placement.len() == n {
            Ok(())
        } else {
            Err(Error::Input {
                what: "data".into(),
                message: format!(
                    "was made for a model of {} joints, this one has {n}",
                    self.placement.len()
                ),
            })
        }
    }

    /// The joint-space inertia matrix `D(q)` (kg m², kg m or kg by joint
    /// kinds), as last computed.
    pub fn inertia(&self) -> &DMatrix<f64> {
        &self.d
    }

    /// The Coriolis matrix `C(q, q')`, as last computed.
    pub fn coriolis(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// `C(q, q') q' + G(q)` (N m or N), as last computed.
    pub fn bias(&self) -> &DVector<f64> {
        &self.bias
    }

    /// `C(q, q') x` (N m or N), as last computed ([`Model::coriolis_product`]).
    pub fn coriolis_product(&self) -> &DVector<f64> {
        &self.coriolis_product
    }

    /// The gravity torques `G(q)` (N m or N), as last computed.
    pub fn gravity_torque(&self) -> &DVector<f64> {
        &self.g
    }

    /// The tip point's world position (m), as last computed.
    pub fn tip_position(&self) -> &Vector3<f64> {
        &self.position
    }

    /// The tip point's world-frame linear Jacobian (3 x n), as last computed.
    pub fn tip_jacobian(&self) -> &Matrix3xX<f64> {
        &self.jacobian
    }

    /// `J'(q, q') q'` (m/s²): the tip point's acceleration at `q'' = 0`, as
    /// last computed.
    pub fn tip_jdot_qdot(&self) -> &Vector3<f64> {
        &self.jdot_qdot
    }
}

impl RigidBodyData {
    /// `J'(q, q')` (3 x n): the rate of the tip's Jacobian, as last computed.
    pub fn tip_jacobian_rate(&self) -> &Matrix3xX<f64> {
        &self.jacobian_rate
    }
}

impl Model {
    /// Buffers for this model's evaluations.
    pub fn data(&self) -> RigidBodyData {
        RigidBodyData::new(self)
    }
}
