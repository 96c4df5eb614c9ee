//! Same-format copies of whole-byte rows: short rows pair by pair,
//! medium rows through a snapshot, gapped scrolls in place, long rows
//! through `memory`.

use alloc::vec;
use alloc::vec::Vec;

use super::{Isa, RowPair};
use crate::kernel::rop_kernel;
use crate::Rop;

/// Same-format copy of whole-byte pixels under a two-operand mode, the
/// rows bottom up where `bottom_up` (the destination lies after an
/// overlapping source).
pub(in crate::blit) fn same_format_rows(rows: RowPair<'_>, rop: Rop, overlap: bool, bottom_up: bool) {
    let RowPair { dst, src, nb, h, .. } = rows;
    let kern = rop_kernel(rop);
    // Rows that follow each other without a gap (full-width rectangles of
    // tight surfaces) are one long row: one memcpy or memmove, not h.
    let rows = if src.stride == nb && dst.stride == nb && (rop == Rop::COPY || !overlap) {
        RowPair {
            nb: nb * h,
            h: 1,
            ..rows
        }
    } else {
        rows
    };
    let RowPair { d0, s0, nb, h, .. } = rows;
    // Overlapping rows of one stride with a short gap between them (a
    // scroll by a few pixels): one memmove per group of rows, the gaps
    // saved and put back, instead of a call per row.
    let gap = src.stride.wrapping_sub(nb);
    // The gaps are bytes outside the rectangle: only where no one else
    // may be using them meanwhile.
    if rop == Rop::COPY
        && overlap
        && dst.exclusive
        && src.stride == dst.stride
        && h > 1
        && gap <= MAX_GAP
        && gap * 4 <= nb
    {
        crate::route::taken("rows:gapped_moves");
        return gapped_moves(rows, bottom_up);
    }
    if rop == Rop::COPY && nb <= SHORT_ROW {
        crate::route::taken("rows:short");
        return short_rows(rows, bottom_up);
    }
    if rop == Rop::COPY && nb <= MEDIUM_ROW && medium_rows(crate::cpu::level(), rows, bottom_up) {
        crate::route::taken("rows:medium_avx2");
        return;
    }
    crate::route::taken(if h == 1 { "rows:one_block" } else { "rows:each_row" });
    let mut tmp = if overlap && rop != Rop::COPY {
        vec![0u8; nb]
    } else {
        Vec::new()
    };
    for i in 0..h {
        let r = if bottom_up { h - 1 - i } else { i };
        // SAFETY: rows 0 and h-1 were bounds-checked by `rows`, rows
        // between lie between them (a merged row spans exactly those bytes,
        // each stride being one row). Overlapping rows are never borrowed
        // as slices at the same time: `ptr::copy` is memmove, and the other
        // modes read the source row into `tmp` first.
        unsafe {
            let sp = src.ptr.add(s0 + r * src.stride);
            let dp = dst.ptr.add(d0 + r * dst.stride);
            if rop == Rop::COPY {
                // memcpy / memmove straight, the bandwidth limit.
                if overlap {
                    crate::blit::memory::copy(sp, dp, nb);
                } else {
                    crate::blit::memory::copy_nonoverlapping(sp, dp, nb);
                }
            } else if overlap {
                core::ptr::copy(sp, tmp.as_mut_ptr(), nb);
                kern(core::slice::from_raw_parts_mut(dp, nb), &tmp);
            } else {
                kern(
                    core::slice::from_raw_parts_mut(dp, nb),
                    core::slice::from_raw_parts(sp, nb),
                );
            }
        }
    }
}

