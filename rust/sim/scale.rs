//! A configuration that validates but is badly scaled: a plant or controller
//! key of a magnitude that double precision cannot carry beside the other
//! numbers (`plant.m = 1e300`, `controller.K_lambda = 1e300`). Its run fails
//! at its start on a derived matrix or a state that overflows, which names
//! nothing the user wrote; the diagnosis here names the key.
//!
//! The rule: when a run (or a standalone controller's first call) fails
//! within its first [`START_STEPS`] steps with a singular matrix or a
//! divergence, each plant or controller number beyond [`SCALE`] in magnitude
//! (or below its inverse, zero aside) is set to 1 in turn (a list whose
//! largest entry is one divided by it), most extreme first; the first change
//! with which the same steps pass is named in a [`Error::Config`]. A tiny
//! number with which the run, at zero, is valid and fails alike is no
//! suspect: it acts as the zero it nearly is. Where none
//! does, the failure is genuine and its error is kept as it is (the
//! trolley's heading singularity, say). A run that works is never touched:
//! the diagnosis runs only on a failure, on copies.

use super::{Counts, Observation, Simulation, StandaloneController};
use crate::config::Config;
use crate::controller::{DriftRecord, Status};
use crate::error::{Error, Num, Result};
use crate::recorder::Record;
use serde_json::Value;

/// A failure within this many steps (or control periods) of the start is
/// diagnosed; later ones are the dynamics', not the configuration's scale.
pub const START_STEPS: u64 = 10;

/// A number beyond this magnitude, or nonzero below `1 / SCALE`, is a suspect.
pub const SCALE: f64 = 1e6;

/// The sections whose numbers are suspects.
const SECTIONS: [&str; 2] = ["plant", "controller"];

/// One change tried: the key, its JSON pointer, the value put there, and
/// how the message describes the key's value and the change.
struct Suspect {
    key: String,
    pointer: String,
    replacement: Value,
    value: String,
    change: String,
    extremity: f64,
    /// For a tiny suspect, the key at zero: where the run fails just the
    /// same with it, the value acts as the zero it nearly is (a position
    /// 1e-300 off the origin) and its scale is not the cause.
    zero: Option<Value>,
}

/// How far `x` is from 1 in orders of magnitude; 0 for zero.
fn extremity(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        0.0
    } else {
        x.abs().log10().abs()
    }
}

fn is_suspect(x: f64) -> bool {
    extremity(x) > SCALE.log10()
}

/// A JSON pointer's part for the object key `k`.
fn escaped(k: &str) -> String {
    k.replace('~', "~0").replace('/', "~1")
}

/// The numbers of `v` (a list of numbers, or of lists of numbers), or `None`.
fn numbers(v: &[Value]) -> Option<Vec<f64>> {
    let mut out = Vec::new();
    for item in v {
        match item {
            Value::Number(n) => out.push(n.as_f64()?),
            Value::Array(row) => {
                for x in row {
                    out.push(x.as_f64()?);
                }
            }
            _ => return None,
        }
    }
    Some(out)
}

/// `v` divided by `by`, entry by entry (a list, or a list of lists).
fn divided(v: &Value, by: f64) -> Value {
    match v {
        Value::Number(n) => n
            .as_f64()
            .and_then(|x| serde_json::Number::from_f64(x / by))
            .map_or(Value::Null, Value::Number),
        Value::Array(items) => Value::Array(items.iter().map(|x| divided(x, by)).collect()),
        other => other.clone(),
    }
}

