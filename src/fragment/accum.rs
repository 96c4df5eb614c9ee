//! The accumulation buffer (OpenGL 1.x §4.2.4): RGBA in f32, so that many
//! passes add up without the 8-bit framebuffer's rounding at every step.
//! Uses (see `examples/accum.rs`): jittered full-scene antialiasing, motion
//! blur, depth of field, image filters.

use alloc::vec::Vec;

use crate::{Error, Storage, StorageMut, Surface};

/// The operations of `glAccum` that change the accumulation buffer.
/// `GL_RETURN`, the one that writes the colour surface instead, is
/// [`AccumBuffer::return_to`]: it needs the surface writable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AccumOp {
    /// `acc += value · colour`.
    Accum(f32),
    /// `acc = value · colour`.
    Load(f32),
    /// `acc *= value`.
    Mult(f32),
    /// `acc += value`.
    Add(f32),
}

/// An RGBA f32 accumulation buffer. Values never wrap: they stay in float
/// and are clamped only when returned to a colour surface.
///
/// ```
/// use rasterops::fragment::{AccumBuffer, AccumOp};
/// use rasterops::{Format, Surface};
/// // The average of two frames, as glAccum(GL_ACCUM, 0.5) twice and GL_RETURN.
/// let mut acc = AccumBuffer::new(1, 1)?;
/// let mut frame = Surface::new(1, 1, Format::Rgba8888)?;
/// frame.bytes_mut().copy_from_slice(&[255, 0, 0, 255]);
/// acc.apply(AccumOp::Accum(0.5), &frame, &[]);
/// frame.bytes_mut().copy_from_slice(&[0, 0, 255, 255]);
/// acc.apply(AccumOp::Accum(0.5), &frame, &[]);
/// acc.return_to(1.0, &mut frame);
/// assert_eq!(frame.bytes(), &[128, 0, 128, 255]);
/// # Ok::<(), rasterops::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct AccumBuffer {
    width: u32,
    height: u32,
    data: Vec<[f32; 4]>,
}

impl AccumBuffer {
    /// A cleared buffer.
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`], [`Error::TooLarge`] past [`crate::MAX_DIMENSION`],
    /// [`Error::Overflow`], [`Error::OutOfMemory`].
    pub fn new(width: u32, height: u32) -> Result<Self, Error> {
        if width == 0 || height == 0 {
            return Err(Error::ZeroSize);
        }
        if width > crate::MAX_DIMENSION || height > crate::MAX_DIMENSION {
            return Err(Error::TooLarge { width, height });
        }
        let n = (width as usize).checked_mul(height as usize).ok_or(Error::Overflow)?;
        let mut data = Vec::new();
        data.try_reserve_exact(n).map_err(|_| Error::OutOfMemory)?;
        data.resize(n, [0.0; 4]);
        Ok(AccumBuffer { width, height, data })
    }

    /// Width.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The accumulated value of a pixel (straight RGBA in 0..1 units).
    pub fn get(&self, x: u32, y: u32) -> Option<[f32; 4]> {
        (x < self.width && y < self.height).then(|| self.data[y as usize * self.width as usize + x as usize])
    }

    /// Sets every value (`glClearAccum`).
    pub fn clear(&mut self, v: [f32; 4]) {
        self.data.fill(v);
    }

    /// Applies an operation that reads a colour surface (Accum, Load) or
    /// one that does not (Mult, Add). The surface's top-left
    /// `min(width) × min(height)` part is used; colours are read as
    /// straight RGBA (indexed formats through `palette`).
    pub fn apply<C: Storage>(&mut self, op: AccumOp, color: &Surface<C>, palette: &[u32]) {
        let (w, h) = (self.width.min(color.width()), self.height.min(color.height()));
        match op {
            AccumOp::Accum(v) | AccumOp::Load(v) => {
                let load = matches!(op, AccumOp::Load(_));
                for y in 0..h {
                    for x in 0..w {
                        let argb = color.pixel_argb(x, y, palette).unwrap_or(0);
                        let c =
                            [(argb >> 16) & 255, (argb >> 8) & 255, argb & 255, argb >> 24].map(|c| c as f32 / 255.0);
                        let a = &mut self.data[y as usize * self.width as usize + x as usize];
                        for i in 0..4 {
                            a[i] = if load { v * c[i] } else { a[i] + v * c[i] };
                        }
                    }
                }
            }
            AccumOp::Mult(v) => self.data.iter_mut().for_each(|a| a.iter_mut().for_each(|c| *c *= v)),
            AccumOp::Add(v) => self.data.iter_mut().for_each(|a| a.iter_mut().for_each(|c| *c += v)),
        }
    }

    /// `glAccum(GL_RETURN, value)`: writes `clamp(value · acc)` into the
    /// colour surface, each channel rounded to nearest 8-bit then stored in
    /// the surface's format.
    pub fn return_to<C: StorageMut>(&self, value: f32, color: &mut Surface<C>) {
        let (w, h) = (self.width.min(color.width()), self.height.min(color.height()));
        let f = color.format();
        for y in 0..h {
            for x in 0..w {
                let a = self.data[y as usize * self.width as usize + x as usize];
                let q = |c: f32| {
                    let v = (c * value).clamp(0.0, 1.0) * 255.0 + 0.5;
                    if v.is_nan() {
                        0
                    } else {
                        v as u32
                    }
                };
                let argb = q(a[3]) << 24 | q(a[0]) << 16 | q(a[1]) << 8 | q(a[2]);
                if let Some(raw) = f.from_argb(argb) {
                    color.set_pixel(x, y, raw);
                }
            }
        }
    }
}
