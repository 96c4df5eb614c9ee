//! Depth and stencil planes and their tests (OpenGL 4.6 §17.3.3–17.3.4).

use alloc::vec;
use alloc::vec::Vec;

use crate::Error;

/// A compare function of the depth and stencil tests: `incoming OP stored`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CompareFunc {
    /// Never passes.
    Never,
    /// Passes if incoming < stored.
    Less,
    /// Passes if incoming == stored.
    Equal,
    /// Passes if incoming <= stored.
    LessEqual,
    /// Passes if incoming > stored.
    Greater,
    /// Passes if incoming != stored.
    NotEqual,
    /// Passes if incoming >= stored.
    GreaterEqual,
    /// Always passes.
    Always,
}

impl CompareFunc {
    /// All eight, in GL's enum order (`GL_NEVER` = 0x0200 ..).
    pub const ALL: [CompareFunc; 8] = [
        CompareFunc::Never,
        CompareFunc::Less,
        CompareFunc::Equal,
        CompareFunc::LessEqual,
        CompareFunc::Greater,
        CompareFunc::NotEqual,
        CompareFunc::GreaterEqual,
        CompareFunc::Always,
    ];

    /// From a GL enum (`GL_NEVER` 0x0200 .. `GL_ALWAYS` 0x0207).
    pub const fn from_gl(e: u32) -> Option<CompareFunc> {
        if e >= 0x0200 && e <= 0x0207 {
            Some(Self::ALL[(e - 0x0200) as usize])
        } else {
            None
        }
    }

    /// `incoming OP stored`.
    #[inline(always)]
    pub fn test<T: PartialOrd>(self, incoming: T, stored: T) -> bool {
        match self {
            CompareFunc::Never => false,
            CompareFunc::Less => incoming < stored,
            CompareFunc::Equal => incoming == stored,
            CompareFunc::LessEqual => incoming <= stored,
            CompareFunc::Greater => incoming > stored,
            CompareFunc::NotEqual => incoming != stored,
            CompareFunc::GreaterEqual => incoming >= stored,
            CompareFunc::Always => true,
        }
    }
}

/// The name GL and Vulkan give the depth compare function.
pub type DepthFunc = CompareFunc;

/// Storage format of a depth (and stencil) plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum DepthFormat {
    /// 16-bit unsigned normalised depth.
    D16,
    /// 24-bit unsigned normalised depth packed with 8-bit stencil in one
    /// 32-bit word: depth in bits 31..8, stencil in bits 7..0 (GL's
    /// `DEPTH24_STENCIL8` layout).
    D24S8,
    /// 32-bit float depth.
    D32F,
    /// No depth, 8-bit stencil only (a depth test against it passes, as
    /// GL's does without a depth buffer).
    S8,
}

impl DepthFormat {
    /// The stored value of a fragment depth `z` (clamped to [0, 1]; NaN
    /// reads as 0): unorm formats round `z * (2^n - 1)` to nearest, as GL's
    /// conversion to fixed point does.
    pub fn quantize(self, z: f32) -> DepthValue {
        let z = if z.is_nan() { 0.0 } else { z.clamp(0.0, 1.0) };
        match self {
            DepthFormat::D16 => DepthValue::Unorm((z as f64 * 65535.0 + 0.5) as u32),
            DepthFormat::D24S8 => DepthValue::Unorm((z as f64 * 16_777_215.0 + 0.5) as u32),
            DepthFormat::D32F => DepthValue::Float(z),
            DepthFormat::S8 => DepthValue::Unorm(0),
        }
    }

    /// True for the formats that store depth.
    pub const fn has_depth(self) -> bool {
        !matches!(self, DepthFormat::S8)
    }

    /// Smallest step between two stored depths near `z` (an LSB for unorm,
    /// an ulp for float).
    pub fn resolution(self, z: f32) -> f64 {
        match self {
            DepthFormat::D16 => 1.0 / 65535.0,
            DepthFormat::D24S8 => 1.0 / 16_777_215.0,
            DepthFormat::D32F => {
                let z = z.clamp(0.0, 1.0);
                (f32::from_bits(z.to_bits() + 1) - z) as f64
            }
            DepthFormat::S8 => 1.0,
        }
    }
}

