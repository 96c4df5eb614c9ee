//! The automatic mode's budget machinery: which LOD shortcut a triangle
//! or a piece of a row may take (one λ for the triangle, one level, one
//! plan, the two-line model) while every pixel stays within the error
//! budget, from the footprint bounds of `footprint.rs` and the texture's
//! measured level differences.

use super::super::SpanIn;
use crate::texture::{Filter, FixedPlan, KernelPlan, Sampler, Texture};

/// Pieces shorter than this skip the per-piece bounds: the per-pixel LOD
/// costs less than proving it unneeded.
pub(in crate::raster) const BOUNDED_PIECE: usize = 16;

/// The automatic mode bounds pieces down to this length in triangles
/// whose λ interval is at most [`NARROW_TRIANGLE`] times the widest a
/// shared λ allows: too wide for one λ over the whole triangle, their
/// rows often fit one each (the tunnel at budget 32: 231.8 -> 227.5
/// instructions a pixel). Elsewhere short pieces seldom fit and the
/// bounds cost more than they save: at budget 8 the tunnel paid 12
/// instructions a pixel more for bounding every piece of 8 or more, 24
/// with a factor of 4 here, none with 1.5.
pub(in crate::raster) const NARROW_PIECE: usize = 4;
pub(in crate::raster) const NARROW_TRIANGLE: f32 = 1.5;

/// λ below this (over a piece, from its footprint range) counts as provably
/// magnified: the margin covers the gap between the exact derivatives the
/// range bounds and the f32 ones a pixel's LOD is computed from.
pub(in crate::raster) const MAGNIFIED_BELOW: f32 = -1.0 / 64.0;

/// How far a blend of two levels can move per unit of λ for λ in
/// `[l0, l1]`: the largest [`Texture::level_differences`] of the level
/// pairs that range blends, under `REPEAT`; else the channel range.
pub(in crate::raster) fn level_step(tex: &Texture, s: &Sampler, l0: f32, l1: f32) -> f32 {
    match repeat_differences(tex, s) {
        Some(d) if !d.is_empty() => {
            let pair = |l: f32| (l.max(0.0) as usize).min(d.len() - 1);
            d[pair(l0)..=pair(l1)].iter().copied().max().unwrap_or(255) as f32
        }
        Some(_) => 0.0,
        None => tex.channel_range() as f32,
    }
}

/// [`Texture::level_differences`] where `s` repeats both ways (the bounds
/// hold there); `None` where the channel range must stand in for them.
pub(in crate::raster) fn repeat_differences<'t>(tex: &'t Texture, s: &Sampler) -> Option<&'t [u8]> {
    use crate::texture::Wrap;
    let repeat = s.wrap_s == Wrap::Repeat && s.wrap_t == Wrap::Repeat;
    tex.level_differences().filter(|_| repeat)
}

/// The narrowest brilinear band the automatic mode uses: a band b reads
/// one level instead of two at a fraction 2b of the pixels, and below
/// about 0.05 that no longer repays the weight remap every pixel pays
/// (budget 8 on the chart's checker, b = 0.015: 2 % slower on the tunnel
/// and the floor with it than without).
pub(in crate::raster) const MIN_BAND: f32 = 0.05;

/// For a sampler that reads no border and no anisotropic footprint: the
/// λ at and above which every sample of `tex` is one colour, with the
/// colour. Mipmapped filters read levels at or above ⌊λ⌋ (the nearest
/// ones at or above ⌈λ + ½⌉ − 1), so λ at or above the flat tail's first
/// level reads only its colour; 1/64 more covers the f32 LODs the pixels
/// compute (as [`MAGNIFIED_BELOW`] does). Without mipmaps only a wholly
/// flat texture qualifies.
pub(in crate::raster) fn flat_lambda(tex: &Texture, s: &Sampler) -> Option<(f32, [u8; 4])> {
    use crate::texture::Wrap;
    let (from, c) = tex.flat_tail()?;
    // The 1×1 top level alone is always one colour: only a longer tail
    // repays a footprint bound per triangle.
    if from as usize + 1 >= tex.levels().len() {
        return None;
    }
    let border = s.wrap_s == Wrap::ClampToBorder || s.wrap_t == Wrap::ClampToBorder;
    let mipmapped = !matches!(s.min_filter, Filter::Nearest | Filter::Linear);
    (s.max_anisotropy <= 1.0 && !border && (mipmapped || from == 0)).then_some((from as f32 + 1.0 / 64.0, c))
}

