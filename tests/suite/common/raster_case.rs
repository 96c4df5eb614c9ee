//! One fuzz / proptest case for the 3D layer: raw vertex data (any float
//! bits: NaN, infinities, huge values), any raster and fragment state,
//! plain and multisampled targets. Checks: no panic, no error, every
//! shaded fragment inside the target and the scissor, and no pixel shaded
//! more often than there are triangles.

use super::states::{self, float};
use super::Rng;
use rasterops::fragment::*;
use rasterops::raster::shaders::Textured;
use rasterops::raster::*;
use rasterops::texture::{Filter, LodMode, Sampler, Texture, Wrap};
use rasterops::{Error, Format, Rect, Surface};

pub fn run(rng: &mut Rng) -> Result<(), String> {
    // Mostly small targets; sometimes a row or column up to the 3D
    // layer's limit, where window coordinates reach their largest.
    let (w, h) = match rng.next() % 64 {
        0 => (MAX_VIEWPORT - (rng.next() % 3) as u32, 1 + (rng.next() % 2) as u32),
        1 => (1 + (rng.next() % 2) as u32, MAX_VIEWPORT - (rng.next() % 3) as u32),
        _ => (1 + (rng.next() % 40) as u32, 1 + (rng.next() % 30) as u32),
    };
    let big = w.max(h) > 64;
    let ntri = (rng.next() % 6) as usize;
    let verts: Vec<Vertex<2>> = (0..ntri * 3 + (rng.next() % 3) as usize)
        .map(|_| {
            let w = if rng.next() % 3 == 0 {
                float(rng)
            } else {
                0.5 + (rng.next() % 100) as f32 / 20.0
            };
            Vertex::new([float(rng), float(rng), float(rng), w], [float(rng), float(rng)])
        })
        .collect();
    let mut rs = RasterState::new(w, h);
    rs.subpixel_bits = if rng.next() % 4 == 0 {
        rng.next() as u32
    } else {
        (rng.next() % 12) as u32
    };
    rs.cull = [Cull::None, Cull::Back, Cull::Front][(rng.next() % 3) as usize];
    rs.front_ccw = rng.next() % 2 == 0;
    rs.interpolation = match rng.next() % 4 {
        0 => Interpolation::Perspective,
        1 => Interpolation::Affine,
        2 => Interpolation::Auto { max_error: float(rng) },
        _ => Interpolation::PerspectiveEvery((rng.next() % 40) as u32),
    };
    rs.polygon_offset = (float(rng), float(rng));
    if rng.next() % 4 == 0 {
        rs.viewport = Viewport {
            x: float(rng),
            y: float(rng),
            width: float(rng),
            height: float(rng),
            near: float(rng),
            far: float(rng),
        };
    }
    // A large target is drawn through a small scissor somewhere along it
    // (the window coordinates stay large, the work small).
    let at = |rng: &mut Rng, n: u32| (rng.next() % n as u64) as i32 - 8;
    let big_scissor = big.then(|| {
        Rect::new(
            at(rng, w),
            at(rng, h),
            1 + (rng.next() % 48) as u32,
            1 + (rng.next() % 48) as u32,
        )
    });
    let scissor = big_scissor.or((rng.next() % 3 == 0).then(|| {
        Rect::new(
            (rng.next() % 50) as i32 - 10,
            (rng.next() % 40) as i32 - 10,
            (rng.next() % 60) as u32,
            (rng.next() % 60) as u32,
        )
    }));
    rs.fog_varying = (rng.next() % 2 == 0).then(|| (rng.next() % 3) as usize);
    let fs = FragmentState {
        scissor,
        ..states::fragment_state(rng, 40)
    };
    let bounds = scissor
        .and_then(|s| s.intersect(Rect::from_size(w, h)))
        .or((scissor.is_none()).then(|| Rect::from_size(w, h)))
        .and_then(|b| viewport_pixels(&rs.viewport).and_then(|v| v.intersect(b)));
    let dfmt = states::depth_format(rng);
    let mut check = Check {
        w,
        h,
        bounds,
        counts: vec![0u32; (w * h) as usize],
        bad: None,
    };
    let mut fb = Surface::new(w, h, Format::Rgba8888).map_err(|e| e.to_string())?;
    let mut ds = DepthStencil::new(w, h, dfmt, true).map_err(|e| e.to_string())?;
    let plain =
        draw_triangles(&mut fb, Some(&mut ds), &verts, &rs, &fs, |f| check.shade(f)).map_err(|e| e.to_string())?;
    if let Some(b) = check.bad.take() {
        return Err(b);
    }
    let max = check.counts.iter().copied().max().unwrap_or(0);
    // Clipping may split one triangle into a fan, but the fan's pieces
    // share edges: still at most one fragment per pixel per triangle.
    if max as usize > ntri.max(1) {
        return Err(format!("a pixel was shaded {max} times by {ntri} triangles"));
    }
    let samples = states::samples(rng);
    match (
        Multisample::new(w, h, samples, Format::Rgba8888),
        DepthStencil::multisampled(w, h, samples, dfmt, rng.next() % 2 == 0),
    ) {
        (Ok(mut ms), Ok(mut dsm)) => {
            draw_triangles_ms(&mut ms, Some(&mut dsm), &verts, &rs, &fs, |f| check.shade(f))
                .map_err(|e| e.to_string())?;
        }
        (Err(Error::UnsupportedSampleCount { .. }), Err(Error::UnsupportedSampleCount { .. }))
            if sample_positions(samples).is_none() => {}
        (a, b) => return Err(format!("{samples} samples: {:?} / {:?}", a.err(), b.err())),
    }
    if let Some(b) = check.bad {
        return Err(b);
    }
    // The span-at-a-time textured shader (and its automatic mode) over the
    // same raw data: any texture size, sampler and budget; the same
    // fragments as the closure.
    let (tw, th) = (1 + (rng.next() % 9) as u32, 1 + (rng.next() % 9) as u32);
    let mut tex = Texture::from_texels(
        tw,
        th,
        rng.words((tw * th) as usize)
            .into_iter()
            .map(|w| (w as u32).to_le_bytes())
            .collect(),
    )
    .map_err(|e| e.to_string())?;
    if rng.next() % 2 == 0 {
        tex.generate_mipmaps(rng.next() % 2 == 0);
    }
    let filters = Filter::ALL;
    let wraps = Wrap::ALL;
    let sampler = Sampler {
        wrap_s: wraps[(rng.next() % 4) as usize],
        wrap_t: wraps[(rng.next() % 4) as usize],
        lod_bias: float(rng),
        max_anisotropy: [1.0, 4.0, float(rng)][(rng.next() % 3) as usize],
        brilinear_band: float(rng),
        lod_mode: [LodMode::Exact, LodMode::MaxAbs, LodMode::Brilinear][(rng.next() % 3) as usize],
        ..Sampler::with_filter(filters[(rng.next() % 6) as usize])
    };
    let shader = if rng.next() % 2 == 0 {
        Textured::new(&tex, &sampler)
    } else {
        Textured::auto(&tex, &sampler, float(rng) * 100.0)
    };
    let mut fb2 = Surface::new(w, h, Format::Rgba8888).map_err(|e| e.to_string())?;
    let mut ds2 = DepthStencil::new(w, h, dfmt, true).map_err(|e| e.to_string())?;
    let st = draw_triangles_with(&mut fb2, Some(&mut ds2), &verts, &rs, &fs, shader).map_err(|e| e.to_string())?;
    if st.fragments != plain.fragments {
        return Err(format!(
            "span shader: {} fragments, closure {}",
            st.fragments, plain.fragments
        ));
    }
    Ok(())
}

