//! `fracture.png`: the run's fracture seen normal to its mean plane, each joint of the
//! fracture filled with the colour of its hydraulic aperture (mm), the well over it.
//!
//! The plane's frame: `n` the fracture's mean normal (`FractureGeometry::normal`; the
//! sigma_h direction before there is a fracture, the plane theory expects); the vertical
//! axis of the picture is the well axis projected on the plane (any direction of the plane
//! when the well is normal to it), the horizontal one completes a right-handed frame
//! `(horizontal, vertical, n)`. Coordinates are measured from the origin, on the well
//! axis. The well is drawn as its projection: a strip of the borehole's diameter over the
//! model's length along the axis, or a circle when the well is normal to the plane.

use std::path::Path;

use blockfrac_report::{fracture_plot, FractureMap, FracturePatch};
use blockfrac_sim::coupling::FractureGeometry;
use blockfrac_sim::BlockModel;

use crate::commands::CliError;

/// What the map shows.
pub(super) struct Fracture<'a> {
    /// The fracture's geometry (its mean normal).
    pub geometry: &'a FractureGeometry,
    /// The joints in the fracture.
    pub joints: &'a [usize],
    /// Every joint's hydraulic aperture, m.
    pub apertures: &'a [f64],
    /// Unit sigma_h direction (the plane's normal without a fracture).
    pub sigma_h: [f64; 3],
    /// Unit well axis, through the origin.
    pub axis: [f64; 3],
    /// Borehole radius, m.
    pub radius: f64,
    /// The time shown, s.
    pub time: f64,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(a, a).sqrt();
    (n > 1e-9).then(|| a.map(|x| x / n))
}

/// The picture's frame `(horizontal, vertical)` in the plane of unit normal `n`, the
/// vertical along the projection of `axis` (module docs).
pub(super) fn frame(n: [f64; 3], axis: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let along = |d: [f64; 3]| {
        let s = dot(d, n);
        unit([0, 1, 2].map(|i| d[i] - s * n[i]))
    };
    let vertical = along(axis)
        .or_else(|| along([1.0, 0.0, 0.0]))
        .or_else(|| along([0.0, 1.0, 0.0]))
        .unwrap_or([0.0, 0.0, 1.0]);
    (cross(vertical, n), vertical)
}

/// Write the map of `f` on `model` to `path`.
pub(super) fn write(path: &Path, model: &BlockModel, f: &Fracture) -> Result<(), CliError> {
    let n = unit(f.geometry.normal).unwrap_or(f.sigma_h);
    let (h, v) = frame(n, f.axis);
    let project = |x: [f64; 3]| (dot(x, h), dot(x, v));
    let faces: Vec<FracturePatch> = f
        .joints
        .iter()
        .map(|&j| FracturePatch {
            corners: model.joints[j]
                .contacts
                .map(|c| project(model.node_positions[c.nodes[0].idx()])),
            value: 1e3 * f.apertures[j],
        })
        .collect();
    let (lo, hi) = model
        .node_positions
        .iter()
        .map(|&x| dot(x, f.axis))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |r, s| {
            (r.0.min(s), r.1.max(s))
        });
    let ends = [lo, hi].map(|s| project(f.axis.map(|a| s * a)));
    let d = (ends[1].0 - ends[0].0, ends[1].1 - ends[0].1);
    let len = (d.0 * d.0 + d.1 * d.1).sqrt();
    let r = f.radius;
    let well: Vec<(f64, f64)> = if len > r {
        let p = (-d.1 / len * r, d.0 / len * r);
        vec![
            (ends[0].0 + p.0, ends[0].1 + p.1),
            (ends[1].0 + p.0, ends[1].1 + p.1),
            (ends[1].0 - p.0, ends[1].1 - p.1),
            (ends[0].0 - p.0, ends[0].1 - p.1),
        ]
    } else {
        (0..48)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 48.0;
                (ends[0].0 + r * t.cos(), ends[0].1 + r * t.sin())
            })
            .collect()
    };
    let g = f.geometry;
    let title = if g.joints == 0 {
        format!("fracture at t = {:.1} s", f.time)
    } else {
        format!(
            "fracture at t = {:.1} s: {} joints, {:.2} m2, normal {:.1} deg from sigma_h",
            f.time, g.joints, g.area, g.angle_to_sigma_h
        )
    };
    let map = FractureMap {
        title: &title,
        x_label: "across the well axis, m",
        y_label: "along the well axis, m",
        value_label: "aperture, mm",
        faces: &faces,
        well: &well,
    };
    fracture_plot(path, &map).map_err(|e| CliError::Failed(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vertical fracture normal to x around a vertical well: the picture's vertical is
    /// the well axis, its horizontal y, the frame right-handed with the normal.
    #[test]
    fn the_frame_of_a_vertical_fracture_has_the_well_upright() {
        let (h, v) = frame([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
        assert_eq!(v, [0.0, 0.0, 1.0]);
        assert_eq!(h, [0.0, 1.0, 0.0]);
        // A horizontal fracture: the well is normal to it, the frame still orthonormal.
        let (h, v) = frame([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]);
        assert!(dot(h, v).abs() < 1e-12 && dot(h, [0.0, 0.0, 1.0]).abs() < 1e-12);
        assert!((dot(h, h) - 1.0).abs() < 1e-12 && (dot(v, v) - 1.0).abs() < 1e-12);
    }
}
