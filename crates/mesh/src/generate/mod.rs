//! The built-in generator: a box with a cylindrical borehole, cut into irregular
//! tetrahedra graded from the wall outward, deterministic for a seed; or, with the same
//! method, a plain box without the hole (uniform edges, or refined around a disc on the
//! embedded plane) for laboratory tests and verification cases.
//!
//! # Method
//! 1. A graded point cloud in the well frame ([`BoreholeBox`] doc) following the
//!    target edge length [`SizeField`]: with the hole,
//!    `h(r) = min(far, wall + (far - wall) (r - a) / grading_distance)`, `r` the distance
//!    from the axis; without, a uniform `h` or one growing linearly with the distance
//!    from a disc. The wall is a regular N-gonal prism (`N >= 32`, even): N vertical
//!    columns of points, alternate columns shifted by half a row, so each side of the
//!    prism is a strip of near-equilateral triangles. Box corners and edges are exact;
//!    each box face and the optional plane are sampled in 2D, the interior in 3D, by a
//!    graded Poisson-disk (Bridson) sampler with a uniform bucket grid.
//! 2. The wall and plane triangles are *protected*: every other point lies strictly
//!    outside their circumspheres, so they are faces of the Delaunay triangulation.
//!    The plane is triangulated in pieces: the two halves between the wall and the box
//!    sides with the hole, the whole chord between the box sides without.
//! 3. 3D Delaunay triangulation by Bowyer-Watson with exact predicates
//!    ([`robust`]), starting from the box corners (the box is the hull).
//! 4. Quality: a few passes of smoothing of the free points (interior points freely,
//!    face points in their plane), then sliver removal by random perturbation of a
//!    sliver's free vertices, each pass re-triangulating and keeping a move only where
//!    it improved the worst tetrahedron around the moved point.
//! 5. The hole (if any) is carved: every tetrahedron with four wall vertices lies inside
//!    the convex prism and is removed. Boundary faces are tagged and checked, then the
//!    mesh is rotated rigidly if the axis is not `+z`.
//!
//! # Examples
//! ```
//! use blockfrac_mesh::generate::{generate, BoreholeBox};
//! // A 0.5 x 0.5 x 1 m laboratory sample with 0.1 m edges, no borehole.
//! let m = generate(&BoreholeBox::plain([0.5, 0.5, 1.0], 0.1)).unwrap();
//! assert!(m.boundary.iter().all(|b| b.tag != blockfrac_mesh::BoundaryTag::Wall));
//! // A penny crack of radius 0.25 m on the plane y = 0 of a 2 m cube, 0.03 m edges on
//! // it, 0.2 m far away (`BoreholeBox::sneddon()`).
//! let p = BoreholeBox::penny([2.0, 2.0, 2.0], [0.0, 1.0, 0.0], 0.25, 0.03, 0.2, 0.5);
//! assert!(!generate(&p).unwrap().plane_faces.is_empty());
//! ```

mod delaunay;
mod improve;
mod points;
mod rng;

use crate::{BoundaryFace, BoundaryTag, MeshError, TetMesh, VertexId, TET_FACES};
use std::collections::HashMap;

