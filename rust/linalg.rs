//! Small dense linear algebra over any nalgebra dimension, fixed or dynamic.
//!
//! nalgebra's decompositions need dimension-arithmetic bounds (`DimSub`,
//! `DimMin`) that a generic dimension does not carry, so the few operations
//! the hot path needs are written here once for every size. On fixed sizes
//! they allocate nothing.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};

pub mod structured;

/// Relative pivot size below which a matrix counts as singular.
pub const SINGULAR_TOL: f64 = 1e-12;

/// The Euclidean norm; `|v0|` for one component, which is what `sqrt(v0^2)`
/// gives without the square root's latency (or its overflow).
#[inline(always)]
pub fn norm<N: Dim>(v: &OVector<f64, N>) -> f64
where
    DefaultAllocator: Allocator<N>,
{
    if v.nrows() == 1 {
        v[0].abs()
    } else {
        v.norm()
    }
}

/// The Euclidean norm computed as `s |v / s|`, `s` the largest `|v_i|`: the
/// squares neither underflow nor overflow, so a finite `v` has a finite norm
/// (`[1e200, 1e200, 0]` gives 1.414e200, not infinity). Infinity or NaN for a
/// vector with such an entry. Off the hot path: it divides where
/// [`norm`] does not.
pub fn scaled_norm<N: Dim>(v: &OVector<f64, N>) -> f64
where
    DefaultAllocator: Allocator<N>,
{
    if !v.iter().all(|x| x.is_finite()) {
        return v.norm();
    }
    let s = v.amax();
    if s > 0.0 {
        s * (v / s).norm()
    } else {
        0.0
    }
}

/// `v / |v|`, the direction of `v`, computed as `u / |u|` with `u = v / s` and
/// `s` the largest `|v_i|`: the squares in `|u|` neither underflow nor
/// overflow, so every finite non-zero vector has its direction, to rounding
/// (`[0, 0, 2e-162]` and `[0, 0, 1e160]` give `[0, 0, 1]`). `None` for a zero
/// vector or one with a non-finite entry: it has no direction.
pub fn direction<N: Dim>(v: &OVector<f64, N>) -> Option<OVector<f64, N>>
where
    DefaultAllocator: Allocator<N>,
{
    if !v.iter().all(|x| x.is_finite()) {
        return None;
    }
    let s = v.amax();
    if !(s > 0.0) {
        return None;
    }
    let u = v / s;
    Some(&u / u.norm())
}

/// `out = a b`, column by column (a matrix-vector product each): the
/// numbers nalgebra's product gives for fixed sizes and for dynamic ones of
/// up to five rows or columns, bit for bit, without the packing buffer that
/// its larger dynamic products allocate at every call.
#[inline]
pub fn mul_to<R1: Dim, C1: Dim, C2: Dim>(
    a: &OMatrix<f64, R1, C1>,
    b: &OMatrix<f64, C1, C2>,
    out: &mut OMatrix<f64, R1, C2>,
) where
    DefaultAllocator: Allocator<R1, C1> + Allocator<C1, C2> + Allocator<R1, C2>,
{
    // nalgebra's column is `a_0 b_0j`, then `+ a_k b_kj` for k = 1, 2, ...
    // (its factors of 1 are exact): the same sums, over contiguous columns
    // the compiler vectorizes.
    let rows = a.nrows();
    if rows == 0 {
        return;
    }
    let inner = a.ncols();
    if inner == 0 {
        out.fill(0.0);
        return;
    }
    let (a, b_cols) = (a.as_slice(), b.ncols());
    let b = b.as_slice();
    let y = out.as_mut_slice();
    // Tiles of 4 x 4 entries summed in registers, each entry's sum in
    // nalgebra's order over k: the same numbers, a quarter of the loads.
    let (full_rows, full_cols) = (rows - rows % TILE, b_cols - b_cols % TILE);
    for j0 in (0..full_cols).step_by(TILE) {
        for i0 in (0..full_rows).step_by(TILE) {
            let column = |k: usize| -> [f64; TILE] {
                a[k * rows + i0..k * rows + i0 + TILE]
                    .try_into()
                    .expect("a tile's column")
            };
            let bj = |jj: usize| &b[(j0 + jj) * inner..(j0 + jj + 1) * inner];
            let (b0, b1, b2, b3) = (bj(0), bj(1), bj(2), bj(3));
            let a0 = column(0);
            let mut acc = [[0.0; TILE]; TILE];
            for (acc_j, c) in acc.iter_mut().zip([b0[0], b1[0], b2[0], b3[0]]) {
                for (e, x) in acc_j.iter_mut().zip(a0) {
                    *e = x * c;
                }
            }
            for k in 1..inner {
                let ak = column(k);
                for (acc_j, c) in acc.iter_mut().zip([b0[k], b1[k], b2[k], b3[k]]) {
                    for (e, x) in acc_j.iter_mut().zip(ak) {
                        *e += x * c;
                    }
                }
            }
            for (jj, acc_j) in acc.iter().enumerate() {
                y[(j0 + jj) * rows + i0..(j0 + jj) * rows + i0 + TILE].copy_from_slice(acc_j);
            }
        }
    }
    // The rows and columns left over, one entry at a time in the same order.
    for j in 0..b_cols {
        let rows_done = if j < full_cols { full_rows } else { 0 };
        for i in rows_done..rows {
            let mut e = a[i] * b[j * inner];
            for k in 1..inner {
                e += a[k * rows + i] * b[j * inner + k];
            }
            y[j * rows + i] = e;
        }
    }
}

