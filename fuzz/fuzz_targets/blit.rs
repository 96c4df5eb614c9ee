//! Arbitrary geometry, strides, bit offsets, formats, Rops, masks and keys
//! through every block transfer, compared with the per-pixel reference of
//! `tests/suite/common`. The first byte picks the operation; the rest feed its
//! choices. `cargo +nightly fuzz run blit`; `tests/suite/fuzz_corpus.rs` replays
//! `corpus/blit` on stable.
#![no_main]

#[path = "../../tests/suite/common/mod.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Some((&op, rest)) = data.split_first() {
        let case = common::cases::ALL[op as usize % common::cases::ALL.len()];
        if let Err(e) = case(&mut common::Rng::from_bytes(rest)) {
            panic!("{e}");
        }
    }
});
