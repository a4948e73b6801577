//! Acceptance tests of the generator without the borehole (`BoreholeBox::plain`,
//! `BoreholeBox::penny`, `SizeField::{Uniform, Disc}`): the meshes of the virtual
//! laboratory tests and of the verification cases.

use blockfrac_mesh::generate::{generate, generate_with_stats, BoreholeBox, SizeField};
use blockfrac_mesh::quality::{dot, norm, sub, triangle_area};
use blockfrac_mesh::{BoundaryTag, MeshError, TetMesh};
mod common;

use common::{check_faces, check_side_areas, face_counts, rel, to_well};

/// Every invariant of a mesh of a solid box: positive orientation, faces owned once
/// (exactly the boundary list, outward, tagged by the side they lie on, no wall) or
/// twice, volume and side areas exact. Returns the minimum radius ratio.
fn check_solid_box(m: &TetMesh, p: &BoreholeBox) -> f64 {
    let [sx, sy, sz] = p.size;
    let got = check_faces(m, p);
    let want = sx * sy * sz;
    assert!(
        rel(got.volume, want) < 1e-9,
        "volume {} vs {want}",
        got.volume
    );
    let (xs, ys, zs) = (sy * sz, sx * sz, sx * sy);
    check_side_areas(&got.area, [xs, xs, ys, ys, zs, zs]);
    assert!(!got.area.contains_key(&BoundaryTag::Wall));
    got.min_radius_ratio
}

/// The embedded plane: every face shared by two tets, on the plane, and together the
/// whole chord of the box section times the height (no hole). Returns the plane's
/// edge lengths with their midpoints (well frame).
fn check_plane(m: &TetMesh, p: &BoreholeBox) -> Vec<(f64, [f64; 3])> {
    let w = to_well(p);
    let n = p.plane_normal.unwrap();
    let n = n.map(|x| x / norm(n));
    let faces = face_counts(m);
    assert!(!m.plane_faces.is_empty());
    let mut area = 0.0;
    let mut edges = Vec::new();
    for f in &m.plane_faces {
        let mut k = f.map(|v| v.0);
        k.sort_unstable();
        assert_eq!(faces.get(&k).map(|e| e.0), Some(2), "plane face {k:?}");
        let q = f.map(|v| w(m.points[v.0 as usize]));
        for x in q {
            assert!(dot(n, x).abs() < 1e-9, "plane vertex {x:?} off the plane");
        }
        area += triangle_area(q[0], q[1], q[2]);
        for i in 0..3 {
            let (a, b) = (q[i], q[(i + 1) % 3]);
            edges.push((norm(sub(a, b)), [0, 1, 2].map(|d| 0.5 * (a[d] + b[d]))));
        }
    }
    let (hx, hy) = (p.size[0] / 2.0, p.size[1] / 2.0);
    let u = [-n[1], n[0]];
    let l = (hx / u[0].abs()).min(hy / u[1].abs());
    let want = 2.0 * l * p.size[2];
    assert!(rel(area, want) < 1e-9, "plane area {area} vs {want}");
    edges
}