/// Every suspect under `v`, whose key is `key` and pointer `pointer`.
fn collect(v: &Value, key: &str, pointer: &str, out: &mut Vec<Suspect>) {
    match v {
        Value::Number(n) => {
            if let Some(x) = n.as_f64().filter(|&x| is_suspect(x)) {
                out.push(Suspect {
                    key: key.to_string(),
                    pointer: pointer.to_string(),
                    replacement: Value::from(x.signum()),
                    value: Num(x).to_string(),
                    change: format!("{key} = {}", x.signum()),
                    extremity: extremity(x),
                    zero: (x.abs() < 1.0).then(|| Value::from(0.0)),
                });
            }
        }
        Value::Object(map) => {
            for (k, item) in map {
                collect(
                    item,
                    &format!("{key}.{k}"),
                    &format!("{pointer}/{}", escaped(k)),
                    out,
                );
            }
        }
        Value::Array(items) => {
            let Some(xs) = numbers(items) else {
                return;
            };
            let Some(largest) = xs
                .iter()
                .copied()
                .max_by(|a, b| a.abs().total_cmp(&b.abs()))
            else {
                return;
            };
            if !is_suspect(largest) && !xs.iter().any(|&x| is_suspect(x)) {
                return;
            }
            let flat = items.iter().all(Value::is_number);
            if flat {
                for (i, item) in items.iter().enumerate() {
                    collect(item, &format!("{key}[{i}]"), &format!("{pointer}/{i}"), out);
                }
            }
            // The whole list out of scale; a moderate list with one extreme
            // entry has that entry as its suspect.
            if (items.len() > 1 || !flat) && is_suspect(largest) {
                let scale = largest.abs();
                out.push(Suspect {
                    key: key.to_string(),
                    pointer: pointer.to_string(),
                    replacement: divided(v, scale),
                    value: format!("its largest entry {}", Num(largest)),
                    change: format!("{key} divided by {}", Num(scale)),
                    extremity: xs.iter().map(|&x| extremity(x)).fold(0.0, f64::max),
                    // every entry divided by infinity: the list at zero
                    zero: (scale < 1.0).then(|| divided(v, f64::INFINITY)),
                });
            }
        }
        _ => {}
    }
}

/// The suspects of `cfg`, most extreme first.
fn suspects(root: &Value) -> Vec<Suspect> {
    let mut out = Vec::new();
    for section in SECTIONS {
        if let Some(v) = root.get(section) {
            collect(v, section, &format!("/{section}"), &mut out);
        }
    }
    // stable: at equal extremity, the file's order
    out.sort_by(|a, b| b.extremity.total_cmp(&a.extremity));
    out
}

/// `err`, or the [`Error::Config`] naming the key whose change to a moderate
/// value lets `passes` succeed (see the module's rule). `what` says what
/// failed ("the run fails at its start").
fn diagnose(cfg: &Config, err: Error, what: &str, passes: impl Fn(Config) -> Result<()>) -> Error {
    if !matches!(err, Error::Singular { .. } | Error::Diverged { .. }) {
        return err;
    }
    let Ok(root) = serde_json::to_value(cfg) else {
        return err;
    };
    let with = |pointer: &str, value: &Value| {
        let mut changed = root.clone();
        *changed.pointer_mut(pointer)? = value.clone();
        Config::from_json(&changed.to_string()).ok()
    };
    for s in suspects(&root) {
        if let Some(zero) = &s.zero {
            // valid at zero, and failing there as a run does (not refused)
            let alike = |c| {
                matches!(
                    passes(c),
                    Err(Error::Singular { .. } | Error::Diverged { .. })
                )
            };
            if with(&s.pointer, zero).is_some_and(alike) {
                continue;
            }
        }
        let Some(candidate) = with(&s.pointer, &s.replacement) else {
            continue;
        };
        if passes(candidate).is_ok() {
            return Error::config(
                s.key,
                format!(
                    "{}: out of scale: with it {what} ({err}); with {} it does not \
                     (double precision cannot carry this value beside the configuration's \
                     other numbers)",
                    s.value, s.change
                ),
            );
        }
    }
    err
}

/// Builds the simulation `cfg` describes, validating every field. A failure
/// at the run's start while a key is out of scale names the key.
pub fn build(cfg: &Config) -> Result<Box<dyn Simulation>> {
    diagnosed(cfg, super::assembly::build_plain(cfg))
}

/// Builds the standalone controller of `cfg`: its law, gains, reference and
/// initial states, with the configured plant as its model and
/// `control_period` as its default period.
/// A failure of its first call while a key is out of scale names the key.
pub fn build_controller(cfg: &Config) -> Result<Box<dyn StandaloneController>> {
    diagnosed_controller(cfg, super::assembly::build_controller_plain(cfg))
}

/// Whether the run of `cfg` builds and takes its first `steps` steps (its
/// last instant too, where that is all of them), or the error that stops it.
fn run_passes(mut cfg: Config, steps: u64) -> Result<()> {
    // a record of a few rows: only whether the steps pass matters
    cfg.record_every = u64::MAX / 4;
    let mut sim = super::assembly::build_plain(&cfg)?;
    let total = sim.progress().1;
    let steps = steps.min(total);
    sim.step(steps)?;
    match steps < total {
        true => Ok(()),
        false => sim.finish(None).1.map_or(Ok(()), Err),
    }
}

/// A [`Simulation`] whose failures at its start are diagnosed against its
/// configuration.
pub(super) struct Diagnosed {
    inner: Box<dyn Simulation>,
    /// `None` once a live change could not be followed: no diagnosis then.
    cfg: Option<Config>,
}

