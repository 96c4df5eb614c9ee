//! Speed against accuracy (issue 5): every texture-filtering and
//! interpolation method of the 3D layer rendered on the same scenes,
//! timed, and compared with a ground truth that no method under test
//! produced: the texture coordinate of every sample from an analytic
//! ray-plane / ray-cylinder / ray-sphere intersection in f64, the texture
//! integrated over each pixel by 16×16 supersampling (box filter).
//!
//! Writes docs/speed-vs-accuracy.csv, the chart as .svg and .png (see
//! `common/chart.rs`) and docs/ACCURACY.md.
//!
//! cargo run --release --features chart --example speed_vs_accuracy
//! cargo run --release --features chart --example speed_vs_accuracy -- --plot   (the chart from the CSV)

#![allow(clippy::needless_range_loop)]

#[path = "common/chart.rs"]
mod chart;
mod common;
#[path = "common/scenes.rs"]
mod scenes;

use std::time::Instant;

use plotters::prelude::*;
use rasterops::fragment::FragmentState;
use rasterops::raster::{draw_triangles, draw_triangles_with, shaders::Textured, Interpolation, RasterState, Vertex};
use rasterops::texture::{Filter, LodMode, Sampler, Texture};
use rasterops::{Format, Surface};
use scenes::{proj, ray, scenes, Scene, H, W};

const SS: u32 = 16; // ground truth: SS × SS samples per pixel
const BG: [u8; 4] = [128, 128, 128, 255];

/// The ground truth: each pixel the box average of SS × SS point samples of
/// level 0 (nearest texel, repeat) at the analytic coordinates.
fn truth(scene: &Scene, tex: &Texture) -> Vec<[f64; 3]> {
    let l = &tex.levels()[0];
    let (tw, th) = (l.width as f64, l.height as f64);
    let mut out = vec![[0.0; 3]; (W * H) as usize];
    for y in 0..H {
        for x in 0..W {
            let mut acc = [0.0; 3];
            for j in 0..SS {
                for i in 0..SS {
                    let (sx, sy) = (
                        x as f64 + (i as f64 + 0.5) / SS as f64,
                        y as f64 + (j as f64 + 0.5) / SS as f64,
                    );
                    let c = match (scene.hit)(sx, sy) {
                        Some((u, v)) => {
                            let (tx, ty) = (
                                ((u * tw).floor() as i64).rem_euclid(tw as i64),
                                ((v * th).floor() as i64).rem_euclid(th as i64),
                            );
                            l.texels[(ty * tw as i64 + tx) as usize]
                        }
                        None => BG,
                    };
                    for k in 0..3 {
                        acc[k] += c[k] as f64;
                    }
                }
            }
            out[(y * W + x) as usize] = acc.map(|a| a / (SS * SS) as f64);
        }
    }
    out
}

/// How a method's pixels are shaded.
#[derive(Clone, Copy, PartialEq)]
enum Shader {
    /// The built-in textured span shader (exact: its shortcuts change no
    /// pixel).
    Exact,
    /// Its automatic mode with this budget (8-bit steps from exact).
    Auto(f32),
    /// The span shader with per-2×2-quad derivatives
    /// (`Textured::quad_lod`, the pixels of a per-fragment closure with
    /// `FragmentIn::quad_derivatives`).
    QuadLod,
}

#[derive(Clone, Copy)]
struct Method {
    name: &'static str,
    sampler: Sampler,
    interp: Interpolation,
    shader: Shader,
}

fn methods() -> Vec<Method> {
    let m = |name, sampler: Sampler, interp, shader| Method {
        name,
        sampler,
        interp,
        shader,
    };
    let f = |name, min: Filter| {
        m(
            name,
            Sampler::with_filter(min),
            Interpolation::Perspective,
            Shader::Exact,
        )
    };
    let tri = Sampler::default();
    let p = Interpolation::Perspective;
    let mut v = vec![
        f("NEAREST", Filter::Nearest),
        f("LINEAR", Filter::Linear),
        f("NEAREST_MIPMAP_NEAREST", Filter::NearestMipmapNearest),
        f("LINEAR_MIPMAP_NEAREST", Filter::LinearMipmapNearest),
        f("NEAREST_MIPMAP_LINEAR", Filter::NearestMipmapLinear),
        f("trilinear", Filter::LinearMipmapLinear),
    ];
    for a in [2.0f32, 4.0, 8.0, 16.0] {
        let name: &'static str = Box::leak(format!("aniso {a}x").into_boxed_str());
        let s = Sampler {
            max_anisotropy: a,
            ..tri
        };
        v.push(m(name, s, p, Shader::Exact));
    }
    let mode = |lod_mode| Sampler { lod_mode, ..tri };
    v.push(m("trilinear, max-abs LOD", mode(LodMode::MaxAbs), p, Shader::Exact));
    v.push(m("brilinear", mode(LodMode::Brilinear), p, Shader::Exact));
    v.push(m("trilinear, per-quad LOD", tri, p, Shader::QuadLod));
    for n in [4u32, 8, 16, 32] {
        let name: &'static str = Box::leak(format!("trilinear, perspective every {n}").into_boxed_str());
        v.push(m(name, tri, Interpolation::PerspectiveEvery(n), Shader::Exact));
    }
    v.push(m("trilinear, affine", tri, Interpolation::Affine, Shader::Exact));
    for e in AUTO_BUDGETS {
        let name: &'static str = Box::leak(format!("trilinear, auto (within {e}/255)").into_boxed_str());
        v.push(m(name, tri, p, Shader::Auto(e)));
    }
    v
}

