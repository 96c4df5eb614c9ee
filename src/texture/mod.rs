//! Textures and samplers (OpenGL 4.6 §8.14): mip chains by box filtering,
//! the four wrap modes, NEAREST / LINEAR and the four mipmap filters,
//! anisotropic filtering, LOD from screen-space derivatives with bias and
//! clamps, and the cheaper LOD approximations real CPU rasterizers use.
//!
//! Texels are RGBA8 (the stored channels of the source surface). There are
//! two samplers, and GL's choice of levels is written once for both
//! (`levels.rs`):
//! - the float sampler ([`Texture::sample`], [`Texture::sample_lod`]):
//!   filtering in f32, RGBA f32 in [0, 1] out; it also serves borders,
//!   anisotropy and non-finite or huge coordinates;
//! - the fixed-point sampler (`span/`: [`Texture::sample_rgba8`] and the
//!   `*_span_rgba8` calls): 1/256-texel weights, RGBA8 out, many points a
//!   call (a single point is a span of one).
//!
//! ```
//! use rasterops::texture::{Filter, Sampler, Texture};
//! // A 2x2 texture: black, white / white, black.
//! let (k, w) = ([0, 0, 0, 255], [255, 255, 255, 255]);
//! let mut t = Texture::from_texels(2, 2, vec![k, w, w, k])?;
//! t.generate_mipmaps(false);
//! assert_eq!(t.levels()[1].texels[0], [128, 128, 128, 255]); // the 2x2 average, rounded half up
//! // Bilinear at the centre, magnified (derivatives of a quarter texel).
//! let s = Sampler::with_filter(Filter::LinearMipmapLinear);
//! let d = [0.125, 0.0, 0.0, 0.125];
//! assert_eq!(t.sample(0.5, 0.5, d, &s), [0.5, 0.5, 0.5, 1.0]);
//! // Nearest, texel (1, 0), from the fixed-point sampler.
//! assert_eq!(t.sample_rgba8(0.75, 0.25, d, &Sampler::with_filter(Filter::Nearest)), w);
//! # Ok::<(), rasterops::Error>(())
//! ```

mod env;
#[cfg(feature = "std")]
mod level_diff;
mod levels;
mod repeat;
mod sampler;
#[cfg(rasterops_x86)]
pub(crate) use repeat::loads_beat_gathers;
mod span;
mod two_part;

pub(crate) use span::{FixedPlan, KernelPlan, LinePlan, SpanScratch};

pub use env::{cube_face, reflect, reflection_map, sphere_map_gl, sphere_map_lecture, CubeFace, CubeMap};
pub use sampler::{Filter, LodMode, Sampler, Wrap, MAX_ANISOTROPY};
pub use two_part::{box_map, cylinder_map, sphere_map_uv};

use alloc::vec::Vec;

use crate::float::{floorf, log2_branchless, log2f};
use crate::{Error, Storage, Surface};
use levels::LevelRule;

/// The largest width or height of a texture, as GL's
/// `GL_MAX_TEXTURE_SIZE` (32768 on current desktop hardware): larger sizes
/// are [`Error::TooLarge`]. It keeps every texel index of a level, and the
/// fixed-point texel coordinates of the samplers, inside 32 bits.
pub const MAX_TEXTURE_SIZE: u32 = 1 << 15;

/// Checks one level's size and texel count.
fn check_level(width: u32, height: u32, texels: usize) -> Result<(), Error> {
    if width == 0 || height == 0 {
        return Err(Error::ZeroSize);
    }
    if width > MAX_TEXTURE_SIZE || height > MAX_TEXTURE_SIZE {
        return Err(Error::TooLarge { width, height });
    }
    let needed = width as usize * height as usize;
    if texels < needed {
        return Err(Error::BufferTooShort { len: texels, needed });
    }
    Ok(())
}

/// One mip level: `width × height` RGBA8 texels, row-major.
#[derive(Clone, Debug)]
pub struct Level {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Texels, `[R, G, B, A]`.
    pub texels: Vec<[u8; 4]>,
}

impl Level {
    #[inline]
    fn at(&self, x: u32, y: u32) -> [u8; 4] {
        self.texels[y as usize * self.width as usize + x as usize]
    }
}

