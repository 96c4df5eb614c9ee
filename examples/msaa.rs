//! 1x against 4x multisampling against 16x16 supersampling, on a star of
//! thin triangles; writes out/msaa.png (three panels, left to right) and
//! prints each method's mean error against the supersampled reference.
//!
//! cargo run --release --example msaa

mod common;

use common::{draw_triangle, star};
use rasterops::fragment::{downsample, FragmentState, Multisample};
use rasterops::{blit, BlitOptions, Format, Surface};

fn render(w: u32, h: u32, samples: u32, scale: f32) -> Multisample {
    let mut ms = Multisample::new(w, h, samples, Format::Rgba8888).unwrap();
    ms.clear([16, 16, 32, 255]);
    for (i, t) in star(
        w as f32 / 2.0 / scale,
        h as f32 / 2.0 / scale,
        0.45 * h as f32 / scale,
        24,
        0.1,
    )
    .iter()
    .enumerate()
    {
        let t = t.map(|p| (p.0 * scale, p.1 * scale));
        let c = if i % 2 == 0 {
            [255, 230, 120, 255]
        } else {
            [120, 200, 255, 255]
        };
        draw_triangle(&mut ms, &t, c, &FragmentState::default(), (0.0, 0.0));
    }
    ms
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let (w, h) = (200u32, 200u32);
    let mut panels = Vec::new();
    for samples in [1u32, 4] {
        let ms = render(w, h, samples, 1.0);
        let mut out = Surface::new(w, h, Format::Rgba8888)?;
        ms.resolve(&mut out)?;
        panels.push(out);
    }
    // Reference: 16x16 supersampling (render 16 times larger, box filter).
    let big = render(w * 16, h * 16, 1, 16.0);
    let mut big_s = Surface::new(w * 16, h * 16, Format::Rgba8888)?;
    big.resolve(&mut big_s)?;
    let mut reference = Surface::new(w, h, Format::Rgba8888)?;
    downsample(&big_s, &mut reference, 16, 16)?;
    for (name, p) in ["1x", "4x MSAA"].iter().zip(&panels) {
        let err: f64 = p
            .bytes()
            .iter()
            .zip(reference.bytes())
            .map(|(a, b)| a.abs_diff(*b) as f64)
            .sum::<f64>()
            / p.bytes().len() as f64;
        println!("{name}: mean abs error against 16x16 supersampling {err:.2} (8-bit units)");
    }
    let mut sheet = Surface::new(3 * w + 20, h, Format::Rgba8888)?;
    sheet.fill(sheet.bounds(), 0xff00_0000);
    for (i, p) in panels.iter().chain(std::iter::once(&reference)).enumerate() {
        blit::copy(
            p,
            p.bounds(),
            &mut sheet,
            i as i32 * (w as i32 + 10),
            0,
            &BlitOptions::new(),
        )?;
    }
    sheet.save_png("out/msaa.png", None)?;
    println!("wrote out/msaa.png (1x, 4x MSAA, 16x16 supersampled reference)");
    Ok(())
}
