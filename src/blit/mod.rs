//! Block transfers: copy, fill, pattern fill, mono colour expansion, colour
//! key, under any [`Rop`] or [`Rop3`] and a plane mask.
//!
//! Every operation is one `Job` for one engine, in three parts: the
//! *plan* (`plan.rs`) looks at the clipped job once (operands, overlap,
//! conversion) and picks one strategy from a table of fast paths (one
//! family a file in `rows/` and `packed/`, each with its vector twins)
//! with the general row loop (`general.rs`) as the fallback;
//! the general loop fetches source and pattern rows in the destination's
//! format and alignment and a writer hands each row to the byte kernels of
//! `src/kernel.rs`. That is where every pixel of a blit is written.
//! A plain copy (copy mode, every plane, no key, one whole-byte format)
//! takes the plan's lean entry, `plan::plain_copy`: the same rows and the
//! same overlap rule, without building a plan (a plain fill likewise,
//! `plan::plain_fill`). The options a caller builds are `options.rs`;
//! mono expansion and stipple fills are `mono.rs`; memory moves go
//! through `memory.rs`.
//!
//! Semantics, per pixel: `d' = (f(p, s, d) & m) | (d & !m)`, where `m` is
//! the plane mask (a raw value of the destination format) and `f` the Rop.

use alloc::vec;
use alloc::vec::Vec;

use crate::plane::{Plane, PlaneMut};
use crate::surface::{Storage, StorageMut};
use crate::{clip_blit, Error, Format, Rect, Rop, Rop3, Surface};

mod general;
mod memory;
mod mono;
mod options;
mod packed;
mod plan;
mod rows;
mod shared;

use mono::fill_transparent_stipple;
pub use mono::{expand_mono, expand_mono_many};

pub use options::{BlitOptions, Brush, ColorKey, KeyRule, MonoOptions, Walk};
pub use shared::{copy_in, copy_rop3_in, expand_mono_in, Region};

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
        // Nothing is written (a plane mask of 0, the no-op code), but a
        // bad conversion is the same error as when something is.
        return plan.check_conversion();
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
            let pair = rows::RowPair::new(dst, rect, plane, *x, *y);
            rows::same_format_rows(pair, r, plan.overlap, plan.bottom_up)
        }
        (plan::Strategy::Solid(Rop::COPY), Source::Solid(v)) if dst.format.bytes_per_pixel().is_some() => {
            crate::route::taken("blit:fill");
            rows::fill(dst, rect, *v)
        }
        (plan::Strategy::Solid(r), Source::Solid(v)) => {
            crate::route::taken("blit:solid_rows");
            let row = repeated_row(dst.format, *v, dst.span(rect.x as u32, rect.y as u32, rect.w).bytes);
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
            let pair = rows::RowPair::new(dst, rect, plane, *x, *y);
            rows::walked_rows(pair, r, plan.plane_mask, plan.key, forward)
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
impl Pattern {
    /// The pattern for a band of rows whose row 0 is the destination's row
    /// `y0`: the tile's origin moved with the rows.
    #[cfg(feature = "parallel")]
    fn in_band(&self, y0: u32) -> Pattern {
        match self {
            Pattern::None => Pattern::None,
            Pattern::Solid(v) => Pattern::Solid(*v),
            Pattern::Tile {
                data,
                w,
                h,
                stride,
                ox,
                oy,
            } => Pattern::Tile {
                data: data.clone(),
                w: *w,
                h: *h,
                stride: *stride,
                ox: *ox,
                oy: shift_origin(*oy, y0, *h),
            },
        }
    }
}

/// A tile origin `oy` moved up by `y0` rows, reduced modulo the tile's
/// height `h` so that no origin wraps around.
#[cfg(feature = "parallel")]
fn shift_origin(oy: i32, y0: u32, h: u32) -> i32 {
    (i64::from(oy) - i64::from(y0)).rem_euclid(i64::from(h.max(1))) as i32
}

/// A blit from one surface to another: on the pool in bands of rows when
/// it is large ([`crate::bands`]), here otherwise.
fn surface_job<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    (dst_x, dst_y): (i32, i32),
    pat: Pattern,
    rop: Rop3,
    opts: &BlitOptions<'_>,
) -> Result<(), Error> {
    #[cfg(feature = "parallel")]
    // The source rectangle bounds the clipped one: most small calls
    // stop at this one test.
    if crate::bands::wants_split::<D>(src_rect) {
        let band = |src: &crate::SurfaceRef<'_>, band: &mut crate::SurfaceMut<'_>, at: (i32, i32), y0: u32| {
            surface_job_here(src, src.bounds(), band, at, pat.in_band(y0), rop, opts)
        };
        if let Some(done) = split_blit(src, src_rect, dst, (dst_x, dst_y), band) {
            return done;
        }
    }
    surface_job_here(src, src_rect, dst, (dst_x, dst_y), pat, rop, opts)
}

