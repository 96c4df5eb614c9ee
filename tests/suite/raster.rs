//! The rasterizer against independent references: the top-left rule on
//! rectangles whose edges pass through pixel centres, watertight meshes,
//! an analytic ray cast for perspective-correct interpolation, and bad
//! geometry that must not panic or wrap around.
#![allow(clippy::needless_range_loop)]

use crate::case_inputs;
use crate::common;
use common::Rng;
use proptest::prelude::{prop_assert, proptest};

proptest! {
    #[test]
    fn random_triangles_and_states_never_misbehave((fields, seed) in case_inputs()) {
        let r = common::raster_case::run(&mut Rng::from_fields(&fields, seed));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}
use rasterops::fragment::{CompareFunc, DepthFormat, DepthState, DepthStencil, DepthValue, FragmentState};
use rasterops::raster::*;
use rasterops::{Format, Surface};

/// Window pixel coordinates to clip space for a `w × h` target (w = 1).
fn clip(w: u32, h: u32, x: f64, y: f64) -> Vec4 {
    [
        (x / w as f64 * 2.0 - 1.0) as f32,
        (1.0 - y / h as f64 * 2.0) as f32,
        0.0,
        1.0,
    ]
}

/// Counts how often each pixel is shaded.
fn coverage_counts(w: u32, h: u32, tris: &[[(f64, f64); 3]], rs: &RasterState) -> Vec<u32> {
    let verts: Vec<Vertex<0>> = tris
        .iter()
        .flat_map(|t| t.iter().map(|&(x, y)| Vertex::new(clip(w, h, x, y), [])))
        .collect();
    vertex_coverage_counts(w, h, &verts, rs)
}

/// Counts how often each pixel is shaded by triangles given in clip space.
fn vertex_coverage_counts(w: u32, h: u32, verts: &[Vertex<0>], rs: &RasterState) -> Vec<u32> {
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut count = vec![0u32; (w * h) as usize];
    draw_triangles(&mut fb, None, verts, rs, &FragmentState::default(), |f| {
        count[(f.y * w + f.x) as usize] += 1;
        Some([255; 4])
    })
    .unwrap();
    count
}

#[test]
fn top_left_rule_on_edges_through_pixel_centres() {
    // A rectangle from (1.5, 1.5) to (5.5, 4.5): its left and top edges
    // pass through the centres of column 1 and row 1 (included, D3D's rule),
    // its right and bottom edges through column 5 and row 4 (excluded).
    let (w, h) = (8, 8);
    let r = [(1.5, 1.5), (5.5, 1.5), (5.5, 4.5), (1.5, 4.5)];
    for tris in [
        [[r[0], r[1], r[2]], [r[0], r[2], r[3]]],
        [[r[0], r[1], r[3]], [r[1], r[2], r[3]]],
    ] {
        for order in [false, true] {
            let t: Vec<[(f64, f64); 3]> = tris
                .iter()
                .map(|t| if order { [t[0], t[2], t[1]] } else { *t })
                .collect();
            let c = coverage_counts(w, h, &t, &RasterState::new(w, h));
            for y in 0..h {
                for x in 0..w {
                    let want = (1..=4).contains(&x) && (1..=3).contains(&y);
                    assert_eq!(
                        c[(y * w + x) as usize],
                        want as u32,
                        "pixel ({x},{y}), winding flipped {order}"
                    );
                }
            }
        }
    }
}

fn check_watertight(w: u32, h: u32, tris: &[[(f64, f64); 3]], rs: &RasterState, what: &str) {
    let c = coverage_counts(w, h, tris, rs);
    for (i, &n) in c.iter().enumerate() {
        assert_eq!(
            n,
            1,
            "{what}: pixel ({}, {}) covered {n} times",
            i as u32 % w,
            i as u32 / w
        );
    }
}

#[test]
fn grids_fans_and_random_triangulations_are_watertight() {
    let (w, h) = (64u32, 48u32);
    let mut rng = Rng::new(99);
    for sub in [8u32, 4, 0] {
        let mut rs = RasterState::new(w, h);
        rs.subpixel_bits = sub;
        for trial in 0..6 {
            // A jittered grid spanning past the target: every pixel once.
            let (nx, ny) = (7usize, 5usize);
            let mut p = vec![vec![(0.0, 0.0); nx + 1]; ny + 1];
            for j in 0..=ny {
                for i in 0..=nx {
                    let jit = |rng: &mut Rng, k: usize, n: usize| {
                        if k == 0 || k == n {
                            0.0
                        } else {
                            (rng.next() % 1000) as f64 / 1000.0 * 6.0 - 3.0
                        }
                    };
                    p[j][i] = (
                        -4.0 + i as f64 * (w as f64 + 8.0) / nx as f64 + jit(&mut rng, i, nx),
                        -4.0 + j as f64 * (h as f64 + 8.0) / ny as f64 + jit(&mut rng, j, ny),
                    );
                }
            }
            let mut tris = Vec::new();
            for j in 0..ny {
                for i in 0..nx {
                    let (a, b, c, d) = (p[j][i], p[j][i + 1], p[j + 1][i + 1], p[j + 1][i]);
                    if (i + j + trial) % 2 == 0 {
                        tris.push([a, b, c]);
                        tris.push([a, c, d]);
                    } else {
                        tris.push([a, b, d]);
                        tris.push([b, c, d]);
                    }
                }
            }
            check_watertight(w, h, &tris, &rs, &format!("grid, {sub} sub-pixel bits"));
            // A fan round an interior point, its rim past the target.
            let (cx, cy) = (
                10.0 + (rng.next() % 40) as f64 + 0.37,
                8.0 + (rng.next() % 30) as f64 + 0.61,
            );
            let rim = [
                (-5.0, -5.0),
                (w as f64 / 2.0, -7.0),
                (w as f64 + 5.0, -5.0),
                (w as f64 + 6.0, h as f64 / 2.0),
                (w as f64 + 5.0, h as f64 + 5.0),
                (-2.0, h as f64 + 6.0),
                (-6.0, h as f64 / 3.0),
            ];
            let fan: Vec<_> = (0..rim.len())
                .map(|k| [(cx, cy), rim[k], rim[(k + 1) % rim.len()]])
                .collect();
            check_watertight(w, h, &fan, &rs, &format!("fan, {sub} sub-pixel bits"));
        }
    }
}

#[test]
fn shared_edges_at_every_offset_and_scale_cover_once() {
    // Two triangles of a quad split along a diagonal, the quad at random
    // sub-pixel offsets and scales: the diagonal's pixels are drawn once.
    let (w, h) = (40u32, 40u32);
    let mut rng = Rng::new(5);
    for _ in 0..300 {
        let f = |rng: &mut Rng| (rng.next() % 100_000) as f64 / 100_000.0;
        let (x0, y0) = (f(&mut rng) * 10.0, f(&mut rng) * 10.0);
        let (x1, y1) = (x0 + 5.0 + f(&mut rng) * 25.0, y0 + 5.0 + f(&mut rng) * 25.0);
        let (a, b, c, d) = (
            (x0, y0),
            (x1, y0 + f(&mut rng) * 3.0),
            (x1 - f(&mut rng) * 3.0, y1),
            (x0, y1),
        );
        let c2 = coverage_counts(w, h, &[[a, b, c], [a, c, d]], &RasterState::new(w, h));
        assert!(
            c2.iter().all(|&n| n <= 1),
            "a pixel of the shared diagonal was drawn twice"
        );
        // Against the union drawn as the same quad split the other way.
        let c3 = coverage_counts(w, h, &[[a, b, d], [b, c, d]], &RasterState::new(w, h));
        let (n2, n3) = (c2.iter().sum::<u32>(), c3.iter().sum::<u32>());
        // The outline is the same; only pixels on the two diagonals can
        // differ, and each covered pixel is covered once.
        assert!(n2.abs_diff(n3) <= 2 * (w + h), "{n2} vs {n3}");
    }
}

#[test]
fn t_junction_mesh_cracks_where_the_rasterizer_is_not_to_blame() {
    // A big triangle beside two small ones whose shared vertex lies on the
    // big one's edge but off the snapping grid: a T-junction. With the
    // vertex exactly on the edge the mesh is still crack-free in exact
    // arithmetic, but snapping moves it off the edge: pixels are missed or
    // doubled. The same shape without the T-junction is watertight.
    let (w, h) = (64u32, 64u32);
    let mut rs = RasterState::new(w, h);
    rs.subpixel_bits = 0;
    let mut flaws = 0;
    let mut rng = Rng::new(8);
    for _ in 0..50 {
        let t = 0.2 + (rng.next() % 600) as f64 / 1000.0;
        // A square past the target, split along the diagonal A–C.
        let (pa, pb, pc, pd) = (
            (-2.0, -2.0),
            (66.0, -2.0),
            (66.0, 45.0 + (rng.next() % 20) as f64),
            (-2.0, 66.0),
        );
        let pe = (66.0, 66.0);
        // M on the diagonal, generally off the snapping grid.
        let m = (pa.0 + t * (pc.0 - pa.0), pa.1 + t * (pc.1 - pa.1));
        let whole = [[pa, pb, pc], [pa, pc, pd], [pc, pe, pd]];
        let ok = coverage_counts(w, h, &whole, &rs);
        assert!(ok.iter().all(|&n| n == 1), "a shared-edge mesh must be watertight");
        // The same with A–C–D split at M: a T-junction on the diagonal.
        let tj = [[pa, pb, pc], [pa, m, pd], [m, pc, pd], [pc, pe, pd]];
        flaws += coverage_counts(w, h, &tj, &rs).iter().filter(|&&n| n != 1).count();
    }
    assert!(
        flaws > 0,
        "the T-junction mesh should show cracks or overlaps at 0 sub-pixel bits"
    );
}

#[test]
fn perspective_correct_against_an_analytic_ray_cast() {
    // A floor y = −1 seen by a camera at the origin looking down −z, rolled
    // by 0.3 rad so that depth varies along rows too; the varyings are the
    // floor's x and z in texels (1024 per unit). At every pixel the
    // ray-cast texel coordinate is compared with the interpolated one.
    let (w, h) = (256u32, 256u32);
    let roll = 0.3f64;
    let proj = Mat4::perspective(1.0, 1.0, 0.5, 100.0);
    let view = Mat4::rotate(roll as f32, [0.0, 0.0, 1.0]);
    let mvp = proj.mul(&view);
    let texels = 1024.0f64;
    let quad = [
        (-4.0f32, -1.0f32, -0.6f32),
        (4.0, -1.0, -0.6),
        (4.0, -1.0, -40.0),
        (-4.0, -1.0, -40.0),
    ];
    let vert = |p: (f32, f32, f32)| {
        Vertex::new(
            mvp.apply([p.0, p.1, p.2, 1.0]),
            [p.0 * texels as f32, p.2 * texels as f32],
        )
    };
    let verts: Vec<Vertex<2>> = [0, 1, 2, 0, 2, 3].iter().map(|&i| vert(quad[i])).collect();
    let m = proj.0;
    // The ray through window point (px, py), un-rolled, meets y = −1.
    let ref_uv = |px: f64, py: f64| -> Option<(f64, f64)> {
        let nx = px / w as f64 * 2.0 - 1.0;
        let ny = 1.0 - py / h as f64 * 2.0;
        let d = (nx / m[0][0] as f64, ny / m[1][1] as f64, -1.0);
        let (c, sn) = (roll.cos(), roll.sin());
        let d = (c * d.0 + sn * d.1, -sn * d.0 + c * d.1, d.2);
        if d.1 >= 0.0 {
            return None;
        }
        let t = -1.0 / d.1;
        Some((d.0 * t * texels, d.2 * t * texels))
    };
    let mut worst = [0f64; 3];
    let mut mean_abs = [0f64; 3];
    for (k, interp) in [
        Interpolation::Perspective,
        Interpolation::PerspectiveEvery(16),
        Interpolation::Affine,
    ]
    .into_iter()
    .enumerate()
    {
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut rs = RasterState::new(w, h);
        rs.interpolation = interp;
        let mut n = 0;
        draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
            let (cx, cy) = (f.x as f64 + 0.5, f.y as f64 + 0.5);
            let (Some(a), Some(b), Some(c)) = (ref_uv(cx, cy), ref_uv(cx + 0.01, cy), ref_uv(cx, cy + 0.01)) else {
                return Some([0; 4]);
            };
            // Vertices snap to 1/256 pixel: allow the texel change that a
            // 1/256-pixel move causes here (the reference's own gradient).
            let grad = ((b.0 - a.0).abs() + (c.0 - a.0).abs() + (b.1 - a.1).abs() + (c.1 - a.1).abs()) / 0.01;
            let err = (f.varyings[0] as f64 - a.0)
                .abs()
                .max((f.varyings[1] as f64 - a.1).abs());
            worst[k] = worst[k].max(err / (1e-3 + grad / 256.0));
            mean_abs[k] += err;
            n += 1;
            Some([0; 4])
        })
        .unwrap();
        assert!(n > 10_000);
        mean_abs[k] /= n as f64;
    }
    // Errors in units of the allowance (1e-3 texel + the snapping move).
    eprintln!(
        "worst error / allowance: perspective {:.3}, every 16 px {:.1}, affine {:.1}",
        worst[0], worst[1], worst[2]
    );
    eprintln!(
        "mean texel error: perspective {:.4}, every 16 px {:.3}, affine {:.1}",
        mean_abs[0], mean_abs[1], mean_abs[2]
    );
    assert!(worst[0] <= 1.0, "perspective error {} allowances", worst[0]);
    assert!(worst[2] > 1000.0, "affine must fail on a floor to the horizon");
    assert!(
        mean_abs[1] > 2.0 * mean_abs[0] && mean_abs[2] > 10.0 * mean_abs[1],
        "the approximations must be worse, in order: {mean_abs:?}"
    );
}

