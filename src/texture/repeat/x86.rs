//! The kernel's twins on eight lanes of AVX2 and sixteen of AVX-512.

use super::{kernel, Lanes, Level, Weights};
use core::arch::x86_64::*;

/// Eight lanes of AVX2.
pub(in crate::texture) struct Avx2;

/// Sixteen lanes of AVX-512 F and BW.
pub(in crate::texture) struct Avx512;

impl Lanes for Avx2 {
    const N: usize = 8;
    type F = __m256;
    type I = __m256i;
    type M = __m256i;
    type S = __m128i;
    #[inline(always)]
    unsafe fn first(k: usize) -> __m256i {
        _mm256_cmpgt_epi32(_mm256_set1_epi32(k as i32), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7))
    }
    #[inline(always)]
    unsafe fn load_f(p: *const f32) -> __m256 {
        unsafe { _mm256_loadu_ps(p) }
    }
    #[inline(always)]
    unsafe fn load_i(p: *const u32) -> __m256i {
        unsafe { _mm256_loadu_si256(p.cast()) }
    }
    #[inline(always)]
    unsafe fn store_i(p: *mut u32, v: __m256i) {
        unsafe { _mm256_storeu_si256(p.cast(), v) }
    }
    #[inline(always)]
    unsafe fn load_f_masked(p: *const f32, m: __m256i) -> __m256 {
        unsafe { _mm256_maskload_ps(p, m) }
    }
    #[inline(always)]
    unsafe fn load_i_masked(p: *const u32, m: __m256i) -> __m256i {
        unsafe { _mm256_maskload_epi32(p.cast(), m) }
    }
    #[inline(always)]
    unsafe fn store_i_masked(p: *mut u32, m: __m256i, v: __m256i) {
        unsafe { _mm256_maskstore_epi32(p.cast(), m, v) }
    }
    #[inline(always)]
    unsafe fn splat_f(x: f32) -> __m256 {
        _mm256_set1_ps(x)
    }
    #[inline(always)]
    unsafe fn splat_i(x: i32) -> __m256i {
        _mm256_set1_epi32(x)
    }
    #[inline(always)]
    unsafe fn mul(a: __m256, b: __m256) -> __m256 {
        _mm256_mul_ps(a, b)
    }
    #[inline(always)]
    unsafe fn sub(a: __m256, b: __m256) -> __m256 {
        _mm256_sub_ps(a, b)
    }
    #[inline(always)]
    unsafe fn max(a: __m256, b: __m256) -> __m256 {
        _mm256_max_ps(a, b)
    }
    #[inline(always)]
    unsafe fn min(a: __m256, b: __m256) -> __m256 {
        _mm256_min_ps(a, b)
    }
    #[inline(always)]
    unsafe fn to_i(a: __m256) -> __m256i {
        _mm256_cvttps_epi32(a)
    }
    #[inline(always)]
    unsafe fn and(a: __m256i, b: __m256i) -> __m256i {
        _mm256_and_si256(a, b)
    }
    #[inline(always)]
    unsafe fn or(a: __m256i, b: __m256i) -> __m256i {
        _mm256_or_si256(a, b)
    }
    #[inline(always)]
    unsafe fn andnot(a: __m256i, b: __m256i) -> __m256i {
        _mm256_andnot_si256(a, b)
    }
    #[inline(always)]
    unsafe fn add32(a: __m256i, b: __m256i) -> __m256i {
        _mm256_add_epi32(a, b)
    }
    #[inline(always)]
    unsafe fn shr32_8(a: __m256i) -> __m256i {
        _mm256_srai_epi32::<8>(a)
    }
    #[inline(always)]
    unsafe fn shl32_16(a: __m256i) -> __m256i {
        _mm256_slli_epi32::<16>(a)
    }
    #[inline(always)]
    unsafe fn shift_count(n: u32) -> __m128i {
        _mm_cvtsi32_si128(n as i32)
    }
    #[inline(always)]
    unsafe fn shl32(a: __m256i, count: __m128i) -> __m256i {
        _mm256_sll_epi32(a, count)
    }
    #[inline(always)]
    unsafe fn add16(a: __m256i, b: __m256i) -> __m256i {
        _mm256_add_epi16(a, b)
    }
    #[inline(always)]
    unsafe fn sub16(a: __m256i, b: __m256i) -> __m256i {
        _mm256_sub_epi16(a, b)
    }
    #[inline(always)]
    unsafe fn mul16(a: __m256i, b: __m256i) -> __m256i {
        _mm256_mullo_epi16(a, b)
    }
    #[inline(always)]
    unsafe fn shr16_8(a: __m256i) -> __m256i {
        _mm256_srli_epi16::<8>(a)
    }
    #[inline(always)]
    unsafe fn gather(base: *const i32, idx: __m256i) -> __m256i {
        unsafe { _mm256_i32gather_epi32::<4>(base, idx) }
    }
    /// Eight 8-byte loads, one a lane, split into the two words.
    #[inline(always)]
    unsafe fn load_pairs(base: *const i32, idx: __m256i) -> (__m256i, __m256i) {
        unsafe {
            let mut at = [0i32; 8];
            _mm256_storeu_si256(at.as_mut_ptr().cast(), idx);
            // SAFETY: the caller's contract.
            avx2_pairs(base, &at)
        }
    }
    #[inline(always)]
    unsafe fn load_two_rows(base: *const i32, idx: __m256i, down: usize) -> [(__m256i, __m256i); 2] {
        unsafe {
            let mut at = [0i32; 8];
            _mm256_storeu_si256(at.as_mut_ptr().cast(), idx);
            // SAFETY: the caller's contract.
            [avx2_pairs(base, &at), avx2_pairs(base.add(down), &at)]
        }
    }
    #[inline(always)]
    unsafe fn any_eq(a: __m256i, b: __m256i) -> bool {
        _mm256_movemask_epi8(_mm256_cmpeq_epi32(a, b)) != 0
    }
}

