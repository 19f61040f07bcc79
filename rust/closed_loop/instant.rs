//! The plant terms a sampled run keeps at its current instant, beside the
//! buffer the next instant's are evaluated into: a step that succeeds makes
//! the next buffer the current one, so nothing is copied between them, and a
//! step that fails leaves the current as it was.

use crate::dims::{Sizes, SizesAllocator};
use crate::plant::Terms;
use nalgebra::DefaultAllocator;

/// Two buffers of plant terms, the current instant's and the next one's.
#[derive(Clone, Debug)]
pub(super) struct InstantTerms<S: Sizes>
where
    DefaultAllocator: SizesAllocator<S>,
{
    buffers: [Terms<S>; 2],
    /// Which buffer holds the current instant's terms.
    current: usize,
    /// Whether it holds them: a run started in continuous mode keeps none
    /// until its first sampled step (continuous steps do not update them).
    kept: bool,
}

impl<S: Sizes> InstantTerms<S>
where
    DefaultAllocator: SizesAllocator<S>,
{
    /// Buffers for a plant of sizes `d`, keeping no terms yet.
    pub(super) fn new(d: &S) -> Self {
        InstantTerms {
            buffers: [Terms::zeros(d), Terms::zeros(d)],
            current: 0,
            kept: false,
        }
    }

    /// The current instant's terms, if kept.
    #[inline(always)]
    pub(super) fn current(&self) -> Option<&Terms<S>> {
        self.kept.then(|| &self.buffers[self.current])
    }

    /// Keeps the terms `evaluate` writes into the current buffer; where it
    /// fails, none are kept.
    pub(super) fn keep_with<E>(
        &mut self,
        evaluate: impl FnOnce(&mut Terms<S>) -> Result<(), E>,
    ) -> Result<(), E> {
        self.kept = false;
        evaluate(&mut self.buffers[self.current])?;
        self.kept = true;
        Ok(())
    }

    /// The current instant's terms (which must be kept) and the buffer for
    /// the next instant's.
    #[inline(always)]
    pub(super) fn current_and_next(&mut self) -> (&Terms<S>, &mut Terms<S>) {
        debug_assert!(self.kept, "no terms kept");
        let [a, b] = &mut self.buffers;
        if self.current == 0 {
            (a, b)
        } else {
            (b, a)
        }
    }

    /// The next instant's buffer, written by the step that succeeded,
    /// becomes the current one.
    #[inline(always)]
    pub(super) fn advance(&mut self) {
        self.current = 1 - self.current;
    }
}
