//! A planar root in front of a URDF description: the robot's root link moves
//! on the ground plane of the base frame by `x`, `y` (m, prismatic along the
//! base frame's x and y) and `theta` (rad, about its z), the three joints
//! Pinocchio's model gets from a `JointModelPlanar` root, or from prismatic
//! x, prismatic y and revolute z in front of the file.

use super::model::{JointMotion, Model};
use super::spatial::Transform;
use super::urdf_reader::{Description, Joint, JointKind, JointLimits, Link};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};

/// The names of the planar root's three joints, the first three of `q`.
pub const PLANAR_JOINTS: [&str; 3] = ["x", "y", "theta"];

/// A massless link of the planar root.
fn massless(name: &str) -> Link {
    Link {
        name: name.into(),
        mass: 0.0,
        frame: Transform::identity(),
        about_com: Matrix3::zeros(),
        size: 0.0,
        cylinder_radius: None,
    }
}

impl Description {
    /// This description with the planar root in front of its root link:
    /// links `planar_world`, `planar_x`, `planar_y` (massless) and joints
    /// `x`, `y`, `theta` ([`PLANAR_JOINTS`]), so that `q` starts with them
    /// and goes on in the file's order. An error naming `path` where the
    /// file has a joint or link of those names already.
    pub fn with_planar_root(&self) -> Result<Description> {
        let links = ["planar_world", "planar_x", "planar_y"];
        for name in PLANAR_JOINTS {
            if self.joints.iter().any(|j| j.name == name) {
                return Err(Error::config(
                    "path",
                    format!("the file has a joint named {name:?}, which the planar base takes"),
                ));
            }
        }
        for name in links {
            if self.links.iter().any(|l| l.name == name) {
                return Err(Error::config(
                    "path",
                    format!("the file has a link named {name:?}, which the planar base takes"),
                ));
            }
        }
        let mut d = self.clone();
        let first = d.links.len();
        d.links.extend(links.iter().map(|n| massless(n)));
        let chain = [
            (
                PLANAR_JOINTS[0],
                JointKind::Prismatic,
                Vector3::x(),
                first,
                first + 1,
            ),
            (
                PLANAR_JOINTS[1],
                JointKind::Prismatic,
                Vector3::y(),
                first + 1,
                first + 2,
            ),
            (
                PLANAR_JOINTS[2],
                JointKind::Continuous,
                Vector3::z(),
                first + 2,
                self.root,
            ),
        ];
        for (name, kind, axis, parent, child) in chain {
            d.children.push(Vec::new());
            d.children[parent].push(d.joints.len());
            d.joints.push(Joint {
                name: name.into(),
                kind,
                origin: Transform::identity(),
                axis,
                parent,
                child,
                limits: JointLimits::default(),
            });
        }
        d.children.truncate(d.links.len());
        d.root = first;
        Ok(d)
    }

    /// The joint named `name`, where the file has one.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// The link named `name`, where the file has one.
    pub fn link(&self, name: &str) -> Option<&Link> {
        self.links.iter().find(|l| l.name == name)
    }
}

/// Where a moving joint sits: its parent body, its origin and its axis in
/// that body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFrame {
    /// The body it moves on (an index into `q`); `None` for the fixed base.
    pub parent: Option<usize>,
    /// Its origin in the parent body's frame (m).
    pub origin: Vector3<f64>,
    /// Its unit axis in the parent body's frame; `None` for a prismatic joint.
    pub revolute_axis: Option<Vector3<f64>>,
}

impl Model {
    /// Where moving joint `k` sits ([`JointFrame`]).
    pub fn joint_frame(&self, k: usize) -> JointFrame {
        let at = &self.placement[k];
        JointFrame {
            parent: self.parent[k],
            origin: at.translation,
            revolute_axis: match self.motion[k] {
                JointMotion::Revolute(a) => Some(at.rotation * a),
                JointMotion::Prismatic(_) => None,
            },
        }
    }
}
