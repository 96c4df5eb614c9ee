//! Pixel formats against the reference conversions in `common`, the
//! padding-bit rule, and the static pixel types.

use crate::common;
use common::*;
use rasterops::format::{Argb8888, Bgra8888, Rgb565Be, Rgb565Le, Rgb888, Xrgb1555Be, Xrgb8888};
use rasterops::{blit, BlitOptions, Format, KeyRule, Pixel, Rect, Rop, Surface};

#[test]
fn to_and_from_argb_match_the_reference_for_every_format() {
    let mut rng = Rng::new(42);
    for f in Format::ALL {
        if f.is_indexed() {
            continue;
        }
        // Every value of the 16-bit formats, random values of the others.
        let values: Vec<u32> = if f.bits_per_pixel() == 16 {
            (0..=0xffff).collect()
        } else {
            (0..20_000).map(|_| rng.next() as u32 & f.value_mask()).collect()
        };
        for raw in values {
            assert_eq!(f.to_argb(raw), ref_to_argb(f, raw, &[]), "{f:?} to_argb({raw:#x})");
        }
        for _ in 0..20_000 {
            let argb = rng.next() as u32;
            assert_eq!(
                f.from_argb(argb),
                Some(ref_from_argb(f, argb)),
                "{f:?} from_argb({argb:#x})"
            );
        }
    }
}

#[test]
fn lossless_round_trips() {
    // Every stored colour survives a trip through ARGB (padding set).
    for f in [
        Format::Rgb565Le,
        Format::Rgb565Be,
        Format::Xrgb1555Le,
        Format::Xrgb1555Be,
    ] {
        for raw in 0..=0xffffu32 {
            let back = f.from_argb(f.to_argb(raw)).unwrap();
            assert_eq!(back & f.color_mask(), raw & f.color_mask(), "{f:?} {raw:#x}");
            assert_eq!(back & f.padding_mask(), f.padding_mask(), "padding set to ones");
        }
    }
    let mut rng = Rng::new(9);
    for f in [
        Format::Rgb888,
        Format::Xrgb8888,
        Format::Argb8888,
        Format::Bgra8888,
        Format::Rgba8888,
    ] {
        for _ in 0..10_000 {
            let raw = rng.next() as u32 & f.value_mask();
            assert_eq!(
                f.from_argb(f.to_argb(raw)).unwrap() & f.color_mask(),
                raw & f.color_mask()
            );
        }
    }
    // Premultiplied: opaque pixels are lossless; a premultiplied pixel goes
    // to straight and back within one step of rounding per channel.
    for _ in 0..10_000 {
        let raw = rng.next() as u32;
        let a = raw >> 24;
        let clamp = |c: u32| c.min(a);
        let valid = a << 24 | clamp(raw >> 16 & 255) << 16 | clamp(raw >> 8 & 255) << 8 | clamp(raw & 255);
        let f = Format::Rgba8888Premul;
        let back = f.from_argb(f.to_argb(valid)).unwrap();
        for sh in [0, 8, 16] {
            let (x, y) = ((valid >> sh) & 255, (back >> sh) & 255);
            assert!(x.abs_diff(y) <= 1, "{valid:#x} -> {back:#x}");
        }
        assert_eq!(back >> 24, a);
    }
}

#[test]
fn byte_layouts_are_the_documented_ones() {
    // Opaque orange 0xffff8000 in each format, as bytes in memory.
    let c = 0xffff_8000u32;
    let cases: [(Format, &[u8]); 9] = [
        (Format::Xrgb8888, &[0x00, 0x80, 0xff, 0xff]),
        (Format::Argb8888, &[0x00, 0x80, 0xff, 0xff]),
        (Format::Bgra8888, &[0xff, 0xff, 0x80, 0x00]),
        (Format::Rgba8888, &[0xff, 0x80, 0x00, 0xff]),
        (Format::Rgba8888Premul, &[0xff, 0x80, 0x00, 0xff]),
        (Format::Rgb888, &[0x00, 0x80, 0xff]),
        // r=31, g=round(128*63/255)=32, b=0: 0b11111_100000_00000 = 0xfc00.
        (Format::Rgb565Le, &[0x00, 0xfc]),
        (Format::Rgb565Be, &[0xfc, 0x00]),
        // x=1, r=31, g=round(128*31/255)=16, b=0: 0xfe00.
        (Format::Xrgb1555Be, &[0xfe, 0x00]),
    ];
    for (f, bytes) in cases {
        let mut s = Surface::new(1, 1, f).unwrap();
        s.fill(s.bounds(), f.from_argb(c).unwrap());
        assert_eq!(s.bytes(), bytes, "{f:?}");
    }
}

