//! Surfaces: over the caller's memory, or owned by the library.

use rops::{Format, RawBytes, Surface};

use crate::{get, guard, Fail, Result, RopsStatus};

/// A pixel format (`ROPS_FORMAT_*`), as the Rust `Format` names it.
pub type RopsFormat = u32;

pub const ROPS_FORMAT_INDEX1_MSB: RopsFormat = 0;
pub const ROPS_FORMAT_INDEX1_LSB: RopsFormat = 1;
pub const ROPS_FORMAT_INDEX2_MSB: RopsFormat = 2;
pub const ROPS_FORMAT_INDEX2_LSB: RopsFormat = 3;
pub const ROPS_FORMAT_INDEX4_MSB: RopsFormat = 4;
pub const ROPS_FORMAT_INDEX4_LSB: RopsFormat = 5;
pub const ROPS_FORMAT_INDEX8: RopsFormat = 6;
pub const ROPS_FORMAT_RGB565_LE: RopsFormat = 7;
pub const ROPS_FORMAT_RGB565_BE: RopsFormat = 8;
pub const ROPS_FORMAT_XRGB1555_LE: RopsFormat = 9;
pub const ROPS_FORMAT_XRGB1555_BE: RopsFormat = 10;
pub const ROPS_FORMAT_RGB888: RopsFormat = 11;
pub const ROPS_FORMAT_XRGB8888: RopsFormat = 12;
pub const ROPS_FORMAT_ARGB8888: RopsFormat = 13;
pub const ROPS_FORMAT_BGRA8888: RopsFormat = 14;
pub const ROPS_FORMAT_RGBA8888: RopsFormat = 15;
pub const ROPS_FORMAT_RGBA8888_PREMUL: RopsFormat = 16;

/// The header's codes, in their order. Written out, not taken from
/// `Format::ALL`, so that the C numbering cannot move with the Rust enum.
const FORMATS: [Format; 17] = [
    Format::Index1Msb,
    Format::Index1Lsb,
    Format::Index2Msb,
    Format::Index2Lsb,
    Format::Index4Msb,
    Format::Index4Lsb,
    Format::Index8,
    Format::Rgb565Le,
    Format::Rgb565Be,
    Format::Xrgb1555Le,
    Format::Xrgb1555Be,
    Format::Rgb888,
    Format::Xrgb8888,
    Format::Argb8888,
    Format::Bgra8888,
    Format::Rgba8888,
    Format::Rgba8888Premul,
];

pub(crate) fn to_format(f: RopsFormat) -> Result<Format> {
    FORMATS.get(f as usize).copied().ok_or(Fail::Enum("RopsFormat", f))
}

/// A surface: a rectangle of pixels in one format, `stride` bytes a row,
/// over memory the caller lends ([`rops_surface_wrap`]) or the library
/// owns ([`rops_surface_new`]). Any two surfaces may share bytes: a blit
/// between overlapping ones reads its source as it was before the call
/// (memmove order), unless a walk direction is asked for.
pub struct RopsSurface {
    /// The bytes of an owned surface (`ptr` points into them).
    _owned: Option<Vec<u8>>,
    ptr: *mut u8,
    len: usize,
    width: u32,
    height: u32,
    stride: usize,
    format: Format,
    bit_offset: u8,
}

impl RopsSurface {
    /// The surface as the library's: a raw view, which may alias others.
    pub(crate) fn view(&self) -> Result<Surface<RawBytes<'_>>> {
        // SAFETY: `ptr` and `len` were lent by the caller (or are our own
        // vector's) for the life of this object; every surface over them
        // is a `RawBytes` one, so no Rust reference to the bytes is held
        // while they are written.
        let raw = unsafe { RawBytes::new(self.ptr, self.len) };
        Ok(Surface::from_bytes_at_bit(
            raw,
            self.width,
            self.height,
            self.stride,
            self.format,
            self.bit_offset,
        )?)
    }
}

/// Information about a surface, for [`rops_surface_info`].
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsSurfaceInfo {
    /// The first byte of row 0.
    pub data: *mut u8,
    /// Bytes from `data` that the surface may address.
    pub len: usize,
    pub width: u32,
    pub height: u32,
    /// Bytes from one row to the next.
    pub stride: usize,
    pub format: RopsFormat,
    /// Bits before pixel 0 in its first byte (packed formats).
    pub bit_offset: u8,
}

fn boxed(s: RopsSurface, out: *mut *mut RopsSurface) -> Result<()> {
    if out.is_null() {
        return Err(Fail::Null("out"));
    }
    // SAFETY: `out` is non-null and, as the header says, points at a
    // pointer the caller owns.
    unsafe { *out = Box::into_raw(Box::new(s)) };
    Ok(())
}

