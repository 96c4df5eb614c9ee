//! Copies between 32-bit formats that only move bytes (XRGB8888 to
//! tiny-skia's RGBA, BGRA to ARGB, ...): destination byte `k` of each
//! pixel is source byte `t[k]`, or 0xFF where `t[k]` is 4.
//!
//! Baseline x86_64 (SSE2), NEON and simd128 have no byte shuffle that
//! every one of them shares, so each permutation the formats can ask for
//! is its own loop with the table as a constant: the compiler then turns
//! the per-byte moves into a few lane-wide shifts and masks (an R/B swap
//! is seven operations for four pixels). A table outside the list takes
//! the loop with the table in registers, which is right for any table.

use crate::plane::{Plane, PlaneMut};
use crate::Rect;

/// A row kernel: `d` and `s` are the same length, whole pixels.
type Kernel = fn(&mut [u8], &[u8]);

/// Every table [`crate::convert::byte_permutation`] gives between two
/// different formats, packed little-endian (`t[0]` in the low byte).
const TABLES: [u32; 8] = [
    pack([0, 1, 2, 4]),
    pack([1, 2, 3, 0]),
    pack([2, 1, 0, 3]),
    pack([2, 1, 0, 4]),
    pack([3, 0, 1, 2]),
    pack([3, 2, 1, 0]),
    pack([3, 2, 1, 4]),
    pack([4, 2, 1, 0]),
];

const fn pack(t: [u8; 4]) -> u32 {
    u32::from_le_bytes(t)
}

/// Copies `rect` of `src` at (`sx`, `sy`) into `dst` through table `t`.
pub(in crate::blit) fn permuted_rows(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, t: [u8; 4]) {
    let (d0, nb) = dst.rows(rect.x as u32, rect.y as u32, rect.w, rect.h);
    let (s0, _) = src.rows(sx, sy, rect.w, rect.h);
    let kernel = kernel_for(t);
    for r in 0..rect.h as usize {
        // SAFETY: as in `same_format_rows`: both rows lie inside their
        // planes, and the plan takes this path only when the planes do not
        // share bytes (or reads a snapshot), so the slices do not alias.
        let (d, s) = unsafe {
            (
                core::slice::from_raw_parts_mut(dst.ptr.add(d0 + r * dst.stride), nb),
                core::slice::from_raw_parts(src.ptr.add(s0 + r * src.stride), nb),
            )
        };
        match kernel {
            Some(k) => k(d, s),
            None => any_table(d, s, t),
        }
    }
}

/// The loop for table `t` at this call's level, `None` for a table
/// outside [`TABLES`].
fn kernel_for(t: [u8; 4]) -> Option<Kernel> {
    let i = TABLES.iter().position(|&c| c == pack(t))?;
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        return Some(AVX2[i]);
    }
    Some(PORTABLE[i])
}

macro_rules! kernels {
    ($($i:literal),*) => {
        const PORTABLE: [Kernel; TABLES.len()] = [$(fixed::<{ TABLES[$i] }>),*];
        #[cfg(rasterops_x86)]
        const AVX2: [Kernel; TABLES.len()] = [$(|d, s| {
            // SAFETY: `kernel_for` hands these out only where the CPU has
            // AVX2.
            unsafe { fixed_avx2::<{ TABLES[$i] }>(d, s) }
        }),*];
    };
}
kernels!(0, 1, 2, 3, 4, 5, 6, 7);

fn fixed<const T: u32>(d: &mut [u8], s: &[u8]) {
    any_table(d, s, T.to_le_bytes())
}

/// The same loop compiled for AVX2 (eight pixels a step).
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn fixed_avx2<const T: u32>(d: &mut [u8], s: &[u8]) {
    any_table(d, s, T.to_le_bytes())
}

/// Each byte moves by a rotation of its pixel (`8 * (k - t[k])` bits,
/// mod 32), so the bytes that move alike share one rotate and one mask:
/// a swap of R and B is one rotation by 16, two masks and two ORs.
#[inline(always)]
fn any_table(d: &mut [u8], s: &[u8], t: [u8; 4]) {
    let mut masks = [0u32; 4];
    let mut ones = 0u32;
    for (k, &from) in t.iter().enumerate() {
        match from {
            0..=3 => masks[(k + 4 - from as usize) % 4] |= 0xff << (8 * k),
            _ => ones |= 0xff << (8 * k),
        }
    }
    for (d, s) in d.chunks_exact_mut(4).zip(s.chunks_exact(4)) {
        // One 32-bit load: built from four byte loads, the bytes would
        // stay apart and the loop would not vectorise.
        let v = u32::from_le_bytes(s.try_into().unwrap_or_default());
        let mut o = ones;
        for (r, &m) in masks.iter().enumerate() {
            o |= v.rotate_left(8 * r as u32) & m;
        }
        d.copy_from_slice(&o.to_le_bytes());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Format;
    use alloc::vec;
    use alloc::vec::Vec;

    /// Every pair of formats the plan permutes has a loop of its own:
    /// a table left out would still convert right, only slowly.
    #[test]
    fn every_permutation_of_the_formats_has_its_loop() {
        let formats = [
            Format::Xrgb8888,
            Format::Argb8888,
            Format::Bgra8888,
            Format::Rgba8888,
            Format::Rgba8888Premul,
        ];
        for s in formats {
            for d in formats {
                if let Some(t) = crate::convert::byte_permutation(s, d) {
                    if t != [0, 1, 2, 3] {
                        assert!(kernel_for(t).is_some(), "{s:?} to {d:?}: {t:?}");
                    }
                }
            }
        }
    }

    /// Each loop against the byte-by-byte rule, on every byte value.
    #[test]
    fn each_loop_moves_the_bytes_its_table_names() {
        let s: Vec<u8> = (0..=255u8).flat_map(|b| [b, b.wrapping_mul(7), !b, b ^ 0x5a]).collect();
        for &c in &TABLES {
            let t = c.to_le_bytes();
            let mut d = vec![0u8; s.len()];
            kernel_for(t).expect("a listed table")(&mut d, &s);
            for (i, px) in d.chunks_exact(4).enumerate() {
                for k in 0..4 {
                    let want = if t[k] < 4 { s[4 * i + t[k] as usize] } else { 0xff };
                    assert_eq!(px[k], want, "table {t:?} pixel {i} byte {k}");
                }
            }
        }
    }
}
