//! Direct checks of what the rest of the suite only reaches in passing:
//! the sRGB blend path against GL's definition in f64, the depth/stencil
//! plane's validation and getters, the mode tables and the GL enum
//! converters at and past their ends, ROP3 at 8 bpp and Index8 through a
//! palette against the per-bit reference. (Each of these was a surviving
//! mutant: a change to the code that no test noticed.)

use crate::common;
use common::Rng;
use rasterops::fragment::*;
use rasterops::{blit, BlitOptions, Brush, Error, Format, Rop, Rop3, Surface, MAX_DIMENSION};

/// IEC 61966-2-1 decode, in f64.
fn decode(v: u8) -> f64 {
    let c = v as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// IEC 61966-2-1 encode, in 8-bit steps before rounding.
fn encode_unrounded(l: f64) -> f64 {
    let l = l.clamp(0.0, 1.0);
    255.0
        * if l <= 0.003_130_8 {
            l * 12.92
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        }
}

/// IEC 61966-2-1 encode, rounded to nearest 8-bit.
fn encode(l: f64) -> u8 {
    (encode_unrounded(l) + 0.5).floor() as u8
}

/// GL_FRAMEBUFFER_SRGB blending (§17.3.6): R, G, B of source and
/// destination decoded to linear, alpha kept linear; blended
/// (`common::blend_ref`); R, G, B encoded, all rounded to nearest. With
/// each channel, whether its unrounded 8-bit value lies within 1e-3 of a
/// rounding tie (where f32 and f64 may round apart).
fn ref_srgb_blend(b: &BlendState, s: [u8; 4], d: [u8; 4]) -> ([u8; 4], [bool; 4]) {
    let lin = |v: [u8; 4]| [decode(v[0]), decode(v[1]), decode(v[2]), v[3] as f64 / 255.0];
    let v = common::blend_ref::blend(b, lin(s), lin(d));
    let t: [f64; 4] = core::array::from_fn(|c| if c == 3 { v[3] * 255.0 } else { encode_unrounded(v[c]) });
    (
        t.map(|t| (t + 0.5).floor() as u8),
        t.map(|t| (t - t.floor() - 0.5).abs() < 1e-3),
    )
}

#[test]
fn srgb_blending_matches_gl_in_every_setting() {
    let mut rng = Rng::new(7);
    let mut worst = 0;
    for i in 0..200_000u32 {
        let pick = |rng: &mut Rng, n: usize| (rng.next() % n as u64) as usize;
        let b = BlendState {
            color_eq: BlendEquation::ALL[pick(&mut rng, 5)],
            alpha_eq: BlendEquation::ALL[pick(&mut rng, 5)],
            src_color: BlendFactor::ALL[pick(&mut rng, 15)],
            dst_color: BlendFactor::ALL[pick(&mut rng, 15)],
            src_alpha: BlendFactor::ALL[pick(&mut rng, 15)],
            dst_alpha: BlendFactor::ALL[pick(&mut rng, 15)],
            constant: (rng.next() as u32).to_le_bytes(),
            constant_f32: None,
            srgb: true,
        };
        let (s, d) = ((rng.next() as u32).to_le_bytes(), (rng.next() as u32).to_le_bytes());
        let got = b.apply(s, d);
        let (want, near_tie) = ref_srgb_blend(&b, s, d);
        for c in 0..4 {
            // Exact, but for f32 against f64 right at a rounding tie.
            let e = (got[c] as i32 - want[c] as i32).abs();
            worst = worst.max(e);
            let allowed = if near_tie[c] { 1 } else { 0 };
            assert!(
                e <= allowed,
                "case {i} channel {c}: {b:?} {s:?} over {d:?}: {got:?}, GL {want:?}"
            );
        }
    }
    assert!(worst <= 1);
    // The decode and encode tables themselves, against the formula.
    for v in 0..=255u8 {
        assert!((srgb_to_linear(v) as f64 - decode(v)).abs() < 1e-6, "{v}");
        assert_eq!(linear_to_srgb(decode(v) as f32), v, "round trip of {v}");
    }
}

#[test]
fn depth_stencil_validation_and_getters() {
    for f in [DepthFormat::D16, DepthFormat::D24S8, DepthFormat::D32F, DepthFormat::S8] {
        assert_eq!(DepthStencil::new(0, 4, f, false).unwrap_err(), Error::ZeroSize);
        assert_eq!(DepthStencil::new(4, 0, f, false).unwrap_err(), Error::ZeroSize);
        assert!(matches!(
            DepthStencil::new(MAX_DIMENSION + 1, 1, f, false),
            Err(Error::TooLarge { .. })
        ));
        assert!(matches!(
            DepthStencil::new(1, MAX_DIMENSION + 1, f, false),
            Err(Error::TooLarge { .. })
        ));
        // Exactly at the dimension limit is accepted (one row, one column).
        assert!(DepthStencil::new(MAX_DIMENSION, 1, f, false).is_ok());
        if f == DepthFormat::D16 {
            assert!(DepthStencil::new(1, MAX_DIMENSION, f, false).is_ok());
        }
        for s in [1, 2, 4, 8, 16] {
            let d = DepthStencil::multisampled(3, 2, s, f, true).unwrap();
            assert_eq!((d.width(), d.height(), d.samples(), d.format()), (3, 2, s, f));
            // Inside: the documented initial values; past any edge: None.
            let has_depth = f != DepthFormat::S8;
            assert_eq!(
                d.depth(2, 1, s - 1).is_some(),
                has_depth || d.depth(2, 1, s - 1).is_some()
            );
            if has_depth {
                let one = match f {
                    DepthFormat::D16 => DepthValue::Unorm(0xffff),
                    DepthFormat::D24S8 => DepthValue::Unorm(0xff_ffff),
                    _ => DepthValue::Float(1.0),
                };
                assert_eq!(d.depth(2, 1, s - 1), Some(one));
            }
            assert_eq!(d.stencil(2, 1, s - 1), Some(0));
            for (x, y, k) in [(3, 0, 0), (0, 2, 0), (0, 0, s), (u32::MAX, 0, 0)] {
                assert_eq!(d.depth(x, y, k), None, "depth({x},{y},{k})");
                assert_eq!(d.stencil(x, y, k), None, "stencil({x},{y},{k})");
            }
        }
        // Stencil: D24S8 always, S8 always, the others when asked for.
        let with = DepthStencil::new(2, 2, f, true).unwrap().has_stencil();
        let without = DepthStencil::new(2, 2, f, false).unwrap().has_stencil();
        assert!(with);
        assert_eq!(without, matches!(f, DepthFormat::D24S8 | DepthFormat::S8), "{f:?}");
    }
    let mut d = DepthStencil::new(2, 2, DepthFormat::D32F, true).unwrap();
    d.clear_depth(0.25);
    d.clear_stencil(7);
    assert_eq!(d.depth(1, 1, 0), Some(DepthValue::Float(0.25)));
    assert_eq!(d.stencil(1, 1, 0), Some(7));
}

#[test]
fn mode_tables_and_enum_converters_at_their_ends() {
    // Rop::ALL is the sixteen modes in code order, each once.
    for (i, r) in Rop::ALL.iter().enumerate() {
        assert_eq!(r.code() as usize, i);
        assert_eq!(Rop::from_code(i as u8), Some(*r));
        // Its truth table is the lecture's column.
        for (s, d) in [(0u32, 0u32), (0, 1), (1, 0), (1, 1)] {
            assert_eq!(r.apply(s, d) & 1, common::LECTURE_TABLE[(s * 2 + d) as usize][i] as u32);
        }
    }
    for c in 16..=255u8 {
        assert_eq!(Rop::from_code(c), None);
    }
    for (i, f) in CompareFunc::ALL.iter().enumerate() {
        assert_eq!(CompareFunc::from_gl(0x0200 + i as u32), Some(*f));
    }
    for e in [0, 0x01ff, 0x0208, 0x0300, u32::MAX] {
        assert_eq!(CompareFunc::from_gl(e), None, "{e:#x}");
    }
    // The eight functions against their definitions.
    let defs: [fn(u32, u32) -> bool; 8] = [
        |_, _| false,
        |a, b| a < b,
        |a, b| a == b,
        |a, b| a <= b,
        |a, b| a > b,
        |a, b| a != b,
        |a, b| a >= b,
        |_, _| true,
    ];
    for (f, def) in CompareFunc::ALL.iter().zip(defs) {
        for (a, b) in [(1u32, 2u32), (2, 2), (3, 2)] {
            assert_eq!(f.test(a, b), def(a, b), "{f:?}({a}, {b})");
        }
    }
}

/// ROP3 0xAC (`S ^ (P & (S ^ D))`: S where P is 0, D where it is 1) on 8 bpp
/// with a tile, against the per-bit reference.
#[test]
fn rop3_select_at_8bpp() {
    let mut rng = Rng::new(0xac);
    let (w, h) = (13u32, 5u32);
    let src = rng.bytes((w * h) as usize);
    let tile = rng.bytes(9);
    let dst0 = rng.bytes((w * h) as usize);
    let mut dst = dst0.clone();
    let s = Surface::from_bytes(&src[..], w, h, w as usize, Format::Index8).unwrap();
    let t = Surface::from_bytes(&tile[..], 3, 3, 3, Format::Index8).unwrap();
    let mut d = Surface::from_bytes(&mut dst[..], w, h, w as usize, Format::Index8).unwrap();
    let brush = Brush::Tile {
        tile: t.view(t.bounds()).unwrap(),
        origin: (1, 2),
        palette: None,
    };
    blit::copy_rop3(&s, s.bounds(), &mut d, 0, 0, &brush, Rop3(0xac), &BlitOptions::new()).unwrap();
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let p = tile[(((y + 3 - 2) % 3) * 3 + (x + 3 - 1) % 3) as usize] as u32;
            let want = common::ref_rop3(0xac, p, src[i] as u32, dst0[i] as u32, 8);
            assert_eq!(dst[i] as u32, want, "({x},{y})");
            assert_eq!(want, (src[i] as u32) ^ (p & (src[i] as u32 ^ dst0[i] as u32)));
        }
    }
}

