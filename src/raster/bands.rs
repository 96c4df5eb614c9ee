//! A draw on several threads: the triangles set up once each (in chunks,
//! on the pool, the next batch while the bands draw this one), binned to
//! bands of the target's rows, and each band drawn
//! by one thread into views of its own rows of every plane, split with
//! `split_at_mut` so that no two threads can reach one byte. A band draws
//! the triangles that reach it in submission order, and a span is a whole
//! row of one triangle, shaded exactly as on one thread: every pixel sees
//! the same fragments in the same order, so the planes are bit for bit
//! those of one thread (tests/suite/parallel.rs compares every byte).
//!
//! Binned, not band-scissored: a band draws only the set-ups whose box
//! reaches it (a small triangle reaches one band, two where it straddles),
//! where scissoring would have every band test every triangle of the
//! mesh; llvmpipe bins for the same reason.
//!
//! Bands of rows, not tiles: a span stays whole (a shader's per-span
//! choices, such as the automatic mode's, cannot change with the split),
//! and a band's planes are contiguous memory. The bands are handed out
//! to whichever thread is free, the costliest first, which spreads a scene
//! whose cost changes with height (a floor's far rows against its near
//! ones) evenly.

use core::cell::Cell;
use core::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use super::front::for_each_setup;
use super::setup::Setup;
use super::{draw_setup, Draw, DrawStats, Front, Ms, SpanBuffers, SpanShader, Target};
use crate::fragment::{DepthRows, SpanProgram};
use crate::{Rect, StorageMut, SurfaceMut};

/// Rows a band, unless a test asks for others: a multiple of 16, the
/// longest period in rows of the fragment stage's patterns (the 4 × 4
/// dither and the alpha-to-coverage threshold repeat every 4 rows, its
/// sample rotation every 16 at most), so that a band's own row numbers
/// give the patterns that the target's give.
const PATTERN_ROWS: u32 = 16;
const BAND_ROWS: u32 = 32;

/// The least pixels (the triangles' boxes inside the drawn rectangle) for
/// which a draw is shared out: under it, starting the threads costs more
/// than they save.
const MIN_PIXELS: u64 = 16 * 1024;

/// The most triangles a thread sets up at a time.
const SETUP_CHUNK: usize = 256;

/// The triangles set up at a time on the caller's thread before a draw
/// is shared out: the rest of the chunk in which the draw turns out to be
/// large is set up there too.
const HERE_CHUNK: usize = 32;

/// The most set-ups a draw holds back while it finds out whether it is
/// large: that many triangles are work enough to share out whatever
/// their pixels (the tunnel's first 600 set-ups reach no pixel: its
/// near rings lie behind the viewer).
const LOOK_AHEAD: usize = 1024;

/// Triangles set up before the bands draw them. Each batch hands work to
/// the threads twice (set-up, then the bands), tens of microseconds each
/// on a virtual machine, so a batch is large: 2048 gave 10 000 small
/// triangles 1.1–1.2× on two threads, 8192 1.6–1.9×, and their set-ups
/// (400–600 bytes each, some 4 MB) still fit a last-level cache.
const BATCH: usize = 8192;

std::thread_local! {
    /// Rows a band, where a test has asked for another height.
    static BAND_ROWS_ASKED: Cell<u32> = const { Cell::new(0) };
}

/// Runs `f` with draws on this thread cutting their targets into bands of
/// `rows` rows (rounded up to a multiple of 16) and sharing out every draw
/// however small, for tests of odd splits; the pixels do not change.
#[doc(hidden)]
pub fn with_band_rows<R>(rows: u32, f: impl FnOnce() -> R) -> R {
    let rows = rows.max(1).next_multiple_of(PATTERN_ROWS);
    let old = BAND_ROWS_ASKED.with(|b| b.replace(rows));
    let r = f();
    BAND_ROWS_ASKED.with(|b| b.set(old));
    r
}

