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

/// Draws `mesh` with exact trilinear and with the automatic mode at each
/// budget, asserts that every pixel stays within its budget, and returns
/// how many pixels each budget changed. `what` names the case.
fn within_budgets(
    mesh: &[rasterops::raster::Vertex<2>],
    tex: &Texture,
    s: &Sampler,
    budgets: impl IntoIterator<Item = f32>,
    what: &str,
) -> Vec<usize> {
    let exact = draw(mesh, Textured::new(tex, s));
    budgets
        .into_iter()
        .map(|budget| {
            let (worst, n) = compare(&draw(mesh, Textured::auto(tex, s, budget)), &exact);
            assert!(worst as f32 <= budget, "{what}: off by {worst} at budget {budget}");
            n
        })
        .collect()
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
                let budgets = [6.0f32, 8.0, 16.0, 32.0, 96.0, 255.0];
                let what = format!("{} {lod_mode:?}", scene.name);
                let changed = within_budgets(&scene.mesh, &tex, &s, budgets, &what);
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

/// A texture of random content: noise, a smooth gradient, flat blocks, or
/// a chain whose levels are unrelated images (the worst case for the
/// bound between levels), at a random power-of-two size.
fn random_texture(rng: &mut crate::common::Rng, kind: u64) -> Texture {
    let size = 8u32 << (rng.next() % 4);
    let img = |rng: &mut crate::common::Rng, w: u32, h: u32| -> Vec<[u8; 4]> {
        let noise = rng.words((w * h) as usize);
        (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let n = noise[i as usize];
                match kind % 3 {
                    0 => [n as u8, (n >> 8) as u8, (n >> 16) as u8, 255],
                    1 => [
                        (x * 255 / w) as u8,
                        (y * 255 / h) as u8,
                        ((x + y) * 127 / w) as u8 | (n as u8 & 7),
                        255,
                    ],
                    _ => {
                        let v = if (x / 4 + y / 4) % 2 == 0 { 30 } else { 200 };
                        [v, v, (n as u8) >> 6, 255]
                    }
                }
            })
            .collect()
    };
    if kind % 2 == 1 {
        let mut tex = Texture::from_texels(size, size, img(rng, size, size)).unwrap();
        tex.generate_mipmaps(false);
        return tex;
    }
    let mut levels = Vec::new();
    let mut s = size;
    loop {
        levels.push(rasterops::texture::Level {
            width: s,
            height: s,
            texels: img(rng, s, s),
        });
        if s == 1 {
            break;
        }
        s /= 2;
    }
    Texture::from_levels(levels).unwrap()
}

#[test]
fn auto_stays_within_its_budget_on_random_textures() {
    use rasterops::texture::Wrap;
    let mut rng = crate::common::Rng::new(0xa070);
    let scenes = scenes(0.0);
    let mut changed = 0usize;
    for case in 0..12u64 {
        let tex = random_texture(&mut rng, case);
        let wrap = [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge][case as usize % 3];
        let s = Sampler {
            wrap_s: wrap,
            wrap_t: if case % 4 == 0 { Wrap::ClampToEdge } else { wrap },
            ..Sampler::default()
        };
        // The floor and the grazing quad: long rows, so pieces share a λ.
        for scene in &scenes[..2] {
            let what = format!("case {case} {wrap:?} {}", scene.name);
            let budgets = [6.0f32, 8.0, 16.0, 32.0, 96.0];
            changed += within_budgets(&scene.mesh, &tex, &s, budgets, &what)
                .iter()
                .sum::<usize>();
        }
    }
    // The shortcuts were taken.
    assert!(changed > 10_000, "{changed}");
}

/// The bound of one level for a piece, just inside and just outside: two
/// flat levels 40 apart (so the bound between them is exactly 40) under a
/// quad at λ = 0.25, whose pixels blend them at weight 64/256: exactly
/// 110. Reading level 0 alone (100) is off by 10, which the budget covers
/// once it holds the proven error at the largest weight a pixel may use:
/// 40·(0.25 + 0.005 + 1/512) + ½, about 10.78.
/// Two levels, each one colour, 40 apart: a blend at weight 0.25 is 110.
fn two_flat_levels() -> Texture {
    let flat = |w: u32, c: u8| rasterops::texture::Level {
        width: w,
        height: w,
        texels: vec![[c, c, c, 255]; (w * w) as usize],
    };
    Texture::from_levels(vec![flat(2, 100), flat(1, 140)]).unwrap()
}

