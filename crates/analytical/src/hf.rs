//! Vertex (limiting-regime) solutions of hydraulic fractures driven by a Newtonian fluid at
//! a constant injection rate, without leak-off, in an infinite impermeable elastic solid.
//!
//! Notation (Savitski & Detournay 2002; Detournay 2016, Annu. Rev. Fluid Mech. 48):
//! `e_p = E' = E/(1 - nu^2)` (Pa), `mu_p = mu' = 12 mu` (Pa.s), `k_p = K' = 4 sqrt(2/pi)
//! K_Ic` (Pa.m^(1/2)); see [`crate::plane_strain_modulus`], [`crate::mu_prime`],
//! [`crate::k_prime`]. Net pressure is fluid pressure minus the confining stress normal to
//! the fracture, Pa, compression-positive. Openings in m, times in s.
//!
//! The constants are Savitski & Detournay's (2002, radial) and Adachi & Detournay's
//! (2002, KGD). **Sources differ in the third digit** (GEOS's validation decks, PyFrac, Dontsov's approximations): compare with a
//! tolerance of about 1 %.

use crate::{invalid, positive, Result};

/// A vertex solution at one time: fracture size, opening at the injection point and net
/// pressure at the injection point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HfVertex {
    /// Fracture radius (radial) or half-length (KGD), m.
    pub length: f64,
    /// Opening at the injection point, m.
    pub opening_centre: f64,
    /// Net pressure at the injection point, Pa, compression-positive; `None` where the
    /// vertex solution is singular there (radial viscosity vertex: logarithmic; use
    /// [`radial_viscosity_net_pressure`] at `rho > 0`).
    pub net_pressure: Option<f64>,
}

fn check(e_p: f64, x_name: &'static str, x: f64, q: f64, t: f64) -> Result<()> {
    positive("e_p", e_p)?;
    positive(x_name, x)?;
    positive("q", q)?;
    positive("t", t)?;
    Ok(())
}

/// Radial (penny) hydraulic fracture, viscosity-storage vertex M (Savitski & Detournay
/// 2002, zero-order M solution):
/// `R = 0.6955 (E' Q^3 t^4 / mu')^(1/9)`, `w(0) = 1.1977 (mu'^2 Q^3 t / E'^2)^(1/9)`;
/// the net pressure is singular at the inlet (`net_pressure = None`).
///
/// `e_p`: E', Pa; `mu_p`: mu', Pa.s; `q`: injection rate, m3/s; `t`: time since the start
/// of injection, s; all > 0.
pub fn radial_viscosity(e_p: f64, mu_p: f64, q: f64, t: f64) -> Result<HfVertex> {
    check(e_p, "mu_p", mu_p, q, t)?;
    Ok(HfVertex {
        length: 0.6955 * (e_p * q.powi(3) * t.powi(4) / mu_p).powf(1.0 / 9.0),
        opening_centre: 1.1977 * (mu_p * mu_p * q.powi(3) * t / (e_p * e_p)).powf(1.0 / 9.0),
        net_pressure: None,
    })
}

/// Net pressure of the radial viscosity vertex at `rho = r/R` in `(0, 1)`, Pa: the
/// zero-order solution of Savitski & Detournay (2002),
/// `p = (mu' E'^2 / t)^(1/3) Pi(rho)`, with
/// `Pi(rho) = A1 (omega1 - 2 / (3 (1 - rho)^(1/3))) - B (ln(rho/2) + 1)`,
/// `A1 = 0.3581`, `B = 0.09269`, `omega1 = 2.479`. It is logarithmically singular at the
/// inlet and tends to `-infinity` (suction) at the tip. The refined (first-order)
/// solution differs from this one by well under 1 % for `rho` in `[0.1, 0.5]`.
pub fn radial_viscosity_net_pressure(e_p: f64, mu_p: f64, t: f64, rho: f64) -> Result<f64> {
    positive("e_p", e_p)?;
    positive("mu_p", mu_p)?;
    positive("t", t)?;
    if !(rho > 0.0 && rho < 1.0) {
        return invalid("rho", rho, "must lie in (0, 1)");
    }
    const A1: f64 = 0.3581;
    const B: f64 = 0.09269;
    const OMEGA1: f64 = 2.479;
    let pi = A1 * (OMEGA1 - 2.0 / (3.0 * (1.0 - rho).cbrt())) - B * ((rho / 2.0).ln() + 1.0);
    Ok((mu_p * e_p * e_p / t).cbrt() * pi)
}

/// Radial hydraulic fracture, toughness-storage vertex K (Savitski & Detournay 2002): a
/// Sneddon penny crack at uniform pressure whose rim stress intensity equals `K_Ic` and
/// whose volume is `Q t`:
/// `R = 0.8546 (E' Q t / K')^(2/5)`, `w(0) = 0.6537 (K'^4 Q t / E'^4)^(1/5)`,
/// `p_net = 0.3004 (K'^6 / (E' Q t))^(1/5)`.
///
/// `e_p`: E', Pa; `k_p`: K', Pa.m^(1/2); `q`: m3/s; `t`: s; all > 0.
pub fn radial_toughness(e_p: f64, k_p: f64, q: f64, t: f64) -> Result<HfVertex> {
    check(e_p, "k_p", k_p, q, t)?;
    Ok(HfVertex {
        length: 0.8546 * (e_p * q * t / k_p).powf(0.4),
        opening_centre: 0.6537 * (k_p.powi(4) * q * t / e_p.powi(4)).powf(0.2),
        net_pressure: Some(0.3004 * (k_p.powi(6) / (e_p * q * t)).powf(0.2)),
    })
}

