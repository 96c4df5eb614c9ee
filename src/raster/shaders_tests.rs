//! The automatic mode's LOD models and shared λ, tested inside the crate.

use super::*;
use crate::texture::{Level, Wrap};
use alloc::vec;

/// A square chain of `size`: random texels within `contrast` of grey
/// (a third of the levels one colour) per level where `custom`, the
/// levels unrelated to each other; else level 0 so and the rest its
/// averages.
fn random_chain(next: &mut impl FnMut() -> u64, size: u32, contrast: u64, custom: bool) -> Texture {
    let mut level = |w: u32| {
        let flat = next().is_multiple_of(3);
        let base = 128 - contrast / 2;
        let c = |n: u64| (base + if contrast == 0 { 0 } else { n % (contrast + 1) }) as u8;
        let one = [c(next()), c(next()), c(next()), 255];
        let texels = (0..w * w)
            .map(|_| {
                if flat {
                    one
                } else {
                    [c(next()), c(next()), c(next()), 255]
                }
            })
            .collect();
        Level {
            width: w,
            height: w,
            texels,
        }
    };
    if custom {
        let levels = (0..=size.trailing_zeros()).map(|k| level(size >> k)).collect();
        Texture::from_levels(levels).unwrap()
    } else {
        let mut t = Texture::from_levels(vec![level(size)]).unwrap();
        t.generate_mipmaps(false);
        t
    }
}

/// `model_use` against the bounds it stands for, D from `level_step`
/// itself over the interval 0.005 wider each way (the pixels' f32
/// LODs): whatever it chooses fits the budget (one λ:
/// D·((hi − lo + 0.01)/2 + 2/256) + 2; the model at each pixel:
/// D·(error + 0.005 + 2/256) + 2), and just inside each bound it is
/// chosen, by the quick test where D is the largest difference that
/// takes, else by the levels' own. On
/// random chains (D differs from level to level), clamped wraps (D
/// the channel range), biases, models of many errors and widths at
/// every λ.
#[test]
fn lod_models_are_taken_just_inside_their_bounds_and_not_outside() {
    let mut next = crate::test_rng::xorshift(0x5eed_1a3b_d00d_0002);
    let unit = |n: u64| (n % 10_000) as f32 / 10_000.0;
    let (mut one, mut quick, mut full) = (0, 0, 0);
    for case in 0..300 {
        let size = 1 << (1 + next() % 7);
        let contrast = [20, 80, 255][(next() % 3) as usize];
        let tex = random_chain(&mut next, size, contrast, case % 2 == 0);
        let exact = Sampler {
            lod_bias: [0.0, 0.5, -1.25][(next() % 3) as usize],
            wrap_s: if case % 5 == 1 { Wrap::ClampToEdge } else { Wrap::Repeat },
            ..Sampler::default()
        };
        let top = size.trailing_zeros() as f32;
        for _ in 0..20 {
            let error = 0.2 * unit(next()).powi(2) + 1e-4;
            let line = crate::raster::LodLine {
                x: [
                    -1.0 + (top + 2.0) * unit(next()),
                    0.1 * (unit(next()) - 0.5) * unit(next()),
                ],
                y: [f32::NEG_INFINITY, 0.0],
                error,
            };
            let n = 1 + (next() % 16) as usize;
            let [lo, hi] = line.bounds(n);
            let (l0, l1) = (
                exact.clamp_lod(lo + exact.lod_bias),
                exact.clamp_lod(hi + exact.lod_bias),
            );
            let d = level_step(&tex, &exact, l0 - 0.005, l1 + 0.005);
            let b_each = d * (error + 0.005 + 2.0 / 256.0) + 2.0;
            let b_one = d * ((hi - lo + 0.01) / 2.0 + 2.0 / 256.0) + 2.0;
            let sh = |budget: f32| SharedLod::new(&tex, exact, budget);
            let at = |budget: f32| model_use(&tex, &sh(budget), &line, [lo, hi], [l0, l1]);
            let sound = |budget: f32| match at(budget) {
                Some(ModelUse::One(_)) => budget >= b_one,
                Some(ModelUse::Each) => budget >= b_each,
                None => true,
            };
            let edges = [b_each, b_one];
            for b in edges.iter().flat_map(|&b| [b - 0.01, b + 0.01]).filter(|&b| b > 0.0) {
                assert!(sound(b), "case {case}: {line:?} at {b}: {:?} (D {d}, {edges:?})", at(b));
            }
            // The largest difference the quick tests take here.
            let below = sh(8.0).below;
            let low = (l1 + 0.005).max(0.0) < below;
            let d_tier = if low {
                level_step(&tex, &exact, 0.0, below - 1.0)
            } else {
                level_step(&tex, &exact, 0.0, top)
            };
            // (Magnified pieces take the magnified path first.)
            if l1 < 0.0 {
                continue;
            }
            if d != d_tier {
                // The quick tests take a larger D than the levels': the
                // model at each pixel falls back on the levels' own.
                if b_each < b_one {
                    assert!(
                        at(b_each + 0.01).is_some(),
                        "case {case}: {line:?} refused at {}",
                        b_each + 0.01
                    );
                    full += 1;
                }
                continue;
            }
            // Just inside: chosen (or the cheaper one λ is).
            if b_one <= b_each {
                assert!(matches!(at(b_one + 0.01), Some(ModelUse::One(_))), "case {case}");
                one += 1;
            } else {
                assert!(
                    at(b_each + 0.01).is_some(),
                    "case {case}: {line:?} refused at {}",
                    b_each + 0.01
                );
                quick += 1;
            }
        }
    }
    // Every test decides some.
    assert!(
        one > 100 && quick > 100 && full > 30,
        "{one} one λ, {quick} the model by the quick test, {full} by the levels'"
    );
}