fn median(mut v: Vec<f64>) -> f64 {
    assert!(!v.is_empty());
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// All edge lengths of the mesh (each edge once per tet: fine for a median).
fn edge_lengths(m: &TetMesh) -> Vec<f64> {
    (0..m.tets.len())
        .flat_map(|t| blockfrac_mesh::quality::edge_lengths(&m.tet_points(t)))
        .collect()
}

/// The virtual laboratory cube: 1 m, 0.1 m edges.
#[test]
fn plain_cube_is_valid_uniform_and_of_good_quality() {
    let p = BoreholeBox::plain([1.0, 1.0, 1.0], 0.1);
    let (m, st) = generate_with_stats(&p).unwrap();
    let q = check_solid_box(&m, &p);
    assert!(q > 0.1, "min radius ratio {q}");
    assert!(m.plane_faces.is_empty());
    assert_eq!(st.wall_segments, 0);
    assert!(st.wall_polygon.is_empty());
    let n = m.tets.len();
    assert!((3_000..=15_000).contains(&n), "{n} tets");
    let med = median(edge_lengths(&m));
    assert!(rel(med, 0.1) < 0.3, "median edge {med}");
}

/// A 0.5 x 0.5 x 1 m prism with an oblique plane, inclined, another seed; the
/// borehole's own parameters are ignored (even a zero radius).
#[test]
fn plain_prism_with_oblique_plane_and_inclined_axis() {
    let a = [0.3, -0.4, 0.866];
    let l = norm(a);
    let p = BoreholeBox {
        plane_normal: Some([0.6, -0.8, 0.0]),
        axis: a.map(|x| x / l),
        seed: 5,
        radius: 0.0,
        wall_edge: -1.0,
        ..BoreholeBox::plain([0.5, 0.5, 1.0], 0.1)
    };
    let m = generate(&p).unwrap();
    let q = check_solid_box(&m, &p);
    assert!(q > 0.1, "min radius ratio {q}");
    let edges = check_plane(&m, &p);
    let med = median(edges.iter().map(|e| e.0).collect());
    assert!(rel(med, 0.1) < 0.3, "median plane edge {med}");
}

#[test]
fn plain_box_same_seed_same_bytes_other_seed_differs() {
    let p = BoreholeBox {
        plane_normal: Some([1.0, 0.0, 0.0]),
        ..BoreholeBox::plain([0.5, 0.5, 1.0], 0.1)
    };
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
    assert_eq!(a.plane_faces, b.plane_faces);
    let c = generate(&BoreholeBox { seed: 2, ..p }).unwrap();
    assert!(bits(&a) != bits(&c) || a.tets != c.tets);
}

/// The Sneddon verification mesh: the plane through the centre, refined to 0.03 m on
/// the disc of radius 0.25 m, coarsening to 0.2 m.
#[test]
fn penny_box_plane_and_disc_refinement() {
    let p = BoreholeBox::sneddon();
    let (m, _) = generate_with_stats(&p).unwrap();
    let q = check_solid_box(&m, &p);
    assert!(q > 0.1, "min radius ratio {q}");
    let n = m.tets.len();
    assert!(n <= 150_000, "{n} tets");
    let SizeField::Disc {
        centre,
        radius,
        fine,
        far,
        ..
    } = p.size_field
    else {
        panic!("sneddon() has a disc field")
    };
    // Plane edges: on the disc about `fine`, far from it coarser.
    let edges = check_plane(&m, &p);
    let rho = |x: [f64; 3]| (x[0] - centre[0]).hypot(x[2] - centre[2]);
    let on_disc: Vec<f64> = edges
        .iter()
        .filter(|e| rho(e.1) < radius)
        .map(|e| e.0)
        .collect();
    assert!(
        on_disc.len() > 100,
        "{} plane edges on the disc",
        on_disc.len()
    );
    let med = median(on_disc);
    assert!(rel(med, fine) < 0.3, "median plane edge on the disc {med}");
    let outside: Vec<f64> = edges
        .iter()
        .filter(|e| rho(e.1) > radius + 0.6)
        .map(|e| e.0)
        .collect();
    let med_far = median(outside);
    assert!(
        med_far > 0.7 * far,
        "median plane edge far from the disc {med_far}"
    );
    // All edges near the disc (midpoint over it, within fine / 2 of the plane).
    let near: Vec<f64> = (0..m.tets.len())
        .flat_map(|t| {
            let q = m.tet_points(t);
            let mut v = Vec::new();
            for i in 0..4 {
                for j in i + 1..4 {
                    let mid = [0, 1, 2].map(|d| 0.5 * (q[i][d] + q[j][d]));
                    if rho(mid) < radius && (mid[1] - centre[1]).abs() < 0.5 * fine {
                        v.push(norm(sub(q[i], q[j])));
                    }
                }
            }
            v
        })
        .collect();
    let med = median(near);
    assert!(rel(med, fine) < 0.3, "median edge near the disc {med}");
}

#[test]
fn bad_plain_box_parameters_are_errors() {
    let plain = BoreholeBox::plain([1.0, 1.0, 1.0], 0.1);
    let disc = |fine: f64, far: f64, grading: f64, radius: f64| BoreholeBox {
        size_field: SizeField::disc_at_centre(
            [1.0; 3],
            [0.0, 1.0, 0.0],
            radius,
            fine,
            far,
            grading,
        ),
        ..plain.clone()
    };
    let cases: Vec<(BoreholeBox, &str)> = vec![
        (
            BoreholeBox {
                size_field: SizeField::Uniform(0.1),
                ..BoreholeBox::paper()
            },
            "needs SizeField::Borehole",
        ),
        (
            BoreholeBox {
                size_field: SizeField::Borehole,
                ..plain.clone()
            },
            "borehole = false",
        ),
        (
            BoreholeBox {
                size_field: SizeField::Uniform(0.0),
                ..plain.clone()
            },
            "Uniform edge",
        ),
        (
            BoreholeBox {
                size_field: SizeField::Uniform(f64::NAN),
                ..plain.clone()
            },
            "Uniform edge",
        ),
        (BoreholeBox::plain([1.0, 1.0, 0.15], 0.1), "twice"),
        (BoreholeBox::plain([1.0, 1.0, 1.0], 0.001), "tetrahedra"),
        (disc(0.05, 0.02, 0.5, 0.2), "exceeds"),
        (disc(0.02, 0.2, 0.0, 0.2), "grading"),
        (disc(0.02, 0.2, 0.1, 0.2), "per m"),
        (disc(0.02, 0.2, 0.5, -0.1), "radius"),
        (disc(0.0002, 0.2, 0.5, 0.2), "tetrahedra"),
        (
            BoreholeBox {
                size_field: SizeField::Disc {
                    centre: [0.0, 0.0, 0.5],
                    normal: [0.0; 3],
                    radius: 0.2,
                    fine: 0.02,
                    tip: 0.02,
                    far: 0.2,
                    grading: 0.5,
                },
                ..plain.clone()
            },
            "normal",
        ),
        (
            BoreholeBox {
                plane_normal: Some([0.0, 0.0, 1.0]),
                ..plain.clone()
            },
            "perpendicular",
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
