//! Plants: the model (1) of a constrained mechanical system, restricted to
//! its constraint.
//!
//! A plant is evaluated at a *reduced* state, so that the constraint holds by
//! construction: for a holonomic constraint (2)-(3) the position is `q1` and
//! `q = (q1, v(q1))`; for a nonholonomic constraint (4)-(5) the position is
//! the full `q`. The velocity is always the reduced `nu` (`q1'` or `z'`),
//! with `q' = W nu` where `W` is `L(q1)` or `H(q)`.

pub mod actuation;
pub mod registry;

mod cart;
mod check;
pub mod completion;
mod disk;
mod external;
pub(crate) mod mixed;
mod nlink;
mod planar;
pub mod property2;
mod two_link;
mod urdf;
mod urdf_build;
mod vehicle;
mod wheeled;
pub use vehicle::heading_singularity;

pub use cart::{CartOnRail, CartOnRailTable};
pub use check::check_plant;
pub use disk::{RollingDisk, RollingDiskTable};
pub use external::PythonPlantTable;
pub use mixed::MixedPlant;
pub use nlink::{
    ArmAllocator, ArmSizes, Curve, CurveKind, NLinkArm, NLinkArmData, NLinkArmTable, MAX_LINKS,
};
pub use planar::{PlanarChaplygin, PlanarSizes};
pub use registry::Assembler;
pub use two_link::{TwoLink, TwoLinkCircle, TwoLinkCircleTable};
pub use urdf::{JointValues, Surface, SurfaceTable, UrdfPlant, UrdfTable};
pub use vehicle::{KnifeEdge, KnifeEdgeTable, PlanarVehicle, Trolley, TrolleyTable, HEADING_TOL};
pub use wheeled::{BaseTable, DifferentialDrive, WheeledPlant};

// The registry of the built-in plant kinds: one line each.
registry::plant_registry! {
    TwoLinkCircle = "two-link-circle" => TwoLinkCircleTable,
    Trolley = "trolley" => TrolleyTable,
    KnifeEdge = "knife-edge" => KnifeEdgeTable,
    NLinkArm = "n-link-arm" => NLinkArmTable,
    PythonPlant = "python" => PythonPlantTable,
    CartOnRail = "cart-on-rail" => CartOnRailTable,
    UrdfRobot = "urdf" => UrdfTable,
    RollingDisk = "rolling-disk" => RollingDiskTable,
}

use crate::dims::{Sizes, SizesAllocator};
use crate::error::Result;
use crate::linalg::{solve_in_place, structured};
use crate::sincos::Angle;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};

/// Which kind of constraint a plant carries; it decides how a controller
/// turns its motion command into torques.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConstraintKind {
    /// `h(q) = 0`: `B` is square and the contact force is controlled (7).
    Holonomic,
    /// `J(q) q' = 0`, not integrable: torques through `(H^T B)^{-1}` (14).
    Nonholonomic,
    /// Both (the project's extension of the paper): `J = [J_h; J_n]`, the
    /// first `c - rolling` rows `dh/dq` of a holonomic constraint whose force
    /// is controlled, the last `rolling` rows a nonholonomic `J_n q' = 0`
    /// whose force is recorded; torques from `[B, J_n^T] (tau; w) = u -
    /// J_h^T lambda_c` ([`crate::controller::actuate_into`]).
    Mixed {
        /// The nonholonomic rows `l_n`, the last of `J`.
        rolling: usize,
    },
}

impl ConstraintKind {
    /// Of `c` constraints, the nonholonomic ones `l_n` (the last rows of
    /// `J`): none (holonomic), all (nonholonomic), or the mixed plant's.
    pub const fn rolling(self, c: usize) -> usize {
        match self {
            ConstraintKind::Holonomic => 0,
            ConstraintKind::Nonholonomic => c,
            ConstraintKind::Mixed { rolling } => rolling,
        }
    }

    /// Of `c` constraints, the holonomic ones `l_h` (the first rows of
    /// `J`), whose force the controller holds.
    pub const fn held(self, c: usize) -> usize {
        c - self.rolling(c)
    }
}

