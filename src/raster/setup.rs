//! Triangle setup and traversal: vertices snapped to a fixed-point grid,
//! integer edge functions with the top-left rule, barycentric
//! interpolation.
//!
//! Positions are held in units of 2^−(S+1) pixel (S = sub-pixel bits):
//! vertices snap to even units (the 2^−S grid), pixel centres fall on odd
//! multiples of 2^S, so every edge function is an exact integer. The clip
//! stage keeps window coordinates within ±2^20 pixels, so with S ≤ 8 every
//! coordinate is below 2^29 units and every product below 2^59: no
//! overflow.

use super::auto::FootprintPlanes;
use super::edges::{floor_small, EdgeWalk, Edges};
use super::{Interpolation, RasterState, Vertex};
use crate::Rect;

/// Triangle ids for [`FragmentIn::triangle_id`], handed out in blocks.
static NEXT_ID: core::sync::atomic::AtomicU32 = core::sync::atomic::AtomicU32::new(0);

/// A draw's source of triangle ids: blocks of the global counter, so that
/// ids differ between triangles and between draws (on any thread) while
/// a triangle pays no atomic operation (a locked add is a full fence).
pub(crate) struct TriangleIds {
    next: u32,
    end: u32,
}

impl TriangleIds {
    const BLOCK: u32 = 1024;

    pub(crate) fn new() -> Self {
        TriangleIds { next: 0, end: 0 }
    }

    fn take(&mut self) -> u32 {
        if self.next == self.end {
            self.next = NEXT_ID.fetch_add(Self::BLOCK, core::sync::atomic::Ordering::Relaxed);
            self.end = self.next.wrapping_add(Self::BLOCK);
        }
        let id = self.next;
        self.next = id.wrapping_add(1);
        id
    }
}

/// A fragment handed to the shader.
#[derive(Clone, Copy, Debug)]
pub struct FragmentIn<'a, const N: usize> {
    /// Pixel column.
    pub x: u32,
    /// Pixel row.
    pub y: u32,
    /// Interpolated varyings.
    pub varyings: [f32; N],
    /// Window depth.
    pub depth: f32,
    /// Whether the triangle faces the viewer.
    pub front_facing: bool,
    setup: &'a Setup<N>,
}

impl<const N: usize> FragmentIn<'_, N> {
    /// `(∂a/∂x, ∂a/∂y)` of every varying at this pixel, analytic (exact
    /// for the interpolation in use); computed only when asked for.
    pub fn derivatives(&self) -> ([f32; N], [f32; N]) {
        self.setup.derivatives(self.x, self.y)
    }

    /// The cheaper per-2×2-quad derivatives real CPU rasterizers use: the
    /// derivatives at the quad's top-left pixel, shared by its four pixels
    /// (the LOD then changes in steps of two pixels).
    pub fn quad_derivatives(&self) -> ([f32; N], [f32; N]) {
        self.setup.derivatives(self.x & !1, self.y & !1)
    }

    /// Upper bounds of `|∂a/∂x|` and `|∂a/∂y|` of every varying over the
    /// whole triangle, computed once per triangle. With perspective,
    /// `∂a/∂x = L(x, y) / V(x, y)²` where `L` is linear and `V = 1/w` is
    /// linear and positive, so `max|L|` and `min V` are taken at the
    /// vertices: a proof, not an estimate. A shader uses it to see that a
    /// whole triangle is magnified and skip its LOD.
    pub fn derivative_bounds(&self) -> &[[f32; 2]; N] {
        self.setup.derivative_bounds()
    }

    /// A number that differs between the triangles of a draw (and between
    /// draws), so that a shader can cache a per-triangle decision.
    pub fn triangle_id(&self) -> u32 {
        self.setup.id
    }
}

impl<const N: usize> Setup<N> {
    /// See [`FragmentIn::derivative_bounds`].
    pub(super) fn derivative_bounds(&self) -> &[[f32; 2]; N] {
        self.bounds.get_or_init(|| self.compute_bounds())
    }

    /// See [`FragmentIn::triangle_id`].
    pub(super) fn id(&self) -> u32 {
        self.id
    }
}

