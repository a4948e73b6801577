//! The flow network: knots and linear-triangle flow elements, with their P1 geometry.

use blockfrac_mesh::quality::{cross, dot, norm, sub};

use super::FlowError;
use crate::ids::{JointId, KnotId};
use crate::model::{BlockModel, FaceTag};

/// Number of outer sides of the box (`FaceTag::Outer`), in [`FaceTag::ALL`] order:
/// xmin, xmax, ymin, ymax, zmin, zmax.
pub const OUTER_SIDES: usize = 6;

/// The flow network: knots (mesh vertices) and flow elements (triangles, one per joint).
///
/// It is geometry and topology only; apertures, pressures and the boundary conditions
/// live in the solver. Build it from a [`BlockModel`] ([`FlowNetwork::from_model`],
/// [`FlowNetwork::from_model_joints`]) or from any set of triangles
/// ([`FlowNetwork::from_triangles`]). Only knots used by at least one element are kept.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowNetwork {
    /// Position of every network knot, m.
    pub knot_positions: Vec<[f64; 3]>,
    /// The model knot of every network knot (for [`FlowNetwork::from_triangles`], the
    /// index of the input point).
    pub knot_model: Vec<KnotId>,
    /// The three network knots of every element.
    pub elements: Vec<[u32; 3]>,
    /// The joint of every element (for [`FlowNetwork::from_triangles`], `JointId(e)`).
    pub element_joint: Vec<JointId>,
    /// Area of every element, m2 (> 0).
    pub areas: Vec<f64>,
    /// The P1 geometric conductance of every element, `G_ij = A grad N_i . grad N_j`,
    /// dimensionless, stored as `[G00, G11, G22, G01, G02, G12]`. The element's conductance
    /// matrix is `T G` with `T = a^3/(12 mu)` (m3/(Pa.s)); its rows sum to zero.
    pub geometric: Vec<[f64; 6]>,
    /// Whether each knot is on the open-hole wall (tied to the well pressure).
    pub well_knot: Vec<bool>,
    /// Bitmask of the outer sides each knot lies on: bit `i` for side `i` of
    /// [`OUTER_SIDES`] (the order of [`FaceTag::ALL`]).
    pub outer_sides: Vec<u8>,
}

/// `[G00, G11, G22, G01, G02, G12]` of a triangle and its area: with `e_i` the edge
/// opposite vertex `i` (`e_0 = p2 - p1`, ...), `A grad N_i . grad N_j = e_i . e_j / (4 A)`.
fn p1_geometry(p: [[f64; 3]; 3]) -> ([f64; 6], f64) {
    let e = [sub(p[2], p[1]), sub(p[0], p[2]), sub(p[1], p[0])];
    let area = 0.5 * norm(cross(e[2], sub(p[2], p[0])));
    let f = 1.0 / (4.0 * area);
    (
        [
            dot(e[0], e[0]) * f,
            dot(e[1], e[1]) * f,
            dot(e[2], e[2]) * f,
            dot(e[0], e[1]) * f,
            dot(e[0], e[2]) * f,
            dot(e[1], e[2]) * f,
        ],
        area,
    )
}

impl FlowNetwork {
    /// `offset` plus the mean of `knot_values` over each element's three knots, into
    /// `out` (one per element): the joint pressure the mechanics applies is the mean of
    /// its knots' pressures.
    pub fn element_means_into(&self, knot_values: &[f64], offset: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend(
            self.elements
                .iter()
                .map(|t| offset + t.iter().map(|&k| knot_values[k as usize]).sum::<f64>() / 3.0),
        );
    }

    /// Whether each of the `joints` joints has an element with a knot on an outer side of
    /// the model (false for joints outside the network).
    pub fn joints_on_boundary(&self, joints: usize) -> Vec<bool> {
        let mut on = vec![false; joints];
        for (e, jid) in self.element_joint.iter().enumerate() {
            on[jid.idx()] = self.elements[e]
                .iter()
                .any(|&k| self.outer_sides[k as usize] != 0);
        }
        on
    }

    /// The network of every joint of `model`.
    pub fn from_model(model: &BlockModel) -> Result<FlowNetwork, FlowError> {
        Self::from_model_joints(model, |_| true)
    }

