//! The threaded lines (`--only threads`, and part of the full run): each
//! draw inside a rayon pool of two threads against the same draw inside a
//! pool of one, samples interleaved; `ratio` is the speed-up. The first
//! line is the machine's own ceiling: an ALU loop with no memory traffic,
//! two of them on two threads against both on one.

use std::hint::black_box;

use rasterops::fragment::{
    clear_color, BlendState, ColorOp, CompareFunc, DepthFormat, DepthState, DepthStencil, FragmentState, Multisample,
};
use rasterops::raster::shaders::Textured;
use rasterops::raster::{draw_triangles_ms_with, draw_triangles_with, FragmentIn, ParallelFragment, RasterState};
use rasterops::texture::Sampler;
use rasterops::{blit, with_split_from, BlitOptions, Format, MonoOptions, Rect, Surface};

use super::{common, line, scenes, Timer};

/// About a millisecond of multiplies and adds, no memory touched.
fn spin(seed: u64) -> u64 {
    let mut x = seed;
    for _ in 0..2_000_000 {
        x = black_box(
            x.wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407),
        );
    }
    x
}

pub fn cases(t: &Timer) {
    // From a thread outside every pool, as an application's main thread
    // calls: each side then enters its pool the same way (from inside the
    // perf run's one-thread pool, only the two-thread side would).
    std::thread::scope(|s| s.spawn(|| pooled(t)).join().unwrap());
}

