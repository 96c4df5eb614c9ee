//! The C interface of rasterops (`include/rasterops.h`, generated from this
//! crate by cbindgen; `tests/header.rs` checks it is current).
//!
//! The rules every function keeps, for any argument a C caller can pass:
//! - it returns a `RopsStatus`: `ROPS_OK` (0) or an error code, with a
//!   message for the calling thread in [`rops_last_error`];
//! - a null pointer where an object is needed, an enum value the header
//!   does not define and a length whose byte count overflows are errors
//!   (`ROPS_ERR_NULL_POINTER`, `ROPS_ERR_INVALID_ENUM`, `ROPS_ERR_OVERFLOW`),
//!   never undefined behaviour;
//! - no panic crosses the boundary: one is caught and reported as
//!   `ROPS_ERR_PANIC` (there should be none: the library's own rule);
//! - what the library clips, the interface clips: rectangles past a
//!   surface are cut to it, as in the Rust API.
//!
//! What it cannot check is the memory a caller lends: `rops_surface_wrap`
//! and the `*_in` calls take the caller's word that `len` bytes at the
//! pointer are theirs to read and write for as long as the surface (or
//! the call) lasts, as pixman does with its `pixman_image_create_bits`.

#![allow(clippy::missing_safety_doc)]

mod blit;
mod draw;
mod surface;

use std::cell::RefCell;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use rops::Error;

pub use blit::*;
pub use draw::*;
pub use surface::*;

/// A status code: `ROPS_OK`, or one of the `ROPS_ERR_*` codes.
pub type RopsStatus = i32;

/// Success.
pub const ROPS_OK: RopsStatus = 0;
/// A pointer that must point at an object was null.
pub const ROPS_ERR_NULL_POINTER: RopsStatus = 1;
/// An enum argument held a value the header does not define.
pub const ROPS_ERR_INVALID_ENUM: RopsStatus = 2;
/// A panic inside the library, caught at the boundary (a bug: please report it).
pub const ROPS_ERR_PANIC: RopsStatus = 3;
/// Width or height is zero.
pub const ROPS_ERR_ZERO_SIZE: RopsStatus = 10;
/// Width or height past the library's limit.
pub const ROPS_ERR_TOO_LARGE: RopsStatus = 11;
/// A stride shorter than one row.
pub const ROPS_ERR_STRIDE_TOO_SMALL: RopsStatus = 12;
/// A buffer shorter than the surface it should hold.
pub const ROPS_ERR_BUFFER_TOO_SHORT: RopsStatus = 13;
/// A byte count that overflows.
pub const ROPS_ERR_OVERFLOW: RopsStatus = 14;
/// An allocation failed.
pub const ROPS_ERR_OUT_OF_MEMORY: RopsStatus = 15;
/// Pixel formats that do not match.
pub const ROPS_ERR_FORMAT_MISMATCH: RopsStatus = 16;
/// No conversion between the two formats.
pub const ROPS_ERR_UNSUPPORTED_CONVERSION: RopsStatus = 17;
/// An indexed source drawn on direct colour without a palette.
pub const ROPS_ERR_MISSING_PALETTE: RopsStatus = 18;
/// A source or stipple that is not 1 bit per pixel.
pub const ROPS_ERR_NOT_MONO: RopsStatus = 19;
/// A bit offset that is not a pixel boundary in the first byte.
pub const ROPS_ERR_BAD_BIT_OFFSET: RopsStatus = 20;
/// A rectangle that is empty where one is needed.
pub const ROPS_ERR_EMPTY_RECT: RopsStatus = 21;
/// A sample count other than 1, 2, 4, 8 or 16.
pub const ROPS_ERR_UNSUPPORTED_SAMPLE_COUNT: RopsStatus = 22;
/// A transparent stipple under a mode that reads the source.
pub const ROPS_ERR_TRANSPARENT_STIPPLE: RopsStatus = 23;
/// A write mode outside 0 to 15.
pub const ROPS_ERR_UNKNOWN_ROP: RopsStatus = 24;
/// A mip level of the wrong size.
pub const ROPS_ERR_MIP_LEVEL_SIZE: RopsStatus = 25;
/// An error of a newer library than this header knows.
pub const ROPS_ERR_OTHER: RopsStatus = 99;

