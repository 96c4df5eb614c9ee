//! Mono colour expansion (1 bpp sources into any format) and transparent
//! stipple fills: single blits, batched glyph runs, inverted expansion.

use alloc::vec::Vec;

use super::*;

/// A transparent stipple over `r` (inside `dst`): its set bits expanded
/// tile by tile, one batch of glyphs, under the two-operand mode.
pub(super) fn fill_transparent_stipple<D: StorageMut>(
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
    // The source rectangle bounds the clipped one: most calls stop at
    // this one test.
    #[cfg(feature = "parallel")]
    if src.format().bits_per_pixel() == 1 && crate::bands::wants_split::<D>(src_rect) {
        // A large bitmap: each band of destination rows expands its part.
        let band = |src: &crate::SurfaceRef<'_>, band: &mut crate::SurfaceMut<'_>, (x, y): (i32, i32), _: u32| {
            expand_mono(src, src.bounds(), band, x, y, opts)
        };
        if let Some(done) = split_blit(src, src_rect, dst, (dst_x, dst_y), band) {
            return done;
        }
    }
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
