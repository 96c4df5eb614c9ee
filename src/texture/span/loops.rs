//! The loops over one level: texel indices, fetches and the bilinear
//! blends, over arrays the compiler vectorises, for each wrap the span
//! sampler takes.

use super::{simd, BilinearScratch};
use crate::texture::{lerp8, wrap_index, Level, Sampler, Wrap};

/// `x as i32` for `x` inside i32's range, as the plain truncating
/// conversion, which vectorizes where the saturating `as` does not.
/// Outside the range (or NaN) the result is clamped, not `as`'s: callers
/// check their range first.
#[inline(always)]
pub(in crate::texture) fn to_i32(x: f32) -> i32 {
    // max/min return the non-NaN operand: c is a number in range (clamp
    // would pass NaN through).
    #[allow(clippy::manual_clamp)]
    let c = x.max(-2_147_483_648.0).min(2_147_483_520.0);
    // SAFETY: c is not NaN and lies in [−2^31, 2^31 − 128], where the
    // conversion is defined.
    unsafe { c.to_int_unchecked::<i32>() }
}

/// `floorf(x) as i64`, truncated to i32, for |x| < 2^31 (see [`to_i32`]).
#[inline(always)]
fn floor_i32(x: f32) -> i32 {
    let t = to_i32(x);
    t - i32::from(t as f32 > x)
}

/// Nearest texels of a power-of-two, repeating level, or with `CLAMP` of
/// any level clamped to its edges on both axes (as [`nearest_wrapped`]).
#[inline(always)]
pub(super) fn nearest_piece<const CLAMP: bool>(l: &Level, u: &[f32], v: &[f32], out: &mut [u32]) {
    let (wf, hf) = (l.width as f32, l.height as f32);
    let (mw, mh, shift) = (l.width - 1, l.height - 1, l.width.trailing_zeros());
    let (wi, hi) = (l.width as i32 - 1, l.height as i32 - 1);
    let n = out.len();
    let (u, v) = (&u[..n], &v[..n]);
    for i in 0..n {
        // The float sampler's floor, then the repeat mask (only the low
        // bits of the texel index matter), or the clamp to the edges.
        let (x, y) = (floor_i32(u[i] * wf), floor_i32(v[i] * hf));
        out[i] = if CLAMP {
            y.clamp(0, hi) as u32 * l.width + x.clamp(0, wi) as u32
        } else {
            ((y as u32 & mh) << shift) | (x as u32 & mw)
        };
    }
    // Every level holds at least width × height texels (its constructors
    // check).
    let t = &l.texels[..l.width as usize * l.height as usize];
    // SAFETY: every index above is masked or clamped into the level, so
    // below width × height = t.len().
    unsafe { simd::texels(t, [out]) }
}

