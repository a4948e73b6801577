//! The end of a run: the XLOT interpretation of the computed well-pressure record
//! (`blockfrac_xlot`, the same picks a measured record gets), the analytical breakdown
//! pressures, `summary.json` (results only), `timing.json` (wall-clock times), `report.md`,
//! `pressure.png` (with the analytical breakdown pressures) and the record's diagnostic
//! plots (`xlot_plots`: `record.png`, each shut-in's square-root-of-time and G-function
//! plots).

use std::fmt::Write as _;
use std::path::Path;

use blockfrac_analytical::{haimson_fairhurst, hubbert_willis};
use blockfrac_case::Case;
use blockfrac_report::{stacked_charts, Axes, DisplayUnit, Marker, Series, SeriesStyle};
use blockfrac_sim::coupling::FractureGeometry;
use blockfrac_xlot::{interpret, Closure, Options, Pick, Picks, Record};

use super::{write_text, CliError};

/// One computed sample of the run.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Time, s.
    pub time: f64,
    /// Well pressure, Pa.
    pub well_pressure: f64,
    /// Injection rate, m3/s (positive in).
    pub rate: f64,
    /// Net injected volume, m3.
    pub injected: f64,
    /// Volume leaked off into the rock since the start (Carter's law), m3.
    pub leaked: f64,
    /// The fracture then.
    pub frac: FractureGeometry,
}