fn pooled(t: &Timer) {
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    // `ours` on two threads, `peer` the same work on one.
    let pair = |mut f: Box<dyn FnMut() + Send + '_>| {
        let f = std::sync::Mutex::new(&mut f);
        t.pair(
            || two.install(|| (f.lock().unwrap())()),
            || one.install(|| (f.lock().unwrap())()),
        )
    };
    let (par, ser) = t.pair(
        || {
            two.install(|| black_box(rayon::join(|| spin(1), || spin(2))));
        },
        || {
            one.install(|| black_box((spin(1), spin(2))));
        },
    );
    let ceiling = ser / par;
    println!("{{\"case\":\"threads2_ceiling\",\"ours_ns\":{par:.0},\"peer\":\"self:one_thread\",\"peer_ns\":{ser:.0},\"ratio\":{ceiling:.3}}}");
    let threaded = |case: &str, w: u32, h: u32, (two_ns, one_ns): (f64, f64), px: f64| {
        line(case, w, h, two_ns, "self:one_thread", one_ns, px);
        println!(
            "{{\"case\":\"{case}_of_ceiling\",\"w\":{w},\"h\":{h},\"ratio\":{:.3}}}",
            one_ns / two_ns / ceiling
        );
    };

    let tex = common::checker(512, 32);
    let tri = Sampler::default();
    let plain = FragmentState::default();
    let sky = [150u8, 190, 230, 255];
    for (w, h) in [(1024u32, 1024u32), (3840, 2160)] {
        let verts = common::floor_vertices(w, h);
        let rs = RasterState::new(w, h);
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let px = draw_triangles_with(&mut fb, None, &verts, &rs, &plain, Textured::new(&tex, &tri))
            .unwrap()
            .fragments as f64;
        let times = pair(Box::new(|| {
            draw_triangles_with(&mut fb, None, black_box(&verts), &rs, &plain, Textured::new(&tex, &tri)).unwrap();
        }));
        threaded("tri_floor_trilinear_threads2", w, h, times, px);
    }

    let (w, h) = (1024u32, 1024u32);
    let verts = common::floor_vertices(w, h);
    let rs = RasterState::new(w, h);
    let less = Some(DepthState {
        func: CompareFunc::Less,
        ..Default::default()
    });
    let srcover = FragmentState {
        color: ColorOp::Blend(BlendState::straight_over()),
        depth: less,
        ..plain
    };
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    let mut ds = DepthStencil::new(w, h, DepthFormat::D24S8, false).unwrap();
    let px = draw_triangles_with(&mut fb, None, &verts, &rs, &plain, Textured::new(&tex, &tri))
        .unwrap()
        .fragments as f64;
    let times = pair(Box::new(|| {
        clear_color(&mut fb, None, sky, [true; 4]);
        ds.clear_rect(None, Some(1.0), Some(0), 0xff);
        draw_triangles_with(
            &mut fb,
            Some(&mut ds),
            black_box(&verts),
            &rs,
            &srcover,
            Textured::new(&tex, &tri),
        )
        .unwrap();
    }));
    threaded("tri_floor_state_srcover_d24s8_threads2", w, h, times, px);

    let mut ms = Multisample::new(w, h, 4, Format::Rgba8888).unwrap();
    let mut dsm = DepthStencil::multisampled(w, h, 4, DepthFormat::D24S8, false).unwrap();
    let depth = FragmentState { depth: less, ..plain };
    let times = pair(Box::new(|| {
        ms.clear(sky);
        dsm.clear_rect(None, Some(1.0), Some(0), 0xff);
        draw_triangles_ms_with(
            &mut ms,
            Some(&mut dsm),
            black_box(&verts),
            &rs,
            &depth,
            Textured::new(&tex, &tri),
        )
        .unwrap();
    }));
    threaded("tri_floor_state_msaa4_d24s8_threads2", w, h, times, px);

    let scene = scenes::scenes(0.0).into_iter().find(|s| s.name == "tunnel").unwrap();
    let (tw, th) = (scenes::W, scenes::H);
    let ttex = common::checker(256, 8);
    let trs = RasterState::new(tw, th);
    let mut tfb = Surface::new(tw, th, Format::Rgba8888).unwrap();
    let tpx = draw_triangles_with(&mut tfb, None, &scene.mesh, &trs, &plain, Textured::new(&ttex, &tri))
        .unwrap()
        .fragments as f64;
    let times = pair(Box::new(|| {
        let sh = Textured::auto(&ttex, &tri, 8.0);
        draw_triangles_with(&mut tfb, None, black_box(&scene.mesh), &trs, &plain, sh).unwrap();
    }));
    threaded("tri_tunnel_trilinear_auto8_threads2", tw, th, times, tpx);
    let times = pair(Box::new(|| {
        draw_triangles_with(
            &mut tfb,
            None,
            black_box(&scene.mesh),
            &trs,
            &plain,
            Textured::new(&ttex, &tri),
        )
        .unwrap();
    }));
    threaded("tri_tunnel_trilinear_threads2", tw, th, times, tpx);

    // 10 000 small flat triangles of about 20 pixels (perf's
    // tri_small_triangles), through a closure that may run on any thread.
    let small = common::small_triangles(w, h, 10_000);
    let flat = |_: &FragmentIn<'_, 0>| Some([200, 100, 50, 255]);
    let spx = draw_triangles_with(&mut fb, None, &small, &rs, &plain, ParallelFragment(flat))
        .unwrap()
        .fragments as f64;
    let times = pair(Box::new(|| {
        draw_triangles_with(&mut fb, None, black_box(&small), &rs, &plain, ParallelFragment(flat)).unwrap();
    }));
    threaded("tri_small_triangles_threads2", w, h, times, spx);

    // The same 64 triangles a draw (too little to share out): the cost
    // of a two-thread pool to work that stays on the caller's thread.
    let few = &small[..64 * 3];
    let fpx = draw_triangles_with(&mut fb, None, few, &rs, &plain, ParallelFragment(flat))
        .unwrap()
        .fragments as f64;
    // A batch of draws a sample, so that entering the pool (microseconds
    // on a virtual machine, and no part of the draw) is not what is timed.
    let times = pair(Box::new(|| {
        for _ in 0..SMALL_BATCH {
            draw_triangles_with(&mut fb, None, black_box(few), &rs, &plain, ParallelFragment(flat)).unwrap();
        }
    }));
    threaded("tri_small_triangles64_threads2", w, h, times, fpx * SMALL_BATCH as f64);

    two_d(&pair, &threaded);
}

/// Calls of small work a sample (see `tri_small_triangles64_threads2`):
/// about a millisecond of work, against some microseconds to enter a pool
/// from outside it (the one-thread side runs in the pool it is in).
const SMALL_BATCH: usize = 100;

type Pair<'a> = dyn Fn(Box<dyn FnMut() + Send + '_>) -> (f64, f64) + 'a;
type Threaded<'a> = dyn Fn(&str, u32, u32, (f64, f64), f64) + 'a;

