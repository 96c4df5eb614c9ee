//! Block transfers: copy, fill, pattern fill, mono colour expansion, colour
//! key, under any [`Rop`] or [`Rop3`] and a plane mask.
//!
//! Every operation is one `Job` for one engine (`run` in `src/blit.rs`):
//! per destination row it brings the source and the pattern into the
//! destination's format and bit alignment, then hands the row to one of the
//! byte kernels of `src/kernel.rs`. That is where every pixel of a blit is
//! written.
//!
//! Semantics, per pixel: `d' = (f(p, s, d) & m) | (d & !m)`, where `m` is
//! the plane mask (a raw value of the destination format) and `f` the Rop.

use alloc::vec;
use alloc::vec::Vec;

use crate::kernel::{rop3_row, rop_kernel, rop_kernel_masked};
use crate::packed::{self, byte_mask, shift_bits};
use crate::surface::{Storage, StorageMut};
use crate::{clip_blit, convert, Error, Format, Rect, Rop, Rop3, Surface};

/// A surface reduced to what the engine needs: raw parts, validated by the
/// surface's constructor.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane {
    pub ptr: *mut u8,
    pub len: usize,
    pub stride: usize,
    pub format: Format,
    pub width: u32,
    pub height: u32,
    pub bit_offset: u8,
}

impl Plane {
    /// Byte offset, bit phase and byte count of `w` pixels from `(x, y)`.
    fn span(&self, x: u32, y: u32, w: u32) -> (usize, usize, usize) {
        let bpp = self.format.bits_per_pixel() as usize;
        let bit = self.bit_offset as usize + x as usize * bpp;
        let phase = bit % 8;
        let nb = (phase + w as usize * bpp).div_ceil(8);
        let off = y as usize * self.stride + bit / 8;
        // Clipping keeps every span inside; this check makes the raw row
        // slices below sound even if it did not.
        assert!(x + w <= self.width && y < self.height && off + nb <= self.len);
        (off, phase, nb)
    }

    /// Address range `[lo, hi)` that `rect` touches.
    fn touched(&self, x: u32, y: u32, w: u32, h: u32) -> (usize, usize) {
        let (off0, _, nb) = self.span(x, y, w);
        let last = off0 + (h as usize - 1) * self.stride + nb;
        (self.ptr as usize + off0, self.ptr as usize + last)
    }
}

/// Which colour a colour key is compared with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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
}

/// Options of a source-to-destination block transfer.
///
/// ```
/// use rasterops::{BlitOptions, Rop};
/// let o = BlitOptions::new().rop(Rop::XOR).plane_mask(0x00ff_ffff);
/// assert_eq!(o.rop, Rop::XOR);
/// ```
#[derive(Clone, Copy, Debug)]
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
}

impl Default for BlitOptions<'_> {
    fn default() -> Self {
        BlitOptions {
            rop: Rop::COPY,
            plane_mask: u32::MAX,
            color_key: None,
            palette: None,
        }
    }
}

impl<'a> BlitOptions<'a> {
    /// Copy mode, every plane, no key.
    pub fn new() -> Self {
        Self::default()
    }
    /// With this mode.
    pub fn rop(mut self, rop: Rop) -> Self {
        self.rop = rop;
        self
    }
    /// With this plane mask.
    pub fn plane_mask(mut self, mask: u32) -> Self {
        self.plane_mask = mask;
        self
    }
    /// With this colour key.
    pub fn color_key(mut self, value: u32, rule: KeyRule) -> Self {
        self.color_key = Some(ColorKey { value, rule });
        self
    }
    /// With this palette.
    pub fn palette(mut self, palette: &'a [u32]) -> Self {
        self.palette = Some(palette);
        self
    }
}

/// A pattern for [`Surface::fill_pattern`] and [`copy_rop3`]: a solid
/// colour, or a surface of any size and format tiled from an origin.
#[derive(Clone, Debug)]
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
}

/// Options of a mono colour expansion ([`expand_mono`]).
#[derive(Clone, Copy, Debug)]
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
}