/// Everything the closed loop and the controllers need at one state, in SI
/// units (rad, m, kg, N, N m, s).
///
/// Of the sizes `S`: `S::N` generalized coordinates, `S::M` inputs, `S::R =
/// N - C` reduced coordinates, `S::C` constraints (fixed or dynamic
/// dimensions, see [`crate::dims`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Terms<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Generalized coordinates `q`.
    pub q: OVector<f64, S::N>,
    /// Generalized velocities `q' = W nu`.
    pub qdot: OVector<f64, S::N>,
    /// Inertia matrix `D(q)`, symmetric positive definite.
    pub d: OMatrix<f64, S::N, S::N>,
    /// Coriolis and centripetal matrix `C(q, q')`, with `D' - 2C` skew.
    pub c: OMatrix<f64, S::N, S::N>,
    /// Gravity vector `G(q)`.
    pub g: OVector<f64, S::N>,
    /// Input matrix `B(q)`.
    pub b: OMatrix<f64, S::N, S::M>,
    /// Constraint Jacobian `J(q)`, full row rank.
    pub j: OMatrix<f64, S::C, S::N>,
    /// `W = L(q1)` (holonomic) or `H(q)` (nonholonomic): `q' = W nu`, `J W = 0`.
    pub w: OMatrix<f64, S::N, S::R>,
    /// The time derivative `W'` along the motion.
    pub w_dot: OMatrix<f64, S::N, S::R>,
    /// The tracked output: `q1` (holonomic) or `z(q)` (nonholonomic).
    pub y: OVector<f64, S::R>,
    /// The reduced velocity `nu` (`q1'` or `z'`), the rate of `y`.
    pub nu: OVector<f64, S::R>,
}

impl<S: Sizes> Terms<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Terms of the sizes `dims` with every entry zero: the buffer a plant
    /// evaluates into ([`Plant::evaluate_into`]).
    pub fn zeros(dims: &S) -> Self {
        let (n, m, r, c) = (dims.n(), dims.m(), dims.r(), dims.c());
        Terms {
            q: OVector::zeros_generic(n, U1),
            qdot: OVector::zeros_generic(n, U1),
            d: OMatrix::zeros_generic(n, n),
            c: OMatrix::zeros_generic(n, n),
            g: OVector::zeros_generic(n, U1),
            b: OMatrix::zeros_generic(n, m),
            j: OMatrix::zeros_generic(c, n),
            w: OMatrix::zeros_generic(n, r),
            w_dot: OMatrix::zeros_generic(n, r),
            y: OVector::zeros_generic(r, U1),
            nu: OVector::zeros_generic(r, U1),
        }
    }
}

/// Where an evaluation ([`Plant::evaluate_into`]) may start from: nothing,
/// or what was precomputed at a position ([`Plant::precompute`]), either that
/// very position or one near it, for all the terms or for the plant's motion
/// alone.
#[derive(Clone, Copy, Debug)]
pub enum Base<'a, T> {
    /// A fresh evaluation.
    Fresh,
    /// At the position `T` was precomputed at.
    At(&'a T),
    /// Near the position `T` was precomputed at.
    Near(&'a T),
    /// Near it, for the motion alone under a torque no controller computes
    /// from these terms (the later stages of a sampled-mode substep): only
    /// the plant's own motion, input force and position rate read them.
    Motion(&'a T),
}

impl Base<'_, Angle> {
    /// The sine and cosine of `angle` as the hint gives them: afresh, the
    /// ones precomputed at this very angle, or a rotation from them to an
    /// angle near it.
    #[inline(always)]
    pub fn sin_cos(self, angle: f64) -> (f64, f64) {
        match self {
            Base::Fresh => crate::sincos::sin_cos(angle),
            Base::At(anchor) => (anchor.sin, anchor.cos),
            Base::Near(anchor) | Base::Motion(anchor) => anchor.sin_cos_at(angle),
        }
    }
}

/// The buffers of [`constrained_motion_into`]: the system's matrix and
/// right-hand side and the products that build them, of a plant's sizes.
#[derive(Clone, Debug)]
pub struct MotionWorkspace<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    a: OMatrix<f64, S::N, S::N>,
    dw: OMatrix<f64, S::N, S::R>,
    rhs: OVector<f64, S::N>,
    wdnu: OVector<f64, S::N>,
    dwdnu: OVector<f64, S::N>,
    cqdot: OVector<f64, S::N>,
    /// The multiplier of a solve asked for the motion alone.
    lambda: OVector<f64, S::C>,
}

