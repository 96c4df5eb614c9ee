//! Sampling many points at once: the fixed-point RGBA8 path of
//! [`Texture::sample_rgba8`] laid out as loops over arrays (coordinates,
//! then texel fetches, then byte-wise filtering) that the compiler turns
//! into SIMD. Every result is bit-for-bit the per-point path's; points the
//! fast loops do not cover (non-power-of-two or non-repeating levels, a
//! piece whose points straddle mip levels, mixed filters, anisotropy,
//! borders, non-finite coordinates) take the per-point path.

use super::{lerp8, Filter, Level, LevelRule, Sampler, Texture, Wrap};

/// Points per internal piece (the arrays live on the stack).
const PIECE: usize = 128;

/// The span sampler's working arrays, kept between calls: zeroing them
/// for every piece cost more than some of the loops that use them.
pub(crate) struct SpanScratch {
    l1: [u32; PIECE],
    l2: [u32; PIECE],
    wt: [u32; PIECE],
    lambda: [f32; PIECE],
    first: [u32; PIECE],
    second: [u32; PIECE],
    bil: BilinearScratch,
}

struct BilinearScratch {
    /// Texel indices (nearest filtering).
    idx: [u32; PIECE],
    fx: [u32; PIECE],
    fy: [u32; PIECE],
    right: [u32; PIECE],
    bottom: [u32; PIECE],
    corner: [u32; PIECE],
}

impl SpanScratch {
    pub(crate) fn new() -> Self {
        let z = [0u32; PIECE];
        SpanScratch {
            l1: z,
            l2: z,
            wt: z,
            lambda: [0.0; PIECE],
            first: z,
            second: z,
            bil: BilinearScratch {
                idx: z,
                fx: z,
                fy: z,
                right: z,
                bottom: z,
                corner: z,
            },
        }
    }
}

