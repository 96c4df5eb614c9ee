//! Format conversion of rows, through straight `0xAARRGGBB` (the pixman
//! way: fetch to one wide format, store from it). The functions are chosen
//! once per call from the runtime formats; each loop is specialised for its
//! format by the compiler.

use crate::format::{self as f, Pixel};
use crate::packed;
use crate::{Error, Format};

/// Reads `n` pixels (the first at stream bit `phase` of `src`) as ARGB.
pub(crate) type Decode = fn(src: &[u8], phase: usize, out: &mut [u32], palette: &[u32]);
/// Writes ARGB pixels into `out`, the first at stream bit `phase`.
pub(crate) type Encode = fn(argb: &[u32], out: &mut [u8], phase: usize);

fn decode_bytes<P: Pixel>(src: &[u8], _phase: usize, out: &mut [u32], _palette: &[u32]) {
    let n = core::mem::size_of::<P>();
    for (o, c) in out.iter_mut().zip(src.chunks_exact(n)) {
        *o = P::FORMAT.to_argb(P::FORMAT.load_exact(c));
    }
}

fn encode_bytes<P: Pixel>(argb: &[u32], out: &mut [u8], _phase: usize) {
    let n = core::mem::size_of::<P>();
    for (c, &v) in out.chunks_exact_mut(n).zip(argb) {
        P::FORMAT.store_exact(P::FORMAT.from_argb(v).unwrap_or(0), c);
    }
}

fn decode_index8(src: &[u8], _phase: usize, out: &mut [u32], palette: &[u32]) {
    for (o, &i) in out.iter_mut().zip(src) {
        *o = palette.get(i as usize).copied().unwrap_or(0xff00_0000);
    }
}

fn decode_packed<F: f::PixelFormat>(src: &[u8], phase: usize, out: &mut [u32], palette: &[u32]) {
    for (i, o) in out.iter_mut().enumerate() {
        let idx = packed::get(F::FORMAT, src, phase as u8, i);
        *o = palette.get(idx as usize).copied().unwrap_or(0xff00_0000);
    }
}

/// The decoder for `format`.
pub(crate) fn decoder(format: Format) -> Decode {
    match format {
        Format::Index1Msb => decode_packed::<f::Index1Msb>,
        Format::Index1Lsb => decode_packed::<f::Index1Lsb>,
        Format::Index2Msb => decode_packed::<f::Index2Msb>,
        Format::Index2Lsb => decode_packed::<f::Index2Lsb>,
        Format::Index4Msb => decode_packed::<f::Index4Msb>,
        Format::Index4Lsb => decode_packed::<f::Index4Lsb>,
        Format::Index8 => decode_index8,
        Format::Rgb565Le => decode_bytes::<f::Rgb565Le>,
        Format::Rgb565Be => decode_bytes::<f::Rgb565Be>,
        Format::Xrgb1555Le => decode_bytes::<f::Xrgb1555Le>,
        Format::Xrgb1555Be => decode_bytes::<f::Xrgb1555Be>,
        Format::Rgb888 => decode_bytes::<f::Rgb888>,
        Format::Xrgb8888 => decode_bytes::<f::Xrgb8888>,
        Format::Argb8888 => decode_bytes::<f::Argb8888>,
        Format::Bgra8888 => decode_bytes::<f::Bgra8888>,
        Format::Rgba8888 => decode_bytes::<f::Rgba8888>,
        Format::Rgba8888Premul => decode_bytes::<f::Rgba8888Premul>,
    }
}

/// The encoder for a direct-colour `format`.
pub(crate) fn encoder(format: Format) -> Result<Encode, Error> {
    Ok(match format {
        Format::Rgb565Le => encode_bytes::<f::Rgb565Le>,
        Format::Rgb565Be => encode_bytes::<f::Rgb565Be>,
        Format::Xrgb1555Le => encode_bytes::<f::Xrgb1555Le>,
        Format::Xrgb1555Be => encode_bytes::<f::Xrgb1555Be>,
        Format::Rgb888 => encode_bytes::<f::Rgb888>,
        Format::Xrgb8888 => encode_bytes::<f::Xrgb8888>,
        Format::Argb8888 => encode_bytes::<f::Argb8888>,
        Format::Bgra8888 => encode_bytes::<f::Bgra8888>,
        Format::Rgba8888 => encode_bytes::<f::Rgba8888>,
        Format::Rgba8888Premul => encode_bytes::<f::Rgba8888Premul>,
        _ => return Err(Error::UnsupportedConversion),
    })
}

/// Copies `n` indices from one indexed format to another, each masked to
/// the destination's width.
pub(crate) fn reindex(sf: Format, src: &[u8], sphase: usize, df: Format, out: &mut [u8], dphase: usize, n: usize) {
    let m = df.value_mask();
    for i in 0..n {
        let v = packed::get(sf, src, sphase as u8, i) & m;
        packed::set(df, out, dphase as u8, i, v);
    }
}

/// Where a 32-bit, 8-bit-channel format keeps R, G, B and A (byte index,
/// `NONE` for an X byte) and whether its colour is premultiplied.
fn byte_channels(f: Format) -> Option<([u8; 4], bool)> {
    Some(match f {
        Format::Xrgb8888 => ([2, 1, 0, NONE], false),
        Format::Argb8888 => ([2, 1, 0, 3], false),
        Format::Bgra8888 => ([1, 2, 3, 0], false),
        Format::Rgba8888 => ([0, 1, 2, 3], false),
        Format::Rgba8888Premul => ([0, 1, 2, 3], true),
        _ => return None,
    })
}

const NONE: u8 = 4;

/// When converting `src` to `dst` moves whole bytes only: for each
/// destination byte, the source byte it copies, or 4 for a constant 0xFF
/// (an X byte, or the alpha of a source without one). That holds between
/// the 32-bit formats whose alpha means the same (both straight, or the
/// source opaque, where premultiplying changes nothing); `None` otherwise.
pub(crate) fn byte_permutation(src: Format, dst: Format) -> Option<[u8; 4]> {
    let (sc, sp) = byte_channels(src)?;
    let (dc, dp) = byte_channels(dst)?;
    if sp != dp && sc[3] != NONE {
        return None;
    }
    let mut t = [NONE; 4];
    for c in 0..4 {
        if dc[c] != NONE {
            t[dc[c] as usize] = sc[c];
        }
    }
    Some(t)
}
