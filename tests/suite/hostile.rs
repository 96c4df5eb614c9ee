//! Hostile inputs through the public API, class by class, the way an
//! emulator hands guest-controlled values to the library: every input ends
//! in a documented `Error` or a correct result, never a panic, a hang, a
//! write out of bounds (guard bytes on both sides of every destination) or
//! a wrong answer (each class has its own independent check). Run with
//! `--nocapture` to see the inputs tried and their outcomes per class; CI
//! runs this file in release and with overflow checks on (`--profile
//! checked`). `PROPTEST_CASES` scales the counts.

#![allow(clippy::needless_range_loop)]

use crate::common;
use common::states::{self, float, pick};
use common::{alias_case, cases, fragment_case, raster_case, Rng, GUARD};
use rasterops::fragment::*;
use rasterops::texture::{wrap_index, Filter, Level, Sampler, Texture, Wrap, MAX_TEXTURE_SIZE};
use rasterops::{blit, BlitOptions, Error, Format, RawBytes, Rect, Rop, Rop3, Surface, MAX_DIMENSION};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What one input ended in, when nothing went wrong.
enum Outcome {
    /// A documented error.
    Error,
    /// A result that the class's check accepted.
    Correct,
}

#[derive(Default, Debug)]
struct Tally {
    error: u64,
    correct: u64,
    panic: u64,
    out_of_bounds: u64,
    wrong: u64,
    first_failure: Option<String>,
}

fn scale() -> u64 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

/// Runs `n` inputs of one class and asserts that none failed. A hang has no
/// column: the test finishing is the check.
fn class(name: &str, n: u64, mut one: impl FnMut(&mut Rng) -> Result<Outcome, String>) {
    let mut t = Tally::default();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for seed in 0..n {
        let mut rng = Rng::new(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ name.len() as u64);
        match catch_unwind(AssertUnwindSafe(|| one(&mut rng))) {
            Ok(Ok(Outcome::Error)) => t.error += 1,
            Ok(Ok(Outcome::Correct)) => t.correct += 1,
            Ok(Err(e)) => {
                if e.starts_with("out of bounds") {
                    t.out_of_bounds += 1;
                } else {
                    t.wrong += 1;
                }
                t.first_failure.get_or_insert(format!("seed {seed}: {e}"));
            }
            Err(p) => {
                t.panic += 1;
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                t.first_failure.get_or_insert(format!("seed {seed}: panic {msg}"));
            }
        }
    }
    std::panic::set_hook(hook);
    let build = if cfg!(debug_assertions) { "checked" } else { "release" };
    println!(
        "{name:<18} {build:<8} inputs {n:>7}  error {:>6}  correct {:>7}  panic {}  hang 0  out-of-bounds {}  wrong {}",
        t.error, t.correct, t.panic, t.out_of_bounds, t.wrong
    );
    assert!(t.panic == 0 && t.out_of_bounds == 0 && t.wrong == 0, "{name}: {t:?}");
}

/// Outcome of a random case of `tests/suite/common` (which checks against the
/// per-bit reference): correct or failing.
fn case(r: Result<(), String>) -> Result<Outcome, String> {
    r.map(|()| Outcome::Correct)
}

/// A dimension that is sometimes small, sometimes past every limit.
fn dim(rng: &mut Rng) -> u32 {
    match rng.next() % 6 {
        0 => pick(
            rng,
            &[0, 1, MAX_DIMENSION, MAX_DIMENSION + 1, u32::MAX, 1 << 16, (1 << 16) + 1],
        ),
        1 => rng.next() as u32,
        _ => (rng.next() % 40) as u32,
    }
}

fn stride(rng: &mut Rng) -> usize {
    match rng.next() % 5 {
        0 => pick(rng, &[0, 1, usize::MAX, usize::MAX / 2, isize::MAX as usize]),
        1 => rng.next() as usize,
        _ => (rng.next() % 200) as usize,
    }
}

#[test]
fn surface_layouts() {
    class("surface layouts", scale() * 40, |rng| {
        let f = pick(rng, &Format::ALL);
        let (mut w, mut h, mut st) = (dim(rng), dim(rng), stride(rng));
        let bit = if rng.next() % 4 == 0 {
            (rng.next() % 10) as u8
        } else {
            0
        };
        let mut len = (rng.next() % 512) as usize;
        if rng.next() % 2 == 0 {
            // Near the edge of valid: the row and the buffer off by one
            // either way.
            (w, h) = (1 + (rng.next() % 30) as u32, 1 + (rng.next() % 8) as u32);
            let row = (bit as usize + w as usize * f.bits_per_pixel() as usize).div_ceil(8);
            st = (row + (rng.next() % 4) as usize).saturating_sub(1);
            len = ((h as usize - 1) * st + row + (rng.next() % 3) as usize).saturating_sub(1);
        }
        let mem = vec![0u8; len];
        // The layout rule, written out: rows of ceil((bit + w·bpp) / 8)
        // bytes, (h − 1)·stride + row bytes in all.
        let bpp = f.bits_per_pixel() as u128;
        let bit_ok = bit < 8 && bit as u128 % bpp.min(8) == 0 && (bpp < 8 || bit == 0);
        let row = (bit as u128 + w as u128 * bpp).div_ceil(8);
        let needed = (h as u128).saturating_sub(1) * st as u128 + row;
        let valid = bit_ok
            && w > 0
            && h > 0
            && w <= MAX_DIMENSION
            && h <= MAX_DIMENSION
            && st as u128 >= row
            && needed <= mem.len() as u128;
        match Surface::from_bytes_at_bit(&mem[..], w, h, st, f, bit) {
            Ok(s) if valid => {
                // Every accessor stays inside the bytes.
                let x = (rng.next() % (w as u64 + 2)) as u32;
                let y = (rng.next() % (h as u64 + 2)) as u32;
                let inside = x < w && y < h;
                if s.pixel(x, y).is_some() != inside || s.row(y).is_some() != (y < h) {
                    return Err(format!("accessors at ({x},{y}) of {w}x{h}"));
                }
                let v = s.view(Rect::new(
                    rng.next() as i32 % 50,
                    rng.next() as i32 % 50,
                    dim(rng),
                    dim(rng),
                ));
                if let Ok(v) = v {
                    if v.width() > w || v.height() > h {
                        return Err("a view larger than its surface".into());
                    }
                }
                Ok(Outcome::Correct)
            }
            Ok(_) => Err(format!(
                "accepted {w}x{h} stride {st} bit {bit} {f:?} over {} bytes",
                mem.len()
            )),
            Err(_) if !valid => Ok(Outcome::Error),
            Err(e) => Err(format!(
                "refused a valid layout {w}x{h} stride {st} bit {bit} {f:?}: {e}"
            )),
        }
    });
}

