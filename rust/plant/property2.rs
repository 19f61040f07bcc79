//! Estimates of Property 2's bounds for a model: `||D(q)|| <= c1`,
//! `||C(q, q')|| <= c2 + c3 ||q'||`, `||G(q)|| <= c4` over a region of the
//! constrained motion, from the plant's terms at sampled states.
//!
//! Positions are sampled; at each, `||D||`, `||C(q, 0)||` and `||G||` are
//! computed exactly, and `c3`'s ratio `||C(q, q') - C(q, 0)|| / ||q'||` is
//! maximised over the directions of `q' = W nu` (it is a norm of the 3-tensor
//! `q' -> C(q, q')`, linear in `q'`) by a power iteration from several
//! starts, beside a certified upper bound at the same positions. Sampling
//! positions gives the largest values it meets, which can only be at most the
//! true suprema: an estimate, made safer by a stated factor. Its check is a
//! study of Theorem 1's bound with plants drawn within it.

use super::{Plant, StateLimits};
use crate::dims::{Sizes, SizesAllocator};
use crate::error::{Error, Num, Result};
use crate::linalg::sym_eigenvalues;
use crate::splitmix::SplitMix64;
use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, OMatrix, OVector, U1};

/// Where and how densely to sample.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundsRequest {
    /// Per position-state coordinate, the range `[low, high]` sampled (rad or
    /// m): the reduced coordinates `q1` of a holonomic plant, `q` of a
    /// nonholonomic one. `None`: the plant's own limits where its
    /// description gives them (a URDF's joint limits), else `pi` either side
    /// of the initial state.
    pub ranges: Option<Vec<(f64, f64)>>,
    /// The largest `|nu_i|` sampled (rad/s or m/s): one value for every
    /// reduced velocity, or one per coordinate. `None`: the plant's velocity
    /// limits where its description gives them (a URDF's), else 1.
    pub velocity: Option<Vec<f64>>,
    /// Number of sampled states (each also at zero velocity, for `c2`).
    pub samples: usize,
    /// The factor the largest values are multiplied by (>= 1).
    pub safety: f64,
    /// Seed of the sampler; equal seeds give equal estimates on every platform.
    pub seed: u64,
}

/// Sampled states left out of an estimate, by reason.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skipped {
    /// Where the plant cannot be evaluated: its reduction breaks down (`H`
    /// singular), or the constraint has no completion there.
    pub unevaluable: usize,
    /// Where a term (`D`, `C`, `G`, `W` or `q'`) is not finite: the numbers
    /// overflow at the sampled speed or position.
    pub overflow: usize,
    /// The first unevaluable state's error, for the report.
    pub first_error: Option<String>,
}

impl Skipped {
    /// All the states skipped.
    pub fn total(&self) -> usize {
        self.unevaluable + self.overflow
    }
}

/// Property 2's bounds `c1..c4` estimated for a model.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundsEstimate {
    /// `[c1, c2, c3, c4]`: the largest values met times the safety factor.
    pub bounds: [f64; 4],
    /// The largest values met, before the safety factor.
    pub largest: [f64; 4],
    /// A certified upper bound of `c3`'s ratio at the sampled positions: at
    /// each, the smaller of `sqrt(sum_k ||C(q, u_k)||^2)` and the largest
    /// singular value of `[vec C(q, u_1), ...]`, over an orthonormal basis
    /// `u_k` of the velocities `W nu` (for `C` linear in `q'`); the largest
    /// over the positions, and never below `largest[2]`. Their ratio says how
    /// close the maximisation over directions came.
    pub c3_upper: f64,
    /// States evaluated.
    pub samples: usize,
    /// States skipped, by reason.
    pub skipped: Skipped,
    /// The safety factor applied.
    pub safety: f64,
    /// The position ranges sampled (rad or m), per position-state coordinate.
    pub ranges: Vec<(f64, f64)>,
    /// The largest speed sampled per reduced velocity (rad/s or m/s).
    pub velocity: Vec<f64>,
}

/// The largest entry's magnitude (0 for an empty or zero matrix).
fn largest_entry(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a: f64, &x| a.max(x.abs()))
}

/// The induced 2-norm of `m`, computed on `m` divided by its largest entry so
/// that no square overflows or underflows (for finite entries).
fn spectral_norm(m: &DMatrix<f64>) -> f64 {
    let s = largest_entry(m);
    if s == 0.0 {
        return 0.0;
    }
    let a = m / s;
    let gram = if a.nrows() >= a.ncols() {
        a.transpose() * &a
    } else {
        &a * a.transpose()
    };
    s * sym_eigenvalues(&gram)[gram.nrows() - 1].max(0.0).sqrt()
}

