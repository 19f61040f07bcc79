//! Control laws: robust (7)/(14), adaptive robust (15)-(16)/(20)-(21), PI
//! force feedback, and two baselines (computed torque with the exact model,
//! PD).
//!
//! Every law first computes a motion command `u` in generalized forces,
//! `u = -K W s - W^+ r`, where `r` is the law's robust term in reduced
//! coordinates and `W^+ = W (W^T W)^{-1}`. A holonomic plant then applies
//! `B tau = u - J^T lambda_c` (7); a nonholonomic one
//! `tau = (W^T B)^{-1} W^T u`, which is (14) since `W^T W^+ = I`.

#[cfg(test)]
mod actuation_tests;
mod bounds;
mod guard;
pub mod law;
mod standalone;
mod workspace;

pub use bounds::bounding_functions;
pub use guard::{drift, DriftRecord, Guard, OnDrift, Status, DRIFT_TOL};
pub use law::{ControlLaw, Estimates, GivenGains, Law, TaskGains};
pub(crate) use standalone::check_period;
pub use standalone::{Measurement, Output, Standalone};
pub use workspace::{ActuateWorkspace, ControllerWorkspace, LawWorkspace, StiffnessWorkspace};

use crate::dims::{Sizes, SizesAllocator};
use crate::error::{Error, Result};
use crate::linalg::{mul_to, solve_in_place, structured};
use crate::plant::actuation::solve_rolling_actuation_into;
use crate::plant::{ConstraintKind, Terms};
use crate::reference::RefSample;
use crate::schedule::Schedule;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};

/// PI force feedback `lambda_c = lambda_d - K_lambda e_lambda - K_I int e_lambda`
/// with diagonal gains (holonomic plants only).
#[derive(Clone, Debug, PartialEq)]
pub struct ForcePi<C: Dim>
where
    DefaultAllocator: Allocator<C>,
{
    /// Proportional gains `k_lambda,i > -1` (dimensionless); paper: 0.1.
    pub k_lambda: OVector<f64, C>,
    /// Integral gains `k_I,i >= 0` (1/s; the paper asks > 0, and 0 leaves
    /// proportional feedback only); paper: 1.
    pub k_i: OVector<f64, C>,
}

/// The controller's own states, integrated with the plant.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerState<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// `int e_lambda dt` (N s).
    pub e_int: OVector<f64, S::C>,
    /// The estimates `c_hat`, as many as the law adapts
    /// ([`law::ControlLaw::estimates`]: `c_hat_1..c_hat_5` for the adaptive
    /// laws, none for the others).
    pub c_hat: Estimates,
    /// Admittance: the offset `x_a` of the normal position reference, one
    /// per constraint (units of `phi`); zero for every other law.
    pub x_a: OVector<f64, S::C>,
    /// Admittance: its rate `x_a'` (units of `phi` per second).
    pub x_a_dot: OVector<f64, S::C>,
}

