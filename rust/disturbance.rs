//! External disturbances `d(t)` added to the plant as in (1). The paper's
//! scenarios use none (DESIGN.md, erratum 8).

use nalgebra::SVector;

/// A disturbance, bounded by `sup |d(t)| <= |amplitude|` (the `c5` of
/// Property 2).
#[derive(Clone, Debug, PartialEq)]
pub enum Disturbance<const N: usize> {
    /// `d = 0`.
    None,
    /// A constant generalized force (N or N m).
    Constant(SVector<f64, N>),
    /// `amplitude * sin(omega t + phase)`, per coordinate.
    Sinusoid {
        /// Amplitude (N or N m).
        amplitude: SVector<f64, N>,
        /// Angular frequency (rad/s).
        omega: SVector<f64, N>,
        /// Phase (rad).
        phase: SVector<f64, N>,
    },
    /// A seeded random multisine: coordinate `i` is
    /// `amplitude_i * sum_j w_ij sin(omega_ij t + phi_ij)`, weights summing to
    /// one, frequencies drawn in `(0, max_omega]`: smooth and bounded by the
    /// amplitude.
    Random {
        /// Bound per coordinate (N or N m).
        amplitude: SVector<f64, N>,
        /// `(weight, omega, phase)` per component and coordinate.
        components: Vec<[SVector<f64, N>; 3]>,
    },
}

impl<const N: usize> Disturbance<N> {
    /// A random multisine with `count` components, frequencies up to
    /// `max_omega` (rad/s), drawn from `seed`. Equal seeds give equal signals
    /// on every platform.
    pub fn random(amplitude: SVector<f64, N>, max_omega: f64, count: usize, seed: u64) -> Self {
        let mut rng = SplitMix64(seed);
        let mut comps = Vec::with_capacity(count);
        let mut total = SVector::<f64, N>::zeros();
        for _ in 0..count {
            let w = SVector::<f64, N>::from_fn(|_, _| rng.unit() + 1e-3);
            let om = SVector::<f64, N>::from_fn(|_, _| (1.0 - rng.unit()) * max_omega);
            let ph = SVector::<f64, N>::from_fn(|_, _| rng.unit() * std::f64::consts::TAU);
            total += w;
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

    /// The disturbance at time `t` (s).
    #[inline]
    pub fn at(&self, t: f64) -> SVector<f64, N> {
        match self {
            Disturbance::None => SVector::zeros(),
            Disturbance::Constant(v) => *v,
            Disturbance::Sinusoid {
                amplitude,
                omega,
                phase,
            } => SVector::from_fn(|i, _| amplitude[i] * (omega[i] * t + phase[i]).sin()),
            Disturbance::Random {
                amplitude,
                components,
            } => {
                let mut d = SVector::<f64, N>::zeros();
                for [w, om, ph] in components {
                    for i in 0..N {
                        d[i] += w[i] * (om[i] * t + ph[i]).sin();
                    }
                }
                d.component_mul(amplitude)
            }
        }
    }

    /// `f - d(t)`: with no disturbance, `f` itself (subtracting zeros would
    /// still cost one subtraction per coordinate in every stage).
    #[inline(always)]
    pub fn subtract_from(&self, t: f64, f: SVector<f64, N>) -> SVector<f64, N> {
        match self {
            Disturbance::None => f,
            _ => f - self.at(t),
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

/// SplitMix64: a tiny, portable, seedable generator (no dependency, the
/// same stream on every platform).
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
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
            let v = d1.at(t);
            assert_eq!(v, d2.at(t));
            differs |= v != d3.at(t);
            assert!(v[0].abs() <= 0.5 && v[1].abs() <= 2.0);
        }
        assert!(differs);
        assert!((d1.bound() - a.norm()).abs() < 1e-15);
    }
}