/// What [`Setup::build`] made of a triangle.
// Built in place and matched by reference: a box would cost an
// allocation a triangle.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Built<const N: usize> {
    /// Set up, to be drawn.
    Ready(Setup<N>),
    /// Zero area after snapping, or a vertex past the window's range.
    Degenerate,
    /// Facing the way [`RasterState::cull`] discards.
    Culled,
    /// It covers no pixel centre inside the bounds it was built for, so
    /// its interpolation planes were not computed; `interp` is the
    /// interpolation it would have used (`Auto` resolved).
    Empty { interp: Interpolation },
}

/// A triangle's vertices in window space: snapped to the sub-pixel grid
/// (`x`, `y`, in units of 2^−(s+1) pixel), exact (`fx`, `fy`), window
/// depth and 1/w.
#[derive(Clone, Copy)]
struct Window {
    x: [i64; 3],
    y: [i64; 3],
    fx: [f64; 3],
    fy: [f64; 3],
    z: [f64; 3],
    inv_w: [f64; 3],
}

impl Window {
    /// The vertices of `t` through `rs`'s viewport with `s` sub-pixel
    /// bits; `None` where one lands outside the window range the clip
    /// stage keeps (so that no edge product overflows).
    fn of<const N: usize>(t: &[Vertex<N>; 3], rs: &RasterState, s: u32) -> Option<Self> {
        let vp = &rs.viewport;
        let mut w = Window {
            x: [0; 3],
            y: [0; 3],
            fx: [0.0; 3],
            fy: [0.0; 3],
            z: [0.0; 3],
            inv_w: [0.0; 3],
        };
        for (i, v) in t.iter().enumerate() {
            let p = v.position;
            let pw = p[3] as f64;
            let (nx, ny, nz) = (p[0] as f64 / pw, p[1] as f64 / pw, p[2] as f64 / pw);
            let wx = vp.x as f64 + (nx + 1.0) * 0.5 * vp.width as f64;
            let wy = vp.y as f64 + (1.0 - ny) * 0.5 * vp.height as f64;
            let lim = super::clip::MAX_WINDOW as f64;
            if !(wx.abs() <= lim && wy.abs() <= lim) {
                return None;
            }
            let snap = |v: f64| floor_small(v * (1u64 << s) as f64 + 0.5) * 2;
            w.x[i] = snap(wx);
            w.y[i] = snap(wy);
            (w.fx[i], w.fy[i]) = (wx, wy);
            w.z[i] = vp.near as f64 + (vp.far as f64 - vp.near as f64) * (nz + 1.0) * 0.5;
            w.inv_w[i] = 1.0 / pw;
        }
        Some(w)
    }

    /// The same triangle with its other orientation.
    fn swap_last_two(&mut self) {
        self.x.swap(1, 2);
        self.y.swap(1, 2);
        self.fx.swap(1, 2);
        self.fy.swap(1, 2);
        self.z.swap(1, 2);
        self.inv_w.swap(1, 2);
    }
}

/// A triangle's interpolation planes (see [`Setup`]'s fields) and its
/// vertices in pixel indices.
struct Planes<const N: usize> {
    inv_w_plane: [f64; 3],
    u_plane: [[f64; 3]; N],
    a_plane: [[f64; 3]; N],
    z_plane: [f64; 3],
    vertex_px: [(f64, f64); 3],
}

