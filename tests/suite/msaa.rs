//! Multisampling against analytic coverage, and the 1-sample case against
#![allow(clippy::needless_range_loop)]
//! the single-sample path.

use crate::common;
use common::Rng;
use rasterops::fragment::*;
use rasterops::{Format, Surface};

/// Area of the part of the unit square where a·x + b·y + c >= 0, by
/// clipping the square (Sutherland–Hodgman) and the shoelace formula.
fn half_plane_area(a: f64, b: f64, c: f64) -> f64 {
    let sq = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let f = |p: (f64, f64)| a * p.0 + b * p.1 + c;
    let mut poly = Vec::new();
    for i in 0..4 {
        let (p, q) = (sq[i], sq[(i + 1) % 4]);
        let (fp, fq) = (f(p), f(q));
        if fp >= 0.0 {
            poly.push(p);
        }
        if (fp >= 0.0) != (fq >= 0.0) {
            let t = fp / (fp - fq);
            poly.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
        }
    }
    let n = poly.len();
    (0..n)
        .map(|i| poly[i].0 * poly[(i + 1) % n].1 - poly[(i + 1) % n].0 * poly[i].1)
        .sum::<f64>()
        .abs()
        / 2.0
}

#[test]
fn standard_positions_are_inside_distinct_and_centred() {
    for n in [1u32, 2, 4, 8, 16] {
        let p = sample_positions(n).unwrap();
        assert_eq!(p.len(), n as usize);
        for (i, a) in p.iter().enumerate() {
            assert!((0.0..1.0).contains(&a.0) && (0.0..1.0).contains(&a.1));
            // Positions are on the 1/16 grid.
            assert_eq!((a.0 * 16.0).fract(), 0.0);
            for b in &p[i + 1..] {
                assert_ne!(a, b);
            }
        }
        let mx = p.iter().map(|a| a.0 as f64).sum::<f64>() / n as f64;
        assert!((mx - 0.5).abs() <= 1.0 / 16.0, "{n}: mean x {mx}");
    }
    assert!(sample_positions(3).is_none());
    assert!(Multisample::new(4, 4, 3, Format::Rgba8888).is_err());
}

#[test]
fn an_edge_resolves_to_its_coverage_within_the_patterns_error() {
    let mut rng = Rng::new(2024);
    let mut mean_err = Vec::new();
    for n in [1u32, 2, 4, 8, 16] {
        let pos = sample_positions(n).unwrap();
        let (mut sum, mut max) = (0f64, 0f64);
        let trials = 2000;
        for _ in 0..trials {
            // A line through a random point of the pixel at a random angle.
            let th = (rng.next() % 10_000) as f64 / 10_000.0 * std::f64::consts::TAU;
            let (px, py) = ((rng.next() % 1000) as f64 / 1000.0, (rng.next() % 1000) as f64 / 1000.0);
            let (a, b) = (th.cos(), th.sin());
            let c = -(a * px + b * py);
            let mask = pos.iter().enumerate().fold(0u16, |m, (s, &(x, y))| {
                if a * x as f64 + b * y as f64 + c >= 0.0 {
                    m | 1 << s
                } else {
                    m
                }
            });
            let mut ms = Multisample::new(1, 1, n, Format::Rgba8888).unwrap();
            ms.clear([0, 0, 0, 255]);
            let cov = [mask];
            let mut span = Span::new(0, 0, &[[255, 255, 255, 255]]);
            span.coverage = Some(&cov);
            ms.draw_span(None, &span, &FragmentState::default()).unwrap();
            let mut out = Surface::new(1, 1, Format::Rgba8888).unwrap();
            ms.resolve(&mut out).unwrap();
            let v = out.pixel(0, 0).unwrap() as u8;
            // Exactly the rounded fraction of covered samples...
            let k = mask.count_ones();
            assert_eq!(v as u32, (255 * k + n / 2) / n);
            // ...which approximates the analytic area.
            let err = (v as f64 / 255.0 - half_plane_area(a, b, c)).abs();
            sum += err;
            max = max.max(err);
        }
        let mean = sum / trials as f64;
        eprintln!("{n}x: mean coverage error {mean:.4}, max {max:.4}");
        // One sample: a step function, so errors up to 1. More samples: the
        // worst case shrinks with the pattern.
        // Measured on these 2000 edges (deterministic seed): 0.50, 0.49,
        // 0.29, 0.22, 0.16.
        let bound = match n {
            1 => 0.5 + 1e-9,
            2 => 0.5,
            4 => 0.3,
            8 => 0.23,
            _ => 0.17,
        };
        assert!(max <= bound, "{n}x max error {max}");
        mean_err.push(mean);
    }
    for w in mean_err.windows(2) {
        assert!(
            w[1] < w[0],
            "more samples must mean less error on average: {mean_err:?}"
        );
    }
}

