//! Block transfers between rectangles of one buffer, as a blitter chip
//! names them: byte addresses and pitches in one video memory, source and
//! destination free to overlap. The caller lends the buffer for the call
//! and describes each rectangle with a [`Region`]; no `unsafe` is needed
//! to let the two alias.

use super::{copy, copy_rop3, expand_mono, BlitOptions, Brush, MonoOptions};
use crate::{Error, Format, RawBytes, Rect, Rop3, Surface};

/// A rectangle of pixels inside a larger buffer: its first pixel at byte
/// `offset` (and `bit_offset` bits into it, for packed formats), `width ×
/// height` pixels of `format`, rows `stride` bytes apart. What a blitter's
/// registers give: a start address, a pitch, a width and a height.
///
/// ```
/// use rasterops::blit::{self, Region};
/// use rasterops::{BlitOptions, Format, Rect};
/// // 16 bytes of "video memory": copy bytes 0..4 to 2..6, overlapping.
/// let mut vram: Vec<u8> = (0..16).collect();
/// let src = Region::new(0, 4, 1, 4, Format::Index8);
/// let dst = Region::new(2, 4, 1, 4, Format::Index8);
/// blit::copy_in(&mut vram, &src, src.bounds(), &dst, 0, 0, &BlitOptions::new())?;
/// assert_eq!(&vram[..7], &[0, 1, 0, 1, 2, 3, 6]); // as memmove would
/// # Ok::<(), rasterops::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    /// Byte offset of pixel (0, 0) in the buffer.
    pub offset: usize,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Bytes from one row to the next.
    pub stride: usize,
    /// The pixel format.
    pub format: Format,
    /// Bit offset of pixel (0, 0) in its byte (packed formats; see
    /// [`Surface::from_bytes_at_bit`]).
    pub bit_offset: u8,
}

impl Region {
    /// A region whose first pixel starts byte `offset`.
    pub fn new(offset: usize, width: u32, height: u32, stride: usize, format: Format) -> Region {
        Region {
            offset,
            width,
            height,
            stride,
            format,
            bit_offset: 0,
        }
    }

    /// A region given by its *last* byte, as a chip's backward blit
    /// addresses it (the Cirrus GD54xx and others: the bottom-right byte,
    /// walking down in memory): the region of `width × height` pixels of
    /// whole-byte `format` whose last row ends at byte `last`.
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`] for an empty region, [`Error::FormatMismatch`]
    /// for a packed format (a last byte does not name a pixel), and
    /// [`Error::BufferTooShort`] when the region would start before the
    /// buffer.
    ///
    /// ```
    /// use rasterops::blit::Region;
    /// use rasterops::Format;
    /// // 4x2 pixels of 2 bytes, pitch 16, last byte at 25: rows 2..10, 18..26.
    /// let r = Region::ending_at(25, 4, 2, 16, Format::Rgb565Le)?;
    /// assert_eq!(r.offset, 2);
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    pub fn ending_at(last: usize, width: u32, height: u32, stride: usize, format: Format) -> Result<Region, Error> {
        if width == 0 || height == 0 {
            return Err(Error::ZeroSize);
        }
        let bpp = format.bytes_per_pixel().ok_or(Error::FormatMismatch)?;
        let span = (height as usize - 1)
            .checked_mul(stride)
            .and_then(|rows| rows.checked_add(width as usize * bpp - 1))
            .ok_or(Error::Overflow)?;
        let offset = last.checked_sub(span).ok_or(Error::BufferTooShort {
            len: last.saturating_add(1),
            needed: span.saturating_add(1),
        })?;
        Ok(Region::new(offset, width, height, stride, format))
    }

    /// With the first pixel `bit_offset` bits into its byte.
    #[must_use]
    pub fn at_bit(self, bit_offset: u8) -> Region {
        Region { bit_offset, ..self }
    }

    /// The whole region, `(0, 0, width, height)`.
    pub fn bounds(&self) -> Rect {
        Rect::from_size(self.width, self.height)
    }

    /// The region as a surface over its part of `buf` (for operations on
    /// one region alone: fills, patterns, reading pixels).
    ///
    /// # Errors
    ///
    /// As [`Surface::from_bytes_at_bit`], for the bytes from `offset` on;
    /// an `offset` past the end is [`Error::BufferTooShort`].
    pub fn surface<'b>(&self, buf: &'b mut [u8]) -> Result<Surface<&'b mut [u8]>, Error> {
        let len = buf.len();
        let rest = buf.get_mut(self.offset..).ok_or(Error::BufferTooShort {
            len,
            needed: self.offset,
        })?;
        Surface::from_bytes_at_bit(rest, self.width, self.height, self.stride, self.format, self.bit_offset)
    }

    /// The region as a surface over raw bytes of `buf` (which other raw
    /// views may alias).
    fn raw<'b>(&self, buf: RawBytes<'b>) -> Result<Surface<Held<'b>>, Error> {
        let rest = buf
            .len()
            .checked_sub(self.offset)
            .and_then(|n| buf.sub(self.offset, n))
            .ok_or(Error::BufferTooShort {
                len: buf.len(),
                needed: self.offset,
            })?;
        Surface::from_bytes_at_bit(
            Held(rest),
            self.width,
            self.height,
            self.stride,
            self.format,
            self.bit_offset,
        )
    }
}