/// The in-situ stresses in the plane normal to the well (compressive magnitudes, Pa):
/// `(sigma_H, sigma_h, sigma_h direction)`.
pub fn horizontal_stresses(case: &Case) -> (f64, f64, [f64; 3]) {
    let s = case.stress_tensor();
    let a = case.borehole().axis;
    let helper = if a[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let c = cross(a, helper);
    let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    let e1 = c.map(|x| x / n);
    let e2 = cross(a, e1);
    let q = |u: [f64; 3], v: [f64; 3]| {
        (0..3)
            .map(|i| (0..3).map(|j| u[i] * s[i][j] * v[j]).sum::<f64>())
            .sum::<f64>()
    };
    let (s11, s22, s12) = (q(e1, e1), q(e2, e2), q(e1, e2));
    let theta = 0.5 * (2.0 * s12).atan2(s11 - s22);
    let (co, si) = (theta.cos(), theta.sin());
    let v = [0, 1, 2].map(|i| co * e1[i] + si * e2[i]);
    let w = [0, 1, 2].map(|i| -si * e1[i] + co * e2[i]);
    let (lv, lw) = (q(v, v), q(w, w));
    // Tension-positive: the larger eigenvalue is the less compressive, sigma_h.
    if lv >= lw {
        (-lw, -lv, v)
    } else {
        (-lv, -lw, w)
    }
}

fn mpa(p: Option<&Pick>) -> serde_json::Value {
    p.map_or(serde_json::Value::Null, |p| {
        serde_json::json!({"time_s": p.time, "pressure_pa": p.pressure, "method": p.method,
                           "confidence": p.confidence})
    })
}

/// A closure: its pick, or for one not reached its bound (`below_pa`, no `pressure_pa`).
fn closure_json(c: Option<&Closure>) -> serde_json::Value {
    match c {
        Some(Closure::NotReached(b)) => serde_json::json!({
            "time_s": b.time, "below_pa": b.lowest_pressure, "method": b.method,
            "confidence": b.confidence,
        }),
        _ => mpa(c.and_then(Closure::pick)),
    }
}

/// What the end of a run found: the analytical breakdown pressures, the XLOT picks of
/// the computed record and the samples the report quotes.
struct Findings {
    /// Pore pressure P0, Pa.
    p0: f64,
    /// sigma_H, compressive, Pa.
    s_hmax: f64,
    /// sigma_h, compressive, Pa.
    s_hmin: f64,
    /// The rock's tensile strength T, Pa.
    t_rock: f64,
    /// Hubbert-Willis `3 sigma_h - sigma_H - P0 + T` (impermeable), Pa.
    hw: Option<f64>,
    /// Haimson-Fairhurst with eta = 0, `(3 sigma_h - sigma_H + T) / 2` (permeable), Pa.
    hf: Option<f64>,
    /// The computed record, when it is one.
    record: Option<Record>,
    /// The XLOT picks, or why the record was not interpreted.
    picks: Result<Picks, String>,
    /// The sample of the highest well pressure.
    peak: Option<Sample>,
    /// The first sample with a joint failed in tension.
    initiation: Option<Sample>,
    /// The last sample.
    last: Option<Sample>,
    /// The sample of the largest fracture area.
    largest: Option<Sample>,
    /// The first sample whose fracture reached an outer face of the model.
    reached: Option<Sample>,
}

impl Findings {
    /// The findings of the record `samples`, interpreted.
    fn new(case: &Case, samples: &[Sample]) -> Self {
        let base = Findings::uninterpreted(case, samples);
        let record = Record::new(
            samples.iter().map(|s| s.time).collect(),
            samples.iter().map(|s| s.well_pressure).collect(),
            samples.iter().map(|s| s.rate).collect(),
        );
        let picks = record.as_ref().map_err(|e| e.to_string()).and_then(|r| {
            interpret(
                r,
                &Options {
                    pore_pressure: Some(base.p0),
                    ..Options::default()
                },
            )
            .map_err(|e| e.to_string())
        });
        Findings {
            record: record.ok(),
            picks,
            ..base
        }
    }

    /// The findings of `samples` without the XLOT picks: a record that stops where the
    /// run stands may end inside a cycle, which the picks would take for its end.
    fn uninterpreted(case: &Case, samples: &[Sample]) -> Self {
        let p0 = case.stress.pore_pressure;
        let (s_hmax, s_hmin, _) = horizontal_stresses(case);
        let t_rock = case.rock.tensile_strength;
        Findings {
            p0,
            s_hmax,
            s_hmin,
            t_rock,
            hw: hubbert_willis(s_hmax, s_hmin, p0, t_rock).ok(),
            hf: haimson_fairhurst(s_hmax, s_hmin, p0, t_rock, 0.0).ok(),
            record: None,
            picks: Err("the run is under way".into()),
            peak: samples
                .iter()
                .max_by(|a, b| a.well_pressure.total_cmp(&b.well_pressure))
                .copied(),
            // The fracture's initiation: the first step with a joint failed in tension (in
            // the permeable limit the measure of breakdown, the pressure may rise on after it).
            initiation: samples.iter().find(|s| s.frac.failed.0 > 0).copied(),
            last: samples.last().copied(),
            largest: samples
                .iter()
                .max_by(|a, b| a.frac.area.total_cmp(&b.frac.area))
                .copied(),
            reached: samples.iter().find(|s| s.frac.reached_boundary).copied(),
        }
    }

    /// The picks, when the record was interpreted.
    fn picks(&self) -> Option<&Picks> {
        self.picks.as_ref().ok()
    }
}

/// Interpret, compare, write `summary.json`, `timing.json`, `report.md`, `pressure.png`; returns a
/// one-line summary.
pub fn write(
    dir: &Path,
    case: &Case,
    samples: &[Sample],
    timing: &[(String, f64)],
    max_balance: f64,
    seconds: f64,
    failure: Option<&str>,
) -> Result<String, CliError> {
    let found = Findings::new(case, samples);
    let summary = summary_json(case, samples, &found, max_balance, failure);
    write_text(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).unwrap_or_default(),
    )?;
    // The wall-clock times apart from the results: summary.json depends on the input
    // only (the same with 1 or 2 threads, and after a resume).
    let timing_json = serde_json::json!({
        "seconds": seconds,
        "stages": timing.iter().map(|(k, v)| serde_json::json!({"stage": k, "seconds": v})).collect::<Vec<_>>(),
    });
    write_text(
        &dir.join("timing.json"),
        &serde_json::to_string_pretty(&timing_json).unwrap_or_default(),
    )?;
    let mut r = String::new();
    let _ = writeln!(r, "# blockfrac run: {}\n", case.title);
    if let Some(f) = failure {
        let _ = writeln!(r, "**Incomplete**: {f}\n");
    }
    let plots = match (&found.record, found.picks()) {
        (Some(record), Some(picks)) => super::xlot_plots::write(
            dir,
            &case.title,
            record,
            picks,
            DisplayUnit::MPA,
            DisplayUnit::L_PER_S,
        )?,
        _ => Vec::new(),
    };
    inputs_section(&mut r, case, &found);
    breakdown_section(&mut r, &found);
    xlot_section(&mut r, &found.picks, &plots);
    fracture_section(&mut r, &found);
    time_section(&mut r, max_balance, found.last, timing, seconds);
    write_text(&dir.join("report.md"), &r)?;
    pressure_plot(dir, case, samples, &found)?;
    Ok(one_line(&found, max_balance))
}