/// A 2D texture with its mip chain (level 0 first).
#[derive(Clone, Debug)]
pub struct Texture {
    levels: Vec<Level>,
    /// The largest difference between two texel values of one channel,
    /// over every level (mip levels are averages, so level 0 decides
    /// unless the levels were given).
    channel_range: u8,
    /// Per level, its colour where every texel of it is that one colour.
    uniform: Vec<Option<[u8; 4]>>,
    /// [`Texture::level_differences`], computed on first use.
    #[cfg(feature = "std")]
    level_diffs: std::sync::OnceLock<Option<Vec<u8>>>,
}

/// See [`Texture::channel_range`].
fn channel_range(levels: &[Level]) -> u8 {
    let (mut lo, mut hi) = ([255u8; 4], [0u8; 4]);
    for l in levels {
        for t in &l.texels[..(l.width as usize * l.height as usize).min(l.texels.len())] {
            for c in 0..4 {
                lo[c] = lo[c].min(t[c]);
                hi[c] = hi[c].max(t[c]);
            }
        }
    }
    (0..4).map(|c| hi[c].saturating_sub(lo[c])).max().unwrap_or(0)
}

/// See [`Texture::uniform`]: each level's colour where all its texels
/// share it (a check that stops at the first texel that differs).
fn uniform_levels(levels: &[Level]) -> Vec<Option<[u8; 4]>> {
    levels
        .iter()
        .map(|l| {
            let t = &l.texels[..(l.width as usize * l.height as usize).min(l.texels.len())];
            let first = *t.first()?;
            t.iter().all(|&x| x == first).then_some(first)
        })
        .collect()
}

impl Texture {
    /// A texture of one level from a surface (any direct-colour format; its
    /// stored channels become the texels). Indexed formats are
    /// [`Error::UnsupportedConversion`]; sides past [`MAX_TEXTURE_SIZE`]
    /// are [`Error::TooLarge`].
    ///
    /// # Errors
    ///
    /// [`Error::UnsupportedConversion`] for an indexed surface,
    /// [`Error::TooLarge`] past [`MAX_TEXTURE_SIZE`], [`Error::OutOfMemory`].
    pub fn from_surface<C: Storage>(s: &Surface<C>) -> Result<Self, Error> {
        if s.format().is_indexed() {
            return Err(Error::UnsupportedConversion);
        }
        check_level(s.width(), s.height(), usize::MAX)?;
        let f = s.format();
        let mut texels = Vec::new();
        texels
            .try_reserve_exact(s.width() as usize * s.height() as usize)
            .map_err(|_| Error::OutOfMemory)?;
        for y in 0..s.height() {
            for x in 0..s.width() {
                texels.push(f.channels(s.pixel(x, y).unwrap_or(0)));
            }
        }
        let levels = alloc::vec![Level {
            width: s.width(),
            height: s.height(),
            texels
        }];
        Ok(Texture {
            channel_range: channel_range(&levels),
            uniform: uniform_levels(&levels),
            levels,
            #[cfg(feature = "std")]
            level_diffs: Default::default(),
        })
    }

