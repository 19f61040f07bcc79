//! Desired trajectories: the tracked output `y_d(t)` with its first two
//! derivatives, and the desired contact force `lambda_d`.

use crate::error::{Error, Num, Result};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U1};

/// One sample of the reference at time t.
#[derive(Clone, Debug, PartialEq)]
pub struct RefSample<R: Dim, C: Dim>
where
    DefaultAllocator: Allocator<R> + Allocator<C>,
{
    /// Desired output `y_d` (`q1_d` or `z_d`), rad or m.
    pub y: OVector<f64, R>,
    /// Its time derivative (per s).
    pub ydot: OVector<f64, R>,
    /// Its second time derivative (per s^2).
    pub yddot: OVector<f64, R>,
    /// Desired multiplier `lambda_d` (N, or N m for joint-space forces).
    pub lambda: OVector<f64, C>,
}

impl<R: Dim, C: Dim> RefSample<R, C>
where
    DefaultAllocator: Allocator<R> + Allocator<C>,
{
    /// A sample of `r` outputs and `c` multipliers, every number zero: a
    /// buffer to sample into.
    pub fn zeros(r: R, c: C) -> Self {
        RefSample {
            y: OVector::zeros_generic(r, U1),
            ydot: OVector::zeros_generic(r, U1),
            yddot: OVector::zeros_generic(r, U1),
            lambda: OVector::zeros_generic(c, U1),
        }
    }
}

/// The shape of `y_d(t)`.
#[derive(Clone, Debug, PartialEq)]
pub enum Trajectory<R: Dim>
where
    DefaultAllocator: Allocator<R>,
{
    /// `offset + amplitude * sin(omega t + phase)`, per coordinate.
    Sinusoid {
        /// Amplitude (rad or m).
        amplitude: OVector<f64, R>,
        /// Angular frequency (rad/s).
        omega: OVector<f64, R>,
        /// Phase (rad).
        phase: OVector<f64, R>,
        /// Offset (rad or m).
        offset: OVector<f64, R>,
    },
    /// A constant set point.
    Constant(OVector<f64, R>),
    /// A natural cubic spline through sampled points (C2: bounded, continuous
    /// second derivative, as Assumption 1 asks). Outside the table it holds
    /// the end values with zero derivatives.
    Table(Spline<R>),
}

/// The reference: a trajectory and a constant desired force.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference<R: Dim, C: Dim>
where
    DefaultAllocator: Allocator<R> + Allocator<C>,
{
    /// The trajectory of the tracked output.
    pub trajectory: Trajectory<R>,
    /// Desired multiplier `lambda_d`, constant.
    pub lambda: OVector<f64, C>,
}

impl<R: Dim, C: Dim> Reference<R, C>
where
    DefaultAllocator: Allocator<R> + Allocator<C>,
{
    /// [`Reference::at_into`] by value, in a sample allocated here.
    pub fn at(&self, t: f64) -> RefSample<R, C> {
        let r = match &self.trajectory {
            Trajectory::Sinusoid { offset, .. } => offset.shape_generic().0,
            Trajectory::Constant(v) => v.shape_generic().0,
            Trajectory::Table(s) => s.values[0].shape_generic().0,
        };
        let mut out = RefSample::zeros(r, self.lambda.shape_generic().0);
        self.at_into(t, &mut out);
        out
    }

    /// The reference at time `t` (s), into `out`, a sample of the
    /// reference's sizes: nothing allocated.
    #[inline(always)]
    pub fn at_into(&self, t: f64, out: &mut RefSample<R, C>) {
        match &self.trajectory {
            Trajectory::Sinusoid {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                out.y.copy_from(offset);
                for i in 0..offset.nrows() {
                    let (s, c) = crate::sincos::sin_cos(omega[i] * t + phase[i]);
                    out.y[i] += amplitude[i] * s;
                    out.ydot[i] = amplitude[i] * omega[i] * c;
                    out.yddot[i] = -amplitude[i] * omega[i] * omega[i] * s;
                }
            }
            Trajectory::Constant(v) => {
                out.y.copy_from(v);
                out.ydot.fill(0.0);
                out.yddot.fill(0.0);
            }
            Trajectory::Table(s) => s.at_into(t, &mut out.y, &mut out.ydot, &mut out.yddot),
        }
        out.lambda.copy_from(&self.lambda);
    }
}

/// A natural cubic spline per coordinate through `(times[k], values[k])`.
#[derive(Clone, Debug, PartialEq)]
pub struct Spline<R: Dim>
where
    DefaultAllocator: Allocator<R>,
{
    times: Vec<f64>,
    values: Vec<OVector<f64, R>>,
    /// Second derivatives at the knots.
    m: Vec<OVector<f64, R>>,
}

