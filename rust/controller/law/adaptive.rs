//! The adaptive robust laws (15)-(16) (holonomic) and (20)-(21)
//! (nonholonomic): the bounds are estimated on line, `c_hat_i' = -sigma
//! c_hat_i + gamma_i |s|^2 Phi_i^2 / (|s| Phi_i + delta)`, and the robust
//! term is `s sum_i c_hat_i Phi_i^2 / (|s| Phi_i + delta)` (Theorems 3 and 4).

use super::{ControlLaw, RobustInputs};
use crate::controller::bounds;

/// The adaptive law with its adaptation gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// Adaptation gains `gamma_i > 0`; paper: 0.1.
    pub gamma: [f64; 5],
    /// The true bounds `c1..c5` of Property 2 when they are known: the law
    /// never reads them; they are used only to record the Lyapunov function
    /// of Theorems 3/4 with `c_tilde = c_hat - c` and its `delta_bar`
    /// (erratum 11). `None`: `V` is the printed (18), with `c_hat`.
    pub true_bounds: Option<[f64; 5]>,
}

impl ControlLaw for Adaptive {
    fn reads_delta(&self) -> bool {
        true
    }

    /// One estimate per bound `c1..c5`.
    fn estimates(&self) -> usize {
        5
    }

    #[inline(always)]
    fn robust_terms(&self, at: &RobustInputs<'_>, c_hat_rate: &mut [f64]) -> Option<f64> {
        let (phi, ns, delta, sigma) = (at.phi, at.norm_s, at.delta, at.sigma);
        // Five of each by construction (`estimates`): as arrays, the loop
        // below is unrolled with no bounds checks.
        let (Ok(c_hat), Ok(c_hat_rate)) = (
            <&[f64; 5]>::try_from(at.c_hat),
            <&mut [f64; 5]>::try_from(c_hat_rate),
        ) else {
            return None;
        };
        let mut wc = [0.0; 5];
        for i in 0..5 {
            // One division serves both (16) and the robust term: both carry
            // Phi_i^2 / (|s| Phi_i + delta), zero when Phi_i is.
            let w = bounds::weight(ns, phi[i], delta);
            wc[i] = w * c_hat[i];
            c_hat_rate[i] = -sigma * c_hat[i] + self.gamma[i] * w * ns * ns;
        }
        // The gain of the robust term s sum_i c_hat_i Phi_i^2 / (|s| Phi_i +
        // delta), summed in pairs: the torque waits for this sum (and the next
        // state for the torque), so its additions are not made one after another.
        Some(((wc[0] + wc[1]) + (wc[2] + wc[3])) + wc[4])
    }

    /// `sum_i max(c_hat_i, 0) Phi_i^2`: `G = sum_i c_hat_i Phi_i^2 / (|s|
    /// Phi_i + delta)` is at most that over `delta` (at these estimates).
    fn gain_numerator(&self, phi: [f64; 5], c_hat: &[f64]) -> f64 {
        c_hat.iter().zip(phi).map(|(c, p)| c.max(0.0) * p * p).sum()
    }

    /// Theorems 3 and 4: `min{lambda_min(W^T K W), sigma / (2 gamma_i)} /
    /// max{lambda_max(W^T D W), 1 / gamma_i}` over `i` (docs/theory.md).
    fn rate_bound(&self, gain: f64, inertia: f64, sigma: f64) -> f64 {
        let (mut lo, mut hi) = (gain, inertia);
        for g in self.gamma {
            lo = lo.min(sigma / (2.0 * g));
            hi = hi.max(1.0 / g);
        }
        lo / hi
    }

    /// With known true bounds `c`: `delta sum c_i + sigma sum c_i^2 / (2
    /// gamma_i)` (Theorems 3 and 4, docs/theory.md); NaN otherwise.
    fn delta_bar(&self, delta: f64, sigma: f64) -> f64 {
        match self.true_bounds {
            Some(c) => (0..5)
                .map(|i| delta * c[i] + sigma * c[i] * c[i] / (2.0 * self.gamma[i]))
                .sum(),
            None => f64::NAN,
        }
    }

    /// `sum_i c_tilde_i^2 / (2 gamma_i)` with `c_tilde = c_hat - c` when the
    /// true bounds `c` are known (erratum 11), else the printed (18)'s
    /// `sum_i c_hat_i^2 / (2 gamma_i)`.
    fn estimates_energy(&self, c_hat: &[f64]) -> f64 {
        let c = self.true_bounds.unwrap_or([0.0; 5]);
        c_hat
            .iter()
            .zip(c)
            .zip(self.gamma)
            .map(|((c_hat, c), gamma)| {
                let ct = c_hat - c;
                ct * ct / (2.0 * gamma)
            })
            .sum::<f64>()
    }
}