#[test]
fn blit_geometry() {
    let n = scale() * 20;
    class("blit geometry", n, |rng| {
        case(match rng.next() % 3 {
            0 => cases::copy_between_surfaces(rng),
            1 => cases::copy_within_one_surface_is_a_copy_through_a_temporary(rng),
            _ => cases::solid_fill(rng),
        })
    });
    // Rectangles and positions at the ends of i32 and u32: they clip, on a
    // guarded destination, to what a per-pixel walk of the destination
    // says.
    class("extreme rects", n, |rng| {
        let big = |rng: &mut Rng| -> i32 {
            match rng.next() % 4 {
                0 => pick(
                    rng,
                    &[i32::MIN, i32::MAX, i32::MIN + 1, i32::MAX - 1, -(1 << 24), 1 << 24],
                ),
                1 => rng.next() as i32,
                _ => (rng.next() % 40) as i32 - 20,
            }
        };
        let size = |rng: &mut Rng| -> u32 {
            match rng.next() % 3 {
                0 => pick(rng, &[u32::MAX, u32::MAX - 1, 1 << 31, (1 << 31) + 7]),
                1 => rng.next() as u32,
                _ => (rng.next() % 40) as u32,
            }
        };
        let (w, h) = (1 + (rng.next() % 12) as u32, 1 + (rng.next() % 8) as u32);
        let f = pick(
            rng,
            &[Format::Index8, Format::Xrgb8888, Format::Rgb888, Format::Index1Msb],
        );
        let st = (w as usize * f.bits_per_pixel() as usize).div_ceil(8) + (rng.next() % 3) as usize;
        let span = (h as usize - 1) * st + (w as usize * f.bits_per_pixel() as usize).div_ceil(8);
        let mut mem = rng.bytes(span + 2 * GUARD);
        let before = mem.clone();
        let src_mem = rng.bytes(span);
        let (rx, ry, rw, rh) = (big(rng), big(rng), size(rng), size(rng));
        let (dx, dy) = (big(rng), big(rng));
        let fill = rng.next() % 2 == 0;
        {
            let mut d = Surface::from_bytes(&mut mem[GUARD..GUARD + span], w, h, st, f).unwrap();
            let s = Surface::from_bytes(&src_mem[..], w, h, st, f).unwrap();
            if fill {
                d.fill(Rect::new(rx, ry, rw, rh), 0xffff_ffff);
            } else {
                blit::copy(&s, Rect::new(rx, ry, rw, rh), &mut d, dx, dy, &BlitOptions::new())
                    .map_err(|e| e.to_string())?;
            }
        }
        if mem[..GUARD] != before[..GUARD] || mem[GUARD + span..] != before[GUARD + span..] {
            return Err("out of bounds: a guard byte changed".into());
        }
        let d = Surface::from_bytes(&mem[GUARD..GUARD + span], w, h, st, f).unwrap();
        let b = Surface::from_bytes(&before[GUARD..GUARD + span], w, h, st, f).unwrap();
        let s = Surface::from_bytes(&src_mem[..], w, h, st, f).unwrap();
        let within = |v: i64, lo: i64, n: i64| v >= lo && v < lo + n;
        for y in 0..h {
            for x in 0..w {
                let want = if fill {
                    if within(x as i64, rx as i64, rw as i64) && within(y as i64, ry as i64, rh as i64) {
                        f.value_mask()
                    } else {
                        b.pixel(x, y).unwrap()
                    }
                } else {
                    // Destination (x, y) reads source (x − dx + rx, y − dy + ry).
                    let (sx, sy) = (x as i64 - dx as i64 + rx as i64, y as i64 - dy as i64 + ry as i64);
                    let from_rect = within(sx, rx as i64, rw as i64) && within(sy, ry as i64, rh as i64);
                    if from_rect && within(sx, 0, w as i64) && within(sy, 0, h as i64) {
                        s.pixel(sx as u32, sy as u32).unwrap()
                    } else {
                        b.pixel(x, y).unwrap()
                    }
                };
                if d.pixel(x, y) != Some(want) {
                    return Err(format!(
                        "pixel ({x},{y}) of {w}x{h} {f:?}, rect ({rx},{ry},{rw},{rh}) to ({dx},{dy})"
                    ));
                }
            }
        }
        Ok(Outcome::Correct)
    });
}

