//! Bilinear samples of a level with power-of-two sides under `REPEAT`, and
//! their blend with a second level, computed whole in vector registers:
//! the coordinates, the four texel indices, the gathers and the three
//! blends of `span::bilinear_piece` (then `span::blend_levels`), with the
//! same operations in the same order on each lane, so the same bits.
//!
//! One kernel serves two widths: [`Lanes`] names the few vector
//! operations it needs, on eight lanes with AVX2 ([`Avx2`]) and on sixteen
//! with AVX-512 ([`Avx512`]); the entry points [`bilinear8`] and
//! [`bilinear16`] compile it for each. A last part vector is read and
//! written through lane masks, so a short span is one vector pass with no
//! copies (padded copies were measured 6 % slower on the tunnel).
//!
//! A row's two texels are neighbours in memory unless the column wraps:
//! where no lane of a vector wraps, [`Lanes::load_pairs`] can read both
//! with one 8-byte load a lane instead of two gathers. Which is faster
//! depends on the CPU (three times on AMD's Zen 2, whose gathers are
//! slow), so eight lanes time both once ([`loads_pay`]); sixteen lanes, on
//! CPUs with AVX-512, gather.

use core::arch::x86_64::*;

/// A level as the kernel reads it: its texels (width × height of them,
/// below 2^31) and its power-of-two width and height.
pub(super) type Level<'a> = super::span::KernelLevel<'a>;

