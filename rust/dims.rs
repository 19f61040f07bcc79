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

/// Declares a bound that stands for `Allocator` of each listed shape, each
/// buffer `Send + Sync`, as a trait generic over the named dimensions (or
/// sizes) with its blanket impl: one list, so the trait and its impl cannot
/// disagree.
macro_rules! allocator_bound {
    ($(#[$doc:meta])* $name:ident<$($p:ident: $bound:path),+>; $([$($shape:ty),+]),* $(,)?) => {
        $(#[$doc])*
        pub trait $name<$($p: $bound),+>:
            $(nalgebra::allocator::Allocator<$($shape),+, Buffer<f64>: Send + Sync> +)* Sized {}

        impl<T, $($p: $bound),+> $name<$($p),+> for T where
            T: $(nalgebra::allocator::Allocator<$($shape),+, Buffer<f64>: Send + Sync> +)* Sized
        {
        }
    };
}
pub(crate) use allocator_bound;

allocator_bound! {
    /// Every matrix and vector shape of a plant's terms
    /// ([`crate::plant::Terms`]), the controller and the closed loop, as one
    /// bound: `DefaultAllocator: SizesAllocator<S>` stands for all of them (a
    /// where clause on [`Sizes`] itself would have to be repeated at every
    /// use, as Rust implies only a trait's supertraits). Each shape's buffer
    /// is `Send + Sync`, so that a run of a `Send + Sync` plant is too, with
    /// no bound naming the run's type.
    SizesAllocator<S: Sizes>;
    [S::N], [S::M], [S::R], [S::C], [S::P],
    [S::N, S::N], [S::N, S::M], [S::N, S::R], [S::N, S::C], [S::N, S::P],
    [S::M, S::N], [S::M, S::M], [S::M, S::R], [S::M, S::C],
    [S::R, S::N], [S::R, S::M], [S::R, S::R], [S::R, S::C],
    [S::C, S::N], [S::C, S::M], [S::C, S::R], [S::C, S::C],
    [S::P, S::N], [S::P, S::R],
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

/// Each accessor of [`Sizes`] as the field of its name.
macro_rules! field_accessors {
    ($($field:ident: $dim:ident),*) => {
        $(
            #[inline(always)]
            fn $field(&self) -> $dim {
                self.$field
            }
        )*
    };
}

impl<N: Dim, M: Dim, R: Dim, C: Dim, P: Dim> Sizes for Dims<N, M, R, C, P> {
    type N = N;
    type M = M;
    type R = R;
    type C = C;
    type P = P;
    field_accessors!(n: N, m: M, r: R, c: C, p: P);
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