/// How the LOD of a span is given.
#[derive(Clone, Copy)]
enum Lod<'a> {
    /// Per-point derivatives `[∂u/∂x, ∂v/∂x, ∂u/∂y, ∂v/∂y]`.
    Grad([&'a [f32]; 4]),
    /// One λ for every point (`textureLod`).
    Fixed(f32),
    /// A λ per point.
    PerPoint(&'a [f32]),
}

impl Texture {
    /// [`Texture::sample_rgba8`] at `n` points: `out[i]` is the sample at
    /// `(u[i], v[i])` with derivatives `d[0][i]` = ∂u/∂x, `d[1][i]` =
    /// ∂v/∂x, `d[2][i]` = ∂u/∂y, `d[3][i]` = ∂v/∂y; `n` the shortest
    /// length given. The results equal the per-point calls exactly.
    ///
    /// ```
    /// use rasterops::texture::{Sampler, Texture};
    /// let mut tex = Texture::from_texels(4, 4, (0..16u8).map(|i| [i * 16, 0, 0, 255]).collect())?;
    /// tex.generate_mipmaps(false);
    /// let s = Sampler::default();
    /// let (u, v) = ([0.1, 0.6], [0.3, 0.9]);
    /// let d = [0.3f32; 2];
    /// let mut out = [[0u8; 4]; 2];
    /// tex.sample_grad_span_rgba8(&u, &v, [&d, &d, &d, &d], &s, &mut out);
    /// assert_eq!(out[1], tex.sample_rgba8(0.6, 0.9, [0.3; 4], &s));
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    pub fn sample_grad_span_rgba8(&self, u: &[f32], v: &[f32], d: [&[f32]; 4], s: &Sampler, out: &mut [[u8; 4]]) {
        self.sample_span(u, v, Lod::Grad(d), s, out, &mut SpanScratch::new())
    }

    /// [`Texture::sample_grad_span_rgba8`] with working arrays the caller
    /// keeps between calls.
    pub(crate) fn sample_grad_span_rgba8_in(
        &self,
        u: &[f32],
        v: &[f32],
        d: [&[f32]; 4],
        s: &Sampler,
        out: &mut [[u8; 4]],
        scratch: &mut SpanScratch,
    ) {
        self.sample_span(u, v, Lod::Grad(d), s, out, scratch)
    }

    /// [`Texture::sample_lod_rgba8`] at `n` points, point `i` at level of
    /// detail `lambda[i]`; the results equal the per-point calls exactly.
    pub fn sample_lambda_span_rgba8(&self, u: &[f32], v: &[f32], lambda: &[f32], s: &Sampler, out: &mut [[u8; 4]]) {
        self.sample_span(u, v, Lod::PerPoint(lambda), s, out, &mut SpanScratch::new())
    }

    /// [`Texture::sample_lod_span_rgba8`] with the caller's working arrays.
    pub(crate) fn sample_lod_span_rgba8_in(
        &self,
        u: &[f32],
        v: &[f32],
        lambda: f32,
        s: &Sampler,
        out: &mut [[u8; 4]],
        scratch: &mut SpanScratch,
    ) {
        self.sample_span(u, v, Lod::Fixed(lambda), s, out, scratch)
    }

    /// [`Texture::sample_lod_rgba8`] at `n` points, all at level of detail
    /// `lambda`; the results equal the per-point calls exactly.
    pub fn sample_lod_span_rgba8(&self, u: &[f32], v: &[f32], lambda: f32, s: &Sampler, out: &mut [[u8; 4]]) {
        self.sample_span(u, v, Lod::Fixed(lambda), s, out, &mut SpanScratch::new())
    }

    fn sample_span(&self, u: &[f32], v: &[f32], lod: Lod<'_>, s: &Sampler, out: &mut [[u8; 4]], sc: &mut SpanScratch) {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the function only enables AVX2 for the compiler, and
            // the CPU has just been found to have it.
            return unsafe { self.sample_span_avx2(u, v, lod, s, out, sc) };
        }
        self.sample_span_any(u, v, lod, s, out, sc)
    }

    /// The same loops compiled for AVX2 (8 lanes of 32 bits where the
    /// baseline has 4): same operations, so the same bits.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    #[target_feature(enable = "avx2")]
    fn sample_span_avx2(
        &self,
        u: &[f32],
        v: &[f32],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch,
    ) {
        self.sample_span_any(u, v, lod, s, out, sc)
    }

    #[inline(always)]
    fn sample_span_any(
        &self,
        u: &[f32],
        v: &[f32],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch,
    ) {
        let mut n = u.len().min(v.len()).min(out.len());
        match lod {
            Lod::Grad(d) => n = d.iter().fold(n, |n, d| n.min(d.len())),
            Lod::PerPoint(l) => n = n.min(l.len()),
            Lod::Fixed(_) => {}
        }
        let mut start = 0;
        while start < n {
            let end = (start + PIECE).min(n);
            let piece_lod = match lod {
                Lod::Grad(d) => Lod::Grad(d.map(|d| &d[start..end])),
                Lod::PerPoint(l) => Lod::PerPoint(&l[start..end]),
                fixed => fixed,
            };
            self.sample_piece(&u[start..end], &v[start..end], piece_lod, s, &mut out[start..end], sc);
            start = end;
        }
    }

    /// One piece of at most [`PIECE`] points.
    #[inline(always)]
    fn sample_piece(&self, u: &[f32], v: &[f32], lod: Lod<'_>, s: &Sampler, out: &mut [[u8; 4]], sc: &mut SpanScratch) {
        let n = out.len();
        // The per-point path, for the cases the array loops do not cover.
        let per_point = |out: &mut [[u8; 4]]| {
            for (i, o) in out.iter_mut().enumerate() {
                *o = match lod {
                    Lod::Grad(d) => self.sample_rgba8(u[i], v[i], [d[0][i], d[1][i], d[2][i], d[3][i]], s),
                    Lod::Fixed(l) => self.sample_lod_rgba8(u[i], v[i], l, s),
                    Lod::PerPoint(l) => self.sample_lod_rgba8(u[i], v[i], l[i], s),
                };
            }
        };
        // The cases the per-point path itself sends to the f32 filters.
        let border = s.wrap_s == Wrap::ClampToBorder || s.wrap_t == Wrap::ClampToBorder;
        // Finite, and within the range where the fast loops' conversions
        // equal the per-point path's saturating ones (texel coordinates in
        // 1/256 below 2^31 at level 0, the largest).
        let l0 = &self.levels[0];
        let big = |c: &[f32], size: u32| c.iter().fold(0f32, |m, x| m.max(x.abs())) * size as f32 * 256.0 >= 2.0e9;
        let finite =
            u.iter().chain(v).fold(true, |ok, x| ok & x.is_finite()) && !big(u, l0.width) && !big(v, l0.height);
        let aniso = matches!(lod, Lod::Grad(_)) && s.max_anisotropy > 1.0;
        if border || !finite || aniso {
            return per_point(out);
        }
        // (first level, second level, weight of the second in 1/256) per
        // point: the per-point path's `plan`, or level 0 without a LOD when
        // the filters make λ irrelevant (as `sample_rgba8` does).
        let SpanScratch {
            l1,
            l2,
            wt,
            lambda,
            first,
            second,
            bil,
        } = sc;
        let fixed_filter = matches!(
            (s.min_filter, s.mag_filter),
            (Filter::Nearest, Filter::Nearest) | (Filter::Linear, Filter::Linear)
        );
        let mut linear = [false; 2];
        let top = (self.levels.len() - 1) as u32;
        if fixed_filter {
            // Level 0 alone. The arrays are kept between calls: clear them.
            l1[..n].fill(0);
            l2[..n].fill(0);
            wt[..n].fill(0);
            linear[usize::from(s.min_filter == Filter::Linear)] = true;
        } else {
            match lod {
                Lod::Grad(d) => self.lod_piece(d, s, &mut lambda[..n]),
                Lod::Fixed(l) => lambda[..n].fill(l),
                Lod::PerPoint(l) => lambda[..n].copy_from_slice(&l[..n]),
            }
            let rule = LevelRule::new(s, self.levels.len());
            plan_piece(&lambda[..n], &rule, top, l1, l2, wt);
            if rule.one_filter() {
                linear[usize::from(rule.levels(0.0).2)] = true;
            } else {
                for &lam in &lambda[..n] {
                    linear[usize::from(rule.levels(lam).2)] = true;
                }
            }
        }
        let fast_level = |l: u32| {
            let lv = &self.levels[l as usize];
            s.wrap_s == Wrap::Repeat
                && s.wrap_t == Wrap::Repeat
                && lv.width.is_power_of_two()
                && lv.height.is_power_of_two()
        };
        if linear[0] == linear[1] {
            // Both filters within the piece (the mag/min switch between
            // NEAREST and LINEAR): per point.
            return per_point(out);
        }
        // Runs of points that read the same two levels go through the
        // array loops; a run is usually the whole piece.
        let mut start = 0;
        while start < n {
            let (a, b) = (l1[start], l2[start]);
            // The common case, a whole uniform piece, in one vectorized
            // pass; else find the run's end point by point.
            let same = |i: usize| (l1[i] == a) & (l2[i] == b);
            let uniform = (start..n).fold(true, |ok, i| ok & same(i));
            let mut end = if uniform { n } else { start + 1 };
            while end < n && same(end) {
                end += 1;
            }
            if !fast_level(a) || !fast_level(b) {
                // Slow wraps: per point, from the plan already made.
                for i in start..end {
                    let one = |l: u32| {
                        if linear[1] {
                            self.bilinear8(l as usize, u[i], v[i], s)
                        } else {
                            self.nearest8(l as usize, u[i], v[i], s)
                        }
                    };
                    out[i] = if wt[i] == 0 {
                        one(l1[i]).to_le_bytes()
                    } else {
                        lerp8(one(l1[i]), one(l2[i]), wt[i]).to_le_bytes()
                    };
                }
            } else {
                let (u, v, r) = (&u[start..end], &v[start..end], start..end);
                // Direct calls (no closure or function pointer), so that
                // they inline into the AVX2 copy.
                let level = |l: u32| &self.levels[l as usize];
                if linear[1] {
                    bilinear_piece(level(a), u, v, &mut first[r.clone()], bil);
                } else {
                    nearest_piece(level(a), u, v, &mut first[r.clone()], &mut bil.idx);
                }
                if wt[r.clone()].iter().any(|&w| w != 0) {
                    if linear[1] {
                        bilinear_piece(level(b), u, v, &mut second[r.clone()], bil);
                    } else {
                        nearest_piece(level(b), u, v, &mut second[r.clone()], &mut bil.idx);
                    }
                    lerp_words(&mut first[r.clone()], &second[r.clone()], &wt[r.clone()]);
                }
                for (o, &p) in out[r.clone()].iter_mut().zip(&first[r]) {
                    *o = p.to_le_bytes();
                }
            }
            start = end;
        }
    }
}

impl Texture {
    /// [`Texture::lod`] of every point, in a loop without branches (the
    /// same operations, so the same bits).
    #[inline(always)]
    fn lod_piece(&self, d: [&[f32]; 4], s: &Sampler, out: &mut [f32]) {
        let (w, h) = (self.levels[0].width as f32, self.levels[0].height as f32);
        let max_abs = s.lod_mode == super::LodMode::MaxAbs;
        let n = out.len();
        // Slices of the one length, so that the loop has no bounds checks
        // and vectorizes.
        let (d0, d1, d2, d3) = (&d[0][..n], &d[1][..n], &d[2][..n], &d[3][..n]);
        for (i, o) in out.iter_mut().enumerate() {
            let (ux, vx, uy, vy) = (d0[i] * w, d1[i] * h, d2[i] * w, d3[i] * h);
            let lambda = if max_abs {
                log2_branchless(ux.abs().max(vx.abs()).max(uy.abs()).max(vy.abs()))
            } else {
                0.5 * log2_branchless((ux * ux + vx * vx).max(uy * uy + vy * vy))
            };
            *o = s.clamp_lod(lambda + s.lod_bias);
        }
    }
}

/// [`LevelRule::levels`] of every λ of a piece, in a loop without branches:
/// the first level, the second (the next one up, or the same at the top
/// level `top`)
/// and the second's weight in 1/256 (`weight8`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn plan_piece(
    lambda: &[f32],
    rule: &LevelRule,
    top: u32,
    l1: &mut [u32; PIECE],
    l2: &mut [u32; PIECE],
    wt: &mut [u32; PIECE],
) {
    let n = lambda.len().min(PIECE);
    let (lambda, l1, l2, wt) = (&lambda[..n], &mut l1[..n], &mut l2[..n], &mut wt[..n]);
    rule.each(
        |i, (d, f, _)| {
            // `weight8`, with the conversion that vectorizes (f is in [0, 1]).
            let w = (to_i32(f * 256.0 + 0.5) as u32).min(256);
            // A full weight reads the second level alone: lerp8(a, b, 256)
            // is b exactly, so start from it (runs of weight 0 skip a level).
            let full = w == 256;
            let d = d + u32::from(full);
            l1[i] = d;
            l2[i] = (d + 1).min(top);
            wt[i] = if full { 0 } else { w };
        },
        lambda,
    );
}

