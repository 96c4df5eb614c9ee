//! Stage 2, the stencil and depth tests: the stencil ops as selection
//! masks, the depth formats as [`DepthKind`]s, one loop per format,
//! compare function and write flag, and its AVX2 twin.

use super::super::{DepthFormat, StencilFace, StencilOp};
use super::*;

/// A stencil op as masks that pick its result among the candidates
/// (all ones for the op's own candidate, zero for the others), so that a
/// loop applies any op without branching on it.
#[derive(Clone, Copy)]
pub(super) struct OpSelect {
    keep: u32,
    replace: u32,
    incr: u32,
    incr_wrap: u32,
    decr: u32,
    decr_wrap: u32,
    invert: u32,
}

impl OpSelect {
    const NONE: OpSelect = OpSelect {
        keep: 0,
        replace: 0,
        incr: 0,
        incr_wrap: 0,
        decr: 0,
        decr_wrap: 0,
        invert: 0,
    };

    pub(super) fn new(op: StencilOp) -> Self {
        let m = |o: StencilOp| if op == o { u32::MAX } else { 0 };
        OpSelect {
            keep: m(StencilOp::Keep),
            replace: m(StencilOp::Replace),
            incr: m(StencilOp::Incr),
            incr_wrap: m(StencilOp::IncrWrap),
            decr: m(StencilOp::Decr),
            decr_wrap: m(StencilOp::DecrWrap),
            invert: m(StencilOp::Invert),
        }
    }

    /// [`StencilOp::apply`] of stored `s` with reference `r` (both < 256).
    #[inline(always)]
    fn apply(&self, s: u32, r: u32) -> u32 {
        (s & self.keep)
            | (r & self.replace)
            | ((s + (s != 255) as u32) & self.incr)
            | ((s + 1) & 0xff & self.incr_wrap)
            | ((s - (s != 0) as u32) & self.decr)
            | (s.wrapping_sub(1) & 0xff & self.decr_wrap)
            | (!s & 0xff & self.invert)
        // Zero is no candidate: all masks zero.
    }
}

/// A stencil face for the tests loop: [`StencilFace::test`] as masks over
/// the three orderings (every compare function is a union of <, =, >),
/// and its three ops.
#[derive(Clone)]
pub(super) struct Face {
    /// `reference & read_mask`, the incoming value of the test.
    incoming: u32,
    read_mask: u32,
    reference: u32,
    write_mask: u32,
    less: u32,
    equal: u32,
    greater: u32,
    fail: OpSelect,
    depth_fail: OpSelect,
    pass: OpSelect,
}

impl Face {
    pub(super) fn new(f: &StencilFace) -> Self {
        let passes = |stored: u8, incoming: u8| if f.func.test(incoming, stored) { u32::MAX } else { 0 };
        Face {
            incoming: (f.reference & f.read_mask) as u32,
            read_mask: f.read_mask as u32,
            reference: f.reference as u32,
            write_mask: f.write_mask as u32,
            // The function's verdict on each ordering of incoming and stored.
            less: passes(1, 0),
            equal: passes(0, 0),
            greater: passes(0, 1),
            fail: OpSelect::new(f.fail),
            depth_fail: OpSelect::new(f.depth_fail),
            pass: OpSelect::new(f.pass),
        }
    }

    /// Whether stored value `s` passes the test.
    #[inline(always)]
    fn test(&self, s: u32) -> bool {
        let (a, b) = (self.incoming, s & self.read_mask);
        let m = |c: bool| 0u32.wrapping_sub(c as u32);
        (m(a < b) & self.less | m(a == b) & self.equal | m(a > b) & self.greater) != 0
    }

    /// The stored value after `op`, through the write mask.
    #[inline(always)]
    fn update(&self, s: u32, op: &OpSelect) -> u32 {
        (op.apply(s, self.reference) & self.write_mask) | (s & !self.write_mask)
    }
}

/// The face of a program without stencil test (never read).
pub(super) static NO_FACE: Face = Face {
    incoming: 0,
    read_mask: 0,
    reference: 0,
    write_mask: 0,
    less: 0,
    equal: 0,
    greater: 0,
    fail: OpSelect::NONE,
    depth_fail: OpSelect::NONE,
    pass: OpSelect::NONE,
};

