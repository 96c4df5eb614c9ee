//! Ready-made fragment shaders for the common cases, built from the
//! sampler and shading helpers. Each computes only what it uses: the flat
//! shader no varyings, the textured one the derivatives only when its
//! sampler needs a LOD.

use super::auto::*;
use super::{FragmentIn, SpanIn, SpanOut, SpanShader, CHUNK};
use crate::texture::{to_rgba8, Filter, FixedPlan, KernelPlan, LinePlan, Sampler, Texture};

/// One colour everywhere.
pub fn flat<const N: usize>(rgba: [u8; 4]) -> impl FnMut(&FragmentIn<'_, N>) -> Option<[u8; 4]> {
    move |_| Some(rgba)
}

/// Varyings 0..4 as RGBA in [0, 1] (Gouraud shading).
pub fn vertex_color(f: &FragmentIn<'_, 4>) -> Option<[u8; 4]> {
    Some(to_rgba8(f.varyings))
}

/// True if the sampler's result depends on the LOD.
fn needs_lod(s: &Sampler) -> bool {
    s.max_anisotropy > 1.0 || !s.one_filter()
}

/// Whether the whole triangle is magnified (λ ≤ 0 at every pixel, from
/// the proven derivative bounds): then level 0 with the mag filter is the
/// exact result and no per-pixel derivative is needed.
fn magnified<const N: usize>(bounds: &[[f32; 2]; N], tex: &Texture, s: &Sampler) -> bool {
    if N < 2 || s.max_anisotropy > 1.0 {
        return false;
    }
    let (tw, th) = tex.size();
    let (bu, bv) = (bounds[0], bounds[1]);
    let sq = |a: f32| a * a;
    let rho2 = (sq(bu[0] * tw as f32) + sq(bv[0] * th as f32)).max(sq(bu[1] * tw as f32) + sq(bv[1] * th as f32));
    rho2.is_finite() && tex.lod_for_rho2(rho2, s) <= 0.0
}

