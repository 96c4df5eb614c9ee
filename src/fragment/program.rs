//! The fragment stage compiled once per draw.
//!
//! [`SpanProgram::new`] looks at the [`FragmentState`], the colour format
//! and the depth/stencil plane *once* and picks one monomorphised span
//! loop per stage:
//!
//! 1. **coverage** (and the scissor, already cut from the row): a live
//!    mask per fragment;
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

use alloc::boxed::Box;

use super::{BlendState, ColorOp, DepthFormat, DepthStencil, FragmentState, Span, StencilFace, StencilOp};
use crate::format::{self as f, Pixel};
use crate::{Format, Rect, Rop, StorageMut, Surface};

/// Fragments per pass through the stages (the scratch arrays live on the
/// stack).
pub(crate) const CHUNK: usize = 256;

/// A fragment's fate in the live mask: all ones alive, zero dead.
const LIVE: u32 = u32::MAX;

/// A stencil op as masks that pick its result among the candidates
/// (all ones for the op's own candidate, zero for the others), so that a
/// loop applies any op without branching on it.
#[derive(Clone, Copy)]
struct OpSelect {
    keep: u32,
    replace: u32,
    incr: u32,
    incr_wrap: u32,
    decr: u32,
    decr_wrap: u32,
    invert: u32,
}

impl OpSelect {
    const NONE: OpSelect = OpSelect {
        keep: 0,
        replace: 0,
        incr: 0,
        incr_wrap: 0,
        decr: 0,
        decr_wrap: 0,
        invert: 0,
    };

    fn new(op: StencilOp) -> Self {
        let m = |o: StencilOp| if op == o { u32::MAX } else { 0 };
        OpSelect {
            keep: m(StencilOp::Keep),
            replace: m(StencilOp::Replace),
            incr: m(StencilOp::Incr),
            incr_wrap: m(StencilOp::IncrWrap),
            decr: m(StencilOp::Decr),
            decr_wrap: m(StencilOp::DecrWrap),
            invert: m(StencilOp::Invert),
        }
    }

    /// [`StencilOp::apply`] of stored `s` with reference `r` (both < 256).
    #[inline(always)]
    fn apply(&self, s: u32, r: u32) -> u32 {
        (s & self.keep)
            | (r & self.replace)
            | ((s + (s != 255) as u32) & self.incr)
            | ((s + 1) & 0xff & self.incr_wrap)
            | ((s - (s != 0) as u32) & self.decr)
            | (s.wrapping_sub(1) & 0xff & self.decr_wrap)
            | (!s & 0xff & self.invert)
        // Zero is no candidate: all masks zero.
    }
}

/// A stencil face for the tests loop: [`StencilFace::test`] as masks over
/// the three orderings (every compare function is a union of <, =, >),
/// and its three ops.
struct Face {
    /// `reference & read_mask`, the incoming value of the test.
    incoming: u32,
    read_mask: u32,
    reference: u32,
    write_mask: u32,
    less: u32,
    equal: u32,
    greater: u32,
    fail: OpSelect,
    depth_fail: OpSelect,
    pass: OpSelect,
}

impl Face {
    fn new(f: &StencilFace) -> Self {
        let passes = |stored: u8, incoming: u8| if f.func.test(incoming, stored) { u32::MAX } else { 0 };
        Face {
            incoming: (f.reference & f.read_mask) as u32,
            read_mask: f.read_mask as u32,
            reference: f.reference as u32,
            write_mask: f.write_mask as u32,
            // The function's verdict on each ordering of incoming and stored.
            less: passes(1, 0),
            equal: passes(0, 0),
            greater: passes(0, 1),
            fail: OpSelect::new(f.fail),
            depth_fail: OpSelect::new(f.depth_fail),
            pass: OpSelect::new(f.pass),
        }
    }

    /// Whether stored value `s` passes the test.
    #[inline(always)]
    fn test(&self, s: u32) -> bool {
        let (a, b) = (self.incoming, s & self.read_mask);
        let m = |c: bool| 0u32.wrapping_sub(c as u32);
        (m(a < b) & self.less | m(a == b) & self.equal | m(a > b) & self.greater) != 0
    }

    /// The stored value after `op`, through the write mask.
    #[inline(always)]
    fn update(&self, s: u32, op: &OpSelect) -> u32 {
        (op.apply(s, self.reference) & self.write_mask) | (s & !self.write_mask)
    }
}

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

/// Whether the loops may be the AVX2 twins (decided once per program).
fn has_avx2() -> bool {
    crate::cpu::avx2()
}

/// The AVX2 twin of a loop when `$avx2` (detected once per program), else
/// the baseline loop, as the fn pointer type `$ty`.
macro_rules! twin {
    ($avx2:expr, $base:ident, $fast:ident, [$($g:tt)*], $ty:ty) => {{
        #[cfg(rasterops_x86)]
        let f: $ty = if $avx2 {
            crate::route::taken(concat!("program:", stringify!($fast)));
            $fast::<$($g)*>
        } else {
            crate::route::taken(concat!("program:", stringify!($base)));
            $base::<$($g)*>
        };
        #[cfg(not(rasterops_x86))]
        let f: $ty = {
            let _ = $avx2;
            crate::route::taken(concat!("program:", stringify!($base)));
            $base::<$($g)*>
        };
        f
    }};
}

// The AVX2 twins below run the same bodies (so the same bits) compiled
// with 8 lanes of 32 bits where the baseline has 4; without `std` or off
// x86-64 the program never picks them.

/// What the colour loops read from the state.
pub(crate) struct ColorCtx {
    blend: BlendState,
    rop: Rop,
    /// The colour write mask as raw bits of the format.
    raw_mask: u32,
}

