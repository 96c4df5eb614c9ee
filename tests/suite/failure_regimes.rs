//! Where each approximation fails (issue 5, "failure regimes"): each test
//! finds the boundary from an analytic formula and asserts the documented
//! bound on both sides of it.
#![allow(clippy::needless_range_loop)]

use crate::common;
use common::Rng;
use rasterops::fragment::*;
use rasterops::raster::*;
use rasterops::texture::*;
use rasterops::{Format, Surface};

/// Affine interpolation along a segment whose ends have depths w and r·w
/// is wrong by at most (√r − 1)/(√r + 1) of the attribute's range (at the
/// point s = √r/(1 + √r)): measured on a strip, against that formula.
#[test]
fn affine_error_against_the_depth_ratio() {
    let (w, h) = (512u32, 8u32);
    let affine_error = |r: f32| -> f64 {
        // A strip across the screen, w = 1 at the left, r at the right,
        // varying 0 → 1 across it.
        let q = [
            (-1.0f32, -1.0f32, 1.0f32, 0.0f32),
            (1.0, -1.0, r, 1.0),
            (1.0, 1.0, r, 1.0),
            (-1.0, 1.0, 1.0, 0.0),
        ];
        let verts: Vec<Vertex<1>> = [0usize, 1, 2, 0, 2, 3]
            .iter()
            .map(|&i| Vertex::new([q[i].0 * q[i].2, q[i].1 * q[i].2, 0.0, q[i].2], [q[i].3]))
            .collect();
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut exact = vec![0f32; w as usize];
        let mut affine = vec![0f32; w as usize];
        let mut rs = RasterState::new(w, h);
        draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
            exact[f.x as usize] = f.varyings[0];
            Some([0; 4])
        })
        .unwrap();
        rs.interpolation = Interpolation::Affine;
        draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
            affine[f.x as usize] = f.varyings[0];
            Some([0; 4])
        })
        .unwrap();
        exact
            .iter()
            .zip(&affine)
            .map(|(a, b)| (a - b).abs() as f64)
            .fold(0.0, f64::max)
    };
    for r in [1.01f32, 1.5, 2.0, 4.0, 16.0] {
        let want = ((r as f64).sqrt() - 1.0) / ((r as f64).sqrt() + 1.0);
        let got = affine_error(r);
        assert!((got - want).abs() < 0.01, "r {r}: measured {got}, formula {want}");
    }
    // A budget of 0.01 of the range allows r up to ((1+e)/(1-e))² = 1.0408.
    let budget = 0.01;
    let boundary = ((1.0f64 + budget) / (1.0 - budget)).powi(2);
    assert!(affine_error((boundary * 0.98) as f32) <= budget);
    assert!(affine_error((boundary * 1.03) as f32) > budget);
}

/// Depth resolution: two planes δ apart at distance d resolve when δ
/// exceeds one step of the stored depth there, δ_min = step · (f−n)·d²/(f·n)
/// for a GL projection. Below a quarter of it most pixels resolve wrong,
/// above twice it none do; for each format, and reversed-Z D32F.
#[test]
fn depth_formats_resolve_planes_down_to_their_resolution() {
    let (n, f) = (0.5f64, 500.0f64);
    let wrong_fraction = |format: DepthFormat, reversed: bool, d: f64, delta: f64| -> f64 {
        let (w, h) = (16u32, 16u32);
        // Window depth of eye distance t, [0, 1] (reversed: 1 − z).
        let zw = |t: f64| {
            let z = f / (f - n) * (1.0 - n / t);
            if reversed {
                1.0 - z
            } else {
                z
            }
        };
        let mut ds = DepthStencil::new(w, h, format, false).unwrap();
        ds.clear_depth(if reversed { 0.0 } else { 1.0 });
        let func = if reversed {
            CompareFunc::Greater
        } else {
            CompareFunc::Less
        };
        let state = FragmentState {
            depth: Some(DepthState { func, write: true }),
            ..Default::default()
        };
        let mut c = Surface::new(w, h, Format::Rgba8888).unwrap();
        // The far plane first, then the near one: the near one must win.
        let mut wrong = 0;
        for y in 0..h {
            // Vary the distance a little per row so that rounding phases differ.
            let dd = d * (1.0 + y as f64 * 1e-4);
            let far = vec![zw(dd + delta) as f32; w as usize];
            let near = vec![zw(dd) as f32; w as usize];
            draw_span(
                &mut c,
                Some(&mut ds),
                &Span::new(0, y as i32, &vec![[1; 4]; w as usize]).with_depth(&far),
                &state,
            )
            .unwrap();
            draw_span(
                &mut c,
                Some(&mut ds),
                &Span::new(0, y as i32, &vec![[2; 4]; w as usize]).with_depth(&near),
                &state,
            )
            .unwrap();
            wrong += (0..w).filter(|&x| c.pixel(x, y) != Some(0x0202_0202)).count();
        }
        wrong as f64 / (w * h) as f64
    };
    for (format, reversed) in [
        (DepthFormat::D16, false),
        (DepthFormat::D24S8, false),
        (DepthFormat::D32F, false),
        (DepthFormat::D32F, true),
    ] {
        for d in [2.0f64, 20.0, 100.0] {
            let z = f / (f - n) * (1.0 - n / d);
            let zr = if reversed { 1.0 - z } else { z };
            let step = format.resolution(zr as f32);
            let delta_min = step * (f - n) * d * d / (f * n);
            let below = wrong_fraction(format, reversed, d, 0.25 * delta_min);
            let above = wrong_fraction(format, reversed, d, 2.0 * delta_min);
            assert!(
                above == 0.0,
                "{format:?} rev {reversed} d {d}: {above} wrong at 2·δ_min"
            );
            assert!(
                below > 0.5,
                "{format:?} rev {reversed} d {d}: only {below} wrong at δ_min/4"
            );
        }
    }
}

