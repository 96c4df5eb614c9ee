//! The per-fragment reference path of a program (`process_fragment` in
//! `fragment/mod.rs`, a fragment at a time): indexed targets use it, and
//! tests compare the compiled loops against it.

use super::super::depth::DepthRows;
use super::super::{process_fragment, Fragment, Span};
use super::*;
use crate::{Rect, StorageMut, Surface};

impl SpanProgram {
    /// The reference of [`SpanProgram::run_ms`]: `process_fragment` per
    /// covered sample.
    pub(super) fn run_ms_reference<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        mut depth_stencil: Option<&mut DepthRows<'_>>,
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
                let fragment = Fragment {
                    x: x * samples + s as u32,
                    y,
                    z: zs,
                    color: src,
                    front_facing: span.front_facing,
                };
                let ds = depth_stencil.as_deref_mut().zip(ds_index);
                process_fragment(color, ds, fragment, &self.state, self.ctx.raw_mask);
            }
        }
    }

    /// The reference: `process_fragment` one fragment at a time.
    pub(super) fn run_reference<C: StorageMut>(
        &self,
        color: &mut Surface<C>,
        mut depth_stencil: Option<&mut DepthRows<'_>>,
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
            let fragment = Fragment {
                x,
                y,
                z,
                color: src,
                front_facing: span.front_facing,
            };
            process_fragment(color, ds, fragment, &self.state, self.ctx.raw_mask);
        }
    }
}