/// Bilinear samples of a power-of-two, repeating level (or with `CLAMP`,
/// of any level clamped to its edges on both axes), in 1/256 texel
/// weights: texel centres at half texels, the four around a point blended
/// by the 1/256 fractions of its position between them. The same indices
/// and weights as [`bilinear_wrapped`] for those wraps.
#[inline(always)]
pub(super) fn bilinear_piece<const N: usize, const CLAMP: bool>(
    l: &Level,
    u: &[f32],
    v: &[f32],
    out: &mut [u32],
    sc: &mut BilinearScratch<N>,
) {
    // The points, and the lanes the blends may run over (`padded`).
    let lanes = out.len().min(N);
    let n = u.len().min(v.len()).min(lanes);
    let (wf, hf) = (l.width as f32, l.height as f32);
    let (mw, mh, shift) = (l.width - 1, l.height - 1, l.width.trailing_zeros());
    let BilinearScratch {
        fx,
        fy,
        right,
        bottom,
        corner,
        ..
    } = sc;
    let (u, v) = (&u[..n], &v[..n]);
    // Texel indices of the four corners (row · 2^shift | column, each
    // masked to the level; or row · width + column, each clamped to it),
    // then the texels in their place.
    let (wi, hi) = (l.width as i32 - 1, l.height as i32 - 1);
    for i in 0..n {
        let x = to_i32(u[i] * wf * 256.0 - 128.0);
        let y = to_i32(v[i] * hf * 256.0 - 128.0);
        fx[i] = (x & 255) as u32;
        fy[i] = (y & 255) as u32;
        if CLAMP {
            let (cx, cy) = (x >> 8, y >> 8);
            let (c0, c1) = (cx.clamp(0, wi) as u32, (cx + 1).clamp(0, wi) as u32);
            let (r0, r1) = (cy.clamp(0, hi) as u32 * l.width, (cy + 1).clamp(0, hi) as u32 * l.width);
            out[i] = r0 + c0;
            right[i] = r0 + c1;
            bottom[i] = r1 + c0;
            corner[i] = r1 + c1;
        } else {
            let (c0, r0) = ((x >> 8) as u32 & mw, (y >> 8) as u32 & mh);
            let (c1, r1) = ((c0 + 1) & mw, (r0 + 1) & mh);
            out[i] = (r0 << shift) | c0;
            right[i] = (r0 << shift) | c1;
            bottom[i] = (r1 << shift) | c0;
            corner[i] = (r1 << shift) | c1;
        }
    }
    // Every level of a texture holds at least width × height texels (its
    // constructors check), so this never panics; it bounds the reads below.
    let t = &l.texels[..l.width as usize * l.height as usize];
    // SAFETY: every index was built above as (r << shift) | c with
    // r ≤ height − 1 and c ≤ width − 1 = 2^shift − 1 (the masks), or as
    // r · width + c with r and c clamped to the same, so each is at most
    // width · height − 1 < t.len().
    unsafe { simd::texels(t, [&mut out[..n], &mut right[..n], &mut bottom[..n], &mut corner[..n]]) };
    // The three blends in one pass over the arrays; a short run, padded
    // to whole vectors, is one or two vector passes.
    simd::bilinear_blends(out, [right, bottom, corner], [fx, fy], lanes, n);
}

/// Nearest texels of any level under any wrap but the border's (the
/// float sampler's): the same floor, then `wrap_index` on each axis.
pub(super) fn nearest_wrapped(l: &Level, u: &[f32], v: &[f32], s: &Sampler, out: &mut [u32]) {
    let (wf, hf) = (l.width as f32, l.height as f32);
    for ((o, &u), &v) in out.iter_mut().zip(u).zip(v) {
        let x = wrap_index(floor_i32(u * wf) as i64, l.width, s.wrap_s).unwrap_or(0);
        let y = wrap_index(floor_i32(v * hf) as i64, l.height, s.wrap_t).unwrap_or(0);
        *o = u32::from_le_bytes(l.at(x, y));
    }
}

/// [`bilinear_piece`] for any level under any wrap but the border's: the
/// same 1/256 positions, each corner's column and row through
/// `wrap_index`.
pub(super) fn bilinear_wrapped(l: &Level, u: &[f32], v: &[f32], s: &Sampler, out: &mut [u32]) {
    let (wf, hf) = (l.width as f32, l.height as f32);
    let pair = |k: i32, size: u32, wrap: Wrap| {
        let at = |i: i64| wrap_index(i, size, wrap).unwrap_or(0);
        (at((k >> 8) as i64), at((k >> 8) as i64 + 1))
    };
    for ((o, &u), &v) in out.iter_mut().zip(u).zip(v) {
        let x = to_i32(u * wf * 256.0 - 128.0);
        let y = to_i32(v * hf * 256.0 - 128.0);
        let ((c0, c1), (r0, r1)) = (pair(x, l.width, s.wrap_s), pair(y, l.height, s.wrap_t));
        let at = |c: u32, r: u32| u32::from_le_bytes(l.at(c, r));
        let top = lerp8(at(c0, r0), at(c1, r0), (x & 255) as u32);
        let bottom = lerp8(at(c0, r1), at(c1, r1), (x & 255) as u32);
        *o = lerp8(top, bottom, (y & 255) as u32);
    }
}
