//! Headline speed cases and their peers, measured in the same run on the
//! same data; one JSON object per line (see DESIGN.md, "Performance
//! contract"). `ratio` = peer time / our time: above 1, we are faster.
//!
//! cargo run --release --example perf [-- --quick] [-- --only raster | states | fragment | sizes | threads | scaling]
//! [-- --isa baseline | avx2 | avx512]
//!
//! `--isa` caps the instruction-set level for the whole run (as the
//! environment variable `RASTEROPS_ISA` does); the first line names the
//! level and the CPU.

use std::hint::black_box;
use std::time::Instant;

use rasterops::{blit, BlitOptions, Format, MonoOptions, Rect, Rop, Surface};

#[derive(Clone, Copy)]
struct Timer {
    samples: usize,
    min_sample_ns: u128,
}

impl Timer {
    /// Medians of `ours` and `peer` in ns per call, their samples
    /// interleaved so that the machine's drift hits both alike.
    fn pair(&self, mut ours: impl FnMut(), mut peer: impl FnMut()) -> (f64, f64) {
        let io = self.calibrate(&mut ours);
        let ip = self.calibrate(&mut peer);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..self.samples {
            a.push(Self::sample(&mut ours, io));
            b.push(Self::sample(&mut peer, ip));
        }
        (median(a), median(b))
    }

    /// A batch size that lasts at least `min_sample_ns`.
    fn calibrate(&self, f: &mut impl FnMut()) -> u64 {
        let mut iters = 1u64;
        loop {
            let t = Instant::now();
            for _ in 0..iters {
                f();
            }
            if t.elapsed().as_nanos() >= self.min_sample_ns || iters > 1 << 30 {
                return iters;
            }
            iters *= 2;
        }
    }

    fn sample(f: &mut impl FnMut(), iters: u64) -> f64 {
        let t = Instant::now();
        for _ in 0..iters {
            f();
        }
        t.elapsed().as_nanos() as f64 / iters as f64
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn line(case: &str, w: u32, h: u32, ours: f64, peer: &str, peer_ns: f64, px: f64) {
    println!(
        "{{\"case\":\"{case}\",\"w\":{w},\"h\":{h},\"ours_ns_per_px\":{:.4},\"peer\":\"{peer}\",\"peer_ns_per_px\":{:.4},\"ratio\":{:.3}}}",
        ours / px,
        peer_ns / px,
        peer_ns / ours
    );
}

/// The peer of a Rop blit: a plain loop of that one function over u32 rows.
#[inline(never)]
fn peer_rop_loop<F: Fn(u32, u32) -> u32>(dst: &mut [u32], src: &[u32], f: F) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d = f(s, *d);
    }
}

macro_rules! peer_rop {
    ($code:expr, $d:expr, $s:expr, $w:expr) => {{
        let w = $w;
        macro_rules! go {
            ($f:expr) => {
                for (dr, sr) in $d.chunks_exact_mut(w).zip($s.chunks_exact(w)) {
                    peer_rop_loop(dr, sr, $f)
                }
            };
        }
        match $code {
            0 => go!(|_, _| 0),
            1 => go!(|s, d| s & d),
            2 => go!(|s, d| s & !d),
            3 => go!(|s, _| s),
            4 => go!(|s, d| !s & d),
            5 => go!(|_, d| d),
            6 => go!(|s, d| s ^ d),
            7 => go!(|s, d| s | d),
            8 => go!(|s, d| !(s | d)),
            9 => go!(|s, d| !(s ^ d)),
            10 => go!(|_, d| !d),
            11 => go!(|s, d| s | !d),
            12 => go!(|s, _| !s),
            13 => go!(|s, d| !s | d),
            14 => go!(|s, d| !(s & d)),
            _ => go!(|_, _| u32::MAX),
        }
    }};
}

#[path = "common/mod.rs"]
mod common;
#[path = "common/scenes.rs"]
mod scenes;
#[path = "perf/threads.rs"]
mod threads;

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    // `--only raster`: just the 3D layer's cases (for iterating on them).
    let raster_only = std::env::args().any(|a| a == "raster");
    // `--only blit`: the blit core's and the glyph cases.
    let blit_only = std::env::args().any(|a| a == "blit");
    let t = if quick {
        Timer {
            samples: 5,
            min_sample_ns: 400_000,
        }
    } else {
        Timer {
            samples: 15,
            min_sample_ns: 3_000_000,
        }
    };
    // Let the clock settle before the first case is timed.
    let warm = Instant::now();
    let mut spin = 0u64;
    while warm.elapsed().as_millis() < 300 {
        spin = black_box(spin.wrapping_mul(6364136223846793005).wrapping_add(1));
    }
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--doc") {
        return write_perf_doc(quick);
    }
    let level = match args.iter().position(|a| a == "--isa").and_then(|i| args.get(i + 1)) {
        Some(name) => rasterops::cpu::Level::from_name(name).unwrap_or_else(|| panic!("--isa {name}: not a level")),
        None => rasterops::cpu::Level::Avx512,
    };
    // Every line on one thread (draws share their rows out over rayon's
    // pool), but the threaded ones, which build pools of their own.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    one.install(|| rasterops::cpu::with_level(level, || run_cases(&t, raster_only, blit_only)));
}