/// The automatic mode's shared-LOD test, set up once per shader (see
/// [`Textured::auto`]).
#[derive(Clone, Copy, Debug)]
pub(in crate::raster) struct SharedLod {
    /// The sampler with the exact LOD.
    pub(in crate::raster) exact: Sampler,
    /// The error allowed, in 8-bit steps.
    pub(in crate::raster) budget: f32,
    /// No interval of λ wider than this (from λ = 0) whose top lies below
    /// `far` passes [`shared_lambda_between`], so wider ones are refused
    /// without its level bounds.
    pub(in crate::raster) widest: f32,
    /// Where the levels' differences first vanish (the flat tail), or the
    /// top level, less a margin for the f32 arithmetic: intervals reaching
    /// it can pass at any width.
    pub(in crate::raster) far: f32,
    /// The largest error of a span's LOD model that fits the budget at
    /// every level (see [`line_fits`]).
    pub(in crate::raster) line_error: f32,
    /// The widest interval of λ whose middle lies within the budget of
    /// every λ in it at every level (the middle test of
    /// [`shared_lambda_between`] at the largest level difference).
    pub(in crate::raster) one_lambda: f32,
    /// Below this λ the levels differ by less than the largest difference
    /// (the checker's levels 0–3 by 80, 3 and 4 by 99), and both tests may
    /// take the limits at the largest difference there.
    pub(in crate::raster) below: f32,
    pub(in crate::raster) line_error_below: f32,
    pub(in crate::raster) one_lambda_below: f32,
}

impl SharedLod {
    /// Every pair of levels an interval below `far` blends has a
    /// difference D ≥ D_min, the smallest non-zero [`level_step`]. The
    /// shared λ then needs D·(Δλ/2 + 2/256) + 2 ≤ budget, and
    /// [`one_level`] at most two partial levels of width
    /// (budget − ½)/D each: so Δλ ≤ 2·(budget − ½)/D_min covers both (a
    /// little more for the rounding of those tests).
    pub(in crate::raster) fn new(tex: &Texture, exact: Sampler, budget: f32) -> Self {
        let top = (tex.levels().len() - 1) as f32;
        let range = [tex.channel_range()];
        let d: &[u8] = match repeat_differences(tex, &exact) {
            Some(d) => d,
            None if top > 0.0 => &range,
            None => &[],
        };
        let from = d.iter().position(|&x| x == 0).unwrap_or(d.len()) as f32;
        let widest = match d.iter().copied().filter(|&x| x != 0).min() {
            Some(d_min) => 2.0 * (budget - 0.5) / d_min as f32 * 1.001 + 0.001,
            None => f32::INFINITY,
        };
        let d_max = d.iter().copied().max().unwrap_or(0);
        // The pairs of levels below the first with the largest difference.
        let below = d.iter().position(|&x| x == d_max).unwrap_or(0);
        let d_below = d[..below].iter().copied().max().unwrap_or(0);
        // D·((w + 0.01)/2 + 2/256) + 2 ≤ budget and
        // D·(e + 0.005 + 2/256) + 2 ≤ budget, solved for w and e.
        let one_lambda = |d: u8| 2.0 * ((budget - 2.0) / d as f32 - 2.0 / 256.0) - 0.01;
        let line_error = |d: u8| (budget - 2.0) / d as f32 - (0.005 + 2.0 / 256.0);
        SharedLod {
            exact,
            budget,
            widest,
            far: from.min(top) - 0.01,
            line_error: line_error(d_max),
            one_lambda: one_lambda(d_max),
            below: below as f32,
            line_error_below: line_error(d_below),
            one_lambda_below: one_lambda(d_below),
        }
    }
}

/// `lambda` with its plan under `exact` and, where the levels it reads
/// are each one colour, the colour every point gets: what a span at that
/// λ needs, worked out once for all the spans that share it, and the
/// plan ready for the vector kernel where it takes it.
pub(in crate::raster) fn planned<'t>(tex: &'t Texture, exact: &Sampler, lambda: f32) -> SharedPlan<'t> {
    let plan = tex.fixed_plan(lambda, exact);
    SharedPlan {
        lambda,
        plan,
        constant: tex.constant_of_plan(plan.level, plan.weight),
        kernel: tex.kernel_plan(plan, exact),
    }
}

