//! Linear algebra shaped by the closed loop's structure: the inertia `D` is
//! symmetric positive definite (factored by Cholesky, in place), the
//! constraint has few rows `l` (the constrained motion through the `l x l`
//! operational-space system `J D^-1 J^T`), and a holonomic reduction is
//! `W = [I; A]` up to the order of its rows (`A` is `l x r`), so that `D W`,
//! `W^T M W` and `W^T W` cost `O(n^2 l)`, not `O(n^2 r)`.
//!
//! Every function works on any nalgebra dimension, fixed (on the stack) or
//! dynamic, and allocates nothing.

use super::{identity_rows, MAX_OTHER_ROWS, SINGULAR_TOL};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector};

/// The rows of `W = [I; A]` that are not the identity's, in order, with their
/// number `l`: where `W`'s row `rest[k]` is row `k` of `A`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Blocks {
    rest: [usize; MAX_OTHER_ROWS],
    l: usize,
}

impl Blocks {
    /// The blocks of `w` (`n x r`) when it is `[I; A]` with `n - r` rows
    /// besides the identity's (at most 8), the identity's rows `e_0 .. e_{r-1}`
    /// in order wherever they sit; `None` otherwise.
    pub fn of<N: Dim, R: Dim>(w: &OMatrix<f64, N, R>) -> Option<Blocks>
    where
        DefaultAllocator: Allocator<N, R>,
    {
        let (n, r) = w.shape();
        let l = n.checked_sub(r)?;
        identity_rows(w, l).map(|rest| Blocks { rest, l })
    }

    /// The rows of `A` in `W`.
    pub fn rest(&self) -> &[usize] {
        &self.rest[..self.l]
    }

    /// The row of `W` that is the identity's row `j` (the `j`-th tracked
    /// coordinate): the `j`-th row not among [`Blocks::rest`].
    #[inline]
    fn tracked(&self, n: usize) -> impl Iterator<Item = usize> + '_ {
        let mut k = 0;
        (0..n).filter(move |&i| {
            if k < self.l && self.rest[k] == i {
                k += 1;
                false
            } else {
                true
            }
        })
    }
}

/// Whether the columns `D W` and `J^T diag(feed)` of the constrained system
/// are within 1e8 of each other in scale (`D`'s largest diagonal entry bounds
/// its entries where it is positive definite): where they are not, only the
/// elimination of the whole system tells a singular one.
pub fn comparable_scales<N: Dim, R: Dim, C: Dim>(
    d: &OMatrix<f64, N, N>,
    w: &OMatrix<f64, N, R>,
    b: &Blocks,
    j: &OMatrix<f64, C, N>,
    feed: &OVector<f64, C>,
) -> bool
where
    DefaultAllocator: Allocator<N, N> + Allocator<N, R> + Allocator<C, N> + Allocator<C>,
{
    let n = d.nrows();
    let dmax = (0..n).fold(0.0_f64, |s, i| s.max(d[(i, i)].abs()));
    let wmax = b.rest().iter().fold(1.0_f64, |s, &row| {
        (0..w.ncols()).fold(s, |s, c| s.max(w[(row, c)].abs()))
    });
    let jmax = (0..j.nrows()).fold(0.0_f64, |s, i| {
        (0..n).fold(s, |s, c| s.max((j[(i, c)] * feed[i]).abs()))
    });
    let (x, y) = (dmax * wmax, jmax);
    x <= y * 1e8 && y <= x * 1e8
}

