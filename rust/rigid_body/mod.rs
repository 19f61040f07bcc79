//! Rigid-body dynamics of a fixed-base robot read from a URDF file, after
//! Featherstone's *Rigid Body Dynamics Algorithms* and as Pinocchio computes
//! them: the terms of the model (1), `D(q) q'' + C(q, q') q' + G(q) = tau`,
//! and the kinematics of one tip point.
//!
//! - [`urdf_reader`]: reading and checking the description;
//! - [`model`]: the tree of bodies (fixed and locked joints merged);
//! - [`spatial`]: motion and force vectors, transforms, inertias;
//! - `crba`, `rnea`, `coriolis`, `jacobian`: `D`, `C q' + G` and `G`, `C`,
//!   and the tip's position, Jacobian and `J' q'`.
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

mod coriolis;
mod crba;
mod data;
mod jacobian;
mod kinematics;
pub mod model;
mod rnea;
pub mod spatial;
pub mod urdf_reader;

pub use data::RigidBodyData;
pub use model::{Model, Options};
pub use urdf_reader::JointLimits;

use crate::error::Result;

impl Model {
    /// Every term at `(q, q')` in one pass, into `data`: `D`, `C`, `C q' + G`,
    /// `G`, and the tip's position, Jacobian and `J' q'` (read them with the
    /// data.s accessors).
    pub fn evaluate(&self, q: &[f64], qdot: &[f64], data: &mut RigidBodyData) -> Result<()> {
        self.check("q", q)?;
        self.check("qdot", qdot)?;
        data.check(self.nq())?;
        kinematics::positions(self, q, data);
        kinematics::velocities(self, qdot, data);
        crba::composite_inertias(self, data);
        crba::fill_inertia(self, data);
        rnea::fill_bias(self, data);
        rnea::fill_gravity(self, data);
        coriolis::fill_coriolis(self, data);
        jacobian::fill_position(self, data);
        jacobian::fill_jacobian(self, data);
        jacobian::fill_jdot_qdot(self, data);
        Ok(())
    }

    /// The first half of an evaluation whose velocity follows from the
    /// position's Jacobian (a constrained robot's `q' = L(q) nu`): at `q`,
    /// the placements, world inertias, and the tip's position and Jacobian.
    /// [`Model::evaluate_velocity`] completes it.
    pub fn evaluate_position(&self, q: &[f64], data: &mut RigidBodyData) -> Result<()> {
        self.check("q", q)?;
        data.check(self.nq())?;
        kinematics::positions(self, q, data);
        jacobian::fill_position(self, data);
        jacobian::fill_jacobian(self, data);
        Ok(())
    }

    /// The second half, at `qdot` after [`Model::evaluate_position`]: `D`,
    /// `C`, `G`, the tip's `J'(q, q')` and `J' q'` (the bias `C q' + G` is
    /// left as it was). Fails if no position pass precedes it.
    pub fn evaluate_velocity(&self, qdot: &[f64], data: &mut RigidBodyData) -> Result<()> {
        self.velocity_pass(qdot, data)?;
        rnea::fill_gravity(self, data);
        coriolis::fill_coriolis(self, data);
        Ok(())
    }

    /// [`Model::evaluate_velocity`] with the bias `C q' + G` by Newton-Euler
    /// in place of `C` and `G`, which are left as they were: what the motion
    /// (1) needs, at a fraction of the cost of `C`.
    pub fn evaluate_velocity_bias(&self, qdot: &[f64], data: &mut RigidBodyData) -> Result<()> {
        self.velocity_pass(qdot, data)?;
        rnea::fill_bias(self, data);
        Ok(())
    }

    /// The part of both second halves they share: the velocities, `D` and
    /// the tip's Jacobian rate.
    fn velocity_pass(&self, qdot: &[f64], data: &mut RigidBodyData) -> Result<()> {
        self.check("qdot", qdot)?;
        data.check(self.nq())?;
        if !data.inertias_at_placements {
            return Err(crate::error::Error::Input {
                what: "data".into(),
                message: "holds no position pass of the whole model to continue from".into(),
            });
        }
        kinematics::velocities(self, qdot, data);
        crba::composite_inertias(self, data);
        crba::fill_inertia(self, data);
        jacobian::fill_jacobian_rate(self, data);
        jacobian::fill_jdot_qdot(self, data);
        Ok(())
    }
}
