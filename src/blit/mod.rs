//! Block transfers: copy, fill, pattern fill, mono colour expansion, colour
//! key, under any [`Rop`] or [`Rop3`] and a plane mask.
//!
//! Every operation is one `Job` for one engine, in three parts: the
//! *plan* (`plan.rs`) looks at the clipped job once (operands, overlap,
//! conversion) and picks one strategy from a table of fast paths
//! (`rows.rs`) with the general row loop (`general.rs`) as the fallback;
//! the general loop fetches source and pattern rows in the destination's
//! format and alignment and a writer hands each row to the byte kernels of
//! `src/kernel.rs`. That is where every pixel of a blit is written.
//! A plain copy (copy mode, every plane, no key, one whole-byte format)
//! takes the plan's lean entry, `plan::plain_copy`: the same rows and the
//! same overlap rule, without building a plan (a plain fill likewise,
//! `plan::plain_fill`). Packed rows of at most 16
//! bytes are one 128-bit number each (`narrow.rs`); longer ones, with
//! AVX-512, are 64-byte chunks whose edges are lane masks (`masked.rs`).
//!
//! Semantics, per pixel: `d' = (f(p, s, d) & m) | (d & !m)`, where `m` is
//! the plane mask (a raw value of the destination format) and `f` the Rop.

use alloc::vec;
use alloc::vec::Vec;

use crate::plane::{Plane, PlaneMut};
use crate::surface::{Storage, StorageMut};
use crate::{clip_blit, Error, Format, Rect, Rop, Rop3, Surface};

/// `$rows.$method::<{ $conv(code) }, MSB>()` for the mode's code and
/// bit order `$msb`: one monomorphised loop per mode, the mode a constant
/// (`$conv` maps the code to what the loop takes, as a const fn); `$other`
/// for codes past 15, which no `Rop` has.
#[cfg(rasterops_x86)]
macro_rules! by_mode {
    ($rop:expr, $msb:expr, $rows:ident . $method:ident, $conv:path, $other:expr) => {
        by_mode!(@ $rop, $msb, $rows.$method, $conv, $other; 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15)
    };
    (@ $rop:expr, $msb:expr, $rows:ident . $method:ident, $conv:path, $other:expr; $($code:literal)*) => {
        match ($rop.code(), $msb) {
            $(
                ($code, true) => $rows.$method::<{ $conv($code) }, true>(),
                ($code, false) => $rows.$method::<{ $conv($code) }, false>(),
            )*
            _ => $other,
        }
    };
}

mod general;
mod memory;
mod packed;
mod plan;
mod rows;
mod shared;

pub use shared::{copy_in, copy_rop3_in, expand_mono_in, Region};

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

/// A transparent colour for [`copy`]. Only [`Format::color_mask`] bits take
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

/// A pattern for [`Surface::fill_pattern`] and [`copy_rop3`]: a solid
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

/// Options of a mono colour expansion ([`expand_mono`]), built like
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

enum Source<'a> {
    None,
    Solid(u32),
    Surface {
        plane: Plane,
        x: u32,
        y: u32,
        palette: Option<&'a [u32]>,
    },
    Mono {
        plane: Plane,
        x: u32,
        y: u32,
        fg: u32,
        bg: Option<u32>,
    },
}

enum Pattern {
    None,
    Solid(u32),
    /// A tile in the destination format, rows of `stride` bytes, bit offset 0.
    Tile {
        data: Vec<u8>,
        w: u32,
        h: u32,
        stride: usize,
        ox: i32,
        oy: i32,
    },
}

struct Job<'a> {
    dst: PlaneMut,
    /// Destination rectangle, already inside `dst`.
    rect: Rect,
    src: Source<'a>,
    pat: Pattern,
    rop: Rop3,
    plane_mask: u32,
    key: Option<ColorKey>,
    walk: Walk,
}

#[cfg(feature = "std")]
std::thread_local! {
    static FAST_PATHS: core::cell::Cell<bool> = const { core::cell::Cell::new(true) };
}

/// Whether the plan may pick a fast path on this thread.
fn fast_paths_enabled() -> bool {
    #[cfg(feature = "std")]
    return FAST_PATHS.with(|f| f.get());
    #[cfg(not(feature = "std"))]
    true
}

/// Runs `f` with every blit fast path switched off on this thread, so that
/// each operation takes the general row loop (pixman's `PIXMAN_DISABLE`
/// in spirit): for differential tests of the fast paths against it.
#[doc(hidden)]
#[cfg(feature = "std")]
pub fn with_general_path<R>(f: impl FnOnce() -> R) -> R {
    let before = FAST_PATHS.with(|c| c.replace(false));
    let r = f();
    FAST_PATHS.with(|c| c.set(before));
    r
}

