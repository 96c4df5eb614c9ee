//! The Rust API conventions the crate follows, each as a check that could
//! fail: the standard conversions, storage types, and `Debug` output that
//! summarises instead of dumping pixels.

use rasterops::raster::shaders::Textured;
use rasterops::texture::{Sampler, Texture};
use rasterops::{Error, Format, Rect, Rop, Rop3, Surface};

#[test]
fn standard_conversions() {
    for code in 0..16u8 {
        let rop = Rop::try_from(code).unwrap();
        assert_eq!(rop.code(), code);
        assert_eq!(Rop3::from(rop), rop.to_rop3());
    }
    assert_eq!(Rop::try_from(16u8), Err(Error::UnknownRop { code: 16 }));
    assert_eq!(Rop::try_from(255u8), Err(Error::UnknownRop { code: 255 }));
    assert!(Error::UnknownRop { code: 16 }.to_string().contains("16"));
    assert_eq!(Rect::from((-3, 4, 5, 6)), Rect::new(-3, 4, 5, 6));
    let r: Rect = (1, 2, 3, 4).into();
    assert_eq!((r.x, r.y, r.w, r.h), (1, 2, 3, 4));
}

/// A boxed slice and an array hold surfaces like a Vec does: the same
/// bytes after the same fill.
#[test]
fn boxed_slices_and_arrays_are_storage() {
    let fill = |s: &mut dyn FnMut(Rect, u32)| s(Rect::new(1, 1, 2, 2), 0x00ab_cdef);
    let mut v = Surface::from_bytes(vec![0u8; 64], 4, 4, 16, Format::Xrgb8888).unwrap();
    fill(&mut |r, c| v.fill(r, c));
    let mut b = Surface::from_bytes(vec![0u8; 64].into_boxed_slice(), 4, 4, 16, Format::Xrgb8888).unwrap();
    fill(&mut |r, c| b.fill(r, c));
    let mut a = Surface::from_bytes([0u8; 64], 4, 4, 16, Format::Xrgb8888).unwrap();
    fill(&mut |r, c| a.fill(r, c));
    assert_eq!(b.bytes(), v.bytes());
    assert_eq!(a.bytes(), v.bytes());
    assert_eq!(a.pixel(1, 1), Some(0x00ab_cdef));
    assert_eq!(a.pixel(0, 0), Some(0));
    // An array too short for the layout is refused like a short Vec.
    assert!(matches!(
        Surface::from_bytes([0u8; 63], 4, 4, 16, Format::Xrgb8888),
        Err(Error::BufferTooShort { len: 63, needed: 64 })
    ));
}

/// `Debug` of a surface names its size and format and stays short,
/// whatever the size (not a dump of its bytes); the shader types print.
#[test]
fn debug_output_summarises() {
    let s = Surface::new(1024, 768, Format::Rgb565Le).unwrap();
    let d = format!("{s:?}");
    assert!(d.len() < 200, "{d}");
    for part in ["1024", "768", "Rgb565Le", "stride: 2048"] {
        assert!(d.contains(part), "{part} missing from {d}");
    }
    let tex = Texture::from_texels(2, 2, vec![[1, 2, 3, 4]; 4]).unwrap();
    let sampler = Sampler::default();
    let t = format!("{:?}", Textured::new(&tex, &sampler));
    assert!(
        t.starts_with("Textured") && t.contains("(2, 2)") && t.len() < 600,
        "{t}"
    );
}
