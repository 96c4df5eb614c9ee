//! A Cirrus Logic GD5446-style BitBLT engine over the guest's video memory,
//! as an emulator writes one: the guest programs the graphics-controller
//! registers, and `start` turns them into rasterops calls on a `Vec<u8>`,
//! without `unsafe`. Shared by examples/cirrus.rs and its test
//! (tests/suite/cirrus.rs), which compares it with a literal byte walk of
//! the chip.
//!
//! What is modelled (the register bits as the GD54xx data sheet and QEMU
//! name them):
//! - GR20–2E: width in bytes − 1, height − 1, pitches, start addresses
//!   (22 bits: 4 MiB);
//! - GR30: backward (0x01), source from system memory (0x04),
//!   transparency (0x08), 8/16/24/32 bpp (0x00/0x10/0x20/0x30), 8×8
//!   pattern (0x40), colour expansion (0x80);
//! - GR32: the ROP (the chip's codes, `Rop::from_cirrus`); GR33: colour
//!   expansion inversion (0x02) and solid fill (0x04);
//! - GR0/1 (and their extensions): background and foreground colours;
//!   GR34/35 the transparent colour, GR38/39 its compare mask (a 1 bit is
//!   compared; see `ColorKey::mask`).
//!
//! The chip walks video memory in address order (forward, or backward
//! from the last byte); a copy over bytes it has already written reads
//! them back, which `Walk::Forward`/`Backward` reproduce. A transparent
//! copy compares the ROP's result with the key, a pixel at a time (8 and
//! 16 bpp). Patterns are latched before the blit starts, as QEMU does.
//! Register sets the chip leaves undefined or this model does not cover
//! (backward patterns and expansions, a width that is not whole pixels,
//! rows that overlap each other, memory past the end) are refused with
//! `Unsupported`, and nothing is written.
#![allow(dead_code)]

use rasterops::blit::{self, Region, Walk};
use rasterops::{BlitOptions, Brush, Format, KeyRule, MonoOptions, Rect, Rop, Surface};

/// GR30 bits.
pub const BACKWARD: u8 = 0x01;
pub const SYSTEM_SOURCE: u8 = 0x04;
pub const TRANSPARENT: u8 = 0x08;
pub const DEPTH: u8 = 0x30;
pub const PATTERN: u8 = 0x40;
pub const EXPAND: u8 = 0x80;
/// GR33 bits.
pub const INVERT: u8 = 0x02;
pub const SOLID_FILL: u8 = 0x04;

/// The BitBLT registers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Registers {
    /// GR20/21: width in bytes, minus one (13 bits).
    pub width: u16,
    /// GR22/23: height in rows, minus one (11 bits).
    pub height: u16,
    /// GR24/25, GR26/27: pitches in bytes (13 bits).
    pub dst_pitch: u16,
    pub src_pitch: u16,
    /// GR28–2A, GR2C–2E: start addresses (22 bits); for a backward blit
    /// the last byte.
    pub dst_addr: u32,
    pub src_addr: u32,
    /// GR30, GR32, GR33.
    pub mode: u8,
    pub rop: u8,
    pub mode_ext: u8,
    /// Foreground and background colours (GR1/11/13/15, GR0/10/12/14).
    pub fg: u32,
    pub bg: u32,
    /// GR34/35 and GR38/39.
    pub key: u16,
    pub key_mask: u16,
}

