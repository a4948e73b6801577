//! The virtual laboratory: a cube of blocks and fictitious joints under uniaxial
//! compression (E, nu) and direct tension (T).
//!
//! The cube (the built-in irregular generator, no borehole, one uniform edge) sits on
//! rollers on xmin, ymin and zmin; zmax carries the uniform load, xmax and ymax are free.
//! Strains come from the area-weighted mean displacements of the zmax, xmax and ymax
//! faces: `eps_zz = u_z(zmax) / L`, `eps_xx = u_x(xmax) / L` (the rollers hold the
//! opposite faces).
//!
//! **Uniaxial compression.** The apparent modulus is `sigma / eps_zz` and the apparent
//! Poisson ratio `-(eps_xx + eps_yy) / (2 eps_zz)`; joints intact (linear).
//!
//! **Direct tension, load-controlled.** The zmax face is pulled with a uniform traction
//! raised step by step; at every step the break-and-resolve loop
//! ([`Mechanics::solve_with_failure`]) breaks the joints beyond their strength until the
//! sample is in equilibrium again. The sample has failed when the loop cannot find an
//! equilibrium: the broken joints cut it through and the displacements run away (held
//! only by the residual stiffness of open joints), or the solver fails on the cut
//! sample. The tensile strength is the last load carried in equilibrium. The load steps
//! start at the first-break load (exact: before any joint breaks the response is linear,
//! so it is the smallest strength-to-stress ratio of a unit-load solve) and grow by a
//! fixed fraction of it, which is the resolution of the result.
//!
//! **Effective joint spacing (the closed-form estimate).** Under a uniform stress
//! `sigma e_z`, a joint of unit normal `n` and area `A` carries the traction
//! `t = sigma n_z e_z`; with the joint compliance `C = nn / kn + (I - nn) / ks` its
//! opening and slip `C t` add the strain `(A / V) sym(n (x) C t)`. Summed over the joints
//! (the uniform-stress, Reuss estimate), per unit stress:
//! `c_zz = (1/V) sum_j A_j (n_z^4 / kn_j + n_z^2 (1 - n_z^2) / ks_j)` along the load, so
//! that `1/E_m = 1/E_b + c_zz` (3DEC's `1/E_m = 1/E_b + 1/(kn s)` with `1/s = c_zz kn`),
//! and `c_xz = (1/V) sum_j A_j n_x^2 n_z^2 (1/kn_j - 1/ks_j)` across it, so that
//! `nu_m / E_m = nu_b / E_b - c_xz`. It uses only the mesh and the joint stiffness, nothing
//! the solver computes: it is the calibration's starting point and the verification's
//! independent reference.

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_mesh::BoundaryTag;

use crate::joint::JointParams;
use crate::mech::element::Elastic;
use crate::mech::fracture::FailureSettings;
use crate::mech::{JointStiffness, MechError, MechInput, Mechanics, Support};
use crate::model::{BlockModel, FaceTag, ModelError, Well};

/// The laboratory sample: a cube of `cells` edges of length `edge` (m) a side, meshed by
/// the built-in generator with mesh seed `seed`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Target edge length of the blocks, m (the model's far-field block size).
    pub edge: f64,
    /// Edges across the cube.
    pub cells: usize,
    /// Mesh seed.
    pub seed: u64,
}

impl Sample {
    /// Side of the cube, m.
    pub fn side(&self) -> f64 {
        self.edge * self.cells as f64
    }

    /// Mesh the sample and build its block model.
    pub fn model(&self) -> Result<BlockModel, LabError> {
        let l = self.side();
        let mesh = generate(&BoreholeBox {
            seed: self.seed,
            ..BoreholeBox::plain([l; 3], self.edge)
        })?;
        Ok(BlockModel::build(&mesh, &Well::NONE)?)
    }
}