#[test]
fn rop_mask_key() {
    class("rop/mask/key", scale() * 20, |rng| {
        case(match rng.next() % 3 {
            0 => cases::pattern_fill_and_rop3_blit(rng),
            1 => cases::mono_expansion(rng),
            _ => cases::copy_between_surfaces(rng),
        })
    });
    // Every code converter with any input: a mode for the published range,
    // `None` outside, and the mode's truth table as the lecture gives it.
    class("rop codes", scale() * 20, |rng| {
        let v = if rng.next() % 2 == 0 {
            (rng.next() % 40) as u32
        } else {
            rng.next() as u32
        };
        let checks = [
            (Rop::from_code(v as u8), (v as u8) < 16),
            (Rop::from_x11(v), v < 16),
            (Rop::from_gl(v), (0x1500..=0x150f).contains(&v)),
            (Rop::from_win32_r2(v), (1..=16).contains(&v)),
        ];
        for (got, ok) in checks {
            match got {
                Some(r) if ok => {
                    // The mode's table against the lecture's, bit by bit.
                    let code = r.code();
                    for (s, d) in [(0u32, 0u32), (0, 1), (1, 0), (1, 1)] {
                        let want = common::LECTURE_TABLE[(s * 2 + d) as usize][code as usize] as u32;
                        if r.apply(s, d) & 1 != want {
                            return Err(format!("{r:?} at ({s},{d})"));
                        }
                    }
                }
                None if !ok => {}
                other => return Err(format!("converter on {v:#x}: {other:?}")),
            }
        }
        let r3 = Rop3(rng.next() as u8);
        let (p, s, d) = (rng.next() as u32, rng.next() as u32, rng.next() as u32);
        if r3.apply(p, s, d) != common::ref_rop3(r3.0, p, s, d, 32) {
            return Err(format!("{r3:?}"));
        }
        Ok(if checks.iter().all(|c| c.0.is_none()) {
            Outcome::Error
        } else {
            Outcome::Correct
        })
    });
}

#[test]
fn aliasing() {
    class("aliasing", scale() * 20, |rng| case(alias_case::run(rng)));
}

#[test]
fn palette_conversion() {
    // Indexed sources through palettes of every length (0 included: an
    // index past the end reads as opaque black) into every direct format.
    class("palette conversion", scale() * 20, |rng| {
        let sf = pick(
            rng,
            &[Format::Index1Msb, Format::Index2Lsb, Format::Index4Msb, Format::Index8],
        );
        let df = pick(rng, &Format::ALL);
        let pal: Vec<u32> = (0..(rng.next() % 300)).map(|_| rng.next() as u32).collect();
        let (w, h) = (1 + (rng.next() % 20) as u32, 1 + (rng.next() % 5) as u32);
        let smem = rng.bytes((w as usize * 8) * h as usize);
        let s = Surface::from_bytes(&smem[..], w, h, w as usize, sf).unwrap();
        let mut d = Surface::new(w, h, df).unwrap();
        let r = blit::copy(&s, s.bounds(), &mut d, 0, 0, &BlitOptions::new().palette(&pal));
        // Index to index re-indexes (the low bits); to direct colour it
        // looks the palette up.
        if let Err(e) = r {
            return Err(format!("{sf:?} -> {df:?}: {e}"));
        }
        for y in 0..h {
            for x in 0..w {
                let raw = s.pixel(x, y).unwrap();
                let want = common::ref_convert(sf, df, raw, &pal);
                if d.pixel(x, y) != Some(want) {
                    return Err(format!("{sf:?} {raw} -> {df:?}: {:?}, want {want:#x}", d.pixel(x, y)));
                }
            }
        }
        Ok(Outcome::Correct)
    });
}

#[test]
fn huge_surfaces() {
    // Sizes whose bytes overflow or cannot be allocated: a clear error,
    // never an abort or a panic. (Allocations that could succeed are left
    // out: the machine running the test has its own limits.)
    class("huge surfaces", scale() * 4, |rng| {
        let big = |rng: &mut Rng| pick(rng, &[MAX_DIMENSION, MAX_DIMENSION + 1, u32::MAX, 1 << 23]);
        let (w, h) = (big(rng), big(rng));
        let samples = states::samples(rng);
        let f = pick(rng, &Format::ALL);
        let results = [
            Surface::new(w, h, f).err(),
            DepthStencil::multisampled(w, h, samples, states::depth_format(rng), true).err(),
            Multisample::new(w, h, samples, Format::Rgba8888).err(),
            AccumBuffer::new(w, h).err(),
        ];
        for e in results {
            match e {
                Some(
                    Error::TooLarge { .. }
                    | Error::Overflow
                    | Error::OutOfMemory
                    | Error::UnsupportedSampleCount { .. }
                    | Error::UnsupportedConversion,
                ) => {}
                other => return Err(format!("{w}x{h}: {other:?}")),
            }
        }
        // A row of a legal width with the largest strides: one row, so the
        // stride never multiplies.
        let mem = vec![0u8; 64];
        let st = pick(rng, &[usize::MAX, isize::MAX as usize, 1 << 40]);
        let mut m2 = mem.clone();
        let mut s = Surface::from_bytes(&mut m2[..], 16, 1, st, Format::Xrgb8888).map_err(|e| e.to_string())?;
        s.fill(Rect::new(-5, -5, u32::MAX, u32::MAX), 0x1234_5678);
        if s.pixel(15, 0) != Some(0x1234_5678) || Surface::from_bytes(&mem[..], 16, 2, st, Format::Xrgb8888).is_ok() {
            return Err(format!("stride {st}"));
        }
        Ok(Outcome::Error)
    });
}

