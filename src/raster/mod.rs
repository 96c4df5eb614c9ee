//! The 3D layer: triangles in homogeneous clip space, clipped, snapped to
//! fixed point, rasterized with the top-left rule, their varyings
//! interpolated perspective-correctly (or affinely, or every N pixels), and
//! every fragment written through [`crate::fragment`].
//!
//! Conventions (OpenGL's, shown top-down): NDC `y = +1` is the top row of
//! the surface, pixel centres are at `(x + ½, y + ½)`, window depth is
//! `n + (f − n)(z_ndc + 1)/2`, front faces are counter-clockwise as seen by
//! the viewer (configurable).

mod auto;
#[cfg(feature = "parallel")]
mod bands;
mod clip;
mod edges;
mod front;
pub mod math;
mod setup;
pub mod shade;
pub mod shaders;
mod simd;
mod span;
mod state;

pub use auto::LodLine;
#[cfg(feature = "parallel")]
#[doc(hidden)]
pub use bands::{profile_draws, with_band_rows, BatchProfile, DrawProfile};
pub use math::{Mat4, Vec4};
pub use setup::FragmentIn;
pub use span::{ParallelFragment, PerFragment, SpanIn, SpanOut, SpanShader, CHUNK};
pub use state::{Cull, DrawStats, Interpolation, RasterState, Vertex, Viewport, MAX_VIEWPORT};

use crate::fragment::{
    check_target, with_rows_of, DepthRows, DepthStencil, FragmentState, RowLayout, Span, SpanProgram,
};
use crate::{Error, Rect, StorageMut, Surface};
use front::{for_each_setup, Front, Mesh};

/// The target's rectangle under the scissor and the viewport (`None`:
/// nothing is drawn); a target past [`MAX_VIEWPORT`] is an error.
fn draw_bounds(fragment: &FragmentState, raster: &RasterState, target: Rect) -> Result<Option<Rect>, Error> {
    if target.w > MAX_VIEWPORT || target.h > MAX_VIEWPORT {
        return Err(Error::TooLarge {
            width: target.w,
            height: target.h,
        });
    }
    let vp = raster.viewport.clamped().pixels();
    Ok(match fragment.scissor {
        Some(s) => s.intersect(target),
        None => Some(target),
    }
    .and_then(|r| vp.and_then(|v| v.intersect(r))))
}

/// Without the `parallel` feature every draw is one band: `f` as it is.
#[cfg(not(feature = "parallel"))]
#[doc(hidden)]
pub fn with_band_rows<R>(_rows: u32, f: impl FnOnce() -> R) -> R {
    f()
}

/// The depth step polygon offset's `units` scale by.
fn depth_resolution(ds: Option<&DepthStencil>) -> f64 {
    ds.map(|d| d.format().resolution(0.5)).unwrap_or(1.0 / 16_777_216.0)
}

/// The per-span buffers of a draw: shaded colours, depths, coverage and
/// fog distances, refilled for each span (plain and multisampled alike).
struct SpanBuffers {
    colors: alloc::vec::Vec<[u8; 4]>,
    depths: alloc::vec::Vec<f32>,
    cover: alloc::vec::Vec<u16>,
    fogs: alloc::vec::Vec<f32>,
    /// The varying that carries the fog distance, when fog is on.
    fog_k: Option<usize>,
    /// Whether anything reads the depths: a depth test, or fog by window
    /// depth. Without, they are not computed (a plane whose test is off
    /// is neither read nor written).
    need_depth: bool,
    w: span::WCache,
    /// The length of the last shaded span.
    n: usize,
    /// Whether every entry of `cover` is 1.
    cover_ones: bool,
}

impl SpanBuffers {
    fn new(raster: &RasterState, program: &SpanProgram, n: usize) -> Self {
        let fog_k = raster.fog_varying.filter(|&k| k < n && program.reads_fog_distance());
        SpanBuffers {
            need_depth: program.reads_depth(fog_k.is_some()),
            fog_k,
            ..SpanBuffers::empty()
        }
    }