/// Runs one job: its plan, then the strategy the plan picks.
fn run(job: Job<'_>) -> Result<(), Error> {
    let mut plan = plan::Plan::new(job);
    if !plan.writes {
        return Ok(());
    }
    plan.prepare()?;
    let (rect, dst) = (plan.rect, &plan.dst);
    match (plan.strategy(), &plan.src) {
        (plan::Strategy::MonoDirect, Source::Mono { plane, x, y, fg, bg }) => {
            crate::route::taken("blit:mono_direct");
            rows::mono_direct(dst, rect, plane, *x, *y, *fg, *bg)
        }
        (plan::Strategy::SameFormat(r), Source::Surface { plane, x, y, .. }) => {
            crate::route::taken("blit:same_format");
            rows::same_format_rows(dst, rect, plane, *x, *y, r, plan.overlap, plan.bottom_up)
        }
        (plan::Strategy::Solid(Rop::COPY), Source::Solid(v)) if dst.format.bytes_per_pixel().is_some() => {
            crate::route::taken("blit:fill");
            rows::fill(dst, rect, *v)
        }
        (plan::Strategy::Solid(r), Source::Solid(v)) => {
            crate::route::taken("blit:solid_rows");
            let row = repeated_row(dst.format, *v, dst.span(rect.x as u32, rect.y as u32, rect.w).2);
            rows::solid_rows(dst, rect, r, &row)
        }
        (plan::Strategy::Packed(r), Source::Surface { plane, x, y, .. }) => {
            crate::route::taken("blit:packed");
            packed::packed_rows(dst, rect, plane, *x, *y, r)
        }
        (plan::Strategy::Permute(t), Source::Surface { plane, x, y, .. }) => {
            crate::route::taken("blit:permute");
            rows::permuted_rows(dst, rect, plane, *x, *y, t)
        }
        (plan::Strategy::Walked(r, forward), Source::Surface { plane, x, y, .. }) => {
            crate::route::taken("blit:walked");
            rows::walked_rows(dst, rect, plane, *x, *y, r, plan.plane_mask, plan.key, forward)
        }
        _ => {
            crate::route::taken("blit:general");
            general::run(&plan)
        }
    }
    Ok(())
}

/// A row where every pixel holds `raw`, `n` bytes long (packed formats
/// replicate the value across each byte).
fn repeated_row(format: Format, raw: u32, n: usize) -> Vec<u8> {
    let mut row = vec![0u8; n];
    match format.bytes_per_pixel() {
        Some(bpp) => {
            let mut px = [0u8; 4];
            format.store_exact(raw, &mut px);
            for c in row.chunks_exact_mut(bpp) {
                c.copy_from_slice(&px[..bpp]);
            }
        }
        None => {
            let bpp = format.bits_per_pixel();
            let v = (raw & format.value_mask()) as u8;
            let mut b = 0u8;
            for i in 0..8 / bpp {
                b |= v << (i * bpp);
            }
            row.fill(b);
        }
    }
    row
}

/// Writes `n` pixels of a tile row, starting at tile column `px0` and
/// wrapping, into `out` from stream bit `phase`.
fn tile_into(fmt: Format, tile_row: &[u8], pw: usize, px0: usize, out: &mut [u8], phase: usize, n: usize) {
    match fmt.bytes_per_pixel() {
        Some(b) => {
            // Whole pixels: copy runs of the tile row.
            let mut done = 0;
            let mut px = px0;
            while done < n {
                let run = (pw - px).min(n - done);
                out[done * b..(done + run) * b].copy_from_slice(&tile_row[px * b..(px + run) * b]);
                done += run;
                px = 0;
            }
        }
        None => {
            for i in 0..n {
                let v = crate::packed::get(fmt, tile_row, 0, (px0 + i) % pw);
                crate::packed::set(fmt, out, phase as u8, i, v);
            }
        }
    }
}

fn src_source<S: Storage>(src: &Surface<S>, r: Rect) -> (Plane, u32, u32) {
    (src.plane(), r.x as u32, r.y as u32)
}

