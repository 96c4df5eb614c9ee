//! The span-at-a-time paths against the per-fragment ones they must equal
//! bit for bit: `SpanIn`'s interpolation against `FragmentIn`, the
//! `Textured` shader against the `textured` closure, and the span sampler
//! against per-point sampling.

use crate::common;

use common::Rng;
use rasterops::fragment::FragmentState;
use rasterops::raster::shaders::{textured, Textured};
use rasterops::raster::*;
use rasterops::texture::{Filter, LodMode, Sampler, Texture, Wrap};
use rasterops::{Format, Surface};

const FILTERS: [Filter; 6] = Filter::ALL;
const WRAPS: [Wrap; 4] = Wrap::ALL;

fn texture(rng: &mut Rng) -> Texture {
    let sizes = [1u32, 2, 3, 8, 16, 64, 100];
    let (w, h) = (sizes[(rng.next() % 7) as usize], sizes[(rng.next() % 7) as usize]);
    let texels = (0..w * h).map(|_| (rng.next() as u32).to_le_bytes()).collect();
    let mut t = Texture::from_texels(w, h, texels).unwrap();
    if rng.next() % 4 != 0 {
        t.generate_mipmaps(rng.next() % 2 == 0);
    }
    t
}

fn sampler(rng: &mut Rng) -> Sampler {
    let mut s = Sampler::with_filter(FILTERS[(rng.next() % 6) as usize]);
    if rng.next() % 4 == 0 {
        s.mag_filter = FILTERS[(rng.next() % 2) as usize];
    }
    if rng.next() % 3 == 0 {
        s.wrap_s = WRAPS[(rng.next() % 4) as usize];
        s.wrap_t = WRAPS[(rng.next() % 4) as usize];
    }
    s.lod_mode = [LodMode::Exact, LodMode::MaxAbs, LodMode::Brilinear][(rng.next() % 3) as usize];
    s.brilinear_band = [0.375, 0.0, 0.1, 0.5, 0.7, f32::NAN][(rng.next() % 6) as usize];
    if rng.next() % 4 == 0 {
        s.lod_bias = (rng.next() % 5) as f32 - 2.0;
    }
    if rng.next() % 6 == 0 {
        s.max_anisotropy = 4.0;
    }
    if rng.next() % 8 == 0 {
        // Crossed or NaN clamps: nonsense a user can set, never a panic.
        s.min_lod = [2.0, f32::NAN, 0.5][(rng.next() % 3) as usize];
        s.max_lod = [1.0, f32::NAN, 3.0][(rng.next() % 3) as usize];
    }
    s
}

fn coord(rng: &mut Rng) -> f32 {
    match rng.next() % 20 {
        // Non-finite and huge values, and ones whose texel coordinates in
        // 1/256 pass 2^31 only at the larger levels (the fast loops' limit).
        0 => [f32::NAN, f32::INFINITY, -1e30, 1e30, 3e9, 3e5, -1e6, 4e7][(rng.next() % 8) as usize],
        _ => (rng.next() % 20001) as f32 / 1000.0 - 10.0,
    }
}

#[test]
fn span_sampler_equals_per_point_sampling() {
    let mut rng = Rng::new(7);
    for case in 0..600 {
        let tex = texture(&mut rng);
        let s = sampler(&mut rng);
        let n = 1 + (rng.next() % 150) as usize;
        // Coordinates along a line, as in a span, with some noise points.
        let (u0, v0, du, dv) = (
            coord(&mut rng),
            coord(&mut rng),
            coord(&mut rng) / 256.0,
            coord(&mut rng) / 256.0,
        );
        let u: Vec<f32> = (0..n).map(|i| u0 + du * i as f32).collect();
        let v: Vec<f32> = (0..n).map(|i| v0 + dv * i as f32).collect();
        // Derivatives: mostly smooth along the span, sometimes zero,
        // subnormal, huge, infinite or NaN (the LOD's special cases).
        let g = [0.0, 0.002, 0.02, 0.05, -0.03, 1e-41, 1e30][(rng.next() % 7) as usize];
        let d: Vec<Vec<f32>> = (0..4)
            .map(|k| {
                (0..n)
                    .map(|i| match rng.next() % 40 {
                        0 => f32::NAN,
                        1 => f32::INFINITY,
                        _ => g * (1.0 + (i * (k + 1)) as f32 / n as f32),
                    })
                    .collect()
            })
            .collect();
        let mut got = vec![[0u8; 4]; n];
        tex.sample_grad_span_rgba8(&u, &v, [&d[0], &d[1], &d[2], &d[3]], &s, &mut got);
        for i in 0..n {
            let want = tex.sample_rgba8(u[i], v[i], [d[0][i], d[1][i], d[2][i], d[3][i]], &s);
            assert_eq!(
                got[i],
                want,
                "case {case} point {i}: ({}, {}) {s:?} {:?}",
                u[i],
                v[i],
                tex.size()
            );
        }
        let lambda = match rng.next() % 8 {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => -1e30,
            _ => (rng.next() % 13) as f32 * 0.5 - 2.0,
        };
        tex.sample_lod_span_rgba8(&u, &v, lambda, &s, &mut got);
        // One λ for all has its own plan: the general one's, per point.
        let mut per_point = vec![[0u8; 4]; n];
        tex.sample_lambda_span_rgba8(&u, &v, &vec![lambda; n], &s, &mut per_point);
        assert_eq!(got, per_point, "case {case} lod {lambda}: one λ against a λ per point");
        for i in 0..n {
            assert_eq!(
                got[i],
                tex.sample_lod_rgba8(u[i], v[i], lambda, &s),
                "case {case} lod {lambda}"
            );
        }
        // A λ per point, smooth with jumps (and the special values).
        let lambdas: Vec<f32> = (0..n)
            .map(|i| match rng.next() % 30 {
                0 => f32::NAN,
                1 => f32::INFINITY,
                _ => lambda.clamp(-50.0, 50.0) + i as f32 * 0.03,
            })
            .collect();
        tex.sample_lambda_span_rgba8(&u, &v, &lambdas, &s, &mut got);
        for i in 0..n {
            assert_eq!(
                got[i],
                tex.sample_lod_rgba8(u[i], v[i], lambdas[i], &s),
                "case {case} λ {}",
                lambdas[i]
            );
        }
    }
}

