//! The write modes against the published tables.
#![allow(clippy::type_complexity, clippy::needless_range_loop)]

use crate::common;
use common::*;
use rasterops::{Rop, Rop3};

#[test]
fn every_mode_matches_the_lecture_table_bit_by_bit() {
    for code in 0..16u8 {
        let rop = Rop::from_code(code).unwrap();
        for (row, &(s, d)) in [(0u32, 0u32), (0, 1), (1, 0), (1, 1)].iter().enumerate() {
            let want = LECTURE_TABLE[row][code as usize] as u32;
            assert_eq!(rop.apply(s, d) & 1, want, "mode {code} s={s} d={d}");
            // And on every bit of a word, all at once.
            let sw = if s == 1 { u32::MAX } else { 0 };
            let dw = if d == 1 { u32::MAX } else { 0 };
            assert_eq!(rop.apply(sw, dw), if want == 1 { u32::MAX } else { 0 });
        }
    }
}

#[test]
fn words_match_the_per_bit_reference() {
    let mut rng = Rng::new(0x1234_5678);
    for code in 0..16u8 {
        for _ in 0..200 {
            let (s, d) = (rng.next() as u32, rng.next() as u32);
            assert_eq!(Rop::from_code(code).unwrap().apply(s, d), ref_rop2(code, s, d, 32));
        }
    }
}

#[test]
fn x11_functions_match_xlib_numbering() {
    // X11 protocol, GC function values (Xlib's X.h).
    let xlib: [(u32, Rop); 16] = [
        (0x0, Rop::CLEAR),         // GXclear        0
        (0x1, Rop::AND),           // GXand          src AND dst
        (0x2, Rop::AND_REVERSE),   // GXandReverse   src AND NOT dst
        (0x3, Rop::COPY),          // GXcopy         src
        (0x4, Rop::AND_INVERTED),  // GXandInverted  NOT src AND dst
        (0x5, Rop::NOOP),          // GXnoop         dst
        (0x6, Rop::XOR),           // GXxor
        (0x7, Rop::OR),            // GXor
        (0x8, Rop::NOR),           // GXnor
        (0x9, Rop::EQUIV),         // GXequiv        NOT src XOR dst
        (0xa, Rop::INVERT),        // GXinvert       NOT dst
        (0xb, Rop::OR_REVERSE),    // GXorReverse    src OR NOT dst
        (0xc, Rop::COPY_INVERTED), // GXcopyInverted NOT src
        (0xd, Rop::OR_INVERTED),   // GXorInverted   NOT src OR dst
        (0xe, Rop::NAND),          // GXnand
        (0xf, Rop::SET),           // GXset
    ];
    // The formulas of the X11 protocol document, written out.
    let formula: [fn(u32, u32) -> u32; 16] = [
        |_, _| 0,
        |s, d| s & d,
        |s, d| s & !d,
        |s, _| s,
        |s, d| !s & d,
        |_, d| d,
        |s, d| s ^ d,
        |s, d| s | d,
        |s, d| !(s | d),
        |s, d| !s ^ d,
        |_, d| !d,
        |s, d| s | !d,
        |s, _| !s,
        |s, d| !s | d,
        |s, d| !(s & d),
        |_, _| u32::MAX,
    ];
    let mut rng = Rng::new(99);
    for (i, (gx, rop)) in xlib.iter().enumerate() {
        assert_eq!(Rop::from_x11(*gx), Some(*rop));
        assert_eq!(rop.to_x11(), *gx);
        for _ in 0..64 {
            let (s, d) = (rng.next() as u32, rng.next() as u32);
            assert_eq!(rop.apply(s, d), formula[i](s, d), "GX {gx}");
        }
    }
    assert_eq!(Rop::from_x11(16), None);
}

