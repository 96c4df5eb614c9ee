//! Clipping in homogeneous clip space (Sutherland–Hodgman): against the
//! near and far planes (`−w ≤ z ≤ w`), `w > 0`, and a guard band in x and y
//! wide enough that every pixel of the viewport is inside, narrow enough
//! that fixed-point edge functions cannot overflow. A triangle behind the
//! eye never wraps around the screen.

use alloc::vec::Vec;

use super::{Vertex, Viewport};

/// Window coordinates stay within ±2^20 pixels, so that fixed-point edge
/// products fit in i64 at 8 sub-pixel bits (see `setup.rs`).
pub(crate) const MAX_WINDOW: f32 = (1 << 20) as f32;

/// The guard-band factor G: clip at `|x| ≤ G·w`, `|y| ≤ G·w`.
pub(crate) fn guard_band(vp: &Viewport) -> f32 {
    let half = (vp.width.abs().max(vp.height.abs()) / 2.0).max(1.0);
    let off = vp.x.abs().max(vp.y.abs());
    ((MAX_WINDOW - off) / half / 2.0).max(1.0)
}

/// A plane `a·x + b·y + c·z + d·w ≥ 0`.
type Plane = [f32; 4];

fn dist<const N: usize>(p: &Plane, v: &Vertex<N>) -> f32 {
    let q = v.position;
    p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]
}

/// The point where the edge between `a` and `b` (at signed distances
/// `da`, `db` from the plane, of opposite signs) meets the plane.
///
/// Computed in f64 from the end nearer the plane, so that t ≤ ½: from the
/// far end t rounds to 1 in f32 where one end is many orders of magnitude
/// farther out (a vertex at x = −10^38), and `a + (b − a)·t` cancels to
/// nothing, a point nowhere near the plane, which folds the clipped
/// polygon over itself (two fan triangles then shade the same pixels).
/// Which end is nearer depends only on the two vertices, not on their
/// order, so that the two triangles sharing an edge get the same point,
/// bit for bit (ties go to the smaller position bits).
fn cut<const N: usize>(a: &Vertex<N>, da: f32, b: &Vertex<N>, db: f32) -> Vertex<N> {
    let key = |v: &Vertex<N>| v.position.map(f32::to_bits);
    let a_first = match da.abs().partial_cmp(&db.abs()) {
        Some(core::cmp::Ordering::Less) => true,
        Some(core::cmp::Ordering::Greater) => false,
        _ => key(a) <= key(b),
    };
    let ((p, dp), (q, dq)) = if a_first {
        ((a, da), (b, db))
    } else {
        ((b, db), (a, da))
    };
    let t = dp as f64 / (dp as f64 - dq as f64);
    let lerp = |x: f32, y: f32| (x as f64 + (y as f64 - x as f64) * t) as f32;
    Vertex {
        position: core::array::from_fn(|i| lerp(p.position[i], q.position[i])),
        varyings: core::array::from_fn(|i| lerp(p.varyings[i], q.varyings[i])),
    }
}

const W_EPS: f32 = 1e-6;

/// The clip planes for a guard-band factor `g`.
fn planes(g: f32) -> [Plane; 7] {
    [
        [0.0, 0.0, 1.0, 1.0],  // z ≥ −w (near)
        [0.0, 0.0, -1.0, 1.0], // z ≤ w (far)
        [0.0, 0.0, 0.0, 1.0],  // w > 0 (with the ε below)
        [1.0, 0.0, 0.0, g],    // x ≥ −G·w
        [-1.0, 0.0, 0.0, g],   // x ≤ G·w
        [0.0, 1.0, 0.0, g],    // y ≥ −G·w
        [0.0, -1.0, 0.0, g],   // y ≤ G·w
    ]
}

fn finite<const N: usize>(t: &[Vertex<N>; 3]) -> bool {
    t.iter().all(finite_vertex)
}

/// Every coordinate and varying of `v` finite (without a branch a value).
#[inline(always)]
fn finite_vertex<const N: usize>(v: &Vertex<N>) -> bool {
    let [x, y, z, w] = v.position;
    v.varyings
        .iter()
        .fold(x.is_finite() & y.is_finite() & z.is_finite() & w.is_finite(), |f, c| {
            f & c.is_finite()
        })
}

