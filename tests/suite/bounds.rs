//! Bad input gives an Error, never a panic; the last byte of a buffer is
//! usable and one past it is refused; padding and pixels outside the target
//! are never written. These are the classes of bug behind the Cirrus
//! blitter CVEs (2014-8106, 2016-9921, 2017-2615, 2017-2620).

use rasterops::{blit, BlitOptions, Error, Format, MonoOptions, Rect, Rop, Surface, MAX_DIMENSION};

#[test]
fn zero_and_enormous_sizes() {
    assert_eq!(Surface::new(0, 10, Format::Xrgb8888).unwrap_err(), Error::ZeroSize);
    assert_eq!(Surface::new(10, 0, Format::Xrgb8888).unwrap_err(), Error::ZeroSize);
    assert!(matches!(
        Surface::new(MAX_DIMENSION + 1, 1, Format::Index8),
        Err(Error::TooLarge { .. })
    ));
    // Within the dimension limit, but more bytes than can be allocated.
    assert!(matches!(
        Surface::new(MAX_DIMENSION, MAX_DIMENSION, Format::Xrgb8888),
        Err(Error::Overflow | Error::OutOfMemory)
    ));
    let b = [0u8; 16];
    assert_eq!(
        Surface::from_bytes(&b[..], 0, 1, 4, Format::Index8).unwrap_err(),
        Error::ZeroSize
    );
}

#[test]
fn stride_smaller_than_a_row_and_zero_stride() {
    let b = [0u8; 64];
    assert_eq!(
        Surface::from_bytes(&b[..], 4, 2, 15, Format::Xrgb8888).unwrap_err(),
        Error::StrideTooSmall { stride: 15, min: 16 }
    );
    assert_eq!(
        Surface::from_bytes(&b[..], 4, 2, 0, Format::Xrgb8888).unwrap_err(),
        Error::StrideTooSmall { stride: 0, min: 16 }
    );
    // A packed row at a bit offset needs the extra byte.
    assert_eq!(
        Surface::from_bytes_at_bit(&b[..], 8, 2, 1, Format::Index1Msb, 1).unwrap_err(),
        Error::StrideTooSmall { stride: 1, min: 2 }
    );
}

#[test]
fn last_byte_allowed_one_short_refused() {
    // 3 rows of 5 RGB888 pixels (15 bytes), stride 20: (3-1)*20 + 15 = 55.
    let b = [0u8; 55];
    assert!(Surface::from_bytes(&b[..], 5, 3, 20, Format::Rgb888).is_ok());
    assert_eq!(
        Surface::from_bytes(&b[..54], 5, 3, 20, Format::Rgb888).unwrap_err(),
        Error::BufferTooShort { len: 54, needed: 55 }
    );
    // And a blit into that exact buffer reaches the last byte without
    // touching past it (a guard byte follows in the real allocation).
    let mut mem = [0u8; 56];
    {
        let mut s = Surface::from_bytes(&mut mem[..55], 5, 3, 20, Format::Rgb888).unwrap();
        s.fill(Rect::new(-100, -100, 1000, 1000), 0x00ab_cdef);
    }
    assert_eq!(&mem[52..55], &[0xef, 0xcd, 0xab]);
    assert_eq!(mem[55], 0, "guard byte written");
    // Stride padding untouched.
    assert!(mem[15..20].iter().all(|&v| v == 0));
    assert!(mem[35..40].iter().all(|&v| v == 0));
}

#[test]
fn height_times_stride_overflowing_32_bits_and_usize() {
    // (h-1)*stride overflows 32 bits: must be computed in usize and refused
    // for a short buffer, not wrapped into a small number.
    let b = vec![0u8; 4096];
    let err = Surface::from_bytes(&b[..], 16, 65_537, 65_536, Format::Index8).unwrap_err();
    assert!(matches!(err, Error::BufferTooShort { needed, .. } if needed as u64 == 65_536u64 * 65_536 + 16));
    // (h-1)*stride overflows usize itself.
    let err = Surface::from_bytes(&b[..], 16, 1 << 24, usize::MAX / 2, Format::Index8).unwrap_err();
    assert_eq!(err, Error::Overflow);
    let err = Surface::from_bytes(&b[..], 16, 3, usize::MAX, Format::Index8).unwrap_err();
    assert_eq!(err, Error::Overflow);
}

#[test]
fn bit_offsets_must_be_pixel_boundaries() {
    let b = [0u8; 8];
    assert!(Surface::from_bytes_at_bit(&b[..], 4, 1, 3, Format::Index4Msb, 4).is_ok());
    assert_eq!(
        Surface::from_bytes_at_bit(&b[..], 4, 1, 2, Format::Index4Msb, 2).unwrap_err(),
        Error::BadBitOffset { bit_offset: 2 }
    );
    assert!(Surface::from_bytes_at_bit(&b[..], 1, 1, 4, Format::Index8, 1).is_err());
    assert!(Surface::from_bytes_at_bit(&b[..], 1, 1, 4, Format::Index1Msb, 8).is_err());
}

