//! Surfaces: a rectangle of memory in one pixel format.
//!
//! One type, [`Surface<C>`], serves owned memory (`Vec<u8>`), borrowed
//! views (`&[u8]`, `&mut [u8]`) and raw video memory ([`RawBytes`]), the way
//! `image::ImageBuffer<P, Container>` does. Sub-rectangle views are
//! zero-copy: they point into the same bytes with the same stride.

use alloc::vec::Vec;
use core::marker::PhantomData;

use crate::{Error, Format, Pixel, Rect};

/// The largest width or height a surface may have.
pub const MAX_DIMENSION: u32 = 1 << 24;

/// Byte storage a surface can read. The library reads through the pointer
/// only inside `[ptr, ptr + len)`.
///
/// # Safety
///
/// `bytes_ptr` must point to `bytes_len` initialised bytes that stay valid
/// and unmoved while the value is borrowed. The length must not change for
/// the life of the value (a surface checks its layout against it once, at
/// construction, and relies on it from then on), and the pointer must not
/// change while the value is borrowed: every call made under one borrow
/// returns the same pointer (an array's bytes move with it, which no
/// borrow outlives).
pub unsafe trait Storage {
    /// Start of the bytes.
    fn bytes_ptr(&self) -> *const u8;
    /// Number of bytes.
    fn bytes_len(&self) -> usize;
}

/// Byte storage a surface can write.
///
/// # Safety
///
/// As [`Storage`], and the bytes must be writable through `bytes_mut_ptr`.
pub unsafe trait StorageMut: Storage {
    /// Whether a `&mut` of the storage keeps every other access away from
    /// all of its bytes for as long as it lasts (a `Vec`, a `Box`, an
    /// array, a `&mut [u8]`). Only then may a blit move bytes outside the
    /// rectangle it writes and put them back (a scroll moves its rows and
    /// the gaps between them in one memmove). `false`, the default, for
    /// storages whose other bytes someone else may use meanwhile, such as
    /// [`RawBytes`] views given to other threads.
    const EXCLUSIVE: bool = false;
    /// Start of the bytes, for writing.
    fn bytes_mut_ptr(&mut self) -> *mut u8;
}

// SAFETY: a Vec's pointer and length describe its initialised bytes.
unsafe impl Storage for Vec<u8> {
    fn bytes_ptr(&self) -> *const u8 {
        self.as_ptr()
    }
    fn bytes_len(&self) -> usize {
        self.len()
    }
}
// SAFETY: as above, and a Vec is writable through &mut.
unsafe impl StorageMut for Vec<u8> {
    const EXCLUSIVE: bool = true;
    fn bytes_mut_ptr(&mut self) -> *mut u8 {
        self.as_mut_ptr()
    }
}
// SAFETY: a boxed slice's pointer and length describe its bytes, fixed
// for its life.
unsafe impl Storage for alloc::boxed::Box<[u8]> {
    fn bytes_ptr(&self) -> *const u8 {
        self.as_ptr()
    }
    fn bytes_len(&self) -> usize {
        self.len()
    }
}
// SAFETY: as above, and a box is writable through &mut.
unsafe impl StorageMut for alloc::boxed::Box<[u8]> {
    const EXCLUSIVE: bool = true;
    fn bytes_mut_ptr(&mut self) -> *mut u8 {
        self.as_mut_ptr()
    }
}
// SAFETY: an array's bytes are its N bytes; they only move with the
// array, which cannot happen while it is borrowed.
unsafe impl<const N: usize> Storage for [u8; N] {
    fn bytes_ptr(&self) -> *const u8 {
        self.as_ptr()
    }
    fn bytes_len(&self) -> usize {
        N
    }
}
// SAFETY: as above, and an array is writable through &mut.
unsafe impl<const N: usize> StorageMut for [u8; N] {
    const EXCLUSIVE: bool = true;
    fn bytes_mut_ptr(&mut self) -> *mut u8 {
        self.as_mut_ptr()
    }
}
// SAFETY: a slice's pointer and length describe its bytes.
unsafe impl Storage for &[u8] {
    fn bytes_ptr(&self) -> *const u8 {
        self.as_ptr()
    }
    fn bytes_len(&self) -> usize {
        self.len()
    }
}
// SAFETY: a slice's pointer and length describe its bytes.
unsafe impl Storage for &mut [u8] {
    fn bytes_ptr(&self) -> *const u8 {
        self.as_ptr()
    }
    fn bytes_len(&self) -> usize {
        self.len()
    }
}
// SAFETY: a mutable slice is writable.
unsafe impl StorageMut for &mut [u8] {
    const EXCLUSIVE: bool = true;
    fn bytes_mut_ptr(&mut self) -> *mut u8 {
        self.as_mut_ptr()
    }
}

