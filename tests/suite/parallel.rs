//! Drawing on several threads against drawing on one: random meshes ×
//! raster states × fragment states × colour formats × depth/stencil
//! formats × sample counts × shaders, drawn with one thread and again with
//! 2, 3 and 8 (more than this machine has cores) in bands of 16 to 80
//! rows (the last one ragged).
//! Every byte of the colour plane, every stored depth and stencil value
//! and the stats must be the same.

use crate::case_inputs;
use crate::common::states::{self, pick};
use crate::common::Rng;
use proptest::prelude::{prop_assert_eq, proptest};
use rasterops::fragment::*;
use rasterops::raster::shaders::Textured;
use rasterops::raster::*;
use rasterops::texture::{Filter, LodMode, Sampler, Texture, Wrap};
use rasterops::{Format, Rect, Surface};

const FORMATS: [Format; 5] = [
    Format::Rgba8888,
    Format::Xrgb8888,
    Format::Argb8888,
    Format::Rgb565Le,
    Format::Index8,
];

/// A mesh of `n` triangles over the target and past it (some behind the
/// eye, so clipped), with (u, v) and a third varying.
fn mesh(rng: &mut Rng, n: usize) -> Vec<Vertex<3>> {
    let coord = |rng: &mut Rng| (rng.next() % 3001) as f32 / 1000.0 - 1.5;
    (0..n * 3)
        .map(|_| {
            let w = match rng.next() % 10 {
                0 => -0.5,
                _ => 0.3 + (rng.next() % 100) as f32 / 40.0,
            };
            let (x, y, z) = (coord(rng), coord(rng), coord(rng) / 1.5);
            let var = [coord(rng) * 2.0, coord(rng) * 2.0, (rng.next() % 101) as f32 / 100.0];
            Vertex::new([x * w, y * w, z * w, w], var)
        })
        .collect()
}

fn raster_state(rng: &mut Rng, w: u32, h: u32) -> RasterState {
    let mut rs = RasterState::new(w, h);
    rs.cull = pick(rng, &[Cull::None, Cull::None, Cull::Back, Cull::Front]);
    rs.front_ccw = rng.next() % 2 == 0;
    rs.interpolation = match rng.next() % 5 {
        0 | 1 => Interpolation::Perspective,
        2 => Interpolation::Affine,
        3 => Interpolation::Auto {
            max_error: (rng.next() % 8) as f32 / 100.0,
        },
        _ => Interpolation::PerspectiveEvery(1 + (rng.next() % 20) as u32),
    };
    if rng.next() % 4 == 0 {
        rs.polygon_offset = ((rng.next() % 5) as f32 - 2.0, (rng.next() % 5) as f32 - 2.0);
    }
    rs.fog_varying = (rng.next() % 4 == 0).then_some(2);
    rs
}

fn fragment_state(rng: &mut Rng, format: Format, w: u32) -> FragmentState {
    let mut fs = states::fragment_state(rng, w as i32);
    if rng.next() % 2 == 0 {
        fs.scissor = None;
    }
    if format.is_indexed() && !matches!(fs.color, ColorOp::Logic(_) | ColorOp::Replace) {
        fs.color = ColorOp::Replace;
    }
    fs
}

fn texture(rng: &mut Rng) -> Texture {
    let n = pick(rng, &[4u32, 8, 16]);
    let texels = rng
        .words((n * n) as usize)
        .into_iter()
        .map(|w| (w as u32).to_le_bytes())
        .collect();
    let mut tex = Texture::from_texels(n, n, texels).unwrap();
    tex.generate_mipmaps(false);
    tex
}

fn sampler(rng: &mut Rng) -> Sampler {
    Sampler {
        min_filter: pick(
            rng,
            &[
                Filter::LinearMipmapLinear,
                Filter::LinearMipmapLinear,
                Filter::NearestMipmapNearest,
                Filter::Linear,
            ],
        ),
        mag_filter: pick(rng, &[Filter::Linear, Filter::Nearest]),
        wrap_s: pick(rng, &[Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat]),
        wrap_t: pick(rng, &[Wrap::Repeat, Wrap::ClampToEdge]),
        lod_mode: pick(rng, &[LodMode::Exact, LodMode::Exact, LodMode::MaxAbs]),
        ..Sampler::default()
    }
}

