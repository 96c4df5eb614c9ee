//! Environment mapping: cube maps indexed by a direction (GL's face
//! table), sphere maps (GL's texgen, and the same map in a z-forward eye space), reflection.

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
    let face = if az >= ax && az >= ay {
        if az == 0.0 {
            return None;
        }
        if z >= 0.0 {
            CubeFace::PosZ
        } else {
            CubeFace::NegZ
        }
    } else if ay >= ax {
        if y >= 0.0 {
            CubeFace::PosY
        } else {
            CubeFace::NegY
        }
    } else if x >= 0.0 {
        CubeFace::PosX
    } else {
        CubeFace::NegX
    };
    let [sc, tc, ma] = face_coords(face, d);
    Some((face, 0.5 * sc / ma + 0.5, 0.5 * tc / ma + 0.5))
}

/// The face table's `(s_c, t_c, m_a)` of a vector, for a given face, with
/// `m_a` the major coordinate signed so that it is positive on that face
/// (GL 4.6 Table 8.19). The table is linear, so it also maps a derivative
/// of the direction to the derivative of the three.
fn face_coords(face: CubeFace, d: [f32; 3]) -> [f32; 3] {
    let [x, y, z] = d;
    match face {
        CubeFace::PosX => [-z, -y, x],
        CubeFace::NegX => [z, -y, -x],
        CubeFace::PosY => [x, z, y],
        CubeFace::NegY => [x, -z, -y],
        CubeFace::PosZ => [x, -y, z],
        CubeFace::NegZ => [-x, -y, -z],
    }
}

/// The derivatives of the face coordinates `(s, t)` along a derivative
/// `dd` of the direction `d` (GL 4.6 §8.13.4, Vulkan "Cube Map Derivative
/// Calculation"): the quotient rule on `s = ½·s_c/|m_a| + ½`,
/// `∂s = ½·(∂s_c·|m_a| − s_c·∂|m_a|)/m_a²`, and the same for t. On the
/// selected face `m_a` is positive and at least as large as the other two,
/// so the division is safe for every direction [`cube_face`] accepts.
fn face_st_derivative(face: CubeFace, d: [f32; 3], dd: [f32; 3]) -> (f32, f32) {
    let [sc, tc, ma] = face_coords(face, d);
    let [dsc, dtc, dma] = face_coords(face, dd);
    let q = 0.5 / (ma * ma);
    (q * (dsc * ma - sc * dma), q * (dtc * ma - tc * dma))
}

/// A cube map: six square textures in [`CubeFace`] order.
#[derive(Clone, Debug)]
pub struct CubeMap {
    /// The faces, +x, −x, +y, −y, +z, −z.
    pub faces: [Texture; 6],
}

impl CubeMap {
    /// Samples the face a direction selects at level-of-detail `lambda`.
    ///
    /// Each face is filtered on its own, clamped at its edges, unless the
    /// sampler asks for [`Sampler::seamless_cube`]: then a bilinear
    /// footprint that reaches past an edge takes its outside texels from
    /// the adjacent face (GL 4.6 §8.13.1 with `TEXTURE_CUBE_MAP_SEAMLESS`,
    /// Vulkan's cube map edge handling): the texel whose centre direction
    /// continues the face's grid across the edge. Where the footprint
    /// leaves the face across a corner, the missing texel is the average
    /// of the three texels that meet there (Vulkan's rule; GL leaves the
    /// corner to the implementation). Nearest filtering never leaves the
    /// face, so it is the same in both modes.
    ///
    /// ```
    /// use rasterops::texture::{CubeMap, Sampler, Texture};
    /// // Six 4x4 faces of one grey level each: 0, 50, 100, ... 250.
    /// let faces = core::array::from_fn(|f| Texture::from_texels(4, 4, vec![[50 * f as u8; 4]; 16]).unwrap());
    /// let cube = CubeMap { faces };
    /// let seamless = Sampler { seamless_cube: true, ..Sampler::default() };
    /// // Exactly on the edge between +x (0) and +z (200): their average.
    /// let d = [1.0, 0.0, 1.0 - 1e-6];
    /// assert!((cube.sample(d, 0.0, &seamless)[0] - 100.0 / 255.0).abs() < 1e-3);
    /// // Clamped, +x alone.
    /// assert_eq!(cube.sample(d, 0.0, &Sampler::default())[0], 0.0);
    /// ```
    pub fn sample(&self, d: [f32; 3], lambda: f32, s: &Sampler) -> [f32; 4] {
        let Some((f, u, v)) = cube_face(d) else {
            return s.border;
        };
        let face = &self.faces[f as usize];
        let clamp = Sampler {
            wrap_s: super::Wrap::ClampToEdge,
            wrap_t: super::Wrap::ClampToEdge,
            ..*s
        };
        if !s.seamless_cube {
            return face.sample_lod(u, v, lambda, &clamp);
        }
        face.mip_filtered(lambda, s, |l, linear| {
            if linear {
                self.seamless_bilinear(f, l, u, v)
            } else {
                face.nearest(l, u, v, &clamp)
            }
        })
    }

    /// [`CubeMap::sample`] in RGBA8: the selected face through the
    /// fixed-point span sampler (clamped at its edges), or, seamless, the
    /// float sample rounded. A zero or non-finite direction reads the
    /// border colour.
    pub fn sample_rgba8(&self, d: [f32; 3], lambda: f32, s: &Sampler) -> [u8; 4] {
        let Some((f, u, v)) = cube_face(d) else {
            return super::to_rgba8(s.border);
        };
        if s.seamless_cube {
            return super::to_rgba8(self.sample(d, lambda, s));
        }
        let clamp = Sampler {
            wrap_s: super::Wrap::ClampToEdge,
            wrap_t: super::Wrap::ClampToEdge,
            ..*s
        };
        self.faces[f as usize].sample_lod_rgba8(u, v, lambda, &clamp)
    }