/// A raw view into a buffer that the call borrows mutably as a whole: no
/// one else can use any of its bytes meanwhile, so the engine may move
/// bytes outside a written rectangle and put them back
/// ([`crate::StorageMut::EXCLUSIVE`]); the views may alias each other.
#[derive(Clone, Copy, Debug)]
struct Held<'b>(RawBytes<'b>);

// SAFETY: the raw view's bytes, as `RawBytes` describes them.
unsafe impl crate::Storage for Held<'_> {
    fn bytes_ptr(&self) -> *const u8 {
        self.0.bytes_ptr()
    }
    fn bytes_len(&self) -> usize {
        self.0.bytes_len()
    }
}

// SAFETY: writable as `RawBytes`; exclusive because every `Held` is made by
// `with_views` from a `&mut [u8]` borrowed for the whole call, and lives
// only during it.
unsafe impl crate::StorageMut for Held<'_> {
    const EXCLUSIVE: bool = true;
    fn bytes_mut_ptr(&mut self) -> *mut u8 {
        self.0.bytes_mut_ptr()
    }
}

/// Runs `f` on a source and a destination surface over the regions `src`
/// and `dst` of `buf`, which may overlap.
fn with_views<R>(
    buf: &mut [u8],
    src: &Region,
    dst: &Region,
    f: impl FnOnce(&Surface<Held<'_>>, &mut Surface<Held<'_>>) -> Result<R, Error>,
) -> Result<R, Error> {
    // SAFETY: `buf` is borrowed mutably for this call, so no other
    // reference to its bytes is in use while the views are; the views do
    // not outlive the call (`f` gets them by reference, and `RawBytes`
    // only lives here), and nothing here shares them with another thread.
    // Aliasing views are what `RawBytes` is for: the engine reads a source
    // that shares bytes with its destination by address.
    let raw = unsafe { RawBytes::new(buf.as_mut_ptr(), buf.len()) };
    let s = src.raw(raw)?;
    let mut d = dst.raw(raw)?;
    f(&s, &mut d)
}

/// [`copy`] from region `src` of `buf` to region `dst` of the same buffer,
/// which may overlap it: every option applies (Rops, plane masks, colour
/// keys, palettes and [`Walk`](super::Walk)s, the chip's address-order
/// walk of overlapping bytes among them).
///
/// # Errors
///
/// A region that does not fit in `buf` or has a bad size or stride (as
/// [`Surface::from_bytes_at_bit`]); then as [`copy`].
// (The public form of X's XCopyArea and of `copy`: source, rectangle,
// destination and point as separate arguments, like every blit here.)
#[allow(clippy::too_many_arguments)]
pub fn copy_in(
    buf: &mut [u8],
    src: &Region,
    src_rect: Rect,
    dst: &Region,
    dst_x: i32,
    dst_y: i32,
    opts: &BlitOptions<'_>,
) -> Result<(), Error> {
    with_views(buf, src, dst, |s, d| copy(s, src_rect, d, dst_x, dst_y, opts))
}

/// [`copy_rop3`] between two regions of one buffer. A pattern that lives
/// in the buffer too (a chip's 8×8 pattern in video memory) is copied out
/// first: a brush's tile is converted once per call anyway.
///
/// # Errors
///
/// As [`copy_in`], then as [`copy_rop3`].
// (The public form of X's XCopyArea and of `copy`: source, rectangle,
// destination and point as separate arguments, like every blit here.)
#[allow(clippy::too_many_arguments)]
pub fn copy_rop3_in(
    buf: &mut [u8],
    src: &Region,
    src_rect: Rect,
    dst: &Region,
    dst_x: i32,
    dst_y: i32,
    brush: &Brush<'_>,
    rop: Rop3,
    opts: &BlitOptions<'_>,
) -> Result<(), Error> {
    with_views(buf, src, dst, |s, d| {
        copy_rop3(s, src_rect, d, dst_x, dst_y, brush, rop, opts)
    })
}

/// [`expand_mono`] from a 1 bpp region of `buf` into another region of it
/// (a chip's colour expansion from video memory).
///
/// # Errors
///
/// As [`copy_in`], then as [`expand_mono`].
pub fn expand_mono_in(
    buf: &mut [u8],
    src: &Region,
    src_rect: Rect,
    dst: &Region,
    dst_x: i32,
    dst_y: i32,
    opts: &MonoOptions,
) -> Result<(), Error> {
    with_views(buf, src, dst, |s, d| expand_mono(s, src_rect, d, dst_x, dst_y, opts))
}
