//! An independent, naive per-pixel (per-bit) reference for every block
//! transfer, written from the published definitions, not from the library.
#![allow(dead_code)]

pub mod alias_case;
pub mod blend_ref;
pub mod cases;
pub mod fragment_case;
pub mod raster_case;
pub mod states;

use rasterops::Format;

/// The lecture's table of the 16 write modes, typed in row by row:
/// rows are (s,d) = 00, 01, 10, 11; columns are the mode codes 0..15.
pub const LECTURE_TABLE: [[u8; 16]; 4] = [
    [0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1],
    [0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 0, 1, 1, 1, 1],
    [0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1],
    [0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1],
];

/// Mode `code` on `bits` bits, one bit at a time from the table.
pub fn ref_rop2(code: u8, s: u32, d: u32, bits: u32) -> u32 {
    let mut r = 0;
    for b in 0..bits {
        let sb = (s >> b) & 1;
        let db = (d >> b) & 1;
        let row = (sb * 2 + db) as usize;
        r |= (LECTURE_TABLE[row][code as usize] as u32) << b;
    }
    r
}

/// Ternary code on `bits` bits: the result for (p,s,d) is bit 4p+2s+d.
pub fn ref_rop3(code: u8, p: u32, s: u32, d: u32, bits: u32) -> u32 {
    let mut r = 0;
    for b in 0..bits {
        let i = ((p >> b) & 1) * 4 + ((s >> b) & 1) * 2 + ((d >> b) & 1);
        r |= (((code >> i) & 1) as u32) << b;
    }
    r
}

pub fn bpp(f: Format) -> usize {
    match f {
        Format::Index1Msb | Format::Index1Lsb => 1,
        Format::Index2Msb | Format::Index2Lsb => 2,
        Format::Index4Msb | Format::Index4Lsb => 4,
        Format::Index8 => 8,
        Format::Rgb565Le | Format::Rgb565Be | Format::Xrgb1555Le | Format::Xrgb1555Be => 16,
        Format::Rgb888 => 24,
        _ => 32,
    }
}

pub fn lsb_first(f: Format) -> bool {
    matches!(f, Format::Index1Lsb | Format::Index2Lsb | Format::Index4Lsb)
}

/// Guard bytes the random cases put on each side of every buffer: the
/// surface lies between them, the reference never writes them, so a
/// whole-buffer comparison also catches a write out of bounds.
pub const GUARD: usize = 16;

/// A description of a surface's memory, independent of the library: the
/// surface's bytes start `guard` bytes into its buffer and are followed by
/// `guard` more.
#[derive(Clone, Copy, Debug)]
pub struct Geo {
    pub format: Format,
    pub w: u32,
    pub h: u32,
    pub stride: usize,
    pub bit_offset: usize,
    pub guard: usize,
}

impl Geo {
    pub fn row_bytes(&self) -> usize {
        (self.bit_offset + self.w as usize * bpp(self.format)).div_ceil(8)
    }
    /// The bytes the surface spans.
    pub fn span(&self) -> usize {
        (self.h as usize - 1) * self.stride + self.row_bytes()
    }
    /// The whole buffer: guards and span.
    pub fn len(&self) -> usize {
        self.span() + 2 * self.guard
    }
    /// The surface's bytes inside the buffer.
    pub fn inner<'a>(&self, mem: &'a [u8]) -> &'a [u8] {
        &mem[self.guard..self.guard + self.span()]
    }
    pub fn inner_mut<'a>(&self, mem: &'a mut [u8]) -> &'a mut [u8] {
        &mut mem[self.guard..self.guard + self.span()]
    }
}

/// Reads pixel (x, y) bit by bit.
pub fn ref_get(g: &Geo, mem: &[u8], x: u32, y: u32) -> u32 {
    let n = bpp(g.format);
    let base = g.guard + y as usize * g.stride;
    if n >= 8 {
        let at = base + x as usize * (n / 8);
        let b = &mem[at..at + n / 8];
        return match g.format {
            Format::Rgb565Be | Format::Xrgb1555Be => (b[0] as u32) << 8 | b[1] as u32,
            _ => b.iter().rev().fold(0u32, |acc, &v| acc << 8 | v as u32),
        };
    }
    let mut v = 0u32;
    for i in 0..n {
        // Bit i of the value, counted from the most significant when MSB-first.
        let k = g.bit_offset + x as usize * n + i;
        let byte = mem[base + k / 8];
        let bit = if lsb_first(g.format) {
            (byte >> (k % 8)) & 1
        } else {
            (byte >> (7 - k % 8)) & 1
        };
        if lsb_first(g.format) {
            v |= (bit as u32) << i;
        } else {
            v = v << 1 | bit as u32;
        }
    }
    v
}

