//! The accumulation buffer's uses from the lecture, each a panel of
//! out/accum.png (left to right): jittered full-scene antialiasing, motion
//! blur, depth of field, and an image filter (a 3x3 box blur by shifted
//! accumulation).
//!
//! cargo run --release --example accum

mod common;

use common::{draw_triangle, star, Tri};
use rasterops::fragment::{AccumBuffer, AccumOp, FragmentState, Multisample};
use rasterops::{blit, BlitOptions, Format, Surface};

const W: u32 = 200;
const H: u32 = 200;

/// One pass: triangles drawn with one sample per pixel, shifted by `shift`.
fn pass(tris: &[(Tri, [u8; 4])], shift: (f32, f32)) -> Surface<Vec<u8>> {
    let mut ms = Multisample::new(W, H, 1, Format::Rgba8888).unwrap();
    ms.clear([16, 16, 32, 255]);
    for (t, c) in tris {
        draw_triangle(&mut ms, t, *c, &FragmentState::default(), shift);
    }
    let mut out = Surface::new(W, H, Format::Rgba8888).unwrap();
    ms.resolve(&mut out).unwrap();
    out
}

fn colored(tris: Vec<Tri>, a: [u8; 4], b: [u8; 4]) -> Vec<(Tri, [u8; 4])> {
    tris.into_iter()
        .enumerate()
        .map(|(i, t)| (t, if i % 2 == 0 { a } else { b }))
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let yellow = [255, 230, 120, 255];
    let blue = [120, 200, 255, 255];
    let mut panels = Vec::new();

    // 1. Jittered antialiasing: 16 passes at the 16x sample positions.
    let scene = colored(star(100.0, 100.0, 90.0, 24, 0.1), yellow, blue);
    let jitter = rasterops::fragment::sample_positions(16).unwrap();
    let mut acc = AccumBuffer::new(W, H)?;
    for &(jx, jy) in jitter {
        acc.apply(AccumOp::Accum(1.0 / 16.0), &pass(&scene, (jx - 0.5, jy - 0.5)), &[]);
    }
    let mut out = Surface::new(W, H, Format::Rgba8888)?;
    acc.return_to(1.0, &mut out);
    panels.push(out);

    // 2. Motion blur: a star spinning through 12 time steps.
    acc.clear([0.0; 4]);
    for k in 0..12 {
        let s = colored(star(100.0, 100.0, 90.0, 12, 0.03 * k as f32), yellow, blue);
        acc.apply(AccumOp::Accum(1.0 / 12.0), &pass(&s, (0.0, 0.0)), &[]);
    }
    let mut out = Surface::new(W, H, Format::Rgba8888)?;
    acc.return_to(1.0, &mut out);
    panels.push(out);

    // 3. Depth of field: the lens moves over a disc; objects shift in
    // proportion to their distance from the focal plane. The small star is
    // in focus; the big one behind it blurs.
    acc.clear([0.0; 4]);
    let lens = 16;
    for k in 0..lens {
        let a = k as f32 / lens as f32 * std::f32::consts::TAU;
        let (lx, ly) = (a.cos() * 6.0, a.sin() * 6.0);
        let far: Vec<(Tri, [u8; 4])> =
            colored(star(100.0, 100.0, 95.0, 16, 0.0), [90, 90, 140, 255], [60, 60, 90, 255])
                .into_iter()
                .map(|(t, c)| (t.map(|p| (p.0 + lx, p.1 + ly)), c))
                .collect();
        let mut tris = far;
        tris.extend(colored(star(100.0, 100.0, 40.0, 10, 0.2), yellow, blue));
        acc.apply(AccumOp::Accum(1.0 / lens as f32), &pass(&tris, (0.0, 0.0)), &[]);
    }
    let mut out = Surface::new(W, H, Format::Rgba8888)?;
    acc.return_to(1.0, &mut out);
    panels.push(out);

    // 4. An image filter: the aliased star blurred by 9 shifted copies.
    let sharp = pass(&scene, (0.0, 0.0));
    acc.clear([0.0; 4]);
    for dy in -1..=1 {
        for dx in -1..=1 {
            let mut shifted = Surface::new(W, H, Format::Rgba8888)?;
            shifted.fill(shifted.bounds(), u32::from_le_bytes([16, 16, 32, 255]));
            blit::copy(&sharp, sharp.bounds(), &mut shifted, dx, dy, &BlitOptions::new())?;
            acc.apply(AccumOp::Accum(1.0 / 9.0), &shifted, &[]);
        }
    }
    let mut out = Surface::new(W, H, Format::Rgba8888)?;
    acc.return_to(1.0, &mut out);
    panels.push(out);

    let mut sheet = Surface::new(4 * W + 30, H, Format::Rgba8888)?;
    sheet.fill(sheet.bounds(), 0xff00_0000);
    for (i, p) in panels.iter().enumerate() {
        blit::copy(
            p,
            p.bounds(),
            &mut sheet,
            i as i32 * (W as i32 + 10),
            0,
            &BlitOptions::new(),
        )?;
    }
    sheet.save_png("out/accum.png", None)?;
    println!("wrote out/accum.png (jittered AA, motion blur, depth of field, 3x3 filter)");
    Ok(())
}
