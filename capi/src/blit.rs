//! Blits, fills, patterns, mono expansion, glyphs, exposures and the
//! address-based calls over one video memory.

use rops::blit::{self, Region, Walk};
use rops::{BlitOptions, Brush, KeyRule, MonoOptions, Rect, Rop, Rop3, Surface};

use crate::surface::{to_format, RopsFormat, RopsSurface};
use crate::{get, guard, slice, Fail, Result, RopsRect, RopsStatus};

/// A write mode, 0 to 15, in the lecture's numbering (X11's `GXclear` ..
/// `GXset`: 3 is copy, 6 xor).
pub type RopsRop = u32;
/// A ternary raster operation code (Win32's `ROP3` byte: `0xCC` copies the
/// source, `0xF0` the pattern).
pub type RopsRop3 = u8;

/// Walk orders of an overlapping copy (`RopsBlitOptions::walk`).
pub type RopsWalk = u32;
/// As if the source were read whole before any write (memmove).
pub const ROPS_WALK_MEMMOVE: RopsWalk = 0;
/// Rows top to bottom, bytes in increasing address order; a byte already
/// written is read back, as a blitter chip walking forward does.
pub const ROPS_WALK_FORWARD: RopsWalk = 1;
/// Rows bottom to top, bytes in decreasing address order.
pub const ROPS_WALK_BACKWARD: RopsWalk = 2;

/// Colour keys (`RopsBlitOptions::key_rule`).
pub type RopsKeyRule = u32;
/// No colour key.
pub const ROPS_KEY_NONE: RopsKeyRule = 0;
/// Source pixels equal to the key are not drawn.
pub const ROPS_KEY_SOURCE: RopsKeyRule = 1;
/// Pixels whose result equals the key are not written (the Cirrus rule).
pub const ROPS_KEY_RESULT: RopsKeyRule = 2;

/// How a blit combines source and destination. Start from
/// [`rops_blit_options_default`] and set what differs: fields may be added
/// at the end in later versions, and the default keeps their meaning.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsBlitOptions {
    /// The write mode (3: copy).
    pub rop: RopsRop,
    /// Bits of the destination that may change (all ones: every bit).
    pub plane_mask: u32,
    pub key_rule: RopsKeyRule,
    /// The key, as a raw value of the keyed pixel's format.
    pub key_value: u32,
    /// Bits of the key compared (all ones: every bit).
    pub key_mask: u32,
    /// ARGB entries for an indexed source drawn on direct colour (may be
    /// null when none is needed).
    pub palette: *const u32,
    pub palette_len: usize,
    pub walk: RopsWalk,
}

/// Copy, every plane, no key, no palette, memmove order.
#[no_mangle]
pub extern "C" fn rops_blit_options_default() -> RopsBlitOptions {
    RopsBlitOptions {
        rop: 3,
        plane_mask: !0,
        key_rule: ROPS_KEY_NONE,
        key_value: 0,
        key_mask: !0,
        palette: core::ptr::null(),
        palette_len: 0,
        walk: ROPS_WALK_MEMMOVE,
    }
}

pub(crate) fn to_rop(code: RopsRop) -> Result<Rop> {
    u8::try_from(code)
        .ok()
        .and_then(Rop::from_code)
        .ok_or(Fail::Enum("RopsRop", code))
}

/// The library's options from the C ones (null: the defaults).
unsafe fn blit_options<'a>(o: *const RopsBlitOptions) -> Result<BlitOptions<'a>> {
    let o = match unsafe { o.as_ref() } {
        Some(o) => *o,
        None => rops_blit_options_default(),
    };
    let mut b = BlitOptions::new().rop(to_rop(o.rop)?).plane_mask(o.plane_mask);
    b = match o.key_rule {
        ROPS_KEY_NONE => b,
        ROPS_KEY_SOURCE => b.color_key_masked(o.key_value, o.key_mask, KeyRule::Source),
        ROPS_KEY_RESULT => b.color_key_masked(o.key_value, o.key_mask, KeyRule::Result),
        k => return Err(Fail::Enum("RopsKeyRule", k)),
    };
    if !o.palette.is_null() {
        b = b.palette(unsafe { slice(o.palette, o.palette_len, "palette") }?);
    }
    b = b.walk(match o.walk {
        ROPS_WALK_MEMMOVE => Walk::Memmove,
        ROPS_WALK_FORWARD => Walk::Forward,
        ROPS_WALK_BACKWARD => Walk::Backward,
        w => return Err(Fail::Enum("RopsWalk", w)),
    });
    Ok(b)
}

