//! The per-fragment operations against independent references: the GL
#![allow(clippy::type_complexity)]
//! blend formula in f64, stencil and depth rules written from the spec,
//! tiny-skia's compositing, and the lecture's translucency ordering.

use crate::common;
use common::Rng;
use rasterops::fragment::*;
use rasterops::{Format, Rect, Rop, Surface};

/// GL's blend in f64 (`common::blend_ref`), rounded to 8 bits.
fn ref_blend(b: &BlendState, s8: [u8; 4], d8: [u8; 4]) -> [u8; 4] {
    let n = |v: [u8; 4]| v.map(|x| x as f64 / 255.0);
    common::blend_ref::blend(b, n(s8), n(d8)).map(|v| (v * 255.0).round() as u8)
}

fn rand4(rng: &mut Rng) -> [u8; 4] {
    let v = rng.next();
    [v as u8, (v >> 8) as u8, (v >> 16) as u8, (v >> 24) as u8]
}

#[test]
fn every_equation_and_factor_pair_is_correctly_rounded() {
    let mut rng = Rng::new(77);
    let mut checked = 0u64;
    for eq in BlendEquation::ALL {
        for fs in BlendFactor::ALL {
            for fd in BlendFactor::ALL {
                let mut b = BlendState::new(eq, fs, fd);
                for _ in 0..200 {
                    b.constant = rand4(&mut rng);
                    // Separate alpha state, drawn at random.
                    b.alpha_eq = BlendEquation::ALL[(rng.next() % 5) as usize];
                    b.src_alpha = BlendFactor::ALL[(rng.next() % 15) as usize];
                    b.dst_alpha = BlendFactor::ALL[(rng.next() % 15) as usize];
                    let (s, d) = (rand4(&mut rng), rand4(&mut rng));
                    assert_eq!(b.apply(s, d), ref_blend(&b, s, d), "{b:?} s {s:?} d {d:?}");
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 5 * 15 * 15 * 200);
}

/// A float blend constant (`glBlendColor(0.5, ...)`, which no 8-bit value
/// holds) blends in f32 and rounds once: the exact blend of the f64
/// reference, rounded, for every equation and factor pair, except where
/// the exact value sits within 1e-4 of a rounding tie (there f32 may land
/// on either side).
#[test]
fn float_blend_constants_round_the_exact_blend() {
    let mut rng = Rng::new(78);
    let (mut checked, mut ties) = (0u64, 0u64);
    let constants = |rng: &mut Rng| -> [f32; 4] {
        match rng.next() % 3 {
            0 => [0.5; 4],
            1 => core::array::from_fn(|_| (rng.next() % 1001) as f32 / 1000.0),
            _ => core::array::from_fn(|_| (rng.next() % 1400) as f32 / 1000.0 - 0.2),
        }
    };
    for eq in BlendEquation::ALL {
        for fs in BlendFactor::ALL {
            for fd in BlendFactor::ALL {
                let mut b = BlendState::new(eq, fs, fd);
                for _ in 0..60 {
                    b.constant_f32 = Some(constants(&mut rng));
                    b.constant = rand4(&mut rng); // ignored while the float one is set
                    let (s, d) = (rand4(&mut rng), rand4(&mut rng));
                    let n = |v: [u8; 4]| v.map(|c| c as f64 / 255.0);
                    let exact = common::blend_ref::blend(&b, n(s), n(d)).map(|v| v * 255.0);
                    let got = b.apply(s, d);
                    for c in 0..4 {
                        let near_tie = (exact[c] - exact[c].floor() - 0.5).abs() < 1e-4;
                        let want = exact[c].round() as i32;
                        if near_tie {
                            ties += 1;
                            assert!((got[c] as i32 - want).abs() <= 1, "{b:?} s {s:?} d {d:?}");
                        } else {
                            assert_eq!(
                                got[c] as i32, want,
                                "{b:?} s {s:?} d {d:?} channel {c}: exact {}",
                                exact[c]
                            );
                        }
                    }
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 5 * 15 * 15 * 60);
    assert!(ties > 0, "no case near a tie");
    // The 8-bit constant nearest 0.5 is not 0.5: an even mix differs.
    let mut b = BlendState::new(
        BlendEquation::Add,
        BlendFactor::ConstantColor,
        BlendFactor::ConstantColor,
    );
    b.constant_f32 = Some([0.5; 4]);
    assert_eq!(b.apply([200; 4], [100; 4]), [150; 4]);
}

#[test]
fn source_over_exhaustively_on_one_channel() {
    // Every (source, alpha, destination) of premultiplied source-over.
    let b = BlendState::premultiplied_over();
    for a in 0..=255u8 {
        for s in 0..=a {
            for d in (0..=255u8).step_by(3) {
                let got = b.apply([s, 0, 0, a], [d, 0, 0, 255]);
                let want = ref_blend(&b, [s, 0, 0, a], [d, 0, 0, 255]);
                assert_eq!(got[0], want[0], "s {s} a {a} d {d}");
            }
        }
    }
}

#[test]
fn agrees_with_tiny_skia_porter_duff_within_one() {
    use tiny_skia::BlendMode as M;
    use BlendFactor::*;
    let modes = [
        (M::Source, One, Zero),
        (M::SourceOver, One, OneMinusSrcAlpha),
        (M::DestinationOver, OneMinusDstAlpha, One),
        (M::SourceIn, DstAlpha, Zero),
        (M::DestinationIn, Zero, SrcAlpha),
        (M::SourceOut, OneMinusDstAlpha, Zero),
        (M::DestinationOut, Zero, OneMinusSrcAlpha),
        (M::SourceAtop, DstAlpha, OneMinusSrcAlpha),
        (M::DestinationAtop, OneMinusDstAlpha, SrcAlpha),
        (M::Xor, OneMinusDstAlpha, OneMinusSrcAlpha),
        (M::Plus, One, One),
        (M::Clear, Zero, Zero),
    ];
    let mut rng = Rng::new(4);
    let (w, h) = (64u32, 16u32);
    let premul = |rng: &mut Rng| {
        let c = rand4(rng);
        tiny_skia::PremultipliedColorU8::from_rgba(c[0].min(c[3]), c[1].min(c[3]), c[2].min(c[3]), c[3]).unwrap()
    };
    let mut src = tiny_skia::Pixmap::new(w, h).unwrap();
    let mut dst = tiny_skia::Pixmap::new(w, h).unwrap();
    src.pixels_mut().iter_mut().for_each(|p| *p = premul(&mut rng));
    dst.pixels_mut().iter_mut().for_each(|p| *p = premul(&mut rng));
    for (mode, fs, fd) in modes {
        let mut theirs = dst.clone();
        let paint = tiny_skia::PixmapPaint {
            blend_mode: mode,
            ..Default::default()
        };
        theirs.draw_pixmap(0, 0, src.as_ref(), &paint, tiny_skia::Transform::identity(), None);
        let b = BlendState::new(BlendEquation::Add, fs, fd);
        for (i, (sp, dp)) in src.pixels().iter().zip(dst.pixels()).enumerate() {
            let s = [sp.red(), sp.green(), sp.blue(), sp.alpha()];
            let d = [dp.red(), dp.green(), dp.blue(), dp.alpha()];
            let ours = b.apply(s, d);
            let t = theirs.pixels()[i];
            let t = [t.red(), t.green(), t.blue(), t.alpha()];
            for c in 0..4 {
                assert!(
                    ours[c].abs_diff(t[c]) <= 1,
                    "{mode:?} s {s:?} d {d:?}: ours {ours:?} tiny-skia {t:?}"
                );
            }
        }
    }
}

#[test]
fn srgb_transfer_matches_the_standard() {
    for v in 0..=255u8 {
        let c = v as f64 / 255.0;
        let want = if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        };
        assert!((srgb_to_linear(v) as f64 - want).abs() < 1e-6, "{v}");
        // Encoding the decoded value gives the value back.
        assert_eq!(linear_to_srgb(srgb_to_linear(v)), v);
    }
    // sRGB blending mixes light: 50 % of white over black is 188, not 128.
    let mut b = BlendState::new(
        BlendEquation::Add,
        BlendFactor::ConstantAlpha,
        BlendFactor::OneMinusConstantAlpha,
    );
    b.constant = [0, 0, 0, 128];
    b.srgb = true;
    let out = b.apply([255, 255, 255, 255], [0, 0, 0, 255]);
    let want = {
        let l = 128.0 / 255.0f64;
        let c = 1.055 * l.powf(1.0 / 2.4) - 0.055;
        (c * 255.0).round() as u8
    };
    assert_eq!(out[0], want);
    assert_eq!(want, 188);
}

/// Stencil op from the GL spec's wording, independently.
fn ref_stencil_op(op: StencilOp, s: u8, r: u8) -> u8 {
    match op {
        StencilOp::Keep => s,
        StencilOp::Zero => 0,
        StencilOp::Replace => r,
        StencilOp::Incr => {
            if s == 255 {
                255
            } else {
                s + 1
            }
        }
        StencilOp::IncrWrap => ((s as u16 + 1) % 256) as u8,
        StencilOp::Decr => {
            if s == 0 {
                0
            } else {
                s - 1
            }
        }
        StencilOp::DecrWrap => ((s as u16 + 255) % 256) as u8,
        StencilOp::Invert => 255 - s,
    }
}

#[test]
fn stencil_ops_every_value_and_masks() {
    for op in StencilOp::ALL {
        for s in 0..=255u8 {
            for r in [0u8, 1, 0x7f, 0x80, 0xfe, 0xff, 0x5a] {
                for wm in [0xffu8, 0x00, 0x0f, 0xf0, 0x81] {
                    let face = StencilFace {
                        reference: r,
                        write_mask: wm,
                        ..Default::default()
                    };
                    let v = ref_stencil_op(op, s, r);
                    let want = (v & wm) | (s & !wm);
                    assert_eq!(face.update(s, op), want, "{op:?} s {s} r {r} wm {wm:#x}");
                }
            }
        }
    }
}

#[test]
fn stencil_compare_functions_exhaustively() {
    let funcs: [(CompareFunc, fn(u8, u8) -> bool); 8] = [
        (CompareFunc::Never, |_, _| false),
        (CompareFunc::Less, |r, s| r < s),
        (CompareFunc::Equal, |r, s| r == s),
        (CompareFunc::LessEqual, |r, s| r <= s),
        (CompareFunc::Greater, |r, s| r > s),
        (CompareFunc::NotEqual, |r, s| r != s),
        (CompareFunc::GreaterEqual, |r, s| r >= s),
        (CompareFunc::Always, |_, _| true),
    ];
    for (i, (func, f)) in funcs.iter().enumerate() {
        assert_eq!(CompareFunc::from_gl(0x0200 + i as u32), Some(*func));
        for r in 0..=255u8 {
            for s in 0..=255u8 {
                for m in [0xffu8, 0x0f, 0x00, 0xa5] {
                    let face = StencilFace {
                        func: *func,
                        reference: r,
                        read_mask: m,
                        ..Default::default()
                    };
                    assert_eq!(face.test(s), f(r & m, s & m), "{func:?} r {r} s {s} m {m:#x}");
                }
            }
        }
    }
}

#[test]
fn depth_functions_at_format_boundaries() {
    let funcs: [(CompareFunc, fn(f64, f64) -> bool); 8] = [
        (CompareFunc::Never, |_, _| false),
        (CompareFunc::Less, |a, b| a < b),
        (CompareFunc::Equal, |a, b| a == b),
        (CompareFunc::LessEqual, |a, b| a <= b),
        (CompareFunc::Greater, |a, b| a > b),
        (CompareFunc::NotEqual, |a, b| a != b),
        (CompareFunc::GreaterEqual, |a, b| a >= b),
        (CompareFunc::Always, |_, _| true),
    ];
    for format in [DepthFormat::D16, DepthFormat::D24S8, DepthFormat::D32F] {
        // Stored depths exactly on the format's grid, and their neighbours
        // one LSB (unorm) or one ulp (float) away.
        let max = match format {
            DepthFormat::D16 => 65535.0f64,
            DepthFormat::D24S8 => 16_777_215.0,
            DepthFormat::D32F | DepthFormat::S8 => 0.0,
            other => unimplemented!("no grid for {other:?}"),
        };
        let grid: Vec<(f32, [f32; 3])> = if max > 0.0 {
            [0.0, 1.0, (max / 2.0).floor(), max - 1.0, max]
                .iter()
                .map(|&k| {
                    let at = |k: f64| (k.clamp(0.0, max) / max) as f32;
                    (at(k), [at(k - 1.0), at(k), at(k + 1.0)])
                })
                .collect()
        } else {
            [0.0f32, 0.25, 0.5, 0.999, 1.0]
                .iter()
                .map(|&z| {
                    let down = if z > 0.0 { f32::from_bits(z.to_bits() - 1) } else { z };
                    let up = if z < 1.0 { f32::from_bits(z.to_bits() + 1) } else { z };
                    (z, [down, z, up])
                })
                .collect()
        };
        assert!(format.resolution(0.5) > 0.0);
        for (stored, neighbours) in grid {
            for (ni, incoming) in neighbours.into_iter().enumerate() {
                let delta = ni as f32 - 1.0;
                for (func, f) in funcs {
                    let mut ds = DepthStencil::new(1, 1, format, false).unwrap();
                    ds.clear_depth(stored);
                    let mut c = Surface::new(1, 1, Format::Rgba8888).unwrap();
                    let state = FragmentState {
                        depth: Some(DepthState { func, write: true }),
                        ..Default::default()
                    };
                    let span = Span::new(0, 0, &[[9, 9, 9, 9]]).with_depth(std::slice::from_ref(&incoming));
                    draw_span(&mut c, Some(&mut ds), &span, &state).unwrap();
                    // The reference compares the quantised values as reals.
                    let q = |z: f32| match format.quantize(z) {
                        DepthValue::Unorm(v) => v as f64,
                        DepthValue::Float(f) => f as f64,
                    };
                    let pass = f(q(incoming), q(stored));
                    assert_eq!(
                        c.pixel(0, 0) == Some(0x0909_0909),
                        pass,
                        "{format:?} {func:?} in {incoming} st {stored}"
                    );
                    let now = ds.depth(0, 0, 0).unwrap();
                    assert_eq!(now, format.quantize(if pass { incoming } else { stored }));
                    if delta != 0.0 && incoming != stored {
                        assert_ne!(q(incoming), q(stored), "one step apart must be distinct in {format:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn reversed_z_with_d32f_and_read_only_depth() {
    let mut ds = DepthStencil::new(3, 1, DepthFormat::D32F, false).unwrap();
    ds.clear_depth(0.0);
    let mut c = Surface::new(3, 1, Format::Rgba8888).unwrap();
    let state = FragmentState {
        depth: Some(DepthState {
            func: CompareFunc::Greater,
            write: true,
        }),
        ..Default::default()
    };
    // Near is 1 in reversed-Z: the nearer (larger) wins, whatever the order.
    draw_span(
        &mut c,
        Some(&mut ds),
        &Span::new(0, 0, &[[1; 4]; 3]).with_depth(&[0.9, 0.2, 0.5]),
        &state,
    )
    .unwrap();
    draw_span(
        &mut c,
        Some(&mut ds),
        &Span::new(0, 0, &[[2; 4]; 3]).with_depth(&[0.1, 0.8, 0.5]),
        &state,
    )
    .unwrap();
    let got: Vec<u32> = (0..3).map(|x| c.pixel(x, 0).unwrap()).collect();
    assert_eq!(got, vec![0x0101_0101, 0x0202_0202, 0x0101_0101]);
    // Depth writes off: the test still runs, the plane does not change.
    let ro = FragmentState {
        depth: Some(DepthState {
            func: CompareFunc::Greater,
            write: false,
        }),
        ..Default::default()
    };
    draw_span(
        &mut c,
        Some(&mut ds),
        &Span::new(0, 0, &[[3; 4]; 3]).with_depth(&[0.95, 0.95, 0.95]),
        &ro,
    )
    .unwrap();
    assert_eq!(ds.depth(0, 0, 0), Some(DepthValue::Float(0.9)));
    assert_eq!(c.pixel(0, 0), Some(0x0303_0303));
}

#[test]
fn two_sided_stencil_counts_shadow_volume_style() {
    // Front faces increment on depth-fail, back faces decrement (z-fail).
    let mut ds = DepthStencil::new(4, 1, DepthFormat::D24S8, true).unwrap();
    ds.clear_depth(0.5);
    let mut c = Surface::new(4, 1, Format::Rgba8888).unwrap();
    let front = StencilFace {
        depth_fail: StencilOp::IncrWrap,
        ..Default::default()
    };
    let back = StencilFace {
        depth_fail: StencilOp::DecrWrap,
        ..Default::default()
    };
    let state = FragmentState {
        stencil: Some(StencilState { front, back }),
        depth: Some(DepthState {
            func: CompareFunc::Less,
            write: false,
        }),
        color_mask: [false; 4],
        ..Default::default()
    };
    let far = [0.9f32; 4];
    let mut f = Span::new(0, 0, &[[0; 4]; 4]).with_depth(&far);
    draw_span(&mut c, Some(&mut ds), &f, &state).unwrap();
    draw_span(&mut c, Some(&mut ds), &f, &state).unwrap();
    f.front_facing = false;
    draw_span(&mut c, Some(&mut ds), &f, &state).unwrap();
    assert_eq!(ds.stencil(0, 0, 0), Some(1));
    assert_eq!(
        ds.depth(0, 0, 0),
        Some(
            DepthStencil::new(1, 1, DepthFormat::D24S8, true)
                .unwrap()
                .format()
                .quantize(0.5)
        )
    );
    assert_eq!(c.pixel(0, 0), Some(0), "colour masked off");
}

#[test]
fn stencil_fail_depth_fail_pass_ops_through_spans() {
    let mut ds = DepthStencil::new(3, 1, DepthFormat::D16, true).unwrap();
    ds.clear_depth(0.5);
    ds.clear_stencil(5);
    let mut c = Surface::new(3, 1, Format::Rgba8888).unwrap();
    // Stencil passes where stored == 5; fragment 0 has its stencil changed
    // to 7 first so that it fails.
    let face = StencilFace {
        func: CompareFunc::Equal,
        reference: 5,
        fail: StencilOp::Zero,
        depth_fail: StencilOp::Invert,
        pass: StencilOp::Incr,
        ..Default::default()
    };
    ds.clear_rect(Some(Rect::new(0, 0, 1, 1)), None, Some(7), 0xff);
    let state = FragmentState {
        stencil: Some(StencilState::both(face)),
        depth: Some(DepthState::default()),
        ..Default::default()
    };
    // Fragment 1 fails depth (0.7 > 0.5), fragment 2 passes (0.3).
    draw_span(
        &mut c,
        Some(&mut ds),
        &Span::new(0, 0, &[[1; 4]; 3]).with_depth(&[0.1, 0.7, 0.3]),
        &state,
    )
    .unwrap();
    let st: Vec<u8> = (0..3).map(|x| ds.stencil(x, 0, 0).unwrap()).collect();
    assert_eq!(st, vec![0, !5, 6]);
    let px: Vec<u32> = (0..3).map(|x| c.pixel(x, 0).unwrap()).collect();
    assert_eq!(px, vec![0, 0, 0x0101_0101]);
}

#[test]
fn logic_ops_are_the_blit_cores_rops() {
    let mut rng = Rng::new(31);
    for f in [Format::Xrgb8888, Format::Rgb565Le, Format::Index8, Format::Rgba8888] {
        for rop in Rop::ALL {
            let mut c = Surface::new(8, 1, f).unwrap();
            let init: Vec<u32> = (0..8).map(|_| rng.next() as u32 & f.value_mask()).collect();
            for (x, v) in init.iter().enumerate() {
                c.set_pixel(x as u32, 0, *v);
            }
            let colors: Vec<[u8; 4]> = (0..8).map(|_| rand4(&mut rng)).collect();
            let state = FragmentState {
                color: ColorOp::Logic(rop),
                ..Default::default()
            };
            draw_span(&mut c, None, &Span::new(0, 0, &colors), &state).unwrap();
            for x in 0..8 {
                let s = f.from_channels(colors[x]);
                let want = common::ref_rop2(rop.code(), s, init[x], f.bits_per_pixel()) & f.value_mask();
                assert_eq!(c.pixel(x as u32, 0), Some(want), "{f:?} {rop:?}");
            }
        }
    }
}

#[test]
fn color_mask_scissor_and_clears() {
    let mut c = Surface::new(6, 4, Format::Rgba8888).unwrap();
    clear_color(&mut c, None, [10, 20, 30, 40], [true; 4]);
    clear_color(
        &mut c,
        Some(Rect::new(2, 1, 10, 2)),
        [200, 200, 200, 200],
        [true, false, true, false],
    );
    assert_eq!(c.pixel(0, 0), Some(u32::from_le_bytes([10, 20, 30, 40])));
    assert_eq!(c.pixel(3, 1), Some(u32::from_le_bytes([200, 20, 200, 40])));
    assert_eq!(c.pixel(3, 3), Some(u32::from_le_bytes([10, 20, 30, 40])));
    // A span under a scissor and a mask.
    let state = FragmentState {
        scissor: Some(Rect::new(1, 0, 2, 4)),
        color_mask: [false, true, false, true],
        ..Default::default()
    };
    draw_span(&mut c, None, &Span::new(-3, 0, &[[1, 2, 3, 4]; 10]), &state).unwrap();
    assert_eq!(c.pixel(0, 0), Some(u32::from_le_bytes([10, 20, 30, 40])));
    assert_eq!(c.pixel(1, 0), Some(u32::from_le_bytes([10, 2, 30, 4])));
    assert_eq!(c.pixel(3, 0), Some(u32::from_le_bytes([10, 20, 30, 40])));
    // Depth/stencil clear honours the scissor and the stencil write mask.
    let mut ds = DepthStencil::new(6, 4, DepthFormat::D24S8, true).unwrap();
    ds.clear_rect(Some(Rect::new(0, 0, 3, 4)), Some(0.25), Some(0xff), 0x0f);
    assert_eq!(ds.stencil(0, 0, 0), Some(0x0f));
    assert_eq!(ds.stencil(4, 0, 0), Some(0));
    assert_eq!(ds.depth(4, 0, 0), Some(DepthFormat::D24S8.quantize(1.0)));
    assert_eq!(ds.depth(1, 0, 0), Some(DepthFormat::D24S8.quantize(0.25)));
}

#[test]
fn translucent_windows_in_the_right_and_the_wrong_order() {
    // The lecture: draw opaque first, then translucent far to near with
    // depth writes off. One pixel: an opaque wall at z = 0.9 (blue), two
    // straight-alpha windows at z = 0.5 (red, 50 %) and z = 0.3 (green, 25 %).
    let wall = ([0u8, 0, 255, 255], 0.9f32);
    let red = ([255u8, 0, 0, 128], 0.5f32);
    let green = ([0u8, 255, 0, 64], 0.3f32);
    let draw = |order: &[([u8; 4], f32)], depth_write_on_translucent: bool| {
        let mut c = Surface::new(1, 1, Format::Rgba8888).unwrap();
        let mut ds = DepthStencil::new(1, 1, DepthFormat::D24S8, false).unwrap();
        let opaque = FragmentState {
            depth: Some(DepthState::default()),
            ..Default::default()
        };
        draw_span(
            &mut c,
            Some(&mut ds),
            &Span::new(0, 0, &[wall.0]).with_depth(&[wall.1]),
            &opaque,
        )
        .unwrap();
        let translucent = FragmentState {
            depth: Some(DepthState {
                func: CompareFunc::Less,
                write: depth_write_on_translucent,
            }),
            color: ColorOp::Blend(BlendState::straight_over()),
            ..Default::default()
        };
        for (col, z) in order {
            draw_span(
                &mut c,
                Some(&mut ds),
                &Span::new(0, 0, &[*col]).with_depth(&[*z]),
                &translucent,
            )
            .unwrap();
        }
        c.channels_at(0, 0)
    };
    // Analytic: over(green, over(red, wall)), in reals.
    let over = |s: [f64; 4], d: [f64; 3]| -> [f64; 3] { core::array::from_fn(|i| s[i] * s[3] + d[i] * (1.0 - s[3])) };
    let n = |c: [u8; 4]| c.map(|v| v as f64 / 255.0);
    let exact = over(n(green.0), over(n(red.0), [0.0, 0.0, 1.0]));
    let right = draw(&[red, green], false);
    for i in 0..3 {
        // Two 8-bit roundings on the way: within one step each.
        assert!(
            (right[i] as f64 - exact[i] * 255.0).abs() <= 1.0,
            "right order {right:?} vs {exact:?}"
        );
    }
    // Wrong order (near first), depth writes off: both drawn, but the
    // composite is over(red, over(green, wall)): visibly different.
    let wrong = draw(&[green, red], false);
    let exact_wrong = over(n(red.0), over(n(green.0), [0.0, 0.0, 1.0]));
    for i in 0..3 {
        assert!((wrong[i] as f64 - exact_wrong[i] * 255.0).abs() <= 1.0);
    }
    assert!(
        wrong[0].abs_diff(right[0]) > 30 || wrong[1].abs_diff(right[1]) > 30,
        "order must matter: {wrong:?} {right:?}"
    );
    // Wrong order with depth writes on: the far window is rejected.
    let culled = draw(&[green, red], true);
    let exact_culled = over(n(green.0), [0.0, 0.0, 1.0]);
    for i in 0..3 {
        assert!((culled[i] as f64 - exact_culled[i] * 255.0).abs() <= 1.0);
    }
}

trait Channels {
    fn channels_at(&self, x: u32, y: u32) -> [u8; 4];
}
impl<C: rasterops::Storage> Channels for Surface<C> {
    fn channels_at(&self, x: u32, y: u32) -> [u8; 4] {
        self.format().channels(self.pixel(x, y).unwrap())
    }
}

#[test]
fn fog_factors_match_their_formulas() {
    let c = [200u8, 100, 50, 77];
    let fogc = [10u8, 20, 30, 255];
    for z in [0.0f32, 0.5, 1.0, 2.5, 10.0, 100.0] {
        let cases = [
            (
                FogMode::Linear { start: 1.0, end: 11.0 },
                ((11.0 - z as f64) / 10.0).clamp(0.0, 1.0),
            ),
            (FogMode::Exp { density: 0.3 }, (-(0.3 * z as f64)).exp()),
            (FogMode::Exp2 { density: 0.3 }, (-(0.3 * z as f64).powi(2)).exp()),
        ];
        for (mode, f) in cases {
            let fog = Fog {
                mode,
                color: fogc,
                color_f32: None,
            };
            assert!((fog.factor(z) as f64 - f).abs() < 1e-5, "{mode:?} z {z}");
            let out = fog.apply(c, z);
            for i in 0..3 {
                let want = f * c[i] as f64 + (1.0 - f) * fogc[i] as f64;
                assert!((out[i] as f64 - want).abs() <= 0.5 + 1e-3, "{mode:?} z {z}");
            }
            assert_eq!(out[3], 77, "alpha is not fogged");
        }
    }
}

/// A float fog colour (`glFog(GL_FOG_COLOR, ..)`): each fogged channel is
/// `f·c + (1 − f)·255·fog`, rounded to nearest, with the colour clamped to
/// [0, 1] (NaN reads 0); values between two 8-bit steps are kept until the
/// rounding, and the 8-bit colour is ignored while the float one is set.
#[test]
fn float_fog_colours_fog_towards_exactly_that_colour() {
    let mut rng = Rng::new(0xf09);
    let mut near_ties = 0;
    for _ in 0..20_000 {
        let fc: [f32; 4] = match rng.next() % 4 {
            0 => [0.5; 4],
            1 => [f32::NAN, -0.5, 1.5, 0.25],
            _ => core::array::from_fn(|_| (rng.next() % 10_001) as f32 / 10_000.0),
        };
        let c = rand4(&mut rng);
        let z = (rng.next() % 1200) as f32 / 100.0;
        let fog = Fog {
            mode: FogMode::Linear { start: 1.0, end: 11.0 },
            color: rand4(&mut rng),
            color_f32: Some(fc),
        };
        let f = ((11.0 - z as f64) / 10.0).clamp(0.0, 1.0);
        let out = fog.apply(c, z);
        for i in 0..3 {
            let g = if fc[i].is_nan() {
                0.0
            } else {
                (fc[i] as f64).clamp(0.0, 1.0)
            };
            let want = f * c[i] as f64 + (1.0 - f) * 255.0 * g;
            if (want - want.floor() - 0.5).abs() < 1e-3 {
                near_ties += 1;
                assert!((out[i] as f64 - want.round()).abs() <= 1.0, "{fc:?} c {c:?} z {z}");
            } else {
                assert_eq!(out[i] as f64, want.round(), "{fc:?} c {c:?} z {z} channel {i}");
            }
        }
        assert_eq!(out[3], c[3], "alpha is not fogged");
    }
    assert!(near_ties > 0);
    // Full fog of 0.5 grey: 127.5, which no 8-bit fog colour gives, rounds
    // half up to 128; half fog of black into it is 63.75, so 64.
    let grey = Fog {
        mode: FogMode::Linear { start: 0.0, end: 1.0 },
        color: [0; 4],
        color_f32: Some([0.5; 4]),
    };
    assert_eq!(grey.apply([0, 0, 0, 9], 1.0), [128, 128, 128, 9]);
    assert_eq!(grey.apply([0, 0, 0, 9], 0.5), [64, 64, 64, 9]);
}

#[test]
fn dithering_averages_to_the_exact_value_and_off_rounds() {
    // A flat 4x4 block of one 8-bit grey into RGB565: the mean of the
    // dithered 5-bit red channel equals v*31/255 within 1/32 of a step.
    for v in [0u8, 1, 7, 100, 128, 200, 254, 255] {
        let mut c = Surface::new(4, 4, Format::Rgb565Le).unwrap();
        let state = FragmentState {
            dither: true,
            ..Default::default()
        };
        for y in 0..4 {
            draw_span(&mut c, None, &Span::new(0, y, &[[v, v, v, 255]; 4]), &state).unwrap();
        }
        let mean: f64 = (0..16)
            .map(|i| (c.pixel(i % 4, i / 4).unwrap() >> 11) as f64)
            .sum::<f64>()
            / 16.0;
        assert!(
            (mean - v as f64 * 31.0 / 255.0).abs() <= 1.0 / 32.0 + 1e-9,
            "v {v}: mean {mean}"
        );
        let mut plain = Surface::new(1, 1, Format::Rgb565Le).unwrap();
        draw_span(
            &mut plain,
            None,
            &Span::new(0, 0, &[[v, v, v, 255]]),
            &FragmentState::default(),
        )
        .unwrap();
        assert_eq!(
            plain.pixel(0, 0).unwrap() >> 11,
            (v as f64 * 31.0 / 255.0).round() as u32
        );
    }
}

#[test]
fn accumulation_buffer_against_f64_and_against_8_bit_framebuffer() {
    // 64 passes of a dim image averaged: the accumulation buffer keeps
    // the precision; averaging in the 8-bit framebuffer (the alternative)
    // loses it. The gain is measured and asserted.
    let (w, h, passes) = (16u32, 4u32, 64u32);
    let mut rng = Rng::new(12);
    let frames: Vec<Vec<[u8; 4]>> = (0..passes)
        .map(|_| (0..w * h).map(|_| rand4(&mut rng).map(|c| c / 16)).collect())
        .collect();
    let mut acc = AccumBuffer::new(w, h).unwrap();
    let mut fb8 = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut exact = vec![[0f64; 4]; (w * h) as usize];
    let blend = FragmentState {
        color: ColorOp::Blend({
            let mut b = BlendState::new(BlendEquation::Add, BlendFactor::ConstantAlpha, BlendFactor::One);
            b.constant = [0, 0, 0, (255 / passes) as u8];
            b
        }),
        ..Default::default()
    };
    for f in &frames {
        let mut frame = Surface::new(w, h, Format::Rgba8888).unwrap();
        for y in 0..h {
            let row = &f[(y * w) as usize..((y + 1) * w) as usize];
            draw_span(
                &mut frame,
                None,
                &Span::new(0, y as i32, row),
                &FragmentState::default(),
            )
            .unwrap();
            draw_span(&mut fb8, None, &Span::new(0, y as i32, row), &blend).unwrap();
        }
        acc.apply(AccumOp::Accum(1.0 / passes as f32), &frame, &[]);
        for (e, c) in exact.iter_mut().zip(f) {
            for i in 0..4 {
                e[i] += c[i] as f64 / 255.0 / passes as f64;
            }
        }
    }
    let mut out = Surface::new(w, h, Format::Rgba8888).unwrap();
    acc.return_to(1.0, &mut out);
    let (mut err_acc, mut err_fb8) = (0f64, 0f64);
    for y in 0..h {
        for x in 0..w {
            let e = exact[(y * w + x) as usize];
            let a = acc.get(x, y).unwrap();
            let o = out.channels_at(x, y);
            let b = fb8.channels_at(x, y);
            for i in 0..4 {
                assert!((a[i] as f64 - e[i]).abs() < 1e-5, "accum drifted from f64");
                assert!(
                    (o[i] as f64 - e[i] * 255.0).abs() <= 0.5 + 1e-3,
                    "return rounds to nearest"
                );
                err_acc = err_acc.max((o[i] as f64 - e[i] * 255.0).abs());
                err_fb8 = err_fb8.max((b[i] as f64 - e[i] * 255.0).abs());
            }
        }
    }
    assert!(err_acc <= 0.5 + 1e-3);
    assert!(
        err_fb8 > 2.0 * err_acc,
        "8-bit averaging should lose precision: {err_fb8} vs {err_acc}"
    );
    eprintln!("max error, 8-bit units: accumulation buffer {err_acc:.3}, 8-bit framebuffer {err_fb8:.3}");
    // Values never wrap: adding beyond 1 saturates only on return.
    acc.apply(AccumOp::Add(10.0), &out, &[]);
    acc.return_to(1.0, &mut out);
    assert_eq!(out.channels_at(0, 0), [255; 4]);
    acc.apply(AccumOp::Mult(0.0), &out, &[]);
    acc.apply(AccumOp::Load(0.5), &out, &[]);
    assert_eq!(acc.get(0, 0), Some([0.5; 4]));
}

#[test]
fn stencil_only_plane_masks_drawing() {
    // S8 alone: draw a stencil mask, then draw only where it is set; the
    // depth test passes without a depth buffer.
    let mut ds = DepthStencil::new(4, 1, DepthFormat::S8, true).unwrap();
    assert!(ds.has_stencil() && !ds.format().has_depth());
    let mut c = Surface::new(4, 1, Format::Rgba8888).unwrap();
    let write_mask = FragmentState {
        stencil: Some(StencilState::both(StencilFace {
            pass: StencilOp::Replace,
            reference: 1,
            ..Default::default()
        })),
        color_mask: [false; 4],
        ..Default::default()
    };
    draw_span(&mut c, Some(&mut ds), &Span::new(1, 0, &[[0; 4]; 2]), &write_mask).unwrap();
    let use_mask = FragmentState {
        stencil: Some(StencilState::both(StencilFace {
            func: CompareFunc::Equal,
            reference: 1,
            ..Default::default()
        })),
        depth: Some(DepthState::default()),
        ..Default::default()
    };
    draw_span(
        &mut c,
        Some(&mut ds),
        &Span::new(0, 0, &[[9; 4]; 4]).with_depth(&[0.5; 4]),
        &use_mask,
    )
    .unwrap();
    let got: Vec<u32> = (0..4).map(|x| c.pixel(x, 0).unwrap()).collect();
    assert_eq!(got, vec![0, 0x0909_0909, 0x0909_0909, 0]);
}

#[test]
fn depth_stencil_clears_every_format_and_sample_count_inside_the_scissor() {
    for format in [DepthFormat::D16, DepthFormat::D24S8, DepthFormat::D32F, DepthFormat::S8] {
        for samples in [1u32, 4] {
            let mut ds = DepthStencil::multisampled(7, 5, samples, format, true).unwrap();
            ds.clear_rect(None, Some(0.75), Some(0xa5), 0xff);
            let r = Rect::new(2, 1, 3, 3);
            ds.clear_rect(Some(r), Some(0.25), Some(0x0f), 0x3c);
            for y in 0..5 {
                for x in 0..7 {
                    for s in 0..samples {
                        let inside = r.contains(x as i32, y as i32);
                        let z = if inside { 0.25 } else { 0.75 };
                        if format.has_depth() {
                            assert_eq!(
                                ds.depth(x, y, s),
                                Some(format.quantize(z)),
                                "{format:?} {samples}x ({x},{y}) s{s}"
                            );
                        }
                        let st = if inside { (0x0f & 0x3c) | (0xa5 & !0x3c) } else { 0xa5 };
                        assert_eq!(ds.stencil(x, y, s), Some(st), "{format:?} {samples}x ({x},{y}) s{s}");
                    }
                }
            }
            // A depth-only clear keeps the stencil, and the reverse.
            ds.clear_depth(0.5);
            assert_eq!(ds.stencil(0, 0, 0), Some(0xa5));
            ds.clear_stencil(1);
            if format.has_depth() {
                assert_eq!(ds.depth(0, 0, 0), Some(format.quantize(0.5)));
            }
        }
    }
}

/// Whole-plane clears are recorded and written row by row as draws touch
/// the rows: a random mix of whole and scissored clears (full and partial
/// stencil masks, depth or stencil alone) and single-fragment writes must
/// read back, at every sample, as a plain per-sample model of `glClear`
/// and of a depth ALWAYS / stencil REPLACE write.
#[test]
fn recorded_clears_read_as_written_ones() {
    let mut rng = Rng::new(91);
    let mut next = move || rng.next() as u32;
    for format in [DepthFormat::D16, DepthFormat::D24S8, DepthFormat::D32F, DepthFormat::S8] {
        for samples in [1u32, 4] {
            let (w, h) = (5u32, 6u32);
            let mut ds = DepthStencil::multisampled(w, h, samples, format, true).unwrap();
            let mut c = Surface::new(w, h, Format::Rgba8888).unwrap();
            let mut ms = Multisample::new(w, h, samples, Format::Rgba8888).unwrap();
            let n = (w * h * samples) as usize;
            let mut depth = vec![format.quantize(1.0); n];
            let mut stencil = vec![0u8; n];
            let idx = |x: u32, y: u32, s: u32| ((y * w + x) * samples + s) as usize;
            for step in 0..300 {
                match next() % 3 {
                    0 => {
                        let rect = (next() % 2 == 0).then(|| {
                            let (x, y) = (next() % w, next() % h);
                            Rect::new(x as i32, y as i32, 1 + next() % (w - x), 1 + next() % (h - y))
                        });
                        let z = (next() % 3 != 0).then(|| (next() % 1000) as f32 / 999.0);
                        let s = (next() % 3 != 0).then(|| next() as u8);
                        let mask = if next() % 2 == 0 { 0xff } else { next() as u8 };
                        ds.clear_rect(rect, z, s, mask);
                        let r = rect.unwrap_or(Rect::new(0, 0, w, h));
                        for y in r.y as u32..r.bottom() as u32 {
                            for x in r.x as u32..r.right() as u32 {
                                for smp in 0..samples {
                                    let i = idx(x, y, smp);
                                    if let Some(z) = z.filter(|_| format.has_depth()) {
                                        depth[i] = format.quantize(z);
                                    }
                                    if let Some(s) = s {
                                        stencil[i] = (s & mask) | (stencil[i] & !mask);
                                    }
                                }
                            }
                        }
                    }
                    _ => {
                        let (x, y) = (next() % w, next() % h);
                        let z = (next() % 1000) as f32 / 999.0;
                        let reference = next() as u8;
                        let state = FragmentState {
                            depth: format.has_depth().then_some(DepthState {
                                func: CompareFunc::Always,
                                write: true,
                            }),
                            stencil: Some(StencilState::both(StencilFace {
                                func: CompareFunc::Always,
                                reference,
                                pass: StencilOp::Replace,
                                ..Default::default()
                            })),
                            ..Default::default()
                        };
                        let zs = [z];
                        let span = Span::new(x as i32, y as i32, &[[9; 4]]).with_depth(&zs);
                        // The span program and the per-fragment reference
                        // both make the row ready before they touch it.
                        let reference_path = next() % 2 == 0;
                        if samples == 1 {
                            if reference_path {
                                draw_span_reference(&mut c, Some(&mut ds), &span, &state).unwrap();
                            } else {
                                draw_span(&mut c, Some(&mut ds), &span, &state).unwrap();
                            }
                        } else if reference_path {
                            ms.draw_span_reference(Some(&mut ds), &span, &state).unwrap();
                        } else {
                            ms.draw_span(Some(&mut ds), &span, &state).unwrap();
                        }
                        for smp in 0..samples {
                            let i = idx(x, y, smp);
                            if format.has_depth() {
                                depth[i] = format.quantize(z);
                            }
                            stencil[i] = reference;
                        }
                    }
                }
                for y in 0..h {
                    for x in 0..w {
                        for smp in 0..samples {
                            let i = idx(x, y, smp);
                            let at = format!("{format:?}×{samples} step {step} ({x}, {y}, {smp})");
                            if format.has_depth() {
                                assert_eq!(ds.depth(x, y, smp), Some(depth[i]), "depth {at}");
                            }
                            assert_eq!(ds.stencil(x, y, smp), Some(stencil[i]), "stencil {at}");
                        }
                    }
                }
            }
        }
    }
}

/// GL's alpha test (4.6 compatibility §17.3.4): the fragment's alpha as a
/// float, `a / 255`, against the reference clamped to [0, 1].
fn ref_alpha_passes(func: CompareFunc, a: u8, reference: f32) -> bool {
    let r = if reference.is_nan() {
        0.0
    } else {
        reference.clamp(0.0, 1.0)
    };
    let a = a as f32 / 255.0;
    match func {
        CompareFunc::Never => false,
        CompareFunc::Less => a < r,
        CompareFunc::Equal => a == r,
        CompareFunc::LessEqual => a <= r,
        CompareFunc::Greater => a > r,
        CompareFunc::NotEqual => a != r,
        CompareFunc::GreaterEqual => a >= r,
        CompareFunc::Always => true,
    }
}

/// The alpha test discards a fragment before the stencil and depth tests
/// see it: a naive per-pixel model of GL's order (alpha test; stencil
/// incremented on every fragment that reaches it; depth test LESS with
/// writes; colour) against spans of 300 fragments (longer than a chunk of
/// the compiled loops), with and without coverage, for every compare
/// function and references on, between and outside the alpha steps.
#[test]
fn alpha_test_discards_before_stencil_and_depth() {
    let mut rng = Rng::new(0xa1fa);
    let n = 300usize;
    let refs = [0.0, 1.0, 0.5, 100.0 / 255.0, 0.3, -1.0, 2.0, f32::NAN];
    let mut discarded = 0usize;
    for func in CompareFunc::ALL {
        for reference in refs {
            for with_coverage in [false, true] {
                let colors: Vec<[u8; 4]> = (0..n).map(|_| rand4(&mut rng)).collect();
                let depths: Vec<f32> = (0..n).map(|_| (rng.next() % 1000) as f32 / 999.0).collect();
                let coverage: Vec<u16> = (0..n).map(|_| (rng.next() % 4 != 0) as u16).collect();
                let face = StencilFace {
                    func: CompareFunc::Always,
                    pass: StencilOp::Incr,
                    depth_fail: StencilOp::Incr,
                    ..Default::default()
                };
                let state = FragmentState {
                    alpha_test: Some(AlphaTest { func, reference }),
                    stencil: Some(StencilState::both(face)),
                    depth: Some(DepthState::default()),
                    ..Default::default()
                };
                let mut c = Surface::new(n as u32, 1, Format::Rgba8888).unwrap();
                let mut ds = DepthStencil::new(n as u32, 1, DepthFormat::D32F, true).unwrap();
                ds.clear_depth(0.5);
                let mut span = Span::new(0, 0, &colors).with_depth(&depths);
                if with_coverage {
                    span.coverage = Some(&coverage);
                }
                draw_span(&mut c, Some(&mut ds), &span, &state).unwrap();
                for i in 0..n {
                    let covered = !with_coverage || coverage[i] & 1 == 1;
                    let reaches = covered && ref_alpha_passes(func, colors[i][3], reference);
                    discarded += (covered && !reaches) as usize;
                    let writes = reaches && depths[i] < 0.5;
                    let x = i as u32;
                    let what = format!("{func:?} ref {reference} fragment {i} alpha {}", colors[i][3]);
                    assert_eq!(ds.stencil(x, 0, 0), Some(reaches as u8), "stencil: {what}");
                    let z = if writes { depths[i] } else { 0.5 };
                    assert_eq!(ds.depth(x, 0, 0), Some(DepthFormat::D32F.quantize(z)), "depth: {what}");
                    let px = if writes { u32::from_le_bytes(colors[i]) } else { 0 };
                    assert_eq!(c.pixel(x, 0), Some(px), "colour: {what}");
                }
            }
        }
    }
    // Every function but Always discarded something somewhere.
    assert!(discarded > 1000, "{discarded}");
}
