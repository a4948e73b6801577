//! The stress intensity along a pre-cut penny's front: what growth by toughness reads.
//!
//! A box with the mesher's embedded plane (normal +y) through its centre, meshed with
//! blocks of edge `h` on a disc a little larger than the penny and coarser away from
//! it. The plane's joints whose centroid lies within `R` of the centre are cut (broken,
//! open) and carry the pressure `p` on both faces; the rest of the model is intact, with
//! the reference case's fictitious joints (`kn = ks = 10 (K + 4G/3) / h`) and its
//! calibrated blocks, so that the assembly is the rock `E` = 20 GPa, `nu` = 0.25. Every
//! joint has the rock's toughness, so every intact joint that shares an edge with a cut
//! joint is on the front and gets an estimate
//! (`blockfrac_sim::mech::fracture::FrontEstimate`). Compared: `K_I` of the front's
//! in-plane estimates (the cut joint and the intact joint both on the plane) against
//! Sneddon's `K = 2 p sqrt(R_eff / pi)`, `R_eff = sqrt(A / pi)` of the cut area `A`: the
//! RMS and the largest relative error over the front.

use blockfrac_analytical::plane_strain_modulus;

use blockfrac_sim::joint::Toughness;
use blockfrac_sim::mech::element::Elastic;
use blockfrac_sim::mech::fracture::{FrontEstimate, FIT_RESPONSE, FRONT_SETBACK};
use blockfrac_sim::mech::{JointStiffness, Mechanics};
use blockfrac_sim::testing::{mech_input, pre_cut_penny, toughness_params, ROCK};

use super::{Row, Size, VerifyError};

/// The reference case's calibrated blocks (`examples/paper_xlot.toml`, `[blocks]`): with
/// its joints they make the rock `ROCK`.
pub const REFERENCE_BLOCKS: Elastic = Elastic {
    youngs_modulus: 23.58e9,
    poisson_ratio: 0.2948,
};

/// The reference case's joint stiffness ratio: `kn = ks = 10 (K + 4G/3) / h`, with
/// `K + 4G/3` = 24 GPa for `ROCK`, i.e. 12 E / h.
pub const REFERENCE_KN_RATIO: f64 = 12.0;

/// The reference case's blocks and fictitious joints: [`REFERENCE_BLOCKS`] and
/// `kn = ks = REFERENCE_KN_RATIO E / h`.
pub fn reference_assembly() -> (Elastic, JointStiffness) {
    (
        REFERENCE_BLOCKS,
        JointStiffness::Scaled {
            kn_ratio: REFERENCE_KN_RATIO,
            ks_ratio: REFERENCE_KN_RATIO,
            modulus: ROCK.youngs_modulus,
        },
    )
}

/// The front of one pre-cut penny.
#[derive(Clone, Debug, PartialEq)]
pub struct PennyFront {
    /// Penny radius from the cut area, m.
    pub radius: f64,
    /// Block edge around the penny, m.
    pub edge: f64,
    /// Blocks in the model.
    pub blocks: usize,
    /// Sneddon's `K = 2 p sqrt(R / pi)`, Pa m^0.5.
    pub reference: f64,
    /// The in-plane front estimates.
    pub estimates: Vec<FrontEstimate>,
}

