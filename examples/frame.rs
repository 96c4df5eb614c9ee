//! One frame of a perf case, for instruction counts (which repeat on a
//! noisy machine where wall times do not):
//!
//! ```text
//! cargo build --release --example frame
//! valgrind --tool=callgrind target/release/examples/frame tri_floor_trilinear
//! ```
//!
//! Cases, with the inputs of the `examples/perf.rs` lines of those names:
//! `tri_floor_trilinear`, `tri_floor_trilinear_quadlod`, `tri_floor_trilinear_aniso2`,
//! `tri_floor_trilinear_affine`, `tri_floor_trilinear_every16`,
//! `tri_tunnel_trilinear_auto8`, `tri_tunnel_trilinear`, `tri_tunnel_trilinear_quadlod`,
//! `glyphs_8x16`,
//! `blit_copy_mono1_unaligned`, `tri_small_triangles64`, `span_depth_less_d32f`,
//! `span_depth_less_d24s8`, `tri_floor_state_d24s8` (`_xrgb_`, `_bgra_`, `_fog_linear_`), `blend_srcover_rgba8`, `fill_alpha50_rgba8`
//! (1024², premultiplied source-over; with `_64`, 64² drawn 256 times). `--isa <level>` caps the level as in perf.

#[path = "common/mod.rs"]
mod common;
#[path = "common/scenes.rs"]
mod scenes;

use rasterops::blit::{self, BlitOptions, MonoOptions};
use rasterops::fragment::FragmentState;
use rasterops::raster::shaders::Textured;
use rasterops::raster::{draw_triangles_with, Interpolation, RasterState};
use rasterops::texture::Sampler;
use rasterops::{Format, Rect, Surface};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).cloned().unwrap_or_default();
    let level = match args.iter().position(|a| a == "--isa").and_then(|i| args.get(i + 1)) {
        Some(name) => rasterops::cpu::Level::from_name(name).unwrap_or_else(|| panic!("--isa {name}: not a level")),
        None => rasterops::cpu::Level::Avx512,
    };
    let out = rasterops::cpu::with_level(level, || run(&case));
    println!("{case}: {out}");
}