/// Why a call failed, before it becomes a code and a message.
pub(crate) enum Fail {
    Null(&'static str),
    Enum(&'static str, u32),
    Lib(Error),
}

impl From<Error> for Fail {
    fn from(e: Error) -> Self {
        Fail::Lib(e)
    }
}

pub(crate) type Result<T> = core::result::Result<T, Fail>;

fn code(e: &Error) -> RopsStatus {
    match e {
        Error::ZeroSize => ROPS_ERR_ZERO_SIZE,
        Error::TooLarge { .. } => ROPS_ERR_TOO_LARGE,
        Error::StrideTooSmall { .. } => ROPS_ERR_STRIDE_TOO_SMALL,
        Error::BufferTooShort { .. } => ROPS_ERR_BUFFER_TOO_SHORT,
        Error::Overflow => ROPS_ERR_OVERFLOW,
        Error::OutOfMemory => ROPS_ERR_OUT_OF_MEMORY,
        Error::FormatMismatch => ROPS_ERR_FORMAT_MISMATCH,
        Error::UnsupportedConversion => ROPS_ERR_UNSUPPORTED_CONVERSION,
        Error::MissingPalette => ROPS_ERR_MISSING_PALETTE,
        Error::NotMono => ROPS_ERR_NOT_MONO,
        Error::BadBitOffset { .. } => ROPS_ERR_BAD_BIT_OFFSET,
        Error::EmptyRect => ROPS_ERR_EMPTY_RECT,
        Error::UnsupportedSampleCount { .. } => ROPS_ERR_UNSUPPORTED_SAMPLE_COUNT,
        Error::TransparentStipple => ROPS_ERR_TRANSPARENT_STIPPLE,
        Error::UnknownRop { .. } => ROPS_ERR_UNKNOWN_ROP,
        Error::MipLevelSize { .. } => ROPS_ERR_MIP_LEVEL_SIZE,
        _ => ROPS_ERR_OTHER,
    }
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_message(msg: String) {
    // A message never holds a NUL (they are written here and in the
    // library's `Display`), but a lost message must not become a panic.
    let c = CString::new(msg).unwrap_or_default();
    LAST_ERROR.with(|m| *m.borrow_mut() = c);
}

/// Runs `f`, turning its error or panic into a status and a message.
pub(crate) fn guard(f: impl FnOnce() -> Result<()>) -> RopsStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => {
            set_message(String::new());
            ROPS_OK
        }
        Ok(Err(Fail::Null(what))) => {
            set_message(format!("{what} is a null pointer"));
            ROPS_ERR_NULL_POINTER
        }
        Ok(Err(Fail::Enum(what, v))) => {
            set_message(format!("{v} is not a value of {what}"));
            ROPS_ERR_INVALID_ENUM
        }
        Ok(Err(Fail::Lib(e))) => {
            set_message(e.to_string());
            code(&e)
        }
        Err(p) => {
            let why = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            set_message(format!("panic inside rasterops (a bug): {why}"));
            ROPS_ERR_PANIC
        }
    }
}

/// The message of the calling thread's last call: empty after success.
/// The string stays valid until the thread's next call into the library.
#[no_mangle]
pub extern "C" fn rops_last_error() -> *const c_char {
    LAST_ERROR.with(|m| m.borrow().as_ptr())
}

/// The library's version, as "major.minor.patch".
#[no_mangle]
pub extern "C" fn rops_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// `p` as a shared reference, or the error naming `what`.
pub(crate) unsafe fn get<'a, T>(p: *const T, what: &'static str) -> Result<&'a T> {
    // SAFETY: the caller passes null or a pointer to a live `T` (an object
    // this library made, or a struct of the header's), as the header says.
    unsafe { p.as_ref() }.ok_or(Fail::Null(what))
}

/// `n` items at `p` as a slice: null is an error unless `n` is 0, and a
/// byte count past `isize::MAX` is an overflow, not undefined behaviour.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &'static str) -> Result<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Fail::Null(what));
    }
    if n.checked_mul(size_of::<T>()).is_none_or(|b| b > isize::MAX as usize) {
        return Err(Fail::Lib(Error::Overflow));
    }
    // SAFETY: non-null, the size fits, and the caller lends `n` items.
    Ok(unsafe { core::slice::from_raw_parts(p, n) })
}

/// A rectangle: `x`, `y` its top-left corner, `w` × `h` pixels.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RopsRect {
    pub x: i32,
    pub y: i32,
    pub w: u32,
    pub h: u32,
}

impl From<RopsRect> for rops::Rect {
    fn from(r: RopsRect) -> Self {
        rops::Rect::new(r.x, r.y, r.w, r.h)
    }
}

impl From<rops::Rect> for RopsRect {
    fn from(r: rops::Rect) -> Self {
        RopsRect {
            x: r.x,
            y: r.y,
            w: r.w,
            h: r.h,
        }
    }
}
