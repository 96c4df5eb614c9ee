//! A surface in a real window: winit opens it, softbuffer lends its pixel
//! buffer, and that buffer *is* the screen surface (its 32-bit 0RGB words
//! are `Format::Xrgb8888` storage, borrowed as bytes: no copy between the
//! drawing and the present). Each frame draws the GUI demo's desktop and
//! windows and the terminal demo's console, which scrolls a line a frame.
//!
//! cargo run --release --features window --example window
//!
//! With `--check` it draws a few frames, takes a screenshot of the window
//! (`xwd -id`), compares it pixel for pixel with the surface it presented,
//! writes out/window_surface.png and out/window_screenshot.png, and exits
//! non-zero on any difference (CI runs it under Xvfb). With `--bench` it
//! times presenting a 1920×1080 frame.

mod common;
#[path = "common/terminal.rs"]
mod terminal;

use std::num::NonZeroU32;
use std::rc::Rc;
use std::time::{Duration, Instant};

use common::Font;
use rasterops::{blit, BlitOptions, Format, KeyRule, MonoOptions, Rect, Rop, StorageMut, Surface};
use terminal::{Terminal, CH, CW};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::raw_window_handle::{HasWindowHandle, RawWindowHandle};
use winit::window::{Window, WindowId};

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Show,
    Check,
    Bench,
}

struct Scene {
    font: Font,
    term: Terminal,
    lines: u32,
}

impl Scene {
    fn new() -> Scene {
        let mut term = Terminal::new(60, 14, common::font_8x16());
        term.write(0, 0, b" RASTEROPS IN A WINDOW ", 0x70);
        for (i, l) in [
            "C:> DIR",
            "AUTOEXEC BAT       112",
            "CONFIG   SYS        96",
            "C:> WINDOW",
        ]
        .iter()
        .enumerate()
        {
            term.write(0, 2 + i as u32, l.as_bytes(), 0x07);
        }
        Scene {
            font: Font::new(2),
            term,
            lines: 0,
        }
    }

    /// One frame of output: a new line at the bottom of the console.
    fn step(&mut self) {
        self.term.scroll_up(1, 0x07);
        let line = format!("FRAME {:04}: THE SCREEN IS SOFTBUFFER'S OWN BUFFER", self.lines);
        self.term
            .write(0, self.term.rows - 1, line.as_bytes(), (1 + self.lines % 15) as u8);
        self.lines += 1;
    }

    /// Draws the whole frame into `screen` (whatever it held before).
    fn draw<C: StorageMut>(&self, screen: &mut Surface<C>) -> Result<(), rasterops::Error> {
        let (w, h) = (screen.width(), screen.height());
        for y in (0..h).step_by(16) {
            for x in (0..w).step_by(16) {
                let c = if (x / 16 + y / 16) % 2 == 0 {
                    0x0030_6060
                } else {
                    0x0028_5050
                };
                screen.fill(Rect::new(x as i32, y as i32, 16, 16), c);
            }
        }
        // A window frame around the console, composited in.
        let (tw, th) = (self.term.cols * CW, self.term.rows * CH);
        let frame = Rect::new(20, 20, tw + 8, th + 26);
        screen.fill(frame, 0x0080_8080);
        screen.fill(Rect::new(22, 22, tw + 4, 16), 0x0000_0080);
        self.font
            .draw(screen, 26, 25, "CONSOLE", &MonoOptions::transparent(0x00ff_ffff));
        blit::copy(
            &self.term.screen,
            self.term.screen.bounds(),
            screen,
            24,
            42,
            &BlitOptions::new(),
        )?;
        // A second window with colour-keyed sprites, overlapping the first.
        let paint = Rect::new(320, 170, 200, 110);
        screen.fill(paint, 0x0080_8080);
        screen.fill(Rect::new(322, 172, 196, 16), 0x0000_0080);
        self.font
            .draw(screen, 326, 175, "PAINT", &MonoOptions::transparent(0x00ff_ffff));
        screen.fill(Rect::new(322, 190, 196, 88), 0x00ff_ffff);
        let mut sprite = Surface::new(30, 30, Format::Xrgb8888)?;
        sprite.fill(sprite.bounds(), 0x00ff_00ff);
        sprite.fill(Rect::new(10, 0, 10, 30), 0x0020_a020);
        sprite.fill(Rect::new(0, 10, 30, 10), 0x0020_a020);
        let key = BlitOptions::new().color_key(0x00ff_00ff, KeyRule::Source);
        for i in 0..5 {
            blit::copy(&sprite, sprite.bounds(), screen, 332 + i * 36, 220, &key)?;
        }
        // An XOR rubber band that moves with the frame count.
        let x = 300 + (self.lines % 60) as i32;
        for r in [
            Rect::new(x, 150, 150, 1),
            Rect::new(x, 299, 150, 1),
            Rect::new(x, 151, 1, 148),
            Rect::new(x + 149, 151, 1, 148),
        ] {
            screen.fill_rop(r, 0x00ff_ffff, Rop::XOR, !0);
        }
        Ok(())
    }
}