impl<const N: usize> Planes<N> {
    /// The planes of the triangle `w` (re-oriented so that `edges` hold
    /// its inside, `area2` twice its snapped area) with varyings `var`;
    /// with `affine` the varyings' own planes, else those of varying/w.
    fn new(edges: &Edges, area2: i64, w: &Window, var: &[[f32; N]; 3], affine: bool) -> Self {
        let Edges { a, b, c, unit, .. } = *edges;
        let Window { x, y, fx, fy, z, inv_w } = *w;
        // λ_i = A_i·px + B_i·py + C_i at pixel centres.
        // The barycentric plane of the edge function a·X + b·Y + c over the
        // doubled area, in pixel indices: X = unit·px + unit/2 (the centre).
        let bary = |(a, b, c): (f64, f64, f64), area: f64, unit: f64| {
            [
                a * unit / area,
                b * unit / area,
                (a * (unit / 2.0) + b * (unit / 2.0) + c) / area,
            ]
        };
        let lam: [[f64; 3]; 3] =
            core::array::from_fn(|i| bary((a[i] as f64, b[i] as f64, c[i] as f64), area2 as f64, unit as f64));
        let plane = |lam: &[[f64; 3]; 3], q: [f64; 3]| -> [f64; 3] {
            core::array::from_fn(|k| (0..3).map(|i| lam[i][k] * q[i]).sum())
        };
        // Coverage and depth follow the snapped vertices (watertight edges,
        // exact depth slopes); the varyings follow the exact ones, so that
        // snapping moves no texture coordinate (on a floor to the horizon a
        // 1/512-pixel move is many texel rows). A covered pixel centre is
        // then at most the snapping move outside the exact triangle, and
        // the planes extrapolate that far. A triangle that snapping
        // flattens to under half its area (a far sliver) would make that
        // extrapolation steep: it keeps the snapped planes.
        let exact_area = (fx[1] - fx[0]) * (fy[2] - fy[0]) - (fy[1] - fy[0]) * (fx[2] - fx[0]);
        let snapped_area = area2 as f64 / (unit * unit) as f64;
        // Without varyings nothing reads these planes' values (1/w only
        // divides varyings), so the snapped ones serve.
        let exact_lam = (N > 0 && exact_area >= snapped_area / 2.0).then(|| {
            core::array::from_fn(|i| {
                let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                let (dx, dy) = (fx[k] - fx[j], fy[k] - fy[j]);
                bary((-dy, dx, dy * fx[j] - dx * fy[j]), exact_area, 1.0)
            })
        });
        let vary = exact_lam.as_ref().unwrap_or(&lam);
        // Without varyings nothing reads 1/w either, nor the vertices in
        // pixels (the varyings' derivative bounds).
        let inv_w_plane = if N == 0 { [0.0; 3] } else { plane(vary, inv_w) };
        // Affine interpolation reads the varyings' planes, every other
        // mode the planes of varying/w: only one set is needed.
        let u_plane = core::array::from_fn(|k| {
            if affine {
                [0.0; 3]
            } else {
                plane(vary, core::array::from_fn(|i| inv_w[i] * var[i][k] as f64))
            }
        });
        let a_plane = core::array::from_fn(|k| {
            if affine {
                plane(vary, core::array::from_fn(|i| var[i][k] as f64))
            } else {
                [0.0; 3]
            }
        });
        let z_plane = plane(&lam, z);
        // 1/unit is a power of two: multiplying by it divides exactly.
        let per_unit = 1.0 / unit as f64;
        let vertex_px: [(f64, f64); 3] = if N == 0 {
            [(0.0, 0.0); 3]
        } else {
            core::array::from_fn(|i| (x[i] as f64 * per_unit - 0.5, y[i] as f64 * per_unit - 0.5))
        };
        Planes {
            inv_w_plane,
            u_plane,
            a_plane,
            z_plane,
            vertex_px,
        }
    }
}

/// `Interpolation::Auto`'s choice for a triangle: affine where the
/// affine error bound (from the 1/w ratio across the triangle and the
/// widest varying range) is within its budget; other modes as they are.
fn resolve_interpolation<const N: usize>(mode: Interpolation, inv_w: &[f64; 3], var: &[[f32; N]; 3]) -> Interpolation {
    let Interpolation::Auto { max_error } = mode else {
        return mode;
    };
    let (lo, hi) = (
        inv_w.iter().cloned().fold(f64::MAX, f64::min),
        inv_w.iter().cloned().fold(f64::MIN, f64::max),
    );
    let r = (hi / lo) as f32;
    let q = crate::float::sqrt(r);
    let range = (0..N).map(|k| {
        let v = [var[0][k], var[1][k], var[2][k]];
        v.iter().cloned().fold(f32::MIN, f32::max) - v.iter().cloned().fold(f32::MAX, f32::min)
    });
    let worst = range.fold(0f32, f32::max) * (q - 1.0) / (q + 1.0);
    if lo > 0.0 && worst <= max_error {
        Interpolation::Affine
    } else {
        Interpolation::Perspective
    }
}

/// A value a set-up works out on first use. Threads drawing bands share
/// one set-up, so with the `parallel` feature it is a lock (whose read,
/// once set, is one load).
#[cfg(feature = "parallel")]
type Lazy<T> = std::sync::OnceLock<T>;
#[cfg(not(feature = "parallel"))]
type Lazy<T> = core::cell::OnceCell<T>;

