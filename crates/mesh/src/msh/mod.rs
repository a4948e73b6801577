//! Gmsh MSH 4.1 import and export.
//!
//! # Physical-group convention
//!
//! A file brings a mesh of the rock (the borehole carved out) as:
//!
//! - **4-node tetrahedra** (`Tet4`, Gmsh element type 4) in volume entities. Every element of
//!   every volume entity is taken, whatever its physical group (the group `rock` is written
//!   on export and is conventional, not required). Any other element type in a volume entity
//!   (`Tet10`, `Hex8`, `Prism6`, ...) is an error.
//! - **3-node triangles** (`Tri3`) in surface entities that belong to a physical surface named
//!   `xmin`, `xmax`, `ymin`, `ymax`, `zmin`, `zmax` or `wall` ([`BoundaryTag::name`]). Every
//!   boundary face of the tetrahedra (a face of exactly one tetrahedron) must be covered by
//!   exactly one such triangle.
//! - Optionally, triangles in a physical surface named `plane`: internal faces (each shared
//!   by two tetrahedra) of the embedded planar surface, read into [`TetMesh::plane_faces`].
//! - Physical groups of any other name, on surfaces or elsewhere, are ignored without error
//!   ([`MshImport::ignored_groups`] lists them), as are points, curves and their elements.
//!
//! Names are matched exactly (lower case). The vertex order of the triangles in the file does
//! not matter: boundary faces are turned to be counter-clockwise seen from outside the rock,
//! tetrahedra to be positively oriented (by swapping two vertices where needed).
//!
//! Vertices are the nodes used by at least one tetrahedron, renumbered compactly in the
//! order of the file's `$Nodes` section; nodes no tetrahedron uses are dropped.
//!
//! # Export
//!
//! [`write_msh`] / [`to_msh_string`] write ASCII MSH 4.1 that this module, Gmsh and meshio
//! read: one surface entity per boundary tag present (physical group of the same name), one
//! for `plane` if the mesh has plane faces, one volume entity (physical group `rock`), all
//! nodes in the volume's node block with tags `1..=n` in vertex order. Coordinates are written
//! in Rust's shortest round-trip form, so export then import reproduces the points bit for
//! bit, the vertex order, the tetrahedra (vertex lists unchanged) and the boundary faces
//! (vertex lists and tags unchanged; their order becomes grouped by tag in
//! [`BoundaryTag::ALL`] order, stable within a tag).
//!
//! # Caveats of the parser (`mshio` 0.4)
//!
//! `mshio` does not read `$PhysicalNames`; this module reads that (always ASCII) section
//! itself. When the node tags of a file are contiguous (`max - min + 1 == count`), `mshio`
//! does not keep the per-node tags; they are then taken as consecutive in the order of the
//! node blocks, which is how Gmsh writes them. A panic inside `mshio` on malformed input is
//! caught and reported as an error.
//!
//! [`BoundaryTag::name`]: crate::BoundaryTag::name
//! [`BoundaryTag::ALL`]: crate::BoundaryTag::ALL

mod build;
mod groups;
mod parse;
mod write;

use std::path::Path;

use crate::{MeshError, TetMesh};

pub use build::MshImport;
pub use groups::{PLANE_GROUP, ROCK_GROUP};
pub use write::{to_msh_string, write_msh};

/// Read a Gmsh MSH 4.1 file (ASCII or binary). See the [module docs](self) for the convention.
pub fn read_msh(path: &Path) -> Result<TetMesh, MeshError> {
    read_msh_detailed(path).map(|i| i.mesh)
}

/// Like [`read_msh`], also returning the ignored physical groups.
pub fn read_msh_detailed(path: &Path) -> Result<MshImport, MeshError> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: origin.clone(),
        source,
    })?;
    parse_msh_detailed(&bytes, &origin)
}

/// Parse the bytes of a Gmsh MSH 4.1 file; `origin` names it in errors.
pub fn parse_msh(bytes: &[u8], origin: &str) -> Result<TetMesh, MeshError> {
    parse_msh_detailed(bytes, origin).map(|i| i.mesh)
}

/// Like [`parse_msh`], also returning the ignored physical groups.
pub fn parse_msh_detailed(bytes: &[u8], origin: &str) -> Result<MshImport, MeshError> {
    let err = |reason: String| MeshError::Msh {
        path: origin.to_string(),
        reason,
    };
    let format = parse::check_header(bytes).map_err(err)?;
    parse::check_section_counts(bytes, format).map_err(err)?;
    let names = parse::parse_physical_names(bytes).map_err(err)?;
    let file = parse::parse_with_mshio(bytes).map_err(err)?;
    build::build_mesh(&file, &names).map_err(err)
}
