//! A robot read from a URDF file whose tip is held on a surface: a plane
//! (`n . p = offset`, `lambda` the normal force in N), a sphere (`|p - c| =
//! radius`, `lambda` the radial force in N) or a point (`p = position`, three
//! forces in N). The rigid-body terms come from [`crate::rigid_body`]; the
//! constraint is solved for the `dependent` joints `q2` by Newton from the
//! last solution ([`super::completion`]), the others `q1` are tracked.
//!
//! `q` is in the model's joint order ([`Model::joint_names`]). `W = L` has an identity row for each
//! tracked joint and `-J2^{-1} J1` on the dependent ones; `L' = [0;
//! -J2^{-1} J' L]`, with `J'(q, q')` from the rate of the tip's Jacobian,
//! in one velocity pass.

use super::completion::{Completion, WarmStart};
use super::registry::Assembler;
use super::wheeled::{BaseTable, DifferentialDrive, WheeledPlant};
use super::{
    Base, ConstraintKind, JointLimit, Plant, ReducedState, StateLimits, Terms, INITIAL_STATE_TOL,
};
use crate::dims::{Dims, Dynamic};
use crate::error::{finite_or_diverged, Error, Num, Result};
use crate::linalg::{scaled_norm, solve, solve_in_place};
use crate::rigid_body::urdf_reader::Description;
use crate::rigid_body::{Model, Options, RigidBodyData};
use crate::schema::{declared_table, kind_keys, map_entries, seq_items};
use crate::validate::{entries, finite, vector};
use nalgebra::{DMatrix, DVector, Dyn, Matrix1, Matrix3, Matrix3xX, Vector1, Vector3, U3};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The surface the tip is held on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// `normal . p = offset`, `normal` a unit vector: one constraint.
    Plane {
        /// Unit normal.
        normal: Vector3<f64>,
        /// Offset along the normal (m).
        offset: f64,
    },
    /// `|p - center| = radius`: one constraint.
    Sphere {
        /// Centre (m).
        center: Vector3<f64>,
        /// Radius (m).
        radius: f64,
    },
    /// `p = position`: three constraints.
    Point {
        /// The point held (m).
        position: Vector3<f64>,
    },
}

impl Surface {
    /// Constraints the surface imposes.
    pub fn count(&self) -> usize {
        match self {
            Surface::Point { .. } => 3,
            _ => 1,
        }
    }

    /// `h(p)` into `h` (m).
    fn h(&self, p: &Vector3<f64>, h: &mut [f64]) {
        match self {
            Surface::Plane { normal, offset } => h[0] = normal.dot(p) - offset,
            Surface::Sphere { center, radius } => {
                let w = p - center;
                let d = w.norm();
                // scaled only where the plain norm overflows (a centre at 1e200 m)
                h[0] = if d.is_finite() { d } else { scaled_norm(&w) } - radius;
            }
            Surface::Point { position } => h.copy_from_slice((p - position).as_slice()),
        }
    }

    /// One column of `J = dh/dp Jp` (its first l entries) from the matching
    /// column `jp` of the tip's Jacobian, at `p`: [`Surface::jacobian`]'s
    /// arithmetic.
    fn column(&self, p: &Vector3<f64>, jp: &Vector3<f64>) -> [f64; 3] {
        match self {
            Surface::Plane { normal, .. } => [normal.dot(jp), 0.0, 0.0],
            Surface::Sphere { center, .. } => [(p - center).normalize().dot(jp), 0.0, 0.0],
            Surface::Point { .. } => [jp.x, jp.y, jp.z],
        }
    }

    /// `J = dh/dp Jp` (l x n) from the tip's Jacobian `jp` (3 x n) at `p`.
    fn jacobian(&self, p: &Vector3<f64>, jp: &Matrix3xX<f64>) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(self.count(), jp.ncols());
        self.jacobian_into(p, jp, &mut j);
        j
    }

    /// [`Surface::jacobian`] into `j` (l x n).
    fn jacobian_into(&self, p: &Vector3<f64>, jp: &Matrix3xX<f64>, j: &mut DMatrix<f64>) {
        match self {
            Surface::Plane { normal, .. } => {
                for k in 0..jp.ncols() {
                    j[(0, k)] = normal.dot(&jp.column(k));
                }
            }
            Surface::Sphere { center, .. } => {
                let u = (p - center).normalize();
                for k in 0..jp.ncols() {
                    j[(0, k)] = u.dot(&jp.column(k));
                }
            }
            Surface::Point { .. } => j.copy_from(jp),
        }
    }

    /// `J'(q, q')` (l x n) from the tip's velocity `pv = Jp q'`, Jacobian
    /// `jp` and its rate `jp_rate` at `p`, into `jdot`.
    fn jacobian_rate_into(
        &self,
        p: &Vector3<f64>,
        pv: &Vector3<f64>,
        jp: &Matrix3xX<f64>,
        jp_rate: &Matrix3xX<f64>,
        jdot: &mut DMatrix<f64>,
    ) {
        match self {
            Surface::Plane { normal, .. } => {
                for k in 0..jp.ncols() {
                    jdot[(0, k)] = normal.dot(&jp_rate.column(k));
                }
            }
            Surface::Sphere { center, .. } => {
                // d/dt (u^T Jp) with u = (p - c)/|p - c|, u' = (pv - u (u . pv))/|p - c|
                let w = p - center;
                let dist = w.norm();
                let u = w / dist;
                let u_rate = (pv - u * u.dot(pv)) / dist;
                for k in 0..jp.ncols() {
                    jdot[(0, k)] = u_rate.dot(&jp.column(k)) + u.dot(&jp_rate.column(k));
                }
            }
            Surface::Point { .. } => jdot.copy_from(jp_rate),
        }
    }
}

/// `x = a^{-1} b` column by column with [`solve_in_place`] (`a` is `l x l`,
/// `l` at most 3), in the buffers `m` and `column`; `false` where `a` is
/// singular.
fn solve_columns(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    m: &mut DMatrix<f64>,
    column: &mut DVector<f64>,
    x: &mut DMatrix<f64>,
) -> bool {
    for c in 0..b.ncols() {
        m.copy_from(a);
        column.copy_from(&b.column(c));
        if !solve_in_place(m, column) {
            return false;
        }
        x.set_column(c, column);
    }
    true
}

