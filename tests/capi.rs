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

mod common;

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

/// A controller of the TOML `text` through the C interface, or its error.
fn c_controller(text: &str) -> Result<*mut motionforce::capi::mf_controller, String> {
    use motionforce::capi::*;
    let text = std::ffi::CString::new(text).unwrap();
    let mut err = vec![0 as std::ffi::c_char; 4096];
    let c = unsafe { mf_controller_new(text.as_ptr(), err.as_mut_ptr(), err.len()) };
    if c.is_null() {
        let message = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) };
        Err(message.to_str().unwrap().to_string())
    } else {
        Ok(c)
    }
}

/// The controller's last error message.
fn last_error(c: *const motionforce::capi::mf_controller) -> String {
    use motionforce::capi::*;
    let mut buf = vec![0 as std::ffi::c_char; 4096];
    let n = unsafe { mf_controller_last_error(c, buf.as_mut_ptr(), buf.len()) };
    let message = unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) };
    assert_eq!(n, message.to_bytes().len());
    message.to_str().unwrap().to_string()
}

fn paper_text() -> String {
    std::fs::read_to_string(root().join("python/motionforce/scenarios/paper-holonomic.toml"))
        .unwrap()
}

#[test]
fn every_failure_sets_last_error_null_arguments_included() {
    use motionforce::capi::*;
    use std::ptr::{null, null_mut};
    let c = c_controller(&paper_text()).unwrap();
    assert_eq!(last_error(c), "");
    let (q, qd, lam) = ([1.0, std::f64::consts::FRAC_PI_2], [0.0; 2], [8.0]);
    let mut tau = [0.0; 2];
    let tau = tau.as_mut_ptr();
    let key = c"controller.K_I";
    // each call fails in its own way; its message is its own, never the last one's
    type Call<'a> = Box<dyn Fn() -> i32 + 'a>;
    let calls: Vec<(&str, Call)> = vec![
        (
            "out is NULL",
            Box::new(|| unsafe { mf_controller_sizes(c, null_mut()) }),
        ),
        (
            "q: has 1 entries, needs 2",
            Box::new(move || unsafe {
                mf_controller_update(
                    c,
                    0.0,
                    1e-3,
                    q.as_ptr(),
                    1,
                    qd.as_ptr(),
                    2,
                    lam.as_ptr(),
                    1,
                    null_mut(),
                    2,
                )
            }),
        ),
        (
            "out is NULL",
            Box::new(|| unsafe { mf_controller_period(c, null_mut()) }),
        ),
        (
            "tau_out is NULL",
            Box::new(move || unsafe {
                mf_controller_update(
                    c,
                    0.0,
                    1e-3,
                    q.as_ptr(),
                    2,
                    qd.as_ptr(),
                    2,
                    lam.as_ptr(),
                    1,
                    null_mut(),
                    2,
                )
            }),
        ),
        (
            "out is NULL",
            Box::new(|| unsafe { mf_controller_saturations(c, null_mut()) }),
        ),
        (
            "q is NULL",
            Box::new(move || unsafe {
                mf_controller_torque(c, 0.0, null(), 2, qd.as_ptr(), 2, lam.as_ptr(), 1, tau, 2)
            }),
        ),
        (
            "e_int is NULL",
            Box::new(|| unsafe { mf_controller_state(c, null_mut(), 1, null_mut(), 5) }),
        ),
        (
            "key is NULL",
            Box::new(|| unsafe { mf_controller_set(c, null(), c"[1.0]".as_ptr()) }),
        ),
        (
            "value_json is NULL",
            Box::new(move || unsafe { mf_controller_set(c, key.as_ptr(), null()) }),
        ),
        (
            "e_int_rate is NULL",
            Box::new(move || unsafe {
                mf_controller_rates(
                    c,
                    0.0,
                    q.as_ptr(),
                    2,
                    qd.as_ptr(),
                    2,
                    lam.as_ptr(),
                    1,
                    tau,
                    2,
                    null_mut(),
                    1,
                    null_mut(),
                    5,
                )
            }),
        ),
        (
            "no torque",
            Box::new(|| unsafe { mf_controller_advance(c, 1e-3) }),
        ),
    ];
    for (want, call) in &calls {
        let code = call();
        assert!(code < 0, "{want}: {code}");
        let message = last_error(c);
        assert!(message.contains(want), "{want}: {message:?}");
    }
    // a NULL controller has no message to keep, and writes an empty one
    assert_eq!(
        unsafe { mf_controller_sizes(null(), null_mut()) },
        MF_ERR_NULL
    );
    assert_eq!(last_error(null()), "");
    unsafe { mf_controller_free(c) };
}

