//! Configuration: one schema for the TOML files, the Python dataclasses and
//! the JSON the bindings pass in, and its validation. Every error names the
//! dotted path of the key, as it appears in a TOML file.

use crate::closed_loop::{ClosedLoop, LoopState, Mode, Run};
use crate::controller::law::{Adaptive, ComputedTorque, Pd, Robust};
use crate::controller::{Controller, ControllerState, ForcePi, Guard, Law, OnDrift, DRIFT_TOL};
use crate::dims::{Dims, LoopAllocator};
use crate::disturbance::Disturbance;
use crate::error::{Error, Num, Result};
use crate::integrator::Integrator;
use crate::linalg::sym_eigenvalues;
use crate::plant::Plant;
pub use crate::plant::{CurveKind, PlantConfig};
use crate::recorder::{Signals, SIGNAL_NAMES};
use crate::reference::{Reference, Spline, Trajectory};
use crate::schedule::{Schedule, Shape};
use crate::schema::{check_kind, declared_table, split_path};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1, U5};
use serde::{Deserialize, Serialize};

declared_table! {
    /// A whole simulation. Defaults: the paper's section V-A scenario.
    pub struct Config {
        /// Simulated time (s), a whole number of steps. Default 30.
        pub duration: f64 = 30.0,
        /// Integration step (continuous) or plant substep (sampled) (s).
        /// Default 1e-4. In continuous mode the loop's feedback needs
        /// `dt lambda_max(K_W + G I, D_W)` within the integrator's stability
        /// limit (a StiffnessWarning says when it is not, and what holds it).
        pub dt: f64 = 1e-4,
        /// `continuous` (the controller inside the ODE) or `sampled` (a
        /// digital controller, its torque held over each `control_period`).
        /// Continuous: an exact algebraic force loop, the controller reads the
        /// force its own torque produces. Sampled: at `t_k` the controller
        /// reads `lambda(t_k-)`, the force under the torque held over the
        /// previous period, zero torque before the start, and the result's
        /// `lam` is `lambda(t_k+)` under the new torque. Default `continuous`.
        pub mode: ModeKind = ModeKind::Continuous,
        /// Control period (s) in sampled mode, a multiple of `dt`. Default 1e-3.
        pub control_period: f64 = 1e-3,
        /// `euler`, `semi-implicit-euler` or `rk4`. Default `rk4`.
        pub integrator: IntegratorKind = IntegratorKind::Rk4,
        /// Record every k-th step, and always the last instant: steps of
        /// `dt` in continuous mode, control periods in sampled mode (10 is
        /// every 1 ms at `dt = 1e-4`, every 10 ms at a 1 kHz control
        /// period). Default 10.
        pub record_every: u64 = 10,
        /// The signals to record besides `t`, by their Result names. Those
        /// left out are neither stored nor computed: `["q", "tau", "lam"]`
        /// records a long run in a fraction of the memory and time. Default:
        /// all of them.
        pub signals: Vec<String> = SIGNAL_NAMES.iter().map(|s| s.to_string()).collect(),
        /// A run whose state exceeds this in any component stops as
        /// diverged. Default 1e6.
        pub max_state: f64 = 1e6,
        /// The plant and its initial state, tagged by `kind`. Default the
        /// paper's two-link arm on a circle.
        pub plant: PlantConfig = PlantConfig::TwoLinkCircle(Default::default()),
        /// The controller.
        pub controller: ControllerConfig = ControllerConfig::default(),
        /// The reference trajectory and force.
        pub reference: ReferenceConfig = ReferenceConfig::default(),
        /// The disturbance `d(t)`.
        pub disturbance: DisturbanceConfig = DisturbanceConfig::default(),
    }
}

/// Loop mode.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ModeKind {
    /// Controller inside the ODE.
    Continuous,
    /// Zero-order hold at the control period.
    Sampled,
}

/// Integrator name.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Explicit Euler.
    Euler,
    /// Semi-implicit (symplectic) Euler.
    SemiImplicitEuler,
    /// Classical Runge-Kutta 4.
    Rk4,
}

