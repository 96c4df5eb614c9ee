//! A 3x5 bitmap font for the examples, drawn with mono colour expansion.
#![allow(dead_code)]

use rasterops::{blit, Format, MonoOptions, Rect, StorageMut, Surface};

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
