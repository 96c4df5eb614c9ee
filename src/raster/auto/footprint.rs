//! The LOD footprint proofs: bounds on the texture footprint ρ² of a
//! triangle, a row or a piece of a row, exact in f64 from the triangle's
//! planes, and the LOD of a row piece as a two-line model with its
//! largest error ([`LodLine`]).

use super::super::setup::Setup;
use super::super::Interpolation;

impl<const N: usize> Setup<N> {
    /// The coefficients of [`RowFootprint::range`] for varyings `ku`, `kv`
    /// (scaled by `scale`) along row `y`: the squared texture footprint
    /// ρ² = max(|∂(s_u·u, s_v·v)/∂x|², |…/∂y|²) (with `max_abs`, the
    /// largest squared component). Along a row ∂a/∂x = L_x/V² with L_x
    /// constant and ∂a/∂y = L_y(x)/V² with L_y linear, V = 1/w linear and
    /// positive inside the triangle.
    #[inline(always)]
    ///
    /// With `cache` the parts the same on every row are kept for the
    /// triangle's later rows (worth it where every span asks, as
    /// `SpanIn::lod_line` does; not where only long ones do).
    pub(in crate::raster) fn row_footprint(
        &self,
        [ku, kv]: [usize; 2],
        scale: [f64; 2],
        max_abs: bool,
        y: f64,
        cache: bool,
    ) -> RowFootprint {
        let v = &self.inv_w_plane;
        if self.interp == Interpolation::Affine {
            let d = |k: usize, i: usize, m: usize| self.a_plane[k][i] * scale[m];
            return RowFootprint {
                lx: [d(ku, 0, 0), d(kv, 0, 1)],
                p: [0.0; 2],
                q: [d(ku, 1, 0), d(kv, 1, 1)],
                v: [0.0, 0.0, 1.0],
                max_abs,
            };
        }
        let key = ([ku, kv], scale);
        let cached = if cache {
            Some(self.footprint.get_or_init(|| self.footprint_planes(key)))
        } else {
            None
        };
        let direct;
        let f = match cached {
            Some(f) if f.key == key => f,
            _ => {
                direct = self.footprint_planes(key);
                &direct
            }
        };
        RowFootprint {
            lx: [
                (f.lx[0][0] * y + f.lx[0][1]) * scale[0],
                (f.lx[1][0] * y + f.lx[1][1]) * scale[1],
            ],
            p: f.p,
            q: f.q,
            v: [v[0], v[1] * y, v[2]],
            max_abs,
        }
    }

    /// The row-independent parts of [`Setup::row_footprint`] (perspective).
    #[inline(always)]
    pub(in crate::raster) fn footprint_planes(&self, key: ([usize; 2], [f64; 2])) -> FootprintPlanes {
        let ([ku, kv], scale) = key;
        let v = &self.inv_w_plane;
        // L_x = ((u0·v1 − u1·v0)·y + (u0·v2 − u2·v0))·s, L_y = p·x + q with
        // p = (u1·v0 − u0·v1)·s, q = (u1·v2 − u2·v1)·s.
        let l = |u: &[f64; 3], s: f64| {
            (
                [u[0] * v[1] - u[1] * v[0], u[0] * v[2] - u[2] * v[0]],
                (u[1] * v[0] - u[0] * v[1]) * s,
                (u[1] * v[2] - u[2] * v[1]) * s,
            )
        };
        let (a, b) = (l(&self.u_plane[ku], scale[0]), l(&self.u_plane[kv], scale[1]));
        FootprintPlanes {
            key,
            lx: [a.0, b.0],
            p: [a.1, b.1],
            q: [a.2, b.2],
        }
    }

    /// Upper bounds on |varying k| for `k` in `ks`, as perspective-correct
    /// interpolation computes it (in f64, then rounded to f32) at any pixel
    /// centre of the triangle's box, so at any pixel it covers: where 1/w
    /// is provably positive over the box, the largest |u/w| there over the
    /// smallest 1/w, both affine and so extreme at the box's corners, with
    /// the evaluation's roundings on top (each plane's sum errs by at most
    /// 3 ulps of its terms' absolute sum, which is convex and so also
    /// largest at a corner) and the rounding to f32. `None` where 1/w is
    /// not, or a varying is past N.
    pub(in crate::raster) fn varying_bounds(&self, ks: [usize; 2]) -> Option<[f64; 2]> {
        if ks.iter().any(|&k| k >= N) {
            return None;
        }
        let e = &self.edges;
        let corners =
            [(e.px0, e.py0), (e.px1, e.py0), (e.px0, e.py1), (e.px1, e.py1)].map(|(x, y)| (x as f64, y as f64));
        let terms = |p: &[f64; 3]| corners.map(|(x, y)| (p[0] * x).abs() + (p[1] * y).abs() + p[2].abs());
        let most = |t: [f64; 4]| t.into_iter().fold(0.0, f64::max);
        let q = self.inv_w_plane;
        let q_min = corners
            .map(|(x, y)| Self::eval(&q, x, y))
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        // 2^-40 and 2^-48 are far above the few ulps (2^-53) each
        // operation can add, this bound's own included.
        let q_lo = q_min * (1.0 - 1.0 / (1u64 << 40) as f64) - most(terms(&q)) / (1u64 << 48) as f64;
        if !(q_lo > 0.0 && q_lo.is_finite()) {
            return None;
        }
        // 2^-22 more for the rounding to f32 (2^-24).
        let bound = |k: usize| most(terms(&self.u_plane[k])) * (1.0 + 1.0 / (1u64 << 22) as f64) / q_lo;
        let b = [bound(ks[0]), bound(ks[1])];
        b.iter().all(|b| b.is_finite()).then_some(b)
    }