/// Rows a band for `threads` threads over `height` rows: 32, or 16 where
/// that leaves fewer than eight bands a thread (the bands' costs differ,
/// and a thread with one band too many holds up the draw: modelled, 16
/// threads drew a 1024-row floor 9.5 times as fast in bands of 32 rows).
fn band_rows(threads: usize, height: u32) -> u32 {
    match BAND_ROWS_ASKED.with(Cell::get) {
        0 if (height.div_ceil(BAND_ROWS) as usize) < 8 * threads => PATTERN_ROWS,
        0 => BAND_ROWS,
        r => r,
    }
}

/// What [`profile_draws`] measured of the draws `f` made on several
/// threads, for the perf example's scaling model (docs/SCALING.md): the
/// work on the caller's thread alone, and per batch of triangles the
/// set-up time of each chunk (a task each), the binning (the caller's
/// thread) and each band's drawing time, in the order the bands are
/// handed out. Times in nanoseconds.
#[doc(hidden)]
#[derive(Clone, Debug, Default)]
pub struct DrawProfile {
    /// On the caller's thread: the triangles drawn before the bands take
    /// over, cutting the planes, starting the workers, summing up.
    pub serial_ns: u64,
    /// The batches, in order.
    pub batches: alloc::vec::Vec<BatchProfile>,
}

/// One batch of a [`DrawProfile`].
#[doc(hidden)]
#[derive(Clone, Debug, Default)]
pub struct BatchProfile {
    /// Each chunk's set-up (empty for the first batch, set up serially).
    pub setup_ns: alloc::vec::Vec<u64>,
    /// Binning the set-ups to the bands, on one thread.
    pub bin_ns: u64,
    /// Each band's drawing, in the order they are handed out.
    pub band_ns: alloc::vec::Vec<u64>,
}

static PROFILING: core::sync::atomic::AtomicBool = core::sync::atomic::AtomicBool::new(false);
static PROFILE: Mutex<Option<DrawProfile>> = Mutex::new(None);

/// Runs `f` recording what its draws on several threads spend where
/// ([`DrawProfile`]); one profile at a time in the process. Timing costs
/// two clock reads a band and a chunk while it runs, nothing otherwise.
#[doc(hidden)]
pub fn profile_draws<R>(f: impl FnOnce() -> R) -> (R, DrawProfile) {
    *profile() = Some(DrawProfile::default());
    PROFILING.store(true, Ordering::SeqCst);
    let r = f();
    PROFILING.store(false, Ordering::SeqCst);
    (r, profile().take().unwrap_or_default())
}

fn profile() -> std::sync::MutexGuard<'static, Option<DrawProfile>> {
    PROFILE.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A clock started only while profiling.
fn clock() -> Option<std::time::Instant> {
    PROFILING.load(Ordering::Relaxed).then(std::time::Instant::now)
}

fn ns(since: Option<std::time::Instant>) -> u64 {
    since.map_or(0, |t| t.elapsed().as_nanos() as u64)
}

/// Adds to the profile being recorded, if one is.
fn record(f: impl FnOnce(&mut DrawProfile)) {
    if PROFILING.load(Ordering::Relaxed) {
        if let Some(p) = profile().as_mut() {
            f(p);
        }
    }
}

/// The threads a draw may use, if more than one.
pub(super) fn threads(front: &Front<'_>) -> Option<usize> {
    let n = match front.raster.threads {
        0 => rayon::current_num_threads(),
        n => n as usize,
    };
    (n > 1 && front.bounds.is_some()).then_some(n)
}

/// The set-ups of a chunk of triangles, and what their front end counted.
/// A chunk of a batch's set-ups, what their front end counted, and the
/// set-ups binned to the bands by the task that made them (per band: its
/// work estimate and the indices of the set-ups that reach it, in order),
/// so that no thread bins a whole batch alone.
#[derive(Default)]
struct Chunk<const N: usize> {
    setups: alloc::vec::Vec<Setup<N>>,
    stats: DrawStats,
    bins: alloc::vec::Vec<(u64, alloc::vec::Vec<u32>)>,
}

