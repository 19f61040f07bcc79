//! The rigid-body model against closed forms (a two-link planar arm) and
//! against the properties every model has (a 7-joint tree): `D` symmetric
//! positive definite, `D' - 2C` skew-symmetric, `C q' + G` the Newton-Euler
//! bias, the Jacobian and `J' q'` the derivatives of the tip's position and
//! velocity, locking a joint the same as holding it.

use motionforce::rigid_body::{Model, Options};
use motionforce::Error;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3xX, Vector2, Vector3};

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A small deterministic generator: uniform numbers in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn vector(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.amax()
}

// ---- two-link planar arm --------------------------------------------------

/// The arm of tests/data/two_link.urdf in closed form (Spong, Hutchinson
/// and Vidyasagar, *Robot Modeling and Control*, 7.4.2), with gravity `g`
/// along -y: link 2 carries the tool, so its mass, centre and inertia are
/// those of rod and tool together.
struct TwoLink {
    m1: f64,
    l1: f64,
    lc1: f64,
    i1: f64,
    m2: f64,
    lc2: f64,
    i2: f64,
    g: f64,
}

impl TwoLink {
    fn of_the_file() -> Self {
        let (rod, rod_c, rod_i): (f64, f64, f64) = (2.0, 0.4, 0.1);
        let (tool, tool_c, tool_i): (f64, f64, f64) = (0.5, 0.8, 0.001);
        let m2 = rod + tool;
        let lc2 = (rod * rod_c + tool * tool_c) / m2;
        let i2 = rod_i + rod * (rod_c - lc2).powi(2) + tool_i + tool * (tool_c - lc2).powi(2);
        TwoLink {
            m1: 1.0,
            l1: 1.0,
            lc1: 0.5,
            i1: 0.0833,
            m2,
            lc2,
            i2,
            g: 9.81,
        }
    }

    fn d(&self, q: Vector2<f64>) -> Matrix2<f64> {
        let c2 = q[1].cos();
        let d22 = self.m2 * self.lc2 * self.lc2 + self.i2;
        let d12 = d22 + self.m2 * self.l1 * self.lc2 * c2;
        let d11 = self.m1 * self.lc1 * self.lc1
            + self.i1
            + self.m2 * (self.l1 * self.l1 + 2.0 * self.l1 * self.lc2 * c2)
            + d22;
        Matrix2::new(d11, d12, d12, d22)
    }

    fn c(&self, q: Vector2<f64>, qd: Vector2<f64>) -> Matrix2<f64> {
        let h = -self.m2 * self.l1 * self.lc2 * q[1].sin();
        Matrix2::new(h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0)
    }

    fn gravity(&self, q: Vector2<f64>) -> Vector2<f64> {
        let (c1, c12) = (q[0].cos(), (q[0] + q[1]).cos());
        let g2 = self.m2 * self.lc2 * self.g * c12;
        Vector2::new(
            (self.m1 * self.lc1 + self.m2 * self.l1) * self.g * c1 + g2,
            g2,
        )
    }
}

fn two_link(tip: &str, point: [f64; 3]) -> Model {
    let mut options = Options::new(tip);
    options.point = point;
    options.gravity = [0.0, -9.81, 0.0];
    Model::from_urdf_file(data("two_link.urdf"), &options).unwrap()
}

