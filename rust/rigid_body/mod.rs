//! Rigid-body dynamics of a fixed-base robot read from a URDF file, after
//! Featherstone's *Rigid Body Dynamics Algorithms* and as Pinocchio computes
//! them.
//!
//! - [`urdf`]: reading and checking the description;
//! - [`spatial`]: motion and force vectors, transforms, inertias.

pub mod spatial;
pub mod urdf;
