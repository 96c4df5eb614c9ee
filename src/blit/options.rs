//! The options of a blit and of mono expansion: colour keys, the walk
//! order, brushes, plane masks.

use crate::{Rop, Surface};

/// Which colour a colour key is compared with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum KeyRule {
    /// Skip destination pixels whose *source* pixel equals the key, the key
    /// being a raw value of the source format (SDL's `SDL_SetColorKey`).
    Source,
    /// Skip destination pixels whose *Rop result* equals the key, the key
    /// being a raw value of the destination format (the transparent blits of
    /// emulated Cirrus Logic blitters).
    Result,
}

/// A transparent colour for [`copy`](super::copy). Only [`Format::color_mask`](crate::Format::color_mask) bits take
/// part in the comparison: padding bits never decide it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ColorKey {
    /// The raw value that is transparent.
    pub value: u32,
    /// What it is compared against.
    pub rule: KeyRule,
    /// The bits compared (a raw value of the compared format; all ones
    /// compares every colour bit): Cirrus' transparent-colour mask
    /// (GR38/39), where a 0 bit matches whatever the pixel holds.
    pub mask: u32,
}

/// Options of a source-to-destination block transfer.
///
/// ```
/// use rasterops::{BlitOptions, Rop};
/// let o = BlitOptions::new().rop(Rop::XOR).plane_mask(0x00ff_ffff);
/// assert_eq!(o.rop, Rop::XOR);
/// ```
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct BlitOptions<'a> {
    /// The write mode (default [`Rop::COPY`]).
    pub rop: Rop,
    /// Plane (write) mask, a raw value of the destination format: bits that
    /// are zero keep the destination (default all ones).
    pub plane_mask: u32,
    /// Transparent colour, if any.
    pub color_key: Option<ColorKey>,
    /// Palette (straight `0xAARRGGBB`) for an indexed source blitted to
    /// direct colour.
    pub palette: Option<&'a [u32]>,
    /// The order in which overlapping source and destination bytes are
    /// walked ([`Walk`]); `Memmove` unless set.
    pub walk: Walk,
}

/// How a copy whose source and destination share bytes reads them.
///
/// The default, `Memmove`, is what every other operation does: the result
/// is as if the whole source were read before anything is written.
/// Blitter hardware (the Cirrus GD54xx among it) instead walks memory in
/// address order, one byte after the other, reading bytes the copy itself
/// has already written: copying a row one byte onto itself replicates its
/// first byte. `Forward` walks rows top to bottom and bytes left to right,
/// `Backward` bottom to top and right to left (a chip's backward blit,
/// given here by its top-left corner like any other).
///
/// ```
/// use rasterops::{blit::Walk, BlitOptions, Format, Rect, Surface};
/// let mut row = Surface::from_bytes(vec![7u8, 1, 2, 3, 4, 5], 6, 1, 6, Format::Index8)?;
/// let o = BlitOptions::new().walk(Walk::Forward);
/// row.copy_within(Rect::new(0, 0, 5, 1), 1, 0, &o)?;
/// assert_eq!(row.bytes(), &[7, 7, 7, 7, 7, 7]); // the chip's fill
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// Walks apply to copies and two-operand modes between surfaces of one
/// format with whole-byte pixels, under any plane mask; other operations,
/// and walks over bytes that do not overlap, give the `Memmove` result
/// (which is then the same). Without a colour key the walk goes a byte at
/// a time; with one, a pixel at a time (a chip must have a pixel's whole
/// result to compare it): each pixel's source and destination bytes are
/// read, the result compared, and the pixel written unless transparent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Walk {
    /// As if the whole source were read first.
    #[default]
    Memmove,
    /// Increasing addresses, reading what was just written.
    Forward,
    /// Decreasing addresses, reading what was just written.
    Backward,
}

impl Default for BlitOptions<'_> {
    fn default() -> Self {
        BlitOptions {
            rop: Rop::COPY,
            plane_mask: u32::MAX,
            color_key: None,
            palette: None,
            walk: Walk::Memmove,
        }
    }
}

