//! From the configuration's tables to the parts of a closed loop: the law
//! and its gains, the schedules, the reference, the disturbance, the
//! standalone controller's guard, and the run around a plant. Each is
//! validated as it is built; errors name the key.

use crate::closed_loop::{ClosedLoop, LoopState, Mode, Run};
use crate::config::{
    kind_name, Config, ControllerConfig, DisturbanceConfig, DisturbanceKind, IntegratorKind,
    LawKind, ModeKind, ReferenceConfig, ReferenceKind, ScheduleConfig, ScheduleKind,
};
use crate::config::{ModelKind, PlantConfig};
use crate::controller::law::{
    Adaptive, Admittance, ComputedTorque, Hybrid, Impedance, Parallel, Pd, Robust,
};
use crate::controller::{
    ControlLaw, Controller, ControllerState, ForcePi, GivenGains, Guard, Law, TaskGains,
};
use crate::dims::{Sizes, SizesAllocator};
use crate::disturbance::Disturbance;
use crate::error::{Error, Num, Result};
use crate::integrator::Integrator;
use crate::plant::Plant;
use crate::recorder::Signals;
use crate::reference::{Reference, Spline, Trajectory};
use crate::schedule::{Schedule, Shape};
use crate::schema::check_kind;
use crate::validate::{array5, count, matrix, positive, positive_definite, vector, whole};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U1};

/// The number of steps of `cfg.duration`, and the loop mode.
pub fn timing(cfg: &Config) -> Result<(u64, Mode)> {
    positive(cfg.dt, "dt")?;
    positive(cfg.duration, "duration")?;
    positive(cfg.max_state, "max_state")?;
    if cfg.record_every == 0 {
        return Err(Error::config("record_every", "0: must be at least 1"));
    }
    let (step, mode) = match cfg.mode {
        ModeKind::Continuous => (cfg.dt, Mode::Continuous),
        ModeKind::Sampled => {
            positive(cfg.control_period, "control_period")?;
            count(
                ("control_period", cfg.control_period),
                ("dt", cfg.dt),
                "substeps",
            )?;
            let substeps = whole(
                cfg.control_period / cfg.dt,
                "control_period",
                "a multiple of dt",
            )?;
            (
                cfg.control_period,
                Mode::Sampled {
                    substeps: substeps as usize,
                },
            )
        }
    };
    let step_key = match cfg.mode {
        ModeKind::Continuous => "dt",
        ModeKind::Sampled => "control_period",
    };
    count(("duration", cfg.duration), (step_key, step), "steps")?;
    let steps = whole(
        cfg.duration / step,
        "duration",
        "a multiple of the step (dt, or control_period in sampled mode)",
    )?;
    Ok((steps, mode))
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
    /// The validated controller; `held` is how many of the plant's
    /// constraints (the first rows of `J`) have their force controlled: all
    /// (holonomic), none (nonholonomic) or the surface's of a mixed plant,
    /// whose rolling rows get zero gains.
    pub fn build<S: Sizes>(
        &self,
        held: usize,
        dims: S,
    ) -> Result<(Controller<S>, ControllerState<S>)>
    where
        DefaultAllocator: SizesAllocator<S>,
    {
        let (n, r, c) = (dims.n(), dims.r(), dims.c());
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
            LawKind::Impedance => Law::Impedance(Impedance),
            LawKind::Hybrid => Law::Hybrid(Hybrid),
            LawKind::Admittance => Law::Admittance(Admittance),
            LawKind::Parallel => Law::Parallel(Parallel),
        };
        if self.model.kind == ModelKind::Nominal && !law.reads_model() {
            return Err(Error::config(
                "controller.model",
                format!(
                    "kind = \"nominal\", but the law {:?} reads no model of the plant (the paper's \
                     laws and PD use only bounds or their estimates): leave the model exact",
                    kind_name(&self.law)
                ),
            ));
        }
        if law.in_task_space() && (held == 0 || held != dims.c().value()) {
            return Err(Error::config(
                "controller.law",
                format!(
                    "{:?} controls the force across a holonomic constraint; this plant's \
                     constraint is not holonomic alone (nonholonomic or mixed)",
                    kind_name(&self.law)
                ),
            ));
        }
        let task = if law.in_task_space() {
            Some(self.task_gains(dims)?)
        } else {
            None
        };
        let c_hat0 = if self.c_hat0.is_empty() {
            [0.0; 5]
        } else {
            array5(&self.c_hat0, "controller.c_hat0")?
        };
        let force = if held > 0 {
            let k_lambda = held_rows(c, held, &self.k_lambda, "controller.K_lambda")?;
            let k_i = held_rows(c, held, &self.k_i, "controller.K_I")?;
            for i in 0..held {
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
            let default = ControllerConfig::default();
            unread_force_key("controller.K_lambda", &self.k_lambda, &default.k_lambda)?;
            unread_force_key("controller.K_I", &self.k_i, &default.k_i)?;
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
            task,
        };
        // The state holds as many estimates as the law adapts.
        let estimates = &c_hat0[..ctrl.law.estimates().min(crate::controller::law::BOUNDS)];
        Ok((ctrl, ControllerState::new(c, estimates)))
    }
}

