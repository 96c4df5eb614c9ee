//! The scene suite of the speed-against-accuracy chart (issue 5), shared
//! by examples/speed_vs_accuracy.rs and tests/suite/auto.rs: each scene a mesh
//! and the analytic texture coordinate where a window ray meets it.
#![allow(dead_code)]

use std::f64::consts::PI;

use rasterops::raster::{Mat4, Vertex};

/// Image size.
pub const W: u32 = 384;
/// Image size.
pub const H: u32 = 288;

/// The texture coordinate where the ray through a window point meets the
/// scene's surface.
pub type Hit = Box<dyn Fn(f64, f64) -> Option<(f64, f64)>>;

pub struct Scene {
    pub name: &'static str,
    pub mesh: Vec<Vertex<2>>,
    /// Texture coordinate where the ray through window point (x, y) hits
    /// the surface, if it does.
    pub hit: Hit,
}

pub fn proj() -> Mat4 {
    Mat4::perspective(1.0, W as f32 / H as f32, 0.1, 500.0)
}

/// The eye-space ray through window point (x, y), shifted by `jitter`
/// pixels (for the temporal-flicker frame).
pub fn ray(x: f64, y: f64) -> [f64; 3] {
    let m = proj().0;
    let nx = x / W as f64 * 2.0 - 1.0;
    let ny = 1.0 - y / H as f64 * 2.0;
    [nx / m[0][0] as f64, ny / m[1][1] as f64, -1.0]
}