    /// Empty buffers for the same draw (another thread's).
    #[cfg(feature = "parallel")]
    fn fresh(&self) -> Self {
        SpanBuffers {
            need_depth: self.need_depth,
            fog_k: self.fog_k,
            ..SpanBuffers::empty()
        }
    }

    fn empty() -> Self {
        SpanBuffers {
            need_depth: false,
            w: span::WCache::new(),
            colors: alloc::vec::Vec::new(),
            depths: alloc::vec::Vec::new(),
            cover: alloc::vec::Vec::new(),
            fogs: alloc::vec::Vec::new(),
            fog_k: None,
            n: 0,
            cover_ones: true,
        }
    }

    /// Makes every buffer at least `n` long (new coverage 1, the rest
    /// zero). Spans of up to [`CHUNK`] never need it after the first.
    #[cold]
    fn grow_to(&mut self, n: usize) {
        let n = n.max(CHUNK);
        self.colors.resize(n, [0; 4]);
        self.cover.resize(n, 1);
        if self.need_depth {
            self.depths.resize(n, 0.0);
        }
        if self.fog_k.is_some() {
            self.fogs.resize(n, 0.0);
        }
    }

    /// Shades pixels `x0..x1` of row `y` in pieces of [`CHUNK`]; pixel
    /// `x0 + i` keeps coverage `mask[i]` (`None`: 1) unless the shader
    /// discards it.
    /// True if any was discarded.
    /// `PLAIN`: the draw has neither depths nor fog (`need_depth` false,
    /// `fog_k` none), known when the loop is compiled.
    #[inline(always)]
    fn shade<const PLAIN: bool, const N: usize, S: SpanShader<N> + ?Sized>(
        &mut self,
        setup: &setup::Setup<N>,
        y: u32,
        x0: u32,
        x1: u32,
        shader: &mut S,
        mask: Option<&[u16]>,
    ) -> bool {
        let n = (x1 - x0) as usize;
        self.n = n;
        // The buffers only grow: a span rewrites its first `n` entries
        // (the shader every colour, see `SpanShader::shade`).
        if self.colors.len() < n {
            self.grow_to(n);
        }
        match mask {
            Some(m) => {
                self.cover[..n].copy_from_slice(&m[..n]);
                self.cover_ones = false;
            }
            // All ones stay all ones until a shader discards.
            None if !self.cover_ones => {
                self.cover.fill(1);
                self.cover_ones = true;
            }
            None => {}
        }
        // A small triangle's span is one piece: no loop to set up.
        let any_discard = if n <= CHUNK {
            self.shade_piece::<PLAIN, N, S>(setup, y, (x0, x1), 0, n, shader)
        } else {
            let mut any_discard = false;
            // A plain loop: `step_by` divides to size itself.
            let mut start = 0;
            while start < n {
                let end = (start + CHUNK).min(n);
                any_discard |= self.shade_piece::<PLAIN, N, S>(setup, y, (x0, x1), start, end, shader);
                start = end;
            }
            any_discard
        };
        self.cover_ones &= !any_discard;
        any_discard
    }

    /// Shades entries `start..end` (at most [`CHUNK`]) of the span
    /// `run` of row `y`. True if any was discarded.
    #[inline(always)]
    fn shade_piece<const PLAIN: bool, const N: usize, S: SpanShader<N> + ?Sized>(
        &mut self,
        setup: &setup::Setup<N>,
        y: u32,
        run: (u32, u32),
        start: usize,
        end: usize,
        shader: &mut S,
    ) -> bool {
        let piece = SpanIn::new(setup, y, run.0 + start as u32, end - start, run, &self.w);
        if PLAIN {
            debug_assert!(!self.need_depth && self.fog_k.is_none());
        } else {
            if self.need_depth {
                piece.depth(&mut self.depths[start..end]);
            }
            if let Some(k) = self.fog_k {
                piece.varying(k, &mut self.fogs[start..end]);
            }
        }
        let mut out = SpanOut {
            colors: &mut self.colors[start..end],
            cover: &mut self.cover[start..end],
            any_discard: false,
        };
        shader.shade(&piece, &mut out);
        out.any_discard
    }

