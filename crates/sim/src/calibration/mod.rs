//! Fictitious-joint calibration: block and joint properties that make the assembly of
//! blocks and joints behave as the intact rock (Kulatilake et al. 1993 posed the
//! question for 3DEC's fictitious joints).
//!
//! **Why the rule of thumb is too soft.** Every block face is a joint, and each joint adds
//! its opening and slip to the blocks' strain: for blocks of the rock's own `E` and
//! `nu`, the assembly is softer, `1/E_m = 1/E + 1/(kn s)` for a family of spacing `s`
//! (3DEC manual, "Joint Properties"). 3DEC's rule `kn = ks = 10 (K + 4G/3) / h` makes the
//! joint compliance about a tenth of the blocks' per block, and the irregular mesh has
//! joints in every orientation and about two joint crossings per block length along any
//! line: the assembly comes out 13-14 % too soft (the [`lab`] tests) and its Poisson
//! ratio shifts too. Stiffer joints shrink the error but never remove it.
//!
//! **What the calibration does.** The joints keep a stiffness proportional to the local
//! block size, `kn_j = lambda_n M / h_j`, `ks_j = lambda_s M / h_j` (`M = K + 4G/3` of
//! the target rock; the ratios default to the rule's 10), so the joint compliance per
//! unit length is the same everywhere and the assembly's moduli do not depend on the
//! block size (a similar mesh of any size gives the same `E_m`, `nu_m`). Two targets
//! (`E`, `nu`) fix two unknowns, the blocks' `E_b` and `nu_b`: the blocks are made stiffer
//! so that blocks plus joints equal the rock. The start is the closed form of the
//! effective-spacing estimate ([`lab`] module docs): `1/E_b = 1/E - c_zz`,
//! `nu_b / E_b = nu / E + c_xz`. The iteration is Broyden's secant method in the
//! compliance variables `(1/E_b, nu_b/E_b)` (in which the response is nearly linear),
//! starting from the identity Jacobian, on virtual uniaxial compressions of a sample
//! meshed like the model (the same generator, its far-field edge, its seed). Then the
//! joint tensile strength `T_j`: a direct tension test of the calibrated sample gives the
//! apparent strength; the secant iteration on `T_j` (through the origin first, since a
//! brittle, stress-based strength scales with `T_j`) makes it the target `T`. Joints
//! break before the rock "should" (stress concentrations between irregular blocks), so
//! `T_j` comes out above `T`.
//!
//! Not calibrated (left as the case gives them): the joint cohesion and friction. The
//! compression and triaxial tests that would fix them need the Coulomb slip of broken
//! closed joints, and closed broken joints stick in the break-and-resolve loop
//! (`mech::fracture`): a compressive peak cannot form without slip.

pub mod lab;

use std::time::Instant;

use crate::joint::JointParams;
use crate::mech::element::Elastic;
use crate::mech::JointStiffness;

pub use lab::{LabError, Sample, Tension, TensionSettings, Uniaxial};

/// The intact-rock properties the assembly must reproduce.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Targets {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio nu.
    pub poisson_ratio: f64,
    /// Tensile strength T, Pa (positive).
    pub tensile_strength: f64,
}

impl Targets {
    /// The target as an elastic material.
    pub fn elastic(&self) -> Elastic {
        Elastic {
            youngs_modulus: self.youngs_modulus,
            poisson_ratio: self.poisson_ratio,
        }
    }
}

/// How to calibrate.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The laboratory sample.
    pub sample: Sample,
    /// `kn h / M` and `ks h / M` (`M = K + 4G/3` of the target): the stiffness level
    /// held fixed. 3DEC's rule of thumb is `(10, 10)`.
    pub stiffness_ratios: (f64, f64),
    /// The joint law parameters other than stiffness and tensile strength (cohesion,
    /// friction, residuals, apertures): kept as given.
    pub joint: JointParams,
    /// Relative tolerance on E and nu (the iteration stops within it).
    pub elastic_tolerance: f64,
    /// Relative tolerance on T.
    pub strength_tolerance: f64,
    /// Iteration bound of each of the two iterations.
    pub max_iterations: usize,
    /// The tension test's settings.
    pub tension: TensionSettings,
}

impl Settings {
    /// Defaults for a model of far-field block size `edge` (m) and mesh seed `seed`:
    /// a cube 8 edges a side, the rule-of-thumb stiffness level, tolerances 0.2 % on E
    /// and nu and 1 % on T, at most 10 iterations each, the given joint law.
    pub fn new(edge: f64, seed: u64, joint: JointParams) -> Settings {
        Settings {
            sample: Sample {
                edge,
                cells: 8,
                seed,
            },
            stiffness_ratios: (10.0, 10.0),
            joint,
            elastic_tolerance: 0.002,
            strength_tolerance: 0.01,
            max_iterations: 10,
            tension: TensionSettings {
                step: 0.005,
                ..TensionSettings::default()
            },
        }
    }
}

