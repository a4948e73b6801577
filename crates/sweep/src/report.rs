//! `report.md` and the plots of a sweep (`plots/`).
//!
//! - `plots/<parameter>.png`, one per swept parameter: the pressures (breakdown, ISIP,
//!   FCP, Pr, FPP where picked) against it with the case's own Hubbert-Willis
//!   (impermeable) and `(3 sh - sH + T)/2` (permeable) breakdown pressures, then the
//!   fracture's area and the angle of its mean normal to sigma_h. In a one-at-a-time
//!   design the points of a parameter are the base case and the cases that move it
//!   alone, joined; in the other designs every case, as points.
//! - `plots/tornado.png` (one-at-a-time): the breakdown pressure's change from the base
//!   when each parameter goes to its lowest and to its highest value.
//!
//! The breakdown pressure is the XLOT pick FBP where the interpretation found one, else
//! the peak well pressure (marked in the tables).

use std::fmt::Write as _;
use std::path::Path;

use blockfrac_report::{stacked_charts, tornado_chart, Axes, Series, SeriesStyle, TornadoBar};

use crate::definition::{Design, Parameter, Sweep};
use crate::error::SweepError;
use crate::generate::{display_unit, significant, GeneratedCase};
use crate::results::{col, CaseResult, OUTPUTS};

/// The breakdown pressure of a case, Pa, and whether it is the FBP pick (else the peak
/// well pressure).
pub fn breakdown(r: &CaseResult) -> Option<(f64, bool)> {
    r.outputs[col::FBP]
        .map(|p| (p, true))
        .or(r.outputs[col::PEAK].map(|p| (p, false)))
}

/// File-name form of a key: `stress.sigma_H` -> `stress_sigma_H`.
fn file_name(key: &str) -> String {
    key.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn io(path: &Path) -> impl Fn(String) -> SweepError + '_ {
    move |reason| SweepError::Io {
        path: path.display().to_string(),
        reason,
    }
}

fn mpa(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{:.3}", v / 1e6))
}

/// A case and its result.
type Pair<'c> = (&'c GeneratedCase, &'c CaseResult);

/// The cases a parameter's plot and trend use, sorted by its value: in a one-at-a-time
/// design the base case and the cases that set it, otherwise every case.
fn along<'c>(
    sweep: &Sweep,
    i: usize,
    cases: &'c [GeneratedCase],
    results: &'c [CaseResult],
) -> Vec<Pair<'c>> {
    let mut v: Vec<Pair> = cases
        .iter()
        .filter(|c| sweep.design != Design::OneAtATime || c.set[i] || c.set.iter().all(|s| !s))
        .filter_map(|c| results.iter().find(|r| r.index == c.index).map(|r| (c, r)))
        .collect();
    v.sort_by(|a, b| a.0.inputs[i].total_cmp(&b.0.inputs[i]));
    v
}

/// The completed cases at the lowest and the highest value of parameter `i` (see
/// [`along`]).
fn ends<'c>(
    sweep: &Sweep,
    i: usize,
    cases: &'c [GeneratedCase],
    results: &'c [CaseResult],
) -> Option<(Pair<'c>, Pair<'c>)> {
    let pts: Vec<_> = along(sweep, i, cases, results)
        .into_iter()
        .filter(|(_, r)| r.complete())
        .collect();
    Some((*pts.first()?, *pts.last()?))
}