/// Point sampling under minification: NEAREST's error against the
/// footprint-averaged truth is small while a pixel covers at most one
/// texel and grows to the texture's contrast beyond; mipmapping keeps it
/// small. Orthographic quads, texel:pixel ratio ρ constant.
#[test]
fn point_sampling_aliases_under_minification_and_mipmapping_bounds_it() {
    let n = 256u32;
    // Random texels: the worst case for aliasing.
    let mut rng = Rng::new(42);
    let texels: Vec<[u8; 4]> = (0..n * n)
        .map(|_| if rng.next() % 2 == 0 { [255; 4] } else { [0, 0, 0, 255] })
        .collect();
    let mut tex = Texture::from_texels(n, n, texels.clone()).unwrap();
    tex.generate_mipmaps(false);
    let error = |rho: f32, sampler: &Sampler| -> f64 {
        let (w, h) = (64u32, 64u32);
        let span = rho * w as f32 / n as f32; // texture coordinates across the quad
        let q = [
            (-1.0f32, -1.0f32, 0.0f32, span),
            (1.0, -1.0, span, span),
            (1.0, 1.0, span, 0.0),
            (-1.0, 1.0, 0.0, 0.0),
        ];
        let verts: Vec<Vertex<2>> = [0usize, 1, 2, 0, 2, 3]
            .iter()
            .map(|&i| Vertex::new([q[i].0, q[i].1, 0.0, 1.0], [q[i].2, q[i].3]))
            .collect();
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut sum = 0.0;
        let mut count = 0;
        draw_triangles(
            &mut fb,
            None,
            &verts,
            &RasterState::new(w, h),
            &FragmentState::default(),
            |f| {
                let (dx, dy) = f.derivatives();
                let got = tex.sample(f.varyings[0], f.varyings[1], [dx[0], dx[1], dy[0], dy[1]], sampler)[0] as f64;
                // Truth: the texture averaged over the pixel's footprint, 8x8
                // point samples per pixel.
                let mut t = 0.0;
                for j in 0..8 {
                    for i in 0..8 {
                        let u = (f.x as f64 + (i as f64 + 0.5) / 8.0) / w as f64 * span as f64;
                        let v = (f.y as f64 + (j as f64 + 0.5) / 8.0) / h as f64 * span as f64;
                        let (tx, ty) = (
                            ((u * n as f64).floor() as i64).rem_euclid(n as i64),
                            ((v * n as f64).floor() as i64).rem_euclid(n as i64),
                        );
                        t += texels[(ty * n as i64 + tx) as usize][0] as f64 / 255.0;
                    }
                }
                sum += (got - t / 64.0).abs();
                count += 1;
                Some([0; 4])
            },
        )
        .unwrap();
        sum / count as f64
    };
    let nearest = Sampler::with_filter(Filter::Nearest);
    let trilinear = Sampler::default();
    let (e_mag, e_min) = (error(0.5, &nearest), error(8.0, &nearest));
    let e_tri = error(8.0, &trilinear);
    eprintln!("mean error: NEAREST at ρ=0.5 {e_mag:.3}, at ρ=8 {e_min:.3}; trilinear at ρ=8 {e_tri:.3}");
    assert!(
        e_mag < 0.1,
        "magnified point sampling is close to the footprint average"
    );
    assert!(
        e_min > 0.3,
        "minified point sampling aliases: the error approaches the contrast"
    );
    assert!(e_tri < 0.5 * e_min, "mipmapping bounds the minification error");
}

