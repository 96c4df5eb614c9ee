//! One fuzz / replay case for the fragment path: random targets (plain and
//! multisampled, every sample count, supported or not), every depth and
//! stencil format, every fog mode, blend equation and factor (see
//! `states.rs`), with arbitrary float bits for depths, slopes and fog
//! parameters. Checks that nothing panics, that the only errors are the
//! documented ones, and that a fog factor stays in [0, 1].

use super::states::{self, float, pick};
use super::Rng;
use rasterops::fragment::*;
use rasterops::{Error, Format};

pub fn run(rng: &mut Rng) -> Result<(), String> {
    let formats = [
        Format::Rgba8888,
        Format::Rgba8888Premul,
        Format::Argb8888,
        Format::Xrgb8888,
        Format::Bgra8888,
        Format::Rgb565Le,
        Format::Rgb565Be,
        Format::Xrgb1555Le,
        Format::Xrgb1555Be,
        Format::Rgb888,
        Format::Index8,
    ];
    let f = pick(rng, &formats);
    let (w, h) = (1 + (rng.next() % 20) as u32, 1 + (rng.next() % 6) as u32);
    let samples = states::samples(rng);
    let dfmt = states::depth_format(rng);
    let supported = sample_positions(samples).is_some();
    let mut ds = match DepthStencil::multisampled(w, h, samples, dfmt, rng.next() % 2 == 0) {
        Ok(d) => Some(d),
        Err(Error::UnsupportedSampleCount { .. }) if !supported => None,
        Err(e) => return Err(format!("unexpected depth plane error {e} for {samples} samples")),
    };
    let mut ms = match Multisample::new(w, h, samples, f) {
        Ok(m) => Some(m),
        Err(Error::UnsupportedConversion) if f.is_indexed() => None,
        Err(Error::UnsupportedSampleCount { .. }) if !supported => None,
        Err(e) => return Err(format!("unexpected error {e}")),
    };
    let mut plain = rasterops::Surface::new(w, h, f).map_err(|e| e.to_string())?;
    let mut ds1 = DepthStencil::new(w, h, dfmt, true).map_err(|e| e.to_string())?;
    for _ in 0..(rng.next() % 8) {
        let n = (rng.next() % 48) as usize;
        let colors: Vec<[u8; 4]> = rng.words(n).into_iter().map(|w| (w as u32).to_le_bytes()).collect();
        let depths: Vec<f32> = (0..n).map(|_| float(rng)).collect();
        let fogs: Vec<f32> = (0..n).map(|_| float(rng)).collect();
        let cov: Vec<u16> = rng.words(n).into_iter().map(|w| w as u16).collect();
        let state = states::fragment_state(rng, 40);
        if let Some(fog) = &state.fog {
            for &z in depths.iter().chain(&fogs) {
                let k = fog.factor(z);
                if !(0.0..=1.0).contains(&k) || k.is_sign_negative() {
                    return Err(format!("fog factor {k} at {z} for {fog:?}"));
                }
            }
        }
        let mut span = Span::new(
            if rng.next() % 8 == 0 {
                rng.next() as i32
            } else {
                (rng.next() % 64) as i32 - 32
            },
            if rng.next() % 8 == 0 {
                rng.next() as i32
            } else {
                (rng.next() % 10) as i32 - 2
            },
            &colors,
        )
        .with_depth(&depths);
        span.coverage = (rng.next() % 2 == 0).then_some(&cov[..]);
        span.fog_coord = (rng.next() % 2 == 0).then_some(&fogs[..]);
        span.depth_slope = [float(rng), float(rng)];
        span.front_facing = rng.next() % 2 == 0;
        let r = draw_span(&mut plain, Some(&mut ds1), &span, &state);
        match (r, f.is_indexed(), state.color) {
            (Ok(()), _, _) => {}
            (Err(Error::UnsupportedConversion), true, ColorOp::Blend(_)) => {}
            (Err(e), _, _) => return Err(format!("unexpected error {e:?} for {f:?}")),
        }
        if let Some(ms) = ms.as_mut() {
            ms.draw_span(ds.as_mut(), &span, &state).map_err(|e| e.to_string())?;
        }
        let a2c = alpha_to_coverage(rng.next() as u8, samples, rng.next() as u32, rng.next() as u32);
        match a2c {
            Ok(m) if supported && (samples == 16 || m >> samples == 0) => {}
            Err(Error::UnsupportedSampleCount { .. }) if !supported => {}
            other => return Err(format!("alpha_to_coverage with {samples} samples: {other:?}")),
        }
    }
    if let Some(ms) = ms {
        let mut out = rasterops::Surface::new(w, h, f).map_err(|e| e.to_string())?;
        ms.resolve(&mut out).map_err(|e| e.to_string())?;
        ms.resolve_srgb(&mut out).map_err(|e| e.to_string())?;
    }
    Ok(())
}
