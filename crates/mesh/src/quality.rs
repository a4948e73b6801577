//! Tetrahedron geometry and quality measures.

/// `a - b`.
#[inline]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Cross product `a x b`.
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Dot product.
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Euclidean norm.
#[inline]
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Signed volume of a tetrahedron, m3 (positive when positively oriented).
#[inline]
pub fn tet_volume(p: &[[f64; 3]; 4]) -> f64 {
    dot(cross(sub(p[1], p[0]), sub(p[2], p[0])), sub(p[3], p[0])) / 6.0
}

/// Area of a triangle, m2.
#[inline]
pub fn triangle_area(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    0.5 * norm(cross(sub(b, a), sub(c, a)))
}

/// Radius ratio `3 r_in / r_circ` of a tetrahedron: 1 for the regular tetrahedron, 0 for a
/// degenerate one, negative when inverted (the sign of the volume is kept).
pub fn radius_ratio(p: &[[f64; 3]; 4]) -> f64 {
    let v = tet_volume(p);
    let faces = [
        triangle_area(p[1], p[2], p[3]),
        triangle_area(p[0], p[2], p[3]),
        triangle_area(p[0], p[1], p[3]),
        triangle_area(p[0], p[1], p[2]),
    ];
    let area: f64 = faces.iter().sum();
    if area == 0.0 {
        return 0.0;
    }
    let r_in = 3.0 * v.abs() / area;
    // Circumradius: |a^2 (b x c) + b^2 (c x a) + c^2 (a x b)| / (12 V), edges from p0.
    let a = sub(p[1], p[0]);
    let b = sub(p[2], p[0]);
    let c = sub(p[3], p[0]);
    let bc = cross(b, c);
    let ca = cross(c, a);
    let ab = cross(a, b);
    let (la, lb, lc) = (dot(a, a), dot(b, b), dot(c, c));
    let num = [
        la * bc[0] + lb * ca[0] + lc * ab[0],
        la * bc[1] + lb * ca[1] + lc * ab[1],
        la * bc[2] + lb * ca[2] + lc * ab[2],
    ];
    if v == 0.0 {
        return 0.0;
    }
    let r_circ = norm(num) / (12.0 * v.abs());
    (3.0 * r_in / r_circ).copysign(v)
}

/// The six edge lengths of a tetrahedron, m.
pub fn edge_lengths(p: &[[f64; 3]; 4]) -> [f64; 6] {
    const E: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    E.map(|(i, j)| norm(sub(p[i], p[j])))
}

/// Order statistics of a sample: count, min, median, 99th percentile, max (nearest-rank).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    /// Sample size.
    pub count: usize,
    /// Smallest value.
    pub min: f64,
    /// Median (nearest rank).
    pub median: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Largest value.
    pub max: f64,
}

