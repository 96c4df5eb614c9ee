//! AVX2 for the bilinear path: texel gathers, eight a time, and [`lerp8`]
//! on eight lanes for short runs padded to whole vectors (`repeat::lerp`:
//! the same integer operations on each 16-bit half, no product or sum
//! carrying across a half, 255·256 + 128 < 2^16), so the same bits.

use core::arch::x86_64::*;

/// `lerp8` on eight lanes.
#[inline(always)]
unsafe fn lerp8(a: __m256i, b: __m256i, w: __m256i) -> __m256i {
    // SAFETY: the callers enable AVX2.
    unsafe { super::super::repeat::lerp::<super::super::repeat::Avx2>(a, b, w) }
}

/// Eight words of `s` from word `i` (the caller's slices hold them).
#[inline(always)]
unsafe fn load(s: &[u32], i: usize) -> __m256i {
    // SAFETY: the caller's contract: i + 8 ≤ s.len().
    unsafe { _mm256_loadu_si256(s.as_ptr().add(i).cast()) }
}

/// The bilinear blends of `bilinear_piece` on `out.len()` lanes (a
/// multiple of 8), `[right, bottom, corner, fx, fy]` as long.
///
/// # Safety
/// The CPU has AVX2; every slice of `a` holds `out.len()` words.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn bilinear(out: &mut [u32], a: [&[u32]; 5]) {
    let [right, bottom, corner, fx, fy] = a;
    for i in (0..out.len()).step_by(8) {
        // SAFETY: i + 8 ≤ out.len() ≤ each slice's length.
        unsafe {
            let x = load(fx, i);
            let top = lerp8(load(out, i), load(right, i), x);
            let bot = lerp8(load(bottom, i), load(corner, i), x);
            _mm256_storeu_si256(out.as_mut_ptr().add(i).cast(), lerp8(top, bot, load(fy, i)));
        }
    }
}

/// Each word of the four index arrays replaced by the texel it names,
/// eight at a time, over the whole vectors of the shortest array;
/// returns how many words were done.
///
/// # Safety
/// The CPU has AVX2; every index in the arrays is below `t.len()`
/// (which is below 2^31).
#[target_feature(enable = "avx2")]
pub(super) unsafe fn gather<const K: usize>(t: &[[u8; 4]], idx: [&mut [u32]; K]) -> usize {
    let n = idx.iter().map(|a| a.len()).min().unwrap_or(0) / 8 * 8;
    let base = t.as_ptr().cast::<i32>();
    for a in idx {
        for i in (0..n).step_by(8) {
            // SAFETY: i + 8 ≤ n ≤ a.len(); each lane's index is below
            // t.len() (the caller's contract), so the gather reads
            // texels of t.
            unsafe {
                let p = a.as_mut_ptr().add(i).cast::<__m256i>();
                let k = _mm256_loadu_si256(p);
                _mm256_storeu_si256(p, _mm256_i32gather_epi32::<4>(base, k));
            }
        }
    }
    n
}

use super::PlanConsts;

/// `log2_branchless` on eight lanes: the same operations.
#[inline(always)]
unsafe fn log2(x: __m256) -> __m256 {
    let sub = _mm256_cmp_ps::<_CMP_LT_OQ>(x, _mm256_set1_ps(f32::MIN_POSITIVE));
    let y = _mm256_blendv_ps(x, _mm256_mul_ps(x, _mm256_set1_ps((1u64 << 32) as f32)), sub);
    let bits = _mm256_castps_si256(y);
    let e = _mm256_sub_epi32(
        _mm256_and_si256(_mm256_srli_epi32::<23>(bits), _mm256_set1_epi32(0xff)),
        _mm256_set1_epi32(127),
    );
    let e = _mm256_sub_epi32(e, _mm256_and_si256(_mm256_castps_si256(sub), _mm256_set1_epi32(32)));
    let m = _mm256_or_si256(
        _mm256_and_si256(bits, _mm256_set1_epi32(0x007f_ffff)),
        _mm256_set1_epi32(0x3f80_0000),
    );
    let m = _mm256_castsi256_ps(m);
    let one = _mm256_set1_ps(1.0);
    let t = _mm256_div_ps(_mm256_sub_ps(m, one), _mm256_add_ps(m, one));
    let t2 = _mm256_mul_ps(t, t);
    let c = |k: f32| _mm256_set1_ps(k);
    let inner = _mm256_add_ps(c(0.577_078), _mm256_mul_ps(t2, c(0.412_198)));
    let inner = _mm256_add_ps(c(0.961_797), _mm256_mul_ps(t2, inner));
    let p = _mm256_mul_ps(t, _mm256_add_ps(c(2.885_39), _mm256_mul_ps(t2, inner)));
    let r = _mm256_add_ps(_mm256_cvtepi32_ps(e), p);
    let inf = _mm256_set1_ps(f32::INFINITY);
    let r = _mm256_blendv_ps(r, x, _mm256_cmp_ps::<_CMP_EQ_OQ>(x, inf));
    let positive = _mm256_cmp_ps::<_CMP_GT_OQ>(x, _mm256_setzero_ps());
    _mm256_blendv_ps(_mm256_set1_ps(f32::NEG_INFINITY), r, positive)
}

