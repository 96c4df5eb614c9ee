//! Textures and samplers against independent references: a naive box
//! filter for the mip chain, the GL wrap formulas, the LOD formula on
//! known derivatives, and a dEQP-style interval reference in f64 for
//! filtered samples.
#![allow(clippy::needless_range_loop)]

use crate::common;
use common::Rng;
use rasterops::texture::*;

fn random_texture(rng: &mut Rng, w: u32, h: u32) -> Texture {
    let t: Vec<[u8; 4]> = (0..w * h).map(|_| (rng.next() as u32).to_le_bytes()).collect();
    Texture::from_texels(w, h, t).unwrap()
}

#[test]
fn mip_chain_is_the_naive_box_filter_and_adds_a_third() {
    let mut rng = Rng::new(1);
    let mut t = random_texture(&mut rng, 64, 32);
    t.generate_mipmaps(false);
    let l = t.levels();
    let sizes: Vec<(u32, u32)> = l.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, vec![(64, 32), (32, 16), (16, 8), (8, 4), (4, 2), (2, 1), (1, 1)]);
    for k in 1..l.len() {
        let (p, c) = (&l[k - 1], &l[k]);
        for y in 0..c.height {
            for x in 0..c.width {
                for ch in 0..4 {
                    // 2x2 average, or 2x1 where the previous level is 1 high.
                    let get = |xx: u32, yy: u32| {
                        p.texels[(yy.min(p.height - 1) * p.width + xx.min(p.width - 1)) as usize][ch] as f64
                    };
                    let (x2, y2) = (2 * x, 2 * y);
                    let vals: Vec<f64> = if p.height == 1 {
                        vec![get(x2, 0), get(x2 + 1, 0)]
                    } else {
                        vec![get(x2, y2), get(x2 + 1, y2), get(x2, y2 + 1), get(x2 + 1, y2 + 1)]
                    };
                    let want = (vals.iter().sum::<f64>() / vals.len() as f64).round() as u8;
                    let got = c.texels[(y * c.width + x) as usize][ch];
                    assert!(got.abs_diff(want) <= 1, "level {k} ({x},{y}) ch {ch}: {got} vs {want}");
                }
            }
        }
    }
    let total: usize = l.iter().map(|l| l.texels.len()).sum();
    let extra = total as f64 / l[0].texels.len() as f64 - 1.0;
    assert!((extra - 1.0 / 3.0).abs() < 0.02, "mip storage adds {extra}");
    // Non-power-of-two sizes halve rounding down, to 1x1.
    let mut npot = random_texture(&mut rng, 13, 7);
    npot.generate_mipmaps(true);
    let s: Vec<(u32, u32)> = npot.levels().iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(s, vec![(13, 7), (6, 3), (3, 1), (1, 1)]);
}

#[test]
fn wrap_modes_at_the_boundaries() {
    // GL 4.6 §8.14.2, written out: mirror(a) = a ≥ 0 ? a : −(1 + a).
    let mirror = |a: i64| if a >= 0 { a } else { -(1 + a) };
    for size in [1u32, 2, 5, 8] {
        let n = size as i64;
        for i in -3 * n - 2..3 * n + 2 {
            assert_eq!(wrap_index(i, size, Wrap::Repeat), Some(((i % n + n) % n) as u32));
            assert_eq!(wrap_index(i, size, Wrap::ClampToEdge), Some(i.max(0).min(n - 1) as u32));
            let want_b = if (0..n).contains(&i) { Some(i as u32) } else { None };
            assert_eq!(wrap_index(i, size, Wrap::ClampToBorder), want_b);
            let m = (n - 1) - mirror(((i % (2 * n)) + 2 * n) % (2 * n) - n);
            assert_eq!(
                wrap_index(i, size, Wrap::MirroredRepeat),
                Some(m as u32),
                "size {size} i {i}"
            );
        }
    }
    // Through the sampler: u just outside [0, 1] at the border colour.
    let t = Texture::from_texels(2, 1, vec![[255, 0, 0, 255], [0, 255, 0, 255]]).unwrap();
    let mut s = Sampler::with_filter(Filter::Nearest);
    s.wrap_s = Wrap::ClampToBorder;
    s.border = [0.0, 0.0, 1.0, 1.0];
    assert_eq!(t.sample(-0.01, 0.5, [0.0; 4], &s), [0.0, 0.0, 1.0, 1.0]);
    assert_eq!(t.sample(0.99, 0.5, [0.0; 4], &s), [0.0, 1.0, 0.0, 1.0]);
    s.wrap_s = Wrap::Repeat;
    assert_eq!(t.sample(1.01, 0.5, [0.0; 4], &s), [1.0, 0.0, 0.0, 1.0]);
}

#[test]
fn lod_and_filter_selection_on_known_derivatives() {
    let t = {
        let mut t = Texture::from_texels(256, 256, vec![[0; 4]; 256 * 256]).unwrap();
        t.generate_mipmaps(false);
        t
    };
    let s = Sampler::default();
    // 4 texels per pixel in x: λ = 2; 0.5 texels: λ = −1 (magnification).
    assert!((t.lod(4.0 / 256.0, 0.0, 0.0, 1.0 / 256.0, &s) - 2.0).abs() < 1e-5);
    assert!((t.lod(0.5 / 256.0, 0.0, 0.0, 0.5 / 256.0, &s) + 1.0).abs() < 1e-5);
    // Euclidean: (3, 4) texels → ρ = 5.
    assert!((t.lod(3.0 / 256.0, 4.0 / 256.0, 0.0, 0.0, &s) - 5f32.log2()).abs() < 1e-5);
    // Max-of-abs: ρ = 4.
    let ma = Sampler {
        lod_mode: LodMode::MaxAbs,
        ..s
    };
    assert!((t.lod(3.0 / 256.0, 4.0 / 256.0, 0.0, 0.0, &ma) - 2.0).abs() < 1e-5);
    // Bias and clamps.
    let b = Sampler {
        lod_bias: 1.0,
        max_lod: 2.5,
        ..s
    };
    assert!((t.lod(4.0 / 256.0, 0.0, 0.0, 0.0, &b) - 2.5).abs() < 1e-5);
    // Level selection: a chain whose level k is the flat colour k·10 tells
    // which level a filter read.
    let levels: Vec<Level> = (0..7u32)
        .map(|k| {
            let (w, h) = ((64 >> k).max(1), (64 >> k).max(1));
            Level {
                width: w,
                height: h,
                texels: vec![[k as u8 * 10, 0, 0, 255]; (w * h) as usize],
            }
        })
        .collect();
    let flat = Texture::from_levels(levels).unwrap();
    let read = |lambda: f32, f: Filter| {
        let s = Sampler {
            min_filter: f,
            mag_filter: Filter::Nearest,
            ..Default::default()
        };
        flat.sample_lod(0.3, 0.7, lambda, &s)[0] * 255.0
    };
    // GL: d = 0 for λ ≤ ½, else ⌈λ + ½⌉ − 1, clamped to the last level.
    for (lambda, level) in [
        (0.4f32, 0u8),
        (0.6, 1),
        (1.49, 1),
        (1.5, 1),
        (1.51, 2),
        (2.2, 2),
        (9.0, 6),
    ] {
        assert_eq!(
            (read(lambda, Filter::NearestMipmapNearest) / 10.0).round() as u8,
            level,
            "λ {lambda}"
        );
    }
    // Trilinear blends the two levels around λ: 2.25 → 0.75·20 + 0.25·30.
    assert!((read(2.25, Filter::LinearMipmapLinear) - 22.5).abs() < 0.01);
    // Past the last level, the last level.
    assert!((read(7.5, Filter::LinearMipmapLinear) - 60.0).abs() < 0.01);
    // λ ≤ 0 is magnification: level 0 whatever the min filter.
    assert_eq!(read(-1.0, Filter::LinearMipmapLinear), 0.0);
}

/// f64 reference sampler (GL formulas), for the interval check.
fn ref_fetch(l: &Level, i: i64, j: i64, s: &Sampler) -> [f64; 4] {
    match (wrap_index(i, l.width, s.wrap_s), wrap_index(j, l.height, s.wrap_t)) {
        (Some(x), Some(y)) => l.texels[(y * l.width + x) as usize].map(|c| c as f64 / 255.0),
        _ => s.border.map(|c| c as f64),
    }
}

fn ref_level(l: &Level, u: f64, v: f64, linear: bool, s: &Sampler) -> [f64; 4] {
    if !linear {
        return ref_fetch(
            l,
            (u * l.width as f64).floor() as i64,
            (v * l.height as f64).floor() as i64,
            s,
        );
    }
    let (x, y) = (u * l.width as f64 - 0.5, v * l.height as f64 - 0.5);
    let (i, j) = (x.floor(), y.floor());
    let (a, b) = (x - i, y - j);
    let (i, j) = (i as i64, j as i64);
    let t = [
        ref_fetch(l, i, j, s),
        ref_fetch(l, i + 1, j, s),
        ref_fetch(l, i, j + 1, s),
        ref_fetch(l, i + 1, j + 1, s),
    ];
    std::array::from_fn(|k| {
        (1.0 - a) * (1.0 - b) * t[0][k] + a * (1.0 - b) * t[1][k] + (1.0 - a) * b * t[2][k] + a * b * t[3][k]
    })
}