/// Factors the symmetric positive definite `m` as `L L^T` in place: its lower
/// triangle becomes `L` (only the lower triangle is read; the strict upper one
/// is left as it was). `false` where a pivot is not above [`SINGULAR_TOL`]
/// times the largest diagonal entry (`m` not positive definite to working
/// precision) or an entry is not finite; `m` is then undefined.
#[inline]
pub fn cholesky_in_place<N: Dim>(m: &mut OMatrix<f64, N, N>) -> bool
where
    DefaultAllocator: Allocator<N, N>,
{
    let n = m.nrows();
    let scale = (0..n).fold(0.0_f64, |s, i| s.max(m[(i, i)]));
    if !(scale.is_finite() && scale > 0.0) {
        return false;
    }
    let tol = scale * SINGULAR_TOL;
    let a = m.as_mut_slice();
    // Right-looking, column by column as it is stored: each column below the
    // diagonal updated in one contiguous pass.
    for k in 0..n {
        let d = a[k + k * n];
        if !(d > tol && d.is_finite()) {
            return false;
        }
        let lkk = d.sqrt();
        a[k + k * n] = lkk;
        let inv = 1.0 / lkk;
        for v in &mut a[k * n + k + 1..(k + 1) * n] {
            *v *= inv;
        }
        let (left, right) = a.split_at_mut((k + 1) * n);
        let col_k = &left[k * n..];
        for (jj, column) in right.chunks_exact_mut(n).enumerate() {
            let j = k + 1 + jj;
            let ljk = col_k[j];
            if ljk != 0.0 {
                for (mij, &lik) in column[j..].iter_mut().zip(&col_k[j..]) {
                    *mij -= lik * ljk;
                }
            }
        }
    }
    true
}

/// Solves `L L^T x = b` in place (`x` holds `b` on entry), `l` the factor
/// [`cholesky_in_place`] left in its lower triangle.
#[inline]
pub fn cholesky_solve_in_place<N: Dim>(l: &OMatrix<f64, N, N>, x: &mut OVector<f64, N>)
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let n = l.nrows();
    solve_factored(l.as_slice(), x.as_mut_slice(), n);
}

/// `L L^T x = b` on column-major slices: `L y = b` by columns, then `L^T x = y`
/// by dot products with the columns.
#[inline]
fn solve_factored(l: &[f64], x: &mut [f64], n: usize) {
    for k in 0..n {
        let xk = x[k] / l[k + k * n];
        x[k] = xk;
        if xk != 0.0 {
            for (xi, &lik) in x[k + 1..n].iter_mut().zip(&l[k * n + k + 1..(k + 1) * n]) {
                *xi -= lik * xk;
            }
        }
    }
    for k in (0..n).rev() {
        let mut acc = x[k];
        for (&lik, &xi) in l[k * n + k + 1..(k + 1) * n].iter().zip(&x[k + 1..n]) {
            acc -= lik * xi;
        }
        x[k] = acc / l[k + k * n];
    }
}

/// The constrained acceleration through the operational-space system: with
/// `chol` the Cholesky factor of `D` ([`cholesky_in_place`]), `j` the
/// constraint's `l x n` Jacobian and `x` holding the force `b` on entry,
/// solves `D q'' = b + J^T diag(feed) lambda` with `J q'' = 0` for `lambda`
/// (an `l x l` system `J D^-1 J^T diag(feed)`) and leaves `q''` in `x`.
/// `y` is scratch of `n x r` with `r >= l` (its first `l` columns become
/// `D^-1 J^T`). `false` where `l > r`, `l` exceeds 8 or the `l x l` system is
/// singular. Costs `(l + 1)` pairs of triangular solves, `O(n^2 l)`.
#[inline]
pub fn operational_space_solve<N: Dim, R: Dim, C: Dim>(
    chol: &OMatrix<f64, N, N>,
    j: &OMatrix<f64, C, N>,
    feed: &OVector<f64, C>,
    x: &mut OVector<f64, N>,
    y: &mut OMatrix<f64, N, R>,
    lambda: &mut OVector<f64, C>,
) -> bool
where
    DefaultAllocator:
        Allocator<N, N> + Allocator<C, N> + Allocator<N, R> + Allocator<N> + Allocator<C>,
{
    let (l, n) = j.shape();
    if l > y.ncols() || l > MAX_OTHER_ROWS {
        return false;
    }
    let lf = chol.as_slice();
    solve_factored(lf, x.as_mut_slice(), n);
    let ys = y.as_mut_slice();
    for k in 0..l {
        let col = &mut ys[k * n..(k + 1) * n];
        for (i, v) in col.iter_mut().enumerate() {
            *v = j[(k, i)];
        }
        solve_factored(lf, col, n);
    }
    // S = J D^-1 J^T diag(feed), t = -J D^-1 b; S lambda = t.
    let mut s = [[0.0; MAX_OTHER_ROWS]; MAX_OTHER_ROWS];
    let mut t = [0.0; MAX_OTHER_ROWS];
    for i in 0..l {
        let mut ti = 0.0;
        for c in 0..n {
            ti -= j[(i, c)] * x[c];
        }
        t[i] = ti;
        for (k, sik) in s[i][..l].iter_mut().enumerate() {
            let col = &ys[k * n..(k + 1) * n];
            let mut e = 0.0;
            for c in 0..n {
                e += j[(i, c)] * col[c];
            }
            *sik = e * feed[k];
        }
    }
    if !small_solve(&mut s, &mut t, l) {
        return false;
    }
    for k in 0..l {
        lambda[k] = t[k];
        let g = t[k] * feed[k];
        if g != 0.0 {
            for (xi, &yk) in x.as_mut_slice().iter_mut().zip(&ys[k * n..(k + 1) * n]) {
                *xi += yk * g;
            }
        }
    }
    true
}