/// A stored depth: fixed-point for unorm formats, float for D32F.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub enum DepthValue {
    /// A unorm depth (0 ..= 2^n - 1).
    Unorm(u32),
    /// A float depth.
    Float(f32),
}

/// A depth plane with an optional stencil plane: `width × height`, one
/// value per pixel (or per sample, for multisampled targets: see
/// `samples`). Stencil is packed in the word for D24S8 and kept in its own
/// bytes otherwise.
///
/// A clear of the whole plane (every depth and stencil bit) is recorded,
/// not written: each row is written with the clear values when a draw
/// first touches it, while it is in cache anyway, and rows no draw
/// touches are never written. Reads see the cleared values either way.
#[derive(Clone, Debug)]
pub struct DepthStencil {
    format: DepthFormat,
    width: u32,
    height: u32,
    samples: u32,
    /// D16: value; D24S8: depth << 8 | stencil; D32F: f32 bits; S8: empty.
    words: Vec<u32>,
    /// Separate stencil for D16 and D32F (empty when there is none).
    stencil: Vec<u8>,
    /// A whole-plane clear not yet written to every row.
    pending: Option<PendingClear>,
}

/// A recorded whole-plane clear: rows whose flag is set read as `word` and
/// `stencil` whatever their memory holds.
#[derive(Clone, Debug)]
struct PendingClear {
    word: u32,
    stencil: u8,
    rows: Vec<bool>,
    /// How many flags are still set.
    left: u32,
}

impl DepthStencil {
    /// A plane cleared to depth 1.0 and stencil 0. `with_stencil` adds an
    /// 8-bit stencil to D16 and D32F (D24S8 and S8 always have one).
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`], [`Error::TooLarge`] past [`crate::MAX_DIMENSION`],
    /// [`Error::Overflow`], [`Error::OutOfMemory`].
    pub fn new(width: u32, height: u32, format: DepthFormat, with_stencil: bool) -> Result<Self, Error> {
        Self::multisampled(width, height, 1, format, with_stencil)
    }

    /// As [`DepthStencil::new`], with `samples` values per pixel (1, 2, 4,
    /// 8 or 16, else [`Error::UnsupportedSampleCount`]). The samples of a
    /// row are stored as one row `width · samples` long, so `width ·
    /// samples` may not pass [`crate::MAX_DIMENSION`] ([`Error::TooLarge`]).
    ///
    /// # Errors
    ///
    /// As [`DepthStencil::new`], and [`Error::UnsupportedSampleCount`] for a
    /// count other than 1, 2, 4, 8 or 16.
    pub fn multisampled(
        width: u32,
        height: u32,
        samples: u32,
        format: DepthFormat,
        with_stencil: bool,
    ) -> Result<Self, Error> {
        if width == 0 || height == 0 {
            return Err(Error::ZeroSize);
        }
        super::msaa::check_samples(samples)?;
        // The samples of a row are one row of memory `width · samples`
        // wide, cleared by the blit core: that row must be a valid surface.
        if width > crate::MAX_DIMENSION / samples || height > crate::MAX_DIMENSION {
            return Err(Error::TooLarge { width, height });
        }
        let n = (width as usize)
            .checked_mul(height as usize)
            .and_then(|v| v.checked_mul(samples as usize))
            .filter(|&v| v <= isize::MAX as usize / 4)
            .ok_or(Error::Overflow)?;
        let mut words = Vec::new();
        words.try_reserve_exact(n).map_err(|_| Error::OutOfMemory)?;
        words.resize(n, 0);
        // S8 is the stencil: it has one whatever `with_stencil` says.
        let stencil = if (with_stencil || format == DepthFormat::S8) && format != DepthFormat::D24S8 {
            vec![0u8; n]
        } else {
            Vec::new()
        };
        let mut p = DepthStencil {
            format,
            width,
            height,
            samples,
            words,
            stencil,
            pending: None,
        };
        p.clear_rect(None, Some(1.0), Some(0), 0xff);
        Ok(p)
    }

