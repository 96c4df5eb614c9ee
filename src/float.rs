//! The float functions the library needs without `std` (the crate is
//! `no_std`), in one place that every layer may use: rounding, roots,
//! the trigonometry of the matrices and environment maps, and the logs and
//! exponentials of LOD, fog and sRGB. Each is exact enough for its caller,
//! which says how much that is; none is a general libm.

use core::f64::consts::PI;

/// `x.floor()` without std, for |x| < 2^63.
pub(crate) fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

pub(crate) fn floorf(x: f32) -> f32 {
    // From 2^23 up every f32 is an integer (and the i64 trip below would
    // saturate past 2^63).
    if x.abs() >= 8_388_608.0 {
        return x;
    }
    let t = x as i64 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// √x without std (Newton's method from the exponent-halved guess).
pub fn sqrt(x: f32) -> f32 {
    if x <= 0.0 || !x.is_finite() {
        return if x == f32::INFINITY { x } else { 0.0 };
    }
    let mut y = f32::from_bits((x.to_bits() >> 1) + 0x1fc0_0000);
    for _ in 0..4 {
        y = 0.5 * (y + x / y);
    }
    y
}

/// √x in f64 (Newton's method from the exponent-halved guess); 0 for
/// x ≤ 0.
pub(crate) fn sqrt64(x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let mut y = f64::from_bits((x.to_bits() >> 1) + 0x1ff8_0000_0000_0000);
    for _ in 0..6 {
        y = 0.5 * (y + x / y);
    }
    y
}

/// sin without std (range reduction to [−π, π], then a Taylor series).
pub fn sin(x: f32) -> f32 {
    let tau = core::f64::consts::TAU;
    let mut v = x as f64 % tau;
    if v > core::f64::consts::PI {
        v -= tau;
    } else if v < -core::f64::consts::PI {
        v += tau;
    }
    let (mut term, mut sum, mut n) = (v, v, 1.0);
    while n < 30.0 {
        term *= -v * v / ((n + 1.0) * (n + 2.0));
        sum += term;
        n += 2.0;
    }
    sum as f32
}

/// cos without std.
pub fn cos(x: f32) -> f32 {
    sin(x + core::f32::consts::FRAC_PI_2)
}

/// tan without std.
pub fn tan(x: f32) -> f32 {
    sin(x) / cos(x)
}

/// log2 for the LOD: the exponent from the bits, the mantissa's log by a
/// degree-5 polynomial (error below 1e-5, far inside the LOD range the
/// spec allows).
pub(crate) fn log2f(x: f32) -> f32 {
    if x.is_nan() || x <= 0.0 {
        return f32::NEG_INFINITY;
    }
    if x == f32::INFINITY {
        return x;
    }
    let bits = x.to_bits();
    let mut e = ((bits >> 23) & 0xff) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000); // [1, 2)
    if e == -127 {
        // Subnormal: renormalise.
        let y = x * (1u64 << 32) as f32;
        let b = y.to_bits();
        e = ((b >> 23) & 0xff) as i32 - 127 - 32;
        m = f32::from_bits((b & 0x007f_ffff) | 0x3f80_0000);
    }
    // log2(m) on [1, 2) via t = (m − 1)/(m + 1): 2/ln2 · (t + t³/3 + t⁵/5 + t⁷/7).
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let p = t * (2.885_39 + t2 * (0.961_797 + t2 * (0.577_078 + t2 * 0.412_198)));
    e as f32 + p
}

/// The LOD's `log2f` with selects instead of branches.
#[inline(always)]
pub(crate) fn log2_branchless(x: f32) -> f32 {
    let sub = x < f32::MIN_POSITIVE;
    let y = if sub { x * (1u64 << 32) as f32 } else { x };
    let bits = y.to_bits();
    let e = ((bits >> 23) & 0xff) as i32 - 127 - if sub { 32 } else { 0 };
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let p = t * (2.885_39 + t2 * (0.961_797 + t2 * (0.577_078 + t2 * 0.412_198)));
    let r = e as f32 + p;
    let r = if x == f32::INFINITY { x } else { r };
    if x > 0.0 {
        r
    } else {
        f32::NEG_INFINITY
    }
}

