//! The block-transfer cases shared by the proptests and the fuzz target:
//! each draws its geometry from a `Rng`, runs the library and the
//! reference, and returns what differed.
#![allow(clippy::too_many_arguments)]

use super::*;
use rasterops::{blit, BlitOptions, Brush, Format, KeyRule, MonoOptions, RawBytes, Rect, Rop, Rop3, Surface};

pub const FORMATS: [Format; 17] = Format::ALL;

pub fn pick<T: Copy>(rng: &mut Rng, v: &[T]) -> T {
    v[(rng.next() % v.len() as u64) as usize]
}

pub fn range(rng: &mut Rng, lo: i64, hi: i64) -> i64 {
    lo + (rng.next() % (hi - lo + 1) as u64) as i64
}

pub fn geo(rng: &mut Rng, format: Format) -> Geo {
    let w = range(rng, 1, 40) as u32;
    let h = range(rng, 1, 10) as u32;
    let bit_offset = if bpp(format) < 8 {
        range(rng, 0, 7) as usize / bpp(format) * bpp(format)
    } else {
        0
    };
    let row = (bit_offset + w as usize * bpp(format)).div_ceil(8);
    let stride = row + range(rng, 0, 6) as usize;
    Geo {
        format,
        w,
        h,
        stride,
        bit_offset,
        guard: GUARD,
    }
}

pub fn rect(rng: &mut Rng) -> (i32, i32, u32, u32) {
    (
        range(rng, -12, 45) as i32,
        range(rng, -6, 12) as i32,
        range(rng, 0, 50) as u32,
        range(rng, 0, 14) as u32,
    )
}

fn surface<'a>(g: &Geo, mem: &'a mut [u8]) -> Surface<&'a mut [u8]> {
    Surface::from_bytes_at_bit(g.inner_mut(mem), g.w, g.h, g.stride, g.format, g.bit_offset as u8).unwrap()
}

pub fn mask(rng: &mut Rng) -> u32 {
    if rng.next() % 2 == 0 {
        u32::MAX
    } else {
        rng.next() as u32
    }
}

pub fn palette(rng: &mut Rng) -> Vec<u32> {
    // Shorter than 256 on purpose: indices past the end read as black.
    rng.words(200).into_iter().map(|w| w as u32).collect()
}

pub fn dst_format_for(rng: &mut Rng, sf: Format) -> Format {
    loop {
        let df = pick(rng, &FORMATS);
        if !is_indexed(df) || is_indexed(sf) {
            return df;
        }
    }
}

pub fn copy_between_surfaces(rng: &mut Rng) -> Result<(), String> {
    let rng = &mut *rng;
    let sf = pick(rng, &FORMATS);
    let df = if rng.next() % 2 == 0 {
        sf
    } else {
        dst_format_for(rng, sf)
    };
    let (sg, dg) = (geo(rng, sf), geo(rng, df));
    let smem = rng.bytes(sg.len());
    let mut dmem = rng.bytes(dg.len());
    let mut want = dmem.clone();
    let r = rect(rng);
    let (dx, dy) = (range(rng, -12, 45) as i32, range(rng, -6, 12) as i32);
    let code = (rng.next() % 16) as u8;
    let m = mask(rng);
    let pal = palette(rng);
    let key = match rng.next() % 3 {
        0 => RefKey::None,
        1 => RefKey::Source(
            ref_get(&sg, &smem, (rng.next() % sg.w as u64) as u32, 0) ^ (rng.next() as u32 & sg.format.padding_mask()),
        ),
        _ => RefKey::Result(rng.next() as u32 & all_bits(df)),
    };
    ref_copy(
        &sg,
        &smem,
        r,
        &dg,
        &mut want,
        dx,
        dy,
        rop3_of_sd(code),
        m,
        key,
        &pal,
        None,
    );

    let src = Surface::from_bytes_at_bit(sg.inner(&smem), sg.w, sg.h, sg.stride, sf, sg.bit_offset as u8).unwrap();
    let mut dst = surface(&dg, &mut dmem);
    let mut o = BlitOptions::new()
        .rop(Rop::from_code(code).unwrap())
        .plane_mask(m)
        .palette(&pal);
    match key {
        RefKey::Source(k) => o = o.color_key(k, KeyRule::Source),
        RefKey::Result(k) => o = o.color_key(k, KeyRule::Result),
        RefKey::None => {}
    }
    blit::copy(&src, Rect::new(r.0, r.1, r.2, r.3), &mut dst, dx, dy, &o).unwrap();
    guards_intact(&dg, &dmem, &want)?;
    check(
        dmem == want,
        format!(
            "{} {sg:?} -> {dg:?} rect {r:?} to ({dx},{dy}) rop {code} mask {m:#x} key {key:?}",
            pixel_diff(&dg, &dmem, &want)
        ),
    )
}

