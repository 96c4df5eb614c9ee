//! Packed rows of more than 16 bytes (1, 2 and 4 bpp at any bit offset)
//! in vector chunks. With AVX-512 BW lane masks: each row is walked in
//! 64-byte chunks, each
//! chunk one shift of the source pair, one ternary-logic instruction (the
//! mode and the edge mask together) and one store. The byte-stream loop
//! of [`super::shifter::packed_rows`] spends a 128-byte row's time on its two
//! edge bytes and a call per chunk; here the edges are lanes of the first
//! and last chunk.
//!
//! A row's chunks stay inside the row's own bytes (the last one ends at
//! the row's end, overlapping the one before it), so no load ever
//! overlaps an earlier store of another row. The last chunk's old bytes
//! are read before its neighbour is stored, so the lanes they share are
//! computed from the same old bytes and stored twice with one value.
//!
//! With AVX2 only (most AMD CPUs, many Intel ones), rows of more than 32
//! bytes take the same walk in 32-byte chunks: the mode and the edge
//! masks as bitwise operations, and a source window that would leave the
//! plane's buffer (the first row's first chunk, the last row's last) read
//! through a copy of its bytes. Both are tested against a pixel-by-pixel
//! reference below, and the whole path against the general loop
//! (tests/suite/blit_reference.rs).

use crate::plane::{Plane, PlaneMut};
use crate::{Rect, Rop};

/// [`super::shifter::packed_rows`] for rows of more than
/// [`super::narrow::MAX_BYTES`] bytes on a CPU with AVX-512 BW; false,
/// having done nothing, elsewhere. Source and destination must not share
/// bytes (the packed strategy's condition).
pub(super) fn packed_rows(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) -> bool {
    if crate::cpu::avx512() {
        let rows = Rows::new(dst, rect, src, sx, sy);
        // A row of one chunk is stored with a lane mask over 64 bytes; the
        // next row's load would wait for that store if it reached into
        // its bytes.
        if rows.nb <= 64 && dst.stride < 64 {
            return false;
        }
        // SAFETY: the CPU has just been found to have AVX-512 BW.
        unsafe { avx512::run(&rows, rop) };
        return true;
    }
    if crate::cpu::avx2() {
        let rows = Rows::new(dst, rect, src, sx, sy);
        // Rows of one 32-byte chunk or less keep the byte loop: AVX2 has
        // no byte-masked store.
        if rows.nb <= 32 {
            return false;
        }
        // SAFETY: the CPU has just been found to have AVX2.
        unsafe { avx2::run(&rows, rop) };
        return true;
    }
    false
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
    /// Destination byte j takes source bytes k0 + j and k0 + j + 1 (k0 is
    /// −1 or 0), shifted by `sh` bits.
    k0: isize,
    sh: u32,
    /// The bits of the first and last destination bytes that are written.
    first_m: u8,
    last_m: u8,
}

impl<'a> Rows<'a> {
    fn new(dst: &'a PlaneMut, rect: Rect, src: &'a Plane, sx: u32, sy: u32) -> Self {
        let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
        let (s0, snb) = src.rows(sx, sy, rect.w, rect.h);
        let crate::plane::RowSpan { phase: dphase, .. } = dst.span(rect.x as u32, rect.y as u32, rect.w);
        let crate::plane::RowSpan { phase: sphase, .. } = src.span(sx, sy, rect.w);
        let msb = dst.format.msb_first();
        let bits = rect.w as usize * dst.format.bits_per_pixel() as usize;
        let (first_m, last_m) = crate::packed::edge_masks(msb, dphase, bits, nb);
        let (k0, sh) = crate::packed::source_offset(sphase, dphase);
        Rows {
            dst,
            src,
            d0,
            s0,
            nb,
            snb,
            h: rect.h as usize,
            msb,
            k0,
            sh,
            first_m,
            last_m,
        }
    }
}

/// The lanes `i` of a 64-byte window starting at byte `start` of a span
/// of `len` bytes for which `start + i` lies in the span.
fn lanes(start: isize, len: usize) -> u64 {
    let ones = |k: isize| match k {
        ..=0 => 0,
        64.. => u64::MAX,
        k => (1u64 << k) - 1,
    };
    ones(len as isize - start) & !ones(-start)
}