/// One iteration on the blocks' elasticity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticIteration {
    /// The blocks tried.
    pub blocks: Elastic,
    /// The assembly's apparent E (Pa) and nu.
    pub achieved: (f64, f64),
    /// CG iterations of the test.
    pub cg_iterations: usize,
}

/// One iteration on the joint tensile strength.
#[derive(Clone, Debug, PartialEq)]
pub struct StrengthIteration {
    /// The joint tensile strength tried, Pa.
    pub joint_strength: f64,
    /// The test.
    pub test: Tension,
}

/// The calibrated properties and how they were found.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibrated {
    /// The targets.
    pub targets: Targets,
    /// The calibrated blocks.
    pub blocks: Elastic,
    /// `kn h / M`, `ks h / M` (held).
    pub stiffness_ratios: (f64, f64),
    /// The modulus `M = K + 4G/3` of the target the ratios multiply, Pa.
    pub stiffness_modulus: f64,
    /// The calibrated joint tensile strength, Pa.
    pub joint_tensile_strength: f64,
    /// The closed-form starting blocks.
    pub closed_form: Elastic,
    /// The rule of thumb's result: the assembly with the blocks at the rock's own
    /// properties (E_m, Pa; nu_m).
    pub uncalibrated: (f64, f64),
    /// The elastic iterations (the last is the result).
    pub elastic: Vec<ElasticIteration>,
    /// The strength iterations (the last is the result).
    pub strength: Vec<StrengthIteration>,
    /// Sample blocks.
    pub sample_blocks: usize,
    /// Wall-clock time, s.
    pub seconds: f64,
}

impl Calibrated {
    /// The joint stiffness of the calibrated assembly.
    pub fn joints(&self) -> JointStiffness {
        JointStiffness::Scaled {
            kn_ratio: self.stiffness_ratios.0,
            ks_ratio: self.stiffness_ratios.1,
            modulus: self.stiffness_modulus,
        }
    }

    /// The achieved (E, Pa; nu; T, Pa).
    pub fn achieved(&self) -> (f64, f64, f64) {
        let e = self
            .elastic
            .last()
            .map_or((f64::NAN, f64::NAN), |i| i.achieved);
        let t = self.strength.last().map_or(f64::NAN, |i| i.test.strength);
        (e.0, e.1, t)
    }

    /// Whether every target is met within the settings' tolerances.
    pub fn converged(&self, settings: &Settings) -> bool {
        let (e, nu, t) = self.achieved();
        let tg = &self.targets;
        (e / tg.youngs_modulus - 1.0).abs() <= settings.elastic_tolerance
            && (nu / tg.poisson_ratio - 1.0).abs() <= settings.elastic_tolerance
            && (t / tg.tensile_strength - 1.0).abs() <= settings.strength_tolerance
    }
}

/// Errors of a calibration.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// A virtual test failed.
    #[error(transparent)]
    Lab(#[from] LabError),
    /// The targets cannot be reached with this stiffness level.
    #[error("calibration: {0}")]
    Infeasible(String),
    /// The iteration did not reach the tolerance.
    #[error("calibration: {what} not within {tolerance:.2} % after {iterations} iterations (last error {error:.2} %)")]
    NotConverged {
        /// The quantity.
        what: &'static str,
        /// Tolerance, %.
        tolerance: f64,
        /// Iterations done.
        iterations: usize,
        /// Last relative error, %.
        error: f64,
    },
}

/// Blocks from the compliance variables `x = E (1/E_b, nu_b/E_b)` (dimensionless).
fn blocks_of(x: [f64; 2], e: f64) -> Result<Elastic, CalibrationError> {
    let eb = e / x[0];
    let nub = x[1] * eb / e;
    if !(x[0] > 0.0 && nub > 0.0 && nub < 0.5) {
        return Err(CalibrationError::Infeasible(format!(
            "the blocks would need E_b = {:.4e} Pa, nu_b = {nub:.4}: the joints at this \
             stiffness level are too soft for the target; raise the stiffness ratios",
            eb
        )));
    }
    Ok(Elastic {
        youngs_modulus: eb,
        poisson_ratio: nub,
    })
}

