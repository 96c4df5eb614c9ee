//! The byte-stream shifter for packed rows (1, 2, 4 bpp) at any bit
//! offset: 64 bytes at a time through a stack buffer, with its AVX2 and
//! AVX-512 twins.

use crate::kernel::{rop_kernel, rop_kernel_masked};
use crate::packed::{edge_masks, source_offset};
use crate::plane::{Plane, PlaneMut};
use crate::{Rect, Rop};

/// The source stream shifted by a constant number of bits into the
/// destination's alignment, 64 bytes at a time through a stack buffer, and
/// combined by the mode's kernel; the partial first and last bytes are
/// merged under their edge masks. The widest twin the CPU has.
pub(super) fn packed_rows(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx512() {
        // SAFETY: the CPU has just been found to have AVX-512 BW (and so
        // AVX2).
        return unsafe { packed_rows_avx512(dst, rect, src, sx, sy, rop) };
    }
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        // SAFETY: the CPU has just been found to have AVX2.
        return unsafe { packed_rows_avx2(dst, rect, src, sx, sy, rop) };
    }
    packed_rows_body::<false, false>(dst, rect, src, sx, sy, rop)
}

/// [`packed_rows`] compiled for AVX2, with the AVX2 shifter inlined.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn packed_rows_avx2(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    packed_rows_body::<true, false>(dst, rect, src, sx, sy, rop)
}

/// [`packed_rows`] with the 64-byte AVX-512 shifter.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2,avx512f,avx512bw")]
fn packed_rows_avx512(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    packed_rows_body::<true, true>(dst, rect, src, sx, sy, rop)
}

#[inline(always)]
fn packed_rows_body<const AVX2: bool, const WIDE: bool>(
    dst: &PlaneMut,
    rect: Rect,
    src: &Plane,
    sx: u32,
    sy: u32,
    rop: Rop,
) {
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, snb) = src.rows(sx, sy, rect.w, rect.h);
    let crate::plane::RowSpan { phase: dphase, .. } = dst.span(rect.x as u32, rect.y as u32, rect.w);
    let crate::plane::RowSpan { phase: sphase, .. } = src.span(sx, sy, rect.w);
    let msb = dst.format.msb_first();
    let bits = rect.w as usize * dst.format.bits_per_pixel() as usize;
    let (first_m, last_m) = edge_masks(msb, dphase, bits, nb);
    let kern = rop_kernel(rop);
    let masked = rop_kernel_masked(rop);
    let (k0, sh) = source_offset(sphase, dphase);
    let mut buf = [0u8; 64];
    for r in 0..rect.h as usize {
        // SAFETY: rows 0 and h-1 of both planes were bounds-checked, rows
        // between lie between them, and the caller checked that the source
        // does not overlap the destination.
        let (d, s) = unsafe {
            (
                core::slice::from_raw_parts_mut(dst.ptr.add(d0 + r * dst.stride), nb),
                core::slice::from_raw_parts(src.ptr.add(s0 + r * src.stride), snb),
            )
        };
        let e0 = shifted_byte(s, k0, sh, msb);
        if rop == Rop::COPY {
            d[0] = (e0 & first_m) | (d[0] & !first_m);
        } else {
            masked(&mut d[..1], &[e0], &[first_m]);
        }
        if nb > 1 {
            let e1 = shifted_byte(s, k0 + nb as isize - 1, sh, msb);
            let l = nb - 1;
            if rop == Rop::COPY {
                d[l] = (e1 & last_m) | (d[l] & !last_m);
            } else {
                masked(&mut d[l..], &[e1], &[last_m]);
            }
        }
        if nb <= 2 {
            continue;
        }
        // The middle: every bit it needs lies inside the source span, so
        // bytes k0+j and k0+j+1 exist for 1 <= j <= nb-2 (k0 >= -1).
        let mid = &mut d[1..nb - 1];
        let at = (k0 + 1) as usize;
        let x = &s[at..at + mid.len()];
        if sh == 0 {
            kern(mid, x);
            continue;
        }
        if rop == Rop::COPY {
            shift_pair::<AVX2, WIDE>(mid, s, at, sh, msb);
        } else {
            for (c, m) in mid.chunks_mut(64).enumerate() {
                let t = &mut buf[..m.len()];
                shift_pair::<AVX2, WIDE>(t, s, at + 64 * c, sh, msb);
                kern(m, t);
            }
        }
    }
}