    /// A texture from texels (`width · height` of them, row-major).
    /// Errors: [`Error::ZeroSize`], [`Error::TooLarge`] past
    /// [`MAX_TEXTURE_SIZE`], [`Error::BufferTooShort`] for too few texels.
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`], [`Error::TooLarge`] past [`MAX_TEXTURE_SIZE`],
    /// [`Error::BufferTooShort`] for fewer than `width * height` texels.
    pub fn from_texels(width: u32, height: u32, texels: Vec<[u8; 4]>) -> Result<Self, Error> {
        check_level(width, height, texels.len())?;
        let levels = alloc::vec![Level { width, height, texels }];
        Ok(Texture {
            channel_range: channel_range(&levels),
            uniform: uniform_levels(&levels),
            levels,
            #[cfg(feature = "std")]
            level_diffs: Default::default(),
        })
    }

    /// Builds the full mip chain down to 1×1 (`glGenerateMipmap`): each
    /// level halves the size (rounding down, at least 1) and each texel is
    /// the area-weighted box average of the texels it covers, which is the
    /// plain 2×2 average for even sizes, computed exactly in integers and
    /// rounded half up. With `gamma_correct`, R, G, B are
    /// averaged in linear light (sRGB-decoded) and re-encoded. Storage adds
    /// about 1/3 to level 0.
    pub fn generate_mipmaps(&mut self, gamma_correct: bool) {
        #[cfg(feature = "std")]
        {
            self.level_diffs = Default::default();
        }
        self.levels.truncate(1);
        loop {
            let prev = self.levels.last().unwrap_or(&self.levels[0]);
            if prev.width == 1 && prev.height == 1 {
                break;
            }
            let (w, h) = ((prev.width / 2).max(1), (prev.height / 2).max(1));
            let next = box_downsample(prev, w, h, gamma_correct);
            self.levels.push(next);
        }
        self.uniform = uniform_levels(&self.levels);
    }

    /// A texture from a whole chain of levels (level 0 first, each half the
    /// previous, rounding down, at least 1, ending at or before 1×1).
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`] for no levels; as [`Texture::from_texels`] for
    /// each level; [`Error::MipLevelSize`] for a level of the wrong size or
    /// one past 1×1.
    pub fn from_levels(levels: Vec<Level>) -> Result<Self, Error> {
        let first = levels.first().ok_or(Error::ZeroSize)?;
        let (mut w, mut h) = (first.width, first.height);
        for (k, l) in levels.iter().enumerate() {
            if k > 0 {
                if w == 1 && h == 1 {
                    return Err(Error::MipLevelSize {
                        level: k,
                        expected: (0, 0),
                    });
                }
                w = (w / 2).max(1);
                h = (h / 2).max(1);
            }
            check_level(l.width, l.height, l.texels.len())?;
            if l.width != w || l.height != h {
                return Err(Error::MipLevelSize {
                    level: k,
                    expected: (w, h),
                });
            }
        }
        Ok(Texture {
            channel_range: channel_range(&levels),
            uniform: uniform_levels(&levels),
            levels,
            #[cfg(feature = "std")]
            level_diffs: Default::default(),
        })
    }

    /// For each level but the top one, a bound in 8-bit steps on how far
    /// its bilinear samples lie from the next level's at the same point,
    /// under `REPEAT` (see `level_diff.rs`), for chains of power-of-two
    /// levels. Computed once, on first use (about 200 instructions per
    /// texel of level 0: 50 M for a 512 × 512 chain), and kept; without
    /// `std` there is no cache and no bound.
    pub(crate) fn level_differences(&self) -> Option<&[u8]> {
        #[cfg(feature = "std")]
        return self
            .level_diffs
            .get_or_init(|| level_diff::level_differences(&self.levels))
            .as_deref();
        #[cfg(not(feature = "std"))]
        None
    }

    /// The sample every point gets at the λ planned as first level `a`
    /// and weight `w` (in 1/256) of the level above ([`Texture::fixed_plan`];
    /// any finite coordinates; not for `CLAMP_TO_BORDER`, whose border
    /// colour a point may read) where the level or the two levels it
    /// reads are each one colour: the far levels of a regular pattern.
    /// The span sampler's own result there, bit for bit (a blend of equal
    /// texels is that texel); `None` elsewhere.
    pub(crate) fn constant_of_plan(&self, a: u32, w: u32) -> Option<[u8; 4]> {
        let ca = (*self.uniform.get(a as usize)?)?;
        if w == 0 {
            return Some(ca);
        }
        let b = (a as usize + 1).min(self.levels.len() - 1);
        let cb = (*self.uniform.get(b)?)?;
        Some(lerp8(u32::from_le_bytes(ca), u32::from_le_bytes(cb), w).to_le_bytes())
    }

    /// The lowest level from which every level up to the top is one and
    /// the same colour, and that colour: a pattern's far levels, all its
    /// average. A sample whose λ lies at or above that level (and reads no
    /// border) is that colour, whatever the filter.
    pub(crate) fn flat_tail(&self) -> Option<(u32, [u8; 4])> {
        let c = (*self.uniform.last()?)?;
        let from = self.uniform.iter().rposition(|&u| u != Some(c)).map_or(0, |k| k + 1);
        Some((from as u32, c))
    }

    /// The levels.
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }

    /// The largest difference between two values of one channel over all
    /// texels of all levels: a bound on how far any two filtered samples
    /// can differ (filtering only averages texels).
    pub fn channel_range(&self) -> u8 {
        self.channel_range
    }

    /// Width and height of level 0.
    pub fn size(&self) -> (u32, u32) {
        (self.levels[0].width, self.levels[0].height)
    }
}