/// `x` to 4 significant digits, for a message (0.49999999999999994 reads 0.5).
fn rounded(x: f64) -> f64 {
    format!("{x:.3e}").parse().unwrap_or(x)
}

/// What a singular `dh/dq2` means for the user.
const DEPENDENT_SINGULAR: &str = "dh/dq2 (the dependent joints cannot move the tip across the surface; name other plant.dependent joints)";

/// Which of the dynamics an evaluation computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Dynamics {
    /// `D`, `C` and `G`.
    Full,
    /// `D` and the bias `C q' + G` alone (in place of `G`, with `C = 0`).
    Bias,
}

/// A URDF robot with its tip on a [`Surface`].
#[derive(Clone)]
pub struct UrdfPlant {
    model: Arc<Model>,
    surface: Surface,
    /// Joints tracked (`q1`), in the order of `q`.
    independent: Vec<usize>,
    /// Joints the constraint solves (`q2`), in the order given.
    dependent: Vec<usize>,
    completion: Completion,
    /// The URDF limits of the joints that have them.
    limits: Vec<JointLimit>,
    dims: Dynamic,
}

/// What an evaluation of the robot writes besides its terms, made once so
/// that an evaluation allocates nothing, and the completion's warm start:
/// the robot's [`Plant::Data`], which the run owns.
#[derive(Clone, Debug)]
pub struct UrdfData {
    scratch: Scratch,
    warm: WarmStart,
}

/// What one evaluation writes besides its terms, made once for the robot so
/// that an evaluation allocates nothing.
#[derive(Clone, Debug)]
struct Scratch {
    ws: RigidBodyData,
    /// `J1`, `J2`: the surface's Jacobian on the tracked and the dependent
    /// joints (l x r, l x l).
    j1: DMatrix<f64>,
    j2: DMatrix<f64>,
    /// `J2^{-1} J1`, then `J2^{-1} J' L` (l x r).
    x: DMatrix<f64>,
    /// `J'` (l x n) and `J' L` (l x r).
    jdot: DMatrix<f64>,
    jdot_w: DMatrix<f64>,
    /// The elimination's copy of `J2` (l x l) and the column it solves for.
    elimination: DMatrix<f64>,
    column: DVector<f64>,
}

impl Scratch {
    fn new(ws: RigidBodyData, n: usize, l: usize) -> Self {
        let r = n - l;
        Scratch {
            ws,
            j1: DMatrix::zeros(l, r),
            j2: DMatrix::zeros(l, l),
            x: DMatrix::zeros(l, r),
            jdot: DMatrix::zeros(l, n),
            jdot_w: DMatrix::zeros(l, r),
            elimination: DMatrix::zeros(l, l),
            column: DVector::zeros(l),
        }
    }
}

impl UrdfPlant {
    /// The plant of `model` with its tip on `surface`, `dependent` naming the
    /// joints `q2` the constraint solves (empty: the rule of
    /// [`UrdfPlant::default_dependent`] at `q0`), starting at `q0`.
    pub fn new(model: Model, surface: Surface, dependent: &[String], q0: &[f64]) -> Result<Self> {
        let (n, l) = (model.nq(), surface.count());
        if n <= l {
            return Err(Error::config(
                "plant.path",
                format!("the robot has {n} moving joints; holding its tip on the surface takes {l}, and leaves none to move"),
            ));
        }
        if q0.len() != n {
            return Err(Error::config(
                "plant.q0",
                format!("has {} entries, the robot has {n} moving joints", q0.len()),
            ));
        }
        let mut workspace = model.data();
        let dependent = if dependent.is_empty() {
            Self::default_dependent(&model, &surface, q0, &mut workspace)?
        } else {
            let names = model.joint_names();
            let mut idx = Vec::with_capacity(dependent.len());
            for (i, name) in dependent.iter().enumerate() {
                let k = names.iter().position(|n| n == name).ok_or_else(|| {
                    Error::config(
                        format!("plant.dependent[{i}]"),
                        format!(
                            "{name:?} is not a moving joint (joints: {})",
                            names.join(", ")
                        ),
                    )
                })?;
                if idx.contains(&k) {
                    return Err(Error::config(
                        format!("plant.dependent[{i}]"),
                        format!("{name:?} is listed twice"),
                    ));
                }
                idx.push(k);
            }
            if idx.len() != l {
                return Err(Error::config(
                    "plant.dependent",
                    format!("names {} joints; the surface takes {l}", idx.len()),
                ));
            }
            idx
        };
        let independent = (0..n).filter(|k| !dependent.contains(k)).collect();
        let q2: Vec<f64> = dependent.iter().map(|&k| q0[k]).collect();
        let r = n - l;
        let limits = JointLimit::of_model(&model);
        Ok(UrdfPlant {
            model: Arc::new(model),
            surface,
            independent,
            dependent,
            completion: Completion::new(q2),
            limits,
            dims: Dims {
                n: Dyn(n),
                m: Dyn(n),
                r: Dyn(r),
                c: Dyn(l),
                p: Dyn(r),
            },
        })
    }

    /// The default `q2`: at `q0`, the `l` joints chosen one by one, each the
    /// one whose column of `J` adds most to `|det J2|` (for a plane, the
    /// joint that moves the tip fastest along the normal). A run whose `J2`
    /// loses rank later stops with `SingularMatrixError`; name other joints.
    pub fn default_dependent(
        model: &Model,
        surface: &Surface,
        q0: &[f64],
        ws: &mut RigidBodyData,
    ) -> Result<Vec<usize>> {
        let jp = model.tip_jacobian(q0, ws)?.clone();
        let j = surface.jacobian(ws.tip_position(), &jp);
        let l = j.nrows();
        let mut chosen: Vec<usize> = Vec::with_capacity(l);
        for _ in 0..l {
            let mut best = (f64::NEG_INFINITY, usize::MAX);
            for k in (0..j.ncols()).filter(|k| !chosen.contains(k)) {
                let cols: Vec<usize> = chosen.iter().copied().chain([k]).collect();
                let sub = DMatrix::from_fn(cols.len(), cols.len(), |a, b| j[(a, cols[b])]);
                let gram = &sub * sub.transpose();
                let det = gram.determinant().abs();
                if det > best.0 {
                    best = (det, k);
                }
            }
            chosen.push(best.1);
        }
        Ok(chosen)
    }