/// Write `report.md` and `plots/` into `dir`.
pub fn write(
    dir: &Path,
    sweep: &Sweep,
    cases: &[GeneratedCase],
    results: &[CaseResult],
) -> Result<(), SweepError> {
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| io(&plots)(e.to_string()))?;
    let mut r = String::new();
    let done = results.iter().filter(|r| r.complete()).count();
    let _ = writeln!(r, "# Sweep: {}\n", sweep.title);
    let _ = writeln!(
        r,
        "- base case: `{}`\n- design: {}{}\n- cases: {} ({} complete, {} failed)",
        sweep.base_file.as_deref().unwrap_or("inline [base_case]"),
        sweep.design.name(),
        match sweep.design {
            Design::LatinHypercube { samples, seed } =>
                format!(" ({samples} samples, seed {seed})"),
            _ => String::new(),
        },
        cases.len(),
        done,
        cases.len() - done
    );
    if !sweep.set.is_empty() {
        let edits: Vec<String> = sweep
            .set
            .iter()
            .map(|(k, v)| format!("`{k} = {v}`"))
            .collect();
        let _ = writeln!(r, "- fixed edits of the base case: {}", edits.join(", "));
    }
    let _ = writeln!(
        r,
        "\n## Parameters\n\n| parameter | values | base | follows in proportion |\n| --- | --- | --- | --- |"
    );
    for p in &sweep.parameters {
        let (f, unit) = display_unit(p.dim);
        let vals: Vec<String> = p
            .levels()
            .iter()
            .map(|v| significant(v.si / f, 5))
            .collect();
        let values = match (&p.values, &sweep.design) {
            (crate::spec::Values::Range { from, to, .. }, Design::LatinHypercube { .. })
                if matches!(p.values, crate::spec::Values::Range { count: None, .. }) =>
            {
                format!(
                    "sampled in {} - {}",
                    significant(from / f, 5),
                    significant(to / f, 5)
                )
            }
            _ => vals.join(", "),
        };
        let followers: Vec<String> = p
            .followers
            .iter()
            .map(|x| {
                if x.power == 1.0 {
                    format!("`{}`", x.key)
                } else {
                    format!("`{}` (power {})", x.key, x.power)
                }
            })
            .collect();
        let _ = writeln!(
            r,
            "| `{}` [{unit}] | {values} | {} | {} |",
            p.key,
            p.base.map_or("-".into(), |b| significant(b / f, 5)),
            if followers.is_empty() {
                "-".into()
            } else {
                followers.join(", ")
            }
        );
    }
    results_table(&mut r, sweep, cases, results);
    trends(&mut r, sweep, cases, results);
    if sweep.design == Design::OneAtATime {
        if let Some(t) = tornado(&plots, sweep, cases, results)? {
            let _ = writeln!(r, "{t}");
        }
    }
    let _ = writeln!(r, "\n## Plots\n");
    for (i, p) in sweep.parameters.iter().enumerate() {
        let name = format!("{}.png", file_name(&p.key.to_string()));
        parameter_plot(&plots.join(&name), sweep, i, p, cases, results)?;
        let _ = writeln!(r, "![{}](plots/{name})\n", p.key);
    }
    let _ = writeln!(
        r,
        "Each case's run folder is `cases/<case>/` (its own report.md, pressure.png, summary.json); \
         the wall-clock times are in timing.csv."
    );
    let path = dir.join("report.md");
    write_file(&path, &r)
}

fn write_file(path: &Path, text: &str) -> Result<(), SweepError> {
    blockfrac_report::write_atomically(path, |w| {
        w.write_all(text.as_bytes())
            .map_err(|source| blockfrac_report::ReportError::Io {
                path: path.display().to_string(),
                source,
            })
    })
    .map_err(|e| io(path)(e.to_string()))
}

