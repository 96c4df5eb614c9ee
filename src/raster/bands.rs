//! A draw on several threads: the triangles set up once each (in chunks,
//! on the pool), binned to bands of the target's rows, and each band drawn
//! by one thread into views of its own rows of every plane, split with
//! `split_at_mut` so that no two threads can reach one byte. A band draws
//! the triangles that reach it in submission order, and a span is a whole
//! row of one triangle, shaded exactly as on one thread: every pixel sees
//! the same fragments in the same order, so the planes are bit for bit
//! those of one thread (tests/suite/parallel.rs compares every byte).
//!
//! Bands of rows, not tiles: a span stays whole (a shader's per-span
//! choices, such as the automatic mode's, cannot change with the split),
//! and a band's planes are contiguous memory. The bands are interleaved
//! among the threads (band k to thread k mod n), which spreads a scene
//! whose cost changes with height (a floor's far rows against its near
//! ones) evenly.

use core::cell::Cell;

use rayon::prelude::*;

use super::setup::Setup;
use super::{draw_setup, for_each_setup, Draw, DrawStats, Front, Ms, SpanBuffers, SpanShader, Target};
use crate::fragment::{DepthRows, SpanProgram};
use crate::{Rect, StorageMut, SurfaceMut};

/// Rows a band, unless a test asks for others: a multiple of 16, the
/// longest period in rows of the fragment stage's patterns (the 4 × 4
/// dither and the alpha-to-coverage threshold repeat every 4 rows, its
/// sample rotation every 16 at most), so that a band's own row numbers
/// give the patterns that the target's give.
const PATTERN_ROWS: u32 = 16;
const BAND_ROWS: u32 = PATTERN_ROWS;

/// The least pixels (the triangles' boxes inside the drawn rectangle) for
/// which a draw is shared out: under it, starting the threads costs more
/// than they save.
const MIN_PIXELS: u64 = 32 * 1024;

/// Triangles a thread sets up at a time.
const SETUP_CHUNK: usize = 256;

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