pub fn copy_within_one_surface_is_a_copy_through_a_temporary(rng: &mut Rng) -> Result<(), String> {
    let rng = &mut *rng;
    let f = pick(rng, &FORMATS);
    let g = geo(rng, f);
    let mut mem = rng.bytes(g.len());
    let snapshot = mem.clone();
    let mut want = mem.clone();
    // Mostly small shifts, so that source and destination overlap.
    let r = rect(rng);
    let (dx, dy) = (r.0 + range(rng, -3, 3) as i32, r.1 + range(rng, -2, 2) as i32);
    let code = (rng.next() % 16) as u8;
    let m = mask(rng);
    ref_copy(
        &g,
        &snapshot,
        r,
        &g,
        &mut want,
        dx,
        dy,
        rop3_of_sd(code),
        m,
        RefKey::None,
        &[],
        None,
    );
    let mut s = surface(&g, &mut mem);
    s.copy_within(
        Rect::new(r.0, r.1, r.2, r.3),
        dx,
        dy,
        &BlitOptions::new().rop(Rop::from_code(code).unwrap()).plane_mask(m),
    )
    .unwrap();
    guards_intact(&g, &mem, &want)?;
    check(
        mem == want,
        format!(
            "{} {g:?} rect {r:?} to ({dx},{dy}) rop {code} mask {m:#x}",
            pixel_diff(&g, &mem, &want)
        ),
    )
}

pub fn copy_between_aliasing_raw_views(rng: &mut Rng) -> Result<(), String> {
    let rng = &mut *rng;
    let f = pick(rng, &FORMATS);
    let mut sg = geo(rng, f);
    let mut dg = geo(rng, f);
    if rng.next() % 2 == 0 {
        let st = sg.stride.max(dg.stride);
        sg.stride = st;
        dg.stride = st;
    }
    let (so, doff) = (range(rng, 0, 40) as usize, range(rng, 0, 40) as usize);
    sg.h = sg.h.max(2);
    dg.h = dg.h.max(2);
    let total = (so + sg.len()).max(doff + dg.len());
    let mut mem = rng.bytes(total);
    let snapshot = mem.clone();
    let mut want = mem.clone();
    let r = rect(rng);
    let (dx, dy) = (r.0 + range(rng, -3, 3) as i32, r.1 + range(rng, -2, 2) as i32);
    let code = (rng.next() % 16) as u8;
    ref_copy(
        &sg,
        &snapshot[so..],
        r,
        &dg,
        &mut want[doff..],
        dx,
        dy,
        rop3_of_sd(code),
        u32::MAX,
        RefKey::None,
        &[],
        None,
    );
    let base = mem.as_mut_ptr();
    // SAFETY: both views lie inside `mem`, which outlives them, and no
    // Rust reference to `mem` is used while they are.
    let (a, b) = unsafe {
        (
            RawBytes::new(base.add(so + sg.guard), sg.span()),
            RawBytes::new(base.add(doff + dg.guard), dg.span()),
        )
    };
    let src = Surface::from_bytes_at_bit(a, sg.w, sg.h, sg.stride, f, sg.bit_offset as u8).unwrap();
    let mut dst = Surface::from_bytes_at_bit(b, dg.w, dg.h, dg.stride, f, dg.bit_offset as u8).unwrap();
    blit::copy(
        &src,
        Rect::new(r.0, r.1, r.2, r.3),
        &mut dst,
        dx,
        dy,
        &BlitOptions::new().rop(Rop::from_code(code).unwrap()),
    )
    .unwrap();
    check(
        mem == want,
        format!(
            "{} {sg:?}@{so} -> {dg:?}@{doff} rect {r:?} to ({dx},{dy}) rop {code}",
            diff(&mem, &want)
        ),
    )
}

