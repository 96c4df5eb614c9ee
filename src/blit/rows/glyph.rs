//! Batched glyph rows: a line of eight-pixel glyphs expanded together.

use alloc::boxed::Box;

#[cfg(rasterops_x86)]
use super::mono::REVERSED;
use super::mono::{select8, BYTE_MASKS};
use super::Isa;

/// One line of 8-pixel glyphs of a batch ([`super::expand_mono_many`]):
/// rows outermost, so that the line's screen rows are written one after
/// another (a glyph at a time, each of its rows lands in its own cache
/// line, and rows 4 KiB apart share an L1 set), 32 bpp, byte-aligned
/// sources.
/// Glyphs per [`GlyphLine`]: a longer line is written in pieces.
const LINE: usize = 16;

pub(in crate::blit) struct GlyphLine {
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
pub(in crate::blit) unsafe fn glyph8(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Format, Surface};

    use alloc::vec::Vec;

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
