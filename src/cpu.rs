//! Which vector instructions the kernels may use: the one place that asks
//! the CPU.
//!
//! The level is detected once and cached. Every kernel family keeps a
//! portable body (written for 128-bit lanes: SSE2 on x86-64, NEON and
//! simd128 elsewhere) and, on x86-64, twins compiled for AVX2 and AVX-512;
//! each plan, program or draw asks [`level`] once and picks its loops. All
//! levels give the same bits: the level changes speed, never results.
//! The one choice a level does not settle, whether loads beat gathers for
//! texel pairs, is timed here too, once.
//!
//! The level can be capped, to compare levels on one machine or to run a
//! program as it runs on an older CPU:
//!
//! - for the whole process, by the environment variable
//!   `RASTEROPS_ISA=baseline|avx2|avx512`, read once at first use;
//! - for one thread and one closure, by [`with_level`].
//!
//! ```
//! use rasterops::cpu::{self, Level};
//! let capped = cpu::with_level(Level::Baseline, cpu::level);
//! assert_eq!(capped, Level::Baseline);
//! assert!(cpu::level() <= cpu::detected());
//! ```
//!
//! Off x86-64, in a `no_std` build, and in a build with
//! `RUSTFLAGS="--cfg rasterops_portable"` (the code an aarch64 or wasm32
//! target compiles, built on x86-64 to be tested there) the level is
//! always [`Level::Baseline`].

/// An instruction-set level, ordered: each includes the ones below it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// What every CPU of the target has: SSE2 on x86-64, the portable
    /// code elsewhere.
    Baseline,
    /// x86-64 with AVX2.
    Avx2,
    /// x86-64 with AVX-512 F, BW, DQ and VL (Skylake-SP, Ice Lake, Zen 4
    /// and later).
    Avx512,
}

impl Level {
    /// Every level, lowest first.
    pub const ALL: [Level; 3] = [Level::Baseline, Level::Avx2, Level::Avx512];

    /// The level's name as `RASTEROPS_ISA` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Level::Baseline => "baseline",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
        }
    }

    /// The level a name (as [`Level::name`] gives it, any case) names.
    pub fn from_name(name: &str) -> Option<Level> {
        Level::ALL
            .into_iter()
            .find(|l| l.name().eq_ignore_ascii_case(name.trim()))
    }
}

#[cfg(rasterops_x86)]
mod detect {
    use super::Level;
    use core::sync::atomic::{AtomicU8, AtomicUsize, Ordering};

    /// The process's level (the CPU's, capped by `RASTEROPS_ISA`), plus
    /// one; 0 until first asked.
    static PROCESS: AtomicU8 = AtomicU8::new(0);
    /// How many threads are inside [`super::with_level`]: while none is,
    /// [`level`] reads no thread-local.
    static CAPPED: AtomicUsize = AtomicUsize::new(0);

    std::thread_local! {
        static CAP: core::cell::Cell<Level> = const { core::cell::Cell::new(Level::Avx512) };
    }

    fn of_cpu() -> Level {
        if std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512bw")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl")
            && std::is_x86_feature_detected!("avx2")
        {
            Level::Avx512
        } else if std::is_x86_feature_detected!("avx2") {
            Level::Avx2
        } else {
            Level::Baseline
        }
    }

    #[cold]
    fn init() -> Level {
        let cpu = of_cpu();
        let cap = std::env::var("RASTEROPS_ISA").ok().and_then(|v| Level::from_name(&v));
        let l = cap.map_or(cpu, |c| c.min(cpu));
        PROCESS.store(l as u8 + 1, Ordering::Relaxed);
        l
    }

    #[inline(always)]
    pub(super) fn detected() -> Level {
        match PROCESS.load(Ordering::Relaxed) {
            1 => Level::Baseline,
            2 => Level::Avx2,
            3 => Level::Avx512,
            _ => init(),
        }
    }

    #[inline(always)]
    pub(super) fn level() -> Level {
        let l = detected();
        if CAPPED.load(Ordering::Relaxed) == 0 {
            return l;
        }
        l.min(CAP.with(|c| c.get()))
    }

    pub(super) fn with_level<R>(cap: Level, f: impl FnOnce() -> R) -> R {
        struct Restore(Level);
        impl Drop for Restore {
            fn drop(&mut self) {
                CAP.with(|c| c.set(self.0));
                CAPPED.fetch_sub(1, Ordering::Relaxed);
            }
        }
        CAPPED.fetch_add(1, Ordering::Relaxed);
        let _restore = Restore(CAP.with(|c| c.replace(cap.min(c.get()))));
        f()
    }
}

#[cfg(not(rasterops_x86))]
mod detect {
    use super::Level;

    #[inline(always)]
    pub(super) fn detected() -> Level {
        Level::Baseline
    }

    #[inline(always)]
    pub(super) fn level() -> Level {
        Level::Baseline
    }

    pub(super) fn with_level<R>(_cap: Level, f: impl FnOnce() -> R) -> R {
        f()
    }
}

/// The level of this process: the CPU's, capped by `RASTEROPS_ISA`.
#[inline]
pub fn detected() -> Level {
    detect::detected()
}

/// The level the kernels use on this thread now: [`detected`], capped by
/// any [`with_level`] the call runs inside.
#[inline]
pub fn level() -> Level {
    detect::level()
}

/// Runs `f` with the level capped at `cap` on this thread (never raised
/// above [`detected`]; nested caps take the lowest). Work that `f` hands to
/// other threads runs at their own level.
pub fn with_level<R>(cap: Level, f: impl FnOnce() -> R) -> R {
    detect::with_level(cap, f)
}

/// Whether the AVX2 twins may run on this thread.
#[inline(always)]
pub(crate) fn avx2() -> bool {
    level() >= Level::Avx2
}

/// Whether the AVX-512 twins may run on this thread.
#[inline(always)]
#[cfg(rasterops_x86)]
pub(crate) fn avx512() -> bool {
    level() >= Level::Avx512
}

/// Whether, on this CPU, eight 8-byte loads beat two AVX2 gathers for
/// eight pairs of neighbouring words (a bilinear row's texel pairs):
/// timed once, on first use, in a few microseconds, with the texture
/// kernel's own two ways (`texture::repeat`). CPUs differ by about three
/// times either way (gathers of eight words cost from about 5 to about 27
/// cycles); both ways read the same words, so the choice changes speed,
/// never results. False without AVX2.
#[cfg(rasterops_x86)]
pub(crate) fn loads_beat_gathers() -> bool {
    static PAY: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    // SAFETY: AVX2 is checked first.
    *PAY.get_or_init(|| avx2() && unsafe { crate::texture::loads_beat_gathers() })
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for l in Level::ALL {
            assert_eq!(Level::from_name(l.name()), Some(l));
            assert_eq!(Level::from_name(&l.name().to_uppercase()), Some(l));
        }
        assert_eq!(Level::from_name("sse9"), None);
    }

    #[test]
    fn caps_only_lower_and_nest() {
        let top = detected();
        assert_eq!(with_level(Level::Avx512, level), top);
        assert_eq!(with_level(Level::Baseline, level), Level::Baseline);
        let inner = with_level(Level::Baseline, || with_level(Level::Avx512, level));
        assert_eq!(inner, Level::Baseline, "an inner cap never raises an outer one");
        assert_eq!(level(), top, "the cap ends with the closure");
        let r = std::panic::catch_unwind(|| with_level(Level::Baseline, || panic!("inside")));
        assert!(r.is_err());
        assert_eq!(level(), top, "the cap ends even when the closure panics");
    }
}
