//! An 80x25 text terminal in a 640x400 XRGB8888 framebuffer, drawn the way
//! a console driver draws one: glyphs by colour expansion (one batched
//! call per colour pair), scrolling by a copy of the screen onto itself,
//! an XOR cursor, a colour-keyed mouse pointer. The frame is then handed
//! to tiny-skia (converted into an existing pixmap, no allocation), which
//! draws a frame around it, and written to out/terminal.png.
//!
//! cargo run --release --example terminal

mod common;
#[path = "common/terminal.rs"]
mod terminal;

use terminal::{arrow, Terminal, CH, CW};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("out")?;
    let mut term = Terminal::new(80, 25, common::font_8x16());
    term.write(0, 0, b" RASTEROPS TERMINAL 1.0 ", 0x70);
    for i in 0..40u32 {
        // Write at the bottom line and scroll, as a shell's output does.
        let line = format!("LINE {i:02}: 0123456789 ABCDEFGHIJKLMNOPQRSTUVWXYZ -.:>");
        term.scroll_up(1, 0x07);
        term.write(0, 24, line.as_bytes(), (1 + i % 15) as u8);
    }
    term.write(0, 24, b"C:> ", 0x0f);
    // The cursor blinks: on, off, on. Off is exactly the screen without it.
    let before = term.screen.bytes().to_vec();
    term.toggle_cursor(4, 24);
    term.toggle_cursor(4, 24);
    assert_eq!(term.screen.bytes(), &before[..], "the XOR cursor erases exactly");
    term.toggle_cursor(4, 24);
    let key = 0x00ff_00ff;
    term.draw_pointer(&arrow(key), key, 300, 180);

    // To tiny-skia: the frame converted into a pixmap it owns, then a
    // border drawn on top by tiny-skia itself.
    let (w, h) = (term.cols * CW, term.rows * CH);
    let mut pixmap = tiny_skia::Pixmap::new(w + 16, h + 16).ok_or("pixmap")?;
    pixmap.fill(tiny_skia::Color::from_rgba8(60, 60, 70, 255));
    let mut inner = tiny_skia::Pixmap::new(w, h).ok_or("pixmap")?;
    term.screen.copy_into_pixmap(&mut inner, None)?;
    pixmap.draw_pixmap(
        8,
        8,
        inner.as_ref(),
        &tiny_skia::PixmapPaint::default(),
        tiny_skia::Transform::identity(),
        None,
    );
    rasterops::Surface::from_pixmap(&pixmap)?.save_png("out/terminal.png", None)?;
    println!("wrote out/terminal.png ({}x{})", pixmap.width(), pixmap.height());
    Ok(())
}
