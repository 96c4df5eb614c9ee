//! The 3D layer's basic draw: textured or vertex-coloured triangles, with
//! a depth/stencil plane, depth test and blending.

use rops::fragment::{
    AlphaTest, BlendEquation, BlendFactor, BlendState, ColorOp, CompareFunc, DepthFormat, DepthState, DepthStencil,
    FragmentState,
};
use rops::raster::{self, shaders, Cull, DrawStats, Interpolation, RasterState, Vertex, Viewport};
use rops::texture::{Filter, Sampler, Texture, Wrap};

use crate::surface::RopsSurface;
use crate::{get, guard, slice, Fail, Result, RopsRect, RopsStatus};

/// A texture: a mip chain of RGBA8 texels.
pub struct RopsTexture(Texture);

/// Mipmap generation for [`rops_texture_from_surface`].
pub type RopsMipmaps = u32;
/// One level only.
pub const ROPS_MIPMAPS_NONE: RopsMipmaps = 0;
/// A full chain by 2×2 box filtering.
pub const ROPS_MIPMAPS_BOX: RopsMipmaps = 1;
/// The same, averaging in linear light (sRGB texels).
pub const ROPS_MIPMAPS_BOX_SRGB: RopsMipmaps = 2;

/// A texture from a direct-colour surface (its stored channels become the
/// texels), with its mip chain as asked. Free it with [`rops_texture_free`].
#[no_mangle]
pub unsafe extern "C" fn rops_texture_from_surface(
    surface: *const RopsSurface,
    mipmaps: RopsMipmaps,
    out: *mut *mut RopsTexture,
) -> RopsStatus {
    guard(|| {
        let s = unsafe { get(surface, "surface") }?.view()?;
        if out.is_null() {
            return Err(Fail::Null("out"));
        }
        let gamma = match mipmaps {
            ROPS_MIPMAPS_NONE => None,
            ROPS_MIPMAPS_BOX => Some(false),
            ROPS_MIPMAPS_BOX_SRGB => Some(true),
            m => return Err(Fail::Enum("RopsMipmaps", m)),
        };
        let mut t = Texture::from_surface(&s)?;
        if let Some(g) = gamma {
            t.generate_mipmaps(g);
        }
        // SAFETY: non-null, the caller's pointer.
        unsafe { *out = Box::into_raw(Box::new(RopsTexture(t))) };
        Ok(())
    })
}

/// Frees a texture (null is ignored).
#[no_mangle]
pub unsafe extern "C" fn rops_texture_free(texture: *mut RopsTexture) {
    if !texture.is_null() {
        // SAFETY: made by `Box::into_raw` above, freed once.
        drop(unsafe { Box::from_raw(texture) });
    }
}

/// A depth (and stencil) plane.
pub struct RopsDepth(DepthStencil);

/// Depth formats (`rops_depth_new`).
pub type RopsDepthFormat = u32;
pub const ROPS_DEPTH_D16: RopsDepthFormat = 0;
pub const ROPS_DEPTH_D24S8: RopsDepthFormat = 1;
pub const ROPS_DEPTH_D32F: RopsDepthFormat = 2;

/// A `width` × `height` depth plane (with stencil when `with_stencil` is
/// nonzero), cleared to depth 1 and stencil 0.
#[no_mangle]
pub unsafe extern "C" fn rops_depth_new(
    width: u32,
    height: u32,
    format: RopsDepthFormat,
    with_stencil: u32,
    out: *mut *mut RopsDepth,
) -> RopsStatus {
    guard(|| {
        if out.is_null() {
            return Err(Fail::Null("out"));
        }
        let f = match format {
            ROPS_DEPTH_D16 => DepthFormat::D16,
            ROPS_DEPTH_D24S8 => DepthFormat::D24S8,
            ROPS_DEPTH_D32F => DepthFormat::D32F,
            f => return Err(Fail::Enum("RopsDepthFormat", f)),
        };
        let d = DepthStencil::new(width, height, f, with_stencil != 0)?;
        // SAFETY: non-null, the caller's pointer.
        unsafe { *out = Box::into_raw(Box::new(RopsDepth(d))) };
        Ok(())
    })
}