/// Source stream byte `k` shifted by `sh` bits into the destination's
/// alignment (bytes outside `s` read as zero: the edge bytes may reach
/// one past either end).
fn shifted_byte(s: &[u8], k: isize, sh: u32, msb: bool) -> u8 {
    let get = |i: isize| {
        if i >= 0 && (i as usize) < s.len() {
            s[i as usize]
        } else {
            0
        }
    };
    let (x, y) = (get(k), get(k + 1));
    if sh == 0 {
        x
    } else if msb {
        (x << sh) | (y >> (8 - sh))
    } else {
        (x >> sh) | (y << (8 - sh))
    }
}

/// `o[j]` = source bytes `s[at + j]` and `s[at + j + 1]` shifted by `sh`
/// (1..=7) bits, for the `j` whose bytes `s` holds (`s` needs `at +
/// o.len() + 1` bytes for all of them).
#[inline(always)]
fn shift_pair<const AVX2: bool, const WIDE: bool>(o: &mut [u8], s: &[u8], at: usize, sh: u32, msb: bool) {
    let n = o.len().min(s.len().saturating_sub(at + 1));
    #[cfg(rasterops_x86)]
    if WIDE && n >= 64 {
        // SAFETY: WIDE is true only inside `packed_rows_avx512`, which runs
        // only on a CPU with AVX-512 BW.
        return unsafe { shift_pair_avx512(&mut o[..n], &s[at..at + n], &s[at + 1..at + 1 + n], sh, msb) };
    }
    #[cfg(rasterops_x86)]
    if AVX2 && n >= 32 {
        // SAFETY: AVX2 is true only inside `packed_rows_avx2`, which runs
        // only on a CPU with AVX2.
        return unsafe { shift_pair_avx2(&mut o[..n], &s[at..at + n], &s[at + 1..at + 1 + n], sh, msb) };
    }
    #[cfg(rasterops_sse2)]
    if n >= 16 {
        return shift_pair_sse2(&mut o[..n], &s[at..at + n], &s[at + 1..at + 1 + n], sh, msb);
    }
    shift_pair_words(&mut o[..n], s, at, sh, msb)
}

/// [`shift_pair_avx2`] on 16 bytes a step with SSE2, the x86-64 baseline
/// (the portable byte loop's 8-bit shifts have no x86 instruction, and
/// the compiler widens them to 16-bit lanes and packs back).
#[cfg(rasterops_sse2)]
#[inline(always)]
fn shift_pair_sse2(o: &mut [u8], x: &[u8], y: &[u8], sh: u32, msb: bool) {
    use core::arch::x86_64::*;
    let n = o.len().min(x.len()).min(y.len());
    if n < 16 {
        return;
    }
    let (up, down) = if msb { (sh, 8 - sh) } else { (8 - sh, sh) };
    let (a, b) = if msb { (x, y) } else { (y, x) };
    // SAFETY: SSE2 is part of x86-64; no pointer is read here.
    let (cu, cd, mu, md) = unsafe {
        (
            _mm_cvtsi32_si128(up as i32),
            _mm_cvtsi32_si128(down as i32),
            _mm_set1_epi8((0xffu8 << up) as i8),
            _mm_set1_epi8((0xffu8 >> down) as i8),
        )
    };
    let step = |j: usize| {
        // SAFETY: every j passed is at most n − 16, and n is at most the
        // length of o, a and b (as in `shift_pair_avx2`); SSE2 as above.
        unsafe {
            let va = _mm_loadu_si128(a.as_ptr().add(j).cast());
            let vb = _mm_loadu_si128(b.as_ptr().add(j).cast());
            let hi = _mm_and_si128(_mm_sll_epi16(va, cu), mu);
            let lo = _mm_and_si128(_mm_srl_epi16(vb, cd), md);
            _mm_storeu_si128(o.as_mut_ptr().add(j).cast(), _mm_or_si128(hi, lo));
        }
    };
    overlapping_steps(n, 16, step);
}

