//! Shading a span at a time: the interface a shader implements to see a
//! run of up to [`CHUNK`] pixels of one row at once, so that it can
//! interpolate and sample in loops the compiler vectorizes instead of
//! one call per fragment.
//!
//! A per-fragment closure is one such shader ([`PerFragment`]); the
//! values a [`SpanIn`] hands out are bit-for-bit the ones the same pixel's
//! [`FragmentIn`] carries (tests/suite/span.rs checks it).

use core::cell::{Cell, Ref, RefCell};

use super::auto::LodLine;
use super::setup::Setup;
use super::{FragmentIn, Interpolation};

/// The most pixels a [`SpanIn`] covers; longer runs come in pieces.
pub const CHUNK: usize = 128;

/// A piece of one row's run of covered pixels, as a [`SpanShader`] sees
/// it: pixels `x .. x + len()` of row `y`.
pub struct SpanIn<'a, const N: usize> {
    setup: &'a Setup<N>,
    /// Row.
    pub y: u32,
    /// First pixel of the piece.
    pub x: u32,
    len: usize,
    /// The whole run this piece belongs to (`PerspectiveEvery` anchors
    /// its exact pixels on it).
    run: (u32, u32),
    /// `w` (the reciprocal of the interpolated 1/w) per pixel, computed
    /// once for all the varyings that ask.
    w: &'a WCache,
}

impl<const N: usize> core::fmt::Debug for SpanIn<'_, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SpanIn")
            .field("y", &self.y)
            .field("x", &self.x)
            .field("len", &self.len)
            .field("run", &self.run)
            .finish_non_exhaustive()
    }
}

/// The per-pixel `w` of a piece, in storage that outlives the pieces (so
/// that it is not zeroed for each).
pub(super) struct WCache {
    ready: Cell<bool>,
    w: RefCell<[f64; CHUNK]>,
}

impl WCache {
    pub(super) fn new() -> Self {
        WCache {
            ready: Cell::new(false),
            w: RefCell::new([0.0; CHUNK]),
        }
    }
}

impl<'a, const N: usize> SpanIn<'a, N> {
    pub(super) fn new(setup: &'a Setup<N>, y: u32, x: u32, len: usize, run: (u32, u32), w: &'a WCache) -> Self {
        w.ready.set(false);
        SpanIn {
            setup,
            y,
            x,
            len: len.min(CHUNK),
            run,
            w,
        }
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True for a piece without pixels (never handed to a shader).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether the triangle faces the viewer.
    pub fn front_facing(&self) -> bool {
        self.setup.front_facing
    }

    /// See [`FragmentIn::triangle_id`].
    pub fn triangle_id(&self) -> u32 {
        self.setup.id()
    }

    /// See [`FragmentIn::derivative_bounds`].
    pub fn derivative_bounds(&self) -> &'a [[f32; 2]; N] {
        self.setup.derivative_bounds()
    }

