//! Export: the ASCII MSH 4.1 text of a mesh, section by section (see the
//! [module docs](crate::msh) for its layout).

use std::fmt::Write as _;
use std::path::Path;

use super::groups::{PLANE_GROUP, ROCK_GROUP};
use crate::{BoundaryTag, MeshError, TetMesh};

/// Physical tag of the volume group [`ROCK_GROUP`].
const ROCK_TAG: i32 = 9;
/// Entity tag of the one volume entity.
const VOLUME_ENTITY: i32 = 1;
/// Physical (and entity) tag of the [`PLANE_GROUP`] surface; the boundary tags take `1..=7`
/// in [`BoundaryTag::ALL`] order.
const PLANE_TAG: i32 = 8;

/// Write `mesh` as ASCII Gmsh MSH 4.1 (see the [module docs](crate::msh)). The file is
/// written to a temporary file in the same folder and then renamed, so a failed write
/// leaves no half-written file under `path`.
pub fn write_msh(mesh: &TetMesh, path: &Path) -> Result<(), MeshError> {
    let text = to_msh_string(mesh)?;
    let io = |source| MeshError::Io {
        path: path.display().to_string(),
        source,
    };
    crate::atomic::write_atomically(path, |w| w.write_all(text.as_bytes()).map_err(io), io)
}

/// The ASCII Gmsh MSH 4.1 text of `mesh` (see the [module docs](crate::msh)).
///
/// Fails if a tetrahedron or face refers to a vertex that does not exist.
pub fn to_msh_string(mesh: &TetMesh) -> Result<String, MeshError> {
    check_vertex_indices(mesh)?;
    let groups = surface_groups(mesh);

    let mut s = String::with_capacity(64 * (mesh.points.len() + mesh.tets.len()) + 1024);
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    write_physical_names(&mut s, &groups);
    write_entities(&mut s, mesh, &groups);
    write_nodes(&mut s, mesh);
    write_elements(&mut s, mesh, &groups);
    Ok(s)
}

/// A surface entity of the export and its physical group (same tag), with its faces.
struct SurfaceGroup {
    /// Physical tag, also the entity tag.
    tag: i32,
    /// Physical-group name.
    name: &'static str,
    /// The faces, as vertex indices (0-based).
    faces: Vec<[u32; 3]>,
}

/// Every vertex index of a tetrahedron or face is below the number of points.
fn check_vertex_indices(mesh: &TetMesh) -> Result<(), MeshError> {
    let n = mesh.points.len();
    let check = |what: &str, k: usize, v: &[u32]| -> Result<(), MeshError> {
        match v.iter().find(|&&i| i as usize >= n) {
            Some(i) => Err(MeshError::Msh {
                path: "(export)".into(),
                reason: format!("{what} {k} refers to vertex {i}, but the mesh has {n} vertices"),
            }),
            None => Ok(()),
        }
    };
    for (k, t) in mesh.tets.iter().enumerate() {
        check("tetrahedron", k, t)?;
    }
    for (k, f) in mesh.boundary.iter().enumerate() {
        check("boundary face", k, &f.vertices.map(|v| v.0))?;
    }
    for (k, f) in mesh.plane_faces.iter().enumerate() {
        check("plane face", k, &f.map(|v| v.0))?;
    }
    Ok(())
}

/// One group per boundary tag present, in [`BoundaryTag::ALL`] order (faces in mesh order
/// within a tag), then the plane group if the mesh has plane faces.
fn surface_groups(mesh: &TetMesh) -> Vec<SurfaceGroup> {
    let mut groups = Vec::new();
    for (k, tag) in BoundaryTag::ALL.into_iter().enumerate() {
        let faces: Vec<[u32; 3]> = mesh
            .boundary
            .iter()
            .filter(|f| f.tag == tag)
            .map(|f| f.vertices.map(|v| v.0))
            .collect();
        if !faces.is_empty() {
            groups.push(SurfaceGroup {
                tag: k as i32 + 1,
                name: tag.name(),
                faces,
            });
        }
    }
    if !mesh.plane_faces.is_empty() {
        groups.push(SurfaceGroup {
            tag: PLANE_TAG,
            name: PLANE_GROUP,
            faces: mesh.plane_faces.iter().map(|f| f.map(|v| v.0)).collect(),
        });
    }
    groups
}

