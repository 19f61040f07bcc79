//! From the configuration's tables to the parts of a closed loop: the law
//! and its gains, the schedules, the reference, the disturbance, the
//! standalone controller's guard, and the run around a plant. Each is
//! validated as it is built; errors name the key.

use crate::closed_loop::{ClosedLoop, LoopState, Mode, Run};
use crate::config::{
    kind_name, Config, ControllerConfig, DisturbanceConfig, DisturbanceKind, IntegratorKind,
    LawKind, ModeKind, ReferenceConfig, ReferenceKind, ScheduleConfig, ScheduleKind,
};
use crate::controller::law::{Adaptive, ComputedTorque, Pd, Robust};
use crate::controller::{ControlLaw, Controller, ControllerState, ForcePi, Guard, Law};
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
        // The state holds as many estimates as the law adapts.
        let estimates = &c_hat0[..ctrl.law.estimates().min(crate::controller::law::BOUNDS)];
        Ok((ctrl, ControllerState::new(c, estimates)))
    }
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
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    let (steps, mode) = timing(cfg)?;
    let dims = plant.dims();
    let held = Pl::KIND.held(dims.c().value());
    let (controller, ctrl0, reference, disturbance) = loop_parts(cfg, held, dims)?;
    let q0 = vector(dims.n(), q0, "plant.q0")?;
    let qdot0 = vector(dims.n(), qdot0, "plant.qdot0")?;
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
