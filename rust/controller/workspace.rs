//! The buffers a controller computes in when it runs in place
//! ([`super::Controller::motion_into`]): every temporary of the law, of a
//! plant's sizes, allocated once so that a step of a plant of dynamic size
//! allocates nothing.

use crate::dims::{Sizes, SizesAllocator};
use crate::linalg::SpectralWorkspace;
use crate::plant::{ConstraintKind, Terms};
use nalgebra::{DefaultAllocator, OMatrix, OVector, U1};

/// The controller's temporaries for `N` coordinates, `M` inputs, `R` reduced
/// coordinates and `C` constraints.
#[derive(Clone, Debug)]
pub struct ControllerWorkspace<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    pub(crate) e_dot: OVector<f64, S::R>,
    pub(crate) nu_r: OVector<f64, S::R>,
    pub(crate) nu_r_dot: OVector<f64, S::R>,
    /// `R`-sized products: `W^T u`, the reduced robust term, its `W^+` image.
    pub(crate) red: [OVector<f64, S::R>; 2],
    /// `N`-sized products.
    pub(crate) full: [OVector<f64, S::N>; 2],
    /// `W^T` and `W^T D`.
    pub(crate) wt: [OMatrix<f64, S::R, S::N>; 2],
    /// `W^T W` (or `W^T D W`), and a copy to factor or rotate.
    pub(crate) gram: [OMatrix<f64, S::R, S::R>; 2],
    pub(crate) eig: OVector<f64, S::R>,
    pub(crate) law: LawWorkspace<S>,
    /// `lambda_c` and `lambda - lambda_d`.
    pub(crate) force: [OVector<f64, S::C>; 2],
    /// The signed constraint value `phi` of the controller's model at the
    /// measured position, set by the caller before the law runs (zero while
    /// the model is the plant's own, whose constraint the state holds).
    pub phi: OVector<f64, S::C>,
    /// `phi' = J q'`: the model's `J` and the measured `q'`, set by the
    /// caller with `phi`.
    pub(crate) phi_dot: OVector<f64, S::C>,
    /// The classical laws' own part of the commanded force (impedance's
    /// whole command, parallel control's position loop across the surface).
    pub(crate) lam_task: OVector<f64, S::C>,
    pub(crate) act: ActuateWorkspace<S>,
    /// The stiffness monitor's.
    pub(crate) stiff: StiffnessWorkspace<S>,
}

/// The temporaries of [`super::actuate_into`].
#[derive(Clone, Debug)]
pub struct ActuateWorkspace<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    pub(crate) jt: OMatrix<f64, S::N, S::C>,
    pub(crate) jtl: OVector<f64, S::N>,
    pub(crate) wt: OMatrix<f64, S::R, S::N>,
    pub(crate) wtb: OMatrix<f64, S::R, S::M>,
    pub(crate) wtu: OVector<f64, S::R>,
    pub(crate) square: OMatrix<f64, S::M, S::M>,
    /// A mixed plant's `[B, J_n^T]`, its right-hand side and its solution
    /// `(tau; w)`: sized by [`ActuateWorkspace::size_for`] (a run's step
    /// allocates nothing), else by the first mixed actuation.
    pub(crate) rolling: (
        nalgebra::DMatrix<f64>,
        nalgebra::DVector<f64>,
        nalgebra::DVector<f64>,
    ),
}

impl<S: Sizes> ActuateWorkspace<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Sizes the mixed actuation's buffers for a plant of kind `kind` with
    /// `n` coordinates and `m` inputs (nothing for the other kinds).
    pub(crate) fn size_for(&mut self, kind: ConstraintKind, n: usize, m: usize) {
        if let ConstraintKind::Mixed { rolling } = kind {
            self.rolling = (
                nalgebra::DMatrix::zeros(n, m + rolling),
                nalgebra::DVector::zeros(n),
                nalgebra::DVector::zeros(m + rolling),
            );
        }
    }

    /// The ground's share `w` of the last mixed actuation (N): `B tau = F -
    /// J_n^T w`, so that the rolling rows of a force solved with `F` in
    /// place of `B tau` are `lambda_n - w`. Empty for the other kinds.
    pub(crate) fn ground_share(&self, m: usize) -> &[f64] {
        let x = self.rolling.2.as_slice();
        x.get(m..).unwrap_or(&[])
    }
}

