//! The kernel's lanes in portable code: four 32-bit lanes as arrays, each
//! operation lane by lane, the way SSE2, NEON and simd128 compute it
//! (written so that the compiler keeps them in one 128-bit register).
//! The rules that give the vector twins' bits: `max` and `min` take the
//! second operand where either is NaN, as `maxps` and `minps` do; the
//! truncation saturates, and the kernel only converts values it has
//! clamped into i32's range; the 16-bit operations act on each half of a
//! word alone, so they give the same bits whatever the byte order.

use super::Lanes;

/// Four lanes, in portable code: the kernel wherever there is no twin.
pub(in crate::texture) struct Wide4;

type F4 = [f32; 4];
type I4 = [u32; 4];

#[inline(always)]
fn map2<T: Copy, U>(a: [T; 4], b: [T; 4], f: impl Fn(T, T) -> U) -> [U; 4] {
    [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
}

/// `f` on each 16-bit half of each word.
#[inline(always)]
fn halves(a: I4, b: I4, f: impl Fn(u16, u16) -> u16) -> I4 {
    let (a, b): ([u16; 8], [u16; 8]) = (bytemuck::cast(a), bytemuck::cast(b));
    let mut r = [0u16; 8];
    for k in 0..8 {
        r[k] = f(a[k], b[k]);
    }
    bytemuck::cast(r)
}

// SAFETY (for the whole impl): the lanes need no CPU feature; the loads
// and stores read and write the lanes' words only, which the trait's
// callers promise are theirs (four from `p`, or the `m` below `p` for the
// masked ones).
impl Lanes for Wide4 {
    const N: usize = 4;
    type F = F4;
    type I = I4;
    /// How many lanes, from the first, are live.
    type M = usize;
    type S = u32;
    #[inline(always)]
    unsafe fn first(k: usize) -> usize {
        k.min(4)
    }
    #[inline(always)]
    unsafe fn load_f(p: *const f32) -> F4 {
        // SAFETY: four f32 from `p` are the caller's.
        unsafe { p.cast::<F4>().read_unaligned() }
    }
    #[inline(always)]
    unsafe fn load_i(p: *const u32) -> I4 {
        // SAFETY: four words from `p` are the caller's.
        unsafe { p.cast::<I4>().read_unaligned() }
    }
    #[inline(always)]
    unsafe fn store_i(p: *mut u32, v: I4) {
        // SAFETY: four words from `p` are the caller's.
        unsafe { p.cast::<I4>().write_unaligned(v) }
    }
    #[inline(always)]
    unsafe fn load_f_masked(p: *const f32, m: usize) -> F4 {
        let mut r = [0.0; 4];
        for (k, r) in r.iter_mut().enumerate().take(m) {
            // SAFETY: lanes below m are the caller's.
            *r = unsafe { p.add(k).read_unaligned() };
        }
        r
    }
    #[inline(always)]
    unsafe fn load_i_masked(p: *const u32, m: usize) -> I4 {
        let mut r = [0; 4];
        for (k, r) in r.iter_mut().enumerate().take(m) {
            // SAFETY: lanes below m are the caller's.
            *r = unsafe { p.add(k).read_unaligned() };
        }
        r
    }
    #[inline(always)]
    unsafe fn store_i_masked(p: *mut u32, m: usize, v: I4) {
        for (k, v) in v.iter().enumerate().take(m) {
            // SAFETY: lanes below m are the caller's.
            unsafe { p.add(k).write_unaligned(*v) };
        }
    }
    #[inline(always)]
    unsafe fn splat_f(x: f32) -> F4 {
        [x; 4]
    }
    #[inline(always)]
    unsafe fn splat_i(x: i32) -> I4 {
        [x as u32; 4]
    }
    #[inline(always)]
    unsafe fn mul(a: F4, b: F4) -> F4 {
        map2(a, b, |a, b| a * b)
    }
    #[inline(always)]
    unsafe fn sub(a: F4, b: F4) -> F4 {
        map2(a, b, |a, b| a - b)
    }
    #[inline(always)]
    unsafe fn max(a: F4, b: F4) -> F4 {
        map2(a, b, |a, b| if a > b { a } else { b })
    }
    #[inline(always)]
    unsafe fn min(a: F4, b: F4) -> F4 {
        map2(a, b, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    unsafe fn to_i(a: F4) -> I4 {
        a.map(|x| x as i32 as u32)
    }
    #[inline(always)]
    unsafe fn and(a: I4, b: I4) -> I4 {
        map2(a, b, |a, b| a & b)
    }
    #[inline(always)]
    unsafe fn or(a: I4, b: I4) -> I4 {
        map2(a, b, |a, b| a | b)
    }
    #[inline(always)]
    unsafe fn andnot(a: I4, b: I4) -> I4 {
        map2(a, b, |a, b| !a & b)
    }
    #[inline(always)]
    unsafe fn add32(a: I4, b: I4) -> I4 {
        map2(a, b, u32::wrapping_add)
    }
    #[inline(always)]
    unsafe fn shr32_8(a: I4) -> I4 {
        a.map(|x| ((x as i32) >> 8) as u32)
    }
    #[inline(always)]
    unsafe fn shl32_16(a: I4) -> I4 {
        a.map(|x| x << 16)
    }
    #[inline(always)]
    unsafe fn shift_count(n: u32) -> u32 {
        n
    }
    #[inline(always)]
    unsafe fn shl32(a: I4, count: u32) -> I4 {
        a.map(|x| x.checked_shl(count).unwrap_or(0))
    }
    #[inline(always)]
    unsafe fn add16(a: I4, b: I4) -> I4 {
        halves(a, b, u16::wrapping_add)
    }
    #[inline(always)]
    unsafe fn sub16(a: I4, b: I4) -> I4 {
        halves(a, b, u16::wrapping_sub)
    }
    #[inline(always)]
    unsafe fn mul16(a: I4, b: I4) -> I4 {
        halves(a, b, u16::wrapping_mul)
    }
    #[inline(always)]
    unsafe fn shr16_8(a: I4) -> I4 {
        halves(a, a, |a, _| a >> 8)
    }
    #[inline(always)]
    unsafe fn gather(base: *const i32, idx: I4) -> I4 {
        // SAFETY: every index names a word of the allocation at `base`
        // (the caller's contract, as for the vector gathers).
        idx.map(|k| unsafe { base.add(k as usize).read() } as u32)
    }
    #[inline(always)]
    unsafe fn any_eq(a: I4, b: I4) -> bool {
        (a[0] == b[0]) | (a[1] == b[1]) | (a[2] == b[2]) | (a[3] == b[3])
    }
}
