//! Mono colour expansion into whole-byte formats: each source bit picks
//! the foreground or the background (or keeps the destination), eight
//! pixels a byte, with AVX2 and AVX-512 twins.

use alloc::vec::Vec;

use super::Isa;
use crate::plane::{Plane, PlaneMut};
use crate::Rect;

/// Mono expansion in copy mode, full plane mask, whole-byte destination.
pub(in crate::blit) fn mono_direct(
    dst: &PlaneMut,
    rect: Rect,
    src: &Plane,
    sx: u32,
    sy: u32,
    fg: u32,
    bg: Option<u32>,
) {
    mono_direct_on(crate::cpu::level(), dst, rect, src, sx, sy, (fg, bg))
}

/// [`mono_direct`] with vector instructions up to `isa` (and up to what
/// the CPU has, whatever `isa` asks).
fn mono_direct_on(isa: Isa, dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, (fg, bg): (u32, Option<u32>)) {
    let isa = isa.min(crate::cpu::level());
    crate::route::taken(match isa {
        Isa::Baseline => "mono_direct:baseline",
        Isa::Avx2 => "mono_direct:avx2",
        Isa::Avx512 => "mono_direct:avx512",
    });
    let fmt = dst.format;
    let (mut fgb, mut bgb) = ([0u8; 4], [0u8; 4]);
    fmt.store_exact(fg, &mut fgb);
    fmt.store_exact(bg.unwrap_or(0), &mut bgb);
    let (d0, _) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, _) = src.rows(sx, sy, rect.w, rect.h);
    let crate::plane::RowSpan { phase, bytes: snb, .. } = src.span(sx, sy, rect.w);
    let rows = MonoRows {
        // SAFETY: `rows` checked both first rows in bounds.
        dst: unsafe { dst.ptr.add(d0) },
        dst_stride: dst.stride,
        src: unsafe { src.ptr.add(s0) },
        src_stride: src.stride,
        src_bytes: snb,
        h: rect.h as usize,
        w: rect.w as usize,
        phase,
        fg: fgb,
        bg: bgb,
    };
    let (opaque, msb) = (bg.is_some(), src.format.msb_first());
    #[cfg(rasterops_x86)]
    if isa == Isa::Avx512 && fmt.bytes_per_pixel() == Some(4) && phase == 0 {
        // SAFETY: `isa` is at most what the CPU has: AVX-512 F and VL.
        return unsafe {
            match (opaque, msb) {
                (true, true) => rows.run_avx512::<true, true>(),
                (true, false) => rows.run_avx512::<true, false>(),
                (false, true) => rows.run_avx512::<false, true>(),
                (false, false) => rows.run_avx512::<false, false>(),
            }
        };
    }
    #[cfg(rasterops_x86)]
    if isa >= Isa::Avx2 {
        // SAFETY: `isa` is at most what the CPU has: AVX2 at least.
        return unsafe { mono_rows_avx2(&rows, fmt, opaque, msb) };
    }
    let _ = isa; // Without the vector twins, only the baseline is left.
    mono_rows_any(&rows, fmt, opaque, msb)
}

/// Each byte with its bits in the other order: an MSB-first source byte as
/// the lane mask of its eight pixels.
#[cfg(rasterops_x86)]
pub(super) static REVERSED: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut n = 0;
    while n < 256 {
        t[n] = (n as u8).reverse_bits();
        n += 1;
    }
    t
};

