//! The automatic mode (issue 5) against exact trilinear on every scene of
//! the chart's suite: within its budget at every pixel and channel, and
//! actually approximating when the budget allows it.

use crate::scenes::{scenes, H, W};
use rasterops::fragment::FragmentState;
use rasterops::raster::shaders::Textured;
use rasterops::raster::{draw_triangles_with, Interpolation, RasterState};
use rasterops::texture::{Filter, LodMode, Sampler, Texture};
use rasterops::{Format, Surface};

/// The chart's texture: a 256² checker of 8-texel squares, two colours
/// far apart (channel range 195).
fn checker() -> Texture {
    let t = (0..256 * 256u32)
        .map(|i| {
            let (x, y) = (i % 256, i / 256);
            if (x / 8 + y / 8) % 2 == 0 {
                [235, 235, 235, 255]
            } else {
                [40, 60, 120, 255]
            }
        })
        .collect();
    let mut tex = Texture::from_texels(256, 256, t).unwrap();
    tex.generate_mipmaps(false);
    tex
}

fn draw(mesh: &[rasterops::raster::Vertex<2>], shader: Textured<'_>) -> Surface<Vec<u8>> {
    let mut fb = Surface::new(W, H, Format::Rgba8888).unwrap();
    let rs = RasterState::new(W, H);
    draw_triangles_with(&mut fb, None, mesh, &rs, &FragmentState::default(), shader).unwrap();
    fb
}

/// The largest channel difference and the number of pixels that differ.
fn compare(a: &Surface<Vec<u8>>, b: &Surface<Vec<u8>>) -> (u8, usize) {
    let (mut worst, mut n) = (0u8, 0usize);
    for (p, q) in a.bytes().chunks(4).zip(b.bytes().chunks(4)) {
        let d = p.iter().zip(q).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        worst = worst.max(d);
        n += usize::from(d > 0);
    }
    (worst, n)
}

#[test]
fn auto_stays_within_its_budget_of_exact_trilinear_on_every_scene() {
    let tex = checker();
    assert_eq!(tex.channel_range(), 195);
    for shift in [0.0, 0.3] {
        for scene in scenes(shift) {
            for lod_mode in [LodMode::Exact, LodMode::MaxAbs] {
                let s = Sampler {
                    lod_mode,
                    ..Sampler::default()
                };
                let exact = draw(&scene.mesh, Textured::new(&tex, &s));
                let mut changed = Vec::new();
                for budget in [6.0f32, 8.0, 16.0, 32.0, 96.0, 255.0] {
                    let auto = draw(&scene.mesh, Textured::auto(&tex, &s, budget));
                    let (worst, n) = compare(&auto, &exact);
                    assert!(
                        worst as f32 <= budget,
                        "{} {lod_mode:?}: off by {worst} at budget {budget}",
                        scene.name
                    );
                    changed.push(n);
                }
                // The budget is spent: with the exact LOD, large budgets
                // change more pixels than small ones (MaxAbs spends it on
                // shared λs alone, which move few weights).
                if lod_mode == LodMode::Exact {
                    assert!(changed[5] > changed[0], "{} {changed:?}", scene.name);
                }
            }
        }
    }
}

#[test]
fn auto_at_no_budget_or_for_other_samplers_is_exact() {
    let tex = checker();
    let scene = &scenes(0.0)[0];
    for (s, budget) in [
        (Sampler::default(), 5.0),
        (Sampler::default(), f32::NAN),
        (Sampler::with_filter(Filter::LinearMipmapNearest), 255.0),
        (
            Sampler {
                max_anisotropy: 4.0,
                ..Sampler::default()
            },
            255.0,
        ),
    ] {
        let exact = draw(&scene.mesh, Textured::new(&tex, &s));
        let auto = draw(&scene.mesh, Textured::auto(&tex, &s, budget));
        assert_eq!(compare(&auto, &exact), (0, 0), "{s:?} at {budget}");
    }
}

#[test]
fn interpolation_auto_per_piece_stays_within_its_budget() {
    // Interpolation::Auto under the span shader decides per piece of a
    // row; a budget of 1/64 texel moves a bilinear sample by at most
    // R/64·2 + 2 steps (u and v), against perspective-correct.
    let tex = checker();
    let s = Sampler::with_filter(Filter::Linear);
    for scene in scenes(0.0) {
        let exact = draw(&scene.mesh, Textured::new(&tex, &s));
        let mut fb = Surface::new(W, H, Format::Rgba8888).unwrap();
        let mut rs = RasterState::new(W, H);
        rs.interpolation = Interpolation::Auto {
            max_error: 1.0 / (64.0 * 256.0),
        };
        draw_triangles_with(
            &mut fb,
            None,
            &scene.mesh,
            &rs,
            &FragmentState::default(),
            Textured::new(&tex, &s),
        )
        .unwrap();
        let (worst, _) = compare(&fb, &exact);
        let bound = 195.0 / 64.0 * 2.0 + 2.0;
        assert!(worst as f32 <= bound, "{}: {worst} > {bound}", scene.name);
    }
}
