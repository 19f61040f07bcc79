//! Rigid-body dynamics of a fixed-base robot read from a URDF file, after
//! Featherstone's *Rigid Body Dynamics Algorithms* and as Pinocchio computes
//! them: the terms of the model (1), `D(q) q'' + C(q, q') q' + G(q) = tau`,
//! and the kinematics of one tip point.
//!
//! - [`urdf_reader`]: reading and checking the description;
//! - [`model`]: the tree of bodies (fixed and locked joints merged);
//! - [`spatial`]: motion and force vectors, transforms, inertias;
//! - `crba`, `rnea`, `coriolis`, `jacobian`: `D`, `C q' + G`, `G` and the
//!   product `C x` without the matrix, `C`, and the tip's position, Jacobian
//!   and `J' q'`.
//!
//! Every evaluation writes into a [`RigidBodyData`] made once for the model and
//! allocates nothing; [`Model::evaluate`] fills every term in one pass.
//!
//! ```
//! use motionforce::rigid_body::{Model, Options};
//!
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="rod"><inertial><origin xyz="0 0 -1"/><mass value="2"/>
//!     <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
//!   <joint name="hinge" type="continuous"><parent link="base"/><child link="rod"/>
//!     <axis xyz="0 1 0"/></joint>
//! </robot>"#;
//! let model = Model::from_urdf_str(urdf, &Options::new("rod")).unwrap();
//! let mut data = model.data();
//! model.evaluate(&[0.5], &[0.0], &mut data).unwrap();
//! // A point mass of 2 kg at 1 m: D = m l², G = m g l sin q.
//! assert!((data.inertia()[(0, 0)] - 2.0).abs() < 1e-15);
//! assert!((data.gravity_torque()[0] - 2.0 * 9.81 * 0.5f64.sin()).abs() < 1e-14);
//! ```

/// Declares terms of [`Model`], each one pass of the [`Step`]s it needs with
/// `data` as the buffers, read off the field of `data` the pass fills: `pub
/// fn name(coordinates) -> Type = [steps] => field;`, each coordinate a slice
/// the steps read.
macro_rules! model_terms {
    ($(
        $(#[doc = $doc:literal])*
        pub fn $name:ident($($arg:ident),*) -> $ty:ty = [$($step:expr),* $(,)?] => $field:ident;
    )*) => {
        impl $crate::rigid_body::Model {
            $(
                $(#[doc = $doc])*
                pub fn $name<'w>(
                    &self,
                    $($arg: &[f64],)*
                    data: &'w mut $crate::rigid_body::RigidBodyData,
                ) -> $crate::error::Result<&'w $ty> {
                    use $crate::rigid_body::Step::*;
                    self.pass(data, &[$($step),*])?;
                    Ok(&data.$field)
                }
            )*
        }
    };
}

mod coriolis;
mod crba;
mod data;
mod jacobian;
mod kinematics;
pub mod model;
pub mod planar;
mod rnea;
pub mod spatial;
pub mod urdf_reader;

pub use data::RigidBodyData;
pub use model::{Model, Options};
pub use urdf_reader::JointLimits;

use crate::error::{Error, Result};

