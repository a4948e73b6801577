//! Closed-form reference solutions for blockfrac's verification: stresses around a
//! borehole (Kirsch, Lamé), breakdown pressures (Hubbert & Willis, Haimson & Fairhurst),
//! pressurised cracks (Sneddon, Griffith), hydraulic-fracture vertex solutions (Savitski &
//! Detournay radial, KGD) and flow in a planar joint and a wellbore.
//!
//! This crate depends on nothing of blockfrac's, so that the references stay independent
//! of the code they check.
//!
//! # Units and signs
//! SI throughout: Pa, m, s, m3/s, Pa.s, radians.
//!
//! **Every stress and pressure in this crate is compression-positive** (a positive number
//! is a compressive magnitude), unlike the simulator's tension-positive stress tensors.
//! Callers convert: a tension-positive tensor `sigma` corresponds to `-sigma` here.
//! Openings (apertures) are positive when the crack faces move apart.
//!
//! # Errors
//! Every function validates its inputs (radii, moduli, Poisson's ratio, times...) and
//! returns [`AnalyticalError`] naming the offending argument instead of a NaN or a panic.
#![warn(missing_docs)]

pub mod cracks;
pub mod flow;
pub mod hf;
pub mod wellbore;

pub use cracks::{
    griffith_area, griffith_max_opening, griffith_opening, griffith_stress_intensity,
    penny_max_opening, penny_opening, penny_stress_intensity, penny_volume,
};
pub use flow::{radial_joint_flow_pressure, wellbore_storage_rate};
pub use hf::{
    kgd_toughness, kgd_toughness_number, kgd_viscosity, radial_regime, radial_toughness,
    radial_viscosity, radial_viscosity_net_pressure, t_mk, HfVertex, RadialRegime,
};
pub use wellbore::{
    haimson_fairhurst, hubbert_willis, kirsch, kirsch_general, kirsch_min_wall_hoop, lame_infinite,
    lame_thick_cylinder, poroelastic_eta, PlaneStress, PolarStress,
};

/// An invalid input to a closed-form solution: which argument, its value and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalyticalError {
    /// An argument is out of its domain (for example `r < a`, a negative modulus, or
    /// Poisson's ratio outside `(0, 0.5)`).
    #[error("invalid argument `{name}` = {value}: {reason}")]
    InvalidArgument {
        /// Name of the argument as in the function's signature.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        reason: &'static str,
    },
}

/// Result of a closed-form solution.
pub type Result<T> = std::result::Result<T, AnalyticalError>;

pub(crate) fn invalid<T>(name: &'static str, value: f64, reason: &'static str) -> Result<T> {
    Err(AnalyticalError::InvalidArgument {
        name,
        value,
        reason,
    })
}

/// Checks that `x` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        invalid(name, x, "must be finite and > 0")
    }
}

/// Checks that `x` is finite and >= 0.
pub(crate) fn non_negative(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        invalid(name, x, "must be finite and >= 0")
    }
}

/// Checks that `x` is finite (any sign).
pub(crate) fn finite(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        invalid(name, x, "must be finite")
    }
}

/// Plane-strain modulus `E' = E / (1 - nu^2)`, Pa.
///
/// `e`: Young's modulus, Pa, > 0; `nu`: Poisson's ratio, in `(0, 0.5)`.
pub fn plane_strain_modulus(e: f64, nu: f64) -> Result<f64> {
    positive("e", e)?;
    if !(nu > 0.0 && nu < 0.5) {
        return invalid("nu", nu, "Poisson's ratio must lie in (0, 0.5)");
    }
    Ok(e / (1.0 - nu * nu))
}

/// Scaled toughness `K' = 4 sqrt(2/pi) K_Ic`, Pa.m^(1/2) (Savitski & Detournay 2002
/// notation). `k_ic`: plane-strain fracture toughness, Pa.m^(1/2), > 0.
pub fn k_prime(k_ic: f64) -> Result<f64> {
    positive("k_ic", k_ic)?;
    Ok(4.0 * (2.0 / std::f64::consts::PI).sqrt() * k_ic)
}

/// Scaled viscosity `mu' = 12 mu`, Pa.s. `mu`: dynamic viscosity, Pa.s, > 0.
pub fn mu_prime(mu: f64) -> Result<f64> {
    positive("mu", mu)?;
    Ok(12.0 * mu)
}
