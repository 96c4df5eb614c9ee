//! One fuzz / replay case for aliasing: every block transfer between
//! `RawBytes` views of one buffer (random offsets, strides, bit offsets,
//! formats), compared with the same call made after the source (and any
//! tile) was copied out of the buffer first. The library promises "as if
//! the whole source were read before anything is written", whatever the
//! addresses.

use super::cases::{dst_format_for, geo, mask, palette, pick, range, rect, FORMATS};
use super::*;
use rasterops::{blit, BlitOptions, Brush, Format, KeyRule, MonoOptions, RawBytes, Rect, Rop, Rop3, Surface};

/// The operations, for counting.
pub const OPS: [&str; 6] = [
    "copy",
    "copy_rop3",
    "expand_mono",
    "copy_within",
    "fill_pattern",
    "convert",
];

pub fn run(rng: &mut Rng) -> Result<(), String> {
    let op = (rng.next() % OPS.len() as u64) as usize;
    run_op(op, rng)
}

pub fn run_op(op: usize, rng: &mut Rng) -> Result<(), String> {
    let sf = match op {
        2 => pick(rng, &[Format::Index1Msb, Format::Index1Lsb]),
        _ => pick(rng, &FORMATS),
    };
    let df = match op {
        0 | 1 if rng.next() % 2 == 0 => sf,
        3 | 4 => sf,
        2 => pick(rng, &FORMATS),
        _ => dst_format_for(rng, sf),
    };
    // The views' offsets are the aliasing under test: no guards inside
    // the shared buffer, one guard around it.
    let (mut sg, mut dg) = (geo(rng, sf), geo(rng, df));
    (sg.guard, dg.guard) = (0, 0);
    if rng.next() % 2 == 0 {
        // One pitch for both, the emulator's case (one video memory).
        let st = sg.stride.max(dg.stride);
        sg.stride = st;
        dg.stride = st;
    }
    let (so, doff) = (range(rng, 0, 48) as usize, range(rng, 0, 48) as usize);
    let total = (so + sg.len()).max(doff + dg.len()) + GUARD;
    let mem0 = rng.bytes(total);
    let r = rect(rng);
    let (dx, dy) = (r.0 + range(rng, -4, 4) as i32, r.1 + range(rng, -3, 3) as i32);
    let src_rect = Rect::new(r.0, r.1, r.2, r.3);
    let code = (rng.next() % 16) as u8;
    let rop = Rop::from_code(code).unwrap();
    let rop3 = Rop3((rng.next() % 256) as u8);
    let pm = mask(rng);
    let pal = palette(rng);
    let key = match rng.next() % 3 {
        0 => Some((rng.next() as u32, KeyRule::Source)),
        1 => Some((rng.next() as u32, KeyRule::Result)),
        _ => None,
    };
    let mut opts = BlitOptions::new().rop(rop).plane_mask(pm);
    if let Some((v, rule)) = key {
        if op != 5 {
            opts = opts.color_key(v, rule);
        }
    }
    if is_indexed(sf) && !is_indexed(df) {
        opts = opts.palette(&pal);
    }
    let tile_mem = rng.bytes(80);
    let (tw, th) = (range(rng, 1, 5) as u32, range(rng, 1, 4) as u32);
    let origin = (range(rng, -9, 9) as i32, range(rng, -9, 9) as i32);
    let solid = rng.next() as u32;
    let tile_is_solid = rng.next() % 3 == 0;
    let mono = if rng.next() % 2 == 0 {
        MonoOptions::opaque(rng.next() as u32, rng.next() as u32)
    } else {
        MonoOptions::transparent(rng.next() as u32)
    };
    let mono = mono.rop(rop).plane_mask(pm);

    // The call, given a source surface and a destination surface.
    let call = |src: &Surface<RawBytes<'_>>, dst: &mut Surface<RawBytes<'_>>| -> Result<(), rasterops::Error> {
        let tile = Surface::from_bytes(&tile_mem[..], tw, th, tw as usize * 4, Format::Argb8888).unwrap();
        let brush = if tile_is_solid {
            Brush::Solid(solid)
        } else {
            Brush::Tile {
                tile: tile.view(tile.bounds()).unwrap(),
                origin,
                palette: None,
            }
        };
        match op {
            0 | 5 => blit::copy(src, src_rect, dst, dx, dy, &opts),
            1 => blit::copy_rop3(src, src_rect, dst, dx, dy, &brush, rop3, &opts),
            2 => blit::expand_mono(src, src_rect, dst, dx, dy, &mono),
            3 => dst.copy_within(src_rect, dx, dy, &opts),
            _ => dst.fill_pattern(src_rect, &brush, rop3, pm),
        }
    };

    // What the call gives when nothing aliases: the source copied out.
    let mut want = mem0.clone();
    let mut sbuf = mem0[so..so + sg.len()].to_vec();
    let want_r = {
        let base = want.as_mut_ptr();
        // SAFETY: `sbuf` and `want` are separate allocations that outlive
        // the views; no reference to either is used while they live.
        let (a, b) = unsafe {
            (
                RawBytes::new(sbuf.as_mut_ptr(), sg.len()),
                RawBytes::new(base.add(doff), dg.len()),
            )
        };
        let src = Surface::from_bytes_at_bit(a, sg.w, sg.h, sg.stride, sf, sg.bit_offset as u8).unwrap();
        let mut dst = Surface::from_bytes_at_bit(b, dg.w, dg.h, dg.stride, df, dg.bit_offset as u8).unwrap();
        if op == 3 {
            // Within one surface: the reference reads a copy of it.
            let copy: Vec<u8> = want[doff..doff + dg.len()].to_vec();
            let mut copy = copy;
            // SAFETY: as above, `copy` is a third allocation.
            let c = unsafe { RawBytes::new(copy.as_mut_ptr(), dg.len()) };
            let csrc = Surface::from_bytes_at_bit(c, dg.w, dg.h, dg.stride, df, dg.bit_offset as u8).unwrap();
            blit::copy(&csrc, src_rect, &mut dst, dx, dy, &opts)
        } else {
            call(&src, &mut dst)
        }
    };

    // The same call between views of one buffer.
    let mut mem = mem0.clone();
    let got_r = {
        let base = mem.as_mut_ptr();
        // SAFETY: both views lie inside `mem` (offset + length <= total),
        // which outlives them; no Rust reference to `mem` is used while
        // they are. Aliasing between the two is what is under test.
        let (a, b) = unsafe {
            (
                RawBytes::new(base.add(so), sg.len()),
                RawBytes::new(base.add(doff), dg.len()),
            )
        };
        let src = Surface::from_bytes_at_bit(a, sg.w, sg.h, sg.stride, sf, sg.bit_offset as u8).unwrap();
        let mut dst = Surface::from_bytes_at_bit(b, dg.w, dg.h, dg.stride, df, dg.bit_offset as u8).unwrap();
        call(&src, &mut dst)
    };
    let what = || {
        format!(
            "{} {sg:?}@{so} -> {dg:?}@{doff} rect {r:?} to ({dx},{dy}) rop {code} rop3 {:#x} mask {pm:#x} key {key:?}",
            OPS[op], rop3.0
        )
    };
    if got_r != want_r {
        return Err(format!("result {got_r:?}, without aliasing {want_r:?}: {}", what()));
    }
    if mem != want {
        return Err(format!("{}: {}", diff(&mem, &want), what()));
    }
    Ok(())
}