/// Clears the whole plane to `depth` (clamped to [0, 1]) and `stencil`.
#[no_mangle]
pub unsafe extern "C" fn rops_depth_clear(depth: *mut RopsDepth, value: f32, stencil: u8) -> RopsStatus {
    guard(|| {
        // SAFETY: null or a plane this library made.
        let d = unsafe { depth.as_mut() }.ok_or(Fail::Null("depth"))?;
        d.0.clear_depth(value);
        d.0.clear_stencil(stencil);
        Ok(())
    })
}

/// Frees a depth plane (null is ignored).
#[no_mangle]
pub unsafe extern "C" fn rops_depth_free(depth: *mut RopsDepth) {
    if !depth.is_null() {
        // SAFETY: made by `Box::into_raw` above, freed once.
        drop(unsafe { Box::from_raw(depth) });
    }
}

/// A vertex: its clip-space position, texture coordinates (used with a
/// texture) and RGBA colour in [0, 1] (used without one).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsVertex {
    pub position: [f32; 4],
    pub uv: [f32; 2],
    pub color: [f32; 4],
}

/// Texture filters (GL's `GL_NEAREST` .. `GL_LINEAR_MIPMAP_LINEAR`, in
/// that order).
pub type RopsFilter = u32;
pub const ROPS_FILTER_NEAREST: RopsFilter = 0;
pub const ROPS_FILTER_LINEAR: RopsFilter = 1;
pub const ROPS_FILTER_NEAREST_MIPMAP_NEAREST: RopsFilter = 2;
pub const ROPS_FILTER_LINEAR_MIPMAP_NEAREST: RopsFilter = 3;
pub const ROPS_FILTER_NEAREST_MIPMAP_LINEAR: RopsFilter = 4;
pub const ROPS_FILTER_LINEAR_MIPMAP_LINEAR: RopsFilter = 5;

/// Wrap modes.
pub type RopsWrap = u32;
pub const ROPS_WRAP_REPEAT: RopsWrap = 0;
pub const ROPS_WRAP_MIRRORED_REPEAT: RopsWrap = 1;
pub const ROPS_WRAP_CLAMP_TO_EDGE: RopsWrap = 2;
pub const ROPS_WRAP_CLAMP_TO_BORDER: RopsWrap = 3;

/// Face culling.
pub type RopsCull = u32;
pub const ROPS_CULL_NONE: RopsCull = 0;
pub const ROPS_CULL_BACK: RopsCull = 1;
pub const ROPS_CULL_FRONT: RopsCull = 2;

/// Interpolation of texture coordinates and colours.
pub type RopsInterpolation = u32;
/// Perspective-correct at every pixel.
pub const ROPS_INTERP_PERSPECTIVE: RopsInterpolation = 0;
/// Linear in screen space (cheaper, bends on tilted triangles).
pub const ROPS_INTERP_AFFINE: RopsInterpolation = 1;
/// Exact every `every_n` pixels, linear between.
pub const ROPS_INTERP_PERSPECTIVE_EVERY: RopsInterpolation = 2;

/// Depth compare functions (GL's `GL_NEVER` .. `GL_ALWAYS`, in that order).
pub type RopsCompare = u32;

/// Blending (`RopsDrawState::blend`).
pub type RopsBlend = u32;
/// The fragment replaces the pixel.
pub const ROPS_BLEND_NONE: RopsBlend = 0;
/// `glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA)`.
pub const ROPS_BLEND_PREMULTIPLIED_OVER: RopsBlend = 1;
/// `glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA)`.
pub const ROPS_BLEND_STRAIGHT_OVER: RopsBlend = 2;
/// The equations and factors of the state (GL's `glBlendFuncSeparate`
/// and `glBlendEquationSeparate`; factor codes 0..14 in GL's table order
/// `GL_ZERO`, `GL_ONE`, `GL_SRC_COLOR` .. `GL_SRC_ALPHA_SATURATE`,
/// equations 0..4 `ADD`, `SUBTRACT`, `REVERSE_SUBTRACT`, `MIN`, `MAX`).
pub const ROPS_BLEND_CUSTOM: RopsBlend = 3;

