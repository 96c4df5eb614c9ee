//! Bilinear samples of a level with power-of-two sides under `REPEAT`, and
//! their blend with a second level, computed whole in vector registers:
//! the coordinates, the four texel indices, the gathers and the three
//! blends of `span::loops::bilinear_piece` (then `span::simd::blend_levels`), with the
//! same operations in the same order on each lane, so the same bits.
//!
//! One kernel serves three widths: [`Lanes`] names the few vector
//! operations it needs, on four lanes (SSE2 on x86-64, `sse2.rs`;
//! elsewhere `portable::Wide4`, plain arrays for NEON and simd128), on
//! eight with AVX2 and on sixteen with AVX-512 (`x86.rs`); the entry
//! points `bilinear4`, `bilinear8` and `bilinear16` compile it for each. A last part vector is read and written through
//! lane masks, so a short span is one vector pass with no copies (padded
//! copies were measured 6 % slower on the tunnel).
//!
//! A row's two texels are neighbours in memory unless the column wraps:
//! where no lane of a vector wraps, [`Lanes::load_pairs`] can read both
//! with one 8-byte load a lane instead of two gathers. Which is faster
//! depends on the CPU (by about three times either way), so eight lanes
//! take what `cpu::loads_beat_gathers` timed; sixteen lanes, on CPUs with
//! AVX-512, gather; four SSE2 lanes, which have no gather, load pairs;
//! four portable lanes load each texel.

#[cfg(any(test, not(rasterops_sse2)))]
mod portable;
#[cfg(rasterops_sse2)]
mod sse2;
#[cfg(rasterops_x86)]
mod x86;
#[cfg(all(test, rasterops_x86))]
pub(super) use x86::bilinear8_as;
#[cfg(rasterops_x86)]
pub(crate) use x86::loads_beat_gathers;
#[cfg(rasterops_x86)]
pub(super) use x86::{bilinear16, bilinear8, Avx2};

/// A level as the kernel reads it: its texels (width × height of them,
/// below 2^31) and its power-of-two width and height.
pub(super) type Level<'a> = (&'a [[u8; 4]], [u32; 2]);