/// A shader that checks, pixel by pixel, that the span's values are the
/// fragment's, and paints the pixel from them.
struct Checker {
    mismatches: usize,
    pixels: usize,
    /// How far `varying` may be from the fragment's value: 0 (bit for
    /// bit), or `Interpolation::Auto`'s budget, which a span may spend on
    /// interpolating a piece linearly.
    tolerance: f32,
    /// Spans whose triangle had varying bounds (checked against them).
    bounded: usize,
}

impl SpanShader<3> for Checker {
    fn shade(&mut self, span: &SpanIn<'_, 3>, out: &mut SpanOut<'_>) {
        let n = span.len();
        let mut vals = [[0f32; CHUNK]; 3];
        let (mut dx, mut dy) = ([0f32; CHUNK], [0f32; CHUNK]);
        let mut plain = [0f32; CHUNK];
        let mut depth = [0f32; CHUNK];
        span.depth(&mut depth);
        for (k, vals) in vals.iter_mut().enumerate() {
            span.varying_with_derivatives(k, vals, &mut dx, &mut dy);
            span.varying(k, &mut plain);
            for i in 0..n {
                let f = span.fragment(i);
                let (fdx, fdy) = f.derivatives();
                let same = |a: f32, b: f32| a.to_bits() == b.to_bits();
                let near = |a: f32, b: f32| (a - b).abs() <= self.tolerance + 1e-6 * b.abs();
                let plain_ok = if self.tolerance > 0.0 {
                    near(plain[i], f.varyings[k])
                } else {
                    same(plain[i], f.varyings[k])
                };
                if !(same(vals[i], f.varyings[k])
                    && plain_ok
                    && same(dx[i], fdx[k])
                    && same(dy[i], fdy[k])
                    && same(depth[i], f.depth))
                {
                    self.mismatches += 1;
                }
            }
        }
        // The triangle's bounds hold every value its spans give.
        for ks in [[0, 1], [2, 1]] {
            if let Some(b) = span.triangle_varying_bounds(ks) {
                self.bounded += 1;
                for (k, b) in ks.into_iter().zip(b) {
                    span.varying(k, &mut plain);
                    // (NaN is no value within a bound.)
                    self.mismatches += (0..n)
                        .filter(|&i| plain[i].is_nan() || plain[i].abs() as f64 > b)
                        .count();
                }
            }
        }
        // Two varyings in one pass: what `varying` gives each, bit for
        // bit (a varying past N included: zeros).
        for ks in [[0, 1], [2, 0], [1, 3]] {
            let (mut p0, mut p1) = ([7f32; CHUNK], [7f32; CHUNK]);
            span.varying_pair(ks, &mut p0, &mut p1);
            for (k, p) in ks.into_iter().zip([&p0, &p1]) {
                span.varying(k, &mut plain);
                self.mismatches += (0..n).filter(|&i| p[i].to_bits() != plain[i].to_bits()).count();
            }
        }
        self.pixels += n;
        #[allow(clippy::needless_range_loop)] // three arrays, one index
        for i in 0..n {
            if vals[2][i] > 0.5 {
                out.discard(i);
            } else {
                out.colors()[i] = [(vals[0][i] * 255.0) as u8, (vals[1][i] * 255.0) as u8, 0, 255];
            }
        }
    }
}

fn triangle(rng: &mut Rng) -> Vec<Vertex<3>> {
    (0..3)
        .map(|_| {
            let w = 0.3 + (rng.next() % 100) as f32 / 10.0;
            let c = |rng: &mut Rng| ((rng.next() % 3001) as f32 / 1000.0 - 1.5) * w;
            let a = |rng: &mut Rng| (rng.next() % 1001) as f32 / 1000.0;
            Vertex::new(
                [c(rng), c(rng), (rng.next() % 100) as f32 / 100.0 * w, w],
                [a(rng), a(rng), a(rng)],
            )
        })
        .collect()
}

/// [`triangle`] with its first two varyings only (texture coordinates).
fn uv_triangle(rng: &mut Rng) -> Vec<Vertex<2>> {
    triangle(rng)
        .iter()
        .map(|v| Vertex::new(v.position, [v.varyings[0], v.varyings[1]]))
        .collect()
}

const INTERPS: [Interpolation; 5] = [
    Interpolation::Perspective,
    Interpolation::Affine,
    Interpolation::PerspectiveEvery(4),
    Interpolation::PerspectiveEvery(16),
    Interpolation::Auto { max_error: 0.01 },
];

#[test]
fn span_values_are_the_fragments_values_and_discards_hold() {
    let mut rng = Rng::new(11);
    let (w, h) = (150u32, 90u32);
    let mut bounded = 0;
    for case in 0..200 {
        let verts = triangle(&mut rng);
        let mut rs = RasterState::new(w, h);
        rs.interpolation = INTERPS[(rng.next() % 5) as usize];
        let fs = FragmentState::default();
        let mut a = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut b = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut checker = Checker {
            mismatches: 0,
            pixels: 0,
            tolerance: match rs.interpolation {
                Interpolation::Auto { max_error } => max_error,
                _ => 0.0,
            },
            bounded: 0,
        };
        let sa = draw_triangles_with(&mut a, None, &verts, &rs, &fs, &mut checker).unwrap();
        let sb = draw_triangles(&mut b, None, &verts, &rs, &fs, |f| {
            (f.varyings[2] <= 0.5).then(|| [(f.varyings[0] * 255.0) as u8, (f.varyings[1] * 255.0) as u8, 0, 255])
        })
        .unwrap();
        assert_eq!(checker.mismatches, 0, "case {case} {:?}", rs.interpolation);
        assert_eq!(checker.pixels as u64, sa.fragments);
        bounded += checker.bounded;
        assert_eq!(sa, sb);
        assert!(a.bytes() == b.bytes(), "case {case}");
    }
    // The perspective-correct triangles (about a fifth) had their bounds.
    assert!(bounded > 500, "{bounded} spans bounded");
}

