//! The sizes of a plant as nalgebra dimensions, bundled in one type: fixed
//! (`Const<2>`, known to the compiler, so that a small plant's vectors live
//! in registers) or dynamic (`Dyn`, any size, chosen when the plant is
//! built).
//!
//! Every type of the closed loop is generic over one [`Sizes`] `S`, whose
//! five dimensions are `S::N` generalized coordinates, `S::M` inputs,
//! `S::R = N - C` reduced coordinates, `S::C` constraints and `S::P`
//! position states (`R` for a holonomic plant, `N` for a nonholonomic one).
//! Its value ([`Dims`]) carries the sizes of the dynamic ones.

use nalgebra::allocator::Allocator;
use nalgebra::{Const, Dim, DimName, Dyn};

/// The five dimensions of a plant, as types and (for a dynamic one) values:
/// implemented by [`Dims`] alone.
pub trait Sizes: Copy + std::fmt::Debug + PartialEq + Send + Sync + 'static {
    /// Generalized coordinates `n`.
    type N: Dim;
    /// Inputs `m`.
    type M: Dim;
    /// Reduced coordinates `r = n - l`.
    type R: Dim;
    /// Constraints `l`.
    type C: Dim;
    /// Position states `p` (`r` or `n`).
    type P: Dim;
    /// Generalized coordinates.
    fn n(&self) -> Self::N;
    /// Inputs.
    fn m(&self) -> Self::M;
    /// Reduced coordinates.
    fn r(&self) -> Self::R;
    /// Constraints.
    fn c(&self) -> Self::C;
    /// Position states.
    fn p(&self) -> Self::P;
    /// The sizes as numbers.
    fn counts(&self) -> Counts {
        Counts {
            n: self.n().value(),
            m: self.m().value(),
            r: self.r().value(),
            c: self.c().value(),
        }
    }
}

/// Declares a bound that stands for `Allocator` of each listed shape of the
/// dimensions of `S`, each buffer `Send + Sync`, as a trait with its blanket
/// impl: one list, so the trait and its impl cannot disagree.
macro_rules! allocator_bound {
    ($(#[$doc:meta])* $name:ident; $([$($shape:ident),+]),* $(,)?) => {
        $(#[$doc])*
        pub trait $name<S: Sizes>: $(Allocator<$(S::$shape),+, Buffer<f64>: Send + Sync> +)* Sized {}

        impl<T, S: Sizes> $name<S> for T where
            T: $(Allocator<$(S::$shape),+, Buffer<f64>: Send + Sync> +)* Sized
        {
        }
    };
}

allocator_bound! {
    /// Every matrix and vector shape of a plant's terms
    /// ([`crate::plant::Terms`]), the controller and the closed loop, as one
    /// bound: `DefaultAllocator: SizesAllocator<S>` stands for all of them (a
    /// where clause on [`Sizes`] itself would have to be repeated at every
    /// use, as Rust implies only a trait's supertraits). Each shape's buffer
    /// is `Send + Sync`, so that a run of a `Send + Sync` plant is too, with
    /// no bound naming the run's type.
    SizesAllocator;
    [N], [M], [R], [C], [P],
    [N, N], [N, M], [N, R], [N, C], [N, P],
    [M, N], [M, M], [M, R], [M, C],
    [R, N], [R, M], [R, R], [R, C],
    [C, N], [C, M], [C, R], [C, C],
    [P, N], [P, R],
}

/// The sizes of a plant: `n` coordinates, `m` inputs, `r = n - l` reduced
/// coordinates, `c = l` constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counts {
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
/// its type; a dynamic one carries its size): the [`Sizes`].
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

impl<N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> Sizes for Dims<N, M, R, C, P> {
    type N = N;
    type M = M;
    type R = R;
    type C = C;
    type P = P;
    #[inline(always)]
    fn n(&self) -> N {
        self.n
    }
    #[inline(always)]
    fn m(&self) -> M {
        self.m
    }
    #[inline(always)]
    fn r(&self) -> R {
        self.r
    }
    #[inline(always)]
    fn c(&self) -> C {
        self.c
    }
    #[inline(always)]
    fn p(&self) -> P {
        self.p
    }
}

/// The shape of a plant of fixed size: `N` coordinates, `M` inputs, `R`
/// reduced coordinates, `C` constraints, `P` position states.
pub type Fixed<const N: usize, const M: usize, const R: usize, const C: usize, const P: usize> =
    Dims<Const<N>, Const<M>, Const<R>, Const<C>, Const<P>>;

/// The shape of a plant whose sizes are chosen when it is built.
pub type Dynamic = Dims<Dyn, Dyn, Dyn, Dyn, Dyn>;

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