/// Isotropic mipmapping at grazing angles: the LOD follows the longer
/// footprint axis, so contrast along the shorter one is lost as the
/// anisotropy ratio grows; anisotropic filtering keeps it up to its
/// probe count.
#[test]
fn isotropic_blur_grows_with_anisotropy_and_aniso_filtering_bounds_it() {
    let (w, h) = (64u32, 64u32);
    let tex: Vec<[u8; 4]> = (0..w * h)
        .map(|i| if (i % w) % 2 == 0 { [255; 4] } else { [0, 0, 0, 255] })
        .collect();
    let mut t = Texture::from_texels(w, h, tex).unwrap();
    t.generate_mipmaps(false);
    let contrast = |ratio: f32, s: &Sampler| {
        // One texel per pixel across the stripes, `ratio` texels along them.
        let d = [1.0 / w as f32, 0.0, 0.0, ratio / h as f32];
        let a = t.sample(10.5 / w as f32, 0.5, d, s)[0];
        let b = t.sample(11.5 / w as f32, 0.5, d, s)[0];
        (a - b).abs()
    };
    let iso = Sampler::default();
    let aniso = Sampler {
        max_anisotropy: 16.0,
        ..Sampler::default()
    };
    assert!(contrast(1.0, &iso) > 0.9, "isotropic footprint: full contrast");
    assert!(
        contrast(8.0, &iso) < 0.1,
        "ratio 8: isotropic filtering blurs the stripes away"
    );
    assert!(contrast(8.0, &aniso) > 0.4, "16x anisotropic keeps them at ratio 8");
    assert!(
        contrast(64.0, &aniso) < contrast(8.0, &aniso),
        "beyond its probe count anisotropy blurs too"
    );
}