/// Rows of constant depth (a floor's, two vertices at one depth on one
/// row) share one `w` per row in the span path; rows whose depth changes
/// by as little as one part in 10⁶ across the triangle must not. Both
/// must be the fragments' values bit for bit.
#[test]
fn rows_of_constant_and_nearly_constant_depth_are_the_fragments_values() {
    let mut rng = Rng::new(12);
    let (w, h) = (150u32, 90u32);
    for case in 0..120 {
        let a = |rng: &mut Rng| (rng.next() % 1001) as f32 / 1000.0;
        let (w0, w2) = (
            0.5 + (rng.next() % 50) as f32 / 10.0,
            0.3 + (rng.next() % 90) as f32 / 10.0,
        );
        // Case by case: the same depth at both ends of the top edge, or
        // one that differs in the 6th digit, or in the last bit.
        let w1 = match case % 3 {
            0 => w0,
            1 => w0 * (1.0 + 1e-6),
            _ => f32::from_bits(w0.to_bits() + 1),
        };
        let (y, x0, x1) = (0.9 - 0.3 * a(&mut rng), -1.2 + a(&mut rng), 0.2 + a(&mut rng));
        let (x2, y2) = (2.0 * a(&mut rng) - 1.0, -1.1 + 0.5 * a(&mut rng));
        let verts = [(x0, y, w0), (x1, y, w1), (x2, y2, w2)]
            .map(|(x, y, w)| Vertex::new([x * w, y * w, 0.5 * w, w], [a(&mut rng), a(&mut rng), a(&mut rng)]));
        let rs = RasterState::new(w, h);
        let fs = FragmentState::default();
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut checker = Checker {
            mismatches: 0,
            pixels: 0,
            tolerance: 0.0,
            bounded: 0,
        };
        draw_triangles_with(&mut fb, None, &verts, &rs, &fs, &mut checker).unwrap();
        assert!(checker.pixels > 100, "case {case}");
        assert_eq!(checker.mismatches, 0, "case {case}: w {w0} {w1} {w2}");
    }
}

/// Each discard holds for its own pixel only: spans after one with
/// discards (and long ones, past a chunk) write every pixel they keep.
#[test]
fn discards_hold_for_their_own_pixels_only() {
    let (w, h) = (300u32, 40u32);
    let quad = [
        [-1.0, -1.0],
        [1.0, -1.0],
        [1.0, 1.0],
        [-1.0, -1.0],
        [1.0, 1.0],
        [-1.0, 1.0],
    ];
    let verts: Vec<Vertex<0>> = quad.iter().map(|&[x, y]| Vertex::new([x, y, 0.0, 1.0], [])).collect();
    // Rows 3k discard a scattered set of pixels, the rows between none.
    let dropped = |x: u32, y: u32| y % 3 == 0 && (x * 7 + y * 3) % 5 == 0;
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let st = draw_triangles(
        &mut fb,
        None,
        &verts,
        &RasterState::new(w, h),
        &FragmentState::default(),
        |f| (!dropped(f.x, f.y)).then_some([1, 2, 3, 4]),
    )
    .unwrap();
    assert_eq!(st.fragments, (w * h) as u64);
    for y in 0..h {
        let row = fb.row(y).unwrap();
        for x in 0..w {
            let want = if dropped(x, y) { [0; 4] } else { [1, 2, 3, 4] };
            assert_eq!(row[x as usize * 4..][..4], want, "pixel ({x}, {y})");
        }
    }
}

/// Per-pixel sampling with the fragment's derivatives, no shortcut.
fn raw<'t>(tex: &'t Texture, s: &'t Sampler) -> impl FnMut(&FragmentIn<'_, 2>) -> Option<[u8; 4]> + 't {
    move |f| {
        let (dx, dy) = f.derivatives();
        Some(tex.sample_rgba8(f.varyings[0], f.varyings[1], [dx[0], dx[1], dy[0], dy[1]], s))
    }
}

#[test]
fn textured_span_shader_draws_the_closures_pixels() {
    let mut rng = Rng::new(13);
    let (w, h) = (200u32, 120u32);
    for case in 0..150 {
        let tex = texture(&mut rng);
        let s = sampler(&mut rng);
        let mut verts: Vec<Vertex<2>> = Vec::new();
        for _ in 0..1 + rng.next() % 3 {
            for v in triangle(&mut rng) {
                let k = 1.0 + (rng.next() % 8) as f32;
                verts.push(Vertex::new(v.position, [v.varyings[0] * k, v.varyings[1] * k]));
            }
        }
        let mut rs = RasterState::new(w, h);
        // Not Auto: its per-piece choices differ from the per-fragment
        // path's per-triangle ones (within its budget; tested above).
        rs.interpolation = INTERPS[(rng.next() % 4) as usize];
        let fs = FragmentState::default();
        let mut a = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut b = Surface::new(w, h, Format::Rgba8888).unwrap();
        draw_triangles_with(&mut a, None, &verts, &rs, &fs, Textured::new(&tex, &s)).unwrap();
        draw_triangles(&mut b, None, &verts, &rs, &fs, textured(&tex, &s)).unwrap();
        assert!(
            a.bytes() == b.bytes(),
            "case {case}: {s:?} {:?} {:?}",
            tex.size(),
            rs.interpolation
        );
        // And both equal plain per-pixel sampling with the derivatives:
        // the magnified-triangle and magnified-piece shortcuts change
        // nothing.
        let mut c = Surface::new(w, h, Format::Rgba8888).unwrap();
        draw_triangles(&mut c, None, &verts, &rs, &fs, raw(&tex, &s)).unwrap();
        assert!(
            a.bytes() == c.bytes(),
            "case {case} (raw): {s:?} {:?}",
            rs.interpolation
        );
    }
}