/// An exact box average with round half up, by brute force over the cells
/// of the common refinement of both grids (independent of the library's
/// weights).
fn ref_mip(src: &[[u8; 4]], sw: u32, sh: u32) -> Vec<[u8; 4]> {
    let (w, h) = ((sw / 2).max(1), (sh / 2).max(1));
    let mut out = vec![[0u8; 4]; (w * h) as usize];
    let mut acc = vec![[0u64; 4]; (w * h) as usize];
    // Cell (cx, cy) of a (sw·w) × (sh·h) grid: source texel (cx / w, cy / h),
    // output texel (cx / sw, cy / sh).
    for cy in 0..sh * h {
        for cx in 0..sw * w {
            let t = src[((cy / h) * sw + cx / w) as usize];
            let o = &mut acc[((cy / sh) * w + cx / sw) as usize];
            for k in 0..4 {
                o[k] += t[k] as u64;
            }
        }
    }
    let cells = (sw * sh) as u64;
    for (o, a) in out.iter_mut().zip(&acc) {
        for k in 0..4 {
            o[k] = ((2 * a[k] + cells) / (2 * cells)) as u8;
        }
    }
    out
}

#[test]
fn textures() {
    class("textures", scale() * 20, |rng| {
        let (w, h) = (
            pick(
                rng,
                &[
                    0,
                    1,
                    2,
                    3,
                    5,
                    8,
                    13,
                    MAX_TEXTURE_SIZE,
                    MAX_TEXTURE_SIZE + 1,
                    1 << 16,
                    u32::MAX,
                ],
            ),
            pick(rng, &[0, 1, 2, 3, 4, 7, 16, MAX_TEXTURE_SIZE + 1, 65537, u32::MAX]),
        );
        let n = (rng.next() % 300) as usize;
        let texels: Vec<[u8; 4]> = (0..n).map(|_| (rng.next() as u32).to_le_bytes()).collect();
        let valid = w > 0 && h > 0 && w <= MAX_TEXTURE_SIZE && h <= MAX_TEXTURE_SIZE && n as u64 >= w as u64 * h as u64;
        let levels = vec![Level {
            width: w,
            height: h,
            texels: texels.clone(),
        }];
        let (a, b) = (Texture::from_texels(w, h, texels.clone()), Texture::from_levels(levels));
        if a.is_ok() != valid || b.is_ok() != valid {
            return Err(format!("{w}x{h} with {n} texels: {:?} / {:?}", a.err(), b.err()));
        }
        let Ok(mut t) = a else {
            // Wrap of a level without texels.
            let wrap = pick(rng, &Wrap::ALL);
            return match wrap_index(rng.next() as i64, 0, wrap) {
                None => Ok(Outcome::Error),
                Some(i) => Err(format!("wrap_index(_, 0, {wrap:?}) = {i}")),
            };
        };
        t.generate_mipmaps(false);
        let want = ref_mip(&texels, w, h);
        if w * h > 1 && t.levels()[1].texels != want {
            return Err(format!("mip level 1 of {w}x{h}"));
        }
        // Sampling with any coordinates and sampler: finite, in [0, 1].
        let s = Sampler {
            wrap_s: pick(rng, &Wrap::ALL),
            wrap_t: pick(rng, &Wrap::ALL),
            lod_bias: float(rng),
            min_lod: float(rng),
            max_lod: float(rng),
            max_anisotropy: float(rng),
            ..Sampler::with_filter(pick(rng, &Filter::ALL))
        };
        for _ in 0..8 {
            let (u, v) = (float(rng), float(rng));
            let d = [float(rng), float(rng), float(rng), float(rng)];
            let c = t.sample(u, v, d, &s);
            if !c.iter().all(|x| (0.0..=1.0).contains(x)) {
                return Err(format!("sample({u}, {v}, {d:?}) = {c:?} with {s:?}, {w}x{h}"));
            }
            let _ = t.sample_rgba8(u, v, d, &s);
            let _ = t.sample_lod_rgba8(u, v, float(rng), &s);
        }
        // wrap_index against the GL definitions.
        let (i, size) = (rng.next() as i32 as i64, 1 + (rng.next() % 50) as u32);
        let n = size as i64;
        for (wrap, want) in [
            (Wrap::Repeat, Some(i.rem_euclid(n))),
            (Wrap::ClampToEdge, Some(i.clamp(0, n - 1))),
            (Wrap::ClampToBorder, (0..n).contains(&i).then_some(i)),
            (
                Wrap::MirroredRepeat,
                Some({
                    let m = i.rem_euclid(2 * n);
                    if m < n {
                        m
                    } else {
                        2 * n - 1 - m
                    }
                }),
            ),
        ] {
            if wrap_index(i, size, wrap).map(|v| v as i64) != want {
                return Err(format!("wrap_index({i}, {size}, {wrap:?})"));
            }
        }
        Ok(Outcome::Correct)
    });
}

#[test]
fn raster() {
    class("raster", scale() * 8, |rng| case(raster_case::run(rng)));
}

