//! Regression tests for the inputs the `msh` fuzz target (fuzz/README.md) found: each a
//! file that made the importer panic, now a clear error.

use blockfrac_mesh::msh::{parse_msh, to_msh_string};
use blockfrac_mesh::structured::kuhn_box;
use blockfrac_mesh::MeshError;

/// The ASCII export of a unit cube in six tetrahedra (8 nodes, 12 + 6 elements).
fn cube_text() -> String {
    to_msh_string(&kuhn_box([0.0; 3], [1.0; 3], [1, 1, 1]).unwrap()).unwrap()
}

/// A binary MSH 4.1 file (size_t of 8 bytes, little endian) that has only a `$Nodes` or
/// `$Elements` section with the header `1 count 1 1` (and nothing after it).
fn binary_with_section(section: &str, count: u64) -> Vec<u8> {
    let mut b = b"$MeshFormat\n4.1 1 8\n".to_vec();
    b.extend_from_slice(&1i32.to_le_bytes());
    b.extend_from_slice(b"\n$EndMeshFormat\n");
    b.extend_from_slice(format!("{section}\n").as_bytes());
    for v in [1u64, count, 1, 1] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

fn message(r: Result<blockfrac_mesh::TetMesh, MeshError>) -> String {
    match r {
        Ok(_) => panic!("a malformed file was accepted"),
        Err(e) => e.to_string(),
    }
}

/// Root cause: `mshio` 0.4 computes `num_nodes - 1` from the `$Nodes` header to decide
/// whether the node tags are sparse. A header declaring 0 nodes overflowed: a panic where
/// overflow checks are on (the fuzz build, debug builds), caught by the importer's
/// `catch_unwind` and reported only as "mshio failed on malformed content" (after the
/// panic message on stderr), and a wrapped value where they are off. The importer now reads
/// the counts of the `$Nodes` and `$Elements` headers itself before calling `mshio`.
#[test]
fn nodes_section_declaring_zero_nodes_is_a_clear_error() {
    let text = cube_text();
    assert!(text.contains("$Nodes\n1 8 1 8\n"), "export format changed");
    let bad = text.replace("$Nodes\n1 8 1 8\n", "$Nodes\n1 0 1 8\n");
    let e = message(parse_msh(bad.as_bytes(), "cube.msh"));
    assert!(
        e.starts_with("cube.msh: $Nodes: the section declares 0 nodes"),
        "{e}"
    );
    let e = message(parse_msh(&binary_with_section("$Nodes", 0), "bin.msh"));
    assert!(
        e.starts_with("bin.msh: $Nodes: the section declares 0 nodes"),
        "{e}"
    );
    // CRLF line ends and leading spaces on the tag line are found too.
    let crlf = bad.replace("$Nodes\n", "  $Nodes\r\n");
    let e = message(parse_msh(crlf.as_bytes(), "crlf.msh"));
    assert!(e.contains("$Nodes: the section declares 0 nodes"), "{e}");
}

/// Root cause: the same `count - 1` in `mshio`'s `$Elements` header (`num_elements - 1`).
#[test]
fn elements_section_declaring_zero_elements_is_a_clear_error() {
    let text = cube_text();
    assert!(
        text.contains("$Elements\n7 18 1 18\n"),
        "export format changed"
    );
    let bad = text.replace("$Elements\n7 18 1 18\n", "$Elements\n7 0 1 18\n");
    let e = message(parse_msh(bad.as_bytes(), "cube.msh"));
    assert!(
        e.starts_with("cube.msh: $Elements: the section declares 0 elements"),
        "{e}"
    );
    let e = message(parse_msh(&binary_with_section("$Elements", 0), "bin.msh"));
    assert!(
        e.starts_with("bin.msh: $Elements: the section declares 0 elements"),
        "{e}"
    );
}

/// The check reads only the header counts: the valid cube (and a valid binary header with
/// a non-zero count, which then fails later for its missing content) are not refused by it.
#[test]
fn section_count_check_leaves_valid_counts_alone() {
    assert!(parse_msh(cube_text().as_bytes(), "cube.msh").is_ok());
    let e = message(parse_msh(&binary_with_section("$Nodes", 1), "bin.msh"));
    assert!(!e.contains("declares 0"), "{e}");
}

/// Root cause: the importer turned a tetrahedron with a negative `tet_volume` by swapping
/// two vertices and took the result as positively oriented. For a tetrahedron that is flat
/// to within rounding, the floating-point volume can be negative in both vertex orders, so
/// the mesh broke its promise `tet_volume > 0` (the fuzz target found it with coordinates
/// near 1e42; these four points near the unit cube do the same). The importer now checks
/// the turned tetrahedron and refuses it as degenerate, naming the element and its nodes.
#[test]
fn tetrahedron_flat_within_rounding_is_refused_as_degenerate() {
    use blockfrac_mesh::quality::tet_volume;
    let p = [
        [0.935737932670932, 0.4319969974241067, 0.8809606421787793],
        [0.8494682023116722, 0.5644217740964378, 0.027066206604889786],
        [0.33595766795700466, 0.870466176086994, 0.7627534417273915],
        [0.740444395891953, 0.6087262324823035, 0.4326975103887857],
    ];
    // The premise: negative in the file's order and after the importer's swap of 2 and 3.
    assert!(tet_volume(&p) < 0.0);
    assert!(tet_volume(&[p[0], p[1], p[3], p[2]]) < 0.0);
    let mut text = String::from(
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n",
    );
    for q in p {
        text.push_str(&format!("{:?} {:?} {:?}\n", q[0], q[1], q[2]));
    }
    text.push_str("$EndNodes\n$Elements\n1 1 7 7\n3 1 4 1\n7 1 2 3 4\n$EndElements\n");
    let e = message(parse_msh(text.as_bytes(), "flat.msh"));
    assert!(
        e.starts_with("flat.msh: element 7: the tetrahedron on nodes 1 2 3 4 is degenerate"),
        "{e}"
    );
}
