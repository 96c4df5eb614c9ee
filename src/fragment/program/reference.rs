//! The per-fragment reference path of a program (`process_fragment` in
//! `fragment/mod.rs`, a fragment at a time): indexed targets use it, and
//! tests compare the compiled loops against it.

use super::super::{DepthStencil, Span};
use super::*;
use crate::{Rect, StorageMut, Surface};

impl SpanProgram {
    /// The reference of [`SpanProgram::run_ms`]: `process_fragment` per
    /// covered sample.
    pub(super) fn run_ms_reference(
        &self,
        color: &mut Surface<alloc::vec::Vec<u8>>,
        mut depth_stencil: Option<&mut DepthStencil>,
        span: &Span<'_>,
        row: Rect,
        pos: &[(f32, f32)],
        all: u16,
    ) {
        let y = row.y as u32;
        let samples = pos.len() as u32;
        for x in row.x as u32..row.right() as u32 {
            let i = (x as i64 - span.x as i64) as usize;
            let mut cov = span.coverage.and_then(|c| c.get(i)).copied().unwrap_or(all) & all;
            if self.state.alpha_to_coverage {
                cov &= crate::fragment::msaa::coverage_of_alpha(span.color[i][3], samples, x, y);
            }
            if cov == 0 {
                continue;
            }
            let (z, src) = span.depth_and_color(i, self.state.fog.as_ref());
            for (s, &(sx, sy)) in pos.iter().enumerate() {
                if cov >> s & 1 == 0 {
                    continue;
                }
                let zs = z + span.depth_slope[0] * (sx - 0.5) + span.depth_slope[1] * (sy - 0.5);
                let ds_index = depth_stencil.as_deref().map(|d| d.index(x, y, s as u32));
                crate::fragment::process_fragment(
                    color,
                    depth_stencil.as_deref_mut().zip(ds_index),
                    x * samples + s as u32,
                    y,
                    zs,
                    src,
                    span.front_facing,
                    &self.state,
                    self.ctx.raw_mask,
                );
            }
        }
    }

    /// Stages 2 to 4 over `live.len()` fragments that lie side by side in
    /// the colour row and in the plane: the first at column `x` of row `y`
    /// and at plane index `ds_start`. `fog`, if any, writes the fogged
    /// colours of `colors` into its argument; it runs only if a fragment
    /// survives the tests.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn stages<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        ds: Option<&mut DepthStencil>,
        (x, y, ds_start): (u32, u32, usize),
        colors: &[[u8; 4]],
        fog: Option<impl FnOnce(&mut [[u8; 4]])>,
        fogged: &mut [[u8; 4]; CHUNK],
        z: &[f32],
        live: &mut [u32],
        mut all_live: bool,
        face: &Face,
    ) {
        let n = live.len();
        // 2. Stencil and depth tests.
        if let (Some(test), Some(ds)) = (self.tests, ds) {
            let start = ds_start - ds.index(0, y, 0);
            let (words, stencil) = ds.row_mut(y);
            let words = words.get_mut(start..start + n).unwrap_or(&mut []);
            let stencil = stencil.get_mut(start..start + n).unwrap_or(&mut []);
            // SAFETY: `test` is a baseline loop or an AVX2 twin that `new`
            // picked only on a CPU with AVX2.
            let count = unsafe { test(words, stencil, z, live, face) };
            all_live = count == n;
            if count == 0 {
                return;
            }
        }
        // 3. Fog, 4. colour.
        let Some(write) = self.color else {
            return;
        };
        let src = match fog {
            Some(fog) => {
                fog(&mut fogged[..n]);
                &fogged[..n]
            }
            None => colors,
        };
        if let Some(dst) = self.pixels(color, x, y, n) {
            // SAFETY: as for `test`.
            unsafe { write(dst, src, (!all_live).then_some(live), x, y, &self.ctx) };
        }
    }

    /// The reference: `process_fragment` one fragment at a time.
    pub(super) fn run_reference<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        mut depth_stencil: Option<&mut DepthStencil>,
        span: &Span<'_>,
        row: Rect,
    ) {
        let y = row.y as u32;
        for x in row.x as u32..row.right() as u32 {
            let i = (x as i64 - span.x as i64) as usize;
            if span.coverage.and_then(|c| c.get(i)).is_some_and(|&m| m & 1 == 0) {
                continue;
            }
            let (z, src) = span.depth_and_color(i, self.state.fog.as_ref());
            let ds = depth_stencil.as_deref_mut().map(|d| {
                let idx = d.index(x, y, 0);
                (d, idx)
            });
            crate::fragment::process_fragment(
                color,
                ds,
                x,
                y,
                z,
                src,
                span.front_facing,
                &self.state,
                self.ctx.raw_mask,
            );
        }
    }
}
