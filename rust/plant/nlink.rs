//! An n-link planar arm in a vertical plane (point masses at the link ends,
//! like the paper's two-link arm) whose end effector is held on a line or a
//! circle: one holonomic constraint, reduced coordinates `q1 = (q_1..q_{n-1})`
//! and the last joint `q_n = v(q1)`.
//!
//! For a line or a circle the completion has a closed form (the last link
//! must reach the curve from the end of link n-1), so `v` is exact, with the
//! branch of the initial state; where the last link becomes tangent to the
//! curve, `dh/dq_n = 0`, the reduction breaks down and `evaluate` fails.
//!
//! The arm has any number of links: `NLinkArm<Const<N>, Const<N - 1>>` of a
//! size fixed at compile time, `NLinkArm<Dyn, Dyn>` of one chosen at run time.

use super::registry::{Assembler, PlantTable};
use super::{Base, ConstraintKind, Plant, Terms, INITIAL_STATE_TOL};
use crate::dims::{Dims, SizesAllocator};
use crate::error::{Error, Result};
use crate::schema::declared_table;
use crate::validate::{finite, positive, vector};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OMatrix, OVector, Vector2, U1, U2};

/// The curve the end effector is held on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Curve {
    /// The line `n . p = offset`, `n = (cos angle, sin angle)`.
    Line {
        /// Direction of the line's normal (rad).
        normal_angle: f64,
        /// Signed distance of the line from the base (m).
        offset: f64,
    },
    /// The circle `|p - center| = radius`.
    Circle {
        /// Centre (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
}

/// The arm: `N` links, `R = N - 1` reduced coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct NLinkArm<N: Dim, R: Dim>
where
    DefaultAllocator: SizesAllocator<ArmSizes<N, R>> + ArmAllocator<N, R>,
{
    /// Point mass at the end of each link (kg).
    pub masses: OVector<f64, N>,
    /// Link lengths (m).
    pub lengths: OVector<f64, N>,
    /// Gravitational acceleration (m/s^2), along -y.
    pub g: f64,
    /// The constraint curve; set by [`NLinkArm::new`], which derives the
    /// line's normal from it ([`NLinkArm::curve`] reads it).
    curve: Curve,
    /// Which of the two solutions of the completion (+1 or -1).
    pub branch: f64,
    /// The last joint is wrapped into `(reference - pi, reference + pi]`.
    pub reference: f64,
    /// A line's unit normal `(cos angle, sin angle)`, computed once (zero for
    /// a circle).
    normal: Vector2<f64>,
    dims: ArmSizes<N, R>,
}

/// The shape of an arm of `N` links: `N` inputs, one constraint, `R = N - 1`
/// reduced coordinates, which are its position state.
pub type ArmSizes<N, R> = Dims<N, N, R, U1, R>;

/// `(D, C, G)` of the unconstrained arm.
pub type Dynamics<N> = (OMatrix<f64, N, N>, OMatrix<f64, N, N>, OVector<f64, N>);

/// `(i, k)`: a vector per point mass `i` and joint `k`.
type Jacobians<N> = OMatrix<Vector2<f64>, N, N>;

/// Sines and cosines of the links' absolute angles.
#[derive(Clone, Debug)]
struct Chain<N: Dim>
where
    DefaultAllocator: Allocator<N>,
{
    s: OVector<f64, N>,
    c: OVector<f64, N>,
}

impl<N: Dim> Chain<N>
where
    DefaultAllocator: Allocator<N>,
{
    fn zeros(n: N) -> Self {
        Chain {
            s: OVector::zeros_generic(n, U1),
            c: OVector::zeros_generic(n, U1),
        }
    }
}

crate::dims::allocator_bound! {
    /// The shapes an arm's own code builds by its dimensions `N` and `R`,
    /// beside [`SizesAllocator`] of [`ArmSizes`], which names them through the
    /// projections of [`crate::dims::Sizes`] (Rust does not normalize those in
    /// a where clause).
    ArmAllocator<N: Dim, R: Dim>;
    [N], [R], [N, N], [N, R], [R, N], [R, R], [U1, N], [U1, R],
}

crate::dims::allocator_bound! {
    /// The shapes of [`NLinkArmData`], as one bound.
    DataAllocator<N: Dim>;
    [N], [N, N], [U1, N],
}

