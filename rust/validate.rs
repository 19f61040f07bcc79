//! Checks of the numbers a configuration gives, at the boundary: each
//! returns the value, or an error naming the key it was read from.

use crate::error::{Error, Num, Result};
use crate::linalg::sym_eigenvalues;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1, U5};

/// `x` rounded to an integer >= 1, or an error when `x` is not one to 1e-9.
pub fn whole(x: f64, field: &str, what: &str) -> Result<u64> {
    let n = x.round();
    if !(n >= 1.0 && (x - n).abs() <= 1e-9 * n && n < 1e15) {
        return Err(Error::config(
            field,
            format!("must be {what} (ratio {})", Num(x)),
        ));
    }
    Ok(n as u64)
}

/// `x` if finite; errors name `field`.
pub fn finite(x: f64, field: &str) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::config(field, format!("{}: must be finite", Num(x))))
    }
}

/// `x` if finite and > 0.
pub fn positive(x: f64, field: &str) -> Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(Error::config(
            field,
            format!("{}: must be finite and > 0", Num(x)),
        ))
    }
}

/// Whether `v` has `n` entries, each finite: errors name `field` (`field[i]`
/// for an entry), and `mismatch` says what a slice of another length should
/// hold.
pub fn entries(v: &[f64], n: usize, field: &str, mismatch: impl FnOnce() -> String) -> Result<()> {
    if v.len() != n {
        return Err(Error::config(field, mismatch()));
    }
    for (i, &x) in v.iter().enumerate() {
        finite(x, &format!("{field}[{i}]"))?;
    }
    Ok(())
}

/// A vector of exactly `k` finite entries.
pub fn vector<K: Dim>(k: K, v: &[f64], field: &str) -> Result<OVector<f64, K>>
where
    DefaultAllocator: Allocator<K>,
{
    let want = k.value();
    entries(v, want, field, || {
        format!("has {} entries, needs {want}", v.len())
    })?;
    Ok(OVector::from_column_slice_generic(k, U1, v))
}

/// Five finite entries (the bounds `c1..c5` and their adaptive gains).
pub fn array5(v: &[f64], field: &str) -> Result<[f64; 5]> {
    Ok(vector(U5, v, field)?.into())
}

/// A `k x k` matrix from rows.
pub fn matrix<K: Dim>(k: K, rows: &[Vec<f64>], field: &str) -> Result<OMatrix<f64, K, K>>
where
    DefaultAllocator: Allocator<K, K>,
{
    let n = k.value();
    if rows.len() != n || rows.iter().any(|r| r.len() != n) {
        return Err(Error::config(field, format!("must be {n} x {n}")));
    }
    let mut m = OMatrix::<f64, K, K>::zeros_generic(k, k);
    for (i, row) in rows.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            m[(i, j)] = finite(x, &format!("{field}[{i}][{j}]"))?;
        }
    }
    Ok(m)
}

/// Checks that the symmetric part of `m` is positive definite.
pub fn positive_definite<K: Dim>(m: &OMatrix<f64, K, K>, field: &str) -> Result<()>
where
    DefaultAllocator: Allocator<K, K> + Allocator<K>,
{
    let eig = sym_eigenvalues(&(0.5 * (m + m.transpose())));
    if eig[0] > 0.0 {
        Ok(())
    } else {
        Err(Error::config(
            field,
            format!("not positive definite (eigenvalue {})", Num(eig[0])),
        ))
    }
}

/// The most steps (or substeps) a run may take, as [`whole`] has it.
pub const MAX_COUNT: f64 = 1e15;

/// How many `step`s of `(step key, s)` fit in `(span key, s)`, both
/// positive and finite, when that count is from 1 to [`MAX_COUNT`]; else an
/// error naming what is at fault: the step when it is longer than the span,
/// the span when it is shorter than one step, and, for too many steps,
/// whichever of the two lies further from 1 s (the message names both).
pub fn count(span: (&str, f64), step: (&str, f64), what: &str) -> Result<f64> {
    let ratio = span.1 / step.1;
    if (0.5..MAX_COUNT).contains(&ratio) {
        return Ok(ratio);
    }
    let both = format!(
        "{} = {} s, {} = {} s",
        span.0,
        Num(span.1),
        step.0,
        Num(step.1)
    );
    if ratio < 0.5 {
        // the one of the two further from 1 s (in the log) is the odd one
        let (field, why) = if span.1.ln().abs() > step.1.ln().abs() {
            (span.0, format!("shorter than one step of {}", step.0))
        } else {
            (step.0, format!("longer than {}", span.0))
        };
        let value = if field == span.0 { span.1 } else { step.1 };
        return Err(Error::config(
            field,
            format!("{} s: {why} ({both})", Num(value)),
        ));
    }
    let shown = if ratio.is_finite() {
        // three digits: the count's size is what matters
        Num(format!("{ratio:.3e}").parse().unwrap_or(ratio)).to_string()
    } else {
        "more than 1e308".to_string()
    };
    let (field, value) = if span.1.ln().abs() > step.1.ln().abs() {
        span
    } else {
        step
    };
    Err(Error::config(
        field,
        format!(
            "{} s: {} / {} = {} {what}, more than the 1e15 a run may take ({both})",
            Num(value),
            span.0,
            step.0,
            shown
        ),
    ))
}