    /// Pixel `i` of the piece as a fragment (the general, per-pixel view).
    pub fn fragment(&self, i: usize) -> FragmentIn<'a, N> {
        self.setup.fragment(self.x + i as u32, self.y, self.run.0, self.run.1)
    }

    #[inline(always)]
    fn perspective(&self) -> bool {
        matches!(
            self.setup.interp,
            Interpolation::Perspective | Interpolation::Auto { .. }
        )
    }

    #[inline(always)]
    fn w(&self) -> Ref<'_, [f64; CHUNK]> {
        if !self.w.ready.get() {
            let (s, fy) = (self.setup, self.y as f64);
            let mut w = self.w.w.borrow_mut();
            if s.inv_w_plane[0] == 0.0 {
                // A row of constant depth (a floor's, seen without roll):
                // 0·x adds nothing, so every pixel's w has the same bits,
                // and one division serves the row.
                w[..self.len].fill(s.inv_v(px(self.x, 0), fy));
            } else {
                for (i, w) in w[..self.len].iter_mut().enumerate() {
                    *w = s.inv_v(px(self.x, i), fy);
                }
            }
            self.w.ready.set(true);
        }
        self.w.w.borrow()
    }

    /// Varying `k` at each pixel into `out[..len()]` (zeros for `k ≥ N`).
    #[inline(always)]
    pub fn varying(&self, k: usize, out: &mut [f32]) {
        let (s, fy, n) = (self.setup, self.y as f64, self.len.min(out.len()));
        let out = &mut out[..n];
        if k >= N {
            out.fill(0.0);
            return;
        }
        let x0 = self.x as usize;
        match s.interp {
            _ if self.perspective() => {
                if s.auto_error.is_some_and(|e| self.affine_within(k, e, out)) {
                    return;
                }
                let w = self.w();
                for (i, o) in out.iter_mut().enumerate() {
                    *o = s.persp_a(k, px(x0 as u32, i), fy, w[i]) as f32;
                }
            }
            Interpolation::Affine => {
                let p = &s.a_plane[k];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = Setup::<N>::eval(p, px(x0 as u32, i), fy) as f32;
                }
            }
            Interpolation::PerspectiveEvery(step) => self.every(k, step, out),
            _ => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = self.fragment(i).varyings[k];
                }
            }
        }
    }

    /// [`Interpolation::PerspectiveEvery`] for varying `k`: exact at every
    /// `step`-th pixel of the run, from its first, and linear between two
    /// anchors, the last anchor the run's last pixel; the operations of
    /// [`Setup::fragment`] in its order (the same bits), with each anchor's
    /// division done once for its segment instead of once a pixel.
    fn every(&self, k: usize, step: u32, out: &mut [f32]) {
        let (s, fy) = (self.setup, self.y as f64);
        let (run0, last) = (i64::from(self.run.0), i64::from(self.run.1) - 1);
        let (step, x0) = (i64::from(step.max(1)), i64::from(self.x));
        let exact = |x: i64| {
            let fx = x as f64;
            s.persp_a(k, fx, fy, s.inv_v(fx, fy)) as f32
        };
        let mut i = 0;
        while i < out.len() {
            let xa = run0 + (x0 + i as i64 - run0) / step * step;
            let xb = (xa + step).min(last);
            let end = ((xa + step - x0) as usize).min(out.len());
            if xb <= xa {
                out[i..end].fill(exact(xa));
            } else {
                let (va, vb, d) = (exact(xa), exact(xb), (xb - xa) as f32);
                for (j, o) in out[i..end].iter_mut().enumerate() {
                    let t = (x0 + (i + j) as i64 - xa) as f32 / d;
                    *o = va + (vb - va) * t;
                }
            }
            i = end;
        }
    }

    /// [`Interpolation::Auto`] per piece: if interpolating varying `k`
    /// linearly between its exact values at the piece's ends is provably
    /// within `max_error` of perspective-correct, writes that and returns
    /// true. Between depths w and r·w the chord is off by at most
    /// (√r − 1)/(√r + 1) of the ends' difference (tests/suite/failure_regimes.rs);
    /// along a row of constant depth, r = 1 and the chord is exact.
    #[inline(always)]
    fn affine_within(&self, k: usize, max_error: f32, out: &mut [f32]) -> bool {
        let (s, fy, n) = (self.setup, self.y as f64, self.len.min(out.len()));
        if n < 2 {
            return false;
        }
        let (xa, xb) = (self.x as f64, (self.x as usize + n - 1) as f64);
        let (va, vb) = (1.0 / s.inv_v(xa, fy), 1.0 / s.inv_v(xb, fy));
        if !(va > 0.0 && vb > 0.0) {
            return false;
        }
        let q = crate::float::sqrt((va.max(vb) / va.min(vb)) as f32);
        let (a, b) = (s.persp_a(k, xa, fy, 1.0 / va), s.persp_a(k, xb, fy, 1.0 / vb));
        let bound = ((b - a).abs() as f32) * (q - 1.0) / (q + 1.0);
        // Not within (NaN included): exact.
        if !matches!(
            bound.partial_cmp(&max_error),
            Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
        ) {
            return false;
        }
        let step = (b - a) / (n - 1) as f64;
        for (i, o) in out[..n].iter_mut().enumerate() {
            *o = (a + step * i as f64) as f32;
        }
        true
    }

    /// Varyings `k0` and `k1` at each pixel into `out0` and `out1`: the
    /// values [`SpanIn::varying`] gives each, bit for bit (the lanes from
    /// `len()` up to the next multiple of four may be overwritten too).
    /// Perspective-correct ones in one pass, four pixels a step: a small
    /// triangle's span is about six pixels, which a loop the compiler
    /// vectorizes takes one at a time in its remainder.
    ///
    /// ```
    /// use rasterops::raster::{SpanIn, CHUNK};
    /// fn uv(span: &SpanIn<'_, 2>) -> ([f32; CHUNK], [f32; CHUNK]) {
    ///     let (mut u, mut v) = ([0.0; CHUNK], [0.0; CHUNK]);
    ///     span.varying_pair([0, 1], &mut u, &mut v);
    ///     (u, v)
    /// }
    /// ```
    #[inline(always)]
    pub fn varying_pair(&self, [k0, k1]: [usize; 2], out0: &mut [f32; CHUNK], out1: &mut [f32; CHUNK]) {
        let s = self.setup;
        if !(self.plain_perspective() && k0 < N && k1 < N) {
            self.varying(k0, out0);
            return self.varying(k1, out1);
        }
        let (fy, n) = (self.y as f64, self.len);
        // `Setup::eval`'s sums, (p0·x + p1·y) + p2, in that order (the
        // same bits), with p1·y taken once; the planes copied out so that
        // the loop keeps them in registers.
        let (pw, pa, pb) = (s.inv_w_plane, s.u_plane[k0], s.u_plane[k1]);
        let (yw, ya, yb) = (pw[1] * fy, pa[1] * fy, pb[1] * fy);
        let groups = n.div_ceil(4).min(CHUNK / 4);
        // Pixel coordinates four at a time, stepped exactly (integers).
        let x0: [f64; 4] = core::array::from_fn(|l| px(self.x, l));
        // (A function, not a closure: a closure may be compiled apart,
        // without the caller's AVX2.)
        #[inline(always)]
        fn along(p: [f64; 3], py: f64, x: [f64; 4], r: [f64; 4], out: &mut [f32]) {
            for l in 0..4 {
                out[l] = ((p[0] * x[l] + py + p[2]) * r[l]) as f32;
            }
        }

        let mut x = x0;
        if pw[0] == 0.0 {
            // A row of constant depth: one division serves it (see `w`).
            let r = [s.inv_v(x0[0], fy); 4];
            for g in 0..groups {
                along(pa, ya, x, r, &mut out0[4 * g..4 * g + 4]);
                along(pb, yb, x, r, &mut out1[4 * g..4 * g + 4]);
                x = [x[0] + 4.0, x[1] + 4.0, x[2] + 4.0, x[3] + 4.0];
            }
        } else {
            for g in 0..groups {
                let r = [
                    1.0 / (pw[0] * x[0] + yw + pw[2]),
                    1.0 / (pw[0] * x[1] + yw + pw[2]),
                    1.0 / (pw[0] * x[2] + yw + pw[2]),
                    1.0 / (pw[0] * x[3] + yw + pw[2]),
                ];
                along(pa, ya, x, r, &mut out0[4 * g..4 * g + 4]);
                along(pb, yb, x, r, &mut out1[4 * g..4 * g + 4]);
                x = [x[0] + 4.0, x[1] + 4.0, x[2] + 4.0, x[3] + 4.0];
            }
        }
    }

    /// Varyings `k0`, `k1` at each pixel (as [`SpanIn::varying_pair`])
    /// into `out[0]`, `out[1]`, and the derivatives of each pixel's 2×2 quad,
    /// those at its top-left pixel (`x & !1`, `y & !1`), as
    /// [`FragmentIn::quad_derivatives`] gives them (the same bits), into
    /// `d = [∂k0/∂x, ∂k1/∂x, ∂k0/∂y, ∂k1/∂y]`: one evaluation serves a
    /// quad's two pixels of the row, and on an even row the quad's corner
    /// is a pixel of the span, whose 1/w it already has.
    #[inline(always)]
    pub fn varying_pair_with_quad_derivatives(
        &self,
        [k0, k1]: [usize; 2],
        [o0, o1]: [&mut [f32; CHUNK]; 2],
        d: [&mut [f32]; 4],
    ) {
        let s = self.setup;
        let [d0x, d1x, d0y, d1y] = d;
        let n = [&*d0x, &*d1x, &*d0y, &*d1y]
            .iter()
            .fold(self.len, |n, d| n.min(d.len()));
        self.varying_pair([k0, k1], o0, o1);
        if k0 >= N || k1 >= N || s.interp == Interpolation::Affine {
            for (k, dx, dy) in [(k0, &mut *d0x, &mut *d0y), (k1, &mut *d1x, &mut *d1y)] {
                let g = if k < N { s.a_plane[k] } else { [0.0; 3] };
                dx[..n].fill(g[0] as f32);
                dy[..n].fill(g[1] as f32);
            }
            return;
        }
        // Working arrays as short as the span allows: zeroing chunk-sized
        // ones cost a short span (the tunnel's) a memset each.
        let quads = (n + (self.x & 1) as usize).div_ceil(2);
        if quads <= 16 {
            self.quads_into::<16, 32>([k0, k1], n, [d0x, d1x, d0y, d1y]);
        } else {
            self.quads_into::<{ CHUNK / 2 + 1 }, { CHUNK + 2 }>([k0, k1], n, [d0x, d1x, d0y, d1y]);
        }
    }

    /// The quads' derivatives of [`SpanIn::varying_pair_with_quad_derivatives`]
    /// into its `d`, for a span of `n` pixels over at most `Q` quads, `P`
    /// = 2`Q`.
    #[inline(always)]
    fn quads_into<const Q: usize, const P: usize>(&self, [k0, k1]: [usize; 2], n: usize, d: [&mut [f32]; 4]) {
        let s = self.setup;
        // Each quad's derivatives once (a loop over quads that
        // vectorises), then each pixel takes its quad's.
        let fy = f64::from(self.y & !1);
        let (x0, odd) = (self.x & !1, (self.x & 1) as usize);
        let quads = (n + odd).div_ceil(2).min(Q);
        let mut q = [[0f32; Q]; 4];
        // Indexed, not zipped: the zip of four arrays measured 9 % more
        // instructions on the floor (callgrind).
        #[allow(clippy::needless_range_loop)]
        for j in 0..quads {
            // `Setup::derivatives` at the quad's corner, in its order.
            let fx = f64::from(x0 + 2 * j as u32);
            let r = s.inv_v(fx, fy);
            let (a0, a1) = (s.persp_a(k0, fx, fy, r) as f32, s.persp_a(k1, fx, fy, r) as f32);
            let rf = r as f32;
            q[0][j] = s.persp_d(k0, 0, a0, rf);
            q[1][j] = s.persp_d(k1, 0, a1, rf);
            q[2][j] = s.persp_d(k0, 1, a0, rf);
            q[3][j] = s.persp_d(k1, 1, a1, rf);
        }
        // Each quad's value twice (an interleaving store that vectorises),
        // from the pixel before the span where it starts at an odd x.
        let mut pairs = [0f32; P];
        for (d, q) in d.into_iter().zip(&q) {
            for (pair, &v) in pairs.chunks_exact_mut(2).zip(&q[..quads]) {
                pair[0] = v;
                pair[1] = v;
            }
            let m = n.min(2 * quads - odd);
            d[..m].copy_from_slice(&pairs[odd..odd + m]);
        }
    }

    /// Under affine interpolation, the derivatives of varyings `k0`, `k1`
    /// that every pixel of the triangle has, `[∂k0/∂x, ∂k1/∂x, ∂k0/∂y,
    /// ∂k1/∂y]` (what [`SpanIn::varying_with_derivatives`] writes at
    /// each); `None` under any other interpolation or for a varying `≥ N`.
    pub fn affine_derivatives(&self, [k0, k1]: [usize; 2]) -> Option<[f32; 4]> {
        let s = self.setup;
        if s.interp != Interpolation::Affine || k0 >= N || k1 >= N {
            return None;
        }
        let (g0, g1) = (s.a_plane[k0], s.a_plane[k1]);
        Some([g0[0] as f32, g1[0] as f32, g0[1] as f32, g1[1] as f32])
    }

    /// Varying `k` and its screen-space derivatives `∂/∂x`, `∂/∂y` at each
    /// pixel (analytic, as [`FragmentIn::derivatives`]).
    #[inline(always)]
    pub fn varying_with_derivatives(&self, k: usize, out: &mut [f32], dx: &mut [f32], dy: &mut [f32]) {
        let s = self.setup;
        let n = self.len.min(out.len()).min(dx.len()).min(dy.len());
        if k >= N {
            for o in [&mut out[..n], &mut dx[..n], &mut dy[..n]] {
                o.fill(0.0);
            }
            return;
        }
        if s.interp == Interpolation::Affine {
            self.varying(k, out);
            dx[..n].fill(s.a_plane[k][0] as f32);
            dy[..n].fill(s.a_plane[k][1] as f32);
            return;
        }
        let (fy, x0, w) = (self.y as f64, self.x as usize, self.w());
        let exact = self.perspective();
        for i in 0..n {
            let a = s.persp_a(k, px(x0 as u32, i), fy, w[i]) as f32;
            if exact {
                out[i] = a;
            }
            let r = w[i] as f32;
            dx[i] = s.persp_d(k, 0, a, r);
            dy[i] = s.persp_d(k, 1, a, r);
        }
        if !exact {
            self.varying(k, out);
        }
    }

    /// `[min, max]` over the piece of the squared texture footprint ρ² of
    /// varyings `ku`, `kv` (the texture coordinates) scaled by `scale`
    /// (the texture's size): the square of GL's scale factor
    /// max(|∂(s·u, t·v)/∂x|, |…/∂y|), or with `max_abs` the largest
    /// derivative component squared. Exact bounds of the interpolation's
    /// derivatives (see [`FragmentIn::derivative_bounds`] for the
    /// argument), widened by 1e-4 each way for the f32 derivatives a pixel
    /// computes; `None` when unknown (a varying `≥ N`, an empty piece, 1/w
    /// not positive).
    pub fn footprint_range(&self, [ku, kv]: [usize; 2], scale: [f32; 2], max_abs: bool) -> Option<[f32; 2]> {
        if ku >= N || kv >= N || self.len == 0 {
            return None;
        }
        let sc = [scale[0] as f64, scale[1] as f64];
        let row = self.setup.row_footprint([ku, kv], sc, max_abs, self.y as f64, false);
        let (x0, x1) = (self.x as f64, (self.x as usize + self.len - 1) as f64);
        let [lo, hi] = row.range(x0, x1)?;
        Some([(lo * (1.0 - 1e-4)) as f32, (hi * (1.0 + 1e-4)) as f32])
    }

    /// [`SpanIn::footprint_range`] for the quads' derivatives
    /// ([`SpanIn::varying_pair_with_quad_derivatives`]): bounds over the quads'
    /// top-left pixels, which lie on row `y & !1` from `x & !1` on, where
    /// the triangle's bounds say nothing; `None` where 1/w is not positive
    /// all along them.
    pub fn quad_footprint_range(&self, [ku, kv]: [usize; 2], scale: [f32; 2], max_abs: bool) -> Option<[f32; 2]> {
        if ku >= N || kv >= N || self.len == 0 {
            return None;
        }
        let sc = [scale[0] as f64, scale[1] as f64];
        let row = self
            .setup
            .row_footprint([ku, kv], sc, max_abs, f64::from(self.y & !1), false);
        let (x0, x1) = (f64::from(self.x & !1), (self.x as usize + self.len - 1) as f64);
        let [lo, hi] = row.range(x0, x1)?;
        Some([(lo * (1.0 - 1e-4)) as f32, (hi * (1.0 + 1e-4)) as f32])
    }

    /// The LOD of varyings `ku`, `kv` (the texture coordinates) scaled by
    /// `scale` (the texture's size) along the piece, as two lines whose
    /// larger is within a proven distance of the exact λ = log2 ρ (GL's
    /// scale factor, before bias and clamps) at every pixel: what a shader
    /// whose budget allows an error in λ can use instead of derivatives at
    /// every pixel. The distance is the chords' (second order in the
    /// piece's length) plus 1e-4 for the f32 ends; the pixels' own f32
    /// LODs lie within about 1e-5 of the exact λ too. `None` where
    /// unknown (a varying `≥ N`, an empty piece, 1/w not positive, a
    /// curvature without a bound).
    ///
    /// ```
    /// use rasterops::raster::SpanIn;
    /// // The model's λ at each pixel, where it is within 0.05 of exact.
    /// fn lods(span: &SpanIn<'_, 2>, size: [f32; 2], out: &mut [f32]) -> bool {
    ///     match span.lod_line([0, 1], size) {
    ///         Some(line) if line.error <= 0.05 => {
    ///             for (i, o) in out[..span.len()].iter_mut().enumerate() {
    ///                 *o = line.at(i);
    ///             }
    ///             true
    ///         }
    ///         _ => false,
    ///     }
    /// }
    /// ```
    #[inline(always)]
    pub fn lod_line(&self, [ku, kv]: [usize; 2], scale: [f32; 2]) -> Option<LodLine> {
        if ku >= N || kv >= N || self.len == 0 {
            return None;
        }
        let sc = [scale[0] as f64, scale[1] as f64];
        let row = self.setup.row_footprint([ku, kv], sc, false, self.y as f64, true);
        row.lod_line(self.x as f64, (self.x as usize + self.len - 1) as f64)
    }

    /// [`SpanIn::footprint_range`] over the whole triangle the span
    /// belongs to (the same for each of its spans): bounds that hold at
    /// every pixel the triangle covers, looser than a piece's.
    pub fn triangle_footprint_range(&self, [ku, kv]: [usize; 2], scale: [f32; 2], max_abs: bool) -> Option<[f32; 2]> {
        if ku >= N || kv >= N {
            return None;
        }
        let sc = [scale[0] as f64, scale[1] as f64];
        let [lo, hi] = self.setup.triangle_footprint([ku, kv], sc, max_abs)?;
        Some([(lo * (1.0 - 1e-4)) as f32, (hi * (1.0 + 1e-4)) as f32])
    }

    /// Upper bounds on |varying k| for `k` in `ks` at every pixel of the
    /// triangle, as [`SpanIn::varying`] gives them (the same for each of
    /// its spans), where interpolation is perspective-correct and 1/w
    /// provably positive over the triangle's box; `None` elsewhere. What
    /// lets a shader prove once a triangle what it would test every span
    /// (a sampler's coordinate range, say).
    pub fn triangle_varying_bounds(&self, ks: [usize; 2]) -> Option<[f64; 2]> {
        self.plain_perspective()
            .then(|| self.setup.varying_bounds(ks))
            .flatten()
    }

    /// Whether [`SpanIn::varying`] gives every pixel its perspective-correct
    /// value (`Setup::persp_a`), with no piece interpolated linearly
    /// (`Interpolation::Auto`'s budget): what [`SpanIn::varying_pair`]
    /// computes in one pass and [`SpanIn::triangle_varying_bounds`] bounds.
    #[inline(always)]
    fn plain_perspective(&self) -> bool {
        self.perspective() && self.setup.auto_error.is_none()
    }

    /// Window depth at each pixel.
    pub fn depth(&self, out: &mut [f32]) {
        let n = out.len().min(self.len);
        self.setup.depth_row(self.y as f64, self.x, &mut out[..n]);
    }
}

