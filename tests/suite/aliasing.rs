//! Every block transfer between aliasing `RawBytes` views of one buffer
//! behaves as if its whole source had been read first: random cases here,
//! the fuzz corpus (`fuzz/corpus/alias`) in `tests/suite/fuzz_corpus.rs`.

use crate::common;
use common::{alias_case, Rng};

fn cases() -> u64 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
        * 40
}

#[test]
fn every_operation_between_aliasing_views_reads_its_source_first() {
    let n = cases();
    let mut tried = [0u64; alias_case::OPS.len()];
    for seed in 0..n {
        for (op, t) in tried.iter_mut().enumerate() {
            let mut rng = Rng::new(seed * 31 + op as u64);
            if let Err(e) = alias_case::run_op(op, &mut rng) {
                panic!("seed {seed}: {e}");
            }
            *t += 1;
        }
    }
    for (name, t) in alias_case::OPS.iter().zip(tried) {
        println!("aliasing {name}: {t} inputs, all as if the source were read first");
    }
}

/// Item 1 of the reliability issue: a glyph held in video memory, colour
/// expanded into the same video memory at the same pitch, the destination
/// rows running into source rows not yet read.
#[test]
fn mono_expansion_from_video_memory_into_itself() {
    let stride = 64;
    let mut mem = vec![0u8; stride * 20];
    for (i, b) in mem.iter_mut().enumerate() {
        *b = (i as u8).wrapping_mul(37) ^ 0x5a;
    }
    let glyph = mem[..stride * 16].to_vec();
    let mut want = mem.clone();
    {
        let src = rasterops::Surface::from_bytes(&glyph[..], 8, 16, stride, rasterops::Format::Index1Msb).unwrap();
        // Destination: 8 pixels of 4 bytes, starting 40 bytes after the glyph: row i ends past
        // the start of glyph row i + 1.
        let mut dst = rasterops::Surface::from_bytes(
            &mut want[40..40 + 15 * stride + 32],
            8,
            16,
            stride,
            rasterops::Format::Xrgb8888,
        )
        .unwrap();
        let o = rasterops::MonoOptions::opaque(0x00ff_ffff, 0);
        rasterops::blit::expand_mono(&src, src.bounds(), &mut dst, 0, 0, &o).unwrap();
    }
    let base = mem.as_mut_ptr();
    // SAFETY: both views lie inside `mem`, which outlives them; no
    // reference to `mem` is used while they are.
    let (a, b) = unsafe {
        (
            rasterops::RawBytes::new(base, 16 * stride),
            rasterops::RawBytes::new(base.add(40), 15 * stride + 32),
        )
    };
    let src = rasterops::Surface::from_bytes(a, 8, 16, stride, rasterops::Format::Index1Msb).unwrap();
    let mut dst = rasterops::Surface::from_bytes(b, 8, 16, stride, rasterops::Format::Xrgb8888).unwrap();
    let o = rasterops::MonoOptions::opaque(0x00ff_ffff, 0);
    rasterops::blit::expand_mono(&src, src.bounds(), &mut dst, 0, 0, &o).unwrap();
    let first = mem.iter().zip(&want).position(|(a, b)| a != b);
    assert!(first.is_none(), "first difference at byte {first:?}");
}