/// Texture mapping: varyings 0 and 1 are (u, v). Derivatives are computed
/// only for samplers that need a LOD (mipmapped or anisotropic ones).
/// This per-fragment form is the reference for [`Textured`], which gives
/// the same pixels a span at a time.
pub fn textured<'t, const N: usize>(
    tex: &'t Texture,
    s: &'t Sampler,
) -> impl FnMut(&FragmentIn<'_, N>) -> Option<[u8; 4]> + 't {
    let needs_lod = needs_lod(s);
    // (triangle, magnified everywhere?) of the last triangle seen.
    let mut cache = (u32::MAX, false);
    move |f| {
        let at = |k: usize| f.varyings.get(k).copied().unwrap_or(0.0);
        let (u, v) = (at(0), at(1));
        if !needs_lod {
            return Some(tex.sample_rgba8(u, v, [0.0; 4], s));
        }
        // Decided once per triangle.
        if cache.0 != f.triangle_id() {
            cache = (f.triangle_id(), magnified(f.derivative_bounds(), tex, s));
        }
        if cache.1 {
            return Some(tex.sample_lod_rgba8(u, v, 0.0, s));
        }
        let (dx, dy) = f.derivatives();
        let d = |a: &[f32; N], k: usize| a.get(k).copied().unwrap_or(0.0);
        Some(tex.sample_rgba8(u, v, [d(&dx, 0), d(&dx, 1), d(&dy, 0), d(&dy, 1)], s))
    }
}

/// Texture mapping a span at a time (for [`super::draw_triangles_with`]):
/// the pixels of [`textured`], interpolated and sampled in loops over the
/// span. Varyings 0 and 1 are (u, v).
///
/// ```
/// use rasterops::raster::{draw_triangles_with, shaders::Textured, RasterState, Vertex};
/// use rasterops::fragment::FragmentState;
/// use rasterops::texture::{Sampler, Texture};
/// use rasterops::{Format, Surface};
/// let mut tex = Texture::from_texels(2, 2, vec![[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255; 4]])?;
/// tex.generate_mipmaps(false);
/// let s = Sampler::default();
/// let mut fb = Surface::new(16, 16, Format::Rgba8888)?;
/// let v = [
///     Vertex::new([-1.0, -1.0, 0.0, 1.0], [0.0, 1.0]),
///     Vertex::new([3.0, -1.0, 0.0, 1.0], [2.0, 1.0]),
///     Vertex::new([-1.0, 3.0, 0.0, 1.0], [0.0, -1.0]),
/// ];
/// let st = draw_triangles_with(&mut fb, None, &v, &RasterState::new(16, 16), &FragmentState::default(), Textured::new(&tex, &s))?;
/// assert_eq!(st.fragments, 256);
/// # Ok::<(), rasterops::Error>(())
/// ```
pub struct Textured<'t> {
    tex: &'t Texture,
    sampler: Sampler,
    needs_lod: bool,
    /// What λ = 0 reads (the magnified pieces' plan), planned once, and
    /// the plan ready for the vector kernel where it takes it.
    plan0: (FixedPlan, Option<KernelPlan<'t>>),
    /// What was proven of the last triangle seen.
    triangle: TriangleFacts<'t>,
    /// The last triangle whose coordinates the kernel's range test was
    /// asked about, and the answer (see [`in_range`]).
    in_range: (u32, bool),
    /// The λ above which the texture is one colour, and the colour
    /// ([`Texture::flat_tail`]), for samplers that read no border.
    flat: Option<(f32, [u8; 4])>,
    /// The automatic mode's shared LOD: the sampler with the exact LOD, the
    /// error allowed and the quick refusal's bounds (see
    /// [`Textured::auto`]).
    shared_lod: Option<SharedLod>,
    /// The automatic mode's LOD from a model of each span's λ, where the
    /// kernel takes the sampler (see [`Textured::auto`]).
    pub(super) line: Option<LinePlan<'t>>,
    /// Derivatives per 2×2 quad ([`Textured::quad_lod`]).
    quad: bool,
    /// Working arrays, kept for the whole draw (boxed: about 9 KiB).
    scratch: alloc::boxed::Box<TexturedScratch>,
}

/// A span at a λ shared by its piece or its triangle: the levels' one
/// colour where they are each uniform, else [`sample_planned`].
#[inline(always)]
fn shade_shared<const N: usize>(
    tex: &Texture,
    span: &SpanIn<'_, N>,
    out: &mut SpanOut<'_>,
    exact: &Sampler,
    p: &SharedPlan<'_>,
    scratch: &mut TexturedScratch,
    known: &mut (u32, bool),
) {
    // Levels of one colour each (a pattern's far levels): that colour,
    // without the coordinates.
    if let Some(c) = p.constant {
        return out.colors().fill(c);
    }
    let plan = (p.lambda, p.plan, p.kernel.as_ref());
    sample_planned(tex, span, out, exact, plan, scratch, known)
}

/// A span's samples at one λ under `s`, planned (`plan`, and the plan
/// ready for the vector kernel where it takes it): u and v in one pass,
/// then the kernel, its coordinate range proven once a triangle
/// ([`in_range`]) or else tested, and the span sampler where it declines.
#[inline(always)]
fn sample_planned<const N: usize>(
    tex: &Texture,
    span: &SpanIn<'_, N>,
    out: &mut SpanOut<'_>,
    s: &Sampler,
    (lambda, plan, kernel): (f32, FixedPlan, Option<&KernelPlan<'_>>),
    scratch: &mut TexturedScratch,
    known: &mut (u32, bool),
) {
    let n = span.len();
    let TexturedScratch { u, v, sampler, .. } = scratch;
    span.varying_pair([0, 1], u, v);
    // (`if let`, not a closure: one would be compiled apart, without
    // AVX2.)
    if let Some(k) = kernel {
        let proven = in_range(known, span, k);
        if k.sample(&u[..n], &v[..n], out.colors(), proven) {
            return;
        }
    }
    tex.sample_lod_span_rgba8_in(&u[..n], &v[..n], (lambda, Some(plan)), s, out.colors(), sampler);
}

/// The texture's size and the sampler, not the texels or working arrays.
impl core::fmt::Debug for Textured<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Textured")
            .field("texture_size", &self.tex.size())
            .field("sampler", &self.sampler)
            .finish_non_exhaustive()
    }
}

