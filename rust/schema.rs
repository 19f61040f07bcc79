//! Configuration tables declared once ([`declared_table!`]): each field with
//! its key, doc (unit and meaning), default and, in a tagged table, the kinds
//! it belongs to. From that one declaration come the serde struct, its
//! `Default`, the [`TableSchema`] the Python layer and the documentation read,
//! and the check that a key set in a table belongs to the table's kind.

use crate::error::{Error, Result};
use serde::Serialize;

/// One field of a configuration table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FieldSchema {
    /// The key.
    pub name: &'static str,
    /// Its documentation, with its unit and default.
    pub doc: String,
    /// The Rust type (`f64`, `Vec<f64>`, `usize`, `bool`, a nested table, or
    /// a kebab-case enum).
    pub ty: &'static str,
    /// The default value.
    pub default: serde_json::Value,
    /// In a tagged table, the kinds the key belongs to; empty: every kind.
    pub kinds: &'static [&'static str],
    /// Whether the key must be given (no default; `default` is `null`).
    pub required: bool,
}

/// A configuration table: its documentation and fields.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TableSchema {
    /// What the table configures.
    pub doc: String,
    /// Its fields, in declaration order.
    pub fields: Vec<FieldSchema>,
}

/// A configuration table declared with [`declared_table!`], which implements
/// this.
pub trait DeclaredTable: Default {
    /// The table's doc and its fields with their docs and defaults.
    fn table_schema() -> TableSchema;