/// The words at `base + at[k]` and the next, for the eight `k`, as two
/// vectors: eight 8-byte loads split into the two words.
///
/// # Safety
/// AVX2; words `at[k]` and `at[k] + 1` past `base` are the allocation's.
#[inline(always)]
unsafe fn avx2_pairs(base: *const i32, at: &[i32; 8]) -> (__m256i, __m256i) {
    unsafe {
        // SAFETY: the caller's contract: the eight bytes from each at[k]
        // are the allocation's.
        let q = |k: usize| _mm_loadl_epi64(base.add(at[k] as usize).cast());
        let two = |i: usize, j: usize| _mm_unpacklo_epi64(q(i), q(j));
        // Pairs 0, 1, 4, 5 and 2, 3, 6, 7: a shuffle of the two takes the
        // first (second) words of 0..4 in the low half, of 4..8 in the
        // high one.
        let a = _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(two(0, 1)), two(4, 5));
        let b = _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(two(2, 3)), two(6, 7));
        let (a, b) = (_mm256_castsi256_ps(a), _mm256_castsi256_ps(b));
        (
            _mm256_castps_si256(_mm256_shuffle_ps::<0b10_00_10_00>(a, b)),
            _mm256_castps_si256(_mm256_shuffle_ps::<0b11_01_11_01>(a, b)),
        )
    }
}