/// The automatic mode's budgets charted, in 8-bit steps from exact
/// trilinear.
const AUTO_BUDGETS: [f32; 3] = [8.0, 32.0, 96.0];

fn render(scene: &Scene, tex: &Texture, m: &Method) -> (Surface<Vec<u8>>, u64) {
    let mut fb = Surface::new(W, H, Format::Rgba8888).unwrap();
    fb.fill(fb.bounds(), u32::from_le_bytes(BG));
    let mut rs = RasterState::new(W, H);
    rs.interpolation = m.interp;
    let s = &m.sampler;
    let fs = FragmentState::default();
    let st = match m.shader {
        Shader::Exact => draw_triangles_with(&mut fb, None, &scene.mesh, &rs, &fs, Textured::new(tex, s)),
        Shader::Auto(e) => draw_triangles_with(&mut fb, None, &scene.mesh, &rs, &fs, Textured::auto(tex, s, e)),
        Shader::QuadLod => draw_triangles_with(&mut fb, None, &scene.mesh, &rs, &fs, Textured::new(tex, s).quad_lod()),
    }
    .unwrap();
    (fb, st.fragments)
}

/// When to pick each texture method, each rule followed by what this
/// run measured of it against trilinear on the texture scenes (time
/// ratio and RMS error, both from the table above).
fn pick_guide(points: &[Point], scenes: &[&str]) -> String {
    let guide: [(&str, &str); 16] = [
        ("NEAREST", "Pixel art and magnified textures only: minified, it aliases (the largest errors and flicker here)."),
        ("LINEAR", "Magnified textures without mipmaps (UI, sprites drawn at 1:1 or larger): minified, it aliases as NEAREST does."),
        ("NEAREST_MIPMAP_NEAREST", "Emulating early hardware that had it; otherwise LINEAR_MIPMAP_NEAREST costs little more and errs less."),
        ("LINEAR_MIPMAP_NEAREST", "A cheaper trilinear where visible steps between mip levels are acceptable (moving scenes hide them)."),
        ("NEAREST_MIPMAP_LINEAR", "Rarely: blocky texels with smooth level changes; trilinear is about as fast."),
        ("trilinear", "The default: minified and magnified surfaces alike, and the reference the cheaper methods are measured against."),
        ("trilinear, max-abs LOD", "Matching a GPU that uses the max-of-axes LOD approximation; on its own no faster here."),
        ("brilinear", "Trilinear's look for slightly less time where the texture has little detail between levels; the automatic mode picks its band for you."),
        ("trilinear, per-quad LOD", "Matching GPU images (their LOD changes in steps of two pixels); with analytic derivatives it saves nothing here."),
        ("trilinear, perspective every 16", "Emulating span-subdivision renderers (Quake); on rows of constant depth it equals perspective-correct."),
        ("trilinear, affine", "Emulating PS1-style renderers, or small screen-facing triangles (sprites, text); on deep surfaces it bends (errors 3x trilinear's on the floor)."),
        ("aniso 2x", "Surfaces seen at a grazing angle (floors, roads, walls along the view): the error halves, at several times trilinear's time."),
        ("aniso 4x", "Grazing surfaces where 2x still blurs; costs about what 2x does where few footprints are longer than 2:1."),
        ("aniso 16x", "The sharpest grazing surfaces; on round footprints (the tunnel, the sphere) anisotropy buys nothing (here it errs a little more), so do not turn it on there."),
        ("trilinear, auto (within 8/255)", "Trilinear's pixels to within 8 steps for less time: the automatic mode, proven at every pixel."),
        ("trilinear, auto (within 32/255)", "The same with a looser budget: faster where the scene allows (long rows of nearly constant depth)."),
    ];
    let get = |scene: &str, method: &str| points.iter().find(|p| p.scene == scene && p.method == method);
    let mut out = String::from(
        "\n## Which method to pick\n\nEach rule, then this run's figures on the four texture scenes: the method's time over \
         trilinear's and its RMS error (trilinear's in brackets).\n\n",
    );
    for (method, rule) in guide {
        let figures: Vec<String> = scenes
            .iter()
            .filter_map(|&sc| {
                let (m, t) = (get(sc, method)?, get(sc, "trilinear")?);
                Some(format!(
                    "{sc} {:.2}×, RMS {:.1} ({:.1})",
                    m.ns_per_px / t.ns_per_px,
                    m.rmse,
                    t.rmse
                ))
            })
            .collect();
        out += &format!("- **{method}**: {rule} _{}._\n", figures.join("; "));
    }
    out
}

