//! Verification cases: computed numbers against independent closed-form references
//! (`blockfrac-analytical`), each with a stated tolerance. `blockfrac verify` prints the
//! rows; the tests run the smoke sizes.
//!
//! Each case has a smoke size (seconds, run by `cargo test`) and a full size (the
//! reference model, run by `blockfrac verify --full`). The specs are in
//! `verification/<case>/README.md`.

pub mod crack;
pub mod lab;
pub mod propagation;
pub mod wellbore;

use std::fmt;

use blockfrac_mesh::generate::{generate, BoreholeBox};

use crate::joint::JointParams;
use crate::mech::element::Elastic;
use crate::mech::{JointStiffness, MechError, MechInput, Mechanics, Support};
use crate::model::{BlockModel, Well};

/// Size of a verification run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// Small models, seconds each (the tests).
    Smoke,
    /// The reference model's size (`blockfrac verify --full`).
    Full,
}

/// One row of the verification table.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Case name.
    pub case: String,
    /// What is compared (with its unit).
    pub quantity: String,
    /// The analytical reference value.
    pub reference: f64,
    /// The computed value.
    pub computed: f64,
    /// The error measure (relative unless the quantity says otherwise).
    pub error: f64,
    /// The tolerance on `error`.
    pub tolerance: f64,
}

impl Row {
    /// Whether the row passes (`error <= tolerance`, and not NaN).
    pub fn pass(&self) -> bool {
        self.error <= self.tolerance
    }
}

impl fmt::Display for Row {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "| {} | {} | {:.6} | {:.6} | {:.2} % | {:.1} % | {} |",
            self.case,
            self.quantity,
            self.reference,
            self.computed,
            100.0 * self.error,
            100.0 * self.tolerance,
            if self.pass() { "pass" } else { "FAIL" }
        )
    }
}

