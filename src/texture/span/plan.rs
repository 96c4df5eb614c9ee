//! What a span reads, decided before any texel is: the LOD of each
//! point (`lod_piece`), the levels and weights it gives (`plan_piece`,
//! [`FixedPlan`], [`PlanConsts`]), and the plans that hand a whole span to
//! the vector kernel ([`KernelPlan`], [`LinePlan`]).

use super::simd;
use super::{repeat, simd::line_levels, simd::run_kernel, to_i32, Short, LANES};
use crate::texture::{Filter, LevelRule, Sampler, Texture, Wrap};

/// What one λ reads, from [`fixed_plan`]: the first level, the weight in
/// 1/256 of the level above it, and whether the filter is bilinear. A
/// caller that samples many spans at one λ (a small triangle's) plans it
/// once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct FixedPlan {
    /// The first level read.
    pub level: u32,
    /// The weight in 1/256 of the level above it (0: the first alone).
    pub weight: u32,
    /// Whether the filter is bilinear.
    pub linear: bool,
}

/// A level as the vector kernel reads it: its texels (width × height of
/// them) and its power-of-two sides.
pub(super) type KernelLevel<'t> = repeat::Level<'t>;

/// A [`FixedPlan`] ready for the vector kernel ([`Texture::kernel_plan`]):
/// the level read and, with its weight in 1/256, the level blended in.
#[derive(Clone, Copy)]
pub(crate) struct KernelPlan<'t> {
    a: KernelLevel<'t>,
    b: Option<(KernelLevel<'t>, u32)>,
    /// Level 0's sides × 256, for the span sampler's range test
    /// ([`fixed_range`]).
    scale: [f32; 2],
}

impl KernelPlan<'_> {
    /// The samples at the points into `out`, the ones the span sampler
    /// gives at the plan's λ; false, writing nothing, where a coordinate
    /// lies outside the range the kernel computes exactly (NaN included),
    /// which the span sampler takes point by point.
    ///
    /// With `proven` the caller has shown that the test passes
    /// ([`KernelPlan::covers`]) and it is skipped. (A false claim changes
    /// samples, never memory safety: the kernel wraps every index into
    /// its level.)
    #[inline(always)]
    pub(crate) fn sample(&self, u: &[f32], v: &[f32], out: &mut [[u8; 4]], proven: bool) -> bool {
        let n = u.len().min(v.len()).min(out.len());
        if !proven && !fixed_range_uv(&u[..n], &v[..n], self.scale) {
            return false;
        }
        let b = self.b.map(|(l, w)| (l, repeat::Weights::All(w)));
        // SAFETY: the plan's levels are the kernel's (`kernel_plan`).
        unsafe { run_kernel(self.a, b, &u[..n], &v[..n], &mut out[..n]) };
        true
    }

    /// Whether coordinates bounded by `bound` in magnitude (u, v) all pass
    /// the range test of [`KernelPlan::sample`]: |c| · scale < 2·10⁹ in
    /// f32, whose product rounds by at most 2^-24, here with 2^-20 spare.
    pub(crate) fn covers(&self, bound: [f64; 2]) -> bool {
        let limit = 2.0e9 * (1.0 - 1.0 / (1u32 << 20) as f64);
        (bound[0] * self.scale[0] as f64) < limit && (bound[1] * self.scale[1] as f64) < limit
    }
}

/// Trilinear sampling at a LOD given as a model, two lines whose larger
/// is λ before bias and clamps at each point (a span's
/// [`LodLine`](crate::raster::LodLine)), straight through the vector
/// kernel: [`Texture::line_plan`].
#[derive(Clone)]
pub(crate) struct LinePlan<'t> {
    tex: &'t Texture,
    k: PlanConsts,
    /// Level 0's sides × 256 (see [`KernelPlan::scale`]).
    scale: [f32; 2],
}

