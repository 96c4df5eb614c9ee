//! Pixels addressed by bit position: the one place that knows how 1, 2 and
//! 4 bpp pixels sit in a byte, for both bit orders.
//!
//! A row is a *bit stream*: pixel `x` of a row whose first pixel is
//! `bit_offset` bits in occupies the `bpp` stream bits from
//! `bit_offset + x * bpp`. In MSB-first formats stream bit `k` is bit
//! `7 - k % 8` of byte `k / 8`; in LSB-first formats it is bit `k % 8`.

use crate::Format;

/// Raw value of pixel `x` of `row`.
#[inline]
pub(crate) fn get(format: Format, row: &[u8], bit_offset: u8, x: usize) -> u32 {
    let bpp = format.bits_per_pixel() as usize;
    if let Some(n) = format.bytes_per_pixel() {
        return format.load_exact(&row[x * n..x * n + n]);
    }
    let k = bit_offset as usize + x * bpp;
    let byte = row[k / 8] as u32;
    let mask = (1u32 << bpp) - 1;
    let shift = shift_of(format, k % 8, bpp);
    (byte >> shift) & mask
}

/// Sets pixel `x` of `row` to `raw` (bits above the format's width dropped).
#[inline]
pub(crate) fn set(format: Format, row: &mut [u8], bit_offset: u8, x: usize, raw: u32) {
    let bpp = format.bits_per_pixel() as usize;
    if let Some(n) = format.bytes_per_pixel() {
        format.store_exact(raw, &mut row[x * n..x * n + n]);
        return;
    }
    let k = bit_offset as usize + x * bpp;
    let mask = ((1u32 << bpp) - 1) as u8;
    let shift = shift_of(format, k % 8, bpp);
    let b = &mut row[k / 8];
    *b = (*b & !(mask << shift)) | (((raw as u8) & mask) << shift);
}

/// Right shift that brings a pixel at in-byte stream position `pos` to bit 0.
#[inline]
fn shift_of(format: Format, pos: usize, bpp: usize) -> usize {
    if format.msb_first() {
        8 - pos - bpp
    } else {
        pos
    }
}

/// The bits of a byte that belong to stream positions `from..to` (0..=8).
#[inline]
pub(crate) fn byte_mask(msb_first: bool, from: usize, to: usize) -> u8 {
    let ones = if to - from >= 8 {
        0xff
    } else {
        ((1u16 << (to - from)) - 1) as u8
    };
    if msb_first {
        ones << (8 - to)
    } else {
        ones << from
    }
}

/// Fills `out` so that its stream bits from `out_phase` on equal the bits of
/// `src` from stream position `src_bit` on. Bits of `out` before
/// `out_phase` and past the copied range are unspecified; bytes read past
/// `src`'s end count as zero, so this never reads out of bounds.
pub(crate) fn shift_bits(msb_first: bool, src: &[u8], src_bit: usize, out: &mut [u8], out_phase: usize) {
    // out byte j holds source stream bits starting at base + 8j.
    let base = src_bit as isize - out_phase as isize;
    let k0 = base.div_euclid(8);
    let sh = base.rem_euclid(8) as u32;
    let at = |i: isize| -> u8 {
        if i >= 0 && (i as usize) < src.len() {
            src[i as usize]
        } else {
            0
        }
    };
    if sh == 0 && k0 >= 0 {
        let k0 = k0 as usize;
        let n = out.len().min(src.len().saturating_sub(k0));
        out[..n].copy_from_slice(&src[k0..k0 + n]);
        out[n..].fill(0);
        return;
    }
    // The middle, where both source bytes exist, without bounds checks per
    // byte; the ends through `at`.
    let first_full = if k0 < 0 { 1usize } else { 0 };
    let last_full = {
        // j such that k0 + j + 1 < src.len()
        let lim = src.len() as isize - 1 - k0;
        lim.clamp(0, out.len() as isize) as usize
    };
    for (j, o) in out.iter_mut().enumerate().take(first_full) {
        *o = combine(msb_first, at(k0 + j as isize), at(k0 + j as isize + 1), sh);
    }
    if last_full > first_full {
        let s0 = (k0 + first_full as isize) as usize;
        let outs = &mut out[first_full..last_full];
        let n = outs.len();
        // Two overlapping views of the source, one byte apart, so that the
        // loop is a plain element-wise expression the compiler vectorises.
        let (a, b) = (&src[s0..s0 + n], &src[s0 + 1..s0 + 1 + n]);
        if msb_first {
            for ((o, &x), &y) in outs.iter_mut().zip(a).zip(b) {
                *o = (x << sh) | (y >> (8 - sh));
            }
        } else {
            for ((o, &x), &y) in outs.iter_mut().zip(a).zip(b) {
                *o = (x >> sh) | (y << (8 - sh));
            }
        }
    }
    let tail = last_full.max(first_full);
    for (j, o) in out.iter_mut().enumerate().skip(tail) {
        *o = combine(msb_first, at(k0 + j as isize), at(k0 + j as isize + 1), sh);
    }
}

#[inline]
fn combine(msb_first: bool, a: u8, b: u8, sh: u32) -> u8 {
    if msb_first {
        (((a as u16) << 8 | b as u16) << sh >> 8) as u8
    } else {
        (((b as u16) << 8 | a as u16) >> sh) as u8
    }
}

/// The bits written of a packed row's first and last destination bytes,
/// for `bits` bits from bit `dphase` of the first over `nb` bytes (a row
/// of one byte has both edges in the first; the last is then 0xff).
pub(crate) fn edge_masks(msb: bool, dphase: usize, bits: usize, nb: usize) -> (u8, u8) {
    let end = dphase + bits - 8 * (nb - 1);
    if nb == 1 {
        (byte_mask(msb, dphase, end), 0xff)
    } else {
        (byte_mask(msb, dphase, 8), byte_mask(msb, 0, end))
    }
}

/// Where a packed row's destination byte j finds its source bits: source
/// stream bytes k0 + j and k0 + j + 1 (k0 is −1 or 0), shifted by `sh`
/// (0..8) bits.
pub(crate) fn source_offset(sphase: usize, dphase: usize) -> (isize, u32) {
    let base = sphase as isize - dphase as isize;
    (base.div_euclid(8), base.rem_euclid(8) as u32)
}
