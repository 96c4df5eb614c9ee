//! The demo: writes out/*.png showing the 16 write modes, ROP3 pattern
//! fills, overlapped scrolling and mono glyph expansion.
//!
//! cargo run --release --example demo

mod common;

use common::Font;
use rasterops::{blit, BlitOptions, Brush, Format, MonoOptions, Rect, Rop, Rop3, Surface};

/// Source pattern: vertical colour bars. Destination: a disc on a
/// horizontal gradient. Both XRGB8888.
fn sources(w: u32, h: u32) -> (Surface<Vec<u8>>, Surface<Vec<u8>>) {
    let mut s = Surface::new(w, h, Format::Xrgb8888).unwrap();
    let mut d = Surface::new(w, h, Format::Xrgb8888).unwrap();
    let bars = [0xff0000, 0x00ff00, 0x0000ff, 0xffff00, 0xffffff, 0x000000];
    for (i, c) in bars.iter().enumerate() {
        let bw = w / bars.len() as u32 + 1;
        s.fill(Rect::new(i as i32 * bw as i32, 0, bw, h), *c);
    }
    for y in 0..h {
        for x in 0..w {
            let (cx, cy) = (x as i32 - w as i32 / 2, y as i32 - h as i32 / 2);
            let inside = cx * cx + cy * cy < (h as i32 * h as i32) / 7;
            let g = y * 255 / h;
            d.set_pixel(x, y, if inside { 0x00c0_40c0 } else { g << 16 | (255 - g) });
        }
    }
    (s, d)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let font = Font::new(2);
    let label = MonoOptions::opaque(0x00ff_ffff, 0x0000_0000);

    // 1. The 16 modes: each cell is rop(S, D) of the same two patterns.
    let (cw, ch, pad) = (120u32, 90u32, 24u32);
    let (s, d) = sources(cw, ch);
    let mut grid = Surface::new(4 * (cw + 8) + 8, 4 * (ch + pad) + 8, Format::Xrgb8888)?;
    grid.fill(grid.bounds(), 0x0030_3030);
    for code in 0..16u8 {
        let (gx, gy) = (
            (code % 4) as i32 * (cw + 8) as i32 + 8,
            (code / 4) as i32 * (ch + pad) as i32 + pad as i32,
        );
        blit::copy(&d, d.bounds(), &mut grid, gx, gy, &BlitOptions::new())?;
        let rop = Rop::from_code(code).unwrap();
        blit::copy(&s, s.bounds(), &mut grid, gx, gy, &BlitOptions::new().rop(rop))?;
        // X11's names, in the 3x5 font's capitals.
        const NAMES: [&str; 16] = [
            "clear",
            "and",
            "andReverse",
            "copy",
            "andInverted",
            "noop",
            "xor",
            "or",
            "nor",
            "equiv",
            "invert",
            "orReverse",
            "copyInverted",
            "orInverted",
            "nand",
            "set",
        ];
        let name = format!("GX{}", NAMES[rop.to_x11() as usize]);
        font.draw(&mut grid, gx, gy - 14, &name, &label);
    }
    grid.save_png("out/rop_modes.png", None)?;
    // Also the two inputs, so the grid can be read.
    s.save_png("out/rop_source.png", None)?;
    d.save_png("out/rop_destination.png", None)?;

    // 2. ROP3 pattern fills: an 8x8 brush, the bars as source, the disc as
    // destination, under named ternary codes.
    let mut brush_tile = Surface::new(8, 8, Format::Index1Msb)?;
    for y in 0..8 {
        for x in 0..8 {
            brush_tile.set_pixel(x, y, (x + y) / 2 % 2);
        }
    }
    let pal = [0xff00_0000, 0xffff_ffff];
    let codes = [
        ("PATCOPY", Rop3::PATCOPY),
        ("PATINVERT", Rop3::PATINVERT),
        ("MERGECOPY", Rop3::MERGECOPY),
        ("PATPAINT", Rop3::PATPAINT),
        ("CA MASKED", Rop3(0xCA)),
        ("SRCCOPY", Rop3::SRCCOPY),
        ("SRCINVERT", Rop3::SRCINVERT),
        ("B8", Rop3(0xB8)),
    ];
    let mut r3 = Surface::new(4 * (cw + 8) + 8, 2 * (ch + pad) + 8, Format::Xrgb8888)?;
    r3.fill(r3.bounds(), 0x0030_3030);
    for (i, (name, code)) in codes.iter().enumerate() {
        let (gx, gy) = (
            (i % 4) as i32 * (cw + 8) as i32 + 8,
            (i / 4) as i32 * (ch + pad) as i32 + pad as i32,
        );
        blit::copy(&d, d.bounds(), &mut r3, gx, gy, &BlitOptions::new())?;
        let brush = Brush::Tile {
            tile: brush_tile.view(brush_tile.bounds())?,
            origin: (gx, gy),
            palette: Some(&pal),
        };
        blit::copy_rop3(&s, s.bounds(), &mut r3, gx, gy, &brush, *code, &BlitOptions::new())?;
        font.draw(&mut r3, gx, gy - 14, name, &label);
    }
    r3.save_png("out/rop3_patterns.png", None)?;

    // 3. Overlapped scrolling: the same picture copied onto itself, shifted
    // diagonally, eight times (each copy overlaps its source).
    let mut sc = Surface::new(320, 200, Format::Xrgb8888)?;
    sc.fill(sc.bounds(), 0x0010_1020);
    blit::copy(&d, d.bounds(), &mut sc, 10, 10, &BlitOptions::new())?;
    font.draw(&mut sc, 14, 14, "SCROLL", &MonoOptions::transparent(0x00ff_ff00));
    for i in 1..=8 {
        sc.copy_within(
            Rect::new(10, 10, cw + 4 * i, ch + 4 * i),
            10 + 12 * i as i32 / 2,
            10 + 8 * i as i32 / 2,
            &BlitOptions::new(),
        )?;
    }
    sc.save_png("out/scroll.png", None)?;

    // 4. Mono glyph expansion: opaque, transparent, XOR, plane-masked.
    let mut gl = Surface::new(360, 120, Format::Rgb565Le)?;
    let f565 = |argb: u32| Format::Rgb565Le.from_argb(argb).unwrap();
    gl.fill(gl.bounds(), f565(0xff20_4060));
    gl.fill(Rect::new(180, 0, 180, 120), f565(0xffe0_c080));
    let big = Font::new(3);
    big.draw(
        &mut gl,
        8,
        8,
        "OPAQUE TEXT",
        &MonoOptions::opaque(f565(0xffffffff), f565(0xff000000)),
    );
    big.draw(
        &mut gl,
        8,
        38,
        "TRANSPARENT TEXT",
        &MonoOptions::transparent(f565(0xffffff00)),
    );
    let xor = MonoOptions::opaque(0xffff, 0).rop(Rop::XOR);
    big.draw(&mut gl, 8, 68, "XOR ACROSS THE EDGE", &xor);
    let masked = MonoOptions::transparent(0xffff).plane_mask(f565(0xffff0000));
    big.draw(&mut gl, 8, 98, "RED PLANE ONLY", &masked);
    gl.save_png("out/glyphs.png", None)?;

    for f in [
        "rop_modes.png (the 16 write modes)",
        "rop_source.png and out/rop_destination.png (the grid's two inputs)",
        "rop3_patterns.png (ternary modes with a pattern)",
        "scroll.png (overlapping copies)",
        "glyphs.png (colour expansion)",
    ] {
        println!("wrote out/{f}");
    }
    Ok(())
}
