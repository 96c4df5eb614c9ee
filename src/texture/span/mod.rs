//! The fixed-point RGBA8 sampler, the only one: many points at once, as
//! loops over arrays (coordinates, then level choice, then texel fetches,
//! then byte-wise filtering) that the compiler turns into SIMD. A single
//! point ([`Texture::sample_rgba8`]) is a span of one, through the same
//! code with one-element arrays. Samples the 8-bit filters do not serve
//! (borders, anisotropy, non-finite or huge coordinates) are the float
//! sampler's, rounded.
//!
//! The sampler is in four parts: the entries and the piece loop here,
//! the plans (`plan.rs`: LOD, levels and weights, the kernel's plans),
//! the loops over one level (`loops.rs`), and the instruction-set
//! choices (`simd/`: the vector kernel's widths, gathers, the AVX2
//! twins), the only part that asks the CPU.

mod loops;
mod plan;
mod simd;

pub(super) use loops::to_i32;
use loops::{bilinear_piece, bilinear_wrapped, nearest_piece, nearest_wrapped};
use plan::{fixed_plan, fixed_range, plan_piece, KernelLevel};
pub(crate) use plan::{FixedPlan, KernelPlan, LinePlan};

use super::repeat;
use super::{to_rgba8, Filter, LevelRule, Sampler, Texture, Wrap};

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
                fx: z,
                fy: z,
                right: z,
                bottom: z,
                corner: z,
            },
        }
    }
}

/// The end of the run of points from `start` that read the same first
/// level with the same filter. The common case, a whole uniform piece,
/// is found in one vectorised pass; else the end point by point.
#[inline(always)]
fn run_end(l1: &[u32], lin: &[u32], start: usize) -> usize {
    let n = l1.len().min(lin.len());
    let same = |i: usize| (l1[i] == l1[start]) & (lin[i] == lin[start]);
    if (start..n).fold(true, |ok, i| ok & same(i)) {
        return n;
    }
    let mut end = start + 1;
    while end < n && same(end) {
        end += 1;
    }
    end
}