/// Writes pixel (x, y) bit by bit.
pub fn ref_set(g: &Geo, mem: &mut [u8], x: u32, y: u32, v: u32) {
    let n = bpp(g.format);
    let base = g.guard + y as usize * g.stride;
    if n >= 8 {
        let at = base + x as usize * (n / 8);
        match g.format {
            Format::Rgb565Be | Format::Xrgb1555Be => {
                mem[at] = (v >> 8) as u8;
                mem[at + 1] = v as u8;
            }
            _ => {
                for i in 0..n / 8 {
                    mem[at + i] = (v >> (8 * i)) as u8;
                }
            }
        }
        return;
    }
    for i in 0..n {
        let k = g.bit_offset + x as usize * n + i;
        let bit = if lsb_first(g.format) {
            (v >> i) & 1
        } else {
            (v >> (n - 1 - i)) & 1
        };
        let sh = if lsb_first(g.format) { k % 8 } else { 7 - k % 8 };
        let byte = &mut mem[base + k / 8];
        *byte = (*byte & !(1 << sh)) | ((bit as u8) << sh);
    }
}

/// Widening by bit replication (the documented rule, as hardware and pixman
/// do it): the n-bit value repeated from the top of the byte.
fn to8(c: u32, max: u32) -> u32 {
    let n = (max + 1).trailing_zeros();
    let mut v = 0u32;
    let mut filled = 0;
    while filled < 8 {
        v = v * (1 << n) + c;
        filled += n;
    }
    v >> (filled - 8)
}

fn from8(c: u32, max: u32) -> u32 {
    ((c as f64) * max as f64 / 255.0).round() as u32
}

/// Straight ARGB of a raw value, from the format table in the docs.
pub fn ref_to_argb(f: Format, raw: u32, palette: &[u32]) -> u32 {
    let pack = |a: u32, r: u32, g: u32, b: u32| a << 24 | r << 16 | g << 8 | b;
    let byte = |v: u32, i: u32| (v >> (8 * i)) & 255;
    match f {
        Format::Rgb565Le | Format::Rgb565Be => {
            pack(255, to8(raw >> 11 & 31, 31), to8(raw >> 5 & 63, 63), to8(raw & 31, 31))
        }
        Format::Xrgb1555Le | Format::Xrgb1555Be => {
            pack(255, to8(raw >> 10 & 31, 31), to8(raw >> 5 & 31, 31), to8(raw & 31, 31))
        }
        // Memory B,G,R(,X|A): raw is the little-endian word.
        Format::Rgb888 | Format::Xrgb8888 => pack(255, byte(raw, 2), byte(raw, 1), byte(raw, 0)),
        Format::Argb8888 => raw,
        // Memory A,R,G,B.
        Format::Bgra8888 => pack(byte(raw, 0), byte(raw, 1), byte(raw, 2), byte(raw, 3)),
        // Memory R,G,B,A.
        Format::Rgba8888 => pack(byte(raw, 3), byte(raw, 0), byte(raw, 1), byte(raw, 2)),
        Format::Rgba8888Premul => {
            let a = byte(raw, 3);
            if a == 0 {
                return 0;
            }
            let un = |c: u32| ((c as f64) * 255.0 / a as f64).round().min(255.0) as u32;
            pack(a, un(byte(raw, 0)), un(byte(raw, 1)), un(byte(raw, 2)))
        }
        _ => palette.get(raw as usize).copied().unwrap_or(0xff00_0000),
    }
}

