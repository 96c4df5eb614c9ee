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

/// The state structs' growth policy (README, "State structs grow"): every
/// literal of one in the README, the examples and the rustdoc examples
/// fills the rest from a base (`..Default::default()` or a constructor), so
/// that a field added in a minor release breaks none of them.
#[test]
fn state_struct_literals_in_docs_and_examples_fill_from_a_base() {
    const GROWING: [&str; 9] = [
        "FragmentState",
        "BlendState",
        "DepthState",
        "StencilState",
        "StencilFace",
        "Sampler",
        "RasterState",
        "Viewport",
        "Fog",
    ];
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut texts: Vec<(String, String)> = Vec::new();
    let mut dirs = vec![root.join("examples"), root.join("src")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).unwrap();
                // In src/, only the documentation is what users copy.
                let text = if path.starts_with(root.join("src")) {
                    text.lines()
                        .filter_map(|l| {
                            let l = l.trim_start();
                            l.strip_prefix("///").or_else(|| l.strip_prefix("//!"))
                        })
                        .collect::<Vec<_>>()
                        .join("\n")
                } else {
                    text
                };
                texts.push((path.display().to_string(), text));
            }
        }
    }
    texts.push((
        "README.md".into(),
        std::fs::read_to_string(root.join("README.md")).unwrap(),
    ));
    let mut literals = 0;
    let mut bad = Vec::new();
    for (file, text) in &texts {
        for name in GROWING {
            let needle = format!("{name} {{");
            for (at, _) in text.match_indices(&needle) {
                let before = &text[..at];
                let line = &before[before.rfind('\n').map_or(0, |i| i + 1)..];
                let preceded = before
                    .chars()
                    .next_back()
                    .is_some_and(|c| c.is_alphanumeric() || c == '_');
                // A definition, an impl, or a return type is not a literal.
                let declares = ["struct ", "impl ", "enum "].iter().any(|k| line.contains(k));
                if preceded || declares || line.trim_end().ends_with("->") {
                    continue;
                }
                // The literal's body, to its matching brace.
                let body_start = at + needle.len();
                let mut depth = 1;
                let end = text[body_start..]
                    .char_indices()
                    .find(|&(_, c)| {
                        depth += (c == '{') as i32 - (c == '}') as i32;
                        depth == 0
                    })
                    .map_or(text.len(), |(i, _)| body_start + i);
                literals += 1;
                if !text[body_start..end].contains("..") {
                    let lineno = before.matches('\n').count() + 1;
                    bad.push(format!("{file}:{lineno}: {name} {{ .. }} without a base"));
                }
            }
        }
    }
    assert!(
        literals > 20,
        "only {literals} literals found: is the scan looking in the right place?"
    );
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
