//! Gmsh MSH 4.1 import/export: the Gmsh fixture, exact round trips, and errors on bad input.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use blockfrac_mesh::msh::{parse_msh, parse_msh_detailed, read_msh, to_msh_string, write_msh};
use blockfrac_mesh::quality::{tet_volume, triangle_area};
use blockfrac_mesh::structured::kuhn_box;
use blockfrac_mesh::{BoundaryFace, BoundaryTag, MeshError, TetMesh, VertexId, TET_FACES};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn area(mesh: &TetMesh, tag: BoundaryTag) -> f64 {
    mesh.boundary
        .iter()
        .filter(|f| f.tag == tag)
        .map(|f| {
            let [a, b, c] = f.vertices.map(|v| mesh.points[v.0 as usize]);
            triangle_area(a, b, c)
        })
        .sum()
}

fn check_box_hole(mesh: &TetMesh) {
    let (r, h) = (0.1, 0.6);
    assert!(
        mesh.tets.len() > 500 && mesh.tets.len() < 10_000,
        "{}",
        mesh.tets.len()
    );
    for t in 0..mesh.tets.len() {
        assert!(
            tet_volume(&mesh.tet_points(t)) > 0.0,
            "tet {t} not positive"
        );
    }
    let vol: f64 = (0..mesh.tets.len())
        .map(|t| tet_volume(&mesh.tet_points(t)))
        .sum();
    let exact = 1.0 * 1.0 * h - PI * r * r * h;
    assert!(
        (vol - exact).abs() < 0.02 * exact,
        "volume {vol} vs {exact}"
    );
    for tag in [
        BoundaryTag::XMin,
        BoundaryTag::XMax,
        BoundaryTag::YMin,
        BoundaryTag::YMax,
    ] {
        let a = area(mesh, tag);
        assert!((a - 0.6).abs() < 1e-9, "{tag}: {a}");
    }
    // The hole's cross-section is a polygon inscribed in the circle: its area is that of the
    // regular N-gon (N wall vertices on the end face) to within the spacing irregularity, and
    // within 3 % of pi r^2 at this coarse size.
    for (tag, z) in [(BoundaryTag::ZMin, 0.0), (BoundaryTag::ZMax, h)] {
        let a = area(mesh, tag);
        let n_ring = mesh
            .points
            .iter()
            .filter(|p| p[2] == z && ((p[0] * p[0] + p[1] * p[1]).sqrt() - r).abs() < 1e-9)
            .count() as f64;
        assert!(n_ring >= 12.0, "{n_ring}");
        let polygon = 0.5 * n_ring * r * r * (2.0 * PI / n_ring).sin();
        let hole = 1.0 - a;
        assert!(
            (hole - polygon).abs() < 0.005 * polygon,
            "{tag}: hole {hole} vs {polygon}"
        );
        assert!(
            (hole - PI * r * r).abs() < 0.03 * PI * r * r,
            "{tag}: hole {hole}"
        );
    }
    let wall = area(mesh, BoundaryTag::Wall);
    let exact = 2.0 * PI * r * h;
    assert!(
        (wall - exact).abs() < 0.02 * exact,
        "wall {wall} vs {exact}"
    );

    // Boundary faces point out of the rock: on the outer sides along the axis normal, on the
    // wall towards the hole's axis.
    for f in &mesh.boundary {
        let [a, b, c] = f.vertices.map(|v| mesh.points[v.0 as usize]);
        let n = blockfrac_mesh::quality::cross(
            blockfrac_mesh::quality::sub(b, a),
            blockfrac_mesh::quality::sub(c, a),
        );
        let cen = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
        let ok = match f.tag {
            BoundaryTag::XMin => n[0] < 0.0,
            BoundaryTag::XMax => n[0] > 0.0,
            BoundaryTag::YMin => n[1] < 0.0,
            BoundaryTag::YMax => n[1] > 0.0,
            BoundaryTag::ZMin => n[2] < 0.0,
            BoundaryTag::ZMax => n[2] > 0.0,
            BoundaryTag::Wall => n[0] * cen[0] + n[1] * cen[1] < 0.0,
        };
        assert!(ok, "face {f:?} not outward");
    }
    // Every vertex is used.
    let mut used = vec![false; mesh.points.len()];
    for t in &mesh.tets {
        for &v in t {
            used[v as usize] = true;
        }
    }
    assert!(used.iter().all(|&u| u));
}

