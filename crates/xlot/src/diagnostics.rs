//! The data of the diagnostic plots of a shut-in: pressure against `sqrt(t - t_si)` and the
//! G-function plot, with the lines the closure picks were made from.
//!
//! They are filled by the code that picks ([`crate::interpret()`]): the lines are the very
//! fits behind [`crate::CycleSummary::fcp_sqrt`] and [`crate::CycleSummary::fcp_g`], the
//! departure points their picks. Units: time in s, pressure in Pa, `G` dimensionless.
//! Every sample of the decline, from the effective shut-in `t_si` to the decline's lowest
//! pressure, is a point.

use serde::{Deserialize, Serialize};

use crate::fit::fit_line;
use crate::gfunction::GBound;

/// The samples each side of a point over which `dp/dG` is a least-squares slope, as a
/// fraction of the decline's samples (at least 2 each side): 1/200, so that a derivative
/// spans 1 % of the decline, enough to average the gauge's noise, short beside the bend of
/// a closure.
pub const DERIVATIVE_HALF_WINDOW: f64 = 0.005;

/// A straight line `y = intercept + slope x` fitted to part of a plot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FittedLine {
    /// Slope, unit of `y` per unit of `x` (Pa / s^(1/2) against `sqrt(t - t_si)`, Pa per
    /// unit of `G` against `G`).
    pub slope: f64,
    /// Value at `x = 0`, unit of `y` (Pa).
    pub intercept: f64,
    /// The `x` range of the samples fitted, `[first, last]`, unit of `x`.
    pub x_range: [f64; 2],
    /// Residual standard deviation of the fit, unit of `y` (Pa).
    pub sigma: f64,
}

/// The square-root-of-time plot of a shut-in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SqrtTimePlot {
    /// `[sqrt(t - t_si), p]` of every decline sample, s^(1/2) and Pa.
    pub points: Vec<[f64; 2]>,
    /// The line of the ISIP: `p` against `sqrt(t - t_si)` over the ISIP window, its
    /// intercept the extrapolation to `t_si` (before any cap); `None` without enough samples.
    pub isip_line: Option<FittedLine>,
    /// The early straight line of the closure pick (over the `decline_band`); `None` when
    /// the decline has no such line.
    pub line: Option<FittedLine>,
    /// The closure, `[sqrt(t_c - t_si), p_c]` (s^(1/2), Pa), where the decline departs from
    /// `line`; `None` when it does not (the closure is not reached) or there is no line.
    pub departure: Option<[f64; 2]>,
}

/// One point of the G-function plot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GPoint {
    /// Nolte's `G((t - t_si) / t_p)`, dimensionless.
    pub g: f64,
    /// Pressure, Pa.
    pub p: f64,
    /// `dp/dG`, Pa: the slope of a least-squares line of `p` against `G` through the samples
    /// within [`DERIVATIVE_HALF_WINDOW`] of the decline each side; negative while the
    /// pressure falls.
    pub dp_dg: f64,
    /// The superposition derivative `G dp/dG`, Pa; negative while the pressure falls (plots
    /// usually show its magnitude).
    pub g_dp_dg: f64,
}

/// The G-function plot of a shut-in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GFunctionPlot {
    /// The bound of `g` used.
    pub bound: GBound,
    /// Every decline sample.
    pub points: Vec<GPoint>,
    /// The early straight line of `p` against `G` (over the `decline_band`) of the closure
    /// pick; `None` when the decline has no such line.
    pub line: Option<FittedLine>,
    /// The tangent through the origin of `G dp/dG`: `G dp/dG = tangent_slope * G`, Pa per
    /// unit of `G` (equal to `line.slope`, negative), drawn over `line.x_range`.
    pub tangent_slope: Option<f64>,
    /// The closure `[G_c, p_c]` (dimensionless, Pa), where `G dp/dG` leaves the tangent (the
    /// pressure leaves `line`); `None` when it does not or there is no line.
    pub closure: Option<[f64; 2]>,
}

/// The diagnostic data of one shut-in, for plots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShutInDiagnostics {
    /// The cycle, 1-based.
    pub cycle: usize,
    /// The effective shut-in `t_si`, s, on the record's clock.
    pub shut_in: f64,
    /// The pumping time `t_p = t_si - t_start`, s.
    pub pumping_time: f64,
    /// Pressure against `sqrt(t - t_si)`.
    pub sqrt_time: SqrtTimePlot,
    /// The G-function plot; `None` when `t_p` is not positive.
    pub g_function: Option<GFunctionPlot>,
}

/// `dp/dG` at every point of `(g, p)` by local least squares (see [`GPoint::dp_dg`]); NaN
/// where `G` is constant over the window.
pub(crate) fn derivative(g: &[f64], p: &[f64]) -> Vec<f64> {
    let n = g.len().min(p.len());
    let h = ((n as f64 * DERIVATIVE_HALF_WINDOW) as usize).max(2);
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(h), (i + h + 1).min(n));
            fit_line(&g[a..b], &p[a..b]).map_or(f64::NAN, |l| l.slope)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_of_a_line_and_a_parabola() {
        let g: Vec<f64> = (0..100).map(|i| 0.01 * i as f64).collect();
        let p: Vec<f64> = g.iter().map(|g| 2e7 - 3e6 * g).collect();
        for d in derivative(&g, &p) {
            assert!((d + 3e6).abs() < 1e-3, "{d}");
        }
        // p = g^2: the centred slope is 2 g exactly inside.
        let p: Vec<f64> = g.iter().map(|g| g * g).collect();
        let d = derivative(&g, &p);
        assert!((d[50] - 1.0).abs() < 1e-9, "{}", d[50]);
        assert!(derivative(&[1.0; 5], &[1.0; 5])[2].is_nan());
    }
}