struct TexturedScratch {
    u: [f32; CHUNK],
    v: [f32; CHUNK],
    /// Levels and blend weights a pixel, for the LOD model's spans.
    levels: [u32; CHUNK],
    weights: [u32; CHUNK],
    /// ∂u/∂x, ∂v/∂x, ∂u/∂y, ∂v/∂y.
    d: [[f32; CHUNK]; 4],
    sampler: crate::texture::SpanScratch,
}

/// Facts of no triangle yet.
fn unknown_triangle<'t>() -> TriangleFacts<'t> {
    TriangleFacts {
        id: u32::MAX,
        magnified: false,
        shared: None,
        flat: None,
        narrow: false,
        affine: None,
    }
}

fn scratch() -> alloc::boxed::Box<TexturedScratch> {
    alloc::boxed::Box::new(TexturedScratch {
        u: [0.0; CHUNK],
        v: [0.0; CHUNK],
        levels: [0; CHUNK],
        weights: [0; CHUNK],
        d: [[0.0; CHUNK]; 4],
        sampler: crate::texture::SpanScratch::new(),
    })
}

impl<'t> Textured<'t> {
    /// The shader for a texture and a sampler.
    pub fn new(tex: &'t Texture, sampler: &'t Sampler) -> Self {
        Textured {
            tex,
            sampler: *sampler,
            needs_lod: needs_lod(sampler),
            plan0: plan0(tex, sampler),
            triangle: unknown_triangle(),
            in_range: (u32::MAX, false),
            flat: flat_lambda(tex, sampler),
            shared_lod: None,
            line: None,
            quad: false,
            scratch: scratch(),
        }
    }

    /// The cheaper LOD of GPUs and CPU rasterizers: each 2×2 quad's
    /// derivatives, those at its top-left pixel, shared by its four pixels
    /// (GL leaves implementations this latitude), so the LOD changes in
    /// steps of two pixels. The pixels of the per-fragment closure that
    /// samples with [`FragmentIn::quad_derivatives`], bit for bit. The
    /// automatic mode's shortcuts are not taken with it.
    ///
    /// ```
    /// use rasterops::raster::shaders::Textured;
    /// use rasterops::texture::{Sampler, Texture};
    /// let tex = Texture::from_texels(1, 1, vec![[9, 9, 9, 255]])?;
    /// let s = Sampler::default();
    /// let _shader = Textured::new(&tex, &s).quad_lod();
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    pub fn quad_lod(self) -> Self {
        Textured {
            quad: true,
            shared_lod: None,
            line: None,
            ..self
        }
    }

