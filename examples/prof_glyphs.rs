use rasterops::{blit, Format, MonoOptions, Rect, Surface};
fn main() {
    let mode = std::env::args().nth(1).unwrap_or_default();
    let mut screen = Surface::new(1024, 1024, Format::Xrgb8888).unwrap();
    let mo = MonoOptions::opaque(0x00ff_ffff, 0x0000_0040);
    let mt = MonoOptions::transparent(0x00ff_ffff);
    let mut big = Surface::new(1024, 1024, Format::Index1Msb).unwrap();
    for (i, b) in big.bytes_mut().iter_mut().enumerate() {
        *b = (i as u8).wrapping_mul(73) ^ 0x5a;
    }
    match mode.as_str() {
        "glyphs" => {
            for i in 0..100_000u32 {
                let c = (i * 37) % 128;
                let (x, y) = ((i % 128) * 8, (i / 128) * 16 % 1024);
                blit::expand_mono(
                    &big,
                    Rect::new(c as i32 * 8, 0, 8, 16),
                    &mut screen,
                    x as i32,
                    y as i32,
                    &mo,
                )
                .unwrap();
            }
        }
        "fill64" => {
            for _ in 0..10_000 {
                screen.fill(std::hint::black_box(Rect::new(0, 0, 64, 64)), 0x123456);
            }
        }
        "copy64" => {
            let src = Surface::new(64, 64, Format::Xrgb8888).unwrap();
            let o = rasterops::BlitOptions::new();
            for _ in 0..10_000 {
                blit::copy(&src, src.bounds(), &mut screen, 0, 0, &o).unwrap();
            }
        }
        "tiny1" => {
            let src = Surface::new(64, 64, Format::Xrgb8888).unwrap();
            let o = rasterops::BlitOptions::new();
            for i in 0..100_000 {
                blit::copy(&src, Rect::new(0, 0, 1, 1), &mut screen, i & 63, 0, &o).unwrap();
            }
        }
        "tiny" => {
            let src = Surface::new(64, 64, Format::Xrgb8888).unwrap();
            let o = rasterops::BlitOptions::new();
            let t = std::time::Instant::now();
            for i in 0..1_000_000 {
                blit::copy(&src, Rect::new(0, 0, 1, 1), &mut screen, i & 63, 0, &o).unwrap();
            }
            println!("copy 1x1: {:.1} ns/call", t.elapsed().as_nanos() as f64 / 1e6);
            let t = std::time::Instant::now();
            for i in 0..1_000_000 {
                screen.fill(std::hint::black_box(Rect::new(i & 63, 0, 1, 1)), 0x123456);
            }
            println!("fill 1x1: {:.1} ns/call", t.elapsed().as_nanos() as f64 / 1e6);
            let t = std::time::Instant::now();
            for i in 0..1_000_000 {
                blit::copy(&src, Rect::new(0, 0, 64, 64), &mut screen, i & 63, 0, &o).unwrap();
            }
            println!("copy 64x64: {:.1} ns/call", t.elapsed().as_nanos() as f64 / 1e6);
        }
        "transparent" => (0..10).for_each(|_| blit::expand_mono(&big, big.bounds(), &mut screen, 0, 0, &mt).unwrap()),
        "mono_copy" => {
            let mut d = Surface::new(1032, 1024, Format::Index1Msb).unwrap();
            let o = rasterops::BlitOptions::new();
            (0..10).for_each(|_| blit::copy(&big, Rect::new(3, 0, 1000, 1024), &mut d, 5, 0, &o).unwrap())
        }
        _ => (0..10).for_each(|_| blit::expand_mono(&big, big.bounds(), &mut screen, 0, 0, &mo).unwrap()),
    }
}