/// `$PhysicalNames`: the surface groups, then the rock volume.
fn write_physical_names(s: &mut String, groups: &[SurfaceGroup]) {
    let _ = writeln!(s, "$PhysicalNames\n{}", groups.len() + 1);
    for g in groups {
        let _ = writeln!(s, "2 {} \"{}\"", g.tag, g.name);
    }
    let _ = writeln!(s, "3 {ROCK_TAG} \"{ROCK_GROUP}\"\n$EndPhysicalNames");
}

/// `$Entities`: one surface entity per group, then the volume bounded by the boundary
/// groups' surfaces.
fn write_entities(s: &mut String, mesh: &TetMesh, groups: &[SurfaceGroup]) {
    let _ = writeln!(s, "$Entities\n0 0 {} 1", groups.len());
    for g in groups {
        let b = bounding_box_text(mesh, &mut g.faces.iter().flatten().copied());
        let _ = writeln!(s, "{} {b} 1 {} 0", g.tag, g.tag);
    }
    let n = mesh.points.len();
    let b = bounding_box_text(mesh, &mut (0..n as u32));
    let boundary_groups: Vec<&SurfaceGroup> =
        groups.iter().filter(|g| g.tag != PLANE_TAG).collect();
    let _ = write!(
        s,
        "{VOLUME_ENTITY} {b} 1 {ROCK_TAG} {}",
        boundary_groups.len()
    );
    for g in boundary_groups {
        let _ = write!(s, " {}", g.tag);
    }
    s.push_str("\n$EndEntities\n");
}

/// `min_x min_y min_z max_x max_y max_z` of the vertices `verts` (all zero if there are
/// none), m.
fn bounding_box_text(mesh: &TetMesh, verts: &mut dyn Iterator<Item = u32>) -> String {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in verts {
        let p = mesh.points[v as usize];
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if lo[0] > hi[0] {
        (lo, hi) = ([0.0; 3], [0.0; 3]);
    }
    format!(
        "{} {} {} {} {} {}",
        fmt_f(lo[0]),
        fmt_f(lo[1]),
        fmt_f(lo[2]),
        fmt_f(hi[0]),
        fmt_f(hi[1]),
        fmt_f(hi[2])
    )
}

/// `$Nodes`: all nodes in one block of the volume entity, tags `1..=n` in vertex order.
fn write_nodes(s: &mut String, mesh: &TetMesh) {
    let n = mesh.points.len();
    let _ = writeln!(s, "$Nodes\n1 {n} {} {n}", n.min(1));
    let _ = writeln!(s, "3 {VOLUME_ENTITY} 0 {n}");
    for k in 1..=n {
        let _ = writeln!(s, "{k}");
    }
    for p in &mesh.points {
        let _ = writeln!(s, "{} {} {}", fmt_f(p[0]), fmt_f(p[1]), fmt_f(p[2]));
    }
    s.push_str("$EndNodes\n");
}

/// `$Elements`: one triangle block per surface group, then the tetrahedra; element tags
/// `1..` in that order, node tags the vertex indices plus one.
fn write_elements(s: &mut String, mesh: &TetMesh, groups: &[SurfaceGroup]) {
    let n_elems: usize = groups.iter().map(|g| g.faces.len()).sum::<usize>() + mesh.tets.len();
    let _ = writeln!(
        s,
        "$Elements\n{} {n_elems} {} {n_elems}",
        groups.len() + 1,
        n_elems.min(1)
    );
    let mut e = 0usize;
    for g in groups {
        let _ = writeln!(s, "2 {} 2 {}", g.tag, g.faces.len());
        for f in &g.faces {
            e += 1;
            let _ = writeln!(s, "{e} {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
        }
    }
    let _ = writeln!(s, "3 {VOLUME_ENTITY} 4 {}", mesh.tets.len());
    for t in &mesh.tets {
        e += 1;
        let _ = writeln!(s, "{e} {} {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1);
    }
    s.push_str("$EndElements\n");
}

/// Shortest text that parses back to the same `f64` (Rust's `Display` for floats), with
/// an exponent form for very large or small magnitudes to keep lines short.
fn fmt_f(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