#[test]
fn a_key_with_an_empty_part_is_refused_as_python_refuses_it() {
    use motionforce::capi::*;
    let c = c_controller(&paper_text()).unwrap();
    for key in [
        c"controller.",
        c"controller..K_I",
        c".controller",
        c"",
        c"reference.lambda_d.",
    ] {
        let code = unsafe { mf_controller_set(c, key.as_ptr(), c"[2.0]".as_ptr()) };
        assert_eq!(code, MF_ERR_CONFIG, "{key:?}");
        let message = last_error(c);
        let want = format!(
            "{}: not a dotted key (a name such as controller.K_I, no empty part)",
            key.to_str().unwrap()
        );
        assert_eq!(message, want);
    }
    // a whole section is a key of one part
    let table = c"{\"law\": \"robust\", \"bounds\": [1, 1, 1, 1, 1]}";
    assert_eq!(
        unsafe { mf_controller_set(c, c"controller".as_ptr(), table.as_ptr()) },
        MF_OK
    );
    unsafe { mf_controller_free(c) };
}

#[test]
fn a_datetime_error_names_its_key_once() {
    for (text, want) in [
        (
            "a = 1979-05-27\n",
            "a: a date-time, which no configuration key takes (line 1)",
        ),
        (
            "dt = 1e-4\n[controller]\nK_I = [1979-05-27T07:32:00Z]\n",
            "controller.K_I[0]: a date-time, which no configuration key takes (line 3)",
        ),
    ] {
        assert_eq!(c_controller(text).unwrap_err(), want);
    }
}

/// A bad value for a key of type `ty`: of another type than it takes.
fn bad_value(ty: &str) -> &'static str {
    match ty {
        "String" => "5",
        "Vec<String>" => "[5]",
        _ => "\"bad\"",
    }
}