#[test]
fn gl_logic_ops_match_the_gl_enums() {
    // glLogicOp enum values from the OpenGL registry (gl.xml).
    let gl: [(u32, Rop); 16] = [
        (0x1500, Rop::CLEAR),
        (0x1501, Rop::AND),
        (0x1502, Rop::AND_REVERSE),
        (0x1503, Rop::COPY),
        (0x1504, Rop::AND_INVERTED),
        (0x1505, Rop::NOOP),
        (0x1506, Rop::XOR),
        (0x1507, Rop::OR),
        (0x1508, Rop::NOR),
        (0x1509, Rop::EQUIV),
        (0x150A, Rop::INVERT),
        (0x150B, Rop::OR_REVERSE),
        (0x150C, Rop::COPY_INVERTED),
        (0x150D, Rop::OR_INVERTED),
        (0x150E, Rop::NAND),
        (0x150F, Rop::SET),
    ];
    for (e, rop) in gl {
        assert_eq!(Rop::from_gl(e), Some(rop));
        assert_eq!(rop.to_gl(), e);
    }
    assert_eq!(Rop::from_gl(0x14ff), None);
    assert_eq!(Rop::from_gl(0x1510), None);
}

#[test]
fn win32_r2_codes_match_wingdi() {
    // wingdi.h, with the documented meaning in terms of pen P and screen D.
    let r2: [(u32, fn(u32, u32) -> u32); 16] = [
        (1, |_, _| 0),         // R2_BLACK
        (2, |p, d| !(p | d)),  // R2_NOTMERGEPEN
        (3, |p, d| !p & d),    // R2_MASKNOTPEN
        (4, |p, _| !p),        // R2_NOTCOPYPEN
        (5, |p, d| p & !d),    // R2_MASKPENNOT
        (6, |_, d| !d),        // R2_NOT
        (7, |p, d| p ^ d),     // R2_XORPEN
        (8, |p, d| !(p & d)),  // R2_NOTMASKPEN
        (9, |p, d| p & d),     // R2_MASKPEN
        (10, |p, d| !(p ^ d)), // R2_NOTXORPEN
        (11, |_, d| d),        // R2_NOP
        (12, |p, d| !p | d),   // R2_MERGENOTPEN
        (13, |p, _| p),        // R2_COPYPEN
        (14, |p, d| p | !d),   // R2_MERGEPENNOT
        (15, |p, d| p | d),    // R2_MERGEPEN
        (16, |_, _| u32::MAX), // R2_WHITE
    ];
    let mut rng = Rng::new(7);
    for (code, f) in r2 {
        let rop = Rop::from_win32_r2(code).unwrap();
        assert_eq!(rop.to_win32_r2(), code);
        for _ in 0..64 {
            let (p, d) = (rng.next() as u32, rng.next() as u32);
            assert_eq!(rop.apply(p, d), f(p, d), "R2 {code}");
        }
    }
    assert_eq!(Rop::from_win32_r2(0), None);
    assert_eq!(Rop::from_win32_r2(17), None);
}

/// The Cirrus GD54xx ROP codes (GR32), each against its boolean formula
/// written out, with the reading of 0x90 and 0xDA that the codes'
/// nibble-swap structure gives (see `Rop::from_cirrus`).
#[test]
fn cirrus_rop_codes_match_their_formulas() {
    let codes: [(u8, fn(u32, u32) -> u32); 16] = [
        (0x00, |_, _| 0),        // 0
        (0x05, |s, d| s & d),    // SRC_AND_DST
        (0x06, |_, d| d),        // NOP
        (0x09, |s, d| s & !d),   // SRC_AND_NOTDST
        (0x0b, |_, d| !d),       // NOTDST
        (0x0d, |s, _| s),        // SRC
        (0x0e, |_, _| u32::MAX), // 1
        (0x50, |s, d| !s & d),   // NOTSRC_AND_DST
        (0x59, |s, d| s ^ d),    // SRC_XOR_DST
        (0x6d, |s, d| s | d),    // SRC_OR_DST
        (0x90, |s, d| !s & !d),  // NOTSRC_AND_NOTDST
        (0x95, |s, d| !(s ^ d)), // SRC_NOTXOR_DST
        (0xad, |s, d| s | !d),   // SRC_OR_NOTDST
        (0xd0, |s, _| !s),       // NOTSRC
        (0xd6, |s, d| !s | d),   // NOTSRC_OR_DST
        (0xda, |s, d| !s | !d),  // NOTSRC_OR_NOTDST
    ];
    let mut rng = Rng::new(8);
    let mut seen = [false; 16];
    for (code, f) in codes {
        let rop = Rop::from_cirrus(code).unwrap_or_else(|| panic!("{code:#04x}"));
        assert_eq!(rop.to_cirrus(), code);
        seen[rop.code() as usize] = true;
        for _ in 0..64 {
            let (s, d) = (rng.next() as u32, rng.next() as u32);
            assert_eq!(rop.apply(s, d), f(s, d), "Cirrus {code:#04x}");
        }
        // The structure: the nibble swap inverts the source, where the
        // swapped code is one.
        if let Some(swapped) = Rop::from_cirrus(code.rotate_left(4)) {
            for _ in 0..16 {
                let (s, d) = (rng.next() as u32, rng.next() as u32);
                assert_eq!(swapped.apply(!s, d), f(s, d), "swap of {code:#04x}");
            }
        }
    }
    assert!(seen.iter().all(|&b| b), "every mode has a code");
    let defined: Vec<u8> = codes.iter().map(|c| c.0).collect();
    for b in 0..=255u8 {
        assert_eq!(Rop::from_cirrus(b).is_some(), defined.contains(&b), "{b:#04x}");
    }
}

