//! The diagnostic plots of a leak-off test (LOT / XLOT), drawn from plain data.
//!
//! - [`record_plot`]: the record. Pressure (left axis) and injection rate (right axis)
//!   against time; the injection cycles shaded behind the curves and labelled `cycle 1`,
//!   `cycle 2`, ...; every pick marked with a circle and labelled with its name and value
//!   (`FBP 21.3 MPa`).
//! - [`sqrt_time_plot`]: a shut-in decline, pressure against `sqrt(t - t_si)` (points); the
//!   early straight line solid over its fitted range and dashed a little beyond it; closure,
//!   where the pressure departs from that line, marked and labelled, or the note
//!   `closure not reached (below X MPa)`.
//! - [`g_function_plot`]: the same decline against Nolte's G-function: `p` on the left axis,
//!   `dp/dG` and the superposition derivative `G dp/dG` on the right axis, the tangent of
//!   `G dp/dG` through the origin, and closure at `G_c` as a dashed vertical line with a
//!   labelled marker on the pressure, or the note.
//!
//! **Units.** Inputs are SI: time s, `sqrt(t - t_si)` s^0.5, `G` dimensionless, pressures
//! and pressure derivatives Pa, rates m3/s. Each input carries the [`DisplayUnit`]s the
//! plot shows them in (e.g. [`DisplayUnit::MPA`], [`DisplayUnit::PSI`],
//! [`DisplayUnit::L_PER_MIN`]): a value `v` is drawn as `v / factor`, and the unit's name is
//! in the axis labels and in every pick label.
//!
//! **Placement.** Legends and labels follow the rule of [`place_legend`](super::place_legend)
//! and [`place_labels`](super::place_labels), the same as for [`line_chart`](super::line_chart):
//! the legend goes in a corner that holds no data and no pick, or in a band opened above the
//! data; labels go beside their marker where they meet no other label, no pick and no legend,
//! and cover as few data as they can; notes are written in the legend box. All three plots
//! are [`WIDTH`] x [`HEIGHT`] px (1200 x 800).

use std::path::Path;

use super::{draw_panel, range, render, usable, Axes, Band, Marker, Panel, Series, SeriesStyle};
use super::{HEIGHT, WIDTH};
use crate::ReportError;

/// A unit a plot shows a quantity in: its name and its size in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit<'a> {
    /// The name written on the axes and in the labels, e.g. `"MPa"`.
    pub name: &'a str,
    /// One of this unit in SI units (Pa for a pressure, m3/s for a rate); finite, `> 0`.
    pub factor: f64,
}

impl DisplayUnit<'static> {
    /// Megapascal, 1e6 Pa.
    pub const MPA: Self = Self::new("MPa", 1e6);
    /// Kilopascal, 1e3 Pa.
    pub const KPA: Self = Self::new("kPa", 1e3);
    /// Bar, 1e5 Pa.
    pub const BAR: Self = Self::new("bar", 1e5);
    /// Pound-force per square inch, 6894.757 Pa.
    pub const PSI: Self = Self::new("psi", 6894.757);
    /// Cubic metre per second.
    pub const M3_PER_S: Self = Self::new("m3/s", 1.0);
    /// Litre per second, 1e-3 m3/s.
    pub const L_PER_S: Self = Self::new("L/s", 1e-3);
    /// Litre per minute, 1e-3 / 60 m3/s.
    pub const L_PER_MIN: Self = Self::new("L/min", 1e-3 / 60.0);
    /// Oil barrel (0.158987 m3) per minute.
    pub const BBL_PER_MIN: Self = Self::new("bbl/min", 0.158_987_294_928 / 60.0);
}

impl<'a> DisplayUnit<'a> {
    /// The unit `name` of `factor` SI units.
    pub const fn new(name: &'a str, factor: f64) -> Self {
        Self { name, factor }
    }

    /// The SI value `v` in this unit.
    pub fn show(&self, v: f64) -> f64 {
        v / self.factor
    }

    /// `v` (SI) in this unit to about 3 significant digits, with the unit's name:
    /// `21.3 MPa`, `3089 psi`, `0.523 MPa`.
    pub fn format(&self, v: f64) -> String {
        format!("{} {}", significant(self.show(v)), self.name)
    }
}

/// `v` to about 3 significant digits, at most 3 decimals: `21.3`, `3089`, `0.523`, `2.00`.
fn significant(v: f64) -> String {
    let decimals = if v == 0.0 || !v.is_finite() {
        1
    } else {
        (2 - v.abs().log10().floor() as i32).clamp(0, 3) as usize
    };
    format!("{v:.decimals$}")
}

