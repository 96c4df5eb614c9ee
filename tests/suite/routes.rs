//! The plan's choice, pinned: each common job takes the route named here
//! at every instruction-set level this CPU has. A fast path switched off
//! or an overlap decision made wrong writes the same pixels (the lower
//! layers cope), so only the route can tell; `blit::with_general_path`
//! is the control that shows the test sees it.

use rasterops::cpu::{self, Level};
use rasterops::fragment::{draw_span, BlendState, ColorOp, FragmentState, Span};
use rasterops::route::trace;
use rasterops::{blit, BlitOptions, Format, MonoOptions, Rect, Rop, Surface};

/// Every level up to the CPU's.
fn levels() -> Vec<Level> {
    Level::ALL.into_iter().filter(|&l| l <= cpu::detected()).collect()
}

/// The routes `f` takes at `level`.
fn routes_at(level: Level, f: impl FnOnce()) -> Vec<&'static str> {
    cpu::with_level(level, || trace(f).1)
}

fn filled(w: u32, h: u32, f: Format) -> Surface<Vec<u8>> {
    let mut s = Surface::new(w, h, f).unwrap();
    for (i, b) in s.bytes_mut().iter_mut().enumerate() {
        *b = (i as u32).wrapping_mul(2_654_435_761).rotate_left(7) as u8;
    }
    s
}

#[track_caller]
fn assert_route(got: &[&str], want: &[&str], what: &str) {
    assert_eq!(got, want, "{what}");
}

#[test]
fn a_copy_between_two_surfaces_is_one_block() {
    for level in levels() {
        let src = filled(64, 64, Format::Xrgb8888);
        let mut dst = Surface::new(64, 64, Format::Xrgb8888).unwrap();
        let r = routes_at(level, || {
            blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new()).unwrap();
        });
        assert_route(
            &r,
            &["blit:plain_copy", "rows:one_block"],
            &format!("64² copy at {level:?}"),
        );
        assert_eq!(dst.bytes(), src.bytes());
    }
}

#[test]
fn sprites_take_the_short_and_medium_rows() {
    for level in levels() {
        let src = filled(256, 64, Format::Xrgb8888);
        let mut dst = Surface::new(256, 64, Format::Xrgb8888).unwrap();
        let o = BlitOptions::new();
        let r = routes_at(level, || {
            blit::copy(&src, Rect::new(3, 5, 16, 16), &mut dst, 7, 9, &o).unwrap()
        });
        assert_route(
            &r,
            &["blit:plain_copy", "rows:short"],
            &format!("16x16 sprite at {level:?}"),
        );
        let r = routes_at(level, || {
            blit::copy(&src, Rect::new(3, 5, 50, 16), &mut dst, 7, 9, &o).unwrap()
        });
        let medium = if level >= Level::Avx2 {
            "rows:medium_avx2"
        } else {
            "rows:each_row"
        };
        assert_route(&r, &["blit:plain_copy", medium], &format!("50-pixel rows at {level:?}"));
    }
}

#[test]
fn scrolls_are_one_move_or_gapped_moves() {
    for level in levels() {
        let mut s = filled(64, 64, Format::Xrgb8888);
        let o = BlitOptions::new();
        let r = routes_at(level, || s.copy_within(Rect::new(0, 1, 64, 63), 0, 0, &o).unwrap());
        assert_route(
            &r,
            &["blit:plain_copy", "rows:one_block"],
            &format!("scroll by a row at {level:?}"),
        );
        let r = routes_at(level, || s.copy_within(Rect::new(0, 0, 63, 64), 1, 0, &o).unwrap());
        assert_route(
            &r,
            &["blit:plain_copy", "rows:gapped_moves"],
            &format!("scroll by a pixel at {level:?}"),
        );
    }
}