/// The levels a run of points reads: level `a` with the filter `linear`,
/// blended with level `b.0` at the weights `b.1` (in 1/256) where given.
#[derive(Clone, Copy)]
struct Levels<'a> {
    a: u32,
    b: Option<(u32, &'a [u32])>,
    linear: bool,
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

/// `t / c` rounded to nearest, half up (`(2t + c) / 2c`), for sums `t` of
/// `c` bytes (at most 255 · c) and counts `c` of 1 to 16 (0 for `c = 0`), by a
/// multiply: `⌈2^24 / 2c⌉` is exact over that range (tested for every pair).
#[inline(always)]
fn mean_rounded(t: u32, c: u32) -> u8 {
    const RECIP: [u64; 17] = {
        let mut r = [0u64; 17];
        let mut c = 1;
        while c <= 16 {
            r[c] = (1u64 << 24).div_ceil(2 * c as u64);
            c += 1;
        }
        r
    };
    ((u64::from(2 * t + c) * RECIP[c.min(16) as usize]) >> 24) as u8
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
    pub(crate) fn sample_lod_span_rgba8_in<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        (lambda, plan): (f32, Option<FixedPlan>),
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
        if self.sample_outside_loops(u, v, lod, s, out, sc) {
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
            let levels = Levels { a: 0, b: None, linear };
            return self.sample_levels(levels, [u, v], s, out, (&mut first[..m], &mut second[..m]), bil);
        }
        if let Lod::Fixed(l, plan) = lod {
            // One λ: one plan for the whole piece, then one run (or one
            // colour, where the levels it reads are).
            let FixedPlan {
                level: a,
                weight: w,
                linear,
            } = plan.unwrap_or_else(|| fixed_plan(self, l, s));
            if let Some(c) = self.constant_of_plan(a, w) {
                return out.fill(c);
            }
            let (u, v, m) = (&u[..n], &v[..n], padded(0, n, N));
            if w != 0 {
                wt[..m].fill(w);
            }
            let b = (w != 0).then(|| ((a + 1).min(top), &wt[..m]));
            let levels = Levels { a, b, linear };
            return self.sample_levels(levels, [u, v], s, out, (&mut first[..m], &mut second[..m]), bil);
        }
        if self.plan_points([u, v], lod, s, out, [l1, wt, lin], lambda) {
            return;
        }
        // Runs of points that read the same two levels with one filter go
        // through the array loops; a run is usually the whole piece.
        let mut start = 0;
        while start < n {
            // The second level is the next one up (the top one alone reads
            // with weight 0).
            let (a, linear) = (l1[start], lin[start] != 0);
            let next = (a + 1).min(top);
            let end = run_end(&l1[..n], &lin[..n], start);
            let (u, v, r) = (&u[start..end], &v[start..end], start..end);
            let lanes = start..start + padded(start, end - start, N);
            let blends = wt[r.clone()].iter().any(|&w| w != 0);
            let b = blends.then(|| (next, &wt[lanes.clone()]));
            let scratch = (&mut first[lanes.clone()], &mut second[lanes]);
            let levels = Levels { a, b, linear };
            self.sample_levels(levels, [u, v], s, &mut out[r], scratch, bil);
            start = end;
        }
    }

    /// The piece's samples where the fixed-point loops do not serve it,
    /// true where it wrote them: borders and anisotropy are the float
    /// filters'; so are points outside the range where the loops'
    /// conversions are exact (texel coordinates in 1/256 below 2^31 at
    /// level 0, the largest), each on its own.
    #[inline(always)]
    fn sample_outside_loops<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        sc: &mut SpanScratch<N>,
    ) -> bool {
        let n = out.len();
        let l0 = &self.levels[0];
        let finite = fixed_range(u, l0.width as f32 * 256.0) & fixed_range(v, l0.height as f32 * 256.0);
        let border = s.wrap_s == Wrap::ClampToBorder || s.wrap_t == Wrap::ClampToBorder;
        let aniso = matches!(lod, Lod::Grad(_)) && s.max_anisotropy > 1.0;
        if !finite && n > 1 && !border {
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
            return true;
        }
        if let (true, true, Lod::Grad(d)) = (aniso, !border && finite, lod) {
            self.sample_aniso_span(u, v, d, s, out, sc);
            return true;
        }
        if border || !finite || aniso {
            for (i, o) in out.iter_mut().enumerate() {
                *o = to_rgba8(match lod {
                    Lod::Grad(d) => self.sample(u[i], v[i], [d[0][i], d[1][i], d[2][i], d[3][i]], s),
                    Lod::Fixed(l, _) => self.sample_lod(u[i], v[i], l, s),
                    Lod::PerPoint(l) => self.sample_lod(u[i], v[i], l[i], s),
                });
            }
            return true;
        }
        false
    }

    /// Anisotropic samples through the fixed-point sampler: each point's
    /// probes ([`Texture::aniso_probes`], as the float sampler takes them)
    /// gathered into one span of points at their λ, sampled together, and
    /// each point the rounded mean of its probes. A probe costs what a
    /// trilinear sample costs.
    #[inline(always)]
    fn sample_aniso_span<const N: usize>(
        &self,
        u: &[f32],
        v: &[f32],
        d: [&[f32]; 4],
        s: &Sampler,
        out: &mut [[u8; 4]],
        scratch: &mut SpanScratch<N>,
    ) {
        // Points and probes a turn: small, as the arrays are zeroed at
        // every call (a piece at a time); chunk-sized ones and a scratch
        // of its own cost the floor a 13 KB memset a piece (callgrind).
        const POINTS: usize = 64;
        const CAP: usize = 128;
        let (mut pu, mut pv, mut pl) = ([0f32; CAP], [0f32; CAP], [0f32; CAP]);
        let mut probed = [[0u8; 4]; CAP];
        let (mut count, mut lambda, mut ax, mut ay) = ([0u32; POINTS], [0f32; POINTS], [0f32; POINTS], [0f32; POINTS]);
        let n = d
            .iter()
            .fold(out.len().min(u.len()).min(v.len()), |n, d| n.min(d.len()));
        let size = self.size_f32();
        let mut start = 0;
        while start < n {
            let end = (start + POINTS).min(n);
            // Every point's probes first, in a loop of its own over slices
            // of one length (no bounds checks: it vectorises).
            let m = end - start;
            let [d0, d1, d2, d3] = d.map(|d| &d[start..end]);
            let (c, l, x, y) = (&mut count[..m], &mut lambda[..m], &mut ax[..m], &mut ay[..m]);
            for j in 0..m {
                let p = crate::texture::aniso_probes_at([d0[j], d1[j], d2[j], d3[j]], size, s);
                (c[j], l[j], x[j], y[j]) = (p.count, p.lambda, p.axis.0, p.axis.1);
            }
            // Then the probes, as many points at a time as fit.
            // Two probes at every point (a floor at 2x, where the whole run
            // fits the probe arrays): placed in a loop that vectorises.
            let mid = super::PROBE_OFFSETS[2];
            if 2 * (end - start) <= CAP && count[..m].iter().all(|&c| c == 2) {
                let (u, v) = (&u[start..end], &v[start..end]);
                let (pu, pv, pl) = (&mut pu[..2 * m], &mut pv[..2 * m], &mut pl[..2 * m]);
                for j in 0..m {
                    for k in 0..2 {
                        pu[2 * j + k] = u[j] + ax[j] * mid[k];
                        pv[2 * j + k] = v[j] + ay[j] * mid[k];
                        pl[2 * j + k] = lambda[j];
                    }
                }
                let probes = (&pu[..], &pv[..], &pl[..]);
                self.mean_of_probes(probes, &count[..m], s, (&mut probed, scratch), &mut out[start..end]);
                start = end;
                continue;
            }
            let (mut m, mut first) = (0, start);
            for i in start..end {
                let j = i - start;
                let c = count[j].min(super::MAX_ANISOTROPY as u32);
                if m + c as usize > CAP {
                    let probes = (&pu[..m], &pv[..m], &pl[..m]);
                    let counts = &count[first - start..j];
                    self.mean_of_probes(probes, counts, s, (&mut probed, scratch), &mut out[first..i]);
                    (m, first) = (0, i);
                }
                let p = crate::texture::AnisoProbes {
                    count: c,
                    lambda: lambda[j],
                    axis: (ax[j], ay[j]),
                };
                for k in 0..c {
                    (pu[m], pv[m]) = p.at(u[i], v[i], k);
                    pl[m] = p.lambda;
                    m += 1;
                }
                count[j] = c;
            }
            let probes = (&pu[..m], &pv[..m], &pl[..m]);
            let counts = &count[first - start..end - start];
            self.mean_of_probes(probes, counts, s, (&mut probed, scratch), &mut out[first..end]);
            start = end;
        }
    }

    /// Samples the probes `(u, v, λ)`, then writes each point the rounded
    /// mean of its `counts[i]` probes, which follow each other (no probes:
    /// transparent black, as the float sampler gives NaN derivatives).
    #[inline(always)]
    fn mean_of_probes<const N: usize>(
        &self,
        (u, v, lambda): (&[f32], &[f32], &[f32]),
        counts: &[u32],
        s: &Sampler,
        (probed, scratch): (&mut [[u8; 4]], &mut SpanScratch<N>),
        out: &mut [[u8; 4]],
    ) {
        let m = u.len();
        self.sample_span(u, v, Lod::PerPoint(lambda), s, &mut probed[..m], scratch);
        // Two probes a point everywhere (a floor at 2x): each channel's
        // mean rounded half up is the byte average, in a loop that
        // vectorises.
        if counts.len() == out.len() && 2 * out.len() == m && counts.iter().all(|&c| c == 2) {
            for (o, p) in out.iter_mut().zip(probed[..m].chunks_exact(2)) {
                *o = core::array::from_fn(|ch| ((u16::from(p[0][ch]) + u16::from(p[1][ch]) + 1) >> 1) as u8);
            }
            return;
        }
        let mut at = 0;
        for (o, &c) in out.iter_mut().zip(counts) {
            // The four channels in 16-bit lanes (16 probes of 255 fit).
            let sum = probed[at..at + c as usize].iter().fold(0u64, |acc, p| {
                let w = u32::from_le_bytes(*p) as u64;
                acc + ((w & 0xff) | (w & 0xff00) << 8 | (w & 0xff_0000) << 16 | (w & 0xff00_0000) << 24)
            });
            *o = core::array::from_fn(|ch| mean_rounded((sum >> (16 * ch)) as u32 & 0xffff, c));
            at += c as usize;
        }
    }

    /// The first level, weight and filter of each point of a piece whose
    /// λ varies, into `[l1, wt, lin]`. A short piece (a small triangle's
    /// span) plans in registers, and where its points read one pair of
    /// levels is sampled there too: then true, with `out` written.
    #[inline(always)]
    fn plan_points<const N: usize>(
        &self,
        [u, v]: [&[f32]; 2],
        lod: Lod<'_>,
        s: &Sampler,
        out: &mut [[u8; 4]],
        [l1, wt, lin]: [&mut [u32; N]; 3],
        lambda: &mut [f32; N],
    ) -> bool {
        let n = out.len();
        if let Lod::Grad(d) = lod {
            if n <= LANES {
                match self.trilinear_in_registers(u, v, d, s, out) {
                    Short::Sampled => return true,
                    Short::Planned(level, weight) => {
                        l1[..n].copy_from_slice(&level[..n]);
                        wt[..n].copy_from_slice(&weight[..n]);
                        lin[..n].fill(1);
                        return false;
                    }
                    Short::Declined => {}
                }
            }
            // Pieces of up to two vectors plan in registers too (the
            // tunnel: 396.5 -> 390.3 instructions/px); longer ones through
            // the compiler's loops, which beat eight at a time there (the
            // floor's pieces of 128: 57.2 against 60.1).
            if n > LANES && n <= 2 * LANES && self.plan_in_registers(d, s, n, [&mut *l1, &mut *wt, &mut *lin]) {
                return false;
            }
        }
        match lod {
            Lod::Grad(d) => self.lod_piece(d, s, &mut lambda[..n]),
            Lod::Fixed(l, _) => lambda[..n].fill(l),
            Lod::PerPoint(l) => lambda[..n].copy_from_slice(&l[..n]),
        }
        let rule = LevelRule::new(s, self.levels.len());
        plan_piece(&lambda[..n], &rule, l1, wt, lin);
        false
    }

    /// The points' samples of level `a` with the filter `linear`, blended
    /// with level `b.0` at the weights `b.1` (in 1/256, as long as the
    /// scratch arrays: the points' and any padded lanes') where given,
    /// into `out`: in registers where `bilinear_in_registers` takes them,
    /// else through `filter_level` and `blend_levels` with the two arrays
    /// of `scratch` (the same bits either way).
    #[inline(always)]
    fn sample_levels<const N: usize>(
        &self,
        Levels { a, b, linear }: Levels<'_>,
        [u, v]: [&[f32]; 2],
        s: &Sampler,
        out: &mut [[u8; 4]],
        (first, second): (&mut [u32], &mut [u32]),
        bil: &mut BilinearScratch<N>,
    ) {
        let n = out.len();
        if linear && self.bilinear_in_registers(a, b.map(|(k, w)| (k, &w[..n])), u, v, s, out) {
            return;
        }
        self.filter_level(a, linear, [u, v], s, first, bil);
        if let Some((k, w)) = b {
            self.filter_level(k, linear, [u, v], s, second, bil);
            simd::blend_levels(first, second, w);
        }
        for (o, &p) in out.iter_mut().zip(&first[..n]) {
            *o = p.to_le_bytes();
        }
    }

    /// Bilinear samples of level `a`, blended with level `b.0` at the
    /// weights `b.1` where given, straight into `out`, where both levels
    /// repeat with power-of-two sides and the kernel beats the array loops
    /// on this CPU (`simd::kernel_beats_loops`; the same bits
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
        if !simd::kernel_beats_loops() {
            return false;
        }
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
        if lb.is_some_and(|(_, w)| w.len() < n) {
            return false;
        }
        // SAFETY: both levels are the kernel's (`kernel_level`); the
        // weights hold n words.
        unsafe { simd::run_kernel(la, lb.map(|(l, w)| (l, repeat::Weights::Each(w))), u, v, out) };
        true
    }

    /// One level's samples of a run: the masked loops for a power-of-two
    /// repeating level, the general wraps otherwise.
    #[inline(always)]
    fn filter_level<const N: usize>(
        &self,
        level: u32,
        linear: bool,
        [u, v]: [&[f32]; 2],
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
            (true, false) => nearest_piece::<false>(l, u, v, &mut out[..n]),
            (false, false) if clamped => nearest_piece::<true>(l, u, v, &mut out[..n]),
            (false, true) => bilinear_wrapped(l, u, v, s, &mut out[..n]),
            (false, false) => nearest_wrapped(l, u, v, s, &mut out[..n]),
        }
    }
}

/// 32-bit lanes of an AVX2 vector.
const LANES: usize = 8;

/// Runs of at most this many lanes take the explicit vector blends.
const SHORT_LANES: usize = 2 * LANES;

/// What `trilinear_in_registers` did with a short piece.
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

#[cfg(test)]
mod tests;