struct Point {
    scene: &'static str,
    method: &'static str,
    ns_per_px: f64,
    psnr: f64,
    rmse: f64,
    max_err: f64,
    flicker: f64,
}

/// Times `f` in ns: the fastest of at least 9 runs and 100 ms. On a noisy
/// machine the minimum is the stable statistic (noise only adds time); the
/// window outlasts the slow phases of a shared VM's (20 ms did not).
fn time_ns(mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut best = f64::INFINITY;
    let mut runs = 0;
    while runs < 9 || (start.elapsed().as_millis() < 100 && runs < 5000) {
        let s = Instant::now();
        f();
        best = best.min(s.elapsed().as_nanos() as f64);
        runs += 1;
    }
    best
}

/// Times `f` and `g` in ns, their runs interleaved (31 pairs and at least
/// 40 ms): the fastest of each.
fn time_pair(mut f: impl FnMut(), mut g: impl FnMut()) -> (f64, f64) {
    let start = Instant::now();
    let (mut bf, mut bg) = (f64::INFINITY, f64::INFINITY);
    let mut runs = 0;
    while runs < 31 || (start.elapsed().as_millis() < 40 && runs < 2000) {
        let s = Instant::now();
        f();
        bf = bf.min(s.elapsed().as_nanos() as f64);
        let s = Instant::now();
        g();
        bg = bg.min(s.elapsed().as_nanos() as f64);
        runs += 1;
    }
    (bf, bg)
}

fn point(scene: &'static str, method: &'static str, ns_per_px: f64, rmse: f64, max_err: f64) -> Point {
    Point {
        scene,
        method,
        ns_per_px,
        psnr: 20.0 * (255.0 / rmse.max(1e-9)).log10(),
        rmse,
        max_err,
        flicker: 0.0,
    }
}

/// A high-contrast edge scene (a star of thin triangles): 1x to 16x MSAA
/// and 2x2 / 4x4 supersampling, against the analytic coverage of every
/// pixel by 16x16 point tests in f64.
fn edge_points() -> Vec<Point> {
    use rasterops::fragment::{downsample, Multisample};
    let tris = common::star(W as f32 / 2.0, H as f32 / 2.0, 0.48 * H as f32, 20, 0.05);
    let inside = |t: &common::Tri, x: f64, y: f64| {
        let e = |a: (f32, f32), b: (f32, f32)| {
            (b.0 as f64 - a.0 as f64) * (y - a.1 as f64) - (b.1 as f64 - a.1 as f64) * (x - a.0 as f64)
        };
        let (a, b, c) = (e(t[0], t[1]), e(t[1], t[2]), e(t[2], t[0]));
        (a >= 0.0 && b >= 0.0 && c >= 0.0) || (a <= 0.0 && b <= 0.0 && c <= 0.0)
    };
    let truth: Vec<f64> = (0..W * H)
        .map(|i| {
            let (x, y) = ((i % W) as f64, (i / W) as f64);
            let mut n = 0;
            for j in 0..SS {
                for k in 0..SS {
                    let (sx, sy) = (x + (k as f64 + 0.5) / SS as f64, y + (j as f64 + 0.5) / SS as f64);
                    if tris.iter().any(|t| inside(t, sx, sy)) {
                        n += 1;
                    }
                }
            }
            255.0 * n as f64 / (SS * SS) as f64
        })
        .collect();
    let err = |img: &Surface<Vec<u8>>| {
        let (mut se, mut mx) = (0.0, 0f64);
        for i in 0..(W * H) as usize {
            let v = (img.pixel(i as u32 % W, i as u32 / W).unwrap() & 0xff) as f64;
            se += (v - truth[i]).powi(2);
            mx = mx.max((v - truth[i]).abs());
        }
        ((se / (W * H) as f64).sqrt(), mx)
    };
    let draw = |scale: u32, samples: u32| -> Surface<Vec<u8>> {
        let (w, h) = (W * scale, H * scale);
        let mut ms = Multisample::new(w, h, samples, Format::Rgba8888).unwrap();
        ms.clear([0, 0, 0, 255]);
        for t in &tris {
            let t = t.map(|p| (p.0 * scale as f32, p.1 * scale as f32));
            common::draw_triangle(&mut ms, &t, [255; 4], &FragmentState::default(), (0.0, 0.0));
        }
        let mut out = Surface::new(w, h, Format::Rgba8888).unwrap();
        ms.resolve(&mut out).unwrap();
        if scale == 1 {
            return out;
        }
        let mut small = Surface::new(W, H, Format::Rgba8888).unwrap();
        downsample(&out, &mut small, scale, scale).unwrap();
        small
    };
    let mut v = Vec::new();
    for (name, scale, samples) in [
        ("1x", 1u32, 1u32),
        ("MSAA 2x", 1, 2),
        ("MSAA 4x", 1, 4),
        ("MSAA 8x", 1, 8),
        ("MSAA 16x", 1, 16),
        ("supersampling 2x2", 2, 1),
        ("supersampling 4x4", 4, 1),
    ] {
        let img = draw(scale, samples);
        let (rmse, mx) = err(&img);
        let t = time_ns(|| {
            std::hint::black_box(draw(scale, samples));
        });
        v.push(point("edge (antialiasing)", name, t / (W * H) as f64, rmse, mx));
    }
    v
}