/// Rows of at most [`SHORT_ROW`] bytes in copy mode (tiles, sprites),
/// walked by pointer in `same_format_rows`'s order (bottom up where
/// the destination lies after the source), each one [`copy_short`].
fn short_rows(rows: RowPair<'_>, bottom_up: bool) {
    let (mut sp, mut dp, ss, ds) = rows.walk(bottom_up);
    let RowPair { nb, h, .. } = rows;
    for _ in 0..h {
        // SAFETY: rows 0 and h − 1 of both planes were bounds-checked by
        // `rows` (the caller's contract), every row visited lies between
        // them; the pointers step past them only after the last row,
        // without an access.
        unsafe { copy_short(sp, dp, nb) };
        sp = sp.wrapping_offset(ss);
        dp = dp.wrapping_offset(ds);
    }
}

/// The longest row [`copy_short`] copies.
const SHORT_ROW: usize = 64;

/// The longest row [`medium_rows`] holds in registers: eight 32-byte
/// vectors.
const MEDIUM_ROW: usize = 256;

/// Rows of more than [`SHORT_ROW`] and at most [`MEDIUM_ROW`] bytes in
/// copy mode (sprites, 64-pixel tiles, scrolls of small windows), in
/// `short_rows`' order, each row read whole into vector registers before
/// any of it is written: memmove's result, without a call and its size
/// dispatch per row. False (having done nothing) where the CPU lacks AVX2
/// or `isa` says not to use it.
fn medium_rows(isa: Isa, rows: RowPair<'_>, bottom_up: bool) -> bool {
    #[cfg(rasterops_x86)]
    if isa.min(crate::cpu::level()) >= Isa::Avx2 && (SHORT_ROW + 1..=MEDIUM_ROW).contains(&rows.nb) {
        let (sp, dp, ss, ds) = rows.walk(bottom_up);
        let RowPair { nb, h, .. } = rows;
        let walk = MediumWalk { sp, dp, ss, ds, nb, h };
        // SAFETY: the CPU has AVX2; rows 0 and h − 1 of both planes were
        // bounds-checked by `rows` (the caller's contract), and every row
        // the walk visits lies between them.
        // Rows of 128 bytes or more as 64-byte words (as few stores as
        // memmove's); shorter ones as 32-byte words, which waste less
        // on the overlapping last word (96-byte rows: 1.1x faster).
        if isa.min(crate::cpu::level()) == Isa::Avx512 && nb >= 128 {
            // SAFETY: as below, and the CPU has AVX-512 F.
            unsafe {
                match nb.div_ceil(64) {
                    2 => walk.run512::<2>(),
                    3 => walk.run512::<3>(),
                    _ => walk.run512::<4>(),
                }
            }
            return true;
        }
        unsafe {
            match nb.div_ceil(32) {
                3 => walk.run::<3>(),
                4 => walk.run::<4>(),
                5 => walk.run::<5>(),
                6 => walk.run::<6>(),
                7 => walk.run::<7>(),
                _ => walk.run::<8>(),
            }
        }
        return true;
    }
    let _ = (isa, rows, bottom_up);
    false
}

/// The pointer walk of [`medium_rows`]: the first row visited, the steps
/// to the next, the row length and the row count.
#[cfg(rasterops_x86)]
struct MediumWalk {
    sp: *const u8,
    dp: *mut u8,
    ss: isize,
    ds: isize,
    nb: usize,
    h: usize,
}

#[cfg(rasterops_x86)]
impl MediumWalk {
    /// Each row as `K` 32-byte words, the last one ending at the row's end
    /// (overlapping the one before it when the length is not a multiple of
    /// 32), all loaded before the first is stored.
    ///
    /// # Safety
    /// The CPU has AVX2; `32·(K − 1) < nb ≤ 32·K`; every row visited is
    /// readable at its source and writable at its destination.
    #[target_feature(enable = "avx512f")]
    unsafe fn run512<const K: usize>(&self) {
        use core::arch::x86_64::*;
        debug_assert!(64 * (K - 1) < self.nb && self.nb <= 64 * K);
        let tail = self.nb - 64;
        let at = |i: usize| if i + 1 == K { tail } else { 64 * i };
        let (mut sp, mut dp) = (self.sp, self.dp);
        for _ in 0..self.h {
            // SAFETY: as in `run`.
            unsafe {
                let words: [__m512i; K] = core::array::from_fn(|i| _mm512_loadu_si512(sp.add(at(i)).cast()));
                for (i, w) in words.iter().enumerate() {
                    _mm512_storeu_si512(dp.add(at(i)).cast(), *w);
                }
            }
            sp = sp.wrapping_offset(self.ss);
            dp = dp.wrapping_offset(self.ds);
        }
    }