/// Characteristic time of the transition from the viscosity to the toughness vertex of a
/// radial fracture, `t_mk = (mu'^5 E'^13 Q^3 / K'^18)^(1/2)`, s (Savitski & Detournay
/// 2002; the dimensionless toughness is `K_m = (t / t_mk)^(1/9)`).
pub fn t_mk(e_p: f64, mu_p: f64, k_p: f64, q: f64) -> Result<f64> {
    positive("e_p", e_p)?;
    positive("mu_p", mu_p)?;
    positive("k_p", k_p)?;
    positive("q", q)?;
    // Logarithms avoid overflow of E'^13 and K'^18.
    let ln = 5.0 * mu_p.ln() + 13.0 * e_p.ln() + 3.0 * q.ln() - 18.0 * k_p.ln();
    Ok((0.5 * ln).exp())
}

/// Propagation regime of a radial fracture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RadialRegime {
    /// `t / t_mk < 4.5e-2`: the viscosity vertex applies.
    Viscosity,
    /// In between: neither vertex solution applies.
    Transition,
    /// `t / t_mk > 2.6e6`: the toughness vertex applies.
    Toughness,
}

/// Regime of a radial fracture at time `t` (s) given `t_mk` (s) from [`t_mk`], with the
/// bounds of Savitski & Detournay (2002): viscosity below `4.5e-2`, toughness above `2.6e6`.
pub fn radial_regime(t: f64, t_mk: f64) -> Result<RadialRegime> {
    positive("t", t)?;
    positive("t_mk", t_mk)?;
    let tau = t / t_mk;
    Ok(if tau < 4.5e-2 {
        RadialRegime::Viscosity
    } else if tau > 2.6e6 {
        RadialRegime::Toughness
    } else {
        RadialRegime::Transition
    })
}

/// Dimensionless toughness of a plane-strain (KGD) fracture,
/// `K_m = K' / (E'^3 mu' Q)^(1/4)` (Detournay 2004; it does not change with time): the
/// viscosity vertex applies for `K_m` below about 1, the toughness vertex above about 4.
///
/// `q`: injection rate per unit height into both wings, m2/s; others as in [`t_mk`].
pub fn kgd_toughness_number(e_p: f64, mu_p: f64, k_p: f64, q: f64) -> Result<f64> {
    positive("e_p", e_p)?;
    positive("mu_p", mu_p)?;
    positive("k_p", k_p)?;
    positive("q", q)?;
    Ok(k_p / (e_p.powi(3) * mu_p * q).powf(0.25))
}

/// Plane-strain (KGD) hydraulic fracture, viscosity vertex (Adachi & Detournay 2002;
/// Detournay 2016): half-length `l = 0.6152 (E' Q^3 / mu')^(1/6) t^(2/3)`; the inlet
/// opening and net pressure follow from the relations quoted in GEOS's KGD
/// viscosity-dominated validation, `w(0)^2 = 2.1 (mu' Q / E')^(1/2) l` and
/// `w(0) p(0) = 0.62 (mu' Q E')^(1/2)` (two significant digits only).
///
/// `q`: injection rate per unit height into both wings, m2/s; others as in
/// [`radial_viscosity`].
pub fn kgd_viscosity(e_p: f64, mu_p: f64, q: f64, t: f64) -> Result<HfVertex> {
    check(e_p, "mu_p", mu_p, q, t)?;
    let l = 0.6152 * (e_p * q.powi(3) / mu_p).powf(1.0 / 6.0) * t.powf(2.0 / 3.0);
    let w0 = (2.1 * (mu_p * q / e_p).sqrt() * l).sqrt();
    Ok(HfVertex {
        length: l,
        opening_centre: w0,
        net_pressure: Some(0.62 * (mu_p * q * e_p).sqrt() / w0),
    })
}

/// Plane-strain (KGD) hydraulic fracture, toughness vertex (Adachi & Detournay 2002;
/// Detournay 2016): a Griffith crack at uniform pressure with `K_I = K_Ic` and area `Q t`:
/// `l = 0.9324 (E' Q t / K')^(2/3)`, `w(0) = 0.6828 (K'^2 Q t / E'^2)^(1/3)`,
/// `p_net = K_Ic / sqrt(pi l) = K' / (4 sqrt(2 l))`.
///
/// `q`: injection rate per unit height into both wings, m2/s; others as in
/// [`radial_toughness`].
pub fn kgd_toughness(e_p: f64, k_p: f64, q: f64, t: f64) -> Result<HfVertex> {
    check(e_p, "k_p", k_p, q, t)?;
    let l = 0.9324 * (e_p * q * t / k_p).powf(2.0 / 3.0);
    Ok(HfVertex {
        length: l,
        opening_centre: 0.6828 * (k_p * k_p * q * t / (e_p * e_p)).cbrt(),
        net_pressure: Some(k_p / (4.0 * (2.0 * l).sqrt())),
    })
}
