//! The plan of one blit: the validated, clipped job looked at once. Which
//! operands the Rop needs, whether source and destination share bytes (and
//! the snapshot or the row order that makes it safe, decided here for
//! every strategy), the conversion, and the one strategy that runs it,
//! picked from [`Plan::strategy`]'s table of fast paths with the general
//! row loop as the fallback.

use alloc::vec;
use alloc::vec::Vec;

use super::{ColorKey, Job, KeyRule, Pattern, Source};
use crate::convert::{self, Decode, Encode};
use crate::plane::{Plane, PlaneMut};
use crate::{Error, Rect, Rop, Rop3};

/// How the boolean function is evaluated, decided once per call.
#[derive(Clone, Copy)]
pub(super) enum Class {
    /// Two operands, source and destination.
    Sd(Rop),
    /// Two operands, pattern and destination.
    Pd(Rop),
    /// All three.
    Psd(Rop3),
}

/// The loop that runs a plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Strategy {
    /// Glyphs in copy mode straight into a byte format.
    MonoDirect,
    /// Whole-byte pixels of one format under a two-operand mode.
    SameFormat(Rop),
    /// A solid source into whole-byte pixels under a two-operand mode.
    Solid(Rop),
    /// Packed pixels of one format at any bit offsets (the original BitBlt).
    Packed(Rop),
    /// Bytes shared by source and destination walked in address order,
    /// forward if true (`Walk::Forward`/`Backward`): semantics, not a
    /// shortcut, so it is taken with the fast paths off too.
    Walked(Rop, bool),
    /// A copy between 32-bit formats that only moves bytes (see
    /// `convert::byte_permutation`): the source byte of each destination
    /// byte, 4 for 0xFF.
    Permute([u8; 4]),
    /// Anything, row by row: the path that is always right.
    General,
}

/// A job looked at once.
pub(super) struct Plan<'a> {
    pub dst: PlaneMut,
    pub rect: Rect,
    pub src: Source<'a>,
    pub pat: Pattern,
    pub class: Class,
    /// The plane mask, cut to the format's bits.
    pub plane_mask: u32,
    pub key: Option<ColorKey>,
    pub needs_s: bool,
    pub needs_p: bool,
    /// False when the job writes nothing (mode 5, an empty mask or rect).
    pub writes: bool,
    /// Source and destination rows share bytes (same stride): each source
    /// row is read aside before its destination row is written.
    pub overlap: bool,
    /// Rows walk bottom up (the destination lies after the source).
    pub bottom_up: bool,
    /// Decoder and encoder of a converting source.
    pub encode: Option<(Decode, Encode)>,
    /// The walk order that applies: the caller's where source and
    /// destination share bytes of one whole-byte format under a
    /// two-operand mode, else `Memmove`.
    walk: super::Walk,
    /// The source rectangle, copied out when no row order is safe; the
    /// source plane then points into it.
    _snapshot: Vec<u8>,
}

