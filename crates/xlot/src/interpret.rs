//! The picks of an (extended) leak-off test and how they are made.
//!
//! The record is split into injection cycles by the rate ([`detect_cycles`]); each cycle has
//! a pressurisation (from the lowest pressure before it to its peak) and a shut-in decline.
//! Each pick below documents its method; the defaults of [`Options`] say what the methods'
//! few parameters are and why. Field practice followed: Kunze & Steiger (1992, SPE 24593,
//! "Accurate in-situ stress measurements during drilling operations"), Raaen, Horsrud,
//! Kjørholt & Økland (2006, Int. J. Rock Mech. Min. Sci. 43, 37-48, "Improved routine
//! estimation of the minimum horizontal stress component from extended leak-off tests"),
//! Zoback (2007, *Reservoir Geomechanics*, ch. 7), Haimson & Cornet (2003, ISRM suggested
//! methods for rock stress estimation, part 3, Int. J. Rock Mech. Min. Sci. 40, 1011-1020)
//! and, for the decline, Nolte (1979, SPE 8341), Castillo (1987, SPE 16417) and Barree,
//! Barree & Craig (2009, SPE Prod. & Oper. 24(3), "Holistic fracture diagnostics").
//!
//! ## The shut-in decline
//! The decline of a cycle starts at the *effective shut-in* `t_si`: the sample of highest
//! pressure in the first half of the shut-in. It is the first shut-in sample when the
//! pressure falls at once; when the downhole pressure still rises after the surface rate
//! stops (fluid still entering the interval from the compressed string, as in the FORGE
//! record), it is where the pressure starts to fall; a water-hammer spike moves it by a
//! fraction of a second. The decline ends at its lowest pressure before the next cycle
//! (or the end of the record); the pumping time of the G-function is `t_p = t_si -
//! t_start`.
//!
//! ## Confidence
//! Each pick says how sure it is ([`Confidence`]) and why, in a sentence with the numbers.
//! With `sigma` the residual standard deviation of the line a pick departs from (floored at
//! `min_tolerance` times the rise or fall searched), the departure picks (LOP, Pr, the
//! closures, each cycle's departure) are `clear` when at least
//! [`CLEAR_SAMPLES`](crate::CLEAR_SAMPLES) = 20 samples after the pick lie beyond
//! [`CLEAR_SIGMA`](crate::CLEAR_SIGMA) = 6 sigma from the line, else `weak`; detection
//! itself needs `noise_factor` sigma for `sustain` samples, so a `weak` pick is one that
//! clears the detection but not the grade. Peaks (each cycle's, the FBP) are graded by the
//! same measure of the fall after them (to the decline's end; for the FBP, while pumping),
//! with the sigma of the cycle's pressurisation line. The ISIP is `clear` unless its line
//! extrapolates above the pressure measured at `t_si` by more than `noise_factor` sigma of
//! its fit (it is then capped there) or its window holds fewer than 5 samples; the FPP is
//! `clear` when a least-squares line over its window changes across it by at most
//! `noise_factor` sigma of that line. A decline that stays on its early straight line to its
//! lowest pressure, before the next injection or the end of the record, has a closure
//! [`Closure::NotReached`]: no pressure, and that lowest pressure as an upper bound.
//!
//! ## Oddities
//! [`Picks::oddities`] lists what the picks do not expect: a cycle's peak after its shut-in
//! (the FBP or peak is then not a pumping pressure), a pressure that rises during a shut-in
//! by more than `noise_factor` times the noise (second-difference estimate, on an average
//! over `sustain` samples, from `isip_skip` after the shut-in), a record whose rate never
//! falls to the shut-in threshold, and steps of time longer than
//! [`GAP_FACTOR`](crate::GAP_FACTOR) = 10 times the median step.

use serde::{Deserialize, Serialize};

use crate::confidence::{self, Confidence, Excursion};
use crate::cycles::{detect_cycles, Cycle};
use crate::diagnostics::{
    self, FittedLine, GFunctionPlot, GPoint, ShutInDiagnostics, SqrtTimePlot,
};
use crate::fit::{first_departure, fit_line, median, Line, Side};
use crate::gfunction::{g_function, GBound};
use crate::oddities::{self, Oddity};
use crate::{Record, XlotError};

/// Parameters of the interpretation. Every default is stated with its reason; the defaults
/// suit both a drilling XLOT sampled every second and a straddle-packer test sampled at
/// 8 Hz.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// A sample is pumping when its rate exceeds this fraction of the record's largest rate,
    /// in `(0, 1)`. Default 0.05: above flow-meter noise at zero rate, below any real
    /// pumping rate of a test that varies its rate by less than a factor 20.
    pub rate_threshold: f64,
    /// A rate change between two pumping samples larger than this fraction of the
    /// record's largest rate starts a new stretch of the pressurisation, in `(0, 1)`.
    /// Default 0.02: a step of the pump (the FORGE record steps by 4 %), above the meter's
    /// noise (0.4 % there).
    pub rate_step: f64,
    /// Shortest shut-in, s (`>= 0`): injection runs separated by less are one cycle. Default
    /// 10 s, longer than a pump hiccup or a meter dropout, shorter than any shut-in worth
    /// analysing.
    pub min_shut_in: f64,
    /// The pressure band of a pressurisation over which its linear trend is fitted, as
    /// fractions of the cycle's rise from its base to its peak (`0 <= lo < hi < 1`).
    /// Default `[0.2, 0.5]`: above the early non-linear part (closing of compliance in the
    /// string and packers, air), below the leak-off or reopening.
    pub pressurisation_band: [f64; 2],
    /// The pressure band of a decline over which its early straight line (against
    /// `sqrt(t - t_si)` or `G`) is fitted, as fractions of the decline's fall from `t_si`
    /// to its end (`0 <= lo < hi < 1`). Default `[0.05, 0.25]`: past the first, steep
    /// samples, and before closure in a test whose closure comes after the first quarter
    /// of the fall. A test that closes earlier needs a narrower band.
    pub decline_band: [f64; 2],
    /// A departure from a fitted line must exceed `noise_factor` times the standard
    /// deviation of the fit's residuals (and at least `min_tolerance` of the range).
    /// Default 3: three standard deviations of the noise.
    pub noise_factor: f64,
    /// Smallest departure tolerance, as a fraction of the pressure range of the cycle's
    /// rise or of the decline's fall, in `[0, 1)`. Default 0.001: keeps a noise-free record
    /// from reporting round-off as a departure.
    pub min_tolerance: f64,
    /// A departure must last this many consecutive samples (`>= 1`). Default 5: one noisy
    /// sample, or two, is not a departure.
    pub sustain: usize,
    /// A cycle is the breakdown cycle when, while still pumping, its pressure falls after
    /// its peak by more than this fraction of its rise, in `(0, 1)`. Default 0.05: a drop
    /// well above the noise and the ripple of a rate change, small beside a breakdown.
    pub breakdown_drop: f64,
    /// The FPP is the median pressure over this last fraction of the injection after the
    /// breakdown peak, in `(0, 1]`. Default 0.5: past the fall from the peak.
    pub fpp_fraction: f64,
    /// Samples of the decline earlier than this after `t_si`, s, are not used for the ISIP
    /// and closure fits (`>= 0`). Default 1 s: water hammer and the gauge's response.
    pub isip_skip: f64,
    /// Length of the early decline fitted for the ISIP, s, starting `isip_skip` after
    /// `t_si` (`> 0`). Default 10 s: the first seconds, before the decline bends.
    pub isip_window: f64,
    /// The bound of Nolte's `g` function for the G-function closure. Default `alpha = 1/2`.
    pub g_bound: GBound,
    /// Pore pressure P0 at the gauge depth, Pa, absolute. Needed for the sigma_H estimate
    /// only; default `None`.
    pub pore_pressure: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rate_threshold: 0.05,
            rate_step: 0.02,
            min_shut_in: 10.0,
            pressurisation_band: [0.2, 0.5],
            decline_band: [0.05, 0.25],
            noise_factor: 3.0,
            min_tolerance: 1e-3,
            sustain: 5,
            breakdown_drop: 0.05,
            fpp_fraction: 0.5,
            isip_skip: 1.0,
            isip_window: 10.0,
            g_bound: GBound::AlphaHalf,
            pore_pressure: None,
        }
    }
}

