//! The signals a run records, declared once in [`declare_signals!`]: their
//! names, row widths, units and docs. The [`Signal`] enum, [`SIGNAL_NAMES`],
//! the [`Row`] a loop hands the recorder, and the schema the Python layer
//! reads ([`signal_schemas`]) all come from that one list.

use serde::Serialize;

/// How many numbers one row of a signal holds, by the plant's sizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Width {
    /// `n`, one per generalized coordinate.
    Coordinates,
    /// `m`, one per input.
    Inputs,
    /// `n - l`, one per tracked (reduced) coordinate.
    Tracked,
    /// `l`, one per constraint.
    Constraints,
    /// 5, one per bound `c1..c5`.
    Bounds,
    /// One number, with no second dimension.
    Scalar,
}

impl Width {
    /// The numbers a row holds for a plant of `n` coordinates, `m` inputs,
    /// `r` tracked coordinates and `c` constraints.
    #[inline(always)]
    pub const fn of(self, n: usize, m: usize, r: usize, c: usize) -> usize {
        match self {
            Width::Coordinates => n,
            Width::Inputs => m,
            Width::Tracked => r,
            Width::Constraints => c,
            Width::Bounds => 5,
            Width::Scalar => 1,
        }
    }
}

/// One signal as the Python layer and the documentation read it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignalSchema {
    /// The name (a `Result` attribute, a file's column prefix).
    pub name: &'static str,
    /// Numbers per row.
    pub width: Width,
    /// The unit of its numbers.
    pub unit: &'static str,
    /// What it is.
    pub doc: String,
}

// A row's field: a slice for a signal of a row of numbers, a number for a scalar one.
macro_rules! row_field_type {
    ($a:lifetime, Scalar) => {
        f64
    };
    ($a:lifetime, $width:ident) => {
        &$a[f64]
    };
}

macro_rules! row_field_slice {
    ($value:expr, Scalar) => {
        std::slice::from_ref(&$value)
    };
    ($value:expr, $width:ident) => {
        $value
    };
}

/// Declares the signals, in the order records and files keep them: per
/// signal its doc, its [`Signal`] variant, its [`Row`] field, its name, its
/// [`Width`] and its unit.
macro_rules! declare_signals {
    (
        $(
            $(#[doc = $doc:literal])*
            $variant:ident, $field:ident, $name:literal, $width:ident, $unit:literal;
        )*
    ) => {
        /// One signal, by its position in the declaration.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Signal {
            $( $(#[doc = $doc])* $variant, )*
        }

        /// The names of the signals a record can hold besides `t`, which it
        /// always holds; they are those of the Python `Result`.
        pub const SIGNAL_NAMES: [&str; SIGNAL_COUNT] = [$($name),*];

        /// How many signals there are.
        pub const SIGNAL_COUNT: usize = [$($name),*].len();

        impl Signal {
            /// Every signal, in order.
            pub const ALL: [Signal; SIGNAL_COUNT] = [$(Signal::$variant),*];

            /// Its name.
            pub const fn name(self) -> &'static str {
                SIGNAL_NAMES[self as usize]
            }

            /// Numbers per row.
            pub const fn width(self) -> Width {
                match self {
                    $(Signal::$variant => Width::$width,)*
                }
            }

            /// The unit of its numbers.
            pub const fn unit(self) -> &'static str {
                match self {
                    $(Signal::$variant => $unit,)*
                }
            }

            /// What it is.
            pub fn doc(self) -> String {
                match self {
                    $(Signal::$variant => crate::schema::doc_text(&[$($doc),*]),)*
                }
            }
        }

        /// One recorded instant: `t` and every signal.
        #[derive(Clone, Copy, Debug)]
        pub struct Row<'a> {
            /// Time (s).
            pub t: f64,
            $( $(#[doc = $doc])* pub $field: row_field_type!('a, $width), )*
        }

        impl Row<'_> {
            /// Calls `f` with each signal and its numbers, in order; written
            /// out, so that a loop pushing rows inlines every call.
            #[inline(always)]
            pub fn each(&self, mut f: impl FnMut(Signal, &[f64])) {
                $( f(Signal::$variant, row_field_slice!(self.$field, $width)); )*
            }

            /// Whether every signal holds as many numbers as its width for
            /// these sizes. The sizes of the row itself are read off one
            /// signal of each width, so that, inlined into a loop whose slices
            /// have constant lengths, all but four comparisons fold away.
            #[inline(always)]
            pub fn has_sizes(&self, n: usize, m: usize, r: usize, c: usize) -> bool {
                let own = (self.q.len(), self.tau.len(), self.desired.len(), self.lam.len());
                let (n0, m0, r0, c0) = own;
                own == (n, m, r, c)
                    $( && row_field_slice!(self.$field, $width).len()
                        == Width::$width.of(n0, m0, r0, c0) )*
            }
        }
    };
}

