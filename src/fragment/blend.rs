//! Blending (OpenGL 4.6 §17.3.6) for 8-bit unorm channels, exactly.
//!
//! Every factor of GL is a multiple of 1/255 on an 8-bit target, so
//! `Cs·Fs ± Cd·Fd` scaled by 255 is the integer `N = cs·fs ± cd·fd` over
//! 255, and the correctly rounded result is `round(N / 255)`. `N / 255`
//! never lies exactly halfway between two integers (255 is odd), so the
//! integer `(N + 127) / 255` *is* the real-number formula rounded to
//! nearest, bit for bit: no per-term fixed-point shortcut, no off-by-one.
//!
//! Alpha: the state is GL's, and GL does not know whether colours are
//! premultiplied. Premultiplied source-over is `(One, OneMinusSrcAlpha)`,
//! straight source-over is `(SrcAlpha, OneMinusSrcAlpha)`; see
//! [`BlendState::premultiplied_over`] and [`BlendState::straight_over`].
//! Channels are blended as stored: a premultiplied surface stays
//! premultiplied.
//!
//! Targets narrower than 8 bits per channel (RGB565, XRGB1555) are widened
//! to 8 bits by bit replication, blended as above, and narrowed by rounding
//! to nearest (or ordered dithering): exact at 8-bit precision, not at the
//! format's own precision.

/// A blend equation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BlendEquation {
    /// `Cs·Fs + Cd·Fd`.
    Add,
    /// `Cs·Fs − Cd·Fd`.
    Subtract,
    /// `Cd·Fd − Cs·Fs`.
    ReverseSubtract,
    /// `min(Cs, Cd)` (factors ignored, as in GL).
    Min,
    /// `max(Cs, Cd)` (factors ignored).
    Max,
}

impl BlendEquation {
    /// All five.
    pub const ALL: [BlendEquation; 5] = [
        BlendEquation::Add,
        BlendEquation::Subtract,
        BlendEquation::ReverseSubtract,
        BlendEquation::Min,
        BlendEquation::Max,
    ];
}

/// A blend factor (GL's, without the dual-source ones).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
#[non_exhaustive]
pub enum BlendFactor {
    Zero,
    One,
    SrcColor,
    OneMinusSrcColor,
    DstColor,
    OneMinusDstColor,
    SrcAlpha,
    OneMinusSrcAlpha,
    DstAlpha,
    OneMinusDstAlpha,
    ConstantColor,
    OneMinusConstantColor,
    ConstantAlpha,
    OneMinusConstantAlpha,
    /// `min(As, 1 − Ad)` for colour, 1 for alpha.
    SrcAlphaSaturate,
}

impl BlendFactor {
    /// All fifteen.
    pub const ALL: [BlendFactor; 15] = [
        BlendFactor::Zero,
        BlendFactor::One,
        BlendFactor::SrcColor,
        BlendFactor::OneMinusSrcColor,
        BlendFactor::DstColor,
        BlendFactor::OneMinusDstColor,
        BlendFactor::SrcAlpha,
        BlendFactor::OneMinusSrcAlpha,
        BlendFactor::DstAlpha,
        BlendFactor::OneMinusDstAlpha,
        BlendFactor::ConstantColor,
        BlendFactor::OneMinusConstantColor,
        BlendFactor::ConstantAlpha,
        BlendFactor::OneMinusConstantAlpha,
        BlendFactor::SrcAlphaSaturate,
    ];

    /// The factor for channel `c` (0..4 = R, G, B, A) times 255, from the
    /// source colour `s`, the destination `d` and the constant colour `k`;
    /// `None` for a channel past alpha.
    ///
    /// ```
    /// use rasterops::fragment::BlendFactor;
    /// let (s, d, k) = ([10, 20, 30, 40], [0, 0, 0, 200], [0; 4]);
    /// assert_eq!(BlendFactor::OneMinusSrcAlpha.value(0, s, d, k), Some(215));
    /// assert_eq!(BlendFactor::SrcAlphaSaturate.value(0, s, d, k), Some(40));
    /// assert_eq!(BlendFactor::One.value(4, s, d, k), None);
    /// ```
    #[inline(always)]
    pub fn value(self, c: usize, s: [u8; 4], d: [u8; 4], k: [u8; 4]) -> Option<u32> {
        (c < 4).then(|| self.value8(c, s, d, k))
    }