impl LinePlan<'_> {
    /// The samples at the points into `out`, each what the span sampler
    /// gives at its λ from `lines` (`[x, y]`, each a value at the first
    /// point and a step), a run of points that read one pair of levels at
    /// a time: false, writing nothing, where a coordinate lies outside the
    /// kernel's range (unless `proven`, as [`KernelPlan::sample`]) or the
    /// working arrays `levels` and `weights` hold fewer words than the
    /// points rounded up to a multiple of 8.
    #[inline(always)]
    pub(crate) fn sample(
        &self,
        u: &[f32],
        v: &[f32],
        lines: [[f32; 2]; 2],
        out: &mut [[u8; 4]],
        proven: bool,
        [levels, weights]: [&mut [u32]; 2],
    ) -> bool {
        let n = u.len().min(v.len()).min(out.len());
        let padded = n.div_ceil(LANES) * LANES;
        if n == 0 || levels.len().min(weights.len()) < padded {
            return false;
        }
        if !proven && !fixed_range_uv(&u[..n], &v[..n], self.scale) {
            return false;
        }
        {
            let (levels, weights) = (&mut levels[..padded], &mut weights[..padded]);
            line_levels(lines, &self.k, levels, weights);
            let (tex, top) = (self.tex, (self.tex.levels.len() - 1) as u32);
            let mut start = 0;
            while start < n {
                let a = levels[start];
                let end = levels[start..n].iter().position(|&l| l != a).map_or(n, |k| start + k);
                let w = &weights[start..end];
                let b = if w.iter().any(|&w| w != 0) {
                    Some((kernel_level_of(tex, (a + 1).min(top)), repeat::Weights::Each(w)))
                } else {
                    None
                };
                // SAFETY: every level repeats both ways with power-of-two
                // sides (`line_plan`), and the weights hold a word a point.
                unsafe {
                    run_kernel(
                        kernel_level_of(tex, a),
                        b,
                        &u[start..end],
                        &v[start..end],
                        &mut out[start..end],
                    )
                };
                start = end;
            }
        }
        true
    }

    /// The samples at the points into `out`, all at the λ (before bias and
    /// clamps) `lambda`: one plan, one weight for every point. False,
    /// writing nothing, where a coordinate lies outside the kernel's range
    /// (unless `proven`, as [`KernelPlan::sample`]).
    #[inline(always)]
    pub(crate) fn sample_one(&self, lambda: f32, u: &[f32], v: &[f32], out: &mut [[u8; 4]], proven: bool) -> bool {
        let n = u.len().min(v.len()).min(out.len());
        if n == 0 || !proven && !fixed_range_uv(&u[..n], &v[..n], self.scale) {
            return false;
        }
        {
            let (a, w) = self.k.plan_one(lambda);
            let (tex, top) = (self.tex, (self.tex.levels.len() - 1) as u32);
            let b = if w != 0 {
                Some((kernel_level_of(tex, (a + 1).min(top)), repeat::Weights::All(w)))
            } else {
                None
            };
            // SAFETY: every level repeats both ways with power-of-two
            // sides (`line_plan`).
            unsafe { run_kernel(kernel_level_of(tex, a), b, &u[..n], &v[..n], &mut out[..n]) };
        }
        true
    }
}

/// Level `k` of a texture whose levels the kernel takes, as it reads it.
/// (A function, not a closure: a closure may be compiled apart, without
/// the caller's AVX2.)
#[inline(always)]
fn kernel_level_of(tex: &Texture, k: u32) -> KernelLevel<'_> {
    let l = &tex.levels[k as usize];
    (&l.texels[..l.width as usize * l.height as usize], [l.width, l.height])
}

