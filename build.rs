//! With the `c-library` feature (the wheel's, pyproject.toml), builds the C
//! library of `c/` (`libmotionforce_c.so`, no Python in it) and lays it out
//! under `python/motionforce/c/` with its header, CMake version file and
//! pkg-config file, where the wheel and an editable install take it from.
//! Without the feature (`cargo build`, `cargo test`, clippy) it does nothing.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, SystemTime};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if env::var_os("CARGO_FEATURE_C_LIBRARY").is_none() {
        return;
    }
    let started = SystemTime::now();
    if let Err(message) = build_c_library(started) {
        // cargo shows a build script's stderr; a plain message beats a panic's
        eprintln!("motionforce build script: {message}");
        std::process::exit(1);
    }
}

fn build_c_library(started: SystemTime) -> Result<(), String> {
    let root = PathBuf::from(env::var("CARGO_MANIFEST_DIR").map_err(|e| e.to_string())?);
    // What the C library is built from: the core's sources and the C crate.
    for path in ["rust", "c", "include", "Cargo.toml", "Cargo.lock"] {
        println!("cargo:rerun-if-changed={}", root.join(path).display());
    }
    // A source distribution has no workspace: the C crate is a root of its own
    // there, and takes the core's lock file, so that both builds use the same
    // versions of every crate.
    let manifest = fs::read_to_string(root.join("Cargo.toml")).map_err(|e| e.to_string())?;
    let c_lock = root.join("c/Cargo.lock");
    if !manifest.contains("[workspace]") && !c_lock.exists() && root.join("Cargo.lock").exists() {
        copy(&root.join("Cargo.lock"), &c_lock)?;
        backdate(&c_lock, started)?;
    }
    let out_dir = PathBuf::from(env::var("OUT_DIR").map_err(|e| e.to_string())?);
    // OUT_DIR is <target>/<profile>/build/motionforce-HASH/out: the C build
    // gets a target directory of its own beside the profile's (cargo locks the
    // outer one while this runs), shared by every build of this profile.
    let profile_dir = out_dir
        .ancestors()
        .nth(3)
        .ok_or_else(|| format!("unexpected OUT_DIR {}", out_dir.display()))?;
    let target_dir = profile_dir.join("c-library");
    let profile = env::var("PROFILE").map_err(|e| e.to_string())?;
    let cargo = env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut build = Command::new(&cargo);
    build
        .current_dir(&root)
        .args(["rustc", "--lib", "--crate-type", "cdylib"])
        // by its own manifest: a source distribution has no workspace
        .arg("--manifest-path")
        .arg(root.join("c/Cargo.toml"))
        .arg("--target-dir")
        .arg(&target_dir);
    if profile == "release" {
        build.arg("--release");
    }
    let target = env::var("TARGET").map_err(|e| e.to_string())?;
    let mut built_dir = target_dir.clone();
    if env::var("HOST").ok().as_deref() != Some(target.as_str()) {
        build.args(["--target", &target]);
        built_dir.push(&target);
    }
    built_dir.push(&profile);
    // What cargo tells this script about the outer build (its features above
    // all: c-library would build again from the inner build's script) is not
    // the inner build's.
    for (key, _) in env::vars_os() {
        let key = key.to_string_lossy();
        if key.starts_with("CARGO_FEATURE_")
            || key.starts_with("CARGO_CFG_")
            || key.starts_with("DEP_")
            || [
                "CARGO_TARGET_DIR",
                "CARGO_BUILD_TARGET_DIR",
                "OUT_DIR",
                "RUSTC_WORKSPACE_WRAPPER",
            ]
            .contains(&key.as_ref())
        {
            build.env_remove(key.as_ref());
        }
    }
    let status = build.status().map_err(|e| format!("{cargo}: {e}"))?;
    if !status.success() {
        return Err(format!("building the C library (c/) failed: {status}"));
    }
    let built = built_dir.join("libmotionforce_c.so");
    let dest = root.join("python/motionforce/c");
    let version = env::var("CARGO_PKG_VERSION").map_err(|e| e.to_string())?;
    let outputs = [
        dest.join("lib/libmotionforce_c.so"),
        dest.join("include/motionforce.h"),
        dest.join("lib/cmake/motionforce/motionforceConfigVersion.cmake"),
        dest.join("lib/pkgconfig/motionforce.pc"),
    ];
    copy(&built, &outputs[0])?;
    copy(&root.join("include/motionforce.h"), &outputs[1])?;
    write(&outputs[2], &config_version(&version))?;
    write(&outputs[3], &pkg_config(&version))?;
    // A layout deleted, or written by another build (another target directory
    // or profile), runs this script again. cargo compares their times with this
    // run's start, so they are dated before it: else every build would run it.
    for path in &outputs {
        println!("cargo:rerun-if-changed={}", path.display());
        backdate(path, started)?;
    }
    Ok(())
}