/// Pixel `x0 + i`'s coordinate as f64, through i32 (the same value:
/// targets are at most `MAX_VIEWPORT` wide), which converts four at a time
/// where usize does not.
#[inline(always)]
fn px(x0: u32, i: usize) -> f64 {
    (x0 as i32).wrapping_add(i as i32) as f64
}

/// What a [`SpanShader`] writes: a colour per pixel, and which pixels it
/// discards.
#[derive(Debug)]
pub struct SpanOut<'a> {
    pub(super) colors: &'a mut [[u8; 4]],
    pub(super) cover: &'a mut [u16],
    pub(super) any_discard: bool,
}

impl SpanOut<'_> {
    /// The colours, RGBA8, one per pixel of the [`SpanIn`].
    pub fn colors(&mut self) -> &mut [[u8; 4]] {
        self.colors
    }

    /// Discards pixel `i` (out of range: ignored).
    pub fn discard(&mut self, i: usize) {
        if let Some(c) = self.cover.get_mut(i) {
            *c = 0;
            self.any_discard = true;
        }
    }
}

/// A shader that shades a span at a time. Implement it for speed; any
/// per-fragment closure serves through [`PerFragment`].
///
/// ```
/// use rasterops::fragment::FragmentState;
/// use rasterops::raster::{draw_triangles_with, RasterState, SpanIn, SpanOut, SpanShader, Vertex, CHUNK};
/// use rasterops::{Format, Surface};
///
/// /// Varying 0 as grey, a whole piece per call.
/// struct Grey;
/// impl SpanShader<1> for Grey {
///     fn shade(&mut self, span: &SpanIn<'_, 1>, out: &mut SpanOut<'_>) {
///         let mut g = [0f32; CHUNK];
///         span.varying(0, &mut g);
///         for (c, g) in out.colors().iter_mut().zip(&g) {
///             let v = (g.clamp(0.0, 1.0) * 255.0) as u8;
///             *c = [v, v, v, 255];
///         }
///     }
/// }
///
/// let mut fb = Surface::new(8, 8, Format::Rgba8888)?;
/// let v = [
///     Vertex::new([-1.0, -1.0, 0.0, 1.0], [0.0]),
///     Vertex::new([3.0, -1.0, 0.0, 1.0], [1.0]),
///     Vertex::new([-1.0, 3.0, 0.0, 1.0], [0.0]),
/// ];
/// let st = draw_triangles_with(&mut fb, None, &v, &RasterState::new(8, 8), &FragmentState::default(), Grey)?;
/// assert_eq!(st.fragments, 64);
/// // Varying 0 runs from 0 at the left edge to 0.5 at the right: pixel 7's centre is at 7.5/16.
/// assert_eq!(fb.pixel(7, 0).map(|p| p & 0xff), Some((7.5f32 / 16.0 * 255.0) as u32));
/// # Ok::<(), rasterops::Error>(())
/// ```
pub trait SpanShader<const N: usize> {
    /// Writes the colour of every pixel of `span` into `out.colors()`
    /// (or discards it). A pixel neither written nor discarded gets an
    /// unspecified colour, as an unwritten output does in GL: the buffer
    /// is not cleared between spans.
    fn shade(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>);

