//! The numerical completion of a holonomic constraint: `q2` from `q1` by
//! Newton on `h(q1, q2) = 0`, started from the last solution, and the
//! reduction `L = [I; -J2^{-1} J1]` it gives. For plants whose completion
//! has no closed form (a plant written in Python with only `h`, a robot from
//! a URDF).

use crate::error::{Error, Result};
use crate::linalg::solve;
use nalgebra::{DMatrix, DVector};

/// Newton iterations before the completion gives up.
pub const MAX_NEWTON_STEPS: usize = 50;

/// A Newton step below this times `1 + |q|_max` ends the iteration.
pub const NEWTON_TOL: f64 = 1e-14;

/// The completion's start: the initial `q2`, where a run's Newton starts
/// ([`Completion::warm_start`]); the plant keeps it.
#[derive(Clone, Debug, PartialEq)]
pub struct Completion {
    start: Vec<f64>,
}

/// The completion's warm start, which a run owns (in its plant's
/// [`crate::plant::Plant::Data`]): the last `q2` found, where the next
/// Newton iteration starts (consecutive evaluations of a run are a step
/// apart), and the slope there, `dq2/dq1 = -J2^{-1} J1`, when the caller
/// gives it ([`WarmStart::set_slope`]): [`Completion::solve_into`] then
/// starts from the tangent's prediction, which leaves Newton one iteration
/// fewer to go.
#[derive(Debug, PartialEq)]
pub struct WarmStart {
    last: Vec<f64>,
    /// The `q1` of the last solution; empty when no slope is known.
    slope_q1: Vec<f64>,
    /// `dq2/dq1` at `slope_q1`, l x r, column by column.
    dq2_dq1: Vec<f64>,
}

// Written out so that `clone_from` reuses the buffers: a controller copies
// its warm start before every query.
impl Clone for WarmStart {
    fn clone(&self) -> Self {
        WarmStart {
            last: self.last.clone(),
            slope_q1: self.slope_q1.clone(),
            dq2_dq1: self.dq2_dq1.clone(),
        }
    }

    fn clone_from(&mut self, from: &Self) {
        self.last.clone_from(&from.last);
        self.slope_q1.clone_from(&from.slope_q1);
        self.dq2_dq1.clone_from(&from.dq2_dq1);
    }
}

impl Completion {
    /// A completion starting from `q2_start` (the initial state's `q2`).
    pub fn new(q2_start: Vec<f64>) -> Self {
        Completion { start: q2_start }
    }

    /// A warm start at the initial `q2`, with no slope: where a run starts.
    pub fn warm_start(&self) -> WarmStart {
        WarmStart {
            last: self.start.clone(),
            slope_q1: Vec::new(),
            dq2_dq1: Vec::new(),
        }
    }
}

impl WarmStart {
    /// This warm start with room for the slope at `r` independent
    /// coordinates, so that recording it ([`WarmStart::set_slope`]) allocates
    /// nothing, from a run's first step on.
    pub fn with_slope_room(mut self, r: usize) -> Self {
        self.slope_q1.reserve(r);
        self.dq2_dq1.reserve(self.last.len() * r);
        self
    }

    /// The last `q2` found.
    pub fn last_q2(&self) -> &[f64] {
        &self.last
    }

    /// Records `dq2/dq1` (l x r, `dq2_dq1(a, b)` its entries) at the solution
    /// the last solve found for `q1`, for the next solve to start from.
    pub fn set_slope(&mut self, q1: &[f64], dq2_dq1: impl Fn(usize, usize) -> f64) {
        let l = self.last.len();
        self.slope_q1.clear();
        self.slope_q1.extend_from_slice(q1);
        self.dq2_dq1.clear();
        self.dq2_dq1.extend(
            (0..q1.len())
                .flat_map(|b| (0..l).map(move |a| (a, b)))
                .map(|(a, b)| dq2_dq1(a, b)),
        );
    }
}