    /// [`BlendFactor::value`] for `c < 4`.
    #[inline(always)]
    fn value8(self, c: usize, s: [u8; 4], d: [u8; 4], k: [u8; 4]) -> u32 {
        self.eval(c, s.map(u32::from), d.map(u32::from), k.map(u32::from), 255)
    }

    /// The factor in any unit where `one` is 1 (255 for 8-bit integers,
    /// 1.0 for linear floats): the one table of GL's factors.
    #[inline(always)]
    fn eval<T: Copy + Default + PartialOrd + core::ops::Sub<Output = T>>(
        self,
        c: usize,
        s: [T; 4],
        d: [T; 4],
        k: [T; 4],
        one: T,
    ) -> T {
        let min = |a: T, b: T| if b < a { b } else { a };
        let zero = T::default();
        match self {
            BlendFactor::Zero => zero,
            BlendFactor::One => one,
            BlendFactor::SrcColor => s[c],
            BlendFactor::OneMinusSrcColor => one - s[c],
            BlendFactor::DstColor => d[c],
            BlendFactor::OneMinusDstColor => one - d[c],
            BlendFactor::SrcAlpha => s[3],
            BlendFactor::OneMinusSrcAlpha => one - s[3],
            BlendFactor::DstAlpha => d[3],
            BlendFactor::OneMinusDstAlpha => one - d[3],
            BlendFactor::ConstantColor => k[c],
            BlendFactor::OneMinusConstantColor => one - k[c],
            BlendFactor::ConstantAlpha => k[3],
            BlendFactor::OneMinusConstantAlpha => one - k[3],
            BlendFactor::SrcAlphaSaturate => {
                if c == 3 {
                    one
                } else {
                    min(s[3], one - d[3])
                }
            }
        }
    }
}

/// Blend state: separate equations and factors for colour and alpha, a
/// constant colour, and the sRGB option.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlendState {
    /// Equation for R, G, B.
    pub color_eq: BlendEquation,
    /// Equation for A.
    pub alpha_eq: BlendEquation,
    /// Source factor for R, G, B.
    pub src_color: BlendFactor,
    /// Destination factor for R, G, B.
    pub dst_color: BlendFactor,
    /// Source factor for A.
    pub src_alpha: BlendFactor,
    /// Destination factor for A.
    pub dst_alpha: BlendFactor,
    /// `glBlendColor`, as RGBA8.
    pub constant: [u8; 4],
    /// `glBlendColor` as floats (clamped to [0, 1]), for constants that no
    /// 8-bit value holds (0.5 among them). When set it replaces
    /// `constant`, and the blend is computed in f32 and rounded to nearest
    /// once, as GL describes blending ("as if in floating point"); `None`
    /// (the default) keeps the exact 8-bit arithmetic.
    ///
    /// ```
    /// use rasterops::fragment::{BlendEquation, BlendFactor, BlendState};
    /// // An even mix of two colours: 0.5 has no 8-bit value (128 would give
    /// // 151 here, 127 gives 149).
    /// let mut b = BlendState::new(BlendEquation::Add, BlendFactor::ConstantColor, BlendFactor::ConstantColor);
    /// b.constant_f32 = Some([0.5; 4]);
    /// assert_eq!(b.apply([200; 4], [100; 4]), [150; 4]);
    /// b.constant_f32 = None;
    /// b.constant = [128; 4];
    /// assert_eq!(b.apply([200; 4], [100; 4]), [151; 4]);
    /// ```
    pub constant_f32: Option<[f32; 4]>,
    /// Decode source and destination R, G, B from sRGB to linear light
    /// before blending and encode after (alpha stays linear), as
    /// `GL_FRAMEBUFFER_SRGB` does. Computed in f32; the encoded result is
    /// rounded to nearest.
    pub srgb: bool,
}

impl BlendState {
    /// `(One, OneMinusSrcAlpha)` for all channels: source-over for
    /// premultiplied colours (tiny-skia's `SourceOver`).
    pub const fn premultiplied_over() -> Self {
        BlendState::new(BlendEquation::Add, BlendFactor::One, BlendFactor::OneMinusSrcAlpha)
    }