impl Options {
    /// Check every option's domain.
    pub fn validate(&self) -> Result<(), XlotError> {
        let bad = |name, value, reason| {
            Err(XlotError::InvalidOption {
                name,
                value,
                reason,
            })
        };
        let open01 = |x: f64| x > 0.0 && x < 1.0;
        if !open01(self.rate_threshold) {
            return bad("rate_threshold", self.rate_threshold, "must be in (0, 1)");
        }
        if !open01(self.rate_step) {
            return bad("rate_step", self.rate_step, "must be in (0, 1)");
        }
        if !(self.min_shut_in >= 0.0 && self.min_shut_in.is_finite()) {
            return bad("min_shut_in", self.min_shut_in, "must be finite and >= 0 s");
        }
        for (name, [lo, hi]) in [
            ("pressurisation_band", self.pressurisation_band),
            ("decline_band", self.decline_band),
        ] {
            if !(lo >= 0.0 && lo < hi && hi < 1.0) {
                return bad(name, hi, "must be [lo, hi] with 0 <= lo < hi < 1");
            }
        }
        if !(self.noise_factor >= 0.0 && self.noise_factor.is_finite()) {
            return bad("noise_factor", self.noise_factor, "must be finite and >= 0");
        }
        if !(self.min_tolerance >= 0.0 && self.min_tolerance < 1.0) {
            return bad("min_tolerance", self.min_tolerance, "must be in [0, 1)");
        }
        if self.sustain == 0 {
            return bad("sustain", 0.0, "must be at least 1 sample");
        }
        if !open01(self.breakdown_drop) {
            return bad("breakdown_drop", self.breakdown_drop, "must be in (0, 1)");
        }
        if !(self.fpp_fraction > 0.0 && self.fpp_fraction <= 1.0) {
            return bad("fpp_fraction", self.fpp_fraction, "must be in (0, 1]");
        }
        if !(self.isip_skip >= 0.0 && self.isip_skip.is_finite()) {
            return bad("isip_skip", self.isip_skip, "must be finite and >= 0 s");
        }
        if !(self.isip_window > 0.0 && self.isip_window.is_finite()) {
            return bad("isip_window", self.isip_window, "must be finite and > 0 s");
        }
        if let Some(p0) = self.pore_pressure {
            if !(p0.is_finite() && p0 >= 0.0) {
                return bad("pore_pressure", p0, "must be finite and >= 0 Pa (absolute)");
            }
        }
        Ok(())
    }
}

/// A picked point of the record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pick {
    /// Time of the pick, s, on the record's clock.
    pub time: f64,
    /// Pressure, Pa, absolute, compression-positive.
    pub pressure: f64,
    /// How it was picked, with the cycle (1-based) it comes from.
    pub method: String,
    /// How sure the pick is: [`Confidence::Clear`] or [`Confidence::Weak`] (a pick that is
    /// not reached is a [`ClosureBound`], never a `Pick`).
    pub confidence: Confidence,
    /// The measurement behind the confidence, in words, with the rule's thresholds.
    pub reason: String,
}

/// A closure pick: the decline reaches closure within its shut-in, or it does not and only
/// a bound is known. Serialised without a tag: a reached closure is a [`Pick`] (it has a
/// `pressure`), one not reached is a [`ClosureBound`] (it has a `lowest_pressure` and no
/// `pressure`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Closure {
    /// The decline departs from its early straight line: the closure, `clear` or `weak`.
    Reached(Pick),
    /// The decline stays on its early straight line to the end of its shut-in.
    NotReached(ClosureBound),
}

/// A closure not reached within a shut-in: an upper bound, not a value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClosureBound {
    /// The lowest pressure of the shut-in's decline, Pa, absolute: closure, if the fracture
    /// closes at all, is below it (an upper bound on the closure pressure).
    pub lowest_pressure: f64,
    /// Time of that lowest pressure, s, on the record's clock (the decline's last sample).
    pub time: f64,
    /// The method that was applied, with the cycle (1-based).
    pub method: String,
    /// Always [`Confidence::NotReached`] (kept so that every pick in the JSON has one).
    pub confidence: Confidence,
    /// Why, in words: the line, how far the decline went, where the shut-in ended.
    pub reason: String,
}

impl Closure {
    /// The pick of a reached closure.
    pub fn pick(&self) -> Option<&Pick> {
        match self {
            Closure::Reached(p) => Some(p),
            Closure::NotReached(_) => None,
        }
    }