/// A blit of `src_rect` of `src` to `(dst_x, dst_y)` shared out in bands
/// of destination rows ([`crate::bands`]): `f(src, band, at, y0)` is the
/// same blit of a plain view of the clipped source to `at` in the band
/// whose row 0 is the destination's row `y0`. `None` if the call stays
/// here. Out of line, so that a glyph's call does not carry its frame.
#[cfg(feature = "parallel")]
#[inline(never)]
fn split_blit<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    (dst_x, dst_y): (i32, i32),
    f: impl Fn(&crate::SurfaceRef<'_>, &mut crate::SurfaceMut<'_>, (i32, i32), u32) -> Result<(), Error> + Sync,
) -> Option<Result<(), Error>> {
    let size = (dst.width(), dst.height());
    let (s, dx, dy) = clip_blit(src_rect, (src.width(), src.height()), dst_x, dst_y, size)?;
    let rect = Rect::new(dx, dy, s.w, s.h);
    if !crate::bands::wants_split::<D>(rect) {
        return None;
    }
    // The destination is borrowed exclusively, so the source shares none
    // of its bytes: one plain view serves every band.
    let src = match src.view(s) {
        Ok(v) => v,
        Err(e) => return Some(Err(e)),
    };
    crate::bands::split_rows(dst, rect, |band, _, y0| f(&src, band, (dx, dy - y0 as i32), y0))
}

/// [`surface_job`] on this thread.
fn surface_job_here<S: Storage, D: StorageMut>(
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
// (The public form of X's XCopyArea and of `copy`: source, rectangle,
// destination and point as separate arguments, like every blit here.)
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
        #[cfg(feature = "parallel")]
        {
            let band = |band: &mut crate::SurfaceMut<'_>, r: Rect, _: u32| {
                band.fill_rows(r, raw, rop, plane_mask);
                Ok(())
            };
            if crate::bands::split_rows(self, r, band).is_some() {
                return;
            }
        }
        self.fill_rows(r, raw, rop, plane_mask);
    }

    /// [`Surface::fill_rop`] of a rectangle inside the surface, here.
    fn fill_rows(&mut self, r: Rect, raw: u32, rop: Rop, plane_mask: u32) {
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
            #[cfg(feature = "parallel")]
            {
                let band = |band: &mut crate::SurfaceMut<'_>, r: Rect, y0: u32| {
                    let origin = (origin.0, shift_origin(origin.1, y0, bits.height()));
                    fill_transparent_stipple(band, r, bits, *fg, origin, pd, plane_mask)
                };
                if let Some(done) = crate::bands::split_rows(self, r, band) {
                    return done;
                }
            }
            return fill_transparent_stipple(self, r, bits, *fg, *origin, pd, plane_mask);
        }
        let pat = pattern_for(brush, self.format())?;
        let Some(r) = rect.intersect(self.bounds()) else {
            return Ok(());
        };
        #[cfg(feature = "parallel")]
        {
            let band = |band: &mut crate::SurfaceMut<'_>, r: Rect, y0: u32| {
                run(Job {
                    dst: band.plane_mut(),
                    rect: r,
                    src: Source::None,
                    pat: pat.in_band(y0),
                    rop,
                    plane_mask,
                    key: None,
                    walk: Walk::Memmove,
                })
            };
            if let Some(done) = crate::bands::split_rows(self, r, band) {
                return done;
            }
        }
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
