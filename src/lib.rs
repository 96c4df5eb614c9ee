//! # rasterops
//!
//! Memory as a two-dimensional array of pixels, written the way framebuffer
//! hardware writes it: read the destination, combine it with the source,
//! write the result.
//!
//! The layers, bottom to top (each uses only the ones below it):
//!
//! - [`Surface`]: a rectangle of memory in one [`Format`], owned or a view
//!   over your bytes with any stride, sub-views zero-copy.
//! - [`Rop`]: the 16 boolean write modes (X11 / OpenGL numbering), with
//!   conversions from X11, GL, Win32 `R2_*`; [`Rop3`]: the 256 ternary codes.
//! - [`blit`]: block transfers (copy, overlap-safe scroll, fill, pattern
//!   fill, mono colour expansion, colour key), all under a Rop and a plane
//!   mask, all clipped.
//! - [`fragment`]: the per-fragment write model: depth and stencil planes,
//!   exact blending, logic ops (the same Rops), fog, dithering, the
//!   accumulation buffer, multisampling.
//! - [`texture`]: mip-mapped textures and samplers, environment maps.
//! - [`raster`]: triangles clipped in homogeneous space, rasterized with
//!   the top-left rule, interpolated perspective-correctly, shaded, and
//!   written through [`fragment`].
//!
//! Where is a pixel written? A blit looks at its clipped job once and picks
//! one loop for it (a fast row loop, or the general one that is always
//! right), ending in one byte loop per write mode; a fragment goes through
//! a per-draw program of the GL fragment stages ([`fragment::draw_span`]),
//! tested against the one-fragment-at-a-time [`fragment::draw_span_reference`].
//!
//! ```
//! use rasterops::{blit, BlitOptions, Format, Rect, Rop, Surface};
//! let mut screen = Surface::new(320, 200, Format::Xrgb8888)?;
//! screen.fill(Rect::new(0, 0, 320, 200), 0x00_20_40_80);
//! // Scroll up by 8 rows (overlapping copy), then XOR a cursor.
//! screen.copy_within(Rect::new(0, 8, 320, 192), 0, 0, &BlitOptions::new())?;
//! screen.fill_rop(Rect::new(10, 10, 8, 8), 0x00ff_ffff, Rop::XOR, !0);
//! # Ok::<(), rasterops::Error>(())
//! ```
//!
//! Without default features the crate is `#![no_std]` with `alloc`.
//! Features: `std`, `tiny-skia` (pixmap interop), `png` (the `image`
//! crate), all on by default; `embedded-graphics` (a `DrawTarget`).
#![warn(missing_debug_implementations)]
#![no_std]
#![deny(missing_docs)]
#![cfg_attr(docsrs, feature(doc_cfg))]

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "parallel")]
mod bands;
pub mod blit;
mod convert;
pub mod cpu;
#[cfg(feature = "embedded-graphics")]
pub mod eg;
mod error;
mod float;
pub mod format;
pub mod fragment;
mod kernel;
mod packed;
mod plane;
pub mod raster;
mod rect;
mod rop;
#[doc(hidden)]
pub mod route;
mod surface;
#[cfg(test)]
mod test_rng;
pub mod texture;

#[cfg(any(feature = "tiny-skia", feature = "png"))]
pub mod interop;

/// The README's example, compiled and run as a doctest.
#[cfg(all(doctest, feature = "std"))]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

pub use blit::{BlitOptions, Brush, ColorKey, KeyRule, MonoOptions, Walk};
pub use error::Error;
pub use format::{Format, Pixel, PixelFormat};
pub use rect::{clip_blit, exposed, Exposed, Rect};
pub use rop::{Rop, Rop3};

#[cfg(feature = "parallel")]
#[doc(hidden)]
pub use bands::with_split_from;

/// Without the `parallel` feature no 2D call is shared out: `f` as it is.
#[cfg(not(feature = "parallel"))]
#[doc(hidden)]
pub fn with_split_from<R>(_pixels: u64, f: impl FnOnce() -> R) -> R {
    f()
}
pub use surface::{OwnedSurface, RawBytes, Storage, StorageMut, Surface, SurfaceMut, SurfaceRef, MAX_DIMENSION};
