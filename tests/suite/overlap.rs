//! Overlapping copies in all eight directions, by one pixel and by one bit,
//! within one surface and through two aliasing views, against a copy made
//! through a temporary buffer.

use crate::common;
use common::{ref_copy, rop3_of_sd, Geo, RefKey, Rng};
use rasterops::blit::Region;
use rasterops::{blit, BlitOptions, Format, KeyRule, Rect, Rop, Surface};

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
    let src = Region::new(base, w, h, sg.stride, format).at_bit(bit);
    let dst = Region::new(doff, w, h, dg.stride, format).at_bit(bit);
    blit::copy_in(&mut mem, &src, src.bounds(), &dst, 0, 0, &BlitOptions::new()).unwrap();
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

/// X11's GraphicsExpose rectangles: the destination pixels of a copy whose
/// source pixel lies outside the source surface, exactly, as at most four
/// disjoint rectangles in band order (above, left, right, below the copied
/// part); and the copy itself is `copy`'s.
#[test]
fn exposed_rectangles_are_the_pixels_without_source() {
    let mut rng = Rng::new(0xe7);
    let mut shapes = [0usize; 5];
    for _ in 0..3000 {
        let r = |rng: &mut Rng, lo: i64, hi: i64| lo + (rng.next() % (hi - lo + 1) as u64) as i64;
        let (sw, sh) = (r(&mut rng, 1, 12) as u32, r(&mut rng, 1, 12) as u32);
        let (dw, dh) = (r(&mut rng, 1, 12) as u32, r(&mut rng, 1, 12) as u32);
        let src_rect = Rect::new(
            r(&mut rng, -8, 14) as i32,
            r(&mut rng, -8, 14) as i32,
            r(&mut rng, 0, 16) as u32,
            r(&mut rng, 0, 16) as u32,
        );
        let (dx, dy) = (r(&mut rng, -8, 14) as i32, r(&mut rng, -8, 14) as i32);
        let within = rng.next() % 4 == 0;
        let (sw, sh) = if within { (dw, dh) } else { (sw, sh) };
        let mut src = Surface::new(sw, sh, Format::Xrgb8888).unwrap();
        for y in 0..sh {
            for x in 0..sw {
                src.set_pixel(x, y, 1 + y * 64 + x);
            }
        }
        let o = BlitOptions::new();
        // Within one surface the destination starts as the source.
        let mut dst = if within {
            src.clone()
        } else {
            Surface::new(dw, dh, Format::Xrgb8888).unwrap()
        };
        let mut want_pixels = dst.clone();
        let e = if within {
            want_pixels.copy_within(src_rect, dx, dy, &o).unwrap();
            dst.copy_within_exposing(src_rect, dx, dy, &o).unwrap()
        } else {
            blit::copy(&src, src_rect, &mut want_pixels, dx, dy, &o).unwrap();
            blit::copy_exposing(&src, src_rect, &mut dst, dx, dy, &o).unwrap()
        };
        assert_eq!(dst.bytes(), want_pixels.bytes());
        shapes[e.len()] += 1;
        // Per pixel: exposed iff in the copy's destination and its source
        // pixel is outside the source surface.
        for y in 0..dh as i64 {
            for x in 0..dw as i64 {
                let (i, j) = (x - dx as i64, y - dy as i64);
                let in_dest = i >= 0 && j >= 0 && i < src_rect.w as i64 && j < src_rect.h as i64;
                let (sx, sy) = (src_rect.x as i64 + i, src_rect.y as i64 + j);
                let has_src = sx >= 0 && sy >= 0 && sx < sw as i64 && sy < sh as i64;
                let want = in_dest && !has_src;
                let hits = e.iter().filter(|r| r.contains(x as i32, y as i32)).count();
                assert_eq!(
                    hits,
                    usize::from(want),
                    "({x},{y}) {src_rect:?} {sw}x{sh} -> ({dx},{dy}) {dw}x{dh}: {e:?}"
                );
            }
        }
        // Band order: by top edge, and left before right within a band.
        for p in e.windows(2) {
            assert!((p[0].y, p[0].x) < (p[1].y, p[1].x), "{e:?}");
        }
    }
    // Every count from none to four occurred.
    assert!(shapes.iter().all(|&n| n > 0), "{shapes:?}");
}

