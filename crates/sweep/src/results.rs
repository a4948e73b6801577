//! The results of a sweep: one row per case, read from its run folder (`status.txt`,
//! `summary.json`, `timing.json`), written as `results.csv` (inputs, status, outputs:
//! a function of the inputs only, byte-identical between runs) and `timing.csv` (wall-
//! clock times, apart, as a run keeps `timing.json` apart from `summary.json`).

use std::path::Path;

use blockfrac_case::units::Dimension;

use crate::definition::Sweep;
use crate::generate::GeneratedCase;

/// What an output is measured in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A pressure, Pa (shown in MPa).
    Pressure,
    /// A count.
    Count,
    /// An area, m2.
    Area,
    /// An angle, deg.
    Angle,
}

/// One output column.
#[derive(Clone, Copy, Debug)]
pub struct OutputColumn {
    /// Column name in `results.csv` (with its unit).
    pub header: &'static str,
    /// Words for reports and plots.
    pub label: &'static str,
    /// Its kind.
    pub kind: Kind,
    /// Where `summary.json` holds it (JSON pointer).
    pointer: &'static str,
}

/// The outputs, in the order of `results.csv`. The initiation is the well pressure at
/// the first step with a joint failed in tension (where the run's summary gives it). The
/// XLOT picks are those of the run's
/// interpretation of its computed record (`blockfrac_xlot`); the analytical breakdown
/// pressures are the case's own (they change with the stresses and T); the fracture is
/// the one at the end of the run (joints failed and opened past a0).
pub const OUTPUTS: [OutputColumn; 13] = [
    OutputColumn {
        header: "peak_pressure [Pa]",
        label: "peak well pressure",
        kind: Kind::Pressure,
        pointer: "/peak_well_pressure_pa",
    },
    OutputColumn {
        header: "initiation [Pa]",
        label: "initiation (first joint failed in tension)",
        kind: Kind::Pressure,
        pointer: "/initiation_well_pressure_pa",
    },
    OutputColumn {
        header: "FBP [Pa]",
        label: "FBP",
        kind: Kind::Pressure,
        pointer: "/xlot/fbp/pressure_pa",
    },
    OutputColumn {
        header: "FPP [Pa]",
        label: "FPP",
        kind: Kind::Pressure,
        pointer: "/xlot/fpp/pressure_pa",
    },
    OutputColumn {
        header: "ISIP [Pa]",
        label: "ISIP",
        kind: Kind::Pressure,
        pointer: "/xlot/isip/pressure_pa",
    },
    OutputColumn {
        header: "FCP_sqrt [Pa]",
        label: "FCP (sqrt t)",
        kind: Kind::Pressure,
        pointer: "/xlot/fcp_sqrt/pressure_pa",
    },
    OutputColumn {
        header: "FCP_G [Pa]",
        label: "FCP (G)",
        kind: Kind::Pressure,
        pointer: "/xlot/fcp_g/pressure_pa",
    },
    OutputColumn {
        header: "Pr [Pa]",
        label: "Pr",
        kind: Kind::Pressure,
        pointer: "/xlot/pr/pressure_pa",
    },
    OutputColumn {
        header: "hubbert_willis [Pa]",
        label: "Hubbert-Willis 3 sh - sH - P0 + T",
        kind: Kind::Pressure,
        pointer: "/analytical/hubbert_willis_pa",
    },
    OutputColumn {
        header: "haimson_fairhurst_eta0 [Pa]",
        label: "(3 sh - sH + T) / 2",
        kind: Kind::Pressure,
        pointer: "/analytical/haimson_fairhurst_eta0_pa",
    },
    OutputColumn {
        header: "fracture_joints",
        label: "fracture joints",
        kind: Kind::Count,
        pointer: "/fracture_final/joints",
    },
    OutputColumn {
        header: "fracture_area [m2]",
        label: "fracture area",
        kind: Kind::Area,
        pointer: "/fracture_final/area_m2",
    },
    OutputColumn {
        header: "fracture_angle_to_sigma_h [deg]",
        label: "fracture normal to sigma_h",
        kind: Kind::Angle,
        pointer: "/fracture_final/angle_to_sigma_h_deg",
    },
];