    /// The network of the joints of `model` for which `select` is true (e.g.
    /// `|j| model.joints[j.idx()].on_plane` for a planar fracture alone). Open-hole knots
    /// are the knots of the [`FaceTag::OpenHole`] faces; the cased wall has no connection.
    pub fn from_model_joints(
        model: &BlockModel,
        select: impl Fn(JointId) -> bool,
    ) -> Result<FlowNetwork, FlowError> {
        let nk = model.knots.len();
        let mut well = vec![false; nk];
        let mut sides = vec![0u8; nk];
        for f in &model.boundary {
            for n in f.nodes {
                let k = model.node_knot[n.idx()].idx();
                match f.tag {
                    FaceTag::OpenHole => well[k] = true,
                    FaceTag::Outer(_) => sides[k] |= 1 << f.tag.code(),
                    FaceTag::Cased => {}
                }
            }
        }
        let mut tris = Vec::new();
        let mut joints = Vec::new();
        for (j, jt) in model.joints.iter().enumerate() {
            if select(JointId(j as u32)) {
                tris.push(jt.contacts.map(|c| c.knot.0));
                joints.push(JointId(j as u32));
            }
        }
        Self::build(&model.knots, &tris, joints, &well, &sides)
    }

    /// A network from any triangles: `points`, m; `triangles` index `points`;
    /// `well_knot[k]` ties point `k` to the well; `outer_sides[k]` is its bitmask of
    /// outer sides (see [`FlowNetwork::outer_sides`]; e.g. bit 0 for the rim of a disc,
    /// drained or not by the solver's boundary setting for side 0).
    pub fn from_triangles(
        points: &[[f64; 3]],
        triangles: &[[u32; 3]],
        well_knot: &[bool],
        outer_sides: &[u8],
    ) -> Result<FlowNetwork, FlowError> {
        if well_knot.len() != points.len() || outer_sides.len() != points.len() {
            return Err(FlowError::Network(format!(
                "{} points but {} well flags and {} side masks",
                points.len(),
                well_knot.len(),
                outer_sides.len()
            )));
        }
        let joints = (0..triangles.len() as u32).map(JointId).collect();
        Self::build(points, triangles, joints, well_knot, outer_sides)
    }

    fn build(
        points: &[[f64; 3]],
        triangles: &[[u32; 3]],
        element_joint: Vec<JointId>,
        well: &[bool],
        sides: &[u8],
    ) -> Result<FlowNetwork, FlowError> {
        let np = points.len();
        let mut local = vec![u32::MAX; np];
        let mut knot_model = Vec::new();
        let mut elements = Vec::with_capacity(triangles.len());
        let mut areas = Vec::with_capacity(triangles.len());
        let mut geometric = Vec::with_capacity(triangles.len());
        for (e, t) in triangles.iter().enumerate() {
            if let Some(&v) = t.iter().find(|&&v| v as usize >= np) {
                return Err(FlowError::Network(format!(
                    "element {e} refers to knot {v}, but there are {np} knots"
                )));
            }
            let (g, area) = p1_geometry(t.map(|v| points[v as usize]));
            if area.is_nan() || area <= 0.0 || g.iter().any(|x| !x.is_finite()) {
                return Err(FlowError::Network(format!(
                    "element {e} (knots {t:?}) is degenerate: area {area:e} m2"
                )));
            }
            elements.push(t.map(|v| {
                let l = &mut local[v as usize];
                if *l == u32::MAX {
                    *l = knot_model.len() as u32;
                    knot_model.push(KnotId(v));
                }
                *l
            }));
            areas.push(area);
            geometric.push(g);
        }
        Ok(FlowNetwork {
            knot_positions: knot_model.iter().map(|k| points[k.idx()]).collect(),
            well_knot: knot_model.iter().map(|k| well[k.idx()]).collect(),
            outer_sides: knot_model.iter().map(|k| sides[k.idx()]).collect(),
            knot_model,
            elements,
            element_joint,
            areas,
            geometric,
        })
    }

    /// Number of knots.
    pub fn knot_count(&self) -> usize {
        self.knot_positions.len()
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.elements.len()
    }
}
