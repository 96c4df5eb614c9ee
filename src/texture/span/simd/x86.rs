//! AVX2 twins of the span sampler's loops. The piece loop compiled for
//! AVX2; for the bilinear path: texel gathers, eight a time, and [`lerp8`]
//! on eight lanes for short runs padded to whole vectors (`repeat::lerp`:
//! the same integer operations on each 16-bit half, no product or sum
//! carrying across a half, 255·256 + 128 < 2^16), so the same bits; the
//! LOD plans of eight points in registers.

use core::arch::x86_64::*;

/// `lerp8` on eight lanes.
#[inline(always)]
unsafe fn lerp8(a: __m256i, b: __m256i, w: __m256i) -> __m256i {
    // SAFETY: the callers enable AVX2.
    unsafe { crate::texture::repeat::lerp::<crate::texture::repeat::Avx2>(a, b, w) }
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

use super::super::{FixedPlan, Lod, SpanScratch};
use super::PlanConsts;
use crate::texture::{Sampler, Texture};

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
/// The CPU has AVX2; the slices of `d` are of one length, at most 8;
/// `size` is level 0's width and height, `max_abs` whether the LOD is
/// `LodMode::MaxAbs`'s.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn trilinear_plan(
    d: [&[f32]; 4],
    k: &PlanConsts,
    (size, max_abs): ([f32; 2], bool),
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
    let (w, h) = (_mm256_set1_ps(size[0]), _mm256_set1_ps(size[1]));
    let (ux, vx, uy, vy) = (
        _mm256_mul_ps(d0, w),
        _mm256_mul_ps(d1, h),
        _mm256_mul_ps(d2, w),
        _mm256_mul_ps(d3, h),
    );
    let lambda = if max_abs {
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

/// `Texture::sample_span_any` compiled for AVX2 (8 lanes of 32 bits where
/// the baseline has 4): the same operations, so the same bits.
///
/// # Safety
/// The CPU has AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn sample_span<const N: usize>(
    tex: &Texture,
    u: &[f32],
    v: &[f32],
    lod: Lod<'_>,
    s: &Sampler,
    out: &mut [[u8; 4]],
    sc: &mut SpanScratch<N>,
) {
    tex.sample_span_any(u, v, lod, s, out, sc)
}

/// [`sample_span`] for one kind of LOD each: with the kind known, the
/// other kinds' paths drop out, and with them the set-up the compiler
/// hoists for them to the function's entry (a small triangle's span of 6
/// points paid about 200 instructions of it a call).
///
/// # Safety
/// The CPU has AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn sample_fixed<const N: usize>(
    tex: &Texture,
    u: &[f32],
    v: &[f32],
    (lambda, plan): (f32, Option<FixedPlan>),
    s: &Sampler,
    out: &mut [[u8; 4]],
    sc: &mut SpanScratch<N>,
) {
    tex.sample_span_any(u, v, Lod::Fixed(lambda, plan), s, out, sc)
}