/// Parameters of the built-in generator: a box, with or without the borehole. Lengths
/// in m.
///
/// The mesh is built in the *well frame*: the box spans `[-size[0]/2, size[0]/2] x
/// [-size[1]/2, size[1]/2] x [0, size[2]]`, the borehole axis is the line
/// `x = y = 0` through the full height. If `axis` is not `+z`, the whole mesh (box and
/// hole) is then rotated rigidly about the origin so that the box's third edge lies along
/// `axis` (the minimal rotation taking `+z` to `axis`): an inclined well is modelled, as
/// usual, in a box aligned with it. Face tags refer to the box's own axes.
///
/// Two kinds of model:
/// - **With the borehole** (`borehole: true`, [`SizeField::Borehole`]; the default,
///   [`BoreholeBox::paper`]): the hole is a prism cut through the full height, graded
///   from the wall by `radius`, `wall_edge`, `far_edge` and `grading_distance`.
/// - **A plain box** (`borehole: false`, [`SizeField::Uniform`] or [`SizeField::Disc`];
///   [`BoreholeBox::plain`], [`BoreholeBox::penny`]): no hole and no `wall` faces, for
///   virtual laboratory tests and verification cases. `radius`, `wall_edge`,
///   `far_edge` and `grading_distance` are then ignored (not even validated); the size
///   field carries its own lengths. `axis`, `seed` and `plane_normal` work as with the
///   hole (the plane still passes through the line `x = y = 0`).
///
/// Other combinations (a hole with a uniform or disc field, a plain box with the
/// borehole field) are parameter errors.
#[derive(Clone, Debug, PartialEq)]
pub struct BoreholeBox {
    /// Box edge lengths along its own x, y and z (the z edge along the well axis), m.
    pub size: [f64; 3],
    /// Unit direction of the borehole axis in the global frame (default `[0, 0, 1]`).
    pub axis: [f64; 3],
    /// Borehole radius, m (ignored without the borehole).
    pub radius: f64,
    /// Nominal edge length far from the wall, m (paper: 0.20 m; borehole field only).
    pub far_edge: f64,
    /// Edge length at the wall, m (about 0.03 m; at least 32 segments around the hole:
    /// the wall polygon has `max(32, ceil(2 pi radius / wall_edge))` sides, rounded up to
    /// even; a `wall_edge` more than 10 % above `2 pi radius / 32` is an error; borehole
    /// field only).
    pub wall_edge: f64,
    /// Radial distance from the wall over which the target edge length grows linearly
    /// from `wall_edge` to `far_edge`, m (borehole field only).
    pub grading_distance: f64,
    /// Seed of the pseudo-random point placement: the same seed gives the same mesh.
    pub seed: u64,
    /// If set, an embedded planar surface of internal faces through the well axis, with
    /// this unit normal (in the well frame; it must be perpendicular to the axis).
    pub plane_normal: Option<[f64; 3]>,
    /// Whether the box has the borehole (default `true`). With `false` the box is solid:
    /// no hole is carved and there are no `wall` faces; `size_field` must then be
    /// [`SizeField::Uniform`] or [`SizeField::Disc`].
    pub borehole: bool,
    /// The target edge length field (default [`SizeField::Borehole`], which the
    /// borehole requires).
    pub size_field: SizeField,
}

/// The target edge length `h(p)` of the generator, m, as a function of the position `p`
/// in the well frame. Edges come out near `h` (median within about 10-20 %); the field
/// must vary slowly (slope `|grad h|` well below 1) for the Poisson-disk sampling to
/// fill space evenly.
#[derive(Clone, Debug, PartialEq)]
pub enum SizeField {
    /// Graded from the borehole wall (the default, with the hole):
    /// `h(r) = min(far_edge, wall_edge + (far_edge - wall_edge) (r - radius) /
    /// grading_distance)`, `r` the distance from the axis, with the [`BoreholeBox`]
    /// fields of those names.
    Borehole,
    /// The same target edge everywhere, m (> 0).
    Uniform(f64),
    /// Refined around a disc (a penny-shaped crack on the embedded plane, say):
    /// `h(p) = min(far, fine + (far - fine) d(p) / grading)`, `d(p)` the distance from
    /// `p` to the disc, m (0 on the disc itself). [`SizeField::disc_at_centre`] builds
    /// the usual one, centred in the box on the plane.
    Disc {
        /// Centre of the disc in the well frame, m (usually the box centre
        /// `[0, 0, size[2] / 2]`, on the plane).
        centre: [f64; 3],
        /// Normal of the disc (well frame; normalised by the generator; usually the
        /// `plane_normal`).
        normal: [f64; 3],
        /// Radius of the disc, m (>= 0).
        radius: f64,
        /// Target edge on the disc, m (> 0).
        fine: f64,
        /// Target edge at the disc's rim (a crack front), m (> 0, <= `fine`; `fine` for
        /// no extra refinement): the edge is also at most `tip + (far - tip) d_rim /
        /// grading`, `d_rim` the distance from the rim circle.
        tip: f64,
        /// Target edge far from the disc, m (>= `fine`).
        far: f64,
        /// Distance from the disc over which the target edge grows linearly from
        /// `fine` to `far`, m (> 0).
        grading: f64,
    },
}

