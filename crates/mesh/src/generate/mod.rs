//! The built-in generator: a box with a cylindrical borehole, cut into irregular
//! tetrahedra graded from the wall outward, deterministic for a seed.
//!
//! # Method
//! 1. A graded point cloud in the well frame ([`BoreholeBox`] doc): target edge
//!    `h(r) = min(far, wall + (far - wall) (r - a) / grading_distance)`, `r` the distance
//!    from the axis. The wall is a regular N-gonal prism (`N >= 32`, even): N vertical
//!    columns of points, alternate columns shifted by half a row, so each side of the
//!    prism is a strip of near-equilateral triangles. Box corners and edges are exact;
//!    each box face and the optional plane are sampled in 2D, the interior in 3D, by a
//!    graded Poisson-disk (Bridson) sampler with a uniform bucket grid.
//! 2. The wall and plane triangles are *protected*: every other point lies strictly
//!    outside their circumspheres, so they are faces of the Delaunay triangulation.
//! 3. 3D Delaunay triangulation by Bowyer-Watson with exact predicates
//!    ([`robust`]), starting from the box corners (the box is the hull).
//! 4. Quality: a few passes of smoothing of the free points (interior points freely,
//!    face points in their plane), then sliver removal by random perturbation of a
//!    sliver's free vertices, each pass re-triangulating and keeping a move only where
//!    it improved the worst tetrahedron around the moved point.
//! 5. The hole is carved: every tetrahedron with four wall vertices lies inside the
//!    convex prism and is removed. Boundary faces are tagged and checked, then the mesh
//!    is rotated rigidly if the axis is not `+z`.

mod delaunay;
mod improve;
mod points;
mod rng;

use crate::{BoundaryFace, BoundaryTag, MeshError, TetMesh, VertexId, TET_FACES};
use std::collections::HashMap;

/// Parameters of the built-in box-with-borehole generator. Lengths in m.
///
/// The mesh is built in the *well frame*: the box spans `[-size[0]/2, size[0]/2] x
/// [-size[1]/2, size[1]/2] x [0, size[2]]`, the borehole axis is the line
/// `x = y = 0` through the full height. If `axis` is not `+z`, the whole mesh (box and
/// hole) is then rotated rigidly about the origin so that the box's third edge lies along
/// `axis` (the minimal rotation taking `+z` to `axis`): an inclined well is modelled, as
/// usual, in a box aligned with it. Face tags refer to the box's own axes.
#[derive(Clone, Debug, PartialEq)]
pub struct BoreholeBox {
    /// Box edge lengths along its own x, y and z (the z edge along the well axis), m.
    pub size: [f64; 3],
    /// Unit direction of the borehole axis in the global frame (default `[0, 0, 1]`).
    pub axis: [f64; 3],
    /// Borehole radius, m.
    pub radius: f64,
    /// Nominal edge length far from the wall, m (paper: 0.20 m).
    pub far_edge: f64,
    /// Edge length at the wall, m (about 0.03 m; at least 32 segments around the hole:
    /// the wall polygon has `max(32, ceil(2 pi radius / wall_edge))` sides, rounded up to
    /// even; a `wall_edge` more than 10 % above `2 pi radius / 32` is an error).
    pub wall_edge: f64,
    /// Radial distance from the wall over which the target edge length grows linearly
    /// from `wall_edge` to `far_edge`, m.
    pub grading_distance: f64,
    /// Seed of the pseudo-random point placement: the same seed gives the same mesh.
    pub seed: u64,
    /// If set, an embedded planar surface of internal faces through the well axis, with
    /// this unit normal (in the well frame; it must be perpendicular to the axis).
    pub plane_normal: Option<[f64; 3]>,
}