    /// The bound of a closure not reached.
    pub fn bound(&self) -> Option<&ClosureBound> {
        match self {
            Closure::Reached(_) => None,
            Closure::NotReached(b) => Some(b),
        }
    }

    /// The closure pressure of a reached closure, Pa.
    pub fn pressure(&self) -> Option<f64> {
        self.pick().map(|p| p.pressure)
    }

    /// The confidence: that of the pick, or [`Confidence::NotReached`].
    pub fn confidence(&self) -> Confidence {
        match self {
            Closure::Reached(p) => p.confidence,
            Closure::NotReached(_) => Confidence::NotReached,
        }
    }

    /// The time of the pick, or of the lowest pressure of a closure not reached, s.
    pub fn time(&self) -> f64 {
        match self {
            Closure::Reached(p) => p.time,
            Closure::NotReached(b) => b.time,
        }
    }

    /// The method applied.
    pub fn method(&self) -> &str {
        match self {
            Closure::Reached(p) => &p.method,
            Closure::NotReached(b) => &b.method,
        }
    }

    /// The reason for the confidence.
    pub fn reason(&self) -> &str {
        match self {
            Closure::Reached(p) => &p.reason,
            Closure::NotReached(b) => &b.reason,
        }
    }
}

/// A stress or strength estimated from picks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The value, Pa (stresses: absolute, compression-positive magnitudes).
    pub value: f64,
    /// How it was estimated.
    pub method: String,
}

/// What the interpretation found in one injection cycle and the shut-in after it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleSummary {
    /// Cycle number, 1-based.
    pub number: usize,
    /// Time of the first pumping sample, s.
    pub injection_start: f64,
    /// Time of the first sample after pumping (rate back below the threshold), s; `None`
    /// when the record ends while pumping.
    pub shut_in: Option<f64>,
    /// Effective shut-in `t_si` where the decline starts, s (see the module documentation);
    /// `None` without a usable decline.
    pub decline_start: Option<f64>,
    /// Volume injected in the cycle, m3 (trapezoidal integral of the rate over the pumping
    /// samples).
    pub injected_volume: f64,
    /// Lowest pressure between the previous decline's end and this injection, Pa.
    pub base_pressure: f64,
    /// Highest pressure of the cycle, up to the effective shut-in, Pa.
    pub peak: Pick,
    /// Fall of the pressure after the peak while still pumping, Pa (`>= 0`).
    pub drop_while_pumping: f64,
    /// End of the linear pressurisation trend (the LOP method applied to this cycle).
    pub departure: Option<Pick>,
    /// ISIP of this cycle's shut-in.
    pub isip: Option<Pick>,
    /// Closure of this cycle's shut-in by the square-root-of-time method; `None` when the
    /// decline has no early straight line to depart from.
    pub fcp_sqrt: Option<Closure>,
    /// Closure of this cycle's shut-in by the G-function method; `None` as `fcp_sqrt`.
    pub fcp_g: Option<Closure>,
    /// The data of the shut-in's diagnostic plots, from the fits behind `isip`, `fcp_sqrt`
    /// and `fcp_g`; `None` without a usable decline. Not serialised (one point per sample).
    #[serde(skip)]
    pub diagnostics: Option<ShutInDiagnostics>,
}

