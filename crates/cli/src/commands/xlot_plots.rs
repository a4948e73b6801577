//! The diagnostic plots and the picks table of a leak-off test record, the same for a
//! measured record (`blockfrac xlot --out`) and a run's computed one (`blockfrac run`):
//! - `record.png`: pressure and rate against time, the injection cycles shaded, every
//!   pick marked and labelled;
//! - for each shut-in `k` with a decline, `sqrt_time_cycle<k>.png` (p against
//!   `sqrt(t - t_si)`, the early straight line, the closure or "not reached") and
//!   `g_function_cycle<k>.png` (p, `|dp/dG|` and `|G dp/dG|` against G, the tangent
//!   through the origin, the closure or "not reached");
//! - the picks table of `report.md`: every pick with its confidence and the reason, in
//!   MPa and, for a record in other units, in the record's.
//!
//! The derivatives are plotted as magnitudes (they are negative while the pressure
//! falls), as the usual G-function plot shows them.

use std::fmt::Write as _;
use std::path::Path;

use blockfrac_report::{
    g_function_plot, record_plot, sqrt_time_plot, Closure as PlotClosure, DisplayUnit,
    GFunctionPlot, PlotPick, RecordPlot, SqrtTimePlot, StraightLine,
};
use blockfrac_xlot::{Closure, FittedLine, Pick, Picks, Record, ShutInDiagnostics};

use super::CliError;

/// The straight line of a plot from a fitted one.
fn straight(l: &FittedLine) -> StraightLine {
    StraightLine {
        intercept: l.intercept,
        slope: l.slope,
        from: l.x_range[0],
        to: l.x_range[1],
    }
}

/// The picks a record plot marks: every one found (closures only when reached).
fn plot_picks(picks: &Picks) -> Vec<PlotPick<'static>> {
    let closure = |c: &Option<Closure>| c.as_ref().and_then(Closure::pick).cloned();
    let (fcp_sqrt, fcp_g) = (closure(&picks.fcp_sqrt), closure(&picks.fcp_g));
    [
        ("LOP", &picks.lop),
        ("FBP", &picks.fbp),
        ("FPP", &picks.fpp),
        ("ISIP", &picks.isip),
        ("FCP sqrt(t)", &fcp_sqrt),
        ("FCP G", &fcp_g),
        ("Pr", &picks.pr),
    ]
    .into_iter()
    .filter_map(|(name, p)| {
        p.as_ref().map(|p| PlotPick {
            name,
            time: p.time,
            pressure: p.pressure,
        })
    })
    .collect()
}

/// Write `record.png` and each shut-in's square-root-of-time and G-function plots into
/// `dir`; pressures shown in `pressure_unit`, rates in `rate_unit`. Returns the files
/// written, in order.
pub fn write(
    dir: &Path,
    title: &str,
    record: &Record,
    picks: &Picks,
    pressure_unit: DisplayUnit,
    rate_unit: DisplayUnit,
) -> Result<Vec<String>, CliError> {
    let fail = |e: blockfrac_report::ReportError| CliError::Failed(e.to_string());
    let end = record.time.last().copied().unwrap_or(0.0);
    let cycles: Vec<(f64, f64)> = picks
        .cycles
        .iter()
        .map(|c| (c.injection_start, c.shut_in.unwrap_or(end)))
        .collect();
    let marks = plot_picks(picks);
    record_plot(
        &dir.join("record.png"),
        &RecordPlot {
            title,
            time: &record.time,
            pressure: &record.pressure,
            rate: &record.rate,
            cycles: &cycles,
            picks: &marks,
            pressure_unit,
            rate_unit,
        },
    )
    .map_err(fail)?;
    let mut files = vec!["record.png".to_string()];
    for c in &picks.cycles {
        let Some(d) = &c.diagnostics else { continue };
        let sqrt_name = format!("sqrt_time_cycle{}.png", c.number);
        shut_in_sqrt(
            &dir.join(&sqrt_name),
            title,
            d,
            c.fcp_sqrt.as_ref(),
            pressure_unit,
        )
        .map_err(fail)?;
        files.push(sqrt_name);
        if let Some(g) = &d.g_function {
            let g_name = format!("g_function_cycle{}.png", c.number);
            let title = format!("{title}: G-function, shut-in of cycle {}", c.number);
            shut_in_g(
                &dir.join(&g_name),
                &title,
                g,
                c.fcp_g.as_ref(),
                pressure_unit,
            )
            .map_err(fail)?;
            files.push(g_name);
        }
    }
    Ok(files)
}

/// The square-root-of-time plot of one shut-in.
fn shut_in_sqrt(
    path: &Path,
    title: &str,
    d: &ShutInDiagnostics,
    fcp: Option<&Closure>,
    unit: DisplayUnit,
) -> Result<(), blockfrac_report::ReportError> {
    let x: Vec<f64> = d.sqrt_time.points.iter().map(|q| q[0]).collect();
    let p: Vec<f64> = d.sqrt_time.points.iter().map(|q| q[1]).collect();
    let closure = plot_closure(d.sqrt_time.departure, fcp, &p);
    sqrt_time_plot(
        path,
        &SqrtTimePlot {
            title: &format!("{title}: square root of time, shut-in of cycle {}", d.cycle),
            sqrt_time: &x,
            pressure: &p,
            line: d.sqrt_time.line.as_ref().map(straight),
            closure,
            pressure_unit: unit,
        },
    )
}

