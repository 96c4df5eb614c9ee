//! Replays the fuzz seed corpus (`fuzz/corpus/blit`) on the stable
//! toolchain, through the same cases the fuzz target runs.

mod common;
use common::{cases, Rng};

#[test]
fn fuzz_corpus_replays_clean() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/corpus/blit");
    let mut n = 0;
    let mut entries: Vec<_> = std::fs::read_dir(dir).expect("corpus directory").flatten().collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let data = std::fs::read(e.path()).unwrap();
        if let Some((&op, rest)) = data.split_first() {
            let case = cases::ALL[op as usize % cases::ALL.len()];
            if let Err(msg) = case(&mut Rng::from_bytes(rest)) {
                panic!("{}: {msg}", e.path().display());
            }
            n += 1;
        }
    }
    assert!(n >= 6, "corpus holds {n} inputs; every operation should have seeds");
}

#[test]
fn fragment_fuzz_corpus_replays_clean() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/corpus/fragment");
    let mut n = 0;
    for e in std::fs::read_dir(dir).expect("corpus directory").flatten() {
        let data = std::fs::read(e.path()).unwrap();
        if let Err(msg) = common::fragment_case::run(&mut Rng::from_bytes(&data)) {
            panic!("{}: {msg}", e.path().display());
        }
        n += 1;
    }
    assert!(n >= 8, "corpus holds {n} inputs");
}

#[test]
fn raster_fuzz_corpus_replays_clean() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/corpus/raster");
    let mut n = 0;
    for e in std::fs::read_dir(dir).expect("corpus directory").flatten() {
        let data = std::fs::read(e.path()).unwrap();
        if let Err(msg) = common::raster_case::run(&mut Rng::from_bytes(&data)) {
            panic!("{}: {msg}", e.path().display());
        }
        n += 1;
    }
    assert!(n >= 8, "corpus holds {n} inputs");
}

#[test]
fn alias_fuzz_corpus_replays_clean() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/corpus/alias");
    let mut n = 0;
    for e in std::fs::read_dir(dir).expect("corpus directory").flatten() {
        let data = std::fs::read(e.path()).unwrap();
        if let Err(msg) = common::alias_case::run(&mut Rng::from_bytes(&data)) {
            panic!("{}: {msg}", e.path().display());
        }
        n += 1;
    }
    assert!(n >= 8, "corpus holds {n} inputs");
}
