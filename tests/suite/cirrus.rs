//! The GD5446-style BitBLT engine of examples/cirrus.rs against a literal
//! walk of the chip, written from the data sheet's description of each
//! mode (addresses, pitches, the ROP codes' formulas, the bit order of
//! colour expansion), not from the library: 12 000 random register sets
//! in every mode and depth, overlapping copies in both directions among
//! them, each compared byte for byte over the whole video memory.

use crate::cirrus_model::*;
use crate::common::Rng;

/// GR32's codes as the data sheet writes them, on bytes.
fn rop_byte(code: u8, s: u8, d: u8) -> u8 {
    match code {
        0x00 => 0,
        0x05 => s & d,
        0x09 => s & !d,
        0x0d => s,
        0x50 => !s & d,
        0x06 => d,
        0x59 => s ^ d,
        0x6d => s | d,
        0x90 => !(s | d),
        0x95 => !(s ^ d),
        0x0b => !d,
        0xad => s | !d,
        0xd0 => !s,
        0xd6 => !s | d,
        0xda => !(s & d),
        0x0e => 0xff,
        _ => unreachable!(),
    }
}

const CODES: [u8; 16] = [
    0x00, 0x05, 0x09, 0x0d, 0x50, 0x06, 0x59, 0x6d, 0x90, 0x95, 0x0b, 0xad, 0xd0, 0xd6, 0xda, 0x0e,
];

/// The chip, one byte (or, comparing colours, one pixel) at a time, in
/// its address order. `vram` is the memory at the start of the blit.
fn chip(vram: &mut [u8], r: &Registers, host: &[u8]) {
    let bpp = bytes_per_pixel(r.mode);
    let (wb, h) = (r.width as usize + 1, r.height as usize + 1);
    let w = wb / bpp;
    let (dp, sp) = if h == 1 {
        (wb, wb)
    } else {
        (r.dst_pitch as usize, r.src_pitch as usize)
    };
    let (da, sa) = (r.dst_addr as usize, r.src_addr as usize);
    let latched = vram.to_vec();
    let le = |c: u32, j: usize| (c >> (8 * j)) as u8;
    // Destination byte j of pixel px in row y (a forward blit).
    let at = |y: usize, px: usize, j: usize| da + y * dp + px * bpp + j;
    let write_pixel = |vram: &mut [u8], y: usize, px: usize, c: &dyn Fn(usize) -> u8| {
        for j in 0..bpp {
            let a = at(y, px, j);
            vram[a] = rop_byte(r.rop, c(j), vram[a]);
        }
    };
    let transparent = r.mode & TRANSPARENT != 0;
    if r.mode_ext & SOLID_FILL != 0 {
        for y in 0..h {
            for px in 0..w {
                write_pixel(vram, y, px, &|j| le(r.fg, j));
            }
        }
        return;
    }
    if r.mode & EXPAND != 0 {
        let row = w.div_ceil(8).next_multiple_of(4);
        for y in 0..h {
            for px in 0..w {
                let byte = if r.mode & PATTERN != 0 {
                    latched[sa + y % 8]
                } else if r.mode & SYSTEM_SOURCE != 0 {
                    host[y * row + px / 8]
                } else {
                    vram[sa + y * sp + px / 8]
                };
                let bit = (byte >> (7 - px % 8)) & 1 ^ u8::from(r.mode_ext & INVERT != 0);
                if bit == 0 && transparent {
                    continue;
                }
                let c = if bit == 1 { r.fg } else { r.bg };
                write_pixel(vram, y, px, &|j| le(c, j));
            }
        }
        return;
    }
    if r.mode & PATTERN != 0 {
        for y in 0..h {
            for px in 0..w {
                write_pixel(vram, y, px, &|j| latched[sa + (y % 8) * 8 * bpp + (px % 8) * bpp + j]);
            }
        }
        return;
    }
    if r.mode & SYSTEM_SOURCE != 0 {
        let row = wb.next_multiple_of(4);
        for y in 0..h {
            for x in 0..wb {
                let a = da + y * dp + x;
                vram[a] = rop_byte(r.rop, host[y * row + x], vram[a]);
            }
        }
        if transparent {
            unreachable!("the generator keys VRAM copies only");
        }
        return;
    }
    // A copy in address order: forward up from the first byte, backward
    // down from the last; a byte at a time, or a pixel at a time when its
    // result is compared with the key (kept pixels are written, the
    // transparent ones left).
    let step = if transparent { bpp } else { 1 };
    let backward = r.mode & BACKWARD != 0;
    for y in 0..h {
        for x in (0..wb).step_by(step) {
            // The pixel's (or byte's) lowest addresses.
            let (d0, s0) = if backward {
                (da - y * dp - x - (step - 1), sa - y * sp - x - (step - 1))
            } else {
                (da + y * dp + x, sa + y * sp + x)
            };
            let out: Vec<u8> = (0..step).map(|j| rop_byte(r.rop, vram[s0 + j], vram[d0 + j])).collect();
            if transparent {
                // GR34 (and GR35 at 16 bpp), compared where GR38/39 is 1.
                let v = out.iter().rev().fold(0u32, |v, &b| v << 8 | b as u32);
                let depth = if bpp == 1 { 0xff } else { 0xffff };
                if (v ^ r.key as u32) & r.key_mask as u32 & depth == 0 {
                    continue;
                }
            }
            vram[d0..d0 + step].copy_from_slice(&out);
        }
    }
}

