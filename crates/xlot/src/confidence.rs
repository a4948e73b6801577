//! How sure a pick is: `clear`, `weak` or `not reached`, with the measurement behind it.
//!
//! A pick made where the record departs from a fitted line (the LOP and Pr from the
//! pressurisation trend, both closures from the decline's early straight line) is graded by
//! how far and for how long the data leave that line, in units of the noise `sigma`: the
//! residual standard deviation of the line's fit, floored at `min_tolerance` times the
//! pressure range searched (so that the round-off of a noise-free record is not counted in
//! sigmas). Over the samples from the pick to the end of the searched range (where, by the
//! detection, the curve stays on the departure side of the line), let `d_k` be the
//! [`CLEAR_SAMPLES`]-th largest deviation from the line:
//!
//! ```text
//! clear  when  d_k >= CLEAR_SIGMA * sigma   (at least CLEAR_SAMPLES samples beyond CLEAR_SIGMA sigma)
//! weak   otherwise                          (detected, beyond the tolerance for `sustain` samples, but small or short)
//! ```
//!
//! The same measure grades a peak (the fall of the pressure after it, against the noise of
//! its cycle's pressurisation line). An ISIP is `weak` when its extrapolation overshoots the
//! pressure measured at the effective shut-in by more than `noise_factor` sigma of its fit
//! (the early decline is curved and the pick is capped) or when its fitting window holds
//! fewer than 5 samples; an FPP is `weak` when its window still drifts, the change of a
//! least-squares line across it exceeding `noise_factor` sigma of that line.
//! `not reached` is the grade of a closure the decline does not reach within its shut-in.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A departure is `clear` when at least [`CLEAR_SAMPLES`] samples after the pick lie
/// beyond this many noise standard deviations from the fitted line. 6: twice the default
/// detection threshold (`noise_factor` = 3), so a clear departure is well past the noise,
/// not at its edge.
pub const CLEAR_SIGMA: f64 = 6.0;

/// The number of samples that must lie beyond [`CLEAR_SIGMA`] for a `clear` pick. 20: four
/// times the default `sustain` of 5, so that a short excursion (a pump stroke, a few noisy
/// samples) or a departure at the very end of a record stays `weak`.
pub const CLEAR_SAMPLES: usize = 20;

/// How sure a pick is. Serialised as `"clear"`, `"weak"` or `"not_reached"`; printed as
/// `clear`, `weak` or `not reached`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Confidence {
    /// The feature stands well above the noise and lasts (see the module documentation).
    Clear,
    /// The feature is detected but is small beside the noise, or short.
    Weak,
    /// The feature is not in the record (a closure the decline does not reach before its
    /// shut-in or the record ends); the pick is then a bound, not a value.
    NotReached,
}

impl fmt::Display for Confidence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Confidence::Clear => "clear",
            Confidence::Weak => "weak",
            Confidence::NotReached => "not reached",
        })
    }
}

/// The noise unit of a fit: its residual standard deviation `sigma`, Pa, floored at
/// `floor`, Pa. Returns the unit and whether the floor set it.
pub(crate) fn noise_unit(sigma: f64, floor: f64) -> (f64, bool) {
    if sigma >= floor {
        (sigma, false)
    } else {
        (floor, true)
    }
}

/// How far and how long a curve stays beyond a line after a pick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Excursion {
    /// The [`CLEAR_SAMPLES`]-th largest deviation, in noise units (0 with fewer samples).
    pub level: f64,
    /// Samples from the pick on with a deviation above the detection tolerance.
    pub beyond: usize,
    /// Time from the pick to the last of those samples, s.
    pub duration: f64,
    /// Samples from the pick to the end of the searched range.
    pub samples: usize,
    /// The noise unit, Pa.
    pub sigma: f64,
    /// Whether `sigma` is the floor rather than the fit's residual standard deviation.
    pub floored: bool,
}

impl Excursion {
    /// Measure `(time, deviation)` pairs (s, Pa; deviation positive on the departure side)
    /// from the pick on, against the noise unit `sigma` (Pa, `floored` as
    /// [`noise_unit`] says) and the detection tolerance `tol` (Pa).
    pub fn measure(
        points: impl Iterator<Item = (f64, f64)>,
        sigma: f64,
        floored: bool,
        tol: f64,
    ) -> Excursion {
        let mut devs = Vec::new();
        let (mut beyond, mut t0, mut t_last) = (0usize, None, None);
        for (t, d) in points {
            t0.get_or_insert(t);
            if d > tol {
                beyond += 1;
                t_last = Some(t);
            }
            devs.push(d);
        }
        let samples = devs.len();
        devs.sort_by(|a, b| b.total_cmp(a));
        let level = if samples >= CLEAR_SAMPLES && sigma > 0.0 {
            devs[CLEAR_SAMPLES - 1] / sigma
        } else {
            0.0
        };
        let duration = match (t0, t_last) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        };
        Excursion {
            level,
            beyond,
            duration,
            samples,
            sigma,
            floored,
        }
    }

    /// `clear` when [`Excursion::level`] reaches [`CLEAR_SIGMA`], else `weak`.
    pub fn grade(&self) -> Confidence {
        if self.level >= CLEAR_SIGMA {
            Confidence::Clear
        } else {
            Confidence::Weak
        }
    }

    /// The measurement in words, after `what` (e.g. "the decline leaves its early line").
    pub fn reason(&self, what: &str) -> String {
        let sigma = if self.floored {
            format!(
                "sigma = {:.2} kPa, the floor min_tolerance x range, above the fit's residual s.d.",
                self.sigma / 1e3
            )
        } else {
            format!(
                "sigma = {:.2} kPa, the fit's residual s.d.",
                self.sigma / 1e3
            )
        };
        let rule = format!("clear: {CLEAR_SAMPLES} samples or more beyond {CLEAR_SIGMA} sigma");
        if self.samples < CLEAR_SAMPLES {
            format!(
                "{what}, but only {} samples follow the pick ({rule}; {sigma})",
                self.samples
            )
        } else {
            format!(
                "{what} by {:.1} sigma or more at {CLEAR_SAMPLES} samples, {} samples beyond the detection tolerance over {:.1} s ({rule}; {sigma})",
                self.level, self.beyond, self.duration
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grade_follows_the_twentieth_largest_deviation() {
        // 30 samples; 19 far beyond the line and 11 just past the tolerance: weak.
        let pts = |far: usize| (0..30).map(move |i| (i as f64, if i < far { 100.0 } else { 3.5 }));
        let e = Excursion::measure(pts(19), 1.0, false, 3.0);
        assert_eq!(e.beyond, 30);
        assert_eq!(e.level, 3.5);
        assert_eq!(e.grade(), Confidence::Weak);
        let e = Excursion::measure(pts(20), 1.0, false, 3.0);
        assert_eq!(e.level, 100.0);
        assert_eq!(e.grade(), Confidence::Clear);
        assert!(
            e.reason("it leaves").contains("100.0 sigma"),
            "{}",
            e.reason("x")
        );
        // Too few samples after the pick: weak whatever their size.
        let e = Excursion::measure(pts(19).take(19), 1.0, false, 3.0);
        assert_eq!(e.grade(), Confidence::Weak);
        assert!(e.reason("it leaves").contains("only 19 samples"));
        assert_eq!(Confidence::NotReached.to_string(), "not reached");
    }
}