/// A [`FragmentState`] compiled for one colour format and one plane.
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

/// Live masks, depths and colours of one chunk.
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
            colour_only: tests.is_none() && state.fog.is_none() && color.is_some() && !reference,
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
    pub(crate) fn run<C: StorageMut>(&self, color: &mut Surface<C>, ds: Option<&mut DepthStencil>, span: &Span<'_>) {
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
        ds: Option<&mut DepthStencil>,
        span: &Span<'_>,
        row: Rect,
    ) {
        debug_assert_eq!(Some(row), super::span_row(span, &self.state, color.bounds()));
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
        mut ds: Option<&mut DepthStencil>,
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
            self.stages(
                color,
                ds.as_deref_mut(),
                (x, y, ds_start),
                colors,
                fog,
                fogged,
                z,
                &mut live[..n],
                all_live,
                face,
            );
            x += n as u32;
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

    /// See the field: a plane whose depth test is off needs no depths.
    pub(crate) fn depth_test(&self) -> bool {
        self.depth_test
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
    pub(crate) fn run_ms(
        &self,
        color: &mut Surface<alloc::vec::Vec<u8>>,
        mut ds: Option<&mut DepthStencil>,
        span: &Span<'_>,
        pos: &[(f32, f32)],
    ) {
        let samples = pos.len().max(1);
        // The pixels: `samples` columns of the colour surface each.
        let pixels = Rect::from_size(color.width() / samples as u32, color.height());
        let Some(row) = super::span_row(span, &self.state, pixels) else {
            return;
        };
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
                let no_fog = None::<fn(&mut [[u8; 4]])>;
                let (z, src) = (&z[..n], &src[..n]);
                self.stages(
                    color,
                    ds.as_deref_mut(),
                    cols,
                    src,
                    no_fog,
                    fogged,
                    z,
                    &mut live[..n],
                    count == n,
                    face,
                );
            }
            x += np as u32;
        }
    }

    /// The reference of [`SpanProgram::run_ms`]: `process_fragment` per
    /// covered sample.
    fn run_ms_reference(
        &self,
        color: &mut Surface<alloc::vec::Vec<u8>>,
        mut depth_stencil: Option<&mut DepthStencil>,
        span: &Span<'_>,
        row: Rect,
        pos: &[(f32, f32)],
        all: u16,
    ) {
        let y = row.y as u32;
        let samples = pos.len() as u32;
        for x in row.x as u32..row.right() as u32 {
            let i = (x as i64 - span.x as i64) as usize;
            let mut cov = span.coverage.and_then(|c| c.get(i)).copied().unwrap_or(all) & all;
            if self.state.alpha_to_coverage {
                cov &= super::msaa::coverage_of_alpha(span.color[i][3], samples, x, y);
            }
            if cov == 0 {
                continue;
            }
            let (z, src) = span.depth_and_color(i, self.state.fog.as_ref());
            for (s, &(sx, sy)) in pos.iter().enumerate() {
                if cov >> s & 1 == 0 {
                    continue;
                }
                let zs = z + span.depth_slope[0] * (sx - 0.5) + span.depth_slope[1] * (sy - 0.5);
                let ds_index = depth_stencil.as_deref().map(|d| d.index(x, y, s as u32));
                super::process_fragment(
                    color,
                    depth_stencil.as_deref_mut().zip(ds_index),
                    x * samples + s as u32,
                    y,
                    zs,
                    src,
                    span.front_facing,
                    &self.state,
                    self.ctx.raw_mask,
                );
            }
        }
    }

    /// The tables of the face `front_facing` selects.
    fn face(&self, front_facing: bool) -> &Face {
        self.faces
            .as_deref()
            .map(|f| if front_facing { &f[0] } else { &f[1] })
            .unwrap_or(&NO_FACE)
    }

    /// Stages 2 to 4 over `live.len()` fragments that lie side by side in
    /// the colour row and in the plane: the first at column `x` of row `y`
    /// and at plane index `ds_start`. `fog`, if any, writes the fogged
    /// colours of `colors` into its argument; it runs only if a fragment
    /// survives the tests.
    #[allow(clippy::too_many_arguments)]
    fn stages<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        ds: Option<&mut DepthStencil>,
        (x, y, ds_start): (u32, u32, usize),
        colors: &[[u8; 4]],
        fog: Option<impl FnOnce(&mut [[u8; 4]])>,
        fogged: &mut [[u8; 4]; CHUNK],
        z: &[f32],
        live: &mut [u32],
        mut all_live: bool,
        face: &Face,
    ) {
        let n = live.len();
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

    /// The reference: `process_fragment` one fragment at a time.
    fn run_reference<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        mut depth_stencil: Option<&mut DepthStencil>,
        span: &Span<'_>,
        row: Rect,
    ) {
        let y = row.y as u32;
        for x in row.x as u32..row.right() as u32 {
            let i = (x as i64 - span.x as i64) as usize;
            if span.coverage.and_then(|c| c.get(i)).is_some_and(|&m| m & 1 == 0) {
                continue;
            }
            let (z, src) = span.depth_and_color(i, self.state.fog.as_ref());
            let ds = depth_stencil.as_deref_mut().map(|d| {
                let idx = d.index(x, y, 0);
                (d, idx)
            });
            super::process_fragment(
                color,
                ds,
                x,
                y,
                z,
                src,
                span.front_facing,
                &self.state,
                self.ctx.raw_mask,
            );
        }
    }
}

