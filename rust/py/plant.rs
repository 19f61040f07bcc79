//! Plants written in Python: the core's `Plant` over user callbacks that
//! return numpy arrays. Each evaluation takes the GIL back; an exception in a
//! callback is kept here and raised in place of the core's error.

use crate::config::{Config, PlantConfig};
use crate::dims::{Dims, Dynamic, Sizes};
use crate::error::{Error, Result};
use crate::linalg::solve;
use crate::plant::check_plant;
use crate::plant::completion::{derivative_along, Completion, WarmStart};
use crate::plant::{Base, ConstraintKind, Plant, ReducedState, Terms, INITIAL_STATE_TOL};
use crate::sim::{assemble, Assembled, Target};
use nalgebra::{DMatrix, DVector, Dyn};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLike2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// The user's callbacks, and what they raised.
pub struct Callbacks {
    d: Py<PyAny>,
    c: Py<PyAny>,
    g: Py<PyAny>,
    b: Py<PyAny>,
    j: Py<PyAny>,
    /// `L(q1)` or `H(q)`.
    w: Py<PyAny>,
    /// `L'(q1, q1')` or `H'(q, q')`, if given.
    w_dot: Option<Py<PyAny>>,
    /// Holonomic: `q2 = v(q1)`, if given.
    v: Option<Py<PyAny>>,
    /// Holonomic: `h(q)`, for the numerical completion.
    h: Option<Py<PyAny>>,
    /// Nonholonomic: the outputs `z(q)`.
    z: Option<Py<PyAny>>,
    fd_step: f64,
    /// The first exception a callback raised.
    pub raised: Mutex<Option<PyErr>>,
    /// Holonomic with `h`: Newton's warm start.
    completion: Completion,
}

impl Callbacks {
    /// Reads the callbacks off a `motionforce.PythonPlant`.
    pub fn from_object(
        obj: &Bound<'_, PyAny>,
        holonomic: bool,
        fd_step: f64,
        q0: &[f64],
        l: usize,
    ) -> PyResult<Self> {
        let get = |name: &str| -> PyResult<Option<Py<PyAny>>> {
            let v = obj.getattr(name)?;
            Ok(if v.is_none() { None } else { Some(v.unbind()) })
        };
        let config_error = |field: &str, message: &str| {
            super::errors::to_pyerr(obj.py(), &Error::config(field, message), None)
        };
        let need = |name: &str| -> PyResult<Py<PyAny>> {
            get(name)?.ok_or_else(|| {
                config_error(&format!("plant.{name}"), "the plant needs this callback")
            })
        };
        let (w, w_dot) = if holonomic {
            (need("L")?, get("Ldot")?)
        } else {
            (need("H")?, get("Hdot")?)
        };
        let (v, h) = if holonomic {
            (get("v")?, get("h")?)
        } else {
            (None, None)
        };
        if holonomic && v.is_none() && h.is_none() {
            return Err(config_error(
                "plant.v",
                "a holonomic plant needs v(q1) or h(q)",
            ));
        }
        if !(fd_step.is_finite() && fd_step > 0.0) {
            return Err(config_error(
                "plant.fd_step",
                &format!("{}: must be finite and > 0", crate::error::Num(fd_step)),
            ));
        }
        Ok(Callbacks {
            d: need("D")?,
            c: need("C")?,
            g: need("G")?,
            b: need("B")?,
            j: need("J")?,
            w,
            w_dot,
            v,
            h,
            z: if holonomic { None } else { Some(need("z")?) },
            fd_step,
            raised: Mutex::new(None),
            completion: Completion::new(q0[q0.len().saturating_sub(l)..].to_vec()),
        })
    }

