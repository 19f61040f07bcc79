//! The buffers a controller computes in when it runs in place
//! ([`super::Controller::motion_into`]): every temporary of the law, of a
//! plant's sizes, allocated once so that a step of a plant of dynamic size
//! allocates nothing.

use crate::dims::{Dims, TermsAllocator};
use crate::linalg::SpectralWorkspace;
use crate::plant::Terms;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};

/// The controller's temporaries for `N` coordinates, `M` inputs, `R` reduced
/// coordinates and `C` constraints.
#[derive(Clone, Debug)]
pub struct ControllerWorkspace<N: Dim, M: Dim, R: Dim, C: Dim>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    pub(crate) e_dot: OVector<f64, R>,
    pub(crate) nu_r: OVector<f64, R>,
    pub(crate) nu_r_dot: OVector<f64, R>,
    /// `R`-sized products: `W^T u`, the reduced robust term, its `W^+` image.
    pub(crate) red: [OVector<f64, R>; 2],
    /// `N`-sized products.
    pub(crate) full: [OVector<f64, N>; 2],
    /// `W^T` and `W^T D`.
    pub(crate) wt: [OMatrix<f64, R, N>; 2],
    /// `W^T W` (or `W^T D W`), and a copy to factor or rotate.
    pub(crate) gram: [OMatrix<f64, R, R>; 2],
    pub(crate) eig: OVector<f64, R>,
    pub(crate) law: LawWorkspace<N, M, R, C>,
    /// `lambda_c` and `lambda - lambda_d`.
    pub(crate) force: [OVector<f64, C>; 2],
    pub(crate) act: ActuateWorkspace<N, M, R, C>,
    /// The stiffness monitor's.
    pub(crate) stiff: StiffnessWorkspace<N, R>,
}

/// The temporaries of [`super::actuate_into`].
#[derive(Clone, Debug)]
pub struct ActuateWorkspace<N: Dim, M: Dim, R: Dim, C: Dim>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    pub(crate) jt: OMatrix<f64, N, C>,
    pub(crate) jtl: OVector<f64, N>,
    pub(crate) wt: OMatrix<f64, R, N>,
    pub(crate) wtb: OMatrix<f64, R, M>,
    pub(crate) wtu: OVector<f64, R>,
    pub(crate) square: OMatrix<f64, M, M>,
}

impl<N: Dim, M: Dim, R: Dim, C: Dim> ControllerWorkspace<N, M, R, C>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    /// The buffers for a plant of dimensions `d`.
    pub fn new<P: Dim>(d: &Dims<N, M, R, C, P>) -> Self {
        Self::sized(d.n, d.m, d.r, d.c)
    }

    /// The buffers for a plant of the sizes of `terms`.
    pub fn for_terms(terms: &Terms<N, M, R, C>) -> Self {
        let (n, m) = terms.b.shape_generic();
        Self::sized(n, m, terms.w.shape_generic().1, terms.j.shape_generic().0)
    }

    /// The buffers for `n` coordinates, `m` inputs, `r` reduced coordinates
    /// and `c` constraints.
    fn sized(n: N, m: M, r: R, c: C) -> Self {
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
            act: ActuateWorkspace::sized(n, m, r, c),
            stiff: StiffnessWorkspace::new(n, r),
        }
    }
}

impl<N: Dim, M: Dim, R: Dim, C: Dim> ActuateWorkspace<N, M, R, C>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    /// The buffers for a plant of the sizes of `terms`.
    pub fn for_terms(terms: &Terms<N, M, R, C>) -> Self {
        let (n, m) = terms.b.shape_generic();
        Self::sized(n, m, terms.w.shape_generic().1, terms.j.shape_generic().0)
    }

    fn sized(n: N, m: M, r: R, c: C) -> Self {
        ActuateWorkspace {
            jt: OMatrix::zeros_generic(n, c),
            jtl: OVector::zeros_generic(n, U1),
            wt: OMatrix::zeros_generic(r, n),
            wtb: OMatrix::zeros_generic(r, m),
            wtu: OVector::zeros_generic(r, U1),
            square: OMatrix::zeros_generic(m, m),
        }
    }
}

impl<N: Dim, M: Dim, R: Dim, C: Dim> LawWorkspace<N, M, R, C>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    /// The buffers for a plant of the sizes of `terms`.
    pub fn for_terms(terms: &Terms<N, M, R, C>) -> Self {
        Self::sized(
            terms.w.shape_generic().0,
            terms.w.shape_generic().1,
            terms.j.shape_generic().0,
        )
    }

    fn sized(n: N, r: R, c: C) -> Self {
        let nv = || OVector::zeros_generic(n, U1);
        LawWorkspace {
            full: [nv(), nv(), nv(), nv()],
            model: nv(),
            spectral: SpectralWorkspace::new(n, r, c),
            _m: std::marker::PhantomData,
        }
    }
}

/// The temporaries of the stiffness monitor
/// ([`super::Controller::feedback_within`], [`super::Controller::feedback_rate`]).
#[derive(Clone, Debug)]
pub struct StiffnessWorkspace<N: Dim, R: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<R, N> + Allocator<R, R> + Allocator<R>,
{
    /// `D - c K` (n x n).
    pub(crate) full: OMatrix<f64, N, N>,
    /// `W^T` and `W^T X`.
    pub(crate) wt: [OMatrix<f64, R, N>; 2],
    /// `D_W`, `K_W + G I` and two to factor or rotate in.
    pub(crate) red: [OMatrix<f64, R, R>; 4],
    pub(crate) eig: OVector<f64, R>,
}

impl<N: Dim, R: Dim> StiffnessWorkspace<N, R>
where
    DefaultAllocator: Allocator<N, N> + Allocator<R, N> + Allocator<R, R> + Allocator<R>,
{
    /// The buffers for `n` coordinates and `r` reduced ones.
    pub fn new(n: N, r: R) -> Self {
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
pub struct LawWorkspace<N: Dim, M: Dim, R: Dim, C: Dim>
where
    DefaultAllocator: TermsAllocator<N, M, R, C>,
{
    /// `N`-sized products.
    pub(crate) full: [OVector<f64, N>; 4],
    /// The law's model term in generalized forces (computed torque's).
    pub(crate) model: OVector<f64, N>,
    pub(crate) spectral: SpectralWorkspace<N, R, C>,
    pub(crate) _m: std::marker::PhantomData<M>,
}