pub fn scenes(shift: f32) -> Vec<Scene> {
    // The camera shift moves the image by `shift` pixels to the right.
    let dx = shift as f64;
    let p = Mat4::translate([shift * 2.0 / W as f32, 0.0, 0.0]).mul(&proj());
    let v = |x: f32, y: f32, z: f32, u: f32, t: f32| Vertex::new(p.apply([x, y, z, 1.0]), [u, t]);
    let mut out = Vec::new();

    // 1. The floor receding to the horizon: y = −1.
    let (s, far) = (60.0f32, -200.0f32);
    // A grid, as a real floor mesh is: 24 columns, 48 rows growing with
    // distance, so that each triangle can be drawn with the model it needs.
    let (cols, rows) = (24usize, 48usize);
    let zg = |k: usize| -0.6 + (far as f64 + 0.6) * (k as f64 / rows as f64).powi(2);
    let xg = |j: usize| -s as f64 + 2.0 * s as f64 * j as f64 / cols as f64;
    let mut floor: Vec<Vertex<2>> = Vec::new();
    for k in 0..rows {
        for j in 0..cols {
            let g = |j: usize, k: usize| {
                let (x, z) = (xg(j) as f32, zg(k) as f32);
                v(x, -1.0, z, x / 2.0, z / 2.0)
            };
            let q = [g(j, k), g(j + 1, k), g(j + 1, k + 1), g(j, k + 1)];
            floor.extend_from_slice(&[q[0], q[1], q[2], q[0], q[2], q[3]]);
        }
    }
    out.push(Scene {
        name: "floor",
        mesh: floor,
        hit: Box::new(move |x, y| {
            let d = ray(x - dx, y);
            if d[1] >= 0.0 {
                return None;
            }
            let t = -1.0 / d[1];
            let (px, pz) = (d[0] * t, d[2] * t);
            (px.abs() <= 60.0 && (-200.0..=-0.6).contains(&pz)).then_some((px / 2.0, pz / 2.0))
        }),
    });

    // 2. A quad at a grazing angle: the plane through (0, 0, −3) whose
    // normal is 80° away from the view axis.
    let th = 80f64.to_radians();
    let (e1, e2, o) = ([1.0, 0.0, 0.0], [0.0, th.cos(), -th.sin()], [0.0, 0.0, -3.0]);
    let corner = |a: f64, b: f64| {
        [
            o[0] + a * e1[0] + b * e2[0],
            o[1] + a * e1[1] + b * e2[1],
            o[2] + a * e1[2] + b * e2[2],
        ]
    };
    let q = [(-3.0, -2.0), (3.0, -2.0), (3.0, 12.0), (-3.0, 12.0)];
    let grazing: Vec<Vertex<2>> = [0usize, 1, 2, 0, 2, 3]
        .iter()
        .map(|&i| {
            let c = corner(q[i].0, q[i].1);
            v(
                c[0] as f32,
                c[1] as f32,
                c[2] as f32,
                q[i].0 as f32 * 2.0,
                q[i].1 as f32 * 2.0,
            )
        })
        .collect();
    let n = [0.0, th.sin(), th.cos()];
    out.push(Scene {
        name: "grazing quad",
        mesh: grazing,
        hit: Box::new(move |x, y| {
            let d = ray(x - dx, y);
            let den = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
            if den.abs() < 1e-12 {
                return None;
            }
            let t = (o[0] * n[0] + o[1] * n[1] + o[2] * n[2]) / den;
            if t <= 0.0 {
                return None;
            }
            let hp = [d[0] * t - o[0], d[1] * t - o[1], d[2] * t - o[2]];
            let (a, b) = (
                hp[0] * e1[0] + hp[1] * e1[1] + hp[2] * e1[2],
                hp[0] * e2[0] + hp[1] * e2[1] + hp[2] * e2[2],
            );
            ((-3.0..=3.0).contains(&a) && (-2.0..=12.0).contains(&b)).then_some((a * 2.0, b * 2.0))
        }),
    });

    // 3. A tunnel: the cylinder x² + y² = 1 from z = −0.5 to −60, seen
    // from its axis: strong minification and anisotropy.
    let (seg, rings) = (48usize, 60usize);
    let zr = |k: usize| -0.5 - 59.5 * (k as f64 / rings as f64).powi(2);
    let mut tunnel = Vec::new();
    for k in 0..rings {
        for j in 0..seg {
            let a0 = j as f64 / seg as f64 * 2.0 * PI;
            let a1 = (j + 1) as f64 / seg as f64 * 2.0 * PI;
            let (z0, z1) = (zr(k), zr(k + 1));
            let pt = |a: f64, z: f64, u: f64| {
                v(
                    a.cos() as f32,
                    a.sin() as f32,
                    z as f32,
                    (u * 8.0) as f32,
                    (z / 2.0) as f32,
                )
            };
            let (u0, u1) = (j as f64 / seg as f64, (j + 1) as f64 / seg as f64);
            let quad = [pt(a0, z0, u0), pt(a1, z0, u1), pt(a1, z1, u1), pt(a0, z1, u0)];
            tunnel.extend_from_slice(&[quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]]);
        }
    }
    out.push(Scene {
        name: "tunnel",
        mesh: tunnel,
        hit: Box::new(move |x, y| {
            let d = ray(x - dx, y);
            let r2 = d[0] * d[0] + d[1] * d[1];
            if r2 < 1e-12 {
                return None;
            }
            let t = 1.0 / r2.sqrt();
            let (px, py, pz) = (d[0] * t, d[1] * t, d[2] * t);
            if !(-60.0..=-0.5).contains(&pz) {
                return None;
            }
            let a = py.atan2(px).rem_euclid(2.0 * PI);
            Some((a / (2.0 * PI) * 8.0, pz / 2.0))
        }),
    });

    // 4. A textured sphere of radius 1 at (0, 0, −3).
    let (sl, st) = (64usize, 32usize);
    let sp = |i: usize, j: usize| {
        let (u, t) = (i as f64 / sl as f64, j as f64 / st as f64);
        let (phi, the) = (u * 2.0 * PI, t * PI);
        let q = [the.sin() * phi.cos(), the.cos(), -3.0 - the.sin() * phi.sin()];
        v(
            q[0] as f32,
            q[1] as f32,
            q[2] as f32,
            (u * 4.0) as f32,
            (t * 2.0) as f32,
        )
    };
    let mut sphere = Vec::new();
    for j in 0..st {
        for i in 0..sl {
            let (a, b, c, d) = (sp(i, j), sp(i + 1, j), sp(i + 1, j + 1), sp(i, j + 1));
            sphere.extend_from_slice(&[a, d, c, a, c, b]);
        }
    }
    out.push(Scene {
        name: "sphere",
        mesh: sphere,
        hit: Box::new(move |x, y| {
            let d = ray(x - dx, y);
            let c = [0.0, 0.0, -3.0];
            let (a, b, cc) = (
                d[0] * d[0] + d[1] * d[1] + d[2] * d[2],
                -2.0 * (d[0] * c[0] + d[1] * c[1] + d[2] * c[2]),
                c[2] * c[2] - 1.0,
            );
            let disc = b * b - 4.0 * a * cc;
            if disc < 0.0 {
                return None;
            }
            let t = (-b - disc.sqrt()) / (2.0 * a);
            let q = [d[0] * t - c[0], d[1] * t - c[1], d[2] * t - c[2]];
            let phi = (-q[2]).atan2(q[0]).rem_euclid(2.0 * PI);
            let the = q[1].clamp(-1.0, 1.0).acos();
            Some((phi / (2.0 * PI) * 4.0, the / PI * 2.0))
        }),
    });
    out
}