    /// `[min, max]` of ρ² (as [`Setup::row_footprint`]) over the whole
    /// triangle, so over every pixel centre it covers: ∂a/∂x = L_x(y)/V²
    /// and ∂a/∂y = L_y(x)/V², the numerators sums of squares of linear
    /// functions of y (of x) bounded over the triangle's rows (columns),
    /// V = 1/w linear and so extreme at the vertices. `None` where V is
    /// not positive at every vertex, or a bound is not finite.
    pub(in crate::raster) fn triangle_footprint(
        &self,
        [ku, kv]: [usize; 2],
        scale: [f64; 2],
        max_abs: bool,
    ) -> Option<[f64; 2]> {
        let sq = |t: f64| t * t;
        // [min, max] over t in [t0, t1] of the squares of the linear
        // functions (p·t + q), summed (or, with `max_abs`, the larger).
        let squares = |f: [(f64, f64); 2], t0: f64, t1: f64| {
            let at = |(p, q): (f64, f64), t: f64| p * t + q;
            if max_abs {
                let one = |g: (f64, f64)| {
                    let (a, b) = (at(g, t0), at(g, t1));
                    let lo = if (a < 0.0) != (b < 0.0) { 0.0 } else { sq(a).min(sq(b)) };
                    [lo, sq(a).max(sq(b))]
                };
                let (a, b) = (one(f[0]), one(f[1]));
                return [a[0].max(b[0]), a[1].max(b[1])];
            }
            let s = |t: f64| sq(at(f[0], t)) + sq(at(f[1], t));
            let (aa, bb) = (sq(f[0].0) + sq(f[1].0), 2.0 * (f[0].0 * f[0].1 + f[1].0 * f[1].1));
            let mut lo = s(t0).min(s(t1));
            if aa > 0.0 {
                let tv = -bb / (2.0 * aa);
                if tv > t0 && tv < t1 {
                    lo = lo.min(s(tv)).max(0.0);
                }
            }
            [lo, s(t0).max(s(t1))]
        };
        let (nx, ny, vlo, vhi) = if self.interp == Interpolation::Affine {
            let d = |k: usize, i: usize, m: usize| (0.0, self.a_plane[k][i] * scale[m]);
            (
                squares([d(ku, 0, 0), d(kv, 0, 1)], 0.0, 0.0),
                squares([d(ku, 1, 0), d(kv, 1, 1)], 0.0, 0.0),
                1.0,
                1.0,
            )
        } else {
            let v = &self.inv_w_plane;
            let at = self.vertex_px.map(|(x, y)| Self::eval(v, x, y));
            let (vlo, vhi) = (at[0].min(at[1]).min(at[2]), at[0].max(at[1]).max(at[2]));
            if !(vlo > 0.0 && vhi.is_finite()) {
                return None;
            }
            // L_x = (U0·V1 − U1·V0)·y + (U0·V2 − U2·V0); L_y = (U1·V0 −
            // U0·V1)·x + (U1·V2 − U2·V1).
            let lx = |k: usize, m: usize| {
                let u = &self.u_plane[k];
                (
                    (u[0] * v[1] - u[1] * v[0]) * scale[m],
                    (u[0] * v[2] - u[2] * v[0]) * scale[m],
                )
            };
            let ly = |k: usize, m: usize| {
                let u = &self.u_plane[k];
                (
                    (u[1] * v[0] - u[0] * v[1]) * scale[m],
                    (u[1] * v[2] - u[2] * v[1]) * scale[m],
                )
            };
            let span = |i: usize| {
                let c = self.vertex_px.map(|p| if i == 0 { p.0 } else { p.1 });
                (c[0].min(c[1]).min(c[2]), c[0].max(c[1]).max(c[2]))
            };
            let ((x0, x1), (y0, y1)) = (span(0), span(1));
            (
                squares([lx(ku, 0), lx(kv, 1)], y0, y1),
                squares([ly(ku, 0), ly(kv, 1)], x0, x1),
                vlo,
                vhi,
            )
        };
        let r = [nx[0].max(ny[0]) / sq(sq(vhi)), nx[1].max(ny[1]) / sq(sq(vlo))];
        (r[0].is_finite() && r[1].is_finite()).then_some(r)
    }
}