/// Raw value of a straight ARGB colour; padding bits set to one.
pub fn ref_from_argb(f: Format, argb: u32) -> u32 {
    let (a, r, g, b) = (argb >> 24, argb >> 16 & 255, argb >> 8 & 255, argb & 255);
    match f {
        Format::Rgb565Le | Format::Rgb565Be => from8(r, 31) << 11 | from8(g, 63) << 5 | from8(b, 31),
        Format::Xrgb1555Le | Format::Xrgb1555Be => 1 << 15 | from8(r, 31) << 10 | from8(g, 31) << 5 | from8(b, 31),
        Format::Rgb888 => r << 16 | g << 8 | b,
        Format::Xrgb8888 => 0xff << 24 | r << 16 | g << 8 | b,
        Format::Argb8888 => argb,
        Format::Bgra8888 => b << 24 | g << 16 | r << 8 | a,
        Format::Rgba8888 => a << 24 | b << 16 | g << 8 | r,
        Format::Rgba8888Premul => {
            let m = |c: u32| ((c * a) as f64 / 255.0).round() as u32;
            a << 24 | m(b) << 16 | m(g) << 8 | m(r)
        }
        _ => panic!("no direct colour for {f:?}"),
    }
}

pub fn color_bits(f: Format) -> u32 {
    match f {
        Format::Xrgb1555Le | Format::Xrgb1555Be => 0x7fff,
        Format::Xrgb8888 => 0x00ff_ffff,
        _ => all_bits(f),
    }
}

pub fn all_bits(f: Format) -> u32 {
    let n = bpp(f);
    if n == 32 {
        u32::MAX
    } else {
        (1 << n) - 1
    }
}

pub fn is_indexed(f: Format) -> bool {
    bpp(f) <= 8
}

/// Converts a source raw value to the destination format.
pub fn ref_convert(sf: Format, df: Format, raw: u32, palette: &[u32]) -> u32 {
    if sf == df {
        raw
    } else if is_indexed(sf) && is_indexed(df) {
        raw & all_bits(df)
    } else {
        ref_from_argb(df, ref_to_argb(sf, raw, palette))
    }
}

/// What a reference blit writes, pixel by pixel.
#[derive(Clone, Copy, Debug)]
pub enum RefKey {
    None,
    Source(u32),
    Result(u32),
}

/// Combines one destination pixel: rop3 over (p, s, d), key, plane mask.
pub fn ref_pixel(df: Format, rop3: u8, p: u32, s: u32, d: u32, mask: u32) -> u32 {
    let n = bpp(df) as u32;
    let f = ref_rop3(rop3, p, s, d, n);
    let m = mask & all_bits(df);
    (f & m) | (d & !m & all_bits(df))
}

/// The ternary code of a two-operand mode over (S, D), from the table.
pub fn rop3_of_sd(code: u8) -> u8 {
    let mut c = 0u8;
    for i in 0..8u8 {
        let s = (i >> 1) & 1;
        let d = i & 1;
        c |= LECTURE_TABLE[(s * 2 + d) as usize][code as usize] << i;
    }
    c
}

/// The ternary code of a two-operand mode over (P, D).
pub fn rop3_of_pd(code: u8) -> u8 {
    let mut c = 0u8;
    for i in 0..8u8 {
        let p = (i >> 2) & 1;
        let d = i & 1;
        c |= LECTURE_TABLE[(p * 2 + d) as usize][code as usize] << i;
    }
    c
}

/// Reference copy: every source pixel of `rect` that lands inside the
/// destination is combined. Source read from `src_mem` (a snapshot, so an
/// overlapping copy is a copy through a temporary).
#[allow(clippy::too_many_arguments)]
pub fn ref_copy(
    sg: &Geo,
    src_mem: &[u8],
    rect: (i32, i32, u32, u32),
    dg: &Geo,
    dst_mem: &mut [u8],
    dx: i32,
    dy: i32,
    rop3: u8,
    mask: u32,
    key: RefKey,
    palette: &[u32],
    pattern: Option<&dyn Fn(i64, i64) -> u32>,
) {
    let (rx, ry, rw, rh) = rect;
    for j in 0..rh as i64 {
        for i in 0..rw as i64 {
            let (sx, sy) = (rx as i64 + i, ry as i64 + j);
            let (tx, ty) = (dx as i64 + i, dy as i64 + j);
            if sx < 0 || sy < 0 || sx >= sg.w as i64 || sy >= sg.h as i64 {
                continue;
            }
            if tx < 0 || ty < 0 || tx >= dg.w as i64 || ty >= dg.h as i64 {
                continue;
            }
            let sraw = ref_get(sg, src_mem, sx as u32, sy as u32);
            if let RefKey::Source(k) = key {
                if sraw & color_bits(sg.format) == k & color_bits(sg.format) {
                    continue;
                }
            }
            let s = ref_convert(sg.format, dg.format, sraw, palette);
            let d = ref_get(dg, dst_mem, tx as u32, ty as u32);
            let p = pattern.map(|f| f(tx, ty)).unwrap_or(0);
            let n = bpp(dg.format) as u32;
            let res = ref_rop3(rop3, p, s, d, n);
            if let RefKey::Result(k) = key {
                if res & color_bits(dg.format) == k & color_bits(dg.format) {
                    continue;
                }
            }
            let v = ref_pixel(dg.format, rop3, p, s, d, mask);
            ref_set(dg, dst_mem, tx as u32, ty as u32, v);
        }
    }
}

