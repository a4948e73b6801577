//! Flow of a Newtonian fluid in a planar joint and storage in the wellbore.
//!
//! Pressures are compression-positive, Pa; rates are positive into the rock (injection).

use crate::{finite, invalid, positive, Result};

/// Steady radial flow from a well of radius `r_w` into a planar joint of uniform aperture
/// `a` (cubic law, transmissivity `a^3/(12 mu)`; Witherspoon et al. 1980): integrating
/// `Q = -2 pi r a^3/(12 mu) dp/dr` gives
/// `p(r) = p_w - 6 mu Q ln(r / r_w) / (pi a^3)`, Pa.
///
/// `p_w`: well pressure, Pa; `q`: injection rate into the joint, m3/s (any sign);
/// `mu`: viscosity, Pa.s (> 0); `a`: aperture, m (> 0); `r_w`: well radius, m (> 0);
/// `r >= r_w`, m.
pub fn radial_joint_flow_pressure(
    p_w: f64,
    q: f64,
    mu: f64,
    a: f64,
    r_w: f64,
    r: f64,
) -> Result<f64> {
    finite("p_w", p_w)?;
    finite("q", q)?;
    positive("mu", mu)?;
    positive("a", a)?;
    positive("r_w", r_w)?;
    finite("r", r)?;
    if r < r_w {
        return invalid("r", r, "must be >= the well radius r_w");
    }
    Ok(p_w - 6.0 * mu * q * (r / r_w).ln() / (std::f64::consts::PI * a.powi(3)))
}

/// Pressurisation rate of a closed wellbore system before any leak-off,
/// `dp_w/dt = Q K_f / V_w`, Pa/s (mass balance of a compressible fluid of bulk modulus
/// `K_f` in a rigid volume `V_w`; e.g. Zoback 2007, ch. 7, the linear part of a LOT).
///
/// `q`: injection rate, m3/s (any sign: negative for flow-back); `k_f`: fluid bulk modulus,
/// Pa (> 0); `v_w`: system volume, m3 (> 0).
pub fn wellbore_storage_rate(q: f64, k_f: f64, v_w: f64) -> Result<f64> {
    finite("q", q)?;
    positive("k_f", k_f)?;
    positive("v_w", v_w)?;
    Ok(q * k_f / v_w)
}
