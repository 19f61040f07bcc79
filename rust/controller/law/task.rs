//! What the classical contact laws share: their gains, in the coordinates
//! they act in here, along the surface the plant's outputs `y` (`q' = W nu`)
//! and across it the constraint value `phi` (`J = dphi/dq`), and the
//! defaults every one of them takes from one rule, a bandwidth `omega` and a
//! damping ratio `zeta` with the model's inertia at the start.

use crate::dims::{Sizes, SizesAllocator};
use crate::linalg::{solve_in_place, structured};
use crate::plant::Terms;
use nalgebra::Dim;
use nalgebra::{DefaultAllocator, OMatrix, OVector};

/// The model's inertia at the start the gains' rule reads: `(D_W0,
/// Lambda0)`, `W^T D W` and the diagonal of `(J D^-1 J^T)^-1`.
pub type StartInertia<S> = (
    OMatrix<f64, <S as Sizes>::R, <S as Sizes>::R>,
    OVector<f64, <S as Sizes>::C>,
);

/// The gains of the classical laws (impedance, admittance, hybrid, parallel),
/// each as configured or, where not, by the rule: `K_t = omega^2 D_W0`,
/// `D_t = 2 zeta omega D_W0` along the surface and `K_n = omega^2 Lambda0`,
/// `D_n = 2 zeta omega Lambda0` across it, with `D_W0 = W^T D W` and
/// `Lambda0 = diag (J D^-1 J^T)^-1` of the model at the start.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskGains<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The bandwidth `omega` (rad/s).
    pub omega: f64,
    /// The damping ratio `zeta`.
    pub zeta: f64,
    /// The configured gains (`None`: by the rule).
    pub given: GivenGains<S>,
    /// Stiffness along the surface `K_t` (on `e`).
    pub k_t: OMatrix<f64, S::R, S::R>,
    /// Damping along the surface `D_t` (on `e'`).
    pub d_t: OMatrix<f64, S::R, S::R>,
    /// Stiffness across the surface `K_n` (on `phi`).
    pub k_n: OVector<f64, S::C>,
    /// Damping across the surface `D_n` (on `phi'`).
    pub d_n: OVector<f64, S::C>,
    /// Admittance: the virtual mass `M_a` (default `4 Lambda0`), damping
    /// `D_a` (default `2 zeta omega Lambda0`) and stiffness `K_a` (default 0).
    pub m_a: OVector<f64, S::C>,
    /// See `m_a`.
    pub d_a: OVector<f64, S::C>,
    /// See `m_a`.
    pub k_a: OVector<f64, S::C>,
    /// The reduced velocity feedback the stiffness monitor reads in place of
    /// `W^T K W`: `D_t`, or for hybrid control `2 zeta omega D_W0`.
    pub monitor: OMatrix<f64, S::R, S::R>,
    /// `(D_W0, Lambda0)`, the model's inertia at the start the rule reads.
    pub start: Option<StartInertia<S>>,
}

/// The gains a configuration gives (`None`: by the rule).
#[derive(Clone, Debug, PartialEq)]
pub struct GivenGains<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// `K_t`.
    pub k_t: Option<OMatrix<f64, S::R, S::R>>,
    /// `D_t`.
    pub d_t: Option<OMatrix<f64, S::R, S::R>>,
    /// `K_n`.
    pub k_n: Option<OVector<f64, S::C>>,
    /// `D_n`.
    pub d_n: Option<OVector<f64, S::C>>,
    /// `M_a`.
    pub m_a: Option<OVector<f64, S::C>>,
    /// `D_a`.
    pub d_a: Option<OVector<f64, S::C>>,
    /// `K_a` (default 0).
    pub k_a: Option<OVector<f64, S::C>>,
}

impl<S: Sizes> Default for GivenGains<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// No gain given: every one by the rule.
    fn default() -> Self {
        GivenGains {
            k_t: None,
            d_t: None,
            k_n: None,
            d_n: None,
            m_a: None,
            d_a: None,
            k_a: None,
        }
    }
}

