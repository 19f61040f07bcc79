//! The forward pass every algorithm starts from: each body's placement,
//! joint axis and inertia in the world frame at `q`, then its twist, the
//! rate of its axis and its acceleration at `q'' = 0` at `(q, q')`.

use super::model::{JointMotion, Model};
use super::spatial::Motion;
use super::workspace::Workspace;
use nalgebra::Vector3;

/// Placements, axes and world inertias at `q` (checked by the caller).
pub(super) fn positions(model: &Model, q: &[f64], ws: &mut Workspace) {
    placements(model, q, ws);
    if !ws.inertias_at_placements {
        for k in 0..model.nq() {
            ws.body_inertia[k] = ws.placement[k].inertia(&model.inertia[k]);
        }
        ws.inertias_at_placements = true;
    }
}

/// Placements and axes alone at `q`, what the kinematics of the tip needs
/// (checked by the caller); the world inertias are left as they were.
pub(super) fn placements(model: &Model, q: &[f64], ws: &mut Workspace) {
    let same = |a: &f64, b: &f64| a.to_bits() == b.to_bits();
    if ws.placed_model == Some(model.id) && ws.placed_q.iter().zip(q).all(|(a, b)| same(a, b)) {
        return;
    }
    ws.inertias_at_placements = false;
    // Marked stale while it is written: a panic midway leaves no cache.
    ws.placed_model = None;
    for (k, &qk) in q.iter().enumerate() {
        let local = model.placement[k].compose(&model.motion[k].transform(qk));
        let world = match model.parent[k] {
            Some(p) => ws.placement[p].compose(&local),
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
        ws.placement[k] = world;
        ws.axis[k] = world.motion(&axis);
    }
    ws.placed_q.copy_from_slice(q);
    ws.placed_model = Some(model.id);
}

/// Twists, axis rates and accelerations at `q'' = 0` (without gravity) at
/// `qdot`, after [`positions`].
pub(super) fn velocities(model: &Model, qdot: &[f64], ws: &mut Workspace) {
    for (k, &qdk) in qdot.iter().enumerate() {
        let (v_parent, a_parent) = match model.parent[k] {
            Some(p) => (ws.velocity[p], ws.acceleration[p]),
            None => (Motion::zero(), Motion::zero()),
        };
        let v = v_parent.add(&ws.axis[k].scale(qdk));
        // A world-frame axis turns with its body: d/dt S_k = v_k × S_k.
        let rate = v.cross(&ws.axis[k]);
        ws.velocity[k] = v;
        ws.axis_rate[k] = rate;
        ws.acceleration[k] = a_parent.add(&rate.scale(qdk));
    }
}