/// Kinds of brush (`RopsBrush::kind`).
pub type RopsBrushKind = u32;
/// One raw value everywhere (`RopsBrush::value`).
pub const ROPS_BRUSH_SOLID: RopsBrushKind = 0;
/// A tile (`RopsBrush::surface`), repeated from `origin`; it may share
/// bytes with the destination (it is read before anything is written).
pub const ROPS_BRUSH_TILE: RopsBrushKind = 1;
/// A 1 bpp stipple (`RopsBrush::surface`): `value` where a bit is 1, `bg`
/// where it is 0, or nothing there when `transparent` is nonzero.
pub const ROPS_BRUSH_STIPPLE: RopsBrushKind = 2;

/// A pattern brush, X11's fill styles: solid, tiled, stippled.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsBrush {
    pub kind: RopsBrushKind,
    /// The solid value, or the stipple's foreground (raw destination values).
    pub value: u32,
    /// The stipple's background.
    pub bg: u32,
    /// Nonzero: a stipple's 0 bits leave the destination as it was.
    pub transparent: u32,
    /// The tile or stipple.
    pub surface: *const RopsSurface,
    /// The destination point where the tile's pixel (0, 0) lies.
    pub origin_x: i32,
    pub origin_y: i32,
    /// ARGB entries for an indexed tile drawn on direct colour (or null).
    pub palette: *const u32,
    pub palette_len: usize,
}

/// A brush's bytes held for the call. A stipple is copied out (the
/// library's stipple is a borrowed surface, which must not share bytes
/// with the destination); so is a tile that lies in the memory of a `*_in`
/// call (borrowed whole for the call). Other tiles are read in place
/// (`Brush::RawTile`), before anything is written.
struct HeldBrush<'a> {
    kind: RopsBrushKind,
    brush: &'a RopsBrush,
    tile: Option<Surface<rops::RawBytes<'a>>>,
    /// The copied bytes of a stipple or a copied tile.
    bits: Option<Vec<u8>>,
    palette: Option<&'a [u32]>,
}

impl<'a> HeldBrush<'a> {
    unsafe fn new(b: *const RopsBrush, copy_tile: bool) -> Result<HeldBrush<'a>> {
        let brush = unsafe { get(b, "brush") }?;
        let palette = if brush.palette.is_null() {
            None
        } else {
            Some(unsafe { slice(brush.palette, brush.palette_len, "palette") }?)
        };
        let mut held = HeldBrush {
            kind: brush.kind,
            brush,
            tile: None,
            bits: None,
            palette,
        };
        match brush.kind {
            ROPS_BRUSH_SOLID => {}
            ROPS_BRUSH_TILE | ROPS_BRUSH_STIPPLE => {
                let s = unsafe { get(brush.surface, "brush surface") }?;
                let view = s.view()?;
                if brush.kind == ROPS_BRUSH_STIPPLE || copy_tile {
                    held.bits = Some(view.bytes().to_vec());
                }
                held.tile = Some(view);
            }
            k => return Err(Fail::Enum("RopsBrushKind", k)),
        }
        Ok(held)
    }

    fn brush<'s>(&'s self) -> Result<Brush<'s>> {
        let b = self.brush;
        let origin = (b.origin_x, b.origin_y);
        let copied = |t: &Surface<rops::RawBytes<'_>>, bits: &'s [u8]| {
            Surface::from_bytes_at_bit(bits, t.width(), t.height(), t.stride(), t.format(), t.bit_offset())
        };
        Ok(match (self.kind, &self.tile, &self.bits) {
            (ROPS_BRUSH_TILE, Some(t), None) => Brush::RawTile {
                tile: t.clone(),
                origin,
                palette: self.palette,
            },
            (ROPS_BRUSH_TILE, Some(t), Some(bits)) => Brush::Tile {
                tile: copied(t, bits)?,
                origin,
                palette: self.palette,
            },
            (ROPS_BRUSH_STIPPLE, Some(t), Some(bits)) => Brush::Stipple {
                bits: copied(t, bits)?,
                fg: b.value,
                bg: (b.transparent == 0).then_some(b.bg),
                origin,
            },
            _ => Brush::Solid(b.value),
        })
    }
}

/// Fills `rect` (clipped to the surface) with the raw value `value`.
#[no_mangle]
pub unsafe extern "C" fn rops_fill(dst: *const RopsSurface, rect: RopsRect, value: u32) -> RopsStatus {
    unsafe { rops_fill_rop(dst, rect, value, 3, !0) }
}