/// What one evaluation computes on the way to the terms: the chain, the
/// point masses' Jacobians and their rates, and the absolute angles' rates
/// (the arm's [`Plant::Data`]).
#[derive(Clone, Debug)]
pub struct NLinkArmData<N: Dim>
where
    DefaultAllocator: DataAllocator<N>,
{
    ch: Chain<N>,
    t: Jacobians<N>,
    u: Jacobians<N>,
    phidot: OVector<f64, N>,
    jdot: OMatrix<f64, U1, N>,
}

impl<N: Dim> NLinkArmData<N>
where
    DefaultAllocator: DataAllocator<N>,
{
    fn new(n: N) -> Self {
        NLinkArmData {
            ch: Chain::zeros(n),
            t: Jacobians::from_element_generic(n, n, Vector2::zeros()),
            u: Jacobians::from_element_generic(n, n, Vector2::zeros()),
            phidot: OVector::zeros_generic(n, U1),
            jdot: OMatrix::zeros_generic(U1, n),
        }
    }
}

impl<N: Dim, R: Dim> NLinkArm<N, R>
where
    DefaultAllocator: SizesAllocator<ArmSizes<N, R>> + ArmAllocator<N, R>,
{
    /// The arm of `masses.len()` links (at least 2): of the size fixed at
    /// compile time (`NLinkArm<Const<N>, Const<N - 1>>`, which must be the
    /// masses' count), or chosen at run time (`NLinkArm<Dyn, Dyn>`). The
    /// completion branch is taken from the initial `q0`.
    pub fn new(masses: &[f64], lengths: &[f64], g: f64, curve: Curve, q0: &[f64]) -> Result<Self> {
        let links = masses.len();
        if links < 2 {
            return Err(Error::config(
                "plant.masses",
                format!("has {links} entries: the arm has at least 2 links"),
            ));
        }
        // a fixed size is the type's, a dynamic one the masses'
        let n = N::try_to_usize().unwrap_or(links);
        let r = R::try_to_usize().unwrap_or(links - 1);
        if r + 1 != n || masses.len() != n || lengths.len() != n {
            return Err(Error::config(
                "plant.masses",
                format!(
                    "an arm of {n} links needs {} reduced coordinates and {n} masses and lengths ({r}, {}, {} given)",
                    n - 1,
                    masses.len(),
                    lengths.len()
                ),
            ));
        }
        let dims = Dims {
            n: N::from_usize(n),
            m: N::from_usize(n),
            r: R::from_usize(r),
            c: U1,
            p: R::from_usize(r),
        };
        let normal = match curve {
            Curve::Line { normal_angle, .. } => {
                let (s, c) = normal_angle.sin_cos();
                Vector2::new(c, s)
            }
            Curve::Circle { .. } => Vector2::zeros(),
        };
        let mut arm = NLinkArm {
            masses: OVector::from_column_slice_generic(dims.n, U1, masses),
            lengths: OVector::from_column_slice_generic(dims.n, U1, lengths),
            g,
            curve,
            normal,
            branch: 1.0,
            reference: q0.get(n - 1).copied().unwrap_or(0.0),
            dims,
        };
        if q0.len() == n {
            let q1 = OVector::<f64, R>::from_fn_generic(dims.r, U1, |i, _| q0[i]);
            let (phi_prev, p_prev) = arm.partial_chain_into(&q1, &mut Chain::zeros(dims.n));
            let (base, _) = arm.reach(&p_prev);
            let phi_n = phi_prev + q0[n - 1];
            arm.branch = if wrap(phi_n - base) >= 0.0 { 1.0 } else { -1.0 };
        }
        Ok(arm)
    }

    /// The number of links.
    fn links(&self) -> usize {
        self.dims.n.value()
    }

    /// The constraint curve.
    pub fn curve(&self) -> Curve {
        self.curve
    }

    /// Absolute angle of link n-1 and the end point of link n-1, with the
    /// sines and cosines of links 1..n-1 written into `ch` (its last entry
    /// is left for link n).
    fn partial_chain_into(&self, q1: &OVector<f64, R>, ch: &mut Chain<N>) -> (f64, Vector2<f64>) {
        let mut phi = 0.0;
        let mut p = Vector2::zeros();
        for j in 0..self.dims.r.value() {
            phi += q1[j];
            (ch.s[j], ch.c[j]) = crate::sincos::sin_cos(phi);
            p += Vector2::new(ch.c[j], ch.s[j]) * self.lengths[j];
        }
        (phi, p)
    }

    /// For the end of link n-1 at `p`: `(base, kappa)` with the last link's
    /// absolute angle `base + branch * acos(kappa)`.
    fn reach(&self, p: &Vector2<f64>) -> (f64, f64) {
        let ln = self.lengths[self.links() - 1];
        match self.curve {
            Curve::Line {
                normal_angle,
                offset,
            } => (normal_angle, (offset - self.normal.dot(p)) / ln),
            Curve::Circle { center, radius } => {
                let w = p - Vector2::new(center[0], center[1]);
                let nw = w.norm();
                (
                    w[1].atan2(w[0]),
                    (radius * radius - nw * nw - ln * ln) / (2.0 * ln * nw),
                )
            }
        }
    }

    /// The completion `q = (q1, v(q1))`, by value.
    pub fn complete(&self, q1: &OVector<f64, R>) -> Result<OVector<f64, N>> {
        let mut q = OVector::zeros_generic(self.dims.n, U1);
        self.complete_into(q1, &mut q, &mut Chain::zeros(self.dims.n))?;
        Ok(q)
    }

    /// The completion into `q`, and the chain's sines and cosines at it into
    /// `ch`, those of the first n-1 links kept from the completion itself
    /// (the same sums of the same angles as [`NLinkArm::chain_into`] takes).
    fn complete_into(
        &self,
        q1: &OVector<f64, R>,
        q: &mut OVector<f64, N>,
        ch: &mut Chain<N>,
    ) -> Result<()> {
        let (n, r) = (self.links(), self.dims.r.value());
        let (phi_prev, p_prev) = self.partial_chain_into(q1, ch);
        let (base, kappa) = self.reach(&p_prev);
        if !(kappa.abs() < 1.0) {
            return Err(Error::Singular {
                matrix: "dh/dq_n (the last link cannot reach the curve, or is tangent to it)",
                t: f64::NAN,
            });
        }
        let phi_n = base + self.branch * kappa.acos();
        let mut qn = wrap(phi_n - phi_prev - self.reference) + self.reference;
        if !qn.is_finite() {
            qn = f64::NAN;
        }
        (ch.s[n - 1], ch.c[n - 1]) = crate::sincos::sin_cos(phi_prev + qn);
        for i in 0..n {
            q[i] = if i < r { q1[i] } else { qn };
        }
        Ok(())
    }

    /// `h(q)` (m for a line, m^2 for a circle).
    pub fn h(&self, q: &OVector<f64, N>) -> f64 {
        let p = self.end_point(q);
        match self.curve {
            Curve::Line { offset, .. } => self.normal.dot(&p) - offset,
            Curve::Circle { center, radius } => {
                (p - Vector2::new(center[0], center[1])).norm_squared() - radius * radius
            }
        }
    }

    /// End point of link `N` (m).
    pub fn end_point(&self, q: &OVector<f64, N>) -> Vector2<f64> {
        // The chain's sums, taken as they come (no chain is kept).
        let mut phi = 0.0;
        let mut p = Vector2::zeros();
        for j in 0..self.links() {
            phi += q[j];
            let (s, c) = crate::sincos::sin_cos(phi);
            p += Vector2::new(c, s) * self.lengths[j];
        }
        p
    }

    /// The sines and cosines of the links' absolute angles at `q` into `ch`.
    fn chain_into(&self, q: &OVector<f64, N>, ch: &mut Chain<N>) {
        let mut phi = 0.0;
        for j in 0..self.links() {
            phi += q[j];
            (ch.s[j], ch.c[j]) = crate::sincos::sin_cos(phi);
        }
    }

    /// The chain and the point masses' Jacobians and their rates at
    /// `(q, q')` in a new [`NLinkArmData`], for the by-value forms.
    fn kinematics(&self, q: &OVector<f64, N>, qdot: &OVector<f64, N>) -> NLinkArmData<N> {
        let mut sc = NLinkArmData::new(self.dims.n);
        self.chain_into(q, &mut sc.ch);
        self.position_jacobians_into(&sc.ch, &mut sc.t);
        self.rate_jacobians_into(&sc.ch, qdot, &mut sc.phidot, &mut sc.u);
        sc
    }

    /// `D(q)`, `C(q, q')`, `G(q)` of the unconstrained arm, by value.
    pub fn dynamics(&self, q: &OVector<f64, N>, qdot: &OVector<f64, N>) -> Dynamics<N> {
        let sc = self.kinematics(q, qdot);
        let n = self.dims.n;
        let mut d = OMatrix::<f64, N, N>::zeros_generic(n, n);
        let mut c = OMatrix::<f64, N, N>::zeros_generic(n, n);
        let mut g = OVector::<f64, N>::zeros_generic(n, U1);
        self.mass_terms_into(&sc.t, &sc.u, &mut d, &mut c, &mut g);
        (d, c, g)
    }

    /// `D`, `C`, `G` from the point masses' Jacobians `T` and their rates
    /// `U`, into `d`, `c` and `g`.
    fn mass_terms_into(
        &self,
        t: &Jacobians<N>,
        u: &Jacobians<N>,
        d: &mut OMatrix<f64, N, N>,
        c: &mut OMatrix<f64, N, N>,
        g: &mut OVector<f64, N>,
    ) {
        d.fill(0.0);
        c.fill(0.0);
        g.fill(0.0);
        // Point mass i moves with p_i' = sum_k T[i][k] q_k', so D = sum m_i T_i^T T_i,
        // C = sum m_i T_i^T T_i' (then D' - 2C is skew) and G = grad of sum m_i g y_i.
        for i in 0..self.links() {
            let mi = self.masses[i];
            for k in 0..=i {
                g[k] += mi * self.g * t[(i, k)][1];
                for l in 0..=i {
                    d[(k, l)] += mi * t[(i, k)].dot(&t[(i, l)]);
                    c[(k, l)] += mi * t[(i, k)].dot(&u[(i, l)]);
                }
            }
        }
    }

    /// `T[i][k] = dp_i/dq_k = sum_{j=k..i} l_j (-sin phi_j, cos phi_j)`
    /// into `t` (whose entries for k > i are zero and stay so).
    fn position_jacobians_into(&self, ch: &Chain<N>, t: &mut Jacobians<N>) {
        for i in 0..self.links() {
            let mut acc = Vector2::zeros();
            for k in (0..=i).rev() {
                acc += Vector2::new(-ch.s[k], ch.c[k]) * self.lengths[k];
                t[(i, k)] = acc;
            }
        }
    }

    /// `U[i][k] = d/dt T[i][k] = -sum_{j=k..i} l_j phi_j' (cos phi_j, sin
    /// phi_j)` into `u` (zero for k > i, as it stays), with the absolute
    /// angles' rates written into `phidot`.
    fn rate_jacobians_into(
        &self,
        ch: &Chain<N>,
        qdot: &OVector<f64, N>,
        phidot: &mut OVector<f64, N>,
        u: &mut Jacobians<N>,
    ) {
        let n = self.links();
        let mut sum = 0.0;
        for j in 0..n {
            sum += qdot[j];
            phidot[j] = sum;
        }
        for i in 0..n {
            let mut acc = Vector2::zeros();
            for k in (0..=i).rev() {
                acc += Vector2::new(-ch.c[k], -ch.s[k]) * (self.lengths[k] * phidot[k]);
                u[(i, k)] = acc;
            }
        }
    }

    /// `J = dh/dq` and its time derivative `J'` at `(q, q')`.
    pub fn constraint_jacobian(
        &self,
        q: &OVector<f64, N>,
        qdot: &OVector<f64, N>,
    ) -> (OMatrix<f64, U1, N>, OMatrix<f64, U1, N>) {
        let sc = self.kinematics(q, qdot);
        let nd = self.dims.n;
        let mut j = OMatrix::zeros_generic(U1, nd);
        let mut jdot = OMatrix::zeros_generic(U1, nd);
        let w = self.end_from_center(&sc.ch);
        self.jacobian_into(&w, &sc.t, &mut j);
        self.jacobian_rate_into(&w, &sc.t, &sc.u, qdot, &mut jdot);
        (j, jdot)
    }

    /// The circle's `w = p - center` from the chain (zero for a line).
    fn end_from_center(&self, ch: &Chain<N>) -> Vector2<f64> {
        match self.curve {
            Curve::Line { .. } => Vector2::zeros(),
            Curve::Circle { center, .. } => {
                let p: Vector2<f64> = (0..self.links())
                    .map(|j| Vector2::new(ch.c[j], ch.s[j]) * self.lengths[j])
                    .sum();
                p - Vector2::new(center[0], center[1])
            }
        }
    }

    /// `J = dh/dq` from the end point's Jacobian `T[N-1]` into `j`, with `w` of
    /// [`NLinkArm::end_from_center`].
    fn jacobian_into(&self, w: &Vector2<f64>, t: &Jacobians<N>, j: &mut OMatrix<f64, U1, N>) {
        let n = self.links();
        let last = n - 1;
        match self.curve {
            Curve::Line { .. } => {
                for k in 0..n {
                    j[(0, k)] = self.normal.dot(&t[(last, k)]);
                }
            }
            Curve::Circle { .. } => {
                for k in 0..n {
                    j[(0, k)] = 2.0 * w.dot(&t[(last, k)]);
                }
            }
        }
    }

    /// `J'` from `T[N-1]` and its rate `U[N-1]` into `jdot`, with `w` of
    /// [`NLinkArm::end_from_center`].
    fn jacobian_rate_into(
        &self,
        w: &Vector2<f64>,
        t: &Jacobians<N>,
        u: &Jacobians<N>,
        qdot: &OVector<f64, N>,
        jdot: &mut OMatrix<f64, U1, N>,
    ) {
        let n = self.links();
        let last = n - 1;
        let tn = |k: usize| t[(last, k)];
        let un = |k: usize| u[(last, k)];
        match self.curve {
            Curve::Line { .. } => {
                for k in 0..n {
                    jdot[(0, k)] = self.normal.dot(&un(k));
                }
            }
            Curve::Circle { .. } => {
                let pdot: Vector2<f64> = (0..n).map(|k| tn(k) * qdot[k]).sum();
                for k in 0..n {
                    jdot[(0, k)] = 2.0 * (pdot.dot(&tn(k)) + w.dot(&un(k)));
                }
            }
        }
    }
}

