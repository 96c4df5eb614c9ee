//! The shape of a GUI toolkit: windows are their own surfaces, composited
//! back to front onto the screen; a window's content scrolls with an
//! overlapping copy; a sprite is drawn with a colour key; a rubber-band
//! selection is drawn with XOR and erased by drawing it again.
//! Writes out/gui.png.
//!
//! cargo run --release --example gui

mod common;

use common::Font;
use rasterops::{blit, BlitOptions, Format, KeyRule, MonoOptions, Rect, Rop, StorageMut, Surface};

fn window(w: u32, h: u32, title: &str, body: u32, font: &Font) -> Surface<Vec<u8>> {
    let mut s = Surface::new(w, h, Format::Xrgb8888).unwrap();
    s.fill(s.bounds(), 0x0080_8080); // frame
    s.fill(Rect::new(2, 2, w - 4, 16), 0x0000_0080); // title bar
    font.draw(&mut s, 6, 5, title, &MonoOptions::transparent(0x00ff_ffff));
    s.fill(Rect::new(2, 20, w - 4, h - 22), body);
    s
}

/// An XOR rectangle outline: four thin fills.
fn rubber_band<C: StorageMut>(s: &mut Surface<C>, r: Rect) {
    let x = 0x00ff_ffff;
    s.fill_rop(Rect::new(r.x, r.y, r.w, 1), x, Rop::XOR, !0);
    s.fill_rop(Rect::new(r.x, r.bottom() as i32 - 1, r.w, 1), x, Rop::XOR, !0);
    s.fill_rop(Rect::new(r.x, r.y + 1, 1, r.h - 2), x, Rop::XOR, !0);
    s.fill_rop(Rect::new(r.right() as i32 - 1, r.y + 1, 1, r.h - 2), x, Rop::XOR, !0);
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let font = Font::new(2);
    let mut screen = Surface::new(480, 320, Format::Xrgb8888)?;
    // Desktop: a checker pattern.
    for y in (0..320).step_by(16) {
        for x in (0..480).step_by(16) {
            let c = if (x / 16 + y / 16) % 2 == 0 {
                0x0030_6060
            } else {
                0x0028_5050
            };
            screen.fill(Rect::new(x, y, 16, 16), c);
        }
    }

    // A text window whose content scrolls up by one line, overlapping.
    let mut log = window(220, 180, "LOG", 0x00ff_fff0, &font);
    for i in 0..12 {
        font.draw(
            &mut log,
            6,
            24 + i * 13,
            &format!("LINE {i}"),
            &MonoOptions::transparent(0),
        );
    }
    log.copy_within(
        Rect::new(2, 24 + 13, 216, 180 - 24 - 13 - 2),
        2,
        24,
        &BlitOptions::new(),
    )?;
    log.fill(Rect::new(2, 24 + 11 * 13, 216, 13), 0x00ff_fff0);
    font.draw(
        &mut log,
        6,
        24 + 11 * 13,
        "SCROLLED",
        &MonoOptions::transparent(0x00c0_0000),
    );

    let mut paint = window(240, 160, "PAINT", 0x00ff_ffff, &font);
    // A sprite with magenta as its transparent colour (SDL's rule: the key
    // is compared with the source pixel).
    let mut sprite = Surface::new(40, 40, Format::Xrgb8888)?;
    sprite.fill(sprite.bounds(), 0x00ff_00ff);
    sprite.fill(Rect::new(10, 0, 20, 40), 0x0020_a020);
    sprite.fill(Rect::new(0, 10, 40, 20), 0x0020_a020);
    for i in 0..4 {
        let key = BlitOptions::new().color_key(0x00ff_00ff, KeyRule::Source);
        blit::copy(&sprite, sprite.bounds(), &mut paint, 20 + i * 45, 60, &key)?;
    }

    // Composite back to front; the second window overlaps the first.
    blit::copy(&log, log.bounds(), &mut screen, 30, 40, &BlitOptions::new())?;
    blit::copy(&paint, paint.bounds(), &mut screen, 200, 110, &BlitOptions::new())?;

    // Rubber band: drawn, erased (checked exact), drawn again to show.
    let band = Rect::new(150, 80, 200, 150);
    let before = screen.bytes().to_vec();
    rubber_band(&mut screen, band);
    rubber_band(&mut screen, band);
    assert_eq!(screen.bytes(), &before[..], "XOR band did not erase exactly");
    rubber_band(&mut screen, band);

    screen.save_png("out/gui.png", None)?;
    println!("wrote out/gui.png (XOR rubber band drawn and erased exactly)");
    Ok(())
}
