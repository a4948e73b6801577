//! Sneddon: a pre-broken penny of joints under uniform pressure.
//!
//! The box has an embedded plane of faces (normal +y) through its centre, refined around a
//! disc of radius R = 0.25 m. The plane's joints whose centroid lies within R of the
//! centre are broken and open from the start, with the pressure p on both faces; every
//! other joint is intact and stiff (kn = 1000 E/h). The triangulated penny's area A
//! defines its radius `R_eff = sqrt(A / pi)`, the reference radius. Compared with Sneddon
//! (1946): the opening at the knot nearest the centre (against `w(r)` at that knot's
//! radius) and the crack volume `sum_j A_j <[u].n>`.
//!
//! **Status: the 5 % tolerance is not met yet.** The constant-strain blocks converge
//! slowly toward Sneddon (the opening has a square-root tip and the crack faces bend):
//! measured volume errors 24.9 %, 19.8 %, 15.8 % and 11.9 % and centre-opening errors
//! 12.3 %, 9.7 %, 7.9 % and 6.3 % with 8.3, 12.5, 16.6 and 25 edges across the radius
//! (about order 0.7 in h), always too stiff, never overshooting. The rows stay in the
//! table with the tolerance, so `blockfrac verify` reports them failing.

use blockfrac_analytical::cracks::{penny_opening, penny_volume};
use blockfrac_analytical::plane_strain_modulus;
use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_mesh::quality::{dot, norm, sub};

use super::{mech_input, Row, Size, VerifyError, ROCK};
use crate::mech::Mechanics;
use crate::model::{BlockModel, Well};

/// The acceptance rows: opening at the centre within 5 %, crack volume within 5 %.
pub fn rows(size: Size) -> Result<Vec<Row>, VerifyError> {
    rows_with(size, if size == Size::Full { 0.015 } else { 0.03 })
}

/// The rows for a penny meshed with edge `fine` (m) on the disc (smoke 0.03 m, full
/// 0.015 m).
pub fn rows_with(size: Size, fine: f64) -> Result<Vec<Row>, VerifyError> {
    let radius = 0.25;
    let p = BoreholeBox::penny([2.0; 3], [0.0, 1.0, 0.0], radius, fine, 0.2, 0.5);
    let mesh = generate(&p)?;
    let model = BlockModel::build(
        &mesh,
        &Well {
            axis: [0.0, 0.0, 1.0],
            open_hole: [0.0, 0.0],
        },
    )?;
    let centre = [0.0, 0.0, 1.0];
    let open: Vec<bool> = model
        .joints
        .iter()
        .map(|j| j.on_plane && norm(sub(j.centroid, centre)) < radius)
        .collect();
    let pressure = 10e6;
    let input = mech_input(1000.0, [[0.0; 3]; 3], 0.0);
    let mut mech = Mechanics::new(&model, &input, &open)?;
    for (j, &o) in open.iter().enumerate() {
        if o {
            mech.set_joint_pressure(j, pressure);
        }
    }
    mech.solve(&model)?;

    let opening = |c: &crate::model::SubContact, n: [f64; 3]| {
        let [a, b] = c.nodes.map(|x| x.idx());
        let du = [0, 1, 2].map(|k| mech.u[3 * b + k] - mech.u[3 * a + k]);
        dot(du, n)
    };
    let (mut area, mut volume) = (0.0, 0.0);
    let mut nearest = (f64::INFINITY, 0.0, 0usize);
    for (j, jt) in model.joints.iter().enumerate() {
        if !open[j] {
            continue;
        }
        area += jt.area;
        let w: Vec<f64> = jt.contacts.iter().map(|c| opening(c, jt.frame.n)).collect();
        volume += jt.area * w.iter().sum::<f64>() / 3.0;
        for (c, wc) in jt.contacts.iter().zip(&w) {
            let r = norm(sub(model.knots[c.knot.idx()], centre));
            if r < nearest.0 {
                nearest = (r, *wc, 1);
            } else if r == nearest.0 {
                nearest.1 += wc;
                nearest.2 += 1;
            }
        }
    }
    let r_eff = (area / std::f64::consts::PI).sqrt();
    let e_p = plane_strain_modulus(ROCK.youngs_modulus, ROCK.poisson_ratio)?;
    let w_ref = penny_opening(r_eff, pressure, e_p, nearest.0)?;
    let w = nearest.1 / nearest.2 as f64;
    let v_ref = penny_volume(r_eff, pressure, e_p)?;
    let name = format!(
        "Sneddon penny, R_eff {:.4} m = {:.1} edges, {} blocks ({})",
        r_eff,
        r_eff / fine,
        model.blocks.len(),
        if size == Size::Full { "full" } else { "smoke" }
    );
    Ok(vec![
        Row {
            case: name.clone(),
            quantity: format!("opening at the centre (r = {:.4} m), um", nearest.0),
            reference: w_ref * 1e6,
            computed: w * 1e6,
            error: (w / w_ref - 1.0).abs(),
            tolerance: 0.05,
        },
        Row {
            case: name,
            quantity: "crack volume, cm3".into(),
            reference: v_ref * 1e6,
            computed: volume * 1e6,
            error: (volume / v_ref - 1.0).abs(),
            tolerance: 0.05,
        },
    ])
}
