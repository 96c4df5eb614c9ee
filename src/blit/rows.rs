//! The fast strategies of the plan (`plan::Strategy`), each a tight loop
//! over whole rows, tested against the general loop with the fast paths
//! switched off (tests/suite/blit_reference.rs).

use alloc::boxed::Box;
use alloc::vec;
use alloc::vec::Vec;

use crate::kernel::{rop_kernel, rop_kernel_masked};
use crate::packed::byte_mask;
use crate::plane::{Plane, PlaneMut};
use crate::{Rect, Rop};

/// Same-format copy of whole-byte pixels under a two-operand mode.
#[allow(clippy::too_many_arguments)]
pub(super) fn same_format_rows(
    dst: &PlaneMut,
    rect: Rect,
    src: &Plane,
    sx: u32,
    sy: u32,
    rop: Rop,
    overlap: bool,
    bottom_up: bool,
) {
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, _) = src.rows(sx, sy, rect.w, rect.h);
    same_format_rows_at(dst, d0, src, s0, (nb, rect.h as usize), rop, overlap, bottom_up)
}

/// [`same_format_rows`] from its rows' first offsets `d0` and `s0`, which
/// the caller took from [`crate::plane::Layout::rows`] for `h` rows of
/// `nb` bytes (so every row is inside both planes).
#[allow(clippy::too_many_arguments)]
pub(super) fn same_format_rows_at(
    dst: &PlaneMut,
    d0: usize,
    src: &Plane,
    s0: usize,
    (nb, h): (usize, usize),
    rop: Rop,
    overlap: bool,
    bottom_up: bool,
) {
    let kern = rop_kernel(rop);
    // Rows that follow each other without a gap (full-width rectangles of
    // tight surfaces) are one long row: one memcpy or memmove, not h.
    let (nb, h) = if src.stride == nb && dst.stride == nb && (rop == Rop::COPY || !overlap) {
        (nb * h, 1)
    } else {
        (nb, h)
    };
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
        return gapped_moves(dst.ptr, d0, src.ptr, s0, dst.stride, nb, h, bottom_up);
    }
    if rop == Rop::COPY && nb <= SHORT_ROW {
        crate::route::taken("rows:short");
        return short_rows(dst, d0, src, s0, (nb, h), bottom_up);
    }
    if rop == Rop::COPY && nb <= MEDIUM_ROW && medium_rows(crate::cpu::level(), dst, d0, src, s0, (nb, h), bottom_up) {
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
                    super::memory::copy(sp, dp, nb);
                } else {
                    super::memory::copy_nonoverlapping(sp, dp, nb);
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
/// walked by pointer in `same_format_rows_at`'s order (bottom up where
/// the destination lies after the source), each one [`copy_short`].
fn short_rows(dst: &PlaneMut, d0: usize, src: &Plane, s0: usize, (nb, h): (usize, usize), bottom_up: bool) {
    let last = h.saturating_sub(1);
    let (mut sp, mut dp, ss, ds) = if bottom_up {
        (
            src.ptr.wrapping_add(s0 + last * src.stride),
            dst.ptr.wrapping_add(d0 + last * dst.stride),
            -(src.stride as isize),
            -(dst.stride as isize),
        )
    } else {
        (
            src.ptr.wrapping_add(s0),
            dst.ptr.wrapping_add(d0),
            src.stride as isize,
            dst.stride as isize,
        )
    };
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
fn medium_rows(
    isa: Isa,
    dst: &PlaneMut,
    d0: usize,
    src: &Plane,
    s0: usize,
    (nb, h): (usize, usize),
    bottom_up: bool,
) -> bool {
    #[cfg(rasterops_x86)]
    if isa.min(crate::cpu::level()) >= Isa::Avx2 && (SHORT_ROW + 1..=MEDIUM_ROW).contains(&nb) {
        let last = h.saturating_sub(1);
        let (sp, dp, ss, ds) = if bottom_up {
            (
                src.ptr.wrapping_add(s0 + last * src.stride),
                dst.ptr.wrapping_add(d0 + last * dst.stride),
                -(src.stride as isize),
                -(dst.stride as isize),
            )
        } else {
            (
                src.ptr.wrapping_add(s0),
                dst.ptr.wrapping_add(d0),
                src.stride as isize,
                dst.stride as isize,
            )
        };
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
    let _ = (isa, dst, d0, src, s0, nb, h, bottom_up);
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
#[allow(clippy::too_many_arguments)]
fn gapped_moves(
    dst: *mut u8,
    d0: usize,
    src: *const u8,
    s0: usize,
    stride: usize,
    nb: usize,
    h: usize,
    bottom_up: bool,
) {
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
            super::memory::copy(sp, dp, len);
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

/// Same-format copy of packed pixels (1, 2, 4 bpp) from any bit offset to
/// any bit offset under a two-operand mode. The source stream is shifted by
/// a constant number of bits into the destination's alignment, 64 bytes at
/// a time through a stack buffer, and combined by the mode's kernel; the
/// partial first and last bytes are merged under their edge masks.
pub(super) fn packed_rows(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    let (_, _, nb) = dst.span(rect.x as u32, rect.y as u32, rect.w);
    let (_, _, snb) = src.span(sx, sy, rect.w);
    if nb.max(snb) <= super::narrow::MAX_BYTES {
        crate::route::taken("packed:narrow");
        return super::narrow::packed_rows(dst, rect, src, sx, sy, rop);
    }
    if super::masked::packed_rows(dst, rect, src, sx, sy, rop) {
        crate::route::taken("packed:masked");
        return;
    }
    crate::route::taken("packed:shifter");
    #[cfg(rasterops_x86)]
    if crate::cpu::avx512() {
        // SAFETY: the CPU has just been found to have AVX-512 BW (and so
        // AVX2).
        return unsafe { packed_rows_avx512(dst, rect, src, sx, sy, rop) };
    }
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        // SAFETY: the CPU has just been found to have AVX2.
        return unsafe { packed_rows_avx2(dst, rect, src, sx, sy, rop) };
    }
    packed_rows_body::<false, false>(dst, rect, src, sx, sy, rop)
}

/// [`packed_rows`] compiled for AVX2, with the AVX2 shifter inlined.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn packed_rows_avx2(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    packed_rows_body::<true, false>(dst, rect, src, sx, sy, rop)
}

/// [`packed_rows`] with the 64-byte AVX-512 shifter.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2,avx512f,avx512bw")]
fn packed_rows_avx512(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    packed_rows_body::<true, true>(dst, rect, src, sx, sy, rop)
}

#[inline(always)]
fn packed_rows_body<const AVX2: bool, const WIDE: bool>(
    dst: &PlaneMut,
    rect: Rect,
    src: &Plane,
    sx: u32,
    sy: u32,
    rop: Rop,
) {
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, snb) = src.rows(sx, sy, rect.w, rect.h);
    let (_, dphase, _) = dst.span(rect.x as u32, rect.y as u32, rect.w);
    let (_, sphase, _) = src.span(sx, sy, rect.w);
    let msb = dst.format.msb_first();
    let bits = rect.w as usize * dst.format.bits_per_pixel() as usize;
    let (first_m, last_m) = edge_masks(msb, dphase, bits, nb);
    let kern = rop_kernel(rop);
    let masked = rop_kernel_masked(rop);
    let (k0, sh) = source_offset(sphase, dphase);
    let mut buf = [0u8; 64];
    for r in 0..rect.h as usize {
        // SAFETY: rows 0 and h-1 of both planes were bounds-checked, rows
        // between lie between them, and the caller checked that the source
        // does not overlap the destination.
        let (d, s) = unsafe {
            (
                core::slice::from_raw_parts_mut(dst.ptr.add(d0 + r * dst.stride), nb),
                core::slice::from_raw_parts(src.ptr.add(s0 + r * src.stride), snb),
            )
        };
        let e0 = shifted_byte(s, k0, sh, msb);
        if rop == Rop::COPY {
            d[0] = (e0 & first_m) | (d[0] & !first_m);
        } else {
            masked(&mut d[..1], &[e0], &[first_m]);
        }
        if nb > 1 {
            let e1 = shifted_byte(s, k0 + nb as isize - 1, sh, msb);
            let l = nb - 1;
            if rop == Rop::COPY {
                d[l] = (e1 & last_m) | (d[l] & !last_m);
            } else {
                masked(&mut d[l..], &[e1], &[last_m]);
            }
        }
        if nb <= 2 {
            continue;
        }
        // The middle: every bit it needs lies inside the source span, so
        // bytes k0+j and k0+j+1 exist for 1 <= j <= nb-2 (k0 >= -1).
        let mid = &mut d[1..nb - 1];
        let at = (k0 + 1) as usize;
        let x = &s[at..at + mid.len()];
        if sh == 0 {
            kern(mid, x);
            continue;
        }
        if rop == Rop::COPY {
            shift_pair::<AVX2, WIDE>(mid, s, at, sh, msb);
        } else {
            for (c, m) in mid.chunks_mut(64).enumerate() {
                let t = &mut buf[..m.len()];
                shift_pair::<AVX2, WIDE>(t, s, at + 64 * c, sh, msb);
                kern(m, t);
            }
        }
    }
}

/// The bits written of a packed row's first and last destination bytes,
/// for `bits` bits from bit `dphase` of the first over `nb` bytes (a row
/// of one byte has both edges in the first; the last is then 0xff).
pub(super) fn edge_masks(msb: bool, dphase: usize, bits: usize, nb: usize) -> (u8, u8) {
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
pub(super) fn source_offset(sphase: usize, dphase: usize) -> (isize, u32) {
    let base = sphase as isize - dphase as isize;
    (base.div_euclid(8), base.rem_euclid(8) as u32)
}

/// Source stream byte `k` shifted by `sh` bits into the destination's
/// alignment (bytes outside `s` read as zero: the edge bytes may reach
/// one past either end).
fn shifted_byte(s: &[u8], k: isize, sh: u32, msb: bool) -> u8 {
    let get = |i: isize| {
        if i >= 0 && (i as usize) < s.len() {
            s[i as usize]
        } else {
            0
        }
    };
    let (x, y) = (get(k), get(k + 1));
    if sh == 0 {
        x
    } else if msb {
        (x << sh) | (y >> (8 - sh))
    } else {
        (x >> sh) | (y << (8 - sh))
    }
}

/// `o[j]` = source bytes `s[at + j]` and `s[at + j + 1]` shifted by `sh`
/// (1..=7) bits, for the `j` whose bytes `s` holds (`s` needs `at +
/// o.len() + 1` bytes for all of them).
#[inline(always)]
fn shift_pair<const AVX2: bool, const WIDE: bool>(o: &mut [u8], s: &[u8], at: usize, sh: u32, msb: bool) {
    let n = o.len().min(s.len().saturating_sub(at + 1));
    #[cfg(rasterops_x86)]
    if WIDE && n >= 64 {
        // SAFETY: WIDE is true only inside `packed_rows_avx512`, which runs
        // only on a CPU with AVX-512 BW.
        return unsafe { shift_pair_avx512(&mut o[..n], &s[at..at + n], &s[at + 1..at + 1 + n], sh, msb) };
    }
    #[cfg(rasterops_x86)]
    if AVX2 && n >= 32 {
        // SAFETY: AVX2 is true only inside `packed_rows_avx2`, which runs
        // only on a CPU with AVX2.
        return unsafe { shift_pair_avx2(&mut o[..n], &s[at..at + n], &s[at + 1..at + 1 + n], sh, msb) };
    }
    shift_pair_words(&mut o[..n], s, at, sh, msb)
}

/// [`shift_pair`] with AVX-512 BW, for 64 bytes or more, 64 per step:
/// [`shift_pair_avx2`]'s 16-bit-lane shifts on twice the width, the two
/// halves masked and joined in one ternary-logic instruction.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx512f,avx512bw")]
#[inline]
fn shift_pair_avx512(o: &mut [u8], x: &[u8], y: &[u8], sh: u32, msb: bool) {
    use core::arch::x86_64::*;
    let n = o.len().min(x.len()).min(y.len());
    if n < 64 {
        return;
    }
    let (up, down) = if msb { (sh, 8 - sh) } else { (8 - sh, sh) };
    let (a, b) = if msb { (x, y) } else { (y, x) };
    let (cu, cd) = (_mm_cvtsi32_si128(up as i32), _mm_cvtsi32_si128(down as i32));
    // Bits of each byte that come from its own (shifted-up) byte.
    let mu = _mm512_set1_epi8((0xffu8 << up) as i8);
    let step = |j: usize| {
        // SAFETY: every j passed is at most n − 64, and n is at most the
        // length of o, a and b (as in `shift_pair_avx2`).
        unsafe {
            let va = _mm512_loadu_si512(a.as_ptr().add(j).cast());
            let vb = _mm512_loadu_si512(b.as_ptr().add(j).cast());
            let (hi, lo) = (_mm512_sll_epi16(va, cu), _mm512_srl_epi16(vb, cd));
            // mu ? hi : lo, bit by bit.
            let v = _mm512_ternarylogic_epi32::<0xCA>(mu, hi, lo);
            _mm512_storeu_si512(o.as_mut_ptr().add(j).cast(), v);
        }
    };
    overlapping_steps(n, 64, step);
}

/// [`shift_pair`] with AVX2, for 32 bytes or more, 32 per step. x86 has no
/// byte shifts, so each byte is shifted inside 16-bit lanes and the bits
/// that crossed into its neighbour byte are masked off; a last step ending
/// at the row's end overlaps the one before (writing the same values).
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
#[inline]
fn shift_pair_avx2(o: &mut [u8], x: &[u8], y: &[u8], sh: u32, msb: bool) {
    use core::arch::x86_64::*;
    let n = o.len().min(x.len()).min(y.len());
    if n < 32 {
        return;
    }
    let (up, down) = if msb { (sh, 8 - sh) } else { (8 - sh, sh) };
    // `a` supplies the bits shifted up in each byte, `b` those shifted
    // down: x and y for MSB-first, y and x for LSB-first.
    let (a, b) = if msb { (x, y) } else { (y, x) };
    let (cu, cd) = (_mm_cvtsi32_si128(up as i32), _mm_cvtsi32_si128(down as i32));
    let mu = _mm256_set1_epi8((0xffu8 << up) as i8);
    let md = _mm256_set1_epi8((0xffu8 >> down) as i8);
    let step = |j: usize| {
        // SAFETY: every j passed is at most n − 32, and n is at most the
        // length of o, a and b; o is the destination row, which the
        // packed strategy only runs on when it does not overlap the source.
        unsafe {
            let va = _mm256_loadu_si256(a.as_ptr().add(j) as *const __m256i);
            let vb = _mm256_loadu_si256(b.as_ptr().add(j) as *const __m256i);
            let hi = _mm256_and_si256(_mm256_sll_epi16(va, cu), mu);
            let lo = _mm256_and_si256(_mm256_srl_epi16(vb, cd), md);
            _mm256_storeu_si256(o.as_mut_ptr().add(j) as *mut __m256i, _mm256_or_si256(hi, lo));
        }
    };
    overlapping_steps(n, 32, step);
}

/// `step(j)` over `0..n` (at least `width`) in steps of `width`, the last
/// ending at `n` and overlapping the one before (writing the same values).
#[cfg(rasterops_x86)]
#[inline(always)]
fn overlapping_steps(n: usize, width: usize, mut step: impl FnMut(usize)) {
    let mut j = 0;
    while j + width <= n {
        step(j);
        j += width;
    }
    if j < n {
        step(n - width);
    }
}

/// [`shift_pair`] without SIMD: eight bytes per step as one 64-bit word
/// (big-endian for MSB-first rows, so that the stream runs from the
/// word's top bit) with the next byte's bits shifted in; a last step
/// ending at the row's end overlaps the one before. Under 8 bytes, one
/// step into a scratch word when `s` has the 9 bytes it reads, else a
/// byte at a time. `o.len()` must not exceed `s.len() − at − 1`.
#[inline(always)]
fn shift_pair_words(o: &mut [u8], s: &[u8], at: usize, sh: u32, msb: bool) {
    let n = o.len();
    let word = |j: usize| -> [u8; 8] {
        let mut a = [0u8; 8];
        a.copy_from_slice(&s[at + j..at + j + 8]);
        let next = s[at + j + 8] as u64;
        if msb {
            ((u64::from_be_bytes(a) << sh) | (next >> (8 - sh))).to_be_bytes()
        } else {
            ((u64::from_le_bytes(a) >> sh) | (next << (64 - sh))).to_le_bytes()
        }
    };
    if n < 8 {
        if s.len() >= at + 9 {
            o.copy_from_slice(&word(0)[..n]);
            return;
        }
        for (j, o) in o.iter_mut().enumerate() {
            let (x, y) = (s[at + j], s[at + j + 1]);
            *o = if msb {
                (x << sh) | (y >> (8 - sh))
            } else {
                (x >> sh) | (y << (8 - sh))
            };
        }
        return;
    }
    let mut j = 0;
    while j + 8 <= n {
        o[j..j + 8].copy_from_slice(&word(j));
        j += 8;
    }
    if j < n {
        o[n - 8..].copy_from_slice(&word(n - 8));
    }
}

/// A two-operand blit over bytes that source and destination share,
/// walked in address order (forward: rows top to bottom, left to right;
/// else the reverse), everything read from memory as the walk has left
/// it: blitter hardware's order (`Walk`). A byte at a time, or with a
/// colour key a pixel at a time (its result compared before it is
/// written).
#[allow(clippy::too_many_arguments)]
pub(super) fn walked_rows(
    dst: &PlaneMut,
    rect: Rect,
    src: &Plane,
    sx: u32,
    sy: u32,
    rop: Rop,
    mask: u32,
    key: Option<super::ColorKey>,
    forward: bool,
) {
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, _) = src.rows(sx, sy, rect.w, rect.h);
    let fmt = dst.format;
    let bpp = fmt.bytes_per_pixel().unwrap_or(1);
    // The plane mask's bytes in the format's byte order.
    let mut m = [0u8; 4];
    fmt.store_exact(mask & fmt.value_mask(), &mut m);
    // A step is a byte, or with a key a pixel.
    let step = if key.is_some() { bpp } else { 1 };
    let (h, n) = (rect.h as usize, nb / step);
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

/// A copy between 32-bit formats that only moves bytes: destination byte
/// `k` of each pixel is source byte `t[k]`, or 0xFF where `t[k]` is 4.
pub(super) fn permuted_rows(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, t: [u8; 4]) {
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, _) = src.rows(sx, sy, rect.w, rect.h);
    // Per destination byte: the shift that brings its source byte down, a
    // mask that keeps it (0 for a constant byte), and the constants.
    let shift: [u32; 4] = core::array::from_fn(|k| 8 * (t[k] as u32 & 3));
    let keep: [u32; 4] = core::array::from_fn(|k| if t[k] < 4 { 0xff } else { 0 });
    let ones = (0..4).fold(0u32, |c, k| if t[k] < 4 { c } else { c | 0xff << (8 * k) });
    for r in 0..rect.h as usize {
        // SAFETY: as in `same_format_rows`: both rows lie inside their
        // planes, and the plan takes this path only when the planes do not
        // share bytes (or reads a snapshot), so the slices do not alias.
        let (d, s) = unsafe {
            (
                core::slice::from_raw_parts_mut(dst.ptr.add(d0 + r * dst.stride), nb),
                core::slice::from_raw_parts(src.ptr.add(s0 + r * src.stride), nb),
            )
        };
        permute_row(d, s, shift, keep, ones);
    }
}

fn permute_row(d: &mut [u8], s: &[u8], shift: [u32; 4], keep: [u32; 4], ones: u32) {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        // SAFETY: the CPU has just been found to have AVX2.
        return unsafe { permute_row_avx2(d, s, shift, keep, ones) };
    }
    permute_row_any(d, s, shift, keep, ones)
}

/// The same loop compiled for AVX2 (8 pixels a step).
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn permute_row_avx2(d: &mut [u8], s: &[u8], shift: [u32; 4], keep: [u32; 4], ones: u32) {
    permute_row_any(d, s, shift, keep, ones)
}

#[inline(always)]
fn permute_row_any(d: &mut [u8], s: &[u8], shift: [u32; 4], keep: [u32; 4], ones: u32) {
    for (d, s) in d.chunks_exact_mut(4).zip(s.chunks_exact(4)) {
        let v = u32::from_le_bytes([s[0], s[1], s[2], s[3]]);
        let mut o = ones;
        for k in 0..4 {
            o |= ((v >> shift[k]) & keep[k]) << (8 * k);
        }
        d.copy_from_slice(&o.to_le_bytes());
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

/// Mono expansion in copy mode, full plane mask, whole-byte destination.
pub(super) fn mono_direct(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, fg: u32, bg: Option<u32>) {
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
    let (_, phase, snb) = src.span(sx, sy, rect.w);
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
static REVERSED: [u8; 256] = {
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

/// One line of 8-pixel glyphs of a batch ([`super::expand_mono_many`]):
/// rows outermost, so that the line's screen rows are written one after
/// another (a glyph at a time, each of its rows lands in its own cache
/// line, and rows 4 KiB apart share an L1 set), 32 bpp, byte-aligned
/// sources.
/// Glyphs per [`GlyphLine`]: a longer line is written in pieces.
const LINE: usize = 16;

pub(super) struct GlyphLine {
    /// `(destination, source)` of each glyph's first row, in drawing
    /// order, all with the same top row and height; both planes' first and
    /// last rows were bounds-checked for each, and the planes do not share
    /// memory. Only the first `n` are in use.
    glyphs: [(*mut u8, *const u8); LINE],
    n: usize,
    /// The line's glyph height and top row.
    h: usize,
    y: i32,
    dst_stride: usize,
    src_stride: usize,
    fg32: u32,
    /// `None`: transparent.
    bg32: Option<u32>,
    msb: bool,
    /// Opaque batches of many glyphs: each source byte's eight pixels,
    /// built once per call (8 KiB), so that a row is one load and one
    /// store.
    table: Option<Box<[[u32; 8]; 256]>>,
    /// The widest vector instructions its writes use.
    isa: Isa,
}

impl GlyphLine {
    /// An empty line for a batch of `count` glyphs of 32-bit pixels `fg`
    /// and `bg` (native byte order), from an MSB-first font if `msb`.
    pub fn new(
        dst_stride: usize,
        src_stride: usize,
        fg: [u8; 4],
        bg: Option<[u8; 4]>,
        msb: bool,
        count: usize,
    ) -> Self {
        Self::new_on(crate::cpu::level(), dst_stride, src_stride, (fg, bg), msb, count)
    }

    /// [`GlyphLine::new`] for writes with vector instructions up to `isa`
    /// (and up to what the CPU has).
    fn new_on(
        isa: Isa,
        dst_stride: usize,
        src_stride: usize,
        (fg, bg): ([u8; 4], Option<[u8; 4]>),
        msb: bool,
        count: usize,
    ) -> Self {
        let (fg32, bg32) = (u32::from_ne_bytes(fg), bg.map(u32::from_ne_bytes));
        // With AVX-512 the byte is the lane mask itself: no table.
        let isa = isa.min(crate::cpu::level());
        let wide = isa == Isa::Avx512;
        let table = bg32.filter(|_| count >= 64 && !wide).map(|b| {
            let mut t = Box::new([[0u32; 8]; 256]);
            for (row, m) in t.iter_mut().zip(BYTE_MASKS.iter()) {
                *row = core::array::from_fn(|k| (fg32 & m[k]) | (b & !m[k]));
            }
            t
        });
        GlyphLine {
            glyphs: [(core::ptr::null_mut(), core::ptr::null()); LINE],
            n: 0,
            h: 0,
            y: 0,
            dst_stride,
            src_stride,
            fg32,
            bg32,
            msb,
            table,
            isa,
        }
    }

    /// Adds a glyph of height `h` whose top row is `y`, its first
    /// destination and source bytes at `dst` and `src` (see `glyphs`),
    /// writing the line first if the glyph does not continue it.
    ///
    /// # Safety
    /// `dst` must hold 32 bytes in each of `h` rows `dst_stride` apart, and
    /// `src` one byte in each of `h` rows `src_stride` apart, in planes
    /// that do not share memory.
    pub unsafe fn push(&mut self, dst: *mut u8, src: *const u8, h: usize, y: i32) {
        if self.n == LINE || self.n > 0 && (h != self.h || y != self.y) {
            self.flush();
        }
        self.glyphs[self.n] = (dst, src);
        (self.n, self.h, self.y) = (self.n + 1, h, y);
    }

    /// Writes the line and empties it.
    pub fn flush(&mut self) {
        if self.n == 0 {
            return;
        }
        let isa = self.isa;
        #[cfg(rasterops_x86)]
        match isa {
            // SAFETY: the CPU has AVX-512 F and VL.
            Isa::Avx512 => unsafe { self.write_avx512() },
            // SAFETY: the CPU has AVX2.
            Isa::Avx2 => unsafe { self.write_avx2() },
            Isa::Baseline => self.write::<false>(),
        }
        #[cfg(not(rasterops_x86))]
        {
            let _ = isa;
            self.write::<false>();
        }
        self.n = 0;
    }

    #[cfg(rasterops_x86)]
    #[target_feature(enable = "avx2")]
    fn write_avx2(&self) {
        self.write::<false>()
    }

    #[cfg(rasterops_x86)]
    #[target_feature(enable = "avx512f,avx512vl")]
    fn write_avx512(&self) {
        self.write::<true>()
    }

    /// `WIDE`: AVX-512 lane masks, only from [`GlyphLine::write_avx512`].
    #[inline(always)]
    fn write<const WIDE: bool>(&self) {
        let g = GlyphRows {
            h: self.h,
            dst_stride: self.dst_stride,
            src_stride: self.src_stride,
            fg32: self.fg32,
            bg32: self.bg32.unwrap_or(0),
            table: self.table.as_deref(),
        };
        let (opaque, msb) = (self.bg32.is_some(), self.msb);
        // SAFETY: every glyph of the line was checked as `push` requires.
        // A line of one glyph gets a loop without the inner loop.
        unsafe {
            match self.n {
                1 => g.dispatch::<WIDE>(&self.glyphs[..1], opaque, msb),
                n => g.dispatch::<WIDE>(&self.glyphs[..n], opaque, msb),
            }
        }
    }
}

/// One 8-pixel-wide glyph of `h` rows onto 32 bpp pixels: a line of one,
/// without the line's bookkeeping, for a single [`super::expand_mono`].
///
/// # Safety
/// As for [`GlyphLine::push`].
pub(super) unsafe fn glyph8(
    dst: (*mut u8, usize),
    src: (*const u8, usize),
    h: usize,
    fg32: u32,
    bg32: Option<u32>,
    msb: bool,
) {
    // SAFETY: the caller's contract, passed on.
    unsafe { glyph8_on(crate::cpu::level(), dst, src, h, (fg32, bg32), msb) }
}

/// [`glyph8`] with vector instructions up to `isa` (and up to what the CPU
/// has).
///
/// # Safety
/// As for [`glyph8`].
unsafe fn glyph8_on(
    isa: Isa,
    dst: (*mut u8, usize),
    src: (*const u8, usize),
    h: usize,
    (fg32, bg32): (u32, Option<u32>),
    msb: bool,
) {
    let isa = isa.min(crate::cpu::level());
    let g = GlyphRows {
        h,
        dst_stride: dst.1,
        src_stride: src.1,
        fg32,
        bg32: bg32.unwrap_or(0),
        table: None,
    };
    let one = [(dst.0, src.0)];
    // Text is drawn left to right, a glyph at a time: each of its rows
    // lands in its own cache line, which no hardware prefetcher follows.
    // Ask for the lines of the glyph after next (the next 64 bytes of each
    // row) now, so they are in L1 when it comes (1.6x at a 4000-byte
    // stride; at a 4 KiB stride the rows share an L1 set and it does not
    // help).
    #[cfg(rasterops_sse2)]
    for r in 0..h {
        let ahead = dst.0.wrapping_add(r * dst.1 + 64) as *const i8;
        // SAFETY: a prefetch is a hint that never faults, whatever the
        // address; `wrapping_add` forms it without pointer arithmetic
        // past the plane.
        unsafe { core::arch::x86_64::_mm_prefetch(ahead, core::arch::x86_64::_MM_HINT_T0) };
    }
    #[cfg(rasterops_x86)]
    if isa == Isa::Avx512 {
        #[target_feature(enable = "avx512f,avx512vl")]
        unsafe fn avx512(g: &GlyphRows, one: &[(*mut u8, *const u8)], opaque: bool, msb: bool) {
            // SAFETY: the caller's contract, passed on; AVX-512 F and VL
            // are enabled here.
            unsafe { g.dispatch::<true>(one, opaque, msb) }
        }
        // SAFETY: the CPU has AVX-512 F and VL; the glyph is as the
        // caller promised.
        unsafe { avx512(&g, &one, bg32.is_some(), msb) };
        return;
    }
    #[cfg(rasterops_x86)]
    if isa >= Isa::Avx2 {
        #[target_feature(enable = "avx2")]
        unsafe fn avx2(g: &GlyphRows, one: &[(*mut u8, *const u8)], opaque: bool, msb: bool) {
            // SAFETY: the caller's contract, passed on.
            unsafe { g.dispatch::<false>(one, opaque, msb) }
        }
        // SAFETY: `isa` is at most what the CPU has: AVX2 at least; the glyph is
        // as the caller promised.
        unsafe { avx2(&g, &one, bg32.is_some(), msb) };
        return;
    }
    let _ = isa; // Without the vector twins, only the baseline is left.
                 // SAFETY: the caller's contract, passed on.
    unsafe { g.dispatch::<false>(&one, bg32.is_some(), msb) }
}

/// The row loop of 8-pixel glyphs onto 32 bpp, shared by a line of a batch
/// and a single glyph.
struct GlyphRows<'a> {
    h: usize,
    dst_stride: usize,
    src_stride: usize,
    fg32: u32,
    bg32: u32,
    /// Each source byte's eight opaque pixels (see [`GlyphLine::table`]).
    table: Option<&'a [[u32; 8]; 256]>,
}

impl GlyphRows<'_> {
    /// # Safety
    /// Each glyph as [`GlyphLine::push`] requires, for `self.h` rows.
    #[inline(always)]
    unsafe fn dispatch<const WIDE: bool>(&self, glyphs: &[(*mut u8, *const u8)], opaque: bool, msb: bool) {
        // SAFETY: the caller's contract, passed on.
        unsafe {
            match (opaque, msb) {
                (true, true) => self.write::<true, true, WIDE>(glyphs),
                (true, false) => self.write::<true, false, WIDE>(glyphs),
                (false, true) => self.write::<false, true, WIDE>(glyphs),
                (false, false) => self.write::<false, false, WIDE>(glyphs),
            }
        }
    }

    /// One row of eight pixels at `out` from source byte `b`. `WIDE`: with
    /// AVX-512 lane masks (the byte is the blend's or the store's mask),
    /// only inside a function compiled for AVX-512 F and VL.
    ///
    /// # Safety
    /// `out` holds eight pixels; `WIDE` only where the CPU has AVX-512.
    #[inline(always)]
    unsafe fn put<const OPAQUE: bool, const MSB: bool, const WIDE: bool>(&self, out: *mut [u32; 8], b: u8) {
        #[cfg(rasterops_x86)]
        if WIDE {
            use core::arch::x86_64::*;
            let k = if MSB { REVERSED[b as usize] } else { b };
            let fg = _mm256_set1_epi32(self.fg32 as i32);
            // SAFETY: the caller's contract.
            unsafe {
                if OPAQUE {
                    let bg = _mm256_set1_epi32(self.bg32 as i32);
                    _mm256_storeu_si256(out.cast(), _mm256_mask_blend_epi32(k, bg, fg));
                } else {
                    _mm256_mask_storeu_epi32(out.cast(), k, fg);
                }
            }
            return;
        }
        let b = if MSB { b } else { b.reverse_bits() } as usize;
        // SAFETY: the caller's contract.
        unsafe {
            let px = match self.table {
                Some(t) if OPAQUE => t[b],
                _ => select8::<OPAQUE>(&BYTE_MASKS[b], self.fg32, self.bg32, || out.read_unaligned()),
            };
            out.write_unaligned(px);
        }
    }

    /// # Safety
    /// Each glyph as [`GlyphLine::push`] requires, for `self.h` rows.
    #[inline(always)]
    unsafe fn write<const OPAQUE: bool, const MSB: bool, const WIDE: bool>(&self, glyphs: &[(*mut u8, *const u8)]) {
        // A single glyph in the second half of its 64-byte lines writes
        // its rows bottom up: the lines the glyph before it (the first
        // half) wrote last are then still in L1 when their turn comes,
        // even where all the rows share one L1 set (a 4 KiB stride).
        if let [(d, s)] = *glyphs {
            let rev = (d as usize) & 32 != 0;
            // Walked by pointer, one way or the other: no per-row index
            // arithmetic for a glyph's 16 rows.
            let last = self.h.saturating_sub(1);
            let (mut d, mut s, ds, ss) = if rev {
                (
                    d.wrapping_add(last * self.dst_stride),
                    s.wrapping_add(last * self.src_stride),
                    -(self.dst_stride as isize),
                    -(self.src_stride as isize),
                )
            } else {
                (d, s, self.dst_stride as isize, self.src_stride as isize)
            };
            for _ in 0..self.h {
                // SAFETY: as below: every row visited lies between the
                // glyph's checked first and last rows (the pointers step
                // past them only after the last row, without a read).
                unsafe { self.put::<OPAQUE, MSB, WIDE>(d.cast(), *s) };
                d = d.wrapping_offset(ds);
                s = s.wrapping_offset(ss);
            }
            return;
        }
        for r in 0..self.h {
            for &(d, s) in glyphs {
                // SAFETY: row r of 8 pixels of 4 bytes from `d`, and one
                // source byte at `s`, lie between the glyph's checked
                // first and last rows.
                unsafe {
                    self.put::<OPAQUE, MSB, WIDE>(d.add(r * self.dst_stride).cast(), *s.add(r * self.src_stride))
                };
            }
        }
    }
}

/// The rows of one mono expansion, as raw parts checked by the caller.
struct MonoRows {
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
fn select8<const OPAQUE: bool>(m: &[u32; 8], fg32: u32, bg32: u32, old: impl FnOnce() -> [u32; 8]) -> [u32; 8] {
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
static BYTE_MASKS: [[u32; 8]; 256] = {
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
                self.groups::<N, OPAQUE, MSB>(head, s, &table, fg32, bg32, fg, bg);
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

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn groups<const N: usize, const OPAQUE: bool, const MSB: bool>(
        &self,
        head: &mut [u8],
        s: &[u8],
        table: &[[u32; 8]],
        fg32: u32,
        bg32: u32,
        fg: [u8; N],
        bg: [u8; N],
    ) {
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
    use alloc::vec;
    use alloc::vec::Vec;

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

    /// The byte-stream shifters of packed rows (words, AVX2, AVX-512 as
    /// far as the CPU has them) against the byte-by-byte definition.
    #[test]
    fn shifters_are_the_byte_by_byte_shift() {
        let mut next = crate::test_rng::xorshift(0x6a09_e667_f3bc_c909u64);
        for _ in 0..2000 {
            let n = 8 + (next() % 300) as usize;
            let at = (next() % 3) as usize;
            let s: Vec<u8> = (0..n + at + 1).map(|_| next() as u8).collect();
            let (sh, msb) = (1 + (next() % 7) as u32, next().is_multiple_of(2));
            let want: Vec<u8> = (0..n)
                .map(|j| {
                    let (x, y) = (s[at + j], s[at + j + 1]);
                    if msb {
                        (x << sh) | (y >> (8 - sh))
                    } else {
                        (x >> sh) | (y << (8 - sh))
                    }
                })
                .collect();
            let mut words = vec![0u8; n];
            shift_pair_words(&mut words, &s, at, sh, msb);
            assert_eq!(words, want, "words n {n} sh {sh} msb {msb}");
            #[cfg(rasterops_x86)]
            {
                let (x, y) = (&s[at..at + n], &s[at + 1..at + 1 + n]);
                if n >= 32 && crate::cpu::avx2() {
                    let mut o = vec![0u8; n];
                    // SAFETY: AVX2 was just detected.
                    unsafe { shift_pair_avx2(&mut o, x, y, sh, msb) };
                    assert_eq!(o, want, "avx2 n {n} sh {sh} msb {msb}");
                }
                if n >= 64 && crate::cpu::avx512() {
                    let mut o = vec![0u8; n];
                    // SAFETY: AVX-512 BW was just detected.
                    unsafe { shift_pair_avx512(&mut o, x, y, sh, msb) };
                    assert_eq!(o, want, "avx512 n {n} sh {sh} msb {msb}");
                }
            }
        }
    }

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
                    if medium_rows(isa, &dst, d0, &src, s0, (nb, rows as usize), d0 > s0) {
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

    /// `start` with the 8-wide glyphs `(x, character)` of `font` drawn
    /// over `h` rows from row `y`, a pixel at a time: a set bit is `fg`,
    /// a clear one `bg` (or left alone without one).
    fn glyphs_per_pixel(
        font: &Surface<Vec<u8>>,
        start: &Surface<Vec<u8>>,
        glyphs: &[(u32, u32)],
        (h, y): (usize, usize),
        (fg, bg): (u32, Option<u32>),
    ) -> Surface<Vec<u8>> {
        let mut want = start.clone();
        for &(x, c) in glyphs {
            for r in 0..h as u32 {
                for i in 0..8 {
                    let v = if font.pixel(c * 8 + i, r) == Some(1) {
                        Some(fg)
                    } else {
                        bg
                    };
                    if let Some(v) = v {
                        let row = want.row_mut(y as u32 + r).unwrap();
                        crate::packed::set(Format::Xrgb8888, row, 0, (x + i) as usize, v);
                    }
                }
            }
        }
        want
    }

    /// The glyph writers (one glyph, and a line of a batch, with and
    /// without the opaque table) at every vector width the CPU has,
    /// against the per-pixel rule.
    #[test]
    fn glyph_twins_are_the_per_pixel_rule() {
        let mut next = crate::test_rng::xorshift(0x1405_7b7e_f767_814fu64);
        let mut checked = 0;
        for case in 0..400 {
            let sfmt = if next().is_multiple_of(2) {
                Format::Index1Msb
            } else {
                Format::Index1Lsb
            };
            let mut font = Surface::new(8 * 32, 16, sfmt).unwrap();
            font.bytes_mut().iter_mut().for_each(|b| *b = next() as u8);
            let mut start = Surface::new(8 * 24 + 5, 20, Format::Xrgb8888).unwrap();
            start.bytes_mut().iter_mut().for_each(|b| *b = next() as u8);
            let (fg, bg) = (next() as u32, (next().is_multiple_of(2)).then(|| next() as u32));
            let (h, y) = (1 + (next() % 16) as usize, (next() % 4) as usize);
            // Glyph k in column slot k (no two overlap), character c_k.
            let n = 1 + (next() % 24) as usize;
            let glyphs: Vec<(u32, u32)> = (0..n)
                .map(|k| (k as u32 * 8 + (next() % 6) as u32, (next() % 32) as u32))
                .collect();
            let glyphs: Vec<(u32, u32)> = glyphs
                .iter()
                .enumerate()
                .filter(|(k, g)| *k + 1 == n || g.0 + 8 <= glyphs[k + 1].0)
                .map(|(_, g)| *g)
                .collect();
            let want = glyphs_per_pixel(&font, &start, &glyphs, (h, y), (fg, bg));
            let (ds, ss) = (start.stride(), font.stride());
            for isa in [Isa::Baseline, Isa::Avx2, Isa::Avx512] {
                if isa > crate::cpu::level() {
                    continue;
                }
                let at =
                    |s: &mut Surface<Vec<u8>>, x: u32| s.bytes_mut().as_mut_ptr().wrapping_add(y * ds + x as usize * 4);
                let glyph_src = |c: u32| font.bytes().as_ptr().wrapping_add(c as usize);
                let mut single = start.clone();
                for &(x, c) in &glyphs {
                    // SAFETY: each glyph's rows lie inside both surfaces.
                    unsafe {
                        glyph8_on(
                            isa,
                            (at(&mut single, x), ds),
                            (glyph_src(c), ss),
                            h,
                            (fg, bg),
                            sfmt.msb_first(),
                        )
                    };
                }
                assert!(
                    single.bytes() == want.bytes(),
                    "case {case}: glyph8 {isa:?} {sfmt:?} h {h} bg {bg:?}"
                );
                let mut lined = start.clone();
                let count = if case % 2 == 0 { 64 } else { 1 };
                let mut line = GlyphLine::new_on(
                    isa,
                    ds,
                    ss,
                    (fg.to_ne_bytes(), bg.map(u32::to_ne_bytes)),
                    sfmt.msb_first(),
                    count,
                );
                for &(x, c) in &glyphs {
                    // SAFETY: as above; the two surfaces share no memory.
                    unsafe { line.push(at(&mut lined, x), glyph_src(c), h, y as i32) };
                }
                line.flush();
                assert!(
                    lined.bytes() == want.bytes(),
                    "case {case}: line {isa:?} {sfmt:?} h {h} bg {bg:?}"
                );
                checked += 1;
            }
        }
        assert!(checked >= 400, "{checked}");
    }
}