fn ref_sample(t: &Texture, u: f64, v: f64, lambda: f64, s: &Sampler) -> [f64; 4] {
    let l = t.levels();
    let top = (l.len() - 1) as f64;
    if lambda <= 0.0 {
        return ref_level(&l[0], u, v, s.mag_filter == Filter::Linear, s);
    }
    match s.min_filter {
        Filter::Nearest => ref_level(&l[0], u, v, false, s),
        Filter::Linear => ref_level(&l[0], u, v, true, s),
        Filter::NearestMipmapNearest | Filter::LinearMipmapNearest => {
            let d = if lambda <= 0.5 {
                0.0
            } else {
                (lambda + 0.5).ceil() - 1.0
            }
            .min(top);
            ref_level(&l[d as usize], u, v, s.min_filter == Filter::LinearMipmapNearest, s)
        }
        _ => {
            let lin = s.min_filter == Filter::LinearMipmapLinear;
            let lam = lambda.min(top);
            let d1 = lam.floor();
            let f = lam - d1;
            let a = ref_level(&l[d1 as usize], u, v, lin, s);
            if d1 >= top {
                return a;
            }
            let b = ref_level(&l[d1 as usize + 1], u, v, lin, s);
            std::array::from_fn(|k| a[k] * (1.0 - f) + b[k] * f)
        }
    }
}

