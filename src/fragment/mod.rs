//! The write model per fragment:
//! scissor → alpha test → stencil test → depth test → stencil and depth
//! updates → blend or logic op → colour write mask → write, in OpenGL's
//! order.
//!
//! Fragments arrive in [`Span`]s (a row of fragments with colour, depth
//! and an optional MSAA coverage mask) and are written into a colour
//! [`Surface`] with an optional [`DepthStencil`] plane. Logic ops are the
//! blit core's [`Rop`]: the same boolean functions, one implementation.

mod accum;
mod alpha;
mod blend;
mod depth;
mod fog;
mod msaa;
mod program;

pub use accum::{AccumBuffer, AccumOp};
pub use alpha::AlphaTest;
pub use blend::{linear_to_srgb, srgb_to_linear, BlendEquation, BlendFactor, BlendState};
pub use depth::{
    CompareFunc, DepthFormat, DepthFunc, DepthState, DepthStencil, DepthValue, StencilFace, StencilOp, StencilState,
};
pub use fog::{Fog, FogMode};
pub use msaa::{alpha_to_coverage, downsample, sample_positions, Multisample};

use crate::{Error, Format, Rect, Rop, StorageMut, Surface};
pub(crate) use depth::{with_rows_of, DepthRows};
pub(crate) use program::{RowLayout, SpanProgram};

/// What the colour stage does with a fragment that passed the tests.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ColorOp {
    /// Write the fragment's colour.
    Replace,
    /// Blend it with the stored colour.
    Blend(BlendState),
    /// Combine the packed pixel bits with a Rop (`glLogicOp`); takes
    /// precedence over blending, as in GL.
    Logic(Rop),
}

/// The per-fragment state: what GL keeps in its context for the
/// per-fragment operations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FragmentState {
    /// Fragments outside are discarded (`None`: no scissor test).
    pub scissor: Option<Rect>,
    /// Stencil test and ops (`None`: disabled).
    pub stencil: Option<StencilState>,
    /// Depth test and write (`None`: disabled, and depth is not written).
    pub depth: Option<DepthState>,
    /// Blend, logic op or plain replace.
    pub color: ColorOp,
    /// `glColorMask` for R, G, B, A.
    pub color_mask: [bool; 4],
    /// Fog applied to the fragment colour before the tests (GL's order).
    pub fog: Option<Fog>,
    /// Ordered 4×4 Bayer dithering when narrowing to formats of fewer
    /// than 8 bits per channel (`GL_DITHER`); off rounds to nearest.
    pub dither: bool,
    /// On multisampled targets, mask each fragment's coverage by its alpha
    /// ([`alpha_to_coverage`]).
    pub alpha_to_coverage: bool,
    /// Discard fragments whose alpha fails a comparison (`None`: off).
    pub alpha_test: Option<AlphaTest>,
}

impl Default for FragmentState {
    fn default() -> Self {
        FragmentState {
            scissor: None,
            stencil: None,
            depth: None,
            color: ColorOp::Replace,
            color_mask: [true; 4],
            fog: None,
            dither: false,
            alpha_to_coverage: false,
            alpha_test: None,
        }
    }
}

/// A row of fragments: fragment `i` lies at `(x + i, y)`.
#[derive(Clone, Copy, Debug)]
pub struct Span<'a> {
    /// Left end.
    pub x: i32,
    /// Row.
    pub y: i32,
    /// Colour per fragment, RGBA8 (straight or premultiplied, as the blend
    /// state expects).
    pub color: &'a [[u8; 4]],
    /// Window-space depth per fragment, in [0, 1] (needed by the depth
    /// test; without it the fragments have depth 0).
    pub depth: Option<&'a [f32]>,
    /// Fog distance per fragment (eye distance for radial fog); without it
    /// fog uses the depth.
    pub fog_coord: Option<&'a [f32]>,
    /// Whether the primitive faces the viewer (selects the stencil face).
    pub front_facing: bool,
    /// Per-fragment sample coverage (bit `s` = sample `s`); `None` covers
    /// every sample. Single-sample targets look at bit 0 only: a fragment
    /// without it is skipped (a discarded fragment).
    pub coverage: Option<&'a [u16]>,
    /// `(dz/dx, dz/dy)` of the primitive, so that multisampled targets
    /// evaluate depth at each sample position.
    pub depth_slope: [f32; 2],
}

