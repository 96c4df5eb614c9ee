use super::loops::*;
use super::*;
use crate::texture::{lerp8, Level};
use alloc::vec;
use alloc::vec::Vec;

/// The clamped bilinear and nearest loops against the general wrapped
/// ones on levels of every small size (powers of two or not), points inside,
/// outside and on the edges, runs short (padded) and long.
#[test]
fn clamped_filters_are_the_wrapped_ones() {
    let mut next = crate::test_rng::xorshift(0xbb67_ae85_84ca_a73bu64);
    let s = Sampler {
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
        ..Sampler::default()
    };
    for (w, h) in [(1, 1), (1, 7), (3, 5), (8, 8), (12, 9), (33, 2)] {
        let l = Level {
            width: w,
            height: h,
            texels: (0..w * h).map(|_| (next() as u32).to_le_bytes()).collect(),
        };
        for n in [1usize, 5, 8, 13, 16, 40, 128] {
            let coord = |next: &mut dyn FnMut() -> u64| (next() % 5000) as f32 / 1000.0 - 2.0;
            let u: Vec<f32> = (0..n).map(|_| coord(&mut next)).collect();
            let v: Vec<f32> = (0..n).map(|_| coord(&mut next)).collect();
            let mut want = vec![0u32; n];
            bilinear_wrapped(&l, &u, &v, &s, &mut want);
            let mut sc = SpanScratch::<PIECE>::new();
            let m = padded(0, n, PIECE);
            let mut got = vec![0u32; m];
            bilinear_piece::<PIECE, true>(&l, &u, &v, &mut got, &mut sc.bil);
            assert_eq!(&got[..n], &want[..], "{w}x{h}, {n} points");
            nearest_wrapped(&l, &u, &v, &s, &mut want);
            let mut got = vec![0u32; n];
            nearest_piece::<true>(&l, &u, &v, &mut got);
            assert_eq!(got, want, "nearest, {w}x{h}, {n} points");
        }
    }
}

