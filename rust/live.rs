//! Live changes: one key of a running simulation's or controller's
//! configuration set at the loop's rate, validated with its own section
//! only (a whole configuration is not parsed and built again).

use crate::config::{Config, ControllerConfig, DisturbanceConfig, ReferenceConfig};
use crate::error::{Error, Result};
use crate::schema::{split_path, Content, ContentDeserializer, KeyError};
use serde::de::DeserializeOwned;
use serde::Deserialize;
use serde::Serialize;

/// The sections of a configuration that change while a loop runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Sections {
    /// `controller.*`.
    pub controller: ControllerConfig,
    /// `reference.*`.
    pub reference: ReferenceConfig,
    /// `disturbance.*`.
    pub disturbance: DisturbanceConfig,
}

/// Which section a live key belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    /// `controller.*`.
    Controller,
    /// `reference.*`.
    Reference,
    /// `disturbance.*`.
    Disturbance,
}

impl Sections {
    /// The live sections of `cfg`.
    pub fn of(cfg: &Config) -> Self {
        Sections {
            controller: cfg.controller.clone(),
            reference: cfg.reference.clone(),
            disturbance: cfg.disturbance.clone(),
        }
    }

    /// The section of `key` with `key` set to `value_json` (a JSON text),
    /// parsed as a configuration file's would be; which section it is.
    /// `allowed` lists the sections that may change; errors name the key.
    pub fn with_value(
        &self,
        key: &str,
        value_json: &str,
        allowed: &[Section],
    ) -> Result<(Sections, Section)> {
        check_key(key)?;
        let (head, rest) = key.split_once('.').unwrap_or((key, ""));
        let section = match head {
            "controller" => Section::Controller,
            "reference" => Section::Reference,
            "disturbance" => Section::Disturbance,
            _ => None.ok_or_else(|| refused(key, allowed))?,
        };
        if !allowed.contains(&section) {
            return Err(refused(key, allowed));
        }
        let mut out = self.clone();
        match section {
            Section::Controller => out.controller = set(&self.controller, head, rest, value_json)?,
            Section::Reference => out.reference = set(&self.reference, head, rest, value_json)?,
            Section::Disturbance => {
                out.disturbance = set(&self.disturbance, head, rest, value_json)?
            }
        }
        Ok((out, section))
    }
}

/// A dotted key has no empty part (`controller.` is no key, `controller` the
/// whole section): the rule the Python layer applies to every key it sets.
pub fn check_key(key: &str) -> Result<()> {
    if key.split('.').any(str::is_empty) {
        return Err(Error::config(
            key,
            "not a dotted key (a name such as controller.K_I, no empty part)",
        ));
    }
    Ok(())
}

#[cold]
fn refused(key: &str, allowed: &[Section]) -> Error {
    let names: Vec<&str> = allowed
        .iter()
        .map(|s| match s {
            Section::Controller => "controller.*",
            Section::Reference => "reference.*",
            Section::Disturbance => "disturbance.*",
        })
        .collect();
    Error::config(key, format!("only {} change live", names.join(", ")))
}

