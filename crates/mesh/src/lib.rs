//! Tetrahedral meshes for blockfrac.
//!
//! A [`TetMesh`] is the *continuum* mesh: vertices shared between tetrahedra. The
//! distinct-element block model (every block with its own four nodes, every internal
//! face a joint) is built from it in `blockfrac-sim`. This crate knows nothing of joints,
//! rock or fluid.
//!
//! Coordinates are in metres (SI). Tetrahedra are positively oriented:
//! `orient3d(p0, p1, p2, p3) > 0`, i.e. `(p1-p0) x (p2-p0) . (p3-p0) > 0`.
#![warn(missing_docs)]

pub mod atomic;
pub mod generate;
pub mod grid;
pub mod msh;
pub mod quality;
pub mod structured;

use std::fmt;

/// Index of a mesh vertex (into [`TetMesh::points`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct VertexId(pub u32);

/// Index of a tetrahedron (into [`TetMesh::tets`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TetId(pub u32);

/// Which boundary of the model a boundary face lies on.
///
/// The six outer sides of the box are named by the outward normal's axis and sign.
/// In Gmsh files these are the physical-group names given by [`BoundaryTag::name`]:
/// `xmin`, `xmax`, `ymin`, `ymax`, `zmin`, `zmax` and `wall` (the borehole wall, whole
/// length; which part of it is the open hole is decided by the case's open-hole interval
/// when the block model is built).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BoundaryTag {
    /// Outer side x = x_min (outward normal -x).
    XMin,
    /// Outer side x = x_max (outward normal +x).
    XMax,
    /// Outer side y = y_min (outward normal -y).
    YMin,
    /// Outer side y = y_max (outward normal +y).
    YMax,
    /// Outer side z = z_min (outward normal -z).
    ZMin,
    /// Outer side z = z_max (outward normal +z).
    ZMax,
    /// The borehole wall (outward normal of the rock points into the hole).
    Wall,
}

impl BoundaryTag {
    /// All tags, in a fixed order (the order used in reports).
    pub const ALL: [BoundaryTag; 7] = [
        BoundaryTag::XMin,
        BoundaryTag::XMax,
        BoundaryTag::YMin,
        BoundaryTag::YMax,
        BoundaryTag::ZMin,
        BoundaryTag::ZMax,
        BoundaryTag::Wall,
    ];

    /// The physical-group name used in Gmsh files and reports.
    pub fn name(self) -> &'static str {
        match self {
            BoundaryTag::XMin => "xmin",
            BoundaryTag::XMax => "xmax",
            BoundaryTag::YMin => "ymin",
            BoundaryTag::YMax => "ymax",
            BoundaryTag::ZMin => "zmin",
            BoundaryTag::ZMax => "zmax",
            BoundaryTag::Wall => "wall",
        }
    }

    /// Parse a physical-group name (the inverse of [`BoundaryTag::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

impl fmt::Display for BoundaryTag {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A boundary face: a triangle of vertices, with the tag of the boundary it lies on.
///
/// Its vertex order is counter-clockwise seen from outside the rock (the normal
/// `(p1-p0) x (p2-p0)` points out of the rock).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoundaryFace {
    /// The three vertices.
    pub vertices: [VertexId; 3],
    /// The boundary it lies on.
    pub tag: BoundaryTag,
}

/// A conforming tetrahedral mesh of the rock (the borehole carved out).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TetMesh {
    /// Vertex coordinates, m.
    pub points: Vec<[f64; 3]>,
    /// Tetrahedra as four vertex indices, positively oriented.
    pub tets: Vec<[u32; 4]>,
    /// Faces on the outer boundary and the borehole wall, tagged.
    pub boundary: Vec<BoundaryFace>,
    /// Internal faces that lie on the embedded planar surface (if one was requested):
    /// triangles of vertices, each shared by two tetrahedra. Empty otherwise.
    pub plane_faces: Vec<[VertexId; 3]>,
}

impl TetMesh {
    /// Coordinates of the four vertices of tetrahedron `t`, m.
    pub fn tet_points(&self, t: usize) -> [[f64; 3]; 4] {
        let v = self.tets[t];
        [
            self.points[v[0] as usize],
            self.points[v[1] as usize],
            self.points[v[2] as usize],
            self.points[v[3] as usize],
        ]
    }
}

/// The vertex indices (local 0..4) of face `f` of a tetrahedron, ordered so that the face
/// normal `(p1-p0) x (p2-p0)` points out of a positively oriented tetrahedron. Face `f` is
/// the one opposite local vertex `f`.
pub const TET_FACES: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

/// Errors of mesh generation, import and export.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The input parameters cannot give a mesh.
    #[error("mesh parameters: {0}")]
    Parameters(String),
    /// Generation failed (a geometric invariant did not hold).
    #[error("mesh generation failed: {0}")]
    Generation(String),
    /// An I/O error on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A Gmsh file that cannot be used, with the entity and the reason.
    #[error("{path}: {reason}")]
    Msh {
        /// The file.
        path: String,
        /// The entity and the reason.
        reason: String,
    },
}