/// The large 2D calls at 4K, the threshold they are shared out from, and
/// the small calls that stay on the caller's thread.
fn two_d(pair: &Pair<'_>, threaded: &Threaded<'_>) {
    let (w, h) = (3840u32, 2160u32);
    let px = f64::from(w * h);
    let r = Rect::from_size(w, h);
    // The memory bus's own ceiling at this size: a plain memset and memcpy
    // of 4K XRGB planes, row bands on two threads against one, no
    // library code. A 2D call cannot beat these ratios.
    {
        use rayon::prelude::*;
        let bytes = (w * h * 4) as usize;
        let row = (w * 4) as usize;
        let (src, mut dst) = (vec![7u8; bytes], vec![0u8; bytes]);
        let times = pair(Box::new(|| {
            dst.par_chunks_mut(row * 64).for_each(|c| c.fill(black_box(0x56)));
        }));
        threaded("threads2_memset_ceiling", w, h, times, px);
        let times = pair(Box::new(|| {
            dst.par_chunks_mut(row * 64)
                .zip(src.par_chunks(row * 64))
                .for_each(|(d, s)| d.copy_from_slice(black_box(s)));
        }));
        threaded("threads2_memcpy_ceiling", w, h, times, px);
    }
    let mut fb = common::filled(w, h, Format::Rgba8888, 1);
    let times = pair(Box::new(|| fb.fill(black_box(r), 0xff56_3412)));
    threaded("fill_rgba8_threads2", w, h, times, px);

    let src = common::filled(w, h, Format::Xrgb8888, 2);
    let mut dst = common::filled(w, h, Format::Xrgb8888, 3);
    let o = BlitOptions::new();
    let times = pair(Box::new(|| blit::copy(black_box(&src), r, &mut dst, 0, 0, &o).unwrap()));
    threaded("blit_copy_xrgb8888_threads2", w, h, times, px);

    // Per-pixel alpha over an opaque destination (perf's blend_srcover_rgba8).
    let over = FragmentState {
        color: ColorOp::Blend(BlendState::straight_over()),
        ..FragmentState::default()
    };
    let sprite = common::filled(w, h, Format::Rgba8888, 4);
    let mut fb = common::filled(w, h, Format::Rgba8888, 5);
    let times = pair(Box::new(|| {
        rasterops::fragment::composite(black_box(&sprite), r, &mut fb, 0, 0, &over).unwrap()
    }));
    threaded("blend_srcover_rgba8_threads2", w, h, times, px);

    let bits = common::filled(w, h, Format::Index1Msb, 6);
    let mut screen = common::filled(w, h, Format::Xrgb8888, 7);
    let mo = MonoOptions::opaque(0x00ff_ffff, 0x0000_0040);
    let times = pair(Box::new(|| {
        blit::expand_mono(black_box(&bits), r, &mut screen, 0, 0, &mo).unwrap()
    }));
    threaded("expand_mono_xrgb8888_threads2", w, h, times, px);

    // Where sharing out starts to pay: square calls of each size, shared
    // out whatever their size, two threads against one. The shipped
    // threshold (512 × 512) is the first size where every call gains.
    for size in [64u32, 128, 256, 384, 512, 768, 1024] {
        let r = Rect::from_size(size, size);
        let spx = f64::from(size * size);
        let mut fb = common::filled(size, size, Format::Rgba8888, 8);
        let times = pair(Box::new(|| with_split_from(0, || fb.fill(black_box(r), 0xff56_3412))));
        threaded("split_fill_rgba8", size, size, times, spx);
        let src = common::filled(size, size, Format::Xrgb8888, 9);
        let mut dst = common::filled(size, size, Format::Xrgb8888, 10);
        let times = pair(Box::new(|| {
            with_split_from(0, || blit::copy(black_box(&src), r, &mut dst, 0, 0, &o).unwrap())
        }));
        threaded("split_blit_copy_xrgb8888", size, size, times, spx);
        let sprite = common::filled(size, size, Format::Rgba8888, 11);
        let mut fb = common::filled(size, size, Format::Rgba8888, 12);
        let times = pair(Box::new(|| {
            with_split_from(0, || {
                rasterops::fragment::composite(black_box(&sprite), r, &mut fb, 0, 0, &over).unwrap()
            })
        }));
        threaded("split_blend_srcover_rgba8", size, size, times, spx);
    }

    // Small work as the shipped threshold leaves it: one 8×16 glyph a
    // call and 64² blits, in a pool of two against a pool of one.
    let font = common::filled(8 * 256, 16, Format::Index1Msb, 13);
    let mut screen = common::filled(1024, 1024, Format::Xrgb8888, 14);
    let text: Vec<(Rect, i32, i32)> = (0..10_000u32)
        .map(|i| {
            let c = (i * 37) % 256;
            (
                Rect::new(c as i32 * 8, 0, 8, 16),
                (i % 128 * 8) as i32,
                (i / 128 * 16 % 1024) as i32,
            )
        })
        .collect();
    let times = pair(Box::new(|| {
        for &(r, x, y) in black_box(&text) {
            blit::expand_mono(&font, r, &mut screen, x, y, &mo).unwrap();
        }
    }));
    threaded("glyphs_8x16_threads2", 8, 16, times, 10_000.0 * 128.0);
    let r = Rect::from_size(64, 64);
    let src = common::filled(64, 64, Format::Xrgb8888, 15);
    let mut dst = common::filled(64, 64, Format::Xrgb8888, 16);
    let times = pair(Box::new(|| {
        for _ in 0..SMALL_BATCH {
            for _ in 0..10 {
                blit::copy(black_box(&src), r, &mut dst, 0, 0, &o).unwrap();
            }
        }
    }));
    threaded(
        "blit_copy_xrgb8888_64_threads2",
        64,
        64,
        times,
        4096.0 * 10.0 * SMALL_BATCH as f64,
    );
    let times = pair(Box::new(|| {
        for _ in 0..SMALL_BATCH {
            for _ in 0..10 {
                dst.fill(black_box(r), 0x0012_3456);
            }
        }
    }));
    threaded(
        "fill_xrgb8888_64_threads2",
        64,
        64,
        times,
        4096.0 * 10.0 * SMALL_BATCH as f64,
    );
}