#[cfg(rasterops_x86)]
impl MonoRows {
    /// Byte-aligned 32 bpp expansion with AVX-512 (VL, on 256-bit
    /// vectors: the 512-bit twin measured 1.6x slower): each source byte
    /// is the lane mask of its eight pixels, one blend (opaque) or none
    /// (transparent: the store itself is masked) and one 32-byte store,
    /// the row's last pixels under a lane limit. No table, no read of the
    /// destination.
    ///
    /// # Safety
    /// The CPU must have AVX-512 F and VL; the rows as [`mono_direct`]
    /// checked them (4 bytes a pixel, phase 0).
    #[target_feature(enable = "avx512f,avx512vl")]
    unsafe fn run_avx512<const OPAQUE: bool, const MSB: bool>(&self) {
        use core::arch::x86_64::*;
        let fg = _mm256_set1_epi32(u32::from_ne_bytes(self.fg) as i32);
        let bg = _mm256_set1_epi32(u32::from_ne_bytes(self.bg) as i32);
        let byte = |b: u8| if MSB { REVERSED[b as usize] } else { b };
        let (full, rest) = (self.w / 8, self.w % 8);
        let last = if rest == 0 { 0 } else { (1u8 << rest) - 1 };
        for r in 0..self.h {
            // SAFETY: rows 0 and h − 1 of both planes were bounds-checked
            // (`rows`), rows between lie between them: a destination row
            // holds `w` pixels of 4 bytes, a source row `src_bytes` =
            // ⌈w/8⌉ bytes. Each step reads the source byte of its at most
            // 8 pixels and stores only those pixels' lanes.
            unsafe {
                let s = self.src.add(r * self.src_stride);
                let d = self.dst.add(r * self.dst_stride).cast::<__m256i>();
                for g in 0..full {
                    let set = byte(*s.add(g));
                    if OPAQUE {
                        _mm256_storeu_si256(d.add(g), _mm256_mask_blend_epi32(set, bg, fg));
                    } else {
                        _mm256_mask_storeu_epi32(d.add(g).cast(), set, fg);
                    }
                }
                if rest != 0 {
                    let set = byte(*s.add(full));
                    let v = if OPAQUE {
                        _mm256_mask_blend_epi32(set, bg, fg)
                    } else {
                        fg
                    };
                    let lanes = if OPAQUE { last } else { set & last };
                    _mm256_mask_storeu_epi32(d.add(full).cast(), lanes, v);
                }
            }
        }
    }
}

/// [`mono_rows_any`] compiled for AVX2: eight 32-bit pixels a vector.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn mono_rows_avx2(rows: &MonoRows, fmt: crate::Format, opaque: bool, msb: bool) {
    mono_rows_any(rows, fmt, opaque, msb)
}

/// Dispatches once per call; each loop is specialised for its case.
#[inline(always)]
fn mono_rows_any(rows: &MonoRows, fmt: crate::Format, opaque: bool, msb: bool) {
    macro_rules! go {
        ($n:literal) => {
            match (opaque, msb) {
                (true, true) => rows.run::<$n, true, true>(),
                (true, false) => rows.run::<$n, true, false>(),
                (false, true) => rows.run::<$n, false, true>(),
                (false, false) => rows.run::<$n, false, false>(),
            }
        };
    }
    match fmt.bytes_per_pixel() {
        Some(4) => go!(4),
        Some(3) => go!(3),
        Some(2) => go!(2),
        _ => go!(1),
    }
}

/// The rows of one mono expansion, as raw parts checked by the caller.
pub(super) struct MonoRows {
    dst: *mut u8,
    dst_stride: usize,
    src: *const u8,
    src_stride: usize,
    src_bytes: usize,
    h: usize,
    w: usize,
    phase: usize,
    fg: [u8; 4],
    bg: [u8; 4],
}

/// Eight 32-bit pixels: `fg` where the lane mask `m` is set, else `bg`
/// (opaque) or the pixel there now (`old`, transparent). Written as
/// `old ^ ((fg ^ old) & m)`, two operations a lane, which LLVM keeps as
/// vector operations (the and/or form it spreads over shuffles).
#[inline(always)]
pub(super) fn select8<const OPAQUE: bool>(
    m: &[u32; 8],
    fg32: u32,
    bg32: u32,
    old: impl FnOnce() -> [u32; 8],
) -> [u32; 8] {
    if OPAQUE {
        let x = fg32 ^ bg32;
        core::array::from_fn(|k| bg32 ^ (x & m[k]))
    } else {
        let old = old();
        core::array::from_fn(|k| old[k] ^ ((fg32 ^ old[k]) & m[k]))
    }
}

/// For each source byte, which of its eight pixels are set: lane `j` is
/// all ones when bit `7 - j` is (the order `bits8` delivers).
pub(super) static BYTE_MASKS: [[u32; 8]; 256] = {
    let mut t = [[0u32; 8]; 256];
    let mut n = 0;
    while n < 256 {
        let mut j = 0;
        while j < 8 {
            if (n >> (7 - j)) & 1 == 1 {
                t[n][j] = u32::MAX;
            }
            j += 1;
        }
        n += 1;
    }
    t
};

