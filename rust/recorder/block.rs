//! The record's memory: one uninitialised block of `f64` for all its
//! columns, laid out so that the kernel can back it with huge pages.
//!
//! A recorded run writes its record once, front to back, into memory it has
//! just allocated. Each 4 KiB page of that memory is a page fault the first
//! time it is written, which costs more than the row itself, where a 2 MiB
//! transparent huge page takes one fault per 2 MiB (docs/performance.md has
//! the figures). So a block of at least
//! [`HUGE_PAGE`] is allocated on a huge-page boundary, its size rounded up
//! to whole huge pages, and advised as such (`madvise(MADV_HUGEPAGE)`, the
//! kernel's opt-in when transparent huge pages are set to `madvise`). As in
//! PyTorch's CPU allocator, smaller blocks are left to the allocator as they
//! are. What the rounding adds is less than one huge page a record (the
//! block kept, below, may serve a record of half its size).
//!
//! Even on huge pages, the kernel zeroes each fresh page. So, as allocators keep freed memory for the next request,
//! the last huge block freed (of at most [`MAX_SPARE`] bytes) is kept for the
//! next record that fits it, whose rows then go to memory already mapped:
//! a program that runs one simulation after another pays for fresh pages
//! once. No more than that one block is kept.
//!
//! A run stepped against a clock asks for small pages instead
//! (`Record::on_small_pages`): a huge page's first write is one long stall
//! where small pages spread the cost over many steps.

use crate::error::{Error, Result};
use std::alloc::{self, Layout};
use std::ptr::NonNull;
use std::sync::Mutex;

/// Bytes of a transparent huge page (x86-64, and aarch64 with 4 KiB pages).
pub const HUGE_PAGE: usize = 2 << 20;

/// Bytes of the largest freed block kept for reuse: 64 MiB, a million rows
/// of eight signals.
pub const MAX_SPARE: usize = 64 << 20;

/// Room for `len` numbers, none of them initialised; owns its memory.
pub(crate) struct Block {
    ptr: NonNull<f64>,
    len: usize,
    /// The layout it was allocated with, `None` for no memory.
    layout: Option<Layout>,
    /// Where it goes when freed, if huge.
    slot: &'static Slot,
}

// SAFETY: a `Block` owns its memory alone, like a `Box<[f64]>`.
unsafe impl Send for Block {}
// SAFETY: shared access only reads (`slice`); writing takes `&mut self`.
unsafe impl Sync for Block {}

/// Memory of a freed huge block: a pointer and the layout it was allocated with.
struct Spare(NonNull<f64>, Layout);

// SAFETY: memory nobody else refers to, owned by whoever takes it.
unsafe impl Send for Spare {}

/// Where a freed huge block waits for the next record.
pub(crate) struct Slot(Mutex<Option<Spare>>);