#[test]
fn rectangles_outside_clip_to_nothing() {
    let mut s = Surface::new(8, 8, Format::Xrgb8888).unwrap();
    let src = Surface::new(8, 8, Format::Xrgb8888).unwrap();
    let far = [
        Rect::new(i32::MIN, i32::MIN, u32::MAX, u32::MAX),
        Rect::new(i32::MAX, i32::MAX, u32::MAX, u32::MAX),
        Rect::new(8, 0, 10, 10),
        Rect::new(-10, 0, 10, 10),
        Rect::new(0, 0, 0, 5),
    ];
    for r in far {
        s.fill(r, 0xffff_ffff);
        blit::copy(&src, r, &mut s, i32::MAX, i32::MIN, &BlitOptions::new()).unwrap();
        blit::copy(&src, src.bounds(), &mut s, r.x, r.y, &BlitOptions::new()).unwrap();
        s.copy_within(r, i32::MIN, 3, &BlitOptions::new()).unwrap();
    }
    // Only the first rect covers the surface.
    assert!(s.bytes().iter().all(|&v| v == 0 || v == 0xff));
}

#[test]
fn impossible_conversions_are_errors_not_panics() {
    let direct = Surface::new(4, 4, Format::Xrgb8888).unwrap();
    let mut indexed = Surface::new(4, 4, Format::Index8).unwrap();
    assert_eq!(
        blit::copy(&direct, direct.bounds(), &mut indexed, 0, 0, &BlitOptions::new()).unwrap_err(),
        Error::UnsupportedConversion
    );
    let mut direct = direct;
    assert_eq!(
        blit::copy(&indexed, indexed.bounds(), &mut direct, 0, 0, &BlitOptions::new()).unwrap_err(),
        Error::MissingPalette
    );
    // Same errors when the geometry clips everything away.
    assert_eq!(
        blit::copy(&indexed, indexed.bounds(), &mut direct, 100, 100, &BlitOptions::new()).unwrap_err(),
        Error::MissingPalette
    );
    assert_eq!(
        blit::expand_mono(
            &direct,
            direct.bounds(),
            &mut indexed,
            0,
            0,
            &MonoOptions::transparent(1)
        )
        .unwrap_err(),
        Error::NotMono
    );
}

#[test]
fn noop_mode_and_zero_mask_never_write() {
    // A surface over read-only memory would fault on a write; here we check
    // the observable part: every byte, padding included, stays as it was.
    let mut mem: Vec<u8> = (0..=255).cycle().take(4 * 9 * 5 + 7).collect();
    let before = mem.clone();
    let src = Surface::new(9, 5, Format::Xrgb8888).unwrap();
    let mut d = Surface::from_bytes(&mut mem[..], 9, 5, 4 * 9 + 1, Format::Xrgb8888).unwrap();
    blit::copy(&src, src.bounds(), &mut d, 0, 0, &BlitOptions::new().rop(Rop::NOOP)).unwrap();
    d.fill_rop(d.bounds(), 0x1234, Rop::NOOP, !0);
    d.fill_rop(d.bounds(), 0x1234, Rop::SET, 0);
    assert_eq!(mem, before);
}

/// A conversion that needs a palette is an error even when the call would
/// write nothing: a plane mask of 0 or the no-op code, through
/// `copy_rop3`, `copy_rop3_in` and `copy` alike, clipped or not (the same
/// error the call reports when it does write).
#[test]
fn a_missing_palette_is_reported_when_nothing_is_written() {
    use rasterops::blit::{Brush, Region};
    use rasterops::Rop3;
    let indexed = Surface::new(4, 4, Format::Index8).unwrap();
    let mut direct = Surface::new(4, 4, Format::Rgba8888).unwrap();
    let full = BlitOptions::new();
    let masked = BlitOptions::new().plane_mask(0);
    for (rop, opts) in [
        (Rop3::SRCCOPY, &masked),
        (Rop3::NOP, &full),
        (Rop3::NOP, &masked),
        (Rop3::SRCCOPY, &full),
    ] {
        for at in [0, 100] {
            let got = blit::copy_rop3(
                &indexed,
                indexed.bounds(),
                &mut direct,
                at,
                at,
                &Brush::Solid(0),
                rop,
                opts,
            );
            assert_eq!(got, Err(Error::MissingPalette), "copy_rop3 {rop:?} at {at}");
        }
        // The same two surfaces as regions of one buffer.
        let mut buf = vec![0u8; 16 + 64];
        let (src, dst) = (
            Region::new(0, 4, 4, 4, Format::Index8),
            Region::new(16, 4, 4, 16, Format::Rgba8888),
        );
        let got = blit::copy_rop3_in(
            &mut buf,
            &src,
            Rect::from_size(4, 4),
            &dst,
            0,
            0,
            &Brush::Solid(0),
            rop,
            opts,
        );
        assert_eq!(got, Err(Error::MissingPalette), "copy_rop3_in {rop:?}");
    }
    for opts in [&masked, &full.rop(Rop::NOOP)] {
        for at in [0, 100] {
            let got = blit::copy(&indexed, indexed.bounds(), &mut direct, at, at, opts);
            assert_eq!(got, Err(Error::MissingPalette), "copy at {at}");
        }
    }
}
