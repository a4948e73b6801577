//! `blockfrac xlot RECORD.csv`: interpret a measured (or simulated) pressure record of a
//! leak-off test with `blockfrac-xlot`, print the picks; with `--out DIR`, write
//! `picks.json`, `report.md` and the diagnostic plots (`xlot_plots`).

use std::path::{Path, PathBuf};

use blockfrac_xlot::units::{self, Quantity};
use blockfrac_xlot::{Closure, CsvUnits, Options, Pick, Picks};

use blockfrac_report::DisplayUnit;

use super::{write_text, xlot_plots, CliError, Console};

/// The arguments of `blockfrac xlot`.
pub struct XlotArgs {
    /// The CSV record.
    pub record: PathBuf,
    /// Units of the columns whose header gives none.
    pub units: CsvUnits,
    /// Pore pressure with its unit (`16.3MPa`, `2360 psi`), or a bare number in the
    /// record's pressure unit.
    pub pore_pressure: Option<String>,
    /// Folder for `picks.json`, `report.md` and the plots (`xlot_plots`).
    pub out: Option<PathBuf>,
}

/// Parse `"16.3MPa"`, `"2360 psi"` or a bare number in `default_unit` to Pa.
fn parse_pressure(text: &str, default_unit: &str) -> Result<f64, CliError> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let unit = if unit.trim().is_empty() {
        default_unit
    } else {
        unit.trim()
    };
    let value: f64 = num.parse().map_err(|_| {
        CliError::Input(format!(
            "--pore-pressure: `{text}` is not a pressure (write e.g. 16.3MPa or 2360psi)"
        ))
    })?;
    let f = units::factor(Quantity::Pressure, unit).ok_or_else(|| {
        CliError::Input(format!(
            "--pore-pressure: unknown unit `{unit}` (known: {})",
            units::known(Quantity::Pressure)
        ))
    })?;
    let pa = value * f;
    if !(pa.is_finite() && pa >= 0.0) {
        return Err(CliError::Input(format!(
            "--pore-pressure: {text} must be a finite absolute pressure >= 0"
        )));
    }
    Ok(pa)
}

fn row(name: &str, pick: Option<&Pick>, unit: &str, f: f64) -> String {
    match pick {
        Some(p) => format!(
            "{name:<12} {:>9.1} {:>9.3} {:>10.1} {unit:<4} {:<10} {}",
            p.time,
            p.pressure / 1e6,
            p.pressure / f,
            p.confidence.to_string(),
            p.method
        ),
        None => format!(
            "{name:<12} {:>9} {:>9} {:>10}      {:<10} not in this record",
            "-", "-", "-", "-"
        ),
    }
}

/// A closure's row: the pick, or the bound of a closure not reached (no pressure).
fn closure_row(name: &str, c: Option<&Closure>, unit: &str, f: f64) -> String {
    match c {
        Some(Closure::NotReached(b)) => format!(
            "{name:<12} {:>9.1} {:>9} {:>10}      not reached (below {:.3} MPa, {:.1} {unit}) {}",
            b.time,
            "-",
            "-",
            b.lowest_pressure / 1e6,
            b.lowest_pressure / f,
            b.method
        ),
        Some(Closure::Reached(p)) => row(name, Some(p), unit, f),
        None => row(name, None, unit, f),
    }
}

fn table(picks: &Picks, unit: &str, f: f64) -> String {
    let mut s = format!(
        "{:<12} {:>9} {:>9} {:>10} {:<4} {:<10} method\n",
        "pick", "time (s)", "MPa", unit, "", "confidence"
    );
    for (name, p) in [
        ("LOP", &picks.lop),
        ("FBP", &picks.fbp),
        ("FPP", &picks.fpp),
        ("ISIP", &picks.isip),
    ] {
        s.push_str(&row(name, p.as_ref(), unit, f));
        s.push('\n');
    }
    for (name, c) in [("FCP sqrt(t)", &picks.fcp_sqrt), ("FCP G", &picks.fcp_g)] {
        s.push_str(&closure_row(name, c.as_ref(), unit, f));
        s.push('\n');
    }
    s.push_str(&row("Pr", picks.pr.as_ref(), unit, f));
    s.push('\n');
    for (name, e) in [
        ("T", &picks.tensile_strength),
        ("sigma_h", &picks.sigma_h),
        ("sigma_H", &picks.sigma_hmax),
    ] {
        match e {
            Some(e) => s.push_str(&format!(
                "{name:<12} {:>9} {:>9.3} {:>10.1} {unit:<4} {:<10} {}\n",
                "",
                e.value / 1e6,
                e.value / f,
                "",
                e.method
            )),
            None => s.push_str(&format!(
                "{name:<12} {:>9} {:>9} {:>10}      {:<10} {}\n",
                "",
                "-",
                "-",
                "",
                match name {
                    "T" => "needs FBP and Pr",
                    "sigma_h" => "needs a shut-in",
                    _ => "needs Pr, sigma_h and --pore-pressure",
                }
            )),
        }
    }
    s
}

