//! Pixel formats: the runtime [`Format`] value and one static type per
//! format.
//!
//! # Raw values
//!
//! Every pixel has a *raw value*, a `u32` holding exactly the bits stored in
//! memory, read in the byte order the format's name gives. Fill colours,
//! plane masks and colour keys are raw values of the format they apply to.
//!
//! | format | bytes in memory, lowest address first | raw value |
//! |---|---|---|
//! | `Index1Msb`, `Index2Msb`, `Index4Msb` | leftmost pixel in the high bits of a byte | the index |
//! | `Index1Lsb`, `Index2Lsb`, `Index4Lsb` | leftmost pixel in the low bits of a byte | the index |
//! | `Index8` | one byte | the index |
//! | `Rgb565Le` / `Rgb565Be` | u16 `rrrrrggggggbbbbb`, little / big endian | the u16 |
//! | `Xrgb1555Le` / `Xrgb1555Be` | u16 `xrrrrrgggggbbbbb`, little / big endian | the u16 |
//! | `Rgb888` | B, G, R | `0x00RRGGBB` |
//! | `Xrgb8888` | B, G, R, X (u32 `0xXXRRGGBB` little endian, DRM's XR24) | `0xXXRRGGBB` |
//! | `Argb8888` | B, G, R, A (DRM's AR24, pixman's a8r8g8b8 on x86) | `0xAARRGGBB` |
//! | `Bgra8888` | A, R, G, B (DRM's BA24: ARGB as a big-endian machine stores it) | `0xBBGGRRAA` |
//! | `Rgba8888` | R, G, B, A, straight alpha (`image::RgbaImage`) | `0xAABBGGRR` |
//! | `Rgba8888Premul` | R, G, B, A, premultiplied (`tiny_skia::Pixmap`) | `0xAABBGGRR` |
//!
//! # Padding bits
//!
//! A Rop works on every stored bit, the X bits of `Xrgb8888` and `Xrgb1555`
//! included, as a hardware blitter works on memory. Format conversions write
//! padding bits as ones. Comparisons (the colour key) look only at
//! [`Format::color_mask`], so padding never decides them.
//!
//! # Alpha
//!
//! `Argb8888`, `Bgra8888` and `Rgba8888` store straight alpha,
//! `Rgba8888Premul` premultiplied alpha. Converting premultiplied to straight
//! divides (rounded to nearest, clamped); straight to premultiplied
//! multiplies (rounded to nearest). Formats without alpha read as opaque and
//! drop alpha on write. Channels narrower than 8 bits widen by bit
//! replication and narrow by rounding to nearest.

use bytemuck::{Pod, Zeroable};

/// A pixel format known at run time. Every operation dispatches on it once
/// per call, to code specialised for the format, never once per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Format {
    /// 1 bpp index, leftmost pixel in bit 7.
    Index1Msb,
    /// 1 bpp index, leftmost pixel in bit 0.
    Index1Lsb,
    /// 2 bpp index, leftmost pixel in bits 7..6.
    Index2Msb,
    /// 2 bpp index, leftmost pixel in bits 1..0.
    Index2Lsb,
    /// 4 bpp index, leftmost pixel in the high nibble.
    Index4Msb,
    /// 4 bpp index, leftmost pixel in the low nibble.
    Index4Lsb,
    /// 8 bpp index.
    Index8,
    /// 16 bpp 5-6-5, little endian.
    Rgb565Le,
    /// 16 bpp 5-6-5, big endian.
    Rgb565Be,
    /// 16 bpp x-5-5-5, little endian.
    Xrgb1555Le,
    /// 16 bpp x-5-5-5, big endian.
    Xrgb1555Be,
    /// 24 bpp, bytes B, G, R.
    Rgb888,
    /// 32 bpp, bytes B, G, R, X.
    Xrgb8888,
    /// 32 bpp, bytes B, G, R, A (straight alpha).
    Argb8888,
    /// 32 bpp, bytes A, R, G, B (straight alpha).
    Bgra8888,
    /// 32 bpp, bytes R, G, B, A (straight alpha).
    Rgba8888,
    /// 32 bpp, bytes R, G, B, A (premultiplied alpha), tiny-skia's layout.
    Rgba8888Premul,
}