impl SizeField {
    /// A disc field centred at the centre `[0, 0, size[2] / 2]` of a box of `size`, with
    /// unit normal `normal` (the embedded plane's, so the disc lies on the plane).
    pub fn disc_at_centre(
        size: [f64; 3],
        normal: [f64; 3],
        radius: f64,
        fine: f64,
        far: f64,
        grading: f64,
    ) -> Self {
        SizeField::Disc {
            centre: [0.0, 0.0, 0.5 * size[2]],
            normal,
            radius,
            fine,
            tip: fine,
            far,
            grading,
        }
    }
}

impl BoreholeBox {
    /// The paper's model (Hamidi & Mortazavi 2014, Table 1) with the default grading.
    ///
    /// `grading_distance = 0.2 m` is tuned so that the mesh has about the paper's
    /// 79,411 tetrahedra (79.4k-80.0k for seeds 1-3): this generator's far field, with
    /// a median edge of about 0.23 m, already holds about 75k of them, so the graded
    /// zone must be short. The wall edge (0.03 m at r = 0.15 m, 31.4 segments) is
    /// rounded to 32 segments (0.0294 m chords).
    pub fn paper() -> Self {
        BoreholeBox {
            size: [5.0, 5.0, 3.0],
            axis: [0.0, 0.0, 1.0],
            radius: 0.15,
            far_edge: 0.20,
            wall_edge: 0.03,
            grading_distance: 0.2,
            seed: 1,
            plane_normal: None,
            borehole: true,
            size_field: SizeField::Borehole,
        }
    }

    /// A plain box of `size` (m) without the borehole, irregular tetrahedra of target
    /// edge `edge` (m) everywhere, seed 1, no embedded plane: a virtual laboratory
    /// sample. E.g. `plain([1.0, 1.0, 1.0], 0.1)` gives about 7k tetrahedra.
    /// Set `plane_normal`, `seed` or `axis` afterwards as needed.
    pub fn plain(size: [f64; 3], edge: f64) -> Self {
        BoreholeBox {
            size,
            borehole: false,
            size_field: SizeField::Uniform(edge),
            ..Self::paper()
        }
    }

    /// A plain box of `size` (m) without the borehole, with the embedded plane of unit
    /// normal `plane_normal` (perpendicular to z) through the axis, refined around the
    /// disc of radius `disc_radius` centred at the box centre on the plane: target edge
    /// `fine_edge` on the disc, growing linearly to `far_edge` over `grading_distance`
    /// from it (all m). Seed 1.
    pub fn penny(
        size: [f64; 3],
        plane_normal: [f64; 3],
        disc_radius: f64,
        fine_edge: f64,
        far_edge: f64,
        grading_distance: f64,
    ) -> Self {
        BoreholeBox {
            size,
            plane_normal: Some(plane_normal),
            borehole: false,
            size_field: SizeField::disc_at_centre(
                size,
                plane_normal,
                disc_radius,
                fine_edge,
                far_edge,
                grading_distance,
            ),
            ..Self::paper()
        }
    }

    /// The Sneddon penny-crack verification mesh: a 2 x 2 x 2 m box, the plane of normal
    /// `+y`, a disc of radius 0.25 m with 0.03 m edges (about 8 edges across the
    /// radius), growing to 0.2 m over 0.5 m (about 18k tetrahedra, well under a second
    /// in release).
    pub fn sneddon() -> Self {
        Self::penny([2.0, 2.0, 2.0], [0.0, 1.0, 0.0], 0.25, 0.03, 0.2, 0.5)
    }
}