#[test]
fn perspective_interpolation_is_exact_to_a_thousandth_texel_at_1024() {
    // Vertices exactly on the pixel grid with power-of-two w, so snapping
    // and the divide are exact: the interpolated texel coordinate must
    // match the ray cast of the same triangle within 1e-3 texel.
    let (w, h) = (1024u32, 1024u32);
    // Window positions and w; clip = (ndc·w, w).
    let win = [
        (0.0f64, 1024.0f64, 1.0f64),
        (1024.0, 1024.0, 1.0),
        (1024.0, 0.0, 16.0),
        (0.0, 0.0, 16.0),
    ];
    let uv = [(0.0f32, 0.0f32), (1024.0, 0.0), (1024.0, 1024.0), (0.0, 1024.0)];
    let vert = |i: usize| {
        let (x, y, ww) = win[i];
        let (nx, ny) = (x / w as f64 * 2.0 - 1.0, 1.0 - y / h as f64 * 2.0);
        Vertex::new([(nx * ww) as f32, (ny * ww) as f32, 0.0, ww as f32], [uv[i].0, uv[i].1])
    };
    let tris = [[0usize, 1, 2], [0, 2, 3]];
    for tri in tris {
        let verts: Vec<Vertex<2>> = tri.iter().map(|&i| vert(i)).collect();
        // Eye-space points of the corners: P = (ndc_x·w, ndc_y·w, w).
        let p: Vec<[f64; 3]> = tri
            .iter()
            .map(|&i| {
                let (x, y, ww) = win[i];
                [(x / w as f64 * 2.0 - 1.0) * ww, (1.0 - y / h as f64 * 2.0) * ww, ww]
            })
            .collect();
        let mut worst = 0f64;
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        draw_triangles(
            &mut fb,
            None,
            &verts,
            &RasterState::new(w, h),
            &FragmentState::default(),
            |f| {
                // Ray (ndc_x, ndc_y, 1)·s against the triangle's plane, then 3D
                // barycentrics of the hit point.
                let d = [
                    (f.x as f64 + 0.5) / w as f64 * 2.0 - 1.0,
                    1.0 - (f.y as f64 + 0.5) / h as f64 * 2.0,
                    1.0,
                ];
                let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
                let cross = |a: [f64; 3], b: [f64; 3]| {
                    [
                        a[1] * b[2] - a[2] * b[1],
                        a[2] * b[0] - a[0] * b[2],
                        a[0] * b[1] - a[1] * b[0],
                    ]
                };
                let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                let s = dot(n, p[0]) / dot(n, d);
                let q = [d[0] * s, d[1] * s, d[2] * s];
                let area = dot(n, n);
                let l1 = dot(n, cross(sub(q, p[0]), sub(p[2], p[0]))) / area;
                let l2 = dot(n, cross(sub(p[1], p[0]), sub(q, p[0]))) / area;
                let l0 = 1.0 - l1 - l2;
                let (u0, u1, u2) = (uv[tri[0]], uv[tri[1]], uv[tri[2]]);
                let u = l0 * u0.0 as f64 + l1 * u1.0 as f64 + l2 * u2.0 as f64;
                let v = l0 * u0.1 as f64 + l1 * u1.1 as f64 + l2 * u2.1 as f64;
                worst = worst.max((f.varyings[0] as f64 - u).abs().max((f.varyings[1] as f64 - v).abs()));
                Some([0; 4])
            },
        )
        .unwrap();
        assert!(worst < 1e-3, "worst texel error {worst}");
    }
}