/// The oddities of the record, one a line after `oddities:`; empty when there are none.
fn oddities(picks: &Picks) -> String {
    if picks.oddities.is_empty() {
        return String::new();
    }
    let mut s = String::from("oddities:\n");
    for o in &picks.oddities {
        let kind = serde_json::to_value(o.kind)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        s.push_str(&format!(
            "  {kind} ({:.1}-{:.1} s): {}\n",
            o.from, o.to, o.message
        ));
    }
    s
}

/// Read, interpret, print; write `picks.json` into `args.out` when given.
pub fn run(args: &XlotArgs, out: &Console) -> Result<(), CliError> {
    let input = |e: blockfrac_xlot::XlotError| CliError::Input(e.to_string());
    let (record, used) =
        blockfrac_xlot::read_csv_with_units(&args.record, &args.units).map_err(input)?;
    let unit = used.pressure.clone().unwrap_or_else(|| "Pa".into());
    let f = units::factor(Quantity::Pressure, &unit).unwrap_or(1.0);
    let options = Options {
        pore_pressure: args
            .pore_pressure
            .as_deref()
            .map(|p| parse_pressure(p, &unit))
            .transpose()?,
        ..Options::default()
    };
    let picks = blockfrac_xlot::interpret(&record, &options).map_err(input)?;

    out.say(format!(
        "{}: {} samples, {:.1} to {:.1} s; time in {}, pressure in {}, rate in {}",
        args.record.display(),
        record.len(),
        record.time[0],
        record.time[record.len() - 1],
        used.time.as_deref().unwrap_or("s"),
        unit,
        used.rate.as_deref().unwrap_or("m3/s"),
    ));
    for c in &picks.cycles {
        out.say(format!(
            "cycle {}: injection {:.1} to {} s, {:.4} m3 ({:.0} cm3), peak {:.3} MPa ({:.1} {unit}) at {:.1} s{}",
            c.number,
            c.injection_start,
            c.shut_in.map_or("end".into(), |t| format!("{t:.1}")),
            c.injected_volume,
            c.injected_volume * 1e6,
            c.peak.pressure / 1e6,
            c.peak.pressure / f,
            c.peak.time,
            if picks.breakdown_cycle == Some(c.number) {
                " (breakdown)"
            } else {
                ""
            }
        ));
    }
    print!("{}", table(&picks, &unit, f));
    print!("{}", oddities(&picks));

    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Failed(format!("{}: {e}", dir.display())))?;
        let json = serde_json::to_string_pretty(&picks)
            .map_err(|e| CliError::Failed(format!("picks.json: {e}")))?;
        let path: &Path = &dir.join("picks.json");
        write_text(path, &(json + "\n"))?;
        let rate_name = used.rate.clone().unwrap_or_else(|| "m3/s".into());
        let rate_factor = units::factor(Quantity::Rate, &rate_name).unwrap_or(1.0);
        let pressure_unit = DisplayUnit::new(&unit, f);
        let name = args
            .record
            .file_name()
            .map_or("record".into(), |n| n.to_string_lossy().into_owned());
        let plots = xlot_plots::write(
            dir,
            &name,
            &record,
            &picks,
            pressure_unit,
            DisplayUnit::new(&rate_name, rate_factor),
        )?;
        let mut r = format!(
            "# Leak-off test: {name}\n\n{} samples, {:.1} to {:.1} s; pressure in {unit}, rate in \
             {rate_name} (the picks in MPa and in {unit}; picks.json in SI: s, Pa, m3).\n\n",
            record.len(),
            record.time[0],
            record.time[record.len() - 1],
        );
        xlot_plots::picks_table(&mut r, &picks, pressure_unit);
        xlot_plots::plots_section(&mut r, &plots);
        write_text(&dir.join("report.md"), &r)?;
        out.say(format!(
            "wrote {}: picks.json (SI: s, Pa, m3), report.md, {}",
            dir.display(),
            plots.join(", ")
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pore_pressure_with_and_without_unit() {
        assert_eq!(parse_pressure("16.3MPa", "psi").unwrap(), 16.3e6);
        assert_eq!(parse_pressure(" 2 MPa ", "psi").unwrap(), 2e6);
        assert!((parse_pressure("100", "psi").unwrap() - 100.0 * units::PSI).abs() < 1e-6);
        assert!(parse_pressure("12 furlongs", "psi").is_err());
        assert!(parse_pressure("abc", "psi").is_err());
        assert!(parse_pressure("-3MPa", "psi").is_err());
    }
}