#[test]
fn msaa() {
    class("msaa", scale() * 20, |rng| {
        let samples = states::samples(rng);
        let supported = sample_positions(samples).is_some();
        let a = alpha_to_coverage(rng.next() as u8, samples, rng.next() as u32, rng.next() as u32);
        match a {
            Ok(m) if supported && (samples == 16 || (m as u32) >> samples == 0) => {}
            Err(Error::UnsupportedSampleCount { .. }) if !supported => {}
            other => return Err(format!("alpha_to_coverage({samples}): {other:?}")),
        }
        // Downsampling by any factors: blocks averaged exactly, in u64.
        let (sw, sh) = (1 + (rng.next() % 12) as u32, 1 + (rng.next() % 12) as u32);
        let src_mem = rng.bytes((sw * sh * 4) as usize);
        let src = Surface::from_bytes(&src_mem[..], sw, sh, sw as usize * 4, Format::Rgba8888).unwrap();
        let f = |rng: &mut Rng| {
            if rng.next() % 3 == 0 {
                pick(rng, &[0, 65536, u32::MAX, 1 << 24])
            } else {
                1 + (rng.next() % 4) as u32
            }
        };
        let (fx, fy) = (f(rng), f(rng));
        let mut dst = Surface::new(4, 4, Format::Rgba8888).unwrap();
        let before = dst.bytes().to_vec();
        match downsample(&src, &mut dst, fx, fy) {
            Err(Error::ZeroSize) if fx == 0 || fy == 0 => return Ok(Outcome::Error),
            Err(e) => return Err(format!("downsample by {fx}x{fy}: {e}")),
            Ok(()) => {}
        }
        let (w, h) = ((sw / fx).min(4), (sh / fy).min(4));
        for y in 0..4 {
            for x in 0..4 {
                let got = dst.pixel(x, y).unwrap().to_le_bytes();
                let want: [u8; 4] = if x < w && y < h {
                    let n = (fx * fy) as u64;
                    core::array::from_fn(|k| {
                        let mut s = 0u64;
                        for j in 0..fy {
                            for i in 0..fx {
                                s += src.pixel(x * fx + i, y * fy + j).unwrap().to_le_bytes()[k] as u64;
                            }
                        }
                        ((s + n / 2) / n) as u8
                    })
                } else {
                    before[(y * 16 + x * 4) as usize..][..4].try_into().unwrap()
                };
                if got != want {
                    return Err(format!("downsample {sw}x{sh} by {fx}x{fy} at ({x},{y})"));
                }
            }
        }
        Ok(Outcome::Correct)
    });
}

#[test]
fn fragment() {
    class("fragment", scale() * 8, |rng| case(fragment_case::run(rng)));
    // Fog and blend factors with any value: GL's clamped factor, the
    // factor table's range.
    class("fog and factors", scale() * 40, |rng| {
        let fog = states::fog(rng).unwrap_or(Fog {
            mode: FogMode::Exp { density: float(rng) },
            color: [0; 4],
            color_f32: None,
        });
        let z = float(rng);
        let k = fog.factor(z);
        if !(0.0..=1.0).contains(&k) || k.is_sign_negative() {
            return Err(format!("{fog:?} at {z}: {k}"));
        }
        // GL: e^(−density·z) ≥ 1 when density·z ≤ 0, clamped to 1.
        if let FogMode::Exp { density } | FogMode::Exp2 { density } = fog.mode {
            let t = density as f64 * z as f64;
            if t.is_finite() && t <= 0.0 && matches!(fog.mode, FogMode::Exp { .. }) && k != 1.0 {
                return Err(format!("{fog:?} at {z}: {k}, GL gives 1"));
            }
        }
        let c = (rng.next() % 6) as usize;
        let v = pick(rng, &BlendFactor::ALL).value(c, [1; 4], [2; 4], [3; 4]);
        match v {
            Some(x) if c < 4 && x <= 255 => Ok(Outcome::Correct),
            None if c >= 4 => Ok(Outcome::Error),
            other => Err(format!("factor for channel {c}: {other:?}")),
        }
    });
}

#[test]
fn interop() {
    class("interop", scale() * 4, |rng| {
        let (w, h) = (1 + (rng.next() % 30) as u32, 1 + (rng.next() % 30) as u32);
        let mut pm = tiny_skia::Pixmap::new(w, h).unwrap();
        for (i, b) in pm.data_mut().iter_mut().enumerate() {
            *b = (i as u8).wrapping_mul(7);
        }
        // Premultiplied: channels no larger than alpha.
        for px in pm.data_mut().chunks_exact_mut(4) {
            for k in 0..3 {
                px[k] = px[k].min(px[3]);
            }
        }
        let want = pm.data().to_vec();
        let v = Surface::from_pixmap(&pm).map_err(|e| e.to_string())?;
        let back = v.to_pixmap(None).map_err(|e| e.to_string())?;
        if back.data() != &want[..] {
            return Err(format!("{w}x{h} pixmap round trip"));
        }
        let f = pick(
            rng,
            &[Format::Rgb565Le, Format::Xrgb8888, Format::Argb8888, Format::Index8],
        );
        let s = Surface::new(w, h, f).unwrap();
        match (s.to_pixmap(None), f.is_indexed()) {
            (Ok(p), false) if p.width() == w => Ok(Outcome::Correct),
            (Err(Error::MissingPalette), true) => Ok(Outcome::Error),
            (r, _) => Err(format!("{f:?} to pixmap: {:?}", r.err())),
        }
    });
}

/// tiny-skia allows pixmaps wider than the surface limit: a view of one is
/// an error, not a panic.
#[test]
fn pixmap_wider_than_a_surface_is_an_error() {
    let mut pm = tiny_skia::Pixmap::new(MAX_DIMENSION + 1, 1).unwrap();
    assert!(matches!(Surface::from_pixmap(&pm), Err(Error::TooLarge { .. })));
    assert!(matches!(Surface::from_pixmap_mut(&mut pm), Err(Error::TooLarge { .. })));
}

