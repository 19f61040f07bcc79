//! The C interface from C: `tests/c/test_controller.c` compiled with `cc`
//! against the library this test links (the cdylib cargo builds beside it),
//! run on a simulator's measurements; its torques are the Rust API's, bit
//! for bit. `examples/ros2_control_shape.cpp` is compiled and run too where
//! a C++ compiler is found.

use motionforce::config::{Config, ModeKind};
use motionforce::sim;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The folder of the `libmotionforce.so` cargo built for this test run.
fn library_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap().to_path_buf();
    assert!(
        deps.join("libmotionforce.so").exists(),
        "no libmotionforce.so in {}",
        deps.display()
    );
    deps
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("motionforce-capi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn compile(compiler: &str, source: &Path, out: &Path, extra: &[&str]) {
    let lib = library_dir();
    let status = Command::new(compiler)
        .args(extra)
        .arg("-Wall")
        .arg("-Wextra")
        .arg("-Werror")
        .arg("-I")
        .arg(root().join("include"))
        .arg(source)
        .arg("-o")
        .arg(out)
        .arg(format!("-L{}", lib.display()))
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .arg("-lmotionforce")
        .arg("-lm")
        .status()
        .unwrap_or_else(|e| panic!("{compiler}: {e}"));
    assert!(
        status.success(),
        "{compiler} failed on {}",
        source.display()
    );
}

