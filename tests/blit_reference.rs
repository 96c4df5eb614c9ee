//! Differential tests: every block transfer against the naive per-pixel
//! reference in `common`, over random formats, sizes, strides, bit offsets,
//! rectangles (negative and out of range too), Rops, masks and keys. The
//! cases live in `common/cases.rs`, shared with the fuzz target.
//!
//! Case count: proptest's default (256) or `PROPTEST_CASES`.

mod common;
use common::{cases, Rng};
use proptest::prelude::{any, prop_assert, proptest};

proptest! {
    #[test]
    fn copy_between_surfaces(seed in any::<u64>()) {
        let r = cases::copy_between_surfaces(&mut Rng::new(seed));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn copy_within_one_surface_is_a_copy_through_a_temporary(seed in any::<u64>()) {
        let r = cases::copy_within_one_surface_is_a_copy_through_a_temporary(&mut Rng::new(seed));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn copy_between_aliasing_raw_views(seed in any::<u64>()) {
        let r = cases::copy_between_aliasing_raw_views(&mut Rng::new(seed));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn solid_fill(seed in any::<u64>()) {
        let r = cases::solid_fill(&mut Rng::new(seed));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn pattern_fill_and_rop3_blit(seed in any::<u64>()) {
        let r = cases::pattern_fill_and_rop3_blit(&mut Rng::new(seed));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn mono_expansion(seed in any::<u64>()) {
        let r = cases::mono_expansion(&mut Rng::new(seed));
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}
