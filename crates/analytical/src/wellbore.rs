//! Stresses around a circular hole and breakdown pressures.
//!
//! All stresses and pressures are **compression-positive** (see the crate doc). Angles are
//! in radians, measured counter-clockwise from the `x` axis of the plane normal to the hole
//! (for [`kirsch`], from the direction of `s_hmax`).

use crate::{finite, invalid, non_negative, positive, Result};

/// In-plane stress in polar coordinates `(r, theta)`, Pa, **compression-positive**: the
/// components of `-sigma` for the tension-positive tensor `sigma`. `rt` is the shear
/// component `-sigma_{r theta}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarStress {
    /// Radial normal stress, Pa, compression-positive.
    pub rr: f64,
    /// Hoop (tangential) normal stress, Pa, compression-positive.
    pub tt: f64,
    /// Shear stress `-sigma_{r theta}`, Pa (sign follows the compression-positive tensor).
    pub rt: f64,
}

/// A general in-plane far-field stress in Cartesian axes `(x, y)` of the plane normal to
/// the hole, Pa, **compression-positive** (the components of `-sigma`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneStress {
    /// Normal stress along `x`, Pa, compression-positive.
    pub sxx: f64,
    /// Normal stress along `y`, Pa, compression-positive.
    pub syy: f64,
    /// Shear component of the compression-positive tensor (`-sigma_xy`), Pa.
    pub sxy: f64,
}

fn check_radii(a: f64, r: f64) -> Result<()> {
    positive("a", a)?;
    finite("r", r)?;
    if r < a {
        return invalid("r", r, "must be >= the hole radius a");
    }
    Ok(())
}

/// Kirsch (1898) solution: plane-strain stresses around a circular hole of radius `a` in an
/// infinite linear elastic plate under far-field principal stresses `s_hmax` (along
/// `theta = 0`) and `s_hmin`, with a pressure `p_w` on the wall (Kirsch 1898, superposed with
/// the Lamé term for `p_w`; in the form of Zoback, *Reservoir Geomechanics*, 2007, ch. 6,
/// eq. 6.1, and Jaeger, Cook & Zimmerman, *Fundamentals of Rock Mechanics*, 4th ed., 2007,
/// ch. 8). Total stresses, compression-positive, Pa:
///
/// ```text
/// rho = a/r
/// s_rr =  p_w rho^2 + (sH+sh)/2 (1 - rho^2) + (sH-sh)/2 (1 - 4 rho^2 + 3 rho^4) cos 2theta
/// s_tt = -p_w rho^2 + (sH+sh)/2 (1 + rho^2) - (sH-sh)/2 (1 + 3 rho^4) cos 2theta
/// s_rt = -(sH-sh)/2 (1 + 2 rho^2 - 3 rho^4) sin 2theta
/// ```
///
/// For effective stresses (`s - P0`, compression-positive) pass effective far-field stresses and
/// `p_w - P0` instead. `a`: hole radius, m (> 0); `r`: radius, m (>= a); `theta`: angle
/// from `s_hmax`, rad; `s_hmax`, `s_hmin`: far-field stresses, Pa (any order, any sign);
/// `p_w`: wall pressure, Pa.
pub fn kirsch(
    a: f64,
    r: f64,
    theta: f64,
    s_hmax: f64,
    s_hmin: f64,
    p_w: f64,
) -> Result<PolarStress> {
    kirsch_general(
        a,
        r,
        theta,
        PlaneStress {
            sxx: s_hmax,
            syy: s_hmin,
            sxy: 0.0,
        },
        p_w,
    )
}