impl<'a> BlitOptions<'a> {
    /// Copy mode, every plane, no key.
    pub fn new() -> Self {
        Self::default()
    }
    /// With this mode.
    #[must_use]
    pub fn rop(mut self, rop: Rop) -> Self {
        self.rop = rop;
        self
    }
    /// With this plane mask.
    #[must_use]
    pub fn plane_mask(mut self, mask: u32) -> Self {
        self.plane_mask = mask;
        self
    }
    /// With this colour key.
    #[must_use]
    pub fn color_key(mut self, value: u32, rule: KeyRule) -> Self {
        self.color_key = Some(ColorKey {
            value,
            rule,
            mask: u32::MAX,
        });
        self
    }
    /// With a colour key that compares only the bits set in `mask`: a
    /// pixel is transparent when `pixel & mask == value & mask`.
    ///
    /// ```
    /// use rasterops::{blit, BlitOptions, Format, KeyRule, Rect, Surface};
    /// let src = Surface::from_bytes(vec![0x12u8, 0x34, 0x1f], 3, 1, 3, Format::Index8)?;
    /// let mut dst = Surface::from_bytes(vec![0u8; 3], 3, 1, 3, Format::Index8)?;
    /// // Only the high nibble is compared: 0x12 and 0x1f are transparent.
    /// let o = BlitOptions::new().color_key_masked(0x10, 0xf0, KeyRule::Source);
    /// blit::copy(&src, src.bounds(), &mut dst, 0, 0, &o)?;
    /// assert_eq!(dst.bytes(), &[0, 0x34, 0]);
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    #[must_use]
    pub fn color_key_masked(mut self, value: u32, mask: u32, rule: KeyRule) -> Self {
        self.color_key = Some(ColorKey { value, rule, mask });
        self
    }
    /// With this palette.
    #[must_use]
    pub fn palette(mut self, palette: &'a [u32]) -> Self {
        self.palette = Some(palette);
        self
    }
    /// With this walk order for overlapping bytes ([`Walk`]).
    #[must_use]
    pub fn walk(mut self, walk: Walk) -> Self {
        self.walk = walk;
        self
    }
}

/// A pattern for [`Surface::fill_pattern`] and [`copy_rop3`](super::copy_rop3): a solid
/// colour, or a surface of any size and format tiled from an origin.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum Brush<'a> {
    /// A raw value of the destination format.
    Solid(u32),
    /// A tile: destination pixel `(x, y)` takes tile pixel
    /// `((x - origin.0) mod w, (y - origin.1) mod h)`, as X11's tile origin.
    Tile {
        /// The tile, converted to the destination format once per call.
        tile: crate::SurfaceRef<'a>,
        /// Destination point where tile pixel (0, 0) lies.
        origin: (i32, i32),
        /// Palette for an indexed tile drawn on direct colour.
        palette: Option<&'a [u32]>,
    },
    /// A tile in raw memory, which may share bytes with the destination (a
    /// chip's pattern in video memory): as `Tile`, read into the
    /// destination's format once, before anything is written. A tile in
    /// any other storage is a `Tile` of its [`Surface::view`].
    ///
    /// ```
    /// use rasterops::{Brush, Format, RawBytes, Rect, Rop3, Surface};
    /// let mut vram = vec![0u8; 64];
    /// vram[..4].copy_from_slice(&[1, 2, 3, 4]); // a 2x2 pattern at 0
    /// // SAFETY: `vram` outlives both views and is not otherwise used
    /// // while they are.
    /// let raw = unsafe { RawBytes::new(vram.as_mut_ptr(), vram.len()) };
    /// let tile = Surface::from_bytes(raw, 2, 2, 2, Format::Index8)?;
    /// let mut screen = Surface::from_bytes(raw, 8, 8, 8, Format::Index8)?;
    /// let brush = Brush::RawTile { tile, origin: (0, 0), palette: None };
    /// // The fill overwrites the pattern itself: it was read first.
    /// screen.fill_pattern(Rect::new(0, 0, 4, 2), &brush, Rop3::PATCOPY, !0)?;
    /// assert_eq!(&vram[..4], &[1, 2, 1, 2]);
    /// assert_eq!(&vram[8..12], &[3, 4, 3, 4]);
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    RawTile {
        /// The tile.
        tile: Surface<crate::RawBytes<'a>>,
        /// Destination point where tile pixel (0, 0) lies.
        origin: (i32, i32),
        /// Palette for an indexed tile drawn on direct colour.
        palette: Option<&'a [u32]>,
    },
    /// A 1 bpp stipple tiled from `origin` like a tile: `fg` where its bit
    /// is 1, and `bg` where it is 0, or, with `bg` `None`, nothing there
    /// (X11's FillOpaqueStippled and FillStippled, a chip's 8×8 mono
    /// pattern), without a destination-sized bitmap. A transparent stipple
    /// needs a mode of the pattern and the destination alone
    /// ([`Surface::fill_pattern`]); a ternary blit takes opaque ones.
    ///
    /// ```
    /// use rasterops::{Brush, Format, Rect, Rop3, Surface};
    /// let bits = [0b1010_0000u8, 0b0101_0000];
    /// let stipple = Surface::from_bytes(&bits[..], 4, 2, 1, Format::Index1Msb)?;
    /// let mut s = Surface::new(8, 2, Format::Index8)?;
    /// let brush = Brush::Stipple { bits: stipple, fg: 7, bg: None, origin: (0, 0) };
    /// s.fill_pattern(Rect::new(0, 0, 8, 2), &brush, Rop3::PATCOPY, !0)?;
    /// assert_eq!(s.bytes(), &[7, 0, 7, 0, 7, 0, 7, 0, 0, 7, 0, 7, 0, 7, 0, 7]);
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    Stipple {
        /// The bits (a 1 bpp surface of any size).
        bits: crate::SurfaceRef<'a>,
        /// Raw value where a bit is 1.
        fg: u32,
        /// Raw value where a bit is 0, or `None` to leave those pixels.
        bg: Option<u32>,
        /// Destination point where stipple pixel (0, 0) lies.
        origin: (i32, i32),
    },
}

