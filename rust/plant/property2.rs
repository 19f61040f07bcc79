//! Estimates of Property 2's bounds for a model: `||D(q)|| <= c1`,
//! `||C(q, q')|| <= c2 + c3 ||q'||`, `||G(q)|| <= c4` over a region of the
//! constrained motion, from the plant's terms at sampled states.
//!
//! Sampling gives the largest values it meets, which can only be at most the
//! true suprema: an estimate, made safer by a stated factor. Its check is a
//! study of Theorem 1's bound with plants drawn within it.

use super::Plant;
use crate::dims::LoopAllocator;
use crate::error::{Error, Result};
use crate::linalg::sym_eigenvalues;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};

/// Where and how densely to sample.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundsRequest {
    /// Per position-state coordinate, the range `[low, high]` sampled (rad or
    /// m): the reduced coordinates `q1` of a holonomic plant, `q` of a
    /// nonholonomic one.
    pub ranges: Vec<(f64, f64)>,
    /// The largest `|nu|` sampled (per coordinate, rad/s or m/s).
    pub velocity: f64,
    /// Number of sampled states (each also at zero velocity, for `c2`).
    pub samples: usize,
    /// The factor the largest values are multiplied by (>= 1).
    pub safety: f64,
    /// Seed of the sampler; equal seeds give equal estimates on every platform.
    pub seed: u64,
}

/// Property 2's bounds `c1..c4` estimated for a model.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundsEstimate {
    /// `[c1, c2, c3, c4]`: the largest values met times the safety factor.
    pub bounds: [f64; 4],
    /// The largest values met, before the safety factor.
    pub largest: [f64; 4],
    /// States evaluated.
    pub samples: usize,
    /// States skipped because the plant cannot be evaluated there (the
    /// reduction breaks down, or the completion has no solution).
    pub skipped: usize,
    /// The safety factor applied.
    pub safety: f64,
}

/// The induced 2-norm of a square matrix.
fn spectral_norm_square<N: Dim>(m: &OMatrix<f64, N, N>) -> f64
where
    DefaultAllocator: nalgebra::allocator::Allocator<N, N> + nalgebra::allocator::Allocator<N>,
{
    let gram = m.transpose() * m;
    sym_eigenvalues(&gram)[m.nrows() - 1].max(0.0).sqrt()
}

/// SplitMix64, uniform in `[0, 1)`: portable and seedable.
struct Sampler(u64);