impl PennyFront {
    /// RMS of `K_I / K - 1` over the estimates.
    pub fn rms_error(&self) -> f64 {
        let n = self.estimates.len().max(1) as f64;
        (self
            .estimates
            .iter()
            .map(|e| (e.k_i / self.reference - 1.0).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    }

    /// Largest `|K_I / K - 1|`.
    pub fn worst_error(&self) -> f64 {
        self.estimates
            .iter()
            .map(|e| (e.k_i / self.reference - 1.0).abs())
            .fold(0.0, f64::max)
    }

    /// Mean of `K_I / K`.
    pub fn mean_ratio(&self) -> f64 {
        self.estimates.iter().map(|e| e.k_i).sum::<f64>()
            / (self.estimates.len().max(1) as f64 * self.reference)
    }
}

/// Cut a penny of radius `radius` on blocks of edge `edge`, pressurise it and estimate
/// the stress intensity along its front (module docs).
pub fn penny_front(radius: f64, edge: f64) -> Result<PennyFront, VerifyError> {
    let (model, cut) = pre_cut_penny(radius, edge)?;
    let pressure = 10e6;
    let mut input = mech_input(REFERENCE_KN_RATIO, [[0.0; 3]; 3], 0.0);
    (input.elastic, input.joints) = reference_assembly();
    let mut mech = Mechanics::new(&model, &input, &cut)?;
    let e_p = plane_strain_modulus(ROCK.youngs_modulus, ROCK.poisson_ratio)?;
    let toughness = Toughness {
        k_ic: 1.5e6,
        plane_modulus: e_p,
    };
    mech.set_joint_params(&model, toughness_params(&model, &input, toughness))?;
    crate::crack::pressurise(&mut mech, &cut, pressure);
    mech.solve(&model)?;
    let area: f64 = model
        .joints
        .iter()
        .zip(&cut)
        .filter(|(_, &c)| c)
        .map(|(j, _)| j.area)
        .sum();
    let r_eff = (area / std::f64::consts::PI).sqrt();
    let estimates = mech
        .front_estimates(&model)
        .into_iter()
        .filter(|e| model.joints[e.joint].on_plane && cut[e.cracked])
        .collect();
    Ok(PennyFront {
        radius: r_eff,
        edge,
        blocks: model.blocks.len(),
        reference: 2.0 * pressure * (r_eff / std::f64::consts::PI).sqrt(),
        estimates,
    })
}

/// The rows: RMS and worst error of `K_I` along the front. Smoke: R = 0.5 m on 0.2 m
/// blocks (2.5 blocks, as in the reference model; RMS within 20 %). Full: R = 0.5 and
/// 1.0 m on 0.2 and 0.1 m blocks (RMS within 10 %, worst within 20 %, where R is at
/// least 5 blocks; RMS within 20 % at 2.5 blocks).
pub fn rows(size: Size) -> Result<Vec<Row>, VerifyError> {
    let cases: &[(f64, f64)] = match size {
        Size::Smoke => &[(0.5, 0.2)],
        Size::Full => &[(0.5, 0.2), (0.5, 0.1), (1.0, 0.2), (1.0, 0.1)],
    };
    let mut rows = Vec::new();
    for &(radius, edge) in cases {
        let f = penny_front(radius, edge)?;
        let coarse = radius / edge < 4.99;
        let case = format!(
            "pre-cut penny R {radius} m ({:.1} blocks), {} blocks, {} front estimates",
            radius / edge,
            f.blocks,
            f.estimates.len()
        );
        rows.push(Row {
            case: case.clone(),
            quantity: "K_I along the front, RMS error, MPa m^0.5".into(),
            reference: f.reference / 1e6,
            computed: f.mean_ratio() * f.reference / 1e6,
            error: f.rms_error(),
            tolerance: if coarse { 0.2 } else { 0.1 },
        });
        if !coarse {
            rows.push(Row {
                case,
                quantity: "K_I along the front, worst error, MPa m^0.5".into(),
                reference: f.reference / 1e6,
                computed: f.mean_ratio() * f.reference / 1e6,
                error: f.worst_error(),
                tolerance: 0.2,
            });
        }
    }
    Ok(rows)
}

/// The calibration of the front's fit (`blockfrac_sim::mech::fracture`, "Calibration"),
/// measured again: `(c, kappa)` of `K_fit = c K sqrt(1 - kappa l / R)` by least squares
/// of `(K_fit / K)^2` against `l / R` over pennies of radius `radii` on blocks of `edge`
/// (`K_fit` the estimate times its calibration factor; `l` the front edges' length).
pub fn fit_calibration(radii: &[f64], edge: f64) -> Result<(f64, f64), VerifyError> {
    let mut pts = Vec::new();
    for &r in radii {
        let f = penny_front(r, edge)?;
        let n = f.estimates.len() as f64;
        let (mut ratio, mut lr) = (0.0, 0.0);
        for e in &f.estimates {
            let x = e.edge_length / e.fracture_radius;
            let factor = FIT_RESPONSE * (1.0 - FRONT_SETBACK * x).max(0.1).sqrt();
            ratio += e.k_i * factor / f.reference / n;
            lr += x / n;
        }
        pts.push((lr, ratio * ratio));
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let c2 = my - slope * mx;
    Ok((c2.sqrt(), -slope / c2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The constants of the fit are what pennies of 3, 4 and 7.5 blocks measure.
    #[test]
    fn the_fit_calibration_is_what_the_pennies_measure() {
        let (c, kappa) = fit_calibration(&[0.6, 0.8, 1.5], 0.2).unwrap();
        assert!((c / FIT_RESPONSE - 1.0).abs() < 0.02, "c = {c}");
        assert!(
            (kappa / FRONT_SETBACK - 1.0).abs() < 0.05,
            "kappa = {kappa}"
        );
    }

    /// The smoke row: R = 0.5 m on 0.2 m blocks, K_I along the front within 20 % RMS.
    /// The full-size rows (`blockfrac verify --full` runs them too; about 15 s).
    #[test]
    #[ignore]
    fn penny_front_full() {
        let rows = rows(Size::Full).unwrap();
        for r in &rows {
            println!("{r}");
        }
        assert!(rows.iter().all(|r| r.pass()));
    }

    #[test]
    fn penny_front_on_reference_blocks() {
        let rows = rows(Size::Smoke).unwrap();
        for r in &rows {
            assert!(r.pass(), "{r}");
        }
    }
}