/// `x as i32` for `x` inside i32's range, as the plain truncating
/// conversion, which vectorizes where the saturating `as` does not.
/// Outside the range (or NaN) the result is clamped, not `as`'s: callers
/// check their range first.
#[inline(always)]
pub(super) fn to_i32(x: f32) -> i32 {
    // max/min return the non-NaN operand: c is a number in range (clamp
    // would pass NaN through).
    #[allow(clippy::manual_clamp)]
    let c = x.max(-2_147_483_648.0).min(2_147_483_520.0);
    // SAFETY: c is not NaN and lies in [−2^31, 2^31 − 128], where the
    // conversion is defined.
    unsafe { c.to_int_unchecked::<i32>() }
}

/// `floorf(x) as i64`, truncated to i32, for |x| < 2^31 (see [`to_i32`]).
#[inline(always)]
fn floor_i32(x: f32) -> i32 {
    let t = to_i32(x);
    t - i32::from(t as f32 > x)
}

/// The LOD's `log2f` with selects instead of branches.
#[inline(always)]
fn log2_branchless(x: f32) -> f32 {
    let sub = x < f32::MIN_POSITIVE;
    let y = if sub { x * (1u64 << 32) as f32 } else { x };
    let bits = y.to_bits();
    let e = ((bits >> 23) & 0xff) as i32 - 127 - if sub { 32 } else { 0 };
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let p = t * (2.885_39 + t2 * (0.961_797 + t2 * (0.577_078 + t2 * 0.412_198)));
    let r = e as f32 + p;
    let r = if x == f32::INFINITY { x } else { r };
    if x > 0.0 {
        r
    } else {
        f32::NEG_INFINITY
    }
}