/// A random register set the model supports, in one of its modes, inside
/// `len` bytes of video memory.
fn registers(rng: &mut Rng, len: usize) -> (Registers, Vec<u8>, &'static str) {
    let pick = |rng: &mut Rng, n: u64| (rng.next() % n) as usize;
    loop {
        let kind = pick(rng, 10);
        let mut bpp = 1 + pick(rng, 4);
        if kind == 3 {
            bpp = 1 + pick(rng, 2); // keyed copies: 8 and 16 bpp
        }
        if kind == 8 && bpp == 3 {
            bpp = 4; // colour patterns: no 24 bpp
        }
        let (w, h) = (1 + pick(rng, 20), 1 + pick(rng, 9));
        let wb = w * bpp;
        let dp = wb + pick(rng, 24);
        let mono_row = w.div_ceil(8);
        let sp = if kind == 5 {
            mono_row + pick(rng, 8)
        } else {
            wb + pick(rng, 24)
        };
        let mut r = Registers {
            width: (wb - 1) as u16,
            height: (h - 1) as u16,
            dst_pitch: dp as u16,
            src_pitch: sp as u16,
            mode: [0x00, 0x10, 0x20, 0x30][bpp - 1],
            rop: CODES[pick(rng, 16)],
            fg: rng.next() as u32,
            bg: rng.next() as u32,
            key: rng.next() as u16,
            key_mask: if rng.next() % 2 == 0 { 0xffff } else { rng.next() as u16 },
            ..Registers::default()
        };
        // Bytes from the first to the last of a rectangle.
        let extent = |pitch: usize, row: usize| (h - 1) * pitch + row;
        let dext = extent(dp, wb);
        let base = |rng: &mut Rng, ext: usize| pick(rng, (len - ext) as u64);
        let mut host = Vec::new();
        let name = match kind {
            // Forward and backward copies anywhere, keyed ones, and copies
            // whose source lies a little before or after the destination.
            0..=4 => {
                let backward = kind == 1 || kind == 4 && rng.next() % 2 == 0;
                let sext = extent(sp, wb);
                let d = base(rng, dext.max(sext) + 64) + 32;
                let s = if kind == 4 {
                    (d as i64 + pick(rng, 65) as i64 - 32) as usize
                } else {
                    base(rng, sext)
                };
                if s + sext > len || d + dext > len {
                    continue;
                }
                if kind == 3 || kind == 4 && bpp <= 2 && rng.next() % 3 == 0 {
                    r.mode |= TRANSPARENT;
                }
                if backward {
                    r.mode |= BACKWARD;
                    (r.dst_addr, r.src_addr) = ((d + dext - 1) as u32, (s + sext - 1) as u32);
                } else {
                    (r.dst_addr, r.src_addr) = (d as u32, s as u32);
                }
                ["copy", "backward copy", "copy", "transparent copy", "overlapping copy"][kind]
            }
            5 | 6 => {
                // Colour expansion from video memory (not overlapping the
                // destination: the chip would read what it has drawn) or
                // from the host, opaque or transparent, maybe inverted.
                r.mode |= EXPAND | if rng.next() % 2 == 0 { TRANSPARENT } else { 0 };
                r.mode_ext |= if rng.next() % 3 == 0 { INVERT } else { 0 };
                r.dst_addr = base(rng, dext) as u32;
                if kind == 5 {
                    let sext = extent(sp, mono_row);
                    let s = base(rng, sext);
                    let d = r.dst_addr as usize;
                    if s < d + dext && d < s + sext {
                        continue;
                    }
                    r.src_addr = s as u32;
                    "expansion from video memory"
                } else {
                    r.mode |= SYSTEM_SOURCE;
                    host = (0..h * mono_row.next_multiple_of(4))
                        .map(|_| rng.next() as u8)
                        .collect();
                    "expansion from the host"
                }
            }
            7 => {
                r.mode |= EXPAND | PATTERN | if rng.next() % 2 == 0 { TRANSPARENT } else { 0 };
                r.mode_ext |= if rng.next() % 3 == 0 { INVERT } else { 0 };
                r.dst_addr = base(rng, dext) as u32;
                r.src_addr = base(rng, 8) as u32;
                "mono pattern"
            }
            8 => {
                r.mode |= PATTERN;
                r.dst_addr = base(rng, dext) as u32;
                r.src_addr = base(rng, 64 * bpp) as u32;
                "colour pattern"
            }
            _ => {
                if rng.next() % 2 == 0 {
                    r.mode_ext |= SOLID_FILL;
                    r.dst_addr = base(rng, dext) as u32;
                    "solid fill"
                } else {
                    r.mode |= SYSTEM_SOURCE;
                    r.dst_addr = base(rng, dext) as u32;
                    host = (0..h * wb.next_multiple_of(4)).map(|_| rng.next() as u8).collect();
                    "copy from the host"
                }
            }
        };
        return (r, host, name);
    }
}

