//! `RigidBodyModel`: the rigid-body terms of a URDF robot, for inspection and
//! tests. Conversion only; the algorithms are in `crate::rigid_body`.

use super::errors::file_error;
use super::{err, read_any};
use crate::error::Error;
use crate::rigid_body::{Model, Options, RigidBodyData};
use nalgebra::{DMatrix, DVector, Dim, Matrix, Matrix3xX, RawStorage, Vector3};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A joint's `((lower, upper), velocity)` limits, as Python reads them.
type JointLimitPair = (Option<(f64, f64)>, Option<f64>);

/// The model of a fixed-base URDF robot: `D(q)`, `C(q, q')`, `G(q)` and the
/// kinematics of a point fixed in the frame `tip`.
#[pyclass(module = "motionforce._core")]
pub struct RigidBodyModel {
    model: Model,
    data: RigidBodyData,
    /// Scratch for `q` and `qdot`, read from Python.
    q: Vec<f64>,
    qdot: Vec<f64>,
}

/// A Python argument, read as an array.
type Arg<'py> = Bound<'py, PyAny>;
type PyVector<'py> = Bound<'py, PyArray1<f64>>;
type PyMatrix<'py> = Bound<'py, PyArray2<f64>>;

/// A term of the model as a new numpy array.
trait Numpy {
    type Array;
    fn numpy<'py>(&self, py: Python<'py>) -> Bound<'py, Self::Array>;
}

/// The rows and columns of `m` as a new numpy array.
fn matrix<'py, R: Dim, C: Dim, St: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, St>,
) -> PyMatrix<'py> {
    PyArray2::from_owned_array(
        py,
        Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]),
    )
}

impl Numpy for DMatrix<f64> {
    type Array = PyArray2<f64>;
    fn numpy<'py>(&self, py: Python<'py>) -> PyMatrix<'py> {
        matrix(py, self)
    }
}

impl Numpy for Matrix3xX<f64> {
    type Array = PyArray2<f64>;
    fn numpy<'py>(&self, py: Python<'py>) -> PyMatrix<'py> {
        matrix(py, self)
    }
}

impl Numpy for DVector<f64> {
    type Array = PyArray1<f64>;
    fn numpy<'py>(&self, py: Python<'py>) -> PyVector<'py> {
        PyArray1::from_slice(py, self.as_slice())
    }
}

impl Numpy for Vector3<f64> {
    type Array = PyArray1<f64>;
    fn numpy<'py>(&self, py: Python<'py>) -> PyVector<'py> {
        PyArray1::from_slice(py, self.as_slice())
    }
}

/// A constructor's 3-vector argument; a [`Error::Config`] for `field` if it
/// is not three finite numbers.
fn three(py: Python<'_>, field: &str, obj: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    let mut out = [0.0; 3];
    read_any(field, obj, &mut out).map_err(|e| {
        let e = match e {
            Error::Input { what, message } => Error::config(what, message),
            other => other,
        };
        err(py, &e)
    })?;
    Ok(out)
}

impl RigidBodyModel {
    /// The Python handle of `model`, with its data and scratch.
    pub(super) fn from_model(model: Model) -> Self {
        let n = model.nq();
        RigidBodyModel {
            data: model.data(),
            model,
            q: vec![0.0; n],
            qdot: vec![0.0; n],
        }
    }

    /// Reads `q` (and `qdot` where given) and evaluates `f` on the model at
    /// them, its result converted by `f` while it borrows the data.
    fn eval<T>(
        &mut self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        qdot: Option<&Bound<'_, PyAny>>,
        f: impl FnOnce(&Model, &[f64], &[f64], &mut RigidBodyData) -> Result<T, Error>,
    ) -> PyResult<T> {
        read_any("q", q, &mut self.q).map_err(|e| err(py, &e))?;
        if let Some(qdot) = qdot {
            read_any("qdot", qdot, &mut self.qdot).map_err(|e| err(py, &e))?;
        }
        f(&self.model, &self.q, &self.qdot, &mut self.data).map_err(|e| err(py, &e))
    }

    /// The term `f` computes at `q`, as a numpy array.
    fn term_at<'py, T: Numpy>(
        &mut self,
        py: Python<'py>,
        q: &Arg<'py>,
        f: impl for<'w> FnOnce(&Model, &[f64], &'w mut RigidBodyData) -> Result<&'w T, Error>,
    ) -> PyResult<Bound<'py, T::Array>> {
        self.eval(py, q, None, |m, q, _, d| f(m, q, d).map(|x| x.numpy(py)))
    }

    /// The term `f` computes at `(q, qdot)`, as a numpy array.
    fn term_with<'py, T: Numpy>(
        &mut self,
        py: Python<'py>,
        (q, qdot): (&Arg<'py>, &Arg<'py>),
        f: impl for<'w> FnOnce(&Model, &[f64], &[f64], &'w mut RigidBodyData) -> Result<&'w T, Error>,
    ) -> PyResult<Bound<'py, T::Array>> {
        self.eval(py, q, Some(qdot), |m, q, v, d| {
            f(m, q, v, d).map(|x| x.numpy(py))
        })
    }
}

