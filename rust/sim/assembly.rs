//! A plant kind's table to what a caller asks for around its plant: a
//! simulation, a standalone controller or an estimate of Property 2's
//! bounds. The plant files build plants; [`Assembly`] is what they hand them
//! to, so that they import nothing above them.

use super::parts::{build_run, no_limits_in_a_simulation, within_max_state};
use super::scale::{diagnose, run_passes, Diagnosis, CONTROLLER_BUILD, CONTROLLER_START, RUN};
use super::{Simulation, SimulationOf, StandaloneController, StandaloneControllerOf};
use crate::config::Config;
use crate::controller::Standalone;
use crate::dims::{Sizes, SizesAllocator};
use crate::error::{Error, Result};
use crate::live::Sections;
use crate::plant::property2::{estimate_bounds, BoundsEstimate, BoundsRequest};
use crate::plant::{Assembler, Plant};
use crate::recorder::Record;
use crate::validate::{positive, vector};
use nalgebra::{DefaultAllocator, OVector, U1};

/// The largest record a run may ask for (bytes): 4 GiB.
pub const MAX_RECORD_BYTES: f64 = 4.0 * (1u64 << 30) as f64;

/// What to build for a plant once its sizes are known.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A [`Simulation`].
    Simulation,
    /// A [`StandaloneController`].
    Controller,
    /// An estimate of Property 2's bounds for the configured plant.
    Bounds(BoundsRequest),
}

/// A simulation or a controller, behind its trait, or a bounds estimate.
pub enum Assembled {
    /// A simulation.
    Simulation(Box<dyn Simulation>),
    /// A standalone controller.
    Controller(Box<dyn StandaloneController>),
    /// Property 2's bounds estimated for the plant.
    Bounds(BoundsEstimate),
}

impl Assembled {
    /// The simulation (a logic error to ask for it after building a controller).
    pub fn simulation(self) -> Box<dyn Simulation> {
        match self {
            Assembled::Simulation(s) => s,
            _ => unreachable!("asked for a simulation"),
        }
    }

    /// The controller.
    pub fn controller(self) -> Box<dyn StandaloneController> {
        match self {
            Assembled::Controller(c) => c,
            _ => unreachable!("asked for a controller"),
        }
    }
}

/// Builds what `target` asks for around `plant`, with everything but the plant
/// from `cfg`: the one generic builder behind every plant kind (the bindings
/// use it for plants written in Python, whose failures are not diagnosed).
pub fn assemble<Pl, S: Sizes>(
    cfg: &Config,
    plant: Pl,
    q0: &[f64],
    qdot0: &[f64],
    target: Target,
) -> Result<Assembled>
where
    Pl: Plant<S> + 'static,
    Pl::Data: Send + Sync,
    DefaultAllocator: SizesAllocator<S>,
{
    let diagnosis = Diagnosis::none();
    Assembly {
        cfg,
        target,
        diagnosis,
    }
    .assemble(plant, q0, qdot0)
}

/// What a plant kind's table hands its plant to ([`Assembler`]): `target`
/// built around the plant with everything else from `cfg`.
pub struct Assembly<'a> {
    /// The configuration of everything but the plant.
    pub cfg: &'a Config,
    /// What to build.
    pub target: Target,
    /// How a failure at its start is explained.
    diagnosis: Diagnosis,
}

impl Assembler for Assembly<'_> {
    type Output = Assembled;

    fn assemble<Pl, S: Sizes>(self, plant: Pl, q0: &[f64], qdot0: &[f64]) -> Result<Assembled>
    where
        Pl: Plant<S> + 'static,
        Pl::Data: Send + Sync,
        DefaultAllocator: SizesAllocator<S>,
    {
        let Assembly {
            cfg,
            target,
            diagnosis,
        } = self;
        if let Target::Bounds(request) = &target {
            // the default region is centred on the position state of q0
            let dims = plant.dims();
            let q = vector(dims.n(), q0, "plant.q0")?;
            let qdot = OVector::<f64, S::N>::zeros_generic(dims.n(), U1);
            let (centre, _) = plant.measure(&q, &qdot)?;
            return Ok(Assembled::Bounds(estimate_bounds(
                &plant, request, &centre,
            )?));
        }
        let (run, steps) = build_run(cfg, plant, q0, qdot0)?;
        let rows = steps / cfg.record_every + 2;
        let d = run.closed_loop.plant.dims().counts();
        let bytes =
            rows as f64 * Record::row_bytes(d.n, d.m, d.r, d.c, run.closed_loop.signals) as f64;
        if matches!(target, Target::Simulation) && bytes > MAX_RECORD_BYTES {
            return Err(Error::config(
                    "record_every",
                    format!(
                        "{}: the run would record {rows} rows ({:.1} GiB, more than {:.0} GiB); record less often, or fewer signals",
                        cfg.record_every,
                        bytes / (1u64 << 30) as f64,
                        MAX_RECORD_BYTES / (1u64 << 30) as f64
                    ),
                ));
        }
        let guard = cfg.controller.guard(run.closed_loop.plant.dims().m())?;
        Ok(match target {
            Target::Simulation => {
                no_limits_in_a_simulation(&cfg.controller)?;
                let x = run.state();
                within_max_state(
                    cfg.max_state,
                    x.pos.as_slice(),
                    x.nu.as_slice(),
                    x.ctrl.c_hat.as_slice(),
                )?;
                let record = run.new_record(steps, cfg.record_every)?;
                Assembled::Simulation(Box::new(SimulationOf {
                    run,
                    steps,
                    record_every: cfg.record_every,
                    record,
                    small_pages: false,
                    sections: Sections::of(cfg),
                    diagnosis,
                }))
            }
            Target::Bounds(_) => unreachable!("estimated above"),
            Target::Controller => {
                let period = positive(cfg.control_period, "control_period")?;
                let state = run.state().ctrl.clone();
                let dims = run.closed_loop.plant.dims();
                let start = (
                    vector(dims.n(), q0, "plant.q0")?,
                    vector(dims.n(), qdot0, "plant.qdot0")?,
                );
                let lp = run.closed_loop;
                // The controller's model, where it has one of its own.
                let model = lp.model.unwrap_or(lp.plant);
                let mut standalone =
                    Standalone::new(model, lp.controller, lp.reference, state, period);
                standalone.guard = guard;
                Assembled::Controller(Box::new(StandaloneControllerOf {
                    standalone,
                    sections: Sections::of(cfg),
                    start,
                    diagnosis,
                }))
            }
        })
    }
}