#[test]
fn one_sample_is_exactly_the_single_sample_path() {
    let mut rng = Rng::new(8);
    for _ in 0..200 {
        let (w, h) = (1 + (rng.next() % 12) as u32, 1 + (rng.next() % 3) as u32);
        let mut ms = Multisample::new(w, h, 1, Format::Argb8888).unwrap();
        let mut plain = Surface::new(w, h, Format::Argb8888).unwrap();
        let init = (rng.next() as u32).to_le_bytes();
        ms.clear(init);
        plain.fill(plain.bounds(), Format::Argb8888.from_channels(init));
        let mut ds_ms = DepthStencil::multisampled(w, h, 1, DepthFormat::D24S8, true).unwrap();
        let mut ds = DepthStencil::new(w, h, DepthFormat::D24S8, true).unwrap();
        for _ in 0..5 {
            let n = (rng.next() % 16) as usize;
            let colors: Vec<[u8; 4]> = (0..n).map(|_| (rng.next() as u32).to_le_bytes()).collect();
            let depths: Vec<f32> = (0..n).map(|_| (rng.next() % 100) as f32 / 99.0).collect();
            let state = FragmentState {
                depth: Some(DepthState {
                    func: CompareFunc::ALL[(rng.next() % 8) as usize],
                    write: true,
                }),
                stencil: Some(StencilState::both(StencilFace {
                    pass: StencilOp::IncrWrap,
                    ..Default::default()
                })),
                color: if rng.next() % 2 == 0 {
                    ColorOp::Replace
                } else {
                    ColorOp::Blend(BlendState::straight_over())
                },
                ..Default::default()
            };
            let span = Span::new((rng.next() % 8) as i32 - 3, (rng.next() % 3) as i32, &colors).with_depth(&depths);
            ms.draw_span(Some(&mut ds_ms), &span, &state).unwrap();
            draw_span(&mut plain, Some(&mut ds), &span, &state).unwrap();
        }
        let mut out = Surface::new(w, h, Format::Argb8888).unwrap();
        ms.resolve(&mut out).unwrap();
        assert_eq!(out.bytes(), plain.bytes());
        for y in 0..h {
            for x in 0..w {
                assert_eq!(ds_ms.depth(x, y, 0), ds.depth(x, y, 0));
                assert_eq!(ds_ms.stencil(x, y, 0), ds.stencil(x, y, 0));
            }
        }
    }
}

#[test]
fn depth_is_tested_per_sample_with_the_slope() {
    // A plane at depth 0.5 everywhere, then a tilted one crossing it inside
    // the pixel: z = 0.5 + 0.4·(x − 0.5). Samples left of the centre pass
    // LESS, the ones right of it fail.
    let mut ms = Multisample::new(1, 1, 4, Format::Rgba8888).unwrap();
    let mut ds = DepthStencil::multisampled(1, 1, 4, DepthFormat::D32F, false).unwrap();
    let state = FragmentState {
        depth: Some(DepthState::default()),
        ..Default::default()
    };
    ms.draw_span(
        Some(&mut ds),
        &Span::new(0, 0, &[[0, 0, 255, 255]]).with_depth(&[0.5]),
        &state,
    )
    .unwrap();
    let mut tilted = Span::new(0, 0, &[[255, 0, 0, 255]]).with_depth(&[0.5]);
    tilted.depth_slope = [0.4, 0.0];
    ms.draw_span(Some(&mut ds), &tilted, &state).unwrap();
    let pos = sample_positions(4).unwrap();
    for (s, &(x, _)) in pos.iter().enumerate() {
        let px = Format::Rgba8888.channels(ms.samples_surface().pixel(s as u32, 0).unwrap());
        assert_eq!(px[0] == 255, x < 0.5, "sample {s} at x {x}");
    }
}

#[test]
fn alpha_to_coverage_averages_to_alpha() {
    for n in [2u32, 4, 8, 16] {
        for alpha in [0u8, 1, 32, 64, 100, 128, 200, 250, 255] {
            let mut covered = 0u32;
            for y in 0..4 {
                for x in 0..4 {
                    let m = alpha_to_coverage(alpha, n, x, y).unwrap();
                    assert!(n == 16 || m >> n == 0);
                    covered += m.count_ones();
                }
            }
            let mean = covered as f64 / (16 * n) as f64;
            assert!(
                (mean - alpha as f64 / 255.0).abs() <= 1.0 / (32.0 * n as f64) + 1e-9,
                "{n}x alpha {alpha}: {mean}"
            );
        }
        assert_eq!(alpha_to_coverage(0, n, 1, 2), Ok(0));
        assert_eq!(alpha_to_coverage(255, n, 3, 1).unwrap().count_ones(), n);
    }
}