/// A depth format as the tests see it: the quantised fragment depth, the
/// key it is compared as, and where it sits in the plane's word.
pub(super) trait DepthKind {
    type Key: PartialOrd + Copy;
    /// False for "no depth test" (stencil only).
    const ON: bool;
    fn quantize(z: f32) -> u32;
    fn key(q: u32) -> Self::Key;
    fn stored(word: u32) -> Self::Key;
    fn store(word: u32, q: u32) -> u32;
}

/// As [`DepthFormat::quantize`]: NaN reads 0, then clamped to [0, 1].
#[inline(always)]
pub(super) fn clamp01(z: f32) -> f32 {
    if z.is_nan() {
        0.0
    } else {
        z.clamp(0.0, 1.0)
    }
}

/// [`DepthFormat::quantize`] of a unorm format with `M` = 2^n − 1:
/// `floor(z·M + 0.5)`, computed so that it vectorises. `z·M` is exact in
/// f64 (24 × 24 bits), and adding 2^52 rounds it to the nearest integer in
/// the low mantissa bits; that equals `floor(z·M + 0.5)` except on a tie
/// with an even lower neighbour, and the only tie in [0, 1] is z = ½
/// (z·M = k + ½ needs z = j/2 with j odd, since M is odd), where k =
/// (M − 1)/2 is odd. Tested against `quantize` over every f32 in [0, 1].
#[inline(always)]
pub(super) fn unorm<const M: u32>(z: f32) -> u32 {
    (clamp01(z) as f64 * M as f64 + 4_503_599_627_370_496.0).to_bits() as u32
}

pub(super) struct NoDepth;
pub(super) struct D16;
pub(super) struct D24;
pub(super) struct D32F;

impl DepthKind for NoDepth {
    type Key = u32;
    const ON: bool = false;
    fn quantize(_: f32) -> u32 {
        0
    }
    fn key(q: u32) -> u32 {
        q
    }
    fn stored(_: u32) -> u32 {
        0
    }
    fn store(word: u32, _: u32) -> u32 {
        word
    }
}

impl DepthKind for D16 {
    type Key = u32;
    const ON: bool = true;
    #[inline(always)]
    fn quantize(z: f32) -> u32 {
        unorm::<65535>(z)
    }
    #[inline(always)]
    fn key(q: u32) -> u32 {
        q
    }
    #[inline(always)]
    fn stored(word: u32) -> u32 {
        word
    }
    #[inline(always)]
    fn store(_: u32, q: u32) -> u32 {
        q
    }
}

impl DepthKind for D24 {
    type Key = u32;
    const ON: bool = true;
    #[inline(always)]
    fn quantize(z: f32) -> u32 {
        unorm::<16_777_215>(z)
    }
    #[inline(always)]
    fn key(q: u32) -> u32 {
        q
    }
    #[inline(always)]
    fn stored(word: u32) -> u32 {
        word >> 8
    }
    #[inline(always)]
    fn store(word: u32, q: u32) -> u32 {
        q << 8 | (word & 0xff)
    }
}

impl DepthKind for D32F {
    type Key = f32;
    const ON: bool = true;
    #[inline(always)]
    fn quantize(z: f32) -> u32 {
        clamp01(z).to_bits()
    }
    #[inline(always)]
    fn key(q: u32) -> f32 {
        f32::from_bits(q)
    }
    #[inline(always)]
    fn stored(word: u32) -> f32 {
        f32::from_bits(word)
    }
    #[inline(always)]
    fn store(_: u32, q: u32) -> u32 {
        q
    }
}

/// [`crate::fragment::CompareFunc::test`] with the function known at compile time
/// (`F` is its discriminant).
#[inline(always)]
pub(super) fn compare<const F: u8, T: PartialOrd>(incoming: T, stored: T) -> bool {
    match F {
        0 => false,
        1 => incoming < stored,
        2 => incoming == stored,
        3 => incoming <= stored,
        4 => incoming > stored,
        5 => incoming != stored,
        6 => incoming >= stored,
        _ => true,
    }
}

