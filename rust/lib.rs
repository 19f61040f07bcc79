//! # motionforce
//!
//! Robust and adaptive robust motion/force control of mechanical systems
//! under holonomic and nonholonomic constraints, after *Robust Motion/Force
//! Control of Uncertain Holonomic/Nonholonomic Mechanical Systems*.
//! Equation numbers in these docs are the paper's.
//!
//! - [`plant`]: the model (1) restricted to its constraint (3), (5);
//! - [`rigid_body`]: the terms of (1) for a URDF robot (CRBA, RNEA, Coriolis, Jacobian);
//! - [`controller`]: the laws (7), (14), (15)-(16), (20)-(21) and PI force feedback;
//! - [`integrator`]: fixed-step Euler, semi-implicit Euler and RK4;
//! - [`closed_loop`]: the continuous and the sampled loop;
//! - [`config`] and [`sim`]: from a configuration to a run;
//! - [`toml_text`]: TOML text read, with the line of every key;
//! - [`capi`]: the standalone controller for C and C++ (`include/motionforce.h`).
//!
//! ```
//! use motionforce::plant::{Plant, TwoLink, TwoLinkCircle};
//! use nalgebra::Vector1;
//!
//! let arm = TwoLink { m1: 1.0, m2: 2.0, l1: 1.0, l2: 1.0, g: 9.8 };
//! let plant = TwoLinkCircle::new(arm, 2f64.sqrt(), 1.0).unwrap();
//! let terms = plant.evaluate(&Vector1::new(1.0), &Vector1::new(0.0)).unwrap();
//! // On the circle of radius sqrt(2) the elbow sits at a right angle.
//! assert!((terms.q[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
//! assert!(plant.residual(&terms, &mut ()).unwrap() < 1e-15);
//! ```
#![deny(missing_docs)]
// `!(x > 0.0)` is how validation rejects NaN along with the out-of-range
// values; the suggested `partial_cmp` form hides that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod capi;
pub mod closed_loop;
pub mod config;
pub mod controller;
pub mod dims;
pub mod disturbance;
pub mod error;
pub mod integrator;
pub mod linalg;
pub mod live;
pub mod plant;
pub mod recorder;
pub mod reference;
pub mod rigid_body;
pub mod robots;
pub mod schedule;
pub mod schema;
pub mod sim;
pub mod sincos;
pub mod splitmix;
pub mod toml_text;
pub mod validate;

#[cfg(feature = "python")]
mod py;

pub use error::{Error, Result};