impl<S: Sizes> MotionWorkspace<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The buffers for `n` coordinates and `r` reduced ones (`n - r`
    /// constraints).
    pub fn new(n: S::N, r: S::R) -> Self {
        MotionWorkspace {
            a: OMatrix::zeros_generic(n, n),
            dw: OMatrix::zeros_generic(n, r),
            rhs: OVector::zeros_generic(n, U1),
            wdnu: OVector::zeros_generic(n, U1),
            dwdnu: OVector::zeros_generic(n, U1),
            cqdot: OVector::zeros_generic(n, U1),
            lambda: OVector::zeros_generic(S::C::from_usize(n.value() - r.value()), U1),
        }
    }
}

/// The interval a coordinate of `q` is meant to stay in: a URDF joint's
/// `<limit>`. A run that takes the coordinate outside records where
/// ([`crate::recorder::LimitCrossing`]); it is not a constraint of the
/// dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimit {
    /// The coordinate's index in `q`.
    pub index: usize,
    /// The joint's name (shared, so that a crossing copies no text).
    pub name: std::sync::Arc<str>,
    /// The lower limit (rad or m).
    pub lower: f64,
    /// The upper limit (rad or m).
    pub upper: f64,
}

impl JointLimit {
    /// The position limits of a rigid-body model's coordinates that have
    /// them (a URDF's revolute and prismatic joints), in the order of `q`.
    pub fn of_model(model: &crate::rigid_body::Model) -> Vec<JointLimit> {
        model
            .joint_names()
            .iter()
            .zip(model.joint_limits())
            .enumerate()
            .filter_map(|(index, (name, limits))| {
                limits.position.map(|(lower, upper)| JointLimit {
                    index,
                    name: name.as_str().into(),
                    lower,
                    upper,
                })
            })
            .collect()
    }
}

/// A reduced state `(pos, nu)`: `(q1, q1')` or `(q, z')`.
pub type ReducedState<S> = (OVector<f64, <S as Sizes>::P>, OVector<f64, <S as Sizes>::R>);

/// `(nu', lambda)` of (1) on the constraint.
pub type AccelerationAndForce<S> = (OVector<f64, <S as Sizes>::R>, OVector<f64, <S as Sizes>::C>);

