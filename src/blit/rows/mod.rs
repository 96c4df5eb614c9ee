//! The fast strategies of the plan (`plan::Strategy`), each a tight loop
//! over whole rows, tested against the general loop with the fast paths
//! switched off (tests/suite/blit_reference.rs). One family a file:
//! same-format copies (`copy.rs`), mono expansion (`mono.rs`) and batched
//! glyphs (`glyph.rs`), byte permutations (`permute.rs`); the walked, solid
//! and fill loops here.
//! Packed rows are `super::packed`.

mod copy;
mod glyph;
mod mono;
mod permute;

pub(super) use copy::same_format_rows;
pub(super) use glyph::{glyph8, GlyphLine};
pub(super) use mono::mono_direct;
pub(super) use permute::permuted_rows;

use crate::kernel::rop_kernel;
use crate::plane::{Plane, PlaneMut};
use crate::{Rect, Rop};

/// The rows a two-operand strategy walks: `h` rows of `nb` bytes in
/// each plane, from byte offsets `d0` and `s0`, whose first and last
/// rows were bounds-checked ([`crate::plane::Layout::rows`]), so every
/// row between lies inside both planes.
#[derive(Clone, Copy)]
pub(super) struct RowPair<'a> {
    pub dst: &'a PlaneMut,
    pub d0: usize,
    pub src: &'a Plane,
    pub s0: usize,
    pub nb: usize,
    pub h: usize,
}

impl<'a> RowPair<'a> {
    /// `rect`'s rows of `dst`, and those of `src` from (`sx`, `sy`).
    pub fn new(dst: &'a PlaneMut, rect: Rect, src: &'a Plane, sx: u32, sy: u32) -> Self {
        let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
        let (s0, _) = src.rows(sx, sy, rect.w, rect.h);
        RowPair {
            dst,
            d0,
            src,
            s0,
            nb,
            h: rect.h as usize,
        }
    }

    /// Where a walk of the rows starts and how it steps: the first row's
    /// source and destination pointers and the strides, from the last
    /// row up where `bottom_up`. (The pointers are not dereferenced here:
    /// `wrapping_add`, so that an empty walk makes none out of bounds.)
    pub fn walk(&self, bottom_up: bool) -> (*const u8, *mut u8, isize, isize) {
        let (src, dst) = (self.src, self.dst);
        let first = if bottom_up { self.h.saturating_sub(1) } else { 0 };
        let (ss, ds) = (src.stride as isize, dst.stride as isize);
        (
            src.ptr.wrapping_add(self.s0 + first * src.stride),
            dst.ptr.wrapping_add(self.d0 + first * dst.stride),
            if bottom_up { -ss } else { ss },
            if bottom_up { -ds } else { ds },
        )
    }
}

/// A two-operand blit over bytes that source and destination share,
/// walked in address order (forward: rows top to bottom, left to right;
/// else the reverse), everything read from memory as the walk has left
/// it: blitter hardware's order (`Walk`). A byte at a time, or with a
/// colour key a pixel at a time (its result compared before it is
/// written).
pub(super) fn walked_rows(rows: RowPair<'_>, rop: Rop, mask: u32, key: Option<super::ColorKey>, forward: bool) {
    let RowPair {
        dst,
        d0,
        src,
        s0,
        nb,
        h,
    } = rows;
    let fmt = dst.format;
    let bpp = fmt.bytes_per_pixel().unwrap_or(1);
    // The plane mask's bytes in the format's byte order.
    let mut m = [0u8; 4];
    fmt.store_exact(mask & fmt.value_mask(), &mut m);
    // A step is a byte, or with a key a pixel.
    let step = if key.is_some() { bpp } else { 1 };
    let n = nb / step;
    for i in 0..h * n {
        let k = if forward { i } else { h * n - 1 - i };
        let (r, b) = (k / n, (k % n) * step);
        // SAFETY: bytes b..b + step of row r lie inside both planes (`rows`
        // checked their first and last rows; b + step <= nb). The bytes may
        // alias, so they are read and written through raw pointers, and
        // no reference to them is made.
        unsafe {
            let sp = src.ptr.add(s0 + r * src.stride + b);
            let dp = dst.ptr.add(d0 + r * dst.stride + b);
            let (mut sv, mut out) = ([0u8; 4], [0u8; 4]);
            for j in 0..step {
                let (s, d) = (sp.add(j).read(), dp.add(j).read());
                (sv[j], out[j]) = (s, rop.apply(s as u32, d as u32) as u8);
            }
            if let Some(k) = key {
                let cm = fmt.color_mask() & k.mask;
                let tested = match k.rule {
                    super::KeyRule::Source => &sv,
                    super::KeyRule::Result => &out,
                };
                if crate::packed::get(fmt, &tested[..step], 0, 0) & cm == k.value & cm {
                    continue;
                }
            }
            for (j, &o) in out[..step].iter().enumerate() {
                let mb = m[(b + j) % bpp];
                let d = dp.add(j).read();
                dp.add(j).write((o & mb) | (d & !mb));
            }
        }
    }
}