/// Copies `src_rect` of `src` to `(dst_x, dst_y)` of `dst` under
/// `opts`: Rop, plane mask, colour key and the palette of an indexed
/// source. Formats are converted as [`crate::format`] describes. Both
/// rectangles are clipped to their surfaces; an empty result does nothing.
///
/// The two surfaces may share memory ([`crate::RawBytes`] views of one
/// buffer): the engine compares the addresses and copies as `memmove`
/// does.
///
/// ```
/// use rasterops::{blit, BlitOptions, Format, Rect, Rop, Surface};
/// let mut a = Surface::new(8, 8, Format::Xrgb8888)?;
/// let mut b = Surface::new(8, 8, Format::Xrgb8888)?;
/// a.fill(Rect::new(0, 0, 8, 8), 0x00ff00ff);
/// b.fill(Rect::new(0, 0, 8, 8), 0x00ffff00);
/// blit::copy(&a, Rect::new(0, 0, 4, 4), &mut b, 2, 2, &BlitOptions::new().rop(Rop::XOR))?;
/// assert_eq!(b.pixel(2, 2), Some(0x0000ffff));
/// assert_eq!(b.pixel(0, 0), Some(0x00ffff00));
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// # Errors
///
/// [`Error::UnsupportedConversion`] for a pair of formats no blit converts
/// between (direct colour to indexed, for example), [`Error::MissingPalette`]
/// for an indexed source drawn on direct colour without a palette; reported
/// even when clipping leaves nothing to copy.
pub fn copy<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    dst_x: i32,
    dst_y: i32,
    opts: &BlitOptions<'_>,
) -> Result<(), Error> {
    // Mode 5 and an empty plane mask write nothing: done before any work.
    if opts.rop == Rop::NOOP || opts.plane_mask & dst.format().value_mask() == 0 {
        return check_conversion(src.format(), dst.format(), opts.palette.is_some());
    }
    surface_job(
        src,
        src_rect,
        dst,
        (dst_x, dst_y),
        Pattern::None,
        opts.rop.to_rop3(),
        opts,
    )
}

/// [`copy`], also returning the destination rectangles that received no
/// source because it lay outside the source surface (X11's
/// `GraphicsExpose` rectangles, in their band order; see [`crate::exposed`]),
/// so that a server or a compositor can repaint them.
///
/// ```
/// use rasterops::{blit, BlitOptions, Format, Rect, Surface};
/// let src = Surface::new(8, 8, Format::Xrgb8888)?;
/// let mut dst = Surface::new(8, 8, Format::Xrgb8888)?;
/// // Two rows of the source rectangle lie below the source.
/// let e = blit::copy_exposing(&src, Rect::new(0, 4, 8, 6), &mut dst, 0, 0, &BlitOptions::new())?;
/// assert_eq!(&e[..], &[Rect::new(0, 4, 8, 2)]);
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// # Errors
///
/// As [`copy`].
pub fn copy_exposing<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    dst_x: i32,
    dst_y: i32,
    opts: &BlitOptions<'_>,
) -> Result<crate::Exposed, Error> {
    copy(src, src_rect, dst, dst_x, dst_y, opts)?;
    let (ss, ds) = ((src.width(), src.height()), (dst.width(), dst.height()));
    Ok(crate::exposed(src_rect, ss, dst_x, dst_y, ds))
}

/// Clips a surface-to-surface transfer and runs it (copy and ternary
/// blits alike); a clipped-away blit still reports a bad format pair.
fn surface_job<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    (dst_x, dst_y): (i32, i32),
    pat: Pattern,
    rop: Rop3,
    opts: &BlitOptions<'_>,
) -> Result<(), Error> {
    let size = (dst.width(), dst.height());
    let Some((s, dx, dy)) = clip_blit(src_rect, (src.width(), src.height()), dst_x, dst_y, size) else {
        return check_conversion(src.format(), dst.format(), opts.palette.is_some());
    };
    let (plane, x, y) = src_source(src, s);
    let rect = Rect::new(dx, dy, s.w, s.h);
    if matches!(pat, Pattern::None) && plan::plain_copy(&dst.plane_mut(), rect, &plane, x, y, opts) {
        return Ok(());
    }
    run(Job {
        dst: dst.plane_mut(),
        rect: Rect::new(dx, dy, s.w, s.h),
        src: Source::Surface {
            plane,
            x,
            y,
            palette: opts.palette,
        },
        pat,
        rop,
        plane_mask: opts.plane_mask,
        key: opts.color_key,
        walk: opts.walk,
    })
}

/// The same errors for a clipped-away blit as for a visible one, so that
/// a bad combination is found whatever the geometry.
fn check_conversion(sf: Format, df: Format, has_palette: bool) -> Result<(), Error> {
    if sf != df {
        if df.is_indexed() && !sf.is_indexed() {
            return Err(Error::UnsupportedConversion);
        }
        if !df.is_indexed() && sf.is_indexed() && !has_palette {
            return Err(Error::MissingPalette);
        }
    }
    Ok(())
}