#[test]
fn the_floor_scene_is_identical_span_and_per_fragment() {
    // The perf case's scene (a 512² mipmapped checker receding to the
    // horizon) at full size under every filter: the fast loops cover most
    // of it, and must not change a pixel.
    let (w, h) = (512u32, 512u32);
    let texels = (0..512 * 512u32)
        .map(|i| {
            if ((i % 512) / 32 + (i / 512) / 32) % 2 == 0 {
                [230, 230, 230, 255]
            } else {
                [40, 40, 90, 255]
            }
        })
        .collect();
    let mut tex = Texture::from_texels(512, 512, texels).unwrap();
    tex.generate_mipmaps(false);
    let proj = Mat4::perspective(1.2, 1.0, 0.1, 200.0);
    let view = Mat4::look_at([0.0, 1.0, 0.0], [0.0, 1.0, -10.0], [0.0, 1.0, 0.0]);
    let mvp = proj.mul(&view);
    let c = [(-60.0, -0.12), (60.0, -0.12), (60.0, -120.0), (-60.0, -120.0)];
    let uv = [(0.0, 0.0), (16.0, 0.0), (16.0, 16.0), (0.0, 16.0)];
    let verts: Vec<Vertex<2>> = [0usize, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| Vertex::new(mvp.apply([c[i].0, 0.0, c[i].1, 1.0]), [uv[i].0, uv[i].1]))
        .collect();
    // Affine too: its triangles share one λ, which the span shader plans
    // once for each.
    for (f, interpolation) in FILTERS
        .into_iter()
        .flat_map(|f| [(f, Interpolation::Perspective), (f, Interpolation::Affine)])
    {
        for lod_mode in [LodMode::Exact, LodMode::Brilinear] {
            let s = Sampler {
                lod_mode,
                ..Sampler::with_filter(f)
            };
            let mut rs = RasterState::new(w, h);
            rs.interpolation = interpolation;
            let fs = FragmentState::default();
            let mut a = Surface::new(w, h, Format::Rgba8888).unwrap();
            let mut b = Surface::new(w, h, Format::Rgba8888).unwrap();
            let st = draw_triangles_with(&mut a, None, &verts, &rs, &fs, Textured::new(&tex, &s)).unwrap();
            draw_triangles(&mut b, None, &verts, &rs, &fs, raw(&tex, &s)).unwrap();
            assert!(st.fragments > (w * h / 3) as u64);
            assert!(a.bytes() == b.bytes(), "{f:?} {lod_mode:?} {interpolation:?}");
            // The quads' LOD, whose magnified and one-colour pieces take
            // bounds of their own.
            let sh = Textured::new(&tex, &s).quad_lod();
            draw_triangles_with(&mut a, None, &verts, &rs, &fs, sh).unwrap();
            draw_triangles(&mut b, None, &verts, &rs, &fs, quad(&tex, &s)).unwrap();
            assert!(a.bytes() == b.bytes(), "quad LOD: {f:?} {lod_mode:?} {interpolation:?}");
        }
    }
}

/// Texture coordinates at the edge of the fixed-point range (|u| · side ·
/// 256 near 2·10⁹): a triangle whose bounds prove every pixel in range
/// skips the span's range test, one whose bounds do not takes it, and a
/// span with a pixel out of range goes point by point. Every way must
/// draw per-pixel sampling's pixels, magnified (the kernel's λ = 0 plan)
/// and without mipmaps; and the automatic mode, whose shared λ takes the
/// same kernel, stays within its budget of them.
#[test]
fn coordinates_at_the_range_edge_draw_the_closures_pixels() {
    let mut rng = Rng::new(21);
    let (w, h) = (160u32, 100u32);
    let size = 64u32;
    let texels = (0..size * size).map(|_| (rng.next() as u32).to_le_bytes()).collect();
    let mut tex = Texture::from_texels(size, size, texels).unwrap();
    tex.generate_mipmaps(false);
    let edge = 2.0e9 / (256.0 * size as f32);
    let (mut differs, mut auto_px) = (0usize, 0usize);
    for case in 0..160 {
        let s = match case % 3 {
            0 => Sampler::with_filter(Filter::Linear),
            _ => Sampler::default(),
        };
        // Around the edge on either side, or well inside.
        let at = [0.995, 0.9995, 1.0005, 1.005, 0.5][(rng.next() % 5) as usize];
        let sign = if rng.next().is_multiple_of(2) { 1.0 } else { -1.0 };
        let base = [sign * edge * at, edge * 0.25];
        // Texels per pixel from magnified (0.05) to minified (4).
        let k = [0.05f32, 0.3, 1.0, 4.0][(rng.next() % 4) as usize] * w as f32 / size as f32;
        let verts: Vec<Vertex<2>> = triangle(&mut rng)
            .into_iter()
            .map(|v| {
                let uv = [base[0] + v.varyings[0] * k, base[1] + v.varyings[1] * k];
                Vertex::new(v.position, uv)
            })
            .collect();
        let rs = RasterState::new(w, h);
        let fs = FragmentState::default();
        let mut a = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut b = Surface::new(w, h, Format::Rgba8888).unwrap();
        draw_triangles_with(&mut a, None, &verts, &rs, &fs, Textured::new(&tex, &s)).unwrap();
        draw_triangles(&mut b, None, &verts, &rs, &fs, textured(&tex, &s)).unwrap();
        assert!(a.bytes() == b.bytes(), "case {case}: {s:?}, at {at}, k {k}");
        let mut c = Surface::new(w, h, Format::Rgba8888).unwrap();
        let st = draw_triangles_with(&mut c, None, &verts, &rs, &fs, Textured::auto(&tex, &s, 32.0)).unwrap();
        let worst = a
            .bytes()
            .iter()
            .zip(c.bytes())
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        assert!(worst <= 32, "case {case}: auto off by {worst}");
        differs += (a.bytes() != c.bytes()) as usize;
        auto_px += st.fragments as usize;
    }
    // The automatic mode took its shortcuts (not the exact path throughout).
    assert!(
        differs > 10 && auto_px > 100_000,
        "{differs} cases differ, {auto_px} pixels"
    );
}

/// The magnified-piece shortcut where it is closest to wrong: receding
/// quads whose texel-per-pixel scale crosses 1 inside the triangle, with a
/// linear magnification filter and a nearest minification one, so that a
/// bound off in the unsafe direction (a minified pixel taken as magnified)
/// changes pixels. The span shader must still draw per-pixel sampling's
/// pixels exactly.
#[test]
fn magnification_shortcut_at_the_boundary() {
    let mut rng = Rng::new(99);
    let (w, h) = (128u32, 96u32);
    for case in 0..300 {
        let size = [8u32, 16, 32, 64][(rng.next() % 4) as usize];
        let texels = (0..size * size).map(|_| (rng.next() as u32).to_le_bytes()).collect();
        let mut tex = Texture::from_texels(size, size, texels).unwrap();
        tex.generate_mipmaps(false);
        let mut s = Sampler::with_filter([Filter::Nearest, Filter::NearestMipmapNearest][(rng.next() % 2) as usize]);
        s.mag_filter = Filter::Linear;
        s.lod_mode = [LodMode::Exact, LodMode::MaxAbs][(rng.next() % 2) as usize];
        // Texels per pixel near 1 at the middle of the quad: its texture
        // coordinates span about (pixels / size) times `k`.
        let k = 0.6 + (rng.next() % 1000) as f32 / 1000.0;
        let span = w as f32 / size as f32 * k;
        let (wn, wf) = (1.0, 1.0 + (rng.next() % 300) as f32 / 100.0);
        let skew = (rng.next() % 200) as f32 / 100.0 - 1.0;
        let v = |x: f32, y: f32, ww: f32, uu: f32, vv: f32| Vertex::new([x * ww, y * ww, 0.5 * ww, ww], [uu, vv]);
        let verts = vec![
            v(-1.0, -1.0, wn, 0.0, 0.0),
            v(1.0, -1.0, wn, span, 0.0),
            v(1.0 + skew * 0.2, 1.0, wf, span, span * 0.75),
            v(-1.0, -1.0, wn, 0.0, 0.0),
            v(1.0 + skew * 0.2, 1.0, wf, span, span * 0.75),
            v(-1.0, 1.0, wf, 0.0, span * 0.75),
        ];
        let mut rs = RasterState::new(w, h);
        rs.interpolation = INTERPS[(rng.next() % 4) as usize];
        let fs = FragmentState::default();
        let mut a = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut c = Surface::new(w, h, Format::Rgba8888).unwrap();
        draw_triangles_with(&mut a, None, &verts, &rs, &fs, Textured::new(&tex, &s)).unwrap();
        draw_triangles(&mut c, None, &verts, &rs, &fs, raw(&tex, &s)).unwrap();
        assert!(
            a.bytes() == c.bytes(),
            "case {case}: {s:?} size {size} k {k} far w {wf} {:?}",
            rs.interpolation
        );
    }
}

