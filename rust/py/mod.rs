//! Python bindings (feature `python`): the module `motionforce._core`.
//! Nothing but conversion lives here.

mod content;
mod errors;
mod plant;
mod rigid_body;
mod toml_text;

use crate::error::{Error, Num, When};
use crate::recorder::Record;
use numpy::ndarray::{ArrayView1, ArrayView2, ShapeError};
use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayLike1, PyArrayMethods,
    PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyOverflowError;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

/// A finished record, kept alive by the numpy arrays that view its columns.
#[pyclass(frozen, module = "motionforce._core")]
struct RecordMemory(Record);

/// A view of `data`, `rows` rows of `width` (one dimension for `None`), that
/// keeps `owner`, which holds `data`, alive.
fn view<'py>(
    owner: &Bound<'py, RecordMemory>,
    data: &[f64],
    rows: usize,
    width: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let internal = |e: ShapeError| PyRuntimeError::new_err(format!("internal: record shape: {e}"));
    // SAFETY: `data` lies in the record `owner` holds, which is frozen (it is
    // never changed, so never moved) and outlives the array, its base.
    Ok(unsafe {
        match width {
            None => {
                let a = ArrayView1::from_shape(rows, data).map_err(internal)?;
                PyArray1::borrow_from_array(&a, owner.clone().into_any()).into_any()
            }
            Some(w) => {
                let a = ArrayView2::from_shape((rows, w), data).map_err(internal)?;
                PyArray2::borrow_from_array(&a, owner.clone().into_any()).into_any()
            }
        }
    })
}

/// The record as a dict of numpy arrays, moved without a copy: `t` and the
/// signals the run recorded, each a view of the record's memory (which the
/// arrays keep alive between them); and, when the step was too coarse for the
/// loop's feedback somewhere, `stiffness_crossing` ([`crossing_fields`]) of
/// the first such instant and the states after it; when joints left their limits, `limit_crossings`:
/// `(joint, t, value, lower, upper, worst, t_worst)` for each.
fn record_to_dict<'py>(py: Python<'py>, rec: Record) -> PyResult<Bound<'py, PyDict>> {
    let owner = Bound::new(py, RecordMemory(rec))?;
    let rec = &owner.get().0;
    let rows = rec.len();
    let d = PyDict::new(py);
    d.set_item("t", view(&owner, rec.t(), rows, None)?)?;
    for (name, data, width) in rec.columns() {
        d.set_item(name, view(&owner, data, rows, width)?)?;
    }
    if let Some(c) = rec.stiffness {
        d.set_item("stiffness_crossing", crossing_fields(&c))?;
    }
    if !rec.limits.is_empty() {
        let crossings: Vec<_> = rec
            .limits
            .iter()
            .map(|c| {
                (
                    c.joint.to_string(),
                    c.t,
                    c.value,
                    c.lower,
                    c.upper,
                    c.worst,
                    c.t_worst,
                )
            })
            .collect();
        d.set_item("limit_crossings", crossings)?;
    }
    Ok(d)
}

/// A stiffness crossing as Python receives it: `(t, ratio, limit, method,
/// step, stable_step, feedback_ratio, delta_floor, unbounded, worst_ratio,
/// worst_t)`.
type CrossingFields = (
    f64,
    f64,
    f64,
    &'static str,
    f64,
    f64,
    f64,
    f64,
    bool,
    f64,
    f64,
);

fn crossing_fields(c: &crate::recorder::StiffnessCrossing) -> CrossingFields {
    (
        c.t,
        c.ratio,
        c.limit,
        c.method,
        c.step,
        c.stable_step,
        c.feedback_ratio,
        c.delta_floor,
        c.unbounded,
        c.worst_ratio,
        c.worst_t,
    )
}

fn err(py: Python<'_>, e: &Error) -> PyErr {
    errors::to_pyerr(py, e, None)
}

/// The Python exception for `e`: for a failed plant callback, the exception
/// the callback raised, with the simulation time attached (`t`, and a note)
/// and `partial`; otherwise the mapped core error.
fn to_pyerr_with(
    py: Python<'_>,
    e: &Error,
    callbacks: &plant::Callbacks,
    partial: Option<Py<PyAny>>,
) -> PyErr {
    if let Error::Callback { name, t } = e {
        let raised = callbacks
            .raised
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take();
        if let Some(original) = raised {
            let value = original.value(py);
            let _ = value.setattr("t", *t);
            let _ = value.setattr("partial", partial.as_ref().map(|p| p.clone_ref(py)));
            let _ = value.call_method1(
                "add_note",
                (format!("raised by the plant's {name} {}", When(*t)),),
            );
            return original;
        }
    }
    errors::to_pyerr(py, e, partial)
}

/// Maps `e` with or without a Python plant's callbacks.
fn map_err(
    py: Python<'_>,
    e: &Error,
    callbacks: &Option<std::sync::Arc<plant::Callbacks>>,
    partial: Option<Py<PyAny>>,
) -> PyErr {
    match callbacks {
        Some(cb) => to_pyerr_with(py, e, cb, partial),
        None => errors::to_pyerr(py, e, partial),
    }
}

/// Copies a 1-d float64 array of `len` finite entries into `out`, any strides.
fn read_vector(name: &str, arr: &PyReadonlyArray1<'_, f64>, out: &mut [f64]) -> Result<(), Error> {
    if arr.len() != out.len() {
        return Err(Error::Input {
            what: name.into(),
            message: format!("has {} entries, needs {}", arr.len(), out.len()),
        });
    }
    match arr.as_slice() {
        Ok(s) => out.copy_from_slice(s),
        Err(_) => out
            .iter_mut()
            .zip(arr.as_array().iter())
            .for_each(|(o, x)| *o = *x),
    }
    if let Some(i) = out.iter().position(|x| !x.is_finite()) {
        return Err(Error::Input {
            what: format!("{name}[{i}]"),
            message: format!("{} is not finite", Num(out[i])),
        });
    }
    Ok(())
}