/// The interpretation of a test. A pick the record does not show is `None`, not an error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Picks {
    /// Every cycle, in order.
    pub cycles: Vec<CycleSummary>,
    /// The breakdown cycle, 1-based (see [`Picks::fbp`]).
    pub breakdown_cycle: Option<usize>,
    /// The cycle whose shut-in gives [`Picks::isip`] and the closures, 1-based.
    pub decline_cycle: Option<usize>,
    /// **Leak-off point**: where the pressure first departs from its linear pressurisation
    /// trend (Kunze & Steiger 1992; Zoback 2007, fig. 7.2; Raaen et al. 2006). Method: a
    /// least-squares line of pressure against time is fitted to the cycle's pressurisation
    /// between `pressurisation_band` fractions of its rise (base to peak); the LOP is the
    /// first sample after the band where the pressure falls below the line by more than
    /// `max(noise_factor * sigma, min_tolerance * rise)` (`sigma` the residual standard
    /// deviation of the fit), stays below for `sustain` samples and does not come back above
    /// the line before the peak (a dip the pressure recovers from is a transient). A rate
    /// change within the cycle (more than `rate_step` of the largest rate) steps the
    /// pressurisation (the pump pauses, friction changes), so the trend is fitted within
    /// the last stretch of constant rate before the peak, from its lowest pressure; without
    /// a rate change, from the cycle's base pressure. Searched in the first
    /// cycle and, when it shows no departure before its peak (a cycle shut in before leak-off,
    /// as the first cycle of the FORGE record), in the next ones up to the breakdown cycle.
    pub lop: Option<Pick>,
    /// **Formation breakdown pressure**: the peak pressure of the breakdown cycle, the first
    /// cycle whose pressure falls after its peak while still pumping by more than
    /// `breakdown_drop` of its rise (Hubbert & Willis 1957; Haimson & Fairhurst 1967; Zoback
    /// 2007, ch. 7). A record without such a fall has no breakdown: `None`.
    pub fbp: Option<Pick>,
    /// **Fracture propagation pressure**: the median pressure over the last `fpp_fraction`
    /// of the breakdown cycle's injection after its peak, the stable pumping pressure of a
    /// propagating fracture (Kunze & Steiger 1992; Raaen et al. 2006). Its time is the middle
    /// of that window.
    pub fpp: Option<Pick>,
    /// **Instantaneous shut-in pressure**: the early decline extrapolated back to the
    /// effective shut-in, with a least-squares line of pressure against `sqrt(t - t_si)` over
    /// `isip_skip` to `isip_skip + isip_window` seconds after `t_si` (at least 5 samples).
    /// The square-root-of-time extrapolation is the usual DFIT and XLOT practice (Nolte
    /// 1979; Raaen et al. 2006; Barree et al. 2009); skipping the first second leaves out
    /// water hammer. The ISIP is never above the pressure measured at `t_si` (the pressure
    /// only falls at shut-in, by the friction of the pumping): an extrapolation above it is
    /// the curvature of the early decline, and the pick is capped there (the method says so).
    /// From the longest decline at or after the breakdown cycle.
    pub isip: Option<Pick>,
    /// **Fracture closure pressure, square-root-of-time method**: the pressure is plotted
    /// against `sqrt(t - t_si)`, a straight line is fitted to its early part (between the
    /// `decline_band` fractions of the decline's fall, after `isip_skip`), and closure is the
    /// first sample after the band where the pressure rises above that line (the decline
    /// slows) by more than the noise tolerance, sustained for `sustain` samples: the
    /// departure of the curve from its early straight line (Nolte 2000, in Economides & Nolte,
    /// *Reservoir Stimulation*, ch. 9; Raaen et al. 2006). Equivalently, where the
    /// superposition derivative `sqrt(t) dP/dsqrt(t)` leaves the straight line through the
    /// origin; the departure is detected on the pressure rather than on the derivative, which
    /// differentiation makes noisy. From the same decline as the ISIP. A decline that stays
    /// on its line to the end of the shut-in is [`Closure::NotReached`], with the lowest
    /// pressure of the shut-in as an upper bound.
    pub fcp_sqrt: Option<Closure>,
    /// **Fracture closure pressure, G-function method** (Nolte 1979; Castillo 1987; Barree et
    /// al. 2009): `G(dtD)` from [`g_function`] with `dtD = (t - t_si) / t_p` and the
    /// `g_bound` of the options. Before closure, with Carter leak-off from a fracture of
    /// constant compliance, `p = ISIP - m G`, so the superposition derivative `G dP/dG = -m G`
    /// is a straight line through the origin; closure is where `G dP/dG` falls below that
    /// tangent line (the tangent method). The line's slope `m` is that of a least-squares
    /// line of `p` against `G` over the `decline_band`, and closure is the first sample after
    /// the band where `p` rises above that line by more than the noise tolerance for
    /// `sustain` samples: the same point as the departure of `G dP/dG` from `-m G`, found
    /// without differentiating the record. From the same decline as the ISIP; not reached
    /// as [`Picks::fcp_sqrt`].
    pub fcp_g: Option<Closure>,
    /// **Reopening pressure**: the LOP method applied to the first cycle after the breakdown
    /// cycle that shows a departure: where the pressurisation, as stiff as a closed fracture
    /// lets it be, departs from its linear trend as the fracture reopens (Bredehoeft et al.
    /// 1976, GSA Bull. 87, 250-258; Hickman & Zoback 1983; Zoback 2007, ch. 7). `None`
    /// without a cycle after breakdown.
    pub pr: Option<Pick>,
    /// Tensile strength estimate `T = FBP - Pr`, Pa (Bredehoeft et al. 1976).
    pub tensile_strength: Option<Estimate>,
    /// Minimum horizontal stress estimate, Pa: the G-function closure, else the
    /// square-root-of-time closure (each when reached), else the lower of the bounds of a
    /// closure not reached, else the ISIP (both upper bounds of closure).
    pub sigma_h: Option<Estimate>,
    /// Maximum horizontal stress estimate from the reopening pressure, Pa, from
    /// `Pr = 3 sigma_h - sigma_H - P0` (Bredehoeft et al. 1976; Zoback 2007, eq. 7.4):
    /// `sigma_H = 3 sigma_h - Pr - P0`. Needs [`Options::pore_pressure`].
    pub sigma_hmax: Option<Estimate>,
    /// The pore pressure used, Pa (from the options).
    pub pore_pressure: Option<f64>,
    /// What is odd in the record (see [`OddityKind`](crate::OddityKind)), in the order: no shut-in, per cycle
    /// (peak after shut-in, rise during shut-in), gaps in time.
    pub oddities: Vec<Oddity>,
}

/// The decline of a shut-in: sample range, its picks and their plots.
struct Decline {
    start: usize,
    end: usize,
    isip: Option<Pick>,
    fcp_sqrt: Option<Closure>,
    fcp_g: Option<Closure>,
    diagnostics: ShutInDiagnostics,
}

fn argmax(p: &[f64], range: std::ops::RangeInclusive<usize>) -> usize {
    range.fold(usize::MAX, |best, i| {
        if best == usize::MAX || p[i] > p[best] {
            i
        } else {
            best
        }
    })
}

fn argmin(p: &[f64], range: std::ops::RangeInclusive<usize>) -> usize {
    range.fold(usize::MAX, |best, i| {
        if best == usize::MAX || p[i] < p[best] {
            i
        } else {
            best
        }
    })
}

/// The departure tolerance of a fit over a range `range` of pressures, Pa.
fn tolerance(line: &Line, range: f64, o: &Options) -> f64 {
    (o.noise_factor * line.sigma).max(o.min_tolerance * range)
}

/// A line fitted to part of a curve and the departure searched after it.
struct Trend {
    /// The fit.
    line: Line,
    /// First and last sample fitted.
    fitted: (usize, usize),
    /// The noise unit of the grading, Pa, and whether the floor set it
    /// ([`confidence::noise_unit`]).
    noise: (f64, bool),
    /// The detection tolerance, Pa.
    tol: f64,
    /// The first sample of the departure, if any.
    departure: Option<usize>,
}

impl Trend {
    /// The fit of `line` over `fitted` and the departure found with `tol`; `range` is the
    /// pressure range searched (rise or fall), Pa, for the floor of the noise unit.
    fn new(
        line: Line,
        fitted: (usize, usize),
        range: f64,
        tol: f64,
        departure: Option<usize>,
        o: &Options,
    ) -> Trend {
        Trend {
            line,
            fitted,
            noise: confidence::noise_unit(line.sigma, o.min_tolerance * range),
            tol,
            departure,
        }
    }

    /// Grade the departure at `j` with deviations `dev(i)` (Pa, positive on the departure
    /// side) over `j..=last`, described after `what`.
    fn grade(
        &self,
        t: &[f64],
        j: usize,
        last: usize,
        dev: impl Fn(usize) -> f64,
        what: &str,
    ) -> (Confidence, String) {
        let e = Excursion::measure(
            (j..=last).map(|i| (t[i], dev(i))),
            self.noise.0,
            self.noise.1,
            self.tol,
        );
        (e.grade(), e.reason(what))
    }
}

