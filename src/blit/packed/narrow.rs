//! Packed rows of at most 16 bytes (a 64-pixel 1 bpp cursor or glyph
//! strip at any bit offset): each row is one 128-bit number, shifted into
//! the destination's alignment, combined by the mode and merged under one
//! edge mask. The byte-stream loop of [`super::shifter::packed_rows`] spends
//! most of such a row on its edge bytes and a short copy.
//!
//! With AVX-512 (BW and VL) a row is a masked 16-byte load, a 128-bit
//! shift, one ternary-logic instruction (the mode and the edge mask
//! together) and a masked store of exactly the row's bytes; elsewhere it
//! is two overlapping words each way. Both are tested against a
//! pixel-by-pixel reference below, and the whole path against the general
//! loop (tests/suite/blit_reference.rs).

use crate::plane::{Plane, PlaneMut};
use crate::{Rect, Rop};

/// The widest row, in bytes, this path takes.
pub(super) const MAX_BYTES: usize = 16;

/// [`super::shifter::packed_rows`] for rows whose source and destination
/// spans are both at most [`MAX_BYTES`] long.
pub(super) fn packed_rows(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    let rows = Rows::new(dst, rect, src, sx, sy);
    #[cfg(rasterops_x86)]
    if dst.stride >= 8 && crate::cpu::avx512() {
        // SAFETY: the CPU has just been found to have AVX-512 BW and VL.
        return unsafe { avx512::run(&rows, rop) };
    }
    rows.run_words(rop)
}

/// One call's rows, the mode aside.
struct Rows<'a> {
    dst: &'a PlaneMut,
    src: &'a Plane,
    /// First bytes of the first rows, and the bytes a row spans.
    d0: usize,
    s0: usize,
    nb: usize,
    snb: usize,
    h: usize,
    msb: bool,
    /// The bits written, as a row number (see [`load`]).
    mask: u128,
    /// The source number's shift right and left (one of them zero, both
    /// below 8).
    down: u32,
    up: u32,
}

impl<'a> Rows<'a> {
    fn new(dst: &'a PlaneMut, rect: Rect, src: &'a Plane, sx: u32, sy: u32) -> Self {
        let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
        let (s0, snb) = src.rows(sx, sy, rect.w, rect.h);
        let crate::plane::RowSpan { phase: dphase, .. } = dst.span(rect.x as u32, rect.y as u32, rect.w);
        let crate::plane::RowSpan { phase: sphase, .. } = src.span(sx, sy, rect.w);
        assert!(nb <= MAX_BYTES && snb <= MAX_BYTES);
        let msb = dst.format.msb_first();
        let bits = rect.w as usize * dst.format.bits_per_pixel() as usize;
        // A row as a number: MSB-first bytes big-endian from the top bit,
        // LSB-first bytes little-endian from bit 0, so that stream bit i
        // of a row is bit 127 − i (or bit i) of its number.
        let mask = if msb {
            let ones = |from: usize| u128::MAX.checked_shr(from as u32).unwrap_or(0);
            ones(dphase) & !ones(dphase + bits)
        } else {
            let low = if bits >= 128 { u128::MAX } else { (1u128 << bits) - 1 };
            low << dphase
        };
        // Stream bit j of the source row goes to stream bit j + shift.
        let shift = dphase as i32 - sphase as i32;
        let (down, up) = if (shift >= 0) == msb {
            (shift.unsigned_abs(), 0)
        } else {
            (0, shift.unsigned_abs())
        };
        Rows {
            dst,
            src,
            d0,
            s0,
            nb,
            snb,
            h: rect.h as usize,
            msb,
            mask,
            down,
            up,
        }
    }

    /// The rows through two overlapping words each way.
    fn run_words(&self, rop: Rop) {
        match (rop == Rop::COPY, self.msb) {
            (true, true) => self.words::<true>(|s, _| s),
            (true, false) => self.words::<false>(|s, _| s),
            (false, msb) => {
                let f = Truth::of(rop);
                if msb {
                    self.words::<true>(|s, d| f.apply(s, d))
                } else {
                    self.words::<false>(|s, d| f.apply(s, d))
                }
            }
        }
    }