/// Control law name.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// (7) / (14).
    Robust,
    /// (15)-(16) / (20)-(21).
    Adaptive,
    /// Exact-model computed torque.
    ComputedTorque,
    /// PD on `s`.
    Pd,
}

declared_table! {
    /// The motion/force controller. Defaults: the paper's (15)-(16) for the arm.
    pub struct ControllerConfig {
        /// `robust` (7)/(14), `adaptive` (15)-(16)/(20)-(21),
        /// `computed-torque` (exact model), `pd` (7 without its robust
        /// term). Default `adaptive`.
        pub law: LawKind = LawKind::Adaptive,
        /// Gain K, n x n rows, positive definite (N m s/rad). Default identity.
        pub k ("K"): Vec<Vec<f64>> = vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        /// Optional reduced gain K_z, (n-l) x (n-l), positive definite, used
        /// in place of W^T K W (W = L or H): the command becomes
        /// -W^+ (K_z s + robust term). Default empty: K as the paper writes it.
        pub k_z ("K_z"): Vec<Vec<f64>> = Vec::new(),
        /// rho (1/s), one per tracked coordinate, > 0. Default [5].
        pub rho: Vec<f64> = vec![5.0],
        /// Bounds c1..c5 of Property 2 for the robust law (kg m^2, kg m^2/s,
        /// kg m^2, N m, N m). For the adaptive law, the true bounds, used only
        /// to record V (with c_tilde = c_hat - c) and delta_bar for the
        /// Theorem 3/4 check; the law never reads them. Default zeros (for the
        /// adaptive law: unknown, V is the printed (18)).
        pub bounds: Vec<f64> = vec![0.0; 5],
        /// Adaptation gains gamma_1..gamma_5 > 0 for the adaptive law.
        /// Default 0.1.
        pub gamma: Vec<f64> = vec![0.1; 5],
        /// Initial estimates c_hat_1..c_hat_5. Default 0.
        pub c_hat0: Vec<f64> = vec![0.0; 5],
        /// Proportional force gains, one per constraint, > -1. Default [0.1].
        pub k_lambda ("K_lambda"): Vec<f64> = vec![0.1],
        /// Integral force gains (1/s), one per constraint, >= 0. Default [1].
        pub k_i ("K_I"): Vec<f64> = vec![1.0],
        /// delta(t) (W: it adds to |s| Phi, torque times velocity, and to V').
        /// Default 1/(1+t)^2.
        pub delta: ScheduleConfig = ScheduleConfig::default(),
        /// sigma(t) (1/s) of the adaptation law. Default 1/(1+t)^2.
        pub sigma: ScheduleConfig = ScheduleConfig::default(),
        /// Torque limits (N m or N), one per input, each > 0, for the
        /// standalone controller: the torque is clamped to them, and while it
        /// is the force integral and c_hat hold (conditional integration). A
        /// simulation refuses them (its loop applies no limits). Default
        /// empty: none.
        pub tau_max: Vec<f64> = Vec::new(),
        /// The largest drift off the constraint of a measured state the
        /// standalone controller accepts, >= 0: max(|q - q_c| / (1 + |q|),
        /// |q' - q_c'| / (1 + |q'|)) with (q_c, q_c') the plant's own state
        /// on the constraint read off the measurement. Default 1e-6.
        pub drift_tol: f64 = DRIFT_TOL,
        /// What a larger drift does: `warn` (a ConstraintDriftWarning),
        /// `raise` (ConstraintDriftError, the states unchanged) or `ignore`.
        /// Default `warn`.
        pub on_drift: OnDrift = OnDrift::Warn,
    }
}

/// Schedule shape name.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ScheduleKind {
    /// `scale / (1 + t)^exponent`.
    InversePower,
    /// `scale * exp(-rate t)`.
    Exponential,
    /// `scale`.
    Constant,
}