/// A plane in `format` with random contents: rectangles of random depth
/// and stencil, or left under its whole-plane clear (written row by row
/// on first touch).
fn plane(rng: &mut Rng, w: u32, h: u32, samples: u32, format: DepthFormat) -> DepthStencil {
    let mut ds = DepthStencil::multisampled(w, h, samples, format, rng.next() % 2 == 0).unwrap();
    if rng.next() % 3 != 0 {
        for _ in 0..12 {
            let r = Rect::new(
                (rng.next() % w as u64) as i32 - 4,
                (rng.next() % h as u64) as i32 - 4,
                (rng.next() % 80) as u32,
                (rng.next() % 80) as u32,
            );
            let z = (rng.next() % 1025) as f32 / 1024.0;
            ds.clear_rect(Some(r), Some(z), Some(rng.next() as u8), 0xff);
        }
    }
    ds
}

/// Every stored depth and stencil value.
fn plane_values(ds: &DepthStencil) -> Vec<(Option<DepthValue>, Option<u8>)> {
    let mut v = Vec::new();
    for y in 0..ds.height() {
        for x in 0..ds.width() {
            for s in 0..ds.samples() {
                v.push((ds.depth(x, y, s), ds.stencil(x, y, s)));
            }
        }
    }
    v
}

/// What a draw left: the colour bytes, the plane's values and the stats.
type Outcome = (Vec<u8>, Vec<(Option<DepthValue>, Option<u8>)>, Option<DrawStats>);