/// The force key `key` of a plant none of whose constraints holds a force
/// (nonholonomic alone), which the loop does not read: passed left empty or
/// at its default (what a file written in full holds, as for a key of
/// another kind), an error otherwise, rather than a value dropped unread.
fn unread_force_key(key: &str, given: &[f64], default: &[f64]) -> Result<()> {
    if given.is_empty() || given == default {
        return Ok(());
    }
    Err(Error::config(
        key,
        "given, but this plant's constraints are all nonholonomic (rolling): it holds no \
         force to control, so the key is not read; leave it out or []",
    ))
}

/// A vector over the `c` constraints from `values`, given for the first
/// `held` of them (all: [`vector`]'s check; fewer: the rolling rows of a
/// mixed plant, zero), for the key `field`.
fn held_rows<C: Dim>(c: C, held: usize, values: &[f64], field: &str) -> Result<OVector<f64, C>>
where
    DefaultAllocator: Allocator<C>,
{
    if held == c.value() {
        return vector(c, values, field);
    }
    let given = vector::<nalgebra::Dyn>(nalgebra::Dyn(held), values, field)?;
    Ok(OVector::from_fn_generic(c, U1, |i, _| {
        given.as_slice().get(i).copied().unwrap_or(0.0)
    }))
}

impl ControllerConfig {
    /// The classical laws' validated gains for a plant of sizes `dims`: the
    /// rule's defaults are filled when the model's inertia at the start is
    /// known ([`TaskGains::set_start`]).
    fn task_gains<S: Sizes>(&self, dims: S) -> Result<TaskGains<S>>
    where
        DefaultAllocator: SizesAllocator<S>,
    {
        let (r, c) = (dims.r(), dims.c());
        let omega = positive(self.bandwidth, "controller.bandwidth")?;
        let zeta = positive(self.damping_ratio, "controller.damping_ratio")?;
        let along = |rows: &[Vec<f64>], key: &str| -> Result<Option<_>> {
            if rows.is_empty() {
                return Ok(None);
            }
            let m = matrix(r, rows, key)?;
            positive_definite(&m, key)?;
            Ok(Some(m))
        };
        let across = |v: &[f64], key: &str, zero_ok: bool| -> Result<Option<_>> {
            if v.is_empty() {
                return Ok(None);
            }
            let x = vector(c, v, key)?;
            for (i, &xi) in x.iter().enumerate() {
                let ok = xi.is_finite() && (xi > 0.0 || (zero_ok && xi == 0.0));
                if !ok {
                    let want = if zero_ok { ">= 0" } else { "> 0" };
                    return Err(Error::config(
                        format!("{key}[{i}]"),
                        format!("{}: must be finite and {want}", Num(xi)),
                    ));
                }
            }
            Ok(Some(x))
        };
        let given = GivenGains {
            k_t: along(&self.k_t, "controller.K_t")?,
            d_t: along(&self.d_t, "controller.D_t")?,
            k_n: across(&self.k_n, "controller.K_n", false)?,
            d_n: across(&self.d_n, "controller.D_n", true)?,
            m_a: across(&self.m_a, "controller.M_a", false)?,
            d_a: across(&self.d_a, "controller.D_a", false)?,
            k_a: across(&self.k_a, "controller.K_a", true)?,
        };
        Ok(TaskGains::new(omega, zeta, given, r, c))
    }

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
    /// The validated reference; `held` as for [`ControllerConfig::build`]
    /// (the desired force is over the held constraints).
    pub fn build<R: Dim, C: Dim>(&self, held: usize, (r, c): (R, C)) -> Result<Reference<R, C>>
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
        let lambda = if held > 0 {
            held_rows(c, held, &self.lambda_d, "reference.lambda_d")?
        } else {
            let default = ReferenceConfig::default().lambda_d;
            unread_force_key("reference.lambda_d", &self.lambda_d, &default)?;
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
pub type LoopParts<S> = (
    Controller<S>,
    ControllerState<S>,
    Reference<<S as Sizes>::R, <S as Sizes>::C>,
    Disturbance<<S as Sizes>::N>,
);

/// The validated controller, reference and disturbance of `cfg`; `held`
/// counts the plant's constraints whose force is controlled
/// ([`ControllerConfig::build`]).
pub fn loop_parts<S: Sizes>(cfg: &Config, held: usize, dims: S) -> Result<LoopParts<S>>
where
    DefaultAllocator: SizesAllocator<S>,
{
    let (controller, ctrl0) = cfg.controller.build(held, dims)?;
    let reference = cfg.reference.build(held, (dims.r(), dims.c()))?;
    let disturbance = cfg.disturbance.build(dims.n())?;
    Ok((controller, ctrl0, reference, disturbance))
}

/// A run and the number of steps its configured duration takes.
pub type RunAndSteps<Pl, S> = (Run<Pl, S>, u64);

/// A validated run of `plant` under `cfg`, with its initial full state, and
/// the number of steps `cfg.duration` takes.
pub fn build_run<Pl, S: Sizes>(
    cfg: &Config,
    plant: Pl,
    q0: &[f64],
    qdot0: &[f64],
) -> Result<RunAndSteps<Pl, S>>
where
    Pl: Plant<S> + 'static,
    DefaultAllocator: SizesAllocator<S>,
{
    let (steps, mode) = timing(cfg)?;
    let dims = plant.dims();
    let held = Pl::KIND.held(dims.c().value());
    let (mut controller, ctrl0, reference, disturbance) = loop_parts(cfg, held, dims)?;
    let q0 = vector(dims.n(), q0, "plant.q0")?;
    let qdot0 = vector(dims.n(), qdot0, "plant.qdot0")?;
    let (pos, nu) = plant.reduce(&q0, &qdot0)?;
    let model = controller_model(cfg, &plant, &mut controller, (&q0, &qdot0), (&pos, &nu))?;
    let integrator = match cfg.integrator {
        IntegratorKind::Euler => Integrator::Euler,
        IntegratorKind::SemiImplicitEuler => Integrator::SemiImplicitEuler,
        IntegratorKind::Rk4 => Integrator::Rk4,
    };
    let lp = ClosedLoop {
        plant,
        model,
        controller,
        reference,
        disturbance,
        integrator,
        dt: cfg.dt,
        mode,
        max_state: cfg.max_state,
        signals: Signals::parse(&cfg.signals)?,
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

/// A plant of any kind, as the registry builds it: the nominal model, before
/// it is known to be of the run's plant's type.
struct Captured;

impl crate::plant::Assembler for Captured {
    type Output = Box<dyn std::any::Any>;

    fn assemble<Pl, S: Sizes>(self, plant: Pl, _: &[f64], _: &[f64]) -> Result<Self::Output>
    where
        Pl: Plant<S> + 'static,
        Pl::Data: Send + Sync,
        DefaultAllocator: SizesAllocator<S>,
    {
        Ok(Box::new(plant))
    }
}

/// The model the controller of `cfg` reads, apart from the plant: the
/// nominal model ([`nominal_plant`]), built by the same registry as `plant`
/// and of its type; the plant itself (a copy, evaluated afresh) for a
/// classical law with the exact model; `None` where the controller reads the
/// plant's own terms (the paper's laws, PD, computed torque with the exact
/// model). The classical laws' default gains are filled from it at the start
/// `(q0, q0')`, whose reduced state `start` it must share.
#[allow(clippy::type_complexity)]
pub fn controller_model<Pl, S: Sizes>(
    cfg: &Config,
    plant: &Pl,
    controller: &mut Controller<S>,
    (q0, qdot0): (&OVector<f64, S::N>, &OVector<f64, S::N>),
    start: (&OVector<f64, S::P>, &OVector<f64, S::R>),
) -> Result<Option<Pl>>
where
    Pl: Plant<S> + 'static,
    DefaultAllocator: SizesAllocator<S>,
{
    let model = match nominal_plant(cfg)? {
        Some(table) => {
            let built = table.build(Captured, true).map_err(|e| match e {
                Error::Config { field, message } => {
                    let field = field.strip_prefix("plant.").unwrap_or(&field).to_string();
                    Error::config(format!("controller.model.plant.{field}"), message)
                }
                other => other,
            })?;
            let model = built.downcast::<Pl>().map_err(|_| {
                Error::config(
                    "controller.model.plant",
                    "gives a plant of other sizes than the plant's: a nominal model differs \
                     in its parameters, not in its coordinates",
                )
            })?;
            Some(*model)
        }
        None if controller.law.in_task_space() => Some(plant.clone()),
        None => None,
    };
    let Some(model) = model else {
        return Ok(None);
    };
    let (pos, nu) = model.measure(q0, qdot0)?;
    if (&pos, &nu) != start {
        return Err(Error::config(
            "controller.model.plant",
            "the nominal model tracks other coordinates than the plant (a URDF plant's \
             dependent joints differ at q0): name them in plant.dependent",
        ));
    }
    let terms = model.evaluate(&pos, &nu).map_err(|e| {
        Error::config(
            "controller.model",
            format!("the model cannot be evaluated at the plant's start: {e}"),
        )
    })?;
    controller.start_at(&terms)?;
    Ok(Some(model))
}

/// A run stops as diverged where a state component exceeds `max_state`: an
/// initial state beyond it is the key's error, before any step. The position
/// state comes from `plant.q0`, the reduced velocity from `plant.qdot0`, the
/// estimates from `controller.c_hat0`.
pub(super) fn within_max_state(bound: f64, pos: &[f64], nu: &[f64], c_hat: &[f64]) -> Result<()> {
    let parts = [
        ("plant.q0", pos),
        ("plant.qdot0", nu),
        ("controller.c_hat0", c_hat),
    ];
    for (key, v) in parts {
        if let Some(&x) = v.iter().find(|x| !(x.abs() <= bound)) {
            return Err(Error::config(
                key,
                format!(
                    "gives the initial state {}, beyond max_state = {}: a run stops as \
                     diverged where a state component exceeds it",
                    Num(x),
                    Num(bound)
                ),
            ));
        }
    }
    Ok(())
}

/// The simulated loop applies no torque limits: `controller.tau_max` is the
/// standalone controller's, and a simulation refuses it rather than run
/// without the limits it was given.
pub(crate) fn no_limits_in_a_simulation(c: &ControllerConfig) -> Result<()> {
    if c.tau_max.is_empty() {
        Ok(())
    } else {
        Err(Error::config(
            "controller.tau_max",
            "the simulated loop applies no torque limits: tau_max is for the standalone \
             controller (leave it empty in a simulation)",
        ))
    }
}

/// The table of the controller's nominal model: the plant's own, its keys
/// overridden by `[controller.model.plant]` (a URDF plant's `payload` 0
/// unless given there), every body's mass and rotational inertia scaled by
/// `controller.model`'s `mass_scale` and `inertia_scale`; `None` for the
/// exact model (the plant itself). Errors name `controller.model.*`.
pub fn nominal_plant(cfg: &Config) -> Result<Option<PlantConfig>> {
    let m = &cfg.controller.model;
    let mass = positive(m.mass_scale, "controller.model.mass_scale")?;
    let inertia = positive(m.inertia_scale, "controller.model.inertia_scale")?;
    if m.kind == ModelKind::Exact {
        let key = if mass != 1.0 {
            Some("mass_scale")
        } else if inertia != 1.0 {
            Some("inertia_scale")
        } else if !m.plant.0.is_empty() {
            Some("plant")
        } else {
            None
        };
        return match key {
            Some(key) => Err(Error::config(
                format!("controller.model.{key}"),
                "belongs to a nominal model: set controller.model.kind = \"nominal\"",
            )),
            None => Ok(None),
        };
    }
    let mut table =
        serde_json::to_value(&cfg.plant).map_err(|e| Error::config("plant", e.to_string()))?;
    let kind = cfg.plant.kind();
    if let serde_json::Value::Object(t) = &mut table {
        if kind == "urdf" {
            t.insert("payload".into(), 0.0.into());
        }
        for (key, value) in &m.plant.0 {
            if key == "kind" {
                return Err(Error::config(
                    "controller.model.plant.kind",
                    "a nominal model is of the plant's own kind",
                ));
            }
            merge(
                t.entry(key.clone()).or_insert(serde_json::Value::Null),
                value,
            );
        }
    }
    let text = serde_json::json!({ "plant": table }).to_string();
    let mut plant = Config::from_json(&text)
        .map_err(|e| match e {
            Error::Config { field, message } => Error::config(
                format!("controller.model.{field}"),
                format!("{message} (a key of the nominal model's plant table, kind {kind:?})"),
            ),
            other => other,
        })?
        .plant;
    scale_bodies(&mut plant, mass, inertia)?;
    Ok(Some(plant))
}

/// `value` written over `into`, a table key by key (so that `surface.offset`
/// keeps the surface's other keys).
fn merge(into: &mut serde_json::Value, value: &serde_json::Value) {
    match (into, value) {
        (serde_json::Value::Object(a), serde_json::Value::Object(b)) => {
            for (k, v) in b {
                merge(a.entry(k.clone()).or_insert(serde_json::Value::Null), v);
            }
        }
        (slot, v) => *slot = v.clone(),
    }
}

/// Every body's mass scaled by `mass` and its rotational inertia by
/// `inertia` in the plant table `p` (a point mass has none to scale).
fn scale_bodies(p: &mut PlantConfig, mass: f64, inertia: f64) -> Result<()> {
    if mass == 1.0 && inertia == 1.0 {
        return Ok(());
    }
    // a body's mass and its moment of inertia (or their scales)
    let body = |m: &mut f64, i: &mut f64| {
        *m *= mass;
        *i *= inertia;
    };
    match p {
        PlantConfig::TwoLinkCircle(t) => {
            t.m1 *= mass;
            t.m2 *= mass;
        }
        PlantConfig::NLinkArm(t) => t.masses.iter_mut().for_each(|m| *m *= mass),
        PlantConfig::CartOnRail(t) => body(&mut t.m, &mut t.inertia),
        PlantConfig::Trolley(t) => body(&mut t.m, &mut t.inertia),
        PlantConfig::KnifeEdge(t) => body(&mut t.m, &mut t.inertia),
        PlantConfig::UrdfRobot(t) => body(&mut t.mass_scale, &mut t.inertia_scale),
        PlantConfig::RollingDisk(t) if inertia == mass => t.m *= mass,
        PlantConfig::RollingDisk(_) => {
            return Err(Error::config(
                "controller.model.inertia_scale",
                "the rolling disk's moments of inertia follow from its mass and radius: scale \
                 both alike, or give the nominal m in controller.model.plant",
            ))
        }
        PlantConfig::PythonPlant(_) => {
            return Err(Error::config(
                "controller.model.mass_scale",
                "a python plant's masses are its callbacks': give its model as a plant of its own",
            ))
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{CartOnRailTable, KnifeEdgeTable, TrolleyTable, UrdfTable};

    /// `(m, inertia)` of a plant of one body, or the URDF's scales of both.
    fn body(p: &PlantConfig) -> (f64, f64) {
        match p {
            PlantConfig::CartOnRail(t) => (t.m, t.inertia),
            PlantConfig::Trolley(t) => (t.m, t.inertia),
            PlantConfig::KnifeEdge(t) => (t.m, t.inertia),
            PlantConfig::UrdfRobot(t) => (t.mass_scale, t.inertia_scale),
            _ => unreachable!("a plant of one body"),
        }
    }

    /// A controller's model scales each body's mass by `mass_scale` and its
    /// moment of inertia by `inertia_scale`, not one by the other's.
    #[test]
    fn the_model_scales_reach_each_body_s_mass_and_inertia() {
        let plants = [
            PlantConfig::CartOnRail(CartOnRailTable::default()),
            PlantConfig::Trolley(TrolleyTable::default()),
            PlantConfig::KnifeEdge(KnifeEdgeTable::default()),
            PlantConfig::UrdfRobot(UrdfTable::default()),
        ];
        for plant in plants {
            let mut scaled = plant.clone();
            scale_bodies(&mut scaled, 2.0, 3.0).unwrap();
            let ((m, i), (m2, i2)) = (body(&plant), body(&scaled));
            assert_eq!((m2, i2), (2.0 * m, 3.0 * i), "{}", plant.kind());
        }
    }
}
