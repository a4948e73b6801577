//! The flow solver's inputs and outputs: fluid and boundary parameters, the well's
//! control, the report of a step and the cumulative volume balance.

use super::network::OUTER_SIDES;

/// What an outer side of the model does to the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OuterBoundary {
    /// Knots on the side are held at the pore pressure `P0` (the default, DESIGN
    /// section 2).
    Drained,
    /// No flow across the side.
    NoFlow,
}

/// Fluid and boundary parameters of the flow solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowParams {
    /// Dynamic viscosity `mu`, Pa.s (> 0; water 1e-3).
    pub viscosity: f64,
    /// Fluid bulk modulus `K_f`, Pa (> 0; water 2.2e9).
    pub bulk_modulus: f64,
    /// Pore pressure `P0`, Pa, compression-positive: the initial pressure of every knot
    /// and of the well, and the pressure of drained sides.
    pub pore_pressure: f64,
    /// Wellbore system volume `V_w` (open hole plus the surface lines), m3 (> 0), rigid.
    pub well_volume: f64,
    /// Boundary of each outer side, in [`crate::FaceTag::ALL`] order (xmin, xmax, ymin,
    /// ymax, zmin, zmax).
    pub boundary: [OuterBoundary; OUTER_SIDES],
    /// Carter's leak-off coefficient `C_L`, m/s^0.5 (finite, >= 0; 0: no leak-off): both
    /// faces of a fracture element opened at `t0` lose `2 C_L A / sqrt(t - t0)` (m3/s)
    /// to the rock (the module `leak_off`'s docs).
    pub leak_off_coefficient: f64,
}

/// How the well is driven during a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WellControl {
    /// Injection rate into the well, m3/s: positive injects, 0 shuts in, negative flows
    /// back.
    Rate(f64),
    /// Prescribed well pressure, Pa, compression-positive (reached at the end of the
    /// step).
    Pressure(f64),
}

/// The outcome of one time step. Volumes are m3 of fluid at the pore pressure `P0`
/// (fluid mass over the reference density, linear equation of state
/// `rho = rho_0 (1 + (p - P0)/K_f)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Time at the end of the step, s.
    pub time: f64,
    /// Step length, s.
    pub dt: f64,
    /// Well pressure at the end of the step, Pa, compression-positive.
    pub well_pressure: f64,
    /// Mean injection rate over the step, m3/s, positive into the well (for a pressure
    /// stage, the rate the prescribed pressure took).
    pub rate: f64,
    /// Largest pressure change of a knot that is not tied to the well, Pa.
    pub max_knot_change: f64,
    /// Cumulative balance since the start, see [`Balance`].
    pub balance: Balance,
    /// `dt` over the explicit stability limit `min_k V_k / (K_f sum k)` of 3DEC's
    /// scheme ([`FlowSolver::explicit_time_step`]; infinite when no knot conducts).
    ///
    /// [`FlowSolver::explicit_time_step`]: super::FlowSolver::explicit_time_step
    pub explicit_ratio: f64,
}

/// Cumulative volume balance, m3 (fluid volume at `P0`):
/// `injected + from_rock = well + joints + drained + leaked` up to [`Balance::error`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Balance {
    /// Net volume injected into the well (positive in), m3.
    pub injected: f64,
    /// Gross injected volume, `sum |Q dt|` over the steps, m3: the scale of the relative
    /// error.
    pub gross_injected: f64,
    /// Increase of the volume stored in the well (`V_w dp_w / K_f`), m3.
    pub well: f64,
    /// Increase of the volume stored in the joints (pressure and aperture change), m3.
    pub joints: f64,
    /// Volume out through the drained sides, m3 (positive out).
    pub drained: f64,
    /// Fluid dropped from knots whose every element stopped conducting
    /// ([`FlowSolver::set_apertures`] turning conducting elements off), m3; not part of
    /// the balance (it leaves the model). Zero when elements only ever start conducting,
    /// as with `crack_flow` in a run.
    ///
    /// [`FlowSolver::set_apertures`]: super::FlowSolver::set_apertures
    pub removed: f64,
    /// Fluid the saturated rock gave to elements as they started conducting
    /// ([`FlowSolver::fill_from_rock`]), m3; zero otherwise.
    ///
    /// [`FlowSolver::fill_from_rock`]: super::FlowSolver::fill_from_rock
    pub from_rock: f64,
    /// Volume leaked off from the fracture faces into the rock (Carter's law, the module
    /// `leak_off`), m3 (positive out of the fracture).
    pub leaked: f64,
}

impl Balance {
    /// `injected + from_rock - well - joints - drained - leaked`, m3.
    pub fn error(&self) -> f64 {
        self.injected + self.from_rock - self.well - self.joints - self.drained - self.leaked
    }

    /// [`Balance::error`] over the gross injected volume (0 when nothing was injected
    /// and nothing is out of balance).
    pub fn relative_error(&self) -> f64 {
        let e = self.error();
        if e == 0.0 {
            0.0
        } else {
            e.abs() / self.gross_injected.max(f64::MIN_POSITIVE)
        }
    }
}
