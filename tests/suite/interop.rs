//! tiny-skia and image interop: zero-copy views, converting paths, PNG.
#![cfg(all(feature = "tiny-skia", feature = "png"))]

use crate::common;
use common::{ref_convert, Rng};
use rasterops::{blit, BlitOptions, Format, Rect, Surface};

#[test]
fn pixmap_views_share_the_pixmaps_bytes() {
    let mut pm = tiny_skia::Pixmap::new(7, 5).unwrap();
    let mut paint = tiny_skia::Paint::default();
    paint.set_color_rgba8(200, 100, 50, 128);
    pm.fill_rect(
        tiny_skia::Rect::from_xywh(1.0, 1.0, 3.0, 2.0).unwrap(),
        &paint,
        tiny_skia::Transform::identity(),
        None,
    );
    let want = pm.pixel(2, 1).unwrap();
    {
        let view = Surface::from_pixmap(&pm).unwrap();
        assert_eq!(view.bytes().as_ptr(), pm.data().as_ptr(), "a view, not a copy");
        assert_eq!(view.format(), Format::Rgba8888Premul);
        let raw = view.pixel(2, 1).unwrap();
        let got = [raw as u8, (raw >> 8) as u8, (raw >> 16) as u8, (raw >> 24) as u8];
        assert_eq!(got, [want.red(), want.green(), want.blue(), want.alpha()]);
    }
    // Writes through a mutable view are what tiny-skia then sees.
    let mut v = Surface::from_pixmap_mut(&mut pm).unwrap();
    v.fill(Rect::new(0, 0, 1, 1), 0x80_40_20_10);
    let p = pm.pixel(0, 0).unwrap();
    assert_eq!((p.red(), p.green(), p.blue(), p.alpha()), (0x10, 0x20, 0x40, 0x80));
    let mut pmm = pm.as_mut();
    let v = Surface::from_pixmap_view(&mut pmm).unwrap();
    assert_eq!(v.pixel(0, 0), Some(0x8040_2010));
}

#[test]
fn copy_matches_tiny_skia_source_blend() {
    // BlendMode::Source replaces the destination: the same bytes as our copy.
    let mut rng = Rng::new(5);
    let mut src = tiny_skia::Pixmap::new(33, 17).unwrap();
    for px in src.pixels_mut() {
        let (a, r, g, b) = (rng.next() as u8, rng.next() as u8, rng.next() as u8, rng.next() as u8);
        *px = tiny_skia::PremultipliedColorU8::from_rgba(r.min(a), g.min(a), b.min(a), a).unwrap();
    }
    let mut theirs = tiny_skia::Pixmap::new(40, 20).unwrap();
    theirs.fill(tiny_skia::Color::from_rgba8(1, 2, 3, 255));
    let mut ours = theirs.clone();
    let paint = tiny_skia::PixmapPaint {
        blend_mode: tiny_skia::BlendMode::Source,
        ..Default::default()
    };
    theirs.draw_pixmap(3, 2, src.as_ref(), &paint, tiny_skia::Transform::identity(), None);
    let s = Surface::from_pixmap(&src).unwrap();
    let mut d = Surface::from_pixmap_mut(&mut ours).unwrap();
    blit::copy(&s, s.bounds(), &mut d, 3, 2, &BlitOptions::new()).unwrap();
    assert_eq!(ours.data(), theirs.data());
}

#[test]
fn converting_to_a_pixmap_and_to_an_rgba_image() {
    let mut rng = Rng::new(8);
    for f in [
        Format::Rgb565Be,
        Format::Xrgb8888,
        Format::Argb8888,
        Format::Rgb888,
        Format::Index4Msb,
    ] {
        let mut s = Surface::new(9, 4, f).unwrap();
        let b = rng.bytes(s.bytes().len());
        s.bytes_mut().copy_from_slice(&b);
        let pal: Vec<u32> = (0..16).map(|_| rng.next() as u32 | 0xff00_0000).collect();
        let pm = s.to_pixmap(Some(&pal)).unwrap();
        let img = s.to_rgba_image(Some(&pal)).unwrap();
        for y in 0..4 {
            for x in 0..9 {
                let raw = s.pixel(x, y).unwrap();
                let want = ref_convert(f, Format::Rgba8888Premul, raw, &pal);
                let p = pm.pixel(x, y).unwrap();
                assert_eq!(
                    u32::from_le_bytes([p.red(), p.green(), p.blue(), p.alpha()]),
                    want,
                    "{f:?}"
                );
                let want = ref_convert(f, Format::Rgba8888, raw, &pal);
                assert_eq!(u32::from_le_bytes(img.get_pixel(x, y).0), want, "{f:?}");
            }
        }
    }
}