/// Errors of a virtual test.
#[derive(Debug, thiserror::Error)]
pub enum LabError {
    /// Meshing the sample failed.
    #[error(transparent)]
    Mesh(#[from] blockfrac_mesh::MeshError),
    /// Building the block model failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The elastic solve failed.
    #[error(transparent)]
    Mech(#[from] MechError),
    /// The tension test did not fail within its load range.
    #[error("direct tension: the sample still held at {load:.4e} Pa ({ratio:.1} times the first-break load)")]
    NoFailure {
        /// The last load carried, Pa.
        load: f64,
        /// Its ratio to the first-break load.
        ratio: f64,
    },
}

/// Result of a virtual uniaxial compression.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniaxial {
    /// Apparent Young's modulus, Pa.
    pub modulus: f64,
    /// Apparent Poisson's ratio.
    pub poisson: f64,
    /// The closed-form joint compliances of the effective-spacing estimate, 1/Pa:
    /// `c_zz` along the load and `c_xz` across it (module docs).
    pub compliance: [f64; 2],
    /// CG iterations of the solve.
    pub iterations: usize,
}

impl Uniaxial {
    /// The closed-form estimate of the assembly's (E, nu) for blocks `elastic`.
    pub fn estimate(&self, elastic: &Elastic) -> (f64, f64) {
        estimate(elastic, self.compliance)
    }
}

/// The effective-spacing estimate of the assembly's (E_m, nu_m) for blocks `elastic` and
/// joint compliances `[c_zz, c_xz]` (1/Pa).
pub fn estimate(elastic: &Elastic, compliance: [f64; 2]) -> (f64, f64) {
    let s_zz = 1.0 / elastic.youngs_modulus + compliance[0];
    let s_xz = elastic.poisson_ratio / elastic.youngs_modulus - compliance[1];
    (1.0 / s_zz, s_xz / s_zz)
}

/// The sample's supports and an unloaded, unstressed start.
fn lab_input(elastic: Elastic, joints: JointStiffness) -> MechInput {
    use Support::{Roller, Traction};
    MechInput {
        elastic,
        joints,
        supports: [Roller, Traction, Roller, Traction, Roller, Traction],
        stress0: [[0.0; 3]; 3],
        pore_pressure: 0.0,
        tolerance: 1e-9,
        max_iterations: 4000,
    }
}

/// Area-weighted mean of displacement component `a` over the outer side `tag`, m.
fn face_mean(model: &BlockModel, u: &[f64], tag: BoundaryTag, a: usize) -> f64 {
    let (mut s, mut w) = (0.0, 0.0);
    for f in model
        .boundary
        .iter()
        .filter(|f| f.tag == FaceTag::Outer(tag))
    {
        let m: f64 = f.nodes.iter().map(|n| u[3 * n.idx() + a]).sum::<f64>() / 3.0;
        s += f.area * m;
        w += f.area;
    }
    s / w
}

/// The closed-form joint compliances `[c_zz, c_xz]` of the model's joints, 1/Pa.
pub fn joint_compliance(model: &BlockModel, joints: &JointStiffness) -> [f64; 2] {
    let (mut czz, mut cxz) = (0.0, 0.0);
    for (j, jt) in model.joints.iter().enumerate() {
        let (kn, ks) = joints.of(model, j);
        let n = jt.frame.n;
        let nz2 = n[2] * n[2];
        czz += jt.area * (nz2 * nz2 / kn + nz2 * (1.0 - nz2) / ks);
        let nxy2 = 0.5 * (n[0] * n[0] + n[1] * n[1]);
        cxz += jt.area * nxy2 * nz2 * (1.0 / kn - 1.0 / ks);
    }
    let v = model.volume();
    [czz / v, cxz / v]
}

/// Uniaxial compression (10 MPa) of the cube `model` of side `l` (m), blocks `elastic`,
/// intact joints of stiffness `joints`.
pub fn uniaxial(
    model: &BlockModel,
    l: f64,
    elastic: Elastic,
    joints: JointStiffness,
) -> Result<Uniaxial, LabError> {
    let sigma = 10e6;
    let mut mech = Mechanics::new(
        model,
        &lab_input(elastic, joints),
        &vec![false; model.joints.len()],
    )?;
    let cg = mech.load_outer_sides(model, &[[0.0; 3], [0.0; 3], [0.0, 0.0, -sigma]])?;
    let ezz = face_mean(model, &mech.u, BoundaryTag::ZMax, 2) / l;
    let exx = face_mean(model, &mech.u, BoundaryTag::XMax, 0) / l;
    let eyy = face_mean(model, &mech.u, BoundaryTag::YMax, 1) / l;
    Ok(Uniaxial {
        modulus: -sigma / ezz,
        poisson: -0.5 * (exx + eyy) / ezz,
        compliance: joint_compliance(model, &joints),
        iterations: cg.iterations,
    })
}

/// Result of a virtual direct tension test.
#[derive(Clone, Debug, PartialEq)]
pub struct Tension {
    /// Apparent tensile strength: the largest load carried in equilibrium, Pa (positive).
    pub strength: f64,
    /// The load at which the first joint breaks, Pa.
    pub first_break: f64,
    /// The stress-strain curve: (axial strain, axial stress in Pa), tension positive, at
    /// every load step carried in equilibrium, from the origin.
    pub curve: Vec<(f64, f64)>,
    /// Joints broken at the last equilibrium (tension, shear).
    pub broken: (usize, usize),
    /// Linear solves over the whole test.
    pub solves: usize,
    /// Why the step after the last equilibrium failed.
    pub failure: String,
}

/// Settings of the direct tension test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TensionSettings {
    /// Load increment as a fraction of the first-break load: the resolution of the
    /// strength.
    pub step: f64,
    /// Largest load tried, as a multiple of the first-break load.
    pub max_ratio: f64,
}