impl<const N: usize> Chunk<N> {
    /// Bins the set-ups to `count` bands of `rows` rows.
    fn bin(&mut self, (bounds, ms, rows): (Rect, bool, u32), count: usize) {
        self.bins.resize_with(count, Default::default);
        for (work, bin) in &mut self.bins {
            *work = 0;
            bin.clear();
        }
        for (i, s) in self.setups.iter().enumerate() {
            if let Some((top, bottom, w)) = box_of(s, bounds, ms) {
                let (first, last) = ((top / rows) as usize, (bottom / rows) as usize);
                for (k, (work, bin)) in self.bins.iter_mut().enumerate().take(last + 1).skip(first) {
                    let (band_top, band_bottom) = (k as u32 * rows, k as u32 * rows + rows - 1);
                    let h = bottom.min(band_bottom) - top.max(band_top) + 1;
                    *work += u64::from(h) * w + TRIANGLE_PIXELS;
                    bin.push(i as u32);
                }
            }
        }
    }
}

std::thread_local! {
    /// The set-up buffers of this thread's last draw on several threads,
    /// one list a vertex-attribute count: fresh ones (a batch's set-ups
    /// are about a megabyte) cost a page fault every 4 KiB at each draw.
    static SPARE: core::cell::RefCell<alloc::vec::Vec<alloc::boxed::Box<dyn core::any::Any>>> =
        const { core::cell::RefCell::new(alloc::vec::Vec::new()) };
}

/// This thread's spare set-up buffers for `N` attributes, or none.
fn spare_chunks<const N: usize>() -> alloc::vec::Vec<Chunk<N>> {
    SPARE.with(|spare| {
        let mut spare = spare.borrow_mut();
        let found = spare.iter().position(|b| b.is::<alloc::vec::Vec<Chunk<N>>>());
        found
            .and_then(|i| spare.swap_remove(i).downcast::<alloc::vec::Vec<Chunk<N>>>().ok())
            .map_or_else(alloc::vec::Vec::new, |b| *b)
    })
}

/// Keeps `chunks` for this thread's next draw.
fn keep_chunks<const N: usize>(chunks: alloc::vec::Vec<Chunk<N>>) {
    SPARE.with(|spare| spare.borrow_mut().push(alloc::boxed::Box::new(chunks)));
}

/// Sets up triangles `range` of `draw`, a chunk of them a task, into the
/// chunks of `chunks` from `skip` on (whose buffers are kept from batch to
/// batch: fresh ones cost their pages' faults each time); the chunks in
/// use, the `skip` first among them.
fn setups<const N: usize>(
    draw: &Draw<'_, '_, N>,
    range: core::ops::Range<usize>,
    stats: &mut DrawStats,
    chunks: &mut alloc::vec::Vec<Chunk<N>>,
    (skip, per): (usize, usize),
    (geometry, count): ((Rect, bool, u32), usize),
) -> usize {
    let (mesh, f, level) = (draw.mesh, draw.front, crate::cpu::level());
    let n = skip + range.len().div_ceil(per);
    if chunks.len() < n {
        // Sized to the triangles, not the chunk: a whole chunk's set-ups
        // (about 128 KiB) would come from mmap and its page faults at
        // every draw of a few triangles.
        chunks.resize_with(n, || Chunk {
            setups: alloc::vec::Vec::with_capacity(range.len().min(per)),
            ..Chunk::default()
        });
    }
    let times: alloc::vec::Vec<AtomicU64> = (0..if PROFILING.load(Ordering::Relaxed) { n } else { 0 })
        .map(|_| AtomicU64::new(0))
        .collect();
    chunks[skip..n].par_iter_mut().enumerate().for_each(|(k, chunk)| {
        let t = clock();
        crate::cpu::with_level(level, || {
            let c = range.start + k * per;
            let tris = mesh.triangles(c..(c + per).min(range.end));
            let (out, st) = (&mut chunk.setups, &mut chunk.stats);
            out.clear();
            *st = DrawStats::default();
            let _ = for_each_setup(tris, f.raster, f.depth_res, f.bounds, f.centres, st, |s, _, _| {
                out.push(s.clone());
                Ok(())
            });
            chunk.bin(geometry, count);
        });
        if let Some(slot) = times.get(k) {
            slot.store(ns(t), Ordering::Relaxed);
        }
    });
    record(|p| {
        p.batches.push(BatchProfile {
            setup_ns: times.iter().map(|t| t.load(Ordering::Relaxed)).collect(),
            ..BatchProfile::default()
        })
    });
    for Chunk { stats: st, .. } in &chunks[skip..n] {
        stats.triangles += st.triangles;
        stats.discarded += st.discarded;
        stats.affine += st.affine;
    }
    n
}