impl<S: Sizes> TaskGains<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The gains of `given` at bandwidth `omega` and damping ratio `zeta`,
    /// for `r` outputs and `c` constraints; the rule's defaults wait for
    /// [`TaskGains::set_start`].
    pub fn new(omega: f64, zeta: f64, given: GivenGains<S>, r: S::R, c: S::C) -> Self {
        let rr = || OMatrix::zeros_generic(r, r);
        let cv = || OVector::zeros_generic(c, nalgebra::U1);
        let mut g = TaskGains {
            omega,
            zeta,
            given,
            k_t: rr(),
            d_t: rr(),
            k_n: cv(),
            d_n: cv(),
            m_a: cv(),
            d_a: cv(),
            k_a: cv(),
            monitor: rr(),
            start: None,
        };
        g.fill(false);
        g
    }

    /// `D_W0` and `Lambda0` of the model's `terms` at the start; `None`
    /// where `D` or `J D^-1 J^T` is singular there.
    pub fn inertia_at(terms: &Terms<S>) -> Option<StartInertia<S>> {
        let (n, r) = terms.w.shape_generic();
        let c = terms.j.shape_generic().0;
        let mut wt = OMatrix::zeros_generic(r, n);
        let mut wtd = OMatrix::zeros_generic(r, n);
        let mut dw = OMatrix::zeros_generic(r, r);
        structured::congruence_into(&terms.d, &terms.w, &mut wt, &mut wtd, &mut dw);
        // J D^-1 J^T column by column, then the diagonal of its inverse
        let mut op = OMatrix::zeros_generic(c, c);
        for k in 0..c.value() {
            let mut x = terms.j.row(k).transpose();
            let mut lu = terms.d.clone();
            if !solve_in_place(&mut lu, &mut x) {
                return None;
            }
            let col = &terms.j * x;
            op.set_column(k, &col);
        }
        let mut diag = OVector::zeros_generic(c, nalgebra::U1);
        for a in 0..c.value() {
            let mut e = OVector::zeros_generic(c, nalgebra::U1);
            e[a] = 1.0;
            let mut lu = op.clone();
            if !solve_in_place(&mut lu, &mut e) {
                return None;
            }
            diag[a] = e[a];
        }
        Some((dw, diag))
    }

    /// Fills the rule's defaults from the model's inertia at the start,
    /// `D_W0` and `Lambda0` ([`TaskGains::inertia_at`]).
    pub fn set_start(&mut self, dw0: OMatrix<f64, S::R, S::R>, lambda0: OVector<f64, S::C>) {
        self.start = Some((dw0, lambda0));
        self.fill(true);
    }

    /// The effective gains: given ones, else the rule's where the start is
    /// known (`started`), else zero.
    fn fill(&mut self, started: bool) {
        let (w, z) = (self.omega, self.zeta);
        let g = &self.given;
        let start = self.start.as_ref().filter(|_| started);
        let along = |given: &Option<OMatrix<f64, S::R, S::R>>,
                     scale: f64,
                     out: &mut OMatrix<f64, S::R, S::R>| {
            match (given, start) {
                (Some(m), _) => out.copy_from(m),
                (None, Some((dw, _))) => out.copy_from(&(dw * scale)),
                (None, None) => out.fill(0.0),
            }
        };
        along(&g.k_t, w * w, &mut self.k_t);
        along(&g.d_t, 2.0 * z * w, &mut self.d_t);
        let across = |given: &Option<OVector<f64, S::C>>,
                      scale: f64,
                      out: &mut OVector<f64, S::C>| match (given, start) {
            (Some(v), _) => out.copy_from(v),
            (None, Some((_, l))) => out.copy_from(&(l * scale)),
            (None, None) => out.fill(0.0),
        };
        across(&g.k_n, w * w, &mut self.k_n);
        across(&g.d_n, 2.0 * z * w, &mut self.d_n);
        // the outer loop at half the bandwidth: M_a s^2 + (D_a + D_n) s + K_n
        // has the double root -omega / 2 at zeta = 1 with the defaults
        across(&g.m_a, 4.0, &mut self.m_a);
        across(&g.d_a, 2.0 * z * w, &mut self.d_a);
        match &g.k_a {
            Some(v) => self.k_a.copy_from(v),
            None => self.k_a.fill(0.0),
        }
        self.monitor.copy_from(&self.d_t);
    }

    /// Hybrid control's velocity feedback for the stiffness monitor, `2 zeta
    /// omega D_W0` (its computed torque scales the reference acceleration by
    /// the model's inertia).
    pub fn monitor_hybrid(&mut self) {
        if let Some((dw, _)) = &self.start {
            self.monitor
                .copy_from(&(dw * (2.0 * self.zeta * self.omega)));
        }
    }
}