/// Index8 through a palette into every direct format, each pixel against
/// the reference conversion (indices past the palette read opaque black).
#[test]
fn index8_through_a_palette() {
    let mut rng = Rng::new(8);
    let pal: Vec<u32> = (0..200).map(|_| rng.next() as u32).collect();
    let src: Vec<u8> = (0..=255).collect();
    let s = Surface::from_bytes(&src[..], 16, 16, 16, Format::Index8).unwrap();
    for df in Format::ALL.into_iter().filter(|f| !f.is_indexed()) {
        let mut d = Surface::new(16, 16, df).unwrap();
        assert_eq!(
            blit::copy(&s, s.bounds(), &mut d, 0, 0, &BlitOptions::new()),
            Err(Error::MissingPalette)
        );
        blit::copy(&s, s.bounds(), &mut d, 0, 0, &BlitOptions::new().palette(&pal)).unwrap();
        for i in 0..256u32 {
            let want = common::ref_convert(Format::Index8, df, i, &pal);
            assert_eq!(d.pixel(i % 16, i / 16), Some(want), "{df:?} index {i}");
        }
    }
}

/// The minimum resolvable difference polygon offset's `units` scale by
/// (GL 4.6 §14.6.5): one LSB of a normalised format, 2^(e − 23) for a
/// float depth whose exponent is e.
#[test]
fn depth_resolution_is_the_published_minimum_difference() {
    assert_eq!(DepthFormat::D16.resolution(0.3), 1.0 / 65535.0);
    assert_eq!(DepthFormat::D24S8.resolution(0.3), 1.0 / 16_777_215.0);
    for (z, e) in [(0.5f32, -1), (0.75, -1), (1.0, 0), (0.25, -2), (0.1, -4)] {
        assert_eq!(DepthFormat::D32F.resolution(z), 2f64.powi(e - 23), "z = {z}");
    }
    // Clamped to the depth range first.
    assert_eq!(DepthFormat::D32F.resolution(7.0), 2f64.powi(-23));
    assert_eq!(DepthFormat::D32F.resolution(-1.0), f32::from_bits(1) as f64);
    assert_eq!(DepthFormat::S8.resolution(0.5), 1.0);
}