/// Raw memory that Rust does not own: emulated video RAM, a mapped
/// framebuffer, a buffer shared with C. Two `RawBytes` may alias; block
/// transfers between aliasing surfaces behave as if the whole source were
/// read before anything is written, like `memmove`.
///
/// Reading a `RawBytes` surface through [`Surface::bytes`], [`Surface::row`]
/// or [`Surface::view`] makes an ordinary Rust reference to its bytes:
/// while that reference (or a view built on it) is in use, no other surface
/// over the same bytes may write them, so such a view must not be the
/// source of a blit into an aliasing `RawBytes` destination. Use
/// [`Surface::raw_view`] (and [`RawBytes::sub`]) instead: they stay raw.
#[derive(Clone, Copy, Debug)]
pub struct RawBytes<'a> {
    ptr: *mut u8,
    len: usize,
    _life: PhantomData<&'a mut [u8]>,
}

impl<'a> RawBytes<'a> {
    /// Wraps `len` bytes at `ptr`.
    ///
    /// ```
    /// use rasterops::{blit, BlitOptions, Format, RawBytes, Rect, Surface};
    /// // Guest video memory, and two views of it that overlap.
    /// let mut vram: Vec<u8> = (0..16).collect();
    /// // SAFETY: `vram` outlives the views and is not used while they are.
    /// let raw = unsafe { RawBytes::new(vram.as_mut_ptr(), vram.len()) };
    /// let src = Surface::from_bytes(raw, 8, 1, 8, Format::Index8)?;
    /// let mut dst = Surface::from_bytes(raw.sub(2, 14).unwrap(), 8, 1, 8, Format::Index8)?;
    /// blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new())?;
    /// assert_eq!(&vram[..10], &[0, 1, 0, 1, 2, 3, 4, 5, 6, 7]); // as memmove
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    ///
    /// Without `unsafe`, [`crate::blit::Region`] and the `blit::*_in` calls
    /// do the same for rectangles of one `&mut [u8]`.
    ///
    /// # Safety
    ///
    /// For `'a`, the bytes must be valid for reads and writes, and no Rust
    /// reference to them may be in use while a surface over them is read or
    /// written. Other `RawBytes` over the same bytes are allowed.
    ///
    /// `RawBytes` is [`Send`] (a guest framebuffer can be handed to a
    /// display thread), and it is `Copy`: the caller also guarantees that
    /// no two threads access the same bytes at the same time while either
    /// writes them (a data race), whichever copies or surfaces they use.
    pub unsafe fn new(ptr: *mut u8, len: usize) -> RawBytes<'a> {
        RawBytes {
            ptr,
            len,
            _life: PhantomData,
        }
    }
}

impl<'a> RawBytes<'a> {
    /// The `len` bytes from `offset` on, as raw bytes of their own (which
    /// may alias `self`, as any two `RawBytes` may); `None` past the end.
    ///
    /// ```
    /// use rasterops::RawBytes;
    /// let mut vram = vec![0u8; 64];
    /// // SAFETY: `vram` outlives `raw` and is not otherwise used meanwhile.
    /// let raw = unsafe { RawBytes::new(vram.as_mut_ptr(), vram.len()) };
    /// assert!(raw.sub(16, 48).is_some());
    /// assert!(raw.sub(16, 49).is_none());
    /// ```
    pub fn sub(&self, offset: usize, len: usize) -> Option<RawBytes<'a>> {
        if offset.checked_add(len)? > self.len {
            return None;
        }
        Some(RawBytes {
            // wrapping_add: in bounds by the check above, and no
            // dereference happens here.
            ptr: self.ptr.wrapping_add(offset),
            len,
            _life: PhantomData,
        })
    }

    /// Number of bytes.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no bytes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

// SAFETY: the bytes are valid for 'a wherever the value goes, and the
// constructor's contract rules out two threads racing on them.
unsafe impl Send for RawBytes<'_> {}

