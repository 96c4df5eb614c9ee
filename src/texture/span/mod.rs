//! The fixed-point RGBA8 sampler, the only one: many points at once, as
//! loops over arrays (coordinates, then level choice, then texel fetches,
//! then byte-wise filtering) that the compiler turns into SIMD. A single
//! point ([`Texture::sample_rgba8`]) is a span of one, through the same
//! code with one-element arrays. Samples the 8-bit filters do not serve
//! (borders, anisotropy, non-finite or huge coordinates) are the float
//! sampler's, rounded.

use super::repeat;
use super::{lerp8, to_rgba8, wrap_index, Filter, Level, LevelRule, Sampler, Texture, Wrap};

/// Points per internal piece (the arrays live on the stack).
const PIECE: usize = 128;

/// The span sampler's working arrays, kept between calls: zeroing them
/// for every piece cost more than some of the loops that use them.
/// `N` is the longest piece: [`PIECE`] for spans, 1 for a single point.
pub(crate) struct SpanScratch<const N: usize = PIECE> {
    l1: [u32; N],
    wt: [u32; N],
    /// 1 where the point's filter is bilinear.
    lin: [u32; N],
    lambda: [f32; N],
    first: [u32; N],
    second: [u32; N],
    bil: BilinearScratch<N>,
}

struct BilinearScratch<const N: usize> {
    /// Texel indices (nearest filtering).
    idx: [u32; N],
    fx: [u32; N],
    fy: [u32; N],
    right: [u32; N],
    bottom: [u32; N],
    corner: [u32; N],
}

impl<const N: usize> SpanScratch<N> {
    pub(crate) fn new() -> Self {
        let z = [0u32; N];
        SpanScratch {
            l1: z,
            wt: z,
            lin: z,
            lambda: [0.0; N],
            first: z,
            second: z,
            bil: BilinearScratch {
                idx: z,
                fx: z,
                fy: z,
                right: z,
                bottom: z,
                corner: z,
            },
        }
    }
}

/// What one λ reads, from [`fixed_plan`]: the first level, the weight in
/// 1/256 of the level above it, and whether the filter is bilinear. A
/// caller that samples many spans at one λ (a small triangle's) plans it
/// once.
pub(crate) type FixedPlan = (u32, u32, bool);

/// A level as the vector kernel reads it: its texels (width × height of
/// them) and its power-of-two sides.
pub(super) type KernelLevel<'t> = repeat::Level<'t>;

/// A [`FixedPlan`] ready for the vector kernel ([`Texture::kernel_plan`]):
/// the level read and, with its weight in 1/256, the level blended in.
#[derive(Clone, Copy)]
pub(crate) struct KernelPlan<'t> {
    a: KernelLevel<'t>,
    b: Option<(KernelLevel<'t>, u32)>,
    /// Level 0's sides × 256, for the span sampler's range test
    /// ([`fixed_range`]).
    scale: [f32; 2],
}

impl KernelPlan<'_> {
    /// The samples at the points into `out`, the ones the span sampler
    /// gives at the plan's λ; false, writing nothing, where a coordinate
    /// lies outside the range the kernel computes exactly (NaN included),
    /// which the span sampler takes point by point.
    ///
    /// With `proven` the caller has shown that the test passes
    /// ([`KernelPlan::covers`]) and it is skipped. (A false claim changes
    /// samples, never memory safety: the kernel wraps every index into
    /// its level.)
    #[inline(always)]
    pub(crate) fn sample(&self, u: &[f32], v: &[f32], out: &mut [[u8; 4]], proven: bool) -> bool {
        let n = u.len().min(v.len()).min(out.len());
        if !proven && !fixed_range_uv(&u[..n], &v[..n], self.scale) {
            return false;
        }
        let b = self.b.map(|(l, w)| (l, repeat::Weights::All(w)));
        // SAFETY: the plan's levels are the kernel's (`kernel_plan`).
        unsafe { run_kernel(self.a, b, &u[..n], &v[..n], &mut out[..n]) };
        true
    }

    /// Whether coordinates bounded by `bound` in magnitude (u, v) all pass
    /// the range test of [`KernelPlan::sample`]: |c| · scale < 2·10⁹ in
    /// f32, whose product rounds by at most 2^-24, here with 2^-20 spare.
    pub(crate) fn covers(&self, bound: [f64; 2]) -> bool {
        let limit = 2.0e9 * (1.0 - 1.0 / (1u32 << 20) as f64);
        (bound[0] * self.scale[0] as f64) < limit && (bound[1] * self.scale[1] as f64) < limit
    }
}

/// Trilinear sampling at a LOD given as a model, two lines whose larger
/// is λ before bias and clamps at each point (a span's
/// [`LodLine`](crate::raster::LodLine)), straight through the vector
/// kernel: [`Texture::line_plan`].
pub(crate) struct LinePlan<'t> {
    tex: &'t Texture,
    k: PlanConsts,
    /// Level 0's sides × 256 (see [`KernelPlan::scale`]).
    scale: [f32; 2],
}

impl LinePlan<'_> {
    /// The samples at the points into `out`, each what the span sampler
    /// gives at its λ from `lines` (`[x, y]`, each a value at the first
    /// point and a step), a run of points that read one pair of levels at
    /// a time: false, writing nothing, where a coordinate lies outside the
    /// kernel's range (unless `proven`, as [`KernelPlan::sample`]) or the
    /// working arrays `levels` and `weights` hold fewer words than the
    /// points rounded up to a multiple of 8.
    #[inline(always)]
    pub(crate) fn sample(
        &self,
        u: &[f32],
        v: &[f32],
        lines: [[f32; 2]; 2],
        out: &mut [[u8; 4]],
        proven: bool,
        [levels, weights]: [&mut [u32]; 2],
    ) -> bool {
        let n = u.len().min(v.len()).min(out.len());
        let padded = n.div_ceil(LANES) * LANES;
        if n == 0 || levels.len().min(weights.len()) < padded {
            return false;
        }
        if !proven && !fixed_range_uv(&u[..n], &v[..n], self.scale) {
            return false;
        }
        {
            let (levels, weights) = (&mut levels[..padded], &mut weights[..padded]);
            line_levels(lines, &self.k, levels, weights);
            let (tex, top) = (self.tex, (self.tex.levels.len() - 1) as u32);
            let mut start = 0;
            while start < n {
                let a = levels[start];
                let end = levels[start..n].iter().position(|&l| l != a).map_or(n, |k| start + k);
                let w = &weights[start..end];
                let b = if w.iter().any(|&w| w != 0) {
                    Some((kernel_level_of(tex, (a + 1).min(top)), repeat::Weights::Each(w)))
                } else {
                    None
                };
                // SAFETY: every level repeats both ways with power-of-two
                // sides (`line_plan`), and the weights hold a word a point.
                unsafe {
                    run_kernel(
                        kernel_level_of(tex, a),
                        b,
                        &u[start..end],
                        &v[start..end],
                        &mut out[start..end],
                    )
                };
                start = end;
            }
        }
        true
    }

    /// The samples at the points into `out`, all at the λ (before bias and
    /// clamps) `lambda`: one plan, one weight for every point. False,
    /// writing nothing, where a coordinate lies outside the kernel's range
    /// (unless `proven`, as [`KernelPlan::sample`]).
    #[inline(always)]
    pub(crate) fn sample_one(&self, lambda: f32, u: &[f32], v: &[f32], out: &mut [[u8; 4]], proven: bool) -> bool {
        let n = u.len().min(v.len()).min(out.len());
        if n == 0 || !proven && !fixed_range_uv(&u[..n], &v[..n], self.scale) {
            return false;
        }
        {
            let (a, w) = self.k.plan_one(lambda);
            let (tex, top) = (self.tex, (self.tex.levels.len() - 1) as u32);
            let b = if w != 0 {
                Some((kernel_level_of(tex, (a + 1).min(top)), repeat::Weights::All(w)))
            } else {
                None
            };
            // SAFETY: every level repeats both ways with power-of-two
            // sides (`line_plan`).
            unsafe { run_kernel(kernel_level_of(tex, a), b, &u[..n], &v[..n], &mut out[..n]) };
        }
        true
    }
}