/// The repeating bilinear loop, and with AVX2 the whole sample in
/// registers, against the general wrapped one on power-of-two levels:
/// points far outside the texture both ways, on texel centres and
/// edges, runs of every length class (whole vectors and a part one).
#[test]
fn repeating_bilinear_is_the_wrapped_one() {
    let mut next = crate::test_rng::xorshift(0x3c6e_f372_fe94_f82bu64);
    let s = Sampler::default();
    for (w, h) in [(1, 1), (1, 8), (2, 4), (8, 8), (16, 2), (64, 32)] {
        let l = Level {
            width: w,
            height: h,
            texels: (0..w * h).map(|_| (next() as u32).to_le_bytes()).collect(),
        };
        for n in [1usize, 5, 8, 13, 16, 24, 40, 64, 100] {
            // 24 points all reading the level's last texel pair (the
            // last row's last two columns; the one column of a width
            // of 1), the pair loads' bound.
            let corner = |size: u32, last: f32| (size as f32 - last + 0.3) / size as f32;
            let coord = |next: &mut dyn FnMut() -> u64, size: u32| match next() % 3 {
                0 => (next() % 100_000) as f32 / 1000.0 - 50.0,
                // A texel centre or edge, give or take one ulp.
                1 => {
                    let c = ((next() % 64) as f32 - 16.0 + 0.5 * (next() % 2) as f32) / size as f32;
                    f32::from_bits((c.to_bits() as i64 + (next() % 3) as i64 - 1) as u32)
                }
                _ => (next() % 1000) as f32 / 1000.0,
            };
            let (u, v): (Vec<f32>, Vec<f32>) = if n == 24 {
                (vec![corner(w, 1.5); n], vec![corner(h, 0.5); n])
            } else {
                let u = (0..n).map(|_| coord(&mut next, w)).collect();
                (u, (0..n).map(|_| coord(&mut next, h)).collect())
            };
            let mut want = vec![0u32; n];
            bilinear_wrapped(&l, &u, &v, &s, &mut want);
            let mut sc = SpanScratch::<PIECE>::new();
            let mut got = vec![0u32; padded(0, n, PIECE)];
            bilinear_piece::<PIECE, false>(&l, &u, &v, &mut got, &mut sc.bil);
            assert_eq!(&got[..n], &want[..], "{w}x{h}, {n} points");
            {
                // The same samples in registers, four portable lanes,
                // eight and sixteen (each where the CPU has it), alone and blended with a
                // second level (here the level's texels shuffled, at
                // weights from 0 to 256) against `lerp8` of the two;
                // nothing is written past the points.
                use super::super::repeat;
                let turned: Vec<[u8; 4]> = (0..w * h).map(|i| l.texels[((i * 7) % (w * h)) as usize]).collect();
                let mut second = vec![0u32; n];
                let m = Level {
                    width: w,
                    height: h,
                    texels: turned,
                };
                bilinear_wrapped(&m, &u, &v, &s, &mut second);
                let weights: Vec<u32> = (0..n).map(|_| (next() % 257) as u32).collect();
                let blended: Vec<u32> = (0..n).map(|i| lerp8(want[i], second[i], weights[i])).collect();
                type Kernel = unsafe fn(
                    repeat::Level<'_>,
                    Option<(repeat::Level<'_>, repeat::Weights<'_>)>,
                    &[f32],
                    &[f32],
                    &mut [[u8; 4]],
                );
                #[allow(unused_mut)]
                let mut widths: Vec<(&str, bool, Kernel)> = vec![("4 lanes", true, repeat::bilinear4)];
                #[cfg(rasterops_sse2)]
                widths.push(("4 portable lanes", true, repeat::bilinear4_portable));
                #[cfg(rasterops_x86)]
                {
                    let avx2 = crate::cpu::avx2();
                    widths.extend([
                        ("8 lanes", avx2, repeat::bilinear8 as Kernel),
                        ("8 lanes, pair loads", avx2, repeat::bilinear8_as::<true>),
                        ("8 lanes, gathers", avx2, repeat::bilinear8_as::<false>),
                        ("16 lanes", crate::cpu::avx512(), repeat::bilinear16),
                    ]);
                }
                let (la, lb) = ((&l.texels[..], [w, h]), (&m.texels[..], [w, h]));
                for (lanes, has, kernel) in widths {
                    if !has {
                        continue;
                    }
                    let (mut one, mut two) = (vec![[7u8; 4]; n + 1], vec![[7u8; 4]; n + 1]);
                    // SAFETY: the CPU has the kernel's features (just
                    // detected); the sides are powers of two, each
                    // slice holds w × h texels, the weights n words.
                    unsafe {
                        kernel(la, None, &u, &v, &mut one[..n]);
                        kernel(la, Some((lb, repeat::Weights::Each(&weights))), &u, &v, &mut two[..n]);
                    }
                    let word = |p: &[u8; 4]| u32::from_le_bytes(*p);
                    assert_eq!(
                        one[..n].iter().map(word).collect::<Vec<_>>(),
                        want,
                        "{lanes}, {w}x{h}, {n} points"
                    );
                    assert_eq!(
                        two[..n].iter().map(word).collect::<Vec<_>>(),
                        blended,
                        "two levels, {lanes}, {w}x{h}, {n} points"
                    );
                    assert!(one[n] == [7; 4] && two[n] == [7; 4], "a point past the last written");
                }
            }
        }
    }
}