    /// The first key set away from its default that does not belong to
    /// `kind`, with the kinds it belongs to.
    fn key_outside_kind(&self, kind: &str) -> Option<(&'static str, &'static [&'static str])>;
}

/// A tagged table's keys all belong to its kind `kind`: a key set (away from
/// its default) that belongs to other kinds is an error naming
/// `path.key` and those kinds.
pub fn check_kind<T: DeclaredTable>(table: &T, kind: &str, path: &str) -> Result<()> {
    match table.key_outside_kind(kind) {
        None => Ok(()),
        Some((key, kinds)) => Err(Error::config(
            format!("{path}.{key}"),
            format!(
                "belongs to kind {}, not to this table's kind {kind:?}",
                kinds
                    .iter()
                    .map(|k| format!("{k:?}"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            ),
        )),
    }
}

/// The documentation of a field or table from its doc comments (one line
/// each, trimmed).
pub fn doc_text(lines: &[&str]) -> String {
    lines.iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ")
}

/// A field's key: its Rust name, or the key given after it in parentheses.
macro_rules! table_key {
    ($field:ident) => {
        stringify!($field)
    };
    ($field:ident, $key:literal) => {
        $key
    };
}

pub(crate) use table_key;

/// Declares a configuration table once: its fields with their docs (unit and
/// meaning), defaults, optional keys (`pub k ("K"): ...` for a key that is no
/// Rust name) and, in a tagged table, `#[kinds("a", "b")]` on a field that
/// belongs to those kinds only. It derives the serde struct (every field
/// optional, the default filling in; a key of no field an error), its
/// `Default`, and its [`DeclaredTable`] schema and kind check.
macro_rules! declared_table {
    (
        $(#[doc = $doc:literal])*
        pub struct $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                $(#[kinds($($kind:literal),+)])?
                pub $field:ident $(($key:literal))? : $ty:ty = $default:expr
            ),* $(,)?
        }
    ) => {
        $(#[doc = $doc])*
        #[derive(Clone, Debug, serde::Deserialize, serde::Serialize, PartialEq)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $(
                $(#[doc = $fdoc])*
                $(#[serde(rename = $key)])?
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

        impl $crate::schema::DeclaredTable for $name {
            fn table_schema() -> $crate::schema::TableSchema {
                let defaults = Self::default();
                $crate::schema::TableSchema {
                    doc: $crate::schema::doc_text(&[$($doc),*]),
                    fields: vec![$(
                        $crate::schema::FieldSchema {
                            name: $crate::schema::table_key!($field $(, $key)?),
                            doc: $crate::schema::doc_text(&[$($fdoc),*]),
                            ty: stringify!($ty),
                            default: serde_json::to_value(&defaults.$field)
                                .unwrap_or(serde_json::Value::Null),
                            kinds: &[$($($kind),+)?],
                            required: false,
                        },
                    )*],
                }
            }

            #[allow(unused_variables)]
            fn key_outside_kind(
                &self,
                kind: &str,
            ) -> Option<(&'static str, &'static [&'static str])> {
                let defaults = Self::default();
                $(
                    let kinds: &'static [&'static str] = &[$($($kind),+)?];
                    if !kinds.is_empty() && !kinds.contains(&kind) && self.$field != defaults.$field {
                        return Some(($crate::schema::table_key!($field $(, $key)?), kinds));
                    }
                )*
                None
            }
        }
    };
}

pub(crate) use declared_table;

/// One kind of a tagged table whose kinds are tables of their own (a URDF
/// plant's surface): its `kind` and its keys.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KindSchema {
    /// The `kind` key.
    pub kind: &'static str,
    /// Its keys, as [`kind_keys!`] declares them.
    pub table: TableSchema,
}

/// A tagged table whose kinds are tables of their own: the kind taken where
/// none is given, and each kind's keys.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaggedSchema {
    /// The kind of a table that gives none.
    pub default_kind: &'static str,
    /// The kinds, in their declaration's order.
    pub kinds: Vec<KindSchema>,
}

impl TaggedSchema {
    /// The schema of the kinds `kinds` (the first the default), each with
    /// its table, in the same order.
    pub fn of(kinds: &[&'static str], tables: impl IntoIterator<Item = TableSchema>) -> Self {
        TaggedSchema {
            default_kind: kinds[0],
            kinds: kinds
                .iter()
                .zip(tables)
                .map(|(&kind, table)| KindSchema { kind, table })
                .collect(),
        }
    }
}

/// A key of a [`kind_keys!`] table as read: the value given, else its
/// default, else (a key with no default) serde's missing-field error.
macro_rules! kind_key {
    ($given:expr, $key:expr, $error:ty) => {
        match $given {
            Some(v) => v,
            None => return Err(<$error as serde::de::Error>::missing_field($key)),
        }
    };
    ($given:expr, $key:expr, $error:ty, $default:expr) => {
        match $given {
            Some(v) => v,
            None => $default,
        }
    };
}

pub(crate) use kind_key;

/// A key's default in a [`kind_keys!`] table's schema (`null`: none).
macro_rules! kind_key_default {
    () => {
        serde_json::Value::Null
    };
    ($default:expr) => {
        serde_json::to_value(&$default).unwrap_or(serde_json::Value::Null)
    };
}

pub(crate) use kind_key_default;

/// Declares the keys of one kind of a tagged table once: each with its doc
/// (unit and meaning) and, where it may be left out, `= default`. It derives
/// the reader (a key of no field an error; a key without default that is
/// missing, serde's missing-field error) and `table_schema()`, the
/// [`TableSchema`] the Python layer's classes are generated from.
macro_rules! kind_keys {
    (
        $(#[doc = $doc:literal])*
        struct $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident : $ty:ty $(= $default:expr)?
            ),* $(,)?
        }
    ) => {
        $(#[doc = $doc])*
        #[derive(Debug)]
        struct $name {
            $(
                $(#[doc = $fdoc])*
                $field: $ty,
            )*
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
                #[derive(serde::Deserialize)]
                #[serde(deny_unknown_fields)]
                struct Given {
                    $(
                        #[serde(default)]
                        $field: Option<$ty>,
                    )*
                }
                let keys = <Given as serde::Deserialize>::deserialize(de)?;
                Ok($name {
                    $(
                        $field: $crate::schema::kind_key!(
                            keys.$field, stringify!($field), D::Error $(, $default)?
                        ),
                    )*
                })
            }
        }

        impl $name {
            /// The kind's doc and keys.
            fn table_schema() -> $crate::schema::TableSchema {
                $crate::schema::TableSchema {
                    doc: $crate::schema::doc_text(&[$($doc),*]),
                    fields: vec![$(
                        $crate::schema::FieldSchema {
                            name: stringify!($field),
                            doc: $crate::schema::doc_text(&[$($fdoc),*]),
                            ty: stringify!($ty),
                            default: $crate::schema::kind_key_default!($($default)?),
                            kinds: &[],
                            required: <[&str]>::is_empty(&[$(stringify!($default)),*]),
                        },
                    )*],
                }
            }
        }
    };
}

pub(crate) use kind_keys;

/// A value of a tagged table held while its `kind` is looked for (the key
/// may come anywhere in the table), then read again into the kind's table.
/// serde's own tagged enums hold their content the same way but lose the
/// path of a key inside it; this keeps it ([`tagged`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Content {
    /// `null` (JSON only).
    Unit,
    /// A boolean.
    Bool(bool),
    /// A signed integer.
    I64(i64),
    /// An unsigned integer beyond `i64`.
    U64(u64),
    /// A float.
    F64(f64),
    /// A string.
    Str(String),
    /// A sequence.
    Seq(Vec<Content>),
    /// A table, its keys in their order.
    Map(Vec<(String, Content)>),
    /// An integer beyond 64 bits, as its order of magnitude: `-1e400` is
    /// `Big { negative: true, exponent: 400 }` (no key takes one; the error
    /// says so, [`KeyError`]).
    Big {
        /// Whether it is below zero.
        negative: bool,
        /// The power of ten at or below its magnitude.
        exponent: usize,
    },
}

impl<'de> serde::Deserialize<'de> for Content {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
        de.deserialize_any(ContentVisitor)
    }
}

struct ContentVisitor;

impl<'de> serde::de::Visitor<'de> for ContentVisitor {
    type Value = Content;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a configuration value")
    }
    fn visit_bool<E>(self, v: bool) -> std::result::Result<Content, E> {
        Ok(Content::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> std::result::Result<Content, E> {
        Ok(Content::I64(v))
    }
    fn visit_u64<E>(self, v: u64) -> std::result::Result<Content, E> {
        Ok(i64::try_from(v).map_or(Content::U64(v), Content::I64))
    }
    fn visit_f64<E>(self, v: f64) -> std::result::Result<Content, E> {
        Ok(Content::F64(v))
    }
    fn visit_str<E>(self, v: &str) -> std::result::Result<Content, E> {
        Ok(Content::Str(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> std::result::Result<Content, E> {
        Ok(Content::Str(v))
    }
    fn visit_unit<E>(self) -> std::result::Result<Content, E> {
        Ok(Content::Unit)
    }
    fn visit_none<E>(self) -> std::result::Result<Content, E> {
        Ok(Content::Unit)
    }
    fn visit_some<D: serde::Deserializer<'de>>(
        self,
        de: D,
    ) -> std::result::Result<Content, D::Error> {
        serde::Deserialize::deserialize(de)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        seq: A,
    ) -> std::result::Result<Content, A::Error> {
        Ok(Content::Seq(seq_items(seq)?))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        map: A,
    ) -> std::result::Result<Content, A::Error> {
        Ok(Content::Map(map_entries(map)?))
    }
}

/// A deserializer reading a [`Content`], its errors of type `E`.
pub struct ContentDeserializer<E> {
    content: Content,
    error: std::marker::PhantomData<E>,
}

impl<E> ContentDeserializer<E> {
    /// Reads `content`.
    pub fn new(content: Content) -> Self {
        ContentDeserializer {
            content,
            error: std::marker::PhantomData,
        }
    }
}

impl<'de, E: serde::de::Error> serde::de::IntoDeserializer<'de, E> for ContentDeserializer<E> {
    type Deserializer = Self;
    fn into_deserializer(self) -> Self {
        self
    }
}

impl<'de, E: serde::de::Error> serde::Deserializer<'de> for ContentDeserializer<E> {
    type Error = E;

    fn deserialize_any<V: serde::de::Visitor<'de>>(
        self,
        visitor: V,
    ) -> std::result::Result<V::Value, E> {
        use serde::de::value::{MapDeserializer, SeqDeserializer};
        match self.content {
            Content::Unit => visitor.visit_unit(),
            Content::Bool(v) => visitor.visit_bool(v),
            Content::I64(v) => visitor.visit_i64(v),
            Content::U64(v) => visitor.visit_u64(v),
            Content::F64(v) => visitor.visit_f64(v),
            Content::Str(v) => visitor.visit_string(v),
            Content::Big { negative, exponent } => {
                let sign = if negative { "-" } else { "" };
                let shown = format!("{BIG_MARK}{sign}1e{exponent}");
                Err(E::invalid_type(
                    serde::de::Unexpected::Other(&shown),
                    &visitor,
                ))
            }
            Content::Seq(items) => {
                let mut seq = SeqDeserializer::new(items.into_iter().map(ContentDeserializer::new));
                let out = visitor.visit_seq(&mut seq)?;
                seq.end()?;
                Ok(out)
            }
            Content::Map(entries) => {
                let mut map = MapDeserializer::new(
                    entries
                        .into_iter()
                        .map(|(k, v)| (k, ContentDeserializer::new(v))),
                );
                let out = visitor.visit_map(&mut map)?;
                map.end()?;
                Ok(out)
            }
        }
    }

    fn deserialize_option<V: serde::de::Visitor<'de>>(
        self,
        visitor: V,
    ) -> std::result::Result<V::Value, E> {
        match self.content {
            Content::Unit => visitor.visit_none(),
            _ => visitor.visit_some(self),
        }
    }

    fn deserialize_enum<V: serde::de::Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> std::result::Result<V::Value, E> {
        match self.content {
            // a kind's name: the unit variants of the configuration's enums
            Content::Str(v) => {
                use serde::de::IntoDeserializer;
                visitor.visit_enum(v.into_deserializer())
            }
            other => ContentDeserializer::new(other).deserialize_any(visitor),
        }
    }

    fn deserialize_newtype_struct<V: serde::de::Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> std::result::Result<V::Value, E> {
        visitor.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct seq tuple tuple_struct map struct
        identifier ignored_any
    }
}

/// Marks the path inside a tagged table in an error's message: the
/// deserializers' error types carry a message only, and the path of the
/// key at fault has to come out through it ([`split_path`] takes it out).
const PATH_MARK: char = '\u{1f}';

/// A deserializer's error for the key at `path` (dotted, `[i]` for an
/// element; `.` the table itself) inside a tagged table, `message` what is
/// wrong (which may carry a path further in).
fn error_at<E: serde::de::Error>(path: &str, message: &str) -> E {
    let (inner, message) = split_path(".", message);
    E::custom(format!(
        "{PATH_MARK}{}{PATH_MARK}{message}",
        join_path(path, &inner)
    ))
}

/// `outer` and `inner` (dotted paths, `.` the root) joined.
fn join_path(outer: &str, inner: &str) -> String {
    match (outer, inner) {
        (".", _) => inner.to_string(),
        (_, ".") => outer.to_string(),
        (_, i) if i.starts_with('[') => format!("{outer}{i}"),
        _ => format!("{outer}.{inner}"),
    }
}

/// The key's dotted path and the message of a deserializer's error found at
/// `path`: the path inside a tagged table that its message carries, if any,
/// appended to `path`.
pub fn split_path(path: &str, message: &str) -> (String, String) {
    if let Some(rest) = message.strip_prefix(PATH_MARK) {
        if let Some((inner, message)) = rest.split_once(PATH_MARK) {
            return (join_path(path, inner), message.to_string());
        }
    }
    (path.to_string(), message.to_string())
}

/// A tagged table's `kind` and its other keys: `kind` one of `kinds`,
/// `default` where the table gives none (the rule of every tagged table of
/// the configuration). An error names `kind`; read the kind's own table
/// from the keys with [`kind_table`].
pub fn tagged<'de, D: serde::Deserializer<'de>>(
    de: D,
    kinds: &'static [&'static str],
    default: &'static str,
) -> std::result::Result<(String, Content), D::Error> {
    tagged_named(de, kinds, default, None)
}

/// [`tagged`], an unknown kind called an unknown `noun` (`unknown plant
/// 'pendulum'; known: ...`) where one is given, serde's unknown variant
/// otherwise.
pub fn tagged_named<'de, D: serde::Deserializer<'de>>(
    de: D,
    kinds: &'static [&'static str],
    default: &'static str,
    noun: Option<&str>,
) -> std::result::Result<(String, Content), D::Error> {
    use serde::de::Error as _;
    let mut entries = match <Content as serde::Deserialize>::deserialize(de)? {
        Content::Map(entries) => entries,
        other => {
            return Err(D::Error::custom(format!(
                "expected a table, got {}",
                repr(&other)
            )))
        }
    };
    let kind = match entries.iter().position(|(k, _)| k == "kind") {
        None => default.to_string(),
        Some(i) => {
            let (_, value) = entries.remove(i);
            let kind = match value {
                Content::Str(kind) => kind,
                other => {
                    let message = format!("expected a string, got {}", repr(&other));
                    return Err(error_at("kind", &message));
                }
            };
            if !kinds.contains(&kind.as_str()) {
                let message = match noun {
                    Some(noun) => {
                        let mut known = kinds.to_vec();
                        known.sort_unstable();
                        format!(
                            "unknown {noun} {}; known: {}{}",
                            quoted(&kind),
                            known.join(", "),
                            did_you_mean(&kind, kinds)
                        )
                    }
                    None => D::Error::unknown_variant(&kind, kinds)
                        .to_string()
                        .trim_end()
                        .to_string(),
                };
                return Err(error_at("kind", &message));
            }
            kind
        }
    };
    Ok((kind, Content::Map(entries)))
}

/// The table `T` of a tagged table's kind from its other keys (what
/// [`tagged`] gives); an error names the key at fault inside the table.
pub fn kind_table<'de, T: serde::Deserialize<'de>, E: serde::de::Error>(
    keys: Content,
) -> std::result::Result<T, E> {
    serde_path_to_error::deserialize(ContentDeserializer::<E>::new(keys)).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner().to_string();
        let message = message.trim_end();
        // serde names a missing key in its message, at the table's path
        match message
            .strip_prefix("missing field `")
            .and_then(|rest| rest.strip_suffix('`'))
        {
            Some(key) => error_at(&join_path(&path, key), message),
            None => error_at(&path, message),
        }
    })
}

/// Marks a [`Content::Big`] in an error's "unexpected" text, for
/// [`KeyError`] to say what no key takes.
const BIG_MARK: char = '\u{1e}';

/// `s` as Python's `repr` writes a string: single quotes, or double where
/// it holds a single quote and no double one.
pub fn quoted(s: &str) -> String {
    let q = if s.contains('\'') && !s.contains('"') {
        '"'
    } else {
        '\''
    };
    let mut out = String::with_capacity(s.len() + 2);
    out.push(q);
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c == q => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_control() => out.push_str(&c.escape_unicode().to_string()),
            c => out.push(c),
        }
    }
    out.push(q);
    out
}