/// True when clipping would return `t` itself: finite, and every vertex
/// inside every plane (the common case, decided without allocating).
pub(crate) fn trivially_inside<const N: usize>(t: &[Vertex<N>; 3], g: f32) -> bool {
    // `dist` to each of `planes(g)`, written out: with coefficients ±1 and
    // 0 the dot products are these sums, bit for bit (finite inputs).
    // Lane i of `t ± p` is the pair of planes of coordinate i (x, y
    // against G·w, z against w); lane 3 is 2w and w − w, which is 0 only
    // for a finite w, and an infinite or NaN x, y or z fails its own
    // lane: so the position needs no finiteness test of its own. Four
    // lanes of one form, folded without a branch, compile to vector code.
    t.iter().fold(true, |inside, v| {
        let p = v.position;
        let gw = g * p[3];
        let t = [gw, gw, p[3], p[3]];
        let planes = (0..4).fold(true, |ok, i| ok & (t[i] + p[i] >= 0.0) & (t[i] - p[i] >= 0.0));
        inside & planes & (p[3] >= W_EPS) & v.varyings.iter().fold(true, |f, c| f & c.is_finite())
    })
}

/// The triangles left of `t` after clipping (a fan of the clipped
/// polygon); empty when it is wholly outside or has non-finite data.
pub(crate) fn clip_triangle<const N: usize>(t: [Vertex<N>; 3], g: f32) -> Vec<[Vertex<N>; 3]> {
    if !finite(&t) {
        return Vec::new();
    }
    if trivially_inside(&t, g) {
        return alloc::vec![t];
    }
    let planes = planes(g);
    let mut poly: Vec<Vertex<N>> = t.to_vec();
    for (i, p) in planes.iter().enumerate() {
        let bias = if i == 2 { W_EPS } else { 0.0 };
        let mut out = Vec::with_capacity(poly.len() + 1);
        for k in 0..poly.len() {
            let (a, b) = (&poly[k], &poly[(k + 1) % poly.len()]);
            let (da, db) = (dist(p, a) - bias, dist(p, b) - bias);
            if da >= 0.0 {
                out.push(*a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                out.push(cut(a, da, b, db));
            }
        }
        poly = out;
        if poly.len() < 3 {
            return Vec::new();
        }
    }
    (1..poly.len() - 1).map(|k| [poly[0], poly[k], poly[k + 1]]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The written-out test against every plane's `dist`, on vertices at,
    /// just inside and just outside each plane (and at signed zeros).
    #[test]
    fn trivially_inside_is_every_plane_dist() {
        let mut next = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15u64);
        let g = 3.0f32;
        let near = |v: f32, k: u64| match k % 4 {
            0 => v,
            1 => f32::from_bits(v.to_bits().wrapping_add(1)),
            2 => f32::from_bits(v.to_bits().wrapping_sub(1)),
            _ => -v,
        };
        let (mut inside, mut outside) = (0, 0);
        for _ in 0..200_000 {
            let w = [1.0, 0.5, W_EPS, 0.0, -0.0, -1.0, 1e-7][(next() % 7) as usize];
            let w = near(w, next());
            let edge = |k: u64| match k % 5 {
                0 => g * w,
                1 => -g * w,
                2 => w,
                3 => -w,
                _ => 0.0,
            };
            let p = [
                near(edge(next()), next()),
                near(edge(next()), next()),
                near(edge(next()), next()),
                w,
            ];
            let mut v = Vertex::<0>::new(p, []);
            // Now and then a coordinate that is not finite: never inside.
            let odd = next().is_multiple_of(8);
            if odd {
                v.position[(next() % 4) as usize] = [f32::INFINITY, f32::NEG_INFINITY, f32::NAN][(next() % 3) as usize];
            }
            let by_planes = !odd
                && planes(g)
                    .iter()
                    .enumerate()
                    .all(|(i, pl)| dist(pl, &v) >= if i == 2 { W_EPS } else { 0.0 });
            let got = trivially_inside(&[v, v, v], g);
            assert_eq!(got, by_planes, "{p:?}");
            if got {
                inside += 1;
            } else {
                outside += 1;
            }
        }
        assert!(inside > 1000 && outside > 1000, "{inside} {outside}");
    }
}