/// The Euclidean norm of `v`, scaled as [`spectral_norm`] is.
fn vector_norm(v: &DMatrix<f64>) -> f64 {
    let s = largest_entry(v);
    if s == 0.0 {
        return 0.0;
    }
    s * (v / s).norm()
}

/// A plant's term as a dynamic matrix, for the estimate's own algebra.
fn dense<R: Dim, C: Dim>(m: &OMatrix<f64, R, C>) -> DMatrix<f64>
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    DMatrix::from_column_slice(m.nrows(), m.ncols(), m.as_slice())
}

fn all_finite(ms: &[&DMatrix<f64>]) -> bool {
    ms.iter().all(|m| m.iter().all(|x| x.is_finite()))
}

/// The largest meaningful sample count: enough for any model, few enough to
/// finish.
pub const MAX_SAMPLES: usize = 10_000_000;

/// Iterations of one power-iteration start, at most; each raises the value
/// found, and most starts settle to rounding within a few dozen.
const POWER_ITERATIONS: usize = 500;

/// `sum_k u_k B_k`.
fn combine(b: &[DMatrix<f64>], u: &DVector<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(b[0].nrows(), b[0].ncols());
    for (bk, &uk) in b.iter().zip(u.iter()) {
        m += bk * uk;
    }
    m
}

/// The top singular pair `(sigma, y, x)` of `m`, `m x = sigma y`.
fn top_singular_pair(m: &DMatrix<f64>) -> (f64, DVector<f64>, DVector<f64>) {
    let eig = nalgebra::SymmetricEigen::new(m.transpose() * m);
    let top = eig.eigenvalues.imax();
    let x = eig.eigenvectors.column(top).into_owned();
    let y = m * &x;
    let sigma = y.norm();
    (sigma, if sigma > 0.0 { y / sigma } else { y }, x)
}

/// The higher-order power method for `max ||sum_k u_k B_k||` over unit `u`
/// from `u0`: alternately the top singular pair `(y, x)` of the matrix at `u`
/// and `u` along `(y^T B_k x)_k`, which never lowers `||M(u)||`. Returns the
/// norm at the direction it ends at: a ratio some state has.
fn power_iteration(b: &[DMatrix<f64>], u0: &DVector<f64>) -> f64 {
    let n0 = u0.norm();
    if n0 == 0.0 {
        return 0.0;
    }
    let (mut value, mut y, mut x) = top_singular_pair(&combine(b, &(u0 / n0)));
    for _ in 0..POWER_ITERATIONS {
        let g = DVector::from_iterator(b.len(), b.iter().map(|bk| y.dot(&(bk * &x))));
        let ng = g.norm();
        if ng == 0.0 {
            break;
        }
        let next = g / ng;
        let (sigma, y1, x1) = top_singular_pair(&combine(b, &next));
        if sigma < value {
            break;
        }
        let settled = sigma <= value * (1.0 + 1e-15);
        (value, y, x) = (sigma, y1, x1);
        if settled {
            break;
        }
    }
    value
}

