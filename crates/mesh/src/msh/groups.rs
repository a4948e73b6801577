//! The physical-group names this module reads and writes besides the boundary tags'.

/// Physical-group name of the embedded planar surface ([`TetMesh::plane_faces`]).
///
/// [`TetMesh::plane_faces`]: crate::TetMesh::plane_faces
pub const PLANE_GROUP: &str = "plane";
/// Physical-group name written for the volume on export.
pub const ROCK_GROUP: &str = "rock";