#[test]
fn static_types_agree_with_the_runtime_format() {
    fn check<P: Pixel + core::fmt::Debug + PartialEq>(raws: &[u32]) {
        let mut s = Surface::new_typed::<P>(raws.len() as u32, 1).unwrap();
        for (x, &r) in raws.iter().enumerate() {
            s.set_pixel(x as u32, 0, r);
        }
        let row = s.row_typed::<P>(0).unwrap();
        for (p, &r) in row.iter().zip(raws) {
            assert_eq!(p.raw(), r & P::FORMAT.value_mask());
            assert_eq!(P::from_raw(r), *p);
        }
    }
    let raws = [0x1234_5678, 0xdead_beef, 0, u32::MAX];
    check::<Xrgb8888>(&raws);
    check::<Argb8888>(&raws);
    check::<Bgra8888>(&raws);
    check::<Rgb888>(&raws);
    check::<Rgb565Le>(&raws);
    check::<Rgb565Be>(&raws);
    check::<Xrgb1555Be>(&raws);
    let s = Surface::new(2, 1, Format::Index8).unwrap();
    assert!(s.row_typed::<Xrgb8888>(0).is_err(), "format mismatch is refused");
}

#[test]
fn rops_act_on_padding_bits_but_keys_ignore_them() {
    // The documented rule: a Rop works on every stored bit, X included...
    let mut s = Surface::new(4, 1, Format::Xrgb8888).unwrap();
    s.fill(s.bounds(), 0x00ab_cdef);
    s.fill_rop(s.bounds(), 0xff00_0000, Rop::XOR, !0);
    assert_eq!(s.pixel(0, 0), Some(0xffab_cdef));
    // ...and no comparison sees it: a source key matches pixels that differ
    // from it only in X, for both key rules and for 1555 too.
    for (f, key, a, b) in [
        (Format::Xrgb8888, 0x0011_2233u32, 0x0011_2233u32, 0xff11_2233u32),
        (Format::Xrgb1555Le, 0x1234, 0x1234, 0x9234),
    ] {
        let mut src = Surface::new(2, 1, f).unwrap();
        src.set_pixel(0, 0, a);
        src.set_pixel(1, 0, b);
        for rule in [KeyRule::Source, KeyRule::Result] {
            let mut dst = Surface::new(2, 1, f).unwrap();
            dst.fill(dst.bounds(), 0x5555);
            let before = dst.bytes().to_vec();
            blit::copy(
                &src,
                src.bounds(),
                &mut dst,
                0,
                0,
                &BlitOptions::new().color_key(key, rule),
            )
            .unwrap();
            assert_eq!(
                dst.bytes(),
                &before[..],
                "{f:?} {rule:?}: padding leaked into the key compare"
            );
            // With the key's own padding flipped, the same.
            let flipped = key ^ f.padding_mask();
            blit::copy(
                &src,
                src.bounds(),
                &mut dst,
                0,
                0,
                &BlitOptions::new().color_key(flipped, rule),
            )
            .unwrap();
            assert_eq!(dst.bytes(), &before[..], "{f:?} {rule:?}: key padding compared");
        }
    }
}

#[test]
fn indexed_rops_act_on_indices_so_xor_twice_restores() {
    for f in [Format::Index1Msb, Format::Index2Lsb, Format::Index4Msb, Format::Index8] {
        let mut rng = Rng::new(f.bits_per_pixel() as u64);
        let mut s = Surface::new(13, 5, f).unwrap();
        let bytes = rng.bytes(s.bytes().len());
        s.bytes_mut().copy_from_slice(&bytes);
        let before = s.bytes().to_vec();
        let r = Rect::new(1, 1, 11, 3);
        s.fill_rop(r, 0xff, Rop::XOR, !0);
        assert_ne!(s.bytes(), &before[..]);
        s.fill_rop(r, 0xff, Rop::XOR, !0);
        assert_eq!(s.bytes(), &before[..], "{f:?}");
    }
}