/// A mechanical system (1) under `C` constraints, evaluated on the constraint.
///
/// Of the sizes `S` ([`crate::dims::Sizes`]); `S::P` is the size of the
/// position state: `S::R` for a holonomic plant (`q1`), `S::N` for a
/// nonholonomic one (`q`).
pub trait Plant<S: Sizes>: Clone + Send + Sync
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The constraint kind.
    const KIND: ConstraintKind;

    /// The plant's dimensions.
    fn dims(&self) -> S;

    /// The limits of the coordinates of `q` that have them; none by default.
    #[inline]
    fn joint_limits(&self) -> &[JointLimit] {
        &[]
    }

    /// What the evaluations at and near one position can share, such as the
    /// sines and cosines of its angles; `()` for a plant that shares nothing.
    type Precomputed: Copy + Default + std::fmt::Debug + Send + Sync;

    /// What is shared at `pos`. The sampled loop precomputes it at each
    /// instant it evaluates afresh (the instants a controller reads, and the
    /// start of each later substep), for the stages of the substep that
    /// starts there. The default shares nothing (`Precomputed::default()`),
    /// for a plant whose `Precomputed` is `()`.
    #[inline(always)]
    fn precompute(&self, pos: &OVector<f64, S::P>) -> Self::Precomputed {
        let _ = pos;
        Self::Precomputed::default()
    }

    /// What an evaluation writes besides the terms, and keeps from one
    /// evaluation to the next (a warm start): Pinocchio's `Data` beside the
    /// plant's `Model`. The run (or controller) that evaluates the plant owns
    /// it, so the plant itself stays immutable and one plant can serve runs
    /// on several threads; `()` for a plant that needs none.
    type Data: Clone + std::fmt::Debug;

    /// Fresh data for this plant, as at the start of a run.
    fn data(&self) -> Self::Data;

    /// Copies into `to` what a fresh evaluation ([`Base::Fresh`]) with
    /// `from` would read (a warm start), allocating nothing where `to`
    /// already has the plant's sizes: so that a query evaluates from the
    /// same start as the update it mirrors. The default clones the whole
    /// data.
    #[inline]
    fn carry(&self, from: &Self::Data, to: &mut Self::Data) {
        to.clone_from(from);
    }

    /// The one evaluation: all model terms at position `pos` and reduced
    /// velocity `nu`, written into `out` (a buffer of the plant's sizes,
    /// [`Terms::zeros`]) with `data` as the evaluation's buffers.
    ///
    /// `base` is a hint of what was precomputed ([`Base`]): at the very
    /// position (the same terms bit for bit, without computing its sines and
    /// cosines again), near it (a rotation by the step in place of a fresh
    /// `sin_cos`, within an ulp or so), or near it for the plant's motion
    /// alone: there a plant may leave unwritten, as the buffer held them,
    /// the terms its own [`Plant::constrained_motion_into`],
    /// [`Plant::input_force_into`] and [`Plant::position_rate_into`] do not
    /// read. A plant may ignore the hint.
    ///
    /// The closed loop reads `C` only through `C q'` (in (1) and computed
    /// torque's model term) and `G` only in `C q' + G`, and it evaluates
    /// with every base but [`Base::Fresh`]: there a plant for which `C` is
    /// costly may write `c` zero with `g` holding the whole `C q' + G`, so
    /// that (1) gives the same `nu'` and `lambda` to rounding. A fresh
    /// evaluation, whose caller may read the matrix, writes `C` and `G`.
    ///
    /// Fails with [`crate::Error::Singular`] (time unset) where the reduction
    /// breaks down, such as `H(q)` at `theta = pi/2` for the trolley. On
    /// error `out` is left undefined.
    fn evaluate_into(
        &self,
        base: Base<'_, Self::Precomputed>,
        pos: &OVector<f64, S::P>,
        nu: &OVector<f64, S::R>,
        data: &mut Self::Data,
        out: &mut Terms<S>,
    ) -> Result<()>;

    /// `C(q, q') x` at the state `terms` was evaluated at (N m or N for `x`
    /// in rad/s or m/s), into `out`, with `data` as buffers: for a reader of
    /// a product of the Coriolis matrix (Slotine and Li's `C q'_r`), which
    /// needs no matrix. The default multiplies `terms.c`, and so asks for
    /// terms of a fresh evaluation ([`Base::Fresh`]); a plant whose `C`
    /// costs more than the product overrides it (a URDF robot: Newton-Euler
    /// with two velocities, `O(n)` against the matrix's `O(n^2)`; the n-link
    /// arm: from its point masses' Jacobians, `O(n^2)` against `O(n^3)`).
    #[inline]
    fn coriolis_product_into(
        &self,
        terms: &Terms<S>,
        x: &OVector<f64, S::N>,
        data: &mut Self::Data,
        out: &mut OVector<f64, S::N>,
    ) -> Result<()> {
        let _ = data;
        terms.c.mul_to(x, out);
        Ok(())
    }

    /// A fresh evaluation ([`Base::Fresh`]) by value, a new buffer of terms,
    /// with `data` as the evaluation's buffers (its warm start): the hints
    /// of [`Plant::evaluate_into`] serve the loop's in-place path alone.
    #[inline(always)]
    fn terms_at(
        &self,
        pos: &OVector<f64, S::P>,
        nu: &OVector<f64, S::R>,
        data: &mut Self::Data,
    ) -> Result<Terms<S>> {
        let mut out = Terms::zeros(&self.dims());
        self.evaluate_into(Base::Fresh, pos, nu, data, &mut out)?;
        Ok(out)
    }

    /// A fresh evaluation by value, with fresh [`Plant::Data`]: for a caller
    /// that evaluates the plant now and then (a check, an estimate, a test).
    /// A plant with a warm start starts from its initial state here.
    fn evaluate(&self, pos: &OVector<f64, S::P>, nu: &OVector<f64, S::R>) -> Result<Terms<S>> {
        self.terms_at(pos, nu, &mut self.data())
    }

    /// The rate of the position state for velocity `nu` at the position that
    /// produced `terms`, into `out`: `nu` itself (holonomic) or `W nu`
    /// (nonholonomic), which is the default. A mixed plant, whose position
    /// is `q` without the coordinates its holonomic constraint completes,
    /// says which rows of `W nu` those are (the default writes NaN, which
    /// stops a run as diverged).
    #[inline(always)]
    fn position_rate_into(
        &self,
        terms: &Terms<S>,
        nu: &OVector<f64, S::R>,
        out: &mut OVector<f64, S::P>,
    ) {
        match Self::KIND {
            ConstraintKind::Holonomic => {
                for i in 0..out.nrows() {
                    out[i] = nu[i];
                }
            }
            ConstraintKind::Nonholonomic => {
                for i in 0..out.nrows() {
                    out[i] = row_times(&terms.w, i, nu);
                }
            }
            ConstraintKind::Mixed { .. } => out.fill(f64::NAN),
        }
    }

    /// The generalized force `B tau` of the input `tau` at `terms`, into
    /// `out`. A plant whose `B` is the identity copies `tau` (IEEE
    /// arithmetic cannot drop the products with its zeros on its own).
    #[inline(always)]
    fn input_force_into(
        &self,
        terms: &Terms<S>,
        tau: &OVector<f64, S::M>,
        out: &mut OVector<f64, S::N>,
    ) {
        terms.b.mul_to(tau, out);
    }

    /// `(nu', lambda)` of (1) on the constraint at `terms`, into `nu_dot` and
    /// `lambda` with the buffers of `ws`; `false` where the system is
    /// singular. `lambda = None` asks for the motion alone (a later stage of
    /// a step under a held torque, and the first stage of a substep after
    /// the first: nothing reads their force), which a closed form may
    /// compute without the force. The default is the general
    /// solve [`MotionWorkspace::solve`]; a plant whose `W`, `W'` and `J` have
    /// known zeros overrides it with the closed form (IEEE arithmetic cannot
    /// drop a product with a zero on its own).
    #[inline(always)]
    fn constrained_motion_into(
        &self,
        terms: &Terms<S>,
        f: &OVector<f64, S::N>,
        feed: &OVector<f64, S::C>,
        ws: &mut MotionWorkspace<S>,
        nu_dot: &mut OVector<f64, S::R>,
        lambda: Option<&mut OVector<f64, S::C>>,
    ) -> bool {
        ws.solve(terms, f, feed, nu_dot, lambda)
    }

    /// The reduced state read off a measured full state `(q, q')`, without
    /// checking the constraint (a controller on real hardware reads what its
    /// sensors give): `(q1, q1')` or `(q, z')`.
    fn measure(&self, q: &OVector<f64, S::N>, qdot: &OVector<f64, S::N>)
        -> Result<ReducedState<S>>;

    /// The reduced state of a full initial state `(q, q')`, checking that it
    /// lies on the constraint. Errors name the fields `plant.q0`, `plant.qdot0`.
    fn reduce(&self, q: &OVector<f64, S::N>, qdot: &OVector<f64, S::N>) -> Result<ReducedState<S>>;

    /// The ranges the plant's description gives its position-state
    /// coordinates and reduced velocities (a URDF's joint limits), which a
    /// bounds estimate samples by default. Most plants give none.
    fn state_limits(&self) -> StateLimits {
        StateLimits::default()
    }

    /// The terms at a measured full position `q` that need not lie on the
    /// plant's constraint, with the reduced state `(pos, nu)` read off it
    /// ([`Plant::measure`]), into `out`: a controller's model of another
    /// plant (its surface off the robot's) evaluated where the robot is.
    /// The default evaluates afresh at `(pos, nu)`, completing `q` on the
    /// plant's own constraint; a plant whose terms are defined off it
    /// overrides it to evaluate at `q` itself (`W` then spans the null space
    /// of `J(q)`).
    fn evaluate_measured_into(
        &self,
        q: &OVector<f64, S::N>,
        pos: &OVector<f64, S::P>,
        nu: &OVector<f64, S::R>,
        data: &mut Self::Data,
        out: &mut Terms<S>,
    ) -> Result<()> {
        let _ = q;
        self.evaluate_into(Base::Fresh, pos, nu, data, out)
    }

    /// The signed value `h(q)` of the plant's holonomic constraint at a full
    /// position `q` that need not lie on it (a measured position, for a
    /// controller whose model's surface is not the robot's), into `out`, in
    /// the unit of `h` (m for a URDF plane, m^2 for the two-link arm's
    /// circle); `terms` are this plant's terms at the reduced state read off
    /// `q` ([`Plant::measure`]), `data` buffers. The default is the first
    /// order `J(q_c) (q - q_c)` about the plant's own completion `q_c =
    /// terms.q`, exact for a linear constraint and zero for a nonholonomic
    /// plant (whose `q_c` is `q`); a plant with `h` in closed form overrides it.
    fn constraint_value_into(
        &self,
        q: &OVector<f64, S::N>,
        terms: &Terms<S>,
        data: &mut Self::Data,
        out: &mut OVector<f64, S::C>,
    ) -> Result<()> {
        let _ = data;
        for a in 0..out.nrows() {
            let mut acc = 0.0;
            for i in 0..q.nrows() {
                acc += terms.j[(a, i)] * (q[i] - terms.q[i]);
            }
            out[a] = acc;
        }
        Ok(())
    }

    /// How far `terms` is off the constraint: `|h(q)| + |J q'|` (holonomic)
    /// or `|J q'|` (nonholonomic), with `data` as buffers. Zero to rounding
    /// along every run.
    fn residual(&self, terms: &Terms<S>, data: &mut Self::Data) -> Result<f64>;
}