pub fn solid_fill(rng: &mut Rng) -> Result<(), String> {
    let rng = &mut *rng;
    let f = pick(rng, &FORMATS);
    let g = geo(rng, f);
    let mut mem = rng.bytes(g.len());
    let mut want = mem.clone();
    let (x, y, w, h) = rect(rng);
    let v = rng.next() as u32;
    let code = (rng.next() % 16) as u8;
    let m = mask(rng);
    for ty in y as i64..y as i64 + h as i64 {
        for tx in x as i64..x as i64 + w as i64 {
            if tx < 0 || ty < 0 || tx >= g.w as i64 || ty >= g.h as i64 {
                continue;
            }
            let d = ref_get(&g, &want, tx as u32, ty as u32);
            let nv = ref_pixel(f, rop3_of_sd(code), 0, v & all_bits(f), d, m);
            ref_set(&g, &mut want, tx as u32, ty as u32, nv);
        }
    }
    surface(&g, &mut mem).fill_rop(Rect::new(x, y, w, h), v, Rop::from_code(code).unwrap(), m);
    guards_intact(&g, &mem, &want)?;
    check(
        mem == want,
        format!(
            "{} {g:?} rect {:?} value {v:#x} rop {code} mask {m:#x}",
            pixel_diff(&g, &mem, &want),
            (x, y, w, h)
        ),
    )
}

pub fn pattern_fill_and_rop3_blit(rng: &mut Rng) -> Result<(), String> {
    let rng = &mut *rng;
    let df = pick(rng, &FORMATS);
    let tf = if rng.next() % 2 == 0 {
        df
    } else {
        dst_format_for_src_of(rng, df)
    };
    let sf = if rng.next() % 2 == 0 {
        df
    } else {
        dst_format_for_src_of(rng, df)
    };
    let (dg, tg, sg) = (geo(rng, df), geo(rng, tf), geo(rng, sf));
    let mut dmem = rng.bytes(dg.len());
    let tmem = rng.bytes(tg.len());
    let smem = rng.bytes(sg.len());
    let pal = palette(rng);
    let origin = (range(rng, -20, 20) as i32, range(rng, -20, 20) as i32);
    let code = rng.next() as u8;
    let m = mask(rng);
    let with_source = rng.next() % 2 == 0;
    let pat = |tx: i64, ty: i64| {
        let px = (tx - origin.0 as i64).rem_euclid(tg.w as i64) as u32;
        let py = (ty - origin.1 as i64).rem_euclid(tg.h as i64) as u32;
        ref_convert(tf, df, ref_get(&tg, &tmem, px, py), &pal)
    };
    let mut want = dmem.clone();
    let r = rect(rng);
    let (dx, dy) = (range(rng, -12, 45) as i32, range(rng, -6, 12) as i32);
    let tile = Surface::from_bytes_at_bit(tg.inner(&tmem), tg.w, tg.h, tg.stride, tf, tg.bit_offset as u8).unwrap();
    let brush = Brush::Tile {
        tile: tile.view(tile.bounds()).unwrap(),
        origin,
        palette: Some(&pal),
    };
    if with_source {
        ref_copy(
            &sg,
            &smem,
            r,
            &dg,
            &mut want,
            dx,
            dy,
            code,
            m,
            RefKey::None,
            &pal,
            Some(&pat),
        );
        let src = Surface::from_bytes_at_bit(sg.inner(&smem), sg.w, sg.h, sg.stride, sf, sg.bit_offset as u8).unwrap();
        let mut dst = surface(&dg, &mut dmem);
        blit::copy_rop3(
            &src,
            Rect::new(r.0, r.1, r.2, r.3),
            &mut dst,
            dx,
            dy,
            &brush,
            Rop3(code),
            &BlitOptions::new().plane_mask(m).palette(&pal),
        )
        .unwrap();
    } else {
        let (x, y, w, h) = r;
        for ty in y as i64..y as i64 + h as i64 {
            for tx in x as i64..x as i64 + w as i64 {
                if tx < 0 || ty < 0 || tx >= dg.w as i64 || ty >= dg.h as i64 {
                    continue;
                }
                let d = ref_get(&dg, &want, tx as u32, ty as u32);
                let nv = ref_pixel(df, code, pat(tx, ty), 0, d, m);
                ref_set(&dg, &mut want, tx as u32, ty as u32, nv);
            }
        }
        surface(&dg, &mut dmem)
            .fill_pattern(Rect::new(x, y, w, h), &brush, Rop3(code), m)
            .unwrap();
    }
    guards_intact(&dg, &dmem, &want)?;
    check(dmem == want, format!("{} dst {dg:?} tile {tg:?} src {sg:?} ({with_source}) rect {r:?} origin {origin:?} rop3 {code:#x} mask {m:#x}", pixel_diff(&dg, &dmem, &want)))
}

