//! A URDF robot on a differential-drive base: its root link moves on the
//! ground plane by a planar root `(x, y, theta)` (m, m, rad) in front of the
//! file's joints, two wheels on one axle roll without slipping, and the axle
//! does not slide sideways. A Chaplygin system of the paper's Section III-B.
//!
//! `q` = `[x, y, theta]`, then the file's moving joints in the order of
//! `joint_names`. The inputs `tau` are the file's moving joints' torques
//! (wheels and the rest), `B = [0; I]`. The constraints `J(q) q' = 0`, `l = 3`:
//!
//! - row 0, no sideways slip at the axle's midpoint `p`: `u_w . v_p = 0`;
//! - rows 1 and 2, the left and the right wheel roll: `e_w . v_i = s_i r phi_i'`,
//!
//! with `u_w = R(theta) u` the axle's direction on the floor (from the right
//! wheel to the left), `e_w = R(theta) e`, `e = u x z` the rolling direction,
//! `v_i` the velocity of wheel `i`'s centre, `r` the radius and `s_i = +-1`
//! the sign of the wheel's axis along `u`. Each row has unit coefficients on
//! `(x', y')`, so `lambda` is in N: `lambda_0` the ground's lateral force on
//! the axle (the sum over both wheels), `lambda_1`, `lambda_2` the ground's
//! longitudinal force on the left and on the right wheel, along `e_w`.
//!
//! The outputs `z` are the two wheel angles, then the file's other moving
//! joints in the order of `q` (a Chaplygin choice: `q' = H(q) z'`, `H` never
//! singular); the base's `x, y, theta` follow from the wheels, with no
//! feedback on them.

use super::registry::Assembler;
use super::{
    Base, ConstraintKind, JointLimit, Plant, ReducedState, StateLimits, Terms, INITIAL_STATE_TOL,
};
use crate::dims::{Dims, Dynamic};
use crate::error::{finite_or_diverged, Error, Num, Result};
use crate::rigid_body::urdf_reader::{Description, JointKind};
use crate::rigid_body::{Model, RigidBodyData};
use crate::schema::kind_keys;
use crate::validate::{entries, positive};
use nalgebra::{DMatrix, DVector, Dyn, Vector2};
use std::sync::Arc;

/// How far (in the unit axes' components) two wheel axes may be from
/// parallel, an axis from horizontal, or the axle from the wheels' axes.
pub const AXIS_TOL: f64 = 1e-6;

/// A URDF plant's base, tagged by `kind` (`fixed` where not given).
#[derive(Clone, Debug, serde::Serialize, PartialEq, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum BaseTable {
    /// The root link is the fixed base (the file's robot as it is).
    #[default]
    Fixed,
    /// The root link rolls on two wheels on one axle.
    DifferentialDrive {
        /// The left wheel's joint.
        left: String,
        /// The right wheel's joint.
        right: String,
        /// The wheels' radius (m); `None`: the left wheel link's first
        /// collision cylinder's.
        radius: Option<f64>,
        /// The distance between the wheels (m); `None`: between their joints' origins.
        track: Option<f64>,
    },
}

/// The keys of a fixed base: none besides `kind`.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FixedKeys {}

impl FixedKeys {
    fn table_schema() -> crate::schema::TableSchema {
        crate::schema::TableSchema {
            doc: "The root link is fixed: the robot as the file has it.".into(),
            fields: Vec::new(),
        }
    }
}

kind_keys! {
    /// A differential-drive base: a planar root (x, y, theta) in front of
    /// the file's joints, the two wheels rolling without slipping and the
    /// axle not sliding sideways (three constraints); `lambda` is the
    /// ground's lateral force on the axle and its longitudinal forces on the
    /// left and the right wheel (N).
    struct DifferentialDriveKeys {
        /// The left wheel's joint (continuous or revolute), by name.
        left: String,
        /// The right wheel's joint (continuous or revolute), by name.
        right: String,
        /// The wheels' radius (m). Default: the radius of the left wheel
        /// link's first `<collision>` cylinder.
        radius: Option<f64> = None::<f64>,
        /// The distance between the wheels (m). Default: the distance
        /// between the wheel joints' origins on the floor.
        track: Option<f64> = None::<f64>,
    }
}

/// The base's kinds, the first the default.
const BASE_KINDS: &[&str] = &["fixed", "differential-drive"];

