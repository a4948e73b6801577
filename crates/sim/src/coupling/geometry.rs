//! The hydraulic fracture's geometry: the joints that have failed and opened past `a0`
//! (the paper's criterion, Hamidi & Mortazavi 2014).

use crate::joint::{FailureMode, JointState};
use crate::model::BlockModel;

/// Geometry of the hydraulic fracture at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FractureGeometry {
    /// Joints in the fracture (failed, aperture above `a0`).
    pub joints: usize,
    /// Their area, m2.
    pub area: f64,
    /// Fluid volume in them, `sum a A`, m3.
    pub volume: f64,
    /// Mean unit normal: the principal direction of the area-weighted orientation tensor
    /// `sum A n n^T` (sign-free), global frame; zero when there is no fracture.
    pub normal: [f64; 3],
    /// Angle between the mean normal and the sigma_h direction, deg (0: the fracture opens
    /// against sigma_h, as theory says); NaN without a fracture.
    pub angle_to_sigma_h: f64,
    /// Extent of the fracture joints' centroids along x, y, z (global), m.
    pub extent: [f64; 3],
    /// Largest distance of a fracture joint's centroid from the well axis, m.
    pub max_distance: f64,
    /// Largest hydraulic aperture in the fracture, m.
    pub max_aperture: f64,
    /// Joints failed (in any state now) in tension and in shear.
    pub failed: (usize, usize),
    /// Whether a fracture joint touches the model's outer boundary.
    pub reached_boundary: bool,
}

/// The principal eigenvector of a symmetric 3 x 3 matrix (largest eigenvalue), by power
/// iteration from the column of the largest diagonal entry.
fn principal(m: &[[f64; 3]; 3]) -> [f64; 3] {
    let k = (0..3)
        .max_by(|&a, &b| m[a][a].total_cmp(&m[b][b]))
        .unwrap_or(0);
    let mut v = [m[0][k], m[1][k], m[2][k]];
    for _ in 0..200 {
        let w = [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2]);
        let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        if n == 0.0 {
            return [0.0; 3];
        }
        v = w.map(|x| x / n);
    }
    v
}

/// Whether joint `j` is in the hydraulic fracture: failed (in any state now) and open
/// past its zero-stress aperture, `aperture > a0` (m).
pub fn in_fracture(state: &JointState, aperture: f64, a0: f64) -> bool {
    state.is_broken() && aperture > a0
}

/// The fracture of `model` given each joint's state and hydraulic aperture (m), the
/// zero-stress aperture of each joint `a0` (m), the unit sigma_h direction, the well axis
/// (unit vector through the origin) and which joints touch the outer boundary.
pub fn fracture_geometry(
    model: &BlockModel,
    states: &[JointState],
    apertures: &[f64],
    a0: impl Fn(usize) -> f64,
    sigma_h_dir: [f64; 3],
    axis: [f64; 3],
    on_boundary: &[bool],
) -> FractureGeometry {
    let mut g = FractureGeometry::default();
    let mut m = [[0.0; 3]; 3];
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (j, st) in states.iter().enumerate() {
        if let Some(b) = st.broken() {
            match b.mode {
                FailureMode::Tension => g.failed.0 += 1,
                FailureMode::Shear => g.failed.1 += 1,
            }
        } else {
            continue;
        }
        let a = apertures[j];
        if !in_fracture(st, a, a0(j)) {
            continue;
        }
        let jt = &model.joints[j];
        g.joints += 1;
        g.area += jt.area;
        g.volume += a * jt.area;
        g.max_aperture = g.max_aperture.max(a);
        let n = jt.frame.n;
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] += jt.area * n[r] * n[c];
            }
        }
        let x = jt.centroid;
        for a in 0..3 {
            lo[a] = lo[a].min(x[a]);
            hi[a] = hi[a].max(x[a]);
        }
        let along = x[0] * axis[0] + x[1] * axis[1] + x[2] * axis[2];
        let r = [0, 1, 2].map(|a| x[a] - along * axis[a]);
        g.max_distance = g
            .max_distance
            .max((r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt());
        g.reached_boundary |= on_boundary[j];
    }
    if g.joints == 0 {
        g.angle_to_sigma_h = f64::NAN;
        return g;
    }
    g.normal = principal(&m);
    let c = (g.normal[0] * sigma_h_dir[0]
        + g.normal[1] * sigma_h_dir[1]
        + g.normal[2] * sigma_h_dir[2])
        .abs()
        .min(1.0);
    g.angle_to_sigma_h = c.acos().to_degrees();
    g.extent = [0, 1, 2].map(|a| hi[a] - lo[a]);
    g
}