    #[target_feature(enable = "avx2")]
    unsafe fn run<const K: usize>(&self) {
        use core::arch::x86_64::*;
        debug_assert!(32 * (K - 1) < self.nb && self.nb <= 32 * K);
        let tail = self.nb - 32;
        let at = |i: usize| if i + 1 == K { tail } else { 32 * i };
        let (mut sp, mut dp) = (self.sp, self.dp);
        for _ in 0..self.h {
            // SAFETY: every word lies in the row's nb bytes (the caller's
            // contract); the pointers step past the last row only after it,
            // without an access.
            unsafe {
                let words: [__m256i; K] = core::array::from_fn(|i| _mm256_loadu_si256(sp.add(at(i)).cast()));
                for (i, w) in words.iter().enumerate() {
                    _mm256_storeu_si256(dp.add(at(i)).cast(), *w);
                }
            }
            sp = sp.wrapping_offset(self.ss);
            dp = dp.wrapping_offset(self.ds);
        }
    }
}

/// `n` bytes (at most [`SHORT_ROW`]) from `s` to `d` as two overlapping
/// words, both read before either is written: memmove's result without
/// its call, for the short rows of tiles and sprites.
///
/// # Safety
/// `s[0..n]` readable and `d[0..n]` writable (they may overlap).
#[inline(always)]
unsafe fn copy_short(s: *const u8, d: *mut u8, n: usize) {
    #[inline(always)]
    unsafe fn pair<const W: usize>(s: *const u8, d: *mut u8, n: usize) {
        // SAFETY: W ≤ n, so both words lie in the n bytes.
        unsafe {
            if n == W {
                // One word: a tile row of 8 pixels of 4 bytes, say.
                d.cast::<[u8; W]>()
                    .write_unaligned(s.cast::<[u8; W]>().read_unaligned());
                return;
            }
            let (a, b) = (
                s.cast::<[u8; W]>().read_unaligned(),
                s.add(n - W).cast::<[u8; W]>().read_unaligned(),
            );
            d.cast::<[u8; W]>().write_unaligned(a);
            d.add(n - W).cast::<[u8; W]>().write_unaligned(b);
        }
    }
    debug_assert!(n <= SHORT_ROW);
    // SAFETY: the caller's contract; each branch's word fits in n.
    unsafe {
        match n {
            32.. => pair::<32>(s, d, n),
            16.. => pair::<16>(s, d, n),
            8.. => pair::<8>(s, d, n),
            4.. => pair::<4>(s, d, n),
            _ => {
                let v: [u8; 3] = core::array::from_fn(|i| if i < n { *s.add(i) } else { 0 });
                for (i, &b) in v.iter().enumerate().take(n) {
                    *d.add(i) = b;
                }
            }
        }
    }
}

/// The longest gap between rows [`gapped_moves`] moves over.
const MAX_GAP: usize = 64;

/// Bytes of gaps one group of [`gapped_moves`] saves.
const GAP_BUFFER: usize = 4096;