/// Where the stencil lives: nowhere, in the word's low byte (D24S8), or
/// in separate bytes.
pub(super) const ST_NONE: u8 = 0;
pub(super) const ST_WORD: u8 = 1;
pub(super) const ST_BYTES: u8 = 2;

/// [`tests`] compiled for AVX2.
#[cfg(rasterops_x86)]
#[target_feature(enable = "avx2")]
pub(super) fn tests_avx2<D: DepthKind, const F: u8, const WRITE: bool, const ST: u8>(
    words: &mut [u32],
    stencil: &mut [u8],
    z: &[f32],
    live: &mut [u32],
    face: &Face,
) -> usize {
    tests::<D, F, WRITE, ST>(words, stencil, z, live, face)
}

/// Stencil test, depth test, then the updates, in GL's order (§17.3.3,
/// §17.3.4), for each live fragment.
#[inline(always)]
pub(super) fn tests<D: DepthKind, const F: u8, const WRITE: bool, const ST: u8>(
    words: &mut [u32],
    stencil: &mut [u8],
    z: &[f32],
    live: &mut [u32],
    face: &Face,
) -> usize {
    let n = live.len();
    if (D::ON || ST == ST_WORD) && words.len() < n || ST == ST_BYTES && stencil.len() < n || z.len() < n {
        return n;
    }
    // A stencil plane is mostly flat (cleared, or one mask value per
    // region): where every stored value of the chunk is the same, the test
    // and the three outcomes are computed once.
    if ST != ST_NONE {
        let s0 = match ST {
            ST_WORD => words[0] & 0xff,
            _ => stencil[0] as u32,
        };
        let flat = match ST {
            ST_WORD => words[..n].iter().fold(true, |f, &w| f & (w & 0xff == s0)),
            _ => stencil[..n].iter().fold(true, |f, &v| f & (v as u32 == s0)),
        };
        if flat {
            let once = [
                face.test(s0) as u32,
                face.update(s0, &face.fail),
                face.update(s0, &face.depth_fail),
                face.update(s0, &face.pass),
            ];
            return tests_loop::<D, F, WRITE, ST, true>(words, stencil, z, live, face, once);
        }
    }
    tests_loop::<D, F, WRITE, ST, false>(words, stencil, z, live, face, [0; 4])
}

/// The loop of [`tests`]; with `FLAT`, every stored stencil value is the
/// same and `once` holds its test result and its fail, depth-fail and
/// pass outcomes.
#[inline(always)]
pub(super) fn tests_loop<D: DepthKind, const F: u8, const WRITE: bool, const ST: u8, const FLAT: bool>(
    words: &mut [u32],
    stencil: &mut [u8],
    z: &[f32],
    live: &mut [u32],
    face: &Face,
    once: [u32; 4],
) -> usize {
    let n = live.len();
    let mut count = 0u32;
    for i in 0..n {
        let w = if D::ON || ST == ST_WORD { words[i] } else { 0 };
        let s = match ST {
            ST_WORD => w & 0xff,
            ST_BYTES => stencil[i] as u32,
            _ => 0,
        };
        let alive = live[i] != 0;
        let s_pass = ST == ST_NONE || if FLAT { once[0] != 0 } else { face.test(s) };
        let q = D::quantize(z[i]);
        let z_pass = !D::ON || compare::<F, D::Key>(D::key(q), D::stored(w));
        let pass = alive & s_pass & z_pass;
        let mut nw = w;
        if D::ON && WRITE && pass {
            nw = D::store(nw, q);
        }
        if ST != ST_NONE {
            // All three outcomes, then a select: no branch on the data.
            let (on_fail, on_zfail, on_pass) = if FLAT {
                (once[1], once[2], once[3])
            } else {
                (
                    face.update(s, &face.fail),
                    face.update(s, &face.depth_fail),
                    face.update(s, &face.pass),
                )
            };
            let t = if z_pass { on_pass } else { on_zfail };
            let t = if s_pass { t } else { on_fail };
            let ns = if alive { t } else { s };
            if ST == ST_WORD {
                nw = (nw & !0xff) | ns;
            } else {
                stencil[i] = ns as u8;
            }
        }
        // A read-only depth test stores no word back.
        if D::ON && WRITE || ST == ST_WORD {
            words[i] = nw;
        }
        live[i] = if pass { LIVE } else { 0 };
        // In 32 bits: a chunk is at most `CHUNK` fragments, and 64-bit
        // lanes would halve the vector.
        count += pass as u32;
    }
    count as usize
}

