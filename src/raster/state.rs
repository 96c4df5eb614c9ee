//! What a draw is given besides its triangles: vertices, the viewport,
//! culling, the interpolation mode, the raster state, and what a draw
//! reports back.

use super::Vec4;
use crate::Rect;

/// A vertex: a clip-space position and `N` varyings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex<const N: usize> {
    /// Position in clip space (after the model-view-projection matrix).
    pub position: Vec4,
    /// Attributes interpolated across the triangle.
    pub varyings: [f32; N],
}

impl<const N: usize> Vertex<N> {
    /// A vertex from a position and varyings.
    pub const fn new(position: Vec4, varyings: [f32; N]) -> Self {
        Vertex { position, varyings }
    }
}

/// The viewport transform (`glViewport`, `glDepthRange`). Values past
/// GL's limits are clamped when drawing ([`Viewport::clamped`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    /// Left edge, pixels.
    pub x: f32,
    /// Top edge, pixels.
    pub y: f32,
    /// Width, pixels.
    pub width: f32,
    /// Height, pixels.
    pub height: f32,
    /// Window depth of the near plane.
    pub near: f32,
    /// Window depth of the far plane.
    pub far: f32,
}

/// The largest viewport side, and the largest render target side, of the
/// 3D layer (GL's `GL_MAX_VIEWPORT_DIMS`). Viewports are clamped as GL
/// clamps them ([`Viewport::clamped`]); a larger target is
/// [`Error::TooLarge`](crate::Error::TooLarge). The limit keeps every window coordinate inside the
/// range where the fixed-point edge functions are exact.
pub const MAX_VIEWPORT: u32 = 1 << 18;

impl Viewport {
    /// The viewport as it is used, following GL (§13.6.1): width and height
    /// clamped to [`MAX_VIEWPORT`] in magnitude, `x` and `y` to the
    /// viewport bounds range `[−2·MAX_VIEWPORT, 2·MAX_VIEWPORT]`. NaN stays
    /// NaN (and draws nothing).
    pub fn clamped(&self) -> Viewport {
        let (m, b) = (MAX_VIEWPORT as f32, 2.0 * MAX_VIEWPORT as f32);
        Viewport {
            x: self.x.clamp(-b, b),
            y: self.y.clamp(-b, b),
            width: self.width.clamp(-m, m),
            height: self.height.clamp(-m, m),
            ..*self
        }
    }

    /// The pixels whose centres lie inside the viewport: GL clips
    /// primitives to the view volume, so nothing outside is drawn.
    pub(super) fn pixels(&self) -> Option<Rect> {
        let (x0, x1) = (self.x.min(self.x + self.width), self.x.max(self.x + self.width));
        let (y0, y1) = (self.y.min(self.y + self.height), self.y.max(self.y + self.height));
        if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
            return None;
        }
        // The first pixel whose centre is at or right of `v`: ceil(v − ½),
        // for the clamped (small) magnitudes here.
        let first = |v: f32| {
            let t = v as f64 - 0.5;
            let i = t as i64;
            i + i64::from((i as f64) < t)
        };
        let (l, r, t, b) = (first(x0), first(x1), first(y0), first(y1));
        (r > l && b > t).then(|| Rect::new(l as i32, t as i32, (r - l) as u32, (b - t) as u32))
    }

    /// The whole of a `w × h` surface, depth range [0, 1].
    pub fn full(w: u32, h: u32) -> Self {
        Viewport {
            x: 0.0,
            y: 0.0,
            width: w as f32,
            height: h as f32,
            near: 0.0,
            far: 1.0,
        }
    }
}

/// Which faces to discard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cull {
    /// Draw both.
    None,
    /// Discard back faces.
    Back,
    /// Discard front faces.
    Front,
}

impl Cull {
    /// Whether a triangle facing the viewer or not (`front_facing`) is
    /// discarded.
    pub(crate) fn discards(self, front_facing: bool) -> bool {
        match self {
            Cull::None => false,
            Cull::Back => !front_facing,
            Cull::Front => front_facing,
        }
    }
}

/// How varyings are interpolated.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Interpolation {
    /// `a/w` and `1/w` interpolated in screen space, divided per pixel.
    Perspective,
    /// Linear in screen space (affine texture mapping, distorted under perspective).
    Affine,
    /// Exact at every `n`-th pixel of a span, affine between (the classic
    /// software-renderer trade).
    PerspectiveEvery(u32),
    /// No more model than the triangle needs: affine where that is
    /// provably within `max_error` (in the varyings' own units) of exact,
    /// perspective-correct elsewhere. The bound: between depths w and r·w
    /// affine interpolation is off by at most (√r − 1)/(√r + 1) of a
    /// varying's range across the triangle (tests/suite/failure_regimes.rs).
    Auto {
        /// The largest allowed error of any varying.
        max_error: f32,
    },
}

/// Rasterizer state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterState {
    /// Viewport transform.
    pub viewport: Viewport,
    /// Face culling.
    pub cull: Cull,
    /// True when counter-clockwise triangles (as the viewer sees them) face
    /// front (GL's default).
    pub front_ccw: bool,
    /// Sub-pixel bits of the fixed-point vertex grid, 0..=8 (8 by
    /// default; 0 reproduces consoles without sub-pixel precision).
    pub subpixel_bits: u32,
    /// Varying interpolation.
    pub interpolation: Interpolation,
    /// `glPolygonOffset(factor, units)`.
    pub polygon_offset: (f32, f32),
    /// The varying that carries the fog distance (for example the eye
    /// distance, for radial fog) into the write model's fog stage; `None`
    /// fogs by window depth.
    pub fog_varying: Option<usize>,
    /// The most threads a draw may share its rows out to: 0 (the default)
    /// as many as rayon's pool has (the caller's pool inside
    /// `ThreadPool::install`, else the global one), 1 the caller's thread
    /// only. The pixels are the same for every count. Only shaders that
    /// [fork](super::SpanShader::fork) run on several threads, and only
    /// with the `parallel` feature.
    pub threads: u32,
}

impl RasterState {
    /// Defaults for a `w × h` target: full viewport, no culling, 8
    /// sub-pixel bits, perspective-correct.
    pub fn new(w: u32, h: u32) -> Self {
        RasterState {
            viewport: Viewport::full(w, h),
            cull: Cull::None,
            front_ccw: true,
            subpixel_bits: 8,
            interpolation: Interpolation::Perspective,
            polygon_offset: (0.0, 0.0),
            fog_varying: None,
            threads: 0,
        }
    }
}

/// What a draw did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DrawStats {
    /// Triangles submitted.
    pub triangles: u64,
    /// Triangles discarded: culled, degenerate, non-finite or clipped away.
    pub discarded: u64,
    /// Fragments shaded.
    pub fragments: u64,
    /// Triangles that [`Interpolation::Auto`] drew affinely.
    pub affine: u64,
}