    /// A shader for another thread that gives every pixel the colour this
    /// one gives it, whichever spans each of them sees (so its choices
    /// may depend on the span and its triangle, never on the spans shaded
    /// before). A draw with the `parallel` feature shades bands of rows on
    /// several threads with such forks; `None` (the default) keeps the
    /// whole draw on the caller's thread.
    fn fork(&self) -> Option<alloc::boxed::Box<dyn SpanShader<N> + Send + '_>> {
        None
    }
}

/// A per-fragment shader as a [`SpanShader`]: the closure runs once per
/// pixel with that pixel's [`FragmentIn`]; `None` discards. A `FnMut`
/// closure runs on the caller's thread only; [`ParallelFragment`] is the
/// one for a closure that may run on several threads at once.
pub struct PerFragment<F>(pub F);

impl<F> core::fmt::Debug for PerFragment<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("PerFragment(..)")
    }
}

impl<const N: usize, F: FnMut(&FragmentIn<'_, N>) -> Option<[u8; 4]>> SpanShader<N> for PerFragment<F> {
    fn shade(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
        let n = span.len().min(out.colors.len()).min(out.cover.len());
        // Zipped slices of one length: no bounds check a pixel.
        let pixels = out.colors[..n].iter_mut().zip(&mut out.cover[..n]);
        for (i, (color, cover)) in pixels.enumerate() {
            match (self.0)(&span.fragment(i)) {
                Some(c) => *color = c,
                None => {
                    *cover = 0;
                    out.any_discard = true;
                }
            }
        }
    }
}