/// The per-call constants of the chunk walk, as scalars (the vector loop
/// loads them).
struct Plan {
    /// Chunks a row, and where the last one starts (nb − 64, or 0).
    chunks: usize,
    last: usize,
    /// The shift as in `shift_pair_avx512`: `a` (at source byte offset
    /// `ax` from k0 + j) gives each byte the bits shifted up by `up` from
    /// itself, `b` (at `bx`) those shifted down by `down` from its
    /// neighbour; with sh = 0 the select takes `a` whole.
    up: u32,
    down: u32,
    ax: isize,
    bx: isize,
    /// Source lane masks of the first and last chunk's pair: the bytes
    /// that lie in the source span (the others read as zero).
    first_src: (u64, u64),
    last_src: (u64, u64),
    /// Edge masks: every bit of a chunk but the partial first and last
    /// bytes' (both in the first, for a row of one chunk).
    first_m: [u8; 64],
    last_m: [u8; 64],
    /// A row of one chunk: its lanes.
    row_lanes: u64,
}

impl Rows<'_> {
    /// The source pair's shifts and offsets, `(up, down, ax, bx)` (see
    /// [`Plan`]): for MSB-first bytes `a` is the byte itself, shifted up by
    /// `sh`; for LSB-first ones the byte after it.
    fn shifts<const MSB: bool>(&self) -> (u32, u32, isize, isize) {
        if MSB {
            (self.sh, 8 - self.sh, 0, 1)
        } else {
            (8 - self.sh, self.sh, 1, 0)
        }
    }

    fn plan<const MSB: bool>(&self) -> Plan {
        let (nb, snb, k0) = (self.nb, self.snb, self.k0);
        let (chunks, last) = (nb.div_ceil(64), nb.saturating_sub(64));
        let (up, down, ax, bx) = self.shifts::<MSB>();
        let src_lanes = |off: usize| (lanes(k0 + ax + off as isize, snb), lanes(k0 + bx + off as isize, snb));
        let mut first_m = [0xffu8; 64];
        first_m[0] = self.first_m;
        if chunks == 1 {
            first_m[nb - 1] &= self.last_m;
        }
        let mut last_m = [0xffu8; 64];
        last_m[nb - 1 - last] = self.last_m;
        Plan {
            chunks,
            last,
            up,
            down,
            ax,
            bx,
            first_src: src_lanes(0),
            last_src: src_lanes(last),
            first_m,
            last_m,
            row_lanes: lanes(0, nb),
        }
    }
}

mod avx512 {
    use super::{Plan, Rows};
    use crate::Rop;
    use core::arch::x86_64::*;

    /// # Safety
    /// The CPU must have AVX-512 BW.
    #[target_feature(enable = "avx512f,avx512bw")]
    pub(super) unsafe fn run(rows: &Rows, rop: Rop) {
        use super::super::narrow::table;
        by_mode!(
            rop,
            rows.msb,
            rows.avx512,
            table,
            unreachable!("a mode code is below 16")
        )
    }

    /// A local 64-byte array as a vector.
    #[target_feature(enable = "avx512f,avx512bw")]
    fn load64(bytes: &[u8; 64]) -> __m512i {
        // SAFETY: a 64-byte read of a 64-byte array.
        unsafe { _mm512_loadu_si512(bytes.as_ptr().cast()) }
    }