    #[inline(always)]
    fn words<const MSB: bool>(&self, f: impl Fn(u128, u128) -> u128) {
        let Rows {
            dst,
            src,
            d0,
            s0,
            nb,
            snb,
            ..
        } = *self;
        let (down, up) = (self.down & 7, self.up & 7);
        for r in 0..self.h {
            // SAFETY: the first and last rows' spans of both planes were
            // bounds-checked (`rows`), rows between lie between them; each
            // access stays inside its row's `nb` (or `snb`) bytes, and the
            // plan checked that the planes do not overlap.
            unsafe {
                let s = src.ptr.add(s0 + r * src.stride);
                let d = dst.ptr.add(d0 + r * dst.stride);
                let old = load(d, nb, MSB);
                let new = f(load(s, snb, MSB) >> down << up, old);
                store(d, nb, MSB, (new & self.mask) | (old & !self.mask));
            }
        }
    }
}

/// A two-operand mode as its truth table: all-ones or zero for each pair
/// of source and destination bits, so that any mode is four ands.
struct Truth {
    sd: u128,
    s_nd: u128,
    ns_d: u128,
    ns_nd: u128,
}

impl Truth {
    fn of(rop: Rop) -> Self {
        let at = |s: u32, d: u32| if rop.apply(s, d) & 1 != 0 { u128::MAX } else { 0 };
        Truth {
            sd: at(1, 1),
            s_nd: at(1, 0),
            ns_d: at(0, 1),
            ns_nd: at(0, 0),
        }
    }

    #[inline(always)]
    fn apply(&self, s: u128, d: u128) -> u128 {
        (s & d & self.sd) | (s & !d & self.s_nd) | (!s & d & self.ns_d) | (!s & !d & self.ns_nd)
    }
}

/// Row bytes `p[0..n]` (1 ≤ n ≤ 16) as a row number (see [`Rows::new`]),
/// read as two words that overlap where `n` is not a whole pair.
///
/// # Safety
/// `p[0..n]` must be readable.
#[inline(always)]
unsafe fn load(p: *const u8, n: usize, msb: bool) -> u128 {
    // SAFETY: every read lies in `p[0..n]`.
    unsafe {
        if n >= 8 {
            let (a, b) = (read::<8>(p), read::<8>(p.add(n - 8)));
            if msb {
                (u64::from_be_bytes(a) as u128) << 64 | (u64::from_be_bytes(b) as u128) << (128 - 8 * n)
            } else {
                u64::from_le_bytes(a) as u128 | (u64::from_le_bytes(b) as u128) << (8 * n - 64)
            }
        } else if n >= 4 {
            let (a, b) = (read::<4>(p), read::<4>(p.add(n - 4)));
            if msb {
                (u32::from_be_bytes(a) as u128) << 96 | (u32::from_be_bytes(b) as u128) << (128 - 8 * n)
            } else {
                u32::from_le_bytes(a) as u128 | (u32::from_le_bytes(b) as u128) << (8 * n - 32)
            }
        } else {
            let mut v = 0u128;
            for i in 0..n {
                let byte = *p.add(i) as u128;
                v |= if msb { byte << (120 - 8 * i) } else { byte << (8 * i) };
            }
            v
        }
    }
}

/// Stores row number `v` into `p[0..n]`, the inverse of [`load`].
///
/// # Safety
/// `p[0..n]` must be writable.
#[inline(always)]
unsafe fn store(p: *mut u8, n: usize, msb: bool, v: u128) {
    // SAFETY: every write lies in `p[0..n]`; where the two words overlap
    // they write the same bytes.
    unsafe {
        if n >= 8 {
            let (a, b) = if msb {
                (
                    ((v >> 64) as u64).to_be_bytes(),
                    ((v >> (128 - 8 * n)) as u64).to_be_bytes(),
                )
            } else {
                ((v as u64).to_le_bytes(), ((v >> (8 * n - 64)) as u64).to_le_bytes())
            };
            p.cast::<[u8; 8]>().write_unaligned(a);
            p.add(n - 8).cast::<[u8; 8]>().write_unaligned(b);
        } else if n >= 4 {
            let (a, b) = if msb {
                (
                    ((v >> 96) as u32).to_be_bytes(),
                    ((v >> (128 - 8 * n)) as u32).to_be_bytes(),
                )
            } else {
                ((v as u32).to_le_bytes(), ((v >> (8 * n - 32)) as u32).to_le_bytes())
            };
            p.cast::<[u8; 4]>().write_unaligned(a);
            p.add(n - 4).cast::<[u8; 4]>().write_unaligned(b);
        } else {
            for i in 0..n {
                *p.add(i) = if msb {
                    (v >> (120 - 8 * i)) as u8
                } else {
                    (v >> (8 * i)) as u8
                };
            }
        }
    }
}