impl<'de> serde::Deserialize<'de> for BaseTable {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
        use crate::schema::{kind_table, tagged};
        let (kind, keys) = tagged(de, BASE_KINDS, BASE_KINDS[0])?;
        Ok(match kind.as_str() {
            "differential-drive" => {
                let DifferentialDriveKeys {
                    left,
                    right,
                    radius,
                    track,
                } = kind_table(keys)?;
                BaseTable::DifferentialDrive {
                    left,
                    right,
                    radius,
                    track,
                }
            }
            _ => {
                let FixedKeys {} = kind_table(keys)?;
                BaseTable::Fixed
            }
        })
    }
}

impl BaseTable {
    /// The base's kinds and each kind's keys, as declared above.
    pub fn schema() -> crate::schema::TaggedSchema {
        let tables = [
            FixedKeys::table_schema(),
            DifferentialDriveKeys::table_schema(),
        ];
        crate::schema::TaggedSchema::of(BASE_KINDS, tables)
    }

    /// Whether the root link moves on the floor.
    pub fn moves(&self) -> bool {
        !matches!(self, BaseTable::Fixed)
    }
}

/// The geometry of a differential drive in the root link's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DifferentialDrive {
    /// The wheels' joints, as indices into `q`: left, right.
    pub wheels: [usize; 2],
    /// Per wheel, the sign of its axis along `u` (+1 or -1).
    pub sign: [f64; 2],
    /// The wheels' radius (m).
    pub radius: f64,
    /// The distance between the wheels (m).
    pub track: f64,
    /// The axle's midpoint on the floor (m).
    pub mid: Vector2<f64>,
    /// The axle's unit direction on the floor, from the right wheel to the left.
    pub u: Vector2<f64>,
}

impl DifferentialDrive {
    /// The rolling direction `e = u x z` (forward for `u` to the left).
    pub fn e(&self) -> Vector2<f64> {
        Vector2::new(self.u.y, -self.u.x)
    }

    /// The drive of `model` (built with the planar root) whose wheels the
    /// table names; `description` is the file (with the planar root) and
    /// `locked` the joints held. Errors name `plant.base.<key>`.
    pub fn new(
        model: &Model,
        description: &Description,
        locked: &[String],
        table: &BaseTable,
    ) -> Result<Self> {
        let BaseTable::DifferentialDrive {
            left,
            right,
            radius,
            track,
        } = table
        else {
            return Err(Error::config("plant.base.kind", "is not a moving base"));
        };
        let names = model.joint_names();
        let wheel = |key: &str, name: &str| -> Result<(usize, nalgebra::Vector3<f64>, _)> {
            let field = format!("plant.base.{key}");
            if name.is_empty() {
                return Err(Error::config(field, "names no wheel joint"));
            }
            let Some(k) = names.iter().position(|n| n == name) else {
                let why = match description.joint(name) {
                    _ if locked.iter().any(|l| l == name) => {
                        "is locked (plant.locked holds it); a wheel turns".to_string()
                    }
                    Some(j) if j.kind == JointKind::Fixed => {
                        "is a fixed joint; a wheel turns on a continuous or revolute joint"
                            .to_string()
                    }
                    _ => format!(
                        "is not a joint of the robot (moving joints: {})",
                        names[3..].join(", ")
                    ),
                };
                return Err(Error::config(field, format!("{name:?} {why}")));
            };
            if k < 3 {
                return Err(Error::config(
                    field,
                    format!("{name:?} is a coordinate of the planar base, not a wheel"),
                ));
            }
            let frame = model.joint_frame(k);
            let Some(axis) = frame.revolute_axis else {
                return Err(Error::config(
                    field,
                    format!(
                        "{name:?} is prismatic; a wheel turns on a continuous or revolute joint"
                    ),
                ));
            };
            if frame.parent != Some(2) {
                return Err(Error::config(
                    field,
                    format!(
                        "{name:?} hangs on joint {:?}, not on the root link: a wheel turns on the base itself",
                        frame.parent.map(|p| names[p].as_str()).unwrap_or("")
                    ),
                ));
            }
            if axis.z.abs() > AXIS_TOL {
                return Err(Error::config(
                    field,
                    format!(
                        "{name:?} turns about [{}, {}, {}] in the root link's frame, not a horizontal axis",
                        Num(axis.x),
                        Num(axis.y),
                        Num(axis.z)
                    ),
                ));
            }
            let child = description.joint(name).map(|j| j.child);
            Ok((k, axis, (frame.origin, child)))
        };
        let (kl, al, (ol, cl)) = wheel("left", left)?;
        let (kr, ar, (or, _)) = wheel("right", right)?;
        if kl == kr {
            return Err(Error::config(
                "plant.base.right",
                format!("{right:?} is the left wheel too"),
            ));
        }
        if al.cross(&ar).amax() > AXIS_TOL {
            return Err(Error::config(
                "plant.base.right",
                format!(
                    "the wheel axes are not parallel: left [{}, {}, {}], right [{}, {}, {}] in the root link's frame",
                    Num(al.x),
                    Num(al.y),
                    Num(al.z),
                    Num(ar.x),
                    Num(ar.y),
                    Num(ar.z)
                ),
            ));
        }
        let d = Vector2::new(ol.x - or.x, ol.y - or.y);
        let Some(u) = crate::linalg::direction(&d) else {
            return Err(Error::config(
                "plant.base.right",
                "its origin is the left wheel's, on the floor: the wheels are on no axle",
            ));
        };
        let axle = Vector2::new(al.x, al.y);
        if (u.x * axle.y - u.y * axle.x).abs() > AXIS_TOL {
            return Err(Error::config(
                "plant.base.right",
                "the wheels are not on one axle: the line between their origins is not along their axes",
            ));
        }
        let sign = [al, ar].map(|a| {
            if a.x * u.x + a.y * u.y > 0.0 {
                1.0
            } else {
                -1.0
            }
        });
        let track = match track {
            Some(t) => positive(*t, "plant.base.track")?,
            None => d.norm(),
        };
        let radius = match radius {
            Some(r) => positive(*r, "plant.base.radius")?,
            None => {
                let link = cl.map(|c| &description.links()[c]);
                let r = link.and_then(|l| l.cylinder_radius).ok_or_else(|| {
                    Error::config(
                        "plant.base.radius",
                        format!(
                            "is not given, and the wheel link {:?} has no collision cylinder to take it from",
                            link.map(|l| l.name.as_str()).unwrap_or(left)
                        ),
                    )
                })?;
                positive(r, "plant.base.radius").map_err(|e| {
                    Error::config(
                        "plant.base.radius",
                        format!("from the left wheel's collision cylinder, {e}"),
                    )
                })?
            }
        };
        Ok(DifferentialDrive {
            wheels: [kl, kr],
            sign,
            radius,
            track,
            mid: Vector2::new(0.5 * (ol.x + or.x), 0.5 * (ol.y + or.y)),
            u,
        })
    }