    /// Calls `f(*args)` and reads an `rows x cols` array back; a 1-d array
    /// of `rows * cols` entries is accepted for a row or a column.
    fn call(
        &self,
        name: &str,
        f: &Py<PyAny>,
        args: &[&[f64]],
        (rows, cols): (usize, usize),
    ) -> Result<DMatrix<f64>> {
        Python::attach(|py| {
            let raised = |e: PyErr| {
                // a failure ends the evaluation at once: the latest is the one
                *self.raised.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                Error::Callback {
                    name: name.to_string(),
                    t: f64::NAN,
                }
            };
            let arrays: Vec<Bound<'_, PyArray1<f64>>> =
                args.iter().map(|a| PyArray1::from_slice(py, a)).collect();
            let tuple = pyo3::types::PyTuple::new(py, arrays).map_err(raised)?;
            let out = f.bind(py).call1(tuple).map_err(raised)?;
            let bad = |message: String| Error::Input {
                what: name.to_string(),
                message,
            };
            // Real numbers only: numpy would turn strings, complex numbers and
            // bools into floats without a word (dropping an imaginary part).
            let out = real_numbers(py, out).map_err(bad)?;
            let mut m = DMatrix::<f64>::zeros(rows, cols);
            if let Ok(arr) = out.extract::<PyArrayLike2<'_, f64, AllowTypeChange>>() {
                if arr.shape() != [rows, cols] {
                    return Err(bad(format!(
                        "returned shape {:?}, needs [{rows}, {cols}]",
                        arr.shape()
                    )));
                }
                for ((i, j), x) in arr.as_array().indexed_iter() {
                    m[(i, j)] = *x;
                }
            } else if let Ok(arr) = out.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
                if !(rows == 1 || cols == 1) || arr.len() != rows * cols {
                    return Err(bad(format!(
                        "returned shape [{}], needs [{rows}, {cols}]",
                        arr.len()
                    )));
                }
                for (k, x) in arr.as_array().iter().enumerate() {
                    m[k] = *x;
                }
            } else {
                return Err(bad(format!(
                    "returned {}, not an array of numbers",
                    out.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                )));
            }
            if let Some(k) = m.iter().position(|x| !x.is_finite()) {
                return Err(bad(format!(
                    "returned a non-finite entry ({}) at flat index {k}",
                    m[k]
                )));
            }
            Ok(m)
        })
    }

    /// [`Callbacks::call`] for a column of `rows` entries.
    fn call_vector(
        &self,
        name: &str,
        f: &Py<PyAny>,
        args: &[&[f64]],
        rows: usize,
    ) -> Result<DVector<f64>> {
        let m = self.call(name, f, args, (rows, 1))?;
        Ok(DVector::from_column_slice(m.as_slice()))
    }
}

/// `out` as an array of real numbers (integers or floats), or why it is not one.
fn real_numbers<'py>(
    py: Python<'py>,
    out: Bound<'py, PyAny>,
) -> std::result::Result<Bound<'py, PyAny>, String> {
    use numpy::{PyArrayDescrMethods, PyUntypedArray};
    let type_name = || {
        out.get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default()
    };
    let is_array = out.cast::<PyUntypedArray>().is_ok();
    let arr = match out.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let converted = py
                .import("numpy")
                .and_then(|np| np.call_method1("asarray", (&out,)))
                .map_err(|_| format!("returned {}, not an array of numbers", type_name()))?;
            match converted.cast_into::<PyUntypedArray>() {
                Ok(a) => a,
                Err(_) => return Err(format!("returned {}, not an array of numbers", type_name())),
            }
        }
    };
    let dtype = arr.dtype();
    if matches!(dtype.kind(), b'f' | b'i' | b'u') {
        Ok(arr.into_any())
    } else if is_array {
        Err(format!(
            "returned an array of dtype {dtype}, not of real numbers"
        ))
    } else {
        Err(format!(
            "returned {}, not an array of numbers (numpy reads it as dtype {dtype})",
            type_name()
        ))
    }
}

/// A plant written in Python, of any size: `n` coordinates, `m` inputs,
/// `r = n - l` reduced coordinates, `l` constraints, a position state of `r`
/// (holonomic) or `n` (nonholonomic) entries.
#[derive(Clone)]
pub struct PyPlant<const HOLO: bool> {
    cb: Arc<Callbacks>,
    dims: Dynamic,
}

impl<const HOLO: bool> PyPlant<HOLO> {
    fn sizes(&self) -> (usize, usize, usize, usize) {
        let d = self.dims.counts();
        (d.n, d.m, d.r, d.c)
    }

    fn w(&self, pos: &[f64]) -> Result<DMatrix<f64>> {
        let (n, _, r, _) = self.sizes();
        self.cb.call(
            if HOLO { "L(q1)" } else { "H(q)" },
            &self.cb.w,
            &[pos],
            (n, r),
        )
    }