/// Level `k` of a texture whose levels the kernel takes, as it reads it.
/// (A function, not a closure: a closure may be compiled apart, without
/// the caller's AVX2.)
#[inline(always)]
fn kernel_level_of(tex: &Texture, k: u32) -> KernelLevel<'_> {
    let l = &tex.levels[k as usize];
    (&l.texels[..l.width as usize * l.height as usize], [l.width, l.height])
}

impl Texture {
    /// A [`LinePlan`] for `s`, where it applies: `LINEAR_MIPMAP_LINEAR`
    /// with `LINEAR` magnification and the exact LOD, no anisotropy,
    /// `REPEAT` both ways on levels of power-of-two sides (the kernel's).
    pub(crate) fn line_plan(&self, s: &Sampler) -> Option<LinePlan<'_>> {
        let trilinear = s.min_filter == Filter::LinearMipmapLinear && s.mag_filter == Filter::Linear;
        let kernel = (0..self.levels.len() as u32).all(|k| self.kernel_level(k, s).is_some());
        let l0 = &self.levels[0];
        (trilinear && kernel && s.lod_mode == super::LodMode::Exact && s.max_anisotropy <= 1.0).then(|| LinePlan {
            tex: self,
            k: PlanConsts::new(self, s),
            scale: [l0.width as f32 * 256.0, l0.height as f32 * 256.0],
        })
    }
}

/// [`fixed_range`] of both coordinates, `scale` level 0's sides × 256:
/// the kernel's range test.
#[inline(always)]
fn fixed_range_uv(u: &[f32], v: &[f32], scale: [f32; 2]) -> bool {
    fixed_range(u, scale[0]) & fixed_range(v, scale[1])
}

/// Whether every coordinate `c` has |c| · `scale` < 2·10⁹, `scale` level
/// 0's side × 256 (exact): inside the range where the fixed-point loops'
/// conversions are exact. One compare a coordinate, false for NaN and the
/// infinities too.
#[inline(always)]
fn fixed_range(c: &[f32], scale: f32) -> bool {
    c.iter().fold(true, |ok, x| ok & (x.abs() * scale < 2.0e9))
}