    /// The span of the last `shade`, with its coverage if asked.
    #[inline(always)]
    fn span<const N: usize>(&self, setup: &setup::Setup<N>, x0: u32, y: u32, coverage: bool) -> Span<'_> {
        let n = self.n;
        let mut span = Span::new(x0 as i32, y as i32, &self.colors[..n]);
        if self.need_depth {
            span = span.with_depth(&self.depths[..n]);
        }
        span.front_facing = setup.front_facing;
        span.depth_slope = setup.depth_slope;
        if coverage {
            span.coverage = Some(&self.cover[..n]);
        }
        if self.fog_k.is_some() {
            span.fog_coord = Some(&self.fogs[..n]);
        }
        span
    }
}

/// Draws a triangle list (`vertices.len() / 3` triangles; a trailing
/// partial triangle is ignored) into `color` and `depth_stencil`. The
/// shader returns a fragment's RGBA8 colour, or `None` to discard it.
///
/// Only pixels inside the viewport (as [`Viewport::clamped`] gives it),
/// the target and the scissor are drawn. A target wider or taller than
/// [`MAX_VIEWPORT`] is [`Error::TooLarge`]; a depth/stencil plane smaller
/// than the target, or blending into an indexed format, is the fragment
/// stage's error ([`draw_span`](crate::fragment::draw_span)), checked before
/// anything is drawn.
///
/// ```
/// use rasterops::raster::{draw_triangles, RasterState, Vertex};
/// use rasterops::fragment::FragmentState;
/// use rasterops::{Format, Surface};
/// let mut fb = Surface::new(8, 8, Format::Rgba8888)?;
/// let v = [
///     Vertex::new([-1.0, -1.0, 0.0, 1.0], [1.0]),
///     Vertex::new([1.0, -1.0, 0.0, 1.0], [0.0]),
///     Vertex::new([-1.0, 1.0, 0.0, 1.0], [0.0]),
/// ];
/// let stats = draw_triangles(&mut fb, None, &v, &RasterState::new(8, 8), &FragmentState::default(), |f| {
///     Some([(f.varyings[0] * 255.0) as u8, 0, 0, 255])
/// })?;
/// assert_eq!(stats.fragments, 28); // the 8x8 square's lower-left half, diagonal by the top-left rule
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// # Errors
///
/// [`Error::TooLarge`] for a target past [`MAX_VIEWPORT`]; the fragment stage's
/// errors ([`draw_span`](crate::fragment::draw_span)); all checked before
/// anything is drawn.
pub fn draw_triangles<const N: usize, C: StorageMut>(
    color: &mut Surface<C>,
    depth_stencil: Option<&mut DepthStencil>,
    vertices: &[Vertex<N>],
    raster: &RasterState,
    fragment: &FragmentState,
    shader: impl FnMut(&FragmentIn<'_, N>) -> Option<[u8; 4]>,
) -> Result<DrawStats, Error> {
    draw_triangles_with(color, depth_stencil, vertices, raster, fragment, PerFragment(shader))
}

/// [`draw_triangles`] with a shader that shades a span at a time (for
/// example [`shaders::Textured`]); the same pipeline, pixels and stats.
///
/// # Errors
///
/// As [`draw_triangles`].
pub fn draw_triangles_with<const N: usize, C: StorageMut>(
    color: &mut Surface<C>,
    depth_stencil: Option<&mut DepthStencil>,
    vertices: &[Vertex<N>],
    raster: &RasterState,
    fragment: &FragmentState,
    shader: impl SpanShader<N>,
) -> Result<DrawStats, Error> {
    draw(color, depth_stencil, Mesh::List(vertices), raster, fragment, shader)
}

/// The single-sample draw of [`draw_triangles_with`] and
/// [`draw_indexed_with`]: the fragment stage compiled once, then every
/// triangle.
fn draw<const N: usize, C: StorageMut>(
    color: &mut Surface<C>,
    depth_stencil: Option<&mut DepthStencil>,
    mesh: Mesh<'_, N>,
    raster: &RasterState,
    fragment: &FragmentState,
    mut shader: impl SpanShader<N>,
) -> Result<DrawStats, Error> {
    let mut stats = DrawStats::default();
    let bounds = draw_bounds(fragment, raster, color.bounds())?;
    check_target(color, depth_stencil.as_deref(), fragment)?;
    // The fragment stage, compiled once for the whole draw.
    let program = SpanProgram::new(color.format(), depth_stencil.as_deref(), fragment, false);
    let front = Front {
        raster,
        depth_res: depth_resolution(depth_stencil.as_deref()),
        bounds,
        centres: true,
    };
    let mut buf = SpanBuffers::new(raster, &program, N);
    // A row that needs nothing but its colours (no tests, no fog) goes
    // from the shader's colours to the target without a `Span`: for a
    // small triangle's span of a few pixels, building one and checking
    // it costs more than the write. Such draws get their own loop, with
    // what they skip known to the compiler.
    let plain = program.colour_only() && !buf.need_depth && buf.fog_k.is_none();
    with_rows_of(depth_stencil, |ds| {
        let mut target = Target::new(color, ds, &program, 0);
        let draw = Draw {
            mesh,
            front: &front,
            ms: None,
        };
        if plain {
            draw.run::<true, C, _>(&mut target, &mut stats, &mut buf, &mut shader);
        } else {
            draw.run::<false, C, _>(&mut target, &mut stats, &mut buf, &mut shader);
        }
    });
    Ok(stats)
}

/// The sample positions of a multisampled draw, and its coverage masks.
struct Ms<'a> {
    pos: &'a [(f32, f32)],
    masks: alloc::vec::Vec<u16>,
}

