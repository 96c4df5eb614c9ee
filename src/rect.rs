//! Rectangles and the one place where clipping happens.

/// An axis-aligned rectangle of pixels: `x..x+w`, `y..y+h`.
///
/// Coordinates may be negative or lie outside any surface; every drawing
/// operation clips them with [`Rect::intersect`] or [`clip_blit`].
///
/// ```
/// use rasterops::Rect;
/// let r = Rect::new(-5, 2, 10, 10).intersect(Rect::new(0, 0, 8, 8)).unwrap();
/// assert_eq!(r, Rect::new(0, 2, 5, 6));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Rect {
    /// Left edge.
    pub x: i32,
    /// Top edge.
    pub y: i32,
    /// Width in pixels.
    pub w: u32,
    /// Height in pixels.
    pub h: u32,
}

impl From<(i32, i32, u32, u32)> for Rect {
    /// `(x, y, w, h)`.
    fn from((x, y, w, h): (i32, i32, u32, u32)) -> Rect {
        Rect::new(x, y, w, h)
    }
}

impl Rect {
    /// A rectangle from its top-left corner and size.
    pub const fn new(x: i32, y: i32, w: u32, h: u32) -> Rect {
        Rect { x, y, w, h }
    }

    /// The rectangle `0, 0, w, h`.
    pub const fn from_size(w: u32, h: u32) -> Rect {
        Rect { x: 0, y: 0, w, h }
    }

    /// True when it holds no pixel.
    pub const fn is_empty(&self) -> bool {
        self.w == 0 || self.h == 0
    }

    /// One past the right edge, without overflow.
    pub const fn right(&self) -> i64 {
        self.x as i64 + self.w as i64
    }

    /// One past the bottom edge, without overflow.
    pub const fn bottom(&self) -> i64 {
        self.y as i64 + self.h as i64
    }

    /// The common part of two rectangles, or `None` when they do not meet.
    #[inline]
    pub fn intersect(&self, other: Rect) -> Option<Rect> {
        let x0 = (self.x as i64).max(other.x as i64);
        let y0 = (self.y as i64).max(other.y as i64);
        let x1 = self.right().min(other.right());
        let y1 = self.bottom().min(other.bottom());
        if x1 <= x0 || y1 <= y0 {
            return None;
        }
        // x0, y0 come from i32 inputs and widths are at most u32: the
        // differences fit u32 because both ends lie in one input's range.
        Some(Rect {
            x: x0 as i32,
            y: y0 as i32,
            w: (x1 - x0) as u32,
            h: (y1 - y0) as u32,
        })
    }

    /// True when the point lies inside.
    pub fn contains(&self, x: i32, y: i32) -> bool {
        let (x, y) = (x as i64, y as i64);
        x >= self.x as i64 && y >= self.y as i64 && x < self.right() && y < self.bottom()
    }
}

/// Clips a block transfer: `src_rect` of a surface `src_size` (w, h) goes to
/// `(dst_x, dst_y)` of a surface `dst_size`. Returns the source rectangle and
/// destination point that remain, both inside their surfaces, or `None` when
/// nothing does. Pixels keep their correspondence: a source pixel cut on one
/// side moves the destination with it, as X11's `XCopyArea` does.
///
/// ```
/// use rasterops::{clip_blit, Rect};
/// // 4 columns hang off the left of the destination.
/// let (s, dx, dy) = clip_blit(Rect::new(0, 0, 10, 10), (16, 16), -4, 0, (16, 16)).unwrap();
/// assert_eq!((s, dx, dy), (Rect::new(4, 0, 6, 10), 0, 0));
/// ```
#[inline]
pub fn clip_blit(
    src_rect: Rect,
    src_size: (u32, u32),
    dst_x: i32,
    dst_y: i32,
    dst_size: (u32, u32),
) -> Option<(Rect, i32, i32)> {
    let s = src_rect.intersect(Rect::from_size(src_size.0, src_size.1))?;
    // Where the clipped source lands, in i64 so that no shift overflows.
    let dx = dst_x as i64 + (s.x as i64 - src_rect.x as i64);
    let dy = dst_y as i64 + (s.y as i64 - src_rect.y as i64);
    let x0 = dx.max(0);
    let y0 = dy.max(0);
    let x1 = (dx + s.w as i64).min(dst_size.0 as i64);
    let y1 = (dy + s.h as i64).min(dst_size.1 as i64);
    if x1 <= x0 || y1 <= y0 {
        return None;
    }
    let sx = s.x as i64 + (x0 - dx);
    let sy = s.y as i64 + (y0 - dy);
    Some((
        Rect::new(sx as i32, sy as i32, (x1 - x0) as u32, (y1 - y0) as u32),
        x0 as i32,
        y0 as i32,
    ))
}

/// The destination rectangles of a block transfer that receive no source
/// pixel, because their source lies outside the source surface: X11's
/// `GraphicsExpose` rectangles of `XCopyArea`, at most four, in its band
/// order (the band above the copied part, then left and right of it, then
/// the band below), none overlapping. What [`exposed`] returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Exposed {
    rects: [Rect; 4],
    len: usize,
}

impl Exposed {
    fn push(&mut self, x0: i64, y0: i64, x1: i64, y1: i64) {
        if x1 > x0 && y1 > y0 {
            // Inside the destination surface, so the casts are exact.
            self.rects[self.len] = Rect::new(x0 as i32, y0 as i32, (x1 - x0) as u32, (y1 - y0) as u32);
            self.len += 1;
        }
    }
}

impl core::ops::Deref for Exposed {
    type Target = [Rect];
    fn deref(&self) -> &[Rect] {
        &self.rects[..self.len]
    }
}

/// The destination rectangles that a copy of `src_rect` (of a source
/// `src_size`) to `(dst_x, dst_y)` (of a destination `dst_size`) leaves
/// without source, clipped to the destination: see [`Exposed`]. With the
/// arguments of [`clip_blit`].
///
/// ```
/// use rasterops::{exposed, Rect};
/// // The source hangs 4 columns off the left of a 16×16 source surface.
/// let e = exposed(Rect::new(-4, 0, 10, 10), (16, 16), 0, 0, (16, 16));
/// assert_eq!(&e[..], &[Rect::new(0, 0, 4, 10)]);
/// ```
pub fn exposed(src_rect: Rect, src_size: (u32, u32), dst_x: i32, dst_y: i32, dst_size: (u32, u32)) -> Exposed {
    let mut out = Exposed::default();
    // The whole destination of the copy, clipped to the destination.
    let (dx0, dy0) = ((dst_x as i64).max(0), (dst_y as i64).max(0));
    let dx1 = (dst_x as i64 + src_rect.w as i64).min(dst_size.0 as i64);
    let dy1 = (dst_y as i64 + src_rect.h as i64).min(dst_size.1 as i64);
    if dx1 <= dx0 || dy1 <= dy0 {
        return out;
    }
    // The part of it that receives source pixels.
    let Some((s, rx, ry)) = clip_blit(src_rect, src_size, dst_x, dst_y, dst_size) else {
        out.push(dx0, dy0, dx1, dy1);
        return out;
    };
    let (rx0, ry0) = (rx as i64, ry as i64);
    let (rx1, ry1) = (rx0 + s.w as i64, ry0 + s.h as i64);
    out.push(dx0, dy0, dx1, ry0);
    out.push(dx0, ry0, rx0, ry1);
    out.push(rx1, ry0, dx1, ry1);
    out.push(dx0, ry1, dx1, dy1);
    out
}
