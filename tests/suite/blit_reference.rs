//! Differential tests: every block transfer against the naive per-pixel
//! reference in `common`, over random formats, sizes, strides, bit offsets,
//! rectangles (negative and out of range too), Rops, masks and keys. The
//! cases live in `common/cases.rs`, shared with the fuzz target.
//!
//! Each case runs twice, through the fast paths and with them switched
//! off (the general row loop alone), and both must match the reference.
//!
//! Case count: proptest's default (256) or `PROPTEST_CASES`.

use crate::case_inputs;
use crate::common;
use common::{cases, Rng};
use proptest::prelude::{prop_assert, proptest};

/// `case` on the generated choices through the fast paths, then through
/// the general path alone.
fn both((fields, seed): (Vec<u64>, u64), case: fn(&mut Rng) -> Result<(), String>) -> Result<(), String> {
    let rng = || Rng::from_fields(&fields, seed);
    case(&mut rng()).map_err(|e| format!("fast paths on: {e}"))?;
    rasterops::blit::with_general_path(|| case(&mut rng())).map_err(|e| format!("general path: {e}"))
}

proptest! {
    #[test]
    fn copy_between_surfaces(input in case_inputs()) {
        let r = both(input, cases::copy_between_surfaces);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn copy_within_one_surface_is_a_copy_through_a_temporary(input in case_inputs()) {
        let r = both(input, cases::copy_within_one_surface_is_a_copy_through_a_temporary);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn copy_between_aliasing_raw_views(input in case_inputs()) {
        let r = both(input, cases::copy_between_aliasing_raw_views);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn solid_fill(input in case_inputs()) {
        let r = both(input, cases::solid_fill);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn pattern_fill_and_rop3_blit(input in case_inputs()) {
        let r = both(input, cases::pattern_fill_and_rop3_blit);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn mono_expansion(input in case_inputs()) {
        let r = both(input, cases::mono_expansion);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}

/// Packed same-format rows through the general path (a plane mask turns
/// the one-pass fast path off) at every pair of source and destination bit
/// offsets, every width up to four bytes past a row, for both bit orders:
/// every branch of the row shifter (whole-byte shift, a source that starts
/// before the first output byte, the tail past the source's end) against
/// the per-bit reference.
#[test]
fn packed_rows_at_every_pair_of_bit_offsets() {
    use common::{ref_copy, rop3_of_sd, Geo, RefKey, GUARD};
    use rasterops::{blit, BlitOptions, Format, Rect, Rop, Surface};
    let mut rng = Rng::new(0x5b);
    let mut tried = 0;
    for f in [
        Format::Index1Msb,
        Format::Index1Lsb,
        Format::Index2Msb,
        Format::Index4Lsb,
    ] {
        let bpp = f.bits_per_pixel() as usize;
        for sbit in (0..8).step_by(bpp) {
            for dbit in (0..8).step_by(bpp) {
                for w in 1..=(40 / bpp as u32) {
                    let geo = |bit: usize| {
                        let row = (bit + w as usize * bpp).div_ceil(8);
                        Geo {
                            format: f,
                            w,
                            h: 2,
                            stride: row + 1,
                            bit_offset: bit,
                            guard: GUARD,
                        }
                    };
                    let (sg, dg) = (geo(sbit), geo(dbit));
                    let smem = rng.bytes(sg.len());
                    let mut dmem = rng.bytes(dg.len());
                    let mut want = dmem.clone();
                    let mask = 0b1101 & ((1u32 << bpp) - 1) | 1;
                    let (sx, dx) = ((rng.next() % 3) as i32, (rng.next() % 3) as i32);
                    let r = (sx, 0, w, 2);
                    ref_copy(
                        &sg,
                        &smem,
                        r,
                        &dg,
                        &mut want,
                        dx,
                        0,
                        rop3_of_sd(6),
                        mask,
                        RefKey::None,
                        &[],
                        None,
                    );
                    let s = Surface::from_bytes_at_bit(sg.inner(&smem), w, 2, sg.stride, f, sbit as u8).unwrap();
                    let mut d =
                        Surface::from_bytes_at_bit(dg.inner_mut(&mut dmem), w, 2, dg.stride, f, dbit as u8).unwrap();
                    let o = BlitOptions::new().rop(Rop::XOR).plane_mask(mask);
                    blit::copy(&s, Rect::new(r.0, 0, w, 2), &mut d, dx, 0, &o).unwrap();
                    assert!(dmem == want, "{f:?} bits {sbit}->{dbit} width {w} from {sx} to {dx}");
                    tried += 1;
                }
            }
        }
    }
    assert!(tried > 500);
}

/// A terminal redraw through the batched call: runs of 8-pixel glyphs
/// along a text line (drawn rows outermost), broken by a glyph that steps
/// back or overlaps, a change of row or height, a glyph clipped at the
/// screen's edge or read at a bit offset; opaque and transparent, both bit
/// orders; and a font kept in the screen's own rows, which the glyphs draw
/// over (where lines are off). Against one general-path call per glyph.
#[test]
fn batched_terminal_lines_equal_one_call_per_glyph() {
    use rasterops::{blit, Format, MonoOptions, RawBytes, Rect, Surface};
    let mut rng = Rng::new(0x7e);
    for case in 0..300 {
        let mono = if case % 2 == 0 {
            Format::Index1Msb
        } else {
            Format::Index1Lsb
        };
        let df = [Format::Xrgb8888, Format::Rgba8888, Format::Bgra8888][case % 3];
        let (sw, sh) = (96u32, 64u32);
        let stride = sw as usize * 4;
        // 64 glyphs of 8x16 in one row of a font, 65 bytes a row.
        let (font_w, font_stride) = (8 * 64 + 8, 65usize);
        let font_len = font_stride * 16;
        let mut buf: Vec<u8> = (0..stride * sh as usize + font_len).map(|_| rng.next() as u8).collect();
        let opts = if rng.next() % 2 == 0 {
            MonoOptions::opaque(rng.next() as u32, rng.next() as u32)
        } else {
            MonoOptions::transparent(rng.next() as u32)
        };
        let mut glyphs = Vec::new();
        let (mut x, mut y, mut h) = (-4i32, (rng.next() % 40) as i32, 16u32);
        // Batches both sides of the opaque lookup table's threshold (64).
        for _ in 0..[40, 90][case % 2] {
            let c = (rng.next() % 64) as i32;
            // Mostly byte-aligned sources; sometimes one at a bit offset.
            let sx = 8 * c + if rng.next() % 6 == 0 { 3 } else { 0 };
            glyphs.push((Rect::new(sx, 0, 8, h), x, y));
            match rng.next() % 12 {
                0 => x -= 8,
                1 => x += 4,
                2 => x -= 4,
                3 => (x, y) = (-4 + (rng.next() % 3) as i32, y + 16),
                4 => h = 8 + (rng.next() % 9) as u32,
                5 => y += 4,
                6 => y = sh as i32 - 10,
                _ => x += 8,
            }
            if x > sw as i32 {
                (x, y) = (-3, (rng.next() % 60) as i32);
            }
        }
        // The font at `font_at` bytes into the buffer: past the screen, or
        // inside its last rows (where glyphs land).
        for font_at in [stride * sh as usize, stride * (sh as usize - 20) + 12] {
            let draw = |buf: &mut Vec<u8>, batched: bool| {
                let p = buf.as_mut_ptr();
                // SAFETY: both views lie inside `buf`, which outlives them
                // and is not used otherwise while they exist.
                let (screen, font) = unsafe {
                    (
                        RawBytes::new(p, stride * sh as usize),
                        RawBytes::new(p.add(font_at), font_len),
                    )
                };
                let font = Surface::from_bytes(font, font_w as u32, 16, font_stride, mono).unwrap();
                let mut screen = Surface::from_bytes(screen, sw, sh, stride, df).unwrap();
                if batched {
                    blit::expand_mono_many(&font, &glyphs, &mut screen, &opts).unwrap();
                } else {
                    blit::with_general_path(|| {
                        for &(r, x, y) in &glyphs {
                            blit::expand_mono(&font, r, &mut screen, x, y, &opts).unwrap();
                        }
                    });
                }
            };
            let (mut want, mut got) = (buf.clone(), buf.clone());
            draw(&mut want, false);
            draw(&mut got, true);
            assert!(got == want, "case {case}: {df:?} {mono:?} {opts:?}, font at {font_at}");
        }
        buf.clear();
    }
}

/// Packed same-format copies on the fast path (full plane mask, no
/// overlap) at every pair of bit offsets, for rows from one byte to past
/// a hundred: the row shifter's byte loop, its 64-bit words (with the
/// overlapping last word, and the one-word short row) and its 32-byte
/// SIMD steps (with the overlapping last step), in COPY and through a
/// Rop's kernel, both bit orders, against the per-bit reference.
#[test]
fn packed_fast_path_rows_of_every_length() {
    use common::{ref_copy, rop3_of_sd, Geo, RefKey, GUARD};
    use rasterops::{blit, BlitOptions, Format, Rect, Rop, Surface};
    let mut rng = Rng::new(0x5c);
    let mut tried = 0;
    for f in [Format::Index1Msb, Format::Index1Lsb, Format::Index4Msb] {
        let bpp = f.bits_per_pixel() as usize;
        let widths: Vec<u32> = (1..=(96 / bpp as u32))
            .chain((97..=900).step_by(23).map(|w| w / bpp as u32))
            .collect();
        for sbit in (0..8).step_by(bpp) {
            for dbit in (0..8).step_by(bpp) {
                for &w in &widths {
                    let rop = if rng.next() % 2 == 0 { Rop::COPY } else { Rop::XOR };
                    let mut geo = |bit: usize| Geo {
                        format: f,
                        w: w + 2,
                        h: 2,
                        stride: (bit + (w as usize + 2) * bpp).div_ceil(8) + (rng.next() % 3) as usize,
                        bit_offset: bit,
                        guard: GUARD,
                    };
                    let (sg, dg) = (geo(sbit), geo(dbit));
                    let smem = rng.bytes(sg.len());
                    let mut dmem = rng.bytes(dg.len());
                    let mut want = dmem.clone();
                    let (sx, dx) = ((rng.next() % 3) as i32, (rng.next() % 3) as i32);
                    let r = (sx, 0, w, 2);
                    let code = if rop == Rop::COPY { 3 } else { 6 };
                    ref_copy(
                        &sg,
                        &smem,
                        r,
                        &dg,
                        &mut want,
                        dx,
                        0,
                        rop3_of_sd(code),
                        (1u32 << bpp) - 1,
                        RefKey::None,
                        &[],
                        None,
                    );
                    let s = Surface::from_bytes_at_bit(sg.inner(&smem), w + 2, 2, sg.stride, f, sbit as u8).unwrap();
                    let mut d = Surface::from_bytes_at_bit(dg.inner_mut(&mut dmem), w + 2, 2, dg.stride, f, dbit as u8)
                        .unwrap();
                    let o = BlitOptions::new().rop(rop);
                    blit::copy(&s, Rect::new(r.0, 0, w, 2), &mut d, dx, 0, &o).unwrap();
                    assert!(
                        dmem == want,
                        "{f:?} {rop:?} bits {sbit}->{dbit} width {w} from {sx} to {dx}"
                    );
                    tried += 1;
                }
            }
        }
    }
    assert!(tried > 5000, "{tried}");
}

/// Terminal glyphs (8 pixels wide, byte-aligned, 32 bpp) take a row loop
/// of their own: against the general path, opaque and transparent, both
/// bit orders, glyphs at every row of a font and anywhere on the screen.
#[test]
fn eight_pixel_glyphs_match_the_general_path() {
    use rasterops::{blit, Format, MonoOptions, Rect, Surface};
    let mut rng = Rng::new(5);
    for mono in [Format::Index1Msb, Format::Index1Lsb] {
        let mut font = Surface::new(8, 16 * 16, mono).unwrap();
        for b in font.bytes_mut() {
            *b = rng.next() as u8;
        }
        for dst_format in [Format::Xrgb8888, Format::Argb8888, Format::Rgba8888] {
            for opts in [
                MonoOptions::opaque(0x00ff_8040, 0x0010_2030),
                MonoOptions::transparent(0x0080_ff10),
            ] {
                let mut fast = Surface::new(37, 40, dst_format).unwrap();
                for b in fast.bytes_mut() {
                    *b = rng.next() as u8;
                }
                let mut general = fast.clone();
                for g in 0..40 {
                    let src = Rect::new(0, (g % 16) * 16, 8, 16);
                    let (x, y) = ((rng.next() % 40) as i32 - 4, (rng.next() % 36) as i32 - 4);
                    blit::expand_mono(&font, src, &mut fast, x, y, &opts).unwrap();
                    blit::with_general_path(|| blit::expand_mono(&font, src, &mut general, x, y, &opts)).unwrap();
                }
                assert_eq!(fast.bytes(), general.bytes(), "{mono:?} -> {dst_format:?}");
            }
        }
    }
}

/// The batched glyph call draws what one `expand_mono` per glyph draws:
/// random fonts, glyph lists (clipped, off-screen, overlapping each
/// other), destination formats, Rops, plane masks and backgrounds, through
/// the fast paths and the general path alike.
#[test]
fn batched_glyphs_equal_one_call_per_glyph() {
    use rasterops::{blit, Format, MonoOptions, Rect, Rop, Surface};
    let mut rng = Rng::new(8);
    let formats = [
        Format::Xrgb8888,
        Format::Rgb565Le,
        Format::Rgb888,
        Format::Index8,
        Format::Index4Msb,
    ];
    for case in 0..300 {
        let mono = if case % 2 == 0 {
            Format::Index1Msb
        } else {
            Format::Index1Lsb
        };
        let mut font = Surface::new(8 + (rng.next() % 24) as u32, 64, mono).unwrap();
        for b in font.bytes_mut() {
            *b = rng.next() as u8;
        }
        let df = formats[case % formats.len()];
        let mut one = Surface::new(40, 30, df).unwrap();
        for b in one.bytes_mut() {
            *b = rng.next() as u8;
        }
        let mut batch = one.clone();
        let mut opts = if rng.next() % 2 == 0 {
            MonoOptions::opaque(rng.next() as u32, rng.next() as u32)
        } else {
            MonoOptions::transparent(rng.next() as u32)
        };
        if rng.next() % 3 == 0 {
            opts.rop = Rop::ALL[(rng.next() % 16) as usize];
        }
        if rng.next() % 3 == 0 {
            opts.plane_mask = rng.next() as u32;
        }
        let glyphs: Vec<(Rect, i32, i32)> = (0..1 + rng.next() % 30)
            .map(|_| {
                let r = Rect::new(
                    (rng.next() % 12) as i32 - 2,
                    (rng.next() % 60) as i32 - 2,
                    (rng.next() % 12) as u32,
                    (rng.next() % 20) as u32,
                );
                (r, (rng.next() % 50) as i32 - 5, (rng.next() % 40) as i32 - 5)
            })
            .collect();
        for &(r, x, y) in &glyphs {
            blit::expand_mono(&font, r, &mut one, x, y, &opts).unwrap();
        }
        let mut general = batch.clone();
        blit::expand_mono_many(&font, &glyphs, &mut batch, &opts).unwrap();
        blit::with_general_path(|| blit::expand_mono_many(&font, &glyphs, &mut general, &opts)).unwrap();
        assert_eq!(batch.bytes(), one.bytes(), "case {case}: {df:?} {opts:?}");
        assert_eq!(general.bytes(), one.bytes(), "case {case}, general path");
    }
}

/// Stipple brushes against the per-pixel rule: destination pixel (x, y)
/// takes `fg` where stipple bit ((x − ox) mod w, (y − oy) mod h) is 1,
/// `bg` where it is 0, or is left alone there when `bg` is `None`, under
/// any pattern/destination mode and plane mask; ternary blits take opaque
/// stipples, and refuse transparent ones.
#[test]
fn stipple_brushes_follow_the_per_pixel_rule() {
    use rasterops::{Brush, Error, Format, Rect, Rop3, Surface};
    let mut rng = Rng::new(0x571);
    let formats = [
        Format::Index8,
        Format::Rgb565Le,
        Format::Xrgb8888,
        Format::Index4Msb,
        Format::Index1Lsb,
    ];
    for case in 0..600 {
        let f = formats[case % formats.len()];
        let r = |rng: &mut Rng, lo: i64, hi: i64| lo + (rng.next() % (hi - lo + 1) as u64) as i64;
        let (sw, sh) = (r(&mut rng, 1, 11) as u32, r(&mut rng, 1, 9) as u32);
        let sfmt = if rng.next() % 2 == 0 {
            Format::Index1Msb
        } else {
            Format::Index1Lsb
        };
        let mut bits = Surface::new(sw, sh, sfmt).unwrap();
        for y in 0..sh {
            for x in 0..sw {
                bits.set_pixel(x, y, (rng.next() % 2) as u32);
            }
        }
        let (w, h) = (r(&mut rng, 1, 30) as u32, r(&mut rng, 1, 12) as u32);
        let mut dst = Surface::new(w, h, f).unwrap();
        for y in 0..h {
            for x in 0..w {
                dst.set_pixel(x, y, rng.next() as u32 & f.value_mask());
            }
        }
        let rect = Rect::new(
            r(&mut rng, -5, 20) as i32,
            r(&mut rng, -4, 8) as i32,
            r(&mut rng, 0, 30) as u32,
            r(&mut rng, 0, 12) as u32,
        );
        let origin = (r(&mut rng, -20, 20) as i32, r(&mut rng, -20, 20) as i32);
        let (fg, bg) = (
            rng.next() as u32 & f.value_mask(),
            (rng.next() % 2 == 0).then(|| rng.next() as u32 & f.value_mask()),
        );
        // A mode of P and D alone (bit p·4 + s·2 + d the same for s = 0, 1).
        let pd = [
            0x00, 0xF0, 0x5A, 0x0F, 0xA0, 0xFA, 0x50, 0xAA, 0xA5, 0x05, 0xAF, 0xF5, 0x0A, 0x5F, 0x55, 0xFF,
        ];
        let rop = Rop3(pd[(rng.next() % 16) as usize]);
        assert!(rop.as_rop_pd().is_some());
        let mask = if rng.next() % 2 == 0 {
            u32::MAX
        } else {
            rng.next() as u32
        };
        let mut want = dst.clone();
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                if !Rect::new(rect.x, rect.y, rect.w, rect.h).contains(x as i32, y as i32) {
                    continue;
                }
                let (bx, by) = (
                    (x - origin.0 as i64).rem_euclid(sw as i64),
                    (y - origin.1 as i64).rem_euclid(sh as i64),
                );
                let p = match (bits.pixel(bx as u32, by as u32).unwrap(), bg) {
                    (1, _) => fg,
                    (_, Some(b)) => b,
                    _ => continue,
                };
                let d = want.pixel(x as u32, y as u32).unwrap();
                let m = mask & f.value_mask();
                want.set_pixel(x as u32, y as u32, (rop.apply(p, 0, d) & m) | (d & !m));
            }
        }
        let brush = Brush::Stipple {
            bits: bits.view(bits.bounds()).unwrap(),
            fg,
            bg,
            origin,
        };
        dst.fill_pattern(rect, &brush, rop, mask).unwrap();
        assert_eq!(dst.bytes(), want.bytes(), "case {case}: {f:?} {sw}x{sh} stipple at {origin:?}, rect {rect:?}, fg {fg:#x} bg {bg:?} {rop:?} mask {mask:#x}");
    }
    // Transparent stipples need a P/D mode, in fills and ternary blits.
    let bits = Surface::new(8, 8, Format::Index1Msb).unwrap();
    let brush = Brush::Stipple {
        bits: bits.view(bits.bounds()).unwrap(),
        fg: 1,
        bg: None,
        origin: (0, 0),
    };
    let mut dst = Surface::new(8, 8, Format::Index8).unwrap();
    assert_eq!(
        dst.fill_pattern(dst.bounds(), &brush, Rop3(0xCA), !0),
        Err(Error::TransparentStipple)
    );
    let src = Surface::new(8, 8, Format::Index8).unwrap();
    assert_eq!(
        rasterops::blit::copy_rop3(
            &src,
            src.bounds(),
            &mut dst,
            0,
            0,
            &brush,
            Rop3(0xCA),
            &rasterops::BlitOptions::new()
        ),
        Err(Error::TransparentStipple)
    );
}

/// Colour keys with a compare mask (Cirrus GR38/39): a pixel is
/// transparent when its compared bits equal the key's, against the
/// per-pixel rule, for source and result keys, fast paths on and off.
#[test]
fn masked_colour_keys_compare_only_their_bits() {
    use rasterops::{blit, BlitOptions, Format, KeyRule, Rect, Rop, Surface};
    let mut rng = Rng::new(0xc38);
    for case in 0..800 {
        let f = [Format::Index8, Format::Rgb565Le, Format::Xrgb8888, Format::Index4Lsb][case % 4];
        let (w, h) = (1 + (rng.next() % 20) as u32, 1 + (rng.next() % 5) as u32);
        let vm = f.value_mask();
        let (mut src, mut dst) = (Surface::new(w, h, f).unwrap(), Surface::new(w, h, f).unwrap());
        // Few distinct values, so that keys match often.
        for y in 0..h {
            for x in 0..w {
                src.set_pixel(x, y, ((rng.next() % 7) as u32 * 0x0101_0101) & vm);
                dst.set_pixel(x, y, rng.next() as u32 & vm);
            }
        }
        let (value, mask) = (((rng.next() % 7) as u32 * 0x0101_0101) & vm, rng.next() as u32);
        let rule = if rng.next() % 2 == 0 {
            KeyRule::Source
        } else {
            KeyRule::Result
        };
        let rop = if rng.next() % 2 == 0 { Rop::COPY } else { Rop::XOR };
        let cm = f.color_mask() & mask;
        let mut want = dst.clone();
        for y in 0..h {
            for x in 0..w {
                let (s, d) = (src.pixel(x, y).unwrap(), dst.pixel(x, y).unwrap());
                let r = rop.apply(s, d) & vm;
                let compared = if rule == KeyRule::Source { s } else { r };
                if compared & cm != value & cm {
                    want.set_pixel(x, y, r);
                }
            }
        }
        let o = BlitOptions::new().rop(rop).color_key_masked(value, mask, rule);
        let mut general = dst.clone();
        blit::copy(&src, Rect::new(0, 0, w, h), &mut dst, 0, 0, &o).unwrap();
        blit::with_general_path(|| blit::copy(&src, Rect::new(0, 0, w, h), &mut general, 0, 0, &o).unwrap());
        assert_eq!(
            dst.bytes(),
            want.bytes(),
            "case {case}: {f:?} key {value:#x}/{mask:#x} {rule:?} {rop:?}"
        );
        assert_eq!(general.bytes(), want.bytes(), "case {case} (general path)");
    }
}

/// Transparent inverted expansion reads only the glyphs' part of the
/// source; glyph rectangles far outside it (extreme coordinates included)
/// draw what the same glyphs draw from a complemented copy of the whole
/// source.
#[test]
fn inverted_transparent_expansion_matches_a_complemented_source() {
    use rasterops::{blit, BlitOptions, Format, MonoOptions, Rect, Rop, Surface};
    let mut rng = Rng::new(0x1e7);
    let mut font = Surface::new(40, 9, Format::Index1Msb).unwrap();
    for y in 0..9 {
        for x in 0..40 {
            font.set_pixel(x, y, (rng.next() % 2) as u32);
        }
    }
    let mut complemented = Surface::new(40, 9, Format::Index1Msb).unwrap();
    blit::copy(
        &font,
        font.bounds(),
        &mut complemented,
        0,
        0,
        &BlitOptions::new().rop(Rop::COPY_INVERTED),
    )
    .unwrap();
    let glyphs = [
        (Rect::new(3, 1, 8, 7), 2, 1),
        (Rect::new(-5, -2, 12, 6), 20, 3),
        (Rect::new(35, 4, 20, 9), -3, 0),
        (Rect::new(i32::MIN + 1, 0, u32::MAX, 9), i32::MAX - 4, 2),
        (Rect::new(12, 2, 6, 3), i32::MIN, i32::MIN),
        (Rect::new(100, 100, 5, 5), 0, 0),
    ];
    let o = MonoOptions::transparent(0x00ab_cdef).rop(Rop::XOR);
    let mut got = Surface::new(48, 12, Format::Xrgb8888).unwrap();
    got.fill(got.bounds(), 0x0012_3456);
    let mut want = got.clone();
    blit::expand_mono_many(&font, &glyphs, &mut got, &o.invert_source(true)).unwrap();
    blit::expand_mono_many(&complemented, &glyphs, &mut want, &o).unwrap();
    assert_eq!(got.bytes(), want.bytes());
}