/// A ternary blit: `dst = rop3(pattern, src, dst)` over the clipped
/// rectangle, the pattern tiled in destination coordinates.
///
/// # Errors
///
/// As [`copy`]; for the brush, as [`Surface::fill_pattern`].
#[allow(clippy::too_many_arguments)]
pub fn copy_rop3<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    dst_x: i32,
    dst_y: i32,
    brush: &Brush<'_>,
    rop: Rop3,
    opts: &BlitOptions<'_>,
) -> Result<(), Error> {
    let pat = pattern_for(brush, dst.format())?;
    surface_job(src, src_rect, dst, (dst_x, dst_y), pat, rop, opts)
}

fn pattern_for(brush: &Brush<'_>, fmt: Format) -> Result<Pattern, Error> {
    Ok(match brush {
        Brush::Solid(v) => Pattern::Solid(*v),
        Brush::Tile { tile, origin, palette } => tile_pattern(tile, *origin, *palette, fmt)?,
        Brush::RawTile { tile, origin, palette } => tile_pattern(tile, *origin, *palette, fmt)?,
        Brush::Stipple { bits, fg, bg, origin } => {
            let Some(bg) = bg else {
                return Err(Error::TransparentStipple);
            };
            // An opaque stipple is a tile of its two colours.
            let mut t = Surface::new(bits.width(), bits.height(), fmt)?;
            expand_mono(bits, bits.bounds(), &mut t, 0, 0, &MonoOptions::opaque(*fg, *bg))?;
            tiled(t, *origin)
        }
    })
}

/// A tile converted to the destination format once (read before the
/// blit writes anything), tiled from `origin`.
fn tile_pattern<S: Storage>(
    tile: &Surface<S>,
    origin: (i32, i32),
    palette: Option<&[u32]>,
    fmt: Format,
) -> Result<Pattern, Error> {
    let mut t = Surface::new(tile.width(), tile.height(), fmt)?;
    let opts = BlitOptions {
        palette,
        ..BlitOptions::default()
    };
    copy(tile, tile.bounds(), &mut t, 0, 0, &opts)?;
    Ok(tiled(t, origin))
}

/// A tile already in the destination format, tiled from `origin`.
fn tiled(t: Surface<Vec<u8>>, origin: (i32, i32)) -> Pattern {
    Pattern::Tile {
        w: t.width(),
        h: t.height(),
        stride: t.stride(),
        data: t.into_bytes(),
        ox: origin.0,
        oy: origin.1,
    }
}

/// A transparent stipple over `r` (inside `dst`): its set bits expanded
/// tile by tile, one batch of glyphs, under the two-operand mode.
fn fill_transparent_stipple<D: StorageMut>(
    dst: &mut Surface<D>,
    r: Rect,
    bits: &crate::SurfaceRef<'_>,
    fg: u32,
    origin: (i32, i32),
    rop: Rop,
    plane_mask: u32,
) -> Result<(), Error> {
    if bits.format().bits_per_pixel() != 1 {
        return Err(Error::NotMono);
    }
    let (w, h) = (bits.width() as i64, bits.height() as i64);
    // The first tile corner at or before the rectangle, on each axis.
    let first = |lo: i64, o: i64, n: i64| lo - (lo - o).rem_euclid(n);
    let (x0, y0) = (
        first(r.x as i64, origin.0 as i64, w),
        first(r.y as i64, origin.1 as i64, h),
    );
    let mut glyphs = Vec::new();
    let mut ty = y0;
    while ty < r.bottom() {
        let mut tx = x0;
        while tx < r.right() {
            // The tile's part inside r, as a source rectangle and its place.
            let (cx0, cy0) = (tx.max(r.x as i64), ty.max(r.y as i64));
            let (cx1, cy1) = ((tx + w).min(r.right()), (ty + h).min(r.bottom()));
            let src = Rect::new(
                (cx0 - tx) as i32,
                (cy0 - ty) as i32,
                (cx1 - cx0) as u32,
                (cy1 - cy0) as u32,
            );
            glyphs.push((src, cx0 as i32, cy0 as i32));
            tx += w;
        }
        ty += h;
    }
    let opts = MonoOptions::transparent(fg).rop(rop).plane_mask(plane_mask);
    expand_mono_many(bits, &glyphs, dst, &opts)
}

