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
//! that tests can compare the two (tests/fragment_program.rs).

use alloc::boxed::Box;

use super::{BlendState, ColorOp, DepthFormat, DepthStencil, FragmentState, Span, StencilFace};
use crate::format::{self as f, Pixel};
use crate::{Format, Rect, Rop, StorageMut, Surface};

/// Fragments per pass through the stages (the scratch arrays live on the
/// stack).
pub(crate) const CHUNK: usize = 256;

/// A fragment's fate in the live mask: all ones alive, zero dead.
const LIVE: u8 = 0xff;

/// The stencil face as tables over the stored value: test result and the
/// new stored value (write mask applied) after each of the three ops.
struct FaceTables {
    test: [u8; 256],
    fail: [u8; 256],
    zfail: [u8; 256],
    zpass: [u8; 256],
}

impl FaceTables {
    fn new(f: &StencilFace) -> Self {
        let mut t = FaceTables {
            test: [0; 256],
            fail: [0; 256],
            zfail: [0; 256],
            zpass: [0; 256],
        };
        for s in 0..=255u8 {
            let i = s as usize;
            t.test[i] = if f.test(s) { LIVE } else { 0 };
            t.fail[i] = f.update(s, f.fail);
            t.zfail[i] = f.update(s, f.depth_fail);
            t.zpass[i] = f.update(s, f.pass);
        }
        t
    }
}

/// The tests stage: updates the plane's words (and separate stencil bytes)
/// and clears the live bit of each fragment that fails.
type TestFn = fn(words: &mut [u32], stencil: &mut [u8], z: &[f32], live: &mut [u8], face: &FaceTables);

/// The colour stage over one row piece: `dst` holds the pixels, `src` the
/// fragment colours, `live` which fragments write (`None`: all).
type ColorFn = fn(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u8]>, x0: u32, y: u32, ctx: &ColorCtx);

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
    faces: Option<Box<[FaceTables; 2]>>,
    /// `None`: nothing to write (colour mask all off).
    color: Option<ColorFn>,
    ctx: ColorCtx,
    /// Whether the tests read fragment depths, fog reads them, or neither.
    needs_depth: bool,
    /// Per-fragment reference path instead (indexed targets, or forced).
    reference: bool,
}

impl SpanProgram {
    /// Compiles `state` for colour `format` and the plane `ds` (its format
    /// and stencil; the plane itself is passed to [`SpanProgram::run`]).
    pub(crate) fn new(format: Format, ds: Option<&DepthStencil>, state: &FragmentState, reference: bool) -> Self {
        let plane = ds.map(|d| (d.format(), d.has_stencil()));
        let stencil_on = state.stencil.is_some() && plane.is_some_and(|p| p.1);
        let depth = state.depth.filter(|_| plane.is_some_and(|p| p.0.has_depth()));
        let tests = plane.and_then(|(df, _)| pick_tests(df, depth, stencil_on));
        let faces = stencil_on
            .then(|| {
                state
                    .stencil
                    .map(|s| Box::new([FaceTables::new(&s.front), FaceTables::new(&s.back)]))
            })
            .flatten();
        // The contiguous loops index one sample per pixel; a multisampled
        // plane under a single-sample target takes the reference path.
        let reference = reference
            || format.is_indexed()
            || format.bytes_per_pixel().is_none()
            || ds.is_some_and(|d| d.samples() != 1);
        let color = if state.color_mask == [false; 4] || reference {
            None
        } else {
            pick_color(format, state)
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
            reference,
        }
    }