fn run(exe: &Path, args: &[&Path]) -> String {
    // cargo's LD_LIBRARY_PATH would come before the rpath and may hold an
    // older build of the library (target/debug/ from a `cargo build`).
    let out = Command::new(exe)
        .args(args)
        .env_remove("LD_LIBRARY_PATH")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{} failed: {}",
        exe.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn hex(v: &[f64]) -> String {
    v.iter().map(|x| format!(" {:016x}", x.to_bits())).collect()
}

/// The scenario's TOML text in sampled mode, as the C program reads it.
fn sampled_toml(name: &str) -> (Config, String) {
    let path = root().join(format!("python/motionforce/scenarios/{name}.toml"));
    let mut cfg = Config::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    cfg.mode = ModeKind::Sampled;
    cfg.duration = 0.2;
    let text = toml::to_string(&cfg).unwrap();
    (cfg, text)
}

#[test]
fn the_c_program_computes_the_rust_torques_bit_for_bit() {
    let exe = scratch("test_controller");
    compile(
        "cc",
        &root().join("tests/c/test_controller.c"),
        &exe,
        &["-std=c99"],
    );
    for name in ["paper-holonomic", "paper-nonholonomic", "n-link-wall"] {
        let (cfg, text) = sampled_toml(name);
        // The inputs: a simulator's measurements, with periods that vary.
        let mut run = sim::build(&cfg).unwrap();
        let mut ctrl = sim::build_controller(&cfg).unwrap();
        let s = ctrl.sizes();
        let (mut inputs, mut want) = (String::new(), String::new());
        writeln!(want, "sizes {} {} {} {}", s.n, s.m, s.r, s.c).unwrap();
        let mut tau = vec![0.0; s.m];
        for k in 0..run.progress().1 {
            let x = run.observe().unwrap();
            let period = cfg.control_period * (1.0 + 0.25 * (k % 3) as f64);
            writeln!(
                inputs,
                "{}{}{}{}",
                hex(&[x.t, period]),
                hex(&x.q),
                hex(&x.qdot),
                hex(&x.lam)
            )
            .unwrap();
            ctrl.update(x.t, &x.q, &x.qdot, &x.lam, period, &mut tau)
                .unwrap();
            writeln!(want, "tau{}", hex(&tau)).unwrap();
            run.step(1).unwrap();
        }
        let (e_int, c_hat) = ctrl.state();
        writeln!(want, "state{}", hex(&e_int)).unwrap();
        writeln!(want, "c_hat{}", hex(&c_hat)).unwrap();
        let cfg_path = scratch(&format!("{name}.toml"));
        let in_path = scratch(&format!("{name}.txt"));
        std::fs::write(&cfg_path, text).unwrap();
        std::fs::write(&in_path, inputs).unwrap();
        let out = run_c(&exe, &cfg_path, &in_path);
        let (torques, checks) = out.split_at(out.find("check ").unwrap());
        assert_eq!(torques, want, "{name}");
        let codes: Vec<(&str, i32)> = checks
            .lines()
            .filter_map(|l| l.strip_prefix("check "))
            .map(|l| {
                let (k, v) = l.split_once(' ').unwrap();
                (k, v.parse().unwrap())
            })
            .collect();
        let want_codes = [
            ("null", -1),
            ("null_q", -1),
            ("size_q", -2),
            ("size_tau", -2),
            ("nan_q", -3),
            ("inf_t", -3),
            ("bad_period", -4),
            ("untouched", 1),
            ("message", 1),
            ("advance_alone", -4),
            ("torque", 0),
            ("advance", 0),
            ("advance_twice", -4),
            ("set", if s.r == 1 { 0 } else { -8 }),
            ("set_bad", -8),
            ("set_plant", -8),
            ("saturations", 0),
            ("saturations_value", 0),
            ("reset", 0),
            ("rates", 0),
            ("rates_size", -2),
            ("new_bad", 1),
            ("new_null", 1),
            ("version", 1),
        ];
        assert_eq!(codes, want_codes, "{name}");
        assert!(checks.ends_with("done\n"));
    }
}

fn run_c(exe: &Path, cfg: &Path, inputs: &Path) -> String {
    run(exe, &[cfg, inputs])
}

fn has(program: &str) -> bool {
    Command::new(program)
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

#[test]
fn the_ros2_control_shaped_example_compiles_and_runs() {
    if !has("g++") {
        eprintln!("no g++: the C++ example is not compiled");
        return;
    }
    let exe = scratch("ros2_control_shape");
    compile(
        "g++",
        &root().join("examples/ros2_control_shape.cpp"),
        &exe,
        &["-std=c++17"],
    );
    let cfg = root().join("python/motionforce/scenarios/paper-holonomic.toml");
    let out = run(&exe, &[&cfg]);
    assert!(out.contains("configured: n = 2, m = 2"), "{out}");
    assert!(out.contains("updates: 1000"), "{out}");
}

/// `mf_controller_new` on a URDF plant whose `path` names a FIFO, a device
/// or a directory returns NULL at once (no reader waits on the FIFO), its
/// error naming `plant.path` and the file.
#[cfg(target_os = "linux")]
#[test]
fn a_plant_path_that_is_no_regular_file_is_refused_at_once() {
    use std::ffi::{CStr, CString};
    let text = std::fs::read_to_string(root().join("python/motionforce/scenarios/ur5-table.toml"))
        .unwrap();
    let fifo = scratch("robot.urdf");
    let _ = std::fs::remove_file(&fifo);
    let c = CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: `c` is a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let dir = scratch("");
    for (path, reason) in [
        (fifo.to_str().unwrap(), "not a regular file"),
        ("/dev/null", "not a regular file"),
        (dir.to_str().unwrap(), "is a directory"),
    ] {
        let toml = text.replace("path = \"robot:ur5\"", &format!("path = {path:?}"));
        assert_ne!(toml, text);
        let toml = CString::new(toml).unwrap();
        let mut err = vec![0 as std::ffi::c_char; 1024];
        // SAFETY: a NUL-terminated text and a writable buffer of its length.
        let ctrl = unsafe {
            motionforce::capi::mf_controller_new(toml.as_ptr(), err.as_mut_ptr(), err.len())
        };
        assert!(ctrl.is_null());
        // SAFETY: the error is NUL-terminated within the buffer.
        let message = unsafe { CStr::from_ptr(err.as_ptr()) }.to_string_lossy();
        assert!(message.contains("plant.path"), "{message}");
        assert!(
            message.contains(path) && message.contains(reason),
            "{message}"
        );
    }
    std::fs::remove_file(&fifo).unwrap();
}