struct App {
    mode: Mode,
    size: (u32, u32),
    scene: Scene,
    window: Option<Rc<Window>>,
    surface: Option<softbuffer::Surface<Rc<Window>, Rc<Window>>>,
    frames: u32,
    /// The last presented frame, for `--check`.
    presented: Vec<u8>,
    /// Per frame: taking the buffer plus presenting it, and drawing.
    present_times: Vec<Duration>,
    draw_times: Vec<Duration>,
    result: Result<(), String>,
}

impl App {
    fn redraw(&mut self) -> Result<bool, String> {
        let (Some(window), Some(surface)) = (&self.window, &mut self.surface) else {
            return Ok(false);
        };
        let size = window.inner_size();
        let (w, h) = (size.width.max(1), size.height.max(1));
        surface
            .resize(NonZeroU32::new(w).unwrap(), NonZeroU32::new(h).unwrap())
            .map_err(|e| e.to_string())?;
        self.scene.step();
        let t = Instant::now();
        let mut buffer = surface.buffer_mut().map_err(|e| e.to_string())?;
        let acquire = t.elapsed();
        let t = Instant::now();
        {
            // The buffer's words as the surface's bytes: 0x00RRGGBB in
            // native (little-endian) order is XRGB8888.
            let bytes: &mut [u8] = bytemuck::cast_slice_mut(&mut buffer[..]);
            let mut screen =
                Surface::from_bytes(bytes, w, h, w as usize * 4, Format::Xrgb8888).map_err(|e| e.to_string())?;
            self.scene.draw(&mut screen).map_err(|e| e.to_string())?;
            if self.mode == Mode::Check {
                self.presented = screen.bytes().to_vec();
            }
        }
        self.draw_times.push(t.elapsed());
        let t = Instant::now();
        buffer.present().map_err(|e| e.to_string())?;
        // The present is queued (shared memory where the server has it);
        // a round trip (winit asks X for the geometry) waits until the
        // server has done it, so the time is what the frame costs.
        let _ = window.inner_size();
        self.present_times.push(acquire + t.elapsed());
        if self.mode == Mode::Show {
            std::thread::sleep(Duration::from_millis(30));
        }
        self.frames += 1;
        window.request_redraw();
        Ok(match self.mode {
            Mode::Show => false,
            Mode::Check => self.frames >= 5,
            Mode::Bench => self.frames >= 120,
        })
    }