/// The first level and the second's weight in 1/256 of up to eight
/// points, from their derivatives `[∂u/∂x, ∂v/∂x, ∂u/∂y, ∂v/∂y]`, as
/// `lod_piece` then `plan_piece` give them for `LINEAR_MIPMAP_LINEAR`
/// with a `LINEAR` magnification filter (the same operations in the
/// same order on each lane); lanes past the points read derivatives of
/// 0. False where a derivative is NaN (where `f32::max` and `vmaxps`
/// part ways).
///
/// # Safety
/// The CPU has AVX2; the slices of `d` are of one length, at most 8.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn trilinear_plan(
    d: [&[f32]; 4],
    k: &PlanConsts,
    level: &mut [u32; 8],
    weight: &mut [u32; 8],
) -> bool {
    let n = d[0].len().min(8);
    let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let live = _mm256_cmpgt_epi32(_mm256_set1_epi32(n as i32), lanes);
    // SAFETY: lanes below n are points of each slice; the others are
    // not read.
    let load = |s: &[f32]| unsafe { _mm256_maskload_ps(s.as_ptr(), live) };
    let (d0, d1, d2, d3) = (load(d[0]), load(d[1]), load(d[2]), load(d[3]));
    let nan = |x: __m256| _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_UNORD_Q>(x, x)) != 0;
    if nan(d0) || nan(d1) || nan(d2) || nan(d3) {
        return false;
    }
    let (w, h) = (_mm256_set1_ps(k.size[0]), _mm256_set1_ps(k.size[1]));
    let (ux, vx, uy, vy) = (
        _mm256_mul_ps(d0, w),
        _mm256_mul_ps(d1, h),
        _mm256_mul_ps(d2, w),
        _mm256_mul_ps(d3, h),
    );
    let lambda = if k.max_abs {
        let abs = |x: __m256| _mm256_andnot_ps(_mm256_set1_ps(-0.0), x);
        log2(_mm256_max_ps(
            _mm256_max_ps(_mm256_max_ps(abs(ux), abs(vx)), abs(uy)),
            abs(vy),
        ))
    } else {
        let sq = |a: __m256, b: __m256| _mm256_add_ps(_mm256_mul_ps(a, a), _mm256_mul_ps(b, b));
        _mm256_mul_ps(_mm256_set1_ps(0.5), log2(_mm256_max_ps(sq(ux, vx), sq(uy, vy))))
    };
    // SAFETY: the CPU has AVX2 (this function's contract).
    unsafe { plan_lanes(lambda, k, level, weight) };
    true
}