/// Two planes δ apart at a distance, drawn far then near with LESS
/// (GREATER for reversed-Z): the fraction of pixels where the far plane
/// wrongly wins, in percent, as the error; δ = 2·10⁻⁵ of the distance,
/// one distance per row from 2 to 200 (near 0.1, far 1000).
fn depth_points() -> Vec<Point> {
    use rasterops::fragment::{draw_span, CompareFunc, DepthFormat, DepthState, DepthStencil, Span};
    let (n, f) = (0.1f64, 1000.0f64);
    let mut v = Vec::new();
    for (name, format, reversed) in [
        ("D16", DepthFormat::D16, false),
        ("D24", DepthFormat::D24S8, false),
        ("D32F", DepthFormat::D32F, false),
        ("D32F reversed-Z", DepthFormat::D32F, true),
    ] {
        let run = || -> f64 {
            let mut ds = DepthStencil::new(W, H, format, false).unwrap();
            ds.clear_depth(if reversed { 0.0 } else { 1.0 });
            let func = if reversed {
                CompareFunc::Greater
            } else {
                CompareFunc::Less
            };
            let st = FragmentState {
                depth: Some(DepthState {
                    func,
                    ..Default::default()
                }),
                ..Default::default()
            };
            let mut c = Surface::new(W, H, Format::Rgba8888).unwrap();
            let mut wrong = 0;
            for y in 0..H {
                let d = 2.0 * 100f64.powf(y as f64 / H as f64);
                let delta = 2e-5 * d;
                let zw = |t: f64| {
                    let z = f / (f - n) * (1.0 - n / t);
                    (if reversed { 1.0 - z } else { z }) as f32
                };
                let far: Vec<f32> = (0..W).map(|x| zw(d * (1.0 + x as f64 * 1e-5) + delta)).collect();
                let near: Vec<f32> = (0..W).map(|x| zw(d * (1.0 + x as f64 * 1e-5))).collect();
                draw_span(
                    &mut c,
                    Some(&mut ds),
                    &Span::new(0, y as i32, &vec![[1; 4]; W as usize]).with_depth(&far),
                    &st,
                )
                .unwrap();
                draw_span(
                    &mut c,
                    Some(&mut ds),
                    &Span::new(0, y as i32, &vec![[2; 4]; W as usize]).with_depth(&near),
                    &st,
                )
                .unwrap();
                wrong += (0..W).filter(|&x| c.pixel(x, y) != Some(0x0202_0202)).count();
            }
            100.0 * wrong as f64 / (W * H) as f64
        };
        let pct = run();
        let t = time_ns(|| {
            std::hint::black_box(run());
        });
        let mut p = point("coplanar planes (depth)", name, t / (2 * W * H) as f64, pct, pct);
        p.psnr = f64::NAN; // the error here is a percentage of wrong pixels
        v.push(p);
    }
    v
}

/// Many translucent layers: the running average of 64 random layers by
/// 8-bit constant-alpha blending, against the accumulation buffer, against
/// the exact average in f64.
fn blend_points() -> Vec<Point> {
    use rasterops::fragment::{AccumBuffer, AccumOp, BlendEquation, BlendFactor, BlendState, ColorOp};
    let layers = 64u32;
    let mut seed = 99u32;
    let vals: Vec<Vec<u8>> = (0..layers)
        .map(|_| {
            (0..W * H)
                .map(|_| {
                    seed ^= seed << 13;
                    seed ^= seed >> 17;
                    seed ^= seed << 5;
                    seed as u8
                })
                .collect()
        })
        .collect();
    let exact: Vec<f64> = (0..(W * H) as usize)
        .map(|i| vals.iter().map(|l| l[i] as f64).sum::<f64>() / layers as f64)
        .collect();
    let frames: Vec<Surface<Vec<u8>>> = vals
        .iter()
        .map(|l| {
            let mut s = Surface::new(W, H, Format::Rgba8888).unwrap();
            for (i, px) in s.bytes_mut().chunks_exact_mut(4).enumerate() {
                px.copy_from_slice(&[l[i]; 4]);
            }
            s
        })
        .collect();
    let eight_bit = || {
        let mut fb = Surface::new(W, H, Format::Rgba8888).unwrap();
        for (k, fr) in frames.iter().enumerate() {
            let mut b = BlendState::new(
                BlendEquation::Add,
                BlendFactor::ConstantAlpha,
                BlendFactor::OneMinusConstantAlpha,
            );
            b.constant = [0, 0, 0, (255.0 / (k as f64 + 1.0)).round() as u8];
            rasterops::fragment::composite(
                fr,
                fr.bounds(),
                &mut fb,
                0,
                0,
                &FragmentState {
                    color: ColorOp::Blend(b),
                    ..Default::default()
                },
            )
            .unwrap();
        }
        fb
    };
    let accum = || {
        let mut acc = AccumBuffer::new(W, H).unwrap();
        for fr in &frames {
            acc.apply(AccumOp::Accum(1.0 / layers as f32), fr, &[]);
        }
        let mut out = Surface::new(W, H, Format::Rgba8888).unwrap();
        acc.return_to(1.0, &mut out);
        out
    };
    let err = |img: &Surface<Vec<u8>>| {
        let (mut se, mut mx) = (0.0, 0f64);
        for i in 0..(W * H) as usize {
            let v = (img.pixel(i as u32 % W, i as u32 / W).unwrap() & 0xff) as f64;
            se += (v - exact[i]).powi(2);
            mx = mx.max((v - exact[i]).abs());
        }
        ((se / (W * H) as f64).sqrt(), mx)
    };
    let mut v = Vec::new();
    let (r8, m8) = err(&eight_bit());
    let t8 = time_ns(|| {
        std::hint::black_box(eight_bit());
    });
    v.push(point(
        "64 translucent layers",
        "8-bit blending",
        t8 / (W * H * layers) as f64,
        r8,
        m8,
    ));
    let (ra, ma) = err(&accum());
    let ta = time_ns(|| {
        std::hint::black_box(accum());
    });
    v.push(point(
        "64 translucent layers",
        "accumulation buffer",
        ta / (W * H * layers) as f64,
        ra,
        ma,
    ));
    v
}