/// A pixel's squared footprint along x and along y from its derivatives
/// `[∂u/∂x, ∂v/∂x, ∂u/∂y, ∂v/∂y]` scaled by the texture size: sums of
/// squares (GL's scale factor), or with `max_abs` the larger square.
fn footprint_parts([ux, vx, uy, vy]: [f32; 4], [su, sv]: [f64; 2], max_abs: bool) -> (f64, f64) {
    let (a, b, c, d) = (ux as f64 * su, vx as f64 * sv, uy as f64 * su, vy as f64 * sv);
    if max_abs {
        ((a * a).max(b * b), (c * c).max(d * d))
    } else {
        (a * a + b * b, c * c + d * d)
    }
}

/// A shader that checks `footprint_range` against the footprint each
/// pixel of the piece computes from its own derivatives. The range must
/// hold every pixel's ρ² (with the documented 1e-4 widening), and it must
/// be as tight as its construction promises: ρ² = N(x)/V(x)⁴ with V = 1/w,
/// and the range is [min N / max V⁴, max N / min V⁴] with each factor's
/// extreme exact. Varying 2 carries each vertex's w, so the shader reads
/// w(x) = 1/V(x) at every pixel and measures N and V itself.
struct FootprintChecker {
    scale: [f32; 2],
    max_abs: bool,
    /// Affine interpolation: V = 1 (varying 2 is then w interpolated
    /// linearly, not 1/V).
    affine: bool,
    pieces: usize,
    worst_tightness: f64,
}

impl SpanShader<3> for FootprintChecker {
    fn shade(&mut self, span: &SpanIn<'_, 3>, _out: &mut SpanOut<'_>) {
        let n = span.len();
        let Some([lo, hi]) = span.footprint_range([0, 1], self.scale, self.max_abs) else {
            return;
        };
        let (lo, hi) = (lo as f64, hi as f64);
        let mut v = [0f32; CHUNK];
        let (mut ux, mut uy, mut vx, mut vy) = ([0f32; CHUNK], [0f32; CHUNK], [0f32; CHUNK], [0f32; CHUNK]);
        span.varying_with_derivatives(0, &mut v, &mut ux, &mut uy);
        span.varying_with_derivatives(1, &mut v, &mut vx, &mut vy);
        let mut wv = [0f32; CHUNK];
        span.varying(2, &mut wv);
        let (su, sv) = (self.scale[0] as f64, self.scale[1] as f64);
        let (mut pmin, mut pmax) = (f64::MAX, 0f64);
        // Per pixel: V⁴, the x part and the y part of the numerator.
        let (mut v4, mut nx, mut ny) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..n {
            let (x2, y2) = footprint_parts([ux[i], vx[i], uy[i], vy[i]], [su, sv], self.max_abs);
            let rho2 = x2.max(y2);
            assert!(
                rho2 >= lo * (1.0 - 1e-3) && rho2 <= hi * (1.0 + 1e-3),
                "pixel {i} of {n}: rho² {rho2} outside [{lo}, {hi}]"
            );
            pmin = pmin.min(rho2);
            pmax = pmax.max(rho2);
            let q = if self.affine { 1.0 } else { (1.0 / wv[i] as f64).powi(4) };
            v4.push(q);
            nx.push(x2 * q);
            ny.push(y2 * q);
        }
        let fold = |s: &[f64], f: fn(f64, f64) -> f64, z: f64| s.iter().copied().fold(z, f);
        let (v4_min, v4_max) = (fold(&v4, f64::min, f64::MAX), fold(&v4, f64::max, 0.0));
        let num: Vec<f64> = nx.iter().zip(&ny).map(|(a, b)| a.max(*b)).collect();
        let (num_min, num_max) = (fold(&num, f64::min, f64::MAX), fold(&num, f64::max, 0.0));
        // The largest numerator sits at an end and V⁴ is extreme at the
        // ends: the upper bound is attained, up to f32 derivatives.
        let hi_ref = num_max / v4_min;
        let tol = 2e-3;
        assert!(
            (hi - hi_ref).abs() <= tol * hi_ref + 1e-30,
            "piece of {n}: upper bound {hi}, max N / min V⁴ = {hi_ref}"
        );
        // Lower bound: no lower than the smallest numerator the piece can
        // reach between its pixel centres over the largest V⁴. The x part
        // is constant along a row; the y part, in the sum form, is a
        // convex quadratic in x whose minimum between unit-spaced samples
        // lies at most A/4 below the smallest sample (A its x² coefficient,
        // half its second difference).
        let x_part = fold(&nx, f64::max, 0.0);
        let mut y_floor = 0.0;
        if !self.max_abs && n >= 3 {
            let a2 = (1..n - 1)
                .map(|i| (ny[i + 1] - 2.0 * ny[i] + ny[i - 1]) / 2.0)
                .fold(0.0, f64::max);
            y_floor = fold(&ny, f64::min, f64::MAX) - a2 / 4.0;
        } else if n == 1 {
            y_floor = ny[0];
        }
        let lo_floor = x_part.max(y_floor) / v4_max;
        assert!(
            lo >= lo_floor * (1.0 - tol) - 1e-6 * hi_ref,
            "piece of {n}: lower bound {lo} below {lo_floor}"
        );
        assert!(
            lo <= num_min / v4_max * (1.0 + tol) + 1e-30,
            "piece of {n}: lower bound {lo} above min N / max V⁴ = {}",
            num_min / v4_max
        );
        let t = (hi / pmax.max(1e-30)).max(pmin / lo.max(1e-30));
        self.worst_tightness = self.worst_tightness.max(t);
        self.pieces += 1;
    }
}