    /// The names of the joints the constraint solves for, comma-separated.
    fn dependent_names(&self) -> String {
        let names = self.model.joint_names();
        self.dependent
            .iter()
            .map(|&k| names[k].as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// How far the tip at `q` is off the surface (m): `|h(q)|`.
    fn gap(&self, q: &[f64]) -> Result<f64> {
        let p = *self.model.tip_position(q, &mut self.model.data())?;
        let l = self.dependent.len();
        let mut h = [0.0; 3];
        self.surface.h(&p, &mut h[..l]);
        // scaled: a far surface (an offset of 1e300 m) is far, not infinitely so
        Ok(scaled_norm(&DVector::from_column_slice(&h[..l])))
    }

    /// Checks that the tip at `q0` lies on the surface: the surface's
    /// solution for the dependent joints, by Newton from `q0`, is `q0`'s own
    /// to 1e-6 rad. Else an error of `plant.q0` that says how far off the
    /// tip is (m), however far that is, before what the solution did.
    pub fn check_on_surface(&self, q0: &[f64]) -> Result<()> {
        self.check_q0_entries(q0)?;
        let gap = self.gap(q0)?;
        let q = DVector::from_column_slice(q0);
        let q1 = DVector::from_iterator(
            self.independent.len(),
            self.independent.iter().map(|&k| q0[k]),
        );
        let off = |detail: String| {
            Error::config(
                "plant.q0",
                format!("the tip is {} m off the surface{detail}", Num(rounded(gap))),
            )
        };
        // Newton from q0's own dependent joints, as the run starts.
        let solved = self.evaluate(&q1, &DVector::zeros(q1.len()));
        match solved {
            Ok(terms) => {
                let moved = (&terms.q - &q).amax();
                if !(moved <= 1e-6 * (1.0 + q.amax())) {
                    return Err(off(format!(
                        ": the dependent joints ({}) differ from the surface's solution by {} rad",
                        self.dependent_names(),
                        Num(moved)
                    )));
                }
                Ok(())
            }
            // A tip off the surface is the cause of a completion that fails
            // from there, whatever the completion's own error says.
            Err(Error::Singular { .. } | Error::Config { .. }) if !(gap <= INITIAL_STATE_TOL) => {
                Err(off(format!(
                    "; from q0 the dependent joints ({}) do not bring it onto the surface",
                    self.dependent_names()
                )))
            }
            Err(e @ (Error::Singular { .. } | Error::Config { .. })) => {
                Err(Error::config("plant.q0", e.to_string()))
            }
            Err(other) => Err(other),
        }
    }

    /// Whether `q0` has an entry for each moving joint, each finite.
    fn check_q0_entries(&self, q0: &[f64]) -> Result<()> {
        let n = self.model.nq();
        entries(q0, n, "plant.q0", || {
            format!("has {} entries, the robot has {n} moving joints", q0.len())
        })
    }

    /// `q_guess` moved onto the surface along the dependent joints: the
    /// tracked joints kept, `q2` by the completion's Newton from `q_guess`'s
    /// own (the plant built at `q_guess` starts there). Else an error of
    /// `plant.surface` saying how far (m) the tip is off it at `q_guess` and
    /// the closest Newton's iterates came.
    pub fn place(&self, q_guess: &[f64]) -> Result<Vec<f64>> {
        self.check_q0_entries(q_guess)?;
        let gap = self.gap(q_guess)?;
        let l = self.dependent.len();
        let q1: Vec<f64> = self.independent.iter().map(|&k| q_guess[k]).collect();
        let mut q = DVector::from_column_slice(q_guess);
        let mut closest = gap;
        let solved = {
            let UrdfData { scratch, warm } = &mut self.data();
            let ws = &mut scratch.ws;
            let (mut q2, mut step) = ([0.0; 3], [0.0; 3]);
            let solved =
                self.completion
                    .solve_into(warm, &q1, &mut q2[..l], &mut step[..l], |q2, step| {
                        for (a, &k) in self.dependent.iter().enumerate() {
                            q[k] = q2[a];
                        }
                        self.model.tip_jacobian(q.as_slice(), ws)?;
                        let mut h = [0.0; 3];
                        self.surface.h(ws.tip_position(), &mut h[..l]);
                        let norm = h[..l].iter().map(|x| x * x).sum::<f64>().sqrt();
                        if norm < closest {
                            closest = norm;
                        }
                        self.newton_step(ws, step)
                    });
            for (a, &k) in self.dependent.iter().enumerate() {
                q[k] = q2[a];
            }
            solved
        };
        let reached = match solved {
            Ok(()) => self.gap(q.as_slice())?,
            Err(Error::Singular { .. }) => f64::INFINITY,
            Err(other) => return Err(other),
        };
        // Newton's stop is on its step; the tip itself must be on the surface.
        if reached <= 1e-9 && q.iter().all(|x| x.is_finite()) {
            return Ok(q.as_slice().to_vec());
        }
        Err(Error::config(
            "plant.surface",
            format!(
                "out of reach from q_guess: the tip is {} m off the surface there, and Newton on the dependent joints ({}) comes no closer than {} m; give a q_guess nearer the surface or other dependent joints",
                Num(rounded(gap)),
                self.dependent_names(),
                Num(rounded(closest.min(gap)))
            ),
        ))
    }

    /// The robot's rigid-body model.
    pub(super) fn model(&self) -> &Model {
        &self.model
    }

    /// The tracked joints `q1`, as indices into `q` (the order of `q`).
    pub fn independent(&self) -> &[usize] {
        &self.independent
    }

    /// The joints `q2` the surface solves for, as indices into `q`.
    pub fn dependent(&self) -> &[usize] {
        &self.dependent
    }

    /// The terms at `(q1, nu)` into `out`, whose shapes are the plant's
    /// (nothing is allocated): with `C` and `G` or, for the motion alone,
    /// `C = 0` and the bias `C q' + G` in `G`.
    pub(super) fn fill_terms(
        &self,
        q1: &DVector<f64>,
        nu: &DVector<f64>,
        dynamics: Dynamics,
        data: &mut UrdfData,
        out: &mut Terms<Dynamic>,
    ) -> Result<()> {
        self.fill_terms_at(None, q1, nu, dynamics, data, out)
    }

    /// [`UrdfPlant::fill_terms`] at the full position `at` where it is given,
    /// in place of the completion of `q1`.
    fn fill_terms_at(
        &self,
        at: Option<&DVector<f64>>,
        q1: &DVector<f64>,
        nu: &DVector<f64>,
        dynamics: Dynamics,
        data: &mut UrdfData,
        out: &mut Terms<Dynamic>,
    ) -> Result<()> {
        // A state the loop has driven to infinity is its divergence, not a
        // bad input of the user's: say so before the model refuses it.
        finite_or_diverged(
            f64::NAN,
            &[("position", q1.as_slice()), ("velocity", nu.as_slice())],
        )?;
        let UrdfData { scratch, warm } = data;
        let Scratch {
            ws,
            j1,
            j2,
            x,
            jdot,
            jdot_w,
            elimination,
            column,
        } = scratch;
        match at {
            Some(q) => out.q.copy_from(q),
            None => self.complete(q1.as_slice(), ws, warm, &mut out.q)?,
        }
        // One pass of the whole model at q, then one at q' = L nu.
        self.model.evaluate_position(out.q.as_slice(), ws)?;
        let p = *ws.tip_position();
        self.surface
            .jacobian_into(&p, ws.tip_jacobian(), &mut out.j);
        for (b, &k) in self.independent.iter().enumerate() {
            j1.set_column(b, &out.j.column(k));
        }
        for (b, &k) in self.dependent.iter().enumerate() {
            j2.set_column(b, &out.j.column(k));
        }
        let singular = Error::Singular {
            matrix: DEPENDENT_SINGULAR,
            t: f64::NAN,
        };
        if !solve_columns(j2, j1, elimination, column, x) {
            return Err(singular);
        }
        warm.set_slope(q1.as_slice(), |a, b| -x[(a, b)]);
        self.reduction_into(x, &mut out.w, true);
        out.qdot.gemv(1.0, &out.w, nu, 0.0);
        // D, C, G and the rate of the tip's Jacobian at (q, q')
        match dynamics {
            Dynamics::Full => self.model.evaluate_velocity(out.qdot.as_slice(), ws)?,
            Dynamics::Bias => self.model.evaluate_velocity_bias(out.qdot.as_slice(), ws)?,
        }
        let pv: Vector3<f64> = ws.tip_jacobian() * &out.qdot;
        self.surface
            .jacobian_rate_into(&p, &pv, ws.tip_jacobian(), ws.tip_jacobian_rate(), jdot);
        jdot_w.gemm(1.0, jdot, &out.w, 0.0);
        if !solve_columns(j2, jdot_w, elimination, column, x) {
            return Err(singular);
        }
        self.reduction_into(x, &mut out.w_dot, false);
        out.d.copy_from(ws.inertia());
        match dynamics {
            Dynamics::Full => {
                out.c.copy_from(ws.coriolis());
                out.g.copy_from(ws.gravity_torque());
            }
            Dynamics::Bias => {
                out.c.fill(0.0);
                out.g.copy_from(ws.bias());
            }
        }
        out.b.fill_with_identity();
        out.y.copy_from(q1);
        out.nu.copy_from(nu);
        Ok(())
    }

    /// `[I; -x]` spread over the joints (`identity`: `L` from `x = J2^{-1}
    /// J1`) or `[0; -x]` (`L'` from `x = J2^{-1} J' L`), into `w`.
    fn reduction_into(&self, x: &DMatrix<f64>, w: &mut DMatrix<f64>, identity: bool) {
        w.fill(0.0);
        if identity {
            for (i, &k) in self.independent.iter().enumerate() {
                w[(k, i)] = 1.0;
            }
        }
        for c in 0..w.ncols() {
            for (a, &k) in self.dependent.iter().enumerate() {
                w[(k, c)] = -x[(a, c)];
            }
        }
    }

    /// The full `q` of the tracked joints `q1`, into `q`: `q2` by Newton on
    /// `h = 0` from the last solution, on the tip's kinematics alone.
    fn complete(
        &self,
        q1: &[f64],
        ws: &mut RigidBodyData,
        warm: &mut WarmStart,
        q: &mut DVector<f64>,
    ) -> Result<()> {
        let l = self.dependent.len();
        for (i, &k) in self.independent.iter().enumerate() {
            q[k] = q1[i];
        }
        let (mut q2, mut step) = ([0.0; 3], [0.0; 3]);
        self.completion
            .solve_into(warm, q1, &mut q2[..l], &mut step[..l], |q2, step| {
                for (a, &k) in self.dependent.iter().enumerate() {
                    q[k] = q2[a];
                }
                self.model.tip_jacobian(q.as_slice(), ws)?;
                self.newton_step(ws, step)
            })
            .map_err(|e| match e {
                Error::Singular { .. } => Error::Singular {
                    matrix: DEPENDENT_SINGULAR,
                    t: f64::NAN,
                },
                other => other,
            })?;
        for (a, &k) in self.dependent.iter().enumerate() {
            q[k] = q2[a];
        }
        Ok(())
    }

    /// The Newton step `J2^{-1} h` at the tip kinematics in `ws` (`J2` the
    /// surface's Jacobian on the dependent joints), into `step`.
    fn newton_step(&self, ws: &RigidBodyData, step: &mut [f64]) -> Result<()> {
        let p = *ws.tip_position();
        let jp = ws.tip_jacobian();
        let mut h = [0.0; 3];
        self.surface.h(&p, &mut h[..step.len()]);
        let column = |b: usize| {
            self.surface
                .column(&p, &jp.column(self.dependent[b]).into_owned())
        };
        let x = match step.len() {
            1 => solve(&Matrix1::new(column(0)[0]), &Vector1::new(h[0])).map(|x| [x[0], 0.0, 0.0]),
            3 => {
                let cols = [column(0), column(1), column(2)];
                solve(&Matrix3::from_fn(|a, b| cols[b][a]), &Vector3::from(h)).map(|x| x.into())
            }
            l => unreachable!("a surface of {l} constraints"),
        };
        let x = x.ok_or(Error::Singular {
            matrix: DEPENDENT_SINGULAR,
            t: f64::NAN,
        })?;
        step.copy_from_slice(&x[..step.len()]);
        Ok(())
    }
}

impl Plant<Dynamic> for UrdfPlant {
    const KIND: ConstraintKind = ConstraintKind::Holonomic;

    fn dims(&self) -> Dynamic {
        self.dims
    }

    fn joint_limits(&self) -> &[JointLimit] {
        &self.limits
    }

    type Precomputed = ();

    type Data = UrdfData;

    fn data(&self) -> UrdfData {
        UrdfData {
            scratch: Scratch::new(self.model.data(), self.model.nq(), self.dependent.len()),
            warm: (self.completion.warm_start())
                .with_slope_room(self.model.nq() - self.dependent.len()),
        }
    }

    /// A fresh evaluation writes the scratch before it reads it: only the
    /// warm start is carried.
    fn carry(&self, from: &UrdfData, to: &mut UrdfData) {
        to.warm.clone_from(&from.warm);
    }

    /// `C` is the costly term, and the closed loop reads it only through `C
    /// q'` (the motion (1), computed torque's model term): every evaluation
    /// but a fresh one writes `C = 0` with the Newton-Euler bias `C q' + G`
    /// in `G`, and a fresh one (a caller who may read the matrix) both.
    fn evaluate_into(
        &self,
        base: Base<'_, ()>,
        q1: &DVector<f64>,
        nu: &DVector<f64>,
        data: &mut UrdfData,
        out: &mut Terms<Dynamic>,
    ) -> Result<()> {
        let dynamics = match base {
            Base::Fresh => Dynamics::Full,
            Base::At(_) | Base::Near(_) | Base::Motion(_) => Dynamics::Bias,
        };
        // A buffer of another robot's sizes (or a first use) is given them.
        let (n, r, l) = (
            self.model.nq(),
            self.independent.len(),
            self.dependent.len(),
        );
        if out.d.shape() != (n, n) || out.j.shape() != (l, n) || out.w.shape() != (n, r) {
            *out = Terms::zeros(&self.dims);
        }
        self.fill_terms(q1, nu, dynamics, data, out)
    }

    /// At `q` itself: `W` from `J(q)`, `D`, `C`, `G` there.
    fn evaluate_measured_into(
        &self,
        q: &DVector<f64>,
        q1: &DVector<f64>,
        nu: &DVector<f64>,
        data: &mut UrdfData,
        out: &mut Terms<Dynamic>,
    ) -> Result<()> {
        let (n, r, l) = (
            self.model.nq(),
            self.independent.len(),
            self.dependent.len(),
        );
        if out.d.shape() != (n, n) || out.j.shape() != (l, n) || out.w.shape() != (n, r) {
            *out = Terms::zeros(&self.dims);
        }
        self.fill_terms_at(Some(q), q1, nu, Dynamics::Full, data, out)
    }

    /// Every joint is driven: `B = I`, and `B tau` is `tau` itself.
    fn input_force_into(&self, _: &Terms<Dynamic>, tau: &DVector<f64>, out: &mut DVector<f64>) {
        out.copy_from(tau);
    }

    /// By Newton-Euler with two velocities at the terms' `(q, q')`: no
    /// matrix, and `terms.c` is not read (it is zero but after a fresh
    /// evaluation).
    fn coriolis_product_into(
        &self,
        terms: &Terms<Dynamic>,
        x: &DVector<f64>,
        data: &mut UrdfData,
        out: &mut DVector<f64>,
    ) -> Result<()> {
        let (q, qdot) = (terms.q.as_slice(), terms.qdot.as_slice());
        let ws = &mut data.scratch.ws;
        out.copy_from(self.model.coriolis_product(q, qdot, x.as_slice(), ws)?);
        Ok(())
    }

    fn measure(&self, q: &DVector<f64>, qdot: &DVector<f64>) -> Result<ReducedState<Dynamic>> {
        let pick = |v: &DVector<f64>| {
            DVector::from_iterator(
                self.independent.len(),
                self.independent.iter().map(|&k| v[k]),
            )
        };
        Ok((pick(q), pick(qdot)))
    }

    fn reduce(&self, q: &DVector<f64>, qdot: &DVector<f64>) -> Result<ReducedState<Dynamic>> {
        self.check_on_surface(q.as_slice())?;
        let (q1, nu) = self.measure(q, qdot)?;
        let terms = self
            .evaluate(&q1, &nu)
            .map_err(|e| Error::config("plant.q0", e.to_string()))?;
        let slip = (&terms.j * qdot).amax();
        if !(slip <= INITIAL_STATE_TOL * (1.0 + qdot.amax())) {
            return Err(Error::config(
                "plant.qdot0",
                format!("moves the tip off the surface: J q0' = {}", Num(slip)),
            ));
        }
        Ok((q1, nu))
    }

    /// The tracked joints' limits from the file: the position state is `q1`
    /// and the reduced velocity `q1'`.
    fn state_limits(&self) -> StateLimits {
        let limits = self.model.joint_limits();
        StateLimits {
            position: self
                .independent
                .iter()
                .map(|&k| limits[k].position)
                .collect(),
            velocity: self
                .independent
                .iter()
                .map(|&k| limits[k].velocity)
                .collect(),
        }
    }

    /// The surface's `h` at the tip of `q` (m; `|p - c| - r` for a sphere,
    /// the components of `p - position` for a point).
    fn constraint_value_into(
        &self,
        q: &DVector<f64>,
        _terms: &Terms<Dynamic>,
        data: &mut UrdfData,
        out: &mut DVector<f64>,
    ) -> Result<()> {
        let p = *self
            .model
            .tip_position(q.as_slice(), &mut data.scratch.ws)?;
        self.surface.h(&p, out.as_mut_slice());
        Ok(())
    }

    fn residual(&self, terms: &Terms<Dynamic>, data: &mut UrdfData) -> Result<f64> {
        let p = *self
            .model
            .tip_position(terms.q.as_slice(), &mut data.scratch.ws)?;
        let l = self.dependent.len();
        let (mut h, mut jq) = ([0.0; 3], Vector3::zeros());
        self.surface.h(&p, &mut h[..l]);
        for a in 0..l {
            jq[a] = terms.j.row(a).tr_dot(&terms.qdot);
        }
        let hmax = h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        Ok(hmax + jq.norm())
    }
}

/// The surface of a URDF plant's table, tagged by `kind` (`plane` where not
/// given).
#[derive(Clone, Debug, serde::Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SurfaceTable {
    /// `normal . p = offset`; `lambda` is the normal force (N).
    Plane {
        /// The normal (normalized here). Default [0, 0, 1].
        #[serde(default = "up")]
        normal: Vec<f64>,
        /// Offset along the unit normal (m). Default 0.
        #[serde(default)]
        offset: f64,
    },
    /// `|p - center| = radius`; `lambda` is the radial force (N).
    Sphere {
        /// Centre (m).
        center: Vec<f64>,
        /// Radius (m).
        radius: f64,
    },
    /// `p = position`; `lambda` is the force on the tip (N, three entries).
    Point {
        /// The point held (m).
        position: Vec<f64>,
    },
}

/// The visitor of a joint table, and of a list in the order of `q` where
/// `list` is set: what the value is told it should be is `expecting`.
struct JointsVisitor {
    expecting: &'static str,
    list: bool,
}

impl<'de> serde::de::Visitor<'de> for JointsVisitor {
    type Value = JointValues;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.expecting)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        seq: A,
    ) -> std::result::Result<JointValues, A::Error> {
        match self.list {
            true => Ok(JointValues::List(seq_items(seq)?)),
            // what serde says of a list where a visitor takes none
            false => Err(serde::de::Error::invalid_type(
                serde::de::Unexpected::Seq,
                &self,
            )),
        }
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        map: A,
    ) -> std::result::Result<JointValues, A::Error> {
        Ok(JointValues::Named(map_entries(map)?))
    }
}