/// Kirsch solution for a general in-plane far-field stress `far` (Cartesian, possibly with
/// shear), by superposition of the principal-axis solution (Jaeger, Cook & Zimmerman 2007,
/// ch. 8; Hiramatsu & Oka 1968). With `q = (sxx-syy)/2 cos 2theta + sxy sin 2theta`
/// and `q' = -(sxx-syy)/2 sin 2theta + sxy cos 2theta` (the deviatoric far-field stress
/// resolved at angle `theta` from `x`), compression-positive, Pa:
///
/// ```text
/// s_rr =  p_w rho^2 + (sxx+syy)/2 (1 - rho^2) + q (1 - 4 rho^2 + 3 rho^4)
/// s_tt = -p_w rho^2 + (sxx+syy)/2 (1 + rho^2) - q (1 + 3 rho^4)
/// s_rt =  q' (1 + 2 rho^2 - 3 rho^4)
/// ```
///
/// `theta` is measured from the `x` axis of `far`. Arguments as in [`kirsch`].
pub fn kirsch_general(
    a: f64,
    r: f64,
    theta: f64,
    far: PlaneStress,
    p_w: f64,
) -> Result<PolarStress> {
    check_radii(a, r)?;
    finite("theta", theta)?;
    finite("far.sxx", far.sxx)?;
    finite("far.syy", far.syy)?;
    finite("far.sxy", far.sxy)?;
    finite("p_w", p_w)?;
    let rho2 = (a / r).powi(2);
    let rho4 = rho2 * rho2;
    let mean = 0.5 * (far.sxx + far.syy);
    let dev = 0.5 * (far.sxx - far.syy);
    let (s2, c2) = (2.0 * theta).sin_cos();
    let q = dev * c2 + far.sxy * s2;
    let qp = -dev * s2 + far.sxy * c2;
    Ok(PolarStress {
        rr: p_w * rho2 + mean * (1.0 - rho2) + q * (1.0 - 4.0 * rho2 + 3.0 * rho4),
        tt: -p_w * rho2 + mean * (1.0 + rho2) - q * (1.0 + 3.0 * rho4),
        rt: qp * (1.0 + 2.0 * rho2 - 3.0 * rho4),
    })
}

/// Minimum hoop stress on the wall of a vertical hole, `3 s_hmin - s_hmax - p_w`, Pa,
/// compression-positive, reached at `theta = 0` (in the direction of `s_hmax`) (Kirsch
/// 1898; Zoback 2007, ch. 6). Requires `s_hmax >= s_hmin`.
pub fn kirsch_min_wall_hoop(s_hmax: f64, s_hmin: f64, p_w: f64) -> Result<f64> {
    check_order(s_hmax, s_hmin)?;
    finite("p_w", p_w)?;
    Ok(3.0 * s_hmin - s_hmax - p_w)
}

fn check_order(s_hmax: f64, s_hmin: f64) -> Result<()> {
    finite("s_hmax", s_hmax)?;
    finite("s_hmin", s_hmin)?;
    if s_hmax < s_hmin {
        return invalid("s_hmax", s_hmax, "must be >= s_hmin");
    }
    Ok(())
}

/// Lamé solution for a pressurised hole in an infinite plate (Lamé 1852; Jaeger, Cook &
/// Zimmerman 2007, ch. 8, the thick cylinder with `b -> infinity`): returns `(s_rr, s_tt)` =
/// `(p a^2/r^2, -p a^2/r^2)`, Pa, compression-positive (the hoop stress is tensile).
/// `a`: hole radius, m (> 0); `r`: radius, m (>= a); `p`: wall pressure, Pa.
pub fn lame_infinite(a: f64, r: f64, p: f64) -> Result<(f64, f64)> {
    check_radii(a, r)?;
    finite("p", p)?;
    let rho2 = (a / r).powi(2);
    Ok((p * rho2, -p * rho2))
}