impl Format {
    /// Every format, for tests and tools that walk them all.
    pub const ALL: [Format; 17] = [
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

    /// Bits one pixel occupies.
    pub const fn bits_per_pixel(self) -> u32 {
        match self {
            Format::Index1Msb | Format::Index1Lsb => 1,
            Format::Index2Msb | Format::Index2Lsb => 2,
            Format::Index4Msb | Format::Index4Lsb => 4,
            Format::Index8 => 8,
            Format::Rgb565Le | Format::Rgb565Be | Format::Xrgb1555Le | Format::Xrgb1555Be => 16,
            Format::Rgb888 => 24,
            _ => 32,
        }
    }

    /// Bytes per pixel, for formats of whole bytes; `None` for 1, 2, 4 bpp.
    pub const fn bytes_per_pixel(self) -> Option<usize> {
        let b = self.bits_per_pixel();
        if b >= 8 {
            Some((b / 8) as usize)
        } else {
            None
        }
    }

    /// True for the formats of fewer than 8 bits per pixel.
    pub const fn is_packed(self) -> bool {
        self.bits_per_pixel() < 8
    }

    /// True for palette formats (their raw value is an index).
    pub const fn is_indexed(self) -> bool {
        self.bits_per_pixel() <= 8
    }

    /// For packed formats: true when the leftmost pixel sits in the high bits.
    pub const fn msb_first(self) -> bool {
        !matches!(self, Format::Index1Lsb | Format::Index2Lsb | Format::Index4Lsb)
    }

    /// All bits of a raw value.
    pub const fn value_mask(self) -> u32 {
        let b = self.bits_per_pixel();
        if b == 32 {
            u32::MAX
        } else {
            (1u32 << b) - 1
        }
    }

    /// The bits of a raw value that carry colour or alpha: padding bits (the
    /// X of XRGB) are cleared. Comparisons look only at these bits.
    pub const fn color_mask(self) -> u32 {
        match self {
            Format::Xrgb1555Le | Format::Xrgb1555Be => 0x7fff,
            Format::Xrgb8888 => 0x00ff_ffff,
            f => f.value_mask(),
        }
    }

    /// The bits of a raw value that are padding (set to one by conversions).
    pub const fn padding_mask(self) -> u32 {
        self.value_mask() & !self.color_mask()
    }

    /// True when the format stores alpha.
    pub const fn has_alpha(self) -> bool {
        matches!(
            self,
            Format::Argb8888 | Format::Bgra8888 | Format::Rgba8888 | Format::Rgba8888Premul
        )
    }

    /// True when colour channels are stored multiplied by alpha.
    pub const fn is_premultiplied(self) -> bool {
        matches!(self, Format::Rgba8888Premul)
    }

    /// Bytes [`Format::load`] reads and [`Format::store`] writes: the
    /// pixel's bytes, or the one byte that holds a packed pixel.
    pub const fn stored_bytes(self) -> usize {
        match self.bits_per_pixel() {
            16 => 2,
            24 => 3,
            32 => 4,
            _ => 1,
        }
    }

    /// Reads the raw value of a whole-byte pixel from the first
    /// [`Format::stored_bytes`] bytes of `b` (for packed formats, the first
    /// byte as it is); `None` when `b` is shorter.
    ///
    /// ```
    /// use rasterops::Format;
    /// assert_eq!(Format::Rgb565Be.load(&[0xf8, 0x00]), Some(0xf800));
    /// assert_eq!(Format::Rgb888.load(&[1, 2]), None);
    /// ```
    #[inline]
    pub fn load(self, b: &[u8]) -> Option<u32> {
        b.get(..self.stored_bytes()).map(|b| self.load_exact(b))
    }

    /// Writes the raw value of a whole-byte pixel into the first
    /// [`Format::stored_bytes`] bytes of `b`; a shorter `b` is left as it
    /// is and gives [`Error::BufferTooShort`](crate::Error::BufferTooShort).
    ///
    /// # Errors
    ///
    /// [`Error::BufferTooShort`](crate::Error::BufferTooShort) when `b` is
    /// shorter than one pixel.
    #[inline]
    pub fn store(self, raw: u32, b: &mut [u8]) -> Result<(), crate::Error> {
        let (len, needed) = (b.len(), self.stored_bytes());
        let b = b
            .get_mut(..needed)
            .ok_or(crate::Error::BufferTooShort { len, needed })?;
        self.store_exact(raw, b);
        Ok(())
    }

    /// [`Format::load`] of a slice of at least `stored_bytes()` bytes.
    #[inline]
    pub(crate) fn load_exact(self, b: &[u8]) -> u32 {
        match self.bits_per_pixel() {
            8 | 1 | 2 | 4 => b[0] as u32,
            16 => {
                if matches!(self, Format::Rgb565Be | Format::Xrgb1555Be) {
                    u16::from_be_bytes([b[0], b[1]]) as u32
                } else {
                    u16::from_le_bytes([b[0], b[1]]) as u32
                }
            }
            24 => u32::from_le_bytes([b[0], b[1], b[2], 0]),
            _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        }
    }

    /// [`Format::store`] into a slice of at least `stored_bytes()` bytes.
    #[inline]
    pub(crate) fn store_exact(self, raw: u32, b: &mut [u8]) {
        match self.bits_per_pixel() {
            8 | 1 | 2 | 4 => b[0] = raw as u8,
            16 => {
                let v = raw as u16;
                let bytes = if matches!(self, Format::Rgb565Be | Format::Xrgb1555Be) {
                    v.to_be_bytes()
                } else {
                    v.to_le_bytes()
                };
                b[..2].copy_from_slice(&bytes);
            }
            24 => b[..3].copy_from_slice(&raw.to_le_bytes()[..3]),
            _ => b[..4].copy_from_slice(&raw.to_le_bytes()),
        }
    }

    /// Converts a raw value of a direct-colour format to straight
    /// `0xAARRGGBB`. Indexed formats need a palette: see
    /// [`Format::to_argb_with_palette`].
    ///
    /// ```
    /// use rasterops::Format;
    /// assert_eq!(Format::Rgb565Le.to_argb(0xf800), 0xffff0000);
    /// ```
    pub fn to_argb(self, raw: u32) -> u32 {
        match self {
            Format::Rgb565Le | Format::Rgb565Be => {
                let r = widen5((raw >> 11) & 31);
                let g = widen6((raw >> 5) & 63);
                let b = widen5(raw & 31);
                0xff00_0000 | r << 16 | g << 8 | b
            }
            Format::Xrgb1555Le | Format::Xrgb1555Be => {
                let r = widen5((raw >> 10) & 31);
                let g = widen5((raw >> 5) & 31);
                let b = widen5(raw & 31);
                0xff00_0000 | r << 16 | g << 8 | b
            }
            Format::Rgb888 | Format::Xrgb8888 => 0xff00_0000 | (raw & 0x00ff_ffff),
            Format::Argb8888 => raw,
            Format::Bgra8888 => raw.swap_bytes(),
            Format::Rgba8888 => abgr_to_argb(raw),
            Format::Rgba8888Premul => demultiply(abgr_to_argb(raw)),
            // Indexed: the index as a grey level, so that a palette-less
            // conversion still shows something meaningful.
            f => {
                let max = f.value_mask();
                let g = (raw & max) * 255 / max;
                0xff00_0000 | g << 16 | g << 8 | g
            }
        }
    }

    /// Like [`Format::to_argb`], with indexed formats looked up in
    /// `palette` (straight `0xAARRGGBB` entries). An index past the end of
    /// the palette reads as opaque black.
    pub fn to_argb_with_palette(self, raw: u32, palette: &[u32]) -> u32 {
        if self.is_indexed() {
            palette
                .get((raw & self.value_mask()) as usize)
                .copied()
                .unwrap_or(0xff00_0000)
        } else {
            self.to_argb(raw)
        }
    }

    /// Converts straight `0xAARRGGBB` to a raw value of a direct-colour
    /// format (padding bits set). For indexed formats returns `None`.
    ///
    /// ```
    /// use rasterops::Format;
    /// assert_eq!(Format::Xrgb8888.from_argb(0x80123456), Some(0xff123456));
    /// ```
    pub fn from_argb(self, argb: u32) -> Option<u32> {
        let a = argb >> 24;
        let r = (argb >> 16) & 255;
        let g = (argb >> 8) & 255;
        let b = argb & 255;
        Some(match self {
            Format::Rgb565Le | Format::Rgb565Be => narrow(r, 31) << 11 | narrow(g, 63) << 5 | narrow(b, 31),
            Format::Xrgb1555Le | Format::Xrgb1555Be => {
                0x8000 | narrow(r, 31) << 10 | narrow(g, 31) << 5 | narrow(b, 31)
            }
            Format::Rgb888 => argb & 0x00ff_ffff,
            Format::Xrgb8888 => argb | 0xff00_0000,
            Format::Argb8888 => argb,
            Format::Bgra8888 => argb.swap_bytes(),
            Format::Rgba8888 => a << 24 | b << 16 | g << 8 | r,
            Format::Rgba8888Premul => {
                let m = |c: u32| (c * a + 127) / 255;
                a << 24 | m(b) << 16 | m(g) << 8 | m(r)
            }
            _ => return None,
        })
    }
}

impl Format {
    /// The stored channels of a direct-colour raw value as `[R, G, B, A]`
    /// bytes, without alpha conversion (a premultiplied pixel stays
    /// premultiplied): what blending works on. Narrow channels widen by bit
    /// replication; formats without alpha read A = 255. Indexed formats
    /// give the index in all four.
    #[inline]
    pub fn channels(self, raw: u32) -> [u8; 4] {
        let argb = match self {
            Format::Rgba8888Premul => abgr_to_argb(raw),
            f if f.is_indexed() => {
                let i = raw & 0xff;
                i << 24 | i << 16 | i << 8 | i
            }
            f => f.to_argb(raw),
        };
        [(argb >> 16) as u8, (argb >> 8) as u8, argb as u8, (argb >> 24) as u8]
    }