#[test]
fn rgba_image_in_zero_copy_and_png_round_trip() {
    let mut img = image::RgbaImage::new(6, 3);
    for (i, p) in img.pixels_mut().enumerate() {
        *p = image::Rgba([i as u8 * 10, 255 - i as u8, 7, 200]);
    }
    let view = Surface::from_rgba_image(&img).unwrap();
    assert_eq!(view.bytes().as_ptr(), img.as_raw().as_ptr());
    assert_eq!(view.pixel(1, 0), Some(u32::from_le_bytes([10, 254, 7, 200])));

    let dir = std::env::temp_dir().join(format!("rasterops-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.png");
    let mut s = Surface::new(6, 3, Format::Rgb565Le).unwrap();
    blit::copy(&view, view.bounds(), &mut s, 0, 0, &BlitOptions::new()).unwrap();
    s.save_png(&path, None).unwrap();
    let back = Surface::load_png(&path).unwrap();
    assert_eq!(back.format(), Format::Rgba8888);
    assert_eq!(back.bytes(), s.to_rgba_image(None).unwrap().as_raw().as_slice());
    std::fs::remove_dir_all(&dir).ok();
}

/// `copy_into_pixmap` writes what `to_pixmap` allocates, for every format
/// (indexed ones through a palette), into a pixmap of the same size, and
/// clips into a smaller or larger one without touching the rest.
#[test]
fn copy_into_pixmap_is_to_pixmap_without_the_allocation() {
    let mut rng = common::Rng::new(0x9e);
    let palette: Vec<u32> = (0..256).map(|_| rng.next() as u32 | 0xff00_0000).collect();
    for f in rasterops::Format::ALL {
        let (w, h) = (13, 7);
        let mut s = rasterops::Surface::new(w, h, f).unwrap();
        let bytes = rng.bytes(s.bytes().len());
        s.bytes_mut().copy_from_slice(&bytes);
        // Stored values every format can decode (premultiplied colour ≤ alpha).
        for y in 0..h {
            for x in 0..w {
                let p = s.pixel(x, y).unwrap();
                if let Some(v) = f.from_argb(f.to_argb(p)) {
                    s.set_pixel(x, y, v);
                }
            }
        }
        let pal = f.is_indexed().then_some(&palette[..]);
        let want = s.to_pixmap(pal).unwrap();
        let mut same = tiny_skia::Pixmap::new(w, h).unwrap();
        s.copy_into_pixmap(&mut same, pal).unwrap();
        assert_eq!(same.data(), want.data(), "{f:?}");
        // A larger pixmap: the surface's corner written, the rest kept.
        let mut big = tiny_skia::Pixmap::new(w + 5, h + 2).unwrap();
        big.data_mut().fill(0x11);
        s.copy_into_pixmap(&mut big, pal).unwrap();
        for y in 0..h + 2 {
            for x in 0..w + 5 {
                let i = ((y * (w + 5) + x) * 4) as usize;
                let got = &big.data()[i..i + 4];
                if x < w && y < h {
                    let j = ((y * w + x) * 4) as usize;
                    assert_eq!(got, &want.data()[j..j + 4], "{f:?} ({x},{y})");
                } else {
                    assert_eq!(got, &[0x11; 4], "{f:?} ({x},{y})");
                }
            }
        }
        // A smaller one: clipped.
        let mut small = tiny_skia::Pixmap::new(4, 3).unwrap();
        s.copy_into_pixmap(&mut small, pal).unwrap();
        assert_eq!(&small.data()[..16], &want.data()[..16], "{f:?}");
    }
}

#[test]
fn premultiplied_colours_and_image_error_sources() {
    let mut rng = common::Rng::new(0x9f);
    for _ in 0..2000 {
        let c = (rng.next() as u32).to_le_bytes();
        let argb = u32::from_le_bytes([c[2], c[1], c[0], c[3]]);
        assert_eq!(
            rasterops::interop::premultiplied(c[0], c[1], c[2], c[3]),
            rasterops::Format::Rgba8888Premul.from_argb(argb).unwrap()
        );
    }
    use std::error::Error as _;
    let e = rasterops::interop::ImageError::Surface(rasterops::Error::ZeroSize);
    assert_eq!(
        e.source().map(|s| s.to_string()),
        Some(rasterops::Error::ZeroSize.to_string())
    );
}
