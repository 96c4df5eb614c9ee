//! Arbitrary spans and per-fragment states through the write model (plain
//! and multisampled targets): nothing may panic, and the only error is the
//! documented one.
//! `cargo +nightly fuzz run fragment`; `tests/suite/fuzz_corpus.rs` replays
//! `corpus/fragment` on stable.
#![no_main]

#[path = "../../tests/suite/common/mod.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = common::fragment_case::run(&mut common::Rng::from_bytes(data)) {
        panic!("{e}");
    }
});