/// A surface over raw memory is `Send`: a guest framebuffer drawn on one
/// thread and read on another (each half of the buffer by one thread, as
/// `RawBytes`' contract asks), with the bytes each wrote seen after the
/// join.
#[test]
fn raw_surfaces_move_to_other_threads() {
    fn send<T: Send>(t: T) -> T {
        t
    }
    let (w, h) = (16u32, 8u32);
    let mut vram = vec![0u8; (w * h * 4) as usize];
    let half = vram.len() / 2;
    let base = vram.as_mut_ptr();
    // SAFETY: `vram` outlives both views and is not touched until the
    // scope ends; the two views cover disjoint halves, one thread each.
    let (top, bottom) = unsafe {
        (
            rasterops::RawBytes::new(base, half),
            rasterops::RawBytes::new(base.add(half), half),
        )
    };
    std::thread::scope(|sc| {
        for (raw, value) in [(top, 0x0011_2233u32), (bottom, 0x0044_5566)] {
            let mut s = send(
                rasterops::Surface::from_bytes(raw, w, h / 2, (w * 4) as usize, rasterops::Format::Xrgb8888).unwrap(),
            );
            sc.spawn(move || s.fill(rasterops::Rect::new(0, 0, w, h / 2), value));
        }
    });
    let words: Vec<u32> = vram
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert!(words[..words.len() / 2].iter().all(|&p| p == 0x0011_2233));
    assert!(words[words.len() / 2..].iter().all(|&p| p == 0x0044_5566));
}

/// Regions of one buffer (`blit::copy_in`, `copy_rop3_in`,
/// `expand_mono_in`), overlapping or not, against the per-pixel
/// references applied as if the whole source were read first: random
/// formats (packed ones at bit offsets too), strides, offsets, modes,
/// plane masks and solid patterns; bytes outside the destination untouched.
#[test]
fn regions_of_one_buffer_match_the_references() {
    use common::cases::{geo, pick, range, rect};
    use common::{all_bits, ref_copy, rop3_of_sd, RefKey};
    use rasterops::blit::{self, Region};
    use rasterops::{BlitOptions, Brush, Format, MonoOptions, Rect, Rop, Rop3};
    let formats = [
        Format::Index8,
        Format::Rgb565Le,
        Format::Rgb888,
        Format::Xrgb8888,
        Format::Index4Msb,
        Format::Index1Lsb,
    ];
    let mut rng = Rng::new(0x5e91);
    let mut overlapping = 0;
    for case in 0..3000 {
        let op = case % 3;
        let df = pick(&mut rng, &formats);
        let sf = if op == 2 {
            pick(&mut rng, &[Format::Index1Msb, Format::Index1Lsb])
        } else {
            df
        };
        let (mut sg, mut dg) = (geo(&mut rng, sf), geo(&mut rng, df));
        (sg.guard, dg.guard) = (0, 0);
        let (so, doff) = (range(&mut rng, 0, 48) as usize, range(&mut rng, 0, 48) as usize);
        let total = (so + sg.span()).max(doff + dg.span()) + range(&mut rng, 0, 3) as usize;
        let mut mem = rng.bytes(total);
        let snapshot = mem.clone();
        let mut want = mem.clone();
        let r = rect(&mut rng);
        let (dx, dy) = (r.0 + range(&mut rng, -3, 3) as i32, r.1 + range(&mut rng, -2, 2) as i32);
        let code = (rng.next() % 16) as u8;
        let m = common::cases::mask(&mut rng);
        let p = rng.next() as u32 & all_bits(df);
        let rop3 = (rng.next() % 256) as u8;
        let src = Region::new(so, sg.w, sg.h, sg.stride, sf).at_bit(sg.bit_offset as u8);
        let dst = Region::new(doff, dg.w, dg.h, dg.stride, df).at_bit(dg.bit_offset as u8);
        let rr = Rect::new(r.0, r.1, r.2, r.3);
        let o = BlitOptions::new().rop(Rop::from_code(code).unwrap()).plane_mask(m);
        match op {
            0 => {
                ref_copy(
                    &sg,
                    &snapshot[so..],
                    r,
                    &dg,
                    &mut want[doff..],
                    dx,
                    dy,
                    rop3_of_sd(code),
                    m,
                    RefKey::None,
                    &[],
                    None,
                );
                blit::copy_in(&mut mem, &src, rr, &dst, dx, dy, &o).unwrap();
            }
            1 => {
                let pat = move |_: i64, _: i64| p;
                ref_copy(
                    &sg,
                    &snapshot[so..],
                    r,
                    &dg,
                    &mut want[doff..],
                    dx,
                    dy,
                    rop3,
                    m,
                    RefKey::None,
                    &[],
                    Some(&pat),
                );
                let o = BlitOptions::new().plane_mask(m);
                blit::copy_rop3_in(&mut mem, &src, rr, &dst, dx, dy, &Brush::Solid(p), Rop3(rop3), &o).unwrap();
            }
            _ => {
                let (fg, bg) = (rng.next() as u32, (rng.next() % 2 == 0).then(|| rng.next() as u32));
                common::ref_mono(
                    &sg,
                    &snapshot[so..],
                    r,
                    &dg,
                    &mut want[doff..],
                    (dx, dy),
                    (fg, bg),
                    code,
                    m,
                    false,
                );
                let o = MonoOptions::new(fg, bg)
                    .rop(Rop::from_code(code).unwrap())
                    .plane_mask(m);
                blit::expand_mono_in(&mut mem, &src, rr, &dst, dx, dy, &o).unwrap();
            }
        }
        overlapping += usize::from(so < doff + dg.span() && doff < so + sg.span());
        assert!(
            mem == want,
            "case {case} op {op}: {sg:?}@{so} -> {dg:?}@{doff} rect {r:?} to ({dx},{dy}) rop {code} rop3 {rop3:#x} mask {m:#x}: {}",
            common::pixel_diff(&dg, &mem[doff..], &want[doff..])
        );
    }
    assert!(overlapping > 1000, "{overlapping}");
}

