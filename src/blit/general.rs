//! The general row loop, the path that is always right: per destination
//! row, a [`SourceRows`] brings the source into the destination's format
//! and bit alignment, a [`PatternRows`] the pattern, and a [`Writer`]
//! combines them with the destination under the Rop and one mask (plane
//! mask, edge bits, per-pixel selection by colour key or mono
//! transparency), through the byte kernels of `src/kernel.rs`.

use alloc::vec;
use alloc::vec::Vec;

use super::plan::{Class, Plan};
use super::{repeated_row, tile_into, ColorKey, KeyRule, Pattern, Source};
use crate::kernel::{rop3_row, rop_kernel, rop_kernel_masked};
use crate::packed::{self, byte_mask, shift_bits};
use crate::{convert, Format, Rop};

/// Runs `plan` row by row.
pub(super) fn run(plan: &Plan<'_>) {
    let fmt = plan.dst.format;
    let (w, h) = (plan.rect.w, plan.rect.h);
    let max_nb = (7 + w as usize * fmt.bits_per_pixel() as usize).div_ceil(8) + 1;
    // One zero row stands for an unused operand, source or pattern.
    let zero = vec![0u8; max_nb];
    let mut src = SourceRows::new(plan, max_nb);
    let mut pat = PatternRows::new(plan, max_nb);
    let mut out = Writer::new(plan, max_nb);
    for i in 0..h {
        let r = if plan.bottom_up { h - 1 - i } else { i };
        let dy = plan.rect.y as u32 + r;
        let crate::plane::RowSpan {
            offset: doff,
            phase,
            bytes: nb,
        } = plan.dst.span(plan.rect.x as u32, dy, w);
        let (s_row, selects) = src.fetch(plan, &zero, r, phase, nb, &mut out.wmask);
        let p_row = pat.fetch(plan, &zero, dy, phase, nb);
        // SAFETY: the destination span lies inside the destination's
        // validated bytes. Source bytes that overlap it were copied out
        // (here or in the plan); the pattern and temporaries are our own.
        let d_row: &mut [u8] = unsafe { core::slice::from_raw_parts_mut(plan.dst.ptr.add(doff), nb) };
        out.write(plan, d_row, p_row, s_row, selects, phase);
    }
}

/// Source rows in the destination's format and alignment.
struct SourceRows<'a> {
    solid: Vec<u8>,
    /// The live variant's mono background and palette, read once here:
    /// read in the row loop, LLVM may test them speculatively while the
    /// source is another variant, whose bytes there were never written
    /// (memcheck reports every such branch).
    mono_bg: Option<u32>,
    palette: &'a [u32],
    /// The converted, expanded or shifted row.
    temp: Vec<u8>,
    /// A source row read aside (overlapping rows of one stride).
    aside: Vec<u8>,
    argb: Vec<u32>,
}

impl<'a> SourceRows<'a> {
    fn new(plan: &Plan<'a>, max_nb: usize) -> Self {
        let (mono_bg, palette) = match plan.src {
            Source::Mono { bg, .. } => (bg, &[][..]),
            Source::Surface { palette, .. } => (None, palette.unwrap_or(&[])),
            _ => (None, &[][..]),
        };
        SourceRows {
            mono_bg,
            palette,
            solid: match plan.src {
                Source::Solid(v) => repeated_row(plan.dst.format, v, max_nb),
                _ => Vec::new(),
            },
            temp: Vec::new(),
            aside: Vec::new(),
            argb: Vec::new(),
        }
    }