/// The face of a program without stencil test (never read).
static NO_FACE: Face = Face {
    incoming: 0,
    read_mask: 0,
    reference: 0,
    write_mask: 0,
    less: 0,
    equal: 0,
    greater: 0,
    fail: OpSelect::NONE,
    depth_fail: OpSelect::NONE,
    pass: OpSelect::NONE,
};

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

/// A depth format as the tests see it: the quantised fragment depth, the
/// key it is compared as, and where it sits in the plane's word.
trait DepthKind {
    type Key: PartialOrd + Copy;
    /// False for "no depth test" (stencil only).
    const ON: bool;
    fn quantize(z: f32) -> u32;
    fn key(q: u32) -> Self::Key;
    fn stored(word: u32) -> Self::Key;
    fn store(word: u32, q: u32) -> u32;
}

/// As [`DepthFormat::quantize`]: NaN reads 0, then clamped to [0, 1].
#[inline(always)]
fn clamp01(z: f32) -> f32 {
    if z.is_nan() {
        0.0
    } else {
        z.clamp(0.0, 1.0)
    }
}

/// [`DepthFormat::quantize`] of a unorm format with `M` = 2^n − 1:
/// `floor(z·M + 0.5)`, computed so that it vectorises. `z·M` is exact in
/// f64 (24 × 24 bits), and adding 2^52 rounds it to the nearest integer in
/// the low mantissa bits; that equals `floor(z·M + 0.5)` except on a tie
/// with an even lower neighbour, and the only tie in [0, 1] is z = ½
/// (z·M = k + ½ needs z = j/2 with j odd, since M is odd), where k =
/// (M − 1)/2 is odd. Tested against `quantize` over every f32 in [0, 1].
#[inline(always)]
fn unorm<const M: u32>(z: f32) -> u32 {
    (clamp01(z) as f64 * M as f64 + 4_503_599_627_370_496.0).to_bits() as u32
}

struct NoDepth;
struct D16;
struct D24;
struct D32F;

impl DepthKind for NoDepth {
    type Key = u32;
    const ON: bool = false;
    fn quantize(_: f32) -> u32 {
        0
    }
    fn key(q: u32) -> u32 {
        q
    }
    fn stored(_: u32) -> u32 {
        0
    }
    fn store(word: u32, _: u32) -> u32 {
        word
    }
}

impl DepthKind for D16 {
    type Key = u32;
    const ON: bool = true;
    #[inline(always)]
    fn quantize(z: f32) -> u32 {
        unorm::<65535>(z)
    }
    #[inline(always)]
    fn key(q: u32) -> u32 {
        q
    }
    #[inline(always)]
    fn stored(word: u32) -> u32 {
        word
    }
    #[inline(always)]
    fn store(_: u32, q: u32) -> u32 {
        q
    }
}

impl DepthKind for D24 {
    type Key = u32;
    const ON: bool = true;
    #[inline(always)]
    fn quantize(z: f32) -> u32 {
        unorm::<16_777_215>(z)
    }
    #[inline(always)]
    fn key(q: u32) -> u32 {
        q
    }
    #[inline(always)]
    fn stored(word: u32) -> u32 {
        word >> 8
    }
    #[inline(always)]
    fn store(word: u32, q: u32) -> u32 {
        q << 8 | (word & 0xff)
    }
}

impl DepthKind for D32F {
    type Key = f32;
    const ON: bool = true;
    #[inline(always)]
    fn quantize(z: f32) -> u32 {
        clamp01(z).to_bits()
    }
    #[inline(always)]
    fn key(q: u32) -> f32 {
        f32::from_bits(q)
    }
    #[inline(always)]
    fn stored(word: u32) -> f32 {
        f32::from_bits(word)
    }
    #[inline(always)]
    fn store(_: u32, q: u32) -> u32 {
        q
    }
}

/// [`super::CompareFunc::test`] with the function known at compile time
/// (`F` is its discriminant).
#[inline(always)]
fn compare<const F: u8, T: PartialOrd>(incoming: T, stored: T) -> bool {
    match F {
        0 => false,
        1 => incoming < stored,
        2 => incoming == stored,
        3 => incoming <= stored,
        4 => incoming > stored,
        5 => incoming != stored,
        6 => incoming >= stored,
        _ => true,
    }
}

/// Where the stencil lives: nowhere, in the word's low byte (D24S8), or
/// in separate bytes.
const ST_NONE: u8 = 0;
const ST_WORD: u8 = 1;
const ST_BYTES: u8 = 2;

/// [`tests`] compiled for AVX2.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn tests_avx2<D: DepthKind, const F: u8, const WRITE: bool, const ST: u8>(
    words: &mut [u32],
    stencil: &mut [u8],
    z: &[f32],
    live: &mut [u32],
    face: &Face,
) -> usize {
    tests::<D, F, WRITE, ST>(words, stencil, z, live, face)
}

/// Stencil test, depth test, then the updates, in GL's order (§17.3.3,
/// §17.3.4), for each live fragment.
#[inline(always)]
fn tests<D: DepthKind, const F: u8, const WRITE: bool, const ST: u8>(
    words: &mut [u32],
    stencil: &mut [u8],
    z: &[f32],
    live: &mut [u32],
    face: &Face,
) -> usize {
    let n = live.len();
    if (D::ON || ST == ST_WORD) && words.len() < n || ST == ST_BYTES && stencil.len() < n || z.len() < n {
        return n;
    }
    // A stencil plane is mostly flat (cleared, or one mask value per
    // region): where every stored value of the chunk is the same, the test
    // and the three outcomes are computed once.
    if ST != ST_NONE {
        let s0 = match ST {
            ST_WORD => words[0] & 0xff,
            _ => stencil[0] as u32,
        };
        let flat = match ST {
            ST_WORD => words[..n].iter().fold(true, |f, &w| f & (w & 0xff == s0)),
            _ => stencil[..n].iter().fold(true, |f, &v| f & (v as u32 == s0)),
        };
        if flat {
            let once = [
                face.test(s0) as u32,
                face.update(s0, &face.fail),
                face.update(s0, &face.depth_fail),
                face.update(s0, &face.pass),
            ];
            return tests_loop::<D, F, WRITE, ST, true>(words, stencil, z, live, face, once);
        }
    }
    tests_loop::<D, F, WRITE, ST, false>(words, stencil, z, live, face, [0; 4])
}

