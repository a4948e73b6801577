//! Virtual laboratory rows: uniaxial compression of a cube of blocks with the reference
//! rock's blocks ([`crate::calibration::lab`] runs the test and defines the
//! effective-joint-spacing estimate these rows compare with).
//!
//! For `kn = ks` uniform the estimate's `c_zz` is `1 / (kn s)` with
//! `s = V / sum_j A_j n_z^2`: the spacing of a joint family normal to the load has
//! `sum A n_z^2 / V = 1 / s`, and the irregular mesh's joints count by how much of their
//! area faces the load. It uses only the mesh and the joint stiffness, nothing computed by
//! the solver.

use blockfrac_sim::testing::ROCK;

use super::{Row, Size, VerifyError};
use blockfrac_sim::calibration::lab::{self, Uniaxial};
use blockfrac_sim::mech::JointStiffness;
use blockfrac_sim::model::BlockModel;

/// The cube of the size: 1 m with 0.1 m edges (smoke), 2 m with 0.1 m edges (full);
/// mesh seed 1.
pub fn cube(size: Size) -> Result<(f64, BlockModel), VerifyError> {
    let sample = lab::Sample {
        edge: 0.1,
        cells: match size {
            Size::Smoke => 10,
            Size::Full => 20,
        },
        seed: 1,
    };
    Ok((sample.side(), sample.model()?))
}

/// Uniaxial compression of the cube `model` (side `l`, m): reference-rock blocks, joints
/// `joints` (the virtual laboratory's test, [`crate::calibration::lab::uniaxial`]).
pub fn uniaxial(
    model: &BlockModel,
    l: f64,
    joints: JointStiffness,
) -> Result<Uniaxial, VerifyError> {
    Ok(lab::uniaxial(model, l, ROCK, joints)?)
}

/// The acceptance rows: with `kn = 1000 E/h` (ks = kn / 2.5), E and nu within 1 % of the
/// block material's; with 3DEC's rule `kn = ks = 10 (K + 4G/3) / h`, the modulus drop
/// `1 - E_m/E_b` within 10 % of the effective-spacing estimate.
pub fn rows(size: Size) -> Result<Vec<Row>, VerifyError> {
    let (l, model) = cube(size)?;
    let name = format!(
        "uniaxial cube {l} m, {} blocks ({})",
        model.blocks.len(),
        if size == Size::Full { "full" } else { "smoke" }
    );
    let e = ROCK.youngs_modulus;
    let stiff = uniaxial(
        &model,
        l,
        JointStiffness::Scaled {
            kn_ratio: 1000.0,
            ks_ratio: 400.0,
            modulus: e,
        },
    )?;
    let rule = uniaxial(
        &model,
        l,
        JointStiffness::Scaled {
            kn_ratio: 10.0,
            ks_ratio: 10.0,
            modulus: ROCK.p_wave_modulus(),
        },
    )?;
    let predicted = 1.0 - 1.0 / (1.0 + e * rule.compliance[0]);
    let drop = 1.0 - rule.modulus / e;
    Ok(vec![
        Row {
            case: name.clone(),
            quantity: "E, GPa, kn = 1000 E/h".into(),
            reference: e / 1e9,
            computed: stiff.modulus / 1e9,
            error: (stiff.modulus / e - 1.0).abs(),
            tolerance: 0.01,
        },
        Row {
            case: name.clone(),
            quantity: "nu, kn = 1000 E/h".into(),
            reference: ROCK.poisson_ratio,
            computed: stiff.poisson,
            error: (stiff.poisson / ROCK.poisson_ratio - 1.0).abs(),
            tolerance: 0.01,
        },
        Row {
            case: name,
            quantity: "modulus drop 1 - E_m/E_b, kn = ks = 10 (K+4G/3)/h vs 1/E_b + 1/(kn s)"
                .into(),
            reference: predicted,
            computed: drop,
            error: (drop / predicted - 1.0).abs(),
            tolerance: 0.10,
        },
    ])
}