/// `--doc`: a full run at every level this CPU has (each a run of this
/// binary with `--isa`, so that every level starts cold), written to
/// `docs/PERF.md` as one table, the ratios of each level side by side.
fn write_perf_doc(quick: bool) {
    use rasterops::cpu::{detected, Level};
    let exe = std::env::current_exe().expect("the perf binary's path");
    let levels: Vec<Level> = Level::ALL.into_iter().filter(|&l| l <= detected()).collect();
    // (case, size) -> (peer, one (ns/px, ratio) per level), in first-seen order.
    type Row = ((String, String), String, Vec<Option<(String, String)>>);
    let mut rows: Vec<Row> = Vec::new();
    for (k, level) in levels.iter().enumerate() {
        let mut text = String::new();
        // The main run, then the copy of every common size.
        for mode in [None, Some("sizes")] {
            let mut cmd = std::process::Command::new(&exe);
            cmd.args(["--isa", level.name()]);
            cmd.args(mode);
            if quick {
                cmd.arg("--quick");
            }
            eprintln!("perf --doc: running at {} {}", level.name(), mode.unwrap_or(""));
            let out = cmd.output().expect("a run of the perf binary");
            text += &String::from_utf8_lossy(&out.stdout);
        }
        let mut seen = std::collections::HashMap::new();
        for l in text.lines() {
            let Some(case) = field(l, "case") else { continue };
            let size = match (field(l, "w"), field(l, "h")) {
                (Some(w), Some(h)) => format!("{w}×{h}"),
                _ => field(l, "count").map(|c| format!("{c} items")).unwrap_or_default(),
            };
            // A case may print several lines of one size: number them.
            let n = seen.entry((case.clone(), size.clone())).or_insert(0);
            *n += 1;
            let key = (case, if *n > 1 { format!("{size} #{n}") } else { size });
            let value = (
                field(l, "ours_ns_per_px").unwrap_or_default(),
                field(l, "ratio").unwrap_or_default(),
            );
            let peer = field(l, "peer").unwrap_or_default();
            match rows.iter_mut().find(|r| r.0 == key) {
                Some(r) => r.2[k] = Some(value),
                None => {
                    let mut v = vec![None; levels.len()];
                    v[k] = Some(value);
                    rows.push((key, peer, v));
                }
            }
        }
    }
    let mut doc = String::new();
    doc += "# Performance, per instruction-set level\n\n";
    doc += "Generated by `cargo run --release --example perf -- --doc` (do not edit by hand);\n";
    doc += "each level is a run of its own on one machine, capped with `--isa`.\n\n";
    doc += &format!(
        "- CPU: {}\n- levels: {}\n",
        cpu_name(),
        levels.iter().map(|l| l.name()).collect::<Vec<_>>().join(", ")
    );
    if quick {
        doc += "- timer: `--quick` (fewer, shorter samples: noisier)\n";
    }
    doc += "\nEach cell is `ours ns/px · ratio`; the ratio is the peer's time over ours in the same run\n";
    doc += "(above 1: faster than the peer). Compare levels by their ratios, not across machines.\n\n";
    doc += "| case | size | peer |";
    for l in &levels {
        doc += &format!(" {} |", l.name());
    }
    doc += "\n|---|---|---|";
    for _ in &levels {
        doc += "---|";
    }
    doc += "\n";
    for ((case, size), peer, vals) in &rows {
        doc += &format!("| `{case}` | {size} | {peer} |");
        for v in vals {
            match v {
                Some((ns, r)) if !ns.is_empty() => doc += &format!(" {ns} · {r} |"),
                Some((_, r)) => doc += &format!(" {r} |"),
                None => doc += " |",
            }
        }
        doc += "\n";
    }
    std::fs::write("docs/PERF.md", doc).expect("docs/PERF.md written");
    eprintln!("perf --doc: wrote docs/PERF.md ({} lines)", rows.len());
}

/// The value of `key` in one flat JSON line of this binary's output
/// (strings unquoted).
fn field(line: &str, key: &str) -> Option<String> {
    let at = line.find(&format!("\"{key}\":"))? + key.len() + 3;
    let rest = &line[at..];
    Some(if let Some(r) = rest.strip_prefix('"') {
        r[..r.find('"')?].to_string()
    } else {
        rest[..rest.find([',', '}'])?].to_string()
    })
}

/// The CPU's model name, for the first line of a run.
fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// Copies of every common size between two surfaces as users allocate
/// them (`Surface::new`, so two equal allocations), against a row-by-row
/// `copy_from_slice` over the same two buffers.
fn copy_sizes(t: &Timer) {
    for size in [16u32, 24, 32, 48, 64, 96, 128, 192, 256, 384, 512] {
        let src = common::filled(size, size, Format::Xrgb8888, 1);
        let mut dst = Surface::new(size, size, Format::Xrgb8888).unwrap();
        let r = Rect::from_size(size, size);
        let o = BlitOptions::new();
        let row = size as usize * 4;
        let (ours, peer) = {
            let dst = std::cell::RefCell::new(&mut dst);
            t.pair(
                || blit::copy(black_box(&src), r, &mut **dst.borrow_mut(), 0, 0, &o).unwrap(),
                || {
                    let mut d = dst.borrow_mut();
                    for (d, s) in d
                        .bytes_mut()
                        .chunks_exact_mut(row)
                        .zip(black_box(src.bytes()).chunks_exact(row))
                    {
                        d.copy_from_slice(s);
                    }
                },
            )
        };
        line(
            "blit_copy_xrgb8888_sizes",
            size,
            size,
            ours,
            "memcpy",
            peer,
            (size * size) as f64,
        );
    }
}