/// [`log2_branchless`] of four values, lane by lane the same operations
/// (so the same bits): SSE2 vectors on x86-64, where it is the baseline.
#[inline(always)]
pub(crate) fn log2_x4(x: [f32; 4]) -> [f32; 4] {
    #[cfg(rasterops_sse2)]
    {
        use core::arch::x86_64::*;
        // SAFETY: SSE2 is part of the x86-64 baseline; the loads and the
        // store move four f32 of the arrays.
        unsafe {
            let x = _mm_loadu_ps(x.as_ptr());
            // (Functions, not closures: a closure may be compiled apart.)
            #[inline(always)]
            fn c(k: f32) -> __m128 {
                // SAFETY: SSE2, the baseline.
                unsafe { _mm_set1_ps(k) }
            }
            #[inline(always)]
            fn pick(m: __m128, a: __m128, b: __m128) -> __m128 {
                // SAFETY: SSE2, the baseline.
                unsafe { _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)) }
            }
            let sub = _mm_cmplt_ps(x, c(f32::MIN_POSITIVE));
            let y = pick(sub, _mm_mul_ps(x, c((1u64 << 32) as f32)), x);
            let bits = _mm_castps_si128(y);
            let e = _mm_sub_epi32(
                _mm_and_si128(_mm_srli_epi32::<23>(bits), _mm_set1_epi32(0xff)),
                _mm_set1_epi32(127),
            );
            let e = _mm_sub_epi32(e, _mm_and_si128(_mm_castps_si128(sub), _mm_set1_epi32(32)));
            let m = _mm_castsi128_ps(_mm_or_si128(
                _mm_and_si128(bits, _mm_set1_epi32(0x007f_ffff)),
                _mm_set1_epi32(0x3f80_0000),
            ));
            let t = _mm_div_ps(_mm_sub_ps(m, c(1.0)), _mm_add_ps(m, c(1.0)));
            let t2 = _mm_mul_ps(t, t);
            let inner = _mm_add_ps(c(0.577_078), _mm_mul_ps(t2, c(0.412_198)));
            let inner = _mm_add_ps(c(0.961_797), _mm_mul_ps(t2, inner));
            let p = _mm_mul_ps(t, _mm_add_ps(c(2.885_39), _mm_mul_ps(t2, inner)));
            let r = _mm_add_ps(_mm_cvtepi32_ps(e), p);
            let r = pick(_mm_cmpeq_ps(x, c(f32::INFINITY)), x, r);
            let r = pick(_mm_cmpgt_ps(x, _mm_setzero_ps()), r, c(f32::NEG_INFINITY));
            let mut out = [0.0f32; 4];
            _mm_storeu_ps(out.as_mut_ptr(), r);
            out
        }
    }
    #[cfg(not(rasterops_sse2))]
    x.map(log2_branchless)
}

pub(crate) fn log2(x: f64) -> f64 {
    // x = m · 2^e with m in [1, 2); log2 m by the atanh series.
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let mut term = t;
    let mut sum = 0.0;
    let mut k = 1.0;
    while k < 40.0 {
        sum += term / k;
        term *= t2;
        k += 2.0;
    }
    e as f64 + 2.0 * sum / core::f64::consts::LN_2
}

pub(crate) fn exp2(x: f64) -> f64 {
    // 2^x = 2^i · e^(f ln 2), f in [0, 1).
    let i = floor(x);
    let f = (x - i) * core::f64::consts::LN_2;
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut n = 1.0;
    while n < 30.0 {
        term *= f / n;
        sum += term;
        n += 1.0;
    }
    sum * f64::from_bits(((i as i64 + 1023) as u64) << 52)
}

/// `x^y` for x in (0, 1], without std: exp2(y·log2 x) in f64.
pub(crate) fn powf(x: f32, y: f32) -> f32 {
    if x <= 0.0 {
        return 0.0;
    }
    exp2(y as f64 * log2(x as f64)) as f32
}

pub(crate) fn exp(x: f64) -> f64 {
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

/// atan for |x| ≤ 1 by the series of atan((x)/(1+√(1+x²))) doubled.
pub(crate) fn atan(x: f64) -> f64 {
    if x.abs() > 1.0 {
        return (if x > 0.0 { PI / 2.0 } else { -PI / 2.0 }) - atan(1.0 / x);
    }
    // Halve the angle twice so the series converges fast.
    let mut v = x;
    for _ in 0..2 {
        v /= 1.0 + sqrt64(1.0 + v * v);
    }
    let (mut term, mut sum, mut k) = (v, 0.0, 1.0);
    while k < 40.0 {
        sum += term / k;
        term *= -v * v;
        k += 2.0;
    }
    4.0 * sum
}

pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    if x > 0.0 {
        atan(y / x)
    } else if x < 0.0 {
        atan(y / x) + if y >= 0.0 { PI } else { -PI }
    } else if y > 0.0 {
        PI / 2.0
    } else if y < 0.0 {
        -PI / 2.0
    } else {
        0.0
    }
}

pub(crate) fn acos(x: f64) -> f64 {
    // acos x = atan2(√(1 − x²), x).
    atan2(sqrt64((1.0 - x * x).max(0.0)), x)
}

pub(crate) fn powf_by_squaring(x: f32, y: f32) -> f32 {
    if x <= 0.0 {
        return 0.0;
    }
    let (mut r, mut b, mut e) = (1.0f64, x as f64, y as u32);
    while e > 0 {
        if e & 1 == 1 {
            r *= b;
        }
        b *= b;
        e >>= 1;
    }
    let frac = y - y as u32 as f32;
    if frac > 0.0 {
        // x^f = exp(f·ln x), ln by the atanh series.
        let t = (x as f64 - 1.0) / (x as f64 + 1.0);
        let (mut term, mut sum, mut k) = (t, 0.0, 1.0);
        while k < 60.0 {
            sum += term / k;
            term *= t * t;
            k += 2.0;
        }
        let z = frac as f64 * 2.0 * sum;
        let (mut term, mut ex, mut n) = (1.0, 1.0, 1.0);
        while n < 30.0 {
            term *= z / n;
            ex += term;
            n += 1.0;
        }
        r *= ex;
    }
    r as f32
}
