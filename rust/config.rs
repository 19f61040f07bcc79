//! Configuration: one schema for the TOML files, the Python dataclasses and
//! the JSON the bindings pass in, and its validation. Every error names the
//! dotted path of the key, as it appears in a TOML file.

use crate::controller::{OnDrift, DRIFT_TOL};
use crate::error::{Error, Result};
pub use crate::plant::{CurveKind, PlantConfig};
use crate::recorder::SIGNAL_NAMES;
use crate::schema::{
    check_kind, declared_table, split_path, Content, ContentDeserializer, KeyError,
};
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
    /// Impedance (Hogan 1985): stiffness and damping along and across the
    /// surface, gravity compensated by the controller's model.
    Impedance,
    /// Admittance (ros2_controllers' structure): a virtual mass-spring-damper
    /// turns the force error into a normal offset an inner loop tracks.
    Admittance,
    /// Hybrid position/force (Raibert and Craig 1981, Khatib 1987): computed
    /// torque with the model along the surface, PI force along its normal.
    Hybrid,
    /// Parallel force/position (Chiaverini and Sciavicco 1993): PD on
    /// position plus PI on force, the force loop dominating along the normal.
    Parallel,
}

/// Which model of the plant a controller's law reads.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// The plant's own model.
    Exact,
    /// The plant's table with `mass_scale`, `inertia_scale` and the
    /// overrides of `[controller.model.plant]`.
    Nominal,
}

/// The keys of the plant's own table whose nominal value differs from the
/// plant's (`[controller.model.plant]`), as given: checked against the
/// plant's kind when the model is built.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct PlantOverrides(pub serde_json::Map<String, serde_json::Value>);

declared_table! {
    /// The model of the plant a controller's law reads (computed torque,
    /// impedance, admittance, hybrid, parallel; the paper's laws and PD read
    /// none, only bounds or their estimates).
    pub struct ModelConfig {
        /// `exact` (the plant's own model) or `nominal` (the plant's table with
        /// the scalings and overrides below). Default `exact`.
        pub kind: ModelKind = ModelKind::Exact,
        /// Nominal: every body's mass scaled by this (> 0). Default 1.
        pub mass_scale: f64 = 1.0,
        /// Nominal: every body's rotational inertia about its centre of mass
        /// scaled by this (> 0). Default 1.
        pub inertia_scale: f64 = 1.0,
        /// Nominal: keys of the plant's own table whose nominal value differs
        /// from the plant's (`payload`, `surface.offset`, `m2`, ...), checked as
        /// keys of the plant's kind. A URDF plant's nominal `payload` is 0
        /// unless given here. Default empty.
        pub plant: PlantOverrides = PlantOverrides::default(),
    }
}