/// [`shift_pair`] with AVX-512 BW, for 64 bytes or more, 64 per step:
/// [`shift_pair_avx2`]'s 16-bit-lane shifts on twice the width, the two
/// halves masked and joined in one ternary-logic instruction.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx512f,avx512bw")]
#[inline]
fn shift_pair_avx512(o: &mut [u8], x: &[u8], y: &[u8], sh: u32, msb: bool) {
    use core::arch::x86_64::*;
    let n = o.len().min(x.len()).min(y.len());
    if n < 64 {
        return;
    }
    let (up, down) = if msb { (sh, 8 - sh) } else { (8 - sh, sh) };
    let (a, b) = if msb { (x, y) } else { (y, x) };
    let (cu, cd) = (_mm_cvtsi32_si128(up as i32), _mm_cvtsi32_si128(down as i32));
    // Bits of each byte that come from its own (shifted-up) byte.
    let mu = _mm512_set1_epi8((0xffu8 << up) as i8);
    let step = |j: usize| {
        // SAFETY: every j passed is at most n − 64, and n is at most the
        // length of o, a and b (as in `shift_pair_avx2`).
        unsafe {
            let va = _mm512_loadu_si512(a.as_ptr().add(j).cast());
            let vb = _mm512_loadu_si512(b.as_ptr().add(j).cast());
            let (hi, lo) = (_mm512_sll_epi16(va, cu), _mm512_srl_epi16(vb, cd));
            // mu ? hi : lo, bit by bit.
            let v = _mm512_ternarylogic_epi32::<0xCA>(mu, hi, lo);
            _mm512_storeu_si512(o.as_mut_ptr().add(j).cast(), v);
        }
    };
    overlapping_steps(n, 64, step);
}

/// [`shift_pair`] with AVX2, for 32 bytes or more, 32 per step. x86 has no
/// byte shifts, so each byte is shifted inside 16-bit lanes and the bits
/// that crossed into its neighbour byte are masked off; a last step ending
/// at the row's end overlaps the one before (writing the same values).
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
#[inline]
fn shift_pair_avx2(o: &mut [u8], x: &[u8], y: &[u8], sh: u32, msb: bool) {
    use core::arch::x86_64::*;
    let n = o.len().min(x.len()).min(y.len());
    if n < 32 {
        return;
    }
    let (up, down) = if msb { (sh, 8 - sh) } else { (8 - sh, sh) };
    // `a` supplies the bits shifted up in each byte, `b` those shifted
    // down: x and y for MSB-first, y and x for LSB-first.
    let (a, b) = if msb { (x, y) } else { (y, x) };
    let (cu, cd) = (_mm_cvtsi32_si128(up as i32), _mm_cvtsi32_si128(down as i32));
    let mu = _mm256_set1_epi8((0xffu8 << up) as i8);
    let md = _mm256_set1_epi8((0xffu8 >> down) as i8);
    let step = |j: usize| {
        // SAFETY: every j passed is at most n − 32, and n is at most the
        // length of o, a and b; o is the destination row, which the
        // packed strategy only runs on when it does not overlap the source.
        unsafe {
            let va = _mm256_loadu_si256(a.as_ptr().add(j) as *const __m256i);
            let vb = _mm256_loadu_si256(b.as_ptr().add(j) as *const __m256i);
            let hi = _mm256_and_si256(_mm256_sll_epi16(va, cu), mu);
            let lo = _mm256_and_si256(_mm256_srl_epi16(vb, cd), md);
            _mm256_storeu_si256(o.as_mut_ptr().add(j) as *mut __m256i, _mm256_or_si256(hi, lo));
        }
    };
    overlapping_steps(n, 32, step);
}

/// `step(j)` over `0..n` (at least `width`) in steps of `width`, the last
/// ending at `n` and overlapping the one before (writing the same values).
#[cfg(rasterops_sse2)]
#[inline(always)]
fn overlapping_steps(n: usize, width: usize, mut step: impl FnMut(usize)) {
    let mut j = 0;
    while j + width <= n {
        step(j);
        j += width;
    }
    if j < n {
        step(n - width);
    }
}