/// A draw's triangles and how it walks them.
struct Draw<'a, 'm, const N: usize> {
    mesh: Mesh<'a, N>,
    front: &'a Front<'a>,
    ms: Option<Ms<'m>>,
}

impl<const N: usize> Draw<'_, '_, N> {
    /// Every triangle into `target`: on several threads where the
    /// `parallel` feature, the state and the shader allow and the work
    /// repays them (see `bands`), else set up and drawn one at a time.
    fn run<const PLAIN: bool, C: StorageMut, S: SpanShader<N>>(
        mut self,
        target: &mut Target<'_, '_, C>,
        stats: &mut DrawStats,
        buf: &mut SpanBuffers,
        shader: &mut S,
    ) {
        #[cfg(feature = "parallel")]
        if let Some(threads) = bands::threads(self.front) {
            return bands::draw::<PLAIN, N, C, S>(&mut self, target, stats, buf, shader, threads);
        }
        let f = self.front;
        let tris = self.mesh.triangles(0..self.mesh.len());
        let ms = &mut self.ms;
        let _ = for_each_setup(
            tris,
            f.raster,
            f.depth_res,
            f.bounds,
            f.centres,
            stats,
            |setup, bounds, stats| {
                stats.fragments += draw_setup::<PLAIN, N, C, S>(target, buf, setup, bounds, shader, ms);
                Ok(())
            },
        );
    }
}

