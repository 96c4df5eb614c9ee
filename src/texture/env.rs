//! Environment mapping: cube maps indexed by a direction (GL's face
//! table), sphere maps (GL's texgen and the lecture's formula), reflection.

use super::{Sampler, Texture};

/// The six faces, in GL's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CubeFace {
    /// `GL_TEXTURE_CUBE_MAP_POSITIVE_X`.
    PosX,
    /// `..._NEGATIVE_X`.
    NegX,
    /// `..._POSITIVE_Y`.
    PosY,
    /// `..._NEGATIVE_Y`.
    NegY,
    /// `..._POSITIVE_Z`.
    PosZ,
    /// `..._NEGATIVE_Z`.
    NegZ,
}

/// The face a direction selects and its `(s, t)` in [0, 1] (GL 4.6 Table
/// 8.19): the major axis is the largest |component|, ties going to z over
/// y over x; then `s = ½·sc/|ma| + ½`, `t = ½·tc/|ma| + ½`. `None` for a
/// zero or non-finite direction.
pub fn cube_face(d: [f32; 3]) -> Option<(CubeFace, f32, f32)> {
    let [x, y, z] = d;
    if !(x.is_finite() && y.is_finite() && z.is_finite()) {
        return None;
    }
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    let (face, sc, tc, ma) = if az >= ax && az >= ay {
        if az == 0.0 {
            return None;
        }
        if z >= 0.0 {
            (CubeFace::PosZ, x, -y, az)
        } else {
            (CubeFace::NegZ, -x, -y, az)
        }
    } else if ay >= ax {
        if y >= 0.0 {
            (CubeFace::PosY, x, z, ay)
        } else {
            (CubeFace::NegY, x, -z, ay)
        }
    } else if x >= 0.0 {
        (CubeFace::PosX, -z, -y, ax)
    } else {
        (CubeFace::NegX, z, -y, ax)
    };
    Some((face, 0.5 * sc / ma + 0.5, 0.5 * tc / ma + 0.5))
}

/// `(s, t)` of a direction on a given face (its table row, whatever the
/// major axis), for derivatives across one face.
fn face_st(face: CubeFace, d: [f32; 3]) -> (f32, f32) {
    let [x, y, z] = d;
    let (sc, tc, ma) = match face {
        CubeFace::PosX => (-z, -y, x),
        CubeFace::NegX => (z, -y, -x),
        CubeFace::PosY => (x, z, y),
        CubeFace::NegY => (x, -z, -y),
        CubeFace::PosZ => (x, -y, z),
        CubeFace::NegZ => (-x, -y, -z),
    };
    let ma = if ma.abs() < 1e-30 { 1e-30 } else { ma.abs() };
    (0.5 * sc / ma + 0.5, 0.5 * tc / ma + 0.5)
}

/// A cube map: six square textures in [`CubeFace`] order.
#[derive(Clone, Debug)]
pub struct CubeMap {
    /// The faces, +x, −x, +y, −y, +z, −z.
    pub faces: [Texture; 6],
}

impl CubeMap {
    /// Samples the face a direction selects at level-of-detail `lambda`
    /// (each face filtered on its own, clamped at its edges: seams between
    /// faces are not filtered across, as with GL's non-seamless cube maps).
    pub fn sample(&self, d: [f32; 3], lambda: f32, s: &Sampler) -> [f32; 4] {
        match cube_face(d) {
            Some((f, u, v)) => {
                let clamp = Sampler {
                    wrap_s: super::Wrap::ClampToEdge,
                    wrap_t: super::Wrap::ClampToEdge,
                    ..*s
                };
                self.faces[f as usize].sample_lod(u, v, lambda, &clamp)
            }
            None => s.border,
        }
    }
}

impl CubeMap {
    /// Samples with the LOD from the screen-space derivatives of the
    /// direction (`textureGrad` on a cube): the derivatives of (s, t) are
    /// taken on the selected face.
    pub fn sample_grad(&self, d: [f32; 3], ddx: [f32; 3], ddy: [f32; 3], s: &Sampler) -> [f32; 4] {
        let Some((f, u, v)) = cube_face(d) else {
            return s.border;
        };
        let add = |a: [f32; 3], b: [f32; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
        let (ux, vx) = face_st(f, add(d, ddx));
        let (uy, vy) = face_st(f, add(d, ddy));
        let tex = &self.faces[f as usize];
        let lambda = tex.lod(ux - u, vx - v, uy - u, vy - v, s);
        self.sample(d, lambda, s)
    }
}

/// `reflect(I, N) = I − 2 (N·I) N` (GLSL), N unit length.
pub fn reflect(i: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    let d = 2.0 * (n[0] * i[0] + n[1] * i[1] + n[2] * i[2]);
    [i[0] - d * n[0], i[1] - d * n[1], i[2] - d * n[2]]
}

/// GL's sphere-map texgen: `u` the unit vector from the eye to the point,
/// `n` the unit normal, both in GL eye space (looking down −z):
/// `r = u − 2n(n·u)`, `m = 2√(r_x² + r_y² + (r_z + 1)²)`,
/// `(s, t) = (r_x/m + ½, r_y/m + ½)`.
pub fn sphere_map_gl(u: [f32; 3], n: [f32; 3]) -> (f32, f32) {
    let r = reflect(u, n);
    let m = 2.0 * crate::float::sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] + 1.0) * (r[2] + 1.0));
    if m == 0.0 {
        return (0.5, 0.5);
    }
    (r[0] / m + 0.5, r[1] / m + 0.5)
}

/// The lecture's sphere map: `r = −e′ + 2(n′·e′)n′`,
/// `m = √(r_x² + r_y² + (r_z − 1)²)`, `(s, t) = (r_x/2m + ½, r_y/2m + ½)`,
/// with `e′` the unit vector from the point to the eye and `n′` the
/// normal, both in an eye space whose z points into the scene (the
/// DirectX-style frame the lecture's samples come from: GL's z negated).
/// It names the same texel as [`sphere_map_gl`] for the same direction.
pub fn sphere_map_lecture(e: [f32; 3], n: [f32; 3]) -> (f32, f32) {
    let d = 2.0 * (n[0] * e[0] + n[1] * e[1] + n[2] * e[2]);
    let r = [-e[0] + d * n[0], -e[1] + d * n[1], -e[2] + d * n[2]];
    let m = crate::float::sqrt(r[0] * r[0] + r[1] * r[1] + (r[2] - 1.0) * (r[2] - 1.0));
    if m == 0.0 {
        return (0.5, 0.5);
    }
    (r[0] / (2.0 * m) + 0.5, r[1] / (2.0 * m) + 0.5)
}