/// The sampler of a textured draw. Start from [`rops_sampler_default`].
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsSampler {
    pub min_filter: RopsFilter,
    pub mag_filter: RopsFilter,
    pub wrap_s: RopsWrap,
    pub wrap_t: RopsWrap,
    pub lod_bias: f32,
    /// 1: isotropic; up to 16 probes along the footprint.
    pub max_anisotropy: f32,
}

/// Trilinear, repeating, no bias, isotropic (GL's defaults but for the
/// magnification filter, linear).
#[no_mangle]
pub extern "C" fn rops_sampler_default() -> RopsSampler {
    RopsSampler {
        min_filter: ROPS_FILTER_LINEAR_MIPMAP_LINEAR,
        mag_filter: ROPS_FILTER_LINEAR,
        wrap_s: ROPS_WRAP_REPEAT,
        wrap_t: ROPS_WRAP_REPEAT,
        lod_bias: 0.0,
        max_anisotropy: 1.0,
    }
}

/// The state of a draw. Start from [`rops_draw_state_default`]; later
/// versions add fields at the end only.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsDrawState {
    /// The viewport (`glViewport`, from the top-left corner).
    pub viewport: RopsRect,
    pub cull: RopsCull,
    /// Nonzero: counter-clockwise triangles face front (GL's default).
    pub front_ccw: u32,
    pub interpolation: RopsInterpolation,
    /// For `ROPS_INTERP_PERSPECTIVE_EVERY`.
    pub every_n: u32,
    /// Nonzero: the depth test is on (needs a depth plane).
    pub depth_test: u32,
    pub depth_func: RopsCompare,
    /// Nonzero: passing fragments write their depth.
    pub depth_write: u32,
    pub blend: RopsBlend,
    /// For `ROPS_BLEND_CUSTOM`.
    pub blend_color_eq: u32,
    pub blend_alpha_eq: u32,
    pub blend_src_color: u32,
    pub blend_dst_color: u32,
    pub blend_src_alpha: u32,
    pub blend_dst_alpha: u32,
    pub blend_constant: [u8; 4],
    /// Nonzero: only pixels inside `scissor` are drawn.
    pub scissor_test: u32,
    pub scissor: RopsRect,
    /// Bits 0..3: red, green, blue, alpha may be written.
    pub color_mask: u32,
    /// 0: every thread of rayon's pool; 1: the caller's thread only.
    pub threads: u32,
    /// Nonzero: the alpha test is on (`glAlphaFunc`): a fragment whose
    /// alpha (0 to 1) fails `alpha_func` against `alpha_ref` (clamped to
    /// [0, 1]) is discarded before the depth test.
    pub alpha_test: u32,
    pub alpha_func: RopsCompare,
    pub alpha_ref: f32,
}

/// A state for a `width` × `height` target: the whole viewport, no
/// culling, perspective-correct, depth test off (`LESS` when on, writing),
/// no blending, no scissor, every channel written.
#[no_mangle]
pub extern "C" fn rops_draw_state_default(width: u32, height: u32) -> RopsDrawState {
    let whole = RopsRect {
        x: 0,
        y: 0,
        w: width,
        h: height,
    };
    RopsDrawState {
        viewport: whole,
        cull: ROPS_CULL_NONE,
        front_ccw: 1,
        interpolation: ROPS_INTERP_PERSPECTIVE,
        every_n: 16,
        depth_test: 0,
        depth_func: 1,
        depth_write: 1,
        blend: ROPS_BLEND_NONE,
        blend_color_eq: 0,
        blend_alpha_eq: 0,
        blend_src_color: 1,
        blend_dst_color: 0,
        blend_src_alpha: 1,
        blend_dst_alpha: 0,
        blend_constant: [0; 4],
        scissor_test: 0,
        scissor: whole,
        color_mask: 0xf,
        threads: 0,
        alpha_test: 0,
        alpha_func: 7,
        alpha_ref: 0.0,
    }
}

