//! What the planar Chaplygin plants share (the trolley and the knife edge of
//! [`super::vehicle`], the rolling disk of [`super::disk`]): every term is
//! a function of the heading `q[2]` through its sine and cosine, the two
//! outputs are coordinates of `q`, `C = 0` and `G = 0`, and there is no data
//! to keep. [`Plant`] is implemented once for all of them: each gives its
//! constraint, its reduction `H`, `H'`, its `D` and `B`, and where its
//! outputs are.

use super::{Base, ConstraintKind, MotionWorkspace, Plant, Terms, INITIAL_STATE_TOL};
use crate::dims::{Dims, Fixed};
use crate::error::{Error, Num, Result};
use crate::sincos::Angle;
use nalgebra::{SMatrix, SVector, Vector2};

/// The sizes of a planar Chaplygin plant: `N` coordinates (its position
/// state), two inputs, two outputs, `C` velocity constraints.
pub type PlanarSizes<const N: usize, const C: usize> = Fixed<N, 2, 2, C, N>;

/// The index of the heading in `q`.
const HEADING: usize = 2;

/// A planar Chaplygin plant of `N` coordinates and `C` constraints, by what
/// distinguishes it from the others.
pub trait PlanarChaplygin<const N: usize, const C: usize>: Clone + Send + Sync {
    /// The coordinates of `q` the outputs `z` are, in order.
    const OUTPUTS: [usize; 2];
    /// What an initial velocity off the constraint is said to do ("slips").
    const OFF: &'static str;
    /// What the constraint asks of an initial velocity, in words.
    const NEEDS: &'static str;

    /// `J(q)` from `(sin, cos)` of the heading.
    fn constraint(&self, s: f64, c: f64) -> SMatrix<f64, C, N>;

    /// Writes `D`, `B`, `J`, `W = H(q)` and `W'` (along `nu`) into `out`,
    /// from `(sin, cos)` of the heading; fails with [`Error::Singular`]
    /// where `H` is.
    fn reduction_into(
        &self,
        sc: (f64, f64),
        nu: &Vector2<f64>,
        out: &mut Terms<PlanarSizes<N, C>>,
    ) -> Result<()>;

    /// A closed form of [`Plant::constrained_motion_into`] at `terms` (from
    /// this plant), where one holds for these numbers: `Some` of its
    /// solution (`None` where the system is singular). `None` leaves it to
    /// the general solve, which is the default.
    fn closed_form_motion(
        &self,
        _terms: &Terms<PlanarSizes<N, C>>,
        _f: &SVector<f64, N>,
        _feed: &SVector<f64, C>,
    ) -> Option<Option<(Vector2<f64>, SVector<f64, C>)>> {
        None
    }

    /// Checks an initial position before its velocity is; the default
    /// accepts every position.
    fn check_start(&self, _q: &SVector<f64, N>) -> Result<()> {
        Ok(())
    }
}

/// `[a, b, ...]` with each number as messages show it.
fn list<'a>(v: impl IntoIterator<Item = &'a f64>) -> String {
    let shown: Vec<String> = v.into_iter().map(|&x| Num(x).to_string()).collect();
    format!("[{}]", shown.join(", "))
}

impl<Pl, const N: usize, const C: usize> Plant<PlanarSizes<N, C>> for Pl
where
    Pl: PlanarChaplygin<N, C>,
{
    const KIND: ConstraintKind = ConstraintKind::Nonholonomic;

    fn dims(&self) -> PlanarSizes<N, C> {
        Dims::fixed()
    }

    /// The heading with its sine and cosine.
    type Precomputed = Angle;

    #[inline(always)]
    fn precompute(&self, q: &SVector<f64, N>) -> Angle {
        Angle::new(q[HEADING])
    }

    type Data = ();

    fn data(&self) {}

    #[inline]
    fn evaluate_into(
        &self,
        base: Base<'_, Angle>,
        q: &SVector<f64, N>,
        nu: &Vector2<f64>,
        _: &mut (),
        out: &mut Terms<PlanarSizes<N, C>>,
    ) -> Result<()> {
        self.reduction_into(base.sin_cos(q[HEADING]), nu, out)?;
        out.q = *q;
        out.qdot = out.w * nu;
        out.c = SMatrix::zeros();
        out.g = SVector::zeros();
        let [a, b] = Pl::OUTPUTS;
        out.y = Vector2::new(q[a], q[b]);
        out.nu = *nu;
        Ok(())
    }

    #[inline(always)]
    fn constrained_motion_into(
        &self,
        terms: &Terms<PlanarSizes<N, C>>,
        f: &SVector<f64, N>,
        feed: &SVector<f64, C>,
        ws: &mut MotionWorkspace<PlanarSizes<N, C>>,
        nu_dot: &mut Vector2<f64>,
        lambda: Option<&mut SVector<f64, C>>,
    ) -> bool {
        match self.closed_form_motion(terms, f, feed) {
            Some(Some((a, l))) => {
                *nu_dot = a;
                if let Some(lambda) = lambda {
                    *lambda = l;
                }
                true
            }
            Some(None) => false,
            None => ws.solve(terms, f, feed, nu_dot, lambda),
        }
    }

    fn measure(
        &self,
        q: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, Vector2<f64>)> {
        let [a, b] = Pl::OUTPUTS;
        Ok((*q, Vector2::new(qdot[a], qdot[b])))
    }

    fn reduce(
        &self,
        q: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, Vector2<f64>)> {
        self.check_start(q)?;
        let (s, c) = crate::sincos::sin_cos(q[HEADING]);
        let jq = self.constraint(s, c) * qdot;
        if !(jq.norm() <= INITIAL_STATE_TOL) {
            return Err(Error::config(
                "plant.qdot0",
                format!(
                    "{} {}: J q0' = {} (needs {})",
                    list(qdot.iter()),
                    Pl::OFF,
                    list(jq.iter()),
                    Pl::NEEDS
                ),
            ));
        }
        self.measure(q, qdot)
    }

    fn residual(&self, terms: &Terms<PlanarSizes<N, C>>, _: &mut ()) -> Result<f64> {
        Ok((terms.j * terms.qdot).norm())
    }
}
