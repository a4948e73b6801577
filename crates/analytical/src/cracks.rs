//! Pressurised cracks in an infinite linear elastic solid (Sneddon 1946; Griffith 1921 in
//! the form of Sneddon & Lowengrub 1969).
//!
//! `p` is the net pressure on the faces (fluid pressure minus the far-field normal stress
//! on the crack plane), Pa, compression-positive (a positive `p` opens the crack). `e_p` is
//! the plane-strain modulus `E' = E / (1 - nu^2)`, Pa ([`crate::plane_strain_modulus`]).
//! Openings are the full separation of the faces, m, positive when open.

use std::f64::consts::PI;

use crate::{finite, invalid, positive, Result};

fn check_crack(size_name: &'static str, size: f64, p: f64, e_p: f64) -> Result<()> {
    positive(size_name, size)?;
    finite("p", p)?;
    positive("e_p", e_p)?;
    Ok(())
}

/// Opening of a penny-shaped crack of radius `big_r` under uniform net pressure `p`
/// (Sneddon 1946, Proc. R. Soc.
/// Lond. A 187, the face displacement `u_z` doubled):
/// `w(r) = 8 p R sqrt(1 - (r/R)^2) / (pi E')`, m, for `0 <= r <= R`.
pub fn penny_opening(big_r: f64, p: f64, e_p: f64, r: f64) -> Result<f64> {
    check_crack("big_r", big_r, p, e_p)?;
    if !(0.0..=big_r).contains(&r) {
        return invalid("r", r, "must lie in [0, big_r]");
    }
    let x = r / big_r;
    Ok(8.0 * p * big_r * (1.0 - x * x).max(0.0).sqrt() / (PI * e_p))
}

/// Centre opening of a penny crack, `w(0) = 8 p R / (pi E')`, m (Sneddon 1946).
pub fn penny_max_opening(big_r: f64, p: f64, e_p: f64) -> Result<f64> {
    penny_opening(big_r, p, e_p, 0.0)
}

/// Volume of a penny crack, `V = integral of w(r) 2 pi r dr = 16 p R^3 / (3 E')`, m3
/// (Sneddon 1946).
pub fn penny_volume(big_r: f64, p: f64, e_p: f64) -> Result<f64> {
    check_crack("big_r", big_r, p, e_p)?;
    Ok(16.0 * p * big_r.powi(3) / (3.0 * e_p))
}

/// Mode-I stress intensity factor at the rim of a penny crack under uniform pressure,
/// `K_I = 2 p sqrt(R / pi)`, Pa.m^(1/2) (Sneddon 1946; Tada, Paris & Irwin, *The Stress Analysis of Cracks Handbook*, 2000).
pub fn penny_stress_intensity(big_r: f64, p: f64, e_p: f64) -> Result<f64> {
    check_crack("big_r", big_r, p, e_p)?;
    Ok(2.0 * p * (big_r / PI).sqrt())
}

/// Opening of a plane-strain (Griffith) crack of half-length `c` under uniform net pressure
/// (Sneddon & Lowengrub 1969; Griffith 1921): `w(x) = 4 p sqrt(c^2 - x^2) / E'`, m, for
/// `|x| <= c`.
pub fn griffith_opening(c: f64, p: f64, e_p: f64, x: f64) -> Result<f64> {
    check_crack("c", c, p, e_p)?;
    if !(-c..=c).contains(&x) {
        return invalid("x", x, "must lie in [-c, c]");
    }
    Ok(4.0 * p * (c * c - x * x).max(0.0).sqrt() / e_p)
}

/// Centre opening of a Griffith crack, `w(0) = 4 p c / E'`, m.
pub fn griffith_max_opening(c: f64, p: f64, e_p: f64) -> Result<f64> {
    griffith_opening(c, p, e_p, 0.0)
}

/// Cross-section area (volume per unit length along the crack front) of a Griffith crack,
/// `A = integral_{-c}^{c} w dx = 4 p / E' * (pi c^2 / 2) = 2 pi p c^2 / E'`, m2.
pub fn griffith_area(c: f64, p: f64, e_p: f64) -> Result<f64> {
    check_crack("c", c, p, e_p)?;
    Ok(2.0 * PI * p * c * c / e_p)
}

/// Mode-I stress intensity factor at the tips of a Griffith crack under uniform pressure,
/// `K_I = p sqrt(pi c)`, Pa.m^(1/2) (Irwin 1957).
pub fn griffith_stress_intensity(c: f64, p: f64, e_p: f64) -> Result<f64> {
    check_crack("c", c, p, e_p)?;
    Ok(p * (PI * c).sqrt())
}