/// One case: the draw on one thread, then on 2, 3 and 8 in bands of odd
/// heights, each from the same starting planes.
fn run_case(rng: &mut Rng) -> Result<(), String> {
    let (w, h) = (8 + (rng.next() % 120) as u32, 8 + (rng.next() % 200) as u32);
    let format = pick(rng, &FORMATS);
    let samples = pick(rng, &[1u32, 1, 1, 2, 4, 8]);
    let ntri = 1 + (rng.next() % 30) as usize;
    let verts = mesh(rng, ntri);
    let indices: Vec<u32> = (0..ntri as u32 * 3 + 3)
        .map(|_| (rng.next() % (ntri as u64 * 3 + 2)) as u32)
        .collect();
    let indexed = samples == 1 && rng.next() % 4 == 0;
    let rs = raster_state(rng, w, h);
    let mut fs = fragment_state(rng, format, w);
    if samples == 1 {
        fs.alpha_to_coverage = false;
    }
    let dformat = (rng.next() % 4 != 0).then(|| states::depth_format(rng));
    let ds0 = dformat.map(|f| plane(rng, w, h, samples, f));
    let format = if samples > 1 && format.is_indexed() {
        Format::Rgba8888
    } else {
        format
    };
    let colour0: Vec<u8> = rng.bytes(w as usize * samples as usize * h as usize * 4);
    let tex = texture(rng);
    let s = sampler(rng);
    let shader_kind = rng.next() % 4;
    let budget = (6 + rng.next() % 40) as f32;
    let discard_below = (rng.next() % 4) as f32 / 8.0;
    let closure = move |f: &FragmentIn<'_, 3>| {
        let g = f.varyings[2];
        (g >= discard_below).then(|| {
            [
                (f.varyings[0] * 40.0) as u8,
                (f.varyings[1] * 40.0) as u8,
                (g * 255.0) as u8,
                200,
            ]
        })
    };

    let draw = |rs: &RasterState| -> Outcome {
        let mut ds = ds0.clone();
        let stats;
        let bytes;
        if samples == 1 {
            let bpp = format.bytes_per_pixel().unwrap();
            let mut fb = Surface::new(w, h, format).unwrap();
            let n = fb.bytes().len();
            fb.bytes_mut().copy_from_slice(&colour0[..n]);
            let _ = bpp;
            stats = match (shader_kind, indexed) {
                (0, false) => draw_triangles_with(&mut fb, ds.as_mut(), &verts, rs, &fs, Textured::new(&tex, &s)),
                (1, false) => {
                    draw_triangles_with(&mut fb, ds.as_mut(), &verts, rs, &fs, Textured::auto(&tex, &s, budget))
                }
                (0 | 1, true) => {
                    draw_indexed_with(&mut fb, ds.as_mut(), &verts, &indices, rs, &fs, Textured::new(&tex, &s))
                }
                (_, false) => draw_triangles_with(&mut fb, ds.as_mut(), &verts, rs, &fs, ParallelFragment(closure)),
                (_, true) => draw_indexed_with(
                    &mut fb,
                    ds.as_mut(),
                    &verts,
                    &indices,
                    rs,
                    &fs,
                    ParallelFragment(closure),
                ),
            }
            .ok();
            bytes = fb.bytes().to_vec();
        } else {
            let mut ms = Multisample::new(w, h, samples, format).unwrap();
            ms.clear([colour0[0], colour0[1], colour0[2], colour0[3]]);
            stats = match shader_kind {
                0 => draw_triangles_ms_with(&mut ms, ds.as_mut(), &verts, rs, &fs, Textured::new(&tex, &s)),
                1 => draw_triangles_ms_with(&mut ms, ds.as_mut(), &verts, rs, &fs, Textured::auto(&tex, &s, budget)),
                _ => draw_triangles_ms_with(&mut ms, ds.as_mut(), &verts, rs, &fs, ParallelFragment(closure)),
            }
            .ok();
            bytes = ms.samples_surface().bytes().to_vec();
        }
        (bytes, ds.as_ref().map(plane_values).unwrap_or_default(), stats)
    };

    let one = draw(&RasterState { threads: 1, ..rs });
    // Bands start at multiples of 16 rows (the patterns' period).
    let split = [(2u32, 16u32), (3, 48), (8, 16), (2, 80), (3, 32)][(rng.next() % 5) as usize];
    let many = with_band_rows(split.1, || draw(&RasterState { threads: split.0, ..rs }));
    let what = format!(
        "{w}x{h} {format:?} {samples} samples, {ntri} triangles, shader {shader_kind}, {:?}, {} threads in bands of {}",
        dformat, split.0, split.1
    );
    if one.2 != many.2 {
        return Err(format!(
            "{what}: stats {:?} on one thread, {:?} on several",
            one.2, many.2
        ));
    }
    if let Some(i) = one.0.iter().zip(&many.0).position(|(a, b)| a != b) {
        return Err(format!("{what}: colour byte {i} differs"));
    }
    if let Some(i) = one.1.iter().zip(&many.1).position(|(a, b)| a != b) {
        return Err(format!(
            "{what}: plane value {i} differs: {:?} / {:?}",
            one.1[i], many.1[i]
        ));
    }
    Ok(())
}

proptest! {
    #[test]
    fn a_draw_on_several_threads_is_the_draw_on_one((fields, seed) in case_inputs()) {
        prop_assert_eq!(run_case(&mut Rng::from_fields(&fields, seed)), Ok(()));
    }
}

