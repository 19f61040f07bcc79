//! `sin` and `cos` of one angle from one range reduction, inlined into the
//! hot path.
//!
//! Every evaluation of a plant needs both functions of its angles. glibc's
//! `sincos` saves and restores the floating-point environment on every call,
//! which costs more than its polynomials; this is musl's algorithm (from
//! FreeBSD's msun: Cody-Waite reduction by `pi/2` in up to three rounds, then
//! the degree-13 and degree-14 kernels), with an error below one ulp. Angles
//! beyond `2^20 pi/2` go to the standard library, which reduces them exactly.
//!
//! [`Angle`] serves evaluations a small step away from an angle whose sine
//! and cosine are known, as the stages of one integrator step are: a rotation
//! by the step, a few multiplications with no range reduction, and so a short
//! chain of dependent operations between one stage and the next.

/// Largest `|x|` reduced here (`2^20 pi/2`); beyond it, the standard library.
const MEDIUM: f64 = 1_647_099.0;

const TOINT: f64 = 1.5 / f64::EPSILON;
const PIO4: f64 = std::f64::consts::FRAC_PI_4;
const INVPIO2: f64 = std::f64::consts::FRAC_2_PI;
// musl's constants, bit for bit. pi/2 in 33-bit pieces and their tails:
const PIO2_1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000);
const PIO2_1T: f64 = f64::from_bits(0x3dd0_b461_1a62_6331);
const PIO2_2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000);
const PIO2_2T: f64 = f64::from_bits(0x3ba3_198a_2e03_7073);
const PIO2_3: f64 = f64::from_bits(0x3ba3_198a_2e00_0000);
const PIO2_3T: f64 = f64::from_bits(0x397b_839a_2520_49c1);
// the minimax polynomials of the kernels:
const S1: f64 = f64::from_bits(0xbfc5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3f81_1111_1110_f8a6);
const S3: f64 = f64::from_bits(0xbf2a_01a0_19c1_61d5);
const S4: f64 = f64::from_bits(0x3ec7_1de3_57b1_fe7d);
const S5: f64 = f64::from_bits(0xbe5a_e5e6_8a2b_9ceb);
const S6: f64 = f64::from_bits(0x3de5_d93a_5acf_d57c);

const C1: f64 = f64::from_bits(0x3fa5_5555_5555_554c);
const C2: f64 = f64::from_bits(0xbf56_c16c_16c1_5177);
const C3: f64 = f64::from_bits(0x3efa_01a0_19cb_1590);
const C4: f64 = f64::from_bits(0xbe92_7e4f_809c_52ad);
const C5: f64 = f64::from_bits(0x3e21_ee9e_bdb4_b1c4);
const C6: f64 = f64::from_bits(0xbda8_fae9_be88_38d4);

/// `sin(x + y)` for `|x + y| <= pi/4`, `y` the tail of `x`.
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// `cos(x + y)` for `|x + y| <= pi/4`, `y` the tail of `x`.
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// Biased binary exponent of `x`.
#[inline(always)]
fn exponent(x: f64) -> i64 {
    ((x.to_bits() >> 52) & 0x7ff) as i64
}

/// One more round of the reduction of the remainder `r` by `f` times the next
/// piece `p` of pi/2 (tail `pt`): the new remainder and its correction.
#[inline(always)]
fn next_round(r: f64, f: f64, p: f64, pt: f64) -> (f64, f64) {
    let w = f * p;
    let rr = r - w;
    (rr, f * pt - ((r - rr) - w))
}

