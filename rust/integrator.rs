//! Fixed-step integrators: explicit Euler (order 1), semi-implicit Euler
//! (order 1, symplectic on the mechanical part) and classical RK4 (order 4).

use crate::error::Result;

/// A state the integrators can combine: `x + h k`.
pub trait OdeState: Clone {
    /// `self + h * k`.
    fn add_scaled(&self, h: f64, k: &Self) -> Self;
}

/// A state the integrators can combine in place, into buffers of its size.
pub trait OdeStateMut {
    /// `self = x + h * k`, the numbers of [`OdeState::add_scaled`].
    fn set_scaled(&mut self, x: &Self, h: f64, k: &Self);
    /// `self += h * k`, the numbers of `self.add_scaled(h, k)`.
    fn add_scaled_mut(&mut self, h: f64, k: &Self);
}

/// The buffers of [`Integrator::step_in_place`]: the stages' rates, the
/// first stage's kick, and the state a stage is evaluated at.
#[derive(Clone, Debug)]
pub struct Stages<S> {
    /// `k1..k4` (only `k1` for the one-stage methods).
    pub k: [S; 4],
    /// The first stage's kick ([`Rate::kick`]).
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

/// Which fixed-step method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// `x + h f(x)`.
    Euler,
    /// Velocities first, positions with the new velocities:
    /// `x + h f(x) + h^2 kick(x)`, where `kick` holds the position rate of
    /// the velocity increment (see [`Rate::kick`]).
    SemiImplicitEuler,
    /// The classical fourth-order Runge-Kutta method.
    Rk4,
}

/// What the right-hand side returns at one state.
pub struct Rate<S, O> {
    /// `dx/dt`.
    pub dx: S,
    /// Zero but for the position part, which holds `A(pos) nu'` where the
    /// position rate is `A(pos) nu`: adding `h^2 kick` to an Euler step turns
    /// it into semi-implicit Euler.
    pub kick: S,
    /// Outputs computed on the way (torques, forces), recorded at stage 1.
    pub out: O,
}

/// A right-hand side `f(t, x)`: any closure of that shape, or a type whose
/// `rate` is marked `#[inline(always)]`, so that its three later RK4 stages
/// are inlined into the step (a closure cannot be marked so, and LLVM keeps a
/// large one out of line, its rates passed through memory).
pub trait RightHandSide<S, O> {
    /// The rate at `(t, x)`.
    fn rate(&mut self, t: f64, x: &S) -> Result<Rate<S, O>>;
}

impl<S, O, F: FnMut(f64, &S) -> Result<Rate<S, O>>> RightHandSide<S, O> for F {
    #[inline]
    fn rate(&mut self, t: f64, x: &S) -> Result<Rate<S, O>> {
        self(t, x)
    }
}

impl Integrator {
    /// Number of right-hand-side evaluations per step.
    pub fn stages(self) -> usize {
        match self {
            Integrator::Euler | Integrator::SemiImplicitEuler => 1,
            Integrator::Rk4 => 4,
        }
    }

    /// One step of size `h` (s) from `(t, x)`; returns the new state and the
    /// outputs of the first stage, which are those at `(t, x)`.
    #[inline]
    pub fn step<S: OdeState, O, F>(self, t: f64, h: f64, x: &S, mut f: F) -> Result<(S, O)>
    where
        F: RightHandSide<S, O>,
    {
        let k1 = f.rate(t, x)?;
        self.step_from(t, h, x, k1, f)
    }

    /// [`Integrator::step`] with the first stage `k1 = f(t, x)` already known.
    #[inline]
    pub fn step_from<S: OdeState, O, O2, F>(
        self,
        t: f64,
        h: f64,
        x: &S,
        k1: Rate<S, O>,
        f: F,
    ) -> Result<(S, O)>
    where
        F: RightHandSide<S, O2>,
    {
        self.step_from_inlined(t, h, x, k1, f)
    }

    /// [`Integrator::step_from`], always inlined into its caller: for a step
    /// with a small right-hand side (the sampled loop's plant under a held
    /// torque), whose state then stays in registers from stage to stage. A
    /// large one (the continuous loop's, with the controller in it) is better
    /// left to LLVM, which keeps the step out of line.
    #[inline(always)]
    pub fn step_from_inlined<S: OdeState, O, O2, F>(
        self,
        t: f64,
        h: f64,
        x: &S,
        k1: Rate<S, O>,
        mut f: F,
    ) -> Result<(S, O)>
    where
        F: RightHandSide<S, O2>,
    {
        match self {
            Integrator::Euler => Ok((x.add_scaled(h, &k1.dx), k1.out)),
            Integrator::SemiImplicitEuler => {
                Ok((x.add_scaled(h, &k1.dx).add_scaled(h * h, &k1.kick), k1.out))
            }
            Integrator::Rk4 => {
                let half = 0.5 * h;
                let k2 = f.rate(t + half, &x.add_scaled(half, &k1.dx))?;
                let k3 = f.rate(t + half, &x.add_scaled(half, &k2.dx))?;
                let k4 = f.rate(t + h, &x.add_scaled(h, &k3.dx))?;
                let sixth = h / 6.0;
                let next = x
                    .add_scaled(sixth, &k1.dx)
                    .add_scaled(2.0 * sixth, &k2.dx)
                    .add_scaled(2.0 * sixth, &k3.dx)
                    .add_scaled(sixth, &k4.dx);
                Ok((next, k1.out))
            }
        }
    }
}

impl Integrator {
    /// [`Integrator::step_from`] in place: `st.k[0]` and `st.kick` hold the
    /// first stage's rate at `(t, x)`, `rate(t, x, dx)` writes a later
    /// stage's into `dx`, and the new state is written into `next`. The
    /// same numbers bit for bit, and nothing allocated beyond what `rate`
    /// does. On error `next` is left undefined.
    #[inline(always)]
    pub fn step_in_place<S: OdeStateMut, F>(
        self,
        t: f64,
        h: f64,
        x: &S,
        st: &mut Stages<S>,
        next: &mut S,
        mut rate: F,
    ) -> Result<()>
    where
        F: FnMut(f64, &S, &mut S) -> Result<()>,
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
                rate(t + half, &st.at, k2)?;
                st.at.set_scaled(x, half, k2);
                rate(t + half, &st.at, k3)?;
                st.at.set_scaled(x, h, k3);
                rate(t + h, &st.at, k4)?;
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
        fn add_scaled(&self, h: f64, k: &Self) -> Self {
            Osc([self.0[0] + h * k.0[0], self.0[1] + h * k.0[1]])
        }
    }

    fn error(method: Integrator, n: usize) -> f64 {
        // Harmonic oscillator x'' = -x over [0, 1] (not a whole period, where
        // symplectic Euler's errors would cancel to second order).
        let h = 1.0 / n as f64;
        let mut x = Osc([1.0, 0.0]);
        for k in 0..n {
            let (nx, ()) = method
                .step(k as f64 * h, h, &x, |_, s: &Osc| {
                    Ok(Rate {
                        dx: Osc([s.0[1], -s.0[0]]),
                        kick: Osc([-s.0[0], 0.0]),
                        out: (),
                    })
                })
                .unwrap();
            x = nx;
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