/// The LOD and plan in registers against `lod_piece` and `plan_piece`
/// lane by lane: derivatives of every magnitude (0, subnormal, huge,
/// infinite, of both signs), biases, LOD clamps (crossed ones too),
/// brilinear bands (NaN and 0.5 among them), both LOD modes, 1 to 8
/// points, chains of 1 to 10 levels.
/// A plan made ready for the kernel samples what the span sampler
/// gives at its λ, on random power-of-two chains at every λ class
/// (magnified, between levels, past the top), over runs of every
/// length up to a span's (the sixteen-lane split included), with
/// coordinates near the kernel's range bound on both sides, huge and
/// NaN: inside it, the same bits; outside, it declines and writes
/// nothing. Plans it cannot take (no `REPEAT`, sides not powers of
/// two, nearest filters) it declines at once.
#[test]
fn kernel_plans_sample_what_the_span_sampler_gives() {
    use crate::texture::Filter::*;
    let mut next = crate::test_rng::xorshift(0x9b05_688c_2b3e_6c1fu64);
    let (mut sampled, mut declined) = (0, 0);
    for case in 0..600 {
        let (w, h) = (1u32 << (next() % 7), 1u32 << (next() % 6));
        let texels = (0..w * h).map(|_| (next() as u32).to_le_bytes()).collect();
        let mut tex = Texture::from_texels(w, h, texels).unwrap();
        tex.generate_mipmaps(false);
        let filters = [
            (LinearMipmapLinear, Linear),
            (LinearMipmapNearest, Linear),
            (Linear, Linear),
        ];
        let (min_filter, mag_filter) = filters[case % 3];
        let s = Sampler {
            min_filter,
            mag_filter,
            ..Sampler::default()
        };
        let lambda = (next() % 1000) as f32 / 100.0 - 2.0;
        let plan = tex.fixed_plan(lambda, &s);
        let Some(k) = tex.kernel_plan(plan, &s) else {
            panic!("case {case}: declined a plan it takes");
        };
        let n = 1 + (next() % 128) as usize;
        // |c|·size·256 < 2e9 is the kernel's range: coordinates
        // either side of it now and then.
        let edge = 2.0e9 / (256.0 * w.max(h) as f32);
        let coord = |next: &mut dyn FnMut() -> u64| match next() % 40 {
            0 => edge * 0.999,
            1 => -edge * 1.001,
            2 => f32::NAN,
            3 => 1e30,
            _ => (next() % 20000) as f32 / 1000.0 - 10.0,
        };
        let outside = next().is_multiple_of(4);
        let u: Vec<f32> = (0..n)
            .map(|_| {
                if outside {
                    coord(&mut next)
                } else {
                    (next() % 9000) as f32 / 700.0 - 6.0
                }
            })
            .collect();
        let v: Vec<f32> = (0..n).map(|_| (next() % 9000) as f32 / 700.0 - 6.0).collect();
        let mut want = vec![[0u8; 4]; n];
        tex.sample_lod_span_rgba8(&u, &v, lambda, &s, &mut want);
        let mut got = vec![[7u8; 4]; n];
        let in_range = |c: f32| c.abs() * w as f32 * 256.0 < 2.0e9;
        if k.sample(&u, &v, &mut got, false) {
            assert!(u.iter().all(|&c| in_range(c)), "case {case}: sampled out of range");
            assert_eq!(got, want, "case {case}: {w}x{h}, λ {lambda}, {n} points, {s:?}");
            sampled += 1;
        } else {
            assert!(!u.iter().all(|&c| in_range(c)), "case {case}: declined in range");
            assert!(got.iter().all(|&p| p == [7; 4]), "case {case}: wrote while declining");
            declined += 1;
        }
    }
    {
        assert!(sampled > 300 && declined > 20, "{sampled} sampled, {declined} declined");
    }
    // Plans the kernel does not take.
    let mut tex = Texture::from_texels(6, 4, vec![[9; 4]; 24]).unwrap();
    tex.generate_mipmaps(false);
    let s = Sampler::default();
    assert!(
        tex.kernel_plan(tex.fixed_plan(0.5, &s), &s).is_none(),
        "sides not powers of two"
    );
    let mut tex = Texture::from_texels(8, 8, vec![[9; 4]; 64]).unwrap();
    tex.generate_mipmaps(false);
    let clamp = Sampler {
        wrap_t: Wrap::ClampToEdge,
        ..s
    };
    assert!(
        tex.kernel_plan(tex.fixed_plan(0.5, &clamp), &clamp).is_none(),
        "clamped"
    );
    let near = Sampler::with_filter(NearestMipmapLinear);
    assert!(tex.kernel_plan(tex.fixed_plan(0.5, &near), &near).is_none(), "nearest");
}