// SAFETY: the constructor's contract guarantees validity for 'a.
unsafe impl Storage for RawBytes<'_> {
    fn bytes_ptr(&self) -> *const u8 {
        self.ptr
    }
    fn bytes_len(&self) -> usize {
        self.len
    }
}
// SAFETY: the constructor's contract guarantees writability.
unsafe impl StorageMut for RawBytes<'_> {
    fn bytes_mut_ptr(&mut self) -> *mut u8 {
        self.ptr
    }
}

/// A rectangle of pixels in memory, `width × height` in one [`Format`], row
/// `y` starting `y * stride` bytes after the first. For packed formats the
/// first pixel may start at a bit offset inside the first byte, so that
/// sub-views at any `x` are zero-copy.
///
/// ```
/// use rasterops::{Format, Rect, Surface};
/// let mut fb = Surface::new(64, 48, Format::Rgb565Le)?;
/// fb.fill(Rect::new(8, 8, 16, 16), 0xf800); // raw value: red
/// assert_eq!(fb.pixel(10, 10), Some(0xf800));
///
/// // A view over the caller's own bytes, 256-byte stride.
/// let mut vram = vec![0u8; 256 * 48];
/// let view = Surface::from_bytes(&mut vram[..], 64, 48, 256, Format::Rgb565Le)?;
/// assert_eq!(view.stride(), 256);
/// # Ok::<(), rasterops::Error>(())
/// ```
#[derive(Clone)]
pub struct Surface<C> {
    data: C,
    format: Format,
    width: u32,
    height: u32,
    stride: usize,
    bit_offset: u8,
    /// Bytes a row touches and bytes the pixels span, from the validated
    /// layout (read on every row access, so computed once).
    row_len: usize,
    span_len: usize,
}

/// A summary, not the pixels: size, format, stride, bit offset and the
/// byte count of the storage.
impl<C: Storage> core::fmt::Debug for Surface<C> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Surface")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("format", &self.format)
            .field("stride", &self.stride)
            .field("bit_offset", &self.bit_offset)
            .field("bytes", &self.data.bytes_len())
            .finish()
    }
}

/// An owned surface.
pub type OwnedSurface = Surface<Vec<u8>>;
/// A read-only view.
pub type SurfaceRef<'a> = Surface<&'a [u8]>;
/// A mutable view.
pub type SurfaceMut<'a> = Surface<&'a mut [u8]>;

/// Bytes a row of `width` pixels needs when it starts `bit_offset` bits into
/// its first byte.
pub(crate) fn row_bytes(format: Format, width: u32, bit_offset: u8) -> Option<usize> {
    let bits = (width as usize).checked_mul(format.bits_per_pixel() as usize)?;
    Some(bits.checked_add(bit_offset as usize)?.div_ceil(8))
}

/// Checks a surface description and returns the bytes it spans.
pub(crate) fn layout(
    format: Format,
    width: u32,
    height: u32,
    stride: usize,
    bit_offset: u8,
    len: usize,
) -> Result<usize, Error> {
    if width == 0 || height == 0 {
        return Err(Error::ZeroSize);
    }
    if width > MAX_DIMENSION || height > MAX_DIMENSION {
        return Err(Error::TooLarge { width, height });
    }
    let row = row_bytes(format, width, bit_offset).ok_or(Error::Overflow)?;
    if stride < row {
        return Err(Error::StrideTooSmall { stride, min: row });
    }
    let needed = ((height - 1) as usize)
        .checked_mul(stride)
        .and_then(|v| v.checked_add(row))
        .ok_or(Error::Overflow)?;
    if needed > isize::MAX as usize {
        return Err(Error::Overflow);
    }
    if len < needed {
        return Err(Error::BufferTooShort { len, needed });
    }
    Ok(needed)
}