/// `N` bytes from `p`.
///
/// # Safety
/// `p[0..N]` must be readable.
#[inline(always)]
unsafe fn read<const N: usize>(p: *const u8) -> [u8; N] {
    // SAFETY: the caller's contract.
    unsafe { p.cast::<[u8; N]>().read_unaligned() }
}

/// The ternary-logic immediate of `d' = m ? f(s, d) : d` for mode
/// `code`, with operands (s, d, m): bit `4s + 2d + m` of the table.
#[cfg(rasterops_x86)]
pub(super) const fn table(code: u8) -> i32 {
    let rop = match Rop::from_code(code) {
        Some(r) => r,
        None => Rop::COPY,
    };
    let mut imm = 0;
    let mut i = 0;
    while i < 8 {
        let (s, d, m) = ((i >> 2) & 1, (i >> 1) & 1, i & 1);
        let v = if m == 1 { rop.apply(s, d) & 1 } else { d };
        imm |= (v as i32) << i;
        i += 1;
    }
    imm
}

#[cfg(rasterops_x86)]
mod avx512 {
    use super::{table, Rows};
    use crate::Rop;
    use core::arch::x86_64::*;

    /// # Safety
    /// The CPU must have AVX-512 BW and VL.
    #[target_feature(enable = "avx512f,avx512bw,avx512vl")]
    pub(super) unsafe fn run(rows: &Rows, rop: Rop) {
        by_mode!(rop, rows.msb, rows.avx512, table, rows.run_words(rop))
    }