/// Reads any 1-d array of real numbers (float64 without a copy; other real
/// dtypes and sequences converted) into `out`; everything else is an
/// [`Error::Input`] naming the argument.
fn read_any(name: &str, obj: &Bound<'_, PyAny>, out: &mut [f64]) -> Result<(), Error> {
    if let Ok(arr) = obj.cast::<PyArray1<f64>>() {
        return read_vector(name, &arr.readonly(), out);
    }
    let bad = |message: String| Error::Input {
        what: name.into(),
        message,
    };
    if let Ok(arr) = obj.cast::<PyUntypedArray>() {
        if arr.ndim() != 1 {
            return Err(bad(format!(
                "must be a 1-d array, got shape {:?}",
                arr.shape()
            )));
        }
        let kind = arr.dtype().kind();
        if !matches!(kind, b'f' | b'i' | b'u') {
            return Err(bad(format!(
                "must hold real numbers, got dtype {}",
                arr.dtype()
            )));
        }
    }
    match obj.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
        Ok(arr) => read_vector(name, &arr, out),
        Err(_) => {
            let ty = obj
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "?".into());
            Err(bad(format!(
                "must be a 1-d array of {} numbers, got {ty}",
                out.len()
            )))
        }
    }
}

/// `obj` as an error message shows it: its repr, cut to 40 characters (an
/// integer of 10**400 would fill the line; one of over 4300 digits has none).
fn shown(obj: &Bound<'_, PyAny>) -> String {
    let text = obj
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| format!("a {}", type_name(obj)));
    if text.chars().count() <= 40 {
        return text;
    }
    let head: String = text.chars().take(20).collect();
    format!("{head}... ({} characters)", text.chars().count())
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// Whether `obj` is a Python or a numpy bool (which count as numbers in Python,
/// but are no count of periods and no time).
fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyBool>()
        || obj
            .is_instance(numpy::dtype::<bool>(obj.py()).typeobj().as_any())
            .unwrap_or(false)
}

/// The `n` of `Simulator.step`: a whole number (an int or a numpy integer) from
/// 0 to `u64::MAX`, not a bool; anything else is an [`Error::Input`] of `step`.
fn periods(obj: &Bound<'_, PyAny>) -> Result<u64, Error> {
    // the common call, `step(k)` with a Python int: one type check more
    if obj.is_exact_instance_of::<PyInt>() {
        if let Ok(n) = obj.extract::<u64>() {
            return Ok(n);
        }
    }
    let bad = |message: String| Error::Input {
        what: "step".into(),
        message: format!("n = {}: {message}", shown(obj)),
    };
    if is_bool(obj) {
        return Err(bad(
            "a bool is not a number of periods; give a whole number >= 0".into(),
        ));
    }
    let index = obj
        .py()
        .import("operator")
        .and_then(|m| m.call_method1("index", (obj,)));
    let Ok(index) = index else {
        return Err(bad(format!(
            "a {}, not a whole number of periods (>= 0)",
            type_name(obj)
        )));
    };
    if let Ok(n) = index.extract::<u64>() {
        return Ok(n);
    }
    if index.lt(0).unwrap_or(false) {
        return Err(bad("the periods to step must be >= 0".into()));
    }
    Err(bad(format!("at most {} periods", u64::MAX)))
}

/// A real-number argument (`t`, `period`): a float, an int or a numpy scalar,
/// not a bool; anything else is an [`Error::Input`] naming it.
fn read_number(name: &str, obj: &Bound<'_, PyAny>) -> Result<f64, Error> {
    if let Ok(x) = obj.cast_exact::<PyFloat>() {
        return Ok(x.value());
    }
    let bad = |message: String| Error::Input {
        what: name.into(),
        message,
    };
    if is_bool(obj) {
        return Err(bad(format!("{}: a bool, not a number", shown(obj))));
    }
    obj.extract::<f64>().map_err(|e| {
        if e.is_instance_of::<PyOverflowError>(obj.py()) {
            bad(format!("{}: too large for a float64", shown(obj)))
        } else {
            bad(format!("expected a number, got {}", type_name(obj)))
        }
    })
}

/// A text argument (a key, a configuration's JSON text): a `str` with no lone
/// surrogate; anything else is an [`Error::Input`] naming it.
fn read_text<'a>(name: &str, obj: &'a Bound<'_, PyAny>) -> Result<&'a str, Error> {
    let bad = |message: String| Error::Input {
        what: name.into(),
        message,
    };
    let Ok(text) = obj.cast::<PyString>() else {
        return Err(bad(format!("expected a string, got {}", type_name(obj))));
    };
    text.to_str()
        .map_err(|_| bad("not UTF-8 text (a lone surrogate)".into()))
}

/// Largest stack buffer for one measured vector (plants have n <= 6).
const MAX_N: usize = 8;

#[pymodule]
mod _core {
    use super::*;

    #[pymodule_export]
    use super::rigid_body::RigidBodyModel;
    use crate::config::Config;
    use crate::controller::Status;
    use crate::sim::{self, Simulation, StandaloneController};