impl<S: Sizes> ControllerState<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Zero integral over `c` constraints, estimates `c_hat0` (as many as
    /// the law adapts).
    pub fn new(c: S::C, c_hat0: &[f64]) -> Self {
        ControllerState {
            e_int: OVector::zeros_generic(c, U1),
            c_hat: Estimates::from_slice(c_hat0),
            x_a: OVector::zeros_generic(c, U1),
            x_a_dot: OVector::zeros_generic(c, U1),
        }
    }

    /// Zero integral over `c` constraints and `estimates` zero estimates: a
    /// buffer of state rates.
    pub fn zeros(c: S::C, estimates: usize) -> Self {
        ControllerState {
            e_int: OVector::zeros_generic(c, U1),
            c_hat: Estimates::zeros(estimates),
            x_a: OVector::zeros_generic(c, U1),
            x_a_dot: OVector::zeros_generic(c, U1),
        }
    }

    /// `self = other`, in place: nothing allocated.
    #[inline(always)]
    pub fn copy_from(&mut self, other: &Self) {
        self.e_int.copy_from(&other.e_int);
        self.c_hat = other.c_hat;
        self.x_a.copy_from(&other.x_a);
        self.x_a_dot.copy_from(&other.x_a_dot);
    }

    /// Every state (or rate) zero, its estimates' count kept: nothing
    /// allocated.
    #[inline(always)]
    pub fn set_zero(&mut self) {
        self.e_int.fill(0.0);
        self.c_hat = Estimates::zeros(self.c_hat.len());
        self.x_a.fill(0.0);
        self.x_a_dot.fill(0.0);
    }

    /// `self + h * rate`: a forward Euler step of the controller's states
    /// ([`ControllerState::set_scaled`] into a new state).
    #[inline]
    pub fn add_scaled(&self, h: f64, rate: &Self) -> Self {
        let mut next = self.clone();
        next.set_scaled(self, h, rate);
        next
    }

    /// `self = x + h * rate`, component by component.
    #[inline(always)]
    pub fn set_scaled(&mut self, x: &Self, h: f64, rate: &Self) {
        for i in 0..self.e_int.nrows() {
            self.e_int[i] = x.e_int[i] + rate.e_int[i] * h;
            self.x_a[i] = x.x_a[i] + rate.x_a[i] * h;
            self.x_a_dot[i] = x.x_a_dot[i] + rate.x_a_dot[i] * h;
        }
        self.c_hat.set_scaled(&x.c_hat, h, &rate.c_hat);
    }

    /// `self += h * rate`, component by component.
    #[inline(always)]
    pub fn add_scaled_mut(&mut self, h: f64, rate: &Self) {
        for i in 0..self.e_int.nrows() {
            self.e_int[i] += rate.e_int[i] * h;
            self.x_a[i] += rate.x_a[i] * h;
            self.x_a_dot[i] += rate.x_a_dot[i] * h;
        }
        self.c_hat.add_scaled(h, &rate.c_hat);
    }
}

/// What a digital controller decides at one sampling instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The torque to hold until the next instant.
    pub tau: OVector<f64, S::M>,
    /// The rates of the controller's own states, for forward Euler over the period.
    pub ctrl_rate: ControllerState<S>,
}

/// What a law computes at one instant, before the force loop.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionCommand<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Motion command `u` in generalized forces.
    pub u: OVector<f64, S::N>,
    /// Tracking error `e = y - y_d`.
    pub e: OVector<f64, S::R>,
    /// Filtered error `s = e' + rho e`.
    pub s: OVector<f64, S::R>,
    /// `d/dt c_hat` from (16)/(21), as many as the law adapts (none for the
    /// other laws).
    pub c_hat_rate: Estimates,
    /// The gain `G` of the law's robust term `G s` (1/s times the reduced
    /// inertia's unit: N m s/rad for the arm); 0 for a law without one.
    pub robust_gain: f64,
}

impl<S: Sizes> Decision<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// A decision of the sizes of `terms` for a law of `estimates`
    /// estimates, every number zero: a buffer to decide into.
    pub fn zeros(terms: &Terms<S>, estimates: usize) -> Self {
        Decision {
            tau: OVector::zeros_generic(terms.b.shape_generic().1, U1),
            ctrl_rate: ControllerState::zeros(terms.j.shape_generic().0, estimates),
        }
    }
}

impl<S: Sizes> MotionCommand<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// A motion command of the sizes of `terms` for a law of `estimates`
    /// estimates, every number zero: a buffer to compute into.
    pub fn zeros(terms: &Terms<S>, estimates: usize) -> Self {
        let (n, r) = terms.w.shape_generic();
        MotionCommand {
            u: OVector::zeros_generic(n, U1),
            e: OVector::zeros_generic(r, U1),
            s: OVector::zeros_generic(r, U1),
            c_hat_rate: Estimates::zeros(estimates),
            robust_gain: 0.0,
        }
    }
}

/// What [`Controller::motion_into`] leaves in its workspace for
/// [`Controller::gain_numerator_in`]: `nu_r`, `nu_r'`, `W^T W`, and the law's
/// buffers.
pub(crate) type MotionParts<'a, S> = (
    &'a OVector<f64, <S as Sizes>::R>,
    &'a OVector<f64, <S as Sizes>::R>,
    &'a OMatrix<f64, <S as Sizes>::R, <S as Sizes>::R>,
    &'a mut LawWorkspace<S>,
);

/// Whether the square matrix `a` is the identity, entry by entry.
#[inline(always)]
fn identity<R: Dim>(a: &OMatrix<f64, R, R>) -> bool
where
    DefaultAllocator: Allocator<R, R>,
{
    let rv = a.nrows();
    (0..rv).all(|j| (0..rv).all(|i| a[(i, j)] == f64::from(u8::from(i == j))))
}