/// Dates `path` a minute before `started`, the start of this run.
fn backdate(path: &Path, started: SystemTime) -> Result<(), String> {
    fs::File::open(path)
        .and_then(|f| f.set_modified(started - Duration::from_secs(60)))
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Copies `from` to `to` through a temporary file and a rename, so that a
/// program running on the old library keeps its file (a new inode replaces
/// it); a `to` that holds `from`'s bytes already is left as it is.
fn copy(from: &Path, to: &Path) -> Result<(), String> {
    let bytes = fs::read(from).map_err(|e| format!("{}: {e}", from.display()))?;
    if fs::read(to).is_ok_and(|old| old == bytes) {
        return Ok(());
    }
    let parent = to.parent().expect("a file's folder");
    fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    let partial = to.with_extension("partial");
    fs::write(&partial, &bytes).map_err(|e| format!("{}: {e}", partial.display()))?;
    // the source's mode: the library's executable bits, the header's none
    let mode = fs::metadata(from).map_err(|e| format!("{}: {e}", from.display()))?;
    fs::set_permissions(&partial, mode.permissions())
        .map_err(|e| format!("{}: {e}", partial.display()))?;
    fs::rename(&partial, to).map_err(|e| format!("{}: {e}", to.display()))
}

/// Writes `text` to `path` unless it holds it already (an unchanged file keeps
/// its time, and nothing downstream rebuilds).
fn write(path: &Path, text: &str) -> Result<(), String> {
    if fs::read_to_string(path).is_ok_and(|old| old == text) {
        return Ok(());
    }
    fs::create_dir_all(path.parent().expect("a file's folder"))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// CMake's version check of `find_package(motionforce X.Y)`: the same major
/// version (the minor while it is 0), and at least the one asked for.
fn config_version(version: &str) -> String {
    format!(
        r#"# Generated by build.rs: the version check of find_package(motionforce).
set(PACKAGE_VERSION "{version}")
string(REGEX MATCH "^[0-9]+\\.[0-9]+" _mf_series "${{PACKAGE_VERSION}}")
string(REGEX MATCH "^[0-9]+\\.[0-9]+" _mf_asked "${{PACKAGE_FIND_VERSION}}")
if(PACKAGE_FIND_VERSION AND PACKAGE_VERSION VERSION_LESS PACKAGE_FIND_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
elseif(PACKAGE_FIND_VERSION AND NOT _mf_series STREQUAL _mf_asked)
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
else()
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
  if(PACKAGE_FIND_VERSION STREQUAL PACKAGE_VERSION)
    set(PACKAGE_VERSION_EXACT TRUE)
  endif()
endif()
if(NOT CMAKE_SIZEOF_VOID_P STREQUAL "8")
  set(PACKAGE_VERSION "${{PACKAGE_VERSION}} (64-bit)")
  set(PACKAGE_VERSION_UNSUITABLE TRUE)
endif()
"#
    )
}

/// pkg-config's file, relocatable: its prefix is found from its own folder.
fn pkg_config(version: &str) -> String {
    format!(
        "# Generated by build.rs. Libs holds the rpath a program needs to find\n\
         # the library where it is installed.\n\
         prefix=${{pcfiledir}}/../..\n\
         libdir=${{prefix}}/lib\n\
         includedir=${{prefix}}/include\n\
         \n\
         Name: motionforce\n\
         Description: The standalone robust / adaptive robust motion/force controller (C interface)\n\
         Version: {version}\n\
         Libs: -L${{libdir}} -Wl,-rpath,${{libdir}} -lmotionforce_c\n\
         Cflags: -I${{includedir}}\n"
    )
}
