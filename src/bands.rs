//! Large 2D calls (fills, copies between two surfaces, `composite`,
//! `fill_rect`) shared out over rayon's pool: the destination's rows cut
//! into bands, each a view of its own (`Surface::bands_mut`: disjoint
//! slices, no `unsafe`), each band the same call on its rows. The pixels of
//! these calls depend on their own row and column only, so every byte is
//! the one thread's; band origins are multiples of 16 rows so that the
//! dither patterns see the rows they would (see `raster/bands.rs`).
//!
//! Small calls (glyphs, sprites, 64² blits) stay on the caller's thread:
//! the split is taken from [`MIN_PIXELS`] up, where two threads measured
//! faster than one (docs/PERF.md's threaded lines).

use core::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::{Error, Rect, StorageMut, Surface, SurfaceMut};

/// The least pixels a call shares out (a 512 × 512 rectangle): below it
/// the hand-over to the pool costs more than the second thread saves.
const MIN_PIXELS: u64 = 512 * 512;

/// The rows of a band start at multiples of this.
const ALIGN: u32 = 16;

std::thread_local! {
    static SPLIT_FROM: core::cell::Cell<u64> = const { core::cell::Cell::new(MIN_PIXELS) };
}

/// How many [`with_split_from`] calls are running on any thread: while
/// none is, the threshold is [`MIN_PIXELS`] without a thread-local read
/// (a glyph's call is some 600 instructions; each one counts).
static ASKED: AtomicUsize = AtomicUsize::new(0);

/// Runs `f` with large 2D calls on this thread shared out from `pixels`
/// up instead of [`MIN_PIXELS`] (0: every call), for the perf example's
/// threshold sweep and for tests of small bands.
#[doc(hidden)]
pub fn with_split_from<R>(pixels: u64, f: impl FnOnce() -> R) -> R {
    struct Restore(u64);
    impl Drop for Restore {
        fn drop(&mut self) {
            SPLIT_FROM.with(|c| c.set(self.0));
            ASKED.fetch_sub(1, Ordering::Relaxed);
        }
    }
    ASKED.fetch_add(1, Ordering::Relaxed);
    let _restore = Restore(SPLIT_FROM.with(|c| c.replace(pixels)));
    f()
}

#[inline]
fn split_from() -> u64 {
    if ASKED.load(Ordering::Relaxed) == 0 {
        MIN_PIXELS
    } else {
        SPLIT_FROM.with(|c| c.get())
    }
}

/// Whether a call writing `rect` of a `C` is shared out: checked before
/// any of its preparation for the bands, so that a small call pays two
/// comparisons and a thread-local read (the pool's size is asked last).
#[inline]
pub(crate) fn wants_split<C: StorageMut>(rect: Rect) -> bool {
    C::EXCLUSIVE && u64::from(rect.w) * u64::from(rect.h) >= split_from() && rayon::current_num_threads() > 1
}

/// Runs `f(band, rect, y0)` over bands of the rows of `dst` on the pool,
/// `band` a view whose row 0 is `dst`'s row `y0` and `rect` the band's
/// part of `rect` (the rectangle the call writes, inside `dst`) in its
/// coordinates; the bands cover every row of `dst`, so a call that clips
/// itself to the band is the whole call. `None` (nothing done) for a call
/// too small to share out, a pool of one thread, or a storage that others
/// may reach while it is borrowed; otherwise the first error of a band.
pub(crate) fn split_rows<C: StorageMut>(
    dst: &mut Surface<C>,
    rect: Rect,
    f: impl Fn(&mut SurfaceMut<'_>, Rect, u32) -> Result<(), Error> + Sync,
) -> Option<Result<(), Error>> {
    if !wants_split::<C>(rect) {
        return None;
    }
    let threads = rayon::current_num_threads() as u32;
    let (top, bottom) = (rect.y.max(0) as u32, (rect.bottom().max(0) as u32).min(dst.height()));
    // Two bands a thread, their edges on multiples of ALIGN.
    let n = 2 * threads;
    let mut edges: alloc::vec::Vec<u32> = (1..n)
        .map(|k| (top + (bottom - top) * k / n) / ALIGN * ALIGN)
        .filter(|&e| e > top && e < bottom)
        .collect();
    edges.dedup();
    edges.push(dst.height());
    let heights = edges.iter().scan(0, |prev, &e| {
        let h = e - *prev;
        *prev = e;
        Some(h)
    });
    let mut bands: alloc::vec::Vec<(u32, SurfaceMut<'_>)> = core::iter::once(0)
        .chain(edges.iter().copied())
        .zip(dst.bands_mut(heights))
        .collect();
    let level = crate::cpu::level();
    Some(bands.par_iter_mut().try_for_each(|(y0, band)| {
        let local = Rect::new(rect.x, rect.y - *y0 as i32, rect.w, rect.h);
        match local.intersect(band.bounds()) {
            // The band's call must not share itself out again.
            Some(r) => crate::cpu::with_level(level, || with_split_from(u64::MAX, || f(band, r, *y0))),
            None => Ok(()),
        }
    }))
}