#[test]
fn one_level_for_a_piece_is_taken_just_inside_its_bound_and_not_outside() {
    let tex = two_flat_levels();
    let s = Sampler {
        lod_mode: LodMode::MaxAbs,
        ..Sampler::default()
    };
    // At λ = 0.25 level 0 alone (100), at λ = 0.75 level 1 alone (140):
    // 10 from the blends (110 and 130) either way, the same bound.
    for (lambda, blend, one_level) in [(0.25f32, 110u8, 100u8), (0.75, 130, 140)] {
        // A screen-filling quad (w = 1) whose u, v advance 2^λ texels of
        // level 0 per pixel: λ everywhere.
        let quad = crate::common::screen_mesh(W, H, 2f32.powf(lambda) / 2.0, None);
        let exact = draw(&quad, Textured::new(&tex, &s));
        assert!(exact.bytes().chunks(4).all(|p| p[0] == blend), "the blend");
        // Pieces of 16 pixels or more share a λ (the short ones by the
        // diagonal keep their exact LOD: with MaxAbs no brilinear band).
        let inside = draw(&quad, Textured::auto(&tex, &s, 10.9));
        let px: Vec<u8> = inside.bytes().chunks(4).map(|p| p[0]).collect();
        let one = px.iter().filter(|&&p| p == one_level).count();
        assert!(
            px.iter().all(|&p| p == one_level || p == blend),
            "one level or the exact blend"
        );
        assert!(
            one * 10 > px.len() * 9,
            "λ {lambda}: one level inside the bound: {one} of {}",
            px.len()
        );
        let outside = draw(&quad, Textured::auto(&tex, &s, 10.6));
        assert_eq!(compare(&outside, &exact), (0, 0), "λ {lambda}: both levels outside it");
    }
}

/// The same bound for small triangles, whose spans (at most 8 pixels) are
/// too short for a piece's own bounds: a grid of 8 × 8-pixel cells, two
/// triangles each, at λ = 0.25 everywhere. Each triangle's footprint range
/// gives it one λ and one level just inside the bound, and exact
/// trilinear just outside.
#[test]
fn one_level_for_a_small_triangle_is_taken_just_inside_its_bound_and_not_outside() {
    let tex = two_flat_levels();
    let s = Sampler {
        lod_mode: LodMode::MaxAbs,
        ..Sampler::default()
    };
    let grid = crate::common::screen_mesh(W, H, 2f32.powf(0.25) / 2.0, Some(8));
    let exact = draw(&grid, Textured::new(&tex, &s));
    assert!(exact.bytes().chunks(4).all(|p| p[0] == 110), "the blend");
    let inside = draw(&grid, Textured::auto(&tex, &s, 10.9));
    assert!(
        inside.bytes().chunks(4).all(|p| p[0] == 100),
        "one level for every small triangle inside the bound"
    );
    let outside = draw(&grid, Textured::auto(&tex, &s, 10.6));
    assert_eq!(compare(&outside, &exact), (0, 0), "both levels outside it");
}

/// The shared λ near its bound: levels that are each one colour, 40 apart
/// (so the bound between them is exactly 40 and a blend moves by exactly
/// 40 per unit of λ), on every scene, whose pieces' λ varies along them.
/// The budget sweeps in steps of 1/20 over the range where pieces start to
/// share a λ: every pixel stays within it, and more pixels change as it
/// grows. It fails with the Δλ term of the bound a fifth of its size.
#[test]
fn shared_lambda_stays_within_a_budget_swept_through_its_bound() {
    let mut levels = Vec::new();
    let mut s = 256u32;
    let mut v = 60u32;
    loop {
        levels.push(rasterops::texture::Level {
            width: s,
            height: s,
            texels: vec![[v.min(255) as u8, 0, 0, 255]; (s * s) as usize],
        });
        if s == 1 {
            break;
        }
        (s, v) = (s / 2, v + 40);
    }
    let tex = Texture::from_levels(levels).unwrap();
    let s = Sampler {
        lod_mode: LodMode::MaxAbs,
        ..Sampler::default()
    };
    for scene in scenes(0.0) {
        let budgets = (0..80).map(|k| 5.05 + k as f32 / 20.0);
        let changed = within_budgets(&scene.mesh, &tex, &s, budgets, scene.name);
        if scene.name != "sphere" {
            assert!(changed[79] > changed[0], "{}: {changed:?}", scene.name);
        }
    }
}

/// The LOD model of each span (`SpanIn::lod_line`) is what tight budgets
/// buy with the exact LOD: budgets swept finely from 6 to just below the
/// first brilinear band (5 + 0.05·195 = 14.75) stay within themselves on
/// every scene, and more budget moves more pixels. The model is taken:
/// at a budget of 6 the tunnel (small triangles whose λ no shared one
/// covers) changes over 1500 pixels, where without the model it changed
/// 248; the model is so close to the exact λ (within 0.01 at 90 % of the
/// tunnel's pixels) that most pixels keep their exact value.
#[test]
fn lod_models_stay_within_a_budget_swept_through_their_bound() {
    let tex = checker();
    let s = Sampler::default();
    for scene in scenes(0.0) {
        let budgets: Vec<f32> = (0..18).map(|k| 6.0 + k as f32 / 2.0).collect();
        let changed = within_budgets(&scene.mesh, &tex, &s, budgets.iter().copied(), scene.name);
        if scene.name == "tunnel" {
            assert!(changed[0] > 1500, "{changed:?}");
        }
        assert!(changed[17] > changed[0], "{}: {changed:?}", scene.name);
    }
}
