//! Shading helpers against analytic references.

use rasterops::raster::shade::*;
use rasterops::texture::{Filter, Sampler, Texture, Wrap};

#[test]
fn bump_mapping_matches_the_displaced_surfaces_normal() {
    // Surface (u, v, d(u, v)) with d = A·sin(k·u)·cos(k·v): its normal is
    // normalize(−d_u, −d_v, 1), which the lecture's formula must give with
    // P_u = x, P_v = y, N = z.
    let (a, k) = (0.05f32, 7.0f32);
    for i in 0..50 {
        for j in 0..50 {
            let (u, v) = (i as f32 / 50.0, j as f32 / 50.0);
            let du = a * k * (k * u).cos() * (k * v).cos();
            let dv = -a * k * (k * u).sin() * (k * v).sin();
            let n = bump_normal([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], du, dv);
            let l = (du * du + dv * dv + 1.0).sqrt();
            let want = [-du / l, -dv / l, 1.0 / l];
            for c in 0..3 {
                assert!((n[c] - want[c]).abs() < 1e-5);
            }
        }
    }
}

#[test]
fn height_map_gradient_by_central_differences() {
    // A height ramp h(u) = u (red = u·255) has ∂h/∂u = 1, ∂h/∂v = 0.
    let w = 256u32;
    let t: Vec<[u8; 4]> = (0..w * 16).map(|i| [(i % w) as u8, 0, 0, 255]).collect();
    let tex = Texture::from_texels(w, 16, t).unwrap();
    let s = Sampler {
        wrap_s: Wrap::ClampToEdge,
        ..Sampler::with_filter(Filter::Linear)
    };
    let (gu, gv) = height_gradient(&tex, 0.5, 0.5, 1.0, &s);
    // One 8-bit step per texel, 256 texels per unit: 256/255.
    assert!((gu - 256.0 / 255.0).abs() < 1e-3, "{gu}");
    assert!(gv.abs() < 1e-6);
}