/// Rows `0..h` of `nb` bytes, `stride` apart, moved from `s0` to `d0` in
/// one buffer (they overlap): per group of rows, one memmove covers the
/// group's rows and the gaps between them (the destination bytes from one
/// row's end to the next row's start, not part of the rectangle), and the
/// gaps then get their own bytes back. Groups run in the order that keeps
/// each group's source intact (`bottom_up` when the destination lies after
/// the source), and a group's gaps hold their bytes again before the next
/// group reads, so the result is the row-by-row walk's.
///
/// Where the rows move by δ bytes with gap ≤ |δ| ≤ nb (a scroll by a few
/// pixels along the row) the memmove itself carries each gap's bytes to
/// δ before it, inside a row, and they are copied back from there; other
/// moves save the gaps first.
fn gapped_moves(rows: RowPair<'_>, bottom_up: bool) {
    let RowPair {
        dst,
        d0,
        src,
        s0,
        nb,
        h,
    } = rows;
    let (dst, src, stride) = (dst.ptr, src.ptr, dst.stride);
    let gap = stride - nb;
    let delta = (src as usize + s0).wrapping_sub(dst as usize + d0) as isize;
    let carried = (gap..=nb).contains(&delta.unsigned_abs());
    // Written before it is read, so left uninitialised: zeroing it cost as
    // much as the moves of a small scroll.
    let mut saved = [core::mem::MaybeUninit::<u8>::uninit(); GAP_BUFFER];
    // Rows per group: its inner gaps fit the buffer (carried gaps need none).
    let per = if gap == 0 || carried {
        h
    } else {
        (GAP_BUFFER / gap + 1).min(h)
    };
    let groups = h.div_ceil(per);
    for k in 0..groups {
        let g = if bottom_up { groups - 1 - k } else { k };
        let (first, rows) = (g * per, per.min(h - g * per));
        let len = (rows - 1) * stride + nb;
        // SAFETY: every row 0..h of both planes lies inside their common
        // buffer (`rows` checked rows 0 and h − 1 of each); a group spans
        // its first row's start to its last row's end, so the memmove and
        // the gaps (which lie between its rows) stay inside. `saved` holds
        // (rows − 1)·gap ≤ GAP_BUFFER bytes. A carried gap's bytes lie
        // |δ| ≥ gap away (no overlap), inside the group's rows (|δ| ≤ nb).
        unsafe {
            let dp = dst.add(d0 + first * stride);
            let sp = src.add(s0 + first * stride);
            if !carried {
                copy_gaps(dp.add(nb), stride, saved.as_mut_ptr().cast(), gap, gap, rows - 1);
            }
            crate::blit::memory::copy(sp, dp, len);
            let at = dp.add(nb);
            if carried {
                copy_gaps(at.offset(-delta), stride, at, stride, gap, rows - 1);
            } else {
                copy_gaps(saved.as_ptr().cast(), gap, at, stride, gap, rows - 1);
            }
        }
    }
}

