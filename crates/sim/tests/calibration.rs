//! The fictitious-joint calibration (issue 4): targets reached, few iterations, and the
//! result independent of the sample's mesh seed.

use blockfrac_sim::calibration::{calibrate, lab, Calibrated, Settings, Targets};
use blockfrac_sim::joint::JointParams;

/// Joint law with cohesion `c` (Pa) and friction 35 deg.
fn joint(c: f64) -> JointParams {
    JointParams::new(1.0, 1.0, 5e6, c, 35f64.to_radians())
}

fn run(e: f64, nu: f64, t: f64, c: f64, seed: u64) -> (Calibrated, Settings) {
    let s = Settings::new(0.2, seed, joint(c));
    let targets = Targets {
        youngs_modulus: e,
        poisson_ratio: nu,
        tensile_strength: t,
    };
    let c = calibrate(targets, &s).unwrap_or_else(|err| panic!("{err}"));
    (c, s)
}

/// The acceptance: E and nu within 2 %, T within 5 %, at most 10 iterations each; and the
/// rule of thumb (blocks of the rock's own properties) is measurably too soft.
fn check(e: f64, nu: f64, t: f64, cohesion: f64) {
    let (c, s) = run(e, nu, t, cohesion, 1);
    let (ae, anu, at) = c.achieved();
    println!(
        "target E {e:.3e} nu {nu} T {t:.3e}: achieved {ae:.4e} {anu:.4} {at:.4e}, \
         blocks E_b {:.4e} nu_b {:.4}, T_j {:.4e}, iterations {} + {}, {:.1} s",
        c.blocks.youngs_modulus,
        c.blocks.poisson_ratio,
        c.joint_tensile_strength,
        c.elastic.len(),
        c.strength.len(),
        c.seconds
    );
    assert!((ae / e - 1.0).abs() <= 0.02, "E {ae}");
    assert!((anu / nu - 1.0).abs() <= 0.02, "nu {anu}");
    assert!((at / t - 1.0).abs() <= 0.05, "T {at}");
    assert!(c.elastic.len() <= 10 && c.strength.len() <= 10);
    assert!(c.converged(&s));
    // The rule of thumb's assembly is more than 5 % too soft, so the calibration did work.
    assert!(
        c.uncalibrated.0 < 0.95 * e,
        "uncalibrated E {}",
        c.uncalibrated.0
    );
    // The blocks must be stiffer than the rock, and the joints break before the rock.
    assert!(c.blocks.youngs_modulus > e);
    assert!(c.joint_tensile_strength > t);
}

#[test]
fn reference_rock() {
    check(20e9, 0.25, 5e6, 10e6);
}

#[test]
fn shale() {
    check(5e9, 0.3, 2e6, 5e6);
}

#[test]
fn granite() {
    check(60e9, 0.2, 10e6, 30e6);
}

/// The calibrated assembly's E and nu on samples of three mesh seeds: within 2 % of each
/// other (the calibration on seed 1; samples of seeds 1, 2, 3).
#[test]
fn insensitive_to_the_mesh_seed() {
    let (c, s) = run(20e9, 0.25, 5e6, 10e6, 1);
    let mut es = Vec::new();
    let mut nus = Vec::new();
    for seed in 1..=3 {
        let sample = lab::Sample { seed, ..s.sample };
        let model = sample.model().unwrap();
        let u = lab::uniaxial(&model, sample.side(), c.blocks, c.joints()).unwrap();
        println!("seed {seed}: E {:.4e} nu {:.4}", u.modulus, u.poisson);
        es.push(u.modulus);
        nus.push(u.poisson);
    }
    let spread = |v: &[f64]| {
        let max = v.iter().cloned().fold(f64::MIN, f64::max);
        let min = v.iter().cloned().fold(f64::MAX, f64::min);
        max / min - 1.0
    };
    assert!(spread(&es) <= 0.02, "E spread {}", spread(&es));
    assert!(spread(&nus) <= 0.02, "nu spread {}", spread(&nus));
}

/// A joint cohesion too low for the target T: the sample fails in shear whatever the
/// joint tensile strength, and the calibration says so (naming joints.cohesion) instead
/// of iterating to its bound.
#[test]
fn shear_capped_tension_is_reported() {
    let s = Settings::new(0.2, 1, joint(10e6));
    let targets = Targets {
        youngs_modulus: 60e9,
        poisson_ratio: 0.2,
        tensile_strength: 10e6,
    };
    let err = calibrate(targets, &s).expect_err("10 MPa is out of reach with c = 10 MPa");
    let msg = err.to_string();
    assert!(msg.contains("joints.cohesion"), "{msg}");
}