impl<'a> Span<'a> {
    /// A front-facing span of colours, no depth.
    pub fn new(x: i32, y: i32, color: &'a [[u8; 4]]) -> Self {
        Span {
            x,
            y,
            color,
            depth: None,
            fog_coord: None,
            front_facing: true,
            coverage: None,
            depth_slope: [0.0; 2],
        }
    }

    /// With per-fragment depths.
    #[must_use]
    pub fn with_depth(mut self, depth: &'a [f32]) -> Self {
        self.depth = Some(depth);
        self
    }

    /// Fragment `i`'s window depth (0 without depths) and its colour after
    /// `fog`, which reads the fog distance or else the depth.
    pub(crate) fn depth_and_color(&self, i: usize, fog: Option<&Fog>) -> (f32, [u8; 4]) {
        let z = self.depth.and_then(|d| d.get(i)).copied().unwrap_or(0.0);
        let c = self.color[i];
        match fog {
            Some(f) => (
                z,
                f.apply(c, self.fog_coord.and_then(|d| d.get(i)).copied().unwrap_or(z)),
            ),
            None => (z, c),
        }
    }
}

/// The 4×4 Bayer matrix, thresholds in sixteenths.
const BAYER4: [[u8; 4]; 4] = [[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]];

/// Packs channels into `format`, dithering narrow channels at `(x, y)`.
#[inline(always)]
fn pack(format: Format, c: [u8; 4], dither: bool, x: u32, y: u32) -> u32 {
    let bits = match format {
        Format::Rgb565Le | Format::Rgb565Be => [5, 6, 5, 0],
        Format::Xrgb1555Le | Format::Xrgb1555Be => [5, 5, 5, 0],
        _ => return format.from_channels(c),
    };
    if !dither {
        return format.from_channels(c);
    }
    // Ordered dither: floor(c·max/255 + (t + 0.5)/16), t the Bayer
    // threshold, so that the average over the 4×4 cell is c·max/255.
    let t = BAYER4[(y & 3) as usize][(x & 3) as usize] as u32;
    let q = |v: u8, n: u32| -> u32 {
        let max = (1u32 << n) - 1;
        ((v as u32 * max * 32 + (2 * t + 1) * 255) / (255 * 32)).min(max)
    };
    let (r, g, b) = (q(c[0], bits[0]), q(c[1], bits[1]), q(c[2], bits[2]));
    match format {
        Format::Rgb565Le | Format::Rgb565Be => r << 11 | g << 5 | b,
        _ => 0x8000 | r << 10 | g << 5 | b,
    }
}

/// Runs the fragments of `span` through the per-fragment operations into
/// `color` and `depth_stencil`. Fragments outside the surface or the
/// scissor are discarded; a depth or stencil test without a plane is
/// skipped, as GL does without an attachment.
///
/// ```
/// use rasterops::fragment::{draw_span, BlendState, ColorOp, FragmentState, Span};
/// use rasterops::{Format, Surface};
/// let mut fb = Surface::new(4, 1, Format::Rgba8888Premul)?;
/// fb.fill(fb.bounds(), 0xff00_00ff); // opaque red
/// let state = FragmentState { color: ColorOp::Blend(BlendState::premultiplied_over()), ..Default::default() };
/// let half_green = [[0, 128, 0, 128]; 4];
/// draw_span(&mut fb, None, &Span::new(0, 0, &half_green), &state)?;
/// assert_eq!(fb.pixel(0, 0), Some(0xff00_807f)); // R 127, G 128, A 255
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// # Errors
///
/// [`Error::UnsupportedConversion`] for a blend (or any mode but logic ops and
/// replace) into an indexed format, [`Error::BufferTooShort`] for a
/// depth/stencil plane smaller than the colour target; both checked before
/// anything is drawn.
pub fn draw_span<C: StorageMut>(
    color: &mut Surface<C>,
    depth_stencil: Option<&mut DepthStencil>,
    span: &Span<'_>,
    state: &FragmentState,
) -> Result<(), Error> {
    draw_span_as(color, depth_stencil, span, state, false)
}

/// [`draw_span`] through the per-fragment reference path only, one
/// fragment at a time: what the compiled span program is tested against.
///
/// # Errors
///
/// As [`draw_span`].
#[doc(hidden)]
pub fn draw_span_reference<C: StorageMut>(
    color: &mut Surface<C>,
    depth_stencil: Option<&mut DepthStencil>,
    span: &Span<'_>,
    state: &FragmentState,
) -> Result<(), Error> {
    draw_span_as(color, depth_stencil, span, state, true)
}

