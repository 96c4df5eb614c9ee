//! Byte moves handed to the C library in sizes every libc copies well.
//!
//! glibc before 2.39 copies blocks above its `rep movsb` threshold (2 KiB
//! to 8 KiB, by vector width) with `rep movsb`, which AMD's Zen 2 and
//! Zen 3 run about 20 times slower when the destination lies a few bytes
//! past the source modulo 4 096: exactly where two equal heap allocations
//! (two surfaces of one size) land, 16 bytes apart. Copies at such a
//! distance go in pieces of at most [`PIECE`] bytes, below every
//! threshold; every other copy is one call, as before.

/// The largest piece at a distance that `rep movsb` handles badly.
pub(super) const PIECE: usize = 2048;

/// Whether `dst − src` modulo 4 096 is a distance at which `rep movsb`
/// may crawl: the destination at most 63 bytes past the source's page
/// offset (the store of one line aliases the loads of the next).
#[inline(always)]
fn aliasing(src: *const u8, dst: *const u8) -> bool {
    let d = (dst as usize).wrapping_sub(src as usize) & 4095;
    (1..64).contains(&d)
}

/// `core::ptr::copy(src, dst, n)` (memmove), in pieces of at most
/// [`PIECE`] bytes where the distance is one `rep movsb` handles badly;
/// the pieces run from the end where the destination lies past an
/// overlapping source, so each reads bytes not yet written.
///
/// # Safety
/// As `core::ptr::copy`: `n` bytes from `src` readable, from `dst`
/// writable.
#[inline]
pub(super) unsafe fn copy(src: *const u8, dst: *mut u8, n: usize) {
    if n <= PIECE || !aliasing(src, dst) {
        // SAFETY: the caller's contract.
        return unsafe { core::ptr::copy(src, dst, n) };
    }
    let pieces = n.div_ceil(PIECE);
    let backward = (dst as usize) > (src as usize);
    for k in 0..pieces {
        let p = if backward { pieces - 1 - k } else { k };
        let (at, len) = (p * PIECE, PIECE.min(n - p * PIECE));
        // SAFETY: piece p lies inside the n bytes of both; in this order
        // (from the end when the destination lies past the source) no
        // piece's source bytes are written before they are read, beyond
        // what memmove of the piece itself handles.
        unsafe { core::ptr::copy(src.add(at), dst.add(at), len) };
    }
}

/// [`copy`] of blocks that do not overlap (memcpy).
///
/// # Safety
/// As `core::ptr::copy_nonoverlapping`.
#[inline]
pub(super) unsafe fn copy_nonoverlapping(src: *const u8, dst: *mut u8, n: usize) {
    if n <= PIECE || !aliasing(src, dst) {
        // SAFETY: the caller's contract.
        return unsafe { core::ptr::copy_nonoverlapping(src, dst, n) };
    }
    for at in (0..n).step_by(PIECE) {
        // SAFETY: the piece lies inside the n bytes of both, which do
        // not overlap.
        unsafe { core::ptr::copy_nonoverlapping(src.add(at), dst.add(at), PIECE.min(n - at)) };
    }
}

#[cfg(test)]
mod tests {
    use alloc::vec::Vec;

    /// Both moves against `copy_within` on one buffer: every distance
    /// near the aliasing window, both directions, lengths around the
    /// piece size, overlapping and not.
    #[test]
    fn moves_are_memmove() {
        let len = 3 * super::PIECE + 8192 + 512;
        let start: Vec<u8> = (0..len).map(|i| (i * 7 + i / 251) as u8).collect();
        for n in [1usize, 100, 2048, 2049, 4096, 5000, 3 * 2048 + 17] {
            for delta in [
                -4160isize, -4097, -4095, -64, -16, -1, 1, 16, 63, 64, 4096, 4097, 4112, 4159, 4160,
            ] {
                let (s0, d0) = if delta >= 0 {
                    (0, delta as usize)
                } else {
                    ((-delta) as usize, 0)
                };
                if s0.max(d0) + n > len {
                    continue;
                }
                let mut want = start.clone();
                want.copy_within(s0..s0 + n, d0);
                let mut got = start.clone();
                let p = got.as_mut_ptr();
                // SAFETY: both ranges lie inside `got`.
                unsafe { super::copy(p.add(s0), p.add(d0), n) };
                assert!(got == want, "copy, {n} bytes, δ {delta}");
                if delta.unsigned_abs() >= n {
                    let mut got = start.clone();
                    let p = got.as_mut_ptr();
                    // SAFETY: both ranges lie inside `got` and apart.
                    unsafe { super::copy_nonoverlapping(p.add(s0), p.add(d0), n) };
                    assert!(got == want, "copy_nonoverlapping, {n} bytes, δ {delta}");
                }
            }
        }
    }
}
