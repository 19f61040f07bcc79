//! The forward pass every algorithm starts from: each body's placement,
//! joint axis and inertia in the world frame at `q`, then its twist, the
//! rate of its axis and its acceleration at `q'' = 0` at `(q, q')`.

use super::data::RigidBodyData;
use super::model::{JointMotion, Model};
use super::spatial::Motion;
use nalgebra::Vector3;

/// Placements, axes and world inertias at `q` (checked by the caller).
pub(super) fn positions(model: &Model, q: &[f64], data: &mut RigidBodyData) {
    placements(model, q, data);
    if !data.inertias_at_placements {
        for k in 0..model.nq() {
            data.body_inertia[k] = data.placement[k].inertia(&model.inertia[k]);
        }
        data.inertias_at_placements = true;
    }
}

/// Placements and axes alone at `q`, what the kinematics of the tip needs
/// (checked by the caller); the world inertias are left as they were.
pub(super) fn placements(model: &Model, q: &[f64], data: &mut RigidBodyData) {
    let same = |a: &f64, b: &f64| a.to_bits() == b.to_bits();
    if data.placed_model == Some(model.id) && data.placed_q.iter().zip(q).all(|(a, b)| same(a, b)) {
        return;
    }
    data.inertias_at_placements = false;
    // Marked stale while it is written: a panic midway leaves no cache.
    data.placed_model = None;
    for (k, &qk) in q.iter().enumerate() {
        let local = model.placement[k].compose(&model.motion[k].transform(qk));
        let world = match model.parent[k] {
            Some(p) => data.placement[p].compose(&local),
            None => local,
        };
        // The axis is fixed in the joint frame, and so in the body frame.
        let axis = match model.motion[k] {
            JointMotion::Revolute(a) => Motion {
                linear: Vector3::zeros(),
                angular: a,
            },
            JointMotion::Prismatic(a) => Motion {
                linear: a,
                angular: Vector3::zeros(),
            },
        };
        data.placement[k] = world;
        data.axis[k] = world.motion(&axis);
    }
    data.placed_q.copy_from_slice(q);
    data.placed_model = Some(model.id);
}

/// Twists, axis rates and accelerations at `q'' = 0` (without gravity) at
/// `qdot`, after [`positions`].
pub(super) fn velocities(model: &Model, qdot: &[f64], data: &mut RigidBodyData) {
    for (k, &qdk) in qdot.iter().enumerate() {
        let (v_parent, a_parent) = parents(model, k, &data.velocity, &data.acceleration);
        let v = v_parent.add(&data.axis[k].scale(qdk));
        // A world-frame axis turns with its body: d/dt S_k = v_k × S_k.
        let rate = v.cross(&data.axis[k]);
        data.velocity[k] = v;
        data.axis_rate[k] = rate;
        data.acceleration[k] = a_parent.add(&rate.scale(qdk));
    }
}

/// Body `k`'s parent's entries of a forward recursion's twists and
/// accelerations, zero at the base (which is at rest).
pub(super) fn parents(
    model: &Model,
    k: usize,
    twist: &[Motion],
    accel: &[Motion],
) -> (Motion, Motion) {
    match model.parent[k] {
        Some(p) => (twist[p], accel[p]),
        None => (Motion::zero(), Motion::zero()),
    }
}
