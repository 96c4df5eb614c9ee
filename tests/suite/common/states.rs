//! Hostile values and whole fragment states for the fuzz and replay cases:
//! every fog mode, blend equation and factor (separate colour and alpha,
//! constant colour, sRGB), stencil op and function, depth function and
//! format, sample count (supported or not), with floats that include NaN,
//! infinities, huge and tiny values.

use super::Rng;
use rasterops::fragment::*;
use rasterops::{Rect, Rop};

/// Any float: raw bits, a special value, or an ordinary one in [-2, 2].
pub fn float(rng: &mut Rng) -> f32 {
    match rng.next() % 6 {
        0 => f32::from_bits(rng.next() as u32),
        1 => [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.0,
            -0.0,
            1e30,
            -1e30,
            1e-30,
            f32::MAX,
            f32::MIN,
            -1e38,
            f32::MIN_POSITIVE,
        ][(rng.next() % 12) as usize],
        _ => (rng.next() % 4001) as f32 / 1000.0 - 2.0,
    }
}

pub fn pick<T: Copy>(rng: &mut Rng, v: &[T]) -> T {
    v[(rng.next() % v.len() as u64) as usize]
}

/// Every sample count, mostly the supported ones.
pub fn samples(rng: &mut Rng) -> u32 {
    if rng.next() % 8 == 0 {
        pick(rng, &[0, 3, 5, 6, 7, 9, 15, 17, 32, u32::MAX])
    } else {
        pick(rng, &[1, 2, 4, 8, 16])
    }
}

pub fn depth_format(rng: &mut Rng) -> DepthFormat {
    pick(
        rng,
        &[DepthFormat::D16, DepthFormat::D24S8, DepthFormat::D32F, DepthFormat::S8],
    )
}

pub fn fog(rng: &mut Rng) -> Option<Fog> {
    let mode = match rng.next() % 4 {
        0 => return None,
        1 => FogMode::Linear {
            start: float(rng),
            end: float(rng),
        },
        2 => FogMode::Exp { density: float(rng) },
        _ => FogMode::Exp2 { density: float(rng) },
    };
    Some(Fog {
        mode,
        color: (rng.next() as u32).to_le_bytes(),
        color_f32: None,
    })
}

pub fn blend(rng: &mut Rng) -> BlendState {
    let f = |rng: &mut Rng| pick(rng, &BlendFactor::ALL);
    let e = |rng: &mut Rng| pick(rng, &BlendEquation::ALL);
    BlendState {
        color_eq: e(rng),
        alpha_eq: e(rng),
        src_color: f(rng),
        dst_color: f(rng),
        src_alpha: f(rng),
        dst_alpha: f(rng),
        constant: (rng.next() as u32).to_le_bytes(),
        constant_f32: None,
        srgb: rng.next() % 3 == 0,
    }
}

pub fn stencil_face(rng: &mut Rng) -> StencilFace {
    StencilFace {
        func: pick(rng, &CompareFunc::ALL),
        reference: rng.next() as u8,
        read_mask: rng.next() as u8,
        write_mask: rng.next() as u8,
        fail: pick(rng, &StencilOp::ALL),
        depth_fail: pick(rng, &StencilOp::ALL),
        pass: pick(rng, &StencilOp::ALL),
    }
}

/// A whole fragment state; `scissor_range` bounds the scissor's origin.
pub fn fragment_state(rng: &mut Rng, scissor_range: i32) -> FragmentState {
    FragmentState {
        scissor: (rng.next() % 3 == 0).then(|| {
            let r = scissor_range.max(1) as i64;
            Rect::new(
                ((rng.next() % (2 * r as u64)) as i64 - r / 2) as i32,
                ((rng.next() % (2 * r as u64)) as i64 - r / 2) as i32,
                if rng.next() % 8 == 0 {
                    rng.next() as u32
                } else {
                    (rng.next() % 64) as u32
                },
                if rng.next() % 8 == 0 {
                    rng.next() as u32
                } else {
                    (rng.next() % 64) as u32
                },
            )
        }),
        stencil: (rng.next() % 3 == 0).then(|| StencilState {
            front: stencil_face(rng),
            back: stencil_face(rng),
        }),
        depth: (rng.next() % 2 == 0).then(|| DepthState {
            func: pick(rng, &CompareFunc::ALL),
            write: rng.next() % 2 == 0,
        }),
        color: match rng.next() % 3 {
            0 => ColorOp::Replace,
            1 => ColorOp::Logic(Rop::ALL[(rng.next() % 16) as usize]),
            _ => ColorOp::Blend(blend(rng)),
        },
        color_mask: [
            rng.next() % 4 != 0,
            rng.next() % 4 != 0,
            rng.next() % 4 != 0,
            rng.next() % 4 != 0,
        ],
        fog: fog(rng),
        dither: rng.next() % 2 == 0,
        alpha_to_coverage: rng.next() % 3 == 0,
        alpha_test: (rng.next() % 4 == 0).then(|| AlphaTest {
            func: pick(rng, &CompareFunc::ALL),
            reference: pick(rng, &[0.0, 1.0, 0.5, 100.0 / 255.0, 0.3, -1.0, 2.0, f32::NAN]),
        }),
    }
}
