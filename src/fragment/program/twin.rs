//! How a program picks a loop's AVX2 twin: once per program, never per
//! span. The twins run the same bodies (so the same bits) compiled with 8
//! lanes of 32 bits where the baseline has 4; off x86-64 the program never
//! picks them.

/// Whether the loops may be the AVX2 twins (decided once per program).
pub(super) fn has_avx2() -> bool {
    crate::cpu::avx2()
}

/// The AVX2 twin of a loop when `$avx2` (detected once per program), else
/// the baseline loop, as the fn pointer type `$ty`.
macro_rules! twin {
    ($avx2:expr, $base:ident, $fast:ident, [$($g:tt)*], $ty:ty) => {{
        #[cfg(rasterops_x86)]
        let f: $ty = if $avx2 {
            crate::route::taken(concat!("program:", stringify!($fast)));
            $fast::<$($g)*>
        } else {
            crate::route::taken(concat!("program:", stringify!($base)));
            $base::<$($g)*>
        };
        #[cfg(not(rasterops_x86))]
        let f: $ty = {
            let _ = $avx2;
            crate::route::taken(concat!("program:", stringify!($base)));
            $base::<$($g)*>
        };
        f
    }};
}
