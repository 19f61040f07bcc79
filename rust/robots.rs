//! Robot files named `robot:NAME`: a URDF of example-robot-data, by a short
//! name of [`ROBOTS`] (`robot:ur5`) or by its path under the package's
//! `robots/` folder (`robot:ur_description/urdf/ur5_gripper.urdf`). The one
//! rule for every host (the C interface, Python, the command line):
//!
//! 1. the folder is [`ENV`] (`MOTIONFORCE_ROBOTS`) where that is set;
//! 2. else the first that exists of the folders the host adds (Python adds
//!    the folder of the `example-robot-data` distribution it has installed),
//!    then `<prefix>/share/example-robot-data/robots` for each prefix of
//!    `CMAKE_PREFIX_PATH` and `CONDA_PREFIX`, and of [`PREFIXES`];
//!
//! and the file must lie under that folder.

use std::path::{Path, PathBuf};

/// What a robot's file name starts with.
pub const PREFIX: &str = "robot:";

/// The environment variable that names the robots' folder (example-robot-data's
/// `robots/`), before any other.
pub const ENV: &str = "MOTIONFORCE_ROBOTS";

/// The folder of example-robot-data's robots under an installation prefix.
pub const SHARE: &str = "share/example-robot-data/robots";

/// Installation prefixes searched after the environment's.
pub const PREFIXES: &[&str] = &["/opt/openrobots", "/usr/local", "/usr"];

/// Short names of fixed-base arms, and their files under the robots' folder.
pub const ROBOTS: &[(&str, &str)] = &[
    ("ur3", "ur_description/urdf/ur3_robot.urdf"),
    ("ur5", "ur_description/urdf/ur5_robot.urdf"),
    ("ur10", "ur_description/urdf/ur10_robot.urdf"),
    ("panda", "panda_description/urdf/panda.urdf"),
    ("kinova", "kinova_description/robots/kinova.urdf"),
    ("so100", "so_arm_description/urdf/so100.urdf"),
    ("talos-left-arm", "talos_data/robots/talos_left_arm.urdf"),
    (
        "double-pendulum",
        "double_pendulum_description/urdf/double_pendulum.urdf",
    ),
];

/// The folders searched, in order, with `extra` (the host's) first after
/// the environment variable; only [`ENV`]'s where it is set.
pub fn folders(extra: &[PathBuf]) -> Vec<PathBuf> {
    if let Some(dir) = std::env::var_os(ENV).filter(|d| !d.is_empty()) {
        return vec![PathBuf::from(dir)];
    }
    let mut out = extra.to_vec();
    let mut prefixes: Vec<PathBuf> = Vec::new();
    for var in ["CMAKE_PREFIX_PATH", "CONDA_PREFIX"] {
        if let Some(value) = std::env::var_os(var) {
            prefixes.extend(std::env::split_paths(&value).filter(|p| !p.as_os_str().is_empty()));
        }
    }
    prefixes.extend(PREFIXES.iter().map(PathBuf::from));
    out.extend(prefixes.iter().map(|p| p.join(SHARE)));
    out
}

/// Why no folder was found: where they were looked for.
fn not_found(extra: &[PathBuf]) -> String {
    if let Some(dir) = std::env::var_os(ENV).filter(|d| !d.is_empty()) {
        return format!(
            "{ENV} = {} is not a folder (it names example-robot-data's robots/ folder)",
            Path::new(&dir).display()
        );
    }
    let host = if extra.is_empty() {
        String::new()
    } else {
        let shown: Vec<String> = extra.iter().map(|p| p.display().to_string()).collect();
        format!("{}, ", shown.join(", "))
    };
    format!(
        "example-robot-data's robots/ folder is not found: set {ENV} to it, or install \
         example-robot-data where {host}<prefix>/{SHARE} exists for a prefix of \
         CMAKE_PREFIX_PATH, CONDA_PREFIX, {} (in Python: pip install 'motionforce[robots]')",
        PREFIXES.join(", ")
    )
}

/// The robots' folder: the first of [`folders`] that is one.
pub fn folder(extra: &[PathBuf]) -> Result<PathBuf, String> {
    folders(extra)
        .into_iter()
        .find(|d| d.is_dir())
        .ok_or_else(|| not_found(extra))
}

/// The file of robot `name` (a short name of [`ROBOTS`] or a path under the
/// robots' folder), or why there is none.
pub fn path(name: &str, extra: &[PathBuf]) -> Result<PathBuf, String> {
    if name.is_empty() {
        return Err("a robot is named by a non-empty string".to_string());
    }
    let folder = folder(extra)?;
    let relative = ROBOTS
        .iter()
        .find(|(short, _)| *short == name)
        .map_or(name, |(_, file)| file);
    let inside = |candidate: &Path| {
        let root = folder.canonicalize().ok()?;
        let file = candidate.canonicalize().ok()?;
        (file.starts_with(&root) && file.is_file()).then_some(file)
    };
    inside(&folder.join(relative)).ok_or_else(|| {
        let known: Vec<&str> = ROBOTS.iter().map(|(short, _)| *short).collect();
        format!(
            "no such robot in {} (short names: {}; or a path under robots/)",
            folder.display(),
            known.join(", ")
        )
    })
}

/// `file` with a `robot:NAME` resolved to its path ([`path`]); any other
/// file name as it is.
pub fn resolve(file: &str, extra: &[PathBuf]) -> Result<String, String> {
    match file.strip_prefix(PREFIX) {
        None => Ok(file.to_string()),
        Some(name) => path(name, extra)
            .map(|p| p.to_string_lossy().into_owned())
            .map_err(|why| format!("{file}: {why}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_is_found_in_the_host_folder_and_nowhere_outside() {
        if std::env::var_os(ENV).is_some() {
            return; // the environment's folder comes first
        }
        let dir = std::env::temp_dir().join(format!("mf-robots-{}", std::process::id()));
        let arm = dir.join("ur_description/urdf");
        std::fs::create_dir_all(&arm).unwrap();
        std::fs::write(arm.join("ur5_robot.urdf"), "<robot name='x'/>").unwrap();
        let extra = [dir.clone()];
        let want = dir
            .join("ur_description/urdf/ur5_robot.urdf")
            .canonicalize()
            .unwrap();
        assert_eq!(path("ur5", &extra).unwrap(), want);
        assert_eq!(
            path("ur_description/urdf/ur5_robot.urdf", &extra).unwrap(),
            want
        );
        assert_eq!(
            resolve("robot:ur5", &extra).unwrap(),
            want.to_string_lossy()
        );
        assert_eq!(resolve("/a/b.urdf", &extra).unwrap(), "/a/b.urdf");
        for bad in [
            "ur6",
            "../../../../../../etc/passwd",
            "/etc/passwd",
            "ur_description",
        ] {
            let why = path(bad, &extra).unwrap_err();
            assert!(why.starts_with("no such robot in "), "{bad}: {why}");
        }
        assert!(path("", &extra).unwrap_err().contains("non-empty"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