/// The vector kernel over the points: sixteen lanes for long runs where
/// the CPU has AVX-512, eight for the rest where it has AVX2 (zmm for runs
/// of 16 to 63 points made the tunnel 4 % slower, the floor's pieces of
/// 128 gain 8–11 %), four portable lanes elsewhere: the same bits.
///
/// # Safety
/// The levels are the kernel's (power-of-two sides, width × height
/// texels); weights given one a point hold as many words as there are
/// points.
#[inline(always)]
unsafe fn run_kernel(
    a: KernelLevel<'_>,
    b: Option<(KernelLevel<'_>, repeat::Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        let n = u.len().min(v.len()).min(out.len());
        let whole = if n >= WIDE_RUN && crate::cpu::avx512() {
            n / 16 * 16
        } else {
            0
        };
        #[inline(always)]
        fn part(w: repeat::Weights<'_>, r: core::ops::Range<usize>) -> repeat::Weights<'_> {
            match w {
                repeat::Weights::Each(e) => repeat::Weights::Each(&e[r]),
                all => all,
            }
        }
        if whole > 0 {
            let b = b.map(|(l, w)| (l, part(w, 0..whole)));
            // SAFETY: the CPU has AVX-512; the levels are the kernel's;
            // the weights, where given per point, hold `whole` words.
            unsafe { repeat::bilinear16(a, b, &u[..whole], &v[..whole], &mut out[..whole]) };
        }
        if whole < n {
            let b = b.map(|(l, w)| (l, part(w, whole..n)));
            // SAFETY: the CPU has AVX2; as above, for the rest.
            unsafe { repeat::bilinear8(a, b, &u[whole..n], &v[whole..n], &mut out[whole..n]) };
        }
        return;
    }
    // SAFETY: the caller's contract, passed on.
    unsafe { repeat::bilinear4(a, b, u, v, out) }
}

/// How the LOD of a span is given.
#[derive(Clone, Copy)]
enum Lod<'a> {
    /// Per-point derivatives `[∂u/∂x, ∂v/∂x, ∂u/∂y, ∂v/∂y]`.
    Grad([&'a [f32]; 4]),
    /// One λ for every point (`textureLod`), with its plan where the
    /// caller has it (see [`FixedPlan`]).
    Fixed(f32, Option<FixedPlan>),
    /// A λ per point.
    PerPoint(&'a [f32]),
}

impl Texture {
    /// [`Texture::sample_rgba8`] at `n` points: `out[i]` is the sample at
    /// `(u[i], v[i])` with derivatives `d[0][i]` = ∂u/∂x, `d[1][i]` =
    /// ∂v/∂x, `d[2][i]` = ∂u/∂y, `d[3][i]` = ∂v/∂y; `n` the shortest
    /// length given. A point gives what it gives alone.
    ///
    /// ```
    /// use rasterops::texture::{Sampler, Texture};
    /// let mut tex = Texture::from_texels(4, 4, (0..16u8).map(|i| [i * 16, 0, 0, 255]).collect())?;
    /// tex.generate_mipmaps(false);
    /// let s = Sampler::default();
    /// let (u, v) = ([0.1, 0.6], [0.3, 0.9]);
    /// let d = [0.3f32; 2];
    /// let mut out = [[0u8; 4]; 2];
    /// tex.sample_grad_span_rgba8(&u, &v, [&d, &d, &d, &d], &s, &mut out);
    /// assert_eq!(out[1], tex.sample_rgba8(0.6, 0.9, [0.3; 4], &s));
    /// # Ok::<(), rasterops::Error>(())
    /// ```
    pub fn sample_grad_span_rgba8(&self, u: &[f32], v: &[f32], d: [&[f32]; 4], s: &Sampler, out: &mut [[u8; 4]]) {
        self.sample_span(u, v, Lod::Grad(d), s, out, &mut SpanScratch::<PIECE>::new())
    }

    /// [`Texture::sample_grad_span_rgba8`] with working arrays the caller
    /// keeps between calls.
    pub(crate) fn sample_grad_span_rgba8_in<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        d: [&[f32]; 4],
        s: &Sampler,
        out: &mut [[u8; 4]],
        scratch: &mut SpanScratch<N>,
    ) {
        self.sample_span(u, v, Lod::Grad(d), s, out, scratch)
    }

    /// [`Texture::sample_lod_rgba8`] at `n` points, point `i` at level of
    /// detail `lambda[i]`; each point gives what it gives alone.
    pub fn sample_lambda_span_rgba8(&self, u: &[f32], v: &[f32], lambda: &[f32], s: &Sampler, out: &mut [[u8; 4]]) {
        self.sample_span(u, v, Lod::PerPoint(lambda), s, out, &mut SpanScratch::<PIECE>::new())
    }

    /// [`Texture::sample_lod_span_rgba8`] with the caller's working arrays,
    /// and `plan`, where given, `fixed_plan(lambda, s)`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn sample_lod_span_rgba8_in<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        lambda: f32,
        plan: Option<FixedPlan>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        scratch: &mut SpanScratch<N>,
    ) {
        self.sample_span(u, v, Lod::Fixed(lambda, plan), s, out, scratch)
    }

    /// What `lambda` reads under `s` (see [`FixedPlan`]).
    pub(crate) fn fixed_plan(&self, lambda: f32, s: &Sampler) -> FixedPlan {
        fixed_plan(self, lambda, s)
    }

    /// [`Texture::sample_lod_rgba8`] at `n` points, all at level of detail
    /// `lambda`; each point gives what it gives alone.
    pub fn sample_lod_span_rgba8(&self, u: &[f32], v: &[f32], lambda: f32, s: &Sampler, out: &mut [[u8; 4]]) {
        self.sample_span(u, v, Lod::Fixed(lambda, None), s, out, &mut SpanScratch::<PIECE>::new())
    }

    fn sample_span<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch<N>,
    ) {
        #[cfg(rasterops_x86)]
        if crate::cpu::avx2() {
            // SAFETY: the functions only enable AVX2 for the compiler, and
            // the CPU has just been found to have it.
            return unsafe {
                match lod {
                    Lod::Grad(d) => self.sample_grad_avx2(u, v, d, s, out, sc),
                    Lod::Fixed(l, plan) => self.sample_fixed_avx2(u, v, l, plan, s, out, sc),
                    Lod::PerPoint(_) => self.sample_span_avx2(u, v, lod, s, out, sc),
                }
            };
        }
        self.sample_span_any(u, v, lod, s, out, sc)
    }

    /// The same loops compiled for AVX2 (8 lanes of 32 bits where the
    /// baseline has 4): same operations, so the same bits.
    #[cfg(rasterops_x86)]
    #[target_feature(enable = "avx2")]
    fn sample_span_avx2<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch<N>,
    ) {
        self.sample_span_any(u, v, lod, s, out, sc)
    }

    /// [`Texture::sample_span_avx2`] for one kind of LOD each: with the
    /// kind known, the other kinds' paths drop out, and with them the
    /// set-up the compiler hoists for them to the function's entry (a
    /// small triangle's span of 6 points paid about 200 instructions of
    /// it a call).
    #[cfg(rasterops_x86)]
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    fn sample_fixed_avx2<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        lambda: f32,
        plan: Option<FixedPlan>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch<N>,
    ) {
        self.sample_span_any(u, v, Lod::Fixed(lambda, plan), s, out, sc)
    }

    /// See [`Texture::sample_fixed_avx2`].
    #[cfg(rasterops_x86)]
    #[target_feature(enable = "avx2")]
    fn sample_grad_avx2<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        d: [&[f32]; 4],
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch<N>,
    ) {
        self.sample_span_any(u, v, Lod::Grad(d), s, out, sc)
    }

    #[inline(always)]
    fn sample_span_any<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch<N>,
    ) {
        let mut n = u.len().min(v.len()).min(out.len());
        match lod {
            Lod::Grad(d) => n = d.iter().fold(n, |n, d| n.min(d.len())),
            Lod::PerPoint(l) => n = n.min(l.len()),
            Lod::Fixed(..) => {}
        }
        // One piece (every span up to `N` points) outside the loop: in a
        // loop the compiler hoists every path's invariants to its entry,
        // which a short span pays for in full.
        if n <= N {
            return self.sample_piece(&u[..n], &v[..n], lod, s, &mut out[..n], sc);
        }
        let mut start = 0;
        while start < n {
            let end = (start + N).min(n);
            let piece_lod = match lod {
                Lod::Grad(d) => Lod::Grad(d.map(|d| &d[start..end])),
                Lod::PerPoint(l) => Lod::PerPoint(&l[start..end]),
                fixed => fixed,
            };
            self.sample_piece(&u[start..end], &v[start..end], piece_lod, s, &mut out[start..end], sc);
            start = end;
        }
    }

    /// One piece of at most `N` points.
    #[inline(always)]
    fn sample_piece<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch<N>,
    ) {
        let n = out.len().min(N);
        let out = &mut out[..n];
        // Finite, and within the range where the loops' conversions are
        // exact (texel coordinates in 1/256 below 2^31 at level 0, the
        // largest); borders and anisotropy are the float filters' too.
        let l0 = &self.levels[0];
        let finite = fixed_range(u, l0.width as f32 * 256.0) & fixed_range(v, l0.height as f32 * 256.0);
        let border = s.wrap_s == Wrap::ClampToBorder || s.wrap_t == Wrap::ClampToBorder;
        let aniso = matches!(lod, Lod::Grad(_)) && s.max_anisotropy > 1.0;
        if !finite && n > 1 && !border && !aniso {
            // Some points are not the loops': each point on its own.
            let mut one = SpanScratch::<1>::new();
            for i in 0..n {
                let lod = match lod {
                    Lod::Grad(d) => Lod::Grad(d.map(|d| &d[i..i + 1])),
                    Lod::PerPoint(l) => Lod::PerPoint(&l[i..i + 1]),
                    fixed => fixed,
                };
                self.sample_piece(&u[i..i + 1], &v[i..i + 1], lod, s, &mut out[i..i + 1], &mut one);
            }
            return;
        }
        if border || !finite || aniso {
            for (i, o) in out.iter_mut().enumerate() {
                *o = to_rgba8(match lod {
                    Lod::Grad(d) => self.sample(u[i], v[i], [d[0][i], d[1][i], d[2][i], d[3][i]], s),
                    Lod::Fixed(l, _) => self.sample_lod(u[i], v[i], l, s),
                    Lod::PerPoint(l) => self.sample_lod(u[i], v[i], l[i], s),
                });
            }
            return;
        }
        let SpanScratch {
            l1,
            wt,
            lin,
            lambda,
            first,
            second,
            bil,
        } = sc;
        // Per point: the first level, the second, the second's weight in
        // 1/256 and the filter (GL's rule, `LevelRule`). With one filter
        // both ways and no mipmaps λ decides nothing: level 0, no LOD.
        let top = (self.levels.len() - 1) as u32;
        if s.one_filter() {
            // Level 0 with the one filter: the whole piece is one run.
            let (u, v, linear, m) = (&u[..n], &v[..n], s.min_filter == Filter::Linear, padded(0, n, N));
            return self.sample_levels(0, None, linear, u, v, s, out, (&mut first[..m], &mut second[..m]), bil);
        } else if let Lod::Fixed(l, plan) = lod {
            // One λ: one plan for the whole piece, then one run (or one
            // colour, where the levels it reads are).
            let (a, w, linear) = plan.unwrap_or_else(|| fixed_plan(self, l, s));
            if let Some(c) = self.constant_of_plan(a, w) {
                return out.fill(c);
            }
            let (u, v, m) = (&u[..n], &v[..n], padded(0, n, N));
            if w != 0 {
                wt[..m].fill(w);
            }
            let b = (w != 0).then(|| ((a + 1).min(top), &wt[..m]));
            return self.sample_levels(a, b, linear, u, v, s, out, (&mut first[..m], &mut second[..m]), bil);
        } else {
            // A short piece (a small triangle's span): LOD, plan and
            // samples in registers, where its points read one pair of levels;
            // where they read several, its plan in the arrays.
            let mut planned = false;
            if let Lod::Grad(d) = lod {
                if n <= LANES {
                    match self.trilinear_in_registers(u, v, d, s, out) {
                        Short::Sampled => return,
                        Short::Planned(level, weight) => {
                            l1[..n].copy_from_slice(&level[..n]);
                            wt[..n].copy_from_slice(&weight[..n]);
                            lin[..n].fill(1);
                            planned = true;
                        }
                        Short::Declined => {}
                    }
                }
            }
            // Pieces of up to two vectors plan in registers too (the
            // tunnel: 396.5 -> 390.3 instructions/px); longer ones through
            // the compiler's loops, which beat eight at a time there (the
            // floor's pieces of 128: 57.2 against 60.1).
            if !planned && n > LANES && n <= 2 * LANES {
                if let Lod::Grad(d) = lod {
                    planned = self.plan_in_registers(d, s, n, l1, wt, lin);
                }
            }
            if !planned {
                match lod {
                    Lod::Grad(d) => self.lod_piece(d, s, &mut lambda[..n]),
                    Lod::Fixed(l, _) => lambda[..n].fill(l),
                    Lod::PerPoint(l) => lambda[..n].copy_from_slice(&l[..n]),
                }
                let rule = LevelRule::new(s, self.levels.len());
                plan_piece(&lambda[..n], &rule, l1, wt, lin);
            }
        }
        // Runs of points that read the same two levels with one filter go
        // through the array loops; a run is usually the whole piece.
        let mut start = 0;
        while start < n {
            // The second level is the next one up (the top one alone reads
            // with weight 0).
            let (a, f) = (l1[start], lin[start]);
            let b = (a + 1).min(top);
            // The common case, a whole uniform piece, in one vectorized
            // pass; else find the run's end point by point.
            let same = |i: usize| (l1[i] == a) & (lin[i] == f);
            let uniform = (start..n).fold(true, |ok, i| ok & same(i));
            let mut end = if uniform { n } else { start + 1 };
            while end < n && same(end) {
                end += 1;
            }
            let (u, v, r) = (&u[start..end], &v[start..end], start..end);
            let lanes = start..start + padded(start, end - start, N);
            let blend = wt[r.clone()].iter().any(|&w| w != 0).then(|| (b, &wt[lanes.clone()]));
            let scratch = (&mut first[lanes.clone()], &mut second[lanes]);
            self.sample_levels(a, blend, f != 0, u, v, s, &mut out[r], scratch, bil);
            start = end;
        }
    }

    /// The points' samples of level `a` with the filter `linear`, blended
    /// with level `b.0` at the weights `b.1` (in 1/256, as long as the
    /// scratch arrays: the points' and any padded lanes') where given,
    /// into `out`: in registers where `bilinear_in_registers` takes them,
    /// else through `filter_level` and `blend_levels` with the two arrays
    /// of `scratch` (the same bits either way).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn sample_levels<const N: usize>(
        &self,
        a: u32,
        b: Option<(u32, &[u32])>,
        linear: bool,
        u: &[f32],
        v: &[f32],
        s: &Sampler,
        out: &mut [[u8; 4]],
        (first, second): (&mut [u32], &mut [u32]),
        bil: &mut BilinearScratch<N>,
    ) {
        let n = out.len();
        if linear && self.bilinear_in_registers(a, b.map(|(k, w)| (k, &w[..n])), u, v, s, out) {
            return;
        }
        self.filter_level(a, linear, u, v, s, first, bil);
        if let Some((k, w)) = b {
            self.filter_level(k, linear, u, v, s, second, bil);
            blend_levels(first, second, w);
        }
        for (o, &p) in out.iter_mut().zip(&first[..n]) {
            *o = p.to_le_bytes();
        }
    }

    /// Bilinear samples of level `a`, blended with level `b.0` at the
    /// weights `b.1` where given, straight into `out`, where both levels
    /// repeat with power-of-two sides and the CPU has AVX2 (the same bits
    /// as `filter_level` and `blend_levels`); false, writing nothing,
    /// elsewhere.
    #[inline(always)]
    fn bilinear_in_registers(
        &self,
        a: u32,
        b: Option<(u32, &[u32])>,
        u: &[f32],
        v: &[f32],
        s: &Sampler,
        out: &mut [[u8; 4]],
    ) -> bool {
        #[cfg(rasterops_x86)]
        {
            let Some(la) = self.kernel_level(a, s) else {
                return false;
            };
            let lb = match b {
                Some((k, w)) => match self.kernel_level(k, s) {
                    Some(lb) => Some((lb, w)),
                    None => return false,
                },
                None => None,
            };
            let n = u.len().min(v.len()).min(out.len());
            if lb.is_some_and(|(_, w)| w.len() < n) || !crate::cpu::avx2() {
                return false;
            }
            // SAFETY: AVX2, just detected; the weights hold n words.
            unsafe { run_kernel(la, lb.map(|(l, w)| (l, repeat::Weights::Each(w))), u, v, out) };
            return true;
        }
        #[cfg(not(rasterops_x86))]
        let _ = (a, b, u, v, s, out);
        #[allow(unreachable_code)]
        false
    }

    /// Level `k` as the vector kernel reads it, where it repeats both ways
    /// with power-of-two sides.
    #[inline(always)]
    fn kernel_level(&self, k: u32, s: &Sampler) -> Option<KernelLevel<'_>> {
        let l = self.levels.get(k as usize)?;
        (s.wrap_s == Wrap::Repeat
            && s.wrap_t == Wrap::Repeat
            && l.width.is_power_of_two()
            && l.height.is_power_of_two())
        .then(|| (&l.texels[..l.width as usize * l.height as usize], [l.width, l.height]))
    }

    /// `plan` (from [`Texture::fixed_plan`] under `s`) made ready for the
    /// vector kernel, where it reads bilinear levels that the kernel takes
    /// and the CPU has AVX2: what a triangle whose pixels share one λ
    /// samples every span with, nothing about the levels asked again.
    pub(crate) fn kernel_plan(&self, (a, w, linear): FixedPlan, s: &Sampler) -> Option<KernelPlan<'_>> {
        {
            // The choice `sample_piece` makes: without mipmaps, one filter
            // both ways reads level 0 whatever the plan.
            let (a, w, linear) = if s.one_filter() {
                (0, 0, s.min_filter == Filter::Linear)
            } else {
                (a, w, linear)
            };
            let top = (self.levels.len() - 1) as u32;
            let b = match w {
                0 => None,
                w => Some((self.kernel_level((a + 1).min(top), s)?, w)),
            };
            let l0 = &self.levels[0];
            linear.then_some(()).and(self.kernel_level(a, s)).map(|a| KernelPlan {
                a,
                b,
                scale: [l0.width as f32 * 256.0, l0.height as f32 * 256.0],
            })
        }
    }
    /// Trilinear samples (a linear magnification filter) of at most eight
    /// points from their derivatives, as `lod_piece`, `plan_piece` and the
    /// run loop give them, with the LOD and the plan in registers
    /// (`short::trilinear_plan`). Where the points' levels differ, or
    /// `bilinear_in_registers` declines the levels, it writes nothing and
    /// gives the plan to the run loop (so it is not computed twice); where a
    /// footprint is NaN, nothing.
    #[inline(always)]
    fn trilinear_in_registers(&self, u: &[f32], v: &[f32], d: [&[f32]; 4], s: &Sampler, out: &mut [[u8; 4]]) -> Short {
        #[cfg(rasterops_x86)]
        {
            let n = u.len().min(v.len()).min(out.len()).min(LANES);
            let Some(k) = self.register_plan(d, s, n).filter(|_| n > 0) else {
                return Short::Declined;
            };
            let top = (self.levels.len() - 1) as u32;
            let (mut level, mut weight) = ([0u32; LANES], [0u32; LANES]);
            // SAFETY: the CPU has AVX2; every slice of d holds n ≤ 8 points.
            if !unsafe { short::trilinear_plan(d.map(|d| &d[..n]), &k, &mut level, &mut weight) } {
                return Short::Declined;
            }
            let a = level[0];
            if level[..n].iter().any(|&l| l != a) {
                return Short::Planned(level, weight);
            }
            let b = weight[..n]
                .iter()
                .any(|&w| w != 0)
                .then(|| ((a + 1).min(top), &weight[..n]));
            return if self.bilinear_in_registers(a, b, &u[..n], &v[..n], s, &mut out[..n]) {
                Short::Sampled
            } else {
                Short::Planned(level, weight)
            };
        }
        #[cfg(not(rasterops_x86))]
        let _ = (u, v, d, s, out);
        #[allow(unreachable_code)]
        Short::Declined
    }

    /// `short::trilinear_plan`'s constants, where it applies to the first
    /// `n` points of `d` under `s`: `LINEAR_MIPMAP_LINEAR` with `LINEAR`
    /// magnification, every slice that long, and AVX2.
    #[cfg(rasterops_x86)]
    #[inline(always)]
    fn register_plan(&self, d: [&[f32]; 4], s: &Sampler, n: usize) -> Option<PlanConsts> {
        let trilinear = s.min_filter == Filter::LinearMipmapLinear && s.mag_filter == Filter::Linear;
        (trilinear && d.iter().all(|d| d.len() >= n) && crate::cpu::avx2()).then(|| PlanConsts::new(self, s))
    }

    /// `lod_piece` then `plan_piece` for the first `n` points, eight at a
    /// time in registers (`short::trilinear_plan`), for
    /// `LINEAR_MIPMAP_LINEAR` with `LINEAR` magnification, where every point
    /// filters bilinearly. False, with nothing decided, without AVX2, for
    /// other filters, or where a derivative is NaN.
    #[inline(always)]
    fn plan_in_registers<const N: usize>(
        &self,
        d: [&[f32]; 4],
        s: &Sampler,
        n: usize,
        l1: &mut [u32; N],
        wt: &mut [u32; N],
        lin: &mut [u32; N],
    ) -> bool {
        #[cfg(rasterops_x86)]
        {
            let n = n.min(N);
            let Some(k) = self.register_plan(d, s, n) else {
                return false;
            };
            for start in (0..n).step_by(LANES) {
                let end = (start + LANES).min(n);
                let (mut level, mut weight) = ([0u32; LANES], [0u32; LANES]);
                // SAFETY: the CPU has AVX2; every slice of d holds the
                // points start..end, at most 8.
                if !unsafe { short::trilinear_plan(d.map(|d| &d[start..end]), &k, &mut level, &mut weight) } {
                    return false;
                }
                l1[start..end].copy_from_slice(&level[..end - start]);
                wt[start..end].copy_from_slice(&weight[..end - start]);
            }
            lin[..n].fill(1);
            return true;
        }
        #[cfg(not(rasterops_x86))]
        let _ = (d, s, n, l1, wt, lin);
        #[allow(unreachable_code)]
        false
    }

    /// One level's samples of a run: the masked loops for a power-of-two
    /// repeating level, the general wraps otherwise.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn filter_level<const N: usize>(
        &self,
        level: u32,
        linear: bool,
        u: &[f32],
        v: &[f32],
        s: &Sampler,
        out: &mut [u32],
        bil: &mut BilinearScratch<N>,
    ) {
        let l = &self.levels[level as usize];
        let masked = s.wrap_s == Wrap::Repeat
            && s.wrap_t == Wrap::Repeat
            && l.width.is_power_of_two()
            && l.height.is_power_of_two();
        let clamped = s.wrap_s == Wrap::ClampToEdge && s.wrap_t == Wrap::ClampToEdge;
        // `out` may run past the points into padded lanes (see `padded`):
        // only the bilinear blends use them.
        let n = u.len().min(out.len());
        match (masked, linear) {
            (true, true) => bilinear_piece::<N, false>(l, u, v, out, bil),
            (false, true) if clamped => bilinear_piece::<N, true>(l, u, v, out, bil),
            (true, false) => nearest_piece::<N, false>(l, u, v, &mut out[..n], &mut bil.idx),
            (false, false) if clamped => nearest_piece::<N, true>(l, u, v, &mut out[..n], &mut bil.idx),
            (false, true) => bilinear_wrapped(l, u, v, s, &mut out[..n]),
            (false, false) => nearest_wrapped(l, u, v, s, &mut out[..n]),
        }
    }
}