declared_table! {
    /// A positive gain schedule `max(scale * shape(t), floor)` for delta(t)
    /// or sigma(t).
    pub struct ScheduleConfig {
        /// `inverse-power`: scale/(1+t)^exponent (paper: exponent 2);
        /// `exponential`: scale*exp(-rate t); `constant`: scale. Default
        /// `inverse-power`.
        pub kind: ScheduleKind = ScheduleKind::InversePower,
        /// Value at t = 0 (W for delta, 1/s for sigma). Default 1.
        pub scale: f64 = 1.0,
        /// Exponent of `inverse-power`; > 1 keeps the integral finite.
        /// Default 2.
        #[kinds("inverse-power")]
        pub exponent: f64 = 2.0,
        /// Decay rate of `exponential` (1/s). Default 1.
        #[kinds("exponential")]
        pub rate: f64 = 1.0,
        /// Lower bound; > 0 removes chattering, giving ultimate boundedness
        /// (Remark 1). Default 0.
        pub floor: f64 = 0.0,
    }
}

/// Reference kind.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ReferenceKind {
    /// `offset + amplitude sin(omega t + phase)`.
    Sinusoid,
    /// `offset`.
    Constant,
    /// Natural cubic spline through `times`, `values`.
    Table,
}

declared_table! {
    /// The desired trajectory of the tracked coordinates and the desired force.
    pub struct ReferenceConfig {
        /// `sinusoid`: offset + amplitude sin(omega t + phase); `constant`:
        /// offset; `table`: natural cubic spline through (times, values).
        /// Default `sinusoid`.
        pub kind: ReferenceKind = ReferenceKind::Sinusoid,
        /// Sinusoid amplitude (rad or m), per tracked coordinate. Default [1].
        #[kinds("sinusoid")]
        pub amplitude: Vec<f64> = vec![1.0],
        /// Sinusoid angular frequency (rad/s). Default [1].
        #[kinds("sinusoid")]
        pub omega: Vec<f64> = vec![1.0],
        /// Sinusoid phase (rad). Default [0].
        #[kinds("sinusoid")]
        pub phase: Vec<f64> = vec![0.0],
        /// Offset (rad or m), or the set point of `constant`. Default [0].
        #[kinds("sinusoid", "constant")]
        pub offset: Vec<f64> = vec![0.0],
        /// Table sample times (s), strictly increasing. Default empty.
        #[kinds("table")]
        pub times: Vec<f64> = Vec::new(),
        /// Table rows (rad or m), one per time, one column per tracked
        /// coordinate. Default empty.
        #[kinds("table")]
        pub values: Vec<Vec<f64>> = Vec::new(),
        /// Desired multiplier lambda_d (N/m or N), one per constraint, in
        /// the unit of the plant's lambda (N/m on the arm's circle, N on a
        /// line or a URDF robot's surface; docs/conventions.md). Default [10].
        pub lambda_d: Vec<f64> = vec![10.0],
    }
}

/// Disturbance kind.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DisturbanceKind {
    /// `d = 0`.
    None,
    /// `d = amplitude`.
    Constant,
    /// `amplitude sin(omega t + phase)`.
    Sinusoid,
    /// Seeded random multisine bounded by `amplitude`.
    Random,
}

declared_table! {
    /// The external disturbance d(t) of (1). The paper's scenarios use none.
    pub struct DisturbanceConfig {
        /// `none`, `constant` (= amplitude), `sinusoid`, or `random` (a
        /// seeded multisine bounded by amplitude). Default `none`.
        pub kind: DisturbanceKind = DisturbanceKind::None,
        /// Amplitude per generalized coordinate (N or N m). Default empty.
        #[kinds("constant", "sinusoid", "random")]
        pub amplitude: Vec<f64> = Vec::new(),
        /// Sinusoid angular frequency (rad/s) per coordinate. Default empty.
        #[kinds("sinusoid")]
        pub omega: Vec<f64> = Vec::new(),
        /// Sinusoid phase (rad) per coordinate. Default empty.
        #[kinds("sinusoid")]
        pub phase: Vec<f64> = Vec::new(),
        /// Random: highest angular frequency (rad/s). Default 10.
        #[kinds("random")]
        pub max_omega: f64 = 10.0,
        /// Random: sinusoids per coordinate. Default 8.
        #[kinds("random")]
        pub components: u64 = 8,
        /// Random: seed. Default 0.
        #[kinds("random")]
        pub seed: u64 = 0,
    }
}