    /// The raw value of stored channels `[R, G, B, A]` (the inverse of
    /// [`Format::channels`]): narrow channels round to nearest, padding bits
    /// are ones, formats without alpha drop it. Indexed formats store R.
    #[inline]
    pub fn from_channels(self, c: [u8; 4]) -> u32 {
        // The 32-bit byte formats from the channels as one word (R in its
        // low byte), by rotations and masks: lane-wide operations, so that
        // the colour loops vectorise (a byte swap, `from_argb`'s BGRA, has
        // no SSE2 or NEON lane form). The values `from_argb` gives.
        let rgba = u32::from_le_bytes(c);
        match self {
            Format::Rgba8888 | Format::Rgba8888Premul => return rgba,
            Format::Bgra8888 => return rgba.rotate_left(8),
            Format::Argb8888 => return abgr_to_argb(rgba),
            Format::Xrgb8888 => return abgr_to_argb(rgba) | 0xff00_0000,
            _ => {}
        }
        let argb = (c[3] as u32) << 24 | (c[0] as u32) << 16 | (c[1] as u32) << 8 | c[2] as u32;
        match self {
            f if f.is_indexed() => c[0] as u32 & f.value_mask(),
            f => f.from_argb(argb).unwrap_or(0),
        }
    }
}

#[inline]
const fn widen5(c: u32) -> u32 {
    c << 3 | c >> 2
}

#[inline]
const fn widen6(c: u32) -> u32 {
    c << 2 | c >> 4
}

/// Rounds `c / 255 * max` to nearest.
#[inline]
const fn narrow(c: u32, max: u32) -> u32 {
    (c * max + 127) / 255
}

#[inline]
const fn abgr_to_argb(v: u32) -> u32 {
    (v & 0xff00_ff00) | (v & 0xff) << 16 | (v >> 16) & 0xff
}

/// Premultiplied ARGB to straight, rounded to nearest, clamped (a
/// premultiplied channel above alpha is not valid and saturates).
#[inline]
fn demultiply(argb: u32) -> u32 {
    let a = argb >> 24;
    if a == 0 {
        return 0;
    }
    if a == 255 {
        return argb;
    }
    let d = |c: u32| ((c * 255 + a / 2) / a).min(255);
    a << 24 | d((argb >> 16) & 255) << 16 | d((argb >> 8) & 255) << 8 | d(argb & 255)
}

/// A format known at compile time: the static twin of a [`Format`] value.
pub trait PixelFormat: Copy + 'static {
    /// The runtime value of this format.
    const FORMAT: Format;
}

