//! Mixed constraints: a URDF robot on a differential-drive base whose tip is
//! held on a surface while the base rolls (the project's extension of the
//! paper; docs/guide/wheeled-base.md).
//!
//! `q` = `[x, y, theta]`, then the file's moving joints in the order of
//! `joint_names`, as for [`super::WheeledPlant`]. The constraints, `J = [J_h;
//! J_n]`:
//!
//! - rows `0..l_h`, the surface `h(q) = 0` on the tip ([`super::Surface`]),
//!   `J_h = dh/dq` over the whole `q` (the base's pose moves the tip too);
//!   `lambda_h` the surface's force on the tip in N, held by the PI law;
//! - rows `l_h..l_h + 3`, the base's rolling `J_n(q) q' = 0`
//!   ([`super::DifferentialDrive`]); `lambda_n` the ground's lateral force on
//!   the axle and its longitudinal forces on the left and the right wheel in
//!   N, recorded.
//!
//! The position state `pos` is `q` without the `dependent` joints `q2` that
//! the surface solves for (by Newton from the last solution, as for a fixed
//! base: [`super::UrdfPlant`], whose evaluation this plant calls with the
//! base's coordinates among the tracked ones). The velocity `nu` is the two
//! wheels' rates, then the other tracked joints' rates in the order of `q`:
//! `q1' = H1 nu` with `H1` the base's rows of the wheeled plant's `H` (the
//! base's `x', y', theta'` from the wheels) and an identity row per output,
//! and `q' = W nu`, `W = L H1`, `L = [I; -J2^{-1} J1]` the surface's
//! reduction: `J_h W = 0` since `J_h L = 0`, and `J_n W = 0` since `J_n`
//! reads only the base's coordinates and the wheels, which `H1` keeps
//! rolling. `W' = L' H1 + L H1'`.
//!
//! The inputs `tau` are the file's moving joints' torques, `B = [0; I]`.

use super::registry::Assembler;
use super::row_times;
use super::urdf::{Dynamics, UrdfData, UrdfTable};
use super::wheeled::base_takes_no_input;
use super::{
    Base, ConstraintKind, DifferentialDrive, JointLimit, Plant, ReducedState, StateLimits, Terms,
    UrdfPlant, INITIAL_STATE_TOL,
};
use crate::dims::{Dims, Dynamic};
use crate::error::{finite_or_diverged, Error, Num, Result};
use nalgebra::{DMatrix, DVector, Dyn};

/// The nonholonomic rows of a differential drive: the axle's lateral slip
/// and the two wheels' rolling.
pub const ROLLING: usize = 3;

/// A URDF robot on a differential-drive base with its tip on a surface (see
/// the module's doc).
#[derive(Clone)]
pub struct MixedPlant {
    arm: UrdfPlant,
    drive: DifferentialDrive,
    /// Per output `nu_j`, its coordinate in the position state `q1`: the
    /// wheels, then the other tracked joints but the base's three.
    outputs: Vec<usize>,
    dims: Dynamic,
}

/// What an evaluation of a [`MixedPlant`] writes besides its terms: the
/// surface's evaluation (its terms at `q1' = H1 nu`, the warm start of its
/// completion) and `H1`, `H1'`, `q1'`, `J_n`.
#[derive(Clone, Debug)]
pub struct MixedData {
    arm: UrdfData,
    terms: Terms<Dynamic>,
    h1: DMatrix<f64>,
    h1_dot: DMatrix<f64>,
    nu1: DVector<f64>,
    jn: DMatrix<f64>,
    /// `L H1'` (n x r), `W'`'s second term.
    l_h1_dot: DMatrix<f64>,
}