/// The loop of [`tests`]; with `FLAT`, every stored stencil value is the
/// same and `once` holds its test result and its fail, depth-fail and
/// pass outcomes.
#[inline(always)]
fn tests_loop<D: DepthKind, const F: u8, const WRITE: bool, const ST: u8, const FLAT: bool>(
    words: &mut [u32],
    stencil: &mut [u8],
    z: &[f32],
    live: &mut [u32],
    face: &Face,
    once: [u32; 4],
) -> usize {
    let n = live.len();
    let mut count = 0;
    for i in 0..n {
        let w = if D::ON || ST == ST_WORD { words[i] } else { 0 };
        let s = match ST {
            ST_WORD => w & 0xff,
            ST_BYTES => stencil[i] as u32,
            _ => 0,
        };
        let alive = live[i] != 0;
        let s_pass = ST == ST_NONE || if FLAT { once[0] != 0 } else { face.test(s) };
        let q = D::quantize(z[i]);
        let z_pass = !D::ON || compare::<F, D::Key>(D::key(q), D::stored(w));
        let pass = alive & s_pass & z_pass;
        let mut nw = w;
        if D::ON && WRITE && pass {
            nw = D::store(nw, q);
        }
        if ST != ST_NONE {
            // All three outcomes, then a select: no branch on the data.
            let (on_fail, on_zfail, on_pass) = if FLAT {
                (once[1], once[2], once[3])
            } else {
                (
                    face.update(s, &face.fail),
                    face.update(s, &face.depth_fail),
                    face.update(s, &face.pass),
                )
            };
            let t = if z_pass { on_pass } else { on_zfail };
            let t = if s_pass { t } else { on_fail };
            let ns = if alive { t } else { s };
            if ST == ST_WORD {
                nw = (nw & !0xff) | ns;
            } else {
                stencil[i] = ns as u8;
            }
        }
        // A read-only depth test stores no word back.
        if D::ON && WRITE || ST == ST_WORD {
            words[i] = nw;
        }
        live[i] = if pass { LIVE } else { 0 };
        count += pass as usize;
    }
    count
}

/// The tests loop for a plane format, an optional depth test and stencil.
fn pick_tests(df: DepthFormat, depth: Option<super::DepthState>, stencil: bool, avx2: bool) -> Option<TestFn> {
    let st = match (stencil, df) {
        (false, _) => ST_NONE,
        (true, DepthFormat::D24S8) => ST_WORD,
        (true, _) => ST_BYTES,
    };
    macro_rules! by_func {
        ($d:ty, $write:literal, $st:expr, $func:expr) => {
            match $func as u8 {
                0 => by_func!(@st $d, 0, $write, $st),
                1 => by_func!(@st $d, 1, $write, $st),
                2 => by_func!(@st $d, 2, $write, $st),
                3 => by_func!(@st $d, 3, $write, $st),
                4 => by_func!(@st $d, 4, $write, $st),
                5 => by_func!(@st $d, 5, $write, $st),
                6 => by_func!(@st $d, 6, $write, $st),
                _ => by_func!(@st $d, 7, $write, $st),
            }
        };
        (@st $d:ty, $f:literal, $write:literal, $st:expr) => {
            match $st {
                ST_NONE => twin!(avx2, tests, tests_avx2, [$d, $f, $write, ST_NONE], TestFn),
                ST_WORD => twin!(avx2, tests, tests_avx2, [$d, $f, $write, ST_WORD], TestFn),
                _ => twin!(avx2, tests, tests_avx2, [$d, $f, $write, ST_BYTES], TestFn),
            }
        };
    }
    macro_rules! by_write {
        ($d:ty, $depth:expr) => {
            if $depth.write {
                by_func!($d, true, st, $depth.func)
            } else {
                by_func!($d, false, st, $depth.func)
            }
        };
    }
    Some(match (depth, df) {
        (None, _) if st == ST_NONE => return None,
        (None, _) => match st {
            ST_WORD => twin!(avx2, tests, tests_avx2, [NoDepth, 7, false, ST_WORD], TestFn),
            _ => twin!(avx2, tests, tests_avx2, [NoDepth, 7, false, ST_BYTES], TestFn),
        },
        (Some(d), DepthFormat::D16) => by_write!(D16, d),
        (Some(d), DepthFormat::D24S8) => by_write!(D24, d),
        (Some(d), DepthFormat::D32F) => by_write!(D32F, d),
        // S8 has no depth: `depth` was filtered out by the caller.
        (Some(_), DepthFormat::S8) => return None,
    })
}

// ---------------------------------------------------------------------------
// Stage 3: fog.

/// Fog of each colour by its fog distance (`fog_coord` from index `i0`),
/// or else its depth, as [`super::Fog::apply`].
fn fog_span(fog: &super::Fog, src: &[[u8; 4]], z: &[f32], fog_coord: Option<(&[f32], usize)>, out: &mut [[u8; 4]]) {
    match fog_coord.and_then(|(d, i0)| d.get(i0..i0 + out.len())) {
        Some(d) => fog.apply_span(src, |k| d[k], out),
        None => fog.apply_span(
            src,
            |k| fog_coord.and_then(|(d, i0)| d.get(i0 + k)).copied().unwrap_or(z[k]),
            out,
        ),
    }
}

