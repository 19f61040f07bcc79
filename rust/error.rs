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
            Error::Callback { name, t: old } if old.is_nan() => Error::Callback { name, t },
            Error::Input { what, message } => Error::Input {
                what,
                message: format!("{message} (at t = {t} s)"),
            },
            other => other,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Config { field, message } => write!(f, "{field}: {message}"),
            Error::Input { what, message } => write!(f, "{what}: {message}"),
            Error::Callback { name, t } => write!(f, "the plant's {name} raised at t = {t} s"),
            Error::Singular { matrix, t } => {
                write!(f, "{matrix} is singular at t = {t} s")
            }
            Error::Diverged { t, quantity } => {
                write!(f, "run diverged at t = {t} s: {quantity}")
            }
        }
    }
}

impl std::error::Error for Error {}

/// The core's result type.
pub type Result<T> = std::result::Result<T, Error>;
