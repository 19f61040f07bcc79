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

/// `obj` as the tree of the value at the dotted key `key` (a live change's
/// `controller.rho`); an error names the key inside it (`controller.rho[0]`).
pub fn content_at(obj: &Bound<'_, PyAny>, key: &str) -> Result<Content, Error> {
    value(obj, &mut key.to_string(), 0)
}

/// A NaN or an infinity as an error's value shows it.
fn non_finite(x: f64) -> &'static str {
    if x.is_nan() {
        "NaN"
    } else if x > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

/// `c`, the tree at the dotted key `path`, as the JSON text Python's
/// `json.dumps(..., allow_nan=False)` writes for it (`", "` and `": "`
/// between items, floats as `repr` writes them, non-ASCII as `\u` escapes),
/// so that an export reads the same whichever side wrote it. JSON has no
/// NaN or infinity, and no configuration holds an integer beyond 64 bits:
/// either is an error naming its key.
pub fn json_text(c: &Content, path: &str) -> Result<String, Error> {
    let mut out = String::new();
    write_json(c, &mut path.to_string(), &mut out)?;
    Ok(out)
}

// Depth is bounded by MAX_DEPTH: the tree came from `content_of` or a reader.
fn write_json(c: &Content, path: &mut String, out: &mut String) -> Result<(), Error> {
    use std::fmt::Write as _;
    match c {
        Content::Unit => out.push_str("null"),
        Content::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Content::I64(v) => {
            let _ = write!(out, "{v}");
        }
        Content::U64(v) => {
            let _ = write!(out, "{v}");
        }
        Content::F64(x) if !x.is_finite() => {
            return Err(Error::config(
                at(path),
                format!("{}: must be finite", non_finite(*x)),
            ));
        }
        Content::F64(x) => out.push_str(&crate::schema::float(*x)),
        Content::Str(s) => json_string(s, out),
        Content::Big { .. } => {
            return Err(Error::config(
                at(path),
                format!(
                    "{}: an integer beyond 64 bits, which no key holds",
                    crate::schema::repr(c)
                ),
            ));
        }
        Content::Seq(items) => {
            let mut i = 0;
            joined(out, "[]", items, |item, out| {
                let len = path.len();
                let _ = write!(path, "[{i}]");
                i += 1;
                write_json(item, path, out)?;
                path.truncate(len);
                Ok(())
            })?;
        }
        Content::Map(entries) => joined(out, "{}", entries, |(k, v), out| {
            json_string(k, out);
            out.push_str(": ");
            let len = path.len();
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(k);
            write_json(v, path, out)?;
            path.truncate(len);
            Ok(())
        })?,
    }
    Ok(())
}

/// `items` written by `each` between the two characters of `brackets`,
/// `", "` between them (JSON's form in Python).
fn joined<'a, T: 'a>(
    out: &mut String,
    brackets: &str,
    items: impl IntoIterator<Item = &'a T>,
    mut each: impl FnMut(&'a T, &mut String) -> Result<(), Error>,
) -> Result<(), Error> {
    let (open, close) = brackets.split_at(1);
    out.push_str(open);
    for (i, item) in items.into_iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        each(item, out)?;
    }
    out.push_str(close);
    Ok(())
}

/// `s` as a JSON string the way Python's `json` module writes one by default
/// (`ensure_ascii`): what is not printable ASCII as `\uXXXX` (UTF-16 units).
fn json_string(s: &str, out: &mut String) {
    use std::fmt::Write as _;
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            ' '..='~' => out.push(ch),
            _ => {
                let mut units = [0u16; 2];
                for unit in ch.encode_utf16(&mut units) {
                    let _ = write!(out, "\\u{unit:04x}");
                }
            }
        }
    }
    out.push('"');
}

/// Refuses, naming its key, a value of the tree `c` that TOML cannot hold:
/// `None` (TOML has no null) and an integer beyond 64 bits.
pub fn toml_values(c: &Content, path: &mut String) -> Result<(), Error> {
    use std::fmt::Write as _;
    match c {
        Content::Unit => Err(Error::config(
            at(path),
            "expected a number, a string or a list, got None (NoneType)",
        )),
        Content::Big { .. } => Err(Error::config(
            at(path),
            format!(
                "{}: an integer beyond 64 bits, which TOML does not hold",
                crate::schema::repr(c)
            ),
        )),
        Content::Seq(items) => {
            for (i, item) in items.iter().enumerate() {
                let len = path.len();
                let _ = write!(path, "[{i}]");
                toml_values(item, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        Content::Map(entries) => {
            for (k, v) in entries {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                toml_values(v, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        _ => Ok(()),
    }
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