/// The most tetrahedra the generator builds: parameters whose estimate ([`check`])
/// exceeds it are refused before any work (memory and time grow with the count; the
/// paper's model has about 8e4).
pub const MAX_TETRAHEDRA: f64 = 5e7;

/// Parameters of the generator that cannot give a mesh: the [`BoreholeBox`] field at
/// fault and why. [`generate`] returns it as [`MeshError::Parameters`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{reason}")]
pub struct ParameterError {
    /// The field of [`BoreholeBox`] at fault: `size`, `axis`, `radius`, `far_edge`,
    /// `wall_edge`, `grading_distance`, `plane_normal` or `size_field`.
    pub field: &'static str,
    /// Why, naming the field and its value.
    pub reason: String,
}

impl From<ParameterError> for MeshError {
    fn from(e: ParameterError) -> Self {
        MeshError::Parameters(e.reason)
    }
}

/// The checks [`generate`] makes on its parameters before any work, without generating:
/// each in its range, the geometry consistent (the hole well inside the box, the wall
/// polygon of 32 to 4096 segments, the size field slowly varying, the plane through the
/// axis), and the estimated number of tetrahedra at most [`MAX_TETRAHEDRA`].
///
/// Returns that estimate: with the borehole `10 V / far_edge^3`, `V` the box's volume
/// (m3), the far field's density (the generator gives about `8 / h^3`) over the whole
/// box, the graded zone left out; without it `10 * integral of h^-3 dV`. E.g. 93,750
/// for [`BoreholeBox::paper`], whose mesh has about 79.9k tetrahedra.
pub fn check(params: &BoreholeBox) -> Result<f64, ParameterError> {
    validate(params).map(|(_, cells)| cells)
}

/// Generate the mesh.
///
/// Errors: [`MeshError::Parameters`] for parameters that cannot give a mesh (with the
/// parameter named), [`MeshError::Generation`] if a geometric invariant fails (a bug:
/// please report the parameters).
pub fn generate(params: &BoreholeBox) -> Result<TetMesh, MeshError> {
    generate_with_stats(params).map(|(m, _)| m)
}

/// Statistics of a generation run (what the CLI prints).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GenerateStats {
    /// Segments of the wall polygon around the hole (0 without the hole).
    pub wall_segments: usize,
    /// Wall polygon vertices (x, y) in the well frame, m: the hole is the prism
    /// `polygon x [0, size[2]]` (empty without the hole).
    pub wall_polygon: Vec<[f64; 2]>,
    /// Number of quality (smoothing and sliver) passes run.
    pub quality_passes: usize,
    /// Wall-clock time of the whole generation, s.
    pub seconds: f64,
}