/// Area-weighted box filter from `src` to `w × h`.
///
/// The weights are exact: measured in units of `1/w` (and `1/h`) of a
/// source texel, output texel `x` covers `[x·W, (x+1)·W)` (`W` the source
/// width) and source texel `t` covers `[t·w, (t+1)·w)`, so every overlap is
/// an integer and the weights of one output texel sum to `W·H`. Linear
/// channels are the integer weighted sum divided with round half up (a
/// 2×2 block of mean 8.5 gives 9, of mean 0.5 gives 1); gamma-correct R,
/// G, B average the decoded values with the same weights.
fn box_downsample(src: &Level, w: u32, h: u32, gamma: bool) -> Level {
    let (sw, sh) = (src.width as u64, src.height as u64);
    let (w64, h64) = (w as u64, h as u64);
    let total = sw * sh;
    let mut texels = Vec::with_capacity(w as usize * h as usize);
    for y in 0..h64 {
        let (y0, y1) = (y * sh, (y + 1) * sh);
        for x in 0..w64 {
            let (x0, x1) = (x * sw, (x + 1) * sw);
            let mut acc = [0u64; 4];
            let mut lin = [0f64; 3];
            for ty in y0 / h64..y1.div_ceil(h64).min(sh) {
                let wy = y1.min((ty + 1) * h64) - y0.max(ty * h64);
                for tx in x0 / w64..x1.div_ceil(w64).min(sw) {
                    let wx = x1.min((tx + 1) * w64) - x0.max(tx * w64);
                    let t = src.at(tx as u32, ty as u32);
                    for k in 0..4 {
                        acc[k] += wx * wy * t[k] as u64;
                    }
                    if gamma {
                        for k in 0..3 {
                            lin[k] += (wx * wy) as f64 * crate::fragment::srgb_to_linear(t[k]) as f64;
                        }
                    }
                }
            }
            texels.push(core::array::from_fn(|k| {
                if gamma && k < 3 {
                    crate::fragment::linear_to_srgb((lin[k] / total as f64) as f32)
                } else {
                    ((2 * acc[k] + total) / (2 * total)) as u8
                }
            }));
        }
    }
    Level {
        width: w,
        height: h,
        texels,
    }
}

/// The levels and filter one sample reads.
enum Plan {
    /// One level, bilinear or not.
    One(usize, bool),
    /// Two adjacent levels blended by the weight of the second.
    Two(usize, bool, f32),
}

/// The bilinear blend of four texels `[top left, top right, bottom left,
/// bottom right]` at fractions `a` across and `b` down.
fn bilerp(t: [[f32; 4]; 4], a: f32, b: f32) -> [f32; 4] {
    let (wa, wb, wc, wd) = ((1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b);
    core::array::from_fn(|k| wa * t[0][k] + wb * t[1][k] + wc * t[2][k] + wd * t[3][k])
}

/// RGBA8 to f32 in [0, 1].
#[inline(always)]
fn texel_f32(t: [u8; 4]) -> [f32; 4] {
    const INV: f32 = 1.0 / 255.0;
    [
        t[0] as f32 * INV,
        t[1] as f32 * INV,
        t[2] as f32 * INV,
        t[3] as f32 * INV,
    ]
}

/// `wrap_index` with the power-of-two repeat case as a mask.
#[inline(always)]
fn wrap_fast(i: i64, size: u32, wrap: Wrap) -> Option<u32> {
    if wrap == Wrap::Repeat && size.is_power_of_two() {
        return Some((i as u32) & (size - 1));
    }
    wrap_index(i, size, wrap)
}

/// Texel index `i` of a level of `size` texels under a wrap mode; `None`
/// for a border texel.
#[inline]
pub fn wrap_index(i: i64, size: u32, wrap: Wrap) -> Option<u32> {
    if size == 0 {
        // A level without texels has nothing to address.
        return None;
    }
    let n = size as i64;
    Some(match wrap {
        Wrap::Repeat => i.rem_euclid(n) as u32,
        Wrap::ClampToEdge => i.clamp(0, n - 1) as u32,
        Wrap::ClampToBorder => {
            if i < 0 || i >= n {
                return None;
            }
            i as u32
        }
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            (if m < n { m } else { 2 * n - 1 - m }) as u32
        }
    })
}