#[test]
fn a_bad_value_of_any_key_names_the_key_and_its_line() {
    // every key of every table the schema declares, through the C interface
    let mut cases: Vec<(String, String, usize)> = Vec::new();
    let tables: Vec<_> = motionforce::config::table_schemas();
    for (name, table) in &tables {
        let header = match *name {
            "Config" => "",
            "Controller" => "[controller]\n",
            "Schedule" => "[controller.delta]\n",
            "ControllerModel" => "[controller.model]\n",
            "Reference" => "[reference]\n",
            "Disturbance" => "[disturbance]\n",
            other => panic!("a table {other} this test does not know"),
        };
        let prefix = match *name {
            "Config" => "",
            "Controller" => "controller.",
            "Schedule" => "controller.delta.",
            "ControllerModel" => "controller.model.",
            "Reference" => "reference.",
            _ => "disturbance.",
        };
        for f in &table.fields {
            let text = format!("{header}{} = {}\n", f.name, bad_value(f.ty));
            cases.push((
                text,
                format!("{prefix}{}", f.name),
                header.lines().count() + 1,
            ));
        }
    }
    for plant in motionforce::plant::plant_schemas() {
        for f in &plant.table.fields {
            let text = format!(
                "[plant]\nkind = \"{}\"\n{} = {}\n",
                plant.kind,
                f.name,
                bad_value(f.ty)
            );
            cases.push((text, format!("plant.{}", f.name), 3));
        }
    }
    cases.push(("[plant]\nkind = \"bad\"\n".into(), "plant.kind".into(), 2));
    cases.push(("[plant]\nkind = 5\n".into(), "plant.kind".into(), 2));
    cases.push(("plant = 5\n".into(), "plant".into(), 1));
    let surface =
        |keys: &str| format!("[plant]\nkind = \"urdf\"\ntip = \"x\"\n\n[plant.surface]\n{keys}\n");
    cases.push((surface("kind = \"sphre\""), "plant.surface.kind".into(), 6));
    // a key not written is named at its table's line
    cases.push((
        surface("kind = \"sphere\"\ncenter = [0, 0, 0]"),
        "plant.surface.radius".into(),
        5,
    ));
    for (kind, keys) in [
        ("plane", &["normal", "offset"][..]),
        ("sphere", &["center", "radius"]),
        ("point", &["position"]),
    ] {
        for key in keys {
            let text = surface(&format!("kind = \"{kind}\"\n{key} = \"bad\""));
            cases.push((text, format!("plant.surface.{key}"), 7));
        }
        let text = surface(&format!("kind = \"{kind}\"\nnone_such = 1"));
        cases.push((text, "plant.surface.none_such".into(), 7));
    }
    cases.push((
        surface("center = [0, 0, 1]"),
        "plant.surface.center".into(),
        6,
    ));
    cases.push((
        "[plant]\nkind = \"urdf\"\nlocked = []\n".into(),
        "plant.locked".into(),
        3,
    ));
    cases.push((
        "[plant]\nkind = \"urdf\"\nlocked = { a = \"x\" }\n".into(),
        "plant.locked.a".into(),
        3,
    ));
    cases.push((
        "[plant]\nkind = \"urdf\"\ntip = \"x\"\n\npath = \"/nonexistent.urdf\"\n".into(),
        "plant.path".into(),
        5,
    ));
    for (text, key, line) in &cases {
        let message = c_controller(text).unwrap_err();
        assert!(
            (message.starts_with(&format!("{key}: "))
                || message.starts_with(&format!("{key}[0]: ")))
                && message.ends_with(&format!("(line {line})")),
            "{text:?}: {message}"
        );
    }
    let message = c_controller("[plant]\nkind = \"urdf\"\nlocked = []\n").unwrap_err();
    assert!(message.contains("a table of joint = angle"), "{message}");
}

#[test]
fn a_plant_table_without_kind_is_the_paper_arm_as_in_python() {
    let text = "[plant]\nm1 = 1.5\n";
    let c = c_controller(text).unwrap();
    let cfg = Config::from_toml(text).unwrap();
    assert_eq!(cfg.plant.kind(), "two-link-circle");
    match cfg.plant {
        motionforce::config::PlantConfig::TwoLinkCircle(t) => assert_eq!(t.m1, 1.5),
        other => panic!("{other:?}"),
    }
    unsafe { motionforce::capi::mf_controller_free(c) };
}

#[test]
fn every_shipped_scenario_text_builds_a_controller_through_the_c_interface() {
    if common::rerun_with_robots(
        "every_shipped_scenario_text_builds_a_controller_through_the_c_interface",
    ) {
        return;
    }
    let dir = root().join("python/motionforce/scenarios");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 9, "{names:?}");
    for path in names {
        let text = std::fs::read_to_string(&path).unwrap();
        let c = c_controller(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut sizes = motionforce::capi::mf_sizes::default();
        assert_eq!(
            unsafe { motionforce::capi::mf_controller_sizes(c, &mut sizes) },
            0
        );
        assert!(sizes.n >= 2, "{}", path.display());
        unsafe { motionforce::capi::mf_controller_free(c) };
    }
    // a robot that is not there is named with the key and its line
    let text = "[plant]\nkind = \"urdf\"\ntip = \"tool0\"\npath = \"robot:ur6\"\n";
    let message = c_controller(text).unwrap_err();
    assert!(
        message.starts_with("plant.path: robot:ur6: no such robot in ")
            && message.ends_with("(line 4)"),
        "{message}"
    );
}