    /// The storage format.
    pub fn format(&self) -> DepthFormat {
        self.format
    }
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Samples per pixel.
    pub fn samples(&self) -> u32 {
        self.samples
    }
    /// True when the plane has a stencil.
    pub fn has_stencil(&self) -> bool {
        self.format == DepthFormat::D24S8 || !self.stencil.is_empty()
    }

    /// Index of sample `s` of pixel `(x, y)`.
    #[inline]
    pub(crate) fn index(&self, x: u32, y: u32, s: u32) -> usize {
        (y as usize * self.width as usize + x as usize) * self.samples as usize + s as usize
    }

    /// The plane's rows as the fragment stage writes them, for `f`; the
    /// pending clear's rows that `f` wrote are then counted off.
    pub(crate) fn with_rows<R>(&mut self, f: impl FnOnce(&mut DepthRows<'_>) -> R) -> R {
        let (clear, pending) = match &mut self.pending {
            Some(p) => ((p.word, p.stencil), &mut p.rows[..]),
            None => ((0, 0), &mut [][..]),
        };
        let mut rows = DepthRows {
            format: self.format,
            row_len: self.width as usize * self.samples as usize,
            samples: self.samples as usize,
            words: &mut self.words[..],
            stencil: &mut self.stencil[..],
            clear,
            pending,
            written: 0,
        };
        let r = f(&mut rows);
        let written = rows.written;
        if let Some(p) = &mut self.pending {
            p.left -= written;
            if p.left == 0 {
                self.pending = None;
            }
        }
        r
    }

    /// Writes every pending row.
    fn ready_all(&mut self) {
        let h = self.height;
        self.with_rows(|rows| (0..h).for_each(|y| rows.ready_row(y)));
    }

    /// The pending clear that row `y` still reads as, if any.
    fn pending_on(&self, y: u32) -> Option<&PendingClear> {
        self.pending
            .as_ref()
            .filter(|p| p.rows.get(y as usize).copied().unwrap_or(false))
    }

    /// The stored depth at an index (of a row made ready).
    #[inline]
    fn depth_at(&self, i: usize) -> DepthValue {
        decode_depth(self.format, self.words.get(i).copied().unwrap_or(0))
    }

    /// The stored stencil at an index (of a row made ready).
    #[inline]
    fn stencil_at(&self, i: usize) -> u8 {
        stencil_of(self.format, &self.words, &self.stencil, i)
    }

    /// Stored depth of sample `s` of pixel `(x, y)`, or `None` outside.
    pub fn depth(&self, x: u32, y: u32, s: u32) -> Option<DepthValue> {
        if !(x < self.width && y < self.height && s < self.samples) {
            return None;
        }
        Some(match self.pending_on(y) {
            Some(p) => decode_depth(self.format, p.word),
            None => self.depth_at(self.index(x, y, s)),
        })
    }

    /// Stored stencil of sample `s` of pixel `(x, y)`, or `None` outside.
    pub fn stencil(&self, x: u32, y: u32, s: u32) -> Option<u8> {
        if !(x < self.width && y < self.height && s < self.samples) {
            return None;
        }
        Some(match (self.pending_on(y), self.has_stencil()) {
            (_, false) => 0,
            (Some(p), true) => p.stencil,
            (None, true) => self.stencil_at(self.index(x, y, s)),
        })
    }

    /// Sets every depth to `z` (quantized), stencil untouched.
    pub fn clear_depth(&mut self, z: f32) {
        self.clear_rect(None, Some(z), None, 0xff);
    }

    /// Sets every stencil to `s`.
    pub fn clear_stencil(&mut self, s: u8) {
        self.clear_rect(None, None, Some(s), 0xff);
    }

    /// `glClear` of depth and/or stencil inside `scissor` (clipped; `None`
    /// is the whole plane); stencil bits outside `stencil_write_mask` kept.
    /// Done by the blit core's fill with the write masks as plane masks.
    pub fn clear_rect(&mut self, scissor: Option<crate::Rect>, z: Option<f32>, s: Option<u8>, stencil_write_mask: u8) {
        let all = crate::Rect::from_size(self.width, self.height);
        let Some(r) = scissor.unwrap_or(all).intersect(all) else {
            return;
        };
        let dv = z.map(|z| self.format.quantize(z));
        if r == all && self.record_clear(dv, s, stencil_write_mask) {
            return;
        }
        self.ready_all();
        // The planes are rectangles of memory like any surface: clear them
        // with the blit core's fill, the write masks as plane masks. Sample
        // k of pixel x is column x·samples + k.
        let n = self.samples;
        let rect = crate::Rect::new(r.x * n as i32, r.y, r.w * n, r.h);
        let (w, h) = (self.width * n, self.height);
        if cfg!(target_endian = "little") && self.format.has_depth() {
            // A 32-bit word per sample; the fill's raw value is the word.
            let (word, mask) = match (self.format, dv) {
                (DepthFormat::D16, Some(DepthValue::Unorm(d))) => (d, 0xffff),
                (DepthFormat::D24S8, Some(DepthValue::Unorm(d))) => (d << 8, 0xffff_ff00),
                (DepthFormat::D32F, Some(DepthValue::Float(f))) => (f.to_bits(), u32::MAX),
                _ => (0, 0),
            };
            let (sword, smask) = match (self.format, s) {
                (DepthFormat::D24S8, Some(sv)) => (sv as u32, stencil_write_mask as u32),
                _ => (0, 0),
            };
            let bytes: &mut [u8] = bytemuck::cast_slice_mut(&mut self.words);
            if let Ok(mut plane) = crate::Surface::from_bytes(bytes, w, h, w as usize * 4, crate::Format::Argb8888) {
                // Depth and packed stencil in one pass: their masks do not overlap.
                plane.fill_rop(rect, word | sword, crate::Rop::COPY, mask | smask);
            }
        } else if let Some(v) = dv.filter(|_| self.format.has_depth()) {
            self.with_rows(|rows| {
                for y in r.y as u32..r.bottom() as u32 {
                    for x in r.x as u32..r.right() as u32 {
                        for smp in 0..n {
                            let i = rows.index(x, y, smp);
                            rows.set_depth_at(i, v);
                        }
                    }
                }
            });
        }
        if let Some(sv) = s {
            if !self.stencil.is_empty() {
                if let Ok(mut plane) =
                    crate::Surface::from_bytes(&mut self.stencil[..], w, h, w as usize, crate::Format::Index8)
                {
                    plane.fill_rop(rect, sv as u32, crate::Rop::COPY, stencil_write_mask as u32);
                }
            } else if self.format == DepthFormat::D24S8 && !cfg!(target_endian = "little") {
                self.with_rows(|rows| {
                    for y in r.y as u32..r.bottom() as u32 {
                        for x in r.x as u32..r.right() as u32 {
                            for smp in 0..n {
                                let i = rows.index(x, y, smp);
                                let old = rows.stencil_at(i);
                                rows.set_stencil_at(i, (sv & stencil_write_mask) | (old & !stencil_write_mask));
                            }
                        }
                    }
                });
            }
        }
    }
}

impl DepthStencil {
    /// Records a clear that sets every bit of every sample (depth if the
    /// format has it, stencil with a full mask if it has one), in place
    /// of writing it; false (nothing done) for any other clear.
    fn record_clear(&mut self, dv: Option<DepthValue>, s: Option<u8>, mask: u8) -> bool {
        let depth_word = match (self.format, dv) {
            (DepthFormat::S8, _) => Some(0),
            (DepthFormat::D16, Some(DepthValue::Unorm(d))) => Some(d & 0xffff),
            (DepthFormat::D24S8, Some(DepthValue::Unorm(d))) => Some((d & 0xff_ffff) << 8),
            (DepthFormat::D32F, Some(DepthValue::Float(f))) => Some(f.to_bits()),
            _ => None,
        };
        let stencil = match s {
            _ if !self.has_stencil() => Some(0),
            Some(v) if mask == 0xff => Some(v),
            _ => None,
        };
        let (Some(mut word), Some(stencil)) = (depth_word, stencil) else {
            return false;
        };
        if self.format == DepthFormat::D24S8 {
            word |= stencil as u32;
        }
        let mut rows = self.pending.take().map(|p| p.rows).unwrap_or_default();
        rows.clear();
        rows.resize(self.height as usize, true);
        self.pending = Some(PendingClear {
            word,
            stencil,
            rows,
            left: self.height,
        });
        true
    }
}

/// The depth a stored word holds.
#[inline]
fn decode_depth(format: DepthFormat, word: u32) -> DepthValue {
    match format {
        DepthFormat::D16 => DepthValue::Unorm(word),
        DepthFormat::D24S8 => DepthValue::Unorm(word >> 8),
        DepthFormat::D32F => DepthValue::Float(f32::from_bits(word)),
        DepthFormat::S8 => DepthValue::Unorm(0),
    }
}

/// The stencil of value `i`: packed in the word for D24S8, else the
/// separate bytes (0 where there are none).
#[inline]
fn stencil_of(format: DepthFormat, words: &[u32], stencil: &[u8], i: usize) -> u8 {
    match format {
        DepthFormat::D24S8 => words.get(i).copied().unwrap_or(0) as u8,
        _ => stencil.get(i).copied().unwrap_or(0),
    }
}

/// Some rows of a [`DepthStencil`] as the fragment stage writes them: the
/// whole plane, or a band of its rows that one thread owns (row 0 of a
/// band is its first row). Rows still under a recorded clear are written
/// on first touch ([`DepthRows::ready_row`]).
pub(crate) struct DepthRows<'a> {
    format: DepthFormat,
    /// Values a row: width · samples.
    row_len: usize,
    samples: usize,
    /// D16: value; D24S8: depth << 8 | stencil; D32F: f32 bits; S8: empty.
    words: &'a mut [u32],
    /// Separate stencil for D16 and D32F (empty when there is none).
    stencil: &'a mut [u8],
    /// The pending clear's word and stencil, and its flag a row (empty:
    /// nothing pending).
    clear: (u32, u8),
    pending: &'a mut [bool],
    /// Pending rows written through this view.
    written: u32,
}

