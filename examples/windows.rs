//! The lecture's translucency case in 3D: an opaque wall and floor drawn
//! first, then three translucent windows, far to near with depth writes
//! off (right), near to far (wrong: the far windows are blended over the
//! near ones), and near to far with depth writes on (wrong: the far ones
//! vanish). A fourth panel shows fog over the floor, per fragment, from
//! the eye distance. Writes out/windows.png.
//!
//! cargo run --release --example windows

mod common;

use common::{checker, Font};
use rasterops::fragment::{BlendState, ColorOp, DepthFormat, DepthState, DepthStencil, Fog, FogMode, FragmentState};
use rasterops::raster::{draw_triangles, Mat4, RasterState, Vertex};
use rasterops::texture::{to_rgba8, Sampler};
use rasterops::{blit, BlitOptions, Format, MonoOptions, Surface};

const W: u32 = 300;
const H: u32 = 220;

/// A quad as two triangles; varyings: u, v, eye distance.
fn quad(mvp: &Mat4, view: &Mat4, c: [[f32; 3]; 4], uv: f32) -> Vec<Vertex<3>> {
    let uvs = [(0.0, 0.0), (uv, 0.0), (uv, uv), (0.0, uv)];
    [0usize, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| {
            let p = [c[i][0], c[i][1], c[i][2], 1.0];
            let e = view.apply(p);
            let d = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            Vertex::new(mvp.apply(p), [uvs[i].0, uvs[i].1, d])
        })
        .collect()
}

fn scene(order: &[usize], depth_write_translucent: bool, fog: bool) -> Surface<Vec<u8>> {
    let proj = Mat4::perspective(0.9, W as f32 / H as f32, 0.3, 60.0);
    let view = Mat4::look_at([1.2, 1.4, 4.0], [0.0, 0.8, -3.0], [0.0, 1.0, 0.0]);
    let mvp = proj.mul(&view);
    let mut fb = Surface::new(W, H, Format::Rgba8888).unwrap();
    fb.fill(fb.bounds(), u32::from_le_bytes([170, 200, 230, 255]));
    let mut ds = DepthStencil::new(W, H, DepthFormat::D24S8, false).unwrap();
    let rs = RasterState::new(W, H);
    let tex = checker(128, 16);
    let s = Sampler::default();
    let fog_state = fog.then_some(Fog {
        mode: FogMode::Exp2 { density: 0.09 },
        color: [170, 200, 230, 255],
        ..Default::default()
    });
    let opaque = FragmentState {
        depth: Some(DepthState::default()),
        fog: fog_state,
        ..Default::default()
    };
    let shade_tex = |f: &rasterops::raster::FragmentIn<'_, 3>| {
        let (dx, dy) = f.derivatives();
        Some(to_rgba8(tex.sample(
            f.varyings[0],
            f.varyings[1],
            [dx[0], dx[1], dy[0], dy[1]],
            &s,
        )))
    };
    // Floor and back wall (opaque, first).
    let floor = quad(
        &mvp,
        &view,
        [[-6.0, 0.0, 3.0], [6.0, 0.0, 3.0], [6.0, 0.0, -30.0], [-6.0, 0.0, -30.0]],
        12.0,
    );
    let wall = quad(
        &mvp,
        &view,
        [[-3.0, 0.0, -6.0], [3.0, 0.0, -6.0], [3.0, 3.0, -6.0], [-3.0, 3.0, -6.0]],
        3.0,
    );
    // Fog from the eye distance carried in varying 2 (radial fog).
    for q in [&floor, &wall] {
        draw_fogged(&mut fb, &mut ds, q, &rs, &opaque, &shade_tex);
    }
    if fog {
        return fb;
    }
    // Three windows at z = −4.5, −3, −1.5, red, green, blue, 50 % alpha
    // (straight alpha).
    let windows: Vec<(Vec<Vertex<3>>, [u8; 4])> = [
        (-4.5f32, [230u8, 40, 40, 128]),
        (-3.0, [40, 200, 60, 128]),
        (-1.5, [50, 80, 230, 128]),
    ]
    .iter()
    .enumerate()
    .map(|(i, &(z, c))| {
        let x = -1.6 + i as f32 * 0.9;
        (
            quad(
                &mvp,
                &view,
                [[x, 0.3, z], [x + 1.6, 0.3, z], [x + 1.6, 2.2, z], [x, 2.2, z]],
                1.0,
            ),
            c,
        )
    })
    .collect();
    let translucent = FragmentState {
        depth: Some(DepthState {
            write: depth_write_translucent,
            ..Default::default()
        }),
        color: ColorOp::Blend(BlendState::straight_over()),
        ..Default::default()
    };
    for &i in order {
        let (q, c) = &windows[i];
        draw_triangles(&mut fb, Some(&mut ds), q, &rs, &translucent, |_| Some(*c)).unwrap();
    }
    fb
}

/// Draws with per-fragment fog from the eye distance (varying 2).
fn draw_fogged(
    fb: &mut Surface<Vec<u8>>,
    ds: &mut DepthStencil,
    q: &[Vertex<3>],
    rs: &RasterState,
    state: &FragmentState,
    shade: &dyn Fn(&rasterops::raster::FragmentIn<'_, 3>) -> Option<[u8; 4]>,
) {
    // The write model's fog stage would take the window depth; applying
    // the same `Fog` to the eye distance in the shader makes it radial.
    let no_fog = FragmentState { fog: None, ..*state };
    draw_triangles(fb, Some(ds), q, rs, &no_fog, |f| {
        let c = shade(f)?;
        Some(match &state.fog {
            Some(fog) => fog.apply(c, f.varyings[2]),
            None => c,
        })
    })
    .unwrap();
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let panels = [
        ("FAR TO NEAR, DEPTH WRITES OFF", scene(&[0, 1, 2], false, false)),
        ("NEAR TO FAR, DEPTH WRITES OFF", scene(&[2, 1, 0], false, false)),
        ("NEAR TO FAR, DEPTH WRITES ON", scene(&[2, 1, 0], true, false)),
        ("FOG, EXP2, EYE DISTANCE", scene(&[], false, true)),
    ];
    let mut sheet = Surface::new(2 * (W + 6), 2 * (H + 6), Format::Rgba8888)?;
    sheet.fill(sheet.bounds(), 0xff00_0000);
    let font = Font::new(2);
    for (i, (name, p)) in panels.iter().enumerate() {
        let (x, y) = ((i as u32 % 2) * (W + 6), (i as u32 / 2) * (H + 6));
        blit::copy(p, p.bounds(), &mut sheet, x as i32, y as i32, &BlitOptions::new())?;
        font.draw(
            &mut sheet,
            x as i32 + 4,
            y as i32 + 4,
            name,
            &MonoOptions::opaque(0xffff_ffff, 0xff00_0000),
        );
    }
    sheet.save_png("out/windows.png", None)?;
    println!("wrote out/windows.png");
    Ok(())
}