/// A value as an error message shows it (as Python writes it, the language
/// most configurations come from), cut to 40 characters.
pub fn repr(c: &Content) -> String {
    fn write(c: &Content, out: &mut String) {
        use std::fmt::Write as _;
        if out.len() > 64 {
            return;
        }
        match c {
            Content::Unit => out.push_str("None"),
            Content::Bool(true) => out.push_str("True"),
            Content::Bool(false) => out.push_str("False"),
            Content::I64(v) => {
                let _ = write!(out, "{v}");
            }
            Content::U64(v) => {
                let _ = write!(out, "{v}");
            }
            Content::F64(v) => out.push_str(&float(*v)),
            Content::Str(s) => out.push_str(&quoted(s)),
            Content::Big { negative, exponent } => {
                let sign = if *negative { "-" } else { "" };
                let _ = write!(out, "about {sign}1e{exponent}");
            }
            Content::Seq(items) => {
                out.push('[');
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    write(item, out);
                }
                out.push(']');
            }
            Content::Map(entries) => {
                out.push('{');
                for (i, (k, v)) in entries.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    out.push_str(&quoted(k));
                    out.push_str(": ");
                    write(v, out);
                }
                out.push('}');
            }
        }
    }
    let mut text = String::new();
    write(c, &mut text);
    let chars = text.chars().count();
    if chars <= 40 {
        text
    } else {
        let head: String = text.chars().take(20).collect();
        format!("{head}... (more than 40 characters)")
    }
}

