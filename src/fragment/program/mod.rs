//! The fragment stage compiled once per draw.
//!
//! [`SpanProgram::new`] looks at the [`FragmentState`], the colour format
//! and the depth/stencil plane *once* and picks one monomorphised span
//! loop per stage:
//!
//! 1. **coverage** (and the scissor, already cut from the row): a live
//!    mask per fragment, and the **alpha test** (`super::alpha`) on it;
//! 2. **tests** ([`tests`]): stencil test and ops through 256-entry tables
//!    built from the state, depth test specialised for the depth format,
//!    the compare function and the write flag (a read-only test never
//!    stores a depth word);
//! 3. **fog** ([`fog_span`]);
//! 4. **colour** ([`color_span`]): unpack the stored pixel, blend or logic
//!    op, dither and pack, colour mask, store, specialised for the pixel
//!    format (through the same [`Format`] conversions the blit core uses)
//!    and the colour operation; source-over on byte-order RGBA has a
//!    vectorised loop ([`src_over_rgba`]).
//!
//! A span then runs through the chosen loops in chunks of [`CHUNK`]
//! fragments; the loops carry no per-pixel decisions about the state.
//! `process_fragment` in `mod.rs` is the reference, one fragment at a time:
//! indexed targets use it, and [`super::draw_span_reference`] forces it so
//! that tests can compare the two (tests/suite/fragment_program.rs).
//!
//! Files: compiling and running here; the stages' loops in
//! `tests_stage.rs` and `colour.rs` (each with its AVX2 twins, picked
//! through `twin.rs`); the reference path in `reference.rs`.
//!
//! A new stage is added inside `fragment` and nowhere else, as the alpha
//! test was: its state (a field of [`FragmentState`]) and its rule and
//! loop in a file of its own (`alpha.rs`); one line calling the rule in
//! `process_fragment` (the reference, which both reference paths call);
//! in [`SpanProgram::with_samples`] what the loop needs (its table),
//! and a call in order in `stages` (the one place the chunk loop and the
//! multisampled loop run the stages); and its "off" in
//! [`no_stage_but_colour`] (and in [`SpanProgram::reads_depth`] if it
//! reads depths). The rasterizer asks the program what it reads and
//! needs no change.

#[macro_use]
mod twin;
mod colour;
#[cfg(rasterops_sse2)]
mod sse2;
use colour::pick_color;
pub(crate) use colour::{solid_over, SolidRows};
use tests_stage::{pick_tests, Face, NO_FACE};
use twin::has_avx2;
mod reference;
mod tests_stage;

use alloc::boxed::Box;

use super::depth::DepthRows;
use super::{BlendState, ColorOp, DepthFormat, DepthStencil, FragmentState, Span};
use crate::{Format, Rect, Rop, StorageMut, Surface};

/// Fragments per pass through the stages (the scratch arrays live on the
/// stack).
pub(crate) const CHUNK: usize = 256;

/// A fragment's fate in the live mask: all ones alive, zero dead.
const LIVE: u32 = u32::MAX;

/// The tests stage: updates the plane's words (and separate stencil bytes)
/// and clears the live mask of each fragment that fails; returns how many
/// stay live.
///
/// Unsafe to call only because it may be compiled for AVX2: the program
/// picks such a loop only after detecting AVX2 on the CPU.
type TestFn = unsafe fn(words: &mut [u32], stencil: &mut [u8], z: &[f32], live: &mut [u32], face: &Face) -> usize;

/// The colour stage over one row piece: `dst` holds the pixels, `src` the
/// fragment colours, `live` which fragments write (`None`: all).
/// Unsafe to call for the reason [`TestFn`] is.
type ColorFn = unsafe fn(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, x0: u32, y: u32, ctx: &ColorCtx);

/// What the colour loops read from the state.
#[derive(Clone)]
pub(crate) struct ColorCtx {
    blend: BlendState,
    rop: Rop,
    /// The colour write mask as raw bits of the format.
    raw_mask: u32,
}

/// Where a surface's rows lie in its bytes (see
/// [`SpanProgram::row_layout`]).
#[derive(Clone, Copy)]
pub(crate) struct RowLayout {
    stride: usize,
    bpp: usize,
}