    /// `J(q)` (3 x n) at heading `(s, c)` into `j` (its other entries zero).
    pub fn constraint_into(&self, s: f64, c: f64, j: &mut DMatrix<f64>) {
        let (u, e, p) = (self.u, self.e(), self.mid);
        let half = 0.5 * self.track;
        // z x p = (-p.y, p.x): the velocity per unit theta' of a point p of the base
        let turn = |p: Vector2<f64>, d: Vector2<f64>| d.x * -p.y + d.y * p.x;
        j.fill(0.0);
        for (row, dir) in [(0, u), (1, e), (2, e)] {
            j[(row, 0)] = c * dir.x - s * dir.y;
            j[(row, 1)] = s * dir.x + c * dir.y;
        }
        j[(0, 2)] = turn(p, u);
        j[(1, 2)] = turn(p + u * half, e);
        j[(2, 2)] = turn(p - u * half, e);
        for (w, &k) in self.wheels.iter().enumerate() {
            j[(1 + w, k)] = -self.sign[w] * self.radius;
        }
    }

    /// The forward speed of the axle's midpoint (m/s) and the turn rate
    /// (rad/s) per unit rate of each wheel: `(alpha, beta)`.
    pub(super) fn rates(&self) -> ([f64; 2], [f64; 2]) {
        let r = self.radius;
        (
            [0.5 * self.sign[0] * r, 0.5 * self.sign[1] * r],
            [
                -self.sign[0] * r / self.track,
                self.sign[1] * r / self.track,
            ],
        )
    }

