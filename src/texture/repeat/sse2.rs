//! The kernel's four lanes in SSE2, the x86-64 baseline: the portable
//! lanes' operations one instruction each, where the compiler did not
//! keep the portable arrays in registers (it spills them between the
//! gathers). SSE2 has no gather and no masked load or store: a gather is
//! four word loads, a row's two texels one 8-byte load a lane, and a
//! masked access goes through a four-word array, lane by lane.

use super::Lanes;
use core::arch::x86_64::*;

/// Four lanes of SSE2.
pub(in crate::texture) struct Sse2;

/// The four lanes of `v` as words.
#[inline(always)]
fn words(v: __m128i) -> [i32; 4] {
    bytemuck::cast(v)
}

// SAFETY (for the whole impl): SSE2 is part of x86-64, every CPU that runs
// this code has it; the loads and stores touch the lanes' words only,
// which the trait's callers promise are theirs.
impl Lanes for Sse2 {
    const N: usize = 4;
    type F = __m128;
    type I = __m128i;
    /// How many lanes, from the first, are live.
    type M = usize;
    type S = __m128i;
    #[inline(always)]
    unsafe fn first(k: usize) -> usize {
        k.min(4)
    }
    #[inline(always)]
    unsafe fn load_f(p: *const f32) -> __m128 {
        unsafe { _mm_loadu_ps(p) }
    }
    #[inline(always)]
    unsafe fn load_i(p: *const u32) -> __m128i {
        unsafe { _mm_loadu_si128(p.cast()) }
    }
    #[inline(always)]
    unsafe fn store_i(p: *mut u32, v: __m128i) {
        unsafe { _mm_storeu_si128(p.cast(), v) }
    }
    #[inline(always)]
    unsafe fn load_f_masked(p: *const f32, m: usize) -> __m128 {
        let mut r = [0.0f32; 4];
        for (k, r) in r.iter_mut().enumerate().take(m) {
            // SAFETY: lanes below m are the caller's.
            *r = unsafe { p.add(k).read_unaligned() };
        }
        bytemuck::cast(r)
    }
    #[inline(always)]
    unsafe fn load_i_masked(p: *const u32, m: usize) -> __m128i {
        let mut r = [0u32; 4];
        for (k, r) in r.iter_mut().enumerate().take(m) {
            // SAFETY: lanes below m are the caller's.
            *r = unsafe { p.add(k).read_unaligned() };
        }
        bytemuck::cast(r)
    }
    #[inline(always)]
    unsafe fn store_i_masked(p: *mut u32, m: usize, v: __m128i) {
        let v: [u32; 4] = bytemuck::cast(v);
        for (k, v) in v.iter().enumerate().take(m) {
            // SAFETY: lanes below m are the caller's.
            unsafe { p.add(k).write_unaligned(*v) };
        }
    }
    #[inline(always)]
    unsafe fn splat_f(x: f32) -> __m128 {
        unsafe { _mm_set1_ps(x) }
    }
    #[inline(always)]
    unsafe fn splat_i(x: i32) -> __m128i {
        unsafe { _mm_set1_epi32(x) }
    }
    #[inline(always)]
    unsafe fn mul(a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_mul_ps(a, b) }
    }
    #[inline(always)]
    unsafe fn sub(a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_sub_ps(a, b) }
    }
    #[inline(always)]
    unsafe fn max(a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_max_ps(a, b) }
    }
    #[inline(always)]
    unsafe fn min(a: __m128, b: __m128) -> __m128 {
        unsafe { _mm_min_ps(a, b) }
    }
    #[inline(always)]
    unsafe fn to_i(a: __m128) -> __m128i {
        unsafe { _mm_cvttps_epi32(a) }
    }
    #[inline(always)]
    unsafe fn and(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_and_si128(a, b) }
    }
    #[inline(always)]
    unsafe fn or(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_or_si128(a, b) }
    }
    #[inline(always)]
    unsafe fn andnot(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_andnot_si128(a, b) }
    }
    #[inline(always)]
    unsafe fn add32(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_add_epi32(a, b) }
    }
    #[inline(always)]
    unsafe fn shr32_8(a: __m128i) -> __m128i {
        unsafe { _mm_srai_epi32::<8>(a) }
    }
    #[inline(always)]
    unsafe fn shl32_16(a: __m128i) -> __m128i {
        unsafe { _mm_slli_epi32::<16>(a) }
    }
    #[inline(always)]
    unsafe fn shift_count(n: u32) -> __m128i {
        unsafe { _mm_cvtsi32_si128(n as i32) }
    }
    #[inline(always)]
    unsafe fn shl32(a: __m128i, count: __m128i) -> __m128i {
        unsafe { _mm_sll_epi32(a, count) }
    }
    #[inline(always)]
    unsafe fn add16(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_add_epi16(a, b) }
    }
    #[inline(always)]
    unsafe fn sub16(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_sub_epi16(a, b) }
    }
    #[inline(always)]
    unsafe fn mul16(a: __m128i, b: __m128i) -> __m128i {
        unsafe { _mm_mullo_epi16(a, b) }
    }
    #[inline(always)]
    unsafe fn shr16_8(a: __m128i) -> __m128i {
        unsafe { _mm_srli_epi16::<8>(a) }
    }
    #[inline(always)]
    unsafe fn gather(base: *const i32, idx: __m128i) -> __m128i {
        let at = words(idx);
        // SAFETY: every index names a word of the allocation at `base`
        // (the caller's contract).
        unsafe {
            let w = |k: usize| base.add(at[k] as usize).read();
            _mm_setr_epi32(w(0), w(1), w(2), w(3))
        }
    }
    /// Four 8-byte loads, one a lane, split into the two words.
    #[inline(always)]
    unsafe fn load_pairs(base: *const i32, idx: __m128i) -> (__m128i, __m128i) {
        // SAFETY: the caller's contract.
        unsafe { pairs(base, &words(idx)) }
    }
    #[inline(always)]
    unsafe fn load_two_rows(base: *const i32, idx: __m128i, down: usize) -> [(__m128i, __m128i); 2] {
        let at = words(idx);
        // SAFETY: the caller's contract.
        unsafe { [pairs(base, &at), pairs(base.add(down), &at)] }
    }
    #[inline(always)]
    unsafe fn any_eq(a: __m128i, b: __m128i) -> bool {
        unsafe { _mm_movemask_epi8(_mm_cmpeq_epi32(a, b)) != 0 }
    }
}

/// The words at `base + at[k]` and the next, for the four `k`, as two
/// vectors.
///
/// # Safety
/// Words `at[k]` and `at[k] + 1` past `base` are the allocation's.
#[inline(always)]
unsafe fn pairs(base: *const i32, at: &[i32; 4]) -> (__m128i, __m128i) {
    // SAFETY: the caller's contract: the eight bytes from each at[k] are
    // the allocation's; SSE2 as above.
    unsafe {
        let q = |k: usize| _mm_castsi128_ps(_mm_loadl_epi64(base.add(at[k] as usize).cast()));
        let (a, b) = (_mm_movelh_ps(q(0), q(1)), _mm_movelh_ps(q(2), q(3)));
        (
            _mm_castps_si128(_mm_shuffle_ps::<0b10_00_10_00>(a, b)),
            _mm_castps_si128(_mm_shuffle_ps::<0b11_01_11_01>(a, b)),
        )
    }
}