#[test]
fn the_two_link_arm_has_its_closed_form_terms() {
    let arm = TwoLink::of_the_file();
    // The tool's origin, by its frame and as a point of link 2.
    for model in [
        two_link("tool", [0.0; 3]),
        two_link("link2", [0.8, 0.0, 0.0]),
    ] {
        assert_eq!(model.joint_names(), ["shoulder", "elbow"]);
        let mut ws = model.data();
        let mut rng = Rng(7);
        for _ in 0..100 {
            let q = Vector2::from_vec(rng.vector(2, 3.0));
            let qd = Vector2::from_vec(rng.vector(2, 2.0));
            model
                .evaluate(q.as_slice(), qd.as_slice(), &mut ws)
                .unwrap();
            let d = arm.d(q);
            let c = arm.c(q, qd);
            let g = arm.gravity(q);
            let tol = 1e-13;
            assert!((ws.inertia() - DMatrix::from_column_slice(2, 2, d.as_slice())).amax() < tol);
            assert!(
                (ws.coriolis() - DMatrix::from_column_slice(2, 2, c.as_slice())).amax() < tol,
                "C = {} but the closed form is {c}",
                ws.coriolis()
            );
            assert!((ws.gravity_torque() - DVector::from_column_slice(g.as_slice())).amax() < tol);
            let bias = c * qd + g;
            assert!((ws.bias() - DVector::from_column_slice(bias.as_slice())).amax() < tol);

            let (l1, l2) = (1.0, 0.8);
            let (s1, c1) = q[0].sin_cos();
            let (s12, c12) = (q[0] + q[1]).sin_cos();
            let x = Vector3::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0.0);
            assert!((ws.tip_position() - x).amax() < tol);
            let j = Matrix3xX::from_column_slice(&[
                -l1 * s1 - l2 * s12,
                l1 * c1 + l2 * c12,
                0.0,
                -l2 * s12,
                l2 * c12,
                0.0,
            ]);
            assert!((ws.tip_jacobian() - j).amax() < tol);
            let (w1, w12) = (qd[0], qd[0] + qd[1]);
            let a = Vector3::new(
                -l1 * c1 * w1 * w1 - l2 * c12 * w12 * w12,
                -l1 * s1 * w1 * w1 - l2 * s12 * w12 * w12,
                0.0,
            );
            assert!((ws.tip_jdot_qdot() - a).amax() < tol);
        }
    }
}

#[test]
fn each_term_alone_is_the_term_of_the_whole_pass() {
    let model = seven_joint();
    let mut ws = model.data();
    let mut one = model.data();
    let mut rng = Rng(11);
    let q = rng.vector(7, 2.0);
    let qd = rng.vector(7, 2.0);
    model.evaluate(&q, &qd, &mut ws).unwrap();
    assert_eq!(model.inertia(&q, &mut one).unwrap(), ws.inertia());
    assert_eq!(model.coriolis(&q, &qd, &mut one).unwrap(), ws.coriolis());
    assert_eq!(model.bias(&q, &qd, &mut one).unwrap(), ws.bias());
    assert_eq!(
        model.gravity_torque(&q, &mut one).unwrap(),
        ws.gravity_torque()
    );
    assert_eq!(model.tip_position(&q, &mut one).unwrap(), ws.tip_position());
    assert_eq!(model.tip_jacobian(&q, &mut one).unwrap(), ws.tip_jacobian());
    assert_eq!(
        model.tip_jdot_qdot(&q, &qd, &mut one).unwrap(),
        ws.tip_jdot_qdot()
    );
}

// ---- the 7-joint tree -----------------------------------------------------

fn seven_joint_with(locked: Vec<(String, f64)>) -> Model {
    let mut options = Options::new("tool_tip");
    options.point = [0.01, -0.02, 0.03];
    options.locked = locked;
    Model::from_urdf_file(data("seven_joint.urdf"), &options).unwrap()
}

fn seven_joint() -> Model {
    seven_joint_with(Vec::new())
}

#[test]
fn joints_come_depth_first_with_children_by_name() {
    assert_eq!(
        seven_joint().joint_names(),
        [
            "shoulder_yaw",
            "shoulder_pitch",
            "elbow",
            "forearm_slide",
            "wrist",
            "z_branch_slide",
            "z_branch_twist",
        ]
    );
}

/// `q + h dir`.
fn step(q: &[f64], dir: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(dir).map(|(a, b)| a + h * b).collect()
}