/// A table of joint = value (rad or m), by joint name: what a value other
/// than a table is told it should be.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[serde(transparent)]
pub struct JointTable(pub BTreeMap<String, f64>);

impl<'de> serde::Deserialize<'de> for JointTable {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
        let visitor = || JointsVisitor {
            expecting: "a table of joint = angle (rad, or m for a prismatic joint)",
            list: false,
        };
        match de.deserialize_map(visitor())? {
            JointValues::Named(pairs) => Ok(JointTable(pairs.into_iter().collect())),
            JointValues::List(_) => Err(serde::de::Error::invalid_type(
                serde::de::Unexpected::Seq,
                &visitor(),
            )),
        }
    }
}

kind_keys! {
    /// `normal . p = offset`; `lambda` is the normal force (N).
    struct PlaneKeys {
        /// The normal (normalized here). Default [0, 0, 1].
        normal: Vec<f64> = up(),
        /// Offset along the unit normal (m). Default 0.
        offset: f64 = 0.0,
    }
}

kind_keys! {
    /// `|p - center| = radius`; `lambda` is the radial force (N).
    struct SphereKeys {
        /// Centre (m).
        center: Vec<f64>,
        /// Radius (m).
        radius: f64,
    }
}

kind_keys! {
    /// `p = position`; `lambda` is the force on the tip (N, three entries).
    struct PointKeys {
        /// The point held (m).
        position: Vec<f64>,
    }
}