    /// `(SrcAlpha, OneMinusSrcAlpha)` for colour, `(One, OneMinusSrcAlpha)`
    /// for alpha: source-over for straight colours.
    pub const fn straight_over() -> Self {
        let mut s = BlendState::new(BlendEquation::Add, BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
        s.src_alpha = BlendFactor::One;
        s
    }

    /// One equation and one factor pair for all four channels.
    pub const fn new(eq: BlendEquation, src: BlendFactor, dst: BlendFactor) -> Self {
        BlendState {
            color_eq: eq,
            alpha_eq: eq,
            src_color: src,
            dst_color: dst,
            src_alpha: src,
            dst_alpha: dst,
            constant: [0; 4],
            constant_f32: None,
            srgb: false,
        }
    }

    /// Blends source `s` over destination `d` (RGBA8 as stored).
    #[inline]
    pub fn apply(&self, s: [u8; 4], d: [u8; 4]) -> [u8; 4] {
        if self.srgb || self.constant_f32.is_some() {
            return self.apply_float(s, d);
        }
        let k = self.constant;
        let mut out = [0u8; 4];
        for c in 0..4 {
            let (eq, fs, fd) = if c == 3 {
                (self.alpha_eq, self.src_alpha, self.dst_alpha)
            } else {
                (self.color_eq, self.src_color, self.dst_color)
            };
            let (cs, cd) = (s[c] as u32, d[c] as u32);
            let v = match eq {
                BlendEquation::Min => cs.min(cd),
                BlendEquation::Max => cs.max(cd),
                _ => {
                    let a = cs * fs.value8(c, s, d, k);
                    let b = cd * fd.value8(c, s, d, k);
                    let n = match eq {
                        BlendEquation::Add => a + b,
                        BlendEquation::Subtract => a.saturating_sub(b),
                        _ => b.saturating_sub(a),
                    };
                    ((n + 127) / 255).min(255)
                }
            };
            out[c] = v as u8;
        }
        out
    }

    /// The blend in f32, rounded once: R, G, B in linear light with
    /// `srgb`, and the float constant when there is one.
    fn apply_float(&self, s: [u8; 4], d: [u8; 4]) -> [u8; 4] {
        let lin = |v: [u8; 4]| -> [f32; 4] {
            core::array::from_fn(|c| {
                if self.srgb && c < 3 {
                    srgb_to_linear(v[c])
                } else {
                    v[c] as f32 / 255.0
                }
            })
        };
        let (sl, dl) = (lin(s), lin(d));
        #[allow(clippy::manual_clamp)] // NaN must become 0, not stay NaN
        let k = match self.constant_f32 {
            Some(k) => k.map(|v| v.max(0.0).min(1.0)),
            None => self.constant.map(|v| v as f32 / 255.0),
        };
        let mut out = [0u8; 4];
        for c in 0..4 {
            let (eq, fs, fd) = if c == 3 {
                (self.alpha_eq, self.src_alpha, self.dst_alpha)
            } else {
                (self.color_eq, self.src_color, self.dst_color)
            };
            let f = |f: BlendFactor| -> f32 { f.eval(c, sl, dl, k, 1.0) };
            let v = match eq {
                BlendEquation::Add => sl[c] * f(fs) + dl[c] * f(fd),
                BlendEquation::Subtract => sl[c] * f(fs) - dl[c] * f(fd),
                BlendEquation::ReverseSubtract => dl[c] * f(fd) - sl[c] * f(fs),
                BlendEquation::Min => sl[c].min(dl[c]),
                BlendEquation::Max => sl[c].max(dl[c]),
            }
            .clamp(0.0, 1.0);
            out[c] = if c == 3 || !self.srgb {
                (v * 255.0 + 0.5) as u8
            } else {
                linear_to_srgb(v)
            };
        }
        out
    }
}

/// sRGB-encoded 8-bit value to linear light (IEC 61966-2-1).
pub fn srgb_to_linear(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        crate::float::powf((c + 0.055) / 1.055, 2.4)
    }
}

/// Linear light to sRGB-encoded 8-bit, rounded to nearest.
pub fn linear_to_srgb(l: f32) -> u8 {
    let l = l.clamp(0.0, 1.0);
    let c = if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * crate::float::powf(l, 1.0 / 2.4) - 0.055
    };
    (c * 255.0 + 0.5) as u8
}