/// The regressions of the reliability issue, one by one, each with the
/// published or analytic expectation.
#[test]
fn exponential_fog_of_a_negative_distance_is_no_fog() {
    for mode in [FogMode::Exp { density: 1.0 }, FogMode::Exp2 { density: 1.0 }] {
        let f = Fog {
            mode,
            color: [9, 9, 9, 9],
            color_f32: None,
        };
        for z in [-1e38f32, -1e30, -100.0, f32::MIN] {
            let k = f.factor(z);
            // Exp: e^(−z) > 1, clamped to 1. Exp2: e^(−z²) → 0.
            let want = if matches!(mode, FogMode::Exp { .. }) { 1.0 } else { 0.0 };
            assert_eq!(k, want, "{mode:?} at {z}");
            assert!(!k.is_sign_negative());
        }
    }
}

#[test]
fn fog_through_a_draw_with_a_huge_negative_distance() {
    use rasterops::raster::{draw_triangles, RasterState, Vertex};
    let mut fb = Surface::new(8, 8, Format::Rgba8888).unwrap();
    let mut rs = RasterState::new(8, 8);
    rs.fog_varying = Some(0);
    let fs = FragmentState {
        fog: Some(Fog {
            mode: FogMode::Exp { density: 1.0 },
            color: [0, 0, 255, 255],
            color_f32: None,
        }),
        ..Default::default()
    };
    let v = |x: f32, y: f32| Vertex::new([x, y, 0.0, 1.0], [-1e30]);
    let tri = [v(-1.0, -1.0), v(3.0, -1.0), v(-1.0, 3.0)];
    draw_triangles(&mut fb, None, &tri, &rs, &fs, |_| Some([255, 0, 0, 255])).unwrap();
    // A factor of 1 keeps the fragment's colour: no fog at all.
    assert_eq!(fb.pixel(3, 3), Some(u32::from_le_bytes([255, 0, 0, 255])));
}

#[test]
fn multisampled_planes_past_the_row_limit_are_refused() {
    let e = DepthStencil::multisampled(MAX_DIMENSION / 4, 1, 8, DepthFormat::D32F, false);
    assert!(matches!(e, Err(Error::TooLarge { .. })), "{e:?}");
    assert!(matches!(
        DepthStencil::multisampled(4, 4, 3, DepthFormat::D16, false),
        Err(Error::UnsupportedSampleCount { samples: 3 })
    ));
    assert!(matches!(
        DepthStencil::multisampled(4, 4, 0, DepthFormat::D16, false),
        Err(Error::UnsupportedSampleCount { samples: 0 })
    ));
    // At the limit it is cleared as documented: depth 1.0 in the last sample.
    let d = DepthStencil::multisampled(MAX_DIMENSION / 16, 1, 16, DepthFormat::D16, false).unwrap();
    assert_eq!(d.depth(MAX_DIMENSION / 16 - 1, 0, 15), Some(DepthValue::Unorm(0xffff)));
}

#[test]
fn textures_past_the_size_limit_are_refused() {
    let l = |w, h, n| Level {
        width: w,
        height: h,
        texels: vec![[0; 4]; n],
    };
    assert!(matches!(
        Texture::from_levels(vec![l(65536, 65536, 4)]),
        Err(Error::TooLarge { .. })
    ));
    assert!(matches!(
        Texture::from_levels(vec![l(65536, 65537, 65536)]),
        Err(Error::TooLarge { .. })
    ));
    assert!(matches!(
        Texture::from_texels(3, 3, vec![[0; 4]; 8]),
        Err(Error::BufferTooShort { len: 8, needed: 9 })
    ));
    // A chain that goes on past 1×1.
    assert!(matches!(
        Texture::from_levels(vec![l(2, 1, 2), l(1, 1, 1), l(1, 1, 1)]),
        Err(Error::MipLevelSize {
            level: 2,
            expected: (0, 0)
        })
    ));
}

#[test]
fn mipmap_ties_round_half_up() {
    // Every tie x + ½ of a 2×2 block rounds up (float noise rounded 10 of
    // these 255 down, 16.5 to 16 among them).
    for x in 0..255u8 {
        let mut t = Texture::from_texels(2, 2, vec![[x; 4], [x; 4], [x + 1; 4], [x + 1; 4]]).unwrap();
        t.generate_mipmaps(false);
        assert_eq!(t.levels()[1].texels, vec![[x + 1; 4]], "{x}.5");
    }
    let mut t = Texture::from_texels(
        2,
        2,
        vec![[8, 0, 1, 255], [8, 0, 0, 255], [9, 1, 0, 255], [9, 1, 1, 254]],
    )
    .unwrap();
    t.generate_mipmaps(false);
    // Means 8.5, 0.5, 0.5, 254.75.
    assert_eq!(t.levels()[1].texels, vec![[9, 1, 1, 255]]);
}

#[test]
fn short_slices_and_channels_past_alpha() {
    assert_eq!(Format::Rgb888.load(&[1, 2]), None);
    assert_eq!(Format::Rgb888.load(&[1, 2, 3]), Some(0x030201));
    assert_eq!(Format::Rgb565Be.load(&[0xf8, 0x00, 7]), Some(0xf800));
    let mut b = [0u8; 3];
    assert_eq!(
        Format::Argb8888.store(1, &mut b),
        Err(Error::BufferTooShort { len: 3, needed: 4 })
    );
    assert_eq!(b, [0; 3]);
    assert_eq!(Format::Rgb888.store(0x030201, &mut b), Ok(()));
    assert_eq!(b, [1, 2, 3]);
    assert_eq!(BlendFactor::SrcColor.value(4, [1; 4], [2; 4], [3; 4]), None);
    assert_eq!(BlendFactor::SrcColor.value(2, [1, 2, 3, 4], [0; 4], [0; 4]), Some(3));
    for w in Wrap::ALL {
        assert_eq!(wrap_index(5, 0, w), None);
    }
}

