//! The table of a plant whose dynamics come from outside the core: written
//! in Python (`motionforce.PythonPlant`), its callbacks passed beside the
//! configuration through the bindings, which build it on the dynamic-size
//! path.

use super::registry::{Assembler, PlantTable};
use crate::error::{Error, Result};
use crate::schema::declared_table;

declared_table! {
    /// A plant written in Python: its sizes and initial state (its callbacks
    /// stay in Python).
    pub struct PythonPlantTable {
        /// Generalized coordinates n (2 to 1000). Default 2.
        pub n: usize = 2,
        /// Constraints l (1 <= l < n). Default 1.
        pub l: usize = 1,
        /// Holonomic (true: the contact force is controlled) or nonholonomic. Default true.
        pub holonomic: bool = true,
        /// Initial q, on the constraint.
        pub q0: Vec<f64> = Vec::new(),
        /// Initial q', on the constraint.
        pub qdot0: Vec<f64> = Vec::new(),
        /// Relative step of the central differences of L or H where their
        /// rates are not given. Default 1e-6.
        pub fd_step: f64 = 1e-6,
    }
}

impl PlantTable for PythonPlantTable {
    const HOLONOMIC: Option<bool> = None;

    fn build<A: Assembler>(&self, _assembler: A) -> Result<A::Output> {
        Err(Error::config(
            "plant.kind",
            "a python plant runs with its callbacks, through the Python package",
        ))
    }
}
