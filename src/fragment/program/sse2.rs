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
    let (sv, dv): (__m128i, __m128i) = (bytemuck::cast(s), bytemuck::cast(d));
    // SAFETY: as in `scale16`.
    unsafe {
        let zero = _mm_setzero_si128();
        // 255 − alpha in both 16-bit halves of each pixel's word, then
        // each word twice: the four 16-bit lanes of its unpacked pixel.
        let a = _mm_srli_epi32::<24>(sv);
        let inv = _mm_xor_si128(_mm_or_si128(a, _mm_slli_epi32::<16>(a)), _mm_set1_epi16(0xff));
        let (inv_lo, inv_hi) = (_mm_unpacklo_epi32(inv, inv), _mm_unpackhi_epi32(inv, inv));
        let lo = scale16(_mm_unpacklo_epi8(dv, zero), inv_lo);
        let hi = scale16(_mm_unpackhi_epi8(dv, zero), inv_hi);
        bytemuck::cast(_mm_adds_epu8(_mm_packus_epi16(lo, hi), sv))
    }
}

/// [`super::colour::over_bytes16`]: 16 bytes over 16 with each byte's
/// 255 − alpha given.
#[inline(always)]
pub(super) fn over_bytes16(d: [u8; 16], s: [u8; 16], inv: [u16; 16]) -> [u8; 16] {
    let dv: __m128i = bytemuck::cast(d);
    let [inv_lo, inv_hi]: [__m128i; 2] = bytemuck::cast(inv);
    // SAFETY: as in `scale16`.
    unsafe {
        let zero = _mm_setzero_si128();
        let lo = scale16(_mm_unpacklo_epi8(dv, zero), inv_lo);
        let hi = scale16(_mm_unpackhi_epi8(dv, zero), inv_hi);
        bytemuck::cast(_mm_adds_epu8(_mm_packus_epi16(lo, hi), bytemuck::cast(s)))
    }
}
