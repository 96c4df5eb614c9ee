//! The lecture's orange: a smooth sphere whose dimples come from a bump
//! map, lit per pixel with Blinn-Phong (out/orange.png, with the same
//! sphere unbumped beside it), and an environment-mapped sphere reflecting
//! a cube map (out/envmap.png).
//!
//! cargo run --release --example orange

mod common;

use common::sphere;
use rasterops::fragment::Multisample;
use rasterops::fragment::{DepthFormat, DepthState, DepthStencil, FragmentState};
use rasterops::raster::math::{cross, normalize, sub};
use rasterops::raster::shade::{blinn_phong, bump_normal, height_gradient, Material};
use rasterops::raster::{draw_triangles_ms, Cull, Mat4, RasterState};
use rasterops::texture::{reflect, to_rgba8, CubeMap, Sampler, Texture, Wrap};
use rasterops::{blit, BlitOptions, Format, Surface};

const W: u32 = 320;

fn dimples() -> Texture {
    // Pits scattered over the peel: a height map of many small craters.
    let n = 256u32;
    let mut h = vec![1.0f32; (n * n) as usize];
    let mut x = 12345u32;
    for _ in 0..500 {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        let (cx, cy) = ((x % n) as i32, ((x >> 8) % n) as i32);
        for dy in -7i32..=7 {
            for dx in -7i32..=7 {
                let d2 = (dx * dx + dy * dy) as f32 / 3.0;
                let (px, py) = (
                    (cx + dx).rem_euclid(n as i32) as u32,
                    (cy + dy).rem_euclid(n as i32) as u32,
                );
                let v = &mut h[(py * n + px) as usize];
                *v = v.min(0.4 + 0.6 * (d2 / 16.0).min(1.0));
            }
        }
    }
    Texture::from_texels(n, n, h.iter().map(|&v| [(v * 255.0) as u8, 0, 0, 255]).collect()).unwrap()
}

fn render(bumped: bool, env: Option<&CubeMap>) -> Surface<Vec<u8>> {
    let proj = Mat4::perspective(0.8, 1.0, 0.5, 20.0);
    let eye = [0.0f32, 0.6, 4.0];
    let view = Mat4::look_at(eye, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let mvp = proj.mul(&view);
    let verts = sphere(1.0, 64, 32, &mvp);
    let mut ms = Multisample::new(W, W, 4, Format::Rgba8888).unwrap();
    ms.clear([30, 30, 40, 255]);
    let mut ds = DepthStencil::multisampled(W, W, 4, DepthFormat::D24S8, false).unwrap();
    let mut rs = RasterState::new(W, W);
    rs.cull = Cull::Back;
    let fs = FragmentState {
        depth: Some(DepthState::default()),
        ..Default::default()
    };
    let height = dimples();
    let hs = Sampler {
        wrap_s: Wrap::Repeat,
        wrap_t: Wrap::ClampToEdge,
        ..Sampler::with_filter(rasterops::texture::Filter::Linear)
    };
    let light = normalize([-0.6, 0.8, 0.7]);
    let peel = Material {
        ambient: 0.12,
        diffuse: 0.8,
        specular: 0.35,
        shininess: 24.0,
    };
    draw_triangles_ms(&mut ms, Some(&mut ds), &verts, &rs, &fs, |f| {
        let p = [f.varyings[0], f.varyings[1], f.varyings[2]];
        let mut n = normalize([f.varyings[3], f.varyings[4], f.varyings[5]]);
        let to_eye = normalize(sub(eye, p));
        if let Some(cube) = env {
            let i = normalize(sub(p, eye));
            let c = cube.sample(
                reflect(i, n),
                0.0,
                &Sampler::with_filter(rasterops::texture::Filter::Linear),
            );
            return Some(to_rgba8([c[0] * 0.9, c[1] * 0.9, c[2] * 0.9, 1.0]));
        }
        if bumped {
            // Tangent frame of the sphere: P_u along the parallel, P_v along
            // the meridian.
            let t = normalize(cross([0.0, 1.0, 0.0], n));
            let b = cross(n, t);
            let (gu, gv) = height_gradient(&height, f.varyings[6] * 3.0, f.varyings[7] * 1.5, 1.0, &hs);
            n = bump_normal(n, t, b, gu * 0.004, gv * 0.004);
        }
        let i = blinn_phong(n, light, to_eye, &peel);
        Some(to_rgba8([1.0 * i, 0.55 * i, 0.08 * i, 1.0]))
    })
    .unwrap();
    let mut out = Surface::new(W, W, Format::Rgba8888).unwrap();
    ms.resolve(&mut out).unwrap();
    out
}

fn cube() -> CubeMap {
    let face = |f: usize| {
        let n = 128u32;
        let t: Vec<[u8; 4]> = (0..n * n)
            .map(|i| {
                let (x, y) = (i % n, i / n);
                match f {
                    2 => [90 + (y / 2) as u8, 150 + (y / 3) as u8, 230, 255], // +y: sky
                    3 => {
                        if (x / 16 + y / 16) % 2 == 0 {
                            [220, 220, 220, 255]
                        } else {
                            [60, 60, 60, 255]
                        }
                    } // -y: floor
                    _ => {
                        let base = [
                            [200u8, 60, 60],
                            [60, 180, 80],
                            [0, 0, 0],
                            [0, 0, 0],
                            [220, 200, 60],
                            [80, 90, 210],
                        ][f];
                        let stripe = if (x / 10) % 2 == 0 { 1.0 } else { 0.7 };
                        [
                            (base[0] as f32 * stripe) as u8,
                            (base[1] as f32 * stripe) as u8,
                            (base[2] as f32 * stripe) as u8,
                            255,
                        ]
                    }
                }
            })
            .collect();
        Texture::from_texels(n, n, t).unwrap()
    };
    CubeMap {
        faces: [face(0), face(1), face(2), face(3), face(4), face(5)],
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let smooth = render(false, None);
    let bumped = render(true, None);
    let mut sheet = Surface::new(2 * W + 8, W, Format::Rgba8888)?;
    blit::copy(&smooth, smooth.bounds(), &mut sheet, 0, 0, &BlitOptions::new())?;
    blit::copy(
        &bumped,
        bumped.bounds(),
        &mut sheet,
        W as i32 + 8,
        0,
        &BlitOptions::new(),
    )?;
    sheet.save_png("out/orange.png", None)?;
    let env = render(false, Some(&cube()));
    env.save_png("out/envmap.png", None)?;
    println!("wrote out/orange.png (smooth, bump-mapped) out/envmap.png");
    Ok(())
}