/// Fog over a flat-coloured floor: per fragment from the radial eye
/// distance, per fragment from the planar eye depth, and per vertex
/// (the fogged colour interpolated), against the exact radial fog of
/// every 16×16 sample.
fn fog_points() -> Vec<Point> {
    use rasterops::fragment::{Fog, FogMode};
    let fog = Fog {
        mode: FogMode::Exp2 { density: 0.06 },
        color: [200, 210, 230, 255],
        ..Default::default()
    };
    let base = [40u8, 120, 60, 255];
    let p = proj();
    // A tessellated floor y = −1; varyings: radial distance, planar depth,
    // and the per-vertex fogged colour (3).
    let (cols, rows, s, far) = (16usize, 32usize, 60.0f64, -120.0f64);
    let zg = |k: usize| -0.6 + (far + 0.6) * (k as f64 / rows as f64).powi(2);
    let xg = |j: usize| -s + 2.0 * s * j as f64 / cols as f64;
    let vert = |x: f64, z: f64| {
        let d = (x * x + 1.0 + z * z).sqrt() as f32;
        let c = fog.apply(base, d);
        Vertex::new(
            p.apply([x as f32, -1.0, z as f32, 1.0]),
            [d, -z as f32, c[0] as f32, c[1] as f32, c[2] as f32],
        )
    };
    let mut mesh: Vec<Vertex<5>> = Vec::new();
    for k in 0..rows {
        for j in 0..cols {
            let q = [
                vert(xg(j), zg(k)),
                vert(xg(j + 1), zg(k)),
                vert(xg(j + 1), zg(k + 1)),
                vert(xg(j), zg(k + 1)),
            ];
            mesh.extend_from_slice(&[q[0], q[1], q[2], q[0], q[2], q[3]]);
        }
    }
    let truth: Vec<[f64; 3]> = (0..W * H)
        .map(|i| {
            let (x, y) = ((i % W) as f64, (i / W) as f64);
            let mut acc = [0.0; 3];
            for j in 0..SS {
                for k in 0..SS {
                    let d = ray(x + (k as f64 + 0.5) / SS as f64, y + (j as f64 + 0.5) / SS as f64);
                    let c = if d[1] < 0.0 {
                        let t = -1.0 / d[1];
                        let (px, pz) = (d[0] * t, d[2] * t);
                        if px.abs() <= s && (far..=-0.6).contains(&pz) {
                            let dist = (px * px + 1.0 + pz * pz).sqrt();
                            let f = (-(0.06 * dist).powi(2)).exp();
                            let mix = |a: u8, b: u8| f * a as f64 + (1.0 - f) * b as f64;
                            [
                                mix(base[0], fog.color[0]),
                                mix(base[1], fog.color[1]),
                                mix(base[2], fog.color[2]),
                            ]
                        } else {
                            BG.map(|v| v as f64)[..3].try_into().unwrap()
                        }
                    } else {
                        BG.map(|v| v as f64)[..3].try_into().unwrap()
                    };
                    for q in 0..3 {
                        acc[q] += c[q];
                    }
                }
            }
            acc.map(|a| a / (SS * SS) as f64)
        })
        .collect();
    let draw = |which: usize| {
        let mut fb = Surface::new(W, H, Format::Rgba8888).unwrap();
        fb.fill(fb.bounds(), u32::from_le_bytes(BG));
        let mut rs = RasterState::new(W, H);
        let fs = match which {
            2 => FragmentState::default(),
            _ => {
                rs.fog_varying = Some(which);
                FragmentState {
                    fog: Some(fog),
                    ..Default::default()
                }
            }
        };
        draw_triangles(&mut fb, None, &mesh, &rs, &fs, |f| {
            Some(if which == 2 {
                [f.varyings[2] as u8, f.varyings[3] as u8, f.varyings[4] as u8, 255]
            } else {
                base
            })
        })
        .unwrap();
        fb
    };
    let mut v = Vec::new();
    for (which, name) in [
        (0usize, "per fragment, radial"),
        (1, "per fragment, planar"),
        (2, "per vertex"),
    ] {
        let img = draw(which);
        let (mut se, mut mx) = (0.0, 0f64);
        for i in 0..(W * H) as usize {
            let c = Format::Rgba8888.channels(img.pixel(i as u32 % W, i as u32 / W).unwrap());
            for q in 0..3 {
                let e = c[q] as f64 - truth[i][q];
                se += e * e;
                mx = mx.max(e.abs());
            }
        }
        let t = time_ns(|| {
            std::hint::black_box(draw(which));
        });
        v.push(point(
            "fog",
            name,
            t / (W * H) as f64,
            (se / (3 * W * H) as f64).sqrt(),
            mx,
        ));
    }
    v
}

