//! The recorder: signals of a run in preallocated row-major columns, only
//! those a run was asked to record.

use crate::error::{Error, Result};

/// The signals a record can hold besides `t`, which it always holds; their
/// names are those of the Python `Result`.
pub const SIGNAL_NAMES: [&str; 16] = [
    "q",
    "qdot",
    "qddot",
    "tau",
    "lam",
    "e_lam",
    "e_lam_int",
    "lam_sensed",
    "desired",
    "e",
    "s",
    "c_hat",
    "V",
    "residual",
    "delta",
    "nu",
];

/// One signal of [`SIGNAL_NAMES`], by position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Signal {
    Q,
    Qdot,
    Qddot,
    Tau,
    Lam,
    ELam,
    ELamInt,
    LamSensed,
    Desired,
    E,
    S,
    CHat,
    V,
    Residual,
    Delta,
    Nu,
}

/// A set of signals to record. Default: all of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Signals(u32);

impl Default for Signals {
    fn default() -> Self {
        Signals::ALL
    }
}

impl Signals {
    /// Every signal.
    pub const ALL: Signals = Signals((1 << SIGNAL_NAMES.len()) - 1);

    /// The set named by `names` (each one of [`SIGNAL_NAMES`]; `t` is
    /// accepted and always recorded). Errors name the key `signals`.
    pub fn parse<S: AsRef<str>>(names: &[S]) -> Result<Self> {
        let mut bits = 0;
        for (i, name) in names.iter().enumerate() {
            let name = name.as_ref();
            if name == "t" {
                continue;
            }
            match SIGNAL_NAMES.iter().position(|&n| n == name) {
                Some(k) => bits |= 1 << k,
                None => {
                    return Err(Error::config(
                        format!("signals[{i}]"),
                        format!(
                            "{name:?} is not a signal; the signals are t, {}",
                            SIGNAL_NAMES.join(", ")
                        ),
                    ))
                }
            }
        }
        Ok(Signals(bits))
    }

    /// Whether `s` is in the set.
    #[inline(always)]
    pub fn has(self, s: Signal) -> bool {
        self.0 & (1 << s as u32) != 0
    }

    /// The names in the set, in the order of [`SIGNAL_NAMES`].
    pub fn names(self) -> Vec<&'static str> {
        SIGNAL_NAMES
            .iter()
            .enumerate()
            .filter(|(k, _)| self.0 & (1 << k) != 0)
            .map(|(_, &n)| n)
            .collect()
    }

    /// Numbers per row of each signal for plants of these sizes, in the order
    /// of [`SIGNAL_NAMES`].
    fn widths(n: usize, m: usize, r: usize, c: usize) -> [usize; 16] {
        [n, n, n, m, c, c, c, c, r, r, r, 5, 1, 1, 1, 1]
    }
}

/// One signal's column taken out of a record: `(name, data, width)`.
pub type Column = (&'static str, Vec<f64>, usize);

/// One recorded instant.
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    /// Time (s).
    pub t: f64,
    /// `q` (N).
    pub q: &'a [f64],
    /// `q'` (N).
    pub qdot: &'a [f64],
    /// `q''` (N), from (1) with the recorded torque and force.
    pub qddot: &'a [f64],
    /// Torques `tau` (M).
    pub tau: &'a [f64],
    /// Constraint force multiplier `lambda` (C), exact from (1).
    pub lam: &'a [f64],
    /// `lambda - lambda_d` (C).
    pub e_lam: &'a [f64],
    /// `int e_lambda dt` (C), the force controller's integral.
    pub e_lam_int: &'a [f64],
    /// The force the controller read (C).
    pub lam_sensed: &'a [f64],
    /// Desired output `y_d` (R).
    pub desired: &'a [f64],
    /// Tracking error `e` (R).
    pub e: &'a [f64],
    /// Filtered error `s` (R).
    pub s: &'a [f64],
    /// Estimates `c_hat` (5).
    pub c_hat: &'a [f64],
    /// Lyapunov function (10) or (18).
    pub v: f64,
    /// Constraint residual `|h(q)| + |J q'|` or `|J q'|`.
    pub residual: f64,
    /// `delta(t)`.
    pub delta: f64,
    /// The rate `nu` of Theorems 1 and 2 at this instant.
    pub nu: f64,
}