/// What a draw did.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct RopsDrawStats {
    /// Triangles submitted.
    pub triangles: u64,
    /// Culled, degenerate, non-finite or clipped away.
    pub discarded: u64,
    /// Fragments shaded.
    pub fragments: u64,
}

fn pick<T: Copy>(table: &[T], v: u32, what: &'static str) -> Result<T> {
    table.get(v as usize).copied().ok_or(Fail::Enum(what, v))
}

const FILTERS: [Filter; 6] = [
    Filter::Nearest,
    Filter::Linear,
    Filter::NearestMipmapNearest,
    Filter::LinearMipmapNearest,
    Filter::NearestMipmapLinear,
    Filter::LinearMipmapLinear,
];
const WRAPS: [Wrap; 4] = [
    Wrap::Repeat,
    Wrap::MirroredRepeat,
    Wrap::ClampToEdge,
    Wrap::ClampToBorder,
];
const COMPARES: [CompareFunc; 8] = [
    CompareFunc::Never,
    CompareFunc::Less,
    CompareFunc::Equal,
    CompareFunc::LessEqual,
    CompareFunc::Greater,
    CompareFunc::NotEqual,
    CompareFunc::GreaterEqual,
    CompareFunc::Always,
];
const EQUATIONS: [BlendEquation; 5] = [
    BlendEquation::Add,
    BlendEquation::Subtract,
    BlendEquation::ReverseSubtract,
    BlendEquation::Min,
    BlendEquation::Max,
];

fn sampler(s: &RopsSampler) -> Result<Sampler> {
    Ok(Sampler {
        min_filter: pick(&FILTERS, s.min_filter, "RopsFilter")?,
        mag_filter: pick(&FILTERS, s.mag_filter, "RopsFilter")?,
        wrap_s: pick(&WRAPS, s.wrap_s, "RopsWrap")?,
        wrap_t: pick(&WRAPS, s.wrap_t, "RopsWrap")?,
        lod_bias: s.lod_bias,
        max_anisotropy: s.max_anisotropy,
        ..Sampler::default()
    })
}

fn states(d: &RopsDrawState) -> Result<(RasterState, FragmentState)> {
    let v = d.viewport;
    let mut rs = RasterState::new(v.w, v.h);
    rs.viewport = Viewport {
        x: v.x as f32,
        y: v.y as f32,
        width: v.w as f32,
        height: v.h as f32,
        ..rs.viewport
    };
    rs.cull = pick(&[Cull::None, Cull::Back, Cull::Front], d.cull, "RopsCull")?;
    rs.front_ccw = d.front_ccw != 0;
    rs.interpolation = match d.interpolation {
        ROPS_INTERP_PERSPECTIVE => Interpolation::Perspective,
        ROPS_INTERP_AFFINE => Interpolation::Affine,
        ROPS_INTERP_PERSPECTIVE_EVERY => Interpolation::PerspectiveEvery(d.every_n),
        i => return Err(Fail::Enum("RopsInterpolation", i)),
    };
    rs.threads = d.threads;
    let mut fs = FragmentState {
        scissor: (d.scissor_test != 0).then_some(d.scissor.into()),
        color_mask: core::array::from_fn(|c| d.color_mask >> c & 1 != 0),
        ..FragmentState::default()
    };
    if d.alpha_test != 0 {
        fs.alpha_test = Some(AlphaTest {
            func: pick(&COMPARES, d.alpha_func, "RopsCompare")?,
            reference: d.alpha_ref,
        });
    }
    if d.depth_test != 0 {
        fs.depth = Some(DepthState {
            func: pick(&COMPARES, d.depth_func, "RopsCompare")?,
            write: d.depth_write != 0,
        });
    }
    fs.color = match d.blend {
        ROPS_BLEND_NONE => ColorOp::Replace,
        ROPS_BLEND_PREMULTIPLIED_OVER => ColorOp::Blend(BlendState::premultiplied_over()),
        ROPS_BLEND_STRAIGHT_OVER => ColorOp::Blend(BlendState::straight_over()),
        ROPS_BLEND_CUSTOM => {
            let f = |v: u32| pick(&BlendFactor::ALL, v, "blend factor");
            ColorOp::Blend(BlendState {
                color_eq: pick(&EQUATIONS, d.blend_color_eq, "blend equation")?,
                alpha_eq: pick(&EQUATIONS, d.blend_alpha_eq, "blend equation")?,
                src_color: f(d.blend_src_color)?,
                dst_color: f(d.blend_dst_color)?,
                src_alpha: f(d.blend_src_alpha)?,
                dst_alpha: f(d.blend_dst_alpha)?,
                constant: d.blend_constant,
                ..BlendState::premultiplied_over()
            })
        }
        b => return Err(Fail::Enum("RopsBlend", b)),
    };
    Ok((rs, fs))
}

