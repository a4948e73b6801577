//! Acceptance tests of the built-in generator (`generate::generate`).
//!
//! Small boxes where the property does not need the paper's size, so that the debug
//! `cargo test` stays fast; the paper's mesh itself is `paper_mesh_count_quality_grading`.

use blockfrac_mesh::generate::{generate, generate_with_stats, BoreholeBox};
use blockfrac_mesh::quality::{cross, dot, edge_stats, norm, sub, triangle_area};
use blockfrac_mesh::{BoundaryTag, MeshError, TetMesh, TET_FACES};
mod common;

use std::collections::HashMap;

use common::{check_faces, check_side_areas, rel, to_well};

fn small() -> BoreholeBox {
    BoreholeBox {
        size: [1.0, 1.2, 0.6],
        axis: [0.0, 0.0, 1.0],
        radius: 0.1,
        far_edge: 0.12,
        wall_edge: 0.0196,
        grading_distance: 0.2,
        seed: 7,
        plane_normal: None,
        ..BoreholeBox::paper()
    }
}

/// Area of the polygon of the wall vertices' (x, y) in the well frame (their convex
/// hull: every wall vertex lies on the circle of the borehole), m2, and its perimeter.
fn hole_polygon(m: &TetMesh, p: &BoreholeBox) -> (f64, f64, usize) {
    let w = to_well(p);
    let mut xy: Vec<[f64; 2]> = Vec::new();
    for b in m.boundary.iter().filter(|b| b.tag == BoundaryTag::Wall) {
        for v in b.vertices {
            let q = w(m.points[v.0 as usize]);
            xy.push([q[0], q[1]]);
        }
    }
    // Distinct columns: cluster by angle (columns are exact vertical lines).
    xy.sort_by(|a, b| a[1].atan2(a[0]).total_cmp(&b[1].atan2(b[0])));
    let mut cols: Vec<[f64; 2]> = Vec::new();
    for q in xy {
        if cols
            .last()
            .map(|c| norm([c[0] - q[0], c[1] - q[1], 0.0]) > 1e-9)
            .unwrap_or(true)
        {
            cols.push(q);
        }
    }
    if cols.len() > 1
        && norm([
            cols[0][0] - cols[cols.len() - 1][0],
            cols[0][1] - cols[cols.len() - 1][1],
            0.0,
        ]) < 1e-9
    {
        cols.pop();
    }
    let n = cols.len();
    let (mut area, mut per) = (0.0, 0.0);
    for i in 0..n {
        let (a, b) = (cols[i], cols[(i + 1) % n]);
        area += 0.5 * (a[0] * b[1] - a[1] * b[0]);
        per += norm([b[0] - a[0], b[1] - a[1], 0.0]);
    }
    (area, per, n)
}

/// Every invariant of a generated mesh; returns the minimum radius ratio.
fn check_mesh(m: &TetMesh, p: &BoreholeBox) -> f64 {
    let [sx, sy, sz] = p.size;
    let got = check_faces(m, p);
    // Volume = box - polygonal prism, side areas.
    let (hole, per, segs) = hole_polygon(m, p);
    assert!(segs >= 32, "{segs} wall segments");
    let want = sx * sy * sz - hole * sz;
    assert!(
        rel(got.volume, want) < 1e-9,
        "volume {} vs {want}",
        got.volume
    );
    let (xs, ys, zs) = (sy * sz, sx * sz, sx * sy - hole);
    check_side_areas(&got.area, [xs, xs, ys, ys, zs, zs]);
    let wall = got.area.get(&BoundaryTag::Wall).copied().unwrap_or(0.0);
    assert!(
        rel(wall, per * sz) < 1e-9,
        "wall: area {wall} vs {}",
        per * sz
    );
    got.min_radius_ratio
}

#[test]
fn small_box_is_valid_and_of_good_quality() {
    let p = small();
    let m = generate(&p).unwrap();
    let q = check_mesh(&m, &p);
    assert!(q > 0.1, "min radius ratio {q}");
    assert!(m.plane_faces.is_empty());
}