/// Gaussian elimination with partial pivoting on an `l x l` system held in
/// fixed arrays (`l <= 8`), with [`SINGULAR_TOL`]'s relative test.
fn small_solve(
    s: &mut [[f64; MAX_OTHER_ROWS]; MAX_OTHER_ROWS],
    t: &mut [f64; MAX_OTHER_ROWS],
    l: usize,
) -> bool {
    let scale = s[..l]
        .iter()
        .flat_map(|row| row[..l].iter())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    if !(scale.is_finite() && scale > 0.0) {
        return false;
    }
    if l == 1 {
        t[0] /= s[0][0];
        return true;
    }
    let tol = scale * SINGULAR_TOL;
    for k in 0..l {
        let p = (k..l)
            .max_by(|&a, &b| s[a][k].abs().total_cmp(&s[b][k].abs()))
            .unwrap_or(k);
        if !(s[p][k].abs() > tol) {
            return false;
        }
        s.swap(k, p);
        t.swap(k, p);
        let (top, below) = s.split_at_mut(k + 1);
        let pivot_row = &top[k];
        for (ii, row) in below[..l - k - 1].iter_mut().enumerate() {
            let f = row[k] / pivot_row[k];
            if f != 0.0 {
                for (x, &y) in row[k + 1..l].iter_mut().zip(&pivot_row[k + 1..l]) {
                    *x -= f * y;
                }
                t[k + 1 + ii] -= f * t[k];
            }
        }
    }
    for k in (0..l).rev() {
        let mut acc = t[k];
        for c in k + 1..l {
            acc -= s[k][c] * t[c];
        }
        t[k] = acc / s[k][k];
    }
    true
}

/// `out = X W` by blocks for `X` of `k x n` (`W = [I; A]`, blocks `b`):
/// `X`'s column of the `j`-th tracked coordinate plus its columns of `A`'s
/// rows weighted by `A`'s column `j`; `O(k r (l + 1))`.
pub fn mul_by_blocks<K: Dim, N: Dim, R: Dim>(
    x: &OMatrix<f64, K, N>,
    w: &OMatrix<f64, N, R>,
    b: &Blocks,
    out: &mut OMatrix<f64, K, R>,
) where
    DefaultAllocator: Allocator<K, N> + Allocator<N, R> + Allocator<K, R>,
{
    let (k, n) = x.shape();
    for (j, t) in b.tracked(n).enumerate() {
        for i in 0..k {
            let mut e = x[(i, t)];
            for &row in b.rest() {
                e += x[(i, row)] * w[(row, j)];
            }
            out[(i, j)] = e;
        }
    }
}