/// The test cases' source of choices: a deterministic generator
/// (xorshift) from a seed; or the bytes of a fuzz input followed by the
/// generator, so that proptest and the fuzzer drive the same cases; or
/// (for proptest, which shrinks them) a list of choices followed by the
/// generator, with buffer contents from a generator of their own.
pub struct Rng {
    state: u64,
    data: Vec<u8>,
    pos: usize,
    fields: Vec<u64>,
    field: usize,
    contents: Option<u64>,
}
impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng {
            state: seed | 1,
            data: Vec::new(),
            pos: 0,
            fields: Vec::new(),
            field: 0,
            contents: None,
        }
    }
    pub fn from_bytes(data: &[u8]) -> Rng {
        let seed = data.iter().fold(0x9e37_79b9_7f4a_7c15u64, |h, &b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        Rng {
            data: data.to_vec(),
            ..Rng::new(seed)
        }
    }
    /// The case's choices (format, sizes, rectangle, mode, ...) are
    /// `fields` in order, then 0, 1, 2, ... (small, so the first options,
    /// and changing, so that a case that draws until a choice fits ends);
    /// buffer contents ([`Rng::bytes`],
    /// [`Rng::words`]) come from a generator seeded by `seed`, so that they
    /// do not use up the fields. A field of 0 is each choice's first or
    /// smallest option, so proptest's shrinking (fields toward 0, fewer
    /// fields) shrinks the case itself.
    pub fn from_fields(fields: &[u64], seed: u64) -> Rng {
        Rng {
            fields: fields.to_vec(),
            contents: Some(seed ^ 0x5851_f42d_4c95_7f2d | 1),
            ..Rng::new(seed)
        }
    }
    pub fn next(&mut self) -> u64 {
        if self.contents.is_some() {
            self.field += 1;
            let past = (self.field - 1).saturating_sub(self.fields.len()) as u64;
            return self.fields.get(self.field - 1).copied().unwrap_or(past);
        }
        if self.pos + 8 <= self.data.len() {
            let v = u64::from_le_bytes(self.data[self.pos..self.pos + 8].try_into().unwrap());
            self.pos += 8;
            return v;
        }
        xorshift(&mut self.state)
    }
    /// `n` bytes of contents.
    pub fn bytes(&mut self, n: usize) -> Vec<u8> {
        self.words(n).into_iter().map(|w| w as u8).collect()
    }
    /// `n` words of contents (colours, palettes, coverage).
    pub fn words(&mut self, n: usize) -> Vec<u64> {
        match &mut self.contents {
            Some(c) => (0..n).map(|_| xorshift(c)).collect(),
            None => (0..n).map(|_| self.next()).collect(),
        }
    }
}

fn xorshift(s: &mut u64) -> u64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    *s
}

/// The first pixel, in row order, where `got` and `want` differ on a
/// `w × h` grid, and the pixels around it (up to 2 either side, 1 above and
/// below) as rows of `want` and `got`, for failure messages; `None` when
/// every pixel agrees.
pub fn pixel_window(w: u32, h: u32, got: impl Fn(u32, u32) -> u32, want: impl Fn(u32, u32) -> u32) -> Option<String> {
    let (x, y) = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .find(|&(x, y)| got(x, y) != want(x, y))?;
    let mut out = format!(
        "first wrong pixel ({x}, {y}): got {:#x}, want {:#x}",
        got(x, y),
        want(x, y)
    );
    let (x0, x1) = (x.saturating_sub(2), (x + 2).min(w - 1));
    out += &format!("\n  columns {x0}..={x1}, * marks a difference");
    for yy in y.saturating_sub(1)..=(y + 1).min(h - 1) {
        let row = |f: &dyn Fn(u32, u32) -> u32| {
            (x0..=x1)
                .map(|xx| {
                    let mark = if got(xx, yy) != want(xx, yy) { "*" } else { " " };
                    format!("{:>10}{mark}", format!("{:#x}", f(xx, yy)))
                })
                .collect::<String>()
        };
        out += &format!("\n  y {yy:>3} want {}\n        got  {}", row(&want), row(&got));
    }
    Some(out)
}