/// The recorded signals of one run. Matrix signals are row-major with the
/// widths given by `n`, `m`, `r`, `c`; a signal not in `signals` stays empty.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
    /// The signals recorded (`t` always is).
    pub signals: Signals,
    /// Number of generalized coordinates.
    pub n: usize,
    /// Number of inputs.
    pub m: usize,
    /// Number of reduced (tracked) coordinates.
    pub r: usize,
    /// Number of constraints.
    pub c: usize,
    /// Time (s).
    pub t: Vec<f64>,
    /// `q`, rows of `n`.
    pub q: Vec<f64>,
    /// `q'`, rows of `n`.
    pub qdot: Vec<f64>,
    /// `q''`, rows of `n`.
    pub qddot: Vec<f64>,
    /// `tau`, rows of `m`.
    pub tau: Vec<f64>,
    /// `lambda`, rows of `c`.
    pub lam: Vec<f64>,
    /// `lambda - lambda_d`, rows of `c`.
    pub e_lam: Vec<f64>,
    /// `int e_lambda dt`, rows of `c`.
    pub e_lam_int: Vec<f64>,
    /// The force the controller read, rows of `c`.
    pub lam_sensed: Vec<f64>,
    /// `y_d`, rows of `r`.
    pub desired: Vec<f64>,
    /// `e`, rows of `r`.
    pub e: Vec<f64>,
    /// `s`, rows of `r`.
    pub s: Vec<f64>,
    /// `c_hat`, rows of 5.
    pub c_hat: Vec<f64>,
    /// `V`.
    pub v: Vec<f64>,
    /// Constraint residual.
    pub residual: Vec<f64>,
    /// `delta(t)`.
    pub delta: Vec<f64>,
    /// `lambda_min(W^T K W) / lambda_max(W^T D W)`.
    pub nu: Vec<f64>,
}

impl Record {
    /// An empty record of `signals` for the given sizes with room for `rows` rows.
    pub fn with_capacity(
        n: usize,
        m: usize,
        r: usize,
        c: usize,
        signals: Signals,
        rows: usize,
    ) -> Self {
        let mut rec = Record {
            signals,
            n,
            m,
            r,
            c,
            ..Record::default()
        };
        rec.reserve_rows(rows as u64);
        rec
    }

    /// The columns in the order of [`SIGNAL_NAMES`].
    fn columns_mut(&mut self) -> [&mut Vec<f64>; 16] {
        [
            &mut self.q,
            &mut self.qdot,
            &mut self.qddot,
            &mut self.tau,
            &mut self.lam,
            &mut self.e_lam,
            &mut self.e_lam_int,
            &mut self.lam_sensed,
            &mut self.desired,
            &mut self.e,
            &mut self.s,
            &mut self.c_hat,
            &mut self.v,
            &mut self.residual,
            &mut self.delta,
            &mut self.nu,
        ]
    }

    /// Appends one row: `t` and the signals of the record's set.
    #[inline(always)]
    pub fn push(&mut self, row: Row<'_>) {
        // One test per signal, written out: a loop over `columns_mut` costs
        // more than the copies themselves for the short rows of the paper's plants.
        let on = self.signals;
        let put = |s: Signal, col: &mut Vec<f64>, x: &[f64]| {
            if on.has(s) {
                col.extend_from_slice(x);
            }
        };
        self.t.push(row.t);
        put(Signal::Q, &mut self.q, row.q);
        put(Signal::Qdot, &mut self.qdot, row.qdot);
        put(Signal::Qddot, &mut self.qddot, row.qddot);
        put(Signal::Tau, &mut self.tau, row.tau);
        put(Signal::Lam, &mut self.lam, row.lam);
        put(Signal::ELam, &mut self.e_lam, row.e_lam);
        put(Signal::ELamInt, &mut self.e_lam_int, row.e_lam_int);
        put(Signal::LamSensed, &mut self.lam_sensed, row.lam_sensed);
        put(Signal::Desired, &mut self.desired, row.desired);
        put(Signal::E, &mut self.e, row.e);
        put(Signal::S, &mut self.s, row.s);
        put(Signal::CHat, &mut self.c_hat, row.c_hat);
        put(Signal::V, &mut self.v, std::slice::from_ref(&row.v));
        put(
            Signal::Residual,
            &mut self.residual,
            std::slice::from_ref(&row.residual),
        );
        put(
            Signal::Delta,
            &mut self.delta,
            std::slice::from_ref(&row.delta),
        );
        put(Signal::Nu, &mut self.nu, std::slice::from_ref(&row.nu));
    }

