//! From a configuration to a running simulation or a standalone controller,
//! whatever the plant: the one place where plant kinds are dispatched to
//! their sizes, behind object-safe traits the bindings use.

use crate::closed_loop::Run;
use crate::config::{build_run, loop_parts, positive, vector, Config};
use crate::controller::{ControllerState, Standalone};
use crate::dims::LoopAllocator;
use crate::error::{Error, Num, Result};
use crate::plant::property2::{estimate_bounds, BoundsEstimate, BoundsRequest};
use crate::plant::{ConstraintKind, Plant};
use crate::recorder::Record;
use nalgebra::{DefaultAllocator, Dim, OVector, U1, U5};
use std::sync::atomic::{AtomicBool, Ordering};

/// The sizes of a plant: `n` coordinates, `m` inputs, `r = n - l` reduced
/// coordinates, `c = l` constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sizes {
    /// Generalized coordinates.
    pub n: usize,
    /// Inputs.
    pub m: usize,
    /// Reduced coordinates.
    pub r: usize,
    /// Constraints.
    pub c: usize,
}

/// What can be read off a simulation between steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// Time (s).
    pub t: f64,
    /// `q`.
    pub q: Vec<f64>,
    /// `q'`.
    pub qdot: Vec<f64>,
    /// The torque held over the last period (sampled; zero before the first step).
    pub tau: Vec<f64>,
    /// The force the sensor reads now, `lambda(t-)` (sampled mode).
    pub lam: Vec<f64>,
    /// `int e_lambda dt`.
    pub e_int: Vec<f64>,
    /// `c_hat`.
    pub c_hat: [f64; 5],
}

/// A run of any plant, behind one interface.
pub trait Simulation: Send + Sync {
    /// The plant's sizes.
    fn sizes(&self) -> Sizes;
    /// Runs the rest of the configured duration and returns everything
    /// recorded (the record is moved out). A failure stops the run; the rows
    /// recorded up to it come back with the error.
    fn run_to_end(&mut self) -> (Record, Option<Error>);
    /// Advances `n` steps, recording as configured. On error the state stays
    /// at the last good step.
    fn step(&mut self, n: u64) -> Result<()>;
    /// Advances at most `n` of the remaining steps of the configured
    /// duration; `Ok(true)` once none remain. Long runs go in such chunks so
    /// that the caller can look for an interrupt in between.
    fn advance_chunk(&mut self, n: u64) -> Result<bool>;
    /// Ends a run: the current instant is appended and the record is moved
    /// out, with `error` (the failure that stopped the run, if any).
    fn finish(&mut self, error: Option<Error>) -> (Record, Option<Error>);
    /// Steps taken, and the configured total.
    fn progress(&self) -> (u64, u64);
    /// The current state.
    fn observe(&self) -> Result<Observation>;
    /// The current time (s).
    fn time(&self) -> f64;
    /// Back to time 0, the initial state, an empty record.
    fn reset(&mut self) -> Result<()>;
    /// Replaces the controller (keeping its current states), the reference
    /// and the disturbance with those of `cfg`, from the next step on.
    fn reconfigure(&mut self, cfg: &Config) -> Result<()>;
    /// What was recorded so far, plus the current instant: what a batch run
    /// ending now returns.
    fn result(&self) -> Result<Record>;
    /// What was recorded so far.
    fn record(&self) -> &Record;
    /// Keeps the record off huge pages, for a simulation stepped against a
    /// clock (see [`Record::on_small_pages`]); a run to the end is faster on them.
    fn on_small_pages(&mut self) -> Result<()>;
}

/// A standalone controller of any plant, behind one interface.
pub trait DynController: Send + Sync {
    /// The plant's sizes.
    fn sizes(&self) -> Sizes;
    /// The default period (s).
    fn period(&self) -> f64;
    /// Writes the torque for time `t` and the measurements into `tau`, then
    /// advances the controller's states over `period`. Slices of other sizes
    /// than the plant's are an [`Error::Input`].
    fn update(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        period: f64,
        tau: &mut [f64],
    ) -> Result<()>;
    /// Back to the initial states.
    fn reset(&mut self);
    /// `(int e_lambda dt, c_hat)`.
    fn state(&self) -> (Vec<f64>, [f64; 5]);
    /// Sets the states; `e_int` must have `c` entries.
    fn set_state(&mut self, e_int: &[f64], c_hat: &[f64; 5]) -> Result<()>;
    /// Replaces the law, gains and reference with those of `cfg`.
    fn reconfigure(&mut self, cfg: &Config) -> Result<()>;
}

