//! What a controller driving hardware checks besides its law: the measured
//! state against the constraint, and the torque against its limits.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};
use serde::{Deserialize, Serialize};

/// What a measured state off the constraint by more than the tolerance does.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum OnDrift {
    /// The torque is computed; the call reports the drift (Python: a
    /// `ConstraintDriftWarning`; C: the status bit `MF_DRIFT`).
    #[default]
    Warn,
    /// The call fails with [`crate::Error::Drift`] and changes nothing.
    Raise,
    /// Nothing is reported.
    Ignore,
}

/// The checks of a standalone controller: its torque limits and its
/// tolerance for a measured state off the constraint.
#[derive(Clone, Debug, PartialEq)]
pub struct Guard<M: Dim>
where
    DefaultAllocator: Allocator<M>,
{
    /// Limits `|tau_i| <= tau_max_i` (N m or N, per input, each > 0);
    /// `None`: no limits. While a torque is saturated the controller's states
    /// do not advance (conditional integration: the force integral and the
    /// estimates `c_hat` hold, so that neither winds up against the limit).
    pub tau_max: Option<OVector<f64, M>>,
    /// The largest [`drift`] accepted; default 1e-6.
    pub drift_tol: f64,
    /// What a larger drift does; default [`OnDrift::Warn`].
    pub on_drift: OnDrift,
}

/// The default [`Guard::drift_tol`].
pub const DRIFT_TOL: f64 = 1e-6;

impl<M: Dim> Guard<M>
where
    DefaultAllocator: Allocator<M>,
{
    /// No limits, the default tolerance, warn.
    pub fn none() -> Self {
        Guard {
            tau_max: None,
            drift_tol: DRIFT_TOL,
            on_drift: OnDrift::Warn,
        }
    }

    /// Clamps `tau` to the limits in place; whether any entry was clamped.
    #[inline]
    pub fn saturate(&self, tau: &mut OVector<f64, M>) -> bool {
        let Some(max) = &self.tau_max else {
            return false;
        };
        let mut clamped = false;
        for (x, &m) in tau.iter_mut().zip(max.iter()) {
            if x.abs() > m {
                *x = m.copysign(*x);
                clamped = true;
            }
        }
        clamped
    }
}

/// How far a measured `(q, q')` lies from the plant's own state on the
/// constraint `(q_c, q_c')` (what the plant evaluates at the reduced state it
/// reads off the measurement: `q_c = (q1, v(q1))`, `q_c' = L q1'` for a
/// holonomic plant, `q_c = q`, `q_c' = H z'` for a nonholonomic one):
/// `max(|q - q_c| / (1 + |q|), |q' - q_c'| / (1 + |q'|))`, Euclidean norms,
/// relative for large states and absolute near zero. Zero for a state on the
/// constraint (a simulator's own measurements give exactly zero).
#[inline]
pub fn drift<N: Dim>(
    q: &OVector<f64, N>,
    qdot: &OVector<f64, N>,
    q_c: &OVector<f64, N>,
    qdot_c: &OVector<f64, N>,
) -> f64
where
    DefaultAllocator: Allocator<N>,
{
    let part = |x: &OVector<f64, N>, xc: &OVector<f64, N>| {
        let (mut d, mut s) = (0.0, 0.0);
        for (a, b) in x.iter().zip(xc.iter()) {
            d += (a - b) * (a - b);
            s += a * a;
        }
        d.sqrt() / (1.0 + s.sqrt())
    };
    part(q, q_c).max(part(qdot, qdot_c))
}

/// What one torque computation reports besides the torque.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Status {
    /// The measured state's [`drift`] off the constraint.
    pub drift: f64,
    /// The drift exceeded the tolerance and [`OnDrift::Warn`] is set.
    pub drifted: bool,
    /// The torque was clamped to its limits (the states then hold).
    pub saturated: bool,
}

/// The measured states a controller found off the constraint by more than
/// its tolerance (with [`OnDrift::Warn`]) since it was built or reset: how
/// many, and the first, the worst and the last, each as `(t, drift)` (s, the
/// unit of `h`). A host warns once per controller, at the first, and reads
/// the rest here.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriftRecord {
    /// Calls that computed a torque from such a state.
    pub count: u64,
    /// `(t, drift)` of the first.
    pub first: (f64, f64),
    /// `(t, drift)` of the largest drift (a NaN drift, from a state that
    /// overflows, counts as the largest).
    pub worst: (f64, f64),
    /// `(t, drift)` of the last.
    pub last: (f64, f64),
}

impl DriftRecord {
    /// Counts the call at `t` (s) whose computation reported `status`, if it
    /// drifted; true when it is the first since the start or reset.
    pub fn note(&mut self, t: f64, status: &Status) -> bool {
        if !status.drifted {
            return false;
        }
        let event = (t, status.drift);
        self.count += 1;
        if self.count == 1 {
            self.first = event;
        }
        // `!(<=)` takes a NaN drift as the largest; once there, it stays.
        if self.count == 1 || (!self.worst.1.is_nan() && !(status.drift <= self.worst.1)) {
            self.worst = event;
        }
        self.last = event;
        self.count == 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn the_drift_record_keeps_the_first_the_worst_and_the_last() {
        let mut r = DriftRecord::default();
        let at = |drift, drifted| Status {
            drift,
            drifted,
            saturated: false,
        };
        assert!(!r.note(0.0, &at(1e-9, false)));
        assert!(r.note(0.1, &at(0.2, true)));
        assert!(!r.note(0.2, &at(0.5, true)));
        assert!(!r.note(0.3, &at(0.3, true)));
        assert_eq!(r.count, 3);
        assert_eq!(
            (r.first, r.worst, r.last),
            ((0.1, 0.2), (0.2, 0.5), (0.3, 0.3))
        );
    }

    #[test]
    fn saturation_clamps_each_input_to_its_own_limit() {
        let mut g = Guard::<nalgebra::U2>::none();
        let mut tau = Vector2::new(5.0, -5.0);
        assert!(!g.saturate(&mut tau));
        g.tau_max = Some(Vector2::new(2.0, 10.0));
        assert!(g.saturate(&mut tau));
        assert_eq!(tau, Vector2::new(2.0, -5.0));
        let mut tau = Vector2::new(-3.0, -11.0);
        assert!(g.saturate(&mut tau));
        assert_eq!(tau, Vector2::new(-2.0, -10.0));
        let mut tau = Vector2::new(2.0, -10.0);
        assert!(!g.saturate(&mut tau), "at the limit is not saturated");
    }

    #[test]
    fn drift_is_relative_for_large_states_and_absolute_near_zero() {
        let z = Vector2::zeros();
        assert_eq!(drift(&z, &z, &z, &z), 0.0);
        let q = Vector2::new(1e6, 0.0);
        let qc = Vector2::new(1e6 + 1.0, 0.0);
        assert!((drift(&q, &z, &qc, &z) - 1.0 / (1.0 + 1e6)).abs() < 1e-18);
        let v = Vector2::new(0.0, 1e-3);
        assert!((drift(&z, &v, &z, &z) - 1e-3 / (1.0 + 1e-3)).abs() < 1e-18);
    }
}