impl Completion {
    /// `q = (q1, q2)` with `h(q) = 0`, by Newton on `q2` from the last solution
    /// in `warm` (which then holds this one);
    /// `h_and_j(q)` gives `h(q)` (l entries) and `J(q)` (l x n), whose last l
    /// columns are `dh/dq2`.
    ///
    /// Fails with [`Error::Singular`] naming `dh/dq2` when that block is
    /// singular, or when Newton does not converge in [`MAX_NEWTON_STEPS`].
    pub fn solve(
        &self,
        warm: &mut WarmStart,
        q1: &[f64],
        mut h_and_j: impl FnMut(&DVector<f64>) -> Result<(DVector<f64>, DMatrix<f64>)>,
    ) -> Result<DVector<f64>> {
        let last = &mut warm.last;
        let (r, l) = (q1.len(), last.len());
        let mut q = DVector::<f64>::from_iterator(r + l, q1.iter().chain(last.iter()).copied());
        for _ in 0..MAX_NEWTON_STEPS {
            let (h, j) = h_and_j(&q)?;
            let j2 = j.view((0, r), (l, l)).into_owned();
            let step = solve(&j2, &h).ok_or(Error::Singular {
                matrix: "dh/dq2",
                t: f64::NAN,
            })?;
            for i in 0..l {
                q[r + i] -= step[i];
            }
            if step.amax() <= NEWTON_TOL * (1.0 + q.amax()) {
                last.copy_from_slice(&q.as_slice()[r..]);
                return Ok(q);
            }
        }
        Err(Error::Singular {
            matrix: "h(q1, q2) = 0 (Newton did not converge)",
            t: f64::NAN,
        })
    }
}

impl Completion {
    /// [`Completion::solve`] without allocating, for a caller that keeps its
    /// own buffers: `q2` (l entries) receives the solution, `step` (l
    /// entries) is scratch, and `newton_step(q2, step)` writes the Newton
    /// step `(dh/dq2)^{-1} h` at `(q1, q2)` into `step` (failing with
    /// [`Error::Singular`] where `dh/dq2` is singular). The iteration and its
    /// stopping rule are `solve`'s; it starts from the last solution in
    /// `warm` moved along the slope, where one is set
    /// ([`WarmStart::set_slope`]).
    pub fn solve_into(
        &self,
        warm: &mut WarmStart,
        q1: &[f64],
        q2: &mut [f64],
        step: &mut [f64],
        mut newton_step: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
    ) -> Result<()> {
        q2.copy_from_slice(&warm.last);
        if warm.slope_q1.len() == q1.len() {
            let l = q2.len();
            for (b, (x, x0)) in q1.iter().zip(&warm.slope_q1).enumerate() {
                let dq1 = x - x0;
                for (a, y) in q2.iter_mut().enumerate() {
                    *y += warm.dq2_dq1[b * l + a] * dq1;
                }
            }
        }
        // A NaN anywhere makes the largest entry NaN, so that it never passes.
        let amax = |v: &[f64]| {
            v.iter().fold(0.0f64, |m, x| {
                if m.is_nan() || x.is_nan() {
                    f64::NAN
                } else {
                    m.max(x.abs())
                }
            })
        };
        let q1_max = amax(q1);
        for _ in 0..MAX_NEWTON_STEPS {
            newton_step(q2, step)?;
            for (x, s) in q2.iter_mut().zip(step.iter()) {
                *x -= s;
            }
            if amax(step) <= NEWTON_TOL * (1.0 + q1_max.max(amax(q2))) {
                warm.last.copy_from_slice(q2);
                return Ok(());
            }
        }
        Err(Error::Singular {
            matrix: "h(q1, q2) = 0 (Newton did not converge)",
            t: f64::NAN,
        })
    }
}