/// `count` runs of `n` bytes, from `s` (runs `s_step` apart) to `d`
/// (`d_step` apart), none overlapping: one or two 32-bit pixels a run
/// without a memcpy call.
///
/// # Safety
///
/// Every run is readable at `s` and writable at `d`, and no two overlap.
#[inline(always)]
unsafe fn copy_gaps(s: *const u8, s_step: usize, d: *mut u8, d_step: usize, n: usize, count: usize) {
    #[inline(always)]
    unsafe fn each(
        s: *const u8,
        s_step: usize,
        d: *mut u8,
        d_step: usize,
        count: usize,
        one: impl Fn(*const u8, *mut u8),
    ) {
        let (mut s, mut d) = (s, d);
        for _ in 0..count {
            one(s, d);
            // The last step may point past the end, and is not used.
            s = s.wrapping_add(s_step);
            d = d.wrapping_add(d_step);
        }
    }
    // SAFETY: the caller's.
    unsafe {
        match n {
            4 => each(s, s_step, d, d_step, count, |s, d| {
                d.cast::<u32>().write_unaligned(s.cast::<u32>().read_unaligned())
            }),
            8 => each(s, s_step, d, d_step, count, |s, d| {
                d.cast::<u64>().write_unaligned(s.cast::<u64>().read_unaligned())
            }),
            _ => each(s, s_step, d, d_step, count, |s, d| {
                core::ptr::copy_nonoverlapping(s, d, n)
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::Plane;
    use crate::{Format, Surface};

    use alloc::vec::Vec;

    /// The short-row copy is memmove: every length it takes, every
    /// overlap in both directions, against `copy_within`.
    #[test]
    fn short_rows_copy_as_memmove_does() {
        let mut next = crate::test_rng::xorshift(0x3c6e_f372_fe94_f82bu64);
        for n in 0..=SHORT_ROW {
            for shift in -70i32..=70 {
                let base: Vec<u8> = (0..220).map(|_| next() as u8).collect();
                let (s0, d0) = (70usize, (70 + shift) as usize);
                let mut want = base.clone();
                want.copy_within(s0..s0 + n, d0);
                let mut got = base.clone();
                let p = got.as_mut_ptr();
                // SAFETY: both ranges lie inside the 220 bytes.
                unsafe { copy_short(p.add(s0), p.add(d0), n) };
                assert_eq!(got, want, "n {n} shift {shift}");
            }
        }
    }

    /// Medium rows (every length from 65 to 256 bytes) at each vector
    /// width the CPU has: rows moved within one buffer by every kind of
    /// offset (along the row, across rows, diagonally, both directions),
    /// in the order the plan gives, against copying from a snapshot.
    #[test]
    fn medium_rows_are_the_snapshot_copy() {
        let mut next = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15u64);
        let (w, h) = (300u32, 12u32);
        let mut ran = [0usize; 3];
        for nb in SHORT_ROW + 1..=MEDIUM_ROW {
            for _ in 0..6 {
                let rows = 1 + (next() % 5) as u32;
                let (sx, sy) = (
                    (next() % (w - nb as u32 + 1) as u64) as u32,
                    (next() % (h - rows + 1) as u64) as u32,
                );
                let (dx, dy) = (
                    (next() % (w - nb as u32 + 1) as u64) as u32,
                    (next() % (h - rows + 1) as u64) as u32,
                );
                let mut start = Surface::new(w, h, Format::Index8).unwrap();
                start.bytes_mut().iter_mut().for_each(|b| *b = next() as u8);
                let mut want = start.bytes().to_vec();
                for r in 0..rows as usize {
                    let (so, dof) = (
                        (sy as usize + r) * w as usize + sx as usize,
                        (dy as usize + r) * w as usize + dx as usize,
                    );
                    want[dof..dof + nb].copy_from_slice(&start.bytes()[so..so + nb]);
                }
                for (k, isa) in [Isa::Baseline, Isa::Avx2, Isa::Avx512].into_iter().enumerate() {
                    let mut got = start.clone();
                    let dst = got.plane_mut();
                    let src = Plane {
                        ptr: dst.ptr,
                        layout: dst.layout,
                    };
                    let (d0, _) = dst.rows(dx, dy, nb as u32, rows);
                    let (s0, _) = src.rows(sx, sy, nb as u32, rows);
                    let pair = RowPair {
                        dst: &dst,
                        d0,
                        src: &src,
                        s0,
                        nb,
                        h: rows as usize,
                    };
                    if medium_rows(isa, pair, d0 > s0) {
                        ran[k] += 1;
                        assert_eq!(
                            got.bytes(),
                            &want[..],
                            "{isa:?} nb {nb} rows {rows} ({sx},{sy}) -> ({dx},{dy})"
                        );
                    }
                }
            }
        }
        // The twins this CPU has all ran (Baseline never does: it declines).
        assert_eq!(ran[0], 0);
        let cases = 6 * (MEDIUM_ROW - SHORT_ROW);
        let has = crate::cpu::level();
        assert_eq!(ran[1], if has >= Isa::Avx2 { cases } else { 0 });
        assert_eq!(ran[2], if has >= Isa::Avx2 { cases } else { 0 });
    }
}