    /// The configuration `config` (its tables as dicts, lists and numbers,
    /// or its JSON text) read by the core's one reader.
    fn parse(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<Config> {
        read_config(config).map_err(|e| err(py, &e))
    }

    fn read_config(config: &Bound<'_, PyAny>) -> Result<Config, Error> {
        match config.cast::<pyo3::types::PyString>() {
            Ok(_) => Config::from_json(read_text("config", config)?),
            Err(_) => Config::from_content(super::content::content_of(config)?),
        }
    }

    /// The configuration's tables as the core reads them, without building a
    /// run; raises ConfigError naming the key at fault (an unknown key, a
    /// value of the wrong type, a key of another kind, a plant of kind
    /// `python` given as a table).
    #[pyfunction]
    fn check_config(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<()> {
        let cfg = parse(py, config)?;
        python_plant_table(&cfg).map_err(|e| err(py, &e))
    }

    /// The configuration's tables `config` as JSON text, written as Python's
    /// `json.dumps` writes them (an export, and a text for another thread or
    /// process); ConfigError naming the key of a value JSON cannot hold (NaN,
    /// an infinity) or no configuration holds (`1j`, a string that is not
    /// UTF-8). The values are not otherwise checked: `validate` does that.
    #[pyfunction]
    fn config_json(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<String> {
        super::content::content_of(config)
            .and_then(|c| super::content::json_text(&c, ""))
            .map_err(|e| err(py, &e))
    }

    /// Refuses, with ConfigError naming its key, a value of the
    /// configuration's tables `config` that TOML cannot hold (`None`, an
    /// integer beyond 64 bits) or no configuration holds (`1j`); what
    /// `Config.to_toml` asks before writing.
    #[pyfunction]
    fn check_toml_values(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<()> {
        super::content::content_of(config)
            .and_then(|c| super::content::toml_values(&c, &mut String::new()))
            .map_err(|e| err(py, &e))
    }

    /// A plant of kind `python` read from a table, which cannot hold its
    /// callbacks, is an error naming `plant.kind`.
    fn python_plant_table(cfg: &Config) -> Result<(), Error> {
        match cfg.plant {
            crate::plant::PlantConfig::PythonPlant(_) => Err(Error::config(
                "plant.kind",
                "a Python plant is built in Python (motionforce.PythonPlant)",
            )),
            _ => Ok(()),
        }
    }

    /// The TOML text `text` of a configuration, checked as [`check_config`]
    /// checks a table, as a dict (tables in the text's order). Raises
    /// ConfigError naming the key, `source` and the key's line (`line` set),
    /// or for the text itself `toml` and where in `source` it is wrong.
    #[pyfunction]
    fn config_toml<'py>(
        py: Python<'py>,
        text: &Bound<'py, PyAny>,
        source: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let text = read_text("text", text).map_err(|e| err(py, &e))?;
        let source = source.str()?.to_string_lossy().into_owned();
        let source = source.as_str();
        let read = py.detach(|| {
            let (cfg, tree) = Config::from_toml_located(text)?;
            match python_plant_table(&cfg) {
                Ok(()) => Ok(tree),
                Err(error) => Err(crate::config::Located {
                    line: tree.line("plant.kind"),
                    error,
                }),
            }
        });
        match read {
            Ok(tree) => super::toml_text::table(py, &tree),
            Err(located) => Err(super::toml_text::located(py, located, source)),
        }
    }

    /// Steps per chunk of a long run: between chunks the GIL is taken back
    /// to look for Ctrl-C (a chunk of the paper's arm takes about a millisecond).
    const CHUNK: u64 = 4096;

    fn outcome<'py>(
        py: Python<'py>,
        rec: Record,
        e: Option<Error>,
        callbacks: &Option<std::sync::Arc<plant::Callbacks>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let dict = record_to_dict(py, rec)?;
        match e {
            None => Ok(dict),
            Some(e) => Err(map_err(py, &e, callbacks, Some(dict.into_any().unbind()))),
        }
    }

    /// A simulation (or controller) of `cfg`, around the Python plant `obj` if given.
    fn build_any(
        py: Python<'_>,
        cfg: &Config,
        obj: Option<&Bound<'_, PyAny>>,
        target: sim::Target,
    ) -> PyResult<(sim::Assembled, Option<std::sync::Arc<plant::Callbacks>>)> {
        match obj {
            Some(o) if !o.is_none() => plant::build(cfg, o, target).map(|(b, cb)| (b, Some(cb))),
            _ => {
                let built = match target {
                    sim::Target::Simulation => sim::build(cfg).map(sim::Assembled::Simulation),
                    sim::Target::Controller => {
                        sim::build_controller(cfg).map(sim::Assembled::Controller)
                    }
                    sim::Target::Bounds(request) => {
                        sim::estimate_plant_bounds(cfg, request).map(sim::Assembled::Bounds)
                    }
                };
                Ok((built.map_err(|e| err(py, &e))?, None))
            }
        }
    }

    /// The TOML document `text` as a dict (tables in the text's order).
    /// Raises ConfigError, with `line`, where it is not TOML, has a key of
    /// more than `TOML_MAX_KEY_PARTS` parts, nests more than `TOML_MAX_DEPTH`
    /// deep, or holds a date-time (`field` names its key).
    #[pyfunction]
    fn toml_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
        super::toml_text::loads(py, text)
    }

    /// The one TOML value `text` (what may follow `key =` on one line), or
    /// `None` where it is no TOML value; ConfigError as for `toml_loads`.
    #[pyfunction]
    fn toml_value<'py>(py: Python<'py>, text: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        super::toml_text::value_of(py, text)
    }

    /// The 1-based line of the key at the dotted `path` (`controller.K[0][1]`)
    /// in the TOML text `text`, or of the nearest enclosing key or element
    /// written there; `None` if there is none or the text is not TOML.
    #[pyfunction]
    fn toml_line(py: Python<'_>, text: &str, path: &str) -> Option<usize> {
        super::toml_text::line(py, text, path)
    }

    /// The file of the robot `name` of example-robot-data (a short name of
    /// `ROBOTS`, or a path under its robots/ folder), the host's `folders`
    /// searched after `MOTIONFORCE_ROBOTS` and before the installation
    /// prefixes (`crate::robots`); FileError naming `name` where there is none.
    #[pyfunction]
    fn robot_path(
        py: Python<'_>,
        name: &str,
        folders: Vec<std::path::PathBuf>,
    ) -> PyResult<std::path::PathBuf> {
        crate::robots::path(name, &folders)
            .map_err(|why| errors::file_error(py, std::path::Path::new(name), why))
    }

    /// The robots' folder `robot_path` reads, or `None` where none is found.
    #[pyfunction]
    fn robots_folder(folders: Vec<std::path::PathBuf>) -> Option<std::path::PathBuf> {
        crate::robots::folder(&folders).ok()
    }

    /// The built-in plant kinds' schemas as JSON: per kind its `kind` key,
    /// Python class name, whether it is holonomic, and its table's doc and
    /// fields (name, doc, Rust type, default), as the core declares them.
    #[pyfunction]
    fn plant_schemas(py: Python<'_>) -> PyResult<String> {
        serde_json::to_string(&crate::plant::plant_schemas())
            .map_err(|e| err(py, &Error::config("plant", e.to_string())))
    }

    /// The configuration's other tables' schemas as JSON: per Python class
    /// name (`Config`, `Controller`, `Schedule`, `Reference`,
    /// `Disturbance`) its doc and fields (name, doc, Rust type, default, and
    /// the kinds a field of a tagged table belongs to).
    #[pyfunction]
    fn table_schemas(py: Python<'_>) -> PyResult<String> {
        let tables: serde_json::Map<String, serde_json::Value> = crate::config::table_schemas()
            .into_iter()
            .map(|(name, t)| Ok((name.to_string(), serde_json::to_value(t)?)))
            .collect::<std::result::Result<_, serde_json::Error>>()
            .map_err(|e| err(py, &Error::config("config", e.to_string())))?;
        serde_json::to_string(&tables).map_err(|e| err(py, &Error::config("config", e.to_string())))
    }

    /// The tagged tables whose kinds are tables of their own, as JSON: per
    /// Rust type (`SurfaceTable`, a URDF plant's `surface`) the kind taken
    /// where none is given and each kind's `kind` key and table (doc and
    /// fields, a field without default marked `required`).
    #[pyfunction]
    fn tagged_schemas(py: Python<'_>) -> PyResult<String> {
        let tables = serde_json::json!({
            "SurfaceTable": crate::plant::SurfaceTable::schema(),
            "BaseTable": crate::plant::BaseTable::schema(),
        });
        serde_json::to_string(&tables).map_err(|e| err(py, &Error::config("plant", e.to_string())))
    }

