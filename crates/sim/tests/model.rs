//! Block-model invariants on small exact meshes.

use blockfrac_mesh::quality::{dot, sub};
use blockfrac_mesh::structured::kuhn_box;
use blockfrac_mesh::{BoundaryTag, TetMesh, VertexId};
use blockfrac_sim::{BlockModel, FaceTag, Well};

fn vertical_well(open: [f64; 2]) -> Well {
    Well {
        axis: [0.0, 0.0, 1.0],
        open_hole: open,
    }
}

fn cube(n: usize) -> TetMesh {
    kuhn_box([0.0; 3], [1.0, 2.0, 3.0], [n, n, n]).unwrap()
}

#[test]
fn every_face_is_a_joint_or_a_boundary_face() {
    let mesh = cube(3);
    let m = BlockModel::build(&mesh, &vertical_well([0.0, 1.0])).unwrap();
    assert_eq!(m.blocks.len(), mesh.tets.len());
    assert_eq!(m.node_positions.len(), 4 * mesh.tets.len());
    assert_eq!(4 * m.blocks.len(), 2 * m.joints.len() + m.boundary.len());
    assert_eq!(m.boundary.len(), mesh.boundary.len());
    assert!((m.volume() - 6.0).abs() < 1e-12);
    // Each block appears in exactly 4 - (its boundary faces) joints.
    let mut per_block = vec![0usize; m.blocks.len()];
    for j in &m.joints {
        assert_ne!(j.blocks[0], j.blocks[1]);
        per_block[j.blocks[0].idx()] += 1;
        per_block[j.blocks[1].idx()] += 1;
    }
    for f in &m.boundary {
        per_block[f.block.idx()] += 1;
    }
    assert!(per_block.iter().all(|&c| c == 4));
}

#[test]
fn sub_contacts_pair_coincident_nodes_of_the_two_blocks() {
    let m = BlockModel::build(&cube(2), &vertical_well([0.0, 1.0])).unwrap();
    for j in &m.joints {
        for c in &j.contacts {
            let [a, b] = c.nodes;
            assert_eq!(a.idx() / 4, j.blocks[0].idx());
            assert_eq!(b.idx() / 4, j.blocks[1].idx());
            assert_eq!(m.node_positions[a.idx()], m.node_positions[b.idx()]);
            assert_eq!(m.knots[c.knot.idx()], m.node_positions[a.idx()]);
            assert_eq!(m.node_knot[a.idx()], c.knot);
            assert_eq!(m.node_knot[b.idx()], c.knot);
        }
        // Frame orthonormal and right-handed, normal from block 0 into block 1.
        let f = j.frame;
        for (u, v) in [(f.n, f.s), (f.n, f.t), (f.s, f.t)] {
            assert!(dot(u, v).abs() < 1e-12);
        }
        for u in [f.n, f.s, f.t] {
            assert!((dot(u, u) - 1.0).abs() < 1e-12);
        }
        let c1 = centroid(&m, j.blocks[1].idx());
        let c0 = centroid(&m, j.blocks[0].idx());
        assert!(dot(sub(c1, j.centroid), f.n) > 0.0);
        assert!(dot(sub(c0, j.centroid), f.n) < 0.0);
    }
    let area: f64 = m.joints.iter().map(|j| j.area).sum();
    assert!(area > 0.0);
}

fn centroid(m: &BlockModel, b: usize) -> [f64; 3] {
    let n = m.blocks[b].nodes;
    [0, 1, 2].map(|k| n.iter().map(|x| m.node_positions[x.idx()][k]).sum::<f64>() / 4.0)
}

#[test]
fn knots_list_their_incident_joints() {
    let m = BlockModel::build(&cube(2), &vertical_well([0.0, 1.0])).unwrap();
    for k in 0..m.knots.len() {
        let list = m.knot_joints(blockfrac_sim::KnotId(k as u32));
        for j in list {
            assert!(m.joints[j.idx()].contacts.iter().any(|c| c.knot.idx() == k));
        }
        let expect = m
            .joints
            .iter()
            .filter(|j| j.contacts.iter().any(|c| c.knot.idx() == k))
            .count();
        assert_eq!(list.len(), expect);
    }
}

#[test]
fn boundary_tags_and_outward_normals() {
    let m = BlockModel::build(&cube(2), &vertical_well([0.0, 1.0])).unwrap();
    let s = m.boundary_summary();
    let area = |t: FaceTag| s.iter().find(|x| x.0 == t).unwrap().2;
    assert!((area(FaceTag::Outer(BoundaryTag::XMin)) - 6.0).abs() < 1e-12);
    assert!((area(FaceTag::Outer(BoundaryTag::ZMax)) - 2.0).abs() < 1e-12);
    for f in &m.boundary {
        let c = centroid(&m, f.block.idx());
        assert!(dot(sub(f.centroid, c), f.normal) > 0.0, "normal points out");
    }
}

#[test]
fn wall_faces_split_by_the_open_hole_interval() {
    // Pretend the xmin side is the wall: faces with centroid z in [1, 2] are open hole.
    let mut mesh = cube(3);
    for f in &mut mesh.boundary {
        if f.tag == BoundaryTag::XMin {
            f.tag = BoundaryTag::Wall;
        }
    }
    let m = BlockModel::build(&mesh, &vertical_well([1.0, 2.0])).unwrap();
    let s = m.boundary_summary();
    let get = |t: FaceTag| *s.iter().find(|x| x.0 == t).unwrap();
    // The xmin side is 2 x 3; z in [1, 2] covers a third of it.
    assert!((get(FaceTag::OpenHole).2 - 2.0).abs() < 1e-12);
    assert!((get(FaceTag::Cased).2 - 4.0).abs() < 1e-12);
    assert_eq!(get(FaceTag::Outer(BoundaryTag::XMin)).1, 0);
}

#[test]
fn bad_meshes_are_rejected_with_the_entity_named() {
    let well = vertical_well([0.0, 1.0]);
    let mut m = cube(1);
    m.tets[3].swap(0, 1);
    let e = BlockModel::build(&m, &well).unwrap_err().to_string();
    assert!(e.contains("tetrahedron 3") && e.contains("inverted"), "{e}");

    let mut m = cube(1);
    m.boundary.pop();
    let e = BlockModel::build(&m, &well).unwrap_err().to_string();
    assert!(e.contains("has no boundary tag"), "{e}");

    let mut m = cube(1);
    let f = m.boundary[0];
    m.boundary.push(f);
    let e = BlockModel::build(&m, &well).unwrap_err().to_string();
    assert!(e.contains("tagged twice"), "{e}");

    let mut m = cube(1);
    m.tets[0][2] = 999;
    let e = BlockModel::build(&m, &well).unwrap_err().to_string();
    assert!(e.contains("vertex 999"), "{e}");

    let mut m = cube(1);
    m.plane_faces.push([VertexId(0), VertexId(1), VertexId(2)]);
    assert!(BlockModel::build(&m, &well).is_err());
}