/// `--only scaling`: the speed-up a draw's schedule would give on more
/// threads than this machine has, written to `docs/SCALING.md`. Each draw
/// is profiled on one thread through the banded path
/// (`rasterops::raster::profile_draws`: its serial part, each set-up
/// chunk, the binning and each band); the model then hands the chunks and
/// the bands, in the library's order, to whichever of `p` threads is free
/// first (rayon's and the bands' own dynamic schedule) and adds the serial
/// parts. Hand-over costs (microseconds a phase) are not in the model; the
/// measured two-thread ratio beside it shows how far that matters here.
pub fn scaling(t: &Timer) {
    std::thread::scope(|s| s.spawn(|| scaling_here(t)).join().unwrap());
}

/// The finish time of `jobs` (in the given order) each taken by the first
/// of `p` threads to be free.
fn makespan(jobs: &[u64], p: usize) -> u64 {
    let mut free = vec![0u64; p];
    for &j in jobs {
        let first = (0..p).min_by_key(|&k| free[k]).unwrap();
        free[first] += j;
    }
    free.into_iter().max().unwrap_or(0)
}

fn modelled(prof: &rasterops::raster::DrawProfile, p: usize) -> u64 {
    prof.serial_ns
        + prof
            .batches
            .iter()
            .map(|b| makespan(&b.setup_ns, p) + b.bin_ns + makespan(&b.band_ns, p))
            .sum::<u64>()
}