/// Draws the 1 bpp `src_rect` of `src` (a glyph, a cursor mask) at
/// `(dst_x, dst_y)`: set bits in `opts.fg`, clear bits in `opts.bg` or left
/// alone when `bg` is `None`, under `opts.rop` and the plane mask.
///
/// ```
/// use rasterops::{blit, Format, MonoOptions, Rect, Surface};
/// let glyph = [0b1000_0001u8];
/// let src = Surface::from_bytes(&glyph[..], 8, 1, 1, Format::Index1Msb)?;
/// let mut dst = Surface::new(8, 1, Format::Xrgb8888)?;
/// blit::expand_mono(&src, src.bounds(), &mut dst, 0, 0, &MonoOptions::transparent(0xffffff))?;
/// assert_eq!((dst.pixel(0, 0), dst.pixel(1, 0), dst.pixel(7, 0)), (Some(0xffffff), Some(0), Some(0xffffff)));
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// # Errors
///
/// [`Error::NotMono`] for a source that is not 1 bpp; [`Error::OutOfMemory`] if
/// an inverted transparent expansion cannot allocate its copy of the source.
pub fn expand_mono<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    dst_x: i32,
    dst_y: i32,
    opts: &MonoOptions,
) -> Result<(), Error> {
    // One glyph or bitmap, the commonest call: the batch's routes without
    // its line.
    if src.format().bits_per_pixel() == 1 && !opts.invert_source {
        let (sp, dp) = (src.plane(), dst.plane_mut());
        let entry = MonoEntry::new(&sp, &dp, opts);
        match entry.route(&sp, &dp, (src_rect, dst_x, dst_y)) {
            Route::Clipped => return Ok(()),
            Route::Line { s0, d0, h, .. } => {
                let (fg, bg) = (u32::from_ne_bytes(entry.fg), entry.bg.map(u32::from_ne_bytes));
                // SAFETY: `line_glyph` checked both end rows inside their
                // planes, and `lines` that the planes share no memory.
                unsafe {
                    rows::glyph8(
                        (dp.ptr.add(d0), dp.stride),
                        (sp.ptr.add(s0), sp.stride),
                        h,
                        fg,
                        bg,
                        entry.msb,
                    )
                };
                return Ok(());
            }
            Route::Direct { rect, sx, sy } => {
                rows::mono_direct(&dp, rect, &sp, sx, sy, opts.fg, opts.bg);
                return Ok(());
            }
            Route::Plan { .. } => {}
        }
    }
    expand_mono_many(src, &[(src_rect, dst_x, dst_y)], dst, opts)
}

/// Where one glyph of a batch goes ([`MonoEntry::route`]).
enum Route {
    /// Nothing of it is visible.
    Clipped,
    /// Into the batch's line (or [`rows::glyph8`]): first bytes, rows and
    /// the destination's top row.
    Line { s0: usize, d0: usize, h: usize, y: i32 },
    /// [`rows::mono_direct`], the clipped destination and source corner.
    Direct { rect: Rect, sx: u32, sy: u32 },
    /// Through the plan.
    Plan { rect: Rect, sx: u32, sy: u32 },
}

/// What a batch of glyphs decides once, before its first glyph.
struct MonoEntry {
    /// The plan's direct mono entry: copy mode, every plane, whole-byte
    /// pixels. Only the overlap is left to check per glyph.
    direct: bool,
    /// 8-pixel glyphs onto 32 bpp, from a font that does not share memory
    /// with the screen, go by [`rows::GlyphLine`] (or [`rows::glyph8`]).
    lines: bool,
    /// The colours as the destination stores them.
    fg: [u8; 4],
    bg: Option<[u8; 4]>,
    msb: bool,
}

impl MonoEntry {
    #[inline(always)]
    fn new(sp: &Plane, dp: &PlaneMut, opts: &MonoOptions) -> Self {
        let fmt = dp.format;
        let direct = fast_paths_enabled()
            && opts.rop == Rop::COPY
            && opts.plane_mask & fmt.value_mask() == fmt.value_mask()
            && !fmt.is_packed();
        let (sa, da) = (sp.ptr as usize, dp.ptr as usize);
        let lines = direct
            && fmt.bytes_per_pixel() == Some(4)
            && dp.bit_offset == 0
            && (sa + sp.len <= da || da + dp.len <= sa);
        let (mut fg, mut bg) = ([0u8; 4], [0u8; 4]);
        fmt.store_exact(opts.fg, &mut fg);
        fmt.store_exact(opts.bg.unwrap_or(0), &mut bg);
        MonoEntry {
            direct,
            lines,
            fg,
            bg: opts.bg.map(|_| bg),
            msb: sp.format.msb_first(),
        }
    }