impl Texture {
    /// A [`LinePlan`] for `s`, where it applies: `LINEAR_MIPMAP_LINEAR`
    /// with `LINEAR` magnification and the exact LOD, no anisotropy,
    /// `REPEAT` both ways on levels of power-of-two sides (the kernel's).
    pub(crate) fn line_plan(&self, s: &Sampler) -> Option<LinePlan<'_>> {
        let trilinear = s.min_filter == Filter::LinearMipmapLinear && s.mag_filter == Filter::Linear;
        let kernel = (0..self.levels.len() as u32).all(|k| self.kernel_level(k, s).is_some());
        let l0 = &self.levels[0];
        (trilinear && kernel && s.lod_mode == crate::texture::LodMode::Exact && s.max_anisotropy <= 1.0).then(|| {
            LinePlan {
                tex: self,
                k: PlanConsts::new(self, s),
                scale: [l0.width as f32 * 256.0, l0.height as f32 * 256.0],
            }
        })
    }
}

/// [`fixed_range`] of both coordinates, `scale` level 0's sides × 256:
/// the kernel's range test.
#[inline(always)]
fn fixed_range_uv(u: &[f32], v: &[f32], scale: [f32; 2]) -> bool {
    fixed_range(u, scale[0]) & fixed_range(v, scale[1])
}

/// Whether every coordinate `c` has |c| · `scale` < 2·10⁹, `scale` level
/// 0's side × 256 (exact): inside the range where the fixed-point loops'
/// conversions are exact. One compare a coordinate, false for NaN and the
/// infinities too.
#[inline(always)]
pub(super) fn fixed_range(c: &[f32], scale: f32) -> bool {
    c.iter().fold(true, |ok, x| ok & (x.abs() * scale < 2.0e9))
}