/// A [`FragmentState`] compiled for one colour format and one plane (a
/// clone has working arrays of its own, for another thread).
#[derive(Clone)]
pub(crate) struct SpanProgram {
    state: FragmentState,
    format: Format,
    /// The plane format and stencil the tests were chosen for.
    plane: Option<(DepthFormat, bool)>,
    tests: Option<TestFn>,
    /// Front and back stencil faces.
    faces: Option<Box<[Face; 2]>>,
    /// `None`: nothing to write (colour mask all off).
    color: Option<ColorFn>,
    ctx: ColorCtx,
    /// The alpha test's verdict per alpha ([`super::AlphaTest::table`]).
    alpha: Option<Box<[u32; 256]>>,
    /// Whether the tests read fragment depths, fog reads them, or neither.
    needs_depth: bool,
    /// Whether the depth test is on (a state's test, and a plane with
    /// depth): without it nothing reads or writes a fragment's depth.
    depth_test: bool,
    /// Per-fragment reference path instead (indexed targets, or forced).
    reference: bool,
    /// Neither tests nor fog, and a colour stage: a span whose fragments
    /// all live is one call of the colour loop.
    colour_only: bool,
    /// The stages' working arrays, allocated once per program rather than
    /// initialised on the stack for every span.
    scratch: core::cell::RefCell<Box<Scratch>>,
}

/// `live.len()` fragments that lie side by side in the colour row and in
/// the plane, for stages 2 to 4.
struct Chunk<'a, F> {
    /// The first fragment's column `x` and row `y`, and its index in the
    /// plane.
    at: (u32, u32, usize),
    colors: &'a [[u8; 4]],
    /// Writes the fogged colours of `colors` into its argument; run only
    /// if a fragment survives the tests.
    fog: Option<F>,
    z: &'a [f32],
    live: &'a mut [u32],
    /// Whether every fragment lives (before the tests).
    all_live: bool,
    face: &'a Face,
}

/// Live masks, depths and colours of one chunk.
#[derive(Clone)]
struct Scratch {
    live: [u32; CHUNK],
    z: [f32; CHUNK],
    src: [[u8; 4]; CHUNK],
    fogged: [[u8; 4]; CHUNK],
}

impl SpanProgram {
    /// Compiles `state` for colour `format` and the plane `ds` (its format
    /// and stencil; the plane itself is passed to [`SpanProgram::run`]).
    pub(crate) fn new(format: Format, ds: Option<&DepthStencil>, state: &FragmentState, reference: bool) -> Self {
        Self::with_samples(format, ds, state, 1, reference)
    }

    /// As [`SpanProgram::new`] for a target of `samples` per pixel (see
    /// [`SpanProgram::run_ms`]).
    pub(crate) fn with_samples(
        format: Format,
        ds: Option<&DepthStencil>,
        state: &FragmentState,
        samples: u32,
        reference: bool,
    ) -> Self {
        let plane = ds.map(|d| (d.format(), d.has_stencil()));
        let stencil_on = state.stencil.is_some() && plane.is_some_and(|p| p.1);
        let depth = state.depth.filter(|_| plane.is_some_and(|p| p.0.has_depth()));
        let avx2 = has_avx2();
        let tests = plane.and_then(|(df, _)| pick_tests(df, depth, stencil_on, avx2));
        let faces = stencil_on
            .then(|| {
                state
                    .stencil
                    .map(|s| Box::new([Face::new(&s.front), Face::new(&s.back)]))
            })
            .flatten();
        // The loops walk samples side by side in the colour row and the
        // plane; a plane of another sample count takes the reference path.
        let reference = reference
            || format.is_indexed()
            || format.bytes_per_pixel().is_none()
            || ds.is_some_and(|d| d.samples() != samples);
        let color = if state.color_mask == [false; 4] || reference {
            None
        } else {
            pick_color(format, state, avx2)
        };
        SpanProgram {
            state: *state,
            format,
            plane,
            tests,
            faces,
            color,
            alpha: state.alpha_test.map(|t| Box::new(t.table())),
            ctx: ColorCtx {
                blend: match state.color {
                    ColorOp::Blend(b) => b,
                    _ => BlendState::premultiplied_over(),
                },
                rop: match state.color {
                    ColorOp::Logic(r) => r,
                    _ => Rop::COPY,
                },
                raw_mask: super::color_mask_bits(format, state.color_mask),
            },
            needs_depth: tests.is_some() && depth.is_some() || state.fog.is_some(),
            depth_test: depth.is_some(),
            colour_only: tests.is_none() && no_stage_but_colour(state) && color.is_some() && !reference,
            reference,
            scratch: core::cell::RefCell::new(Box::new(Scratch {
                live: [LIVE; CHUNK],
                z: [0.0; CHUNK],
                src: [[0; 4]; CHUNK],
                fogged: [[0; 4]; CHUNK],
            })),
        }
    }

