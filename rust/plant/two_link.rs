//! The paper's two-link planar arm (section V-A), and the arm with its end
//! effector held on a circle centred on the first joint.

use super::registry::{Assembler, PlantTable};
use super::{Base, ConstraintKind, MotionWorkspace, Plant, Terms, INITIAL_STATE_TOL};
use crate::dims::{Dims, Fixed};
use crate::error::{Error, Num, Result};
use crate::schema::declared_table;
use crate::sincos::Angle;
use crate::validate::{finite, positive};
use nalgebra::{Matrix1x2, Matrix2, SMatrix, Vector1, Vector2};

/// A two-link planar arm moving in a vertical plane, joint angles `q1`
/// (from the horizontal) and `q2` (relative), point masses at the link ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLink {
    /// Mass of link 1 (kg); paper: 1.
    pub m1: f64,
    /// Mass of link 2 (kg); paper: 2.
    pub m2: f64,
    /// Length of link 1 (m); paper: 1.
    pub l1: f64,
    /// Length of link 2 (m); paper: 1.
    pub l2: f64,
    /// Gravitational acceleration (m/s^2); paper: 9.8.
    pub g: f64,
}

impl TwoLink {
    /// The paper's arm (section V-A): `m1 = 1`, `m2 = 2`, `l1 = l2 = 1`, `g = 9.8`.
    pub fn paper() -> Self {
        TwoLink {
            m1: 1.0,
            m2: 2.0,
            l1: 1.0,
            l2: 1.0,
            g: 9.8,
        }
    }

    /// `D(q)`, `C(q, q')` and `G(q)` of section V-A, with the full
    /// `D12 = m2 l2^2 + m2 l1 l2 cos q2` (docs/errata.md, erratum 10).
    pub fn dynamics(
        &self,
        q: &Vector2<f64>,
        qdot: &Vector2<f64>,
    ) -> (Matrix2<f64>, Matrix2<f64>, Vector2<f64>) {
        let sc1 = crate::sincos::sin_cos(q[0]);
        let (s2, c2) = crate::sincos::sin_cos(q[1]);
        (
            self.inertia(c2),
            self.coriolis(s2, qdot),
            self.gravity(sc1, (s2, c2)),
        )
    }

    /// `D(q)`, which depends on `q2` alone, from `cos q2`.
    #[inline(always)]
    pub fn inertia(&self, c2: f64) -> Matrix2<f64> {
        let TwoLink { m1, m2, l1, l2, .. } = *self;
        let d11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
        let d12 = m2 * l2 * l2 + m2 * l1 * l2 * c2;
        let d22 = m2 * l2 * l2;
        Matrix2::new(d11, d12, d12, d22)
    }

    /// `C(q, q')` from `sin q2`.
    #[inline(always)]
    pub fn coriolis(&self, s2: f64, qdot: &Vector2<f64>) -> Matrix2<f64> {
        coriolis_scaled(self.coriolis_scale(s2), qdot)
    }

    /// `m2 l1 l2 sin q2` (kg m^2), the scale of `C(q, q')`.
    #[inline(always)]
    fn coriolis_scale(&self, s2: f64) -> f64 {
        self.m2 * self.l1 * self.l2 * s2
    }

    /// `G(q)` from `(sin q1, cos q1)` and `(sin q2, cos q2)`.
    #[inline(always)]
    pub fn gravity(&self, (s1, c1): (f64, f64), (s2, c2): (f64, f64)) -> Vector2<f64> {
        let (w1, w2) = self.gravity_weights();
        let c12 = c1 * c2 - s1 * s2;
        Vector2::new(w1 * c1 + w2 * c12, w2 * c12)
    }

    /// `((m1 + m2) l1 g, m2 l2 g)` (N m): `G` is these times cosines.
    #[inline(always)]
    fn gravity_weights(&self) -> (f64, f64) {
        let TwoLink { m1, m2, l1, l2, g } = *self;
        ((m1 + m2) * l1 * g, m2 * l2 * g)
    }
}