/// At one position, `max ||sum_k u_k A_k|| / ||W_S u||`-style ratio of `c3`:
/// `a[j]` is `C(q, W e_j)` less `C(q, 0)` for the velocities `w[j] = W e_j`
/// sampled. Returns `(found, upper)`: the largest ratio the power iteration
/// found from its starts, and a certified upper bound of the supremum (for
/// `C` linear in `q'`).
fn direction_max(a: &[DMatrix<f64>], w: &[DVector<f64>], rng: &mut SplitMix64) -> (f64, f64) {
    // q' = sum_j W_j nu_j in an orthonormal basis of span(W_j): Q = W T.
    let s = w.len();
    let mut q: Vec<DVector<f64>> = Vec::with_capacity(s);
    let mut t: Vec<DVector<f64>> = Vec::with_capacity(s);
    for (j, wj) in w.iter().enumerate() {
        let (mut v, mut tj) = (wj.clone(), DVector::from_fn(s, |i, _| f64::from(i == j)));
        // twice, so that the basis stays orthogonal to rounding
        for _ in 0..2 {
            for (qi, ti) in q.iter().zip(&t) {
                let r = qi.dot(&v);
                v -= qi * r;
                tj -= ti * r;
            }
        }
        let norm = v.norm();
        // a column W_j within rounding of the others adds no direction
        if norm > 1e-12 * wj.norm() {
            q.push(v / norm);
            t.push(tj / norm);
        }
    }
    if q.is_empty() {
        return (0.0, 0.0);
    }
    let mut b: Vec<DMatrix<f64>> = t
        .iter()
        .map(|tk| {
            let mut bk = DMatrix::zeros(a[0].nrows(), a[0].ncols());
            for (aj, &c) in a.iter().zip(tk.iter()) {
                bk += aj * c;
            }
            bk
        })
        .collect();
    let scale = b.iter().map(largest_entry).fold(0.0, f64::max);
    if scale == 0.0 || !scale.is_finite() {
        return (0.0, 0.0);
    }
    for bk in &mut b {
        *bk /= scale;
    }
    let k = b.len();
    // the Gram matrix of the unfolding [vec B_1, ..., vec B_k]
    let gram = DMatrix::from_fn(k, k, |i, j| b[i].dot(&b[j]));
    let norms: Vec<f64> = b.iter().map(spectral_norm).collect();
    let upper = (norms.iter().map(|x| x * x).sum::<f64>().sqrt())
        .min(sym_eigenvalues(&gram)[k - 1].max(0.0).sqrt());
    // starts: the unfolding's top right singular vector, the two largest B_k, and one at random
    let mut top = DVector::from_element(k, 1.0);
    for _ in 0..50 {
        let next = &gram * &top;
        let n = next.norm();
        if n == 0.0 {
            break;
        }
        top = next / n;
    }
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
    let mut starts = vec![top];
    starts.extend(
        order
            .iter()
            .take(2)
            .map(|&i| DVector::from_fn(k, |r, _| f64::from(r == i))),
    );
    starts.push(DVector::from_fn(k, |_, _| 2.0 * rng.unit() - 1.0));
    let found = starts
        .iter()
        .map(|u0| power_iteration(&b, u0))
        .fold(0.0, f64::max);
    // the found ratio is a state's, the upper bound holds: keep found <= upper
    (scale * found.min(upper), scale * upper)
}

/// A region sampled: the position ranges (rad or m) and the largest speeds
/// (rad/s or m/s), per coordinate.
type Region = (Vec<(f64, f64)>, Vec<f64>);

/// Why the plant cannot be evaluated at the sampled position state `pos`.
fn unevaluable_at(e: &Error, pos: &[f64]) -> String {
    let at: Vec<String> = pos.iter().map(|&x| format!("{}", Num(x))).collect();
    let at = format!("at the sampled position state [{}]", at.join(", "));
    match e {
        Error::Singular { matrix, .. } => format!("{matrix} is singular {at}"),
        other => format!("{at}: {other}"),
    }
}

/// The region sampled around the position state `centre` with `r` reduced
/// velocities: `request`'s, or the `limits` the plant's description gives,
/// else `pi` either side of `centre` and speeds up to 1. Of no plant's sizes,
/// so that it is compiled once.
fn region(
    limits: &StateLimits,
    request: &BoundsRequest,
    centre: &[f64],
    r: usize,
) -> Result<Region> {
    let p = centre.len();
    let ranges = match &request.ranges {
        Some(ranges) => ranges.clone(),
        None => (0..p)
            .map(|i| {
                limits.position.get(i).copied().flatten().unwrap_or((
                    centre[i] - std::f64::consts::PI,
                    centre[i] + std::f64::consts::PI,
                ))
            })
            .collect(),
    };
    if ranges.len() != p {
        return Err(Error::config(
            "bounds.ranges",
            format!(
                "has {} ranges, the position state has {p} coordinates",
                ranges.len()
            ),
        ));
    }
    for (i, &(lo, hi)) in ranges.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi && (hi - lo).is_finite()) {
            return Err(Error::config(
                format!("bounds.ranges[{i}]"),
                format!(
                    "[{}, {}]: needs finite low <= high, less than 1.8e308 apart",
                    Num(lo),
                    Num(hi)
                ),
            ));
        }
    }
    let velocity = match &request.velocity {
        None => (0..r)
            .map(|i| limits.velocity.get(i).copied().flatten().unwrap_or(1.0))
            .collect(),
        Some(v) if v.len() == 1 => vec![v[0]; r],
        Some(v) if v.len() == r => v.clone(),
        Some(v) => {
            return Err(Error::config(
                "bounds.velocity",
                format!(
                    "has {} entries: give one, or one per reduced velocity ({r})",
                    v.len()
                ),
            ))
        }
    };
    for (i, &v) in velocity.iter().enumerate() {
        // A zero speed draws no velocity, and c3 bounds |C(q, q')| / |q'| over
        // the velocities drawn.
        if !(v.is_finite() && v > 0.0) {
            let field = match &request.velocity {
                Some(given) if given.len() == 1 => "bounds.velocity".to_string(),
                _ => format!("bounds.velocity[{i}]"),
            };
            return Err(Error::config(
                field,
                format!("{}: must be finite and > 0 (rad/s or m/s)", Num(v)),
            ));
        }
    }
    Ok((ranges, velocity))
}

