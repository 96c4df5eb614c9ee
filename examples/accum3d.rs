//! Motion blur and depth of field in 3D through the accumulation buffer:
//! the lecture's uses, on rendered frames. Left: a spinning, moving cube
//! accumulated over 16 instants. Right: three spheres at different depths,
//! the camera jittered over a lens aperture around a fixed focal point, so
//! that only the middle sphere stays sharp. Writes out/accum3d.png.
//!
//! cargo run --release --example accum3d

mod common;

use common::sphere;
use rasterops::fragment::{AccumBuffer, AccumOp, DepthFormat, DepthState, DepthStencil, FragmentState};
use rasterops::raster::math::{dot, normalize, sub};
use rasterops::raster::shade::{blinn_phong, Material};
use rasterops::raster::{draw_triangles, Cull, Mat4, RasterState, Vertex};
use rasterops::texture::to_rgba8;
use rasterops::{blit, BlitOptions, Format, Surface};

const W: u32 = 256;

fn cube(m: &Mat4, mvp: &Mat4) -> Vec<Vertex<6>> {
    // Six faces, two triangles each; varyings: world normal, colour.
    let faces: [([f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.9, 0.2, 0.2]),
        ([-1.0, 0.0, 0.0], [0.2, 0.9, 0.2]),
        ([0.0, 1.0, 0.0], [0.2, 0.3, 0.9]),
        ([0.0, -1.0, 0.0], [0.9, 0.9, 0.2]),
        ([0.0, 0.0, 1.0], [0.9, 0.2, 0.9]),
        ([0.0, 0.0, -1.0], [0.2, 0.9, 0.9]),
    ];
    let mut out = Vec::new();
    for (n, c) in faces {
        // Two axes orthogonal to n.
        let a = if n[0] != 0.0 { [0.0, 1.0, 0.0] } else { [1.0, 0.0, 0.0] };
        let b = rasterops::raster::math::cross(n, a);
        let corner = |s: f32, t: f32| {
            [
                n[0] + s * a[0] + t * b[0],
                n[1] + s * a[1] + t * b[1],
                n[2] + s * a[2] + t * b[2],
            ]
        };
        let q = [
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        ];
        let wn = m.apply([n[0], n[1], n[2], 0.0]);
        for &i in &[0usize, 1, 2, 0, 2, 3] {
            let p = q[i];
            out.push(Vertex::new(
                mvp.apply([p[0], p[1], p[2], 1.0]),
                [wn[0], wn[1], wn[2], c[0], c[1], c[2]],
            ));
        }
    }
    out
}

/// A cleared frame, its depth plane, back-face culling and the depth test.
fn frame_target() -> (Surface<Vec<u8>>, DepthStencil, RasterState, FragmentState) {
    let mut fb = Surface::new(W, W, Format::Rgba8888).unwrap();
    fb.fill(fb.bounds(), u32::from_le_bytes([25, 25, 35, 255]));
    let ds = DepthStencil::new(W, W, DepthFormat::D24S8, false).unwrap();
    let mut rs = RasterState::new(W, W);
    rs.cull = Cull::Back;
    let fs = FragmentState {
        depth: Some(DepthState::default()),
        ..Default::default()
    };
    (fb, ds, rs, fs)
}

