//! The kinematic tree of a fixed-base robot, built from a URDF description:
//! one body per moving joint, fixed and locked joints merged into their
//! parent body with their inertia, and the tip point the plant follows.
//!
//! The moving joints are numbered in Pinocchio's order for a URDF loaded with
//! `buildModelFromUrdf`: depth-first from the root link, a link's child
//! joints taken in the order of their names (urdfdom keeps joints in a map by
//! name). For a serial arm that is the order along the chain. Locking joints
//! keeps the order of the others, as Pinocchio's `buildReducedModel` does.

use super::spatial::{Inertia, Transform};
use super::urdf_reader::{self, Description, JointKind, JointLimits};
use crate::error::{Error, Num, Result};
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

/// How to build a [`Model`] from a description.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The link (or joint: a joint's frame is its child link's) that carries
    /// the tip point.
    pub tip: String,
    /// The tip point in the tip frame (m). Default: its origin.
    pub point: [f64; 3],
    /// Gravity in the root link's frame (m/s²). Default: `[0, 0, -9.81]`.
    pub gravity: [f64; 3],
    /// Joints held fixed, with their values (rad for a revolute or continuous
    /// joint, m for a prismatic one), such as a gripper's fingers. Default: none.
    pub locked: Vec<(String, f64)>,
    /// A point mass (kg) at the tip point, moving with the tip's body: a
    /// payload held by the tool. Default: 0.
    pub payload: f64,
}

impl Options {
    /// The defaults for the tip frame `tip`.
    pub fn new(tip: impl Into<String>) -> Self {
        Options {
            tip: tip.into(),
            point: [0.0; 3],
            gravity: [0.0, 0.0, -9.81],
            locked: Vec::new(),
            payload: 0.0,
        }
    }
}

/// The motion a 1-DoF joint allows, about or along a unit axis in its frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum JointMotion {
    /// A rotation about the axis by the coordinate (rad).
    Revolute(Vector3<f64>),
    /// A translation along the axis by the coordinate (m).
    Prismatic(Vector3<f64>),
}

impl JointMotion {
    /// The joint's transform (child frame in the joint frame) at coordinate `q`.
    pub(super) fn transform(&self, q: f64) -> Transform {
        match self {
            JointMotion::Revolute(a) => Transform::rotation_about(a, q),
            JointMotion::Prismatic(a) => Transform::translation_by(a * q),
        }
    }
}

/// The tip point: where it is fixed.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Tip {
    /// The body it moves with; `None` for the fixed base.
    pub(super) body: Option<usize>,
    /// Its coordinates in that body's frame (m).
    pub(super) point: Vector3<f64>,
}

/// A fixed-base tree of rigid bodies, one per moving joint.
///
/// Body `k` is moved by joint `k` (coordinate `q[k]`); its frame is the URDF
/// frame of the joint's child link. Parents come before their children.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub(super) joint_names: Vec<String>,
    /// Each moving joint's limits from the file, in the order of `q`.
    pub(super) joint_limits: Vec<JointLimits>,
    /// Each body's parent body; `None` for a body on the fixed base.
    pub(super) parent: Vec<Option<usize>>,
    /// Each joint's frame in its parent body's frame.
    pub(super) placement: Vec<Transform>,
    pub(super) motion: Vec<JointMotion>,
    /// Each body's inertia in its frame, with the links welded to it.
    pub(super) inertia: Vec<Inertia>,
    /// Gravity in the base frame (m/s²).
    pub(super) gravity: Vector3<f64>,
    pub(super) tip: Tip,
    /// What is physically wrong in the file's links that move (see
    /// [`urdf_reader::Link::inertia`]), one line each naming the link and the values.
    pub(super) notes: Vec<String>,
    /// This model's number among those built by the process: a `RigidBodyData`
    /// keeps the placements it last computed only for the model they are of.
    pub(super) id: u64,
}

/// The next [`Model`]'s `id`.
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn finite3(field: &str, x: [f64; 3]) -> Result<Vector3<f64>> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::config(
            format!("{field}[{i}]"),
            format!("{} is not finite", Num(x[i])),
        )),
        None => Ok(Vector3::from(x)),
    }
}

impl Model {
    /// Reads the URDF file at `path` and builds its model.
    pub fn from_urdf_file(path: impl AsRef<Path>, options: &Options) -> Result<Self> {
        Self::new(&urdf_reader::read_file(path.as_ref())?, options)
    }

    /// Builds the model of a URDF document.
    pub fn from_urdf_str(xml: &str, options: &Options) -> Result<Self> {
        Self::new(&urdf_reader::read_str(xml)?, options)
    }

