//! Raw vertex data (any float bits) and any raster and fragment state
//! through the 3D layer, plain and multisampled: no panic, no fragment
//! outside the target or the scissor. `cargo +nightly fuzz run raster`;
//! `tests/suite/fuzz_corpus.rs` replays `corpus/raster` on stable.
#![no_main]

#[path = "../../tests/suite/common/mod.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = common::raster_case::run(&mut common::Rng::from_bytes(data)) {
        panic!("{e}");
    }
});