impl Surface<Vec<u8>> {
    /// A zeroed owned surface with the tightest stride (rows of whole
    /// bytes).
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`] for a zero side, [`Error::TooLarge`] past
    /// [`MAX_DIMENSION`], [`Error::Overflow`] when the byte count does not fit
    /// in `isize`, [`Error::OutOfMemory`] when the allocator refuses.
    pub fn new(width: u32, height: u32, format: Format) -> Result<Self, Error> {
        if width == 0 || height == 0 {
            return Err(Error::ZeroSize);
        }
        if width > MAX_DIMENSION || height > MAX_DIMENSION {
            return Err(Error::TooLarge { width, height });
        }
        let stride = row_bytes(format, width, 0).ok_or(Error::Overflow)?;
        let len = stride.checked_mul(height as usize).ok_or(Error::Overflow)?;
        layout(format, width, height, stride, 0, len)?;
        let mut data = Vec::new();
        data.try_reserve_exact(len).map_err(|_| Error::OutOfMemory)?;
        data.resize(len, 0);
        Ok(Surface::assemble(data, format, width, height, stride, 0))
    }

    /// An owned surface of the static format `F`.
    ///
    /// # Errors
    ///
    /// As [`Surface::new`].
    pub fn new_typed<F: crate::PixelFormat>(width: u32, height: u32) -> Result<Self, Error> {
        Self::new(width, height, F::FORMAT)
    }

    /// The bytes, giving up the surface.
    pub fn into_bytes(self) -> Vec<u8> {
        self.data
    }
}

impl<C: Storage> Surface<C> {
    /// A surface over `data`: row `y` starts at byte `y * stride`.
    ///
    /// Fails with a clear [`Error`] for a zero or oversized dimension, a
    /// stride shorter than one row, or a buffer shorter than
    /// `(height - 1) * stride + row_bytes`.
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`], [`Error::TooLarge`] past [`MAX_DIMENSION`],
    /// [`Error::StrideTooSmall`] for a stride under one row,
    /// [`Error::BufferTooShort`] for fewer bytes than `(height - 1) * stride +
    /// row_bytes`, [`Error::Overflow`] when that count does not fit in `isize`.
    pub fn from_bytes(data: C, width: u32, height: u32, stride: usize, format: Format) -> Result<Self, Error> {
        Self::from_bytes_at_bit(data, width, height, stride, format, 0)
    }

    /// Like [`Surface::from_bytes`], with the first pixel `bit_offset` bits
    /// into the first byte. For packed formats it is a multiple of the bits
    /// per pixel below 8 (a pixel boundary); for the others it must be 0.
    ///
    /// # Errors
    ///
    /// [`Error::BadBitOffset`] for an offset that is not a pixel boundary below
    /// 8 (or not 0 for whole-byte formats); then as [`Surface::from_bytes`].
    pub fn from_bytes_at_bit(
        data: C,
        width: u32,
        height: u32,
        stride: usize,
        format: Format,
        bit_offset: u8,
    ) -> Result<Self, Error> {
        let bpp = format.bits_per_pixel() as u8;
        if bit_offset >= 8 || !bit_offset.is_multiple_of(bpp.min(8)) {
            return Err(Error::BadBitOffset { bit_offset });
        }
        layout(format, width, height, stride, bit_offset, data.bytes_len())?;
        Ok(Surface::assemble(data, format, width, height, stride, bit_offset))
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Bytes from one row to the next.
    pub fn stride(&self) -> usize {
        self.stride
    }
    /// The pixel format.
    pub fn format(&self) -> Format {
        self.format
    }
    /// Bit offset of pixel 0 in the first byte (packed formats).
    pub fn bit_offset(&self) -> u8 {
        self.bit_offset
    }
    /// `Rect::from_size(width, height)`.
    pub fn bounds(&self) -> Rect {
        Rect::from_size(self.width, self.height)
    }
    /// Bytes one row spans.
    pub fn row_bytes(&self) -> usize {
        self.row_len
    }
    /// The underlying storage.
    pub fn storage(&self) -> &C {
        &self.data
    }

    /// All bytes the surface spans, from the first byte of row 0 to the
    /// last byte of the last row, stride padding in between included.
    pub fn bytes(&self) -> &[u8] {
        let len = self.span();
        // SAFETY: `layout` checked at construction that the storage holds
        // `span()` bytes; the storage contract keeps them valid while
        // `self` is borrowed.
        unsafe { core::slice::from_raw_parts(self.data.bytes_ptr(), len) }
    }

    /// The bytes of row `y` (`row_bytes()` of them), or `None` past the end.
    pub fn row(&self, y: u32) -> Option<&[u8]> {
        if y >= self.height {
            return None;
        }
        let start = y as usize * self.stride;
        self.bytes().get(start..start + self.row_bytes())
    }

    /// Row `y` as typed pixels, when the surface is in `P`'s format.
    ///
    /// # Errors
    ///
    /// [`Error::FormatMismatch`] when the surface is not in `P`'s format,
    /// [`Error::EmptyRect`] for a row past the last.
    pub fn row_typed<P: Pixel>(&self, y: u32) -> Result<&[P], Error> {
        if self.format != P::FORMAT {
            return Err(Error::FormatMismatch);
        }
        let row = self.row(y).ok_or(Error::EmptyRect)?;
        bytemuck::try_cast_slice(row).map_err(|_| Error::FormatMismatch)
    }

    /// A surface of a layout already validated (`layout`).
    fn assemble(data: C, format: Format, width: u32, height: u32, stride: usize, bit_offset: u8) -> Self {
        let row_len = row_bytes(format, width, bit_offset).unwrap_or(0);
        Surface {
            data,
            format,
            width,
            height,
            stride,
            bit_offset,
            row_len,
            span_len: (height as usize - 1) * stride + row_len,
        }
    }

    pub(crate) fn span(&self) -> usize {
        self.span_len
    }

    /// The raw value of pixel `(x, y)` (see [`crate::format`]), or `None`
    /// outside.
    pub fn pixel(&self, x: u32, y: u32) -> Option<u32> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let row = self.row(y)?;
        Some(crate::packed::get(self.format, row, self.bit_offset, x as usize))
    }

    /// The pixel as straight `0xAARRGGBB`, indexed formats looked up in
    /// `palette`.
    pub fn pixel_argb(&self, x: u32, y: u32, palette: &[u32]) -> Option<u32> {
        self.pixel(x, y)
            .map(|raw| self.format.to_argb_with_palette(raw, palette))
    }

    /// A read-only view of `rect` (clipped), sharing the bytes.
    ///
    /// # Errors
    ///
    /// [`Error::EmptyRect`] when `rect` does not meet the surface.
    pub fn view(&self, rect: Rect) -> Result<SurfaceRef<'_>, Error> {
        let (start, bit, r) = self.sub(rect)?;
        let bytes = &self.bytes()[start..];
        Surface::from_bytes_at_bit(bytes, r.w, r.h, self.stride, self.format, bit)
    }

    /// Where `rect` (clipped) starts: byte, bit offset, clipped rect.
    fn sub(&self, rect: Rect) -> Result<(usize, u8, Rect), Error> {
        let r = rect.intersect(self.bounds()).ok_or(Error::EmptyRect)?;
        let bit = self.bit_offset as usize + r.x as usize * self.format.bits_per_pixel() as usize;
        Ok((r.y as usize * self.stride + bit / 8, (bit % 8) as u8, r))
    }

    /// Reinterprets the same bytes as another format of the same bits per
    /// pixel (an emulator's mode switch, say).
    ///
    /// # Errors
    ///
    /// [`Error::FormatMismatch`] when the two formats differ in bits per pixel.
    pub fn with_format(self, format: Format) -> Result<Self, Error> {
        if format.bits_per_pixel() != self.format.bits_per_pixel() {
            return Err(Error::FormatMismatch);
        }
        Ok(Surface { format, ..self })
    }

    pub(crate) fn layout(&self) -> crate::plane::Layout {
        crate::plane::Layout {
            len: self.span(),
            stride: self.stride,
            format: self.format,
            width: self.width,
            height: self.height,
            bit_offset: self.bit_offset,
        }
    }

    /// The surface as a plane the blit engine reads.
    pub(crate) fn plane(&self) -> crate::plane::Plane {
        crate::plane::Plane {
            ptr: self.data.bytes_ptr(),
            layout: self.layout(),
        }
    }
}