/// A float as Python's `repr` writes it (`1.0`, `0.001`, `1e+20`, `nan`).
pub(crate) fn float(v: f64) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let a = v.abs();
    if a == 0.0 || (1e-4..1e16).contains(&a) {
        let text = format!("{v}");
        if text.contains('.') {
            text
        } else {
            format!("{text}.0")
        }
    } else {
        let text = format!("{v:e}");
        match text.split_once('e') {
            Some((m, e)) if !e.starts_with('-') => format!("{m}e+{e:0>2}"),
            Some((m, e)) => format!("{m}e-{:0>2}", &e[1..]),
            None => text,
        }
    }
}

/// What a key of Rust type `expected` (serde's description) takes, in the
/// configuration's words.
fn noun(expected: &str) -> &str {
    match expected {
        "f64" | "f32" => "a number",
        "u64" | "u32" | "u16" | "u8" | "usize" | "i64" | "i32" => "an integer",
        "a string" | "a kind's name" | "variant identifier" | "a borrowed string" => "a string",
        "a sequence" => "a list",
        "a boolean" => "true or false",
        "a table" | "a map" => "a table",
        e if e.starts_with("struct ") => "a table",
        e if e.starts_with("enum ") => "a string",
        e => e,
    }
}

/// How the message of a key no table of its kind declares starts.
pub const UNKNOWN_KEY: &str = "unknown key";