impl Texture {
    /// [`Texture::lod`] of every point, in a loop without branches (the
    /// same operations, so the same bits).
    #[inline(always)]
    fn lod_piece(&self, d: [&[f32]; 4], s: &Sampler, out: &mut [f32]) {
        let (w, h) = (self.levels[0].width as f32, self.levels[0].height as f32);
        let max_abs = s.lod_mode == super::LodMode::MaxAbs;
        let n = out.len();
        // Slices of the one length, so that the loop has no bounds checks
        // and vectorizes.
        let (d0, d1, d2, d3) = (&d[0][..n], &d[1][..n], &d[2][..n], &d[3][..n]);
        for (i, o) in out.iter_mut().enumerate() {
            let (ux, vx, uy, vy) = (d0[i] * w, d1[i] * h, d2[i] * w, d3[i] * h);
            let lambda = if max_abs {
                crate::float::log2_branchless(ux.abs().max(vx.abs()).max(uy.abs()).max(vy.abs()))
            } else {
                0.5 * crate::float::log2_branchless((ux * ux + vx * vx).max(uy * uy + vy * vy))
            };
            *o = s.clamp_lod(lambda + s.lod_bias);
        }
    }
}

/// The plan of one λ for a whole piece: `plan_piece`'s first level,
/// weight of the level above and filter, for a single point.
#[inline(always)]
pub(super) fn fixed_plan(tex: &Texture, lambda: f32, s: &Sampler) -> (u32, u32, bool) {
    let rule = LevelRule::new(s, tex.levels.len());
    let (mut a, mut w, mut linear) = ([0u32; 1], [0u32; 1], [0u32; 1]);
    plan_piece(&[lambda], &rule, &mut a, &mut w, &mut linear);
    (a[0], w[0], linear[0] != 0)
}

