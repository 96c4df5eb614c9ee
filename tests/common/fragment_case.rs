//! One fuzz / replay case for the fragment path: random targets (plain and
//! multisampled, every sample count), planes, states and spans, with
//! arbitrary float bits for depths, slopes and fog densities; checks that
//! nothing panics and that the only error is the documented one (blending
//! into an indexed format).

use super::Rng;
use rasterops::fragment::*;
use rasterops::{Error, Format, Rect, Rop};

pub fn run(rng: &mut Rng) -> Result<(), String> {
    let formats = [
        Format::Rgba8888,
        Format::Rgba8888Premul,
        Format::Argb8888,
        Format::Rgb565Le,
        Format::Xrgb1555Be,
        Format::Rgb888,
        Format::Index8,
    ];
    let f = formats[(rng.next() % formats.len() as u64) as usize];
    let (w, h) = (1 + (rng.next() % 20) as u32, 1 + (rng.next() % 6) as u32);
    let samples = [1u32, 2, 4, 8, 16][(rng.next() % 5) as usize];
    let dfmt = [DepthFormat::D16, DepthFormat::D24S8, DepthFormat::D32F, DepthFormat::S8][(rng.next() % 4) as usize];
    let mut ds = DepthStencil::multisampled(w, h, samples, dfmt, rng.next() % 2 == 0).map_err(|e| e.to_string())?;
    let mut ms = match Multisample::new(w, h, samples, f) {
        Ok(m) => Some(m),
        Err(Error::UnsupportedConversion) if f.is_indexed() => None,
        Err(e) => return Err(format!("unexpected error {e}")),
    };
    let mut plain = rasterops::Surface::new(w, h, f).map_err(|e| e.to_string())?;
    let mut ds1 = DepthStencil::new(w, h, dfmt, true).map_err(|e| e.to_string())?;
    for _ in 0..(rng.next() % 8) {
        let n = (rng.next() % 48) as usize;
        let colors: Vec<[u8; 4]> = (0..n).map(|_| (rng.next() as u32).to_le_bytes()).collect();
        let depths: Vec<f32> = (0..n).map(|_| f32::from_bits(rng.next() as u32)).collect();
        let cov: Vec<u16> = (0..n).map(|_| rng.next() as u16).collect();
        let face = StencilFace {
            func: CompareFunc::ALL[(rng.next() % 8) as usize],
            reference: rng.next() as u8,
            read_mask: rng.next() as u8,
            write_mask: rng.next() as u8,
            fail: StencilOp::ALL[(rng.next() % 8) as usize],
            depth_fail: StencilOp::ALL[(rng.next() % 8) as usize],
            pass: StencilOp::ALL[(rng.next() % 8) as usize],
        };
        let state = FragmentState {
            scissor: (rng.next() % 2 == 0).then(|| {
                Rect::new(
                    rng.next() as i32 % 40,
                    rng.next() as i32 % 10,
                    rng.next() as u32,
                    rng.next() as u32 % 64,
                )
            }),
            stencil: (rng.next() % 2 == 0).then_some(StencilState {
                front: face,
                back: face,
            }),
            depth: (rng.next() % 2 == 0).then(|| DepthState {
                func: CompareFunc::ALL[(rng.next() % 8) as usize],
                write: rng.next() % 2 == 0,
            }),
            color: match rng.next() % 3 {
                0 => ColorOp::Replace,
                1 => ColorOp::Logic(Rop::ALL[(rng.next() % 16) as usize]),
                _ => ColorOp::Blend(BlendState::new(
                    BlendEquation::ALL[(rng.next() % 5) as usize],
                    BlendFactor::ALL[(rng.next() % 15) as usize],
                    BlendFactor::ALL[(rng.next() % 15) as usize],
                )),
            },
            color_mask: [
                rng.next() % 4 != 0,
                rng.next() % 4 != 0,
                rng.next() % 4 != 0,
                rng.next() % 4 != 0,
            ],
            fog: (rng.next() % 4 == 0).then(|| Fog {
                mode: FogMode::Exp2 {
                    density: f32::from_bits(rng.next() as u32),
                },
                color: [1, 2, 3, 4],
            }),
            dither: rng.next() % 2 == 0,
            alpha_to_coverage: rng.next() % 2 == 0,
        };
        let mut span =
            Span::new((rng.next() % 64) as i32 - 32, (rng.next() % 10) as i32 - 2, &colors).with_depth(&depths);
        span.coverage = (rng.next() % 2 == 0).then_some(&cov[..]);
        span.depth_slope = [f32::from_bits(rng.next() as u32), (rng.next() % 5) as f32 - 2.0];
        span.front_facing = rng.next() % 2 == 0;
        let r = draw_span(&mut plain, Some(&mut ds1), &span, &state);
        match (r, f.is_indexed(), state.color) {
            (Ok(()), _, _) => {}
            (Err(Error::UnsupportedConversion), true, ColorOp::Blend(_)) => {}
            (Err(e), _, _) => return Err(format!("unexpected error {e:?} for {f:?}")),
        }
        if let Some(ms) = ms.as_mut() {
            ms.draw_span(Some(&mut ds), &span, &state).map_err(|e| e.to_string())?;
        }
    }
    if let Some(ms) = ms {
        let mut out = rasterops::Surface::new(w, h, f).map_err(|e| e.to_string())?;
        ms.resolve(&mut out).map_err(|e| e.to_string())?;
        ms.resolve_srgb(&mut out).map_err(|e| e.to_string())?;
    }
    Ok(())
}