// ---------------------------------------------------------------------------
// Stage 4: colour.

/// A colour operation known at compile time: the raw value to store for a
/// fragment colour `src` over the stored raw value `raw`.
trait ColorKind {
    fn raw(src: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, ctx: &ColorCtx) -> u32;
}

struct Replace;
struct PremulOver;
struct StraightOver;
struct AnyBlend;
struct Logic;

impl ColorKind for Replace {
    #[inline(always)]
    fn raw(src: [u8; 4], _: u32, f: Format, dither: bool, x: u32, y: u32, _: &ColorCtx) -> u32 {
        super::pack(f, src, dither, x, y)
    }
}

impl ColorKind for PremulOver {
    #[inline(always)]
    fn raw(s: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, _: &ColorCtx) -> u32 {
        let d = f.channels(raw);
        let inv = 255 - s[3] as u32;
        // (s·255 + d·inv + 127) / 255 = s + (d·inv + 127) / 255 exactly.
        let out = core::array::from_fn(|c| (s[c] as u32 + (d[c] as u32 * inv + 127) / 255).min(255) as u8);
        super::pack(f, out, dither, x, y)
    }
}

impl ColorKind for StraightOver {
    #[inline(always)]
    fn raw(s: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, _: &ColorCtx) -> u32 {
        let d = f.channels(raw);
        let a = s[3] as u32;
        let inv = 255 - a;
        let mut out = [0u8; 4];
        for c in 0..3 {
            out[c] = ((s[c] as u32 * a + d[c] as u32 * inv + 127) / 255) as u8;
        }
        out[3] = (a + (d[3] as u32 * inv + 127) / 255) as u8;
        super::pack(f, out, dither, x, y)
    }
}

impl ColorKind for AnyBlend {
    #[inline(always)]
    fn raw(s: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, ctx: &ColorCtx) -> u32 {
        super::pack(f, ctx.blend.apply(s, f.channels(raw)), dither, x, y)
    }
}

impl ColorKind for Logic {
    #[inline(always)]
    fn raw(s: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, ctx: &ColorCtx) -> u32 {
        ctx.rop.apply(super::pack(f, s, dither, x, y), raw) & f.value_mask()
    }
}

/// [`color_span`] compiled for AVX2.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn color_span_avx2<P: Pixel, K: ColorKind, const DITHER: bool>(
    dst: &mut [u8],
    src: &[[u8; 4]],
    live: Option<&[u32]>,
    x0: u32,
    y: u32,
    ctx: &ColorCtx,
) {
    color_span::<P, K, DITHER>(dst, src, live, x0, y, ctx)
}

/// The colour loop for pixel type `P` and operation `K`.
#[inline(always)]
fn color_span<P: Pixel, K: ColorKind, const DITHER: bool>(
    dst: &mut [u8],
    src: &[[u8; 4]],
    live: Option<&[u32]>,
    x0: u32,
    y: u32,
    ctx: &ColorCtx,
) {
    let Ok(d) = bytemuck::try_cast_slice_mut::<u8, P>(dst) else {
        return;
    };
    let n = d.len().min(src.len());
    let (d, src) = (&mut d[..n], &src[..n]);
    let m = ctx.raw_mask;
    match live {
        None => {
            for (i, (p, &s)) in d.iter_mut().zip(src).enumerate() {
                let raw = p.raw();
                let v = K::raw(s, raw, P::FORMAT, DITHER, x0 + i as u32, y, ctx);
                *p = P::from_raw((v & m) | (raw & !m));
            }
        }
        Some(live) => {
            // Every pixel computed, the dead ones' words kept by a select:
            // a depth test's pass or fail is no pattern a branch predicts.
            for (i, ((p, &s), &l)) in d.iter_mut().zip(src).zip(live).enumerate() {
                let raw = p.raw();
                let v = K::raw(s, raw, P::FORMAT, DITHER, x0 + i as u32, y, ctx);
                *p = P::from_raw(if l != 0 { (v & m) | (raw & !m) } else { raw });
            }
        }
    }
}

/// `dst.copy_from_slice(src)` for up to 32 bytes (equal lengths): the
/// first and the last `k` bytes, `k` the largest power of two up to the
/// length, which between them cover it.
#[inline(always)]
fn copy_short(dst: &mut [u8], src: &[u8]) {
    fn two<const K: usize>(dst: &mut [u8], src: &[u8]) {
        let n = dst.len();
        let (head, tail) = (&src[..K], &src[n - K..]);
        let (head, tail): (&[u8; K], &[u8; K]) = (head.try_into().unwrap(), tail.try_into().unwrap());
        let (head, tail) = (*head, *tail);
        dst[..K].copy_from_slice(&head);
        dst[n - K..].copy_from_slice(&tail);
    }
    let n = dst.len().min(src.len());
    let (dst, src) = (&mut dst[..n], &src[..n]);
    match n {
        16.. => two::<16>(dst, src),
        8.. => two::<8>(dst, src),
        4.. => two::<4>(dst, src),
        n => dst[..n].copy_from_slice(&src[..n]),
    }
}