impl MonoOptions {
    /// Foreground on a transparent background, copy mode.
    pub fn transparent(fg: u32) -> Self {
        MonoOptions {
            fg,
            bg: None,
            rop: Rop::COPY,
            plane_mask: u32::MAX,
        }
    }
    /// Foreground and background, copy mode.
    pub fn opaque(fg: u32, bg: u32) -> Self {
        MonoOptions {
            bg: Some(bg),
            ..Self::transparent(fg)
        }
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
    dst: Plane,
    /// Destination rectangle, already inside `dst`.
    rect: Rect,
    src: Source<'a>,
    pat: Pattern,
    rop: Rop3,
    plane_mask: u32,
    key: Option<ColorKey>,
}

/// How the boolean function is evaluated, decided once per call.
#[derive(Clone, Copy)]
enum Class {
    /// Two operands, source and destination.
    Sd(Rop),
    /// Two operands, pattern and destination.
    Pd(Rop),
    /// All three.
    Psd(Rop3),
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

fn apply(class: Class, d: &mut [u8], p: &[u8], s: &[u8], m: Option<&[u8]>) {
    match (class, m) {
        (Class::Sd(r), None) => rop_kernel(r)(d, s),
        (Class::Sd(r), Some(m)) => rop_kernel_masked(r)(d, s, m),
        (Class::Pd(r), None) => rop_kernel(r)(d, p),
        (Class::Pd(r), Some(m)) => rop_kernel_masked(r)(d, p, m),
        (Class::Psd(r), m) => rop3_row(r, d, p, s, m),
    }
}

/// Sets the bits of pixels `0..n` whose `keep(i)` is true, in a row that
/// starts at stream bit `phase`.
fn pixel_mask(format: Format, out: &mut [u8], phase: usize, n: usize, keep: impl Fn(usize) -> bool) {
    out.fill(0);
    let all = format.value_mask();
    for i in 0..n {
        if keep(i) {
            packed::set(format, out, phase as u8, i, all);
        }
    }
}

fn run(job: Job<'_>) -> Result<(), Error> {
    let Job {
        dst,
        rect,
        src,
        pat,
        rop,
        plane_mask,
        key,
    } = job;
    let fmt = dst.format;
    let plane_mask = plane_mask & fmt.value_mask();
    // D stays D: mode 5, or a mask that lets nothing through, never writes.
    if rop == Rop3::NOP || plane_mask == 0 || rect.is_empty() {
        return Ok(());
    }
    let class = if !rop.uses_pattern() {
        Class::Sd(rop.as_rop_sd().unwrap_or(Rop::NOOP))
    } else if !rop.uses_source() {
        Class::Pd(rop.as_rop_pd().unwrap_or(Rop::NOOP))
    } else {
        Class::Psd(rop)
    };
    let needs_p = rop.uses_pattern();
    // The source is read when the function needs it, and also when it
    // decides which pixels are written (mono transparency, source key).
    let needs_s = rop.uses_source()
        || matches!(src, Source::Mono { bg: None, .. })
        || matches!(
            key,
            Some(ColorKey {
                rule: KeyRule::Source,
                ..
            })
        );
    let w = rect.w;
    let bpp = fmt.bits_per_pixel() as usize;
    let max_nb = (7 + w as usize * bpp).div_ceil(8) + 1;
    let packed_dst = fmt.is_packed();

    // Rows built once per call.
    let mask_row = (plane_mask != fmt.value_mask()).then(|| repeated_row(fmt, plane_mask, max_nb));
    // A solid source is one prebuilt row: copying it (glibc's memcpy picks
    // the widest stores the CPU has) beats a store loop built for the
    // baseline target.
    let s_solid = match src {
        Source::Solid(v) => repeated_row(fmt, v, max_nb),
        _ => Vec::new(),
    };
    let p_solid = match pat {
        Pattern::Solid(v) if needs_p => repeated_row(fmt, v, max_nb),
        _ => Vec::new(),
    };

    // Where the source is another surface (or the same memory): check the
    // conversion, and find whether the two touch the same bytes.
    let mut snapshot: Vec<u8> = Vec::new();
    let mut src = src;
    let mut bottom_up = false;
    let mut overlap = false;
    let mono = matches!(src, Source::Mono { .. });
    if let Source::Surface { plane, x, y, .. } | Source::Mono { plane, x, y, .. } = &mut src {
        let (slo, shi) = plane.touched(*x, *y, w, rect.h);
        let (dlo, dhi) = dst.touched(rect.x as u32, rect.y as u32, w, rect.h);
        overlap = needs_s && slo < dhi && dlo < shi;
        if overlap {
            if plane.stride == dst.stride && !mono {
                // Rows of one stride: walk away from the overlap, each
                // source row read into a temporary before its destination
                // row is written (memmove's rule, row by row).
                bottom_up = dlo > slo;
            } else {
                // Different strides over the same bytes: no row order is
                // safe in general; copy the source rectangle out first. A
                // mono source (a glyph in video memory) is copied out too,
                // whatever the strides: it is small, and the direct mono
                // path below then never reads what it has written.
                let (off0, phase, nb) = plane.span(*x, *y, w);
                snapshot = vec![0u8; nb * rect.h as usize];
                for r in 0..rect.h as usize {
                    // SAFETY: the row lies inside the plane (validated by
                    // its surface), and `snapshot` is our own allocation.
                    unsafe {
                        core::ptr::copy_nonoverlapping(
                            plane.ptr.add(off0 + r * plane.stride),
                            snapshot.as_mut_ptr().add(r * nb),
                            nb,
                        );
                    }
                }
                *plane = Plane {
                    ptr: snapshot.as_mut_ptr(),
                    len: snapshot.len(),
                    stride: nb,
                    format: plane.format,
                    width: w,
                    height: rect.h,
                    bit_offset: phase as u8,
                };
                *x = 0;
                *y = 0;
                overlap = false;
            }
        }
    }
    if let Source::Surface { plane, palette, .. } = &src {
        let sf = plane.format;
        if sf != fmt {
            if fmt.is_indexed() && !sf.is_indexed() {
                return Err(Error::UnsupportedConversion);
            }
            if !fmt.is_indexed() && sf.is_indexed() && palette.is_none() {
                return Err(Error::MissingPalette);
            }
        }
    }
    let encode = if let Source::Surface { plane, .. } = &src {
        if plane.format != fmt && !fmt.is_indexed() {
            Some((convert::decoder(plane.format), convert::encoder(fmt)?))
        } else {
            None
        }
    } else {
        None
    };

    // Fast path: opaque or transparent glyphs in copy mode straight into a
    // byte format, no temporaries (narrow blits live or die by per-call
    // cost).
    if let (Source::Mono { plane, x, y, fg, bg }, Class::Sd(Rop::COPY), None, None, false) =
        (&src, class, &mask_row, key, packed_dst)
    {
        mono_direct(&dst, rect, plane, *x, *y, *fg, *bg);
        return Ok(());
    }

    // Fast path: whole-byte formats, no per-pixel selection, no plane mask:
    // one kernel call per row and nothing else.
    if !packed_dst && mask_row.is_none() && key.is_none() {
        if let (Class::Sd(r), Source::Surface { plane, x, y, .. }) = (class, &src) {
            if plane.format == fmt {
                same_format_rows(&dst, rect, plane, *x, *y, r, overlap, bottom_up);
                return Ok(());
            }
        }
        if let (Class::Sd(r), Source::Solid(_)) = (class, &src) {
            solid_rows(&dst, rect, r, &s_solid);
            return Ok(());
        }
    }
    // Fast path: packed pixels of one format at any bit offsets, the
    // original BitBlt: shift and combine in one pass per row.
    if packed_dst && mask_row.is_none() && key.is_none() && !overlap {
        if let (Class::Sd(r), Source::Surface { plane, x, y, .. }) = (class, &src) {
            if plane.format == fmt {
                packed_rows(&dst, rect, plane, *x, *y, r);
                return Ok(());
            }
        }
    }
    let zero_row = vec![0u8; max_nb];
    let mut stemp: Vec<u8> = Vec::new();
    let mut rowcopy: Vec<u8> = Vec::new();
    let mut ptemp: Vec<u8> = Vec::new();
    let mut rtemp: Vec<u8> = Vec::new();
    let mut wmask: Vec<u8> = Vec::new();
    let mut argb: Vec<u32> = Vec::new();

    for i in 0..rect.h {
        let r = if bottom_up { rect.h - 1 - i } else { i };
        let dy = rect.y as u32 + r;
        let (doff, phase, nb) = dst.span(rect.x as u32, dy, w);
        let mut keep: Option<&mut Vec<u8>> = None;

        // The source row, in the destination's format and alignment.
        let s_row: &[u8] = match &src {
            _ if !needs_s => &zero_row[..nb],
            Source::None => &zero_row[..nb],
            Source::Solid(_) => &s_solid[..nb],
            Source::Surface { plane, x, y, .. } | Source::Mono { plane, x, y, .. } => {
                let (soff, sphase, snb) = plane.span(*x, *y + r, w);
                // SAFETY: `span` of a rectangle inside the plane lies inside
                // the bytes its surface validated. When source and
                // destination overlap the row is copied out before any
                // destination byte is borrowed, so no `&` and `&mut` alias.
                let raw: &[u8] = unsafe {
                    if overlap {
                        rowcopy.resize(snb, 0);
                        core::ptr::copy(plane.ptr.add(soff), rowcopy.as_mut_ptr(), snb);
                        &rowcopy[..]
                    } else {
                        core::slice::from_raw_parts(plane.ptr.add(soff), snb)
                    }
                };
                let sf = plane.format;
                if let (
                    Source::Surface { .. },
                    Some(ColorKey {
                        value,
                        rule: KeyRule::Source,
                    }),
                ) = (&src, key)
                {
                    let cm = sf.color_mask();
                    wmask.resize(nb, 0);
                    pixel_mask(fmt, &mut wmask, phase, w as usize, |i| {
                        packed::get(sf, raw, sphase as u8, i) & cm != value & cm
                    });
                    keep = Some(&mut wmask);
                }
                match &src {
                    Source::Mono { fg, bg, .. } => {
                        stemp.resize(nb, 0);
                        let msb = sf.msb_first();
                        let bit = |i: usize| {
                            raw[(sphase + i) / 8] & byte_mask(msb, (sphase + i) % 8, (sphase + i) % 8 + 1) != 0
                        };
                        for i in 0..w as usize {
                            let set = bit(i);
                            let v = if set { *fg } else { bg.unwrap_or(0) };
                            packed::set(fmt, &mut stemp, phase as u8, i, v);
                        }
                        if bg.is_none() {
                            wmask.resize(nb, 0);
                            pixel_mask(fmt, &mut wmask, phase, w as usize, bit);
                            keep = Some(&mut wmask);
                        }
                        &stemp[..nb]
                    }
                    Source::Surface { palette, .. } => {
                        if sf == fmt {
                            if packed_dst {
                                stemp.resize(nb, 0);
                                shift_bits(fmt.msb_first(), raw, sphase, &mut stemp, phase);
                                &stemp[..nb]
                            } else {
                                raw
                            }
                        } else if let Some((dec, enc)) = encode {
                            argb.resize(w as usize, 0);
                            dec(raw, sphase, &mut argb, palette.unwrap_or(&[]));
                            stemp.resize(nb, 0);
                            enc(&argb, &mut stemp, phase);
                            &stemp[..nb]
                        } else {
                            stemp.resize(nb, 0);
                            convert::reindex(sf, raw, sphase, fmt, &mut stemp, phase, w as usize);
                            &stemp[..nb]
                        }
                    }
                    _ => &zero_row[..nb],
                }
            }
        };

        // The pattern row.
        let p_row: &[u8] = match &pat {
            _ if !needs_p => &zero_row[..nb],
            Pattern::None => &zero_row[..nb],
            Pattern::Solid(_) => &p_solid[..nb],
            Pattern::Tile {
                data,
                w: pw,
                h: ph,
                stride,
                ox,
                oy,
            } => {
                let py = (dy as i64 - *oy as i64).rem_euclid(*ph as i64) as usize;
                let px0 = (rect.x as i64 - *ox as i64).rem_euclid(*pw as i64) as usize;
                let tile_row = &data[py * stride..py * stride + stride];
                ptemp.resize(nb, 0);
                tile_into(fmt, tile_row, *pw as usize, px0, &mut ptemp[..nb], phase, w as usize);
                &ptemp[..nb]
            }
        };

        // SAFETY: the destination span lies inside the destination's
        // validated bytes. Source bytes that overlap it were copied out
        // above; the pattern and temporaries are our own allocations.
        let d_row: &mut [u8] = unsafe { core::slice::from_raw_parts_mut(dst.ptr.add(doff), nb) };

        // Edge masks: the bits of the first and last byte that belong to
        // the rectangle (all ones for whole-byte formats).
        let end = phase + w as usize * bpp - 8 * (nb - 1);
        let msb = fmt.msb_first();
        let (first_m, last_m) = if nb == 1 {
            (byte_mask(msb, phase, end), 0xff)
        } else {
            (byte_mask(msb, phase, 8), byte_mask(msb, 0, end))
        };

        if keep.is_some()
            || matches!(
                key,
                Some(ColorKey {
                    rule: KeyRule::Result,
                    ..
                })
            )
        {
            // Per-pixel selection: compute the result aside, then write the
            // kept pixels.
            rtemp.resize(nb, 0);
            rtemp.copy_from_slice(d_row);
            apply(class, &mut rtemp, p_row, s_row, None);
            let wm: &mut Vec<u8> = match keep {
                Some(k) => k,
                None => {
                    wmask.resize(nb, 0);
                    wmask.fill(0xff);
                    &mut wmask
                }
            };
            if let Some(ColorKey {
                value,
                rule: KeyRule::Result,
            }) = key
            {
                let cm = fmt.color_mask();
                for i in 0..w as usize {
                    if packed::get(fmt, &rtemp, phase as u8, i) & cm == value & cm {
                        packed::set(fmt, wm, phase as u8, i, 0);
                    }
                }
            }
            if let Some(m) = &mask_row {
                for (a, b) in wm.iter_mut().zip(m) {
                    *a &= b;
                }
            }
            wm[0] &= first_m;
            wm[nb - 1] &= last_m;
            rop_kernel_masked(Rop::COPY)(d_row, &rtemp, &wm[..nb]);
        } else if let Some(m) = &mask_row {
            if packed_dst {
                // Fold the edges into a copy of the plane mask.
                rtemp.resize(nb, 0);
                rtemp.copy_from_slice(&m[..nb]);
                rtemp[0] &= first_m;
                rtemp[nb - 1] &= last_m;
                apply(class, d_row, p_row, s_row, Some(&rtemp[..nb]));
            } else {
                apply(class, d_row, p_row, s_row, Some(&m[..nb]));
            }
        } else if packed_dst && (first_m != 0xff || last_m != 0xff) {
            // Partial edge bytes masked, the middle at full speed.
            let (fm, lm) = ([first_m], [last_m]);
            apply(class, &mut d_row[..1], &p_row[..1], &s_row[..1], Some(&fm));
            if nb > 1 {
                let l = nb - 1;
                apply(class, &mut d_row[1..l], &p_row[1..l], &s_row[1..l], None);
                apply(class, &mut d_row[l..], &p_row[l..], &s_row[l..], Some(&lm));
            }
        } else {
            apply(class, d_row, p_row, s_row, None);
        }
    }
    // The snapshot, if any, lives until here: the source plane points into it.
    drop(snapshot);
    Ok(())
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
                let v = packed::get(fmt, tile_row, 0, (px0 + i) % pw);
                packed::set(fmt, out, phase as u8, i, v);
            }
        }
    }
}