    /// Source row `r`, `nb` bytes at the destination's bit `phase` (`zero`
    /// where the source is not read); fills
    /// `keep` and says so when the source decides which pixels are written
    /// (mono transparency, a source colour key).
    fn fetch<'s>(
        &'s mut self,
        plan: &'s Plan<'_>,
        zero: &'s [u8],
        r: u32,
        phase: usize,
        nb: usize,
        keep: &mut Vec<u8>,
    ) -> (&'s [u8], bool) {
        let (plane, x, y) = match &plan.src {
            _ if !plan.needs_s => return (&zero[..nb], false),
            Source::None => return (&zero[..nb], false),
            Source::Solid(_) => return (&self.solid[..nb], false),
            Source::Surface { plane, x, y, .. } | Source::Mono { plane, x, y, .. } => (plane, *x, *y),
        };
        let w = plan.rect.w as usize;
        let fmt = plan.dst.format;
        let crate::plane::RowSpan {
            offset: soff,
            phase: sphase,
            bytes: snb,
        } = plane.span(x, y + r, plan.rect.w);
        // SAFETY: `span` of a rectangle inside the plane lies inside the
        // bytes its surface validated. Overlapping rows are copied aside
        // before any destination byte is borrowed, so no `&` and `&mut`
        // alias.
        let raw: &'s [u8] = unsafe {
            if plan.overlap {
                self.aside.resize(snb, 0);
                core::ptr::copy(plane.ptr.add(soff), self.aside.as_mut_ptr(), snb);
                core::slice::from_raw_parts(self.aside.as_ptr(), snb)
            } else {
                core::slice::from_raw_parts(plane.ptr.add(soff), snb)
            }
        };
        let sf = plane.format;
        let mut selects = source_key(plan, raw, sphase, phase, nb, keep);
        match &plan.src {
            Source::Mono { fg, .. } => {
                let bg = self.mono_bg;
                self.temp.resize(nb, 0);
                let msb = sf.msb_first();
                let bit =
                    |i: usize| raw[(sphase + i) / 8] & byte_mask(msb, (sphase + i) % 8, (sphase + i) % 8 + 1) != 0;
                for i in 0..w {
                    let v = if bit(i) { *fg } else { bg.unwrap_or(0) };
                    packed::set(fmt, &mut self.temp, phase as u8, i, v);
                }
                if bg.is_none() {
                    keep.resize(nb, 0);
                    pixel_mask(fmt, keep, phase, w, bit);
                    selects = true;
                }
                (&self.temp[..nb], selects)
            }
            Source::Surface { .. } => {
                if sf == fmt && !fmt.is_packed() {
                    return (raw, selects);
                }
                self.temp.resize(nb, 0);
                if sf == fmt {
                    shift_bits(fmt.msb_first(), raw, sphase, &mut self.temp, phase);
                } else if let Some((dec, enc)) = plan.encode {
                    self.argb.resize(w, 0);
                    dec(raw, sphase, &mut self.argb, self.palette);
                    enc(&self.argb, &mut self.temp, phase);
                } else {
                    convert::reindex(sf, raw, sphase, fmt, &mut self.temp, phase, w);
                }
                (&self.temp[..nb], selects)
            }
            _ => (&zero[..nb], selects),
        }
    }
}

/// Where `plan` keys on the source: the pixels of the source row `raw`
/// (from bit `sphase`) that are not the key colour, as a write mask of
/// `nb` bytes at the destination's bit `phase` into `keep`; true then.
fn source_key(plan: &Plan<'_>, raw: &[u8], sphase: usize, phase: usize, nb: usize, keep: &mut Vec<u8>) -> bool {
    let (
        Source::Surface { plane, .. },
        Some(ColorKey {
            value,
            rule: KeyRule::Source,
            mask,
        }),
    ) = (&plan.src, plan.key)
    else {
        return false;
    };
    let (sf, fmt) = (plane.format, plan.dst.format);
    let cm = sf.color_mask() & mask;
    keep.resize(nb, 0);
    pixel_mask(fmt, keep, phase, plan.rect.w as usize, |i| {
        packed::get(sf, raw, sphase as u8, i) & cm != value & cm
    });
    true
}

/// Pattern rows in the destination's format and alignment.
struct PatternRows {
    solid: Vec<u8>,
    temp: Vec<u8>,
}

impl PatternRows {
    fn new(plan: &Plan<'_>, max_nb: usize) -> Self {
        PatternRows {
            solid: match plan.pat {
                Pattern::Solid(v) if plan.needs_p => repeated_row(plan.dst.format, v, max_nb),
                _ => Vec::new(),
            },
            temp: Vec::new(),
        }
    }

    /// The pattern under destination row `dy`.
    fn fetch<'s>(&'s mut self, plan: &Plan<'_>, zero: &'s [u8], dy: u32, phase: usize, nb: usize) -> &'s [u8] {
        match &plan.pat {
            _ if !plan.needs_p => &zero[..nb],
            Pattern::None => &zero[..nb],
            Pattern::Solid(_) => &self.solid[..nb],
            Pattern::Tile {
                data,
                w: pw,
                h: ph,
                stride,
                ox,
                oy,
            } => {
                let py = (dy as i64 - *oy as i64).rem_euclid(*ph as i64) as usize;
                let px0 = (plan.rect.x as i64 - *ox as i64).rem_euclid(*pw as i64) as usize;
                let tile_row = &data[py * stride..py * stride + stride];
                self.temp.resize(nb, 0);
                let (fmt, w) = (plan.dst.format, plan.rect.w as usize);
                tile_into(fmt, tile_row, *pw as usize, px0, &mut self.temp[..nb], phase, w);
                &self.temp[..nb]
            }
        }
    }
}