/// `summary.json`: results only, a function of the input.
fn summary_json(
    case: &Case,
    samples: &[Sample],
    found: &Findings,
    max_balance: f64,
    failure: Option<&str>,
) -> serde_json::Value {
    let est = |e: Option<&blockfrac_xlot::Estimate>| {
        e.map_or(
            serde_json::Value::Null,
            |e| serde_json::json!({"value_pa": e.value, "method": e.method}),
        )
    };
    let frac_json = |f: &FractureGeometry| {
        serde_json::json!({
            "joints": f.joints, "area_m2": f.area, "volume_m3": f.volume,
            "normal": f.normal, "angle_to_sigma_h_deg": f.angle_to_sigma_h,
            "extent_m": f.extent, "max_distance_m": f.max_distance,
            "max_aperture_m": f.max_aperture, "failed_tension": f.failed.0,
            "failed_shear": f.failed.1, "reached_boundary": f.reached_boundary,
        })
    };
    let Findings {
        p0,
        s_hmax,
        s_hmin,
        t_rock,
        hw,
        hf,
        peak,
        initiation,
        last,
        largest,
        ..
    } = *found;
    serde_json::json!({
        "case": case.title,
        "complete": failure.is_none(),
        "failure": failure,
        "steps": samples.len().saturating_sub(1),
        "max_balance_error": max_balance,
        "injected_m3": last.map(|s| s.injected),
        "leaked_m3": last.map(|s| s.leaked),
        "peak_well_pressure_pa": peak.map(|p| p.well_pressure),
        "initiation_well_pressure_pa": initiation.map(|p| p.well_pressure),
        "initiation_time_s": initiation.map(|p| p.time),
        "analytical": {"hubbert_willis_pa": hw, "haimson_fairhurst_eta0_pa": hf,
                       "sigma_H_pa": s_hmax, "sigma_h_pa": s_hmin, "pore_pressure_pa": p0,
                       "tensile_strength_pa": t_rock},
        "xlot": match &found.picks {
            Ok(p) => serde_json::json!({
                "lop": mpa(p.lop.as_ref()), "fbp": mpa(p.fbp.as_ref()), "fpp": mpa(p.fpp.as_ref()),
                "isip": mpa(p.isip.as_ref()), "fcp_sqrt": closure_json(p.fcp_sqrt.as_ref()),
                "fcp_g": closure_json(p.fcp_g.as_ref()), "pr": mpa(p.pr.as_ref()),
                "tensile_strength": est(p.tensile_strength.as_ref()),
                "sigma_h": est(p.sigma_h.as_ref()), "sigma_H": est(p.sigma_hmax.as_ref()),
            }),
            Err(e) => serde_json::json!({"error": e}),
        },
        "fracture_final": last.map(|s| frac_json(&s.frac)),
        "fracture_largest": largest.map(|s| frac_json(&s.frac)),
    })
}

/// `report.md`, `## Inputs`: the stresses, rock, fluid, joints (with how fractures
/// grow) and schedule.
fn inputs_section(r: &mut String, case: &Case, found: &Findings) {
    let _ = writeln!(
        r,
        "## Inputs\n\n- in-situ stress (compressive): sigma_H {:.2} MPa, sigma_h {:.2} MPa, \
         P0 {:.2} MPa\n- rock: E {:.2} GPa, nu {:.3}, T {:.2} MPa\n- fluid: viscosity {:.3e} \
         Pa.s, K_f {:.2} GPa; wellbore system volume {:.4} m3\n- joints: crack_flow {}; {}\n- \
         schedule: {} stages, {:.1} s\n",
        found.s_hmax / 1e6,
        found.s_hmin / 1e6,
        found.p0 / 1e6,
        case.rock.youngs_modulus / 1e9,
        case.rock.poisson_ratio,
        found.t_rock / 1e6,
        case.fluid.viscosity,
        case.fluid.bulk_modulus / 1e9,
        case.wellbore.system_volume,
        case.joints.crack_flow,
        super::growth_line(case),
        case.schedule.len(),
        case.total_duration()
    );
}