fn band_rows() -> u32 {
    match BAND_ROWS_ASKED.with(Cell::get) {
        0 => BAND_ROWS,
        r => r,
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

/// Sets up every triangle of `draw`, a chunk of them a task, in order.
fn setups<const N: usize>(draw: &Draw<'_, '_, N>, stats: &mut DrawStats) -> alloc::vec::Vec<Setup<N>> {
    let (mesh, f) = (draw.mesh, draw.front);
    let chunks: alloc::vec::Vec<_> = (0..mesh.len().div_ceil(SETUP_CHUNK))
        .into_par_iter()
        .map(|c| {
            let tris = mesh.triangles(c * SETUP_CHUNK..((c + 1) * SETUP_CHUNK).min(mesh.len()));
            let (mut out, mut st) = (alloc::vec::Vec::new(), DrawStats::default());
            let _ = for_each_setup(tris, f.raster, f.depth_res, f.bounds, f.centres, &mut st, |s, _, _| {
                out.push(s.clone());
                Ok(())
            });
            (out, st)
        })
        .collect();
    let mut all = alloc::vec::Vec::with_capacity(chunks.iter().map(|c| c.0.len()).sum());
    for (part, st) in chunks {
        stats.triangles += st.triangles;
        stats.discarded += st.discarded;
        stats.affine += st.affine;
        all.extend(part);
    }
    all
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

/// [`Draw::run`] on `threads` threads: see the module docs.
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
    let setups = setups(draw, stats);
    let pixels: u64 = setups
        .iter()
        .filter_map(|s| box_of(s, bounds, ms))
        .map(|(t, b, w)| u64::from(b - t + 1) * w)
        .sum();
    let least = if BAND_ROWS_ASKED.with(Cell::get) == 0 {
        MIN_PIXELS
    } else {
        0
    };
    let forks = if pixels >= least && shader.fork().is_some() {
        (0..threads).filter_map(|_| shader.fork()).collect()
    } else {
        // Too little work, or a shader for one thread: here, in order.
        for s in &setups {
            stats.fragments += draw_setup::<PLAIN, N, C, S>(target, buf, s, bounds, shader, &mut draw.ms);
        }
        return;
    };
    let rows = band_rows();
    let count = target.color.height().div_ceil(rows) as usize;
    let mut bins = alloc::vec![alloc::vec::Vec::<u32>::new(); count];
    for (i, s) in setups.iter().enumerate() {
        if let Some((top, bottom, _)) = box_of(s, bounds, ms) {
            for bin in &mut bins[(top / rows) as usize..=((bottom / rows) as usize).min(count - 1)] {
                bin.push(i as u32);
            }
        }
    }
    let Target { color, ds, program, .. } = target;
    let colors = color.bands_mut(core::iter::repeat(rows));
    let mut planes: alloc::vec::Vec<Option<DepthRows<'_>>> = match ds.as_deref_mut() {
        Some(d) => d
            .bands(core::iter::repeat_n(rows, count))
            .into_iter()
            .map(Some)
            .collect(),
        None => (0..count).map(|_| None).collect(),
    };
    planes.resize_with(count, || None);
    let forks: alloc::vec::Vec<_> = forks;
    let mut workers: alloc::vec::Vec<Worker<'_, '_, N>> = forks
        .into_iter()
        .map(|shader| Worker {
            shader,
            program: (*program).clone(),
            buf: buf.fresh(),
            ms: draw.ms.as_ref().map(|m| Ms {
                pos: m.pos,
                masks: alloc::vec::Vec::new(),
            }),
            bands: alloc::vec::Vec::new(),
            fragments: 0,
        })
        .collect();
    let mut next = 0;
    for (k, (color, plane)) in colors.into_iter().zip(planes).enumerate() {
        if !bins[k].is_empty() {
            let n = workers.len();
            workers[next % n].bands.push(Band {
                y0: k as u32 * rows,
                bin: core::mem::take(&mut bins[k]),
                color,
                plane,
            });
            next += 1;
        }
    }
    workers
        .par_iter_mut()
        .for_each(|w| w.run::<PLAIN>(&setups, bounds, rows));
    let mut written = 0;
    for w in &workers {
        stats.fragments += w.fragments;
        written += w
            .bands
            .iter()
            .filter_map(|b| b.plane.as_ref())
            .map(DepthRows::written)
            .sum::<u32>();
    }
    drop(workers);
    if let Some(d) = ds.as_deref_mut() {
        d.add_written(written);
    }
}

/// One band of rows and the triangles that reach it, in order.
struct Band<'c, 'p> {
    y0: u32,
    bin: alloc::vec::Vec<u32>,
    color: SurfaceMut<'c>,
    plane: Option<DepthRows<'p>>,
}

/// What one thread draws with, and its bands.
struct Worker<'a, 'c, const N: usize> {
    shader: alloc::boxed::Box<dyn SpanShader<N> + Send + 'a>,
    program: SpanProgram,
    buf: SpanBuffers,
    ms: Option<Ms<'a>>,
    bands: alloc::vec::Vec<Band<'c, 'c>>,
    fragments: u64,
}

impl<const N: usize> Worker<'_, '_, N> {
    fn run<const PLAIN: bool>(&mut self, setups: &[Setup<N>], bounds: Rect, rows: u32) {
        for band in &mut self.bands {
            let top = Rect::new(bounds.x, band.y0 as i32, bounds.w, rows);
            let Some(rect) = top.intersect(bounds) else {
                continue;
            };
            let layout = self.program.row_layout(&band.color);
            let mut target = Target {
                color: &mut band.color,
                ds: band.plane.as_mut(),
                program: &self.program,
                layout,
                y0: band.y0,
            };
            for &i in &band.bin {
                let s = &setups[i as usize];
                self.fragments +=
                    draw_setup::<PLAIN, N, _, _>(&mut target, &mut self.buf, s, rect, &mut *self.shader, &mut self.ms);
            }
        }
    }
}