/// Generate the mesh and return statistics of the run too.
pub fn generate_with_stats(params: &BoreholeBox) -> Result<(TetMesh, GenerateStats), MeshError> {
    let start = std::time::Instant::now();
    let (g, _) = validate(params)?;
    let mut cloud = points::build(&g, params.seed).map_err(MeshError::Generation)?;
    let (tets, passes) =
        improve::improve(&g, &mut cloud, params.seed).map_err(MeshError::Generation)?;
    let mut mesh = assemble(&g, &cloud, tets)?;
    if let Some(r) = rotation_to(params.axis) {
        for p in &mut mesh.points {
            *p = apply(&r, *p);
        }
    }
    let stats = GenerateStats {
        wall_segments: cloud.segments,
        wall_polygon: cloud.polygon.clone(),
        quality_passes: passes,
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok((mesh, stats))
}

fn validate(p: &BoreholeBox) -> Result<(points::Geom, f64), ParameterError> {
    let err = |field: &'static str, reason: String| Err(ParameterError { field, reason });
    if !p.size.iter().all(|&s| s.is_finite() && s > 0.0) {
        return err(
            "size",
            format!(
                "size {:?} m: every edge must be positive and finite",
                p.size
            ),
        );
    }
    let field = match (p.borehole, &p.size_field) {
        (true, SizeField::Borehole) => None,
        (true, f) => {
            return err(
                "size_field",
                format!(
                    "size_field {f:?}: a box with the borehole needs SizeField::Borehole (graded from the wall); Uniform and Disc are for borehole = false"
                ),
            )
        }
        (false, SizeField::Borehole) => {
            return err(
                "size_field",
                "size_field Borehole grades from the wall, but borehole = false: use SizeField::Uniform or SizeField::Disc"
                    .to_string(),
            )
        }
        (false, f) => Some(f),
    };
    let mut g = match field {
        None => validate_borehole(p)?,
        Some(f) => validate_field(p, f)?,
    };
    let an = crate::quality::norm(p.axis);
    if !(an.is_finite() && an > 0.0) {
        return err(
            "axis",
            format!("axis {:?}: must be a non-zero finite vector", p.axis),
        );
    }
    if ((an - 1.0).abs()) > 1e-6 {
        return err(
            "axis",
            format!("axis {:?}: must be a unit vector (|axis| = {an})", p.axis),
        );
    }
    let volume = p.size[0] * p.size[1] * p.size[2];
    let cells = match field {
        None => volume / (p.far_edge.powi(3) * 0.1),
        Some(f) => estimated_cells(volume, f),
    };
    if cells > MAX_TETRAHEDRA {
        let (name, what) = match field {
            None => ("far_edge", format!("far_edge = {} m", p.far_edge)),
            Some(f) => ("size_field", format!("size_field {f:?}")),
        };
        return err(
            name,
            format!(
                "{what} in a box of {:?} m would give about {cells:.2e} tetrahedra, more than the \
                 generator's limit of {MAX_TETRAHEDRA:.0e}",
                p.size
            ),
        );
    }
    g.plane = match p.plane_normal {
        None => None,
        Some(n) => {
            let nn = crate::quality::norm(n);
            if !(nn.is_finite() && nn > 0.0) {
                return err(
                    "plane_normal",
                    format!("plane_normal {n:?}: must be a non-zero finite vector"),
                );
            }
            if n[2].abs() > 1e-9 * nn {
                return err(
                    "plane_normal",
                    format!(
                        "plane_normal {n:?}: must be perpendicular to the well axis (its z component in the well frame must be 0)"
                    ),
                );
            }
            let n = [n[0] / nn, n[1] / nn, 0.0];
            Some(([-n[1], n[0]], n))
        }
    };
    Ok((g, cells))
}

/// The box with the borehole and its wall-graded field (`plane` left unset).
fn validate_borehole(p: &BoreholeBox) -> Result<points::Geom, ParameterError> {
    let err = |field: &'static str, reason: String| Err(ParameterError { field, reason });
    let fin = |x: f64| x.is_finite();
    for (name, v) in [
        ("radius", p.radius),
        ("far_edge", p.far_edge),
        ("wall_edge", p.wall_edge),
        ("grading_distance", p.grading_distance),
    ] {
        if !(fin(v) && v > 0.0) {
            return err(name, format!("{name} = {v} m: must be positive and finite"));
        }
    }
    if p.wall_edge > p.far_edge {
        return err(
            "wall_edge",
            format!(
                "wall_edge = {} m exceeds far_edge = {} m",
                p.wall_edge, p.far_edge
            ),
        );
    }
    let half_min = 0.5 * p.size[0].min(p.size[1]);
    if p.radius + 2.0 * p.far_edge.max(p.wall_edge * 4.0) > half_min {
        return err(
            "radius",
            format!(
                "radius = {} m is not well inside the box (half width {} m): need radius + 2 far_edge <= half width",
                p.radius, half_min
            ),
        );
    }
    if p.size.iter().any(|&s| s < 2.0 * p.far_edge) {
        return err(
            "size",
            format!(
                "size {:?} m: every box edge must be at least 2 far_edge = {} m",
                p.size,
                2.0 * p.far_edge
            ),
        );
    }
    let segs = std::f64::consts::TAU * p.radius / p.wall_edge;
    if segs > 4096.0 {
        return err(
            "wall_edge",
            format!(
                "wall_edge = {} m gives {segs:.0} segments around the hole (at most 4096)",
                p.wall_edge
            ),
        );
    }
    // At least 32 segments: a wall_edge up to 10 % above 2 pi r / 32 is reduced to it
    // (the paper's 0.03 m at r = 0.15 m gives 31.4 segments, so 32); more is an error.
    let max_wall = std::f64::consts::TAU * p.radius / 32.0;
    if p.wall_edge > 1.1 * max_wall {
        return err(
            "wall_edge",
            format!(
                "wall_edge = {} m gives only {:.1} segments around the hole of radius {} m; at least 32 are needed (wall_edge <= {:.5} m)",
                p.wall_edge,
                std::f64::consts::TAU * p.radius / p.wall_edge,
                p.radius,
                max_wall
            ),
        );
    }
    let wall = p
        .wall_edge
        .min(std::f64::consts::TAU * p.radius / 32.0 * 1.0001);
    Ok(points::Geom {
        hx: 0.5 * p.size[0],
        hy: 0.5 * p.size[1],
        hz: p.size[2],
        hole: true,
        a: p.radius,
        far: p.far_edge,
        wall,
        grading: p.grading_distance,
        field: points::Field::Borehole,
        h_min: wall,
        h_max: p.far_edge,
        lip: (p.far_edge - wall) / p.grading_distance,
        plane: None,
    })
}

/// The plain box and its uniform or disc field (`plane` left unset).
fn validate_field(p: &BoreholeBox, f: &SizeField) -> Result<points::Geom, ParameterError> {
    let err = |field: &'static str, reason: String| Err(ParameterError { field, reason });
    let pos = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(ParameterError {
                field: "size_field",
                reason: format!("size_field {name} = {v} m: must be positive and finite"),
            })
        }
    };
    let (field, h_min, h_max, lip) = match *f {
        SizeField::Borehole => unreachable!("validate sends the borehole field elsewhere"),
        SizeField::Uniform(h) => {
            pos("Uniform edge", h)?;
            (points::Field::Uniform(h), h, h, 0.0)
        }
        SizeField::Disc {
            centre,
            normal,
            radius,
            fine,
            tip,
            far,
            grading,
        } => {
            pos("fine", fine)?;
            pos("tip", tip)?;
            if tip > fine {
                return err(
                    "size_field",
                    format!("size_field tip = {tip} m exceeds fine = {fine} m"),
                );
            }
            pos("far", far)?;
            pos("grading", grading)?;
            if !(radius.is_finite() && radius >= 0.0) {
                return err(
                    "size_field",
                    format!("size_field disc radius = {radius} m: must be >= 0 and finite"),
                );
            }
            if fine > far {
                return err(
                    "size_field",
                    format!("size_field fine = {fine} m exceeds far = {far} m"),
                );
            }
            if !centre.iter().all(|x| x.is_finite()) {
                return err(
                    "size_field",
                    format!("size_field disc centre {centre:?} m: must be finite"),
                );
            }
            let nn = crate::quality::norm(normal);
            if !(nn.is_finite() && nn > 0.0) {
                return err(
                    "size_field",
                    format!("size_field disc normal {normal:?}: must be a non-zero finite vector"),
                );
            }
            let field = points::Field::Disc {
                centre,
                normal: normal.map(|x| x / nn),
                radius,
                fine,
                tip,
                far,
                grading,
            };
            (field, tip, far, (far - tip) / grading)
        }
    };
    if p.size.iter().any(|&s| s < 2.0 * h_max) {
        return err(
            "size",
            format!(
                "size {:?} m: every box edge must be at least twice the largest target edge ({h_max} m)",
                p.size
            ),
        );
    }
    if lip > 1.0 {
        return err(
            "size_field",
            format!(
                "size_field {f:?}: the target edge grows by {lip:.2} m per m, more than 1 (lengthen the grading)"
            ),
        );
    }
    Ok(points::Geom {
        hx: 0.5 * p.size[0],
        hy: 0.5 * p.size[1],
        hz: p.size[2],
        hole: false,
        a: 0.0,
        far: h_max,
        wall: h_min,
        grading: 1.0,
        field,
        h_min,
        h_max,
        lip,
        plane: None,
    })
}

