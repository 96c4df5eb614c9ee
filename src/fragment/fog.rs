//! Fog (OpenGL 1.x §3.10): `C' = f·Cs + (1 − f)·Cf`.

/// How the fog factor falls off with distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FogMode {
    /// `f = (end − z) / (end − start)`.
    Linear {
        /// Distance where fog begins.
        start: f32,
        /// Distance where fog is total.
        end: f32,
    },
    /// `f = exp(−density·z)`.
    Exp {
        /// Density.
        density: f32,
    },
    /// `f = exp(−(density·z)²)`.
    Exp2 {
        /// Density.
        density: f32,
    },
}

/// Fog state: a mode and a colour (straight RGBA8; alpha is not fogged).
///
/// ```
/// use rasterops::fragment::{Fog, FogMode};
/// let fog = Fog { mode: FogMode::Linear { start: 0.0, end: 10.0 }, color: [200, 200, 200, 255], ..Default::default() };
/// // A quarter of the way into the fog: 3/4 of the colour, 1/4 of the fog's.
/// assert_eq!(fog.factor(2.5), 0.75);
/// assert_eq!(fog.apply([0, 100, 200, 77], 2.5), [50, 125, 200, 77]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// The fall-off.
    pub mode: FogMode,
    /// The fog colour.
    pub color: [u8; 4],
    /// The fog colour as `glFog(GL_FOG_COLOR, ..)` takes it, floats
    /// (clamped to [0, 1]): when set it replaces `color`, so that a colour
    /// between two 8-bit values (0.5 grey) fogs towards exactly that.
    pub color_f32: Option<[f32; 4]>,
}

impl Default for Fog {
    /// GL's initial fog state: `GL_EXP` with density 1, colour (0, 0, 0, 0).
    fn default() -> Self {
        Fog {
            mode: FogMode::Exp { density: 1.0 },
            color: [0; 4],
            color_f32: None,
        }
    }
}

impl Fog {
    /// The factor `f` in [0, 1] at distance `z` (fragment depth or eye
    /// distance, whichever the caller feeds in); 1 means no fog.
    pub fn factor(&self, z: f32) -> f32 {
        let f = match self.mode {
            FogMode::Linear { start, end } => linear(start, end, z),
            FogMode::Exp { density } => crate::float::exp(-(density * z) as f64) as f32,
            FogMode::Exp2 { density } => {
                let t = (density * z) as f64;
                crate::float::exp(-t * t) as f32
            }
        };
        // Clamped to [0, 1] (NaN, -0 and below give 0: full fog).
        clamp_factor(f)
    }

    /// Fogs `colors` into `out`, fragment `k` at fog distance `dist[k]`:
    /// [`Fog::apply`] of each, with linear fog in a loop that vectorises.
    /// (A slice, not a closure per fragment: the factors' loop then reads
    /// the distances as vectors.)
    pub(crate) fn apply_span(&self, colors: &[[u8; 4]], dist: &[f32], out: &mut [[u8; 4]]) {
        #[cfg(rasterops_x86)]
        if matches!(self.mode, FogMode::Linear { .. }) && crate::cpu::avx2() {
            // SAFETY: the function only enables AVX2 for the compiler, and
            // the CPU has just been found to have it.
            return unsafe { self.apply_span_avx2(colors, dist, out) };
        }
        self.apply_span_any(colors, dist, out)
    }

    /// [`Fog::apply_span`] compiled for AVX2: the same operations, so the
    /// same bits, eight lanes where the baseline has four.
    #[cfg(rasterops_x86)]
    #[target_feature(enable = "avx2")]
    fn apply_span_avx2(&self, colors: &[[u8; 4]], dist: &[f32], out: &mut [[u8; 4]]) {
        self.apply_span_any(colors, dist, out)
    }