/// The box of pixels of `setup` inside `bounds` that can hold its
/// fragments (a sample can lie a pixel past the centres' box), as rows
/// `top..=bottom` and a width.
fn box_of<const N: usize>(setup: &Setup<N>, bounds: Rect, ms: bool) -> Option<(u32, u32, u64)> {
    let [x0, y0, x1, y1] = setup.pixel_box();
    let m = i64::from(ms);
    let (left, right) = ((x0 - m).max(bounds.x as i64), (x1 + m).min(bounds.right() - 1));
    let (top, bottom) = ((y0 - m).max(bounds.y as i64), (y1 + m).min(bounds.bottom() - 1));
    (top <= bottom && left <= right).then_some((top as u32, bottom as u32, (right - left + 1) as u64))
}

/// [`Draw::run`] on `threads` threads, a batch of triangles at a time
/// (so that their set-ups are still in the cache when the bands read
/// them): see the module docs.
pub(super) fn draw<const PLAIN: bool, const N: usize, C: StorageMut, S: SpanShader<N>>(
    draw: &mut Draw<'_, '_, N>,
    target: &mut Target<'_, '_, C>,
    stats: &mut DrawStats,
    buf: &mut SpanBuffers,
    shader: &mut S,
    threads: usize,
) {
    let Some(bounds) = draw.front.bounds else {
        return;
    };
    let ms = draw.ms.is_some();
    let least = if BAND_ROWS_ASKED.with(Cell::get) == 0 {
        MIN_PIXELS
    } else {
        0
    };
    let total = draw.mesh.len();
    let serial = clock();
    let mut chunks = spare_chunks::<N>();
    if chunks.is_empty() {
        chunks.push(Chunk::default());
    }
    let pending = &mut chunks[0].setups;
    pending.clear();
    let Some(start) = draw_here_until_large::<PLAIN, N, C, S>(draw, target, stats, buf, shader, least, pending) else {
        keep_chunks(chunks);
        record(|p| p.serial_ns += ns(serial));
        return;
    };
    let mut workers = Worker::for_threads(threads, draw, target.program, buf, &*shader);
    // The planes cut into bands once for the whole draw.
    let rows = band_rows(threads, bounds.h);
    let mut bands = cut_planes(target.color, target.ds.as_deref_mut(), rows);
    // The rest of the draw as one task of the pool: called from outside
    // it, each parallel step would be handed over to the pool and waited
    // for (tens of microseconds a step on a virtual machine).
    let level = crate::cpu::level();
    let draw = &*draw;
    // Batches of equal size, none over BATCH: a small last one would hand
    // the threads a few bands' work for the cost of two hand-overs.
    let left = total - start;
    let batch = left.div_ceil(left.div_ceil(BATCH).max(1)).max(1);
    let mut work = || {
        crate::cpu::with_level(level, || {
            let geometry = (bounds, ms, rows);
            draw_batches::<PLAIN, N>(
                draw,
                &mut workers,
                &mut bands,
                &mut chunks,
                (start, batch),
                stats,
                geometry,
            );
        })
    };
    record(|p| p.serial_ns += ns(serial));
    rayon::scope(|_| work());
    let serial = clock();
    keep_chunks(chunks);
    stats.fragments += workers.iter().map(|w| w.fragments).sum::<u64>();
    let written = bands
        .iter()
        .filter_map(|b| b.plane.as_ref())
        .map(DepthRows::written)
        .sum();
    drop(bands);
    if let Some(d) = target.ds.as_deref_mut() {
        d.add_written(written);
    }
    record(|p| p.serial_ns += ns(serial));
}

