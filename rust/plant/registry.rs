//! The built-in plant kinds: each declares its configuration table once, in
//! its own file ([`plant_table!`]: fields, units, defaults and docs), with its
//! validation and assembly ([`PlantTable`]); [`crate::plant::PlantConfig`] is
//! the registry of the kinds, one line each, from which the configuration's
//! tagged `[plant]` table, the dispatch and the schema the Python layer reads
//! are derived.

use crate::config::Config;
use crate::error::Result;
use crate::sim::{Assembled, Target};
use serde::Serialize;

/// One field of a configuration table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FieldSchema {
    /// The key.
    pub name: &'static str,
    /// Its documentation, with its unit and default.
    pub doc: String,
    /// The Rust type (`f64`, `Vec<f64>`, `usize`, `bool`, or a kebab-case enum).
    pub ty: &'static str,
    /// The default value.
    pub default: serde_json::Value,
}

/// A configuration table: its documentation and fields.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TableSchema {
    /// What the table configures.
    pub doc: String,
    /// Its fields, in declaration order.
    pub fields: Vec<FieldSchema>,
}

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

/// A configuration table declared with [`plant_table!`], which implements
/// this: its schema.
pub trait DeclaredTable {
    /// The table's doc and its fields with their docs and defaults.
    fn table_schema() -> TableSchema;
}

/// A plant kind's table: its validation and its assembly into what `target`
/// asks for.
pub trait PlantTable: DeclaredTable {
    /// Whether the kind's constraint is holonomic (`None`: a field says).
    const HOLONOMIC: Option<bool>;

    /// Validates the table and builds what `target` asks for around the
    /// plant, everything else from `cfg`. Errors name `plant.<field>`.
    fn assemble(&self, cfg: &Config, target: Target) -> Result<Assembled>;
}

/// The documentation of a field or table from its doc comments (one line
/// each, trimmed).
pub fn doc_text(lines: &[&str]) -> String {
    lines.iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ")
}

/// Declares a plant kind's configuration table once: its fields with their
/// docs (unit and meaning) and defaults. It derives the serde struct (every
/// field optional, the default filling in; a key of no field an error), its
/// `Default`, and its [`TableSchema`].
macro_rules! plant_table {
    (
        $(#[doc = $doc:literal])*
        pub struct $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                pub $field:ident : $ty:ty = $default:expr
            ),* $(,)?
        }
    ) => {
        $(#[doc = $doc])*
        #[derive(Clone, Debug, serde::Deserialize, serde::Serialize, PartialEq)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $(
                $(#[doc = $fdoc])*
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name {
                    $($field: $default,)*
                }
            }
        }

        impl $crate::plant::registry::DeclaredTable for $name {
            fn table_schema() -> $crate::plant::registry::TableSchema {
                let defaults = Self::default();
                $crate::plant::registry::TableSchema {
                    doc: $crate::plant::registry::doc_text(&[$($doc),*]),
                    fields: vec![$(
                        $crate::plant::registry::FieldSchema {
                            name: stringify!($field),
                            doc: $crate::plant::registry::doc_text(&[$($fdoc),*]),
                            ty: stringify!($ty),
                            default: serde_json::to_value(&defaults.$field)
                                .unwrap_or(serde_json::Value::Null),
                        },
                    )*],
                }
            }
        }
    };
}

pub(crate) use plant_table;

/// The registry: one line per plant kind, `Variant = "kind" => Table`.
macro_rules! plant_registry {
    ($($variant:ident = $kind:literal => $table:ty),* $(,)?) => {
        /// The plant, tagged by `kind`: one of the registry's tables.
        #[derive(Clone, Debug, serde::Deserialize, serde::Serialize, PartialEq)]
        #[serde(tag = "kind")]
        pub enum PlantConfig {
            $(
                #[doc = concat!("`kind = \"", $kind, "\"`")]
                #[serde(rename = $kind)]
                $variant($table),
            )*
        }

        impl PlantConfig {
            /// The `kind` key.
            pub fn kind(&self) -> &'static str {
                match self {
                    $(PlantConfig::$variant(_) => $kind,)*
                }
            }

            /// Validates the table and builds what `target` asks for.
            pub fn assemble(
                &self,
                cfg: &$crate::config::Config,
                target: $crate::sim::Target,
            ) -> $crate::error::Result<$crate::sim::Assembled> {
                use $crate::plant::registry::PlantTable;
                match self {
                    $(PlantConfig::$variant(table) => table.assemble(cfg, target),)*
                }
            }
        }

        /// Every plant kind's schema, in the registry's order.
        pub fn plant_schemas() -> Vec<$crate::plant::registry::PlantSchema> {
            use $crate::plant::registry::{DeclaredTable, PlantTable};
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