/// The LOD along a piece of a row as a model: at pixel `i` of the piece
/// the larger of two lines, `max(x[0] + i·x[1], y[0] + i·y[1])`, within
/// `error` of the exact λ (log2 of GL's scale factor, before bias and
/// clamps) at every pixel centre. From [`SpanIn::lod_line`].
///
/// [`SpanIn::lod_line`]: crate::raster::SpanIn::lod_line
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LodLine {
    /// λ along ∂/∂x at the first pixel, and its step a pixel.
    pub x: [f32; 2],
    /// λ along ∂/∂y, the same way (−∞ where it never wins).
    pub y: [f32; 2],
    /// The largest distance between the model and the exact λ.
    pub error: f32,
}

impl LodLine {
    /// The model's λ at pixel `i` of the piece.
    #[inline]
    pub fn at(&self, i: usize) -> f32 {
        let i = i as f32;
        (self.x[0] + i * self.x[1]).max(self.y[0] + i * self.y[1])
    }

    /// `[lo, hi]` holding the exact λ and the model's over pixels
    /// `0..n` (`n` ≥ 1): each line is extreme at an end, and their
    /// larger lies between the larger of their minimums and the largest
    /// end; `error` on each side.
    #[inline(always)]
    pub fn bounds(&self, n: usize) -> [f32; 2] {
        let last = n.max(1) - 1;
        let ends = |l: [f32; 2]| {
            let b = l[0] + last as f32 * l[1];
            [l[0].min(b), l[0].max(b)]
        };
        let (x, y) = (ends(self.x), ends(self.y));
        [x[0].max(y[0]) - self.error, x[1].max(y[1]) + self.error]
    }
}

/// The parts of [`Setup::row_footprint`] the same on every row, for the
/// varyings and scale of `key`: L_x's two terms before the scale, and p
/// and q scaled.
#[derive(Clone, Copy, Debug)]
pub(in crate::raster) struct FootprintPlanes {
    key: ([usize; 2], [f64; 2]),
    lx: [[f64; 2]; 2],
    p: [f64; 2],
    q: [f64; 2],
}

/// See [`Setup::row_footprint`].
pub(in crate::raster) struct RowFootprint {
    /// L_x of each varying, scaled.
    lx: [f64; 2],
    /// L_y = p·x + q of each varying, scaled.
    p: [f64; 2],
    q: [f64; 2],
    /// V = v[0]·x + v[1] + v[2] along the row (the plane's terms, in its
    /// own order of evaluation).
    v: [f64; 3],
    max_abs: bool,
}

impl RowFootprint {
    /// `[min, max]` of ρ² over the pixel centres `x0..=x1`, in exact
    /// arithmetic: the numerators are constant or convex quadratics in x
    /// (sums of squares of linear functions), whose extremes lie at the
    /// ends or at the vertex; V⁴ is extreme at the ends. `None` where V is
    /// not positive at both ends.
    pub(in crate::raster) fn range(&self, x0: f64, x1: f64) -> Option<[f64; 2]> {
        let (p, q, lx) = (&self.p, &self.q, &self.lx);
        let (va, vb) = (
            self.v[0] * x0 + self.v[1] + self.v[2],
            self.v[0] * x1 + self.v[1] + self.v[2],
        );
        if !(va > 0.0 && vb > 0.0 && va.is_finite() && vb.is_finite()) {
            return None;
        }
        let (vlo, vhi) = (va.min(vb), va.max(vb));
        let sq = |t: f64| t * t;
        let ly = |m: usize, x: f64| p[m] * x + q[m];
        let (num_lo, num_hi) = if self.max_abs {
            // [min, max] of (p·x + q)²: 0 where it crosses zero.
            let r = |m: usize| {
                let (a, b) = (ly(m, x0), ly(m, x1));
                let lo = if (a < 0.0) != (b < 0.0) { 0.0 } else { sq(a).min(sq(b)) };
                [lo, sq(a).max(sq(b))]
            };
            let (ru, rv) = (r(0), r(1));
            let x2 = sq(lx[0]).max(sq(lx[1]));
            (x2.max(ru[0]).max(rv[0]), x2.max(ru[1]).max(rv[1]))
        } else {
            let tx = sq(lx[0]) + sq(lx[1]);
            let s = |x: f64| sq(ly(0, x)) + sq(ly(1, x));
            let (aa, bb) = (sq(p[0]) + sq(p[1]), 2.0 * (p[0] * q[0] + p[1] * q[1]));
            let mut smin = s(x0).min(s(x1));
            if aa > 0.0 {
                let xv = -bb / (2.0 * aa);
                if xv > x0.min(x1) && xv < x0.max(x1) {
                    smin = smin.min(s(xv)).max(0.0);
                }
            }
            (tx.max(smin), tx.max(s(x0).max(s(x1))))
        };
        let r = [num_lo / sq(sq(vhi)), num_hi / sq(sq(vlo))];
        (r[0].is_finite() && r[1].is_finite()).then_some(r)
    }