/// [`LevelRule::levels`] of every λ of a piece, in a loop without branches:
/// the first level, the weight in 1/256 of the level above it
/// (`a + (b − a)·w/256` of [`lerp8`], rounded) and 1 for a bilinear filter.
#[inline(always)]
fn plan_piece<const N: usize>(
    lambda: &[f32],
    rule: &LevelRule,
    l1: &mut [u32; N],
    wt: &mut [u32; N],
    lin: &mut [u32; N],
) {
    let n = lambda.len().min(N);
    let (lambda, l1, wt, lin) = (&lambda[..n], &mut l1[..n], &mut wt[..n], &mut lin[..n]);
    rule.each(
        |i, (d, f, linear)| {
            // `weight8`, with the conversion that vectorizes (f is in [0, 1]).
            let w = (to_i32(f * 256.0 + 0.5) as u32).min(256);
            // A full weight reads the second level alone: lerp8(a, b, 256)
            // is b exactly, so start from it (runs of weight 0 skip a level).
            let full = w == 256;
            let d = d + u32::from(full);
            l1[i] = d;
            wt[i] = if full { 0 } else { w };
            lin[i] = u32::from(linear);
        },
        lambda,
    );
}

/// `x as i32` for `x` inside i32's range, as the plain truncating
/// conversion, which vectorizes where the saturating `as` does not.
/// Outside the range (or NaN) the result is clamped, not `as`'s: callers
/// check their range first.
#[inline(always)]
pub(super) fn to_i32(x: f32) -> i32 {
    // max/min return the non-NaN operand: c is a number in range (clamp
    // would pass NaN through).
    #[allow(clippy::manual_clamp)]
    let c = x.max(-2_147_483_648.0).min(2_147_483_520.0);
    // SAFETY: c is not NaN and lies in [−2^31, 2^31 − 128], where the
    // conversion is defined.
    unsafe { c.to_int_unchecked::<i32>() }
}

