//! A URDF robot with its tip held on a surface, as a plant: the completion
//! puts the tip on the surface, `J L = 0`, `L'` is the time derivative of `L`
//! along the motion, and the reduced solve agrees with the full constrained
//! equations built from the rigid-body model alone.

use motionforce::plant::{constrained_motion, Plant, Surface, UrdfPlant};
use motionforce::rigid_body::{Model, Options};
use nalgebra::{DMatrix, DVector, Vector3};

fn model() -> Model {
    let file = format!("{}/tests/data/seven_joint.urdf", env!("CARGO_MANIFEST_DIR"));
    Model::from_urdf_file(file, &Options::new("tool_tip")).unwrap()
}

/// A state with the tip at height `z0`, and the plane z = z0 through it.
fn on_a_plane(q: &[f64]) -> (Surface, f64) {
    let m = model();
    let mut ws = m.data();
    m.evaluate(q, &vec![0.0; q.len()], &mut ws).unwrap();
    let z0 = ws.tip_position()[2];
    (
        Surface::Plane {
            normal: Vector3::new(0.0, 0.0, 1.0),
            offset: z0,
        },
        z0,
    )
}

#[test]
fn the_tip_stays_on_its_plane_and_the_reduced_solve_is_the_full_one() {
    let m = model();
    let n = m.nq();
    let q0: Vec<f64> = (0..n).map(|k| 0.3 + 0.17 * k as f64).collect();
    let (plane, z0) = on_a_plane(&q0);
    let plant = UrdfPlant::new(model(), plane, &[], &q0).unwrap();
    let r = n - 1;
    let pos0 = plant
        .measure(&DVector::from_column_slice(&q0), &DVector::zeros(n))
        .unwrap()
        .0;
    let mut checked = 0;
    for k in 0..20 {
        let pos = DVector::from_fn(r, |i, _| pos0[i] + 0.02 * ((k * r + i) as f64).sin());
        let nu = DVector::from_fn(r, |i, _| 0.7 * ((k + 3 * i) as f64).cos());
        let Ok(t) = plant.evaluate(&pos, &nu) else {
            continue;
        };
        // on the plane, moving along it
        let mut ws = m.data();
        m.evaluate(t.q.as_slice(), t.qdot.as_slice(), &mut ws)
            .unwrap();
        assert!(
            (ws.tip_position()[2] - z0).abs() < 1e-12,
            "h = {}",
            ws.tip_position()[2] - z0
        );
        assert!((&t.j * &t.w).amax() < 1e-12 * (1.0 + t.j.amax() * t.w.amax()));
        assert!(plant.residual(&t, &mut plant.data()).unwrap() < 1e-11);
        // L' against central differences of L along the motion
        let eps = 1e-6;
        let wp = plant.evaluate(&(&pos + &nu * eps), &nu).unwrap().w;
        let wm = plant.evaluate(&(&pos - &nu * eps), &nu).unwrap().w;
        let fd = (wp - wm) / (2.0 * eps);
        assert!(
            (&fd - &t.w_dot).amax() < 1e-6 * (1.0 + t.w_dot.amax()),
            "fd {fd} vs {}",
            t.w_dot
        );
        // the full equations [D, -J^T; J, 0] [q''; lambda] = [tau - C q' - G; -J' q']
        let tau = DVector::from_fn(n, |i, _| 3.0 * ((k + i) as f64).sin());
        let jdot_qdot = ws.tip_jdot_qdot()[2];
        let (nu_dot, lam) = constrained_motion(&t, &tau, &DVector::from_element(1, 1.0)).unwrap();
        let qdd = &t.w * nu_dot + &t.w_dot * &t.nu;
        let mut a = DMatrix::<f64>::zeros(n + 1, n + 1);
        a.view_mut((0, 0), (n, n)).copy_from(&t.d);
        for i in 0..n {
            a[(i, n)] = -t.j[(0, i)];
            a[(n, i)] = t.j[(0, i)];
        }
        let mut rhs = DVector::<f64>::zeros(n + 1);
        rhs.rows_mut(0, n)
            .copy_from(&(&tau - &t.c * &t.qdot - &t.g));
        rhs[n] = -jdot_qdot;
        let x = a.lu().solve(&rhs).unwrap();
        let scale = 1.0 + qdd.amax() + lam.amax();
        assert!(
            (&qdd - x.rows(0, n)).amax() < 1e-10 * scale,
            "{qdd} vs {}",
            x.rows(0, n)
        );
        assert!((lam[0] - x[n]).abs() < 1e-10 * scale);
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} of 20 states evaluated");
}