declared_table! {
    /// The motion/force controller. Defaults: the paper's (15)-(16) for the arm.
    pub struct ControllerConfig {
        /// `robust` (7)/(14), `adaptive` (15)-(16)/(20)-(21),
        /// `computed-torque` (with the controller's model), `pd` (7 without
        /// its robust term), and the classical contact laws `impedance`,
        /// `admittance`, `hybrid`, `parallel` (holonomic plants;
        /// docs/theory/laws.md). Default `adaptive`.
        pub law: LawKind = LawKind::Adaptive,
        /// The model the law reads (`[controller.model]`). Default `exact`.
        pub model: ModelConfig = ModelConfig::default(),
        /// The classical laws' bandwidth omega (rad/s, > 0): their default
        /// gains give every law this closed-loop bandwidth with the model's
        /// inertia at the start (docs/theory/laws.md). Default 10.
        pub bandwidth: f64 = 10.0,
        /// The classical laws' damping ratio zeta (> 0). Default 1.
        pub damping_ratio: f64 = 1.0,
        /// Stiffness along the surface K_t, (n-l) x (n-l), positive definite,
        /// on e (N m/rad for joints): impedance, parallel. Default
        /// empty: omega^2 W^T D W at the start.
        pub k_t ("K_t"): Vec<Vec<f64>> = Vec::new(),
        /// Damping along the surface D_t, (n-l) x (n-l), positive definite, on
        /// e' (N m s/rad for joints). Default empty: 2 zeta omega W^T D W at
        /// the start.
        pub d_t ("D_t"): Vec<Vec<f64>> = Vec::new(),
        /// Stiffness across the surface K_n, one per constraint, > 0, on phi
        /// (N per unit of phi: N/m for a URDF plane): impedance, admittance,
        /// parallel.
        /// Default empty: omega^2 Lambda, Lambda = (J D^-1 J^T)^-1
        /// at the start (its diagonal).
        pub k_n ("K_n"): Vec<f64> = Vec::new(),
        /// Damping across the surface D_n, one per constraint, >= 0, on phi'
        /// (N s per unit of phi). Default empty: 2 zeta omega Lambda.
        pub d_n ("D_n"): Vec<f64> = Vec::new(),
        /// Admittance: virtual mass M_a per constraint, > 0 (N s^2 per unit of
        /// phi). Default empty: 4 Lambda at the start (the outer loop's
        /// bandwidth omega / 2 with the default K_n).
        pub m_a ("M_a"): Vec<f64> = Vec::new(),
        /// Admittance: virtual damping D_a per constraint, > 0 (N s per unit
        /// of phi). Default empty: 2 zeta omega Lambda (with the default D_n,
        /// damping ratio zeta at omega / 2).
        pub d_a ("D_a"): Vec<f64> = Vec::new(),
        /// Admittance: virtual stiffness K_a per constraint, >= 0 (N per unit
        /// of phi). Default 0: the offset integrates the force error until
        /// it vanishes.
        pub k_a ("K_a"): Vec<f64> = Vec::new(),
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
        /// Initial estimates c_hat_1..c_hat_5 for the adaptive law (the other
        /// laws adapt none: their c_hat reads 0). Default 0.
        pub c_hat0: Vec<f64> = vec![0.0; 5],
        /// Proportional force gains, one per held (holonomic) constraint,
        /// > -1; a plant whose constraints all roll reads none (leave it out
        /// or []). Default [0.1].
        pub k_lambda ("K_lambda"): Vec<f64> = vec![0.1],
        /// Integral force gains (1/s), one per held (holonomic) constraint,
        /// >= 0; a plant whose constraints all roll reads none (leave it out
        /// or []). Default [1].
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
        /// Desired multiplier lambda_d (N/m or N), one per held (holonomic)
        /// constraint, in the unit of the plant's lambda (N/m on the arm's
        /// circle, N on a line or a URDF robot's surface;
        /// docs/conventions.md); a plant whose constraints all roll reads
        /// none (leave it out or []). Default [10].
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
    /// Parses the JSON of a configuration (the keys not given take their
    /// defaults); errors name the key's path, as [`Config::from_content`].
    pub fn from_json(text: &str) -> Result<Config> {
        let content: Content = serde_json::from_str(text).map_err(|e| {
            Error::config("config", format!("not JSON: {}", e.to_string().trim_end()))
        })?;
        Config::from_content(content)
    }

    /// Reads a configuration from its tree of values (what a TOML text, a
    /// JSON text or the Python layer's dicts and lists hold; NaN and the
    /// infinities kept, so that the checks of a run name their key). This
    /// is the one reader of a configuration: the keys not given take their
    /// defaults, a number written for a list of numbers is a list of one
    /// (`rho = 5`), and every error names the key's dotted path in the
    /// configuration's words ([`crate::schema::KeyError`]): an unknown key,
    /// a value of the wrong type, a key of another kind of a tagged table.
    /// The values themselves are checked when a run is built.
    pub fn from_content(mut content: Content) -> Result<Config> {
        if let Content::Map(entries) = &mut content {
            lift_numbers(entries);
        }
        let kinds = PlantKinds::of(&content);
        let de = ContentDeserializer::<KeyError>::new(content);
        let cfg: Config = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let (field, message) = split_path(&path, &e.into_inner().to_string());
            let message = kinds.other_kinds_key(&field, &message).unwrap_or(message);
            Error::config(config_field(field), message)
        })?;
        cfg.check_kinds()?;
        Ok(cfg)
    }

    /// Every tagged table's keys belong to its kind (a key of another kind
    /// held at its default is what files written in full hold).
    pub fn check_kinds(&self) -> Result<()> {
        let c = &self.controller;
        check_kind(&c.delta, &kind_name(&c.delta.kind), "controller.delta")?;
        check_kind(&c.sigma, &kind_name(&c.sigma.kind), "controller.sigma")?;
        check_kind(
            &self.reference,
            &kind_name(&self.reference.kind),
            "reference",
        )?;
        let d = &self.disturbance;
        check_kind(d, &kind_name(&d.kind), "disturbance")
    }

    /// Parses a configuration in TOML (the keys not given take their
    /// defaults); errors name the key's path, or its line and column when
    /// the text is not TOML or breaks a limit of [`crate::toml_text`].
    pub fn from_toml(text: &str) -> Result<Config> {
        Self::from_toml_tree(text).map(|(cfg, _)| cfg)
    }

    /// [`Config::from_toml`], and the text's tree (which knows the line of
    /// every key: [`with_line`]); an error names its key and the key's line
    /// (`(line 3)`), as [`Config::from_toml_located`] finds them.
    pub fn from_toml_tree(text: &str) -> Result<(Config, crate::toml_text::Table)> {
        Config::from_toml_located(text).map_err(Located::into_error)
    }

    /// [`Config::from_toml_tree`], an error with its line apart.
    ///
    /// A text is read as the Python layer reads it: of at most
    /// [`crate::toml_text::MAX_BYTES`], a leading byte order mark dropped, at
    /// least one key set (an empty text would run the defaults), and read by
    /// [`Config::from_content`].
    pub fn from_toml_located(
        text: &str,
    ) -> std::result::Result<(Config, crate::toml_text::Table), Located> {
        use crate::toml_text::MAX_BYTES;
        let whole = |message: String| Located {
            error: Error::config("toml", message),
            line: None,
        };
        if text.len() > MAX_BYTES {
            return Err(whole(format!(
                "more than {} MiB, the most a configuration or study file may have",
                MAX_BYTES >> 20
            )));
        }
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let tree = crate::toml_text::parse(text).map_err(|e| Located {
            error: match &e.key {
                Some(key) => Error::config(key.clone(), e.reason()),
                None => Error::config("toml", e.to_string()),
            },
            line: e.line,
        })?;
        if tree.entries.is_empty() {
            return Err(whole(
                "empty, no key is set (for the defaults, set one: duration = 30.0)".into(),
            ));
        }
        match Config::from_content(tree.to_content()) {
            Ok(cfg) => Ok((cfg, tree)),
            Err(error) => {
                let line = match &error {
                    Error::Config { field, .. } => tree.line(field),
                    _ => None,
                };
                Err(Located { error, line })
            }
        }
    }
}

