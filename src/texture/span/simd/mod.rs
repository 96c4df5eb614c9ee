//! The span sampler's instruction-set choices, the only part of it that
//! asks the CPU: each function here does its whole job with portable code
//! (written for 128-bit lanes, which is what SSE2, NEON and simd128 give
//! the compiler) and hands the part a vector twin does better to the one
//! in `x86.rs` where the CPU has it. Every twin gives the portable bits
//! (`tests.rs` compares them).

use super::plan::PlanConsts;
#[cfg(rasterops_x86)]
use super::SHORT_LANES;
use super::{repeat, KernelLevel, LevelRule, Lod, Sampler, SpanScratch, Texture, LANES};
use crate::texture::lerp8;

#[cfg(rasterops_x86)]
mod x86;

/// Runs of at least this many points take the sixteen-lane kernel where
/// the CPU has AVX-512 (zmm for runs of 16 to 63 points made the tunnel
/// 4 % slower; the floor's pieces of 128 gain 8–11 %).
#[cfg(rasterops_x86)]
const WIDE_RUN: usize = 64;

/// Whether a run of bilinear samples goes through the register kernel
/// (`run_kernel`) rather than the array loops (`filter_level`, then
/// `blend_levels`): on x86-64, whose four SSE2 lanes (`repeat::sse2`)
/// already beat the loops (the floor at `--isa baseline` 1.8–1.95× tiny-
/// skia against 1.55–1.65× through the loops, interleaved runs), and
/// wherever there are eight lanes or more. The portable four lanes, which
/// the compiler spills, measured slower than the loops.
#[inline(always)]
pub(super) fn kernel_beats_loops() -> bool {
    cfg!(rasterops_sse2) || crate::cpu::avx2()
}

/// The vector kernel over the points: sixteen lanes for long runs where
/// the CPU has AVX-512, eight for the rest where it has AVX2, four
/// elsewhere (SSE2 on x86-64, portable code off it): the same bits.
///
/// # Safety
/// The levels are the kernel's (power-of-two sides, width × height
/// texels); weights given one a point hold as many words as there are
/// points.
#[inline(always)]
pub(super) unsafe fn run_kernel(
    a: KernelLevel<'_>,
    b: Option<(KernelLevel<'_>, repeat::Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        let n = u.len().min(v.len()).min(out.len());
        let whole = if n >= WIDE_RUN && crate::cpu::avx512() {
            n / 16 * 16
        } else {
            0
        };
        #[inline(always)]
        fn part(w: repeat::Weights<'_>, r: core::ops::Range<usize>) -> repeat::Weights<'_> {
            match w {
                repeat::Weights::Each(e) => repeat::Weights::Each(&e[r]),
                all => all,
            }
        }
        if whole > 0 {
            let b = b.map(|(l, w)| (l, part(w, 0..whole)));
            // SAFETY: the CPU has AVX-512; the levels are the kernel's;
            // the weights, where given per point, hold `whole` words.
            unsafe { repeat::bilinear16(a, b, &u[..whole], &v[..whole], &mut out[..whole]) };
        }
        if whole < n {
            let b = b.map(|(l, w)| (l, part(w, whole..n)));
            // SAFETY: the CPU has AVX2; as above, for the rest.
            unsafe { repeat::bilinear8(a, b, &u[whole..n], &v[whole..n], &mut out[whole..n]) };
        }
        return;
    }
    // SAFETY: the caller's contract, passed on.
    unsafe { repeat::bilinear4(a, b, u, v, out) }
}

impl Texture {
    /// The piece loop (`sample_span_any`), compiled for AVX2 where the CPU
    /// has it (8 lanes of 32 bits where the baseline has 4: the same
    /// operations, so the same bits).
    #[inline(always)]
    pub(super) fn sample_span<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch<N>,
    ) {
        #[cfg(rasterops_x86)]
        if crate::cpu::avx2() {
            // SAFETY: the functions only enable AVX2 for the compiler, and
            // the CPU has just been found to have it.
            return unsafe {
                match lod {
                    Lod::Grad(d) => x86::sample_grad(self, u, v, d, s, out, sc),
                    Lod::Fixed(l, plan) => x86::sample_fixed(self, u, v, (l, plan), s, out, sc),
                    Lod::PerPoint(_) => x86::sample_span(self, u, v, lod, s, out, sc),
                }
            };
        }
        self.sample_span_any(u, v, lod, s, out, sc)
    }
}