#[test]
fn named_dependent_joints_are_checked() {
    let m = model();
    let q0: Vec<f64> = (0..m.nq()).map(|k| 0.3 + 0.17 * k as f64).collect();
    let (plane, _) = on_a_plane(&q0);
    for (names, field) in [
        (vec!["nope".to_string()], "plant.dependent[0]"),
        (
            vec!["elbow".to_string(), "wrist".to_string()],
            "plant.dependent",
        ),
    ] {
        match UrdfPlant::new(model(), plane, &names, &q0) {
            Err(motionforce::Error::Config { field: f, .. }) => assert_eq!(f, field),
            Err(e) => panic!("{e}"),
            Ok(_) => panic!("{names:?} accepted"),
        }
    }
    // the base yaw cannot move the tip along z: J2 = 0, refused at the start
    let yaw = UrdfPlant::new(model(), plane, &["shoulder_yaw".to_string()], &q0).unwrap();
    let pos = yaw
        .measure(&DVector::from_column_slice(&q0), &DVector::zeros(q0.len()))
        .unwrap()
        .0;
    assert!(matches!(
        yaw.evaluate(&pos, &DVector::zeros(pos.len())),
        Err(motionforce::Error::Singular { .. })
    ));
}

#[test]
fn place_moves_the_dependent_joints_onto_the_surface_or_says_how_far_it_is() {
    let m = model();
    let n = m.nq();
    let q_guess: Vec<f64> = (0..n).map(|k| 0.3 + 0.17 * k as f64).collect();
    let (_, z0) = on_a_plane(&q_guess);
    let lower = Surface::Plane {
        normal: Vector3::new(0.0, 0.0, 2.0).normalize(),
        offset: z0 - 0.05,
    };
    let plant = UrdfPlant::new(model(), lower, &[], &q_guess).unwrap();
    let q0 = plant.place(&q_guess).unwrap();
    let (_, z) = on_a_plane(&q0);
    assert!((z - (z0 - 0.05)).abs() < 1e-12, "{z} vs {}", z0 - 0.05);
    for k in 0..n {
        if !plant.dependent().contains(&k) {
            assert_eq!(q0[k], q_guess[k], "tracked joint {k} moved");
        }
    }
    // the plant starts there
    plant.check_on_surface(&q0).unwrap();
    // a plane 100 m up is out of reach, with how far it is
    let far = Surface::Plane {
        normal: Vector3::new(0.0, 0.0, 1.0),
        offset: z0 + 100.0,
    };
    let plant = UrdfPlant::new(model(), far, &[], &q_guess).unwrap();
    match plant.place(&q_guess) {
        Err(motionforce::Error::Config { field, message }) => {
            assert_eq!(field, "plant.surface");
            assert!(
                message.contains("the tip is 100 m off the surface"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(plant.place(&q_guess[1..]).is_err());
}

/// The seven-joint tree's configuration text, its `q0` written as `q0` (a
/// list, or a `[plant.q0]` table added at the end), the tip on the plane
/// through it.
fn seven_joint_toml(q0: &[f64], q0_line: &str, table: &str) -> String {
    let (_, z0) = on_a_plane(q0);
    let file = format!("{}/tests/data/seven_joint.urdf", env!("CARGO_MANIFEST_DIR"));
    let eye: Vec<String> = (0..7)
        .map(|i| {
            let row: Vec<&str> = (0..7).map(|j| if i == j { "1.0" } else { "0.0" }).collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    format!(
        "duration = 0.01\ndt = 1e-4\n\
         [controller]\nlaw = \"computed-torque\"\nK = [{}]\nrho = [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]\n\
         [reference]\namplitude = [0.05, 0.05, 0.05, 0.05, 0.05, 0.05]\nomega = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n\
         phase = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\noffset = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nlambda_d = [1.0]\n\
         [plant]\nkind = \"urdf\"\npath = {file:?}\ntip = \"tool_tip\"\n\
         surface = {{ kind = \"plane\", offset = {z0:?} }}\nqdot0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n{q0_line}\n{table}",
        eye.join(", ")
    )
}

#[test]
fn a_q0_table_by_joint_name_is_the_list_in_the_order_of_q_in_the_configuration_text() {
    use motionforce::config::Config;
    let m = model();
    let q0 = [0.1, -0.6, 0.3, -1.2, 0.2, 0.9, 0.4];
    // the tree's order: the branch off the shoulder comes after the chain
    // (z_ sorts after the others), not where the file writes it
    assert_eq!(
        m.joint_names(),
        [
            "shoulder_yaw",
            "shoulder_pitch",
            "elbow",
            "forearm_slide",
            "wrist",
            "z_branch_slide",
            "z_branch_twist"
        ]
    );
    let list = format!("q0 = {q0:?}");
    // the table in another order than q's
    let mut table = String::from("[plant.q0]\n");
    for (name, x) in m.joint_names().iter().zip(q0).rev() {
        table += &format!("{name} = {x:?}\n");
    }
    let run = |text: &str| {
        let cfg = Config::from_toml(text).unwrap();
        let (rec, err) = motionforce::sim::build(&cfg).unwrap().run_to_end();
        assert!(err.is_none(), "{err:?}");
        rec
    };
    let by_list = run(&seven_joint_toml(&q0, &list, ""));
    let by_name = run(&seven_joint_toml(&q0, "", &table));
    // bit for bit (delta_bar is NaN for computed torque, which == would not match)
    let bits = |rec: &motionforce::recorder::Record| -> Vec<(String, Vec<u64>)> {
        let mut out = vec![(
            "t".to_string(),
            rec.t().iter().map(|x| x.to_bits()).collect(),
        )];
        for (name, data, _) in rec.columns() {
            out.push((name.to_string(), data.iter().map(|x| x.to_bits()).collect()));
        }
        out
    };
    assert_eq!(bits(&by_list), bits(&by_name));
    assert_eq!(by_list.len(), 11);
    // the C interface reads the same text
    for text in [
        seven_joint_toml(&q0, &list, ""),
        seven_joint_toml(&q0, "", &table),
    ] {
        let text = std::ffi::CString::new(text).unwrap();
        let mut err = [0 as std::ffi::c_char; 512];
        // SAFETY: a NUL-terminated text and a buffer of its stated length.
        let c = unsafe {
            motionforce::capi::mf_controller_new(text.as_ptr(), err.as_mut_ptr(), err.len())
        };
        // SAFETY: err is NUL-terminated by mf_controller_new.
        let message = unsafe { std::ffi::CStr::from_ptr(err.as_ptr()) };
        assert!(!c.is_null(), "{message:?}");
        // SAFETY: made by mf_controller_new above.
        unsafe { motionforce::capi::mf_controller_free(c) };
    }
    // a joint left out names the key and the joint
    let short: String = table
        .lines()
        .filter(|l| !l.starts_with("wrist"))
        .map(|l| format!("{l}\n"))
        .collect();
    let cfg = Config::from_toml(&seven_joint_toml(&q0, "", &short)).unwrap();
    let e = motionforce::sim::build(&cfg).err().unwrap().to_string();
    assert!(e.contains("plant.q0") && e.contains("\"wrist\""), "{e}");
}

#[test]
fn the_plants_coriolis_product_is_the_fresh_matrix_times_the_vector_and_the_loop_reads_no_matrix() {
    use motionforce::plant::Base;
    let m = model();
    let n = m.nq();
    let q0: Vec<f64> = (0..n).map(|k| 0.3 + 0.17 * k as f64).collect();
    let (plane, _) = on_a_plane(&q0);
    let plant = UrdfPlant::new(model(), plane, &[], &q0).unwrap();
    let r = n - 1;
    let pos0 = plant
        .measure(&DVector::from_column_slice(&q0), &DVector::zeros(n))
        .unwrap()
        .0;
    let mut data = plant.data();
    let mut looped = motionforce::plant::Terms::zeros(&plant.dims());
    let mut checked = 0;
    for k in 0..10 {
        let pos = DVector::from_fn(r, |i, _| pos0[i] + 0.02 * ((k * r + i) as f64).sin());
        let nu = DVector::from_fn(r, |i, _| 0.7 * ((k + 3 * i) as f64).cos());
        let Ok(fresh) = plant.evaluate(&pos, &nu) else {
            continue;
        };
        let x = DVector::from_fn(n, |i, _| ((k + 5 * i) as f64).sin());
        let mut product = DVector::zeros(n);
        plant
            .coriolis_product_into(&fresh, &x, &mut data, &mut product)
            .unwrap();
        let expected = &fresh.c * &x;
        let scale = fresh.c.amax() * x.amax();
        assert!(
            (&product - &expected).amax() <= 1e-13 * scale,
            "{product} {expected}"
        );
        // The loop's evaluations give C q' + G in G and no matrix, and the
        // product does not read it.
        plant
            .evaluate_into(Base::At(&()), &pos, &nu, &mut data, &mut looped)
            .unwrap();
        assert!(looped.c.iter().all(|c| *c == 0.0));
        let bias = &fresh.c * &fresh.qdot + &fresh.g;
        assert!((&looped.g - &bias).amax() <= 1e-13 * (1.0 + bias.amax()));
        let mut again = DVector::zeros(n);
        plant
            .coriolis_product_into(&looped, &x, &mut data, &mut again)
            .unwrap();
        // (the completion of q from another warm start moves it by rounding)
        assert!(
            (&again - &product).amax() <= 1e-13 * scale,
            "{again} {product}"
        );
        checked += 1;
    }
    assert!(checked > 5);
}