/// The reduction `L = [I; -J2^{-1} J1]` of `J = [J1, J2]` (l x n, `J2` the
/// last l columns): `q' = L q1'` keeps `J q' = 0`.
pub fn reduction_basis(j: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let (l, n) = j.shape();
    let r = n - l;
    let j2 = j.view((0, r), (l, l)).into_owned();
    let mut w = DMatrix::<f64>::zeros(n, r);
    for k in 0..r {
        w[(k, k)] = 1.0;
        let col = j.column(k).into_owned();
        let x = solve(&j2, &col).ok_or(Error::Singular {
            matrix: "dh/dq2",
            t: f64::NAN,
        })?;
        for i in 0..l {
            w[(r + i, k)] = -x[i];
        }
    }
    Ok(w)
}

/// The time derivative of `W(pos)` along the motion `pos' = rate`, by central
/// differences with a step of `fd_step` relative to the position's scale:
/// for a plant that does not give `W'` itself.
pub fn derivative_along(
    pos: &[f64],
    rate: &[f64],
    fd_step: f64,
    (rows, cols): (usize, usize),
    mut w: impl FnMut(&[f64]) -> Result<DMatrix<f64>>,
) -> Result<DMatrix<f64>> {
    let speed = rate.iter().map(|x| x * x).sum::<f64>().sqrt();
    if speed == 0.0 {
        return Ok(DMatrix::zeros(rows, cols));
    }
    let scale = pos.iter().fold(1.0f64, |a, x| a.max(x.abs()));
    let eps = fd_step * scale;
    let shifted = |sign: f64| -> Vec<f64> {
        pos.iter()
            .zip(rate)
            .map(|(p, r)| p + sign * eps * r / speed)
            .collect()
    };
    let wp = w(&shifted(1.0))?;
    let wm = w(&shifted(-1.0))?;
    Ok((wp - wm) * (speed / (2.0 * eps)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The circle `q1^2 + q2^2 = 4`, completed from `q2 = 1` on the upper branch.
    #[test]
    fn newton_finds_the_branch_it_starts_on_and_l_is_tangent() {
        let c = Completion::new(vec![1.0]);
        let mut warm = c.warm_start();
        let circle = |q: &DVector<f64>| {
            Ok((
                DVector::from_element(1, q[0] * q[0] + q[1] * q[1] - 4.0),
                DMatrix::from_row_slice(1, 2, &[2.0 * q[0], 2.0 * q[1]]),
            ))
        };
        let q = c.solve(&mut warm, &[1.2], circle).unwrap();
        assert!((q[1] - (4.0f64 - 1.44).sqrt()).abs() < 1e-14);
        assert_eq!(warm.last_q2(), &[q[1]]);
        let j = DMatrix::from_row_slice(1, 2, &[2.0 * q[0], 2.0 * q[1]]);
        let l = reduction_basis(&j).unwrap();
        assert!((&j * &l).amax() < 1e-15);
        // At q2 = 0 the constraint cannot be solved for q2.
        let c0 = Completion::new(vec![0.0]);
        assert!(matches!(
            c0.solve(&mut c0.warm_start(), &[2.0], circle),
            Err(Error::Singular {
                matrix: "dh/dq2",
                ..
            })
        ));
        assert_eq!(c.warm_start().last_q2(), &[1.0]);
    }

    #[test]
    fn the_derivative_along_the_motion_is_the_chain_rule() {
        // W(p) = [[sin p0], [p0 p1]] along rate (0.3, -0.2): W' = [[0.3 cos p0], [0.3 p1 - 0.2 p0]]
        let w = |p: &[f64]| Ok(DMatrix::from_column_slice(2, 1, &[p[0].sin(), p[0] * p[1]]));
        let (p, rate) = ([0.7, 1.1], [0.3, -0.2]);
        let d = derivative_along(&p, &rate, 1e-6, (2, 1), w).unwrap();
        assert!((d[0] - 0.3 * 0.7f64.cos()).abs() < 1e-9);
        assert!((d[1] - (0.3 * 1.1 - 0.2 * 0.7)).abs() < 1e-9);
    }
}
