//! Stage 4, colour: unpack the stored pixel, blend or logic op, dither
//! and pack, colour mask, store, one loop per pixel format and colour
//! operation; source-over on byte-order RGBA in vector-friendly loops
//! and their AVX2 twins.

use super::super::{BlendState, ColorOp, FragmentState};
use super::*;
use crate::format::{self as f, Pixel};
use crate::Format;

/// A colour operation known at compile time: the raw value to store for a
/// fragment colour `src` over the stored raw value `raw`.
pub(super) trait ColorKind {
    /// Whether [`ColorKind::raw`] reads the stored value.
    const READS_DST: bool = true;
    fn raw(src: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, ctx: &ColorCtx) -> u32;
}

pub(super) struct Replace;
pub(super) struct PremulOver;
pub(super) struct StraightOver;
pub(super) struct AnyBlend;
pub(super) struct Logic;

impl ColorKind for Replace {
    const READS_DST: bool = false;
    #[inline(always)]
    fn raw(src: [u8; 4], _: u32, f: Format, dither: bool, x: u32, y: u32, _: &ColorCtx) -> u32 {
        crate::fragment::pack(f, src, dither, x, y)
    }
}

impl ColorKind for PremulOver {
    #[inline(always)]
    fn raw(s: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, _: &ColorCtx) -> u32 {
        let d = f.channels(raw);
        let inv = 255 - s[3] as u32;
        // (s·255 + d·inv + 127) / 255 = s + (d·inv + 127) / 255 exactly.
        let out = core::array::from_fn(|c| (s[c] as u32 + (d[c] as u32 * inv + 127) / 255).min(255) as u8);
        crate::fragment::pack(f, out, dither, x, y)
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
        crate::fragment::pack(f, out, dither, x, y)
    }
}

impl ColorKind for AnyBlend {
    #[inline(always)]
    fn raw(s: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, ctx: &ColorCtx) -> u32 {
        crate::fragment::pack(f, ctx.blend.apply(s, f.channels(raw)), dither, x, y)
    }
}

impl ColorKind for Logic {
    #[inline(always)]
    fn raw(s: [u8; 4], raw: u32, f: Format, dither: bool, x: u32, y: u32, ctx: &ColorCtx) -> u32 {
        ctx.rop.apply(crate::fragment::pack(f, s, dither, x, y), raw) & f.value_mask()
    }
}