/// The linear pressurisation trend between `base` and `peak` (sample indices) and where the
/// pressure falls below it.
fn pressurisation_trend(r: &Record, base: usize, peak: usize, o: &Options) -> Option<Trend> {
    let (t, p) = (&r.time, &r.pressure);
    let rise = p[peak] - p[base];
    if rise.is_nan() || rise <= 0.0 || peak <= base {
        return None;
    }
    let lo = p[base] + o.pressurisation_band[0] * rise;
    let hi = p[base] + o.pressurisation_band[1] * rise;
    let i_lo = (base..=peak).find(|&i| p[i] >= lo)?;
    let i_hi = (i_lo..=peak).find(|&i| p[i] >= hi)?;
    if i_hi < i_lo + 4 {
        return None;
    }
    let line = fit_line(&t[i_lo..=i_hi], &p[i_lo..=i_hi])?;
    if line.slope <= 0.0 {
        return None;
    }
    let tol = tolerance(&line, rise, o);
    let departure = first_departure(t, p, &line, i_hi + 1..peak + 1, tol, Side::Below, o.sustain);
    Some(Trend::new(line, (i_lo, i_hi), rise, tol, departure, o))
}

/// The grade of a peak at `peak` by the fall of the pressure after it over `peak + 1..=until`
/// against the noise unit `noise` (Pa, floored) with the tolerance `noise_factor` times it.
fn peak_grade(
    r: &Record,
    peak: usize,
    until: usize,
    noise: (f64, bool),
    o: &Options,
    what: &str,
) -> (Confidence, String) {
    let (t, p) = (&r.time, &r.pressure);
    if until <= peak {
        return (
            Confidence::Weak,
            format!("{what}: no sample follows the peak to show a fall"),
        );
    }
    let e = Excursion::measure(
        (peak + 1..=until).map(|i| (t[i], p[peak] - p[i])),
        noise.0,
        noise.1,
        o.noise_factor * noise.0,
    );
    (e.grade(), e.reason(what))
}

/// The samples of a decline, `start..=end`, with `x` of each for one closure method.
struct Axis<'a> {
    t: &'a [f64],
    p: &'a [f64],
    start: usize,
    end: usize,
    /// `x(t_i - t_si)` for `i` in `start..=end`.
    xs: Vec<f64>,
    /// How the shut-in ends, in words ("the record ends at 3249.9 s").
    ends: String,
}

impl Axis<'_> {
    fn x(&self, i: usize) -> f64 {
        self.xs[i - self.start]
    }
}

/// The early straight line of a decline against `a.xs` (between the `decline_band`
/// fractions of its fall `fall`, Pa, after `isip_skip`) and where the decline rises above
/// it; `None` without such a line.
fn decline_trend(a: &Axis, fall: f64, o: &Options) -> Option<Trend> {
    let (t, p, start, end) = (a.t, a.p, a.start, a.end);
    if fall.is_nan() || fall <= 0.0 {
        return None;
    }
    let t0 = t[start];
    let lo = p[start] - o.decline_band[0] * fall;
    let hi = p[start] - o.decline_band[1] * fall;
    let i_lo = (start + 1..=end).find(|&i| t[i] - t0 >= o.isip_skip && p[i] <= lo)?;
    let i_hi = (i_lo..=end).find(|&i| p[i] <= hi)?;
    if i_hi < i_lo + 4 {
        return None;
    }
    let k = |i: usize| i - start;
    let line = fit_line(&a.xs[k(i_lo)..=k(i_hi)], &p[i_lo..=i_hi])?;
    if line.slope >= 0.0 {
        return None;
    }
    let tol = tolerance(&line, fall, o);
    let departure = first_departure(
        &a.xs,
        &p[start..=end],
        &line,
        k(i_hi) + 1..k(end) + 1,
        tol,
        Side::Above,
        o.sustain,
    )
    .map(|j| j + start);
    Some(Trend::new(line, (i_lo, i_hi), fall, tol, departure, o))
}

/// The closure of a decline trend: the pick at its departure, else the bound.
fn closure_of(a: &Axis, trend: &Trend, method: String, against: &str, o: &Options) -> Closure {
    let (t, p, end) = (a.t, a.p, a.end);
    match trend.departure {
        Some(j) => {
            let (confidence, reason) = trend.grade(
                t,
                j,
                end,
                |i| p[i] - trend.line.at(a.x(i)),
                &format!("the decline leaves its early straight line against {against}"),
            );
            Closure::Reached(Pick {
                time: t[j],
                pressure: p[j],
                method,
                confidence,
                reason,
            })
        }
        None => {
            Closure::NotReached(ClosureBound {
                lowest_pressure: p[end],
                time: t[end],
                method,
                confidence: Confidence::NotReached,
                reason: format!(
                    "the decline stays on its early straight line against {against} (fitted over {:.1}-{:.1} s) down to its lowest pressure, {:.3} MPa at {:.1} s, before {}: no departure beyond {:.1} kPa for {} samples, so closure, if any, is below {:.3} MPa",
                    t[trend.fitted.0],
                    t[trend.fitted.1],
                    p[end] / 1e6,
                    t[end],
                    a.ends,
                    trend.tol / 1e3,
                    o.sustain,
                    p[end] / 1e6
                ),
            })
        }
    }
}

/// The plot line of a trend.
fn fitted_line(a: &Axis, trend: &Trend) -> FittedLine {
    FittedLine {
        slope: trend.line.slope,
        intercept: trend.line.intercept,
        x_range: [a.x(trend.fitted.0), a.x(trend.fitted.1)],
        sigma: trend.line.sigma,
    }
}

/// The departure point `[x, p]` of a trend.
fn departure_point(a: &Axis, trend: &Trend) -> Option<[f64; 2]> {
    trend.departure.map(|j| [a.x(j), a.p[j]])
}