/// Options of a mono colour expansion ([`expand_mono`](super::expand_mono)), built like
/// [`BlitOptions`]:
///
/// ```
/// use rasterops::{MonoOptions, Rop};
/// let o = MonoOptions::opaque(0xffffff, 0).rop(Rop::XOR).plane_mask(0xff00ff).invert_source(true);
/// assert_eq!((o.fg, o.bg, o.rop, o.plane_mask, o.invert_source), (0xffffff, Some(0), Rop::XOR, 0xff00ff, true));
/// ```
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct MonoOptions {
    /// Raw value (destination format) drawn where the source bit is 1.
    pub fg: u32,
    /// Raw value drawn where the bit is 0, or `None` for a transparent
    /// background (only the set bits are written).
    pub bg: Option<u32>,
    /// The write mode applied to the expanded colour.
    pub rop: Rop,
    /// Plane mask (destination raw value).
    pub plane_mask: u32,
    /// Complement every source bit before expanding it (Cirrus Logic's
    /// colour-expansion inversion, `BLTMODEEXT` bit 1): `fg` is drawn where
    /// the stored bit is 0, and `bg` (or nothing) where it is 1. The chip
    /// draws its *background* colour in transparent inverted mode: pass
    /// that colour as `fg`.
    pub invert_source: bool,
}

impl MonoOptions {
    /// Foreground on a transparent background, copy mode.
    pub fn transparent(fg: u32) -> Self {
        MonoOptions {
            fg,
            bg: None,
            rop: Rop::COPY,
            plane_mask: u32::MAX,
            invert_source: false,
        }
    }
    /// `fg` where a bit is 1 and `bg` where it is 0 (`None`: left as it
    /// is), copy mode: [`MonoOptions::opaque`] or
    /// [`MonoOptions::transparent`] from a value.
    pub const fn new(fg: u32, bg: Option<u32>) -> Self {
        MonoOptions {
            fg,
            bg,
            rop: Rop::COPY,
            plane_mask: u32::MAX,
            invert_source: false,
        }
    }
    /// Foreground and background, copy mode.
    pub fn opaque(fg: u32, bg: u32) -> Self {
        MonoOptions {
            bg: Some(bg),
            ..Self::transparent(fg)
        }
    }
    /// The write mode applied to the expanded colour.
    #[must_use]
    pub fn rop(mut self, rop: Rop) -> Self {
        self.rop = rop;
        self
    }
    /// The planes written (destination raw value).
    #[must_use]
    pub fn plane_mask(mut self, mask: u32) -> Self {
        self.plane_mask = mask;
        self
    }
    /// Complement the source bits first ([`MonoOptions::invert_source`]).
    #[must_use]
    pub fn invert_source(mut self, invert: bool) -> Self {
        self.invert_source = invert;
        self
    }
}