struct Sim<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    run: Run<Pl, N, M, R, C, P>,
    steps: u64,
    record_every: u64,
    record: Record,
    small_pages: bool,
}

fn is_holonomic<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>() -> bool
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    Pl::KIND == ConstraintKind::Holonomic
}

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> Simulation for Sim<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P> + 'static,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
    Run<Pl, N, M, R, C, P>: Send + Sync,
{
    fn sizes(&self) -> Sizes {
        self.run.closed_loop.plant.dims().sizes()
    }

    fn run_to_end(&mut self) -> (Record, Option<Error>) {
        let out = self.advance_chunk(u64::MAX);
        self.finish(out.err())
    }

    fn step(&mut self, n: u64) -> Result<()> {
        let (taken, total) = (self.run.steps_taken(), self.steps);
        if n > total - taken {
            return Err(past_the_duration(n, taken, total, self.run.time()));
        }
        self.run.advance(n, self.record_every, &mut self.record)
    }

    fn advance_chunk(&mut self, n: u64) -> Result<bool> {
        let remaining = self.steps.saturating_sub(self.run.steps_taken());
        let n = n.min(remaining);
        self.run.advance(n, self.record_every, &mut self.record)?;
        Ok(n == remaining)
    }

    fn finish(&mut self, error: Option<Error>) -> (Record, Option<Error>) {
        let error = match error {
            Some(e) => Some(e),
            None => self.run.finish(&mut self.record).err(),
        };
        (std::mem::take(&mut self.record), error)
    }

    fn progress(&self) -> (u64, u64) {
        (self.run.steps_taken(), self.steps)
    }

    fn observe(&self) -> Result<Observation> {
        let x = self.run.state();
        let terms = self.run.terms()?;
        Ok(Observation {
            t: self.run.time(),
            q: terms.q.as_slice().to_vec(),
            qdot: terms.qdot.as_slice().to_vec(),
            tau: self.run.held_torque().as_slice().to_vec(),
            lam: self.run.measured_force().as_slice().to_vec(),
            e_int: x.ctrl.e_int.as_slice().to_vec(),
            c_hat: x.ctrl.c_hat.into(),
        })
    }

    fn time(&self) -> f64 {
        self.run.time()
    }

    fn reset(&mut self) -> Result<()> {
        self.run.reset()?;
        self.record = self.run.new_record(self.steps, self.record_every)?;
        if self.small_pages {
            self.record.on_small_pages()?;
        }
        Ok(())
    }

    fn reconfigure(&mut self, cfg: &Config) -> Result<()> {
        let lp = &mut self.run.closed_loop;
        let (controller, _, reference, disturbance) =
            loop_parts(cfg, is_holonomic::<Pl, N, M, R, C, P>(), lp.plant.dims())?;
        lp.controller = controller;
        lp.reference = reference;
        lp.disturbance = disturbance;
        Ok(())
    }

    fn result(&self) -> Result<Record> {
        // Room for the current instant, which `finish` appends.
        let mut rec = self.record.copy_with_room(1)?;
        self.run.finish(&mut rec)?;
        Ok(rec)
    }

    fn record(&self) -> &Record {
        &self.record
    }

    fn on_small_pages(&mut self) -> Result<()> {
        self.small_pages = true;
        self.record.on_small_pages()
    }
}