/// The ISIP of a decline `start..=end` (fall `fall`, Pa) and the line it extrapolates.
fn isip_pick(
    r: &Record,
    start: usize,
    end: usize,
    fall: f64,
    number: usize,
    o: &Options,
) -> Option<(Pick, FittedLine)> {
    let (t, p) = (&r.time, &r.pressure);
    let t0 = t[start];
    let range = start + 1..=end;
    // Linear in sqrt(t - t_si) over [skip, skip + window], at least 5 samples.
    let mut idx: Vec<usize> = range
        .clone()
        .filter(|&i| {
            let dt = t[i] - t0;
            dt >= o.isip_skip && dt <= o.isip_skip + o.isip_window
        })
        .collect();
    let in_window = idx.len();
    if in_window < 5 {
        idx = range
            .filter(|&i| t[i] - t0 >= o.isip_skip)
            .take(5)
            .collect();
    }
    if idx.len() < 3 {
        return None;
    }
    let x: Vec<f64> = idx.iter().map(|&i| (t[i] - t0).sqrt()).collect();
    let y: Vec<f64> = idx.iter().map(|&i| p[i]).collect();
    let line = fit_line(&x, &y)?;
    let capped = line.intercept > p[start];
    let (sigma, floored) = confidence::noise_unit(line.sigma, o.min_tolerance * fall.max(0.0));
    let over = (line.intercept - p[start]) / sigma;
    let sd = if floored {
        format!(
            "sigma = {:.2} kPa, the floor min_tolerance x fall",
            sigma / 1e3
        )
    } else {
        format!("sigma = {:.2} kPa, the fit's residual s.d.", sigma / 1e3)
    };
    let (confidence, reason) = if in_window < 5 {
        (
            Confidence::Weak,
            format!(
                "only {in_window} samples in the window {}-{} s: the line is fitted to the first {} samples after {} s instead ({sd})",
                o.isip_skip,
                o.isip_skip + o.isip_window,
                idx.len(),
                o.isip_skip
            ),
        )
    } else {
        let grade = if over > o.noise_factor {
            Confidence::Weak
        } else {
            Confidence::Clear
        };
        (
            grade,
            format!(
                "the early line ({in_window} samples) extrapolates to {over:+.1} sigma from the pressure measured at t_si (clear: at most +{} sigma above it; above, the decline is curved and the pick capped; {sd})",
                o.noise_factor
            ),
        )
    };
    let pick = Pick {
        time: t0,
        pressure: line.intercept.min(p[start]),
        method: format!(
            "early decline extrapolated to shut-in, linear in sqrt(t - t_si) over {}-{} s{}, cycle {number}",
            o.isip_skip,
            o.isip_skip + o.isip_window,
            if capped { ", capped at the pressure at t_si" } else { "" }
        ),
        confidence,
        reason,
    };
    let plot = FittedLine {
        slope: line.slope,
        intercept: line.intercept,
        x_range: [x[0], x[x.len() - 1]],
        sigma: line.sigma,
    };
    Some((pick, plot))
}

/// The decline of `cycle`'s shut-in, `None` when it is too short to analyse.
fn decline(r: &Record, cycle: &Cycle, number: usize, o: &Options) -> Option<Decline> {
    let (t, p) = (&r.time, &r.pressure);
    let si = cycle.shut_in;
    if si >= cycle.end {
        return None;
    }
    let last = cycle.end - 1;
    let start = argmax(p, si..=si + (last - si) / 2);
    let end = argmin(p, start..=last);
    if end < start + crate::MIN_SAMPLES {
        return None;
    }
    let t0 = t[start];
    let fall = p[start] - p[end];
    let tp = t0 - t[cycle.start];
    let isip = isip_pick(r, start, end, fall, number, o);

    // Closure: departure from the early straight line against sqrt(t - t_si) and G.
    let ends = if cycle.end >= t.len() {
        format!("the record ends at {:.1} s", t[t.len() - 1])
    } else {
        format!("the next injection starts at {:.1} s", t[cycle.end])
    };
    let axis = |x: &dyn Fn(f64) -> f64| Axis {
        t,
        p,
        start,
        end,
        xs: (start..=end).map(|i| x((t[i] - t0).max(0.0))).collect(),
        ends: ends.clone(),
    };
    let sq = axis(&|dt: f64| dt.sqrt());
    let sq_trend = decline_trend(&sq, fall, o);
    let fcp_sqrt = sq_trend.as_ref().map(|tr| {
        closure_of(
            &sq,
            tr,
            format!(
                "departure from the early straight line of p vs sqrt(t - t_si), cycle {number}"
            ),
            "sqrt(t - t_si)",
            o,
        )
    });
    let sqrt_time = SqrtTimePlot {
        points: (start..=end).map(|i| [sq.x(i), p[i]]).collect(),
        isip_line: isip.as_ref().map(|(_, l)| *l),
        line: sq_trend.as_ref().map(|tr| fitted_line(&sq, tr)),
        departure: sq_trend.as_ref().and_then(|tr| departure_point(&sq, tr)),
    };

    let bound = o.g_bound;
    let alpha = match bound {
        GBound::AlphaHalf => "1/2",
        GBound::AlphaOne => "1",
    };
    let (fcp_g, g_function_plot) = if tp > 0.0 {
        let ga = axis(&|dt: f64| g_function(dt / tp, bound));
        let g_trend = decline_trend(&ga, fall, o);
        let fcp = g_trend.as_ref().map(|tr| {
            closure_of(
                &ga,
                tr,
                format!(
                    "G dP/dG leaves the straight line through the origin (tangent method, alpha = {alpha}), cycle {number}"
                ),
                "G",
                o,
            )
        });
        let dp_dg = diagnostics::derivative(&ga.xs, &p[start..=end]);
        let plot = GFunctionPlot {
            bound,
            points: (start..=end)
                .zip(&dp_dg)
                .map(|(i, &d)| GPoint {
                    g: ga.x(i),
                    p: p[i],
                    dp_dg: d,
                    g_dp_dg: ga.x(i) * d,
                })
                .collect(),
            line: g_trend.as_ref().map(|tr| fitted_line(&ga, tr)),
            tangent_slope: g_trend.as_ref().map(|tr| tr.line.slope),
            closure: g_trend.as_ref().and_then(|tr| departure_point(&ga, tr)),
        };
        (fcp, Some(plot))
    } else {
        (None, None)
    };
    Some(Decline {
        start,
        end,
        isip: isip.map(|(pick, _)| pick),
        fcp_sqrt,
        fcp_g,
        diagnostics: ShutInDiagnostics {
            cycle: number,
            shut_in: t0,
            pumping_time: tp,
            sqrt_time,
            g_function: g_function_plot,
        },
    })
}