/// The surface's kinds, the first the default.
const SURFACE_KINDS: &[&str] = &["plane", "sphere", "point"];

impl<'de> serde::Deserialize<'de> for SurfaceTable {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> std::result::Result<Self, D::Error> {
        use crate::schema::{kind_table, tagged};
        let (kind, keys) = tagged(de, SURFACE_KINDS, SURFACE_KINDS[0])?;
        Ok(match kind.as_str() {
            "sphere" => {
                let SphereKeys { center, radius } = kind_table(keys)?;
                SurfaceTable::Sphere { center, radius }
            }
            "point" => {
                let PointKeys { position } = kind_table(keys)?;
                SurfaceTable::Point { position }
            }
            _ => {
                let PlaneKeys { normal, offset } = kind_table(keys)?;
                SurfaceTable::Plane { normal, offset }
            }
        })
    }
}

fn up() -> Vec<f64> {
    vec![0.0, 0.0, 1.0]
}

/// The surface of a table that gives none: the plane z = 0.
pub(super) fn default_surface() -> SurfaceTable {
    SurfaceTable::Plane {
        normal: up(),
        offset: 0.0,
    }
}

impl SurfaceTable {
    /// The surface's kinds and each kind's keys, as declared above.
    pub fn schema() -> crate::schema::TaggedSchema {
        let tables = [
            PlaneKeys::table_schema(),
            SphereKeys::table_schema(),
            PointKeys::table_schema(),
        ];
        crate::schema::TaggedSchema::of(SURFACE_KINDS, tables)
    }

