//! The one place where core errors become Python exceptions. The classes
//! live in `motionforce/errors.py`, all under `MotionForceError`.

use crate::error::{Error, Num, When};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;

static CONFIG: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static INPUT: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static SINGULAR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static DIVERGED: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static MEMORY: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static DRIFT: PyOnceLock<Py<PyType>> = PyOnceLock::new();

fn build(
    py: Python<'_>,
    cell: &PyOnceLock<Py<PyType>>,
    name: &str,
    err: &Error,
    partial: Option<Py<PyAny>>,
) -> PyResult<PyErr> {
    let ty = cell.import(py, "motionforce.errors", name)?;
    let exc = ty.call1((err.to_string(),))?;
    match err {
        Error::Config { field, message } => {
            exc.setattr("field", field)?;
            exc.setattr("reason", message)?;
        }
        Error::Input { what, message } => {
            exc.setattr("field", what)?;
            exc.setattr("reason", message)?;
        }
        Error::Callback { name, t } => {
            exc.setattr("field", name)?;
            exc.setattr("t", *t)?;
        }
        Error::Singular { matrix, t } => {
            exc.setattr("matrix", *matrix)?;
            exc.setattr("t", *t)?;
        }
        Error::Diverged { t, quantity } => {
            exc.setattr("t", *t)?;
            exc.setattr("quantity", quantity)?;
        }
        Error::Drift { t, drift, tol } => {
            exc.setattr("field", "q")?;
            exc.setattr("t", *t)?;
            exc.setattr("drift", *drift)?;
            exc.setattr("tol", *tol)?;
        }
        Error::Memory { bytes, .. } => {
            exc.setattr("bytes", *bytes)?;
        }
    }
    exc.setattr("partial", partial)?;
    Ok(PyErr::from_value(exc))
}

/// The Python exception for `err`, carrying `partial` (the signals recorded
/// before a run failed) where there is one.
pub fn to_pyerr(py: Python<'_>, err: &Error, partial: Option<Py<PyAny>>) -> PyErr {
    let made = match err {
        Error::Config { .. } => build(py, &CONFIG, "ConfigError", err, partial),
        Error::Input { .. } | Error::Callback { .. } => {
            build(py, &INPUT, "InputError", err, partial)
        }
        Error::Singular { .. } => build(py, &SINGULAR, "SingularMatrixError", err, partial),
        Error::Diverged { .. } => build(py, &DIVERGED, "DivergenceError", err, partial),
        Error::Memory { .. } => build(py, &MEMORY, "AllocationError", err, partial),
        Error::Drift { .. } => build(py, &DRIFT, "ConstraintDriftError", err, partial),
    };
    made.unwrap_or_else(|e| e)
}

/// A `FileError` for `path` (a file, or a robot's name), `reason` what is
/// wrong with it.
pub fn file_error(py: Python<'_>, path: &std::path::Path, reason: String) -> PyErr {
    let made = (|| {
        let cls = py.import("motionforce.errors")?.getattr("FileError")?;
        let exc = cls.call_method1("at", (path.display().to_string(), reason))?;
        Ok::<_, PyErr>(PyErr::from_value(exc))
    })();
    made.unwrap_or_else(|e| e)
}

static DRIFT_WARNING: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// Issues a controller's one `ConstraintDriftWarning` (until its reset): the
/// measured state at `t` is off the constraint by `drift`, more than `tol`.
/// Raises where a warnings filter turns it into an error.
pub fn warn_drift(py: Python<'_>, t: f64, drift: f64, tol: f64) -> PyResult<()> {
    let ty = DRIFT_WARNING.import(py, "motionforce.errors", "ConstraintDriftWarning")?;
    let message = format!(
        "the measured state is off the constraint by {} {}, more than controller.drift_tol = {}; \
         warned once per controller (until reset()): its drift_count and drift_worst follow \
         the later ones",
        Num(drift),
        When(t),
        Num(tol)
    );
    // The warning carries its numbers as attributes (ConstraintDriftWarning.of),
    // so that a host reads them rather than the text.
    let warning = ty.call_method1("of", (message, t, drift, tol))?;
    py.import("warnings")?.getattr("warn")?.call1((warning,))?;
    Ok(())
}