/// Index of an output in [`OUTPUTS`].
pub mod col {
    /// Peak well pressure.
    pub const PEAK: usize = 0;
    /// Well pressure at the first tensile joint failure.
    pub const INITIATION: usize = 1;
    /// FBP pick.
    pub const FBP: usize = 2;
    /// FPP pick.
    pub const FPP: usize = 3;
    /// ISIP pick.
    pub const ISIP: usize = 4;
    /// FCP, square root of time.
    pub const FCP_SQRT: usize = 5;
    /// FCP, G-function.
    pub const FCP_G: usize = 6;
    /// Reopening pressure.
    pub const PR: usize = 7;
    /// Hubbert-Willis.
    pub const HW: usize = 8;
    /// Haimson-Fairhurst, eta = 0.
    pub const HF: usize = 9;
    /// Fracture joints.
    pub const JOINTS: usize = 10;
    /// Fracture area.
    pub const AREA: usize = 11;
    /// Fracture orientation.
    pub const ANGLE: usize = 12;
}

/// The status of a case that completed.
pub const COMPLETE: &str = "complete";

/// The result of one case.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// The case's index in the sweep.
    pub index: usize,
    /// `complete`, or `failed: <why>`.
    pub status: String,
    /// The outputs, in the order of [`OUTPUTS`]; `None` where the run gave none (a pick
    /// not found, a failed run).
    pub outputs: [Option<f64>; OUTPUTS.len()],
    /// The run's own wall-clock time (`timing.json`, all its sessions), s.
    pub run_seconds: Option<f64>,
    /// The wall-clock time this sweep spent on the case, s (`None` when it was kept
    /// from an earlier sweep).
    pub wall_seconds: Option<f64>,
    /// Kept from an earlier sweep (`--resume`) rather than run now.
    pub kept: bool,
}

impl CaseResult {
    /// Whether the case completed.
    pub fn complete(&self) -> bool {
        self.status == COMPLETE
    }

    /// Read a case's result from its run folder. `failure` is the runner's reason when
    /// the run process did not succeed (exit code or signal), used when `status.txt`
    /// does not say more.
    pub fn read(index: usize, dir: &Path, failure: Option<&str>) -> CaseResult {
        let status_txt = std::fs::read_to_string(dir.join("status.txt")).ok();
        let first = status_txt
            .as_deref()
            .and_then(|s| s.lines().next())
            .unwrap_or("")
            .trim()
            .to_string();
        let status = match (first.as_str(), failure) {
            (COMPLETE, None) => COMPLETE.to_string(),
            (s, f) => {
                let why = s.strip_prefix("incomplete: ").unwrap_or(s);
                // A status still saying the run goes on (`running`, `running at t = ...`): the
                // process ended without saying why.
                let still_running = why == "running" || why.starts_with("running ");
                let why = if why.is_empty() || still_running || why == COMPLETE {
                    f.unwrap_or("the run stopped without saying why")
                        .to_string()
                } else {
                    why.to_string()
                };
                format!("failed: {why}")
            }
        };
        let summary: Option<serde_json::Value> = std::fs::read_to_string(dir.join("summary.json"))
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok());
        // serde_json's default float parsing may be one ulp off the text: the same for
        // every read, so the rows stay reproducible.
        let outputs = OUTPUTS.map(|o| {
            summary
                .as_ref()
                .and_then(|s| s.pointer(o.pointer))
                .and_then(serde_json::Value::as_f64)
        });
        let run_seconds = std::fs::read_to_string(dir.join("timing.json"))
            .ok()
            .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
            .and_then(|t| t.get("seconds").and_then(serde_json::Value::as_f64));
        CaseResult {
            index,
            status,
            outputs,
            run_seconds,
            wall_seconds: None,
            kept: false,
        }
    }

    /// A byte encoding that keeps every float bit for bit (to gather results over MPI).
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&(self.index as u64).to_le_bytes());
        out.extend_from_slice(&(self.status.len() as u64).to_le_bytes());
        out.extend_from_slice(self.status.as_bytes());
        let opt = |out: &mut Vec<u8>, x: Option<f64>| match x {
            Some(v) => {
                out.push(1);
                out.extend_from_slice(&v.to_bits().to_le_bytes());
            }
            None => out.push(0),
        };
        for x in self.outputs {
            opt(out, x);
        }
        opt(out, self.run_seconds);
        opt(out, self.wall_seconds);
        out.push(u8::from(self.kept));
    }

    /// Decode results written by [`CaseResult::encode`], one after the other.
    pub fn decode_all(bytes: &[u8]) -> Result<Vec<CaseResult>, String> {
        let mut r = Bytes { b: bytes, at: 0 };
        let mut out = Vec::new();
        while r.at < bytes.len() {
            let index = usize::try_from(r.u64()?).map_err(|e| e.to_string())?;
            let n = usize::try_from(r.u64()?).map_err(|e| e.to_string())?;
            let status = String::from_utf8(r.take(n)?.to_vec()).map_err(|e| e.to_string())?;
            let mut outputs = [None; OUTPUTS.len()];
            for o in &mut outputs {
                *o = r.opt()?;
            }
            let run_seconds = r.opt()?;
            let wall_seconds = r.opt()?;
            let kept = r.take(1)?[0] != 0;
            out.push(CaseResult {
                index,
                status,
                outputs,
                run_seconds,
                wall_seconds,
                kept,
            });
        }
        Ok(out)
    }
}