#[test]
fn fills_modes_and_conversions_take_their_rows() {
    for level in levels() {
        let mut s = filled(64, 64, Format::Xrgb8888);
        let r = routes_at(level, || s.fill(Rect::new(1, 1, 40, 40), 0x00ff_0000));
        assert_route(&r, &["blit:plain_fill"], &format!("fill at {level:?}"));
        let src = filled(64, 64, Format::Xrgb8888);
        let xor = BlitOptions::new().rop(Rop::XOR);
        let r = routes_at(level, || blit::copy(&src, src.bounds(), &mut s, 0, 0, &xor).unwrap());
        assert_route(
            &r,
            &["blit:same_format", "rows:one_block"],
            &format!("XOR copy at {level:?}"),
        );
        let mut bgra = Surface::new(64, 64, Format::Bgra8888).unwrap();
        let r = routes_at(level, || {
            blit::copy(&src, src.bounds(), &mut bgra, 0, 0, &BlitOptions::new()).unwrap()
        });
        assert_route(&r, &["blit:permute"], &format!("XRGB to BGRA at {level:?}"));
    }
}

#[test]
fn packed_rows_take_their_kernels() {
    for level in levels() {
        let src = filled(1024, 8, Format::Index1Msb);
        let mut dst = Surface::new(1024, 8, Format::Index1Msb).unwrap();
        let o = BlitOptions::new();
        let r = routes_at(level, || {
            blit::copy(&src, Rect::new(3, 0, 60, 8), &mut dst, 5, 0, &o).unwrap()
        });
        assert_route(
            &r,
            &["blit:packed", "packed:narrow"],
            &format!("narrow packed at {level:?}"),
        );
        let r = routes_at(level, || {
            blit::copy(&src, Rect::new(3, 0, 900, 8), &mut dst, 5, 0, &o).unwrap()
        });
        let wide = if level >= Level::Avx2 {
            "packed:masked"
        } else {
            "packed:shifter"
        };
        assert_route(&r, &["blit:packed", wide], &format!("wide packed at {level:?}"));
    }
}

#[test]
fn glyphs_and_bitmaps_take_the_line_and_the_direct_loop() {
    for level in levels() {
        let glyphs = Surface::from_bytes(vec![0x5au8; 16 * 16], 128, 16, 16, Format::Index1Msb).unwrap();
        let mut dst = Surface::new(640, 64, Format::Xrgb8888).unwrap();
        let o = MonoOptions::transparent(0x00ff_ffff);
        let batch: Vec<(Rect, i32, i32)> = (0..8).map(|i| (Rect::new(8 * i, 0, 8, 16), 8 * i + 3, 4)).collect();
        let r = routes_at(level, || blit::expand_mono_many(&glyphs, &batch, &mut dst, &o).unwrap());
        assert_eq!(r, vec!["mono:line"; 8], "8 glyphs at {level:?}");
        let opaque = MonoOptions::opaque(0x00ff_ffff, 0);
        let r = routes_at(level, || {
            blit::expand_mono(&glyphs, glyphs.bounds(), &mut dst, 2, 30, &opaque).unwrap()
        });
        let twin = match level {
            Level::Baseline => "mono_direct:baseline",
            Level::Avx2 => "mono_direct:avx2",
            Level::Avx512 => "mono_direct:avx512",
        };
        assert!(r.contains(&twin), "a 128x16 bitmap at {level:?}: {r:?}");
    }
}

#[test]
fn source_over_takes_its_loop() {
    for level in levels() {
        let mut dst = filled(256, 2, Format::Rgba8888);
        let colors: Vec<[u8; 4]> = (0..256).map(|i| [i as u8, 3, 200, (i * 7) as u8]).collect();
        let st = FragmentState {
            color: ColorOp::Blend(BlendState::premultiplied_over()),
            ..Default::default()
        };
        let r = routes_at(level, || {
            draw_span(&mut dst, None, &Span::new(0, 1, &colors), &st).unwrap()
        });
        let want = if level >= Level::Avx2 {
            "program:src_over_rgba_avx2"
        } else {
            "program:src_over_rgba"
        };
        assert!(r.contains(&want), "source-over at {level:?}: {r:?}");
    }
}

/// The control: with the fast paths off, the same calls take the general
/// loop, and the tests above would fail.
#[test]
fn the_general_path_is_seen() {
    let src = filled(64, 64, Format::Xrgb8888);
    let mut dst = Surface::new(64, 64, Format::Xrgb8888).unwrap();
    let (_, r) = trace(|| {
        blit::with_general_path(|| blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new()).unwrap())
    });
    assert_eq!(r, ["blit:general"]);
    assert_eq!(dst.bytes(), src.bytes());
}