    /// `W'` along the motion: the callback, or central differences of `W`
    /// along the direction of motion of the position state.
    fn w_dot(&self, pos: &[f64], rate: &[f64], qdot: &[f64]) -> Result<DMatrix<f64>> {
        let (n, _, r, _) = self.sizes();
        if let Some(f) = &self.cb.w_dot {
            let name = if HOLO { "Ldot(q1, q1')" } else { "Hdot(q, q')" };
            return self
                .cb
                .call(name, f, &[pos, if HOLO { rate } else { qdot }], (n, r));
        }
        derivative_along(pos, rate, self.cb.fd_step, (n, r), |p| self.w(p))
    }

    fn complete(&self, q1: &DVector<f64>, warm: &mut WarmStart) -> Result<DVector<f64>> {
        let (n, _, r, c) = self.sizes();
        if let Some(v) = &self.cb.v {
            let q2 = self.cb.call_vector("v(q1)", v, &[q1.as_slice()], c)?;
            let mut q = DVector::<f64>::zeros(n);
            q.rows_mut(0, r).copy_from(q1);
            q.rows_mut(r, c).copy_from(&q2);
            return Ok(q);
        }
        // Newton on h(q1, q2) = 0 from the last solution, with dh/dq2 from J.
        let h = self.cb.h.as_ref().expect("checked at construction: v or h");
        self.cb.completion.solve(warm, q1.as_slice(), |q| {
            let res = self.cb.call_vector("h(q)", h, &[q.as_slice()], c)?;
            let j = self.cb.call("J(q)", &self.cb.j, &[q.as_slice()], (c, n))?;
            Ok((res, j))
        })
    }
}

impl<const HOLO: bool> Plant<Dynamic> for PyPlant<HOLO> {
    const KIND: ConstraintKind = if HOLO {
        ConstraintKind::Holonomic
    } else {
        ConstraintKind::Nonholonomic
    };

    fn dims(&self) -> Dynamic {
        self.dims
    }

    type Precomputed = ();

    /// The numerical completion's warm start (unused where `v` is given).
    type Data = WarmStart;

    fn data(&self) -> WarmStart {
        self.cb.completion.warm_start()
    }

    /// The callbacks return new arrays, so the terms are assigned.
    fn evaluate_into(
        &self,
        _: Base<'_, ()>,
        pos: &DVector<f64>,
        nu: &DVector<f64>,
        warm: &mut WarmStart,
        out: &mut Terms<Dynamic>,
    ) -> Result<()> {
        let (n, m, r, c) = self.sizes();
        let (q, w, y) = if HOLO {
            let q1 = DVector::<f64>::from_fn(r, |i, _| pos[i]);
            (self.complete(&q1, warm)?, self.w(pos.as_slice())?, q1)
        } else {
            let q = DVector::<f64>::from_fn(n, |i, _| pos[i]);
            let z = self.cb.z.as_ref().expect("nonholonomic plants have z");
            let y = self.cb.call_vector("z(q)", z, &[q.as_slice()], r)?;
            (q.clone(), self.w(q.as_slice())?, y)
        };
        let qdot = &w * nu;
        let rate: Vec<f64> = if HOLO {
            nu.as_slice().to_vec()
        } else {
            qdot.as_slice().to_vec()
        };
        let w_dot = self.w_dot(pos.as_slice(), &rate, qdot.as_slice())?;
        let (qs, qds) = (q.as_slice(), qdot.as_slice());
        let cb = &self.cb;
        *out = Terms {
            d: cb.call("D(q)", &cb.d, &[qs], (n, n))?,
            c: cb.call("C(q, q')", &cb.c, &[qs, qds], (n, n))?,
            g: cb.call_vector("G(q)", &cb.g, &[qs], n)?,
            b: cb.call("B(q)", &cb.b, &[qs], (n, m))?,
            j: cb.call("J(q)", &cb.j, &[qs], (c, n))?,
            q,
            qdot,
            w,
            w_dot,
            y,
            nu: nu.clone(),
        };
        Ok(())
    }

    fn measure(&self, q: &DVector<f64>, qdot: &DVector<f64>) -> Result<ReducedState<Dynamic>> {
        let (_, _, r, _) = self.sizes();
        if HOLO {
            return Ok((q.rows(0, r).into_owned(), qdot.rows(0, r).into_owned()));
        }
        // z' from q' = H z' by least squares: (H^T H) z' = H^T q'
        let w = self.w(q.as_slice())?;
        let nu = solve(&(w.transpose() * &w), &(w.transpose() * qdot)).ok_or(Error::Singular {
            matrix: "H^T H",
            t: f64::NAN,
        })?;
        Ok((q.clone(), nu))
    }

