//! Every block transfer between aliasing `RawBytes` views of one buffer
//! behaves as if its whole source had been read first: random cases here,
//! the fuzz corpus (`fuzz/corpus/alias`) in `tests/suite/fuzz_corpus.rs`.

use crate::common;
use common::{alias_case, Rng};

fn cases() -> u64 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
        * 40
}

#[test]
fn every_operation_between_aliasing_views_reads_its_source_first() {
    let n = cases();
    let mut tried = [0u64; alias_case::OPS.len()];
    for seed in 0..n {
        for (op, t) in tried.iter_mut().enumerate() {
            let mut rng = Rng::new(seed * 31 + op as u64);
            if let Err(e) = alias_case::run_op(op, &mut rng) {
                panic!("seed {seed}: {e}");
            }
            *t += 1;
        }
    }
    for (name, t) in alias_case::OPS.iter().zip(tried) {
        println!("aliasing {name}: {t} inputs, all as if the source were read first");
    }
}

/// Item 1 of the reliability issue: a glyph held in video memory, colour
/// expanded into the same video memory at the same pitch, the destination
/// rows running into source rows not yet read.
#[test]
fn mono_expansion_from_video_memory_into_itself() {
    let stride = 64;
    let mut mem = vec![0u8; stride * 20];
    for (i, b) in mem.iter_mut().enumerate() {
        *b = (i as u8).wrapping_mul(37) ^ 0x5a;
    }
    let glyph = mem[..stride * 16].to_vec();
    let mut want = mem.clone();
    {
        let src = rasterops::Surface::from_bytes(&glyph[..], 8, 16, stride, rasterops::Format::Index1Msb).unwrap();
        // Destination: 8 pixels of 4 bytes, starting 40 bytes after the glyph: row i ends past
        // the start of glyph row i + 1.
        let mut dst = rasterops::Surface::from_bytes(
            &mut want[40..40 + 15 * stride + 32],
            8,
            16,
            stride,
            rasterops::Format::Xrgb8888,
        )
        .unwrap();
        let o = rasterops::MonoOptions::opaque(0x00ff_ffff, 0);
        rasterops::blit::expand_mono(&src, src.bounds(), &mut dst, 0, 0, &o).unwrap();
    }
    let base = mem.as_mut_ptr();
    // SAFETY: both views lie inside `mem`, which outlives them; no
    // reference to `mem` is used while they are.
    let (a, b) = unsafe {
        (
            rasterops::RawBytes::new(base, 16 * stride),
            rasterops::RawBytes::new(base.add(40), 15 * stride + 32),
        )
    };
    let src = rasterops::Surface::from_bytes(a, 8, 16, stride, rasterops::Format::Index1Msb).unwrap();
    let mut dst = rasterops::Surface::from_bytes(b, 8, 16, stride, rasterops::Format::Xrgb8888).unwrap();
    let o = rasterops::MonoOptions::opaque(0x00ff_ffff, 0);
    rasterops::blit::expand_mono(&src, src.bounds(), &mut dst, 0, 0, &o).unwrap();
    let first = mem.iter().zip(&want).position(|(a, b)| a != b);
    assert!(first.is_none(), "first difference at byte {first:?}");
}

/// A surface over raw memory is `Send`: a guest framebuffer drawn on one
/// thread and read on another (each half of the buffer by one thread, as
/// `RawBytes`' contract asks), with the bytes each wrote seen after the
/// join.
#[test]
fn raw_surfaces_move_to_other_threads() {
    fn send<T: Send>(t: T) -> T {
        t
    }
    let (w, h) = (16u32, 8u32);
    let mut vram = vec![0u8; (w * h * 4) as usize];
    let half = vram.len() / 2;
    let base = vram.as_mut_ptr();
    // SAFETY: `vram` outlives both views and is not touched until the
    // scope ends; the two views cover disjoint halves, one thread each.
    let (top, bottom) = unsafe {
        (
            rasterops::RawBytes::new(base, half),
            rasterops::RawBytes::new(base.add(half), half),
        )
    };
    std::thread::scope(|sc| {
        for (raw, value) in [(top, 0x0011_2233u32), (bottom, 0x0044_5566)] {
            let mut s = send(
                rasterops::Surface::from_bytes(raw, w, h / 2, (w * 4) as usize, rasterops::Format::Xrgb8888).unwrap(),
            );
            sc.spawn(move || s.fill(rasterops::Rect::new(0, 0, w, h / 2), value));
        }
    });
    let words: Vec<u32> = vram
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert!(words[..words.len() / 2].iter().all(|&p| p == 0x0011_2233));
    assert!(words[words.len() / 2..].iter().all(|&p| p == 0x0044_5566));
}