/// `C(q, q')` from its scale `h = m2 l1 l2 sin q2`.
#[inline(always)]
fn coriolis_scaled(h: f64, qdot: &Vector2<f64>) -> Matrix2<f64> {
    Matrix2::new(-h * qdot[1], -h * (qdot[0] + qdot[1]), h * qdot[0], 0.0)
}

/// The two-link arm with its end effector on the circle of radius `r` about
/// the first joint: `h(q) = l1^2 + l2^2 + 2 l1 l2 cos q2 - r^2 = 0`, so `q2`
/// is the constant `q2*` and the reduced coordinate is `q1`.
///
/// Everything else is computed from the arm and `r` in [`TwoLinkCircle::new`],
/// so both are read through getters: changing one would leave the rest stale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkCircle {
    arm: TwoLink,
    r: f64,
    q2_star: f64,
    /// `(sin q2*, cos q2*)`, computed once.
    sc2: (f64, f64),
    /// `D(q2*)` and `J`, constant on the circle: computed once.
    d: Matrix2<f64>,
    j: Matrix1x2<f64>,
    /// `1 / D11(q2*)`, `D21 / D11` and `1 / J2`: the closed form of (1)
    /// multiplies by them, which keeps its divisions off the chain of RK4
    /// stages (each stage waits for the last one's `q1''`).
    inv_d11: f64,
    d21_d11: f64,
    inv_j2: f64,
    /// The arm's `C` scale at `q2*`, which the terms of every stage would
    /// otherwise multiply out again.
    h_star: f64,
    /// `(a, b, c)` with `G(q1, q2*) = (a cos q1 - b sin q1, c cos q1 - b sin q1)`:
    /// `G` with `q2*` folded into `cos(q1 + q2*)` by the angle-sum formula
    /// (`a = w1 + w2 cos q2*`, `b = w2 sin q2*`, `c = w2 cos q2*` for the
    /// weights `(w1, w2)` of [`TwoLink::gravity`]). One product and one
    /// difference from `(sin q1, cos q1)` rather than two of each, on the
    /// chain of RK4 stages; the same `G` to rounding.
    gravity_at_q2: (f64, f64, f64),
}

impl TwoLinkCircle {
    /// The constrained arm; the elbow branch (sign of `q2*`) is `elbow`
    /// (+1 or -1). Fails when no configuration reaches the circle or the
    /// constraint is degenerate there (`sin q2* = 0`, `J = 0`).
    pub fn new(arm: TwoLink, r: f64, elbow: f64) -> Result<Self> {
        let cos_q2 = (r * r - arm.l1 * arm.l1 - arm.l2 * arm.l2) / (2.0 * arm.l1 * arm.l2);
        if !(cos_q2.abs() < 1.0) {
            // the same quotient scaled, for the message, where its squares overflow
            let shown = if cos_q2.is_finite() {
                cos_q2
            } else {
                0.5 * (r / arm.l1 * (r / arm.l2) - arm.l1 / arm.l2 - arm.l2 / arm.l1)
            };
            return Err(Error::config(
                "plant.r",
                format!(
                    "{}: the circle is out of reach or at full stretch (cos q2* = {}); the constraint needs |l1 - l2| < r < l1 + l2 (l1 = {}, l2 = {})", Num(r), Num(shown), Num(arm.l1), Num(arm.l2)
                ),
            ));
        }
        let q2_star = elbow.signum() * cos_q2.acos();
        let sc2 = q2_star.sin_cos();
        let d = arm.inertia(sc2.1);
        let j2 = -2.0 * arm.l1 * arm.l2 * sc2.0;
        Ok(TwoLinkCircle {
            arm,
            r,
            q2_star,
            sc2,
            d,
            j: Matrix1x2::new(0.0, j2),
            inv_d11: 1.0 / d[(0, 0)],
            d21_d11: d[(1, 0)] / d[(0, 0)],
            inv_j2: 1.0 / j2,
            h_star: arm.coriolis_scale(sc2.0),
            gravity_at_q2: {
                let (w1, w2) = arm.gravity_weights();
                (w1 + w2 * sc2.1, w2 * sc2.0, w2 * sc2.1)
            },
        })
    }

