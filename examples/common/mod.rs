//! A 3x5 bitmap font for the examples, drawn with mono colour expansion.
#![allow(dead_code)]

use rasterops::{blit, Format, MonoOptions, Rect, StorageMut, Surface};

/// A `w × h` surface of format `f` from `Surface::new`, its bytes a
/// xorshift stream from `seed` (the perf cases' inputs).
pub fn filled(w: u32, h: u32, f: Format, seed: u32) -> Surface<Vec<u8>> {
    let mut s = Surface::new(w, h, f).unwrap();
    let mut x = seed | 1;
    for b in s.bytes_mut() {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        *b = x as u8;
    }
    s
}

const CHARS: &str = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ -.:>";
// Five rows of three bits per glyph, top row first.
const GLYPHS: [[u8; 5]; 41] = [
    [7, 5, 5, 5, 7],
    [2, 6, 2, 2, 7],
    [7, 1, 7, 4, 7],
    [7, 1, 7, 1, 7],
    [5, 5, 7, 1, 1],
    [7, 4, 7, 1, 7],
    [7, 4, 7, 5, 7],
    [7, 1, 1, 1, 1],
    [7, 5, 7, 5, 7],
    [7, 5, 7, 1, 7],
    [2, 5, 7, 5, 5],
    [6, 5, 6, 5, 6],
    [3, 4, 4, 4, 3],
    [6, 5, 5, 5, 6],
    [7, 4, 6, 4, 7],
    [7, 4, 6, 4, 4],
    [3, 4, 5, 5, 3],
    [5, 5, 7, 5, 5],
    [7, 2, 2, 2, 7],
    [1, 1, 1, 5, 2],
    [5, 5, 6, 5, 5],
    [4, 4, 4, 4, 7],
    [5, 7, 7, 5, 5],
    [6, 5, 5, 5, 5],
    [2, 5, 5, 5, 2],
    [6, 5, 6, 4, 4],
    [2, 5, 5, 6, 3],
    [6, 5, 6, 5, 5],
    [3, 4, 2, 1, 6],
    [7, 2, 2, 2, 2],
    [5, 5, 5, 5, 7],
    [5, 5, 5, 5, 2],
    [5, 5, 7, 7, 5],
    [5, 5, 2, 5, 5],
    [5, 5, 2, 2, 2],
    [7, 1, 2, 4, 7],
    [0, 0, 0, 0, 0],
    [0, 0, 7, 0, 0],
    [0, 0, 0, 0, 2],
    [0, 2, 0, 2, 0],
    [4, 2, 1, 2, 4],
];

/// A strip of all glyphs, 1 bpp MSB-first, each cell `4*scale` wide and
/// `6*scale` high: the shape of a console font in video memory.
/// A 256-glyph 8x16 font strip (`8·256 × 16`, 1 bpp) from the 3x5 glyphs,
/// each scaled 2x3 into its cell; ASCII codes that have no glyph are blank.
pub fn font_8x16() -> Surface<Vec<u8>> {
    let mut strip = Surface::new(8 * 256, 16, Format::Index1Msb).unwrap();
    for code in 0..=255u8 {
        let c = (code as char).to_ascii_uppercase();
        let Some(g) = CHARS.find(c).filter(|_| code.is_ascii_graphic()) else {
            continue;
        };
        for (r, bits) in GLYPHS[g].iter().enumerate() {
            for k in 0..3 {
                if bits >> (2 - k) & 1 == 1 {
                    let (x, y) = (code as i32 * 8 + 1 + 2 * k, 1 + 3 * r as i32);
                    strip.fill(Rect::new(x, y, 2, 3), 1);
                }
            }
        }
    }
    strip
}

pub struct Font {
    pub strip: Surface<Vec<u8>>,
    pub scale: u32,
}

impl Font {
    pub fn new(scale: u32) -> Font {
        let (cw, ch) = (4 * scale, 6 * scale);
        let mut strip = Surface::new(cw * GLYPHS.len() as u32, ch, Format::Index1Msb).unwrap();
        for (g, rows) in GLYPHS.iter().enumerate() {
            for (r, bits) in rows.iter().enumerate() {
                for c in 0..3 {
                    if bits >> (2 - c) & 1 == 1 {
                        strip.fill(
                            Rect::new(
                                ((g as u32 * cw) + c * scale) as i32,
                                (r as u32 * scale) as i32,
                                scale,
                                scale,
                            ),
                            1,
                        );
                    }
                }
            }
        }
        Font { strip, scale }
    }