struct Bytes<'a> {
    b: &'a [u8],
    at: usize,
}

impl Bytes<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|e| *e <= self.b.len())
            .ok_or("truncated results")?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u64(&mut self) -> Result<u64, String> {
        let s = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(s);
        Ok(u64::from_le_bytes(a))
    }

    fn opt(&mut self) -> Result<Option<f64>, String> {
        match self.take(1)?[0] {
            0 => Ok(None),
            _ => Ok(Some(f64::from_bits(self.u64()?))),
        }
    }
}

/// The SI unit a column of a swept key is written in.
pub fn si_unit(dim: Option<Dimension>) -> String {
    match dim {
        None => "SI".into(),
        Some(d) if d == Dimension::DIMENSIONLESS => String::new(),
        Some(d) if d == Dimension::PRESSURE => "Pa".into(),
        Some(d) if d == Dimension::VISCOSITY => "Pa.s".into(),
        Some(d) if d == Dimension::VOLUME_RATE => "m3/s".into(),
        Some(d) if d == Dimension::STIFFNESS => "Pa/m".into(),
        Some(d) if d == Dimension::VOLUME => "m3".into(),
        Some(d) if d == Dimension::DENSITY => "kg/m3".into(),
        Some(d) if d == Dimension::LENGTH => "m".into(),
        Some(d) if d == Dimension::TIME => "s".into(),
        Some(d) if d == Dimension::ANGLE => "rad".into(),
        Some(d) => d.to_string(),
    }
}

/// The column name of a swept key: `stress.sigma_H [Pa]`.
pub fn input_header(key: &str, dim: Option<Dimension>) -> String {
    let u = si_unit(dim);
    if u.is_empty() {
        key.to_string()
    } else {
        format!("{key} [{u}]")
    }
}

fn num(x: Option<f64>) -> String {
    // `{:?}` is the shortest text that reads back to the same f64.
    x.map_or(String::new(), |v| format!("{v:?}"))
}

fn to_csv(rows: Vec<Vec<String>>) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    for r in rows {
        // Writing to memory cannot fail.
        let _ = w.write_record(r);
    }
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// `results.csv`: a row per case in the sweep's order: name, the swept inputs (SI),
/// status, the outputs. Nothing in it depends on the machine, the thread count, the
/// number of ranks or an interruption.
pub fn results_csv(sweep: &Sweep, cases: &[GeneratedCase], results: &[CaseResult]) -> String {
    let mut header = vec!["case".to_string()];
    for p in &sweep.parameters {
        header.push(input_header(&p.key.to_string(), p.dim));
    }
    header.push("status".into());
    header.extend(OUTPUTS.iter().map(|o| o.header.to_string()));
    let mut rows = vec![header];
    for c in cases {
        let r = results.iter().find(|r| r.index == c.index);
        let mut row = vec![c.name.clone()];
        row.extend(c.inputs.iter().map(|x| num(Some(*x))));
        row.push(r.map_or("failed: not run".into(), |r| r.status.clone()));
        for (k, o) in OUTPUTS.iter().enumerate() {
            let x = r.and_then(|r| r.outputs[k]);
            row.push(match (o.kind, x) {
                // A count is written as one.
                (Kind::Count, Some(v)) if v.fract() == 0.0 && v.abs() < 1e15 => {
                    format!("{}", v as i64)
                }
                _ => num(x),
            });
        }
        rows.push(row);
    }
    to_csv(rows)
}