/// `out = W^T X` by blocks for `X` of `n x k` (`W = [I; A]`, blocks `b`):
/// `X`'s tracked rows plus `A^T` times its rows of `A`; `O(r k l)`. With
/// `X = M` and then [`mul_by_blocks`] this is `W^T M W`.
pub fn transpose_mul_by_blocks<N: Dim, R: Dim, K: Dim>(
    w: &OMatrix<f64, N, R>,
    x: &OMatrix<f64, N, K>,
    b: &Blocks,
    out: &mut OMatrix<f64, R, K>,
) where
    DefaultAllocator: Allocator<N, R> + Allocator<N, K> + Allocator<R, K>,
{
    let (n, k) = x.shape();
    for jc in 0..k {
        for (i, t) in b.tracked(n).enumerate() {
            let mut e = x[(t, jc)];
            for &row in b.rest() {
                e += w[(row, i)] * x[(row, jc)];
            }
            out[(i, jc)] = e;
        }
    }
}

/// `out = W^T W = I + A^T A` by blocks; `O(r^2 l)`.
pub fn gram_by_blocks<N: Dim, R: Dim>(
    w: &OMatrix<f64, N, R>,
    b: &Blocks,
    out: &mut OMatrix<f64, R, R>,
) where
    DefaultAllocator: Allocator<N, R> + Allocator<R, R>,
{
    let r = w.ncols();
    for jc in 0..r {
        for i in 0..r {
            let mut e = f64::from(u8::from(i == jc));
            for &row in b.rest() {
                e += w[(row, i)] * w[(row, jc)];
            }
            out[(i, jc)] = e;
        }
    }
}

/// `out = W^T M W` for `M` of `n x n`, in the buffers `wt` and `wtm` (`r x n`):
/// by blocks where `W = [I; A]` (`W^T M` as `M`'s tracked rows plus `A^T`
/// times its rows of `A`, then the same on the right, `O(n r l)`), by dense
/// products otherwise.
#[inline]
pub fn congruence_into<N: Dim, R: Dim>(
    m: &OMatrix<f64, N, N>,
    w: &OMatrix<f64, N, R>,
    wt: &mut OMatrix<f64, R, N>,
    wtm: &mut OMatrix<f64, R, N>,
    out: &mut OMatrix<f64, R, R>,
) where
    DefaultAllocator: Allocator<N, N> + Allocator<N, R> + Allocator<R, N> + Allocator<R, R>,
{
    let Some(b) = Blocks::of(w) else {
        w.transpose_to(wt);
        super::mul_to(wt, m, wtm);
        super::mul_to(wtm, w, out);
        return;
    };
    transpose_mul_by_blocks(w, m, &b, wtm);
    mul_by_blocks(wtm, w, &b, out);
}