impl Slot {
    const fn new() -> Slot {
        Slot(Mutex::new(None))
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<Spare>> {
        // The lock guards no invariant a panic could break: take it regardless.
        self.0.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The spare, if it has room for `layout` and not more than twice that.
    fn take_fitting(&self, layout: Layout) -> Option<Spare> {
        let mut kept = self.lock();
        match *kept {
            Some(Spare(_, had)) if (layout.size()..=2 * layout.size()).contains(&had.size()) => {
                kept.take()
            }
            _ => None,
        }
    }

    /// Keeps `freed` in place of the spare; returns what is let go.
    fn keep(&self, freed: Spare) -> Option<Spare> {
        if freed.1.size() > MAX_SPARE {
            return Some(freed);
        }
        self.lock().replace(freed)
    }
}

/// The slot of every record's blocks.
static SPARE: Slot = Slot::new();

impl Block {
    /// The layout of a block of `len` numbers, on huge pages if `huge` and
    /// large enough; `None` for no memory at all.
    fn layout(len: usize, huge: bool) -> Option<Layout> {
        let bytes = len.checked_mul(size_of::<f64>())?;
        if bytes == 0 {
            None
        } else if huge && bytes >= HUGE_PAGE {
            Layout::from_size_align(bytes.checked_next_multiple_of(HUGE_PAGE)?, HUGE_PAGE).ok()
        } else {
            Layout::array::<f64>(len).ok()
        }
    }

    /// No memory at all.
    pub const fn empty() -> Block {
        Block {
            ptr: NonNull::dangling(),
            len: 0,
            layout: None,
            slot: &SPARE,
        }
    }

    /// Room for `len` numbers, on huge pages (and from the spare) if `huge`
    /// and at least [`HUGE_PAGE`]. When the memory cannot be had, or `len`
    /// numbers exceed the address space, an [`Error::Memory`] with the bytes
    /// asked: a record too large for the machine is an error the caller
    /// reports, not an abort of the process.
    pub fn new(len: usize, huge: bool) -> Result<Block> {
        Block::new_in(len, huge, &SPARE)
    }

    /// [`Block::new`] with the spare of `slot`.
    fn new_in(len: usize, huge: bool, slot: &'static Slot) -> Result<Block> {
        let out_of_memory = |bytes| Error::Memory {
            what: "the record",
            bytes,
        };
        let Some(layout) = Block::layout(len, huge) else {
            if len == 0 {
                return Ok(Block {
                    slot,
                    ..Block::empty()
                });
            }
            return Err(out_of_memory(len.saturating_mul(8)));
        };
        if layout.align() == HUGE_PAGE {
            if let Some(Spare(ptr, had)) = slot.take_fitting(layout) {
                return Ok(Block {
                    ptr,
                    len,
                    layout: Some(had),
                    slot,
                });
            }
        }
        // SAFETY: `layout` has a non-zero size.
        let raw = unsafe { alloc::alloc(layout) };
        let Some(ptr) = NonNull::new(raw.cast::<f64>()) else {
            return Err(out_of_memory(layout.size()));
        };
        if layout.align() == HUGE_PAGE {
            advise_huge_pages(raw, layout.size());
        }
        Ok(Block {
            ptr,
            len,
            layout: Some(layout),
            slot,
        })
    }

    /// Whether it lies on huge pages.
    #[cfg(test)]
    pub fn is_huge(&self) -> bool {
        self.layout.is_some_and(|l| l.align() == HUGE_PAGE)
    }

    /// Writes `x` from position `at` on.
    #[inline(always)]
    pub fn write(&mut self, at: usize, x: &[f64]) {
        assert!(at <= self.len && x.len() <= self.len - at);
        // SAFETY: in bounds (checked above).
        unsafe { self.write_unchecked(at, x) }
    }

    /// Writes `x` from position `at` on, without checking the bounds: for a
    /// caller whose layout already keeps every write inside.
    ///
    /// # Safety
    /// `at + x.len()` must be at most the block's length.
    #[inline(always)]
    pub unsafe fn write_unchecked(&mut self, at: usize, x: &[f64]) {
        debug_assert!(at <= self.len && x.len() <= self.len - at);
        // SAFETY: in bounds (the caller's promise); `x` cannot overlap a
        // block borrowed mutably.
        unsafe { std::ptr::copy_nonoverlapping(x.as_ptr(), self.ptr.as_ptr().add(at), x.len()) }
    }

    /// The `len` numbers from position `at` on.
    ///
    /// # Safety
    /// They must all have been written.
    #[inline]
    pub unsafe fn slice(&self, at: usize, len: usize) -> &[f64] {
        assert!(at <= self.len && len <= self.len - at);
        // SAFETY: in bounds, and initialised by the caller's promise.
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr().add(at), len) }
    }
}

impl Drop for Block {
    fn drop(&mut self) {
        let Some(layout) = self.layout else { return };
        let freed = Spare(self.ptr, layout);
        let freed = if layout.align() == HUGE_PAGE {
            self.slot.keep(freed)
        } else {
            Some(freed)
        };
        if let Some(Spare(ptr, layout)) = freed {
            // SAFETY: allocated in `new` with this same layout, and no
            // longer referred to.
            unsafe { alloc::dealloc(ptr.as_ptr().cast(), layout) }
        }
    }
}