/// The split is exercised: a floor that covers the whole target on 3
/// threads in bands of 16 rows draws what one thread draws, every band
/// written (no band left out or drawn twice).
#[test]
fn a_full_screen_draw_is_the_same_in_every_band() {
    let (w, h) = (200u32, 150u32);
    let mut rng = Rng::new(7);
    let tex = texture(&mut rng);
    let s = Sampler::default();
    let v = [
        Vertex::new([-1.0, -1.0, 0.5, 1.0], [0.0, 0.0, 1.0]),
        Vertex::new([3.0, -1.0, 0.5, 1.0], [8.0, 0.0, 1.0]),
        Vertex::new([-1.0, 3.0, 0.5, 1.0], [0.0, 8.0, 1.0]),
    ];
    let fs = FragmentState {
        depth: Some(DepthState::default()),
        ..FragmentState::default()
    };
    let draw = |threads: u32| {
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut ds = DepthStencil::new(w, h, DepthFormat::D24S8, true).unwrap();
        let rs = RasterState {
            threads,
            ..RasterState::new(w, h)
        };
        let st = with_band_rows(16, || {
            draw_triangles_with(&mut fb, Some(&mut ds), &v, &rs, &fs, Textured::new(&tex, &s))
        })
        .unwrap();
        (fb.bytes().to_vec(), plane_values(&ds), st.fragments)
    };
    let (one, three) = (draw(1), draw(3));
    assert_eq!(one.2, u64::from(w * h));
    assert_eq!(three.2, one.2);
    assert!(one.0 == three.0, "colour planes differ");
    assert!(one.1 == three.1, "depth planes differ");
    // Every pixel was written (alpha 255 from the texture's opaque texels
    // is not guaranteed: the depth plane says each was drawn).
    assert!(three
        .1
        .iter()
        .all(|&(d, _)| d == Some(DepthValue::Unorm((0.75 * 16_777_215.0f64).round() as u32))));
}

