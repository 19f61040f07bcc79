//! From a configuration to a running simulation, whatever the plant: the
//! one place where plant kinds are dispatched to their sizes.

use crate::closed_loop::Run;
use crate::config::{build_run, vector, Config, CurveKind, PlantConfig};
use crate::error::{Error, Result};
use crate::plant::{Curve, KnifeEdge, NLinkArm, Plant, Trolley, TwoLink, TwoLinkCircle};
use crate::recorder::Record;

/// A run of any plant, behind one interface.
pub trait Simulation: Send {
    /// Runs the configured duration from the current state. A failure stops
    /// the run; the rows recorded up to it come back with the error.
    fn run_to_end(&mut self) -> (Record, Option<Error>);
}

struct Sim<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize> {
    run: Run<Pl, N, M, R, C, P>,
    steps: u64,
    record_every: u64,
}

impl<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize> Simulation
    for Sim<Pl, N, M, R, C, P>
where
    Pl: Plant<N, M, R, C, P> + 'static,
{
    fn run_to_end(&mut self) -> (Record, Option<Error>) {
        let remaining = self.steps.saturating_sub(self.run.steps_taken());
        self.run.run(remaining, self.record_every)
    }
}

fn boxed<Pl, const N: usize, const M: usize, const R: usize, const C: usize, const P: usize>(
    cfg: &Config,
    plant: Pl,
    q0: &[f64],
    qdot0: &[f64],
) -> Result<Box<dyn Simulation>>
where
    Pl: Plant<N, M, R, C, P> + 'static,
{
    let (run, steps) = build_run::<Pl, N, M, R, C, P>(cfg, plant, q0, qdot0)?;
    Ok(Box::new(Sim {
        run,
        steps,
        record_every: cfg.record_every,
    }))
}

fn physical(x: f64, field: &str) -> Result<f64> {
    crate::config::positive(x, field)
}

/// Builds the simulation `cfg` describes, validating every field.
pub fn build(cfg: &Config) -> Result<Box<dyn Simulation>> {
    match &cfg.plant {
        PlantConfig::TwoLinkCircle {
            m1,
            m2,
            l1,
            l2,
            r,
            g,
            q0,
            qdot0,
        } => {
            let arm = TwoLink {
                m1: physical(*m1, "plant.m1")?,
                m2: physical(*m2, "plant.m2")?,
                l1: physical(*l1, "plant.l1")?,
                l2: physical(*l2, "plant.l2")?,
                g: crate::config::vector::<1>(&[*g], "plant.g")?[0],
            };
            physical(*r, "plant.r")?;
            let elbow = q0.get(1).copied().unwrap_or(1.0);
            let plant = TwoLinkCircle::new(arm, *r, if elbow < 0.0 { -1.0 } else { 1.0 })?;
            boxed::<_, 2, 2, 1, 1, 1>(cfg, plant, q0, qdot0)
        }
        PlantConfig::Trolley {
            m,
            inertia,
            wheel_radius,
            half_width,
            q0,
            qdot0,
        } => {
            let plant = Trolley {
                m: physical(*m, "plant.m")?,
                inertia: physical(*inertia, "plant.inertia")?,
                wheel_radius: physical(*wheel_radius, "plant.wheel_radius")?,
                half_width: physical(*half_width, "plant.half_width")?,
            };
            boxed::<_, 3, 2, 2, 1, 3>(cfg, plant, q0, qdot0)
        }
        PlantConfig::KnifeEdge {
            m,
            inertia,
            q0,
            qdot0,
        } => {
            let plant = KnifeEdge {
                m: physical(*m, "plant.m")?,
                inertia: physical(*inertia, "plant.inertia")?,
            };
            boxed::<_, 3, 2, 2, 1, 3>(cfg, plant, q0, qdot0)
        }
        PlantConfig::NLinkArm {
            masses,
            lengths,
            g,
            curve,
            normal_angle,
            offset,
            center,
            radius,
            q0,
            qdot0,
        } => {
            let curve = match curve {
                CurveKind::Line => Curve::Line {
                    normal_angle: vector::<1>(&[*normal_angle], "plant.normal_angle")?[0],
                    offset: vector::<1>(&[*offset], "plant.offset")?[0],
                },
                CurveKind::Circle => Curve::Circle {
                    center: vector::<2>(center, "plant.center")?.into(),
                    radius: physical(*radius, "plant.radius")?,
                },
            };
            let g = vector::<1>(&[*g], "plant.g")?[0];
            macro_rules! arm {
                ($n:literal, $r:literal) => {{
                    let mut ms = [0.0; $n];
                    let mut ls = [0.0; $n];
                    for i in 0..$n {
                        ms[i] = physical(masses[i], &format!("plant.masses[{i}]"))?;
                        ls[i] = physical(lengths[i], &format!("plant.lengths[{i}]"))?;
                    }
                    let plant = NLinkArm::<$n, $r>::new(ms, ls, g, curve, q0)?;
                    boxed::<_, $n, $n, $r, 1, $r>(cfg, plant, q0, qdot0)
                }};
            }
            if lengths.len() != masses.len() {
                return Err(Error::config(
                    "plant.lengths",
                    format!(
                        "has {} entries, plant.masses has {}",
                        lengths.len(),
                        masses.len()
                    ),
                ));
            }
            match masses.len() {
                2 => arm!(2, 1),
                3 => arm!(3, 2),
                4 => arm!(4, 3),
                5 => arm!(5, 4),
                6 => arm!(6, 5),
                n => Err(Error::config(
                    "plant.masses",
                    format!("has {n} entries: the arm has 2 to 6 links"),
                )),
            }
        }
    }
}

/// Parses, builds and runs a JSON configuration.
pub fn simulate_json(text: &str) -> Result<(Record, Option<Error>)> {
    let cfg = Config::from_json(text)?;
    let mut sim = build(&cfg)?;
    Ok(sim.run_to_end())
}