/// Calibrate the blocks and joints for `targets`.
pub fn calibrate(targets: Targets, settings: &Settings) -> Result<Calibrated, CalibrationError> {
    let t0 = Instant::now();
    let model = settings.sample.model()?;
    let l = settings.sample.side();
    let m = targets.elastic().p_wave_modulus();
    let joints = JointStiffness::Scaled {
        kn_ratio: settings.stiffness_ratios.0,
        ks_ratio: settings.stiffness_ratios.1,
        modulus: m,
    };
    let (e, nu) = (targets.youngs_modulus, targets.poisson_ratio);
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();

    // The rule of thumb: blocks of the rock's own properties.
    let rock = lab::uniaxial(&model, l, targets.elastic(), joints)?;
    let c = rock.compliance;
    // Closed-form start, in x = E (1/E_b, nu_b/E_b); target y* = (1, nu).
    let mut x = [e * (1.0 / e - c[0]), e * (nu / e + c[1])];
    let closed_form = blocks_of(x, e)?;
    let target = [1.0, nu];
    let mut jac = [[1.0, 0.0], [0.0, 1.0]];
    let mut elastic = Vec::new();
    let mut prev: Option<([f64; 2], [f64; 2])> = None;
    loop {
        let blocks = blocks_of(x, e)?;
        let test = lab::uniaxial(&model, l, blocks, joints)?;
        elastic.push(ElasticIteration {
            blocks,
            achieved: (test.modulus, test.poisson),
            cg_iterations: test.iterations,
        });
        let ok = rel(test.modulus, e) <= settings.elastic_tolerance
            && rel(test.poisson, nu) <= settings.elastic_tolerance;
        if ok {
            break;
        }
        if elastic.len() >= settings.max_iterations {
            return Err(CalibrationError::NotConverged {
                what: "E and nu",
                tolerance: 100.0 * settings.elastic_tolerance,
                iterations: elastic.len(),
                error: 100.0 * rel(test.modulus, e).max(rel(test.poisson, nu)),
            });
        }
        let y = [e / test.modulus, e * test.poisson / test.modulus];
        if let Some((px, py)) = prev {
            // Broyden's update: J += (dy - J dx) dx^T / (dx . dx).
            let dx = [x[0] - px[0], x[1] - px[1]];
            let dy = [y[0] - py[0], y[1] - py[1]];
            let dd = dx[0] * dx[0] + dx[1] * dx[1];
            if dd > 0.0 {
                for (i, row) in jac.iter_mut().enumerate() {
                    let r = dy[i] - (row[0] * dx[0] + row[1] * dx[1]);
                    row[0] += r * dx[0] / dd;
                    row[1] += r * dx[1] / dd;
                }
            }
        }
        let r = [y[0] - target[0], y[1] - target[1]];
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        let step = [
            (jac[1][1] * r[0] - jac[0][1] * r[1]) / det,
            (-jac[1][0] * r[0] + jac[0][0] * r[1]) / det,
        ];
        prev = Some((x, y));
        x = [x[0] - step[0], x[1] - step[1]];
    }
    let blocks = elastic.last().map(|i| i.blocks).unwrap_or(closed_form);

    // Tensile strength: secant on T_j, first through the origin.
    let params = |tj: f64| -> Vec<JointParams> {
        (0..model.joints.len())
            .map(|j| {
                let (kn, ks) = joints.of(&model, j);
                JointParams {
                    kn,
                    ks,
                    tensile_strength: tj,
                    residual_tensile_strength: settings.joint.residual_tensile_strength.min(tj),
                    ..settings.joint.clone()
                }
            })
            .collect()
    };
    let tt = targets.tensile_strength;
    let mut strength: Vec<StrengthIteration> = Vec::new();
    let mut tj = tt;
    loop {
        let test = lab::direct_tension(&model, l, blocks, params(tj), &settings.tension)?;
        let achieved = test.strength;
        strength.push(StrengthIteration {
            joint_strength: tj,
            test,
        });
        if rel(achieved, tt) <= settings.strength_tolerance {
            break;
        }
        if strength.len() >= settings.max_iterations {
            return Err(CalibrationError::NotConverged {
                what: "T",
                tolerance: 100.0 * settings.strength_tolerance,
                iterations: strength.len(),
                error: 100.0 * rel(achieved, tt),
            });
        }
        let n = strength.len();
        tj = if n >= 2 {
            let (a, b) = (&strength[n - 2], &strength[n - 1]);
            let slope = (b.test.strength - a.test.strength) / (b.joint_strength - a.joint_strength);
            // Brittle tension gives slope 1 / (stress concentration), about 0.9. A flat
            // response means the shear strength (cohesion, friction) caps the sample.
            if slope.is_nan() || slope <= 0.05 {
                return Err(CalibrationError::Infeasible(format!(
                    "the direct tension strength stays at {:.4e} Pa when the joint tensile \
                     strength rises from {:.4e} to {:.4e} Pa: the joints fail in shear first; \
                     raise joints.cohesion (now {:.4e} Pa) to reach T = {tt:.4e} Pa",
                    b.test.strength, a.joint_strength, b.joint_strength, settings.joint.cohesion
                )));
            }
            b.joint_strength + (tt - b.test.strength) / slope
        } else {
            tj * tt / achieved
        };
    }
    Ok(Calibrated {
        targets,
        blocks,
        stiffness_ratios: settings.stiffness_ratios,
        stiffness_modulus: m,
        joint_tensile_strength: tj,
        closed_form,
        uncalibrated: (rock.modulus, rock.poisson),
        elastic,
        strength,
        sample_blocks: model.blocks.len(),
        seconds: t0.elapsed().as_secs_f64(),
    })
}