/// Vertex snapping moves edges by at most half a grid step, 2^−(S+1)
/// pixel per coordinate: every pixel whose coverage differs from the
/// unsnapped triangle's has its centre that close to an edge; with 0 bits
/// some differ much farther than the 8-bit bound.
#[test]
fn sub_pixel_snapping_moves_edges_by_at_most_half_a_step() {
    let (w, h) = (64u32, 64u32);
    let mut rng = Rng::new(77);
    let mut far_at_zero = 0usize;
    for _ in 0..200 {
        let p: Vec<(f64, f64)> = (0..3)
            .map(|_| {
                (
                    (rng.next() % 64_000) as f64 / 1000.0,
                    (rng.next() % 64_000) as f64 / 1000.0,
                )
            })
            .collect();
        let verts: Vec<Vertex<0>> = p
            .iter()
            .map(|&(x, y)| {
                Vertex::new(
                    [
                        (x / w as f64 * 2.0 - 1.0) as f32,
                        (1.0 - y / h as f64 * 2.0) as f32,
                        0.0,
                        1.0,
                    ],
                    [],
                )
            })
            .collect();
        // Exact coverage of a pixel centre, and its distance to the nearest edge.
        let side = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        let area = side(p[0], p[1], p[2]);
        if area.abs() < 1.0 {
            continue;
        }
        for sub in [8u32, 0] {
            let mut rs = RasterState::new(w, h);
            rs.subpixel_bits = sub;
            let mut got = vec![false; (w * h) as usize];
            let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
            draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
                got[(f.y * w + f.x) as usize] = true;
                Some([0; 4])
            })
            .unwrap();
            for y in 0..h {
                for x in 0..w {
                    let c = (x as f64 + 0.5, y as f64 + 0.5);
                    let e = [side(p[1], p[2], c), side(p[2], p[0], c), side(p[0], p[1], c)];
                    let inside = e.iter().all(|&v| v * area.signum() > 0.0);
                    if inside != got[(y * w + x) as usize] {
                        let lens = [(1, 2), (2, 0), (0, 1)].map(|(i, j): (usize, usize)| {
                            ((p[j].0 - p[i].0).powi(2) + (p[j].1 - p[i].1).powi(2)).sqrt()
                        });
                        let dist = (0..3).map(|k| e[k].abs() / lens[k]).fold(f64::MAX, f64::min);
                        // Each vertex moves up to 2^-(S+1) in x and y.
                        let bound = 2f64.powi(-(sub as i32 + 1)) * 2f64.sqrt() + 1e-9;
                        if sub == 8 {
                            assert!(
                                dist <= bound,
                                "pixel ({x},{y}) differs {dist} px from an edge, bound {bound}"
                            );
                        } else if dist > 2f64.powi(-9) * 2f64.sqrt() {
                            far_at_zero += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(
        far_at_zero > 0,
        "with 0 sub-pixel bits, snapping moves some edges farther than the 8-bit bound"
    );
}

/// 8-bit blending rounds at every layer: averaging N layers through
/// constant-alpha blends drifts by up to about N/2 steps, while the
/// accumulation buffer stays within half a step; the 8-bit error is within
/// one step for 2 layers and past two steps for 64.
#[test]
fn eight_bit_blending_error_grows_with_layers() {
    let err = |layers: u32| -> (f64, f64) {
        let mut rng = Rng::new(layers as u64);
        let (w, h) = (32u32, 4u32);
        let vals: Vec<Vec<u8>> = (0..layers)
            .map(|_| (0..w * h).map(|_| (rng.next() % 256) as u8).collect())
            .collect();
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut acc = AccumBuffer::new(w, h).unwrap();
        for (k, layer) in vals.iter().enumerate() {
            // Running average: blend layer k with weight 1/(k+1).
            let mut b = BlendState::new(
                BlendEquation::Add,
                BlendFactor::ConstantAlpha,
                BlendFactor::OneMinusConstantAlpha,
            );
            b.constant = [0, 0, 0, (255.0 / (k as f64 + 1.0)).round() as u8];
            let st = FragmentState {
                color: ColorOp::Blend(b),
                ..Default::default()
            };
            let mut frame = Surface::new(w, h, Format::Rgba8888).unwrap();
            for y in 0..h {
                let row: Vec<[u8; 4]> = (0..w).map(|x| [layer[(y * w + x) as usize]; 4]).collect();
                draw_span(&mut fb, None, &Span::new(0, y as i32, &row), &st).unwrap();
                draw_span(
                    &mut frame,
                    None,
                    &Span::new(0, y as i32, &row),
                    &FragmentState::default(),
                )
                .unwrap();
            }
            acc.apply(AccumOp::Accum(1.0 / layers as f32), &frame, &[]);
        }
        let (mut e8, mut ea) = (0f64, 0f64);
        for i in 0..(w * h) as usize {
            let exact = vals.iter().map(|l| l[i] as f64).sum::<f64>() / layers as f64;
            let (x, y) = (i as u32 % w, i as u32 / w);
            e8 = e8.max(((fb.pixel(x, y).unwrap() & 0xff) as f64 - exact).abs());
            ea = ea.max((acc.get(x, y).unwrap()[0] as f64 * 255.0 - exact).abs());
        }
        (e8, ea)
    };
    let (e2, a2) = err(2);
    let (e64, a64) = err(64);
    eprintln!(
        "8-bit running average error: 2 layers {e2:.2}, 64 layers {e64:.2}; accumulation buffer {a2:.4}, {a64:.4}"
    );
    assert!(e2 <= 1.0 && a2 < 0.01);
    assert!(e64 > 2.0 && a64 < 0.01);
}

/// The automatic mode stays within its budget on every triangle and uses
/// affine interpolation where the depth ratio allows.
#[test]
fn auto_interpolation_is_within_budget_and_picks_affine_where_it_can() {
    let (w, h) = (48u32, 48u32);
    let mut rng = Rng::new(31);
    let budget = 0.05f32;
    let (mut affine, mut total) = (0u64, 0u64);
    for trial in 0..400 {
        // Depths from nearly equal to very different.
        let spread = if trial % 2 == 0 {
            1.0 + (rng.next() % 100) as f32 / 5000.0
        } else {
            1.0 + (rng.next() % 100) as f32 / 10.0
        };
        let verts: Vec<Vertex<2>> = (0..3)
            .map(|_| {
                let (x, y) = (
                    (rng.next() % 2000) as f32 / 1000.0 - 1.0,
                    (rng.next() % 2000) as f32 / 1000.0 - 1.0,
                );
                let wv = 1.0 + (rng.next() % 1000) as f32 / 1000.0 * (spread - 1.0);
                Vertex::new(
                    [x * wv, y * wv, 0.0, wv],
                    [(rng.next() % 64) as f32, (rng.next() % 64) as f32],
                )
            })
            .collect();
        let mut exact = vec![[f32::NAN; 2]; (w * h) as usize];
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut rs = RasterState::new(w, h);
        draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
            exact[(f.y * w + f.x) as usize] = f.varyings;
            Some([0; 4])
        })
        .unwrap();
        rs.interpolation = Interpolation::Auto { max_error: budget };
        let s = draw_triangles(&mut fb, None, &verts, &rs, &FragmentState::default(), |f| {
            let e = exact[(f.y * w + f.x) as usize];
            for k in 0..2 {
                assert!(
                    (f.varyings[k] - e[k]).abs() <= budget + 1e-3,
                    "auto off by {} > {budget}",
                    (f.varyings[k] - e[k]).abs()
                );
            }
            Some([0; 4])
        })
        .unwrap();
        affine += s.affine;
        total += s.triangles - s.discarded;
    }
    eprintln!("auto: {affine} of {total} drawn triangles affine");
    assert!(
        affine > 0 && affine < total,
        "both choices must occur: {affine} of {total}"
    );
}