    /// The signals a record can hold besides `t`, as JSON: per signal its
    /// name, row width (`coordinates`, `inputs`, `tracked`, `constraints`,
    /// `bounds` or `scalar`), unit and doc, in the order records keep them.
    #[pyfunction]
    fn signal_schemas(py: Python<'_>) -> PyResult<String> {
        serde_json::to_string(&crate::recorder::signal_schemas())
            .map_err(|e| err(py, &Error::config("signals", e.to_string())))
    }

    /// The URDF plant of a configuration's table, or an error naming `plant.kind`.
    fn urdf_table<'a>(
        py: Python<'_>,
        cfg: &'a Config,
        what: &str,
    ) -> PyResult<&'a crate::plant::UrdfTable> {
        match &cfg.plant {
            crate::plant::PlantConfig::UrdfRobot(table) => Ok(table),
            _ => Err(err(
                py,
                &Error::config(
                    "plant.kind",
                    format!("{what} needs a plant of kind \"urdf\""),
                ),
            )),
        }
    }

    /// The moving joints' names of a URDF plant's configuration, in the
    /// order of `q` (depth-first from the root link, a link's child joints
    /// in the order of their names).
    #[pyfunction]
    fn urdf_joint_names(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
        let cfg = parse(py, config)?;
        let table = urdf_table(py, &cfg, "urdf_joint_names")?;
        let model = table.model().map_err(|e| err(py, &e))?;
        Ok(model.joint_names().to_vec())
    }

    /// The initial state `(q0, qdot0)` of a URDF plant's configuration, in
    /// the order of `q`, from its lists or its tables by joint name.
    #[pyfunction]
    fn urdf_start(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let cfg = parse(py, config)?;
        let table = urdf_table(py, &cfg, "urdf_start")?;
        let model = table.model().map_err(|e| err(py, &e))?;
        table.start(model.joint_names()).map_err(|e| err(py, &e))
    }

    /// The joints of a URDF plant's configuration: `(tracked, dependent)`,
    /// indices into `q` (the order of `urdf_joint_names`) of `q1` and of the joints `q2` the
    /// surface solves for (the configured `dependent`, or the rule's at `q0`).
    #[pyfunction]
    fn urdf_joints(
        py: Python<'_>,
        config: &Bound<'_, PyAny>,
    ) -> PyResult<(Vec<usize>, Vec<usize>)> {
        let cfg = parse(py, config)?;
        let table = urdf_table(py, &cfg, "urdf_joints")?;
        let plant = table.plant().map_err(|e| err(py, &e))?;
        Ok((plant.independent().to_vec(), plant.dependent().to_vec()))
    }

    /// The differential-drive base of a URDF plant's configuration, as JSON:
    /// `wheels` (left, right: indices into `q`), `sign` (each wheel axis's
    /// sign along the axle), `radius` and `track` (m), `mid` (the axle's
    /// midpoint in the root link's frame, m), `axle` (its unit direction,
    /// right wheel to left), `outputs` (per output `z_j`, its index in `q`) and
    /// `rolling` (the rolling rows `J_n` at `theta = 0`, 3 lists of `n`: a host
    /// turns their `x, y` columns with the heading, the rest is constant).
    #[pyfunction]
    fn urdf_base(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<String> {
        let cfg = parse(py, config)?;
        let table = urdf_table(py, &cfg, "urdf_base")?;
        if !table.base.moves() {
            return Err(err(
                py,
                &Error::config("plant.base.kind", "is \"fixed\": the robot has no wheels"),
            ));
        }
        // with a tip on a surface, the mixed plant's outputs: the wheels, then the arm's tracked joints
        let (d, outputs) = if table.tip.is_empty() {
            let (plant, _, _) = table.wheeled_plant_and_start().map_err(|e| err(py, &e))?;
            (*plant.drive(), plant.outputs().to_vec())
        } else {
            let (plant, _, _) = table.mixed_plant_and_start().map_err(|e| err(py, &e))?;
            (*plant.drive(), plant.outputs())
        };
        let d = &d;
        let n = table.model().map_err(|e| err(py, &e))?.nq();
        let mut rolling = nalgebra::DMatrix::zeros(3, n);
        d.constraint_into(0.0, 1.0, &mut rolling);
        let rows: Vec<Vec<f64>> = rolling
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect();
        let json = serde_json::json!({
            "wheels": d.wheels,
            "sign": d.sign,
            "radius": d.radius,
            "track": d.track,
            "mid": [d.mid.x, d.mid.y],
            "axle": [d.u.x, d.u.y],
            "outputs": outputs,
            "rolling": rows,
        });
        Ok(json.to_string())
    }

    /// A URDF plant configuration's `q0` (the guess) moved onto its surface
    /// along its dependent joints (`UrdfPlant::place`); all joints, in the
    /// order of `urdf_joint_names`.
    #[pyfunction]
    fn urdf_place(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let cfg = parse(py, config)?;
        let table = urdf_table(py, &cfg, "urdf_place")?;
        let (plant, q0, _) = table.plant_and_start().map_err(|e| err(py, &e))?;
        plant.place(&q0).map_err(|e| err(py, &e))
    }

    /// A URDF plant's configuration read once, for a tool path: `(model,
    /// tracked, dependent, q0, qdot0)`, the robot's `RigidBodyModel` (its
    /// tip point, gravity, locked joints and payload as configured), the
    /// indices into `q` of `urdf_joints` and the initial state of `urdf_start`.
    #[pyfunction]
    #[allow(clippy::type_complexity)]
    fn urdf_robot(
        py: Python<'_>,
        config: &Bound<'_, PyAny>,
    ) -> PyResult<(RigidBodyModel, Vec<usize>, Vec<usize>, Vec<f64>, Vec<f64>)> {
        let cfg = parse(py, config)?;
        let table = urdf_table(py, &cfg, "urdf_robot")?;
        let (plant, q0, qdot0) = table.plant_and_start().map_err(|e| err(py, &e))?;
        let model = table.model().map_err(|e| err(py, &e))?;
        Ok((
            RigidBodyModel::from_model(model),
            plant.independent().to_vec(),
            plant.dependent().to_vec(),
            q0,
            qdot0,
        ))
    }

    /// What is physically wrong in the moving links of a URDF plant's file
    /// (one line each, naming the link and the values; see
    /// `rigid_body::Model::notes`), with its `locked` joints held; empty for
    /// another plant, a sound file, or one that fails to load (the run says
    /// why).
    #[pyfunction]
    fn urdf_notes(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
        let cfg = parse(py, config)?;
        let crate::plant::PlantConfig::UrdfRobot(table) = &cfg.plant else {
            return Ok(Vec::new());
        };
        Ok(py.detach(|| table.notes()))
    }

    /// The direction of `v`, `v / |v|` computed with scaling so that any
    /// finite non-zero vector has one (`linalg::direction`); `None` for a
    /// zero or non-finite vector.
    #[pyfunction]
    fn direction(v: Vec<f64>) -> Option<Vec<f64>> {
        let v = nalgebra::DVector::from_vec(v);
        crate::linalg::direction(&v).map(|u| u.as_slice().to_vec())
    }

    /// Estimates Property 2's bounds `c1..c4` of the configured plant (or the
    /// Python plant `plant`) over the position ranges `ranges` and speeds up
    /// to `velocity` (one value, or one per reduced velocity; `None`: the
    /// plant's limits where its description gives them), from `samples`
    /// seeded states. Returns a dict: `bounds` (`largest` times `safety`),
    /// `largest`, `c3_upper`, `samples` (evaluated), `unevaluable` and
    /// `overflow` (states skipped, by reason), `first_error`, and the
    /// `ranges` and `velocity` sampled.
    #[pyfunction]
    #[pyo3(signature = (config, ranges, velocity, samples, safety, seed, plant = None))]
    #[allow(clippy::too_many_arguments)]
    fn estimate_bounds<'py>(
        py: Python<'py>,
        config: &Bound<'_, PyAny>,
        ranges: Option<Vec<(f64, f64)>>,
        velocity: Option<Vec<f64>>,
        samples: usize,
        safety: f64,
        seed: u64,
        plant: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let cfg = parse(py, config)?;
        let request = crate::plant::property2::BoundsRequest {
            ranges,
            velocity,
            samples,
            safety,
            seed,
        };
        let (built, _) = build_any(py, &cfg, plant, sim::Target::Bounds(request))?;
        let b = match built {
            sim::Assembled::Bounds(b) => b,
            _ => unreachable!("asked for bounds"),
        };
        let d = PyDict::new(py);
        d.set_item("bounds", b.bounds)?;
        d.set_item("largest", b.largest)?;
        d.set_item("c3_upper", b.c3_upper)?;
        d.set_item("samples", b.samples)?;
        d.set_item("unevaluable", b.skipped.unevaluable)?;
        d.set_item("overflow", b.skipped.overflow)?;
        d.set_item("first_error", b.skipped.first_error)?;
        d.set_item("safety", b.safety)?;
        d.set_item("ranges", b.ranges)?;
        d.set_item("velocity", b.velocity)?;
        Ok(d)
    }

    /// Runs the simulation a configuration (its tables, or a JSON text of them)
    /// describes and returns its signals as a dict of numpy arrays. The run releases the GIL; Ctrl-C
    /// stops it within a chunk with KeyboardInterrupt.
    ///
    /// Raises ConfigError for a bad configuration, SingularMatrixError or
    /// DivergenceError for a run that fails; these carry the signals recorded
    /// up to the failure as `partial`. `progress`, if given, is called with
    /// `(steps done, steps in all)` after each chunk; an exception it raises
    /// stops the run, as Ctrl-C does.
    #[pyfunction]
    #[pyo3(signature = (config, plant = None, progress = None))]
    fn simulate<'py>(
        py: Python<'py>,
        config: &Bound<'_, PyAny>,
        plant: Option<&Bound<'py, PyAny>>,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let cfg = parse(py, config)?;
        let (built, cb) = build_any(py, &cfg, plant, sim::Target::Simulation)?;
        let mut s = built.simulation();
        loop {
            match py.detach(|| s.advance_chunk(CHUNK)) {
                Ok(false) => {
                    py.check_signals()?;
                    if let Some(report) = progress {
                        report.call1(s.progress())?;
                    }
                }
                Ok(true) => {
                    if let Some(report) = progress {
                        report.call1(s.progress())?;
                    }
                    let (rec, e) = s.finish(None);
                    return outcome(py, rec, e, &cb);
                }
                Err(e) => {
                    let (rec, e) = s.finish(Some(e));
                    return outcome(py, rec, e, &cb);
                }
            }
        }
    }

    /// Runs many configurations (tables, or JSON texts) on `threads` threads (default: one per
    /// core) with the GIL released. Returns, in order, a dict of signals per
    /// run, or the exception a failed run raises (with `partial`). A bad
    /// configuration raises before anything runs; Ctrl-C stops all runs.
    #[pyfunction]
    #[pyo3(signature = (configs, threads = None, plants = None))]
    fn simulate_many<'py>(
        py: Python<'py>,
        configs: Vec<Bound<'py, PyAny>>,
        threads: Option<usize>,
        plants: Option<Vec<Bound<'py, PyAny>>>,
    ) -> PyResult<Vec<Bound<'py, PyAny>>> {
        sim::check_threads(threads).map_err(|e| err(py, &e))?;
        let mut sims = Vec::with_capacity(configs.len());
        let mut callbacks = Vec::with_capacity(configs.len());
        for (i, config) in configs.iter().enumerate() {
            let index = |e: Error| match e {
                Error::Config { field, message } => Error::Config {
                    field: format!("configs[{i}].{field}"),
                    message,
                },
                other => other,
            };
            let cfg = read_config(config)
                .map_err(index)
                .map_err(|e| err(py, &e))?;
            let obj = plants.as_ref().and_then(|p| p.get(i));
            let (built, cb) = match obj {
                Some(o) if !o.is_none() => build_any(py, &cfg, Some(o), sim::Target::Simulation)?,
                _ => (
                    sim::Assembled::Simulation(
                        sim::build(&cfg).map_err(index).map_err(|e| err(py, &e))?,
                    ),
                    None,
                ),
            };
            sims.push(built.simulation());
            callbacks.push(cb);
        }
        let cancel = std::sync::atomic::AtomicBool::new(false);
        let (tx, rx) = std::sync::mpsc::channel();
        // detach needs a Send closure; a Receiver is not Sync, a Mutex of one is
        let rx = std::sync::Mutex::new(rx);
        let results = std::thread::scope(|scope| -> PyResult<_> {
            let cancel = &cancel;
            scope.spawn(move || {
                let _ = tx.send(sim::run_many(sims, threads, cancel));
            });
            loop {
                let wait = || {
                    rx.lock()
                        .map_err(|_| std::sync::mpsc::RecvTimeoutError::Disconnected)?
                        .recv_timeout(std::time::Duration::from_millis(50))
                };
                match py.detach(wait) {
                    Ok(done) => return Ok(done),
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if let Err(interrupt) = py.check_signals() {
                            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
                            py.detach(|| {
                                if let Ok(r) = rx.lock() {
                                    let _ = r.recv();
                                }
                            });
                            return Err(interrupt);
                        }
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(pyo3::exceptions::PyRuntimeError::new_err(
                            "internal: the worker thread stopped",
                        ));
                    }
                }
            }
        })?;
        let results = results.map_err(|e| err(py, &e))?;
        let mut out = Vec::with_capacity(results.len());
        for ((rec, e), cb) in results.into_iter().zip(&callbacks) {
            out.push(match outcome(py, rec, e, cb) {
                Ok(d) => d.into_any(),
                Err(e) => e.into_value(py).into_bound(py).into_any(),
            });
        }
        Ok(out)
    }

    /// A live change's key and its value as the text the core's live change
    /// reads; an error names the key (or the entry inside its value) at fault.
    fn live_value<'a>(
        key: &'a Bound<'_, PyAny>,
        value: &Bound<'_, PyAny>,
    ) -> Result<(&'a str, String), Error> {
        let key = read_text("key", key)?;
        let tree = super::content::content_at(value, key)?;
        Ok((key, super::content::json_text(&tree, key)?))
    }

    /// Validates a configuration (its tables, or its JSON text) without running it: every key, and the run it would build.
    #[pyfunction]
    fn validate(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<()> {
        let cfg = parse(py, config)?;
        sim::build(&cfg).map(|_| ()).map_err(|e| err(py, &e))
    }

    /// A closed loop stepped one control period at a time.
    #[pyclass(subclass, dict, module = "motionforce._core")]
    struct Simulator {
        inner: Box<dyn Simulation>,
        callbacks: Option<std::sync::Arc<plant::Callbacks>>,
    }

    #[pymethods]
    impl Simulator {
        #[new]
        #[pyo3(signature = (config, plant = None))]
        fn new(
            py: Python<'_>,
            config: &Bound<'_, PyAny>,
            plant: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Self> {
            let cfg = parse(py, config)?;
            let (built, callbacks) = build_any(py, &cfg, plant, sim::Target::Simulation)?;
            let mut inner = built.simulation();
            // Stepped, perhaps against a clock: no step may wait for a huge page.
            inner.on_small_pages().map_err(|e| err(py, &e))?;
            Ok(Simulator { inner, callbacks })
        }

        /// Advances `n` control periods (default 1). A failure leaves the state
        /// at the last good step and raises with `partial` = the result so far.
        #[pyo3(signature = (n = None), text_signature = "($self, n=1)")]
        fn step(&mut self, py: Python<'_>, n: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
            let n = match n {
                None => 1,
                Some(obj) => periods(obj).map_err(|e| err(py, &e))?,
            };
            // Releasing the GIL costs more than one short step; long calls go
            // in chunks, looking for Ctrl-C in between.
            let out = if n < 64 {
                self.inner.step(n)
            } else {
                let mut left = n;
                let mut out = Ok(());
                while left > 0 && out.is_ok() {
                    let chunk = left.min(CHUNK);
                    out = py.detach(|| self.inner.step(chunk));
                    left -= chunk;
                    if out.is_ok() && left > 0 {
                        py.check_signals()?;
                    }
                }
                out
            };
            out.map_err(|e| {
                let partial = self
                    .inner
                    .result()
                    .ok()
                    .and_then(|r| record_to_dict(py, r).ok())
                    .map(|d| d.into_any().unbind());
                map_err(py, &e, &self.callbacks, partial)
            })
        }

        /// Back to time 0 and the initial state; the record is emptied.
        fn reset(&mut self, py: Python<'_>) -> PyResult<()> {
            self.inner
                .reset()
                .map_err(|e| map_err(py, &e, &self.callbacks, None))
        }

        /// Takes the controller, reference and disturbance of a configuration
        /// configuration from the next step on (the controller keeps its states).
        fn reconfigure(&mut self, py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<()> {
            let cfg = parse(py, config)?;
            self.inner
                .reconfigure(&cfg)
                .map_err(|e| map_err(py, &e, &self.callbacks, None))
        }

        /// Sets one `controller.*`, `reference.*` or `disturbance.*` key to
        /// `value` (a number, list or table, as in a configuration's tables)
        /// from the next step on, validating its section only.
        fn set_value(
            &mut self,
            py: Python<'_>,
            key: &Bound<'_, PyAny>,
            value: &Bound<'_, PyAny>,
        ) -> PyResult<()> {
            let (key, text) = live_value(key, value).map_err(|e| err(py, &e))?;
            self.inner
                .set_value(key, &text)
                .map_err(|e| map_err(py, &e, &self.callbacks, None))
        }

        /// The signals recorded so far and the current instant, as `simulate` returns them.
        fn result<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
            let rec = self
                .inner
                .result()
                .map_err(|e| map_err(py, &e, &self.callbacks, None))?;
            record_to_dict(py, rec)
        }

        /// The run's stiffness crossing among the steps taken (the first, with
        /// the largest ratio and the advice over the states since), as
        /// `simulate` hands it over (`stiffness_crossing`), or None.
        #[getter]
        fn stiffness_crossing(&self) -> Option<CrossingFields> {
            self.inner.record().stiffness.as_ref().map(crossing_fields)
        }

        /// Time (s): steps taken times the control period.
        #[getter]
        fn t(&self) -> f64 {
            self.inner.time()
        }

        /// Control periods taken.
        #[getter]
        fn steps_taken(&self) -> u64 {
            self.inner.progress().0
        }

        /// Control periods in the configured duration.
        #[getter]
        fn total_steps(&self) -> u64 {
            self.inner.progress().1
        }

        /// `q` now.
        #[getter]
        fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
            self.part(py, |o| o.q)
        }

        /// `q'` now.
        #[getter]
        fn qdot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
            self.part(py, |o| o.qdot)
        }

        /// The torque held over the last period.
        #[getter]
        fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
            self.part(py, |o| o.tau)
        }

        /// The force the sensor reads now, `lambda(t-)`.
        #[getter]
        fn lam<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
            self.part(py, |o| o.lam)
        }

        /// The force controller's integral `int e_lambda dt`.
        #[getter]
        fn e_int<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
            self.part(py, |o| o.e_int)
        }

        /// The bound estimates `c_hat`.
        #[getter]
        fn c_hat<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
            self.part(py, |o| o.c_hat.to_vec())
        }
    }

    impl Simulator {
        /// One part of the current state, as a numpy array.
        fn part<'py>(
            &self,
            py: Python<'py>,
            pick: impl FnOnce(sim::Observation) -> Vec<f64>,
        ) -> PyResult<Bound<'py, PyArray1<f64>>> {
            Ok(PyArray1::from_vec(py, pick(self.observed(py)?)))
        }

        /// The current state, with a Python plant's exception mapped.
        fn observed(&self, py: Python<'_>) -> PyResult<sim::Observation> {
            self.inner
                .observe()
                .map_err(|e| map_err(py, &e, &self.callbacks, None))
        }
    }

    /// A controller called from the user's own loop.
    #[pyclass(subclass, dict, module = "motionforce._core")]
    struct Controller {
        inner: Box<dyn StandaloneController>,
        callbacks: Option<std::sync::Arc<plant::Callbacks>>,
        /// Room for the measurements read from Python, sized at construction:
        /// `q`, `qdot` (n each), `lam` (c).
        buf: Vec<f64>,
    }

    impl Controller {
        /// Reads and checks `t` and the measurements into `self.buf`.
        fn read(
            &mut self,
            t: f64,
            q: &Bound<'_, PyAny>,
            qdot: &Bound<'_, PyAny>,
            lam: &Bound<'_, PyAny>,
        ) -> Result<(), Error> {
            if !t.is_finite() {
                return Err(Error::Input {
                    what: "t".into(),
                    message: format!("{t} is not finite"),
                });
            }
            let s = self.inner.sizes();
            let (bq, rest) = self.buf.split_at_mut(s.n);
            let (bqd, bl) = rest.split_at_mut(s.n);
            read_any("q", q, bq)?;
            read_any("qdot", qdot, bqd)?;
            read_any("lam", lam, bl)
        }

        /// A torque as a numpy array, after the drift warning where one is due.
        fn deliver<'py>(
            &self,
            py: Python<'py>,
            t: f64,
            tau: &[f64],
            status: Status,
        ) -> PyResult<Bound<'py, PyArray1<f64>>> {
            // Once per controller (until reset): the later drifts are counted
            // in its drift record, not warned of.
            if status.drifted && self.inner.drift_record().count == 1 {
                errors::warn_drift(py, t, status.drift, self.inner.drift_tol())?;
            }
            Ok(PyArray1::from_slice(py, tau))
        }

        fn fail(&self, py: Python<'_>, e: &Error) -> PyErr {
            map_err(py, e, &self.callbacks, None)
        }

        /// `period` (s) read, or the configured control period where it is
        /// not given.
        fn period_or_default(
            &self,
            py: Python<'_>,
            period: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<f64> {
            match period {
                Some(p) if !p.is_none() => read_number("period", p).map_err(|e| self.fail(py, &e)),
                _ => Ok(self.inner.period()),
            }
        }

        /// Reads and checks the measurements at time `t` (s), then calls `f`
        /// on the controller with them (`q`, `qdot`, `lam`).
        fn measured<T>(
            &mut self,
            py: Python<'_>,
            t: f64,
            (q, qdot, lam): (&Bound<'_, PyAny>, &Bound<'_, PyAny>, &Bound<'_, PyAny>),
            f: impl FnOnce(&mut dyn StandaloneController, &[f64], &[f64], &[f64]) -> Result<T, Error>,
        ) -> PyResult<T> {
            let out = self.read(t, q, qdot, lam).and_then(|()| {
                let n = self.inner.sizes().n;
                let (bq, rest) = self.buf.split_at(n);
                let (bqd, bl) = rest.split_at(n);
                f(&mut *self.inner, bq, bqd, bl)
            });
            out.map_err(|e| self.fail(py, &e))
        }
    }

    #[pymethods]
    impl Controller {
        #[new]
        #[pyo3(signature = (config, plant = None))]
        fn new(
            py: Python<'_>,
            config: &Bound<'_, PyAny>,
            plant: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Self> {
            let cfg = parse(py, config)?;
            let (built, callbacks) = build_any(py, &cfg, plant, sim::Target::Controller)?;
            let inner = built.controller();
            let s = inner.sizes();
            Ok(Controller {
                inner,
                callbacks,
                buf: vec![0.0; 2 * s.n + s.c],
            })
        }

        /// The torque at time `t` (s) for the measured `q`, `qdot` and constraint
        /// force `lam` (1-d float64 arrays); the controller's states then advance
        /// by forward Euler over `period` (s; default: the configured control period).
        #[pyo3(signature = (t, q, qdot, lam, period = None))]
        fn update<'py>(
            &mut self,
            py: Python<'py>,
            t: &Bound<'py, PyAny>,
            q: &Bound<'py, PyAny>,
            qdot: &Bound<'py, PyAny>,
            lam: &Bound<'py, PyAny>,
            period: Option<&Bound<'py, PyAny>>,
        ) -> PyResult<Bound<'py, PyArray1<f64>>> {
            let t = read_number("t", t).map_err(|e| self.fail(py, &e))?;
            let period = self.period_or_default(py, period)?;
            let m = self.inner.sizes().m;
            let mut tau = [0.0; MAX_N];
            let mut big = Vec::new();
            let out: &mut [f64] = if m <= MAX_N {
                &mut tau[..m]
            } else {
                big.resize(m, 0.0);
                &mut big
            };
            let status = self.measured(py, t, (q, qdot, lam), |c, q, qdot, lam| {
                c.update(t, q, qdot, lam, period, &mut *out)
            })?;
            self.deliver(py, t, out, status)
        }

        /// The torque of `update` without advancing the states (calling it twice
        /// gives the same torque); `advance(period)` then advances them by the
        /// rates of this torque.
        fn torque<'py>(
            &mut self,
            py: Python<'py>,
            t: &Bound<'py, PyAny>,
            q: &Bound<'py, PyAny>,
            qdot: &Bound<'py, PyAny>,
            lam: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyArray1<f64>>> {
            let t = read_number("t", t).map_err(|e| self.fail(py, &e))?;
            let mut out = vec![0.0; self.inner.sizes().m];
            let status = self.measured(py, t, (q, qdot, lam), |c, q, qdot, lam| {
                c.torque(t, q, qdot, lam, &mut out)
            })?;
            self.deliver(py, t, &out, status)
        }

        /// Advances the states by forward Euler over `period` (s; default: the
        /// configured control period) at the rates of the last `torque`. Raises
        /// InputError when no torque was computed since the last advance.
        #[pyo3(signature = (period = None))]
        fn advance(&mut self, py: Python<'_>, period: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
            let period = self.period_or_default(py, period)?;
            self.inner.advance(period).map_err(|e| self.fail(py, &e))
        }

        /// `(tau, e_int_rate, c_hat_rate)`: the torque and the rates of the
        /// controller's states (`d/dt int e_lambda dt`, `d/dt c_hat`; zero while
        /// the torque is saturated), for a host that integrates the states
        /// itself. Changes nothing.
        #[allow(clippy::type_complexity)]
        fn rates<'py>(
            &mut self,
            py: Python<'py>,
            t: &Bound<'py, PyAny>,
            q: &Bound<'py, PyAny>,
            qdot: &Bound<'py, PyAny>,
            lam: &Bound<'py, PyAny>,
        ) -> PyResult<(
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<f64>>,
        )> {
            let t = read_number("t", t).map_err(|e| self.fail(py, &e))?;
            let s = self.inner.sizes();
            let (mut tau, mut e, mut c) = (vec![0.0; s.m], vec![0.0; s.c], [0.0; 5]);
            let status = self.measured(py, t, (q, qdot, lam), |k, q, qdot, lam| {
                k.rates(t, q, qdot, lam, &mut tau, &mut e, &mut c)
            })?;
            let tau = self.deliver(py, t, &tau, status)?;
            Ok((tau, PyArray1::from_vec(py, e), PyArray1::from_slice(py, &c)))
        }

        /// Back to the initial states, no torque pending, no saturation or drift
        /// counted, the plant's warm start forgotten: a fresh controller's torques.
        fn reset(&mut self) {
            self.inner.reset();
        }

        /// Takes the law, gains, limits and reference of a configuration.
        fn reconfigure(&mut self, py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<()> {
            let cfg = parse(py, config)?;
            self.inner.reconfigure(&cfg).map_err(|e| err(py, &e))
        }

        /// Sets one `controller.*` or `reference.*` key to `value` (as in a
        /// configuration's tables), validating its section only; the states
        /// are kept.
        fn set_value(
            &mut self,
            py: Python<'_>,
            key: &Bound<'_, PyAny>,
            value: &Bound<'_, PyAny>,
        ) -> PyResult<()> {
            let (key, text) = live_value(key, value).map_err(|e| err(py, &e))?;
            self.inner.set_value(key, &text).map_err(|e| err(py, &e))
        }

        /// The default period (s).
        #[getter]
        fn period(&self) -> f64 {
            self.inner.period()
        }

        /// Control periods advanced under a saturated torque since the start
        /// or `reset()`.
        #[getter]
        fn saturations(&self) -> u64 {
            self.inner.saturations()
        }

        /// `(count, t_first, drift_first, t_worst, drift_worst, t_last,
        /// drift_last)`: the calls since the start or `reset()` whose measured
        /// state was off the constraint by more than `controller.drift_tol`
        /// (with `on_drift = "warn"`), and the times (s) and drifts of the
        /// first, the largest and the last (NaN while there are none).
        #[getter]
        fn drift_record(&self) -> (u64, f64, f64, f64, f64, f64, f64) {
            let r = self.inner.drift_record();
            if r.count == 0 {
                return (
                    0,
                    f64::NAN,
                    f64::NAN,
                    f64::NAN,
                    f64::NAN,
                    f64::NAN,
                    f64::NAN,
                );
            }
            let ((t0, d0), (tw, dw), (tl, dl)) = (r.first, r.worst, r.last);
            (r.count, t0, d0, tw, dw, tl, dl)
        }

        /// The bound estimates `c_hat` (5 entries); settable.
        #[getter]
        fn get_c_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            PyArray1::from_slice(py, &self.inner.state().1)
        }

        #[setter]
        fn set_c_hat(&mut self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
            let mut c = [0.0; 5];
            read_any("c_hat", value, &mut c).map_err(|e| err(py, &e))?;
            let e_int = self.inner.state().0;
            self.inner.set_state(&e_int, &c).map_err(|e| err(py, &e))
        }

        /// The force integral `int e_lambda dt` (l entries); settable.
        #[getter]
        fn get_e_int<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            PyArray1::from_vec(py, self.inner.state().0)
        }

        #[setter]
        fn set_e_int(&mut self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
            let c = self.inner.state().1;
            let mut e = vec![0.0; self.inner.sizes().c];
            read_any("e_int", value, &mut e).map_err(|er| err(py, &er))?;
            self.inner.set_state(&e, &c).map_err(|er| err(py, &er))
        }

        /// Admittance: the offset `x_a` of the normal position reference (l
        /// entries, units of phi; zero for every other law); settable.
        #[getter]
        fn get_x_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            PyArray1::from_vec(py, self.inner.offset().0)
        }

        #[setter]
        fn set_x_a(&mut self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
            let (_, v) = self.inner.offset();
            let mut x = vec![0.0; self.inner.sizes().c];
            read_any("x_a", value, &mut x).map_err(|er| err(py, &er))?;
            self.inner.set_offset(&x, &v).map_err(|er| err(py, &er))
        }

        /// Admittance: the offset's rate `x_a'` (l entries, units of phi per
        /// second; zero for every other law); settable.
        #[getter]
        fn get_x_a_dot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
            PyArray1::from_vec(py, self.inner.offset().1)
        }

        #[setter]
        fn set_x_a_dot(&mut self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
            let (x, _) = self.inner.offset();
            let mut v = vec![0.0; self.inner.sizes().c];
            read_any("x_a_dot", value, &mut v).map_err(|er| err(py, &er))?;
            self.inner.set_offset(&x, &v).map_err(|er| err(py, &er))
        }
    }

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("TOML_MAX_KEY_PARTS", crate::toml_text::MAX_KEY_PARTS)?;
        m.add("TOML_MAX_DEPTH", crate::toml_text::MAX_DEPTH)?;
        m.add(
            "URDF_MAX_BYTES",
            crate::rigid_body::urdf_reader::MAX_FILE_BYTES,
        )?;
        m.add("TOML_MAX_BYTES", crate::toml_text::MAX_BYTES)?;
        m.add("ROBOTS", crate::robots::ROBOTS.to_vec())?;
        m.add("ROBOTS_ENV", crate::robots::ENV)
    }
}