#[test]
fn d_is_symmetric_positive_definite_and_d_dot_minus_2c_is_skew() {
    let model = seven_joint();
    let mut ws = model.data();
    let mut rng = Rng(3);
    let h = 1e-6;
    for _ in 0..50 {
        let q = rng.vector(7, 3.0);
        let qd = rng.vector(7, 2.0);
        let d = model.inertia(&q, &mut ws).unwrap().clone();
        assert!((&d - d.transpose()).amax() < 1e-16);
        assert!(d.clone().cholesky().is_some());
        // D' along the motion, by central differences (error ~ h²).
        let plus = model.inertia(&step(&q, &qd, h), &mut ws).unwrap().clone();
        let minus = model.inertia(&step(&q, &qd, -h), &mut ws).unwrap().clone();
        let d_dot = (plus - minus) / (2.0 * h);
        let c = model.coriolis(&q, &qd, &mut ws).unwrap().clone();
        let n = &d_dot - &c * 2.0;
        let skew_error = max_abs(&(&n + n.transpose()));
        assert!(
            skew_error < 1e-8 * (1.0 + max_abs(&d_dot)),
            "D' - 2C is off skew by {skew_error}"
        );
        // C q' + G is the Newton-Euler bias, and G the bias at rest.
        let g = model.gravity_torque(&q, &mut ws).unwrap().clone();
        let bias = model.bias(&q, &qd, &mut ws).unwrap().clone();
        let qd_v = DVector::from_column_slice(&qd);
        assert!((&c * &qd_v + &g - &bias).amax() < 1e-12 * (1.0 + bias.amax()));
        let at_rest = model.bias(&q, &[0.0; 7], &mut ws).unwrap();
        assert!((at_rest - &g).amax() < 1e-13 * (1.0 + g.amax()));
    }
}

#[test]
fn c_depends_on_the_velocity_linearly_and_d_gives_the_kinetic_energy_rate() {
    // d/dt (q'ᵀ D q' / 2) = q'ᵀ (tau - G) with tau = D q'' + C q' + G, at
    // q'' = 0: q'ᵀ D' q' / 2 = q'ᵀ C q' (the skew part drops out).
    let model = seven_joint();
    let mut ws = model.data();
    let mut rng = Rng(5);
    let h = 1e-6;
    for _ in 0..20 {
        let q = rng.vector(7, 3.0);
        let qd = rng.vector(7, 2.0);
        let v = DVector::from_column_slice(&qd);
        let energy = |ws: &mut motionforce::rigid_body::RigidBodyData, q: &[f64]| {
            let d = model.inertia(q, ws).unwrap();
            0.5 * v.dot(&(d * &v))
        };
        let rate =
            (energy(&mut ws, &step(&q, &qd, h)) - energy(&mut ws, &step(&q, &qd, -h))) / (2.0 * h);
        let c = model.coriolis(&q, &qd, &mut ws).unwrap().clone();
        assert!((rate - v.dot(&(&c * &v))).abs() < 1e-8 * (1.0 + rate.abs()));
        let twice = model.coriolis(&q, &step(&qd, &qd, 1.0), &mut ws).unwrap();
        assert!((twice - &c * 2.0).amax() < 1e-13 * (1.0 + c.amax()));
    }
}

#[test]
fn the_jacobian_and_j_dot_q_dot_are_the_derivatives_of_the_tip_motion() {
    let model = seven_joint();
    let mut ws = model.data();
    let mut rng = Rng(9);
    let h = 1e-6;
    for _ in 0..50 {
        let q = rng.vector(7, 3.0);
        let qd = rng.vector(7, 2.0);
        let j = model.tip_jacobian(&q, &mut ws).unwrap().clone();
        for k in 0..7 {
            let mut e = [0.0; 7];
            e[k] = 1.0;
            let plus = *model.tip_position(&step(&q, &e, h), &mut ws).unwrap();
            let minus = *model.tip_position(&step(&q, &e, -h), &mut ws).unwrap();
            let column = (plus - minus) / (2.0 * h);
            assert!((column - j.column(k)).amax() < 1e-8, "column {k}");
        }
        // J' q' = d/dt (J q') with q' held, along the motion.
        let v = DVector::from_column_slice(&qd);
        let plus = model.tip_jacobian(&step(&q, &qd, h), &mut ws).unwrap() * &v;
        let minus = model.tip_jacobian(&step(&q, &qd, -h), &mut ws).unwrap() * &v;
        let fd = (plus - minus) / (2.0 * h);
        let a = *model.tip_jdot_qdot(&q, &qd, &mut ws).unwrap();
        assert!((fd - a).amax() < 1e-7 * (1.0 + a.amax()), "{fd} vs {a}");
    }
}