impl DepthRows<'_> {
    /// The storage format.
    pub(crate) fn format(&self) -> DepthFormat {
        self.format
    }

    /// True when the plane has a stencil.
    pub(crate) fn has_stencil(&self) -> bool {
        self.format == DepthFormat::D24S8 || !self.stencil.is_empty()
    }

    /// Index of sample `s` of pixel `(x, y)`.
    #[inline]
    pub(crate) fn index(&self, x: u32, y: u32, s: u32) -> usize {
        y as usize * self.row_len + x as usize * self.samples + s as usize
    }

    /// Writes the recorded clear into row `y` if it is still pending.
    /// Crate code calls it before it touches a row's words or stencil.
    #[inline]
    pub(crate) fn ready_row(&mut self, y: u32) {
        if self.pending.get(y as usize).copied().unwrap_or(false) {
            self.write_pending_row(y);
        }
    }

    #[cold]
    fn write_pending_row(&mut self, y: u32) {
        let range = y as usize * self.row_len..(y as usize + 1) * self.row_len;
        if let Some(w) = self.words.get_mut(range.clone()) {
            w.fill(self.clear.0);
        }
        if let Some(st) = self.stencil.get_mut(range) {
            st.fill(self.clear.1);
        }
        self.pending[y as usize] = false;
        self.written += 1;
    }

    /// The stored depth at an index (of a row made ready).
    #[inline]
    pub(crate) fn depth_at(&self, i: usize) -> DepthValue {
        decode_depth(self.format, self.words.get(i).copied().unwrap_or(0))
    }

    #[inline]
    pub(crate) fn set_depth_at(&mut self, i: usize, v: DepthValue) {
        let Some(w) = self.words.get_mut(i) else {
            return;
        };
        match (self.format, v) {
            (DepthFormat::D16, DepthValue::Unorm(d)) => *w = d & 0xffff,
            (DepthFormat::D24S8, DepthValue::Unorm(d)) => *w = (d & 0xff_ffff) << 8 | (*w & 0xff),
            (DepthFormat::D32F, DepthValue::Float(f)) => *w = f.to_bits(),
            _ => {}
        }
    }

    /// The stored stencil at an index (of a row made ready).
    #[inline]
    pub(crate) fn stencil_at(&self, i: usize) -> u8 {
        stencil_of(self.format, self.words, self.stencil, i)
    }

    #[inline]
    pub(crate) fn set_stencil_at(&mut self, i: usize, s: u8) {
        match self.format {
            DepthFormat::D24S8 => {
                if let Some(w) = self.words.get_mut(i) {
                    *w = (*w & !0xff) | s as u32;
                }
            }
            _ => {
                if let Some(v) = self.stencil.get_mut(i) {
                    *v = s;
                }
            }
        }
    }

    /// The depth words and the separate stencil bytes (empty for D24S8
    /// or without stencil) of row `y`, made ready, both indexed from the
    /// row's first sample.
    pub(crate) fn row_mut(&mut self, y: u32) -> (&mut [u32], &mut [u8]) {
        self.ready_row(y);
        let range = y as usize * self.row_len..(y as usize + 1) * self.row_len;
        let words = self.words.get_mut(range.clone()).unwrap_or(&mut []);
        let stencil = self.stencil.get_mut(range).unwrap_or(&mut []);
        (words, stencil)
    }

    #[cfg(feature = "parallel")]
    /// Splits the rows into consecutive bands of `heights` rows (the last
    /// takes what is left), each a view of its own for one thread.
    pub(crate) fn bands(&mut self, heights: impl Iterator<Item = u32>) -> alloc::vec::Vec<DepthRows<'_>> {
        let (mut words, mut stencil, mut pending) = (&mut self.words[..], &mut self.stencil[..], &mut self.pending[..]);
        let mut out = alloc::vec::Vec::new();
        for h in heights {
            let n = (h as usize * self.row_len).min(words.len());
            let (w, rest_w) = core::mem::take(&mut words).split_at_mut(n);
            words = rest_w;
            let ns = n.min(stencil.len());
            let (st, rest_s) = core::mem::take(&mut stencil).split_at_mut(ns);
            stencil = rest_s;
            let np = (h as usize).min(pending.len());
            let (pd, rest_p) = core::mem::take(&mut pending).split_at_mut(np);
            pending = rest_p;
            out.push(DepthRows {
                format: self.format,
                row_len: self.row_len,
                samples: self.samples,
                words: w,
                stencil: st,
                clear: self.clear,
                pending: pd,
                written: 0,
            });
        }
        out
    }

    #[cfg(feature = "parallel")]
    /// Counts in the pending rows that bands split off this view wrote.
    pub(crate) fn add_written(&mut self, n: u32) {
        self.written += n;
    }

    #[cfg(feature = "parallel")]
    /// Pending rows written through this view.
    pub(crate) fn written(&self) -> u32 {
        self.written
    }
}