impl<'a> Surface<RawBytes<'a>> {
    /// A view of `rect` (clipped) over the same raw bytes, that stays raw:
    /// unlike [`Surface::view`] it makes no Rust reference, so it may be
    /// the source or the destination of a blit between aliasing surfaces.
    ///
    /// ```
    /// use rasterops::{blit, BlitOptions, Format, RawBytes, Rect, Surface};
    /// let mut vram = vec![0u8; 16 * 16];
    /// vram[0] = 7;
    /// // SAFETY: `vram` outlives the surfaces and is not otherwise used meanwhile.
    /// let raw = unsafe { RawBytes::new(vram.as_mut_ptr(), vram.len()) };
    /// let screen = Surface::from_bytes(raw, 16, 16, 16, Format::Index8)?;
    /// let src = screen.raw_view(Rect::new(0, 0, 4, 4))?;
    /// let mut dst = screen.raw_view(Rect::new(1, 1, 4, 4))?;
    /// blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new())?;
    /// assert_eq!(screen.pixel(1, 1), Some(7));
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`Error::EmptyRect`] when `rect` does not meet the surface.
    pub fn raw_view(&self, rect: Rect) -> Result<Surface<RawBytes<'a>>, Error> {
        let (start, bit, r) = self.sub(rect)?;
        let bytes = self.data.sub(start, self.data.len() - start).ok_or(Error::EmptyRect)?;
        Surface::from_bytes_at_bit(bytes, r.w, r.h, self.stride, self.format, bit)
    }
}