    /// The offsets of a clipped glyph's first source byte and destination
    /// pixel if it goes by lines: 8 pixels wide, byte-aligned, both end
    /// rows checked inside their planes (a glyph is too small to pay for
    /// the general span checks).
    /// Which way glyph `(source rectangle, x, y)` goes, decided by the
    /// batch's rules (clipping, then the line, then the direct loop where
    /// the planes do not overlap, else the plan).
    #[inline(always)]
    fn route(&self, sp: &Plane, dp: &PlaneMut, (r, x, y): (Rect, i32, i32)) -> Route {
        let Some((s, dx, dy)) = clip_blit(r, (sp.width, sp.height), x, y, (dp.width, dp.height)) else {
            return Route::Clipped;
        };
        if let Some((s0, d0)) = self.line_glyph(sp, dp, s, dx, dy) {
            crate::route::taken("mono:line");
            return Route::Line {
                s0,
                d0,
                h: s.h as usize,
                y: dy,
            };
        }
        let (rect, sx, sy) = (Rect::new(dx, dy, s.w, s.h), s.x as u32, s.y as u32);
        if self.direct {
            let (slo, shi) = sp.addresses(sx, sy, s.w, s.h);
            let (dlo, dhi) = dp.addresses(dx as u32, dy as u32, s.w, s.h);
            if shi <= dlo || dhi <= slo {
                crate::route::taken("mono:direct");
                return Route::Direct { rect, sx, sy };
            }
        }
        crate::route::taken("mono:plan");
        Route::Plan { rect, sx, sy }
    }

    #[inline(always)]
    fn line_glyph(&self, sp: &Plane, dp: &PlaneMut, s: Rect, dx: i32, dy: i32) -> Option<(usize, usize)> {
        let sbit = sp.bit_offset as usize + s.x as usize;
        let (s0, d0, last) = (
            s.y as usize * sp.stride + sbit / 8,
            dy as usize * dp.stride + dx as usize * 4,
            s.h as usize - 1,
        );
        (self.lines
            && s.w == 8
            && sbit.is_multiple_of(8)
            && s0 + last * sp.stride < sp.len
            && d0 + last * dp.stride + 32 <= dp.len)
            .then_some((s0, d0))
    }
}

/// Draws many glyphs from one 1 bpp source, in order: each `(source
/// rectangle, destination x, destination y)` exactly as [`expand_mono`]
/// would draw it, with the checks and the choice of loop made once for the
/// batch (a terminal redraw pays the setup once, not per character).
///
/// ```
/// use rasterops::{blit, Format, MonoOptions, Rect, Surface};
/// let font = [0xffu8, 0x81, 0x81, 0xff]; // two 8x2 glyphs, one above the other
/// let src = Surface::from_bytes(&font[..], 8, 4, 1, Format::Index1Msb)?;
/// let mut screen = Surface::new(16, 2, Format::Xrgb8888)?;
/// let text = [(Rect::new(0, 0, 8, 2), 0, 0), (Rect::new(0, 2, 8, 2), 8, 0)];
/// blit::expand_mono_many(&src, &text, &mut screen, &MonoOptions::opaque(0xffffff, 0))?;
/// // Row 1: the first glyph's 0x81 (pixel 1 clear), the second's 0xff.
/// assert_eq!((screen.pixel(1, 1), screen.pixel(9, 1)), (Some(0), Some(0xffffff)));
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// # Errors
///
/// As [`expand_mono`].
pub fn expand_mono_many<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    glyphs: &[(Rect, i32, i32)],
    dst: &mut Surface<D>,
    opts: &MonoOptions,
) -> Result<(), Error> {
    if src.format().bits_per_pixel() != 1 {
        return Err(Error::NotMono);
    }
    if opts.invert_source {
        return expand_inverted(src, glyphs, dst, opts);
    }
    let (sp, dp) = (src.plane(), dst.plane_mut());
    let entry = MonoEntry::new(&sp, &dp, opts);
    let mut line = rows::GlyphLine::new(dp.stride, sp.stride, entry.fg, entry.bg, entry.msb, glyphs.len());
    // A line is a run of glyphs with one top row and one height: drawn a
    // screen row at a time, glyphs in their order along each row, it
    // leaves every pixel as drawing them one after another would (two
    // glyphs of the line that overlap do so in the same glyph rows).
    for &glyph in glyphs {
        let (rect, sx, sy) = match entry.route(&sp, &dp, glyph) {
            Route::Clipped => continue,
            Route::Line { s0, d0, h, y } => {
                // SAFETY: `line_glyph` checked both end rows inside their
                // planes (so every row between), and `lines` that the
                // planes do not share memory.
                unsafe { line.push(dp.ptr.add(d0), sp.ptr.add(s0), h, y) };
                continue;
            }
            Route::Direct { rect, sx, sy } => {
                line.flush();
                rows::mono_direct(&dp, rect, &sp, sx, sy, opts.fg, opts.bg);
                continue;
            }
            Route::Plan { rect, sx, sy } => (rect, sx, sy),
        };
        line.flush();
        let src = Source::Mono {
            plane: sp,
            x: sx,
            y: sy,
            fg: opts.fg,
            bg: opts.bg,
        };
        run(Job {
            dst: dp,
            rect,
            src,
            pat: Pattern::None,
            rop: opts.rop.to_rop3(),
            plane_mask: opts.plane_mask,
            key: None,
            walk: Walk::Memmove,
        })?;
    }
    line.flush();
    Ok(())
}

