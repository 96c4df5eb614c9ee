//! Multisampling: colour stored per sample, shaded once per pixel, depth
//! and stencil tested per sample, resolved by a box filter.
//!
//! Sample positions are the Vulkan standard locations (the D3D standard
//! patterns), in pixel units from the pixel's top-left corner.

use alloc::vec::Vec;

use super::{FragmentState, Span};
use crate::{Error, Format, StorageMut, Surface};

const P1: [(f32, f32); 1] = [(0.5, 0.5)];
const P2: [(f32, f32); 2] = [(0.75, 0.75), (0.25, 0.25)];
const P4: [(f32, f32); 4] = [(0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)];
const P8: [(f32, f32); 8] = [
    (0.5625, 0.3125),
    (0.4375, 0.6875),
    (0.8125, 0.5625),
    (0.3125, 0.1875),
    (0.1875, 0.8125),
    (0.0625, 0.4375),
    (0.6875, 0.9375),
    (0.9375, 0.0625),
];
const P16: [(f32, f32); 16] = [
    (0.5625, 0.5625),
    (0.4375, 0.3125),
    (0.3125, 0.625),
    (0.75, 0.4375),
    (0.1875, 0.375),
    (0.625, 0.8125),
    (0.8125, 0.6875),
    (0.6875, 0.1875),
    (0.375, 0.875),
    (0.5, 0.0625),
    (0.25, 0.125),
    (0.125, 0.75),
    (0.0, 0.5),
    (0.9375, 0.25),
    (0.875, 0.9375),
    (0.0625, 0.0),
];

/// The standard sample positions for 1, 2, 4, 8 or 16 samples; `None` for
/// other counts.
pub fn sample_positions(samples: u32) -> Option<&'static [(f32, f32)]> {
    Some(match samples {
        1 => &P1,
        2 => &P2,
        4 => &P4,
        8 => &P8,
        16 => &P16,
        _ => return None,
    })
}

/// A multisampled colour buffer: `samples` stored colours per pixel, kept
/// side by side (sample `s` of pixel `x` is column `x * samples + s` of
/// the underlying surface).
#[derive(Clone, Debug)]
pub struct Multisample {
    width: u32,
    height: u32,
    samples: u32,
    color: Surface<Vec<u8>>,
}