/// Row `k` of `w` times `nu` in nalgebra's order (`w_k0 nu_0`, then `+ w_kj
/// nu_j`), so that a row of `W nu` computed alone is the product's, to the
/// bit.
#[inline(always)]
pub(crate) fn row_times<N: Dim, R: Dim>(
    w: &OMatrix<f64, N, R>,
    k: usize,
    nu: &OVector<f64, R>,
) -> f64
where
    DefaultAllocator: Allocator<N, R> + Allocator<R>,
{
    let mut acc = w[(k, 0)] * nu[0];
    for j in 1..nu.nrows() {
        acc += w[(k, j)] * nu[j];
    }
    acc
}

/// Limits a plant's description gives its state, per coordinate.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateLimits {
    /// Per position-state coordinate, `(low, high)` (rad or m) where the
    /// description gives it; empty where it gives none at all.
    pub position: Vec<Option<(f64, f64)>>,
    /// Per reduced velocity, the largest `|nu_i|` (rad/s or m/s) where the
    /// description gives it; empty where it gives none at all.
    pub velocity: Vec<Option<f64>>,
}

/// Largest allowed `|h(q0)|`, `|J q0'|` of an initial state.
pub const INITIAL_STATE_TOL: f64 = 1e-9;

/// [`MotionWorkspace::solve`] by value, in buffers allocated here; `None`
/// where its matrix is singular.
pub fn constrained_motion<S: Sizes>(
    terms: &Terms<S>,
    f: &OVector<f64, S::N>,
    feed: &OVector<f64, S::C>,
) -> Option<AccelerationAndForce<S>>
where
    DefaultAllocator: SizesAllocator<S>,
{
    let (n, r) = terms.w.shape_generic();
    let mut ws = MotionWorkspace::new(n, r);
    let mut nu_dot = OVector::zeros_generic(r, U1);
    let mut lambda = OVector::zeros_generic(feed.shape_generic().0, U1);
    ws.solve(terms, f, feed, &mut nu_dot, Some(&mut lambda))
        .then_some((nu_dot, lambda))
}