    /// The paper's arm on the paper's circle, `r = sqrt(2)`, elbow branch
    /// `+1` (`q2* = pi/2`).
    pub fn paper() -> Self {
        TwoLinkCircle::new(TwoLink::paper(), std::f64::consts::SQRT_2, 1.0)
            .expect("the paper's circle is within reach")
    }

    /// The arm.
    pub fn arm(&self) -> &TwoLink {
        &self.arm
    }

    /// Radius of the circle (m); paper: sqrt(2).
    pub fn r(&self) -> f64 {
        self.r
    }

    /// The constant elbow angle `q2*` (rad) the circle imposes.
    pub fn q2_star(&self) -> f64 {
        self.q2_star
    }

    /// `h(q)` (m^2).
    pub fn h(&self, q: &Vector2<f64>) -> f64 {
        let TwoLink { l1, l2, .. } = self.arm;
        let c2 = if q[1] == self.q2_star {
            self.sc2.1
        } else {
            q[1].cos()
        };
        l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2 - self.r * self.r
    }

    /// The terms at `q1 = pos`, `q1' = nu`, from `(sin q1, cos q1)`.
    #[inline(always)]
    fn terms(
        &self,
        sc1: (f64, f64),
        pos: &Vector1<f64>,
        nu: &Vector1<f64>,
    ) -> Terms<Fixed<2, 2, 1, 1, 1>> {
        let q = Vector2::new(pos[0], self.q2_star);
        let qdot = Vector2::new(nu[0], 0.0);
        Terms {
            q,
            qdot,
            d: self.d,
            c: coriolis_scaled(self.h_star, &qdot),
            g: {
                let ((s1, c1), (a, b, c)) = (sc1, self.gravity_at_q2);
                Vector2::new(a * c1 - b * s1, c * c1 - b * s1)
            },
            b: Matrix2::identity(),
            j: self.j,
            w: SMatrix::<f64, 2, 1>::new(1.0, 0.0),
            w_dot: SMatrix::<f64, 2, 1>::zeros(),
            y: *pos,
            nu: *nu,
        }
    }
}

impl Plant<Fixed<2, 2, 1, 1, 1>> for TwoLinkCircle {
    const KIND: ConstraintKind = ConstraintKind::Holonomic;

    fn dims(&self) -> Fixed<2, 2, 1, 1, 1> {
        Dims::fixed()
    }

    /// `q1` with its sine and cosine.
    type Precomputed = Angle;

    #[inline(always)]
    fn precompute(&self, pos: &Vector1<f64>) -> Angle {
        Angle::new(pos[0])
    }

    type Data = ();

    fn data(&self) {}

    #[inline(always)]
    fn evaluate_into(
        &self,
        base: Base<'_, Angle>,
        pos: &Vector1<f64>,
        nu: &Vector1<f64>,
        _: &mut (),
        out: &mut Terms<Fixed<2, 2, 1, 1, 1>>,
    ) -> Result<()> {
        let terms = self.terms(base.sin_cos(pos[0]), pos, nu);
        if let Base::Motion(_) = base {
            // The motion (constrained_motion_into, which keeps its own
            // constant D and J) reads G, and its force, where one is asked,
            // C's one entry that multiplies q1' and nu: nothing else is
            // written.
            out.c[(1, 0)] = terms.c[(1, 0)];
            out.g = terms.g;
            out.nu = terms.nu;
        } else {
            *out = terms;
        }
        Ok(())
    }

