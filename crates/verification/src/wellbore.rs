//! Stresses around the borehole after excavation: Kirsch (far-field stress, wall at P0)
//! and Lamé (pressurised hole, no far-field stress).
//!
//! Constant-strain blocks give one stress per block, so stresses are compared as
//! volume-weighted averages over bins (a radial interval, an angular window of +-15 deg
//! around a direction and its opposite, and the middle half of the model's height, away
//! from the end faces): the computed average of the blocks' stresses against the average
//! of the analytical solution at the same blocks' centroids, with the same weights.

use blockfrac_analytical::wellbore::{kirsch_general, lame_thick_cylinder, PlaneStress};

use blockfrac_mesh::generate::BoreholeBox;

use blockfrac_sim::testing::{mech_input, model_of};

use super::{borehole_model, Row, Size, VerifyError};
use blockfrac_sim::mech::Mechanics;
use blockfrac_sim::model::BlockModel;

/// Radial bins, in units of the hole radius.
const BINS: [(f64, f64); 4] = [(1.2, 1.5), (1.5, 2.0), (2.0, 3.0), (3.0, 5.0)];
/// Half-width of the angular window, rad.
const HALF_WINDOW: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// Binned (computed, reference) polar stresses, compression-positive, Pa.
struct Binned {
    rr: f64,
    tt: f64,
    rr_ref: f64,
    tt_ref: f64,
    blocks: usize,
}

/// Average the blocks' polar stresses in `r in [lo, hi) a` within the angular window
/// around `theta` (and `theta + pi`), in the middle half of the height.
fn bin(
    model: &BlockModel,
    mech: &Mechanics,
    a: f64,
    height: f64,
    (lo, hi): (f64, f64),
    theta: Option<f64>,
    reference: &dyn Fn(f64, f64) -> Result<(f64, f64), VerifyError>,
) -> Result<Binned, VerifyError> {
    let (mut w, mut rr, mut tt, mut rr_ref, mut tt_ref, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0, 0);
    for (b, blk) in model.blocks.iter().enumerate() {
        let c = [0, 1, 2].map(|k| {
            blk.nodes
                .iter()
                .map(|x| model.node_positions[x.idx()][k])
                .sum::<f64>()
                / 4.0
        });
        if (c[2] - 0.5 * height).abs() > 0.25 * height {
            continue;
        }
        let r = c[0].hypot(c[1]);
        if r < lo * a || r >= hi * a {
            continue;
        }
        let phi = c[1].atan2(c[0]);
        if let Some(th) = theta {
            // Distance to th or th + pi, folded into [0, pi/2].
            let d = (phi - th).rem_euclid(std::f64::consts::PI);
            if d.min(std::f64::consts::PI - d) > HALF_WINDOW {
                continue;
            }
        }
        let s = mech.block_stress(b);
        let (cs, sn) = (phi.cos(), phi.sin());
        let normal =
            |u: [f64; 2]| s[0] * u[0] * u[0] + s[1] * u[1] * u[1] + 2.0 * s[5] * u[0] * u[1];
        let v = blk.volume;
        let (rrr, ttt) = reference(r, phi)?;
        // Compression-positive.
        rr -= v * normal([cs, sn]);
        tt -= v * normal([-sn, cs]);
        rr_ref += v * rrr;
        tt_ref += v * ttt;
        w += v;
        n += 1;
    }
    Ok(Binned {
        rr: rr / w,
        tt: tt / w,
        rr_ref: rr_ref / w,
        tt_ref: tt_ref / w,
        blocks: n,
    })
}