/// Lamé solution for a thick-walled cylinder, inner radius `a` under pressure `p_i`, outer
/// radius `b` under pressure `p_o` (Lamé 1852; Timoshenko & Goodier, *Theory of
/// Elasticity*, 3rd ed., 1970, ch. 4, thick-walled cylinder). Returns `(s_rr, s_tt)`, Pa,
/// compression-positive:
///
/// ```text
/// s_rr = (p_o b^2 - p_i a^2)/(b^2 - a^2) + (p_i - p_o) a^2 b^2 / ((b^2 - a^2) r^2)
/// s_tt = (p_o b^2 - p_i a^2)/(b^2 - a^2) - (p_i - p_o) a^2 b^2 / ((b^2 - a^2) r^2)
/// ```
///
/// `a < b`, m; `a <= r <= b`, m; pressures, Pa. The solution holds in plane stress and
/// plane strain alike (the in-plane stresses do not depend on the moduli).
pub fn lame_thick_cylinder(a: f64, b: f64, r: f64, p_i: f64, p_o: f64) -> Result<(f64, f64)> {
    check_radii(a, r)?;
    finite("b", b)?;
    if b <= a {
        return invalid("b", b, "outer radius must be > the inner radius a");
    }
    if r > b {
        return invalid("r", r, "must be <= the outer radius b");
    }
    finite("p_i", p_i)?;
    finite("p_o", p_o)?;
    let (a2, b2, r2) = (a * a, b * b, r * r);
    let c1 = (p_o * b2 - p_i * a2) / (b2 - a2);
    let c2 = (p_i - p_o) * a2 * b2 / ((b2 - a2) * r2);
    Ok((c1 + c2, c1 - c2))
}

/// Hubbert & Willis (1957) breakdown pressure of an impermeable vertical wellbore,
/// `Pb = 3 s_hmin - s_hmax - p0 + t`, Pa (compression-positive; the wall hoop effective
/// stress reaches `-t`). `s_hmax >= s_hmin`: far-field total horizontal stresses, Pa; `p0`:
/// pore pressure, Pa; `t`: tensile strength, Pa (>= 0).
pub fn hubbert_willis(s_hmax: f64, s_hmin: f64, p0: f64, t: f64) -> Result<f64> {
    check_order(s_hmax, s_hmin)?;
    finite("p0", p0)?;
    non_negative("t", t)?;
    Ok(3.0 * s_hmin - s_hmax - p0 + t)
}

/// Haimson & Fairhurst (1967) breakdown pressure with fluid penetrating a poroelastic wall,
/// `Pb = (3 s_hmin - s_hmax + t - 2 eta p0) / (2 (1 - eta))`, Pa, compression-positive.
/// `eta` in `[0, 0.5]` is the poroelastic stress coefficient ([`poroelastic_eta`]); with
/// `eta = 0` it gives `(3 s_hmin - s_hmax + t)/2`, the slow, leaky limit
/// (impermeable blocks, fluid in the wall joints). Other arguments as in
/// [`hubbert_willis`].
pub fn haimson_fairhurst(s_hmax: f64, s_hmin: f64, p0: f64, t: f64, eta: f64) -> Result<f64> {
    check_order(s_hmax, s_hmin)?;
    finite("p0", p0)?;
    non_negative("t", t)?;
    if !(0.0..=0.5).contains(&eta) {
        return invalid("eta", eta, "must lie in [0, 0.5]");
    }
    Ok((3.0 * s_hmin - s_hmax + t - 2.0 * eta * p0) / (2.0 * (1.0 - eta)))
}

/// Poroelastic stress coefficient `eta = alpha (1 - 2 nu) / (2 (1 - nu))` (Haimson &
/// Fairhurst 1967; Detournay & Cheng 1993), dimensionless, in `[0, 0.5)`. `alpha`: Biot
/// coefficient in `[0, 1]`; `nu`: drained Poisson's ratio in `(0, 0.5)`.
pub fn poroelastic_eta(alpha: f64, nu: f64) -> Result<f64> {
    if !(0.0..=1.0).contains(&alpha) {
        return invalid("alpha", alpha, "Biot coefficient must lie in [0, 1]");
    }
    if !(nu > 0.0 && nu < 0.5) {
        return invalid("nu", nu, "Poisson's ratio must lie in (0, 0.5)");
    }
    Ok(alpha * (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu)))
}