/// Combines `value` into `rect` under write mode `rop` and `plane_mask`.
#[no_mangle]
pub unsafe extern "C" fn rops_fill_rop(
    dst: *const RopsSurface,
    rect: RopsRect,
    value: u32,
    rop: RopsRop,
    plane_mask: u32,
) -> RopsStatus {
    guard(|| {
        let rop = to_rop(rop)?;
        unsafe { get(dst, "dst") }?
            .view()?
            .fill_rop(rect.into(), value, rop, plane_mask);
        Ok(())
    })
}

/// `dst = rop3(pattern, dst)` over `rect`, the brush tiled in destination
/// coordinates (X11's `PolyFillRectangle` with a tile or stipple).
#[no_mangle]
pub unsafe extern "C" fn rops_fill_pattern(
    dst: *const RopsSurface,
    rect: RopsRect,
    brush: *const RopsBrush,
    rop3: RopsRop3,
    plane_mask: u32,
) -> RopsStatus {
    guard(|| {
        let held = unsafe { HeldBrush::new(brush, false) }?;
        let mut d = unsafe { get(dst, "dst") }?.view()?;
        d.fill_pattern(rect.into(), &held.brush()?, Rop3(rop3), plane_mask)?;
        Ok(())
    })
}

/// Copies `src_rect` of `src` to (`dst_x`, `dst_y`) of `dst` under the
/// options (null: a plain copy), clipped to both surfaces, converting
/// formats. `src` and `dst` may be the same surface or share bytes.
#[no_mangle]
pub unsafe extern "C" fn rops_copy(
    src: *const RopsSurface,
    src_rect: RopsRect,
    dst: *const RopsSurface,
    dst_x: i32,
    dst_y: i32,
    options: *const RopsBlitOptions,
) -> RopsStatus {
    guard(|| {
        let opts = unsafe { blit_options(options) }?;
        let s = unsafe { get(src, "src") }?.view()?;
        let mut d = unsafe { get(dst, "dst") }?.view()?;
        blit::copy(&s, src_rect.into(), &mut d, dst_x, dst_y, &opts)?;
        Ok(())
    })
}

/// [`rops_copy`], also giving the destination rectangles that got no
/// source because it lay outside `src` (X11's `GraphicsExpose`): up to
/// four into `exposed`, their number into `*count`.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rops_copy_exposing(
    src: *const RopsSurface,
    src_rect: RopsRect,
    dst: *const RopsSurface,
    dst_x: i32,
    dst_y: i32,
    options: *const RopsBlitOptions,
    exposed: *mut RopsRect,
    count: *mut usize,
) -> RopsStatus {
    guard(|| {
        if exposed.is_null() || count.is_null() {
            return Err(Fail::Null("exposed or count"));
        }
        let opts = unsafe { blit_options(options) }?;
        let s = unsafe { get(src, "src") }?.view()?;
        let mut d = unsafe { get(dst, "dst") }?.view()?;
        let e = blit::copy_exposing(&s, src_rect.into(), &mut d, dst_x, dst_y, &opts)?;
        unsafe { write_rects(&e, exposed, count) };
        Ok(())
    })
}

/// Writes `rects` (at most four) to `out` and their number to `count`.
unsafe fn write_rects(rects: &[Rect], out: *mut RopsRect, count: *mut usize) {
    for (i, r) in rects.iter().enumerate() {
        // SAFETY: the header asks for room for four, and there are never more.
        unsafe { *out.add(i) = (*r).into() };
    }
    unsafe { *count = rects.len() };
}

/// The destination rectangles a copy of `src_rect` (of a `src_w` ×
/// `src_h` source) to (`dst_x`, `dst_y`) of a `dst_w` × `dst_h`
/// destination leaves without source, as [`rops_copy_exposing`] gives
/// them; `exposed` has room for four.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rops_exposed(
    src_rect: RopsRect,
    src_w: u32,
    src_h: u32,
    dst_x: i32,
    dst_y: i32,
    dst_w: u32,
    dst_h: u32,
    exposed: *mut RopsRect,
    count: *mut usize,
) -> RopsStatus {
    guard(|| {
        if exposed.is_null() || count.is_null() {
            return Err(Fail::Null("exposed or count"));
        }
        let e = rops::exposed(src_rect.into(), (src_w, src_h), dst_x, dst_y, (dst_w, dst_h));
        unsafe { write_rects(&e, exposed, count) };
        Ok(())
    })
}