/// `Walk::Forward` / `Backward` against a literal walk of the bytes in
/// address order, each read as the walk left it (what a blitter chip
/// does): one surface and two aliasing regions of one buffer, whole-byte
/// formats, every two-operand mode, random plane masks, colour keys on the
/// source or the result (a pixel at a time); bytes outside the rectangle
/// untouched. Without overlap a walk changes nothing.
#[test]
fn walked_copies_are_the_chip_s_byte_order() {
    use rasterops::blit::Walk;
    let mut rng = Rng::new(0x3a1c);
    let formats = [Format::Index8, Format::Rgb565Le, Format::Rgb888, Format::Xrgb8888];
    let mut overlapping = 0;
    for case in 0..1500 {
        let f = formats[case % formats.len()];
        let bpp = f.bytes_per_pixel().unwrap();
        let r = |rng: &mut Rng, lo: u64, hi: u64| lo + rng.next() % (hi - lo + 1);
        let (w, h) = (r(&mut rng, 1, 9) as u32, r(&mut rng, 1, 6) as u32);
        let row = w as usize * bpp;
        let (ss, ds) = (row + r(&mut rng, 0, 5) as usize, row + r(&mut rng, 0, 5) as usize);
        let same_stride = rng.next() % 2 == 0;
        let ds = if same_stride { ss } else { ds };
        let mem_len = 160;
        let (so, doff) = (r(&mut rng, 0, 40) as usize, r(&mut rng, 0, 40) as usize);
        if so + (h as usize - 1) * ss + row > mem_len || doff + (h as usize - 1) * ds + row > mem_len {
            continue;
        }
        let rop = Rop::from_code((rng.next() % 16) as u8).unwrap();
        let mask = if rng.next() % 2 == 0 {
            u32::MAX
        } else {
            rng.next() as u32
        };
        let walk = if rng.next() % 2 == 0 {
            Walk::Forward
        } else {
            Walk::Backward
        };
        let mut mem: Vec<u8> = (0..mem_len).map(|_| rng.next() as u8).collect();
        // A third of the cases with a colour key (a chip's transparent
        // blit), on the source or on the result, under a compare mask.
        let key = match rng.next() % 6 {
            0 => Some((rng.next() as u32, KeyRule::Source)),
            1 => Some((rng.next() as u32, KeyRule::Result)),
            _ => None,
        };
        let key_mask = if rng.next() % 2 == 0 {
            u32::MAX
        } else {
            rng.next() as u32 | 0xf0
        };
        // The literal walk: a byte at a time, or with a key a pixel at a
        // time, its whole result compared before any byte is written.
        let mut want = mem.clone();
        let mut mb = [0u8; 4];
        f.store(mask & f.value_mask(), &mut mb).unwrap();
        let step = if key.is_some() { bpp } else { 1 };
        let n = h as usize * row / step;
        let raw = |b: &[u8]| b.iter().rev().fold(0u32, |v, &x| v << 8 | x as u32);
        for i in 0..n {
            let k = if walk == Walk::Forward { i } else { n - 1 - i };
            let (y, b) = (k / (row / step), k % (row / step) * step);
            let (sa, da) = (so + y * ss + b, doff + y * ds + b);
            let sv: Vec<u8> = want[sa..sa + step].to_vec();
            let out: Vec<u8> = (0..step)
                .map(|j| rop.apply(sv[j] as u32, want[da + j] as u32) as u8)
                .collect();
            if let Some((value, rule)) = key {
                // Little-endian raw values, the colour bits compared.
                let cm = f.color_mask() & key_mask;
                let tested = if rule == KeyRule::Source { &sv } else { &out };
                if raw(tested) & cm == value & cm {
                    continue;
                }
            }
            for j in 0..step {
                let m = mb[(b + j) % bpp];
                want[da + j] = (out[j] & m) | (want[da + j] & !m);
            }
        }
        let mut o = BlitOptions::new().rop(rop).plane_mask(mask).walk(walk);
        if let Some((value, rule)) = key {
            o = o.color_key_masked(value, key_mask, rule);
        }
        // Two regions of one buffer, as a chip's registers name them; a
        // backward walk by its last bytes half the time, as the chip does.
        let (src, dst) = if walk == Walk::Backward && rng.next() % 2 == 0 {
            let last = |o: usize, s: usize| o + (h as usize - 1) * s + row - 1;
            (
                Region::ending_at(last(so, ss), w, h, ss, f).unwrap(),
                Region::ending_at(last(doff, ds), w, h, ds, f).unwrap(),
            )
        } else {
            (Region::new(so, w, h, ss, f), Region::new(doff, w, h, ds, f))
        };
        assert_eq!((src.offset, dst.offset), (so, doff));
        blit::copy_in(&mut mem, &src, src.bounds(), &dst, 0, 0, &o).unwrap();
        let shares = so < doff + (h as usize - 1) * ds + row && doff < so + (h as usize - 1) * ss + row;
        overlapping += usize::from(shares);
        if !shares {
            // No overlap: the memmove result, which is the walk's too.
            assert_eq!(mem, want, "case {case}");
            continue;
        }
        assert_eq!(
            mem, want,
            "case {case}: {f:?} {w}x{h} src @{so}/{ss} dst @{doff}/{ds} {rop:?} mask {mask:#x} {walk:?} key {key:?}/{key_mask:#x}"
        );
    }
    assert!(overlapping > 300, "{overlapping}");
    // The fill trick within one surface, and the default unchanged.
    let mut s = Surface::from_bytes(vec![9u8, 1, 2, 3, 4], 5, 1, 5, Format::Index8).unwrap();
    s.copy_within(Rect::new(0, 0, 4, 1), 1, 0, &BlitOptions::new().walk(Walk::Forward))
        .unwrap();
    assert_eq!(s.bytes(), &[9, 9, 9, 9, 9]);
    let mut s = Surface::from_bytes(vec![9u8, 1, 2, 3, 4], 5, 1, 5, Format::Index8).unwrap();
    s.copy_within(Rect::new(0, 0, 4, 1), 1, 0, &BlitOptions::new()).unwrap();
    assert_eq!(s.bytes(), &[9, 9, 1, 2, 3]);
    let mut s = Surface::from_bytes(vec![0u8, 1, 2, 3, 9], 5, 1, 5, Format::Index8).unwrap();
    s.copy_within(Rect::new(1, 0, 4, 1), 0, 0, &BlitOptions::new().walk(Walk::Backward))
        .unwrap();
    assert_eq!(s.bytes(), &[9, 9, 9, 9, 9]);
}