/// An error reading a configuration's text, and the line it is on (of the
/// key at fault; for the text itself, the line is in the message).
#[derive(Clone, Debug)]
pub struct Located {
    /// What is wrong, naming the key (`toml` for the text itself).
    pub error: Error,
    /// The 1-based line, where known.
    pub line: Option<usize>,
}

impl Located {
    /// The error with its line appended to a key's message (`(line 3)`).
    pub fn into_error(self) -> Error {
        match (self.error, self.line) {
            (Error::Config { field, message }, Some(line)) if field != "toml" => {
                Error::config(field, format!("{message} (line {line})"))
            }
            (error, _) => error,
        }
    }
}

/// The kebab-case name of a `kind` enum's value, as a table writes it.
pub(crate) fn kind_name<K: Serialize>(kind: &K) -> String {
    match serde_json::to_value(kind) {
        Ok(serde_json::Value::String(name)) => name,
        _ => String::new(),
    }
}

/// Each number written for a key of a list of numbers (`Vec<f64>`) in the
/// configuration's `entries` made a list of one (`rho = 5` is `rho = [5]`),
/// through every table the schema declares.
fn lift_numbers(doc: &mut [(String, Content)]) {
    use crate::schema::{DeclaredTable, TableSchema};
    fn lift(table: &mut [(String, Content)], schema: &TableSchema) {
        for (key, v) in table.iter_mut() {
            let listed = schema
                .fields
                .iter()
                .any(|f| f.name == key && f.ty == "Vec<f64>");
            if listed && matches!(v, Content::I64(_) | Content::U64(_) | Content::F64(_)) {
                *v = Content::Seq(vec![std::mem::replace(v, Content::Unit)]);
            }
        }
    }
    fn sub<'t>(
        table: &'t mut [(String, Content)],
        key: &str,
    ) -> Option<&'t mut Vec<(String, Content)>> {
        table
            .iter_mut()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| match v {
                Content::Map(t) => Some(t),
                _ => None,
            })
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
        let kind = match p.iter().find(|(k, _)| k == "kind").map(|(_, v)| v) {
            Some(Content::Str(kind)) => Some(kind.as_str()),
            Some(_) => None,
            None => schemas.first().map(|s| s.kind),
        };
        if let Some(schema) = schemas.iter().find(|s| Some(s.kind) == kind) {
            lift(p, &schema.table);
        }
    }
}

/// The kinds a configuration's plant tables give (the plant, its surface and
/// its base: the tagged tables whose kinds are tables of their own), read off
/// its tree before it is read; `None` where a table gives none.
struct PlantKinds {
    plant: Option<String>,
    surface: Option<String>,
    base: Option<String>,
}

impl PlantKinds {
    fn of(content: &Content) -> Self {
        let plant = entry(content, "plant");
        let kind = |table: Option<&Content>| match table.and_then(|t| entry(t, "kind")) {
            Some(Content::Str(kind)) => Some(kind.clone()),
            _ => None,
        };
        PlantKinds {
            plant: kind(plant),
            surface: kind(plant.and_then(|p| entry(p, "surface"))),
            base: kind(plant.and_then(|p| entry(p, "base"))),
        }
    }