    /// Runs the fragments of `span` inside `row` (the span's row already
    /// clipped to the scissor and the surface) into `color` and `ds`,
    /// which must be in the format and plane the program was built for.
    pub(crate) fn run<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        mut ds: Option<&mut DepthStencil>,
        span: &Span<'_>,
        row: Rect,
    ) {
        debug_assert_eq!(color.format(), self.format);
        debug_assert_eq!(ds.as_deref().map(|d| (d.format(), d.has_stencil())), self.plane);
        let y = row.y as u32;
        if self.reference {
            return self.run_reference(color, ds, span, row);
        }
        let bpp = self.format.bytes_per_pixel().unwrap_or(4);
        let face = self
            .faces
            .as_deref()
            .map(|f| if span.front_facing { &f[0] } else { &f[1] });
        let face = face.unwrap_or(&NO_FACE);
        let mut live = [LIVE; CHUNK];
        let mut z = [0f32; CHUNK];
        let mut fogged = [[0u8; 4]; CHUNK];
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
            } else {
                live[..n].fill(LIVE);
            }
            // Depths (missing ones read 0, as in the reference).
            let z = if self.needs_depth {
                fill_or_zero(&mut z[..n], span.depth, i0)
            } else {
                &z[..n]
            };
            // 2. Stencil and depth tests.
            if let (Some(test), Some(ds)) = (self.tests, ds.as_deref_mut()) {
                let start = ds.index(x, y, 0);
                let (words, stencil) = ds.planes_mut();
                let words = words.get_mut(start..start + n).unwrap_or(&mut []);
                let stencil = stencil.get_mut(start..start + n).unwrap_or(&mut []);
                test(words, stencil, z, &mut live[..n], face);
                all_live = live[..n].iter().all(|&l| l != 0);
                if !all_live && live[..n].iter().all(|&l| l == 0) {
                    x += n as u32;
                    continue;
                }
            }
            // 3. Fog, 4. colour.
            if let Some(write) = self.color {
                let src = &span.color[i0..i0 + n];
                let src = match &self.state.fog {
                    Some(fog) => {
                        fog_span(fog, src, z, span.fog_coord.map(|d| (d, i0)), &mut fogged[..n]);
                        &fogged[..n]
                    }
                    None => src,
                };
                if let Some(line) = color.row_mut(y) {
                    let dst = &mut line[x as usize * bpp..(x as usize + n) * bpp];
                    write(dst, src, (!all_live).then_some(&live[..n]), x, y, &self.ctx);
                }
            }
            x += n as u32;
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

/// The tables of a face that is never read (no stencil test).
static NO_FACE: FaceTables = FaceTables {
    test: [LIVE; 256],
    fail: [0; 256],
    zfail: [0; 256],
    zpass: [0; 256],
};

/// `out[k]` = `src[i0 + k]`, or 0 where `src` is missing or short.
fn fill_or_zero<'a>(out: &'a mut [f32], src: Option<&[f32]>, i0: usize) -> &'a [f32] {
    let have = src.and_then(|d| d.get(i0..)).unwrap_or(&[]);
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
        (clamp01(z) as f64 * 65535.0 + 0.5) as u32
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
        (clamp01(z) as f64 * 16_777_215.0 + 0.5) as u32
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

/// Stencil test, depth test, then the updates, in GL's order (§17.3.3,
/// §17.3.4), for each live fragment.
fn tests<D: DepthKind, const F: u8, const WRITE: bool, const ST: u8>(
    words: &mut [u32],
    stencil: &mut [u8],
    z: &[f32],
    live: &mut [u8],
    face: &FaceTables,
) {
    let n = live.len();
    if (D::ON || ST == ST_WORD) && words.len() < n || ST == ST_BYTES && stencil.len() < n || z.len() < n {
        return;
    }
    for i in 0..n {
        let w = if D::ON || ST == ST_WORD { words[i] } else { 0 };
        let s = match ST {
            ST_WORD => w as u8,
            ST_BYTES => stencil[i],
            _ => 0,
        };
        let alive = live[i] != 0;
        let s_pass = ST == ST_NONE || face.test[s as usize] != 0;
        let q = D::quantize(z[i]);
        let z_pass = !D::ON || compare::<F, D::Key>(D::key(q), D::stored(w));
        let pass = alive & s_pass & z_pass;
        let mut nw = w;
        if D::ON && WRITE && pass {
            nw = D::store(nw, q);
        }
        if ST != ST_NONE {
            let t = if !s_pass {
                &face.fail
            } else if z_pass {
                &face.zpass
            } else {
                &face.zfail
            };
            let ns = if alive { t[s as usize] } else { s };
            if ST == ST_WORD {
                nw = (nw & !0xff) | ns as u32;
            } else {
                stencil[i] = ns;
            }
        }
        // A read-only depth test stores no word back.
        if D::ON && WRITE || ST == ST_WORD {
            words[i] = nw;
        }
        live[i] = if pass { LIVE } else { 0 };
    }
}