impl Texture {
    /// Level `k` as the vector kernel reads it, where it repeats both ways
    /// with power-of-two sides.
    #[inline(always)]
    pub(super) fn kernel_level(&self, k: u32, s: &Sampler) -> Option<KernelLevel<'_>> {
        let l = self.levels.get(k as usize)?;
        (s.wrap_s == Wrap::Repeat
            && s.wrap_t == Wrap::Repeat
            && l.width.is_power_of_two()
            && l.height.is_power_of_two())
        .then(|| (&l.texels[..l.width as usize * l.height as usize], [l.width, l.height]))
    }

    /// `plan` (from [`Texture::fixed_plan`] under `s`) made ready for the
    /// vector kernel, where it reads bilinear levels that the kernel
    /// takes: what a triangle whose pixels share one λ
    /// samples every span with, nothing about the levels asked again.
    pub(crate) fn kernel_plan(&self, plan: FixedPlan, s: &Sampler) -> Option<KernelPlan<'_>> {
        {
            // The choice `sample_piece` makes: without mipmaps, one filter
            // both ways reads level 0 whatever the plan.
            let (a, w, linear) = if s.one_filter() {
                (0, 0, s.min_filter == Filter::Linear)
            } else {
                (plan.level, plan.weight, plan.linear)
            };
            let top = (self.levels.len() - 1) as u32;
            let b = match w {
                0 => None,
                w => Some((self.kernel_level((a + 1).min(top), s)?, w)),
            };
            let l0 = &self.levels[0];
            linear.then_some(()).and(self.kernel_level(a, s)).map(|a| KernelPlan {
                a,
                b,
                scale: [l0.width as f32 * 256.0, l0.height as f32 * 256.0],
            })
        }
    }

    /// Trilinear samples (a linear magnification filter) of at most eight
    /// points from their derivatives, as `lod_piece`, `plan_piece` and the
    /// run loop give them, with the LOD and the plan in registers where
    /// the CPU has them (`simd::trilinear_plan`). Where the points' levels
    /// differ, or `bilinear_in_registers` declines the levels, it writes
    /// nothing and gives the plan to the run loop (so it is not computed
    /// twice); for other filters, nothing.
    #[inline(always)]
    pub(super) fn trilinear_in_registers(
        &self,
        u: &[f32],
        v: &[f32],
        d: [&[f32]; 4],
        s: &Sampler,
        out: &mut [[u8; 4]],
    ) -> Short {
        let n = u.len().min(v.len()).min(out.len()).min(LANES);
        if n == 0 || !trilinear_plans(d, s, n) {
            return Short::Declined;
        }
        let top = (self.levels.len() - 1) as u32;
        let (mut level, mut weight) = ([0u32; LANES], [0u32; LANES]);
        simd::trilinear_plan(self, d.map(|d| &d[..n]), s, &mut level, &mut weight);
        let a = level[0];
        if level[..n].iter().any(|&l| l != a) {
            return Short::Planned(level, weight);
        }
        let b = weight[..n]
            .iter()
            .any(|&w| w != 0)
            .then(|| ((a + 1).min(top), &weight[..n]));
        if self.bilinear_in_registers(a, b, &u[..n], &v[..n], s, &mut out[..n]) {
            Short::Sampled
        } else {
            Short::Planned(level, weight)
        }
    }

    /// `lod_piece` then `plan_piece` for the first `n` points, eight at a
    /// time (`simd::trilinear_plan`), for `LINEAR_MIPMAP_LINEAR` with
    /// `LINEAR` magnification, where every point filters bilinearly. False,
    /// with nothing decided, for other filters.
    #[inline(always)]
    pub(super) fn plan_in_registers<const N: usize>(
        &self,
        d: [&[f32]; 4],
        s: &Sampler,
        n: usize,
        [l1, wt, lin]: [&mut [u32; N]; 3],
    ) -> bool {
        let n = n.min(N);
        if !trilinear_plans(d, s, n) {
            return false;
        }
        for start in (0..n).step_by(LANES) {
            let end = (start + LANES).min(n);
            let (mut level, mut weight) = ([0u32; LANES], [0u32; LANES]);
            simd::trilinear_plan(self, d.map(|d| &d[start..end]), s, &mut level, &mut weight);
            l1[start..end].copy_from_slice(&level[..end - start]);
            wt[start..end].copy_from_slice(&weight[..end - start]);
        }
        lin[..n].fill(1);
        true
    }

    /// The λ the span sampler computes at a point whose derivatives are
    /// `d` = `[∂u/∂x, ∂v/∂x, ∂u/∂y, ∂v/∂y]` ([`Texture::lod_piece`] of one
    /// point): for a run of points that all share them (an affine
    /// triangle's), the λ of every one.
    pub(crate) fn lod_of_derivatives(&self, d: [f32; 4], s: &Sampler) -> f32 {
        let mut out = [0.0];
        self.lod_piece([&[d[0]], &[d[1]], &[d[2]], &[d[3]]], s, &mut out);
        out[0]
    }

    /// [`Texture::lod`] of every point, in a loop without branches (the
    /// same operations, so the same bits).
    #[inline(always)]
    pub(super) fn lod_piece(&self, d: [&[f32]; 4], s: &Sampler, out: &mut [f32]) {
        let (w, h) = (self.levels[0].width as f32, self.levels[0].height as f32);
        let max_abs = s.lod_mode == crate::texture::LodMode::MaxAbs;
        let n = out.len();
        // Slices of the one length, so that the loop has no bounds checks
        // and vectorizes.
        let (d0, d1, d2, d3) = (&d[0][..n], &d[1][..n], &d[2][..n], &d[3][..n]);
        for (i, o) in out.iter_mut().enumerate() {
            let (ux, vx, uy, vy) = (d0[i] * w, d1[i] * h, d2[i] * w, d3[i] * h);
            let lambda = if max_abs {
                crate::float::log2_branchless(ux.abs().max(vx.abs()).max(uy.abs()).max(vy.abs()))
            } else {
                0.5 * crate::float::log2_branchless((ux * ux + vx * vx).max(uy * uy + vy * vy))
            };
            *o = s.clamp_lod(lambda + s.lod_bias);
        }
    }
}