impl Lanes for Avx512 {
    const N: usize = 16;
    type F = __m512;
    type I = __m512i;
    type M = __mmask16;
    type S = __m128i;
    #[inline(always)]
    unsafe fn first(k: usize) -> __mmask16 {
        if k >= 16 {
            0xffff
        } else {
            (1u16 << k) - 1
        }
    }
    #[inline(always)]
    unsafe fn load_f(p: *const f32) -> __m512 {
        unsafe { _mm512_loadu_ps(p) }
    }
    #[inline(always)]
    unsafe fn load_i(p: *const u32) -> __m512i {
        unsafe { _mm512_loadu_si512(p.cast()) }
    }
    #[inline(always)]
    unsafe fn store_i(p: *mut u32, v: __m512i) {
        unsafe { _mm512_storeu_si512(p.cast(), v) }
    }
    #[inline(always)]
    unsafe fn load_f_masked(p: *const f32, m: __mmask16) -> __m512 {
        unsafe { _mm512_maskz_loadu_ps(m, p) }
    }
    #[inline(always)]
    unsafe fn load_i_masked(p: *const u32, m: __mmask16) -> __m512i {
        unsafe { _mm512_maskz_loadu_epi32(m, p.cast()) }
    }
    #[inline(always)]
    unsafe fn store_i_masked(p: *mut u32, m: __mmask16, v: __m512i) {
        unsafe { _mm512_mask_storeu_epi32(p.cast(), m, v) }
    }
    #[inline(always)]
    unsafe fn splat_f(x: f32) -> __m512 {
        _mm512_set1_ps(x)
    }
    #[inline(always)]
    unsafe fn splat_i(x: i32) -> __m512i {
        _mm512_set1_epi32(x)
    }
    #[inline(always)]
    unsafe fn mul(a: __m512, b: __m512) -> __m512 {
        _mm512_mul_ps(a, b)
    }
    #[inline(always)]
    unsafe fn sub(a: __m512, b: __m512) -> __m512 {
        _mm512_sub_ps(a, b)
    }
    #[inline(always)]
    unsafe fn max(a: __m512, b: __m512) -> __m512 {
        _mm512_max_ps(a, b)
    }
    #[inline(always)]
    unsafe fn min(a: __m512, b: __m512) -> __m512 {
        _mm512_min_ps(a, b)
    }
    #[inline(always)]
    unsafe fn to_i(a: __m512) -> __m512i {
        _mm512_cvttps_epi32(a)
    }
    #[inline(always)]
    unsafe fn and(a: __m512i, b: __m512i) -> __m512i {
        _mm512_and_si512(a, b)
    }
    #[inline(always)]
    unsafe fn or(a: __m512i, b: __m512i) -> __m512i {
        _mm512_or_si512(a, b)
    }
    #[inline(always)]
    unsafe fn andnot(a: __m512i, b: __m512i) -> __m512i {
        _mm512_andnot_si512(a, b)
    }
    #[inline(always)]
    unsafe fn add32(a: __m512i, b: __m512i) -> __m512i {
        _mm512_add_epi32(a, b)
    }
    #[inline(always)]
    unsafe fn shr32_8(a: __m512i) -> __m512i {
        _mm512_srai_epi32::<8>(a)
    }
    #[inline(always)]
    unsafe fn shl32_16(a: __m512i) -> __m512i {
        _mm512_slli_epi32::<16>(a)
    }
    #[inline(always)]
    unsafe fn shift_count(n: u32) -> __m128i {
        _mm_cvtsi32_si128(n as i32)
    }
    #[inline(always)]
    unsafe fn shl32(a: __m512i, count: __m128i) -> __m512i {
        _mm512_sll_epi32(a, count)
    }
    #[inline(always)]
    unsafe fn add16(a: __m512i, b: __m512i) -> __m512i {
        _mm512_add_epi16(a, b)
    }
    #[inline(always)]
    unsafe fn sub16(a: __m512i, b: __m512i) -> __m512i {
        _mm512_sub_epi16(a, b)
    }
    #[inline(always)]
    unsafe fn mul16(a: __m512i, b: __m512i) -> __m512i {
        _mm512_mullo_epi16(a, b)
    }
    #[inline(always)]
    unsafe fn shr16_8(a: __m512i) -> __m512i {
        _mm512_srli_epi16::<8>(a)
    }
    #[inline(always)]
    unsafe fn gather(base: *const i32, idx: __m512i) -> __m512i {
        unsafe { _mm512_i32gather_epi32::<4>(idx, base) }
    }
    #[inline(always)]
    unsafe fn any_eq(a: __m512i, b: __m512i) -> bool {
        _mm512_cmpeq_epi32_mask(a, b) != 0
    }
}