    fn build(&self) -> Result<Surface> {
        Ok(match self {
            SurfaceTable::Plane { normal, offset } => {
                let n = vector(U3, normal, "plant.surface.normal")?;
                let Some(normal) = crate::linalg::direction(&n) else {
                    return Err(Error::config("plant.surface.normal", "must not be zero"));
                };
                Surface::Plane {
                    normal,
                    offset: finite(*offset, "plant.surface.offset")?,
                }
            }
            SurfaceTable::Sphere { center, radius } => Surface::Sphere {
                center: vector(U3, center, "plant.surface.center")?,
                radius: crate::validate::positive(*radius, "plant.surface.radius")?,
            },
            SurfaceTable::Point { position } => Surface::Point {
                position: vector(U3, position, "plant.surface.position")?,
            },
        })
    }
}

/// Values of a URDF robot's moving joints (rad or m): a list in the order
/// of `q` (see [`UrdfTable`]), or a table keyed by joint name that names each
/// moving joint once.
#[derive(Clone, Debug, PartialEq)]
pub enum JointValues {
    /// One value per moving joint, in the order of `q`.
    List(Vec<f64>),
    /// `(joint, value)` pairs, as written (a repeated name is kept, to be
    /// refused by [`JointValues::resolve`]).
    Named(Vec<(String, f64)>),
}

impl From<Vec<f64>> for JointValues {
    fn from(v: Vec<f64>) -> Self {
        JointValues::List(v)
    }
}

impl Default for JointValues {
    fn default() -> Self {
        JointValues::List(Vec::new())
    }
}

impl serde::Serialize for JointValues {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            JointValues::List(v) => v.serialize(s),
            JointValues::Named(pairs) => {
                let mut map = s.serialize_map(Some(pairs.len()))?;
                for (k, v) in pairs {
                    map.serialize_entry(k, v)?;
                }
                map.end()
            }
        }
    }
}

impl<'de> serde::Deserialize<'de> for JointValues {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(JointsVisitor {
            expecting: "a list of numbers in the order of q, or a table of joint = number",
            list: true,
        })
    }
}

