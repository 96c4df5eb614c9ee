//! How far a mip level's bilinear samples can lie from the next level's,
//! at the same point, over the whole texture: what bounds the cost of a
//! wrong λ in [`crate::raster::shaders::Textured::auto`] (a blend of two
//! levels moves by at most this much per unit of λ).
//!
//! Both samples are piecewise bilinear in the position. The breaks of
//! level l lie on its texel centres, those of level l + 1 (half the size)
//! on every second texel edge of level l, so on the grid of half texels of
//! level l both are bilinear in every cell, and so is their difference,
//! whose extremes therefore lie on grid points: the exact maximum is the
//! maximum over them, computed in integers (weights in quarters). The
//! fixed-point sampler's roundings are added on top.
//!
//! Computed under `REPEAT` (which texels neighbour an edge depends on the
//! wrap), for levels that halve exactly (power-of-two sides).

use alloc::vec::Vec;

use super::Level;

/// One axis of a bilinear sample at grid point `g` (in half texels of the
/// finer level) of a level `r` times coarser (1 or 2), `size` texels
/// wide: the two texels and the second's weight in quarters.
fn taps(g: i64, r: i64, size: u32) -> (usize, usize, u32) {
    // Index-space position (texel centres at whole numbers): g/(2r) − ½.
    let (num, den) = (g - r, 2 * r);
    let i0 = num.div_euclid(den);
    let w1 = (num.rem_euclid(den) * 4 / den) as u32;
    let wrap = |i: i64| i.rem_euclid(size as i64) as usize;
    (wrap(i0), wrap(i0 + 1), w1)
}

/// Texel row `y` of `l` filtered along x at every grid column (its taps
/// `xs`), ×4, channels interleaved: one pass that vectorises.
#[inline(always)]
fn row_pass(l: &Level, y: usize, xs: &[(usize, usize, u32)], out: &mut [i32]) {
    let w = l.width as usize;
    let texels = &l.texels[y * w..(y + 1) * w];
    for (o, &(c0, c1, w1)) in out.chunks_exact_mut(4).zip(xs) {
        let (p, q) = (texels[c0], texels[c1]);
        for k in 0..4 {
            o[k] = (4 - w1 as i32) * p[k] as i32 + w1 as i32 * q[k] as i32;
        }
    }
}

/// The largest channel difference of any value of one level.
fn range(l: &Level) -> u32 {
    let (mut lo, mut hi) = ([255u8; 4], [0u8; 4]);
    for t in &l.texels[..l.width as usize * l.height as usize] {
        for c in 0..4 {
            lo[c] = lo[c].min(t[c]);
            hi[c] = hi[c].max(t[c]);
        }
    }
    (0..4).map(|c| hi[c].saturating_sub(lo[c]) as u32).max().unwrap_or(0)
}

/// For each level but the top one, a bound on |A − B| (in 8-bit steps,
/// the largest channel) between the fixed-point sampler's bilinear samples
/// A of the level and B of the next at any point, under `REPEAT`; `None`
/// for a chain whose levels do not halve exactly.
pub(crate) fn level_differences(levels: &[Level]) -> Option<Vec<u8>> {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the function only enables AVX2 for the compiler, and the
        // CPU has just been found to have it.
        return unsafe { level_differences_avx2(levels) };
    }
    level_differences_any(levels)
}

/// [`level_differences`] compiled for AVX2 (eight lanes of the i32 loops).
#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
fn level_differences_avx2(levels: &[Level]) -> Option<Vec<u8>> {
    level_differences_any(levels)
}

#[inline(always)]
fn level_differences_any(levels: &[Level]) -> Option<Vec<u8>> {
    let pow2 = levels
        .iter()
        .all(|l| l.width.is_power_of_two() && l.height.is_power_of_two());
    if !pow2 {
        return None;
    }
    let bound = |a: &Level, b: &Level| {
        let (rx, ry) = ((a.width / b.width) as i64, (a.height / b.height) as i64);
        let (gw, gh) = (2 * a.width as i64, 2 * a.height as i64);
        let xa: Vec<_> = (0..gw).map(|g| taps(g, 1, a.width)).collect();
        let xb: Vec<_> = (0..gw).map(|g| taps(g, rx, b.width)).collect();
        // Per grid row: the two texel rows of each level filtered along x
        // (each texel row once: consecutive grid rows share them, kept in
        // slots by row number), then along y and compared, ×16.
        let n = 4 * gw as usize;
        let mut slots = alloc::vec![0i32; 8 * n];
        let mut held = [usize::MAX; 8];
        let mut d16 = 0i32;
        for gy in 0..gh {
            let (ya, yb) = (taps(gy, 1, a.height), taps(gy, ry, b.height));
            // Slot of each wanted row: A's rows in 0..4, B's in 4..8.
            let want = [(ya.0, 0usize), (ya.1, 0), (yb.0, 4), (yb.1, 4)];
            let mut slot = [0usize; 4];
            for (k, &(r, base)) in want.iter().enumerate() {
                let at = base + r % 4;
                if held[at] != r {
                    let (l, xs) = if base == 0 { (a, &xa) } else { (b, &xb) };
                    row_pass(l, r, xs, &mut slots[at * n..(at + 1) * n]);
                    held[at] = r;
                }
                slot[k] = at;
            }
            let row = |k: usize| &slots[slot[k] * n..(slot[k] + 1) * n];
            let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
            let (wa, wb) = ((4 - ya.2 as i32, ya.2 as i32), (4 - yb.2 as i32, yb.2 as i32));
            d16 = r0
                .iter()
                .zip(r1)
                .zip(r2.iter().zip(r3))
                .fold(d16, |m, ((&a0, &a1), (&b0, &b1))| {
                    m.max((wa.0 * a0 + wa.1 * a1 - wb.0 * b0 - wb.1 * b1).abs())
                });
        }
        // The fixed-point samples against these exact ones: each within 1
        // of its own (rounded lerps; exact where all its texels are equal),
        // and level l + 1 read up to 3/256 of a level-l texel away on each
        // axis, where it changes by at most its range per texel of its own.
        let rb = range(b);
        let margin = u32::from(range(a) > 0) + u32::from(rb > 0) + (4 * rb).div_ceil(256);
        ((d16 as u32).div_ceil(16) + margin).min(255) as u8
    };
    Some(levels.windows(2).map(|p| bound(&p[0], &p[1])).collect())
}
