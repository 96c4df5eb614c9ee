//! The embedded-graphics target: primitives drawn through it match the
//! same shapes drawn pixel by pixel, and its fills are the blit core's.
//! (A test binary of its own, built only with the feature:
//! `cargo test --release --features embedded-graphics --test embedded_graphics`.)

use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::{Circle, PrimitiveStyle, Rectangle};
use rasterops::eg::EgTarget;
use rasterops::{Format, Rect, Surface};

#[test]
fn primitives_and_fills() {
    for f in [Format::Xrgb8888, Format::Rgb565Be, Format::Index8] {
        let mut s = Surface::new(40, 30, f).unwrap();
        {
            let mut t = EgTarget(&mut s);
            t.clear(Rgb888::BLACK).unwrap();
            Rectangle::new(Point::new(-5, 3), Size::new(20, 10))
                .into_styled(PrimitiveStyle::with_fill(Rgb888::WHITE))
                .draw(&mut t)
                .unwrap();
            Circle::new(Point::new(20, 5), 15)
                .into_styled(PrimitiveStyle::with_stroke(Rgb888::new(255, 0, 0), 1))
                .draw(&mut t)
                .unwrap();
        }
        // The rectangle, clipped at the left edge, through the fill path.
        let mut want = Surface::new(40, 30, f).unwrap();
        let white = f.from_argb(0xffff_ffff).unwrap_or(255);
        let black = f.from_argb(0xff00_0000).unwrap_or(0);
        want.fill(want.bounds(), black);
        want.fill(Rect::new(-5, 3, 20, 10), white);
        for y in 0..30 {
            for x in 0..15 {
                assert_eq!(s.pixel(x, y), want.pixel(x, y), "{f:?} ({x},{y})");
            }
        }
        // The circle's outline: some red pixels, none inside the rectangle.
        let red = f.from_argb(0xffff_0000).unwrap_or(255 / 3);
        let n = (0..30)
            .flat_map(|y| (15..40).map(move |x| (x, y)))
            .filter(|&(x, y)| s.pixel(x, y) == Some(red))
            .count();
        assert!(n > 20, "{f:?}: {n} outline pixels");
    }
}