fn run_cases(t: &Timer, raster_only: bool, blit_only: bool) {
    let t = *t;
    println!(
        "{{\"isa\":\"{}\",\"cpu\":\"{}\"}}",
        rasterops::cpu::level().name(),
        cpu_name()
    );
    if std::env::args().any(|a| a == "sizes") {
        copy_sizes(&t);
        return;
    }
    if std::env::args().any(|a| a == "fragment") {
        fragment_cases(&t);
        return;
    }
    if std::env::args().any(|a| a == "states") {
        let (tex, verts) = (common::checker(512, 32), common::floor_vertices(1024, 1024));
        floor_states(&t, &tex, &verts);
        return;
    }
    if std::env::args().any(|a| a == "threads") {
        threads::cases(&t);
        return;
    }
    if std::env::args().any(|a| a == "scaling") {
        threads::scaling(&t);
        return;
    }
    if raster_only {
        raster_cases(&t);
        return;
    }
    for &(w, h) in &[(1024u32, 1024u32), (64, 64)] {
        let px = (w * h) as f64;
        let src = common::filled(w, h, Format::Xrgb8888, 1);
        let mut dst = common::filled(w, h, Format::Xrgb8888, 2);
        let r = Rect::from_size(w, h);
        let sb = src.bytes().to_vec();
        let mut db = dst.bytes().to_vec();
        let row = w as usize * 4;

        // Copy between two surfaces, against row-by-row copy_from_slice.
        let o = BlitOptions::new();
        let (ours, peer) = t.pair(
            || blit::copy(black_box(&src), r, &mut dst, 0, 0, &o).unwrap(),
            || {
                for (d, s) in db.chunks_exact_mut(row).zip(black_box(&sb).chunks_exact(row)) {
                    d.copy_from_slice(s);
                }
            },
        );
        line("blit_copy_xrgb8888", w, h, ours, "memcpy", peer, px);

        // Scroll by one row and by one pixel within one surface.
        let (ours, peer) = t.pair(
            || dst.copy_within(Rect::new(0, 1, w, h - 1), 0, 0, &o).unwrap(),
            || db.copy_within(row.., 0),
        );
        line("blit_scroll_xrgb8888_row", w, h, ours, "copy_within", peer, px);
        let (ours, peer) = t.pair(
            || dst.copy_within(Rect::new(1, 0, w - 1, h), 0, 0, &o).unwrap(),
            || db.copy_within(4.., 0),
        );
        line("blit_scroll_xrgb8888_px", w, h, ours, "copy_within", peer, px);

        // The 16 modes against a plain loop of the one function.
        let s32: Vec<u32> = bytemuck::cast_slice(src.bytes()).to_vec();
        let mut d32: Vec<u32> = bytemuck::cast_slice(dst.bytes()).to_vec();
        for code in 0..16u8 {
            let rop = Rop::from_code(code).unwrap();
            let o = BlitOptions::new().rop(rop);
            let (ours, peer) = t.pair(
                || blit::copy(black_box(&src), r, &mut dst, 0, 0, &o).unwrap(),
                || peer_rop!(code, d32, black_box(&s32), w as usize),
            );
            line(&format!("blit_rop{code}_xrgb8888"), w, h, ours, "loop", peer, px);
        }

        // Fill against slice::fill.
        let (fill, peer) = t.pair(
            || dst.fill(black_box(r), 0x0012_3456),
            || {
                for d in d32.chunks_exact_mut(w as usize) {
                    d.fill(black_box(0x0012_3456));
                }
            },
        );
        line("fill_xrgb8888", w, h, fill, "slice_fill", peer, px);

        // Fill RGBA8 against tiny-skia's fill_rect (opaque, no AA).
        let mut pm_peer = tiny_skia::Pixmap::new(w, h).unwrap();
        let mut pm_ours = tiny_skia::Pixmap::new(w, h).unwrap();
        let mut paint = tiny_skia::Paint::default();
        paint.set_color_rgba8(0x12, 0x34, 0x56, 0xff);
        paint.anti_alias = false;
        let rect = tiny_skia::Rect::from_xywh(0.0, 0.0, w as f32, h as f32).unwrap();
        let (ours, peer) = t.pair(
            || {
                Surface::from_pixmap_mut(&mut pm_ours)
                    .unwrap()
                    .fill(black_box(r), 0xff56_3412)
            },
            || pm_peer.fill_rect(black_box(rect), &paint, tiny_skia::Transform::identity(), None),
        );
        line("fill_rgba8", w, h, ours, "tiny-skia:fill_rect", peer, px);

        // Copy RGBA8 against tiny-skia draw_pixmap with BlendMode::Source.
        let spm = {
            let mut p = tiny_skia::Pixmap::new(w, h).unwrap();
            p.data_mut().copy_from_slice(src.bytes());
            p
        };
        let ppaint = tiny_skia::PixmapPaint {
            blend_mode: tiny_skia::BlendMode::Source,
            ..Default::default()
        };
        let (ours, peer) = t.pair(
            || {
                let s = Surface::from_pixmap(&spm).unwrap();
                let mut d = Surface::from_pixmap_mut(&mut pm_ours).unwrap();
                blit::copy(black_box(&s), r, &mut d, 0, 0, &BlitOptions::new()).unwrap()
            },
            || {
                pm_peer.draw_pixmap(
                    0,
                    0,
                    black_box(spm.as_ref()),
                    &ppaint,
                    tiny_skia::Transform::identity(),
                    None,
                )
            },
        );
        line("blit_copy_rgba8", w, h, ours, "tiny-skia:draw_pixmap_source", peer, px);

        // An XRGB8888 framebuffer presented in a pixmap, against the plain
        // byte loop a toolkit would write (B, G, R, X to R, G, B, 255).
        let (ours, peer) = t.pair(
            || src.copy_into_pixmap(&mut pm_ours, None).unwrap(),
            || {
                for (d, s) in pm_peer
                    .data_mut()
                    .chunks_exact_mut(4)
                    .zip(black_box(src.bytes()).chunks_exact(4))
                {
                    d.copy_from_slice(&[s[2], s[1], s[0], 255]);
                }
            },
        );
        line("copy_into_pixmap_xrgb8888", w, h, ours, "plain_loop", peer, px);

        // 1 bpp at bit offset 3 to bit offset 5.
        let mono_s = common::filled(w + 8, h, Format::Index1Msb, 3);
        let mut mono_d = common::filled(w + 8, h, Format::Index1Msb, 4);
        let mb = mono_s.bytes().to_vec();
        let mut md = mono_d.bytes().to_vec();
        let mrow = (w as usize).div_ceil(8);
        let stride = mono_s.stride();
        let (ours, peer) = t.pair(
            || blit::copy(black_box(&mono_s), Rect::new(3, 0, w, h), &mut mono_d, 5, 0, &o).unwrap(),
            || {
                for (d, s) in md.chunks_exact_mut(stride).zip(black_box(&mb).chunks_exact(stride)) {
                    d[..mrow].copy_from_slice(&s[..mrow]);
                }
            },
        );
        line("blit_copy_mono1_unaligned", w, h, ours, "memcpy", peer, px);

        // Mono colour expansion (the glyph path) against our own fill.
        let glyphs = common::filled(w, h, Format::Index1Msb, 5);
        let mut fill_dst = common::filled(w, h, Format::Xrgb8888, 6);
        for (name, mo) in [
            (
                "expand_mono1_to_xrgb8888",
                MonoOptions::opaque(0x00ff_ffff, 0x0000_0040),
            ),
            (
                "expand_mono1_transparent_to_xrgb8888",
                MonoOptions::transparent(0x00ff_ffff),
            ),
        ] {
            let (ours, peer) = t.pair(
                || blit::expand_mono(black_box(&glyphs), r, &mut dst, 0, 0, &mo).unwrap(),
                || fill_dst.fill(black_box(r), 0x0012_3456),
            );
            line(name, w, h, ours, "self:fill_xrgb8888", peer, px);
        }
    }

    if !blit_only {
        fragment_cases(&t);
        raster_cases(&t);
        threads::cases(&t);
    }

    // 10 000 separate 8x16 glyphs onto a 1024x1024 screen.
    let font = common::filled(8 * 256, 16, Format::Index1Msb, 9);
    let mut screen = common::filled(1024, 1024, Format::Xrgb8888, 10);
    let mo = MonoOptions::opaque(0x00ff_ffff, 0x0000_0040);
    let n = 10_000u32;
    let mut fill_screen = common::filled(1024, 1024, Format::Xrgb8888, 11);
    // 128 glyphs a text line, lines one under another, wrapping at the bottom.
    let text: Vec<(Rect, i32, i32)> = (0..n)
        .map(|i| {
            let c = (i * 37) % 256;
            let (x, y) = ((i % 128) * 8, (i / 128) * 16 % 1024);
            (Rect::new(c as i32 * 8, 0, 8, 16), x as i32, y as i32)
        })
        .collect();
    let px = (n * 8 * 16) as f64;
    let glyph_line = |name: &str, ours: f64, fill: f64| {
        let fill_per_px = fill / (1024.0 * 1024.0);
        println!(
            "{{\"case\":\"{name}\",\"w\":8,\"h\":16,\"count\":{n},\"glyphs_per_s\":{:.0},\"ours_ns_per_px\":{:.4},\"peer\":\"self:fill_xrgb8888\",\"peer_ns_per_px\":{:.4},\"ratio\":{:.3}}}",
            n as f64 / (ours * 1e-9),
            ours / px,
            fill_per_px,
            fill_per_px / (ours / px)
        );
    };
    // One call a glyph, then the same text through one batched call.
    let (ours, fill) = t.pair(
        || {
            for &(r, x, y) in black_box(&text) {
                blit::expand_mono(&font, r, &mut screen, x, y, &mo).unwrap();
            }
        },
        || fill_screen.fill(black_box(Rect::new(0, 0, 1024, 1024)), 0x10),
    );
    glyph_line("glyphs_8x16", ours, fill);
    let (ours, fill) = t.pair(
        || blit::expand_mono_many(&font, black_box(&text), &mut screen, &mo).unwrap(),
        || fill_screen.fill(black_box(Rect::new(0, 0, 1024, 1024)), 0x10),
    );
    glyph_line("glyphs_8x16_batched", ours, fill);

    // 4096 8x8 tiles of 32 bpp from a tile sheet onto a screen (a tile
    // map redraw), then 1024 32x32 sprites (rows of 128 bytes), one copy
    // call a tile, against copy_from_slice per row.
    let sheet = common::filled(256, 256, Format::Xrgb8888, 12);
    let mut tiled = common::filled(512, 512, Format::Xrgb8888, 13);
    let mut tiled_b = tiled.bytes().to_vec();
    let (sheet_b, ss, ts) = (sheet.bytes().to_vec(), sheet.stride(), tiled.stride());
    for (n, size) in [(4096u32, 8u32), (1024, 32)] {
        let (per_sheet, per_screen) = (256 / size, 512 / size);
        let tiles: Vec<(Rect, i32, i32)> = (0..n)
            .map(|i| {
                let t = (i * 97) % (per_sheet * per_sheet);
                (
                    Rect::new((t % per_sheet * size) as i32, (t / per_sheet * size) as i32, size, size),
                    (i % per_screen * size) as i32,
                    (i / per_screen % per_screen * size) as i32,
                )
            })
            .collect();
        let o = BlitOptions::new();
        let nb = size as usize * 4;
        let (ours, peer) = t.pair(
            || {
                for &(r, x, y) in black_box(&tiles) {
                    blit::copy(&sheet, r, &mut tiled, x, y, &o).unwrap();
                }
            },
            || {
                for &(r, x, y) in black_box(&tiles) {
                    for k in 0..size as usize {
                        let s0 = (r.y as usize + k) * ss + r.x as usize * 4;
                        let d0 = (y as usize + k) * ts + x as usize * 4;
                        tiled_b[d0..d0 + nb].copy_from_slice(&sheet_b[s0..s0 + nb]);
                    }
                }
            },
        );
        let name = format!("blit_copy_xrgb8888_tiles{size}");
        line(&name, size, size, ours, "memcpy", peer, n as f64 * (size * size) as f64);
    }
}

