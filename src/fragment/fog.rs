//! Fog (the lecture; OpenGL 1.x §3.10): `C' = f·Cs + (1 − f)·Cf`.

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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// The fall-off.
    pub mode: FogMode,
    /// The fog colour.
    pub color: [u8; 4],
}

impl Fog {
    /// The factor `f` in [0, 1] at distance `z` (fragment depth or eye
    /// distance, whichever the caller feeds in); 1 means no fog.
    pub fn factor(&self, z: f32) -> f32 {
        let f = match self.mode {
            FogMode::Linear { start, end } => {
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
            FogMode::Exp { density } => exp(-(density * z) as f64) as f32,
            FogMode::Exp2 { density } => {
                let t = (density * z) as f64;
                exp(-t * t) as f32
            }
        };
        // Clamped to [0, 1] (NaN, -0 and below give 0: full fog).
        if f > 0.0 {
            f.min(1.0)
        } else {
            0.0
        }
    }

    /// Fogs one colour at distance `z`: R, G, B blend towards the fog
    /// colour, rounded to nearest; alpha is kept.
    pub fn apply(&self, c: [u8; 4], z: f32) -> [u8; 4] {
        let f = self.factor(z);
        let mix = |s: u8, k: u8| (f * s as f32 + (1.0 - f) * k as f32 + 0.5).clamp(0.0, 255.0) as u8;
        [
            mix(c[0], self.color[0]),
            mix(c[1], self.color[1]),
            mix(c[2], self.color[2]),
            c[3],
        ]
    }
}

/// e^x without std, by range reduction, for the fog factor: above zero
/// (a negative distance, or a negative density) the factor is clamped to 1
/// anyway (GL clamps f to [0, 1]), so e^x for x ≥ 0 answers 1 and never
/// reaches the exponent arithmetic that would overflow.
fn exp(x: f64) -> f64 {
    if x < -745.0 {
        return 0.0;
    }
    if x >= 0.0 {
        return 1.0;
    }
    if x.is_nan() {
        return x;
    }
    let y = x / core::f64::consts::LN_2;
    let i = floor(y);
    let f = (y - i) * core::f64::consts::LN_2;
    let (mut term, mut sum, mut n) = (1.0, 1.0, 1.0);
    while n < 30.0 {
        term *= f / n;
        sum += term;
        n += 1.0;
    }
    let e = i as i64 + 1023;
    if e <= 0 {
        return 0.0;
    }
    sum * f64::from_bits((e as u64) << 52)
}

/// `x.floor()` without std, for |x| < 2^63.
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}
