//! The bounding functions `Phi_1..Phi_5` of (15) and `Psi_1..Psi_5` of (20).
//!
//! With `W = L` (holonomic) or `W = H` (nonholonomic) and the reference
//! velocity `nu_r = y_d' - rho e` (docs/conventions.md):
//! `Phi_1 = |W| |d/dt[W nu_r]|`, `Phi_2 = |W| |W nu_r|`,
//! `Phi_3 = |W| |q'| |W nu_r|`, `Phi_4 = Phi_5 = |W|`. The robust laws (7)
//! and (14) use `Phi = sum_i c_i Phi_i`.

use super::workspace::LawWorkspace;
use crate::dims::{Sizes, SizesAllocator};
use crate::linalg::{norm, spectral_norm};
use crate::plant::Terms;
use nalgebra::{DefaultAllocator, OMatrix, OVector};

/// `[Phi_1, ..., Phi_5]` at `terms` for reference velocity `nu_r` and its
/// rate `nu_r_dot = y_d'' - rho e'` (no measured acceleration enters):
/// [`bounding_functions_into`] in buffers allocated here.
pub fn bounding_functions<S: Sizes>(
    terms: &Terms<S>,
    nu_r: &OVector<f64, S::R>,
    nu_r_dot: &OVector<f64, S::R>,
) -> [f64; 5]
where
    DefaultAllocator: SizesAllocator<S>,
{
    let r = terms.w.shape_generic().1;
    let orthonormal =
        terms.w.transpose() * &terms.w == OMatrix::<f64, S::R, S::R>::identity_generic(r, r);
    let mut ws = LawWorkspace::for_terms(terms);
    bounding_functions_into(terms, nu_r, nu_r_dot, orthonormal, &mut ws)
}

/// [`bounding_functions`] when it is known whether `W` has orthonormal
/// columns (`W^T W = I`, which the controller tests anyway for `W^+`), with
/// the buffers of `ws`: nothing allocated.
///
/// Such a `W` keeps lengths, and with `W' = 0` (the arms' `W = L = (1, 0,
/// ...)`) the norms need no square root: `|W| = 1`, `|d/dt[W nu_r]| =
/// |nu_r'|`, `|W nu_r| = |nu_r|` and `|q'| = |W nu| = |nu|`. Where no square
/// underflows these are the general formulas' values bit for bit
/// (`sqrt(x^2) = |x|` in IEEE arithmetic), and they take the square roots off
/// the chain the torque waits for.
#[inline]
pub(crate) fn bounding_functions_into<S: Sizes>(
    terms: &Terms<S>,
    nu_r: &OVector<f64, S::R>,
    nu_r_dot: &OVector<f64, S::R>,
    orthonormal: bool,
    ws: &mut LawWorkspace<S>,
) -> [f64; 5]
where
    DefaultAllocator: SizesAllocator<S>,
{
    if orthonormal && terms.w_dot.iter().all(|x| *x == 0.0) {
        let nv = norm(nu_r);
        return [norm(nu_r_dot), nv, norm(&terms.nu) * nv, 1.0, 1.0];
    }
    let norm_w = spectral_norm(&terms.w, &mut ws.spectral);
    let [v_r, a_r, wa, _] = &mut ws.full;
    terms.w.mul_to(nu_r, v_r);
    terms.w_dot.mul_to(nu_r, a_r);
    terms.w.mul_to(nu_r_dot, wa);
    *a_r += &*wa;
    let nv = norm(v_r);
    [
        norm_w * norm(a_r),
        norm_w * nv,
        norm_w * norm(&terms.qdot) * nv,
        norm_w,
        norm_w,
    ]
}

/// `Phi^2 / (|s| Phi + delta)`, and zero when `phi = 0` or `|s| = 0`, where
/// the robust term `s Phi^2 / (|s| Phi + delta)` and the adaptation's
/// `|s|^2 Phi^2 / (|s| Phi + delta)` are zero whatever `delta` is.
///
/// `delta(t)` can reach exactly 0 in a valid configuration (an exponential
/// schedule with no floor underflows after about 745 / rate seconds): the law
/// is then the discontinuous sliding-mode law `Phi s / |s|`, and this guard
/// keeps its value at `s = 0` (where the division is 0/0) at 0.
#[inline]
pub fn weight(norm_s: f64, phi: f64, delta: f64) -> f64 {
    let den = norm_s * phi + delta;
    if phi == 0.0 || norm_s == 0.0 || den == 0.0 {
        0.0
    } else {
        phi * phi / den
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_robust_term_is_zero_at_s_zero_whatever_delta() {
        for delta in [0.0, 5e-324, 1e-300, 1.0] {
            assert_eq!(weight(0.0, 2.0, delta), 0.0, "delta {delta}");
            let term = nalgebra::Vector2::<f64>::zeros() * weight(0.0, 2.0, delta);
            assert!(term.iter().all(|x| *x == 0.0), "delta {delta}: {term}");
        }
        // Off s = 0 with delta = 0: the sliding-mode limit Phi s / |s|.
        let s = nalgebra::Vector2::new(3.0, 4.0);
        assert_eq!(s * weight(5.0, 2.0, 0.0), s * (2.0 / 5.0));
        // An underflowing |s| Phi with delta = 0 is no division by zero.
        assert_eq!(weight(1e-200, 1e-200, 0.0), 0.0);
    }
    use crate::plant::{Plant, TwoLinkCircle};
    use nalgebra::Vector1;

    /// The shortcut for an orthonormal `W` with `W' = 0` gives the general
    /// formulas' values bit for bit, over magnitudes from 1e-100 to 1e100.
    #[test]
    fn orthonormal_shortcut_is_the_general_formula() {
        let plant = TwoLinkCircle::paper();
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            // Sign from the lowest bit, magnitude from the top 52.
            let unit = (seed >> 12) as f64 / (1u64 << 52) as f64;
            let sign = if seed & 1 == 0 { 1.0 } else { -1.0 };
            sign * 10f64.powf(200.0 * unit - 100.0)
        };
        for _ in 0..10_000 {
            let terms = plant
                .evaluate(&Vector1::new(next()), &Vector1::new(next()))
                .unwrap();
            let (nu_r, nu_r_dot) = (Vector1::new(next()), Vector1::new(next()));
            let mut ws = LawWorkspace::for_terms(&terms);
            let fast = bounding_functions_into(&terms, &nu_r, &nu_r_dot, true, &mut ws);
            let general = bounding_functions_into(&terms, &nu_r, &nu_r_dot, false, &mut ws);
            assert_eq!(fast, general, "nu = {}, nu_r = {nu_r}", terms.nu);
            assert_eq!(bounding_functions(&terms, &nu_r, &nu_r_dot), fast);
        }
    }
}
