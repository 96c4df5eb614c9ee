//! Which loop a call took, for tests: a fast path that silently falls
//! back to the general loop writes the same pixels, so only a record of
//! the route can tell. Each plan, program or kernel choice calls
//! `taken` with a fixed name; the record is kept only on a thread
//! inside [`trace`], so the cost elsewhere is one relaxed load.

#[cfg(feature = "std")]
mod imp {
    use alloc::vec::Vec;
    use core::cell::RefCell;
    use core::sync::atomic::{AtomicUsize, Ordering};

    /// How many threads are inside [`trace`].
    static TRACING: AtomicUsize = AtomicUsize::new(0);

    std::thread_local! {
        static LOG: RefCell<Option<Vec<&'static str>>> = const { RefCell::new(None) };
    }

    #[inline(always)]
    pub(crate) fn taken(route: &'static str) {
        if TRACING.load(Ordering::Relaxed) != 0 {
            note(route);
        }
    }

    #[cold]
    fn note(route: &'static str) {
        LOG.with(|l| {
            if let Some(v) = l.borrow_mut().as_mut() {
                v.push(route);
            }
        });
    }

    pub fn trace<R>(f: impl FnOnce() -> R) -> (R, Vec<&'static str>) {
        struct End(Option<Vec<&'static str>>);
        impl Drop for End {
            fn drop(&mut self) {
                LOG.with(|l| *l.borrow_mut() = self.0.take());
                TRACING.fetch_sub(1, Ordering::Relaxed);
            }
        }
        TRACING.fetch_add(1, Ordering::Relaxed);
        let end = End(LOG.with(|l| l.borrow_mut().replace(Vec::new())));
        let r = f();
        let log = LOG.with(|l| l.borrow_mut().replace(Vec::new())).unwrap_or_default();
        drop(end);
        (r, log)
    }
}

#[cfg(feature = "std")]
pub(crate) use imp::taken;

/// Without `std` nothing is recorded.
#[cfg(not(feature = "std"))]
#[inline(always)]
pub(crate) fn taken(_route: &'static str) {}

/// Runs `f` and returns, with its result, the names of the routes (plans,
/// strategies, kernel twins) that the library took on this thread while
/// it ran, in order. For tests that pin the choice of a fast path; the
/// names are not a stable interface.
#[doc(hidden)]
#[cfg(feature = "std")]
pub fn trace<R>(f: impl FnOnce() -> R) -> (R, alloc::vec::Vec<&'static str>) {
    imp::trace(f)
}
