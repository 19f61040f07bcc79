//! A configuration handed over as Python objects: dicts, lists, tuples,
//! numbers, strings, bools and numpy arrays and scalars become the tree the
//! core's one reader takes ([`crate::config::Config::from_content`]), NaN and
//! the infinities kept, so that the core's checks name a non-finite key.

use crate::error::Error;
use crate::schema::Content;
use crate::toml_text::MAX_DEPTH;
use numpy::PyUntypedArray;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// `obj` as a configuration's tree; an error names the key (`plant.q0[1]`)
/// of a value no configuration holds.
pub fn content_of(obj: &Bound<'_, PyAny>) -> Result<Content, Error> {
    value(obj, &mut String::new(), 0)
}

/// The dotted path `path` as an error's field (`config` for the top).
fn at(path: &str) -> String {
    if path.is_empty() {
        "config".to_string()
    } else {
        path.to_string()
    }
}

/// `s` as UTF-8, or the error the command line gives for a string no UTF-8
/// text can hold (a lone surrogate: a file name's byte that is not UTF-8).
fn text(s: &Bound<'_, PyString>, path: &str) -> Result<String, Error> {
    if let Ok(t) = s.to_str() {
        return Ok(t.to_string());
    }
    let bad = || -> PyResult<String> {
        let e = match s.call_method1("encode", ("utf-8",)) {
            Ok(_) => return Ok("not UTF-8 text".into()),
            Err(e) => e,
        };
        let v = e.value(s.py());
        let start: usize = v.getattr("start")?.extract()?;
        let end: usize = v.getattr("end")?.extract()?;
        let slice = pyo3::types::PySlice::new(s.py(), start as isize, end as isize, 1);
        let part = s.get_item(slice)?.repr()?.to_string();
        Ok(format!("not UTF-8 text: {part} at character {start}"))
    };
    Err(Error::config(
        at(path),
        bad().unwrap_or_else(|_| "not UTF-8 text".into()),
    ))
}

// Depth is bounded by MAX_DEPTH (a list holding itself stops there).
fn value(obj: &Bound<'_, PyAny>, path: &mut String, depth: usize) -> Result<Content, Error> {
    if let Ok(x) = obj.cast::<PyFloat>() {
        return Ok(Content::F64(x.value()));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Content::Bool(obj.is_truthy().unwrap_or(false)));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(integer(obj));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return text(s, path).map(Content::Str);
    }
    if obj.is_none() {
        return Ok(Content::Unit);
    }
    if depth >= MAX_DEPTH {
        return Err(Error::config(
            at(path),
            format!("nested more than {MAX_DEPTH} deep"),
        ));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut entries = Vec::with_capacity(d.len());
        for (k, v) in d.iter() {
            let Ok(key) = k.cast::<PyString>() else {
                return Err(Error::config(
                    at(path),
                    format!("expected string keys, got {}", super::shown(&k)),
                ));
            };
            let len = path.len();
            if !path.is_empty() {
                path.push('.');
            }
            let key = text(key, &format!("{path}{}", key.to_string_lossy()))?;
            path.push_str(&key);
            let item = value(&v, path, depth + 1)?;
            path.truncate(len);
            entries.push((key, item));
        }
        return Ok(Content::Map(entries));
    }
    let items = if let Ok(l) = obj.cast::<PyList>() {
        Some(l.iter().collect::<Vec<_>>())
    } else if let Ok(t) = obj.cast::<PyTuple>() {
        Some(t.iter().collect::<Vec<_>>())
    } else {
        None
    };
    if let Some(items) = items {
        let mut out = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            out.push(value(item, path, depth + 1)?);
            path.truncate(len);
        }
        return Ok(Content::Seq(out));
    }
    // numpy arrays and scalars, which users assign all the time: as the
    // lists and numbers they hold
    let numpy = if obj.cast::<PyUntypedArray>().is_ok() {
        obj.call_method0("tolist").ok()
    } else if obj.hasattr("dtype").unwrap_or(false) && obj.hasattr("item").unwrap_or(false) {
        obj.call_method0("item").ok()
    } else {
        None
    };
    if let Some(plain) = numpy {
        return value(&plain, path, depth + 1);
    }
    Err(Error::config(
        at(path),
        format!(
            "expected a number, a string or a list, got {} ({})",
            super::shown(obj),
            super::type_name(obj)
        ),
    ))
}

/// A Python int: of 64 bits as it is, a longer one as its order of magnitude.
fn integer(obj: &Bound<'_, PyAny>) -> Content {
    if let Ok(v) = obj.extract::<i64>() {
        return Content::I64(v);
    }
    if let Ok(v) = obj.extract::<u64>() {
        return Content::U64(v);
    }
    let negative = obj.lt(0).unwrap_or(false);
    // floor(log10(|v|)), as Python computes it for any length
    let exponent = obj
        .py()
        .import("math")
        .and_then(|m| {
            let a = obj.call_method0("__abs__")?;
            m.call_method1("log10", (a,))?.extract::<f64>()
        })
        .map(|x| x.floor() as usize)
        .unwrap_or(0);
    Content::Big { negative, exponent }
}
