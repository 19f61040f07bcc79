//! Fixed-step integrators: explicit Euler (order 1), semi-implicit Euler
//! (order 1, symplectic on the mechanical part) and classical RK4 (order 4).

use crate::error::Result;

/// A state the integrators combine in place, into buffers of its size.
pub trait OdeState {
    /// `self = x + h * k`.
    fn set_scaled(&mut self, x: &Self, h: f64, k: &Self);
    /// `self += h * k`.
    fn add_scaled_mut(&mut self, h: f64, k: &Self);
}

/// The buffers of [`Integrator::step`]: the stages' rates, the first
/// stage's kick, and the state a stage is evaluated at.
#[derive(Clone, Debug)]
pub struct Stages<S> {
    /// `k1..k4` (only `k1` for the one-stage methods).
    pub k: [S; 4],
    /// The first stage's kick: zero but for the position part, which holds
    /// `A(pos) nu'` where the position rate is `A(pos) nu`; adding `h^2
    /// kick` to an Euler step turns it into semi-implicit Euler (the one
    /// method that reads it, [`Stages::first_stage`]).
    pub kick: S,
    /// The state of the stage being evaluated.
    pub at: S,
}

impl<S: Clone> Stages<S> {
    /// Buffers shaped like `x`.
    pub fn like(x: &S) -> Self {
        Stages {
            k: [x.clone(), x.clone(), x.clone(), x.clone()],
            kick: x.clone(),
            at: x.clone(),
        }
    }
}

impl<S> Stages<S> {
    /// Where the first stage's rate goes, and its kick where `method` reads
    /// one (semi-implicit Euler alone): a method that does not is spared
    /// computing it.
    #[inline(always)]
    pub fn first_stage(&mut self, method: Integrator) -> (&mut S, Option<&mut S>) {
        let kick = (method == Integrator::SemiImplicitEuler).then_some(&mut self.kick);
        (&mut self.k[0], kick)
    }
}

/// A later stage's rate `f(t, x)`, written into `dx`: any closure of that
/// shape, or a type whose `rate` is marked `#[inline(always)]`, so that the
/// three later RK4 stages are inlined into the step (a closure cannot be
/// marked so, and LLVM keeps a large one out of line, its values passed
/// through memory).
pub trait StageRate<S> {
    /// The rate at `(t, x)` into `dx`.
    fn rate(&mut self, t: f64, x: &S, dx: &mut S) -> Result<()>;
}

impl<S, F: FnMut(f64, &S, &mut S) -> Result<()>> StageRate<S> for F {
    #[inline]
    fn rate(&mut self, t: f64, x: &S, dx: &mut S) -> Result<()> {
        self(t, x, dx)
    }
}

/// Which fixed-step method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// `x + h f(x)`.
    Euler,
    /// Velocities first, positions with the new velocities:
    /// `x + h f(x) + h^2 kick(x)`, where `kick` holds the position rate of
    /// the velocity increment (see [`Stages::kick`]).
    SemiImplicitEuler,
    /// The classical fourth-order Runge-Kutta method.
    Rk4,
}

impl Integrator {
    /// Number of right-hand-side evaluations per step.
    pub fn stages(self) -> usize {
        match self {
            Integrator::Euler | Integrator::SemiImplicitEuler => 1,
            Integrator::Rk4 => 4,
        }
    }

    /// One step of size `h` (s) from `(t, x)` into `next`: `st.k[0]` and
    /// `st.kick` hold the first stage's rate at `(t, x)` (which the caller
    /// computes with what else it needs there), `f.rate(t, x, dx)` writes a
    /// later stage's into `dx` ([`StageRate`]). Nothing allocated beyond what
    /// `f` does.
    /// On error `next` is left undefined.
    #[inline(always)]
    pub fn step<S: OdeState, F>(
        self,
        t: f64,
        h: f64,
        x: &S,
        st: &mut Stages<S>,
        next: &mut S,
        mut f: F,
    ) -> Result<()>
    where
        F: StageRate<S>,
    {
        let [k1, k2, k3, k4] = &mut st.k;
        match self {
            Integrator::Euler => next.set_scaled(x, h, k1),
            Integrator::SemiImplicitEuler => {
                next.set_scaled(x, h, k1);
                next.add_scaled_mut(h * h, &st.kick);
            }
            Integrator::Rk4 => {
                let half = 0.5 * h;
                st.at.set_scaled(x, half, k1);
                f.rate(t + half, &st.at, k2)?;
                st.at.set_scaled(x, half, k2);
                f.rate(t + half, &st.at, k3)?;
                st.at.set_scaled(x, h, k3);
                f.rate(t + h, &st.at, k4)?;
                let sixth = h / 6.0;
                next.set_scaled(x, sixth, k1);
                next.add_scaled_mut(2.0 * sixth, k2);
                next.add_scaled_mut(2.0 * sixth, k3);
                next.add_scaled_mut(sixth, k4);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy)]
    struct Osc([f64; 2]);
    impl OdeState for Osc {
        fn set_scaled(&mut self, x: &Self, h: f64, k: &Self) {
            *self = Osc([x.0[0] + h * k.0[0], x.0[1] + h * k.0[1]]);
        }
        fn add_scaled_mut(&mut self, h: f64, k: &Self) {
            *self = Osc([self.0[0] + h * k.0[0], self.0[1] + h * k.0[1]]);
        }
    }

    fn error(method: Integrator, n: usize) -> f64 {
        // Harmonic oscillator x'' = -x over [0, 1] (not a whole period, where
        // symplectic Euler's errors would cancel to second order).
        let h = 1.0 / n as f64;
        let rate = |s: &Osc| Osc([s.0[1], -s.0[0]]);
        let mut x = Osc([1.0, 0.0]);
        let mut st = Stages::like(&x);
        let mut next = x;
        for k in 0..n {
            st.k[0] = rate(&x);
            st.kick = Osc([-x.0[0], 0.0]);
            method
                .step(
                    k as f64 * h,
                    h,
                    &x,
                    &mut st,
                    &mut next,
                    |_, s: &Osc, dx: &mut Osc| {
                        *dx = rate(s);
                        Ok(())
                    },
                )
                .unwrap();
            x = next;
        }
        ((x.0[0] - 1f64.cos()).powi(2) + (x.0[1] + 1f64.sin()).powi(2)).sqrt()
    }

    #[test]
    fn orders_of_convergence() {
        for (method, order) in [
            (Integrator::Euler, 1.0),
            (Integrator::SemiImplicitEuler, 1.0),
            (Integrator::Rk4, 4.0),
        ] {
            let ratio = error(method, 400) / error(method, 800);
            let observed = ratio.log2();
            assert!(
                (observed - order).abs() < 0.15,
                "{method:?}: order {observed}"
            );
        }
    }
}