impl JointValues {
    /// The values over the moving joints `names` (the order of `q`), for the
    /// key `field` (`plant.q0`): a list as it is (its length is checked
    /// where it is used), a table with every moving joint named once. A
    /// name that is no moving joint, a joint named twice and a joint left
    /// out are errors naming `field` and the joint; `locked` (the joints
    /// held fixed) says why a locked joint does not belong.
    pub fn resolve(
        &self,
        names: &[String],
        locked: &BTreeMap<String, f64>,
        field: &str,
    ) -> Result<Vec<f64>> {
        let pairs = match self {
            JointValues::List(v) => {
                // named as a table's entries are, before any evaluation reads them as `q`
                for (i, &x) in v.iter().enumerate() {
                    finite(x, &format!("{field}[{i}]"))?;
                }
                return Ok(v.clone());
            }
            JointValues::Named(pairs) => pairs,
        };
        let mut out = vec![f64::NAN; names.len()];
        let mut given = vec![false; names.len()];
        for (name, x) in pairs {
            let key = format!("{field}.{name}");
            let Some(k) = names.iter().position(|n| n == name) else {
                let why = if locked.contains_key(name) {
                    "is a locked joint (plant.locked holds it); the table gives the moving joints"
                        .to_string()
                } else {
                    "is not a moving joint of the robot".to_string()
                };
                return Err(Error::config(
                    key,
                    format!(
                        "{name:?} {why} (moving joints, in the order of q: {})",
                        names.join(", ")
                    ),
                ));
            };
            if given[k] {
                return Err(Error::config(key, format!("joint {name:?} is given twice")));
            }
            out[k] = finite(*x, &key)?;
            given[k] = true;
        }
        let missing: Vec<&str> = names
            .iter()
            .zip(&given)
            .filter(|(_, g)| !**g)
            .map(|(n, _)| n.as_str())
            .collect();
        if !missing.is_empty() {
            return Err(Error::config(
                field,
                format!(
                    "the table gives no value for joint{} {}; it names each moving joint once",
                    if missing.len() == 1 { "" } else { "s" },
                    missing
                        .iter()
                        .map(|n| format!("{n:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        Ok(out)
    }
}

declared_table! {
    /// A robot read from a URDF file (revolute, continuous, prismatic and
    /// fixed joints; a fixed base) whose tip point is held on a surface:
    /// q is its moving joints (rad or m) in depth-first order from the root
    /// link, a link's child joints in the order of their names (Pinocchio's
    /// order; `joint_names` gives it), the `dependent`
    /// joints q2 follow from the surface, the others q1 are tracked;
    /// `lambda` is the surface's force on the tip in N (the normal force of
    /// a plane, the radial force of a sphere, three components for a point).
    pub struct UrdfTable {
        /// The URDF file: a path (a relative one read relative to the TOML
        /// file it is written in, or to the working directory where no file
        /// holds the configuration), or
        /// `robot:NAME`, a robot of example-robot-data (docs/robots.md says
        /// where its folder is found).
        pub path: String = String::new(),
        /// The link (or joint) whose frame carries the tip point.
        pub tip: String = String::new(),
        /// The tip point in the tip frame (m). Default [0, 0, 0].
        pub point: Vec<f64> = vec![0.0, 0.0, 0.0],
        /// Gravity in the base frame (m/s^2). Default [0, 0, -9.81].
        pub gravity: Vec<f64> = vec![0.0, 0.0, -9.81],
        /// The joints the surface solves for (as many as it has constraints),
        /// by name. Default empty: at q0, the joints that move the tip most
        /// across the surface.
        pub dependent: Vec<String> = Vec::new(),
        /// Joints held fixed, by name, at their values (rad or m), such as a
        /// gripper's fingers. Default none.
        pub locked: JointTable = JointTable::default(),
        /// The surface: `kind = "plane"` (`normal`, `offset`), `"sphere"`
        /// (`center`, `radius`) or `"point"` (`position`). Default the plane z = 0.
        pub surface: SurfaceTable = SurfaceTable::Plane { normal: up(), offset: 0.0 },
        /// A point mass (kg) at the tip point, carried with the tip frame: a
        /// payload the tool holds. Default 0.
        pub payload: f64 = 0.0,
        /// Every link's mass scaled by this (> 0; the payload not): a robot
        /// heavier or lighter than its file, or a controller's nominal model
        /// (`controller.model.mass_scale`). Default 1.
        pub mass_scale: f64 = 1.0,
        /// Every link's rotational inertia about its centre of mass scaled
        /// by this (> 0). Default 1.
        pub inertia_scale: f64 = 1.0,
        /// The base: `kind = "fixed"` (the root link does not move) or
        /// `"differential-drive"` (`left`, `right`, `radius`, `track`: q
        /// starts with the planar base x, y, theta (m, m, rad), the root link
        /// rolls on two wheels; with a `tip` the tip holds the surface while
        /// the base rolls, else the robot holds none;
        /// docs/guide/wheeled-base.md). Default fixed.
        pub base: BaseTable = BaseTable::Fixed,
        /// Initial joint values (rad or m), the tip on the surface: a list
        /// over the moving joints in the order of q, or a table of joint = value
        /// naming each moving joint once.
        pub q0: JointValues = JointValues::default(),
        /// Initial joint velocities (rad/s or m/s), the tip on the surface: a
        /// list in the order of q, or a table of joint = value.
        pub qdot0: JointValues = JointValues::default(),
    }
}

impl UrdfTable {
    /// The robot's model: the URDF file read with the table's tip, point,
    /// gravity, locked joints and payload, behind the planar base where the
    /// base moves.
    pub fn model(&self) -> Result<Model> {
        Ok(self.model_and_description()?.0)
    }

    /// [`UrdfTable::model`] and the file's description it is built from
    /// (with the planar root where the base moves). With a moving base the
    /// tip defaults to the root link.
    pub fn model_and_description(&self) -> Result<(Model, Description)> {
        if self.path.is_empty() {
            return Err(Error::config("plant.path", "names no URDF file"));
        }
        if self.tip.is_empty() && !self.base.moves() {
            return Err(Error::config("plant.tip", "names no link"));
        }
        let path = crate::robots::resolve(&self.path, &[])
            .map_err(|why| Error::config("plant.path", why))?;
        let in_plant = |e: Error| match e {
            Error::Config { field, message } if !field.starts_with("plant.") => {
                Error::config(format!("plant.{field}"), message)
            }
            other => other,
        };
        let mut description =
            crate::rigid_body::urdf_reader::read_file(std::path::Path::new(&path))
                .map_err(in_plant)?;
        let tip = if self.tip.is_empty() {
            description.links()[description.root()].name.clone()
        } else {
            self.tip.clone()
        };
        if self.base.moves() {
            description = description.with_planar_root().map_err(in_plant)?;
        }
        let mass_scale = crate::validate::positive(self.mass_scale, "plant.mass_scale")?;
        let inertia_scale = crate::validate::positive(self.inertia_scale, "plant.inertia_scale")?;
        if mass_scale != 1.0 || inertia_scale != 1.0 {
            description.scale_links(mass_scale, inertia_scale);
        }
        let options = Options {
            tip,
            point: vector(U3, &self.point, "plant.point")?.into(),
            gravity: vector(U3, &self.gravity, "plant.gravity")?.into(),
            locked: self.locked.0.iter().map(|(k, v)| (k.clone(), *v)).collect(),
            payload: self.payload,
        };
        let model = Model::new(&description, &options).map_err(in_plant)?;
        Ok((model, description))
    }

    /// What is physically wrong in the moving links of this table's file
    /// (one line each, naming the link and the values; see
    /// [`Model::notes`]), with its `locked` joints held; empty for a sound
    /// file, or one that fails to load (building the plant says why).
    pub fn notes(&self) -> Vec<String> {
        let notes = || {
            let path = crate::robots::resolve(&self.path, &[]).ok()?;
            let d = crate::rigid_body::urdf_reader::read_file(std::path::Path::new(&path)).ok()?;
            let mut options = Options::new(d.links()[d.root()].name.clone());
            options.locked = self.locked.0.iter().map(|(k, v)| (k.clone(), *v)).collect();
            Model::new(&d, &options).ok().map(|m| m.notes().to_vec())
        };
        notes().unwrap_or_default()
    }

    /// The initial state `(q0, q0')` over the moving joints `names` (the
    /// order of `q`), read from a list or a table by joint name.
    pub fn start(&self, names: &[String]) -> Result<(Vec<f64>, Vec<f64>)> {
        Ok((
            self.q0.resolve(names, &self.locked.0, "plant.q0")?,
            self.qdot0.resolve(names, &self.locked.0, "plant.qdot0")?,
        ))
    }

    /// The plant this table describes and its initial state `(q0, q0')` (not
    /// yet checked there). For a moving base with a tip, the robot's tip on
    /// its surface with the base's `x, y, theta` among the tracked
    /// coordinates: the holonomic part of the mixed plant.
    pub fn plant_and_start(&self) -> Result<(UrdfPlant, Vec<f64>, Vec<f64>)> {
        if self.base.moves() && self.tip.is_empty() {
            return Err(Error::config(
                "plant.base",
                "a robot on a differential-drive base holds a surface with its tip, and plant.tip names none: it has no tracked and dependent joints",
            ));
        }
        let model = self.model()?;
        let surface = self.surface.build()?;
        let (n, l) = (model.nq(), surface.count());
        // Where the locked joints leave too few to move, they are what to change.
        if n <= l && !self.locked.0.is_empty() {
            return Err(Error::config(
                "plant.locked",
                format!(
                    "holds {} joints and leaves the robot {n} moving joints; holding its tip \
                     on the surface takes {l}, and leaves none to move",
                    self.locked.0.len()
                ),
            ));
        }
        let (q0, qdot0) = self.start(model.joint_names())?;
        let plant = UrdfPlant::new(model, surface, &self.dependent, &q0)?;
        Ok((plant, q0, qdot0))
    }

    /// The plant this table describes, at `q0` (not yet checked there).
    pub fn plant(&self) -> Result<UrdfPlant> {
        Ok(self.plant_and_start()?.0)
    }
}

impl UrdfTable {
    /// The build of a table whose base is fixed: the robot's tip on its surface.
    pub(super) fn build_fixed<A: Assembler>(&self, assembler: A) -> Result<A::Output> {
        let (plant, q0, qdot0) = self.plant_and_start()?;
        plant.check_on_surface(&q0)?;
        self.check_dynamics(&plant, &q0)?;
        assembler.assemble(plant, &q0, &qdot0)
    }

    /// The wheeled plant this table describes (its base moves) and its
    /// initial state `(q0, q0')` over `x, y, theta` and the moving joints.
    pub fn wheeled_plant_and_start(&self) -> Result<(WheeledPlant, Vec<f64>, Vec<f64>)> {
        if self.surface != default_surface() {
            return Err(Error::config(
                "plant.surface",
                "a robot on a differential-drive base holds a surface with its tip: name plant.tip (or leave plant.surface out for the base alone)",
            ));
        }
        let (model, description) = self.model_and_description()?;
        let locked: Vec<String> = self.locked.0.keys().cloned().collect();
        let drive = DifferentialDrive::new(&model, &description, &locked, &self.base)?;
        let (q0, qdot0) = self.start(model.joint_names())?;
        Ok((WheeledPlant::new(model, drive), q0, qdot0))
    }
}

impl UrdfTable {
    /// [`super::check_plant`] at `q0`, its errors (on `D`, `B` or `L`, which
    /// the robot's file and the payload give, not a key) put on the key at
    /// fault: `plant.payload` where the robot passes without it, else
    /// `plant.path`, the file's inertias and axes.
    fn check_dynamics(&self, plant: &UrdfPlant, q0: &[f64]) -> Result<()> {
        let check = |plant: &UrdfPlant| -> Result<()> {
            let q = DVector::from_column_slice(q0);
            let pos = plant.measure(&q, &DVector::zeros(q0.len()))?.0;
            super::check_plant(plant, &pos, &DVector::zeros(plant.independent.len()))
        };
        let (field, message) = match check(plant) {
            Err(Error::Config { field, message })
                if ["plant.D", "plant.B", "plant.L"].contains(&field.as_str()) =>
            {
                (field, message)
            }
            other => return other,
        };
        let what = if field == "plant.D" {
            format!("D is {message}")
        } else {
            message
        };
        if self.payload > 0.0 {
            let light = UrdfTable {
                payload: 0.0,
                ..self.clone()
            };
            let passes = light
                .plant_and_start()
                .is_ok_and(|(p, q, _)| p.check_on_surface(&q).is_ok() && check(&p).is_ok());
            if passes {
                return Err(Error::config(
                    "plant.payload",
                    format!(
                        "{} kg: with it, {what}; without it, the robot passes: the payload's \
                         inertia swamps the robot's beyond double precision",
                        Num(self.payload)
                    ),
                ));
            }
        }
        Err(Error::config(
            "plant.path",
            format!("the robot's dynamics from the file: {what}"),
        ))
    }
}