#[test]
fn alpha_to_coverage_refuses_unsupported_counts() {
    for n in [0, 3, 5, 7, 9, 12, 15, 17, 32, u32::MAX] {
        assert_eq!(
            alpha_to_coverage(200, n, 1, 1),
            Err(Error::UnsupportedSampleCount { samples: n })
        );
    }
    for n in [1, 2, 4, 8, 16] {
        assert_eq!(alpha_to_coverage(255, n, 1, 1).map(|m| m.count_ones()), Ok(n));
    }
}

#[test]
fn downsample_by_huge_factors() {
    let src = Surface::new(3, 3, Format::Rgba8888).unwrap();
    let mut dst = Surface::new(2, 2, Format::Rgba8888).unwrap();
    dst.fill(dst.bounds(), 0x0102_0304);
    assert_eq!(downsample(&src, &mut dst, 65536, 65536), Ok(()));
    // No whole block fits: nothing written.
    assert_eq!(dst.pixel(0, 0), Some(0x0102_0304));
    assert_eq!(downsample(&src, &mut dst, 0, 1), Err(Error::ZeroSize));
}

/// Targets past the 3D layer's limit are refused; a viewport GL would
/// clamp is clamped; nothing is drawn outside the viewport.
#[test]
fn raster_targets_and_viewports() {
    use rasterops::raster::{draw_triangles, RasterState, Vertex, Viewport, MAX_VIEWPORT};
    let tri = [
        Vertex::new([-1.0, -1.0, 0.0, 1.0], []),
        Vertex::new([3.0, -1.0, 0.0, 1.0], []),
        Vertex::new([-1.0, 3.0, 0.0, 1.0], []),
    ];
    let fs = FragmentState::default();
    let mut wide = Surface::new(MAX_VIEWPORT + 1, 1, Format::Index8).unwrap();
    let r = draw_triangles(
        &mut wide,
        None,
        &tri,
        &RasterState::new(MAX_VIEWPORT + 1, 1),
        &fs,
        |_| Some([1; 4]),
    );
    assert!(matches!(r, Err(Error::TooLarge { .. })), "{r:?}");
    // A viewport of the left half of an 8×2 target: the right half stays.
    let mut fb = Surface::new(8, 2, Format::Rgba8888).unwrap();
    let mut rs = RasterState::new(8, 2);
    rs.viewport = Viewport {
        width: 4.0,
        ..Viewport::full(8, 2)
    };
    let st = draw_triangles(&mut fb, None, &tri, &rs, &fs, |_| Some([255; 4])).unwrap();
    assert_eq!(st.fragments, 8);
    for x in 0..8 {
        assert_eq!(fb.pixel(x, 0) == Some(u32::MAX), x < 4, "pixel {x}");
    }
    // A viewport far outside the bounds range draws as GL's clamped one.
    let mut rs2 = RasterState::new(8, 2);
    rs2.viewport = Viewport {
        x: 1e30,
        ..Viewport::full(8, 2)
    };
    let st = draw_triangles(&mut fb, None, &tri, &rs2, &fs, |_| Some([255; 4])).unwrap();
    assert_eq!(st.fragments, 0);
}

/// `raw_view` stays raw: a blit between two raw views of one buffer, the
/// source written while it is read, against the same blit from a copy.
#[test]
fn raw_views_of_one_buffer() {
    let mut mem: Vec<u8> = (0..=255u8).cycle().take(32 * 8).collect();
    let copy = mem.clone();
    let mut want = mem.clone();
    {
        let s = Surface::from_bytes(&copy[..], 32, 8, 32, Format::Index8).unwrap();
        let mut d = Surface::from_bytes(&mut want[..], 32, 8, 32, Format::Index8).unwrap();
        blit::copy(
            &s,
            Rect::new(0, 0, 20, 6),
            &mut d,
            3,
            2,
            &BlitOptions::new().rop(Rop::XOR),
        )
        .unwrap();
    }
    // SAFETY: `mem` outlives the views and is not otherwise used meanwhile.
    let raw = unsafe { RawBytes::new(mem.as_mut_ptr(), mem.len()) };
    let screen = Surface::from_bytes(raw, 32, 8, 32, Format::Index8).unwrap();
    let src = screen.raw_view(Rect::new(0, 0, 20, 6)).unwrap();
    let mut dst = screen.raw_view(Rect::new(3, 2, 29, 6)).unwrap();
    blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new().rop(Rop::XOR)).unwrap();
    assert_eq!(mem, want);
    assert!(raw.sub(0, 257).is_none() && raw.sub(usize::MAX, 2).is_none());
}

