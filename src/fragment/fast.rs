//! Fast paths of the fragment stage, each tested against the general
//! per-fragment loop in `mod.rs` (tests/fragment_fast.rs). They apply only
//! to byte-order-RGBA targets (`Rgba8888`, `Rgba8888Premul`), where a
//! span's colours are already the stored bytes.

use super::{BlendState, ColorOp, CompareFunc, DepthFormat, DepthStencil, FragmentState, Span};
use crate::{Format, Rect, StorageMut, Surface};

/// Runs `span` through a fast path if one applies; false if none does.
pub(super) fn try_span<C: StorageMut>(
    color: &mut Surface<C>,
    ds: Option<&mut DepthStencil>,
    span: &Span<'_>,
    state: &FragmentState,
    row: Rect,
) -> bool {
    if !matches!(color.format(), Format::Rgba8888 | Format::Rgba8888Premul)
        || state.fog.is_some()
        || state.color_mask != [true; 4]
        || span.coverage.is_some()
    {
        return false;
    }
    let (x0, n) = (row.x as usize, row.w as usize);
    let i0 = (row.x as i64 - span.x as i64) as usize;
    let src = bytemuck::cast_slice::<[u8; 4], u8>(&span.color[i0..i0 + n]);
    let y = row.y as u32;
    let planes_off = state.stencil.is_none() && state.depth.is_none();
    let Some(line) = color.row_mut(y) else {
        return false;
    };
    let dst = &mut line[x0 * 4..(x0 + n) * 4];
    if planes_off || ds.is_none() {
        match state.color {
            ColorOp::Replace => dst.copy_from_slice(src),
            ColorOp::Blend(b) if b == BlendState::premultiplied_over() => src_over_premul(dst, src),
            ColorOp::Blend(b) => {
                for (d, s) in dst.chunks_exact_mut(4).zip(src.chunks_exact(4)) {
                    let out = b.apply([s[0], s[1], s[2], s[3]], [d[0], d[1], d[2], d[3]]);
                    d.copy_from_slice(&out);
                }
            }
            ColorOp::Logic(_) => return false,
        }
        return true;
    }
    // Depth test only, D32F, colour replaced: a branch-free select per
    // fragment, specialised for the compare function.
    let (Some(ds), Some(depth), None, ColorOp::Replace) = (ds, state.depth, state.stencil, state.color) else {
        return false;
    };
    if ds.format() != DepthFormat::D32F || ds.samples() != 1 {
        return false;
    }
    let Some(z) = span.depth.and_then(|d| d.get(i0..i0 + n)) else {
        return false;
    };
    let start = ds.index(row.x as u32, y, 0);
    let words = &mut ds.words_mut()[start..start + n];
    macro_rules! go {
        ($($f:ident),*) => {
            match depth.func {
                $(CompareFunc::$f => depth_span::<{ CompareFunc::$f as u8 }>(dst, src, words, z, depth.write),)*
            }
        };
    }
    go!(Never, Less, Equal, LessEqual, Greater, NotEqual, GreaterEqual, Always);
    true
}

/// Premultiplied source-over on RGBA8 bytes, exactly rounded:
/// `d' = s + round(d · (255 − a) / 255)` per channel (the `s·255/255` term
/// is exact, so this is the correctly rounded GL result).
fn src_over_premul(dst: &mut [u8], src: &[u8]) {
    for (d, s) in dst.chunks_exact_mut(4).zip(src.chunks_exact(4)) {
        let inv = 255 - s[3] as u16;
        for c in 0..4 {
            let t = d[c] as u16 * inv + 127;
            d[c] = (s[c] as u16 + t / 255).min(255) as u8;
        }
    }
}

#[inline(always)]
fn depth_span<const F: u8>(dst: &mut [u8], src: &[u8], words: &mut [u32], z: &[f32], write: bool) {
    // Two loops: a read-only depth test must not store the depth words
    // back (that would dirty every cache line of the plane).
    if write {
        depth_span_as::<F, true>(dst, src, words, z)
    } else {
        depth_span_as::<F, false>(dst, src, words, z)
    }
}

#[inline(always)]
fn depth_span_as<const F: u8, const WRITE: bool>(dst: &mut [u8], src: &[u8], words: &mut [u32], z: &[f32]) {
    let cmp = |a: f32, b: f32| -> bool {
        match F {
            0 => false,
            1 => a < b,
            2 => a == b,
            3 => a <= b,
            4 => a > b,
            5 => a != b,
            6 => a >= b,
            _ => true,
        }
    };
    let d32: &mut [[u8; 4]] = bytemuck::cast_slice_mut(dst);
    let s32: &[[u8; 4]] = bytemuck::cast_slice(src);
    let n = d32.len().min(s32.len()).min(words.len()).min(z.len());
    let (d32, s32, words, z) = (&mut d32[..n], &s32[..n], &mut words[..n], &z[..n]);
    for i in 0..n {
        let (d, s, w, z) = (&mut d32[i], &s32[i], &mut words[i], z[i]);
        // Quantise as D32F does: clamp to [0, 1], NaN to 0 (max drops NaN,
        // where clamp would keep it).
        #[allow(clippy::manual_clamp)]
        let zq = z.max(0.0).min(1.0);
        let old = f32::from_bits(*w);
        let pass = cmp(zq, old);
        let m = 0u32.wrapping_sub(pass as u32);
        if WRITE {
            *w = (zq.to_bits() & m) | (*w & !m);
        }
        let c = (u32::from_ne_bytes(*s) & m) | (u32::from_ne_bytes(*d) & !m);
        *d = c.to_ne_bytes();
    }
}