/// The first level and the second's weight in 1/256 of eight points
/// whose λ before bias and clamps is `lambda`: `trilinear_plan`'s tail,
/// which is `lod_piece`'s clamps and `plan_piece`.
///
/// # Safety
/// The CPU has AVX2.
#[inline(always)]
unsafe fn plan_lanes(lambda: __m256, k: &PlanConsts, level: &mut [u32; 8], weight: &mut [u32; 8]) {
    // `clamp_lod(λ + bias)`: the lower bound, then the upper.
    let l = _mm256_add_ps(lambda, _mm256_set1_ps(k.bias));
    let (lo, hi) = (_mm256_set1_ps(k.lod[0]), _mm256_set1_ps(k.lod[1]));
    let l = _mm256_blendv_ps(l, lo, _mm256_cmp_ps::<_CMP_LT_OQ>(l, lo));
    let l = _mm256_blendv_ps(l, hi, _mm256_cmp_ps::<_CMP_GT_OQ>(l, hi));
    // `LevelRule::levels`, linear: NaN reads 0; at or below 0 the
    // magnification filter on level 0.
    let lam = _mm256_blendv_ps(l, _mm256_setzero_ps(), _mm256_cmp_ps::<_CMP_UNORD_Q>(l, l));
    let magnified = _mm256_cmp_ps::<_CMP_LE_OQ>(lam, _mm256_setzero_ps());
    let top = _mm256_set1_ps(k.top);
    let ll = _mm256_min_ps(_mm256_max_ps(lam, _mm256_setzero_ps()), top);
    let di = _mm256_cvttps_epi32(ll);
    let df = _mm256_cvtepi32_ps(di);
    let mut f = _mm256_sub_ps(ll, df);
    if let Some(b) = k.band {
        #[allow(clippy::manual_clamp)]
        let b = b.max(0.0).min(0.5);
        f = if b >= 0.5 {
            _mm256_and_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(f, _mm256_set1_ps(0.5)), _mm256_set1_ps(1.0))
        } else {
            let r = _mm256_mul_ps(
                _mm256_sub_ps(f, _mm256_set1_ps(b)),
                _mm256_set1_ps(1.0 / (1.0 - 2.0 * b)),
            );
            _mm256_min_ps(_mm256_max_ps(r, _mm256_setzero_ps()), _mm256_set1_ps(1.0))
        };
    }
    let f = _mm256_andnot_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(df, top), f);
    // `plan_piece`: the weight rounded, a full one the next level alone.
    let x = _mm256_add_ps(_mm256_mul_ps(f, _mm256_set1_ps(256.0)), _mm256_set1_ps(0.5));
    let x = _mm256_min_ps(
        _mm256_max_ps(x, _mm256_set1_ps(-2_147_483_648.0)),
        _mm256_set1_ps(2_147_483_520.0),
    );
    let w = _mm256_min_epu32(_mm256_cvttps_epi32(x), _mm256_set1_epi32(256));
    let full = _mm256_cmpeq_epi32(w, _mm256_set1_epi32(256));
    let d = _mm256_sub_epi32(di, full);
    let w = _mm256_andnot_si256(full, w);
    let m = _mm256_castps_si256(magnified);
    // SAFETY: both arrays hold eight words.
    unsafe {
        _mm256_storeu_si256(level.as_mut_ptr().cast(), _mm256_andnot_si256(m, d));
        _mm256_storeu_si256(weight.as_mut_ptr().cast(), _mm256_andnot_si256(m, w));
    }
}

/// `plan_lanes` of every point of a piece whose λ before bias and
/// clamps at point i is max(x[0] + i·x[1], y[0] + i·y[1]) (a
/// `LodLine`'s model, the same operations), eight at a time: the
/// levels and weights of points past the piece are written too.
///
/// # Safety
/// The CPU has AVX2; both arrays are of one length, a multiple of 8.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn line_plan([x, y]: [[f32; 2]; 2], k: &PlanConsts, levels: &mut [u32], weights: &mut [u32]) {
    let n = levels.len().min(weights.len()) / 8 * 8;
    let mut i = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
    let (x0, xs, y0, ys) = (
        _mm256_set1_ps(x[0]),
        _mm256_set1_ps(x[1]),
        _mm256_set1_ps(y[0]),
        _mm256_set1_ps(y[1]),
    );
    for start in (0..n).step_by(8) {
        let lambda = _mm256_max_ps(
            _mm256_add_ps(x0, _mm256_mul_ps(i, xs)),
            _mm256_add_ps(y0, _mm256_mul_ps(i, ys)),
        );
        let (mut level, mut weight) = ([0u32; 8], [0u32; 8]);
        // SAFETY: the CPU has AVX2 (this function's contract).
        unsafe { plan_lanes(lambda, k, &mut level, &mut weight) };
        levels[start..start + 8].copy_from_slice(&level);
        weights[start..start + 8].copy_from_slice(&weight);
        i = _mm256_add_ps(i, _mm256_set1_ps(8.0));
    }
}

/// `a ← lerp8(a, b, w)` on `a.len()` lanes (a multiple of 8).
///
/// # Safety
/// The CPU has AVX2; `b` and `w` hold `a.len()` words.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn levels(a: &mut [u32], b: &[u32], w: &[u32]) {
    for i in (0..a.len()).step_by(8) {
        // SAFETY: i + 8 ≤ a.len() ≤ b.len(), w.len().
        unsafe {
            let v = lerp8(load(a, i), load(b, i), load(w, i));
            _mm256_storeu_si256(a.as_mut_ptr().add(i).cast(), v);
        }
    }
}
