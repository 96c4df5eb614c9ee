//! A Cirrus Logic GD5446-style BitBLT engine driven by register values, as
//! an emulator drives one: 4 MiB of guest video memory in a `Vec<u8>`, a
//! 640x480 screen at 16 bpp in it, and the guest's drawing done by
//! programming the engine (solid fill, colour and mono patterns, colour
//! expansion of text from system memory, overlapping copies that scroll,
//! the chip's fill-by-overlapping-copy trick, a transparent sprite). The
//! engine is examples/common/cirrus.rs; no `unsafe` anywhere. Writes
//! out/cirrus.png.
//!
//! cargo run --release --example cirrus

#[path = "common/cirrus.rs"]
mod cirrus;
mod common;

use cirrus::*;
use rasterops::{Rect, Surface};

const W: u32 = 640;
const H: u32 = 480;
const PITCH: u16 = 1280;
const BPP: usize = 2;
/// Off-screen memory for patterns and sprites, after the screen.
const OFF: u32 = 1280 * 480;

fn rgb565(r: u8, g: u8, b: u8) -> u32 {
    ((r as u32 >> 3) << 11) | ((g as u32 >> 2) << 5) | (b as u32 >> 3)
}

/// The registers of a forward blit onto rectangle `r` of the screen.
fn onto(r: Rect, mode: u8, rop: u8) -> Registers {
    let mut regs = Registers {
        mode: 0x10 | mode,
        rop,
        ..Registers::default()
    };
    rect_registers(&mut regs, r, PITCH, BPP);
    regs
}