/// The side of [`mul_to`]'s tiles.
const TILE: usize = 4;

/// Solves `a x = b` by Gaussian elimination with partial pivoting.
///
/// Returns `None` when a pivot falls below [`SINGULAR_TOL`] times the largest
/// entry of `a`, or when `a` holds a non-finite entry.
pub fn solve<N: Dim>(a: &OMatrix<f64, N, N>, b: &OVector<f64, N>) -> Option<OVector<f64, N>>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let mut m = a.clone();
    let mut x = b.clone();
    solve_in_place(&mut m, &mut x).then_some(x)
}

/// [`solve`] in place, allocating nothing on any size: `x` holds `b` on entry
/// and the solution on return, `a` is overwritten by its elimination. Returns
/// `false` (leaving both undefined) where `solve` returns `None`.
#[inline]
pub fn solve_in_place<N: Dim>(m: &mut OMatrix<f64, N, N>, x: &mut OVector<f64, N>) -> bool
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let n = m.nrows();
    let scale = m.amax();
    if !(scale.is_finite() && scale > 0.0) {
        return false;
    }
    let tol = scale * SINGULAR_TOL;
    // The loop's own systems are 1 x 1 to 3 x 3 for the paper's plants: a
    // division and Cramer's rule there, with the same relative singularity test.
    if n == 1 {
        x[0] /= m[(0, 0)];
        return true;
    }
    if n == 2 {
        let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
        if !(det.abs() > tol * scale) {
            return false;
        }
        let (b0, b1) = (x[0], x[1]);
        x[0] = (b0 * m[(1, 1)] - m[(0, 1)] * b1) / det;
        x[1] = (m[(0, 0)] * b1 - b0 * m[(1, 0)]) / det;
        return true;
    }
    eliminate_by_columns(m.as_mut_slice(), x.as_mut_slice(), n, tol)
}

