//! The triangle front end every draw shares: a draw's triangles (a list
//! or an index list), clipped against the guard band, set up once each,
//! culled and counted, each surviving piece handed on with its bounds.

use super::{clip, setup, DrawStats, Interpolation, RasterState, Vertex};
use crate::{Error, Rect};

/// What the front end of a draw needs: the rasterizer state, the depth
/// step of polygon offset, the pixels drawn (`None`: none), and whether
/// coverage is at pixel centres (not at samples).
pub(super) struct Front<'a> {
    pub(super) raster: &'a RasterState,
    pub(super) depth_res: f64,
    pub(super) bounds: Option<Rect>,
    pub(super) centres: bool,
}

/// The triangle front end shared by every draw: count, clip, set up,
/// cull; `f` gets each surviving piece and the clipped bounds. With
/// `centres` (coverage at pixel centres, not at samples), a triangle
/// that covers no pixel centre is dropped before its planes are set up.
pub(super) fn for_each_setup<const N: usize>(
    triangles: impl Iterator<Item = Option<[Vertex<N>; 3]>>,
    raster: &RasterState,
    depth_res: f64,
    bounds: Option<Rect>,
    centres: bool,
    stats: &mut DrawStats,
    mut f: impl FnMut(&setup::Setup<N>, Rect, &mut DrawStats) -> Result<(), Error>,
) -> Result<(), Error> {
    let raster = &RasterState {
        viewport: raster.viewport.clamped(),
        ..*raster
    };
    let g = clip::guard_band(&raster.viewport);
    let mut ids = setup::TriangleIds::new();
    // A triangle that `Interpolation::Auto` resolved to affine.
    let auto = matches!(raster.interpolation, Interpolation::Auto { .. });
    let affine = move |interp: Interpolation| u64::from(auto && interp == Interpolation::Affine);
    // Cull, count and draw one set-up piece.
    let mut piece = |setup: &setup::Setup<N>, bounds: Rect, stats: &mut DrawStats| -> Result<(), Error> {
        if raster.cull.discards(setup.front_facing) {
            stats.discarded += 1;
            return Ok(());
        }
        stats.affine += affine(setup.interp);
        f(setup, bounds, stats)
    };
    for tri in triangles {
        stats.triangles += 1;
        let (Some(bounds), Some(tri)) = (bounds, tri) else {
            stats.discarded += 1;
            continue;
        };
        if clip::trivially_inside(&tri, g) {
            // Unclipped: one piece, set up in place.
            // By reference: moving the set-up out would copy it.
            match &setup::Setup::build(&tri, raster, depth_res, &mut ids, centres.then_some(bounds)) {
                setup::Built::Ready(s) => piece(s, bounds, stats)?,
                setup::Built::Degenerate | setup::Built::Culled => stats.discarded += 1,
                // Nothing to draw; counted as a drawn triangle would be.
                setup::Built::Empty { interp } => stats.affine += affine(*interp),
            }
            continue;
        }
        let polys = clip::clip_triangle(tri, g);
        if polys.is_empty() {
            stats.discarded += 1;
        }
        let pieces = setups(&polys, raster, depth_res, &mut ids);
        if pieces.is_empty() && !polys.is_empty() {
            stats.discarded += 1;
        }
        for setup in pieces {
            piece(&setup, bounds, stats)?;
        }
    }
    Ok(())
}

/// Sets up the pieces of a clipped triangle. In exact arithmetic the
/// pieces of the clipped (convex) polygon all wind the same way; a piece
/// that snapping turned the other way is a numerical sliver that would
/// overlap its neighbours, so it is dropped.
fn setups<const N: usize>(
    polys: &[[Vertex<N>; 3]],
    raster: &RasterState,
    depth_res: f64,
    ids: &mut setup::TriangleIds,
) -> alloc::vec::Vec<setup::Setup<N>> {
    let mut v: alloc::vec::Vec<setup::Setup<N>> = polys
        .iter()
        .filter_map(|t| setup::Setup::new(t, raster, depth_res, ids))
        .collect();
    if v.len() > 1 {
        let total: i128 = v.iter().map(|s| s.signed_area2 as i128).sum();
        v.retain(|s| (s.signed_area2 as i128).signum() == total.signum());
    }
    v
}

/// The triangles of a draw: a list (each three vertices in turn), or an
/// index list into the vertices (`None` for a triangle with an index past
/// the end).
#[derive(Clone, Copy)]
pub(super) enum Mesh<'a, const N: usize> {
    List(&'a [Vertex<N>]),
    Indexed(&'a [Vertex<N>], &'a [u32]),
}

impl<'a, const N: usize> Mesh<'a, N> {
    /// The number of triangles (a trailing partial one is ignored).
    pub(super) fn len(&self) -> usize {
        match self {
            Mesh::List(v) => v.len() / 3,
            Mesh::Indexed(_, i) => i.len() / 3,
        }
    }

    /// Triangle `t`.
    #[inline]
    fn get(&self, t: usize) -> Option<[Vertex<N>; 3]> {
        match *self {
            Mesh::List(v) => Some([v[3 * t], v[3 * t + 1], v[3 * t + 2]]),
            Mesh::Indexed(v, i) => {
                let get = |k: usize| v.get(i[k] as usize).copied();
                Some([get(3 * t)?, get(3 * t + 1)?, get(3 * t + 2)?])
            }
        }
    }

    /// Triangles `range`, in order.
    pub(super) fn triangles(self, range: core::ops::Range<usize>) -> impl Iterator<Item = Option<[Vertex<N>; 3]>> + 'a {
        range.map(move |t| self.get(t))
    }
}
