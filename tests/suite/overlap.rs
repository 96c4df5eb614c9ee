//! Overlapping copies in all eight directions, by one pixel and by one bit,
//! within one surface and through two aliasing views, against a copy made
//! through a temporary buffer.

use crate::common;
use common::{ref_copy, rop3_of_sd, Geo, RefKey, Rng};
use rasterops::{blit, BlitOptions, Format, RawBytes, Rect, Rop, Surface};

const DIRS: [(i32, i32); 8] = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1)];

fn check_within(format: Format, w: u32, h: u32, rop: Rop) {
    let bpp = format.bits_per_pixel() as usize;
    let stride = (w as usize * bpp).div_ceil(8) + 3;
    let g = Geo {
        format,
        w,
        h,
        stride,
        bit_offset: 0,
        guard: 0,
    };
    let mut rng = Rng::new(w as u64 * 31 + h as u64);
    for (dx, dy) in DIRS {
        let mut mem = rng.bytes(g.len());
        let before = mem.clone();
        let mut want = mem.clone();
        let r = (1, 1, w - 2, h - 2);
        ref_copy(
            &g,
            &before,
            r,
            &g,
            &mut want,
            1 + dx,
            1 + dy,
            rop3_of_sd(rop.code()),
            u32::MAX,
            RefKey::None,
            &[],
            None,
        );
        let mut s = Surface::from_bytes(&mut mem[..], w, h, stride, format).unwrap();
        s.copy_within(
            Rect::new(r.0, r.1, r.2, r.3),
            1 + dx,
            1 + dy,
            &BlitOptions::new().rop(rop),
        )
        .unwrap();
        assert_eq!(mem, want, "{format:?} direction ({dx},{dy}) rop {rop:?}");
    }
}

#[test]
fn one_pixel_every_direction_every_format() {
    for f in Format::ALL {
        for rop in [Rop::COPY, Rop::XOR, Rop::OR_INVERTED] {
            check_within(f, 37, 9, rop);
        }
    }
}

#[test]
fn one_bit_every_direction() {
    // 1 bpp: a shift by one pixel is a shift by one bit.
    for f in [Format::Index1Msb, Format::Index1Lsb] {
        check_within(f, 70, 6, Rop::COPY);
        check_within(f, 9, 4, Rop::XOR);
    }
}

#[test]
fn scroll_a_full_screen_up_and_left() {
    // The shape of a terminal: scroll up one text line, left by one column.
    let (w, h) = (64u32, 48u32);
    let mut s = Surface::new(w, h, Format::Xrgb8888).unwrap();
    for y in 0..h {
        for x in 0..w {
            s.set_pixel(x, y, y << 8 | x);
        }
    }
    s.copy_within(Rect::new(0, 8, w, h - 8), 0, 0, &BlitOptions::new())
        .unwrap();
    s.copy_within(Rect::new(1, 0, w - 1, h), 0, 0, &BlitOptions::new())
        .unwrap();
    for y in 0..h - 8 {
        for x in 0..w - 1 {
            assert_eq!(s.pixel(x, y), Some((y + 8) << 8 | (x + 1)));
        }
    }
}

/// Two views of one buffer, the destination shifted by `shift` bytes (and
/// so overlapping the source) with the same or another stride.
fn aliasing(format: Format, shift: isize, dst_stride_extra: usize, bit: u8) {
    let (w, h) = (23u32, 7u32);
    let bpp = format.bits_per_pixel() as usize;
    let sg = Geo {
        format,
        w,
        h,
        stride: (bit as usize + w as usize * bpp).div_ceil(8) + 2,
        bit_offset: bit as usize,
        guard: 0,
    };
    let dg = Geo {
        stride: sg.stride + dst_stride_extra,
        ..sg
    };
    let base = 64usize;
    let total = base * 2 + sg.len().max(dg.len()) + 64;
    let mut rng = Rng::new(total as u64 + bit as u64);
    let mut mem = rng.bytes(total);
    let before = mem.clone();
    let mut want = mem.clone();
    let doff = (base as isize + shift) as usize;
    ref_copy(
        &sg,
        &before[base..],
        (0, 0, w, h),
        &dg,
        &mut want[doff..],
        0,
        0,
        rop3_of_sd(3),
        u32::MAX,
        RefKey::None,
        &[],
        None,
    );
    let p = mem.as_mut_ptr();
    // SAFETY: both views lie inside `mem`, which outlives them; `mem` is not
    // touched through a reference while they are in use.
    let (a, b) = unsafe {
        (
            RawBytes::new(p.add(base), sg.len()),
            RawBytes::new(p.add(doff), dg.len()),
        )
    };
    let src = Surface::from_bytes_at_bit(a, w, h, sg.stride, format, bit).unwrap();
    let mut dst = Surface::from_bytes_at_bit(b, w, h, dg.stride, format, bit).unwrap();
    blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new()).unwrap();
    assert_eq!(
        mem, want,
        "{format:?} shift {shift} stride+{dst_stride_extra} bit {bit}"
    );
}

#[test]
fn aliasing_views_are_copied_by_address() {
    for f in [
        Format::Xrgb8888,
        Format::Rgb888,
        Format::Rgb565Le,
        Format::Index8,
        Format::Index1Msb,
        Format::Index4Lsb,
    ] {
        for shift in [-33, -5, -1, 1, 4, 33] {
            for extra in [0, 3] {
                aliasing(f, shift, extra, 0);
            }
        }
    }
    for bit in 1..8 {
        aliasing(Format::Index1Msb, 1, 0, bit);
        aliasing(Format::Index1Lsb, -1, 0, bit);
    }
}