const RUN: &str = "the run fails at its start";

/// The simulation of `cfg`, its failures at the start diagnosed; a failure
/// to build (the first evaluation in sampled mode) is diagnosed here.
pub(super) fn diagnosed(
    cfg: &Config,
    built: Result<Box<dyn Simulation>>,
) -> Result<Box<dyn Simulation>> {
    match built {
        Ok(inner) => Ok(Box::new(Diagnosed {
            inner,
            cfg: Some(cfg.clone()),
        })),
        Err(e) => Err(diagnose(cfg, e, RUN, |c| run_passes(c, 1))),
    }
}

impl Diagnosed {
    /// `e`, diagnosed where the run failed within its first steps.
    #[cold]
    fn explain(&self, e: Error) -> Error {
        let taken = self.inner.progress().0;
        match &self.cfg {
            Some(cfg) if taken < START_STEPS => diagnose(cfg, e, RUN, |c| run_passes(c, taken + 1)),
            _ => e,
        }
    }
}

impl Simulation for Diagnosed {
    fn sizes(&self) -> Counts {
        self.inner.sizes()
    }
    fn run_to_end(&mut self) -> (Record, Option<Error>) {
        let (rec, e) = self.inner.run_to_end();
        (rec, e.map(|e| self.explain(e)))
    }
    fn step(&mut self, n: u64) -> Result<()> {
        self.inner.step(n).map_err(|e| self.explain(e))
    }
    fn advance_chunk(&mut self, n: u64) -> Result<bool> {
        self.inner.advance_chunk(n).map_err(|e| self.explain(e))
    }
    fn finish(&mut self, error: Option<Error>) -> (Record, Option<Error>) {
        // an error handed in was explained where it arose
        let handed = error.is_some();
        let (rec, e) = self.inner.finish(error);
        match e {
            Some(e) if !handed => (rec, Some(self.explain(e))),
            e => (rec, e),
        }
    }
    fn progress(&self) -> (u64, u64) {
        self.inner.progress()
    }
    fn observe(&self) -> Result<Observation> {
        self.inner.observe()
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn reset(&mut self) -> Result<()> {
        self.inner.reset().map_err(|e| self.explain(e))
    }
    fn reconfigure(&mut self, cfg: &Config) -> Result<()> {
        self.inner.reconfigure(cfg)?;
        self.cfg = self.cfg.take().map(|old| Config {
            controller: cfg.controller.clone(),
            reference: cfg.reference.clone(),
            disturbance: cfg.disturbance.clone(),
            ..old
        });
        Ok(())
    }
    fn set_value(&mut self, key: &str, value: &str) -> Result<()> {
        self.inner.set_value(key, value)?;
        // the configuration the diagnosis reruns follows the live change
        self.cfg = self
            .cfg
            .take()
            .and_then(|old| with_json_value(&old, key, value).ok());
        Ok(())
    }
    fn result(&self) -> Result<Record> {
        self.inner.result()
    }
    fn record(&self) -> &Record {
        self.inner.record()
    }
    fn on_small_pages(&mut self) -> Result<()> {
        self.inner.on_small_pages()
    }
}

/// `cfg` with the dotted `key` set to the JSON text `value`.
fn with_json_value(cfg: &Config, key: &str, value: &str) -> Result<Config> {
    let bad = || Error::config(key, "not a key of the configuration");
    let mut root = serde_json::to_value(cfg).map_err(|_| bad())?;
    let value: Value = serde_json::from_str(value).map_err(|_| bad())?;
    let pointer: String = key.split('.').map(|k| format!("/{}", escaped(k))).collect();
    *root.pointer_mut(&pointer).ok_or_else(bad)? = value;
    Config::from_json(&root.to_string())
}

/// A [`StandaloneController`] whose first call's failure (since it was built
/// or reset) is diagnosed against its configuration.
pub(super) struct DiagnosedController {
    inner: Box<dyn StandaloneController>,
    /// `None` once a live change could not be followed: no diagnosis then.
    cfg: Option<Config>,
    started: bool,
}

const CONTROLLER: &str = "the controller's first torque fails";
const CONTROLLER_BUILD: &str = "the controller cannot be built";
const CONTROLLER_START: &str = "the controller's torque at the configured initial state fails";

/// The standalone controller of `cfg`, its first call diagnosed; a failure
/// to build, or to compute a torque at the configured initial state, is
/// diagnosed here.
pub(super) fn diagnosed_controller(
    cfg: &Config,
    built: Result<Box<dyn StandaloneController>>,
) -> Result<Box<dyn StandaloneController>> {
    let inner = built.map_err(|e| {
        diagnose(cfg, e, CONTROLLER_BUILD, |c| {
            super::assembly::build_controller_plain(&c).map(|_| ())
        })
    })?;
    // A torque at the configured initial state that a key's scale breaks is
    // that key's error now, where a file's line can still be given; any
    // other failure there is left to the first call.
    if let Err(e) = inner.torque_at_start() {
        let e = diagnose(cfg, e, CONTROLLER_START, |c| {
            super::assembly::build_controller_plain(&c).and_then(|k| k.torque_at_start())
        });
        if let Error::Config { .. } = e {
            return Err(e);
        }
    }
    Ok(Box::new(DiagnosedController {
        inner,
        cfg: Some(cfg.clone()),
        started: false,
    }))
}

impl DiagnosedController {
    /// The outcome of a call, diagnosed if it is the first and failed:
    /// `call` is made again on a fresh controller of each candidate.
    #[inline]
    fn checked<T>(
        &mut self,
        out: Result<T>,
        call: impl Fn(&mut dyn StandaloneController) -> Result<T>,
    ) -> Result<T> {
        match out {
            Ok(v) => {
                self.started = true;
                Ok(v)
            }
            Err(e) => match &self.cfg {
                Some(cfg) if !self.started => Err(diagnose(cfg, e, CONTROLLER, |c| {
                    super::assembly::build_controller_plain(&c)
                        .and_then(|mut k| call(k.as_mut()))
                        .map(|_| ())
                })),
                _ => Err(e),
            },
        }
    }
}

impl StandaloneController for DiagnosedController {
    fn sizes(&self) -> Counts {
        self.inner.sizes()
    }
    fn period(&self) -> f64 {
        self.inner.period()
    }
    fn update(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        period: f64,
        tau: &mut [f64],
    ) -> Result<Status> {
        let out = self.inner.update(t, q, qdot, lam, period, tau);
        let m = tau.len();
        // the candidates' buffers are made only where a first call failed
        self.checked(out, |k| {
            k.update(t, q, qdot, lam, period, &mut vec![0.0; m])
        })
    }
    fn torque(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        tau: &mut [f64],
    ) -> Result<Status> {
        let out = self.inner.torque(t, q, qdot, lam, tau);
        let m = tau.len();
        self.checked(out, |k| k.torque(t, q, qdot, lam, &mut vec![0.0; m]))
    }
    fn advance(&mut self, period: f64) -> Result<()> {
        self.inner.advance(period)
    }
    fn rates(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        lam: &[f64],
        tau: &mut [f64],
        e_int_rate: &mut [f64],
        c_hat_rate: &mut [f64],
    ) -> Result<Status> {
        let out = self
            .inner
            .rates(t, q, qdot, lam, tau, e_int_rate, c_hat_rate);
        let (m, c) = (tau.len(), e_int_rate.len());
        self.checked(out, |k| {
            let (mut a, mut b, mut r) = (vec![0.0; m], vec![0.0; c], [0.0; 5]);
            k.rates(t, q, qdot, lam, &mut a, &mut b, &mut r)
        })
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.started = false;
    }
    fn state(&self) -> (Vec<f64>, [f64; 5]) {
        self.inner.state()
    }
    fn state_into(&self, e_int: &mut [f64], c_hat: &mut [f64]) -> Result<()> {
        self.inner.state_into(e_int, c_hat)
    }
    fn set_state(&mut self, e_int: &[f64], c_hat: &[f64; 5]) -> Result<()> {
        self.inner.set_state(e_int, c_hat)
    }
    fn saturations(&self) -> u64 {
        self.inner.saturations()
    }
    fn drift_record(&self) -> DriftRecord {
        self.inner.drift_record()
    }
    fn drift_tol(&self) -> f64 {
        self.inner.drift_tol()
    }
    fn reconfigure(&mut self, cfg: &Config) -> Result<()> {
        self.inner.reconfigure(cfg)?;
        self.cfg = self.cfg.take().map(|old| Config {
            controller: cfg.controller.clone(),
            reference: cfg.reference.clone(),
            ..old
        });
        Ok(())
    }
    fn set_value(&mut self, key: &str, value: &str) -> Result<()> {
        self.inner.set_value(key, value)?;
        self.cfg = self
            .cfg
            .take()
            .and_then(|old| with_json_value(&old, key, value).ok());
        Ok(())
    }
    fn torque_at_start(&self) -> Result<()> {
        self.inner.torque_at_start()
    }
}
