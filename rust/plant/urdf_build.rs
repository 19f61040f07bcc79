//! Which plant a URDF table builds: the robot on a fixed base
//! ([`super::UrdfPlant`]), on a differential-drive base
//! ([`super::WheeledPlant`]), or on a rolling base with its tip on a surface
//! ([`super::MixedPlant`]). The choice sits above the three files so that
//! each imports only the plants it is built on.

use super::mixed::{self, MixedPlant};
use super::registry::{Assembler, PlantTable};
use super::urdf::UrdfTable;
use super::wheeled;
use crate::error::Result;

impl UrdfTable {
    /// The mixed plant this table describes (its base moves and its tip is
    /// on the surface) and its initial state `(q0, q0')` over `x, y, theta`
    /// and the moving joints, not yet checked there.
    pub fn mixed_plant_and_start(&self) -> Result<(MixedPlant, Vec<f64>, Vec<f64>)> {
        mixed::plant_and_start(self)
    }
}

impl PlantTable for UrdfTable {
    const HOLONOMIC: Option<bool> = None;

    fn build<A: Assembler>(&self, assembler: A) -> Result<A::Output> {
        if self.base.moves() && !self.tip.is_empty() {
            let (plant, q0, qdot0) = self.mixed_plant_and_start()?;
            mixed::build(self, plant, &q0, &qdot0, assembler)
        } else if self.base.moves() {
            let (plant, q0, qdot0) = self.wheeled_plant_and_start()?;
            wheeled::build(plant, &q0, &qdot0, assembler)
        } else {
            self.build_fixed(assembler)
        }
    }

    /// A fixed base's plant, its dependent joints chosen at `q0`, the tip
    /// not checked on the surface there.
    fn build_model<A: Assembler>(&self, assembler: A) -> Result<A::Output> {
        if self.base.moves() {
            return self.build(assembler);
        }
        let (plant, q0, qdot0) = self.plant_and_start()?;
        assembler.assemble(plant, &q0, &qdot0)
    }
}