#[test]
fn bitblt_engine_is_the_chip_s_byte_walk() {
    let len = 8192;
    let mut rng = Rng::new(0xc1);
    let mut gd = Gd5446::new(len);
    for b in gd.vram.iter_mut() {
        *b = rng.next() as u8;
    }
    let mut seen = std::collections::BTreeMap::new();
    let mut overlapping = 0;
    for case in 0..12_000 {
        let (r, host, name) = registers(&mut rng, len);
        *seen.entry(name).or_insert(0usize) += 1;
        let mut want = gd.vram.clone();
        chip(&mut want, &r, &host);
        gd.regs = r;
        gd.start(&host)
            .unwrap_or_else(|e| panic!("case {case} ({name}): {e:?} for {r:?}"));
        if name.contains("copy") && r.mode & SYSTEM_SOURCE == 0 {
            let (wb, h) = (r.width as usize + 1, r.height as usize + 1);
            let ext = |pitch: u16| if h == 1 { wb } else { (h - 1) * pitch as usize + wb };
            let (d, s) = (r.dst_addr as usize, r.src_addr as usize);
            let (d0, s0) = if r.mode & BACKWARD != 0 {
                (d + 1 - ext(r.dst_pitch), s + 1 - ext(r.src_pitch))
            } else {
                (d, s)
            };
            overlapping += usize::from(s0 < d0 + ext(r.dst_pitch) && d0 < s0 + ext(r.src_pitch));
        }
        if let Some(i) = gd.vram.iter().zip(&want).position(|(a, b)| a != b) {
            panic!(
                "case {case} ({name}): byte {i} is {:#04x}, the chip's is {:#04x}; {r:?}",
                gd.vram[i], want[i]
            );
        }
    }
    eprintln!("{seen:?} {overlapping}");
    assert!(seen.len() == 10, "{seen:?}");
    assert!(seen.values().all(|&n| n > 300), "{seen:?}");
    assert!(overlapping > 1000, "{overlapping} overlapping copies");
}

/// Register sets outside the model are refused, and nothing is written.
#[test]
fn unsupported_register_sets_write_nothing() {
    let mut gd = Gd5446::new(4096);
    let before = gd.vram.clone();
    let base = Registers {
        width: 15,
        height: 3,
        dst_pitch: 64,
        src_pitch: 64,
        dst_addr: 0,
        src_addr: 1024,
        rop: 0x0d,
        ..Registers::default()
    };
    for (r, why) in [
        (Registers { rop: 0x42, ..base }, "an unknown ROP"),
        (
            Registers {
                mode: 0x10,
                width: 14,
                ..base
            },
            "half a pixel",
        ),
        (Registers { dst_pitch: 8, ..base }, "overlapping rows"),
        (
            Registers {
                mode: BACKWARD | PATTERN,
                dst_addr: 1000,
                ..base
            },
            "a backward pattern",
        ),
        (
            Registers {
                mode: 0x30 | TRANSPARENT,
                ..base
            },
            "32 bpp transparency",
        ),
        (
            Registers {
                mode: 0x20 | PATTERN,
                width: 11,
                ..base
            },
            "a 24 bpp colour pattern",
        ),
        (Registers { dst_addr: 4090, ..base }, "past the end"),
        (
            Registers {
                mode: BACKWARD,
                dst_addr: 10,
                ..base
            },
            "before the start",
        ),
    ] {
        gd.regs = r;
        assert!(gd.start(&[]).is_err(), "{why}: {r:?}");
        assert_eq!(gd.vram, before, "{why}");
    }
}