fn scaling_here(t: &Timer) {
    use rasterops::raster::profile_draws;
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let tex = common::checker(512, 32);
    let ttex = common::checker(256, 8);
    let tri = Sampler::default();
    let plain = FragmentState::default();
    let tunnel = scenes::scenes(0.0).into_iter().find(|s| s.name == "tunnel").unwrap();
    let counts = [1usize, 2, 4, 8, 16, 64];
    let mut doc = String::from(
        "# Scaling past two threads, by model\n\n\
         Generated by `cargo run --release --example perf -- --only scaling` (do not edit by hand).\n\n\
         Each draw was profiled on one thread through the banded path: the part on the caller's thread\n\
         (triangles drawn before the bands take over, cutting the planes, summing up), each set-up chunk\n\
         of 256 triangles, the binning of each batch and each band (cut as for *p* threads: 32 rows, or\n\
         16 where that gives fewer than eight bands a thread). The model hands the chunks\n\
         and the bands, in the library's order (the bands costliest first), to whichever of *p* threads is\n\
         free first, as rayon and the bands' own queue do, and adds the serial parts: the speed-up is the\n\
         one-thread total over that critical path (the library also sets up the next batch while the bands draw\n\
         this one; the model does not overlap them, so it errs low). Hand-overs between threads (microseconds each phase on a\n\
         virtual machine) and memory bandwidth are not modelled; the two-thread ratio measured in the same\n\
         run stands beside the modelled one to show what they cost here. Each count's speed-up is over\n\
         its own profile's one-thread total; `banded / serial` is that total (bands of 32 rows) over\n\
         the plain one-thread draw's time, the work the split adds.\n\n\
         | draw | size | serial % | banded / serial | bands | measured 2 | 2 | 4 | 8 | 16 | 64 | efficiency at 16 |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, w, h) in [
        ("floor trilinear", 1024u32, 1024u32),
        ("floor trilinear", 3840, 2160),
        ("tunnel auto8", 1024, 1024),
        ("tunnel auto8", 3840, 2160),
    ] {
        let floor = name.starts_with("floor");
        let verts = if floor {
            common::floor_vertices(w, h)
        } else {
            tunnel.mesh.clone()
        };
        let rs = RasterState::new(w, h);
        let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
        let mut draw = |fb: &mut Surface<Vec<u8>>, rs: &RasterState| {
            if floor {
                draw_triangles_with(fb, None, black_box(&verts), rs, &plain, Textured::new(&tex, &tri)).unwrap();
            } else {
                let sh = Textured::auto(&ttex, &tri, 8.0);
                draw_triangles_with(fb, None, black_box(&verts), rs, &plain, sh).unwrap();
            }
        };
        let fb_cell = std::sync::Mutex::new(&mut fb);
        let draw_cell = std::sync::Mutex::new(&mut draw);
        let (two_ns, one_ns) = t.pair(
            || two.install(|| (draw_cell.lock().unwrap())(&mut fb_cell.lock().unwrap(), &rs)),
            || one.install(|| (draw_cell.lock().unwrap())(&mut fb_cell.lock().unwrap(), &rs)),
        );
        // The banded path on one thread, cut for `p` threads (the band
        // height depends on it): `p` workers, one after the other. The
        // profile of median total of seven.
        let profile_for = |p: usize| {
            let banded = RasterState {
                threads: p.max(2) as u32,
                ..rs
            };
            let mut profiles: Vec<_> = (0..7)
                .map(|_| {
                    one.install(|| profile_draws(|| (draw_cell.lock().unwrap())(&mut fb_cell.lock().unwrap(), &banded)))
                        .1
                })
                .collect();
            profiles.sort_by_key(|p| modelled(p, 1));
            profiles.swap_remove(profiles.len() / 2)
        };
        let base = profile_for(1);
        let total = modelled(&base, 1) as f64;
        let serial: u64 = base.serial_ns + base.batches.iter().map(|b| b.bin_ns).sum::<u64>();
        // Each count against its own profile's one-thread total (profiles
        // taken apart differ by the machine's noise, 5–15 %).
        let mut bands = Vec::new();
        let ups: Vec<f64> = counts
            .iter()
            .map(|&p| {
                let prof = profile_for(p);
                bands.push(prof.batches.iter().map(|b| b.band_ns.len()).sum::<usize>().to_string());
                modelled(&prof, 1) as f64 / modelled(&prof, p) as f64
            })
            .collect();
        bands.dedup();
        let bands = bands.join("–");
        println!(
            "{{\"case\":\"scaling {name}\",\"w\":{w},\"h\":{h},\"measured2\":{:.3},\"model\":{:?}}}",
            one_ns / two_ns,
            ups.iter().map(|u| (u * 100.0).round() / 100.0).collect::<Vec<_>>()
        );
        doc += &format!(
            "| {name} | {w}×{h} | {:.1} | {:.2} | {bands} | {:.2} | {} | {:.2} |\n",
            serial as f64 / total * 100.0,
            total / one_ns,
            one_ns / two_ns,
            ups[1..]
                .iter()
                .map(|u| format!("{u:.2}"))
                .collect::<Vec<_>>()
                .join(" | "),
            ups[4] / 16.0
        );
    }
    std::fs::write("docs/SCALING.md", doc).expect("docs/SCALING.md written");
    eprintln!("perf --only scaling: wrote docs/SCALING.md");
}