impl<const N: usize, S: SpanShader<N> + ?Sized> SpanShader<N> for &mut S {
    fn shade(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
        (**self).shade(span, out)
    }

    fn fork(&self) -> Option<alloc::boxed::Box<dyn SpanShader<N> + Send + '_>> {
        (**self).fork()
    }
}

/// A per-fragment shader that may run on several threads at once: a
/// closure that is `Fn + Sync` (it keeps no state between fragments, or
/// keeps it behind a lock). With the `parallel` feature a draw through
/// [`draw_triangles_with`](super::draw_triangles_with) shares its rows out
/// among rayon's threads; the pixels are those of [`PerFragment`].
///
/// ```
/// use rasterops::fragment::FragmentState;
/// use rasterops::raster::{draw_triangles_with, ParallelFragment, RasterState, Vertex};
/// use rasterops::{Format, Surface};
/// let mut fb = Surface::new(64, 64, Format::Rgba8888)?;
/// let v = [
///     Vertex::new([-1.0, -1.0, 0.0, 1.0], [0.0]),
///     Vertex::new([3.0, -1.0, 0.0, 1.0], [2.0]),
///     Vertex::new([-1.0, 3.0, 0.0, 1.0], [0.0]),
/// ];
/// let rs = RasterState::new(64, 64);
/// let grey = ParallelFragment(|f: &rasterops::raster::FragmentIn<'_, 1>| {
///     let g = (f.varyings[0].clamp(0.0, 1.0) * 255.0) as u8;
///     Some([g, g, g, 255])
/// });
/// let st = draw_triangles_with(&mut fb, None, &v, &rs, &FragmentState::default(), grey)?;
/// assert_eq!(st.fragments, 64 * 64);
/// # Ok::<(), rasterops::Error>(())
/// ```
pub struct ParallelFragment<F>(pub F);

impl<F> core::fmt::Debug for ParallelFragment<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("ParallelFragment(..)")
    }
}

impl<const N: usize, F: Fn(&FragmentIn<'_, N>) -> Option<[u8; 4]> + Sync> SpanShader<N> for ParallelFragment<F> {
    fn shade(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
        PerFragment(&self.0).shade(span, out)
    }

    fn fork(&self) -> Option<alloc::boxed::Box<dyn SpanShader<N> + Send + '_>> {
        Some(alloc::boxed::Box::new(SharedFragment(&self.0)))
    }
}

/// A [`ParallelFragment`]'s closure on another thread (its own type, so
/// that a fork of a fork is not a new type).
struct SharedFragment<'a, F>(&'a F);

impl<const N: usize, F: Fn(&FragmentIn<'_, N>) -> Option<[u8; 4]> + Sync> SpanShader<N> for SharedFragment<'_, F> {
    fn shade(&mut self, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
        PerFragment(self.0).shade(span, out)
    }

    fn fork(&self) -> Option<alloc::boxed::Box<dyn SpanShader<N> + Send + '_>> {
        Some(alloc::boxed::Box::new(SharedFragment(self.0)))
    }
}