/// The quick refusal in `shared_lambda` refuses only what the full
/// test refuses, on random chains (averaged and custom, some with flat
/// levels), wraps, LOD biases and clamps, budgets 6–255 and intervals
/// of λ from exact points to two levels wide, straddling levels, the
/// flat tail and the top.
#[test]
fn quick_refusal_of_a_shared_lambda_refuses_only_what_its_bounds_refuse() {
    let mut next = crate::test_rng::xorshift(0x5eed_1a3b_d00d_0001);
    let (mut refused, mut passed) = (0, 0);
    for case in 0..400 {
        let unit = |n: u64| (n % 10_000) as f32 / 10_000.0;
        let size = 1 << (next() % 8);
        let contrast = [0, 3, 20, 80, 255, 255][(next() % 6) as usize];
        let tex = random_chain(&mut next, size, contrast, case % 3 == 0);
        let mut exact = Sampler::default();
        if case % 5 == 1 {
            exact.wrap_t = Wrap::ClampToEdge;
        }
        exact.lod_bias = [0.0, 0.0, 0.5, -1.25][(next() % 4) as usize];
        if case % 7 == 2 {
            exact.min_lod = 0.75;
            exact.max_lod = 2.5;
        }
        // Mostly tight budgets, where refusals happen.
        let budget = 6.0 + 249.0 * unit(next()).powi(4);
        let sh = SharedLod::new(&tex, exact, budget);
        for k in 0..200u32 {
            let lambda = -1.0 + (size.trailing_zeros() as f32 + 2.0) * unit(next());
            let mut lo = (2.0f32).powf(2.0 * lambda);
            let mut hi = lo * (2.0f32).powf(4.0 * unit(next()));
            if k.is_multiple_of(4) {
                // Ending within 0.02 of the flat tail or the top.
                let end = sh.far + 0.01 + 0.04 * (unit(next()) - 0.5) - exact.lod_bias;
                hi = (2.0f32).powf(2.0 * end);
                lo = hi / (2.0f32).powf(4.0 * unit(next()));
            }
            let (l0, l1) = (tex.lod_for_rho2(lo, &exact), tex.lod_for_rho2(hi, &exact));
            let full = shared_lambda_between(&tex, &exact, [l0, l1], budget);
            let quick = shared_lambda(&tex, &sh, [l0, l1]);
            assert_eq!(
                quick.is_some(),
                full.is_some(),
                "case {case}: λ {l0}..{l1}, budget {budget}, {sh:?}"
            );
            if let (Some(a), Some(b)) = (quick, full) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
            if full.is_none() && l1 - l0.max(0.0) > sh.widest && l1 < sh.far {
                refused += 1;
            }
            passed += full.is_some() as u32;
        }
    }
    // Both outcomes are common: the quick refusal does refuse.
    assert!(
        refused > 3_000 && passed > 3_000,
        "{refused} refused quickly, {passed} passed of {}",
        400 * 200
    );
}