/// Draws the spans of `setup` inside `rows` into `target`; the fragments
/// shaded.
#[inline(always)]
fn draw_setup<const PLAIN: bool, const N: usize, C: StorageMut, S: SpanShader<N> + ?Sized>(
    target: &mut Target<'_, '_, C>,
    buf: &mut SpanBuffers,
    setup: &setup::Setup<N>,
    rows: Rect,
    shader: &mut S,
    ms: &mut Option<Ms<'_>>,
) -> u64 {
    let mut fragments = 0;
    match ms {
        None => {
            let _ = setup.for_each_span(rows, |y, x0, x1| {
                fragments += target.span::<PLAIN, N, S>(buf, setup, shader, (y, x0, x1));
                Ok::<(), core::convert::Infallible>(())
            });
        }
        Some(Ms { pos, masks }) => {
            let offsets = setup.sample_offsets(pos);
            let _ = setup.for_each_span_ms(rows, &offsets, masks, |y, x0, x1, m| {
                fragments += target.span_ms::<N, S>(buf, setup, shader, (y, x0, x1), m, pos);
                Ok::<(), core::convert::Infallible>(())
            });
        }
    }
    fragments
}

/// Where a draw's fragments go: the target, or a band of its rows that
/// one thread owns, whose row 0 is the target's row `y0`.
struct Target<'a, 'p, C: StorageMut> {
    color: &'a mut Surface<C>,
    ds: Option<&'a mut DepthRows<'p>>,
    program: &'a SpanProgram,
    layout: RowLayout,
    y0: u32,
}

impl<'a, 'p, C: StorageMut> Target<'a, 'p, C> {
    /// The planes `color` and `ds` written through `program`, their row 0
    /// the target's row `y0`.
    fn new(color: &'a mut Surface<C>, ds: Option<&'a mut DepthRows<'p>>, program: &'a SpanProgram, y0: u32) -> Self {
        let layout = program.row_layout(color);
        Target {
            color,
            ds,
            program,
            layout,
            y0,
        }
    }

    /// Shades pixels `x0..x1` of row `y` of `setup` and writes them; the
    /// fragments shaded.
    #[inline(always)]
    fn span<const PLAIN: bool, const N: usize, S: SpanShader<N> + ?Sized>(
        &mut self,
        buf: &mut SpanBuffers,
        setup: &setup::Setup<N>,
        shader: &mut S,
        (y, x0, x1): (u32, u32, u32),
    ) -> u64 {
        let n = (x1 - x0) as usize;
        let any_discard = buf.shade::<PLAIN, N, S>(setup, y, x0, x1, shader, None);
        // The shader saw the target's row; the planes are addressed from
        // their own first row.
        let y = y - self.y0;
        if PLAIN && !any_discard && n <= CHUNK {
            // Spans lie inside `bounds`: the scissor and the target.
            self.program
                .write_plain_row(self.color, self.layout, x0, y, &buf.colors[..n]);
            return n as u64;
        }
        // Coverage only when something was discarded, so that full
        // spans keep the fragment layer's fast paths.
        let span = buf.span(setup, x0, y, any_discard);
        // Spans lie inside `bounds`: the scissor and the target.
        let row = Rect::new(x0 as i32, y as i32, x1 - x0, 1);
        self.program.run_row(self.color, self.ds.as_deref_mut(), &span, row);
        n as u64
    }

    /// [`Target::span`] into a multisampled target, the pixels' sample
    /// coverage `m`.
    #[inline(always)]
    fn span_ms<const N: usize, S: SpanShader<N> + ?Sized>(
        &mut self,
        buf: &mut SpanBuffers,
        setup: &setup::Setup<N>,
        shader: &mut S,
        (y, x0, x1): (u32, u32, u32),
        m: &[u16],
        pos: &[(f32, f32)],
    ) -> u64 {
        buf.shade::<false, N, S>(setup, y, x0, x1, shader, Some(m));
        let y = y - self.y0;
        let span = buf.span(setup, x0, y, true);
        let row = Rect::new(x0 as i32, y as i32, x1 - x0, 1);
        self.program
            .run_ms_row(self.color, self.ds.as_deref_mut(), &span, row, pos);
        u64::from(x1 - x0)
    }
}

