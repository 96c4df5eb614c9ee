//! The one error type of the crate.

use core::fmt;

/// What was wrong with a request. Drawing never fails for geometry (it
/// clips); errors come from describing memory or from impossible
/// combinations of formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// Width or height is zero.
    ZeroSize,
    /// Width or height is above [`crate::MAX_DIMENSION`].
    TooLarge {
        /// The width that was asked for.
        width: u32,
        /// The height that was asked for.
        height: u32,
    },
    /// The stride is smaller than the bytes one row needs.
    StrideTooSmall {
        /// The stride that was given, in bytes.
        stride: usize,
        /// The smallest stride that holds one row.
        min: usize,
    },
    /// The buffer is shorter than `(height - 1) * stride + row_bytes`.
    BufferTooShort {
        /// Bytes given.
        len: usize,
        /// Bytes needed.
        needed: usize,
    },
    /// A byte count does not fit in `usize` (or `isize`, for allocation).
    Overflow,
    /// The allocator refused an owned surface.
    OutOfMemory,
    /// The operation needs a format it was not given (for example a typed
    /// row of another pixel type).
    FormatMismatch,
    /// No blit converts between these two formats (direct colour to an
    /// indexed format, for example).
    UnsupportedConversion,
    /// An indexed source is converted to direct colour and no palette was
    /// given.
    MissingPalette,
    /// A mono colour expansion was given a source that is not 1 bpp.
    NotMono,
    /// A bit offset that is not a pixel boundary inside the first byte
    /// (packed formats), or not zero (whole-byte formats).
    BadBitOffset {
        /// The offset that was given.
        bit_offset: u8,
    },
    /// A sub-rectangle view was asked for a rectangle that is empty after
    /// clipping.
    EmptyRect,
    /// A multisample count other than 1, 2, 4, 8 or 16.
    UnsupportedSampleCount {
        /// The count that was given.
        samples: u32,
    },
    /// A transparent stipple brush with a mode that reads the source (it
    /// has no colour where its bits are 0 to combine).
    TransparentStipple,
    /// A number that names no write mode (`Rop` codes are 0 to 15).
    UnknownRop {
        /// The number that was given.
        code: u32,
    },
    /// A mip level that is not the size the chain asks for there (half
    /// the one before, rounding down, at least 1), or one past 1×1.
    MipLevelSize {
        /// Its place in the chain (0 is the base level).
        level: usize,
        /// The size it should have: `(0, 0)` past the 1×1 level.
        expected: (u32, u32),
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::ZeroSize => write!(f, "surface width or height is zero"),
            Error::TooLarge { width, height } => write!(
                f,
                "surface {width}x{height} exceeds the maximum dimension {}",
                crate::MAX_DIMENSION
            ),
            Error::StrideTooSmall { stride, min } => {
                write!(f, "stride {stride} is smaller than one row ({min} bytes)")
            }
            Error::BufferTooShort { len, needed } => {
                write!(
                    f,
                    "buffer of {len} bytes is shorter than the {needed} bytes the surface needs"
                )
            }
            Error::Overflow => write!(f, "byte count overflows usize"),
            Error::OutOfMemory => write!(f, "allocation failed"),
            Error::FormatMismatch => write!(f, "pixel format does not match"),
            Error::UnsupportedConversion => write!(f, "no conversion between these formats"),
            Error::MissingPalette => write!(f, "indexed source needs a palette"),
            Error::NotMono => write!(f, "source is not a 1 bpp format"),
            Error::BadBitOffset { bit_offset } => {
                write!(f, "bit offset {bit_offset} is not a pixel boundary in the first byte")
            }
            Error::EmptyRect => write!(f, "rectangle is empty after clipping"),
            Error::UnsupportedSampleCount { samples } => {
                write!(f, "{samples} samples per pixel: 1, 2, 4, 8 or 16 are supported")
            }
            Error::TransparentStipple => {
                write!(
                    f,
                    "a transparent stipple needs a mode of the pattern and the destination only"
                )
            }
            Error::UnknownRop { code } => write!(f, "{code} is not a write mode (0 to 15)"),
            Error::MipLevelSize {
                level,
                expected: (0, 0),
            } => {
                write!(f, "mip level {level} follows the 1x1 level")
            }
            Error::MipLevelSize {
                level,
                expected: (w, h),
            } => write!(f, "mip level {level} should be {w}x{h}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for Error {}