/// [`DepthStencil::with_rows`] of a plane if there is one.
pub(crate) fn with_rows_of<R>(ds: Option<&mut DepthStencil>, f: impl FnOnce(Option<&mut DepthRows<'_>>) -> R) -> R {
    match ds {
        Some(d) => d.with_rows(|r| f(Some(r))),
        None => f(None),
    }
}

/// What to do with a stencil value (GL 4.6 §17.3.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StencilOp {
    /// Keep the stored value.
    Keep,
    /// Set to 0.
    Zero,
    /// Set to the reference value.
    Replace,
    /// Add 1, clamped at 255.
    Incr,
    /// Add 1, wrapping 255 to 0.
    IncrWrap,
    /// Subtract 1, clamped at 0.
    Decr,
    /// Subtract 1, wrapping 0 to 255.
    DecrWrap,
    /// Bitwise invert.
    Invert,
}

impl StencilOp {
    /// All eight.
    pub const ALL: [StencilOp; 8] = [
        StencilOp::Keep,
        StencilOp::Zero,
        StencilOp::Replace,
        StencilOp::Incr,
        StencilOp::IncrWrap,
        StencilOp::Decr,
        StencilOp::DecrWrap,
        StencilOp::Invert,
    ];

    /// The new value (before the write mask) for stored `s` and reference `r`.
    #[inline]
    pub fn apply(self, s: u8, r: u8) -> u8 {
        match self {
            StencilOp::Keep => s,
            StencilOp::Zero => 0,
            StencilOp::Replace => r,
            StencilOp::Incr => s.saturating_add(1),
            StencilOp::IncrWrap => s.wrapping_add(1),
            StencilOp::Decr => s.saturating_sub(1),
            StencilOp::DecrWrap => s.wrapping_sub(1),
            StencilOp::Invert => !s,
        }
    }
}