#[test]
fn resolve_fast_path_matches_the_general_one_and_srgb_differs() {
    let mut rng = Rng::new(3);
    for n in [2u32, 4, 8] {
        let mut ms = Multisample::new(7, 3, n, Format::Rgba8888).unwrap();
        for y in 0..3 {
            let colors: Vec<[u8; 4]> = (0..7).map(|_| (rng.next() as u32).to_le_bytes()).collect();
            let cov: Vec<u16> = (0..7).map(|_| rng.next() as u16).collect();
            let mut span = Span::new(0, y, &colors);
            span.coverage = Some(&cov);
            ms.draw_span(None, &span, &FragmentState::default()).unwrap();
        }
        let mut a = Surface::new(7, 3, Format::Rgba8888).unwrap();
        let mut b = Surface::new(7, 3, Format::Argb8888).unwrap();
        ms.resolve(&mut a).unwrap();
        ms.resolve(&mut b).unwrap();
        for y in 0..3 {
            for x in 0..7 {
                let ca = Format::Rgba8888.channels(a.pixel(x, y).unwrap());
                assert_eq!(ca, Format::Argb8888.channels(b.pixel(x, y).unwrap()));
                // Against the mean of the samples, computed here.
                for c in 0..4 {
                    let sum: u32 = (0..n)
                        .map(|s| Format::Rgba8888.channels(ms.samples_surface().pixel(x * n + s, y).unwrap())[c] as u32)
                        .sum();
                    assert_eq!(ca[c] as u32, (sum + n / 2) / n);
                }
            }
        }
    }
    // Half white, half black: 128 averaged as stored, 188 in linear light.
    let mut ms = Multisample::new(1, 1, 2, Format::Rgba8888).unwrap();
    let cov = [1u16];
    let mut span = Span::new(0, 0, &[[255, 255, 255, 255]]);
    span.coverage = Some(&cov);
    ms.clear([0, 0, 0, 255]);
    ms.draw_span(None, &span, &FragmentState::default()).unwrap();
    let mut out = Surface::new(1, 1, Format::Rgba8888).unwrap();
    ms.resolve(&mut out).unwrap();
    assert_eq!(Format::Rgba8888.channels(out.pixel(0, 0).unwrap())[0], 128);
    ms.resolve_srgb(&mut out).unwrap();
    assert_eq!(Format::Rgba8888.channels(out.pixel(0, 0).unwrap())[0], 188);
}

#[test]
fn plain_writes_skip_the_per_sample_stage_and_match_it() {
    // Replace without tests or masks writes the fragment's bytes straight
    // into its covered samples; Logic(COPY) gives the same bytes through
    // the per-sample fragment stage. Random spans, coverage and fog.
    let mut rng = Rng::new(41);
    for samples in [1u32, 2, 4, 8, 16] {
        let linear = Fog {
            mode: FogMode::Linear { start: 0.0, end: 1.0 },
            color: [200, 10, 10, 255],
            color_f32: None,
        };
        for fog in [None, Some(linear)] {
            let (w, h) = (23u32, 5u32);
            let mut fast = Multisample::new(w, h, samples, Format::Rgba8888).unwrap();
            let mut slow = Multisample::new(w, h, samples, Format::Rgba8888).unwrap();
            for _ in 0..40 {
                let n = 1 + (rng.next() % 30) as usize;
                let (x, y) = ((rng.next() % 40) as i32 - 10, (rng.next() % 7) as i32 - 1);
                let colors: Vec<[u8; 4]> = (0..n).map(|_| (rng.next() as u32).to_le_bytes()).collect();
                let cover: Vec<u16> = (0..n).map(|_| rng.next() as u16).collect();
                let depth: Vec<f32> = (0..n).map(|i| i as f32 / n as f32).collect();
                let mut span = Span::new(x, y, &colors).with_depth(&depth);
                if rng.next() % 3 != 0 {
                    span.coverage = Some(&cover);
                }
                let state = FragmentState {
                    fog,
                    ..FragmentState::default()
                };
                fast.draw_span(None, &span, &state).unwrap();
                let copy = FragmentState {
                    color: ColorOp::Logic(rasterops::Rop::COPY),
                    ..state
                };
                slow.draw_span(None, &span, &copy).unwrap();
            }
            assert!(
                fast.samples_surface().bytes() == slow.samples_surface().bytes(),
                "{samples} samples, fog {}",
                fog.is_some()
            );
        }
    }
}