/// A ternary blit: `dst = rop3(pattern, src, dst)`, the brush tiled in
/// destination coordinates (Win32's `BitBlt` with a brush).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rops_copy_rop3(
    src: *const RopsSurface,
    src_rect: RopsRect,
    dst: *const RopsSurface,
    dst_x: i32,
    dst_y: i32,
    brush: *const RopsBrush,
    rop3: RopsRop3,
    options: *const RopsBlitOptions,
) -> RopsStatus {
    guard(|| {
        let held = unsafe { HeldBrush::new(brush, false) }?;
        let opts = unsafe { blit_options(options) }?;
        let s = unsafe { get(src, "src") }?.view()?;
        let mut d = unsafe { get(dst, "dst") }?.view()?;
        blit::copy_rop3(
            &s,
            src_rect.into(),
            &mut d,
            dst_x,
            dst_y,
            &held.brush()?,
            Rop3(rop3),
            &opts,
        )?;
        Ok(())
    })
}

/// How 1 bpp pixels become colour: `fg` where a bit is 1, `bg` where it is
/// 0 (or nothing there when `transparent` is nonzero), under `rop` and
/// `plane_mask`; `invert` swaps the bits first.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsMonoOptions {
    pub fg: u32,
    pub bg: u32,
    pub transparent: u32,
    pub rop: RopsRop,
    pub plane_mask: u32,
    pub invert: u32,
}

fn mono_options(o: *const RopsMonoOptions) -> Result<MonoOptions> {
    let o = unsafe { get(o, "options") }?;
    Ok(MonoOptions::new(o.fg, (o.transparent == 0).then_some(o.bg))
        .rop(to_rop(o.rop)?)
        .plane_mask(o.plane_mask)
        .invert_source(o.invert != 0))
}

/// Expands `src_rect` of the 1 bpp `src` into `dst` at (`dst_x`, `dst_y`).
#[no_mangle]
pub unsafe extern "C" fn rops_expand_mono(
    src: *const RopsSurface,
    src_rect: RopsRect,
    dst: *const RopsSurface,
    dst_x: i32,
    dst_y: i32,
    options: *const RopsMonoOptions,
) -> RopsStatus {
    guard(|| {
        let opts = mono_options(options)?;
        let s = unsafe { get(src, "src") }?.view()?;
        let mut d = unsafe { get(dst, "dst") }?.view()?;
        blit::expand_mono(&s, src_rect.into(), &mut d, dst_x, dst_y, &opts)?;
        Ok(())
    })
}

/// One glyph of [`rops_expand_mono_many`]: a rectangle of the font and
/// where it goes.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsGlyph {
    pub src: RopsRect,
    pub dst_x: i32,
    pub dst_y: i32,
}

/// Draws `count` glyphs from one 1 bpp font, in order, each as
/// [`rops_expand_mono`] would, the set-up made once (a terminal redraw).
#[no_mangle]
pub unsafe extern "C" fn rops_expand_mono_many(
    src: *const RopsSurface,
    glyphs: *const RopsGlyph,
    count: usize,
    dst: *const RopsSurface,
    options: *const RopsMonoOptions,
) -> RopsStatus {
    guard(|| {
        let opts = mono_options(options)?;
        let glyphs: Vec<(Rect, i32, i32)> = unsafe { slice(glyphs, count, "glyphs") }?
            .iter()
            .map(|g| (g.src.into(), g.dst_x, g.dst_y))
            .collect();
        let s = unsafe { get(src, "src") }?.view()?;
        let mut d = unsafe { get(dst, "dst") }?.view()?;
        blit::expand_mono_many(&s, &glyphs, &mut d, &opts)?;
        Ok(())
    })
}

/// Where a region's `address` lies (`RopsRegion::anchor`).
pub type RopsAnchor = u32;
/// `address` is the region's first byte.
pub const ROPS_ANCHOR_FIRST_BYTE: RopsAnchor = 0;
/// `address` is its last byte (a chip's backward blit).
pub const ROPS_ANCHOR_LAST_BYTE: RopsAnchor = 1;

/// A rectangle of one video memory, as a chip addresses it: `width` ×
/// `height` pixels, `stride` bytes a row.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RopsRegion {
    pub address: usize,
    pub anchor: RopsAnchor,
    pub width: u32,
    pub height: u32,
    pub stride: usize,
    pub format: RopsFormat,
    pub bit_offset: u8,
}

fn region(r: *const RopsRegion) -> Result<Region> {
    let r = unsafe { get(r, "region") }?;
    let fmt = to_format(r.format)?;
    let g = match r.anchor {
        ROPS_ANCHOR_FIRST_BYTE => Region::new(r.address, r.width, r.height, r.stride, fmt),
        ROPS_ANCHOR_LAST_BYTE => Region::ending_at(r.address, r.width, r.height, r.stride, fmt)?,
        a => return Err(Fail::Enum("RopsAnchor", a)),
    };
    Ok(g.at_bit(r.bit_offset))
}