/// The stencil state of one face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StencilFace {
    /// Passes if `(reference & read_mask) func (stored & read_mask)`.
    pub func: CompareFunc,
    /// The reference value.
    pub reference: u8,
    /// Mask applied to both sides of the compare.
    pub read_mask: u8,
    /// Bits of the stored value that the ops may change.
    pub write_mask: u8,
    /// Op when the stencil test fails.
    pub fail: StencilOp,
    /// Op when the stencil test passes and the depth test fails.
    pub depth_fail: StencilOp,
    /// Op when both pass (or depth testing is off).
    pub pass: StencilOp,
}

impl Default for StencilFace {
    fn default() -> Self {
        StencilFace {
            func: CompareFunc::Always,
            reference: 0,
            read_mask: 0xff,
            write_mask: 0xff,
            fail: StencilOp::Keep,
            depth_fail: StencilOp::Keep,
            pass: StencilOp::Keep,
        }
    }
}

impl StencilFace {
    /// The stencil test on a stored value.
    #[inline]
    pub fn test(&self, stored: u8) -> bool {
        self.func.test(self.reference & self.read_mask, stored & self.read_mask)
    }

    /// The stored value after `op`, through the write mask.
    #[inline]
    pub fn update(&self, stored: u8, op: StencilOp) -> u8 {
        let v = op.apply(stored, self.reference);
        (v & self.write_mask) | (stored & !self.write_mask)
    }
}