/// A pick on the record: a named point of the pressure curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotPick<'a> {
    /// Its name, e.g. `"FBP"`; the label reads `"FBP 21.3 MPa"`.
    pub name: &'a str,
    /// Time, s.
    pub time: f64,
    /// Pressure, Pa.
    pub pressure: f64,
}

/// The input of [`record_plot`]: a pressure and rate record with its cycles and picks.
#[derive(Clone, Copy, Debug)]
pub struct RecordPlot<'a> {
    /// The caption above the plot.
    pub title: &'a str,
    /// Sample times, s.
    pub time: &'a [f64],
    /// Pressure at each sample time, Pa (as many as `time`).
    pub pressure: &'a [f64],
    /// Injection rate at each sample time, m3/s, positive into the well (as many as `time`),
    /// on the right axis; empty for none (no rate curve and no right axis).
    pub rate: &'a [f64],
    /// The injection cycles, `(start, end)` in s, shaded and labelled `cycle 1`, `cycle 2`,
    /// ... in this order.
    pub cycles: &'a [(f64, f64)],
    /// The picks to mark (LOP, FBP, ISIP, ...).
    pub picks: &'a [PlotPick<'a>],
    /// The unit of the pressure axis and labels.
    pub pressure_unit: DisplayUnit<'a>,
    /// The unit of the rate axis.
    pub rate_unit: DisplayUnit<'a>,
}

/// A straight line `p = intercept + slope x` fitted over `from <= x <= to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StraightLine {
    /// Pressure at `x = 0`, Pa.
    pub intercept: f64,
    /// Pa per unit of `x` (per s^0.5 for `x = sqrt(t - t_si)`).
    pub slope: f64,
    /// The first abscissa of the fit (units of `x`).
    pub from: f64,
    /// The last abscissa of the fit (units of `x`).
    pub to: f64,
}

/// Closure of the fracture on a decline plot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Closure {
    /// Closure picked at abscissa `at` (s^0.5 on the square-root plot, `G_c` on the
    /// G-function plot) and pressure `pressure`, Pa.
    Reached {
        /// The abscissa of closure.
        at: f64,
        /// The closure pressure, Pa.
        pressure: f64,
    },
    /// The decline ended before closure; closure is below `below`, Pa (e.g. the last
    /// pressure recorded).
    NotReached {
        /// The pressure closure is below, Pa.
        below: f64,
    },
}

/// The input of [`sqrt_time_plot`]: a shut-in decline against `sqrt(t - t_si)`.
#[derive(Clone, Copy, Debug)]
pub struct SqrtTimePlot<'a> {
    /// The caption above the plot.
    pub title: &'a str,
    /// `sqrt(t - t_si)` of each sample, s^0.5, `t_si` the (effective) shut-in time.
    pub sqrt_time: &'a [f64],
    /// Pressure of each sample, Pa (as many as `sqrt_time`).
    pub pressure: &'a [f64],
    /// The early straight line of `p` against `sqrt(t - t_si)`, if one was fitted
    /// (`slope` in Pa/s^0.5, `from`, `to` in s^0.5).
    pub line: Option<StraightLine>,
    /// Closure (the departure from the line), or the pressure it is below.
    pub closure: Closure,
    /// The unit of the pressure axis and labels.
    pub pressure_unit: DisplayUnit<'a>,
}

/// The input of [`g_function_plot`]: a shut-in decline against the G-function.
#[derive(Clone, Copy, Debug)]
pub struct GFunctionPlot<'a> {
    /// The caption above the plot.
    pub title: &'a str,
    /// `G(dt_D)` of each sample (dimensionless), `dt_D = (t - t_si) / t_p`.
    pub g: &'a [f64],
    /// Pressure of each sample, Pa (as many as `g`).
    pub pressure: &'a [f64],
    /// `dp/dG` of each sample, Pa, sign as given (the usual plot shows the decline's
    /// magnitude, `-dp/dG`); as many as `g`, or empty for none.
    pub dp_dg: &'a [f64],
    /// The superposition derivative `G dp/dG` of each sample, Pa, in the sign convention of
    /// `dp_dg`; as many as `g`, or empty for none.
    pub g_dp_dg: &'a [f64],
    /// The slope `m` of the tangent through the origin, `G dp/dG = m G`, Pa; `None` for no
    /// tangent.
    pub tangent_slope: Option<f64>,
    /// Closure (`at` = `G_c`), or the pressure it is below.
    pub closure: Closure,
    /// The unit of the pressure axes and labels (both axes are pressures).
    pub pressure_unit: DisplayUnit<'a>,
}