#[test]
fn culling_by_winding() {
    let (w, h) = (16u32, 16u32);
    // Counter-clockwise as seen (y up in NDC).
    let ccw = [
        Vertex::new([-1.0, -1.0, 0.0, 1.0], []),
        Vertex::new([1.0, -1.0, 0.0, 1.0], []),
        Vertex::new([0.0, 1.0, 0.0, 1.0], []),
    ];
    let cw = [ccw[0], ccw[2], ccw[1]];
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut rs = RasterState::new(w, h);
    rs.cull = Cull::Back;
    let mut facing = Vec::new();
    let a = draw_triangles(&mut fb, None, &ccw, &rs, &FragmentState::default(), |f| {
        facing.push(f.front_facing);
        Some([1; 4])
    })
    .unwrap();
    let b = draw_triangles(&mut fb, None, &cw, &rs, &FragmentState::default(), |_| Some([1; 4])).unwrap();
    assert!(a.fragments > 0 && a.discarded == 0 && facing.iter().all(|&f| f));
    assert_eq!((b.fragments, b.discarded), (0, 1));
    rs.front_ccw = false;
    let c = draw_triangles(&mut fb, None, &cw, &rs, &FragmentState::default(), |_| Some([1; 4])).unwrap();
    assert_eq!(c.fragments, a.fragments);
}

#[test]
fn near_plane_crossing_never_wraps_around() {
    // A long strip on the floor from behind the eye to far in front: only
    // pixels whose ray really hits the strip in front of the near plane may
    // be drawn (up to one pixel of edge rounding).
    let (w, h) = (128u32, 128u32);
    let proj = Mat4::perspective(1.2, 1.0, 0.1, 50.0);
    let pts = [
        (-1.0f32, -1.0f32, 5.0f32),
        (1.0, -1.0, 5.0),
        (1.0, -1.0, -30.0),
        (-1.0, -1.0, -30.0),
    ];
    let verts: Vec<Vertex<0>> = [0, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| Vertex::new(proj.apply([pts[i].0, pts[i].1, pts[i].2, 1.0]), []))
        .collect();
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut drawn = vec![false; (w * h) as usize];
    let s = draw_triangles(
        &mut fb,
        None,
        &verts,
        &RasterState::new(w, h),
        &FragmentState::default(),
        |f| {
            drawn[(f.y * w + f.x) as usize] = true;
            Some([1; 4])
        },
    )
    .unwrap();
    assert!(s.fragments > 0);
    let m = proj.0;
    let hits = |px: f64, py: f64| {
        let nx = px / w as f64 * 2.0 - 1.0;
        let ny = 1.0 - py / h as f64 * 2.0;
        let d = (nx / m[0][0] as f64, ny / m[1][1] as f64, -1.0);
        if d.1 >= 0.0 {
            return false;
        }
        let t = -1.0 / d.1;
        let (x, z) = (d.0 * t, -t);
        x.abs() <= 1.0 && (-30.0..=-0.1).contains(&z)
    };
    for y in 0..h {
        for x in 0..w {
            if drawn[(y * w + x) as usize] {
                let near =
                    (-1..=1).any(|dy| (-1..=1).any(|dx| hits(x as f64 + 0.5 + dx as f64, y as f64 + 0.5 + dy as f64)));
                assert!(near, "pixel ({x},{y}) drawn but the strip is not there: wrap-around");
            }
        }
    }
    // Nothing in the sky (above the horizon), where a wrapped triangle lands.
    for y in 0..h / 2 - 2 {
        for x in 0..w {
            assert!(!drawn[(y * w + x) as usize], "sky pixel ({x},{y}) drawn");
        }
    }
}