    /// At `q` itself: `D`, `C`, `G`, `J` at its elbow angle, `W = (1, 0)`
    /// and `W' = 0` (the circle's `J` has no first column at any `q2`).
    fn evaluate_measured_into(
        &self,
        q: &Vector2<f64>,
        pos: &Vector1<f64>,
        nu: &Vector1<f64>,
        _: &mut (),
        out: &mut Terms<Fixed<2, 2, 1, 1, 1>>,
    ) -> Result<()> {
        *out = self.terms(Base::<Angle>::Fresh.sin_cos(pos[0]), pos, nu);
        let qdot = Vector2::new(nu[0], 0.0);
        let (d, c, g) = self.arm.dynamics(q, &qdot);
        out.q = *q;
        out.d = d;
        out.c = c;
        out.g = g;
        out.j = Matrix1x2::new(0.0, -2.0 * self.arm.l1 * self.arm.l2 * q[1].sin());
        Ok(())
    }

    /// With `W = (1, 0)`, `W' = 0` and `J = (0, j2)` the first row of (1)
    /// gives `q1''` alone and the second then `lambda`; `terms` must come
    /// from this plant (its `D` and `J` are the constants kept here).
    #[inline(always)]
    fn constrained_motion_into(
        &self,
        terms: &Terms<Fixed<2, 2, 1, 1, 1>>,
        f: &Vector2<f64>,
        feed: &Vector1<f64>,
        _: &mut MotionWorkspace<Fixed<2, 2, 1, 1, 1>>,
        nu_dot: &mut Vector1<f64>,
        lambda: Option<&mut Vector1<f64>>,
    ) -> bool {
        // C q' = (0, h q1'^2): with q2' = 0 the first row of C q' vanishes
        // exactly (its entries are multiples of q2').
        let (c, g, nu) = (&terms.c, &terms.g, terms.nu[0]);
        let b0 = f[0] - g[0];
        nu_dot[0] = b0 * self.inv_d11;
        if let Some(lambda) = lambda {
            let b1 = f[1] - c[(1, 0)] * nu - g[1];
            // lambda from b0 directly rather than from q1'', so that the two
            // products run side by side.
            let x = (self.d21_d11 * b0 - b1) * self.inv_j2;
            // A held torque's feed is 1 (the sensor's reading and the sampled
            // substeps): the same number without a division.
            lambda[0] = if feed[0] == 1.0 { x } else { x / feed[0] };
        }
        true
    }

    /// `B = I`.
    #[inline(always)]
    fn input_force_into(
        &self,
        _terms: &Terms<Fixed<2, 2, 1, 1, 1>>,
        tau: &Vector2<f64>,
        out: &mut Vector2<f64>,
    ) {
        *out = *tau;
    }

    fn measure(
        &self,
        q: &Vector2<f64>,
        qdot: &Vector2<f64>,
    ) -> Result<(Vector1<f64>, Vector1<f64>)> {
        Ok((Vector1::new(q[0]), Vector1::new(qdot[0])))
    }

    fn reduce(
        &self,
        q: &Vector2<f64>,
        qdot: &Vector2<f64>,
    ) -> Result<(Vector1<f64>, Vector1<f64>)> {
        let h = self.h(q);
        if !(h.abs() <= INITIAL_STATE_TOL) || !((q[1] - self.q2_star).abs() <= INITIAL_STATE_TOL) {
            let why = format!(
                "h(q0) = {h:e}, q2 must be {} (the circle fixes the elbow)",
                Num(self.q2_star)
            );
            return Err(off_the_constraint("plant.q0", q, why));
        }
        if !(qdot[1].abs() <= INITIAL_STATE_TOL) {
            let jq = -2.0 * self.arm.l1 * self.arm.l2 * self.q2_star.sin() * qdot[1];
            let why = format!("J q0' = {jq:e}, q2' must be 0");
            return Err(off_the_constraint("plant.qdot0", qdot, why));
        }
        self.measure(q, qdot)
    }

    /// `h(q) = |p|^2 - r^2` (m^2).
    fn constraint_value_into(
        &self,
        q: &Vector2<f64>,
        _terms: &Terms<Fixed<2, 2, 1, 1, 1>>,
        _: &mut (),
        out: &mut nalgebra::Vector1<f64>,
    ) -> Result<()> {
        out[0] = self.h(q);
        Ok(())
    }