#[test]
fn a_locked_joint_is_a_joint_held_at_its_value() {
    let full = seven_joint();
    let (elbow, slide) = (0.7, 0.05);
    let locked = seven_joint_with(vec![
        ("elbow".into(), elbow),
        ("z_branch_slide".into(), slide),
    ]);
    assert_eq!(
        locked.joint_names(),
        [
            "shoulder_yaw",
            "shoulder_pitch",
            "forearm_slide",
            "wrist",
            "z_branch_twist"
        ]
    );
    let keep = [0, 1, 3, 4, 6];
    let mut rng = Rng(13);
    let (mut ws_full, mut ws) = (full.data(), locked.data());
    for _ in 0..20 {
        let q = rng.vector(5, 3.0);
        let qd = rng.vector(5, 2.0);
        let mut q_full = vec![0.0; 7];
        let mut qd_full = vec![0.0; 7];
        for (i, &k) in keep.iter().enumerate() {
            q_full[k] = q[i];
            qd_full[k] = qd[i];
        }
        q_full[2] = elbow;
        q_full[5] = slide;
        full.evaluate(&q_full, &qd_full, &mut ws_full).unwrap();
        locked.evaluate(&q, &qd, &mut ws).unwrap();
        let d = ws_full.inertia().select_rows(&keep).select_columns(&keep);
        let c = ws_full.coriolis().select_rows(&keep).select_columns(&keep);
        assert!((ws.inertia() - d).amax() < 1e-13);
        assert!((ws.coriolis() - c).amax() < 1e-13);
        assert!((ws.bias() - ws_full.bias().select_rows(&keep)).amax() < 1e-12);
        assert!((ws.tip_position() - ws_full.tip_position()).amax() < 1e-14);
        assert!((ws.tip_jacobian() - ws_full.tip_jacobian().select_columns(&keep)).amax() < 1e-14);
        assert!((ws.tip_jdot_qdot() - ws_full.tip_jdot_qdot()).amax() < 1e-13);
    }
}

// ---- bad input ------------------------------------------------------------

fn config_error<T: std::fmt::Debug>(r: motionforce::Result<T>) -> (String, String) {
    match r {
        Err(Error::Config { field, message }) => (field, message),
        other => panic!("expected a configuration error, got {other:?}"),
    }
}

