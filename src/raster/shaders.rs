//! Ready-made fragment shaders for the common cases, built from the
//! sampler and shading helpers. Each computes only what it uses: the flat
//! shader no varyings, the textured one the derivatives only when its
//! sampler needs a LOD.

use super::FragmentIn;
use crate::texture::{to_rgba8, Filter, Sampler, Texture};

/// One colour everywhere.
pub fn flat<const N: usize>(rgba: [u8; 4]) -> impl FnMut(&FragmentIn<'_, N>) -> Option<[u8; 4]> {
    move |_| Some(rgba)
}

/// Varyings 0..4 as RGBA in [0, 1] (Gouraud shading).
pub fn vertex_color(f: &FragmentIn<'_, 4>) -> Option<[u8; 4]> {
    Some(to_rgba8(f.varyings))
}

/// Texture mapping: varyings 0 and 1 are (u, v). Derivatives are computed
/// only for samplers that need a LOD (mipmapped or anisotropic ones).
pub fn textured<'t, const N: usize>(
    tex: &'t Texture,
    s: &'t Sampler,
) -> impl FnMut(&FragmentIn<'_, N>) -> Option<[u8; 4]> + 't {
    let needs_lod = s.max_anisotropy > 1.0
        || !matches!(
            (s.min_filter, s.mag_filter),
            (Filter::Nearest, Filter::Nearest) | (Filter::Linear, Filter::Linear)
        );
    let (tw, th) = tex.size();
    // (triangle, magnified everywhere?) of the last triangle seen.
    let mut cache = (u32::MAX, false);
    move |f| {
        if !needs_lod {
            return Some(tex.sample_rgba8(f.varyings[0], f.varyings[1], [0.0; 4], s));
        }
        // A triangle provably magnified everywhere samples level 0 with
        // the mag filter: the same result as the full LOD path, without
        // the per-pixel derivatives. Decided once per triangle.
        if cache.0 != f.triangle_id() {
            let b = f.derivative_bounds();
            let (bu, bv) = (b[0], b[1]);
            let sq = |a: f32| a * a;
            let rho2 =
                (sq(bu[0] * tw as f32) + sq(bv[0] * th as f32)).max(sq(bu[1] * tw as f32) + sq(bv[1] * th as f32));
            cache = (f.triangle_id(), rho2.is_finite() && tex.lod_for_rho2(rho2, s) <= 0.0);
        }
        if cache.1 {
            return Some(tex.sample_lod_rgba8(f.varyings[0], f.varyings[1], 0.0, s));
        }
        let (dx, dy) = f.derivatives();
        Some(tex.sample_rgba8(f.varyings[0], f.varyings[1], [dx[0], dx[1], dy[0], dy[1]], s))
    }
}

/// A mirror: varyings 0..3 the world position, 3..6 the world normal;
/// the view ray from `eye` is reflected and looks the cube map up, its LOD
/// from the reflected direction's screen-space derivatives.
pub fn reflective<'t>(
    cube: &'t crate::texture::CubeMap,
    eye: [f32; 3],
    s: &'t Sampler,
) -> impl FnMut(&FragmentIn<'_, 6>) -> Option<[u8; 4]> + 't {
    use super::math::{normalize, sub};
    move |f| {
        let v = &f.varyings;
        let r_at = |p: [f32; 3], n: [f32; 3]| crate::texture::reflect(normalize(sub(p, eye)), normalize(n));
        let r = r_at([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
        let (dx, dy) = f.derivatives();
        let step = |d: &[f32; 6]| {
            let q = r_at(
                [v[0] + d[0], v[1] + d[1], v[2] + d[2]],
                [v[3] + d[3], v[4] + d[4], v[5] + d[5]],
            );
            [q[0] - r[0], q[1] - r[1], q[2] - r[2]]
        };
        Some(to_rgba8(cube.sample_grad(r, step(&dx), step(&dy), s)))
    }
}

/// Bump-mapped Blinn-Phong: varyings 0..3 the world position, 3..6 the
/// world normal, 6..8 the texture coordinate of the `height` map. The
/// tangent frame follows the surface's longitude and latitude (right for
/// spheres and surfaces of revolution about y); `strength` scales the
/// height gradient. Lit by a directional light towards `light`.
pub fn bump_lit<'t>(
    height: &'t Texture,
    sampler: &'t Sampler,
    strength: f32,
    light: [f32; 3],
    eye: [f32; 3],
    material: super::shade::Material,
    color: [f32; 3],
) -> impl FnMut(&FragmentIn<'_, 8>) -> Option<[u8; 4]> + 't {
    use super::math::{cross, normalize, sub};
    use super::shade::{blinn_phong, bump_normal, height_gradient};
    move |f| {
        let v = &f.varyings;
        let p = [v[0], v[1], v[2]];
        let mut n = normalize([v[3], v[4], v[5]]);
        let t = normalize(cross([0.0, 1.0, 0.0], n));
        let b = cross(n, t);
        let (gu, gv) = height_gradient(height, v[6], v[7], 1.0, sampler);
        n = bump_normal(n, t, b, gu * strength, gv * strength);
        let i = blinn_phong(n, normalize(light), normalize(sub(eye, p)), &material);
        Some(to_rgba8([color[0] * i, color[1] * i, color[2] * i, 1.0]))
    }
}