/// Boundary faces grouped by tag in `BoundaryTag::ALL` order, stable within a tag: the order
/// an export then import gives.
fn grouped(mut b: Vec<BoundaryFace>) -> Vec<BoundaryFace> {
    b.sort_by_key(|f| f.tag);
    b
}

fn assert_round_trip(mesh: &TetMesh) {
    let text = to_msh_string(mesh).unwrap();
    let back = parse_msh(text.as_bytes(), "round trip").unwrap();
    assert_eq!(back.points.len(), mesh.points.len());
    for (p, q) in mesh.points.iter().zip(&back.points) {
        assert_eq!(p.map(f64::to_bits), q.map(f64::to_bits), "{p:?} vs {q:?}");
    }
    assert_eq!(back.tets, mesh.tets);
    assert_eq!(back.boundary, grouped(mesh.boundary.clone()));
    assert_eq!(back.plane_faces, mesh.plane_faces);
}

#[test]
fn gmsh_ascii_fixture_imports_with_right_tags() {
    let imp = blockfrac_mesh::msh::read_msh_detailed(&data("box_hole.msh")).unwrap();
    assert!(imp.ignored_groups.is_empty(), "{:?}", imp.ignored_groups);
    check_box_hole(&imp.mesh);
    println!(
        "box_hole.msh: {} vertices, {} tets, {} boundary faces",
        imp.mesh.points.len(),
        imp.mesh.tets.len(),
        imp.mesh.boundary.len()
    );
}

#[test]
fn gmsh_binary_fixture_equals_ascii() {
    let a = read_msh(&data("box_hole.msh")).unwrap();
    let b = read_msh(&data("box_hole_bin.msh")).unwrap();
    check_box_hole(&b);
    assert_eq!(a.tets, b.tets);
    assert_eq!(a.boundary, b.boundary);
    // ASCII coordinates are Gmsh's %.16g: equal to the binary ones within a few ulps.
    for (p, q) in a.points.iter().zip(&b.points) {
        for k in 0..3 {
            assert!((p[k] - q[k]).abs() <= 1e-15, "{p:?} vs {q:?}");
        }
    }
}

#[test]
fn gmsh_fixture_round_trips_exactly() {
    let mesh = read_msh(&data("box_hole_bin.msh")).unwrap();
    assert_round_trip(&mesh);
    // Through a file as well.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.msh");
    write_msh(&mesh, &path).unwrap();
    let back = read_msh(&path).unwrap();
    assert_eq!(back.tets, mesh.tets);
    assert_eq!(back.boundary, grouped(mesh.boundary.clone()));
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1, "temporary file left behind");
}

/// A unit cube of 6 tetrahedra (Kuhn split) with awkward coordinates, tagged boundary and a
/// plane face, round-trips bit for bit.
#[test]
fn synthetic_mesh_round_trips_bit_exactly() {
    let mesh = cube_mesh(true);
    assert_round_trip(&mesh);
}

/// Kuhn's 6-tet cube, scaled by awkward factors; optionally with the internal face
/// through the diagonal plane x = y tagged `plane`.
fn cube_mesh(with_plane: bool) -> TetMesh {
    let s = [0.1 + 0.2, 1.0 / 3.0, 1e-7 * PI];
    // Vertex k = i + 2j + 4k of the cell; x nudged by awkward amounts.
    let mut mesh0 = kuhn_box([0.0; 3], s, [1, 1, 1]).unwrap();
    for (k, p) in mesh0.points.iter_mut().enumerate() {
        p[0] += 12345.678901234567 * (k as f64) * 1e-30;
    }
    mesh0.boundary.clear();
    let (points, tets) = (mesh0.points.clone(), mesh0.tets.clone());
    let boundary = outward_boundary(&mesh0);
    let mut plane_faces = vec![];
    if with_plane {
        // Internal faces on the plane x/s0 = y/s1 (vertices with equal x and y bits).
        for f in internal_faces(&mesh0) {
            if f.iter().all(|&v| (v & 1) == ((v >> 1) & 1)) {
                plane_faces.push(f.map(VertexId));
            }
        }
        assert_eq!(plane_faces.len(), 2);
    }
    TetMesh {
        points,
        tets,
        boundary,
        plane_faces,
    }
}