/// Regions that do not fit their buffer are errors, never out-of-bounds
/// accesses; a backward blit's last byte names the region that ends there.
#[test]
fn regions_outside_the_buffer_are_refused() {
    use rasterops::blit::{self, Region};
    use rasterops::{BlitOptions, Error, Format, MonoOptions};
    let mut mem = vec![0u8; 64];
    let ok = Region::new(0, 4, 4, 16, Format::Xrgb8888);
    let o = BlitOptions::new();
    for bad in [
        Region::new(1, 4, 4, 16, Format::Xrgb8888),
        Region::new(64, 1, 1, 1, Format::Index8),
        Region::new(usize::MAX, 1, 1, 1, Format::Index8),
        Region::new(0, 4, 5, 16, Format::Xrgb8888),
        Region::new(0, 5, 1, 16, Format::Xrgb8888),
        Region::new(0, 0, 1, 16, Format::Xrgb8888),
        Region::new(0, 8, 1, 1, Format::Index1Msb).at_bit(3),
    ] {
        assert!(
            blit::copy_in(&mut mem, &ok, ok.bounds(), &bad, 0, 0, &o).is_err(),
            "{bad:?}"
        );
        assert!(
            blit::copy_in(&mut mem, &bad, bad.bounds(), &ok, 0, 0, &o).is_err(),
            "{bad:?}"
        );
        let mono = MonoOptions::opaque(1, 0);
        assert!(blit::expand_mono_in(&mut mem, &bad, bad.bounds(), &ok, 0, 0, &mono).is_err());
        assert!(bad.surface(&mut mem).is_err(), "{bad:?}");
    }
    assert!(mem.iter().all(|&b| b == 0));
    // The last byte of 3x2 pixels of 3 bytes, pitch 10, from offset 5:
    // rows 5..14 and 15..24.
    assert_eq!(Region::ending_at(23, 3, 2, 10, Format::Rgb888).unwrap().offset, 5);
    assert_eq!(Region::ending_at(23, 3, 2, 10, Format::Rgb888).unwrap().width, 3);
    assert!(matches!(
        Region::ending_at(17, 3, 2, 10, Format::Rgb888),
        Err(Error::BufferTooShort { .. })
    ));
    assert_eq!(Region::ending_at(18, 3, 2, 10, Format::Rgb888).unwrap().offset, 0);
    assert_eq!(Region::ending_at(5, 0, 2, 10, Format::Rgb888), Err(Error::ZeroSize));
    assert_eq!(
        Region::ending_at(50, 3, 2, 10, Format::Index1Msb),
        Err(Error::FormatMismatch)
    );
    assert_eq!(
        Region::ending_at(usize::MAX, 1, u32::MAX, usize::MAX, Format::Index8),
        Err(Error::Overflow)
    );
}