/// Sets up and draws the triangles here, in order, as on one thread,
/// while the draw is small (a few small triangles pay nothing for the
/// pool). From a quarter of `least` pixels on it sets them up without
/// drawing them, into `pending`: if they reach `least` (or
/// [`LOOK_AHEAD`] triangles), they are the bands' first batch, and only
/// that first quarter was drawn on one thread; if the draw ends first,
/// they are drawn here. A mesh of [`LOOK_AHEAD`] triangles or more is
/// shared from its first triangle: its set-ups alone are work enough.
/// `None` where every triangle was drawn here, else the first triangle
/// not yet set up.
fn draw_here_until_large<const PLAIN: bool, const N: usize, C: StorageMut, S: SpanShader<N>>(
    draw: &mut Draw<'_, '_, N>,
    target: &mut Target<'_, '_, C>,
    stats: &mut DrawStats,
    buf: &mut SpanBuffers,
    shader: &mut S,
    least: u64,
    pending: &mut alloc::vec::Vec<Setup<N>>,
) -> Option<usize> {
    let (f, total, ms) = (draw.front, draw.mesh.len(), draw.ms.is_some());
    let bounds = f.bounds?;
    // Whether the shader can run on other threads, asked when first needed.
    let mut forks: Option<bool> = None;
    if total >= LOOK_AHEAD && *forks.get_or_insert_with(|| shader.fork().is_some()) {
        return Some(0);
    }
    let (mut start, mut pixels, mut shared) = (0, 0u64, false);
    while start < total && !shared {
        let end = (start + HERE_CHUNK).min(total);
        let ms_state = &mut draw.ms;
        let _ = for_each_setup(
            draw.mesh.triangles(start..end),
            f.raster,
            f.depth_res,
            f.bounds,
            f.centres,
            stats,
            |s, _, stats| {
                pixels += box_of(s, bounds, ms).map_or(0, |(t, b, w)| u64::from(b - t + 1) * w);
                let ahead = !pending.is_empty()
                    || (pixels >= least / 4 && *forks.get_or_insert_with(|| shader.fork().is_some()));
                if ahead {
                    pending.push(s.clone());
                    shared |= pixels >= least || pending.len() >= LOOK_AHEAD;
                } else {
                    stats.fragments += draw_setup::<PLAIN, N, C, S>(target, buf, s, bounds, shader, ms_state);
                }
                Ok(())
            },
        );
        start = end;
    }
    if shared {
        return Some(start);
    }
    for s in pending.drain(..) {
        stats.fragments += draw_setup::<PLAIN, N, C, S>(target, buf, &s, bounds, shader, &mut draw.ms);
    }
    None
}

