//! The unit tests' random cases: a seeded xorshift (the integration suite
//! has its own, `tests/suite/common`).

/// The xorshift64 sequence from `seed` (not zero).
pub(crate) fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}