/// Draw the record into the PNG file `path` ([`WIDTH`] x [`HEIGHT`] px): pressure and rate
/// against time, the cycles shaded, the picks marked and labelled (see the module docs).
///
/// # Errors
/// [`ReportError::Invalid`] if `pressure` or a non-empty `rate` has not as many values as
/// `time`, or a unit's factor is not finite and positive; [`ReportError::Plot`] if drawing
/// fails; [`ReportError::Io`] if the file cannot be written.
pub fn record_plot(path: &Path, plot: &RecordPlot) -> Result<(), ReportError> {
    let n = plot.time.len();
    check_len(path, "pressure", plot.pressure.len(), "time", n)?;
    if !plot.rate.is_empty() {
        check_len(path, "rate", plot.rate.len(), "time", n)?;
    }
    let (pu, qu) = (plot.pressure_unit, plot.rate_unit);
    check_unit(path, pu)?;
    check_unit(path, qu)?;
    let pt = pairs(plot.time, plot.pressure, pu);
    let qt = pairs(plot.time, plot.rate, qu);
    let mut axes = Axes::new(plot.title, "time, s", &format!("pressure, {}", pu.name));
    let mut series = vec![Series::new("pressure", &pt, SeriesStyle::line(0))];
    if !plot.rate.is_empty() {
        axes = axes.with_y2(&format!("injection rate, {}", qu.name));
        series.push(Series::new("injection rate", &qt, SeriesStyle::line(1)).on_right());
    }
    let labels: Vec<String> = plot
        .picks
        .iter()
        .map(|k| format!("{} {}", k.name, pu.format(k.pressure)))
        .collect();
    let markers: Vec<Marker> = plot
        .picks
        .iter()
        .zip(&labels)
        .map(|(k, label)| Marker {
            label,
            x: k.time,
            y: pu.show(k.pressure),
        })
        .collect();
    let bands: Vec<Band> = plot
        .cycles
        .iter()
        .enumerate()
        .map(|(i, &(from, to))| Band {
            from,
            to,
            label: format!("cycle {}", i + 1),
        })
        .collect();
    let panel = Panel {
        bands: &bands,
        ..Panel::new(&axes, &series, &markers)
    };
    draw(path, &panel)
}

/// Draw a decline against `sqrt(t - t_si)` into the PNG file `path` ([`WIDTH`] x [`HEIGHT`]
/// px): the samples as points, the early straight line over its fitted range (solid) and a
/// fifth of that range beyond each end (dashed, within the data), closure marked and
/// labelled or the note `closure not reached (below X)`.
///
/// # Errors
/// As [`record_plot`] (`pressure` must have as many values as `sqrt_time`).
pub fn sqrt_time_plot(path: &Path, plot: &SqrtTimePlot) -> Result<(), ReportError> {
    check_len(
        path,
        "pressure",
        plot.pressure.len(),
        "sqrt_time",
        plot.sqrt_time.len(),
    )?;
    let pu = plot.pressure_unit;
    check_unit(path, pu)?;
    let points = pairs(plot.sqrt_time, plot.pressure, pu);
    let axes = Axes::new(
        plot.title,
        "sqrt(t - t_si), s^0.5",
        &format!("pressure, {}", pu.name),
    );
    let (mut fitted, mut before, mut after) = (Vec::new(), Vec::new(), Vec::new());
    if let Some(line) = plot.line.filter(|l| usable(l.from) && usable(l.to)) {
        let (lo, hi) = (line.from.min(line.to), line.from.max(line.to));
        let data = plot.sqrt_time.iter().copied().filter(|x| usable(*x));
        let (x_min, x_max) = data.fold((lo, hi), |(a, b), x| (a.min(x), b.max(x)));
        let ext = 0.2 * (hi - lo);
        let at = |x: f64| (x, pu.show(line.intercept + line.slope * x));
        fitted = vec![at(lo), at(hi)];
        before = vec![at((lo - ext).max(x_min).max(0.0).min(lo)), at(lo)];
        after = vec![at(hi), at((hi + ext).min(x_max))];
    }
    let series = [
        Series::new("pressure", &points, SeriesStyle::points(0)),
        Series::new("early straight line", &fitted, SeriesStyle::line(1)),
        Series::new("", &before, SeriesStyle::dashed(1)),
        Series::new("", &after, SeriesStyle::dashed(1)),
    ];
    let (label, markers, notes) = closure_marks(plot.closure, pu, |at| {
        format!("at {} s^0.5", significant(at))
    });
    let markers: Vec<Marker> = markers
        .iter()
        .map(|&(x, y)| Marker {
            label: &label,
            x,
            y,
        })
        .collect();
    let panel = Panel {
        notes: &notes,
        ..Panel::new(&axes, &series, &markers)
    };
    draw(path, &panel)
}