impl<R: Dim> Spline<R>
where
    DefaultAllocator: Allocator<R>,
{
    /// Builds the spline; `times` strictly increasing, at least two points.
    /// Errors name `field.times` or `field.values`.
    pub fn new(times: Vec<f64>, values: Vec<OVector<f64, R>>, field: &str) -> Result<Self> {
        let n = times.len();
        if n < 2 || values.len() != n {
            return Err(Error::config(
                format!("{field}.values"),
                format!(
                    "needs at least 2 samples and one row per time ({n} times, {} rows)",
                    values.len()
                ),
            ));
        }
        for k in 0..n {
            if !times[k].is_finite() || (k > 0 && times[k] <= times[k - 1]) {
                return Err(Error::config(
                    format!("{field}.times"),
                    format!(
                        "must be finite and strictly increasing (entry {k} = {})",
                        Num(times[k])
                    ),
                ));
            }
            if values[k].iter().any(|v| !v.is_finite()) {
                return Err(Error::config(
                    format!("{field}.values"),
                    format!("row {k} is not finite"),
                ));
            }
        }
        // Tridiagonal system for the knot second derivatives (Thomas algorithm),
        // natural end conditions m_0 = m_{n-1} = 0.
        let zero = OVector::<f64, R>::zeros_generic(values[0].shape_generic().0, U1);
        let mut m = vec![zero.clone(); n];
        if n > 2 {
            let mut cprime = vec![0.0; n];
            let mut dprime = vec![zero; n];
            for i in 1..n - 1 {
                let h0 = times[i] - times[i - 1];
                let h1 = times[i + 1] - times[i];
                let a = h0;
                let b = 2.0 * (h0 + h1);
                let c = h1;
                let rhs =
                    ((&values[i + 1] - &values[i]) / h1 - (&values[i] - &values[i - 1]) / h0) * 6.0;
                let denom = b - a * cprime[i - 1];
                cprime[i] = c / denom;
                dprime[i] = (rhs - &dprime[i - 1] * a) / denom;
            }
            for i in (1..n - 1).rev() {
                m[i] = &dprime[i] - &m[i + 1] * cprime[i];
            }
        }
        Ok(Spline { times, values, m })
    }

    /// [`Spline::at_into`] by value.
    pub fn at(&self, t: f64) -> (OVector<f64, R>, OVector<f64, R>, OVector<f64, R>) {
        let r = self.values[0].shape_generic().0;
        let zero = || OVector::zeros_generic(r, U1);
        let (mut y, mut yd, mut ydd) = (zero(), zero(), zero());
        self.at_into(t, &mut y, &mut yd, &mut ydd);
        (y, yd, ydd)
    }

    /// Value, first and second derivative at `t`, into `y`, `yd` and `ydd`:
    /// nothing allocated.
    pub fn at_into(
        &self,
        t: f64,
        y: &mut OVector<f64, R>,
        yd: &mut OVector<f64, R>,
        ydd: &mut OVector<f64, R>,
    ) {
        let n = self.times.len();
        let end = if t <= self.times[0] {
            Some(0)
        } else if t >= self.times[n - 1] {
            Some(n - 1)
        } else {
            None
        };
        if let Some(k) = end {
            y.copy_from(&self.values[k]);
            yd.fill(0.0);
            ydd.fill(0.0);
            return;
        }
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let h = self.times[k + 1] - self.times[k];
        let a = (self.times[k + 1] - t) / h;
        let b = (t - self.times[k]) / h;
        let (y0, y1) = (&self.values[k], &self.values[k + 1]);
        let (m0, m1) = (&self.m[k], &self.m[k + 1]);
        let (ca, cb, hh) = (a * a * a - a, b * b * b - b, h * h / 6.0);
        let (da, db, h6) = (3.0 * a * a - 1.0, 3.0 * b * b - 1.0, h / 6.0);
        for i in 0..y.nrows() {
            y[i] = y0[i] * a + y1[i] * b + (m0[i] * ca + m1[i] * cb) * hh;
            yd[i] = (y1[i] - y0[i]) / h + (m1[i] * db - m0[i] * da) * h6;
            ydd[i] = m0[i] * a + m1[i] * b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    #[test]
    fn spline_reproduces_a_cubic_inside_and_is_c2() {
        // A natural spline interpolates exactly and has continuous y''.
        let times: Vec<f64> = (0..41).map(|k| k as f64 * 0.05).collect();
        let values: Vec<_> = times
            .iter()
            .map(|&t| Vector1::new((3.0 * t).sin()))
            .collect();
        let s = Spline::new(times, values, "reference").unwrap();
        for k in 1..40 {
            let t = k as f64 * 0.05;
            if (8..32).contains(&k) {
                // Away from the natural end conditions (y'' = 0) the spline
                // converges like h^4, h^3, h^2.
                let tt = t + 0.025;
                let (y, yd, ydd) = s.at(tt);
                assert!((y[0] - (3.0 * tt).sin()).abs() < 2e-5, "{k}");
                assert!((yd[0] - 3.0 * (3.0 * tt).cos()).abs() < 1e-3, "{k}");
                assert!((ydd[0] + 9.0 * (3.0 * tt).sin()).abs() < 0.05, "{k}");
            }
            assert!((s.at(t).0[0] - (3.0 * t).sin()).abs() < 1e-14);
            let (_, _, left) = s.at(t - 1e-12);
            let (_, _, right) = s.at(t + 1e-12);
            assert!((left[0] - right[0]).abs() < 1e-8);
        }
    }

    #[test]
    fn spline_rejects_unsorted_times() {
        let v = vec![Vector1::new(0.0); 3];
        assert!(Spline::new(vec![0.0, 2.0, 1.0], v, "reference").is_err());
    }
}