/// A triangle ready for traversal.
#[derive(Clone, Debug)]
pub(crate) struct Setup<const N: usize> {
    /// Coverage: the edge functions and the pixel box.
    pub(super) edges: Edges,
    pub(super) depth_offset: f64,
    pub(crate) front_facing: bool,
    /// The interpolation this triangle uses (`Auto` resolved).
    pub(crate) interp: Interpolation,
    /// `Interpolation::Auto`'s budget, for the per-piece decision of
    /// [`super::SpanIn::varying`].
    pub(super) auto_error: Option<f32>,
    pub(crate) depth_slope: [f32; 2],
    /// Twice the signed area in snapped units, before re-orientation.
    pub(crate) signed_area2: i64,
    /// Vertices in pixel-index coordinates (the planes' frame).
    pub(super) vertex_px: [(f64, f64); 3],
    /// See [`FragmentIn::triangle_id`].
    id: u32,
    /// Cached [`FragmentIn::derivative_bounds`].
    bounds: Lazy<[[f32; 2]; N]>,
    /// The row-independent parts of [`Setup::row_footprint`], for the
    /// varyings and scale first asked about (a shader asks about one pair
    /// every span).
    pub(super) footprint: Lazy<FootprintPlanes>,
    /// Screen-space planes `p(x, y) = p[0]·x + p[1]·y + p[2]` (pixel
    /// indices; centres included) of: 1/w, each varying/w, each varying,
    /// and window depth. Interpolation is then one multiply-add per term.
    pub(super) inv_w_plane: [f64; 3],
    pub(super) u_plane: [[f64; 3]; N],
    pub(super) a_plane: [[f64; 3]; N],
    pub(super) z_plane: [f64; 3],
    /// The x and y slopes of `u_plane` and `inv_w_plane` in f32 (for
    /// [`Setup::persp_d`]).
    grad_f32: [[f32; 2]; N],
    inv_w_grad_f32: [f32; 2],
}

impl<const N: usize> Setup<N> {
    /// Sets up a clipped triangle; `None` for a degenerate one (zero area
    /// after snapping).
    pub(crate) fn new(t: &[Vertex<N>; 3], rs: &RasterState, depth_res: f64, ids: &mut TriangleIds) -> Option<Self> {
        match Self::build(t, rs, depth_res, ids, None) {
            Built::Ready(s) => Some(s),
            _ => None,
        }
    }

