//! `blockfrac verify [--full]`: the verification table.

use std::path::Path;
use std::time::Instant;

use blockfrac_report::{stacked_charts, Axes, Series, SeriesStyle};
use blockfrac_verification::propagation::{Geometry, PropagationCase, Run, Sample};
use blockfrac_verification::{run_all, Size};

use super::{CliError, Console};

/// Run every verification case, print the table, fail (exit 1) if any row fails. With
/// `plots`, the cases' plots (full size) are written into that folder (created if
/// missing).
pub fn run(full: bool, plots: Option<&Path>, out: &Console) -> Result<(), CliError> {
    if let Some(dir) = plots {
        std::fs::create_dir_all(dir).map_err(|e| {
            CliError::Input(format!(
                "--plots {}: cannot create the folder: {e}",
                dir.display()
            ))
        })?;
    }
    let size = if full { Size::Full } else { Size::Smoke };
    let t0 = Instant::now();
    out.say(format!(
        "verification, {} size (each row: computed against an independent analytical reference)",
        if full { "full" } else { "smoke" }
    ));
    let v = run_all(size).map_err(|e| CliError::Failed(e.to_string()))?;
    let rows = v.rows;
    if let Some(dir) = plots {
        for (file, vertex, geometry, toughness) in [
            (
                "radial_viscosity.png",
                "viscosity vertex",
                Geometry::Radial,
                false,
            ),
            (
                "radial_toughness.png",
                "toughness vertex",
                Geometry::Radial,
                true,
            ),
            (
                "kgd_viscosity.png",
                "viscosity vertex",
                Geometry::Kgd,
                false,
            ),
        ] {
            let runs: Vec<(PropagationCase, Run)> = v
                .propagation
                .iter()
                .filter(|(c, _)| c.geometry == geometry && c.toughness_vertex() == toughness)
                .cloned()
                .collect();
            if runs.is_empty() {
                continue;
            }
            let path = dir.join(file);
            plot_propagation(&runs, geometry, vertex, &path)?;
            out.say(format!("wrote {}", path.display()));
        }
    }
    if let (Some(dir), false) = (plots, v.growth.is_empty()) {
        let path = dir.join("growth_pnet_vs_r.png");
        plot_growth(&v.growth, &path)?;
        out.say(format!("wrote {}", path.display()));
    }
    println!("| case | quantity | reference | computed | error | tolerance | result |");
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for r in &rows {
        println!("{r}");
    }
    let failed = rows.iter().filter(|r| !r.pass()).count();
    println!(
        "{} passed, {} failed ({:.1} s)",
        rows.len() - failed,
        failed,
        t0.elapsed().as_secs_f64()
    );
    if failed > 0 {
        return Err(CliError::Failed(format!(
            "{failed} verification rows failed"
        )));
    }
    Ok(())
}

/// The length (R, or the KGD's half-length) and w(0) over time of the propagation runs
/// (one per mesh, all of `geometry`) against the vertex solution (`vertex`: its name;
/// the same for all, the runs share the rate), in two panels.
fn plot_propagation(
    runs: &[(PropagationCase, Run)],
    geometry: Geometry,
    vertex: &str,
    path: &Path,
) -> Result<(), CliError> {
    let curve = |run: &Run, f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        run.samples.iter().map(|s| (s.time, f(s))).collect()
    };
    let names: Vec<String> = runs
        .iter()
        .map(|(c, r)| format!("edge {:.0} mm, {} blocks", 1e3 * c.edge, r.blocks))
        .collect();
    let panel = |f: &dyn Fn(&Sample) -> f64, g: &dyn Fn(&Sample) -> f64| {
        let mut data: Vec<Vec<(f64, f64)>> = runs.iter().map(|(_, r)| curve(r, f)).collect();
        data.push(runs.first().map_or_else(Vec::new, |(_, r)| curve(r, g)));
        data
    };
    let r_data = panel(&|s| s.length, &|s| s.reference.length);
    let w_data = panel(&|s| 1e6 * s.opening, &|s| 1e6 * s.reference.opening_centre);
    let (title, reference, length) = match geometry {
        Geometry::Kgd => (
            format!("Plane-strain (KGD) hydraulic fracture, {vertex}"),
            format!("Adachi & Detournay, {vertex}"),
            "half-length [m]",
        ),
        Geometry::Radial => (
            format!("Radial hydraulic fracture, {vertex}"),
            format!("Savitski & Detournay, {vertex}"),
            "R [m]",
        ),
    };
    stacked_charts(
        path,
        &[
            (
                Axes::new(&title, "t [s]", length),
                series(&names, &r_data, &reference),
                Vec::new(),
            ),
            (
                Axes::new("Opening at the injection point", "t [s]", "w(0) [um]"),
                series(&names, &w_data, &reference),
                Vec::new(),
            ),
        ],
    )
    .map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))
}

/// The net pressure against R of the growth runs (by toughness and by strength, one
/// series each per mesh) beside the toughness-dominated penny's `(K_Ic / 2) sqrt(pi / R)`.
fn plot_growth(runs: &[(PropagationCase, Run)], path: &Path) -> Result<(), CliError> {
    let k_ic = PropagationCase::radial_toughness_growth(0.1)
        .toughness
        .unwrap_or(f64::NAN);
    let names: Vec<String> = runs
        .iter()
        .map(|(c, r)| {
            format!(
                "{}, edge {:.0} mm, {} blocks",
                if c.toughness.is_some() {
                    "toughness"
                } else {
                    "strength"
                },
                1e3 * c.edge,
                r.blocks
            )
        })
        .collect();
    let mut data: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .map(|(c, r)| {
            r.samples
                .iter()
                .map(|s| (s.length, (s.pressure - c.confining) / 1e6))
                .collect()
        })
        .collect();
    let r_max = data.iter().flatten().map(|p| p.0).fold(0.0, f64::max);
    data.push(
        (1..=100)
            .map(|i| {
                let r = r_max * i as f64 / 100.0;
                (r, 0.5 * k_ic * (std::f64::consts::PI / r).sqrt() / 1e6)
            })
            .filter(|p| p.1 < 4.0)
            .collect(),
    );
    let reference = format!(
        "(K_Ic / 2) sqrt(pi / R), K_Ic = {:.1} MPa m^0.5",
        k_ic / 1e6
    );
    blockfrac_report::line_chart(
        path,
        &Axes::new(
            "Radial fracture grown by toughness and by strength: net pressure against radius",
            "R [m]",
            "p_net [MPa]",
        ),
        &series(&names, &data, &reference),
        &[],
    )
    .map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))
}

/// The series of one panel: the runs' points (`data[i]` named `names[i]`), then the
/// vertex solution (the last of `data`, named `reference`) dashed.
fn series<'a>(
    names: &'a [String],
    data: &'a [Vec<(f64, f64)>],
    reference: &'a str,
) -> Vec<Series<'a>> {
    let n = data.len() - 1;
    let mut v: Vec<Series> = names
        .iter()
        .zip(data)
        .enumerate()
        .map(|(i, (name, d))| Series::new(name, d, SeriesStyle::points(i + 1)))
        .collect();
    v.push(Series::new(reference, &data[n], SeriesStyle::dashed(0)));
    v
}