/// `x = n pi/2 + y0 + y1` with `|y0 + y1| <= pi/4` (about), for `|x| < MEDIUM`.
#[inline(always)]
fn reduce(x: f64) -> (i64, f64, f64) {
    // Round to nearest is the only rounding mode Rust code runs in (LLVM
    // assumes the default environment), so the quotient is never off by one
    // and musl's corrections for directed rounding are left out.
    let f = x * INVPIO2 + TOINT - TOINT;
    let mut r = x - f * PIO2_1;
    let mut w = f * PIO2_1T;
    let mut y0 = r - w;
    let ex = exponent(x);
    // Cancellation took more than 16 bits: a second piece of pi/2, and a
    // third past 49 bits (this covers every double below MEDIUM).
    if ex - exponent(y0) > 16 {
        (r, w) = next_round(r, f, PIO2_2, PIO2_2T);
        y0 = r - w;
        if ex - exponent(y0) > 49 {
            (r, w) = next_round(r, f, PIO2_3, PIO2_3T);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    (f as i64, y0, y1)
}

/// The standard library's `sin_cos`, out of line: inlined, LLVM computes it
/// ahead of the branch on every call (sin and cos count as speculatable).
#[cold]
#[inline(never)]
fn far(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// `(sin x, cos x)`, each within one ulp; NaN for infinite or NaN `x`.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let a = x.abs();
    if a <= PIO4 {
        return (kernel_sin(x, 0.0), kernel_cos(x, 0.0));
    }
    if !(a < MEDIUM) {
        return far(x);
    }
    let (n, y0, y1) = reduce(x);
    let s = kernel_sin(y0, y1);
    let c = kernel_cos(y0, y1);
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Largest `|y - x|` that [`Angle::sin_cos_at`] rotates by; beyond it,
/// [`sin_cos`]. At `2^-7` the series below are exact to a fraction of an ulp.
const NEAR: f64 = 1.0 / 128.0;

/// An angle `x` (rad) with its sine and cosine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angle {
    /// The angle (rad).
    pub x: f64,
    /// `sin x`.
    pub sin: f64,
    /// `cos x`.
    pub cos: f64,
}

/// The angle 0: what a plant that precomputes angles shares before any
/// position ([`crate::plant::Plant::precompute`]'s default).
impl Default for Angle {
    fn default() -> Self {
        Angle::new(0.0)
    }
}

impl Angle {
    /// `x` with [`sin_cos`] of it.
    #[inline(always)]
    pub fn new(x: f64) -> Self {
        let (sin, cos) = sin_cos(x);
        Angle { x, sin, cos }
    }

    /// `(sin y, cos y)` for `y` near `x`: `x`'s rotated by `d = y - x` when
    /// `|d| <= 2^-7`, [`sin_cos`] otherwise (and for NaN). The rotation adds
    /// a correction of size `|d|` to `x`'s sine and cosine, so its error is
    /// theirs plus a few ulps of `|d|`: within `2^-52` of the exact value,
    /// and within one ulp of it except where `sin y` or `cos y` is much
    /// smaller than `|d|` (the rounding of `y` itself moves the exact value
    /// by up to `2^-53 |y|` anyway). At `y = x` it gives `x`'s own values.
    #[inline(always)]
    pub fn sin_cos_at(&self, y: f64) -> (f64, f64) {
        let d = y - self.x;
        if !(d.abs() <= NEAR) {
            return exact(y);
        }
        let z = d * d;
        // sin d = d - d^3/6 + d^5/120 and cos d - 1 = -d^2/2 + d^4/24 - d^6/720,
        // both to within 2^-56 of their size for |d| <= 2^-7.
        let sd = d - d * z * (1.0 / 6.0 - z * (1.0 / 120.0));
        let cm1 = -z * (0.5 - z * (1.0 / 24.0 - z * (1.0 / 720.0)));
        (
            self.sin + (self.cos * sd + self.sin * cm1),
            self.cos + (self.cos * cm1 - self.sin * sd),
        )
    }
}

/// [`sin_cos`] out of line, for the rare far step of [`Angle::sin_cos_at`].
#[cold]
#[inline(never)]
fn exact(y: f64) -> (f64, f64) {
    sin_cos(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        ((a - b) / ulp).abs()
    }

    /// A SplitMix64 stream mapped to `[-1, 1)`.
    fn uniform(seed: &mut u64) -> f64 {
        let mut g = crate::splitmix::SplitMix64(*seed);
        let x = 2.0 * g.unit() - 1.0;
        *seed = g.0;
        x
    }

    #[test]
    fn within_one_ulp_of_the_standard_library() {
        let mut seed = 7;
        let mut exact = 0usize;
        let mut total = 0usize;
        for scale in [1e-9, 0.5, 1.0, 4.0, 40.0, 1e3, 1e5, 2e6, 1e12] {
            for _ in 0..20_000 {
                let x = scale * uniform(&mut seed);
                let (s, c) = sin_cos(x);
                let (es, ec) = x.sin_cos();
                for (got, want) in [(s, es), (c, ec)] {
                    let d = ulps(got, want);
                    // Both are within an ulp of sin x, so they differ by at most
                    // one ulp where the exact value is near a rounding midpoint.
                    assert!(d <= 1.0, "x = {x:e}: {got:e} against {want:e}, {d} ulp");
                    // Beyond MEDIUM both are the standard library's: not counted.
                    if x.abs() < MEDIUM {
                        exact += (d == 0.0) as usize;
                        total += 1;
                    }
                }
            }
        }
        // Most results are the correctly rounded ones; `cargo test --lib sincos
        // -- --nocapture` prints how many.
        eprintln!("sin_cos: {exact} of {total} results identical to the standard library's");
        assert!(exact as f64 > 0.95 * total as f64, "{exact} of {total}");
    }

    #[test]
    fn near_multiples_of_half_pi_and_special_values() {
        // Where the reduction cancels most: the nearest doubles to k pi/2.
        for k in 1..2000 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            for x in [x, f64::from_bits(x.to_bits() + 1), -x] {
                let (s, c) = sin_cos(x);
                let (es, ec) = x.sin_cos();
                // Near a zero of sin or cos the result is tiny, and an ulp of
                // it is tiny too: compare in absolute terms at 1e-16 |x| there.
                let tol = |v: f64| (v.abs() * 2.3e-16).max(x.abs() * 1e-32);
                assert!((s - es).abs() <= tol(es), "sin({x:e}) = {s:e}, want {es:e}");
                assert!((c - ec).abs() <= tol(ec), "cos({x:e}) = {c:e}, want {ec:e}");
            }
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(-0.0).0.is_sign_negative());
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
    }

    #[test]
    fn a_rotation_agrees_with_a_fresh_evaluation() {
        let mut seed = 11;
        let (mut exact, mut total) = (0usize, 0usize);
        for scale in [1e-6, 1.0, 4.0, 40.0, 1e4] {
            for _ in 0..20_000 {
                let x = scale * uniform(&mut seed);
                let a = Angle::new(x);
                for step in [1e-9, 1e-5, 1e-3, NEAR, 0.1] {
                    let y = x + step * uniform(&mut seed);
                    let (s, c) = a.sin_cos_at(y);
                    let (es, ec) = y.sin_cos();
                    for (got, want) in [(s, es), (c, ec)] {
                        // In absolute terms, 2^-52; within one ulp wherever the
                        // value is not much smaller than the step.
                        assert!(
                            (got - want).abs() <= f64::EPSILON,
                            "x = {x:e}, y = {y:e}: {got:e} against {want:e}"
                        );
                        if want.abs() > 0.1 {
                            let d = ulps(got, want);
                            assert!(d <= 1.0, "x = {x:e}, y = {y:e}: {d} ulp");
                            exact += (d == 0.0) as usize;
                            total += 1;
                        }
                    }
                }
            }
        }
        eprintln!(
            "Angle::sin_cos_at: {exact} of {total} results identical to the standard library's"
        );
        assert!(exact as f64 > 0.75 * total as f64, "{exact} of {total}");
        let a = Angle::new(0.3);
        assert_eq!(a.sin_cos_at(0.3), sin_cos(0.3));
        let (s, c) = a.sin_cos_at(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
