//! The terminal of examples/terminal.rs against a per-pixel rendering of
//! its cells: batched glyph expansion, scrolling, the XOR cursor and the
//! colour-keyed pointer.

use crate::common::Rng;
use crate::terminal_model::{arrow, Cell, Terminal, CH, CW, PALETTE};
use rasterops::{Format, Surface};

/// Each pixel from the font's bits and the cell's colours, read by hand.
fn render(t: &Terminal) -> Vec<u32> {
    let (w, h) = (t.cols * CW, t.rows * CH);
    let font = t.font.bytes();
    let stride = t.font.stride();
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let c: Cell = t.cells[((y / CH) * t.cols + x / CW) as usize];
            let fx = c.ch as u32 * CW + x % CW;
            let bit = font[(y % CH) as usize * stride + fx as usize / 8] >> (7 - fx % 8) & 1;
            PALETTE[if bit == 1 { c.attr & 15 } else { c.attr >> 4 } as usize]
        })
        .collect()
}

fn pixels(s: &Surface<Vec<u8>>) -> Vec<u32> {
    (0..s.height())
        .flat_map(|y| (0..s.width()).map(move |x| (x, y)))
        .map(|(x, y)| s.pixel(x, y).unwrap() & 0x00ff_ffff)
        .collect()
}

#[test]
fn terminal_screen_is_its_cells_drawn_pixel_by_pixel() {
    let mut rng = Rng::new(0x7e4);
    let mut font = Surface::new(CW * 256, CH, Format::Index1Msb).unwrap();
    for b in font.bytes_mut() {
        *b = rng.next() as u8;
    }
    // The space is blank, as in any font: scrolled-in lines are spaces.
    for y in 0..CH {
        for x in 0..CW {
            font.set_pixel(32 * CW + x, y, 0);
        }
    }
    let mut t = Terminal::new(21, 7, font);
    assert_eq!(pixels(&t.screen), render(&t));
    for step in 0..300 {
        match rng.next() % 4 {
            0 => {
                let n = (rng.next() % 3) as u32;
                t.scroll_up(n, ((rng.next() % 16) << 4) as u8 | 7);
            }
            _ => {
                let (col, row) = ((rng.next() % 24) as u32, (rng.next() % 7) as u32);
                let text: Vec<u8> = (0..rng.next() % 30).map(|_| rng.next() as u8).collect();
                t.write(col.min(t.cols), row, &text, rng.next() as u8);
            }
        }
        assert_eq!(pixels(&t.screen), render(&t), "step {step}");
    }
    t.redraw(0, t.rows);
    assert_eq!(pixels(&t.screen), render(&t));
    // The cursor inverts its 8x2 pixels only; twice is nothing.
    let before = pixels(&t.screen);
    t.toggle_cursor(5, 3);
    let after = pixels(&t.screen);
    for (i, (a, b)) in before.iter().zip(&after).enumerate() {
        let (x, y) = (i as u32 % (t.cols * CW), i as u32 / (t.cols * CW));
        let under = (5 * CW..6 * CW).contains(&x) && (3 * CH + CH - 2..4 * CH).contains(&y);
        assert_eq!(*b, if under { a ^ 0x00ff_ffff } else { *a }, "({x}, {y})");
    }
    t.toggle_cursor(5, 3);
    assert_eq!(pixels(&t.screen), before);
    // The pointer: keyed pixels keep the screen, the others are the
    // sprite's, clipped at the screen's edges.
    let key = 0x00ff_00ff;
    let sprite = arrow(key);
    for (px, py) in [(40, 30), (-5, -7), (160, 100)] {
        let under = pixels(&t.screen);
        t.draw_pointer(&sprite, key, px, py);
        let got = pixels(&t.screen);
        let w = t.cols * CW;
        for (i, (&g, &u)) in got.iter().zip(&under).enumerate() {
            let (x, y) = ((i as u32 % w) as i32, (i as u32 / w) as i32);
            let s = sprite.pixel((x - px) as u32, (y - py) as u32).map(|v| v & 0x00ff_ffff);
            let want = match s {
                Some(v) if v != key && x >= px && y >= py => v,
                _ => u,
            };
            assert_eq!(g, want, "pointer at ({px}, {py}), pixel ({x}, {y})");
        }
        t.redraw(0, t.rows);
    }
}