/// Offsets of the first and last row of `w x h` pixels from `(x, y)`; the
/// spans of both ends are bounds-checked, so every row between is inside.
fn row_range(p: &Plane, x: u32, y: u32, w: u32, h: u32) -> (usize, usize) {
    let (first, _, nb) = p.span(x, y, w);
    let _ = p.span(x, y + h - 1, w);
    (first, nb)
}

/// Same-format copy of whole-byte pixels under a two-operand mode.
#[allow(clippy::too_many_arguments)]
fn same_format_rows(dst: &Plane, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop, overlap: bool, bottom_up: bool) {
    let (d0, nb) = row_range(dst, rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, _) = row_range(src, sx, sy, rect.w, rect.h);
    let kern = rop_kernel(rop);
    // Rows that follow each other without a gap (full-width rectangles of
    // tight surfaces) are one long row: one memcpy or memmove, not h.
    let (nb, h) = if src.stride == nb && dst.stride == nb && (rop == Rop::COPY || !overlap) {
        (nb * rect.h as usize, 1)
    } else {
        (nb, rect.h as usize)
    };
    let mut tmp = if overlap && rop != Rop::COPY {
        vec![0u8; nb]
    } else {
        Vec::new()
    };
    for i in 0..h {
        let r = if bottom_up { h - 1 - i } else { i };
        // SAFETY: rows 0 and h-1 were bounds-checked by `row_range`, rows
        // between lie between them (a merged row spans exactly those bytes,
        // each stride being one row). Overlapping rows are never borrowed
        // as slices at the same time: `ptr::copy` is memmove, and the other
        // modes read the source row into `tmp` first.
        unsafe {
            let sp = src.ptr.add(s0 + r * src.stride) as *const u8;
            let dp = dst.ptr.add(d0 + r * dst.stride);
            if rop == Rop::COPY {
                // memcpy / memmove straight, the bandwidth limit.
                if overlap {
                    core::ptr::copy(sp, dp, nb);
                } else {
                    core::ptr::copy_nonoverlapping(sp, dp, nb);
                }
            } else if overlap {
                core::ptr::copy(sp, tmp.as_mut_ptr(), nb);
                kern(core::slice::from_raw_parts_mut(dp, nb), &tmp);
            } else {
                kern(
                    core::slice::from_raw_parts_mut(dp, nb),
                    core::slice::from_raw_parts(sp, nb),
                );
            }
        }
    }
}