/// Interpret a record: cycles, then the picks and estimates of [`Picks`] (each documented
/// there with its method). Errors: invalid options or record, no injection cycle; a pick
/// the record does not show is `None`.
pub fn interpret(record: &Record, options: &Options) -> Result<Picks, XlotError> {
    options.validate()?;
    record.validate()?;
    let o = options;
    let cycles = detect_cycles(record, o.rate_threshold, o.min_shut_in)?;
    let (summaries, windows) = summarise_cycles(record, &cycles, o);

    let breakdown = breakdown_cycle(&summaries, o);
    let fbp = breakdown.map(|b| {
        let w = &windows[b];
        let (confidence, reason) = peak_grade(
            record,
            w.peak,
            w.last_pumping,
            w.noise,
            o,
            "the pressure falls from the peak while pumping",
        );
        Pick {
            method: format!("peak pressure of the breakdown cycle (cycle {})", b + 1),
            confidence,
            reason,
            ..summaries[b].peak.clone()
        }
    });
    let fpp = breakdown.and_then(|b| propagation_pressure(record, &windows[b], b + 1, o));
    let (lop, pr) = leak_off_and_reopening(&summaries, breakdown);

    let decline_cycle = decline_cycle(record, &windows, breakdown);
    let dc = decline_cycle.map(|k| &summaries[k]);
    let isip = dc.and_then(|s| s.isip.clone());
    let fcp_sqrt = dc.and_then(|s| s.fcp_sqrt.clone());
    let fcp_g = dc.and_then(|s| s.fcp_g.clone());

    let tensile_strength = tensile_strength(&fbp, &pr);
    let sigma_h = sigma_h_estimate(&fcp_g, &fcp_sqrt, &isip);
    let sigma_hmax = sigma_hmax_estimate(&sigma_h, &pr, o.pore_pressure);
    let oddities = oddities::find(record, &cycles, &summaries, o);

    Ok(Picks {
        cycles: summaries,
        breakdown_cycle: breakdown.map(|b| b + 1),
        decline_cycle: decline_cycle.map(|k| k + 1),
        lop,
        fbp,
        fpp,
        isip,
        fcp_sqrt,
        fcp_g,
        pr,
        tensile_strength,
        sigma_h,
        sigma_hmax,
        pore_pressure: o.pore_pressure,
        oddities,
    })
}

/// The sample indices of a cycle that the picks across cycles need.
#[derive(Clone, Copy)]
struct CycleWindow {
    /// First and last sample of the cycle's decline, if it has one.
    decline: Option<(usize, usize)>,
    /// The cycle's peak.
    peak: usize,
    /// The last pumping sample.
    last_pumping: usize,
    /// Where the next cycle's search for its base pressure starts: the decline's end, else
    /// the cycle's last sample.
    end: usize,
    /// The noise unit of the cycle's pressure, Pa, and whether it is the floor: that of its
    /// pressurisation trend, else the floor `min_tolerance` times its rise.
    noise: (f64, bool),
    /// The cycle's rise from its base to its peak, Pa.
    rise: f64,
}

/// The summary of every cycle, and its sample window, in order.
fn summarise_cycles(
    record: &Record,
    cycles: &[Cycle],
    o: &Options,
) -> (Vec<CycleSummary>, Vec<CycleWindow>) {
    let q_max = record.rate.iter().copied().fold(0.0, f64::max);
    let mut summaries = Vec::with_capacity(cycles.len());
    let mut windows = Vec::with_capacity(cycles.len());
    let mut prev_end = 0usize;
    for (k, c) in cycles.iter().enumerate() {
        let (summary, window) = summarise_cycle(record, c, k + 1, prev_end, q_max, o);
        prev_end = window.end;
        summaries.push(summary);
        windows.push(window);
    }
    (summaries, windows)
}

/// One cycle (number `number`, 1-based): its decline and picks, its peak up to the
/// effective shut-in, its base pressure since `prev_end`, the pressurisation departure
/// within the last stretch of constant rate (`q_max` the record's largest rate, m3/s), the
/// drop while pumping and the injected volume.
fn summarise_cycle(
    record: &Record,
    c: &Cycle,
    number: usize,
    prev_end: usize,
    q_max: f64,
    o: &Options,
) -> (CycleSummary, CycleWindow) {
    let (t, p, q) = (&record.time, &record.pressure, &record.rate);
    let n = record.len();
    let d = decline(record, c, number, o);
    let last_pumping = c.shut_in.min(n) - 1;
    let peak_end = d
        .as_ref()
        .map_or(last_pumping, |d| d.start.max(last_pumping));
    let peak = argmax(p, c.start..=peak_end);
    let base = argmin(p, prev_end.min(c.start)..=c.start);
    // The last rate step before the peak starts the stretch whose trend is fitted.
    let step = (c.start + 1..=peak.min(last_pumping))
        .rev()
        .find(|&i| (q[i] - q[i - 1]).abs() > o.rate_step * q_max);
    let stretch_base = step.map_or(base, |i| argmin(p, i..=peak));
    let drop = if peak < last_pumping {
        p[peak] - p[argmin(p, peak..=last_pumping)]
    } else {
        0.0
    };
    let volume: f64 = (c.start..last_pumping)
        .map(|i| 0.5 * (q[i] + q[i + 1]) * (t[i + 1] - t[i]))
        .sum();
    let trend = pressurisation_trend(record, stretch_base, peak, o);
    let departure = trend.as_ref().and_then(|tr| {
        let i = tr.departure?;
        let (confidence, reason) = tr.grade(
            t,
            i,
            peak,
            |k| tr.line.at(t[k]) - p[k],
            "the pressure falls below its linear pressurisation trend",
        );
        Some(Pick {
            time: t[i],
            pressure: p[i],
            method: format!(
                "end of the linear pressurisation trend (line over {:.0}-{:.0} % of the rise), cycle {number}",
                100.0 * o.pressurisation_band[0],
                100.0 * o.pressurisation_band[1]
            ),
            confidence,
            reason,
        })
    });
    let rise = p[peak] - p[base];
    let noise = trend
        .as_ref()
        .map_or((o.min_tolerance * rise.max(0.0), true), |tr| tr.noise);
    let end = d.as_ref().map_or(c.end.min(n - 1), |d| d.end);
    // The fall after the peak is measured to the decline's end, else the cycle's last sample.
    let until = d.as_ref().map_or(c.end.min(n) - 1, |d| d.end);
    let (confidence, reason) = peak_grade(
        record,
        peak,
        until,
        noise,
        o,
        "the pressure falls from the peak",
    );
    let summary = CycleSummary {
        number,
        injection_start: t[c.start],
        shut_in: (c.shut_in < n).then(|| t[c.shut_in]),
        decline_start: d.as_ref().map(|d| t[d.start]),
        injected_volume: volume,
        base_pressure: p[base],
        peak: Pick {
            time: t[peak],
            pressure: p[peak],
            method: format!("highest pressure of cycle {number}"),
            confidence,
            reason,
        },
        drop_while_pumping: drop,
        departure,
        isip: d.as_ref().and_then(|d| d.isip.clone()),
        fcp_sqrt: d.as_ref().and_then(|d| d.fcp_sqrt.clone()),
        fcp_g: d.as_ref().and_then(|d| d.fcp_g.clone()),
        diagnostics: d.as_ref().map(|d| d.diagnostics.clone()),
    };
    let window = CycleWindow {
        decline: d.as_ref().map(|d| (d.start, d.end)),
        peak,
        last_pumping,
        end,
        noise,
        rise,
    };
    (summary, window)
}