impl Texture {
    fn fetch(&self, level: usize, i: i64, j: i64, s: &Sampler) -> [f32; 4] {
        let l = &self.levels[level];
        match (wrap_fast(i, l.width, s.wrap_s), wrap_fast(j, l.height, s.wrap_t)) {
            (Some(x), Some(y)) => texel_f32(l.at(x, y)),
            _ => s.border,
        }
    }

    fn nearest(&self, level: usize, u: f32, v: f32, s: &Sampler) -> [f32; 4] {
        let l = &self.levels[level];
        self.fetch(
            level,
            floorf(u * l.width as f32) as i64,
            floorf(v * l.height as f32) as i64,
            s,
        )
    }

    fn bilinear(&self, level: usize, u: f32, v: f32, s: &Sampler) -> [f32; 4] {
        let l = &self.levels[level];
        // Clamped (NaN-safe) to where every f32 is an integer: a coordinate
        // that overflows to ±∞ would give ∞ − ∞ = NaN weights.
        const FAR: f32 = (1u32 << 30) as f32;
        #[allow(clippy::manual_clamp)] // NaN must map to a number, which clamp does not do
        let far = |c: f32| c.max(-FAR).min(FAR);
        let (x, y) = (far(u * l.width as f32 - 0.5), far(v * l.height as f32 - 0.5));
        let (x0, y0) = (floorf(x), floorf(y));
        let (a, b) = (x - x0, y - y0);
        let (i, j) = (x0 as i64, y0 as i64);
        // Wrap each axis once (two columns, two rows), not each texel.
        // Saturating: a coordinate far past i64 (saturated above) must not
        // overflow.
        let (c0, c1) = (
            wrap_fast(i, l.width, s.wrap_s),
            wrap_fast(i.saturating_add(1), l.width, s.wrap_s),
        );
        let (r0, r1) = (
            wrap_fast(j, l.height, s.wrap_t),
            wrap_fast(j.saturating_add(1), l.height, s.wrap_t),
        );
        let get = |c: Option<u32>, r: Option<u32>| match (c, r) {
            (Some(x), Some(y)) => texel_f32(l.at(x, y)),
            _ => s.border,
        };
        bilerp([get(c0, r0), get(c1, r0), get(c0, r1), get(c1, r1)], a, b)
    }

    /// The scale factor ρ and the LOD λ (before the mag/min decision) for
    /// derivatives of the normalized coordinates, under the sampler's LOD
    /// mode, bias and clamps.
    pub fn lod(&self, dudx: f32, dvdx: f32, dudy: f32, dvdy: f32, s: &Sampler) -> f32 {
        let (w, h) = (self.levels[0].width as f32, self.levels[0].height as f32);
        let (ux, vx, uy, vy) = (dudx * w, dvdx * h, dudy * w, dvdy * h);
        let lambda = match s.lod_mode {
            LodMode::MaxAbs => log2f(ux.abs().max(vx.abs()).max(uy.abs()).max(vy.abs())),
            // log2 of the longer derivative, from its square: no root.
            _ => 0.5 * log2f((ux * ux + vx * vx).max(uy * uy + vy * vy)),
        };
        s.clamp_lod(lambda + s.lod_bias)
    }

    /// Samples at normalized `(u, v)` with the derivatives of `(u, v)` with
    /// respect to window x and y (for the LOD). Returns RGBA in [0, 1].
    pub fn sample(&self, u: f32, v: f32, d: [f32; 4], s: &Sampler) -> [f32; 4] {
        let [dudx, dvdx, dudy, dvdy] = d;
        if !(u.is_finite() && v.is_finite()) {
            return s.border;
        }
        if s.max_anisotropy > 1.0 {
            return self.sample_aniso(u, v, d, s);
        }
        // Without mipmaps and with one filter both ways, λ decides nothing:
        // do not compute it.
        match (s.min_filter, s.mag_filter) {
            (Filter::Nearest, Filter::Nearest) => return self.nearest(0, u, v, s),
            (Filter::Linear, Filter::Linear) => return self.bilinear(0, u, v, s),
            _ => {}
        }
        let lambda = self.lod(dudx, dvdx, dudy, dvdy, s);
        self.sample_lod(u, v, lambda, s)
    }

    /// Samples with an explicit λ (`textureLod`).
    pub fn sample_lod(&self, u: f32, v: f32, lambda: f32, s: &Sampler) -> [f32; 4] {
        self.mip_filtered(lambda, s, |lvl, linear| {
            if linear {
                self.bilinear(lvl, u, v, s)
            } else {
                self.nearest(lvl, u, v, s)
            }
        })
    }