/// A deserializer's error in the configuration's words: a wrong type is
/// `expected a number, got 'fast'`, an unknown key names the known ones and
/// the one it may have meant, an integer key says its range. The one reader
/// of a configuration ([`crate::config::Config::from_content`]) reads with it,
/// whatever the text or objects it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyError(String);

impl std::fmt::Display for KeyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for KeyError {}

/// The range of an integer key, in a message.
fn integer_range() -> String {
    format!("expected an integer from 0 to {}", u64::MAX)
}

impl serde::de::Error for KeyError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        KeyError(msg.to_string())
    }

    fn invalid_type(unexp: serde::de::Unexpected<'_>, exp: &dyn serde::de::Expected) -> Self {
        use serde::de::Unexpected as U;
        let expected = exp.to_string();
        let what = noun(&expected);
        let got = match unexp {
            U::Other(text) if text.starts_with(BIG_MARK) => {
                let shown = &text[BIG_MARK.len_utf8()..];
                return KeyError(match what {
                    "a number" => format!("about {shown}: too large for a float"),
                    "an integer" => format!("{shown}: {}", integer_range()),
                    _ => format!("expected {what}, got about {shown}"),
                });
            }
            U::Bool(b) => repr(&Content::Bool(b)),
            U::Unsigned(v) => v.to_string(),
            U::Signed(v) => v.to_string(),
            U::Float(v) => float(v),
            U::Str(s) => quoted(s),
            U::Unit | U::Option => "None".to_string(),
            U::Seq => "a list".to_string(),
            U::Map => "a table".to_string(),
            other => other.to_string(),
        };
        KeyError(format!("expected {what}, got {got}"))
    }

    fn invalid_value(unexp: serde::de::Unexpected<'_>, exp: &dyn serde::de::Expected) -> Self {
        use serde::de::Unexpected as U;
        let expected = exp.to_string();
        match (unexp, noun(&expected)) {
            (U::Signed(v), "an integer") => KeyError(format!("{v}: {}", integer_range())),
            (U::Unsigned(v), "an integer") => KeyError(format!("{v}: {}", integer_range())),
            (unexp, _) => KeyError(format!("invalid value: {unexp}, expected {expected}")),
        }
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        let list = |names: &[&str]| {
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let options = match expected {
            [] => "there are no variants".to_string(),
            [one] => format!("expected `{one}`"),
            [a, b] => format!("expected `{a}` or `{b}`"),
            names => format!("expected one of {}", list(names)),
        };
        KeyError(format!(
            "unknown variant `{variant}`, {options}{}",
            did_you_mean(variant, expected)
        ))
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        let mut known = expected.to_vec();
        known.sort_unstable();
        KeyError(format!(
            "{UNKNOWN_KEY}{}; known: {}",
            did_you_mean(field, expected),
            known.join(", ")
        ))
    }
}