/// `Brush::RawTile`: a pattern in the same raw memory as the destination,
/// overlapping what the fill writes, is read before anything is written:
/// each pixel is the per-pixel reference with the tile as it was.
#[test]
fn raw_tiles_are_read_before_the_fill_writes() {
    use common::cases::{pick, range};
    use common::{ref_get, ref_pixel, ref_set, Geo};
    use rasterops::{Brush, Format, RawBytes, Rect, Rop3, Surface};
    let mut rng = Rng::new(0x7a11);
    let mut overlapping = 0;
    for case in 0..1000 {
        let f = pick(
            &mut rng,
            &[Format::Index8, Format::Rgb565Le, Format::Rgb888, Format::Xrgb8888],
        );
        let b = f.bytes_per_pixel().unwrap();
        let (w, h) = (range(&mut rng, 1, 24) as u32, range(&mut rng, 1, 8) as u32);
        let dg = Geo {
            format: f,
            w,
            h,
            stride: w as usize * b + range(&mut rng, 0, 4) as usize,
            bit_offset: 0,
            guard: 0,
        };
        let (tw, th) = (range(&mut rng, 1, 5) as u32, range(&mut rng, 1, 5) as u32);
        let tg = Geo {
            format: f,
            w: tw,
            h: th,
            stride: tw as usize * b + range(&mut rng, 0, 3) as usize,
            bit_offset: 0,
            guard: 0,
        };
        let len = dg.span().max(tg.span()) + 16;
        // Mostly inside the destination's bytes.
        let toff = range(&mut rng, 0, (len - tg.span()).min(dg.span()) as i64) as usize;
        let mut mem = rng.bytes(len);
        let before = mem.clone();
        let r = Rect::new(
            range(&mut rng, -2, w as i64) as i32,
            range(&mut rng, -2, h as i64) as i32,
            range(&mut rng, 0, 26) as u32,
            range(&mut rng, 0, 9) as u32,
        );
        let origin = (range(&mut rng, -5, 5) as i32, range(&mut rng, -5, 5) as i32);
        // Modes of the pattern and the destination (there is no source).
        let code = rasterops::Rop::from_code((rng.next() % 16) as u8)
            .unwrap()
            .to_rop3_pattern()
            .0;
        let mask = common::cases::mask(&mut rng);
        let mut want = mem.clone();
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                if !(x >= r.x as i64 && y >= r.y as i64 && x < r.right() && y < r.bottom()) {
                    continue;
                }
                let (tx, ty) = (
                    (x - origin.0 as i64).rem_euclid(tw as i64),
                    (y - origin.1 as i64).rem_euclid(th as i64),
                );
                let p = ref_get(&tg, &before[toff..], tx as u32, ty as u32);
                let d = ref_get(&dg, &want, x as u32, y as u32);
                ref_set(&dg, &mut want, x as u32, y as u32, ref_pixel(f, code, p, 0, d, mask));
            }
        }
        // SAFETY: both views lie inside `mem`, which outlives them and is
        // not otherwise used while they are.
        let raw = unsafe { RawBytes::new(mem.as_mut_ptr(), len) };
        let tile = Surface::from_bytes(raw.sub(toff, tg.span()).unwrap(), tw, th, tg.stride, f).unwrap();
        let mut dst = Surface::from_bytes(raw, w, h, dg.stride, f).unwrap();
        let brush = Brush::RawTile {
            tile,
            origin,
            palette: None,
        };
        dst.fill_pattern(r, &brush, Rop3(code), mask).unwrap();
        overlapping += usize::from(toff < dg.span());
        assert!(mem == want, "case {case}: {f:?} {w}x{h} tile {tw}x{th}@{toff} rect {r:?} origin {origin:?} rop3 {code:#x} mask {mask:#x}");
    }
    assert!(overlapping > 150, "{overlapping}");
}