impl<S: Sizes> ControllerWorkspace<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// `phi` and `phi'`, for the caller to set at the measured state.
    #[allow(clippy::type_complexity)]
    pub(crate) fn normal(&mut self) -> (&mut OVector<f64, S::C>, &mut OVector<f64, S::C>) {
        (&mut self.phi, &mut self.phi_dot)
    }

    /// The buffers for a plant of dimensions `d`.
    pub fn new(d: &S) -> Self {
        Self::sized(d.n(), d.m(), d.r(), d.c())
    }

    /// The buffers for a plant of the sizes of `terms`.
    pub fn for_terms(terms: &Terms<S>) -> Self {
        let (n, m) = terms.b.shape_generic();
        Self::sized(n, m, terms.w.shape_generic().1, terms.j.shape_generic().0)
    }

    /// The buffers for `n` coordinates, `m` inputs, `r` reduced coordinates
    /// and `c` constraints.
    fn sized(n: S::N, m: S::M, r: S::R, c: S::C) -> Self {
        let rv = || OVector::zeros_generic(r, U1);
        let nv = || OVector::zeros_generic(n, U1);
        let cv = || OVector::zeros_generic(c, U1);
        ControllerWorkspace {
            e_dot: rv(),
            nu_r: rv(),
            nu_r_dot: rv(),
            red: [rv(), rv()],
            full: [nv(), nv()],
            wt: [OMatrix::zeros_generic(r, n), OMatrix::zeros_generic(r, n)],
            gram: [OMatrix::zeros_generic(r, r), OMatrix::zeros_generic(r, r)],
            eig: rv(),
            law: LawWorkspace::sized(n, r, c),
            force: [cv(), cv()],
            phi: cv(),
            phi_dot: cv(),
            lam_task: cv(),
            act: ActuateWorkspace::sized(n, m, r, c),
            stiff: StiffnessWorkspace::new(n, r),
        }
    }
}

impl<S: Sizes> ActuateWorkspace<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The buffers for a plant of the sizes of `terms`.
    pub fn for_terms(terms: &Terms<S>) -> Self {
        let (n, m) = terms.b.shape_generic();
        Self::sized(n, m, terms.w.shape_generic().1, terms.j.shape_generic().0)
    }

    fn sized(n: S::N, m: S::M, r: S::R, c: S::C) -> Self {
        ActuateWorkspace {
            jt: OMatrix::zeros_generic(n, c),
            jtl: OVector::zeros_generic(n, U1),
            wt: OMatrix::zeros_generic(r, n),
            wtb: OMatrix::zeros_generic(r, m),
            wtu: OVector::zeros_generic(r, U1),
            square: OMatrix::zeros_generic(m, m),
            rolling: Default::default(),
        }
    }
}

impl<S: Sizes> LawWorkspace<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The buffers for a plant of the sizes of `terms`.
    pub fn for_terms(terms: &Terms<S>) -> Self {
        Self::sized(
            terms.w.shape_generic().0,
            terms.w.shape_generic().1,
            terms.j.shape_generic().0,
        )
    }

    fn sized(n: S::N, r: S::R, c: S::C) -> Self {
        let nv = || OVector::zeros_generic(n, U1);
        LawWorkspace {
            full: [nv(), nv(), nv(), nv()],
            model: nv(),
            spectral: SpectralWorkspace::new(n, r, c),
        }
    }
}

/// The temporaries of the stiffness monitor
/// ([`super::Controller::feedback_within`], [`super::Controller::feedback_rate`]).
#[derive(Clone, Debug)]
pub struct StiffnessWorkspace<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// `D - c K` (n x n).
    pub(crate) full: OMatrix<f64, S::N, S::N>,
    /// `W^T` and `W^T X`.
    pub(crate) wt: [OMatrix<f64, S::R, S::N>; 2],
    /// `D_W`, `K_W + G I` and two to factor or rotate in.
    pub(crate) red: [OMatrix<f64, S::R, S::R>; 4],
    pub(crate) eig: OVector<f64, S::R>,
}

impl<S: Sizes> StiffnessWorkspace<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// The buffers for `n` coordinates and `r` reduced ones.
    pub fn new(n: S::N, r: S::R) -> Self {
        let rr = || OMatrix::zeros_generic(r, r);
        StiffnessWorkspace {
            full: OMatrix::zeros_generic(n, n),
            wt: [OMatrix::zeros_generic(r, n), OMatrix::zeros_generic(r, n)],
            red: [rr(), rr(), rr(), rr()],
            eig: OVector::zeros_generic(r, U1),
        }
    }
}

/// A law's temporaries: the bounding functions' and computed torque's
/// model term's.
#[derive(Clone, Debug)]
pub struct LawWorkspace<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// `N`-sized products.
    pub(crate) full: [OVector<f64, S::N>; 4],
    /// The law's model term in generalized forces (computed torque's).
    pub(crate) model: OVector<f64, S::N>,
    pub(crate) spectral: SpectralWorkspace<S::N, S::R, S::C>,
}