    /// [`Setup::new`]; with `within`, a triangle that [`RasterState::cull`]
    /// discards or that covers no pixel centre inside `within` stops
    /// before its interpolation planes, which cost most of a set-up (in a
    /// dense mesh many triangles fall between pixel centres).
    pub(crate) fn build(
        t: &[Vertex<N>; 3],
        rs: &RasterState,
        depth_res: f64,
        ids: &mut TriangleIds,
        within: Option<Rect>,
    ) -> Built<N> {
        let s = rs.subpixel_bits.min(8);
        let unit = 1i64 << (s + 1);
        let Some(mut win) = Window::of(t, rs, s) else {
            return Built::Degenerate;
        };
        let area = |x: &[i64; 3], y: &[i64; 3]| (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
        let mut area2 = area(&win.x, &win.y);
        if area2 == 0 {
            return Built::Degenerate;
        }
        // In these y-down coordinates a triangle the viewer sees as
        // counter-clockwise has negative area.
        let signed_area2 = area2;
        let front_facing = (area2 < 0) == rs.front_ccw;
        let mut var = [t[0].varyings, t[1].varyings, t[2].varyings];
        if area2 < 0 {
            win.swap_last_two();
            var.swap(1, 2);
            area2 = -area2;
        }
        let edges = Edges::new(&win.x, &win.y, s);
        let Edges { a, b, .. } = edges;
        let interp = || resolve_interpolation(rs.interpolation, &win.inv_w, &var);
        if let Some(bounds) = within {
            if rs.cull.discards(front_facing) {
                return Built::Culled;
            }
            // A box of pixel centres with none inside the bounds. (A
            // triangle can cover none even so; finding that out would
            // cost a walk of its rows, which every covering triangle
            // would pay too.)
            if edges.box_within(bounds).is_none() {
                return Built::Empty { interp: interp() };
            }
        }
        let inv = unit as f64 / area2 as f64;
        let dzdx = (0..3).map(|i| a[i] as f64 * inv * win.z[i]).sum::<f64>();
        let dzdy = (0..3).map(|i| b[i] as f64 * inv * win.z[i]).sum::<f64>();
        let (factor, units) = rs.polygon_offset;
        let depth_offset = factor as f64 * dzdx.abs().max(dzdy.abs()) + units as f64 * depth_res;
        let interp = interp();
        let Planes {
            inv_w_plane,
            u_plane,
            a_plane,
            z_plane,
            vertex_px,
        } = Planes::new(&edges, area2, &win, &var, interp == Interpolation::Affine);
        Built::Ready(Setup {
            id: ids.take(),
            vertex_px,
            bounds: Lazy::new(),
            footprint: Lazy::new(),
            signed_area2,
            inv_w_plane,
            grad_f32: core::array::from_fn(|k| [u_plane[k][0] as f32, u_plane[k][1] as f32]),
            inv_w_grad_f32: [inv_w_plane[0] as f32, inv_w_plane[1] as f32],
            u_plane,
            a_plane,
            z_plane,
            edges,
            depth_offset,
            front_facing,
            auto_error: match rs.interpolation {
                Interpolation::Auto { max_error } => Some(max_error),
                _ => None,
            },
            interp,
            depth_slope: [dzdx as f32, dzdy as f32],
        })
    }

    #[inline]
    fn edges_at(&self, px: i64, py: i64) -> [i64; 3] {
        let (cx, cy) = (
            px * self.edges.unit + self.edges.half,
            py * self.edges.unit + self.edges.half,
        );
        core::array::from_fn(|i| self.edges.a[i] * cx + self.edges.b[i] * cy + self.edges.c[i])
    }

    /// Calls `f(y, x0, x1, masks)` for each run of pixels with at least one
    /// covered sample (a row can hold several), `masks[i]` the coverage of
    /// pixel `x0 + i`
    /// (bit s = sample s at `offsets[s]`, in units from the pixel centre).
    pub(crate) fn for_each_span_ms<E>(
        &self,
        bounds: Rect,
        offsets: &[(i64, i64)],
        masks: &mut alloc::vec::Vec<u16>,
        mut f: impl FnMut(u32, u32, u32, &[u16]) -> Result<(), E>,
    ) -> Result<(), E> {
        // A sample can be up to half a pixel from the centre: widen the box.
        let bx0 = (self.edges.px0 - 1).max(bounds.x as i64);
        let bx1 = (self.edges.px1 + 1).min(bounds.right() - 1);
        let by0 = (self.edges.py0 - 1).max(bounds.y as i64);
        let by1 = (self.edges.py1 + 1).min(bounds.bottom() - 1);
        if bx0 > bx1 || by0 > by1 {
            return Ok(());
        }
        for py in by0..=by1 {
            // Each sample's covered pixels form one run of the row, but
            // runs of samples at different heights need not touch (a thin
            // sliver crosses the row at a slant): `f` gets every run of
            // covered pixels, left to right.
            masks.clear();
            let mut start: Option<i64> = None;
            for px in bx0..=bx1 {
                let e = self.edges_at(px, py);
                let mut m = 0u16;
                for (k, &(ox, oy)) in offsets.iter().enumerate() {
                    let inside =
                        (0..3).all(|i| e[i] + self.edges.a[i] * ox + self.edges.b[i] * oy + self.edges.bias[i] >= 0);
                    m |= (inside as u16) << k;
                }
                if m != 0 {
                    start.get_or_insert(px);
                    masks.push(m);
                } else if let Some(s) = start.take() {
                    f(py as u32, s as u32, s as u32 + masks.len() as u32, masks)?;
                    masks.clear();
                }
            }
            if let Some(s) = start {
                f(py as u32, s as u32, s as u32 + masks.len() as u32, masks)?;
            }
        }
        Ok(())
    }

    /// Sample offsets from the pixel centre in units, for positions in
    /// pixel units from the top-left corner (snapped to the unit grid).
    pub(crate) fn sample_offsets(&self, pos: &[(f32, f32)]) -> alloc::vec::Vec<(i64, i64)> {
        let u = self.edges.unit as f32;
        pos.iter()
            .map(|&(x, y)| {
                (
                    crate::float::floorf((x - 0.5) * u + 0.5) as i64,
                    crate::float::floorf((y - 0.5) * u + 0.5) as i64,
                )
            })
            .collect()
    }

    #[cfg(feature = "parallel")]
    /// The pixel box of the triangle, `[x0, y0, x1, y1]` inclusive: the
    /// pixels whose centres it may cover.
    pub(crate) fn pixel_box(&self) -> [i64; 4] {
        [self.edges.px0, self.edges.py0, self.edges.px1, self.edges.py1]
    }

    /// Calls `f(y, x0, x1)` for each row's run of covered pixels inside
    /// `bounds`, top to bottom (a convex triangle covers one run per row).
    pub(crate) fn for_each_span<E>(
        &self,
        bounds: Rect,
        mut f: impl FnMut(u32, u32, u32) -> Result<(), E>,
    ) -> Result<(), E> {
        let Some((bx0, bx1, by0, by1)) = self.edges.box_within(bounds) else {
            return Ok(());
        };
        let Some((mut walk, (by0, by1))) = EdgeWalk::new(&self.edges, (by0, by1), bx0) else {
            return Ok(());
        };
        for py in by0..=by1 {
            if let Some((s, t)) = walk.next_row(bx0, bx1) {
                f(py as u32, s as u32, t as u32 + 1)?;
            }
        }
        Ok(())
    }

    /// The covered pixels `lo..=hi` of row `py` within `[bx0, bx1]`, solved
    /// from the edge functions: pixel `px` is inside edge `i` when
    /// `a·(px·unit + half) + K ≥ 0`, `K = b·cy + c + bias`, which bounds
    /// `px` from below (a > 0) or above (a < 0), exactly, in integers.
    ///
    /// Magnitudes (module docs): every term is below 2^60, so `k` and the
    /// quotients fit an i64. [`EdgeWalk`] gives the same extents a row
    /// at a time; this is the reference its tests hold it to.
    #[cfg(test)]
    fn row_extent(&self, py: i64, bx0: i64, bx1: i64) -> Option<(i64, i64)> {
        let cy = py * self.edges.unit + self.edges.half;
        let (mut lo, mut hi) = (bx0, bx1);
        for i in 0..3 {
            let a = self.edges.a[i];
            let k = self.edges.b[i] * cy + self.edges.c[i] + self.edges.bias[i] + a * self.edges.half;
            // a·unit·px + k ≥ 0.
            let d = a * self.edges.unit;
            if d > 0 {
                lo = lo.max((-k).div_euclid(d) + i64::from((-k).rem_euclid(d) != 0));
            } else if d < 0 {
                hi = hi.min(k.div_euclid(-d));
            } else if k < 0 {
                return None;
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    #[inline(always)]
    pub(super) fn eval(p: &[f64; 3], x: f64, y: f64) -> f64 {
        p[0] * x + p[1] * y + p[2]
    }

    #[inline]
    fn perspective_at(&self, x: f64, y: f64) -> [f32; N] {
        let r = self.inv_v(x, y);
        core::array::from_fn(|k| (self.persp_a(k, x, y, r)) as f32)
    }

    /// `w` at a pixel: the reciprocal of the interpolated `1/w`.
    #[inline(always)]
    pub(super) fn inv_v(&self, x: f64, y: f64) -> f64 {
        1.0 / Self::eval(&self.inv_w_plane, x, y)
    }

    /// Varying `k` at a pixel, perspective-correct, given `r = inv_v`.
    #[inline(always)]
    pub(super) fn persp_a(&self, k: usize, x: f64, y: f64, r: f64) -> f64 {
        Self::eval(&self.u_plane[k], x, y) * r
    }

    /// `∂a/∂axis` of varying `k` (value `a`) at a pixel with `r = inv_v`:
    /// a = u/v, so ∂a = (∂u − a·∂v)/v. In f32: derivatives only feed LODs
    /// and footprints, where f32's 2^−24 is far inside the tolerance,
    /// and f32 runs twice the lanes of f64.
    #[inline(always)]
    pub(super) fn persp_d(&self, k: usize, axis: usize, a: f32, r: f32) -> f32 {
        (self.grad_f32[k][axis] - a * self.inv_w_grad_f32[axis]) * r
    }

    /// Window depth at a pixel, polygon offset included.
    #[inline(always)]
    pub(super) fn depth_at(&self, x: f64, y: f64) -> f32 {
        (Self::eval(&self.z_plane, x, y) + self.depth_offset) as f32
    }

    /// [`Setup::depth_at`] of pixels `x0 + i` of row `y`, the same
    /// operations in the same order, in a loop that vectorises (`x0 + i`
    /// fits in an i32: targets are at most `MAX_VIEWPORT` wide).
    pub(super) fn depth_row(&self, y: f64, x0: u32, out: &mut [f32]) {
        super::simd::depth_row(self, y, x0, out)
    }

    #[inline(always)]
    pub(super) fn depth_row_any(&self, y: f64, x0: u32, out: &mut [f32]) {
        let [a, b, c] = self.z_plane;
        let (by, off) = (b * y, self.depth_offset);
        for (i, o) in out.iter_mut().enumerate() {
            let x = (x0 as i32).wrapping_add(i as i32) as f64;
            *o = ((a * x + by) + c + off) as f32;
        }
    }

    /// The fragment at pixel `(x, y)` of the run `[x0, x1)`.
    #[inline]
    pub(crate) fn fragment(&self, x: u32, y: u32, x0: u32, x1: u32) -> FragmentIn<'_, N> {
        let (fx, fy) = (x as f64, y as f64);
        let depth = self.depth_at(fx, fy);
        let varyings = match self.interp {
            Interpolation::Perspective | Interpolation::Auto { .. } => self.perspective_at(fx, fy),
            Interpolation::Affine => core::array::from_fn(|k| Self::eval(&self.a_plane[k], fx, fy) as f32),
            Interpolation::PerspectiveEvery(n) => {
                let n = n.max(1) as i64;
                let k = (x as i64 - x0 as i64) / n;
                let xa = x0 as i64 + k * n;
                let xb = (xa + n).min(x1 as i64 - 1);
                if xb <= xa {
                    self.perspective_at(xa as f64, fy)
                } else {
                    let (va, vb) = (self.perspective_at(xa as f64, fy), self.perspective_at(xb as f64, fy));
                    let t = (x as i64 - xa) as f32 / (xb - xa) as f32;
                    core::array::from_fn(|i| va[i] + (vb[i] - va[i]) * t)
                }
            }
        };
        FragmentIn {
            x,
            y,
            varyings,
            depth,
            front_facing: self.front_facing,
            setup: self,
        }
    }

    fn compute_bounds(&self) -> [[f32; 2]; N] {
        let v = &self.inv_w_plane;
        let vmin = self
            .vertex_px
            .iter()
            .map(|&(x, y)| Self::eval(v, x, y))
            .fold(f64::MAX, f64::min);
        core::array::from_fn(|k| {
            if self.interp == Interpolation::Affine {
                return [self.a_plane[k][0].abs() as f32, self.a_plane[k][1].abs() as f32];
            }
            let u = &self.u_plane[k];
            // L_x = (U0·V1 − U1·V0)·y + (U0·V2 − U2·V0); L_y likewise in x.
            let lx = |_x: f64, y: f64| ((u[0] * v[1] - u[1] * v[0]) * y + (u[0] * v[2] - u[2] * v[0])).abs();
            let ly = |x: f64, _y: f64| ((u[1] * v[0] - u[0] * v[1]) * x + (u[1] * v[2] - u[2] * v[1])).abs();
            let (mx, my) = self
                .vertex_px
                .iter()
                .fold((0f64, 0f64), |(a, b), &(x, y)| (a.max(lx(x, y)), b.max(ly(x, y))));
            if vmin <= 0.0 {
                return [f32::INFINITY; 2];
            }
            [(mx / (vmin * vmin)) as f32, (my / (vmin * vmin)) as f32]
        })
    }

    fn derivatives(&self, x: u32, y: u32) -> ([f32; N], [f32; N]) {
        let (fx, fy) = (x as f64, y as f64);
        match self.interp {
            Interpolation::Affine => (
                core::array::from_fn(|k| self.a_plane[k][0] as f32),
                core::array::from_fn(|k| self.a_plane[k][1] as f32),
            ),
            _ => {
                let r = self.inv_v(fx, fy);
                let d = |axis: usize| -> [f32; N] {
                    core::array::from_fn(|k| self.persp_d(k, axis, self.persp_a(k, fx, fy, r) as f32, r as f32))
                };
                (d(0), d(1))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `floor_small` is the floor, checked against the conversion it
    /// replaced (truncation corrected by one comparison), at ties, at
    /// their neighbours one ulp away, at integers and at random values
    /// up to the bound, of both signs.
    #[test]
    fn floor_small_is_the_floor() {
        let reference = |t: f64| {
            let i = t as i64;
            i - i64::from(i as f64 > t)
        };
        let mut next = crate::test_rng::xorshift(0x5eed_f100_0000_0001);
        let mut checked = 0;
        for _ in 0..200_000 {
            let r = next();
            let scale = [1.0, 1e3, (1u64 << 29) as f64, (1u64 << 50) as f64][(r % 4) as usize];
            let base = (next() % 2_000_001) as f64 / 1e6 - 1.0;
            let t = base * scale;
            for t in [t, t.floor(), t.floor() + 0.5, t.floor() - 0.5] {
                for t in [
                    t,
                    f64::from_bits(t.to_bits().wrapping_add(1)),
                    f64::from_bits(t.to_bits().wrapping_sub(1)),
                ] {
                    if t.abs() < (1u64 << 51) as f64 {
                        assert_eq!(floor_small(t), reference(t), "{t:e}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 2_000_000);
        for t in [0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 1e-300, -1e-300] {
            assert_eq!(floor_small(t), reference(t), "{t:e}");
        }
    }

    /// The row walk gives [`Setup::row_extent`]'s run on every row of
    /// random triangles: tiny and huge, slivers, horizontal and vertical
    /// edges (coordinates on a coarse grid make them common), both
    /// windings, every sub-pixel precision.
    #[test]
    fn edge_walk_is_row_extent_on_every_row() {
        let mut next = crate::test_rng::xorshift(0x243f_6a88_85a3_08d3);
        let mut ids = TriangleIds::new();
        let (mut rows, mut runs) = (0u64, 0u64);
        for case in 0..20_000 {
            let mut rs = RasterState::new(256, 256);
            rs.subpixel_bits = (next() % 9) as u32;
            // Scales from a pixel to far past the target, on grids from
            // 1/8 pixel to none.
            let scale = [0.02f32, 0.1, 1.0, 8.0][case % 4];
            let grid = [0.0f32, 8.0, 64.0][(case / 4) % 3];
            let (cx, cy) = (
                (next() % 1000) as f32 / 500.0 - 1.0,
                (next() % 1000) as f32 / 500.0 - 1.0,
            );
            let mut coord = |c: f32| {
                let v = c + ((next() % 2001) as f32 / 1000.0 - 1.0) * scale;
                if grid > 0.0 {
                    (v * grid).round() / grid
                } else {
                    v
                }
            };
            let t: [Vertex<0>; 3] = core::array::from_fn(|_| Vertex::new([coord(cx), coord(cy), 0.0, 1.0], []));
            let Some(s) = Setup::new(&t, &rs, 1.0 / 65536.0, &mut ids) else {
                continue;
            };
            let (bx0, bx1) = (s.edges.px0.max(-3), s.edges.px1.min(300));
            let (by0, by1) = (s.edges.py0.max(-3), s.edges.py1.min(300));
            if bx0 > bx1 || by0 > by1 {
                continue;
            }
            let walk = EdgeWalk::new(&s.edges, (by0, by1), bx0);
            let (y0, y1) = walk.as_ref().map_or((by1 + 1, by1), |w| w.1);
            let mut walk = walk.map(|w| w.0);
            for py in by0..=by1 {
                let want = s.row_extent(py, bx0, bx1);
                let got = if (y0..=y1).contains(&py) {
                    walk.as_mut().and_then(|w| w.next_row(bx0, bx1))
                } else {
                    None
                };
                assert_eq!(got, want, "case {case} row {py}");
                rows += 1;
                runs += u64::from(want.is_some());
            }
        }
        // The cases reach many rows, most of them covered.
        assert!(rows > 200_000 && runs > rows / 2, "{rows} rows, {runs} runs");
    }
}