    /// The LOD along the pixel centres `x0..=x1` (x1 ≥ x0) as a
    /// [`LodLine`], for GL's scale factor (not `max_abs`). With
    /// λ_x = ½·log2 L_x² − 2·log2 V and λ_y = ½·log2 L_y² − 2·log2 V, so
    /// λ = max(λ_x, λ_y), each chord errs by at most (x1 − x0)²/8 times
    /// its largest |second derivative|: (−2·log2 V)″ = 2·v²/(V²·ln 2) > 0,
    /// and (½·ln L_y²)″ = (|p|²·L_y² − 2·(L_y·p)²)/L_y⁴ lies within
    /// ±|p|²/L_y², L_y² at its smallest over the row. Where L_y² stays at or
    /// below L_x² at both ends it does so between (it is convex), and λ_x
    /// alone is λ. `None` where V is not positive, λ_y's curvature has no
    /// bound (L_y crosses zero where it counts) or a value is not finite.
    #[inline(always)]
    pub(in crate::raster) fn lod_line(&self, x0: f64, x1: f64) -> Option<LodLine> {
        let (p, q, lx) = (&self.p, &self.q, &self.lx);
        let (va, vb) = (
            self.v[0] * x0 + self.v[1] + self.v[2],
            self.v[0] * x1 + self.v[1] + self.v[2],
        );
        if self.max_abs || !(x1 >= x0 && va > 0.0 && vb > 0.0 && va < f64::INFINITY && vb < f64::INFINITY) {
            return None;
        }
        let sq = |t: f64| t * t;
        let dx = x1 - x0;
        // 1/V at both ends from one division (it is on the span's critical
        // path); a product out of range gives a λ that is not finite, and
        // no model.
        let inv = 1.0 / (va * vb);
        let (iva, ivb) = (vb * inv, va * inv);
        let (ra, rb) = (sq(sq(iva)), sq(sq(ivb)));
        // 1/(4·ln 2) and 1/(8·ln 2), rounded: a relative 1e-16 under the
        // 1e-4 added below.
        let (c4, c8) = (0.360_673_760_222_240_9, 0.180_336_880_111_120_4);
        let tx = sq(lx[0]) + sq(lx[1]);
        let s = |x: f64| sq(p[0] * x + q[0]) + sq(p[1] * x + q[1]);
        let (sa, sb) = (s(x0), s(x1));
        // λ at the ends in f32 (as the pixels' own LOD), four lanes at
        // once: [λ_x, λ_x, λ_y, λ_y] at [x0, x1, x0, x1].
        let rho2 = [tx * ra, tx * rb, sa * ra, sb * rb];
        let l = crate::float::log2_x4([rho2[0] as f32, rho2[1] as f32, rho2[2] as f32, rho2[3] as f32]);
        let l = [0.5 * l[0], 0.5 * l[1], 0.5 * l[2], 0.5 * l[3]];
        let inv = 1.0 / (dx as f32).max(1.0);
        let line = |a: f32, b: f32| [a, (b - a) * inv];
        let ex = sq((vb - va) * iva.max(ivb)) * c4;
        let (y, err) = if sa.max(sb) > tx {
            let aa = sq(p[0]) + sq(p[1]);
            let mut smin = sa.min(sb);
            let xv = -(p[0] * q[0] + p[1] * q[1]) / aa;
            if xv > x0 && xv < x1 {
                smin = smin.min(s(xv));
            }
            // (Not positive, or NaN: no bound.)
            if smin.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
                return None;
            }
            (line(l[2], l[3]), ex + sq(dx) * aa * c8 / smin)
        } else {
            ([f32::NEG_INFINITY, 0.0], ex)
        };
        let x = line(l[0], l[1]);
        // 1e-4 for the f32 ends (log2 within 1e-5) and the f32 steps.
        let error = (err + 1e-4) as f32;
        // Finite throughout (λ_x's ends, and λ_y's where it counts), so
        // the lines are numbers at every pixel.
        let finite = x[0].is_finite() && x[1].is_finite() && y[1].is_finite() && y[0] < f32::INFINITY;
        (finite && error < f32::INFINITY).then_some(LodLine { x, y, error })
    }
}