/// A motion/force controller for a plant with `N` coordinates, `R` reduced
/// coordinates and `C` constraints.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The law.
    pub law: Law,
    /// Gain `K`, n x n, positive definite; paper: identity.
    pub k: OMatrix<f64, S::N, S::N>,
    /// A reduced gain `K_z`, (n-l) x (n-l), used in place of `W^T K W`
    /// (docs/conventions.md); `None`: `K` as the paper writes it.
    pub k_reduced: Option<OMatrix<f64, S::R, S::R>>,
    /// `rho` (diagonal), 1/s, positive; paper: 5 (arm), 2 (trolley).
    pub rho: OVector<f64, S::R>,
    /// `delta(t)` of (7), (14)-(16), (20)-(21); paper: 1/(1+t)^2.
    pub delta: Schedule,
    /// `sigma(t)` of (16), (21); paper: 1/(1+t)^2.
    pub sigma: Schedule,
    /// Force feedback; `None` for nonholonomic plants, whose force is not
    /// controlled.
    pub force: Option<ForcePi<S::C>>,
    /// The classical contact laws' gains (impedance, admittance, hybrid,
    /// parallel); `None` for the other laws.
    pub task: Option<TaskGains<S>>,
}

impl<S: Sizes> Controller<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Fills the classical laws' default gains from the model's `terms` at
    /// the start ([`TaskGains::inertia_at`]); nothing for the other laws.
    /// Fails where the model's `D` or `J D^-1 J^T` is singular there.
    pub fn start_at(&mut self, terms: &Terms<S>) -> Result<()> {
        let hybrid = self.law.computes_torque_along();
        if let Some(g) = self.task.as_mut() {
            let (dw, lambda) = TaskGains::inertia_at(terms).ok_or(Error::Singular {
                matrix: "the model's D or J D^-1 J^T at the start",
                t: 0.0,
            })?;
            g.set_start(dw, lambda);
            if hybrid {
                g.monitor_hybrid();
            }
        }
        Ok(())
    }

    /// Takes the model's inertia at the start from `old` (a controller
    /// replaced during a run): whether it had it, or this law needs none.
    pub fn start_from(&mut self, old: &Controller<S>) -> bool {
        let hybrid = self.law.computes_torque_along();
        let start = old.task.as_ref().and_then(|g| g.start.clone());
        match (self.task.as_mut(), start) {
            (None, _) => true,
            (Some(g), Some((dw, lambda))) => {
                g.set_start(dw, lambda);
                if hybrid {
                    g.monitor_hybrid();
                }
                true
            }
            (Some(_), None) => false,
        }
    }

    /// The motion command at `terms` for the reference sample `r` at time
    /// `t`, into `mo`, in the buffers of `ws`: nothing allocated.
    #[inline(always)]
    pub fn motion_into(
        &self,
        t: f64,
        terms: &Terms<S>,
        state: &ControllerState<S>,
        r: &RefSample<S::R, S::C>,
        ws: &mut ControllerWorkspace<S>,
        mo: &mut MotionCommand<S>,
    ) -> Result<()> {
        let rv = terms.w.ncols();
        let (e, s) = (&mut mo.e, &mut mo.s);
        for i in 0..rv {
            e[i] = terms.y[i] - r.y[i];
            ws.e_dot[i] = terms.nu[i] - r.ydot[i];
            s[i] = ws.e_dot[i] + self.rho[i] * e[i];
            ws.nu_r[i] = r.ydot[i] - self.rho[i] * e[i];
            ws.nu_r_dot[i] = r.yddot[i] - self.rho[i] * ws.e_dot[i];
        }
        if let Some(g) = self.task.as_ref().filter(|_| self.law.in_task_space()) {
            let offset = (&state.x_a, &state.x_a_dot);
            return self.task_motion_into(g, t, terms, offset, r, ws, mo);
        }
        let u = &mut mo.u;
        match &self.k_reduced {
            Some(_) => u.fill(0.0),
            None => {
                terms.w.mul_to(s, &mut ws.full[0]);
                self.k.mul_to(&ws.full[0], u);
                u.neg_mut();
            }
        }
        structured::gram_into(&terms.w, &mut ws.wt[0], &mut ws.gram[0]);
        let orthonormal = identity(&ws.gram[0]);
        let delta = if self.law.reads_delta() {
            self.delta.at(t)
        } else {
            f64::NAN
        };
        let sigma = if !self.law.adapts() {
            f64::NAN
        } else if self.sigma == self.delta {
            delta
        } else {
            self.sigma.at(t)
        };
        let robust_gain = if self.law.reads_delta() {
            let (nu_r, nu_r_dot) = (&ws.nu_r, &ws.nu_r_dot);
            let phi =
                bounds::bounding_functions_into(terms, nu_r, nu_r_dot, orthonormal, &mut ws.law);
            let at = law::RobustInputs {
                phi,
                norm_s: crate::linalg::norm(s),
                delta,
                sigma,
                c_hat: state.c_hat.as_slice(),
            };
            self.law.robust_terms(&at, mo.c_hat_rate.as_mut_slice())
        } else {
            mo.c_hat_rate = Estimates::zeros(mo.c_hat_rate.len());
            None
        };
        if let Law::ComputedTorque(ct) = &self.law {
            ct.model_into(terms, &ws.nu_r_dot, &mut ws.law);
            *u += &ws.law.model;
        }
        let [rr, x] = &mut ws.red;
        let reduced = match (&self.k_reduced, robust_gain) {
            (Some(kz), g) => {
                kz.mul_to(s, rr);
                if let Some(g) = g {
                    for i in 0..rv {
                        rr[i] += s[i] * g;
                    }
                }
                true
            }
            (None, Some(g)) => {
                for i in 0..rv {
                    rr[i] = s[i] * g;
                }
                true
            }
            (None, None) => false,
        };
        if reduced {
            x.copy_from(rr);
            w_plus_into(terms, orthonormal, t, ws)?;
            *u -= &ws.full[1];
        }
        mo.robust_gain = robust_gain.unwrap_or(0.0);
        Ok(())
    }

    /// The motion command of a classical contact law at the model's `terms`
    /// into `mo.u`, and its own part of the commanded force into
    /// `ws.lam_task`, from the errors [`Controller::motion_into`] computed
    /// and the caller's `ws.phi` and `ws.phi_dot` (at the measured state);
    /// `offset` is the admittance's `(x_a, x_a')` of the controller's states.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn task_motion_into(
        &self,
        g: &TaskGains<S>,
        t: f64,
        terms: &Terms<S>,
        offset: law::task::WithRate<'_, S>,
        r: &RefSample<S::R, S::C>,
        ws: &mut ControllerWorkspace<S>,
        mo: &mut MotionCommand<S>,
    ) -> Result<()> {
        mo.c_hat_rate = Estimates::zeros(mo.c_hat_rate.len());
        mo.robust_gain = 0.0;
        match &self.law {
            Law::Hybrid(h) => {
                h.motion_into(g, terms, r, &mo.e, &ws.e_dot, &mut ws.red[0], &mut ws.law);
                mo.u.copy_from(&ws.law.model);
                ws.lam_task.fill(0.0);
            }
            Law::Admittance(_) => {
                // along the surface hybrid control's computed torque
                law::Hybrid.motion_into(g, terms, r, &mo.e, &ws.e_dot, &mut ws.red[0], &mut ws.law);
                mo.u.copy_from(&ws.law.model);
                // the PD toward the offset x_a
                let (x_a, x_a_dot) = offset;
                let offset = |a: usize| (x_a[a], x_a_dot[a]);
                law::task::normal_into(g, (&ws.phi, &ws.phi_dot), offset, &mut ws.lam_task);
            }
            law => {
                // u = G + W^+ f_t
                law::task::tangential_into(g, &mo.e, &ws.e_dot, &mut ws.red[1]);
                structured::gram_into(&terms.w, &mut ws.wt[0], &mut ws.gram[0]);
                let orthonormal = identity(&ws.gram[0]);
                w_plus_into(terms, orthonormal, t, ws)?;
                for i in 0..mo.u.nrows() {
                    mo.u[i] = terms.g[i] + ws.full[1][i];
                }
                let phi = (&ws.phi, &ws.phi_dot);
                match law {
                    Law::Impedance(_) => {
                        let set_point = |a: usize| law::Impedance::set_point(g.k_n[a], r.lambda[a]);
                        law::task::normal_into(g, phi, set_point, &mut ws.lam_task)
                    }
                    // toward the model's surface, at rest
                    Law::Parallel(_) => {
                        law::task::normal_into(g, phi, |_| (0.0, 0.0), &mut ws.lam_task)
                    }
                    _ => ws.lam_task.fill(0.0),
                }
            }
        }
        Ok(())
    }

    /// The reduced velocity feedback the stiffness monitor reads in place of
    /// `W^T K W`: the classical laws' ([`TaskGains::monitor`]), else `K_z`
    /// where configured.
    fn monitor_gain(&self) -> Option<&OMatrix<f64, S::R, S::R>> {
        match &self.task {
            Some(g) if self.law.in_task_space() => Some(&g.monitor),
            _ => self.k_reduced.as_ref(),
        }
    }

    /// The sampled controller at one instant: torque and state rates from the
    /// plant terms, the reference and the measured force `lambda`, into `dec`
    /// and `mo`, in the buffers of `ws`: nothing allocated.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn decide_into(
        &self,
        kind: ConstraintKind,
        t: f64,
        terms: &Terms<S>,
        state: &ControllerState<S>,
        r: &RefSample<S::R, S::C>,
        lambda: &OVector<f64, S::C>,
        ws: &mut ControllerWorkspace<S>,
        dec: &mut Decision<S>,
        mo: &mut MotionCommand<S>,
    ) -> Result<()> {
        self.motion_into(t, terms, state, r, ws, mo)?;
        let [lam_c, e_lam] = &mut ws.force;
        let (pi, task) = (self.law.reads_force(), &ws.lam_task);
        let parallel = matches!(self.law, Law::Parallel(_));
        match &self.force {
            Some(f) => {
                for i in 0..lam_c.nrows() {
                    e_lam[i] = lambda[i] - r.lambda[i];
                    let pi_i = r.lambda[i] - f.k_lambda[i] * e_lam[i] - f.k_i[i] * state.e_int[i];
                    lam_c[i] = if !pi {
                        task[i]
                    } else if parallel {
                        pi_i + task[i]
                    } else {
                        pi_i
                    };
                }
                // the rolling rows' force (a mixed plant's) is recorded, not held
                let held = kind.held(lam_c.nrows());
                for i in 0..lam_c.nrows() {
                    dec.ctrl_rate.e_int[i] = if i < held { e_lam[i] } else { 0.0 };
                }
            }
            None => {
                lam_c.fill(0.0);
                dec.ctrl_rate.e_int.fill(0.0);
            }
        }
        self.offset_rates_into(state, &mut dec.ctrl_rate);
        dec.ctrl_rate.c_hat = mo.c_hat_rate;
        actuate_into(
            kind,
            terms,
            &mo.u,
            &ws.force[0],
            t,
            &mut ws.act,
            &mut dec.tau,
        )
    }

    /// The admittance's rates `(x_a', x_a'')` into `rate` from the states
    /// and the force errors `e_lambda = lambda - lambda_d` already in
    /// `rate.e_int` (the integral's rate, zero where the force is not held);
    /// zero for every other law.
    #[inline(always)]
    pub fn offset_rates_into(&self, state: &ControllerState<S>, rate: &mut ControllerState<S>) {
        match (&self.law, &self.task) {
            (Law::Admittance(_), Some(g)) => {
                for a in 0..rate.x_a.nrows() {
                    let (x, v) = (state.x_a[a], state.x_a_dot[a]);
                    let (xd, vd) = law::Admittance::rates(g, a, rate.e_int[a], x, v);
                    rate.x_a[a] = xd;
                    rate.x_a_dot[a] = vd;
                }
            }
            _ => {
                rate.x_a.fill(0.0);
                rate.x_a_dot.fill(0.0);
            }
        }
    }

    /// `W^T D W` at `terms` into `ws.gram[0]`.
    fn reduced_inertia_into(&self, terms: &Terms<S>, ws: &mut ControllerWorkspace<S>) {
        let [wt, wtd] = &mut ws.wt;
        structured::congruence_into(&terms.d, &terms.w, wt, wtd, &mut ws.gram[0]);
    }

    /// The Lyapunov function (10) `V = s^T D_W s / 2`, plus for the adaptive
    /// laws `sum_i c_tilde_i^2 / (2 gamma_i)` with `c_tilde = c_hat - c` when
    /// the true bounds `c` are known (erratum 11), else the printed (18),
    /// `sum_i c_hat_i^2 / (2 gamma_i)`; in the buffers of `ws`.
    pub fn lyapunov_into(
        &self,
        terms: &Terms<S>,
        s: &OVector<f64, S::R>,
        state: &ControllerState<S>,
        ws: &mut ControllerWorkspace<S>,
    ) -> f64 {
        self.reduced_inertia_into(terms, ws);
        ws.gram[0].mul_to(s, &mut ws.red[0]);
        let v = 0.5 * s.dot(&ws.red[0]);
        if self.law.adapts() {
            v + self.law.estimates_energy(state.c_hat.as_slice())
        } else {
            v
        }
    }

    /// The rate `nu` of the theorems at `terms` and time `t`, taken at one
    /// instant, in the buffers of `ws`. Robust laws and the baselines:
    /// Theorems 1 and 2, `lambda_min(W^T K W) / lambda_max(W^T D W)` (its
    /// minimum along a run is the constant the proofs need). Adaptive laws:
    /// Theorems 3 and 4, `min{lambda_min(W^T K W), sigma(t) / (2 gamma_i)} /
    /// max{lambda_max(W^T D W), 1 / gamma_i}` over `i` (the paper's form;
    /// docs/theory.md derives it). `K_z` in place of `W^T K W` when it is
    /// configured.
    pub fn rate_bound_into(
        &self,
        t: f64,
        terms: &Terms<S>,
        ws: &mut ControllerWorkspace<S>,
    ) -> f64 {
        let rv = terms.w.ncols();
        match &self.k_reduced {
            Some(kz) => {
                for j in 0..rv {
                    for i in 0..rv {
                        ws.gram[0][(i, j)] = 0.5 * (kz[(i, j)] + kz[(j, i)]);
                    }
                }
            }
            None => {
                let [wt, wtk] = &mut ws.wt;
                structured::congruence_into(&self.k, &terms.w, wt, wtk, &mut ws.gram[0]);
            }
        }
        let [gram, rot] = &mut ws.gram;
        crate::linalg::sym_eigenvalues_into(gram, rot, &mut ws.eig);
        let lk = ws.eig[0];
        self.reduced_inertia_into(terms, ws);
        let [gram, rot] = &mut ws.gram;
        crate::linalg::sym_eigenvalues_into(gram, rot, &mut ws.eig);
        let ld = ws.eig[rv - 1];
        let sigma = if self.law.adapts() {
            self.sigma.at(t)
        } else {
            f64::NAN
        };
        self.law.rate_bound(lk, ld, sigma)
    }

    /// Whether `D_W - c (K_W + g I)` is positive definite at `terms`, with
    /// `D_W = W^T D W` and `K_W = W^T K W` (`K_z` where configured; the
    /// symmetric part of either): every generalized eigenvalue of
    /// `(K_W + g I, D_W)` below `1 / c`. One factorization, in the buffers
    /// of `ws`; with `K` in it, `W^T (D - c K) W` costs what `D_W` alone does.
    #[inline(always)]
    pub(crate) fn feedback_within(
        &self,
        terms: &Terms<S>,
        g: f64,
        c: f64,
        ws: &mut StiffnessWorkspace<S>,
    ) -> bool {
        let rv = terms.w.ncols();
        let n = terms.w.nrows();
        let [wt, wtx] = &mut ws.wt;
        let [m, l, ..] = &mut ws.red;
        match self.monitor_gain() {
            Some(kz) => {
                structured::congruence_into(&terms.d, &terms.w, wt, wtx, m);
                for j in 0..rv {
                    for i in j..rv {
                        let gi = if i == j { g } else { 0.0 };
                        m[(i, j)] -= c * (0.5 * (kz[(i, j)] + kz[(j, i)]) + gi);
                    }
                }
            }
            None => {
                for j in 0..n {
                    for i in 0..n {
                        ws.full[(i, j)] =
                            terms.d[(i, j)] - c * 0.5 * (self.k[(i, j)] + self.k[(j, i)]);
                    }
                }
                structured::congruence_into(&ws.full, &terms.w, wt, wtx, m);
                for j in 0..rv {
                    m[(j, j)] -= c * g;
                }
            }
        }
        crate::linalg::eigenvalues_above_with(m, 0.0, l)
    }

    /// The largest generalized eigenvalue of `(K_W + g I, D_W)` at `terms`
    /// (1/s^2 times the step's: the fastest rate of the loop's feedback on
    /// `s`), `K_W` as in [`Controller::feedback_within`]; NaN where `D_W`
    /// is not positive definite. In the buffers of `ws`.
    pub(crate) fn feedback_rate(
        &self,
        terms: &Terms<S>,
        g: f64,
        ws: &mut StiffnessWorkspace<S>,
    ) -> f64 {
        let rv = terms.w.ncols();
        let [wt, wtx] = &mut ws.wt;
        let [dw, kw, l, c] = &mut ws.red;
        structured::congruence_into(&terms.d, &terms.w, wt, wtx, dw);
        match self.monitor_gain() {
            Some(kz) => kw.copy_from(kz),
            None => structured::congruence_into(&self.k, &terms.w, wt, wtx, kw),
        }
        for j in 0..rv {
            for i in j..rv {
                kw[(i, j)] = 0.5 * (kw[(i, j)] + kw[(j, i)]);
            }
            kw[(j, j)] += g;
        }
        crate::linalg::generalized_max_eigenvalue_into(kw, dw, l, c, &mut ws.eig)
    }

    /// `lambda_c` as an affine function of the measured force,
    /// `lambda_c = a - diag(K_lambda) lambda`: `a` and `1 + K_lambda` into `a`
    /// and `feed` (zero and one without force control), with the law's own
    /// part `lam_task` of [`Controller::motion_into`] (impedance's whole
    /// command, `K_lambda = 0`; parallel control's position loop, added).
    /// The continuous loop uses it to solve the algebraic force loop exactly.
    #[inline]
    pub fn force_affine_into(
        &self,
        r: &RefSample<S::R, S::C>,
        state: &ControllerState<S>,
        ws: &ControllerWorkspace<S>,
        a: &mut OVector<f64, S::C>,
        feed: &mut OVector<f64, S::C>,
    ) {
        match &self.force {
            Some(_) if !self.law.reads_force() => {
                a.copy_from(&ws.lam_task);
                feed.fill(1.0);
            }
            Some(f) if matches!(self.law, Law::Parallel(_)) => {
                for i in 0..a.nrows() {
                    a[i] = r.lambda[i] + f.k_lambda[i] * r.lambda[i] - f.k_i[i] * state.e_int[i]
                        + ws.lam_task[i];
                    feed[i] = f.k_lambda[i] + 1.0;
                }
            }
            Some(f) => {
                for i in 0..a.nrows() {
                    a[i] = r.lambda[i] + f.k_lambda[i] * r.lambda[i] - f.k_i[i] * state.e_int[i];
                    feed[i] = f.k_lambda[i] + 1.0;
                }
            }
            None => {
                a.fill(0.0);
                feed.fill(1.0);
            }
        }
    }

    /// `P` with the robust term's gain `G <= P / delta(t)` at `terms` and the
    /// estimates `c_hat` ([`ControlLaw::gain_numerator`]; 0 for a law without
    /// a robust term): the stiffness warning's `delta` floor. From what
    /// [`Controller::motion_into`] left in `ws` at these terms (the reference
    /// velocity `nu_r`, its rate and `W^T W`), with `ws.law` as buffers.
    pub(crate) fn gain_numerator_in(
        &self,
        terms: &Terms<S>,
        c_hat: &Estimates,
        ws: MotionParts<'_, S>,
    ) -> f64 {
        let (nu_r, nu_r_dot, gram, law_ws) = ws;
        let phi = bounds::bounding_functions_into(terms, nu_r, nu_r_dot, identity(gram), law_ws);
        self.law.gain_numerator(phi, c_hat.as_slice())
    }

    /// The additive term `delta_bar(t)` of `V' <= -nu V + delta_bar`: `delta(t)`
    /// for the robust laws (Theorems 1 and 2); for the adaptive laws with known
    /// true bounds `c`, `delta(t) sum c_i + sigma(t) sum c_i^2 / (2 gamma_i)`
    /// (Theorems 3 and 4, docs/theory.md); NaN otherwise (no bound is known).
    pub fn delta_bar(&self, t: f64) -> f64 {
        self.law.delta_bar(self.delta.at(t), self.sigma.at(t))
    }
}