    impl Rows<'_> {
        #[target_feature(enable = "avx512f,avx512bw")]
        fn avx512<const TABLE: i32, const MSB: bool>(&self) {
            let Rows {
                dst, src, d0, s0, k0, ..
            } = *self;
            // Modes that ignore the destination (clear, copy, inverted
            // copy, set) need no load of it in the middle of a row.
            let reads_dst = (TABLE >> 1 & 1) != (TABLE >> 3 & 1) || (TABLE >> 5 & 1) != (TABLE >> 7 & 1);
            let Plan {
                chunks,
                last,
                up,
                down,
                ax,
                bx,
                first_src,
                last_src,
                first_m,
                last_m,
                row_lanes,
            } = self.plan::<MSB>();
            let (cu, cd) = (_mm_cvtsi32_si128(up as i32), _mm_cvtsi32_si128(down as i32));
            let mu = _mm512_set1_epi8((0xffu16 << up) as u8 as i8);
            let (first_mask, last_mask) = (load64(&first_m), load64(&last_m));
            let ones = _mm512_set1_epi8(-1);
            for r in 0..self.h {
                // Row r's first source and destination bytes (rows 0 and
                // h − 1 of both planes were bounds-checked; `wrapping_add`
                // keeps the source pointer's edge lanes, which may lie one
                // byte outside the span, out of pointer arithmetic rules).
                let s = src.ptr.wrapping_add(s0 + r * src.stride);
                let d = dst.ptr.wrapping_add(d0 + r * dst.stride);
                // The shifted source of the chunk at `off`, its pair's
                // lanes masked by `(ka, kb)`.
                let shifted = |off: usize, (ka, kb): (u64, u64)| {
                    let at = s.wrapping_offset(k0 + off as isize);
                    // SAFETY: the masked loads read only lanes whose bytes
                    // lie in the source row's span (masked lanes are
                    // neither read nor can fault).
                    unsafe {
                        let a = _mm512_maskz_loadu_epi8(ka, at.wrapping_add(ax as usize).cast());
                        let b = _mm512_maskz_loadu_epi8(kb, at.wrapping_add(bx as usize).cast());
                        _mm512_ternarylogic_epi32::<0xCA>(mu, _mm512_sll_epi16(a, cu), _mm512_srl_epi16(b, cd))
                    }
                };
                // SAFETY: every store and unmasked load below lies in the
                // destination row's nb bytes: a chunk at `off` < nb − 64
                // or, for the last, at nb − 64 (rows of more than 64
                // bytes); a row of one chunk is masked to its nb lanes.
                // The source is read as `shifted` says; the middle chunks'
                // pairs lie inside the span (bytes k0 + j and k0 + j + 1
                // for 1 ≤ j ≤ nb − 2), so all their lanes are on.
                unsafe {
                    if chunks == 1 {
                        let old = _mm512_maskz_loadu_epi8(row_lanes, d.cast());
                        let new = _mm512_ternarylogic_epi32::<TABLE>(shifted(0, first_src), old, first_mask);
                        _mm512_mask_storeu_epi8(d.cast(), row_lanes, new);
                        continue;
                    }
                    let old_last = _mm512_loadu_si512(d.add(last).cast());
                    let old = _mm512_loadu_si512(d.cast());
                    let new = _mm512_ternarylogic_epi32::<TABLE>(shifted(0, first_src), old, first_mask);
                    _mm512_storeu_si512(d.cast(), new);
                    for c in 1..chunks - 1 {
                        let at = d.add(64 * c);
                        let old = if reads_dst { _mm512_loadu_si512(at.cast()) } else { ones };
                        let new = _mm512_ternarylogic_epi32::<TABLE>(shifted(64 * c, (u64::MAX, u64::MAX)), old, ones);
                        _mm512_storeu_si512(at.cast(), new);
                    }
                    // Lanes shared with the chunk before are written again
                    // with the same values: both come from the old bytes.
                    let new = _mm512_ternarylogic_epi32::<TABLE>(shifted(last, last_src), old_last, last_mask);
                    _mm512_storeu_si512(d.add(last).cast(), new);
                }
            }
        }
    }
}

mod avx2 {
    use super::Rows;
    use crate::Rop;
    use core::arch::x86_64::*;