/// `x` wrapped into `(-pi, pi]`.
fn wrap(x: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let y = x - tau * (x / tau).round();
    if y <= -std::f64::consts::PI {
        y + tau
    } else {
        y
    }
}

impl<N: Dim, R: Dim> Plant<ArmSizes<N, R>> for NLinkArm<N, R>
where
    DefaultAllocator: SizesAllocator<ArmSizes<N, R>> + ArmAllocator<N, R>,
{
    const KIND: ConstraintKind = ConstraintKind::Holonomic;

    fn dims(&self) -> ArmSizes<N, R> {
        self.dims
    }

    type Precomputed = ();

    /// The chain and Jacobians an evaluation computes on the way.
    type Data = NLinkArmData<N>;

    fn data(&self) -> NLinkArmData<N> {
        NLinkArmData::new(self.dims.n)
    }

    /// The chain and the point masses' Jacobians go into `sc`, the arm's data.
    fn evaluate_into(
        &self,
        _base: Base<'_, ()>,
        q1: &OVector<f64, R>,
        nu: &OVector<f64, R>,
        sc: &mut NLinkArmData<N>,
        out: &mut Terms<ArmSizes<N, R>>,
    ) -> Result<()> {
        let (n, r) = (self.links(), self.dims.r.value());
        self.complete_into(q1, &mut out.q, &mut sc.ch)?;
        self.position_jacobians_into(&sc.ch, &mut sc.t);
        let w = self.end_from_center(&sc.ch);
        self.jacobian_into(&w, &sc.t, &mut out.j);
        let j = &out.j;
        let jn = j[(0, n - 1)];
        if !(jn.abs() > 1e-12 * j.norm()) {
            return Err(Error::Singular {
                matrix: "dh/dq_n",
                t: f64::NAN,
            });
        }
        // L = [I; -J_1 / J_n]: q' = L q1' and J L = 0.
        for k in 0..r {
            for i in 0..n {
                out.w[(i, k)] = match (i < r, i == k) {
                    (true, true) => 1.0,
                    (true, false) => 0.0,
                    (false, _) => -j[(0, k)] / jn,
                };
            }
        }
        out.w.mul_to(nu, &mut out.qdot);
        self.rate_jacobians_into(&sc.ch, &out.qdot, &mut sc.phidot, &mut sc.u);
        self.jacobian_rate_into(&w, &sc.t, &sc.u, &out.qdot, &mut sc.jdot);
        let jdot = &sc.jdot;
        let jdn = jdot[(0, n - 1)];
        for k in 0..r {
            for i in 0..n {
                out.w_dot[(i, k)] = if i < r {
                    0.0
                } else {
                    -(jdot[(0, k)] * jn - j[(0, k)] * jdn) / (jn * jn)
                };
            }
        }
        self.mass_terms_into(&sc.t, &sc.u, &mut out.d, &mut out.c, &mut out.g);
        out.b.fill_with_identity();
        out.y.copy_from(q1);
        out.nu.copy_from(nu);
        Ok(())
    }

    fn input_force_into(
        &self,
        _terms: &Terms<ArmSizes<N, R>>,
        tau: &OVector<f64, N>,
        out: &mut OVector<f64, N>,
    ) {
        out.copy_from(tau);
    }

    /// `sum_i m_i T_i^T (U_i x)` from the point masses' Jacobians at the
    /// terms' `(q, q')`, without the matrix.
    fn coriolis_product_into(
        &self,
        terms: &Terms<ArmSizes<N, R>>,
        x: &OVector<f64, N>,
        sc: &mut NLinkArmData<N>,
        out: &mut OVector<f64, N>,
    ) -> Result<()> {
        self.chain_into(&terms.q, &mut sc.ch);
        self.position_jacobians_into(&sc.ch, &mut sc.t);
        self.rate_jacobians_into(&sc.ch, &terms.qdot, &mut sc.phidot, &mut sc.u);
        out.fill(0.0);
        for i in 0..self.links() {
            let mut ux = Vector2::zeros();
            for l in 0..=i {
                ux += sc.u[(i, l)] * x[l];
            }
            for k in 0..=i {
                out[k] += self.masses[i] * sc.t[(i, k)].dot(&ux);
            }
        }
        Ok(())
    }

    fn measure(
        &self,
        q: &OVector<f64, N>,
        qdot: &OVector<f64, N>,
    ) -> Result<(OVector<f64, R>, OVector<f64, R>)> {
        let r = self.dims.r;
        Ok((
            OVector::from_fn_generic(r, U1, |i, _| q[i]),
            OVector::from_fn_generic(r, U1, |i, _| qdot[i]),
        ))
    }

    fn reduce(
        &self,
        q: &OVector<f64, N>,
        qdot: &OVector<f64, N>,
    ) -> Result<(OVector<f64, R>, OVector<f64, R>)> {
        let (q1, nu) = self.measure(q, qdot)?;
        let h = self.h(q);
        let done = self.complete(&q1).map_err(|_| {
            Error::config(
                "plant.q0",
                "the last link cannot reach the curve from this q0",
            )
        })?;
        if !(h.abs() <= INITIAL_STATE_TOL)
            || !((done[self.links() - 1] - q[self.links() - 1]).abs() <= INITIAL_STATE_TOL)
        {
            return Err(Error::config(
                "plant.q0",
                format!("is off the constraint: h(q0) = {h:e}"),
            ));
        }
        let (j, _) = self.constraint_jacobian(q, &OVector::zeros_generic(self.dims.n, U1));
        let jq = (j * qdot)[0];
        if !(jq.abs() <= INITIAL_STATE_TOL) {
            return Err(Error::config(
                "plant.qdot0",
                format!("is off the constraint: J q0' = {jq:e}"),
            ));
        }
        Ok((q1, nu))
    }

    /// `h(q)`: `n . p - offset` (m) on a line, `|p - c|^2 - r^2` (m^2) on a circle.
    fn constraint_value_into(
        &self,
        q: &OVector<f64, N>,
        _terms: &Terms<ArmSizes<N, R>>,
        _: &mut Self::Data,
        out: &mut OVector<f64, nalgebra::U1>,
    ) -> Result<()> {
        out[0] = self.h(q);
        Ok(())
    }

    fn residual(&self, terms: &Terms<ArmSizes<N, R>>, _: &mut Self::Data) -> Result<f64> {
        Ok(self.h(&terms.q).abs() + (&terms.j * &terms.qdot).norm())
    }
}