#[test]
fn footprint_ranges_bound_every_pixel() {
    let mut rng = Rng::new(21);
    let (w, h) = (48u32, 40u32);
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut checker = FootprintChecker {
        scale: [64.0, 32.0],
        max_abs: false,
        affine: false,
        pieces: 0,
        worst_tightness: 0.0,
    };
    for case in 0..400 {
        checker.max_abs = case % 2 == 1;
        checker.scale = [[64.0, 32.0], [1.0, 256.0], [512.0, 512.0]][case % 3];
        let mut tri = triangle(&mut rng);
        for v in &mut tri {
            v.varyings[2] = v.position[3];
        }
        let mut rs = RasterState::new(w, h);
        // Every fifth triangle affine: ρ² is then constant (V = 1).
        checker.affine = case % 5 == 4;
        if checker.affine {
            rs.interpolation = Interpolation::Affine;
        }
        draw_triangles_with(&mut fb, None, &tri, &rs, &FragmentState::default(), &mut checker).unwrap();
    }
    eprintln!(
        "{} pieces, worst tightness against the pixels {:.4}",
        checker.pieces, checker.worst_tightness
    );
    assert!(checker.pieces > 1000);
}

/// `lod_line` against every pixel's own λ (log2 of GL's scale factor
/// from its f32 derivatives, in f64): the model within its `error` at
/// every pixel (1e-5 more for the pixels' f32 derivatives), `bounds`
/// holding both, and the error not far above what the pixels show where
/// it is more than the f32 margin (so a bound that dropped a curvature
/// term, or halved one, fails here).
struct LodLineChecker {
    scale: [f32; 2],
    spans: usize,
    /// Spans whose λ_y line is in play.
    with_y: usize,
    /// The largest (seen deviation − margin) / (error − margin) over spans
    /// with an error well above the margin, and how many.
    tightest: f64,
    curved: usize,
}

impl SpanShader<2> for LodLineChecker {
    fn shade(&mut self, span: &SpanIn<'_, 2>, _out: &mut SpanOut<'_>) {
        let n = span.len();
        let Some(line) = span.lod_line([0, 1], self.scale) else {
            return;
        };
        assert!(line.error >= 1e-4 && line.error.is_finite(), "{line:?}");
        let mut v = [0f32; CHUNK];
        let (mut ux, mut uy, mut vx, mut vy) = ([0f32; CHUNK], [0f32; CHUNK], [0f32; CHUNK], [0f32; CHUNK]);
        span.varying_with_derivatives(0, &mut v, &mut ux, &mut uy);
        span.varying_with_derivatives(1, &mut v, &mut vx, &mut vy);
        let sc = [self.scale[0] as f64, self.scale[1] as f64];
        let [lo, hi] = line.bounds(n);
        let mut seen = 0f64;
        for i in 0..n {
            let (x2, y2) = footprint_parts([ux[i], vx[i], uy[i], vy[i]], sc, false);
            let exact = 0.5 * x2.max(y2).log2();
            let model = line.at(i) as f64;
            let off = (model - exact).abs();
            assert!(
                off <= line.error as f64 + 1e-5,
                "pixel {i} of {n}: model {model}, exact {exact}, error bound {}",
                line.error
            );
            for l in [exact, model] {
                assert!(
                    l >= lo as f64 - 1e-5 && l <= hi as f64 + 1e-5,
                    "{l} outside [{lo}, {hi}]"
                );
            }
            seen = seen.max(off);
        }
        if line.error > 2e-3 {
            self.tightest = self.tightest.max((seen - 1e-4) / (line.error as f64 - 1e-4));
            self.curved += 1;
        }
        self.with_y += usize::from(line.y[0] > f32::NEG_INFINITY);
        self.spans += 1;
    }
}

#[test]
fn lod_lines_hold_every_pixel_and_are_tight() {
    let mut rng = Rng::new(29);
    let (w, h) = (160u32, 120u32);
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut checker = LodLineChecker {
        scale: [64.0, 32.0],
        spans: 0,
        with_y: 0,
        tightest: 0.0,
        curved: 0,
    };
    for case in 0..300 {
        checker.scale = [[64.0, 32.0], [1.0, 256.0], [512.0, 512.0]][case % 3];
        let tri = uv_triangle(&mut rng);
        let mut rs = RasterState::new(w, h);
        if case % 7 == 6 {
            rs.interpolation = Interpolation::Affine;
        }
        draw_triangles_with(&mut fb, None, &tri, &rs, &FragmentState::default(), &mut checker).unwrap();
    }
    eprintln!(
        "{} spans, {} with λ_y, {} curved, tightest {:.3}",
        checker.spans, checker.with_y, checker.curved, checker.tightest
    );
    assert!(
        checker.spans > 3000 && checker.with_y > 500 && checker.curved > 100,
        "{} {} {}",
        checker.spans,
        checker.with_y,
        checker.curved
    );
    assert!(
        checker.tightest > 0.5,
        "the error bound is loose: {:.3}",
        checker.tightest
    );
}

/// `triangle_footprint_range` holds every pixel of its triangle, and every
/// piece's own range: it is the same for each span of a triangle (checked
/// across its spans), contains each pixel's ρ² from its own derivatives
/// (with the documented 1e-4 widening, 1e-3 allowed for f32 derivatives),
/// and contains the piece's `footprint_range`.
struct TriangleFootprintChecker {
    scale: [f32; 2],
    max_abs: bool,
    /// (triangle id, its range) of the last span.
    last: Option<(u32, [f32; 2])>,
    pixels: usize,
    spans: usize,
}

