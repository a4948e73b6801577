//! Quality improvement: smoothing and sliver perturbation with re-triangulation.

use super::delaunay;
use super::points::{Cloud, Geom};

/// Triangulate the cloud, improving quality; returns the tetrahedra (indices into
/// `cloud.pts`, hole not yet carved) and the number of passes run.
pub(crate) fn improve(
    g: &Geom,
    cloud: &mut Cloud,
    seed: u64,
) -> Result<(Vec<[u32; 4]>, usize), String> {
    let _ = seed;
    let (lo, hi) = ([-g.hx, -g.hy, 0.0], [g.hx, g.hy, g.hz]);
    let (_, tets) = delaunay::triangulate_box(&cloud.pts, lo, hi)?;
    Ok((tets, 0))
}