fn results_table(r: &mut String, sweep: &Sweep, cases: &[GeneratedCase], results: &[CaseResult]) {
    let _ = writeln!(r, "\n## Results\n");
    let _ = writeln!(
        r,
        "Pressures in MPa. Breakdown: the FBP pick, or the peak well pressure where no FBP \
         was picked (marked *). Initiation: the well pressure at the first joint failed in \
         tension. HW: Hubbert-Willis 3 sh - sH - P0 + T (impermeable wall); \
         HF0: (3 sh - sH + T)/2 (fluid in the wall, eta = 0). Fracture at the end of the run.\n"
    );
    let mut head = String::from("| case |");
    let mut rule = String::from("| --- |");
    for p in &sweep.parameters {
        let (_, unit) = display_unit(p.dim);
        let _ = write!(head, " `{}` [{unit}] |", p.key);
        rule.push_str(" --- |");
    }
    head.push_str(" status | breakdown | initiation | HW | HF0 | ISIP | FCP (G) | Pr | joints | area, m2 | angle to sigma_h, deg |");
    rule.push_str(" --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let _ = writeln!(r, "{head}\n{rule}");
    for c in cases {
        let Some(res) = results.iter().find(|x| x.index == c.index) else {
            continue;
        };
        let mut line = format!("| {} |", c.name);
        for (p, x) in sweep.parameters.iter().zip(&c.inputs) {
            let (f, _) = display_unit(p.dim);
            let _ = write!(line, " {} |", significant(x / f, 5));
        }
        let bd = breakdown(res).map_or("-".into(), |(p, fbp)| {
            format!("{:.3}{}", p / 1e6, if fbp { "" } else { "*" })
        });
        let o = &res.outputs;
        let _ = writeln!(
            r,
            "{line} {} | {bd} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            res.status,
            mpa(o[col::INITIATION]),
            mpa(o[col::HW]),
            mpa(o[col::HF]),
            mpa(o[col::ISIP]),
            mpa(o[col::FCP_G]),
            mpa(o[col::PR]),
            o[col::JOINTS].map_or("-".into(), |v| format!("{v}")),
            o[col::AREA].map_or("-".into(), |v| format!("{v:.4}")),
            o[col::ANGLE].map_or("-".into(), |v| format!("{v:.1}")),
        );
    }
}

/// Which way the breakdown goes with each parameter, computed against the analytical
/// limits' way.
fn trends(r: &mut String, sweep: &Sweep, cases: &[GeneratedCase], results: &[CaseResult]) {
    let _ = writeln!(
        r,
        "\n## Breakdown pressure against each parameter\n\n\
         From the lowest to the highest value of the parameter (in a one-at-a-time design, \
         the others at the base; otherwise across all cases, a crude measure).\n\n\
         | parameter | values | breakdown, MPa | change | Hubbert-Willis change | permeable-limit change |\n\
         | --- | --- | --- | --- | --- | --- |"
    );
    for (i, p) in sweep.parameters.iter().enumerate() {
        let Some((lo, hi)) = ends(sweep, i, cases, results) else {
            continue;
        };
        let (f, unit) = display_unit(p.dim);
        let b = |x: &CaseResult| breakdown(x).map(|v| v.0);
        let d = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => format!("{:+.3} MPa", (b - a) / 1e6),
            _ => "-".into(),
        };
        let _ = writeln!(
            r,
            "| `{}` | {} -> {} {unit} | {} -> {} | {} | {} | {} |",
            p.key,
            significant(lo.0.inputs[i] / f, 5),
            significant(hi.0.inputs[i] / f, 5),
            mpa(b(lo.1)),
            mpa(b(hi.1)),
            d(b(lo.1), b(hi.1)),
            d(lo.1.outputs[col::HW], hi.1.outputs[col::HW]),
            d(lo.1.outputs[col::HF], hi.1.outputs[col::HF]),
        );
    }
}

/// The tornado chart of the breakdown pressure; returns the report's section.
fn tornado(
    plots: &Path,
    sweep: &Sweep,
    cases: &[GeneratedCase],
    results: &[CaseResult],
) -> Result<Option<String>, SweepError> {
    let base = cases
        .iter()
        .find(|c| c.set.iter().all(|s| !s))
        .and_then(|c| results.iter().find(|r| r.index == c.index))
        .filter(|r| r.complete())
        .and_then(breakdown);
    let Some((b0, _)) = base else {
        return Ok(None);
    };
    let mut bars: Vec<(String, f64, f64)> = Vec::new();
    for (i, p) in sweep.parameters.iter().enumerate() {
        let Some((lo, hi)) = ends(sweep, i, cases, results) else {
            continue;
        };
        let (f, unit) = display_unit(p.dim);
        let change = |x: &CaseResult| breakdown(x).map_or(f64::NAN, |v| (v.0 - b0) / 1e6);
        bars.push((
            format!(
                "{} ({} - {} {unit})",
                p.key,
                significant(lo.0.inputs[i] / f, 4),
                significant(hi.0.inputs[i] / f, 4)
            ),
            change(lo.1),
            change(hi.1),
        ));
    }
    let swing = |b: &(String, f64, f64)| {
        let s = (b.2 - b.1).abs();
        if s.is_finite() {
            s
        } else {
            0.0
        }
    };
    bars.sort_by(|a, b| swing(b).total_cmp(&swing(a)));
    if bars.is_empty() {
        return Ok(None);
    }
    let drawn: Vec<TornadoBar> = bars
        .iter()
        .map(|(l, lo, hi)| TornadoBar {
            label: l,
            low: *lo,
            high: *hi,
        })
        .collect();
    let path = plots.join("tornado.png");
    tornado_chart(
        &path,
        &format!(
            "{}: breakdown pressure, base {:.3} MPa",
            sweep.title,
            b0 / 1e6
        ),
        "change of the breakdown pressure from the base case, MPa",
        &drawn,
    )
    .map_err(|e| io(&path)(e.to_string()))?;
    let mut s = format!(
        "\n## Tornado\n\nThe breakdown pressure's change from the base case ({:.3} MPa) with each \
         parameter at its lowest and highest value, largest swing first.\n\n\
         | parameter | at lowest, MPa | at highest, MPa |\n| --- | --- | --- |\n",
        b0 / 1e6
    );
    for (l, lo, hi) in &bars {
        let _ = writeln!(s, "| {l} | {lo:+.3} | {hi:+.3} |");
    }
    s.push_str("\n![tornado](plots/tornado.png)\n");
    Ok(Some(s))
}