/// The paper's mesh: count, segments, grading, quality, validity.
#[test]
fn paper_mesh_count_quality_grading() {
    let p = BoreholeBox::paper();
    let (m, st) = generate_with_stats(&p).unwrap();
    let n = m.tets.len();
    assert!((71_460..=87_340).contains(&n), "{n} tets (79,400 +/- 10 %)");
    assert!(st.wall_segments >= 32);
    let q = check_mesh(&m, &p);
    assert!(q > 0.1, "min radius ratio {q}");
    // Edge length grows from the wall outward.
    let bands = [0.15, 0.2, 0.3, 0.45, 0.7, 1.0, 1.5, 2.5];
    let med: Vec<f64> = bands
        .windows(2)
        .map(|b| edge_stats(&m, p.axis, b[0], b[1]).unwrap().median)
        .collect();
    assert!(
        med.windows(2).all(|w| w[1] >= w[0] * 0.98),
        "medians {med:?}"
    );
    assert!(med[0] < 0.1 && med[med.len() - 1] > 0.18, "medians {med:?}");
    // Edges at the wall are about 3 cm.
    let wall = edge_stats(&m, p.axis, 0.0, 0.155).unwrap();
    assert!(wall.median > 0.025 && wall.median < 0.04, "{wall:?}");
}

#[test]
fn same_seed_same_bytes_other_seed_differs() {
    let p = small();
    let a = generate(&p).unwrap();
    let b = generate(&p).unwrap();
    let bits = |m: &TetMesh| {
        m.points
            .iter()
            .flat_map(|q| q.map(f64::to_bits))
            .collect::<Vec<u64>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.tets, b.tets);
    assert_eq!(a.boundary, b.boundary);
    let c = generate(&BoreholeBox { seed: 8, ..p }).unwrap();
    assert!(bits(&a) != bits(&c) || a.tets != c.tets);
}

/// No continuous planes of faces: no internal face lies in an axis-aligned plane, and
/// face normals are spread (not a lattice or an O-grid).
#[test]
fn mesh_is_irregular() {
    let p = small();
    let m = generate(&p).unwrap();
    let mut count: HashMap<[u32; 3], u32> = HashMap::new();
    for v in &m.tets {
        for f in TET_FACES {
            let mut k = [v[f[0]], v[f[1]], v[f[2]]];
            k.sort_unstable();
            *count.entry(k).or_default() += 1;
        }
    }
    let mut aligned = 0;
    let mut near_axis = 0;
    let mut internal = 0;
    for (k, &c) in &count {
        if c != 2 {
            continue;
        }
        internal += 1;
        let q = k.map(|v| m.points[v as usize]);
        if (0..3).any(|d| q[0][d] == q[1][d] && q[1][d] == q[2][d]) {
            aligned += 1;
        }
        let n = cross(sub(q[1], q[0]), sub(q[2], q[0]));
        let n = n.map(|x| x / norm(n));
        if n.iter().any(|x| x.abs() > 0.9998) {
            near_axis += 1;
        }
    }
    assert_eq!(aligned, 0, "internal faces in axis-aligned planes");
    assert!(
        (near_axis as f64) < 0.01 * internal as f64,
        "{near_axis} of {internal} faces axis-aligned"
    );
}