#[test]
fn bad_construction_is_an_error_naming_what_is_wrong() {
    let file = data("seven_joint.urdf");
    let (field, message) = config_error(Model::from_urdf_file(&file, &Options::new("nowhere")));
    assert_eq!(field, "tip");
    assert!(
        message.contains("'nowhere'") && message.contains("link3"),
        "{message}"
    );

    let mut o = Options::new("tool");
    o.locked = vec![("no_such_joint".into(), 0.0)];
    assert_eq!(
        config_error(Model::from_urdf_file(&file, &o)).0,
        "locked.no_such_joint"
    );
    o.locked = vec![("tool_mount".into(), 0.0)];
    assert!(config_error(Model::from_urdf_file(&file, &o))
        .1
        .contains("fixed already"));
    o.locked = vec![("elbow".into(), f64::NAN)];
    assert!(config_error(Model::from_urdf_file(&file, &o))
        .1
        .contains("not finite"));
    o.locked = vec![("elbow".into(), 0.0), ("elbow".into(), 1.0)];
    assert!(config_error(Model::from_urdf_file(&file, &o))
        .1
        .contains("twice"));

    let mut o = Options::new("tool");
    o.gravity = [0.0, f64::INFINITY, 0.0];
    assert_eq!(
        config_error(Model::from_urdf_file(&file, &o)).0,
        "gravity[1]"
    );
    let mut o = Options::new("tool");
    o.point = [f64::NAN, 0.0, 0.0];
    assert_eq!(config_error(Model::from_urdf_file(&file, &o)).0, "point[0]");

    let (field, message) = config_error(Model::from_urdf_file(
        data("missing.urdf"),
        &Options::new("tool"),
    ));
    assert_eq!(field, "path");
    assert!(message.contains("missing.urdf"), "{message}");
    let (field, message) = config_error(Model::from_urdf_file(
        data("../rigid_body.rs"),
        &Options::new("tool"),
    ));
    assert_eq!(field, "path");
    assert!(message.contains("not a URDF"), "{message}");

    let planar = r#"<robot name="p"><link name="a"/><link name="b"/>
        <joint name="slide" type="planar"><parent link="a"/><child link="b"/></joint></robot>"#;
    let (field, message) = config_error(Model::from_urdf_str(planar, &Options::new("b")));
    assert_eq!(field, "urdf");
    assert!(
        message.contains("'slide' is Planar") && message.contains("not"),
        "{message}"
    );
}

#[test]
fn bad_arguments_are_input_errors() {
    let model = seven_joint();
    let mut ws = model.data();
    let input = |r: motionforce::Result<()>| match r {
        Err(Error::Input { what, message }) => format!("{what}: {message}"),
        other => panic!("expected an input error, got {other:?}"),
    };
    let ok = [0.0; 7];
    assert_eq!(
        input(model.evaluate(&[0.0; 6], &ok, &mut ws)),
        "q: has 6 entries, the model has 7 joints"
    );
    assert!(input(model.evaluate(&ok, &[0.0; 8], &mut ws)).starts_with("qdot: has 8"));
    let mut nan = ok;
    nan[3] = f64::NAN;
    assert_eq!(
        input(model.evaluate(&ok, &nan, &mut ws)),
        "qdot[3]: NaN is not finite"
    );
    assert!(model.inertia(&nan, &mut ws).is_err());
    let other = two_link("tool", [0.0; 3]);
    let mut small = other.data();
    assert!(input(model.evaluate(&ok, &ok, &mut small)).starts_with("data: was made for"));
}

#[test]
fn the_jacobian_rate_is_the_jacobians_time_derivative() {
    let m = seven_joint();
    let n = m.nq();
    let q: Vec<f64> = (0..n).map(|k| 0.4 - 0.23 * k as f64).collect();
    let v: Vec<f64> = (0..n).map(|k| 0.7 + 0.31 * k as f64).collect();
    let mut ws = m.data();
    m.tip_jacobian_and_rate(&q, &v, &mut ws).unwrap();
    let rate = ws.tip_jacobian_rate().clone();
    let jdot_qdot = *ws.tip_jdot_qdot();
    let mut ws2 = m.data();
    assert_eq!(ws.tip_jacobian(), m.tip_jacobian(&q, &mut ws2).unwrap());
    // J' q' is the tip's acceleration at q'' = 0
    let vv = DVector::from_column_slice(&v);
    let by_rate = &rate * &vv;
    assert!((by_rate - DVector::from_column_slice(jdot_qdot.as_slice())).amax() < 1e-13);
    // central differences of J along q'
    let h = 1e-5;
    let plus = m.tip_jacobian(&step(&q, &v, h), &mut ws2).unwrap().clone();
    let minus = m.tip_jacobian(&step(&q, &v, -h), &mut ws2).unwrap().clone();
    let fd: Matrix3xX<f64> = (plus - minus) / (2.0 * h);
    let err = (&fd - &rate).amax();
    assert!(err < 1e-8 * (1.0 + rate.amax()), "{err}");
}