    /// The base rows of `H` (rows 0..3, the wheels' columns 0 and 1) at
    /// heading `(s, c)`, and of `H'` for the turn rate `omega`, into `w`
    /// and `w_dot` (whose other entries are left as they are).
    pub(super) fn base_rows_into(
        &self,
        s: f64,
        c: f64,
        omega: f64,
        w: &mut DMatrix<f64>,
        w_dot: &mut DMatrix<f64>,
    ) {
        let (alpha, beta) = self.rates();
        let (e, p) = (self.e(), self.mid);
        for i in 0..2 {
            // the base origin's velocity in the base frame: v e - omega z x p
            let bx = alpha[i] * e.x + beta[i] * p.y;
            let by = alpha[i] * e.y - beta[i] * p.x;
            let (hx, hy) = (c * bx - s * by, s * bx + c * by);
            w[(0, i)] = hx;
            w[(1, i)] = hy;
            w[(2, i)] = beta[i];
            // d/dt R(theta) b = theta' R(theta + pi/2) b
            w_dot[(0, i)] = -omega * hy;
            w_dot[(1, i)] = omega * hx;
            w_dot[(2, i)] = 0.0;
        }
    }
}

/// A URDF robot on a [`DifferentialDrive`] base (see the module's doc).
#[derive(Clone)]
pub struct WheeledPlant {
    model: Arc<Model>,
    drive: DifferentialDrive,
    /// Per output `z_j`, its coordinate in `q`: the wheels, then the others.
    order: Vec<usize>,
    limits: Vec<JointLimit>,
    dims: Dynamic,
}

impl WheeledPlant {
    /// The plant of `model` (built with the planar root) on `drive`.
    pub fn new(model: Model, drive: DifferentialDrive) -> Self {
        let n = model.nq();
        let mut order = drive.wheels.to_vec();
        order.extend((3..n).filter(|k| !drive.wheels.contains(k)));
        let limits = JointLimit::of_model(&model);
        let k = n - 3;
        WheeledPlant {
            model: Arc::new(model),
            drive,
            order,
            limits,
            dims: Dims {
                n: Dyn(n),
                m: Dyn(k),
                r: Dyn(k),
                c: Dyn(3),
                p: Dyn(n),
            },
        }
    }

    /// The drive's geometry.
    pub fn drive(&self) -> &DifferentialDrive {
        &self.drive
    }

    /// Per output `z_j`, its coordinate in `q`: the wheels, then the file's
    /// other moving joints in the order of `q`.
    pub fn outputs(&self) -> &[usize] {
        &self.order
    }

    fn pick(&self, v: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(self.order.len(), self.order.iter().map(|&k| v[k]))
    }

    fn check_len(&self, v: &DVector<f64>, field: &str) -> Result<()> {
        let n = self.model.nq();
        entries(v.as_slice(), n, field, || {
            format!(
                "has {} entries; q has {n}: x, y, theta, then the robot's {} moving joints",
                v.len(),
                n - 3
            )
        })
    }
}

/// `B tau` for `B = [0; I]`, a robot on a planar base whose `x, y, theta`
/// (the first three coordinates) take no input: `tau` itself below them.
pub(super) fn base_takes_no_input(tau: &DVector<f64>, out: &mut DVector<f64>) {
    out.fill(0.0);
    for (j, &t) in tau.iter().enumerate() {
        out[3 + j] = t;
    }
}

impl Plant<Dynamic> for WheeledPlant {
    const KIND: ConstraintKind = ConstraintKind::Nonholonomic;

    fn dims(&self) -> Dynamic {
        self.dims
    }

    fn joint_limits(&self) -> &[JointLimit] {
        &self.limits
    }

    type Precomputed = ();

    type Data = RigidBodyData;

    fn data(&self) -> RigidBodyData {
        self.model.data()
    }