    /// The level(s) λ reads ([`Texture::plan`]), each sampled by `one(level,
    /// bilinear)`, two of them blended by the second's weight.
    fn mip_filtered(&self, lambda: f32, s: &Sampler, one: impl Fn(usize, bool) -> [f32; 4]) -> [f32; 4] {
        match self.plan(lambda, s) {
            Plan::One(l, linear) => one(l, linear),
            Plan::Two(l, linear, f) => {
                let (a, b) = (one(l, linear), one(l + 1, linear));
                core::array::from_fn(|k| a[k] * (1.0 - f) + b[k] * f)
            }
        }
    }

    /// Which level(s) and filter a sample at λ reads: [`LevelRule`].
    fn plan(&self, lambda: f32, s: &Sampler) -> Plan {
        let (d, f, linear) = LevelRule::new(s, self.levels.len()).levels(lambda);
        if f == 0.0 {
            Plan::One(d as usize, linear)
        } else {
            Plan::Two(d as usize, linear, f)
        }
    }

    /// Anisotropic filtering in the manner of EXT_texture_filter_anisotropic:
    /// N = min(⌈ρ_max / ρ_min⌉, max_anisotropy) probes along the major
    /// axis, each a mip-filtered sample at λ = log2(ρ_max / N).
    fn sample_aniso(&self, u: f32, v: f32, d: [f32; 4], s: &Sampler) -> [f32; 4] {
        let p = self.aniso_probes(d, s);
        let mut acc = [0f32; 4];
        for k in 0..p.count {
            let (pu, pv) = p.at(u, v, k);
            let c = self.sample_lod(pu, pv, p.lambda, s);
            for i in 0..4 {
                acc[i] += c[i] / p.count as f32;
            }
        }
        acc
    }

    /// The probes of an anisotropic sample with derivatives `d`: how many,
    /// at which λ, along which axis. Both samplers take them from here.
    #[inline(always)]
    pub(crate) fn aniso_probes(&self, d: [f32; 4], s: &Sampler) -> AnisoProbes {
        aniso_probes_at(d, self.size_f32(), s)
    }

    /// Level 0's sides, as the LOD rules scale by them.
    #[inline(always)]
    pub(crate) fn size_f32(&self) -> [f32; 2] {
        [self.levels[0].width as f32, self.levels[0].height as f32]
    }
}

/// [`Texture::aniso_probes`] for a texture whose level 0 has sides `[w,
/// h]` (taken out of a span's loop, where reading them from the texture
/// kept the loop scalar).
#[inline(always)]
pub(crate) fn aniso_probes_at(d: [f32; 4], [w, h]: [f32; 2], s: &Sampler) -> AnisoProbes {
    {
        let [dudx, dvdx, dudy, dvdy] = d;
        // The footprint's axes squared: no root is needed. (Selects, not
        // branches: a span's points are taken in a loop that vectorises.)
        let lx2 = (dudx * w) * (dudx * w) + (dvdx * h) * (dvdx * h);
        let ly2 = (dudy * w) * (dudy * w) + (dvdy * h) * (dvdy * h);
        let x_major = lx2 >= ly2;
        let major2 = if x_major { lx2 } else { ly2 };
        let minor2 = if x_major { ly2 } else { lx2 };
        let axis = if x_major { (dudx, dvdx) } else { (dudy, dvdy) };
        // GL's MAX_TEXTURE_MAX_ANISOTROPY: 16 here, so that no sampler
        // setting can ask for billions of probes.
        let max_aniso = s.max_anisotropy.min(MAX_ANISOTROPY);
        // N = ⌈min(ρ_max/ρ_min, max)⌉ (as ⌊n + 0.999⌋): one, and one more
        // for each k ≥ 2 whose (k − 0.999)² the squared ratio reaches, at
        // most the limit's own count; the limit where ρ_min is 0; none for
        // NaN.
        let cap = (max_aniso.max(1.0) + 0.999) as u32;
        let r2 = major2 / minor2;
        let over: u32 = ANISO_THRESHOLDS.iter().map(|&t| u32::from(r2 >= t)).sum();
        let count = if minor2 > 0.0 { (1 + over).min(cap) } else { cap };
        let count = if major2 >= 0.0 { count } else { 0 };
        // λ = log2(ρ_max / N).
        let lambda = 0.5 * log2_branchless(major2) - log2_branchless(count as f32);
        AnisoProbes {
            count,
            lambda: s.clamp_lod(lambda + s.lod_bias),
            axis,
        }
    }
}