    fn finish(&mut self) -> Result<(), String> {
        let window = self.window.as_ref().ok_or("no window")?;
        let size = window.inner_size();
        match self.mode {
            Mode::Show => Ok(()),
            Mode::Bench => {
                let median = |d: &[Duration]| {
                    let mut t: Vec<f64> = d[20..].iter().map(|d| d.as_secs_f64() * 1e3).collect();
                    t.sort_by(f64::total_cmp);
                    t[t.len() / 2]
                };
                println!(
                    "{}x{}, median of {} frames: taking the buffer and presenting it {:.2} ms, drawing the frame {:.2} ms",
                    size.width,
                    size.height,
                    self.present_times.len() - 20,
                    median(&self.present_times),
                    median(&self.draw_times)
                );
                Ok(())
            }
            Mode::Check => {
                std::thread::sleep(Duration::from_millis(300));
                // `c_ulong`: 64 bits here, 32 on other targets.
                #[allow(clippy::unnecessary_cast)]
                let id = match window.window_handle().map_err(|e| e.to_string())?.as_raw() {
                    RawWindowHandle::Xlib(h) => h.window as u64,
                    RawWindowHandle::Xcb(h) => h.window.get() as u64,
                    other => return Err(format!("not an X11 window: {other:?}")),
                };
                check(&self.presented, size.width, size.height, id)
            }
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let attrs = Window::default_attributes()
            .with_title("rasterops")
            .with_inner_size(PhysicalSize::new(self.size.0, self.size.1))
            .with_resizable(false);
        let made = event_loop
            .create_window(attrs)
            .map_err(|e| e.to_string())
            .and_then(|w| {
                let w = Rc::new(w);
                let context = softbuffer::Context::new(w.clone()).map_err(|e| e.to_string())?;
                let surface = softbuffer::Surface::new(&context, w.clone()).map_err(|e| e.to_string())?;
                Ok((w, surface))
            });
        match made {
            Ok((w, s)) => {
                w.request_redraw();
                self.window = Some(w);
                self.surface = Some(s);
            }
            Err(e) => {
                self.result = Err(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::RedrawRequested => match self.redraw() {
                Ok(false) => {}
                Ok(true) => {
                    self.result = self.finish();
                    event_loop.exit();
                }
                Err(e) => {
                    self.result = Err(e);
                    event_loop.exit();
                }
            },
            _ => {}
        }
    }
}

/// The window's pixels as X has them (`xwd -id`, a ZPixmap at 24 or 32
/// bits), against the surface that was presented.
fn check(presented: &[u8], w: u32, h: u32, window: u64) -> Result<(), String> {
    let out = std::process::Command::new("xwd")
        .args(["-silent", "-id", &window.to_string()])
        .output()
        .map_err(|e| format!("xwd: {e}"))?;
    if !out.status.success() {
        return Err(format!("xwd failed: {}", String::from_utf8_lossy(&out.stderr)));
    }
    let shot = read_xwd(&out.stdout)?;
    std::fs::create_dir_all("out").map_err(|e| e.to_string())?;
    let surface = Surface::from_bytes(presented, w, h, w as usize * 4, Format::Xrgb8888).map_err(|e| e.to_string())?;
    surface
        .save_png("out/window_surface.png", None)
        .map_err(|e| e.to_string())?;
    shot.save_png("out/window_screenshot.png", None)
        .map_err(|e| e.to_string())?;
    if (shot.width(), shot.height()) != (w, h) {
        return Err(format!(
            "screenshot is {}x{}, the surface {w}x{h}",
            shot.width(),
            shot.height()
        ));
    }
    let mut differ = 0u64;
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (shot.pixel(x, y).unwrap(), surface.pixel(x, y).unwrap());
            differ += u64::from((a ^ b) & 0x00ff_ffff != 0);
        }
    }
    println!(
        "screenshot of window {window:#x} ({w}x{h}) against the presented surface: {differ} of {} pixels differ",
        w * h
    );
    if differ == 0 {
        Ok(())
    } else {
        Err(format!("{differ} pixels differ"))
    }
}

/// An XWD file (X Window Dump, version 7) of a TrueColor window with
/// 8-bit red, green and blue masks, as XRGB8888.
fn read_xwd(f: &[u8]) -> Result<Surface<Vec<u8>>, String> {
    let word = |i: usize| -> Result<u32, String> {
        let b = f.get(4 * i..4 * i + 4).ok_or("short XWD header")?;
        Ok(u32::from_be_bytes(b.try_into().unwrap()))
    };
    let (header, version, zpixmap) = (word(0)? as usize, word(1)?, word(2)?);
    let (w, h, byte_order, bpp, bpl) = (word(4)?, word(5)?, word(7)?, word(11)?, word(12)? as usize);
    let (red, green, blue, ncolors) = (word(14)?, word(15)?, word(16)?, word(19)? as usize);
    if version != 7 || zpixmap != 2 || (bpp != 32 && bpp != 24) {
        return Err(format!(
            "XWD version {version}, format {zpixmap}, {bpp} bpp: not handled"
        ));
    }
    if (red, green, blue) != (0xff0000, 0xff00, 0xff) {
        return Err(format!("XWD masks {red:#x} {green:#x} {blue:#x}: not handled"));
    }
    let data = f.get(header + 12 * ncolors..).ok_or("short XWD file")?;
    let mut s = Surface::new(w, h, Format::Xrgb8888).map_err(|e| e.to_string())?;
    let step = bpp as usize / 8;
    for y in 0..h {
        for x in 0..w {
            let at = y as usize * bpl + x as usize * step;
            let p = data.get(at..at + step).ok_or("short XWD pixels")?;
            let mut v = [0u8; 4];
            v[..step].copy_from_slice(p);
            let px = if byte_order == 0 {
                u32::from_le_bytes(v)
            } else {
                u32::from_be_bytes(v) >> (32 - bpp)
            };
            s.set_pixel(x, y, px & 0x00ff_ffff);
        }
    }
    Ok(s)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let mode = if args.iter().any(|a| a == "--check") {
        Mode::Check
    } else if args.iter().any(|a| a == "--bench") {
        Mode::Bench
    } else {
        Mode::Show
    };
    let size = if mode == Mode::Bench { (1920, 1080) } else { (640, 400) };
    let event_loop = EventLoop::new()?;
    event_loop.set_control_flow(if mode == Mode::Show {
        ControlFlow::Wait
    } else {
        ControlFlow::Poll
    });
    let mut app = App {
        mode,
        size,
        scene: Scene::new(),
        window: None,
        surface: None,
        frames: 0,
        presented: Vec::new(),
        present_times: Vec::new(),
        draw_times: Vec::new(),
        result: Ok(()),
    };
    event_loop.run_app(&mut app)?;
    app.result.map_err(Into::into)
}