/// `timing.csv`: a row per case: name, status, kept (1: from an earlier sweep), the
/// run's own wall-clock time and this sweep's, s.
pub fn timing_csv(cases: &[GeneratedCase], results: &[CaseResult]) -> String {
    let mut rows = vec![vec![
        "case".to_string(),
        "status".into(),
        "kept".into(),
        "run_seconds".into(),
        "sweep_wall_seconds".into(),
    ]];
    for c in cases {
        let r = results.iter().find(|r| r.index == c.index);
        rows.push(vec![
            c.name.clone(),
            r.map_or("failed: not run".into(), |r| r.status.clone()),
            r.map_or(String::new(), |r| u8::from(r.kept).to_string()),
            num(r.and_then(|r| r.run_seconds)),
            num(r.and_then(|r| r.wall_seconds)),
        ]);
    }
    to_csv(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_survive_the_byte_encoding_bit_for_bit() {
        let mut a = CaseResult {
            index: 3,
            status: "failed: stage 1 (injection) at t = 1.000 s: ö".into(),
            outputs: [None; OUTPUTS.len()],
            run_seconds: Some(1.5),
            wall_seconds: None,
            kept: true,
        };
        a.outputs[col::FBP] = Some(0.1 + 0.2);
        a.outputs[col::AREA] = Some(-0.0);
        let mut b = a.clone();
        b.index = 9;
        b.status = COMPLETE.into();
        let mut bytes = Vec::new();
        a.encode(&mut bytes);
        b.encode(&mut bytes);
        let back = CaseResult::decode_all(&bytes).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(
            back[0].outputs[col::FBP].map(f64::to_bits),
            Some((0.1f64 + 0.2).to_bits())
        );
        assert_eq!(
            back[0].outputs[col::AREA].map(f64::to_bits),
            Some((-0.0f64).to_bits())
        );
        assert_eq!(back[0], a);
        assert_eq!(back[1], b);
        assert!(CaseResult::decode_all(&bytes[..bytes.len() - 1]).is_err());
    }

    #[test]
    fn a_run_folder_gives_its_status_and_picks() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path();
        let r = CaseResult::read(0, d, Some("exit code 101"));
        assert_eq!(r.status, "failed: exit code 101");
        std::fs::write(
            d.join("status.txt"),
            "incomplete: stage 1 (injection): diverged\n",
        )
        .unwrap();
        let r = CaseResult::read(0, d, Some("exit code 1"));
        assert_eq!(r.status, "failed: stage 1 (injection): diverged");
        // A run killed while running says so in its status: the runner's reason stands.
        for running in ["running", "running at t = 1.250 s of 8.000 s"] {
            std::fs::write(d.join("status.txt"), format!("incomplete: {running}\n")).unwrap();
            let r = CaseResult::read(0, d, Some("killed by signal 9"));
            assert_eq!(r.status, "failed: killed by signal 9");
        }
        std::fs::write(d.join("status.txt"), "complete\n").unwrap();
        std::fs::write(
            d.join("summary.json"),
            r#"{"peak_well_pressure_pa": 3.6e7, "xlot": {"fbp": {"pressure_pa": 3.55e7}, "isip": null},
               "fracture_final": {"joints": 12, "area_m2": 0.5, "angle_to_sigma_h_deg": 4.0}}"#,
        )
        .unwrap();
        std::fs::write(d.join("timing.json"), r#"{"seconds": 12.5}"#).unwrap();
        let r = CaseResult::read(0, d, None);
        assert!(r.complete());
        assert_eq!(r.outputs[col::PEAK], Some(3.6e7));
        assert_eq!(r.outputs[col::FBP], Some(3.55e7));
        assert_eq!(r.outputs[col::ISIP], None);
        assert_eq!(r.outputs[col::JOINTS], Some(12.0));
        assert_eq!(r.run_seconds, Some(12.5));
        // A run that said complete but whose process failed is not complete.
        let r = CaseResult::read(0, d, Some("killed by signal 9"));
        assert_eq!(r.status, "failed: killed by signal 9");
    }
}