impl<C: StorageMut> Surface<C> {
    /// All bytes the surface spans, writable (stride padding included: the
    /// library itself never changes padding; within one call on an
    /// [`EXCLUSIVE`](StorageMut::EXCLUSIVE) storage it may move padding and
    /// put it back, which nothing else can see).
    pub fn bytes_mut(&mut self) -> &mut [u8] {
        let len = self.span();
        // SAFETY: as `bytes`, and the storage is writable through &mut.
        unsafe { core::slice::from_raw_parts_mut(self.data.bytes_mut_ptr(), len) }
    }

    /// Row `y`, writable.
    #[inline]
    pub fn row_mut(&mut self, y: u32) -> Option<&mut [u8]> {
        if y >= self.height {
            return None;
        }
        let start = y as usize * self.stride;
        let n = self.row_bytes();
        self.bytes_mut().get_mut(start..start + n)
    }

    /// Row `y` as typed pixels, writable.
    ///
    /// # Errors
    ///
    /// As [`Surface::row_typed`].
    pub fn row_typed_mut<P: Pixel>(&mut self, y: u32) -> Result<&mut [P], Error> {
        if self.format != P::FORMAT {
            return Err(Error::FormatMismatch);
        }
        let row = self.row_mut(y).ok_or(Error::EmptyRect)?;
        bytemuck::try_cast_slice_mut(row).map_err(|_| Error::FormatMismatch)
    }

    /// Sets pixel `(x, y)` to a raw value; outside the surface it does
    /// nothing, like a clipped fill.
    pub fn set_pixel(&mut self, x: u32, y: u32, raw: u32) {
        if x >= self.width || y >= self.height {
            return;
        }
        let (f, bit) = (self.format, self.bit_offset);
        if let Some(row) = self.row_mut(y) {
            crate::packed::set(f, row, bit, x as usize, raw);
        }
    }

    /// A mutable view of `rect` (clipped), sharing the bytes.
    ///
    /// # Errors
    ///
    /// [`Error::EmptyRect`] when `rect` does not meet the surface.
    pub fn view_mut(&mut self, rect: Rect) -> Result<SurfaceMut<'_>, Error> {
        let (start, bit, r) = self.sub(rect)?;
        let (stride, format) = (self.stride, self.format);
        let bytes = &mut self.bytes_mut()[start..];
        Surface::from_bytes_at_bit(bytes, r.w, r.h, stride, format, bit)
    }

    #[cfg(feature = "parallel")]
    /// The rows cut into consecutive bands of `heights` rows each (none
    /// past the last row), each a view of its own: disjoint slices of the
    /// bytes, so that threads can write them side by side.
    pub(crate) fn bands_mut(&mut self, heights: impl Iterator<Item = u32>) -> Vec<SurfaceMut<'_>> {
        let (stride, format, width, bit) = (self.stride, self.format, self.width, self.bit_offset);
        let mut left = self.height;
        let mut rest = self.bytes_mut();
        let mut out = Vec::new();
        for h in heights {
            let h = h.min(left);
            if h == 0 {
                break;
            }
            left -= h;
            let n = if left == 0 {
                rest.len()
            } else {
                (h as usize * stride).min(rest.len())
            };
            let (band, r) = core::mem::take(&mut rest).split_at_mut(n);
            rest = r;
            // A band of a valid surface's rows is a valid surface.
            if let Ok(band) = Surface::from_bytes_at_bit(band, width, h, stride, format, bit) {
                out.push(band);
            }
        }
        out
    }

    /// The surface as a plane the blit engine writes.
    pub(crate) fn plane_mut(&mut self) -> crate::plane::PlaneMut {
        crate::plane::PlaneMut {
            ptr: self.data.bytes_mut_ptr(),
            layout: self.layout(),
            exclusive: C::EXCLUSIVE,
        }
    }
}
