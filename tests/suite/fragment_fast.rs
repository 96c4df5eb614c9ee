//! The fragment fast paths (RGBA8 byte-order targets) against the general
//! per-fragment loop, which an ARGB8888 target takes: the same state and
//! spans must give the same channels and the same depth plane. Also: no
//! state combination panics.

use crate::case_inputs;
use crate::common;
use common::Rng;
use proptest::prelude::{prop_assert, proptest};
use rasterops::fragment::*;
use rasterops::{Format, Rect, Rop, Surface};

fn rand_blend(rng: &mut Rng) -> BlendState {
    let mut b = BlendState::new(
        BlendEquation::ALL[(rng.next() % 5) as usize],
        BlendFactor::ALL[(rng.next() % 15) as usize],
        BlendFactor::ALL[(rng.next() % 15) as usize],
    );
    b.src_alpha = BlendFactor::ALL[(rng.next() % 15) as usize];
    b.constant = (rng.next() as u32).to_le_bytes();
    b.srgb = rng.next() % 4 == 0;
    b
}

fn rand_state(rng: &mut Rng, full: bool) -> FragmentState {
    let color = match rng.next() % 4 {
        0 => ColorOp::Replace,
        1 => ColorOp::Blend(BlendState::premultiplied_over()),
        2 => ColorOp::Blend(rand_blend(rng)),
        _ if full => ColorOp::Logic(Rop::ALL[(rng.next() % 16) as usize]),
        _ => ColorOp::Replace,
    };
    let depth = (rng.next() % 3 != 0).then(|| DepthState {
        func: CompareFunc::ALL[(rng.next() % 8) as usize],
        write: rng.next() % 2 == 0,
    });
    let face = |rng: &mut Rng| StencilFace {
        func: CompareFunc::ALL[(rng.next() % 8) as usize],
        reference: rng.next() as u8,
        read_mask: rng.next() as u8,
        write_mask: rng.next() as u8,
        fail: StencilOp::ALL[(rng.next() % 8) as usize],
        depth_fail: StencilOp::ALL[(rng.next() % 8) as usize],
        pass: StencilOp::ALL[(rng.next() % 8) as usize],
    };
    FragmentState {
        scissor: (rng.next() % 3 == 0).then(|| Rect::new(rng.next() as i32 % 20, 0, (rng.next() % 30) as u32, 8)),
        stencil: (full && rng.next() % 2 == 0).then(|| StencilState {
            front: face(rng),
            back: face(rng),
        }),
        depth,
        color,
        color_mask: if full && rng.next() % 3 == 0 {
            [rng.next() % 2 == 0, true, rng.next() % 2 == 0, false]
        } else {
            [true; 4]
        },
        fog: (full && rng.next() % 4 == 0).then_some(Fog {
            mode: FogMode::Exp { density: 0.5 },
            color: [9, 8, 7, 6],
            color_f32: None,
        }),
        dither: full && rng.next() % 2 == 0,
        alpha_to_coverage: full && rng.next() % 2 == 0,
        alpha_test: (full && rng.next() % 3 == 0).then(|| AlphaTest {
            func: CompareFunc::ALL[(rng.next() % 8) as usize],
            reference: (rng.next() % 256) as f32 / 255.0,
        }),
    }
}

fn rand_depths(rng: &mut Rng, n: usize) -> Vec<f32> {
    (0..n)
        .map(|_| match rng.next() % 10 {
            0 => f32::NAN,
            1 => -0.5,
            2 => 1.5,
            3 => 0.5,
            _ => (rng.next() % 1000) as f32 / 999.0,
        })
        .collect()
}

