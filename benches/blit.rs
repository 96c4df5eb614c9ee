//! Finer cases beside `examples/perf.rs`: criterion timings of the blit
//! core at a few sizes. `cargo bench --features bench`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rasterops::{blit, BlitOptions, Format, MonoOptions, Rect, Rop, Surface};
use std::hint::black_box;

fn surface(w: u32, h: u32, f: Format, seed: u8) -> Surface<Vec<u8>> {
    let mut s = Surface::new(w, h, f).unwrap();
    for (i, b) in s.bytes_mut().iter_mut().enumerate() {
        *b = (i as u8).wrapping_mul(31).wrapping_add(seed);
    }
    s
}

fn bench(c: &mut Criterion) {
    for &n in &[64u32, 256, 1024] {
        let mut g = c.benchmark_group(format!("{n}x{n}"));
        g.throughput(Throughput::Elements((n * n) as u64));
        let src = surface(n, n, Format::Xrgb8888, 1);
        let mut dst = surface(n, n, Format::Xrgb8888, 2);
        for rop in [Rop::COPY, Rop::XOR, Rop::AND_INVERTED] {
            let o = BlitOptions::new().rop(rop);
            g.bench_function(BenchmarkId::new("blit_xrgb8888", rop.code()), |b| {
                b.iter(|| blit::copy(black_box(&src), src.bounds(), &mut dst, 0, 0, &o).unwrap())
            });
        }
        g.bench_function("scroll_one_row_xrgb8888", |b| {
            b.iter(|| {
                dst.copy_within(Rect::new(0, 1, n, n - 1), 0, 0, &BlitOptions::new())
                    .unwrap()
            })
        });
        g.bench_function("fill_xrgb8888", |b| {
            b.iter(|| dst.fill(black_box(dst.bounds()), 0x123456))
        });
        let masked = BlitOptions::new().plane_mask(0x00ff_00ff);
        g.bench_function("blit_masked_xrgb8888", |b| {
            b.iter(|| blit::copy(black_box(&src), src.bounds(), &mut dst, 0, 0, &masked).unwrap())
        });
        let rgb = surface(n, n, Format::Rgb565Le, 3);
        g.bench_function("convert_rgb565_to_xrgb8888", |b| {
            b.iter(|| blit::copy(black_box(&rgb), rgb.bounds(), &mut dst, 0, 0, &BlitOptions::new()).unwrap())
        });
        let mono = surface(n + 8, n, Format::Index1Msb, 4);
        let mut mono_d = surface(n + 8, n, Format::Index1Msb, 5);
        g.bench_function("mono1_unaligned_copy", |b| {
            b.iter(|| {
                blit::copy(
                    black_box(&mono),
                    Rect::new(3, 0, n, n),
                    &mut mono_d,
                    5,
                    0,
                    &BlitOptions::new(),
                )
                .unwrap()
            })
        });
        let mo = MonoOptions::opaque(0xffffff, 0);
        g.bench_function("expand_mono1_xrgb8888", |b| {
            b.iter(|| blit::expand_mono(black_box(&mono), Rect::new(0, 0, n, n), &mut dst, 0, 0, &mo).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