    /// No more model than the scene needs: the pixels of [`Textured::new`]
    /// to within `max_error` 8-bit steps in every channel, cheaper. The
    /// budget buys, where it allows:
    ///
    /// - **One λ for a whole piece of a row.** The piece's exact footprint
    ///   bounds (the ones that already prove magnification) bound its λ to
    ///   an interval of width Δλ. A blend of levels d and d + 1 moves by at
    ///   most D_d per unit of λ, D_d the largest difference between the two
    ///   levels' bilinear samples at one point (it is continuous across
    ///   levels): computed exactly, once per texture, for power-of-two
    ///   chains under `REPEAT`, else the texture's
    ///   [`channel_range`](Texture::channel_range). Where the error
    ///   D·(Δλ/2 + 2/256) + 2 fits `max_error` (0.01 added to Δλ for the
    ///   f32 LODs the pixels would compute, 2/256 and 2 for weights and
    ///   blends rounded) the piece samples at the interval's middle: no
    ///   per-pixel derivatives or LOD. The rows of a floor have nearly
    ///   constant depth, so nearly one λ. Small triangles (a tunnel's or a
    ///   sphere's, whose spans are too short to repay a piece's bounds)
    ///   take the same test once, with bounds over the whole triangle,
    ///   and share one λ across all their spans. `LINEAR_MIPMAP_LINEAR` with a
    ///   `LINEAR` magnification filter only (the others jump at a level or
    ///   at magnification).
    /// - **One colour for such a piece** where the levels its λ reads are
    ///   each one colour (a regular pattern's far levels): no coordinates
    ///   and no texel reads, the sampler's own result.
    /// - **One level for such a piece**, the lower (upper) one where
    ///   D_d·(f + 1/512) + ½ (D_d·(1 − f + 1/512) + ½) fits the budget at
    ///   the largest (smallest) blend weight f of its pixels: coarse
    ///   levels of a texture with little detail at that scale (D_d small),
    ///   and pieces whose λ lies near a level, are read once, not twice.
    /// - **One level instead of two near each level** elsewhere:
    ///   [`LodMode::Brilinear`](crate::texture::LodMode) with the band
    ///   b = (max_error − 5)/R, R the channel range, which moves the blend
    ///   weight by at most b and so the result by at most R·b; not for
    ///   bands under 0.05, which cost more than they save.
    ///
    /// Applies to the `*_MIPMAP_LINEAR` filters with the exact LOD (the
    /// shared λ also to `MaxAbs`), without anisotropy or border texels;
    /// other samplers, and budgets of 5 or less, draw as
    /// [`Textured::new`]; the shortcuts that change no pixel (magnified
    /// triangles and pieces, and triangles and pieces whose λ lies where
    /// every level is the texture's one average colour) are the exact
    /// path's own. Tested on the
    /// chart's scene suite and on random textures (tests/suite/auto.rs).
    /// Per-pixel bounds (per tile of 2 × 2 texels) of the difference
    /// between levels were tried and measured: the lookups cost as much as
    /// the second level they saved.
    pub fn auto(tex: &'t Texture, sampler: &'t Sampler, max_error: f32) -> Self {
        use crate::texture::LodMode;
        let blends = matches!(
            (sampler.min_filter, sampler.mag_filter),
            (Filter::LinearMipmapLinear, Filter::Linear) | (Filter::NearestMipmapLinear, Filter::Nearest)
        );
        let border = sampler.wrap_s == crate::texture::Wrap::ClampToBorder
            || sampler.wrap_t == crate::texture::Wrap::ClampToBorder;
        let spare = max_error - 5.0;
        let plain = blends && !border && sampler.max_anisotropy <= 1.0;
        if !plain || spare.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            return Textured::new(tex, sampler);
        }
        let shared_lod = (sampler.min_filter == Filter::LinearMipmapLinear
            && matches!(sampler.lod_mode, LodMode::Exact | LodMode::MaxAbs))
        .then(|| SharedLod::new(tex, *sampler, max_error));
        // A band narrower than MIN_BAND reads one level at too few pixels
        // to repay the remap of every weight: exact LODs there.
        let band = (spare / tex.channel_range().max(1) as f32).min(0.5);
        let s = if sampler.lod_mode == LodMode::Exact && band >= MIN_BAND {
            Sampler {
                lod_mode: LodMode::Brilinear,
                brilinear_band: band,
                ..*sampler
            }
        } else {
            *sampler
        };
        if shared_lod.is_none() && s.lod_mode != LodMode::Brilinear {
            return Textured::new(tex, sampler);
        }
        // The LOD model's error comes out of the whole budget: only where
        // the pieces use the exact LOD (no brilinear band).
        let line = shared_lod
            .filter(|_| s.lod_mode == LodMode::Exact)
            .and_then(|_| tex.line_plan(&s));
        Textured {
            sampler: s,
            // The plan of λ = 0 under the sampler the pieces use.
            plan0: plan0(tex, &s),
            shared_lod,
            line,
            ..Textured::new(tex, sampler)
        }
    }
}