impl Config {
    /// Parses the JSON the Python layer sends; errors name the key's path.
    pub fn from_json(text: &str) -> Result<Config> {
        let de = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let (field, message) = split_path(&path, &serde_message(&e.into_inner()));
            Error::config(config_field(field), message)
        })
    }

    /// Parses a configuration in TOML (the keys not given take their
    /// defaults); errors name the key's path, or its line and column when
    /// the text is not TOML or breaks a limit of [`crate::toml_text`].
    pub fn from_toml(text: &str) -> Result<Config> {
        Self::from_toml_tree(text).map(|(cfg, _)| cfg)
    }

    /// [`Config::from_toml`], and the text's tree (which knows the line of
    /// every key: [`with_line`]).
    ///
    /// A text is read as the Python layer reads it: of at most
    /// [`crate::toml_text::MAX_BYTES`], a leading byte order mark dropped, at
    /// least one key set, and a number written for a list of numbers a list
    /// of one (`rho = 5`).
    pub fn from_toml_tree(text: &str) -> Result<(Config, crate::toml_text::Table)> {
        use crate::toml_text::MAX_BYTES;
        if text.len() > MAX_BYTES {
            return Err(Error::config(
                "toml",
                format!(
                    "more than {} MiB, the most a configuration or study file may have",
                    MAX_BYTES >> 20
                ),
            ));
        }
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let tree = crate::toml_text::parse(text)?;
        if tree.entries.is_empty() {
            return Err(Error::config(
                "toml",
                "empty, no key is set (for the defaults, set one: duration = 30.0)",
            ));
        }
        let mut doc: toml::Table = toml::from_str(text)
            .map_err(|e| Error::config("toml", e.to_string().trim_end().replace('\n', " ")))?;
        lift_numbers(&mut doc);
        match serde_path_to_error::deserialize(toml::Value::Table(doc)) {
            Ok(cfg) => Ok((cfg, tree)),
            Err(e) => {
                let path = e.path().to_string();
                let (field, message) = split_path(&path, e.into_inner().message());
                Err(with_line(
                    Error::config(config_field(field), message),
                    &tree,
                ))
            }
        }
    }

    /// The number of steps of `duration`, and the loop mode.
    pub fn timing(&self) -> Result<(u64, Mode)> {
        positive(self.dt, "dt")?;
        positive(self.duration, "duration")?;
        positive(self.max_state, "max_state")?;
        if self.record_every == 0 {
            return Err(Error::config("record_every", "0: must be at least 1"));
        }
        let (step, mode) = match self.mode {
            ModeKind::Continuous => (self.dt, Mode::Continuous),
            ModeKind::Sampled => {
                positive(self.control_period, "control_period")?;
                count(
                    ("control_period", self.control_period),
                    ("dt", self.dt),
                    "substeps",
                )?;
                let substeps = whole(
                    self.control_period / self.dt,
                    "control_period",
                    "a multiple of dt",
                )?;
                (
                    self.control_period,
                    Mode::Sampled {
                        substeps: substeps as usize,
                    },
                )
            }
        };
        let step_key = match self.mode {
            ModeKind::Continuous => "dt",
            ModeKind::Sampled => "control_period",
        };
        count(("duration", self.duration), (step_key, step), "steps")?;
        let steps = whole(
            self.duration / step,
            "duration",
            "a multiple of the step (dt, or control_period in sampled mode)",
        )?;
        Ok((steps, mode))
    }
}

/// The most steps (or substeps) a run may take, as [`whole`] has it.
const MAX_COUNT: f64 = 1e15;