impl MixedPlant {
    /// The mixed plant of `arm` (a URDF plant whose model has the planar
    /// root, its surface solving for joints of the arm) on `drive`. Errors
    /// name `plant.dependent` where the surface would solve for a base
    /// coordinate or a wheel.
    pub fn new(arm: UrdfPlant, drive: DifferentialDrive) -> Result<Self> {
        let names = arm.model().joint_names();
        let base: Vec<usize> = [0, 1, 2].into_iter().chain(drive.wheels).collect();
        if let Some(&k) = arm.dependent().iter().find(|k| base.contains(k)) {
            return Err(Error::config(
                "plant.dependent",
                format!(
                    "{:?} is {}: the surface solves for joints of the arm, the base rolls (name \
                     plant.dependent among the arm's joints)",
                    names[k],
                    if k < 3 {
                        "a coordinate of the planar base"
                    } else {
                        "a wheel"
                    }
                ),
            ));
        }
        let independent = arm.independent();
        let at = |k: usize| independent.iter().position(|&i| i == k);
        let mut outputs: Vec<usize> = drive.wheels.iter().filter_map(|&k| at(k)).collect();
        outputs.extend((0..independent.len()).filter(|&i| !base.contains(&independent[i])));
        let (n, l_h) = (arm.model().nq(), arm.dependent().len());
        let dims = Dims {
            n: Dyn(n),
            m: Dyn(n - 3),
            r: Dyn(outputs.len()),
            c: Dyn(l_h + ROLLING),
            p: Dyn(n - l_h),
        };
        Ok(MixedPlant {
            arm,
            drive,
            outputs,
            dims,
        })
    }

    /// The surface's plant: the robot with its base's coordinates tracked.
    pub fn arm(&self) -> &UrdfPlant {
        &self.arm
    }

    /// The drive's geometry.
    pub fn drive(&self) -> &DifferentialDrive {
        &self.drive
    }

    /// Per output, its coordinate in `q`: the wheels, then the tracked
    /// joints of the arm in the order of `q`.
    pub fn outputs(&self) -> Vec<usize> {
        let independent = self.arm.independent();
        self.outputs.iter().map(|&i| independent[i]).collect()
    }

    /// `H1` and `H1'` at heading `theta` and wheel rates `nu` into `h1`,
    /// `h1_dot`.
    fn base_null_space_into(
        &self,
        theta: f64,
        nu: &DVector<f64>,
        h1: &mut DMatrix<f64>,
        h1_dot: &mut DMatrix<f64>,
    ) {
        let (s, c) = crate::sincos::sin_cos(theta);
        let (_, beta) = self.drive.rates();
        let omega = beta[0] * nu[0] + beta[1] * nu[1];
        h1.fill(0.0);
        h1_dot.fill(0.0);
        for (j, &i) in self.outputs.iter().enumerate() {
            h1[(i, j)] = 1.0;
        }
        // x, y, theta are q1's first three: never dependent
        self.drive.base_rows_into(s, c, omega, h1, h1_dot);
    }

    /// That the torque rule has a solution at `terms`: `[B, J_n^T]` (the
    /// inputs and the ground's reaction together) reaches every generalized
    /// force. Else an error of `plant.base` naming the coordinates of `q`
    /// along which neither pushes.
    pub fn check_actuation(&self, terms: &Terms<Dynamic>) -> Result<()> {
        let away = super::actuation::unreachable_directions(terms, ROLLING);
        if away.is_empty() {
            return Ok(());
        }
        let big = away.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let names = self.arm.model().joint_names();
        let along: Vec<&str> = away
            .iter()
            .enumerate()
            .filter(|(_, x)| x.abs() > 1e-6 * big)
            .map(|(k, _)| names[k].as_str())
            .collect();
        Err(Error::config(
            "plant.base",
            format!(
                "[B, J_n^T] is singular at q0: neither the joints' torques nor the wheels' \
                 ground forces push along {} (the torque rule has no solution)",
                along.join(", ")
            ),
        ))
    }

    fn check_len(&self, v: &DVector<f64>, field: &str) -> Result<()> {
        let n = self.dims.n.0;
        if v.len() != n {
            return Err(Error::config(
                field,
                format!(
                    "has {} entries; q has {n}: x, y, theta, then the robot's {} moving joints",
                    v.len(),
                    n - 3
                ),
            ));
        }
        Ok(())
    }
}

impl Plant<Dynamic> for MixedPlant {
    const KIND: ConstraintKind = ConstraintKind::Mixed { rolling: ROLLING };