    /// Bilinear at `(u, v)` on level `l` of face `f`, the footprint's
    /// texels outside the face read across its edges.
    fn seamless_bilinear(&self, f: CubeFace, l: usize, u: f32, v: f32) -> [f32; 4] {
        let lv = &self.faces[f as usize].levels[l];
        let (w, h) = (lv.width as i64, lv.height as i64);
        // (u, v) are in [0, 1], so the texel indices are small.
        let (x, y) = (u * lv.width as f32 - 0.5, v * lv.height as f32 - 0.5);
        let (x0, y0) = (crate::float::floorf(x), crate::float::floorf(y));
        let (a, b) = (x - x0, y - y0);
        let (i, j) = (x0 as i64, y0 as i64);
        let texel = |i: i64, j: i64| -> [f32; 4] {
            let (out_i, out_j) = (!(0..w).contains(&i), !(0..h).contains(&j));
            let (ci, cj) = (i.clamp(0, w - 1), j.clamp(0, h - 1));
            match (out_i, out_j) {
                (false, false) => super::texel_f32(lv.at(ci as u32, cj as u32)),
                (true, true) => {
                    let t = [
                        super::texel_f32(lv.at(ci as u32, cj as u32)),
                        self.across(f, l, i, cj, w, h),
                        self.across(f, l, ci, j, w, h),
                    ];
                    core::array::from_fn(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0)
                }
                _ => self.across(f, l, i, j, w, h),
            }
        };
        super::bilerp(
            [texel(i, j), texel(i + 1, j), texel(i, j + 1), texel(i + 1, j + 1)],
            a,
            b,
        )
    }

    /// The texel of level `l` that continues face `f`'s `w × h` grid at
    /// `(i, j)`, one step outside it: the texel of the face that the
    /// direction of `(i, j)`'s centre selects.
    fn across(&self, f: CubeFace, l: usize, i: i64, j: i64, w: i64, h: i64) -> [f32; 4] {
        let sc = (2 * i + 1) as f32 / w as f32 - 1.0;
        let tc = (2 * j + 1) as f32 / h as f32 - 1.0;
        let Some((g, u, v)) = cube_face(face_direction(f, sc, tc)) else {
            return [0.0; 4];
        };
        let face = &self.faces[g as usize];
        let lv = &face.levels[l.min(face.levels.len() - 1)];
        let at = |c: f32, n: u32| (crate::float::floorf(c * n as f32) as i64).clamp(0, n as i64 - 1) as u32;
        super::texel_f32(lv.at(at(u, lv.width), at(v, lv.height)))
    }
}

/// The direction whose face-table coordinates on `face` are `(s_c, t_c)`
/// with `m_a = 1`: [`face_coords`] inverted.
fn face_direction(face: CubeFace, sc: f32, tc: f32) -> [f32; 3] {
    match face {
        CubeFace::PosX => [1.0, -tc, -sc],
        CubeFace::NegX => [-1.0, -tc, sc],
        CubeFace::PosY => [sc, 1.0, tc],
        CubeFace::NegY => [sc, -1.0, -tc],
        CubeFace::PosZ => [sc, -tc, 1.0],
        CubeFace::NegZ => [-sc, -tc, -1.0],
    }
}

impl CubeMap {
    /// Samples with the LOD from the screen-space derivatives of the
    /// direction (`textureGrad` on a cube): the derivatives of (s, t) on
    /// the selected face are the analytic ones of GL and Vulkan (the
    /// projection differentiated at `d`, not a difference of two
    /// projections), so a derivative that would cross the face's plane
    /// still gives a finite LOD.
    pub fn sample_grad(&self, d: [f32; 3], ddx: [f32; 3], ddy: [f32; 3], s: &Sampler) -> [f32; 4] {
        let Some((f, _, _)) = cube_face(d) else {
            return s.border;
        };
        let (dudx, dvdx) = face_st_derivative(f, d, ddx);
        let (dudy, dvdy) = face_st_derivative(f, d, ddy);
        let lambda = self.faces[f as usize].lod(dudx, dvdx, dudy, dvdy, s);
        self.sample(d, lambda, s)
    }
}

/// `reflect(I, N) = I − 2 (N·I) N` (GLSL), N unit length.
pub fn reflect(i: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    let d = 2.0 * (n[0] * i[0] + n[1] * i[1] + n[2] * i[2]);
    [i[0] - d * n[0], i[1] - d * n[1], i[2] - d * n[2]]
}

/// GL's `REFLECTION_MAP` texgen, the cube-map direction of a vertex: `u`
/// the vector from the eye to the point in eye space (normalized here),
/// `n` the unit eye-space normal: `r = u − 2n(n·u)`. A point at the eye
/// gives `[0, 0, 0]`, which a cube map reads as its border.
///
/// ```
/// use rasterops::texture::reflection_map;
/// // Looking down −z at a mirror facing the viewer: straight back.
/// assert_eq!(reflection_map([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]), [0.0, 0.0, 1.0]);
/// ```
pub fn reflection_map(u: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    let len = crate::float::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    // Zero, or NaN from a non-finite input.
    if len.is_nan() || len == 0.0 {
        return [0.0; 3];
    }
    reflect(u.map(|c| c / len), n)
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

/// The sphere map, written for a z-forward eye space: `r = −e′ + 2(n′·e′)n′`,
/// `m = √(r_x² + r_y² + (r_z − 1)²)`, `(s, t) = (r_x/2m + ½, r_y/2m + ½)`,
/// with `e′` the unit vector from the point to the eye and `n′` the
/// normal, both in an eye space whose z points into the scene (the
/// DirectX-style frame: GL's z negated).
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
