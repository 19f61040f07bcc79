//! The bounding functions `Phi_1..Phi_5` of (15) and `Psi_1..Psi_5` of (20).
//!
//! With `W = L` (holonomic) or `W = H` (nonholonomic) and the reference
//! velocity `nu_r = y_d' - rho e` (DESIGN.md, Conventions):
//! `Phi_1 = |W| |d/dt[W nu_r]|`, `Phi_2 = |W| |W nu_r|`,
//! `Phi_3 = |W| |q'| |W nu_r|`, `Phi_4 = Phi_5 = |W|`. The robust laws (7)
//! and (14) use `Phi = sum_i c_i Phi_i`.

use crate::linalg::{norm, spectral_norm};
use crate::plant::Terms;
use nalgebra::SVector;

/// `[Phi_1, ..., Phi_5]` at `terms` for reference velocity `nu_r` and its
/// rate `nu_r_dot = y_d'' - rho e'` (no measured acceleration enters).
#[inline]
pub fn bounding_functions<const N: usize, const M: usize, const R: usize, const C: usize>(
    terms: &Terms<N, M, R, C>,
    nu_r: &SVector<f64, R>,
    nu_r_dot: &SVector<f64, R>,
) -> [f64; 5] {
    let norm_w = spectral_norm(&terms.w);
    let v_r = terms.w * nu_r;
    let a_r = terms.w_dot * nu_r + terms.w * nu_r_dot;
    let nv = norm(&v_r);
    [
        norm_w * norm(&a_r),
        norm_w * nv,
        norm_w * norm(&terms.qdot) * nv,
        norm_w,
        norm_w,
    ]
}

/// The robust term `s Phi^2 / (|s| Phi + delta)` for one bounding function
/// `phi` (`norm_s = |s|`); zero when `phi = 0`.
#[inline]
pub fn robust_term<const R: usize>(
    s: &SVector<f64, R>,
    norm_s: f64,
    phi: f64,
    delta: f64,
) -> SVector<f64, R> {
    s * weight(norm_s, phi, delta)
}

/// `Phi^2 / (|s| Phi + delta)`, zero when `phi = 0` (even where `delta` has
/// decayed to zero).
#[inline]
pub fn weight(norm_s: f64, phi: f64, delta: f64) -> f64 {
    if phi == 0.0 {
        0.0
    } else {
        phi * phi / (norm_s * phi + delta)
    }
}
