//! The compiled span program against the per-fragment reference
//! (`draw_span_reference`, the slow path that is always right): random
//! states × colour formats × depth/stencil formats × spans with random
//! coverage, depths and stored values, through both; every byte of the
//! colour plane and every stored depth and stencil value must agree.

use crate::case_inputs;
use crate::common;
use common::states::{self, pick};
use common::Rng;
use proptest::prelude::{prop_assert_eq, proptest};
use rasterops::fragment::*;
use rasterops::{Format, Rect, Rop, Surface};

const FORMATS: [Format; 11] = [
    Format::Rgba8888,
    Format::Rgba8888Premul,
    Format::Argb8888,
    Format::Xrgb8888,
    Format::Bgra8888,
    Format::Rgb888,
    Format::Rgb565Le,
    Format::Rgb565Be,
    Format::Xrgb1555Le,
    Format::Xrgb1555Be,
    Format::Index8,
];

/// A state biased towards the specialised loops (source-over, replace,
/// full colour mask, no fog), with every other state mixed in.
fn state(rng: &mut Rng) -> FragmentState {
    let mut s = states::fragment_state(rng, 48);
    s.alpha_to_coverage = false;
    match rng.next() % 6 {
        0 => s.color = ColorOp::Replace,
        1 => s.color = ColorOp::Blend(BlendState::premultiplied_over()),
        2 => s.color = ColorOp::Blend(BlendState::straight_over()),
        _ => {}
    }
    if rng.next() % 2 == 0 {
        s.color_mask = [true; 4];
    }
    if rng.next() % 2 == 0 {
        s.fog = None;
    }
    if rng.next() % 2 == 0 {
        s.scissor = None;
    }
    if rng.next() % 4 == 0 {
        s.color = ColorOp::Logic(Rop::ALL[(rng.next() % 16) as usize]);
    }
    s
}

/// A depth in [0, 1] mostly (so that tests pass and fail alike), any
/// float sometimes.
fn depth(rng: &mut Rng) -> f32 {
    match rng.next() % 8 {
        0 => states::float(rng),
        1 => 0.5,
        _ => (rng.next() % 1025) as f32 / 1024.0,
    }
}

/// Random stored depth and stencil for every pixel (all its samples), and
/// sometimes a flat stencil plane (the tests loop has a path for it).
fn random_plane(ds: &mut DepthStencil, rng: &mut Rng) {
    for y in 0..ds.height() {
        for x in 0..ds.width() {
            let z = depth(rng);
            ds.clear_rect(
                Some(Rect::new(x as i32, y as i32, 1, 1)),
                Some(z),
                Some(rng.next() as u8),
                0xff,
            );
        }
    }
    if rng.next() % 3 == 0 {
        ds.clear_stencil(rng.next() as u8);
    }
}

fn run_case(seed: u64) -> Result<(), String> {
    run_case_with(&mut Rng::new(seed))
}

