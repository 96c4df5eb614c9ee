//! Every block transfer between aliasing `RawBytes` views of one buffer,
//! compared with the same call after the source was copied out first.
//! `cargo +nightly fuzz run alias`; `tests/suite/fuzz_corpus.rs` replays
//! `corpus/alias` on stable.
#![no_main]

#[path = "../../tests/suite/common/mod.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = common::alias_case::run(&mut common::Rng::from_bytes(data)) {
        panic!("{e}");
    }
});
