//! The integration tests, one binary: each file is a module, and the
//! references they share (`common`) are compiled once.
//!
//! `cargo test --release` runs them all; `cargo test --release --test
//! suite -- texture::` one file's.

// `x % 2 == 0` reads as the coin flip it is in the random cases.
#![allow(clippy::manual_is_multiple_of)]

/// The BitBLT engine of examples/cirrus.rs.
#[path = "../../examples/common/cirrus.rs"]
mod cirrus_model;
mod common;
/// The chart's scene suite: meshes and the analytic texture coordinate
/// where a window ray meets each.
#[path = "../../examples/common/scenes.rs"]
mod scenes;
/// The terminal of examples/terminal.rs.
#[path = "../../examples/common/terminal.rs"]
mod terminal_model;

/// What the property tests generate: a case's choices and a seed (see
/// `Rng::from_fields`); proptest shrinks both.
pub fn case_inputs() -> impl proptest::strategy::Strategy<Value = (Vec<u64>, u64)> {
    use proptest::prelude::{any, prop};
    (prop::collection::vec(any::<u64>(), 0..160), any::<u64>())
}

mod aliasing;
mod auto;
mod blit_reference;
mod bounds;
mod cirrus;
mod conventions;
mod failure_regimes;
mod formats;
mod fragment_fast;
mod fragment_ops;
mod fragment_program;
mod fuzz_corpus;
mod hostile;
mod interop;
mod msaa;
mod never_writes;
mod overlap;
mod parallel;
mod published_tables;
mod raster;
mod rop_tables;
mod routes;
mod shading;
mod span;
mod terminal;
mod texture;