/// `report.md`, `## Breakdown against theory`: the computed peak, initiation and FBP
/// beside the analytical breakdown pressures, MPa.
fn breakdown_section(r: &mut String, found: &Findings) {
    let _ = writeln!(r, "## Breakdown against theory\n");
    let _ = writeln!(r, "| | MPa |\n| --- | --- |");
    if let Some(p) = found.peak {
        let _ = writeln!(
            r,
            "| computed peak well pressure | {:.3} |",
            p.well_pressure / 1e6
        );
    }
    if let Some(p) = found.initiation {
        let _ = writeln!(
            r,
            "| fracture initiation: well pressure at the first joint failed in tension (t = {:.2} s) | {:.3} |",
            p.time,
            p.well_pressure / 1e6
        );
    }
    if let Some(f) = found.picks().and_then(|p| p.fbp.as_ref()) {
        let _ = writeln!(r, "| FBP (XLOT pick) | {:.3} |", f.pressure / 1e6);
    }
    if let Some(v) = found.hw {
        let _ = writeln!(
            r,
            "| Hubbert-Willis 3 sigma_h - sigma_H - P0 + T (impermeable) | {:.3} |",
            v / 1e6
        );
    }
    if let Some(v) = found.hf {
        let _ = writeln!(
            r,
            "| Haimson-Fairhurst, eta = 0: (3 sigma_h - sigma_H + T) / 2 (permeable) | {:.3} |",
            v / 1e6
        );
    }
}

/// `report.md`, `## XLOT interpretation of the computed record`: the picks and the
/// stresses estimated from them, MPa.
fn xlot_section(r: &mut String, picks: &Result<Picks, String>, plots: &[String]) {
    let _ = writeln!(r, "\n## XLOT interpretation of the computed record\n");
    match picks {
        Ok(p) => {
            super::xlot_plots::picks_table(r, p, DisplayUnit::MPA);
            super::xlot_plots::plots_section(r, plots);
        }
        Err(e) => {
            let _ = writeln!(r, "Not interpreted: {e}");
        }
    }
}

/// `report.md`, `## Fracture`: its geometry when largest and at the end.
fn fracture_section(r: &mut String, found: &Findings) {
    let _ = writeln!(r, "\n## Fracture\n");
    for (name, s) in [("largest", found.largest), ("at the end", found.last)] {
        if let Some(s) = s {
            let f = &s.frac;
            let _ = writeln!(
                r,
                "- {name} (t = {:.2} s): {} joints, area {:.4} m2, volume {:.3e} m3, largest \
                 aperture {:.3e} m, mean normal ({:.3}, {:.3}, {:.3}) at {:.1} deg to sigma_h, \
                 extent x/y/z {:.3} / {:.3} / {:.3} m, {:.3} m from the well at most, failed \
                 joints {} in tension and {} in shear, reached the boundary: {}",
                s.time,
                f.joints,
                f.area,
                f.volume,
                f.max_aperture,
                f.normal[0],
                f.normal[1],
                f.normal[2],
                f.angle_to_sigma_h,
                f.extent[0],
                f.extent[1],
                f.extent[2],
                f.max_distance,
                f.failed.0,
                f.failed.1,
                f.reached_boundary
            );
        }
    }
    let _ = match found.reached {
        Some(s) => writeln!(
            r,
            "\nThe fracture reached an outer face of the model at t = {:.2} s: its fluid \
             leaves there as the face's flow boundary lets it, and the run went on.",
            s.time
        ),
        None => writeln!(r, "\nThe fracture reached no outer face of the model."),
    };
    let _ = writeln!(
        r,
        "\nThe fracture at the end, seen normal to its plane and coloured by aperture:\n\n\
         ![fracture.png](fracture.png)"
    );
}