    /// For an unknown key `field` (`message` says so) of one of these tables
    /// that belongs to other kinds of it, the message that names them, as
    /// for the other tagged tables ([`check_kind`]).
    fn other_kinds_key(&self, field: &str, message: &str) -> Option<String> {
        if !message.starts_with(crate::schema::UNKNOWN_KEY) {
            return None;
        }
        let (table, key) = field.rsplit_once('.')?;
        let (kind, owners): (String, Vec<&'static str>) = match table {
            "plant" => {
                let schemas = crate::plant::plant_schemas();
                // the registry's first kind is the one a table that names none is of
                let default = schemas.first().map_or("", |s| s.kind);
                let kind = self.plant.clone().unwrap_or_else(|| default.to_string());
                let owners = schemas
                    .into_iter()
                    .filter(|s| s.table.fields.iter().any(|f| f.name == key))
                    .map(|s| s.kind)
                    .collect();
                (kind, owners)
            }
            "plant.surface" | "plant.base" => {
                let (kind, schema) = if table == "plant.surface" {
                    (&self.surface, crate::plant::SurfaceTable::schema())
                } else {
                    (&self.base, crate::plant::BaseTable::schema())
                };
                let kind = kind
                    .clone()
                    .unwrap_or_else(|| schema.default_kind.to_string());
                let owners = schema
                    .kinds
                    .into_iter()
                    .filter(|k| k.table.fields.iter().any(|f| f.name == key))
                    .map(|k| k.kind)
                    .collect();
                (kind, owners)
            }
            _ => return None,
        };
        if owners.is_empty() {
            return None;
        }
        let names: Vec<String> = owners.iter().map(|k| format!("{k:?}")).collect();
        Some(format!(
            "belongs to kind {}, not to this table's kind {kind:?}; set {table}.kind with it",
            names.join(" or ")
        ))
    }
}

/// The value of `key` in the table `content`, if it is a table holding it.
fn entry<'c>(content: &'c Content, key: &str) -> Option<&'c Content> {
    match content {
        Content::Map(entries) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
        _ => None,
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

/// The configuration's tables besides the plants' ([`crate::plant::plant_schemas`]),
/// each by the name of its Python class: `Config` (the top level),
/// `Controller`, `ControllerModel` (`controller.model`), `Schedule` (`controller.delta` and `controller.sigma`),
/// `Reference` and `Disturbance`.
pub fn table_schemas() -> Vec<(&'static str, crate::schema::TableSchema)> {
    use crate::schema::DeclaredTable;
    vec![
        ("Config", Config::table_schema()),
        ("Controller", ControllerConfig::table_schema()),
        ("ControllerModel", ModelConfig::table_schema()),
        ("Schedule", ScheduleConfig::table_schema()),
        ("Reference", ReferenceConfig::table_schema()),
        ("Disturbance", DisturbanceConfig::table_schema()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(text: &str) -> String {
        match Config::from_toml(text) {
            Err(Error::Config { field, message }) => format!("{field}: {message}"),
            other => panic!("{text}: expected a configuration error, got {other:?}"),
        }
    }

    #[test]
    fn a_plant_key_of_another_kind_names_the_kinds_it_belongs_to() {
        let disk = "[plant]\nkind = \"rolling-disk\"\nlengths = [1.0]\n";
        assert_eq!(
            message(disk),
            "plant.lengths: belongs to kind \"n-link-arm\", not to this table's kind \
             \"rolling-disk\"; set plant.kind with it (line 3)"
        );
        // the default kind, the paper's arm, has no `radius`; the disk has
        let arm = "[plant]\nradius = 0.3\n";
        let m = message(arm);
        assert!(
            m.starts_with("plant.radius: belongs to kind") && m.contains("\"rolling-disk\""),
            "{m}"
        );
        let plane = "[plant]\nkind = \"urdf\"\npath = \"a.urdf\"\ntip = \"t\"\n\
                     [plant.surface]\nkind = \"plane\"\nradius = 1.0\n";
        assert_eq!(
            message(plane),
            "plant.surface.radius: belongs to kind \"sphere\", not to this table's kind \
             \"plane\"; set plant.surface.kind with it (line 7)"
        );
        // a key of no kind is unknown, with the known ones
        let unknown = "[plant]\nkind = \"rolling-disk\"\nwheels = 3\n";
        assert!(message(unknown).starts_with("plant.wheels: unknown key"));
    }
}