impl MonoRows {
    #[inline(always)]
    fn run<const N: usize, const OPAQUE: bool, const MSB: bool>(&self) {
        let fg32 = u32::from_ne_bytes(self.fg);
        let bg32 = u32::from_ne_bytes(self.bg);
        let fg: [u8; N] = core::array::from_fn(|i| self.fg[i]);
        let bg: [u8; N] = core::array::from_fn(|i| self.bg[i]);
        let groups = self.w / 8;
        // Large opaque 32 bpp expansions look each source byte's eight
        // pixels up in a table built once (8 KiB): one load and one store
        // per eight pixels.
        let table: Vec<[u32; 8]> = if N == 4 && OPAQUE && groups * self.h >= 2048 {
            BYTE_MASKS
                .iter()
                .map(|m| core::array::from_fn(|k| (fg32 & m[k]) | (bg32 & !m[k])))
                .collect()
        } else {
            Vec::new()
        };
        if N == 4 && self.w == 8 && self.phase == 0 && table.is_empty() {
            return self.glyph8::<OPAQUE, MSB>(fg32, bg32);
        }
        for r in 0..self.h {
            // SAFETY: the first and last rows of both planes were
            // bounds-checked (`row_range`), rows between lie between them,
            // and the caller guarantees that source and destination do not
            // overlap.
            let (d, s) = unsafe {
                (
                    core::slice::from_raw_parts_mut(self.dst.add(r * self.dst_stride), self.w * N),
                    core::slice::from_raw_parts(self.src.add(r * self.src_stride), self.src_bytes),
                )
            };
            let (head, tail) = d.split_at_mut(groups * 8 * N);
            if N == 4 && !table.is_empty() && self.phase == 0 {
                // Byte-aligned source, the common glyph and bitmap case:
                // each source byte indexes its eight pixels directly.
                for (out, &b) in head.chunks_exact_mut(32).zip(s) {
                    let b = if MSB { b } else { b.reverse_bits() };
                    out.copy_from_slice(bytemuck::bytes_of(&table[b as usize]));
                }
            } else if N == 4 && self.phase == 0 {
                // Byte-aligned, small or transparent: a lane mask per byte.
                for (out, &b) in head.chunks_exact_mut(32).zip(s) {
                    let m = &BYTE_MASKS[if MSB { b } else { b.reverse_bits() } as usize];
                    let px = select8::<OPAQUE>(m, fg32, bg32, || bytemuck::pod_read_unaligned(out));
                    out.copy_from_slice(bytemuck::bytes_of(&px));
                }
            } else {
                self.groups::<N, OPAQUE, MSB>(head, s, &table);
            }
            self.tail::<N, OPAQUE, MSB>(tail, s, groups, fg, bg);
        }
    }

    /// Eight pixels of 32 bits per row from one byte-aligned source byte:
    /// the 8×N glyph of a terminal, one lane-wise select and one 32-byte
    /// store per row, no per-row slicing.
    #[inline(always)]
    fn glyph8<const OPAQUE: bool, const MSB: bool>(&self, fg32: u32, bg32: u32) {
        for r in 0..self.h {
            // SAFETY: the first and last rows of both planes were
            // bounds-checked (`rows`): each destination row holds 32 bytes
            // (w = 8 pixels of 4) from `dst + r·stride`, each source row
            // at least one byte; rows between lie between them, and the
            // planes do not overlap (the plan copies an overlapping mono
            // source out first).
            unsafe {
                let b = *self.src.add(r * self.src_stride);
                let m = &BYTE_MASKS[if MSB { b } else { b.reverse_bits() } as usize];
                let out = self.dst.add(r * self.dst_stride) as *mut [u32; 8];
                let px = select8::<OPAQUE>(m, fg32, bg32, || out.read_unaligned());
                out.write_unaligned(px);
            }
        }
    }

