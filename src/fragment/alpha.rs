//! The alpha test (`glAlphaFunc` of GL's compatibility profile, 4.6
//! §17.3.4; Direct3D 9's `D3DRS_ALPHAFUNC`): a fragment whose alpha fails
//! the comparison with a reference value is discarded before the stencil
//! and depth tests see it. The rule is [`AlphaTest::passes`]; the
//! compiled program looks each fragment's verdict up in a table made from
//! that rule once per draw ([`AlphaTest::table`]), so both paths give the
//! same bits.

use super::CompareFunc;

/// The alpha test: the fragment's alpha compared with `reference`.
///
/// ```
/// use rasterops::fragment::{AlphaTest, CompareFunc};
/// let half = AlphaTest { func: CompareFunc::Greater, reference: 0.5 };
/// assert!(half.passes(128) && !half.passes(127));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaTest {
    /// Passes when `alpha func reference` holds.
    pub func: CompareFunc,
    /// Clamped to [0, 1] as GL clamps it (NaN reads 0).
    pub reference: f32,
}

impl AlphaTest {
    /// Whether a fragment of alpha `a` (in 1/255) passes: `a / 255`
    /// against the clamped reference, in `f32`, as GL compares them.
    pub fn passes(&self, a: u8) -> bool {
        let reference = if self.reference.is_nan() {
            0.0
        } else {
            self.reference.clamp(0.0, 1.0)
        };
        self.func.test(a as f32 / 255.0, reference)
    }

    /// The verdict for every alpha as a live mask (all ones: passes).
    pub(crate) fn table(&self) -> [u32; 256] {
        core::array::from_fn(|a| if self.passes(a as u8) { u32::MAX } else { 0 })
    }
}

/// The alpha test over one chunk: `live[i]` cleared where `colors[i]`
/// fails (`all_live`: `live` holds no mask yet, every fragment lives);
/// returns how many stay live.
#[inline(always)]
pub(crate) fn alpha_span(table: &[u32; 256], colors: &[[u8; 4]], live: &mut [u32], all_live: bool) -> usize {
    let mut count = 0u32;
    for (l, c) in live.iter_mut().zip(colors) {
        let pass = table[c[3] as usize];
        *l = if all_live { pass } else { *l & pass };
        count += *l & 1;
    }
    count as usize
}