/// Each word of the index arrays replaced by the texel of `t` it names:
/// with AVX2, eight of each array per gather where gathers beat loads
/// (`cpu::loads_beat_gathers`); the rest (and without AVX2, or with slow
/// gathers, all) in one loop over the arrays together: K loads and
/// stores per turn.
///
/// # Safety
/// Every index in the arrays is below `t.len()`, which is below 2^31.
#[inline(always)]
pub(super) unsafe fn texels<const K: usize>(t: &[[u8; 4]], mut idx: [&mut [u32]; K]) {
    let n = idx.iter().map(|a| a.len()).min().unwrap_or(0);
    #[cfg(rasterops_x86)]
    let done = if n >= LANES && crate::cpu::avx2() && !crate::cpu::loads_beat_gathers() {
        let idx = idx.each_mut().map(|a| &mut a[..n]);
        // SAFETY: the CPU has AVX2; every index is below t.len() (the
        // caller's contract).
        unsafe { x86::gather(t, idx) }
    } else {
        0
    };
    #[cfg(not(rasterops_x86))]
    let done = 0;
    for i in done..n {
        for a in idx.iter_mut() {
            let k = &mut a[i];
            debug_assert!((*k as usize) < t.len());
            // SAFETY: the caller's contract: k < t.len(). The checked
            // index costs a compare and branch per texel, 4 per bilinear
            // sample (callgrind: 148.7 M against 136.0 M instructions for
            // the floor frame).
            *k = u32::from_le_bytes(unsafe { *t.get_unchecked(*k as usize) });
        }
    }
}

/// The three bilinear blends (top row, bottom row, then between them)
/// of the texels in `out` and `[right, bottom, corner]` at the 1/256
/// fractions `[fx, fy]`, over the first `lanes` words (the points and the
/// padded lanes of a short run, see `padded`) in one pass. With AVX2 every
/// whole vector goes through the 16-bit multiplies of `x86::bilinear` (the
/// compiler's loop multiplies in 32 bits, two µops each, and runs a short
/// run a point at a time).
#[inline(always)]
pub(super) fn bilinear_blends(out: &mut [u32], corners: [&[u32]; 3], [fx, fy]: [&[u32]; 2], lanes: usize, n: usize) {
    let [right, bottom, corner] = corners;
    let done = vector_blends(out, [right, bottom, corner, fx, fy], lanes, n);
    let (right, bottom, corner, fx, fy) = (&right[..n], &bottom[..n], &corner[..n], &fx[..n], &fy[..n]);
    for i in done..n {
        let top = lerp8(out[i], right[i], fx[i]);
        out[i] = lerp8(top, lerp8(bottom[i], corner[i], fx[i]), fy[i]);
    }
}

/// The words of [`bilinear_blends`] a vector twin blends (the lanes of a
/// short padded run, else the points' whole vectors): how many it did.
#[cfg(rasterops_x86)]
#[inline(always)]
fn vector_blends(out: &mut [u32], a: [&[u32]; 5], lanes: usize, n: usize) -> usize {
    if !crate::cpu::avx2() {
        return 0;
    }
    let whole = if lanes <= SHORT_LANES && lanes.is_multiple_of(LANES) {
        lanes
    } else {
        n / LANES * LANES
    };
    // SAFETY: the CPU has AVX2; every slice holds `whole` words.
    unsafe { x86::bilinear(&mut out[..whole], a.map(|a| &a[..whole])) };
    whole
}