#[test]
fn named_rop3_codes_match_their_published_formulas() {
    // From the Win32 "Ternary Raster Operations" table.
    let named: [(Rop3, u32, fn(u32, u32, u32) -> u32); 15] = [
        (Rop3::BLACKNESS, 0x00000042, |_, _, _| 0),
        (Rop3::NOTSRCERASE, 0x001100A6, |_, s, d| !(s | d)),
        (Rop3::NOTSRCCOPY, 0x00330008, |_, s, _| !s),
        (Rop3::SRCERASE, 0x00440328, |_, s, d| s & !d),
        (Rop3::DSTINVERT, 0x00550009, |_, _, d| !d),
        (Rop3::PATINVERT, 0x005A0049, |p, _, d| p ^ d),
        (Rop3::SRCINVERT, 0x00660046, |_, s, d| s ^ d),
        (Rop3::SRCAND, 0x008800C6, |_, s, d| s & d),
        (Rop3::MERGEPAINT, 0x00BB0226, |_, s, d| !s | d),
        (Rop3::MERGECOPY, 0x00C000CA, |p, s, _| p & s),
        (Rop3::SRCCOPY, 0x00CC0020, |_, s, _| s),
        (Rop3::SRCPAINT, 0x00EE0086, |_, s, d| s | d),
        (Rop3::PATCOPY, 0x00F00021, |p, _, _| p),
        (Rop3::PATPAINT, 0x00FB0A09, |p, s, d| p | !s | d),
        (Rop3::WHITENESS, 0x00FF0062, |_, _, _| u32::MAX),
    ];
    let mut rng = Rng::new(3);
    for (rop, dword, f) in named {
        assert_eq!(Rop3::from_win32(dword), rop);
        for _ in 0..64 {
            let (p, s, d) = (rng.next() as u32, rng.next() as u32, rng.next() as u32);
            assert_eq!(rop.apply(p, s, d), f(p, s, d), "{rop:?}");
        }
    }
}

#[test]
fn all_256_rop3_codes_match_the_per_bit_reference() {
    let mut rng = Rng::new(11);
    for code in 0..=255u8 {
        for _ in 0..16 {
            let (p, s, d) = (rng.next() as u32, rng.next() as u32, rng.next() as u32);
            assert_eq!(Rop3(code).apply(p, s, d), ref_rop3(code, p, s, d, 32), "{code:#x}");
        }
        let r = Rop3(code);
        // Operand dependence, checked by flipping each operand.
        let depends = |which: usize| {
            (0..8u32).any(|i| {
                let bits = [(i >> 2) & 1, (i >> 1) & 1, i & 1];
                let mut flipped = bits;
                flipped[which] ^= 1;
                ref_rop3(code, bits[0], bits[1], bits[2], 1) != ref_rop3(code, flipped[0], flipped[1], flipped[2], 1)
            })
        };
        assert_eq!(r.uses_pattern(), depends(0), "{code:#x}");
        assert_eq!(r.uses_source(), depends(1), "{code:#x}");
        assert_eq!(r.uses_destination(), depends(2), "{code:#x}");
    }
}