/// `(k − 0.999)²` for k = 2 to 16: the squared ratios at which an
/// anisotropic sample takes its k-th probe.
const ANISO_THRESHOLDS: [f32; 15] = {
    let mut t = [0f32; 15];
    let mut k = 0;
    while k < 15 {
        let d = (k + 2) as f32 - 0.999;
        t[k] = d * d;
        k += 1;
    }
    t
};

/// `(k + ½)/N − ½` for N = 1 to 16 probes: where probe k lies along the
/// major axis (the divisions done once, here, with the same bits).
const PROBE_OFFSETS: [[f32; 16]; 17] = {
    let mut t = [[0f32; 16]; 17];
    let mut n = 1;
    while n <= 16 {
        let mut k = 0;
        while k < n {
            t[n][k] = (k as f32 + 0.5) / n as f32 - 0.5;
            k += 1;
        }
        n += 1;
    }
    t
};

/// See [`Texture::aniso_probes`].
#[derive(Clone, Copy)]
pub(crate) struct AnisoProbes {
    /// 0 (NaN derivatives) to [`MAX_ANISOTROPY`].
    pub count: u32,
    pub lambda: f32,
    /// The major axis in texture coordinates (one pixel's step).
    pub axis: (f32, f32),
}

impl AnisoProbes {
    /// Probe `k`'s coordinates, spread evenly over the major axis.
    #[inline(always)]
    pub fn at(&self, u: f32, v: f32, k: u32) -> (f32, f32) {
        let t = PROBE_OFFSETS[self.count.min(16) as usize][k as usize & 15];
        (u + self.axis.0 * t, v + self.axis.1 * t)
    }
}

/// RGBA in [0, 1] to RGBA8, rounded.
pub fn to_rgba8(c: [f32; 4]) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
}

/// The fixed-point sampling path: RGBA8 in, RGBA8 out, weights in 1/256
/// steps, two channels per 32-bit lane. Results are within one 8-bit step
/// of the f32 path (tested against the same interval reference).
impl Texture {
    /// λ for a squared scale factor ρ² under the sampler's bias and clamps
    /// (the exact LOD mode's formula).
    pub fn lod_for_rho2(&self, rho2: f32, s: &Sampler) -> f32 {
        s.clamp_lod(0.5 * log2f(rho2) + s.lod_bias)
    }

    /// [`Texture::sample_lod`] in fixed point, RGBA8 out: the span
    /// sampler on one point.
    pub fn sample_lod_rgba8(&self, u: f32, v: f32, lambda: f32, s: &Sampler) -> [u8; 4] {
        let mut out = [[0u8; 4]];
        self.sample_lod_span_rgba8_in(&[u], &[v], (lambda, None), s, &mut out, &mut SpanScratch::<1>::new());
        out[0]
    }

    /// Samples like [`Texture::sample`], returning RGBA8 from fixed-point
    /// filtering (the span sampler on one point): the path for shaders
    /// that write 8-bit colour.
    pub fn sample_rgba8(&self, u: f32, v: f32, d: [f32; 4], s: &Sampler) -> [u8; 4] {
        let mut out = [[0u8; 4]];
        let d = d.map(|x| [x]);
        let grads = [&d[0][..], &d[1][..], &d[2][..], &d[3][..]];
        self.sample_grad_span_rgba8_in(&[u], &[v], grads, s, &mut out, &mut SpanScratch::<1>::new());
        out[0]
    }
}

/// `a + (b − a)·w/256` per byte of two RGBA8 words, rounded, with the even
/// and odd bytes in two 16-bit-lane halves (w in 0..=256).
#[inline(always)]
fn lerp8(a: u32, b: u32, w: u32) -> u32 {
    const M: u32 = 0x00ff_00ff;
    let iw = 256 - w;
    let even = ((a & M) * iw + (b & M) * w + 0x0080_0080) >> 8 & M;
    let odd = (((a >> 8) & M) * iw + ((b >> 8) & M) * w + 0x0080_0080) & !M;
    even | odd
}
