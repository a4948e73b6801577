//! Quality improvement by moving the free points and re-triangulating.
//!
//! 1. Smoothing: a few Jacobi passes moving each free point halfway to the
//!    volume-weighted mean of the circumcentres of its tetrahedra (the optimal-Delaunay
//!    -triangulation update of Chen & Xu 2004, as in CGAL's `odt_optimize_mesh_3`), the
//!    step clamped to a fraction of the local target edge; face points stay in their
//!    face. A move is rejected if it leaves the allowed region (away from the box
//!    faces, the wall and the plane, outside the protection spheres).
//! 2. Sliver removal: every tetrahedron with radius ratio below [`SLIVER`] gets one of
//!    its free vertices moved at random (a random step of 5-25 % of the local target
//!    edge); after re-triangulating, a move is kept only if the worst tetrahedron around
//!    the moved point got better. Repeated for a bounded number of rounds.
//!
//! Every step is sequential with a seeded generator, so the result depends on the seed
//! only.

use super::delaunay;
use super::points::{Cloud, Geom, Kind};
use super::rng::Rng;
use crate::quality::radius_ratio;

/// Radius ratio below which a tetrahedron is treated as a sliver.
pub(crate) const SLIVER: f64 = 0.2;
/// Smoothing passes.
const SMOOTH_PASSES: usize = 4;
/// Maximum sliver-removal rounds.
const SLIVER_ROUNDS: usize = 30;

fn triangulate(g: &Geom, cloud: &Cloud) -> Result<Vec<[u32; 4]>, String> {
    let (lo, hi) = ([-g.hx, -g.hy, 0.0], [g.hx, g.hy, g.hz]);
    let (pts, tets) = delaunay::triangulate_box(&cloud.pts, lo, hi)?;
    debug_assert_eq!(pts.len(), cloud.pts.len());
    // Drop the hole's tetrahedra (all four vertices on the wall).
    Ok(tets
        .into_iter()
        .filter(|t| !t.iter().all(|&v| cloud.kind[v as usize] == Kind::Wall))
        .collect())
}