/// Scrolls by a few pixels of rectangles nearly as wide as their surface
/// (through `copy_within` and through `copy_in` on a region),
/// whose rows leave short gaps (the bytes of the pixels outside the
/// rectangle, and the stride's padding): the engine moves such rows and
/// their gaps in one memmove and puts the gaps back. Tall cases need more
/// than one group of rows; shifts along the row carry the gaps' bytes,
/// vertical ones save them. Against the reference through a temporary.
#[test]
fn scrolls_with_short_gaps_between_rows_match_the_reference() {
    let mut rng = Rng::new(0x5c20_11ed);
    let formats = [Format::Index8, Format::Rgb565Le, Format::Rgb888, Format::Xrgb8888];
    let (mut carried, mut saved, mut grouped) = (0, 0, 0);
    for case in 0..400 {
        let format = formats[rng.next() as usize % formats.len()];
        let bpp = format.bits_per_pixel() as usize / 8;
        let w = 8 + (rng.next() % 72) as u32;
        let h = if case % 8 == 0 {
            1000 + (rng.next() % 1200) as u32
        } else {
            2 + (rng.next() % 40) as u32
        };
        // Tight rows in half the cases (the usual surface).
        let stride = w as usize * bpp + if case % 4 < 2 { 0 } else { (rng.next() % 9) as usize };
        let g = Geo {
            format,
            w,
            h,
            stride,
            bit_offset: 0,
            guard: 0,
        };
        // Half the cases scroll along the row alone, by up to 3 pixels.
        let ddx = (rng.next() % 7) as i32 - 3;
        let ddy = if case % 2 == 1 { 0 } else { (rng.next() % 5) as i32 - 2 };
        // The rectangle leaves 0..=2 pixels of the row out beyond the shift.
        let cut = if case % 3 == 0 { (rng.next() % 3) as u32 } else { 0 };
        let rw = w - ddx.unsigned_abs() - cut;
        let rh = h - ddy.unsigned_abs();
        let (sx, sy) = ((-ddx).max(0), (-ddy).max(0));
        let (dx, dy) = (sx + ddx, sy + ddy);
        let mut mem = rng.bytes(g.len());
        let before = mem.clone();
        let mut want = mem.clone();
        let r = (sx, sy, rw, rh);
        ref_copy(
            &g,
            &before,
            r,
            &g,
            &mut want,
            dx,
            dy,
            0xCC,
            u32::MAX,
            RefKey::None,
            &[],
            None,
        );
        // The same scroll through a surface and through a region of the
        // buffer (`copy_in`, an emulator's address-based call).
        let mut by_region = mem.clone();
        let mut s = Surface::from_bytes(&mut mem[..], w, h, stride, format).unwrap();
        s.copy_within(Rect::new(sx, sy, rw, rh), dx, dy, &BlitOptions::new())
            .unwrap();
        let screen = Region::new(0, w, h, stride, format);
        let r = Rect::new(sx, sy, rw, rh);
        blit::copy_in(&mut by_region, &screen, r, &screen, dx, dy, &BlitOptions::new()).unwrap();
        for (got, how) in [(&mem, "copy_within"), (&by_region, "copy_in")] {
            assert!(
                *got == want,
                "{how} {format:?} {w}x{h} stride {stride}, ({sx},{sy}) {rw}x{rh} to ({dx},{dy}): {}",
                common::pixel_diff(&g, got, &want)
            );
        }
        // Which of the engine's cases this was (its conditions, restated).
        let (nb, gap) = (rw as usize * bpp, stride - rw as usize * bpp);
        let delta = ((sy - dy) as isize * stride as isize + (sx - dx) as isize * bpp as isize).unsigned_abs();
        if gap * 4 <= nb && gap <= 64 && rh > 1 && gap > 0 {
            if (gap..=nb).contains(&delta) {
                carried += 1;
            } else {
                saved += 1;
                grouped += usize::from(gap * (rh as usize - 1) > 4096);
            }
        }
    }
    assert!(carried > 50 && saved > 50 && grouped > 5, "{carried} {saved} {grouped}");
}