/// Why a register set was refused.
#[derive(Debug, PartialEq, Eq)]
pub enum BltError {
    /// GR32 holds no ROP code the chip knows.
    UnknownRop(u8),
    /// A combination the chip leaves undefined or the model does not cover.
    Unsupported(&'static str),
    /// A rectangle the library refused (past the end of video memory).
    Library(rasterops::Error),
}

impl From<rasterops::Error> for BltError {
    fn from(e: rasterops::Error) -> Self {
        BltError::Library(e)
    }
}

pub struct Gd5446 {
    pub vram: Vec<u8>,
    pub regs: Registers,
}

/// Bytes per pixel of GR30's depth bits.
pub fn bytes_per_pixel(mode: u8) -> usize {
    match mode & DEPTH {
        0x00 => 1,
        0x10 => 2,
        0x20 => 3,
        _ => 4,
    }
}

/// The pixel format of each depth: every bit a value bit, as the chip sees
/// it (so 32 bpp is ARGB, not XRGB with a padding byte).
fn format(bpp: usize) -> Format {
    match bpp {
        1 => Format::Index8,
        2 => Format::Rgb565Le,
        3 => Format::Rgb888,
        _ => Format::Argb8888,
    }
}

impl Gd5446 {
    pub fn new(vram_bytes: usize) -> Gd5446 {
        Gd5446 {
            vram: vec![0; vram_bytes],
            regs: Registers::default(),
        }
    }

    /// Runs the BitBLT the registers describe; `host` is the data the CPU
    /// writes to the engine when the source is system memory (rows padded
    /// to whole dwords).
    pub fn start(&mut self, host: &[u8]) -> Result<(), BltError> {
        let r = self.regs;
        let rop = Rop::from_cirrus(r.rop).ok_or(BltError::UnknownRop(r.rop))?;
        let bpp = bytes_per_pixel(r.mode);
        let fmt = format(bpp);
        let (w_bytes, h) = ((r.width & 0x1fff) as usize + 1, (r.height & 0x7ff) as u32 + 1);
        if w_bytes % bpp != 0 {
            return Err(BltError::Unsupported("a width that is not whole pixels"));
        }
        let w = (w_bytes / bpp) as u32;
        let pitch = |p: u16| if h == 1 { w_bytes } else { (p & 0x1fff) as usize };
        let (dpitch, spitch) = (pitch(r.dst_pitch), pitch(r.src_pitch));
        if dpitch < w_bytes {
            return Err(BltError::Unsupported("destination rows that overlap each other"));
        }
        let (daddr, saddr) = ((r.dst_addr & 0x3f_ffff) as usize, (r.src_addr & 0x3f_ffff) as usize);
        let backward = r.mode & BACKWARD != 0;
        let dst = if backward {
            if r.mode & (PATTERN | EXPAND | SYSTEM_SOURCE) != 0 || r.mode_ext & SOLID_FILL != 0 {
                return Err(BltError::Unsupported("a backward pattern, expansion or fill"));
            }
            Region::ending_at(daddr, w, h, dpitch, fmt)?
        } else {
            Region::new(daddr, w, h, dpitch, fmt)
        };
        let bounds = dst.bounds();
        let transparent = r.mode & TRANSPARENT != 0;
        // The colours, as many bytes as a pixel has.
        let colour = |c: u32| if bpp == 4 { c } else { c & ((1 << (8 * bpp)) - 1) };
        let (fg, bg) = (colour(r.fg), colour(r.bg));

        if r.mode_ext & SOLID_FILL != 0 {
            // The foreground colour as the pattern.
            let mut s = dst.surface(&mut self.vram)?;
            s.fill_pattern(bounds, &Brush::Solid(fg), rop.to_rop3_pattern(), !0)?;
            return Ok(());
        }
        if r.mode & EXPAND != 0 {
            let invert = r.mode_ext & INVERT != 0;
            let opts = MonoOptions::new(fg, (!transparent).then_some(bg))
                .rop(rop)
                .invert_source(invert);
            if r.mode & PATTERN != 0 {
                // An 8x8 mono pattern: eight bytes, one a row, latched.
                let mut bits = self.latch(saddr, 8)?;
                if invert {
                    bits.iter_mut().for_each(|b| *b = !*b);
                }
                let stipple = Surface::from_bytes(&bits[..], 8, 8, 1, Format::Index1Msb)?;
                let brush = Brush::Stipple {
                    bits: stipple,
                    fg,
                    bg: opts.bg,
                    origin: (0, 0),
                };
                let mut s = dst.surface(&mut self.vram)?;
                s.fill_pattern(bounds, &brush, rop.to_rop3_pattern(), !0)?;
                return Ok(());
            }
            if r.mode & SYSTEM_SOURCE != 0 {
                let row = (w as usize).div_ceil(8).next_multiple_of(4);
                let src = Surface::from_bytes(host, w, h, row, Format::Index1Msb)?;
                let mut d = dst.surface(&mut self.vram)?;
                blit::expand_mono(&src, bounds, &mut d, 0, 0, &opts)?;
                return Ok(());
            }
            let src = Region::new(saddr, w, h, spitch, Format::Index1Msb);
            blit::expand_mono_in(&mut self.vram, &src, bounds, &dst, 0, 0, &opts)?;
            return Ok(());
        }
        if r.mode & PATTERN != 0 {
            if bpp == 3 || transparent {
                return Err(BltError::Unsupported("a 24 bpp or transparent colour pattern"));
            }
            // 8x8 pixels, rows 8 pixels apart, latched.
            let pat = self.latch(saddr, 64 * bpp)?;
            let tile = Surface::from_bytes(&pat[..], 8, 8, 8 * bpp, fmt)?;
            let brush = Brush::Tile {
                tile,
                origin: (0, 0),
                palette: None,
            };
            let mut s = dst.surface(&mut self.vram)?;
            s.fill_pattern(bounds, &brush, rop.to_rop3_pattern(), !0)?;
            return Ok(());
        }
        // A copy, in the chip's address order.
        let mut opts = BlitOptions::new().rop(rop);
        if transparent {
            if bpp > 2 {
                return Err(BltError::Unsupported("transparency above 16 bpp"));
            }
            opts = opts.color_key_masked(r.key as u32, r.key_mask as u32, KeyRule::Result);
        }
        if r.mode & SYSTEM_SOURCE != 0 {
            let src = Surface::from_bytes(host, w, h, w_bytes.next_multiple_of(4), fmt)?;
            let mut d = dst.surface(&mut self.vram)?;
            blit::copy(&src, bounds, &mut d, 0, 0, &opts)?;
            return Ok(());
        }
        let src = if backward {
            Region::ending_at(saddr, w, h, spitch, fmt)?
        } else {
            Region::new(saddr, w, h, spitch, fmt)
        };
        let walk = if backward { Walk::Backward } else { Walk::Forward };
        blit::copy_in(&mut self.vram, &src, bounds, &dst, 0, 0, &opts.walk(walk))?;
        Ok(())
    }