pub fn mono_expansion(rng: &mut Rng) -> Result<(), String> {
    let rng = &mut *rng;
    let sf = pick(rng, &[Format::Index1Msb, Format::Index1Lsb]);
    let df = pick(rng, &FORMATS);
    let (sg, dg) = (geo(rng, sf), geo(rng, df));
    let smem = rng.bytes(sg.len());
    let mut dmem = rng.bytes(dg.len());
    let mut want = dmem.clone();
    let r = rect(rng);
    let (dx, dy) = (range(rng, -12, 45) as i32, range(rng, -6, 12) as i32);
    let (fg, bg) = (
        rng.next() as u32,
        if rng.next() % 2 == 0 {
            Some(rng.next() as u32)
        } else {
            None
        },
    );
    let code = if rng.next() % 2 == 0 {
        3
    } else {
        (rng.next() % 16) as u8
    };
    let m = mask(rng);
    // Drawn last, so that the fuzz corpus's earlier choices keep their
    // meaning: Cirrus' inversion complements each source bit.
    let invert = rng.next() % 4 == 0;
    ref_mono(&sg, &smem, r, &dg, &mut want, (dx, dy), (fg, bg), code, m, invert);
    let src = Surface::from_bytes_at_bit(sg.inner(&smem), sg.w, sg.h, sg.stride, sf, sg.bit_offset as u8).unwrap();
    let mut dst = surface(&dg, &mut dmem);
    let o = MonoOptions::new(fg, bg)
        .rop(Rop::from_code(code).unwrap())
        .plane_mask(m)
        .invert_source(invert);
    blit::expand_mono(&src, Rect::new(r.0, r.1, r.2, r.3), &mut dst, dx, dy, &o).unwrap();
    guards_intact(&dg, &dmem, &want)?;
    check(
        dmem == want,
        format!(
            "{} {sg:?} -> {dg:?} rect {r:?} to ({dx},{dy}) fg {fg:#x} bg {bg:?} rop {code} mask {m:#x} invert {invert}",
            pixel_diff(&dg, &dmem, &want)
        ),
    )
}

/// A source format that can be drawn on `df`.
fn dst_format_for_src_of(rng: &mut Rng, df: Format) -> Format {
    loop {
        let sf = pick(rng, &FORMATS);
        if !is_indexed(df) || is_indexed(sf) {
            return sf;
        }
    }
}

/// The guard bytes around a destination are as they were (the reference
/// never writes them): anything else is a write out of bounds.
pub fn guards_intact(g: &Geo, got: &[u8], want: &[u8]) -> Result<(), String> {
    let (a, b) = (g.guard, g.guard + g.span());
    if got[..a] != want[..a] || got[b..] != want[b..] {
        return Err(format!("out of bounds: a guard byte around {g:?} changed"));
    }
    Ok(())
}

fn check(ok: bool, msg: String) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(msg)
    }
}

/// One case: draws its choices from the generator, returns what differed.
pub type Case = fn(&mut Rng) -> Result<(), String>;

/// Every case, for the fuzz target to pick from.
pub const ALL: [Case; 6] = [
    copy_between_surfaces,
    copy_within_one_surface_is_a_copy_through_a_temporary,
    copy_between_aliasing_raw_views,
    solid_fill,
    pattern_fill_and_rop3_blit,
    mono_expansion,
];
