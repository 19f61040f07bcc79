//! Time-varying gains `delta(t)` and `sigma(t)` of (7), (14)-(16), (20)-(21).

use crate::error::{Error, Num, Result};

/// The shape of a schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// `scale / (1 + t)^exponent`; the paper's choice is `exponent = 2`, and
    /// `exponent > 1` keeps the integral finite as the theorems require.
    InversePower {
        /// Exponent `l1` (dimensionless).
        exponent: f64,
    },
    /// `scale * exp(-rate t)`, `rate` in 1/s.
    Exponential {
        /// Decay rate `l2` (1/s).
        rate: f64,
    },
    /// `scale` for all t: no asymptotic convergence, no chattering (Remark 1).
    Constant,
}

/// A positive schedule `max(scale * shape(t), floor)`.
///
/// A positive `floor` trades asymptotic convergence for ultimate boundedness
/// and removes chattering (Remark 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    /// The shape.
    pub shape: Shape,
    /// Value at `t = 0` (before the floor); default 1.
    pub scale: f64,
    /// Lower bound; default 0 (no floor).
    pub floor: f64,
}

impl Schedule {
    /// The paper's `1 / (1 + t)^2`.
    pub fn paper() -> Self {
        Schedule {
            shape: Shape::InversePower { exponent: 2.0 },
            scale: 1.0,
            floor: 0.0,
        }
    }

    /// Checks that the schedule is positive for every `t >= 0`; `field` names
    /// it in the error. A schedule whose integral diverges (exponent <= 1,
    /// rate 0, a floor, a constant) is allowed: it is Remark 1's trade of
    /// asymptotic convergence for ultimate boundedness, not an error.
    pub fn validate(&self, field: &str) -> Result<()> {
        for (key, value) in [("scale", self.scale), ("floor", self.floor)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::config(
                    format!("{field}.{key}"),
                    format!("{}: must be finite and >= 0", Num(value)),
                ));
            }
        }
        match self.shape {
            Shape::InversePower { exponent } if !(exponent.is_finite() && exponent >= 0.0) => {
                return Err(Error::config(
                    format!("{field}.exponent"),
                    format!("{}: must be finite and >= 0", Num(exponent)),
                ));
            }
            Shape::Exponential { rate } if !(rate.is_finite() && rate >= 0.0) => {
                return Err(Error::config(
                    format!("{field}.rate"),
                    format!("{}: must be finite and >= 0", Num(rate)),
                ));
            }
            _ => {}
        }
        if self.scale == 0.0 && self.floor == 0.0 {
            return Err(Error::config(
                format!("{field}.scale"),
                "0 with no floor: the schedule must stay positive",
            ));
        }
        Ok(())
    }

    /// Whether the schedule tends to 0 as `t` grows (no floor, a decaying
    /// shape): a gain that divides by it then grows without bound.
    pub fn tends_to_zero(&self) -> bool {
        self.floor == 0.0
            && match self.shape {
                Shape::InversePower { exponent } => exponent > 0.0,
                Shape::Exponential { rate } => rate > 0.0,
                Shape::Constant => false,
            }
    }

    /// The value at time `t` (s).
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        let v = match self.shape {
            Shape::InversePower { exponent } => {
                if exponent == 2.0 {
                    let a = 1.0 + t;
                    self.scale / (a * a)
                } else {
                    self.scale * (1.0 + t).powf(-exponent)
                }
            }
            Shape::Exponential { rate } => self.scale * (-rate * t).exp(),
            Shape::Constant => self.scale,
        };
        v.max(self.floor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_schedule_and_floor() {
        let s = Schedule::paper();
        assert_eq!(s.at(0.0), 1.0);
        assert_eq!(s.at(1.0), 0.25);
        let f = Schedule { floor: 0.1, ..s };
        assert_eq!(f.at(9.0), 0.1);
        let e = Schedule {
            shape: Shape::Exponential { rate: 2.0 },
            scale: 3.0,
            floor: 0.0,
        };
        assert!((e.at(0.5) - 3.0 * (-1.0f64).exp()).abs() < 1e-15);
    }

    #[test]
    fn zero_schedule_is_rejected() {
        let s = Schedule {
            shape: Shape::Constant,
            scale: 0.0,
            floor: 0.0,
        };
        assert!(s.validate("controller.delta").is_err());
        assert!(Schedule::paper().validate("controller.delta").is_ok());
    }
}