    pub fn cell(&self) -> (u32, u32) {
        (4 * self.scale, 6 * self.scale)
    }

    /// Draws `text` at `(x, y)` with `opts` (fg/bg/rop), one expansion per
    /// glyph, as a console driver does.
    pub fn draw<C: StorageMut>(&self, dst: &mut Surface<C>, x: i32, y: i32, text: &str, opts: &MonoOptions) {
        let (cw, ch) = self.cell();
        for (i, c) in text.chars().enumerate() {
            let g = CHARS.find(c.to_ascii_uppercase()).unwrap_or(36) as i32;
            let src = Rect::new(g * cw as i32, 0, cw, ch);
            blit::expand_mono(&self.strip, src, dst, x + i as i32 * cw as i32, y, opts).unwrap();
        }
    }
}

/// A triangle in pixel coordinates (any winding).
pub type Tri = [(f32, f32); 3];

/// Which of `positions` (offsets inside pixel `(x, y)`) lie inside `t`:
/// edge functions, the same sign for all three edges.
pub fn coverage(t: &Tri, x: u32, y: u32, positions: &[(f32, f32)], shift: (f32, f32)) -> u16 {
    let e = |a: (f32, f32), b: (f32, f32), p: (f32, f32)| (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
    let mut m = 0u16;
    for (s, &(sx, sy)) in positions.iter().enumerate() {
        let p = (x as f32 + sx + shift.0, y as f32 + sy + shift.1);
        let (w0, w1, w2) = (e(t[1], t[2], p), e(t[2], t[0], p), e(t[0], t[1], p));
        if (w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0) || (w0 <= 0.0 && w1 <= 0.0 && w2 <= 0.0) {
            m |= 1 << s;
        }
    }
    m
}

/// Draws `t` into a multisampled buffer with `state`, shifted by `shift`
/// pixels (the jitter of accumulation-buffer antialiasing).
pub fn draw_triangle(
    ms: &mut rasterops::fragment::Multisample,
    t: &Tri,
    rgba: [u8; 4],
    state: &rasterops::fragment::FragmentState,
    shift: (f32, f32),
) {
    let pos = rasterops::fragment::sample_positions(ms.samples()).unwrap();
    let (x0, x1) = (
        t.iter().map(|p| p.0).fold(f32::MAX, f32::min),
        t.iter().map(|p| p.0).fold(f32::MIN, f32::max),
    );
    let (y0, y1) = (
        t.iter().map(|p| p.1).fold(f32::MAX, f32::min),
        t.iter().map(|p| p.1).fold(f32::MIN, f32::max),
    );
    let (xa, xb) = ((x0 - 1.0).max(0.0) as u32, ((x1 + 1.0).max(0.0) as u32).min(ms.width()));
    for y in (y0 - 1.0).max(0.0) as u32..((y1 + 1.0).max(0.0) as u32).min(ms.height()) {
        let cov: Vec<u16> = (xa..xb).map(|x| coverage(t, x, y, pos, shift)).collect();
        let colors = vec![rgba; cov.len()];
        let mut span = rasterops::fragment::Span::new(xa as i32, y as i32, &colors);
        span.coverage = Some(&cov);
        ms.draw_span(None, &span, state).unwrap();
    }
}

/// A fan of thin triangles round a centre: the high-contrast edges that
/// show aliasing.
pub fn star(cx: f32, cy: f32, r: f32, spokes: usize, turn: f32) -> Vec<Tri> {
    (0..spokes)
        .map(|i| {
            let a = turn + i as f32 * std::f32::consts::TAU / spokes as f32;
            let b = a + 0.5 * std::f32::consts::TAU / spokes as f32;
            [
                (cx, cy),
                (cx + r * a.cos(), cy + r * a.sin()),
                (cx + r * b.cos(), cy + r * b.sin()),
            ]
        })
        .collect()
}

/// A checkerboard texture, `n × n` texels, squares of `sq` texels.
pub fn checker(n: u32, sq: u32) -> rasterops::texture::Texture {
    let t: Vec<[u8; 4]> = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            if (x / sq + y / sq).is_multiple_of(2) {
                [235, 235, 235, 255]
            } else {
                [40, 60, 120, 255]
            }
        })
        .collect();
    let mut tex = rasterops::texture::Texture::from_texels(n, n, t).unwrap();
    tex.generate_mipmaps(false);
    tex
}