impl Distribution {
    /// The distribution of `values` (sorted in place); `None` when empty or any is NaN.
    pub fn of(values: &mut [f64]) -> Option<Distribution> {
        if values.is_empty() || values.iter().any(|v| v.is_nan()) {
            return None;
        }
        values.sort_unstable_by(f64::total_cmp);
        let n = values.len();
        let rank = |q: f64| values[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(Distribution {
            count: n,
            min: values[0],
            median: rank(0.5),
            p99: rank(0.99),
            max: values[n - 1],
        })
    }
}

/// Lengths of the mesh's unique edges, m, each with the distance of its midpoint from the
/// line through `axis_point` along the unit vector `axis`, m.
pub fn edges_with_axis_distance(
    mesh: &crate::TetMesh,
    axis_point: [f64; 3],
    axis: [f64; 3],
) -> Vec<(f64, f64)> {
    const E: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let mut edges: Vec<(u32, u32)> = mesh
        .tets
        .iter()
        .flat_map(|t| E.map(|(i, j)| (t[i].min(t[j]), t[i].max(t[j]))))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges
        .into_iter()
        .map(|(a, b)| {
            let (pa, pb) = (mesh.points[a as usize], mesh.points[b as usize]);
            let mid = [0, 1, 2].map(|k| 0.5 * (pa[k] + pb[k]) - axis_point[k]);
            let along = dot(mid, axis);
            let radial = sub(mid, axis.map(|x| x * along));
            (norm(sub(pa, pb)), norm(radial))
        })
        .collect()
}

/// Distribution of the lengths (m) of the edges (from [`edges_with_axis_distance`]) whose
/// midpoint lies at a distance in `[r_min, r_max)` m from the axis; `None` if there is none.
pub fn edge_band(edges: &[(f64, f64)], r_min: f64, r_max: f64) -> Option<Distribution> {
    let mut l: Vec<f64> = edges
        .iter()
        .filter(|&&(_, r)| r >= r_min && r < r_max)
        .map(|&(l, _)| l)
        .collect();
    Distribution::of(&mut l)
}

/// Distribution of the lengths (m) of the distinct edges whose midpoint lies at a
/// distance in `[r_min, r_max)` m from the well axis (the line through the origin along
/// the unit vector `axis`); `None` if there is no such edge.
pub fn edge_stats(
    mesh: &crate::TetMesh,
    axis: [f64; 3],
    r_min: f64,
    r_max: f64,
) -> Option<Distribution> {
    edge_band(
        &edges_with_axis_distance(mesh, [0.0; 3], axis),
        r_min,
        r_max,
    )
}

/// The radius ratio ([`radius_ratio`]) of every tetrahedron of the mesh.
pub fn tet_qualities(mesh: &crate::TetMesh) -> Vec<f64> {
    (0..mesh.tets.len())
        .map(|t| radius_ratio(&mesh.tet_points(t)))
        .collect()
}

/// Distribution of the radius ratio (1 regular, 0 flat) over all tetrahedra; `None` for
/// an empty mesh.
pub fn quality_stats(mesh: &crate::TetMesh) -> Option<Distribution> {
    Distribution::of(&mut tet_qualities(mesh))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_tet_has_radius_ratio_one() {
        let s = 1.0 / 2f64.sqrt();
        let p = [
            [1.0, 0.0, -s],
            [-1.0, 0.0, -s],
            [0.0, 1.0, s],
            [0.0, -1.0, s],
        ];
        let p = if tet_volume(&p) < 0.0 {
            [p[1], p[0], p[2], p[3]]
        } else {
            p
        };
        assert!((radius_ratio(&p) - 1.0).abs() < 1e-12);
        // Edge 2 for all six.
        for e in edge_lengths(&p) {
            assert!((e - 2.0).abs() < 1e-12);
        }
    }

    #[test]
    fn right_corner_tet_volume_and_quality() {
        let p = [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!((tet_volume(&p) - 1.0 / 6.0).abs() < 1e-15);
        // r_in = 1/(3+sqrt3), r_circ = sqrt3/2 -> 3 r_in / r_circ = 6 / (sqrt3 (3 + sqrt3)).
        let expect = 6.0 / (3f64.sqrt() * (3.0 + 3f64.sqrt()));
        assert!((radius_ratio(&p) - expect).abs() < 1e-12);
        let inv = [p[1], p[0], p[2], p[3]];
        assert!(radius_ratio(&inv) < 0.0);
    }

    #[test]
    fn distribution_nearest_rank() {
        let mut v: Vec<f64> = (1..=200).rev().map(f64::from).collect();
        let d = Distribution::of(&mut v).unwrap();
        assert_eq!(
            (d.count, d.min, d.median, d.p99, d.max),
            (200, 1.0, 100.0, 198.0, 200.0)
        );
        assert!(Distribution::of(&mut []).is_none());
        assert!(Distribution::of(&mut [1.0, f64::NAN]).is_none());
    }

    #[test]
    fn edges_of_a_kuhn_cell() {
        let m = crate::structured::kuhn_box([0.0; 3], [1.0; 3], [1, 1, 1]).unwrap();
        let e = edges_with_axis_distance(&m, [0.0; 3], [0.0, 0.0, 1.0]);
        // 12 cube edges + 6 face diagonals + 1 body diagonal.
        assert_eq!(e.len(), 19);
        let body = e
            .iter()
            .filter(|(l, _)| (l - 3f64.sqrt()).abs() < 1e-12)
            .count();
        assert_eq!(body, 1);
        // The edge on the axis (x = y = 0) has distance 0.
        assert!(e.iter().any(|&(l, r)| l == 1.0 && r == 0.0));
    }

    #[test]
    fn tet_faces_point_outward() {
        let p = [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let c = [0.25; 3];
        for (f, lv) in crate::TET_FACES.iter().enumerate() {
            assert!(!lv.contains(&f), "face {f} is opposite vertex {f}");
            let q = lv.map(|i| p[i]);
            let n = cross(sub(q[1], q[0]), sub(q[2], q[0]));
            assert!(dot(n, sub(q[0], c)) > 0.0, "face {f} normal points out");
        }
    }
}