/// The curve of an n-link arm's constraint, as the configuration names it.
#[derive(Clone, Copy, Debug, serde::Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CurveKind {
    /// A straight line.
    Line,
    /// A circle.
    Circle,
}

/// The most links an `n-link-arm` may have.
pub const MAX_LINKS: usize = 100;

declared_table! {
    /// An n-link planar arm (2 to 100 links) in a vertical plane, point
    /// masses at the link ends, its end effector held on a line or a circle.
    /// Tracked: the first n-1 joints; the last follows from the constraint.
    /// Up to six links the sizes are fixed at compile time (the fastest
    /// path), beyond they are chosen at run time. Joint angles relative, each
    /// to the previous link (`q1` from the x axis); `p` is the end effector's
    /// position from the base, `J_p` its 2 x n Jacobian. A line: `h = n . p -
    /// offset` (m) with `n = (cos normal_angle, sin normal_angle)`, `J = n^T
    /// J_p`, `lambda` in N, the force on the tip `lambda n` (on the wall `x =
    /// offset`, reached from `x < offset`, `lambda_d = -5` presses with 5 N).
    /// A circle: `h = |p - center|^2 - radius^2` (m^2), `J = 2 (p -
    /// center)^T J_p`, `lambda` in N/m, the force on the tip `2 lambda (p -
    /// center)`. `f = J^T lambda` is the constraint's force on the arm
    /// (docs/conventions.md).
    pub struct NLinkArmTable {
        /// Point mass at the end of each link (kg); n entries. Default [1, 1, 1].
        pub masses: Vec<f64> = vec![1.0, 1.0, 1.0],
        /// Link lengths (m); n entries. Default [0.6, 0.6, 0.6].
        pub lengths: Vec<f64> = vec![0.6, 0.6, 0.6],
        /// Gravitational acceleration (m/s^2), along -y. Default 9.8.
        pub g: f64 = 9.8,
        /// `line` (n . p = offset) or `circle` (|p - center| = radius). Default `line`.
        pub curve: CurveKind = CurveKind::Line,
        /// Line: direction of its normal (rad). Default 0 (a vertical wall).
        pub normal_angle: f64 = 0.0,
        /// Line: signed distance from the base (m). Default 1.2.
        pub offset: f64 = 1.2,
        /// Circle: centre (m). Default [0, 0].
        pub center: Vec<f64> = vec![0.0, 0.0],
        /// Circle: radius (m). Default 1.
        pub radius: f64 = 1.0,
        /// Initial joint angles (rad), on the constraint. Default [0, 0, 0].
        pub q0: Vec<f64> = vec![0.0, 0.0, 0.0],
        /// Initial joint velocities (rad/s), on the constraint. Default 0.
        pub qdot0: Vec<f64> = vec![0.0, 0.0, 0.0],
    }
}

