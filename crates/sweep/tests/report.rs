//! The report of a sweep from results made up as a known function of the inputs: the
//! trend table and the tornado give that function's changes, largest swing first; a
//! failed case is listed and left out of the trends; the plots are written.

use std::path::Path;

use blockfrac_sweep::results::col;
use blockfrac_sweep::{generate, parse_str, CaseResult, OUTPUTS};

#[test]
fn trends_and_tornado_follow_the_results() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let sweep = parse_str(
        r#"
        title = "made up"
        base = "tiny.toml"
        [[parameter]]
        key = "stress.sigma_H"
        values = ["38 MPa", "42 MPa"]
        [[parameter]]
        key = "stress.sigma_h"
        values = ["29 MPa", "31 MPa"]
        [[parameter]]
        key = "fluid.viscosity"
        values = ["10 cP"]
        "#,
        "made_up.toml",
        &fixtures,
    )
    .unwrap();
    let cases = generate(&sweep).unwrap();
    assert_eq!(cases.len(), 6);
    // Breakdown: 2 sh - 0.5 sH (Pa); the viscosity case fails.
    let results: Vec<CaseResult> = cases
        .iter()
        .map(|c| {
            let mut outputs = [None; OUTPUTS.len()];
            outputs[col::PEAK] = Some(2.0 * c.inputs[1] - 0.5 * c.inputs[0]);
            outputs[col::HW] = Some(3.0 * c.inputs[1] - c.inputs[0] - 20e6 + 5e6);
            outputs[col::AREA] = Some(0.1);
            CaseResult {
                index: c.index,
                status: if c.set[2] {
                    "failed: made up".into()
                } else {
                    "complete".into()
                },
                outputs,
                run_seconds: Some(1.0),
                wall_seconds: None,
                kept: false,
            }
        })
        .collect();
    let tmp = tempfile::tempdir().unwrap();
    blockfrac_sweep::report::write(tmp.path(), &sweep, &cases, &results).unwrap();
    let md = std::fs::read_to_string(tmp.path().join("report.md")).unwrap();
    // sigma_H 38 -> 42: -0.5 * 4 = -2 MPa (HW -4); sigma_h 29 -> 31: +4 MPa (HW +6).
    assert!(
        md.contains(
            "| `stress.sigma_H` | 38 -> 42 MPa | 41.000 -> 39.000 | -2.000 MPa | -4.000 MPa |"
        ),
        "{md}"
    );
    assert!(
        md.contains(
            "| `stress.sigma_h` | 29 -> 31 MPa | 38.000 -> 42.000 | +4.000 MPa | +6.000 MPa |"
        ),
        "{md}"
    );
    // The failed case is listed, not in the trends or the tornado.
    assert!(md.contains("| failed: made up |"), "{md}");
    assert!(!md.contains("| `fluid.viscosity` | 1 -> 10"), "{md}");
    let tornado = &md[md.find("## Tornado").unwrap()..];
    let a = tornado
        .find("stress.sigma_h (29 - 31 MPa) | -2.000 | +2.000")
        .unwrap();
    let b = tornado
        .find("stress.sigma_H (38 - 42 MPa) | +1.000 | -1.000")
        .unwrap();
    assert!(a < b, "largest swing first:\n{tornado}");
    assert!(md.contains("(base case `tiny.toml`)") || md.contains("base case: `tiny.toml`"));
    for f in [
        "plots/tornado.png",
        "plots/stress_sigma_H.png",
        "plots/stress_sigma_h.png",
        "plots/fluid_viscosity.png",
    ] {
        assert!(tmp.path().join(f).exists(), "{f}");
    }
}