/// The plan of one λ for a whole piece: `plan_piece`'s first level,
/// weight of the level above and filter, for a single point.
#[inline(always)]
pub(super) fn fixed_plan(tex: &Texture, lambda: f32, s: &Sampler) -> FixedPlan {
    let rule = LevelRule::new(s, tex.levels.len());
    let (mut a, mut w, mut linear) = ([0u32; 1], [0u32; 1], [0u32; 1]);
    plan_piece(&[lambda], &rule, &mut a, &mut w, &mut linear);
    FixedPlan {
        level: a[0],
        weight: w[0],
        linear: linear[0] != 0,
    }
}

/// [`LevelRule::levels`] of every λ of a piece, in a loop without branches:
/// the first level, the weight in 1/256 of the level above it
/// (`a + (b − a)·w/256` of [`lerp8`], rounded) and 1 for a bilinear filter.
#[inline(always)]
pub(super) fn plan_piece<const N: usize>(
    lambda: &[f32],
    rule: &LevelRule,
    l1: &mut [u32; N],
    wt: &mut [u32; N],
    lin: &mut [u32; N],
) {
    let n = lambda.len().min(N);
    let (lambda, l1, wt, lin) = (&lambda[..n], &mut l1[..n], &mut wt[..n], &mut lin[..n]);
    rule.each(
        |i, (d, f, linear)| {
            // `weight8`, with the conversion that vectorizes (f is in [0, 1]).
            let w = (to_i32(f * 256.0 + 0.5) as u32).min(256);
            // A full weight reads the second level alone: lerp8(a, b, 256)
            // is b exactly, so start from it (runs of weight 0 skip a level).
            let full = w == 256;
            let d = d + u32::from(full);
            l1[i] = d;
            wt[i] = if full { 0 } else { w };
            lin[i] = u32::from(linear);
        },
        lambda,
    );
}

/// What the register plans (`simd::trilinear_plan`, `simd::line_levels`)
/// need of the texture and the sampler.
#[derive(Clone)]
pub(super) struct PlanConsts {
    pub bias: f32,
    /// `min_lod`, `max_lod`.
    pub lod: [f32; 2],
    /// The top level's index.
    pub top: f32,
    /// The brilinear band, for `LodMode::Brilinear`.
    pub band: Option<f32>,
}

impl PlanConsts {
    /// `plan_lanes` of one λ (before bias and clamps), in scalar
    /// code: the same operations, so the same level and weight. Only
    /// for the exact LOD (no brilinear band).
    #[inline(always)]
    pub(super) fn plan_one(&self, lambda: f32) -> (u32, u32) {
        debug_assert!(self.band.is_none());
        let l = lambda + self.bias;
        let l = if l < self.lod[0] { self.lod[0] } else { l };
        let l = if l > self.lod[1] { self.lod[1] } else { l };
        let lam = if l.is_nan() { 0.0 } else { l };
        if lam <= 0.0 {
            return (0, 0);
        }
        let ll = lam.min(self.top);
        let d = to_i32(ll);
        let f = if d as f32 >= self.top { 0.0 } else { ll - d as f32 };
        let w = (to_i32(f * 256.0 + 0.5) as u32).min(256);
        if w == 256 {
            (d as u32 + 1, 0)
        } else {
            (d as u32, w)
        }
    }

    /// What `lod_piece` and `plan_piece` read of `tex` and `s`.
    pub(super) fn new(tex: &Texture, s: &Sampler) -> Self {
        use crate::texture::LodMode;
        PlanConsts {
            bias: s.lod_bias,
            lod: [s.min_lod, s.max_lod],
            top: (tex.levels.len() - 1) as f32,
            band: (s.lod_mode == LodMode::Brilinear).then_some(s.brilinear_band),
        }
    }
}

/// Whether `simd::trilinear_plan` applies to the first `n` points of `d`
/// under `s`: `LINEAR_MIPMAP_LINEAR` with `LINEAR` magnification, every
/// slice that long.
#[inline(always)]
fn trilinear_plans(d: [&[f32]; 4], s: &Sampler, n: usize) -> bool {
    s.min_filter == Filter::LinearMipmapLinear && s.mag_filter == Filter::Linear && d.iter().all(|d| d.len() >= n)
}
