//! Python bindings (feature `python`): the module `motionforce._core`.
//! Nothing but conversion lives here.

mod errors;

use crate::recorder::Record;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn column<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    rows: usize,
    width: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let arr = Array2::from_shape_vec((rows, width), data).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("internal: record shape: {e}"))
    })?;
    Ok(arr.into_pyarray(py).into_any())
}

/// The record as a dict of numpy arrays, moved without a copy.
fn record_to_dict<'py>(py: Python<'py>, rec: Record) -> PyResult<Bound<'py, PyDict>> {
    let k = rec.len();
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, rec.t))?;
    d.set_item("q", column(py, rec.q, k, rec.n)?)?;
    d.set_item("qdot", column(py, rec.qdot, k, rec.n)?)?;
    d.set_item("qddot", column(py, rec.qddot, k, rec.n)?)?;
    d.set_item("tau", column(py, rec.tau, k, rec.m)?)?;
    d.set_item("lam", column(py, rec.lam, k, rec.c)?)?;
    d.set_item("e_lam", column(py, rec.e_lam, k, rec.c)?)?;
    d.set_item("e_lam_int", column(py, rec.e_lam_int, k, rec.c)?)?;
    d.set_item("desired", column(py, rec.desired, k, rec.r)?)?;
    d.set_item("e", column(py, rec.e, k, rec.r)?)?;
    d.set_item("s", column(py, rec.s, k, rec.r)?)?;
    d.set_item("c_hat", column(py, rec.c_hat, k, 5)?)?;
    d.set_item("V", PyArray1::from_vec(py, rec.v))?;
    d.set_item("residual", PyArray1::from_vec(py, rec.residual))?;
    Ok(d)
}

#[pymodule]
mod _core {
    use super::*;
    use crate::config::Config;
    use crate::sim;

    /// Runs the simulation a JSON configuration describes and returns its
    /// signals as a dict of numpy arrays. The run itself releases the GIL.
    ///
    /// Raises ConfigError for a bad configuration, SingularMatrixError or
    /// DivergenceError for a run that fails; these carry the signals recorded
    /// up to the failure as `partial`.
    #[pyfunction]
    fn simulate<'py>(py: Python<'py>, config_json: &str) -> PyResult<Bound<'py, PyDict>> {
        let cfg = Config::from_json(config_json).map_err(|e| errors::to_pyerr(py, &e, None))?;
        let mut s = sim::build(&cfg).map_err(|e| errors::to_pyerr(py, &e, None))?;
        let (rec, err) = py.detach(move || s.run_to_end());
        let dict = record_to_dict(py, rec)?;
        match err {
            None => Ok(dict),
            Some(e) => Err(errors::to_pyerr(py, &e, Some(dict.into_any().unbind()))),
        }
    }

    /// Validates a JSON configuration without running it.
    #[pyfunction]
    fn validate(py: Python<'_>, config_json: &str) -> PyResult<()> {
        let cfg = Config::from_json(config_json).map_err(|e| errors::to_pyerr(py, &e, None))?;
        sim::build(&cfg)
            .map(|_| ())
            .map_err(|e| errors::to_pyerr(py, &e, None))
    }

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