/// The write-model cases (issue 3), 1024x1024.
fn fragment_cases(t: &Timer) {
    use rasterops::fragment::{self, BlendState, ColorOp, DepthFormat, DepthState, DepthStencil, FragmentState, Span};
    // Composites at a large size and at 64² (where the per-row driver
    // cost shows).
    for (w, h) in [(1024u32, 1024u32), (64, 64)] {
        let px = (w * h) as f64;
        let r = Rect::from_size(w, h);
        // A premultiplied source with per-pixel alpha.
        let mut src_pm = tiny_skia::Pixmap::new(w, h).unwrap();
        let mut x = 0x1234_5678u32;
        for p in src_pm.pixels_mut() {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let a = (x >> 24) as u8;
            *p = tiny_skia::PremultipliedColorU8::from_rgba(
                (x as u8).min(a),
                ((x >> 8) as u8).min(a),
                ((x >> 16) as u8).min(a),
                a,
            )
            .unwrap();
        }
        let mut dst_ours = tiny_skia::Pixmap::new(w, h).unwrap();
        let mut dst_peer = tiny_skia::Pixmap::new(w, h).unwrap();
        dst_ours.fill(tiny_skia::Color::from_rgba8(10, 20, 30, 255));
        dst_peer.fill(tiny_skia::Color::from_rgba8(10, 20, 30, 255));
        let over = FragmentState {
            color: ColorOp::Blend(BlendState::premultiplied_over()),
            ..Default::default()
        };
        let paint = tiny_skia::PixmapPaint::default(); // SourceOver
        let (ours, peer) = t.pair(
            || {
                let s = Surface::from_pixmap(&src_pm).unwrap();
                let mut d = Surface::from_pixmap_mut(&mut dst_ours).unwrap();
                fragment::composite(black_box(&s), r, &mut d, 0, 0, &over).unwrap()
            },
            || {
                dst_peer.draw_pixmap(
                    0,
                    0,
                    black_box(src_pm.as_ref()),
                    &paint,
                    tiny_skia::Transform::identity(),
                    None,
                )
            },
        );
        line(
            "blend_srcover_rgba8",
            w,
            h,
            ours,
            "tiny-skia:draw_pixmap_source_over",
            peer,
            px,
        );

        // A constant 50 % colour.
        let mut fill_paint = tiny_skia::Paint::default();
        fill_paint.set_color_rgba8(200, 100, 50, 128);
        fill_paint.anti_alias = false;
        let rect = tiny_skia::Rect::from_xywh(0.0, 0.0, w as f32, h as f32).unwrap();
        let premul = [100u8, 50, 25, 128];
        let (ours, peer) = t.pair(
            || {
                let mut d = Surface::from_pixmap_mut(&mut dst_ours).unwrap();
                fragment::fill_rect(&mut d, black_box(r), premul, &over).unwrap()
            },
            || dst_peer.fill_rect(black_box(rect), &fill_paint, tiny_skia::Transform::identity(), None),
        );
        line("fill_alpha50_rgba8", w, h, ours, "tiny-skia:fill_rect", peer, px);
    }
    let (w, h) = (1024u32, 1024u32);
    let px = (w * h) as f64;

    // Depth-tested spans, half the fragments passing.
    let mut color = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut ds = DepthStencil::new(w, h, DepthFormat::D32F, false).unwrap();
    ds.clear_depth(0.5);
    let colors = vec![[1u8, 2, 3, 4]; w as usize];
    let depths: Vec<f32> = (0..w)
        .map(|i| if (i * 2654435761u32) >> 31 == 0 { 0.25 } else { 0.75 })
        .collect();
    let less = FragmentState {
        depth: Some(DepthState {
            write: false,
            ..Default::default()
        }),
        ..Default::default()
    };
    let src_bytes = vec![7u8; (w * 4) as usize];
    let mut peer_dst = vec![0u8; (w * h * 4) as usize];
    // D32F, then GL's default depth format, against one memcpy per row.
    let mut ds24 = DepthStencil::new(w, h, DepthFormat::D24S8, false).unwrap();
    ds24.clear_depth(0.5);
    for (name, ds) in [("span_depth_less_d32f", &mut ds), ("span_depth_less_d24s8", &mut ds24)] {
        let (ours, peer) = t.pair(
            || {
                for y in 0..h as i32 {
                    let span = Span::new(0, y, &colors).with_depth(black_box(&depths));
                    fragment::draw_span(&mut color, Some(&mut *ds), &span, &less).unwrap();
                }
            },
            || {
                for row in peer_dst.chunks_exact_mut((w * 4) as usize) {
                    row.copy_from_slice(black_box(&src_bytes));
                }
            },
        );
        line(name, w, h, ours, "memcpy", peer, px);
    }

    // 4x MSAA resolve against a plain 2x2 box downsample of the same bytes.
    let mut ms = fragment::Multisample::new(w, h, 4, Format::Rgba8888).unwrap();
    let colors: Vec<[u8; 4]> = (0..w).map(|i| (i.wrapping_mul(2654435761)).to_le_bytes()).collect();
    let cov: Vec<u16> = (0..w).map(|i| (i % 16) as u16).collect();
    for y in 0..h as i32 {
        let mut span = Span::new(0, y, &colors);
        span.coverage = Some(&cov);
        ms.draw_span(None, &span, &FragmentState::default()).unwrap();
    }
    let mut resolved = Surface::new(w, h, Format::Rgba8888).unwrap();
    let big = ms.samples_surface().bytes().to_vec(); // 4096 x 1024 pixels = 2048 x 2048 as 2x2 blocks
    let mut small = vec![0u8; (w * h * 4) as usize];
    let (bw, _bh) = (2 * w as usize, 2 * h as usize);
    let (ours, peer) = t.pair(
        || ms.resolve(&mut resolved).unwrap(),
        || {
            let src = black_box(&big);
            for y in 0..h as usize {
                let (r0, r1) = (
                    &src[(2 * y) * bw * 4..(2 * y + 1) * bw * 4],
                    &src[(2 * y + 1) * bw * 4..(2 * y + 2) * bw * 4],
                );
                for x in 0..w as usize {
                    for c in 0..4 {
                        let t = r0[8 * x + c] as u16
                            + r0[8 * x + 4 + c] as u16
                            + r1[8 * x + c] as u16
                            + r1[8 * x + 4 + c] as u16;
                        small[(y * w as usize + x) * 4 + c] = ((t + 2) >> 2) as u8;
                    }
                }
            }
        },
    );
    line("msaa4_resolve_rgba8", w, h, ours, "box_downsample", peer, px);
}