/// [`expand_mono_many`] with the source bits complemented: with a
/// background, the same as swapping the two colours; transparent, an
/// expansion of a complemented copy of the part of the source the glyphs
/// read (one copy per call, the size of their bounding box, not of the
/// source: that may be a whole video memory).
fn expand_inverted<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    glyphs: &[(Rect, i32, i32)],
    dst: &mut Surface<D>,
    opts: &MonoOptions,
) -> Result<(), Error> {
    let plain = MonoOptions {
        invert_source: false,
        ..*opts
    };
    if let Some(bg) = opts.bg {
        let swapped = MonoOptions {
            fg: bg,
            bg: Some(opts.fg),
            ..plain
        };
        return expand_mono_many(src, glyphs, dst, &swapped);
    }
    // The bounding box of what the glyphs read, inside the source.
    let bounds = src.bounds();
    let Some(bx) = glyphs
        .iter()
        .filter_map(|(r, _, _)| r.intersect(bounds))
        .reduce(|a, b| {
            let (x0, y0) = (a.x.min(b.x), a.y.min(b.y));
            let (x1, y1) = (a.right().max(b.right()), a.bottom().max(b.bottom()));
            // Inside the source, so the sizes fit u32.
            Rect::new(x0, y0, (x1 - x0 as i64) as u32, (y1 - y0 as i64) as u32)
        })
    else {
        return Ok(());
    };
    let mut inverted = Surface::new(bx.w, bx.h, src.format())?;
    copy(
        src,
        bx,
        &mut inverted,
        0,
        0,
        &BlitOptions::new().rop(Rop::COPY_INVERTED),
    )?;
    // The same glyphs read from the copy, each clipped to the source first
    // with its destination moved along (as `clip_blit` does), so that the
    // shift into the box cannot overflow. A destination pushed past i32
    // lies outside every surface.
    let moved: Vec<(Rect, i32, i32)> = glyphs
        .iter()
        .filter_map(|&(r, x, y)| {
            let c = r.intersect(bounds)?;
            let dx = i32::try_from(x as i64 + (c.x as i64 - r.x as i64)).ok()?;
            let dy = i32::try_from(y as i64 + (c.y as i64 - r.y as i64)).ok()?;
            Some((Rect::new(c.x - bx.x, c.y - bx.y, c.w, c.h), dx, dy))
        })
        .collect();
    expand_mono_many(&inverted, &moved, dst, &plain)
}

impl<C: StorageMut> Surface<C> {
    /// Fills `rect` (clipped) with the raw value `raw`, in copy mode.
    pub fn fill(&mut self, rect: Rect, raw: u32) {
        self.fill_rop(rect, raw, Rop::COPY, u32::MAX);
    }

    /// Fills `rect` (clipped) with `raw` under a Rop and a plane mask (an
    /// XOR cursor is `fill_rop(r, 0xffffff, Rop::XOR, !0)`).
    pub fn fill_rop(&mut self, rect: Rect, raw: u32, rop: Rop, plane_mask: u32) {
        let Some(r) = rect.intersect(self.bounds()) else {
            return;
        };
        let dst = self.plane_mut();
        if plan::plain_fill(&dst, r, raw, rop, plane_mask) {
            return;
        }
        // A solid source cannot fail: no conversion, no palette.
        let _ = run(Job {
            dst,
            rect: r,
            src: Source::Solid(raw),
            pat: Pattern::None,
            rop: rop.to_rop3(),
            plane_mask,
            key: None,
            walk: Walk::Memmove,
        });
    }