/// Targets one pixel wide or tall are covered like any other: a quad over
/// the whole target writes every sample of a 1×3 and a 3×1 buffer.
#[test]
fn one_pixel_wide_targets_are_drawn() {
    use rasterops::raster::{draw_triangles_ms, RasterState, Vertex};
    for (w, h) in [(1u32, 3u32), (3, 1), (1, 1)] {
        let mut ms = Multisample::new(w, h, 4, Format::Rgba8888).unwrap();
        let quad = [
            [-1.0, -1.0],
            [1.0, -1.0],
            [1.0, 1.0],
            [-1.0, -1.0],
            [1.0, 1.0],
            [-1.0, 1.0],
        ]
        .map(|[x, y]| Vertex::new([x, y, 0.0, 1.0], []));
        draw_triangles_ms(
            &mut ms,
            None,
            &quad,
            &RasterState::new(w, h),
            &FragmentState::default(),
            |_| Some([9, 8, 7, 255]),
        )
        .unwrap();
        let b = ms.samples_surface().bytes();
        assert!(b.chunks_exact(4).all(|p| p == [9, 8, 7, 255]), "{w}x{h}: {b:?}");
    }
}

/// Rasterized multisampling covers sample s of pixel (x, y) exactly when
/// the single-sample rasterizer, with the triangle moved so that the
/// sample lands on the pixel centre, covers (x, y): the same top-left rule
/// at every sample. Vertices and standard sample positions lie on a 1/16
/// pixel grid, so the moved triangle is exact and edges pass through
/// samples often.
#[test]
fn rasterized_samples_follow_the_top_left_rule() {
    use rasterops::raster::{draw_triangles, draw_triangles_ms, RasterState, Vertex};
    let (w, h) = (12u32, 10u32);
    let clip = |x: f64, y: f64| -> [f32; 4] {
        [
            (x / w as f64 * 2.0 - 1.0) as f32,
            (1.0 - y / h as f64 * 2.0) as f32,
            0.0,
            1.0,
        ]
    };
    let mut rng = Rng::new(77);
    let mut edge_samples = 0;
    for case in 0..300 {
        let n = [2u32, 4, 8, 16][case % 4];
        // On the 1/16 grid, often on whole or half pixels.
        let coord = |rng: &mut Rng, size: u32| {
            let k = (rng.next() % ((size as u64 + 4) * 16)) as f64 / 16.0 - 2.0;
            if rng.next() % 3 == 0 {
                (k * 2.0).round() / 2.0
            } else {
                k
            }
        };
        let tri: Vec<(f64, f64)> = (0..3).map(|_| (coord(&mut rng, w), coord(&mut rng, h))).collect();
        let rs = RasterState::new(w, h);
        let mut ms = Multisample::new(w, h, n, Format::Rgba8888).unwrap();
        ms.clear([0, 0, 0, 255]);
        let verts: Vec<Vertex<0>> = tri.iter().map(|&(x, y)| Vertex::new(clip(x, y), [])).collect();
        draw_triangles_ms(&mut ms, None, &verts, &rs, &FragmentState::default(), |_| {
            Some([255; 4])
        })
        .unwrap();
        for (s, &(sx, sy)) in sample_positions(n).unwrap().iter().enumerate() {
            let (dx, dy) = (0.5 - sx as f64, 0.5 - sy as f64);
            let moved: Vec<Vertex<0>> = tri
                .iter()
                .map(|&(x, y)| Vertex::new(clip(x + dx, y + dy), []))
                .collect();
            let mut one = Surface::new(w, h, Format::Rgba8888).unwrap();
            draw_triangles(&mut one, None, &moved, &rs, &FragmentState::default(), |_| {
                Some([255; 4])
            })
            .unwrap();
            for y in 0..h {
                for x in 0..w {
                    let want = one.pixel(x, y).unwrap() != 0;
                    let got = ms.samples_surface().pixel(x * n + s as u32, y).unwrap() != 0xff00_0000;
                    assert_eq!(
                        got, want,
                        "case {case}: {n}x sample {s} of ({x}, {y}), triangle {tri:?}"
                    );
                    // A sample on an edge line (a tie the rule decides).
                    let (px, py) = (x as f64 + sx as f64, y as f64 + sy as f64);
                    for i in 0..3 {
                        let (a, b) = (tri[i], tri[(i + 1) % 3]);
                        edge_samples += ((b.0 - a.0) * (py - a.1) - (b.1 - a.1) * (px - a.0) == 0.0) as u32;
                    }
                }
            }
        }
    }
    assert!(edge_samples > 100, "only {edge_samples} samples on edges");
}