/// Byte-order RGBA, colour replaced, every channel written: the fragment
/// colours are the stored bytes.
fn copy_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, _: u32, _: u32, _: &ColorCtx) {
    let src: &[u8] = bytemuck::cast_slice(src);
    let n = dst.len().min(src.len());
    match live {
        // A short run as two fixed-size copies that overlap in the middle
        // (a loop would be turned back into a call to `memcpy`, which
        // costs more than a small triangle's 3-pixel span).
        None if n <= 32 => copy_short(&mut dst[..n], &src[..n]),
        None => dst[..n].copy_from_slice(&src[..n]),
        Some(live) => {
            // A select per word, not a branch: a depth test's pass or fail
            // follows the scene, which a branch predictor cannot.
            let Ok(d) = bytemuck::try_cast_slice_mut::<u8, [u8; 4]>(&mut dst[..n / 4 * 4]) else {
                return;
            };
            let s: &[[u8; 4]] = bytemuck::cast_slice(&src[..n / 4 * 4]);
            for ((d, s), &l) in d.iter_mut().zip(s).zip(live) {
                let keep = u32::from(l != 0).wrapping_neg();
                let (old, new) = (u32::from_ne_bytes(*d), u32::from_ne_bytes(*s));
                *d = (new & keep | old & !keep).to_ne_bytes();
            }
        }
    }
}

/// Premultiplied source-over on byte-order RGBA, every channel written,
/// exactly rounded: `d' = s + round(d · (255 − a) / 255)`, as
/// [`PremulOver`]. Two channels per 32-bit lane (pixman's way), so that the
/// loop vectorises; `round(x / 255) = (t + (t >> 8)) >> 8` with `t = x +
/// 128` for every product `x` of two bytes.
#[inline(always)]
fn src_over_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, _: u32, _: u32, _: &ColorCtx) {
    let Ok(d) = bytemuck::try_cast_slice_mut::<u8, [u8; 4]>(dst) else {
        return;
    };
    let n = d.len().min(src.len());
    let (d, src) = (&mut d[..n], &src[..n]);
    match live {
        None => {
            // (Four pixels in 16-bit lanes, as `solid_over_rgba` does,
            // measured 1.7x slower here: the per-pixel alpha shuffle.)
            for (p, s) in d.iter_mut().zip(src) {
                *p = over_premul_word(u32::from_le_bytes(*s), u32::from_le_bytes(*p)).to_le_bytes();
            }
        }
        Some(live) => {
            for ((p, s), &l) in d.iter_mut().zip(src).zip(live) {
                let o = over_premul_word(u32::from_le_bytes(*s), u32::from_le_bytes(*p));
                let keep = u32::from_le_bytes(*p);
                *p = if l != 0 { o } else { keep }.to_le_bytes();
            }
        }
    }
}

/// Straight-alpha source-over on byte-order RGBA (`SrcAlpha,
/// OneMinusSrcAlpha` for colour, `One, OneMinusSrcAlpha` for alpha), every
/// channel written, exactly rounded as [`StraightOver`].
#[inline(always)]
fn straight_over_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, _: u32, _: u32, _: &ColorCtx) {
    let Ok(d) = bytemuck::try_cast_slice_mut::<u8, [u8; 4]>(dst) else {
        return;
    };
    let n = d.len().min(src.len());
    let (d, src) = (&mut d[..n], &src[..n]);
    let live = live.unwrap_or(&[LIVE; CHUNK]);
    for ((p, s), &l) in d.iter_mut().zip(src).zip(live) {
        let sw = u32::from_le_bytes(*s);
        let dw = u32::from_le_bytes(*p);
        let a = sw >> 24;
        let inv = 255 - a;
        // Lanes of 16 bits: R and B in one word, G and A in the other;
        // colour is s·a + d·inv, alpha s·255 + d·inv.
        let s_rb = (sw & 0x00ff_00ff) * a;
        let s_ga = (((sw >> 8) & 0x00ff) * a) | (((sw >> 24) * 255) << 16);
        let d_rb = (dw & 0x00ff_00ff) * inv;
        let d_ga = ((dw >> 8) & 0x00ff_00ff) * inv;
        let rb = div255_lanes(s_rb + d_rb);
        let ga = div255_lanes(s_ga + d_ga);
        let o = rb | ga << 8;
        *p = if l != 0 { o } else { dw }.to_le_bytes();
    }
}

/// `round(x / 255)` in each 16-bit lane of `v` (each lane ≤ 255·255),
/// returned in the low byte of each lane.
#[inline(always)]
fn div255_lanes(v: u32) -> u32 {
    // round(x/255) = (x + 128 + ((x + 128) >> 8)) >> 8 for x ≤ 255·255.
    let t = v + 0x0080_0080;
    ((t + ((t >> 8) & 0x00ff_00ff)) >> 8) & 0x00ff_00ff
}

/// [`over_premul_word`] on 16 bytes (four pixels) at once, `inv` each
/// byte's 255 − source alpha, in 16-bit lanes the way SSE2 and NEON
/// compute it: d·inv/255 rounded as `(t + 128)·257 >> 16`, a high-half
/// multiply (for t ≤ 255² the same as `div255_lanes`), then a saturating
/// add.
#[inline(always)]
fn over_bytes16(d: [u8; 16], s: [u8; 16], inv: [u16; 16]) -> [u8; 16] {
    let mut o = [0u8; 16];
    for k in 0..16 {
        let t = d[k] as u16 * inv[k] + 128;
        o[k] = (((t as u32) * 257) >> 16) as u8;
    }
    core::array::from_fn(|k| o[k].saturating_add(s[k]))
}