/// The vector operations of the kernel, on `N` lanes of 32 bits.
///
/// # Safety
/// Every method needs the CPU features its implementation names; callers
/// are `#[target_feature]` functions that enable them.
pub(super) trait Lanes {
    const N: usize;
    type F: Copy;
    type I: Copy;
    type M: Copy;
    /// The lanes below `k`.
    unsafe fn first(k: usize) -> Self::M;
    unsafe fn load_f(p: *const f32) -> Self::F;
    unsafe fn load_i(p: *const u32) -> Self::I;
    unsafe fn store_i(p: *mut u32, v: Self::I);
    /// Loads of the lanes in `m` (zeros elsewhere); no other byte is read.
    unsafe fn load_f_masked(p: *const f32, m: Self::M) -> Self::F;
    unsafe fn load_i_masked(p: *const u32, m: Self::M) -> Self::I;
    /// A store of the lanes in `m`; no other byte is written.
    unsafe fn store_i_masked(p: *mut u32, m: Self::M, v: Self::I);
    unsafe fn splat_f(x: f32) -> Self::F;
    unsafe fn splat_i(x: i32) -> Self::I;
    unsafe fn mul(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn sub(a: Self::F, b: Self::F) -> Self::F;
    /// The second operand where either is NaN.
    unsafe fn max(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn min(a: Self::F, b: Self::F) -> Self::F;
    /// Truncation to i32.
    unsafe fn to_i(a: Self::F) -> Self::I;
    unsafe fn and(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn or(a: Self::I, b: Self::I) -> Self::I;
    /// `!a & b`.
    unsafe fn andnot(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn add32(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn shr32_8(a: Self::I) -> Self::I;
    unsafe fn shl32_16(a: Self::I) -> Self::I;
    /// A shift count as [`Lanes::shl32`] takes it.
    type S: Copy;
    unsafe fn shift_count(n: u32) -> Self::S;
    /// Each lane shifted left by `count` (below 32).
    unsafe fn shl32(a: Self::I, count: Self::S) -> Self::I;
    unsafe fn add16(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn sub16(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn mul16(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn shr16_8(a: Self::I) -> Self::I;
    /// The words of `base` at the lanes' indices.
    unsafe fn gather(base: *const i32, idx: Self::I) -> Self::I;
    /// The words of `base` at the lanes' indices and at the next ones, as
    /// two gathers.
    ///
    /// # Safety
    /// Every index and its successor lie in the allocation at `base`.
    #[inline(always)]
    unsafe fn gather_pairs(base: *const i32, idx: Self::I) -> (Self::I, Self::I) {
        unsafe {
            (
                Self::gather(base, idx),
                Self::gather(base, Self::add32(idx, Self::splat_i(1))),
            )
        }
    }
    /// [`Lanes::gather_pairs`] read as one 8-byte load a lane where that
    /// beats two gathers (by default, the gathers).
    ///
    /// # Safety
    /// As [`Lanes::gather_pairs`].
    #[inline(always)]
    unsafe fn load_pairs(base: *const i32, idx: Self::I) -> (Self::I, Self::I) {
        unsafe { Self::gather_pairs(base, idx) }
    }
    /// [`Lanes::load_pairs`] at the lanes' indices and at `down` words
    /// past them (the next row's): one pass over the indices for both.
    ///
    /// # Safety
    /// Every index, and every index plus `down`, and their successors lie
    /// in the allocation at `base`.
    #[inline(always)]
    unsafe fn load_two_rows(base: *const i32, idx: Self::I, down: usize) -> [(Self::I, Self::I); 2] {
        unsafe { [Self::load_pairs(base, idx), Self::load_pairs(base.add(down), idx)] }
    }
    /// True if any lane of `a` equals the same lane of `b`.
    unsafe fn any_eq(a: Self::I, b: Self::I) -> bool;
}

/// `lerp8` on every lane: `a + (b − a)·w/256` per byte, rounded, through
/// 16-bit multiplies (no product or sum carries across a 16-bit half:
/// 255·256 + 128 < 2^16). (`a + ⌊((b − a)·w + 128)/256⌋` with one
/// multiply a half and a byte add gives the same bits in two instructions
/// fewer, but spilled more and measured no faster on the floor.)
#[inline(always)]
pub(super) unsafe fn lerp<L: Lanes>(a: L::I, b: L::I, w: L::I) -> L::I {
    unsafe {
        let m = L::splat_i(0x00ff_00ff);
        let round = L::splat_i(0x0080_0080);
        let w16 = L::or(w, L::shl32_16(w));
        let iw16 = L::sub16(L::splat_i(0x0100_0100), w16);
        let mix = |x: L::I, y: L::I| L::add16(L::add16(L::mul16(x, iw16), L::mul16(y, w16)), round);
        let even = mix(L::and(a, m), L::and(b, m));
        let odd = mix(L::shr16_8(a), L::shr16_8(b));
        L::or(L::shr16_8(even), L::andnot(m, odd))
    }
}

/// A level with its constants in every lane.
struct Repeat<L: Lanes> {
    base: *const i32,
    size: [L::F; 2],
    mask: [L::I; 2],
    shift: L::S,
    /// The last row's first index, (height − 1) << shift, in every lane.
    last_row: L::I,
    width: usize,
}

impl<L: Lanes> Repeat<L> {
    #[inline(always)]
    unsafe fn new((t, [w, h]): Level<'_>) -> Self {
        unsafe {
            Repeat {
                base: t.as_ptr().cast(),
                size: [L::splat_f(w as f32), L::splat_f(h as f32)],
                mask: [L::splat_i(w as i32 - 1), L::splat_i(h as i32 - 1)],
                shift: L::shift_count(w.trailing_zeros()),
                last_row: L::splat_i(((h - 1) << w.trailing_zeros()) as i32),
                width: w as usize,
            }
        }
    }

    /// The bilinear samples at the lanes' points, a row's two texels read
    /// together where `LOADS` and no lane's column wraps.
    #[inline(always)]
    unsafe fn sample<const LOADS: bool>(&self, u: L::F, v: L::F) -> L::I {
        unsafe {
            // `to_i32(c · size · 256 − 128)`: max and min take the bound
            // for NaN, as f32::max and min do.
            let fixed = |c: L::F, size: L::F| {
                let x = L::sub(L::mul(L::mul(c, size), L::splat_f(256.0)), L::splat_f(128.0));
                L::to_i(L::min(
                    L::max(x, L::splat_f(-2_147_483_648.0)),
                    L::splat_f(2_147_483_520.0),
                ))
            };
            let (x, y) = (fixed(u, self.size[0]), fixed(v, self.size[1]));
            let (one, low8) = (L::splat_i(1), L::splat_i(255));
            let (fx, fy) = (L::and(x, low8), L::and(y, low8));
            let [mw, mh] = self.mask;
            let c0 = L::and(L::shr32_8(x), mw);
            let r0 = L::and(L::shr32_8(y), mh);
            let c1 = L::and(L::add32(c0, one), mw);
            let r1 = L::shl32(L::and(L::add32(r0, one), mh), self.shift);
            let r0 = L::shl32(r0, self.shift);
            // SAFETY: every index is (r << shift) | c with r < height and
            // c < width = 2^shift (the masks): below width × height, the
            // texels the level holds.
            let g = |r: L::I, c: L::I| L::gather(self.base, L::or(r, c));
            let ([t0, t1], [b0, b1]) = if !LOADS || L::any_eq(c0, mw) {
                // Some lane wraps to column 0.
                ([g(r0, c0), g(r0, c1)], [g(r1, c0), g(r1, c1)])
            } else if L::any_eq(r0, self.last_row) {
                // SAFETY: c0 < width − 1 in every lane, so c0 + 1 is the
                // same row's next texel.
                let p = |r: L::I| L::load_pairs(self.base, L::or(r, c0));
                let ((t0, t1), (b0, b1)) = (p(r0), p(r1));
                ([t0, t1], [b0, b1])
            } else {
                // SAFETY: as above, and no lane's row is the last, so the
                // row below is width words on.
                let [(t0, t1), (b0, b1)] = L::load_two_rows(self.base, L::or(r0, c0), self.width);
                ([t0, t1], [b0, b1])
            };
            let top = lerp::<L>(t0, t1, fx);
            let bottom = lerp::<L>(b0, b1, fx);
            lerp::<L>(top, bottom, fy)
        }
    }
}

/// The second level's weights (in 1/256): one a point, or one for all
/// (a λ shared by a whole triangle).
#[derive(Clone, Copy)]
pub(super) enum Weights<'a> {
    Each(&'a [u32]),
    All(u32),
}

/// The points' samples of `a`, blended with `b`'s at `w` where `TWO`.
///
/// # Safety
/// `L`'s features; with `TWO` and [`Weights::Each`], the weights hold at
/// least as many words as there are points.
#[inline(always)]
unsafe fn points<L: Lanes, const TWO: bool, const LOADS: bool>(
    a: &Repeat<L>,
    b: &Repeat<L>,
    w: Weights<'_>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    let n = u.len().min(v.len()).min(out.len());
    let whole = n / L::N * L::N;
    let out_words = out.as_mut_ptr().cast::<u32>();
    let all = match w {
        // SAFETY: `L`'s features (the caller's).
        Weights::All(x) => Some(unsafe { L::splat_i(x as i32) }),
        Weights::Each(_) => None,
    };
    let each = match w {
        Weights::Each(e) => e.as_ptr(),
        Weights::All(_) => core::ptr::null(),
    };
    for i in (0..whole).step_by(L::N) {
        // SAFETY: i + N ≤ n ≤ the length of u, v and out (and of the
        // weights, where they are per point).
        unsafe {
            let (uf, vf) = (L::load_f(u.as_ptr().add(i)), L::load_f(v.as_ptr().add(i)));
            let mut x = a.sample::<LOADS>(uf, vf);
            if TWO {
                let wv = all.unwrap_or_else(|| L::load_i(each.add(i)));
                x = lerp::<L>(x, b.sample::<LOADS>(uf, vf), wv);
            }
            L::store_i(out_words.add(i), x);
        }
    }
    if whole < n {
        // SAFETY: the lanes below n − whole are points whole..n of u, v,
        // out (and of per-point weights); the masked loads and store touch
        // no other byte.
        unsafe {
            let m = L::first(n - whole);
            let uf = L::load_f_masked(u.as_ptr().add(whole), m);
            let vf = L::load_f_masked(v.as_ptr().add(whole), m);
            let mut x = a.sample::<LOADS>(uf, vf);
            if TWO {
                let wv = all.unwrap_or_else(|| L::load_i_masked(each.add(whole), m));
                x = lerp::<L>(x, b.sample::<LOADS>(uf, vf), wv);
            }
            L::store_i_masked(out_words.add(whole), m, x);
        }
    }
}

/// The kernel on `L`'s lanes: level `a` alone, or blended with level
/// `b.0` at the weights `b.1` (in 1/256).
///
/// # Safety
/// `L`'s features; both levels' sides are powers of two and their texel
/// slices hold width × height texels; weights given one a point hold at
/// least as many words as there are points.
#[inline(always)]
unsafe fn kernel<L: Lanes, const LOADS: bool>(
    a: Level<'_>,
    b: Option<(Level<'_>, Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    unsafe {
        let ra = Repeat::<L>::new(a);
        match b {
            Some((b, w)) => points::<L, true, LOADS>(&ra, &Repeat::new(b), w, u, v, out),
            None => points::<L, false, LOADS>(&ra, &ra, Weights::All(0), u, v, out),
        }
    }
}

/// [`kernel`] on four portable lanes: the kernel at every level, and on
/// every CPU.
///
/// # Safety
/// [`kernel`]'s contract on the levels and weights (no CPU feature).
pub(super) unsafe fn bilinear4(
    a: Level<'_>,
    b: Option<(Level<'_>, Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    // SAFETY: the caller's contract, passed on; SSE2 needs no check on
    // x86-64. (With no hardware gather, a row's two texels as one 8-byte
    // load always beat two word loads.)
    #[cfg(rasterops_sse2)]
    unsafe {
        kernel::<sse2::Sse2, true>(a, b, u, v, out)
    }
    // SAFETY: the caller's contract, passed on.
    #[cfg(not(rasterops_sse2))]
    unsafe {
        kernel::<portable::Wide4, false>(a, b, u, v, out)
    }
}

/// [`bilinear4`] on the portable lanes wherever it is compiled otherwise,
/// for the tests that compare the two.
///
/// # Safety
/// As [`bilinear4`].
#[cfg(all(test, rasterops_sse2))]
pub(super) unsafe fn bilinear4_portable(
    a: Level<'_>,
    b: Option<(Level<'_>, Weights<'_>)>,
    u: &[f32],
    v: &[f32],
    out: &mut [[u8; 4]],
) {
    // SAFETY: the caller's contract, passed on.
    unsafe { kernel::<portable::Wide4, false>(a, b, u, v, out) }
}