fn face_counts(mesh: &TetMesh) -> std::collections::HashMap<[u32; 3], (usize, [u32; 3])> {
    let mut m = std::collections::HashMap::new();
    for t in &mesh.tets {
        for lf in TET_FACES {
            let f = [t[lf[0]], t[lf[1]], t[lf[2]]];
            let mut k = f;
            k.sort();
            m.entry(k).or_insert((0, f)).0 += 1;
        }
    }
    m
}

fn internal_faces(mesh: &TetMesh) -> Vec<[u32; 3]> {
    let mut v: Vec<_> = face_counts(mesh)
        .into_values()
        .filter(|(n, _)| *n == 2)
        .map(|(_, f)| f)
        .collect();
    v.sort();
    v
}

/// Tag boundary faces of a box by their outward normal.
fn outward_boundary(mesh: &TetMesh) -> Vec<BoundaryFace> {
    let mut faces: Vec<[u32; 3]> = face_counts(mesh)
        .into_values()
        .filter(|(n, _)| *n == 1)
        .map(|(_, f)| f)
        .collect();
    faces.sort();
    faces
        .into_iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| mesh.points[i as usize]);
            let n = blockfrac_mesh::quality::cross(
                blockfrac_mesh::quality::sub(b, a),
                blockfrac_mesh::quality::sub(c, a),
            );
            let k = (0..3)
                .max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
                .unwrap();
            let tag = BoundaryTag::ALL[2 * k + usize::from(n[k] > 0.0)];
            // Rotate the vertex order so the stored order is not the tet's.
            BoundaryFace {
                vertices: [f[1], f[2], f[0]].map(VertexId),
                tag,
            }
        })
        .collect()
}

fn msh_err(r: Result<TetMesh, MeshError>) -> String {
    match r {
        Err(MeshError::Msh { reason, .. }) => reason,
        Err(e) => panic!("unexpected error kind: {e}"),
        Ok(_) => panic!("expected an error"),
    }
}