/// A new surface of `width` × `height` pixels in `format`, owned by the
/// library, rows packed (the stride is the row's bytes), zeroed. Free it
/// with [`rops_surface_free`].
#[no_mangle]
pub unsafe extern "C" fn rops_surface_new(
    width: u32,
    height: u32,
    format: RopsFormat,
    out: *mut *mut RopsSurface,
) -> RopsStatus {
    guard(|| {
        let fmt = to_format(format)?;
        let s = Surface::new(width, height, fmt)?;
        let stride = s.stride();
        let mut bytes = s.into_bytes();
        let (ptr, len) = (bytes.as_mut_ptr(), bytes.len());
        boxed(
            RopsSurface {
                _owned: Some(bytes),
                ptr,
                len,
                width,
                height,
                stride,
                format: fmt,
                bit_offset: 0,
            },
            out,
        )
    })
}

/// A surface over `len` bytes the caller owns at `data`: row `y` starts at
/// `data + y * stride`. The bytes must stay valid (and are not freed by
/// the library) until [`rops_surface_free`]; a surface only read from (a
/// source, a font) may wrap read-only memory.
///
/// Errors: a null `data` (`ROPS_ERR_NULL_POINTER`), a zero or too large
/// size, a stride shorter than a row, `len` shorter than the surface.
#[no_mangle]
pub unsafe extern "C" fn rops_surface_wrap(
    data: *mut u8,
    len: usize,
    width: u32,
    height: u32,
    stride: usize,
    format: RopsFormat,
    out: *mut *mut RopsSurface,
) -> RopsStatus {
    unsafe { rops_surface_wrap_at_bit(data, len, width, height, stride, format, 0, out) }
}

/// [`rops_surface_wrap`] for a packed format whose pixel 0 starts
/// `bit_offset` bits into its first byte (a pixel boundary).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rops_surface_wrap_at_bit(
    data: *mut u8,
    len: usize,
    width: u32,
    height: u32,
    stride: usize,
    format: RopsFormat,
    bit_offset: u8,
    out: *mut *mut RopsSurface,
) -> RopsStatus {
    guard(|| {
        if data.is_null() {
            return Err(Fail::Null("data"));
        }
        if len > isize::MAX as usize {
            return Err(Fail::Lib(rops::Error::Overflow));
        }
        let s = RopsSurface {
            _owned: None,
            ptr: data,
            len,
            width,
            height,
            stride,
            format: to_format(format)?,
            bit_offset,
        };
        // Checked once here; every call checks again (cheaply).
        s.view()?;
        boxed(s, out)
    })
}

/// Frees a surface (null is ignored). An owned surface's bytes go with it;
/// a wrapped one's stay the caller's.
#[no_mangle]
pub unsafe extern "C" fn rops_surface_free(surface: *mut RopsSurface) {
    if !surface.is_null() {
        // SAFETY: made by `Box::into_raw` in this file, freed once (the
        // caller's contract, as with `free`).
        drop(unsafe { Box::from_raw(surface) });
    }
}

/// Fills `*info` with the surface's memory and layout.
#[no_mangle]
pub unsafe extern "C" fn rops_surface_info(surface: *const RopsSurface, info: *mut RopsSurfaceInfo) -> RopsStatus {
    guard(|| {
        let s = unsafe { get(surface, "surface") }?;
        if info.is_null() {
            return Err(Fail::Null("info"));
        }
        let code = FORMATS.iter().position(|&f| f == s.format).unwrap_or(0) as RopsFormat;
        // SAFETY: non-null, and the caller's `RopsSurfaceInfo`.
        unsafe {
            *info = RopsSurfaceInfo {
                data: s.ptr,
                len: s.len,
                width: s.width,
                height: s.height,
                stride: s.stride,
                format: code,
                bit_offset: s.bit_offset,
            }
        };
        Ok(())
    })
}

/// The raw value of pixel (`x`, `y`) into `*value` (`ROPS_ERR_EMPTY_RECT`
/// for a pixel outside the surface).
#[no_mangle]
pub unsafe extern "C" fn rops_surface_pixel(
    surface: *const RopsSurface,
    x: u32,
    y: u32,
    value: *mut u32,
) -> RopsStatus {
    guard(|| {
        let s = unsafe { get(surface, "surface") }?;
        if value.is_null() {
            return Err(Fail::Null("value"));
        }
        let v = s.view()?.pixel(x, y).ok_or(Fail::Lib(rops::Error::EmptyRect))?;
        // SAFETY: non-null, the caller's `u32`.
        unsafe { *value = v };
        Ok(())
    })
}

/// Bits per pixel of a format (0 for a value the header does not define).
#[no_mangle]
pub extern "C" fn rops_format_bits_per_pixel(format: RopsFormat) -> u32 {
    to_format(format).map_or(0, |f| f.bits_per_pixel())
}
