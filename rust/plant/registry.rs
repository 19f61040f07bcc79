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

/// Declares a plant kind's table ([`crate::schema::declared_table!`])
/// together with the plant it builds, for a kind whose plant struct is its
/// table's checked numbers: `#[plant(Type, holonomic = bool)]` names the
/// struct, and a field written `= default => check` is read through
/// `crate::validate::check` (`positive`, `finite`; errors name
/// `plant.<field>`, in the fields' order) into the struct's field of the same
/// name. `q0` and `qdot0`, the initial state, go to the assembler.
macro_rules! plant_table {
    (
        $(#[doc = $doc:literal])*
        #[plant($plant:ident, holonomic = $holonomic:literal)]
        pub struct $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                pub $field:ident : $ty:ty = $default:expr $(=> $check:ident)?
            ),* $(,)?
        }
    ) => {
        $crate::schema::declared_table! {
            $(#[doc = $doc])*
            pub struct $name {
                $(
                    $(#[doc = $fdoc])*
                    pub $field: $ty = $default,
                )*
            }
        }

        impl $crate::plant::registry::PlantTable for $name {
            const HOLONOMIC: Option<bool> = Some($holonomic);

            fn build<A: $crate::plant::registry::Assembler>(
                &self,
                assembler: A,
            ) -> $crate::error::Result<A::Output> {
                let plant = $plant {
                    $($(
                        $field: $crate::validate::$check(
                            self.$field,
                            concat!("plant.", stringify!($field)),
                        )?,
                    )?)*
                };
                assembler.assemble(plant, &self.q0, &self.qdot0)
            }
        }
    };
}

pub(crate) use plant_table;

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
            /// `assembler`: the run's plant, or where `model` a controller's
            /// model of another plant ([`PlantTable::build_model`]).
            pub fn build<A: $crate::plant::registry::Assembler>(
                &self,
                assembler: A,
                model: bool,
            ) -> $crate::error::Result<A::Output> {
                use $crate::plant::registry::PlantTable;
                match self {
                    $(PlantConfig::$variant(table) if model => table.build_model(assembler),
                    PlantConfig::$variant(table) => table.build(assembler),)*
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use crate::plant::{CartOnRailTable, PlantConfig, TrolleyTable};

    /// An assembler that takes any plant and gives nothing.
    struct Accept;

    impl Assembler for Accept {
        type Output = ();

        fn assemble<Pl, S: Sizes>(self, _: Pl, _: &[f64], _: &[f64]) -> Result<()>
        where
            Pl: Plant<S> + 'static,
            Pl::Data: Send + Sync,
            DefaultAllocator: SizesAllocator<S>,
        {
            Ok(())
        }
    }

    fn field_of(result: Result<()>) -> String {
        match result {
            Err(Error::Config { field, .. }) => field,
            other => format!("{other:?}"),
        }
    }

    #[test]
    fn a_plant_table_checks_each_field_it_builds_under_its_key() {
        let positive = [
            ("cart-on-rail", "m"),
            ("cart-on-rail", "inertia"),
            ("trolley", "m"),
            ("trolley", "inertia"),
            ("trolley", "wheel_radius"),
            ("trolley", "half_width"),
            ("knife-edge", "m"),
            ("knife-edge", "inertia"),
            ("rolling-disk", "m"),
            ("rolling-disk", "radius"),
        ];
        let build = |table: serde_json::Value| {
            let cfg: PlantConfig = serde_json::from_value(table).unwrap();
            field_of(cfg.build(Accept, false))
        };
        for (kind, key) in positive {
            assert_eq!(build(serde_json::json!({ "kind": kind })), "Ok(())");
            for x in [0.0, -1.0] {
                let named = build(serde_json::json!({ "kind": kind, key: x }));
                assert_eq!(named, format!("plant.{key}"), "{kind} {x}");
            }
        }
        // `g` is checked finite only: a negative one is a plant upside down.
        assert_eq!(
            build(serde_json::json!({ "kind": "cart-on-rail", "g": -9.8 })),
            "Ok(())"
        );
        let nan = CartOnRailTable {
            g: f64::NAN,
            ..Default::default()
        };
        assert_eq!(field_of(nan.build(Accept)), "plant.g");
        // The first bad field in the table's order is the one named.
        let two = TrolleyTable {
            inertia: 0.0,
            half_width: 0.0,
            ..Default::default()
        };
        assert_eq!(field_of(two.build(Accept)), "plant.inertia");
    }
}