/// A file of example-robot-data's robots: under `MOTIONFORCE_ROBOTS`, or
/// under the folder of the distribution the Python of the tests has.
fn robot_file(file: &str) -> String {
    let distribution = std::process::Command::new("python3")
        .args([
            "-c",
            "import importlib.metadata as m; \
             print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data/robots'))",
        ])
        .output()
        .ok()
        .filter(|out| out.status.success())
        .map(|out| String::from_utf8_lossy(&out.stdout).trim().into());
    let extra: Vec<std::path::PathBuf> = distribution.into_iter().collect();
    let path = motionforce::robots::path(file, &extra).unwrap_or_else(|why| {
        panic!("{why}: set MOTIONFORCE_ROBOTS, or pip install example-robot-data")
    });
    path.to_string_lossy().into_owned()
}

/// UR5, the Panda with its fingers locked and Solo12 with its root fixed.
fn real_robots() -> Vec<(&'static str, Model)> {
    let panda = Options {
        locked: vec![
            ("panda_finger_joint1".into(), 0.02),
            ("panda_finger_joint2".into(), 0.02),
        ],
        ..Options::new("panda_hand_tcp")
    };
    [
        ("ur5", "ur5", Options::new("tool0")),
        ("panda", "panda", panda),
        (
            "solo12",
            "solo_description/robots/solo12.urdf",
            Options::new("FL_FOOT"),
        ),
    ]
    .into_iter()
    .map(|(name, file, options)| {
        let model = Model::from_urdf_file(robot_file(file), &options).unwrap();
        (name, model)
    })
    .collect()
}

#[test]
fn the_coriolis_product_by_newton_euler_is_the_matrix_times_the_vector() {
    for (name, model) in real_robots() {
        let n = model.nq();
        let mut ws = model.data();
        let mut rng = Rng(11);
        for trial in 0..100 {
            // Each scale apart once, then all together: the product is linear
            // in x, quadratic in no argument, and every term counts.
            let (sv, sx) = [(2.0, 2.0), (1e-3, 5.0), (10.0, 1e-2)][trial % 3];
            let q = rng.vector(n, 3.0);
            let qd = rng.vector(n, sv);
            let x = rng.vector(n, sx);
            let c = model.coriolis(&q, &qd, &mut ws).unwrap().clone();
            let expected = &c * DVector::from_column_slice(&x);
            let product = model.coriolis_product(&q, &qd, &x, &mut ws).unwrap();
            let scale = c.amax() * x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let error = (product - &expected).amax();
            assert!(
                error <= 1e-13 * scale,
                "{name}, trial {trial}: |C x - product| = {error:e} at scale {scale:e}"
            );
            // With x = q' it is the bias without gravity, from another pass.
            let at_qd = model
                .coriolis_product(&q, &qd, &qd, &mut ws)
                .unwrap()
                .clone();
            let g = model.gravity_torque(&q, &mut ws).unwrap().clone();
            let bias = model.bias(&q, &qd, &mut ws).unwrap();
            let error = (&at_qd + &g - bias).amax();
            assert!(
                error <= 1e-13 * (bias.amax() + g.amax()),
                "{name}, trial {trial}: |C q' + G - bias| = {error:e}"
            );
        }
    }
}

#[test]
fn the_coriolis_product_refuses_a_vector_of_another_size_or_not_finite() {
    let model = seven_joint();
    let mut ws = model.data();
    let (q, qd) = (vec![0.1; 7], vec![0.2; 7]);
    let err = model
        .coriolis_product(&q, &qd, &[1.0; 6], &mut ws)
        .unwrap_err();
    assert!(
        err.to_string().contains("has 6 entries, the model has 7"),
        "{err}"
    );
    let mut x = vec![1.0; 7];
    x[3] = f64::NAN;
    let err = model.coriolis_product(&q, &qd, &x, &mut ws).unwrap_err();
    assert!(err.to_string().contains("x[3]"), "{err}");
}