    fn dims(&self) -> Dynamic {
        self.dims
    }

    fn joint_limits(&self) -> &[JointLimit] {
        self.arm.joint_limits()
    }

    type Precomputed = ();

    type Data = MixedData;

    fn data(&self) -> MixedData {
        let (n, p, r) = (self.dims.n.0, self.dims.p.0, self.dims.r.0);
        MixedData {
            arm: self.arm.data(),
            terms: Terms::zeros(&self.arm.dims()),
            h1: DMatrix::zeros(p, r),
            h1_dot: DMatrix::zeros(p, r),
            nu1: DVector::zeros(p),
            jn: DMatrix::zeros(ROLLING, n),
            l_h1_dot: DMatrix::zeros(n, r),
        }
    }

    /// The completion's warm start is what a fresh evaluation reads.
    fn carry(&self, from: &MixedData, to: &mut MixedData) {
        self.arm.carry(&from.arm, &mut to.arm);
    }

    /// The surface's evaluation at `q1' = H1 nu` (so that its `q'`, `L'`
    /// and dynamics are this plant's), then `W = L H1`, `W' = L' H1 + L
    /// H1'`, `J = [J_h; J_n]`.
    fn evaluate_into(
        &self,
        base: Base<'_, ()>,
        q1: &DVector<f64>,
        nu: &DVector<f64>,
        data: &mut MixedData,
        out: &mut Terms<Dynamic>,
    ) -> Result<()> {
        finite_or_diverged(f64::NAN, &[("velocity", nu.as_slice())])?;
        let dynamics = match base {
            Base::Fresh => Dynamics::Full,
            Base::At(_) | Base::Near(_) | Base::Motion(_) => Dynamics::Bias,
        };
        let (n, r, c) = (self.dims.n.0, self.dims.r.0, self.dims.c.0);
        if out.d.shape() != (n, n) || out.j.shape() != (c, n) || out.w.shape() != (n, r) {
            *out = Terms::zeros(&self.dims);
        }
        let MixedData {
            arm,
            terms,
            h1,
            h1_dot,
            nu1,
            jn,
            l_h1_dot,
        } = data;
        // a diverged position is the surface's evaluation's to report
        let theta = if q1[2].is_finite() { q1[2] } else { 0.0 };
        self.base_null_space_into(theta, nu, h1, h1_dot);
        h1.mul_to(nu, nu1);
        self.arm.fill_terms(q1, nu1, dynamics, arm, terms)?;
        crate::linalg::mul_to(&terms.w, h1, &mut out.w);
        // by `mul_to`: nalgebra's products of these sizes allocate a buffer
        crate::linalg::mul_to(&terms.w_dot, h1, &mut out.w_dot);
        crate::linalg::mul_to(&terms.w, h1_dot, l_h1_dot);
        out.w_dot += &*l_h1_dot;
        let (s, c) = crate::sincos::sin_cos(q1[2]);
        self.drive.constraint_into(s, c, jn);
        let l_h = terms.j.nrows();
        out.j.rows_mut(0, l_h).copy_from(&terms.j);
        out.j.rows_mut(l_h, ROLLING).copy_from(jn);
        out.q.copy_from(&terms.q);
        out.qdot.copy_from(&terms.qdot);
        out.d.copy_from(&terms.d);
        out.c.copy_from(&terms.c);
        out.g.copy_from(&terms.g);
        out.b.fill(0.0);
        for j in 0..n - 3 {
            out.b[(3 + j, j)] = 1.0;
        }
        for (j, &i) in self.outputs.iter().enumerate() {
            out.y[j] = q1[i];
        }
        out.nu.copy_from(nu);
        Ok(())
    }

    /// By Newton-Euler with two velocities, as for a fixed base.
    fn coriolis_product_into(
        &self,
        terms: &Terms<Dynamic>,
        x: &DVector<f64>,
        data: &mut MixedData,
        out: &mut DVector<f64>,
    ) -> Result<()> {
        self.arm.coriolis_product_into(terms, x, &mut data.arm, out)
    }