/// `name` without case, underscores or hyphens: `KI`, `k_i` and `K-I` all
/// fold to `ki`.
fn folded(name: &str) -> String {
    name.chars()
        .filter(|c| *c != '_' && *c != '-')
        .flat_map(char::to_lowercase)
        .collect()
}

/// Ratcliff and Obershelp's similarity of `a` and `b`, `2 M / (|a| + |b|)`
/// with M the characters of their matching blocks (Python's
/// `difflib.SequenceMatcher.ratio`, without its junk heuristic, which only
/// acts on texts of 200 characters or more).
fn similarity(a: &[char], b: &[char]) -> f64 {
    fn matched(a: &[char], b: &[char]) -> usize {
        // the longest common block, the earliest in a, then in b
        let (mut best, mut at_a, mut at_b) = (0, 0, 0);
        for i in 0..a.len() {
            for j in 0..b.len() {
                let mut k = 0;
                while i + k < a.len() && j + k < b.len() && a[i + k] == b[j + k] {
                    k += 1;
                }
                if k > best {
                    (best, at_a, at_b) = (k, i, j);
                }
            }
        }
        if best == 0 {
            return 0;
        }
        best + matched(&a[..at_a], &b[..at_b]) + matched(&a[at_a + best..], &b[at_b + best..])
    }
    let total = a.len() + b.len();
    if total == 0 {
        return 1.0;
    }
    2.0 * matched(a, b) as f64 / total as f64
}

