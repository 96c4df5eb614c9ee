//! A text terminal as a console driver draws one: 8x16 glyphs from a 1 bpp
//! font by colour expansion (one batched call for each colour pair),
//! scrolling by copying the screen onto itself, an XOR cursor that a
//! second toggle erases exactly, and a colour-keyed mouse pointer. Shared
//! by examples/terminal.rs and its test (tests/suite/terminal.rs).
#![allow(dead_code)]

use rasterops::{blit, BlitOptions, Format, KeyRule, MonoOptions, Rect, Rop, Surface};

/// Glyph cell size in pixels.
pub const CW: u32 = 8;
/// Glyph cell size in pixels.
pub const CH: u32 = 16;

/// The 16 text colours (CGA's), as XRGB8888.
pub const PALETTE: [u32; 16] = [
    0x000000, 0x0000aa, 0x00aa00, 0x00aaaa, 0xaa0000, 0xaa00aa, 0xaa5500, 0xaaaaaa, 0x555555, 0x5555ff, 0x55ff55,
    0x55ffff, 0xff5555, 0xff55ff, 0xffff55, 0xffffff,
];

/// A cell: a character code and its attribute (background colour in the
/// high nibble, foreground in the low one, as in VGA text mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cell {
    pub ch: u8,
    pub attr: u8,
}

pub struct Terminal {
    pub cols: u32,
    pub rows: u32,
    pub cells: Vec<Cell>,
    /// 256 glyphs side by side, `8·256 × 16`, 1 bpp.
    pub font: Surface<Vec<u8>>,
    pub screen: Surface<Vec<u8>>,
}

impl Terminal {
    pub fn new(cols: u32, rows: u32, font: Surface<Vec<u8>>) -> Terminal {
        assert_eq!((font.width(), font.height()), (CW * 256, CH));
        let screen = Surface::new(cols * CW, rows * CH, Format::Xrgb8888).unwrap();
        let blank = Cell { ch: b' ', attr: 0x07 };
        let mut t = Terminal {
            cols,
            rows,
            cells: vec![blank; (cols * rows) as usize],
            font,
            screen,
        };
        t.redraw(0, rows);
        t
    }

    /// Draws rows `r0..r1` from the cells: one batched expansion per
    /// colour pair present, so a full redraw pays the setup a few times,
    /// not once per character.
    pub fn redraw(&mut self, r0: u32, r1: u32) {
        let mut by_attr: Vec<Vec<(Rect, i32, i32)>> = vec![Vec::new(); 256];
        for row in r0..r1 {
            for col in 0..self.cols {
                let c = self.cells[(row * self.cols + col) as usize];
                let glyph = Rect::new(c.ch as i32 * CW as i32, 0, CW, CH);
                by_attr[c.attr as usize].push((glyph, (col * CW) as i32, (row * CH) as i32));
            }
        }
        for (attr, glyphs) in by_attr.iter().enumerate() {
            if glyphs.is_empty() {
                continue;
            }
            let o = MonoOptions::opaque(PALETTE[attr & 15], PALETTE[attr >> 4]);
            blit::expand_mono_many(&self.font, glyphs, &mut self.screen, &o).unwrap();
        }
    }

    /// Writes `text` from cell `(col, row)` on, clipped at the line's end.
    pub fn write(&mut self, col: u32, row: u32, text: &[u8], attr: u8) {
        let n = text.len().min((self.cols - col.min(self.cols)) as usize);
        for (i, &ch) in text[..n].iter().enumerate() {
            self.cells[(row * self.cols + col) as usize + i] = Cell { ch, attr };
        }
        let glyphs: Vec<(Rect, i32, i32)> = text[..n]
            .iter()
            .enumerate()
            .map(|(i, &ch)| {
                let x = (col + i as u32) * CW;
                (Rect::new(ch as i32 * CW as i32, 0, CW, CH), x as i32, (row * CH) as i32)
            })
            .collect();
        let o = MonoOptions::opaque(PALETTE[attr as usize & 15], PALETTE[attr as usize >> 4]);
        blit::expand_mono_many(&self.font, &glyphs, &mut self.screen, &o).unwrap();
    }

    /// Scrolls up by `n` lines: the screen is copied onto itself (the
    /// overlap is the library's to handle), and the new lines are blank in
    /// `attr`'s background.
    pub fn scroll_up(&mut self, n: u32, attr: u8) {
        let n = n.min(self.rows);
        let keep = self.rows - n;
        let w = self.cols * CW;
        self.screen
            .copy_within(Rect::new(0, (n * CH) as i32, w, keep * CH), 0, 0, &BlitOptions::new())
            .unwrap();
        self.screen
            .fill(Rect::new(0, (keep * CH) as i32, w, n * CH), PALETTE[attr as usize >> 4]);
        let cols = self.cols as usize;
        self.cells.copy_within(n as usize * cols.., 0);
        let blank = Cell { ch: b' ', attr };
        for c in &mut self.cells[keep as usize * cols..] {
            *c = blank;
        }
    }

    /// The cursor: the cell's two bottom pixel rows, inverted. Toggling it
    /// twice restores every pixel, whatever was under it.
    pub fn toggle_cursor(&mut self, col: u32, row: u32) {
        let r = Rect::new((col * CW) as i32, (row * CH + CH - 2) as i32, CW, 2);
        self.screen.fill_rop(r, 0x00ff_ffff, Rop::XOR, !0);
    }

    /// Draws a pointer sprite at `(x, y)`: its pixels equal to `key` are
    /// transparent (the sprite is in the screen's format).
    pub fn draw_pointer(&mut self, sprite: &Surface<Vec<u8>>, key: u32, x: i32, y: i32) {
        let o = BlitOptions::new().color_key(key, KeyRule::Source);
        blit::copy(sprite, sprite.bounds(), &mut self.screen, x, y, &o).unwrap();
    }
}

/// An arrow pointer, 12x19 in XRGB8888: white with a black outline,
/// `key` around it.
pub fn arrow(key: u32) -> Surface<Vec<u8>> {
    let mut s = Surface::new(12, 19, Format::Xrgb8888).unwrap();
    for y in 0..19u32 {
        for x in 0..12u32 {
            let edge = y.min(16);
            let v = if x > edge || (y > 16 && x > 0) {
                key
            } else if x == 0 || x == edge || y == 16 {
                0x000000
            } else {
                0xffffff
            };
            s.set_pixel(x, y, v);
        }
    }
    s
}
