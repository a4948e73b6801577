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
//! **Resolution.** The constant-strain blocks converge slowly toward Sneddon where the
//! opening has its square-root tip: with a uniform edge across the penny the volume is
//! 24.9 %, 19.8 %, 15.8 % and 11.9 % low with 8.3, 12.5, 16.6 and 25 edges across the
//! radius. Refining at the crack front ([`SizeField::Disc`]'s `tip`) is what pays:
//!
//! | disc edge | front edge | blocks | centre opening | volume |
//! | --- | --- | --- | --- | --- |
//! | 30 mm | 30 mm | 15,107 | 12.3 % | 24.9 % |
//! | 30 mm | 10 mm | 27,226 | 7.4 % | 14.0 % |
//! | 30 mm | 2.5 mm | 88,137 | 4.4 % | 7.0 % |
//! | 15 mm | 1.5 mm | 148,741 | 3.7 % | 5.6 % |
//! | 30 mm | 0.8 mm | 258,751 | 4.4 % | 5.3 % |
//! | 15 mm | 0.8 mm | 266,000 | 3.5 % | 4.8 % |
//!
//! always too stiff. The full size is the last line (R = 16.7 disc edges); there is no
//! smoke size (the 5 % needs those 266k blocks, a minute or two), so `cargo test` checks the
//! convergence on small meshes instead.

use blockfrac_analytical::cracks::{penny_opening, penny_volume};
use blockfrac_analytical::plane_strain_modulus;
use blockfrac_mesh::generate::{BoreholeBox, SizeField};
use blockfrac_mesh::quality::{dot, norm, sub};

use blockfrac_sim::testing::{mech_input, model_without_well, ROCK};

use super::{Row, Size, VerifyError};
use blockfrac_sim::mech::Mechanics;

/// Put the pressure `p` (Pa, compression-positive) on both faces of every joint `open`
/// marks (a pre-cut crack).
pub(crate) fn pressurise(mech: &mut Mechanics, open: &[bool], p: f64) {
    for (j, _) in open.iter().enumerate().filter(|(_, &o)| o) {
        mech.set_joint_pressure(j, p);
    }
}

/// The acceptance rows at full size (disc edge 15 mm, front edge 0.8 mm): opening at the
/// centre within 5 %, crack volume within 5 %.
pub fn rows() -> Result<Vec<Row>, VerifyError> {
    rows_with_tip(Size::Full, 0.015, 0.0008)
}

/// The rows for a penny meshed with edge `fine` on the disc and `tip` at its front, m.
pub fn rows_with_tip(size: Size, fine: f64, tip: f64) -> Result<Vec<Row>, VerifyError> {
    let radius = 0.25;
    let mut p = BoreholeBox::penny([2.0; 3], [0.0, 1.0, 0.0], radius, fine, 0.2, 0.5);
    if let SizeField::Disc { tip: t, .. } = &mut p.size_field {
        *t = tip;
    }
    let model = model_without_well(&p)?;
    let centre = [0.0, 0.0, 1.0];
    let open: Vec<bool> = model
        .joints
        .iter()
        .map(|j| j.on_plane && norm(sub(j.centroid, centre)) < radius)
        .collect();
    let pressure = 10e6;
    let input = mech_input(1000.0, [[0.0; 3]; 3], 0.0);
    let mut mech = Mechanics::new(&model, &input, &open)?;
    pressurise(&mut mech, &open, pressure);
    mech.solve(&model)?;

    let opening = |c: &blockfrac_sim::model::SubContact, n: [f64; 3]| {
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