fn draw_span_as<C: StorageMut>(
    color: &mut Surface<C>,
    depth_stencil: Option<&mut DepthStencil>,
    span: &Span<'_>,
    state: &FragmentState,
    reference: bool,
) -> Result<(), Error> {
    check_target(color, depth_stencil.as_deref(), state)?;
    #[cfg(feature = "std")]
    {
        let key = ProgramKey {
            format: color.format(),
            plane: depth_stencil
                .as_deref()
                .map(|d| (d.format(), d.has_stencil(), d.samples())),
            state: *state,
            reference,
            level: crate::cpu::level(),
        };
        LAST_PROGRAM.with(|last| {
            let mut last = last.borrow_mut();
            if last.as_ref().is_none_or(|(k, _)| *k != key) {
                *last = Some((
                    key,
                    SpanProgram::new(color.format(), depth_stencil.as_deref(), state, reference),
                ));
            }
            if let Some((_, program)) = last.as_ref() {
                depth::with_rows_of(depth_stencil, |ds| program.run(color, ds, span));
            }
        });
        Ok(())
    }
    #[cfg(not(feature = "std"))]
    {
        let program = SpanProgram::new(color.format(), depth_stencil.as_deref(), state, reference);
        depth::with_rows_of(depth_stencil, |ds| program.run(color, ds, span));
        Ok(())
    }
}

/// What a compiled [`SpanProgram`] depends on: a caller that draws span
/// after span in one state (a software renderer's inner loop) compiles it
/// once, not once a span (about 1 µs: a row of 1 024 fragments paid about
/// as much for it as for the tests).
#[cfg(feature = "std")]
#[derive(PartialEq)]
struct ProgramKey {
    format: Format,
    plane: Option<(DepthFormat, bool, u32)>,
    state: FragmentState,
    reference: bool,
    level: crate::cpu::Level,
}

#[cfg(feature = "std")]
std::thread_local! {
    /// The last program [`draw_span`] compiled on this thread.
    static LAST_PROGRAM: core::cell::RefCell<Option<(ProgramKey, SpanProgram)>> =
        const { core::cell::RefCell::new(None) };
}

/// The errors of the fragment stage, the same for every span of a draw: a
/// blend into an indexed format, a depth/stencil plane smaller than the
/// colour target.
pub(crate) fn check_target<C: crate::Storage>(
    color: &Surface<C>,
    depth_stencil: Option<&DepthStencil>,
    state: &FragmentState,
) -> Result<(), Error> {
    if color.format().is_indexed() && !matches!(state.color, ColorOp::Logic(_) | ColorOp::Replace) {
        return Err(Error::UnsupportedConversion);
    }
    if let Some(ds) = depth_stencil {
        if ds.width() < color.width() || ds.height() < color.height() {
            return Err(Error::BufferTooShort {
                len: ds.width() as usize * ds.height() as usize,
                needed: color.width() as usize * color.height() as usize,
            });
        }
    }
    Ok(())
}

/// The span's row cut to the scissor and to `bounds` (`None`: empty).
#[inline(always)]
fn span_row(span: &Span<'_>, state: &FragmentState, bounds: Rect) -> Option<Rect> {
    let n = span.color.len();
    let mut row = Rect::new(span.x, span.y, n.min(u32::MAX as usize) as u32, 1);
    if let Some(s) = state.scissor {
        row = row.intersect(s)?;
    }
    row.intersect(bounds)
}

/// A colour write mask as raw bits of `format`: the enabled channels'
/// bits, and the padding bits when R, G and B are all enabled.
pub(crate) fn color_mask_bits(format: Format, mask: [bool; 4]) -> u32 {
    let pad = if mask[..3].iter().all(|&b| b) {
        format.padding_mask()
    } else {
        0
    };
    format.from_channels(mask.map(|b| if b { 255 } else { 0 })) | pad
}

/// One fragment (or one sample of one) as the reference path sees it.
#[derive(Clone, Copy)]
pub(crate) struct Fragment {
    /// The column in the colour surface (a sample's, in a multisampled
    /// one) and the row.
    pub x: u32,
    pub y: u32,
    /// The window depth before quantisation.
    pub z: f32,
    /// The colour, fog applied.
    pub color: [u8; 4],
    pub front_facing: bool,
}