impl Multisample {
    /// A zeroed buffer of `samples` (1, 2, 4, 8, 16) per pixel. Other
    /// counts are [`Error::UnsupportedSampleCount`]; indexed formats
    /// [`Error::UnsupportedConversion`] (samples are resolved by
    /// averaging colours).
    ///
    /// # Errors
    ///
    /// [`Error::UnsupportedSampleCount`] for a count other than 1, 2, 4, 8 or
    /// 16, [`Error::UnsupportedConversion`] for an indexed format; as
    /// [`Surface::new`] for the samples' memory (`width * samples` wide).
    pub fn new(width: u32, height: u32, samples: u32, format: Format) -> Result<Self, Error> {
        check_samples(samples)?;
        if format.is_indexed() {
            return Err(Error::UnsupportedConversion);
        }
        let w = width.checked_mul(samples).ok_or(Error::Overflow)?;
        Ok(Multisample {
            width,
            height,
            samples,
            color: Surface::new(w, height, format)?,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Samples per pixel.
    pub fn samples(&self) -> u32 {
        self.samples
    }
    /// The samples as one surface (`width * samples` wide).
    pub fn samples_surface(&self) -> &Surface<Vec<u8>> {
        &self.color
    }

    /// Sets every sample to `rgba` (stored channels).
    pub fn clear(&mut self, rgba: [u8; 4]) {
        let f = self.color.format();
        self.color.fill(self.color.bounds(), f.from_channels(rgba));
    }

    /// Runs a span through the per-fragment operations: each fragment's
    /// colour is computed once (fog included) and written to every sample
    /// its coverage mask (`span.coverage`, bit `s` = sample `s`; none =
    /// all) enables, after the stencil and depth tests *of that sample*.
    /// A sample's depth is the fragment depth plus the span's depth slope
    /// times the sample's offset from the pixel centre. With
    /// `state.alpha_to_coverage`, the coverage is also masked by the
    /// fragment's alpha (see [`alpha_to_coverage`]).
    ///
    /// # Errors
    ///
    /// [`Error::FormatMismatch`] for a depth/stencil plane of another sample
    /// count or smaller than the buffer.
    pub fn draw_span(
        &mut self,
        depth_stencil: Option<&mut super::DepthStencil>,
        span: &Span<'_>,
        state: &FragmentState,
    ) -> Result<(), Error> {
        self.draw_span_as(depth_stencil, span, state, false)
    }

    /// [`Multisample::draw_span`] through the per-sample reference path
    /// only: what the compiled span program is tested against.
    ///
    /// # Errors
    ///
    /// As [`Multisample::draw_span`].
    #[doc(hidden)]
    pub fn draw_span_reference(
        &mut self,
        depth_stencil: Option<&mut super::DepthStencil>,
        span: &Span<'_>,
        state: &FragmentState,
    ) -> Result<(), Error> {
        self.draw_span_as(depth_stencil, span, state, true)
    }

    fn draw_span_as(
        &mut self,
        depth_stencil: Option<&mut super::DepthStencil>,
        span: &Span<'_>,
        state: &FragmentState,
        reference: bool,
    ) -> Result<(), Error> {
        self.check(depth_stencil.as_deref())?;
        let program = self.program(depth_stencil.as_deref(), state, reference);
        self.run(&program, depth_stencil, span);
        Ok(())
    }

    /// The plane must have this buffer's sample count and cover it.
    pub(crate) fn check(&self, ds: Option<&super::DepthStencil>) -> Result<(), Error> {
        match ds {
            Some(ds) if ds.samples() != self.samples || ds.width() < self.width || ds.height() < self.height => {
                Err(Error::FormatMismatch)
            }
            _ => Ok(()),
        }
    }

    /// The fragment stage compiled for this buffer and `ds`.
    pub(crate) fn program(
        &self,
        ds: Option<&super::DepthStencil>,
        state: &FragmentState,
        reference: bool,
    ) -> super::SpanProgram {
        super::SpanProgram::with_samples(self.color.format(), ds, state, self.samples, reference)
    }

    /// The samples' colours, `width · samples` columns of them.
    pub(crate) fn color_mut(&mut self) -> &mut Surface<Vec<u8>> {
        &mut self.color
    }

    /// Runs `span` through `program` (built by [`Multisample::program`]).
    pub(crate) fn run(
        &mut self,
        program: &super::SpanProgram,
        depth_stencil: Option<&mut super::DepthStencil>,
        span: &Span<'_>,
    ) {
        let pos = sample_positions(self.samples).unwrap_or(&P1);
        super::depth::with_rows_of(depth_stencil, |ds| program.run_ms(&mut self.color, ds, span, pos));
    }

    /// Averages each pixel's samples into `dst` (a box filter on the
    /// stored channels, rounded to nearest). The average is taken in the
    /// values as stored: for sRGB-encoded content that is not linear light
    /// (use [`Multisample::resolve_srgb`] for that).
    ///
    /// # Errors
    ///
    /// None in practice (the rows read are inside both surfaces); the `Result`
    /// is kept for the converting path.
    pub fn resolve<D: StorageMut>(&self, dst: &mut Surface<D>) -> Result<(), Error> {
        self.resolve_with(dst, false)
    }

    /// As [`Multisample::resolve`], decoding R, G, B from sRGB to linear
    /// light before averaging and encoding after.
    ///
    /// # Errors
    ///
    /// As [`Multisample::resolve`].
    pub fn resolve_srgb<D: StorageMut>(&self, dst: &mut Surface<D>) -> Result<(), Error> {
        self.resolve_with(dst, true)
    }

    fn resolve_with<D: StorageMut>(&self, dst: &mut Surface<D>, srgb: bool) -> Result<(), Error> {
        let (w, h) = (self.width.min(dst.width()), self.height.min(dst.height()));
        let (sf, df) = (self.color.format(), dst.format());
        let n = self.samples as usize;
        // The common case, RGBA8 bytes to the same layout: a byte loop.
        if !srgb && sf == df && sf.bytes_per_pixel() == Some(4) {
            for y in 0..h {
                let src = &self.color.row(y).ok_or(Error::EmptyRect)?[..w as usize * n * 4];
                let out = &mut dst.row_mut(y).ok_or(Error::EmptyRect)?[..w as usize * 4];
                resolve_row_rgba8(out, src, n);
            }
            return Ok(());
        }
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0f32; 4];
                let mut sum = [0u32; 4];
                for s in 0..self.samples {
                    let c = sf.channels(self.color.pixel(x * self.samples + s, y).unwrap_or(0));
                    for k in 0..4 {
                        sum[k] += c[k] as u32;
                        acc[k] += if srgb && k < 3 {
                            super::srgb_to_linear(c[k])
                        } else {
                            c[k] as f32 / 255.0
                        };
                    }
                }
                let out: [u8; 4] = core::array::from_fn(|k| {
                    if srgb && k < 3 {
                        super::linear_to_srgb(acc[k] / self.samples as f32)
                    } else {
                        ((sum[k] + self.samples / 2) / self.samples) as u8
                    }
                });
                dst.set_pixel(x, y, df.from_channels(out));
            }
        }
        Ok(())
    }
}