#[pymethods]
impl RigidBodyModel {
    /// Reads the URDF at `urdf_path`. `tip` names the link (or joint) that
    /// carries the point `point` (m, in its frame; default its origin);
    /// `gravity` (m/s², default `(0, 0, -9.81)`) is in the base frame;
    /// `locked` maps joints held fixed to their values (rad or m); `payload`
    /// is a point mass (kg, default 0) at the tip point.
    #[new]
    #[pyo3(signature = (urdf_path, tip, point = None, gravity = None, locked = None, payload = 0.0))]
    fn new(
        py: Python<'_>,
        urdf_path: PathBuf,
        tip: String,
        point: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        locked: Option<&Bound<'_, PyDict>>,
        payload: f64,
    ) -> PyResult<Self> {
        let text = crate::rigid_body::urdf_reader::read_text(&urdf_path)
            .map_err(|why| file_error(py, &urdf_path, why))?;
        let mut options = Options::new(tip);
        options.payload = payload;
        if let Some(p) = point {
            options.point = three(py, "point", p)?;
        }
        if let Some(g) = gravity {
            options.gravity = three(py, "gravity", g)?;
        }
        if let Some(d) = locked {
            for (k, v) in d.iter() {
                let name: String = k.extract()?;
                let value = v.extract::<f64>().map_err(|_| {
                    let e = Error::config(format!("locked.{name}"), "must be a number");
                    err(py, &e)
                })?;
                options.locked.push((name, value));
            }
        }
        let model = Model::from_urdf_str(&text, &options).map_err(|e| {
            let e = match e {
                Error::Config { field, message } if field == "urdf" => {
                    Error::config("urdf_path", format!("{}: {message}", urdf_path.display()))
                }
                other => other,
            };
            err(py, &e)
        })?;
        Ok(Self::from_model(model))
    }

    /// The moving joints' names, in the order of `q`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// Per moving joint (the order of `q`), the file's `<limit>`:
    /// `((lower, upper), velocity)`, the position range in rad or m (`None`
    /// for a continuous joint or where the file gives no `lower < upper`) and
    /// the largest speed in rad/s or m/s (`None` where it gives none).
    #[getter]
    fn limits(&self) -> Vec<JointLimitPair> {
        self.model
            .joint_limits()
            .iter()
            .map(|l| (l.position, l.velocity))
            .collect()
    }

    /// The number of moving joints.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    /// `D(q)`, n x n.
    fn inertia<'py>(&mut self, py: Python<'py>, q: &Arg<'py>) -> PyResult<PyMatrix<'py>> {
        self.term_at(py, q, Model::inertia)
    }

    /// `C(q, q') q' + G(q)`, n entries.
    fn bias<'py>(
        &mut self,
        py: Python<'py>,
        q: &Arg<'py>,
        qdot: &Arg<'py>,
    ) -> PyResult<PyVector<'py>> {
        self.term_with(py, (q, qdot), Model::bias)
    }

    /// `G(q)`, n entries.
    fn gravity_torque<'py>(&mut self, py: Python<'py>, q: &Arg<'py>) -> PyResult<PyVector<'py>> {
        self.term_at(py, q, Model::gravity_torque)
    }

    /// `C(q, q')`, n x n, with `D' - 2C` skew-symmetric.
    fn coriolis<'py>(
        &mut self,
        py: Python<'py>,
        q: &Arg<'py>,
        qdot: &Arg<'py>,
    ) -> PyResult<PyMatrix<'py>> {
        self.term_with(py, (q, qdot), Model::coriolis)
    }

    /// The tip point's world position (m), 3 entries.
    fn tip_position<'py>(&mut self, py: Python<'py>, q: &Arg<'py>) -> PyResult<PyVector<'py>> {
        self.term_at(py, q, Model::tip_position)
    }

    /// The tip point's world-frame linear Jacobian, 3 x n.
    fn tip_jacobian<'py>(&mut self, py: Python<'py>, q: &Arg<'py>) -> PyResult<PyMatrix<'py>> {
        self.term_at(py, q, Model::tip_jacobian)
    }

    /// `J'(q, q') q'` (m/s²): the tip point's acceleration at `q'' = 0`.
    fn tip_jdot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: &Arg<'py>,
        qdot: &Arg<'py>,
    ) -> PyResult<PyVector<'py>> {
        self.term_with(py, (q, qdot), Model::tip_jdot_qdot)
    }
}