/// A whole-byte pixel type that can be cast from a surface's bytes with
/// bytemuck (alignment 1, so any byte offset casts).
pub trait Pixel: PixelFormat + Pod {
    /// The raw value (see the module docs).
    fn raw(self) -> u32;
    /// A pixel from its raw value; bits above the format's width are dropped.
    fn from_raw(raw: u32) -> Self;
}

macro_rules! packed_format {
    ($($(#[$m:meta])* $name:ident),*) => {$(
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
        pub struct $name;
        impl PixelFormat for $name {
            const FORMAT: Format = Format::$name;
        }
    )*};
}

packed_format!(
    /// Static marker of [`Format::Index1Msb`] (sub-byte: no pixel value type).
    Index1Msb,
    /// Static marker of [`Format::Index1Lsb`].
    Index1Lsb,
    /// Static marker of [`Format::Index2Msb`].
    Index2Msb,
    /// Static marker of [`Format::Index2Lsb`].
    Index2Lsb,
    /// Static marker of [`Format::Index4Msb`].
    Index4Msb,
    /// Static marker of [`Format::Index4Lsb`].
    Index4Lsb
);

macro_rules! byte_pixel {
    ($($(#[$m:meta])* $name:ident, $n:literal;)*) => {$(
        $(#[$m])*
        #[repr(transparent)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Pod, Zeroable)]
        pub struct $name(pub [u8; $n]);
        impl PixelFormat for $name {
            const FORMAT: Format = Format::$name;
        }
        impl Pixel for $name {
            #[inline]
            fn raw(self) -> u32 {
                Format::$name.load_exact(&self.0)
            }
            #[inline]
            fn from_raw(raw: u32) -> Self {
                let mut b = [0u8; $n];
                Format::$name.store_exact(raw, &mut b);
                $name(b)
            }
        }
    )*};
}

byte_pixel!(
    /// An 8 bpp palette index.
    Index8, 1;
    /// A 5-6-5 pixel stored little endian.
    Rgb565Le, 2;
    /// A 5-6-5 pixel stored big endian.
    Rgb565Be, 2;
    /// An x-5-5-5 pixel stored little endian.
    Xrgb1555Le, 2;
    /// An x-5-5-5 pixel stored big endian.
    Xrgb1555Be, 2;
    /// A 24 bpp pixel, bytes B, G, R.
    Rgb888, 3;
    /// A 32 bpp pixel, bytes B, G, R, X.
    Xrgb8888, 4;
    /// A 32 bpp pixel, bytes B, G, R, A.
    Argb8888, 4;
    /// A 32 bpp pixel, bytes A, R, G, B.
    Bgra8888, 4;
    /// A 32 bpp pixel, bytes R, G, B, A, straight alpha.
    Rgba8888, 4;
    /// A 32 bpp pixel, bytes R, G, B, A, premultiplied alpha.
    Rgba8888Premul, 4;
);
