//! The recorder: signals of a run in preallocated row-major columns.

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
/// widths given by `n`, `m`, `r`, `c`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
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
    /// An empty record for the given sizes with room for `rows` rows.
    pub fn with_capacity(n: usize, m: usize, r: usize, c: usize, rows: usize) -> Self {
        let mut rec = Record {
            n,
            m,
            r,
            c,
            ..Record::default()
        };
        rec.reserve_rows(rows as u64);
        rec
    }

    /// Appends one row.
    pub fn push(&mut self, row: Row<'_>) {
        self.t.push(row.t);
        self.q.extend_from_slice(row.q);
        self.qdot.extend_from_slice(row.qdot);
        self.qddot.extend_from_slice(row.qddot);
        self.tau.extend_from_slice(row.tau);
        self.lam.extend_from_slice(row.lam);
        self.e_lam.extend_from_slice(row.e_lam);
        self.e_lam_int.extend_from_slice(row.e_lam_int);
        self.lam_sensed.extend_from_slice(row.lam_sensed);
        self.desired.extend_from_slice(row.desired);
        self.e.extend_from_slice(row.e);
        self.s.extend_from_slice(row.s);
        self.c_hat.extend_from_slice(row.c_hat);
        self.v.push(row.v);
        self.residual.push(row.residual);
        self.delta.push(row.delta);
        self.nu.push(row.nu);
    }

    /// Bytes one row takes for plants of these sizes.
    pub fn row_bytes(n: usize, m: usize, r: usize, c: usize) -> usize {
        8 * (5 + 3 * n + m + 4 * c + 3 * r + 5)
    }

    /// Makes room for `rows` more rows.
    pub fn reserve_rows(&mut self, rows: u64) {
        let rows = rows as usize;
        let (n, m, r, c) = (self.n, self.m, self.r, self.c);
        self.t.reserve(rows);
        self.q.reserve(rows * n);
        self.qdot.reserve(rows * n);
        self.qddot.reserve(rows * n);
        self.tau.reserve(rows * m);
        self.lam.reserve(rows * c);
        self.e_lam.reserve(rows * c);
        self.e_lam_int.reserve(rows * c);
        self.lam_sensed.reserve(rows * c);
        self.desired.reserve(rows * r);
        self.e.reserve(rows * r);
        self.s.reserve(rows * r);
        self.c_hat.reserve(rows * 5);
        self.v.reserve(rows);
        self.residual.reserve(rows);
        self.delta.reserve(rows);
        self.nu.reserve(rows);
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