/// The large 2D calls (fills under every Rop, copies and ternary blits
/// between two surfaces with conversions, keys, plane masks and tiled
/// brushes, pattern and stipple fills, mono expansion, `composite` and
/// `fill_rect` under blend states, scissors and dither) in a pool of three
/// threads and in a pool of one: every byte the same. Half the cases are
/// past the size at which a call is shared out; the other half are small
/// and shared out anyway (`with_split_from(0)`), so that bands of a few
/// rows, and more bands than rows, are tried.
#[test]
fn a_large_2d_call_on_several_threads_is_the_call_on_one() {
    use rasterops::{blit, with_split_from, BlitOptions, Brush, KeyRule, MonoOptions, Rop, Rop3};
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let many = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
    let formats = [
        Format::Xrgb8888,
        Format::Rgba8888,
        Format::Rgb565Le,
        Format::Index8,
        Format::Rgb888,
        Format::Index4Msb,
    ];
    let mut rng = Rng::new(0x2d2d);
    for case in 0..64 {
        let large = case % 2 == 0;
        let (w, h) = if large {
            (520 + (rng.next() % 200) as u32, 520 + (rng.next() % 300) as u32)
        } else {
            (1 + (rng.next() % 90) as u32, 1 + (rng.next() % 70) as u32)
        };
        let (sf, df) = (pick(&mut rng, &formats), pick(&mut rng, &formats));
        let df = if !sf.is_indexed() && df.is_indexed() {
            Format::Xrgb8888
        } else {
            df
        };
        let mut src = Surface::new(w, h, sf).unwrap();
        let n = src.bytes().len();
        src.bytes_mut().copy_from_slice(&rng.bytes(n));
        let mut mono = Surface::new(w + 9, h, Format::Index1Msb).unwrap();
        let n = mono.bytes().len();
        mono.bytes_mut().copy_from_slice(&rng.bytes(n));
        let mut tile = Surface::new(1 + (rng.next() % 9) as u32, 1 + (rng.next() % 19) as u32, df).unwrap();
        let n = tile.bytes().len();
        tile.bytes_mut().copy_from_slice(&rng.bytes(n));
        let mut dst0 = Surface::new(w + 7, h + 5, df).unwrap();
        let n = dst0.bytes().len();
        dst0.bytes_mut().copy_from_slice(&rng.bytes(n));
        let palette: Vec<u32> = (0..256).map(|_| rng.next() as u32).collect();
        let rect = Rect::new(
            (rng.next() % 9) as i32 - 4,
            (rng.next() % 23) as i32 - 4,
            w,
            h - (rng.next() % (h as u64).min(9)) as u32,
        );
        let (dx, dy) = ((rng.next() % 11) as i32 - 3, (rng.next() % 17) as i32 - 3);
        // Tile origins anywhere, the extremes included.
        let origin = match rng.next() % 4 {
            0 => (i32::MIN + (rng.next() % 7) as i32, i32::MAX - (rng.next() % 7) as i32),
            _ => ((rng.next() % 41) as i32 - 20, (rng.next() % 41) as i32 - 20),
        };
        let rop = Rop::ALL[(rng.next() % 16) as usize];
        let rop3 = Rop3((rng.next() % 256) as u8);
        let raw = rng.next() as u32;
        let mask = if rng.next() % 2 == 0 {
            u32::MAX
        } else {
            rng.next() as u32
        };
        let mut fs = states::fragment_state(&mut rng, 600);
        fs.alpha_to_coverage = false;
        if df.is_indexed() && !matches!(fs.color, ColorOp::Logic(_) | ColorOp::Replace) {
            fs.color = ColorOp::Replace;
        }
        let kind = (case / 2) % 9;
        let tile = || tile.view(tile.bounds()).unwrap();
        let bits = || mono.view(mono.bounds()).unwrap();
        let call = |dst: &mut Surface<Vec<u8>>| match kind {
            0 => dst.fill_rop(rect, raw, rop, mask),
            1 => {
                let mut o = BlitOptions::new().rop(rop).plane_mask(mask).palette(&palette);
                if raw % 3 == 0 {
                    o = o.color_key(raw & sf.value_mask(), KeyRule::Source);
                }
                blit::copy(&src, rect, dst, dx, dy, &o).unwrap();
            }
            2 if !sf.is_indexed() => composite(&src, rect, dst, dx, dy, &fs).unwrap(),
            3 => {
                let brush = Brush::Tile {
                    tile: tile(),
                    origin,
                    palette: None,
                };
                let o = BlitOptions::new().plane_mask(mask).palette(&palette);
                blit::copy_rop3(&src, rect, dst, dx, dy, &brush, rop3, &o).unwrap();
            }
            4 => {
                let brush = Brush::Tile {
                    tile: tile(),
                    origin,
                    palette: None,
                };
                dst.fill_pattern(rect, &brush, rop3, mask).unwrap();
            }
            5 => {
                let bg = (raw % 2 == 0).then_some(raw >> 7);
                let brush = Brush::Stipple {
                    bits: bits(),
                    fg: raw,
                    bg,
                    origin,
                };
                // A transparent stipple takes the two-operand modes only.
                let rop3 = if bg.is_none() { Rop3::PATCOPY } else { rop3 };
                dst.fill_pattern(rect, &brush, rop3, mask).unwrap();
            }
            6 | 7 => {
                let mut o = if kind == 6 {
                    MonoOptions::transparent(raw)
                } else {
                    MonoOptions::opaque(raw, raw.rotate_left(9))
                };
                o = o.rop(rop).plane_mask(mask).invert_source(raw % 5 == 0);
                // A source starting inside a byte.
                let from = Rect::new(rect.x + (raw % 7) as i32, rect.y, rect.w, rect.h);
                blit::expand_mono(&bits(), from, dst, dx, dy, &o).unwrap();
            }
            _ => fill_rect(dst, rect, raw.to_le_bytes(), &fs).unwrap(),
        };
        let run = |pool: &rayon::ThreadPool| {
            let mut dst = dst0.clone();
            // Large calls meet the threshold as shipped; small ones are
            // shared out whatever their size.
            pool.install(|| with_split_from(if large { 512 * 512 } else { 0 }, || call(&mut dst)));
            dst.bytes().to_vec()
        };
        let (a, b) = (run(&one), run(&many));
        if let Some(i) = a.iter().zip(&b).position(|(x, y)| x != y) {
            panic!("case {case} (kind {kind}, {sf:?} -> {df:?}, {rect:?}): byte {i} differs");
        }
    }
}
