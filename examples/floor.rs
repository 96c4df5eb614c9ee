//! The lecture's textured floor receding to the horizon, under every
//! filter side by side (out/floor_filters.png), and affine against
//! perspective-correct interpolation (out/floor_interpolation.png).
//!
//! cargo run --release --example floor

mod common;

use common::{checker, draw_floor, Font};
use rasterops::raster::Interpolation;
use rasterops::texture::{Filter, Sampler};
use rasterops::{blit, BlitOptions, Format, MonoOptions, Surface};

fn sheet(panels: &[(String, Surface<Vec<u8>>)], cols: u32, path: &str) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = (panels[0].1.width(), panels[0].1.height());
    let rows = (panels.len() as u32).div_ceil(cols);
    let mut s = Surface::new(cols * (w + 6), rows * (h + 6), Format::Rgba8888)?;
    s.fill(s.bounds(), 0xff00_0000);
    let font = Font::new(2);
    for (i, (name, p)) in panels.iter().enumerate() {
        let (x, y) = ((i as u32 % cols) * (w + 6), (i as u32 / cols) * (h + 6));
        blit::copy(p, p.bounds(), &mut s, x as i32, y as i32, &BlitOptions::new())?;
        font.draw(
            &mut s,
            x as i32 + 4,
            y as i32 + 4,
            name,
            &MonoOptions::opaque(0xffff_ffff, 0xff00_0000),
        );
    }
    s.save_png(path, None)?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let (w, h) = (320u32, 240u32);
    let tex = checker(256, 16);
    let filters = [
        ("NEAREST", Filter::Nearest),
        ("LINEAR", Filter::Linear),
        ("NEAREST MIPMAP NEAREST", Filter::NearestMipmapNearest),
        ("LINEAR MIPMAP NEAREST", Filter::LinearMipmapNearest),
        ("NEAREST MIPMAP LINEAR", Filter::NearestMipmapLinear),
        ("LINEAR MIPMAP LINEAR", Filter::LinearMipmapLinear),
    ];
    let mut panels: Vec<(String, Surface<Vec<u8>>)> = filters
        .iter()
        .map(|(n, f)| {
            (
                n.to_string(),
                draw_floor(w, h, &tex, &Sampler::with_filter(*f), Interpolation::Perspective),
            )
        })
        .collect();
    let aniso = Sampler {
        max_anisotropy: 16.0,
        ..Sampler::default()
    };
    panels.push((
        "ANISOTROPIC 16X".into(),
        draw_floor(w, h, &tex, &aniso, Interpolation::Perspective),
    ));
    sheet(&panels, 4, "out/floor_filters.png")?;

    let tri = Sampler::default();
    let interp = vec![
        (
            "AFFINE".to_string(),
            draw_floor(w, h, &tex, &tri, Interpolation::Affine),
        ),
        (
            "PERSPECTIVE EVERY 16".to_string(),
            draw_floor(w, h, &tex, &tri, Interpolation::PerspectiveEvery(16)),
        ),
        (
            "PERSPECTIVE".to_string(),
            draw_floor(w, h, &tex, &tri, Interpolation::Perspective),
        ),
    ];
    sheet(&interp, 3, "out/floor_interpolation.png")?;
    println!("wrote out/floor_filters.png out/floor_interpolation.png");
    Ok(())
}