    /// Fills `rect` (clipped) with a brush under a ternary code over
    /// pattern and destination (`Rop3::PATCOPY`, `Rop3::PATINVERT`, ...;
    /// a code that reads the source sees zero).
    ///
    /// ```
    /// use rasterops::{Brush, Format, Rect, Rop3, Surface};
    /// let tile = Surface::from_bytes(&[0xaa, 0x55][..], 2, 1, 2, Format::Index8)?;
    /// let mut s = Surface::new(5, 1, Format::Index8)?;
    /// let brush = Brush::Tile { tile: tile.view(tile.bounds())?, origin: (1, 0), palette: None };
    /// s.fill_pattern(s.bounds(), &brush, Rop3::PATCOPY, !0)?;
    /// assert_eq!(s.row(0).unwrap(), &[0x55, 0xaa, 0x55, 0xaa, 0x55]);
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`Error::TransparentStipple`] for a transparent stipple under a mode
    /// that reads the source, [`Error::NotMono`] for stipple bits that are not
    /// 1 bpp, and for a tile as [`copy`] from the tile's format to the
    /// surface's.
    pub fn fill_pattern(&mut self, rect: Rect, brush: &Brush<'_>, rop: Rop3, plane_mask: u32) -> Result<(), Error> {
        if let Brush::Stipple {
            bits,
            fg,
            bg: None,
            origin,
        } = brush
        {
            let Some(pd) = rop.as_rop_pd() else {
                return Err(Error::TransparentStipple);
            };
            let Some(r) = rect.intersect(self.bounds()) else {
                return Ok(());
            };
            return fill_transparent_stipple(self, r, bits, *fg, *origin, pd, plane_mask);
        }
        let pat = pattern_for(brush, self.format())?;
        let Some(r) = rect.intersect(self.bounds()) else {
            return Ok(());
        };
        run(Job {
            dst: self.plane_mut(),
            rect: r,
            src: Source::None,
            pat,
            rop,
            plane_mask,
            key: None,
            walk: Walk::Memmove,
        })
    }

    /// [`Surface::copy_within`], also returning the destination rectangles
    /// whose source lay outside the surface ([`copy_exposing`]).
    ///
    /// # Errors
    ///
    /// As [`Surface::copy_within`].
    pub fn copy_within_exposing(
        &mut self,
        src_rect: Rect,
        dst_x: i32,
        dst_y: i32,
        opts: &BlitOptions<'_>,
    ) -> Result<crate::Exposed, Error> {
        self.copy_within(src_rect, dst_x, dst_y, opts)?;
        let size = (self.width(), self.height());
        Ok(crate::exposed(src_rect, size, dst_x, dst_y, size))
    }

    /// Copies `src_rect` of this surface to `(dst_x, dst_y)` of itself,
    /// overlap-safe in every direction (scrolling), under `opts`.
    ///
    /// ```
    /// use rasterops::{BlitOptions, Format, Rect, Surface};
    /// let mut s = Surface::new(4, 1, Format::Index8)?;
    /// s.bytes_mut().copy_from_slice(&[1, 2, 3, 4]);
    /// s.copy_within(Rect::new(0, 0, 3, 1), 1, 0, &BlitOptions::new())?;
    /// assert_eq!(s.row(0).unwrap(), &[1, 1, 2, 3]);
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// None: a surface's own format always converts to itself. The
    /// `Result` is [`copy`]'s.
    pub fn copy_within(&mut self, src_rect: Rect, dst_x: i32, dst_y: i32, opts: &BlitOptions<'_>) -> Result<(), Error> {
        let size = (self.width(), self.height());
        let Some((s, dx, dy)) = clip_blit(src_rect, size, dst_x, dst_y, size) else {
            return Ok(());
        };
        // The same bytes, read through one plane and written through the
        // other; the plan sees the overlap.
        let dst = self.plane_mut();
        let plane = Plane {
            ptr: dst.ptr,
            layout: dst.layout,
        };
        let rect = Rect::new(dx, dy, s.w, s.h);
        if plan::plain_copy(&dst, rect, &plane, s.x as u32, s.y as u32, opts) {
            return Ok(());
        }
        run(Job {
            dst,
            rect: Rect::new(dx, dy, s.w, s.h),
            src: Source::Surface {
                plane,
                x: s.x as u32,
                y: s.y as u32,
                palette: opts.palette,
            },
            pat: Pattern::None,
            rop: opts.rop.to_rop3(),
            plane_mask: opts.plane_mask,
            key: opts.color_key,
            walk: opts.walk,
        })
    }
}