/// The 3D layer's cases (issue 4), 1024x1024, the floor scene.
/// The chart's tunnel (a mesh of small triangles, strong minification):
/// exact trilinear, and the automatic mode at two budgets against it.
fn tunnel_lines(t: &Timer) {
    use rasterops::fragment::FragmentState;
    use rasterops::raster::shaders::Textured;
    use rasterops::raster::{draw_triangles_with, RasterState};
    use rasterops::texture::Sampler;
    let scene = scenes::scenes(0.0).into_iter().find(|s| s.name == "tunnel").unwrap();
    let (w, h) = (scenes::W, scenes::H);
    let tex = common::checker(256, 8);
    let (s, rs, fs) = (Sampler::default(), RasterState::new(w, h), FragmentState::default());
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let exact = |fb: &mut Surface<Vec<u8>>| {
        draw_triangles_with(fb, None, black_box(&scene.mesh), &rs, &fs, Textured::new(&tex, &s))
            .unwrap()
            .fragments
    };
    let px = exact(&mut fb) as f64;
    let mut fb_b = Surface::new(w, h, Format::Rgba8888).unwrap();
    let (quad, exact_t) = t.pair(
        || {
            let sh = Textured::new(&tex, &s).quad_lod();
            draw_triangles_with(&mut fb_b, None, black_box(&scene.mesh), &rs, &fs, sh).unwrap();
        },
        || {
            exact(&mut fb);
        },
    );
    line(
        "tri_tunnel_trilinear_quadlod",
        w,
        h,
        quad,
        "self:tri_tunnel_trilinear",
        exact_t,
        px,
    );
    for budget in [8u32, 32] {
        let (auto, exact_t) = t.pair(
            || {
                let sh = Textured::auto(&tex, &s, budget as f32);
                draw_triangles_with(&mut fb_b, None, black_box(&scene.mesh), &rs, &fs, sh).unwrap();
            },
            || {
                exact(&mut fb);
            },
        );
        line(
            &format!("tri_tunnel_trilinear_auto{budget}"),
            w,
            h,
            auto,
            "self:tri_tunnel_trilinear",
            exact_t,
            px,
        );
    }
}