    /// Builds the model of a checked description.
    pub fn new(description: &Description, options: &Options) -> Result<Self> {
        let d = description;
        let gravity = finite3("gravity", options.gravity)?;
        let point = finite3("point", options.point)?;
        let locked = locked_values(d, &options.locked)?;

        let mut model = Model {
            joint_names: Vec::new(),
            joint_limits: Vec::new(),
            parent: Vec::new(),
            placement: Vec::new(),
            motion: Vec::new(),
            inertia: Vec::new(),
            gravity,
            tip: Tip { body: None, point },
            notes: Vec::new(),
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        };
        // Where each link is: the body it is welded to (None: the base) and
        // its frame in that body's frame.
        let mut owner: Vec<Option<usize>> = vec![None; d.links.len()];
        let mut in_owner = vec![Transform::identity(); d.links.len()];
        for j in d.preorder() {
            let joint = &d.joints[j];
            let (p, c) = (joint.parent, joint.child);
            let at = in_owner[p].compose(&joint.origin);
            let motion = match joint.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    Some(JointMotion::Revolute(joint.axis))
                }
                JointKind::Prismatic => Some(JointMotion::Prismatic(joint.axis)),
                JointKind::Fixed => None,
            };
            match (motion, locked.get(&j)) {
                (Some(m), None) => {
                    let judged = d.links[c].inertia()?;
                    model.notes.extend(judged.note);
                    owner[c] = Some(model.parent.len());
                    model.joint_names.push(joint.name.clone());
                    model.joint_limits.push(joint.limits);
                    model.parent.push(owner[p]);
                    model.placement.push(at);
                    model.motion.push(m);
                    model.inertia.push(judged.inertia);
                }
                (m, value) => {
                    let welded = match (m, value) {
                        (Some(m), Some(&v)) => at.compose(&m.transform(v)),
                        _ => at,
                    };
                    owner[c] = owner[p];
                    in_owner[c] = welded;
                    // Links welded to the base do not move: their inertia
                    // plays no part, and is not judged (Pinocchio and
                    // MuJoCo leave it out as well).
                    if let Some(b) = owner[p] {
                        // part of body b: judged at the body's scale (an
                        // antenna of 1e-7 kg m^2 on a 30 kg base)
                        let body = model.inertia[b]
                            .rotational
                            .symmetric_eigen()
                            .eigenvalues
                            .max();
                        let judged = d.links[c].inertia_at(body.max(0.0))?;
                        model.notes.extend(judged.note);
                        let y = welded.inertia(&judged.inertia);
                        model.inertia[b] = model.inertia[b].add(&y);
                    }
                }
            }
        }
        let frame = d
            .links
            .iter()
            .position(|l| l.name == options.tip)
            .or_else(|| {
                d.joints
                    .iter()
                    .find(|j| j.name == options.tip)
                    .map(|j| j.child)
            })
            .ok_or_else(|| {
                let names: Vec<&str> = d.links.iter().map(|l| l.name.as_str()).collect();
                Error::config(
                    "tip",
                    format!(
                        "no link or joint is named '{}'; the links are {names:?}",
                        options.tip
                    ),
                )
            })?;
        model.tip = Tip {
            body: owner[frame],
            point: in_owner[frame].point(&point),
        };
        if !(options.payload >= 0.0 && options.payload.is_finite()) {
            return Err(Error::config(
                "payload",
                format!("{} kg: needs a finite mass >= 0", Num(options.payload)),
            ));
        }
        // A payload on the fixed base does not move: it plays no part.
        if let (Some(b), true) = (model.tip.body, options.payload > 0.0) {
            let mass =
                Inertia::from_com(options.payload, model.tip.point, nalgebra::Matrix3::zeros());
            model.inertia[b] = model.inertia[b].add(&mass);
        }
        Ok(model)
    }

    /// The number of moving joints, `n`: the size of `q`.
    pub fn nq(&self) -> usize {
        self.joint_names.len()
    }

    /// The moving joints' names, in the order of `q`.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The moving joints' limits as the file gives them, in the order of `q`.
    pub fn joint_limits(&self) -> &[JointLimits] {
        &self.joint_limits
    }

    /// What is physically wrong in the links that move, one line each
    /// naming the link and the values (a principal moment that breaks the
    /// triangle inequality): the model is built as the file says, as
    /// Pinocchio and MuJoCo build it. Empty for a sound file.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Gravity in the base frame (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Checks that `x` has `nq` finite entries.
    pub(super) fn check(&self, what: &str, x: &[f64]) -> Result<()> {
        if x.len() != self.nq() {
            return Err(Error::Input {
                what: what.into(),
                message: format!(
                    "has {} entries, the model has {} joints",
                    x.len(),
                    self.nq()
                ),
            });
        }
        match x.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(Error::Input {
                what: format!("{what}[{i}]"),
                message: format!("{} is not finite", Num(x[i])),
            }),
            None => Ok(()),
        }
    }

    /// The bodies from `k` to the base: `k`, its parent, and so on.
    pub(super) fn chain(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(Some(k), move |&i| self.parent[i])
    }

    /// Adds each body's entry of `x` into its parent's with `add`, from the
    /// leaves up (children come after their parents): each entry becomes
    /// the sum over its body's subtree.
    pub(super) fn sum_subtrees<T>(&self, x: &mut [T], add: impl Fn(&mut T, &T)) {
        for k in (0..self.nq()).rev() {
            if let Some(p) = self.parent[k] {
                let (above, below) = x.split_at_mut(k);
                add(&mut above[p], &below[0]);
            }
        }
    }
}

/// The locked joints by index in the description, each checked.
fn locked_values(d: &Description, locked: &[(String, f64)]) -> Result<HashMap<usize, f64>> {
    let mut out = HashMap::with_capacity(locked.len());
    for (name, value) in locked {
        let field = format!("locked.{name}");
        let j = d
            .joints
            .iter()
            .position(|j| &j.name == name)
            .ok_or_else(|| Error::config(&field, "no joint has this name"))?;
        if d.joints[j].kind == JointKind::Fixed {
            return Err(Error::config(&field, "the joint is fixed already"));
        }
        if !value.is_finite() {
            return Err(Error::config(
                &field,
                format!("{} is not finite", Num(*value)),
            ));
        }
        if out.insert(j, *value).is_some() {
            return Err(Error::config(&field, "the joint is locked twice"));
        }
    }
    Ok(out)
}