/// One step of an evaluation, with the coordinates it reads; a pass runs
/// its steps in the order given, each after those its function names.
#[derive(Clone, Copy, Debug)]
enum Step<'a> {
    /// Placements and axes at `q` ([`kinematics::placements`]).
    Placements(&'a [f64]),
    /// Placements, axes and world inertias at `q` ([`kinematics::positions`]).
    Positions(&'a [f64]),
    /// Twists, axis rates and accelerations at `q'` ([`kinematics::velocities`]).
    Velocities(&'a [f64]),
    /// The composite inertias.
    Composite,
    /// `D`.
    Inertia,
    /// `C q' + G`.
    Bias,
    /// `G`.
    Gravity,
    /// `C`.
    Coriolis,
    /// `C x` for the `x` given, without `C` ([`rnea::fill_coriolis_product`]).
    CoriolisProduct(&'a [f64]),
    /// The tip's position.
    TipPosition,
    /// The tip's Jacobian.
    Jacobian,
    /// The tip's `J'(q, q')`.
    JacobianRate,
    /// The tip's `J' q'`.
    JdotQdot,
}

impl Model {
    /// Checks the coordinates the steps read and `data`, then runs `steps`
    /// into `data`: the one sequence behind every evaluation. A pass with
    /// no position step continues from the position pass `data` holds.
    fn pass(&self, data: &mut RigidBodyData, steps: &[Step]) -> Result<()> {
        let mut placed = false;
        for step in steps {
            match *step {
                Step::Placements(q) | Step::Positions(q) => {
                    self.check("q", q)?;
                    placed = true;
                }
                Step::Velocities(qdot) => self.check("qdot", qdot)?,
                Step::CoriolisProduct(x) => self.check("x", x)?,
                _ => {}
            }
        }
        data.check(self.nq())?;
        if !placed && !data.inertias_at_placements {
            return Err(Error::Input {
                what: "data".into(),
                message: "holds no position pass of the whole model to continue from".into(),
            });
        }
        for step in steps {
            match *step {
                Step::Placements(q) => kinematics::placements(self, q, data),
                Step::Positions(q) => kinematics::positions(self, q, data),
                Step::Velocities(qdot) => kinematics::velocities(self, qdot, data),
                Step::Composite => crba::composite_inertias(self, data),
                Step::Inertia => crba::fill_inertia(self, data),
                Step::Bias => rnea::fill_bias(self, data),
                Step::Gravity => rnea::fill_gravity(self, data),
                Step::Coriolis => coriolis::fill_coriolis(self, data),
                Step::CoriolisProduct(x) => rnea::fill_coriolis_product(self, x, data),
                Step::TipPosition => jacobian::fill_position(self, data),
                Step::Jacobian => jacobian::fill_jacobian(self, data),
                Step::JacobianRate => jacobian::fill_jacobian_rate(self, data),
                Step::JdotQdot => jacobian::fill_jdot_qdot(self, data),
            }
        }
        Ok(())
    }

    /// Every term at `(q, q')` in one pass, into `data`: `D`, `C`, `C q' + G`,
    /// `G`, and the tip's position, Jacobian and `J' q'` (read them with the
    /// data.s accessors).
    pub fn evaluate(&self, q: &[f64], qdot: &[f64], data: &mut RigidBodyData) -> Result<()> {
        use Step::*;
        self.pass(
            data,
            &[
                Positions(q),
                Velocities(qdot),
                Composite,
                Inertia,
                Bias,
                Gravity,
                Coriolis,
                TipPosition,
                Jacobian,
                JdotQdot,
            ],
        )
    }

    /// The first half of an evaluation whose velocity follows from the
    /// position's Jacobian (a constrained robot's `q' = L(q) nu`): at `q`,
    /// the placements, world inertias, and the tip's position and Jacobian.
    /// [`Model::evaluate_velocity`] completes it.
    pub fn evaluate_position(&self, q: &[f64], data: &mut RigidBodyData) -> Result<()> {
        use Step::*;
        self.pass(data, &[Positions(q), TipPosition, Jacobian])
    }

    /// The second half, at `qdot` after [`Model::evaluate_position`]: `D`,
    /// `C q' + G`, `G`, `C`, the tip's `J'(q, q')` and `J' q'`. Fails if no
    /// position pass precedes it.
    pub fn evaluate_velocity(&self, qdot: &[f64], data: &mut RigidBodyData) -> Result<()> {
        self.pass(data, &Self::velocity_steps(qdot))
    }

    /// [`Model::evaluate_velocity`] with the bias `C q' + G` by Newton-Euler
    /// alone, `C` and `G` left as they were: what the motion (1) needs, at a
    /// fraction of the cost of `C`.
    pub fn evaluate_velocity_bias(&self, qdot: &[f64], data: &mut RigidBodyData) -> Result<()> {
        self.pass(data, &Self::velocity_steps(qdot)[..6])
    }

    /// The steps of the second half: those of the motion (1) first, then `G`
    /// and `C`.
    fn velocity_steps(qdot: &[f64]) -> [Step<'_>; 8] {
        use Step::*;
        [
            Velocities(qdot),
            Composite,
            Inertia,
            JacobianRate,
            JdotQdot,
            Bias,
            Gravity,
            Coriolis,
        ]
    }
}
