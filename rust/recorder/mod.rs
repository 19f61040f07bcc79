//! The recorder: signals of a run in preallocated row-major columns, only
//! those a run was asked to record.

mod block;
mod signal;

#[cfg(test)]
use block::HUGE_PAGE;

use crate::error::{Error, Result};
use block::Block;
pub use signal::{signal_schemas, Row, Signal, SignalSchema, Width, SIGNAL_COUNT, SIGNAL_NAMES};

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
    /// accepted and always recorded), each at most once. Errors name the
    /// key `signals`.
    pub fn parse<S: AsRef<str>>(names: &[S]) -> Result<Self> {
        let mut bits = 0;
        for (i, name) in names.iter().enumerate() {
            let name = name.as_ref();
            if let Some(first) = names[..i].iter().position(|n| n.as_ref() == name) {
                return Err(Error::config(
                    format!("signals[{i}]"),
                    format!("{name:?} is listed twice (also signals[{first}])"),
                ));
            }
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

    /// The set of `signals`.
    pub const fn of(signals: &[Signal]) -> Self {
        let mut bits = 0;
        let mut i = 0;
        while i < signals.len() {
            bits |= 1 << signals[i] as u32;
            i += 1;
        }
        Signals(bits)
    }

    /// Whether the set holds any signal of `other`.
    #[inline(always)]
    pub fn meets(self, other: Signals) -> bool {
        self.0 & other.0 != 0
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
    fn widths(n: usize, m: usize, r: usize, c: usize) -> [usize; SIGNAL_COUNT] {
        Signal::ALL.map(|s| s.width().of(n, m, r, c))
    }
}

/// A joint of a run that left its limits (a URDF `<limit>`): where it
/// first did, and how far it went. A record carries one per joint that
/// crossed, whatever signals it holds, and keeps them when the run fails
/// later.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitCrossing {
    /// The joint's name (shared: a copy of the crossing allocates nothing).
    pub joint: std::sync::Arc<str>,
    /// Its index in `q`.
    pub index: usize,
    /// Its lower and upper limits (rad or m).
    pub lower: f64,
    /// See `lower`.
    pub upper: f64,
    /// The first instant (s) the joint was beyond a limit, and its value
    /// there (rad or m).
    pub t: f64,
    /// See `t`.
    pub value: f64,
    /// The value farthest beyond the limits over the run's steps (rad or m),
    /// and its instant (s).
    pub worst: f64,
    /// See `worst`.
    pub t_worst: f64,
}

impl LimitCrossing {
    /// How far `value` lies beyond the limits (rad or m; 0 within them).
    pub fn excess(&self, value: f64) -> f64 {
        (self.lower - value).max(value - self.upper).max(0.0)
    }
}

/// The first instant of a run at which the loop's feedback made the step too
/// coarse: `h lambda_max(K_W + G I, D_W)` (the largest generalized
/// eigenvalue, `K_W = W^T K W` or `K_z`, `G` the robust term's gain) above
/// the stability limit of what integrates the loop over `h` (docs/theory.md,
/// "The stiffness ratio"), and what the run's later steps needed: the
/// largest ratio and the advice (`stable_step`, `delta_floor`) that holds at
/// every state the run reached up to its last step. The advice is over those
/// states only: a run at another step, or with another floor, reaches other
/// states. A record carries it whatever signals it holds, and keeps it when
/// the run fails later. Two are equal when every field is the same bit for
/// bit (a `delta_floor` of NaN equals itself).
#[derive(Clone, Copy, Debug)]
pub struct StiffnessCrossing {
    /// The instant (s): the start of the step whose ratio crossed the limit.
    pub t: f64,
    /// `h lambda_max(K_W + G I, D_W)` there (dimensionless).
    pub ratio: f64,
    /// The limit it crossed: 2.785 for RK4, 2 for both Euler methods and for
    /// the zero-order hold of sampled mode.
    pub limit: f64,
    /// What the limit is of: `"rk4"`, `"euler"`, `"semi-implicit-euler"`
    /// (continuous mode) or `"zero-order hold"` (sampled mode).
    pub method: &'static str,
    /// The step `h` the ratio is for (s): `dt` in continuous mode, the
    /// control period in sampled mode.
    pub step: f64,
    /// The largest step (s) at which the ratio at every state the run
    /// reached since the crossing would have been within the limit, with
    /// the robust term's gain at its bound over `s`, `P / delta(t)` (what a
    /// finer step's smaller `||s||` approaches): at most `h limit /
    /// worst_ratio`, and equal to it for a law without a robust term.
    pub stable_step: f64,
    /// The largest `h lambda_max(K_W, D_W)` at the states whose ratio
    /// crossed: the ratio of the linear feedback alone, without the robust
    /// term (dimensionless).
    pub feedback_ratio: f64,
    /// The least floor on `delta(t)` that holds the ratio within the limit
    /// at this step at every state the run reached whose ratio crossed, from
    /// `G <= P / delta` ([`crate::controller::ControlLaw::gain_numerator`]);
    /// NaN for a law without a robust term, or where the linear feedback
    /// alone crosses at one of them.
    pub delta_floor: f64,
    /// Whether `delta(t)` tends to 0 (no floor): the robust term's gain then
    /// grows without bound, and no step holds it for ever.
    pub unbounded: bool,
    /// The largest ratio over the run's steps (dimensionless), at least
    /// `ratio`, and its instant (s).
    pub worst_ratio: f64,
    /// See `worst_ratio`.
    pub worst_t: f64,
}

impl PartialEq for StiffnessCrossing {
    fn eq(&self, other: &Self) -> bool {
        let numbers = |c: &Self| {
            [
                c.t,
                c.ratio,
                c.limit,
                c.step,
                c.stable_step,
                c.feedback_ratio,
                c.delta_floor,
                c.worst_ratio,
                c.worst_t,
            ]
            .map(f64::to_bits)
        };
        numbers(self) == numbers(other)
            && self.method == other.method
            && self.unbounded == other.unbounded
    }
}

impl StiffnessCrossing {
    /// The crossing as a clause of an error message: "the step became too
    /// coarse for the loop's feedback at t = ... s (h lambda_max(K_W + G I,
    /// D_W) = ... beyond RK4's stability limit 2.785, ... at its largest, at
    /// t = ... s; a step of at most ... s is stable at the states the run
    /// reached)", the numbers with the digits that tell them apart.
    pub fn explained(&self) -> String {
        let (ratio, limit) = distinct(self.ratio, self.limit);
        let (stable, step) = distinct(self.stable_step, self.step);
        let name = match self.method {
            "rk4" => "RK4's",
            "euler" => "explicit Euler's",
            "semi-implicit-euler" => "semi-implicit Euler's",
            _ => "the zero-order hold's",
        };
        let largest = if self.worst_ratio > self.ratio {
            format!(
                ", {} at its largest, at t = {} s",
                distinct(self.worst_ratio, self.ratio).0,
                crate::error::Num(self.worst_t)
            )
        } else {
            String::new()
        };
        format!(
            "the step h = {step} s became too coarse for the loop's feedback at t = {} s \
             (h lambda_max(K_W + G I, D_W) = {ratio}, beyond {name} stability limit \
             {limit}{largest}; a step of at most {stable} s is stable at the states the run \
             reached)",
            crate::error::Num(self.t)
        )
    }
}

/// `x` with `p` significant digits, trailing zeros dropped; exponent form
/// outside [1e-4, 1e16).
fn significant(x: f64, p: usize) -> String {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() {
        return format!("{x}");
    }
    if !(1e-4..1e16).contains(&a) {
        let s = format!("{:.*e}", p - 1, x);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        return format!("{m}e{e}");
    }
    let magnitude = a.log10().floor() as i64;
    let decimals = (p as i64 - 1 - magnitude).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `x` and `y` with 4 significant digits, or more where 4 would print them
/// alike (a ratio just past its limit is not shown equal to it).
pub fn distinct(x: f64, y: f64) -> (String, String) {
    for p in 4..=17 {
        let (a, b) = (significant(x, p), significant(y, p));
        // Compared as numbers: `1e-4` and `0.0001` print one value.
        if a.parse::<f64>().ok() != b.parse::<f64>().ok() || x == y {
            return (a, b);
        }
    }
    (format!("{x}"), format!("{y}"))
}

/// The recorded signals of one run, in one [`Block`]: column after column,
/// each with room for `capacity` rows (matrix signals row-major, with the
/// widths given by `n`, `m`, `r`, `c`). A signal not in `signals` takes no
/// room and reads as empty.
pub struct Record {
    // The signals and the sizes the block is laid out for, fixed when the
    // record is made: `push` writes unchecked on their word.
    signals: Signals,
    n: usize,
    m: usize,
    r: usize,
    c: usize,
    rows: usize,
    capacity: usize,
    /// The first instant the step was too coarse for the loop's feedback, if
    /// any (whether or not `stiffness` is recorded).
    pub stiffness: Option<StiffnessCrossing>,
    /// The joints that left their limits, in the order they first did.
    pub limits: Vec<LimitCrossing>,
    /// Numbers a row of each signal, 0 for one not recorded.
    widths: [usize; SIGNAL_COUNT],
    /// Where each signal's column starts in `block`; `t`'s starts at 0.
    starts: [usize; SIGNAL_COUNT],
    block: Block,
    /// Whether a large block goes on huge pages (see [`Record::on_small_pages`]).
    huge_pages: bool,
}

impl Default for Record {
    /// A record of nothing, with no memory (what a finished run leaves behind).
    fn default() -> Self {
        Record {
            signals: Signals(0),
            n: 0,
            m: 0,
            r: 0,
            c: 0,
            rows: 0,
            capacity: 0,
            stiffness: None,
            limits: Vec::new(),
            widths: [0; SIGNAL_COUNT],
            starts: [0; SIGNAL_COUNT],
            block: Block::empty(),
            huge_pages: true,
        }
    }
}

impl Record {
    /// An empty record of `signals` for the given sizes with room for `rows`
    /// rows; [`Error::Memory`] when that room cannot be had.
    pub fn with_capacity(
        n: usize,
        m: usize,
        r: usize,
        c: usize,
        signals: Signals,
        rows: usize,
    ) -> Result<Self> {
        let mut widths = Signals::widths(n, m, r, c);
        for (k, w) in widths.iter_mut().enumerate() {
            if signals.0 & (1 << k) == 0 {
                *w = 0;
            }
        }
        let mut rec = Record {
            signals,
            n,
            m,
            r,
            c,
            rows: 0,
            capacity: 0,
            stiffness: None,
            limits: Vec::new(),
            widths,
            starts: [0; SIGNAL_COUNT],
            block: Block::empty(),
            huge_pages: true,
        };
        rec.relocate(rows)?;
        Ok(rec)
    }

    /// Keeps the record off huge pages from now on, for a run stepped against
    /// a clock: a huge page is zeroed (and, in a virtual machine, often
    /// backed by the host) all at once at its first write, one long stall of
    /// the step that writes it (docs/performance.md). Moves the rows there are; on
    /// [`Error::Memory`] the record stays as it was.
    pub fn on_small_pages(&mut self) -> Result<()> {
        if self.huge_pages {
            self.huge_pages = false;
            if let Err(e) = self.relocate(self.capacity) {
                self.huge_pages = true;
                return Err(e);
            }
        }
        Ok(())
    }

    /// Moves the rows into a new block with room for `capacity` rows (at
    /// least the rows there are). When the new block cannot be had, an
    /// [`Error::Memory`], and the record keeps its old block and rows.
    fn relocate(&mut self, capacity: usize) -> Result<()> {
        let capacity = capacity.max(self.rows);
        let mut starts = [0; SIGNAL_COUNT];
        // Each column starts a cache line (8 numbers) further from the
        // previous one's end: with a capacity of a power of two rows, the
        // columns' rows would otherwise lie a multiple of a large power of
        // two apart, all in the same cache sets.
        let overflow = Error::Memory {
            what: "the record",
            bytes: usize::MAX,
        };
        let mut end = capacity;
        for (start, &w) in starts.iter_mut().zip(&self.widths) {
            end = end.checked_add(8).ok_or(overflow.clone())?;
            *start = end;
            end = capacity
                .checked_mul(w)
                .and_then(|n| n.checked_add(end))
                .ok_or(overflow.clone())?;
        }
        let mut block = Block::new(end, self.huge_pages)?;
        block.write(0, self.t());
        for (k, &start) in starts.iter().enumerate() {
            let col = self.column(k);
            block.write(start, col);
        }
        self.block = block;
        self.starts = starts;
        self.capacity = capacity;
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn grow(&mut self) -> Result<()> {
        let doubled = self.capacity.checked_mul(2).ok_or(Error::Memory {
            what: "the record",
            bytes: usize::MAX,
        })?;
        self.relocate(doubled.max(16))
    }

    /// Signal `k`'s recorded numbers (empty when it is not recorded).
    fn column(&self, k: usize) -> &[f64] {
        // SAFETY: `push` has written the first `rows` rows of every column.
        unsafe { self.block.slice(self.starts[k], self.rows * self.widths[k]) }
    }

    /// The signals recorded (`t` always is).
    pub fn signals(&self) -> Signals {
        self.signals
    }

    /// The plant's sizes the record holds rows of: `(n, m, r, c)`, its
    /// generalized coordinates, inputs, tracked coordinates and constraints.
    pub fn sizes(&self) -> (usize, usize, usize, usize) {
        (self.n, self.m, self.r, self.c)
    }

    /// Time (s) of each row.
    pub fn t(&self) -> &[f64] {
        // SAFETY: as in `column`.
        unsafe { self.block.slice(0, self.rows) }
    }

    /// Signal `s`'s rows, row-major (empty when it is not recorded).
    pub fn get(&self, s: Signal) -> &[f64] {
        self.column(s as usize)
    }

    /// Appends one row: `t` and the signals of the record's set. A record
    /// full to its capacity grows (doubling); when the memory for that cannot
    /// be had, an [`Error::Memory`], and the record keeps the rows it has.
    ///
    /// # Panics
    /// If a slice of `row` is not as long as the record's sizes say (the
    /// loops build rows of their plant's sizes, so never there).
    #[inline(always)]
    pub fn push(&mut self, row: Row<'_>) -> Result<()> {
        if self.rows == self.capacity {
            self.grow()?;
        }
        let k = self.rows;
        let on = self.signals;
        // The row must have the record's sizes, or a short slice would leave
        // a gap in its column. Inlined into a loop, the slices' lengths are
        // constants and the comparisons fold away.
        if !row.has_sizes(self.n, self.m, self.r, self.c) {
            // by value: a reference would keep the row in memory on the hot path
            wrong_sizes(row, (self.n, self.m, self.r, self.c));
        }
        let (starts, block) = (&self.starts, &mut self.block);
        // SAFETY: `relocate` lays out `t`'s column as `capacity` numbers
        // from 0 and signal `s`'s as `capacity * widths[s]` from
        // `starts[s]`, all inside the block; `k < capacity` (grown above),
        // and a recorded signal's slice is `widths[s]` long (`has_sizes`,
        // with the sizes and signals `widths` was made from, private and
        // fixed since). One check a row, not one a signal, on the hot path.
        row.each(|s, x| {
            if on.has(s) {
                unsafe { block.write_unchecked(starts[s as usize] + k * x.len(), x) };
            }
        });
        unsafe { block.write_unchecked(k, &[row.t]) };
        self.rows = k + 1;
        Ok(())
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

    /// A copy with room for `extra` more rows; [`Error::Memory`] when that
    /// room cannot be had.
    pub fn copy_with_room(&self, extra: usize) -> Result<Record> {
        let mut rec = Record {
            rows: 0,
            capacity: 0,
            starts: [0; SIGNAL_COUNT],
            block: Block::empty(),
            limits: self.limits.clone(),
            ..*self
        };
        rec.relocate(self.rows.saturating_add(extra))?;
        for (k, &start) in rec.starts.iter().enumerate() {
            rec.block.write(start, self.column(k));
        }
        rec.block.write(0, self.t());
        rec.rows = self.rows;
        Ok(rec)
    }

    /// The recorded signals in the order of [`SIGNAL_NAMES`]: `(name, data,
    /// width)`, data row-major, `len()` rows of `width` numbers; `width` is
    /// `None` for the signals of one number a row (`V`, `residual`, `delta`,
    /// `nu`, `delta_bar`, `stiffness`), which have no second dimension.
    pub fn columns(&self) -> impl Iterator<Item = (&'static str, &[f64], Option<usize>)> {
        (0..SIGNAL_NAMES.len())
            .filter(|&k| self.signals.0 & (1 << k) != 0)
            .map(|k| {
                let width = (Signal::ALL[k].width() != Width::Scalar).then_some(self.widths[k]);
                (SIGNAL_NAMES[k], self.column(k), width)
            })
    }

    /// Drops the rows after the first `rows`: a step that fails after its
    /// row was pushed takes the row back.
    pub fn truncate(&mut self, rows: usize) {
        self.rows = self.rows.min(rows);
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// Whether no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }
}

#[cold]
#[inline(never)]
fn wrong_sizes(row: Row<'_>, record: (usize, usize, usize, usize)) -> ! {
    let mut lengths = Vec::new();
    row.each(|s, x| lengths.push(format!("{} {}", s.name(), x.len())));
    panic!(
        "a row of lengths {} in a record of sizes (n, m, r, c) = {record:?}",
        lengths.join(", ")
    )
}

/// Equal when they hold the same signals of the same sizes, row for row.
impl PartialEq for Record {
    fn eq(&self, other: &Self) -> bool {
        (self.signals, self.n, self.m, self.r, self.c)
            == (other.signals, other.n, other.m, other.r, other.c)
            && self.stiffness == other.stiffness
            && self.limits == other.limits
            && self.t() == other.t()
            && (0..SIGNAL_NAMES.len()).all(|k| self.column(k) == other.column(k))
    }
}

impl std::fmt::Debug for Record {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("Record");
        d.field("t", &self.t());
        for (name, data, _) in self.columns() {
            d.field(name, &data);
        }
        d.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ratio just past its limit, and a stable step just below the step, are
    /// printed with the digits that tell them apart.
    #[test]
    fn a_crossing_prints_its_numbers_apart() {
        assert_eq!(distinct(2.0000004, 2.0), ("2.0000004".into(), "2".into()));
        assert_eq!(
            distinct(3.5, 2.785293563405282),
            ("3.5".into(), "2.785".into())
        );
        assert_eq!(
            distinct(9.9996e-5, 1e-4),
            ("9.9996e-5".into(), "0.0001".into())
        );
        let c = StiffnessCrossing {
            t: 8.0974,
            ratio: 2.785408136,
            limit: 2.785293563405282,
            method: "rk4",
            step: 1e-4,
            stable_step: 1e-4 * 2.785293563405282 / 2.785408136,
            feedback_ratio: 1e-4,
            delta_floor: f64::NAN,
            unbounded: true,
            worst_ratio: 2.785408136,
            worst_t: 8.0974,
        };
        let text = c.explained();
        assert!(text.contains("at t = 8.0974 s"), "{text}");
        assert!(
            text.contains("= 2.7854, beyond RK4's stability limit 2.7853"),
            "{text}"
        );
        assert!(text.contains("at most 9.9996e-5 s"), "{text}");
        assert!(!text.contains("at its largest"), "{text}");
        assert_eq!(c, c, "NaN and all");
        let later = StiffnessCrossing {
            worst_ratio: 5.5,
            worst_t: 9.25,
            stable_step: 1e-4 * 2.785293563405282 / 5.5,
            ..c
        };
        let text = later.explained();
        assert!(
            text.contains("limit 2.7853, 5.5 at its largest, at t = 9.25 s"),
            "{text}"
        );
        assert!(
            text.contains("at most 5.064e-5 s is stable at the states"),
            "{text}"
        );
    }

    #[test]
    fn only_the_chosen_signals_are_kept() {
        let signals = Signals::parse(&["t", "q", "V"]).unwrap();
        assert_eq!(signals.names(), ["q", "V"]);
        assert_eq!(Record::row_bytes(2, 2, 1, 1, signals), 8 * (1 + 2 + 1));
        assert_eq!(Record::row_bytes(2, 2, 1, 1, Signals::ALL), 8 * 27);
        let mut rec = Record::with_capacity(2, 2, 1, 1, signals, 4).unwrap();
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
            delta_bar: 11.0,
            stiffness: 12.0,
        })
        .unwrap();
        assert_eq!((rec.t(), rec.get(Signal::Q)), (&[0.1][..], &[1.0, 2.0][..]));
        assert_eq!(rec.get(Signal::V), [7.0]);
        assert!([Signal::Qdot, Signal::CHat, Signal::Nu]
            .iter()
            .all(|&s| rec.get(s).is_empty()));
        let columns: Vec<_> = rec.columns().collect();
        assert_eq!(
            columns,
            [("q", &[1.0, 2.0][..], Some(2)), ("V", &[7.0][..], None)]
        );
        let err = Signals::parse(&["q", "tau", "q"]).unwrap_err().to_string();
        assert_eq!(err, "signals[2]: \"q\" is listed twice (also signals[0])");
        let err = Signals::parse(&["q", "torque"]).unwrap_err().to_string();
        assert!(
            err.contains("signals[1]") && err.contains("\"torque\""),
            "{err}"
        );
    }

    /// A row whose every signal holds `k` plus its position in the row.
    fn row_of(k: usize, buf: &mut [f64; 27]) -> Row<'_> {
        for (i, x) in buf.iter_mut().enumerate() {
            *x = (k * 100 + i) as f64;
        }
        let (q, rest) = buf.split_at(2);
        let (qdot, rest) = rest.split_at(2);
        let (qddot, rest) = rest.split_at(2);
        let (tau, rest) = rest.split_at(2);
        let (lam, rest) = rest.split_at(1);
        let (c_hat, rest) = rest.split_at(5);
        Row {
            t: k as f64,
            q,
            qdot,
            qddot,
            tau,
            lam,
            e_lam: &rest[0..1],
            e_lam_int: &rest[1..2],
            lam_sensed: &rest[2..3],
            desired: &rest[3..4],
            e: &rest[4..5],
            s: &rest[5..6],
            c_hat,
            v: rest[6],
            residual: rest[7],
            delta: rest[8],
            nu: rest[9],
            delta_bar: rest[10],
            stiffness: rest[11],
        }
    }

    #[test]
    fn rows_outlive_growth_copies_and_truncation() {
        let signals = Signals::parse(&["q", "lam", "c_hat", "nu"]).unwrap();
        let mut buf = [0.0; 27];
        let mut small = Record::with_capacity(2, 2, 1, 1, signals, 3).unwrap();
        // Enough rows to grow past a huge page.
        let rows = 2 * HUGE_PAGE / (8 * 9);
        let mut big = Record::with_capacity(2, 2, 1, 1, signals, rows).unwrap();
        for k in 0..rows {
            small.push(row_of(k, &mut buf)).unwrap();
            big.push(row_of(k, &mut buf)).unwrap();
        }
        assert_eq!(small, big);
        assert_eq!(small.len(), rows);
        for k in [0, 1, rows / 2, rows - 1] {
            let row = row_of(k, &mut buf);
            assert_eq!(big.t()[k], row.t);
            assert_eq!(&big.get(Signal::Q)[2 * k..2 * k + 2], row.q);
            assert_eq!(big.get(Signal::Lam)[k], row.lam[0]);
            assert_eq!(&big.get(Signal::CHat)[5 * k..5 * k + 5], row.c_hat);
            assert_eq!(big.get(Signal::Nu)[k], row.nu);
        }
        let mut copy = big.copy_with_room(1).unwrap();
        assert_eq!(copy, big);
        copy.push(row_of(rows, &mut buf)).unwrap();
        assert_ne!(copy, big);
        copy.truncate(rows);
        assert_eq!(copy, big);
        big.truncate(5);
        assert_eq!(big.len(), 5);
        assert_eq!(big.get(Signal::CHat).len(), 25);
        assert_ne!(big, small);
    }

    #[test]
    #[should_panic(
        expected = "a row of lengths q 1, qdot 2, qddot 2, tau 2, lam 1, e_lam 1, e_lam_int 1, lam_sensed 1, desired 1, e 1, s 1, c_hat 5, V 1, residual 1, delta 1, nu 1, delta_bar 1, stiffness 1 in a record of sizes (n, m, r, c) = (2, 2, 1, 1)"
    )]
    fn a_row_of_the_wrong_width_is_refused() {
        let mut buf = [0.0; 27];
        let mut rec = Record::with_capacity(2, 2, 1, 1, Signals::ALL, 4).unwrap();
        let mut row = row_of(0, &mut buf);
        row.q = &row.q[..1];
        rec.push(row).unwrap();
    }

    #[test]
    fn a_record_moved_to_small_pages_keeps_its_rows_and_stays_there() {
        let mut buf = [0.0; 27];
        let rows = HUGE_PAGE / 8; // of 25 numbers: a huge block
        let mut huge = Record::with_capacity(2, 2, 1, 1, Signals::ALL, rows).unwrap();
        let mut small = Record::with_capacity(2, 2, 1, 1, Signals::ALL, rows).unwrap();
        assert!(huge.block.is_huge() && small.block.is_huge());
        for k in 0..10 {
            huge.push(row_of(k, &mut buf)).unwrap();
            small.push(row_of(k, &mut buf)).unwrap();
        }
        small.on_small_pages().unwrap();
        assert!(!small.block.is_huge());
        assert_eq!(small, huge);
        // It grows, and is copied, on small pages too.
        for k in 10..rows + 10 {
            huge.push(row_of(k, &mut buf)).unwrap();
            small.push(row_of(k, &mut buf)).unwrap();
        }
        assert!(!small.block.is_huge() && !small.copy_with_room(1).unwrap().block.is_huge());
        assert_eq!(small, huge);
    }

    #[test]
    fn a_record_beyond_the_address_space_is_a_memory_error() {
        let err = Record::with_capacity(2, 2, 1, 1, Signals::ALL, usize::MAX / 8).unwrap_err();
        assert!(
            matches!(
                err,
                Error::Memory {
                    bytes: usize::MAX,
                    ..
                }
            ),
            "{err:?}"
        );
        let err = Record::with_capacity(2, 2, 1, 1, Signals::ALL, usize::MAX / 64).unwrap_err();
        assert!(matches!(err, Error::Memory { .. }), "{err:?}");
    }
}