/// `"; did you mean K_I?"` for the `known` names `name` may have meant:
/// those equal to it but for case, underscores and hyphens, else the (at
/// most three) closest spellings of similarity 0.6 or more (Python's
/// `difflib.get_close_matches`); `""` where none is close.
pub fn did_you_mean(name: &str, known: &[&str]) -> String {
    if name.chars().count() > 200 {
        return String::new();
    }
    let mut known: Vec<&str> = known.to_vec();
    known.sort_unstable();
    known.dedup();
    let target = folded(name);
    let mut same: Vec<&str> = known
        .iter()
        .copied()
        .filter(|k| folded(k) == target)
        .collect();
    if same.is_empty() {
        let target: Vec<char> = target.chars().collect();
        // by folded name, the last known name of each (as a dict keeps it)
        let mut by_fold: Vec<(String, &str)> = Vec::new();
        for k in &known {
            let f = folded(k);
            match by_fold.iter_mut().find(|(g, _)| *g == f) {
                Some(slot) => slot.1 = k,
                None => by_fold.push((f, k)),
            }
        }
        let mut scored: Vec<(f64, &String, &str)> = by_fold
            .iter()
            .map(|(f, k)| (similarity(&target, &f.chars().collect::<Vec<_>>()), f, *k))
            .filter(|(score, _, _)| *score >= 0.6)
            .collect();
        scored.sort_by(|x, y| y.0.total_cmp(&x.0).then_with(|| y.1.cmp(x.1)));
        same = scored.into_iter().take(3).map(|(_, _, k)| k).collect();
    }
    if same.is_empty() {
        String::new()
    } else {
        format!("; did you mean {}?", same.join(" or "))
    }
}