    /// Bytes one row of `signals` takes for plants of these sizes.
    pub fn row_bytes(n: usize, m: usize, r: usize, c: usize, signals: Signals) -> usize {
        let widths = Signals::widths(n, m, r, c);
        8 * (1
            + (0..widths.len())
                .filter(|k| signals.0 & (1 << k) != 0)
                .map(|k| widths[k])
                .sum::<usize>())
    }

    /// Makes room for `rows` more rows.
    pub fn reserve_rows(&mut self, rows: u64) {
        let rows = rows as usize;
        let widths = Signals::widths(self.n, self.m, self.r, self.c);
        let bits = self.signals.0;
        self.t.reserve(rows);
        for (k, col) in self.columns_mut().into_iter().enumerate() {
            if bits & (1 << k) != 0 {
                col.reserve(rows * widths[k]);
            }
        }
    }

    /// The record taken apart: `t`, then `(name, data, width)` of each
    /// recorded signal in the order of [`SIGNAL_NAMES`], `width` 0 for a
    /// signal of one number a row (data row-major, `len() * width` long).
    pub fn into_columns(mut self) -> (Vec<f64>, Vec<Column>) {
        let widths = Signals::widths(self.n, self.m, self.r, self.c);
        let bits = self.signals.0;
        let t = std::mem::take(&mut self.t);
        let columns = self
            .columns_mut()
            .into_iter()
            .enumerate()
            .filter(|(k, _)| bits & (1 << k) != 0)
            .map(|(k, col)| {
                // V, residual, delta and nu come last, one number a row.
                let width = if k >= Signal::V as usize {
                    0
                } else {
                    widths[k]
                };
                (SIGNAL_NAMES[k], std::mem::take(col), width)
            })
            .collect();
        (t, columns)
    }

    /// Drops the rows after the first `rows`: a step that fails after its
    /// row was pushed takes the row back.
    pub fn truncate(&mut self, rows: usize) {
        let widths = Signals::widths(self.n, self.m, self.r, self.c);
        self.t.truncate(rows);
        for (k, col) in self.columns_mut().into_iter().enumerate() {
            col.truncate(rows * widths[k]);
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_chosen_signals_are_kept() {
        let signals = Signals::parse(&["t", "q", "V"]).unwrap();
        assert_eq!(signals.names(), ["q", "V"]);
        assert_eq!(Record::row_bytes(2, 2, 1, 1, signals), 8 * (1 + 2 + 1));
        assert_eq!(Record::row_bytes(2, 2, 1, 1, Signals::ALL), 8 * 25);
        let mut rec = Record::with_capacity(2, 2, 1, 1, signals, 4);
        let (two, one, five) = ([1.0, 2.0], [3.0], [0.5; 5]);
        rec.push(Row {
            t: 0.1,
            q: &two,
            qdot: &two,
            qddot: &two,
            tau: &two,
            lam: &one,
            e_lam: &one,
            e_lam_int: &one,
            lam_sensed: &one,
            desired: &one,
            e: &one,
            s: &one,
            c_hat: &five,
            v: 7.0,
            residual: 8.0,
            delta: 9.0,
            nu: 10.0,
        });
        assert_eq!(
            (rec.t.as_slice(), rec.q.as_slice()),
            (&[0.1][..], &[1.0, 2.0][..])
        );
        assert_eq!(rec.v, [7.0]);
        assert!(rec.qdot.is_empty() && rec.c_hat.is_empty() && rec.nu.is_empty());
        let (t, columns) = rec.into_columns();
        assert_eq!(t, [0.1]);
        assert_eq!(columns, [("q", vec![1.0, 2.0], 2), ("V", vec![7.0], 0)]);
        let err = Signals::parse(&["q", "torque"]).unwrap_err().to_string();
        assert!(
            err.contains("signals[1]") && err.contains("\"torque\""),
            "{err}"
        );
    }
}