fn run_case_with(rng: &mut Rng) -> Result<(), String> {
    let format = pick(rng, &FORMATS);
    let w = if rng.next() % 4 == 0 {
        300 + (rng.next() % 400) as u32
    } else {
        1 + (rng.next() % 40) as u32
    };
    let h = 1 + (rng.next() % 4) as u32;
    let mut a = Surface::new(w, h, format).unwrap();
    for b in a.bytes_mut() {
        *b = rng.next() as u8;
    }
    let mut b = a.clone();
    let mut ds_a = match rng.next() % 5 {
        0 => None,
        _ => Some(DepthStencil::new(w, h, states::depth_format(rng), rng.next() % 2 == 0).unwrap()),
    };
    if let Some(ds) = &mut ds_a {
        random_plane(ds, rng);
    }
    let mut ds_b = ds_a.clone();
    for _ in 0..1 + rng.next() % 5 {
        let st = state(rng);
        let n = if rng.next() % 4 == 0 {
            (rng.next() % (w as u64 + 40)) as usize
        } else {
            (rng.next() % 48) as usize
        };
        let colors: Vec<[u8; 4]> = rng.words(n).into_iter().map(|w| (w as u32).to_le_bytes()).collect();
        // Some spans carry fewer depths, fog distances or coverage words
        // than fragments: the missing ones read as the reference says.
        let short = |rng: &mut Rng| if rng.next() % 8 == 0 { n / 2 } else { n };
        let depths: Vec<f32> = (0..short(rng)).map(|_| depth(rng)).collect();
        let fogs: Vec<f32> = (0..short(rng)).map(|_| states::float(rng)).collect();
        let cov: Vec<u16> = (0..short(rng))
            .map(|_| if rng.next() % 4 == 0 { 0 } else { rng.next() as u16 | 1 })
            .collect();
        let x = (rng.next() % (w as u64 + 20)) as i32 - 10;
        let y = (rng.next() % (h as u64 + 2)) as i32 - 1;
        let mut span = Span::new(x, y, &colors);
        if rng.next() % 4 != 0 {
            span = span.with_depth(&depths);
        }
        span.coverage = (rng.next() % 3 == 0).then_some(&cov[..]);
        span.fog_coord = (rng.next() % 3 == 0).then_some(&fogs[..]);
        span.front_facing = rng.next() % 2 == 0;
        let ra = draw_span(&mut a, ds_a.as_mut(), &span, &st);
        let rb = draw_span_reference(&mut b, ds_b.as_mut(), &span, &st);
        if ra != rb {
            return Err(format!("results differ: {ra:?} vs {rb:?} for {st:?}"));
        }
        if a.bytes() != b.bytes() {
            return Err(format!(
                "colour differs in {format:?} {w}x{h}, plane {:?}, span x={x} y={y} n={n}, state {st:?}: {}",
                ds_a.as_ref().map(|d| (d.format(), d.has_stencil())),
                common::pixel_window(w, h, |x, y| a.pixel(x, y).unwrap(), |x, y| b.pixel(x, y).unwrap())
                    .unwrap_or_default()
            ));
        }
        if let (Some(da), Some(db)) = (&ds_a, &ds_b) {
            for yy in 0..h {
                for xx in 0..w {
                    let (za, zb) = (da.depth(xx, yy, 0), db.depth(xx, yy, 0));
                    let (sa, sb) = (da.stencil(xx, yy, 0), db.stencil(xx, yy, 0));
                    if za != zb || sa != sb {
                        return Err(format!(
                            "plane differs at ({xx},{yy}) in {:?}: depth {za:?} vs {zb:?}, stencil {sa:?} vs {sb:?}, state {st:?}",
                            da.format()
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The same over multisampled targets: every sample count, coverage
/// masks, alpha to coverage, per-sample depth from the slope.
fn run_ms_case(seed: u64) -> Result<(), String> {
    run_ms_case_with(&mut Rng::new(seed))
}

fn run_ms_case_with(rng: &mut Rng) -> Result<(), String> {
    let format = pick(rng, &FORMATS[..10]);
    let samples = pick(rng, &[1, 2, 4, 8, 16]);
    let (w, h) = (1 + (rng.next() % 70) as u32, 1 + (rng.next() % 3) as u32);
    let mut a = Multisample::new(w, h, samples, format).unwrap();
    a.clear((rng.next() as u32).to_le_bytes());
    let mut b = a.clone();
    let mut ds_a = (rng.next() % 4 != 0)
        .then(|| DepthStencil::multisampled(w, h, samples, states::depth_format(rng), rng.next() % 2 == 0).unwrap());
    if let Some(ds) = &mut ds_a {
        random_plane(ds, rng);
    }
    let mut ds_b = ds_a.clone();
    for _ in 0..1 + rng.next() % 4 {
        let mut st = state(rng);
        st.alpha_to_coverage = rng.next() % 3 == 0;
        let n = (rng.next() % (w as u64 + 10)) as usize;
        let colors: Vec<[u8; 4]> = rng.words(n).into_iter().map(|w| (w as u32).to_le_bytes()).collect();
        let depths: Vec<f32> = (0..n).map(|_| depth(rng)).collect();
        let cov: Vec<u16> = (0..n)
            .map(|_| {
                if rng.next() % 3 == 0 {
                    u16::MAX
                } else {
                    rng.next() as u16
                }
            })
            .collect();
        let mut span = Span::new(
            (rng.next() % (w as u64 + 10)) as i32 - 5,
            (rng.next() % (h as u64 + 1)) as i32,
            &colors,
        )
        .with_depth(&depths);
        span.coverage = (rng.next() % 4 != 0).then_some(&cov[..]);
        span.depth_slope = [
            (rng.next() % 200) as f32 / 1000.0 - 0.1,
            (rng.next() % 200) as f32 / 1000.0 - 0.1,
        ];
        span.front_facing = rng.next() % 2 == 0;
        let ra = a.draw_span(ds_a.as_mut(), &span, &st);
        let rb = b.draw_span_reference(ds_b.as_mut(), &span, &st);
        if ra != rb {
            return Err(format!("results differ: {ra:?} vs {rb:?}"));
        }
        if a.samples_surface().bytes() != b.samples_surface().bytes() {
            return Err(format!(
                "samples differ in {format:?} x{samples} {w}x{h}, plane {:?}, state {st:?}: {}",
                ds_a.as_ref().map(|d| (d.format(), d.has_stencil())),
                common::diff(a.samples_surface().bytes(), b.samples_surface().bytes())
            ));
        }
        if let (Some(da), Some(db)) = (&ds_a, &ds_b) {
            for yy in 0..h {
                for xx in 0..w {
                    for s in 0..samples {
                        if da.depth(xx, yy, s) != db.depth(xx, yy, s) || da.stencil(xx, yy, s) != db.stencil(xx, yy, s)
                        {
                            return Err(format!("plane differs at ({xx},{yy}) sample {s}, state {st:?}"));
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #[test]
    fn span_program_matches_the_per_fragment_reference((fields, seed) in case_inputs()) {
        prop_assert_eq!(run_case_with(&mut Rng::from_fields(&fields, seed)), Ok(()));
    }

    #[test]
    fn multisampled_span_program_matches_the_reference((fields, seed) in case_inputs()) {
        prop_assert_eq!(run_ms_case_with(&mut Rng::from_fields(&fields, seed)), Ok(()));
    }
}

#[test]
fn multisampled_span_program_matches_the_reference_on_fixed_seeds() {
    for seed in 0..1500 {
        if let Err(e) = run_ms_case(seed) {
            panic!("seed {seed}: {e}");
        }
    }
}

/// Many fixed seeds as well, so that the default case count still sweeps
/// every format × plane × colour-op combination.
#[test]
fn span_program_matches_the_reference_on_fixed_seeds() {
    for seed in 0..3000 {
        if let Err(e) = run_case(seed) {
            panic!("seed {seed}: {e}");
        }
    }
}

/// Source-over on byte-order RGBA through the vectorised loops against the
/// reference, for every source alpha and colour byte and a sweep of
/// destinations: straight and premultiplied.
#[test]
fn source_over_loops_exhaustively() {
    for blend in [BlendState::premultiplied_over(), BlendState::straight_over()] {
        let st = FragmentState {
            color: ColorOp::Blend(blend),
            ..Default::default()
        };
        for a in 0..=255u8 {
            let colors: Vec<[u8; 4]> = (0..=255u8).map(|c| [c, 255 - c, c / 2, a]).collect();
            let mut got = Surface::new(256, 4, Format::Rgba8888).unwrap();
            for (i, p) in got.bytes_mut().iter_mut().enumerate() {
                *p = (i as u32).wrapping_mul(2654435761).rotate_left(a as u32 % 32) as u8;
            }
            let mut want = got.clone();
            for y in 0..4 {
                let span = Span::new(0, y, &colors);
                draw_span(&mut got, None, &span, &st).unwrap();
                draw_span_reference(&mut want, None, &span, &st).unwrap();
            }
            assert_eq!(got.bytes(), want.bytes(), "alpha {a}, {blend:?}");
        }
    }
}

/// `fill_rect`'s solid source-over loop (a cache line per step, and the
/// byte loop for the rest) against one reference span per row: every
/// alpha, every destination byte value, rows of every length to past two
/// cache lines, clipped rectangles and a scissor, both RGBA formats; and a
/// state it does not serve (fog) still going through the span program.
#[test]
fn solid_fill_over_matches_the_reference() {
    let mut rng = Rng::new(0x50);
    for (i, a) in (0..=255u8).enumerate() {
        let format = [Format::Rgba8888, Format::Rgba8888Premul][i % 2];
        let rgba = [
            (rng.next() as u8).min(a),
            (rng.next() as u8).min(a),
            rng.next() as u8,
            a,
        ];
        let w = 1 + (rng.next() % 40) as u32;
        let mut got = Surface::new(w, 4, format).unwrap();
        for (k, p) in got.bytes_mut().iter_mut().enumerate() {
            *p = (k as u8).wrapping_mul(31).wrapping_add(a);
        }
        let mut want = got.clone();
        let mut st = FragmentState {
            color: ColorOp::Blend(BlendState::premultiplied_over()),
            ..Default::default()
        };
        if i % 5 == 0 {
            st.scissor = Some(Rect::new(1, 1, w / 2 + 1, 2));
        }
        if i % 7 == 0 {
            st.fog = Some(Fog {
                mode: FogMode::Linear { start: 0.0, end: 1.0 },
                color: [9, 8, 7, 255],
                color_f32: None,
            });
        }
        let rect = Rect::new((rng.next() % 3) as i32 - 1, -1, w + 1, 6);
        fill_rect(&mut got, rect, rgba, &st).unwrap();
        let r = rect.intersect(want.bounds()).unwrap();
        let colors = vec![rgba; r.w as usize];
        for y in r.y..r.bottom() as i32 {
            draw_span_reference(&mut want, None, &Span::new(r.x, y, &colors), &st).unwrap();
        }
        assert_eq!(got.bytes(), want.bytes(), "alpha {a}, width {w}, {format:?}, {st:?}");
    }
}

/// `draw_span` keeps the last compiled program per thread: a run of spans
/// in a few states that repeat (so the program is reused), over two
/// colour formats and under alternating instruction-set caps (each of
/// which must compile its own), gives what the reference gives. The
/// compiled run goes first, whole, so that no reference call in between
/// replaces the kept program.
#[test]
fn reused_programs_match_the_reference() {
    use rasterops::cpu::{self, Level};
    let mut rng = Rng::new(0x005e_ed0f_5a11);
    for round in 0..40 {
        let pool: Vec<FragmentState> = (0..3).map(|_| state(&mut rng)).collect();
        let (w, h) = (1 + (rng.next() % 70) as u32, 2);
        // Two different formats the compiled loops serve (Index8 takes the
        // per-fragment path, whatever the program).
        let first = (rng.next() % 10) as usize;
        let formats = [FORMATS[first], FORMATS[(first + 1 + (rng.next() % 9) as usize) % 10]];
        let mut a: Vec<Surface<Vec<u8>>> = formats.iter().map(|&f| Surface::new(w, h, f).unwrap()).collect();
        for s in &mut a {
            for b in s.bytes_mut() {
                *b = rng.next() as u8;
            }
        }
        let mut b = a.clone();
        let mut ds_a = DepthStencil::new(w, h, states::depth_format(&mut rng), rng.next() % 2 == 0).unwrap();
        random_plane(&mut ds_a, &mut rng);
        let mut ds_b = ds_a.clone();
        type Draw = (FragmentState, usize, Level, bool, i32, i32, Vec<[u8; 4]>, Vec<f32>);
        let draws: Vec<Draw> = (0..24)
            .map(|k| {
                let n = (rng.next() % (w as u64 + 4)) as usize;
                (
                    pool[(rng.next() % 3) as usize],
                    (rng.next() % 2) as usize,
                    [Level::Baseline, cpu::detected()][(rng.next() % 2) as usize],
                    k % 5 != 0,
                    (rng.next() % 4) as i32 - 2,
                    (rng.next() % 2) as i32,
                    rng.words(n).into_iter().map(|w| (w as u32).to_le_bytes()).collect(),
                    (0..n).map(|_| depth(&mut rng)).collect(),
                )
            })
            .collect();
        let ra: Vec<_> = draws
            .iter()
            .map(|(st, t, level, plane, x, y, colors, depths)| {
                let span = Span::new(*x, *y, colors).with_depth(depths);
                cpu::with_level(*level, || draw_span(&mut a[*t], plane.then_some(&mut ds_a), &span, st))
            })
            .collect();
        let rb: Vec<_> = draws
            .iter()
            .map(|(st, t, _, plane, x, y, colors, depths)| {
                let span = Span::new(*x, *y, colors).with_depth(depths);
                draw_span_reference(&mut b[*t], plane.then_some(&mut ds_b), &span, st)
            })
            .collect();
        assert_eq!(ra, rb, "round {round}");
        for t in 0..2 {
            assert!(
                a[t].bytes() == b[t].bytes(),
                "round {round}: colour of {:?}",
                formats[t]
            );
        }
        for (y, x) in (0..h).flat_map(|y| (0..w).map(move |x| (y, x))) {
            assert_eq!(
                (ds_a.depth(x, y, 0), ds_a.stencil(x, y, 0)),
                (ds_b.depth(x, y, 0), ds_b.stencil(x, y, 0)),
                "round {round}: plane at ({x},{y})"
            );
        }
    }
}