/// The batches of a draw from triangle `start` on, `batch` at a time:
/// the set-ups already in `chunks[..1]` and a batch more first, then each
/// batch's bands drawn while the next is set up (into the other set of
/// buffers): one hand-over a batch, not two.
fn draw_batches<const PLAIN: bool, const N: usize>(
    draw: &Draw<'_, '_, N>,
    workers: &mut [Worker<'_, N>],
    bands: &mut [BandPlanes<'_>],
    chunks: &mut alloc::vec::Vec<Chunk<N>>,
    (mut start, batch): (usize, usize),
    stats: &mut DrawStats,
    geometry: (Rect, bool, u32),
) {
    let total = draw.mesh.len();
    // Four chunks a thread at least, so that no thread waits long for
    // the last chunk (modelled at 16 threads: 22 chunks of 256 left the
    // tunnel's set-up at 0.7 of linear).
    let per = batch.div_ceil(4 * workers.len().max(1)).clamp(32, SETUP_CHUNK);
    // The first batch: the set-ups left from above, and a batch more.
    let count = bands.len();
    chunks[0].bin(geometry, count);
    let mut n = 1;
    if start < total {
        let end = (start + batch).min(total);
        n = setups(draw, start..end, stats, chunks, (1, per), (geometry, count));
        start = end;
    } else {
        record(|p| p.batches.push(BatchProfile::default()));
    }
    // Each batch's bands drawn while the next batch is set up (into
    // the other set of buffers): one hand-over a batch, not two.
    let mut next = spare_chunks::<N>();
    for k in 0.. {
        if start >= total {
            draw_batch::<PLAIN, N>(workers, bands, &chunks[..n], geometry, k);
            break;
        }
        let end = (start + batch).min(total);
        let (_, m) = rayon::join(
            || draw_batch::<PLAIN, N>(workers, bands, &chunks[..n], geometry, k),
            || setups(draw, start..end, stats, &mut next, (0, per), (geometry, count)),
        );
        (start, n) = (end, m);
        core::mem::swap(chunks, &mut next);
    }
    keep_chunks(next);
}

/// The colour plane and the depth and stencil rows (if any) cut into
/// bands of `rows` rows, the last taking what is left.
fn cut_planes<'c, C: StorageMut>(
    color: &'c mut crate::Surface<C>,
    ds: Option<&'c mut DepthRows<'_>>,
    rows: u32,
) -> alloc::vec::Vec<BandPlanes<'c>> {
    let count = color.height().div_ceil(rows) as usize;
    let mut planes: alloc::vec::Vec<Option<DepthRows<'c>>> = match ds {
        Some(d) => d
            .bands(core::iter::repeat_n(rows, count))
            .into_iter()
            .map(Some)
            .collect(),
        None => alloc::vec::Vec::new(),
    };
    planes.resize_with(count, || None);
    color
        .bands_mut(core::iter::repeat(rows))
        .into_iter()
        .zip(planes)
        .enumerate()
        .map(|(k, (color, plane))| BandPlanes {
            y0: k as u32 * rows,
            color,
            plane,
        })
        .collect()
}

/// One band of each plane, whose row 0 is the target's row `y0`.
struct BandPlanes<'c> {
    y0: u32,
    color: SurfaceMut<'c>,
    plane: Option<DepthRows<'c>>,
}

/// A band and the set-ups of a batch that reach it, in order.
struct Band<'b, 'c, 's, const N: usize> {
    planes: &'b mut BandPlanes<'c>,
    /// Per chunk, its set-ups and the indices of those reaching the band.
    parts: alloc::vec::Vec<(&'s [Setup<N>], &'s [u32])>,
}

/// The cost of a triangle to a band it reaches beyond its pixels (its
/// edge set-up and the rows it is walked on), in pixels, for ordering the
/// bands by their work.
const TRIANGLE_PIXELS: u64 = 16;