/// A λ shared by many pixels, worked out once for them all (see
/// [`planned`]).
#[derive(Clone, Copy)]
pub(in crate::raster) struct SharedPlan<'t> {
    pub(in crate::raster) lambda: f32,
    pub(in crate::raster) plan: FixedPlan,
    /// The one colour every point gets, where the levels read are each
    /// one colour.
    pub(in crate::raster) constant: Option<[u8; 4]>,
    /// The plan ready for the vector kernel, where it takes it.
    pub(in crate::raster) kernel: Option<KernelPlan<'t>>,
}

/// λ = 0's plan under `s`, and the plan ready for the vector kernel.
pub(in crate::raster) fn plan0<'t>(tex: &'t Texture, s: &Sampler) -> (FixedPlan, Option<KernelPlan<'t>>) {
    let plan = tex.fixed_plan(0.0, s);
    (plan, tex.kernel_plan(plan, s))
}

/// The automatic mode's one λ for pixels whose λ lie in `[l0, l1]`
/// ([`shared_lambda_between`]), refusing at once intervals too wide for
/// any level's bound.
pub(in crate::raster) fn shared_lambda(tex: &Texture, sh: &SharedLod, [l0, l1]: [f32; 2]) -> Option<f32> {
    if l1 - l0.max(0.0) > sh.widest && l1 < sh.far {
        return None;
    }
    shared_lambda_between(tex, &sh.exact, [l0, l1], sh.budget)
}

/// The one λ for pixels whose λ lie in `[l0, l1]`: a level read alone
/// where [`one_level`] allows it, else the interval's middle where its
/// error D·(Δλ/2 + 2/256) + 2 fits `budget` (0.01 added to Δλ for the f32
/// LODs the pixels would compute; see [`Textured::auto`]).
pub(in crate::raster) fn shared_lambda_between(
    tex: &Texture,
    exact: &Sampler,
    [l0, l1]: [f32; 2],
    budget: f32,
) -> Option<f32> {
    if let Some(level) = one_level(tex, exact, [l0, l1], budget) {
        return Some(level);
    }
    // (The levels the pixels' f32 LODs may read, 0.005 either side.)
    let r = level_step(tex, exact, l0 - 0.005, l1 + 0.005);
    let err = r * ((l1 - l0 + 0.01) / 2.0 + 2.0 / 256.0) + 2.0;
    (err <= budget).then_some(0.5 * (l0 + l1))
}

/// A level that pixels whose λ lie in `[l0, l1]` (widened by 0.005 each
/// way for the f32 LODs they compute) may read alone within `budget` of
/// their own blends: level d = ⌊l0⌋ where every pixel blends d and d + 1,
/// or d + 1 where they blend those or d + 1 and d + 2. A pixel blending
/// levels k and k + 1 at weight w/256 (w ≤ 256·f + ½ for the fraction f
/// of its λ) lies within D_k·w/256 + ½ of level k alone (D_k the pair's
/// [`level_step`], ½ for the blend's rounding) and within
/// D_k·(1 − w/256) + ½ of level k + 1; magnified pixels read level 0 as
/// it is, and those past the top level the top one.
pub(in crate::raster) fn one_level(tex: &Texture, s: &Sampler, [l0, l1]: [f32; 2], budget: f32) -> Option<f32> {
    let top = (tex.levels().len() - 1) as f32;
    let (a, b) = ((l0 - 0.005).max(0.0), l1 + 0.005);
    if a.is_nan() || b.is_nan() || a > b {
        return None;
    }
    let d = crate::float::floorf(a);
    if d >= top {
        return Some(top);
    }
    let err = |k: f32, f: f32| level_step(tex, s, k, k) * (f + 1.0 / 512.0) + 0.5;
    if b < d + 1.0 && err(d, b - d) <= budget {
        return Some(d);
    }
    let above = if b < d + 1.0 || d + 1.0 >= top {
        0.0
    } else if b < d + 2.0 {
        err(d + 1.0, b - d - 1.0)
    } else {
        return None;
    };
    (err(d, 1.0 - (a - d)).max(above) <= budget).then_some(d + 1.0)
}