impl BoreholeBox {
    /// The paper's model (Hamidi & Mortazavi 2014, Table 1) with the default grading.
    ///
    /// `grading_distance = 0.2 m` is tuned so that the mesh has about the paper's
    /// 79,411 tetrahedra (79.4k-80.0k for seeds 1-3): this generator's far field, with
    /// a median edge of about 0.23 m, already holds about 75k of them, so the graded
    /// zone must be short. The wall edge (0.03 m at r = 0.15 m, 31.4 segments) is
    /// rounded to 32 segments (0.0294 m chords).
    pub fn paper() -> Self {
        BoreholeBox {
            size: [5.0, 5.0, 3.0],
            axis: [0.0, 0.0, 1.0],
            radius: 0.15,
            far_edge: 0.20,
            wall_edge: 0.03,
            grading_distance: 0.2,
            seed: 1,
            plane_normal: None,
        }
    }
}

/// Generate the mesh.
///
/// Errors: [`MeshError::Parameters`] for parameters that cannot give a mesh (with the
/// parameter named), [`MeshError::Generation`] if a geometric invariant fails (a bug:
/// please report the parameters).
pub fn generate(params: &BoreholeBox) -> Result<TetMesh, MeshError> {
    generate_with_stats(params).map(|(m, _)| m)
}

/// Statistics of a generation run (what the CLI prints).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GenerateStats {
    /// Segments of the wall polygon around the hole.
    pub wall_segments: usize,
    /// Wall polygon vertices (x, y) in the well frame, m: the hole is the prism
    /// `polygon x [0, size[2]]`.
    pub wall_polygon: Vec<[f64; 2]>,
    /// Number of quality (smoothing and sliver) passes run.
    pub quality_passes: usize,
    /// Wall-clock time of the whole generation, s.
    pub seconds: f64,
}