/// [`color_span`] compiled for AVX2.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
pub(super) fn color_span_avx2<P: Pixel, K: ColorKind, const DITHER: bool>(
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
pub(super) fn color_span<P: Pixel, K: ColorKind, const DITHER: bool>(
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
        // Every bit written from the colour alone: the stored pixels are
        // not read.
        None if !K::READS_DST && m & P::FORMAT.value_mask() == P::FORMAT.value_mask() => {
            for (i, (p, &s)) in d.iter_mut().zip(src).enumerate() {
                *p = P::from_raw(K::raw(s, 0, P::FORMAT, DITHER, x0 + i as u32, y, ctx));
            }
        }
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
pub(super) fn copy_short(dst: &mut [u8], src: &[u8]) {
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
#[inline(always)]
pub(super) fn copy_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, _: u32, _: u32, _: &ColorCtx) {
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

/// [`copy_rgba`] compiled for AVX2: the masked copy's selects on eight
/// words a vector where the baseline has four.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
pub(super) fn copy_rgba_avx2(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, x: u32, y: u32, ctx: &ColorCtx) {
    copy_rgba(dst, src, live, x, y, ctx)
}

/// Premultiplied source-over on byte-order RGBA, every channel written,
/// exactly rounded: `d' = s + round(d · (255 − a) / 255)`, as
/// [`PremulOver`]. Two channels per 32-bit lane (pixman's way), so that the
/// loop vectorises; `round(x / 255) = (t + (t >> 8)) >> 8` with `t = x +
/// 128` for every product `x` of two bytes.
#[inline(always)]
pub(super) fn src_over_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, _: u32, _: u32, _: &ColorCtx) {
    let Ok(d) = bytemuck::try_cast_slice_mut::<u8, [u8; 4]>(dst) else {
        return;
    };
    let n = d.len().min(src.len());
    let (d, src) = (&mut d[..n], &src[..n]);
    match live {
        #[cfg(rasterops_sse2)]
        None => {
            let src_bytes: &[u8] = bytemuck::cast_slice(src);
            let done = super::sse2::src_over_row(bytemuck::cast_slice_mut(d), src_bytes);
            for (p, s) in d[done..].iter_mut().zip(&src[done..]) {
                *p = over_premul_word(u32::from_le_bytes(*s), u32::from_le_bytes(*p)).to_le_bytes();
            }
        }
        #[cfg(not(rasterops_sse2))]
        None => {
            let (body, tail) = d.split_at_mut(n / 4 * 4);
            for (p, s) in body.chunks_exact_mut(4).zip(src.chunks_exact(4)) {
                let p: &mut [[u8; 4]; 4] = p.try_into().unwrap_or_else(|_| unreachable!());
                let s: &[[u8; 4]; 4] = s.try_into().unwrap_or_else(|_| unreachable!());
                *p = bytemuck::cast(over_words4(bytemuck::cast(*s), bytemuck::cast(*p)));
            }
            for (p, s) in tail.iter_mut().zip(&src[n / 4 * 4..]) {
                *p = over_premul_word(u32::from_le_bytes(*s), u32::from_le_bytes(*p)).to_le_bytes();
            }
        }
        Some(live) => {
            let live = &live[..n.min(live.len())];
            let whole = live.len() / 4 * 4;
            let (body, tail) = d.split_at_mut(whole);
            for ((p, s), l) in body
                .chunks_exact_mut(4)
                .zip(src.chunks_exact(4))
                .zip(live.chunks_exact(4))
            {
                let p: &mut [[u8; 4]; 4] = p.try_into().unwrap_or_else(|_| unreachable!());
                let s: &[[u8; 4]; 4] = s.try_into().unwrap_or_else(|_| unreachable!());
                let old: [u32; 4] = bytemuck::cast(*p);
                let o = over_words4(bytemuck::cast(*s), old);
                let keep: [u32; 4] = core::array::from_fn(|i| if l[i] != 0 { o[i] } else { old[i] });
                *p = bytemuck::cast(keep);
            }
            for ((p, s), &l) in tail.iter_mut().zip(&src[whole..]).zip(&live[whole..]) {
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
pub(super) fn straight_over_rgba(dst: &mut [u8], src: &[[u8; 4]], live: Option<&[u32]>, _: u32, _: u32, _: &ColorCtx) {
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
pub(super) fn div255_lanes(v: u32) -> u32 {
    // round(x/255) = (x + 128 + ((x + 128) >> 8)) >> 8 for x ≤ 255·255.
    let t = v + 0x0080_0080;
    ((t + ((t >> 8) & 0x00ff_00ff)) >> 8) & 0x00ff_00ff
}

/// [`over_premul_word`] on 16 bytes (four pixels) at once, `inv` each
/// byte's 255 − source alpha, in 16-bit lanes the way SSE2 and NEON
/// compute it: d·inv/255 rounded as `(t + 128)·257 >> 16`, a high-half
/// multiply (for t ≤ 255² the same as `div255_lanes`), then a saturating
/// add. (The shift form `(t + t/256)/256` gives the same bits but the
/// compiler kept this loop scalar with it: 2.3 against 0.27 ns/px.)
#[inline(always)]
pub(super) fn over_bytes16(d: [u8; 16], s: [u8; 16], inv: [u16; 16]) -> [u8; 16] {
    #[cfg(rasterops_sse2)]
    return super::sse2::over_bytes16(d, s, inv);
    #[cfg(not(rasterops_sse2))]
    over_bytes16_portable(d, s, inv)
}

/// [`over_bytes16`] in portable code (the lanes NEON and simd128 have).
#[cfg(any(test, not(rasterops_sse2)))]
#[inline(always)]
pub(super) fn over_bytes16_portable(d: [u8; 16], s: [u8; 16], inv: [u16; 16]) -> [u8; 16] {
    let mut o = [0u8; 16];
    for k in 0..16 {
        let t = d[k] as u16 * inv[k] + 128;
        o[k] = (((t as u32) * 257) >> 16) as u8;
    }
    core::array::from_fn(|k| o[k].saturating_add(s[k]))
}

/// [`over_premul_word`] of four pixels, written for 128-bit lanes with no
/// byte shuffle and no 32-bit multiply (neither of which SSE2 has): each
/// pixel's 255 − alpha is spread over both 16-bit halves of its word by
/// shifts, the red-blue and green-alpha halves are multiplied in 16-bit
/// lanes and divided as [`over_bytes16`] does (the same bits as
/// `div255_lanes` for these products), then added with saturation.
#[inline(always)]
pub(super) fn over_words4(s: [u32; 4], d: [u32; 4]) -> [u32; 4] {
    #[cfg(rasterops_sse2)]
    return super::sse2::over_words4(s, d);
    #[cfg(not(rasterops_sse2))]
    over_words4_portable(s, d)
}

/// [`over_words4`] in portable code.
#[cfg(any(test, not(rasterops_sse2)))]
#[inline(always)]
pub(super) fn over_words4_portable(s: [u32; 4], d: [u32; 4]) -> [u32; 4] {
    let (s, d): ([u8; 16], [u8; 16]) = (bytemuck::cast(s), bytemuck::cast(d));
    let half = |h: usize| -> [u8; 8] {
        let s16: [u16; 8] = core::array::from_fn(|k| s[8 * h + k] as u16);
        let d16: [u16; 8] = core::array::from_fn(|k| d[8 * h + k] as u16);
        let inv: [u16; 8] = core::array::from_fn(|k| 255 - s16[(k & 4) | 3]);
        core::array::from_fn(|k| {
            // t/255 rounded as `div255_lanes` does, all in 16 bits
            // (t + t/256 ≤ 65 407).
            let t = d16[k] * inv[k] + 128;
            let q = (t + (t >> 8)) >> 8;
            (q + s16[k]).min(255) as u8
        })
    };
    let (lo, hi) = (half(0), half(1));
    bytemuck::cast(core::array::from_fn::<u8, 16, _>(
        |k| if k < 8 { lo[k] } else { hi[k - 8] },
    ))
}

/// One premultiplied-over pixel, channels in the bytes of the words
/// (their order does not matter, alpha is byte 3).
#[inline(always)]
pub(super) fn over_premul_word(s: u32, d: u32) -> u32 {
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

/// A loop that composites one premultiplied colour over every pixel of
/// some rows of byte-order RGBA: [`src_over_rgba`] with the source known
/// to be the same everywhere. One call for all the rows, so that the
/// colour's vectors are made once and a 64-pixel row pays no call.
pub(crate) type SolidFn = unsafe fn(rows: SolidRows<'_>, rgba: [u8; 4]);

/// Rows of a plane: row `r` is `bytes[r · stride ..][span]`, for `r`
/// below `rows` (a row past the end of `bytes` is skipped).
pub(crate) struct SolidRows<'a> {
    pub bytes: &'a mut [u8],
    pub stride: usize,
    pub span: core::ops::Range<usize>,
    pub rows: usize,
}

impl SolidRows<'_> {
    #[inline(always)]
    fn each(self, mut f: impl FnMut(&mut [u8])) {
        for r in 0..self.rows {
            let o = r * self.stride;
            if let Some(row) = self.bytes.get_mut(o + self.span.start..o + self.span.end) {
                f(row);
            }
        }
    }
}

/// The solid-colour loop of `fill_rect` for `state` on `format`, where one
/// exists: premultiplied source-over into byte-order RGBA with every
/// channel written and nothing else per fragment (no fog, no alpha to
/// coverage; a fill has no depth or stencil plane).
pub(crate) fn solid_over(format: Format, state: &FragmentState) -> Option<SolidFn> {
    let plain = state.color == ColorOp::Blend(BlendState::premultiplied_over())
        && state.color_mask == [true; 4]
        && super::no_stage_but_colour(state)
        && matches!(format, Format::Rgba8888 | Format::Rgba8888Premul);
    plain.then(|| twin!(has_avx2(), solid_over_rgba, solid_over_rgba_avx2, [], SolidFn))
}

/// [`SolidFn`] without SIMD: [`over_premul_word`] of each pixel.
pub(super) fn solid_over_rgba(rows: SolidRows<'_>, rgba: [u8; 4]) {
    rows.each(|row| solid_over_row(row, rgba))
}

#[inline(always)]
fn solid_over_row(row: &mut [u8], rgba: [u8; 4]) {
    #[cfg(rasterops_sse2)]
    let row = {
        let done = super::sse2::solid_over_row(row, rgba);
        &mut row[done..]
    };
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
pub(super) fn solid_over_rgba_avx2(rows: SolidRows<'_>, rgba: [u8; 4]) {
    rows.each(|row| solid_over_row_avx2(row, rgba))
}

#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
#[inline]
fn solid_over_row_avx2(row: &mut [u8], rgba: [u8; 4]) {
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
    solid_over_row(tail, rgba)
}

/// The colour loop for `format` and the state's colour operation.
pub(super) fn pick_color(format: Format, state: &FragmentState, avx2: bool) -> Option<ColorFn> {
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
            0 => return Some(twin!(avx2, copy_rgba, copy_rgba_avx2, [], ColorFn)),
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
pub(super) fn src_over_rgba_avx2(
    dst: &mut [u8],
    src: &[[u8; 4]],
    live: Option<&[u32]>,
    x: u32,
    y: u32,
    ctx: &ColorCtx,
) {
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
pub(super) fn straight_over_rgba_avx2(
    dst: &mut [u8],
    src: &[[u8; 4]],
    live: Option<&[u32]>,
    x: u32,
    y: u32,
    ctx: &ColorCtx,
) {
    straight_over_rgba(dst, src, live, x, y, ctx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec::Vec;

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

    /// The four-pixel source-over against the one-pixel word rule on
    /// random words and every alpha with the channel extremes (including
    /// premultiplied channels above alpha, which saturate).
    #[test]
    fn four_pixel_over_is_the_word_rule() {
        let mut next = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15u64);
        let check = |s: [u32; 4], d: [u32; 4]| {
            let want: [u32; 4] = core::array::from_fn(|i| over_premul_word(s[i], d[i]));
            assert_eq!(over_words4(s, d), want, "s {s:08x?} d {d:08x?}");
        };
        for a in 0..=255u32 {
            for c in [0u32, 1, 127, 128, 254, 255] {
                let px = |a: u32, c: u32| a << 24 | c << 16 | c << 8 | c;
                check(
                    [px(a, c), px(a, 255), px(255 - a, c), px(a, 0)],
                    [px(c, 255 - c), px(255, 255), px(0, 0), px(a, c)],
                );
            }
        }
        for _ in 0..20_000 {
            check(
                core::array::from_fn(|_| next() as u32),
                core::array::from_fn(|_| next() as u32),
            );
        }
    }

    /// The row loop of source-over, every length to 40 with random
    /// premultiplied and saturating pixels, against the word rule pixel by
    /// pixel, and nothing written past the row.
    #[test]
    fn source_over_rows_are_the_word_rule() {
        let mut next = crate::test_rng::xorshift(0x2545_f491_4f6c_dd1du64);
        let ctx = ColorCtx {
            blend: BlendState::premultiplied_over(),
            rop: Rop::COPY,
            raw_mask: !0,
        };
        for n in 0..=40usize {
            for _ in 0..50 {
                let src: Vec<[u8; 4]> = (0..n).map(|_| (next() as u32).to_le_bytes()).collect();
                let start: Vec<u8> = (0..4 * n + 8).map(|_| next() as u8).collect();
                let mut got = start.clone();
                src_over_rgba(&mut got[..4 * n], &src, None, 0, 0, &ctx);
                let mut want = start.clone();
                for (p, s) in want[..4 * n].chunks_exact_mut(4).zip(&src) {
                    let d = u32::from_le_bytes([p[0], p[1], p[2], p[3]]);
                    p.copy_from_slice(&over_premul_word(u32::from_le_bytes(*s), d).to_le_bytes());
                }
                assert_eq!(got, want, "n {n}");
            }
        }
    }

    /// The 16-byte over (the solid fill's step), wherever it is compiled
    /// apart from the portable form, against the portable form on every
    /// alpha and every destination byte.
    #[test]
    fn sixteen_byte_over_is_the_portable_form() {
        for a in 0..=255u16 {
            let inv = [255 - a; 16];
            for d0 in (0..=255u8).step_by(16) {
                let d: [u8; 16] = core::array::from_fn(|k| d0.wrapping_add(k as u8));
                let s: [u8; 16] = core::array::from_fn(|k| (a as u8).wrapping_add(k as u8 * 17));
                assert_eq!(
                    over_bytes16(d, s, inv),
                    over_bytes16_portable(d, s, inv),
                    "a {a} d {d:?}"
                );
                let sw: [u32; 4] = bytemuck::cast(s);
                let dw: [u32; 4] = bytemuck::cast(d);
                assert_eq!(over_words4(sw, dw), over_words4_portable(sw, dw), "a {a} d {d:?}");
            }
        }
    }
}
