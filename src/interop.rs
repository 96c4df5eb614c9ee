//! Interop with tiny-skia and the `image` crate.
//!
//! tiny-skia's `Pixmap` is premultiplied RGBA8 with a tight stride: its
//! bytes are viewed as a [`Format::Rgba8888Premul`] surface without a copy.
//! `image::RgbaImage` is straight RGBA8: viewed as [`Format::Rgba8888`].
//!
//! ```
//! use rasterops::{Format, Rect, Surface};
//! // Draw into a tiny-skia pixmap through a zero-copy view, then let
//! // tiny-skia read it back.
//! let mut pm = tiny_skia::Pixmap::new(4, 4).unwrap();
//! let mut view = Surface::from_pixmap_mut(&mut pm)?;
//! view.fill(Rect::new(0, 0, 2, 2), rasterops::interop::premultiplied(255, 0, 0, 255));
//! assert_eq!(pm.pixel(1, 1).unwrap().red(), 255);
//! // And the other way, into an image crate buffer (straight alpha).
//! let img = Surface::from_pixmap(&pm)?.to_rgba_image(None)?;
//! assert_eq!(img.get_pixel(0, 0).0, [255, 0, 0, 255]);
//! # Ok::<(), rasterops::Error>(())
//! ```

#[cfg(feature = "png")]
use alloc::vec::Vec;

use crate::{Error, Format, Surface, SurfaceMut, SurfaceRef};

#[cfg(feature = "tiny-skia")]
impl Surface<&[u8]> {
    /// A zero-copy view of a tiny-skia pixmap. tiny-skia allows widths up
    /// to about 2^29; a side past [`crate::MAX_DIMENSION`] is
    /// [`Error::TooLarge`].
    ///
    /// # Errors
    ///
    /// [`Error::TooLarge`] for a side past [`crate::MAX_DIMENSION`].
    pub fn from_pixmap(p: &tiny_skia::Pixmap) -> Result<SurfaceRef<'_>, Error> {
        // A pixmap is at least 1x1 and its data is exactly w*h*4 bytes.
        Surface::from_bytes(
            p.data(),
            p.width(),
            p.height(),
            p.width() as usize * 4,
            Format::Rgba8888Premul,
        )
    }
}

#[cfg(feature = "tiny-skia")]
impl<'a> Surface<&'a mut [u8]> {
    /// A zero-copy mutable view of a tiny-skia pixmap (errors as
    /// [`Surface::from_pixmap`]).
    ///
    /// # Errors
    ///
    /// As [`Surface::from_pixmap`].
    pub fn from_pixmap_mut(p: &'a mut tiny_skia::Pixmap) -> Result<SurfaceMut<'a>, Error> {
        let (w, h) = (p.width(), p.height());
        Surface::from_bytes(p.data_mut(), w, h, w as usize * 4, Format::Rgba8888Premul)
    }

    /// A zero-copy mutable view of a tiny-skia `PixmapMut` (errors as
    /// [`Surface::from_pixmap`]).
    ///
    /// # Errors
    ///
    /// As [`Surface::from_pixmap`].
    pub fn from_pixmap_view(p: &'a mut tiny_skia::PixmapMut<'_>) -> Result<SurfaceMut<'a>, Error> {
        let (w, h) = (p.width(), p.height());
        Surface::from_bytes(p.data_mut(), w, h, w as usize * 4, Format::Rgba8888Premul)
    }
}

#[cfg(feature = "tiny-skia")]
impl<C: crate::Storage> Surface<C> {
    /// A new tiny-skia pixmap holding this surface converted to
    /// premultiplied RGBA8 (the converting path, for any other layout).
    ///
    /// # Errors
    ///
    /// [`Error::TooLarge`] for a surface tiny-skia cannot hold;
    /// [`Error::MissingPalette`] for an indexed surface without `palette`.
    pub fn to_pixmap(&self, palette: Option<&[u32]>) -> Result<tiny_skia::Pixmap, Error> {
        let mut p = tiny_skia::Pixmap::new(self.width(), self.height()).ok_or(Error::TooLarge {
            width: self.width(),
            height: self.height(),
        })?;
        let mut view = Surface::from_pixmap_mut(&mut p)?;
        let mut o = crate::BlitOptions::new();
        o.palette = palette;
        crate::blit::copy(self, self.bounds(), &mut view, 0, 0, &o)?;
        Ok(p)
    }
}

#[cfg(feature = "tiny-skia")]
impl<C: crate::Storage> Surface<C> {
    /// Converts this surface into an existing pixmap at its top-left
    /// corner (clipped to the pixmap), without allocating: the per-frame
    /// path of a toolkit that presents an emulator's framebuffer. Between
    /// the 32-bit formats whose alpha means the same (XRGB8888 among them)
    /// this only moves bytes.
    ///
    /// ```
    /// use rasterops::{Format, Rect, Surface};
    /// let mut fb = Surface::new(4, 4, Format::Xrgb8888)?;
    /// fb.fill(Rect::new(0, 0, 4, 4), 0x00_12_34_56);
    /// let mut pm = tiny_skia::Pixmap::new(4, 4).unwrap();
    /// fb.copy_into_pixmap(&mut pm, None)?;
    /// assert_eq!(&pm.data()[..4], &[0x12, 0x34, 0x56, 0xff]);
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// As [`Surface::to_pixmap`]; a pixmap of another size is not an error (the
    /// copy clips).
    pub fn copy_into_pixmap(&self, pixmap: &mut tiny_skia::Pixmap, palette: Option<&[u32]>) -> Result<(), Error> {
        let mut view = Surface::from_pixmap_mut(pixmap)?;
        let mut o = crate::BlitOptions::new();
        o.palette = palette;
        crate::blit::copy(self, self.bounds(), &mut view, 0, 0, &o)
    }
}