#[test]
fn bad_geometry_is_culled_without_panic() {
    let (w, h) = (32u32, 32u32);
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let rs = RasterState::new(w, h);
    let v = |p: Vec4| Vertex::new(p, [1.0]);
    let cases: Vec<[Vertex<1>; 3]> = vec![
        [
            v([f32::NAN, 0.0, 0.0, 1.0]),
            v([1.0, 0.0, 0.0, 1.0]),
            v([0.0, 1.0, 0.0, 1.0]),
        ],
        [
            v([f32::INFINITY, 0.0, 0.0, 1.0]),
            v([1.0, 0.0, 0.0, 1.0]),
            v([0.0, 1.0, 0.0, 1.0]),
        ],
        [
            v([0.0, 0.0, 0.0, 0.0]),
            v([1.0, 0.0, 0.0, 0.0]),
            v([0.0, 1.0, 0.0, 0.0]),
        ],
        [
            v([0.0, 0.0, 0.0, 1.0]),
            v([0.5, 0.5, 0.0, 1.0]),
            v([1.0, 1.0, 0.0, 1.0]),
        ], // zero area
        [
            v([0.0, 0.0, 0.0, 1.0]),
            v([0.0, 0.0, 0.0, 1.0]),
            v([0.0, 0.0, 0.0, 1.0]),
        ],
        [
            v([-1e30, -1e30, 0.0, 1.0]),
            v([1e30, -1e30, 0.0, 1.0]),
            v([0.0, 1e30, 0.0, 1.0]),
        ], // huge
        [
            v([0.0, 0.0, 0.0, -1.0]),
            v([1.0, 0.0, 0.0, -1.0]),
            v([0.0, 1.0, 0.0, -1.0]),
        ], // behind the eye
        [
            v([-1e5, -1e5, 0.0, 1.0]),
            v([1e5, -1e5, 0.0, 1.0]),
            v([0.0, 1e5, 0.0, 1.0]),
        ], // big: clips exactly
        [
            v([-1.0, -1.0, 0.0, 1e-30]),
            v([1.0, -1.0, 0.0, 1.0]),
            v([0.0, 1.0, 0.0, 1.0]),
        ],
    ];
    let mut nan_vary = cases[3];
    nan_vary[0].varyings[0] = f32::NAN;
    for (i, t) in cases.iter().chain([nan_vary].iter()).enumerate() {
        let s = draw_triangles(&mut fb, None, t, &rs, &FragmentState::default(), |f| {
            assert!(f.x < w && f.y < h);
            Some([1; 4])
        })
        .unwrap();
        match i {
            0 | 1 | 2 | 3 | 4 | 6 | 9 => assert_eq!(s.fragments, 0, "case {i}"),
            7 => assert_eq!(s.fragments, (w * h) as u64, "a big triangle clips to the whole target"),
            // 1e30: far past any guard band; clipped in f32, so only
            // "no panic, no pixel outside, none twice" is promised.
            5 => assert!(s.fragments <= (w * h) as u64),
            _ => {}
        }
    }
    // Indices past the end.
    let verts = [
        v([-1.0, -1.0, 0.0, 1.0]),
        v([1.0, -1.0, 0.0, 1.0]),
        v([0.0, 1.0, 0.0, 1.0]),
    ];
    let s = draw_indexed(
        &mut fb,
        None,
        &verts,
        &[0, 1, 7, 0, 1, 2],
        &rs,
        &FragmentState::default(),
        |_| Some([1; 4]),
    )
    .unwrap();
    assert_eq!((s.triangles, s.discarded), (2, 1));
}

#[test]
fn multisampled_meshes_cover_every_sample_once() {
    use rasterops::fragment::*;
    let (w, h) = (24u32, 20u32);
    for n in [1u32, 2, 4, 8, 16] {
        let mut ms = Multisample::new(w, h, n, Format::Rgba8888).unwrap();
        // Additive: each covering adds 1 to red.
        let add = FragmentState {
            color: ColorOp::Blend(BlendState::new(BlendEquation::Add, BlendFactor::One, BlendFactor::One)),
            ..Default::default()
        };
        let p = [
            (-3.0, -2.0),
            (w as f64 + 3.0, -1.0),
            (w as f64 + 2.0, h as f64 + 3.0),
            (-2.0, h as f64 + 2.0),
            (9.37, 7.81),
            (15.2, 12.6),
        ];
        let tris = [
            [p[0], p[1], p[4]],
            [p[1], p[5], p[4]],
            [p[1], p[2], p[5]],
            [p[2], p[3], p[5]],
            [p[3], p[4], p[5]],
            [p[3], p[0], p[4]],
        ];
        let verts: Vec<Vertex<0>> = tris
            .iter()
            .flat_map(|t| t.iter().map(|&(x, y)| Vertex::new(clip(w, h, x, y), [])))
            .collect();
        draw_triangles_ms(&mut ms, None, &verts, &RasterState::new(w, h), &add, |_| {
            Some([1, 0, 0, 0])
        })
        .unwrap();
        let s = ms.samples_surface();
        for y in 0..h {
            for x in 0..w * n {
                assert_eq!(
                    s.pixel(x, y).unwrap() & 0xff,
                    1,
                    "{n}x: sample {} of pixel ({}, {y})",
                    x % n,
                    x / n
                );
            }
        }
    }
}

#[test]
fn multisampled_edges_approach_the_analytic_area() {
    use rasterops::fragment::*;
    // A thin rotated triangle; per pixel, the resolved coverage against
    // the exact area of pixel ∩ triangle (computed by polygon clipping).
    let (w, h) = (40u32, 40u32);
    let tri = [(3.3, 5.1), (36.7, 12.4), (8.2, 35.9)];
    let area = |px: f64, py: f64| {
        let mut poly = vec![(px, py), (px + 1.0, py), (px + 1.0, py + 1.0), (px, py + 1.0)];
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let c = tri[(k + 2) % 3];
            let side = |p: (f64, f64)| (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
            let sgn = side(c).signum();
            let mut out = Vec::new();
            for i in 0..poly.len() {
                let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                let (fp, fq) = (side(p) * sgn, side(q) * sgn);
                if fp >= 0.0 {
                    out.push(p);
                }
                if (fp >= 0.0) != (fq >= 0.0) {
                    let t = fp / (fp - fq);
                    out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
                }
            }
            poly = out;
            if poly.is_empty() {
                return 0.0;
            }
        }
        let n = poly.len();
        (0..n)
            .map(|i| poly[i].0 * poly[(i + 1) % n].1 - poly[(i + 1) % n].0 * poly[i].1)
            .sum::<f64>()
            .abs()
            / 2.0
    };
    let mut errs = Vec::new();
    for n in [1u32, 4, 16] {
        let mut ms = Multisample::new(w, h, n, Format::Rgba8888).unwrap();
        ms.clear([0, 0, 0, 255]);
        let verts: Vec<Vertex<0>> = tri.iter().map(|&(x, y)| Vertex::new(clip(w, h, x, y), [])).collect();
        draw_triangles_ms(
            &mut ms,
            None,
            &verts,
            &RasterState::new(w, h),
            &FragmentState::default(),
            |_| Some([255, 255, 255, 255]),
        )
        .unwrap();
        let mut out = Surface::new(w, h, Format::Rgba8888).unwrap();
        ms.resolve(&mut out).unwrap();
        let mut sum = 0.0;
        for y in 0..h {
            for x in 0..w {
                let v = (out.pixel(x, y).unwrap() & 0xff) as f64 / 255.0;
                sum += (v - area(x as f64, y as f64)).abs();
            }
        }
        errs.push(sum);
    }
    eprintln!("summed coverage error, 1x / 4x / 16x: {errs:?}");
    assert!(errs[1] < 0.5 * errs[0] && errs[2] < errs[1], "{errs:?}");
}