/// `floorf(x) as i64`, truncated to i32, for |x| < 2^31 (see [`to_i32`]).
#[inline(always)]
fn floor_i32(x: f32) -> i32 {
    let t = to_i32(x);
    t - i32::from(t as f32 > x)
}

/// Nearest texels of a power-of-two, repeating level, or with `CLAMP` of
/// any level clamped to its edges on both axes (as [`nearest_wrapped`]).
#[inline(always)]
fn nearest_piece<const N: usize, const CLAMP: bool>(
    l: &Level,
    u: &[f32],
    v: &[f32],
    out: &mut [u32],
    idx: &mut [u32; N],
) {
    let (wf, hf) = (l.width as f32, l.height as f32);
    let (mw, mh, shift) = (l.width - 1, l.height - 1, l.width.trailing_zeros());
    let (wi, hi) = (l.width as i32 - 1, l.height as i32 - 1);
    let n = out.len();
    let (u, v) = (&u[..n], &v[..n]);
    for i in 0..n {
        // The float sampler's floor, then the repeat mask (only the low
        // bits of the texel index matter), or the clamp to the edges.
        let (x, y) = (floor_i32(u[i] * wf), floor_i32(v[i] * hf));
        idx[i] = if CLAMP {
            y.clamp(0, hi) as u32 * l.width + x.clamp(0, wi) as u32
        } else {
            ((y as u32 & mh) << shift) | (x as u32 & mw)
        };
    }
    // Every level holds at least width × height texels (its constructors
    // check), and every index above is within them.
    let t = &l.texels[..l.width as usize * l.height as usize];
    #[cfg(rasterops_x86)]
    let done = if n >= LANES && crate::cpu::avx2() && !super::repeat::loads_pay() {
        // SAFETY: the CPU has AVX2; every index is below t.len() (above).
        unsafe { short::gather(t, [&mut idx[..n]]) }
    } else {
        0
    };
    #[cfg(not(rasterops_x86))]
    let done = 0;
    for (o, &k) in out[..done].iter_mut().zip(idx.iter()) {
        *o = k;
    }
    for (o, &k) in out[done..].iter_mut().zip(idx[done..].iter()) {
        *o = u32::from_le_bytes(t[k as usize]);
    }
}