impl Sampler {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The largest meaningful sample count: enough for any model, few enough to
/// finish.
pub const MAX_SAMPLES: usize = 10_000_000;

/// Estimates `c1..c4` for `plant` over `request`'s region: `c1` from `||D||`,
/// `c2` from `||C||` at zero velocity, `c3` from `(||C|| - c2) / ||q'||`,
/// `c4` from `||G||`, each the largest met times the safety factor.
pub fn estimate_bounds<Pl, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>(
    plant: &Pl,
    request: &BoundsRequest,
) -> Result<BoundsEstimate>
where
    Pl: Plant<N, M, R, C, P>,
    DefaultAllocator: LoopAllocator<N, M, R, C, P>,
{
    let dims = plant.dims();
    let p = dims.p.value();
    if request.ranges.len() != p {
        return Err(Error::config(
            "bounds.ranges",
            format!(
                "has {} ranges, the position state has {p} coordinates",
                request.ranges.len()
            ),
        ));
    }
    for (i, &(lo, hi)) in request.ranges.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(Error::config(
                format!("bounds.ranges[{i}]"),
                format!("[{lo}, {hi}]: needs finite low <= high"),
            ));
        }
    }
    if !(request.velocity.is_finite() && request.velocity >= 0.0) {
        return Err(Error::config("bounds.velocity", "must be finite and >= 0"));
    }
    if !(1..=MAX_SAMPLES).contains(&request.samples) {
        return Err(Error::config(
            "bounds.samples",
            format!("{}: must be 1 to {MAX_SAMPLES}", request.samples),
        ));
    }
    if !(request.safety.is_finite() && request.safety >= 1.0) {
        return Err(Error::config("bounds.safety", "must be finite and >= 1"));
    }
    let mut rng = Sampler(request.seed);
    let mut largest = [0.0f64; 4];
    let (mut evaluated, mut skipped) = (0, 0);
    let zero = OVector::<f64, R>::zeros_generic(dims.r, U1);
    for _ in 0..request.samples {
        let pos = OVector::<f64, P>::from_fn_generic(dims.p, U1, |i, _| {
            let (lo, hi) = request.ranges[i];
            lo + (hi - lo) * rng.unit()
        });
        let nu = OVector::<f64, R>::from_fn_generic(dims.r, U1, |_, _| {
            request.velocity * (2.0 * rng.unit() - 1.0)
        });
        let (Ok(moving), Ok(still)) = (plant.evaluate(&pos, &nu), plant.evaluate(&pos, &zero))
        else {
            skipped += 1;
            continue;
        };
        evaluated += 1;
        let c_still = spectral_norm_square(&still.c);
        largest[0] = largest[0].max(spectral_norm_square(&moving.d));
        largest[1] = largest[1].max(c_still);
        let speed = moving.qdot.norm();
        if speed > 0.0 {
            let c_moving = spectral_norm_square(&moving.c);
            largest[2] = largest[2].max((c_moving - c_still).max(0.0) / speed);
        }
        largest[3] = largest[3].max(moving.g.norm());
    }
    if evaluated == 0 {
        return Err(Error::config(
            "bounds.ranges",
            format!("the plant could not be evaluated at any of the {skipped} sampled states"),
        ));
    }
    Ok(BoundsEstimate {
        bounds: largest.map(|c| c * request.safety),
        largest,
        samples: evaluated,
        skipped,
        safety: request.safety,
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
        let est = estimate_bounds(
            &arm,
            &BoundsRequest {
                ranges: vec![(-std::f64::consts::PI, std::f64::consts::PI)],
                velocity: 3.0,
                samples: 2000,
                safety: 1.0,
                seed: 7,
            },
        )
        .unwrap();
        assert!((est.bounds[0] - 6.0).abs() < 1e-12, "{est:?}");
        assert_eq!(est.bounds[1], 0.0);
        assert!((est.bounds[2] - 2.0).abs() < 1e-12, "{est:?}");
        assert!(
            est.bounds[3] <= 37.35 && est.bounds[3] > 0.99 * 37.35,
            "{est:?}"
        );
        assert_eq!((est.samples, est.skipped), (2000, 0));
        // A narrower range meets smaller gravity torques: sampling is a lower
        // estimate of the supremum, which the safety factor covers.
        let narrow = estimate_bounds(
            &arm,
            &BoundsRequest {
                ranges: vec![(1.0, 1.1)],
                velocity: 3.0,
                samples: 100,
                safety: 1.5,
                seed: 7,
            },
        )
        .unwrap();
        assert!(narrow.largest[3] < est.largest[3]);
        assert_eq!(narrow.bounds[3], narrow.largest[3] * 1.5);
    }

    #[test]
    fn bad_requests_name_their_field() {
        let arm = TwoLinkCircle::paper();
        let good = BoundsRequest {
            ranges: vec![(0.0, 1.0)],
            velocity: 1.0,
            samples: 10,
            safety: 1.2,
            seed: 0,
        };
        for (bad, field) in [
            (
                BoundsRequest {
                    ranges: vec![],
                    ..good.clone()
                },
                "bounds.ranges",
            ),
            (
                BoundsRequest {
                    ranges: vec![(1.0, 0.0)],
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
                    velocity: f64::NAN,
                    ..good.clone()
                },
                "bounds.velocity",
            ),
        ] {
            match estimate_bounds(&arm, &bad) {
                Err(Error::Config { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }
}