#[test]
fn one_sample_multisampling_rasterizes_like_the_plain_path() {
    use rasterops::fragment::*;
    // The plain path solves each row's extent from the edge equations;
    // the multisampled one tests every pixel: they must agree, at every
    // sub-pixel precision and for triangles far larger than the target.
    let (w, h) = (32u32, 32u32);
    let mut rng = Rng::new(3);
    for case in 0..400 {
        let scale = [40.0, 40.0, 400.0, 40_000.0][case % 4];
        let p: Vec<(f64, f64)> = (0..3)
            .map(|_| {
                (
                    (rng.next() % 4000) as f64 / 4000.0 * scale - scale / 10.0,
                    (rng.next() % 4000) as f64 / 4000.0 * scale - scale / 10.0,
                )
            })
            .collect();
        let mut rs = RasterState::new(w, h);
        rs.subpixel_bits = (rng.next() % 9) as u32;
        let verts: Vec<Vertex<1>> = p
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| Vertex::new(clip(w, h, x, y), [i as f32 * 100.0]))
            .collect();
        let mut plain = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut ms = Multisample::new(w, h, 1, Format::Rgba8888).unwrap();
        let shade = |f: &FragmentIn<'_, 1>| Some([(f.varyings[0] as u32 % 256) as u8, f.x as u8, f.y as u8, 255]);
        draw_triangles(&mut plain, None, &verts, &rs, &FragmentState::default(), shade).unwrap();
        draw_triangles_ms(&mut ms, None, &verts, &rs, &FragmentState::default(), shade).unwrap();
        let mut out = Surface::new(w, h, Format::Rgba8888).unwrap();
        ms.resolve(&mut out).unwrap();
        assert_eq!(out.bytes(), plain.bytes());
    }
}

#[test]
fn fog_reaches_the_write_model_from_a_varying_or_the_depth() {
    use rasterops::fragment::{Fog, FogMode};
    let (w, h) = (8u32, 8u32);
    // A full-screen quad at window depth 0.5 whose varying 0 (the "eye
    // distance") is 7 everywhere.
    let q = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let v: Vec<Vertex<1>> = [0usize, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| Vertex::new([q[i].0, q[i].1, 0.0, 1.0], [7.0]))
        .collect();
    let fog = Fog {
        mode: FogMode::Linear { start: 0.0, end: 10.0 },
        color: [0, 0, 255, 255],
        color_f32: None,
    };
    let state = FragmentState {
        fog: Some(fog),
        ..Default::default()
    };
    let c = [200u8, 100, 0, 255];
    for (varying, dist) in [(Some(0usize), 7.0f32), (None, 0.5)] {
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut rs = RasterState::new(w, h);
        rs.fog_varying = varying;
        draw_triangles(&mut fb, None, &v, &rs, &state, |_| Some(c)).unwrap();
        let want = u32::from_le_bytes(fog.apply(c, dist));
        for y in 0..h {
            for x in 0..w {
                assert_eq!(fb.pixel(x, y), Some(want), "fog from {varying:?}");
            }
        }
    }
}

/// A triangle inside the view volume (no clipping), w from 0.5 to 10.5:
/// two varyings in [0, 100), and w itself as varying 2.
fn in_view_triangle(rng: &mut Rng) -> Vec<Vertex<3>> {
    (0..3)
        .map(|_| {
            let wv = 0.5 + (rng.next() % 1000) as f32 / 100.0;
            let (x, y) = (
                (rng.next() % 2000) as f32 / 1000.0 - 1.0,
                (rng.next() % 2000) as f32 / 1000.0 - 1.0,
            );
            Vertex::new(
                [x * wv, y * wv, 0.0, wv],
                [(rng.next() % 100) as f32, (rng.next() % 100) as f32, wv],
            )
        })
        .collect()
}

#[test]
fn derivative_bounds_hold_over_every_fragment() {
    let (w, h) = (64u32, 64u32);
    let mut rng = Rng::new(21);
    let mut tight = 0f64;
    for _ in 0..200 {
        let verts: Vec<Vertex<2>> = in_view_triangle(&mut rng)
            .into_iter()
            .map(|v| Vertex::new(v.position, [v.varyings[0], v.varyings[1]]))
            .collect();
        for interp in [Interpolation::Perspective, Interpolation::Affine] {
            let mut rs = RasterState::new(w, h);
            rs.interpolation = interp;
            let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
            draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
                let b = f.derivative_bounds();
                let (dx, dy) = f.derivatives();
                for k in 0..2 {
                    assert!(
                        dx[k].abs() <= b[k][0] * 1.0001 + 1e-4 && dy[k].abs() <= b[k][1] * 1.0001 + 1e-4,
                        "{interp:?}: bound {:?} < derivative ({}, {})",
                        b[k],
                        dx[k],
                        dy[k]
                    );
                    if b[k][0] > 0.0 {
                        tight = tight.max((dx[k].abs() / b[k][0]) as f64);
                    }
                }
                Some([0; 4])
            })
            .unwrap();
        }
    }
    // The bound is attained (at a vertex) on some triangle: not vacuous.
    assert!(tight > 0.9, "bounds never approached: {tight}");
}

/// Least squares over `(t, value)` of `value = a·t + b`: `[a, b]`.
fn fit_line(pts: &[(f64, f64)]) -> [f64; 2] {
    let n = pts.len() as f64;
    let (st, sv) = pts.iter().fold((0.0, 0.0), |(a, b), &(t, v)| (a + t, b + v));
    let (mt, mv) = (st / n, sv / n);
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), &(t, v)| {
        (a + (t - mt) * (v - mv), b + (t - mt) * (t - mt))
    });
    let a = if den > 0.0 { num / den } else { 0.0 };
    [a, mv - a * mt]
}

/// Least squares over `(x, y, value)` of `value = a·x + b·y + c`.
fn fit_plane(pts: &[(f64, f64, f64)]) -> [f64; 3] {
    // Normal equations, solved by Cramer's rule.
    let mut m = [[0f64; 3]; 3];
    let mut r = [0f64; 3];
    for &(x, y, v) in pts {
        let row = [x, y, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += row[i] * row[j];
            }
            r[i] += row[i] * v;
        }
    }
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(m);
    core::array::from_fn(|k| {
        let mut mk = m;
        for i in 0..3 {
            mk[i][k] = r[i];
        }
        det(mk) / d
    })
}

/// (x, y, V, ∂a/∂x, ∂a/∂y) of a fragment, for a = varyings 0 and 1.
type Sample = (f64, f64, f64, [f64; 2], [f64; 2]);