/// The tests loop for a plane format, an optional depth test and stencil.
fn pick_tests(df: DepthFormat, depth: Option<super::DepthState>, stencil: bool) -> Option<TestFn> {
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
                ST_NONE => tests::<$d, $f, $write, ST_NONE> as TestFn,
                ST_WORD => tests::<$d, $f, $write, ST_WORD> as TestFn,
                _ => tests::<$d, $f, $write, ST_BYTES> as TestFn,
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
            ST_WORD => tests::<NoDepth, 7, false, ST_WORD>,
            _ => tests::<NoDepth, 7, false, ST_BYTES>,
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
    for (k, (o, &c)) in out.iter_mut().zip(src).enumerate() {
        let d = fog_coord.and_then(|(d, i0)| d.get(i0 + k)).copied().unwrap_or(z[k]);
        *o = fog.apply(c, d);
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

/// The colour loop for pixel type `P` and operation `K`.
fn color_span<P: Pixel, K: ColorKind, const DITHER: bool>(
    dst: &mut [u8],
    src: &[[u8; 4]],
    live: Option<&[u8]>,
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
            for (i, ((p, &s), &l)) in d.iter_mut().zip(src).zip(live).enumerate() {
                if l != 0 {
                    let raw = p.raw();
                    let v = K::raw(s, raw, P::FORMAT, DITHER, x0 + i as u32, y, ctx);
                    *p = P::from_raw((v & m) | (raw & !m));
                }
            }
        }
    }
}

/// Byte-order RGBA, colour replaced, every channel written: the fragment
/// colours are the stored bytes.
fn copy_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u8]>, _: u32, _: u32, _: &ColorCtx) {
    let src: &[u8] = bytemuck::cast_slice(src);
    let n = dst.len().min(src.len());
    match live {
        None => dst[..n].copy_from_slice(&src[..n]),
        Some(live) => {
            for ((d, s), &l) in dst.chunks_exact_mut(4).zip(src.chunks_exact(4)).zip(live) {
                if l != 0 {
                    d.copy_from_slice(s);
                }
            }
        }
    }
}

/// Premultiplied source-over on byte-order RGBA, every channel written,
/// exactly rounded: `d' = s + round(d · (255 − a) / 255)`, as
/// [`PremulOver`]. Two channels per 32-bit lane (pixman's way), so that the
/// loop vectorises.
fn src_over_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u8]>, _: u32, _: u32, _: &ColorCtx) {
    let Ok(d) = bytemuck::try_cast_slice_mut::<u8, [u8; 4]>(dst) else {
        return;
    };
    let n = d.len().min(src.len());
    let (d, src) = (&mut d[..n], &src[..n]);
    match live {
        None => {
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
fn straight_over_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u8]>, _: u32, _: u32, _: &ColorCtx) {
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

/// The colour loop for `format` and the state's colour operation.
fn pick_color(format: Format, state: &FragmentState) -> Option<ColorFn> {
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
            1 => return Some(src_over_rgba),
            2 => return Some(straight_over_rgba),
            _ => {}
        }
    }
    macro_rules! by_kind {
        ($p:ty, $dither:literal) => {
            match kind {
                0 => color_span::<$p, Replace, $dither> as ColorFn,
                1 => color_span::<$p, PremulOver, $dither>,
                2 => color_span::<$p, StraightOver, $dither>,
                3 => color_span::<$p, AnyBlend, $dither>,
                _ => color_span::<$p, Logic, $dither>,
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