    impl Rows<'_> {
        #[target_feature(enable = "avx512f,avx512bw,avx512vl")]
        fn avx512<const TABLE: i32, const MSB: bool>(&self) {
            let Rows {
                dst,
                src,
                d0,
                s0,
                nb,
                snb,
                ..
            } = *self;
            let (kd, ks) = (((1u32 << nb) - 1) as __mmask16, ((1u32 << snb) - 1) as __mmask16);
            // Memory order to row number and back: reversed bytes for
            // MSB-first rows, as they are for LSB-first ones.
            let order = if MSB {
                _mm_set_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
            } else {
                _mm_set_epi8(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0)
            };
            let bytes = if MSB {
                self.mask.to_be_bytes()
            } else {
                self.mask.to_le_bytes()
            };
            // SAFETY: a 16-byte read of a local array.
            let mask = unsafe { _mm_loadu_si128(bytes.as_ptr().cast()) };
            let count = |n: u32| _mm_cvtsi32_si128(n as i32);
            let (down, down_rest) = (count(self.down), count(64 - self.down));
            let (up, up_rest) = (count(self.up), count(64 - self.up));
            let row = |r: usize| {
                // SAFETY: as in `Rows::words` (rows below `h`).
                unsafe { (src.ptr.add(s0 + r * src.stride), dst.ptr.add(d0 + r * dst.stride)) }
            };
            // A load that overlaps an earlier masked store waits for the
            // store to retire, even on lanes the store left alone: each
            // row's old bytes are read before the row above is stored (the
            // caller keeps rows 8 bytes apart, so no load reaches back to
            // the store two rows up).
            // SAFETY: the masked loads and stores touch only a row's `snb`
            // and `nb` bytes (masked lanes are neither read nor written,
            // nor can they fault).
            let mut next = unsafe { _mm_maskz_loadu_epi8(kd, row(0).1.cast()) };
            for r in 0..self.h {
                let (s, d) = row(r);
                let old = next;
                // SAFETY: as above.
                unsafe {
                    if r + 1 < self.h {
                        next = _mm_maskz_loadu_epi8(kd, row(r + 1).1.cast());
                    }
                    let v = _mm_shuffle_epi8(_mm_maskz_loadu_epi8(ks, s.cast()), order);
                    // The 128-bit shifts: each 64-bit half, and the bits
                    // that cross between the halves.
                    let v = _mm_or_si128(_mm_srl_epi64(v, down), _mm_sll_epi64(_mm_srli_si128::<8>(v), down_rest));
                    let v = _mm_or_si128(_mm_sll_epi64(v, up), _mm_srl_epi64(_mm_slli_si128::<8>(v), up_rest));
                    let v = _mm_shuffle_epi8(v, order);
                    let new = _mm_ternarylogic_epi32::<TABLE>(v, old, mask);
                    _mm_mask_storeu_epi8(d.cast(), kd, new);
                }
            }
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::{Format, Surface};
    use alloc::vec::Vec;

    type Owned = Surface<Vec<u8>>;

    /// A case for the packed row loops: random source and destination
    /// surfaces of `format` (`sw` and `dw` pixels wide, `h` rows), the
    /// destination as it starts, and as it ends after `w` pixels of every
    /// row from `sx` to `dx` through `rop`, pixel by pixel.
    pub(in crate::blit) fn packed_case(
        next: &mut dyn FnMut() -> u64,
        format: Format,
        (sw, dw, h): (u32, u32, u32),
        (sx, dx, w): (u32, u32, u32),
        rop: Rop,
    ) -> [Owned; 3] {
        let bpp = format.bits_per_pixel();
        let mut random = |sw: u32| {
            let mut s = Surface::new(sw, h, format).unwrap();
            s.bytes_mut().iter_mut().for_each(|b| *b = next() as u8);
            s
        };
        let (src, start) = (random(sw), random(dw));
        let mut want = start.clone();
        for y in 0..h {
            for x in 0..w {
                let s = src.pixel(sx + x, y).unwrap();
                let d = want.pixel(dx + x, y).unwrap();
                let v = rop.apply(s, d) & ((1 << bpp) - 1);
                crate::packed::set(format, want.row_mut(y).unwrap(), 0, (dx + x) as usize, v);
            }
        }
        [src, start, want]
    }

    /// Both row loops against a pixel-by-pixel copy through the mode, for
    /// every phase pair, widths up to the 16-byte limit, all 16 modes and
    /// every packed format, on rows that share no bytes and rows that sit
    /// one byte apart (a stride of the row's own length).
    #[test]
    fn narrow_rows_are_the_pixel_by_pixel_copy() {
        let mut next = crate::test_rng::xorshift(0x2545_f491_4f6c_dd1du64);
        let mut checked = 0;
        for format in [
            Format::Index1Msb,
            Format::Index1Lsb,
            Format::Index2Msb,
            Format::Index4Msb,
            Format::Index4Lsb,
        ] {
            let bpp = format.bits_per_pixel();
            let per_byte = 8 / bpp;
            for _ in 0..1500 {
                let w = 1 + (next() % (128 / bpp as u64)) as u32;
                let (sx, dx) = ((next() % per_byte as u64) as u32, (next() % per_byte as u64) as u32);
                if (sx.max(dx) + w) * bpp > 128 {
                    continue;
                }
                let h = 1 + (next() % 5) as u32;
                let rop = Rop::from_code((next() % 16) as u8).unwrap();
                let sw = sx + w + (next() % 3) as u32;
                let dw = dx + w + (next() % 3) as u32;
                let [src, start, want] = packed_case(&mut next, format, (sw, dw, h), (sx, dx, w), rop);
                let rect = Rect::new(dx as i32, 0, w, h);
                let mut words = start.clone();
                Rows::new(&words.plane_mut(), rect, &src.plane(), sx, 0).run_words(rop);
                assert!(
                    words.bytes() == want.bytes(),
                    "words: {format:?} {rop:?} w {w} sx {sx} dx {dx}"
                );
                #[cfg(rasterops_x86)]
                if crate::cpu::avx512() {
                    let mut wide = start.clone();
                    // SAFETY: AVX-512 BW and VL were just detected.
                    unsafe { avx512::run(&Rows::new(&wide.plane_mut(), rect, &src.plane(), sx, 0), rop) };
                    assert!(
                        wide.bytes() == want.bytes(),
                        "avx512: {format:?} {rop:?} w {w} sx {sx} dx {dx}"
                    );
                }
                checked += 1;
            }
        }
        assert!(checked > 5000, "{checked}");
    }
}