impl Default for TensionSettings {
    fn default() -> Self {
        TensionSettings {
            step: 0.01,
            max_ratio: 4.0,
        }
    }
}

/// Direct tension of the cube `model` (side `l`, m): blocks `elastic`, joints with the
/// law parameters `params` (one per joint; their kn, ks are the springs).
pub fn direct_tension(
    model: &BlockModel,
    l: f64,
    elastic: Elastic,
    params: Vec<JointParams>,
    settings: &TensionSettings,
) -> Result<Tension, LabError> {
    let joints = JointStiffness::Uniform { kn: 1.0, ks: 1.0 };
    let mut mech = Mechanics::new(
        model,
        &lab_input(elastic, joints),
        &vec![false; model.joints.len()],
    )?;
    mech.set_joint_params(model, params.clone())?;
    let pull = |s: f64| [[0.0; 3], [0.0; 3], [0.0, 0.0, s]];
    // Unit load: linear until the first break.
    let unit = 1e6;
    let mut solves = 1;
    mech.load_outer_sides(model, &pull(unit))?;
    let mut ratio = f64::INFINITY;
    // Per sub-contact, as the break-and-resolve loop checks (`Mechanics::worst_contact`).
    for (j, prm) in params.iter().enumerate() {
        for c in 0..3 {
            let k = mech.contact_kinematics(model, j, c);
            let tension = prm.kn * k.du_n;
            let tau = prm.ks * k.du_s[0].hypot(k.du_s[1]);
            if tension > 0.0 && prm.tensile_strength.is_finite() {
                ratio = ratio.min(prm.tensile_strength / tension);
            }
            // |tau| = c + sigma_n' tan(phi) with sigma_n' = -tension, all linear in the load.
            let denom = tau + tension * prm.friction_angle.tan();
            if denom > 0.0 {
                ratio = ratio.min(prm.cohesion / denom);
            }
        }
    }
    let first = ratio * unit;
    let u_unit = mech.u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let strain = |mech: &Mechanics| face_mean(model, &mech.u, BoundaryTag::ZMax, 2) / l;
    // Up to the first-break load the sample is intact and linear: carried.
    let mut curve = vec![(0.0, 0.0), (strain(&mech) * first / unit, first)];
    let mut last = first;
    let mut broken = (0, 0);
    let failure;
    let mut k = 1usize;
    loop {
        let load = first * (1.0 + settings.step * k as f64);
        if load > settings.max_ratio * first {
            return Err(LabError::NoFailure {
                load: last,
                ratio: last / first,
            });
        }
        let fs = FailureSettings {
            max_passes: 400,
            // All violators of a pass at once (as `blockfrac run`): the same T_j as with a
            // tenth of them per pass (6.409472 MPa, measured), in fewer solves.
            break_fraction: 1.0,
            // A tenfold of the elastic response at this load: a cut sample moves by
            // orders of magnitude more (held by the 1e-8 residual stiffness).
            max_displacement: 10.0 * u_unit * load / unit,
            ..FailureSettings::default()
        };
        let outcome = mech
            .load_outer_sides(model, &pull(load))
            .map_err(LabError::from)
            .and_then(|_| mech.solve_with_failure(model, &fs).map_err(LabError::from));
        solves += 1;
        match outcome {
            Ok(stats) if !stats.runaway => {
                solves += stats.passes;
                broken.0 += stats.broken_tension;
                broken.1 += stats.broken_shear;
                last = load;
                curve.push((strain(&mech), load));
            }
            Ok(stats) => {
                solves += stats.passes;
                failure = format!(
                    "displacements ran away at {:.4e} Pa (the broken joints cut the sample)",
                    load
                );
                break;
            }
            Err(e) => {
                failure = format!("no equilibrium at {load:.4e} Pa: {e}");
                break;
            }
        }
        k += 1;
    }
    Ok(Tension {
        strength: last,
        first_break: first,
        curve,
        broken,
        solves,
        failure,
    })
}
