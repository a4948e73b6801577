//! Property tests of the generator and the Gmsh I/O on small random parameters: every
//! generated mesh keeps the invariants ARCHITECTURE.md lists (positive tetrahedra, every
//! face owned by one tetrahedron, then tagged once with the side it lies on, or by two;
//! `4 tets = 2 internal + boundary`; plane faces internal and on the plane; volume and
//! side areas those of the box, less the hole) and survives an MSH export/import unchanged.
//! The cases are small (a few hundred to a few thousand tetrahedra) and few, so that the
//! file runs in seconds in release.

mod common;

use blockfrac_mesh::generate::{generate, BoreholeBox, SizeField};
use blockfrac_mesh::msh::{parse_msh, to_msh_string};
use blockfrac_mesh::quality::{dot, norm, triangle_area};
use blockfrac_mesh::{BoundaryTag, TetMesh};
use common::{check_faces, check_side_areas, face_counts, rel, to_well};
use proptest::prelude::*;

/// A unit axis: `+z` or a random direction in the upper half space.
fn axis() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        Just([0.0, 0.0, 1.0]),
        (0.0..std::f64::consts::TAU, 0.0..1.2f64).prop_map(|(az, tilt)| [
            tilt.sin() * az.cos(),
            tilt.sin() * az.sin(),
            tilt.cos()
        ]),
    ]
}

/// An embedded plane through the axis (normal perpendicular to `z` in the well frame),
/// or none.
fn plane() -> impl Strategy<Value = Option<[f64; 3]>> {
    proptest::option::of((0.0..std::f64::consts::PI).prop_map(|a| [a.cos(), a.sin(), 0.0]))
}

/// A plain box without the hole: 0.3 to 0.7 m edges, a uniform target edge of 0.08 to
/// 0.15 m (the generator wants every box edge at least twice the target edge).
fn plain_box() -> impl Strategy<Value = BoreholeBox> {
    (
        [0.3..0.7f64, 0.3..0.7f64, 0.3..0.7f64],
        0.08..0.15f64,
        any::<u64>(),
        axis(),
        plane(),
    )
        .prop_map(|(size, edge, seed, axis, plane_normal)| BoreholeBox {
            seed,
            axis,
            plane_normal,
            ..BoreholeBox::plain(size, edge)
        })
}

/// A small box with the borehole: radius 5 to 8 cm, 32 wall segments or a few more,
/// far edge 0.14 to 0.18 m, the box just large enough for the generator's rules.
fn borehole_box() -> impl Strategy<Value = BoreholeBox> {
    (
        0.05..0.08f64,
        0.8..1.0f64,
        0.14..0.18f64,
        0.1..0.25f64,
        [0.0..0.1f64, 0.0..0.1f64],
        0.3..0.45f64,
        any::<u64>(),
        axis(),
        plane(),
    )
        .prop_map(
            |(radius, wall_frac, far_edge, grading, extra, height, seed, axis, plane_normal)| {
                let wall_edge = wall_frac * std::f64::consts::TAU * radius / 32.0;
                let half = radius + 2.0 * far_edge.max(4.0 * wall_edge);
                BoreholeBox {
                    size: [
                        2.0 * half + extra[0],
                        2.0 * half + extra[1],
                        height.max(2.0 * far_edge),
                    ],
                    axis,
                    radius,
                    far_edge,
                    wall_edge,
                    grading_distance: grading,
                    seed,
                    plane_normal,
                    borehole: true,
                    size_field: SizeField::Borehole,
                }
            },
        )
}

/// The invariants of a generated mesh of `p` (panics with the reason).
fn check_generated(m: &TetMesh, p: &BoreholeBox) {
    let [sx, sy, sz] = p.size;
    let got = check_faces(m, p);
    let has_wall = m.boundary.iter().any(|b| b.tag == BoundaryTag::Wall);
    assert_eq!(has_wall, p.borehole, "wall faces iff the borehole");
    if p.borehole {
        // The hole is a prism of the wall polygon: its section area is what the volume
        // misses, and the end faces miss the same.
        let hole = sx * sy - got.volume / sz;
        assert!(hole > 0.0, "no hole carved");
        let circle = std::f64::consts::PI * p.radius * p.radius;
        assert!(
            hole < circle && hole > 0.95 * circle,
            "hole {hole} vs {circle}"
        );
        let (xs, ys, zs) = (sy * sz, sx * sz, sx * sy - hole);
        check_side_areas(&got.area, [xs, xs, ys, ys, zs, zs]);
    } else {
        assert!(
            rel(got.volume, sx * sy * sz) < 1e-9,
            "volume {}",
            got.volume
        );
        check_side_areas(
            &got.area,
            [sy * sz, sy * sz, sx * sz, sx * sz, sx * sy, sx * sy],
        );
    }
    // Plane faces: internal and on the plane through the axis.
    assert_eq!(m.plane_faces.is_empty(), p.plane_normal.is_none());
    if let Some(n) = p.plane_normal {
        let n = n.map(|x| x / norm(n));
        let faces = face_counts(m);
        let w = to_well(p);
        let mut area = 0.0;
        for f in &m.plane_faces {
            let mut k = f.map(|v| v.0);
            k.sort_unstable();
            assert_eq!(faces.get(&k).map(|e| e.0), Some(2), "plane face {k:?}");
            let q = f.map(|v| m.points[v.0 as usize]);
            for x in q {
                assert!(dot(n, w(x)).abs() < 1e-9, "plane vertex off the plane");
            }
            area += triangle_area(q[0], q[1], q[2]);
        }
        assert!(area > 0.0);
    }
}

/// Export then import: the same points bit for bit, the same tetrahedra, the same boundary
/// faces (as a set) and plane faces.
fn check_round_trip(m: &TetMesh) {
    let text = to_msh_string(m).expect("export");
    let back = parse_msh(text.as_bytes(), "round trip").expect("import of the export");
    assert_eq!(back.points.len(), m.points.len());
    for (a, b) in back.points.iter().zip(&m.points) {
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }
    assert_eq!(back.tets, m.tets);
    let key = |f: &blockfrac_mesh::BoundaryFace| (f.tag, f.vertices.map(|v| v.0));
    let mut want: Vec<_> = m.boundary.iter().map(key).collect();
    let mut got: Vec<_> = back.boundary.iter().map(key).collect();
    want.sort_unstable();
    got.sort_unstable();
    assert_eq!(got, want);
    assert_eq!(back.plane_faces, m.plane_faces);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn plain_boxes_keep_the_mesh_invariants(p in plain_box()) {
        let m = generate(&p).map_err(|e| TestCaseError::fail(format!("{p:?}: {e}")))?;
        check_generated(&m, &p);
        check_round_trip(&m);
    }

    /// The same parameters give the same mesh (determinism for a seed).
    #[test]
    fn generation_is_deterministic(p in plain_box()) {
        let a = generate(&p).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let b = generate(&p).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(a, b);
    }
}

proptest! {
    // The borehole's graded wall makes these meshes several times larger: fewer cases.
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn borehole_boxes_keep_the_mesh_invariants(p in borehole_box()) {
        let m = generate(&p).map_err(|e| TestCaseError::fail(format!("{p:?}: {e}")))?;
        check_generated(&m, &p);
        check_round_trip(&m);
    }
}