/// Errors of a verification run (set-up or solver failures, not failed rows).
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// Mesh generation failed.
    #[error(transparent)]
    Mesh(#[from] blockfrac_mesh::MeshError),
    /// Model building failed.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// The mechanics failed.
    #[error(transparent)]
    Mech(#[from] crate::mech::MechError),
    /// A virtual laboratory test failed.
    #[error(transparent)]
    Lab(#[from] crate::calibration::LabError),
    /// An analytical reference rejected its input.
    #[error(transparent)]
    Analytical(#[from] blockfrac_analytical::AnalyticalError),
    /// The flow network could not be built.
    #[error(transparent)]
    Flow(#[from] crate::flow::FlowError),
    /// The coupled iteration failed.
    #[error(transparent)]
    Coupling(#[from] crate::coupling::CouplingError),
    /// The case cannot be set up (the reason).
    #[error("verification case set-up: {0}")]
    Setup(String),
}

/// The reference rock of DESIGN section 5 (E = 20 GPa, nu = 0.25).
pub const ROCK: Elastic = Elastic {
    youngs_modulus: 20e9,
    poisson_ratio: 0.25,
};

/// The borehole model of a size: the paper's (full) or a 2 x 2 x 1 m box around the
/// same 0.30 m hole with the same wall grading (smoke). The whole wall is open hole.
pub fn borehole_model(size: Size) -> Result<(BoreholeBox, BlockModel), VerifyError> {
    let p = match size {
        Size::Full => BoreholeBox::paper(),
        Size::Smoke => BoreholeBox {
            size: [2.0, 2.0, 1.0],
            far_edge: 0.16,
            ..BoreholeBox::paper()
        },
    };
    let model = model_of(&p)?;
    Ok((p, model))
}

/// A small borehole box for tests: 1.2 x 1.2 x 0.6 m around a 0.2 m hole, 1.75 cm at the
/// wall (36 segments) growing to 12 cm over 0.2 m (about 12k blocks, under a second).
pub fn small_borehole() -> BoreholeBox {
    BoreholeBox {
        size: [1.2, 1.2, 0.6],
        radius: 0.1,
        far_edge: 0.12,
        wall_edge: 0.0175,
        grading_distance: 0.2,
        ..BoreholeBox::paper()
    }
}

/// The block model of a generated borehole box, the whole wall open hole.
pub fn model_of(p: &BoreholeBox) -> Result<BlockModel, VerifyError> {
    let mesh = generate(p)?;
    Ok(BlockModel::build(
        &mesh,
        &Well {
            axis: p.axis,
            open_hole: [0.0, p.size[2]],
        },
    )?)
}

/// The block model of a generated box without a borehole ([`Well::NONE`]: the crack
/// and propagation cases load their joints directly).
pub fn model_without_well(p: &BoreholeBox) -> Result<BlockModel, VerifyError> {
    Ok(BlockModel::build(&generate(p)?, &Well::NONE)?)
}

/// Mechanics input for the verification cases: the reference rock, joints
/// `kn = kn_ratio E / h` with `h` the local block size, `ks = kn / 2.5`, traction on
/// every side (3-2-1 support), the given in-situ stress, tolerance 1e-8.
pub fn mech_input(kn_ratio: f64, stress0: [[f64; 3]; 3], p0: f64) -> MechInput {
    MechInput {
        elastic: ROCK,
        joints: JointStiffness::Scaled {
            kn_ratio,
            ks_ratio: kn_ratio / 2.5,
            modulus: ROCK.youngs_modulus,
        },
        supports: [Support::Traction; 6],
        stress0,
        pore_pressure: p0,
        tolerance: 1e-8,
        max_iterations: 2000,
    }
}

/// The mechanics of a borehole model under sigma_H = 40 MPa along x, sigma_h = 30 MPa,
/// sigma_v = 50 MPa and P0 = 20 MPa ([`mech_input`] with kn = 100 E/h), excavated at P0,
/// with breakable joints: T = 5 MPa, cohesion `cohesion` (Pa) and 35 deg (the fracture
/// and slip tests).
pub fn excavated_breakable(model: &BlockModel, cohesion: f64) -> Result<Mechanics, MechError> {
    const MPA: f64 = 1e6;
    let input = mech_input(100.0, KIRSCH_STRESS, 20.0 * MPA);
    let mut m = Mechanics::new(model, &input, &vec![false; model.joints.len()])?;
    m.excavate(model, 20.0 * MPA)?;
    let params = (0..model.joints.len())
        .map(|j| {
            let (kn, ks) = input.joints.of(model, j);
            JointParams::new(kn, ks, 5.0 * MPA, cohesion, 35f64.to_radians())
        })
        .collect();
    m.set_joint_params(model, params)?;
    Ok(m)
}

/// The Kirsch case's in-situ stress (DESIGN section 5): sigma_H = 40 MPa along x,
/// sigma_h = 30 MPa, sigma_v = 50 MPa, as the code's tension-positive tensor, Pa.
pub const KIRSCH_STRESS: [[f64; 3]; 3] = [[-40e6, 0.0, 0.0], [0.0, -30e6, 0.0], [0.0, 0.0, -50e6]];

/// Mechanics input of the Kirsch case (reference rock, [`KIRSCH_STRESS`], P0 = 20 MPa,
/// traction on every side) with the given joints and tolerance: the benchmarks' and the
/// solver comparisons' case.
pub fn kirsch_input(joints: JointStiffness, tolerance: f64) -> MechInput {
    MechInput {
        joints,
        tolerance,
        max_iterations: 5000,
        ..mech_input(100.0, KIRSCH_STRESS, 20e6)
    }
}

/// What `blockfrac verify` shows: the rows, and the propagation runs (full size) the
/// plots are drawn from.
#[derive(Clone, Debug, PartialEq)]
pub struct Verification {
    /// The table.
    pub rows: Vec<Row>,
    /// The propagation runs (radial viscosity and toughness vertices, KGD;
    /// [`propagation::full_runs`]; full size only).
    pub propagation: Vec<(propagation::Case, propagation::Run)>,
}

/// Run every case at `size`.
pub fn run_all(size: Size) -> Result<Verification, VerifyError> {
    let mut rows = wellbore::kirsch(size, 0.0)?;
    rows.extend(wellbore::kirsch(size, 30f64.to_radians())?);
    rows.extend(wellbore::lame(size)?);
    rows.extend(lab::rows(size)?);
    let mut runs = Vec::new();
    if size == Size::Full {
        // No smoke size: see `crack`.
        rows.extend(crack::rows()?);
        // The propagation's smoke sizes are the tests' (below the acceptance's accuracy).
        runs = propagation::full_runs()?;
        rows.extend(propagation::rows(&runs)?);
    }
    Ok(Verification {
        rows,
        propagation: runs,
    })
}