fn dispatch(cfg: &Config, target: Target, diagnosis: Diagnosis) -> Result<Assembled> {
    let assembly = Assembly {
        cfg,
        target,
        diagnosis,
    };
    cfg.plant.build(assembly, false)
}

/// The simulation `cfg` describes, every field validated, its failures at
/// the start explained by `diagnosis` (see [`super::build`]).
pub(super) fn build_simulation(cfg: &Config, diagnosis: Diagnosis) -> Result<Box<dyn Simulation>> {
    Ok(dispatch(cfg, Target::Simulation, diagnosis)?.simulation())
}

/// Estimates Property 2's bounds `c1..c4` for the plant of `cfg` over the
/// region of `request` (see [`estimate_bounds`]).
pub fn estimate_plant_bounds(cfg: &Config, request: BoundsRequest) -> Result<BoundsEstimate> {
    match dispatch(cfg, Target::Bounds(request), Diagnosis::none())? {
        Assembled::Bounds(b) => Ok(b),
        _ => unreachable!("asked for bounds"),
    }
}

/// The standalone controller of `cfg`, its failures at the start explained
/// by `diagnosis` (see [`super::build_controller`]).
pub(super) fn build_standalone(
    cfg: &Config,
    diagnosis: Diagnosis,
) -> Result<Box<dyn StandaloneController>> {
    Ok(dispatch(cfg, Target::Controller, diagnosis)?.controller())
}

/// A run of `cfg` without a diagnosis of its own: a candidate that a
/// diagnosis tries.
pub(super) fn plain_simulation(cfg: &Config) -> Result<Box<dyn Simulation>> {
    build_simulation(cfg, Diagnosis::none())
}

/// A standalone controller of `cfg` without a diagnosis of its own.
pub(super) fn plain_standalone(cfg: &Config) -> Result<Box<dyn StandaloneController>> {
    build_standalone(cfg, Diagnosis::none())
}

/// Builds the simulation `cfg` describes, validating every field. A failure
/// at the run's start while a key is out of scale names the key.
pub fn build(cfg: &Config) -> Result<Box<dyn Simulation>> {
    build_simulation(cfg, Diagnosis::of(cfg))
        .map_err(|e| diagnose(cfg, e, RUN, |c| run_passes(c, 1, plain_simulation)))
}

/// Builds the standalone controller of `cfg`: its law, gains, reference and
/// initial states, with the configured plant as its model and
/// `control_period` as its default period.
/// A failure of its first call while a key is out of scale names the key;
/// so does a failure to build it, or to compute a torque at the configured
/// initial state.
pub fn build_controller(cfg: &Config) -> Result<Box<dyn StandaloneController>> {
    let plain = plain_standalone;
    let inner = build_standalone(cfg, Diagnosis::of(cfg))
        .map_err(|e| diagnose(cfg, e, CONTROLLER_BUILD, |c| plain(&c).map(|_| ())))?;
    // A torque at the configured initial state that a key's scale breaks is
    // that key's error now, where a file's line can still be given; any
    // other failure there is left to the first call.
    if let Err(e) = inner.torque_at_start() {
        let e = diagnose(cfg, e, CONTROLLER_START, |c| {
            plain(&c).and_then(|k| k.torque_at_start())
        });
        if let Error::Config { .. } = e {
            return Err(e);
        }
    }
    Ok(inner)
}