/// One premultiplied-over pixel, channels in the bytes of the words
/// (their order does not matter, alpha is byte 3).
#[inline(always)]
fn over_premul_word(s: u32, d: u32) -> u32 {
    let inv = 255 - (s >> 24);
    let rb = div255_lanes((d & 0x00ff_00ff) * inv);
    let ga = div255_lanes(((d >> 8) & 0x00ff_00ff) * inv);
    let t = rb | ga << 8;
    // s + t per byte, saturating (a premultiplied channel above alpha can
    // carry past 255, the reference clamps).
    let sum_lo = (s & 0x00ff_00ff) + (t & 0x00ff_00ff);
    let sum_hi = ((s >> 8) & 0x00ff_00ff) + ((t >> 8) & 0x00ff_00ff);
    let sat = |v: u32| (v | (0x0100_0100 - ((v >> 8) & 0x0001_0001))) & 0x00ff_00ff;
    sat(sum_lo) | sat(sum_hi) << 8
}

/// A row loop that composites one premultiplied colour over every pixel
/// of a byte-order RGBA row: [`src_over_rgba`] with the source known to be
/// the same everywhere.
pub(crate) type SolidFn = unsafe fn(row: &mut [u8], rgba: [u8; 4]);

/// The solid-colour loop of `fill_rect` for `state` on `format`, where one
/// exists: premultiplied source-over into byte-order RGBA with every
/// channel written and nothing else per fragment (no fog, no alpha to
/// coverage; a fill has no depth or stencil plane).
pub(crate) fn solid_over(format: Format, state: &FragmentState) -> Option<SolidFn> {
    let plain = state.color == ColorOp::Blend(BlendState::premultiplied_over())
        && state.color_mask == [true; 4]
        && state.fog.is_none()
        && !state.alpha_to_coverage
        && matches!(format, Format::Rgba8888 | Format::Rgba8888Premul);
    plain.then(|| twin!(has_avx2(), solid_over_rgba, solid_over_rgba_avx2, [], SolidFn))
}

/// [`SolidFn`] without SIMD: [`over_premul_word`] of each pixel.
fn solid_over_rgba(row: &mut [u8], rgba: [u8; 4]) {
    let inv = 255 - rgba[3] as u16;
    let body = row.len() / 16 * 16;
    let (main, tail) = row.split_at_mut(body);
    for d in main.chunks_exact_mut(16) {
        let d: &mut [u8; 16] = d.try_into().unwrap_or_else(|_| unreachable!());
        *d = over_bytes16(*d, core::array::from_fn(|k| rgba[k % 4]), [inv; 16]);
    }
    let s = u32::from_le_bytes(rgba);
    for p in tail.chunks_exact_mut(4) {
        let d = u32::from_le_bytes([p[0], p[1], p[2], p[3]]);
        p.copy_from_slice(&over_premul_word(s, d).to_le_bytes());
    }
}

/// [`SolidFn`] with AVX2: [`src_over_rgba_avx2`]'s arithmetic with the
/// source and its inverse alpha hoisted out of the loop, a cache line (16
/// pixels) per step.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn solid_over_rgba_avx2(row: &mut [u8], rgba: [u8; 4]) {
    use core::arch::x86_64::*;
    let sv = _mm256_set1_epi32(i32::from_le_bytes(rgba));
    let inv = _mm256_set1_epi16(255 - rgba[3] as i16);
    let zero = _mm256_setzero_si256();
    let half = _mm256_set1_epi16(128);
    let m257 = _mm256_set1_epi16(257);
    let over = |dv: __m256i| {
        let lane = |dl: __m256i| _mm256_mulhi_epu16(_mm256_add_epi16(_mm256_mullo_epi16(dl, inv), half), m257);
        let lo = lane(_mm256_unpacklo_epi8(dv, zero));
        let hi = lane(_mm256_unpackhi_epi8(dv, zero));
        _mm256_adds_epu8(_mm256_packus_epi16(lo, hi), sv)
    };
    let body = row.len() / 64 * 64;
    let (main, tail) = row.split_at_mut(body);
    for d in main.chunks_exact_mut(64) {
        // SAFETY: `d` is 64 bytes (chunks_exact); two unaligned 32-byte
        // loads and stores inside it.
        unsafe {
            let p = d.as_mut_ptr() as *mut __m256i;
            let (a, b) = (_mm256_loadu_si256(p), _mm256_loadu_si256(p.add(1)));
            _mm256_storeu_si256(p, over(a));
            _mm256_storeu_si256(p.add(1), over(b));
        }
    }
    solid_over_rgba(tail, rgba)
}

/// The colour loop for `format` and the state's colour operation.
fn pick_color(format: Format, state: &FragmentState, avx2: bool) -> Option<ColorFn> {
    let full = state.color_mask == [true; 4];
    let rgba = matches!(format, Format::Rgba8888 | Format::Rgba8888Premul);
    let dither = state.dither && matches!(format.bits_per_pixel(), 16);
    let kind = match state.color {
        ColorOp::Replace => 0,
        ColorOp::Blend(b) if b == BlendState::premultiplied_over() => 1,
        ColorOp::Blend(b) if b == BlendState::straight_over() => 2,
        ColorOp::Blend(_) => 3,
        ColorOp::Logic(r) if !r.writes_destination() => return None,
        ColorOp::Logic(_) => 4,
    };
    if rgba && full {
        match kind {
            0 => return Some(copy_rgba),
            1 => return Some(twin!(avx2, src_over_rgba, src_over_rgba_avx2, [], ColorFn)),
            2 => return Some(twin!(avx2, straight_over_rgba, straight_over_rgba_avx2, [], ColorFn)),
            _ => {}
        }
    }
    macro_rules! by_kind {
        ($p:ty, $dither:literal) => {
            match kind {
                0 => twin!(avx2, color_span, color_span_avx2, [$p, Replace, $dither], ColorFn),
                1 => twin!(
                    avx2,
                    color_span,
                    color_span_avx2,
                    [$p, PremulOver, $dither],
                    ColorFn
                ),
                2 => twin!(
                    avx2,
                    color_span,
                    color_span_avx2,
                    [$p, StraightOver, $dither],
                    ColorFn
                ),
                3 => twin!(
                    avx2,
                    color_span,
                    color_span_avx2,
                    [$p, AnyBlend, $dither],
                    ColorFn
                ),
                _ => twin!(avx2, color_span, color_span_avx2, [$p, Logic, $dither], ColorFn),
            }
        };
    }
    macro_rules! by_format {
        ($($p:ident),*; $($narrow:ident),*) => {
            match format {
                $(Format::$p => by_kind!(f::$p, false),)*
                $(Format::$narrow if dither => by_kind!(f::$narrow, true),
                  Format::$narrow => by_kind!(f::$narrow, false),)*
                _ => return None,
            }
        };
    }
    Some(by_format!(
        Rgb888, Xrgb8888, Argb8888, Bgra8888, Rgba8888, Rgba8888Premul;
        Rgb565Le, Rgb565Be, Xrgb1555Le, Xrgb1555Be
    ))
}