impl<'a> Plan<'a> {
    /// The plan of `job`, before [`Plan::prepare`]. Built in place in its
    /// caller (a glyph's whole blit costs little more than its plan).
    #[inline(always)]
    pub fn new(job: Job<'a>) -> Plan<'a> {
        let rop = job.rop;
        let class = if !rop.uses_pattern() {
            Class::Sd(rop.as_rop_sd().unwrap_or(Rop::NOOP))
        } else if !rop.uses_source() {
            Class::Pd(rop.as_rop_pd().unwrap_or(Rop::NOOP))
        } else {
            Class::Psd(rop)
        };
        // The source is read when the function needs it, and also when it
        // decides which pixels are written (mono transparency, source key).
        let source_key = matches!(
            job.key,
            Some(ColorKey {
                rule: KeyRule::Source,
                ..
            })
        );
        let needs_s = rop.uses_source() || matches!(job.src, Source::Mono { bg: None, .. }) || source_key;
        // D stays D: mode 5, or a mask that lets nothing through, never writes.
        let plane_mask = job.plane_mask & job.dst.format.value_mask();
        let writes = rop != Rop3::NOP && plane_mask != 0 && !job.rect.is_empty();
        Plan {
            dst: job.dst,
            rect: job.rect,
            src: job.src,
            pat: job.pat,
            class,
            plane_mask,
            key: job.key,
            needs_s,
            needs_p: rop.uses_pattern(),
            writes,
            overlap: false,
            bottom_up: false,
            encode: None,
            walk: job.walk,
            _snapshot: Vec::new(),
        }
    }

    /// The overlap decision and the conversion check.
    #[inline(always)]
    pub fn prepare(&mut self) -> Result<(), Error> {
        self.decide_overlap();
        self.check_conversion()
    }

    /// Whether the source touches the destination's bytes, and what makes
    /// reading it safe: a row order for rows of one stride, else a copy of
    /// the whole source rectangle. A mono source (a glyph in video memory)
    /// is always copied out: it is small, and the direct mono loop then
    /// never reads what it has written.
    fn decide_overlap(&mut self) {
        // Kept below only where it applies.
        let walk = core::mem::take(&mut self.walk);
        let (w, h) = (self.rect.w, self.rect.h);
        let (dlo, dhi) = self.dst.addresses(self.rect.x as u32, self.rect.y as u32, w, h);
        let mono = matches!(self.src, Source::Mono { .. });
        let dst_stride = self.dst.stride;
        let needs_s = self.needs_s;
        let (Source::Surface { plane, x, y, .. } | Source::Mono { plane, x, y, .. }) = &mut self.src else {
            return;
        };
        let (slo, shi) = plane.addresses(*x, *y, w, h);
        if !(needs_s && slo < dhi && dlo < shi) {
            return;
        }
        let whole_bytes = plane.format == self.dst.format && plane.format.bytes_per_pixel().is_some();
        if walk != super::Walk::Memmove && whole_bytes && !mono {
            if let Class::Sd(_) = self.class {
                // Read in address order, what was written included.
                self.walk = walk;
                return;
            }
        }
        if plane.stride == dst_stride && !mono {
            // Walk away from the overlap (memmove's rule, row by row).
            self.overlap = true;
            self.bottom_up = dlo > slo;
            return;
        }
        let crate::plane::RowSpan {
            offset: off0,
            phase,
            bytes: nb,
        } = plane.span(*x, *y, w);
        let mut snapshot = vec![0u8; nb * h as usize];
        for (r, row) in snapshot.chunks_exact_mut(nb).enumerate() {
            // SAFETY: the row lies inside the plane (validated by its
            // surface); `snapshot` is our own allocation.
            unsafe { core::ptr::copy_nonoverlapping(plane.ptr.add(off0 + r * plane.stride), row.as_mut_ptr(), nb) };
        }
        *plane = Plane {
            ptr: snapshot.as_ptr(),
            layout: crate::plane::Layout {
                len: snapshot.len(),
                stride: nb,
                format: plane.format,
                width: w,
                height: h,
                bit_offset: phase as u8,
            },
        };
        (*x, *y) = (0, 0);
        // The heap buffer does not move with the plan.
        self._snapshot = snapshot;
    }

    /// A surface source must convert to the destination's format.
    pub fn check_conversion(&mut self) -> Result<(), Error> {
        let fmt = self.dst.format;
        if let Source::Surface { plane, palette, .. } = &self.src {
            super::check_conversion(plane.format, fmt, palette.is_some())?;
            if plane.format != fmt && !fmt.is_indexed() {
                self.encode = Some((convert::decoder(plane.format), convert::encoder(fmt)?));
            }
        }
        Ok(())
    }

    /// The strategy, from one table: the first fast path whose conditions
    /// hold, else the general loop (always, with fast paths switched off).
    pub fn strategy(&self) -> Strategy {
        if let (super::Walk::Forward | super::Walk::Backward, Class::Sd(r)) = (self.walk, self.class) {
            return Strategy::Walked(r, self.walk == super::Walk::Forward);
        }
        if !super::fast_paths_enabled() {
            return Strategy::General;
        }
        let fmt = self.dst.format;
        let plain = self.plane_mask == fmt.value_mask() && self.key.is_none();
        let same = matches!(&self.src, Source::Surface { plane, .. } if plane.format == fmt);
        let packed = fmt.is_packed();
        let permute = match &self.src {
            Source::Surface {
                plane, palette: None, ..
            } if plain && !self.overlap && plane.format != fmt => convert::byte_permutation(plane.format, fmt),
            _ => None,
        };
        match (self.class, &self.src, permute) {
            (Class::Sd(Rop::COPY), Source::Mono { .. }, _) if plain && !packed => Strategy::MonoDirect,
            (Class::Sd(Rop::COPY), Source::Surface { .. }, Some(t)) => Strategy::Permute(t),
            (Class::Sd(r), Source::Surface { .. }, _) if plain && same && !packed => Strategy::SameFormat(r),
            (Class::Sd(r), Source::Solid(_), _) if plain && !packed => Strategy::Solid(r),
            (Class::Sd(r), Source::Surface { .. }, _) if plain && same && packed && !self.overlap => {
                Strategy::Packed(r)
            }
            _ => Strategy::General,
        }
    }
}

/// The plan's lean entry, for the commonest small job: a copy in copy
/// mode, every plane, no key, memmove order, between planes of one
/// whole-byte format (a sprite, a dirty rectangle, a scroll). It decides
/// what [`Plan::new`] would (the same-format rows, and the overlap and
/// row order by the same address rule as `decide_overlap`) without
/// building a plan, and returns false, having done nothing, for anything
/// else (overlapping planes of different strides among it: they take the
/// snapshot).
pub(super) fn plain_copy(
    dst: &PlaneMut,
    rect: Rect,
    src: &Plane,
    sx: u32,
    sy: u32,
    opts: &super::BlitOptions<'_>,
) -> bool {
    let fmt = dst.format;
    let plain = super::fast_paths_enabled()
        && opts.rop == Rop::COPY
        && opts.color_key.is_none()
        && opts.palette.is_none()
        && opts.walk == super::Walk::Memmove
        && opts.plane_mask & fmt.value_mask() == fmt.value_mask()
        && src.format == fmt
        && fmt.bytes_per_pixel().is_some();
    if !plain || rect.is_empty() {
        return false;
    }
    let (w, h) = (rect.w, rect.h);
    // Both planes' rows, bounds-checked once; their byte ranges are the
    // addresses `decide_overlap` compares.
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, w, h);
    let (s0, _) = src.rows(sx, sy, w, h);
    let last = (h as usize - 1) * dst.stride;
    let (dlo, slo) = (dst.ptr as usize + d0, src.ptr as usize + s0);
    let (dhi, shi) = (dlo + last + nb, slo + (h as usize - 1) * src.stride + nb);
    let overlap = slo < dhi && dlo < shi;
    if overlap && src.stride != dst.stride {
        return false;
    }
    let rows = super::rows::RowPair {
        dst,
        d0,
        src,
        s0,
        nb,
        h: h as usize,
    };
    crate::route::taken("blit:plain_copy");
    super::rows::same_format_rows(rows, Rop::COPY, overlap, dlo > slo);
    true
}

/// The lean entry of a fill (`Surface::fill`): copy mode, every plane, a
/// whole-byte format. A solid source shares no bytes with anything, so
/// there is no overlap to decide; anything else returns false, having done
/// nothing.
pub(super) fn plain_fill(dst: &PlaneMut, rect: Rect, raw: u32, rop: Rop, plane_mask: u32) -> bool {
    let fmt = dst.format;
    let plain = super::fast_paths_enabled()
        && rop == Rop::COPY
        && plane_mask & fmt.value_mask() == fmt.value_mask()
        && fmt.bytes_per_pixel().is_some();
    if !plain || rect.is_empty() {
        return false;
    }
    crate::route::taken("blit:plain_fill");
    super::rows::fill(dst, rect, raw);
    true
}