/// `W^+ x = W (W^T W)^{-1} x` at `terms` for `x` in `ws.red[1]` (solved in
/// place with `W^T W` of `ws.gram[0]`, untouched where `orthonormal`), into
/// `ws.full[1]`.
#[inline(always)]
fn w_plus_into<S: Sizes>(
    terms: &Terms<S>,
    orthonormal: bool,
    t: f64,
    ws: &mut ControllerWorkspace<S>,
) -> Result<()>
where
    DefaultAllocator: SizesAllocator<S>,
{
    let rv = terms.w.ncols();
    let x = &mut ws.red[1];
    if !orthonormal {
        let [gram, lu] = &mut ws.gram;
        lu.copy_from(gram);
        // W^T W is positive definite: Cholesky, but for the closed
        // forms of one and two columns
        let solved = if rv <= 2 {
            solve_in_place(lu, x)
        } else if structured::cholesky_in_place(lu) {
            structured::cholesky_solve_in_place(lu, x);
            true
        } else {
            false
        };
        if !solved {
            return Err(Error::Singular { matrix: "W^T W", t });
        }
    }
    terms.w.mul_to(x, &mut ws.full[1]);
    Ok(())
}

/// The torque `tau` that gives the generalized force `B tau` a controller
/// asks for, given the motion command `u` and the commanded force
/// `lambda_c`, into `tau`, in the buffers of `ws`.
///
/// One rule for the three kinds: with `J = [J_h; J_n]` (`l_h` holonomic
/// rows, whose force is held, then `l_n` rolling ones), solve `[B, J_n^T]
/// (tau; w) = u - J_h^T lambda_c` (the sign (7) gives it), where `w` is the
/// part the ground's reaction carries; least squares of minimum norm where
/// the matrix is not square. Its two pure forms are computed as the
/// reduction gives them: holonomic (`l_n = 0`), `B tau = u - J^T lambda_c`
/// (`B` square); nonholonomic (`l_h = 0`), `W^T` times the system, which
/// `W^T J_n^T = 0` turns into `(W^T B) tau = W^T u` (`W^T B` square,
/// Assumption 2). A mixed plant solves the system itself
/// ([`crate::plant::actuation`]).
#[inline(always)]
pub fn actuate_into<S: Sizes>(
    kind: ConstraintKind,
    terms: &Terms<S>,
    u: &OVector<f64, S::N>,
    lambda_c: &OVector<f64, S::C>,
    t: f64,
    ws: &mut ActuateWorkspace<S>,
    tau: &mut OVector<f64, S::M>,
) -> Result<()>
where
    DefaultAllocator: SizesAllocator<S>,
{
    let (n, m) = terms.b.shape();
    match kind {
        ConstraintKind::Holonomic => {
            terms.j.transpose_to(&mut ws.jt);
            ws.jt.mul_to(lambda_c, &mut ws.jtl);
            for i in 0..m {
                tau[i] = u[i] - ws.jtl[i];
            }
            let identity = n == m
                && (0..m).all(|j| (0..n).all(|i| terms.b[(i, j)] == f64::from(u8::from(i == j))));
            if identity {
                return Ok(());
            }
            for j in 0..m {
                for i in 0..m {
                    ws.square[(i, j)] = terms.b[(i, j)];
                }
            }
            solve_in_place(&mut ws.square, tau)
                .then_some(())
                .ok_or(Error::Singular { matrix: "B", t })
        }
        ConstraintKind::Nonholonomic => {
            terms.w.transpose_to(&mut ws.wt);
            mul_to(&ws.wt, &terms.b, &mut ws.wtb);
            ws.wt.mul_to(u, &mut ws.wtu);
            for j in 0..m {
                for i in 0..m {
                    ws.square[(i, j)] = ws.wtb[(i, j)];
                }
                tau[j] = ws.wtu[j];
            }
            solve_in_place(&mut ws.square, tau)
                .then_some(())
                .ok_or(Error::Singular { matrix: "H^T B", t })
        }
        ConstraintKind::Mixed { rolling } => {
            let held = kind.held(terms.j.nrows());
            for i in 0..n {
                let mut acc = 0.0;
                for a in 0..held {
                    acc += terms.j[(a, i)] * lambda_c[a];
                }
                ws.jtl[i] = u[i] - acc;
            }
            let (a, rhs, x) = &mut ws.rolling;
            if !solve_rolling_actuation_into(terms, rolling, &ws.jtl, a, rhs, x) {
                return Err(Error::Singular {
                    matrix: "[B, J_n^T]",
                    t,
                });
            }
            for j in 0..m {
                tau[j] = x[j];
            }
            Ok(())
        }
    }
}