/// How many `step`s of `(step key, s)` fit in `(span key, s)`, both
/// positive and finite, when that count is from 1 to [`MAX_COUNT`]; else an
/// error naming what is at fault: the step when it is longer than the span,
/// the span when it is shorter than one step, and, for too many steps,
/// whichever of the two lies further from 1 s (the message names both).
fn count(span: (&str, f64), step: (&str, f64), what: &str) -> Result<f64> {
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

/// Each number written for a key of a list of numbers (`Vec<f64>`) in
/// `doc` made a list of one, as the Python layer reads it (`rho = 5` is
/// `rho = [5]`), through every table the schema declares.
fn lift_numbers(doc: &mut toml::Table) {
    use crate::schema::{DeclaredTable, TableSchema};
    fn lift(table: &mut toml::Table, schema: &TableSchema) {
        for f in schema.fields.iter().filter(|f| f.ty == "Vec<f64>") {
            if let Some(v) = table.get_mut(f.name) {
                if matches!(v, toml::Value::Integer(_) | toml::Value::Float(_)) {
                    *v = toml::Value::Array(vec![v.clone()]);
                }
            }
        }
    }
    fn sub<'t>(table: &'t mut toml::Table, key: &str) -> Option<&'t mut toml::Table> {
        match table.get_mut(key) {
            Some(toml::Value::Table(t)) => Some(t),
            _ => None,
        }
    }
    lift(doc, &Config::table_schema());
    if let Some(c) = sub(doc, "controller") {
        lift(c, &ControllerConfig::table_schema());
        for name in ["delta", "sigma"] {
            if let Some(s) = sub(c, name) {
                lift(s, &ScheduleConfig::table_schema());
            }
        }
    }
    if let Some(r) = sub(doc, "reference") {
        lift(r, &ReferenceConfig::table_schema());
    }
    if let Some(d) = sub(doc, "disturbance") {
        lift(d, &DisturbanceConfig::table_schema());
    }
    if let Some(p) = sub(doc, "plant") {
        let schemas = crate::plant::plant_schemas();
        let kind = match p.get("kind") {
            Some(toml::Value::String(kind)) => Some(kind.as_str()),
            Some(_) => None,
            None => schemas.first().map(|s| s.kind),
        };
        if let Some(schema) = schemas.iter().find(|s| Some(s.kind) == kind) {
            lift(p, &schema.table);
        }
    }
}

/// The field of an error at the dotted `path` (`.`: the whole configuration).
fn config_field(path: String) -> String {
    if path == "." {
        "config".to_string()
    } else {
        path
    }
}

/// `e` with the line of its key in the TOML text whose tree is `tree`
/// appended (`plant.path: ... (line 3)`), where the key, or the nearest
/// table or element enclosing it, is written there.
pub fn with_line(e: Error, tree: &crate::toml_text::Table) -> Error {
    match e {
        Error::Config { field, message } => match tree.line(&field) {
            Some(line) => Error::config(field, format!("{message} (line {line})")),
            None => Error::config(field, message),
        },
        other => other,
    }
}

/// serde's message for a value that does not fit its key, in the words of
/// the configuration: without the position in the JSON text (which the user
/// never wrote), and with an integer too large for its key called what it is
/// (JSON integers beyond 64 bits reach the parser as floating point).
fn serde_message(e: &serde_json::Error) -> String {
    let mut text = e.to_string();
    if e.line() > 0 {
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        if let Some(stripped) = text.strip_suffix(&suffix) {
            text = stripped.to_string();
        }
    }
    if let Some(rest) = text.strip_prefix("invalid type: floating point `") {
        if let Some((value, expected)) = rest.split_once("`, expected ") {
            if matches!(expected, "u64" | "usize" | "u32" | "u16" | "u8") {
                return format!("{value}: expected an integer from 0 to {}", u64::MAX);
            }
        }
    }
    if let Some(rest) = text.strip_prefix("invalid value: integer `") {
        if let Some((value, expected)) = rest.split_once("`, expected ") {
            if matches!(expected, "u64" | "usize" | "u32" | "u16" | "u8") {
                return format!("{value}: expected an integer from 0 to {}", u64::MAX);
            }
        }
    }
    text
}