/// One fragment (or one sample of one) through stencil, depth, colour op,
/// mask and write: the single place where the fragment stage writes a
/// pixel. `raw_mask` is [`color_mask_bits`] of the state, computed once
/// per span by the caller. `ds` is the plane and the index of the
/// fragment's sample in it.
pub(crate) fn process_fragment<C: StorageMut>(
    color: &mut Surface<C>,
    ds: Option<(&mut depth::DepthRows<'_>, usize)>,
    fragment: Fragment,
    state: &FragmentState,
    raw_mask: u32,
) {
    let Fragment {
        x,
        y,
        z,
        color: src,
        front_facing,
    } = fragment;
    if state.alpha_test.is_some_and(|t| !t.passes(src[3])) {
        return;
    }
    let format = color.format();
    if let Some((ds, idx)) = ds {
        ds.ready_row(y);
        let face = state.stencil.map(|s| if front_facing { s.front } else { s.back });
        let stencil = face.filter(|_| ds.has_stencil());
        let sv = ds.stencil_at(idx);
        if let Some(f) = stencil {
            if !f.test(sv) {
                ds.set_stencil_at(idx, f.update(sv, f.fail));
                return;
            }
        }
        if let Some(d) = state.depth.filter(|_| ds.format().has_depth()) {
            let zq = ds.format().quantize(z);
            if !d.func.test(zq, ds.depth_at(idx)) {
                if let Some(f) = stencil {
                    ds.set_stencil_at(idx, f.update(sv, f.depth_fail));
                }
                return;
            }
            if d.write {
                ds.set_depth_at(idx, zq);
            }
        }
        if let Some(f) = stencil {
            ds.set_stencil_at(idx, f.update(sv, f.pass));
        }
    }
    if state.color_mask == [false; 4] {
        return;
    }
    let raw = color.pixel(x, y).unwrap_or(0);
    let v = match state.color {
        ColorOp::Logic(rop) => rop.apply(pack(format, src, state.dither, x, y), raw) & format.value_mask(),
        ColorOp::Replace => pack(format, src, state.dither, x, y),
        ColorOp::Blend(b) => pack(format, b.apply(src, format.channels(raw)), state.dither, x, y),
    };
    // Masked channels keep their exact stored bits.
    color.set_pixel(x, y, (v & raw_mask) | (raw & !raw_mask));
}

/// `glClear` of the colour buffer: `rect` ∩ `scissor` (both clipped) set
/// to `rgba` (stored channels) in the channels `mask` enables, through the
/// blit core's fill with a plane mask.
pub fn clear_color<C: StorageMut>(color: &mut Surface<C>, scissor: Option<Rect>, rgba: [u8; 4], mask: [bool; 4]) {
    let f = color.format();
    let r = match scissor {
        Some(s) => match s.intersect(color.bounds()) {
            Some(r) => r,
            None => return,
        },
        None => color.bounds(),
    };
    let m = color_mask_bits(f, mask);
    color.fill_rop(r, f.from_channels(rgba), Rop::COPY, m);
}

/// Composites `src_rect` of `src` onto `dst` at `(dst_x, dst_y)` through
/// the per-fragment operations (typically a blend), both clipped. Source
/// pixels are read as stored channels (see [`Format::channels`]), so a
/// premultiplied source blends as premultiplied.
///
/// ```
/// use rasterops::fragment::{composite, BlendState, ColorOp, FragmentState};
/// use rasterops::{Format, Rect, Surface};
/// let mut dst = Surface::new(2, 1, Format::Rgba8888Premul)?;
/// let mut src = Surface::new(2, 1, Format::Rgba8888Premul)?;
/// src.fill(src.bounds(), 0x8000_0080); // 50 % red, premultiplied
/// let over = FragmentState { color: ColorOp::Blend(BlendState::premultiplied_over()), ..Default::default() };
/// composite(&src, src.bounds(), &mut dst, 0, 0, &over)?;
/// assert_eq!(dst.pixel(1, 0), Some(0x8000_0080));
/// # Ok::<(), rasterops::Error>(())
/// ```
///
/// # Errors
///
/// As [`draw_span`] for the destination.
pub fn composite<S: crate::Storage, D: StorageMut>(
    src: &Surface<S>,
    src_rect: Rect,
    dst: &mut Surface<D>,
    dst_x: i32,
    dst_y: i32,
    state: &FragmentState,
) -> Result<(), Error> {
    let Some((s, dx, dy)) = crate::clip_blit(
        src_rect,
        (src.width(), src.height()),
        dst_x,
        dst_y,
        (dst.width(), dst.height()),
    ) else {
        return Ok(());
    };
    check_target(dst, None, state)?;
    #[cfg(feature = "parallel")]
    if crate::bands::wants_split::<D>(Rect::new(dx, dy, s.w, s.h)) {
        // The destination is borrowed exclusively: a plain view of the
        // source serves every band.
        let src = src.view(s)?;
        let rows = |band: &mut crate::SurfaceMut<'_>, r: Rect, y0: u32| {
            let from = Rect::new(r.x - dx, r.y + y0 as i32 - dy, r.w, r.h);
            composite_rows(&src, from, band, (r.x, r.y), &in_band(state, y0))
        };
        if let Some(done) = crate::bands::split_rows(dst, Rect::new(dx, dy, s.w, s.h), rows) {
            return done;
        }
    }
    composite_rows(src, s, dst, (dx, dy), state)
}