/// Same-format copy of packed pixels (1, 2, 4 bpp) from any bit offset to
/// any bit offset under a two-operand mode. The source stream is shifted by
/// a constant number of bits into the destination's alignment, 64 bytes at
/// a time through a stack buffer, and combined by the mode's kernel; the
/// partial first and last bytes are merged under their edge masks.
fn packed_rows(dst: &Plane, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    let (d0, nb) = row_range(dst, rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, snb) = row_range(src, sx, sy, rect.w, rect.h);
    let (_, dphase, _) = dst.span(rect.x as u32, rect.y as u32, rect.w);
    let (_, sphase, _) = src.span(sx, sy, rect.w);
    let msb = dst.format.msb_first();
    let bits = rect.w as usize * dst.format.bits_per_pixel() as usize;
    let end = dphase + bits - 8 * (nb - 1);
    let (first_m, last_m) = if nb == 1 {
        (byte_mask(msb, dphase, end), 0xff)
    } else {
        (byte_mask(msb, dphase, 8), byte_mask(msb, 0, end))
    };
    let kern = rop_kernel(rop);
    let masked = rop_kernel_masked(rop);
    // Destination byte j holds source stream bits from base + 8j.
    let base = sphase as isize - dphase as isize;
    let (k0, sh) = (base.div_euclid(8), base.rem_euclid(8) as u32);
    let mut buf = [0u8; 64];
    for r in 0..rect.h as usize {
        // SAFETY: rows 0 and h-1 of both planes were bounds-checked, rows
        // between lie between them, and the caller checked that the source
        // does not overlap the destination.
        let (d, s) = unsafe {
            (
                core::slice::from_raw_parts_mut(dst.ptr.add(d0 + r * dst.stride), nb),
                core::slice::from_raw_parts(src.ptr.add(s0 + r * src.stride) as *const u8, snb),
            )
        };
        // The edge bytes, read through bounds-checked lookups.
        let edge = |j: usize| -> u8 {
            let k = k0 + j as isize;
            let get = |i: isize| {
                if i >= 0 && (i as usize) < s.len() {
                    s[i as usize]
                } else {
                    0
                }
            };
            let (x, y) = (get(k), get(k + 1));
            if sh == 0 {
                x
            } else if msb {
                (x << sh) | (y >> (8 - sh))
            } else {
                (x >> sh) | (y << (8 - sh))
            }
        };
        let e0 = edge(0);
        if rop == Rop::COPY {
            d[0] = (e0 & first_m) | (d[0] & !first_m);
        } else {
            masked(&mut d[..1], &[e0], &[first_m]);
        }
        if nb > 1 {
            let e1 = edge(nb - 1);
            let l = nb - 1;
            if rop == Rop::COPY {
                d[l] = (e1 & last_m) | (d[l] & !last_m);
            } else {
                masked(&mut d[l..], &[e1], &[last_m]);
            }
        }
        if nb <= 2 {
            continue;
        }
        // The middle: every bit it needs lies inside the source span, so
        // bytes k0+j and k0+j+1 exist for 1 <= j <= nb-2 (k0 >= -1).
        let mid = &mut d[1..nb - 1];
        let at = (k0 + 1) as usize;
        let x = &s[at..at + mid.len()];
        if sh == 0 {
            kern(mid, x);
            continue;
        }
        let y = &s[at + 1..at + 1 + mid.len()];
        let shifted = |o: &mut [u8], x: &[u8], y: &[u8]| {
            if msb {
                for ((o, &x), &y) in o.iter_mut().zip(x).zip(y) {
                    *o = (x << sh) | (y >> (8 - sh));
                }
            } else {
                for ((o, &x), &y) in o.iter_mut().zip(x).zip(y) {
                    *o = (x >> sh) | (y << (8 - sh));
                }
            }
        };
        if rop == Rop::COPY {
            shifted(mid, x, y);
        } else {
            for ((m, x), y) in mid.chunks_mut(64).zip(x.chunks(64)).zip(y.chunks(64)) {
                let t = &mut buf[..m.len()];
                shifted(t, x, y);
                kern(m, t);
            }
        }
    }
}