/// Generate the mesh and return statistics of the run too.
pub fn generate_with_stats(params: &BoreholeBox) -> Result<(TetMesh, GenerateStats), MeshError> {
    let start = std::time::Instant::now();
    let g = validate(params)?;
    let mut cloud = points::build(&g, params.seed).map_err(MeshError::Generation)?;
    let (tets, passes) =
        improve::improve(&g, &mut cloud, params.seed).map_err(MeshError::Generation)?;
    let mut mesh = assemble(&g, &cloud, tets)?;
    if let Some(r) = rotation_to(params.axis) {
        for p in &mut mesh.points {
            *p = apply(&r, *p);
        }
    }
    let stats = GenerateStats {
        wall_segments: cloud.segments,
        wall_polygon: cloud.polygon.clone(),
        quality_passes: passes,
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok((mesh, stats))
}

fn validate(p: &BoreholeBox) -> Result<points::Geom, MeshError> {
    let err = |s: String| Err(MeshError::Parameters(s));
    let fin = |x: f64| x.is_finite();
    if !p.size.iter().all(|&s| fin(s) && s > 0.0) {
        return err(format!(
            "size {:?} m: every edge must be positive and finite",
            p.size
        ));
    }
    for (name, v) in [
        ("radius", p.radius),
        ("far_edge", p.far_edge),
        ("wall_edge", p.wall_edge),
        ("grading_distance", p.grading_distance),
    ] {
        if !(fin(v) && v > 0.0) {
            return err(format!("{name} = {v} m: must be positive and finite"));
        }
    }
    if p.wall_edge > p.far_edge {
        return err(format!(
            "wall_edge = {} m exceeds far_edge = {} m",
            p.wall_edge, p.far_edge
        ));
    }
    let half_min = 0.5 * p.size[0].min(p.size[1]);
    if p.radius + 2.0 * p.far_edge.max(p.wall_edge * 4.0) > half_min {
        return err(format!(
            "radius = {} m is not well inside the box (half width {} m): need radius + 2 far_edge <= half width",
            p.radius, half_min
        ));
    }
    if p.size.iter().any(|&s| s < 2.0 * p.far_edge) {
        return err(format!(
            "size {:?} m: every box edge must be at least 2 far_edge = {} m",
            p.size,
            2.0 * p.far_edge
        ));
    }
    let segs = std::f64::consts::TAU * p.radius / p.wall_edge;
    if segs > 4096.0 {
        return err(format!(
            "wall_edge = {} m gives {segs:.0} segments around the hole (at most 4096)",
            p.wall_edge
        ));
    }
    // At least 32 segments: a wall_edge up to 10 % above 2 pi r / 32 is reduced to it
    // (the paper's 0.03 m at r = 0.15 m gives 31.4 segments, so 32); more is an error.
    let max_wall = std::f64::consts::TAU * p.radius / 32.0;
    if p.wall_edge > 1.1 * max_wall {
        return err(format!(
            "wall_edge = {} m gives only {:.1} segments around the hole of radius {} m; at least 32 are needed (wall_edge <= {:.5} m)",
            p.wall_edge,
            std::f64::consts::TAU * p.radius / p.wall_edge,
            p.radius,
            max_wall
        ));
    }
    let an = crate::quality::norm(p.axis);
    if !(an.is_finite() && an > 0.0) {
        return err(format!(
            "axis {:?}: must be a non-zero finite vector",
            p.axis
        ));
    }
    if ((an - 1.0).abs()) > 1e-6 {
        return err(format!(
            "axis {:?}: must be a unit vector (|axis| = {an})",
            p.axis
        ));
    }
    let cells = (p.size[0] * p.size[1] * p.size[2]) / (p.far_edge.powi(3) * 0.1);
    if cells > 5e7 {
        return err(format!(
            "far_edge = {} m in a box of {:?} m would give about {cells:.0} tetrahedra (limit 5e7)",
            p.far_edge, p.size
        ));
    }
    let plane = match p.plane_normal {
        None => None,
        Some(n) => {
            let nn = crate::quality::norm(n);
            if !(nn.is_finite() && nn > 0.0) {
                return err(format!(
                    "plane_normal {n:?}: must be a non-zero finite vector"
                ));
            }
            if n[2].abs() > 1e-9 * nn {
                return err(format!(
                    "plane_normal {n:?}: must be perpendicular to the well axis (its z component in the well frame must be 0)"
                ));
            }
            let n = [n[0] / nn, n[1] / nn, 0.0];
            Some(([-n[1], n[0]], n))
        }
    };
    let wall = p
        .wall_edge
        .min(std::f64::consts::TAU * p.radius / 32.0 * 1.0001);
    Ok(points::Geom {
        hx: 0.5 * p.size[0],
        hy: 0.5 * p.size[1],
        hz: p.size[2],
        a: p.radius,
        far: p.far_edge,
        wall,
        grading: p.grading_distance,
        plane,
    })
}

/// Carve the hole, tag the boundary, check the protected surfaces.
fn assemble(
    g: &points::Geom,
    cloud: &points::Cloud,
    tets: Vec<[u32; 4]>,
) -> Result<TetMesh, MeshError> {
    let gen = |s: String| Err(MeshError::Generation(s));
    let is_wall = |v: u32| cloud.kind[v as usize] == points::Kind::Wall;
    let tets: Vec<[u32; 4]> = tets
        .into_iter()
        .filter(|t| !t.iter().all(|&v| is_wall(v)))
        .collect();
    // Compact the vertices (unused ones are dropped, order kept).
    let mut used = vec![false; cloud.pts.len()];
    for t in &tets {
        for &v in t {
            used[v as usize] = true;
        }
    }
    let mut map = vec![u32::MAX; cloud.pts.len()];
    let mut points = Vec::new();
    for (i, &u) in used.iter().enumerate() {
        if u {
            map[i] = points.len() as u32;
            points.push(cloud.pts[i]);
        }
    }
    let tets: Vec<[u32; 4]> = tets
        .into_iter()
        .map(|t| t.map(|v| map[v as usize]))
        .collect();
    let mut kind_new = vec![points::Kind::Interior; points.len()];
    for (i, &m) in map.iter().enumerate() {
        if m != u32::MAX {
            kind_new[m as usize] = cloud.kind[i];
        }
    }
    for (i, t) in tets.iter().enumerate() {
        let q = t.map(|v| points[v as usize]);
        if delaunay::orient(q[0], q[1], q[2], q[3]) <= 0.0 {
            return gen(format!("tetrahedron {i} is inverted or flat"));
        }
    }
    // Faces.
    let mut faces: HashMap<[u32; 3], (u32, u8, u32)> = HashMap::with_capacity(tets.len() * 2);
    for (t, v) in tets.iter().enumerate() {
        for (f, fv) in TET_FACES.iter().enumerate() {
            let mut k = [v[fv[0]], v[fv[1]], v[fv[2]]];
            k.sort_unstable();
            let e = faces.entry(k).or_insert((t as u32, f as u8, 0));
            e.2 += 1;
            if e.2 > 2 {
                return gen(format!("face {k:?} is shared by more than two tetrahedra"));
            }
        }
    }
    let key = |t: [u32; 3]| {
        let mut k = t.map(|v| map[v as usize]);
        k.sort_unstable();
        k
    };
    for (what, tris, want) in [
        ("wall", &cloud.wall_tris, 1),
        ("plane", &cloud.plane_tris, 2),
    ] {
        let missing = tris
            .iter()
            .filter(|t| faces.get(&key(**t)).map(|e| e.2) != Some(want))
            .count();
        if missing > 0 {
            return gen(format!(
                "{missing} of {} {what} triangles are not faces of the mesh",
                tris.len()
            ));
        }
    }
    let plane_faces = cloud
        .plane_tris
        .iter()
        .map(|t| t.map(|v| VertexId(map[v as usize])))
        .collect();
    let lo = [-g.hx, -g.hy, 0.0];
    let hi = [g.hx, g.hy, g.hz];
    let mut boundary = Vec::new();
    let mut keys: Vec<([u32; 3], u32, u8)> = faces
        .iter()
        .filter(|(_, e)| e.2 == 1)
        .map(|(k, e)| (*k, e.0, e.1))
        .collect();
    keys.sort_unstable();
    for (k, t, f) in keys {
        let v = tets[t as usize];
        let fv = TET_FACES[f as usize];
        let tri = [v[fv[0]], v[fv[1]], v[fv[2]]];
        let tag = if k
            .iter()
            .all(|&x| kind_new[x as usize] == points::Kind::Wall)
        {
            BoundaryTag::Wall
        } else {
            let on = |d: usize, val: f64| k.iter().all(|&x| points[x as usize][d] == val);
            if on(0, lo[0]) {
                BoundaryTag::XMin
            } else if on(0, hi[0]) {
                BoundaryTag::XMax
            } else if on(1, lo[1]) {
                BoundaryTag::YMin
            } else if on(1, hi[1]) {
                BoundaryTag::YMax
            } else if on(2, lo[2]) {
                BoundaryTag::ZMin
            } else if on(2, hi[2]) {
                BoundaryTag::ZMax
            } else {
                return gen(format!("boundary face {k:?} lies on no boundary"));
            }
        };
        boundary.push(BoundaryFace {
            vertices: tri.map(VertexId),
            tag,
        });
    }
    let walls = boundary
        .iter()
        .filter(|b| b.tag == BoundaryTag::Wall)
        .count();
    if walls != cloud.wall_tris.len() {
        return gen(format!(
            "{walls} wall faces on the boundary, {} expected",
            cloud.wall_tris.len()
        ));
    }
    Ok(TetMesh {
        points,
        tets,
        boundary,
        plane_faces,
    })
}

/// The minimal rotation taking `+z` to `axis` (None if `axis` is `+z`), row-major.
pub fn rotation_to(axis: [f64; 3]) -> Option<[[f64; 3]; 3]> {
    let n = crate::quality::norm(axis);
    let a = [axis[0] / n, axis[1] / n, axis[2] / n];
    if a == [0.0, 0.0, 1.0] {
        return None;
    }
    // Rodrigues with k = z x a / |z x a|, cos = a_z.
    let c = a[2];
    if c <= -1.0 + 1e-15 {
        // Half turn about x.
        return Some([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]);
    }
    let v = [-a[1], a[0], 0.0]; // z x a
    let k = 1.0 / (1.0 + c);
    let vx = [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let vv: f64 = (0..3).map(|m| vx[i][m] * vx[m][j]).sum();
            r[i][j] = if i == j { 1.0 } else { 0.0 } + vx[i][j] + k * vv;
        }
    }
    Some(r)
}

fn apply(r: &[[f64; 3]; 3], p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2])
}