    /// `C` is the costly term, and the motion alone ([`Base::Motion`]) needs
    /// only `C q' + G`.
    fn evaluate_into(
        &self,
        base: Base<'_, ()>,
        q: &DVector<f64>,
        nu: &DVector<f64>,
        ws: &mut RigidBodyData,
        out: &mut Terms<Dynamic>,
    ) -> Result<()> {
        finite_or_diverged(
            f64::NAN,
            &[("position", q.as_slice()), ("velocity", nu.as_slice())],
        )?;
        let (n, k) = (self.model.nq(), self.order.len());
        if out.d.shape() != (n, n) || out.j.shape() != (3, n) || out.w.shape() != (n, k) {
            *out = Terms::zeros(&self.dims);
        }
        let (s, c) = crate::sincos::sin_cos(q[2]);
        let (_, beta) = self.drive.rates();
        let omega = beta[0] * nu[0] + beta[1] * nu[1];
        out.w.fill(0.0);
        out.w_dot.fill(0.0);
        for (j, &kq) in self.order.iter().enumerate() {
            out.w[(kq, j)] = 1.0;
        }
        self.drive
            .base_rows_into(s, c, omega, &mut out.w, &mut out.w_dot);
        self.drive.constraint_into(s, c, &mut out.j);
        out.qdot.gemv(1.0, &out.w, nu, 0.0);
        out.q.copy_from(q);
        self.model.evaluate_position(q.as_slice(), ws)?;
        match base {
            Base::Motion(_) => {
                self.model.evaluate_velocity_bias(out.qdot.as_slice(), ws)?;
                out.c.fill(0.0);
                out.g.copy_from(ws.bias());
            }
            Base::Fresh | Base::At(_) | Base::Near(_) => {
                self.model.evaluate_velocity(out.qdot.as_slice(), ws)?;
                out.c.copy_from(ws.coriolis());
                out.g.copy_from(ws.gravity_torque());
            }
        }
        out.d.copy_from(ws.inertia());
        out.b.fill(0.0);
        for j in 0..k {
            out.b[(3 + j, j)] = 1.0;
        }
        for (j, &kq) in self.order.iter().enumerate() {
            out.y[j] = q[kq];
        }
        out.nu.copy_from(nu);
        Ok(())
    }

    /// `B = [0; I]`: the base's coordinates take no input.
    fn input_force_into(&self, _: &Terms<Dynamic>, tau: &DVector<f64>, out: &mut DVector<f64>) {
        base_takes_no_input(tau, out);
    }

    fn measure(&self, q: &DVector<f64>, qdot: &DVector<f64>) -> Result<ReducedState<Dynamic>> {
        Ok((q.clone(), self.pick(qdot)))
    }

    fn reduce(&self, q: &DVector<f64>, qdot: &DVector<f64>) -> Result<ReducedState<Dynamic>> {
        self.check_len(q, "plant.q0")?;
        self.check_len(qdot, "plant.qdot0")?;
        let (s, c) = crate::sincos::sin_cos(q[2]);
        let mut j = DMatrix::zeros(3, q.len());
        self.drive.constraint_into(s, c, &mut j);
        let slip = (&j * qdot).amax();
        if !(slip <= INITIAL_STATE_TOL * (1.0 + qdot.amax())) {
            return Err(Error::config(
                "plant.qdot0",
                format!(
                    "makes the wheels slip: J q0' = {} (the base's rates follow from the wheels')",
                    Num(slip)
                ),
            ));
        }
        self.measure(q, qdot)
    }

    /// The file's limits: the position state is `q` and the reduced
    /// velocity `z'`.
    fn state_limits(&self) -> StateLimits {
        let limits = self.model.joint_limits();
        StateLimits {
            position: limits.iter().map(|l| l.position).collect(),
            velocity: self.order.iter().map(|&k| limits[k].velocity).collect(),
        }
    }

    fn residual(&self, terms: &Terms<Dynamic>, _: &mut RigidBodyData) -> Result<f64> {
        Ok((&terms.j * &terms.qdot).norm())
    }
}

