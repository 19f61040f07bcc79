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

use super::{Simulation, StandaloneController};
use crate::config::Config;
use crate::error::{Error, Num, Result};
use crate::live::Sections;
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
pub(super) fn diagnose(
    cfg: &Config,
    err: Error,
    what: &str,
    passes: impl Fn(Config) -> Result<()>,
) -> Error {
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

/// Builds a run of a configuration without a diagnosis of its own: the
/// assembly's, handed in by the caller, so that this module imports nothing
/// that holds a diagnosis.
pub(super) type BuildRun = fn(&Config) -> Result<Box<dyn Simulation>>;

/// Builds a standalone controller without a diagnosis of its own (as
/// [`BuildRun`]).
pub(super) type BuildController = fn(&Config) -> Result<Box<dyn StandaloneController>>;

/// Whether the run of `cfg` (built by `build`) builds and takes its first `steps` steps (its
/// last instant too, where that is all of them), or the error that stops it.
pub(super) fn run_passes(mut cfg: Config, steps: u64, build: BuildRun) -> Result<()> {
    // a record of a few rows: only whether the steps pass matters
    cfg.record_every = u64::MAX / 4;
    let mut sim = build(&cfg)?;
    let total = sim.progress().1;
    let steps = steps.min(total);
    sim.step(steps)?;
    match steps < total {
        true => Ok(()),
        false => sim.finish(None).1.map_or(Ok(()), Err),
    }
}

pub(super) const RUN: &str = "the run fails at its start";
const CONTROLLER: &str = "the controller's first torque fails";
pub(super) const CONTROLLER_BUILD: &str = "the controller cannot be built";
pub(super) const CONTROLLER_START: &str =
    "the controller's torque at the configured initial state fails";

/// What a run or a standalone controller keeps to diagnose a failure at its
/// start: the configuration it was built from, whose live sections are
/// those it holds when it fails.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Diagnosis {
    /// `None` where there is no diagnosis: a candidate the diagnosis
    /// itself builds, or a plant written in Python (which it cannot build).
    cfg: Option<Box<Config>>,
    /// Whether a controller's call succeeded since it was built or reset.
    started: bool,
}

impl Diagnosis {
    /// No diagnosis.
    pub(super) fn none() -> Self {
        Diagnosis {
            cfg: None,
            started: false,
        }
    }

    /// The diagnosis of what is built from `cfg`.
    pub(super) fn of(cfg: &Config) -> Self {
        Diagnosis {
            cfg: Some(Box::new(cfg.clone())),
            started: false,
        }
    }

    /// `e` of a run that failed with `taken` steps taken and the live
    /// sections `live`, diagnosed where that is within its first steps, on
    /// candidates built by `build`.
    #[cold]
    pub(super) fn run_error(
        &self,
        e: Error,
        taken: u64,
        live: &Sections,
        build: BuildRun,
    ) -> Error {
        match &self.cfg {
            Some(cfg) if taken < START_STEPS => {
                let cfg = Config {
                    controller: live.controller.clone(),
                    reference: live.reference.clone(),
                    disturbance: live.disturbance.clone(),
                    ..(**cfg).clone()
                };
                diagnose(&cfg, e, RUN, |c| run_passes(c, taken + 1, build))
            }
            _ => e,
        }
    }

    /// The outcome of a standalone controller's call with the live sections
    /// `live`, diagnosed if it is the first and failed: `call` is made again
    /// on a fresh controller of each candidate, built by `build`.
    #[inline]
    pub(super) fn controller_call<T, U>(
        &mut self,
        out: Result<T>,
        live: &Sections,
        build: BuildController,
        call: impl Fn(&mut dyn StandaloneController) -> Result<U>,
    ) -> Result<T> {
        match out {
            Ok(v) => {
                self.started = true;
                Ok(v)
            }
            Err(e) => Err(self.controller_error(e, live, build, call)),
        }
    }

    #[cold]
    fn controller_error<U>(
        &self,
        e: Error,
        live: &Sections,
        build: BuildController,
        call: impl Fn(&mut dyn StandaloneController) -> Result<U>,
    ) -> Error {
        match &self.cfg {
            Some(cfg) if !self.started => {
                // a controller has no disturbance: the configured one stays
                let cfg = Config {
                    controller: live.controller.clone(),
                    reference: live.reference.clone(),
                    ..(**cfg).clone()
                };
                diagnose(&cfg, e, CONTROLLER, |c| {
                    build(&c).and_then(|mut k| call(k.as_mut())).map(|_| ())
                })
            }
            _ => e,
        }
    }

    /// A controller back at its start: its next call is a first one again.
    pub(super) fn restart(&mut self) {
        self.started = false;
    }
}
