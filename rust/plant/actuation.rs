//! The torques that give a generalized force under rolling constraints: the
//! solution of `[B, J_n^T] (tau; w) = f`, where `J_n` is the last `l_n` rows
//! of a plant's `J` (its nonholonomic ones) and `w` the part of `f` the
//! ground's reaction carries. The controller's torque rule
//! ([`crate::controller::actuate_into`]) and the check of a plant at its
//! start ([`super::check_plant`]) both solve it here.

use super::Terms;
use crate::dims::{Sizes, SizesAllocator};
use nalgebra::{DMatrix, DVector, DefaultAllocator, OVector};

/// `[B, J_n^T]` at `terms` into `a` (n x (m + l_n)), its last `rolling`
/// columns the transposed last rows of `J`.
pub fn rolling_actuation_matrix_into<S: Sizes>(
    terms: &Terms<S>,
    rolling: usize,
    a: &mut DMatrix<f64>,
) where
    DefaultAllocator: SizesAllocator<S>,
{
    let (n, m) = terms.b.shape();
    let c = terms.j.nrows();
    if a.shape() != (n, m + rolling) {
        *a = DMatrix::zeros(n, m + rolling);
    }
    for i in 0..n {
        for j in 0..m {
            a[(i, j)] = terms.b[(i, j)];
        }
        for k in 0..rolling {
            a[(i, m + k)] = terms.j[(c - rolling + k, i)];
        }
    }
}

/// Solves `[B, J_n^T] x = f` at `terms` for `x = (tau; w)` (`m + l_n`
/// entries) into `x`, with `a` and `rhs` as buffers (sized here on first
/// use): by elimination where the matrix is square, else the least-squares
/// solution of minimum norm. `false` where the square matrix is singular,
/// or the other's rank is short of its smaller side.
pub fn solve_rolling_actuation_into<S: Sizes>(
    terms: &Terms<S>,
    rolling: usize,
    f: &OVector<f64, S::N>,
    a: &mut DMatrix<f64>,
    rhs: &mut DVector<f64>,
    x: &mut DVector<f64>,
) -> bool
where
    DefaultAllocator: SizesAllocator<S>,
{
    rolling_actuation_matrix_into(terms, rolling, a);
    let (n, k) = a.shape();
    if rhs.len() != n {
        *rhs = DVector::zeros(n);
    }
    if x.len() != k {
        *x = DVector::zeros(k);
    }
    for i in 0..n {
        rhs[i] = f[i];
    }
    if n == k {
        if !crate::linalg::solve_in_place(a, rhs) {
            return false;
        }
        x.copy_from(rhs);
        return true;
    }
    // not square: the minimum-norm least-squares solution, by the SVD
    let scale = a.amax();
    let svd = a.clone().svd(true, true);
    let tol = scale * crate::linalg::SINGULAR_TOL;
    let rank = svd.singular_values.iter().filter(|&&s| s > tol).count();
    if rank < n.min(k) {
        return false;
    }
    match svd.solve(rhs, tol) {
        Ok(sol) => {
            x.copy_from(&sol);
            true
        }
        Err(_) => false,
    }
}

/// The generalized-force directions `[B, J_n^T]` at `terms` cannot produce:
/// per coordinate of `q`, its share of the left singular vector of the
/// smallest singular value, for an error that names the coordinates
/// (empty where the matrix has full row rank).
pub fn unreachable_directions<S: Sizes>(terms: &Terms<S>, rolling: usize) -> Vec<f64>
where
    DefaultAllocator: SizesAllocator<S>,
{
    let mut a = DMatrix::zeros(0, 0);
    rolling_actuation_matrix_into(terms, rolling, &mut a);
    let n = a.nrows();
    let scale = a.amax();
    let svd = a.svd(true, false);
    let Some(u) = svd.u else {
        return Vec::new();
    };
    let values = &svd.singular_values;
    let (mut best, mut at) = (f64::INFINITY, None);
    for (i, &s) in values.iter().enumerate() {
        if s < best {
            (best, at) = (s, Some(i));
        }
    }
    let full = values.len() >= n && best > scale * crate::linalg::SINGULAR_TOL;
    match at {
        Some(i) if !full => u.column(i).iter().copied().collect(),
        _ if values.len() < n => vec![1.0; n],
        _ => Vec::new(),
    }
}