/// Nearest texels of a power-of-two, repeating level.
#[inline(always)]
fn nearest_piece(l: &Level, u: &[f32], v: &[f32], out: &mut [u32], idx: &mut [u32; PIECE]) {
    let (wf, hf) = (l.width as f32, l.height as f32);
    let (mw, mh, shift) = (l.width - 1, l.height - 1, l.width.trailing_zeros());
    let n = out.len();
    let (u, v) = (&u[..n], &v[..n]);
    for i in 0..n {
        // The per-point path's floor, then the repeat mask: only the low
        // bits of the texel index matter.
        let (x, y) = (floor_i32(u[i] * wf), floor_i32(v[i] * hf));
        idx[i] = ((y as u32 & mh) << shift) | (x as u32 & mw);
    }
    for (o, &k) in out.iter_mut().zip(idx.iter()) {
        *o = u32::from_le_bytes(l.texels[k as usize]);
    }
}

/// Bilinear samples of a power-of-two, repeating level, in 1/256 texel
/// weights (the per-point `bilinear8`).
#[inline(always)]
fn bilinear_piece(l: &Level, u: &[f32], v: &[f32], out: &mut [u32], sc: &mut BilinearScratch) {
    let n = out.len();
    let (wf, hf) = (l.width as f32, l.height as f32);
    let (mw, mh, shift) = (l.width - 1, l.height - 1, l.width.trailing_zeros());
    let BilinearScratch {
        fx,
        fy,
        right,
        bottom,
        corner,
        ..
    } = sc;
    let (u, v) = (&u[..n], &v[..n]);
    let (right, bottom, corner) = (&mut right[..n], &mut bottom[..n], &mut corner[..n]);
    // Texel indices of the four corners (row · 2^shift | column, each
    // masked to the level), then the texels in their place.
    for i in 0..n {
        let x = to_i32(u[i] * wf * 256.0 - 128.0);
        let y = to_i32(v[i] * hf * 256.0 - 128.0);
        let (c0, r0) = ((x >> 8) as u32 & mw, (y >> 8) as u32 & mh);
        let (c1, r1) = ((c0 + 1) & mw, (r0 + 1) & mh);
        fx[i] = (x & 255) as u32;
        fy[i] = (y & 255) as u32;
        out[i] = (r0 << shift) | c0;
        right[i] = (r0 << shift) | c1;
        bottom[i] = (r1 << shift) | c0;
        corner[i] = (r1 << shift) | c1;
    }
    // Every level of a texture holds at least width × height texels (its
    // constructors check), so this never panics; it bounds the reads below.
    let t = &l.texels[..l.width as usize * l.height as usize];
    // One loop for the four corners: four loads and stores per turn.
    for i in 0..n {
        for k in [&mut out[i], &mut right[i], &mut bottom[i], &mut corner[i]] {
            debug_assert!((*k as usize) < t.len());
            // SAFETY: every k was just built above as (r << shift) | c with
            // r ≤ height − 1 and c ≤ width − 1 = 2^shift − 1 (the masks),
            // so k ≤ width · height − 1 < t.len(). The checked index costs
            // a compare and branch per texel, 4 per sample (callgrind:
            // 148.7 M against 136.0 M instructions for the floor frame).
            *k = u32::from_le_bytes(unsafe { *t.get_unchecked(*k as usize) });
        }
    }
    lerp_words(out, &right[..n], &fx[..n]);
    lerp_words(&mut bottom[..n], &corner[..n], &fx[..n]);
    lerp_words(out, &bottom[..n], &fy[..n]);
}

/// `a ← lerp8(a, b, w)` for every word: `a + (b − a)·w/256` per byte,
/// rounded (w in 0..=256).
#[inline(always)]
fn lerp_words(a: &mut [u32], b: &[u32], w: &[u32]) {
    for ((a, &b), &w) in a.iter_mut().zip(b).zip(w) {
        *a = lerp8(*a, b, w);
    }
}