/// `out[x] = round(mean of the n samples)` per byte.
fn resolve_row_rgba8(out: &mut [u8], src: &[u8], n: usize) {
    if n == 4 {
        for (o, s) in out.chunks_exact_mut(4).zip(src.chunks_exact(16)) {
            for c in 0..4 {
                let t = s[c] as u16 + s[4 + c] as u16 + s[8 + c] as u16 + s[12 + c] as u16;
                o[c] = ((t + 2) >> 2) as u8;
            }
        }
        return;
    }
    for (o, s) in out.chunks_exact_mut(4).zip(src.chunks_exact(4 * n)) {
        for c in 0..4 {
            let t: u32 = (0..n).map(|k| s[4 * k + c] as u32).sum();
            o[c] = ((t + n as u32 / 2) / n as u32) as u8;
        }
    }
}

/// The coverage mask alpha-to-coverage derives from `alpha`: the number of
/// samples is `alpha / 255 · samples` rounded with an ordered-dither
/// threshold that varies over a 4×4 pixel block, so that foliage and fences
/// average to their alpha; which samples are chosen rotates with the
/// position too.
///
/// `samples` is 1, 2, 4, 8 or 16 (the counts [`sample_positions`] knows);
/// any other count is [`Error::UnsupportedSampleCount`].
///
/// ```
/// use rasterops::fragment::alpha_to_coverage;
/// assert_eq!(alpha_to_coverage(255, 4, 0, 0), Ok(0b1111));
/// assert_eq!(alpha_to_coverage(0, 4, 0, 0), Ok(0));
/// assert!(alpha_to_coverage(255, 3, 0, 0).is_err());
/// ```
///
/// # Errors
///
/// [`Error::UnsupportedSampleCount`] for a count [`sample_positions`] does not
/// know.
pub fn alpha_to_coverage(alpha: u8, samples: u32, x: u32, y: u32) -> Result<u16, Error> {
    check_samples(samples)?;
    Ok(coverage_of_alpha(alpha, samples, x, y))
}

/// [`Error::UnsupportedSampleCount`] unless [`sample_positions`] knows
/// `samples`: the one check every multisampled constructor makes.
pub(crate) fn check_samples(samples: u32) -> Result<(), Error> {
    match sample_positions(samples) {
        Some(_) => Ok(()),
        None => Err(Error::UnsupportedSampleCount { samples }),
    }
}

/// [`alpha_to_coverage`] for a count already checked.
pub(super) fn coverage_of_alpha(alpha: u8, samples: u32, x: u32, y: u32) -> u16 {
    const BAYER4: [[u32; 4]; 4] = [[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]];
    let t = BAYER4[(y & 3) as usize][(x & 3) as usize];
    // floor(alpha·S/255 + (t + 0.5)/16), in integers.
    let k = ((alpha as u32 * samples * 32 + (2 * t + 1) * 255) / (255 * 32)).min(samples);
    if k == 0 {
        return 0;
    }
    let ones: u32 = if k >= 16 { 0xffff } else { (1 << k) - 1 };
    let all: u32 = if samples >= 16 { 0xffff } else { (1 << samples) - 1 };
    let rot = (x.wrapping_mul(3) ^ y.wrapping_mul(5)) % samples;
    // Rotate the k chosen samples within the `samples` bits (rot < samples).
    (((ones << rot) | (ones >> (samples - rot))) & all) as u16
}

/// Supersampling's resolve: averages each `fx × fy` block of `src` into
/// one pixel of `dst` (a box filter on stored channels, rounded to
/// nearest). Render `fx`, `fy` times larger, then call this: the reference
/// that multisampling is compared with.
///
/// # Errors
///
/// [`Error::ZeroSize`] for a zero factor.
pub fn downsample<S: crate::Storage, D: StorageMut>(
    src: &Surface<S>,
    dst: &mut Surface<D>,
    fx: u32,
    fy: u32,
) -> Result<(), Error> {
    if fx == 0 || fy == 0 {
        return Err(Error::ZeroSize);
    }
    let (w, h) = (
        (src.width() / fx).min(dst.width()),
        (src.height() / fy).min(dst.height()),
    );
    let (sf, df) = (src.format(), dst.format());
    // A block can hold up to 2^48 pixels (factors up to the surface
    // limit): count and sum in u64. The pixels visited are at most the
    // source's, so the loops end.
    let n = fx as u64 * fy as u64;
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u64; 4];
            for j in 0..fy {
                for i in 0..fx {
                    let c = sf.channels(src.pixel(x * fx + i, y * fy + j).unwrap_or(0));
                    for k in 0..4 {
                        sum[k] += c[k] as u64;
                    }
                }
            }
            dst.set_pixel(x, y, df.from_channels(sum.map(|v| ((v + n / 2) / n) as u8)));
        }
    }
    Ok(())
}