#[test]
fn negative_tets_and_inward_triangles_are_fixed() {
    let mesh = cube_mesh(false);
    let text = to_msh_string(&mesh).unwrap();
    // Flip every tet and every triangle in the text (swap the first two nodes of each element).
    let mut out = String::new();
    let mut in_elems = false;
    for line in text.lines() {
        if line == "$Elements" {
            in_elems = true;
        } else if line == "$EndElements" {
            in_elems = false;
        }
        let f: Vec<&str> = line.split(' ').collect();
        // Element lines (not block headers, which start with the entity dimension 2 or 3
        // followed by the entity tag and type: 4 fields).
        let is_tri = f.len() == 4 && !line.starts_with("2 ") && !line.starts_with("3 ");
        if in_elems && (is_tri || f.len() == 5) {
            let mut g = f.clone();
            g.swap(1, 2);
            out.push_str(&g.join(" "));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    assert_ne!(out, text);
    let back = parse_msh(out.as_bytes(), "flipped").unwrap();
    for t in 0..back.tets.len() {
        assert!(tet_volume(&back.tet_points(t)) > 0.0);
    }
    // Faces come back outward (same as the original, up to the stored rotation).
    let again = to_msh_string(&back).unwrap();
    let back2 = parse_msh(again.as_bytes(), "again").unwrap();
    assert_eq!(back2, back);
    let orig = outward_boundary(&back);
    for f in &back.boundary {
        let o = orig
            .iter()
            .find(|g| {
                let mut a = g.vertices.map(|v| v.0);
                let mut b = f.vertices.map(|v| v.0);
                a.sort();
                b.sort();
                a == b
            })
            .unwrap();
        assert_eq!(o.tag, f.tag);
        let a = o.vertices;
        let b = f.vertices;
        assert!(
            (0..3).any(|r| b == [a[r], a[(r + 1) % 3], a[(r + 2) % 3]]),
            "{a:?} vs {b:?}"
        );
    }
}

#[test]
fn untagged_boundary_face_is_an_error_naming_it() {
    let mut mesh = cube_mesh(false);
    mesh.boundary.retain(|f| f.tag != BoundaryTag::ZMax);
    let text = to_msh_string(&mesh).unwrap();
    let e = msh_err(parse_msh(text.as_bytes(), "x.msh"));
    assert!(
        e.contains("untagged") && e.contains("face on nodes") && e.contains("centroid"),
        "{e}"
    );
    assert!(e.contains("2 boundary face(s)"), "{e}");
}

#[test]
fn interior_tagged_triangle_is_an_error() {
    let mut mesh = cube_mesh(false);
    let f = internal_faces(&mesh)[0];
    mesh.boundary.push(BoundaryFace {
        vertices: f.map(VertexId),
        tag: BoundaryTag::Wall,
    });
    let text = to_msh_string(&mesh).unwrap();
    let e = msh_err(parse_msh(text.as_bytes(), "x.msh"));
    assert!(e.contains("internal face") && e.contains("\"wall\""), "{e}");
}

#[test]
fn doubly_tagged_face_is_an_error() {
    let mut mesh = cube_mesh(false);
    let mut f = mesh.boundary[0];
    f.tag = if f.tag == BoundaryTag::Wall {
        BoundaryTag::XMin
    } else {
        BoundaryTag::Wall
    };
    mesh.boundary.push(f);
    let text = to_msh_string(&mesh).unwrap();
    let e = msh_err(parse_msh(text.as_bytes(), "x.msh"));
    assert!(e.contains("already tagged"), "{e}");
}

#[test]
fn plane_on_boundary_is_an_error() {
    let mut mesh = cube_mesh(false);
    mesh.plane_faces.push(mesh.boundary[0].vertices);
    let text = to_msh_string(&mesh).unwrap();
    let e = msh_err(parse_msh(text.as_bytes(), "x.msh"));
    assert!(e.contains("already tagged") || e.contains("plane"), "{e}");
}

#[test]
fn triangle_not_a_face_of_any_tet_is_an_error() {
    let mut mesh = cube_mesh(false);
    mesh.boundary.push(BoundaryFace {
        vertices: [0, 3, 5].map(VertexId),
        tag: BoundaryTag::XMin,
    });
    let text = to_msh_string(&mesh).unwrap();
    let e = msh_err(parse_msh(text.as_bytes(), "x.msh"));
    assert!(e.contains("not a face of any tetrahedron"), "{e}");
}

#[test]
fn unknown_groups_are_ignored_and_listed() {
    // Names no entity uses are harmless.
    let mesh = cube_mesh(false);
    let text = to_msh_string(&mesh).unwrap().replace(
        "$EndPhysicalNames",
        "2  42 \"extra\"\n1\t43   \"some curve\"\n$EndPhysicalNames",
    );
    let text = bump_names_count(&text, 2);
    let imp = parse_msh_detailed(text.as_bytes(), "x.msh").unwrap();
    assert_eq!(imp.mesh, mesh_grouped(&mesh));
    assert!(imp.ignored_groups.is_empty(), "{:?}", imp.ignored_groups);

    // A surface entity in an unknown group only: its triangles are ignored.
    let mut m2 = cube_mesh(false);
    let f = internal_faces(&m2)[0];
    m2.plane_faces.push(f.map(VertexId));
    let text = to_msh_string(&m2)
        .unwrap()
        .replace("\"plane\"", "\"fault\"");
    let imp = parse_msh_detailed(text.as_bytes(), "x.msh").unwrap();
    assert!(imp.mesh.plane_faces.is_empty());
    assert_eq!(
        imp.ignored_groups,
        vec!["\"fault\" (dim 2, tag 8)".to_string()]
    );
}

fn mesh_grouped(m: &TetMesh) -> TetMesh {
    TetMesh {
        boundary: grouped(m.boundary.clone()),
        ..m.clone()
    }
}

fn bump_names_count(text: &str, by: usize) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let i = lines.iter().position(|l| l == "$PhysicalNames").unwrap();
    let n: usize = lines[i + 1].parse().unwrap();
    lines[i + 1] = (n + by).to_string();
    lines.join("\n") + "\n"
}

#[test]
fn non_tet_volume_elements_are_an_error() {
    let text = to_msh_string(&cube_mesh(false)).unwrap();
    // Turn the tet block into a block of 5-node pyramids (type 7) by adding a node.
    let mut out = String::new();
    let mut in_tets = false;
    for line in text.lines() {
        if line.starts_with("3 1 4 ") {
            in_tets = true;
            out.push_str(&line.replacen("3 1 4 ", "3 1 7 ", 1));
        } else if line == "$EndElements" {
            in_tets = false;
            out.push_str(line);
        } else if in_tets {
            out.push_str(&format!("{line} 1"));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    let e = msh_err(parse_msh(out.as_bytes(), "x.msh"));
    assert!(e.contains("Pyr5") && e.contains("volume entity 1"), "{e}");
}

#[test]
fn unknown_node_is_an_error_naming_it() {
    let text = to_msh_string(&cube_mesh(false)).unwrap();
    let i = text.rfind("\n3 1 4 6\n").unwrap() + "\n3 1 4 6\n".len();
    let j = i + text[i..].find('\n').unwrap();
    let line: Vec<&str> = text[i..j].split(' ').collect();
    let bad = format!("{} 99 {} {} {}", line[0], line[2], line[3], line[4]);
    let text = format!("{}{}{}", &text[..i], bad, &text[j..]);
    let e = msh_err(parse_msh(text.as_bytes(), "x.msh"));
    assert!(e.contains("node 99 is not defined"), "{e}");
}

#[test]
fn wrong_version_and_garbage_are_errors() {
    let e = msh_err(parse_msh(
        b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n",
        "x.msh",
    ));
    assert!(e.contains("version 2.2"), "{e}");
    let e = msh_err(parse_msh(b"hello", "x.msh"));
    assert!(e.contains("not a Gmsh MSH file"), "{e}");
    let e = msh_err(parse_msh(b"", "x.msh"));
    assert!(e.contains("not a Gmsh MSH file"), "{e}");
    let e = msh_err(parse_msh(
        b"$MeshFormat\n4.1 0 3\n$EndMeshFormat\n",
        "x.msh",
    ));
    assert!(e.contains("data size 3"), "{e}");
    let e = msh_err(parse_msh(
        b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n",
        "x.msh",
    ));
    assert!(e.contains("no $Nodes"), "{e}");
    match read_msh(Path::new("/nonexistent/x.msh")) {
        Err(MeshError::Io { path, .. }) => assert!(path.contains("x.msh")),
        other => panic!("{other:?}"),
    }
}

/// No panic on any truncation of the ASCII and binary fixtures, nor on garbled bytes.
#[test]
fn truncated_and_garbled_files_never_panic() {
    for name in ["box_hole.msh", "box_hole_bin.msh"] {
        let bytes = std::fs::read(data(name)).unwrap();
        let n = bytes.len();
        // Every cut in the first 2 kB (header, names, entities), then a spread over the rest.
        let cuts = (0..n.min(2000)).chain((2000..n).step_by(997));
        for cut in cuts {
            let r = parse_msh(&bytes[..cut], name);
            assert!(r.is_err(), "{name} cut at {cut} parsed");
        }
        // Deterministic pseudo-random byte changes.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..300 {
            let mut b = bytes.clone();
            for _ in 0..4 {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let i = (x as usize) % n;
                b[i] = (x >> 32) as u8;
            }
            let _ = parse_msh(&b, name); // error or (rarely) a mesh, but no panic
        }
    }
    // Hand-made nasty inputs.
    for s in [
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n0 0 0 0\n$EndNodes\n",
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1 5 1\n3 1 0 1\n5\n0 0 0\n$EndNodes\n",
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n3\n2 1 \"a\"\n$EndPhysicalNames\n",
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 x \"a\"\n$EndPhysicalNames\n",
        "$MeshFormat\n4.1 1 8\n",
        // min tag > max tag, and zero nodes: integer underflows inside mshio.
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1 9 2\n3 1 0 1\n5\n0 0 0\n$EndNodes\n",
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Elements\n0 0 0 0\n$EndElements\n",
        "$MeshFormat\n4.1 0 99999999999999999999999\n$EndMeshFormat\n",
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 4\n$EndElements\n",
    ] {
        assert!(parse_msh(s.as_bytes(), "nasty").is_err(), "{s}");
    }
}
