//! The raster layer's instruction-set choices, the only place in it that
//! asks the CPU: its loops compiled for AVX2 where the CPU has it (4
//! lanes of f64 where the baseline has 2: the same operations, so the same
//! bits), the portable build everywhere else.

use super::setup::Setup;
use super::shaders::Textured;
use super::{SpanIn, SpanOut};

/// [`Setup::depth_row`]: the window depths of a row's pixels.
#[inline(always)]
pub(super) fn depth_row<const N: usize>(setup: &Setup<N>, y: f64, x0: u32, out: &mut [f32]) {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        // SAFETY: the function only enables AVX2 for the compiler, and the
        // CPU has just been found to have it.
        return unsafe { depth_row_avx2(setup, y, x0, out) };
    }
    setup.depth_row_any(y, x0, out)
}

#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn depth_row_avx2<const N: usize>(setup: &Setup<N>, y: f64, x0: u32, out: &mut [f32]) {
    setup.depth_row_any(y, x0, out)
}

/// The textured shader's span: with the automatic mode's LOD model
/// ([`SpanIn::lod_line`]) compiled apart, so that the other modes pay
/// nothing for it (the exact path paid 3.5 instructions a pixel on the
/// tunnel for its branches).
#[inline(always)]
pub(super) fn shade_textured<const N: usize>(t: &mut Textured<'_>, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        // SAFETY: the functions only enable AVX2 for the compiler, and the
        // CPU has just been found to have it.
        return unsafe {
            if t.line.is_some() {
                shade_avx2::<N, true>(t, span, out)
            } else {
                shade_avx2::<N, false>(t, span, out)
            }
        };
    }
    if t.line.is_some() {
        t.shade_any::<N, true>(span, out)
    } else {
        t.shade_any::<N, false>(span, out)
    }
}

#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
fn shade_avx2<const N: usize, const MODEL: bool>(t: &mut Textured<'_>, span: &SpanIn<'_, N>, out: &mut SpanOut<'_>) {
    t.shade_any::<N, MODEL>(span, out)
}