/// `out = W^T W`: `I + A^T A` by blocks where `W = [I; A]`
/// ([`gram_by_blocks`]), the dense product (in the buffer `wt`) otherwise.
pub fn gram_into<N: Dim, R: Dim>(
    w: &OMatrix<f64, N, R>,
    wt: &mut OMatrix<f64, R, N>,
    out: &mut OMatrix<f64, R, R>,
) where
    DefaultAllocator: Allocator<N, R> + Allocator<R, N> + Allocator<R, R>,
{
    match Blocks::of(w) {
        Some(b) => gram_by_blocks(w, &b, out),
        None => {
            w.transpose_to(wt);
            super::mul_to(wt, w, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, SMatrix};

    fn rng(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// A random SPD `D` (n x n), a `J` (l x n) and the `W = [I; A]` of its
    /// null space with the rows of `A` at `rest`.
    fn state(
        n: usize,
        rest: &[usize],
        seed: &mut u64,
    ) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let l = rest.len();
        let x = DMatrix::from_fn(n, n, |_, _| rng(seed));
        let d = &x * x.transpose() + DMatrix::identity(n, n) * 0.1;
        let j = DMatrix::from_fn(l, n, |_, _| rng(seed));
        let tracked: Vec<usize> = (0..n).filter(|i| !rest.contains(i)).collect();
        let jd = DMatrix::from_fn(l, l, |a, b| j[(a, rest[b])]);
        let jt = DMatrix::from_fn(l, n - l, |a, b| j[(a, tracked[b])]);
        let a = -jd.lu().solve(&jt).expect("invertible");
        let mut w = DMatrix::zeros(n, n - l);
        for (c, &t) in tracked.iter().enumerate() {
            w[(t, c)] = 1.0;
        }
        for (k, &row) in rest.iter().enumerate() {
            for c in 0..n - l {
                w[(row, c)] = a[(k, c)];
            }
        }
        (d, j, w)
    }

    const CASES: [(usize, &[usize]); 6] = [
        (2, &[1]),
        (3, &[0]),
        (7, &[6]),
        (12, &[3, 9]),
        (30, &[0, 14, 29]),
        (9, &[2, 3, 4, 8]),
    ];

    /// Cholesky's solve is nalgebra's to rounding, on fixed and dynamic
    /// sizes; a matrix that is not positive definite is refused.
    #[test]
    fn cholesky_solves_as_nalgebra_does() {
        let mut seed = 0x1234_5678_9abc_def1;
        for (n, rest) in CASES {
            let (d, _, _) = state(n, rest, &mut seed);
            let b = DVector::from_fn(n, |_, _| rng(&mut seed));
            let mut l = d.clone();
            assert!(cholesky_in_place(&mut l));
            let mut x = b.clone();
            cholesky_solve_in_place(&l, &mut x);
            let want = d.clone().cholesky().expect("positive definite").solve(&b);
            assert!((&x - &want).amax() <= 1e-12 * want.amax(), "n = {n}");
            let mut not_pd = -d.clone();
            assert!(!cholesky_in_place(&mut not_pd));
        }
        let d = SMatrix::<f64, 3, 3>::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let mut l = d;
        assert!(cholesky_in_place(&mut l));
        let mut x = nalgebra::Vector3::new(1.0, -2.0, 0.5);
        cholesky_solve_in_place(&l, &mut x);
        assert!((d * x - nalgebra::Vector3::new(1.0, -2.0, 0.5)).amax() < 1e-14);
        let mut singular = SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0);
        assert!(!cholesky_in_place(&mut singular));
    }

    /// The operational-space solve is the dense elimination of
    /// `[D W, -J^T diag(feed)]` to rounding, at random states.
    #[test]
    fn operational_space_is_the_dense_elimination() {
        let mut seed = 0x0bad_cafe_dead_beef;
        for (n, rest) in CASES {
            let (d, j, w) = state(n, rest, &mut seed);
            let l = rest.len();
            let r = n - l;
            let b = DVector::from_fn(n, |_, _| rng(&mut seed));
            let feed = DVector::from_fn(l, |_, _| 1.0 + rng(&mut seed).abs());
            let mut a = DMatrix::zeros(n, n);
            a.columns_mut(0, r).copy_from(&(&d * &w));
            for k in 0..l {
                a.column_mut(r + k)
                    .copy_from(&(-j.row(k).transpose() * feed[k]));
            }
            let dense = a.lu().solve(&b).expect("regular");
            let mut chol = d.clone();
            assert!(cholesky_in_place(&mut chol));
            let (mut x, mut y) = (b.clone(), DMatrix::zeros(n, r));
            let mut lambda = DVector::zeros(l);
            assert!(operational_space_solve(
                &chol,
                &j,
                &feed,
                &mut x,
                &mut y,
                &mut lambda
            ));
            let blocks = Blocks::of(&w).expect("[I; A]");
            let nu: Vec<f64> = blocks.tracked(n).map(|t| x[t]).collect();
            let scale = dense.amax();
            for c in 0..r {
                assert!(
                    (nu[c] - dense[c]).abs() <= 1e-11 * scale,
                    "n = {n}: nu'_{c}"
                );
            }
            for k in 0..l {
                assert!(
                    (lambda[k] - dense[r + k]).abs() <= 1e-11 * scale,
                    "n = {n}: lambda_{k}"
                );
            }
            // q'' = W nu' holds the constraint
            assert!((&j * &x).amax() <= 1e-11 * scale * j.amax());
        }
    }

    /// `D W`, `W^T D W` and `W^T W` by blocks are the dense products to
    /// rounding, the rows of `A` anywhere; a `W` that is not `[I; A]` has no
    /// blocks.
    #[test]
    fn products_by_blocks_are_the_dense_ones() {
        let mut seed = 0xfeed_f00d_1234_5678;
        for (n, rest) in CASES {
            let (d, _, w) = state(n, rest, &mut seed);
            let r = w.ncols();
            let b = Blocks::of(&w).expect("[I; A]");
            assert_eq!(b.rest(), rest);
            let mut dw = DMatrix::zeros(n, r);
            mul_by_blocks(&d, &w, &b, &mut dw);
            let want = &d * &w;
            assert!((&dw - &want).amax() <= 1e-13 * want.amax(), "n = {n}: D W");
            let mut wdw = DMatrix::zeros(r, r);
            transpose_mul_by_blocks(&w, &dw, &b, &mut wdw);
            let want = w.transpose() * &d * &w;
            assert!(
                (&wdw - &want).amax() <= 1e-13 * want.amax(),
                "n = {n}: W^T D W"
            );
            let mut gram = DMatrix::zeros(r, r);
            gram_by_blocks(&w, &b, &mut gram);
            let want = w.transpose() * &w;
            assert!(
                (&gram - &want).amax() <= 1e-13 * want.amax(),
                "n = {n}: W^T W"
            );
            // X of other shapes than n x n: W^T X for X n x 3, X W for X 3 x n.
            let x = DMatrix::from_fn(n, 3, |_, _| rng(&mut seed));
            let mut wtx = DMatrix::zeros(r, 3);
            transpose_mul_by_blocks(&w, &x, &b, &mut wtx);
            let want = w.transpose() * &x;
            assert!(
                (&wtx - &want).amax() <= 1e-13 * want.amax(),
                "n = {n}: W^T X"
            );
            let xt = x.transpose();
            let mut xw = DMatrix::zeros(3, r);
            mul_by_blocks(&xt, &w, &b, &mut xw);
            let want = &xt * &w;
            assert!((&xw - &want).amax() <= 1e-13 * want.amax(), "n = {n}: X W");
            let (mut wt, mut wtm) = (DMatrix::zeros(r, n), DMatrix::zeros(r, n));
            let mut out = DMatrix::zeros(r, r);
            congruence_into(&d, &w, &mut wt, &mut wtm, &mut out);
            // the congruence is the two products by blocks, to the bit
            let mut wtd = DMatrix::zeros(r, n);
            transpose_mul_by_blocks(&w, &d, &b, &mut wtd);
            let mut wdw_blocks = DMatrix::zeros(r, r);
            mul_by_blocks(&wtd, &w, &b, &mut wdw_blocks);
            assert_eq!(out, wdw_blocks, "n = {n}: congruence by blocks");
            let want = w.transpose() * &d * &w;
            assert!(
                (&out - &want).amax() <= 1e-13 * want.amax(),
                "n = {n}: congruence"
            );
            gram_into(&w, &mut wt, &mut out);
            let want = w.transpose() * &w;
            assert!(
                (&out - &want).amax() <= 1e-13 * want.amax(),
                "n = {n}: gram"
            );
            let mut not_blocks = w.clone();
            not_blocks[(b.tracked(n).next().unwrap_or(0), 0)] = 0.5;
            assert!(Blocks::of(&not_blocks).is_none());
            // and the dense path gives the same numbers to rounding
            congruence_into(&d, &not_blocks, &mut wt, &mut wtm, &mut out);
            let want = not_blocks.transpose() * &d * &not_blocks;
            assert!(
                (&out - &want).amax() <= 1e-13 * want.amax(),
                "n = {n}: dense"
            );
        }
    }
}