impl PlantTable for NLinkArmTable {
    const HOLONOMIC: Option<bool> = Some(true);

    fn build<A: Assembler>(&self, assembler: A) -> Result<A::Output> {
        let curve = match self.curve {
            CurveKind::Line => Curve::Line {
                normal_angle: finite(self.normal_angle, "plant.normal_angle")?,
                offset: finite(self.offset, "plant.offset")?,
            },
            CurveKind::Circle => Curve::Circle {
                center: vector(U2, &self.center, "plant.center")?.into(),
                radius: positive(self.radius, "plant.radius")?,
            },
        };
        let g = finite(self.g, "plant.g")?;
        let (masses, lengths, q0, qdot0) = (&self.masses, &self.lengths, &self.q0, &self.qdot0);
        if lengths.len() != masses.len() {
            return Err(Error::config(
                "plant.lengths",
                format!(
                    "has {} entries, plant.masses has {}",
                    lengths.len(),
                    masses.len()
                ),
            ));
        }
        for (i, (&m, &l)) in masses.iter().zip(lengths).enumerate() {
            positive(m, &format!("plant.masses[{i}]"))?;
            positive(l, &format!("plant.lengths[{i}]"))?;
        }
        // Up to six links the sizes are fixed at compile time (the vectors
        // live in registers); beyond, they are chosen at run time.
        macro_rules! fixed {
            ($n:literal, $r:literal) => {{
                let plant = NLinkArm::<Const<$n>, Const<$r>>::new(masses, lengths, g, curve, q0)?;
                assembler.assemble(plant, q0, qdot0)
            }};
        }
        match masses.len() {
            2 => fixed!(2, 1),
            3 => fixed!(3, 2),
            4 => fixed!(4, 3),
            5 => fixed!(5, 4),
            6 => fixed!(6, 5),
            n if (7..=MAX_LINKS).contains(&n) => {
                let plant = NLinkArm::<Dyn, Dyn>::new(masses, lengths, g, curve, q0)?;
                assembler.assemble(plant, q0, qdot0)
            }
            n => Err(Error::config(
                "plant.masses",
                format!("has {n} entries: the arm has 2 to {MAX_LINKS} links"),
            )),
        }
    }
}