/// A stepped simulation stops at its configured duration: its record was
/// sized for that, and a record growing without end would take the process's
/// memory. The error says how to go on.
#[cold]
fn past_the_duration(n: u64, taken: u64, total: u64, t: f64) -> Error {
    let left = total - taken;
    let message = if left == 0 {
        format!("the configured duration has been stepped ({total} periods, t = {} s); reset() starts over, and a longer duration steps further", Num(t))
    } else {
        format!("{n} periods would pass the configured duration: {left} of its {total} periods are left")
    };
    Error::Input {
        what: "step".into(),
        message,
    }
}

struct Ctrl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>(Standalone<Pl, N, M, R, C, P>)
where
    DefaultAllocator: LoopAllocator<N, M, R, C, P>;

impl<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> DynController for Ctrl<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P> + 'static,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
    Standalone<Pl, N, M, R, C, P>: Send + Sync,
{
    fn sizes(&self) -> Sizes {
        self.0.plant.dims().sizes()
    }

    fn period(&self) -> f64 {
        self.0.period
    }

    #[inline]
    fn update(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        period: f64,
        tau: &mut [f64],
    ) -> Result<()> {
        let d = self.0.plant.dims();
        let out = self.0.update(
            t,
            &OVector::from_column_slice_generic(d.n, U1, q),
            &OVector::from_column_slice_generic(d.n, U1, qdot),
            &OVector::from_column_slice_generic(d.c, U1, lam),
            period,
        )?;
        tau.copy_from_slice(out.as_slice());
        Ok(())
    }

    fn reset(&mut self) {
        self.0.reset();
    }

    fn state(&self) -> (Vec<f64>, [f64; 5]) {
        (
            self.0.state.e_int.as_slice().to_vec(),
            self.0.state.c_hat.into(),
        )
    }

    fn set_state(&mut self, e_int: &[f64], c_hat: &[f64; 5]) -> Result<()> {
        self.0.state = ControllerState {
            e_int: vector(self.0.plant.dims().c, e_int, "e_int")?,
            c_hat: vector(U5, c_hat, "c_hat")?,
        };
        Ok(())
    }

    fn reconfigure(&mut self, cfg: &Config) -> Result<()> {
        let (controller, _, reference, _) = loop_parts(
            cfg,
            is_holonomic::<Pl, N, M, R, C, P>(),
            self.0.plant.dims(),
        )?;
        self.0.controller = controller;
        self.0.reference = reference;
        Ok(())
    }
}

/// The largest record a run may ask for (bytes): 4 GiB.
pub const MAX_RECORD_BYTES: f64 = 4.0 * (1u64 << 30) as f64;

/// What to build for a plant once its sizes are known.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A [`Simulation`].
    Simulation,
    /// A [`DynController`].
    Controller,
    /// An estimate of Property 2's bounds for the configured plant.
    Bounds(BoundsRequest),
}

/// A simulation or a controller, behind its trait, or a bounds estimate.
pub enum Assembled {
    /// A simulation.
    Simulation(Box<dyn Simulation>),
    /// A standalone controller.
    Controller(Box<dyn DynController>),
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
    pub fn controller(self) -> Box<dyn DynController> {
        match self {
            Assembled::Controller(c) => c,
            _ => unreachable!("asked for a controller"),
        }
    }
}

/// Builds what `target` asks for around `plant`, with everything but the plant
/// from `cfg`: the one generic builder behind every plant kind (the bindings
/// use it for plants written in Python).
pub fn assemble<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>(
    cfg: &Config,
    plant: Pl,
    q0: &[f64],
    qdot0: &[f64],
    target: Target,
) -> Result<Assembled>
where
    Pl: Plant<N, M, R, C, P> + 'static,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
    Run<Pl, N, M, R, C, P>: Send + Sync,
    Standalone<Pl, N, M, R, C, P>: Send + Sync,
{
    if let Target::Bounds(request) = &target {
        return Ok(Assembled::Bounds(estimate_bounds(&plant, request)?));
    }
    let (run, steps) = build_run(cfg, plant, q0, qdot0)?;
    let rows = steps / cfg.record_every + 2;
    let d = run.closed_loop.plant.dims().sizes();
    let bytes = rows as f64 * Record::row_bytes(d.n, d.m, d.r, d.c, run.closed_loop.signals) as f64;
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
    Ok(match target {
        Target::Simulation => {
            let record = run.new_record(steps, cfg.record_every)?;
            Assembled::Simulation(Box::new(Sim {
                run,
                steps,
                record_every: cfg.record_every,
                record,
                small_pages: false,
            }))
        }
        Target::Bounds(_) => unreachable!("estimated above"),
        Target::Controller => {
            let period = positive(cfg.control_period, "control_period")?;
            let state = run.state().ctrl.clone();
            let lp = run.closed_loop;
            Assembled::Controller(Box::new(Ctrl(Standalone::new(
                lp.plant,
                lp.controller,
                lp.reference,
                state,
                period,
            ))))
        }
    })
}