impl<const N: usize> SpanShader<N> for Textured<'_> {
    fn shade(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
        super::simd::shade_textured(self, span, out)
    }

    /// The same plans, with working arrays of its own: what it keeps
    /// between spans is what it proved of their triangle, so a fork gives
    /// every pixel this shader's colour.
    fn fork(&self) -> Option<alloc::boxed::Box<dyn SpanShader<N> + Send + '_>> {
        Some(alloc::boxed::Box::new(Textured {
            tex: self.tex,
            sampler: self.sampler,
            needs_lod: self.needs_lod,
            plan0: self.plan0,
            triangle: unknown_triangle(),
            in_range: (u32::MAX, false),
            flat: self.flat,
            shared_lod: self.shared_lod,
            line: self.line.clone(),
            quad: self.quad,
            scratch: scratch(),
        }))
    }
}

impl Textured<'_> {
    /// The λ of a squared footprint under the shader's sampler (whose
    /// LOD, bias and clamps included, is the exact sampler's: the automatic
    /// mode changes only the level weights).
    fn lambda(&self, rho2: f32) -> f32 {
        self.tex.lod_for_rho2(rho2, &self.sampler)
    }

    /// The texture's one colour where λ at or above `l0` puts every
    /// pixel in its flat tail (see `flat`): exactly the samples.
    fn flat_colour(&self, l0: f32) -> Option<[u8; 4]> {
        let (above, c) = self.flat?;
        (l0 >= above).then_some(c)
    }

    #[inline(always)]
    pub(super) fn shade_any<const N: usize, const MODEL: bool>(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
        let n = span.len();
        if self.quad && self.needs_lod {
            return self.shade_quads(span, out);
        }
        if self.needs_lod && self.triangle.id != span.triangle_id() {
            self.learn_triangle::<N, MODEL>(span);
        }
        let (tex, s) = (self.tex, &self.sampler);
        if let Some(c) = self.triangle.flat {
            return out.colors().fill(c);
        }
        if let Some(p) = self.triangle.affine.as_ref() {
            return shade_shared(tex, span, out, s, p, &mut self.scratch, &mut self.in_range);
        }
        // A triangle sharing one λ (never a magnified one, so no piece of
        // it is bounded): straight to its plan.
        if let (Some(sh), Some(p)) = (self.shared_lod.as_ref(), self.triangle.shared.as_ref()) {
            return shade_shared(tex, span, out, &sh.exact, p, &mut self.scratch, &mut self.in_range);
        }
        // A piece provably magnified throughout (λ ≤ 0 at every pixel, from
        // exact bounds of the footprint along the row) samples level 0 with
        // the mag filter: the full path's result, without per-pixel
        // derivatives or LODs. Only for pieces long enough to repay the
        // bounds.
        let lod_free = !self.needs_lod || self.triangle.magnified;
        let size = [tex.size().0 as f32, tex.size().1 as f32];
        // The automatic mode's model of the piece's λ, where it has one:
        // its interval is the piece's bounds, tighter than the footprint's
        // and for every piece, however short.
        let line = match &self.line {
            Some(_) if MODEL && !lod_free => span.lod_line([0, 1], size),
            _ => None,
        };
        let long = n >= BOUNDED_PIECE || (self.triangle.narrow && n >= NARROW_PIECE);
        // (The model's interval, before bias and clamps.)
        let model = line.map(|l| (l, l.bounds(n)));
        let lambdas = if let Some((_, [lo, hi])) = model {
            Some([s.clamp_lod(lo + s.lod_bias), s.clamp_lod(hi + s.lod_bias)])
        } else if !lod_free && s.max_anisotropy <= 1.0 && long {
            let max_abs = s.lod_mode == crate::texture::LodMode::MaxAbs;
            span.footprint_range([0, 1], size, max_abs)
                .map(|[lo, hi]| [self.lambda(lo), self.lambda(hi)])
        } else {
            None
        };
        let magnified_piece = lambdas.is_some_and(|[_, l1]| l1 <= MAGNIFIED_BELOW);
        if let Some(c) = lambdas.and_then(|[l0, _]| self.flat_colour(l0)) {
            return out.colors().fill(c);
        }
        // The automatic mode's one λ for a long piece, where its interval
        // (plus 0.01 for the f32 LODs the pixels would compute) is narrow
        // enough for the budget. (Short pieces with a model gain nothing
        // from it: the kernel's one weight saves about what the plan
        // costs.)
        let piece = match (self.shared_lod.as_ref(), lambdas) {
            (Some(sh), Some(l)) if !magnified_piece && (model.is_none() || long) => {
                shared_lambda(tex, sh, l).map(|l| (&sh.exact, planned(tex, &sh.exact, l)))
            }
            _ => None,
        };
        if lod_free || magnified_piece {
            let (plan, kernel) = &self.plan0;
            let plan = (0.0, *plan, kernel.as_ref());
            return sample_planned(tex, span, out, s, plan, &mut self.scratch, &mut self.in_range);
        }
        if let Some((exact, p)) = &piece {
            return shade_shared(tex, span, out, exact, p, &mut self.scratch, &mut self.in_range);
        }
        if MODEL && self.shade_model(span, out, model, lambdas) {
            return;
        }
        self.shade_exact(span, out);
    }

    /// Quads reach past the triangle, where its bounds prove nothing:
    /// only the shortcuts that bounds over the quads' own corners prove
    /// (magnified, or past the one-colour λ); otherwise each quad's own
    /// derivatives.
    #[inline(always)]
    fn shade_quads<const N: usize>(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
        let n = span.len();
        if n >= BOUNDED_PIECE && self.sampler.max_anisotropy <= 1.0 {
            let size = [self.tex.size().0 as f32, self.tex.size().1 as f32];
            let max_abs = self.sampler.lod_mode == crate::texture::LodMode::MaxAbs;
            if let Some([lo, hi]) = span.quad_footprint_range([0, 1], size, max_abs) {
                let (l0, l1) = (self.lambda(lo), self.lambda(hi));
                if l1 <= MAGNIFIED_BELOW {
                    let (plan, kernel) = &self.plan0;
                    let plan = (0.0, *plan, kernel.as_ref());
                    let (tex, s) = (self.tex, &self.sampler);
                    return sample_planned(tex, span, out, s, plan, &mut self.scratch, &mut self.in_range);
                }
                if let Some(c) = self.flat_colour(l0) {
                    return out.colors().fill(c);
                }
            }
        }
        let s = &self.sampler;
        let TexturedScratch { u, v, d, sampler, .. } = &mut *self.scratch;
        let [dudx, dvdx, dudy, dvdy] = d;
        span.varying_pair_with_quad_derivatives([0, 1], [u, v], [dudx, dvdx, dudy, dvdy]);
        let d = [&dudx[..n], &dvdx[..n], &dudy[..n], &dvdy[..n]];
        self.tex
            .sample_grad_span_rgba8_in(&u[..n], &v[..n], d, s, out.colors(), sampler);
    }

    /// The full path: per-pixel derivatives and λ, GL's exact LOD.
    #[inline(always)]
    fn shade_exact<const N: usize>(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
        let n = span.len();
        let s = &self.sampler;
        let TexturedScratch { u, v, d, sampler, .. } = &mut *self.scratch;
        let [dudx, dvdx, dudy, dvdy] = d;
        span.varying_with_derivatives(0, u, dudx, dudy);
        span.varying_with_derivatives(1, v, dvdx, dvdy);
        let d = [&dudx[..n], &dvdx[..n], &dudy[..n], &dvdy[..n]];
        self.tex
            .sample_grad_span_rgba8_in(&u[..n], &v[..n], d, s, out.colors(), sampler);
    }

    /// What the spans of a new triangle share: whether it is magnified
    /// throughout, its one λ or one colour where the budget allows one,
    /// and whether its λ range is narrow (then shorter pieces repay their
    /// bounds).
    #[inline(always)]
    fn learn_triangle<const N: usize, const MODEL: bool>(&mut self, span: &SpanIn<'_, N>) {
        let (tex, s) = (self.tex, &self.sampler);
        let whole = magnified(span.derivative_bounds(), tex, s);
        // The footprint range over the whole triangle, where something
        // uses it: small triangles (a tunnel's, a sphere's) get from it
        // what their spans are too short to repay a piece's bounds for.
        // With the LOD model every piece has bounds, and the triangle's
        // (about 320 instructions on the tunnel) pay only where many
        // triangles share a λ or are flat: the sphere's at budget 8 (440
        // instructions a pixel with them, 515 without), not quite the
        // tunnel's (258 with, 256 without). They are asked of every
        // triangle all the same: a choice that learned from the triangles
        // shaded before would depend on which rows a thread draws.
        let (tw, th) = (tex.size().0 as f32, tex.size().1 as f32);
        let max_abs = s.lod_mode == crate::texture::LodMode::MaxAbs;
        let bound = self.shared_lod.is_some() || self.flat.is_some();
        let range = (!whole && bound)
            .then(|| span.triangle_footprint_range([0, 1], [tw, th], max_abs))
            .flatten();
        let l0 = range.map(|[lo, _]| self.lambda(lo));
        let flat = l0.and_then(|l0| self.flat_colour(l0));
        // The automatic mode's one λ for all of it, where the flat
        // tail (which wins) does not already give its colour.
        let (mut shared, mut narrow) = (None, false);
        if let (Some(sh), Some(l0), Some([_, hi]), None) = (self.shared_lod.as_ref(), l0, range, flat) {
            let l1 = self.lambda(hi);
            shared = shared_lambda(tex, sh, [l0, l1]).map(|l| planned(tex, &sh.exact, l));
            narrow = shared.is_none() && l1 - l0.max(0.0) <= NARROW_TRIANGLE * sh.widest;
        }
        // Affine: the derivatives, and so λ, are the triangle's (not for
        // anisotropy, whose probes take the per-pixel path). Not in the
        // automatic mode, which makes small triangles affine where its
        // budget allows and shares their λ itself: planning each of them
        // again cost the tunnel 2 % more instructions (callgrind).
        let affine = match span.affine_derivatives([0, 1]) {
            Some(d) if self.shared_lod.is_none() && !whole && flat.is_none() && s.max_anisotropy <= 1.0 => {
                Some(planned(tex, s, tex.lod_of_derivatives(d, s)))
            }
            _ => None,
        };
        self.triangle = TriangleFacts {
            id: span.triangle_id(),
            magnified: whole,
            shared,
            narrow,
            flat,
            affine,
        };
    }

    /// The automatic mode's model of the piece's λ, where it has one: one
    /// λ for the piece where the model's interval is narrow enough for
    /// the budget at the levels it may read (the middle test of
    /// `shared_lambda_between` at their largest difference), or the
    /// model's λ at every pixel where its error fits. True where it wrote
    /// the samples.
    #[inline(always)]
    fn shade_model<const N: usize>(
        &mut self,
        span: &SpanIn<'_, N>,
        out: &mut SpanOut<'_>,
        model: Option<(crate::raster::LodLine, [f32; 2])>,
        lambdas: Option<[f32; 2]>,
    ) -> bool {
        let (tex, n) = (self.tex, span.len());
        let (Some(lp), Some(sh), Some((line, [lo, hi]))) = (self.line.as_ref(), self.shared_lod.as_ref(), model) else {
            return false;
        };
        {
            let biased = lambdas.unwrap_or([f32::NAN; 2]);
            if let Some(how) = model_use(tex, sh, &line, [lo, hi], biased) {
                let TexturedScratch {
                    u, v, levels, weights, ..
                } = &mut *self.scratch;
                span.varying_pair([0, 1], u, v);
                let proven = match &self.plan0.1 {
                    Some(k) => in_range(&mut self.in_range, span, k),
                    None => false,
                };
                let (u, v) = (&u[..n], &v[..n]);
                let done = match how {
                    ModelUse::One(l) => lp.sample_one(l, u, v, out.colors(), proven),
                    ModelUse::Each => lp.sample(u, v, [line.x, line.y], out.colors(), proven, [levels, weights]),
                };
                return done;
            }
        }
        false
    }
}