/// [`pixel_window`] of two buffers laid out as `g` (pixels read bit by bit
/// with [`ref_get`]); the first differing byte when the pixels agree (a
/// padding or guard byte).
pub fn pixel_diff(g: &Geo, got: &[u8], want: &[u8]) -> String {
    pixel_window(g.w, g.h, |x, y| ref_get(g, got, x, y), |x, y| ref_get(g, want, x, y))
        .unwrap_or_else(|| diff(got, want))
}

/// Where two buffers first differ, for failure messages.
pub fn diff(got: &[u8], want: &[u8]) -> String {
    match got.iter().zip(want).position(|(a, b)| a != b) {
        Some(i) => format!(
            "first difference at byte {i}: got {:#04x}, want {:#04x}",
            got[i], want[i]
        ),
        None if got.len() != want.len() => format!("lengths {} vs {}", got.len(), want.len()),
        None => "equal".into(),
    }
}

/// Mono colour expansion of `rect` of the 1 bpp `sg` to `(dx, dy)` of `dg`,
/// pixel by pixel: `fg` where the source bit (complemented if `invert`) is
/// 1, `bg` where it is 0 (nothing if `None`), through two-operand mode
/// `code` and plane mask `m`.
#[allow(clippy::too_many_arguments)]
pub fn ref_mono(
    sg: &Geo,
    smem: &[u8],
    r: (i32, i32, u32, u32),
    dg: &Geo,
    want: &mut [u8],
    (dx, dy): (i32, i32),
    (fg, bg): (u32, Option<u32>),
    code: u8,
    m: u32,
    invert: bool,
) {
    let df = dg.format;
    for j in 0..r.3 as i64 {
        for i in 0..r.2 as i64 {
            let (sx, sy, tx, ty) = (r.0 as i64 + i, r.1 as i64 + j, dx as i64 + i, dy as i64 + j);
            if sx < 0 || sy < 0 || sx >= sg.w as i64 || sy >= sg.h as i64 {
                continue;
            }
            if tx < 0 || ty < 0 || tx >= dg.w as i64 || ty >= dg.h as i64 {
                continue;
            }
            let bit = ref_get(sg, smem, sx as u32, sy as u32) ^ u32::from(invert);
            let s = match (bit, bg) {
                (1, _) => fg,
                (_, Some(b)) => b,
                _ => continue,
            };
            let d = ref_get(dg, want, tx as u32, ty as u32);
            ref_set(
                dg,
                want,
                tx as u32,
                ty as u32,
                ref_pixel(df, rop3_of_sd(code), 0, s & all_bits(df), d, m),
            );
        }
    }
}

/// A mesh over a `w` × `h`-pixel target at w = 1 whose two varyings are
/// the pixel position times `k` (so λ = log2(k · texture size) at every
/// pixel): the whole target as one quad (`cell` = None), or as a grid of
/// `cell` × `cell`-pixel cells, two triangles each.
pub fn screen_mesh(w: u32, h: u32, k: f32, cell: Option<u32>) -> Vec<rasterops::raster::Vertex<2>> {
    let (wf, hf) = (w as f32, h as f32);
    let at = |x: f32, y: f32| {
        rasterops::raster::Vertex::new([x / wf * 2.0 - 1.0, 1.0 - y / hf * 2.0, 0.0, 1.0], [x * k, y * k])
    };
    let (cw, ch) = cell.map_or((w, h), |c| (c, c));
    let mut mesh = Vec::new();
    for cy in 0..h / ch {
        for cx in 0..w / cw {
            let (x0, y0) = ((cx * cw) as f32, (cy * ch) as f32);
            let (x1, y1) = (x0 + cw as f32, y0 + ch as f32);
            mesh.extend([at(x0, y0), at(x1, y0), at(x1, y1), at(x0, y0), at(x1, y1), at(x0, y1)]);
        }
    }
    mesh
}