    /// Runs the fragments of `span` that lie inside the scissor and the
    /// surface into `color` and `ds`, which must be in the format and
    /// plane the program was built for.
    #[inline(always)]
    pub(crate) fn run<C: StorageMut>(&self, color: &mut Surface<C>, ds: Option<&mut DepthRows<'_>>, span: &Span<'_>) {
        debug_assert_eq!(color.format(), self.format);
        debug_assert_eq!(ds.as_deref().map(|d| (d.format(), d.has_stencil())), self.plane);
        if let Some(row) = super::span_row(span, &self.state, color.bounds()) {
            self.run_row(color, ds, span, row);
        }
    }

    /// [`SpanProgram::run`] of a span its caller has cut to the scissor
    /// and the target already (the rasterizer's are): `row` is its
    /// pixels, as `span_row` would give them.
    #[inline(always)]
    pub(crate) fn run_row<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        ds: Option<&mut DepthRows<'_>>,
        span: &Span<'_>,
        row: Rect,
    ) {
        // (Its coordinates are the target's: a band of rows drawn by one
        // thread is a target of its own, the scissor already applied.)
        debug_assert_eq!(row.intersect(color.bounds()), Some(row));
        if self.colour_only && span.coverage.is_none() && row.w as usize <= CHUNK {
            self.run_colour_only(color, span, row)
        } else if self.reference {
            self.run_reference(color, ds, span, row)
        } else {
            self.run_stages(color, ds, span, row)
        }
    }

    /// [`SpanProgram::run`] through the stages, a chunk at a time.
    fn run_stages<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        mut ds: Option<&mut DepthRows<'_>>,
        span: &Span<'_>,
        row: Rect,
    ) {
        let y = row.y as u32;
        let face = self.face(span.front_facing);
        let mut scratch = self.scratch.borrow_mut();
        let Scratch { live, z, fogged, .. } = &mut **scratch;
        let mut x = row.x as u32;
        let end = row.right() as u32;
        while x < end {
            let n = ((end - x) as usize).min(CHUNK);
            let i0 = (x as i64 - span.x as i64) as usize;
            // 1. Coverage: bit 0 says whether the fragment exists.
            let mut all_live = true;
            if let Some(cov) = span.coverage {
                for (k, l) in live[..n].iter_mut().enumerate() {
                    *l = match cov.get(i0 + k) {
                        Some(&m) if m & 1 == 0 => 0,
                        _ => LIVE,
                    };
                }
                all_live = live[..n].iter().all(|&l| l != 0);
            } else if self.tests.is_some() {
                // Only the tests read an all-live mask (the colour stage is
                // told that every fragment lives).
                live[..n].fill(LIVE);
            }
            // Depths (missing ones read 0, as in the reference).
            let z = if self.needs_depth {
                fill_or_zero(&mut z[..n], span.depth, i0)
            } else {
                &z[..n]
            };
            let ds_start = ds.as_deref().map_or(0, |d| d.index(x, y, 0));
            let colors = &span.color[i0..i0 + n];
            let fog =
                self.state.fog.as_ref().map(|fog| {
                    move |out: &mut [[u8; 4]]| fog_span(fog, colors, z, span.fog_coord.map(|d| (d, i0)), out)
                });
            let chunk = Chunk {
                at: (x, y, ds_start),
                colors,
                fog,
                z,
                live: &mut live[..n],
                all_live,
                face,
            };
            self.stages(color, ds.as_deref_mut(), chunk, fogged);
            x += n as u32;
        }
    }

    /// Stages 2 to 4 over one [`Chunk`]; `fogged` holds the fogged
    /// colours where there is fog.
    fn stages<C: StorageMut, F: FnOnce(&mut [[u8; 4]])>(
        &self,
        color: &mut Surface<C>,
        ds: Option<&mut DepthRows<'_>>,
        chunk: Chunk<'_, F>,
        fogged: &mut [[u8; 4]; CHUNK],
    ) {
        let Chunk {
            at: (x, y, ds_start),
            colors,
            fog,
            z,
            live,
            mut all_live,
            face,
        } = chunk;
        let n = live.len();
        // 1b. The alpha test, before the stencil and depth tests see the
        // fragments.
        if let Some(table) = &self.alpha {
            let count = super::alpha::alpha_span(table, colors, live, all_live);
            all_live = count == n;
            if count == 0 {
                return;
            }
        }
        // 2. Stencil and depth tests.
        if let (Some(test), Some(ds)) = (self.tests, ds) {
            let start = ds_start - ds.index(0, y, 0);
            let (words, stencil) = ds.row_mut(y);
            let words = words.get_mut(start..start + n).unwrap_or(&mut []);
            let stencil = stencil.get_mut(start..start + n).unwrap_or(&mut []);
            // SAFETY: `test` is a baseline loop or an AVX2 twin that `new`
            // picked only on a CPU with AVX2.
            let count = unsafe { test(words, stencil, z, live, face) };
            all_live = count == n;
            if count == 0 {
                return;
            }
        }
        // 3. Fog, 4. colour.
        let Some(write) = self.color else {
            return;
        };
        let src = match fog {
            Some(fog) => {
                fog(&mut fogged[..n]);
                &fogged[..n]
            }
            None => colors,
        };
        if let Some(dst) = self.pixels(color, x, y, n) {
            // SAFETY: as for `test`.
            unsafe { write(dst, src, (!all_live).then_some(live), x, y, &self.ctx) };
        }
    }

    /// [`SpanProgram::run`] of a short span that every fragment of which
    /// lives, for a program with no tests and no fog: the colour stage
    /// alone, straight from the span's colours (a small triangle's spans
    /// are a few pixels, where the chunk loop's setup would cost more
    /// than the pixels).
    #[inline(always)]
    fn run_colour_only<C: StorageMut>(&self, color: &mut Surface<C>, span: &Span<'_>, row: Rect) {
        let (x, y, n) = (row.x as u32, row.y as u32, row.w as usize);
        let i0 = (row.x as i64 - span.x as i64) as usize;
        if let Some(src) = span.color.get(i0..i0 + n) {
            self.write_colours(color, x, y, src);
        }
    }

    /// Whether the program reads a distance for fog (a fog coordinate, or
    /// else the depth).
    pub(crate) fn reads_fog_distance(&self) -> bool {
        self.state.fog.is_some()
    }

    /// Whether the program reads fragment depths: for the depth test, or
    /// for fog where no fog distance is given (`fog_distances`).
    pub(crate) fn reads_depth(&self, fog_distances: bool) -> bool {
        self.depth_test || self.state.fog.is_some() && !fog_distances
    }

    /// Whether a row whose fragments all live is the colour stage alone
    /// ([`SpanProgram::write_colours`]): no tests, no fog.
    pub(crate) fn colour_only(&self) -> bool {
        self.colour_only
    }

    /// The program of a [`SpanProgram::colour_only`] one for `colors` at
    /// pixels `x..` of row `y`, every fragment live, inside the target
    /// and the scissor, at most [`CHUNK`] of them (longer rows write
    /// nothing): the colour stage alone, without a [`Span`].
    #[inline(always)]
    pub(crate) fn write_colours<C: StorageMut>(&self, color: &mut Surface<C>, x: u32, y: u32, colors: &[[u8; 4]]) {
        if let Some(dst) = self.pixels(color, x, y, colors.len()) {
            self.write_colours_into(dst, x, y, colors);
        }
    }

    /// [`SpanProgram::write_colours`] into `dst`, the bytes of those
    /// pixels (for a caller that finds them itself).
    #[inline(always)]
    pub(crate) fn write_colours_into(&self, dst: &mut [u8], x: u32, y: u32, colors: &[[u8; 4]]) {
        let Some(write) = self.color else {
            return;
        };
        if colors.len() > CHUNK {
            return;
        }
        // SAFETY: as in `stages`; `n` is at most `CHUNK`, as there.
        unsafe { write(dst, colors, None, x, y, &self.ctx) };
    }

    /// Where the rows of `color` lie in its bytes, for
    /// [`SpanProgram::write_plain_row`] (found once per draw).
    pub(crate) fn row_layout<C: StorageMut>(&self, color: &Surface<C>) -> RowLayout {
        RowLayout {
            stride: color.stride(),
            bpp: color.format().bytes_per_pixel().unwrap_or(4),
        }
    }

    /// [`SpanProgram::write_colours`] with the row's bytes found through
    /// `at` (`color`'s [`SpanProgram::row_layout`]), for a caller that
    /// writes many short rows: pixels outside the storage write nothing.
    #[inline(always)]
    pub(crate) fn write_plain_row<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        at: RowLayout,
        x: u32,
        y: u32,
        colors: &[[u8; 4]],
    ) {
        let (n, start) = (colors.len(), y as usize * at.stride + x as usize * at.bpp);
        if let Some(dst) = color.bytes_mut().get_mut(start..start + n * at.bpp) {
            self.write_colours_into(dst, x, y, colors);
        }
    }

    /// The bytes of pixels `x..x + n` of row `y` of `color` (`None`
    /// outside it), for the colour stage.
    #[inline(always)]
    fn pixels<'c, C: StorageMut>(&self, color: &'c mut Surface<C>, x: u32, y: u32, n: usize) -> Option<&'c mut [u8]> {
        let bpp = self.format.bytes_per_pixel().unwrap_or(4);
        let x = x as usize;
        color.row_mut(y).and_then(|line| line.get_mut(x * bpp..(x + n) * bpp))
    }

    /// Runs `span` (cut to the scissor and the target) into a multisampled
    /// target: `color` holds
    /// `samples` colours per pixel side by side (sample `s` of pixel `x`
    /// at column `x·samples + s`) and `ds` as many values, in the same
    /// order. Each pixel's colour is computed once (fog included) and
    /// stands for a fragment at each sample its coverage enables, whose
    /// depth is the pixel's plus the depth slope times the sample's offset
    /// from the centre. So the samples of a row are one longer row of
    /// fragments, and the same stages run over it.
    pub(crate) fn run_ms<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        ds: Option<&mut DepthRows<'_>>,
        span: &Span<'_>,
        pos: &[(f32, f32)],
    ) {
        let samples = pos.len().max(1);
        // The pixels: `samples` columns of the colour surface each.
        let pixels = Rect::from_size(color.width() / samples as u32, color.height());
        if let Some(row) = super::span_row(span, &self.state, pixels) {
            self.run_ms_row(color, ds, span, row, pos);
        }
    }

    /// [`SpanProgram::run_ms`] of a span its caller has cut to the
    /// scissor and the target already, as [`SpanProgram::run_row`].
    pub(crate) fn run_ms_row<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        mut ds: Option<&mut DepthRows<'_>>,
        span: &Span<'_>,
        row: Rect,
        pos: &[(f32, f32)],
    ) {
        let samples = pos.len().max(1);
        let y = row.y as u32;
        let all: u16 = if samples >= 16 { 0xffff } else { (1u16 << samples) - 1 };
        if self.reference {
            return self.run_ms_reference(color, ds, span, row, pos, all);
        }
        let face = self.face(span.front_facing);
        // The per-sample depth offsets, summed as the reference sums them.
        let mut offsets = [(0f32, 0f32); 16];
        for (o, &(sx, sy)) in offsets.iter_mut().zip(pos) {
            *o = (span.depth_slope[0] * (sx - 0.5), span.depth_slope[1] * (sy - 0.5));
        }
        let mut scratch = self.scratch.borrow_mut();
        let Scratch { live, z, src, fogged } = &mut **scratch;
        let per_chunk = (CHUNK / samples).max(1);
        let mut x = row.x as u32;
        let end = row.right() as u32;
        while x < end {
            let np = ((end - x) as usize).min(per_chunk);
            let n = np * samples;
            let mut count = 0;
            for p in 0..np {
                let i = (x as i64 - span.x as i64) as usize + p;
                let px = x + p as u32;
                let mut cov = span.coverage.and_then(|c| c.get(i)).copied().unwrap_or(all) & all;
                if self.state.alpha_to_coverage {
                    cov &= super::msaa::coverage_of_alpha(span.color[i][3], samples as u32, px, y);
                }
                let (zp, c) = if cov == 0 {
                    (0.0, [0; 4])
                } else {
                    span.depth_and_color(i, self.state.fog.as_ref())
                };
                for (s, &(ox, oy)) in offsets[..samples].iter().enumerate() {
                    let k = p * samples + s;
                    let on = cov >> s & 1 != 0;
                    live[k] = if on { LIVE } else { 0 };
                    count += on as usize;
                    z[k] = zp + ox + oy;
                    src[k] = c;
                }
            }
            if count > 0 {
                let ds_start = ds.as_deref().map_or(0, |d| d.index(x, y, 0));
                let cols = (x * samples as u32, y, ds_start);
                let chunk = Chunk {
                    at: cols,
                    colors: &src[..n],
                    fog: None::<fn(&mut [[u8; 4]])>,
                    z: &z[..n],
                    live: &mut live[..n],
                    all_live: count == n,
                    face,
                };
                self.stages(color, ds.as_deref_mut(), chunk, fogged);
            }
            x += np as u32;
        }
    }

    /// The tables of the face `front_facing` selects.
    fn face(&self, front_facing: bool) -> &Face {
        self.faces
            .as_deref()
            .map(|f| if front_facing { &f[0] } else { &f[1] })
            .unwrap_or(&NO_FACE)
    }
}

