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

/// Declares a bound that stands for `Allocator` of each listed shape, each
/// buffer `Send + Sync`, as a trait with its blanket impl: one list, so the
/// trait and its impl cannot disagree.
macro_rules! allocator_bound {
    ($(#[$doc:meta])* $name:ident<$($d:ident),*>: $($super:path)?; $([$($shape:ident),+]),* $(,)?) => {
        $(#[$doc])*
        pub trait $name<$($d: Dim),*>: $($super +)? $(Allocator<$($shape),+, Buffer<f64>: Send + Sync> +)* Sized {}

        impl<T, $($d: Dim),*> $name<$($d),*> for T where
            T: $($super +)? $(Allocator<$($shape),+, Buffer<f64>: Send + Sync> +)* Sized
        {
        }
    };
}

allocator_bound! {
    /// Every matrix and vector shape of a plant's terms
    /// ([`crate::plant::Terms`]) and the controller, as one bound:
    /// `DefaultAllocator: TermsAllocator<N, M, R, C>` stands for all of them
    /// (a where clause on a trait itself would have to be repeated at every
    /// use; a supertrait is implied). Each shape's buffer is `Send + Sync`, so
    /// that a run of a `Send + Sync` plant is too, with no bound naming the
    /// run's type.
    TermsAllocator<N, M, R, C>: ;
    [N], [M], [R], [C], [U5],
    [N, N], [N, M], [N, R], [N, C],
    [M, N], [M, M], [M, R], [M, C],
    [R, N], [R, M], [R, R], [R, C],
    [C, N], [C, M], [C, R], [C, C],
}

allocator_bound! {
    /// [`TermsAllocator`] and the shapes of the position state `P` besides:
    /// the one bound every closed-loop type carries.
    LoopAllocator<N, M, R, C, P>: TermsAllocator<N, M, R, C>;
    [P], [P, N], [P, R], [N, P],
}

/// The sizes of a plant: `n` coordinates, `m` inputs, `r = n - l` reduced
/// coordinates, `c = l` constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sizes {
    /// Generalized coordinates.
    pub n: usize,
    /// Inputs.
    pub m: usize,
    /// Reduced coordinates.
    pub r: usize,
    /// Constraints.
    pub c: usize,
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
    pub fn sizes(&self) -> Sizes {
        Sizes {
            n: self.n.value(),
            m: self.m.value(),
            r: self.r.value(),
            c: self.c.value(),
        }
    }
}