/// Registers a TrueType font for the chart's text and returns its family
/// name: `CHART_FONT` if set, else DejaVu Sans where Debian and most Linux
/// distributions install it.
fn chart_font() -> Result<&'static str, Box<dyn std::error::Error>> {
    let path = std::env::var("CHART_FONT").unwrap_or_else(|_| "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".into());
    let bytes = std::fs::read(&path)
        .map_err(|e| format!("the chart needs a TrueType font: {path}: {e} (set CHART_FONT to a .ttf file)"))?;
    let family = "DejaVu Sans";
    plotters::style::register_font(family, FontStyle::Normal, Box::leak(bytes.into_boxed_slice()))
        .map_err(|_| format!("{path}: not a font plotters can read"))?;
    Ok(family)
}

/// Writes docs/speed-vs-accuracy.svg and .png from the points.
fn write_charts(points: &[Point], names: &[&str]) -> Result<(), Box<dyn std::error::Error>> {
    let font = chart_font()?;
    let measured: Vec<chart::Measured> = points
        .iter()
        .map(|p| chart::Measured {
            scene: p.scene,
            method: p.method,
            ns: p.ns_per_px,
            rms: p.rmse,
            max: p.max_err,
        })
        .collect();
    let size = chart::size(names.len());
    let svg = SVGBackend::new("docs/speed-vs-accuracy.svg", size).into_drawing_area();
    chart::draw(&svg, &measured, names, font)?;
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let png = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        chart::draw(&png, &measured, names, font)?;
    }
    image::save_buffer(
        "docs/speed-vs-accuracy.png",
        &rgb,
        size.0,
        size.1,
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(())
}