/// An upper estimate of the number of tetrahedra for a uniform or disc field in a box of
/// `volume` (m3): `10 * integral of h^-3 dV` (a regular tetrahedron of edge `h` has
/// volume `0.118 h^3`; the generator gives about `8 / h^3`), the refined zone of a disc
/// counted whole even where it leaves the box.
fn estimated_cells(volume: f64, f: &SizeField) -> f64 {
    match *f {
        SizeField::Borehole => unreachable!("the borehole field has its own estimate"),
        SizeField::Uniform(h) => 10.0 * volume / h.powi(3),
        SizeField::Disc {
            radius,
            tip: fine,
            far,
            grading,
            ..
        } => {
            // Excess of h^-3 over far^-3 within `grading` of the disc: over its two faces
            // (area pi R^2, distance s) and around its rim (in the half plane of the
            // rim circle, at distance s: ring length 2 pi (R + s cos phi)), i.e.
            // integral of (h(s)^-3 - far^-3) (2 pi R^2 + 2 pi s (pi R + 2 s)) ds,
            // by the midpoint rule in ln h (h = fine + (far - fine) s / grading).
            let mut extra = 0.0;
            if far > fine {
                let k = (far - fine) / grading;
                let steps = 2000;
                let dl = (far / fine).ln() / steps as f64;
                for i in 0..steps {
                    let h = fine * ((i as f64 + 0.5) * dl).exp();
                    let s = (h - fine) / k;
                    let ds = h * dl / k;
                    let w = 2.0
                        * std::f64::consts::PI
                        * (radius * radius + s * (std::f64::consts::PI * radius + 2.0 * s));
                    extra += (h.powi(-3) - far.powi(-3)) * w * ds;
                }
            }
            10.0 * (volume / far.powi(3) + extra)
        }
    }
}