/// Bilinear samples of a power-of-two, repeating level (or with `CLAMP`,
/// of any level clamped to its edges on both axes), in 1/256 texel
/// weights: texel centres at half texels, the four around a point blended
/// by the 1/256 fractions of its position between them. The same indices
/// and weights as [`bilinear_wrapped`] for those wraps.
#[inline(always)]
fn bilinear_piece<const N: usize, const CLAMP: bool>(
    l: &Level,
    u: &[f32],
    v: &[f32],
    out: &mut [u32],
    sc: &mut BilinearScratch<N>,
) {
    // The points, and the lanes the blends may run over (`padded`).
    let lanes = out.len().min(N);
    let n = u.len().min(v.len()).min(lanes);
    let (wf, hf) = (l.width as f32, l.height as f32);
    let (mw, mh, shift) = (l.width - 1, l.height - 1, l.width.trailing_zeros());
    let BilinearScratch {
        fx,
        fy,
        right,
        bottom,
        corner,
        ..
    } = sc;
    let (u, v) = (&u[..n], &v[..n]);
    // Texel indices of the four corners (row · 2^shift | column, each
    // masked to the level; or row · width + column, each clamped to it),
    // then the texels in their place.
    let (wi, hi) = (l.width as i32 - 1, l.height as i32 - 1);
    for i in 0..n {
        let x = to_i32(u[i] * wf * 256.0 - 128.0);
        let y = to_i32(v[i] * hf * 256.0 - 128.0);
        fx[i] = (x & 255) as u32;
        fy[i] = (y & 255) as u32;
        if CLAMP {
            let (cx, cy) = (x >> 8, y >> 8);
            let (c0, c1) = (cx.clamp(0, wi) as u32, (cx + 1).clamp(0, wi) as u32);
            let (r0, r1) = (cy.clamp(0, hi) as u32 * l.width, (cy + 1).clamp(0, hi) as u32 * l.width);
            out[i] = r0 + c0;
            right[i] = r0 + c1;
            bottom[i] = r1 + c0;
            corner[i] = r1 + c1;
        } else {
            let (c0, r0) = ((x >> 8) as u32 & mw, (y >> 8) as u32 & mh);
            let (c1, r1) = ((c0 + 1) & mw, (r0 + 1) & mh);
            out[i] = (r0 << shift) | c0;
            right[i] = (r0 << shift) | c1;
            bottom[i] = (r1 << shift) | c0;
            corner[i] = (r1 << shift) | c1;
        }
    }
    // Every level of a texture holds at least width × height texels (its
    // constructors check), so this never panics; it bounds the reads below.
    let t = &l.texels[..l.width as usize * l.height as usize];
    // With AVX2, eight texels of each corner per gather where gathers beat
    // loads (`repeat::loads_pay`); the rest (and without AVX2, or with slow
    // gathers, all) one loop for the four corners: four loads and stores
    // per turn.
    #[cfg(rasterops_x86)]
    let done = if n >= LANES && crate::cpu::avx2() && !super::repeat::loads_pay() {
        let idx = [&mut out[..n], &mut right[..n], &mut bottom[..n], &mut corner[..n]];
        // SAFETY: the CPU has AVX2; every index was built above within
        // the level (masked or clamped), so each is below t.len().
        unsafe { short::gather(t, idx) }
    } else {
        0
    };
    #[cfg(not(rasterops_x86))]
    let done = 0;
    for i in done..n {
        for k in [&mut out[i], &mut right[i], &mut bottom[i], &mut corner[i]] {
            debug_assert!((*k as usize) < t.len());
            // SAFETY: every k was just built above as (r << shift) | c with
            // r ≤ height − 1 and c ≤ width − 1 = 2^shift − 1 (the masks),
            // or as r · width + c with r and c clamped to the same, so
            // k ≤ width · height − 1 < t.len(). The checked index costs
            // a compare and branch per texel, 4 per sample (callgrind:
            // 148.7 M against 136.0 M instructions for the floor frame).
            *k = u32::from_le_bytes(unsafe { *t.get_unchecked(*k as usize) });
        }
    }
    // The three blends in one loop (top row, bottom row, then between
    // them): one pass over the arrays. A short run, padded to whole
    // vectors, is one or two vector passes; the compiler's loop would run
    // it a point at a time.
    // With AVX2 every whole vector goes through the 16-bit multiplies of
    // `short` (the compiler's loop multiplies in 32 bits, two µops each).
    #[cfg(rasterops_x86)]
    let done = if crate::cpu::avx2() {
        let whole = if lanes <= SHORT_LANES && lanes.is_multiple_of(LANES) {
            lanes
        } else {
            n / LANES * LANES
        };
        let a = [
            &right[..whole],
            &bottom[..whole],
            &corner[..whole],
            &fx[..whole],
            &fy[..whole],
        ];
        // SAFETY: the CPU has AVX2; every slice holds `whole` words.
        unsafe { short::bilinear(&mut out[..whole], a) };
        whole
    } else {
        0
    };
    #[cfg(not(rasterops_x86))]
    let done = 0;
    let (right, bottom, corner, fx, fy) = (&right[..n], &bottom[..n], &corner[..n], &fx[..n], &fy[..n]);
    for i in done..n {
        let top = lerp8(out[i], right[i], fx[i]);
        out[i] = lerp8(top, lerp8(bottom[i], corner[i], fx[i]), fy[i]);
    }
}

/// 32-bit lanes of an AVX2 vector.
const LANES: usize = 8;

/// Runs of at most this many lanes take the explicit vector blends.
const SHORT_LANES: usize = 2 * LANES;

/// Runs of at least this many points take the sixteen-lane kernel where
/// the CPU has AVX-512 (see `bilinear_in_registers`).
#[cfg(rasterops_x86)]
const WIDE_RUN: usize = 64;

/// What `trilinear_in_registers` did with a short piece.
#[cfg_attr(not(rasterops_x86), allow(dead_code))]
enum Short {
    /// Its samples are written.
    Sampled,
    /// Its points' first levels and weights, for the run loop: they read
    /// more than one pair of levels (or levels the register kernel does
    /// not take).
    Planned([u32; LANES], [u32; LANES]),
    /// Nothing: the general path's.
    Declined,
}

/// The lanes the blends of a run of `len` points from `start` run over:
/// for a short run, `len` rounded up to whole vectors where the working
/// arrays (of `cap` words) hold them. The extra lanes blend whatever the
/// arrays hold there (initialised words, weights of at most 256, from
/// earlier pieces) and are never read back as samples.
#[inline(always)]
fn padded(start: usize, len: usize, cap: usize) -> usize {
    let lanes = len.next_multiple_of(LANES);
    if lanes <= SHORT_LANES && start + lanes <= cap {
        lanes
    } else {
        len
    }
}