impl<S: Sizes> MotionWorkspace<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Solves (1) on the constraint for the reduced acceleration `nu'` and the
    /// multiplier `lambda`, given the applied generalized force
    /// `f + J^T diag(feed - 1) lambda` (`feed = 1`: a known force `f = B tau - d`;
    /// `feed = 1 + K_lambda`: the continuous loop's force feedback):
    /// `[D W, -J^T diag(feed)] [nu'; lambda] = f - D W' nu - C q' - G`, into
    /// `nu_dot` and `lambda` (`None`, for a caller that asks for the motion
    /// alone: the force is not kept, the Cholesky path computing it into a
    /// buffer of its own) with these buffers, nothing allocated.
    ///
    /// Where `W = [I; A]` (a holonomic reduction) and `n > 6`, through the Cholesky factor of
    /// `D` and the `l x l` operational-space system `J D^-1 J^T diag(feed)`
    /// (`O(n^3 / 6 + n^2 l)`, [`structured::operational_space_solve`]); otherwise,
    /// or where `D` is not positive definite, by elimination of that matrix.
    ///
    /// `false` when that matrix is singular. Requires `R + C = N`.
    #[inline]
    pub fn solve(
        &mut self,
        terms: &Terms<S>,
        f: &OVector<f64, S::N>,
        feed: &OVector<f64, S::C>,
        nu_dot: &mut OVector<f64, S::R>,
        mut lambda: Option<&mut OVector<f64, S::C>>,
    ) -> bool {
        // the workspace's buffers, by the names the steps below use
        let ws = self;
        let n = terms.w.nrows();
        terms.w_dot.mul_to(&terms.nu, &mut ws.wdnu);
        terms.d.mul_to(&ws.wdnu, &mut ws.dwdnu);
        terms.c.mul_to(&terms.qdot, &mut ws.cqdot);
        for i in 0..n {
            ws.rhs[i] = f[i] - ws.dwdnu[i] - ws.cqdot[i] - terms.g[i];
        }
        // W = [I; A]: D by Cholesky and the l x l operational-space system, in
        // place of the n x n elimination (the elimination where that fails, up to
        // six coordinates, where it costs less, and where D W and J^T are far
        // apart in scale, where its relative pivot test says what is singular).
        let blocks = structured::Blocks::of(&terms.w).filter(|b| {
            n > 6 && structured::comparable_scales(&terms.d, &terms.w, b, &terms.j, feed)
        });
        if let Some(blocks) = blocks {
            ws.a.copy_from(&terms.d);
            if structured::cholesky_in_place(&mut ws.a) {
                ws.wdnu.copy_from(&ws.rhs);
                let (a, y, x) = (&ws.a, &mut ws.dw, &mut ws.wdnu);
                let lam = match lambda.as_deref_mut() {
                    Some(lam) => lam,
                    None => &mut ws.lambda,
                };
                if structured::operational_space_solve(a, &terms.j, feed, x, y, lam) {
                    let mut k = 0;
                    for (i, &xi) in x.iter().enumerate() {
                        if blocks.rest().get(k) == Some(&i) {
                            k += 1;
                        } else {
                            nu_dot[i - k] = xi;
                        }
                    }
                    return true;
                }
            }
        }
        ws.eliminate(terms, |i, k| -terms.j[(k, i)] * feed[k], nu_dot, lambda)
    }

    /// [`MotionWorkspace::solve`] where the force loop acts along other
    /// directions than `J^T`: `[D W, -g] [nu'; lambda] = f - D W' nu - C q' -
    /// G`, the multiplier's generalized force `g lambda` (`g = J^T + J_m^T
    /// diag(feed - 1)` for a controller whose model's `J_m` is not the
    /// plant's), by elimination; `false` where the matrix is singular.
    pub fn solve_along(
        &mut self,
        terms: &Terms<S>,
        f: &OVector<f64, S::N>,
        g: &OMatrix<f64, S::N, S::C>,
        nu_dot: &mut OVector<f64, S::R>,
        lambda: &mut OVector<f64, S::C>,
    ) -> bool {
        let ws = self;
        terms.w_dot.mul_to(&terms.nu, &mut ws.wdnu);
        terms.d.mul_to(&ws.wdnu, &mut ws.dwdnu);
        terms.c.mul_to(&terms.qdot, &mut ws.cqdot);
        for i in 0..f.nrows() {
            ws.rhs[i] = f[i] - ws.dwdnu[i] - ws.cqdot[i] - terms.g[i];
        }
        ws.eliminate(terms, |i, k| -g[(i, k)], nu_dot, Some(lambda))
    }

    /// Solves `[D W, col] x = rhs` (the right-hand side in `self.rhs`, the
    /// multiplier's columns `col(i, k)`) by elimination into `nu_dot` and
    /// `lambda`, where one is given.
    #[inline(always)]
    fn eliminate(
        &mut self,
        terms: &Terms<S>,
        col: impl Fn(usize, usize) -> f64,
        nu_dot: &mut OVector<f64, S::R>,
        lambda: Option<&mut OVector<f64, S::C>>,
    ) -> bool {
        let ws = self;
        let (n, rv) = terms.w.shape();
        crate::linalg::mul_to(&terms.d, &terms.w, &mut ws.dw);
        for j in 0..n {
            for i in 0..n {
                ws.a[(i, j)] = if j < rv {
                    ws.dw[(i, j)]
                } else {
                    col(i, j - rv)
                };
            }
        }
        if !solve_in_place(&mut ws.a, &mut ws.rhs) {
            return false;
        }
        for i in 0..rv {
            nu_dot[i] = ws.rhs[i];
        }
        if let Some(lambda) = lambda {
            for i in 0..lambda.nrows() {
                lambda[i] = ws.rhs[rv + i];
            }
        }
        true
    }
}