    /// `q1' = H1 nu`: the rows of `W nu` of the tracked coordinates, where
    /// `L` is the identity.
    fn position_rate_into(
        &self,
        terms: &Terms<Dynamic>,
        nu: &DVector<f64>,
        out: &mut DVector<f64>,
    ) {
        for (i, &k) in self.arm.independent().iter().enumerate() {
            out[i] = row_times(&terms.w, k, nu);
        }
    }

    /// `B = [0; I]`: the base's coordinates take no input.
    fn input_force_into(&self, _: &Terms<Dynamic>, tau: &DVector<f64>, out: &mut DVector<f64>) {
        base_takes_no_input(tau, out);
    }

    fn measure(&self, q: &DVector<f64>, qdot: &DVector<f64>) -> Result<ReducedState<Dynamic>> {
        let (q1, q1dot) = self.arm.measure(q, qdot)?;
        let nu = DVector::from_iterator(self.outputs.len(), self.outputs.iter().map(|&i| q1dot[i]));
        Ok((q1, nu))
    }

    fn reduce(&self, q: &DVector<f64>, qdot: &DVector<f64>) -> Result<ReducedState<Dynamic>> {
        self.check_len(q, "plant.q0")?;
        self.check_len(qdot, "plant.qdot0")?;
        self.arm.check_on_surface(q.as_slice())?;
        let (q1, nu) = self.measure(q, qdot)?;
        let terms = self
            .evaluate(&q1, &nu)
            .map_err(|e| Error::config("plant.q0", e.to_string()))?;
        let l_h = self.arm.dependent().len();
        let jq = &terms.j * qdot;
        let (off, slip) = (jq.rows(0, l_h).amax(), jq.rows(l_h, ROLLING).amax());
        let tol = INITIAL_STATE_TOL * (1.0 + qdot.amax());
        if !(slip <= tol) {
            return Err(Error::config(
                "plant.qdot0",
                format!(
                    "makes the wheels slip: J_n q0' = {} (the base's rates follow from the wheels')",
                    Num(slip)
                ),
            ));
        }
        if !(off <= tol) {
            return Err(Error::config(
                "plant.qdot0",
                format!("moves the tip off the surface: J_h q0' = {}", Num(off)),
            ));
        }
        Ok((q1, nu))
    }

    /// The file's limits: the position state is `q1` and the reduced
    /// velocity the outputs' rates.
    fn state_limits(&self) -> StateLimits {
        let limits = self.arm.model().joint_limits();
        let independent = self.arm.independent();
        StateLimits {
            position: independent.iter().map(|&k| limits[k].position).collect(),
            velocity: self
                .outputs
                .iter()
                .map(|&i| limits[independent[i]].velocity)
                .collect(),
        }
    }

    /// `|h(q)| + |J_h q'|` (the surface's), plus `|J_n q'|`.
    fn residual(&self, terms: &Terms<Dynamic>, data: &mut MixedData) -> Result<f64> {
        let l_h = self.arm.dependent().len();
        let holonomic = self.arm.residual(terms, &mut data.arm)?;
        let rolling = (terms.j.rows(l_h, ROLLING) * &terms.qdot).norm();
        Ok(holonomic + rolling)
    }
}

/// The mixed plant a URDF table describes (its base moves and its tip is
/// named) and its initial state `(q0, q0')` over `x, y, theta` and the
/// moving joints, not yet checked there.
pub(super) fn plant_and_start(table: &UrdfTable) -> Result<(MixedPlant, Vec<f64>, Vec<f64>)> {
    let (arm, q0, qdot0) = table.plant_and_start()?;
    let (model, description) = table.model_and_description()?;
    let locked: Vec<String> = table.locked.0.keys().cloned().collect();
    let drive = DifferentialDrive::new(&model, &description, &locked, &table.base)?;
    Ok((MixedPlant::new(arm, drive)?, q0, qdot0))
}