/// The derivative bounds are what they claim to be, no looser: with
/// perspective, max over the vertices of |L| over the least V² at a
/// vertex (∂a/∂x = L_x/V², L_x linear in y; ∂a/∂y = L_y/V², L_y linear in
/// x; V = 1/w linear). The test measures V (a varying carrying w gives
/// 1/V at each pixel), L_x and L_y at every fragment, fits their lines and
/// plane, evaluates them at the vertices, and compares the bound with that;
/// affine bounds are the constant derivatives themselves.
#[test]
fn derivative_bounds_are_the_vertex_formula() {
    let (w, h) = (64u32, 64u32);
    let mut rng = Rng::new(23);
    let mut compared = 0;
    for case in 0..150 {
        let verts = in_view_triangle(&mut rng);
        let affine = case % 4 == 3;
        let mut rs = RasterState::new(w, h);
        if affine {
            rs.interpolation = Interpolation::Affine;
        }
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut bounds = [[0f32; 2]; 3];
        let mut frags: Vec<Sample> = Vec::new();
        draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
            bounds = *f.derivative_bounds();
            let (dx, dy) = f.derivatives();
            frags.push((
                f.x as f64,
                f.y as f64,
                1.0 / f.varyings[2] as f64,
                [dx[0] as f64, dx[1] as f64],
                [dy[0] as f64, dy[1] as f64],
            ));
            Some([0; 4])
        })
        .unwrap();
        let rows = frags
            .iter()
            .map(|f| f.1 as i64)
            .collect::<std::collections::BTreeSet<_>>()
            .len();
        let cols = frags
            .iter()
            .map(|f| f.0 as i64)
            .collect::<std::collections::BTreeSet<_>>()
            .len();
        if frags.len() < 30 || rows < 4 || cols < 4 {
            continue;
        }
        if affine {
            for k in 0..2 {
                let (bx, by) = (bounds[k][0] as f64, bounds[k][1] as f64);
                assert!(
                    (bx - frags[0].3[k].abs()).abs() <= 1e-5 * bx.max(1e-3),
                    "affine x bound {bx}"
                );
                assert!(
                    (by - frags[0].4[k].abs()).abs() <= 1e-5 * by.max(1e-3),
                    "affine y bound {by}"
                );
            }
            compared += 1;
            continue;
        }
        let vplane = fit_plane(&frags.iter().map(|f| (f.0, f.1, f.2)).collect::<Vec<_>>());
        // The vertices in the fragments' coordinates: window position, y up
        // or down, pixel centres at whole numbers or halves; the right
        // choice puts V at each vertex at 1/w.
        let at = |p: &[f64; 3], x: f64, y: f64| p[0] * x + p[1] * y + p[2];
        let candidates: Vec<Vec<(f64, f64)>> = [(false, 0.0), (false, -0.5), (true, 0.0), (true, -0.5)]
            .iter()
            .map(|&(flip, off)| {
                verts
                    .iter()
                    .map(|v| {
                        let (nx, ny) = (v.position[0] / v.position[3], v.position[1] / v.position[3]);
                        let wy = if flip { (1.0 - ny) * 0.5 } else { (ny + 1.0) * 0.5 };
                        ((nx as f64 + 1.0) * 0.5 * w as f64 + off, wy as f64 * h as f64 + off)
                    })
                    .collect()
            })
            .collect();
        let miss = |c: &Vec<(f64, f64)>| {
            c.iter()
                .zip(&verts)
                .map(|(&(x, y), v)| (at(&vplane, x, y) - 1.0 / v.position[3] as f64).abs() * v.position[3] as f64)
                .fold(0.0, f64::max)
        };
        let best = candidates.iter().min_by(|a, b| miss(a).total_cmp(&miss(b))).unwrap();
        // Vertices snap to the sub-pixel grid: V there is 1/w to within that.
        assert!(miss(best) < 1e-2, "no vertex placement fits V: {}", miss(best));
        let vmin = best.iter().map(|&(x, y)| at(&vplane, x, y)).fold(f64::MAX, f64::min);
        for k in 0..2 {
            // L_x = ∂a/∂x · V² is linear in y, L_y = ∂a/∂y · V² in x.
            let lx = fit_line(&frags.iter().map(|f| (f.1, f.3[k] * f.2 * f.2)).collect::<Vec<_>>());
            let ly = fit_line(&frags.iter().map(|f| (f.0, f.4[k] * f.2 * f.2)).collect::<Vec<_>>());
            let mx = best.iter().map(|&(_, y)| (lx[0] * y + lx[1]).abs()).fold(0.0, f64::max);
            let my = best.iter().map(|&(x, _)| (ly[0] * x + ly[1]).abs()).fold(0.0, f64::max);
            let (want_x, want_y) = (mx / (vmin * vmin), my / (vmin * vmin));
            let (bx, by) = (bounds[k][0] as f64, bounds[k][1] as f64);
            assert!(
                (bx - want_x).abs() <= 1e-2 * want_x + 1e-6,
                "case {case} varying {k}: x bound {bx}, vertex formula {want_x}"
            );
            assert!(
                (by - want_y).abs() <= 1e-2 * want_y + 1e-6,
                "case {case} varying {k}: y bound {by}, vertex formula {want_y}"
            );
        }
        compared += 1;
    }
    assert!(compared > 60, "only {compared} triangles compared");
}

/// Snapping is the same on both sides of the window origin: a triangle
/// whose vertex lies left of the window (x < 0) and whose long edge runs
/// through pixel centres covers the same pixels as its copy moved 8 pixels
/// right, where every vertex is on screen.
#[test]
fn snapping_is_translation_invariant_across_the_origin() {
    let (w, h) = (32u32, 16u32);
    for dx in [-3.5f64, -0.5, -7.25] {
        // The long edge has slope 1 (or a quarter-pixel offset from it).
        let t = |ox: f64| [(dx + ox, 0.5), (dx + ox + 12.0, 12.5), (dx + ox, 12.5)];
        let rs = RasterState::new(w, h);
        let left = coverage_counts(w, h, &[t(0.0)], &rs);
        let right = coverage_counts(w, h, &[t(8.0)], &rs);
        for y in 0..h {
            for x in 0..w - 8 {
                assert_eq!(
                    left[(y * w + x) as usize],
                    right[(y * w + x + 8) as usize],
                    "pixel ({x},{y}) for a vertex at x = {dx}"
                );
            }
        }
        assert!(left.iter().sum::<u32>() > 5, "{dx}: {}", left.iter().sum::<u32>());
    }
}

/// `Interpolation::PerspectiveEvery(n)` as documented: exact at every
/// n-th pixel of a span (counted from the span's first pixel, and at its
/// last), affine between. Against the exact values of the same triangle
/// drawn with `Perspective`, per fragment.
#[test]
fn perspective_every_n_is_exact_at_anchors_and_affine_between() {
    use std::collections::HashMap;
    let (w, h) = (48u32, 40u32);
    let mut rng = Rng::new(29);
    let mut compared = 0;
    for case in 0..60 {
        let n = [2u32, 4, 7, 16][case % 4];
        let verts = in_view_triangle(&mut rng);
        let draw = |interp: Interpolation| {
            let mut rs = RasterState::new(w, h);
            rs.interpolation = interp;
            let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
            let mut at: HashMap<(u32, u32), [f32; 3]> = HashMap::new();
            draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
                at.insert((f.x, f.y), f.varyings);
                Some([0; 4])
            })
            .unwrap();
            at
        };
        let (exact, every) = (
            draw(Interpolation::Perspective),
            draw(Interpolation::PerspectiveEvery(n)),
        );
        assert_eq!(exact.len(), every.len());
        for (&(x, y), got) in &every {
            // The span of row y: its first and one past its last pixel.
            let x0 = (0..=x)
                .rev()
                .take_while(|&c| every.contains_key(&(c, y)))
                .last()
                .unwrap();
            let x1 = (x..w).take_while(|&c| every.contains_key(&(c, y))).last().unwrap() + 1;
            let xa = x0 + (x - x0) / n * n;
            let xb = (xa + n).min(x1 - 1);
            for k in 0..3 {
                let want = if xb <= xa {
                    exact[&(xa, y)][k] as f64
                } else {
                    let (a, b) = (exact[&(xa, y)][k] as f64, exact[&(xb, y)][k] as f64);
                    a + (b - a) * (x - xa) as f64 / (xb - xa) as f64
                };
                assert!(
                    (got[k] as f64 - want).abs() <= 1e-4 * want.abs().max(1.0),
                    "case {case}, every {n}: ({x}, {y}) varying {k}: {} vs {want} (span {x0}..{x1})",
                    got[k]
                );
            }
            compared += 1;
        }
    }
    assert!(compared > 5000, "{compared}");
}