    fn residual(&self, t: &Terms<Fixed<2, 2, 1, 1, 1>>, _: &mut ()) -> Result<f64> {
        Ok(self.h(&t.q).abs() + (t.j * t.qdot).norm())
    }
}

declared_table! {
    /// The paper's two-link arm (section V-A) with its end effector on a
    /// circle of radius `r` about the first joint. The circle fixes the elbow
    /// angle q2; q1 is tracked. Joint angles: `q1` from the horizontal, `q2`
    /// relative to link 1; `p` is the tip's position from the first joint.
    /// Constraint `h(q) = l1^2 + l2^2 + 2 l1 l2 cos q2 - r^2 = |p|^2 - r^2`
    /// (m^2), `J = [0, -2 l1 l2 sin q2]` (m^2/rad; `[0, -2]` on the paper's
    /// circle, where `q2 = pi/2`). `f = J^T lambda` is the constraint's force
    /// on the arm, so `lambda` is in N/m and the force on the tip is `2 lambda
    /// p`, away from the centre for `lambda > 0`: the paper's `lambda_d = 10`
    /// is a radial push of 28.3 N (docs/conventions.md).
    pub struct TwoLinkCircleTable {
        /// Mass of link 1 (kg). Default 1.
        pub m1: f64 = 1.0,
        /// Mass of link 2 (kg). Default 2.
        pub m2: f64 = 2.0,
        /// Length of link 1 (m). Default 1.
        pub l1: f64 = 1.0,
        /// Length of link 2 (m). Default 1.
        pub l2: f64 = 1.0,
        /// Radius of the circle (m). Default sqrt(2), which holds q2 at pi/2.
        pub r: f64 = std::f64::consts::SQRT_2,
        /// Gravitational acceleration (m/s^2). Default 9.8.
        pub g: f64 = 9.8,
        /// Initial joint angles (rad), on the constraint. Default [1, pi/2]
        /// (erratum 1: the paper prints [1, 0], which is off the circle).
        pub q0: Vec<f64> = vec![1.0, std::f64::consts::FRAC_PI_2],
        /// Initial joint velocities (rad/s), on the constraint (q2' = 0). Default 0.
        pub qdot0: Vec<f64> = vec![0.0, 0.0],
    }
}

/// The error of an initial state `plant.q0` or `plant.qdot0`, the pair `v`,
/// off the circle, saying `why`.
#[cold]
fn off_the_constraint(field: &str, v: &Vector2<f64>, why: String) -> Error {
    let at = format!("[{}, {}]", Num(v[0]), Num(v[1]));
    Error::config(field, format!("{at} is off the constraint: {why}"))
}

impl PlantTable for TwoLinkCircleTable {
    const HOLONOMIC: Option<bool> = Some(true);