/// Checks the mixed plant at its initial state (the tip on the surface, and
/// the surface within the arm's reach from there: else an error of
/// `plant.surface`) and hands it to `assembler`.
pub(super) fn build<A: Assembler>(
    table: &UrdfTable,
    plant: MixedPlant,
    q0: &[f64],
    qdot0: &[f64],
    assembler: A,
) -> Result<A::Output> {
    match check_start(&plant, q0, qdot0) {
        // D, B and W come from the file and the payload, not a key of their own
        Err(Error::Config { field, message })
            if ["plant.D", "plant.B", "plant.W"].contains(&field.as_str()) =>
        {
            let light = UrdfTable {
                payload: 0.0,
                ..table.clone()
            };
            let passes = table.payload > 0.0
                && plant_and_start(&light).is_ok_and(|(p, q, qd)| check_start(&p, &q, &qd).is_ok());
            Err(if passes {
                Error::config(
                    "plant.payload",
                    format!(
                        "{} kg: with it, {field}: {message}; without it, the robot passes: the \
                         payload's inertia swamps the robot's beyond double precision",
                        Num(table.payload)
                    ),
                )
            } else {
                Error::config(
                    "plant.path",
                    format!("the robot's dynamics from the file: {field}: {message}"),
                )
            })
        }
        Err(e) => Err(e),
        Ok(()) => assembler.assemble(plant, q0, qdot0),
    }
}