/// Polygon offset moves the depth each fragment sees by one constant per
/// triangle, upward for a positive factor and units (GL 4.6 §14.6.5).
#[test]
fn polygon_offset_moves_fragment_depths_as_span_depths() {
    let (w, h) = (40u32, 32u32);
    let mut rng = Rng::new(31);
    for case in 0..40 {
        let verts = in_view_triangle(&mut rng);
        let verts: Vec<Vertex<3>> = verts
            .into_iter()
            .map(|mut v| {
                v.position[2] = ((rng.next() % 100) as f32 / 200.0) * v.position[3];
                v
            })
            .collect();
        let depths = |offset: (f32, f32)| {
            let mut rs = RasterState::new(w, h);
            rs.polygon_offset = offset;
            let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
            let mut per_fragment = Vec::new();
            draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
                per_fragment.push(((f.x, f.y), f.depth as f64));
                Some([0; 4])
            })
            .unwrap();
            per_fragment.sort_by_key(|p| p.0);
            per_fragment
        };
        let (plain, moved) = (depths((0.0, 0.0)), depths((1.5, 8.0)));
        assert_eq!(plain.len(), moved.len());
        if plain.is_empty() {
            continue;
        }
        let shift = moved[0].1 - plain[0].1;
        assert!(shift > 0.0, "case {case}: offset {shift}");
        // The span path's depths (what the depth test stores) move alike.
        let mut rs = RasterState::new(w, h);
        rs.polygon_offset = (1.5, 8.0);
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut ds = DepthStencil::new(w, h, DepthFormat::D32F, false).unwrap();
        let always = FragmentState {
            depth: Some(DepthState {
                func: CompareFunc::Always,
                write: true,
            }),
            ..Default::default()
        };
        draw_triangles(&mut fb, Some(&mut ds), &verts, &rs, &always, |_| Some([0; 4])).unwrap();
        for &((x, y), z) in &moved {
            let Some(DepthValue::Float(stored)) = ds.depth(x, y, 0) else {
                panic!("no D32F depth at ({x}, {y})");
            };
            assert!(
                (stored as f64 - z.clamp(0.0, 1.0)).abs() <= 1e-6,
                "case {case}: ({x}, {y}) stored {stored}, fragment depth {z}"
            );
        }
        for (p, m) in plain.iter().zip(&moved) {
            assert_eq!(p.0, m.0);
            assert!(
                ((m.1 - p.1) - shift).abs() <= 1e-6,
                "case {case}: ({}, {}) moved by {} not {shift}",
                p.0 .0,
                p.0 .1,
                m.1 - p.1
            );
        }
    }
}

/// Snapping moves coverage, not texture coordinates: on the chart's floor
/// to the horizon under NEAREST / REPEAT, every covered pixel whose exact
/// texel (the ray through its centre meets the floor there) lies more than
/// 1e-3 texel from a texel edge reads exactly that texel. Planes built from
/// the snapped vertices move the coordinate by up to 1/512 pixel, which
/// near the horizon is many texels.
#[test]
fn floor_pixels_sample_the_texel_their_ray_hits() {
    use crate::scenes::{scenes, H, W};
    use rasterops::raster::shaders::Textured;
    use rasterops::texture::{Filter, Sampler, Texture, Wrap};
    // Each texel names itself: red its column, green its row.
    let n = 256u32;
    let texels = (0..n * n).map(|i| [(i % n) as u8, (i / n) as u8, 0, 255]).collect();
    let tex = Texture::from_texels(n, n, texels).unwrap();
    let s = Sampler {
        min_filter: Filter::Nearest,
        mag_filter: Filter::Nearest,
        wrap_s: Wrap::Repeat,
        wrap_t: Wrap::Repeat,
        ..Sampler::default()
    };
    let floor = &scenes(0.0)[0];
    assert_eq!(floor.name, "floor");
    let mut fb = Surface::new(W, H, Format::Rgba8888).unwrap();
    let rs = RasterState::new(W, H);
    draw_triangles_with(
        &mut fb,
        None,
        &floor.mesh,
        &rs,
        &FragmentState::default(),
        Textured::new(&tex, &s),
    )
    .unwrap();
    let (mut checked, mut wrong) = (0usize, Vec::new());
    for y in 0..H {
        for x in 0..W {
            let Some((u, v)) = (floor.hit)(x as f64 + 0.5, y as f64 + 0.5) else {
                continue;
            };
            let (tu, tv) = (u * n as f64, v * n as f64);
            let edge = |t: f64| (t - t.round()).abs();
            let p = &fb.bytes()[((y * W + x) * 4) as usize..][..4];
            if edge(tu).min(edge(tv)) <= 1e-3 || p[3] == 0 {
                continue;
            }
            checked += 1;
            let want = (
                tu.floor().rem_euclid(n as f64) as u8,
                tv.floor().rem_euclid(n as f64) as u8,
            );
            if (p[0], p[1]) != want {
                wrong.push((x, y, (p[0], p[1]), want, tu, tv));
            }
        }
    }
    assert!(checked > 50_000, "only {checked} pixels checked");
    assert!(
        wrong.is_empty(),
        "{} of {checked} pixels read another texel, first (x, y, got, want, exact u, v): {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(4)]
    );
}

/// `FragmentIn::triangle_id`: one id for all the fragments of a
/// triangle, and a different one for every other triangle of the draw and
/// of later draws (past a block of 1024 ids too).
#[test]
fn triangle_ids_differ_between_triangles_and_draws() {
    let (w, h) = (80u32, 80u32);
    let mut verts: Vec<Vertex<0>> = Vec::new();
    // 1600 triangles, one per 2x2 cell, each covering its cell's top-left
    // pixel centre.
    for cy in 0..40 {
        for cx in 0..40 {
            let (x, y) = (cx as f64 * 2.0, cy as f64 * 2.0);
            for (px, py) in [(x, y), (x + 1.8, y), (x, y + 1.8)] {
                verts.push(Vertex::new(clip(w, h, px, py), []));
            }
        }
    }
    let mut seen = std::collections::HashMap::new();
    for draw in 0..2 {
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut ids = std::collections::HashMap::new();
        draw_triangles(
            &mut fb,
            None,
            &verts,
            &RasterState::new(w, h),
            &FragmentState::default(),
            |f| {
                let tri = (f.y / 2 * 40 + f.x / 2) as usize;
                let id = *ids.entry(tri).or_insert(f.triangle_id());
                assert_eq!(id, f.triangle_id(), "triangle {tri} changed id at ({}, {})", f.x, f.y);
                Some([255; 4])
            },
        )
        .unwrap();
        assert_eq!(ids.len(), 1600);
        for (tri, id) in ids {
            assert_eq!(seen.insert(id, (draw, tri)), None, "id {id} given twice");
        }
    }
}