    fn build<A: Assembler>(&self, assembler: A) -> Result<A::Output> {
        let arm = TwoLink {
            m1: positive(self.m1, "plant.m1")?,
            m2: positive(self.m2, "plant.m2")?,
            l1: positive(self.l1, "plant.l1")?,
            l2: positive(self.l2, "plant.l2")?,
            g: finite(self.g, "plant.g")?,
        };
        positive(self.r, "plant.r")?;
        // the elbow's sign in q0 picks the branch of the circle
        let elbow = self.q0.get(1).copied().unwrap_or(1.0);
        let plant = TwoLinkCircle::new(arm, self.r, if elbow < 0.0 { -1.0 } else { 1.0 })?;
        assembler.assemble(plant, &self.q0, &self.qdot0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_fixes_elbow_at_right_angle() {
        let p = TwoLinkCircle::paper();
        assert!((p.q2_star() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let t = p.evaluate(&Vector1::new(0.3), &Vector1::new(-1.2)).unwrap();
        assert!(p.residual(&t, &mut ()).unwrap() < 1e-15);
        assert!((t.j * t.w).norm() < 1e-15);
    }

    #[test]
    fn paper_initial_state_is_rejected_as_printed() {
        // Erratum 1: q(0) = [1, 0] violates h(q) = 0.
        let p = TwoLinkCircle::paper();
        let err = p
            .reduce(&Vector2::new(1.0, 0.0), &Vector2::zeros())
            .unwrap_err();
        assert!(
            matches!(err, Error::Config { ref field, .. } if field == "plant.q0"),
            "{err}"
        );
    }

    /// The motion-only evaluation writes what the arm's own motion reads
    /// (`C`'s entry that multiplies `q1'`, `G` and `nu`) and leaves every other
    /// term as the buffer held it; the motion from it is the full
    /// evaluation's, bit for bit, whatever those entries hold.
    #[test]
    fn motion_only_evaluation_skips_the_constants() {
        let p = TwoLinkCircle::paper();
        let anchor = Angle::new(0.3);
        let mut motion = Terms::zeros(&p.dims());
        motion.q.fill(f64::NAN);
        motion.qdot.fill(f64::NAN);
        motion.d.fill(f64::NAN);
        motion.c.fill(f64::NAN);
        motion.g.fill(f64::NAN);
        motion.b.fill(f64::NAN);
        motion.j.fill(f64::NAN);
        motion.w.fill(f64::NAN);
        motion.w_dot.fill(f64::NAN);
        motion.y.fill(f64::NAN);
        motion.nu.fill(f64::NAN);
        let mut full = Terms::zeros(&p.dims());
        let (pos, nu) = (Vector1::new(0.3 + 1e-5), Vector1::new(-1.2));
        p.evaluate_into(Base::Motion(&anchor), &pos, &nu, &mut (), &mut motion)
            .unwrap();
        p.evaluate_into(Base::Near(&anchor), &pos, &nu, &mut (), &mut full)
            .unwrap();
        assert_eq!(
            (motion.c[(1, 0)], motion.g, motion.nu),
            (full.c[(1, 0)], full.g, full.nu)
        );
        let untouched = [
            motion.q.as_slice(),
            motion.qdot.as_slice(),
            motion.d.as_slice(),
            &motion.c.as_slice()[..1],
            &motion.c.as_slice()[2..],
            motion.b.as_slice(),
            motion.j.as_slice(),
            motion.w.as_slice(),
            motion.w_dot.as_slice(),
            motion.y.as_slice(),
        ];
        assert!(untouched.iter().all(|v| v.iter().all(|x| x.is_nan())));
        let (f, feed) = (Vector2::new(3.0, -40.0), Vector1::new(1.1));
        let mut ws = MotionWorkspace::new(nalgebra::Const::<2>, nalgebra::Const::<1>);
        let solve = |terms: &Terms<_>, ws: &mut MotionWorkspace<_>| {
            let (mut nu_dot, mut lam) = (Vector1::zeros(), Vector1::zeros());
            assert!(p.constrained_motion_into(terms, &f, &feed, ws, &mut nu_dot, Some(&mut lam)));
            let mut rate = Vector1::zeros();
            p.position_rate_into(terms, &nu, &mut rate);
            let mut force = Vector2::zeros();
            p.input_force_into(terms, &f, &mut force);
            (nu_dot, lam, rate, force)
        };
        assert_eq!(solve(&motion, &mut ws), solve(&full, &mut ws));
    }

    #[test]
    fn d_minus_2c_is_skew() {
        let arm = TwoLinkCircle::paper().arm;
        let q = Vector2::new(0.4, -1.1);
        let qd = Vector2::new(0.7, 1.9);
        let eps = 1e-6;
        let (dp, _, _) = arm.dynamics(&(q + qd * eps), &qd);
        let (dm, _, _) = arm.dynamics(&(q - qd * eps), &qd);
        let ddot = (dp - dm) / (2.0 * eps);
        let (_, c, _) = arm.dynamics(&q, &qd);
        let n = ddot - 2.0 * c;
        assert!((n + n.transpose()).amax() < 1e-8, "{n}");
    }
}
