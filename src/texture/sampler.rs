//! A sampler's state (OpenGL 4.6 §8.14–8.15: `glSamplerParameter`): the
//! wrap modes, the minification and magnification filters, the LOD bias
//! and clamps, the anisotropy limit and the cheaper LOD models.

/// A wrap mode (`GL_TEXTURE_WRAP_S/T`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Wrap {
    /// `i mod size`.
    Repeat,
    /// Mirrored every other repeat.
    MirroredRepeat,
    /// Clamp to the edge texel.
    ClampToEdge,
    /// Texels outside read as the border colour.
    ClampToBorder,
}

impl Wrap {
    /// Every wrap mode, in GL's order.
    pub const ALL: [Wrap; 4] = [
        Wrap::Repeat,
        Wrap::MirroredRepeat,
        Wrap::ClampToEdge,
        Wrap::ClampToBorder,
    ];
}

/// A minification filter (magnification uses only `Nearest` / `Linear`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// The nearest texel of level 0 (or the base level).
    Nearest,
    /// Bilinear on level 0.
    Linear,
    /// Nearest texel of the nearest level.
    NearestMipmapNearest,
    /// Bilinear on the nearest level.
    LinearMipmapNearest,
    /// Nearest texel of the two nearest levels, blended.
    NearestMipmapLinear,
    /// Bilinear on the two nearest levels, blended (trilinear).
    LinearMipmapLinear,
}

impl Filter {
    /// Every filter, the two plain ones then the four mipmap modes.
    pub const ALL: [Filter; 6] = [
        Filter::Nearest,
        Filter::Linear,
        Filter::NearestMipmapNearest,
        Filter::LinearMipmapNearest,
        Filter::NearestMipmapLinear,
        Filter::LinearMipmapLinear,
    ];
}

/// How the LOD is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LodMode {
    /// GL's ρ = max(|∂(u,v)/∂x|, |∂(u,v)/∂y|) with Euclidean lengths.
    Exact,
    /// max of the absolute derivative components (no square root), the
    /// cheaper bound the spec allows.
    MaxAbs,
    /// Trilinear that uses one level alone where λ's fraction is within
    /// [`Sampler::brilinear_band`] of a level and blends, steeper, only
    /// between ("brilinear"). Its result is within `R·band + 2` 8-bit
    /// steps of trilinear's, R the texture's
    /// [`channel_range`](super::Texture::channel_range).
    Brilinear,
}

/// Sampler state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampler {
    /// Minification filter.
    pub min_filter: Filter,
    /// Magnification filter (`Nearest` or `Linear`; others act as those).
    pub mag_filter: Filter,
    /// Wrap in s (u).
    pub wrap_s: Wrap,
    /// Wrap in t (v).
    pub wrap_t: Wrap,
    /// Border colour for `ClampToBorder`, RGBA in [0, 1].
    pub border: [f32; 4],
    /// Added to λ.
    pub lod_bias: f32,
    /// λ is clamped to `[min_lod, max_lod]`.
    pub min_lod: f32,
    /// See `min_lod`.
    pub max_lod: f32,
    /// 1 = isotropic; up to 16 probes along the footprint's major axis
    /// (larger values act as 16, the implementation limit GL allows).
    pub max_anisotropy: f32,
    /// LOD computation.
    pub lod_mode: LodMode,
    /// For [`LodMode::Brilinear`]: the width of the one-level zone next to
    /// each level, as a fraction of a level, in [0, 0.5] (0 is trilinear,
    /// 0.5 picks the nearer level); 0.375 by default, blending only
    /// within ±1/8 of the midpoint.
    pub brilinear_band: f32,
    /// Cube maps only: bilinear footprints that reach past a face's edge
    /// read the adjacent face (`GL_TEXTURE_CUBE_MAP_SEAMLESS`, and
    /// Vulkan's only behaviour), instead of clamping to the edge within
    /// the face (GL's default, `false`). See [`CubeMap::sample`](super::CubeMap::sample).
    pub seamless_cube: bool,
}

impl Default for Sampler {
    fn default() -> Self {
        Sampler {
            min_filter: Filter::LinearMipmapLinear,
            mag_filter: Filter::Linear,
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            border: [0.0; 4],
            lod_bias: 0.0,
            min_lod: -1000.0,
            max_lod: 1000.0,
            max_anisotropy: 1.0,
            lod_mode: LodMode::Exact,
            brilinear_band: 0.375,
            seamless_cube: false,
        }
    }
}

/// The largest anisotropy a sampler gets (GL's
/// `MAX_TEXTURE_MAX_ANISOTROPY`).
pub const MAX_ANISOTROPY: f32 = 16.0;

/// Brilinear's remapping of the blend weight `f` in [0, 1] for a band `b`:
/// 0 below b, 1 above 1 − b, linear between (b = 0.375 gives (f − ⅜)·4).
#[inline(always)]
pub(super) fn brilinear(f: f32, b: f32) -> f32 {
    // NaN bands act as 0 (max/min return the number; clamp would not).
    #[allow(clippy::manual_clamp)]
    let b = b.max(0.0).min(0.5);
    if b >= 0.5 {
        return if f > 0.5 { 1.0 } else { 0.0 };
    }
    ((f - b) * (1.0 / (1.0 - 2.0 * b))).clamp(0.0, 1.0)
}

impl Sampler {
    /// One filter both ways and no mipmaps (`NEAREST` or `LINEAR` for
    /// both): λ decides nothing, every point reads level 0 with that
    /// filter.
    pub(crate) fn one_filter(&self) -> bool {
        matches!(
            (self.min_filter, self.mag_filter),
            (Filter::Nearest, Filter::Nearest) | (Filter::Linear, Filter::Linear)
        )
    }

    /// λ clamped to `[min_lod, max_lod]` as `f32::clamp` would, but
    /// without its panic when `min_lod > max_lod` or either is NaN (then
    /// the bounds apply in turn, the upper last).
    #[inline(always)]
    pub(crate) fn clamp_lod(&self, lambda: f32) -> f32 {
        let l = if lambda < self.min_lod { self.min_lod } else { lambda };
        if l > self.max_lod {
            self.max_lod
        } else {
            l
        }
    }

    /// A sampler with one filter for both minification and magnification
    /// (magnification takes its non-mipmap part).
    pub fn with_filter(f: Filter) -> Self {
        let mag = match f {
            Filter::Nearest | Filter::NearestMipmapNearest | Filter::NearestMipmapLinear => Filter::Nearest,
            _ => Filter::Linear,
        };
        Sampler {
            min_filter: f,
            mag_filter: mag,
            ..Default::default()
        }
    }
}