#[test]
fn filtered_samples_lie_inside_the_allowed_interval() {
    // dEQP's way: the spec allows any ρ between the largest derivative
    // component and their sum, and finite coordinate precision; the
    // reference collects every result over that range and the sample
    // must fall inside (plus one 8-bit step).
    let mut rng = Rng::new(77);
    let mut t = random_texture(&mut rng, 32, 16);
    t.generate_mipmaps(false);
    let filters = Filter::ALL;
    let wraps = Wrap::ALL;
    let mut checked = 0;
    for _ in 0..3000 {
        let f = filters[(rng.next() % 6) as usize];
        let mut s = Sampler::with_filter(f);
        s.wrap_s = wraps[(rng.next() % 4) as usize];
        s.wrap_t = wraps[(rng.next() % 4) as usize];
        s.border = [0.2, 0.4, 0.6, 0.8];
        let r = |rng: &mut Rng| (rng.next() % 100_000) as f64 / 100_000.0;
        let (u, v) = (r(&mut rng) * 3.0 - 1.0, r(&mut rng) * 3.0 - 1.0);
        let scale = 2f64.powf(r(&mut rng) * 8.0 - 3.0) / 32.0;
        let d = [
            scale * (r(&mut rng) - 0.5),
            scale * (r(&mut rng) - 0.5),
            scale * (r(&mut rng) - 0.5),
            scale * (r(&mut rng) - 0.5),
        ];
        let got = t.sample(u as f32, v as f32, d.map(|x| x as f32), &s);
        // The fixed-point path: the same interval, widened by one more
        // 8-bit step for its 1/256 weights and its rounding to 8 bits.
        let got8 = t.sample_rgba8(u as f32, v as f32, d.map(|x| x as f32), &s);
        let (w, h) = (32.0, 16.0);
        let (ux, vx, uy, vy) = (d[0] * w, d[1] * h, d[2] * w, d[3] * h);
        let lo = ux.abs().max(vx.abs()).max(uy.abs()).max(vy.abs());
        let hi = ux.abs() + vx.abs() + uy.abs() + vy.abs();
        let (lmin, lmax) = (lo.log2(), hi.log2());
        let mut min = [f64::MAX; 4];
        let mut max = [f64::MIN; 4];
        // Coordinates within 2^-8 texel of the given ones.
        let eps = 1.0 / 256.0;
        for k in 0..=32 {
            let lambda = lmin + (lmax - lmin) * k as f64 / 32.0;
            for (du, dv) in [(0.0, 0.0), (-eps, 0.0), (eps, 0.0), (0.0, -eps), (0.0, eps)] {
                let c = ref_sample(&t, u + du / w, v + dv / h, lambda, &s);
                for i in 0..4 {
                    min[i] = min[i].min(c[i]);
                    max[i] = max[i].max(c[i]);
                }
            }
        }
        for i in 0..4 {
            let g = got[i] as f64;
            assert!(
                g >= min[i] - 1.0 / 255.0 && g <= max[i] + 1.0 / 255.0,
                "{f:?} {s:?} u {u} v {v} d {d:?}: {g} not in [{}, {}]",
                min[i],
                max[i]
            );
            let g8 = got8[i] as f64 / 255.0;
            assert!(
                g8 >= min[i] - 2.0 / 255.0 && g8 <= max[i] + 2.0 / 255.0,
                "fixed point {f:?} {s:?} u {u} v {v} d {d:?}: {g8} not in [{}, {}]",
                min[i],
                max[i]
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 3000);
}

#[test]
fn cube_face_selection_follows_the_gl_table_with_ties() {
    // GL 4.6 Table 8.19, typed in: face, sc, tc, ma for each major axis.
    let table = |d: [f32; 3]| -> (CubeFace, f32, f32, f32) {
        let [x, y, z] = d;
        let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
        // Ties: z over y over x.
        if az >= ay && az >= ax {
            if z >= 0.0 {
                (CubeFace::PosZ, x, -y, az)
            } else {
                (CubeFace::NegZ, -x, -y, az)
            }
        } else if ay >= ax {
            if y >= 0.0 {
                (CubeFace::PosY, x, z, ay)
            } else {
                (CubeFace::NegY, x, -z, ay)
            }
        } else if x >= 0.0 {
            (CubeFace::PosX, -z, -y, ax)
        } else {
            (CubeFace::NegX, z, -y, ax)
        }
    };
    let mut rng = Rng::new(6);
    let mut dirs: Vec<[f32; 3]> = (0..5000)
        .map(|_| {
            [
                (rng.next() % 2001) as f32 / 1000.0 - 1.0,
                (rng.next() % 2001) as f32 / 1000.0 - 1.0,
                (rng.next() % 2001) as f32 / 1000.0 - 1.0,
            ]
        })
        .collect();
    // Exact ties and edges and corners.
    for a in [-1.0f32, 1.0] {
        for b in [-1.0f32, 1.0, 0.0, 0.5] {
            dirs.push([a, a, b]);
            dirs.push([a, b, a]);
            dirs.push([b, a, a]);
            dirs.push([a, a, a]);
        }
    }
    for d in dirs {
        if d == [0.0; 3] {
            continue;
        }
        let (face, sc, tc, ma) = table(d);
        let (f, s, t) = cube_face(d).unwrap();
        assert_eq!(f, face, "{d:?}");
        assert!((s - (0.5 * sc / ma + 0.5)).abs() < 1e-6 && (t - (0.5 * tc / ma + 0.5)).abs() < 1e-6);
        assert!((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t));
    }
    // Ties, spelled out: |x| = |y| = |z| goes to z; |x| = |y| > |z| to y.
    assert_eq!(cube_face([1.0, 1.0, 1.0]).unwrap().0, CubeFace::PosZ);
    assert_eq!(cube_face([1.0, -1.0, 0.5]).unwrap().0, CubeFace::NegY);
    assert_eq!(cube_face([-1.0, 0.2, 0.3]).unwrap().0, CubeFace::NegX);
    assert!(cube_face([0.0; 3]).is_none() && cube_face([f32::NAN, 0.0, 1.0]).is_none());
}

#[test]
fn cube_faces_meet_at_their_edges() {
    // Two directions a hair either side of the +x/+z edge land on adjacent
    // texels of the two faces' shared edge: s = 1 on +z meets s = 0 on +x
    // (the seam that cube-map filtering must handle), same t.
    for t in [-0.8f32, -0.3, 0.0, 0.4, 0.9] {
        let (fa, sa, ta) = cube_face([1.0, t, 1.0 + 1e-4]).unwrap();
        let (fb, sb, tb) = cube_face([1.0 + 1e-4, t, 1.0]).unwrap();
        assert_eq!((fa, fb), (CubeFace::PosZ, CubeFace::PosX));
        assert!((sa - 1.0).abs() < 1e-3 && sb.abs() < 1e-3, "{sa} {sb}");
        assert!((ta - tb).abs() < 1e-3);
    }
}

#[test]
fn sphere_map_gl_and_lecture_agree_and_reflect_is_a_mirror() {
    let mut rng = Rng::new(13);
    let unit = |rng: &mut Rng| loop {
        let v = [
            (rng.next() % 2001) as f32 / 1000.0 - 1.0,
            (rng.next() % 2001) as f32 / 1000.0 - 1.0,
            (rng.next() % 2001) as f32 / 1000.0 - 1.0,
        ];
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if l > 0.1 {
            return [v[0] / l, v[1] / l, v[2] / l];
        }
    };
    for _ in 0..5000 {
        let (u, n) = (unit(&mut rng), unit(&mut rng));
        // reflect keeps length and flips the normal component.
        let r = reflect(u, n);
        let dn = |a: [f32; 3]| a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
        assert!((dn(r) + dn(u)).abs() < 1e-5);
        assert!(((r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt() - 1.0).abs() < 1e-5);
        // Skip the sphere map's singular direction (r pointing away, m = 0).
        if (r[2] + 1.0).abs() < 1e-3 && r[0].abs() < 1e-3 {
            continue;
        }
        let (s, t) = sphere_map_gl(u, n);
        // The lecture's frame: e′ from the point to the eye, z into the scene.
        let flip = |a: [f32; 3]| [a[0], a[1], -a[2]];
        let e = flip([-u[0], -u[1], -u[2]]);
        let (s2, t2) = sphere_map_lecture(e, flip(n));
        assert!(
            (s - s2).abs() < 1e-4 && (t - t2).abs() < 1e-4,
            "u {u:?} n {n:?}: GL ({s}, {t}) lecture ({s2}, {t2})"
        );
        assert!((-1e-6..=1.0 + 1e-6).contains(&s) && (-1e-6..=1.0 + 1e-6).contains(&t));
    }
    // The centre of the map is the direction straight back at the viewer.
    let (s, t) = sphere_map_gl([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]);
    assert!((s - 0.5).abs() < 1e-6 && (t - 0.5).abs() < 1e-6);
}

#[test]
fn two_part_mappings_invert_their_parametrisations() {
    use std::f64::consts::PI;
    for i in 0..40 {
        for j in 1..40 {
            let (s, t) = (i as f64 / 40.0, j as f64 / 40.0);
            // Cylinder of height 2 from y = −1, radius 0.7.
            let a = s * 2.0 * PI;
            let p = [(0.7 * a.cos()) as f32, (-1.0 + 2.0 * t) as f32, (-0.7 * a.sin()) as f32];
            let (cs, ct) = cylinder_map(p, -1.0, 1.0);
            assert!(
                (cs as f64 - s).abs() < 1e-5 && (ct as f64 - t).abs() < 1e-5,
                "cylinder {s} {t}: {cs} {ct}"
            );
            // Sphere of radius 2: colatitude t·π.
            let th = t * PI;
            let q = [
                (2.0 * th.sin() * a.cos()) as f32,
                (2.0 * th.cos()) as f32,
                (-2.0 * th.sin() * a.sin()) as f32,
            ];
            let (ss, st) = sphere_map_uv(q);
            assert!(
                (ss as f64 - s).abs() < 1e-5 && (st as f64 - t).abs() < 1e-5,
                "sphere {s} {t}: {ss} {st}"
            );
        }
    }
    // Box: the +z face's centre and corners.
    assert_eq!(box_map([0.0, 0.0, 3.0]), Some((4, 0.5, 0.5)));
    let (f, s, t) = box_map([1.0, 1.0, 1.5]).unwrap();
    assert_eq!(f, 4);
    assert!((s - (0.5 / 1.5 + 0.5)).abs() < 1e-6 && (t - (-0.5 / 1.5 + 0.5)).abs() < 1e-6);
}

#[test]
fn per_quad_derivatives_are_shared_by_the_quad() {
    use rasterops::fragment::FragmentState;
    use rasterops::raster::*;
    use rasterops::{Format, Surface};
    let (w, h) = (16u32, 16u32);
    let proj = Mat4::perspective(1.0, 1.0, 0.5, 50.0);
    let c = [(-2.0f32, -1.0f32, -1.0f32), (2.0, -1.0, -1.0), (0.0, -1.0, -20.0)];
    let v: Vec<Vertex<2>> = c
        .iter()
        .map(|p| Vertex::new(proj.apply([p.0, p.1, p.2, 1.0]), [p.0, p.2]))
        .collect();
    let mut quad = std::collections::HashMap::new();
    let mut differs = false;
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    draw_triangles(
        &mut fb,
        None,
        &v,
        &RasterState::new(w, h),
        &FragmentState::default(),
        |f| {
            let q = f.quad_derivatives();
            let e = quad.entry((f.x / 2, f.y / 2)).or_insert(q);
            assert_eq!(*e, q, "one derivative per 2x2 quad");
            differs |= f.derivatives() != q;
            Some([0; 4])
        },
    )
    .unwrap();
    assert!(
        differs,
        "per-pixel derivatives vary inside quads on a perspective floor"
    );
}

#[test]
fn cube_map_lod_from_derivatives_and_seams_measured() {
    // Faces whose texels are a smooth function of direction: colour =
    // (d + 1)/2 for the direction through the texel centre. Across a face
    // edge the two faces' samples must agree to within what one texel of
    // the function changes (the seam of non-seamless filtering).
    let n = 32u32;
    let dir = |f: usize, s: f32, t: f32| -> [f32; 3] {
        let (sc, tc) = (2.0 * s - 1.0, 2.0 * t - 1.0);
        match f {
            0 => [1.0, -tc, -sc],
            1 => [-1.0, -tc, sc],
            2 => [sc, 1.0, tc],
            3 => [sc, -1.0, -tc],
            4 => [sc, -tc, 1.0],
            _ => [-sc, -tc, -1.0],
        }
    };
    let face = |f: usize| {
        let t: Vec<[u8; 4]> = (0..n * n)
            .map(|i| {
                let d = dir(f, ((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32);
                let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                [
                    ((d[0] / l + 1.0) * 127.5) as u8,
                    ((d[1] / l + 1.0) * 127.5) as u8,
                    ((d[2] / l + 1.0) * 127.5) as u8,
                    255,
                ]
            })
            .collect();
        let mut tex = Texture::from_texels(n, n, t).unwrap();
        tex.generate_mipmaps(false);
        tex
    };
    let cube = CubeMap {
        faces: [face(0), face(1), face(2), face(3), face(4), face(5)],
    };
    let s = Sampler::default();
    // Each face's table maps back to itself.
    for f in 0..6 {
        let (got, ..) = cube_face(dir(f, 0.3, 0.6)).unwrap();
        assert_eq!(got as usize, f);
    }
    let mut worst = 0f32;
    for k in 1..20 {
        let t = -0.9 + k as f32 * 0.09;
        let a = cube.sample([1.0, t, 1.0 + 1e-3], 0.0, &s);
        let b = cube.sample([1.0 + 1e-3, t, 1.0], 0.0, &s);
        for c in 0..3 {
            worst = worst.max((a[c] - b[c]).abs());
        }
    }
    // One texel of this function changes a channel by at most ~π/(4n).
    eprintln!(
        "worst colour jump across the +x/+z seam: {worst:.4} (one texel ~ {:.4})",
        std::f32::consts::PI / (4.0 * n as f32)
    );
    assert!(
        worst <= 2.0 * std::f32::consts::PI / (4.0 * n as f32) + 2.0 / 255.0,
        "seam {worst}"
    );
    // LOD from direction derivatives: a footprint of 4 texels picks λ ≈ 2.
    let texel = 2.0 / n as f32; // face coordinate span per texel, in direction units at the centre
    let d = [0.0, 0.0, 1.0];
    let coarse = cube.sample_grad(d, [4.0 * texel, 0.0, 0.0], [0.0, 4.0 * texel, 0.0], &s);
    let direct = cube.sample(d, 2.0, &s);
    for c in 0..4 {
        assert!((coarse[c] - direct[c]).abs() < 2.0 / 255.0, "{coarse:?} {direct:?}");
    }
}

#[test]
fn anisotropy_past_the_limit_acts_as_sixteen() {
    // A huge max_anisotropy on a very anisotropic footprint must not ask
    // for billions of probes (it once did, through the fuzzer's floats).
    let mut tex = Texture::from_texels(8, 8, (0..64u32).map(|i| [(i * 4) as u8, 0, 0, 255]).collect()).unwrap();
    tex.generate_mipmaps(false);
    let s = |a: f32| Sampler {
        max_anisotropy: a,
        ..Sampler::default()
    };
    let d = [1e3, 0.0, 0.0, 1e-30];
    for a in [1e30, f32::INFINITY, 17.0] {
        assert_eq!(tex.sample(0.3, 0.6, d, &s(a)), tex.sample(0.3, 0.6, d, &s(16.0)), "{a}");
    }
}

#[test]
fn coordinates_past_i64_sample_without_overflow() {
    // The fuzzer's find: u = 1e30 saturates the texel index at i64::MAX,
    // and its right-hand neighbour must not overflow (overflow checks are
    // on in debug builds and in the fuzzer).
    let mut tex = Texture::from_texels(4, 4, vec![[9, 9, 9, 255]; 16]).unwrap();
    tex.generate_mipmaps(false);
    for wrap in [
        Wrap::Repeat,
        Wrap::MirroredRepeat,
        Wrap::ClampToEdge,
        Wrap::ClampToBorder,
    ] {
        let s = Sampler {
            wrap_s: wrap,
            wrap_t: wrap,
            ..Sampler::with_filter(Filter::Linear)
        };
        for u in [1e30f32, -1e30, 9.3e18, -9.3e18] {
            let c = tex.sample(u, u, [0.0; 4], &s);
            assert!(
                c.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)),
                "{wrap:?} {u}: {c:?}"
            );
            let _ = tex.sample_rgba8(u, u, [0.0; 4], &s);
        }
    }
}

/// The channel range covers every texel of every level: an extreme value
/// in the last texel of a level (past the first `w + h` texels) counts.
#[test]
fn channel_range_sees_the_last_texel() {
    let mut t = vec![[100u8, 100, 100, 255]; 16 * 16];
    assert_eq!(Texture::from_texels(16, 16, t.clone()).unwrap().channel_range(), 0);
    t[16 * 16 - 1] = [100, 100, 190, 255];
    let tex = Texture::from_texels(16, 16, t).unwrap();
    // Level 0 holds 100 and 190; the mips average them, so 90 is the range.
    assert_eq!(tex.channel_range(), 90);
}

/// The RGBA8 sampler with anisotropic filtering takes the probes of
/// EXT_texture_filter_anisotropic (N = min(⌈ρ_max/ρ_min⌉, max), evenly
/// along the major axis, each at λ = log2(ρ_max/N)) through the fixed-point
/// sampler and rounds their mean: against that written out here from the
/// extension's formula, bit for bit, and within 2 steps of the float
/// sampler's average.
#[test]
fn rgba8_sampling_with_anisotropy_is_the_mean_of_its_probes() {
    let mut rng = Rng::new(7);
    let tex = random_texture(&mut rng, 32, 32);
    let mut tex = tex;
    tex.generate_mipmaps(false);
    let mut worst = 0f32;
    let mut probes_seen = std::collections::BTreeSet::new();
    for max in [2.0f32, 4.0, 8.0, 16.0] {
        let s = Sampler {
            max_anisotropy: max,
            ..Sampler::default()
        };
        for i in 0..300 {
            let (u, v) = ((i as f32 * 0.137).fract(), (i as f32 * 0.291).fract());
            // Footprints from round to 20x longer one way, either axis.
            let (a, b) = (0.01 + (i % 7) as f32 * 0.02, 0.01 + (i % 3) as f32 * 0.004);
            let d = if i % 2 == 0 { [a, 0.0, 0.0, b] } else { [0.0, b, a, 0.0] };
            let (w, h) = (32.0f32, 32.0f32);
            let lx = ((d[0] * w).powi(2) + (d[1] * h).powi(2)).sqrt();
            let ly = ((d[2] * w).powi(2) + (d[3] * h).powi(2)).sqrt();
            let (major, minor, axis) = if lx >= ly {
                (lx, ly, (d[0], d[1]))
            } else {
                (ly, lx, (d[2], d[3]))
            };
            let n = ((major / minor).min(max).max(1.0) + 0.999) as u32;
            probes_seen.insert(n);
            let lambda = (major / n as f32).log2();
            let mut sum = [0u32; 4];
            for k in 0..n {
                let t = (k as f32 + 0.5) / n as f32 - 0.5;
                let c = tex.sample_lod_rgba8(u + axis.0 * t, v + axis.1 * t, lambda, &s);
                for ch in 0..4 {
                    sum[ch] += c[ch] as u32;
                }
            }
            let want = sum.map(|t| ((2 * t + n) / (2 * n)) as u8);
            let got = tex.sample_rgba8(u, v, d, &s);
            assert_eq!(got, want, "at ({u}, {v}), {n} probes, max {max}");
            let float = tex.sample(u, v, d, &s);
            for ch in 0..4 {
                worst = worst.max((got[ch] as f32 - float[ch] * 255.0).abs());
            }
        }
    }
    // Each probe within one step of the float probe rounded (1.5 of the
    // float value), and the mean rounded: 2 steps at most.
    assert!(worst <= 2.0, "{worst} steps from the float sampler");
    assert!(probes_seen.len() >= 8, "probe counts {probes_seen:?}");
}

/// The GL/Vulkan cube map table (face, s_c, t_c, |r_c|), typed in for the
/// tests below.
fn gl_face_st(face: usize, d: [f32; 3]) -> (f32, f32) {
    let [x, y, z] = d;
    let (sc, tc, ma) = match face {
        0 => (-z, -y, x),
        1 => (z, -y, -x),
        2 => (x, z, y),
        3 => (x, -z, -y),
        4 => (x, -y, z),
        _ => (-x, -y, -z),
    };
    (0.5 * sc / ma.abs() + 0.5, 0.5 * tc / ma.abs() + 0.5)
}

/// The derivative of the table's (s, t) at `d` along `dd`, by a central
/// difference in f64 with a step small enough to stay on the face.
fn face_st_slope(face: usize, d: [f32; 3], dd: [f32; 3]) -> (f64, f64) {
    let st = |h: f64| {
        let [x, y, z] = [0, 1, 2].map(|i| d[i] as f64 + h * dd[i] as f64);
        let (sc, tc, ma) = match face {
            0 => (-z, -y, x),
            1 => (z, -y, -x),
            2 => (x, z, y),
            3 => (x, -z, -y),
            4 => (x, -y, z),
            _ => (-x, -y, -z),
        };
        (0.5 * sc / ma.abs(), 0.5 * tc / ma.abs())
    };
    let h = 1e-6;
    let ((s0, t0), (s1, t1)) = (st(-h), st(h));
    ((s1 - s0) / (2.0 * h), (t1 - t0) / (2.0 * h))
}

/// `sample_grad` picks the LOD from the derivatives of (s, t) on the
/// selected face, the projection differentiated at d (GL 4.6 §8.13.4,
/// Vulkan's cube map derivatives): on every face, with footprints from
/// magnified to far minified, and with derivatives long enough to cross
/// the face's plane, each channel lies between `sample` at the LOD of the
/// numerically differentiated table ± 10⁻³.
#[test]
fn cube_map_gradients_are_the_derivatives_of_the_face_table() {
    let mut rng = Rng::new(11);
    let faces = core::array::from_fn(|_| {
        let mut t = random_texture(&mut rng, 32, 32);
        t.generate_mipmaps(false);
        t
    });
    let cube = CubeMap { faces };
    let s = Sampler::default();
    // A direction well inside each face.
    let dirs = [
        [1.0, 0.2, -0.3],
        [-1.0, -0.25, 0.35],
        [0.3, 1.0, -0.2],
        [-0.2, -1.0, 0.3],
        [0.25, -0.3, 1.0],
        [-0.35, 0.2, -1.0],
    ];
    // Lengths other than 1: the quotient rule divides by m_a².
    let lengths = [0.37f32, 2.5, 1.0, 4.0, 0.8, 1.6];
    for (f, &d) in dirs.iter().enumerate() {
        let d = d.map(|c| c * lengths[f]);
        assert_eq!(cube_face(d).unwrap().0 as usize, f);
        for k in 0..11 {
            // Up to 2: d + ddx then points through the opposite face.
            let e = 0.002 * (1 << k) as f32;
            let (ddx, ddy) = ([e, 0.7 * e, -0.4 * e], [-0.3 * e, e, 0.6 * e]);
            let mut dd = [ddx, ddy];
            dd[k % 2][f / 2] = if f % 2 == 0 { -e } else { e };
            let (sx, tx) = face_st_slope(f, d, dd[0]);
            let (sy, ty) = face_st_slope(f, d, dd[1]);
            let n = 32.0;
            let rho = (sx * sx + tx * tx).max(sy * sy + ty * ty).sqrt() * n;
            let lambda = (rho.log2() as f32).clamp(s.min_lod, s.max_lod);
            let got = cube.sample_grad(d, dd[0], dd[1], &s);
            let (lo, hi) = (cube.sample(d, lambda - 1e-3, &s), cube.sample(d, lambda + 1e-3, &s));
            for c in 0..4 {
                let (a, b) = (lo[c].min(hi[c]), lo[c].max(hi[c]));
                assert!(
                    got[c] >= a - 1e-5 && got[c] <= b + 1e-5,
                    "face {f}, step {e}, channel {c}: {} not in [{a}, {b}] (λ {lambda})",
                    got[c]
                );
            }
        }
    }
}

/// Each face is sampled clamped to its edges whatever the sampler's wrap
/// (faces do not repeat into themselves): near an edge, a Repeat sampler
/// gives the ClampToEdge result.
#[test]
fn cube_faces_clamp_whatever_the_wrap() {
    let mut rng = Rng::new(12);
    let faces = core::array::from_fn(|_| random_texture(&mut rng, 8, 8));
    let cube = CubeMap { faces };
    let clamp = Sampler {
        min_filter: Filter::Linear,
        mag_filter: Filter::Linear,
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
        ..Sampler::default()
    };
    for wrap in [Wrap::Repeat, Wrap::MirroredRepeat] {
        let rep = Sampler {
            wrap_s: wrap,
            wrap_t: wrap,
            ..clamp
        };
        // Directions whose (s, t) on +x lie near each edge of the face.
        for &(a, b) in &[(0.99, 0.0), (-0.99, 0.0), (0.0, 0.99), (0.0, -0.99), (0.99, 0.99)] {
            let d = [1.0, a, b];
            let got = cube.sample(d, 0.0, &rep);
            let (s, t) = gl_face_st(0, d);
            let want = cube.faces[0].sample_lod(s, t, 0.0, &clamp);
            assert_eq!(got, want, "{wrap:?} at {d:?}");
        }
    }
}

/// The cylinder's angle on the axes themselves (atan2 with x = 0): the
/// point at +z is a quarter turn before +x closes the circle (s = 3/4, as
/// the angle grows towards −z), the point at −z a quarter turn after it.
#[test]
fn cylinder_map_on_the_axes() {
    let s_of = |p: [f32; 3]| cylinder_map(p, -1.0, 1.0).0;
    assert_eq!(s_of([1.0, 0.0, 0.0]), 0.0);
    assert!((s_of([0.0, 0.0, -1.0]) - 0.25).abs() < 1e-6);
    assert!((s_of([-1.0, 0.0, 0.0]) - 0.5).abs() < 1e-6);
    assert!((s_of([0.0, 0.0, 1.0]) - 0.75).abs() < 1e-6);
}

/// A mip chain must halve both sides: a level of the right width and the
/// wrong height (or the reverse) is refused, as GL's completeness rule.
#[test]
fn mip_levels_of_the_wrong_shape_are_refused() {
    let level = |w: u32, h: u32| Level {
        width: w,
        height: h,
        texels: vec![[1, 2, 3, 4]; (w * h) as usize],
    };
    assert!(Texture::from_levels(vec![level(4, 4), level(2, 2), level(1, 1)]).is_ok());
    for bad in [level(2, 1), level(1, 2), level(2, 4), level(4, 2)] {
        let r = Texture::from_levels(vec![level(4, 4), bad.clone()]);
        // The error names the level and the size it should have.
        assert_eq!(
            r.err(),
            Some(rasterops::Error::MipLevelSize {
                level: 1,
                expected: (2, 2)
            }),
            "{}x{} after 4x4",
            bad.width,
            bad.height
        );
    }
    // Non-square chains halve each side to 1 on its own; nothing follows 1×1.
    for (w, h) in [(1, 4), (4, 1), (8, 2), (2, 8)] {
        let mut chain = vec![level(w, h)];
        let (mut cw, mut ch) = (w, h);
        while cw > 1 || ch > 1 {
            (cw, ch) = ((cw / 2).max(1), (ch / 2).max(1));
            chain.push(level(cw, ch));
        }
        let n = chain.len();
        assert!(Texture::from_levels(chain.clone()).is_ok(), "{w}x{h} chain of {n}");
        chain.push(level(1, 1));
        assert!(
            Texture::from_levels(chain).is_err(),
            "{w}x{h}: a level past 1x1 accepted"
        );
    }
}

/// The RGBA8 sampler at an explicit LOD treats a non-finite coordinate as
/// the float sampler does, whichever of u and v it is.
#[test]
fn rgba8_sampling_of_non_finite_coordinates_is_the_float_sampler_rounded() {
    let mut rng = Rng::new(13);
    let tex = random_texture(&mut rng, 16, 16);
    let s = Sampler::default();
    for (u, v) in [
        (f32::NAN, 0.5),
        (0.5, f32::NAN),
        (f32::INFINITY, 0.25),
        (0.25, f32::NEG_INFINITY),
    ] {
        for lambda in [0.0, 1.5] {
            assert_eq!(
                tex.sample_lod_rgba8(u, v, lambda, &s),
                to_rgba8(tex.sample_lod(u, v, lambda, &s)),
                "({u}, {v}) at {lambda}"
            );
        }
        // And with derivatives (the sampler that picks λ itself).
        for d in [[0.01f32, 0.0, 0.0, 0.01], [0.2, 0.1, -0.1, 0.2]] {
            assert_eq!(
                tex.sample_rgba8(u, v, d, &s),
                to_rgba8(tex.sample(u, v, d, &s)),
                "({u}, {v}) with derivatives {d:?}"
            );
        }
    }
}

/// sRGB decode and encode as the sRGB specification writes them (IEC
/// 61966-2-1), in f64.
fn srgb_decode(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn srgb_encode(l: f64) -> f64 {
    let l = l.clamp(0.0, 1.0);
    255.0
        * if l <= 0.003_130_8 {
            12.92 * l
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        }
}

/// Gamma-correct mipmaps average R, G, B in linear light and A plainly:
/// each level against the 2×2 means of the level above, decoded and
/// re-encoded by the formulas, within the 8-bit rounding of the tables.
#[test]
fn gamma_correct_mipmaps_average_in_linear_light() {
    let mut rng = Rng::new(41);
    let mut t = random_texture(&mut rng, 16, 8);
    t.generate_mipmaps(true);
    let l = t.levels();
    let mut differs_from_plain = 0;
    for k in 1..l.len() {
        let (p, c) = (&l[k - 1], &l[k]);
        for y in 0..c.height {
            for x in 0..c.width {
                let at = |xx: u32, yy: u32| p.texels[(yy.min(p.height - 1) * p.width + xx) as usize];
                let quad = if p.height == 1 {
                    vec![at(2 * x, 0), at(2 * x + 1, 0)]
                } else {
                    vec![
                        at(2 * x, 2 * y),
                        at(2 * x + 1, 2 * y),
                        at(2 * x, 2 * y + 1),
                        at(2 * x + 1, 2 * y + 1),
                    ]
                };
                let got = c.texels[(y * c.width + x) as usize];
                let n = quad.len() as f64;
                for ch in 0..3 {
                    let mean = quad.iter().map(|t| srgb_decode(t[ch])).sum::<f64>() / n;
                    let want = srgb_encode(mean);
                    assert!(
                        (got[ch] as f64 - want).abs() <= 1.0,
                        "level {k} ({x},{y}) ch {ch}: {} vs {want:.2}",
                        got[ch]
                    );
                    let plain = quad.iter().map(|t| t[ch] as f64).sum::<f64>() / n;
                    differs_from_plain += ((got[ch] as f64 - plain).abs() > 2.0) as u32;
                }
                // Alpha: the integer mean, rounded half up.
                let sum: u32 = quad.iter().map(|t| t[3] as u32).sum();
                let want = (2 * sum + quad.len() as u32) / (2 * quad.len() as u32);
                assert_eq!(got[3] as u32, want, "level {k} ({x},{y}) alpha");
            }
        }
    }
    assert!(
        differs_from_plain > 20,
        "gamma-correct means look plain: {differs_from_plain}"
    );
}

/// λ computed from the derivatives is clamped to [min_lod, max_lod] (GL
/// 4.6 §8.14.1), below as above, in both samplers. (`sample_lod` takes
/// the final λ.)
#[test]
fn lod_is_clamped_to_min_and_max_lod() {
    let mut rng = Rng::new(43);
    let size = 32u32;
    let mut t = random_texture(&mut rng, size, size);
    t.generate_mipmaps(false);
    let s = Sampler {
        min_filter: Filter::LinearMipmapLinear,
        min_lod: 1.25,
        max_lod: 3.5,
        ..Sampler::default()
    };
    for (u, v) in [(0.13, 0.71), (0.5, 0.5), (0.91, 0.07)] {
        for (lambda, clamped) in [
            (0.0f32, 1.25f32),
            (0.75, 1.25),
            (1.0, 1.25),
            (2.0, 2.0),
            (4.0, 3.5),
            (4.5, 3.5),
        ] {
            // An isotropic footprint of 2^λ texels.
            let d = lambda.exp2() / size as f32;
            let g = [d, 0.0, 0.0, d];
            assert_eq!(t.sample(u, v, g, &s), t.sample_lod(u, v, clamped, &s), "λ {lambda}");
            assert_eq!(
                t.sample_rgba8(u, v, g, &s),
                t.sample_lod_rgba8(u, v, clamped, &s),
                "RGBA8 λ {lambda}"
            );
        }
    }
}

/// Brilinear blends the two levels with the weight remapped as documented:
/// 0 below the band b, 1 above 1 − b, linear between; b = 0.5 picks the
/// nearer level. Against a blend of the two levels sampled alone.
#[test]
fn brilinear_weights_are_the_documented_remap() {
    let mut rng = Rng::new(47);
    let mut t = random_texture(&mut rng, 64, 64);
    t.generate_mipmaps(false);
    for band in [0.0f32, 0.125, 0.375, 0.5] {
        let s = Sampler {
            min_filter: Filter::LinearMipmapLinear,
            lod_mode: LodMode::Brilinear,
            brilinear_band: band,
            ..Sampler::default()
        };
        for level in 0..4 {
            for f in [0.05f32, 0.2, 0.3, 0.45, 0.55, 0.7, 0.8, 0.95] {
                let w = if band >= 0.5 {
                    (f > 0.5) as u32 as f32
                } else {
                    ((f - band) / (1.0 - 2.0 * band)).clamp(0.0, 1.0)
                };
                let (u, v) = (0.37, 0.61);
                let a = t.sample_lod(u, v, level as f32, &s);
                let b = t.sample_lod(u, v, level as f32 + 1.0, &s);
                let got = t.sample_lod(u, v, level as f32 + f, &s);
                for k in 0..4 {
                    let want = a[k] * (1.0 - w) + b[k] * w;
                    assert!(
                        (got[k] - want).abs() < 1e-5,
                        "band {band} level {level} f {f} ch {k}: {} vs {want}",
                        got[k]
                    );
                }
            }
        }
    }
}

/// Level sizes: each side up to MAX_TEXTURE_SIZE, and at least w·h texels.
#[test]
fn level_sizes_and_texel_counts_are_checked() {
    let max = MAX_TEXTURE_SIZE;
    let texels = |n: u32| vec![[7u8; 4]; n as usize];
    assert!(Texture::from_texels(max, 1, texels(max)).is_ok());
    assert!(Texture::from_texels(1, max, texels(max)).is_ok());
    for (w, h) in [(max + 1, 1), (1, max + 1)] {
        assert!(
            matches!(
                Texture::from_texels(w, h, texels(w * h)),
                Err(rasterops::Error::TooLarge { .. })
            ),
            "{w}x{h} accepted"
        );
    }
    for (w, h) in [(3u32, 5u32), (5, 3), (1, 9), (9, 1)] {
        assert!(Texture::from_texels(w, h, texels(w * h)).is_ok());
        assert!(
            matches!(
                Texture::from_texels(w, h, texels(w * h - 1)),
                Err(rasterops::Error::BufferTooShort { .. })
            ),
            "{w}x{h} with {} texels accepted",
            w * h - 1
        );
    }
}

/// Anisotropic filtering as documented (EXT_texture_filter_anisotropic's
/// scheme): N = min(⌈ρ_max/ρ_min⌉, max_anisotropy, 16) probes spread evenly
/// along the major axis's derivative, each mip-filtered at λ = log2(ρ_max
/// / N), averaged. The reference computes N, λ and the probe positions in
/// f64 and samples each probe with `sample_lod`.
#[test]
fn anisotropic_filtering_is_the_documented_probe_average() {
    let mut rng = Rng::new(53);
    let size = 64u32;
    let mut t = random_texture(&mut rng, size, size);
    t.generate_mipmaps(false);
    let (w, h) = (size as f64, size as f64);
    let mut checked = 0;
    for max_aniso in [2.0f32, 4.0, 8.0, 16.0, 64.0] {
        let s = Sampler {
            min_filter: Filter::LinearMipmapLinear,
            max_anisotropy: max_aniso,
            ..Sampler::default()
        };
        // Footprints with ratios away from whole numbers (N is a ceiling).
        for (ratio, angle, major) in [
            (2.5, 0.3, 3.0),
            (3.7, 1.2, 9.0),
            (7.3, 2.0, 20.0),
            (30.5, 0.7, 40.0),
            (1.6, 2.8, 1.5),
        ] {
            let (u, v) = (0.31f32, 0.67f32);
            // Major axis along x on screen at `angle` in texture space,
            // minor along y, perpendicular.
            let (ca, sa) = (f64::cos(angle), f64::sin(angle));
            let d = [
                (major * ca / w) as f32,
                (major * sa / h) as f32,
                (-major / ratio * sa / w) as f32,
                (major / ratio * ca / h) as f32,
            ];
            let lx = ((d[0] as f64 * w).powi(2) + (d[1] as f64 * h).powi(2)).sqrt();
            let ly = ((d[2] as f64 * w).powi(2) + (d[3] as f64 * h).powi(2)).sqrt();
            let (rmax, rmin, axis) = if lx >= ly {
                (lx, ly, (d[0], d[1]))
            } else {
                (ly, lx, (d[2], d[3]))
            };
            let n = (rmax / rmin).min(max_aniso.min(16.0) as f64).max(1.0).ceil() as u32;
            let lambda = (rmax / n as f64).log2() as f32;
            let mut want = [0f64; 4];
            for k in 0..n {
                let tk = (k as f64 + 0.5) / n as f64 - 0.5;
                let c = t.sample_lod(u + axis.0 * tk as f32, v + axis.1 * tk as f32, lambda, &s);
                for i in 0..4 {
                    want[i] += c[i] as f64 / n as f64;
                }
            }
            let got = t.sample(u, v, d, &s);
            for i in 0..4 {
                assert!(
                    (got[i] as f64 - want[i]).abs() < 2e-4,
                    "max {max_aniso}, ratio {ratio}, major {major}: channel {i} {} vs {} (N {n}, λ {lambda})",
                    got[i],
                    want[i]
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 25);
}

/// `lod_for_rho2` is GL's λ from a squared scale factor: ½·log2(ρ²) plus
/// the bias, clamped to [min_lod, max_lod].
#[test]
fn lod_for_rho2_is_half_log2_plus_bias_clamped() {
    let mut t = random_texture(&mut Rng::new(59), 16, 16);
    t.generate_mipmaps(false);
    for (bias, min_lod, max_lod) in [(0.0f32, -1000.0f32, 1000.0f32), (0.75, -0.5, 3.0), (-1.5, 0.25, 2.5)] {
        let s = Sampler {
            lod_bias: bias,
            min_lod,
            max_lod,
            ..Sampler::default()
        };
        for rho2 in [0.01f32, 0.3, 1.0, 2.0, 5.5, 16.0, 300.0, 1e6] {
            let want = (0.5 * (rho2 as f64).log2() + bias as f64).clamp(min_lod as f64, max_lod as f64);
            let got = t.lod_for_rho2(rho2, &s) as f64;
            assert!((got - want).abs() < 1e-4, "ρ² {rho2}, bias {bias}: {got} vs {want}");
        }
    }
}

/// A non-finite u or v alone samples the border colour (the float path's
/// rule), whatever the other coordinate is.
#[test]
fn one_non_finite_coordinate_samples_the_border() {
    let t = random_texture(&mut Rng::new(61), 8, 8);
    let s = Sampler {
        border: [0.25, 0.5, 0.75, 1.0],
        ..Sampler::default()
    };
    for (u, v) in [
        (f32::NAN, 0.5),
        (0.5, f32::NAN),
        (f32::INFINITY, 0.5),
        (0.5, f32::NEG_INFINITY),
    ] {
        assert_eq!(t.sample(u, v, [0.1, 0.0, 0.0, 0.1], &s), s.border, "({u}, {v})");
    }
}

/// A max_anisotropy of exactly 1 is isotropic filtering: the sampler's own
/// LOD rule (here the max-abs one) decides λ, not the anisotropic
/// scheme's Euclidean lengths.
#[test]
fn anisotropy_one_is_isotropic_under_every_lod_rule() {
    let size = 32u32;
    let mut t = random_texture(&mut Rng::new(67), size, size);
    t.generate_mipmaps(false);
    let s = Sampler {
        min_filter: Filter::LinearMipmapLinear,
        max_anisotropy: 1.0,
        lod_mode: LodMode::MaxAbs,
        ..Sampler::default()
    };
    // Diagonal derivatives: max-abs and Euclidean λ differ by ½·log2(2).
    for g in [0.05f32, 0.11, 0.2] {
        let d = [g, g, -g, g];
        let lambda = ((g * size as f32) as f64).log2() as f32;
        let (u, v) = (0.4, 0.55);
        let got = t.sample(u, v, d, &s);
        let want = t.sample_lod(u, v, lambda, &s);
        for k in 0..4 {
            assert!((got[k] - want[k]).abs() < 1e-5, "g {g}: {got:?} vs {want:?}");
        }
    }
}

/// The fixed-point filters written out per channel, for the test below:
/// texel centres at half texels, positions quantised to 1/256 texel
/// (truncated, as `as i32` does), each blend `(a·(256 − w) + b·w + 128) >> 8`.
mod fixed_ref {
    use rasterops::texture::{wrap_index, Level, Wrap};

    fn texel(l: &Level, i: i64, j: i64, ws: Wrap, wt: Wrap) -> [u32; 4] {
        let x = wrap_index(i, l.width, ws).unwrap();
        let y = wrap_index(j, l.height, wt).unwrap();
        l.texels[(y * l.width + x) as usize].map(u32::from)
    }

    pub fn lerp(a: [u32; 4], b: [u32; 4], w: u32) -> [u32; 4] {
        core::array::from_fn(|c| (a[c] * (256 - w) + b[c] * w + 128) >> 8)
    }

    pub fn nearest(l: &Level, u: f32, v: f32, ws: Wrap, wt: Wrap) -> [u32; 4] {
        let i = (u * l.width as f32).floor() as i64;
        let j = (v * l.height as f32).floor() as i64;
        texel(l, i, j, ws, wt)
    }

    pub fn bilinear(l: &Level, u: f32, v: f32, ws: Wrap, wt: Wrap) -> [u32; 4] {
        let x = (u * l.width as f32 * 256.0 - 128.0) as i32;
        let y = (v * l.height as f32 * 256.0 - 128.0) as i32;
        let (i, j) = ((x >> 8) as i64, (y >> 8) as i64);
        let (fx, fy) = ((x & 255) as u32, (y & 255) as u32);
        let top = lerp(texel(l, i, j, ws, wt), texel(l, i + 1, j, ws, wt), fx);
        let bottom = lerp(texel(l, i, j + 1, ws, wt), texel(l, i + 1, j + 1, ws, wt), fx);
        lerp(top, bottom, fy)
    }
}

/// The fixed-point sampler, one point at a time and a span at a time,
/// against the filters written out per channel: power-of-two and other
/// sizes, every wrap but the border's (which is the float sampler's), both
/// filters, *_MIPMAP_LINEAR at λ across the chain (levels ⌊λ⌋ and ⌊λ⌋ + 1,
/// the second weighted by λ's fraction in 1/256, rounded).
#[test]
fn fixed_point_sampling_is_the_per_channel_formula() {
    let mut rng = Rng::new(91);
    let wraps = [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat];
    let mut checked = 0;
    for (w, h) in [(16, 8), (12, 10), (7, 16), (1, 5)] {
        let mut t = random_texture(&mut rng, w, h);
        t.generate_mipmaps(false);
        let top = t.levels().len() - 1;
        for &ws in &wraps {
            for &wt in &wraps {
                for linear in [false, true] {
                    let mut s = Sampler::with_filter(if linear {
                        Filter::LinearMipmapLinear
                    } else {
                        Filter::NearestMipmapLinear
                    });
                    s.mag_filter = if linear { Filter::Linear } else { Filter::Nearest };
                    s.wrap_s = ws;
                    s.wrap_t = wt;
                    let n = 150;
                    let r = |rng: &mut Rng| (rng.next() % 1_000_000) as f32 / 1_000_000.0;
                    let u: Vec<f32> = (0..n).map(|_| r(&mut rng) * 5.0 - 2.0).collect();
                    let v: Vec<f32> = (0..n).map(|_| r(&mut rng) * 5.0 - 2.0).collect();
                    // λ from just above 0 (minified) past the top level.
                    let lambda: Vec<f32> = (0..n).map(|_| 0.001 + r(&mut rng) * (top as f32 + 1.0)).collect();
                    let mut span = vec![[0u8; 4]; n];
                    t.sample_lambda_span_rgba8(&u, &v, &lambda, &s, &mut span);
                    for i in 0..n {
                        let one = |lvl: usize| {
                            let l = &t.levels()[lvl];
                            if linear {
                                fixed_ref::bilinear(l, u[i], v[i], ws, wt)
                            } else {
                                fixed_ref::nearest(l, u[i], v[i], ws, wt)
                            }
                        };
                        let d = (lambda[i].floor() as usize).min(top);
                        let want = if d == top {
                            one(top)
                        } else {
                            let f = lambda[i] - d as f32;
                            let wgt = ((f * 256.0 + 0.5) as u32).min(256);
                            fixed_ref::lerp(one(d), one(d + 1), wgt)
                        }
                        .map(|c| c as u8);
                        let ctx = format!(
                            "{w}×{h} {ws:?}/{wt:?} linear {linear} at ({}, {}) λ {}",
                            u[i], v[i], lambda[i]
                        );
                        assert_eq!(t.sample_lod_rgba8(u[i], v[i], lambda[i], &s), want, "one point, {ctx}");
                        assert_eq!(span[i], want, "span, {ctx}");
                        checked += 1;
                    }
                }
            }
        }
    }
    assert_eq!(checked, 4 * 9 * 2 * 150);
}

/// NEAREST and LINEAR minification read level 0 whatever the chain holds
/// (GL 4.6 §8.14.2): with the other filter for magnification, a mipmapped
/// texture minified at any λ samples as its level 0 alone, in both
/// samplers, and magnified it uses the mag filter.
#[test]
fn non_mipmap_min_filters_read_level_zero_only() {
    let mut rng = Rng::new(61);
    let texels: Vec<[u8; 4]> = (0..16 * 8).map(|_| (rng.next() as u32).to_le_bytes()).collect();
    let base = Texture::from_texels(16, 8, texels.clone()).unwrap();
    let mut chain = Texture::from_texels(16, 8, texels).unwrap();
    chain.generate_mipmaps(false);
    assert!(chain.levels().len() > 1);
    for (min, mag) in [(Filter::Linear, Filter::Nearest), (Filter::Nearest, Filter::Linear)] {
        let s = Sampler {
            min_filter: min,
            mag_filter: mag,
            ..Sampler::default()
        };
        for _ in 0..300 {
            let (u, v) = ((rng.next() % 1000) as f32 / 731.0, (rng.next() % 1000) as f32 / 587.0);
            for lambda in [0.25f32, 1.0, 1.5, 3.0, 9.0] {
                assert_eq!(
                    chain.sample_lod_rgba8(u, v, lambda, &s),
                    base.sample_lod_rgba8(u, v, lambda, &s)
                );
                assert_eq!(chain.sample_lod(u, v, lambda, &s), base.sample_lod(u, v, lambda, &s));
                let one = Sampler { mag_filter: min, ..s };
                assert_eq!(
                    chain.sample_lod_rgba8(u, v, lambda, &s),
                    chain.sample_lod_rgba8(u, v, lambda, &one)
                );
            }
            // Magnified: the mag filter.
            let as_mag = Sampler { min_filter: mag, ..s };
            assert_eq!(
                chain.sample_lod_rgba8(u, v, -1.0, &s),
                chain.sample_lod_rgba8(u, v, -1.0, &as_mag)
            );
        }
    }
}

/// A span whose points switch between the mag and the min filter (λ
/// either side of 0, with a NEAREST mag filter and a LINEAR mipmap min
/// filter, or the reverse) samples each point with its own filter: the
/// span gives what each point gives alone.
#[test]
fn spans_that_switch_filters_point_to_point() {
    let mut rng = Rng::new(62);
    let mut t = random_texture(&mut rng, 16, 16);
    t.generate_mipmaps(false);
    for (min, mag) in [
        (Filter::LinearMipmapLinear, Filter::Nearest),
        (Filter::NearestMipmapLinear, Filter::Linear),
        (Filter::LinearMipmapNearest, Filter::Nearest),
    ] {
        let s = Sampler {
            min_filter: min,
            mag_filter: mag,
            ..Sampler::default()
        };
        let n = 200;
        let u: Vec<f32> = (0..n).map(|_| (rng.next() % 4096) as f32 / 4096.0).collect();
        let v: Vec<f32> = (0..n).map(|_| (rng.next() % 4096) as f32 / 4096.0).collect();
        // Alternating sides of λ = 0, close to it: both filters, the same
        // levels, in one piece.
        let lambda: Vec<f32> = (0..n)
            .map(|i| {
                if i % 3 == 0 {
                    -0.01
                } else {
                    0.01 + (i % 5) as f32 * 0.05
                }
            })
            .collect();
        let mut span = vec![[0u8; 4]; n];
        t.sample_lambda_span_rgba8(&u, &v, &lambda, &s, &mut span);
        for i in 0..n {
            assert_eq!(
                span[i],
                t.sample_lod_rgba8(u[i], v[i], lambda[i], &s),
                "{min:?}/{mag:?} point {i} λ {}",
                lambda[i]
            );
        }
    }
}

/// The twelve edges of the cube, each as the directions along it: a point
/// on the edge is `p(a) = c + a·e` for a in (−1, 1), with `n1`, `n2` the
/// unit directions from the edge into its two faces (in the cube's
/// surface, perpendicular to the edge).
fn cube_edges() -> Vec<[[f32; 3]; 4]> {
    let mut out = Vec::new();
    // An edge lies where two coordinates are ±1 and the third runs.
    for run in 0..3 {
        let (p, q) = ((run + 1) % 3, (run + 2) % 3);
        for sp in [-1.0f32, 1.0] {
            for sq in [-1.0f32, 1.0] {
                let mut c = [0.0; 3];
                (c[p], c[q]) = (sp, sq);
                let mut e = [0.0; 3];
                e[run] = 1.0;
                // Into the face x_p = sp: move x_q back inside; and the other.
                let mut n1 = [0.0; 3];
                n1[q] = -sq;
                let mut n2 = [0.0; 3];
                n2[p] = -sp;
                out.push([c, e, n1, n2]);
            }
        }
    }
    out
}

fn solid_cube(colours: [u8; 6], n: u32) -> CubeMap {
    CubeMap {
        faces: core::array::from_fn(|f| {
            let mut t = Texture::from_texels(n, n, vec![[colours[f], 0, 0, 255]; (n * n) as usize]).unwrap();
            t.generate_mipmaps(false);
            t
        }),
    }
}

/// Seamless filtering on faces of one colour each, at every level: on an
/// edge the footprint is half on each face, so the sample is the two
/// colours' average; at a corner it is the three faces' average (the
/// footprint's missing fourth texel is itself their average). Clamped
/// filtering gives one face's colour there: its seam error is half the
/// colours' difference.
#[test]
fn seamless_cube_edges_and_corners_average_their_faces() {
    let colours = [10u8, 60, 110, 160, 210, 250];
    let cube = solid_cube(colours, 8);
    let face_of = |d: [f32; 3]| {
        let (_, i) = (0..3)
            .map(|k| (d[k].abs(), k))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        2 * i + usize::from(d[i] < 0.0)
    };
    let seamless = |min_filter| Sampler {
        min_filter,
        seamless_cube: true,
        ..Sampler::default()
    };
    let mut clamped_err = 0f32;
    for [c, e, n1, n2] in cube_edges() {
        for k in 1..16 {
            let a = -1.0 + k as f32 / 8.0;
            let d: [f32; 3] = core::array::from_fn(|i| c[i] + a * e[i]);
            // The faces either side: a step into each.
            let f1 = face_of(core::array::from_fn(|i| d[i] + 0.1 * n1[i]));
            let f2 = face_of(core::array::from_fn(|i| d[i] + 0.1 * n2[i]));
            assert_ne!(f1, f2);
            let want = (colours[f1] as f32 + colours[f2] as f32) / 2.0 / 255.0;
            // Each filter and λ with the smallest level it reads: the
            // footprint stays clear of the corners while the point is half
            // a texel of that level from them.
            for (filter, lambda, size) in [
                (Filter::Linear, 0.0, 8.0),
                (Filter::LinearMipmapNearest, 1.2, 4.0),
                (Filter::LinearMipmapLinear, 1.5, 2.0),
            ] {
                if a.abs() > 1.0 - 1.0 / size {
                    continue;
                }
                let got = cube.sample(d, lambda, &seamless(filter))[0];
                assert!(
                    (got - want).abs() < 1e-5,
                    "edge point {d:?}, {filter:?} at λ {lambda}: {got}, want {want}"
                );
            }
            let clamped = cube.sample(d, 0.0, &Sampler::default())[0];
            clamped_err = clamped_err.max((clamped - want).abs());
        }
    }
    for corner in 0..8 {
        let d = [0, 1, 2].map(|k| if corner >> k & 1 == 1 { 1.0f32 } else { -1.0 });
        let faces = [0, 1, 2].map(|k| 2 * k + usize::from(d[k] < 0.0));
        let want = faces.iter().map(|&f| colours[f] as f32).sum::<f32>() / 3.0 / 255.0;
        // Every level, down to the 1x1 one.
        for lambda in [0.0, 1.0, 2.5, 9.0] {
            let got = cube.sample(d, lambda, &seamless(Filter::LinearMipmapLinear))[0];
            assert!(
                (got - want).abs() < 1e-5,
                "corner {d:?} at λ {lambda}: {got}, want {want}"
            );
        }
    }
    // The clamped mode's seam error, for the record: up to half of the
    // largest difference of two adjacent faces' colours.
    assert!(clamped_err > 0.3, "clamped seams should show: {clamped_err}");
}

/// Seamless filtering of random faces is continuous across every edge: two
/// directions a step `ε` either side of an edge point sample within the
/// bilinear slope of each other, where clamped filtering jumps by up to
/// a whole texel's difference. Away from the edges both modes agree.
#[test]
fn seamless_cube_sampling_is_continuous_across_edges() {
    let mut rng = Rng::new(31);
    let n = 8u32;
    let cube = CubeMap {
        faces: core::array::from_fn(|_| {
            let t = (0..n * n)
                .map(|_| [rng.next() as u8, rng.next() as u8, 0, 255])
                .collect();
            Texture::from_texels(n, n, t).unwrap()
        }),
    };
    let seamless = Sampler {
        min_filter: Filter::Linear,
        seamless_cube: true,
        ..Sampler::default()
    };
    let clamped = Sampler {
        seamless_cube: false,
        ..seamless
    };
    let eps = 1e-4f32;
    let (mut worst_seamless, mut worst_clamped) = (0f32, 0f32);
    for [c, e, n1, n2] in cube_edges() {
        for _ in 0..200 {
            let a = (rng.next() % 19_000) as f32 / 10_000.0 - 0.95;
            let d: [f32; 3] = core::array::from_fn(|i| c[i] + a * e[i]);
            let d1: [f32; 3] = core::array::from_fn(|i| d[i] + eps * n1[i]);
            let d2: [f32; 3] = core::array::from_fn(|i| d[i] + eps * n2[i]);
            for (s, worst) in [(&seamless, &mut worst_seamless), (&clamped, &mut worst_clamped)] {
                let (p, q) = (cube.sample(d1, 0.0, s), cube.sample(d2, 0.0, s));
                let jump = (0..2).map(|k| (p[k] - q[k]).abs()).fold(0.0, f32::max);
                *worst = worst.max(jump);
            }
        }
    }
    eprintln!("largest jump across an edge, ε = {eps}: seamless {worst_seamless:.2e}, clamped {worst_clamped:.3}");
    // ε moves the coordinate by ε·n/2 texel on each face: the jump is at
    // most twice that times a full channel difference.
    assert!(
        worst_seamless <= eps * n as f32 + 1e-5,
        "seamless jump {worst_seamless}"
    );
    assert!(worst_clamped > 0.5, "clamped jump only {worst_clamped}");
    // Footprints inside one face: the same sample either way.
    for _ in 0..2000 {
        let d = [0, 1, 2].map(|_| (rng.next() % 2001) as f32 / 1000.0 - 1.0);
        let Some((_, u, v)) = cube_face(d) else { continue };
        let inside = |t: f32| (1.0 / n as f32..=1.0 - 1.0 / n as f32).contains(&t);
        if inside(u) && inside(v) {
            assert_eq!(cube.sample(d, 0.0, &seamless), cube.sample(d, 0.0, &clamped), "{d:?}");
        }
    }
}

/// GL's REFLECTION_MAP direction is a mirror reflection: unit length, the
/// normal component reversed, the tangential one kept, whatever the length
/// of the eye vector.
#[test]
fn reflection_map_mirrors_the_eye_vector_in_the_normal() {
    let mut rng = Rng::new(0x4ef1);
    let f = |rng: &mut Rng| (rng.next() % 20_001) as f64 / 10_000.0 - 1.0;
    for _ in 0..2000 {
        let u = [f(&mut rng) * 9.0, f(&mut rng) * 9.0, f(&mut rng) * 9.0];
        let n = [f(&mut rng), f(&mut rng), f(&mut rng)];
        let (lu, ln) = (
            (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt(),
            (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt(),
        );
        if lu < 1e-3 || ln < 1e-3 {
            continue;
        }
        let (uh, nh) = (u.map(|c| c / lu), n.map(|c| c / ln));
        let r = reflection_map(u.map(|c| c as f32), nh.map(|c| c as f32)).map(|c| c as f64);
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        assert!((dot(r, r) - 1.0).abs() < 1e-5, "{r:?} is not unit");
        assert!((dot(r, nh) + dot(uh, nh)).abs() < 1e-5, "normal part not reversed");
        for k in 0..3 {
            let (tr, tu) = (r[k] - dot(r, nh) * nh[k], uh[k] - dot(uh, nh) * nh[k]);
            assert!((tr - tu).abs() < 1e-5, "tangential part changed: {r:?} {uh:?} {nh:?}");
        }
    }
    assert_eq!(reflection_map([0.0; 3], [0.0, 0.0, 1.0]), [0.0; 3]);
}

/// The cube map's fixed-point sampler agrees with the float one within the
/// fixed-point filters' own error (1/256 weights, rounding to 8 bits):
/// two 8-bit steps, over random directions, levels and filters.
#[test]
fn cube_map_rgba8_sampling_is_the_float_sample_within_two_steps() {
    let mut rng = Rng::new(0xc0be);
    let faces = core::array::from_fn(|_| {
        let t = (0..16 * 16)
            .map(|_| [rng.next() as u8, rng.next() as u8, rng.next() as u8, 255])
            .collect();
        let mut t = Texture::from_texels(16, 16, t).unwrap();
        t.generate_mipmaps(false);
        t
    });
    let cube = CubeMap { faces };
    let f = |rng: &mut Rng| (rng.next() % 20_001) as f32 / 10_000.0 - 1.0;
    let mut worst = 0i32;
    for i in 0..4000 {
        let d = [f(&mut rng), f(&mut rng), f(&mut rng)];
        let lambda = f(&mut rng) * 3.0 + 1.5;
        let filters = [
            Filter::Nearest,
            Filter::Linear,
            Filter::LinearMipmapNearest,
            Filter::LinearMipmapLinear,
        ];
        let s = Sampler::with_filter(filters[i % 4]);
        let (got, want) = (cube.sample_rgba8(d, lambda, &s), cube.sample(d, lambda, &s));
        for c in 0..4 {
            let e = (got[c] as i32 - (want[c] * 255.0).round() as i32).abs();
            worst = worst.max(e);
            assert!(
                e <= 2,
                "{d:?} λ {lambda} {:?}: {got:?} against {want:?}",
                filters[i % 4]
            );
        }
    }
    assert!(
        worst >= 1,
        "the two samplers never differed: is the fixed-point one used?"
    );
    assert_eq!(
        cube.sample_rgba8(
            [0.0; 3],
            0.0,
            &Sampler {
                border: [1.0, 0.0, 0.0, 1.0],
                ..Sampler::default()
            }
        ),
        [255, 0, 0, 255]
    );
}

/// Where a coordinate's position in 1/256 texels of level 0 reaches 2e9
/// (past which the fixed-point loops' conversion to i32 would saturate),
/// a span samples with the float filter, as one point alone does; just
/// inside, with the loops, which give the per-channel formula. Spans mix
/// both kinds of point, one kind per piece and both in one piece.
#[test]
fn coordinates_past_the_fixed_point_range_take_the_float_filter() {
    let mut rng = Rng::new(93);
    let (w, h) = (16u32, 8u32);
    let t = random_texture(&mut rng, w, h);
    let s = Sampler::with_filter(Filter::Linear);
    // |u|·16·256 at 2e9 is |u| = 488_281.25.
    let edge = 2.0e9 / (w as f32 * 256.0);
    let frac = |rng: &mut Rng| (rng.next() % 1000) as f32 / 1000.0;
    for case in 0..40 {
        let n = 1 + case % 20;
        let far = |rng: &mut Rng| {
            let sign = if rng.next() % 2 == 0 { 1.0 } else { -1.0 };
            sign * edge * (1.05 + 40.0 * frac(rng))
        };
        let inside = |rng: &mut Rng| edge * 0.9 * frac(rng) - edge * 0.45;
        let u: Vec<f32> = (0..n)
            .map(|i| {
                if (case / 2 + i) % 3 == 0 {
                    far(&mut rng)
                } else {
                    inside(&mut rng)
                }
            })
            .collect();
        let v: Vec<f32> = (0..n).map(|_| frac(&mut rng) * 3.0 - 1.0).collect();
        let mut span = vec![[0u8; 4]; n];
        t.sample_lod_span_rgba8(&u, &v, 0.0, &s, &mut span);
        for i in 0..n {
            let want = if (u[i].abs() * w as f32 * 256.0) < 2.0e9 {
                fixed_ref::bilinear(&t.levels()[0], u[i], v[i], Wrap::Repeat, Wrap::Repeat).map(|c| c as u8)
            } else {
                to_rgba8(t.sample_lod(u[i], v[i], 0.0, &s))
            };
            assert_eq!(span[i], want, "case {case}, point {i}: u {} v {}", u[i], v[i]);
        }
    }
}
