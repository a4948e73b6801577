//! A structured (Kuhn) tetrahedral mesh of a box, for tests and small verification cases.
//!
//! Each of the `nx * ny * nz` cells is split into six tetrahedra around its main diagonal.
//! It is regular, so it has continuous planes of faces: never use it for fracturing runs,
//! only where a simple exact mesh is wanted.

use std::cmp::Ordering;

use crate::{BoundaryFace, BoundaryTag, MeshError, TetMesh, VertexId, TET_FACES};

/// Kuhn mesh of the box `[min, max]` with `n` cells along each axis; boundary faces tagged
/// by the side they lie on.
pub fn kuhn_box(min: [f64; 3], max: [f64; 3], n: [usize; 3]) -> Result<TetMesh, MeshError> {
    if n.contains(&0) || (0..3).any(|k| max[k].partial_cmp(&min[k]) != Some(Ordering::Greater)) {
        return Err(MeshError::Parameters(format!(
            "kuhn_box needs max > min and at least one cell per axis, got {min:?}..{max:?}, {n:?}"
        )));
    }
    let [nx, ny, nz] = n;
    let id = |i: usize, j: usize, k: usize| (i + (nx + 1) * (j + (ny + 1) * k)) as u32;
    let mut points = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                let f = [
                    i as f64 / nx as f64,
                    j as f64 / ny as f64,
                    k as f64 / nz as f64,
                ];
                points.push([0, 1, 2].map(|a| {
                    if f[a] == 1.0 {
                        max[a]
                    } else {
                        min[a] + f[a] * (max[a] - min[a])
                    }
                }));
            }
        }
    }
    // The six tetrahedra of the unit cube sharing the diagonal 0-7 (corner c = i + 2j + 4k),
    // each a path 0 -> 0+e_a -> 0+e_a+e_b -> 7 over a permutation (a, b, c) of the axes.
    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut tets = Vec::with_capacity(6 * nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                for p in PERMS {
                    let mut c = [0usize; 3];
                    let mut verts = [id(i, j, k); 4];
                    for (step, &axis) in p.iter().enumerate() {
                        c[axis] = 1;
                        verts[step + 1] = id(i + c[0], j + c[1], k + c[2]);
                    }
                    let pts = verts.map(|v| points[v as usize]);
                    if crate::quality::tet_volume(&pts) < 0.0 {
                        verts.swap(2, 3);
                    }
                    tets.push(verts);
                }
            }
        }
    }
    let mut mesh = TetMesh {
        points,
        tets,
        boundary: Vec::new(),
        plane_faces: Vec::new(),
    };
    // Boundary faces: faces whose three vertices lie on one side of the box.
    let on_side = |p: [f64; 3]| -> [bool; 6] {
        [
            p[0] == min[0],
            p[0] == max[0],
            p[1] == min[1],
            p[1] == max[1],
            p[2] == min[2],
            p[2] == max[2],
        ]
    };
    let mut boundary = Vec::new();
    for t in &mesh.tets {
        for lv in TET_FACES {
            let v = lv.map(|i| t[i]);
            let s = v.map(|i| on_side(mesh.points[i as usize]));
            if let Some(side) = (0..6).find(|&q| s.iter().all(|x| x[q])) {
                boundary.push(BoundaryFace {
                    vertices: v.map(VertexId),
                    tag: BoundaryTag::ALL[side],
                });
            }
        }
    }
    mesh.boundary = boundary;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality::{tet_volume, triangle_area};

    #[test]
    fn kuhn_box_volume_and_sides() {
        let m = kuhn_box([-1.0, 0.0, 0.5], [1.0, 3.0, 1.5], [3, 4, 2]).unwrap();
        assert_eq!(m.tets.len(), 6 * 24);
        let v: f64 = (0..m.tets.len())
            .map(|t| tet_volume(&m.tet_points(t)))
            .sum();
        assert!((v - 6.0).abs() < 1e-12);
        assert!((0..m.tets.len()).all(|t| tet_volume(&m.tet_points(t)) > 0.0));
        let area = |tag| -> f64 {
            m.boundary
                .iter()
                .filter(|f| f.tag == tag)
                .map(|f| {
                    let p = f.vertices.map(|v| m.points[v.0 as usize]);
                    triangle_area(p[0], p[1], p[2])
                })
                .sum()
        };
        assert!((area(BoundaryTag::XMin) - 3.0).abs() < 1e-12);
        assert!((area(BoundaryTag::YMax) - 2.0).abs() < 1e-12);
        assert!((area(BoundaryTag::ZMin) - 6.0).abs() < 1e-12);
        // 2 triangles per cell face on the surface.
        assert_eq!(m.boundary.len(), 2 * 2 * (3 * 4 + 4 * 2 + 3 * 2));
    }

    #[test]
    fn kuhn_box_rejects_bad_input() {
        assert!(kuhn_box([0.0; 3], [1.0; 3], [0, 1, 1]).is_err());
        assert!(kuhn_box([0.0; 3], [1.0, 0.0, 1.0], [1, 1, 1]).is_err());
    }
}