/// Every output against one parameter, with the analytical breakdown pressures.
fn parameter_plot(
    path: &Path,
    sweep: &Sweep,
    i: usize,
    p: &Parameter,
    cases: &[GeneratedCase],
    results: &[CaseResult],
) -> Result<(), SweepError> {
    let (f, unit) = display_unit(p.dim);
    let pts = along(sweep, i, cases, results);
    let joined = sweep.design == Design::OneAtATime;
    let xy = |g: &dyn Fn(&CaseResult) -> Option<f64>, scale: f64| -> Vec<(f64, f64)> {
        pts.iter()
            .filter(|(_, r)| r.complete())
            .map(|(c, r)| (c.inputs[i] / f, g(r).map_or(f64::NAN, |v| v / scale)))
            .collect()
    };
    let out = |k: usize| move |r: &CaseResult| r.outputs[k];
    let style = |c: usize| {
        if joined {
            SeriesStyle::line(c)
        } else {
            SeriesStyle::points(c)
        }
    };
    let bd = xy(&|r| breakdown(r).map(|v| v.0), 1e6);
    let hw = xy(&out(col::HW), 1e6);
    let hf = xy(&out(col::HF), 1e6);
    let picks: Vec<(usize, Vec<(f64, f64)>)> =
        [col::INITIATION, col::ISIP, col::FCP_G, col::PR, col::FPP]
            .into_iter()
            .map(|k| (k, xy(&out(k), 1e6)))
            .filter(|(_, v)| v.iter().any(|p| p.1.is_finite()))
            .collect();
    let mut pressures = vec![
        Series::new("breakdown (FBP, else peak)", &bd, style(0)),
        Series::new(
            "Hubbert-Willis 3 sh - sH - P0 + T",
            &hw,
            if joined {
                SeriesStyle::dashed(1)
            } else {
                SeriesStyle::points(1)
            },
        ),
        Series::new(
            "(3 sh - sH + T)/2, permeable",
            &hf,
            if joined {
                SeriesStyle::dashed(2)
            } else {
                SeriesStyle::points(2)
            },
        ),
    ];
    if joined {
        pressures.push(Series::new("", &bd, SeriesStyle::points(0)));
    }
    for (n, (k, v)) in picks.iter().enumerate() {
        pressures.push(Series::new(
            OUTPUTS[*k].label,
            v,
            SeriesStyle::points(3 + n),
        ));
    }
    let area = xy(&out(col::AREA), 1.0);
    let angle = xy(&out(col::ANGLE), 1.0);
    let x_label = if unit.is_empty() {
        p.key.to_string()
    } else {
        format!("{}, {unit}", p.key)
    };
    stacked_charts(
        path,
        &[
            (
                Axes::new(
                    &format!("{}: pressures against {}", sweep.title, p.key),
                    &x_label,
                    "pressure, MPa",
                ),
                pressures,
                vec![],
            ),
            (
                Axes::new("", &x_label, "fracture area, m2"),
                vec![Series::new("fracture area at the end", &area, style(0))],
                vec![],
            ),
            (
                Axes::new("", &x_label, "angle, deg"),
                vec![Series::new(
                    "fracture mean normal to sigma_h",
                    &angle,
                    style(0),
                )],
                vec![],
            ),
        ],
    )
    .map_err(|e| io(path)(e.to_string()))
}
