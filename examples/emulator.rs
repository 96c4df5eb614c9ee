//! The shape of an emulator: the guest's video memory is the caller's own
//! `Vec<u8>`; the guest is in an 8 bpp palette mode (VGA mode 13h-like,
//! 320x200, stride 320); text is blitted by colour expansion from a 1 bpp
//! font; a mouse cursor is drawn with XOR and erased by drawing it again.
//! The display side converts the palette frame to RGB565, as a host
//! framebuffer would get it, and writes out/emulator.png.
//!
//! cargo run --release --example emulator

mod common;

use common::Font;
use rasterops::{blit, BlitOptions, Format, MonoOptions, Rect, Rop, Surface};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    // Guest VRAM: 64 KiB, as the guest sees it. We never copy it.
    let mut vram = vec![0u8; 65_536];
    // A 16-entry palette (guest DAC registers), as straight ARGB.
    let palette: Vec<u32> = (0..16u32)
        .map(|i| {
            let hi = if i & 8 != 0 { 0x55 } else { 0 };
            let c = |bit: u32| if i & bit != 0 { 0xaa + hi } else { hi };
            0xff00_0000 | c(4) << 16 | c(2) << 8 | c(1)
        })
        .collect();
    let font = Font::new(1);
    let (cw, ch) = font.cell();
    {
        let mut screen = Surface::from_bytes(&mut vram[..], 320, 200, 320, Format::Index8)?;
        screen.fill(screen.bounds(), 1); // blue background
        screen.fill(Rect::new(0, 0, 320, ch + 2), 7); // title bar
        font.draw(&mut screen, 2, 1, "GUEST OS 1.0", &MonoOptions::opaque(0, 7));
        let text = [
            "C:> DIR",
            "AUTOEXEC BAT",
            "CONFIG   SYS",
            "GAMES    DIR",
            "C:> SCROLL TEST",
        ];
        for (i, line) in text.iter().enumerate() {
            font.draw(
                &mut screen,
                4,
                12 + i as i32 * (ch as i32 + 2),
                line,
                &MonoOptions::transparent(15),
            );
        }
        // The guest scrolls its text area up by one line (overlapping copy).
        let area = Rect::new(0, 12, 320, 188);
        screen.copy_within(
            Rect::new(0, 12 + ch as i32 + 2, 320, 188 - ch - 2),
            area.x,
            area.y,
            &BlitOptions::new(),
        )?;
        font.draw(
            &mut screen,
            4,
            12 + 4 * (ch as i32 + 2),
            "C:> _",
            &MonoOptions::opaque(14, 1),
        );
        let _ = cw;
    }

    // The cursor: a 1 bpp arrow, drawn with XOR so that drawing it twice
    // restores the screen exactly (indices XOR, so any palette works).
    let arrow: [u8; 10] = [0x80, 0xc0, 0xe0, 0xf0, 0xf8, 0xfc, 0xf0, 0xd8, 0x8c, 0x06];
    let cursor = Surface::from_bytes(&arrow[..], 8, 10, 1, Format::Index1Msb)?;
    let xor = MonoOptions::transparent(0x0f).rop(Rop::XOR);
    let before = vram.clone();
    {
        let mut screen = Surface::from_bytes(&mut vram[..], 320, 200, 320, Format::Index8)?;
        blit::expand_mono(&cursor, cursor.bounds(), &mut screen, 150, 60, &xor)?;
        blit::expand_mono(&cursor, cursor.bounds(), &mut screen, 150, 60, &xor)?;
    }
    assert_eq!(vram, before, "XOR cursor did not erase exactly");
    // Leave it drawn for the picture, near the right edge (clipped there).
    {
        let mut screen = Surface::from_bytes(&mut vram[..], 320, 200, 320, Format::Index8)?;
        blit::expand_mono(&cursor, cursor.bounds(), &mut screen, 150, 60, &xor)?;
        blit::expand_mono(&cursor, cursor.bounds(), &mut screen, 316, 190, &xor)?;
    }

    // Display: palette frame to a host RGB565 big-endian framebuffer (the
    // byte order of, say, a big-endian guest's host surface), then PNG.
    let screen = Surface::from_bytes(&vram[..], 320, 200, 320, Format::Index8)?;
    let mut host = Surface::new(320, 200, Format::Rgb565Be)?;
    blit::copy(
        &screen,
        screen.bounds(),
        &mut host,
        0,
        0,
        &BlitOptions::new().palette(&palette),
    )?;
    host.save_png("out/emulator.png", None)?;
    println!("wrote out/emulator.png (XOR cursor drawn and erased exactly)");
    Ok(())
}