    /// The row's whole groups of eight pixels at any source phase:
    /// through `table` where it was built, else by lane-wise selects.
    #[inline(always)]
    fn groups<const N: usize, const OPAQUE: bool, const MSB: bool>(
        &self,
        head: &mut [u8],
        s: &[u8],
        table: &[[u32; 8]],
    ) {
        let (fg32, bg32) = (u32::from_ne_bytes(self.fg), u32::from_ne_bytes(self.bg));
        let fg: [u8; N] = core::array::from_fn(|i| self.fg[i]);
        let bg: [u8; N] = core::array::from_fn(|i| self.bg[i]);
        for (g, out) in head.chunks_exact_mut(8 * N).enumerate() {
            let bits = bits8(s, self.phase + g * 8, MSB);
            if N == 4 && !table.is_empty() {
                out.copy_from_slice(bytemuck::bytes_of(&table[bits as usize]));
            } else if N == 4 {
                // Eight lane-wise selects: vector code.
                let m = &BYTE_MASKS[bits as usize];
                let mut px = [0u32; 8];
                let old: [u32; 8] = if OPAQUE {
                    [bg32; 8]
                } else {
                    bytemuck::pod_read_unaligned(out)
                };
                for k in 0..8 {
                    px[k] = (fg32 & m[k]) | (old[k] & !m[k]);
                }
                out.copy_from_slice(bytemuck::bytes_of(&px));
            } else {
                for j in 0..8 {
                    let m = 0u8.wrapping_sub((bits >> (7 - j)) & 1);
                    for c in 0..N {
                        let o = &mut out[j * N + c];
                        let other = if OPAQUE { bg[c] } else { *o };
                        *o = (fg[c] & m) | (other & !m);
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn tail<const N: usize, const OPAQUE: bool, const MSB: bool>(
        &self,
        tail: &mut [u8],
        s: &[u8],
        groups: usize,
        fg: [u8; N],
        bg: [u8; N],
    ) {
        for (j, out) in tail.chunks_exact_mut(N).enumerate() {
            let k = self.phase + groups * 8 + j;
            let byte = s[k / 8];
            let set = if MSB {
                byte >> (7 - k % 8) & 1
            } else {
                byte >> (k % 8) & 1
            };
            let m = 0u8.wrapping_sub(set);
            for c in 0..N {
                let other = if OPAQUE { bg[c] } else { out[c] };
                out[c] = (fg[c] & m) | (other & !m);
            }
        }
    }
}

/// Eight source bits from stream position `k`, pixel `j` of the group in
/// bit `7 - j` (so both bit orders share one expansion loop).
#[inline(always)]
fn bits8(s: &[u8], k: usize, msb: bool) -> u8 {
    let (i, sh) = (k / 8, (k % 8) as u32);
    let a = s[i];
    let b = if sh != 0 { s[i + 1] } else { 0 };
    if msb {
        (((a as u16) << 8 | b as u16) << sh >> 8) as u8
    } else {
        ((((b as u16) << 8 | a as u16) >> sh) as u8).reverse_bits()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Format, Surface};

    /// Every twin of the direct mono expansion (baseline, AVX2, AVX-512,
    /// as far as the CPU has them) against the per-pixel rule: a set
    /// source bit writes the foreground, a clear one the background
    /// (opaque) or nothing (transparent), at any phase, width and
    /// whole-byte format.
    #[test]
    fn mono_expansion_twins_are_the_per_pixel_rule() {
        let mut next = crate::test_rng::xorshift(0x853c_49e6_748f_ea9bu64);
        let formats = [
            Format::Xrgb8888,
            Format::Rgba8888,
            Format::Rgb888,
            Format::Rgb565Be,
            Format::Index8,
        ];
        let mut checked = [0usize; 3];
        for _ in 0..3000 {
            let fmt = formats[(next() % 5) as usize];
            let sfmt = if next().is_multiple_of(2) {
                Format::Index1Msb
            } else {
                Format::Index1Lsb
            };
            let (w, h) = (1 + (next() % 70) as u32, 1 + (next() % 4) as u32);
            let (sx, dx) = ((next() % 8) as u32, (next() % 3) as u32);
            let mut src = Surface::new(sx + w + (next() % 9) as u32, h, sfmt).unwrap();
            src.bytes_mut().iter_mut().for_each(|b| *b = next() as u8);
            let mut start = Surface::new(dx + w + 1, h, fmt).unwrap();
            start.bytes_mut().iter_mut().for_each(|b| *b = next() as u8);
            let fg = next() as u32 & fmt.value_mask();
            let bg = (next().is_multiple_of(2)).then(|| next() as u32 & fmt.value_mask());
            let mut want = start.clone();
            for y in 0..h {
                for x in 0..w {
                    let v = if src.pixel(sx + x, y) == Some(1) { Some(fg) } else { bg };
                    if let Some(v) = v {
                        crate::packed::set(fmt, want.row_mut(y).unwrap(), 0, (dx + x) as usize, v);
                    }
                }
            }
            let rect = Rect::new(dx as i32, 0, w, h);
            for isa in [Isa::Baseline, Isa::Avx2, Isa::Avx512] {
                if isa > crate::cpu::level() {
                    continue;
                }
                let mut got = start.clone();
                mono_direct_on(isa, &got.plane_mut(), rect, &src.plane(), sx, 0, (fg, bg));
                assert!(
                    got.bytes() == want.bytes(),
                    "{isa:?} {fmt:?} {sfmt:?} w {w} sx {sx} bg {bg:?}"
                );
                checked[isa as usize] += 1;
            }
        }
        assert!(checked[0] == 3000, "{checked:?}");
    }
}
