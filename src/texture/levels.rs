//! GL's choice of mip level(s) and filter for one λ (GL 4.6 §8.14.3),
//! written once: the float sampler's `plan` and the span sampler's loop
//! over a piece's λ both call [`LevelRule::levels`], which has no branch
//! on the data, so that the loop vectorises.

use super::sampler::brilinear;
use super::span::to_i32;
use super::{Filter, LodMode, Sampler};

/// How a sampler's minification filter uses the mip chain.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Min {
    /// NEAREST or LINEAR: level 0.
    Base,
    /// *_MIPMAP_NEAREST: the nearest level.
    Nearest,
    /// *_MIPMAP_LINEAR: the two levels around λ, blended.
    Linear,
}

/// A sampler's level rule, looked at once per call.
#[derive(Clone, Copy)]
pub(super) struct LevelRule {
    /// λ at or below which the texture is magnified: 0.5 for a LINEAR mag
    /// filter with a NEAREST_MIPMAP_* min filter, else 0.
    c: f32,
    mag_linear: bool,
    min: Min,
    min_linear: bool,
    /// Brilinear's band, if the sampler blends that way.
    band: Option<f32>,
    /// The chain's top level.
    top: f32,
}

impl LevelRule {
    /// The rule of `s` on a chain of `levels` levels.
    pub fn new(s: &Sampler, levels: usize) -> LevelRule {
        let c = if s.mag_filter == Filter::Linear
            && matches!(s.min_filter, Filter::NearestMipmapNearest | Filter::NearestMipmapLinear)
        {
            0.5
        } else {
            0.0
        };
        let min = match s.min_filter {
            Filter::Nearest | Filter::Linear => Min::Base,
            Filter::NearestMipmapNearest | Filter::LinearMipmapNearest => Min::Nearest,
            Filter::NearestMipmapLinear | Filter::LinearMipmapLinear => Min::Linear,
        };
        LevelRule {
            c,
            mag_linear: matches!(
                s.mag_filter,
                Filter::Linear | Filter::LinearMipmapNearest | Filter::LinearMipmapLinear
            ),
            min,
            min_linear: matches!(
                s.min_filter,
                Filter::Linear | Filter::LinearMipmapNearest | Filter::LinearMipmapLinear
            ),
            band: (s.lod_mode == LodMode::Brilinear).then_some(s.brilinear_band),
            top: levels.saturating_sub(1) as f32,
        }
    }

    /// For λ (NaN reads 0): the first level, the weight in [0, 1) of the
    /// level above it (0: the first alone), and whether the filter is
    /// bilinear. Magnification (λ ≤ c) reads level 0 with the mag filter;
    /// NEAREST_MIPMAP_* read level 0 up to λ = ½, else ⌈λ + ½⌉ − 1;
    /// *_MIPMAP_LINEAR read ⌊λ⌋ and ⌊λ⌋ + 1 by λ's fraction (brilinear's
    /// remap of it), the top level alone; every level clamped to the chain.
    #[inline(always)]
    pub fn levels(&self, lambda: f32) -> (u32, f32, bool) {
        match self.min {
            Min::Base => self.levels_as::<BASE>(lambda),
            Min::Nearest => self.levels_as::<NEAREST>(lambda),
            Min::Linear => self.levels_as::<LINEAR>(lambda),
        }
    }

    /// `f` over every λ, with the min filter's kind decided once (so that
    /// the loop `f` runs has no branch and vectorises).
    #[inline(always)]
    pub fn each(&self, f: impl FnMut(usize, (u32, f32, bool)), lambda: &[f32]) {
        match self.min {
            Min::Base => self.each_as::<BASE>(f, lambda),
            Min::Nearest => self.each_as::<NEAREST>(f, lambda),
            Min::Linear => self.each_as::<LINEAR>(f, lambda),
        }
    }

    #[inline(always)]
    fn each_as<const K: u8>(&self, mut f: impl FnMut(usize, (u32, f32, bool)), lambda: &[f32]) {
        for (i, &lam) in lambda.iter().enumerate() {
            f(i, self.levels_as::<K>(lam));
        }
    }

    #[inline(always)]
    fn levels_as<const K: u8>(&self, lambda: f32) -> (u32, f32, bool) {
        let lam = if lambda.is_nan() { 0.0 } else { lambda };
        let top = self.top;
        // Truncation is the floor here: every value is clamped to [0, top + 1]
        // first (which changes no level once clamped to the top).
        let (d, f) = match K {
            BASE => (0.0, 0.0),
            NEAREST => {
                let t = lam.max(0.0).min(top + 1.0) + 0.5;
                let fl = to_i32(t) as f32;
                let d = if t - fl == 0.0 { fl - 1.0 } else { fl }.max(0.0);
                (if lam <= 0.5 { 0.0 } else { d.min(top) }, 0.0)
            }
            _ => {
                let l = lam.max(0.0).min(top);
                let d = to_i32(l) as f32;
                let f = match self.band {
                    Some(b) => brilinear(l - d, b),
                    None => l - d,
                };
                (d, if d >= top { 0.0 } else { f })
            }
        };
        if lam <= self.c {
            (0, 0.0, self.mag_linear)
        } else {
            // d is a whole number in [0, top]: the plain conversion.
            (to_i32(d) as u32, f, self.min_linear)
        }
    }
}

const BASE: u8 = 0;
const NEAREST: u8 = 1;
const LINEAR: u8 = 2;