/// Checks the wheeled plant `plant` at its initial state `(q0, q0')` (over
/// `x, y, theta` and the moving joints) and hands it to `assembler`.
pub(super) fn build<A: Assembler>(
    plant: WheeledPlant,
    q0: &[f64],
    qdot0: &[f64],
    assembler: A,
) -> Result<A::Output> {
    let q = DVector::from_column_slice(q0);
    let qd = DVector::from_column_slice(qdot0);
    if q.len() == plant.model.nq() && qd.len() == q.len() {
        let (pos, nu) = plant.reduce(&q, &qd)?;
        super::check_plant(&plant, &pos, &nu).map_err(|e| match e {
            Error::Config { field, message } if field.starts_with("plant.") && field.len() <= 7 => {
                Error::config(
                    "plant.path",
                    format!("the robot's dynamics from the file: {field}: {message}"),
                )
            }
            other => other,
        })?;
    }
    assembler.assemble(plant, q0, qdot0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid_body::Options;

    const CYLINDER: &str =
        r#"<collision><geometry><cylinder length="0.04" radius="0.1"/></geometry></collision>"#;

    /// A box on two wheels (axes along y, `left_axis` the left one's) and an arm joint.
    fn robot(left_axis: &str, left_kind: &str) -> String {
        let link = |name: &str, extra: &str| {
            format!(
                r#"<link name="{name}"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial>{extra}</link>"#
            )
        };
        format!(
            r#"<robot name="r"><link name="foot"/>{}{}{}{}
            <joint name="body_joint" type="fixed"><parent link="foot"/><child link="body"/><origin xyz="0 0 0.1"/></joint>
            <joint name="wl" type="{left_kind}"><parent link="body"/><child link="wheel_l"/><origin xyz="0.05 0.2 0"/><axis xyz="{left_axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            <joint name="wr" type="continuous"><parent link="body"/><child link="wheel_r"/><origin xyz="0.05 -0.2 0"/><axis xyz="0 -1 0"/></joint>
            <joint name="arm" type="revolute"><parent link="body"/><child link="arm_link"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            </robot>"#,
            link("body", ""),
            link("wheel_l", CYLINDER),
            link("wheel_r", CYLINDER),
            link("arm_link", ""),
        )
    }

    fn table(left: &str, right: &str) -> BaseTable {
        BaseTable::DifferentialDrive {
            left: left.into(),
            right: right.into(),
            radius: None,
            track: None,
        }
    }

    fn plant_of(xml: &str, base: &BaseTable) -> Result<WheeledPlant> {
        let d = crate::rigid_body::urdf_reader::read_str(xml)?.with_planar_root()?;
        let model = Model::new(&d, &Options::new("foot"))?;
        let drive = DifferentialDrive::new(&model, &d, &[], base)?;
        Ok(WheeledPlant::new(model, drive))
    }

    #[test]
    fn h_spans_the_null_space_and_h_dot_is_its_rate() {
        let plant = plant_of(&robot("0 1 0", "continuous"), &table("wl", "wr")).unwrap();
        let drive = plant.drive();
        assert_eq!(drive.radius, 0.1);
        assert!((drive.track - 0.4).abs() < 1e-15);
        assert_eq!(drive.sign, [1.0, -1.0]);
        assert_eq!(plant.model.joint_names()[..3], ["x", "y", "theta"]);
        let q = DVector::from_vec(vec![0.3, -0.2, 0.7, 0.1, -0.4, 0.2]);
        let nu = DVector::from_vec(vec![1.3, -0.6, 0.4]);
        let t = plant.evaluate(&q, &nu).unwrap();
        assert!((&t.j * &t.w).amax() < 1e-15);
        // H^T B is a permutation: never singular
        assert!(((t.w.transpose() * &t.b).determinant().abs() - 1.0).abs() < 1e-15);
        let eps = 1e-6;
        let at = |q: DVector<f64>| plant.evaluate(&q, &nu).unwrap().w;
        let rate = (at(&q + &t.qdot * eps) - at(&q - &t.qdot * eps)) / (2.0 * eps);
        assert!((rate - &t.w_dot).amax() < 1e-8, "{}", t.w_dot);
        // rolling forward: both wheels at +1 rad/s in the rolling sense
        let fwd = DVector::from_vec(vec![1.0, -1.0, 0.0]);
        let t = plant.evaluate(&q, &fwd).unwrap();
        let speed = 0.1;
        assert!((t.qdot[0] - speed * 0.7f64.cos()).abs() < 1e-15);
        assert!((t.qdot[1] - speed * 0.7f64.sin()).abs() < 1e-15);
        assert!(t.qdot[2].abs() < 1e-15);
    }

    #[test]
    fn bad_wheels_are_refused_naming_the_key() {
        let err = |xml: &str, base: &BaseTable| plant_of(xml, base).err().unwrap().to_string();
        let good = robot("0 1 0", "continuous");
        assert!(err(&good, &table("wl", "arm")).contains("plant.base.right"));
        assert!(err(&good, &table("wl", "nope")).contains("plant.base.right"));
        assert!(err(&good, &table("body_joint", "wr")).contains("fixed joint"));
        assert!(err(&robot("0 1 0", "prismatic"), &table("wl", "wr")).contains("prismatic"));
        let tilted = err(&robot("0.1 1 0", "continuous"), &table("wl", "wr"));
        assert!(tilted.contains("not parallel"), "{tilted}");
        for (radius, track, key) in [(Some(0.0), None, "radius"), (None, Some(-1.0), "track")] {
            let base = BaseTable::DifferentialDrive {
                left: "wl".into(),
                right: "wr".into(),
                radius,
                track,
            };
            assert!(err(&good, &base).contains(&format!("plant.base.{key}")));
        }
    }
}