/// Whether eight 8-byte loads beat two gathers for a row's texel pairs
/// ([`Lanes::load_pairs`] against [`Lanes::gather_pairs`], the kernel's
/// own two ways): the best of seven rounds of each over 64 vectors of
/// pseudo-random pairs in a 16 KiB table. [`crate::cpu::loads_beat_gathers`]
/// runs it once.
///
/// # Safety
/// The CPU has AVX2.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn loads_beat_gathers() -> bool {
    let table = std::vec![[1u8; 4]; 4096];
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let idx: std::vec::Vec<u32> = (0..64 * 8)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 4095) as u32
        })
        .collect();
    let base = table.as_ptr().cast::<i32>();
    let round = |loads: bool| {
        let t = std::time::Instant::now();
        let mut acc = _mm256_setzero_si256();
        for i in (0..idx.len()).step_by(8) {
            // SAFETY: i + 8 ≤ idx.len(); every index and its successor
            // are below 4096, the table's length.
            unsafe {
                let k = Avx2::load_i(idx.as_ptr().add(i));
                let (a, b) = if loads {
                    Avx2::load_pairs(base, k)
                } else {
                    Avx2::gather_pairs(base, k)
                };
                acc = Avx2::add32(acc, Avx2::or(a, b));
            }
        }
        core::hint::black_box(acc);
        t.elapsed()
    };
    let best = |loads: bool| (0..7).map(|_| round(loads)).min().unwrap_or_default();
    best(true) < best(false)
}

/// [`kernel`] on eight lanes, reading a row's texel pairs the way
/// [`crate::cpu::loads_beat_gathers`] found faster.
///
/// # Safety
/// The CPU has AVX2; the rest of [`kernel`]'s contract.
#[target_feature(enable = "avx2")]
pub(in crate::texture) unsafe fn bilinear8(
    a: Level<'_>,
    b: Option<(Level<'_>, Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        if crate::cpu::loads_beat_gathers() {
            kernel::<Avx2, true>(a, b, u, v, out)
        } else {
            kernel::<Avx2, false>(a, b, u, v, out)
        }
    }
}

/// [`kernel`] on eight lanes with pair loads (`LOADS`) or with gathers,
/// for the tests, which check both.
///
/// # Safety
/// As [`bilinear8`].
#[cfg(test)]
#[target_feature(enable = "avx2")]
pub(in crate::texture) unsafe fn bilinear8_as<const LOADS: bool>(
    a: Level<'_>,
    b: Option<(Level<'_>, Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    // SAFETY: the caller's contract, passed on.
    unsafe { kernel::<Avx2, LOADS>(a, b, u, v, out) }
}

/// [`kernel`] on sixteen lanes.
///
/// # Safety
/// The CPU has AVX-512 F and BW; the rest of [`kernel`]'s contract.
#[target_feature(enable = "avx512f,avx512bw")]
pub(in crate::texture) unsafe fn bilinear16(
    a: Level<'_>,
    b: Option<(Level<'_>, Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    // SAFETY: the caller's contract, passed on.
    unsafe { kernel::<Avx512, false>(a, b, u, v, out) }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// The vector blend is `lerp8` at every byte value pair and weight, in
    /// all four byte positions at once (each word's bytes equal).
    #[test]
    fn vector_lerp_is_lerp8_everywhere() {
        if !crate::cpu::avx2() {
            return;
        }
        #[target_feature(enable = "avx2")]
        unsafe fn check() {
            let spread = |x: u32| x * 0x0101_0101;
            for w in 0..=256u32 {
                for a in 0..256u32 {
                    for b0 in (0..256u32).step_by(8) {
                        let b: [u32; 8] = core::array::from_fn(|k| spread(b0 + k as u32));
                        let mut got = [0u32; 8];
                        // SAFETY: AVX2 (this function's); eight words each.
                        unsafe {
                            let x = super::super::lerp::<Avx2>(
                                Avx2::splat_i(spread(a) as i32),
                                Avx2::load_i(b.as_ptr()),
                                Avx2::splat_i(w as i32),
                            );
                            Avx2::store_i(got.as_mut_ptr(), x);
                        }
                        let want = b.map(|b| crate::texture::lerp8(spread(a), b, w));
                        assert_eq!(got, want, "a {a}, b {b0}.., w {w}");
                    }
                }
            }
        }
        // SAFETY: the CPU has AVX2 (checked above).
        unsafe { check() }
    }
}