/// Regions of one buffer (`blit::copy_in` and its kin) with hostile
/// offsets, sizes, strides, bit offsets and rectangles, over guarded
/// memory: an error or a write inside the destination region, never a
/// panic or a byte outside it.
#[test]
fn regions_of_one_buffer() {
    use rasterops::blit::{self, Region};
    use rasterops::{BlitOptions, Brush, MonoOptions, Rect, Rop, Rop3};
    let formats = [
        Format::Index8,
        Format::Rgb565Le,
        Format::Rgb888,
        Format::Argb8888,
        Format::Index1Msb,
        Format::Index4Lsb,
    ];
    class("regions", scale() * 20, |rng| {
        let len = (rng.next() % 600) as usize;
        let mut mem = rng.bytes(len);
        let before = mem.clone();
        let off = |rng: &mut Rng| match rng.next() % 5 {
            0 => pick(rng, &[0, len, len.saturating_sub(1), usize::MAX, usize::MAX / 2]),
            _ => (rng.next() % (len as u64 + 8)) as usize,
        };
        let region = |rng: &mut Rng, f: Format| {
            if rng.next() % 2 == 0 {
                return Region::new(off(rng), dim(rng), dim(rng), stride(rng), f).at_bit((rng.next() % 9) as u8);
            }
            // One that fits, half the time: the calls must then work.
            let bpp = f.bits_per_pixel() as usize;
            let bit = if bpp < 8 {
                (rng.next() % (8 / bpp as u64)) as usize * bpp
            } else {
                0
            };
            let (w, h) = (1 + (rng.next() % 20) as u32, 1 + (rng.next() % 6) as u32);
            let row = (bit + w as usize * bpp).div_ceil(8);
            let st = row + (rng.next() % 8) as usize;
            let span = (h as usize - 1) * st + row;
            let o = (rng.next() % (len.saturating_sub(span) as u64 + 1)) as usize;
            Region::new(o, w, h, st, f).at_bit(bit as u8)
        };
        let (sf, df) = (pick(rng, &formats), pick(rng, &formats));
        let (src, dst) = (region(rng, sf), region(rng, df));
        let r = Rect::new(
            rng.next() as i32 >> (rng.next() % 32),
            rng.next() as i32 >> (rng.next() % 32),
            dim(rng),
            dim(rng),
        );
        let (x, y) = (
            rng.next() as i32 >> (rng.next() % 32),
            rng.next() as i32 >> (rng.next() % 32),
        );
        let opts = BlitOptions::new()
            .rop(Rop::from_code((rng.next() % 16) as u8).unwrap())
            .walk(pick(
                rng,
                &[blit::Walk::Memmove, blit::Walk::Forward, blit::Walk::Backward],
            ));
        let result = match rng.next() % 3 {
            0 => blit::copy_in(&mut mem, &src, r, &dst, x, y, &opts),
            1 => blit::copy_rop3_in(
                &mut mem,
                &src,
                r,
                &dst,
                x,
                y,
                &Brush::Solid(rng.next() as u32),
                Rop3((rng.next() % 256) as u8),
                &opts,
            ),
            _ => blit::expand_mono_in(
                &mut mem,
                &src,
                r,
                &dst,
                x,
                y,
                &MonoOptions::new(rng.next() as u32, None),
            ),
        };
        match result {
            // Only the destination region's bytes may change.
            Ok(()) => {
                let row = (dst.bit_offset as usize + dst.width as usize * df.bits_per_pixel() as usize).div_ceil(8);
                let end = dst.offset + (dst.height as usize - 1) * dst.stride + row;
                if mem[..dst.offset] != before[..dst.offset] || mem[end..] != before[end..] {
                    return Err(format!("out of bounds: a byte outside {dst:?} changed"));
                }
                Ok(Outcome::Correct)
            }
            Err(_) => {
                if mem != before {
                    return Err("out of bounds: a refused call wrote".into());
                }
                Ok(Outcome::Error)
            }
        }
    });
}

/// Cube maps with hostile directions, λ, filters and mismatched faces: a
/// colour in [0, 1] (or the border), never a panic, seamless or not.
#[test]
fn cube_maps() {
    use rasterops::texture::{CubeMap, Filter, Sampler, Texture};
    let f = |rng: &mut Rng| match rng.next() % 6 {
        0 => pick(
            rng,
            &[
                0.0,
                -0.0,
                f32::NAN,
                f32::INFINITY,
                f32::NEG_INFINITY,
                f32::MAX,
                f32::MIN_POSITIVE,
                1e-40,
            ],
        ),
        _ => (rng.next() % 20_001) as f32 / 10_000.0 - 1.0,
    };
    class("cube maps", scale() * 8, |rng| {
        // Faces of different sizes and chains, as a careless caller makes.
        let faces = core::array::from_fn(|_| {
            let (w, h) = (1 + (rng.next() % 9) as u32, 1 + (rng.next() % 9) as u32);
            let mut t =
                Texture::from_texels(w, h, (0..w * h).map(|_| (rng.next() as u32).to_le_bytes()).collect()).unwrap();
            if rng.next() % 2 == 0 {
                t.generate_mipmaps(false);
            }
            t
        });
        let cube = CubeMap { faces };
        let filters = [
            Filter::Nearest,
            Filter::Linear,
            Filter::NearestMipmapLinear,
            Filter::LinearMipmapLinear,
        ];
        let s = Sampler {
            seamless_cube: rng.next() % 2 == 0,
            ..Sampler::with_filter(pick(rng, &filters))
        };
        let d = [f(rng), f(rng), f(rng)];
        let lambda = f(rng) * 20.0;
        let c = cube.sample(d, lambda, &s);
        let _ = cube.sample_rgba8(d, lambda, &s);
        let _ = cube.sample_grad(d, [f(rng), f(rng), f(rng)], [f(rng), f(rng), f(rng)], &s);
        if c.iter().all(|v| (0.0..=1.0).contains(v)) {
            Ok(Outcome::Correct)
        } else {
            Err(format!("colour {c:?} outside [0, 1] for {d:?} λ {lambda}"))
        }
    });
}