/// Two-sided stencil: separate state for front- and back-facing fragments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct StencilState {
    /// For front-facing fragments.
    pub front: StencilFace,
    /// For back-facing fragments.
    pub back: StencilFace,
}

impl StencilState {
    /// The same state for both faces.
    pub fn both(face: StencilFace) -> Self {
        StencilState {
            front: face,
            back: face,
        }
    }
}

/// The depth state.
///
/// ```
/// use rasterops::fragment::{draw_span, DepthFormat, DepthState, DepthStencil, FragmentState, Span};
/// use rasterops::{Format, Surface};
/// let mut fb = Surface::new(2, 1, Format::Rgba8888)?;
/// let mut ds = DepthStencil::new(2, 1, DepthFormat::D32F, false)?;
/// ds.clear_depth(1.0);
/// let state = FragmentState { depth: Some(DepthState::default()), ..Default::default() };
/// // Red at depth 0.5, then green behind it at 0.75: green fails `Less`.
/// draw_span(&mut fb, Some(&mut ds), &Span::new(0, 0, &[[255, 0, 0, 255]; 2]).with_depth(&[0.5; 2]), &state)?;
/// draw_span(&mut fb, Some(&mut ds), &Span::new(0, 0, &[[0, 255, 0, 255]; 2]).with_depth(&[0.75; 2]), &state)?;
/// assert_eq!(fb.bytes()[..4], [255, 0, 0, 255]);
/// # Ok::<(), rasterops::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DepthState {
    /// The compare function (`Less` by default, `Greater` for reversed-Z).
    pub func: CompareFunc,
    /// False makes depth read-only (a translucent pass drawn after the opaque one).
    pub write: bool,
}

impl Default for DepthState {
    fn default() -> Self {
        DepthState {
            func: CompareFunc::Less,
            write: true,
        }
    }
}
