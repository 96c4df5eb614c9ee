//! The little linear algebra the 3D layer needs: column-major 4×4
//! matrices as OpenGL lays them out, and GL's projections.

pub use crate::float::{cos, sin, sqrt, tan};

/// A 4-vector.
pub type Vec4 = [f32; 4];

/// A 4×4 matrix, column-major (`m[col][row]`), as OpenGL stores it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat4(pub [[f32; 4]; 4]);

impl Mat4 {
    /// The identity.
    pub const IDENTITY: Mat4 = Mat4([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);

    /// `self · v`.
    pub fn apply(&self, v: Vec4) -> Vec4 {
        let m = &self.0;
        core::array::from_fn(|r| m[0][r] * v[0] + m[1][r] * v[1] + m[2][r] * v[2] + m[3][r] * v[3])
    }

    /// `self · other`.
    pub fn mul(&self, o: &Mat4) -> Mat4 {
        Mat4(core::array::from_fn(|c| self.apply(o.0[c])))
    }

    /// `glFrustum(l, r, b, t, n, f)`: the perspective projection,
    /// mapping the view frustum to the clip cube.
    pub fn frustum(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32) -> Mat4 {
        Mat4([
            [2.0 * n / (r - l), 0.0, 0.0, 0.0],
            [0.0, 2.0 * n / (t - b), 0.0, 0.0],
            [(r + l) / (r - l), (t + b) / (t - b), -(f + n) / (f - n), -1.0],
            [0.0, 0.0, -2.0 * f * n / (f - n), 0.0],
        ])
    }

    /// `gluPerspective(fovy, aspect, n, f)`, `fovy` in radians.
    pub fn perspective(fovy: f32, aspect: f32, n: f32, f: f32) -> Mat4 {
        let t = n * tan(fovy / 2.0);
        Mat4::frustum(-t * aspect, t * aspect, -t, t, n, f)
    }

    /// `glOrtho(l, r, b, t, n, f)`.
    pub fn ortho(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32) -> Mat4 {
        Mat4([
            [2.0 / (r - l), 0.0, 0.0, 0.0],
            [0.0, 2.0 / (t - b), 0.0, 0.0],
            [0.0, 0.0, -2.0 / (f - n), 0.0],
            [-(r + l) / (r - l), -(t + b) / (t - b), -(f + n) / (f - n), 1.0],
        ])
    }

    /// `gluLookAt`: the view matrix of an eye at `eye` looking at `at`.
    pub fn look_at(eye: [f32; 3], at: [f32; 3], up: [f32; 3]) -> Mat4 {
        let f = normalize(sub(at, eye));
        let s = normalize(cross(f, up));
        let u = cross(s, f);
        Mat4([
            [s[0], u[0], -f[0], 0.0],
            [s[1], u[1], -f[1], 0.0],
            [s[2], u[2], -f[2], 0.0],
            [-dot(s, eye), -dot(u, eye), dot(f, eye), 1.0],
        ])
    }

    /// A translation.
    pub fn translate(t: [f32; 3]) -> Mat4 {
        let mut m = Mat4::IDENTITY;
        m.0[3] = [t[0], t[1], t[2], 1.0];
        m
    }

    /// A rotation by `a` radians about a unit `axis`.
    pub fn rotate(a: f32, axis: [f32; 3]) -> Mat4 {
        let (s, c) = (sin(a), cos(a));
        let [x, y, z] = normalize(axis);
        let k = 1.0 - c;
        Mat4([
            [x * x * k + c, y * x * k + z * s, x * z * k - y * s, 0.0],
            [x * y * k - z * s, y * y * k + c, y * z * k + x * s, 0.0],
            [x * z * k + y * s, y * z * k - x * s, z * z * k + c, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ])
    }
}

/// `a − b`.
pub fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// `a · b`.
pub fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// `a × b`.
pub fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// `a / |a|` (zero stays zero).
pub fn normalize(a: [f32; 3]) -> [f32; 3] {
    let l = sqrt(dot(a, a));
    if l > 0.0 {
        [a[0] / l, a[1] / l, a[2] / l]
    } else {
        a
    }
}
