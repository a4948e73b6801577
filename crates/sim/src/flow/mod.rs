//! Fluid flow in the joints, the wellbore and the injection schedule.
//!
//! - [`FlowNetwork`]: knots (mesh vertices) and flow elements (joint triangles), with the
//!   P1 (linear-triangle) geometric conductance `A grad N_i . grad N_j` of each element.
//!   Built from a [`crate::BlockModel`] or from any triangles.
//! - [`FlowSolver`]: backward Euler in time, one sparse Cholesky (faer) per step on a
//!   pattern fixed at construction (symbolic factorisation once). Cubic-law
//!   transmissivity `T = a^3 / (12 mu)`, m3/(Pa.s); storage per knot `V_k / K_f` with
//!   `V_k = sum a A / 3`; the well is one lumped pressure with volume `V_w`, tied to the
//!   open-hole knots (they share its unknown); outer sides drained at `P0` or no-flow.
//!   Apertures are an input field per element ([`FlowSolver::set_apertures`]): fixed for
//!   flow-only runs, supplied by the mechanics in the coupled run.
//! - Leak-off (`leak_off`): Carter's law, `2 C_L A / sqrt(t - t0)` (m3/s) out of both
//!   faces of every fracture element from its opening time `t0`
//!   ([`FlowSolver::set_fracture`]), integrated exactly over each step, never below `P0`;
//!   the volume is [`Balance::leaked`].
//! - [`Stage`], [`TimeStepping`], [`run_schedule`]: the injection schedule and the
//!   adaptive time step.
//!
//! Signs and units: pressures compression-positive, Pa; rates m3/s, positive into the
//! well (injection); apertures m; volumes m3 of fluid at `P0`.

mod leak_off;
mod network;
mod params;
mod schedule;
mod solver;
mod system;

pub use network::{FlowNetwork, OUTER_SIDES};
pub use params::{Balance, FlowParams, OuterBoundary, StepReport, WellControl};
pub use schedule::{run_schedule, RunSummary, Stage, TimeStepping};
pub use solver::{FlowSnapshot, FlowSolver, WATER_CAVITATION_PRESSURE};

/// Errors of the flow model.
#[derive(Debug, thiserror::Error)]
pub enum FlowError {
    /// A parameter is out of range.
    #[error("flow parameter {name} = {value:e}: {reason}")]
    Parameter {
        /// Its name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A conducting element has a non-positive or non-finite aperture.
    #[error("element {element} conducts but has aperture {value:e} m (must be finite and > 0)")]
    Aperture {
        /// The element.
        element: usize,
        /// Its aperture, m.
        value: f64,
    },
    /// The network is inconsistent.
    #[error("flow network: {0}")]
    Network(String),
    /// The sparse factorisation failed.
    #[error("flow factorisation: {0}")]
    Factorization(String),
}

/// The `crack_flow` option (3DEC's name) as a per-element mask: with `crack_flow` on,
/// only cracked joints conduct (`broken[e]`: broken, or past the peak of a softening law,
/// `joint::is_cracked`); with it off, every joint conducts (intact
/// ones at their closed aperture, which is how fluid leaks off into the rock).
pub fn conducting(crack_flow: bool, broken: &[bool]) -> Vec<bool> {
    broken.iter().map(|&b| b || !crack_flow).collect()
}