#[test]
fn palette_expansion_to_direct_colour() {
    let pal = [0xff00_0000, 0xffff_0000, 0xff00_ff00, 0xff00_00ff];
    let mut src = Surface::new(4, 1, Format::Index2Msb).unwrap();
    for x in 0..4 {
        src.set_pixel(x, 0, x);
    }
    let mut dst = Surface::new(4, 1, Format::Rgb565Le).unwrap();
    blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new().palette(&pal)).unwrap();
    let got: Vec<u32> = (0..4).map(|x| dst.pixel(x, 0).unwrap()).collect();
    assert_eq!(got, vec![0x0000, 0xf800, 0x07e0, 0x001f]);
}

/// Copies between every pair of 32-bit formats, fast paths on and off,
/// equal the documented conversion per pixel (`from_argb(to_argb(p))`):
/// the byte-moving fast path serves the pairs whose alpha means the same,
/// the general loop the rest, and both must agree with the formula.
#[test]
fn copies_between_32_bit_formats_are_the_per_pixel_conversion() {
    let formats = [
        Format::Xrgb8888,
        Format::Argb8888,
        Format::Bgra8888,
        Format::Rgba8888,
        Format::Rgba8888Premul,
    ];
    let mut rng = Rng::new(0x32);
    for sf in formats {
        for df in formats {
            let (w, h) = (37, 5);
            let mut src = Surface::new(w, h, sf).unwrap();
            for y in 0..h {
                for x in 0..w {
                    // Valid stored values: premultiplied colour never exceeds alpha.
                    let argb = rng.next() as u32;
                    src.set_pixel(x, y, sf.from_argb(argb).unwrap());
                }
            }
            for general in [false, true] {
                let mut dst = Surface::new(w + 3, h + 2, df).unwrap();
                dst.fill(dst.bounds(), 0x5a5a_5a5a & df.value_mask());
                let before = dst.clone();
                let run = |dst: &mut Surface<Vec<u8>>| {
                    blit::copy(&src, Rect::new(1, 0, w - 1, h), dst, 2, 1, &BlitOptions::new()).unwrap()
                };
                if general {
                    blit::with_general_path(|| run(&mut dst));
                } else {
                    run(&mut dst);
                }
                for y in 0..h + 2 {
                    for x in 0..w + 3 {
                        let inside = (2..w + 1).contains(&x) && (1..h + 1).contains(&y);
                        let want = if inside {
                            df.from_argb(sf.to_argb(src.pixel(x - 1, y - 1).unwrap())).unwrap()
                        } else {
                            before.pixel(x, y).unwrap()
                        };
                        assert_eq!(
                            dst.pixel(x, y),
                            Some(want),
                            "{sf:?} -> {df:?} ({x},{y}) general {general}"
                        );
                    }
                }
            }
        }
    }
}

/// A fill of a whole tight surface is one long row inside the engine (the
/// rows follow each other without a gap): every pixel of every row gets
/// the value, for each whole-byte size (3-byte pixels cross the 48-byte
/// block at every phase), and a fill of part of the width leaves the rest.
#[test]
fn fills_of_whole_tight_surfaces_reach_every_pixel() {
    for format in [Format::Index8, Format::Rgb565Le, Format::Rgb888, Format::Xrgb8888] {
        let value = 0x00a5_c3e1 & format.value_mask();
        for w in 1..=40u32 {
            for h in 1..=5u32 {
                let mut s = Surface::new(w, h, format).unwrap();
                assert_eq!(s.stride(), w as usize * format.bytes_per_pixel().unwrap(), "tight");
                s.fill(s.bounds(), value);
                for y in 0..h {
                    for x in 0..w {
                        assert_eq!(s.pixel(x, y), Some(value), "{format:?} {w}x{h} at ({x}, {y})");
                    }
                }
                s.fill(Rect::new(0, 0, w / 2, h), 0);
                for y in 0..h {
                    for x in 0..w {
                        let want = if x < w / 2 { 0 } else { value };
                        assert_eq!(s.pixel(x, y), Some(want), "{format:?} {w}x{h} half at ({x}, {y})");
                    }
                }
            }
        }
    }
}