fn raster_cases(t: &Timer) {
    use rasterops::fragment::FragmentState;
    use rasterops::raster::{draw_triangles, draw_triangles_with, Interpolation, RasterState};
    use rasterops::texture::{Filter, Sampler};
    let (w, h) = (1024u32, 1024u32);
    let tex = common::checker(512, 32);
    let verts = common::floor_vertices(w, h);
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let fs = FragmentState::default();
    let mut covered = 0u64;
    let run = |fb: &mut Surface<Vec<u8>>, interp: Interpolation, s: &Sampler, count: &mut u64| {
        let mut rs = RasterState::new(w, h);
        rs.interpolation = interp;
        // The built-in textured shader, a span at a time: derivatives only
        // when the sampler needs a LOD, fixed-point filtering to RGBA8.
        let st = draw_triangles_with(
            fb,
            None,
            black_box(&verts),
            &rs,
            &fs,
            rasterops::raster::shaders::Textured::new(&tex, s),
        )
        .unwrap();
        *count = st.fragments;
    };
    let tri = Sampler::default();
    run(&mut fb, Interpolation::Perspective, &tri, &mut covered);
    let px = covered as f64;
    // The peer: tiny-skia filling the same screen polygon with a bilinear
    // pattern (affine: tiny-skia has no perspective).
    let mut pm = tiny_skia::Pixmap::new(w, h).unwrap();
    let tex_pm = {
        let l = &tex.levels()[0];
        let mut p = tiny_skia::Pixmap::new(l.width, l.height).unwrap();
        for (d, s) in p.pixels_mut().iter_mut().zip(&l.texels) {
            *d = tiny_skia::PremultipliedColorU8::from_rgba(s[0], s[1], s[2], 255).unwrap();
        }
        p
    };
    // The floor's screen outline: clip the floor quad at the near plane by
    // drawing it once and taking the covered rows' extent.
    let mut pb = tiny_skia::PathBuilder::new();
    pb.move_to(0.0, h as f32 / 2.0);
    pb.line_to(w as f32, h as f32 / 2.0);
    pb.line_to(w as f32, h as f32);
    pb.line_to(0.0, h as f32);
    pb.close();
    let path = pb.finish().unwrap();
    let paint = tiny_skia::Paint {
        shader: tiny_skia::Pattern::new(
            tex_pm.as_ref(),
            tiny_skia::SpreadMode::Repeat,
            tiny_skia::FilterQuality::Bilinear,
            1.0,
            tiny_skia::Transform::from_scale(0.5, 0.25),
        ),
        ..Default::default()
    };
    let (ours, peer) = t.pair(
        || run(&mut fb, Interpolation::Perspective, &tri, &mut covered),
        || {
            pm.fill_path(
                black_box(&path),
                &paint,
                tiny_skia::FillRule::Winding,
                tiny_skia::Transform::identity(),
                None,
            )
        },
    );
    // tiny-skia fills the whole lower half (w·h/2 pixels); normalise both
    // per covered pixel of their own.
    let peer_px = (w * h / 2) as f64;
    println!(
        "{{\"case\":\"tri_floor_trilinear\",\"w\":{w},\"h\":{h},\"covered_px\":{covered},\"ours_ns_per_px\":{:.3},\"peer\":\"tiny-skia:fill_path_pattern_bilinear\",\"peer_ns_per_px\":{:.3},\"ratio\":{:.3}}}",
        ours / px,
        peer / peer_px,
        (peer / peer_px) / (ours / px)
    );
    let nearest = Sampler::with_filter(Filter::Nearest);
    let mut fb_b = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut covered_b = 0u64;
    let (cheap, exact) = t.pair(
        || run(&mut fb, Interpolation::Affine, &nearest, &mut covered),
        || run(&mut fb_b, Interpolation::Perspective, &tri, &mut covered_b),
    );
    line(
        "tri_floor_nearest_affine",
        w,
        h,
        cheap * (w * h) as f64 / px,
        "self:tri_floor_trilinear",
        exact * (w * h) as f64 / px,
        (w * h) as f64,
    );

    // Trilinear with 1/w exact every 16 pixels and affine (issue 31),
    // against perspective-correct trilinear in the same run.
    for (name, interp) in [
        ("tri_floor_trilinear_every16", Interpolation::PerspectiveEvery(16)),
        ("tri_floor_trilinear_affine", Interpolation::Affine),
    ] {
        let (cheap, exact) = t.pair(
            || run(&mut fb, interp, &tri, &mut covered),
            || run(&mut fb_b, Interpolation::Perspective, &tri, &mut covered_b),
        );
        line(
            name,
            w,
            h,
            cheap * (w * h) as f64 / px,
            "self:tri_floor_trilinear",
            exact * (w * h) as f64 / px,
            (w * h) as f64,
        );
    }

    // Per-quad LOD on the span path (issue 31), against the exact LOD.
    let rs_q = RasterState::new(w, h);
    let (quad, exact) = t.pair(
        || {
            let sh = rasterops::raster::shaders::Textured::new(&tex, &tri).quad_lod();
            draw_triangles_with(&mut fb, None, black_box(&verts), &rs_q, &fs, sh).unwrap();
        },
        || run(&mut fb_b, Interpolation::Perspective, &tri, &mut covered_b),
    );
    line(
        "tri_floor_trilinear_quadlod",
        w,
        h,
        quad * (w * h) as f64 / px,
        "self:tri_floor_trilinear",
        exact * (w * h) as f64 / px,
        (w * h) as f64,
    );

    // Anisotropic filtering, its probes through the fixed-point sampler
    // (issue 31), against trilinear; with the mean probes a pixel, counted
    // by EXT_texture_filter_anisotropic's rule from each fragment's
    // derivatives.
    for (name, max) in [
        ("tri_floor_trilinear_aniso2", 2.0f32),
        ("tri_floor_trilinear_aniso16", 16.0),
    ] {
        let s = Sampler {
            max_anisotropy: max,
            ..tri
        };
        let (aniso, exact) = t.pair(
            || run(&mut fb, Interpolation::Perspective, &s, &mut covered),
            || run(&mut fb_b, Interpolation::Perspective, &tri, &mut covered_b),
        );
        line(
            name,
            w,
            h,
            aniso * (w * h) as f64 / px,
            "self:tri_floor_trilinear",
            exact * (w * h) as f64 / px,
            (w * h) as f64,
        );
        let size = tex.size().0 as f32;
        let (mut probes, mut frags) = (0u64, 0u64);
        draw_triangles(&mut fb, None, &verts, &RasterState::new(w, h), &fs, |f| {
            let (dx, dy) = f.derivatives();
            let lx = size * (dx[0] * dx[0] + dx[1] * dx[1]).sqrt();
            let ly = size * (dy[0] * dy[0] + dy[1] * dy[1]).sqrt();
            let (major, minor) = (lx.max(ly), lx.min(ly));
            let n = if minor > 0.0 {
                (major / minor).clamp(1.0, max)
            } else {
                max
            };
            probes += (n + 0.999) as u64;
            frags += 1;
            Some([0; 4])
        })
        .unwrap();
        println!(
            "{{\"case\":\"{name}_probes\",\"mean_probes_per_px\":{:.2}}}",
            probes as f64 / frags as f64
        );
    }

    // The automatic mode (issue 5): within 32/255 of exact trilinear at
    // every pixel, against exact trilinear in the same run.
    let mut fb_c = Surface::new(w, h, Format::Rgba8888).unwrap();
    let rs = RasterState::new(w, h);
    for budget in [8u32, 32] {
        let (auto, exact) = t.pair(
            || {
                let sh = rasterops::raster::shaders::Textured::auto(&tex, &tri, budget as f32);
                draw_triangles_with(&mut fb_c, None, black_box(&verts), &rs, &fs, sh).unwrap();
            },
            || run(&mut fb_b, Interpolation::Perspective, &tri, &mut covered_b),
        );
        line(
            &format!("tri_floor_trilinear_auto{budget}"),
            w,
            h,
            auto * (w * h) as f64 / px,
            "self:tri_floor_trilinear",
            exact * (w * h) as f64 / px,
            (w * h) as f64,
        );
    }
    tunnel_lines(t);

    floor_states(t, &tex, &verts);

    // 10 000 small flat triangles of about 20 pixels.
    let small = common::small_triangles(w, h, 10_000);
    let rs = RasterState::new(w, h);
    let mut frags = 0;
    let mut fb2 = Surface::new(w, h, Format::Rgba8888).unwrap();
    let (ours, fill) = t.pair(
        || {
            frags = draw_triangles(&mut fb2, None, black_box(&small), &rs, &fs, |_| {
                Some([200, 100, 50, 255])
            })
            .unwrap()
            .fragments;
        },
        || fb.fill(black_box(Rect::new(0, 0, w, h)), 0x10),
    );
    println!(
        "{{\"case\":\"tri_small_triangles\",\"count\":10000,\"px_per_tri\":{:.1},\"triangles_per_s\":{:.0},\"ours_ns_per_px\":{:.3},\"peer\":\"self:fill_xrgb8888\",\"peer_ns_per_px\":{:.4},\"ratio\":{:.4}}}",
        frags as f64 / 10_000.0,
        10_000.0 / (ours * 1e-9),
        ours / frags as f64,
        fill / (w * h) as f64,
        (fill / (w * h) as f64) / (ours / frags as f64)
    );
    // The same triangles through an index list, against the list: an
    // indexed draw should cost what its triangles cost.
    let indices: Vec<u32> = (0..small.len() as u32).collect();
    let mut fb3 = Surface::new(w, h, Format::Rgba8888).unwrap();
    let (indexed, listed) = t.pair(
        || {
            rasterops::raster::draw_indexed(&mut fb2, None, black_box(&small), &indices, &rs, &fs, |_| {
                Some([200, 100, 50, 255])
            })
            .unwrap();
        },
        || {
            draw_triangles(&mut fb3, None, black_box(&small), &rs, &fs, |_| {
                Some([200, 100, 50, 255])
            })
            .unwrap();
        },
    );
    println!(
        "{{\"case\":\"tri_small_triangles_indexed\",\"count\":10000,\"triangles_per_s\":{:.0},\"peer\":\"self:tri_small_triangles\",\"ratio\":{:.4}}}",
        10_000.0 / (indexed * 1e-9),
        listed / indexed
    );
}

