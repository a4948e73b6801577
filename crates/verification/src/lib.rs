//! Verification cases: computed numbers against independent closed-form references
//! (`blockfrac-analytical`), each with a stated tolerance. `blockfrac verify` prints the
//! rows; the tests run the smoke sizes.
//!
//! Each case has a smoke size (seconds, run by `cargo test`) and a full size (the
//! reference model, run by `blockfrac verify --full`). The specs are in
//! `verification/<case>/README.md`.
#![warn(missing_docs)]

pub mod crack;
pub mod front;
pub mod lab;
pub mod propagation;
pub mod wellbore;

use std::fmt;

use blockfrac_mesh::generate::BoreholeBox;

use blockfrac_sim::model::BlockModel;
use blockfrac_sim::testing::{model_of, FixtureError};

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
    /// PropagationCase name.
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
    Model(#[from] blockfrac_sim::model::ModelError),
    /// A fixture model could not be built.
    #[error(transparent)]
    Fixture(#[from] FixtureError),
    /// The mechanics failed.
    #[error(transparent)]
    Mech(#[from] blockfrac_sim::mech::MechError),
    /// A virtual laboratory test failed.
    #[error(transparent)]
    Lab(#[from] blockfrac_sim::calibration::LabError),
    /// An analytical reference rejected its input.
    #[error(transparent)]
    Analytical(#[from] blockfrac_analytical::AnalyticalError),
    /// The flow network could not be built.
    #[error(transparent)]
    Flow(#[from] blockfrac_sim::flow::FlowError),
    /// The coupled iteration failed.
    #[error(transparent)]
    Coupling(#[from] blockfrac_sim::coupling::CouplingError),
    /// The case cannot be set up (the reason).
    #[error("verification case set-up: {0}")]
    Setup(String),
}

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

/// What `blockfrac verify` shows: the rows, and the propagation runs (full size) the
/// plots are drawn from.
#[derive(Clone, Debug, PartialEq)]
pub struct Verification {
    /// The table.
    pub rows: Vec<Row>,
    /// The propagation runs (radial viscosity and toughness vertices, KGD;
    /// [`propagation::cases::full_runs`]; full size only).
    pub propagation: Vec<(propagation::PropagationCase, propagation::Run)>,
    /// The growth runs of the mesh-objectivity table (growth by toughness and by
    /// strength; [`propagation::cases::growth_runs`]; full size only).
    pub growth: Vec<(propagation::PropagationCase, propagation::Run)>,
}

/// Run every case at `size`.
pub fn run_all(size: Size) -> Result<Verification, VerifyError> {
    let mut rows = wellbore::kirsch(size, 0.0)?;
    rows.extend(wellbore::kirsch(size, 30f64.to_radians())?);
    rows.extend(wellbore::lame(size)?);
    rows.extend(lab::rows(size)?);
    if size == Size::Smoke {
        rows.extend(front::rows(size)?);
    }
    let mut runs = Vec::new();
    let mut growth = Vec::new();
    if size == Size::Full {
        // No smoke size: see `crack`.
        rows.extend(crack::rows()?);
        rows.extend(front::rows(Size::Full)?);
        // The propagation's smoke sizes are the tests' (below the acceptance's accuracy).
        runs = propagation::cases::full_runs()?;
        rows.extend(propagation::cases::rows(&runs)?);
        // Growth by toughness: the mesh-objectivity table, and the toughness vertex on
        // the two finer meshes.
        growth = propagation::cases::growth_runs(&propagation::cases::GROWTH_FULL_EDGES, true)?;
        rows.extend(propagation::cases::growth_rows(&growth));
        let vertex: Vec<_> = growth
            .iter()
            .filter(|(c, _)| c.toughness.is_some() && c.edge < 0.15)
            .cloned()
            .collect();
        rows.extend(propagation::cases::rows(&vertex)?);
    }
    Ok(Verification {
        rows,
        propagation: runs,
        growth,
    })
}