/// Draw a decline against the G-function into the PNG file `path` ([`WIDTH`] x [`HEIGHT`]
/// px): `p` on the left axis; `dp/dG`, `G dp/dG` and the tangent `m G` from `G = 0` to the
/// largest `G` on the right axis (same pressure unit); closure as a dashed vertical line at
/// `G_c` with a labelled marker at the closure pressure, or the note
/// `closure not reached (below X)`.
///
/// # Errors
/// As [`record_plot`] (`pressure`, and `dp_dg` and `g_dp_dg` unless empty, must have as
/// many values as `g`).
pub fn g_function_plot(path: &Path, plot: &GFunctionPlot) -> Result<(), ReportError> {
    let n = plot.g.len();
    check_len(path, "pressure", plot.pressure.len(), "g", n)?;
    for (name, v) in [("dp_dg", plot.dp_dg), ("g_dp_dg", plot.g_dp_dg)] {
        if !v.is_empty() {
            check_len(path, name, v.len(), "g", n)?;
        }
    }
    let pu = plot.pressure_unit;
    check_unit(path, pu)?;
    let p = pairs(plot.g, plot.pressure, pu);
    let d = pairs(plot.g, plot.dp_dg, pu);
    let gd = pairs(plot.g, plot.g_dp_dg, pu);
    let g_max = plot
        .g
        .iter()
        .copied()
        .filter(|g| usable(*g))
        .fold(f64::NAN, f64::max);
    let tangent: Vec<(f64, f64)> = match plot.tangent_slope {
        Some(m) if usable(m) && g_max > 0.0 => vec![(0.0, 0.0), (g_max, pu.show(m * g_max))],
        _ => Vec::new(),
    };
    let axes = Axes::new(plot.title, "G-function", &format!("pressure, {}", pu.name))
        .with_y2(&format!("dp/dG, G dp/dG, {}", pu.name));
    let series = [
        Series::new("pressure", &p, SeriesStyle::line(0)),
        Series::new("dp/dG", &d, SeriesStyle::line(1)).on_right(),
        Series::new("G dp/dG", &gd, SeriesStyle::line(2)).on_right(),
        Series::new(
            "tangent through the origin",
            &tangent,
            SeriesStyle::dashed(2),
        )
        .on_right(),
    ];
    let (label, markers, notes) =
        closure_marks(plot.closure, pu, |at| format!("G_c = {}", significant(at)));
    let vlines: Vec<f64> = markers.iter().map(|m| m.0).collect();
    let markers: Vec<Marker> = markers
        .iter()
        .map(|&(x, y)| Marker {
            label: &label,
            x,
            y,
        })
        .collect();
    let panel = Panel {
        vlines: &vlines,
        notes: &notes,
        ..Panel::new(&axes, &series, &markers)
    };
    draw(path, &panel)
}

/// A panel of `WIDTH` x `HEIGHT` px over the `x` range of its series and markers.
fn draw(path: &Path, panel: &Panel) -> Result<(), ReportError> {
    let x_range = range(super::x_values(panel.series, panel.markers));
    render(path, (WIDTH, HEIGHT), |root| {
        draw_panel(root, panel, x_range)
    })
}

/// The closure's label and marker (abscissa, pressure in `unit`), or the note saying it was
/// not reached; `at` formats the abscissa.
fn closure_marks(
    closure: Closure,
    unit: DisplayUnit,
    at: impl Fn(f64) -> String,
) -> (String, Vec<(f64, f64)>, Vec<String>) {
    match closure {
        Closure::Reached { at: x, pressure } => (
            format!("closure {}, {}", unit.format(pressure), at(x)),
            vec![(x, unit.show(pressure))],
            Vec::new(),
        ),
        Closure::NotReached { below } => (
            String::new(),
            Vec::new(),
            vec![format!(
                "closure not reached (below {})",
                unit.format(below)
            )],
        ),
    }
}

/// `(x[i], y[i] / unit)`; empty when `y` is.
fn pairs(x: &[f64], y: &[f64], unit: DisplayUnit) -> Vec<(f64, f64)> {
    x.iter().zip(y).map(|(&x, &y)| (x, unit.show(y))).collect()
}

fn check_len(
    path: &Path,
    name: &str,
    len: usize,
    of: &str,
    expected: usize,
) -> Result<(), ReportError> {
    if len == expected {
        return Ok(());
    }
    Err(ReportError::Invalid {
        path: path.display().to_string(),
        reason: format!("{name} has {len} values but {of} has {expected}"),
    })
}

fn check_unit(path: &Path, unit: DisplayUnit) -> Result<(), ReportError> {
    if unit.factor.is_finite() && unit.factor > 0.0 {
        return Ok(());
    }
    Err(ReportError::Invalid {
        path: path.display().to_string(),
        reason: format!(
            "unit '{}' has factor {}, not a positive number",
            unit.name, unit.factor
        ),
    })
}