/// Carve the hole, tag the boundary, check the protected surfaces.
fn assemble(
    g: &points::Geom,
    cloud: &points::Cloud,
    tets: Vec<[u32; 4]>,
) -> Result<TetMesh, MeshError> {
    let gen = |s: String| Err(MeshError::Generation(s));
    let is_wall = |v: u32| cloud.kind[v as usize] == points::Kind::Wall;
    let tets: Vec<[u32; 4]> = tets
        .into_iter()
        .filter(|t| !t.iter().all(|&v| is_wall(v)))
        .collect();
    // Compact the vertices (unused ones are dropped, order kept).
    let mut used = vec![false; cloud.pts.len()];
    for t in &tets {
        for &v in t {
            used[v as usize] = true;
        }
    }
    let mut map = vec![u32::MAX; cloud.pts.len()];
    let mut points = Vec::new();
    for (i, &u) in used.iter().enumerate() {
        if u {
            map[i] = points.len() as u32;
            points.push(cloud.pts[i]);
        }
    }
    let tets: Vec<[u32; 4]> = tets
        .into_iter()
        .map(|t| t.map(|v| map[v as usize]))
        .collect();
    let mut kind_new = vec![points::Kind::Interior; points.len()];
    for (i, &m) in map.iter().enumerate() {
        if m != u32::MAX {
            kind_new[m as usize] = cloud.kind[i];
        }
    }
    for (i, t) in tets.iter().enumerate() {
        let q = t.map(|v| points[v as usize]);
        if delaunay::orient(q[0], q[1], q[2], q[3]) <= 0.0 {
            return gen(format!("tetrahedron {i} is inverted or flat"));
        }
    }
    // Faces.
    let mut faces: HashMap<[u32; 3], (u32, u8, u32)> = HashMap::with_capacity(tets.len() * 2);
    for (t, v) in tets.iter().enumerate() {
        for (f, fv) in TET_FACES.iter().enumerate() {
            let mut k = [v[fv[0]], v[fv[1]], v[fv[2]]];
            k.sort_unstable();
            let e = faces.entry(k).or_insert((t as u32, f as u8, 0));
            e.2 += 1;
            if e.2 > 2 {
                return gen(format!("face {k:?} is shared by more than two tetrahedra"));
            }
        }
    }
    let key = |t: [u32; 3]| {
        let mut k = t.map(|v| map[v as usize]);
        k.sort_unstable();
        k
    };
    for (what, tris, want) in [
        ("wall", &cloud.wall_tris, 1),
        ("plane", &cloud.plane_tris, 2),
    ] {
        let missing = tris
            .iter()
            .filter(|t| faces.get(&key(**t)).map(|e| e.2) != Some(want))
            .count();
        if missing > 0 {
            return gen(format!(
                "{missing} of {} {what} triangles are not faces of the mesh",
                tris.len()
            ));
        }
    }
    let plane_faces = cloud
        .plane_tris
        .iter()
        .map(|t| t.map(|v| VertexId(map[v as usize])))
        .collect();
    let lo = [-g.hx, -g.hy, 0.0];
    let hi = [g.hx, g.hy, g.hz];
    let mut boundary = Vec::new();
    let mut keys: Vec<([u32; 3], u32, u8)> = faces
        .iter()
        .filter(|(_, e)| e.2 == 1)
        .map(|(k, e)| (*k, e.0, e.1))
        .collect();
    keys.sort_unstable();
    for (k, t, f) in keys {
        let v = tets[t as usize];
        let fv = TET_FACES[f as usize];
        let tri = [v[fv[0]], v[fv[1]], v[fv[2]]];
        let tag = if k
            .iter()
            .all(|&x| kind_new[x as usize] == points::Kind::Wall)
        {
            BoundaryTag::Wall
        } else {
            let on = |d: usize, val: f64| k.iter().all(|&x| points[x as usize][d] == val);
            if on(0, lo[0]) {
                BoundaryTag::XMin
            } else if on(0, hi[0]) {
                BoundaryTag::XMax
            } else if on(1, lo[1]) {
                BoundaryTag::YMin
            } else if on(1, hi[1]) {
                BoundaryTag::YMax
            } else if on(2, lo[2]) {
                BoundaryTag::ZMin
            } else if on(2, hi[2]) {
                BoundaryTag::ZMax
            } else {
                return gen(format!("boundary face {k:?} lies on no boundary"));
            }
        };
        boundary.push(BoundaryFace {
            vertices: tri.map(VertexId),
            tag,
        });
    }
    let walls = boundary
        .iter()
        .filter(|b| b.tag == BoundaryTag::Wall)
        .count();
    if walls != cloud.wall_tris.len() {
        return gen(format!(
            "{walls} wall faces on the boundary, {} expected",
            cloud.wall_tris.len()
        ));
    }
    Ok(TetMesh {
        points,
        tets,
        boundary,
        plane_faces,
    })
}

/// The minimal rotation taking `+z` to `axis` (None if `axis` is `+z`), row-major.
pub fn rotation_to(axis: [f64; 3]) -> Option<[[f64; 3]; 3]> {
    let n = crate::quality::norm(axis);
    let a = [axis[0] / n, axis[1] / n, axis[2] / n];
    if a == [0.0, 0.0, 1.0] {
        return None;
    }
    // Rodrigues with k = z x a / |z x a|, cos = a_z.
    let c = a[2];
    if c <= -1.0 + 1e-15 {
        // Half turn about x.
        return Some([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]);
    }
    let v = [-a[1], a[0], 0.0]; // z x a
    let k = 1.0 / (1.0 + c);
    let vx = [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let vv: f64 = (0..3).map(|m| vx[i][m] * vx[m][j]).sum();
            r[i][j] = if i == j { 1.0 } else { 0.0 } + vx[i][j] + k * vv;
        }
    }
    Some(r)
}

fn apply(r: &[[f64; 3]; 3], p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2])
}