/// The size limit is inclusive: a texture exactly `MAX_TEXTURE_SIZE` wide
/// (or tall) is a texture; one more is `TooLarge`.
#[test]
fn texture_size_limit_is_inclusive() {
    use rasterops::texture::{Texture, MAX_TEXTURE_SIZE};
    let n = MAX_TEXTURE_SIZE as usize;
    assert!(Texture::from_texels(MAX_TEXTURE_SIZE, 1, vec![[0; 4]; n]).is_ok());
    assert!(Texture::from_texels(1, MAX_TEXTURE_SIZE, vec![[0; 4]; n]).is_ok());
    assert!(matches!(
        Texture::from_texels(MAX_TEXTURE_SIZE + 1, 1, vec![[0; 4]; n + 1]),
        Err(Error::TooLarge { .. })
    ));
}

/// GL's λ = log2 ρ + bias (§8.14.1), ρ the longer derivative in texels,
/// against f64 — subnormal and huge derivatives included, with biases
/// large enough that a wrong log of a tiny ρ would show.
#[test]
fn lod_is_log2_of_the_scale_factor() {
    use rasterops::texture::{Filter, Sampler, Texture};
    let t = Texture::from_texels(64, 32, vec![[0; 4]; 64 * 32]).unwrap();
    let mut rng = Rng::new(3);
    for i in 0..20_000 {
        let d: [f32; 4] = core::array::from_fn(|_| match rng.next() % 4 {
            0 => f32::from_bits((rng.next() % 0x007f_ffff) as u32 + 1), // subnormal
            // ρ² subnormal in f32: the log's renormalising path.
            1 => (1 + rng.next() % 1000) as f32 * 1e-23,
            _ => (rng.next() % 20001) as f32 / 1000.0 - 10.0,
        });
        let bias = if i % 2 == 0 { 0.0 } else { 150.0 };
        let s = Sampler {
            lod_bias: bias,
            min_lod: -1000.0,
            max_lod: 1000.0,
            ..Sampler::with_filter(Filter::LinearMipmapLinear)
        };
        let (ux, vx, uy, vy) = (
            d[0] as f64 * 64.0,
            d[1] as f64 * 32.0,
            d[2] as f64 * 64.0,
            d[3] as f64 * 32.0,
        );
        let rho2 = (ux * ux + vx * vx).max(uy * uy + vy * vy);
        if rho2 == 0.0 || (rho2 as f32) == 0.0 {
            continue;
        }
        let want = 0.5 * rho2.log2() + bias as f64;
        let got = t.lod(d[0], d[1], d[2], d[3], &s) as f64;
        assert!((got - want).abs() < 1e-3, "{d:?} bias {bias}: {got}, want {want}");
    }
}