/// Asks the kernel for huge pages over `[ptr, ptr + bytes)`, `ptr` on a
/// huge-page boundary. Advice only: where it is not taken (transparent huge
/// pages off, another system), the memory works as any other.
#[cfg(target_os = "linux")]
fn advise_huge_pages(ptr: *mut u8, bytes: usize) {
    // SAFETY: the range is memory this process has just allocated; advice
    // does not change its contents.
    let _ = unsafe { libc::madvise(ptr.cast(), bytes, libc::MADV_HUGEPAGE) };
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages(_ptr: *mut u8, _bytes: usize) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_and_huge_blocks_keep_what_is_written() {
        for len in [
            0,
            2,
            1000,
            HUGE_PAGE / 8 - 1,
            HUGE_PAGE / 8,
            3 * HUGE_PAGE / 8 + 5,
        ] {
            let mut b = Block::new(len, true).unwrap();
            assert_eq!(b.len, len);
            if len > 0 {
                b.write(0, &[1.5]);
                b.write(len - 1, &[2.5]);
                // SAFETY: both written just above.
                let (first, last) = unsafe { (b.slice(0, 1)[0], b.slice(len - 1, 1)[0]) };
                assert_eq!((first, last), (1.5, 2.5));
            }
            if len >= HUGE_PAGE / 8 {
                assert_eq!(b.ptr.as_ptr() as usize % HUGE_PAGE, 0, "len {len}");
            }
        }
    }

    #[test]
    fn the_last_huge_block_freed_serves_the_next_that_fits() {
        let slot: &'static Slot = Box::leak(Box::new(Slot::new()));
        let huge = HUGE_PAGE / 8;
        let at = |b: &Block| b.ptr.as_ptr() as usize;
        let first = Block::new_in(3 * huge, true, slot).unwrap();
        let was = at(&first);
        drop(first);
        // Kept: a block of two huge pages' room fits the three it had, one does not.
        let small = Block::new_in(huge, true, slot).unwrap();
        assert_ne!(at(&small), was);
        let mut again = Block::new_in(2 * huge, true, slot).unwrap();
        assert_eq!(at(&again), was);
        again.write(2 * huge - 1, &[1.0]);
        // Taken, so no longer kept: the next one is fresh memory.
        let other = Block::new_in(2 * huge, true, slot).unwrap();
        assert_ne!(at(&other), was);
        drop((small, again, other));
        // Small blocks, blocks on small pages and those beyond MAX_SPARE are not kept.
        drop(Block::new_in(3 * huge, false, slot).unwrap());
        assert!(slot
            .lock()
            .as_ref()
            .is_some_and(|s| s.1.size() == 2 * HUGE_PAGE));
        let (tiny, big) = (
            Block::new_in(100, true, slot).unwrap(),
            Block::new_in(MAX_SPARE / 8 + 1, true, slot).unwrap(),
        );
        drop((tiny, big));
        assert!(slot
            .lock()
            .as_ref()
            .is_some_and(|s| s.1.size() == 2 * HUGE_PAGE));
    }

    #[test]
    #[should_panic]
    fn a_write_past_the_end_is_refused() {
        Block::new(4, true).unwrap().write(3, &[1.0, 2.0]);
    }

    #[test]
    fn memory_that_cannot_be_had_is_an_error_with_its_size() {
        // Beyond the address space, and within it but beyond any machine
        // (an allocator refuses a request over isize::MAX bytes).
        assert_eq!(
            Block::new(usize::MAX / 4, false).err(),
            Some(Error::Memory {
                what: "the record",
                bytes: usize::MAX
            })
        );
        let bytes = (isize::MAX as usize / 8 - 7) * 8;
        match Block::new(bytes / 8, true) {
            Err(Error::Memory { bytes: asked, .. }) => assert!(asked >= bytes),
            other => panic!("expected a memory error, got {:?}", other.map(|b| b.len)),
        }
    }
}
