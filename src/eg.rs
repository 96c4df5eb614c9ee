//! An embedded-graphics `DrawTarget` for surfaces (feature
//! `embedded-graphics`), with the fills going to the blit core.
//!
//! Colours are `Rgb888`, converted to the surface's format; on indexed
//! formats the grey level `(r + g + b) / 3` is scaled to the index range.
//!
//! ```
//! use embedded_graphics_core::{draw_target::DrawTarget, pixelcolor::Rgb888, prelude::*, primitives::Rectangle};
//! use rasterops::{eg::EgTarget, Format, Surface};
//! let mut s = Surface::new(16, 16, Format::Rgb565Le)?;
//! let mut t = EgTarget(&mut s);
//! t.fill_solid(&Rectangle::new(Point::new(2, 2), Size::new(4, 4)), Rgb888::RED).unwrap();
//! assert_eq!(s.pixel(3, 3), Some(0xf800));
//! # Ok::<(), rasterops::Error>(())
//! ```

use core::convert::Infallible;

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Size};
use embedded_graphics_core::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics_core::primitives::Rectangle;
use embedded_graphics_core::Pixel;

use crate::{Rect, StorageMut, Surface};

/// A surface as an embedded-graphics draw target.
pub struct EgTarget<'a, C>(pub &'a mut Surface<C>);

impl<C: crate::Storage> core::fmt::Debug for EgTarget<'_, C> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_tuple("EgTarget").field(&*self.0).finish()
    }
}

impl<C: StorageMut> EgTarget<'_, C> {
    fn raw(&self, c: Rgb888) -> u32 {
        let f = self.0.format();
        let argb = 0xff00_0000 | (c.r() as u32) << 16 | (c.g() as u32) << 8 | c.b() as u32;
        f.from_argb(argb).unwrap_or_else(|| {
            let grey = (c.r() as u32 + c.g() as u32 + c.b() as u32) / 3;
            grey * f.value_mask() / 255
        })
    }
}

impl<C: StorageMut> OriginDimensions for EgTarget<'_, C> {
    fn size(&self) -> Size {
        Size::new(self.0.width(), self.0.height())
    }
}

impl<C: StorageMut> DrawTarget for EgTarget<'_, C> {
    type Color = Rgb888;
    type Error = Infallible;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Self::Color>>,
    {
        for Pixel(p, c) in pixels {
            if p.x >= 0 && p.y >= 0 {
                let raw = self.raw(c);
                self.0.set_pixel(p.x as u32, p.y as u32, raw);
            }
        }
        Ok(())
    }

    fn fill_solid(&mut self, area: &Rectangle, color: Self::Color) -> Result<(), Self::Error> {
        let raw = self.raw(color);
        let r = Rect::new(area.top_left.x, area.top_left.y, area.size.width, area.size.height);
        self.0.fill(r, raw);
        Ok(())
    }

    fn clear(&mut self, color: Self::Color) -> Result<(), Self::Error> {
        let raw = self.raw(color);
        let b = self.0.bounds();
        self.0.fill(b, raw);
        Ok(())
    }
}
