//! `blockfrac xlot` end to end: the FORGE field record interpreted, picks.json, report.md
//! and the plots written, and
//! broken records exiting 2 with a message naming the fault.

use std::path::{Path, PathBuf};

mod common;
use common::{blockfrac, text};

fn forge() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../xlot/tests/data/forge_16B_MF_station2_5495ft.csv")
}

#[test]
fn forge_record_picks_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("picks");
    let out = blockfrac(&[
        "xlot",
        forge().to_str().unwrap(),
        "--pressure-unit",
        "psi",
        "--rate-unit",
        "cc/s",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    // The README of the data: breakdown in cycle 2 at 3531.2 psi (24.347 MPa) at 766.0 s.
    let fbp = stdout
        .lines()
        .find(|l| l.starts_with("FBP"))
        .unwrap_or_else(|| panic!("no FBP row: {stdout}"));
    assert!(
        fbp.contains("766.0") && fbp.contains("3531.2") && fbp.contains("24.347"),
        "{fbp}"
    );
    assert!(stdout
        .lines()
        .any(|l| l.starts_with("cycle 2") && l.ends_with("(breakdown)")));
    for row in [
        "LOP",
        "FPP",
        "ISIP",
        "FCP sqrt(t)",
        "FCP G",
        "Pr",
        "sigma_h",
    ] {
        assert!(
            stdout.lines().any(|l| l.starts_with(row)),
            "no {row} row: {stdout}"
        );
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("picks.json")).unwrap())
            .unwrap();
    assert_eq!(json["breakdown_cycle"], 2);
    assert_eq!(json["cycles"].as_array().unwrap().len(), 2);
    let p = json["fbp"]["pressure"].as_f64().unwrap();
    assert!((p / 6894.757293168361 - 3531.2).abs() < 0.5, "{p} Pa");
    assert!(json["pr"].is_null());

    // report.md: the picks with their confidence and reason, in MPa and in psi, the
    // cycle-1 peak after the shut-in as an oddity, and the plots.
    let report = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(
        report.contains("| pick | MPa | psi | t, s | confidence | method | reason |"),
        "{report}"
    );
    let fbp_row = report.lines().find(|l| l.starts_with("| FBP |")).unwrap();
    assert!(
        fbp_row.contains("24.347") && fbp_row.contains("3531.2") && fbp_row.contains("clear"),
        "{fbp_row}"
    );
    assert!(report.contains("358.6 s, comes 33.6 s after the shut-in at 325.0 s"));
    for png in [
        "record.png",
        "sqrt_time_cycle1.png",
        "g_function_cycle1.png",
        "sqrt_time_cycle2.png",
        "g_function_cycle2.png",
    ] {
        assert!(report.contains(&format!("![{png}]({png})")), "{png}");
        let bytes = std::fs::read(out_dir.join(png)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png}");
        let size = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
        assert_eq!((size(16), size(20)), (1200, 800), "{png}");
    }
}

#[test]
fn broken_records_exit_2_naming_the_fault() {
    let dir = tempfile::tempdir().unwrap();
    let mut good = String::from("time [s],pressure [MPa],rate [L/min]\n");
    for i in 0..40 {
        good.push_str(&format!("{i},{},6\n", 20.0 + 0.1 * i as f64));
    }
    let cases = [
        (
            "bad_number.csv",
            good.replace("7,20.7,6", "7,20.7x,6"),
            "line 9, column 2 (pressure [MPa])",
        ),
        (
            "no_unit.csv",
            good.replace("pressure [MPa]", "pressure"),
            "`pressure` needs a unit",
        ),
        (
            "no_rate.csv",
            good.replace(",rate [L/min]", ""),
            "no `rate` column",
        ),
        (
            "time_back.csv",
            good.replace("12,21.2", "10,21.2"),
            "line 14, column 1 (time [s]): non-monotonic time",
        ),
        ("ragged.csv", good.replace("5,20.5,6", "5,20.5"), "line 7"),
        ("empty.csv", String::new(), "no `time` column"),
    ];
    for (name, body, expect) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, body).unwrap();
        let out = blockfrac(&["xlot", path.to_str().unwrap()]);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(expect),
            "{name}: message lacks {expect:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    // A unit the table does not know, a bad pore pressure, a missing file.
    let f = forge();
    let f = f.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["xlot", f, "--pressure-unit", "psig", "--rate-unit", "cc/s"],
            "unknown unit `psig`",
        ),
        (
            vec![
                "xlot",
                f,
                "--pressure-unit",
                "psi",
                "--rate-unit",
                "cc/s",
                "--pore-pressure",
                "x",
            ],
            "--pore-pressure",
        ),
        (
            vec!["xlot", "/nonexistent/record.csv"],
            "/nonexistent/record.csv",
        ),
    ] {
        let out = blockfrac(&args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(expect),
            "{args:?}: message lacks {expect:?}: {err}"
        );
    }
}