fn dispatch(cfg: &Config, target: Target) -> Result<Assembled> {
    cfg.plant.assemble(cfg, target)
}

/// Builds the simulation `cfg` describes, validating every field.
pub fn build(cfg: &Config) -> Result<Box<dyn Simulation>> {
    Ok(dispatch(cfg, Target::Simulation)?.simulation())
}

/// Estimates Property 2's bounds `c1..c4` for the plant of `cfg` over the
/// region of `request` (see [`estimate_bounds`]).
pub fn estimate_plant_bounds(cfg: &Config, request: BoundsRequest) -> Result<BoundsEstimate> {
    match dispatch(cfg, Target::Bounds(request))? {
        Assembled::Bounds(b) => Ok(b),
        _ => unreachable!("asked for bounds"),
    }
}

/// Builds the standalone controller of `cfg`: its law, gains, reference and
/// initial states, with the configured plant as its model and
/// `control_period` as its default period.
pub fn build_controller(cfg: &Config) -> Result<Box<dyn DynController>> {
    Ok(dispatch(cfg, Target::Controller)?.controller())
}

/// Runs `sim` to its end in chunks of `chunk` steps, stopping early (with
/// what it recorded and no error) when `cancel` is set. Returns whether it
/// was cancelled.
pub fn run_cancellable(
    sim: &mut dyn Simulation,
    chunk: u64,
    cancel: &AtomicBool,
) -> ((Record, Option<Error>), bool) {
    loop {
        match sim.advance_chunk(chunk) {
            Ok(true) => return (sim.finish(None), false),
            Ok(false) if cancel.load(Ordering::Relaxed) => return (sim.finish(None), true),
            Ok(false) => {}
            Err(e) => return (sim.finish(Some(e)), false),
        }
    }
}

/// The most threads [`run_many`] starts: a pool far larger than the machine's
/// cores only spends its time creating threads (100 000 took 107 s).
pub const MAX_THREADS: usize = 1024;

/// Checks a thread count for [`run_many`]: `None` (one per core) or 1 to
/// [`MAX_THREADS`].
pub fn check_threads(threads: Option<usize>) -> Result<()> {
    match threads {
        Some(0) => Err(Error::config("threads", "0: needs at least one thread")),
        Some(n) if n > MAX_THREADS => Err(Error::config(
            "threads",
            format!("{n}: at most {MAX_THREADS} threads (None: one per core)"),
        )),
        _ => Ok(()),
    }
}

/// Runs every simulation on a pool of `threads` threads (default: one per
/// core; see [`check_threads`]), in chunks that look at `cancel` between
/// them. The results come back in order, each exactly what a run alone gives.
pub fn run_many(
    sims: Vec<Box<dyn Simulation>>,
    threads: Option<usize>,
    cancel: &AtomicBool,
) -> Result<Vec<(Record, Option<Error>)>> {
    use rayon::prelude::*;
    check_threads(threads)?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| Error::config("threads", e.to_string()))?;
    Ok(pool.install(|| {
        sims.into_par_iter()
            .map(|mut s| run_cancellable(s.as_mut(), 4096, cancel).0)
            .collect()
    }))
}

/// Parses, builds and runs a JSON configuration.
pub fn simulate_json(text: &str) -> Result<(Record, Option<Error>)> {
    let cfg = Config::from_json(text)?;
    let mut sim = build(&cfg)?;
    Ok(sim.run_to_end())
}