/// The floor scene in the fragment states of issue 10, each against the
/// plain state (RGBA8, no depth) in the same run; every frame clears
/// colour (and depth and stencil, when there is a plane) first.
fn floor_states(t: &Timer, tex: &rasterops::texture::Texture, verts: &[rasterops::raster::Vertex<2>]) {
    use rasterops::fragment::{
        clear_color, BlendState, ColorOp, CompareFunc, DepthFormat, DepthState, DepthStencil, Fog, FogMode,
        FragmentState, Multisample, StencilFace, StencilOp, StencilState,
    };
    use rasterops::raster::{draw_triangles_ms_with, draw_triangles_with, shaders::Textured, RasterState};
    use rasterops::texture::Sampler;
    let (w, h) = (1024u32, 1024u32);
    let rs = RasterState::new(w, h);
    let tri = Sampler::default();
    let less = Some(DepthState {
        func: CompareFunc::Less,
        ..Default::default()
    });
    let over = ColorOp::Blend(BlendState::straight_over());
    let stencil = Some(StencilState::both(StencilFace {
        func: CompareFunc::Equal,
        reference: 0,
        pass: StencilOp::Incr,
        ..Default::default()
    }));
    let fog = Some(Fog {
        mode: FogMode::Linear { start: 0.9, end: 1.0 },
        color: [128, 128, 140, 255],
        ..Default::default()
    });
    let plain = FragmentState::default();
    let cases: Vec<(&str, Format, Option<DepthFormat>, FragmentState)> = vec![
        (
            "rgba8_d24s8",
            Format::Rgba8888,
            Some(DepthFormat::D24S8),
            FragmentState { depth: less, ..plain },
        ),
        (
            "rgba8_d16",
            Format::Rgba8888,
            Some(DepthFormat::D16),
            FragmentState { depth: less, ..plain },
        ),
        (
            "rgba8_d32f",
            Format::Rgba8888,
            Some(DepthFormat::D32F),
            FragmentState { depth: less, ..plain },
        ),
        ("xrgb8888", Format::Xrgb8888, None, plain),
        (
            "xrgb8888_d24s8",
            Format::Xrgb8888,
            Some(DepthFormat::D24S8),
            FragmentState { depth: less, ..plain },
        ),
        ("rgb565", Format::Rgb565Le, None, plain),
        (
            "bgra8888_d24s8",
            Format::Bgra8888,
            Some(DepthFormat::D24S8),
            FragmentState { depth: less, ..plain },
        ),
        (
            "srcover",
            Format::Rgba8888,
            None,
            FragmentState { color: over, ..plain },
        ),
        (
            "srcover_d24s8",
            Format::Rgba8888,
            Some(DepthFormat::D24S8),
            FragmentState {
                color: over,
                depth: less,
                ..plain
            },
        ),
        (
            "stencil_equal_d24s8",
            Format::Rgba8888,
            Some(DepthFormat::D24S8),
            FragmentState {
                stencil,
                depth: less,
                ..plain
            },
        ),
        (
            "fog_linear_d24s8",
            Format::Rgba8888,
            Some(DepthFormat::D24S8),
            FragmentState {
                fog,
                depth: less,
                ..plain
            },
        ),
    ];
    let sky = [150u8, 190, 230, 255];
    let mut ref_fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut covered = 0u64;
    let mut reference = |covered: &mut u64| {
        clear_color(&mut ref_fb, None, sky, [true; 4]);
        let st = draw_triangles_with(
            &mut ref_fb,
            None,
            black_box(verts),
            &rs,
            &plain,
            Textured::new(tex, &tri),
        )
        .unwrap();
        *covered = st.fragments;
    };
    reference(&mut covered);
    let px = covered as f64;
    for (name, format, depth, state) in cases {
        if std::env::var("ONLY").is_ok_and(|o| o != name) {
            continue;
        }
        let mut fb = Surface::new(w, h, format).unwrap();
        let mut ds = depth.map(|d| DepthStencil::new(w, h, d, false).unwrap());
        let (ours, peer) = t.pair(
            || {
                clear_color(&mut fb, None, sky, [true; 4]);
                if let Some(ds) = &mut ds {
                    ds.clear_rect(None, Some(1.0), Some(0), 0xff);
                }
                draw_triangles_with(
                    &mut fb,
                    ds.as_mut(),
                    black_box(verts),
                    &rs,
                    &state,
                    Textured::new(tex, &tri),
                )
                .unwrap();
            },
            || reference(&mut covered),
        );
        line(
            &format!("tri_floor_state_{name}"),
            w,
            h,
            ours,
            "self:tri_floor_trilinear",
            peer,
            px,
        );
    }
    // 4x MSAA with D24S8 depth against the 4x MSAA plain draw.
    if std::env::var("ONLY").is_ok_and(|o| o != "msaa4_d24s8") {
        return;
    }
    let mut ms = Multisample::new(w, h, 4, Format::Rgba8888).unwrap();
    let mut ms_ref = Multisample::new(w, h, 4, Format::Rgba8888).unwrap();
    let mut ds = DepthStencil::multisampled(w, h, 4, DepthFormat::D24S8, false).unwrap();
    let depth_state = FragmentState { depth: less, ..plain };
    let (ours, peer) = t.pair(
        || {
            ms.clear(sky);
            ds.clear_rect(None, Some(1.0), Some(0), 0xff);
            draw_triangles_ms_with(
                &mut ms,
                Some(&mut ds),
                black_box(verts),
                &rs,
                &depth_state,
                Textured::new(tex, &tri),
            )
            .unwrap();
        },
        || {
            ms_ref.clear(sky);
            draw_triangles_ms_with(
                &mut ms_ref,
                None,
                black_box(verts),
                &rs,
                &plain,
                Textured::new(tex, &tri),
            )
            .unwrap();
        },
    );
    line(
        "tri_floor_state_msaa4_d24s8",
        w,
        h,
        ours,
        "self:tri_floor_msaa4",
        peer,
        px,
    );
}