/// Solid fill of whole-byte pixels under a two-operand mode.
fn solid_rows(dst: &Plane, rect: Rect, rop: Rop, row: &[u8]) {
    let (d0, nb) = row_range(dst, rect.x as u32, rect.y as u32, rect.w, rect.h);
    let kern = rop_kernel(rop);
    for r in 0..rect.h as usize {
        // SAFETY: as in `same_format_rows`; the solid row is our own.
        let d = unsafe { core::slice::from_raw_parts_mut(dst.ptr.add(d0 + r * dst.stride), nb) };
        kern(d, &row[..nb]);
    }
}

/// Mono expansion in copy mode, full plane mask, whole-byte destination.
fn mono_direct(dst: &Plane, rect: Rect, src: &Plane, sx: u32, sy: u32, fg: u32, bg: Option<u32>) {
    let fmt = dst.format;
    let (mut fgb, mut bgb) = ([0u8; 4], [0u8; 4]);
    fmt.store_exact(fg, &mut fgb);
    fmt.store_exact(bg.unwrap_or(0), &mut bgb);
    let (d0, _) = row_range(dst, rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, _) = row_range(src, sx, sy, rect.w, rect.h);
    let (_, phase, snb) = src.span(sx, sy, rect.w);
    let rows = MonoRows {
        // SAFETY: row_range checked both first rows in bounds.
        dst: unsafe { dst.ptr.add(d0) },
        dst_stride: dst.stride,
        src: unsafe { src.ptr.add(s0) as *const u8 },
        src_stride: src.stride,
        src_bytes: snb,
        h: rect.h as usize,
        w: rect.w as usize,
        phase,
        fg: fgb,
        bg: bgb,
    };
    // Dispatch once per call; each loop is specialised for its case.
    macro_rules! go {
        ($n:literal) => {
            match (bg.is_some(), src.format.msb_first()) {
                (true, true) => rows.run::<$n, true, true>(),
                (true, false) => rows.run::<$n, true, false>(),
                (false, true) => rows.run::<$n, false, true>(),
                (false, false) => rows.run::<$n, false, false>(),
            }
        };
    }
    match fmt.bytes_per_pixel() {
        Some(4) => go!(4),
        Some(3) => go!(3),
        Some(2) => go!(2),
        _ => go!(1),
    }
}