/// Kirsch: sigma_H = 40 MPa at azimuth `azimuth` (rad, from x toward y), sigma_h =
/// 30 MPa, sigma_v = 50 MPa, P0 = 20 MPa, the wall at P0. Hoop stress within 5 % of
/// Kirsch and radial stress within 5 % of sigma_H (error divided by sigma_H), along the
/// sigma_H and sigma_h directions, for r >= 1.2 a.
pub fn kirsch(size: Size, azimuth: f64) -> Result<Vec<Row>, VerifyError> {
    let (s_h_max, s_h_min, s_v, p0) = (40e6, 30e6, 50e6, 20e6);
    let (c, s) = (azimuth.cos(), azimuth.sin());
    // Compression-positive in-plane tensor of sigma_H along (c, s) and sigma_h across.
    let far = PlaneStress {
        sxx: s_h_max * c * c + s_h_min * s * s,
        syy: s_h_max * s * s + s_h_min * c * c,
        sxy: (s_h_max - s_h_min) * c * s,
    };
    let stress0 = [
        [-far.sxx, -far.sxy, 0.0],
        [-far.sxy, -far.syy, 0.0],
        [0.0, 0.0, -s_v],
    ];
    let (p, model) = borehole_model(size)?;
    let input = mech_input(100.0, stress0, p0);
    let mut mech = Mechanics::new(&model, &input, &vec![false; model.joints.len()])?;
    mech.excavate(&model, p0)?;
    let a = p.radius;
    let reference = |r: f64, phi: f64| {
        let k = kirsch_general(a, r, phi, far, p0)?;
        Ok((k.rr, k.tt))
    };
    let name = format!(
        "Kirsch, sigma_H at {:.0} deg ({})",
        azimuth.to_degrees(),
        if size == Size::Full { "full" } else { "smoke" }
    );
    let mut rows = Vec::new();
    for (dir, th) in [
        ("sigma_H", azimuth),
        ("sigma_h", azimuth + std::f64::consts::FRAC_PI_2),
    ] {
        for range in BINS {
            let b = bin(&model, &mech, a, p.size[2], range, Some(th), &reference)?;
            let at = format!(
                "along {dir}, r/a {:.1}-{:.1}, {} blocks",
                range.0, range.1, b.blocks
            );
            rows.push(Row {
                case: name.clone(),
                quantity: format!("hoop stress, MPa, {at}"),
                reference: b.tt_ref / 1e6,
                computed: b.tt / 1e6,
                error: ((b.tt - b.tt_ref) / b.tt_ref).abs(),
                tolerance: 0.05,
            });
            rows.push(Row {
                case: name.clone(),
                quantity: format!("radial stress, MPa (error / sigma_H), {at}"),
                reference: b.rr_ref / 1e6,
                computed: b.rr / 1e6,
                error: ((b.rr - b.rr_ref) / s_h_max).abs(),
                tolerance: 0.05,
            });
        }
    }
    Ok(rows)
}

/// Lamé: no far-field stress, the hole pressurised to 10 MPa: hoop stress within 3 % of
/// Lamé's (tension) for r >= 1.2 a, averaged over full rings. The box's free outer sides
/// keep the hoop stress from decaying to zero as the infinite plate's `-p a^2 / r^2`
/// does, so the reference is the thick-walled cylinder of the same cross-section area.
///
/// The mesh is finer at the wall than the reference model's (2 cm wall edge, grading over
/// 0.5-0.6 m): the Lamé field is only the excavation's perturbation, so the constant-strain
/// blocks' discretisation error shows at its full size there (with the reference grading,
/// 3 cm over 0.2 m, the bin r/a 1.2-1.5 is 13-19 % low).
pub fn lame(size: Size) -> Result<Vec<Row>, VerifyError> {
    let p = match size {
        Size::Full => BoreholeBox {
            size: [5.0, 5.0, 1.0],
            wall_edge: 0.02,
            grading_distance: 0.6,
            ..BoreholeBox::paper()
        },
        Size::Smoke => BoreholeBox {
            size: [3.0, 3.0, 0.6],
            wall_edge: 0.02,
            grading_distance: 0.5,
            ..BoreholeBox::paper()
        },
    };
    let model = &model_of(&p)?;
    let pw = 10e6;
    let input = mech_input(100.0, [[0.0; 3]; 3], 0.0);
    let mut mech = Mechanics::new(model, &input, &vec![false; model.joints.len()])?;
    mech.excavate(model, pw)?;
    let a = p.radius;
    let b_eq = (p.size[0] * p.size[1] / std::f64::consts::PI).sqrt();
    let reference = |r: f64, _phi: f64| Ok(lame_thick_cylinder(a, b_eq, r, pw, 0.0)?);
    let name = format!(
        "Lame, pressurised hole ({})",
        if size == Size::Full { "full" } else { "smoke" }
    );
    let mut rows = Vec::new();
    for range in BINS {
        let b = bin(model, &mech, a, p.size[2], range, None, &reference)?;
        rows.push(Row {
            case: name.clone(),
            quantity: format!(
                "hoop stress, MPa, r/a {:.1}-{:.1}, {} blocks",
                range.0, range.1, b.blocks
            ),
            reference: b.tt_ref / 1e6,
            computed: b.tt / 1e6,
            error: ((b.tt - b.tt_ref) / b.tt_ref).abs(),
            tolerance: 0.03,
        });
    }
    Ok(rows)
}