impl SpanShader<2> for TriangleFootprintChecker {
    fn shade(&mut self, span: &SpanIn<'_, 2>, _out: &mut SpanOut<'_>) {
        let n = span.len();
        let Some([lo, hi]) = span.triangle_footprint_range([0, 1], self.scale, self.max_abs) else {
            return;
        };
        if let Some((id, r)) = self.last {
            if id == span.triangle_id() {
                assert_eq!(r, [lo, hi], "one range for every span of a triangle");
            }
        }
        self.last = Some((span.triangle_id(), [lo, hi]));
        let (lo, hi) = (lo as f64, hi as f64);
        if let Some([plo, phi]) = span.footprint_range([0, 1], self.scale, self.max_abs) {
            assert!(
                lo <= plo as f64 * (1.0 + 1e-6) && hi >= phi as f64 * (1.0 - 1e-6),
                "piece [{plo}, {phi}] outside the triangle's [{lo}, {hi}]"
            );
        }
        let mut v = [0f32; CHUNK];
        let (mut ux, mut uy, mut vx, mut vy) = ([0f32; CHUNK], [0f32; CHUNK], [0f32; CHUNK], [0f32; CHUNK]);
        span.varying_with_derivatives(0, &mut v, &mut ux, &mut uy);
        span.varying_with_derivatives(1, &mut v, &mut vx, &mut vy);
        let (su, sv) = (self.scale[0] as f64, self.scale[1] as f64);
        for i in 0..n {
            let (x2, y2) = footprint_parts([ux[i], vx[i], uy[i], vy[i]], [su, sv], self.max_abs);
            let rho2 = x2.max(y2);
            assert!(
                rho2 >= lo * (1.0 - 1e-3) && rho2 <= hi * (1.0 + 1e-3),
                "pixel {i} of {n}: rho² {rho2} outside the triangle's [{lo}, {hi}]"
            );
        }
        self.pixels += n;
        self.spans += 1;
    }
}

#[test]
fn triangle_footprint_ranges_bound_every_pixel_and_piece() {
    let mut rng = Rng::new(23);
    let (w, h) = (48u32, 40u32);
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut checker = TriangleFootprintChecker {
        scale: [64.0, 32.0],
        max_abs: false,
        last: None,
        pixels: 0,
        spans: 0,
    };
    for case in 0..400 {
        checker.max_abs = case % 2 == 1;
        checker.scale = [[64.0, 32.0], [1.0, 256.0], [512.0, 512.0]][case % 3];
        let tri = uv_triangle(&mut rng);
        let mut rs = RasterState::new(w, h);
        if case % 5 == 4 {
            rs.interpolation = Interpolation::Affine;
        }
        draw_triangles_with(&mut fb, None, &tri, &rs, &FragmentState::default(), &mut checker).unwrap();
    }
    assert!(
        checker.spans > 1000 && checker.pixels > 10_000,
        "{} {}",
        checker.spans,
        checker.pixels
    );
}

/// A footprint whose ρ² is subnormal, lifted into the mip range by a large
/// LOD bias: the span sampler's branch-free log2 must renormalise as the
/// per-point one does.
#[test]
fn subnormal_footprints_under_a_large_bias() {
    let mut rng = Rng::new(17);
    let tex = texture(&mut rng);
    let (w, _) = tex.size();
    for bias in [60.0f32, 64.0, 66.0, 70.0] {
        let s = Sampler {
            lod_bias: bias,
            ..Sampler::default()
        };
        let n = 16;
        let u: Vec<f32> = (0..n).map(|i| 0.1 + 0.05 * i as f32).collect();
        let v: Vec<f32> = (0..n).map(|i| 0.7 - 0.03 * i as f32).collect();
        // ρ = g·size, ρ² between 1e-45 and 1e-38: subnormal in f32.
        let d: Vec<f32> = (0..n).map(|i| 1e-21 * (1.0 + i as f32) / w as f32).collect();
        let zero = vec![0.0f32; n];
        let mut got = vec![[0u8; 4]; n];
        tex.sample_grad_span_rgba8(&u, &v, [&d, &zero, &zero, &d], &s, &mut got);
        for i in 0..n {
            assert_eq!(
                got[i],
                tex.sample_rgba8(u[i], v[i], [d[i], 0.0, 0.0, d[i]], &s),
                "bias {bias}, point {i}"
            );
        }
    }
}

/// A texture whose first levels are not powers of two and whose last are
/// (12×12, 6×6, 3×3, 1×1): blends between a slow-wrap level and a
/// power-of-two one must take the per-point fixed-point path for both, as
/// `sample_lod_rgba8` does. Every λ from 0 to 3.5, both mip filters.
#[test]
fn span_sampling_across_non_power_of_two_and_power_of_two_levels() {
    let mut rng = Rng::new(19);
    let texels: Vec<[u8; 4]> = (0..144).map(|_| (rng.next() as u32).to_le_bytes()).collect();
    let mut tex = Texture::from_texels(12, 12, texels).unwrap();
    tex.generate_mipmaps(false);
    assert_eq!(tex.levels().len(), 4);
    for min_filter in [Filter::LinearMipmapLinear, Filter::NearestMipmapLinear] {
        let s = Sampler {
            min_filter,
            mag_filter: if min_filter == Filter::LinearMipmapLinear {
                Filter::Linear
            } else {
                Filter::Nearest
            },
            ..Sampler::default()
        };
        let n = 40;
        let u: Vec<f32> = (0..n).map(|i| 0.013 + 0.024 * i as f32).collect();
        let v: Vec<f32> = (0..n).map(|i| 0.9 - 0.021 * i as f32).collect();
        for k in 0..=14 {
            let lambda = k as f32 * 0.25;
            let mut got = vec![[0u8; 4]; n];
            tex.sample_lod_span_rgba8(&u, &v, lambda, &s, &mut got);
            let mut per_point = vec![[0u8; 4]; n];
            tex.sample_lambda_span_rgba8(&u, &v, &vec![lambda; n], &s, &mut per_point);
            assert_eq!(
                got, per_point,
                "{min_filter:?} at λ {lambda}: one λ against a λ per point"
            );
            for i in 0..n {
                assert_eq!(
                    got[i],
                    tex.sample_lod_rgba8(u[i], v[i], lambda, &s),
                    "{min_filter:?} at λ {lambda}, point {i}"
                );
            }
        }
    }
}

/// An 8 × 8 level of random texels (from `seed`) over levels of 4 × 4,
/// 2 × 2 and 1 × 1 texels, each one colour of `colours`.
fn random_over_one_colour_levels(seed: u64, colours: [[u8; 4]; 3]) -> Texture {
    let mut rng = Rng::new(seed);
    let level = |w: u32, texels: Vec<[u8; 4]>| rasterops::texture::Level {
        width: w,
        height: w,
        texels,
    };
    let mut levels = vec![level(8, (0..64).map(|_| (rng.next() as u32).to_le_bytes()).collect())];
    for (k, c) in colours.into_iter().enumerate() {
        let w = 4 >> k;
        levels.push(level(w, vec![c; (w * w) as usize]));
    }
    Texture::from_levels(levels).unwrap()
}