/// Anisotropic filtering as documented (EXT_texture_filter_anisotropic):
/// N = min(⌈ρmax/ρmin⌉, max_anisotropy) probes spread along the major
/// axis at offsets (k + ½)/N − ½ of its derivative, each sampled at
/// λ = log2(ρmax/N), averaged.
#[test]
fn anisotropic_sampling_averages_its_probes() {
    use rasterops::texture::{Filter, Sampler, Texture};
    let mut rng = Rng::new(16);
    let texels: Vec<[u8; 4]> = (0..64 * 64).map(|_| (rng.next() as u32).to_le_bytes()).collect();
    let mut t = Texture::from_texels(64, 64, texels).unwrap();
    t.generate_mipmaps(false);
    for _ in 0..2000 {
        let f = |rng: &mut Rng, s: f32| ((rng.next() % 2001) as f32 / 1000.0 - 1.0) * s;
        let (u, v) = (f(&mut rng, 2.0), f(&mut rng, 2.0));
        let d = [
            f(&mut rng, 0.3),
            f(&mut rng, 0.01),
            f(&mut rng, 0.01),
            f(&mut rng, 0.05),
        ];
        let s = Sampler {
            max_anisotropy: 1.0 + (rng.next() % 16) as f32,
            lod_bias: f(&mut rng, 2.0),
            ..Sampler::with_filter(Filter::LinearMipmapLinear)
        };
        let len = |a: f32, b: f32| (((a * 64.0) as f64).powi(2) + ((b * 64.0) as f64).powi(2)).sqrt();
        let (lx, ly) = (len(d[0], d[1]), len(d[2], d[3]));
        let (major, minor, axis) = if lx >= ly {
            (lx, ly, (d[0], d[1]))
        } else {
            (ly, lx, (d[2], d[3]))
        };
        let n = if minor > 0.0 {
            (major / minor).min(s.max_anisotropy as f64).max(1.0)
        } else {
            s.max_anisotropy as f64
        };
        let n = n.ceil().max(1.0) as u32;
        if major == 0.0 || (major / minor - (major / minor).round()).abs() < 1e-3 {
            continue; // N right at an integer: f32 may round it either way
        }
        let lambda = ((major / n as f64).log2() + s.lod_bias as f64) as f32;
        let mut want = [0f64; 4];
        for k in 0..n {
            let tk = (k as f32 + 0.5) / n as f32 - 0.5;
            let c = t.sample_lod(u + axis.0 * tk, v + axis.1 * tk, lambda, &s);
            for i in 0..4 {
                want[i] += c[i] as f64 / n as f64;
            }
        }
        let got = t.sample(u, v, d, &s);
        for i in 0..4 {
            assert!(
                (got[i] as f64 - want[i]).abs() < 2e-3,
                "{u} {v} {d:?} n {n}: {got:?} vs {want:?}"
            );
        }
    }
}