/// A mirror: varyings 0..3 the world position, 3..6 the world normal;
/// the view ray from `eye` is reflected and looks the cube map up, its LOD
/// from the reflected direction's screen-space derivatives.
pub fn reflective<'t>(
    cube: &'t crate::texture::CubeMap,
    eye: [f32; 3],
    s: &'t Sampler,
) -> impl FnMut(&FragmentIn<'_, 6>) -> Option<[u8; 4]> + 't {
    use super::math::{normalize, sub};
    move |f| {
        let v = &f.varyings;
        let r_at = |p: [f32; 3], n: [f32; 3]| crate::texture::reflect(normalize(sub(p, eye)), normalize(n));
        let r = r_at([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
        let (dx, dy) = f.derivatives();
        let step = |d: &[f32; 6]| {
            let q = r_at(
                [v[0] + d[0], v[1] + d[1], v[2] + d[2]],
                [v[3] + d[3], v[4] + d[4], v[5] + d[5]],
            );
            [q[0] - r[0], q[1] - r[1], q[2] - r[2]]
        };
        Some(to_rgba8(cube.sample_grad(r, step(&dx), step(&dy), s)))
    }
}

/// Bump-mapped Blinn-Phong: varyings 0..3 the world position, 3..6 the
/// world normal, 6..8 the texture coordinate of the `height` map. The
/// tangent frame follows the surface's longitude and latitude (right for
/// spheres and surfaces of revolution about y); `strength` scales the
/// height gradient. Lit by a directional light towards `light`.
pub fn bump_lit<'t>(
    height: &'t Texture,
    sampler: &'t Sampler,
    strength: f32,
    light: [f32; 3],
    eye: [f32; 3],
    material: super::shade::Material,
    color: [f32; 3],
) -> impl FnMut(&FragmentIn<'_, 8>) -> Option<[u8; 4]> + 't {
    use super::math::{cross, normalize, sub};
    use super::shade::{blinn_phong, bump_normal, height_gradient};
    move |f| {
        let v = &f.varyings;
        let p = [v[0], v[1], v[2]];
        let mut n = normalize([v[3], v[4], v[5]]);
        let t = normalize(cross([0.0, 1.0, 0.0], n));
        let b = cross(n, t);
        let (gu, gv) = height_gradient(height, v[6], v[7], 1.0, sampler);
        n = bump_normal(n, t, b, gu * strength, gv * strength);
        let i = blinn_phong(n, normalize(light), normalize(sub(eye, p)), &material);
        Some(to_rgba8([color[0] * i, color[1] * i, color[2] * i, 1.0]))
    }
}

#[cfg(test)]
#[path = "shaders_tests.rs"]
mod tests;
