//! TOML text for the Python layer: [`crate::toml_text`]'s tree as Python
//! objects, built directly (dicts in the file's order, 64-bit integers and
//! the longer ones as Python ints, `inf` and `nan` as floats).

use crate::toml_text::{self, Table, TomlError, Value};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyInt, PyList};

/// The ConfigError of `e`: `field` the key at fault (`toml` for the text
/// itself), `reason` what is wrong (for the text, after its line and column
/// if `located`), `line` the line.
fn error(py: Python<'_>, e: &TomlError, located: bool) -> PyErr {
    let (field, reason) = match &e.key {
        Some(key) => (key.clone(), e.reason()),
        None if located => ("toml".to_string(), e.to_string()),
        None => ("toml".to_string(), e.reason()),
    };
    let err = super::errors::to_pyerr(py, &crate::Error::config(field, reason), None);
    match err.value(py).setattr("line", e.line) {
        Ok(()) => err,
        Err(other) => other,
    }
}

/// The table `t` as a dict, in the text's order.
pub fn table<'py>(py: Python<'py>, t: &Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for entry in &t.entries {
        d.set_item(&entry.key, value(py, &entry.value)?)?;
    }
    Ok(d)
}

// Depth is bounded by the reader's limit (MAX_DEPTH), so recursion is shallow.
fn value<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Integer(n) => n.into_pyobject(py)?.into_any(),
        Value::BigInteger { digits, radix } => py.get_type::<PyInt>().call1((digits, *radix))?,
        Value::Float(x) => x.into_pyobject(py)?.into_any(),
        Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(value(py, &item.value)?)?;
            }
            list.into_any()
        }
        Value::Table(t) => table(py, t)?.into_any(),
    })
}

/// The TOML document `text` as a dict; ConfigError where it is not TOML,
/// breaks a limit, or holds a date-time.
pub fn loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    let doc = py
        .detach(|| toml_text::parse(text))
        .map_err(|e| error(py, &e, true))?;
    table(py, &doc)
}

/// The one TOML value `text` (what may follow `key =` on one line), or
/// `None` where it is not TOML; ConfigError where it breaks a limit or
/// holds a date-time (`field` the path inside the value: `` or `[0]`;
/// `reason` without a line, the text being one line).
pub fn value_of<'py>(py: Python<'py>, text: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    match py.detach(|| toml_text::parse_value(text)) {
        Ok(v) => value(py, &v).map(Some),
        Err(e) if matches!(e.kind, toml_text::ErrorKind::Syntax(_)) => Ok(None),
        Err(e) => Err(error(py, &e, false)),
    }
}

/// The line of the key at `path` in `text`, or of the nearest enclosing key
/// or element written there; `None` where there is none or `text` is not TOML.
pub fn line(py: Python<'_>, text: &str, path: &str) -> Option<usize> {
    py.detach(|| toml_text::parse(text).ok()?.line(path))
}

/// The ConfigError of a configuration's text `source` read with an error
/// ([`crate::config::Config::from_toml_located`]): a key's reason followed
/// by `(source, line N)`, the text's own error after `source: `; `line` set.
pub fn located(py: Python<'_>, e: crate::config::Located, source: &str) -> PyErr {
    let error = match e.error {
        crate::Error::Config { field, message } if field == "toml" => {
            crate::Error::config(field, format!("{source}: {message}"))
        }
        crate::Error::Config { field, message } => match e.line {
            Some(line) => crate::Error::config(field, format!("{message} ({source}, line {line})")),
            None => crate::Error::config(field, message),
        },
        other => other,
    };
    let err = super::errors::to_pyerr(py, &error, None);
    match err.value(py).setattr("line", e.line) {
        Ok(()) => err,
        Err(other) => other,
    }
}