/// `a ← lerp8(a, b, w)` between two levels' samples, through the vector
/// blends for a padded short run.
#[inline(always)]
fn blend_levels(a: &mut [u32], b: &[u32], w: &[u32]) {
    let n = a.len().min(b.len()).min(w.len());
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        let whole = n / LANES * LANES;
        // SAFETY: the CPU has AVX2; b and w hold at least `whole` words.
        unsafe { short::levels(&mut a[..whole], &b[..whole], &w[..whole]) };
        return lerp_words(&mut a[whole..n], &b[whole..n], &w[whole..n]);
    }
    lerp_words(&mut a[..n], &b[..n], &w[..n])
}

/// The AVX2 twins of the short-span blends, gathers and register plans.
#[cfg(rasterops_x86)]
mod short;

/// What the register plans (`short::trilinear_plan`, [`line_levels`])
/// need of the texture and the sampler.
pub(super) struct PlanConsts {
    /// Level 0's width and height (for the footprints of
    /// `short::trilinear_plan`).
    #[cfg(rasterops_x86)]
    pub size: [f32; 2],
    #[cfg(rasterops_x86)]
    pub max_abs: bool,
    pub bias: f32,
    /// `min_lod`, `max_lod`.
    pub lod: [f32; 2],
    /// The top level's index.
    pub top: f32,
    /// The brilinear band, for `LodMode::Brilinear`.
    pub band: Option<f32>,
}

impl PlanConsts {
    /// `plan_lanes` of one λ (before bias and clamps), in scalar
    /// code: the same operations, so the same level and weight. Only
    /// for the exact LOD (no brilinear band).
    #[inline(always)]
    pub(super) fn plan_one(&self, lambda: f32) -> (u32, u32) {
        debug_assert!(self.band.is_none());
        let l = lambda + self.bias;
        let l = if l < self.lod[0] { self.lod[0] } else { l };
        let l = if l > self.lod[1] { self.lod[1] } else { l };
        let lam = if l.is_nan() { 0.0 } else { l };
        if lam <= 0.0 {
            return (0, 0);
        }
        let ll = lam.min(self.top);
        let d = to_i32(ll);
        let f = if d as f32 >= self.top { 0.0 } else { ll - d as f32 };
        let w = (to_i32(f * 256.0 + 0.5) as u32).min(256);
        if w == 256 {
            (d as u32 + 1, 0)
        } else {
            (d as u32, w)
        }
    }

    /// What `lod_piece` and `plan_piece` read of `tex` and `s`.
    pub(super) fn new(tex: &Texture, s: &Sampler) -> Self {
        use crate::texture::LodMode;
        PlanConsts {
            #[cfg(rasterops_x86)]
            size: [tex.levels[0].width as f32, tex.levels[0].height as f32],
            #[cfg(rasterops_x86)]
            max_abs: s.lod_mode == LodMode::MaxAbs,
            bias: s.lod_bias,
            lod: [s.min_lod, s.max_lod],
            top: (tex.levels.len() - 1) as f32,
            band: (s.lod_mode == LodMode::Brilinear).then_some(s.brilinear_band),
        }
    }
}

/// The first level and weight of each point of a piece whose λ before
/// bias and clamps at point i is max(x[0] + i·x[1], y[0] + i·y[1]) (a
/// `LodLine`'s model): `short::line_plan` where the CPU has AVX2, else the
/// same operations a point at a time ([`PlanConsts::plan_one`]; `max` as
/// `vmaxps` takes it, the second operand where either is NaN).
/// `levels` and `weights` are of one length, a multiple of 8.
fn line_levels(lines: [[f32; 2]; 2], k: &PlanConsts, levels: &mut [u32], weights: &mut [u32]) {
    #[cfg(rasterops_x86)]
    if crate::cpu::avx2() {
        // SAFETY: the CPU has AVX2; the caller gives whole vectors.
        return unsafe { short::line_plan(lines, k, levels, weights) };
    }
    let [x, y] = lines;
    for (i, (l, w)) in levels.iter_mut().zip(weights.iter_mut()).enumerate() {
        let fi = i as f32;
        let (a, b) = (x[0] + fi * x[1], y[0] + fi * y[1]);
        (*l, *w) = k.plan_one(if a > b { a } else { b });
    }
}

/// Nearest texels of any level under any wrap but the border's (the
/// float sampler's): the same floor, then `wrap_index` on each axis.
fn nearest_wrapped(l: &Level, u: &[f32], v: &[f32], s: &Sampler, out: &mut [u32]) {
    let (wf, hf) = (l.width as f32, l.height as f32);
    for ((o, &u), &v) in out.iter_mut().zip(u).zip(v) {
        let x = wrap_index(floor_i32(u * wf) as i64, l.width, s.wrap_s).unwrap_or(0);
        let y = wrap_index(floor_i32(v * hf) as i64, l.height, s.wrap_t).unwrap_or(0);
        *o = u32::from_le_bytes(l.at(x, y));
    }
}

/// [`bilinear_piece`] for any level under any wrap but the border's: the
/// same 1/256 positions, each corner's column and row through
/// `wrap_index`.
fn bilinear_wrapped(l: &Level, u: &[f32], v: &[f32], s: &Sampler, out: &mut [u32]) {
    let (wf, hf) = (l.width as f32, l.height as f32);
    let pair = |k: i32, size: u32, wrap: Wrap| {
        let at = |i: i64| wrap_index(i, size, wrap).unwrap_or(0);
        (at((k >> 8) as i64), at((k >> 8) as i64 + 1))
    };
    for ((o, &u), &v) in out.iter_mut().zip(u).zip(v) {
        let x = to_i32(u * wf * 256.0 - 128.0);
        let y = to_i32(v * hf * 256.0 - 128.0);
        let ((c0, c1), (r0, r1)) = (pair(x, l.width, s.wrap_s), pair(y, l.height, s.wrap_t));
        let at = |c: u32, r: u32| u32::from_le_bytes(l.at(c, r));
        let top = lerp8(at(c0, r0), at(c1, r0), (x & 255) as u32);
        let bottom = lerp8(at(c0, r1), at(c1, r1), (x & 255) as u32);
        *o = lerp8(top, bottom, (y & 255) as u32);
    }
}

/// `a ← lerp8(a, b, w)` for every word: `a + (b − a)·w/256` per byte,
/// rounded (w in 0..=256).
#[inline(always)]
fn lerp_words(a: &mut [u32], b: &[u32], w: &[u32]) {
    for ((a, &b), &w) in a.iter_mut().zip(b).zip(w) {
        *a = lerp8(*a, b, w);
    }
}

#[cfg(test)]
mod tests;
