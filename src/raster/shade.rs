//! Per-pixel shading helpers for fragment shaders: bump mapping from a
//! height map (Blinn's formula), tangent-space normal maps, and
//! Phong / Blinn-Phong lighting. Shaders call only what they need.

use super::math::{cross, dot, normalize};
use crate::texture::{Sampler, Texture};

/// Blinn's bump-mapped normal (1978): `N′ ≈ N + b_u (N × P_v) + b_v (P_u × N)`,
/// normalized, where `P_u`, `P_v` are the surface's partial derivatives and
/// `b_u`, `b_v` the height's. For `P_u`, `P_v` orthonormal with `N` this is
/// the exact normal of the displaced surface to first order.
pub fn bump_normal(n: [f32; 3], pu: [f32; 3], pv: [f32; 3], bu: f32, bv: f32) -> [f32; 3] {
    let a = cross(n, pv);
    let b = cross(pu, n);
    normalize([
        n[0] + bu * a[0] + bv * b[0],
        n[1] + bu * a[1] + bv * b[1],
        n[2] + bu * a[2] + bv * b[2],
    ])
}

/// `(∂h/∂u, ∂h/∂v)` of a height map (its red channel, 0..1, times `scale`)
/// at normalized `(u, v)`, by central differences one texel apart, per unit
/// of u and v.
pub fn height_gradient(height: &Texture, u: f32, v: f32, scale: f32, s: &Sampler) -> (f32, f32) {
    let (w, h) = height.size();
    let (du, dv) = (1.0 / w as f32, 1.0 / h as f32);
    let at = |u: f32, v: f32| height.sample_lod(u, v, 0.0, s)[0] * scale;
    (
        (at(u + du, v) - at(u - du, v)) / (2.0 * du),
        (at(u, v + dv) - at(u, v - dv)) / (2.0 * dv),
    )
}

/// A normal from a tangent-space normal map texel (RGB in [0, 1] encoding
/// `2c − 1`), with the surface's tangent, bitangent and normal.
pub fn normal_from_map(texel: [f32; 4], t: [f32; 3], b: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    let m = [2.0 * texel[0] - 1.0, 2.0 * texel[1] - 1.0, 2.0 * texel[2] - 1.0];
    normalize([
        t[0] * m[0] + b[0] * m[1] + n[0] * m[2],
        t[1] * m[0] + b[1] * m[1] + n[1] * m[2],
        t[2] * m[0] + b[2] * m[1] + n[2] * m[2],
    ])
}

/// A light and a material for [`phong`] and [`blinn_phong`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient coefficient.
    pub ambient: f32,
    /// Diffuse coefficient.
    pub diffuse: f32,
    /// Specular coefficient.
    pub specular: f32,
    /// Specular exponent.
    pub shininess: f32,
}

/// Phong: `ka + kd·max(0, N·L) + ks·max(0, R·V)^α` with `R = reflect(−L, N)`;
/// `n`, `l` (towards the light), `v` (towards the viewer) unit vectors.
pub fn phong(n: [f32; 3], l: [f32; 3], v: [f32; 3], m: &Material) -> f32 {
    let nl = dot(n, l);
    let r = crate::texture::reflect([-l[0], -l[1], -l[2]], n);
    let spec = if nl > 0.0 {
        crate::float::powf_by_squaring(dot(r, v).max(0.0), m.shininess)
    } else {
        0.0
    };
    m.ambient + m.diffuse * nl.max(0.0) + m.specular * spec
}

/// Blinn-Phong: as [`phong`] with `(N·H)^α`, `H = normalize(L + V)`.
pub fn blinn_phong(n: [f32; 3], l: [f32; 3], v: [f32; 3], m: &Material) -> f32 {
    let nl = dot(n, l);
    let hv = normalize([l[0] + v[0], l[1] + v[1], l[2] + v[2]]);
    let spec = if nl > 0.0 {
        crate::float::powf_by_squaring(dot(n, hv).max(0.0), m.shininess)
    } else {
        0.0
    };
    m.ambient + m.diffuse * nl.max(0.0) + m.specular * spec
}
