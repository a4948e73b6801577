//! Checks shared by the generator's test files.

#![allow(dead_code)]

use std::collections::HashMap;

use blockfrac_mesh::generate::{rotation_to, BoreholeBox};
use blockfrac_mesh::quality::{cross, dot, radius_ratio, sub, tet_volume, triangle_area};
use blockfrac_mesh::{BoundaryTag, TetMesh, TET_FACES};

/// Relative difference.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The inverse of the generator's rotation (global -> well frame).
pub fn to_well(p: &BoreholeBox) -> impl Fn([f64; 3]) -> [f64; 3] {
    let r = rotation_to(p.axis);
    move |x| match r {
        None => x,
        Some(r) => [0, 1, 2].map(|j| r[0][j] * x[0] + r[1][j] * x[1] + r[2][j] * x[2]),
    }
}

/// How many tetrahedra own each face (sorted vertex triple), and one of them.
pub fn face_counts(m: &TetMesh) -> HashMap<[u32; 3], (usize, usize)> {
    let mut faces: HashMap<[u32; 3], (usize, usize)> = HashMap::new();
    for (t, v) in m.tets.iter().enumerate() {
        for f in TET_FACES {
            let mut k = [v[f[0]], v[f[1]], v[f[2]]];
            k.sort_unstable();
            faces.entry(k).or_insert((0, t)).0 += 1;
        }
    }
    faces
}

/// What [`check_faces`] measured.
pub struct Measured {
    /// Smallest radius ratio.
    pub min_radius_ratio: f64,
    /// Total volume, m3.
    pub volume: f64,
    /// Boundary area per tag, m2.
    pub area: HashMap<BoundaryTag, f64>,
}

/// Positive orientation; faces owned once (exactly the boundary list, outward, each on
/// the side or wall its tag names) or twice; `4 tets = 2 internal + boundary`.
pub fn check_faces(m: &TetMesh, p: &BoreholeBox) -> Measured {
    let w = to_well(p);
    let [sx, sy, sz] = p.size;
    let mut min_rr = f64::INFINITY;
    let mut vol = 0.0;
    for t in 0..m.tets.len() {
        let q = m.tet_points(t);
        let v = tet_volume(&q);
        assert!(v > 0.0, "tet {t} inverted or flat");
        vol += v;
        min_rr = min_rr.min(radius_ratio(&q));
    }
    let faces = face_counts(m);
    assert!(
        faces.values().all(|e| e.0 == 1 || e.0 == 2),
        "a face owned by more than two tets"
    );
    let nb = faces.values().filter(|e| e.0 == 1).count();
    assert_eq!(nb, m.boundary.len(), "boundary list != faces with one tet");
    assert_eq!(4 * m.tets.len(), 2 * (faces.len() - nb) + nb);
    let mut area: HashMap<BoundaryTag, f64> = HashMap::new();
    for b in &m.boundary {
        let mut k = b.vertices.map(|v| v.0);
        k.sort_unstable();
        let (count, t) = faces[&k];
        assert_eq!(count, 1, "boundary face {k:?} is internal");
        let pt = b.vertices.map(|v| m.points[v.0 as usize]);
        let nrm = cross(sub(pt[1], pt[0]), sub(pt[2], pt[0]));
        let opp = m.tets[t].iter().find(|x| !k.contains(x)).unwrap();
        assert!(
            dot(nrm, sub(m.points[*opp as usize], pt[0])) < 0.0,
            "face {k:?} points inward"
        );
        // Tag: the plane it lies on, in the well frame.
        let wp = pt.map(&w);
        let on = |d: usize, v: f64| wp.iter().all(|q| (q[d] - v).abs() < 1e-9);
        let ok = match b.tag {
            BoundaryTag::XMin => on(0, -sx / 2.0),
            BoundaryTag::XMax => on(0, sx / 2.0),
            BoundaryTag::YMin => on(1, -sy / 2.0),
            BoundaryTag::YMax => on(1, sy / 2.0),
            BoundaryTag::ZMin => on(2, 0.0),
            BoundaryTag::ZMax => on(2, sz),
            BoundaryTag::Wall => {
                p.borehole
                    && wp
                        .iter()
                        .all(|q| (q[0].hypot(q[1]) - p.radius).abs() < 1e-9)
            }
        };
        assert!(ok, "face {wp:?} not on {}", b.tag);
        *area.entry(b.tag).or_default() += triangle_area(pt[0], pt[1], pt[2]);
    }
    Measured {
        min_radius_ratio: min_rr,
        volume: vol,
        area,
    }
}

/// The six sides' areas against `want` (in `BoundaryTag::ALL` order, xmin..zmax) to 1e-9.
pub fn check_side_areas(area: &HashMap<BoundaryTag, f64>, want: [f64; 6]) {
    for (tag, want) in BoundaryTag::ALL.iter().zip(want) {
        let got = area.get(tag).copied().unwrap_or(0.0);
        assert!(rel(got, want) < 1e-9, "{tag}: area {got} vs {want}");
    }
}