/// [`src_over_rgba`] compiled for AVX2, with the all-written case in
/// explicit vector code: 8 pixels per step, the same arithmetic in 16-bit
/// lanes (`vpmullw`), byte shuffles for the alpha, saturating adds.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn src_over_rgba_avx2(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, x: u32, y: u32, ctx: &ColorCtx) {
    use core::arch::x86_64::*;
    if live.is_some() {
        return src_over_rgba(dst, src, live, x, y, ctx);
    }
    let n = (dst.len() / 4).min(src.len());
    let src_bytes: &[u8] = bytemuck::cast_slice(&src[..n]);
    let body = n / 8 * 32;
    let (d_body, d_tail) = dst[..n * 4].split_at_mut(body);
    let (s_body, s_tail) = src_bytes.split_at(body);
    // Byte i of a pixel takes that pixel's alpha (byte 3); the shuffle
    // stays inside each 128-bit lane, as the pixels do.
    let alpha = _mm256_setr_epi8(
        3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15, 3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15,
    );
    let ones = _mm256_set1_epi8(-1);
    let zero = _mm256_setzero_si256();
    let half = _mm256_set1_epi16(128);
    let m257 = _mm256_set1_epi16(257);
    for (d, s) in d_body.chunks_exact_mut(32).zip(s_body.chunks_exact(32)) {
        // SAFETY: `d` and `s` are 32 bytes each (chunks_exact); unaligned
        // loads and stores of exactly those 32 bytes.
        let (dv, sv) = unsafe {
            (
                _mm256_loadu_si256(d.as_ptr() as *const __m256i),
                _mm256_loadu_si256(s.as_ptr() as *const __m256i),
            )
        };
        let inv = _mm256_xor_si256(_mm256_shuffle_epi8(sv, alpha), ones);
        // (t + (t >> 8)) >> 8 = (t · 257) >> 16 for t < 2^16: one
        // high-half multiply.
        let lane = |dl: __m256i, il: __m256i| {
            let t = _mm256_add_epi16(_mm256_mullo_epi16(dl, il), half);
            _mm256_mulhi_epu16(t, m257)
        };
        let lo = lane(_mm256_unpacklo_epi8(dv, zero), _mm256_unpacklo_epi8(inv, zero));
        let hi = lane(_mm256_unpackhi_epi8(dv, zero), _mm256_unpackhi_epi8(inv, zero));
        let out = _mm256_adds_epu8(_mm256_packus_epi16(lo, hi), sv);
        // SAFETY: as for the loads.
        unsafe { _mm256_storeu_si256(d.as_mut_ptr() as *mut __m256i, out) };
    }
    let tail: &[[u8; 4]] = bytemuck::cast_slice(s_tail);
    src_over_rgba(d_tail, tail, None, x, y, ctx)
}

/// [`straight_over_rgba`] compiled for AVX2.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn straight_over_rgba_avx2(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, x: u32, y: u32, ctx: &ColorCtx) {
    straight_over_rgba(dst, src, live, x, y, ctx)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The overlapping short copy writes exactly the source bytes at every
    /// length up to 32, and nothing past the end.
    #[test]
    fn short_copies_are_copies() {
        let src: [u8; 40] = core::array::from_fn(|i| i as u8 + 1);
        for n in 0..=32 {
            let mut dst = [0u8; 40];
            copy_short(&mut dst[..n], &src[..n]);
            assert_eq!(&dst[..n], &src[..n], "length {n}");
            assert!(dst[n..].iter().all(|&b| b == 0), "length {n}");
        }
    }

    /// `unorm` against `DepthFormat::quantize` on every f32 in [0, 1]
    /// (every 61st in debug builds), and on the values around the ties.
    #[test]
    fn unorm_depth_equals_quantize() {
        let step = if cfg!(debug_assertions) { 61 } else { 1 };
        let one = 1.0f32.to_bits();
        let check = |bits: u32| {
            let z = f32::from_bits(bits);
            assert_eq!(
                super::super::DepthValue::Unorm(unorm::<65535>(z)),
                DepthFormat::D16.quantize(z),
                "D16 at {z}"
            );
            assert_eq!(
                super::super::DepthValue::Unorm(unorm::<16_777_215>(z)),
                DepthFormat::D24S8.quantize(z),
                "D24 at {z}"
            );
        };
        for bits in (0..=one).step_by(step) {
            check(bits);
        }
        for z in [0.5f32, 1.0, 0.0, -0.0, f32::NAN, -1.0, 2.0, f32::INFINITY] {
            for d in 0..4u32 {
                check(z.to_bits().wrapping_add(d));
                check(z.to_bits().wrapping_sub(d));
            }
        }
    }
}