/// `mf_controller_update` of the measurements `x`, its torque's bits.
fn c_update(c: *mut motionforce::capi::mf_controller, x: &sim::Observation, m: usize) -> Vec<u64> {
    let mut tau = vec![0.0; m];
    let code = unsafe {
        motionforce::capi::mf_controller_update(
            c,
            x.t,
            1e-3,
            x.q.as_ptr(),
            x.q.len(),
            x.qdot.as_ptr(),
            x.qdot.len(),
            x.lam.as_ptr(),
            x.lam.len(),
            tau.as_mut_ptr(),
            m,
        )
    };
    assert!(code >= 0, "{code}: {}", last_error(c));
    tau.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn after_reset_a_c_controller_gives_a_fresh_ones_torques_bit_for_bit() {
    if common::rerun_with_robots(
        "after_reset_a_c_controller_gives_a_fresh_ones_torques_bit_for_bit",
    ) {
        return;
    }
    let dir = root().join("python/motionforce/scenarios");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    names.sort();
    assert!(
        names.iter().any(|p| p.ends_with("ur5-table.toml")),
        "{names:?}"
    );
    for path in names {
        let mut cfg = Config::from_toml(&std::fs::read_to_string(&path).unwrap()).unwrap();
        cfg.mode = ModeKind::Sampled;
        cfg.duration = 0.005;
        cfg.control_period = 1e-3;
        let text = toml::to_string(&cfg).unwrap();
        let mut run = sim::build(&cfg).unwrap();
        let mut inputs = Vec::new();
        for _ in 0..5 {
            inputs.push(run.observe().unwrap());
            run.step(1).unwrap();
        }
        let (fresh, used) = (c_controller(&text).unwrap(), c_controller(&text).unwrap());
        let mut sizes = motionforce::capi::mf_sizes::default();
        assert_eq!(
            unsafe { motionforce::capi::mf_controller_sizes(fresh, &mut sizes) },
            0
        );
        let want: Vec<_> = inputs.iter().map(|x| c_update(fresh, x, sizes.m)).collect();
        // Far states (on the UR5 the second takes the completion to the
        // elbow's other solution); one the plant cannot read just fails.
        let shifts = [0.0, 1.9, 1.1, -0.8, -0.9, 1.5, 0.0, 0.0];
        for k in 0..3 {
            let mut far = inputs[2].clone();
            for (i, (q, v)) in far.q.iter_mut().zip(far.qdot.iter_mut()).enumerate() {
                let s = [0.4, shifts[i % shifts.len()], -0.9][k];
                *q += s;
                *v += s;
            }
            let mut tau = vec![0.0; sizes.m];
            unsafe {
                motionforce::capi::mf_controller_update(
                    used,
                    far.t,
                    1e-3,
                    far.q.as_ptr(),
                    far.q.len(),
                    far.qdot.as_ptr(),
                    far.qdot.len(),
                    far.lam.as_ptr(),
                    far.lam.len(),
                    tau.as_mut_ptr(),
                    sizes.m,
                )
            };
        }
        assert_eq!(unsafe { motionforce::capi::mf_controller_reset(used) }, 0);
        let got: Vec<_> = inputs.iter().map(|x| c_update(used, x, sizes.m)).collect();
        assert_eq!(got, want, "{}", path.display());
        unsafe {
            motionforce::capi::mf_controller_free(fresh);
            motionforce::capi::mf_controller_free(used);
        }
    }
}

#[test]
fn a_number_out_of_scale_names_its_key_and_line_when_the_controller_is_built() {
    // the trolley's H^T B at a wheel radius of 1e300 cannot be told from
    // singular; the key is named, with its line, not the derived matrix
    let text = std::fs::read_to_string(
        root().join("python/motionforce/scenarios/paper-nonholonomic.toml"),
    )
    .unwrap()
    .replace("wheel_radius = 1.0", "wheel_radius = 1e300");
    let line = 1 + text
        .lines()
        .position(|l| l == "wheel_radius = 1e300")
        .unwrap();
    let message = c_controller(&text).map(|_| ()).unwrap_err();
    assert!(
        message.starts_with("plant.wheel_radius: 1e300: out of scale: with it the controller's torque at the configured initial state fails (H^T B is singular"),
        "{message}"
    );
    assert!(message.ends_with(&format!("(line {line})")), "{message}");
}