/// [`shift_pair`] without SIMD: eight bytes per step as one 64-bit word
/// (big-endian for MSB-first rows, so that the stream runs from the
/// word's top bit) with the next byte's bits shifted in; a last step
/// ending at the row's end overlaps the one before. Under 8 bytes, one
/// step into a scratch word when `s` has the 9 bytes it reads, else a
/// byte at a time. `o.len()` must not exceed `s.len() − at − 1`.
#[inline(always)]
fn shift_pair_words(o: &mut [u8], s: &[u8], at: usize, sh: u32, msb: bool) {
    let n = o.len();
    let word = |j: usize| -> [u8; 8] {
        let mut a = [0u8; 8];
        a.copy_from_slice(&s[at + j..at + j + 8]);
        let next = s[at + j + 8] as u64;
        if msb {
            ((u64::from_be_bytes(a) << sh) | (next >> (8 - sh))).to_be_bytes()
        } else {
            ((u64::from_le_bytes(a) >> sh) | (next << (64 - sh))).to_le_bytes()
        }
    };
    if n < 8 {
        if s.len() >= at + 9 {
            o.copy_from_slice(&word(0)[..n]);
            return;
        }
        for (j, o) in o.iter_mut().enumerate() {
            let (x, y) = (s[at + j], s[at + j + 1]);
            *o = if msb {
                (x << sh) | (y >> (8 - sh))
            } else {
                (x >> sh) | (y << (8 - sh))
            };
        }
        return;
    }
    if n >= 32 {
        // Byte by byte with one shift count for every byte: a loop the
        // compiler turns into 16-bit-lane shifts and masks on 128-bit
        // vectors (SSE2, NEON), 16 bytes a step.
        let (x, y) = (&s[at..at + n], &s[at + 1..at + 1 + n]);
        let (up, down) = if msb { (sh, 8 - sh) } else { (8 - sh, sh) };
        for ((o, &x), &y) in o.iter_mut().zip(x).zip(y) {
            *o = if msb {
                x.wrapping_shl(up) | y.wrapping_shr(down)
            } else {
                x.wrapping_shr(down) | y.wrapping_shl(up)
            };
        }
        return;
    }
    let mut j = 0;
    while j + 8 <= n {
        o[j..j + 8].copy_from_slice(&word(j));
        j += 8;
    }
    if j < n {
        o[n - 8..].copy_from_slice(&word(n - 8));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use alloc::vec;
    use alloc::vec::Vec;

    /// The byte-stream shifters of packed rows (words, AVX2, AVX-512 as
    /// far as the CPU has them) against the byte-by-byte definition.
    #[test]
    fn shifters_are_the_byte_by_byte_shift() {
        let mut next = crate::test_rng::xorshift(0x6a09_e667_f3bc_c909u64);
        for _ in 0..2000 {
            let n = 8 + (next() % 300) as usize;
            let at = (next() % 3) as usize;
            let s: Vec<u8> = (0..n + at + 1).map(|_| next() as u8).collect();
            let (sh, msb) = (1 + (next() % 7) as u32, next().is_multiple_of(2));
            let want: Vec<u8> = (0..n)
                .map(|j| {
                    let (x, y) = (s[at + j], s[at + j + 1]);
                    if msb {
                        (x << sh) | (y >> (8 - sh))
                    } else {
                        (x >> sh) | (y << (8 - sh))
                    }
                })
                .collect();
            let mut words = vec![0u8; n];
            shift_pair_words(&mut words, &s, at, sh, msb);
            assert_eq!(words, want, "words n {n} sh {sh} msb {msb}");
            #[cfg(rasterops_sse2)]
            {
                let mut o = vec![0u8; n];
                shift_pair_sse2(&mut o, &s[at..at + n], &s[at + 1..at + 1 + n], sh, msb);
                if n >= 16 {
                    assert_eq!(o, want, "sse2 n {n} sh {sh} msb {msb}");
                }
            }
            #[cfg(rasterops_x86)]
            {
                let (x, y) = (&s[at..at + n], &s[at + 1..at + 1 + n]);
                if n >= 32 && crate::cpu::avx2() {
                    let mut o = vec![0u8; n];
                    // SAFETY: AVX2 was just detected.
                    unsafe { shift_pair_avx2(&mut o, x, y, sh, msb) };
                    assert_eq!(o, want, "avx2 n {n} sh {sh} msb {msb}");
                }
                if n >= 64 && crate::cpu::avx512() {
                    let mut o = vec![0u8; n];
                    // SAFETY: AVX-512 BW was just detected.
                    unsafe { shift_pair_avx512(&mut o, x, y, sh, msb) };
                    assert_eq!(o, want, "avx512 n {n} sh {sh} msb {msb}");
                }
            }
        }
    }
}