/// The raw [`Format::Rgba8888Premul`] value (tiny-skia's pixel) of a
/// straight-alpha colour: `Format::Rgba8888Premul.from_argb` without the
/// `Option`, for filling pixmap views.
///
/// ```
/// use rasterops::{interop::premultiplied, Format};
/// assert_eq!(premultiplied(255, 0, 0, 128), Format::Rgba8888Premul.from_argb(0x80ff0000).unwrap());
/// ```
pub fn premultiplied(r: u8, g: u8, b: u8, a: u8) -> u32 {
    let argb = (a as u32) << 24 | (r as u32) << 16 | (g as u32) << 8 | b as u32;
    // Rgba8888Premul encodes every ARGB value.
    Format::Rgba8888Premul.from_argb(argb).unwrap_or(0)
}

#[cfg(feature = "png")]
impl Surface<&[u8]> {
    /// A zero-copy view of an `image::RgbaImage` (straight alpha).
    ///
    /// # Errors
    ///
    /// [`Error::TooLarge`] for a side past [`crate::MAX_DIMENSION`].
    pub fn from_rgba_image(img: &image::RgbaImage) -> Result<SurfaceRef<'_>, Error> {
        let (w, h) = img.dimensions();
        Surface::from_bytes(img.as_raw().as_slice(), w, h, w as usize * 4, Format::Rgba8888)
    }
}

#[cfg(feature = "png")]
impl Surface<Vec<u8>> {
    /// An owned `Rgba8888` surface from an `image::RgbaImage` (moves the
    /// bytes, no copy).
    ///
    /// # Errors
    ///
    /// As [`Surface::from_rgba_image`].
    pub fn from_rgba_image_owned(img: image::RgbaImage) -> Result<Self, Error> {
        let (w, h) = img.dimensions();
        Surface::from_bytes(img.into_raw(), w, h, w as usize * 4, Format::Rgba8888)
    }

    /// Loads a PNG (or any format the `image` build decodes) as `Rgba8888`.
    ///
    /// # Errors
    ///
    /// [`ImageError::Image`] when the file cannot be read or decoded,
    /// [`ImageError::Surface`] for an image past [`crate::MAX_DIMENSION`].
    pub fn load_png(path: impl AsRef<std::path::Path>) -> Result<Self, ImageError> {
        let img = image::open(path).map_err(ImageError::Image)?.to_rgba8();
        Self::from_rgba_image_owned(img).map_err(ImageError::Surface)
    }
}

#[cfg(feature = "png")]
impl<C: crate::Storage> Surface<C> {
    /// The surface as straight-alpha `image::RgbaImage`, converted.
    ///
    /// # Errors
    ///
    /// [`Error::MissingPalette`] for an indexed surface without `palette`; as
    /// [`Surface::new`] for the image's memory.
    pub fn to_rgba_image(&self, palette: Option<&[u32]>) -> Result<image::RgbaImage, Error> {
        let mut out = Surface::new(self.width(), self.height(), Format::Rgba8888)?;
        let mut o = crate::BlitOptions::new();
        o.palette = palette;
        crate::blit::copy(self, self.bounds(), &mut out, 0, 0, &o)?;
        image::RgbaImage::from_raw(self.width(), self.height(), out.into_bytes()).ok_or(Error::Overflow)
    }

    /// Saves the surface as PNG (converted to straight RGBA8).
    ///
    /// # Errors
    ///
    /// [`ImageError::Surface`] as [`Surface::to_rgba_image`],
    /// [`ImageError::Image`] when the file cannot be encoded or written.
    pub fn save_png(&self, path: impl AsRef<std::path::Path>, palette: Option<&[u32]>) -> Result<(), ImageError> {
        self.to_rgba_image(palette)
            .map_err(ImageError::Surface)?
            .save_with_format(path, image::ImageFormat::Png)
            .map_err(ImageError::Image)
    }
}

/// An error of PNG loading or saving.
#[cfg(feature = "png")]
#[derive(Debug)]
#[non_exhaustive]
pub enum ImageError {
    /// From the `image` crate (I/O, codec).
    Image(image::ImageError),
    /// From building the surface.
    Surface(Error),
}

#[cfg(feature = "png")]
impl core::fmt::Display for ImageError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ImageError::Image(e) => write!(f, "image: {e}"),
            ImageError::Surface(e) => write!(f, "surface: {e}"),
        }
    }
}

#[cfg(feature = "png")]
impl std::error::Error for ImageError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ImageError::Image(e) => Some(e),
            ImageError::Surface(e) => Some(e),
        }
    }
}
