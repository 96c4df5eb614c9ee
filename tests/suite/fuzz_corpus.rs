//! Replays the fuzz corpora (`fuzz/corpus/<target>`) on the stable
//! toolchain, through the same cases the fuzz targets run.

use crate::common;
use common::{cases, Rng};

/// Runs `case` on every input of one target's corpus, in name order;
/// panics on the first failure. Returns the number of inputs run.
fn replay(target: &str, mut case: impl FnMut(&[u8]) -> Option<Result<(), String>>) -> usize {
    let dir = format!("{}/fuzz/corpus/{target}", env!("CARGO_MANIFEST_DIR"));
    let mut entries: Vec<_> = std::fs::read_dir(&dir).expect("corpus directory").flatten().collect();
    entries.sort_by_key(|e| e.path());
    let mut n = 0;
    for e in entries {
        let data = std::fs::read(e.path()).unwrap();
        if let Some(r) = case(&data) {
            if let Err(msg) = r {
                panic!("{}: {msg}", e.path().display());
            }
            n += 1;
        }
    }
    n
}

#[test]
fn fuzz_corpus_replays_clean() {
    // The first byte picks the operation, as in the fuzz target.
    let n = replay("blit", |data| {
        let (&op, rest) = data.split_first()?;
        Some(cases::ALL[op as usize % cases::ALL.len()](&mut Rng::from_bytes(rest)))
    });
    assert!(n >= 6, "corpus holds {n} inputs; every operation should have seeds");
}

#[test]
fn fragment_fuzz_corpus_replays_clean() {
    let n = replay("fragment", |data| {
        Some(common::fragment_case::run(&mut Rng::from_bytes(data)))
    });
    assert!(n >= 8, "corpus holds {n} inputs");
}

#[test]
fn raster_fuzz_corpus_replays_clean() {
    let n = replay("raster", |data| {
        Some(common::raster_case::run(&mut Rng::from_bytes(data)))
    });
    assert!(n >= 8, "corpus holds {n} inputs");
}

#[test]
fn alias_fuzz_corpus_replays_clean() {
    let n = replay("alias", |data| {
        Some(common::alias_case::run(&mut Rng::from_bytes(data)))
    });
    assert!(n >= 8, "corpus holds {n} inputs");
}