/// `text` as rows of mono bits (MSB first), 8 pixels a character, each row
/// padded to whole dwords: what the CPU writes to the engine for a colour
/// expansion from system memory.
fn text_bits(font: &Surface<Vec<u8>>, text: &str) -> (Vec<u8>, u32) {
    let w = 8 * text.len() as u32;
    let row = (w as usize).div_ceil(8).next_multiple_of(4);
    let mut bits = vec![0u8; row * 16];
    for (i, c) in text.bytes().enumerate() {
        for y in 0..16 {
            bits[y * row + i] = font.bytes()[y * font.stride() + c as usize];
        }
    }
    (bits, w)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let mut gd = Gd5446::new(4 << 20);
    let font = common::font_8x16();
    let run = |gd: &mut Gd5446, regs: Registers, host: &[u8]| -> Result<(), BltError> {
        gd.regs = regs;
        gd.start(host)
    };
    // The desktop: a solid fill (GR33 solid fill, ROP = source).
    let desk = Registers {
        fg: rgb565(40, 90, 130),
        mode_ext: SOLID_FILL,
        ..onto(Rect::new(0, 0, W, H), 0, 0x0d)
    };
    run(&mut gd, desk, &[]).map_err(|e| format!("{e:?}"))?;
    // A colour pattern (8x8 pixels the guest put off screen) over a band.
    for y in 0..8u32 {
        for x in 0..8u32 {
            let c = if (x + y) % 8 < 4 {
                rgb565(200, 160, 60)
            } else {
                rgb565(150, 110, 30)
            };
            let a = (OFF + (y * 8 + x) * 2) as usize;
            gd.vram[a..a + 2].copy_from_slice(&(c as u16).to_le_bytes());
        }
    }
    let band = Registers {
        src_addr: OFF,
        ..onto(Rect::new(0, 440, W, 40), PATTERN, 0x0d)
    };
    run(&mut gd, band, &[]).map_err(|e| format!("{e:?}"))?;
    // A window: its frame, then a mono pattern hatch drawn transparently.
    let win = Rect::new(60, 60, 360, 240);
    let frame = Registers {
        fg: rgb565(230, 230, 225),
        mode_ext: SOLID_FILL,
        ..onto(win, 0, 0x0d)
    };
    run(&mut gd, frame, &[]).map_err(|e| format!("{e:?}"))?;
    let hatch_at = OFF + 256;
    for y in 0..8u32 {
        gd.vram[(hatch_at + y) as usize] = 0x80 >> y;
    }
    let hatch = Registers {
        src_addr: hatch_at,
        fg: rgb565(190, 190, 200),
        ..onto(Rect::new(60, 60, 360, 24), EXPAND | PATTERN | TRANSPARENT, 0x0d)
    };
    run(&mut gd, hatch, &[]).map_err(|e| format!("{e:?}"))?;
    // Text by colour expansion from system memory, a line at a time, then
    // the text area scrolled up by an overlapping forward copy.
    let lines = [
        "C:> DIR",
        "AUTOEXEC BAT       112",
        "CONFIG   SYS        96",
        "GAMES        <DIR>",
        "C:> CIRRUS BLT TEST",
    ];
    for (i, line) in lines.iter().enumerate() {
        let (bits, w) = text_bits(&font, line);
        let regs = Registers {
            fg: rgb565(20, 20, 30),
            bg: rgb565(230, 230, 225),
            ..onto(Rect::new(72, 96 + 18 * i as i32, w, 16), EXPAND | SYSTEM_SOURCE, 0x0d)
        };
        run(&mut gd, regs, &bits).map_err(|e| format!("{e:?}"))?;
    }
    let mut scroll = onto(Rect::new(72, 96, 336, 18 * 5), 0, 0x0d);
    scroll.src_addr = screen_addr(72, 96 + 18, PITCH as u32, BPP);
    scroll.src_pitch = PITCH;
    run(&mut gd, scroll, &[]).map_err(|e| format!("{e:?}"))?;
    // The chip's fill trick: one pixel, then a copy of the row onto itself
    // one pixel on, which replicates it (the chip reads what it wrote).
    let y = 300;
    let a = screen_addr(60, y, PITCH as u32, BPP) as usize;
    gd.vram[a..a + 2].copy_from_slice(&(rgb565(200, 40, 40) as u16).to_le_bytes());
    for dy in 0..4 {
        let mut line = onto(Rect::new(61, (y + dy) as i32, 359, 1), 0, 0x0d);
        line.src_addr = screen_addr(60, y + dy, PITCH as u32, BPP);
        if dy > 0 {
            // Then each row from the one above it, as a taller fill.
            line = onto(Rect::new(60, (y + dy) as i32, 360, 1), 0, 0x0d);
            line.src_addr = screen_addr(60, y + dy - 1, PITCH as u32, BPP);
        }
        run(&mut gd, line, &[]).map_err(|e| format!("{e:?}"))?;
    }
    // A sprite off screen, drawn with its magenta pixels transparent (the
    // key compared with the ROP's result: ROP = source).
    let key = rgb565(255, 0, 255);
    let (sw, sh) = (24u32, 24u32);
    let sprite_at = OFF + 1024;
    for y in 0..sh {
        for x in 0..sw {
            let (dx, dy) = (x as i32 - 12, y as i32 - 12);
            let c = if dx * dx + dy * dy <= 100 {
                rgb565(250, 220, 40)
            } else {
                key
            };
            let a = (sprite_at + (y * sw + x) * 2) as usize;
            gd.vram[a..a + 2].copy_from_slice(&(c as u16).to_le_bytes());
        }
    }
    for i in 0..5 {
        let mut s = onto(Rect::new(460 + 30 * (i % 2), 80 + 60 * i, sw, sh), TRANSPARENT, 0x0d);
        (s.src_addr, s.src_pitch, s.key, s.key_mask) = (sprite_at, (sw * 2) as u16, key as u16, 0xffff);
        run(&mut gd, s, &[]).map_err(|e| format!("{e:?}"))?;
    }
    screen(&gd.vram, W, H, PITCH as usize, BPP).save_png("out/cirrus.png", None)?;
    println!("wrote out/cirrus.png ({W}x{H}, 16 bpp guest screen)");
    Ok(())
}