/// The floor scene of the lecture: a textured plane receding to the
/// horizon, two triangles covering the lower half of a `w × h` target.
/// The varyings are the texture coordinates (16 repeats across).
pub fn floor_vertices(w: u32, h: u32) -> Vec<rasterops::raster::Vertex<2>> {
    use rasterops::raster::{Mat4, Vertex};
    let proj = Mat4::perspective(1.2, w as f32 / h as f32, 0.1, 200.0);
    let view = Mat4::look_at([0.0, 1.0, 0.0], [0.0, 1.0, -10.0], [0.0, 1.0, 0.0]);
    let mvp = proj.mul(&view);
    let (s, far) = (60.0f32, -120.0f32);
    let c = [(-s, 0.0, -0.12), (s, 0.0, -0.12), (s, 0.0, far), (-s, 0.0, far)];
    let uv = [(0.0, 0.0), (16.0, 0.0), (16.0, 16.0), (0.0, 16.0)];
    [0usize, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| Vertex::new(mvp.apply([c[i].0, c[i].1, c[i].2, 1.0]), [uv[i].0, uv[i].1]))
        .collect()
}

/// Draws the floor with a sampler and an interpolation mode.
pub fn draw_floor(
    w: u32,
    h: u32,
    tex: &rasterops::texture::Texture,
    sampler: &rasterops::texture::Sampler,
    interp: rasterops::raster::Interpolation,
) -> Surface<Vec<u8>> {
    use rasterops::raster::{draw_triangles, RasterState};
    let mut fb = Surface::new(w, h, Format::Rgba8888).unwrap();
    fb.fill(fb.bounds(), u32::from_le_bytes([150, 190, 230, 255]));
    let mut rs = RasterState::new(w, h);
    rs.interpolation = interp;
    let verts = floor_vertices(w, h);
    draw_triangles(
        &mut fb,
        None,
        &verts,
        &rs,
        &rasterops::fragment::FragmentState::default(),
        rasterops::raster::shaders::textured(tex, sampler),
    )
    .unwrap();
    fb
}

/// A UV sphere of radius `r` at the origin, as a triangle list; varyings:
/// world position (3), normal (3), texture coordinate (2), transformed by
/// `mvp` for the clip position.
pub fn sphere(r: f32, slices: u32, stacks: u32, mvp: &rasterops::raster::Mat4) -> Vec<rasterops::raster::Vertex<8>> {
    use rasterops::raster::Vertex;
    let pi = std::f32::consts::PI;
    let at = |i: u32, j: u32| {
        let (u, v) = (i as f32 / slices as f32, j as f32 / stacks as f32);
        let (phi, th) = (u * 2.0 * pi, v * pi);
        let n = [th.sin() * phi.cos(), th.cos(), -th.sin() * phi.sin()];
        let p = [n[0] * r, n[1] * r, n[2] * r];
        Vertex::new(
            mvp.apply([p[0], p[1], p[2], 1.0]),
            [p[0], p[1], p[2], n[0], n[1], n[2], u, v],
        )
    };
    let mut out = Vec::new();
    for j in 0..stacks {
        for i in 0..slices {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            out.extend_from_slice(&[a, d, c, a, c, b]);
        }
    }
    out
}

/// `count` small flat triangles of about 20 pixels each, 100 to a row on a
/// 10-pixel grid of a `w × h` target (perf's `tri_small_triangles`).
pub fn small_triangles(w: u32, h: u32, count: u32) -> Vec<rasterops::raster::Vertex<0>> {
    use rasterops::raster::Vertex;
    let to = |px: f32, py: f32| [px / w as f32 * 2.0 - 1.0, 1.0 - py / h as f32 * 2.0, 0.0, 1.0];
    (0..count)
        .flat_map(|i| {
            let (x, y) = ((i % 100) as f32 * 10.0 + 2.0, (i / 100) as f32 * 10.0 + 2.0);
            [to(x, y), to(x + 6.5, y), to(x, y + 6.5)].map(|p| Vertex::new(p, []))
        })
        .collect()
}