/// The points of docs/speed-vs-accuracy.csv (for `--plot`: the charts
/// redrawn without measuring again).
fn read_csv() -> Result<Vec<Point>, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string("docs/speed-vs-accuracy.csv")?;
    let leak = |s: &str| -> &'static str { Box::leak(s.to_string().into_boxed_str()) };
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        // "scene","method",numbers…: the names are quoted and may hold commas.
        let mut parts = line.split('"').filter(|s| !s.is_empty() && *s != ",");
        let (Some(scene), Some(method), Some(rest)) = (parts.next(), parts.next(), parts.next()) else {
            return Err(format!("bad CSV line: {line}").into());
        };
        let v: Vec<f64> = rest
            .trim_start_matches(',')
            .split(',')
            .map(str::parse)
            .collect::<Result<_, _>>()?;
        let [ns_per_px, psnr, rmse, max_err, flicker] = v[..] else {
            return Err(format!("bad CSV line: {line}").into());
        };
        out.push(Point {
            scene: leak(scene),
            method: leak(method),
            ns_per_px,
            psnr,
            rmse,
            max_err,
            flicker,
        });
    }
    Ok(out)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("docs")?;
    if std::env::args().any(|a| a == "--plot") {
        let points = read_csv()?;
        let mut names: Vec<&str> = Vec::new();
        for p in &points {
            if !names.contains(&p.scene) {
                names.push(p.scene);
            }
        }
        write_charts(&points, &names)?;
        println!(
            "redrew docs/speed-vs-accuracy.svg and .png from the CSV ({} points)",
            points.len()
        );
        return Ok(());
    }
    let tex = common::checker(256, 8);
    let (s0, s1) = (scenes(0.0), scenes(0.3));
    let ms = methods();
    let mut points = Vec::new();
    let total = s0.len() * (ms.len() + 2);
    let mut done = 0;
    let progress = |done: usize, what: &str| {
        let bar = "#".repeat(done * 30 / total);
        eprint!("\r[{bar:<30}] {done}/{total} {what:<40}");
    };
    // (scene, budget, largest deviation from exact trilinear) of the
    // automatic mode.
    let mut auto_rows: Vec<(&'static str, f32, u8, f64, f64)> = Vec::new();
    for (a, b) in s0.iter().zip(&s1) {
        let mut exact: Option<Surface<Vec<u8>>> = None;
        progress(done, &format!("{}: ground truth", a.name));
        let (t0, t1) = (truth(a, &tex), truth(b, &tex));
        done += 2;
        for m in &ms {
            progress(done, &format!("{}: {}", a.name, m.name));
            let (img, frags) = render(a, &tex, m);
            let (img1, _) = render(b, &tex, m);
            if m.name == "trilinear" {
                exact = Some(render(a, &tex, m).0);
            }
            if let (Shader::Auto(e), Some(ex)) = (m.shader, &exact) {
                let worst = img
                    .bytes()
                    .iter()
                    .zip(ex.bytes())
                    .map(|(p, q)| p.abs_diff(*q))
                    .max()
                    .unwrap_or(0);
                // The speed-up from runs of the two interleaved, so that
                // the machine's drift hits both alike.
                let tri = ms.iter().find(|m| m.name == "trilinear").unwrap_or(m);
                let (ta, te) = time_pair(
                    || {
                        std::hint::black_box(render(a, &tex, m));
                    },
                    || {
                        std::hint::black_box(render(a, &tex, tri));
                    },
                );
                let f = frags.max(1) as f64;
                auto_rows.push((a.name, e, worst, ta / f, te / f));
            }
            // Time per shaded fragment.
            let time = time_ns(|| {
                std::hint::black_box(render(a, &tex, m));
            });
            let (mut se, mut max_err, mut flick) = (0.0, 0f64, 0.0);
            for y in 0..H {
                for x in 0..W {
                    let i = (y * W + x) as usize;
                    let (c0, c1) = (
                        Format::Rgba8888.channels(img.pixel(x, y).unwrap()),
                        Format::Rgba8888.channels(img1.pixel(x, y).unwrap()),
                    );
                    for k in 0..3 {
                        let e = c0[k] as f64 - t0[i][k];
                        se += e * e;
                        max_err = max_err.max(e.abs());
                        // Excess frame-to-frame change over the truth's own.
                        flick += ((c1[k] as f64 - c0[k] as f64).abs() - (t1[i][k] - t0[i][k]).abs()).max(0.0);
                    }
                }
            }
            let n = (W * H * 3) as f64;
            let rmse = (se / n).sqrt();
            points.push(Point {
                scene: a.name,
                method: m.name,
                ns_per_px: time / frags.max(1) as f64,
                psnr: 20.0 * (255.0 / rmse.max(1e-9)).log10(),
                rmse,
                max_err,
                flicker: flick / n,
            });
            done += 1;
        }
    }
    progress(total, "edges, depth, blending");
    points.extend(edge_points());
    points.extend(depth_points());
    points.extend(blend_points());
    points.extend(fog_points());
    progress(total, "done");
    eprintln!();

    // CSV of every point.
    let mut csv = String::from("scene,method,ns_per_px,psnr_db,rmse,max_abs_error,excess_flicker\n");
    for p in &points {
        csv += &format!(
            "\"{}\",\"{}\",{:.2},{:.2},{:.3},{:.1},{:.3}\n",
            p.scene, p.method, p.ns_per_px, p.psnr, p.rmse, p.max_err, p.flicker
        );
    }
    std::fs::write("docs/speed-vs-accuracy.csv", &csv)?;

    // The chart: one panel per scene, Pareto front joined.
    let mut names: Vec<&str> = s0.iter().map(|s| s.name).collect();
    names.extend([
        "edge (antialiasing)",
        "coplanar planes (depth)",
        "64 translucent layers",
        "fog",
    ]);
    let mut doc = format!(
        "# Speed against accuracy\n\nGenerated by `cargo run --release --features chart --example speed_vs_accuracy` (do not edit by hand).\n\n\
         Every texture-filtering and interpolation method of the 3D layer, on the same four scenes, against a ground truth no \
         method produced: analytic ray-surface texture coordinates (f64) for each of 16×16 samples per pixel, box filtered. \
         Time is per shaded fragment (one thread on {}; the machine is noisy, ±20 %). Error is the RMS over the image in 8-bit \
         units; excess flicker is the frame-to-frame change under a 0.3-pixel camera move beyond the truth's own.\n\n\
         ![chart](speed-vs-accuracy.png)\n\nThe same as SVG: [speed-vs-accuracy.svg](speed-vs-accuracy.svg); the numbers: \
         [speed-vs-accuracy.csv](speed-vs-accuracy.csv).\n",
        cpu_name()
    );
    for name in &names {
        let pts: Vec<&Point> = points.iter().filter(|p| p.scene == *name).collect();
        let mut front: Vec<&&Point> = pts
            .iter()
            .filter(|p| !pts.iter().any(|q| q.ns_per_px < p.ns_per_px && q.rmse < p.rmse))
            .collect();
        front.sort_by(|a, b| a.ns_per_px.partial_cmp(&b.ns_per_px).unwrap());
        doc += &format!("\n## {name}\n\n| method | ns/fragment | PSNR dB | RMS | max error | excess flicker | Pareto |\n|---|---|---|---|---|---|---|\n");
        for p in &pts {
            let on = front.iter().any(|q| q.method == p.method);
            doc += &format!(
                "| {} | {:.1} | {:.1} | {:.2} | {:.0} | {:.2} | {} |\n",
                p.method,
                p.ns_per_px,
                p.psnr,
                p.rmse,
                p.max_err,
                p.flicker,
                if on { "yes" } else { "" }
            );
        }
        let best = pts.iter().min_by(|a, b| a.rmse.partial_cmp(&b.rmse).unwrap()).unwrap();
        let cheapest_good = pts
            .iter()
            .filter(|p| p.rmse <= best.rmse * 1.1)
            .min_by(|a, b| a.ns_per_px.partial_cmp(&b.ns_per_px).unwrap())
            .unwrap();
        doc += &format!(
            "\nMost accurate here: **{}** (RMS {:.2}). Cheapest within 10 % of that: **{}** ({:.1} ns/fragment). \
             Methods off the front are beaten on both axes by a point on it.\n",
            best.method, best.rmse, cheapest_good.method, cheapest_good.ns_per_px
        );
    }
    doc += &pick_guide(&points, &s0.iter().map(|s| s.name).collect::<Vec<_>>());
    doc += "\n## The automatic mode\n\n`Textured::auto(texture, sampler, budget)` draws trilinear to within `budget` 8-bit steps of \
            exact trilinear at every pixel and channel (the bound is in its documentation and tested on every scene in \
            tests/suite/auto.rs). It spends the budget on one λ for a whole piece of a row where the piece's exact footprint \
            bounds put its λ in a narrow enough interval (no per-pixel derivatives or LOD), on one mip level for such a piece \
            where the largest difference between the two levels' samples, computed exactly once per texture, allows it, and \
            elsewhere on a brilinear band. Exact trilinear already skips, without changing a pixel, what is provably unneeded \
            (the LOD and the second level of magnified triangles and pieces, and all sampling where a triangle's or a piece's λ \
            lies in the flat tail of the mip chain, the levels that are all the texture's one average colour), so the automatic \
            mode gains only what the budget \
            buys: on the floor and the grazing quad, whose rows are long, most pieces share a λ; the tunnel and the sphere are \
            meshes of small triangles, whose spans (about six pixels) are too short to repay a piece's bound, so each triangle \
            takes the same test once, with bounds over the whole triangle, and shares one λ across its spans where they fit \
            (a triangle just too wide for that bounds its rows of four pixels or more instead). A shared λ is planned once \
            and sampled straight through the vector kernel, the triangle's coordinates proven inside the fixed-point range \
            once rather than tested every span. Budgets too tight for a brilinear band (below about 15/255 on the \
            checker, whose levels lie up to 99 steps apart) take a model of each span's λ instead: two lines whose \
            larger is within a proven distance of the exact λ at every pixel (`SpanIn::lod_line`, about 0.01 on the \
            tunnel), computed from the span's ends without per-pixel derivatives; the span then samples at the middle \
            of the model's interval where that is narrow enough, else at the model's λ at each pixel, straight through \
            the vector kernel. Times are as noisy as the \
            rest of this page; `cargo run --release --example perf` pairs the same comparison on the perf floor and the \
            tunnel.\n\n\
            | scene | budget | largest deviation from exact | ns/fragment | exact trilinear ns/fragment (same run, interleaved) | speed-up |\n|---|---|---|---|---|---|\n";
    for &(scene, e, worst, ta, te) in &auto_rows {
        doc += &format!(
            "| {scene} | {e}/255 | {worst}/255 | {ta:.1} | {te:.1} | {:.2}× |\n",
            te / ta
        );
    }
    write_charts(&points, &names)?;
    std::fs::write("docs/ACCURACY.md", doc)?;
    println!(
        "wrote docs/speed-vs-accuracy.svg, docs/speed-vs-accuracy.csv, docs/ACCURACY.md ({} points)",
        points.len()
    );
    Ok(())
}

/// The CPU the times were taken on, as Linux names it (with its vector
/// extensions), else "this machine".
fn cpu_name() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |key: &str| {
        info.lines()
            .find(|l| l.starts_with(key))
            .and_then(|l| l.split(':').nth(1))
            .map(|v| v.trim().to_string())
    };
    match field("model name") {
        Some(name) => {
            let flags = field("flags").unwrap_or_default();
            let has = |f: &str| flags.split_whitespace().any(|x| x == f);
            let isa = if has("avx512f") {
                "AVX-512"
            } else if has("avx2") {
                "AVX2, no AVX-512"
            } else {
                "no AVX2"
            };
            format!("{name}, {isa}")
        }
        None => "this machine".to_string(),
    }
}