/// `state` for a band of rows whose row 0 is the target's row `y0`: its
/// scissor moved with the rows.
#[cfg(feature = "parallel")]
fn in_band(state: &FragmentState, y0: u32) -> FragmentState {
    FragmentState {
        scissor: state
            .scissor
            .map(|c| Rect::new(c.x, c.y.saturating_sub(y0 as i32), c.w, c.h)),
        ..*state
    }
}

/// [`composite`] of `s` (inside `src`) to `(dx, dy)`, clipped already.
fn composite_rows<S: crate::Storage, D: StorageMut>(
    src: &Surface<S>,
    s: Rect,
    dst: &mut Surface<D>,
    (dx, dy): (i32, i32),
    state: &FragmentState,
) -> Result<(), Error> {
    let f = src.format();
    let program = SpanProgram::new(dst.format(), None, state, false);
    let mut colors: alloc::vec::Vec<[u8; 4]> = alloc::vec::Vec::with_capacity(s.w as usize);
    for r in 0..s.h {
        let row = src.row(s.y as u32 + r).ok_or(Error::EmptyRect)?;
        // Byte-order RGBA rows are the span's colours as they are.
        let colors: &[[u8; 4]] = if matches!(f, Format::Rgba8888 | Format::Rgba8888Premul) {
            bytemuck::cast_slice(&row[s.x as usize * 4..(s.x as usize + s.w as usize) * 4])
        } else {
            colors.clear();
            colors.extend((0..s.w).map(|i| f.channels(src.pixel(s.x as u32 + i, s.y as u32 + r).unwrap_or(0))));
            &colors
        };
        program.run(dst, None, &Span::new(dx, dy + r as i32, colors));
    }
    Ok(())
}

/// Fills `rect` (clipped) with one colour through the per-fragment
/// operations (a translucent fill is a blend state and a colour).
///
/// # Errors
///
/// As [`draw_span`] for the destination.
pub fn fill_rect<D: StorageMut>(
    dst: &mut Surface<D>,
    rect: Rect,
    rgba: [u8; 4],
    state: &FragmentState,
) -> Result<(), Error> {
    let Some(r) = rect.intersect(dst.bounds()) else {
        return Ok(());
    };
    check_target(dst, None, state)?;
    #[cfg(feature = "parallel")]
    if let Some(done) =
        crate::bands::split_rows(dst, r, |band, r, y0| fill_rect_rows(band, r, rgba, &in_band(state, y0)))
    {
        return done;
    }
    fill_rect_rows(dst, r, rgba, state)
}

/// [`fill_rect`] of a rectangle inside `dst`.
fn fill_rect_rows<D: StorageMut>(
    dst: &mut Surface<D>,
    r: Rect,
    rgba: [u8; 4],
    state: &FragmentState,
) -> Result<(), Error> {
    if let Some(solid) = program::solid_over(dst.format(), state) {
        let Some(r) = state.scissor.map_or(Some(r), |s| s.intersect(r)) else {
            return Ok(());
        };
        let (x0, x1) = (r.x as usize * 4, r.right() as usize * 4);
        let stride = dst.stride();
        let bytes = dst.bytes_mut();
        let from = r.y as usize * stride;
        if let Some(bytes) = bytes.get_mut(from..) {
            let rows = program::SolidRows {
                bytes,
                stride,
                span: x0..x1,
                rows: r.h as usize,
            };
            // SAFETY: `solid_over` picks the AVX2 twin only on a CPU with
            // AVX2.
            unsafe { solid(rows, rgba) };
        }
        return Ok(());
    }
    let program = SpanProgram::new(dst.format(), None, state, false);
    let colors = alloc::vec![rgba; r.w as usize];
    for y in r.y..r.bottom() as i32 {
        program.run(dst, None, &Span::new(r.x, y, &colors));
    }
    Ok(())
}