/// One batch of set-ups binned to the bands and drawn by `workers`. The
/// bands are handed out one at a time, the costliest first, to whichever
/// worker is free (a band under a lock that only the worker who claims it
/// takes): a fixed share per thread left one thread idle while the other
/// drew the last of a batch's few bands.
fn draw_batch<const PLAIN: bool, const N: usize>(
    workers: &mut [Worker<'_, N>],
    bands: &mut [BandPlanes<'_>],
    setups: &[Chunk<N>],
    (bounds, _, rows): (Rect, bool, u32),
    batch: usize,
) {
    let binning = clock();
    // Each band's parts, chunk by chunk: the set-ups in submission order.
    let mut parts: alloc::vec::Vec<(u64, alloc::vec::Vec<_>)> = (0..bands.len())
        .map(|_| (0, alloc::vec::Vec::with_capacity(setups.len())))
        .collect();
    for chunk in setups {
        for ((work, part), (w, bin)) in parts.iter_mut().zip(&chunk.bins) {
            if !bin.is_empty() {
                *work += w;
                part.push((&chunk.setups[..], &bin[..]));
            }
        }
    }
    let mut reached: alloc::vec::Vec<(u64, Mutex<Band<'_, '_, '_, N>>)> = bands
        .iter_mut()
        .zip(parts)
        .filter(|(_, (_, part))| !part.is_empty())
        .map(|(planes, (work, parts))| (work, Mutex::new(Band { planes, parts })))
        .collect();
    reached.sort_by_key(|&(work, _)| core::cmp::Reverse(work));
    let next = AtomicUsize::new(0);
    let profiling = PROFILING.load(Ordering::Relaxed);
    let times: alloc::vec::Vec<AtomicU64> = (0..if profiling { reached.len() } else { 0 })
        .map(|_| AtomicU64::new(0))
        .collect();
    let bin_ns = ns(binning);
    workers.par_iter_mut().for_each(|w| loop {
        let k = next.fetch_add(1, Ordering::Relaxed);
        let Some((_, band)) = reached.get(k) else {
            break;
        };
        let t = clock();
        // Each band is claimed once, so its lock is never contended.
        let mut band = band.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        w.run::<PLAIN>(&mut band, bounds, rows);
        if let Some(slot) = times.get(k) {
            slot.store(ns(t), Ordering::Relaxed);
        }
    });
    record(|p| {
        if let Some(b) = p.batches.get_mut(batch) {
            b.bin_ns = bin_ns;
            b.band_ns = times.iter().map(|t| t.load(Ordering::Relaxed)).collect();
        }
    });
}

/// What one thread draws with. Aligned past a cache line pair, as its
/// span buffers and counters change at every span: two threads' workers
/// sharing a line made two threads slower than one on small triangles.
#[repr(align(128))]
struct Worker<'a, const N: usize> {
    shader: alloc::boxed::Box<dyn SpanShader<N> + Send + 'a>,
    program: SpanProgram,
    buf: SpanBuffers,
    ms: Option<Ms<'a>>,
    fragments: u64,
}

impl<'a, const N: usize> Worker<'a, N> {
    /// One worker a thread, each with its own fork of the shader (a
    /// shader that cannot fork gives none: the draw then stays here) and
    /// its own copy of the program and span buffers.
    fn for_threads<S: SpanShader<N>>(
        threads: usize,
        draw: &Draw<'_, 'a, N>,
        program: &SpanProgram,
        buf: &SpanBuffers,
        shader: &'a S,
    ) -> alloc::vec::Vec<Self> {
        (0..threads)
            .filter_map(|_| shader.fork())
            .map(|shader| Worker {
                shader,
                program: program.clone(),
                buf: buf.fresh(),
                ms: draw.ms.as_ref().map(|m| Ms {
                    pos: m.pos,
                    masks: alloc::vec::Vec::new(),
                }),
                fragments: 0,
            })
            .collect()
    }

    fn run<const PLAIN: bool>(&mut self, band: &mut Band<'_, '_, '_, N>, bounds: Rect, rows: u32) {
        let p = &mut *band.planes;
        let top = Rect::new(bounds.x, p.y0 as i32, bounds.w, rows);
        let Some(rect) = top.intersect(bounds) else {
            return;
        };
        let mut target = Target::new(&mut p.color, p.plane.as_mut(), &self.program, p.y0);
        let setups = band
            .parts
            .iter()
            .flat_map(|&(setups, bin)| bin.iter().map(move |&i| &setups[i as usize]));
        for s in setups {
            self.fragments +=
                draw_setup::<PLAIN, N, _, _>(&mut target, &mut self.buf, s, rect, &mut *self.shader, &mut self.ms);
        }
    }
}
