//! The sizes of a plant as nalgebra dimensions: fixed (`Const<2>`, known to
//! the compiler, so that a small plant's vectors live in registers) or
//! dynamic (`Dyn`, any size, chosen when the plant is built).
//!
//! Every type of the closed loop is generic over five dimensions: `N`
//! generalized coordinates, `M` inputs, `R = N - C` reduced coordinates, `C`
//! constraints and `P` position states (`R` for a holonomic plant, `N` for a
//! nonholonomic one).

use nalgebra::allocator::Allocator;
use nalgebra::{Dim, DimName, U5};

/// Every matrix and vector shape of a plant's terms ([`crate::plant::Terms`])
/// and the controller, as one bound: `DefaultAllocator: TermsAllocator<N, M,
/// R, C>` stands for all of them (a where clause on a trait itself would have
/// to be repeated at every use; a supertrait is implied).
pub trait TermsAllocator<N: Dim, M: Dim, R: Dim, C: Dim>:
    Allocator<N>
    + Allocator<M>
    + Allocator<R>
    + Allocator<C>
    + Allocator<U5>
    + Allocator<N, N>
    + Allocator<N, M>
    + Allocator<N, R>
    + Allocator<N, C>
    + Allocator<M, N>
    + Allocator<M, M>
    + Allocator<M, R>
    + Allocator<M, C>
    + Allocator<R, N>
    + Allocator<R, M>
    + Allocator<R, R>
    + Allocator<R, C>
    + Allocator<C, N>
    + Allocator<C, M>
    + Allocator<C, R>
    + Allocator<C, C>
{
}

impl<T, N: Dim, M: Dim, R: Dim, C: Dim> TermsAllocator<N, M, R, C> for T where
    T: Allocator<N>
        + Allocator<M>
        + Allocator<R>
        + Allocator<C>
        + Allocator<U5>
        + Allocator<N, N>
        + Allocator<N, M>
        + Allocator<N, R>
        + Allocator<N, C>
        + Allocator<M, N>
        + Allocator<M, M>
        + Allocator<M, R>
        + Allocator<M, C>
        + Allocator<R, N>
        + Allocator<R, M>
        + Allocator<R, R>
        + Allocator<R, C>
        + Allocator<C, N>
        + Allocator<C, M>
        + Allocator<C, R>
        + Allocator<C, C>
{
}

/// [`TermsAllocator`] and the shapes of the position state `P` besides: the
/// one bound every closed-loop type carries.
pub trait LoopAllocator<N: Dim, M: Dim, R: Dim, C: Dim, P: Dim>:
    TermsAllocator<N, M, R, C> + Allocator<P> + Allocator<P, N> + Allocator<P, R> + Allocator<N, P>
{
}

impl<T, N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> LoopAllocator<N, M, R, C, P> for T where
    T: TermsAllocator<N, M, R, C>
        + Allocator<P>
        + Allocator<P, N>
        + Allocator<P, R>
        + Allocator<N, P>
{
}

/// The five dimensions of a plant, as values (a fixed dimension's value is
/// its type; a dynamic one carries its size).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims<N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> {
    /// Generalized coordinates.
    pub n: N,
    /// Inputs.
    pub m: M,
    /// Reduced coordinates `n - l`.
    pub r: R,
    /// Constraints `l`.
    pub c: C,
    /// Position states (`r` or `n`).
    pub p: P,
}

impl<N: DimName, M: DimName, R: DimName, C: DimName, P: DimName> Dims<N, M, R, C, P> {
    /// The dimensions of a plant of fixed size.
    pub fn fixed() -> Self {
        Dims {
            n: N::name(),
            m: M::name(),
            r: R::name(),
            c: C::name(),
            p: P::name(),
        }
    }
}

impl<N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> Dims<N, M, R, C, P> {
    /// The sizes as numbers.
    pub fn sizes(&self) -> crate::sim::Sizes {
        crate::sim::Sizes {
            n: self.n.value(),
            m: self.m.value(),
            r: self.r.value(),
            c: self.c.value(),
        }
    }
}