/// The vector operations of the kernel, on `N` lanes of 32 bits.
///
/// # Safety
/// Every method needs the CPU features its implementation names; callers
/// are `#[target_feature]` functions that enable them.
pub(super) trait Lanes {
    const N: usize;
    type F: Copy;
    type I: Copy;
    type M: Copy;
    /// The lanes below `k`.
    unsafe fn first(k: usize) -> Self::M;
    unsafe fn load_f(p: *const f32) -> Self::F;
    unsafe fn load_i(p: *const u32) -> Self::I;
    unsafe fn store_i(p: *mut u32, v: Self::I);
    /// Loads of the lanes in `m` (zeros elsewhere); no other byte is read.
    unsafe fn load_f_masked(p: *const f32, m: Self::M) -> Self::F;
    unsafe fn load_i_masked(p: *const u32, m: Self::M) -> Self::I;
    /// A store of the lanes in `m`; no other byte is written.
    unsafe fn store_i_masked(p: *mut u32, m: Self::M, v: Self::I);
    unsafe fn splat_f(x: f32) -> Self::F;
    unsafe fn splat_i(x: i32) -> Self::I;
    unsafe fn mul(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn sub(a: Self::F, b: Self::F) -> Self::F;
    /// The second operand where either is NaN.
    unsafe fn max(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn min(a: Self::F, b: Self::F) -> Self::F;
    /// Truncation to i32.
    unsafe fn to_i(a: Self::F) -> Self::I;
    unsafe fn and(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn or(a: Self::I, b: Self::I) -> Self::I;
    /// `!a & b`.
    unsafe fn andnot(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn add32(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn shr32_8(a: Self::I) -> Self::I;
    unsafe fn shl32_16(a: Self::I) -> Self::I;
    unsafe fn shl32(a: Self::I, count: __m128i) -> Self::I;
    unsafe fn add16(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn sub16(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn mul16(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn shr16_8(a: Self::I) -> Self::I;
    /// The words of `base` at the lanes' indices.
    unsafe fn gather(base: *const i32, idx: Self::I) -> Self::I;
    /// The words of `base` at the lanes' indices and at the next ones, as
    /// two gathers.
    ///
    /// # Safety
    /// Every index and its successor lie in the allocation at `base`.
    #[inline(always)]
    unsafe fn gather_pairs(base: *const i32, idx: Self::I) -> (Self::I, Self::I) {
        unsafe {
            (
                Self::gather(base, idx),
                Self::gather(base, Self::add32(idx, Self::splat_i(1))),
            )
        }
    }
    /// [`Lanes::gather_pairs`] read as one 8-byte load a lane where that
    /// beats two gathers (by default, the gathers).
    ///
    /// # Safety
    /// As [`Lanes::gather_pairs`].
    #[inline(always)]
    unsafe fn load_pairs(base: *const i32, idx: Self::I) -> (Self::I, Self::I) {
        unsafe { Self::gather_pairs(base, idx) }
    }
    /// [`Lanes::load_pairs`] at the lanes' indices and at `down` words
    /// past them (the next row's): one pass over the indices for both.
    ///
    /// # Safety
    /// Every index, and every index plus `down`, and their successors lie
    /// in the allocation at `base`.
    #[inline(always)]
    unsafe fn load_two_rows(base: *const i32, idx: Self::I, down: usize) -> [(Self::I, Self::I); 2] {
        unsafe { [Self::load_pairs(base, idx), Self::load_pairs(base.add(down), idx)] }
    }
    /// True if any lane of `a` equals the same lane of `b`.
    unsafe fn any_eq(a: Self::I, b: Self::I) -> bool;
}

/// Eight lanes of AVX2.
pub(super) struct Avx2;

/// Sixteen lanes of AVX-512 F and BW.
pub(super) struct Avx512;

impl Lanes for Avx2 {
    const N: usize = 8;
    type F = __m256;
    type I = __m256i;
    type M = __m256i;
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

/// `lerp8` on every lane: `a + (b − a)·w/256` per byte, rounded, through
/// 16-bit multiplies (no product or sum carries across a 16-bit half:
/// 255·256 + 128 < 2^16). (`a + ⌊((b − a)·w + 128)/256⌋` with one
/// multiply a half and a byte add gives the same bits in two instructions
/// fewer, but spilled more and measured no faster on the floor.)
#[inline(always)]
pub(super) unsafe fn lerp<L: Lanes>(a: L::I, b: L::I, w: L::I) -> L::I {
    unsafe {
        let m = L::splat_i(0x00ff_00ff);
        let round = L::splat_i(0x0080_0080);
        let w16 = L::or(w, L::shl32_16(w));
        let iw16 = L::sub16(L::splat_i(0x0100_0100), w16);
        let mix = |x: L::I, y: L::I| L::add16(L::add16(L::mul16(x, iw16), L::mul16(y, w16)), round);
        let even = mix(L::and(a, m), L::and(b, m));
        let odd = mix(L::shr16_8(a), L::shr16_8(b));
        L::or(L::shr16_8(even), L::andnot(m, odd))
    }
}

/// A level with its constants in every lane.
struct Repeat<L: Lanes> {
    base: *const i32,
    size: [L::F; 2],
    mask: [L::I; 2],
    shift: __m128i,
    /// The last row's first index, (height − 1) << shift, in every lane.
    last_row: L::I,
    width: usize,
}

impl<L: Lanes> Repeat<L> {
    #[inline(always)]
    unsafe fn new((t, [w, h]): Level<'_>) -> Self {
        unsafe {
            Repeat {
                base: t.as_ptr().cast(),
                size: [L::splat_f(w as f32), L::splat_f(h as f32)],
                mask: [L::splat_i(w as i32 - 1), L::splat_i(h as i32 - 1)],
                shift: _mm_cvtsi32_si128(w.trailing_zeros() as i32),
                last_row: L::splat_i(((h - 1) << w.trailing_zeros()) as i32),
                width: w as usize,
            }
        }
    }

    /// The bilinear samples at the lanes' points, a row's two texels read
    /// together where `LOADS` and no lane's column wraps.
    #[inline(always)]
    unsafe fn sample<const LOADS: bool>(&self, u: L::F, v: L::F) -> L::I {
        unsafe {
            // `to_i32(c · size · 256 − 128)`: max and min take the bound
            // for NaN, as f32::max and min do.
            let fixed = |c: L::F, size: L::F| {
                let x = L::sub(L::mul(L::mul(c, size), L::splat_f(256.0)), L::splat_f(128.0));
                L::to_i(L::min(
                    L::max(x, L::splat_f(-2_147_483_648.0)),
                    L::splat_f(2_147_483_520.0),
                ))
            };
            let (x, y) = (fixed(u, self.size[0]), fixed(v, self.size[1]));
            let (one, low8) = (L::splat_i(1), L::splat_i(255));
            let (fx, fy) = (L::and(x, low8), L::and(y, low8));
            let [mw, mh] = self.mask;
            let c0 = L::and(L::shr32_8(x), mw);
            let r0 = L::and(L::shr32_8(y), mh);
            let c1 = L::and(L::add32(c0, one), mw);
            let r1 = L::shl32(L::and(L::add32(r0, one), mh), self.shift);
            let r0 = L::shl32(r0, self.shift);
            // SAFETY: every index is (r << shift) | c with r < height and
            // c < width = 2^shift (the masks): below width × height, the
            // texels the level holds.
            let g = |r: L::I, c: L::I| L::gather(self.base, L::or(r, c));
            let ([t0, t1], [b0, b1]) = if !LOADS || L::any_eq(c0, mw) {
                // Some lane wraps to column 0.
                ([g(r0, c0), g(r0, c1)], [g(r1, c0), g(r1, c1)])
            } else if L::any_eq(r0, self.last_row) {
                // SAFETY: c0 < width − 1 in every lane, so c0 + 1 is the
                // same row's next texel.
                let p = |r: L::I| L::load_pairs(self.base, L::or(r, c0));
                let ((t0, t1), (b0, b1)) = (p(r0), p(r1));
                ([t0, t1], [b0, b1])
            } else {
                // SAFETY: as above, and no lane's row is the last, so the
                // row below is width words on.
                let [(t0, t1), (b0, b1)] = L::load_two_rows(self.base, L::or(r0, c0), self.width);
                ([t0, t1], [b0, b1])
            };
            let top = lerp::<L>(t0, t1, fx);
            let bottom = lerp::<L>(b0, b1, fx);
            lerp::<L>(top, bottom, fy)
        }
    }
}

/// The second level's weights (in 1/256): one a point, or one for all
/// (a λ shared by a whole triangle).
#[derive(Clone, Copy)]
pub(super) enum Weights<'a> {
    Each(&'a [u32]),
    All(u32),
}

/// The points' samples of `a`, blended with `b`'s at `w` where `TWO`.
///
/// # Safety
/// `L`'s features; with `TWO` and [`Weights::Each`], the weights hold at
/// least as many words as there are points.
#[inline(always)]
unsafe fn points<L: Lanes, const TWO: bool, const LOADS: bool>(
    a: &Repeat<L>,
    b: &Repeat<L>,
    w: Weights<'_>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    let n = u.len().min(v.len()).min(out.len());
    let whole = n / L::N * L::N;
    let out_words = out.as_mut_ptr().cast::<u32>();
    let all = match w {
        // SAFETY: `L`'s features (the caller's).
        Weights::All(x) => Some(unsafe { L::splat_i(x as i32) }),
        Weights::Each(_) => None,
    };
    let each = match w {
        Weights::Each(e) => e.as_ptr(),
        Weights::All(_) => core::ptr::null(),
    };
    for i in (0..whole).step_by(L::N) {
        // SAFETY: i + N ≤ n ≤ the length of u, v and out (and of the
        // weights, where they are per point).
        unsafe {
            let (uf, vf) = (L::load_f(u.as_ptr().add(i)), L::load_f(v.as_ptr().add(i)));
            let mut x = a.sample::<LOADS>(uf, vf);
            if TWO {
                let wv = all.unwrap_or_else(|| L::load_i(each.add(i)));
                x = lerp::<L>(x, b.sample::<LOADS>(uf, vf), wv);
            }
            L::store_i(out_words.add(i), x);
        }
    }
    if whole < n {
        // SAFETY: the lanes below n − whole are points whole..n of u, v,
        // out (and of per-point weights); the masked loads and store touch
        // no other byte.
        unsafe {
            let m = L::first(n - whole);
            let uf = L::load_f_masked(u.as_ptr().add(whole), m);
            let vf = L::load_f_masked(v.as_ptr().add(whole), m);
            let mut x = a.sample::<LOADS>(uf, vf);
            if TWO {
                let wv = all.unwrap_or_else(|| L::load_i_masked(each.add(whole), m));
                x = lerp::<L>(x, b.sample::<LOADS>(uf, vf), wv);
            }
            L::store_i_masked(out_words.add(whole), m, x);
        }
    }
}

/// The kernel on `L`'s lanes: level `a` alone, or blended with level
/// `b.0` at the weights `b.1` (in 1/256).
///
/// # Safety
/// `L`'s features; both levels' sides are powers of two and their texel
/// slices hold width × height texels; weights given one a point hold at
/// least as many words as there are points.
#[inline(always)]
unsafe fn kernel<L: Lanes, const LOADS: bool>(
    a: Level<'_>,
    b: Option<(Level<'_>, Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    unsafe {
        let ra = Repeat::<L>::new(a);
        match b {
            Some((b, w)) => points::<L, true, LOADS>(&ra, &Repeat::new(b), w, u, v, out),
            None => points::<L, false, LOADS>(&ra, &ra, Weights::All(0), u, v, out),
        }
    }
}

/// Whether, on this CPU, eight 8-byte loads beat two gathers for a row's
/// texel pairs: timed once, on first use (a few microseconds). AMD's Zen 2
/// takes about 27 cycles a gather of eight words, so the loads take about
/// a third of the time there (7.3 against 20.2 ns for eight pairs); the
/// Intel CPUs measured in earlier sessions gathered eight words in about
/// 5 cycles. Either way gives the same bits.
pub(super) fn loads_pay() -> bool {
    static PAY: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    // SAFETY: AVX2 is checked first.
    *PAY.get_or_init(|| std::is_x86_feature_detected!("avx2") && unsafe { time_pairs() })
}

/// [`loads_pay`]'s timing: the best of seven rounds of each way over 64
/// vectors of pseudo-random pairs in a 16 KiB table.
#[target_feature(enable = "avx2")]
unsafe fn time_pairs() -> bool {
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
/// [`loads_pay`] found faster.
///
/// # Safety
/// The CPU has AVX2; the rest of [`kernel`]'s contract.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn bilinear8(
    a: Level<'_>,
    b: Option<(Level<'_>, Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    // SAFETY: the caller's contract, passed on.
    unsafe {
        if loads_pay() {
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
pub(super) unsafe fn bilinear8_as<const LOADS: bool>(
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
pub(super) unsafe fn bilinear16(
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
        if !std::is_x86_feature_detected!("avx2") {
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
                            let x = lerp::<Avx2>(
                                Avx2::splat_i(spread(a) as i32),
                                Avx2::load_i(b.as_ptr()),
                                Avx2::splat_i(w as i32),
                            );
                            Avx2::store_i(got.as_mut_ptr(), x);
                        }
                        let want = b.map(|b| super::super::lerp8(spread(a), b, w));
                        assert_eq!(got, want, "a {a}, b {b0}.., w {w}");
                    }
                }
            }
        }
        // SAFETY: the CPU has AVX2 (checked above).
        unsafe { check() }
    }
}