/// `x` rounded to an integer >= 1, or an error when `x` is not one to 1e-9.
fn whole(x: f64, field: &str, what: &str) -> Result<u64> {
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

/// A vector of exactly `k` finite entries.
pub fn vector<K: Dim>(k: K, v: &[f64], field: &str) -> Result<OVector<f64, K>>
where
    DefaultAllocator: Allocator<K>,
{
    let want = k.value();
    if v.len() != want {
        return Err(Error::config(
            field,
            format!("has {} entries, needs {want}", v.len()),
        ));
    }
    for (i, &x) in v.iter().enumerate() {
        finite(x, &format!("{field}[{i}]"))?;
    }
    Ok(OVector::from_column_slice_generic(k, U1, v))
}

fn array5(v: &[f64], field: &str) -> Result<[f64; 5]> {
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

/// The configuration's tables besides the plants' ([`crate::plant::plant_schemas`]),
/// each by the name of its Python class: `Config` (the top level),
/// `Controller`, `Schedule` (`controller.delta` and `controller.sigma`),
/// `Reference` and `Disturbance`.
pub fn table_schemas() -> Vec<(&'static str, crate::schema::TableSchema)> {
    use crate::schema::DeclaredTable;
    vec![
        ("Config", Config::table_schema()),
        ("Controller", ControllerConfig::table_schema()),
        ("Schedule", ScheduleConfig::table_schema()),
        ("Reference", ReferenceConfig::table_schema()),
        ("Disturbance", DisturbanceConfig::table_schema()),
    ]
}

/// The kebab-case name of a `kind` enum's value, as a table writes it.
fn kind_name<K: Serialize>(kind: &K) -> String {
    match serde_json::to_value(kind) {
        Ok(serde_json::Value::String(name)) => name,
        _ => String::new(),
    }
}

impl ScheduleConfig {
    /// The validated schedule.
    pub fn build(&self, field: &str) -> Result<Schedule> {
        check_kind(self, &kind_name(&self.kind), field)?;
        let shape = match self.kind {
            ScheduleKind::InversePower => Shape::InversePower {
                exponent: self.exponent,
            },
            ScheduleKind::Exponential => Shape::Exponential { rate: self.rate },
            ScheduleKind::Constant => Shape::Constant,
        };
        let s = Schedule {
            shape,
            scale: self.scale,
            floor: self.floor,
        };
        s.validate(field)?;
        Ok(s)
    }
}

impl ControllerConfig {
    /// The validated controller; `force` says whether the plant's contact
    /// force is controlled (holonomic).
    pub fn build<N: Dim, R: Dim, C: Dim>(
        &self,
        force: bool,
        (n, r, c): (N, R, C),
    ) -> Result<(Controller<N, R, C>, ControllerState<C>)>
    where
        DefaultAllocator: Allocator<N, N>
            + Allocator<N>
            + Allocator<R, R>
            + Allocator<R>
            + Allocator<C>
            + Allocator<U5>,
    {
        let k = matrix(n, &self.k, "controller.K")?;
        positive_definite(&k, "controller.K")?;
        let k_reduced = if self.k_z.is_empty() {
            None
        } else {
            let kz = matrix(r, &self.k_z, "controller.K_z")?;
            positive_definite(&kz, "controller.K_z")?;
            Some(kz)
        };
        let rho = vector(r, &self.rho, "controller.rho")?;
        for i in 0..r.value() {
            positive(rho[i], &format!("controller.rho[{i}]"))?;
        }
        let bounds = || -> Result<[f64; 5]> {
            let bounds = array5(&self.bounds, "controller.bounds")?;
            for (i, &c) in bounds.iter().enumerate() {
                if c < 0.0 {
                    return Err(Error::config(
                        format!("controller.bounds[{i}]"),
                        format!("{}: the bound c{} must be >= 0", Num(c), i + 1),
                    ));
                }
            }
            Ok(bounds)
        };
        let law = match self.law {
            LawKind::Robust => Law::Robust(Robust { bounds: bounds()? }),
            LawKind::Adaptive => {
                let gamma = array5(&self.gamma, "controller.gamma")?;
                for (i, &g) in gamma.iter().enumerate() {
                    positive(g, &format!("controller.gamma[{i}]"))?;
                }
                // The adaptive law never reads the bounds: when given (not all
                // zero) they are the true bounds, used only to record V with
                // c_tilde and delta_bar (Theorems 3 and 4, erratum 11).
                let true_bounds = if self.bounds.is_empty() {
                    None
                } else {
                    Some(bounds()?).filter(|c| c.iter().any(|&x| x != 0.0))
                };
                Law::Adaptive(Adaptive { gamma, true_bounds })
            }
            LawKind::ComputedTorque => Law::ComputedTorque(ComputedTorque),
            LawKind::Pd => Law::Pd(Pd),
        };
        let c_hat0 = if self.c_hat0.is_empty() {
            [0.0; 5]
        } else {
            array5(&self.c_hat0, "controller.c_hat0")?
        };
        let force = if force {
            let k_lambda = vector(c, &self.k_lambda, "controller.K_lambda")?;
            let k_i = vector(c, &self.k_i, "controller.K_I")?;
            for i in 0..c.value() {
                if !(k_lambda[i] > -1.0) {
                    return Err(Error::config(
                        format!("controller.K_lambda[{i}]"),
                        format!("{}: must be > -1 (at -1, 1 + K_lambda = 0 and the force loop has no solution)", Num(k_lambda[i])),
                    ));
                }
                if k_i[i] < 0.0 {
                    return Err(Error::config(
                        format!("controller.K_I[{i}]"),
                        format!("{}: must be >= 0", Num(k_i[i])),
                    ));
                }
            }
            Some(ForcePi { k_lambda, k_i })
        } else {
            None
        };
        let ctrl = Controller {
            law,
            k,
            k_reduced,
            rho,
            delta: self.delta.build("controller.delta")?,
            sigma: self.sigma.build("controller.sigma")?,
            force,
        };
        Ok((ctrl, ControllerState::new(c, c_hat0)))
    }
}

impl ControllerConfig {
    /// The validated limits and drift tolerance of a standalone controller
    /// with `m` inputs.
    pub fn guard<M: Dim>(&self, m: M) -> Result<Guard<M>>
    where
        DefaultAllocator: Allocator<M>,
    {
        let tau_max = if self.tau_max.is_empty() {
            None
        } else {
            let v = vector(m, &self.tau_max, "controller.tau_max")?;
            for (i, &x) in v.iter().enumerate() {
                positive(x, &format!("controller.tau_max[{i}]"))?;
            }
            Some(v)
        };
        if !(self.drift_tol.is_finite() && self.drift_tol >= 0.0) {
            return Err(Error::config(
                "controller.drift_tol",
                format!("{}: must be finite and >= 0", Num(self.drift_tol)),
            ));
        }
        Ok(Guard {
            tau_max,
            drift_tol: self.drift_tol,
            on_drift: self.on_drift,
        })
    }
}

impl ReferenceConfig {
    /// The validated reference.
    pub fn build<R: Dim, C: Dim>(&self, force: bool, (r, c): (R, C)) -> Result<Reference<R, C>>
    where
        DefaultAllocator: Allocator<R> + Allocator<C>,
    {
        check_kind(self, &kind_name(&self.kind), "reference")?;
        let trajectory = match self.kind {
            ReferenceKind::Sinusoid => Trajectory::Sinusoid {
                amplitude: vector(r, &self.amplitude, "reference.amplitude")?,
                omega: vector(r, &self.omega, "reference.omega")?,
                phase: vector(r, &self.phase, "reference.phase")?,
                offset: vector(r, &self.offset, "reference.offset")?,
            },
            ReferenceKind::Constant => {
                Trajectory::Constant(vector(r, &self.offset, "reference.offset")?)
            }
            ReferenceKind::Table => {
                let mut rows = Vec::with_capacity(self.values.len());
                for (k, row) in self.values.iter().enumerate() {
                    rows.push(vector(r, row, &format!("reference.values[{k}]"))?);
                }
                Trajectory::Table(Spline::new(self.times.clone(), rows, "reference")?)
            }
        };
        let lambda = if force {
            vector(c, &self.lambda_d, "reference.lambda_d")?
        } else {
            OVector::zeros_generic(c, U1)
        };
        Ok(Reference { trajectory, lambda })
    }
}

impl DisturbanceConfig {
    /// The validated disturbance.
    pub fn build<N: Dim>(&self, n: N) -> Result<Disturbance<N>>
    where
        DefaultAllocator: Allocator<N>,
    {
        check_kind(self, &kind_name(&self.kind), "disturbance")?;
        Ok(match self.kind {
            DisturbanceKind::None => Disturbance::None,
            DisturbanceKind::Constant => {
                Disturbance::Constant(vector(n, &self.amplitude, "disturbance.amplitude")?)
            }
            DisturbanceKind::Sinusoid => Disturbance::Sinusoid {
                amplitude: vector(n, &self.amplitude, "disturbance.amplitude")?,
                omega: vector(n, &self.omega, "disturbance.omega")?,
                phase: vector(n, &self.phase, "disturbance.phase")?,
            },
            DisturbanceKind::Random => {
                let amplitude = vector(n, &self.amplitude, "disturbance.amplitude")?;
                positive(self.max_omega, "disturbance.max_omega")?;
                if self.components == 0 || self.components > 1000 {
                    return Err(Error::config(
                        "disturbance.components",
                        format!("{}: must be 1 to 1000", self.components),
                    ));
                }
                Disturbance::random(
                    amplitude,
                    self.max_omega,
                    self.components as usize,
                    self.seed,
                )
            }
        })
    }
}

/// The parts of a closed loop a configuration gives besides the plant: the
/// controller and its initial state, the reference, the disturbance.
pub type LoopParts<N, R, C> = (
    Controller<N, R, C>,
    ControllerState<C>,
    Reference<R, C>,
    Disturbance<N>,
);

/// The validated controller, reference and disturbance of `cfg`; `force`
/// says whether the plant's contact force is controlled (holonomic).
pub fn loop_parts<N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>(
    cfg: &Config,
    force: bool,
    dims: Dims<N, M, R, C, P>,
) -> Result<LoopParts<N, R, C>>
where
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    let (controller, ctrl0) = cfg.controller.build(force, (dims.n, dims.r, dims.c))?;
    let reference = cfg.reference.build(force, (dims.r, dims.c))?;
    let disturbance = cfg.disturbance.build(dims.n)?;
    Ok((controller, ctrl0, reference, disturbance))
}

/// A run and the number of steps its configured duration takes.
pub type RunAndSteps<Pl, N, M, R, C, P> = (Run<Pl, N, M, R, C, P>, u64);

/// A validated run of `plant` under `cfg`, with its initial full state, and
/// the number of steps `cfg.duration` takes.
pub fn build_run<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>(
    cfg: &Config,
    plant: Pl,
    q0: &[f64],
    qdot0: &[f64],
) -> Result<RunAndSteps<Pl, N, M, R, C, P>>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    let (steps, mode) = cfg.timing()?;
    let force = Pl::KIND == crate::plant::ConstraintKind::Holonomic;
    let dims = plant.dims();
    let (controller, ctrl0, reference, disturbance) = loop_parts(cfg, force, dims)?;
    let q0 = vector(dims.n, q0, "plant.q0")?;
    let qdot0 = vector(dims.n, qdot0, "plant.qdot0")?;
    let (pos, nu) = plant.reduce(&q0, &qdot0)?;
    let integrator = match cfg.integrator {
        IntegratorKind::Euler => Integrator::Euler,
        IntegratorKind::SemiImplicitEuler => Integrator::SemiImplicitEuler,
        IntegratorKind::Rk4 => Integrator::Rk4,
    };
    let lp = ClosedLoop {
        plant,
        controller,
        reference,
        disturbance,
        integrator,
        dt: cfg.dt,
        mode,
        max_state: cfg.max_state,
        signals: Signals::parse(&cfg.signals)?,
        _dims: std::marker::PhantomData,
    };
    let run = Run::new(
        lp,
        LoopState {
            pos,
            nu,
            ctrl: ctrl0,
        },
    )?;
    Ok((run, steps))
}