/// Solid fill of whole-byte pixels under a two-operand mode.
pub(super) fn solid_rows(dst: &PlaneMut, rect: Rect, rop: Rop, row: &[u8]) {
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    let kern = rop_kernel(rop);
    for r in 0..rect.h as usize {
        // SAFETY: as in `same_format_rows`; the solid row is our own.
        let d = unsafe { core::slice::from_raw_parts_mut(dst.ptr.add(d0 + r * dst.stride), nb) };
        kern(d, &row[..nb]);
    }
}

/// A copy-mode fill of whole-byte pixels: each row written from `block`,
/// `L` bytes of whole pixels, as fixed-size copies the compiler turns into
/// vector stores (no row buffer to build, no copy call per row).
/// A fill in copy mode of whole-byte pixels: rows written from a block of
/// whole pixels.
pub(super) fn fill(dst: &PlaneMut, rect: Rect, raw: u32) {
    let bpp = dst.format.bytes_per_pixel().unwrap_or(1);
    let mut px = [0u8; 4];
    dst.format.store_exact(raw, &mut px);
    // 64 bytes of whole pixels (48 of them for 3-byte pixels), built by
    // copies: a `%` per byte would cost a division each.
    let mut block = [0u8; 64];
    for c in block.chunks_exact_mut(bpp) {
        c.copy_from_slice(&px[..bpp]);
    }
    match bpp {
        3 => {
            let mut b48 = [0u8; 48];
            b48.copy_from_slice(&block[..48]);
            fill_rows::<48>(dst, rect, &b48)
        }
        _ => fill_rows::<64>(dst, rect, &block),
    }
}

fn fill_rows<const L: usize>(dst: &PlaneMut, rect: Rect, block: &[u8; L]) {
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    // Rows that follow each other without a gap (a full-width fill of a
    // tight surface, a clear) are one long row: the block is whole pixels
    // repeated, so it reads the same from any pixel boundary.
    let (nb, h) = if dst.stride == nb {
        (nb * rect.h as usize, 1)
    } else {
        (nb, rect.h as usize)
    };
    for r in 0..h {
        // SAFETY: as in `same_format_rows`: rows 0 and h-1 were
        // bounds-checked by `rows`, and the rows between lie between them
        // (a merged row spans exactly those bytes, each stride being one
        // row).
        let d = unsafe { core::slice::from_raw_parts_mut(dst.ptr.add(d0 + r * dst.stride), nb) };
        let mut chunks = d.chunks_exact_mut(L);
        for c in &mut chunks {
            c.copy_from_slice(block);
        }
        let tail = chunks.into_remainder();
        let n = tail.len();
        // Rows of whole blocks (a 64-pixel row of 32 bpp) call no memcpy.
        if n > 0 {
            tail.copy_from_slice(&block[..n]);
        }
    }
}

/// The widest vector instructions a loop may use: [`crate::cpu::level`],
/// or less where a test asks for it (so that every twin is tested on a
/// CPU that would pick the widest).
pub(super) use crate::cpu::Level as Isa;