/// Draws a triangle list into a multisampled buffer: coverage is tested at
/// the standard sample positions (snapped to the sub-pixel grid), the
/// shader runs once per pixel with any covered sample (at the pixel
/// centre), and depth and stencil are tested per sample through
/// [`Multisample::draw_span`](crate::fragment::Multisample::draw_span).
///
/// # Errors
///
/// [`Error::TooLarge`] for a buffer past [`MAX_VIEWPORT`]; as
/// [`Multisample::draw_span`](crate::fragment::Multisample::draw_span) for the
/// depth/stencil plane.
pub fn draw_triangles_ms<const N: usize>(
    ms: &mut crate::fragment::Multisample,
    depth_stencil: Option<&mut DepthStencil>,
    vertices: &[Vertex<N>],
    raster: &RasterState,
    fragment: &FragmentState,
    shader: impl FnMut(&FragmentIn<'_, N>) -> Option<[u8; 4]>,
) -> Result<DrawStats, Error> {
    draw_triangles_ms_with(ms, depth_stencil, vertices, raster, fragment, PerFragment(shader))
}

/// [`draw_triangles_ms`] with a span-at-a-time shader.
///
/// # Errors
///
/// As [`draw_triangles_ms`].
pub fn draw_triangles_ms_with<const N: usize>(
    ms: &mut crate::fragment::Multisample,
    depth_stencil: Option<&mut DepthStencil>,
    vertices: &[Vertex<N>],
    raster: &RasterState,
    fragment: &FragmentState,
    mut shader: impl SpanShader<N>,
) -> Result<DrawStats, Error> {
    let mut stats = DrawStats::default();
    let bounds = draw_bounds(fragment, raster, Rect::from_size(ms.width(), ms.height()))?;
    ms.check(depth_stencil.as_deref())?;
    let program = ms.program(depth_stencil.as_deref(), fragment, false);
    let pos = crate::fragment::sample_positions(ms.samples()).unwrap_or(&[(0.5, 0.5)]);
    let front = Front {
        raster,
        depth_res: depth_resolution(depth_stencil.as_deref()),
        bounds,
        // Samples away from the centre can be covered where no centre is.
        centres: false,
    };
    let mut buf = SpanBuffers::new(raster, &program, N);
    let color = ms.color_mut();
    with_rows_of(depth_stencil, |ds| {
        let mut target = Target::new(color, ds, &program, 0);
        let draw = Draw {
            mesh: Mesh::List(vertices),
            front: &front,
            ms: Some(Ms {
                pos,
                masks: alloc::vec::Vec::new(),
            }),
        };
        draw.run::<false, _, _>(&mut target, &mut stats, &mut buf, &mut shader);
    });
    Ok(stats)
}

/// Draws indexed triangles: `indices` in threes; a triangle with an index
/// past the end of `vertices` is discarded (counted in the stats), never a
/// panic. The same pipeline as [`draw_triangles`], in one draw.
///
/// ```
/// use rasterops::raster::{draw_indexed, RasterState, Vertex};
/// use rasterops::fragment::FragmentState;
/// use rasterops::{Format, Surface};
/// let mut fb = Surface::new(8, 8, Format::Rgba8888)?;
/// // The whole target as two triangles sharing a diagonal; the last index
/// // triple points past the vertices.
/// let v = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[x, y]| Vertex::new([x, y, 0.0, 1.0], []));
/// let stats = draw_indexed(&mut fb, None, &v, &[0, 1, 2, 0, 2, 3, 0, 1, 9], &RasterState::new(8, 8), &FragmentState::default(), |_| {
///     Some([255, 0, 0, 255])
/// })?;
/// assert_eq!((stats.triangles, stats.discarded, stats.fragments), (3, 1, 64));
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// # Errors
///
/// As [`draw_triangles`]; an index past the end is not an error (its triangle
/// is discarded).
pub fn draw_indexed<const N: usize, C: StorageMut>(
    color: &mut Surface<C>,
    depth_stencil: Option<&mut DepthStencil>,
    vertices: &[Vertex<N>],
    indices: &[u32],
    raster: &RasterState,
    fragment: &FragmentState,
    shader: impl FnMut(&FragmentIn<'_, N>) -> Option<[u8; 4]>,
) -> Result<DrawStats, Error> {
    draw_indexed_with(
        color,
        depth_stencil,
        vertices,
        indices,
        raster,
        fragment,
        PerFragment(shader),
    )
}

/// [`draw_indexed`] with a shader that shades a span at a time (for
/// example [`shaders::Textured`]).
///
/// # Errors
///
/// As [`draw_indexed`].
pub fn draw_indexed_with<const N: usize, C: StorageMut>(
    color: &mut Surface<C>,
    depth_stencil: Option<&mut DepthStencil>,
    vertices: &[Vertex<N>],
    indices: &[u32],
    raster: &RasterState,
    fragment: &FragmentState,
    shader: impl SpanShader<N>,
) -> Result<DrawStats, Error> {
    draw(
        color,
        depth_stencil,
        Mesh::Indexed(vertices, indices),
        raster,
        fragment,
        shader,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dropping the triangles that cover no pixel centre before their
    /// planes changes nothing a draw reports: on dense meshes of tiny
    /// and small triangles, with culling and `Auto` interpolation, the
    /// front end with the shortcut hands on the same spans and counts the
    /// same stats as without it.
    #[test]
    fn dropping_empty_triangles_early_changes_no_span_or_stat() {
        let mut next = crate::test_rng::xorshift(0x1319_8a2e_0370_7344);
        let mut dropped = 0;
        for case in 0..400 {
            let mut rs = RasterState::new(64, 48);
            rs.cull = [Cull::None, Cull::Back, Cull::Front][case % 3];
            if case % 2 == 0 {
                rs.interpolation = Interpolation::Auto { max_error: 0.01 };
            }
            let size = [0.004f32, 0.02, 0.1][(case / 3) % 3];
            let mut verts = alloc::vec::Vec::new();
            for _ in 0..60 {
                let (cx, cy) = (
                    (next() % 2400) as f32 / 1000.0 - 1.2,
                    (next() % 2400) as f32 / 1000.0 - 1.2,
                );
                for _ in 0..3 {
                    let r = |n: u64| (n % 2001) as f32 / 1000.0 - 1.0;
                    let w = 0.5 + (next() % 100) as f32 / 50.0;
                    let (x, y) = (cx + r(next()) * size, cy + r(next()) * size);
                    verts.push(Vertex::new([x * w, y * w, 0.0, w], [r(next()), r(next())]));
                }
            }
            let bounds = Some(Rect::new(3, 2, 57, 44));
            let run = |centres: bool| {
                let (mut stats, mut spans) = (DrawStats::default(), alloc::vec::Vec::new());
                for_each_setup(
                    Mesh::List(&verts).triangles(0..verts.len() / 3),
                    &rs,
                    1e-6,
                    bounds,
                    centres,
                    &mut stats,
                    |s, b, st| {
                        s.for_each_span(b, |y, x0, x1| {
                            st.fragments += u64::from(x1 - x0);
                            spans.push((y, x0, x1));
                            Ok::<(), Error>(())
                        })
                    },
                )
                .unwrap();
                (stats, spans)
            };
            let (with, without) = (run(true), run(false));
            assert_eq!(with.1, without.1, "case {case}");
            let s = (with.0, without.0);
            assert_eq!(
                (s.0.triangles, s.0.discarded, s.0.fragments, s.0.affine),
                (s.1.triangles, s.1.discarded, s.1.fragments, s.1.affine),
                "case {case}"
            );
            let mut ids = setup::TriangleIds::new();
            dropped += verts
                .chunks_exact(3)
                .filter(|t| {
                    let t = [t[0], t[1], t[2]];
                    matches!(
                        setup::Setup::build(&t, &rs, 1e-6, &mut ids, bounds),
                        setup::Built::Empty { .. }
                    )
                })
                .count();
        }
        // The meshes exercise the shortcut.
        assert!(dropped > 5_000, "{dropped} dropped");
    }
}