/// A chain whose level 0 varies and whose levels 1 to 3 are each one
/// colour (a pattern's far levels): at every λ from −1 to 4.5 the span
/// sampler at one λ, which returns one colour where the levels it reads
/// are uniform, gives what the general per-point plan gives, for every
/// mip filter and wrap.
#[test]
fn one_colour_levels_sample_as_their_texels_do() {
    let tex = random_over_one_colour_levels(29, [[200, 10, 60, 255], [90, 140, 30, 128], [5, 250, 120, 0]]);
    let n = 24;
    let u: Vec<f32> = (0..n).map(|i| -0.7 + 0.11 * i as f32).collect();
    let v: Vec<f32> = (0..n).map(|i| 1.3 - 0.07 * i as f32).collect();
    for min_filter in [
        Filter::NearestMipmapNearest,
        Filter::LinearMipmapNearest,
        Filter::NearestMipmapLinear,
        Filter::LinearMipmapLinear,
    ] {
        for wrap in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
            let s = Sampler {
                min_filter,
                wrap_s: wrap,
                wrap_t: wrap,
                ..Sampler::default()
            };
            for k in 0..=55 {
                let lambda = -1.0 + k as f32 * 0.1;
                let mut got = vec![[0u8; 4]; n];
                tex.sample_lod_span_rgba8(&u, &v, lambda, &s, &mut got);
                let mut want = vec![[0u8; 4]; n];
                tex.sample_lambda_span_rgba8(&u, &v, &vec![lambda; n], &s, &mut want);
                assert_eq!(got, want, "{min_filter:?} {wrap:?} at λ {lambda}");
            }
        }
    }
}

/// The flat tail: levels 1 to 3 one colour, level 0 random. A triangle or
/// a piece whose λ provably lies at or above level 1 (plus 1/64) is that
/// colour without sampling; just below it blends in level 0. On a
/// screen-filling quad (long pieces) and on a grid of 8 × 8-pixel cells
/// (short spans: the triangle's bound), at constant λ just inside and
/// just outside, the span shader gives the per-fragment closure's pixels.
#[test]
fn flat_tail_pixels_match_the_closure_just_inside_and_outside() {
    let c = [90, 140, 30, 255];
    let tex = random_over_one_colour_levels(31, [c; 3]);
    let (w, h) = (64u32, 48u32);
    let rs = RasterState::new(w, h);
    let fs = FragmentState::default();
    for lod_mode in [LodMode::Exact, LodMode::MaxAbs] {
        let s = Sampler {
            lod_mode,
            ..Sampler::default()
        };
        for (lambda, inside) in [(1.03f32, true), (0.95, false)] {
            // u, v advance 2^λ texels of level 0 per pixel: λ everywhere.
            let k = 2f32.powf(lambda) / 8.0;
            let (quad, grid) = (
                common::screen_mesh(w, h, k, None),
                common::screen_mesh(w, h, k, Some(8)),
            );
            for (name, mesh) in [("quad", &quad), ("grid", &grid)] {
                let mut a = Surface::new(w, h, Format::Rgba8888).unwrap();
                let mut b = Surface::new(w, h, Format::Rgba8888).unwrap();
                draw_triangles_with(&mut a, None, mesh, &rs, &fs, Textured::new(&tex, &s)).unwrap();
                draw_triangles(&mut b, None, mesh, &rs, &fs, textured(&tex, &s)).unwrap();
                let what = format!("{name} {lod_mode:?} at λ {lambda}");
                assert!(a.bytes() == b.bytes(), "{what}: span shader against the closure");
                let flat_px = a.bytes().chunks(4).filter(|p| *p == c).count();
                let all = (w * h) as usize;
                if inside {
                    assert_eq!(flat_px, all, "{what}: the flat colour everywhere");
                } else {
                    assert!(
                        flat_px < all / 2,
                        "{what}: level 0 blended in ({flat_px} of {all} flat)"
                    );
                }
            }
        }
    }
}

/// Per-pixel sampling with the quad's derivatives (those at its top-left
/// pixel), no shortcut: what `Textured::quad_lod` must draw.
fn quad<'t>(tex: &'t Texture, s: &'t Sampler) -> impl FnMut(&FragmentIn<'_, 2>) -> Option<[u8; 4]> + 't {
    move |f| {
        let (dx, dy) = f.quad_derivatives();
        Some(tex.sample_rgba8(f.varyings[0], f.varyings[1], [dx[0], dx[1], dy[0], dy[1]], s))
    }
}

#[test]
fn quad_lod_span_shader_draws_the_quad_closures_pixels() {
    let mut rng = Rng::new(31);
    let (w, h) = (161u32, 97u32);
    let mut differs_from_exact = 0;
    for case in 0..150 {
        let tex = texture(&mut rng);
        let s = sampler(&mut rng);
        let mut verts: Vec<Vertex<2>> = Vec::new();
        for _ in 0..1 + rng.next() % 3 {
            for v in triangle(&mut rng) {
                let k = 1.0 + (rng.next() % 8) as f32;
                verts.push(Vertex::new(v.position, [v.varyings[0] * k, v.varyings[1] * k]));
            }
        }
        let mut rs = RasterState::new(w, h);
        rs.interpolation = INTERPS[(rng.next() % 4) as usize];
        let fs = FragmentState::default();
        let mut a = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut b = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut c = Surface::new(w, h, Format::Rgba8888).unwrap();
        draw_triangles_with(&mut a, None, &verts, &rs, &fs, Textured::new(&tex, &s).quad_lod()).unwrap();
        draw_triangles(&mut b, None, &verts, &rs, &fs, quad(&tex, &s)).unwrap();
        assert!(
            a.bytes() == b.bytes(),
            "case {case}: {s:?} {:?} {:?}",
            tex.size(),
            rs.interpolation
        );
        draw_triangles(&mut c, None, &verts, &rs, &fs, raw(&tex, &s)).unwrap();
        differs_from_exact += usize::from(a.bytes() != c.bytes());
    }
    // The quads' LOD is another method: it must show somewhere.
    assert!(
        differs_from_exact > 10,
        "{differs_from_exact} cases differ from the exact LOD"
    );
}
