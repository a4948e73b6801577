//! The built-in generator: a box with a cylindrical borehole, cut into irregular
//! tetrahedra graded from the wall outward, deterministic for a seed.
//!
//! (Being built: see issue 2. `generate` returns an error until it lands.)

use crate::{MeshError, TetMesh};

/// Parameters of the built-in box-with-borehole generator. Lengths in m.
///
/// The mesh is built in the *well frame*: the box spans `[-size[0]/2, size[0]/2] x
/// [-size[1]/2, size[1]/2] x [0, size[2]]`, the borehole axis is the line
/// `x = y = 0` through the full height. If `axis` is not `+z`, the whole mesh (box and
/// hole) is then rotated rigidly about the origin so that the box's third edge lies along
/// `axis` (the minimal rotation taking `+z` to `axis`): an inclined well is modelled, as
/// usual, in a box aligned with it. Face tags refer to the box's own axes.
#[derive(Clone, Debug, PartialEq)]
pub struct BoreholeBox {
    /// Box edge lengths along its own x, y and z (the z edge along the well axis), m.
    pub size: [f64; 3],
    /// Unit direction of the borehole axis in the global frame (default `[0, 0, 1]`).
    pub axis: [f64; 3],
    /// Borehole radius, m.
    pub radius: f64,
    /// Nominal edge length far from the wall, m (paper: 0.20 m).
    pub far_edge: f64,
    /// Edge length at the wall, m (about 0.03 m; at least 32 segments around the hole).
    pub wall_edge: f64,
    /// Radial distance from the wall over which the target edge length grows linearly
    /// from `wall_edge` to `far_edge`, m.
    pub grading_distance: f64,
    /// Seed of the pseudo-random point placement: the same seed gives the same mesh.
    pub seed: u64,
    /// If set, an embedded planar surface of internal faces through the well axis, with
    /// this unit normal (in the well frame; it must be perpendicular to the axis).
    pub plane_normal: Option<[f64; 3]>,
}

impl BoreholeBox {
    /// The paper's model (Hamidi & Mortazavi 2014, Table 1) with the default grading.
    pub fn paper() -> Self {
        BoreholeBox {
            size: [5.0, 5.0, 3.0],
            axis: [0.0, 0.0, 1.0],
            radius: 0.15,
            far_edge: 0.20,
            wall_edge: 0.03,
            grading_distance: 0.6,
            seed: 1,
            plane_normal: None,
        }
    }
}

/// Generate the mesh.
pub fn generate(params: &BoreholeBox) -> Result<TetMesh, MeshError> {
    let _ = params;
    Err(MeshError::Generation("the built-in generator is not built yet".into()))
}