    /// `n` bytes of video memory from `addr`, copied out.
    fn latch(&self, addr: usize, n: usize) -> Result<Vec<u8>, BltError> {
        self.vram
            .get(addr..addr + n)
            .map(<[u8]>::to_vec)
            .ok_or(BltError::Unsupported("a pattern past the end of video memory"))
    }
}

/// A rectangle of video memory as the guest addresses it, for setting up
/// the registers of a forward blit at pixel `(x, y)` of a screen.
pub fn screen_addr(x: u32, y: u32, pitch: u32, bpp: usize) -> u32 {
    y * pitch + x * bpp as u32
}

/// The screen as a surface, to look at.
pub fn screen(vram: &[u8], w: u32, h: u32, pitch: usize, bpp: usize) -> Surface<&[u8]> {
    Surface::from_bytes(&vram[..pitch * h as usize], w, h, pitch, format(bpp)).unwrap()
}

/// A rectangle `r` of a screen (`pitch`, `bpp`) as registers: width,
/// height and destination address of a forward blit.
pub fn rect_registers(regs: &mut Registers, r: Rect, pitch: u16, bpp: usize) {
    regs.width = (r.w as usize * bpp - 1) as u16;
    regs.height = (r.h - 1) as u16;
    regs.dst_pitch = pitch;
    regs.dst_addr = screen_addr(r.x as u32, r.y as u32, pitch as u32, bpp);
}