/// `report.md`, `## Mass balance` and `## Time`: the largest volume-balance error, the
/// volume injected and leaked off by the last sample `last`, and the wall-clock seconds
/// of each stage.
fn time_section(
    r: &mut String,
    max_balance: f64,
    last: Option<Sample>,
    timing: &[(String, f64)],
    seconds: f64,
) {
    let _ = writeln!(
        r,
        "\n## Mass balance\n\nLargest volume-balance error over the steps: {max_balance:.2e} of the \
         gross injected volume (`injected + from rock = well + joints + drained + leaked`)."
    );
    if let Some(s) = last {
        let _ = writeln!(
            r,
            "Injected {:.4e} m3, of which {:.4e} m3 leaked off into the rock (Carter's law).",
            s.injected, s.leaked
        );
    }
    let _ = writeln!(r, "\n## Time\n\n| stage | s |\n| --- | --- |");
    for (k, v) in timing {
        let _ = writeln!(r, "| {k} | {v:.2} |");
    }
    let _ = writeln!(r, "| whole run | {seconds:.2} |");
}

/// `pressure.png` while the run goes: the well pressure and the rate of `samples` so far
/// with the analytical breakdown pressures, without picks (they come with the end of the
/// run, [`write`]).
pub fn live_pressure_plot(dir: &Path, case: &Case, samples: &[Sample]) -> Result<(), CliError> {
    pressure_plot(dir, case, samples, &Findings::uninterpreted(case, samples))
}

/// `pressure.png`: the well pressure (MPa) with the picks and the analytical breakdown
/// pressures, over the injection rate (L/s), against time (s).
fn pressure_plot(
    dir: &Path,
    case: &Case,
    samples: &[Sample],
    found: &Findings,
) -> Result<(), CliError> {
    let pt: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| (s.time, s.well_pressure / 1e6))
        .collect();
    let qt: Vec<(f64, f64)> = samples.iter().map(|s| (s.time, s.rate * 1e3)).collect();
    let mut markers: Vec<(String, f64, f64)> = Vec::new();
    if let Some(p) = found.picks() {
        let fcp = p.fcp_g.as_ref().and_then(Closure::pick).cloned();
        for (name, pick) in [
            ("LOP", &p.lop),
            ("FBP", &p.fbp),
            ("ISIP", &p.isip),
            ("FCP", &fcp),
            ("Pr", &p.pr),
        ] {
            if let Some(k) = pick {
                markers.push((name.to_string(), k.time, k.pressure / 1e6));
            }
        }
    }
    let marks: Vec<Marker> = markers
        .iter()
        .map(|(l, x, y)| Marker {
            label: l,
            x: *x,
            y: *y,
        })
        .collect();
    let mut lines = vec![Series::new("well pressure", &pt, SeriesStyle::line(1))];
    let level = |v: f64| vec![(0.0, v / 1e6), (case.total_duration(), v / 1e6)];
    let hw_line: Vec<(f64, f64)> = found.hw.map(level).unwrap_or_default();
    let hf_line: Vec<(f64, f64)> = found.hf.map(level).unwrap_or_default();
    lines.push(Series::new(
        "Hubbert-Willis",
        &hw_line,
        SeriesStyle::dashed(2),
    ));
    lines.push(Series::new(
        "Haimson-Fairhurst (eta = 0)",
        &hf_line,
        SeriesStyle::dashed(3),
    ));
    stacked_charts(
        &dir.join("pressure.png"),
        &[
            (
                Axes::new(
                    &format!("XLOT: {}", case.title),
                    "time, s",
                    "well pressure, MPa",
                ),
                lines,
                marks,
            ),
            (
                Axes::new("", "time, s", "injection rate, L/s"),
                vec![Series::new("rate", &qt, SeriesStyle::line(4))],
                vec![],
            ),
        ],
    )
    .map_err(|e| CliError::Failed(e.to_string()))
}

/// The one-line summary the command prints.
fn one_line(found: &Findings, max_balance: f64) -> String {
    format!(
        "peak well pressure {:.3} MPa (Hubbert-Willis {:.3}, Haimson-Fairhurst eta = 0 {:.3}); \
         FBP {}; largest mass-balance error {:.1e}",
        found.peak.map_or(f64::NAN, |p| p.well_pressure / 1e6),
        found.hw.unwrap_or(f64::NAN) / 1e6,
        found.hf.unwrap_or(f64::NAN) / 1e6,
        found
            .picks()
            .and_then(|p| p.fbp.as_ref())
            .map_or("not picked".into(), |f| format!(
                "{:.3} MPa",
                f.pressure / 1e6
            )),
        max_balance
    )
}