/// Vertex -> incident tetrahedra, CSR.
fn incidence(n: usize, tets: &[[u32; 4]]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for t in tets {
        for &v in t {
            start[v as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut list = vec![0u32; start[n] as usize];
    for (ti, t) in tets.iter().enumerate() {
        for &v in t {
            list[fill[v as usize] as usize] = ti as u32;
            fill[v as usize] += 1;
        }
    }
    (start, list)
}

fn circumcenter(p: &[[f64; 3]; 4]) -> [f64; 3] {
    use crate::quality::{cross, dot, sub};
    let a = sub(p[1], p[0]);
    let b = sub(p[2], p[0]);
    let c = sub(p[3], p[0]);
    let d = 2.0 * dot(a, cross(b, c));
    let (la, lb, lc) = (dot(a, a), dot(b, b), dot(c, c));
    let bc = cross(b, c);
    let ca = cross(c, a);
    let ab = cross(a, b);
    [0, 1, 2].map(|k| p[0][k] + (la * bc[k] + lb * ca[k] + lc * ab[k]) / d)
}

fn tet_pts(cloud: &Cloud, t: &[u32; 4]) -> [[f64; 3]; 4] {
    t.map(|v| cloud.pts[v as usize])
}

fn is_free(k: Kind) -> bool {
    matches!(k, Kind::Interior | Kind::Face(_))
}

/// Triangulate the cloud, improving quality; returns the tetrahedra (indices into
/// `cloud.pts`, the hole carved) and the number of re-triangulations done.
pub(crate) fn improve(
    g: &Geom,
    cloud: &mut Cloud,
    seed: u64,
) -> Result<(Vec<[u32; 4]>, usize), String> {
    let mut passes = 0;
    let mut tets = triangulate(g, cloud)?;
    let n = cloud.pts.len();
    for _ in 0..SMOOTH_PASSES {
        let (start, list) = incidence(n, &tets);
        let vol: Vec<f64> = tets
            .iter()
            .map(|t| crate::quality::tet_volume(&tet_pts(cloud, t)))
            .collect();
        let cc: Vec<[f64; 3]> = tets
            .iter()
            .map(|t| circumcenter(&tet_pts(cloud, t)))
            .collect();
        let mut moved = cloud.pts.clone();
        for v in 0..n {
            let kind = cloud.kind[v];
            if !is_free(kind) {
                continue;
            }
            let inc = &list[start[v] as usize..start[v + 1] as usize];
            if inc.is_empty() {
                continue;
            }
            let mut w = 0.0;
            let mut s = [0.0; 3];
            for &t in inc {
                let vt = vol[t as usize];
                w += vt;
                for k in 0..3 {
                    s[k] += vt * cc[t as usize][k];
                }
            }
            let p = cloud.pts[v];
            let h = g.h(p);
            let mut d = [0, 1, 2].map(|k| 0.5 * (s[k] / w - p[k]));
            if let Kind::Face(a) = kind {
                d[a as usize] = 0.0;
            }
            let len = crate::quality::norm(d);
            let cap = 0.2 * h;
            if len > cap {
                d = d.map(|x| x * cap / len);
            }
            let mut q = [p[0] + d[0], p[1] + d[1], p[2] + d[2]];
            if let Kind::Face(a) = kind {
                q[a as usize] = p[a as usize];
            }
            if cloud.position_ok(g, q, kind) {
                moved[v] = q;
            }
        }
        cloud.pts = moved;
        tets = triangulate(g, cloud)?;
        passes += 1;
    }

    let mut rng = Rng::new(seed, 30);
    for _ in 0..SLIVER_ROUNDS {
        let rr: Vec<f64> = tets
            .iter()
            .map(|t| radius_ratio(&tet_pts(cloud, t)))
            .collect();
        let (start, list) = incidence(n, &tets);
        let local_min = |v: usize, rr: &[f64], start: &[u32], list: &[u32]| -> f64 {
            list[start[v] as usize..start[v + 1] as usize]
                .iter()
                .map(|&t| rr[t as usize])
                .fold(f64::INFINITY, f64::min)
        };
        let mut chosen = vec![false; n];
        let mut moves: Vec<(usize, [f64; 3], f64)> = Vec::new(); // vertex, old pos, old local min
        for (ti, t) in tets.iter().enumerate() {
            if rr[ti] >= SLIVER {
                continue;
            }
            if t.iter().any(|&v| chosen[v as usize]) {
                continue;
            }
            let free: Vec<u32> = t
                .iter()
                .copied()
                .filter(|&v| is_free(cloud.kind[v as usize]))
                .collect();
            if free.is_empty() {
                continue;
            }
            let v = free[(rng.next_u64() % free.len() as u64) as usize] as usize;
            let p = cloud.pts[v];
            let kind = cloud.kind[v];
            let h = g.h(p);
            for _ in 0..8 {
                let mut dir = rng.unit3();
                if let Kind::Face(a) = kind {
                    dir[a as usize] = 0.0;
                }
                let step = rng.range(0.05, 0.25) * h;
                let mut q = [0, 1, 2].map(|k| p[k] + step * dir[k]);
                if let Kind::Face(a) = kind {
                    q[a as usize] = p[a as usize];
                }
                if cloud.position_ok(g, q, kind) {
                    moves.push((v, p, local_min(v, &rr, &start, &list)));
                    chosen[v] = true;
                    cloud.pts[v] = q;
                    break;
                }
            }
        }
        if moves.is_empty() {
            break;
        }
        let trial = triangulate(g, cloud)?;
        passes += 1;
        let rr2: Vec<f64> = trial
            .iter()
            .map(|t| radius_ratio(&tet_pts(cloud, t)))
            .collect();
        let (s2, l2) = incidence(n, &trial);
        let mut reverted = 0;
        for &(v, old, old_min) in &moves {
            if local_min(v, &rr2, &s2, &l2) < old_min {
                cloud.pts[v] = old;
                reverted += 1;
            }
        }
        tets = if reverted == 0 {
            trial
        } else {
            passes += 1;
            triangulate(g, cloud)?
        };
    }
    Ok((tets, passes))
}
