//! Small dense linear algebra on fixed-size matrices, without allocation.
//!
//! nalgebra's decompositions need dimension-arithmetic bounds that do not
//! hold for a bare `const N: usize`, so the few operations the hot path needs
//! are written here once for every size.

use nalgebra::{SMatrix, SVector};

/// Relative pivot size below which a matrix counts as singular.
pub const SINGULAR_TOL: f64 = 1e-12;

/// The Euclidean norm; `|v0|` for one component, which is what `sqrt(v0^2)`
/// gives without the square root's latency (or its overflow).
#[inline(always)]
pub fn norm<const N: usize>(v: &SVector<f64, N>) -> f64 {
    if N == 1 {
        v[0].abs()
    } else {
        v.norm()
    }
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting.
///
/// Returns `None` when a pivot falls below [`SINGULAR_TOL`] times the largest
/// entry of `a`, or when `a` holds a non-finite entry.
pub fn solve<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    let scale = a.amax();
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let tol = scale * SINGULAR_TOL;
    // The loop's own systems are 1 x 1 to 3 x 3 for the paper's plants: a
    // division and Cramer's rule there, with the same relative singularity test.
    if N == 1 {
        let mut x = SVector::<f64, N>::zeros();
        x[0] = b[0] / a[(0, 0)];
        return Some(x);
    }
    if N == 2 {
        let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
        if !(det.abs() > tol * scale) {
            return None;
        }
        let mut x = SVector::<f64, N>::zeros();
        x[0] = (b[0] * a[(1, 1)] - a[(0, 1)] * b[1]) / det;
        x[1] = (a[(0, 0)] * b[1] - b[0] * a[(1, 0)]) / det;
        return Some(x);
    }
    let mut m = *a;
    let mut x = *b;
    for k in 0..N {
        let mut p = k;
        let mut best = m[(k, k)].abs();
        for i in k + 1..N {
            let v = m[(i, k)].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best <= tol {
            return None;
        }
        if p != k {
            m.swap_rows(k, p);
            x.swap_rows(k, p);
        }
        let pivot = m[(k, k)];
        for i in k + 1..N {
            let f = m[(i, k)] / pivot;
            if f != 0.0 {
                for j in k + 1..N {
                    m[(i, j)] -= f * m[(k, j)];
                }
                x[i] -= f * x[k];
            }
        }
    }
    for k in (0..N).rev() {
        let mut acc = x[k];
        for j in k + 1..N {
            acc -= m[(k, j)] * x[j];
        }
        x[k] = acc / m[(k, k)];
    }
    Some(x)
}

/// Eigenvalues of the symmetric matrix `a`, in ascending order.
///
/// Closed forms for sizes 1 and 2, cyclic Jacobi rotations above; only the
/// symmetric part of `a` is read.
pub fn sym_eigenvalues<const R: usize>(a: &SMatrix<f64, R, R>) -> SVector<f64, R> {
    let mut out = SVector::<f64, R>::zeros();
    match R {
        0 => {}
        1 => out[0] = a[(0, 0)],
        2 => {
            let (p, q) = (a[(0, 0)], a[(1, 1)]);
            let o = 0.5 * (a[(0, 1)] + a[(1, 0)]);
            let mean = 0.5 * (p + q);
            let rad = (0.25 * (p - q) * (p - q) + o * o).sqrt();
            out[0] = mean - rad;
            out[1] = mean + rad;
        }
        _ => {
            let mut m = 0.5 * (a + a.transpose());
            for _sweep in 0..64 {
                let mut off = 0.0;
                for i in 0..R {
                    for j in i + 1..R {
                        off += m[(i, j)] * m[(i, j)];
                    }
                }
                if off <= 1e-300 || off.sqrt() <= f64::EPSILON * 1e-3 * m.amax() {
                    break;
                }
                for p in 0..R {
                    for q in p + 1..R {
                        let apq = m[(p, q)];
                        if apq == 0.0 {
                            continue;
                        }
                        let theta = (m[(q, q)] - m[(p, p)]) / (2.0 * apq);
                        let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                        let t = if theta == 0.0 { 1.0 } else { t };
                        let c = 1.0 / (t * t + 1.0).sqrt();
                        let s = t * c;
                        for k in 0..R {
                            let mkp = m[(k, p)];
                            let mkq = m[(k, q)];
                            m[(k, p)] = c * mkp - s * mkq;
                            m[(k, q)] = s * mkp + c * mkq;
                        }
                        for k in 0..R {
                            let mpk = m[(p, k)];
                            let mqk = m[(q, k)];
                            m[(p, k)] = c * mpk - s * mqk;
                            m[(q, k)] = s * mpk + c * mqk;
                        }
                    }
                }
            }
            for i in 0..R {
                out[i] = m[(i, i)];
            }
            let s = out.as_mut_slice();
            s.sort_by(|x, y| x.total_cmp(y));
        }
    }
    out
}

/// Induced 2-norm (largest singular value) of `w`.
pub fn spectral_norm<const N: usize, const R: usize>(w: &SMatrix<f64, N, R>) -> f64 {
    if R == 1 {
        return norm(&w.column(0).into_owned());
    }
    let gram = w.transpose() * w;
    sym_eigenvalues(&gram)[R - 1].max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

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
        let w = nalgebra::Matrix3x2::new(-1.0, 0.0, 1.0, 0.0, 0.0, 1.0);
        let want = w.singular_values().max();
        assert!((spectral_norm(&w) - want).abs() < 1e-14);
    }
}