/// The G-function plot of one shut-in (derivatives and tangent as magnitudes).
fn shut_in_g(
    path: &Path,
    title: &str,
    g: &blockfrac_xlot::GFunctionPlot,
    fcp: Option<&Closure>,
    unit: DisplayUnit,
) -> Result<(), blockfrac_report::ReportError> {
    let x: Vec<f64> = g.points.iter().map(|q| q.g).collect();
    let p: Vec<f64> = g.points.iter().map(|q| q.p).collect();
    let dp: Vec<f64> = g.points.iter().map(|q| -q.dp_dg).collect();
    let gdp: Vec<f64> = g.points.iter().map(|q| -q.g_dp_dg).collect();
    g_function_plot(
        path,
        &GFunctionPlot {
            title,
            g: &x,
            pressure: &p,
            dp_dg: &dp,
            g_dp_dg: &gdp,
            tangent_slope: g.tangent_slope.map(|m| -m),
            closure: plot_closure(g.closure, fcp, &p),
            pressure_unit: unit,
        },
    )
}

/// The closure a plot marks: the picked point `[x, p]` when reached, else "not
/// reached" below the interpretation's bound (or the lowest pressure plotted, `p`).
fn plot_closure(point: Option<[f64; 2]>, fcp: Option<&Closure>, p: &[f64]) -> PlotClosure {
    match (point, fcp) {
        (Some([at, pressure]), _) => PlotClosure::Reached { at, pressure },
        (None, Some(Closure::NotReached(b))) => PlotClosure::NotReached {
            below: b.lowest_pressure,
        },
        (None, _) => PlotClosure::NotReached {
            below: p.iter().copied().fold(f64::INFINITY, f64::min),
        },
    }
}

/// The picks table of `report.md` (markdown): each pick in MPa and, when `unit` is not
/// MPa, in the record's unit, with its time, confidence, method and reason; the stress
/// estimates; the oddities of the record.
pub fn picks_table(r: &mut String, picks: &Picks, unit: DisplayUnit) {
    let other = unit.name != "MPa";
    let extra = if other {
        format!(" {} |", unit.name)
    } else {
        String::new()
    };
    let _ = writeln!(
        r,
        "| pick | MPa |{extra} t, s | confidence | method | reason |\n| --- | --- |{} --- | --- | --- | --- |",
        if other { " --- |" } else { "" }
    );
    let in_unit = |v: f64| {
        if other {
            format!(" {:.1} |", unit.show(v))
        } else {
            String::new()
        }
    };
    let blank = if other { " - |" } else { "" };
    let pick_row = |r: &mut String, name: &str, p: Option<&Pick>| match p {
        Some(p) => {
            let _ = writeln!(
                r,
                "| {name} | {:.3} |{} {:.2} | {} | {} | {} |",
                p.pressure / 1e6,
                in_unit(p.pressure),
                p.time,
                p.confidence,
                p.method,
                p.reason
            );
        }
        None => {
            let _ = writeln!(r, "| {name} | - |{blank} - | - | not found | |");
        }
    };
    pick_row(r, "LOP", picks.lop.as_ref());
    pick_row(r, "FBP", picks.fbp.as_ref());
    pick_row(r, "FPP", picks.fpp.as_ref());
    pick_row(r, "ISIP", picks.isip.as_ref());
    for (name, c) in [
        ("FCP (sqrt t)", picks.fcp_sqrt.as_ref()),
        ("FCP (G)", picks.fcp_g.as_ref()),
    ] {
        match c {
            Some(Closure::NotReached(b)) => {
                let _ = writeln!(
                    r,
                    "| {name} | below {:.3} |{} {:.2} | not reached | {} | {} |",
                    b.lowest_pressure / 1e6,
                    in_unit(b.lowest_pressure),
                    b.time,
                    b.method,
                    b.reason
                );
            }
            _ => pick_row(r, name, c.and_then(Closure::pick)),
        }
    }
    pick_row(r, "Pr", picks.pr.as_ref());
    for (name, e) in [
        ("T = FBP - Pr", picks.tensile_strength.as_ref()),
        ("sigma_h", picks.sigma_h.as_ref()),
        ("sigma_H = 3 sigma_h - Pr - P0", picks.sigma_hmax.as_ref()),
    ] {
        match e {
            Some(e) => {
                let _ = writeln!(
                    r,
                    "| {name} | {:.3} |{} | | {} | |",
                    e.value / 1e6,
                    in_unit(e.value),
                    e.method
                );
            }
            None => {
                let _ = writeln!(r, "| {name} | - |{blank} | | not available | |");
            }
        }
    }
    if !picks.oddities.is_empty() {
        let _ = writeln!(r, "\nOddities of the record:\n");
        for o in &picks.oddities {
            let _ = writeln!(r, "- {} ({:.1}-{:.1} s)", o.message, o.from, o.to);
        }
    }
}

/// The plots' lines of `report.md`: each file as an image.
pub fn plots_section(r: &mut String, files: &[String]) {
    for f in files {
        let _ = writeln!(r, "\n![{f}]({f})");
    }
}
