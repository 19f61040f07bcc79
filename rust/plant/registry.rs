//! The built-in plant kinds: each declares its configuration table once, in
//! its own file ([`crate::schema::declared_table!`]: fields, units, defaults and docs), with its
//! validation and assembly ([`PlantTable`]); [`crate::plant::PlantConfig`] is
//! the registry of the kinds, one line each, from which the configuration's
//! tagged `[plant]` table, the dispatch and the schema the Python layer reads
//! are derived.

use super::Plant;
use crate::dims::{Sizes, SizesAllocator};
use crate::error::Result;
use crate::schema::{DeclaredTable, TableSchema};
use nalgebra::DefaultAllocator;
use serde::Serialize;

/// A plant kind of the registry.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlantSchema {
    /// The `kind` key.
    pub kind: &'static str,
    /// The name of its Python class.
    pub class_name: &'static str,
    /// Whether its constraint is holonomic (`None`: given by a field).
    pub holonomic: Option<bool>,
    /// Its table.
    pub table: TableSchema,
}

/// What a plant kind's table hands the plant it built to, with the plant's
/// initial state: whatever the caller builds around a plant (a simulation, a
/// controller, an estimate; `crate::sim::Assembly`). A plant's sizes are its
/// type, so the table calls this once it knows them.
pub trait Assembler {
    /// What the assembly gives.
    type Output;

    /// Builds the output around `plant`, from `q0` and `qdot0` (full
    /// coordinates, not yet checked).
    fn assemble<Pl, S: Sizes>(self, plant: Pl, q0: &[f64], qdot0: &[f64]) -> Result<Self::Output>
    where
        Pl: Plant<S> + 'static,
        Pl::Data: Send + Sync,
        DefaultAllocator: SizesAllocator<S>;
}

/// A plant kind's table: its validation and the plant it builds.
pub trait PlantTable: DeclaredTable {
    /// Whether the kind's constraint is holonomic (`None`: a field says).
    const HOLONOMIC: Option<bool>;

    /// Validates the table, builds the plant and hands it to `assembler`.
    /// Errors name `plant.<field>`.
    fn build<A: Assembler>(&self, assembler: A) -> Result<A::Output>;

    /// [`PlantTable::build`] for a controller's model of another plant: the
    /// initial state, the plant's, need not lie on the model's own
    /// constraint (a model whose surface is off the plant's), and is not
    /// checked there. The default is the build itself.
    fn build_model<A: Assembler>(&self, assembler: A) -> Result<A::Output> {
        self.build(assembler)
    }
}

/// The registry: one line per plant kind, `Variant = "kind" => Table`.
macro_rules! plant_registry {
    ($($variant:ident = $kind:literal => $table:ty),* $(,)?) => {
        /// The plant, tagged by `kind`: one of the registry's tables; a
        /// table without `kind` is of the first kind (the paper's arm).
        #[derive(Clone, Debug, serde::Serialize, PartialEq)]
        #[serde(tag = "kind")]
        pub enum PlantConfig {
            $(
                #[doc = concat!("`kind = \"", $kind, "\"`")]
                #[serde(rename = $kind)]
                $variant($table),
            )*
        }

        impl<'de> serde::Deserialize<'de> for PlantConfig {
            fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
                const KINDS: &[&str] = &[$($kind),*];
                let (kind, keys) =
                    $crate::schema::tagged_named(de, KINDS, KINDS[0], Some("plant"))?;
                $(
                    if kind == $kind {
                        return $crate::schema::kind_table(keys).map(PlantConfig::$variant);
                    }
                )*
                unreachable!("tagged() gives one of KINDS")
            }
        }

        impl PlantConfig {
            /// The `kind` key.
            pub fn kind(&self) -> &'static str {
                match self {
                    $(PlantConfig::$variant(_) => $kind,)*
                }
            }

            /// Validates the table, builds the plant and hands it to
            /// `assembler`.
            pub fn build<A: $crate::plant::registry::Assembler>(
                &self,
                assembler: A,
            ) -> $crate::error::Result<A::Output> {
                use $crate::plant::registry::PlantTable;
                match self {
                    $(PlantConfig::$variant(table) => table.build(assembler),)*
                }
            }

            /// [`PlantConfig::build`] for a controller's model of another
            /// plant ([`PlantTable::build_model`]).
            pub fn build_model<A: $crate::plant::registry::Assembler>(
                &self,
                assembler: A,
            ) -> $crate::error::Result<A::Output> {
                use $crate::plant::registry::PlantTable;
                match self {
                    $(PlantConfig::$variant(table) => table.build_model(assembler),)*
                }
            }
        }

        /// Every plant kind's schema, in the registry's order.
        pub fn plant_schemas() -> Vec<$crate::plant::registry::PlantSchema> {
            use $crate::plant::registry::PlantTable;
            use $crate::schema::DeclaredTable;
            vec![$(
                $crate::plant::registry::PlantSchema {
                    kind: $kind,
                    class_name: stringify!($variant),
                    holonomic: <$table as PlantTable>::HOLONOMIC,
                    table: <$table as DeclaredTable>::table_schema(),
                },
            )*]
        }
    };
}

pub(crate) use plant_registry;
