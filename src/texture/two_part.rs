//! Two-part mapping (Bier and Sloan, 1986): a texture is first mapped onto a simple
//! intermediate surface (cylinder, sphere, box), which is then mapped onto
//! the object by projecting each object point (or its normal) onto it.
//! Each function takes a point relative to the surface's centre and
//! returns (s, t) in [0, 1].

use core::f64::consts::PI;

use crate::float::{acos, atan2, sqrt64};

/// A cylinder about the y axis from `y0` to `y1`: `s` the angle round the
/// axis (0 at +x, increasing towards −z), `t` the height.
pub fn cylinder_map(p: [f32; 3], y0: f32, y1: f32) -> (f32, f32) {
    let a = atan2(-(p[2] as f64), p[0] as f64);
    let s = wrap01(a / (2.0 * PI));
    let t = if y1 != y0 {
        ((p[1] - y0) / (y1 - y0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (s as f32, t)
}

/// A sphere: `s` the longitude as for the cylinder, `t` the colatitude
/// from +y (0) to −y (1).
pub fn sphere_map_uv(p: [f32; 3]) -> (f32, f32) {
    let (x, y, z) = (p[0] as f64, p[1] as f64, p[2] as f64);
    let r = sqrt64(x * x + y * y + z * z);
    if r == 0.0 {
        return (0.0, 0.0);
    }
    let s = wrap01(atan2(-z, x) / (2.0 * PI));
    let t = acos((y / r).clamp(-1.0, 1.0)) / PI;
    (s as f32, t as f32)
}

/// A box: the face the major axis selects (as a cube map does) and the
/// planar projection onto it; returns the face index (0..6: +x, −x, +y,
/// −y, +z, −z) with (s, t).
pub fn box_map(p: [f32; 3]) -> Option<(usize, f32, f32)> {
    super::cube_face(p).map(|(f, s, t)| (f as usize, s, t))
}

/// `x mod 1` into [0, 1), for |x| ≤ 1.
fn wrap01(x: f64) -> f64 {
    if x < 0.0 {
        x + 1.0
    } else {
        x
    }
}