/// No vector twin here: none of [`bilinear_blends`]' words.
#[cfg(not(rasterops_x86))]
#[inline(always)]
fn vector_blends(_: &mut [u32], _: [&[u32]; 5], _: usize, _: usize) -> usize {
    0
}

/// `a ← lerp8(a, b, w)` between two levels' samples, through the vector
/// blends for a padded short run.
#[inline(always)]
pub(super) fn blend_levels(a: &mut [u32], b: &[u32], w: &[u32]) {
    let n = a.len().min(b.len()).min(w.len());
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        let whole = n / LANES * LANES;
        // SAFETY: the CPU has AVX2; b and w hold at least `whole` words.
        unsafe { x86::levels(&mut a[..whole], &b[..whole], &w[..whole]) };
        return lerp_words(&mut a[whole..n], &b[whole..n], &w[whole..n]);
    }
    lerp_words(&mut a[..n], &b[..n], &w[..n])
}

/// `a ← lerp8(a, b, w)` for every word: `a + (b − a)·w/256` per byte,
/// rounded (w in 0..=256).
#[inline(always)]
fn lerp_words(a: &mut [u32], b: &[u32], w: &[u32]) {
    for ((a, &b), &w) in a.iter_mut().zip(b).zip(w) {
        *a = lerp8(*a, b, w);
    }
}

/// The first level and weight of each point of a piece whose λ before
/// bias and clamps at point i is max(x[0] + i·x[1], y[0] + i·y[1]) (a
/// `LodLine`'s model): `x86::line_plan` where the CPU has AVX2, else the
/// same operations a point at a time ([`PlanConsts::plan_one`]; `max` as
/// `vmaxps` takes it, the second operand where either is NaN).
/// `levels` and `weights` are of one length, a multiple of 8.
#[inline(always)]
pub(super) fn line_levels(lines: [[f32; 2]; 2], k: &PlanConsts, levels: &mut [u32], weights: &mut [u32]) {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        // SAFETY: the CPU has AVX2; the caller gives whole vectors.
        return unsafe { x86::line_plan(lines, k, levels, weights) };
    }
    let [x, y] = lines;
    for (i, (l, w)) in levels.iter_mut().zip(weights.iter_mut()).enumerate() {
        let fi = i as f32;
        let (a, b) = (x[0] + fi * x[1], y[0] + fi * y[1]);
        (*l, *w) = k.plan_one(if a > b { a } else { b });
    }
}

/// The first level and the second's weight in 1/256 of up to eight
/// points (the length of `d`'s slices, all one) from their derivatives,
/// for `LINEAR_MIPMAP_LINEAR` with `LINEAR` magnification under `s`: what
/// `lod_piece` then `plan_piece` give them, through `x86::trilinear_plan`
/// in registers where the CPU has AVX2 and no derivative is NaN.
#[inline(always)]
pub(super) fn trilinear_plan(
    tex: &Texture,
    d: [&[f32]; 4],
    s: &Sampler,
    level: &mut [u32; LANES],
    weight: &mut [u32; LANES],
) {
    let n = d.iter().map(|d| d.len()).min().unwrap_or(0).min(LANES);
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        let k = PlanConsts::new(tex, s);
        let size = [tex.levels[0].width as f32, tex.levels[0].height as f32];
        let max_abs = s.lod_mode == crate::texture::LodMode::MaxAbs;
        // SAFETY: the CPU has AVX2; the slices are n ≤ 8 long.
        if unsafe { x86::trilinear_plan(d.map(|d| &d[..n]), &k, (size, max_abs), level, weight) } {
            return;
        }
    }
    let mut lambda = [0f32; LANES];
    tex.lod_piece(d.map(|d| &d[..n]), s, &mut lambda[..n]);
    let mut linear = [0u32; LANES];
    super::plan_piece(
        &lambda[..n],
        &LevelRule::new(s, tex.levels.len()),
        level,
        weight,
        &mut linear,
    );
}