/// A triangle with one vertex at x = −10^38, z = 3·10^10 (far outside the
/// guard band and the far plane) and one behind the near plane: clipping
/// cuts the edge between them, where from the far end the cut's t rounds
/// to 1 and the point cancels to the origin, folding the clipped polygon
/// over itself. Every pixel must be shaded at most once, and the pixels
/// left of the near vertices' column (inside the triangle) at least once.
#[test]
fn clipping_an_edge_to_a_vertex_far_outside_keeps_the_polygon_flat() {
    let (w, h) = (29u32, 25u32);
    let verts: Vec<Vertex<0>> = [
        [-1e38f32, -1e30, 30_928_534_000.0, 1.771],
        [7.789857e-14, 1.439, 1.115, 2.45],
        [1e-44, -1.991, -1.989, 0.75],
    ]
    .into_iter()
    .map(|p| Vertex::new(p, []))
    .collect();
    let count = vertex_coverage_counts(w, h, &verts, &RasterState::new(w, h));
    let twice: Vec<(u32, u32)> = (0..w * h)
        .filter(|&i| count[i as usize] > 1)
        .map(|i| (i % w, i / w))
        .collect();
    assert!(twice.is_empty(), "shaded twice: {twice:?}");
    assert!(count.iter().filter(|&&c| c == 1).count() > 100);
}

/// An indexed draw is the draw of the triangles its indices name: on the
/// chart's meshes, with a depth plane, back faces culled, a span shader,
/// and some index triples past the end, `draw_indexed_with` writes the
/// same colours and depths as `draw_triangles_with` over the list of the
/// valid triangles, and its stats add the invalid ones as discarded.
#[test]
fn indexed_draws_are_the_listed_draw_of_their_triangles() {
    use crate::scenes::{scenes, H, W};
    use rasterops::raster::shaders::Textured;
    use rasterops::texture::{Sampler, Texture};
    let texels = (0..64 * 64u32)
        .map(|i| [(i * 7) as u8, (i / 64 * 5) as u8, (i % 64 * 3) as u8, 255])
        .collect();
    let mut tex = Texture::from_texels(64, 64, texels).unwrap();
    tex.generate_mipmaps(false);
    let s = Sampler::default();
    let fs = FragmentState {
        depth: Some(DepthState {
            func: CompareFunc::Less,
            write: true,
        }),
        ..Default::default()
    };
    let mut rs = RasterState::new(W, H);
    rs.cull = Cull::Back;
    let mut rng = Rng::new(0x51de_0bad_cafe_f00d);
    let mut culled = 0;
    for scene in scenes(0.0) {
        let n = scene.mesh.len() as u32;
        // Every triangle, each in a random rotation of its corners (the
        // same triangle), some with an index past the end.
        let (mut indices, mut listed, mut bad) = (Vec::new(), Vec::new(), 0u64);
        for t in 0..n / 3 {
            let r = (rng.next() % 3) as u32;
            let mut tri: [u32; 3] = core::array::from_fn(|k| 3 * t + (k as u32 + r) % 3);
            if rng.next() % 16 == 0 {
                tri[(rng.next() % 3) as usize] = n + (rng.next() % 5) as u32;
                bad += 1;
            } else {
                listed.extend(tri.map(|i| scene.mesh[i as usize]));
            }
            indices.extend(tri);
        }
        let draw = |indexed: bool| {
            let mut fb = Surface::new(W, H, Format::Rgba8888).unwrap();
            let mut ds = DepthStencil::new(W, H, DepthFormat::D24S8, false).unwrap();
            let sh = Textured::new(&tex, &s);
            let st = if indexed {
                draw_indexed_with(&mut fb, Some(&mut ds), &scene.mesh, &indices, &rs, &fs, sh)
            } else {
                draw_triangles_with(&mut fb, Some(&mut ds), &listed, &rs, &fs, sh)
            }
            .unwrap();
            (fb, ds, st)
        };
        let ((fa, da, sa), (fb, db, sb)) = (draw(true), draw(false));
        assert!(fa.bytes() == fb.bytes(), "{}: colours differ", scene.name);
        for (x, y) in (0..H).flat_map(|y| (0..W).map(move |x| (x, y))) {
            assert_eq!(
                da.depth(x, y, 0),
                db.depth(x, y, 0),
                "{}: depth at ({x}, {y})",
                scene.name
            );
        }
        assert!(sb.fragments > 0, "{}: {sb:?}", scene.name);
        culled += sb.discarded;
        assert_eq!(
            (sa.triangles, sa.discarded, sa.fragments),
            (sb.triangles + bad, sb.discarded + bad, sb.fragments),
            "{}",
            scene.name
        );
    }
    // The meshes have back faces: the culling path is exercised.
    assert!(culled > 100, "{culled} culled");
}

/// A plane whose depth test is off is neither read nor written (GL writes
/// depth only while the test is enabled): with a cleared plane attached,
/// overlapping triangles at random depths draw in submission order, as
/// with no plane at all, and the plane keeps its clear value. The same
/// draw with the test on must differ, or the scene proves nothing.
#[test]
fn a_plane_with_its_depth_test_off_is_neither_read_nor_written() {
    let (w, h) = (48u32, 40u32);
    let mut rng = Rng::new(0xd0e5_0ff0_0000_0001);
    let mut verts: Vec<Vertex<1>> = Vec::new();
    for t in 0..60 {
        let z = (rng.next() % 2001) as f32 / 1000.0 - 1.0;
        for _ in 0..3 {
            let x = (rng.next() % 2001) as f32 / 1000.0 - 1.0;
            let y = (rng.next() % 2001) as f32 / 1000.0 - 1.0;
            verts.push(Vertex::new([x, y, z, 1.0], [t as f32]));
        }
    }
    let shader = |f: &FragmentIn<'_, 1>| Some([f.varyings[0] as u8 * 4, (f.depth * 255.0) as u8, f.x as u8, 255]);
    let rs = RasterState::new(w, h);
    let draw = |plane: Option<DepthFormat>, fs: &FragmentState| {
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut ds = plane.map(|f| {
            let mut d = DepthStencil::new(w, h, f, f == DepthFormat::D24S8).unwrap();
            d.clear_depth(0.25);
            d
        });
        draw_triangles(&mut fb, ds.as_mut(), &verts, &rs, fs, shader).unwrap();
        (fb, ds)
    };
    let off = FragmentState::default();
    let test = |func| FragmentState {
        depth: Some(DepthState { func, write: true }),
        ..Default::default()
    };
    let (reference, _) = draw(None, &off);
    for format in [DepthFormat::D16, DepthFormat::D24S8, DepthFormat::D32F] {
        let (fb, ds) = draw(Some(format), &off);
        assert!(fb.bytes() == reference.bytes(), "{format:?}: colours differ");
        let ds = ds.unwrap();
        let clear = format.quantize(0.25);
        for (x, y) in (0..h).flat_map(|y| (0..w).map(move |x| (x, y))) {
            assert_eq!(ds.depth(x, y, 0), Some(clear), "{format:?} at ({x}, {y})");
        }
        let (_, written) = draw(Some(format), &test(CompareFunc::Always));
        let written = written.unwrap();
        let changed = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| written.depth(x, y, 0) != Some(clear))
            .count();
        assert!(changed > 500, "{format:?}: the test on wrote {changed} depths");
        let (tested, _) = draw(Some(format), &test(CompareFunc::Less));
        assert!(
            tested.bytes() != reference.bytes(),
            "{format:?}: the depth test changes nothing here"
        );
    }
}