/// Estimates `c1..c4` for `plant` over `request`'s region (its defaults
/// centred on the position state `centre`, the initial one): `c1` from
/// `||D||`, `c2` from `||C||` at zero velocity, `c3` from
/// `||C(q, q') - C(q, 0)|| / ||q'||` maximised over the directions of `q'`
/// (and at one velocity drawn at random), `c4` from `||G||`, each the
/// largest met times the safety factor. States where the plant cannot be
/// evaluated, or where its terms overflow, are skipped and counted by reason.
pub fn estimate_bounds<Pl, S: Sizes>(
    plant: &Pl,
    request: &BoundsRequest,
    centre: &OVector<f64, S::P>,
) -> Result<BoundsEstimate>
where
    Pl: Plant<S>,
    DefaultAllocator: SizesAllocator<S>,
{
    let dims = plant.dims();
    if !(1..=MAX_SAMPLES).contains(&request.samples) {
        return Err(Error::config(
            "bounds.samples",
            format!("{}: must be 1 to {MAX_SAMPLES}", request.samples),
        ));
    }
    if !(request.safety.is_finite() && request.safety >= 1.0) {
        return Err(Error::config("bounds.safety", "must be finite and >= 1"));
    }
    let limits = plant.state_limits();
    let (ranges, velocity) = region(&limits, request, centre.as_slice(), dims.r().value())?;
    let mut rng = SplitMix64(request.seed);
    // the power iteration's random starts, drawn apart so that the states
    // sampled stay those of the seed
    let mut starts = SplitMix64(request.seed ^ 0x5DEE_CE66_D1CE_4E5B);
    let mut largest = [0.0f64; 4];
    let mut c3_upper = 0.0f64;
    let mut evaluated = 0;
    let mut skipped = Skipped::default();
    let mut overflow_at_rest = false;
    let zero = OVector::<f64, S::R>::zeros_generic(dims.r(), U1);
    for _ in 0..request.samples {
        let pos = OVector::<f64, S::P>::from_fn_generic(dims.p(), U1, |i, _| {
            let (lo, hi) = ranges[i];
            lo + (hi - lo) * rng.unit()
        });
        let nu = OVector::<f64, S::R>::from_fn_generic(dims.r(), U1, |i, _| {
            velocity[i] * (2.0 * rng.unit() - 1.0)
        });
        let evaluations = plant.evaluate(&pos, &zero).and_then(|still| {
            let moving = plant.evaluate(&pos, &nu)?;
            let mut along = Vec::new();
            for (j, &v) in velocity.iter().enumerate() {
                if v > 0.0 {
                    let mut e = zero.clone();
                    e[j] = v;
                    along.push((j, v, dense(&plant.evaluate(&pos, &e)?.c)));
                }
            }
            Ok((still, moving, along))
        });
        let (still, moving, along) = match evaluations {
            Ok(e) => e,
            Err(e) => {
                skipped.unevaluable += 1;
                skipped
                    .first_error
                    .get_or_insert_with(|| unevaluable_at(&e, pos.as_slice()));
                continue;
            }
        };
        let (d, c0, g, w) = (
            dense(&still.d),
            dense(&still.c),
            dense(&still.g),
            dense(&still.w),
        );
        let (c_moving, qdot) = (dense(&moving.c), dense(&moving.qdot));
        if !all_finite(&[&d, &c0, &g, &w]) {
            skipped.overflow += 1;
            overflow_at_rest = true;
            continue;
        }
        if !all_finite(&[&c_moving, &qdot]) || !along.iter().all(|(_, _, c)| all_finite(&[c])) {
            skipped.overflow += 1;
            continue;
        }
        evaluated += 1;
        let c_still = spectral_norm(&c0);
        largest[0] = largest[0].max(spectral_norm(&d));
        largest[1] = largest[1].max(c_still);
        let speed = vector_norm(&qdot);
        if speed > 0.0 {
            largest[2] = largest[2].max((spectral_norm(&c_moving) - c_still).max(0.0) / speed);
        }
        let a: Vec<DMatrix<f64>> = along.iter().map(|(_, v, c)| (c - &c0) / *v).collect();
        let cols: Vec<DVector<f64>> = along
            .iter()
            .map(|&(j, _, _)| w.column(j).into_owned())
            .collect();
        if !a.is_empty() {
            let (found, upper) = direction_max(&a, &cols, &mut starts);
            largest[2] = largest[2].max(found);
            c3_upper = c3_upper.max(upper);
        }
        largest[3] = largest[3].max(vector_norm(&g));
    }
    if evaluated == 0 {
        let total = skipped.total();
        return Err(if skipped.unevaluable > 0 {
            Error::config(
                "bounds.ranges",
                format!(
                    "the plant could not be evaluated at any of the {total} sampled states ({} unevaluable, e.g. {}; {} overflowed)",
                    skipped.unevaluable,
                    skipped.first_error.as_deref().unwrap_or("?"),
                    skipped.overflow
                ),
            )
        } else if overflow_at_rest {
            Error::config(
                "bounds.ranges",
                format!("the plant's terms overflow at every one of the {total} sampled positions"),
            )
        } else {
            Error::config(
                "bounds.velocity",
                format!(
                    "the plant's terms overflow at every one of the {total} sampled states, at speeds up to {}",
                    Num(velocity.iter().fold(0.0, |a: f64, &v| a.max(v)))
                ),
            )
        });
    }
    Ok(BoundsEstimate {
        bounds: largest.map(|c| c * request.safety),
        largest,
        c3_upper: c3_upper.max(largest[2]),
        samples: evaluated,
        skipped,
        safety: request.safety,
        ranges,
        velocity,
    })
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::TwoLinkCircle;

    /// On the paper's circle (q2 = pi/2) D = [[5, 2], [2, 2]] whatever q1:
    /// c1 = 6 exactly; C = [[0, -2 q1'], [2 q1', 0]] gives c2 = 0, c3 = 2
    /// (||C|| = 2 |q1'| = 2 ||q'||); ||G|| peaks at 37.344 over q1 (the
    /// README derives all four by hand).
    #[test]
    fn the_paper_arm_gets_the_readme_bounds() {
        let arm = TwoLinkCircle::paper();
        let centre = nalgebra::Vector1::new(1.0);
        let est = estimate_bounds(
            &arm,
            &BoundsRequest {
                ranges: Some(vec![(-std::f64::consts::PI, std::f64::consts::PI)]),
                velocity: Some(vec![3.0]),
                samples: 2000,
                safety: 1.0,
                seed: 7,
            },
            &centre,
        )
        .unwrap();
        assert!((est.bounds[0] - 6.0).abs() < 1e-12, "{est:?}");
        assert_eq!(est.bounds[1], 0.0);
        assert!((est.bounds[2] - 2.0).abs() < 1e-12, "{est:?}");
        assert!(
            est.bounds[3] <= 37.35 && est.bounds[3] > 0.99 * 37.35,
            "{est:?}"
        );
        assert_eq!((est.samples, est.skipped.total()), (2000, 0));
        // A narrower range meets smaller gravity torques: sampling is a lower
        // estimate of the supremum, which the safety factor covers.
        let narrow = estimate_bounds(
            &arm,
            &BoundsRequest {
                ranges: Some(vec![(1.0, 1.1)]),
                velocity: Some(vec![3.0]),
                samples: 100,
                safety: 1.5,
                seed: 7,
            },
            &centre,
        )
        .unwrap();
        assert!(narrow.largest[3] < est.largest[3]);
        assert_eq!(narrow.bounds[3], narrow.largest[3] * 1.5);
    }

    /// Two slices, `C(q, u) = u_1 B_1 + u_2 B_2 = [[u1, u2], [u2, 0]]`: its
    /// eigenvalues `(u1 +- sqrt(u1^2 + 4 u2^2)) / 2` are largest in magnitude
    /// at `u1^2 = 1/3`, where the norm is `2 / sqrt(3)`.
    #[test]
    fn the_power_iteration_finds_the_largest_norm_over_directions() {
        let b1 = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        let b2 = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]);
        let exact = 2.0 / 3f64.sqrt();
        // W's columns orthonormal: the ratio is the tensor's norm itself
        let w = vec![
            DVector::from_vec(vec![1.0, 0.0]),
            DVector::from_vec(vec![0.0, 1.0]),
        ];
        let (found, upper) = direction_max(&[b1.clone(), b2.clone()], &w, &mut SplitMix64(0));
        assert!((found - exact).abs() < 1e-12, "{found} {exact}");
        assert!(upper >= found && upper <= 2f64.sqrt() * found, "{upper}");
        // with W's columns scaled and sheared, the same velocities: the same ratio
        let sheared = vec![
            DVector::from_vec(vec![2.0, 0.0]),
            DVector::from_vec(vec![1.0, 3.0]),
        ];
        let a = [&b1 * 2.0, &b1 + &b2 * 3.0];
        let (again, _) = direction_max(&a, &sheared, &mut SplitMix64(0));
        assert!((again - found).abs() < 1e-12 * found, "{again} {found}");
    }

    #[test]
    fn norms_are_scaled_against_overflow() {
        let big = DMatrix::from_row_slice(2, 2, &[1e300, 0.0, 0.0, -2e300]);
        assert_eq!(spectral_norm(&big), 2e300);
        let tiny = DMatrix::from_row_slice(2, 1, &[3e-300, 4e-300]);
        assert!((vector_norm(&tiny) - 5e-300).abs() < 1e-313);
    }

    /// Without ranges, the region is pi either side of the centre (the arm's
    /// description gives no limits) and speeds up to 1; a huge speed still
    /// gives c3 = 2, one whose terms overflow is refused naming the velocity.
    #[test]
    fn the_default_region_and_overflowing_speeds() {
        let arm = TwoLinkCircle::paper();
        let request = BoundsRequest {
            ranges: None,
            velocity: None,
            samples: 50,
            safety: 1.0,
            seed: 1,
        };
        let est = estimate_bounds(&arm, &request, &nalgebra::Vector1::new(0.5)).unwrap();
        let pi = std::f64::consts::PI;
        assert_eq!(est.ranges, vec![(0.5 - pi, 0.5 + pi)]);
        assert_eq!(est.velocity, vec![1.0]);
        assert!((est.largest[2] - 2.0).abs() < 1e-12 && est.c3_upper >= est.largest[2]);
        let fast = BoundsRequest {
            velocity: Some(vec![1e160]),
            ..request.clone()
        };
        let est = estimate_bounds(&arm, &fast, &nalgebra::Vector1::new(0.5)).unwrap();
        assert!((est.largest[2] - 2.0).abs() < 1e-12, "{est:?}");
        let overflowing = BoundsRequest {
            velocity: Some(vec![1.7e308]),
            ..request
        };
        match estimate_bounds(&arm, &overflowing, &nalgebra::Vector1::new(0.5)) {
            Err(Error::Config { field, message }) => {
                assert_eq!(field, "bounds.velocity");
                assert!(message.contains("overflow"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_requests_name_their_field() {
        let arm = TwoLinkCircle::paper();
        let centre = nalgebra::Vector1::new(1.0);
        let good = BoundsRequest {
            ranges: Some(vec![(0.0, 1.0)]),
            velocity: Some(vec![1.0]),
            samples: 10,
            safety: 1.2,
            seed: 0,
        };
        for (bad, field) in [
            (
                BoundsRequest {
                    ranges: Some(vec![]),
                    ..good.clone()
                },
                "bounds.ranges",
            ),
            (
                BoundsRequest {
                    ranges: Some(vec![(1.0, 0.0)]),
                    ..good.clone()
                },
                "bounds.ranges[0]",
            ),
            (
                BoundsRequest {
                    samples: 0,
                    ..good.clone()
                },
                "bounds.samples",
            ),
            (
                BoundsRequest {
                    safety: 0.5,
                    ..good.clone()
                },
                "bounds.safety",
            ),
            (
                BoundsRequest {
                    velocity: Some(vec![f64::NAN]),
                    ..good.clone()
                },
                "bounds.velocity",
            ),
        ] {
            match estimate_bounds(&arm, &bad, &centre) {
                Err(Error::Config { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }
}