declare_signals! {
    /// `q`, the generalized coordinates.
    Q, q, "q", Coordinates, "rad or m";
    /// `q'`.
    Qdot, qdot, "qdot", Coordinates, "rad/s or m/s";
    /// `q''` from (1) under the recorded torque and force.
    Qddot, qddot, "qddot", Coordinates, "rad/s^2 or m/s^2";
    /// The torque applied from this instant on.
    Tau, tau, "tau", Inputs, "N m or N";
    /// The constraint force multiplier `lambda`, exact from (1) under the
    /// recorded torque (its unit per plant: docs/conventions.md).
    Lam, lam, "lam", Constraints, "N, or N/m for the paper's arm";
    /// `e_lambda = lambda - lambda_d`.
    ELam, e_lam, "e_lam", Constraints, "as lam";
    /// The force controller's integral of `lam_sensed - lambda_d`.
    ELamInt, e_lam_int, "e_lam_int", Constraints, "lam's unit times s";
    /// The force the controller read: `lambda(t_k-)` in sampled mode, `lam`
    /// in continuous mode.
    LamSensed, lam_sensed, "lam_sensed", Constraints, "as lam";
    /// The desired output `y_d` of the tracked coordinates.
    Desired, desired, "desired", Tracked, "rad or m";
    /// The tracking error `e = y - y_d`.
    E, e, "e", Tracked, "rad or m";
    /// The filtered error `s = e' + rho e`.
    S, s, "s", Tracked, "rad/s or m/s";
    /// The bound estimates `c_hat_1..c_hat_5` (adaptive laws).
    CHat, c_hat, "c_hat", Bounds, "the units of c1..c5";
    /// The Lyapunov function: (10) for the robust laws and the baselines,
    /// (18) or its form with `c_tilde` for the adaptive laws.
    V, v, "V", Scalar, "J";
    /// The constraint residual `|h(q)| + |J q'|` (holonomic) or `|J q'|`.
    Residual, residual, "residual", Scalar, "h's unit plus J q''s (m^2 plus m^2/s on the paper's circle)";
    /// The law's `delta(t)`.
    Delta, delta, "delta", Scalar, "W";
    /// The rate `nu` of Theorems 1 and 2 (robust laws) or 3 and 4 (adaptive
    /// laws) at this instant.
    Nu, nu, "nu", Scalar, "1/s";
    /// `delta_bar(t)` of `V' <= -nu V + delta_bar` (NaN where unknown).
    DeltaBar, delta_bar, "delta_bar", Scalar, "W";
    /// The stiffness ratio `h lambda_max(K_W + G I, D_W)` of the loop's
    /// feedback (the linear gain and the robust term's `G`) over the step `h`.
    Stiffness, stiffness, "stiffness", Scalar, "1";
}

/// Every signal's schema, in order.
pub fn signal_schemas() -> Vec<SignalSchema> {
    Signal::ALL
        .iter()
        .map(|&s| SignalSchema {
            name: s.name(),
            width: s.width(),
            unit: s.unit(),
            doc: s.doc(),
        })
        .collect()
}