fn check_plane(p: &BoreholeBox) {
    let m = generate(p).unwrap();
    check_mesh(&m, p);
    let n = p.plane_normal.unwrap();
    let n = n.map(|x| x / norm(n));
    let mut count: HashMap<[u32; 3], u32> = HashMap::new();
    for v in &m.tets {
        for f in TET_FACES {
            let mut k = [v[f[0]], v[f[1]], v[f[2]]];
            k.sort_unstable();
            *count.entry(k).or_default() += 1;
        }
    }
    assert!(!m.plane_faces.is_empty());
    let w = to_well(p);
    let mut area = 0.0;
    for f in &m.plane_faces {
        let mut k = f.map(|v| v.0);
        k.sort_unstable();
        assert_eq!(
            count.get(&k),
            Some(&2),
            "plane face {k:?} not shared by two tets"
        );
        let q = f.map(|v| m.points[v.0 as usize]);
        for x in q {
            assert!(dot(n, w(x)).abs() < 1e-9, "plane vertex off the plane");
        }
        area += triangle_area(q[0], q[1], q[2]);
    }
    // The plane through the axis: its chord of the box section minus the hole, times
    // the height.
    let (hx, hy) = (p.size[0] / 2.0, p.size[1] / 2.0);
    let u = [-n[1], n[0]];
    let l = (hx / u[0].abs()).min(hy / u[1].abs());
    let want = (2.0 * l - 2.0 * p.radius) * p.size[2];
    assert!(
        ((area - want) / want).abs() < 1e-9,
        "plane area {area} vs {want}"
    );
}

#[test]
fn embedded_plane_axis_aligned() {
    check_plane(&BoreholeBox {
        plane_normal: Some([0.0, 1.0, 0.0]),
        ..small()
    });
}

#[test]
fn embedded_plane_oblique() {
    check_plane(&BoreholeBox {
        plane_normal: Some([0.6, -0.8, 0.0]),
        seed: 3,
        ..small()
    });
}

#[test]
fn inclined_axis_volume_and_areas() {
    let a = [0.3, -0.4, 0.866];
    let l = norm(a);
    let p = BoreholeBox {
        axis: a.map(|x| x / l),
        plane_normal: Some([1.0, 0.0, 0.0]),
        ..small()
    };
    let m = generate(&p).unwrap();
    check_mesh(&m, &p);
    // The well axis in the global frame goes through the origin along `axis`.
    let wall = edge_stats(&m, p.axis, 0.0, p.radius * 1.01).unwrap();
    assert!(wall.count > 0);
}

#[test]
fn bad_parameters_are_errors() {
    let cases: Vec<(BoreholeBox, &str)> = vec![
        (
            BoreholeBox {
                size: [-1.0, 1.0, 1.0],
                ..small()
            },
            "size",
        ),
        (
            BoreholeBox {
                size: [1.0, f64::NAN, 1.0],
                ..small()
            },
            "size",
        ),
        (
            BoreholeBox {
                radius: 0.0,
                ..small()
            },
            "radius",
        ),
        (
            BoreholeBox {
                radius: 0.45,
                ..small()
            },
            "radius",
        ),
        (
            BoreholeBox {
                far_edge: -0.1,
                ..small()
            },
            "far_edge",
        ),
        (
            BoreholeBox {
                wall_edge: 0.2,
                ..small()
            },
            "wall_edge",
        ),
        (
            BoreholeBox {
                wall_edge: 0.05,
                ..small()
            },
            "segments",
        ),
        (
            BoreholeBox {
                grading_distance: 0.0,
                ..small()
            },
            "grading_distance",
        ),
        (
            BoreholeBox {
                axis: [0.0, 0.0, 0.0],
                ..small()
            },
            "axis",
        ),
        (
            BoreholeBox {
                axis: [0.0, 1.0, 1.0],
                ..small()
            },
            "axis",
        ),
        (
            BoreholeBox {
                plane_normal: Some([0.0, 0.6, 0.8]),
                ..small()
            },
            "perpendicular",
        ),
        (
            BoreholeBox {
                plane_normal: Some([0.0, 0.0, 0.0]),
                ..small()
            },
            "plane_normal",
        ),
        (
            BoreholeBox {
                far_edge: 0.001,
                wall_edge: 0.0003,
                radius: 0.002,
                ..small()
            },
            "tetrahedra",
        ),
    ];
    for (p, word) in cases {
        match generate(&p) {
            Err(MeshError::Parameters(msg)) => {
                assert!(msg.contains(word), "{msg:?} should name {word}")
            }
            other => panic!("{p:?}: expected a parameter error, got {other:?}"),
        }
    }
}