    #[inline(always)]
    fn apply_span_any(&self, colors: &[[u8; 4]], dist: &[f32], out: &mut [[u8; 4]]) {
        let FogMode::Linear { start, end } = self.mode else {
            for ((o, &c), &d) in out.iter_mut().zip(colors).zip(dist) {
                *o = self.apply(c, d);
            }
            return;
        };
        // Factors first, then the mix: two loops without branches.
        let fc = self.fog_color();
        let mut f = [0f32; 64];
        for ((out, colors), dist) in out.chunks_mut(64).zip(colors.chunks(64)).zip(dist.chunks(64)) {
            let f = &mut f[..out.len().min(colors.len()).min(dist.len())];
            if end == start {
                for (v, &d) in f.iter_mut().zip(dist) {
                    *v = clamp_factor(linear(start, end, d));
                }
            } else {
                for (v, &d) in f.iter_mut().zip(dist) {
                    *v = clamp_factor((end - d) / (end - start));
                }
            }
            for ((o, &c), &f) in out.iter_mut().zip(colors).zip(f.iter()) {
                *o = mix(c, f, fc);
            }
        }
    }

    /// Fogs one colour at distance `z`: R, G, B blend towards the fog
    /// colour, rounded to nearest; alpha is kept.
    pub fn apply(&self, c: [u8; 4], z: f32) -> [u8; 4] {
        mix(c, self.factor(z), self.fog_color())
    }

    /// The fog colour in 8-bit units (fractions where it is a float one).
    #[inline(always)]
    fn fog_color(&self) -> [f32; 4] {
        #[allow(clippy::manual_clamp)] // NaN must become 0, not stay NaN
        match self.color_f32 {
            Some(c) => c.map(|v| v.max(0.0).min(1.0) * 255.0),
            None => self.color.map(|v| v as f32),
        }
    }
}

/// `f·c + (1 − f)·fog` for R, G, B, rounded; alpha kept (`fog` in 8-bit
/// units, in [0, 255]). The colour is one word and each channel its own
/// lane expression, so that the compiler vectorises across pixels (four
/// or eight a vector; across one pixel's channels it needed shuffles in
/// and out). max/min differ from `clamp` only on NaN, which they turn
/// into 0 as the saturating `as u8` of the clamped NaN does.
#[inline(always)]
fn mix(c: [u8; 4], f: f32, fog: [f32; 4]) -> [u8; 4] {
    let w = u32::from_le_bytes(c);
    let g = 1.0 - f;
    let channel = |k: usize| {
        let x = ((w >> (8 * k)) & 0xff) as f32;
        #[allow(clippy::manual_clamp)] // NaN must become 0, not stay NaN
        let v = (f * x + g * fog[k] + 0.5).max(0.0).min(255.0);
        // SAFETY: finite and in [0, 255] (max/min above), so it truncates
        // to an i32 without overflow: the conversion `as` makes, minus
        // the range checks that keep it from vectorising.
        // tests/suite/fragment_program.rs drives it with NaN, infinite and
        // huge fog distances and parameters.
        (unsafe { v.to_int_unchecked::<i32>() }) as u32
    };
    (channel(0) | channel(1) << 8 | channel(2) << 16 | (w & 0xff00_0000)).to_le_bytes()
}

/// e^x without std, by range reduction, for the fog factor: above zero
/// (a negative distance, or a negative density) the factor is clamped to 1
/// anyway (GL clamps f to [0, 1]), so e^x for x ≥ 0 answers 1 and never
/// reaches the exponent arithmetic that would overflow.
/// GL's linear fog factor before the clamp; a zero-length range is a step
/// at `end`.
#[inline(always)]
fn linear(start: f32, end: f32, z: f32) -> f32 {
    if end == start {
        if z < end {
            1.0
        } else {
            0.0
        }
    } else {
        (end - z) / (end - start)
    }
}

/// The factor clamped to [0, 1], NaN and −0 to +0.
#[inline(always)]
fn clamp_factor(f: f32) -> f32 {
    if f > 0.0 {
        f.min(1.0)
    } else {
        0.0
    }
}