/// `section` (the table `prefix`) with its dotted `key` set to `value_json`;
/// an empty `key`, the whole section.
fn set<T: Serialize + DeserializeOwned>(
    section: &T,
    prefix: &str,
    key: &str,
    value_json: &str,
) -> Result<T> {
    let full = if key.is_empty() {
        prefix.to_string()
    } else {
        format!("{prefix}.{key}")
    };
    let internal = |e: serde_json::Error| Error::config(&full, format!("internal: {e}"));
    let mut tree = serde_json::to_value(section).map_err(internal)?;
    let mut node = &mut tree;
    // An empty key sets the whole section (its keys not given take their
    // defaults): how a tagged table changes its kind with its kind's keys.
    for part in key.split('.').filter(|_| !key.is_empty()) {
        node = node
            .as_object_mut()
            .and_then(|table| table.get_mut(part))
            .ok_or_else(|| Error::config(&full, "no such key"))?;
    }
    *node = serde_json::from_str(value_json)
        .map_err(|e| Error::config(&full, format!("not a JSON value: {e}")))?;
    // the common case, a value the section takes, read straight from the tree
    if let Ok(section) = T::deserialize(&tree) {
        return Ok(section);
    }
    // a refusal read again as a whole configuration's table is: the same words
    let content = Content::deserialize(&tree).map_err(internal)?;
    serde_path_to_error::deserialize(ContentDeserializer::<KeyError>::new(content)).map_err(|e| {
        let path = e.path().to_string();
        let (path, message) = split_path(&path, &e.into_inner().to_string());
        let field = if path == "." {
            prefix.to_string()
        } else {
            format!("{prefix}.{path}")
        };
        Error::config(field, message)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Sections {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/python/motionforce/scenarios/paper-holonomic.toml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        Sections::of(&crate::config::Config::from_toml(&text).unwrap())
    }

    const ALL: [Section; 3] = [
        Section::Controller,
        Section::Reference,
        Section::Disturbance,
    ];

    #[test]
    fn one_key_changes_and_nothing_else() {
        let s = paper();
        let (out, which) = s.with_value("controller.K_I", "[2.0]", &ALL).unwrap();
        assert_eq!(which, Section::Controller);
        assert_eq!(out.controller.k_i, vec![2.0]);
        let mut want = s.clone();
        want.controller.k_i = vec![2.0];
        assert_eq!(out, want);
        let (out, _) = s.with_value("controller.delta.scale", "0.5", &ALL).unwrap();
        assert_eq!(out.controller.delta.scale, 0.5);
        let (out, _) = s.with_value("reference.lambda_d", "[3]", &ALL).unwrap();
        assert_eq!(out.reference.lambda_d, vec![3.0]);
    }

    #[test]
    fn a_whole_section_changes_with_its_keys_not_given_at_their_defaults() {
        let s = paper();
        let table = r#"{"kind": "constant", "amplitude": [1.0, 2.0]}"#;
        let (out, which) = s.with_value("disturbance", table, &ALL).unwrap();
        assert_eq!(which, Section::Disturbance);
        let want = DisturbanceConfig {
            kind: crate::config::DisturbanceKind::Constant,
            amplitude: vec![1.0, 2.0],
            ..Default::default()
        };
        assert_eq!(out.disturbance, want);
        let (out, _) = s
            .with_value("controller.delta", r#"{"kind": "constant"}"#, &ALL)
            .unwrap();
        assert_eq!(
            out.controller.delta,
            crate::config::ScheduleConfig {
                kind: crate::config::ScheduleKind::Constant,
                ..Default::default()
            }
        );
    }

    #[test]
    fn errors_name_the_key() {
        let s = paper();
        let field =
            |key: &str, value: &str, allowed: &[Section]| match s.with_value(key, value, allowed) {
                Err(Error::Config { field, .. }) => field,
                other => panic!("{key}: {other:?}"),
            };
        assert_eq!(field("controller.K_J", "[1]", &ALL), "controller.K_J");
        assert_eq!(field("controller.K_I", "\"x\"", &ALL), "controller.K_I");
        assert_eq!(field("controller.K_I", "[1,", &ALL), "controller.K_I");
        assert_eq!(field("controller.law", "\"nope\"", &ALL), "controller.law");
        assert_eq!(field("plant.m1", "1", &ALL), "plant.m1");
        assert_eq!(field("controller", "5", &ALL), "controller");
        assert_eq!(
            field("controller", r#"{"law": "nope"}"#, &ALL),
            "controller.law"
        );
        assert_eq!(
            field("disturbance.kind", "\"none\"", &ALL[..2]),
            "disturbance.kind"
        );
    }

    #[test]
    fn a_key_with_an_empty_part_is_refused() {
        let s = paper();
        for key in [
            "controller.",
            "",
            ".",
            "controller..K_I",
            ".controller",
            "reference.x.",
        ] {
            match s.with_value(key, "[2.0]", &ALL) {
                Err(Error::Config { field, message }) => {
                    assert_eq!(field, key);
                    assert!(message.starts_with("not a dotted key"), "{key}: {message}");
                }
                other => panic!("{key}: {other:?}"),
            }
        }
        // the whole section is a key of one part
        let table = r#"{"kind": "constant", "amplitude": [1.0, 2.0]}"#;
        assert!(s.with_value("disturbance", table, &ALL).is_ok());
    }
}
