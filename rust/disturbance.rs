//! External disturbances `d(t)` added to the plant as in (1). The paper's
//! scenarios use none (docs/errata.md, erratum 8).

use crate::splitmix::SplitMix64;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U1};

/// A disturbance, bounded by `sup |d(t)| <= |amplitude|` (the `c5` of
/// Property 2).
#[derive(Clone, Debug, PartialEq)]
pub enum Disturbance<N: Dim>
where
    DefaultAllocator: Allocator<N>,
{
    /// `d = 0`.
    None,
    /// A constant generalized force (N or N m).
    Constant(OVector<f64, N>),
    /// `amplitude * sin(omega t + phase)`, per coordinate.
    Sinusoid {
        /// Amplitude (N or N m).
        amplitude: OVector<f64, N>,
        /// Angular frequency (rad/s).
        omega: OVector<f64, N>,
        /// Phase (rad).
        phase: OVector<f64, N>,
    },
    /// A seeded random multisine: coordinate `i` is
    /// `amplitude_i * sum_j w_ij sin(omega_ij t + phi_ij)`, weights summing to
    /// one, frequencies drawn in `(0, max_omega]`: smooth and bounded by the
    /// amplitude.
    Random {
        /// Bound per coordinate (N or N m).
        amplitude: OVector<f64, N>,
        /// `(weight, omega, phase)` per component and coordinate.
        components: Vec<[OVector<f64, N>; 3]>,
    },
}

impl<N: Dim> Disturbance<N>
where
    DefaultAllocator: Allocator<N>,
{
    /// A random multisine with `count` components, frequencies up to
    /// `max_omega` (rad/s), drawn from `seed`. Equal seeds give equal signals
    /// on every platform.
    pub fn random(amplitude: OVector<f64, N>, max_omega: f64, count: usize, seed: u64) -> Self {
        let mut rng = SplitMix64(seed);
        let mut comps = Vec::with_capacity(count);
        let n = amplitude.shape_generic().0;
        let mut total = OVector::<f64, N>::zeros_generic(n, U1);
        for _ in 0..count {
            let w = OVector::<f64, N>::from_fn_generic(n, U1, |_, _| rng.unit() + 1e-3);
            let om =
                OVector::<f64, N>::from_fn_generic(n, U1, |_, _| (1.0 - rng.unit()) * max_omega);
            let ph = OVector::<f64, N>::from_fn_generic(n, U1, |_, _| {
                rng.unit() * std::f64::consts::TAU
            });
            total += &w;
            comps.push([w, om, ph]);
        }
        for c in &mut comps {
            c[0] = c[0].component_div(&total);
        }
        Disturbance::Random {
            amplitude,
            components: comps,
        }
    }

    /// The disturbance at time `t` (s) on `n` coordinates.
    #[inline]
    pub fn at(&self, t: f64, n: N) -> OVector<f64, N> {
        match self {
            Disturbance::None => OVector::zeros_generic(n, U1),
            Disturbance::Constant(v) => v.clone(),
            Disturbance::Sinusoid {
                amplitude,
                omega,
                phase,
            } => OVector::from_fn_generic(n, U1, |i, _| {
                amplitude[i] * (omega[i] * t + phase[i]).sin()
            }),
            Disturbance::Random {
                amplitude,
                components,
            } => {
                let mut d = OVector::<f64, N>::zeros_generic(n, U1);
                for [w, om, ph] in components {
                    for i in 0..n.value() {
                        d[i] += w[i] * (om[i] * t + ph[i]).sin();
                    }
                }
                d.component_mul(amplitude)
            }
        }
    }

    /// `f -= d(t)` in place, nothing allocated; with no disturbance `f` is
    /// left as it is (subtracting zeros would still cost one subtraction per
    /// coordinate in every stage).
    #[inline]
    pub fn subtract_in_place(&self, t: f64, f: &mut OVector<f64, N>) {
        match self {
            Disturbance::None => {}
            Disturbance::Constant(v) => {
                for i in 0..f.nrows() {
                    f[i] -= v[i];
                }
            }
            Disturbance::Sinusoid {
                amplitude,
                omega,
                phase,
            } => {
                for i in 0..f.nrows() {
                    f[i] -= amplitude[i] * (omega[i] * t + phase[i]).sin();
                }
            }
            Disturbance::Random {
                amplitude,
                components,
            } => {
                for i in 0..f.nrows() {
                    let mut d = 0.0;
                    for [w, om, ph] in components {
                        d += w[i] * (om[i] * t + ph[i]).sin();
                    }
                    f[i] -= d * amplitude[i];
                }
            }
        }
    }

    /// A bound on `sup_t |d(t)|` (the constant `c5`).
    pub fn bound(&self) -> f64 {
        match self {
            Disturbance::None => 0.0,
            Disturbance::Constant(v) => v.norm(),
            Disturbance::Sinusoid { amplitude, .. } | Disturbance::Random { amplitude, .. } => {
                amplitude.norm()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn random_is_seeded_and_bounded() {
        let a = Vector2::new(0.5, 2.0);
        let d1 = Disturbance::random(a, 10.0, 8, 42);
        let d2 = Disturbance::random(a, 10.0, 8, 42);
        let d3 = Disturbance::random(a, 10.0, 8, 43);
        let mut differs = false;
        for k in 0..2000 {
            let t = k as f64 * 0.01;
            let n = nalgebra::U2;
            let v = d1.at(t, n);
            assert_eq!(v, d2.at(t, n));
            differs |= v != d3.at(t, n);
            assert!(v[0].abs() <= 0.5 && v[1].abs() <= 2.0);
        }
        assert!(differs);
        assert!((d1.bound() - a.norm()).abs() < 1e-15);
    }
}