/// The breakdown cycle (0-based): the first that falls after its peak while pumping by
/// more than `breakdown_drop` of its rise.
fn breakdown_cycle(summaries: &[CycleSummary], o: &Options) -> Option<usize> {
    summaries.iter().position(|s| {
        let rise = s.peak.pressure - s.base_pressure;
        rise > 0.0 && s.drop_while_pumping > o.breakdown_drop * rise
    })
}

/// FPP: the median pressure over the last `fpp_fraction` of the breakdown cycle's (number
/// `number`, window `w`) injection after its peak; `None` with fewer than 3 samples there.
fn propagation_pressure(
    record: &Record,
    w: &CycleWindow,
    number: usize,
    o: &Options,
) -> Option<Pick> {
    let (t, p) = (&record.time, &record.pressure);
    let (peak, last) = (w.peak, w.last_pumping);
    let from = t[peak] + (1.0 - o.fpp_fraction) * (t[last] - t[peak]);
    let idx: Vec<usize> = (peak..=last).filter(|&i| t[i] >= from).collect();
    if idx.len() < 3 {
        return None;
    }
    let mut v: Vec<f64> = idx.iter().map(|&i| p[i]).collect();
    let x: Vec<f64> = idx.iter().map(|&i| t[i]).collect();
    // The drift of a least-squares line across the window, against its noise.
    let (confidence, reason) = match fit_line(&x, &v) {
        Some(line) => {
            let (sigma, floored) =
                confidence::noise_unit(line.sigma, o.min_tolerance * w.rise.max(0.0));
            let drift = line.slope * (x[x.len() - 1] - x[0]);
            let grade = if drift.abs() <= o.noise_factor * sigma {
                Confidence::Clear
            } else {
                Confidence::Weak
            };
            (
                grade,
                format!(
                    "the pumping pressure drifts by {:+.1} kPa ({:+.1} sigma) across the window (clear: within {} sigma; sigma = {:.2} kPa, {})",
                    drift / 1e3,
                    drift / sigma,
                    o.noise_factor,
                    sigma / 1e3,
                    if floored {
                        "the floor min_tolerance x rise"
                    } else {
                        "the residual s.d. of a line over the window"
                    }
                ),
            )
        }
        None => (
            Confidence::Weak,
            "no line could be fitted over the window to measure its drift".to_string(),
        ),
    };
    Some(Pick {
        time: 0.5 * (from + t[last]),
        pressure: median(&mut v),
        method: format!(
            "median pumping pressure over the last {:.0} % of the injection after the peak, cycle {number}",
            100.0 * o.fpp_fraction,
        ),
        confidence,
        reason,
    })
}

/// LOP: the first departure up to the breakdown cycle (all cycles without one); Pr: the
/// first departure after it.
fn leak_off_and_reopening(
    summaries: &[CycleSummary],
    breakdown: Option<usize>,
) -> (Option<Pick>, Option<Pick>) {
    let upto = breakdown.map_or(summaries.len(), |b| b + 1);
    let lop = summaries[..upto].iter().find_map(|s| s.departure.clone());
    let pr = breakdown.and_then(|b| {
        summaries[b + 1..].iter().find_map(|s| {
            s.departure.clone().map(|d| Pick {
                method: format!("{} (reopening after breakdown)", d.method),
                ..d
            })
        })
    });
    (lop, pr)
}

/// The cycle (0-based) whose decline is analysed: the longest decline at or after the
/// breakdown cycle (from the first cycle without a breakdown).
fn decline_cycle(
    record: &Record,
    windows: &[CycleWindow],
    breakdown: Option<usize>,
) -> Option<usize> {
    let t = &record.time;
    let from = breakdown.unwrap_or(0);
    (from..windows.len())
        .filter_map(|k| windows[k].decline.map(|(s, e)| (k, t[e] - t[s])))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
}

/// `T = FBP - Pr`, Pa.
fn tensile_strength(fbp: &Option<Pick>, pr: &Option<Pick>) -> Option<Estimate> {
    match (fbp, pr) {
        (Some(f), Some(r)) => Some(Estimate {
            value: f.pressure - r.pressure,
            method: "FBP - Pr".into(),
        }),
        _ => None,
    }
}

/// sigma_h, Pa: the G-function closure, else the square-root-of-time closure (reached),
/// else the lowest bound of a closure not reached, else the ISIP.
fn sigma_h_estimate(
    fcp_g: &Option<Closure>,
    fcp_sqrt: &Option<Closure>,
    isip: &Option<Pick>,
) -> Option<Estimate> {
    let reached = |c: &Option<Closure>| c.as_ref().and_then(Closure::pressure);
    let bound = [fcp_g, fcp_sqrt]
        .into_iter()
        .filter_map(|c| c.as_ref().and_then(Closure::bound))
        .map(|b| b.lowest_pressure)
        .reduce(f64::min);
    [
        (reached(fcp_g), "G-function closure pressure"),
        (reached(fcp_sqrt), "square-root-of-time closure pressure"),
        (
            bound,
            "lowest pressure of the shut-in (closure not reached: an upper bound)",
        ),
        (
            isip.as_ref().map(|p| p.pressure),
            "ISIP (no closure found: an upper bound)",
        ),
    ]
    .into_iter()
    .find_map(|(value, what)| {
        value.map(|value| Estimate {
            value,
            method: what.into(),
        })
    })
}

/// `sigma_H = 3 sigma_h - Pr - P0`, Pa (`pore_pressure` P0, Pa, absolute).
fn sigma_hmax_estimate(
    sigma_h: &Option<Estimate>,
    pr: &Option<Pick>,
    pore_pressure: Option<f64>,
) -> Option<Estimate> {
    match (sigma_h, pr, pore_pressure) {
        (Some(h), Some(r), Some(p0)) => Some(Estimate {
            value: 3.0 * h.value - r.pressure - p0,
            method: format!("3 sigma_h - Pr - P0, with sigma_h the {}", h.method),
        }),
        _ => None,
    }
}