/// See [`sample_fixed`].
///
/// # Safety
/// The CPU has AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn sample_grad<const N: usize>(
    tex: &Texture,
    u: &[f32],
    v: &[f32],
    d: [&[f32]; 4],
    s: &Sampler,
    out: &mut [[u8; 4]],
    sc: &mut SpanScratch<N>,
) {
    tex.sample_span_any(u, v, Lod::Grad(d), s, out, sc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::span::plan::{plan_piece, PlanConsts};
    use crate::texture::span::{SpanScratch, PIECE};
    use crate::texture::{lerp8, LevelRule};
    use alloc::vec;
    use alloc::vec::Vec;

    #[test]
    fn trilinear_plan_in_registers_is_lod_piece_then_plan_piece() {
        use crate::texture::LodMode;
        if !crate::cpu::avx2() {
            return;
        }
        let mut next = crate::test_rng::xorshift(0x510e_527f_ade6_82d1u64);
        let special = [
            0.0f32,
            -0.0,
            1e-40,
            -3e-39,
            1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1.0,
            0.5,
        ];
        for case in 0..4000 {
            let n = 1 + case % 8;
            let size = 1u32 << (next() % 10);
            let tex = Texture::from_texels(size, size, vec![[0; 4]; (size * size) as usize]).unwrap();
            let mut tex = tex;
            tex.generate_mipmaps(false);
            let mut s = Sampler::default();
            let pick = |next: &mut dyn FnMut() -> u64, a: &[f32]| a[(next() % a.len() as u64) as usize];
            // Biases near 66 lift the footprints of about 2^−66 texels
            // (squares below f32's normal range) into the chain.
            s.lod_bias = pick(&mut next, &[0.0, 0.5, -1.25, 3.0, 100.0, -100.0, 66.0, 70.5]);
            s.min_lod = pick(&mut next, &[-1000.0, 0.0, 1.5, 4.0]);
            s.max_lod = pick(&mut next, &[1000.0, 2.0, 0.25, 7.5]);
            s.lod_mode = [LodMode::Exact, LodMode::MaxAbs, LodMode::Brilinear][(next() % 3) as usize];
            s.brilinear_band = pick(&mut next, &[0.375, 0.0, 0.1, 0.5, 0.7, f32::NAN]);
            let d: Vec<Vec<f32>> = (0..4)
                .map(|_| {
                    (0..n)
                        .map(|_| match next() % 5 {
                            0 => pick(&mut next, &special),
                            1 => (next() % 100_000) as f32 / 1e6 - 0.05,
                            2 => (next() % 1000) as f32 * 1e-23,
                            _ => (next() % 1000) as f32 / 1000.0 * 2f32.powi((next() % 20) as i32 - 14),
                        })
                        .collect()
                })
                .collect();
            let d = [&d[0][..], &d[1][..], &d[2][..], &d[3][..]];
            let mut lambda = vec![0f32; n];
            tex.lod_piece(d, &s, &mut lambda);
            let rule = LevelRule::new(&s, tex.levels.len());
            let mut sc = SpanScratch::<PIECE>::new();
            plan_piece(&lambda, &rule, &mut sc.l1, &mut sc.wt, &mut sc.lin);
            let k = PlanConsts::new(&tex, &s);
            let (mut level, mut weight) = ([0u32; 8], [0u32; 8]);
            // SAFETY: AVX2 was just detected; the slices hold n ≤ 8 points.
            assert!(unsafe {
                trilinear_plan(
                    d,
                    &k,
                    (
                        [tex.levels[0].width as f32, tex.levels[0].height as f32],
                        s.lod_mode == LodMode::MaxAbs,
                    ),
                    &mut level,
                    &mut weight,
                )
            });
            assert_eq!(
                &level[..n],
                &sc.l1[..n],
                "case {case}: levels, λ {lambda:?}, d {d:?}, {s:?}"
            );
            assert_eq!(
                &weight[..n],
                &sc.wt[..n],
                "case {case}: weights, λ {lambda:?}, d {d:?}, {s:?}"
            );
        }
    }

    /// The AVX2 blends against `lerp8` word by word: every weight from 0
    /// to 256 with random words, and the extremes of every byte.
    #[test]
    fn vector_blends_are_lerp8() {
        if !crate::cpu::avx2() {
            return;
        }
        let mut next = crate::test_rng::xorshift(0x6a09_e667_f3bc_c909u64);
        let edge = [0u32, 0xffff_ffff, 0x00ff_00ff, 0xff00_ff00];
        for w in 0..=256u32 {
            for round in 0..4 {
                let word = |next: &mut dyn FnMut() -> u64, i: usize| {
                    if round == 0 {
                        edge[i % 4]
                    } else {
                        next() as u32
                    }
                };
                let a: Vec<u32> = (0..16).map(|i| word(&mut next, i)).collect();
                let b: Vec<u32> = (0..16).map(|i| word(&mut next, i + 1)).collect();
                let ws: Vec<u32> = (0..16)
                    .map(|i| if i % 3 == 0 { w } else { (next() % 257) as u32 })
                    .collect();
                let mut got = a.clone();
                // SAFETY: AVX2 was just detected; all slices hold 16 words.
                unsafe { levels(&mut got, &b, &ws) };
                let want: Vec<u32> = (0..16).map(|i| lerp8(a[i], b[i], ws[i])).collect();
                assert_eq!(got, want, "levels, w {w}");
                let (fx, fy) = (&ws, &ws.iter().rev().copied().collect::<Vec<_>>());
                let (r, c) = (&b, &a.iter().map(|x| x.rotate_left(8)).collect::<Vec<_>>());
                let mut got = a.clone();
                // SAFETY: as above.
                unsafe { bilinear(&mut got, [r, &b, c, fx, fy]) };
                let want: Vec<u32> = (0..16)
                    .map(|i| lerp8(lerp8(a[i], r[i], fx[i]), lerp8(b[i], c[i], fx[i]), fy[i]))
                    .collect();
                assert_eq!(got, want, "bilinear, w {w}");
            }
        }
    }
}