/// [`solve_in_place`]'s elimination and back substitution, `m` column by
/// column as it is stored (`m[i + j n]`): the factors are kept below the
/// diagonal and each column updated in one contiguous pass. Inlined, so that
/// a fixed size's loops have their bounds known.
#[inline(always)]
fn eliminate_by_columns(m: &mut [f64], x: &mut [f64], n: usize, tol: f64) -> bool {
    for k in 0..n {
        let (mut p, mut best) = (k, m[k + k * n].abs());
        for i in k + 1..n {
            let v = m[i + k * n].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best <= tol {
            return false;
        }
        if p != k {
            for j in 0..n {
                m.swap(k + j * n, p + j * n);
            }
            x.swap(k, p);
        }
        let pivot = m[k + k * n];
        for f in &mut m[k * n + k + 1..(k + 1) * n] {
            *f /= pivot;
        }
        let (left, right) = m.split_at_mut((k + 1) * n);
        let factors = &left[k * n + k + 1..];
        for column in right.chunks_exact_mut(n) {
            let mkj = column[k];
            for (mij, &f) in column[k + 1..].iter_mut().zip(factors) {
                if f != 0.0 {
                    *mij -= f * mkj;
                }
            }
        }
        let xk = x[k];
        for (xi, &f) in x[k + 1..].iter_mut().zip(factors) {
            if f != 0.0 {
                *xi -= f * xk;
            }
        }
    }
    for k in (0..n).rev() {
        let mut acc = x[k];
        for j in k + 1..n {
            acc -= m[k + j * n] * x[j];
        }
        x[k] = acc / m[k + k * n];
    }
    true
}

/// Whether every eigenvalue of the symmetric matrix `a` exceeds `mu`: an
/// LDL^T factorization of `a - mu I` (no square root; for sizes 1 and 2 no
/// division either), cheaper than the eigenvalues for a yes or no. Only the
/// lower triangle of `a` is read.
pub fn eigenvalues_above<R: Dim>(a: &OMatrix<f64, R, R>, mu: f64) -> bool
where
    DefaultAllocator: Allocator<R, R>,
{
    eigenvalues_above_with(a, mu, &mut a.clone())
}

/// [`eigenvalues_above`] with the factorization written into `l`, a matrix
/// of `a`'s size: nothing is allocated.
#[inline]
pub fn eigenvalues_above_with<R: Dim>(
    a: &OMatrix<f64, R, R>,
    mu: f64,
    l: &mut OMatrix<f64, R, R>,
) -> bool
where
    DefaultAllocator: Allocator<R, R>,
{
    let r = a.nrows();
    if r == 1 {
        return a[(0, 0)] - mu > 0.0;
    }
    if r == 2 {
        // The second pivot times the first, without the division.
        let (p, q, o) = (a[(0, 0)] - mu, a[(1, 1)] - mu, a[(1, 0)]);
        return p > 0.0 && p * q - o * o > 0.0;
    }
    // l holds L below the diagonal and D on it.
    l.copy_from(a);
    for j in 0..r {
        let mut d = a[(j, j)] - mu;
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)] * l[(k, k)];
        }
        if !(d > 0.0) {
            return false;
        }
        l[(j, j)] = d;
        for i in j + 1..r {
            let mut x = a[(i, j)];
            for k in 0..j {
                x -= l[(i, k)] * l[(j, k)] * l[(k, k)];
            }
            l[(i, j)] = x / d;
        }
    }
    true
}