    fn reduce(&self, q: &DVector<f64>, qdot: &DVector<f64>) -> Result<ReducedState<Dynamic>> {
        let (pos, nu) = self.measure(q, qdot).map_err(at_q0)?;
        let terms = self.evaluate(&pos, &nu).map_err(at_q0)?;
        let off = (&terms.q - q).amax();
        if !(off <= INITIAL_STATE_TOL * (1.0 + q.amax())) {
            return Err(Error::config(
                "plant.q0",
                format!("is off the constraint: q2 differs from its completion by {off:e}"),
            ));
        }
        let slip = (&terms.qdot - qdot).amax().max((&terms.j * qdot).amax());
        if !(slip <= INITIAL_STATE_TOL * (1.0 + qdot.amax())) {
            return Err(Error::config(
                "plant.qdot0",
                format!("is off the constraint: J q0' or q0' - W nu is {slip:e}"),
            ));
        }
        Ok((pos, nu))
    }

    fn residual(&self, terms: &Terms<Dynamic>, _: &mut WarmStart) -> Result<f64> {
        let (_, _, _, c) = self.sizes();
        let h = match (&self.cb.h, HOLO) {
            (Some(h), true) => self
                .cb
                .call_vector("h(q)", h, &[terms.q.as_slice()], c)?
                .amax(),
            _ => 0.0,
        };
        Ok(h + (&terms.j * &terms.qdot).norm())
    }
}

/// A failure at the initial state, as a configuration error of `plant.q0`;
/// a callback's own exception goes through as it is.
fn at_q0(e: Error) -> Error {
    match e {
        Error::Callback { .. } => e,
        other => Error::config("plant.q0", other.to_string()),
    }
}

fn build_with<const HOLO: bool>(
    cfg: &Config,
    plant: PyPlant<HOLO>,
    q0: &[f64],
    qdot0: &[f64],
    target: Target,
) -> Result<Assembled> {
    let n = plant.dims.n;
    let q = crate::validate::vector(n, q0, "plant.q0")?;
    let qd = crate::validate::vector(n, qdot0, "plant.qdot0")?;
    let (pos, nu) = plant.reduce(&q, &qd)?;
    check_plant(&plant, &pos, &nu)?;
    assemble(cfg, plant, q0, qdot0, target)
}

/// The most coordinates a Python plant may have: far beyond any robot arm,
/// small enough that its matrices stay a few megabytes.
pub const MAX_COORDINATES: usize = 1000;

/// Builds a simulation or a controller around the Python plant `obj`, the
/// configuration's plant table giving its sizes and initial state.
pub fn build(
    cfg: &Config,
    obj: &Bound<'_, PyAny>,
    target: Target,
) -> PyResult<(Assembled, Arc<Callbacks>)> {
    let PlantConfig::PythonPlant(crate::plant::PythonPlantTable {
        n,
        l,
        holonomic,
        q0,
        qdot0,
        fd_step,
    }) = &cfg.plant
    else {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "plant: a Python plant object goes with plant.kind = \"python\"",
        ));
    };
    let cb = Arc::new(Callbacks::from_object(obj, *holonomic, *fd_step, q0, *l)?);
    let (n, l) = (*n, *l);
    let built = if !(1..=MAX_COORDINATES).contains(&n) || !(1..n).contains(&l) {
        Err(Error::config(
            "plant.n",
            format!(
                "n = {n}, l = {l}: a Python plant has 2 <= n <= {MAX_COORDINATES} and 1 <= l < n"
            ),
        ))
    } else if *holonomic {
        let dims = Dims {
            n: Dyn(n),
            m: Dyn(n),
            r: Dyn(n - l),
            c: Dyn(l),
            p: Dyn(n - l),
        };
        build_with(
            cfg,
            PyPlant::<true> {
                cb: cb.clone(),
                dims,
            },
            q0,
            qdot0,
            target,
        )
    } else {
        let dims = Dims {
            n: Dyn(n),
            m: Dyn(n - l),
            r: Dyn(n - l),
            c: Dyn(l),
            p: Dyn(n),
        };
        build_with(
            cfg,
            PyPlant::<false> {
                cb: cb.clone(),
                dims,
            },
            q0,
            qdot0,
            target,
        )
    };
    match built {
        Ok(b) => Ok((b, cb)),
        Err(e) => Err(super::to_pyerr_with(obj.py(), &e, &cb, None)),
    }
}