/// `len` bytes at `buf` as the video memory of a `*_in` call.
unsafe fn memory<'a>(buf: *mut u8, len: usize) -> Result<&'a mut [u8]> {
    if buf.is_null() {
        return Err(Fail::Null("buf"));
    }
    if len > isize::MAX as usize {
        return Err(Fail::Lib(rops::Error::Overflow));
    }
    // SAFETY: non-null, the size fits, and the caller lends the bytes to
    // this call alone.
    Ok(unsafe { core::slice::from_raw_parts_mut(buf, len) })
}

/// [`rops_copy`] between two regions of the `len` bytes at `buf` (a
/// chip's video-to-video blit; overlapping regions as the walk says).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rops_copy_in(
    buf: *mut u8,
    len: usize,
    src: *const RopsRegion,
    src_rect: RopsRect,
    dst: *const RopsRegion,
    dst_x: i32,
    dst_y: i32,
    options: *const RopsBlitOptions,
) -> RopsStatus {
    guard(|| {
        let (s, d) = (region(src)?, region(dst)?);
        let opts = unsafe { blit_options(options) }?;
        let mem = unsafe { memory(buf, len) }?;
        blit::copy_in(mem, &s, src_rect.into(), &d, dst_x, dst_y, &opts)?;
        Ok(())
    })
}

/// [`rops_copy_rop3`] between two regions of one memory. A tile brush may
/// lie in that memory too (a surface wrapped over it).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rops_copy_rop3_in(
    buf: *mut u8,
    len: usize,
    src: *const RopsRegion,
    src_rect: RopsRect,
    dst: *const RopsRegion,
    dst_x: i32,
    dst_y: i32,
    brush: *const RopsBrush,
    rop3: RopsRop3,
    options: *const RopsBlitOptions,
) -> RopsStatus {
    guard(|| {
        let (s, d) = (region(src)?, region(dst)?);
        let opts = unsafe { blit_options(options) }?;
        // A tile is read out of the memory before it is borrowed whole.
        let held = unsafe { HeldBrush::new(brush, true) }?;
        let mem = unsafe { memory(buf, len) }?;
        blit::copy_rop3_in(
            mem,
            &s,
            src_rect.into(),
            &d,
            dst_x,
            dst_y,
            &held.brush()?,
            Rop3(rop3),
            &opts,
        )?;
        Ok(())
    })
}

/// [`rops_expand_mono`] from a 1 bpp region of one memory into another
/// region of it (a chip's colour expansion from video memory).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn rops_expand_mono_in(
    buf: *mut u8,
    len: usize,
    src: *const RopsRegion,
    src_rect: RopsRect,
    dst: *const RopsRegion,
    dst_x: i32,
    dst_y: i32,
    options: *const RopsMonoOptions,
) -> RopsStatus {
    guard(|| {
        let (s, d) = (region(src)?, region(dst)?);
        let opts = mono_options(options)?;
        let mem = unsafe { memory(buf, len) }?;
        blit::expand_mono_in(mem, &s, src_rect.into(), &d, dst_x, dst_y, &opts)?;
        Ok(())
    })
}

/// The write mode of a Cirrus Logic GD54xx ROP code (GR32: `0x0d` copy,
/// `0x59` xor, ...) into `*rop`; `ROPS_ERR_UNKNOWN_ROP` for a code the chip
/// does not define.
#[no_mangle]
pub unsafe extern "C" fn rops_rop_from_cirrus(code: u8, rop: *mut RopsRop) -> RopsStatus {
    guard(|| {
        if rop.is_null() {
            return Err(Fail::Null("rop"));
        }
        let r = Rop::from_cirrus(code).ok_or(Fail::Lib(rops::Error::UnknownRop { code: code.into() }))?;
        // SAFETY: non-null, the caller's `RopsRop`.
        unsafe { *rop = r.code().into() };
        Ok(())
    })
}

/// The ternary code that applies write mode `rop` to (source, destination)
/// (`3` → `0xCC`); 0 for a value outside 0 to 15.
#[no_mangle]
pub extern "C" fn rops_rop_to_rop3(rop: RopsRop) -> RopsRop3 {
    to_rop(rop).map_or(0, |r| r.to_rop3().0)
}

/// The ternary code that applies write mode `rop` to (pattern, destination)
/// (`3` → `0xF0`), for [`rops_fill_pattern`]; 0 outside 0 to 15.
#[no_mangle]
pub extern "C" fn rops_rop_to_rop3_pattern(rop: RopsRop) -> RopsRop3 {
    to_rop(rop).map_or(0, |r| r.to_rop3_pattern().0)
}