/// Room reserved for a sequence or map at most, whatever length it announces.
const ROOM: usize = 4096;

/// The items of a sequence being deserialized.
pub fn seq_items<'de, A: serde::de::SeqAccess<'de>, T: serde::Deserialize<'de>>(
    mut seq: A,
) -> std::result::Result<Vec<T>, A::Error> {
    let mut items = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(ROOM));
    while let Some(item) = seq.next_element()? {
        items.push(item);
    }
    Ok(items)
}

/// The entries of a map being deserialized, in the order written (a key
/// written twice is kept twice, for the reader to judge).
pub fn map_entries<'de, A: serde::de::MapAccess<'de>, V: serde::Deserialize<'de>>(
    mut map: A,
) -> std::result::Result<Vec<(String, V)>, A::Error> {
    let mut entries = Vec::with_capacity(map.size_hint().unwrap_or(0).min(ROOM));
    while let Some(entry) = map.next_entry()? {
        entries.push(entry);
    }
    Ok(entries)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_close_name_is_suggested_as_python_suggests_it() {
        let known = ["K", "K_I", "K_lambda", "rho", "delta"];
        assert_eq!(did_you_mean("KI", &known), "; did you mean K_I?");
        assert_eq!(did_you_mean("kii", &known), "; did you mean K_I?");
        assert_eq!(did_you_mean("Rho", &known), "; did you mean rho?");
        assert_eq!(did_you_mean("zzz", &known), "");
        assert_eq!(
            did_you_mean("radios", &["center", "radius"]),
            "; did you mean radius?"
        );
    }

    #[test]
    fn values_are_shown_as_python_writes_them() {
        assert_eq!(repr(&Content::Str("fast".into())), "'fast'");
        assert_eq!(repr(&Content::Str("it's".into())), "\"it's\"");
        assert_eq!(repr(&Content::Seq(vec![Content::I64(1)])), "[1]");
        assert_eq!(repr(&Content::Bool(true)), "True");
        assert_eq!(float(1e20), "1e+20");
        assert_eq!(float(1.5), "1.5");
        assert_eq!(float(2.0), "2.0");
        assert_eq!(float(1e-5), "1e-05");
    }

    kind_keys! {
        /// A kind for the test.
        struct Keys {
            /// Required (m).
            must: f64,
            /// Optional (m). Default 2.
            may: f64 = 2.0,
        }
    }

    fn read(json: &str) -> std::result::Result<Keys, String> {
        let content: Content = serde_json::from_str(json).map_err(|e| e.to_string())?;
        kind_table::<Keys, serde_json::Error>(content).map_err(|e| {
            let (path, message) = split_path(".", &e.to_string());
            format!("{path}: {message}")
        })
    }

    #[test]
    fn a_kinds_keys_take_their_defaults_and_name_a_missing_or_unknown_key() {
        let keys = read(r#"{"must": 1.0}"#).unwrap();
        assert_eq!((keys.must, keys.may), (1.0, 2.0));
        assert_eq!(
            read(r#"{"may": 1.0}"#).unwrap_err(),
            "must: missing field `must`"
        );
        let unknown = read(r#"{"must": 1.0, "other": 1.0}"#).unwrap_err();
        assert!(
            unknown.starts_with("other: unknown field `other`"),
            "{unknown}"
        );
        let wrong = read(r#"{"must": "x"}"#).unwrap_err();
        assert!(wrong.starts_with("must: invalid type"), "{wrong}");
    }

    #[test]
    fn a_kinds_schema_marks_the_keys_without_default_required() {
        let schema = Keys::table_schema();
        assert_eq!(schema.doc, "A kind for the test.");
        let fields: Vec<_> = schema
            .fields
            .iter()
            .map(|f| (f.name, f.required, f.default.clone()))
            .collect();
        assert_eq!(
            fields,
            vec![
                ("must", true, serde_json::Value::Null),
                ("may", false, serde_json::json!(2.0)),
            ]
        );
    }
}
