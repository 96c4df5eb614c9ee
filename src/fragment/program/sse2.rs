//! The source-over kernels of [`colour`](super::colour) in SSE2, the
//! x86-64 baseline: the same arithmetic as the portable four-pixel forms,
//! written out because the compiler does not find the 16-bit lane form of
//! the portable code on its own (it unpacks to 32-bit lanes and multiplies
//! there, with no `pmullw`/`pmulhuw`). NEON and simd128 builds keep the
//! portable code; the tests compare the two on every alpha.

use core::arch::x86_64::*;

/// `d · inv / 255` rounded, in the low byte of each 16-bit lane (each
/// `d`, `inv` ≤ 255): `(t + 128) · 257 >> 16`, one low and one high-half
/// multiply.
#[inline(always)]
fn scale16(d: __m128i, inv: __m128i) -> __m128i {
    // SAFETY (each block of this file): SSE2 is part of x86-64 itself,
    // every x86-64 CPU has it; no pointer is read or written.
    unsafe {
        let t = _mm_add_epi16(_mm_mullo_epi16(d, inv), _mm_set1_epi16(128));
        _mm_mulhi_epu16(t, _mm_set1_epi16(257))
    }
}

/// [`super::colour::over_words4`]: four premultiplied pixels over four,
/// alpha in byte 3 of each word.
#[inline(always)]
pub(super) fn over_words4(s: [u32; 4], d: [u32; 4]) -> [u32; 4] {
    bytemuck::cast(over_even_odd(bytemuck::cast(s), bytemuck::cast(d)))
}

/// [`super::colour::over_bytes16`]: 16 bytes over 16 with each byte's
/// 255 − alpha given.
#[inline(always)]
pub(super) fn over_bytes16(d: [u8; 16], s: [u8; 16], inv: [u16; 16]) -> [u8; 16] {
    bytemuck::cast(over_unpacked(bytemuck::cast(d), bytemuck::cast(inv), bytemuck::cast(s)))
}

/// `s + d · inv / 255` per byte, saturating, `inv` the 16-bit factors of
/// the low and the high eight bytes of `d`.
#[inline(always)]
fn over_unpacked(d: __m128i, [inv_lo, inv_hi]: [__m128i; 2], s: __m128i) -> __m128i {
    // SAFETY: as in `scale16`.
    unsafe {
        let zero = _mm_setzero_si128();
        let lo = scale16(_mm_unpacklo_epi8(d, zero), inv_lo);
        let hi = scale16(_mm_unpackhi_epi8(d, zero), inv_hi);
        _mm_adds_epu8(_mm_packus_epi16(lo, hi), s)
    }
}

/// Premultiplied source-over of a row of `n` = `dst.len() / 4` pixels from
/// `src` (as many bytes), eight pixels a step, even and odd bytes in
/// 16-bit lanes without unpacking (pixman's way); returns how many
/// pixels it did (a multiple of 8), the caller does the rest.
#[inline(always)]
pub(super) fn src_over_row(dst: &mut [u8], src: &[u8]) -> usize {
    let n = dst.len().min(src.len()) / 32 * 32;
    for (d, s) in dst[..n].chunks_exact_mut(32).zip(src[..n].chunks_exact(32)) {
        // SAFETY: `d` and `s` are 32 bytes each (chunks_exact): two
        // unaligned 16-byte loads and stores inside them; SSE2 as above.
        unsafe {
            let (dp, sp) = (d.as_mut_ptr().cast::<__m128i>(), s.as_ptr().cast::<__m128i>());
            for k in 0..2 {
                let out = over_even_odd(_mm_loadu_si128(sp.add(k)), _mm_loadu_si128(dp.add(k)));
                _mm_storeu_si128(dp.add(k), out);
            }
        }
    }
    n / 4
}

/// Four pixels of [`super::colour::over_premul_word`], the even bytes (R,
/// B) and the odd (G, A) each in the low byte of a 16-bit lane.
#[inline(always)]
fn over_even_odd(s: __m128i, d: __m128i) -> __m128i {
    // SAFETY: as in `scale16`.
    unsafe {
        let low = _mm_set1_epi16(0xff);
        let a = _mm_srli_epi32::<24>(s);
        let inv = _mm_xor_si128(_mm_or_si128(a, _mm_slli_epi32::<16>(a)), low);
        let even = scale16(_mm_and_si128(d, low), inv);
        let odd = scale16(_mm_srli_epi16::<8>(d), inv);
        _mm_adds_epu8(_mm_or_si128(even, _mm_slli_epi16::<8>(odd)), s)
    }
}

/// One premultiplied colour over a row of byte-order RGBA, 16 pixels a
/// step (the source and its 255 − alpha hoisted out of the loop); returns
/// how many bytes it did (a multiple of 64), the caller does the rest.
#[inline(always)]
pub(super) fn solid_over_row(row: &mut [u8], rgba: [u8; 4]) -> usize {
    let n = row.len() / 64 * 64;
    // SAFETY: as in `scale16`.
    let (s, inv) = unsafe {
        (
            _mm_set1_epi32(i32::from_le_bytes(rgba)),
            _mm_set1_epi16(255 - rgba[3] as i16),
        )
    };
    for d in row[..n].chunks_exact_mut(64) {
        // SAFETY: `d` is 64 bytes (chunks_exact): four unaligned 16-byte
        // loads and stores inside it; SSE2 as above.
        unsafe {
            let p = d.as_mut_ptr().cast::<__m128i>();
            for k in 0..4 {
                let v = _mm_loadu_si128(p.add(k));
                _mm_storeu_si128(p.add(k), over_unpacked(v, [inv, inv], s));
            }
        }
    }
    n
}