struct Check {
    w: u32,
    h: u32,
    bounds: Option<Rect>,
    counts: Vec<u32>,
    bad: Option<String>,
}

impl Check {
    fn shade(&mut self, f: &FragmentIn<'_, 2>) -> Option<[u8; 4]> {
        let inside = self.bounds.is_some_and(|b| b.contains(f.x as i32, f.y as i32));
        if !inside || f.x >= self.w || f.y >= self.h {
            self.bad = Some(format!("fragment ({}, {}) outside {:?}", f.x, f.y, self.bounds));
        } else {
            self.counts[(f.y * self.w + f.x) as usize] += 1;
        }
        let _ = f.derivatives();
        rng_bit(f.x, f.y).then_some([f.x as u8, f.y as u8, 0, 255])
    }
}

fn rng_bit(x: u32, y: u32) -> bool {
    (x.wrapping_mul(2654435761) ^ y.wrapping_mul(40503)) % 5 != 0
}

/// The pixels whose centres lie inside the viewport after GL's clamps
/// (§13.6.1: sizes to MAX_VIEWPORT, origins to twice that), written from
/// the definitions: a fragment outside it is outside the view volume.
fn viewport_pixels(vp: &Viewport) -> Option<Rect> {
    let m = MAX_VIEWPORT as f64;
    let c = |v: f32, lim: f64| (v as f64).clamp(-lim, lim);
    let (x, y, w, h) = (c(vp.x, 2.0 * m), c(vp.y, 2.0 * m), c(vp.width, m), c(vp.height, m));
    if !(x.is_finite() && y.is_finite() && w.is_finite() && h.is_finite()) {
        return None;
    }
    // Pixel i is inside when lo <= i + 0.5 < hi.
    let first = |v: f64| (v - 0.5).ceil() as i64;
    let (l, r) = (first(x.min(x + w)), first(x.max(x + w)));
    let (t, b) = (first(y.min(y + h)), first(y.max(y + h)));
    (r > l && b > t).then(|| Rect::new(l as i32, t as i32, (r - l) as u32, (b - t) as u32))
}
