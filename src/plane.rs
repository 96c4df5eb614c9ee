//! A surface reduced to what the blit engine needs: raw parts, validated
//! by the surface's constructor. Sources are read through a [`Plane`],
//! destinations written through a [`PlaneMut`]; both share the geometry of
//! a [`Layout`].

use core::ops::Deref;

use crate::Format;

/// Where the rows of a plane lie in its bytes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    pub len: usize,
    pub stride: usize,
    pub format: Format,
    pub width: u32,
    pub height: u32,
    pub bit_offset: u8,
}

/// Where `w` pixels of a row lie in a plane's bytes ([`Layout::span`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowSpan {
    /// The byte offset of the first pixel's first bit.
    pub offset: usize,
    /// The bit in that byte where the first pixel starts (0 for whole-byte
    /// formats).
    pub phase: usize,
    /// The bytes the pixels touch.
    pub bytes: usize,
}

impl Layout {
    /// Where `w` pixels from `(x, y)` lie: byte offset, bit phase and byte
    /// count.
    pub fn span(&self, x: u32, y: u32, w: u32) -> RowSpan {
        let bpp = self.format.bits_per_pixel() as usize;
        let bit = self.bit_offset as usize + x as usize * bpp;
        let phase = bit % 8;
        let nb = (phase + w as usize * bpp).div_ceil(8);
        let off = y as usize * self.stride + bit / 8;
        // Clipping keeps every span inside; this check makes the raw row
        // slices of the engine sound even if it did not.
        assert!(x + w <= self.width && y < self.height && off + nb <= self.len);
        RowSpan {
            offset: off,
            phase,
            bytes: nb,
        }
    }

    /// Offsets `[lo, hi)` that `w × h` pixels from `(x, y)` touch.
    pub fn touched(&self, x: u32, y: u32, w: u32, h: u32) -> (usize, usize) {
        let RowSpan {
            offset: off0,
            bytes: nb,
            ..
        } = self.span(x, y, w);
        (off0, off0 + (h as usize - 1) * self.stride + nb)
    }

    /// Offsets of the first row of `w × h` pixels from `(x, y)` and its
    /// byte count; the spans of both end rows are bounds-checked, so every
    /// row between is inside.
    #[inline]
    pub fn rows(&self, x: u32, y: u32, w: u32, h: u32) -> (usize, usize) {
        let RowSpan {
            offset: first,
            bytes: nb,
            ..
        } = self.span(x, y, w);
        // The last row's span: the first's, rows later (one check, not a
        // second `span`: this runs once per blit, glyphs included).
        let rows = (h as usize).max(1);
        let end = (rows - 1)
            .checked_mul(self.stride)
            .and_then(|d| d.checked_add(first + nb));
        assert!(y as usize + rows <= self.height as usize && end.is_some_and(|e| e <= self.len));
        (first, nb)
    }
}

/// A plane the engine reads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane {
    pub ptr: *const u8,
    pub layout: Layout,
}

/// A plane the engine writes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlaneMut {
    pub ptr: *mut u8,
    pub layout: Layout,
    /// No one else uses any of the buffer's bytes during the call
    /// ([`crate::StorageMut::EXCLUSIVE`]).
    pub exclusive: bool,
}

impl Deref for Plane {
    type Target = Layout;
    fn deref(&self) -> &Layout {
        &self.layout
    }
}

impl Deref for PlaneMut {
    type Target = Layout;
    fn deref(&self) -> &Layout {
        &self.layout
    }
}

impl Plane {
    /// Address range `[lo, hi)` that the pixels touch.
    pub fn addresses(&self, x: u32, y: u32, w: u32, h: u32) -> (usize, usize) {
        let (lo, hi) = self.touched(x, y, w, h);
        (self.ptr as usize + lo, self.ptr as usize + hi)
    }
}

impl PlaneMut {
    /// As [`Plane::addresses`].
    pub fn addresses(&self, x: u32, y: u32, w: u32, h: u32) -> (usize, usize) {
        let (lo, hi) = self.touched(x, y, w, h);
        (self.ptr as usize + lo, self.ptr as usize + hi)
    }
}
