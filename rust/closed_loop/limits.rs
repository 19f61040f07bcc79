//! The watch on a plant's joint limits: at every step's start (and at a
//! run's last instant) each limited coordinate of `q` is compared with its
//! interval, and the first crossing of each joint is kept with the farthest
//! value it reached.

use crate::plant::JointLimit;
use crate::recorder::LimitCrossing;

/// A coordinate less than this past its limit, times `1 + |limit|` (rad or
/// m), is at the limit: rounding of a start written at a limit, not a crossing.
pub const LIMIT_TOL: f64 = 1e-9;

/// Notes in `crossings` each joint of `limits` that `q` (at time `t`, s)
/// holds beyond its interval; returns whether `crossings` changed. A NaN is
/// no crossing (the run's divergence check names it).
#[inline(always)]
pub fn watch(crossings: &mut Vec<LimitCrossing>, limits: &[JointLimit], t: f64, q: &[f64]) -> bool {
    let mut changed = false;
    for l in limits {
        let v = q[l.index];
        let tol = LIMIT_TOL * (1.0 + l.lower.abs().max(l.upper.abs()));
        if v < l.lower - tol || v > l.upper + tol {
            changed |= beyond(crossings, l, t, v);
        }
    }
    changed
}

/// The crossing of `l` by `v` at `t`: a new entry for a joint's first one,
/// else its farthest value moved if `v` lies farther out.
#[cold]
#[inline(never)]
fn beyond(crossings: &mut Vec<LimitCrossing>, l: &JointLimit, t: f64, v: f64) -> bool {
    match crossings.iter_mut().find(|c| c.index == l.index) {
        None => {
            crossings.push(LimitCrossing {
                joint: l.name.clone(),
                index: l.index,
                lower: l.lower,
                upper: l.upper,
                t,
                value: v,
                worst: v,
                t_worst: t,
            });
            true
        }
        Some(c) if c.excess(v) > c.excess(c.worst) => {
            c.worst = v;
            c.t_worst = t;
            true
        }
        Some(_) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_joint_is_kept_once_with_its_farthest_value() {
        let limits = [
            JointLimit {
                index: 0,
                name: "a".into(),
                lower: 0.0,
                upper: 0.33,
            },
            JointLimit {
                index: 2,
                name: "b".into(),
                lower: -1.0,
                upper: 1.0,
            },
        ];
        let mut c = Vec::new();
        assert!(!watch(&mut c, &limits, 0.0, &[0.0, 9.0, 1.0]));
        assert!(!watch(&mut c, &limits, 0.1, &[-1e-12, 9.0, f64::NAN]));
        assert!(watch(&mut c, &limits, 0.2, &[-0.1, 9.0, 0.0]));
        assert!(watch(&mut c, &limits, 0.3, &[-0.48, 9.0, 1.5]));
        assert!(!watch(&mut c, &limits, 0.4, &[-0.2, 9.0, 1.2]));
        assert_eq!(c.len(), 2);
        assert_eq!((&*c[0].joint, c[0].t, c[0].value), ("a", 0.2, -0.1));
        assert_eq!((c[0].worst, c[0].t_worst), (-0.48, 0.3));
        assert_eq!((&*c[1].joint, c[1].t, c[1].worst), ("b", 0.3, 1.5));
    }
}