/// The tangential command of impedance and parallel control,
/// `f_t = -K_t e - D_t e'` (reduced generalized force), into `out`.
#[inline(always)]
pub fn tangential_into<S: Sizes>(
    g: &TaskGains<S>,
    e: &OVector<f64, S::R>,
    e_dot: &OVector<f64, S::R>,
    out: &mut OVector<f64, S::R>,
) where
    DefaultAllocator: SizesAllocator<S>,
{
    let rv = out.nrows();
    for i in 0..rv {
        let mut acc = 0.0;
        for j in 0..rv {
            acc -= g.k_t[(i, j)] * e[j] + g.d_t[(i, j)] * e_dot[j];
        }
        out[i] = acc;
    }
}

/// A value per constraint and its rate: `(phi, phi')` or `(x_a, x_a')`.
pub type WithRate<'a, S> = (
    &'a OVector<f64, <S as Sizes>::C>,
    &'a OVector<f64, <S as Sizes>::C>,
);

/// The normal command of impedance, admittance and parallel control, a PD on
/// the model's constraint value toward a normal reference, `lambda_c = K_n
/// (phi - phi_ref) + D_n (phi' - phi_ref')` (N, as `lambda`), with
/// `(phi_ref, phi_ref')` of constraint `a` from `reference(a)`, into `out`.
#[inline(always)]
pub fn normal_into<S: Sizes>(
    g: &TaskGains<S>,
    (phi, phi_dot): WithRate<'_, S>,
    reference: impl Fn(usize) -> (f64, f64),
    out: &mut OVector<f64, S::C>,
) where
    DefaultAllocator: SizesAllocator<S>,
{
    for a in 0..out.nrows() {
        let (phi_ref, phi_ref_dot) = reference(a);
        out[a] = g.k_n[a] * (phi[a] - phi_ref) + g.d_n[a] * (phi_dot[a] - phi_ref_dot);
    }
}

/// `phi' = J q'` with the controller's `J` (at `terms`) and a measured
/// velocity `qdot`, into `out`.
#[inline(always)]
pub fn normal_rate_into<S: Sizes>(
    terms: &Terms<S>,
    qdot: &OVector<f64, S::N>,
    out: &mut OVector<f64, S::C>,
) where
    DefaultAllocator: SizesAllocator<S>,
{
    terms.j.mul_to(qdot, out);
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::dims::Fixed;
    use nalgebra::{Const, Vector1};

    /// The gains of one constraint at the two-link arm's sizes (`omega` 10,
    /// `zeta` 1): `K_n` and `D_n` given, and the admittance's `(M_a, D_a)`
    /// where given.
    pub(crate) fn one_constraint(
        k_n: f64,
        d_n: f64,
        admittance: Option<(f64, f64)>,
    ) -> TaskGains<Fixed<2, 2, 1, 1, 1>> {
        let given = GivenGains {
            k_n: Some(Vector1::new(k_n)),
            d_n: Some(Vector1::new(d_n)),
            m_a: admittance.map(|(m, _)| Vector1::new(m)),
            d_a: admittance.map(|(_, d)| Vector1::new(d)),
            ..GivenGains::default()
        };
        TaskGains::new(10.0, 1.0, given, Const, Const)
    }
}