#[test]
fn flat_normal_map_gives_the_surface_normal() {
    let n = normal_from_map([0.5, 0.5, 1.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    assert!((n[2] - 1.0).abs() < 1e-6 && n[0].abs() < 1e-6);
    // A texel tilted towards +t tilts the normal towards the tangent.
    let t = normal_from_map([1.0, 0.5, 0.5, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    assert!((t[1] - 1.0).abs() < 1e-6);
}

#[test]
fn phong_and_blinn_phong_match_their_formulas() {
    let m = Material {
        ambient: 0.1,
        diffuse: 0.6,
        specular: 0.3,
        shininess: 20.5,
    };
    for i in 0..20 {
        let a = i as f32 * 0.07;
        let n = [0.0, 0.0, 1.0];
        let l = [a.sin(), 0.0, a.cos()];
        let v = [-(a * 0.5).sin(), 0.0, (a * 0.5).cos()];
        let nl = l[2];
        let r = [-l[0], -l[1], l[2]];
        let rv: f32 = r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
        let want = 0.1 + 0.6 * nl.max(0.0) + 0.3 * rv.max(0.0).powf(20.5);
        assert!((phong(n, l, v, &m) - want).abs() < 1e-4, "{a}");
        let h = [l[0] + v[0], l[1] + v[1], l[2] + v[2]];
        let hl = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let want_b = 0.1 + 0.6 * nl.max(0.0) + 0.3 * (h[2] / hl).max(0.0).powf(20.5);
        assert!((blinn_phong(n, l, v, &m) - want_b).abs() < 1e-4, "{a}");
    }
    // A light behind the surface: ambient only.
    assert_eq!(phong([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [0.0, 0.0, 1.0], &m), 0.1);
}

#[test]
fn built_in_shaders_match_doing_it_by_hand() {
    use rasterops::fragment::FragmentState;
    use rasterops::raster::shaders::{flat, textured};
    use rasterops::raster::*;
    use rasterops::{Format, Surface};
    let (w, h) = (32u32, 32u32);
    let mut rng = 1u32;
    let texels: Vec<[u8; 4]> = (0..64 * 64)
        .map(|_| {
            rng ^= rng << 13;
            rng ^= rng >> 17;
            rng ^= rng << 5;
            rng.to_le_bytes()
        })
        .collect();
    let mut tex = Texture::from_texels(64, 64, texels).unwrap();
    tex.generate_mipmaps(false);
    let proj = Mat4::perspective(1.0, 1.0, 0.5, 50.0);
    let c = [
        (-2.0f32, -1.0f32, -1.0f32, 0.0f32, 0.0f32),
        (2.0, -1.0, -1.0, 4.0, 0.0),
        (0.0, -1.0, -20.0, 2.0, 8.0),
    ];
    let v: Vec<Vertex<2>> = c
        .iter()
        .map(|p| Vertex::new(proj.apply([p.0, p.1, p.2, 1.0]), [p.3, p.4]))
        .collect();
    for s in [Sampler::default(), Sampler::with_filter(Filter::Nearest)] {
        let mut a = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut b = Surface::new(w, h, Format::Rgba8888).unwrap();
        let rs = RasterState::new(w, h);
        draw_triangles(&mut a, None, &v, &rs, &FragmentState::default(), textured(&tex, &s)).unwrap();
        draw_triangles(&mut b, None, &v, &rs, &FragmentState::default(), |f| {
            let (dx, dy) = f.derivatives();
            Some(tex.sample_rgba8(f.varyings[0], f.varyings[1], [dx[0], dx[1], dy[0], dy[1]], &s))
        })
        .unwrap();
        assert_eq!(a.bytes(), b.bytes());
    }
    let mut f = Surface::new(w, h, Format::Rgba8888).unwrap();
    let n = draw_triangles(
        &mut f,
        None,
        &v,
        &RasterState::new(w, h),
        &FragmentState::default(),
        flat::<2>([1, 2, 3, 4]),
    )
    .unwrap();
    assert!(n.fragments > 0);
}

#[test]
fn reflective_shader_sees_the_face_behind_the_viewer() {
    use rasterops::fragment::FragmentState;
    use rasterops::raster::shaders::reflective;
    use rasterops::raster::*;
    use rasterops::texture::CubeMap;
    use rasterops::{Format, Surface};
    // Flat faces of six colours; a mirror facing the eye (normal +z, eye
    // on +z) reflects the ray back towards +z: the +z face's colour.
    let colors = [
        [255u8, 0, 0, 255],
        [0, 255, 0, 255],
        [0, 0, 255, 255],
        [255, 255, 0, 255],
        [255, 0, 255, 255],
        [0, 255, 255, 255],
    ];
    let faces = colors.map(|c| Texture::from_texels(4, 4, vec![c; 16]).unwrap());
    let cube = CubeMap { faces };
    let eye = [0.0f32, 0.0, 3.0];
    let proj = Mat4::perspective(0.5, 1.0, 0.5, 10.0).mul(&Mat4::look_at(eye, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
    let q = [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let v: Vec<Vertex<6>> = [0usize, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| {
            Vertex::new(
                proj.apply([q[i].0, q[i].1, 0.0, 1.0]),
                [q[i].0, q[i].1, 0.0, 0.0, 0.0, 1.0],
            )
        })
        .collect();
    let (w, h) = (16u32, 16u32);
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let s = Sampler::with_filter(Filter::Nearest);
    draw_triangles(
        &mut fb,
        None,
        &v,
        &RasterState::new(w, h),
        &FragmentState::default(),
        reflective(&cube, eye, &s),
    )
    .unwrap();
    assert_eq!(fb.pixel(w / 2, h / 2), Some(u32::from_le_bytes(colors[4])));
}

#[test]
fn bump_lit_with_a_flat_height_map_is_plain_blinn_phong() {
    use rasterops::fragment::FragmentState;
    use rasterops::raster::math::{normalize, sub};
    use rasterops::raster::shaders::bump_lit;
    use rasterops::raster::*;
    use rasterops::{Format, Surface};
    let flat = Texture::from_texels(8, 8, vec![[128, 0, 0, 255]; 64]).unwrap();
    let s = Sampler::with_filter(Filter::Linear);
    let m = Material {
        ambient: 0.1,
        diffuse: 0.7,
        specular: 0.2,
        shininess: 10.0,
    };
    let (light, eye) = ([0.3f32, 0.8, 0.5], [0.0f32, 0.0, 3.0]);
    let proj = Mat4::perspective(0.6, 1.0, 0.5, 10.0).mul(&Mat4::look_at(eye, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
    let q = [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let v: Vec<Vertex<8>> = [0usize, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| {
            Vertex::new(
                proj.apply([q[i].0, q[i].1, 0.0, 1.0]),
                [q[i].0, q[i].1, 0.0, 0.0, 0.0, 1.0, 0.5, 0.5],
            )
        })
        .collect();
    let (w, h) = (16u32, 16u32);
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut expect = Vec::new();
    let mut shader = bump_lit(&flat, &s, 1.0, light, eye, m, [1.0, 0.5, 0.25]);
    draw_triangles(
        &mut fb,
        None,
        &v,
        &RasterState::new(w, h),
        &FragmentState::default(),
        |f| {
            let c = shader(f)?;
            let p = [f.varyings[0], f.varyings[1], f.varyings[2]];
            let i = blinn_phong([0.0, 0.0, 1.0], normalize(light), normalize(sub(eye, p)), &m);
            expect.push((c, i));
            Some(c)
        },
    )
    .unwrap();
    assert!(!expect.is_empty());
    for (c, i) in expect {
        assert!((c[0] as f32 - (i * 255.0).min(255.0)).abs() <= 1.0, "{c:?} vs {i}");
    }
}

#[test]
fn magnified_triangles_skip_the_lod_without_changing_a_pixel() {
    use rasterops::fragment::FragmentState;
    use rasterops::raster::shaders::textured;
    use rasterops::raster::*;
    use rasterops::{Format, Surface};
    // A small texture stretched over a near quad: magnified everywhere, so
    // the built-in shader takes its no-LOD path; the by-hand shader always
    // computes derivatives. The images must be identical.
    let texels: Vec<[u8; 4]> = (0..16 * 16)
        .map(|i| [(i * 7) as u8, (i * 13) as u8, (i * 29) as u8, 255])
        .collect();
    let mut tex = Texture::from_texels(16, 16, texels).unwrap();
    tex.generate_mipmaps(false);
    let proj = Mat4::perspective(1.0, 1.0, 0.5, 50.0);
    let q = [
        (-1.0f32, -1.0f32, -2.0f32, 0.0f32, 0.0f32),
        (1.0, -1.0, -2.5, 1.0, 0.0),
        (1.0, 1.0, -2.5, 1.0, 1.0),
        (-1.0, 1.0, -2.0, 0.0, 1.0),
    ];
    let v: Vec<Vertex<2>> = [0usize, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| Vertex::new(proj.apply([q[i].0, q[i].1, q[i].2, 1.0]), [q[i].3, q[i].4]))
        .collect();
    let (w, h) = (128u32, 128u32);
    let s = Sampler::default();
    let (mut a, mut b) = (
        Surface::new(w, h, Format::Rgba8888).unwrap(),
        Surface::new(w, h, Format::Rgba8888).unwrap(),
    );
    let mut magnified = true;
    draw_triangles(
        &mut a,
        None,
        &v,
        &RasterState::new(w, h),
        &FragmentState::default(),
        textured(&tex, &s),
    )
    .unwrap();
    draw_triangles(
        &mut b,
        None,
        &v,
        &RasterState::new(w, h),
        &FragmentState::default(),
        |f| {
            let (dx, dy) = f.derivatives();
            magnified &= tex.lod(dx[0], dx[1], dy[0], dy[1], &s) <= 0.0;
            Some(tex.sample_rgba8(f.varyings[0], f.varyings[1], [dx[0], dx[1], dy[0], dy[1]], &s))
        },
    )
    .unwrap();
    assert!(magnified, "the scene should be magnified everywhere");
    assert_eq!(a.bytes(), b.bytes());
}