/// The largest eigenvalue `mu` of `a x = mu b x` (the largest generalized
/// eigenvalue) for a symmetric `a` and a symmetric positive definite `b`:
/// `lambda_max(L^{-1} a L^{-T})` with the Cholesky factor `b = L L^T`. NaN
/// when `b` is not positive definite. Only the lower triangles of `a` and
/// `b` are read; `l` and `c` (of `a`'s size) and `eig` (of its order) are
/// scratch, so that nothing is allocated.
pub fn generalized_max_eigenvalue_into<R: Dim>(
    a: &OMatrix<f64, R, R>,
    b: &OMatrix<f64, R, R>,
    l: &mut OMatrix<f64, R, R>,
    c: &mut OMatrix<f64, R, R>,
    eig: &mut OVector<f64, R>,
) -> f64
where
    DefaultAllocator: Allocator<R, R> + Allocator<R>,
{
    let r = a.nrows();
    if r == 0 {
        return f64::NAN;
    }
    if r == 1 {
        return if b[(0, 0)] > 0.0 {
            a[(0, 0)] / b[(0, 0)]
        } else {
            f64::NAN
        };
    }
    // b = L L^T, L in the lower triangle of l.
    l.fill(0.0);
    for j in 0..r {
        let mut d = b[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0) {
            return f64::NAN;
        }
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        for i in j + 1..r {
            let mut x = b[(i, j)];
            for k in 0..j {
                x -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = x / ljj;
        }
    }
    // c = L^{-1} a, then c = L^{-1} c^T = L^{-1} a L^{-T} (a symmetric).
    for j in 0..r {
        for i in 0..r {
            c[(i, j)] = if i >= j { a[(i, j)] } else { a[(j, i)] };
        }
    }
    for pass in 0..2 {
        if pass == 1 {
            c.transpose_mut();
        }
        for j in 0..r {
            for i in 0..r {
                let mut x = c[(i, j)];
                for k in 0..i {
                    x -= l[(i, k)] * c[(k, j)];
                }
                c[(i, j)] = x / l[(i, i)];
            }
        }
    }
    // l is free again: the rotations' copy.
    sym_eigenvalues_into(c, l, eig);
    eig[r - 1]
}

/// The rows of `w` (n x r) other than r rows that are the unit rows `e_0`
/// .. `e_{r-1}` in order (a reduction `L` with an identity row for each
/// tracked coordinate, wherever they sit), or `None` when there are no such
/// rows or the others are not `c` in number. At most [`MAX_OTHER_ROWS`].
fn identity_rows<N: Dim, R: Dim>(
    w: &OMatrix<f64, N, R>,
    c: usize,
) -> Option<[usize; MAX_OTHER_ROWS]>
where
    DefaultAllocator: Allocator<N, R>,
{
    let (n, r) = w.shape();
    if n != r + c || c > MAX_OTHER_ROWS {
        return None;
    }
    let mut rest = [0; MAX_OTHER_ROWS];
    let (mut next, mut others) = (0, 0);
    for i in 0..n {
        let unit = next < r && (0..r).all(|j| w[(i, j)] == f64::from(u8::from(j == next)));
        if unit {
            next += 1;
        } else if others < c {
            rest[others] = i;
            others += 1;
        } else {
            return None;
        }
    }
    (next == r).then_some(rest)
}

/// The most rows besides the identity [`spectral_norm`] takes its shortcut for.
const MAX_OTHER_ROWS: usize = 8;

/// Eigenvalues of the symmetric matrix `a`, in ascending order.
///
/// Closed forms for sizes 1 and 2, cyclic Jacobi rotations above; only the
/// symmetric part of `a` is read.
pub fn sym_eigenvalues<R: Dim>(a: &OMatrix<f64, R, R>) -> OVector<f64, R>
where
    DefaultAllocator: Allocator<R, R> + Allocator<R>,
{
    let (r, _) = a.shape_generic();
    let mut out = OVector::<f64, R>::zeros_generic(r, U1);
    let mut m = if r.value() > 2 {
        a.clone()
    } else {
        OMatrix::<f64, R, R>::zeros_generic(r, r)
    };
    sym_eigenvalues_into(a, &mut m, &mut out);
    out
}

/// [`sym_eigenvalues`] into `out`, rotating a copy of `a` in `m` (both of
/// `a`'s size): nothing is allocated.
pub fn sym_eigenvalues_into<R: Dim>(
    a: &OMatrix<f64, R, R>,
    m: &mut OMatrix<f64, R, R>,
    out: &mut OVector<f64, R>,
) where
    DefaultAllocator: Allocator<R, R> + Allocator<R>,
{
    out.fill(0.0);
    let r = a.nrows();
    match r {
        0 => {}
        1 => out[0] = a[(0, 0)],
        2 => {
            let (p, q) = (a[(0, 0)], a[(1, 1)]);
            let o = 0.5 * (a[(0, 1)] + a[(1, 0)]);
            let mean = 0.5 * (p + q);
            let mut rad = (0.25 * (p - q) * (p - q) + o * o).sqrt();
            if !rad.is_finite() {
                // the squares overflowed (an entry past 1e154): the same radius, scaled
                rad = (0.5 * (p - q)).hypot(o);
            }
            let (mut lo, mut hi) = (mean - rad, mean + rad);
            // Where one of the two cancels to rounding (diag(1e300, 1) gives 0 for
            // the 1), it is the determinant over the other.
            let det = p * q - o * o;
            if lo.abs() < 1e-8 * hi.abs() && (det / hi).is_finite() {
                lo = det / hi;
            } else if hi.abs() < 1e-8 * lo.abs() && (det / lo).is_finite() {
                hi = det / lo;
            }
            out[0] = lo;
            out[1] = hi;
        }
        _ => {
            for i in 0..r {
                for j in 0..r {
                    m[(i, j)] = 0.5 * (a[(i, j)] + a[(j, i)]);
                }
            }
            // Entries so large (or small) that their squares overflow (or
            // underflow) are scaled by a power of two, exactly, and back.
            let big = m.amax();
            let scale = if big.is_finite() && big > 0.0 && !(1e-150..=1e150).contains(&big) {
                2f64.powi(-(big.log2().round() as i32))
            } else {
                1.0
            };
            if scale != 1.0 {
                *m *= scale;
            }
            for _sweep in 0..64 {
                let mut off = 0.0;
                for i in 0..r {
                    for j in i + 1..r {
                        off += m[(i, j)] * m[(i, j)];
                    }
                }
                if off <= 1e-300 || off.sqrt() <= f64::EPSILON * 1e-3 * m.amax() {
                    break;
                }
                for p in 0..r {
                    for q in p + 1..r {
                        let apq = m[(p, q)];
                        if apq == 0.0 {
                            continue;
                        }
                        let theta = (m[(q, q)] - m[(p, p)]) / (2.0 * apq);
                        let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                        let t = if theta == 0.0 { 1.0 } else { t };
                        let c = 1.0 / (t * t + 1.0).sqrt();
                        let s = t * c;
                        for k in 0..r {
                            let mkp = m[(k, p)];
                            let mkq = m[(k, q)];
                            m[(k, p)] = c * mkp - s * mkq;
                            m[(k, q)] = s * mkp + c * mkq;
                        }
                        for k in 0..r {
                            let mpk = m[(p, k)];
                            let mqk = m[(q, k)];
                            m[(p, k)] = c * mpk - s * mqk;
                            m[(q, k)] = s * mpk + c * mqk;
                        }
                    }
                }
            }
            for i in 0..r {
                out[i] = m[(i, i)] / scale;
            }
            let s = out.as_mut_slice();
            // Equal under total_cmp is equal bit for bit: the unstable sort gives
            // the stable one's order, without its buffer.
            s.sort_unstable_by(|x, y| x.total_cmp(y));
        }
    }
}

crate::dims::allocator_bound! {
    /// The shapes [`spectral_norm`] and its buffers take, for an `n x r`
    /// matrix with `c = n - r`, as one bound.
    SpectralAllocator<N: Dim, R: Dim, C: Dim>;
    [N], [R], [C], [N, R], [R, N], [R, R], [C, R], [R, C], [C, C],
}

/// The buffers of [`spectral_norm`] for an `n x r` matrix with `c = n - r`.
#[derive(Clone, Debug)]
pub struct SpectralWorkspace<N: Dim, R: Dim, C: Dim>
where
    DefaultAllocator: SpectralAllocator<N, R, C>,
{
    a: OMatrix<f64, C, R>,
    at: OMatrix<f64, R, C>,
    aat: OMatrix<f64, C, C>,
    rot_c: OMatrix<f64, C, C>,
    eig_c: OVector<f64, C>,
    wt: OMatrix<f64, R, N>,
    gram: OMatrix<f64, R, R>,
    rot_r: OMatrix<f64, R, R>,
    eig_r: OVector<f64, R>,
}

impl<N: Dim, R: Dim, C: Dim> SpectralWorkspace<N, R, C>
where
    DefaultAllocator: SpectralAllocator<N, R, C>,
{
    /// The buffers for an `n x r` matrix with `c = n - r`.
    pub fn new(n: N, r: R, c: C) -> Self {
        SpectralWorkspace {
            a: OMatrix::zeros_generic(c, r),
            at: OMatrix::zeros_generic(r, c),
            aat: OMatrix::zeros_generic(c, c),
            rot_c: OMatrix::zeros_generic(c, c),
            eig_c: OVector::zeros_generic(c, U1),
            wt: OMatrix::zeros_generic(r, n),
            gram: OMatrix::zeros_generic(r, r),
            rot_r: OMatrix::zeros_generic(r, r),
            eig_r: OVector::zeros_generic(r, U1),
        }
    }
}

/// Induced 2-norm (largest singular value) of `w`, `n x r` with `c = n - r`.
///
/// A `w = [I; A]` (what a holonomic reduction `L` is) has `w^T w = I + A^T A`,
/// whose largest eigenvalue is `1 + lambda_max(A A^T)`: a `c x c` problem in
/// place of an `r x r` one, which keeps the cost of the robust laws' `|W|` at
/// the size of the constraint for arms of many joints.
/// In the buffers of `ws`: nothing allocated.
pub fn spectral_norm<N: Dim, R: Dim, C: Dim>(
    w: &OMatrix<f64, N, R>,
    ws: &mut SpectralWorkspace<N, R, C>,
) -> f64
where
    DefaultAllocator: SpectralAllocator<N, R, C>,
{
    let (n, rv) = w.shape();
    let c = ws.a.nrows();
    if rv == 1 {
        let col = w.column(0);
        return if n == 1 { col[0].abs() } else { col.norm() };
    }
    // Below three columns the Gram matrix's eigenvalue has a closed form as
    // cheap as the shortcut: there only the identity on top takes it, which
    // keeps the rounding the small plants have always had.
    let shortcut = identity_rows(w, c)
        .filter(|rest| rv > 2 || rest[..c].iter().enumerate().all(|(i, &row)| row == rv + i));
    if let Some(rest) = shortcut {
        for j in 0..rv {
            for i in 0..c {
                ws.a[(i, j)] = w[(rest[i], j)];
            }
        }
        ws.a.transpose_to(&mut ws.at);
        mul_to(&ws.a, &ws.at, &mut ws.aat);
        sym_eigenvalues_into(&ws.aat, &mut ws.rot_c, &mut ws.eig_c);
        let top = ws.eig_c[c - 1];
        return (1.0 + top.max(0.0)).sqrt();
    }
    w.transpose_to(&mut ws.wt);
    mul_to(&ws.wt, w, &mut ws.gram);
    sym_eigenvalues_into(&ws.gram, &mut ws.rot_r, &mut ws.eig_r);
    ws.eig_r[rv - 1].max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest generalized eigenvalue is nalgebra's largest eigenvalue of
    /// `L^{-1} A L^{-T}` (Cholesky `B = L L^T`), on sizes 1 to 7; NaN for a
    /// `B` that is not positive definite.
    #[test]
    fn the_largest_generalized_eigenvalue_is_nalgebras() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for r in 1..=7 {
            let x = nalgebra::DMatrix::from_fn(r, r, |_, _| next());
            let y = nalgebra::DMatrix::from_fn(r, r, |_, _| next());
            let a = &x * x.transpose() * 5.0;
            let b = &y * y.transpose() + nalgebra::DMatrix::identity(r, r) * 1e-3;
            let (mut l, mut c) = (a.clone(), a.clone());
            let mut eig = nalgebra::DVector::zeros(r);
            let mu = generalized_max_eigenvalue_into(&a, &b, &mut l, &mut c, &mut eig);
            let lb = b.clone().cholesky().expect("positive definite").l();
            let li = lb.clone().try_inverse().expect("invertible");
            let m = &li * &a * li.transpose();
            let m = (&m + m.transpose()) * 0.5;
            let want = m.symmetric_eigen().eigenvalues.max();
            assert!(
                (mu - want).abs() <= 1e-9 * want.abs(),
                "r = {r}: {mu} against {want}"
            );
            let not_pd = -b.clone();
            let mu = generalized_max_eigenvalue_into(&a, &not_pd, &mut l, &mut c, &mut eig);
            assert!(mu.is_nan(), "r = {r}: {mu}");
        }
    }

    /// A finite vector has a finite norm, and a finite symmetric matrix its
    /// eigenvalues, at every scale a double holds: the squares do not overflow.
    #[test]
    fn norms_and_eigenvalues_at_every_scale() {
        use nalgebra::{Matrix2, Matrix3, Vector3};
        for e in [-300, -200, -100, 0, 100, 200, 300] {
            let s: f64 = format!("1e{e}").parse().unwrap();
            let n = scaled_norm(&Vector3::new(3.0 * s, 4.0 * s, 0.0));
            assert!((n / (5.0 * s) - 1.0).abs() < 4e-16, "{e}: {n}");
            let eig = sym_eigenvalues(&Matrix3::from_diagonal(&Vector3::new(s, 2.0 * s, -s)));
            let want = [-s, s, 2.0 * s];
            for (x, w) in eig.iter().zip(want) {
                assert!((x / w - 1.0).abs() < 1e-15, "{e}: {eig:?}");
            }
        }
        // a large and a unit entry: both eigenvalues, neither -inf nor 0
        for (m, want) in [
            (Matrix2::new(1e300, 0.0, 0.0, 1.0), [1.0, 1e300]),
            (Matrix2::new(-1e300, 0.0, 0.0, 1.0), [-1e300, 1.0]),
            (Matrix2::new(1e-300, 0.0, 0.0, 1.0), [1e-300, 1.0]),
        ] {
            let eig = sym_eigenvalues(&m);
            for (x, w) in eig.iter().zip(want) {
                assert!((x / w - 1.0).abs() < 1e-15, "{m:?}: {eig:?}");
            }
        }
        assert_eq!(scaled_norm(&Vector3::new(0.0, 0.0, 0.0)), 0.0);
        assert!(scaled_norm(&Vector3::new(f64::INFINITY, 0.0, 0.0)).is_infinite());
    }

    /// Any finite non-zero vector has a unit direction, at every scale a
    /// double holds; zero and non-finite vectors have none.
    #[test]
    fn a_direction_at_every_scale() {
        use nalgebra::{DVector, Vector3};
        for e in [-323, -310, -200, -162, -100, 0, 100, 160, 200, 307] {
            let s: f64 = format!("1e{e}").parse().unwrap();
            for (v, want) in [
                (Vector3::new(0.0, 0.0, 2.0 * s), Vector3::z()),
                (Vector3::new(-3.0 * s, 0.0, 0.0), -Vector3::x()),
                (Vector3::new(s, s, s), Vector3::repeat(1.0 / 3f64.sqrt())),
            ] {
                let u = direction(&v).unwrap_or_else(|| panic!("{v:?}"));
                assert!((u - want).amax() < 4e-16, "{v:?} -> {u:?}");
            }
        }
        let big = Vector3::new(f64::MAX, f64::MAX, 0.0);
        let u = direction(&big).unwrap();
        assert!((u.norm() - 1.0).abs() < 4e-16);
        assert_eq!(direction(&Vector3::zeros()), None);
        assert_eq!(direction(&Vector3::new(0.0, f64::NAN, 1.0)), None);
        assert_eq!(direction(&Vector3::new(f64::INFINITY, 0.0, 0.0)), None);
        assert_eq!(
            direction(&DVector::from_vec(vec![0.0, 4e-300])),
            Some(DVector::from_vec(vec![0.0, 1.0]))
        );
    }

    /// The dynamic-size elimination is the fixed-size one, to the bit, with
    /// pivoting and zero factors on the way.
    #[test]
    fn by_columns_is_the_row_by_row_elimination() {
        fn check<const K: usize>(seed: &mut u64) {
            let mut next = || {
                *seed ^= *seed << 13;
                *seed ^= *seed >> 7;
                *seed ^= *seed << 17;
                let x = (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                // about one entry in five exactly zero
                if (*seed >> 3).is_multiple_of(5) {
                    0.0
                } else {
                    x
                }
            };
            for _ in 0..200 {
                let a = nalgebra::SMatrix::<f64, K, K>::from_fn(|_, _| next());
                let b = nalgebra::SVector::<f64, K>::from_fn(|_, _| next());
                let fixed = solve(&a, &b);
                let dynamic = solve(
                    &nalgebra::DMatrix::from_column_slice(K, K, a.as_slice()),
                    &nalgebra::DVector::from_column_slice(b.as_slice()),
                );
                match (fixed, dynamic) {
                    (Some(f), Some(d)) => assert!(
                        f.iter()
                            .zip(d.iter())
                            .all(|(x, y)| x.to_bits() == y.to_bits()),
                        "{K}: {f} vs {d}"
                    ),
                    (None, None) => {}
                    (f, d) => panic!("{K}: {f:?} vs {d:?}"),
                }
            }
        }
        let mut seed = 0x9e37_79b9_7f4a_7c15;
        check::<3>(&mut seed);
        check::<4>(&mut seed);
        check::<5>(&mut seed);
        check::<7>(&mut seed);
        check::<8>(&mut seed);
    }
    use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

    /// The shifted factorization says what the smallest eigenvalue says,
    /// on either side of it, for sizes 1 to 4.
    #[test]
    fn eigenvalues_above_agrees_with_the_smallest_eigenvalue() {
        let a1 = nalgebra::Matrix1::new(0.5);
        assert!(eigenvalues_above(&a1, 0.4999) && !eigenvalues_above(&a1, 0.5));
        let a2 = nalgebra::Matrix2::new(2.0, 1.0, 1.0, 2.0); // 1 and 3
        assert!(eigenvalues_above(&a2, 0.999) && !eigenvalues_above(&a2, 1.001));
        let a3 = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 1.0);
        let a4 = Matrix4::new(
            5.0, 1.0, 0.0, 0.3, 1.0, 4.0, 0.2, 0.0, 0.0, 0.2, 2.0, 0.1, 0.3, 0.0, 0.1, 0.7,
        );
        let lo3 = sym_eigenvalues(&a3)[0];
        let lo4 = sym_eigenvalues(&a4)[0];
        for (lo, above, below) in [
            (
                lo3,
                eigenvalues_above(&a3, lo3 * (1.0 - 1e-9)),
                eigenvalues_above(&a3, lo3 * (1.0 + 1e-9)),
            ),
            (
                lo4,
                eigenvalues_above(&a4, lo4 * (1.0 - 1e-9)),
                eigenvalues_above(&a4, lo4 * (1.0 + 1e-9)),
            ),
        ] {
            assert!(above && !below, "lambda_min {lo}");
        }
        let dynamic = nalgebra::DMatrix::from_row_slice(3, 3, a3.as_slice());
        assert!(eigenvalues_above(&dynamic, 0.0) && !eigenvalues_above(&dynamic, 10.0));
    }

    /// The product by columns is nalgebra's, bit for bit, where nalgebra
    /// multiplies by columns too (fixed sizes, dynamic ones up to five).
    #[test]
    fn mul_to_is_nalgebras_product() {
        let entry =
            |i: usize, j: usize| ((i * 7 + j * 3) as f64 * 0.37).sin() * 10f64.powi((i % 3) as i32);
        let a = nalgebra::DMatrix::from_fn(5, 4, entry);
        let b = nalgebra::DMatrix::from_fn(4, 3, |i, j| entry(j + 2, i));
        let mut out = nalgebra::DMatrix::zeros(5, 3);
        mul_to(&a, &b, &mut out);
        let want = &a * &b;
        assert!(out
            .iter()
            .zip(want.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        let f = Matrix4::from_fn(entry);
        let mut g = Matrix4::zeros();
        mul_to(&f, &f.transpose(), &mut g);
        assert_eq!(g, f * f.transpose());
        // Beyond five, where nalgebra takes another kernel: its sums one
        // entry at a time, across the tiles and the rows and columns left.
        for (m, k, n) in [(8, 8, 8), (7, 9, 6), (31, 31, 30), (13, 1, 5), (4, 6, 9)] {
            let a = nalgebra::DMatrix::from_fn(m, k, entry);
            let b = nalgebra::DMatrix::from_fn(k, n, |i, j| entry(j + 2, i));
            let mut out = nalgebra::DMatrix::zeros(m, n);
            mul_to(&a, &b, &mut out);
            for i in 0..m {
                for j in 0..n {
                    let mut e = a[(i, 0)] * b[(0, j)];
                    for l in 1..k {
                        e += a[(i, l)] * b[(l, j)];
                    }
                    assert_eq!(
                        out[(i, j)].to_bits(),
                        e.to_bits(),
                        "{m}x{k}x{n} at ({i}, {j})"
                    );
                }
            }
        }
    }

    #[test]
    fn solve_matches_inverse() {
        let a = Matrix4::new(
            4.0, 1.0, 0.5, 0.0, 1.0, 3.0, 0.2, 0.1, 0.5, 0.2, 2.0, 0.3, 0.0, 0.1, 0.3, 1.0,
        );
        let b = Vector4::new(1.0, -2.0, 0.5, 3.0);
        let x = solve(&a, &b).unwrap();
        assert!((a * x - b).norm() < 1e-14);
    }

    #[test]
    fn solve_pivots_and_detects_singular() {
        let a = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 2.0);
        let x = solve(&a, &Vector3::new(1.0, 2.0, 4.0)).unwrap();
        assert_eq!(x, Vector3::new(2.0, 1.0, 2.0));
        let s = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 1.0);
        assert!(solve(&s, &Vector3::new(1.0, 2.0, 3.0)).is_none());
    }

    #[test]
    fn eigenvalues_match_nalgebra() {
        let a = Matrix4::new(
            4.0, 1.0, 0.5, 0.0, 1.0, 3.0, 0.2, 0.1, 0.5, 0.2, 2.0, 0.3, 0.0, 0.1, 0.3, 1.0,
        );
        let mut want: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
        want.sort_by(|x, y| x.total_cmp(y));
        let got = sym_eigenvalues(&a);
        for i in 0..4 {
            assert!((got[i] - want[i]).abs() < 1e-12, "{got} vs {want:?}");
        }
        let a2 = nalgebra::Matrix2::new(2.0, 1.0, 1.0, 2.0);
        assert_eq!(sym_eigenvalues(&a2), nalgebra::Vector2::new(1.0, 3.0));
    }

    #[test]
    fn spectral_norm_is_largest_singular_value() {
        // in buffers made here, `c = n - r`
        macro_rules! norm_of {
            ($w:expr, $c:expr) => {{
                let (n, r) = $w.shape_generic();
                spectral_norm(&$w, &mut SpectralWorkspace::new(n, r, $c))
            }};
        }
        let w = nalgebra::Matrix3x2::new(-1.0, 0.0, 1.0, 0.0, 0.0, 1.0);
        let want = w.singular_values().max();
        assert!((norm_of!(w, nalgebra::U1) - want).abs() < 1e-14);
        // [I; A], as a holonomic reduction L is: through the small A A^T.
        let l = nalgebra::Matrix5x3::new(
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.3, -2.0, 0.7, -1.1, 0.4, 2.5,
        );
        let want = l.singular_values().max();
        assert!((norm_of!(l, nalgebra::U2) - want).abs() < 1e-13 * want);
        // The identity rows anywhere (a robot's tracked joints among its
        // dependent ones), and a W with a unit row that is not the identity's.
        let rows = [0, 3, 1, 4, 2];
        let mixed = nalgebra::DMatrix::from_fn(5, 3, |i, j| l[(rows[i], j)]);
        assert!(identity_rows(&mixed, 2).is_some());
        assert!((norm_of!(mixed, nalgebra::Dyn(2)) - want).abs() < 1e-13 * want);
        let mut not_l = mixed.clone();
        not_l[(2, 2)] = 0.5;
        assert!(identity_rows(&not_l, 2).is_none());
        let want = not_l.singular_values().max();
        assert!((norm_of!(not_l, nalgebra::Dyn(2)) - want).abs() < 1e-13 * want);
    }
}
