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

/// A texel row filtered along x at every grid column of a level `r` (1 or
/// 2) times finer, ×4, channels interleaved: the taps of [`taps`] written
/// out (column 2i of a level read at its own size blends texels i − 1 and
/// i evenly, column 2i + 1 is texel i; a level half the size has four
/// columns per texel, at quarter weights), without a table per column.
fn row_pass(texels: &[[u8; 4]], r: usize, out: &mut [i16]) {
    let w = texels.len();
    // At most 4·255: the sums below fit an i16, whose vectors hold twice
    // the lanes.
    let mut put = |gx: usize, p: [u8; 4], q: [u8; 4], w1: i16| {
        let o = &mut out[4 * gx..4 * gx + 4];
        for k in 0..4 {
            o[k] = (4 - w1) * p[k] as i16 + w1 * q[k] as i16;
        }
    };
    if r == 1 {
        for i in 0..w {
            let (p, q) = (texels[(i + w - 1) % w], texels[i]);
            put(2 * i, p, q, 2);
            put(2 * i + 1, q, q, 0);
        }
    } else {
        let n = 4 * w;
        for j in 0..w {
            let (p, q) = (texels[j], texels[(j + 1) % w]);
            for f in 0..4 {
                put((4 * j + 2 + f) % n, p, q, f as i16);
            }
        }
    }
}

/// For each level but the top one, a bound on |A − B| (in 8-bit steps,
/// the largest channel) between the fixed-point sampler's bilinear samples
/// A of the level and B of the next at any point, under `REPEAT`; `None`
/// for a chain whose levels do not halve exactly.
pub(crate) fn level_differences(levels: &[Level]) -> Option<Vec<u8>> {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        // SAFETY: the function only enables AVX2 for the compiler, and the
        // CPU has just been found to have it.
        return unsafe { level_differences_avx2(levels) };
    }
    level_differences_any(levels)
}

/// [`level_differences`] compiled for AVX2 (sixteen lanes of the i16 loops).
#[cfg(rasterops_x86)]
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
        // Per grid row: the two texel rows of each level filtered along x
        // (each texel row once: consecutive grid rows share them, kept in
        // slots by row number), then along y and compared, ×16.
        let n = 4 * gw as usize;
        let mut slots = alloc::vec![0i16; 8 * n];
        let mut held = [usize::MAX; 8];
        let mut d16 = 0i16;
        for gy in 0..gh {
            let (ya, yb) = (taps(gy, 1, a.height), taps(gy, ry, b.height));
            // Slot of each wanted row: A's rows in 0..4, B's in 4..8.
            let want = [(ya.0, 0usize), (ya.1, 0), (yb.0, 4), (yb.1, 4)];
            let mut slot = [0usize; 4];
            for (k, &(r, base)) in want.iter().enumerate() {
                let at = base + r % 4;
                if held[at] != r {
                    let (l, f) = if base == 0 { (a, 1) } else { (b, rx as usize) };
                    let w = l.width as usize;
                    row_pass(&l.texels[r * w..(r + 1) * w], f, &mut slots[at * n..(at + 1) * n]);
                    held[at] = r;
                }
                slot[k] = at;
            }
            let row = |k: usize| &slots[slot[k] * n..(slot[k] + 1) * n];
            let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
            // Each sum at most 4·4·255 = 4080, a difference of two within
            // ±4080: i16 throughout.
            let (wa, wb) = ((4 - ya.2 as i16, ya.2 as i16), (4 - yb.2 as i16, yb.2 as i16));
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
        let range = |l: &Level| u32::from(super::channel_range(core::slice::from_ref(l)));
        let rb = range(b);
        let margin = u32::from(range(a) > 0) + u32::from(rb > 0) + (4 * rb).div_ceil(256);
        ((d16 as u32).div_ceil(16) + margin).min(255) as u8
    };
    Some(levels.windows(2).map(|p| bound(&p[0], &p[1])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The written-out row pass against the taps it stands for, at every
    /// grid column of both ratios, wrapping included.
    #[test]
    fn row_pass_is_the_taps_written_out() {
        for w in [1usize, 2, 4, 8, 16] {
            for r in [1usize, 2] {
                let texels: Vec<[u8; 4]> = (0..w)
                    .map(|i| [(i * 37 + 5) as u8, (i * 91) as u8, (255 - i * 13) as u8, (i * 7) as u8])
                    .collect();
                let columns = 2 * w * r;
                let mut out = alloc::vec![0i16; 4 * columns];
                row_pass(&texels, r, &mut out);
                for g in 0..columns {
                    let (c0, c1, w1) = taps(g as i64, r as i64, w as u32);
                    for k in 0..4 {
                        let want = (4 - w1) * texels[c0][k] as u32 + w1 * texels[c1][k] as u32;
                        assert_eq!(out[4 * g + k] as u32, want, "w {w} r {r} column {g} channel {k}");
                    }
                }
            }
        }
    }
}