/// Whether a span's pixels may sample at the λ of its model `line`
/// within the budget, `[l0, l1]` the model's interval biased and clamped:
/// the model within `line.error` of the exact λ, the pixels' f32 LODs
/// within 0.005 of it, so a blend moves by at most
/// D·(error + 0.005 + 2/256) + 2 (D the largest [`level_step`] over the
/// levels the interval, 0.005 wider each way, reads; 2/256 and 2 for
/// weights and blends rounded, as [`shared_lambda_between`]).
#[inline(always)]
pub(in crate::raster) fn line_fits(
    tex: &Texture,
    sh: &SharedLod,
    line: &crate::raster::LodLine,
    [l0, l1]: [f32; 2],
    low: bool,
) -> bool {
    // Within the budget at the largest difference of any two levels the
    // span may read (`low`: all below `SharedLod::below`): no need to ask
    // which ones it reads.
    if line.error <= if low { sh.line_error_below } else { sh.line_error } {
        return true;
    }
    let r = level_step(tex, &sh.exact, l0 - 0.005, l1 + 0.005);
    r * (line.error + 0.005 + 2.0 / 256.0) + 2.0 <= sh.budget
}

/// How a piece with an LOD model samples within the budget (see
/// [`model_use`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(in crate::raster) enum ModelUse {
    /// Every pixel at one λ (before bias and clamps).
    One(f32),
    /// The model's λ at each pixel.
    Each,
}

/// How a piece with the LOD model `line` (its interval `[lo, hi]` before
/// bias and clamps, `[l0, l1]` biased and clamped) samples within the
/// budget, at the largest level difference it may read (one level alone,
/// as [`one_level`] allows, was tried: at budget 8 on the tunnel few
/// pieces lie that near a level, and the test cost 5.7 instructions a
/// pixel for 1.1 saved):
/// - one λ, the interval's middle, where the interval is narrow enough
///   (the middle test of [`shared_lambda_between`]; clamps only narrow
///   the interval);
/// - else the model's λ at each pixel, where [`line_fits`];
/// - else `None`.
#[inline(always)]
pub(in crate::raster) fn model_use(
    tex: &Texture,
    sh: &SharedLod,
    line: &crate::raster::LodLine,
    [lo, hi]: [f32; 2],
    [l0, l1]: [f32; 2],
) -> Option<ModelUse> {
    // (Every pair of levels the interval reads, and the pixels' f32 LODs
    // 0.005 either side, lie below `below` where its top's does: the
    // pair of λ ≤ 0 is the first.)
    let low = (l1 + 0.005).max(0.0) < sh.below;
    if hi - lo <= if low { sh.one_lambda_below } else { sh.one_lambda } {
        return Some(ModelUse::One(0.5 * (lo + hi)));
    }
    line_fits(tex, sh, line, [l0, l1], low).then_some(ModelUse::Each)
}

/// What [`Textured`] proved of the last triangle it shaded, from the
/// triangle's bounds.
pub(in crate::raster) struct TriangleFacts<'t> {
    pub(in crate::raster) id: u32,
    /// λ ≤ 0 at every pixel: level 0 with the mag filter, exactly.
    pub(in crate::raster) magnified: bool,
    /// The automatic mode's one λ for all of it, and the one colour of
    /// the levels it reads where they are uniform (asked once a triangle,
    /// not once a span).
    pub(in crate::raster) shared: Option<SharedPlan<'t>>,
    /// λ in the texture's flat tail at every pixel: this colour, exactly.
    pub(in crate::raster) flat: Option<[u8; 4]>,
    /// Interpolated affinely, every pixel has the triangle's derivatives
    /// and so one λ: its plan, exactly the per-pixel path's.
    pub(in crate::raster) affine: Option<SharedPlan<'t>>,
    /// Not shared, but its λ interval narrow enough that short pieces are
    /// worth bounding (see [`NARROW_PIECE`]).
    pub(in crate::raster) narrow: bool,
}

/// Whether every texture coordinate of the span's triangle passes the
/// kernel's range test (the triangle's varying bounds, [`KernelPlan::covers`]),
/// worked out at the first span of a triangle that asks and kept in
/// `known` with the triangle's id: then its spans skip the test. The
/// answer is the same for every plan (level 0's sides decide).
#[inline(always)]
pub(in crate::raster) fn in_range<const N: usize>(
    known: &mut (u32, bool),
    span: &SpanIn<'_, N>,
    k: &KernelPlan<'_>,
) -> bool {
    if known.0 != span.triangle_id() {
        *known = (
            span.triangle_id(),
            span.triangle_varying_bounds([0, 1]).is_some_and(|b| k.covers(b)),
        );
    }
    known.1
}