/// `LinePlan::sample` against the span sampler at each point's own λ
/// (the model's value, biased and clamped), and `LinePlan::sample_one`
/// against it at the first point's: the same bits, whether the
/// points read one pair of levels or cross several (lines steep enough
/// to cross levels within a span, both lines winning somewhere, biases
/// and clamps, magnified and past the top), declining out of range
/// and with arrays too short, and declining samplers it cannot take.
#[test]
fn line_plans_sample_what_the_span_sampler_gives() {
    let mut next = crate::test_rng::xorshift(0x51ed_270b_9c3a_11e5u64);
    let (mut sampled, mut crossed, mut declined) = (0, 0, 0);
    let unit = |n: u64| (n % 100_000) as f32 / 100_000.0;
    for case in 0..600 {
        let (w, h) = (1u32 << (next() % 7), 1u32 << (next() % 6));
        let texels = (0..w * h).map(|_| (next() as u32).to_le_bytes()).collect();
        let mut tex = Texture::from_texels(w, h, texels).unwrap();
        tex.generate_mipmaps(false);
        let mut s = Sampler {
            lod_bias: [0.0, 0.0, 0.75, -1.5][case % 4],
            ..Sampler::default()
        };
        if case % 5 == 3 {
            (s.min_lod, s.max_lod) = (0.5, 2.25);
        }
        let Some(lp) = tex.line_plan(&s) else {
            panic!("case {case}: declined a sampler it takes");
        };
        let n = 1 + (next() % 128) as usize;
        let top = (tex.levels.len() - 1) as f32;
        let line = |next: &mut dyn FnMut() -> u64| {
            let steep = [0.0, 0.002, 0.02, 0.2][(next() % 4) as usize];
            [-1.5 + (top + 3.0) * unit(next()), steep * (2.0 * unit(next()) - 1.0)]
        };
        let x = line(&mut next);
        let y = if next().is_multiple_of(3) {
            [f32::NEG_INFINITY, 0.0]
        } else {
            line(&mut next)
        };
        // Past the kernel's range along u (|u|·w·256 < 2e9).
        let edge = 2.0e9 / (256.0 * w as f32);
        let outside = next().is_multiple_of(8);
        let u: Vec<f32> = (0..n)
            .map(|i| {
                if outside && i == n / 2 {
                    edge * 1.001
                } else {
                    (next() % 9000) as f32 / 700.0 - 6.0
                }
            })
            .collect();
        let v: Vec<f32> = (0..n).map(|_| (next() % 9000) as f32 / 700.0 - 6.0).collect();
        let lambda: Vec<f32> = (0..n)
            .map(|i| {
                let i = i as f32;
                s.clamp_lod((x[0] + i * x[1]).max(y[0] + i * y[1]) + s.lod_bias)
            })
            .collect();
        // One λ for all the points: the span sampler at that λ.
        let mut want = vec![[0u8; 4]; n];
        let mut got = vec![[7u8; 4]; n];
        tex.sample_lod_span_rgba8(&u, &v, lambda[0], &s, &mut want);
        if lp.sample_one(x[0].max(y[0]), &u, &v, &mut got, false) {
            assert!(!outside, "case {case}: sampled one λ out of range");
            assert_eq!(
                got, want,
                "case {case}: {w}x{h}, one λ {}, {n} points, {s:?}",
                lambda[0]
            );
        } else {
            assert!(outside, "case {case}: declined one λ in range");
            assert!(got.iter().all(|&p| p == [7; 4]), "case {case}: wrote while declining");
        }
        tex.sample_lambda_span_rgba8(&u, &v, &lambda, &s, &mut want);
        let mut got = vec![[7u8; 4]; n];
        let (mut levels, mut weights) = ([0u32; PIECE], [0u32; PIECE]);
        let short = next().is_multiple_of(10);
        let m = if short { n.div_ceil(8) * 8 - 1 } else { PIECE };
        if lp.sample(&u, &v, [x, y], &mut got, false, [&mut levels[..m], &mut weights[..m]]) {
            assert!(!outside && !short, "case {case}: sampled out of range or short");
            assert_eq!(got, want, "case {case}: {w}x{h}, lines {x:?} {y:?}, {n} points, {s:?}");
            sampled += 1;
            let floor = |l: f32| l.max(0.0).min(top) as u32;
            crossed += usize::from(lambda.iter().any(|&l| floor(l) != floor(lambda[0])));
        } else {
            assert!(outside || short, "case {case}: declined in range");
            assert!(got.iter().all(|&p| p == [7; 4]), "case {case}: wrote while declining");
            declined += 1;
        }
    }
    {
        assert!(
            sampled > 300 && crossed > 50 && declined > 50,
            "{sampled} sampled, {crossed} crossing levels, {declined} declined"
        );
    }
    let mut tex = Texture::from_texels(8, 8, vec![[9; 4]; 64]).unwrap();
    tex.generate_mipmaps(false);
    let d = Sampler::default();
    for s in [
        Sampler {
            wrap_t: Wrap::ClampToEdge,
            ..d
        },
        Sampler::with_filter(Filter::LinearMipmapNearest),
        Sampler {
            lod_mode: crate::texture::LodMode::Brilinear,
            ..d
        },
        Sampler {
            max_anisotropy: 2.0,
            ..d
        },
    ] {
        assert!(tex.line_plan(&s).is_none(), "{s:?}");
    }
    let mut odd = Texture::from_texels(6, 4, vec![[9; 4]; 24]).unwrap();
    odd.generate_mipmaps(false);
    assert!(odd.line_plan(&d).is_none(), "sides not powers of two");
}

/// The multiply in `mean_rounded` is `(2t + c) / 2c` for every sum and
/// count the anisotropic mean can give.
#[test]
fn mean_rounded_is_the_rounded_division() {
    for c in 1..=16u32 {
        for t in 0..=255 * c {
            assert_eq!(u32::from(super::mean_rounded(t, c)), (2 * t + c) / (2 * c), "{t} / {c}");
        }
    }
    assert_eq!(super::mean_rounded(0, 0), 0);
}