/// `out[k]` = `src[i0 + k]`, or 0 where `src` is missing or short.
fn fill_or_zero<'a>(out: &'a mut [f32], src: Option<&'a [f32]>, i0: usize) -> &'a [f32] {
    let have = src.and_then(|d| d.get(i0..)).unwrap_or(&[]);
    if have.len() >= out.len() {
        return &have[..out.len()];
    }
    let k = have.len().min(out.len());
    out[..k].copy_from_slice(&have[..k]);
    out[k..].fill(0.0);
    out
}

// ---------------------------------------------------------------------------
// Stage 2: stencil and depth tests.

/// Whether `state` turns on no per-fragment stage but the colour write
/// (for a target without a depth/stencil plane, where the tests are off):
/// then a row whose fragments all live is the colour loop alone, and
/// `fill_rect` may take its solid-colour loop.
pub(crate) fn no_stage_but_colour(state: &FragmentState) -> bool {
    state.fog.is_none() && !state.alpha_to_coverage && state.alpha_test.is_none()
}

// ---------------------------------------------------------------------------
// Stage 3: fog.

/// Fog of each colour by its fog distance (`fog_coord` from index `i0`),
/// or else its depth, as [`super::Fog::apply`].
fn fog_span(fog: &super::Fog, src: &[[u8; 4]], z: &[f32], fog_coord: Option<(&[f32], usize)>, out: &mut [[u8; 4]]) {
    let n = out.len().min(src.len()).min(z.len()).min(CHUNK);
    match fog_coord.map(|(d, i0)| (d.get(i0..i0 + n), d, i0)) {
        None => fog.apply_span(src, &z[..n], out),
        Some((Some(d), ..)) => fog.apply_span(src, d, out),
        // A fog coordinate shorter than the span: its values, then the
        // depths.
        Some((None, d, i0)) => {
            let mut dist = [0f32; CHUNK];
            for (k, v) in dist[..n].iter_mut().enumerate() {
                *v = d.get(i0 + k).copied().unwrap_or(z[k]);
            }
            fog.apply_span(src, &dist[..n], out)
        }
    }
}

// ---------------------------------------------------------------------------
// Stage 4: colour.