/// The checks of a mixed plant at its start (see [`build`]).
fn check_start(plant: &MixedPlant, q0: &[f64], qdot0: &[f64]) -> Result<()> {
    if let Err(e) = plant.arm.check_on_surface(q0) {
        // out of reach is the surface's fault; a reachable one, q0's
        return Err(match plant.arm.place(q0) {
            Err(Error::Config { field, message }) if field == "plant.surface" => Error::config(
                field,
                format!(
                    "out of the arm's reach with the base where plant.q0 puts it: {}",
                    message.replacen("out of reach from q_guess: ", "", 1).replacen(
                        "give a q_guess nearer the surface or other dependent joints",
                        "move the base (plant.q0) or the surface, or name other plant.dependent joints",
                        1
                    )
                ),
            ),
            _ => e,
        });
    }
    let q = DVector::from_column_slice(q0);
    let qd = DVector::from_column_slice(qdot0);
    let (pos, nu) = plant.reduce(&q, &qd)?;
    plant.check_actuation(&plant.evaluate(&pos, &nu)?)?;
    super::check_plant(plant, &pos, &nu)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::plant::Surface;
    use crate::rigid_body::{Model, Options};
    use nalgebra::Vector3;

    /// A box on two wheels with a two-joint arm (shoulder pitch, then a
    /// prismatic lift of the tool along z), the tool's tip at the arm's end.
    fn robot() -> String {
        let link = |name: &str, extra: &str| {
            format!(
                r#"<link name="{name}"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial>{extra}</link>"#
            )
        };
        let cyl =
            r#"<collision><geometry><cylinder length="0.04" radius="0.1"/></geometry></collision>"#;
        format!(
            r#"<robot name="r"><link name="foot"/>{}{}{}{}{}{}
            <joint name="body_joint" type="fixed"><parent link="foot"/><child link="body"/><origin xyz="0 0 0.1"/></joint>
            <joint name="wl" type="continuous"><parent link="body"/><child link="wheel_l"/><origin xyz="0.05 0.2 0"/><axis xyz="0 1 0"/></joint>
            <joint name="wr" type="continuous"><parent link="body"/><child link="wheel_r"/><origin xyz="0.05 -0.2 0"/><axis xyz="0 -1 0"/></joint>
            <joint name="yaw" type="revolute"><parent link="body"/><child link="a1"/><origin xyz="0.1 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
            <joint name="pitch" type="revolute"><parent link="a1"/><child link="a2"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
            <joint name="lift" type="prismatic"><parent link="a2"/><child link="a3"/><origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            </robot>"#,
            link("body", ""),
            link("wheel_l", cyl),
            link("wheel_r", cyl),
            link("a1", ""),
            link("a2", ""),
            link("a3", ""),
        )
    }

    /// The plant with the tip on the plane z = `offset`, `lift` dependent,
    /// and a start on it.
    pub(crate) fn plant(offset: f64) -> (MixedPlant, DVector<f64>) {
        let d = crate::rigid_body::urdf_reader::read_str(&robot())
            .unwrap()
            .with_planar_root()
            .unwrap();
        let model = Model::new(&d, &Options::new("a3")).unwrap();
        let base = super::super::BaseTable::DifferentialDrive {
            left: "wl".into(),
            right: "wr".into(),
            radius: None,
            track: None,
        };
        let drive = DifferentialDrive::new(&model, &d, &[], &base).unwrap();
        let surface = Surface::Plane {
            normal: Vector3::z(),
            offset,
        };
        // q = x, y, theta, wl, wr, yaw, pitch, lift
        let guess = [0.3, -0.2, 0.7, 0.1, -0.4, 0.2, 0.3, 0.0];
        let arm = UrdfPlant::new(model.clone(), surface, &["lift".into()], &guess).unwrap();
        let q0 = arm.place(&guess).unwrap();
        let arm = UrdfPlant::new(model, surface, &["lift".into()], &q0).unwrap();
        (MixedPlant::new(arm, drive).unwrap(), DVector::from_vec(q0))
    }

    #[test]
    fn w_spans_the_null_space_of_both_constraints_and_w_dot_is_its_rate() {
        let (plant, q0) = plant(0.2);
        let d = plant.dims();
        assert_eq!((d.n.0, d.m.0, d.r.0, d.c.0, d.p.0), (8, 5, 4, 4, 7));
        assert_eq!(plant.outputs(), [3, 4, 5, 6]);
        let q1 = plant.measure(&q0, &DVector::zeros(8)).unwrap().0;
        let nu = DVector::from_vec(vec![1.3, -0.6, 0.4, -0.2]);
        let t = plant.evaluate(&q1, &nu).unwrap();
        assert!((&t.j * &t.w).amax() < 1e-14, "{}", &t.j * &t.w);
        assert!((&t.j * &t.qdot).amax() < 1e-14);
        let mut rate = DVector::zeros(7);
        plant.position_rate_into(&t, &nu, &mut rate);
        let eps = 1e-6;
        let at = |q1: DVector<f64>| plant.evaluate(&q1, &nu).unwrap().w;
        let fd = (at(&q1 + &rate * eps) - at(&q1 - &rate * eps)) / (2.0 * eps);
        assert!((fd - &t.w_dot).amax() < 1e-7, "{}", t.w_dot);
        // the wheels' rates and the arm's are the outputs' own
        for (j, &k) in plant.outputs().iter().enumerate() {
            assert_eq!(t.qdot[k], nu[j]);
        }
    }

    #[test]
    fn a_singular_actuation_is_refused_naming_the_coordinates() {
        let (plant, q0) = plant(0.2);
        let q1 = plant.measure(&q0, &DVector::zeros(8)).unwrap().0;
        let mut t = plant.evaluate(&q1, &DVector::zeros(4)).unwrap();
        assert!(plant.check_actuation(&t).is_ok());
        // the ground no longer resists sideways slip: nothing pushes the base across
        let l_h = 1;
        t.j.row_mut(l_h).fill(0.0);
        let err = plant.check_actuation(&t).err().unwrap().to_string();
        assert!(
            err.starts_with("plant.base: [B, J_n^T] is singular"),
            "{err}"
        );
        assert!(err.contains("push along x, y"), "{err}");
        assert!(!err.contains("yaw"), "{err}");
    }

    #[test]
    fn a_dependent_base_coordinate_is_refused() {
        let (plant, q0) = plant(0.2);
        let model = plant.arm.model().clone();
        let surface = Surface::Plane {
            normal: Vector3::new(1.0, 0.0, 0.0),
            offset: 0.0,
        };
        let arm = UrdfPlant::new(model, surface, &["x".into()], q0.as_slice()).unwrap();
        let err = MixedPlant::new(arm, *plant.drive())
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("plant.dependent"), "{err}");
    }
}