/// The case's one frame; what it wrote (fragments or a checksum), so that
/// nothing is optimised away.
fn run(case: &str) -> u64 {
    match case {
        "tri_floor_trilinear"
        | "tri_floor_trilinear_quadlod"
        | "tri_floor_trilinear_aniso2"
        | "tri_floor_trilinear_affine"
        | "tri_floor_trilinear_every16" => {
            let (w, h) = (1024, 1024);
            let tex = common::checker(512, 32);
            let verts = common::floor_vertices(w, h);
            let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
            let (mut rs, fs) = (RasterState::new(w, h), FragmentState::default());
            rs.interpolation = match case {
                "tri_floor_trilinear_affine" => Interpolation::Affine,
                "tri_floor_trilinear_every16" => Interpolation::PerspectiveEvery(16),
                _ => Interpolation::Perspective,
            };
            let max_anisotropy = if case.ends_with("aniso2") { 2.0 } else { 1.0 };
            let s = Sampler {
                max_anisotropy,
                ..Sampler::default()
            };
            let sh = Textured::new(&tex, &s);
            let sh = if case.ends_with("quadlod") { sh.quad_lod() } else { sh };
            draw_triangles_with(&mut fb, None, &verts, &rs, &fs, sh)
                .unwrap()
                .fragments
        }
        "tri_tunnel_trilinear_auto8" | "tri_tunnel_trilinear" | "tri_tunnel_trilinear_quadlod" => {
            let scene = scenes::scenes(0.0).into_iter().find(|s| s.name == "tunnel").unwrap();
            let (w, h) = (scenes::W, scenes::H);
            let tex = common::checker(256, 8);
            let (s, rs, fs) = (Sampler::default(), RasterState::new(w, h), FragmentState::default());
            let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
            let sh = match case {
                "tri_tunnel_trilinear" => Textured::new(&tex, &s),
                "tri_tunnel_trilinear_quadlod" => Textured::new(&tex, &s).quad_lod(),
                _ => Textured::auto(&tex, &s, 8.0),
            };
            draw_triangles_with(&mut fb, None, &scene.mesh, &rs, &fs, sh)
                .unwrap()
                .fragments
        }
        "tri_floor_state_d24s8"
        | "tri_floor_state_xrgb_d24s8"
        | "tri_floor_state_bgra_d24s8"
        | "tri_floor_state_fog_linear_d24s8" => {
            // perf's floor states: the depth test, and linear fog with it.
            use rasterops::fragment::{DepthFormat, DepthState, DepthStencil, Fog, FogMode};
            let (w, h) = (1024, 1024);
            let tex = common::checker(512, 32);
            let verts = common::floor_vertices(w, h);
            let format = match case {
                "tri_floor_state_xrgb_d24s8" => Format::Xrgb8888,
                "tri_floor_state_bgra_d24s8" => Format::Bgra8888,
                _ => Format::Rgba8888,
            };
            let mut fb = Surface::new(w, h, format).unwrap();
            let mut ds = DepthStencil::new(w, h, DepthFormat::D24S8, false).unwrap();
            let fog = case.contains("fog").then_some(Fog {
                mode: FogMode::Linear { start: 0.9, end: 1.0 },
                color: [128, 128, 140, 255],
                ..Default::default()
            });
            let fs = FragmentState {
                depth: Some(DepthState::default()),
                fog,
                ..FragmentState::default()
            };
            let s = Sampler::default();
            let sh = Textured::new(&tex, &s);
            draw_triangles_with(&mut fb, Some(&mut ds), &verts, &RasterState::new(w, h), &fs, sh)
                .unwrap()
                .fragments
        }
        "tri_small_triangles64" => {
            // 100 draws of 64 small flat triangles (too few to share out):
            // compare RAYON_NUM_THREADS=1 with 2 for what a pool of two
            // costs work that stays on the caller's thread.
            use rasterops::raster::{FragmentIn, ParallelFragment};
            let (w, h) = (1024, 1024);
            let small = common::small_triangles(w, h, 64);
            let mut fb = Surface::new(w, h, Format::Xrgb8888).unwrap();
            let (rs, fs) = (RasterState::new(w, h), FragmentState::default());
            let flat = |_: &FragmentIn<'_, 0>| Some([200, 100, 50, 255]);
            (0..100)
                .map(|_| {
                    draw_triangles_with(&mut fb, None, &small, &rs, &fs, ParallelFragment(flat))
                        .unwrap()
                        .fragments
                })
                .sum()
        }
        "glyphs_8x16" => {
            let font = common::filled(8 * 256, 16, Format::Index1Msb, 9);
            let mut screen = common::filled(1024, 1024, Format::Xrgb8888, 10);
            let mo = MonoOptions::opaque(0x00ff_ffff, 0x0000_0040);
            for i in 0..10_000u32 {
                let c = (i * 37) % 256;
                let (x, y) = ((i % 128) * 8, (i / 128) * 16 % 1024);
                blit::expand_mono(
                    &font,
                    Rect::new(c as i32 * 8, 0, 8, 16),
                    &mut screen,
                    x as i32,
                    y as i32,
                    &mo,
                )
                .unwrap();
            }
            screen.bytes().iter().map(|&b| b as u64).sum()
        }
        "blit_copy_mono1_unaligned" => {
            let (w, h) = (1024, 1024);
            let src = common::filled(w + 8, h, Format::Index1Msb, 3);
            let mut dst = common::filled(w + 8, h, Format::Index1Msb, 4);
            blit::copy(&src, Rect::new(3, 0, w, h), &mut dst, 5, 0, &BlitOptions::new()).unwrap();
            dst.bytes().iter().map(|&b| b as u64).sum()
        }
        "span_depth_less_d32f" | "span_depth_less_d24s8" => {
            use rasterops::fragment::{draw_span, DepthFormat, DepthState, DepthStencil, Span};
            let (w, h) = (1024u32, 1024u32);
            let mut color = Surface::new(w, h, Format::Rgba8888).unwrap();
            let df = if case.ends_with("d32f") {
                DepthFormat::D32F
            } else {
                DepthFormat::D24S8
            };
            let mut ds = DepthStencil::new(w, h, df, false).unwrap();
            ds.clear_depth(0.5);
            let colors = vec![[1u8, 2, 3, 4]; w as usize];
            let depths: Vec<f32> = (0..w)
                .map(|i| {
                    if (i.wrapping_mul(2654435761u32)) >> 31 == 0 {
                        0.25
                    } else {
                        0.75
                    }
                })
                .collect();
            let less = FragmentState {
                depth: Some(DepthState {
                    write: false,
                    ..Default::default()
                }),
                ..Default::default()
            };
            for y in 0..h as i32 {
                draw_span(
                    &mut color,
                    Some(&mut ds),
                    &Span::new(0, y, &colors).with_depth(&depths),
                    &less,
                )
                .unwrap();
            }
            color.bytes().iter().map(|&b| b as u64).sum()
        }
        "blend_srcover_rgba8" | "fill_alpha50_rgba8" | "blend_srcover_rgba8_64" | "fill_alpha50_rgba8_64" => {
            use rasterops::fragment::{self, BlendState, ColorOp};
            // 64² drawn 256 times: as many pixels as one 1024² call.
            let (w, h, times) = if case.ends_with("_64") {
                (64, 64, 256)
            } else {
                (1024, 1024, 1)
            };
            let mut src = common::filled(w, h, Format::Rgba8888Premul, 11);
            // Premultiplied: no channel above its alpha.
            for p in src.bytes_mut().chunks_exact_mut(4) {
                let a = p[3];
                p[..3].iter_mut().for_each(|c| *c = (*c).min(a));
            }
            let mut dst = common::filled(w, h, Format::Rgba8888Premul, 12);
            let over = FragmentState {
                color: ColorOp::Blend(BlendState::premultiplied_over()),
                ..Default::default()
            };
            let r = Rect::new(0, 0, w, h);
            for _ in 0..times {
                if case.starts_with("blend") {
                    fragment::composite(&src, r, &mut dst, 0, 0, &over).unwrap();
                } else {
                    fragment::fill_rect(&mut dst, r, [100, 50, 25, 128], &over).unwrap();
                }
            }
            dst.bytes().iter().map(|&b| b as u64).sum()
        }
        other => panic!("unknown case {other:?}: see the doc at the top of examples/frame.rs"),
    }
}