/// Draws triangles into `color` (and `depth`, which may be null when the
/// depth test is off): three vertices a triangle from `vertices`, or, when
/// `indices` is not null, three indices a triangle into them (an index
/// past the end drops its triangle). With a texture, each fragment is the
/// texture sampled at its interpolated `uv`; without one (null), its
/// interpolated `color`. Non-finite vertices are culled; `stats` (may be
/// null) gets the counts.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rops_draw_triangles(
    color: *const RopsSurface,
    depth: *mut RopsDepth,
    vertices: *const RopsVertex,
    vertex_count: usize,
    indices: *const u32,
    index_count: usize,
    state: *const RopsDrawState,
    texture: *const RopsTexture,
    sampler_state: *const RopsSampler,
    stats: *mut RopsDrawStats,
) -> RopsStatus {
    guard(|| {
        let mut target = unsafe { get(color, "color") }?.view()?;
        let (rs, fs) = states(unsafe { get(state, "state") }?)?;
        let verts = unsafe { slice(vertices, vertex_count, "vertices") }?;
        let idx = if indices.is_null() {
            None
        } else {
            Some(unsafe { slice(indices, index_count, "indices") }?)
        };
        // SAFETY: null or a plane this library made.
        let ds = unsafe { depth.as_mut() }.map(|d| &mut d.0);
        let done: DrawStats = match unsafe { texture.as_ref() } {
            Some(t) => {
                let smp = match unsafe { sampler_state.as_ref() } {
                    Some(s) => sampler(s)?,
                    None => sampler(&rops_sampler_default())?,
                };
                let v: Vec<Vertex<2>> = verts.iter().map(|v| Vertex::new(v.position, v.uv)).collect();
                let shader = shaders::Textured::new(&t.0, &smp);
                match idx {
                    Some(i) => raster::draw_indexed_with(&mut target, ds, &v, i, &rs, &fs, shader)?,
                    None => raster::draw_triangles_with(&mut target, ds, &v, &rs, &fs, shader)?,
                }
            }
            None => {
                let v: Vec<Vertex<4>> = verts.iter().map(|v| Vertex::new(v.position, v.color)).collect();
                match idx {
                    Some(i) => raster::draw_indexed(&mut target, ds, &v, i, &rs, &fs, shaders::vertex_color)?,
                    None => raster::draw_triangles(&mut target, ds, &v, &rs, &fs, shaders::vertex_color)?,
                }
            }
        };
        if let Some(out) = unsafe { stats.as_mut() } {
            *out = RopsDrawStats {
                triangles: done.triangles,
                discarded: done.discarded,
                fragments: done.fragments,
            };
        }
        Ok(())
    })
}