/// The rows of one mono expansion, as raw parts checked by the caller.
struct MonoRows {
    dst: *mut u8,
    dst_stride: usize,
    src: *const u8,
    src_stride: usize,
    src_bytes: usize,
    h: usize,
    w: usize,
    phase: usize,
    fg: [u8; 4],
    bg: [u8; 4],
}

/// For each source byte, which of its eight pixels are set: lane `j` is
/// all ones when bit `7 - j` is (the order `bits8` delivers).
static BYTE_MASKS: [[u32; 8]; 256] = {
    let mut t = [[0u32; 8]; 256];
    let mut n = 0;
    while n < 256 {
        let mut j = 0;
        while j < 8 {
            if (n >> (7 - j)) & 1 == 1 {
                t[n][j] = u32::MAX;
            }
            j += 1;
        }
        n += 1;
    }
    t
};

impl MonoRows {
    fn run<const N: usize, const OPAQUE: bool, const MSB: bool>(&self) {
        let fg32 = u32::from_ne_bytes(self.fg);
        let bg32 = u32::from_ne_bytes(self.bg);
        let fg: [u8; N] = core::array::from_fn(|i| self.fg[i]);
        let bg: [u8; N] = core::array::from_fn(|i| self.bg[i]);
        let groups = self.w / 8;
        // Large opaque 32 bpp expansions look each source byte's eight
        // pixels up in a table built once (8 KiB): one load and one store
        // per eight pixels.
        let table: Vec<[u32; 8]> = if N == 4 && OPAQUE && groups * self.h >= 2048 {
            BYTE_MASKS
                .iter()
                .map(|m| core::array::from_fn(|k| (fg32 & m[k]) | (bg32 & !m[k])))
                .collect()
        } else {
            Vec::new()
        };
        for r in 0..self.h {
            // SAFETY: the first and last rows of both planes were
            // bounds-checked (`row_range`), rows between lie between them,
            // and the caller guarantees that source and destination do not
            // overlap.
            let (d, s) = unsafe {
                (
                    core::slice::from_raw_parts_mut(self.dst.add(r * self.dst_stride), self.w * N),
                    core::slice::from_raw_parts(self.src.add(r * self.src_stride), self.src_bytes),
                )
            };
            let (head, tail) = d.split_at_mut(groups * 8 * N);
            if N == 4 && !table.is_empty() && self.phase == 0 {
                // Byte-aligned source, the common glyph and bitmap case:
                // each source byte indexes its eight pixels directly.
                for (out, &b) in head.chunks_exact_mut(32).zip(s) {
                    let b = if MSB { b } else { b.reverse_bits() };
                    out.copy_from_slice(bytemuck::bytes_of(&table[b as usize]));
                }
            } else if N == 4 && self.phase == 0 {
                // Byte-aligned, small or transparent: a lane mask per byte.
                for (out, &b) in head.chunks_exact_mut(32).zip(s) {
                    let m = &BYTE_MASKS[if MSB { b } else { b.reverse_bits() } as usize];
                    let old: [u32; 8] = if OPAQUE {
                        [bg32; 8]
                    } else {
                        bytemuck::pod_read_unaligned(out)
                    };
                    let px: [u32; 8] = core::array::from_fn(|k| (fg32 & m[k]) | (old[k] & !m[k]));
                    out.copy_from_slice(bytemuck::bytes_of(&px));
                }
            } else {
                self.groups::<N, OPAQUE, MSB>(head, s, &table, fg32, bg32, fg, bg);
            }
            self.tail::<N, OPAQUE, MSB>(tail, s, groups, fg, bg);
        }
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn groups<const N: usize, const OPAQUE: bool, const MSB: bool>(
        &self,
        head: &mut [u8],
        s: &[u8],
        table: &[[u32; 8]],
        fg32: u32,
        bg32: u32,
        fg: [u8; N],
        bg: [u8; N],
    ) {
        for (g, out) in head.chunks_exact_mut(8 * N).enumerate() {
            let bits = bits8(s, self.phase + g * 8, MSB);
            if N == 4 && !table.is_empty() {
                out.copy_from_slice(bytemuck::bytes_of(&table[bits as usize]));
            } else if N == 4 {
                // Eight lane-wise selects: vector code.
                let m = &BYTE_MASKS[bits as usize];
                let mut px = [0u32; 8];
                let old: [u32; 8] = if OPAQUE {
                    [bg32; 8]
                } else {
                    bytemuck::pod_read_unaligned(out)
                };
                for k in 0..8 {
                    px[k] = (fg32 & m[k]) | (old[k] & !m[k]);
                }
                out.copy_from_slice(bytemuck::bytes_of(&px));
            } else {
                for j in 0..8 {
                    let m = 0u8.wrapping_sub((bits >> (7 - j)) & 1);
                    for c in 0..N {
                        let o = &mut out[j * N + c];
                        let other = if OPAQUE { bg[c] } else { *o };
                        *o = (fg[c] & m) | (other & !m);
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn tail<const N: usize, const OPAQUE: bool, const MSB: bool>(
        &self,
        tail: &mut [u8],
        s: &[u8],
        groups: usize,
        fg: [u8; N],
        bg: [u8; N],
    ) {
        for (j, out) in tail.chunks_exact_mut(N).enumerate() {
            let k = self.phase + groups * 8 + j;
            let byte = s[k / 8];
            let set = if MSB {
                byte >> (7 - k % 8) & 1
            } else {
                byte >> (k % 8) & 1
            };
            let m = 0u8.wrapping_sub(set);
            for c in 0..N {
                let other = if OPAQUE { bg[c] } else { out[c] };
                out[c] = (fg[c] & m) | (other & !m);
            }
        }
    }
}

/// Eight source bits from stream position `k`, pixel `j` of the group in
/// bit `7 - j` (so both bit orders share one expansion loop).
#[inline(always)]
fn bits8(s: &[u8], k: usize, msb: bool) -> u8 {
    let (i, sh) = (k / 8, (k % 8) as u32);
    let a = s[i];
    let b = if sh != 0 { s[i + 1] } else { 0 };
    if msb {
        (((a as u16) << 8 | b as u16) << sh >> 8) as u8
    } else {
        ((((b as u16) << 8 | a as u16) >> sh) as u8).reverse_bits()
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
    // The plain copy of whole-byte pixels between distinct memory: clip
    // and copy rows, nothing else (narrow blits live on per-call cost).
    let f = dst.format();
    if opts.rop == Rop::COPY
        && opts.color_key.is_none()
        && src.format() == f
        && !f.is_packed()
        && opts.plane_mask & f.value_mask() == f.value_mask()
    {
        let size = (dst.width(), dst.height());
        let Some((s, dx, dy)) = clip_blit(src_rect, (src.width(), src.height()), dst_x, dst_y, size) else {
            return Ok(());
        };
        let (sp, dp) = (src.plane(), dst.plane_mut());
        let (slo, shi) = sp.touched(s.x as u32, s.y as u32, s.w, s.h);
        let (dlo, dhi) = dp.touched(dx as u32, dy as u32, s.w, s.h);
        if shi <= dlo || dhi <= slo {
            same_format_rows(
                &dp,
                Rect::new(dx, dy, s.w, s.h),
                &sp,
                s.x as u32,
                s.y as u32,
                Rop::COPY,
                false,
                false,
            );
            return Ok(());
        }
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
        Brush::Tile { tile, origin, palette } => {
            let palette = *palette;
            // Convert the tile to the destination format once.
            let mut t = Surface::new(tile.width(), tile.height(), fmt)?;
            let opts = BlitOptions {
                palette,
                ..BlitOptions::default()
            };
            copy(tile, tile.bounds(), &mut t, 0, 0, &opts)?;
            Pattern::Tile {
                w: tile.width(),
                h: tile.height(),
                stride: t.stride(),
                data: t.into_bytes(),
                ox: origin.0,
                oy: origin.1,
            }
        }
    })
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
pub fn expand_mono<S: Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    dst_x: i32,
    dst_y: i32,
    opts: &MonoOptions,
) -> Result<(), Error> {
    if src.format().bits_per_pixel() != 1 {
        return Err(Error::NotMono);
    }
    let Some((s, dx, dy)) = clip_blit(
        src_rect,
        (src.width(), src.height()),
        dst_x,
        dst_y,
        (dst.width(), dst.height()),
    ) else {
        return Ok(());
    };
    let (plane, x, y) = src_source(src, s);
    run(Job {
        dst: dst.plane_mut(),
        rect: Rect::new(dx, dy, s.w, s.h),
        src: Source::Mono {
            plane,
            x,
            y,
            fg: opts.fg,
            bg: opts.bg,
        },
        pat: Pattern::None,
        rop: opts.rop.to_rop3(),
        plane_mask: opts.plane_mask,
        key: None,
    })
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
        // A solid source cannot fail: no conversion, no palette.
        let _ = run(Job {
            dst: self.plane_mut(),
            rect: r,
            src: Source::Solid(raw),
            pat: Pattern::None,
            rop: rop.to_rop3(),
            plane_mask,
            key: None,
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
    pub fn fill_pattern(&mut self, rect: Rect, brush: &Brush<'_>, rop: Rop3, plane_mask: u32) -> Result<(), Error> {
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
        })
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
    pub fn copy_within(&mut self, src_rect: Rect, dst_x: i32, dst_y: i32, opts: &BlitOptions<'_>) -> Result<(), Error> {
        let size = (self.width(), self.height());
        let Some((s, dx, dy)) = clip_blit(src_rect, size, dst_x, dst_y, size) else {
            return Ok(());
        };
        let plane = self.plane_mut();
        run(Job {
            dst: plane,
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
        })
    }
}