/// Which pixels of a row [`Writer::select`] writes.
struct Selection {
    /// `wmask` already holds the pixels the source lets through.
    selects: bool,
    /// A colour key on the result: its value and mask.
    result_key: Option<(u32, u32)>,
    /// The bit offset of the row's first pixel in its first byte.
    phase: usize,
    /// The bits of the first and last byte inside the rectangle.
    edges: (u8, u8),
}

/// Writes rows: the Rop kernel under the plane mask, the edge bits of
/// packed rows and any per-pixel selection.
struct Writer {
    /// The plane mask as a row, when it is not all ones.
    mask: Option<Vec<u8>>,
    /// The per-pixel selection of a row (colour key, mono transparency).
    wmask: Vec<u8>,
    /// A result computed aside, or a mask with its edges folded in.
    temp: Vec<u8>,
}

impl Writer {
    fn new(plan: &Plan<'_>, max_nb: usize) -> Self {
        let fmt = plan.dst.format;
        Writer {
            mask: (plan.plane_mask != fmt.value_mask()).then(|| repeated_row(fmt, plan.plane_mask, max_nb)),
            wmask: Vec::new(),
            temp: Vec::new(),
        }
    }

    /// Combines one row; `selects` says that `wmask` holds the pixels the
    /// source lets through.
    fn write(&mut self, plan: &Plan<'_>, d: &mut [u8], p: &[u8], s: &[u8], selects: bool, phase: usize) {
        let fmt = plan.dst.format;
        let nb = d.len();
        let w = plan.rect.w as usize;
        // Edge masks: the bits of the first and last byte that belong to
        // the rectangle (all ones for whole-byte formats).
        let end = phase + w * fmt.bits_per_pixel() as usize - 8 * (nb - 1);
        let msb = fmt.msb_first();
        let (first_m, last_m) = if nb == 1 {
            (byte_mask(msb, phase, end), 0xff)
        } else {
            (byte_mask(msb, phase, 8), byte_mask(msb, 0, end))
        };
        let result_key = match plan.key {
            Some(ColorKey {
                value,
                rule: KeyRule::Result,
                mask,
            }) => Some((value, mask)),
            _ => None,
        };
        if selects || result_key.is_some() {
            let selection = Selection {
                selects,
                result_key,
                phase,
                edges: (first_m, last_m),
            };
            self.select(plan, d, p, s, selection);
        } else if let Some(m) = &self.mask {
            if fmt.is_packed() {
                // Fold the edges into a copy of the plane mask.
                self.temp.resize(nb, 0);
                self.temp.copy_from_slice(&m[..nb]);
                self.temp[0] &= first_m;
                self.temp[nb - 1] &= last_m;
                apply(plan.class, d, p, s, Some(&self.temp[..nb]));
            } else {
                apply(plan.class, d, p, s, Some(&m[..nb]));
            }
        } else if fmt.is_packed() && (first_m != 0xff || last_m != 0xff) {
            // Partial edge bytes masked, the middle at full speed.
            apply(plan.class, &mut d[..1], &p[..1], &s[..1], Some(&[first_m]));
            if nb > 1 {
                let l = nb - 1;
                apply(plan.class, &mut d[1..l], &p[1..l], &s[1..l], None);
                apply(plan.class, &mut d[l..], &p[l..], &s[l..], Some(&[last_m]));
            }
        } else {
            apply(plan.class, d, p, s, None);
        }
    }

    /// Per-pixel selection: the result computed aside, then the kept
    /// pixels written.
    fn select(&mut self, plan: &Plan<'_>, d: &mut [u8], p: &[u8], s: &[u8], selection: Selection) {
        let Selection {
            selects,
            result_key,
            phase,
            edges: (first_m, last_m),
        } = selection;
        let fmt = plan.dst.format;
        let nb = d.len();
        self.temp.resize(nb, 0);
        self.temp.copy_from_slice(d);
        apply(plan.class, &mut self.temp, p, s, None);
        if !selects {
            self.wmask.resize(nb, 0);
            self.wmask.fill(0xff);
        }
        if let Some((value, mask)) = result_key {
            let cm = fmt.color_mask() & mask;
            for i in 0..plan.rect.w as usize {
                if packed::get(fmt, &self.temp, phase as u8, i) & cm == value & cm {
                    packed::set(fmt, &mut self.wmask, phase as u8, i, 0);
                }
            }
        }
        if let Some(m) = &self.mask {
            for (a, b) in self.wmask.iter_mut().zip(m) {
                *a &= b;
            }
        }
        self.wmask[0] &= first_m;
        self.wmask[nb - 1] &= last_m;
        rop_kernel_masked(Rop::COPY)(d, &self.temp, &self.wmask[..nb]);
    }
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