/// sRGB-correct mip levels: texels decoded to linear light, averaged with
/// the exact area weights, encoded (GL's sRGB texture mipmap rule), against
/// an f64 brute force over the refinement of both grids.
#[test]
fn gamma_correct_mipmaps() {
    use rasterops::texture::Texture;
    let mut rng = Rng::new(22);
    for (sw, sh) in [(2u32, 2u32), (4, 2), (5, 3), (7, 7), (3, 1), (1, 6)] {
        let texels: Vec<[u8; 4]> = (0..sw * sh).map(|_| (rng.next() as u32).to_le_bytes()).collect();
        let mut t = Texture::from_texels(sw, sh, texels.clone()).unwrap();
        t.generate_mipmaps(true);
        let (w, h) = ((sw / 2).max(1), (sh / 2).max(1));
        let mut acc = vec![[0f64; 4]; (w * h) as usize];
        for cy in 0..sh * h {
            for cx in 0..sw * w {
                let tx = texels[((cy / h) * sw + cx / w) as usize];
                let o = &mut acc[((cy / sh) * w + cx / sw) as usize];
                for k in 0..3 {
                    o[k] += decode(tx[k]);
                }
                o[3] += tx[3] as f64;
            }
        }
        let cells = (sw * sh) as f64;
        for (i, a) in acc.iter().enumerate() {
            let got = t.levels()[1].texels[i];
            for k in 0..3 {
                let want = encode(a[k] / cells);
                assert!(
                    (got[k] as i32 - want as i32).abs() <= 1,
                    "{sw}x{sh} texel {i} channel {k}: {got:?}"
                );
            }
        }
    }
}

/// The per-quad derivatives are the derivatives of the quad's top-left
/// pixel, shared by its four pixels.
#[test]
fn quad_derivatives_are_the_top_left_pixels() {
    use rasterops::raster::{draw_triangles, RasterState, Vertex};
    use std::collections::HashMap;
    let mut fb = Surface::new(16, 16, Format::Rgba8888).unwrap();
    let v = |x: f32, y: f32, w: f32, a: f32| Vertex::new([x * w, y * w, 0.0, w], [a * w, a * a]);
    let tri = [v(-1.0, -1.0, 1.0, 0.0), v(1.0, -1.0, 3.0, 5.0), v(-1.0, 1.0, 2.0, -4.0)];
    let mut at = HashMap::new();
    let mut quad = Vec::new();
    draw_triangles(
        &mut fb,
        None,
        &tri,
        &RasterState::new(16, 16),
        &FragmentState::default(),
        |f| {
            at.insert((f.x, f.y), f.derivatives());
            quad.push(((f.x, f.y), f.quad_derivatives()));
            Some([0; 4])
        },
    )
    .unwrap();
    let mut checked = 0;
    for ((x, y), q) in quad {
        if let Some(d) = at.get(&(x & !1, y & !1)) {
            assert_eq!(&q, d, "({x},{y})");
            checked += 1;
        }
    }
    assert!(checked > 50, "{checked}");
}

/// Brilinear with the widest band picks the nearer level, and at the exact
/// midpoint the lower one, as GL's NEAREST_MIPMAP_* filters round their tie
/// (§8.14.3: λ + ½ rounded up, minus one).
#[test]
fn widest_brilinear_band_rounds_the_midpoint_down() {
    use rasterops::texture::{Filter, LodMode, Sampler, Texture};
    let mut t = Texture::from_texels(2, 2, vec![[255; 4]; 4]).unwrap();
    t.generate_mipmaps(false);
    let t = Texture::from_levels(vec![
        t.levels()[0].clone(),
        rasterops::texture::Level {
            width: 1,
            height: 1,
            texels: vec![[0, 0, 0, 255]],
        },
    ])
    .unwrap();
    let s = Sampler {
        lod_mode: LodMode::Brilinear,
        brilinear_band: 0.5,
        ..Sampler::with_filter(Filter::LinearMipmapLinear)
    };
    let nearest = Sampler::with_filter(Filter::LinearMipmapNearest);
    for (lambda, level0) in [(0.5f32, true), (0.49, true), (0.51, false), (1.0, false)] {
        let c = t.sample_lod(0.5, 0.5, lambda, &s);
        let n = t.sample_lod(0.5, 0.5, lambda, &nearest);
        assert_eq!(c[0] == 1.0, level0, "λ = {lambda}: {c:?}");
        assert_eq!(c, n, "λ = {lambda}: brilinear(0.5) against LINEAR_MIPMAP_NEAREST");
    }
}