fn frame_cube(t: f32) -> Surface<Vec<u8>> {
    let proj = Mat4::perspective(0.9, 1.0, 0.5, 30.0);
    let view = Mat4::look_at([0.0, 1.5, 7.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let model = Mat4::translate([-1.5 + 3.0 * t, 0.0, 0.0]).mul(&Mat4::rotate(2.5 * t, [0.3, 1.0, 0.2]));
    let verts = cube(&model, &proj.mul(&view).mul(&model));
    let (mut fb, mut ds, rs, fs) = frame_target();
    let light = normalize([0.4, 0.8, 0.6]);
    draw_triangles(&mut fb, Some(&mut ds), &verts, &rs, &fs, |f| {
        let v = f.varyings;
        let n = normalize([v[0], v[1], v[2]]);
        let i = 0.25 + 0.75 * dot(n, light).max(0.0);
        Some(to_rgba8([v[3] * i, v[4] * i, v[5] * i, 1.0]))
    })
    .unwrap();
    fb
}

fn frame_spheres(eye: [f32; 3], focus: [f32; 3]) -> Surface<Vec<u8>> {
    let proj = Mat4::perspective(0.7, 1.0, 0.5, 40.0);
    let view = Mat4::look_at(eye, focus, [0.0, 1.0, 0.0]);
    let vp = proj.mul(&view);
    let (mut fb, mut ds, rs, fs) = frame_target();
    let m = Material {
        ambient: 0.15,
        diffuse: 0.75,
        specular: 0.4,
        shininess: 30.0,
    };
    for (pos, col) in [
        ([-1.8f32, 0.0, 3.0], [0.9f32, 0.3, 0.2]),
        ([0.0, 0.0, 0.0], [0.3, 0.8, 0.3]),
        ([1.8, 0.0, -6.0], [0.3, 0.4, 0.9]),
    ] {
        let model = Mat4::translate(pos);
        let verts: Vec<Vertex<8>> = sphere(0.9, 32, 16, &vp.mul(&model))
            .into_iter()
            .map(|mut v| {
                v.varyings[0] += pos[0];
                v.varyings[1] += pos[1];
                v.varyings[2] += pos[2];
                v
            })
            .collect();
        draw_triangles(&mut fb, Some(&mut ds), &verts, &rs, &fs, |f| {
            let v = f.varyings;
            let i = blinn_phong(
                normalize([v[3], v[4], v[5]]),
                normalize([0.4, 0.8, 0.6]),
                normalize(sub(eye, [v[0], v[1], v[2]])),
                &m,
            );
            Some(to_rgba8([col[0] * i, col[1] * i, col[2] * i, 1.0]))
        })
        .unwrap();
    }
    fb
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    // Motion blur: 16 instants of the exposure.
    let mut acc = AccumBuffer::new(W, W)?;
    let n = 16;
    for k in 0..n {
        acc.apply(
            AccumOp::Accum(1.0 / n as f32),
            &frame_cube(k as f32 / n as f32 * 0.6),
            &[],
        );
    }
    let mut blur = Surface::new(W, W, Format::Rgba8888)?;
    acc.return_to(1.0, &mut blur);
    // Depth of field: the eye moves over a disc of radius 0.35, always
    // looking at the middle sphere (the focal point).
    acc.clear([0.0; 4]);
    let lens = 24;
    for k in 0..lens {
        let a = k as f32 * 2.399_963; // golden-angle spiral over the disc
        let r = 0.35 * ((k as f32 + 0.5) / lens as f32).sqrt();
        let eye = [
            r * rasterops::raster::math::cos(a),
            0.6 + r * rasterops::raster::math::sin(a),
            8.0,
        ];
        acc.apply(
            AccumOp::Accum(1.0 / lens as f32),
            &frame_spheres(eye, [0.0, 0.0, 0.0]),
            &[],
        );
    }
    let mut dof = Surface::new(W, W, Format::Rgba8888)?;
    acc.return_to(1.0, &mut dof);
    let mut sheet = Surface::new(2 * W + 8, W, Format::Rgba8888)?;
    sheet.fill(sheet.bounds(), 0xff00_0000);
    blit::copy(&blur, blur.bounds(), &mut sheet, 0, 0, &BlitOptions::new())?;
    blit::copy(&dof, dof.bounds(), &mut sheet, W as i32 + 8, 0, &BlitOptions::new())?;
    sheet.save_png("out/accum3d.png", None)?;
    println!("wrote out/accum3d.png (motion blur, depth of field)");
    Ok(())
}