/// The tests loop for a plane format, an optional depth test and stencil.
pub(super) fn pick_tests(
    df: DepthFormat,
    depth: Option<crate::fragment::DepthState>,
    stencil: bool,
    avx2: bool,
) -> Option<TestFn> {
    let st = match (stencil, df) {
        (false, _) => ST_NONE,
        (true, DepthFormat::D24S8) => ST_WORD,
        (true, _) => ST_BYTES,
    };
    macro_rules! by_func {
        ($d:ty, $write:literal, $st:expr, $func:expr) => {
            match $func as u8 {
                0 => by_func!(@st $d, 0, $write, $st),
                1 => by_func!(@st $d, 1, $write, $st),
                2 => by_func!(@st $d, 2, $write, $st),
                3 => by_func!(@st $d, 3, $write, $st),
                4 => by_func!(@st $d, 4, $write, $st),
                5 => by_func!(@st $d, 5, $write, $st),
                6 => by_func!(@st $d, 6, $write, $st),
                _ => by_func!(@st $d, 7, $write, $st),
            }
        };
        (@st $d:ty, $f:literal, $write:literal, $st:expr) => {
            match $st {
                ST_NONE => twin!(avx2, tests, tests_avx2, [$d, $f, $write, ST_NONE], TestFn),
                ST_WORD => twin!(avx2, tests, tests_avx2, [$d, $f, $write, ST_WORD], TestFn),
                _ => twin!(avx2, tests, tests_avx2, [$d, $f, $write, ST_BYTES], TestFn),
            }
        };
    }
    macro_rules! by_write {
        ($d:ty, $depth:expr) => {
            if $depth.write {
                by_func!($d, true, st, $depth.func)
            } else {
                by_func!($d, false, st, $depth.func)
            }
        };
    }
    Some(match (depth, df) {
        (None, _) if st == ST_NONE => return None,
        (None, _) => match st {
            ST_WORD => twin!(avx2, tests, tests_avx2, [NoDepth, 7, false, ST_WORD], TestFn),
            _ => twin!(avx2, tests, tests_avx2, [NoDepth, 7, false, ST_BYTES], TestFn),
        },
        (Some(d), DepthFormat::D16) => by_write!(D16, d),
        (Some(d), DepthFormat::D24S8) => by_write!(D24, d),
        (Some(d), DepthFormat::D32F) => by_write!(D32F, d),
        // S8 has no depth: `depth` was filtered out by the caller.
        (Some(_), DepthFormat::S8) => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `unorm` against `DepthFormat::quantize` on every f32 in [0, 1]
    /// (every 61st in debug builds), and on the values around the ties.
    #[test]
    fn unorm_depth_equals_quantize() {
        let step = if cfg!(debug_assertions) { 61 } else { 1 };
        let one = 1.0f32.to_bits();
        let check = |bits: u32| {
            let z = f32::from_bits(bits);
            assert_eq!(
                crate::fragment::DepthValue::Unorm(unorm::<65535>(z)),
                DepthFormat::D16.quantize(z),
                "D16 at {z}"
            );
            assert_eq!(
                crate::fragment::DepthValue::Unorm(unorm::<16_777_215>(z)),
                DepthFormat::D24S8.quantize(z),
                "D24 at {z}"
            );
        };
        for bits in (0..=one).step_by(step) {
            check(bits);
        }
        for z in [0.5f32, 1.0, 0.0, -0.0, f32::NAN, -1.0, 2.0, f32::INFINITY] {
            for d in 0..4u32 {
                check(z.to_bits().wrapping_add(d));
                check(z.to_bits().wrapping_sub(d));
            }
        }
    }
}
