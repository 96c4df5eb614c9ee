//! GL's blending (§17.3.6) in f64, written from the spec's table of
//! factors and equations: the reference for the fragment stage's 8-bit
//! and sRGB blending.

use rasterops::fragment::{BlendEquation, BlendFactor, BlendState};

/// A blend factor (values in 0..1).
pub fn factor(f: BlendFactor, c: usize, s: [f64; 4], d: [f64; 4], k: [f64; 4]) -> f64 {
    use BlendFactor::*;
    match f {
        Zero => 0.0,
        One => 1.0,
        SrcColor => s[c],
        OneMinusSrcColor => 1.0 - s[c],
        DstColor => d[c],
        OneMinusDstColor => 1.0 - d[c],
        SrcAlpha => s[3],
        OneMinusSrcAlpha => 1.0 - s[3],
        DstAlpha => d[3],
        OneMinusDstAlpha => 1.0 - d[3],
        ConstantColor => k[c],
        OneMinusConstantColor => 1.0 - k[c],
        ConstantAlpha => k[3],
        OneMinusConstantAlpha => 1.0 - k[3],
        SrcAlphaSaturate => {
            if c == 3 {
                1.0
            } else {
                s[3].min(1.0 - d[3])
            }
        }
        // A factor added to the library after this reference: write it here.
        _ => unimplemented!("the reference has no formula for {f:?}"),
    }
}

/// The blended channels of source `s` over destination `d` (values in
/// 0..1, in whatever space the caller decoded them to), each with the
/// colour or the alpha settings, clamped to [0, 1], before rounding.
pub fn blend(b: &BlendState, s: [f64; 4], d: [f64; 4]) -> [f64; 4] {
    let k = match b.constant_f32 {
        Some(k) => k.map(|v| (v as f64).clamp(0.0, 1.0)),
        None => b.constant.map(|v| v as f64 / 255.0),
    };
    core::array::from_fn(|c| {
        let (eq, fs, fd) = if c == 3 {
            (b.alpha_eq, b.src_alpha, b.dst_alpha)
        } else {
            (b.color_eq, b.src_color, b.dst_color)
        };
        let (x, y) = (s[c] * factor(fs, c, s, d, k), d[c] * factor(fd, c, s, d, k));
        match eq {
            BlendEquation::Add => x + y,
            BlendEquation::Subtract => x - y,
            BlendEquation::ReverseSubtract => y - x,
            BlendEquation::Min => s[c].min(d[c]),
            BlendEquation::Max => s[c].max(d[c]),
        }
        .clamp(0.0, 1.0)
    })
}