#[test]
fn rop2_as_rop3_agrees_with_the_table() {
    for code in 0..16u8 {
        let rop = Rop::from_code(code).unwrap();
        assert_eq!(rop.to_rop3().0, rop3_of_sd(code));
        assert_eq!(rop.to_rop3_pattern().0, rop3_of_pd(code));
        assert_eq!(rop.to_rop3().as_rop_sd(), Some(rop));
        assert_eq!(rop.to_rop3_pattern().as_rop_pd(), Some(rop));
    }
    assert_eq!(Rop3::SRCCOPY.as_rop_sd(), Some(Rop::COPY));
    assert_eq!(Rop3::PATINVERT.as_rop_pd(), Some(Rop::XOR));
    assert_eq!(Rop3::MERGECOPY.as_rop_sd(), None);
}

#[test]
fn amiga_minterms_map_a_b_c_to_pattern_source_destination() {
    // Hardware Reference Manual: D = AB + !AC ("cookie cut") is 0xCA;
    // D = A is 0xF0, D = B is 0xCC, D = C is 0xAA, A XOR C is 0x5A.
    let mut rng = Rng::new(5);
    for _ in 0..64 {
        let (a, b, c) = (rng.next() as u32, rng.next() as u32, rng.next() as u32);
        assert_eq!(Rop3::from_amiga_minterm(0xCA).apply(a, b, c), (a & b) | (!a & c));
        assert_eq!(Rop3::from_amiga_minterm(0xF0).apply(a, b, c), a);
        assert_eq!(Rop3::from_amiga_minterm(0xCC).apply(a, b, c), b);
        assert_eq!(Rop3::from_amiga_minterm(0xAA).apply(a, b, c), c);
        assert_eq!(Rop3::from_amiga_minterm(0x5A).apply(a, b, c), a ^ c);
    }
}

#[test]
fn algebra_xor_twice_noop_de_morgan() {
    let mut rng = Rng::new(17);
    for _ in 0..1000 {
        let (s, d) = (rng.next() as u32, rng.next() as u32);
        assert_eq!(Rop::XOR.apply(s, Rop::XOR.apply(s, d)), d);
        assert_eq!(Rop::NOOP.apply(s, d), d);
        // De Morgan: NOR = AND of inverted inputs; NAND = OR of inverted.
        assert_eq!(Rop::NOR.apply(s, d), Rop::AND.apply(!s, !d));
        assert_eq!(Rop::NAND.apply(s, d), Rop::OR.apply(!s, !d));
        // AND_INVERTED(s, d) = !s & d = !(s | !d) = !OR_REVERSE.
        assert_eq!(Rop::AND_INVERTED.apply(s, d), !Rop::OR_REVERSE.apply(s, d));
        assert_eq!(Rop::EQUIV.apply(s, d), !Rop::XOR.apply(s, d));
    }
}

#[test]
fn reads_and_writes_flags_follow_the_table() {
    for code in 0..16usize {
        let t = |s: usize, d: usize| LECTURE_TABLE[s * 2 + d][code];
        let reads_d = t(0, 0) != t(0, 1) || t(1, 0) != t(1, 1);
        let reads_s = t(0, 0) != t(1, 0) || t(0, 1) != t(1, 1);
        let rop = Rop::from_code(code as u8).unwrap();
        assert_eq!(rop.reads_destination(), reads_d, "{code}");
        assert_eq!(rop.reads_source(), reads_s, "{code}");
        let identity = (0..2).all(|s| (0..2).all(|d| t(s, d) as usize == d));
        assert_eq!(rop.writes_destination(), !identity);
    }
    let no_read: Vec<u8> = (0..16)
        .filter(|&c| !Rop::from_code(c).unwrap().reads_destination())
        .collect();
    assert_eq!(no_read, vec![0, 3, 12, 15]);
}