proptest! {
    #[test]
    fn fast_paths_match_the_general_loop((fields, seed) in case_inputs()) {
        let mut rng = Rng::from_fields(&fields, seed);
        let (w, h) = (1 + (rng.next() % 24) as u32, 1 + (rng.next() % 4) as u32);
        let mut fast = Surface::new(w, h, Format::Rgba8888Premul).unwrap();
        let bytes = rng.bytes(fast.bytes().len());
        fast.bytes_mut().copy_from_slice(&bytes);
        // The same stored channels in ARGB8888 (bytes B, G, R, A).
        let mut slow = Surface::new(w, h, Format::Argb8888).unwrap();
        for y in 0..h {
            for x in 0..w {
                let c = Format::Rgba8888Premul.channels(fast.pixel(x, y).unwrap());
                slow.set_pixel(x, y, Format::Argb8888.from_channels(c));
            }
        }
        let fmt = if rng.next() % 3 == 0 { DepthFormat::D16 } else { DepthFormat::D32F };
        let mut ds_fast = DepthStencil::new(w, h, fmt, false).unwrap();
        ds_fast.clear_depth((rng.next() % 100) as f32 / 99.0);
        let mut ds_slow = ds_fast.clone();
        let use_ds = rng.next() % 4 != 0;
        for _ in 0..4 {
            let state = rand_state(&mut rng, false);
            let n = (rng.next() % 40) as usize;
            let colors: Vec<[u8; 4]> = rng.words(n).into_iter().map(|w| (w as u32).to_le_bytes()).collect();
            let depths = rand_depths(&mut rng, n);
            let span = Span::new(rng.next() as i32 % 30 - 8, (rng.next() % (h as u64 + 2)) as i32 - 1, &colors).with_depth(&depths);
            draw_span(&mut fast, use_ds.then_some(&mut ds_fast), &span, &state).unwrap();
            draw_span(&mut slow, use_ds.then_some(&mut ds_slow), &span, &state).unwrap();
            for y in 0..h {
                for x in 0..w {
                    let a = Format::Rgba8888Premul.channels(fast.pixel(x, y).unwrap());
                    let b = Format::Argb8888.channels(slow.pixel(x, y).unwrap());
                    prop_assert!(a == b, "pixel ({x},{y}) fast {a:?} general {b:?} state {state:?}");
                    prop_assert!(ds_fast.depth(x, y, 0) == ds_slow.depth(x, y, 0), "depth ({x},{y}) {state:?}");
                }
            }
        }
    }

    #[test]
    fn no_state_combination_panics((fields, seed) in case_inputs()) {
        let mut rng = Rng::from_fields(&fields, seed);
        let formats = [Format::Rgb565Le, Format::Xrgb1555Be, Format::Rgb888, Format::Xrgb8888, Format::Bgra8888, Format::Rgba8888, Format::Index8, Format::Index1Msb];
        let f = formats[(rng.next() % formats.len() as u64) as usize];
        let (w, h) = (1 + (rng.next() % 16) as u32, 1 + (rng.next() % 4) as u32);
        let mut c = Surface::new(w, h, f).unwrap();
        let dfmt = [DepthFormat::D16, DepthFormat::D24S8, DepthFormat::D32F, DepthFormat::S8][(rng.next() % 4) as usize];
        // Sometimes a plane smaller than the surface: an error, not a panic.
        let (dw, dh) = if rng.next() % 5 == 0 { (1, 1) } else { (w, h) };
        let mut ds = DepthStencil::new(dw, dh, dfmt, rng.next() % 2 == 0).unwrap();
        for _ in 0..6 {
            let state = rand_state(&mut rng, true);
            let n = (rng.next() % 40) as usize;
            let colors: Vec<[u8; 4]> = rng.words(n).into_iter().map(|w| (w as u32).to_le_bytes()).collect();
            let depths = rand_depths(&mut rng, n / 2);
            let mut span = Span::new((rng.next() % 64) as i32 - 32, (rng.next() % 8) as i32 - 2, &colors).with_depth(&depths);
            span.front_facing = rng.next() % 2 == 0;
            let _ = draw_span(&mut c, (rng.next() % 2 == 0).then_some(&mut ds), &span, &state);
            let _ = fill_rect(&mut c, Rect::new(-3, -3, 40, 3), [1, 2, 3, 4], &state);
        }
        prop_assert!(c.width() == w);
    }
}

#[test]
fn premultiplied_source_over_fast_path_exhaustively() {
    // Every destination value and alpha, three source levels each, against
    // the general blend (itself checked against the f64 formula).
    let over = BlendState::premultiplied_over();
    let state = FragmentState {
        color: ColorOp::Blend(over),
        ..Default::default()
    };
    for a in 0..=255u8 {
        for s in [0, a / 2, a] {
            let mut f = Surface::new(256, 1, Format::Rgba8888Premul).unwrap();
            for d in 0..=255u8 {
                f.set_pixel(d as u32, 0, u32::from_le_bytes([d, 255 - d, d / 2, d]));
            }
            let before = f.clone();
            draw_span(&mut f, None, &Span::new(0, 0, &[[s, s, a - s, a]; 256]), &state).unwrap();
            for x in 0..256u32 {
                let d = Format::Rgba8888Premul.channels(before.pixel(x, 0).unwrap());
                let want = over.apply([s, s, a - s, a], d);
                assert_eq!(
                    Format::Rgba8888Premul.channels(f.pixel(x, 0).unwrap()),
                    want,
                    "s {s} a {a} d {d:?}"
                );
            }
        }
    }
}