    /// # Safety
    /// The CPU must have AVX2; the rows span more than 32 bytes.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn run(rows: &Rows, rop: Rop) {
        /// The mode's code as it is.
        const fn code(c: u8) -> u8 {
            c
        }
        by_mode!(rop, rows.msb, rows.avx2, code, unreachable!("a mode code is below 16"))
    }

    /// `Rop::apply` of mode `CODE` on 256 bits: the minterms the mode
    /// sets (the others fold away at compile time).
    #[inline(always)]
    unsafe fn apply<const CODE: u8>(s: __m256i, d: __m256i) -> __m256i {
        let ones = _mm256_set1_epi32(-1);
        let (ns, nd) = (_mm256_xor_si256(s, ones), _mm256_xor_si256(d, ones));
        let term = |bit: u8, x: __m256i, y: __m256i| {
            if CODE >> bit & 1 == 1 {
                _mm256_and_si256(x, y)
            } else {
                _mm256_setzero_si256()
            }
        };
        let a = _mm256_or_si256(term(3, ns, nd), term(2, ns, d));
        _mm256_or_si256(a, _mm256_or_si256(term(1, s, nd), term(0, s, d)))
    }

    /// 32 bytes of `ptr`'s buffer (`len` bytes) from offset `at`: one load
    /// where the window lies in the buffer, else a copy of the bytes that
    /// do (zeros for the others). Bytes outside the source row's span feed
    /// only destination bits outside the edge masks, so their values do not
    /// matter; reading them must only stay inside the buffer.
    ///
    /// # Safety
    /// `ptr` points to `len` readable bytes.
    #[inline(always)]
    unsafe fn window(ptr: *const u8, len: usize, at: isize) -> __m256i {
        if at >= 0 && at as usize + 32 <= len {
            // SAFETY: at..at + 32 lies in the buffer (just checked).
            return unsafe { _mm256_loadu_si256(ptr.add(at as usize).cast()) };
        }
        let mut buf = [0u8; 32];
        for (i, b) in buf.iter_mut().enumerate() {
            let k = at + i as isize;
            if k >= 0 && (k as usize) < len {
                // SAFETY: k lies in the buffer.
                *b = unsafe { *ptr.add(k as usize) };
            }
        }
        // SAFETY: a 32-byte read of a local array.
        unsafe { _mm256_loadu_si256(buf.as_ptr().cast()) }
    }

    /// The mode's result where `m` is set, the old bits elsewhere.
    #[inline(always)]
    unsafe fn merge<const CODE: u8>(s: __m256i, old: __m256i, m: __m256i) -> __m256i {
        // SAFETY: the caller's CPU has AVX2 (every caller is an AVX2 function).
        unsafe {
            let new = apply::<CODE>(s, old);
            _mm256_or_si256(_mm256_and_si256(new, m), _mm256_andnot_si256(m, old))
        }
    }

    impl Rows<'_> {
        /// The first and last chunks' masks: the edge masks in their
        /// bytes (the first chunk's byte 0, the last's byte `last_at`),
        /// every bit set elsewhere.
        #[target_feature(enable = "avx2")]
        fn edge_masks256(&self, last_at: usize) -> (__m256i, __m256i) {
            let (mut first_m, mut last_m) = ([0xffu8; 32], [0xffu8; 32]);
            first_m[0] = self.first_m;
            last_m[last_at] = self.last_m;
            // SAFETY: 32-byte reads of local 32-byte arrays.
            unsafe {
                (
                    _mm256_loadu_si256(first_m.as_ptr().cast()),
                    _mm256_loadu_si256(last_m.as_ptr().cast()),
                )
            }
        }

        #[target_feature(enable = "avx2")]
        fn avx2<const CODE: u8, const MSB: bool>(&self) {
            // Modes that ignore the destination (clear, copy, inverted
            // copy, set) need no load of it in the middle of a row.
            let reads_dst = Rop::from_code(CODE).is_none_or(Rop::reads_destination);
            let Rows {
                dst,
                src,
                d0,
                s0,
                nb,
                k0,
                ..
            } = *self;
            let (chunks, last) = (nb.div_ceil(32), nb - 32);
            let (up, down, ax, bx) = self.shifts::<MSB>();
            let (cu, cd) = (_mm_cvtsi32_si128(up as i32), _mm_cvtsi32_si128(down as i32));
            let mu = _mm256_set1_epi8((0xffu16 << up) as u8 as i8);
            let (first_mask, last_mask) = self.edge_masks256(nb - 1 - last);
            let ones = _mm256_set1_epi32(-1);
            for r in 0..self.h {
                // Row r's first source and destination bytes, as offsets
                // into the planes' buffers (rows 0 and h − 1 of both were
                // bounds-checked).
                let sr = s0 + r * src.stride;
                let d = dst.ptr.wrapping_add(d0 + r * dst.stride);
                // Destination bytes off..off + 32 from the source pairs
                // k0 + j (+ ax, + bx): the bits of a shifted up by `up`
                // within each byte, those of b shifted down by `down`.
                let pair = |a: __m256i, b: __m256i| {
                    let (a, b) = (_mm256_sll_epi16(a, cu), _mm256_srl_epi16(b, cd));
                    _mm256_or_si256(_mm256_and_si256(mu, a), _mm256_andnot_si256(mu, b))
                };
                let at = sr as isize + k0;
                // Most rows' windows all lie in the source buffer: plain
                // loads; the first and last row may reach past its ends.
                let inside = at >= 0 && at as usize + last + 33 <= src.len;
                let shifted = |off: usize| {
                    let at = at + off as isize;
                    // SAFETY: with `inside`, at..at + 33 lies in the
                    // buffer for every off ≤ last; `window` reads no byte
                    // outside it.
                    unsafe {
                        if inside {
                            let p = src.ptr.add(at as usize);
                            pair(
                                _mm256_loadu_si256(p.add(ax as usize).cast()),
                                _mm256_loadu_si256(p.add(bx as usize).cast()),
                            )
                        } else {
                            pair(window(src.ptr, src.len, at + ax), window(src.ptr, src.len, at + bx))
                        }
                    }
                };
                // SAFETY: every load and store of d below lies in the
                // destination row's nb bytes: chunks at off ≤ nb − 64
                // and the last at nb − 32 (nb > 32, the caller's).
                unsafe {
                    let old_last = _mm256_loadu_si256(d.add(last).cast());
                    let old = _mm256_loadu_si256(d.cast());
                    _mm256_storeu_si256(d.cast(), merge::<CODE>(shifted(0), old, first_mask));
                    for c in 1..chunks - 1 {
                        let at = d.add(32 * c);
                        let new = if reads_dst {
                            apply::<CODE>(shifted(32 * c), _mm256_loadu_si256(at.cast()))
                        } else {
                            apply::<CODE>(shifted(32 * c), ones)
                        };
                        _mm256_storeu_si256(at.cast(), new);
                    }
                    // Lanes shared with the chunk before are written again
                    // with the same values: both come from the old bytes.
                    _mm256_storeu_si256(d.add(last).cast(), merge::<CODE>(shifted(last), old_last, last_mask));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Format;

    /// `lanes` against its definition, lane by lane.
    #[test]
    fn lanes_are_the_window_bytes_inside_the_span() {
        for start in -70isize..140 {
            for len in 0..140usize {
                let want = (0..64).fold(0u64, |m, i| {
                    let b = start + i as isize;
                    if b >= 0 && (b as usize) < len {
                        m | 1 << i
                    } else {
                        m
                    }
                });
                assert_eq!(lanes(start, len), want, "start {start} len {len}");
            }
        }
    }

    /// The chunked rows (AVX-512 where the CPU has it, and AVX2) against a
    /// pixel-by-pixel copy through the mode, for every phase pair, rows of
    /// 17 to 300 bytes (one chunk, two, and many, ending anywhere in a
    /// chunk; the first row's first and the last row's last source windows
    /// at the buffers' ends), all 16 modes and every packed format.
    #[test]
    fn chunked_rows_are_the_pixel_by_pixel_copy() {
        if !crate::cpu::avx2() {
            return;
        }
        let mut next = crate::test_rng::xorshift(0x94d0_49bb_1331_11ebu64);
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
            for _ in 0..400 {
                let w = (17 * 8 / bpp) + (next() % (2400 / bpp as u64)) as u32;
                let (sx, dx) = ((next() % per_byte as u64) as u32, (next() % per_byte as u64) as u32);
                let h = 1 + (next() % 4) as u32;
                let rop = Rop::from_code((next() % 16) as u8).unwrap();
                // Destination rows at least 64 bytes apart, or tight.
                let sw = sx + w + (next() % 3) as u32;
                let dw = (dx + w + (next() % 3) as u32).max(if next().is_multiple_of(2) { 512 / bpp } else { 0 });
                let [src, start, want] =
                    super::super::narrow::tests::packed_case(&mut next, format, (sw, dw, h), (sx, dx, w), rop);
                let rect = Rect::new(dx as i32, 0, w, h);
                let mut got = start.clone();
                if packed_rows(&got.plane_mut(), rect, &src.plane(), sx, 0, rop) {
                    assert!(
                        got.bytes() == want.bytes(),
                        "{format:?} {rop:?} w {w} sx {sx} dx {dx} dw {dw}"
                    );
                    checked += 1;
                }
                // The AVX2 walk too where AVX-512 took the case.
                let mut got = start.clone();
                let (dp, sp) = (got.plane_mut(), src.plane());
                let rows = Rows::new(&dp, rect, &sp, sx, 0);
                if rows.nb > 32 {
                    // SAFETY: the CPU has AVX2 (checked above); the rows
                    // span more than 32 bytes.
                    unsafe { avx2::run(&rows, rop) };
                    assert!(
                        got.bytes() == want.bytes(),
                        "AVX2: {format:?} {rop:?} w {w} sx {sx} dx {dx} dw {dw}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }
}
