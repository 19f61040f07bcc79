//! The one error type of the core. Every fallible function returns
//! [`Result`]; the bindings map each variant to one Python exception class.

use std::fmt;

/// Everything that can go wrong, at the boundary (configuration) or during a
/// run (a singular matrix, a diverging state).
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A configuration value is out of its domain. `field` is the dotted path
    /// of the key (`controller.K`), `message` says what is wrong with it.
    Config {
        /// Dotted path of the offending key, as in the TOML file.
        field: String,
        /// What is wrong, with the value.
        message: String,
    },
    /// An argument passed at run time (an array given to a simulator or a
    /// controller) has the wrong size or a non-finite value.
    Input {
        /// Which argument (`q`, `lam[0]`).
        what: String,
        /// What is wrong.
        message: String,
    },
    /// A plant callback written in Python raised; the exception itself is
    /// kept by the bindings and raised in place of this error.
    Callback {
        /// Which callback (`D(q)`).
        name: String,
        /// Simulation time (s); NaN where none applies.
        t: f64,
    },
    /// A matrix that must be invertible was singular (to working precision)
    /// at time `t` (s).
    Singular {
        /// Which matrix, in the paper's notation (`H^T B`, `[D W, -J^T]`).
        matrix: &'static str,
        /// Simulation time (s); NaN where no time applies.
        t: f64,
    },
    /// The state became non-finite or exceeded the configured bound at `t`.
    Diverged {
        /// Simulation time (s) of the first bad sample.
        t: f64,
        /// Which quantity, and its value.
        quantity: String,
    },
    /// A measured state lies off the constraint by more than the tolerance
    /// (a standalone controller with `on_drift = "raise"`).
    Drift {
        /// Time (s) of the measurement.
        t: f64,
        /// How far off (see [`crate::controller::drift`]).
        drift: f64,
        /// The tolerance, `controller.drift_tol`.
        tol: f64,
    },
    /// Memory could not be had: `bytes` were asked for `what` (a record,
    /// its growth), or the request exceeds a stated limit.
    Memory {
        /// What the memory was for.
        what: &'static str,
        /// Bytes asked for (`usize::MAX` where the size itself overflows).
        bytes: usize,
    },
}

impl Error {
    /// A configuration error for `field`.
    pub fn config(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Config {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The same error, stamped with simulation time `t` (s) where it has one.
    pub fn at(self, t: f64) -> Self {
        match self {
            Error::Singular { matrix, .. } => Error::Singular { matrix, t },
            Error::Diverged { quantity, .. } => Error::Diverged { t, quantity },
            Error::Drift { drift, tol, .. } => Error::Drift { t, drift, tol },
            Error::Callback { name, t: old } if old.is_nan() => Error::Callback { name, t },
            Error::Input { what, message } if !t.is_nan() => Error::Input {
                what,
                message: format!("{message} ({})", When(t)),
            },
            other => other,
        }
    }
}

/// A divergence at `t` (s) naming the first entry of the named slices that
/// is not finite (`name[i] = x`); `Ok` where every entry is finite.
#[inline]
pub fn finite_or_diverged(t: f64, parts: &[(&str, &[f64])]) -> Result<()> {
    for (name, v) in parts {
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(Error::Diverged {
                t,
                quantity: format!("{name}[{i}] = {}", Num(*x)),
            });
        }
    }
    Ok(())
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Config { field, message } => write!(f, "{field}: {message}"),
            Error::Input { what, message } => write!(f, "{what}: {message}"),
            Error::Callback { name, t } => write!(f, "the plant's {name} raised {}", When(*t)),
            Error::Singular { matrix, t } => write!(f, "{matrix} is singular {}", When(*t)),
            Error::Diverged { t, quantity } => {
                write!(f, "run diverged {}: {quantity}", When(*t))
            }
            Error::Drift { t, drift, tol } => write!(
                f,
                "the measured state is off the constraint by {} {}, more than controller.drift_tol = {}; the controller's states are left as they were",
                Num(*drift),
                When(*t),
                Num(*tol)
            ),
            Error::Memory { what, bytes } if *bytes == usize::MAX => {
                write!(
                    f,
                    "cannot allocate {what}: its size overflows the address space"
                )
            }
            Error::Memory { what, bytes } => write!(
                f,
                "cannot allocate {bytes} bytes ({:.3} GiB) for {what}",
                *bytes as f64 / (1u64 << 30) as f64
            ),
        }
    }
}

/// "at t = 0.5 s", or "at the initial state" for an error raised while
/// setting a run up, which has no time yet (NaN).
pub(crate) struct When(pub f64);

impl fmt::Display for When {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_nan() {
            write!(f, "at the initial state")
        } else {
            write!(f, "at t = {} s", Num(self.0))
        }
    }
}

/// A number for a message: Rust's shortest round-trip digits, in exponent
/// form outside [1e-4, 1e16), where the plain form would print hundreds of
/// digits (`1e300`, not a 1 and 300 zeros).
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-4..1e16).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl std::error::Error for Error {}

/// The core's result type.
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_short() {
        for (x, shown) in [
            (0.0, "0"),
            (-1.0, "-1"),
            (0.001, "0.001"),
            (1e300, "1e300"),
            (-2.5e-300, "-2.5e-300"),
            (1e-7, "1e-7"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(Num(x).to_string(), shown);
        }
    }

    #[test]
    fn an_error_with_no_time_says_so() {
        let e = Error::Singular {
            matrix: "H^T B",
            t: f64::NAN,
        };
        assert_eq!(e.to_string(), "H^T B is singular at the initial state");
        assert_eq!(e.at(0.5).to_string(), "H^T B is singular at t = 0.5 s");
        let e = Error::Memory {
            what: "the record",
            bytes: 3 << 30,
        };
        assert_eq!(
            e.to_string(),
            "cannot allocate 3221225472 bytes (3.000 GiB) for the record"
        );
    }
}
